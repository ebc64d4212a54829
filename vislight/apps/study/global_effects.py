"""Global effects: shadows (VTK's shadow map, ray tracing) and ray depth.

``shadows``: a sphere above a plane under a distant light
(:func:`vislight.apps.study.exact.shadow_scene`). The exact reference casts an
analytic shadow ray from each pixel's hit point (docs/model.md, "Shadows"). Held
against it: VTK without shadows, VTK's shadow map
(``Plotter.enable_shadows()``, a ``vtkShadowMapPass``) and, where
:func:`vislight.raytrace` exists, the ray tracer with shadows off and on.

``global``: the ray tracer at ray depth 0..N with a reflective floor and
sphere, each image held against the deepest one (the change an extra bounce
makes), and shadows on against off. Needs :func:`vislight.raytrace`.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from vislight.apps.study import common
from vislight.apps.study.common import TWO_SIDED, Config, image_error, make_row
from vislight.apps.study.exact import camera_rays, exact_image, shadow_scene
from vislight.apps.study.interpolation import cast_mesh
from vislight.apps.study.plotting import column, time_vs_change
from vislight.io.output import save_figure
from vislight.renderers.lighting import Lighting

__all__ = ["raytracer", "run_global", "run_shadows"]


def raytracer() -> Any:
    """``vislight.raytrace`` if installed, else raise :class:`~vislight.apps.study.Missing`."""
    from vislight.apps.study import Missing

    try:
        from vislight.renderers.raytrace import raytrace as fn
    except Exception as exc:
        raise Missing(f"vislight.raytrace is not available ({type(exc).__name__}: {exc})") from exc
    return fn


def _rt_image(result: Any) -> np.ndarray:
    img = np.asarray(result.image, dtype=np.float64)
    return img[..., :3]


def _rt_seconds(result: Any, wall: float) -> float:
    stats = getattr(result, "stats", None)
    for key in ("seconds", "time", "total_seconds"):
        value = stats.get(key) if isinstance(stats, dict) else getattr(stats, key, None)
        if isinstance(value, int | float):
            return float(value)
    return wall


def _time_raytrace(fn: Any, reps: int) -> tuple[Any, float]:
    walls = []
    result = None
    for _ in range(reps + 1):
        t0 = time.perf_counter()
        result = fn()
        walls.append(time.perf_counter() - t0)
    return result, 1e3 * float(np.median(walls[1:] if len(walls) > 1 else walls))


def run_shadows(config: Config, log: Any = print) -> list[dict]:
    """VTK's shadow map and the ray tracer's shadows against exact shadows."""
    scene = shadow_scene()
    res = (48, 1) if config.quick else (128, 1)
    pl = scene.plotter(config.size, res)
    triangles = sum(int(o.mesh(r).n_cells) for o, r in zip(scene.objects, res, strict=True))
    rays = camera_rays(pl)
    ref, ids, _ = exact_image(scene, rays, shadows=True)
    unshadowed, _, _ = exact_image(scene, rays, shadows=False)
    sphere_hit = cast_mesh(scene.objects[0].mesh(res[0]), rays).hit
    exact_sphere = scene.objects[0].intersect(rays.origins, rays.directions) < np.inf
    mask = (ids >= 0) & (sphere_hit == exact_sphere)
    reps = max(1, config.repeats // 3)
    rows: list[dict] = []
    results: dict[tuple[str, str], dict] = {}
    t_exact = common.time_median(lambda: exact_image(scene, rays, shadows=True), reps)
    t_plain = common.time_median(lambda: exact_image(scene, rays, shadows=False), reps)
    results[("no-shadows", "numpy-analytic")] = {
        "time_ms": t_plain, **image_error(unshadowed, ref, ids >= 0)}  # fmt: skip
    results[("exact-shadows", "numpy-analytic")] = {
        "time_ms": t_exact, **image_error(ref, ref, ids >= 0)}  # fmt: skip

    lighting = Lighting(scene.lights, two_sided=TWO_SIDED)
    lighting.apply(pl, backend="vtk")
    frame = common.frame_timer(pl)
    img = common.screenshot(pl)
    m = mask & common.depth_mask(pl)
    results[("no-shadows", "vtk-builtin")] = {
        "time_ms": common.time_median(frame, config.repeats),
        **image_error(img, ref, m)}  # fmt: skip
    pl2 = scene.plotter(config.size, res)
    lighting2 = Lighting(scene.lights, two_sided=TWO_SIDED)
    lighting2.apply(pl2, backend="vtk")
    pl2.enable_shadows()
    scene.set_camera(pl2)
    frame2 = common.frame_timer(pl2)
    img2 = common.screenshot(pl2)
    times = common.time_alternating({"plain": frame, "map": frame2}, config.repeats)
    results[("no-shadows", "vtk-builtin")]["time_ms"] = times["plain"]
    results[("shadow-map", "vtk-builtin")] = {
        "time_ms": times["map"],
        **image_error(img2, ref, mask & common.depth_mask(pl2))}  # fmt: skip
    panels = {"exact shadows": ref, "VTK, no shadows": img, "VTK shadow map": img2}
    try:
        rt = raytracer()
        for shadows in (False, True):
            result, ms = _time_raytrace(lambda s=shadows: rt(pl, lighting, max_depth=0,
                                                             shadows=s), reps)  # fmt: skip
            results[("ray-traced-shadows" if shadows else "no-shadows", "raytrace")] = {
                "time_ms": ms, **image_error(_rt_image(result), ref, mask)}  # fmt: skip
            if shadows:
                panels["ray-traced shadows"] = _rt_image(result)
    except Exception as exc:
        log(f"  shadows: ray tracer not measured: {exc}")
    common.save_gallery(config, "shadows", panels)
    for (variant, renderer), v in results.items():
        rows.append(
            make_row(
                "shadows",
                variant,
                renderer,
                config,
                scene=scene.name,
                triangles=0 if renderer == "numpy-analytic" else triangles,
                pixels=int(mask.sum()),
                lights=1,
                note="reference: exact analytic shadows",
                time_ratio=v["time_ms"] / results[("no-shadows", renderer)]["time_ms"]
                if ("no-shadows", renderer) in results
                else "",
                **v,
            )  # fmt: skip
        )
    log(
        "  shadows: "
        + ", ".join(
            f"{k[1]}/{k[0]} dE {v['delta_e_mean']:.2f} {v['time_ms']:.1f} ms"
            for k, v in results.items()
        )
    )
    lighting.remove(pl)
    pl.close()
    pl2.close()
    return rows


def run_global(config: Config, log: Any = print) -> list[dict]:
    """Ray depth 0..N and shadows on/off with the ray tracer: time against change."""
    rt = raytracer()
    from vislight.core.materials import Material

    scene = shadow_scene()
    scene = scene.replace(
        materials=(
            Material(
                ambient=0.1,
                diffuse=0.5,
                specular=0.4,
                shininess=64,
                color=(0.9, 0.5, 0.3),
                reflectivity=0.4,
            ),
            Material(
                ambient=0.2,
                diffuse=0.6,
                specular=0.2,
                shininess=16,
                color=(0.8, 0.8, 0.8),
                reflectivity=0.5,
            ),
        )  # fmt: skip
    )
    res = (48, 1) if config.quick else (128, 1)
    pl = scene.plotter(config.size, res)
    triangles = sum(int(o.mesh(r).n_cells) for o, r in zip(scene.objects, res, strict=True))
    lighting = Lighting(scene.lights, two_sided=TWO_SIDED)
    depths = (0, 1, 2) if config.quick else (0, 1, 2, 3, 4, 6, 8)
    reps = 1 if config.quick else 3
    images, times, stats = {}, {}, {}
    fns = {
        (depth, shadows): partial(rt, pl, lighting, max_depth=depth, shadows=shadows)
        for shadows in (True, False) for depth in depths
    }  # fmt: skip
    for key, fn in fns.items():
        result = fn()
        images[key] = _rt_image(result)
        stats[key] = dict(getattr(result, "stats", {}).get("rays", {}))
    times = common.time_alternating(fns, reps, warmup=0)
    deepest = images[(depths[-1], True)]
    common.save_gallery(
        config,
        "global",
        {f"depth {d}, shadows": images[(d, True)] for d in depths[:3]}
        | {"depth 0, no shadows": images[(0, False)]},
    )
    rays = camera_rays(pl)
    _, ids, _ = exact_image(scene, rays)
    mask = ids >= 0
    rows = []
    for (depth, shadows), img in images.items():
        v = image_error(img, deepest, mask)
        rows.append(
            make_row(
                "global",
                f"depth={depth} shadows={'on' if shadows else 'off'}",
                "raytrace",
                config,
                scene=scene.name,
                triangles=triangles,
                pixels=int(mask.sum()),
                lights=1,
                depth=depth,
                time_ms=times[(depth, shadows)],
                time_ratio=times[(depth, shadows)] / times[(0, False)],
                note=f"change against depth {depths[-1]} with shadows; "
                f"rays {stats[(depth, shadows)]}",
                **v,
            )  # fmt: skip
        )
    log(f"  global: {len(rows)} ray-traced variants")
    pl.close()
    return rows


run = run_shadows


def plot_global(rows: Sequence[dict], out: Path, plt: Any) -> list[Path]:
    """This experiment's plots of ``rows`` into the folder ``out``; returns their paths."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.0))
    for shadows, colour in (("on", "tab:blue"), ("off", "tab:orange")):
        s = sorted((r for r in rows if str(r["variant"]).endswith(f"shadows={shadows}")),
                   key=lambda r: float(r["depth"]))  # fmt: skip
        depth = column(s, "depth")
        ax1.plot(depth, column(s, "time_ms"), "-o", color=colour, label=f"shadows {shadows}")
        ax2.plot(depth, column(s, "delta_e_mean"), "-o", color=colour, label=f"shadows {shadows}")
        ax2.plot(
            depth, column(s, "delta_e_p95"), ":", color=colour, label=f"p95, shadows {shadows}"
        )
    ax1.set_xlabel("max ray depth")
    ax1.set_ylabel("time, ms (median)")
    ax1.set_title("ray tracer: cost of depth and shadows")
    ax2.set_xlabel("max ray depth")
    ax2.set_ylabel("CIEDE2000 vs the deepest image with shadows")
    ax2.set_title("change an extra bounce makes")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    path = out / "global.png"
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return [path]


def plot_shadows(rows: Sequence[dict], out: Path, plt: Any) -> list[Path]:
    """The shadows experiment's plot: time against how much each variant changes."""
    return time_vs_change(rows, out, plt, "shadows")
