"""Peak memory per pixel of the GL backends (the estimate of vislight.core.limits).

Each size renders in a fresh process (a shadowed scene: a floor, hills, a ball, a point
and a distant light; MSAA off unless ``--msaa N``), written as a PNG; the process's maximum
resident memory (``ru_maxrss``) is read at its end. The bytes per pixel are the growth from
the smaller size to the larger one (what a pixel more costs; the libraries and the compiled kernels
are the same at both sizes). A backend's ``Limits.bytes_per_pixel``
(vislight.renderers.registry) must not be below it.

Run ``python benchmarks/gl_memory.py [--sizes 2048 4096] [--backends vtk shader] [--msaa 4]``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys

CHILD = r"""
import resource, sys, time
import pyvista as pv
import vislight as vl
from vislight.core import limits
n, backend, out, msaa = int(sys.argv[1]), sys.argv[2], sys.argv[3], int(sys.argv[4])
limits.MEMORY_FRACTION = 10.0  # measure what it takes; do not refuse
pl = pv.Plotter(off_screen=True, window_size=(n, n))
pl.enable_anti_aliasing("msaa", multi_samples=msaa) if msaa else pl.disable_anti_aliasing()
pl.add_mesh(pv.Plane(i_size=6, j_size=6, i_resolution=30, j_resolution=30), color="white")
pl.add_mesh(pv.ParametricRandomHills(random_seed=1).elevation().scale(0.1), smooth_shading=True)
pl.add_mesh(pv.Sphere(radius=0.6, center=(0.5, 0, 1.2)), color="orange")
pl.camera_position = [(0, -7, 5), (0, 0, 0.5), (0, 0, 1)]
lighting = vl.Lighting([vl.AmbientLight(0.15), vl.PointLight((2, -2, 5)),
                        vl.DistantLight((-1, 0.5, -1), intensity=0.4)])
if backend == "vtk":
    pl.enable_shadows()
t0 = time.perf_counter()
lighting.apply(pl, backend=backend)
pl.screenshot(out)
print(time.perf_counter() - t0, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
"""


def peak(n: int, backend: str, msaa: int = 0) -> tuple[float, int]:
    """Seconds and peak resident bytes of one render of ``n x n`` pixels."""
    out = f"/tmp/vislight-gl-memory-{backend}-{n}.png"
    proc = subprocess.run(
        [sys.executable, "-c", CHILD, str(n), backend, out, str(msaa)],
        capture_output=True,
        text=True,
        check=True,
    )
    seconds, rss = proc.stdout.split()[-2:]
    return float(seconds), int(rss)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs=2, default=[2048, 4096])
    parser.add_argument("--backends", nargs="+", default=["vtk", "shader"])
    parser.add_argument("--msaa", type=int, default=0, help="MSAA samples (0: off)")
    args = parser.parse_args(argv)
    from vislight.renderers.registry import REGISTRY

    small, large = args.sizes
    for backend in args.backends:
        peak(256, backend)  # compile and cache the kernels first
        (_, a), (t, b) = peak(small, backend, args.msaa), peak(large, backend, args.msaa)
        per_px = (b - a) / (large**2 - small**2)
        print(
            f"{backend}: {per_px:.1f} bytes a pixel (peak {a / 2**20:.0f} MiB at {small}^2, "
            f"{b / 2**20:.0f} MiB at {large}^2, {t:.1f} s); estimate "
            f"{REGISTRY[backend].limits.bytes_per_pixel + 8 * args.msaa} bytes a pixel "
            f"(MSAA {args.msaa})"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
