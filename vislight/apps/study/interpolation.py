"""Interpolation: flat, Gouraud and Phong at several mesh resolutions.

On the analytic sphere and the analytic plane (:mod:`vislight.apps.study.exact`),
each interpolation of docs/model.md, "Interpolation", is rendered from meshes of growing resolution
and held against the exact per-pixel answer. Three renderers:

- ``numpy+embree``: docs/model.md's interpolation rules taken literally. Embree
  finds the triangle and barycentric coordinates ``(w0, w1, w2)`` of each
  pixel's ray; flat shades with the face normal
  ``normalize((p2 - p1) x (p3 - p1))`` at the hit point, Gouraud
  interpolates the colours :func:`vislight.shade` gives at the vertices,
  Phong interpolates positions and normals and shades per pixel
  (docs/model.md, "Interpolation").
- ``vtk-builtin``: VTK's own pipeline (``Lighting.apply(backend="vtk")``).
  VTK's OpenGL2 mapper lights every fragment, so its "Gouraud" is in fact
  per-fragment lighting of interpolated normals (measured, not assumed).
- ``shader``: vislight's GLSL backend, where it is installed.

The error is measured over the pixels where the exact surface and the mesh
are both seen (the silhouette of a coarse mesh differs from the sphere's; the
pixels it gains or loses are counted in the ``note`` column, not in the
error), so that the figures measure shading, not outline.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vislight.apps.study import common
from vislight.apps.study.common import TWO_SIDED, Config, image_error, make_row
from vislight.apps.study.exact import (
    AnalyticScene,
    Rays,
    camera_rays,
    exact_image,
    plane_scene,
    sphere_scene,
)
from vislight.apps.study.plotting import INTERP_COLOURS, MARKERS, column, matplotlib_null, pareto
from vislight.core.geometry import face_normals
from vislight.io.output import save_figure
from vislight.kernel.model import shade
from vislight.renderers.lighting import Lighting

__all__ = ["MeshHits", "cast_mesh", "mesh_image", "run"]

INTERPOLATIONS = ("flat", "gouraud", "phong")


class MeshHits:
    """Which triangle each pixel's ray meets, and where (from Embree)."""

    def __init__(self, mesh: Any, rays: Rays) -> None:
        import embreex.mesh_construction as mc
        import embreex.rtcore_scene as rs

        tri = mesh.triangulate()
        self.points = np.asarray(tri.points, dtype=np.float64)
        self.tris = np.asarray(tri.faces, dtype=np.int64).reshape(-1, 4)[:, 1:]
        normals = tri.point_data.get("Normals")
        if normals is None:
            normals = tri.compute_normals(cell_normals=False).point_data["Normals"]
        self.normals = np.asarray(normals, dtype=np.float64)
        scene = rs.EmbreeScene()
        mc.TriangleMesh(scene, self.points.astype(np.float32), self.tris.astype(np.int32))
        h, w = rays.shape
        o = rays.origins.reshape(-1, 3).astype(np.float32)
        d = rays.directions.reshape(-1, 3).astype(np.float32)
        res = scene.run(o, d, output=1)
        prim = np.asarray(res["primID"]).reshape(h, w)
        self.hit = prim >= 0
        self.prim = prim[self.hit]
        u = np.asarray(res["u"], dtype=np.float64).reshape(h, w)[self.hit]
        v = np.asarray(res["v"], dtype=np.float64).reshape(h, w)[self.hit]
        self.weights = np.stack([1.0 - u - v, u, v], axis=1)  # (M, 3)

    def interpolate(self, values: NDArray) -> NDArray[np.float64]:
        """Barycentric interpolation of per-vertex ``values`` at each hit."""
        corners = values[self.tris[self.prim]]  # (M, 3, k)
        return np.einsum("mj,mjk->mk", self.weights, corners)


def cast_mesh(mesh: Any, rays: Rays) -> MeshHits:
    """Cast every pixel's ray at a mesh (Embree, float32)."""
    return MeshHits(mesh, rays)


def mesh_image(
    hits: MeshHits,
    rays: Rays,
    lighting: Lighting,
    material: Any,
) -> NDArray[np.float64]:
    """A mesh shaded per docs/model.md, "Interpolation" at each hit pixel (linear RGB).

    Examples
    --------
    >>> import vislight as vl
    >>> from vislight.apps.study.exact import sphere_scene, camera_rays
    >>> from vislight.apps.study.interpolation import cast_mesh, mesh_image
    >>> scene = sphere_scene()
    >>> pl = scene.plotter((40, 30), 8)
    >>> rays = camera_rays(pl)
    >>> hits = cast_mesh(scene.objects[0].mesh(8), rays)
    >>> img = mesh_image(hits, rays, vl.Lighting(scene.lights), scene.materials[0])
    >>> img.shape
    (30, 40, 3)
    """
    kw = dict(
        model=lighting.model, blinn_scale=lighting.blinn_scale, two_sided=lighting.two_sided,
        view_direction=rays.view_direction,
    )  # fmt: skip
    eye = rays.eye
    lights = lighting.lights
    p = hits.interpolate(hits.points)
    if lighting.interpolation == "flat":
        n = face_normals(hits.points, hits.tris)[hits.prim]
        colour = shade(p, n, eye, lights, material, **kw)
    elif lighting.interpolation == "gouraud":
        at_vertices = shade(hits.points, hits.normals, eye, lights, material, **kw)
        colour = hits.interpolate(at_vertices)
    else:
        n = hits.interpolate(hits.normals)
        colour = shade(p, n, eye, lights, material, **kw)
    image = np.zeros(rays.shape + (3,))
    image[hits.hit] = colour
    return image


def _frame(mesh: Any, rays: Rays, lighting: Lighting, material: Any) -> NDArray:
    """A whole numpy+embree frame: ray cast and shading."""
    return mesh_image(MeshHits(mesh, rays), rays, lighting, material)


def _backends() -> list[str]:
    """The plotter backends that work here: ``vtk`` always, ``shader`` once it exists."""
    out = ["vtk"]
    try:
        import importlib

        importlib.import_module("vislight.renderers.shader")
        out.append("shader")
    except Exception:
        pass
    return out


RENDERER_NAMES = {"vtk": "vtk-builtin", "shader": "shader"}


def run(config: Config, log: Any = print) -> list[dict]:
    """Run the interpolation experiment; returns its rows."""
    rows: list[dict] = []
    for scene, resolutions in (
        (sphere_scene(), config.resolutions),
        (plane_scene(), config.plane_resolutions),
    ):
        rows += _run_scene(scene, resolutions, config, log)
    return rows


def _run_scene(scene: AnalyticScene, resolutions: Any, config: Config, log: Any) -> list[dict]:
    """All resolutions and interpolations of one scene; each renderer's variants are
    timed in one alternating loop, so that every point of a curve sees the same load."""
    obj, material = scene.objects[0], scene.materials[0]
    meshes = {res: obj.mesh(res) for res in resolutions}
    pl0 = scene.plotter(config.size, resolutions[0])
    rays = camera_rays(pl0)
    pl0.close()
    reference, ids, _ = exact_image(scene, rays)
    exact_mask = ids == 0
    masks, notes, tris = {}, {}, {}
    results: dict[tuple[str, int, str], dict[str, Any]] = {}
    lightings = {k: Lighting(scene.lights, interpolation=k, two_sided=TWO_SIDED)
                 for k in INTERPOLATIONS}  # fmt: skip
    two = Lighting(scene.lights, interpolation="phong", two_sided=True)
    for res, mesh in meshes.items():
        tris[res] = int(mesh.triangulate().n_cells)
        hits = cast_mesh(mesh, rays)
        masks[res] = exact_mask & hits.hit
        lost = int((exact_mask != hits.hit).sum())
        notes[res] = f"resolution={res}; silhouette pixels excluded={lost}"
        images = {k: mesh_image(hits, rays, lightings[k], material) for k in INTERPOLATIONS}
        # docs/model.md, "Hard cases", two-sided rule on a mesh: interpolated normals
        # facing away get flipped
        images["phong-two-sided"] = mesh_image(hits, rays, two, material)
        for k, img in images.items():
            results[("numpy+embree", res, k)] = image_error(img, reference, masks[res])
        if res == resolutions[min(1, len(resolutions) - 1)]:
            panels = {f"numpy+embree {k}": images[k] for k in INTERPOLATIONS}
            panels["exact"] = reference
            common.save_gallery(config, f"interpolation_{scene.name}", panels)
    reps = 1 if config.quick else max(1, config.repeats // 3)
    fns = {
        (res, k): partial(_frame, meshes[res], rays, lightings[k], material)
        for res in resolutions for k in INTERPOLATIONS
    }  # fmt: skip
    times = common.time_alternating(fns, reps)
    for (res, k), ms in times.items():
        results[("numpy+embree", res, k)]["time_ms"] = ms
    results_two = [key for key in results if key[2] == "phong-two-sided"]
    for key in results_two:
        results[key]["time_ms"] = times[(key[1], "phong")]
    for backend in _backends():
        try:
            results.update(_gpu(scene, backend, meshes, masks, reference, config))
        except Exception as exc:  # pragma: no cover - depends on the backend
            log(f"  interpolation: {backend} failed: {exc!r}")
    rows: list[dict] = []
    for (renderer, res, k), v in results.items():
        base = results[(renderer, res, "phong")]["time_ms"]
        rows.append(
            make_row(
                "interpolation",
                k,
                renderer,
                config,
                scene=scene.name,
                triangles=tris[res],
                lights=len(scene.lights) - 1,
                pixels=int(masks[res].sum()),
                time_ratio=v["time_ms"] / base,
                note=notes[res],
                **v,
            )  # fmt: skip
        )
    for res in resolutions:
        log(
            f"  interpolation {scene.name} {tris[res]} triangles: "
            + ", ".join(
                f"{r}/{k} dE {v['delta_e_mean']:.2f} {v['time_ms']:.1f} ms"
                for (r, rr, k), v in results.items() if rr == res
            )
        )  # fmt: skip
    return rows


def _gpu(
    scene: AnalyticScene,
    backend: str,
    meshes: dict,
    masks: dict,
    reference: NDArray,
    config: Config,
) -> dict[tuple[str, int, str], dict[str, Any]]:
    """One plotter holding every resolution's mesh (only one visible at a time)."""
    from vislight.plots.actors import set_material

    pl = scene.plotter(config.size, 3)
    pl.remove_actor("object0")
    actors = {}
    for res, mesh in meshes.items():
        actors[res] = pl.add_mesh(mesh, smooth_shading=True, name=f"mesh{res}")
        set_material(actors[res], scene.materials[0])
    scene.set_camera(pl)
    lighting = Lighting(scene.lights, two_sided=TWO_SIDED)
    lighting.apply(pl, backend=backend)
    frame = common.frame_timer(pl)

    def show(res: int, interp: str) -> None:
        for r, actor in actors.items():
            actor.SetVisibility(r == res)
        if lighting.interpolation != interp:
            lighting.interpolation = interp
        frame()

    out: dict[tuple[str, int, str], dict[str, Any]] = {}
    name = RENDERER_NAMES[backend]
    for res in meshes:
        for interp in INTERPOLATIONS:
            show(res, interp)
            img = common.screenshot(pl)
            m = masks[res] & common.depth_mask(pl)
            out[(name, res, interp)] = image_error(img, reference, m)
    keys = [(res, k) for k in INTERPOLATIONS for res in meshes]
    times = common.time_alternating(
        {key: frame for key in keys},
        config.repeats,
        setup={key: partial(show, *key) for key in keys},
    )
    for (res, k), ms in times.items():
        out[(name, res, k)]["time_ms"] = ms
    lighting.remove(pl)
    pl.close()
    return out


def plot_interpolation(rows: Sequence[dict], out: Path, plt: Any) -> list[Path]:
    """This experiment's plots of ``rows`` into the folder ``out``; returns their paths."""
    scenes = [s for s in ("sphere", "plane") if any(r["scene"] == s for r in rows)]
    renderers = list(dict.fromkeys(r["renderer"] for r in rows))
    paths = []
    fig, axes = plt.subplots(len(scenes), len(renderers), figsize=(4.6 * len(renderers),
                             3.9 * len(scenes)), squeeze=False)  # fmt: skip
    for i, scene in enumerate(scenes):
        for ax, renderer in zip(axes[i], renderers, strict=True):
            sub = [r for r in rows if r["scene"] == scene and r["renderer"] == renderer
                   and r["variant"] in INTERP_COLOURS]  # fmt: skip
            for interp in ("flat", "gouraud", "phong"):
                s = sorted((r for r in sub if r["variant"] == interp),
                           key=lambda r: float(r["triangles"]))  # fmt: skip
                if not s:
                    continue
                x, y = column(s, "time_ms"), column(s, "delta_e_mean")
                ax.plot(x, y, "-o", color=INTERP_COLOURS[interp], ms=4, lw=1, label=interp)
                for r, xi, yi in list(zip(s, x, y, strict=True))[:: max(1, len(s) // 4)]:
                    ax.annotate(f"{int(float(r['triangles']))}", (xi, yi), fontsize=6,
                                color=INTERP_COLOURS[interp], xytext=(3, 2),
                                textcoords="offset points")  # fmt: skip
            if sub:
                x, y = column(sub, "time_ms"), column(sub, "delta_e_mean")
                front = pareto(x, y)
                ax.plot(x[front], y[front], "k--", lw=0.8, alpha=0.7, label="Pareto front")
            ax.set_xscale("log")
            ax.set_yscale("symlog", linthresh=0.1)
            top = np.nanmax(column(sub, "delta_e_mean")) if sub else 1.0
            ax.set_ylim(0, max(1.0, 1.4 * top))
            ax.xaxis.set_minor_formatter(matplotlib_null())
            ax.set_xlabel("frame time, ms (median)", fontsize=8)
            ax.set_ylabel("mean CIEDE2000 vs exact", fontsize=8)
            ax.set_title(f"{renderer} on the analytic {scene}", fontsize=9)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=7)
    fig.suptitle("interpolation: error against frame time (labels: triangles)", fontsize=10)
    fig.tight_layout()
    paths.append(out / "interpolation_pareto.png")
    save_figure(fig, paths[-1], dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(1, len(scenes), figsize=(6.2 * len(scenes), 4.6), squeeze=False)
    for ax, scene in zip(axes[0], scenes, strict=True):
        sub = [r for r in rows if r["scene"] == scene]
        for renderer in dict.fromkeys(r["renderer"] for r in sub):
            for interp in ("flat", "gouraud", "phong"):
                s = [r for r in sub if r["renderer"] == renderer and r["variant"] == interp]
                if s:
                    ax.plot(column(s, "triangles"), column(s, "delta_e_mean"),
                            marker=MARKERS.get(renderer, "o"), color=INTERP_COLOURS[interp],
                            ls={"numpy+embree": "-", "vtk-builtin": ":"}.get(renderer, "--"),
                            mfc="none" if renderer == "vtk-builtin" else None,
                            label=f"{renderer} {interp}")  # fmt: skip
        ax.set_xscale("log")
        ax.set_yscale("symlog", linthresh=0.1)
        ax.set_ylim(bottom=0)
        ax.set_xlabel("triangles")
        ax.set_ylabel("mean CIEDE2000 vs exact")
        ax.set_title(f"error against mesh size: {scene} (VTK's gouraud lies on phong)",
                     fontsize=9)  # fmt: skip
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    paths.append(out / "interpolation_error.png")
    save_figure(fig, paths[-1], dpi=110)
    plt.close(fig)
    return paths
