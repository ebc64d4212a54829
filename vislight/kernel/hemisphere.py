"""The hemisphere samples of ambient occlusion: one definition for every backend.

docs/model.md, "Ambient occlusion": ``A(p)`` is the cosine-weighted integral of the
visibility over the hemisphere of ``n``. Its estimate uses ``S`` deterministic,
stratified directions of equal cosine-weighted measure: the unit disk is cut into
``S`` cells of equal area along a Vogel (golden-angle) spiral, sample ``i`` is the
centre of cell ``i`` (``r_i = sqrt((i + 1/2) / S)``, ``phi_i = i * golden``), lifted
onto the hemisphere (Malley's method: ``z = sqrt(1 - r^2)``). Equal areas of the disk
are equal cosine-weighted solid angles of the hemisphere, so ``A`` is the fraction
of the ``S`` directions that meet nothing. The same spiral as the samples of lights
with a size (:func:`vislight.shadows.visibility.cone_directions`), on the disk.

The shader backend's per-pixel and per-vertex occlusion, the ray tracer and
:func:`vislight.ambient_occlusion` all take their directions from
:func:`hemisphere_samples` (in the local frame, ``z`` along ``n``) and turn them with
:func:`hemisphere_frame` (Duff et al.'s basis, the one the shadow kernels use).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["GOLDEN", "hemisphere_directions", "hemisphere_frame", "hemisphere_samples"]

#: The golden angle (radians): successive samples of the spiral turn by it.
GOLDEN = np.pi * (3.0 - np.sqrt(5.0))


def hemisphere_samples(samples: int) -> NDArray[np.float64]:
    """``(samples, 3)`` unit directions in the local frame (``z`` the normal), of equal
    cosine-weighted measure (docs/model.md, "Ambient occlusion").

    Examples
    --------
    >>> d = hemisphere_samples(16)
    >>> d.shape, bool((d[:, 2] > 0).all()), bool(np.allclose((d * d).sum(1), 1.0))
    ((16, 3), True, True)
    >>> round(float(d[:, 2].mean()), 2)  # the mean cosine of a cosine-weighted set: 2/3
    0.67
    """
    if isinstance(samples, bool) or not isinstance(samples, int | np.integer) or samples < 1:
        raise ValueError(f"samples must be an integer >= 1, got {samples!r}")
    i = np.arange(int(samples), dtype=np.float64)
    r2 = (i + 0.5) / samples
    r = np.sqrt(r2)
    phi = i * GOLDEN
    out = np.column_stack([r * np.cos(phi), r * np.sin(phi), np.sqrt(1.0 - r2)])
    out.setflags(write=False)
    return out


def hemisphere_directions(normals: ArrayLike, samples: int) -> NDArray[np.float64]:
    """``(N, samples, 3)``: :func:`hemisphere_samples` turned onto each unit normal.

    The local ``x`` and ``y`` axes are Duff et al.'s branchless basis ("Building an
    Orthonormal Basis, Revisited", JCGT 2017), as in the compiled kernels.

    Examples
    --------
    >>> d = hemisphere_directions([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]], 8)
    >>> d.shape, bool((d[1, :, 0] > 0).all())
    ((2, 8, 3), True)
    """
    n = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    e1, e2 = hemisphere_frame(n)
    loc = hemisphere_samples(samples)
    return (
        loc[None, :, 0, None] * e1[:, None, :]
        + loc[None, :, 1, None] * e2[:, None, :]
        + loc[None, :, 2, None] * n[:, None, :]
    )


def hemisphere_frame(n: NDArray) -> tuple[NDArray, NDArray]:
    """Two unit vectors completing each unit row of ``n`` to an orthonormal frame
    (Duff et al. 2017; the compiled kernels inline the same arithmetic)."""
    sign = np.where(n[:, 2] >= 0.0, 1.0, -1.0)
    a = -1.0 / (sign + n[:, 2])
    b = n[:, 0] * n[:, 1] * a
    e1 = np.stack([1.0 + sign * n[:, 0] ** 2 * a, sign * b, -sign * n[:, 0]], axis=-1)
    e2 = np.stack([b, sign + n[:, 1] ** 2 * a, -n[:, 1]], axis=-1)
    return e1, e2
