"""Drawing in a plotter: vectors as arrows, formulas as text."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from vislight.apps.teach.vectors import VECTOR_COLORS
from vislight.core.validate import as_vec3

__all__ = [
    "add_formula",
    "add_vectors",
]


def add_vectors(
    plotter: Any,
    point: ArrayLike,
    vectors: Mapping[str, ArrayLike],
    *,
    scale: float = 1.0,
    colors: Mapping[str, Any] | None = None,
    labels: bool = True,
    font_size: int = 16,
    shaft_radius: float = 0.025,
) -> list[Any]:
    """Draw vectors from ``point`` as unlit arrows, each labelled at its tip.

    Zero vectors are skipped. Arrows are added with ``lighting=False``, so a
    vislight lighting applied later leaves their colour alone.

    Parameters
    ----------
    plotter : pyvista.Plotter
    point : array_like, shape (3,)
    vectors : mapping of str to array_like
        Name -> vector, e.g. ``PointVectors.vectors()``; the length is kept
        (times ``scale``).
    colors : mapping, optional
        Name -> float RGB; :data:`VECTOR_COLORS` for n, l, v, r, h.
    labels : bool
        Write each name at its arrow's tip.

    Returns
    -------
    list
        The arrow actors.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight.apps import teach
    >>> pl = pv.Plotter(off_screen=True, window_size=(80, 60))
    >>> len(teach.add_vectors(pl, (0, 0, 0), {"n": (0, 0, 1), "l": (1, 0, 1)}))
    2
    """
    import pyvista as pv

    p = as_vec3(point, "point")
    colors = {**VECTOR_COLORS, **(colors or {})}
    actors, tips, names, tip_colors = [], [], [], []
    for i, (name, vec) in enumerate(vectors.items()):
        vv = as_vec3(vec, f"vectors[{name!r}]") * float(scale)
        length = float(np.linalg.norm(vv))
        if length <= 1e-12:
            continue
        colour = colors.get(name, (0.2, 0.2, 0.2))
        arrow = pv.Arrow(
            start=p,
            direction=vv,
            scale=length,
            tip_length=0.22,
            tip_radius=0.07,
            shaft_radius=shaft_radius,
            tip_resolution=24,
            shaft_resolution=24,
        )
        actors.append(
            plotter.add_mesh(arrow, color=colour, lighting=False, name=f"vector-{name}-{i}")
        )
        tips.append(p + vv * 1.12)
        names.append(name)
        tip_colors.append(colour)
    if labels and tips:
        for tip, name, colour in zip(tips, names, tip_colors, strict=True):
            plotter.add_point_labels(
                np.array([tip]),
                [name],
                font_size=font_size,
                text_color=colour,
                bold=True,
                shape=None,
                show_points=False,
                always_visible=True,
                name=f"label-{name}",
            )
    return actors


def add_formula(
    plotter: Any,
    text: str,
    *,
    position: str = "upper_left",
    font_size: int = 11,
    color: Any = (0.05, 0.05, 0.05),
) -> Any:
    """Write a formula (plain text) on a plotter, e.g. ``"r = 2 (n.l) n - l"``.

    A thin wrapper of ``plotter.add_text`` with readable defaults.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight.apps import teach
    >>> pl = pv.Plotter(off_screen=True, window_size=(80, 60))
    >>> actor = teach.add_formula(pl, "h = normalize(v + l)")
    """
    return plotter.add_text(text, position=position, font_size=font_size, color=color)
