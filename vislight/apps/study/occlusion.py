"""Ambient occlusion: error against time, VTK's SSAO against the shader's exact ``A``.

Two scenes under an occluding ambient light (docs/model.md, "Ambient occlusion") and a
weak sun without shadows: a sphere on a plane, and a molecule-like cluster of spheres on
a plane. The reference is the ray tracer's image of the same scene with 1024 samples per
point (converged; on the sphere's floor the closed form ``1 - r^2 h / |c - p|^3`` is
reported too, in ``note``). Variants, each timed in alternation with the camera nudged
between frames (so that a per-pixel ``A`` is recomputed; a cached one is not):

- ``vtk-ssao``: ``backend="vtk"``, VTK's screen-space pass (kernel size 16);
- ``pixel-N``: the shader backend, rays per pixel every frame, ``N`` = 1 to 256 samples;
- ``cached-N``: the shader backend's view-independent variant (per vertex and per texel
  of the plane, once per geometry), 16 and 64 samples.

Windows of 320x240 (160x120 with ``--quick``) and at most 5 timed repeats: the
reference and the 256-sample frames are the experiment's cost.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vislight.apps.study import common
from vislight.apps.study.common import Config, image_error, make_row
from vislight.apps.study.plotting import matplotlib_null

__all__ = ["plot_occlusion", "run_occlusion"]

PIXEL_SAMPLES = (1, 4, 16, 64, 256)
CACHED_SAMPLES = (16, 64)
REFERENCE_SAMPLES = 1024
CENTER = (0.0, 0.0, 1.0)
RADIUS = 0.8
#: The cluster's spheres: centre and radius (each resting on the floor or a neighbour).
CLUSTER = (
    (0.0, 0.0, 0.7, 0.7),
    (1.1, 0.3, 0.55, 0.55),
    (-0.8, 0.9, 0.6, 0.6),
    (0.2, -1.0, 0.5, 0.5),
    (-0.4, -0.2, 1.6, 0.55),
    (0.6, 0.6, 1.5, 0.55),
)


def _plotter(size: tuple[int, int], name: str, res: int):
    import pyvista as pv

    pl = pv.Plotter(off_screen=True, window_size=size)
    pl.ren_win.SetMultiSamples(0)
    kw = {"ambient": 1.0, "diffuse": 0.4, "specular": 0.0}
    pl.add_mesh(pv.Plane(i_size=12, j_size=12), color="white", **kw)
    if name == "sphere-on-plane":
        ball = pv.Sphere(radius=RADIUS, center=CENTER, theta_resolution=res, phi_resolution=res)
        pl.add_mesh(ball, color="white", smooth_shading=True, **kw)
    else:
        for x, y, z, r in CLUSTER:
            ball = pv.Sphere(radius=r, center=(x, y, z), theta_resolution=res, phi_resolution=res)
            pl.add_mesh(ball, color="white", smooth_shading=True, **kw)
    pl.camera_position = [(4.5, -5.5, 4.0), (0.0, 0.0, 0.6), (0, 0, 1)]
    return pl


def _lights(samples: int) -> list:
    from vislight.core.lights import AmbientLight, DistantLight

    return [
        AmbientLight(0.7, occlusion=True, samples=samples),
        DistantLight((-0.5, 0.4, -1.0), intensity=0.3, shadows=False),
    ]


def _nudger(pl: Any) -> Any:
    """A frame after a camera move: the camera turns by +-0.01 degree."""
    frame = common.frame_timer(pl)
    state = {"sign": 1.0}

    def run() -> None:
        pl.camera.azimuth = pl.camera.azimuth + 0.01 * state["sign"]
        state["sign"] = -state["sign"]
        frame()

    return run


def _floor(pl: Any) -> tuple[np.ndarray, np.ndarray]:
    """The exact floor points under the pixel centres (row 0 at the top, as images) and
    the mask of floor pixels off the sphere's outline (the sphere scene)."""
    w, h = pl.window_size
    ren = pl.renderer
    mat = ren.GetActiveCamera().GetCompositeProjectionTransformMatrix(
        ren.GetTiledAspectRatio(), -1, 1
    )
    inv = np.linalg.inv(np.array([[mat.GetElement(i, j) for j in range(4)] for i in range(4)]))
    j, i = np.meshgrid(np.arange(w), np.arange(h))
    x, y = 2 * (j + 0.5) / w - 1, 2 * (i + 0.5) / h - 1

    def unproject(z: float) -> np.ndarray:
        q = np.stack([x, y, np.full_like(x, z), np.ones_like(x)], -1) @ inv.T
        return q[..., :3] / q[..., 3:]

    a = unproject(-1.0)
    d = unproject(1.0) - a
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    t = -a[..., 2] / d[..., 2]
    p = a + t[..., None] * d
    oc = a - np.asarray(CENTER)
    b = (oc * d).sum(-1)
    near_ball = b * b - ((oc * oc).sum(-1) - (1.15 * RADIUS) ** 2) > 0  # off the outline
    floor = (t > 0) & ~near_ball & (np.abs(p[..., 0]) < 5.5) & (np.abs(p[..., 1]) < 5.5)
    return p[::-1], floor[::-1]


def run_occlusion(config: Config, log: Any = print) -> list[dict]:
    """Run the occlusion experiment; returns its rows."""
    from vislight.renderers import shader as shader_backend
    from vislight.renderers.lighting import Lighting
    from vislight.renderers.raytrace import raytrace

    size = (160, 120) if config.quick else (320, 240)
    res = 32 if config.quick else 96
    repeats = max(2, min(config.repeats, 5))
    rows: list[dict] = []
    for scene in ("sphere-on-plane", "cluster"):
        probe = _plotter(size, scene, res)
        common.screenshot(probe)
        ref_lighting = Lighting(_lights(REFERENCE_SAMPLES))
        ref = raytrace(probe, ref_lighting, max_depth=0).linear[..., :3]
        mask = common.depth_mask(probe)
        triangles = sum(a.GetMapper().GetInput().GetNumberOfCells() for a in probe.actors.values())
        floor_ref = None
        if scene == "sphere-on-plane":  # the sun's share of each floor pixel, and A exact
            from vislight.shadows.occlusion import sphere_on_plane

            sun = raytrace(probe, Lighting(_lights(1)[1:]), max_depth=0).linear[..., 0]
            p, floor = _floor(probe)
            floor_ref = (floor, sun[floor], sphere_on_plane(p[floor], CENTER, RADIUS))
        variants: dict[str, Any] = {}
        for n in PIXEL_SAMPLES:
            pl = _plotter(size, scene, res)
            shader_backend.apply(pl, Lighting(_lights(n)), occlusion="pixel")
            variants[f"pixel-{n}"] = ("shader", n, pl)
        for n in CACHED_SAMPLES:
            pl = _plotter(size, scene, res)
            shader_backend.apply(pl, Lighting(_lights(n)), occlusion="cached")
            variants[f"cached-{n}"] = ("shader", n, pl)
        pl = _plotter(size, scene, res)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # SSAO: an ApproximationWarning, by design
            Lighting(_lights(16)).apply(pl, backend="vtk")
        variants["vtk-ssao"] = ("vtk", 16, pl)
        images = {k: common.screenshot(v[2]) for k, v in variants.items()}
        times = common.time_alternating({k: _nudger(v[2]) for k, v in variants.items()}, repeats)
        base = times["pixel-1"]
        for key, (renderer, n, _pl) in variants.items():
            err = image_error(images[key], ref, mask)
            note = f"{n} samples; reference: ray tracer, {REFERENCE_SAMPLES} samples"
            if floor_ref is not None:  # value = R_a 0.7 A + the sun's terms, R_a = 1
                floor, sun, exact = floor_ref
                a_est = (images[key][..., 0][floor] / 255.0 - sun) / 0.7
                e = np.abs(a_est - exact) * 255.0
                note += f"; floor A vs closed form: mean {e.mean():.1f}/255, p99 "
                note += f"{np.percentile(e, 99):.1f}/255"
            rows.append(
                make_row(
                    "occlusion",
                    f"{scene}-{key}",
                    renderer,
                    config,
                    scene=scene,
                    triangles=int(triangles),
                    pixels=int(mask.sum()),
                    lights=2,
                    time_ms=times[key],
                    time_ratio=times[key] / base,
                    note=note,
                    **err,
                )  # fmt: skip
            )
        for _, _, pl in variants.values():
            pl.close()
        probe.close()
        log(
            f"  occlusion {scene}: "
            + ", ".join(
                f"{r['variant'].split(scene + '-')[1]} dE {r['delta_e_mean']:.2f} "
                f"{r['time_ms']:.0f} ms"
                for r in rows[-len(variants) :]
            )
        )
    return rows


def plot_occlusion(rows: Sequence[dict], out: Path, plt: Any) -> list[Path]:
    """Mean CIEDE2000 against the converged reference, against the frame time."""
    from vislight.io.output import save_figure

    fig, axes = plt.subplots(1, 2, figsize=(9.5, 3.9), sharey=False)
    for ax, scene in zip(axes, ("sphere-on-plane", "cluster"), strict=True):
        s = [r for r in rows if r["scene"] == scene]
        for family, style in (("pixel", "o-"), ("cached", "s-"), ("vtk-ssao", "x")):
            f = [r for r in s if r["variant"].split(scene + "-")[1].startswith(family)]
            if not f:
                continue
            t = np.array([float(r["time_ms"]) for r in f])
            e = np.array([float(r["delta_e_mean"]) for r in f])
            ax.plot(t, e, style, label=family)
            for r, ti, ei in zip(f, t, e, strict=True):
                ax.annotate(r["variant"].rsplit("-", 1)[-1], (ti, ei), fontsize=7)
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(matplotlib_null())
        ax.set_xlabel("frame time after a camera move, ms (median)")
        ax.set_title(scene, fontsize=9)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("mean CIEDE2000 vs 1024-sample reference")
    fig.suptitle("Ambient occlusion: error against time (shader per pixel, cached, VTK's SSAO)")
    fig.tight_layout()
    path = out / "occlusion.png"
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return [path]
