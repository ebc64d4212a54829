"""Frame time of the ``"shader"`` backend against VTK's built-in pipeline, as ratios.

Both backends render the same mesh in the same process, in two plotters,
alternating frame by frame (A B A B ...), after a warm-up; each figure is the
median of the repeats, and the ratio is taken from these medians, so the
machine's drift hits both sides alike. A frame is
``render()`` plus ``WaitForCompletion()`` (glFinish), at 1024x768 with MSAA off.

Two comparisons:

1. shader / built-in on the same scene: spheres of ~1k, ~100k and ~1M
   triangles covering about a fifth of the frame, under 1 and 8 attenuated
   point lights (both pipelines compute attenuation and specular for every
   light; VTK's positional code also runs a cone test), and under 8 attenuated
   spotlights (equal arithmetic: both run attenuation, cone and specular);
2. specialised / everything-enabled shader on simple scenes (a plane filling
   the frame under 1 point light, or 8 distant lights): the general shader
   gives every light a slot with position-or-direction, attenuation, cone and
   specular code.

Run ``python benchmarks/bench_shader.py`` (``--quick`` for a short check,
``--json FILE`` to keep the numbers; ``--images DIR`` writes the side-by-side
images of ``docs/shader.md``).
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import pyvista as pv

import vislight as vl  # noqa: I001  (sets the headless EGL window first)
from vislight.io.output import write_image, write_text
from vislight.renderers.shader import ShaderHandle

SIZE = (1024, 768)
SPHERES = {"1k": 24, "100k": 225, "1M": 708}  # theta = phi resolution -> 2 t (t - 2) triangles


def _lights(count: int, kind: str = "point") -> list[vl.Light]:
    """``count`` attenuated point lights (or spotlights aimed at the origin) on a circle."""
    out: list[vl.Light] = [vl.AmbientLight(0.1)]
    for i in range(count):
        angle = 2 * np.pi * i / max(count, 1)
        position = np.array([3 * np.cos(angle), 3 * np.sin(angle), 3.0])
        kw = dict(attenuation=(0.8, 0.05, 0.01), intensity=1.5 / count)
        if kind == "spot":
            out.append(vl.SpotLight(position, -position, cutoff=25, exponent=2, **kw))
        else:
            out.append(vl.PointLight(position, **kw))
    return out


def _plotter(mesh: pv.PolyData, camera) -> tuple[pv.Plotter, pv.Actor]:
    pl = pv.Plotter(off_screen=True, window_size=SIZE)
    pl.ren_win.SetMultiSamples(0)
    actor = pl.add_mesh(mesh, smooth_shading=True)
    vl.set_material(actor, vl.Material(ambient=0.2, diffuse=0.6, specular=0.4, shininess=30))
    pl.camera_position = camera
    return pl, actor


def _frame(pl: pv.Plotter) -> float:
    t0 = time.perf_counter()
    pl.render()
    pl.ren_win.WaitForCompletion()
    return time.perf_counter() - t0


def alternate(plotters: dict, reps: int, warmup: int) -> dict[str, float]:
    """Median frame time (s) of each plotter, rendered in turn."""
    for pl in plotters.values():
        pl.show(auto_close=False)
    times: dict[str, list[float]] = {name: [] for name in plotters}
    for i in range(warmup + reps):
        for name, pl in plotters.items():
            t = _frame(pl)
            if i >= warmup:
                times[name].append(t)
    return {name: statistics.median(t) for name, t in times.items()}


def bench_backends(sizes, light_counts, reps, warmup) -> list[dict]:
    rows = []
    camera = [(0.0, -3.2, 1.5), (0, 0, 0), (0, 0, 1)]  # the sphere covers ~20% of the frame
    for label in sizes:
        res = SPHERES[label]
        mesh = pv.Sphere(theta_resolution=res, phi_resolution=res)
        for count, kind in light_counts:
            lighting = vl.Lighting(_lights(count, kind))
            plotters = {}
            for backend in ("vtk", "shader"):
                pl, _ = _plotter(mesh, camera)
                lighting.apply(pl, backend=backend)
                plotters[backend] = pl
            med = alternate(plotters, reps, warmup)
            covered = _coverage(plotters["shader"])
            for pl in plotters.values():
                lighting.remove(pl)
                pl.close()
            rows.append(
                dict(
                    triangles=mesh.n_cells,
                    lights=count,
                    kind=kind,
                    builtin_ms=1e3 * med["vtk"],
                    shader_ms=1e3 * med["shader"],
                    ratio=med["shader"] / med["vtk"],
                    covered=covered,
                )  # fmt: skip
            )
            print(
                f"{mesh.n_cells:>8} triangles, {count} {kind} light(s): built-in "
                f"{rows[-1]['builtin_ms']:7.2f} ms  shader {rows[-1]['shader_ms']:7.2f} ms  "
                f"ratio {rows[-1]['ratio']:.3f}  (covers {covered:.0%})",
                flush=True,
            )
    return rows


def _coverage(pl: pv.Plotter) -> float:
    img = pl.screenshot(return_img=True)
    bg = img[0, 0]
    return float(np.any(img != bg, axis=-1).mean())


def bench_specialisation(reps, warmup) -> list[dict]:
    rows = []
    plane = pv.Plane(i_size=6, j_size=6, i_resolution=20, j_resolution=20)
    camera = [(0, 0, 4.0), (0, 0, 0), (0, 1, 0)]  # fills the frame
    scenes = {
        "1 point light": [vl.AmbientLight(0.1), vl.PointLight((0.5, 0.5, 2.0))],
        "8 distant lights": [vl.AmbientLight(0.1)]
        + [
            vl.DistantLight((np.cos(a), np.sin(a), -2.0), intensity=0.15)
            for a in np.linspace(0, 2 * np.pi, 8, endpoint=False)
        ],  # fmt: skip
    }
    for name, lights in scenes.items():
        lighting = vl.Lighting(lights)
        plotters, handles = {}, []
        for specialize in (True, False):
            pl, _ = _plotter(plane, camera)
            handles.append(ShaderHandle(pl, lighting, specialize=specialize))
            plotters["specialised" if specialize else "general"] = pl
        med = alternate(plotters, reps, warmup)
        for handle, pl in zip(handles, plotters.values(), strict=True):
            handle.remove()
            pl.close()
        rows.append(
            dict(
                scene=name,
                specialised_ms=1e3 * med["specialised"],
                general_ms=1e3 * med["general"],
                ratio=med["specialised"] / med["general"],
            )  # fmt: skip
        )
        print(
            f"{name:>16}: specialised {rows[-1]['specialised_ms']:7.2f} ms  general "
            f"{rows[-1]['general_ms']:7.2f} ms  ratio {rows[-1]['ratio']:.3f}",
            flush=True,
        )
    return rows


def docs_images(outdir: Path) -> None:
    """Side-by-side built-in | shader images of the pinned scenes of test_shader_cache."""
    import importlib.util

    from PIL import Image, ImageDraw

    path = Path(__file__).resolve().parents[1] / "tests" / "test_shader_cache.py"
    spec = importlib.util.spec_from_file_location("_shader_cache", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    outdir.mkdir(parents=True, exist_ok=True)
    import warnings

    scenes = dict(mod.inexpressible())
    scenes["expressible"] = ("sphere", mod.expressible("sphere"), mod.MATERIAL)
    for key, (name, lighting, material) in scenes.items():
        images = []
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for backend in ("vtk", "shader"):
                pl, img = mod.render(backend, name, lighting, material, size=(320, 240))
                pl.close()
                images.append((np.clip(img, 0, 1) * 255).round().astype(np.uint8))
        pair = Image.fromarray(np.concatenate(images, axis=1))
        draw = ImageDraw.Draw(pair)
        draw.text((6, 4), "VTK built-in", fill=(255, 255, 255))
        draw.text((326, 4), "vislight shader", fill=(255, 255, 255))
        target = outdir / f"shader-{key.replace('_', '-')}.png"
        write_image(target, np.asarray(pair))
        print("wrote", target)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1k and 100k only, few repeats")
    parser.add_argument("--reps", type=int, default=11)
    parser.add_argument("--warmup", type=int, default=3)
    parser.add_argument("--json", type=Path, help="write the figures to this file")
    parser.add_argument("--images", type=Path, help="write docs images to this folder")
    parser.add_argument("--skip-backends", action="store_true")
    args = parser.parse_args(argv)
    if args.images:
        docs_images(args.images)
        return 0
    sizes = ["1k", "100k"] if args.quick else list(SPHERES)
    reps = 5 if args.quick else args.reps
    info = dict(
        machine=f"{platform.machine()}, {__import__('os').cpu_count()} cores",
        window=f"{SIZE[0]}x{SIZE[1]}, MSAA off", reps=reps, warmup=args.warmup,
    )  # fmt: skip
    pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    pl.show(auto_close=False)
    caps = pl.ren_win.ReportCapabilities().splitlines()
    info["renderer"] = [line.strip() for line in caps if "renderer string" in line]
    pl.close()
    print(info, flush=True)
    out = dict(info=info)
    if not args.skip_backends:
        configs = [(1, "point"), (8, "point"), (8, "spot")]
        out["backends"] = bench_backends(sizes, configs, reps, args.warmup)
    out["specialisation"] = bench_specialisation(reps, args.warmup)
    if args.json:
        write_text(args.json, json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
