"""The light kernel's passes compiled ahead of time, behind ``specification.compiled()``.

:mod:`vislight.rays.aot` puts :func:`kernels` into
:data:`vislight.kernel.specification.AHEAD` when it is imported (the kernel wing imports
nothing above it; this module is handed that one rather than importing it), so that
the ray tracer's shading (``shade_sum``) runs the extension built at install time: no
numba import, no compilation. ``shade_serial`` is the export itself, on the calling
thread; ``shade`` (numba's ``parallel=True``) runs it once per part of the points on
the kernel pool: each point's colour is computed alone (the loop over ``prange`` reads
and writes row ``i`` only), so the parts give numba's colours to the bit, and the counts
of bad points add up (``tests/test_aot_tracer.py``). ``sample`` (a light's terms per point:
area lights in the tracer) and ``weights`` (``vl.shade_terms``) run the exports
``light_sample`` and ``light_weights`` the same way. Where the extension cannot run them
(not built, other types, ``VISLIGHT_KERNELS=jit``), numba's kernels of
:mod:`vislight.kernel.compiled` run.

Examples
--------
>>> from vislight.rays import _light_kernel, aot
>>> sorted(_light_kernel.kernels(aot))[:2]
['sample', 'sample_serial']
"""

from __future__ import annotations

from types import ModuleType
from typing import Any

import numpy as np

__all__ = ["kernels"]

#: Points per part of ``shade`` at least.
PART_MIN = 4096


def _jit() -> Any:
    from vislight.kernel import compiled

    return compiled


def _writable(args: tuple) -> tuple:
    """Read-only arrays (a material's frozen rows) as writable copies: the same values."""
    return tuple(
        np.array(x) if isinstance(x, np.ndarray) and not x.flags.writeable else x for x in args
    )


def _edges(n: int, threads: int) -> list[tuple[int, int]]:
    """Points ``0 .. n - 1`` in parts: at least :data:`PART_MIN` each, at most 4 per
    thread (taken in turn)."""
    count = max(1, min(4 * threads, n // PART_MIN))
    edges = [n * k // count for k in range(count + 1)]
    return list(zip(edges[:-1], edges[1:], strict=True))


def _frame_rows(args: tuple, a: int, b: int) -> tuple:
    """Rows ``a:b`` of the surface frame's arguments that ``shade`` and ``weights`` share
    (``P, N, V, eye_mode, escale, two_sided, ff, LP, blinn, expo, vis``)."""
    p, n, v, eye_mode, ff, vis = (args[i] for i in (0, 1, 2, 3, 6, 10))
    return (
        p[a:b], n[a:b], v if eye_mode or v.shape[0] <= 1 else v[a:b], *args[3:6],
        ff[a:b] if ff.shape[0] else ff, *args[7:10],
        np.ascontiguousarray(vis[:, a:b]) if vis.shape[1] > 1 else vis,
    )  # fmt: skip


def _shade_parts(args: tuple, threads: int) -> list[tuple]:
    """``shade``'s arguments for parts of the points."""
    tint, out = args[11], args[18]
    return [
        (*_frame_rows(args, a, b), tint[a:b] if tint.shape[0] > 1 else tint, *args[12:18],
         out[a:b])
        for a, b in _edges(args[0].shape[0], threads)
    ]  # fmt: skip


def _weights_parts(args: tuple, threads: int) -> list[tuple]:
    """``weights``' arguments for parts of the points (each point's rows alone)."""
    return [
        (*_frame_rows(args, a, b), args[11][a:b], args[12][a:b])
        for a, b in _edges(args[0].shape[0], threads)
    ]


def _sample_parts(args: tuple, threads: int) -> list[tuple]:
    """``sample``'s arguments for parts of the points (each point's row alone)."""
    lp, p, n, v, blinn, expo = args[:6]
    return [
        (lp, p[a:b], n[a:b], v[a:b] if v.shape[0] > 1 else v, blinn, expo,
         *(x[a:b] for x in args[6:]))
        for a, b in _edges(p.shape[0], threads)
    ]  # fmt: skip


def kernels(aot: ModuleType) -> dict[str, Any]:
    """The entries of :func:`vislight.kernel.specification.compiled`, running the exports
    of ``aot`` (:mod:`vislight.rays.aot`, which calls this: this module imports it not)."""

    def shade_serial(*args: Any) -> int:
        """:func:`vislight.kernel.compiled.shade_serial`."""
        done, bad = aot.call("light_shade", _writable(args))
        return bad if done else _jit().shade_serial(*args)

    def shade(*args: Any) -> int:
        """:func:`vislight.kernel.compiled.shade`: parts of the points on the kernel pool."""
        bads = aot.map_calls("light_shade", _shade_parts(_writable(args), aot.threads()))
        return _jit().shade(*args) if bads is None else int(sum(bads))

    def sample_serial(*args: Any) -> None:
        """:func:`vislight.kernel.compiled.sample_serial`."""
        done, _ = aot.call("light_sample", _writable(args))
        if not done:
            _jit().sample_serial(*args)

    def sample(*args: Any) -> None:
        """:func:`vislight.kernel.compiled.sample`: parts of the points on the kernel pool."""
        if aot.map_calls("light_sample", _sample_parts(_writable(args), aot.threads())) is None:
            _jit().sample(*args)

    def weights_serial(*args: Any) -> None:
        """:func:`vislight.kernel.compiled.weights_serial`."""
        done, _ = aot.call("light_weights", _writable(args))
        if not done:
            _jit().weights_serial(*args)

    def weights(*args: Any) -> None:
        """:func:`vislight.kernel.compiled.weights`: parts of the points on the pool."""
        parts = _weights_parts(_writable(args), aot.threads())
        if aot.map_calls("light_weights", parts) is None:
            _jit().weights(*args)

    return {
        "sample": sample,
        "sample_serial": sample_serial,
        "weights": weights,
        "weights_serial": weights_serial,
        "shade": shade,
        "shade_serial": shade_serial,
    }
