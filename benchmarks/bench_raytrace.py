"""What the ray tracer costs, against raw Embree and against VTK's shadow maps.

Four measurements, each a median of repeats after a warm-up, in one process
(ratios taken in the same run are what count; in 1 and 2 the things compared are
timed interleaved, a, b, a, b, ..., so that a drift of the machine hits them alike):

1. **Shading overhead.** The demo scene (46k triangles, 4 lights, a reflective
   floor) traced at 1024x768 with shadows and 2 bounces; every batch of rays it
   casts is recorded and replayed through raw Embree queries on every core
   (:func:`replayer`: :mod:`vislight.rays.rtc`'s nearest hits for camera
   and secondary rays, occlusion for shadow rays, each kind in one call, the
   preparation not timed). Rays per second of the tracer against raw intersection
   throughput on the same rays, and the tracer with 1 thread against 2.
2. **The 1M-triangle figure.** A sphere of ~1M triangles on a reflective floor,
   a distant and a point light casting shadows, 2 bounces, 1024x768: total time
   (scene extraction, BVH build, tracing) with 1 and 2 threads against the raw
   intersection time of the same rays (goal: under 3 s, at most 2x raw); and the
   Embree build through vislight's one-copy mesh path against embreex's
   ``TriangleMesh``.
3. **The alternative engine.** ``vtkStaticCellLocator.IntersectWithLine`` per ray
   from Python against Embree on the same rays (why Embree).
4. **Shadow maps.** VTK's shadow-map pass (PyVista ``enable_shadows``) against
   ray-traced shadows: frame time, and the shadow outline against the analytic
   ellipse of a sphere's shadow on a plane (pixels misclassified).

Run ``python benchmarks/bench_raytrace.py`` (``--quick`` for a short check,
``--json FILE`` to keep the numbers, ``--images DIR`` for the figures of
``docs/raytrace.md``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np
import pyvista as pv

import vislight as vl
from vislight.apps.demo import demo_lighting, demo_plotter
from vislight.io.output import save_figure, write_image, write_text
from vislight.renderers.raytrace import Tracer

SIZE = (1024, 768)


def _median(fn, repeats: int) -> tuple[float, object]:
    fn()  # warm-up
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def _spread_bits(x: np.ndarray) -> np.ndarray:
    """The bits of 10-bit integers spread to every third bit (a Morton code's part)."""
    x = x.astype(np.uint32) & 0x3FF
    x = (x | (x << 16)) & 0x030000FF
    x = (x | (x << 8)) & 0x0300F00F
    x = (x | (x << 4)) & 0x030C30C3
    return (x | (x << 2)) & 0x09249249


def coherent_order(o: np.ndarray, d: np.ndarray, scale: float) -> np.ndarray:
    """An order of rays along a Morton (Z-order) curve through ``o + scale d``: camera
    rays (one origin) by direction, shadow and mirror rays mostly by origin, so that
    rays cast one after the other meet the same parts of the BVH."""
    key = np.asarray(o, np.float64) + scale * np.asarray(d, np.float64)
    lo, hi = key.min(axis=0), key.max(axis=0)
    q = ((key - lo) / np.maximum(hi - lo, 1e-30) * 1023.0).astype(np.int64)
    code = _spread_bits(q[:, 0]) | (_spread_bits(q[:, 1]) << 1) | (_spread_bits(q[:, 2]) << 2)
    return np.argsort(code, kind="stable")


def replayer(tracer: Tracer, record: list, *, reorder: bool = True):
    """The raw Embree baseline: a function casting the recorded rays, and nothing else.

    Every recorded batch in the tracer's float32 frame (world minus the scene's centre),
    the batches of each kind joined (one call per kind: the fewest launches) and, with
    ``reorder``, put in :func:`coherent_order` (neighbouring rays one after the other:
    the rays of bench_mitsuba's figures cast ~10% faster so than in the order
    recorded), cast through the compiled queries of
    :mod:`vislight.rays.rtc` on every core: ``nearest32`` (coherent
    traversal, the hint the tracer gives its camera rays) for camera and secondary rays,
    ``occluded`` for shadow rays. The fastest way this machine casts those rays, so
    that the tracer's time over it is its own overhead.
    The preparation (casts to float32, joining, ordering) is not timed.
    """
    geo = tracer.geometry
    kinds: dict[str, list] = {}
    for kind, o, d, tfar in record:
        o32 = np.ascontiguousarray(o - geo.center, dtype=np.float32)
        d32 = np.ascontiguousarray(d, dtype=np.float32)
        n = o32.shape[0]
        t32 = np.full(n, np.inf, np.float32) if tfar is None else np.maximum(tfar, 0)
        kinds.setdefault(kind, []).append((o32, d32, np.ascontiguousarray(t32, np.float32)))
    joined = {k: [np.concatenate([b[i] for b in v]) for i in range(3)] for k, v in kinds.items()}
    if reorder:
        for k, (o32, d32, t32) in joined.items():
            idx = coherent_order(o32, d32, geo.diagonal)
            joined[k] = [np.ascontiguousarray(x[idx]) for x in (o32, d32, t32)]

    def cast() -> None:
        if "intersect" in joined:
            geo.nearest32(*joined["intersect"], coherent=True)
        if "occluded" in joined:
            geo.occluded(*joined["occluded"])

    return cast


def replay(tracer: Tracer, record: list) -> float:
    """Seconds :func:`replayer`'s casts of the recorded rays take (the queries alone)."""
    cast = replayer(tracer, record)
    t0 = time.perf_counter()
    cast()
    return time.perf_counter() - t0


def _total_rays(stats: dict) -> int:
    return sum(stats["rays"].values())


def _alternate(fns: dict, repeats: int) -> dict[str, list[float]]:
    """Time each function ``repeats`` times, interleaved (a, b, a, b, ...) after one
    warm-up each, so that a change in the machine's load hits every one alike."""
    for fn in fns.values():
        fn()
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(repeats):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t0)
    return times


def _summary(times: dict[str, list[float]]) -> dict:
    return {k: {"median": statistics.median(v), "min": min(v), "max": max(v)}
            for k, v in times.items()}  # fmt: skip


def bench_overhead(repeats: int, size=SIZE) -> dict:
    pl = demo_plotter(size, multi_samples=0, reflective_floor=True)
    lighting = demo_lighting()
    scene = vl.Scene.from_plotter(pl, interpolation=lighting.interpolation)
    tracer = Tracer(scene, lighting, max_depth=2)
    res = tracer.render(threads=1, progress=False, record_rays=True)
    times = _alternate(
        {
            "raw_embree": replayer(tracer, res.rays),
            "trace_1t": lambda: tracer.render(threads=1, progress=False),
            "trace_2t": lambda: tracer.render(threads=2, progress=False),
        },
        max(repeats, 1),
    )
    med = {k: statistics.median(v) for k, v in times.items()}
    n = _total_rays(res.stats)
    pl.close()
    return {
        "triangles": scene.n_triangles,
        "size": size,
        "rays": res.stats["rays"],
        "total_rays": n,
        "times": _summary(times),
        "phases_1t": res.stats["seconds"],
        "raw_mrays_per_s": n / med["raw_embree"] / 1e6,
        "tracer_mrays_per_s_1t": n / med["trace_1t"] / 1e6,
        "tracer_mrays_per_s_2t": n / med["trace_2t"] / 1e6,
        "overhead_1t": med["trace_1t"] / med["raw_embree"],
        "overhead_2t": med["trace_2t"] / med["raw_embree"],
        "speedup_2t": med["trace_1t"] / med["trace_2t"],
    }


def million_plotter(size=SIZE, resolution: int = 708) -> pv.Plotter:
    pl = pv.Plotter(off_screen=True, window_size=list(size))
    pl.ren_win.SetMultiSamples(0)
    pl.set_background((0.9, 0.92, 0.95))
    sphere = pv.Sphere(
        radius=1.0, center=(0, 0, 1.0), theta_resolution=resolution, phi_resolution=resolution
    )
    vl.set_material(pl.add_mesh(sphere), vl.Material(0.2, 0.6, 0.5, 40, color=(0.9, 0.4, 0.3)))
    floor = pv.Plane(i_size=8, j_size=8, i_resolution=8, j_resolution=8)
    vl.set_material(pl.add_mesh(floor), vl.Material(0.2, 0.6, 0.1, 10, reflectivity=0.4))
    pl.camera_position = [(0.0, -6.0, 3.0), (0.0, 0.0, 0.8), (0.0, 0.0, 1.0)]
    return pl


MILLION_LIGHTS = [
    vl.AmbientLight(0.2),
    vl.DistantLight((-0.4, 0.5, -1.0), intensity=0.6),
    vl.PointLight((3.0, -2.0, 4.0), intensity=0.8),
]


def bench_million(repeats: int, size=SIZE, resolution: int = 708) -> dict:
    """The 1M-triangle figure: the whole ``vl.raytrace`` call (1 and 2 threads) and the
    raw Embree replay of its rays, interleaved; the BVH build through the one-copy
    mesh path against embreex's ``TriangleMesh``, interleaved too."""
    import vislight.rays.embree as rt

    pl = million_plotter(size, resolution)
    lighting = vl.Lighting(MILLION_LIGHTS)
    rec = vl.raytrace(pl, lighting, max_depth=2, progress=False, record_rays=True, threads=1)
    scene = vl.Scene.from_plotter(pl)
    tracer = Tracer(scene, lighting, max_depth=2)
    last: dict = {}

    def full(threads):
        last[threads] = vl.raytrace(pl, lighting, max_depth=2, progress=False, threads=threads)

    def build(fast):
        if fast:  # vislight's Embree scene: Embree's C API, one copy per buffer
            rt.Geometry(scene.meshes)
        else:  # embreex's public TriangleMesh (element by element) and its commit
            from embreex import mesh_construction, rtcore_scene

            geo = tracer.geometry
            es = rtcore_scene.EmbreeScene()
            verts = (geo.points - geo.center).astype(np.float32)
            mesh_construction.TriangleMesh(es, verts, geo.tris.astype(np.int32))
            es.run(verts[:1], np.array([[0, 0, 1]], np.float32))

    times = _alternate(
        {
            "raw_embree": replayer(tracer, rec.rays),
            "total_1t": lambda: full(1),
            "total_2t": lambda: full(2),
            "build_fast": lambda: build(True),
            "build_embreex": lambda: build(False),
        },
        max(repeats, 1),
    )
    med = {k: statistics.median(v) for k, v in times.items()}
    res = last[1]
    n = _total_rays(res.stats)
    pl.close()
    return {
        "triangles": res.stats["triangles"],
        "size": size,
        "times": _summary(times),
        "phases_1t": res.stats["seconds"],
        "phases_2t": last[2].stats["seconds"],
        "rays": res.stats["rays"],
        "shadow_skipped": res.stats["shadow_skipped"],
        "total_over_raw_1t": med["total_1t"] / med["raw_embree"],
        "total_over_raw_2t": med["total_2t"] / med["raw_embree"],
        "trace_over_raw_1t": res.stats["seconds"]["trace"] / med["raw_embree"],
        "trace_over_raw_2t": last[2].stats["seconds"]["trace"] / med["raw_embree"],
        "mrays_per_s_1t": n / res.stats["seconds"]["trace"] / 1e6,
        "build_embreex_over_fast": med["build_embreex"] / med["build_fast"],
    }


def bench_locator(n_rays: int = 2000) -> dict:
    """vtkStaticCellLocator driven per ray from Python against Embree, same rays."""
    import vtk

    out = {}
    for label, res_ in (("1k", 24), ("100k", 225)):
        sphere = pv.Sphere(radius=1.0, theta_resolution=res_, phi_resolution=res_)
        pl = pv.Plotter(off_screen=True, window_size=[64, 48])
        pl.add_mesh(sphere)
        scene = vl.Scene.from_plotter(pl)
        tracer = Tracer(scene, vl.Lighting([vl.AmbientLight(0.1)]), max_depth=0)
        rng = np.random.default_rng(0)
        o = rng.normal(size=(n_rays, 3)) * 0.3 + [0, 0, 3]
        d = -o + rng.normal(size=(n_rays, 3)) * 0.3
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        loc = vtk.vtkStaticCellLocator()
        loc.SetDataSet(sphere)
        t0 = time.perf_counter()
        loc.BuildLocator()
        build = time.perf_counter() - t0
        t_ = vtk.reference(0.0)
        x = [0.0, 0.0, 0.0]
        pc = [0.0, 0.0, 0.0]
        sub = vtk.reference(0)
        cid = vtk.reference(0)
        hits_vtk = 0
        t0 = time.perf_counter()
        for i in range(n_rays):
            p1 = o[i]
            p2 = o[i] + 10 * d[i]
            hits_vtk += loc.IntersectWithLine(p1, p2, 0.0, t_, x, pc, sub, cid)
        t_vtk = time.perf_counter() - t0
        t0 = time.perf_counter()
        hit = tracer.geometry.intersect(o, d)
        t_emb = time.perf_counter() - t0
        hits_emb = int(np.count_nonzero(np.asarray(hit["primID"]) >= 0))
        out[label] = {
            "vtk_rays_per_s": n_rays / t_vtk,
            "embree_rays_per_s": n_rays / t_emb,
            "vtk_build_s": build,
            "embree_build_s": tracer.build_seconds,
            "hits_vtk": int(hits_vtk),
            "hits_embree": hits_emb,
        }
        pl.close()
    return out


def _shadow_plotter(size, resolution=256):
    r, h = 0.5, 1.5
    pl = pv.Plotter(off_screen=True, window_size=list(size))
    pl.ren_win.SetMultiSamples(0)
    pl.set_background((0.0, 0.0, 0.0))
    sphere = pv.Sphere(
        radius=r, center=(0, 0, h), theta_resolution=resolution, phi_resolution=resolution // 2
    )
    vl.set_material(pl.add_mesh(sphere), vl.Material(0.1, 0.7, 0.0, 1.0))
    plane = pv.Plane(center=(1, 0, 0), i_size=6, j_size=6, i_resolution=64, j_resolution=64)
    vl.set_material(pl.add_mesh(plane), vl.Material(0.1, 0.7, 0.0, 1.0))
    pl.camera_position = [(1.0, 0.0, 20.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)]
    pl.camera.parallel_projection = True
    pl.camera.parallel_scale = 1.5
    return pl


def _shadow_errors(img_r: np.ndarray, size, lit_value: float) -> dict:
    """Pixels misclassified against the analytic ellipse (off the sphere's own disc)."""
    from scipy.ndimage import binary_dilation, binary_erosion

    r, h, a = 0.5, 1.5, np.radians(45.0)
    w, hh = size
    scale = 1.5
    i = np.arange(w) + 0.5
    j = np.arange(hh) + 0.5
    x, y = np.meshgrid(1.0 + (2 * i / w - 1) * scale * w / hh, (1 - 2 * j / hh) * scale)
    inside = ((x - h * np.tan(a)) / (r / np.cos(a))) ** 2 + (y / r) ** 2 < 1.0
    on_plane = np.hypot(x, y) > r + 0.02
    shadowed = img_r < 0.1 + 0.5 * lit_value
    wrong = (shadowed != inside) & on_plane
    band = binary_dilation(inside, iterations=1) & ~binary_erosion(inside, iterations=1)
    # The shadow's extent across (y) and along (x) the light's direction, over the analytic.
    dark = shadowed & on_plane & (x > 0.6)
    ys, xs = y[dark], x[dark]
    span = (lambda v: float(v.max() - v.min())) if dark.any() else (lambda v: 0.0)
    return {
        "extent_y_over_analytic": span(ys) / (2 * r),
        "extent_x_over_analytic": span(xs) / (2 * r / np.cos(a)),
        "misclassified_px": int(np.count_nonzero(wrong)),
        "misclassified_beyond_1px": int(np.count_nonzero(wrong & ~band)),
        "shadow_px": int(np.count_nonzero(inside & on_plane)),
    }


def bench_shadow_map(repeats: int, size=SIZE, images: Path | None = None) -> dict:
    a = np.radians(45.0)
    light = vl.DistantLight((np.sin(a), 0.0, -np.cos(a)))
    lighting = vl.Lighting([light, vl.AmbientLight(1.0)])
    lit_value = 0.7 * np.cos(a)

    # VTK shadow map: the built-in backend's lights, then PyVista's shadow pass.
    pl = _shadow_plotter(size)
    lighting.apply(pl, backend="vtk")
    pl.enable_shadows()
    pl.screenshot(return_img=True)  # the first frame: after it, render() draws again

    def frame():
        pl.render()
        pl.ren_win.WaitForCompletion()

    t_map, _ = _median(frame, repeats)
    img_map = pl.screenshot(return_img=True)[..., 0] / 255.0
    pl.close()

    # The same on a square window (the shadow map's light camera then fits; see the docs).
    square = (size[1], size[1])
    pl = _shadow_plotter(square)
    lighting.apply(pl, backend="vtk")
    pl.enable_shadows()
    img_sq = pl.screenshot(return_img=True)[..., 0] / 255.0
    pl.close()

    pl = _shadow_plotter(size)
    t_rt, res = _median(lambda: vl.raytrace(pl, lighting, max_depth=0, progress=False), repeats)
    tracer = Tracer(vl.Scene.from_plotter(pl), lighting, max_depth=0)
    t_trace, _ = _median(lambda: tracer.render(progress=False), repeats)
    pl.close()
    if images is not None:
        _outline_figure(img_map, res.linear[..., 0], size, images / "raytrace-shadow-outline.png")
    return {
        "size": size,
        "shadow_map_frame_s": t_map,
        "raytrace_s": t_rt,
        "raytrace_trace_only_s": t_trace,
        "raytrace_over_shadow_map": t_rt / t_map,
        "shadow_map_errors": _shadow_errors(img_map, size, lit_value),
        "shadow_map_errors_square_window": _shadow_errors(img_sq, square, lit_value),
        "raytrace_errors": _shadow_errors(res.linear[..., 0], size, lit_value),
    }


def _outline_figure(img_map, img_rt, size, path: Path) -> None:
    """The two shadows side by side with the analytic outline drawn over them."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    r, h, a = 0.5, 1.5, np.radians(45.0)
    w, hh = size
    t = np.linspace(0, 2 * np.pi, 400)
    ex = h * np.tan(a) + r / np.cos(a) * np.cos(t)
    ey = r * np.sin(t)
    col = (ex - 1.0) / (1.5 * w / hh) * w / 2 + w / 2  # world -> pixel (parallel view)
    row = hh / 2 - ey / 1.5 * hh / 2
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.9))
    titles = ("VTK shadow map (enable_shadows)", "ray traced (one shadow ray per point)")
    for ax, img, title in zip(axes, (img_map, img_rt), titles, strict=True):
        ax.imshow(np.clip(img, 0, 1), cmap="gray", vmin=0, vmax=1)
        ax.plot(col - 0.5, row - 0.5, "r-", lw=0.8, label="analytic outline")
        ax.set_xlim(w * 0.35, w * 0.95)
        ax.set_ylim(hh * 0.85, hh * 0.15)
        ax.set_title(title, fontsize=10)
        ax.set_xticks([])
        ax.set_yticks([])
    axes[0].legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    save_figure(fig, path, dpi=90)
    plt.close(fig)


def write_images(directory: Path, size=(800, 600)) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    # The demo: VTK's pipeline, and ray traced with shadows and a reflective floor.
    lighting = demo_lighting()
    pl = demo_plotter(size, multi_samples=0)
    lighting.apply(pl, backend="vtk")
    pl.render()
    write_image(directory / "raytrace-demo-vtk.png", pl.screenshot(return_img=True))
    pl.close()
    pl = demo_plotter(size, multi_samples=0, reflective_floor=True)
    vl.raytrace(pl, lighting, max_depth=2, samples=4).save(directory / "raytrace-demo.png")
    pl.close()
    # Glass: a sphere with transmission in front of a striped wall.
    pl = pv.Plotter(off_screen=True, window_size=list(size))
    pl.set_background((0.95, 0.95, 0.97))
    wall = pv.Plane(
        center=(0, 2, 1.5),
        direction=(0, -1, 0),
        i_size=8,
        j_size=4,
        i_resolution=16,
        j_resolution=8,
    )
    wall.cell_data["stripe"] = np.arange(wall.n_cells) % 2
    vl.set_material(
        pl.add_mesh(wall, scalars="stripe", cmap="gray", clim=(-0.5, 1.5), show_scalar_bar=False),
        vl.Material(0.4, 0.7, 0.0, 1.0),
    )
    floor = pv.Plane(i_size=8, j_size=8)
    vl.set_material(pl.add_mesh(floor), vl.Material(0.3, 0.6, 0.1, 10, reflectivity=0.2))
    glass = pv.Sphere(radius=0.8, center=(-0.9, 0, 0.8), theta_resolution=128, phi_resolution=64)
    vl.set_material(
        pl.add_mesh(glass),
        vl.Material(0.0, 0.05, 0.8, 120, reflectivity=0.0, transmission=0.95, ior=1.5),
    )
    mirror = pv.Sphere(radius=0.6, center=(1.0, 0.3, 0.6), theta_resolution=96)
    vl.set_material(pl.add_mesh(mirror), vl.Material(0.05, 0.1, 0.8, 200, reflectivity=0.85))
    pl.camera_position = [(0.0, -5.5, 2.2), (0.0, 0.5, 0.8), (0, 0, 1)]
    lighting = vl.Lighting(
        [
            vl.AmbientLight(0.25),
            vl.PointLight((2.5, -3, 4), intensity=0.8),
            vl.DistantLight((0.3, 0.6, -1), intensity=0.4),
        ]
    )
    vl.raytrace(pl, lighting, max_depth=5, samples=4).save(directory / "raytrace-glass.png")
    pl.close()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, smaller sizes")
    parser.add_argument("--json", type=Path, help="write the numbers here")
    parser.add_argument("--images", type=Path, help="write the figures of docs/raytrace.md here")
    parser.add_argument("--only", choices=("overhead", "million", "locator", "shadowmap"))
    args = parser.parse_args(argv)
    repeats = 1 if args.quick else 3
    size = (320, 240) if args.quick else SIZE
    results: dict = {"machine": platform.platform(), "cpus": os.cpu_count()}
    if args.images:
        args.images.mkdir(parents=True, exist_ok=True)
    steps = {
        "overhead": lambda: bench_overhead(repeats, size),
        "million": lambda: bench_million(repeats, size, 100 if args.quick else 708),
        "locator": lambda: bench_locator(300 if args.quick else 2000),
        "shadowmap": lambda: bench_shadow_map(repeats, size, args.images),
    }
    for name, step in steps.items():
        if args.only and name != args.only:
            continue
        results[name] = step()
        print(name, json.dumps(results[name], indent=1, default=float))
    if args.images:
        write_images(args.images)
    if args.json:
        write_text(args.json, json.dumps(results, indent=1, default=float))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
