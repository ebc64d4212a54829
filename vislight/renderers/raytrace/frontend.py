"""The ray tracer's front end: :func:`raytrace`, from a plotter (or a scene) and a lighting
to an image, with the layers GL draws composited and what is not traced named."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vislight.core.color import ENCODINGS
from vislight.core.lights import Light
from vislight.core.validate import as_bool, as_size, check_open_plotter
from vislight.renderers.lighting import Lighting
from vislight.renderers.raytrace.counts import KINDS
from vislight.renderers.raytrace.integrator import Tracer
from vislight.renderers.raytrace.preparation import _check_int
from vislight.renderers.registry import check_image_memory
from vislight.renderers.result import RenderResult


def raytrace(
    plotter: Any,
    lighting: Lighting | Light | Sequence[Light],
    *,
    max_depth: int = 3,
    samples: int = 1,
    shadows: bool = True,
    min_weight: float = 1e-3,
    seed: int = 0,
    alpha: bool = False,
    encoding: str = "linear",
    threads: int | None = None,
    progress: bool | None = None,
    size: tuple[int, int] | None = None,
    record_rays: bool = False,
    spectral: bool = True,
    scale: int = 1,
    overlays: bool = True,
) -> RenderResult:
    """Ray-trace a PyVista plotter's whole window: the local model plus global terms.

    Every renderer of the window (subplots) is traced in its viewport with its own
    camera and background (docs/model.md, "The colour of a point", plus "Global
    terms"); meshes with their textures, points as spheres or camera-facing discs,
    tubes as cylinders. The GL pipeline's 2D layer (scalar bars, text, legends, the
    axes widget) and the 3D props the tracer does not trace (volumes, plain lines,
    edges) are composited from VTK's own rendering (:mod:`vislight.plots.overlays`), so the
    figure is the GL figure plus the global effects.

    Parameters
    ----------
    plotter : pyvista.Plotter
        Its renderers' visible props, cameras, viewports, window size and backgrounds.
    lighting : Lighting, Light or sequence of Light
        The lights and model choices (a bare light list uses :class:`Lighting`'s defaults).
    max_depth : int
        Deepest secondary ray (primary = depth 0); 0 gives the local model (with shadows).
    samples : int
        Rays per pixel: 1 samples the pixel centre (as VTK does); more are stratified
        and jittered with ``seed``, and averaged in linear RGB.
    shadows : bool
        Hard shadows for the lights whose ``shadows`` is on (one ray per light and point).
    min_weight : float
        Secondary rays whose path weight is below this are not traced.
    seed : int
        Seed of the jitter (the output is the same for the same seed).
    alpha : bool
        Add a 4th channel: the coverage, as GL's alpha (per sample 1 less the weight
        the camera ray carries straight through translucent surfaces to the
        background; a gradient background or a background image counts as covered),
        averaged over the samples (and, in :attr:`RenderResult.image`, the overlays'
        coverage).
    encoding : {"linear", "srgb"}
        Encoding of :attr:`RenderResult.image` and the default of ``save``.
    threads : int, optional
        Worker threads over blocks of pixels; by default 2 when a second core is free,
        else 1 (:func:`default_threads`). The image is the same either way.
    progress : bool, optional
        Show a tqdm progress bar (default: on a terminal, for 1M rays or more).
    size : (int, int), optional
        ``(width, height)``: render as if the window had this size (its 2D actors too).
    record_rays : bool
        Keep every batch of rays cast (for benchmarks replaying them through Embree).
    spectral : bool
        Spectrally exact direct light (issue 6) for meshes whose material or lights
        carry a spectrum: each (light, material) pair's products are integrated once
        (:func:`vislight.spectral.effective_lights`); ``False`` uses the componentwise
        RGB products. Meshes coloured by scalars always use RGB.
    scale : int
        Resolution beyond the window: ``scale`` times its pixels, the same figure (the
        overlays magnified as PyVista's ``screenshot(scale=...)`` magnifies them).
    overlays : bool
        Composite the GL layers (``False``: the traced image only).

    Returns
    -------
    RenderResult
        ``.image`` (with the overlays), ``.linear`` (traced, without them), ``.layers``,
        ``.stats`` (ray counts by kind, seconds by phase) and ``.save(path)``.

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> pl = pv.Plotter(off_screen=True, window_size=(40, 30))
    >>> _ = pl.add_mesh(pv.Sphere())
    >>> res = vl.raytrace(pl, vl.Lighting([vl.PointLight((0, 0, 5))]), max_depth=0)
    >>> res.image.shape, res.stats["rays"]["primary"]
    ((30, 40, 3), 1200)
    """
    from vislight.plots.overlays import (
        backgrounds,
        blending_order,
        gl_layer,
        overlay_layer,
        pass_shading,
    )
    from vislight.plots.scene import Window

    t0 = time.perf_counter()
    if isinstance(lighting, Light) or (
        isinstance(lighting, Sequence) and not isinstance(lighting, str | bytes)
    ):
        lighting = Lighting(lighting)
    if not isinstance(lighting, Lighting):
        raise TypeError(f"lighting must be a Lighting or lights, got {lighting!r}")
    if encoding not in ENCODINGS:
        raise ValueError(f"encoding must be one of {ENCODINGS}, got {encoding!r}")
    _check_int(max_depth, "max_depth", 0)
    _check_int(samples, "samples", 1)
    scale = _check_int(scale, "scale", 1)
    overlays = as_bool(overlays, "overlays")
    check_open_plotter(plotter)
    if not hasattr(plotter, "renderer") or not hasattr(plotter, "window_size"):
        raise TypeError(f"plotter must be a pyvista.Plotter, got {type(plotter).__name__}")
    old_size = tuple(int(v) for v in plotter.window_size)
    if size is not None:
        size = as_size(size, "size")
    w_out, h_out = old_size if size is None else size
    check_image_memory(w_out * scale, h_out * scale, "raytrace")  # before any allocation
    if size is not None:
        plotter.window_size = list(size)
    try:
        window = Window.from_plotter(plotter, interpolation=lighting.interpolation)
        if overlays:
            lighting = _without_plots_own_ssao(lighting, window)
        _warn_departures(plotter, overlays, samples)
        backgrounds(plotter, window, scale=scale)  # GL's, where it is more than a colour
        t_scene = time.perf_counter() - t0
        width, height = window.size
        out: NDArray | None = None  # the image, allocated unless one renderer fills it
        parts: list[RenderResult] = []
        for i, scene in enumerate(window.scenes):
            x0, y0, w, h = window.pixel_box(i, scale)
            if scene.is_empty:
                img = scene.background_image(w, h)
                if alpha:
                    img = np.concatenate([img, scene.background_coverage(w, h)[..., None]], -1)
            else:
                tracer = Tracer(
                    scene,
                    lighting,
                    max_depth=max_depth,
                    shadows=shadows,
                    min_weight=min_weight,
                    spectral=spectral,
                )
                part = tracer.render(
                    samples=samples,
                    seed=seed,
                    alpha=alpha,
                    threads=threads,
                    progress=progress,
                    size=(w, h),
                    record_rays=record_rays,
                )
                parts.append(part)
                img = part.linear
            full = (x0, y0, w, h) == (0, 0, width * scale, height * scale)
            if out is None and full and len(window.scenes) == 1:
                out = img  # the one renderer fills the window: its image is the figure
                continue
            if out is None:
                out = np.zeros((height * scale, width * scale, 4 if alpha else 3))
            hh, ww = min(h, out.shape[0] - y0), min(w, out.shape[1] - x0)
            out[y0 : y0 + hh, x0 : x0 + ww] = img[:hh, :ww]
        if out is None:
            out = np.zeros((height * scale, width * scale, 4 if alpha else 3))
        t1 = time.perf_counter()
        shading = pass_shading(plotter, window, scale=scale) if overlays else None
        if shading is not None:  # eye-dome lighting and SSAO, on the traced figure
            out = out.copy()
            out[..., :3] *= shading
        layers = []
        if overlays:
            blending_order(plotter, window)
            layers = [
                layer
                for layer in (
                    gl_layer(plotter, window, lighting, scale=scale),
                    overlay_layer(plotter, window, scale=scale),
                )
                if layer is not None
            ]
        else:
            gl_props = [name for sc in window.scenes for name in sc.gl_props]
            if gl_props:
                import warnings

                from vislight.core.diagnostics import ApproximationWarning

                warnings.warn(
                    f"{', '.join(gl_props)}: not traced and, with overlays=False, not drawn "
                    "(plain lines, wireframes, volumes come from the GL layer)",
                    ApproximationWarning,
                    stacklevel=2,
                )
        t_overlays = time.perf_counter() - t1
    finally:
        if size is not None:
            plotter.window_size = list(old_size)
    stats = _merge_stats(parts)
    stats["size"] = (width * scale, height * scale)
    stats["renderers"] = len(window.scenes)
    stats["layers"] = len(layers)
    stats["seconds"]["scene"] = t_scene
    stats["seconds"]["overlays"] = t_overlays
    stats["seconds"]["total"] = time.perf_counter() - t0
    rays = None
    if record_rays:
        rays = [r for p in parts for r in (p.rays or [])]
    return RenderResult(
        out, stats, encoding=encoding, rays=rays, backend="raytrace", layers=layers
    )


def _merge_stats(parts: Sequence[RenderResult]) -> dict[str, Any]:
    """The stats of several renderers' traces: counts and times summed."""
    if len(parts) == 1:
        return dict(parts[0].stats)
    stats: dict[str, Any] = {
        "rays": {k: 0 for k in KINDS},
        "shadow_skipped": 0,
        "seconds": {},
        "max_weight": {},
    }
    for key in ("triangles", "spheres", "discs", "segments"):
        stats[key] = 0
    for p in parts:
        ps = p.stats
        for k, v in ps["rays"].items():
            stats["rays"][k] = stats["rays"].get(k, 0) + v
        stats["shadow_skipped"] += ps["shadow_skipped"]
        for k, v in ps["seconds"].items():
            stats["seconds"][k] = stats["seconds"].get(k, 0.0) + v
        for k, v in ps["max_weight"].items():
            stats["max_weight"][k] = max(stats["max_weight"].get(k, 0.0), v)
        for key in ("triangles", "spheres", "discs", "segments"):
            stats[key] += ps[key]
        for key in ("samples", "max_depth", "threads"):
            stats[key] = ps[key]
    if not parts:
        stats["seconds"] = {"build": 0.0, "trace": 0.0}
    return stats


def render_pass_departures(
    renderer: Any, index: int, samples: int = 1, overlays: bool = True
) -> list[str]:
    """What the render passes of PyVista renderer ``index`` do that the tracer does not.

    Depth of field and blurring are image passes over GL's own frame: the traced figure
    is drawn without them (and its GL layers too). Eye-dome lighting and SSAO are kept
    (their factor read from GL, :func:`vislight.plots.overlays.pass_shading`), and named
    only with ``overlays=False``, where no GL render is made. SSAA and FXAA smooth edges
    as ``samples`` rays per pixel do: named where ``samples`` is 1.

    Examples
    --------
    >>> import pyvista as pv
    >>> pl = pv.Plotter(off_screen=True)
    >>> pl.enable_depth_of_field()
    >>> render_pass_departures(pl.renderer, 0)[0].split(":")[0]
    'renderer 0'
    """
    rp = getattr(renderer, "_render_passes", None)
    out: list[str] = []
    if rp is None:
        return out
    lost = [
        (getattr(rp, "_dof_pass", None), "depth of field (enable_depth_of_field)"),
        (getattr(rp, "_blur_passes", None), "blurring (add_blurring)"),
    ]
    if not overlays:
        lost += [
            (getattr(rp, "_edl_pass", None), "eye-dome lighting (enable_eye_dome_lighting)"),
            (getattr(rp, "_ssao_pass", None), "screen-space ambient occlusion (enable_ssao)"),
        ]
    for obj, what in lost:
        if obj:
            out.append(
                f"renderer {index}: {what} is a GL image pass; the ray-traced figure is "
                "drawn without it"
            )
    smooth = getattr(rp, "_ssaa_pass", None) is not None or (
        hasattr(renderer, "GetUseFXAA") and renderer.GetUseFXAA()
    )
    if smooth and samples == 1:
        out.append(
            f"renderer {index}: anti-aliasing (enable_anti_aliasing) is not traced with "
            "samples=1 (one ray through each pixel centre); samples=4 or more smooth the "
            "edges"
        )
    return out


def _warn_departures(plotter: Any, overlays: bool, samples: int = 1) -> None:
    """Name what the plotter's actors and render passes ask for that the tracer does not
    draw, once each."""
    from vislight.core.diagnostics import WarnOnce
    from vislight.plots.actors import actor_departures

    warn = WarnOnce()
    for i, ren in enumerate(plotter.renderers):
        for problem in render_pass_departures(ren, i, samples, overlays):
            warn(problem, stacklevel=4)
    for ren in plotter.renderers:
        for index, actor in enumerate(ren.GetActors()):
            if not actor.GetVisibility() or actor.GetProperty() is None:
                continue
            for problem in actor_departures(
                actor, index, backend="raytrace", renderer=ren, edges=not overlays
            ):
                warn(problem, stacklevel=4)


def _without_plots_own_ssao(lighting: Lighting, window: Any) -> Lighting:
    """``lighting`` without occlusion where the window's own SSAO pass draws it.

    :meth:`Lighting.from_plotter` reads a plot's ``enable_ssao()`` as an occluding ambient
    light; the traced figure keeps that pass as GL draws it (its shading factor composited,
    :func:`vislight.plots.overlays.pass_shading`), so the tracer adds no occlusion of its
    own on top. An occluding light set by hand (other radius or kernel size) is traced.
    """
    passes = [getattr(r, "_render_passes", None) for r in window.renderers]
    own = [getattr(p, "_ssao_pass", None) for p in passes if p is not None]
    own = [p for p in own if p is not None]
    if not own:
        return lighting
    keys = {(float(p.GetRadius()), int(p.GetKernelSize())) for p in own}
    lights = [
        x.replace(occlusion=False)
        if getattr(x, "occlusion", False) and (float(x.occlusion_distance), int(x.samples)) in keys
        else x
        for x in lighting.lights
    ]
    return lighting.replace(lights=lights)
