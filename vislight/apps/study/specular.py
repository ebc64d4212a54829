"""Specular model: Phong, Blinn-Phong at 4 alpha and at alpha, and VTK's, against exact Phong.

docs/model.md, "The colour of a point": Phong ``S = max(r.v, 0)^alpha``; Blinn-Phong
``S = max(n.h, 0)^(k alpha)``, ``k = 4`` by default (the 4-alpha rule),
``k = 1`` plain. The rule comes from ``r.v = cos(2 theta_h)`` when ``n``,
``l`` and ``v`` lie in one plane and ``theta_h`` (the angle between ``n`` and
``h``) is small: ``cos(2x)^alpha ~ exp(-2 alpha x^2) ~ cos(x)^(4 alpha)``. It
holds for narrow highlights seen near the mirror direction and breaks where
the highlight is wide (low alpha) or the light grazes the surface (``l`` and
``v`` far apart, out of the plane of ``n``).

Two sweeps, each on an analytic surface (exact hit points and normals, so
only the model differs):

- ``sphere``: a point light moved around the sphere; ``angle_deg`` is the
  angle light-centre-camera (0: light behind the camera; 170: behind the
  sphere, the highlight at the silhouette);
- ``plane``: a distant light at elevation ``angle_deg`` above the plane,
  facing the camera (90: overhead; 5: grazing).

VTK's built-in pipeline renders a fine mesh of the same surface (its error
includes a little tessellation), vislight's shader renders Blinn-Phong 4a.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from vislight.apps.study import common
from vislight.apps.study.common import TWO_SIDED, Config, image_error, make_row
from vislight.apps.study.exact import (
    AnalyticPlane,
    AnalyticScene,
    camera_rays,
    exact_image,
    sphere_scene,
)
from vislight.apps.study.plotting import column
from vislight.core.lights import AmbientLight, DistantLight
from vislight.core.materials import Material
from vislight.io.output import save_figure
from vislight.kernel.model import shade
from vislight.plots.actors import set_material
from vislight.renderers.lighting import Lighting

__all__ = ["plane_light_scene", "run"]

MODELS = {
    "phong": dict(model="phong"),
    "blinn-phong-4a": dict(model="blinn-phong", blinn_scale=4.0),
    "blinn-phong-a": dict(model="blinn-phong", blinn_scale=1.0),
}


def plane_light_scene(elevation: float = 30.0, shininess: float = 32.0) -> AnalyticScene:
    """A 6 x 6 plane seen from 31 degrees, a distant light at ``elevation`` facing the camera."""
    e = np.radians(elevation)
    to_light = np.array([0.15, np.cos(e), np.sin(e)])
    return AnalyticScene(
        "plane",
        (AnalyticPlane(i_size=6.0, j_size=6.0),),
        (
            Material(
                ambient=0.1,
                diffuse=0.5,
                specular=0.6,
                shininess=shininess,
                color=(0.35, 0.55, 0.85),
            ),
        ),  # fmt: skip
        (AmbientLight((0.1, 0.1, 0.1)), DistantLight(tuple(-to_light), intensity=1.0)),
        ((0.0, -5.0, 3.0), (0.0, 0.5, 0.0), (0.0, 0.0, 1.0)),
        view_angle=45.0,
    )


def _settings(config: Config) -> dict[str, Any]:
    if config.quick:
        return {"alphas": (2.0, 64.0), "sphere": (30.0, 120.0, 165.0), "plane": (60.0, 10.0),
                "res": 48}  # fmt: skip
    return {
        "alphas": (1.0, 4.0, 16.0, 64.0, 256.0),
        "sphere": (0, 20, 40, 60, 80, 100, 120, 140, 160, 170),
        "plane": (90, 60, 40, 30, 20, 10, 5, 2),
        "res": 160,
    }


def _scene(kind: str, angle: float, alpha: float) -> AnalyticScene:
    if kind == "sphere":
        return sphere_scene(light_angle=float(angle), specular=0.6, shininess=alpha)
    return plane_light_scene(float(angle), alpha)


def _plotters(kind: str, config: Config, res: int) -> dict[str, tuple[Any, Lighting]]:
    out = {}
    for backend, model in (("vtk", "phong"), ("shader", "blinn-phong")):
        scene = _scene(kind, 45.0, 32.0)
        pl = scene.plotter(config.size, res if kind == "sphere" else 1)
        lighting = Lighting(scene.lights, model=model, two_sided=TWO_SIDED)
        try:
            lighting.apply(pl, backend=backend)
        except Exception:  # pragma: no cover - the shader backend may be absent
            pl.close()
            continue
        out[backend] = (pl, lighting)
    return out


def run(config: Config, log: Any = print) -> list[dict]:
    """Run the specular-model experiment; returns its rows."""
    st = _settings(config)
    rows: list[dict] = []
    for kind in ("sphere", "plane"):
        rows += _sweep(kind, st[kind], st["alphas"], st["res"], config, log)
    return rows


def _sweep(kind: str, angles: Any, alphas: Any, res: int, config: Config, log: Any) -> list:
    rows: list[dict] = []
    plotters = _plotters(kind, config, res)
    pl0 = plotters["vtk"][0]
    rays = camera_rays(pl0)
    triangles = int(pl0.renderer.actors["object0"].mapper.dataset.n_cells)
    reps = max(1, config.repeats // 3)
    gallery: dict[str, Any] = {}
    for alpha in alphas:
        for angle in angles:
            scene = _scene(kind, angle, alpha)
            ref, ids, points = exact_image(scene, rays)
            mask = ids == 0
            p = points[mask]
            n = scene.objects[0].normal(p)
            mat = scene.materials[0]
            images, fns = {}, {}
            for name, kw in MODELS.items():
                fns[name] = partial(
                    shade, p, n, rays.eye, scene.lights, mat, two_sided=TWO_SIDED, **kw
                )
                images[name] = np.zeros_like(ref)
                images[name][mask] = fns[name]()
            times = common.time_alternating(fns, reps)
            results = {
                (k, "numpy"): {"time_ms": times[k], **image_error(images[k], ref, mask)}
                for k in MODELS
            }
            for backend, (pl, lighting) in plotters.items():
                set_material(pl.renderer.actors["object0"], mat)
                lighting.lights = scene.lights
                img = common.screenshot(pl)
                m = mask & common.depth_mask(pl)
                variant = "vtk-builtin" if backend == "vtk" else "blinn-phong-4a"
                results[(variant, "vtk-builtin" if backend == "vtk" else "shader")] = {
                    "time_ms": common.time_median(common.frame_timer(pl), reps),
                    **image_error(img, ref, m),
                }
            if alpha == alphas[min(1, len(alphas) - 1)] and angle == angles[len(angles) // 2]:
                gallery = {f"{k}, alpha {alpha:g}, {angle} deg": images[k] for k in MODELS}
                gallery["exact Phong"] = ref
            for (variant, renderer), v in results.items():
                tri = 0 if renderer == "numpy" else triangles
                note = (
                    "analytic surface, exact hit points" if tri == 0
                    else f"mesh of {tri} triangles; includes tessellation error"
                )  # fmt: skip
                rows.append(
                    make_row(
                        "specular",
                        variant,
                        renderer,
                        config,
                        scene=kind,
                        triangles=tri,
                        pixels=int(mask.sum()),
                        lights=1,
                        alpha=alpha,
                        angle_deg=float(angle),
                        time_ratio=v["time_ms"] / results[("phong", "numpy")]["time_ms"],
                        note=note,
                        **v,
                    )  # fmt: skip
                )
            log(
                f"  specular {kind} alpha {alpha:g} angle {angle}: "
                + ", ".join(f"{k[0]}/{k[1]} {v['delta_e_mean']:.2f}" for k, v in results.items())
            )
    if gallery:
        common.save_gallery(config, f"specular_{kind}", gallery)
    for pl, lighting in plotters.values():
        lighting.remove(pl)
        pl.close()
    return rows


def plot_specular(rows: Sequence[dict], out: Path, plt: Any) -> list[Path]:
    """This experiment's plots of ``rows`` into the folder ``out``; returns their paths."""
    alphas = sorted({float(r["alpha"]) for r in rows})
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    xlabel = {"sphere": "angle light-centre-camera, deg", "plane": "light elevation, deg"}
    fig, axes = plt.subplots(len(scenes), len(alphas), figsize=(3.5 * len(alphas),
                             3.3 * len(scenes)), squeeze=False)  # fmt: skip
    for i, scene in enumerate(scenes):
        for ax, a in zip(axes[i], alphas, strict=True):
            sub = [r for r in rows if float(r["alpha"]) == a and r["scene"] == scene]
            for key in dict.fromkeys((r["variant"], r["renderer"]) for r in sub):
                s = sorted((r for r in sub if (r["variant"], r["renderer"]) == key),
                           key=lambda r: float(r["angle_deg"]))  # fmt: skip
                label = key[0] if key[1] == "numpy" else f"{key[0]} ({key[1]})"
                ax.plot(column(s, "angle_deg"), column(s, "delta_e_mean"), marker="o", ms=3,
                        ls="-" if key[1] == "numpy" else ":", label=label)  # fmt: skip
            ax.set_title(f"{scene}, alpha = {a:g}", fontsize=9)
            ax.set_xlabel(xlabel.get(scene, "angle, deg"), fontsize=8)
            ax.grid(True, alpha=0.3)
            if scene == "plane":
                ax.invert_xaxis()  # grazing to the right
        axes[i][0].set_ylabel("mean CIEDE2000 vs exact Phong")
    axes[0][-1].legend(fontsize=7)
    fig.suptitle("specular models against exact Phong (analytic surfaces)", fontsize=10)
    fig.tight_layout()
    path = out / "specular.png"
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return [path]
