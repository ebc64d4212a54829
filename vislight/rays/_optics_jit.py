"""The ray-origin offset of :func:`.optics.offset_origins`, compiled for numba kernels.

Imported only by the compiled passes (:mod:`vislight.renderers.raytrace._kernels`,
:mod:`vislight.shadows._kernels_jit`), which inline it: numba caches each kernel keyed on
its own file, so after editing this file alone in a working tree, delete those modules'
caches (an install replaces every file and so every cache); the kernels compiled at
install time (:mod:`vislight.rays.aot`) notice the edit by their digest.
"""

from __future__ import annotations

from vislight.kernel.compiled import _jit

__all__ = ["offset_origin"]


@_jit(inline="always")
def offset_origin(px, py, pz, dx, dy, dz, gx, gy, gz, cos, eps):  # noqa: ANN001, ANN201  # pragma: no cover
    """A ray's origin ``eps`` off a surface (docs/model.md, "Self-intersection"):
    ``t = eps / max(|cos|, 0.05)`` along the ray's direction ``d`` (``cos = d . g``, ``g``
    the unit face normal), plus what is left of ``eps`` along ``g`` on the ray's side,
    ``(eps - t |cos|) sign(cos)``. Returns the origin and ``t``; the same arithmetic, in the
    same order, as :func:`.optics.offset_origins`.

    Examples
    --------
    >>> offset_origin(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1e-3)
    (0.0, 0.0, 0.001, 0.001)
    """
    ac = abs(cos)
    t = eps / max(ac, 0.05)
    ox, oy, oz = px + t * dx, py + t * dy, pz + t * dz
    rest = eps - t * ac
    if rest > 0.0:
        extra = rest * (-1.0 if cos < 0.0 else 1.0)
        ox, oy, oz = ox + extra * gx, oy + extra * gy, oz + extra * gz
    return ox, oy, oz, t
