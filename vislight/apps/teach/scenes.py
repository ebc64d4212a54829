"""The scene argument of the teaching figures, and a camera that frames it."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from vislight.core.materials import Material
from vislight.core.validate import as_vec3

__all__ = [
    "SceneLike",
    "default_camera",
]

SceneLike = Any  # a pyvista DataSet, or a sequence of DataSet / (DataSet, Material) pairs


def _items(mesh: SceneLike, material: Material | None) -> list[tuple[Any, Material]]:
    """Normalise the scene argument into ``[(dataset, material), ...]``."""
    import pyvista as pv

    default = material if material is not None else Material()
    if not isinstance(default, Material):
        raise TypeError(f"material must be a vislight Material, got {material!r}")
    entries = [mesh] if isinstance(mesh, pv.DataSet) else mesh
    if isinstance(entries, str | bytes) or not isinstance(entries, Sequence):
        raise TypeError(
            "mesh must be a pyvista DataSet or a sequence of DataSet / (DataSet, Material), "
            f"got {type(mesh).__name__}"
        )
    out = []
    for i, entry in enumerate(entries):
        if isinstance(entry, pv.DataSet):
            out.append((entry, default))
        elif (
            isinstance(entry, tuple)
            and len(entry) == 2
            and isinstance(entry[0], pv.DataSet)
            and isinstance(entry[1], Material)
        ):
            out.append(entry)
        else:
            raise TypeError(f"mesh[{i}] must be a DataSet or (DataSet, Material), got {entry!r}")
    if not out:
        raise ValueError("mesh must hold at least one dataset, got an empty sequence")
    return out


def default_camera(
    mesh: SceneLike,
    *,
    direction: ArrayLike = (0.45, -1.0, 0.75),
    view_angle: float = 30.0,
    zoom: float = 1.25,
) -> list[tuple[float, float, float]]:
    """A camera position (PyVista's ``[position, focal point, view up]``) framing ``mesh``.

    The camera looks at the centre of the bounds from ``direction``, far enough
    for the sphere around the bounding box to fit the vertical ``view_angle``,
    then ``zoom`` times closer (the box's sphere is loose around most shapes).

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight.apps import teach
    >>> pos, focal, up = teach.default_camera(pv.Sphere(radius=1.0), direction=(0, 0, 1))
    >>> [round(x, 2) for x in pos]
    [0.0, 0.0, 5.34]
    """
    items = _items(mesh, None)
    bounds = np.array([m.bounds for m, _ in items], dtype=float).reshape(-1, 3, 2)
    lo, hi = bounds[:, :, 0].min(0), bounds[:, :, 1].max(0)
    centre = (lo + hi) / 2.0
    radius = max(float(np.linalg.norm(hi - lo)) / 2.0, 1e-9)
    d = as_vec3(direction, "direction")
    d = d / np.linalg.norm(d)
    dist = radius / math.sin(math.radians(view_angle) / 2.0) / zoom
    pos = centre + d * dist
    up = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.99 else np.array([0.0, 1.0, 0.0])
    return [tuple(map(float, pos)), tuple(map(float, centre)), tuple(map(float, up))]
