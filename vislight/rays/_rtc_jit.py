"""Embree's ray queries for numba kernels: the building blocks of :mod:`.rtc`'s compiled code.

``rtcIntersect1`` and ``rtcOccluded1`` are declared to numba as external functions
(:data:`intersect1`, :data:`occluded1`) resolved by name in the library that
:func:`.rtc.library` loaded, so that a kernel compiled with ``parallel=True,
cache=True`` makes its rays, calls Embree and uses the hits in one pass on every core
(Embree's queries are thread-safe on a committed scene). :func:`single` and
:func:`set_single` are one ``RTCRayHit`` (``rtcore_ray.h``). :func:`_cast_run` is one
run of :func:`_cast`'s blocks: the part :mod:`vislight.kernel.aot` compiles ahead of time.

Imported on first use (by :mod:`.rtc`'s module ``__getattr__`` or by a kernel module):
``import vislight.rays.rtc`` loads no numba.
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, prange, types
from numba.extending import intrinsic
from numpy.typing import NDArray

from vislight.rays import abi
from vislight.rays.abi import (
    _BLOCK,
    _GEOM,
    _INST,
    _INVALID,
    _MASK,
    _PRIM,
    _RUNS,
    _TFAR,
    _U,
    _V,
    MASK_SHADOW,
)  # fmt: skip

__all__ = ["intersect1", "occluded1", "set_single", "single"]

_SIG1 = types.void(types.intp, types.intp, types.intp)
#: ``rtcIntersect1(scene, rayhit, args)`` for numba kernels (addresses as integers).
intersect1 = types.ExternalFunction("rtcIntersect1", _SIG1)
#: Embree's own ``rtcOccluded1`` (every geometry the ray's mask names).
_occluded1 = types.ExternalFunction("rtcOccluded1", _SIG1)


@intrinsic
def _store_mask(typingctx, ray, value):  # noqa: ANN001, ANN202, ARG001
    """Write ``value`` into the ``mask`` word of the RTCRay at address ``ray``."""

    def codegen(context, builder, signature, args):  # noqa: ANN001, ANN202, ARG001
        i32 = ir.IntType(32)
        at = builder.add(context.cast(builder, args[0], signature.args[0], types.intp),
                         ir.Constant(context.get_value_type(types.intp), 4 * _MASK))  # fmt: skip
        word = context.cast(builder, args[1], signature.args[1], types.uint32)
        builder.store(word, builder.inttoptr(at, i32.as_pointer()))
        return context.get_dummy_value()

    return types.void(ray, value), codegen


@njit(cache=True, inline="always")
def occluded1(scene, ray, args):  # noqa: ANN001, ANN201
    """``rtcOccluded1(scene, ray, args)`` as a shadow ray, for numba kernels (addresses
    as integers): the ray's mask is set to :data:`.rtc.MASK_SHADOW` first, so that objects
    that cast no shadow are passed through. Every occlusion query of vislight is a
    shadow ray (the shader's and the ray tracer's)."""
    _store_mask(ray, MASK_SHADOW)
    _occluded1(scene, ray, args)


try:
    abi.jit_symbols()  # known to numba's linker before any kernel compiles or loads
except RuntimeError:  # no Embree here (a build that compiles ahead of time): nothing to link
    pass


@njit(cache=True, inline="always")
def single() -> tuple[NDArray, NDArray, int]:
    """A 16-byte aligned RTCRayHit: float and uint32 views (21 words), address."""
    raw = np.empty(24 * 4 + 16, np.uint8)
    off = (16 - raw.ctypes.data % 16) % 16
    return (
        raw[off : off + 96].view(np.float32),
        raw[off : off + 96].view(np.uint32),
        (raw.ctypes.data + off),
    )


@njit(cache=True, inline="always")
def set_single(f, u, ox, oy, oz, dx, dy, dz, tfar):  # noqa: ANN001, ANN201
    """One ray: origin, direction, ``tnear = 0``, ``tfar``, no hit yet."""
    f[0] = ox
    f[1] = oy
    f[2] = oz
    f[3] = 0.0
    f[4] = dx
    f[5] = dy
    f[6] = dz
    f[7] = 0.0
    f[_TFAR] = tfar
    u[_MASK] = _INVALID
    u[_MASK + 1] = 0  # id
    u[_MASK + 2] = 0  # flags
    u[_GEOM] = _INVALID
    u[_INST] = _INVALID


@njit(cache=True)
def _cast_run(c, runs, scene, args, o, d, t, any_hit, geom_base, prim, geom, uu, vv, tf, out):  # noqa: ANN001, ANN202
    """Run ``c`` of ``runs``: blocks ``c, c + runs, ...`` of :data:`_BLOCK` rays, each ray
    ``i`` in order: ``any_hit``, Embree's occlusion query into ``out``; else its first hit
    into ``prim`` (``geom_base[g]`` plus the primitive), ``geom`` (-1: none), ``uu``,
    ``vv``, ``tf``."""
    n = o.shape[0]
    blocks = (n + _BLOCK - 1) // _BLOCK
    f, u, addr = single()
    for b in range(c, blocks, runs):
        for i in range(b * _BLOCK, min(n, (b + 1) * _BLOCK)):
            set_single(f, u, o[i, 0], o[i, 1], o[i, 2], d[i, 0], d[i, 1], d[i, 2], t[i])
            if any_hit:
                occluded1(scene, addr, args)
                out[i] = f[_TFAR] < 0.0  # Embree sets tfar = -inf when occluded
                continue
            intersect1(scene, addr, args)
            g = u[_GEOM]
            if g == _INVALID:
                prim[i] = -1
                geom[i] = -1
            else:
                prim[i] = geom_base[g] + u[_PRIM]
                geom[i] = g
            uu[i] = f[_U]
            vv[i] = f[_V]
            tf[i] = f[_TFAR]


@njit(parallel=True, cache=True)
def _cast(scene, args, o, d, t, any_hit, geom_base, prim, geom, uu, vv, tf, out):  # noqa: ANN001, ANN202
    """Every ray ``i`` on every core: :func:`_cast_run`'s runs (blocks of :data:`_BLOCK`
    rays dealt out in turn)."""
    n = o.shape[0]
    blocks = (n + _BLOCK - 1) // _BLOCK
    runs = min(blocks, _RUNS)
    for c in prange(runs):
        _cast_run(np.int64(c), runs, scene, args, o, d, t, any_hit, geom_base, prim, geom, uu,
                  vv, tf, out)  # fmt: skip
