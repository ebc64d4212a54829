"""What a ray-traced report figure costs, against the GL render of the same figure.

Measurements, each a median of repeats after a warm-up, in one process (2 cores, Mesa
llvmpipe): what counts are ratios taken in the same run, and the things compared are timed
interleaved (a, b, a, b, ...), so that a drift of the machine hits them alike.

1. **The figure.** :func:`vislight.apps.figure.report_plotter` (two subplots: a textured
   sphere, a point cloud drawn as spheres, tubes, a floor, a title; a scalar-coloured
   surface with its scalar bar) at 1600x1200: ``vl.raytrace`` (shadows, 1 bounce,
   1 sample) against the shader backend's GL screenshot of the same plotter.
2. **Each element.** In the same figure: the textured sphere against the same sphere
   untextured; the overlay compositing (``overlays=True`` against ``False``: the two GL
   passes of the 2D layer); and points as spheres by the thousand and by the million
   (a cloud alone, 800x600, Embree's analytic spheres), traced against drawn by GL.

Run ``python benchmarks/bench_figure.py`` (``--quick`` for a short check, ``--json FILE``
to keep the numbers, ``--image FILE`` for the docs figure).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

import numpy as np
import pyvista as pv

import vislight as vl
from vislight.apps.figure import report_plotter
from vislight.io.output import write_image, write_text


def _interleaved(fns: dict, repeats: int) -> dict[str, float]:
    """Median seconds of each function, timed in turn (a warm-up first)."""
    for fn in fns.values():
        fn()
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(repeats):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t0)
    return {k: statistics.median(v) for k, v in times.items()}


def _gl(pl, lighting):
    def run():
        lighting.apply(pl, backend="shader")
        img = pl.screenshot(return_img=True)
        lighting.remove(pl)
        return img

    return run


def figure(size, repeats: int, image: Path | None) -> dict:
    pl, lighting = report_plotter(size, n_points=400)
    opts = dict(max_depth=1, samples=1)
    last = {}

    def traced():
        last["res"] = vl.raytrace(pl, lighting, **opts)

    def traced_no_overlays():
        vl.raytrace(pl, lighting, overlays=False, **opts)

    globe = pl.renderers[0].actors["globe"]
    texture = globe.texture

    def untextured():
        globe.texture = None
        try:
            vl.raytrace(pl, lighting, **opts)
        finally:
            globe.texture = texture

    t = _interleaved(
        {
            "raytrace": traced,
            "gl_shader": _gl(pl, lighting),
            "raytrace_no_overlays": traced_no_overlays,
            "raytrace_untextured": untextured,
        },
        repeats,
    )
    # The texture lookup itself, per million hits (nearest, as the figure's checker, and
    # linear), and the overlay passes as the tracer timed them inside the same runs.
    st = np.random.default_rng(0).random((1_000_000, 2))
    tex = vl.Scene.from_plotter(pl, renderer=0).meshes[1].texture
    lookup = {}
    for interp in (False, True):
        tex.interpolate = interp
        lookup["linear" if interp else "nearest"] = _interleaved(
            {"x": lambda: tex.sample(st)}, repeats
        )["x"]
    res = last["res"]
    if image is not None:
        write_image(image, res.to_uint8() if hasattr(res, "to_uint8") else _u8(res))
    stats = res.stats
    pl.close()
    return {
        "size": list(size),
        "seconds": t,
        "ratio_raytrace_over_gl": t["raytrace"] / t["gl_shader"],
        "overlay_compositing_seconds": t["raytrace"] - t["raytrace_no_overlays"],
        "texture_seconds": t["raytrace"] - t["raytrace_untextured"],
        "texture_lookup_seconds_per_million": lookup,
        "stats_seconds": stats["seconds"],
        "rays": stats["rays"],
        "triangles": stats["triangles"],
        "spheres": stats["spheres"],
        "segments": stats["segments"],
    }


def _u8(res) -> np.ndarray:
    return np.floor(res.image * 255 + 0.5).astype(np.uint8)


def spheres(n: int, size, repeats: int) -> dict:
    rng = np.random.default_rng(0)
    pts = rng.normal(size=(n, 3)) * (1.0, 1.0, 0.3)
    pl = pv.Plotter(off_screen=True, window_size=list(size))
    pl.ren_win.SetMultiSamples(0)
    point_size = max(2, int(round(10 * (1000 / n) ** (1 / 3))))
    pl.add_points(pts, scalars=pts[:, 2], point_size=point_size,
                  render_points_as_spheres=True, show_scalar_bar=False)  # fmt: skip
    pl.add_mesh(pv.Plane(center=(0, 0, -1.2), i_size=8, j_size=8), color="white")
    pl.camera_position = [(0, -7, 4), (0, 0, 0), (0, 0, 1)]
    lighting = vl.Lighting([vl.AmbientLight(0.2), vl.PointLight((2, -2, 6))])
    last = {}

    def traced():
        last["res"] = vl.raytrace(pl, lighting, max_depth=0, samples=1)

    t = _interleaved({"raytrace": traced, "gl_shader": _gl(pl, lighting)}, repeats)
    st = last["res"].stats
    pl.close()
    return {
        "points": n,
        "point_size": point_size,
        "size": list(size),
        "seconds": t,
        "ratio_raytrace_over_gl": t["raytrace"] / t["gl_shader"],
        "stats_seconds": st["seconds"],
        "rays": st["rays"],
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, smaller sizes")
    parser.add_argument("--json", type=Path, help="write the numbers here")
    parser.add_argument("--image", type=Path, help="write the traced figure here (PNG)")
    parser.add_argument("--only", choices=("figure", "spheres"))
    args = parser.parse_args(argv)
    repeats = 1 if args.quick else 3
    size = (400, 300) if args.quick else (1600, 1200)
    small = (200, 150) if args.quick else (800, 600)
    results: dict = {"machine": {"cpus": os.cpu_count()}}
    if args.only in (None, "figure"):
        results["figure"] = figure(size, repeats, args.image)
        print("figure", json.dumps(results["figure"], indent=1, default=float))
    if args.only in (None, "spheres"):
        for n in (1_000, 10_000) if args.quick else (1_000, 1_000_000):
            key = f"spheres_{n}"
            results[key] = spheres(n, small, repeats)
            print(key, json.dumps(results[key], indent=1, default=float))
    if args.json:
        write_text(args.json, json.dumps(results, indent=1, default=float))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
