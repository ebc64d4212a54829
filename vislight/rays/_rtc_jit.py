"""Embree's ray queries for numba kernels: the building blocks of :mod:`.rtc`'s compiled code.

``rtcIntersect1`` and ``rtcOccluded1`` are declared to numba as external functions
(:data:`intersect1`, :data:`occluded1`) resolved by name in the library that
:func:`.rtc.library` loaded, so that a kernel compiled with ``parallel=True,
cache=True`` makes its rays, calls Embree and uses the hits in one pass on every core
(Embree's queries are thread-safe on a committed scene). :func:`single` and
:func:`set_single` are one ``RTCRayHit`` (``rtcore_ray.h``). :func:`_cast_run` is one
run of :func:`_cast`'s blocks: the part :mod:`vislight.kernel.aot` compiles ahead of time.

Packets: ``rtcIntersect4/8/16`` and ``rtcOccluded4/8/16`` (:data:`intersect4`,
:data:`intersect8`, :data:`intersect16`; :func:`occluded4`, :func:`occluded8`,
:func:`occluded16`, shadow rays as :func:`occluded1`; :func:`intersect_packet` and
:func:`occluded_packet` by width), called with Embree's arguments
``(valid, scene, rayhit, args)`` as addresses; :func:`packet` is one aligned
``RTCRayHitW`` with its valid mask, :func:`set_lane` one of its rays, :func:`clear_lanes`
every lane invalid, :func:`lane_hit` a lane's hit as the ray alone would have it. A
packet's hits are those of its rays cast one by one, to the bit, except where a ray
meets two triangles at the same ``t`` (a shared edge): with the coherent flag Embree may
then report the other one, which :func:`lane_hit` settles by casting that ray alone
(``tests/test_packets.py``; docs/benchmarks.md, "Ray packets").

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
    _WORDS,
    MASK_SHADOW,
)  # fmt: skip

__all__ = [
    "clear_lanes",
    "intersect1",
    "intersect4",
    "intersect8",
    "intersect16",
    "intersect_packet",
    "lane_hit",
    "occluded1",
    "occluded4",
    "occluded8",
    "occluded16",
    "occluded_packet",
    "packet",
    "set_lane",
    "set_single",
    "single",
]

_SIG1 = types.void(types.intp, types.intp, types.intp)
#: ``rtcIntersect1(scene, rayhit, args)`` for numba kernels (addresses as integers).
intersect1 = types.ExternalFunction("rtcIntersect1", _SIG1)
#: Embree's own ``rtcOccluded1`` (every geometry the ray's mask names).
_occluded1 = types.ExternalFunction("rtcOccluded1", _SIG1)


@intrinsic
def _store_word(typingctx, at, value):  # noqa: ANN001, ANN202, ARG001
    """Write ``value`` as a uint32 at address ``at``."""

    def codegen(context, builder, signature, args):  # noqa: ANN001, ANN202, ARG001
        i32 = ir.IntType(32)
        where = context.cast(builder, args[0], signature.args[0], types.intp)
        word = context.cast(builder, args[1], signature.args[1], types.uint32)
        builder.store(word, builder.inttoptr(where, i32.as_pointer()))
        return context.get_dummy_value()

    return types.void(at, value), codegen


@njit(cache=True, inline="always")
def occluded1(scene, ray, args):  # noqa: ANN001, ANN201
    """``rtcOccluded1(scene, ray, args)`` as a shadow ray, for numba kernels (addresses
    as integers): the ray's mask is set to :data:`.rtc.MASK_SHADOW` first, so that objects
    that cast no shadow are passed through. Every occlusion query of vislight is a
    shadow ray (the shader's and the ray tracer's)."""
    _store_word(ray + 4 * _MASK, MASK_SHADOW)  # the RTCRay's mask word
    _occluded1(scene, ray, args)


_SIGN = types.void(types.intp, types.intp, types.intp, types.intp)
#: ``rtcIntersect4/8/16(valid, scene, rayhit, args)`` for numba kernels (addresses).
intersect4 = types.ExternalFunction("rtcIntersect4", _SIGN)
intersect8 = types.ExternalFunction("rtcIntersect8", _SIGN)
intersect16 = types.ExternalFunction("rtcIntersect16", _SIGN)
_occluded4 = types.ExternalFunction("rtcOccluded4", _SIGN)
_occluded8 = types.ExternalFunction("rtcOccluded8", _SIGN)
_occluded16 = types.ExternalFunction("rtcOccluded16", _SIGN)


@njit(cache=True, inline="always")
def _shadow_masks(ray, width):  # noqa: ANN001, ANN202
    """Every lane's ``mask`` word of the packet at ``ray`` set to :data:`MASK_SHADOW`."""
    for lane in range(width):
        _store_word(ray + 4 * (_MASK * width + lane), MASK_SHADOW)


@njit(cache=True, inline="always")
def occluded4(valid, scene, ray, args):  # noqa: ANN001, ANN201
    """``rtcOccluded4(valid, scene, ray, args)`` as shadow rays (:func:`occluded1`):
    a lane's ``tfar`` becomes ``-inf`` where it is occluded."""
    _shadow_masks(ray, 4)
    _occluded4(valid, scene, ray, args)


@njit(cache=True, inline="always")
def occluded8(valid, scene, ray, args):  # noqa: ANN001, ANN201
    """``rtcOccluded8`` as shadow rays (:func:`occluded4`)."""
    _shadow_masks(ray, 8)
    _occluded8(valid, scene, ray, args)


@njit(cache=True, inline="always")
def occluded16(valid, scene, ray, args):  # noqa: ANN001, ANN201
    """``rtcOccluded16`` as shadow rays (:func:`occluded4`)."""
    _shadow_masks(ray, 16)
    _occluded16(valid, scene, ray, args)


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


@njit(cache=True, inline="always")
def packet(width):  # noqa: ANN001, ANN201
    """One ``RTCRayHitW`` of ``width`` lanes (4, 8 or 16) and its valid mask, aligned as
    Embree needs (:data:`.abi.PACKET_ALIGN`; 64 bytes here): float and uint32 views of its
    ``21 width`` words (field ``F`` of lane ``l`` at ``F * width + l``), its address,
    the int32 valid words (all 0: no lane) and their address."""
    size = _WORDS * width * 4  # a multiple of the alignment: the mask follows, aligned
    raw = np.zeros(size + width * 4 + 64, np.uint8)
    off = (64 - raw.ctypes.data % 64) % 64
    words = raw[off : off + size]
    valid = raw[off + size : off + size + width * 4]
    base = raw.ctypes.data + off
    return words.view(np.float32), words.view(np.uint32), base, valid.view(np.int32), base + size


@njit(cache=True, inline="always")
def set_lane(f, u, valid, width, lane, ox, oy, oz, dx, dy, dz, tfar):  # noqa: ANN001, ANN201
    """Lane ``lane`` of a :func:`packet`: one ray as :func:`set_single` (origin,
    direction, ``tnear = 0``, ``tfar``, no hit yet), marked valid."""
    f[lane] = ox
    f[width + lane] = oy
    f[2 * width + lane] = oz
    f[3 * width + lane] = 0.0
    f[4 * width + lane] = dx
    f[5 * width + lane] = dy
    f[6 * width + lane] = dz
    f[7 * width + lane] = 0.0
    f[_TFAR * width + lane] = tfar
    u[_MASK * width + lane] = _INVALID
    u[(_MASK + 1) * width + lane] = 0  # id
    u[(_MASK + 2) * width + lane] = 0  # flags
    u[_GEOM * width + lane] = _INVALID
    u[_INST * width + lane] = _INVALID
    valid[lane] = -1


@njit(cache=True, inline="always")
def clear_lanes(valid):  # noqa: ANN001, ANN201
    """Every lane of a :func:`packet` invalid (Embree neither reads nor writes it)."""
    for lane in range(valid.shape[0]):
        valid[lane] = 0


#: Barycentric distance from a triangle's edge within which a packet's hit is cast again
#: alone (:func:`lane_hit`): where a ray meets two triangles at one ``t`` (their shared
#: edge, a vertex), Embree reports the first it visits, and a coherent packet visits the
#: BVH in another order than its rays alone (the other triangle, its ``u``, ``v``).
EDGE = np.float32(2.0**-16)


@njit(cache=True, inline="always")
def lane_hit(pf, pu, width, lane, tfar, f, fu, addr, scene, args):  # noqa: ANN001, ANN201
    """The nearest hit of lane ``lane`` of an intersected :func:`packet` (``pf``,
    ``pu``), written into the single ``RTCRayHit`` ``f``, ``fu`` at ``addr`` (its
    ``tfar``, ``u``, ``v``, ``primID``, ``geomID``) as if the ray had been cast alone
    (:func:`set_single`, :data:`intersect1` with ``args``): a hit within :data:`EDGE` of
    an edge of its triangle is cast again alone, from the lane's ray (``tfar``: the
    ``tfar`` it was cast with); every other hit is the single ray's to the bit
    (``tests/test_packets.py``)."""
    g = pu[_GEOM * width + lane]
    uu = pf[_U * width + lane]
    vv = pf[_V * width + lane]
    if g != _INVALID and (uu < EDGE or vv < EDGE or np.float32(1.0) - uu - vv < EDGE):
        k = lane
        set_single(f, fu, pf[k], pf[width + k], pf[2 * width + k], pf[4 * width + k],
                   pf[5 * width + k], pf[6 * width + k], tfar)  # fmt: skip
        intersect1(scene, addr, args)
        return
    f[_TFAR] = pf[_TFAR * width + lane]
    f[_U] = uu
    f[_V] = vv
    fu[_PRIM] = pu[_PRIM * width + lane]
    fu[_GEOM] = g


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


@njit(cache=True, inline="always")
def intersect_packet(width, valid, scene, ray, args):  # noqa: ANN001, ANN202
    """``rtcIntersect4/8/16(valid, scene, ray, args)`` by ``width`` (a constant where the
    kernel is compiled: one call left)."""
    if width == 4:
        intersect4(valid, scene, ray, args)
    elif width == 8:
        intersect8(valid, scene, ray, args)
    else:
        intersect16(valid, scene, ray, args)


@njit(cache=True, inline="always")
def occluded_packet(width, valid, scene, ray, args):  # noqa: ANN001, ANN202
    """:func:`occluded4`, :func:`occluded8` or :func:`occluded16` by ``width``."""
    if width == 4:
        occluded4(valid, scene, ray, args)
    elif width == 8:
        occluded8(valid, scene, ray, args)
    else:
        occluded16(valid, scene, ray, args)


@njit(parallel=True, cache=True)
def _cast_packets(
    scene, args, o, d, t, any_hit, width, lanes, exact, geom_base, prim, geom, uu, vv, tf, out
):  # noqa: ANN001, ANN202
    """:func:`_cast` in packets: rays ``p width ... (p + 1) width - 1`` are packet ``p``
    (``width`` 4, 8 or 16; the ray count a multiple of it), ray ``i`` a valid lane where
    ``lanes[i]`` (the outputs of the others are left as they are; ``geom_base`` as in
    :func:`_cast_run`; ``exact``: each hit through :func:`lane_hit`, the single ray's
    to the bit, else the packet's as Embree gives it); packets in blocks of
    :data:`_BLOCK` rays dealt out to the cores in turn, as :func:`_cast`."""
    n = o.shape[0]
    blocks = (n + _BLOCK - 1) // _BLOCK
    runs = min(blocks, _RUNS)
    per = _BLOCK // width
    for c in prange(runs):
        f, u, addr, valid, vaddr = packet(width)
        f1, u1, addr1 = single()
        for b in range(c, blocks, runs):
            for p in range(b * per, min(n // width, (b + 1) * per)):
                clear_lanes(valid)
                some = False
                for lane in range(width):
                    i = p * width + lane
                    if lanes[i]:
                        set_lane(f, u, valid, width, lane, o[i, 0], o[i, 1], o[i, 2], d[i, 0],
                                 d[i, 1], d[i, 2], t[i])  # fmt: skip
                        some = True
                if not some:
                    continue
                if any_hit:
                    occluded_packet(width, vaddr, scene, addr, args)
                    for lane in range(width):
                        i = p * width + lane
                        if lanes[i]:
                            out[i] = f[_TFAR * width + lane] < 0.0
                    continue
                intersect_packet(width, vaddr, scene, addr, args)
                for lane in range(width):
                    i = p * width + lane
                    if not lanes[i]:
                        continue
                    if exact:
                        lane_hit(f, u, width, lane, t[i], f1, u1, addr1, scene, args)
                    else:  # the packet's hit as it is
                        f1[_TFAR] = f[_TFAR * width + lane]
                        f1[_U] = f[_U * width + lane]
                        f1[_V] = f[_V * width + lane]
                        u1[_PRIM] = u[_PRIM * width + lane]
                        u1[_GEOM] = u[_GEOM * width + lane]
                    g = u1[_GEOM]
                    if g == _INVALID:
                        prim[i] = -1
                        geom[i] = -1
                    else:
                        prim[i] = geom_base[g] + u1[_PRIM]
                        geom[i] = g
                    uu[i] = f1[_U]
                    vv[i] = f1[_V]
                    tf[i] = f1[_TFAR]
