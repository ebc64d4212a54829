"""Frame time of the shader backend's exact shadows against VTK's shadow-map pass.

One scene: a floor (2 triangles) under a sphere of ~100k or ~1M triangles, lit by 1 or 4
shadow-casting spotlights (cone 50 degrees, aimed at the sphere: VTK's shadow maps are
frusta along the spot cone, so both pipelines shadow the same lights), 1024x768, MSAA off.
Three plotters of the same scene render in turn, frame by frame (A B C A B C ...):

- ``shadows``: ``lighting.apply(pl, backend="shader")`` (exact per-pixel shadows);
- ``no_shadows``: the same shader without shadows (``shadows=False``);
- ``vtk_shadow_map``: VTK's built-in lights (``backend="vtk"``) plus
  ``pl.enable_shadows()`` (``vtkShadowMapPass``, PyVista's shadows).

Before every frame the camera moves (azimuth +3 degrees), so that nothing can be reused
from the frame before: the visibility is recomputed from scratch every frame (the BVH is
kept: the geometry does not change). A frame is ``render()`` + ``WaitForCompletion()``;
each figure is the median over the repeats after a warm-up, and the ratios are taken
from those medians. The shader handle's stage timings (``ShaderHandle.shadow_stats``:
``rays``, the one compiled pass of the point under each pixel and its shadow rays,
``upload`` of the texture) are reported as medians too; ``draw`` is the frame time minus
those stages, and ``primary`` the same pass without lights (the rays that find the points
alone: ``rays - primary`` is the shadow rays' share).

``--soft`` also measures a spherical light (radius 0.3) at 1, 4, 16 and 64 samples: the
cost per sample. ``--accuracy`` counts, at one view, the floor pixels whose shadow
(darker than the unshadowed frame) differs from the analytic outline of the exact sphere
for VTK's shadow map and for vislight.

Run ``python benchmarks/bench_shadows.py`` (``--quick``: 100k only, fewer repeats;
``--json FILE`` keeps the numbers).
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

import vislight as vl  # noqa: I001  (sets the headless EGL window first)
from vislight.io.output import write_text
from vislight.plots.readback import rendered_rgb, world_points
from vislight.renderers import shader as shader_backend

SIZE = (1024, 768)
SPHERES = {"100k": 225, "1M": 708}  # theta = phi resolution -> ~2 t (t - 2) triangles
CENTER = np.array([0.0, 0.0, 1.0])
RADIUS = 0.8
CAMERA = [(4.5, -5.5, 4.0), (0.0, 0.0, 0.6), (0, 0, 1)]


def _lights(count: int, radius: float = 0.0, samples: int = 16) -> list[vl.Light]:
    out: list[vl.Light] = [vl.AmbientLight(0.15)]
    for i in range(count):
        a = 2 * np.pi * (i + 0.25) / count
        pos = np.array([2.5 * np.cos(a), 2.5 * np.sin(a), 4.5])
        kw = {"radius": radius, "samples": samples} if radius else {}
        out.append(
            vl.SpotLight(pos, CENTER - pos, cutoff=50, exponent=0, intensity=0.8 / count, **kw)
        )
    return out


def _plotter(res: int) -> pv.Plotter:
    pl = pv.Plotter(off_screen=True, window_size=SIZE)
    pl.ren_win.SetMultiSamples(0)
    pl.add_mesh(pv.Plane(i_size=10, j_size=10), color="white")
    ball = pv.Sphere(radius=RADIUS, center=CENTER, theta_resolution=res, phi_resolution=res)
    pl.add_mesh(ball, color="tan", smooth_shading=True)
    pl.camera_position = CAMERA
    return pl


def _frame(pl: pv.Plotter) -> float:
    t0 = time.perf_counter()
    pl.render()
    pl.ren_win.WaitForCompletion()
    return time.perf_counter() - t0


def setups(res: int, lighting: vl.Lighting) -> tuple[dict, dict]:
    """The three plotters and the shadowed one's handle."""
    pls = {name: _plotter(res) for name in ("shadows", "no_shadows", "vtk_shadow_map")}
    handles = {
        "shadows": lighting.apply(pls["shadows"], backend="shader"),
        "no_shadows": shader_backend.apply(pls["no_shadows"], lighting, shadows=False),
    }
    lighting.apply(pls["vtk_shadow_map"], backend="vtk")
    pls["vtk_shadow_map"].enable_shadows()
    for pl in pls.values():
        pl.show(auto_close=False)
    return pls, handles


def alternate(pls: dict, handles: dict, reps: int, warmup: int) -> dict:
    """Median frame time per plotter, and the median shadow stages of the shadowed one."""
    from vislight.shadows.visibility import Occluders, pixel_visibility

    times: dict[str, list[float]] = {name: [] for name in pls}
    stages: dict[str, list[float]] = {}
    occ = Occluders.from_renderer(pls["shadows"].renderer)
    for k in range(warmup + reps):
        for name, pl in pls.items():
            pl.camera.azimuth = pl.camera.azimuth + 3.0  # nothing cached from the last frame
            dt = _frame(pl)
            if k < warmup:
                continue
            times[name].append(dt)
            if name in handles and name == "shadows":
                for stage, sec in handles[name].shadow_stats().items():
                    stages.setdefault(stage, []).append(sec)
                stages.setdefault("draw", []).append(
                    dt - sum(handles[name].shadow_stats().get(s, 0.0) for s in STAGES)
                )
                # the primary rays alone (no light to test): the rest of "rays" is shadow rays
                t0 = time.perf_counter()
                pixel_visibility(occ, pl.renderer, [], size=SIZE, texels=1)
                stages.setdefault("primary", []).append(time.perf_counter() - t0)
    out = {name: statistics.median(v) for name, v in times.items()}
    out["stages"] = {s: statistics.median(v) for s, v in stages.items()}
    return out


STAGES = ("scene", "rays", "upload")


def bench_frames(sizes, counts, reps, warmup) -> list[dict]:
    rows = []
    for size in sizes:
        for count in counts:
            lighting = vl.Lighting(_lights(count), interpolation="phong")
            pls, handles = setups(SPHERES[size], lighting)
            tris = sum(
                a.GetMapper().GetInput().GetNumberOfCells() for a in pls["shadows"].actors.values()
            )
            res = alternate(pls, handles, reps, warmup)
            for pl in pls.values():
                pl.close()
            row = {
                "triangles": int(tris),
                "size": size,
                "lights": count,
                **{f"{k}_s": round(v, 4) for k, v in res.items() if k != "stages"},
                "stages_s": {k: round(v, 4) for k, v in res["stages"].items()},
                "shadows/vtk_shadow_map": round(res["shadows"] / res["vtk_shadow_map"], 3),
                "shadows/no_shadows": round(res["shadows"] / res["no_shadows"], 3),
            }
            rows.append(row)
            print(json.dumps(row), flush=True)
    return rows


def bench_soft(reps: int, warmup: int) -> list[dict]:
    """Shadow-ray stage of one spherical light against its sample count (100k triangles)."""
    rows = []
    pl = _plotter(SPHERES["100k"])
    pl.show(auto_close=False)
    handle = None
    for samples in (1, 4, 16, 64):
        lighting = vl.Lighting(_lights(1, radius=0.3 if samples > 1 else 0.0, samples=samples))
        handle = lighting.apply(pl, backend="shader")
        shadow, frame = [], []
        for k in range(warmup + reps):
            pl.camera.azimuth = pl.camera.azimuth + 3.0
            dt = _frame(pl)
            if k >= warmup:
                shadow.append(handle.shadow_stats()["rays"])
                frame.append(dt)
        rows.append(
            {
                "samples": samples,
                "shadow_s": round(statistics.median(shadow), 4),
                "frame_s": round(statistics.median(frame), 4),
            }
        )
        print(json.dumps(rows[-1]), flush=True)
    base = rows[0]["shadow_s"]
    for row in rows[1:]:
        row["per_sample_s"] = round((row["shadow_s"] - base) / (row["samples"] - 1), 5)
    pl.close()
    return rows


def accuracy() -> dict:
    """Floor pixels whose shadow differs from the exact sphere's, VTK's map vs vislight."""
    lighting = vl.Lighting(_lights(1))
    light = lighting.lights[1]
    out = {}
    for name in ("vislight", "vtk_shadow_map"):
        pl = _plotter(SPHERES["100k"])
        if name == "vislight":
            plain_h = shader_backend.apply(pl, lighting, shadows=False)
            plain = rendered_rgb(pl)
            plain_h.remove()
            lighting.apply(pl, backend="shader")
        else:
            lighting.apply(pl, backend="vtk")
            plain = rendered_rgb(pl)
            pl.enable_shadows()
        img = rendered_rgb(pl)
        pts, covered = world_points(pl)
        floor = covered & (np.abs(np.nan_to_num(pts[..., 2], nan=9.0)) < 1e-3)
        drawn = floor & ((plain - img).max(-1) > 0.02)
        p = pts[floor]
        to = light.position - p
        t_max = np.linalg.norm(to, axis=1)
        d = to / t_max[:, None]
        t = np.clip(np.einsum("ij,ij->i", CENTER - p, d), 0.0, t_max)
        hidden = np.linalg.norm(p + t[:, None] * d - CENTER, axis=1) < RADIUS
        truth = np.zeros_like(floor)
        truth[floor] = hidden
        out[name] = {
            "wrong_pixels": int((drawn != truth).sum()),
            "shadow_pixels": int(truth.sum()),
        }
        pl.close()
    print(json.dumps(out), flush=True)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="100k triangles only, 3 repeats")
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--warmup", type=int, default=2)
    ap.add_argument("--soft", action="store_true", help="also the cost per soft-shadow sample")
    ap.add_argument("--accuracy", action="store_true", help="also count wrong shadow pixels")
    ap.add_argument("--json", help="write the numbers to this file")
    args = ap.parse_args(argv)
    sizes = ["100k"] if args.quick else list(SPHERES)
    reps = 3 if args.quick else args.reps
    out: dict = {
        "machine": {
            "platform": platform.platform(),
            "cpus": os.cpu_count(),
            "gl": "Mesa llvmpipe via EGL",
        },
        "frames": bench_frames(sizes, (1, 4), reps, args.warmup),
    }
    if args.soft:
        out["soft"] = bench_soft(reps, args.warmup)
    if args.accuracy:
        out["accuracy"] = accuracy()
    if args.json:
        write_text(args.json, json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
