"""Ambient occlusion's compiled kernels: those built ahead of time where they are, else numba's.

:mod:`vislight.shadows.occlusion` calls these. Each is the function of the same name in
:mod:`vislight.shadows._occlusion_kernels_jit` (the numba source, and its documentation):
its runs (numba's ``prange`` over runs of points or pixel rows, each run one call of a
serial function) on :mod:`vislight.rays.aot`'s pool of threads where the extension built
at install time has that serial function and the arguments have the types it was built
for: no numba import, no compilation, the same values to the bit
(``tests/test_aot.py``). Otherwise numba's kernel runs, compiled on first use and
cached.

Examples
--------
>>> from vislight.shadows import _occlusion_kernels as kern
>>> kern.runs_of_points(), kern.runs_of_rows(3) <= 3
(16, True)
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vislight.rays import aot, rtc

__all__ = ["frame_occlusion", "point_occlusion", "runs_of_points", "runs_of_rows"]

#: Where the hemisphere's directions are: argument ``loc`` of both kernels.
_LOC = {"point_occlusion": 5, "frame_occlusion": 19}


def _jit() -> Any:
    from vislight.shadows import _occlusion_kernels_jit

    return _occlusion_kernels_jit


def runs_of_points() -> int:
    """The runs :func:`point_occlusion` deals its points out to (numba's loop's count)."""
    return int(rtc._RUNS)


def runs_of_rows(h: int) -> int:
    """The runs :func:`frame_occlusion` deals its ``h`` pixel rows out to."""
    return min(int(h), int(rtc._RUNS))


def _writable(name: str, args: tuple) -> tuple:
    """``args`` with the hemisphere's directions writable (they are cached read-only; the
    compiled functions take numba's mutable arrays): the same values."""
    k = _LOC[name]
    loc = args[k]
    if isinstance(loc, np.ndarray) and not loc.flags.writeable:
        args = (*args[:k], np.array(loc), *args[k + 1 :])
    return args


def point_occlusion(*args: Any) -> None:
    """:func:`vislight.shadows._occlusion_kernels_jit.point_occlusion` (the same
    arguments)."""
    runs = runs_of_points()
    if not aot.run("occlusion_point_run", runs, (runs, *_writable("point_occlusion", args))):
        _jit().point_occlusion(*args)


def frame_occlusion(*args: Any) -> None:
    """:func:`vislight.shadows._occlusion_kernels_jit.frame_occlusion` (the same
    arguments)."""
    h = args[4]
    runs = runs_of_rows(h) if isinstance(h, int) else -1
    if runs < 0 or not aot.run(
        "occlusion_frame_rows", runs, (runs, *_writable("frame_occlusion", args))
    ):
        _jit().frame_occlusion(*args)
