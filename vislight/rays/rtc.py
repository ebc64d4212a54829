"""Embree 4 through its public C API: scenes built here, rays cast from compiled code.

The ray tracer and the shader backend's shadow pass cast millions of rays a frame. This
module gives them Embree without a Python call per batch:

- :class:`RtcScene`: an Embree scene made with Embree's C API (``rtcNewScene``,
  ``rtcNewGeometry``, ``rtcSetNewGeometryBuffer``, ``rtcCommitScene``): triangles,
  spheres, ray-facing discs and round linear curves, each buffer filled with one copy;
  robust (watertight) mode, as embreex's scenes.
- Rays cast from compiled kernels: ``rtcIntersect1`` and ``rtcOccluded1`` called by
  name from numba kernels (:mod:`._rtc_jit`: ``intersect1``, ``occluded1``, ``single``,
  ``set_single``, loaded on first use through this module's attributes) and from the
  kernels compiled ahead of time (:mod:`vislight.kernel.aot`), which find them in the
  library loaded here with ``RTLD_GLOBAL``. ``import vislight.rays.rtc`` loads no numba.
- Packets of 4, 8 or 16 rays the same way: ``rtcIntersect4/8/16`` and
  ``rtcOccluded4/8/16`` (``intersect4``, ``intersect8``, ``intersect16``, ``occluded4``,
  ``occluded8``, ``occluded16``, ``intersect_packet``, ``occluded_packet``, ``packet``,
  ``set_lane``, ``clear_lanes``, ``lane_hit``).
- :func:`nearest` and :func:`occluded`: the two queries over arrays of rays.

Measured (docs/benchmarks.md, "Ray packets"): the hits are bit-identical to embreex's
``run()``, and a packet's (through ``lane_hit``) to the same rays cast one by one.

The library is the ``libembree4`` that the ``embreex`` wheel ships (``embreex.libs``),
else the system's; only Embree's documented C API is called (``rtcore.h``), no private
object layout of a binding.

Examples
--------
>>> import numpy as np
>>> from vislight.rays import rtc
>>> scene = rtc.RtcScene()
>>> scene.add_triangles(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32),
...                     np.array([[0, 1, 2]], np.uint32))
0
>>> scene.commit()
>>> o = np.array([[0.2, 0.2, 1.0], [2.0, 2.0, 1.0]], np.float32)
>>> d = np.array([[0, 0, -1.0], [0, 0, -1.0]], np.float32)
>>> hits = rtc.nearest(scene, o, d, np.full(2, np.inf, np.float32))
>>> hits.prim.tolist(), hits.tfar[:1].round(6).tolist()  # float32: the ISA's last bit
([0, -1], [1.0])
>>> rtc.occluded(scene, o, d, np.full(2, 10.0, np.float32)).tolist()
[True, False]
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys
import threading
import weakref
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from vislight.rays import abi
from vislight.rays.abi import (  # noqa: F401 - re-exported: rtc's names
    _BLOCK,
    _BUFFER_INDEX,
    _BUFFER_NORMAL,
    _BUFFER_VERTEX,
    _FEATURES_ALL,
    _FORMAT_FLOAT3,
    _FORMAT_FLOAT4,
    _FORMAT_UINT,
    _FORMAT_UINT3,
    _GEOM,
    _INST,
    _INVALID,
    _MASK,
    _PRIM,
    _QUERY_COHERENT,
    _RUNS,
    _SCENE_ROBUST,
    _TFAR,
    _U,
    _V,
    _WORDS,
    GEOMETRY_TRIANGLE,
    MASK_SEEN,
    MASK_SHADOW,
    ORIENTED_DISC_POINT,
    PACKET_ALIGN,
    PACKET_WIDTHS,
    ROUND_LINEAR_CURVE,
    SPHERE_POINT,
    jit_symbols,
    library,
)

__all__ = [
    "Hits",
    "RtcScene",
    "cast",
    "jit_symbols",
    "library",
    "native_packet",
    "nearest",
    "occluded",
]

#: What :mod:`._rtc_jit` defines for numba kernels (numba is imported on their first use).
_JIT_NAMES = (
    "intersect1", "occluded1", "single", "set_single", "_cast", "_cast_run",
    "intersect4", "intersect8", "intersect16", "occluded4", "occluded8", "occluded16",
    "packet", "set_lane", "clear_lanes", "lane_hit", "EDGE", "intersect_packet",
    "occluded_packet", "_cast_packets",
)  # fmt: skip

_LOCK = threading.Lock()
_DEVICE: int | None = None


def __getattr__(name: str) -> Any:
    """The numba building blocks (:data:`_JIT_NAMES`), loaded from :mod:`._rtc_jit`."""
    if name in _JIT_NAMES:
        from vislight.rays import _rtc_jit

        return getattr(_rtc_jit, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _device() -> int:
    """The process's one Embree device (made on first use, never released)."""
    global _DEVICE
    lib = library()
    with _LOCK:
        if _DEVICE is None:
            # Embree's default device built BVHs on one thread here (318k triangles: 0.083 s
            # wall = CPU); naming the cores builds on all of them (0.044 s wall).
            config = f"threads={max(1, os.cpu_count() or 1)}".encode()
            dev = lib.rtcNewDevice(config)
            if not dev:
                raise RuntimeError("Embree could not create a device (rtcNewDevice)")
            _DEVICE = dev
    return _DEVICE


def native_packet() -> int:
    """The widest ray packet Embree traces natively on this CPU (16 with AVX-512, 8 with
    AVX2, else 4; ``RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED`` ...): a wider packet is
    traced as single rays inside Embree. Where there is no Embree to ask (a build that
    compiles the kernels ahead of time without it): 8, AVX2's width.

    Examples
    --------
    >>> from vislight.rays import rtc
    >>> rtc.native_packet() in (4, 8, 16)
    True
    """
    try:
        lib = library()
    except RuntimeError:
        return 8
    for width in sorted(abi._PROPERTY_NATIVE, reverse=True):
        if lib.rtcGetDeviceProperty(_device(), abi._PROPERTY_NATIVE[width]) == 1:
            return width
    return 4


def _check(lib: Any, what: str) -> None:
    code = lib.rtcGetDeviceError(_device())
    if code:
        raise RuntimeError(f"Embree error {code} in {what}")


#: Query arguments (RTCIntersectArguments / RTCOccludedArguments: flags, feature mask,
#: context, filter, intersect, minWidthDistanceFactor): the flags 'coherent' for rays
#: from one eye through neighbouring pixels, 'incoherent' for the rest.
_ARGS = {
    name: np.zeros(6, dtype=np.uint64) for name in ("coherent", "incoherent")
}  # fmt: skip
for _name, _flags in (("coherent", _QUERY_COHERENT), ("incoherent", 0)):
    _ARGS[_name].view(np.uint32)[:2] = (_flags, _FEATURES_ALL)


def query_arguments(coherent: bool) -> int:
    """Address of the Embree query arguments, coherent rays or not (kept alive here).

    Where numba is loaded, :mod:`._rtc_jit` is imported here, before the kernel these
    arguments are for compiles: imported for the first time while numba compiles a
    kernel that calls ``rtc.occluded1`` (found through this module's ``__getattr__``),
    it left the inlined function's names undefined (a ``NameError`` of its intrinsic).
    """
    if "llvmlite.binding" in sys.modules:
        if not abi._JIT_KNOWN:
            jit_symbols()
        from vislight.rays import _rtc_jit  # noqa: F401
    return int(_ARGS["coherent" if coherent else "incoherent"].ctypes.data)


class RtcScene:
    """An Embree scene, built with Embree's C API and released with this object.

    Add geometries, then :meth:`commit` (builds the BVH) before casting rays; the geometry
    IDs are 0, 1, ... in the order added. :attr:`handle` is the ``RTCScene`` address for
    numba kernels.
    """

    def __init__(self) -> None:
        lib = library()
        handle = lib.rtcNewScene(_device())
        if not handle:
            raise RuntimeError("Embree could not create a scene (rtcNewScene)")
        self.handle: int = int(handle)
        # Robust (watertight) traversal and intersection: no ray slips through the shared
        # edge of two triangles (without it, pixel rays along the diagonals of an
        # axis-aligned plane seen head-on miss it). embreex's scenes are robust too:
        # the hits are bit-identical to its run() (tests/test_rtc.py).
        lib.rtcSetSceneFlags(handle, _SCENE_ROBUST)
        self.n_geometries = 0
        self.committed = False
        self._release = weakref.finalize(self, lib.rtcReleaseScene, handle)

    def _geometry(
        self, kind: int, buffers: list[tuple[int, int, int, NDArray]], mask: int | None = None
    ) -> int:
        if self.committed:
            raise RuntimeError("an Embree scene takes no geometry after commit()")
        lib = library()
        geom = lib.rtcNewGeometry(_device(), kind)
        if not geom:
            raise RuntimeError(f"Embree could not create a geometry of type {kind}")
        try:
            for slot, fmt, dtype_size, data in buffers:
                rows = int(data.shape[0])
                width = int(data.shape[1]) if data.ndim == 2 else 1
                ptr = lib.rtcSetNewGeometryBuffer(geom, slot, 0, fmt, dtype_size * width, rows)
                if not ptr and rows:
                    raise MemoryError(f"Embree could not allocate a buffer of {rows} rows")
                if rows:
                    ctype = ctypes.c_float if fmt & 0x9000 == 0x9000 else ctypes.c_uint32
                    out = np.ctypeslib.as_array((ctype * (rows * width)).from_address(ptr))
                    out.reshape(data.shape)[...] = data  # one copy (and cast) per buffer
            if mask is not None:
                lib.rtcSetGeometryMask(geom, mask)
            lib.rtcCommitGeometry(geom)
            gid = int(lib.rtcAttachGeometry(self.handle, geom))
        finally:
            lib.rtcReleaseGeometry(geom)  # the scene holds it
        _check(lib, "adding a geometry")
        self.n_geometries += 1
        return gid

    def add_triangles(
        self, vertices: NDArray, triangles: NDArray, *, casts_shadows: bool = True
    ) -> int:
        """Attach a triangle mesh: ``vertices`` ``(N, 3)``, ``triangles`` ``(M, 3)`` indices.

        Vertices are stored as float32 (rounded to nearest), indices as uint32.
        ``casts_shadows=False``: shadow rays (:func:`occluded`, a kernel's ray with
        :data:`MASK_SHADOW`) pass through it; the eye's rays still meet it.
        """
        v = np.asarray(vertices)
        t = np.asarray(triangles)
        return self._geometry(
            GEOMETRY_TRIANGLE,
            [(_BUFFER_VERTEX, _FORMAT_FLOAT3, 4, v.reshape(-1, 3)),
             (_BUFFER_INDEX, _FORMAT_UINT3, 4, t.reshape(-1, 3))],
            None if casts_shadows else MASK_SEEN,
        )  # fmt: skip

    def add_points(
        self,
        kind: int,
        xyzr: NDArray,
        normals: NDArray | None = None,
        *,
        casts_shadows: bool = True,
    ) -> int:
        """Attach spheres (``SPHERE_POINT``) or oriented discs (``ORIENTED_DISC_POINT``):
        ``xyzr`` ``(N, 4)`` centres and radii, ``normals`` ``(N, 3)`` for discs
        (``casts_shadows`` as in :meth:`add_triangles`)."""
        bufs = [(_BUFFER_VERTEX, _FORMAT_FLOAT4, 4, np.asarray(xyzr))]
        if normals is not None:
            bufs.append((_BUFFER_NORMAL, _FORMAT_FLOAT3, 4, np.asarray(normals)))
        return self._geometry(kind, bufs, None if casts_shadows else MASK_SEEN)

    def add_curves(self, xyzr: NDArray, first: NDArray, *, casts_shadows: bool = True) -> int:
        """Attach round linear curves: vertices ``xyzr`` ``(N, 4)``; segment ``k`` joins
        vertices ``first[k]`` and ``first[k] + 1`` (``casts_shadows`` as in
        :meth:`add_triangles`)."""
        return self._geometry(
            ROUND_LINEAR_CURVE,
            [(_BUFFER_VERTEX, _FORMAT_FLOAT4, 4, np.asarray(xyzr)),
             (_BUFFER_INDEX, _FORMAT_UINT, 4, np.asarray(first))],
            None if casts_shadows else MASK_SEEN,
        )  # fmt: skip

    def commit(self) -> None:
        """Build the acceleration structure (``rtcCommitScene``)."""
        lib = library()
        lib.rtcCommitScene(self.handle)
        _check(lib, "rtcCommitScene")
        self.committed = True


class Hits(NamedTuple):
    """Nearest hits of rays: ``prim`` (global element index, -1 on a miss), ``geom``
    (Embree geometry ID, -1 on a miss), barycentric ``u``, ``v`` and the distance ``tfar``."""

    prim: NDArray[np.int64]
    geom: NDArray[np.int32]
    u: NDArray[np.float32]
    v: NDArray[np.float32]
    tfar: NDArray[np.float32]


#: Empty outputs of the query :func:`_cast` is not asked for.
_NO_BASE = np.zeros(0, np.int64)
_NO_FLOATS = np.zeros(0, np.float32)
_NO_FLAGS = np.zeros(0, np.bool_)


def _writable(a: NDArray) -> NDArray:
    """``a``, or a copy where it is read-only (a broadcast view, a caller's frozen array):
    the kernels compiled at install take numba's mutable arrays."""
    return a if a.flags.writeable else a.copy()


def _rays(o: NDArray, d: NDArray, tfar: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    o32 = _writable(np.ascontiguousarray(o, dtype=np.float32).reshape(-1, 3))
    d32 = _writable(np.ascontiguousarray(d, dtype=np.float32).reshape(-1, 3))
    t32 = _writable(np.ascontiguousarray(np.broadcast_to(tfar, (o32.shape[0],)), dtype=np.float32))
    if d32.shape != o32.shape:
        raise ValueError(f"ray origins {o32.shape} and directions {d32.shape} differ in shape")
    return o32, d32, t32


def nearest(
    scene: RtcScene,
    o: NDArray,
    d: NDArray,
    tfar: NDArray,
    *,
    geom_base: NDArray | None = None,
    coherent: bool = False,
) -> Hits:
    """The first hit of each ray ``o + t d``, ``0 <= t <= tfar`` (every core).

    ``geom_base[g]`` is added to the primitive index of a hit on geometry ``g`` (a global
    element index over several geometries; default 0). ``coherent``: the rays come from
    one eye through neighbouring pixels (Embree's coherent traversal).
    """
    if not scene.committed:
        raise RuntimeError("commit() the Embree scene before casting rays")
    o32, d32, t32 = _rays(o, d, tfar)
    n = o32.shape[0]
    base = np.zeros(max(1, scene.n_geometries), np.int64) if geom_base is None else geom_base
    out = Hits(
        np.empty(n, np.int64), np.empty(n, np.int32), np.empty(n, np.float32),
        np.empty(n, np.float32), np.empty(n, np.float32),
    )  # fmt: skip
    if n:
        cast(scene.handle, query_arguments(coherent), o32, d32, t32, False,
             np.ascontiguousarray(base, dtype=np.int64), *out, _NO_FLAGS)  # fmt: skip
    return out


def occluded(scene: RtcScene, o: NDArray, d: NDArray, tfar: NDArray) -> NDArray[np.bool_]:
    """Whether each segment ``o + t d``, ``0 <= t <= tfar``, meets anything (any hit)
    that casts shadows (a shadow ray: geometries added with ``casts_shadows=False``
    are passed through)."""
    if not scene.committed:
        raise RuntimeError("commit() the Embree scene before casting rays")
    o32, d32, t32 = _rays(o, d, tfar)
    out = np.empty(o32.shape[0], dtype=np.bool_)
    if out.size:
        none = np.empty(0, np.int32)
        cast(scene.handle, query_arguments(False), o32, d32, t32, True, _NO_BASE,
             np.empty(0, np.int64), none, _NO_FLOATS, _NO_FLOATS, _NO_FLOATS, out)  # fmt: skip
    return out


def cast(*args: Any) -> None:
    """Embree's queries over arrays of rays (:func:`._rtc_jit._cast`'s arguments): the
    kernel compiled ahead of time where :mod:`vislight.kernel.aot` has it, else numba's."""
    from vislight.rays import aot

    n = args[2].shape[0]
    blocks = (n + _BLOCK - 1) // _BLOCK
    runs = min(blocks, _RUNS)
    if aot.run("cast_run", runs, (runs, *args)):  # each run's call: (run, runs, *args)
        return
    from vislight.rays import _rtc_jit

    _rtc_jit._cast(*args)
