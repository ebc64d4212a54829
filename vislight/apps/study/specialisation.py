"""Specialisation: code for the scene's needs against code for everything.

- **Shader.** :mod:`vislight.renderers.shader` generates GLSL for exactly the
  scene's light kinds and terms (``specialize=True``) or gives every light a
  general slot handling any kind through uniforms (``specialize=False``, the
  everything-enabled shader). Both are timed in alternation on the same
  scene (the sphere under an ambient, a distant, a point and a spot light)
  and held against the exact image: the error must be the same, the time is
  the price of generality.
- **Ray tracer.** The same sphere traced with only the effects the scene
  needs (one convex object, no reflective material: no shadow rays, depth 0)
  against all effects (shadows on, depth 5). The images agree; the shadow
  rays are the cost.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from vislight.apps.study import common
from vislight.apps.study.common import TWO_SIDED, Config, image_error, make_row
from vislight.apps.study.exact import camera_rays, exact_image, sphere_scene
from vislight.apps.study.interpolation import cast_mesh
from vislight.apps.study.plotting import bars
from vislight.core.lights import AmbientLight, DistantLight, PointLight, SpotLight
from vislight.renderers.lighting import Lighting

__all__ = ["run"]


def _scene():
    scene = sphere_scene(specular=0.5, shininess=40.0)
    lights = (
        AmbientLight((0.08, 0.08, 0.08)),
        DistantLight((-0.4, 0.8, -0.5), intensity=0.4),
        PointLight((3.0, -2.0, 3.0), intensity=0.6, attenuation=(1.0, 0.0, 0.02)),
        SpotLight((-2.0, -3.0, 2.0), (0.5, 0.75, -0.5), cutoff=25.0, exponent=4.0,
                  intensity=0.7),
    )  # fmt: skip
    return scene.replace(lights=lights)


def run(config: Config, log: Any = print) -> list[dict]:
    """Run the specialisation experiment; returns its rows."""
    from vislight.apps.study import Missing

    try:
        from vislight.renderers import shader
    except Exception as exc:
        raise Missing(f"the shader backend is not available ({exc})") from exc
    scene = _scene()
    res = 48 if config.quick else 160
    triangles = int(scene.objects[0].mesh(res).n_cells)
    plotters, handles, images, frames = {}, {}, {}, {}
    lighting = Lighting(scene.lights, two_sided=TWO_SIDED)
    for name, spec in (("generated-for-scene", True), ("everything-enabled", False)):
        pl = scene.plotter(config.size, res)
        handles[name] = shader.apply(pl, lighting, specialize=spec)
        plotters[name] = pl
        images[name] = common.screenshot(pl)
        frames[name] = common.frame_timer(pl)
    rays = camera_rays(plotters["generated-for-scene"])
    ref, ids, _ = exact_image(scene, rays)
    mask = (ids == 0) & cast_mesh(scene.objects[0].mesh(res), rays).hit
    times = common.time_alternating(frames, config.repeats * 2)
    results = {}
    for name, pl in plotters.items():
        m = mask & common.depth_mask(pl)
        results[(name, "shader")] = {"time_ms": times[name], **image_error(images[name], ref, m)}
    try:
        from vislight.apps.study.global_effects import _rt_image, raytracer

        rt = raytracer()
        pl = plotters["generated-for-scene"]
        variants = {
            "needed-effects": dict(max_depth=0, shadows=False),
            "all-effects": dict(max_depth=5, shadows=True),
        }
        out = {k: rt(pl, lighting, **kw) for k, kw in variants.items()}
        rtimes = common.time_alternating(
            {k: (lambda kw=kw: rt(pl, lighting, **kw)) for k, kw in variants.items()},
            max(1, config.repeats // 3),
        )
        for k in variants:
            rays_cast = out[k].stats.get("rays", {})
            results[(k, "raytrace")] = {
                "time_ms": rtimes[k], **image_error(_rt_image(out[k]), ref, mask),
                "note": f"rays {dict(rays_cast)}",
            }  # fmt: skip
    except Exception as exc:
        log(f"  specialisation: ray tracer not measured: {exc!r}")
    rows = []
    for (variant, renderer), v in results.items():
        v = dict(v)
        note = v.pop("note", f"sphere resolution {res}, 4 light kinds")
        base = "generated-for-scene" if renderer == "shader" else "needed-effects"
        rows.append(
            make_row(
                "specialisation",
                variant,
                renderer,
                config,
                scene="sphere-4-lights",
                triangles=triangles,
                pixels=int(mask.sum()),
                lights=len(scene.lights),
                time_ratio=v["time_ms"] / results[(base, renderer)]["time_ms"],
                note=note,
                **v,
            )  # fmt: skip
        )
    log(
        "  specialisation: "
        + ", ".join(
            f"{k[1]}/{k[0]} dE {v['delta_e_mean']:.2f} {v['time_ms']:.1f} ms"
            for k, v in results.items()
        )
    )
    for name, h in handles.items():
        h.remove()
        plotters[name].close()
    return rows


def plot_specialisation(rows: Sequence[dict], out: Path, plt: Any) -> list[Path]:
    """This experiment's plot: time and error of each variant, as bars."""
    return bars(rows, out, plt, "specialisation")
