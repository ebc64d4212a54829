"""Thread policy of the ray tracer: how many workers, and where each pixel sample lies.

The image never depends on the number of threads (blocks of pixels are summed in a
fixed order), so the policy is about speed only.
"""

from __future__ import annotations

import os

import numpy as np
from numpy.typing import NDArray

__all__ = ["default_threads", "sample_offsets"]


def default_threads() -> int:
    """Worker threads when none are asked for: 2 when a second core is free, else 1.

    Embree releases the GIL and so do numpy's large operations, so two threads
    overlap. The load average counts this process too: at 1.3-2.2 (this render
    plus about one other process) two threads measured 1.0-1.6x faster than one
    (``docs/raytrace.md``); above ``cpus`` (every core already busy) one thread
    is used. The image does not depend on the number of threads.
    """
    cpus = os.cpu_count() or 1
    if cpus < 2:
        return 1
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):  # not on every platform
        return 2
    return 2 if load < cpus else 1


def sample_offsets(samples: int, sample: int, n: int, seed: int, block: int) -> NDArray:
    """Sub-pixel positions ``(n, 2)`` of sample ``sample`` for ``n`` pixels of one block.

    One sample: the pixel centre ``(0.5, 0.5)``, as VTK rasterises. More:
    stratified jitter, ``samples = gx * gy`` strata (``gx`` the largest divisor
    ``<= sqrt(samples)``), one uniform point per stratum and pixel, drawn from
    numpy's PCG64 seeded with ``(seed, sample, block)``: deterministic, and
    generated block by block (memory grows with the block, not the image).

    Examples
    --------
    >>> from vislight.renderers.raytrace import sample_offsets
    >>> sample_offsets(1, 0, 2, 0, 0).tolist()
    [[0.5, 0.5], [0.5, 0.5]]
    >>> bool(((sample_offsets(4, 3, 100, 0, 0) >= 0.5)).all())  # stratum (1, 1)
    True
    """
    if samples == 1:
        return np.full((n, 2), 0.5)
    gx = max(d for d in range(1, int(np.sqrt(samples)) + 1) if samples % d == 0)
    gy = samples // gx
    sx, sy = sample % gx, sample // gx
    jit = np.random.default_rng([seed, sample, block]).random((n, 2))
    return np.stack([(sx + jit[:, 0]) / gx, (sy + jit[:, 1]) / gy], axis=-1)
