"""Frame time and error of ambient occlusion: the shader backend against VTK's SSAO.

One scene (the issue's): a floor of 2 triangles under a sphere of ~100k triangles (radius
1, centre 2 above the floor), lit by an ambient light only (``R_a = 1``, no diffuse), so a
floor pixel's value is ``A``; MSAA off. Three plotters render in turn, frame by frame:

- ``pixel``: ``AmbientLight(occlusion=True)`` under the shader backend, rays per pixel
  every frame (``occlusion="pixel"``);
- ``cached``: the same, ``occlusion="cached"``: once per geometry, the sphere's ``A``
  per vertex, the floor's per texel of a grid in its plane, interpolated per pixel;
- ``vtk_ssao``: the ``vtk`` backend, which maps the light to VTK's SSAO pass
  (radius a quarter of the scene's diagonal, kernel size = samples).

Before every frame the camera moves (azimuth +3 degrees). A frame is ``render()`` +
``WaitForCompletion()``; figures are medians after a warm-up. The error is measured at
the first view on the floor pixels two pixels off the sphere's outline against the closed
form ``A = 1 - r^2 h / |c - p|^3`` (docs/model.md, "Ambient occlusion"), in units of
1/255 (VTK's SSAO darkens by its own rule, so its error is its departure from the model).

Run ``python benchmarks/bench_occlusion.py`` (``--samples 16``, ``--size 640x480``,
``--frames 8``; ``--json FILE`` keeps the numbers).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time

import numpy as np
import pyvista as pv

import vislight as vl  # noqa: I001
from vislight.io.output import write_text
from vislight.plots.readback import rendered_rgb
from vislight.renderers import shader as shader_backend
from vislight.shadows.occlusion import sphere_on_plane

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

CENTER = np.array([0.0, 0.0, 2.0])
RADIUS = 1.0
CAMERA = [(6.0, -6.0, 5.0), (0.0, 0.0, 0.5), (0, 0, 1)]


def make(size: tuple[int, int]) -> pv.Plotter:
    pl = pv.Plotter(off_screen=True, window_size=size)
    pl.ren_win.SetMultiSamples(0)
    pl.add_mesh(pv.Plane(i_size=40, j_size=40), color="white", ambient=1.0, diffuse=0.0)
    ball = pv.Sphere(radius=RADIUS, center=CENTER, theta_resolution=317, phi_resolution=160)
    pl.add_mesh(ball, color="white", ambient=1.0, diffuse=0.0, smooth_shading=True)
    pl.camera_position = CAMERA
    return pl


def floor_error(pl: pv.Plotter) -> dict[str, float]:
    from test_occlusion import plane_pixels

    img = rendered_rgb(pl)[::-1, :, 0]
    p, floor = plane_pixels(pl)
    err = np.abs(img[floor] - sphere_on_plane(p[floor], CENTER, RADIUS)) * 255.0
    return {"mean": float(err.mean()), "p99": float(np.percentile(err, 99))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=16)
    ap.add_argument("--size", default="640x480")
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--json")
    args = ap.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))
    light = vl.AmbientLight(1.0, occlusion=True, samples=args.samples)
    lighting = vl.Lighting([light])
    plotters = {}
    handles = {}
    for name in ("pixel", "cached", "vtk_ssao"):
        pl = make(size)
        if name == "vtk_ssao":
            import warnings

            with warnings.catch_warnings():
                warnings.simplefilter("ignore", vl.ApproximationWarning)
                handles[name] = lighting.apply(pl, backend="vtk")
        else:
            handles[name] = shader_backend.apply(pl, lighting, occlusion=name)
        plotters[name] = pl
    out: dict = {"samples": args.samples, "size": list(size), "triangles": 0, "modes": {}}
    out["triangles"] = int(plotters["pixel"].meshes[1].n_cells + 2)
    for name, pl in plotters.items():
        first = time.perf_counter()
        pl.screenshot(return_img=True)
        out["modes"][name] = {"first_s": time.perf_counter() - first, "error": floor_error(pl)}
    times: dict[str, list[float]] = {n: [] for n in plotters}
    stages: dict[str, list[float]] = {n: [] for n in plotters}
    for _ in range(args.frames):
        for name, pl in plotters.items():
            pl.camera.azimuth += 3.0
            t0 = time.perf_counter()
            pl.render()
            pl.ren_win.WaitForCompletion()
            times[name].append(time.perf_counter() - t0)
            if name != "vtk_ssao":
                stages[name].append(handles[name].shadow_stats().get("occlusion", 0.0))
    for name in plotters:
        out["modes"][name]["frame_s"] = statistics.median(times[name][1:])
        if stages[name]:
            out["modes"][name]["occlusion_s"] = statistics.median(stages[name][1:])
    base = out["modes"]["vtk_ssao"]["frame_s"]
    for name in plotters:
        out["modes"][name]["vs_vtk_ssao"] = out["modes"][name]["frame_s"] / base
    out["machine"] = f"{platform.machine()}, {os.cpu_count()} cores, Mesa llvmpipe"
    text = json.dumps(out, indent=2)
    print(text)
    if args.json:
        write_text(args.json, text)


if __name__ == "__main__":
    main()
