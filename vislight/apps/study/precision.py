"""Precision: float32 against float64, eye space against world space, far from the origin.

The analytic sphere scene (camera, sphere and light together) is moved a
distance ``s`` from the origin, ``s`` from 1e3 to 1e7, along ``(1, 1, 1)``.
In exact arithmetic nothing changes; the reference is float64 shading of the
exact hit points relative to the camera (eye space). The variants:

- ``float64-world``: :func:`vislight.shade` on world coordinates.
- ``float32-world``: the world coordinates stored in float32 and docs/model.md's
  Phong evaluated in float32 (what a shader does with world-space inputs).
- ``float32-eye``: positions made camera-relative in float64 first, then
  stored and shaded in float32 (docs/model.md, "Normals under a model-view
  matrix": shade in eye coordinates so that far geometry keeps precision).
- ``vtk-builtin``: VTK's GPU pipeline (float32 on the GPU, with VTK's own
  coordinate shift) rendering a fine mesh of the moved sphere.

:func:`local_phong` is the float32-capable evaluation: the light kernel's
specification evaluated in float32 (or any float dtype), with Phong specular; in
float64 it equals :func:`vislight.shade` (tested).
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vislight.apps.study import common
from vislight.apps.study.common import TWO_SIDED, Config, image_error, make_row
from vislight.apps.study.exact import AnalyticSphere, camera_rays, exact_image, sphere_scene
from vislight.apps.study.plotting import column
from vislight.core.geometry import unit_rows
from vislight.core.lights import Light
from vislight.core.materials import Material
from vislight.io.output import save_figure
from vislight.kernel.model import shade
from vislight.kernel.specification import sample_light
from vislight.plots.actors import set_material
from vislight.renderers.lighting import Lighting

__all__ = ["local_phong", "run"]

_DIRECTION = np.ones(3) / np.sqrt(3.0)


def local_phong(
    points: ArrayLike,
    normals: ArrayLike,
    eye: ArrayLike,
    lights: Sequence[Light],
    material: Material,
    dtype: Any = np.float32,
) -> NDArray:
    """The local Phong model computed entirely in ``dtype``: the light kernel in ``dtype``.

    docs/model.md, "The colour of a point": ``I = R_a A + sum_i f_att f_spot V
    (R_d L_d max(n.l, 0) + R_s L_s S)`` with every light's factors from the light kernel's
    specification (:func:`vislight.kernel.specification.sample_light`) evaluated in
    ``dtype``, so there is one definition of the physics. The inputs are cast to
    ``dtype`` as they are, so world-space coordinates lose what ``dtype`` cannot hold
    (what a shader does with world-space inputs); normals and views are normalised in
    ``dtype`` (:func:`vislight.core.geometry.unit_rows`).

    Examples
    --------
    >>> import numpy as np, vislight as vl
    >>> from vislight.apps.study.precision import local_phong
    >>> light = vl.PointLight((0, 0, 5))
    >>> local_phong([[0, 0, 0]], [[0, 0, 1]], (0, 0, 5), [light], vl.Material()).dtype
    dtype('float32')
    """
    P = np.asarray(points, dtype=dtype)
    N = unit_rows(np.asarray(normals, dtype=dtype))
    V = unit_rows(np.asarray(eye, dtype=dtype) - P)
    Ra, Rd, Rs = (np.asarray(r, dtype=dtype) for r in material.matrix)
    out = np.zeros(P.shape, dtype=dtype)
    for light in lights:
        L = np.asarray(light.matrix, dtype=dtype)
        out += Ra * L[0]
        if light.kind == "ambient":
            continue
        s = sample_light(light, P, N, V, shininess=material.shininess, dtype=dtype)
        w = s.weight[:, None]  # f_att f_spot where n.l > 0
        diffuse = Rd * L[1] * np.maximum(s.n_dot_l, 0)[:, None]
        out += w * (diffuse + Rs * L[2] * s.specular[:, None])
    return out


def _moved(lights: Sequence[Light], offset: NDArray) -> tuple[Light, ...]:
    return tuple(
        light.replace(position=tuple(light.position + offset))
        if light.kind in ("point", "spot")
        else light
        for light in lights
    )


def run(config: Config, log: Any = print) -> list[dict]:
    """Run the precision experiment; returns its rows."""
    offsets = (0.0, 1e4, 1e6) if config.quick else (0.0, 1e3, 1e4, 1e5, 1e6, 3e6, 1e7)
    res = 48 if config.quick else 160
    scene = sphere_scene(light_angle=35.0, specular=0.6, shininess=48.0)
    mat = scene.materials[0]
    pl = scene.plotter(config.size, res)
    triangles = int(scene.objects[0].mesh(res).n_cells)
    rays = camera_rays(pl)
    ref, ids, points = exact_image(scene, rays)
    mask = ids == 0
    p0 = points[mask]
    n = scene.objects[0].normal(p0)
    eye0 = rays.eye
    gpus = {}
    for backend in ("vtk", "shader"):
        p = pl if backend == "vtk" else scene.plotter(config.size, res)
        lighting = Lighting(scene.lights, two_sided=TWO_SIDED)
        try:
            lighting.apply(p, backend=backend)
        except Exception:  # pragma: no cover - the shader backend may be absent
            p.close()
            continue
        gpus[backend] = (p, lighting)
    rows: list[dict] = []
    reps = max(1, config.repeats // 3)
    for s in offsets:
        off = s * _DIRECTION
        lights_w = _moved(scene.lights, off)
        pw = p0 + off
        eye_w = eye0 + off
        lights_e = _moved(lights_w, -eye_w)  # camera-relative, computed in float64
        pe = pw - eye_w
        variants = {
            "float64-world": partial(shade, pw, n, eye_w, lights_w, mat, two_sided=TWO_SIDED),
            "float32-world": partial(local_phong, pw, n, eye_w, lights_w, mat, np.float32),
            "float32-eye": partial(local_phong, pe, n, np.zeros(3), lights_e, mat, np.float32),
            "float64-eye": partial(local_phong, pe, n, np.zeros(3), lights_e, mat, np.float64),
        }
        times = common.time_alternating(variants, reps)
        results = {}
        panels = {}
        for name, fn in variants.items():
            img = np.zeros_like(ref)
            img[mask] = np.asarray(fn(), dtype=np.float64)
            results[(name, "numpy")] = {"time_ms": times[name], **image_error(img, ref, mask)}
            panels[f"{name}, {s:g}"] = img
        # VTK: the mesh, camera and light moved
        moved_scene = scene.replace(
            objects=(AnalyticSphere(center=tuple(off), radius=1.0),),
            lights=lights_w,
            camera=tuple(tuple(np.asarray(c, dtype=float) + (off if k < 2 else 0)) for k, c in
                         enumerate(scene.camera)),
        )  # fmt: skip
        mesh64 = moved_scene.objects[0].mesh(res)
        mesh32 = mesh64.copy()
        mesh32.points = mesh64.points.astype(np.float32)  # what pv.Sphere(center=...) makes
        for backend, (p, lighting) in gpus.items():
            renderer = "vtk-builtin" if backend == "vtk" else "shader"
            actor = p.renderer.actors["object0"]
            set_material(actor, mat)
            lighting.lights = lights_w
            for data, mesh in (("float64", mesh64), ("float32", mesh32)):
                actor.mapper.dataset = mesh
                moved_scene.set_camera(p)  # after the swap: the clipping range follows the data
                img = common.screenshot(p)
                covered = common.depth_mask(p)
                results[(f"gpu, {data} mesh", renderer)] = {
                    "time_ms": common.time_median(common.frame_timer(p), reps),
                    **image_error(img, ref, mask & covered),
                    "note": f"mesh resolution {res}, points {data}; coverage "
                    f"{int((mask & covered).sum())}/{int(mask.sum())} px",
                }
                panels[f"{renderer}, {data} mesh, {s:g}"] = img
        if s == 0.0:
            # the output format's own error: the exact float image against its 8-bit rounding
            from vislight.core.color import delta_e_stats, to_uint8

            results[("8-bit-linear-output", "numpy")] = {
                "time_ms": common.time_median(partial(to_uint8, ref), reps),
                **delta_e_stats(to_uint8(ref), ref, mask=mask),
                "note": "float reference against the same image rounded to 8 bits (not "
                "counted elsewhere: every other row compares 8-bit against 8-bit)",
            }
        if s == offsets[-1]:
            panels["exact"] = ref
            common.save_gallery(config, "precision", panels)
        for (variant, renderer), v in results.items():
            v = dict(v)
            note = v.pop("note", "analytic sphere, exact hit points")
            rows.append(
                make_row(
                    "precision",
                    variant,
                    renderer,
                    config,
                    scene="sphere",
                    offset=s,
                    triangles=triangles if renderer != "numpy" else 0,
                    pixels=int(mask.sum()),
                    lights=1,
                    alpha=mat.shininess,
                    time_ratio=v["time_ms"] / results[("float64-world", "numpy")]["time_ms"],
                    note=note,
                    **v,
                )  # fmt: skip
            )
        log(
            f"  precision offset {s:g}: "
            + ", ".join(f"{k[0]}/{k[1]} {v['delta_e_mean']:.2f}" for k, v in results.items())
        )
    for p, lighting in gpus.values():
        lighting.remove(p)
        p.close()
    return rows


def plot_precision(rows: Sequence[dict], out: Path, plt: Any) -> list[Path]:
    """This experiment's plots of ``rows`` into the folder ``out``; returns their paths."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for variant in dict.fromkeys(r["variant"] for r in rows):
        s = sorted((r for r in rows if r["variant"] == variant), key=lambda r: float(r["offset"]))
        if len(s) < 2:
            continue  # a single-offset row (the 8-bit output's own error) is in the table
        x = np.maximum(column(s, "offset"), 1.0)
        ax.plot(x, column(s, "delta_e_mean"), marker="o", label=variant)
    ax.set_xscale("log")
    ax.set_yscale("symlog", linthresh=0.1)
    ax.set_ylim(bottom=0)
    ax.set_xlabel("distance of the scene from the origin (1 = at the origin)")
    ax.set_ylabel("mean CIEDE2000 vs float64 exact")
    ax.set_title("precision far from the origin (sphere radius 1)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    path = out / "precision.png"
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return [path]
