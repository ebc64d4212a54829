"""The ray tracer's compiled passes: those built ahead of time where they are, else numba's.

The tracer's parts call these (through :func:`.options._kernels`). Each is the function
of the same name in :mod:`vislight.renderers.raytrace._kernels_jit` (the numba source,
and its documentation). :func:`frame`, the one-pass frame, runs through
:mod:`vislight.rays.aot` when the extension built at install time has it and the
arguments have the types it was built for: its runs of tiles on a pool of threads, no
numba import, no compilation, the same image to the bit (``tests/test_aot.py``).
Otherwise, and for every other name of :mod:`~vislight.renderers.raytrace._kernels_jit`
(the wavefront's passes, looked up through this module), numba's kernel is used,
compiled on first use and cached.

Examples
--------
>>> from vislight.renderers.raytrace import _kernels as kern
>>> kern.TILE
32
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vislight.rays import aot

__all__ = ["frame"]

#: :data:`vislight.renderers.raytrace._kernels_jit._TILE` (the same value, without
#: numba's import; ``tests/test_aot.py`` holds them equal)
TILE = 32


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
    head = (n, runs, lp.shape[1], np.zeros(0, np.uint8), off.shape[0] == 1, bg.shape[0] == 1,
            np.float32(np.inf), r_first, t_cols, tiles, r_last)  # fmt: skip
    rest = (*args[:17], bg, *args[18:])
    if not aot.run("trace_frame_run", runs, (*head, *rest)):
        _jit().frame(*args)
