"""Scaling: each renderer's time as the work grows, and its growth exponent.

Work is varied one kind at a time on the analytic sphere: triangles (mesh
resolution), point lights (1 to 8) and pixels (window size). Each point is
the median frame time (VTK built-in, vislight's shader, the ray tracer at
depth 0 without shadows, and numpy+embree Phong); the variants at one work
point are timed in alternation. The growth exponent ``b`` of
``time ~ work^b`` is the least-squares log-log slope over the upper half of
the range (where the work, not fixed overhead, dominates); see
:func:`scaling_fits`. Every row also carries its error
against the exact image, so a renderer that got faster by being wrong shows.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vislight.apps.study import common
from vislight.apps.study.common import TWO_SIDED, Config, fit_exponent, image_error, make_row
from vislight.apps.study.exact import camera_rays, exact_image, sphere_scene
from vislight.apps.study.interpolation import MeshHits, mesh_image
from vislight.apps.study.plotting import MARKERS, column, matplotlib_null
from vislight.core.lights import AmbientLight, PointLight
from vislight.io.output import save_figure
from vislight.renderers.lighting import Lighting

__all__ = ["run"]


def _lights(count: int) -> tuple:
    out = [AmbientLight((0.08, 0.08, 0.08))]
    for k in range(count):
        a = 2 * np.pi * k / max(count, 1) + 0.3
        out.append(PointLight((4 * np.cos(a), -3.0 + 1.5 * np.sin(a), 2.5),
                              intensity=1.0 / count))  # fmt: skip
    return tuple(out)


def _renderers(pl: Any, lighting: Lighting, mesh: Any, rays: Any, material: Any, log: Any):
    """Name -> (frame function, image function) for every renderer available."""
    out = {}
    for backend, name in (("vtk", "vtk-builtin"), ("shader", "shader")):
        try:
            # one plotter per backend: copy the scene into a fresh plotter
            import pyvista as pv

            from vislight.plots.actors import set_material

            p = pv.Plotter(off_screen=True, window_size=list(pl.window_size))
            p.ren_win.SetMultiSamples(0)
            p.set_background((0.0, 0.0, 0.0))
            set_material(p.add_mesh(mesh, smooth_shading=True), material)
            p.camera_position = pl.camera_position
            p.camera.view_angle = pl.camera.view_angle
            lighting.apply(p, backend=backend)
            frame = common.frame_timer(p)
            out[name] = (frame, lambda p=p: common.screenshot(p), p)
        except Exception as exc:  # pragma: no cover - depends on the backend
            log(f"  scaling: {name} unavailable: {exc!r}")
    try:
        from vislight.apps.study.global_effects import _rt_image, raytracer

        rt = raytracer()
        base = out["vtk-builtin"][2]

        def rt_frame(base=base) -> Any:
            return rt(base, lighting, max_depth=0, shadows=False)

        out["raytrace"] = (rt_frame, lambda: _rt_image(rt_frame()), None)
    except Exception as exc:
        log(f"  scaling: raytrace unavailable: {exc!r}")

    def np_frame() -> Any:
        return mesh_image(MeshHits(mesh, rays), rays, lighting, material)

    out["numpy+embree"] = (np_frame, np_frame, None)
    return out


def _measure(points: list[tuple[float, Any, tuple[int, int], int]], config: Config, log: Any,
             kind: str) -> list[dict]:  # fmt: skip
    """Set up every work point first, then time all of them in one alternating loop.

    ``points`` holds ``(work, scene, window size, sphere resolution)``.
    """
    label = "sphere resolution" if kind == "triangles" else kind
    setups = []
    for work, scene, size, res in points:
        pl = scene.plotter(size, res)
        mesh = scene.objects[0].mesh(res)
        rays = camera_rays(pl)
        ref, ids, _ = exact_image(scene, rays)
        lighting = Lighting(scene.lights, two_sided=TWO_SIDED)
        renderers = _renderers(pl, lighting, mesh, rays, scene.materials[0], log)
        mask = (ids == 0) & MeshHits(mesh, rays).hit
        setups.append((work, scene, size, pl, mesh, ref, mask, renderers))
    reps = max(1, config.repeats // 3)
    fast, slow = {}, {}
    for i, (*_, renderers) in enumerate(setups):
        for name, (frame, _, _) in renderers.items():
            (slow if name in ("raytrace", "numpy+embree") else fast)[(i, name)] = frame
    times = common.time_alternating(fast, config.repeats)
    times.update(common.time_alternating(slow, reps))
    rows = []
    for i, (work, scene, size, pl, mesh, ref, mask, renderers) in enumerate(setups):
        for name, (_, image_fn, p) in renderers.items():
            img = image_fn()
            m = mask & common.depth_mask(p) if p is not None else mask
            rows.append(
                make_row(
                    "scaling",
                    kind,
                    name,
                    config,
                    scene="sphere",
                    triangles=int(mesh.n_cells),
                    pixels=size[0] * size[1],
                    lights=len(scene.lights) - 1,
                    time_ms=times[(i, name)],
                    note=f"{label}={work:g}; window {size[0]}x{size[1]}",
                    **image_error(img, ref, m),
                )  # fmt: skip
            )
        log(f"  scaling {label}={work:g}: "
            + ", ".join(f"{k} {times[(i, k)]:.1f} ms" for k in renderers))  # fmt: skip
        for _, _, p in renderers.values():
            if p is not None:
                p.close()
        pl.close()
    return rows


def run(config: Config, log: Any = print) -> list[dict]:
    """Run the scaling experiment; returns its rows."""
    if config.quick:
        resolutions, light_counts = (16, 64), (1, 4)
        sizes = ((80, 60), (160, 120))
    else:
        resolutions, light_counts = (16, 32, 64, 128, 256, 512), (1, 2, 4, 8)
        sizes = ((160, 120), (320, 240), (640, 480), (1280, 960))
    size = config.size
    rows: list[dict] = []
    base = sphere_scene()
    rows += _measure([(r, base, size, r) for r in resolutions], config, log, "triangles")
    rows += _measure([(c, base.replace(lights=_lights(c)), size, 64) for c in light_counts],
                     config, log, "lights")  # fmt: skip
    rows += _measure([(s[0] * s[1], base, s, 64) for s in sizes], config, log, "pixels")
    return rows


def scaling_fits(rows: Sequence[dict]) -> list[dict]:
    """Growth exponent per renderer and kind of work, from the scaling rows."""
    fits = []
    for variant in dict.fromkeys(r["variant"] for r in rows):
        key = {"triangles": "triangles", "lights": "lights", "pixels": "pixels"}[variant]
        for renderer in dict.fromkeys(r["renderer"] for r in rows if r["variant"] == variant):
            s = [r for r in rows if r["variant"] == variant and r["renderer"] == renderer]
            x, t = column(s, key), column(s, "time_ms")
            ok = np.isfinite(x) & np.isfinite(t) & (x > 0) & (t > 0)
            if ok.sum() < 2:
                continue
            x, t = x[ok], t[ok]
            # the upper half of the range: where the work, not fixed cost, dominates
            upper = x >= np.sort(x)[len(x) // 2 - (1 if len(x) > 2 else 0)]
            fits.append({"renderer": renderer, "work": variant,
                         "b": fit_exponent(x[upper], t[upper]),
                         "range": f"{x[upper].min():g}..{x[upper].max():g}"})  # fmt: skip
    return fits


def plot_scaling(rows: Sequence[dict], out: Path, plt: Any) -> list[Path]:
    """This experiment's plots of ``rows`` into the folder ``out``; returns their paths."""
    kinds = [k for k in ("triangles", "lights", "pixels") if any(r["variant"] == k for r in rows)]
    fits = {(f["renderer"], f["work"]): f["b"] for f in scaling_fits(rows)}
    fig, axes = plt.subplots(1, len(kinds), figsize=(4.6 * len(kinds), 4.0), squeeze=False)
    for ax, kind in zip(axes[0], kinds, strict=True):
        sub = [r for r in rows if r["variant"] == kind]
        for renderer in dict.fromkeys(r["renderer"] for r in sub):
            s = sorted((r for r in sub if r["renderer"] == renderer), key=lambda r: float(r[kind]))
            b = fits.get((renderer, kind), math.nan)
            ax.plot(column(s, kind), column(s, "time_ms"), marker=MARKERS.get(renderer, "o"),
                    label=f"{renderer} (b = {b:.2f})")  # fmt: skip
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.xaxis.set_minor_formatter(matplotlib_null())
        if kind == "lights":
            counts = sorted({int(float(r["lights"])) for r in sub})
            ax.set_xticks(counts, [str(c) for c in counts])
        ax.set_xlabel(kind)
        ax.set_ylabel("time, ms (median)")
        ax.set_title(f"cost against {kind}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    path = out / "scaling.png"
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return [path]
