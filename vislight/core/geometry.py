"""Geometry helpers of docs/model.md: face normals and the normal matrix."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vislight.core.validate import as_finite, unit_rows

__all__ = ["face_normals", "normal_matrix", "transform_normals", "unit_vectors"]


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


def unit_vectors(v: ArrayLike, eps: float = 1e-12) -> NDArray[np.float64]:
    """Vectors scaled to unit length along the last axis; those shorter than ``eps`` are zero.

    One vector ``(3,)`` or rows ``(N, 3)``. A zero (or degenerate) vector stays zero
    instead of becoming NaN (docs/model.md, "Hard cases"). The one normalisation of the
    package, robust at any scale (:func:`vislight.core.validate.unit_rows`).

    Examples
    --------
    >>> from vislight.core.geometry import unit_vectors
    >>> unit_vectors([3.0, 0.0, 4.0]).tolist()
    [0.6, 0.0, 0.8]
    >>> unit_vectors([[0.0, 0.0, 2.0], [0.0, 0.0, 0.0]]).tolist()
    [[0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]
    """
    return unit_rows(np.asarray(v, dtype=np.float64), eps)
