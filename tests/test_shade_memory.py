"""shade's memory stays bounded: a small multiple of its output, not of points x lights."""

from __future__ import annotations

import tracemalloc

import numpy as np

import vislight as vl

LIGHTS = [vl.PointLight((1, 2, 5)), vl.SpotLight((0, 0, 5), (0, 0, -1), cutoff=40),
          vl.DistantLight((1, 0, -1)), vl.PointLight((-3, 0, 2), attenuation=(1, 0.1, 0.01)),
          vl.AmbientLight(0.1)]  # fmt: skip


def _peak(n: int) -> tuple[int, int]:
    rng = np.random.default_rng(0)
    p, nrm = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    tracemalloc.start()
    try:
        out = vl.shade(p, nrm, (0, 0, 9), LIGHTS, vl.Material(), model="blinn-phong")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert np.all(np.isfinite(out))
    return peak, out.nbytes


def test_shade_memory_is_bounded():
    """Issue 17: 10M points x 4 lights needed 5 GB (21x the output). Now: under 6x."""
    _peak(50_000)  # compile the kernel outside the measurement
    peak, out_bytes = _peak(1_000_000)
    assert peak < 6 * out_bytes, f"peak {peak / 2**20:.0f} MiB for {out_bytes / 2**20:.0f} MiB"
    peak2, out2 = _peak(2_000_000)
    assert peak2 < 6 * out2
