"""Kernels compiled ahead of time: numba's code, built when vislight is installed.

The shader backend's shadow pass and Embree's array queries are numba functions
(:mod:`vislight.shadows._kernels_jit`, :mod:`vislight.rays._rtc_jit`). ``pip install``
compiles the serial ones among them ahead of time with ``numba.pycc`` into two extension
modules, ``vislight.rays._aot`` and ``vislight.rays._aot_tracer`` (:data:`MODULES`, built
at once in two processes by ``setup.py``; the functions and their types are
:data:`EXPORTS`). It needs neither numba nor a compiler to load (a few milliseconds), so
that a new process's first shadowed figure pays neither numba's start (its import and
the initialisation of its code generator: about 1.2 s on 2 cores) nor, in a new
environment, the compilation (about 45 s): docs/performance.md, "Start-up".

The parallel loops of the numba kernels (``prange`` over runs of pixels, rays, points
or bands, each run one call of a serial function) become :func:`run`: the same serial
function called for every run, on a pool of Python threads (the exported functions
release the GIL). The runs write disjoint parts of the outputs in the same order, so
the results are those of the numba kernels, to the bit (``tests/test_aot.py``,
``tests/test_aot_tracer.py``).

Where the module is missing (a build without a C compiler), or an argument has a type
it was not compiled for, or ``VISLIGHT_KERNELS=jit`` is set, the callers fall back to
the numba kernels (compiled on first use and cached, as before).

Examples
--------
>>> from vislight.rays import aot
>>> sorted(aot.EXPORTS)[:2]
['cast_run', 'depth_fold_run']
>>> aot.matches(("i8", "f8[::1]"), (3, __import__("numpy").zeros(2)))
True
"""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np

__all__ = [
    "EXPORTS", "MODULES", "SOURCES", "available", "call", "map_calls", "matches", "module_of",
    "run", "source_digest", "threads",
]  # fmt: skip

_RUN = ("i8",)  # the run index every run function takes first
_FRAME = (  # run, runs, then frame_visibility's arguments
    "i8", "i8", "i8", "i8", "f8[:, ::1]", "i8", "i8", "f8[::1]", "i8[::1]", "i8[:, ::1]",
    "f8[:, ::1]", "f8[:, ::1]", "f8[:, ::1]", "i8[::1]", "b1[::1]", "b1[::1]", "f8[::1]",
    "b1", "b1", "f8[:, ::1]", "i8[::1]", "b1[::1]", "f8[:, ::1]", "f8[::1]", "f8[::1]",
    "f8[:, ::1]", "f8[:, ::1]", "i8[::1]", "f8", "f8[:, :, ::1]", "b1[::1]", "b1[::1]",
    "f8[:, ::1]", "f4[:, :, :, :, ::1]", "i8[::1]", "f8[:, ::1]", "b1", "i4[::1]", "f8[::1]",
    "i8[:, ::1]", "b1", "f4[:, ::1]", "b1[::1]", "b1[:, ::1]", "u1[::1]", "i8",
)  # fmt: skip
_TRACE = (  # run, then what the one-pass frame computes before its loop, then its arguments
    "i8", "i8", "i8", "i8", "b1", "b1", "f4", "i8", "i8", "i8", "i8", "i8",
    "i8", "i8", "i8", "f8[::1]", "f8[::1]", "f8[::1]", "f8[::1]", "i8", "i8", "i8",
    "f8[:, ::1]", "f8", "b1", "f8", "f8[:, ::1]", "b1", "f8", "f8[:, ::1]", "f8[::1]",
    "i8[::1]", "i8[:, ::1]", "f8[:, ::1]", "f8[:, ::1]", "f8[:, ::1]", "i8[::1]", "i8[:, ::1]",
    "f8[:, ::1]", "f8[:, ::1]", "f8[:, ::1]", "f8[:, ::1]", "f8[:, ::1]", "f8[:, :, ::1]",
    "f8[:, :, ::1]", "f8[:, :, ::1]", "b1[::1]", "f8[:, ::1]", "f8[:, ::1]", "f8[:, ::1]",
    "f8[:, ::1]", "b1", "b1", "f8", "f8", "i8", "b1", "f8[:, ::1]", "f8[::1]", "i8[:, ::1]",
    "f8[:, ::1]",
)  # fmt: skip
_M2, _V1, _I1, _F4, _U1 = "f8[:, ::1]", "f8[::1]", "i8[::1]", "f4[::1]", "u1[::1]"
#: The wavefront's passes (their ``_serial`` compilations), by their names there.
_WAVEFRONT = {
    "camera_rays": (_V1, _V1, _V1, _V1, "i8", "i8", "i8", _M2, "f8", "b1", "f8", _M2, _M2),
    "nearest": ("i8", "i8", _M2, _M2, _V1, _I1, _I1, _F4, _F4, _F4),
    "mesh_hits": (_I1, _F4, _F4, "i8[:, ::1]", _M2, _M2, _M2, "b1", _M2, _M2, _M2),
    "mesh_group": (_I1, _I1, _F4, _F4, _M2, "i8[:, ::1]", _M2, _M2, _M2, "b1", _I1, _F4, _F4,
                   _M2, _M2, _M2, _M2),
    "shadow_front": (_M2, _M2, _M2, "b1", "f8", "b1", _U1, _M2, "b1[:, ::1]", "b1[:, ::1]"),
    "shadow_rays": (_M2, _M2, _M2, _M2, "b1", "f8", "b1", _U1, _M2, "b1[:, ::1]", "i8[:, ::1]",
                    "b1",
                    _I1, _F4, _F4, "i8[:, ::1]", _M2, _M2, _V1, "f8", "f4[:, ::1]",
                    "f4[:, ::1]", _F4),
    "shadow_cast": (_M2, _M2, _M2, _M2, "b1", "f8", "b1", _U1, _M2, "b1", _I1, _F4, _F4,
                    "i8[:, ::1]", _M2, _M2, _V1, "f8", "i8", "i8", _V1, _M2, "i8[:, ::1]"),
    "shadow_visibility": ("b1[:, ::1]", "i8[:, ::1]", "b1[::1]", _V1, _M2),
    "accumulate": (_M2, _I1, "f8", _V1, _M2),
    "reflect_rays": (_M2, _M2, _M2, _M2, "b1[::1]", _I1, "f8", _M2, _M2),
}  # fmt: skip
#: The wavefront's passes that run on one thread only (their order is the result's).
_ONE_THREAD = {
    "sort_hits": (_I1, _I1, _I1, _I1),
    "accumulate_repeated": (_M2, _I1, _I1, "f8", _V1, _M2, _M2, "b1"),
}
#: Exported name: (module, function, argument types, return type), in numba's notation.
#: A run function's first argument is its run; the rest are what :func:`run` passes on.
EXPORTS: dict[str, tuple[str, str, tuple[str, ...], str]] = {
    "cast_run": (
        "vislight.rays._rtc_jit", "_cast_run",
        (*_RUN, "i8", "i8", "i8", "f4[:, ::1]", "f4[:, ::1]", "f4[::1]", "b1", "i8[::1]",
         "i8[::1]", "i4[::1]", "f4[::1]", "f4[::1]", "f4[::1]", "b1[::1]"),
        "void",
    ),
    "frame_run": ("vislight.shadows._kernels_jit", "_frame_run", _FRAME, "void"),
    "trace_frame_run": (
        "vislight.renderers.raytrace._kernels_jit", "_frame_run", _TRACE, "void",
    ),
    **{
        f"trace_{name}": ("vislight.renderers.raytrace._kernels_jit", f"{name}_serial", args,
                          "void")
        for name, args in _WAVEFRONT.items()
    },
    **{
        f"trace_{name}": ("vislight.renderers.raytrace._kernels_jit", name, args, "void")
        for name, args in _ONE_THREAD.items()
    },
    "light_shade": (
        "vislight.kernel.compiled", "shade_serial",
        (_M2, _M2, _M2, "b1", "f8", "b1", "u1[::1]", _M2, "b1", "f8", _M2, _M2, _V1, _V1, _V1,
         _V1, _M2, _M2, _M2),
        "i8",
    ),
    "project_run": (
        "vislight.shadows._kernels_jit", "_project_run",
        (*_RUN, "i8", "f8[:, ::1]", "i8", "i8", "f8[:, ::1]", "f8[:, ::1]", "f8[:, ::1]",
         "i8[::1]"),
        "void",
    ),
    "sort_run": (
        "vislight.shadows._kernels_jit", "_sort_run",
        (*_RUN, "i8", "i8", "i8", "i8", "i8[:, ::1]", "i8[::1]", "f8[:, ::1]", "i8[::1]",
         "i8[::1]", "i8[::1]", "i8[::1]"),
        "void",
    ),
    "raster_band": (
        "vislight.shadows._kernels_jit", "_raster_band",
        (*_RUN, "i8", "i8", "i8", "i8", "i8[::1]", "i8[::1]", "i8[:, ::1]", "f8[:, ::1]",
         "f8[:, ::1]", "i8[::1]", "f8[::1]", "i4[::1]"),
        "void",
    ),
    "depth_part_run": (
        "vislight.shadows._kernels_jit", "_depth_part_run",
        (*_RUN, "i8", "i8", "i8", "f8[::1]", "f8[::1]", "f8[:, ::1]", "i8[:, ::1]", "i8[::1]",
         "i8[::1]", "i8[::1]", "i8[::1]", "i8[::1]", "i8[::1]", "i8[::1]", "i8[::1]", "i8",
         "f8", "f8[:, :, :, ::1]", "f8[:, :, :, ::1]", "b1[:, :, :, ::1]", "b1[:, :, :, ::1]",
         "i8[:, :, ::1]"),
        "void",
    ),
    "depth_fold_run": (
        "vislight.shadows._kernels_jit", "_depth_fold_run",
        (*_RUN, "i8", "i8", "i8", "f8[:, :, :, ::1]", "f8[:, :, :, ::1]", "b1[:, :, :, ::1]",
         "b1[:, :, :, ::1]", "i8[:, :, ::1]", "f4[:, :, :, ::1]"),
        "void",
    ),
    "face_normals": (
        "vislight.plots._kernels", "_face_normals", ("f8[:, ::1]", "i8[:, ::1]", "f8[:, ::1]"),
        "void",
    ),
    "edge_keys": (
        "vislight.shadows._kernels_jit", "edge_keys", ("i8[:, ::1]", "i8"),
        "Tuple((i8[::1], i8[::1], b1[::1]))",
    ),
    "edge_groups": (
        "vislight.shadows._kernels_jit", "edge_groups",
        ("i8[::1]", "i8[::1]", "i8[::1]", "b1[::1]", "i8"),
        "Tuple((i8[::1], i8[::1], i8[::1], i8[::1], b1))",
    ),
    "signed_volume": (
        "vislight.shadows._kernels_jit", "signed_volume", ("f8[:, ::1]", "i8[:, ::1]"), "f8",
    ),
    "light_rays_run": (
        "vislight.shadows._kernels_jit", "_light_rays_run",
        (*_RUN, "i8", _I1, _M2, _M2, _M2, _V1, "b1", "f8", "f8", _V1, _V1, _V1, "f8", _I1,
         "f8[:, :, ::1]", "b1[::1]", "f4[:, ::1]", "f4[:, ::1]", _F4, "b1[::1]", "b1[::1]"),
        "void",
    ),
    "light_weights": (
        "vislight.kernel.compiled", "weights_serial",
        (_M2, _M2, _M2, "b1", "f8", "b1", _U1, _M2, "b1", "f8", _M2, _M2, _M2),
        "void",
    ),
    "light_sample": (
        "vislight.kernel.compiled", "sample_serial",
        (_V1, _M2, _M2, _M2, "b1", "f8", _M2, _V1, _V1, _M2, "b1[::1]", "b1[::1]"),
        "void",
    ),
    "occlusion_point_run": (
        "vislight.shadows._occlusion_kernels_jit", "_point_run",
        (*_RUN, "i8", "i8", "i8", _M2, _M2, _M2, _M2, "f8", _V1, "f8", "f8[:, :, ::1]", _I1,
         _V1),
        "void",
    ),
    "occlusion_frame_rows": (
        "vislight.shadows._occlusion_kernels_jit", "_frame_rows",
        (*_RUN, "i8", "i8", "i8", _M2, "i8", "i8", _V1, _I1, "i8[:, ::1]", _M2, _M2, _M2, _I1,
         "b1[::1]", "b1[::1]", _V1, "b1", "b1", "i4[::1]", "i8[:, ::1]", _M2, "f8", "f8",
         "f8[:, :, ::1]", "b1[::1]", "b1[::1]", _M2, _V1, _I1, _V1, _M2, _U1, "i8", "i8", _V1),
        "void",
    ),
}  # fmt: skip

#: The source files the exported code is compiled from (the numba kernels and what they
#: inline): the extension carries their digest (:func:`source_digest`), and is used only
#: while the files are those it was built from (an edited working tree falls back to numba).
SOURCES = (
    "rays/aot.py", "rays/abi.py", "rays/rtc.py", "rays/_rtc_jit.py", "rays/_optics_jit.py",
    "kernel/compiled.py", "shadows/_kernels_jit.py", "renderers/raytrace/_kernels_jit.py",
    "plots/_kernels.py", "shadows/_occlusion_kernels_jit.py",
)  # fmt: skip

_DTYPES = {
    "f8": np.float64, "f4": np.float32, "i8": np.int64, "i4": np.int32, "u1": np.uint8,
    "b1": np.bool_,
}  # fmt: skip
_MODULE: Any = None
_LOADED = False
_LOCK = threading.Lock()
_POOL: tuple[int, ThreadPoolExecutor] | None = None


def source_digest() -> tuple[int, int, int, int]:
    """The SHA-256 of :data:`SOURCES` (in order), as four signed 64-bit integers."""
    import hashlib

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    digest = hashlib.sha256()
    for rel in SOURCES:
        with open(os.path.join(root, rel), "rb") as fh:
            digest.update(fh.read())
    raw = np.frombuffer(digest.digest(), dtype="<i8")
    return tuple(int(x) for x in raw)  # type: ignore[return-value]


#: The extension modules the exports are compiled into (``setup.py`` builds them at once,
#: each in its own process): the ray tracer's passes, and the others.
MODULES = ("_aot", "_aot_tracer")
_TRACER = "vislight.renderers.raytrace."


def module_of(name: str) -> str:
    """The extension module of :data:`MODULES` that holds the export ``name``.

    Examples
    --------
    >>> module_of("trace_frame_run"), module_of("frame_run")
    ('_aot_tracer', '_aot')
    """
    return MODULES[1] if EXPORTS[name][0].startswith(_TRACER) else MODULES[0]


def _module() -> Any:
    """The exports of :data:`MODULES` (and ``stamp``) as one namespace, or ``None`` where
    a module was not built or was built from other sources than the files here (loaded
    once; a stale module is reported once)."""
    global _MODULE, _LOADED
    if not _LOADED:
        with _LOCK:
            if not _LOADED:
                import importlib
                import types

                from vislight.rays import abi

                modules: list[Any] | None = None
                try:
                    abi.library()  # Embree first (RTLD_GLOBAL): the modules call its queries
                    modules = [importlib.import_module(f"vislight.rays.{m}") for m in MODULES]
                except (ImportError, OSError, RuntimeError):
                    modules = None
                if modules is not None and any(
                    tuple(m.stamp()) != source_digest() for m in modules
                ):
                    import warnings

                    warnings.warn(
                        "vislight: the kernels compiled at install time were built from other "
                        "sources than these; numba compiles them (reinstall vislight to "
                        "rebuild them)",
                        RuntimeWarning,
                        stacklevel=3,
                    )
                    modules = None
                namespace = None
                if modules is not None:
                    by_name = dict(zip(MODULES, modules, strict=True))
                    found = {n: getattr(by_name[module_of(n)], n) for n in EXPORTS}
                    namespace = types.SimpleNamespace(stamp=modules[0].stamp, **found)
                _MODULE, _LOADED = namespace, True
    return _MODULE


def available() -> bool:
    """Whether the kernels compiled ahead of time are used (built, and not switched off
    with ``VISLIGHT_KERNELS=jit``)."""
    return os.environ.get("VISLIGHT_KERNELS", "").lower() != "jit" and _module() is not None


def threads() -> int:
    """Threads of :func:`run`: ``NUMBA_NUM_THREADS`` where set (what numba's parallel
    loops use), else the machine's cores."""
    value = os.environ.get("NUMBA_NUM_THREADS", "")
    return max(1, int(value)) if value.isdigit() else max(1, os.cpu_count() or 1)


def _matches_one(kind: str, value: Any) -> bool:
    if "[" in kind:  # an array: dtype, dimensions, C order, writable (numba's type)
        return (
            isinstance(value, np.ndarray)
            and value.dtype == _DTYPES[kind[:2]]
            and value.ndim == kind.count(",") + 1
            and value.flags.c_contiguous
            and value.flags.writeable
            and value.flags.aligned
        )
    if kind == "b1":
        return isinstance(value, bool | np.bool_)
    if kind == "i8":
        return isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)
    return isinstance(value, float | np.floating)  # f8


def matches(kinds: Sequence[str], values: Sequence[Any]) -> bool:
    """Whether ``values`` have exactly the types ``kinds`` (numba's notation): those
    numba would compile the function for, so that the two give the same results."""
    return len(kinds) == len(values) and all(map(_matches_one, kinds, values))


def call(name: str, args: Sequence[Any]) -> tuple[bool, Any]:
    """``(True, result)`` of the exported function ``name`` where it is available and
    ``args`` match its types, else ``(False, None)``."""
    if not available() or not matches(EXPORTS[name][2], args):
        return False, None
    return True, getattr(_module(), name)(*args)


def _pool() -> ThreadPoolExecutor:
    """The kernels' pool of :func:`threads` threads (made anew where that number changed)."""
    global _POOL
    count = threads()
    with _LOCK:
        if _POOL is None or _POOL[0] != count:
            _POOL = (count, ThreadPoolExecutor(count, thread_name_prefix="vislight-kernel"))
        return _POOL[1]


def map_calls(name: str, calls: Sequence[Sequence[Any]]) -> list | None:
    """The exported function ``name`` once per argument tuple of ``calls`` (parts of one
    pass that write disjoint outputs), on :func:`threads` threads: their results in
    order, or ``None`` (nothing run) where it is not available or any tuple does not
    match its types."""
    kinds = EXPORTS[name][2]
    if not available() or not all(matches(kinds, args) for args in calls):
        return None
    fn = getattr(_module(), name)
    if len(calls) <= 1 or threads() == 1:
        return [fn(*args) for args in calls]
    return list(_pool().map(lambda args: fn(*args), calls))  # re-raises a part's exception


def run(name: str, runs: int, args: Sequence[Any]) -> bool:
    """The run function ``name`` for every run ``0 .. runs - 1`` (``name(run, *args)``),
    on :func:`threads` threads; ``False`` (nothing run) where it is not available or
    ``args`` do not match its types."""
    if not available() or not matches(EXPORTS[name][2][1:], args):
        return False
    if runs <= 0:
        return True  # nothing to run, as numba's loop over no runs
    fn = getattr(_module(), name)
    count = min(runs, threads())
    if count == 1:
        for r in range(runs):
            fn(r, *args)
        return True
    for _ in _pool().map(lambda r: fn(r, *args), range(runs)):
        pass  # re-raises a run's exception here
    return True


def _face_normals(points: Any, tris: Any, out: Any) -> bool:
    """:func:`vislight.plots._kernels._face_normals` compiled, where it is (``False``: not run)."""
    return call("face_normals", (points, tris, out))[0]


def _register() -> None:
    """The face normals of scene extraction and the light kernel's shading compiled ahead
    of time too: their wings cannot import this one, so this sets their hooks
    (:data:`vislight.plots._kernels.compiled`, :data:`vislight.kernel.specification.AHEAD`)."""
    from vislight.kernel import specification
    from vislight.plots import _kernels as plots_kernels
    from vislight.rays import _light_kernel

    plots_kernels.compiled = _face_normals
    specification.AHEAD.update(_light_kernel.kernels(sys.modules[__name__]))


_register()
