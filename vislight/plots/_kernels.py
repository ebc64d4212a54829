"""Scene extraction's fast pass: the unit face normals of a large triangle mesh.

Called by :mod:`vislight.plots.scene` for meshes of
:data:`vislight.plots.scene.COMPILED_MIN` triangles or more. The arithmetic is the
numpy form's in :func:`vislight.plots.scene._surface`, in the same order (docs/model.md,
"Interpolation": ``n_f = (p2 - p1) x (p3 - p1)``, normalised; a degenerate triangle's
normal is zero), so that the two agree to the last bit here (``tests/test_scene.py``
allows an ulp: numpy's einsum picks its order of summation by platform), with fewer
temporaries.

Two forms, the same results to the bit (``tests/test_aot_tracer.py``): :func:`_face_normals`,
one loop over the triangles, compiled ahead of time at install into the extension of
:mod:`vislight.rays.aot` (which sets :data:`compiled` when it is imported: this wing
imports nothing above it), and :func:`face_normals_numpy`, column passes in numpy, where
that extension is missing or ``VISLIGHT_KERNELS=jit`` is set. No numba in either: its
start (about 3.3 s in a new process: import and cached code) cost more than the
numpy passes (318k triangles, 2 cores: 1.8 ms compiled, 14 ms numpy).

Examples
--------
>>> import numpy as np
>>> from vislight.plots._kernels import face_normals
>>> out = np.empty((1, 3))
>>> face_normals(np.array([[0.0, 0, 0], [2, 0, 0], [0, 2, 0]]), np.array([[0, 1, 2]]), out)
>>> out.tolist()
[[0.0, 0.0, 1.0]]
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["compiled", "face_normals", "face_normals_numpy"]

#: ``compiled(points, tris, out) -> bool``: :func:`_face_normals` compiled ahead of time
#: (``False``: not run, the extension is missing or the arguments have other types); set
#: by :mod:`vislight.rays.aot` on its import, else ``None``.
compiled: Callable[[NDArray, NDArray, NDArray], bool] | None = None


def _face_normals(points, tris, out):  # pragma: no cover  (compiled at install)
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


def face_normals_numpy(points: NDArray, tris: NDArray, out: NDArray) -> None:
    """:func:`_face_normals` in numpy: the same operations, column by column."""
    m = tris.shape[0]
    cols = np.ascontiguousarray(np.asarray(points, np.float64).T)
    corner = np.ascontiguousarray(np.asarray(tris).T)
    a, e1, e2 = np.empty((3, m)), np.empty((3, m)), np.empty((3, m))
    for k in range(3):
        np.take(cols[k], corner[0], out=a[k])
        np.take(cols[k], corner[1], out=e1[k])
        np.take(cols[k], corner[2], out=e2[k])
    with np.errstate(all="ignore"):  # an overflow gives inf and NaN, as the loop does
        e1 -= a
        e2 -= a
        f = a  # the corner is no longer needed
        np.multiply(e1[1], e2[2], out=f[0])
        f[0] -= e1[2] * e2[1]
        np.multiply(e1[2], e2[0], out=f[1])
        f[1] -= e1[0] * e2[2]
        np.multiply(e1[0], e2[1], out=f[2])
        f[2] -= e1[1] * e2[0]
        fl = f[0] * f[0]
        fl += f[2] * f[2]
        fl += f[1] * f[1]
        np.sqrt(fl, out=fl)
        nan = np.isnan(fl)
        kept = f[:, nan] if nan.any() else None
        f /= fl
        f[:, fl <= 0.0] = 0.0
        if kept is not None:
            f[:, nan] = kept
    out[...] = f.T


def face_normals(points: Any, tris: Any, out: Any) -> None:
    """The unit face normals of ``points`` (``(N, 3)`` float64) and ``tris`` (``(M, 3)``
    int64) into ``out`` (``(M, 3)`` float64): compiled where it was built, else numpy."""
    fast = compiled
    if fast is None or not fast(points, tris, out):
        face_normals_numpy(points, tris, out)
