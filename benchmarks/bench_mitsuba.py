"""A whole ray-traced figure: vislight against raw Embree and against Mitsuba 3.

The figure: a sphere of 318,400 triangles (``pv.Sphere`` at resolution 400) on a floor,
1024x768, one ray per pixel, an ambient light and a point light casting shadows. Three
scenes: **direct** light with shadows (``max_depth=0``), a **mirror floor** (floor
``reflectivity=0.3``) with 2 bounces (``max_depth=2``), and the direct scene as a **small
plot** (the sphere at resolution 100: 19,602 triangles).

- **vislight**: the whole ``vl.raytrace(plotter, ...)`` call of a freshly built plot:
  scene extraction from the plotter, Embree BVH build (the geometry and surface caches are
  off while it runs), tracing and shading (for these scenes the tracer's one-pass frame,
  :func:`vislight.renderers.raytrace._kernels.frame`).
- **vislight, second frame**: the same plot again after a camera move of a degree, the
  caches on (the BVH and the scene arrays reused): against Mitsuba's ``render``
  alone.
- **raw Embree**: every ray that render cast, recorded and replayed through the same
  Embree scene's compiled queries on every core (``bench_raytrace.replayer``:
  :mod:`vislight.rays.rtc`'s ``nearest32`` for camera and mirror rays,
  ``occluded`` for shadow rays, each kind joined into one call and ordered along a
  Morton curve; casting the rays to float32 and ordering them is not timed): the
  fastest way this machine casts those rays. Two ratios against it: vislight's whole
  figure over the rays, and vislight's **tracing phase** (``stats["seconds"]["trace"]``:
  the pixels traced, shaded and summed, after the scene and the BVH) over the rays.
- **Embree's own work**: a new Embree scene of the same triangles (buffers filled,
  BVH built: ``commit``) plus the same rays (:func:`build_and_rays`): the honest
  baseline of a whole figure, which must build its BVH too. Ratio: vislight's whole
  figure over it.
- **Mitsuba 3** ``llvm_ad_rgb``: ``mi.load_dict`` of the same triangles (vertex
  normals included), camera and lights (which builds its BVH), then ``mi.render`` at
  1 sample per pixel: the ``direct`` integrator (one emitter sample, no BSDF sample) for
  the first scene, the ``path`` integrator with ``max_depth=3`` (2 bounces) and a
  diffuse/conductor ``blendbsdf`` floor for the second. Mitsuba's LLVM variant needs
  ``DRJIT_LIBLLVM_PATH`` (set here to Debian's ``libLLVM.so.19.1`` when not set); where
  Mitsuba or LLVM is missing, its rows are skipped with a message. Its ``load_dict``
  (scene and BVH) and ``render`` are also timed apart.

All timed interleaved (vislight, Mitsuba, vislight, ...), after a warm-up of each
(numba's and Dr.Jit's kernels compiled and cached), median of repeats, in one process.
The ratios taken in the same run are what count (docs/benchmarks.md).

Also: the growth of vislight's figure time with the number of triangles, as the
exponent ``b`` of ``t ~ c n^b``.

Run ``python benchmarks/bench_mitsuba.py`` (``--quick``, ``--json FILE``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import pyvista as pv

import vislight as vl
from vislight.renderers.raytrace import Tracer

sys.path.insert(0, str(Path(__file__).parent))
from bench_raytrace import coherent_order, replayer  # noqa: E402

SIZE = (1024, 768)
LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"


def figure_plotter(resolution: int = 400, mirror: bool = False, size=SIZE) -> pv.Plotter:
    pl = pv.Plotter(off_screen=True, window_size=list(size))
    pl.ren_win.SetMultiSamples(0)
    pl.set_background((0.9, 0.92, 0.95))
    sphere = pv.Sphere(
        radius=1.0, center=(0, 0, 1.0), theta_resolution=resolution, phi_resolution=resolution
    )
    vl.set_material(pl.add_mesh(sphere), vl.Material(0.2, 0.6, 0.5, 40, color=(0.9, 0.4, 0.3)))
    floor = pv.Plane(i_size=8, j_size=8, i_resolution=1, j_resolution=1)
    vl.set_material(
        pl.add_mesh(floor),
        vl.Material(0.2, 0.6, 0.1, 10, reflectivity=0.3 if mirror else 0.0),
    )
    pl.camera_position = [(0.0, -6.0, 3.0), (0.0, 0.0, 0.8), (0.0, 0.0, 1.0)]
    pl.camera.view_angle = 30.0
    return pl


LIGHTS = [vl.AmbientLight(0.15), vl.PointLight((2.5, -3.0, 5.0), intensity=1.0)]


def _mitsuba():
    """The mitsuba module in its ``llvm_ad_rgb`` variant, or a reason why not."""
    os.environ.setdefault("DRJIT_LIBLLVM_PATH", LLVM)
    try:
        import mitsuba as mi

        mi.set_variant("llvm_ad_rgb")
    except Exception as exc:  # not installed, or no LLVM: a benchmark, not a test
        return None, f"{type(exc).__name__}: {exc}"
    return mi, ""


def mitsuba_dict(mi, scene: vl.Scene, lighting: vl.Lighting, mirror: bool) -> dict:
    """The same triangles, camera and point light as a Mitsuba scene description."""
    cam = scene.camera
    w, h = scene.window_size
    d = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 3}
        if mirror
        else {"type": "direct", "emitter_samples": 1, "bsdf_samples": 0},
        "sensor": {
            "type": "perspective",
            "fov": float(cam.view_angle),
            "fov_axis": "y",
            "to_world": mi.ScalarTransform4f().look_at(
                origin=cam.position.tolist(),
                target=cam.focal_point.tolist(),
                up=cam.view_up.tolist(),
            ),
            "film": {"type": "hdrfilm", "width": w, "height": h, "rfilter": {"type": "box"}},
            "sampler": {"type": "independent", "sample_count": 1},
        },
    }
    for i, m in enumerate(scene.meshes):
        mesh = mi.Mesh(
            f"mesh{i}",
            vertex_count=m.points.shape[0],
            face_count=m.n_triangles,
            has_vertex_normals=True,
            has_vertex_texcoords=False,
        )
        params = mi.traverse(mesh)
        params["vertex_positions"] = mi.Float(np.ravel(m.points).astype(np.float32))
        params["faces"] = mi.UInt32(np.ravel(m.triangles).astype(np.uint32))
        params["vertex_normals"] = mi.Float(np.ravel(m.normals).astype(np.float32))
        params.update()
        rgb = {"type": "rgb", "value": m.material.diffuse.tolist()}
        bsdf: dict = {"type": "diffuse", "reflectance": rgb}
        if m.material.reflectivity > 0:
            bsdf = {"type": "blendbsdf", "weight": float(m.material.reflectivity),
                    "a": bsdf, "b": {"type": "conductor"}}  # fmt: skip
        mesh.set_bsdf(mi.load_dict(bsdf))
        d[f"mesh{i}"] = mesh
    for i, light in enumerate(lighting.lights):
        if isinstance(light, vl.PointLight):
            d[f"light{i}"] = {
                "type": "point",
                "position": light.position.tolist(),
                "intensity": {"type": "rgb", "value": (light.matrix[1] * 25.0).tolist()},
            }
        elif isinstance(light, vl.AmbientLight):
            d[f"light{i}"] = {"type": "constant", "radiance": {"type": "rgb",
                              "value": light.matrix[0].tolist()}}  # fmt: skip
    return d


def build_and_rays(tracer, record: list):
    """Embree's own work on the figure: a new Embree scene of the tracer's triangles
    (:class:`~vislight.rays.rtc.RtcScene`, its buffers filled and its BVH
    built: ``commit``) and then the very rays the tracer cast (:func:`replayer`'s
    casts, on that scene). The float32 vertices and uint32 indices are made before
    (untimed), as the rays are (in :func:`coherent_order`)."""
    from vislight.rays import rtc

    geo = tracer.geometry
    vertices = np.ascontiguousarray(geo.points - geo.center, dtype=np.float32)
    triangles = np.ascontiguousarray(geo.tris, dtype=np.uint32)
    kinds: dict[str, list] = {}
    for kind, o, d, tfar in record:
        n = o.shape[0]
        t32 = np.full(n, np.inf, np.float32) if tfar is None else np.maximum(tfar, 0)
        rays = (o - geo.center, d, t32)
        kinds.setdefault(kind, []).append([np.asarray(x, np.float32) for x in rays])
    joined = {}
    for k, v in kinds.items():
        o32, d32, t32 = (np.concatenate([b[i] for b in v]) for i in range(3))
        idx = coherent_order(o32, d32, geo.diagonal)  # as replayer() orders them
        joined[k] = [np.ascontiguousarray(x[idx]) for x in (o32, d32, t32)]

    def run() -> None:
        scene = rtc.RtcScene()
        scene.add_triangles(vertices, triangles)
        scene.commit()
        if "intersect" in joined:
            rtc.nearest(scene, *joined["intersect"], coherent=True)
        if "occluded" in joined:
            rtc.occluded(scene, *joined["occluded"])

    return run


def bench_scene(mirror: bool, repeats: int, resolution: int = 400) -> dict:
    """One scene, every contender interleaved (see the module's docstring).

    ``vislight`` is a figure of a freshly built plot: the geometry and surface caches are
    off while it runs, so every call extracts the scene and builds its BVH, as the first
    figure of a new plot does. ``vislight_second_frame`` is the next frame of the same plot after a
    camera move (the caches on: the BVH and scene arrays reused), to set against
    Mitsuba's ``render`` alone.
    """
    from vislight.plots import scene as extraction
    from vislight.rays import embree

    depth = 2 if mirror else 0
    pl = figure_plotter(resolution=resolution, mirror=mirror)
    lighting = vl.Lighting(LIGHTS)
    rec = vl.raytrace(pl, lighting, max_depth=depth, progress=False, record_rays=True)
    tracer = Tracer(vl.Scene.from_plotter(pl), lighting, max_depth=depth)
    last: dict = {}
    traced: list[float] = []  # vislight's tracing phase (stats "trace") per timed run
    mi_parts: dict[str, list[float]] = {"load": [], "render": []}

    def run_vislight():  # a freshly built plot: no BVH and no surface kept from before
        cache, embree.GEOMETRY_CACHE = embree.GEOMETRY_CACHE, None
        surfaces, extraction.SURFACE_CACHE = extraction.SURFACE_CACHE, None
        try:
            last["vl"] = vl.raytrace(pl, lighting, max_depth=depth, progress=False)
        finally:
            embree.GEOMETRY_CACHE = cache
            extraction.SURFACE_CACHE = surfaces
        traced.append(last["vl"].stats["seconds"]["trace"])

    turn = [1.0]

    def run_second_frame():
        turn[0] = -turn[0]  # the camera swings back and forth by a degree
        pl.camera.azimuth = turn[0]
        vl.raytrace(pl, lighting, max_depth=depth, progress=False)

    fns = {
        "vislight": run_vislight,
        "vislight_second_frame": run_second_frame,
        "raw_embree": replayer(tracer, rec.rays),
        "embree_build_and_rays": build_and_rays(tracer, rec.rays),
    }
    mi, why = _mitsuba()
    if mi is not None:
        scene = vl.Scene.from_plotter(pl)

        def run_mitsuba():
            t0 = time.perf_counter()
            sc = mi.load_dict(mitsuba_dict(mi, scene, lighting, mirror))  # incl. its BVH
            t1 = time.perf_counter()
            last["mi"] = np.asarray(mi.render(sc, spp=1))
            mi_parts["load"].append(t1 - t0)
            mi_parts["render"].append(time.perf_counter() - t1)

        fns["mitsuba"] = run_mitsuba
    times = _alternate(fns, repeats)
    med = {k: statistics.median(v) for k, v in times.items()}
    trace = statistics.median(traced[-repeats:])
    out = {
        "scene": ("mirror floor, 2 bounces" if mirror else "direct light + shadows")
        + ("" if resolution == 400 else f", sphere resolution {resolution}"),
        "triangles": last["vl"].stats["triangles"],
        "rays": last["vl"].stats["rays"],
        "median_s": med,
        "vislight_trace_s": trace,
        "phases": last["vl"].stats["seconds"],
        "vislight_threads": last["vl"].stats["threads"],
        "vislight_over_raw_embree": med["vislight"] / med["raw_embree"],
        "vislight_over_embree_build_and_rays": med["vislight"] / med["embree_build_and_rays"],
        "trace_over_raw_embree": trace / med["raw_embree"],
    }
    if mi is not None:
        out["vislight_over_mitsuba"] = med["vislight"] / med["mitsuba"]
        out["mitsuba_s"] = {k: statistics.median(v[-repeats:]) for k, v in mi_parts.items()}
        out["second_frame_over_mitsuba_render"] = (
            med["vislight_second_frame"] / out["mitsuba_s"]["render"]
        )
    else:
        out["mitsuba_skipped"] = why
    pl.close()
    return out


def _alternate(fns: dict, repeats: int) -> dict[str, list[float]]:
    for fn in fns.values():
        fn()  # warm-up: numba's and Dr.Jit's kernels compiled (and cached)
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(repeats):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t0)
    return times


def growth_triangles(repeats: int, quick: bool) -> dict:
    """vislight's figure time (direct light + shadows) against the sphere's triangles."""
    res = [100, 200, 400] if quick else [100, 200, 400, 800]
    tris, secs = [], []
    lighting = vl.Lighting(LIGHTS)
    for r in res:
        pl = figure_plotter(resolution=r)
        last: dict = {}

        def run(pl=pl, last=last):
            last["res"] = vl.raytrace(pl, lighting, max_depth=0, progress=False)

        secs.append(statistics.median(_alternate({"x": run}, repeats)["x"]))
        tris.append(last["res"].stats["triangles"])
        pl.close()
    b = float(np.polyfit(np.log(tris), np.log(secs), 1)[0])
    return {"triangles": tris, "seconds": secs, "exponent": b}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json")
    args = ap.parse_args()
    reps = 3 if args.quick else 7
    res = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "scenes": [
            bench_scene(False, reps),
            bench_scene(True, reps),
            bench_scene(False, reps, resolution=100),  # 19,602 + 2 triangles
        ],
        "growth": growth_triangles(max(reps // 2, 2), args.quick),
    }
    for s in res["scenes"]:
        m = s["median_s"]
        print(f"{s['scene']}: vislight {m['vislight']:.3f} s "
              f"(tracing {s['vislight_trace_s']:.3f})")  # fmt: skip
        print(
            f"  raw Embree, the same rays: {m['raw_embree']:.3f} s; vislight total "
            f"x{s['vislight_over_raw_embree']:.2f}, tracing x{s['trace_over_raw_embree']:.2f}"
        )
        print(f"  Embree's own work, BVH build + the same rays: "
              f"{m['embree_build_and_rays']:.3f} s; vislight total "
              f"x{s['vislight_over_embree_build_and_rays']:.2f}")  # fmt: skip
        if "mitsuba" in m:
            ms = s["mitsuba_s"]
            print(
                f"  Mitsuba llvm_ad_rgb {m['mitsuba']:.3f} s (load_dict {ms['load']:.3f}, "
                f"render {ms['render']:.3f}); vislight x{s['vislight_over_mitsuba']:.2f}"
            )
            print(
                f"  second frame after a camera move {m['vislight_second_frame']:.3f} s: "
                f"x{s['second_frame_over_mitsuba_render']:.2f} Mitsuba's render alone"
            )
        else:
            print(f"  Mitsuba skipped ({s['mitsuba_skipped']})")
        print("  phases:", {k: round(v, 3) for k, v in s["phases"].items()},
              f"threads {s['vislight_threads']}")  # fmt: skip
    g = res["growth"]
    print(f"growth: time ~ triangles^{g['exponent']:.2f} ({g['triangles']})")
    print(res["machine"])
    if args.json:
        from vislight.io.output import write_text

        write_text(args.json, json.dumps(res, indent=1, default=float))


if __name__ == "__main__":
    main()
