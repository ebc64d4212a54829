"""Soft shadows: the error of N light samples against a converged reference, and its time.

A floor under a sphere, lit by a light with a size (docs/model.md, "Lights with a
size"): a spherical point light (``radius``) or a sun (``DistantLight(angle=...)``).
The shader backend draws it with ``N`` stratified, deterministic samples per pixel
(1, 4, 16, 64); the reference is the ray tracer's image of the same scene with many
samples (256 in ``--quick``, 1024 otherwise), whose penumbra has converged. Each
variant's row holds the 8-bit image's error against that reference and the median
time of a frame whose visibility is recomputed (the camera is nudged between frames),
timed in alternation; ``note`` adds the mean visibility error in the penumbra.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vislight.apps.study import common
from vislight.apps.study.common import Config, image_error, make_row
from vislight.apps.study.plotting import column

__all__ = ["plot_soft_shadows", "run_soft_shadows"]

SAMPLES = (1, 4, 16, 64)


def _plotter(size: tuple[int, int], res: int):
    import pyvista as pv

    pl = pv.Plotter(off_screen=True, window_size=size)
    pl.ren_win.SetMultiSamples(0)
    pl.add_mesh(pv.Plane(i_size=8, j_size=8), color="white")
    ball = pv.Sphere(radius=0.6, center=(0, 0, 0.9), theta_resolution=res, phi_resolution=res)
    pl.add_mesh(ball, color="tan", smooth_shading=True)
    pl.camera_position = [(3.5, -4.0, 3.5), (0.0, 0.0, 0.4), (0, 0, 1)]
    return pl


def _lights():
    from vislight.core.lights import DistantLight, PointLight

    return {
        "sphere-light": PointLight((1.2, 1.0, 3.0), radius=0.5, intensity=0.8),
        "sun-8deg": DistantLight((-0.5, -0.3, -1.0), angle=8.0, intensity=0.8),
    }


def _nudger(pl: Any) -> Any:
    """A frame whose visibility must be recomputed: the camera turns by +-0.01 degree."""
    frame = common.frame_timer(pl)
    state = {"sign": 1.0}

    def run() -> None:
        pl.camera.azimuth = pl.camera.azimuth + 0.01 * state["sign"]
        state["sign"] = -state["sign"]
        frame()

    return run


def run_soft_shadows(config: Config, log: Any = print) -> list[dict]:
    """Run the soft-shadow experiment; returns its rows."""
    from vislight.core.lights import AmbientLight
    from vislight.renderers.lighting import Lighting
    from vislight.renderers.raytrace import raytrace
    from vislight.shadows.visibility import shadow_mask

    res = 32 if config.quick else 96
    ref_samples = 256 if config.quick else 1024
    rows = []
    for name, light in _lights().items():
        ref_light = light.replace(samples=ref_samples)
        ref_lighting = Lighting([AmbientLight(0.2), ref_light])
        probe = _plotter(config.size, res)
        common.screenshot(probe)
        ref = raytrace(probe, ref_lighting, max_depth=0).linear[..., :3]
        ref_v = shadow_mask(probe, ref_lighting)[..., 1]
        triangles = sum(a.GetMapper().GetInput().GetNumberOfCells() for a in probe.actors.values())
        mask = common.depth_mask(probe)
        penumbra = mask & (ref_v > 0.02) & (ref_v < 0.98)
        probe.close()
        plotters, images, vis = {}, {}, {}
        for n in SAMPLES:
            pl = _plotter(config.size, res)
            lighting = Lighting([AmbientLight(0.2), light.replace(samples=n)])
            lighting.apply(pl, backend="shader")
            images[n] = common.screenshot(pl)
            vis[n] = shadow_mask(pl, lighting)[..., 1]
            plotters[n] = pl
        times = common.time_alternating(
            {str(n): _nudger(pl) for n, pl in plotters.items()}, max(2, config.repeats)
        )
        for n, pl in plotters.items():
            err = image_error(images[n], ref, mask)
            v_err = float(np.abs(vis[n] - ref_v)[penumbra].mean()) if penumbra.any() else 0.0
            rows.append(
                make_row(
                    "soft_shadows",
                    f"{name}-{n}",
                    "shader",
                    config,
                    scene=f"floor-and-sphere, {name}",
                    triangles=int(triangles),
                    pixels=int(mask.sum()),
                    lights=2,
                    time_ms=times[str(n)],
                    time_ratio=times[str(n)] / times[str(SAMPLES[0])],
                    note=f"{n} samples; mean |V - V_ref| {v_err:.4f} over "
                    f"{int(penumbra.sum())} penumbra pixels; reference: ray tracer, "
                    f"{ref_samples} samples",
                    **err,
                )  # fmt: skip
            )
            pl.close()
        log(
            f"  soft_shadows {name}: "
            + ", ".join(
                f"{r['variant']} dE {r['delta_e_mean']:.2f}" for r in rows[-len(SAMPLES) :]
            )
        )
    return rows


def plot_soft_shadows(rows: Sequence[dict], out: Path, plt: Any) -> list[Path]:
    """Error (mean CIEDE2000 vs the converged reference) and frame time against samples."""
    from vislight.io.output import save_figure

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9.0, 3.8))
    for scene in dict.fromkeys(r["scene"] for r in rows):
        s = [r for r in rows if r["scene"] == scene]
        n = np.array([int(r["variant"].rsplit("-", 1)[1]) for r in s])
        label = scene.split(", ")[-1]
        ax1.plot(n, column(s, "delta_e_mean"), "o-", label=label)
        ax2.plot(n, column(s, "time_ms"), "o-", label=label)
    for ax in (ax1, ax2):
        ax.set_xscale("log", base=2)
        ax.set_xlabel("samples per pixel and light")
        ax.legend(fontsize=8)
    ax1.set_ylabel("mean CIEDE2000 vs converged reference")
    ax2.set_ylabel("frame time, ms (median)")
    fig.suptitle("Soft shadows: accuracy against samples (shader backend)")
    fig.tight_layout()
    path = out / "soft_shadows.png"
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return [path]
