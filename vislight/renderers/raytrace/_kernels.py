"""The ray tracer's compiled passes: those built ahead of time where they are, else numba's.

The tracer's parts call these (through :func:`.options._kernels`). Each is the function
of the same name in :mod:`vislight.renderers.raytrace._kernels_jit` (the numba source,
and its documentation), run through :mod:`vislight.rays.aot` when the extension built
at install time has it and the arguments have the types it was built for: no numba
import, no compilation, the same results to the bit (``tests/test_aot_tracer.py``).

- :func:`frame`, the one-pass frame: its runs of tiles (numba's ``prange``) on the pool
  of threads of :mod:`vislight.rays.aot`, each run the same serial function.
- The wavefront's passes (``NAME`` and ``NAME_serial``): the serial compilation, once
  for ``NAME_serial`` (the caller keeps threads of its own) and, for ``NAME``, once per
  part of the rows on the pool (:func:`_parts`): every row of these passes is computed
  alone (the loops over ``prange`` read and write row ``i`` only), so the parts give the
  rows numba's parallel loop gives. Outputs by light and row (``(K, N)``) are written
  through contiguous copies of their columns.
- :func:`sort_hits` and :func:`accumulate_repeated`: one thread, as in numba.

Otherwise (no extension, other types, ``VISLIGHT_KERNELS=jit``) numba's kernel runs,
compiled on first use and cached.

Examples
--------
>>> from vislight.renderers.raytrace import _kernels as kern
>>> kern.TILE
32
>>> kern._parts(5000, 2)
[(0, 2500), (2500, 5000)]
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vislight.rays import aot

__all__ = [
    "accumulate", "accumulate_repeated", "camera_rays", "frame", "mesh_group", "mesh_hits",
    "nearest", "reflect_rays", "shadow_cast", "shadow_front", "shadow_rays",
    "shadow_visibility", "sort_hits",
]  # fmt: skip

#: :data:`vislight.renderers.raytrace._kernels_jit._TILE` (the same value, without
#: numba's import; ``tests/test_aot_tracer.py`` holds them equal)
TILE = 32
#: :data:`vislight.renderers.raytrace._kernels_jit._PW` (the same value, as :data:`TILE`)
PACKET_COLUMNS = 4


def packet_rows() -> int:
    """Rows of pixels of the one-pass frame's packets of camera rays on this CPU (Embree's
    native packet width over :data:`PACKET_COLUMNS`), asked when the frame runs: a kernel
    compiled ahead of time elsewhere still casts the packets this CPU traces natively."""
    from vislight.rays import rtc

    return rtc.native_packet() // PACKET_COLUMNS


def _jit() -> Any:
    from vislight.renderers.raytrace import _kernels_jit

    return _kernels_jit


def __getattr__(name: str) -> Any:
    """Every other name of :mod:`vislight.renderers.raytrace._kernels_jit` (numba loads
    then)."""
    if name.startswith("__"):
        raise AttributeError(name)
    return getattr(_jit(), name)


def frame(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.frame` (the same arguments): its
    runs of tiles on a pool of threads, each run the same serial function numba's
    parallel loop calls, with the same values before the loop."""
    w, first, off, bg = args[7], args[9], args[10], args[17]
    lp, acc, tally = args[31], args[-4], args[-2]
    if not (aot.available() and aot.matches(("i8", "i8"), (w, first)) and w > 0):
        _jit().frame(*args)
        return
    if not bg.flags.writeable:  # a broadcast background: the same values, writable
        bg = np.array(bg)
    n = acc.shape[0]
    runs = tally.shape[0]
    r_first = first // w
    r_last = (first + n - 1) // w
    t_cols = (w + TILE - 1) // TILE
    tiles = ((r_last - r_first) // TILE + 1) * t_cols
    head = (n, runs, lp.shape[1], off.shape[0] == 1, bg.shape[0] == 1,
            np.float32(np.inf), r_first, t_cols, tiles, r_last, packet_rows())  # fmt: skip
    rest = (*args[:17], bg, *args[18:])
    if not aot.run("trace_frame_run", runs, (*head, *rest)):
        _jit().frame(*args)


#: Rows per part of a wavefront pass at least (smaller passes run in one part).
PART_MIN = 1024
#: Parts per thread of the pool at most: rows differ in cost (a sky, a shadowed floor),
#: so the pool's threads take parts in turn as they finish (numba's loops deal 16 runs).
PARTS_PER_THREAD = 4


def _parts(n: int, count: int | None = None) -> list[tuple[int, int]]:
    """Rows ``0 .. n - 1`` in contiguous parts (at least :data:`PART_MIN` rows each, at
    most :data:`PARTS_PER_THREAD` per thread of the pool)."""
    count = aot.threads() * PARTS_PER_THREAD if count is None else count
    count = max(1, min(count, n // PART_MIN))
    edges = [n * k // count for k in range(count + 1)]
    return [(edges[k], edges[k + 1]) for k in range(count)]


def _rows(x: Any, a: int, b: int, shared: bool = False) -> Any:
    """Rows ``a:b`` of ``x`` (all of it where ``shared``: a row for every point)."""
    return x if shared else x[a:b]


def _mask_rows(ff: Any, a: int, b: int) -> Any:
    """Rows ``a:b`` of the light kernel's front-facing mask (empty: the ``n.v`` rule)."""
    return ff if ff.shape[0] == 0 else ff[a:b]


def _cols(x: Any, a: int, b: int) -> Any:
    """Columns ``a:b`` of a ``(K, N)`` array, contiguous (a copy)."""
    return np.ascontiguousarray(x[:, a:b])


def _view_shared(v: Any, eye_mode: Any) -> bool:
    """Whether the light kernel's frame reads one row of ``V`` for every point."""
    return bool(eye_mode) or v.shape[0] <= 1


def _serial(name: str, args: tuple) -> None:
    """``NAME_serial``: the export on the calling thread, else numba's."""
    if not aot.call(f"trace_{name}", args)[0]:
        getattr(_jit(), f"{name}_serial")(*args)


def _split(name: str, args: tuple, calls: list[tuple], after: Any = None) -> None:
    """``NAME``: the export once per part (``calls``) on the pool, then ``after()``
    (copies back); else numba's parallel kernel on ``args``."""
    if aot.map_calls(f"trace_{name}", calls) is not None:
        if after is not None:
            after()
        return
    getattr(_jit(), name)(*args)


def camera_rays_serial(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.camera_rays_serial`."""
    _serial("camera_rays", args)


def camera_rays(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.camera_rays`."""
    start, off, o, d = args[6], args[7], args[11], args[12]
    one = off.shape[0] == 1
    calls = [
        (*args[:6], start + a, _rows(off, a, b, one), *args[8:11], o[a:b], d[a:b])
        for a, b in _parts(o.shape[0])
    ]
    _split("camera_rays", args, calls)


def nearest_serial(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.nearest_serial`."""
    _serial("nearest", args)


def nearest(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.nearest`."""
    o, d, out = args[2], args[3], args[6:10]
    calls = [
        (*args[:2], o[a:b], d[a:b], *args[4:6], *(x[a:b] for x in out))
        for a, b in _parts(o.shape[0])
    ]
    _split("nearest", args, calls)


def mesh_hits_serial(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.mesh_hits_serial`."""
    _serial("mesh_hits", args)


def mesh_hits(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.mesh_hits`."""
    calls = [
        (*(x[a:b] for x in args[:3]), *args[3:8], *(x[a:b] for x in args[8:]))
        for a, b in _parts(args[0].shape[0])
    ]
    _split("mesh_hits", args, calls)


def mesh_group_serial(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.mesh_group_serial`."""
    _serial("mesh_group", args)


def mesh_group(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.mesh_group`."""
    calls = [
        (args[0][a:b], *args[1:10], *(x[a:b] for x in args[10:]))
        for a, b in _parts(args[0].shape[0])
    ]
    _split("mesh_group", args, calls)


def _frame_rows(args: tuple, a: int, b: int, v_at: int) -> tuple:
    """The light kernel's frame inputs ``P, N, (NG,) V`` of rows ``a:b``."""
    shared = _view_shared(args[v_at], args[v_at + 1])
    head = tuple(x[a:b] for x in args[:v_at])
    return (*head, _rows(args[v_at], a, b, shared))


def shadow_front_serial(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.shadow_front_serial`."""
    _serial("shadow_front", args)


def shadow_front(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.shadow_front`."""
    front, reach = args[8], args[9]
    parts = _parts(args[0].shape[0])
    outs = [(np.empty((front.shape[0], b - a), np.bool_),
             np.empty((reach.shape[0], b - a), np.bool_)) for a, b in parts]  # fmt: skip
    calls = [(*_frame_rows(args, a, b, 2), *args[3:6], _mask_rows(args[6], a, b), args[7], *out)
             for (a, b), out in zip(parts, outs, strict=True)]  # fmt: skip

    def back() -> None:
        for (a, b), (f, r) in zip(parts, outs, strict=True):
            front[:, a:b] = f
            reach[:, a:b] = r

    _split("shadow_front", args, calls, back)


def shadow_rays_serial(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.shadow_rays_serial`."""
    _serial("shadow_rays", args)


def shadow_rays(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.shadow_rays`."""
    terminator = args[11]
    calls = [
        (*_frame_rows(args, a, b, 3), *args[4:7], _mask_rows(args[7], a, b), args[8],
         _cols(args[9], a, b), _cols(args[10], a, b), terminator,
         *(_rows(x, a, b, not terminator) for x in args[12:15]), *args[15:])
        for a, b in _parts(args[0].shape[0])
    ]  # fmt: skip
    _split("shadow_rays", args, calls)


def shadow_cast_serial(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.shadow_cast_serial`."""
    _serial("shadow_cast", args)


def shadow_cast(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.shadow_cast`: ``TALLY``'s rows
    summed as numba's (the caller reads its sums)."""
    terminator, vis, tally = args[9], args[21], args[22]
    parts = _parts(args[0].shape[0])
    outs = [(np.empty((vis.shape[0], b - a)), np.zeros((1, 2), np.int64)) for a, b in parts]
    calls = [
        (*_frame_rows(args, a, b, 3), *args[4:7], _mask_rows(args[7], a, b), *args[8:10],
         *(_rows(x, a, b, not terminator) for x in args[10:13]), *args[13:21], *out)
        for (a, b), out in zip(parts, outs, strict=True)
    ]  # fmt: skip

    def back() -> None:
        tally[...] = 0
        for k, ((a, b), (v, t)) in enumerate(zip(parts, outs, strict=True)):
            vis[:, a:b] = v
            tally[k % tally.shape[0]] += t[0]

    _split("shadow_cast", args, calls, back)


def shadow_visibility_serial(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.shadow_visibility_serial`."""
    _serial("shadow_visibility", args)


def shadow_visibility(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.shadow_visibility`."""
    front, pos, blocked, factor, vis = args
    parts = _parts(front.shape[1])
    outs = [np.empty((vis.shape[0], b - a)) for a, b in parts]
    calls = [(_cols(front, a, b), _cols(pos, a, b), blocked, factor, out)
             for (a, b), out in zip(parts, outs, strict=True)]  # fmt: skip

    def back() -> None:
        for (a, b), out in zip(parts, outs, strict=True):
            vis[:, a:b] = out

    _split("shadow_visibility", args, calls, back)


def accumulate_serial(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.accumulate_serial`."""
    _serial("accumulate", args)


def accumulate(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.accumulate` (pixels that do not
    repeat: the parts add to other pixels)."""
    out, pix, scale, w, values = args
    one = values.shape[0] == 1
    calls = [(out, pix[a:b], scale, w[a:b], _rows(values, a, b, one))
             for a, b in _parts(pix.shape[0])]  # fmt: skip
    _split("accumulate", args, calls)


def reflect_rays_serial(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.reflect_rays_serial`."""
    _serial("reflect_rays", args)


def reflect_rays(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.reflect_rays`."""
    calls = [(*(x[a:b] for x in args[:6]), *args[6:]) for a, b in _parts(args[0].shape[0])]
    _split("reflect_rays", args, calls)


def sort_hits(*args: Any) -> None:
    """:func:`vislight.renderers.raytrace._kernels_jit.sort_hits` (one thread)."""
    if not aot.call("trace_sort_hits", args)[0]:
        _jit().sort_hits(*args)


def accumulate_repeated(out: Any, pix: Any, idx: Any, scale: Any, w: Any, values: Any,
                        bg: Any, unique: Any) -> None:  # fmt: skip
    """:func:`vislight.renderers.raytrace._kernels_jit.accumulate_repeated` (one thread).
    A background that is not a plain array (one row broadcast to every pixel) is read
    at the rays' pixels first, as ``values``: the same products in the same order."""
    args = (out, pix, idx, scale, w, values, bg, unique)
    if bg.shape[0] and not (bg.flags.c_contiguous and bg.flags.writeable):
        if aot.available():
            rows = np.ascontiguousarray(bg[pix[idx]])
            args = (out, pix, idx, scale, w, rows, np.zeros((0, 3)), unique)
    if not aot.call("trace_accumulate_repeated", args)[0]:
        _jit().accumulate_repeated(out, pix, idx, scale, w, values, bg, unique)
