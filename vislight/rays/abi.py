"""Embree 4's C ABI as vislight uses it: the shared library, one ``RTCRayHit`` and the
ray packets ``RTCRayHit4`` / ``RTCRayHit8`` / ``RTCRayHit16``.

:func:`library` finds and loads ``libembree4`` (the one the ``embreex`` wheel ships,
``embreex.libs``, else the system's) with ``RTLD_GLOBAL``, so that the kernels compiled at
install time (:mod:`vislight.rays.aot`) and numba's (:mod:`._rtc_jit`, after
:func:`jit_symbols`) call its ray queries by name. The constants are the 32-bit words of an
``RTCRayHit`` (``rtcore_ray.h``), Embree's enumerations and the ray masks. A packet of
``W`` rays (``RTCRayHitW``) is the same 21 fields, each an array of ``W`` words
(structure of arrays): field ``F`` of lane ``l`` is word ``F * W + l``, the packet aligned
to ``4 W`` bytes (:data:`PACKET_ALIGN`), with an ``int`` valid mask of ``W`` words beside
it (-1: lane cast, 0: lane ignored). Both
:mod:`.rtc` (scenes and queries over arrays) and the compiled kernels read them here.

Examples
--------
>>> from vislight.rays import abi
>>> bool(abi.library().rtcNewScene), abi._TFAR
(True, 8)
"""

from __future__ import annotations

import ctypes
import ctypes.util
import glob
import os
import sys
import threading
from typing import Any

__all__ = ["MASK_SEEN", "MASK_SHADOW", "PACKET_ALIGN", "PACKET_WIDTHS", "jit_symbols", "library"]

# --- one RTCRayHit (rtcore_ray.h), in 32-bit words ----------------------------------
# ray: org_x, org_y, org_z, tnear, dir_x, dir_y, dir_z, time, tfar, mask, id, flags;
# hit: Ng_x, Ng_y, Ng_z, u, v, primID, geomID, instID[1], instPrimID[1].
_TFAR, _MASK, _U, _V, _PRIM, _GEOM, _INST = 8, 9, 15, 16, 17, 18, 19
#: Words of one ray and hit (a packet of ``W`` has ``W`` times as many).
_WORDS = 21
#: The packet widths of Embree's packet queries (``rtcIntersect4/8/16``,
#: ``rtcOccluded4/8/16``) and the alignment in bytes each needs (``RTC_ALIGN`` in
#: ``rtcore_ray.h``: the packet and its valid mask alike).
PACKET_WIDTHS = (4, 8, 16)
PACKET_ALIGN = {4: 16, 8: 32, 16: 64}
#: ``RTC_DEVICE_PROPERTY_NATIVE_RAY4/8/16_SUPPORTED`` (rtcore_device.h) by width.
_PROPERTY_NATIVE = {4: 32, 8: 33, 16: 34}
#: Embree's "no geometry" (RTC_INVALID_GEOMETRY_ID).
_INVALID = 0xFFFFFFFF
#: Rays in a block: a thread casts a block's rays in order (neighbouring pixels: Embree
#: finds the same BVH nodes in cache), and the threads take blocks in turn, so that the
#: costly and cheap parts of an image are shared out evenly.
_BLOCK = 1024
#: Interleaved runs of blocks (the ``prange`` iterations).
_RUNS = 16

# Embree 4 enumerations (rtcore_geometry.h, rtcore_buffer.h, rtcore_ray.h).
GEOMETRY_TRIANGLE, SPHERE_POINT, ORIENTED_DISC_POINT, ROUND_LINEAR_CURVE = 0, 50, 52, 16
_BUFFER_INDEX, _BUFFER_VERTEX, _BUFFER_NORMAL = 0, 1, 3
_FORMAT_UINT, _FORMAT_UINT3, _FORMAT_FLOAT3, _FORMAT_FLOAT4 = 0x5001, 0x5003, 0x9003, 0x9004
_QUERY_COHERENT = 1 << 16
_SCENE_ROBUST = 1 << 2
_FEATURES_ALL = 0xFFFFFFFF
#: Ray and geometry masks (Embree skips a geometry whose mask shares no bit with the
#: ray's): shadow rays carry :data:`MASK_SHADOW`; a geometry that casts no shadow
#: (``vl.set_material(actor, casts_shadows=False)``) has :data:`MASK_SEEN` alone, so
#: that the eye's rays (every bit) still meet it and shadow rays pass through it.
MASK_SHADOW, MASK_SEEN = 0x1, 0x2

#: Embree's ray queries that compiled kernels call by name.
_QUERIES = tuple(f"rtc{q}{w}" for w in (1, *PACKET_WIDTHS) for q in ("Intersect", "Occluded"))

_LIB: Any = None
_JIT_KNOWN = False  # whether numba's linker knows Embree's ray queries
_LOCK = threading.Lock()


def _find_library() -> str | None:
    try:
        import embreex
    except ImportError:  # pragma: no cover - embreex is a dependency
        found: list[str] = []
    else:
        libs = os.path.join(os.path.dirname(embreex.__file__), os.pardir, "embreex.libs")
        found = sorted(glob.glob(os.path.join(libs, "libembree4*.so*")))
        found += sorted(glob.glob(os.path.join(os.path.dirname(embreex.__file__), "libembree4*")))
    if found:
        return found[0]
    return ctypes.util.find_library("embree4")


def library() -> Any:
    """The loaded ``libembree4`` (``ctypes.CDLL``), its ray queries known to numba.

    Raises ``RuntimeError`` naming where it looked when there is none.

    Examples
    --------
    >>> from vislight.rays import abi
    >>> bool(abi.library().rtcNewScene)
    True
    """
    global _LIB
    if _LIB is not None:
        return _LIB
    with _LOCK:
        if _LIB is not None:
            return _LIB
        path = _find_library()
        if path is None:
            raise RuntimeError(
                "Embree 4 not found: vislight needs the libembree4 of the 'embreex' wheel "
                "(pip install embreex) or a system libembree4"
            )
        # RTLD_GLOBAL: the kernels compiled ahead of time (vislight._aot) find Embree's
        # queries by name when they load
        lib = ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)
        vp, c_int, c_uint, c_size = ctypes.c_void_p, ctypes.c_int, ctypes.c_uint, ctypes.c_size_t
        for name, res, args in (
            ("rtcNewDevice", vp, [ctypes.c_char_p]),
            ("rtcGetDeviceError", c_int, [vp]),
            ("rtcGetDeviceProperty", ctypes.c_ssize_t, [vp, c_int]),
            ("rtcNewScene", vp, [vp]),
            ("rtcCommitScene", None, [vp]),
            ("rtcSetSceneFlags", None, [vp, c_int]),
            ("rtcReleaseScene", None, [vp]),
            ("rtcNewGeometry", vp, [vp, c_int]),
            ("rtcSetNewGeometryBuffer", vp, [vp, c_int, c_uint, c_int, c_size, c_size]),
            ("rtcCommitGeometry", None, [vp]),
            ("rtcAttachGeometry", c_uint, [vp, vp]),
            ("rtcReleaseGeometry", None, [vp]),
            ("rtcSetGeometryMask", None, [vp, c_uint]),
        ):
            fn = getattr(lib, name)
            fn.restype, fn.argtypes = res, args
        _LIB = lib
    if not _JIT_KNOWN and "llvmlite.binding" in sys.modules:
        jit_symbols()
    return _LIB


def jit_symbols() -> None:
    """Make Embree's ray queries (one ray, packets of 4, 8 and 16) known to numba's linker
    (once; numba must be imported).

    Called where a numba kernel could compile or load from its cache: on importing
    :mod:`._rtc_jit`, and by :func:`library` and :func:`query_arguments` once numba
    is loaded (a kernel's cached code names ``rtcIntersect1`` without compiling).
    """
    global _JIT_KNOWN
    import llvmlite.binding as llvm

    lib = library()
    with _LOCK:
        if not _JIT_KNOWN:
            for name in _QUERIES:
                llvm.add_symbol(name, ctypes.cast(getattr(lib, name), ctypes.c_void_p).value)
            _JIT_KNOWN = True
