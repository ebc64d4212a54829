"""Scene extraction's compiled pass: the unit face normals of a large triangle mesh.

Imported by :mod:`vislight.plots.scene` only for meshes of
:data:`vislight.plots.scene.COMPILED_MIN`
triangles or more (numba's start is not paid for small scenes, nor by ``import
vislight``). The arithmetic is the numpy form's in :func:`vislight.plots.scene._surface`, in
the same order (docs/model.md, "Interpolation": ``n_f = (p2 - p1) x (p3 - p1)``,
normalised; a degenerate triangle's normal is zero), so that the two agree to the last
bit here (``tests/test_scene.py`` allows an ulp: numpy's einsum picks its order of
summation by platform); one loop over the triangles instead of a gather of every
corner and eight passes over ``(M, 3)`` temporaries (34 ms against 3 ms for 318k
triangles).
"""

from __future__ import annotations

import warnings

import numba
import numpy as np

__all__ = ["face_normals"]


def _face_normals(points, tris, out):  # pragma: no cover
    """``out[t]``: the unit normal ``(p2 - p1) x (p3 - p1) / |...|`` of triangle ``t``."""
    for t in range(tris.shape[0]):
        a, b, c = tris[t, 0], tris[t, 1], tris[t, 2]
        e1x, e1y, e1z = (
            points[b, 0] - points[a, 0],
            points[b, 1] - points[a, 1],
            points[b, 2] - points[a, 2],
        )
        e2x, e2y, e2z = (
            points[c, 0] - points[a, 0],
            points[c, 1] - points[a, 1],
            points[c, 2] - points[a, 2],
        )
        fx = e1y * e2z - e1z * e2y
        fy = e1z * e2x - e1x * e2z
        fz = e1x * e2y - e1y * e2x
        fl = np.sqrt((fx * fx + fz * fz) + fy * fy)  # the order of numpy's einsum here
        if fl > 0.0:
            out[t, 0], out[t, 1], out[t, 2] = fx / fl, fy / fl, fz / fl
        elif fl <= 0.0:
            out[t, 0], out[t, 1], out[t, 2] = 0.0, 0.0, 0.0
        else:  # NaN (an overflow): kept, as the numpy form keeps it
            out[t, 0], out[t, 1], out[t, 2] = fx, fy, fz


try:
    face_normals = numba.njit(cache=True, nogil=True, error_model="numpy")(_face_normals)
except RuntimeError as exc:  # numba: "cannot cache function ...: no locator"
    warnings.warn(
        f"vislight: numba cannot cache the scene's kernel ({exc}); compiling in memory",
        RuntimeWarning,
        stacklevel=2,
    )
    face_normals = numba.njit(cache=False, nogil=True, error_model="numpy")(_face_normals)
