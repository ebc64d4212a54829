"""Geometry helpers of docs/model.md: unit vectors, face normals and the normal matrix.

:func:`unit_rows` is the package's one unit-vector rule (robust at any scale; a zero
vector stays zero, docs/model.md, "Hard cases"); :func:`as_direction` validates a
direction with it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vislight.core.validate import _short, as_finite, as_vec3

__all__ = ["as_direction", "face_normals", "normal_matrix", "transform_normals", "unit_rows"]


def normal_matrix(M: ArrayLike) -> NDArray[np.float64]:
    """The normal matrix of a model-view matrix, computed robustly.

    ``N = (M^-1)^T`` of M's upper-left 3x3 ``A``, computed as ``sign(det A) *
    cofactor(A / s)`` with ``s = max |A_ij|`` (docs/model.md, "Normals under a
    model-view matrix"): a positive multiple of ``(A^-1)^T``, so the same directions
    after normalisation; defined where A is singular (there ``sign`` is taken as +1,
    so a flattening M maps every normal onto the flattened axis instead of to zero);
    and independent of A's overall scale. Dividing by ``s`` first keeps the products
    of the cofactors in range for any uniform scale float64 holds (1e-300 to 1e300):
    without it ``cofactor(1e-300 I)`` underflows to zero and ``cofactor(1e200 I)``
    overflows.

    Parameters
    ----------
    M : array_like, shape (3, 3) or (4, 4)

    Returns
    -------
    ndarray, shape (3, 3)
        Apply as ``N @ n``; normalise afterwards. Entries are at most 2 in magnitude.
        The zero matrix gives the zero matrix.

    Examples
    --------
    >>> import numpy as np
    >>> from vislight import normal_matrix
    >>> normal_matrix(np.diag([2.0, 1.0, 1.0, 1.0])).tolist()
    [[0.25, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 0.5]]
    >>> bool(np.all(normal_matrix(1e-300 * np.eye(3)) == np.eye(3)))
    True
    """
    m = as_finite(M, "M")
    if m.shape not in ((3, 3), (4, 4)):
        raise ValueError(f"M must have shape (3, 3) or (4, 4), got shape {m.shape}")
    a = m[:3, :3]
    s = float(np.max(np.abs(a)))
    if s > 0:
        a = a / s
    # cofactor(A)[i, j] = (-1)^(i+j) minor(i, j) = cross products of the columns' rows.
    cof = np.stack([np.cross(a[1], a[2]), np.cross(a[2], a[0]), np.cross(a[0], a[1])])
    det = float(np.dot(a[0], cof[0]))
    return -cof if det < 0 else cof


def transform_normals(M: ArrayLike, normals: ArrayLike) -> NDArray[np.float64]:
    """Transform ``(N, 3)`` normals by the normal matrix of ``M`` and renormalise.

    Zero results (a degenerate normal, or one flattened away) stay zero. The result
    does not depend on the length of the normals nor on M's overall scale.

    Examples
    --------
    >>> import numpy as np
    >>> from vislight import transform_normals
    >>> transform_normals(np.diag([1.0, 2.0, 1.0]), [[0, 1, 1]]).round(4).tolist()
    [[0.0, 0.4472, 0.8944]]
    """
    nm = normal_matrix(M)
    # Directions only: normalised before and after (robustly, unit_rows), so neither the
    # normals' length nor M's scale can overflow or underflow the product.
    n = unit_rows(as_finite(normals, "normals", shape=(None, 3))) @ nm.T
    return unit_rows(n)


def face_normals(points: ArrayLike, triangles: ArrayLike) -> NDArray[np.float64]:
    """Unit face normals ``normalize((p2 - p1) x (p3 - p1))`` (docs/model.md, "Interpolation").

    Counter-clockwise triangles face the viewer. Degenerate triangles (zero
    area to float64 precision, relative to their edge lengths) get a zero normal,
    which the model shades with its ambient terms only.

    Parameters
    ----------
    points : array_like, shape (P, 3)
    triangles : array_like of int, shape (T, 3)

    Examples
    --------
    >>> from vislight import face_normals
    >>> face_normals([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]).tolist()
    [[0.0, 0.0, 1.0]]
    """
    pts = as_finite(points, "points", shape=(None, 3))
    tri = np.asarray(triangles)
    if tri.ndim != 2 or tri.shape[1] != 3:
        raise ValueError(f"triangles must have shape (T, 3), got shape {tri.shape}")
    if tri.size and not np.issubdtype(tri.dtype, np.integer):
        raise TypeError(f"triangles must be integer indices, got dtype {tri.dtype}")
    if tri.size and (tri.min() < 0 or tri.max() >= len(pts)):
        raise ValueError(
            f"triangles index points 0..{len(pts) - 1}, got indices {tri.min()}..{tri.max()}"
        )
    p1, p2, p3 = pts[tri[:, 0]], pts[tri[:, 1]], pts[tri[:, 2]]
    e1, e2 = p2 - p1, p3 - p1
    c = np.cross(e1, e2)
    area2 = np.linalg.norm(c, axis=1)
    scale = np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1)
    ok = area2 > 64 * np.finfo(np.float64).eps * scale
    out = np.zeros_like(c)
    np.divide(c, area2[:, None], out=out, where=ok[:, None])
    return out


def unit_rows(v: ArrayLike, tiny: float = 0.0) -> NDArray[np.float64]:
    """Vectors scaled to unit length along the last axis; those not longer than ``tiny`` -> 0.

    One vector ``(3,)`` or rows ``(N, 3)``. Each vector is first divided by its largest
    absolute component, so neither the squares (overflow above ~1e154, underflow below
    ~1e-162) nor the sum can leave float64's range: the direction of a vector never
    depends on its scale. The length compared with ``tiny`` is the true one
    (``max|v| * |v / max|v||``). A zero (or degenerate) vector stays zero instead of
    becoming NaN (docs/model.md, "Hard cases"). The one normalisation of the package
    (the compiled kernel's ``unit`` does the same arithmetic). float32 vectors stay float32
    (the kernel evaluated in float32); anything else is computed in float64.

    Examples
    --------
    >>> import numpy as np
    >>> from vislight.core.geometry import unit_rows
    >>> unit_rows(np.array([[3e200, 4e200, 0.0], [0, 0, 0], [1e-300, 0, 0]])).tolist()
    [[0.6, 0.8, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
    >>> unit_rows(np.array([[0.0, 1e-13, 0.0]]), tiny=1e-12).tolist()
    [[0.0, 0.0, 0.0]]
    >>> unit_rows([3.0, 0.0, 4.0]).tolist()
    [0.6, 0.0, 0.8]
    """
    v = np.asarray(v)
    v = v if v.dtype == np.float32 else v.astype(np.float64, copy=False)
    out = np.zeros_like(v)
    if v.ndim == 2 and v.shape[0] > _BLOCK:  # bounded temporaries: one block at a time
        for a in range(0, v.shape[0], _BLOCK):
            out[a : a + _BLOCK] = unit_rows(v[a : a + _BLOCK], tiny)
        return out
    big = np.max(np.abs(v), axis=-1, keepdims=True)
    scaled = np.zeros_like(v)
    np.divide(v, big, out=scaled, where=big > 0)
    norm = np.sqrt(np.einsum("...i,...i->...", scaled, scaled))[..., None]  # in [1, sqrt 3]
    with np.errstate(over="ignore"):
        keep = (big > 0) & (big * norm > tiny)
    np.divide(scaled, norm, out=out, where=keep)
    return out


#: Rows per block of :func:`unit_rows` (its temporaries stay below ~10 MB).
_BLOCK = 1 << 16


def as_direction(value: ArrayLike, field: str) -> NDArray[np.float64]:
    """Validate a non-zero finite 3-vector and return it normalised (:func:`unit_rows`).

    Normalised without overflow or underflow: a direction's length does not matter,
    ``(1e300, 1e300, 0)`` and ``(1e-300, 0, 0)`` are valid.

    Examples
    --------
    >>> from vislight.core.geometry import as_direction
    >>> as_direction((1e300, 1e300, 0), "direction").round(4).tolist()
    [0.7071, 0.7071, 0.0]
    """
    v = as_vec3(value, field)
    unit = unit_rows(v[None, :])[0]
    if not np.any(unit):
        raise ValueError(f"{field} must be a non-zero direction, got {_short(value)}")
    return unit
