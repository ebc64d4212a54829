"""Optics of the ray tracer: the Fresnel factor and where secondary rays start.

:func:`schlick` is the Fresnel reflectance of docs/model.md's reflection and
transmission; :func:`offset_origins` moves a secondary ray's origin off the surface
(self-intersection).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["offset_origins", "schlick"]


def offset_origins(
    p: NDArray, dirs: NDArray, ng: NDArray, cos: NDArray, eps: float
) -> tuple[NDArray, NDArray]:
    """Ray origins ``eps`` off the surface, on the side ``dirs`` leaves to (docs/model.md,
    "Self-intersection"), reached mostly *along* the ray: ``p + t d`` with
    ``t = eps / max(|d.n_g|, 0.05)``, plus the rest of ``eps`` along the face normal for
    grazing rays. Moving along the ray keeps it on its exact line (an offset along the
    normal would shift a reflected ray sideways by ``eps``). ``cos`` is ``d.n_g`` (its
    sign picks the side). Returns the origins and ``t``.
    """
    ac = np.abs(cos)
    t = eps / np.maximum(ac, 0.05)
    out = p + t[:, None] * dirs
    rest = eps - t * ac
    grazing = rest > 0  # elsewhere the normal term is 0: skip it (same values)
    if grazing.any():
        extra = rest[grazing] * np.where(cos[grazing] < 0, -1.0, 1.0)
        out[grazing] += extra[:, None] * ng[grazing]
    return out, t


def _norm(v: NDArray) -> NDArray:
    """Row lengths of an ``(N, 3)`` array (faster than ``np.linalg.norm``)."""
    return np.sqrt(np.einsum("ij,ij->i", v, v))


def schlick(cos_i: NDArray, cos_t: NDArray, n1: NDArray | float, n2: NDArray | float) -> NDArray:
    """Schlick's approximation of the Fresnel reflectance.

    docs/model.md, "Reflection and transmission".

    ``F = R0 + (1 - R0) (1 - cos)^5`` with ``R0 = ((n1 - n2) / (n1 + n2))^2``;
    ``cos`` is the cosine on the side of the lower index (the incident angle
    entering a denser medium, the transmitted angle leaving it).

    Examples
    --------
    >>> import numpy as np
    >>> from vislight.renderers.raytrace import schlick
    >>> round(float(schlick(np.array([1.0]), np.array([1.0]), 1.0, 1.5)[0]), 6)
    0.04
    """
    n1 = np.asarray(n1, dtype=np.float64)
    n2 = np.asarray(n2, dtype=np.float64)
    r0 = ((n1 - n2) / (n1 + n2)) ** 2
    c = np.where(n1 <= n2, cos_i, cos_t)
    return r0 + (1.0 - r0) * (1.0 - np.clip(c, 0.0, 1.0)) ** 5
