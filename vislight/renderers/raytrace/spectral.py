"""The ray tracer, fully spectral: one grey trace per wavelength band.

The bands come from :func:`vislight.spectral.spectral_bands` (below the renderers);
each band is traced by :class:`~vislight.renderers.raytrace.integrator.Tracer` and the band
images are integrated against the colour-matching functions.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np

from vislight.core.lights import Light
from vislight.core.materials import Material
from vislight.plots.scene import Scene
from vislight.renderers.lighting import Lighting
from vislight.renderers.raytrace.integrator import Tracer
from vislight.renderers.result import RenderResult
from vislight.spectral.bands import background_bands, spectral_bands

__all__ = ["raytrace_spectral"]


def raytrace_spectral(
    plotter: Any,
    lighting: Any,
    *,
    bands: int = 16,
    max_depth: int = 3,
    samples: int = 1,
    shadows: bool = True,
    min_weight: float = 1e-3,
    seed: int = 0,
    threads: int | None = None,
    size: tuple[int, int] | None = None,
    encoding: str = "linear",
):
    """The ray tracer, fully spectral: one grey trace per wavelength band.

    Each band is the scene with every mesh's material and every light replaced
    by their band means (:func:`vislight.spectral.spectral_bands`); the background is treated
    as a D65-shaped emission of its colour. The band images are integrated
    against the CMFs (:meth:`vislight.spectral.Bands.to_rgb`). Costs ``bands`` traces (and BVH
    builds). With ``bands=471`` and one material it equals
    :func:`vislight.raytrace` on :func:`vislight.exact_lights` (docs/model.md's ``k_r``,
    ``k_t`` are scalars, so exact products are exact through every bounce).

    Parameters
    ----------
    plotter : pyvista.Plotter
    lighting : Lighting, Light or sequence of Light
    bands : int
    max_depth, samples, shadows, min_weight, seed, threads, size, encoding
        As :func:`vislight.raytrace`.

    Returns
    -------
    RenderResult
        ``.linear`` the linear RGB image (unclamped); ``.stats`` summed over
        the bands (``rays``, ``seconds``) plus ``bands``.

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> pl = pv.Plotter(off_screen=True, window_size=(20, 15))
    >>> _ = vl.set_material(pl.add_mesh(pv.Sphere()), vl.Material(color=vl.reflectance("red")))
    >>> res = vl.raytrace_spectral(pl, [vl.PointLight((0, 0, 5), color=vl.illuminant("A"))],
    ...                            bands=4, max_depth=0)
    >>> res.linear.shape, res.stats["bands"]
    ((15, 20, 3), 4)
    """
    if isinstance(lighting, Light) or (
        isinstance(lighting, Sequence) and not isinstance(lighting, str | bytes)
    ):
        lighting = Lighting(lighting)
    if not isinstance(lighting, Lighting):
        raise TypeError(f"lighting must be a Lighting or lights, got {lighting!r}")
    scene = Scene.from_plotter(plotter, interpolation=lighting.interpolation)
    for m in scene.meshes:
        if any(x is not None for x in (m.point_colors, m.cell_colors, m.point_scalars)):
            raise TypeError(
                f"raytrace_spectral: mesh {m.name!r} is coloured by scalars or a block colour "
                "(RGB without a spectrum); give it a spectral material instead"
            )
    if scene.background_from_gl:
        import warnings

        from vislight.core.diagnostics import ApproximationWarning

        warnings.warn(
            "raytrace_spectral: the renderer's background (a horizontal or radial gradient, "
            "or a texture) is drawn as its first colour, Background",
            ApproximationWarning,
            stacklevel=2,
        )
    lights = tuple(lighting.lights)
    split = [spectral_bands(lights, m.material, bands) for m in scene.meshes]
    if not split:
        split = [spectral_bands(lights, Material(), bands)]
    bg = background_bands(scene.background, split[0])
    bg_top = (
        None if scene.background_top is None else background_bands(scene.background_top, split[0])
    )
    images, rays, seconds = [], {}, {}
    for k in range(len(split[0].scenes)):
        meshes = [
            dataclasses.replace(m, material=s.scenes[k][1])
            for m, s in zip(scene.meshes, split, strict=True)
        ]
        scene_k = dataclasses.replace(
            scene,
            meshes=meshes,
            background=np.full(3, bg[k]),
            background_top=None if bg_top is None else np.full(3, bg_top[k]),
        )
        lighting_k = Lighting(
            split[0].scenes[k][0], model=lighting.model, blinn_scale=lighting.blinn_scale,
            interpolation=lighting.interpolation, two_sided=lighting.two_sided,
        )  # fmt: skip
        tracer = Tracer(scene_k, lighting_k, max_depth=max_depth, shadows=shadows,
                        min_weight=min_weight)  # fmt: skip
        res = tracer.render(samples=samples, seed=seed, threads=threads, size=size)
        images.append(res.linear[..., 0])
        for key, value in res.stats.get("rays", {}).items():
            rays[key] = rays.get(key, 0) + value
        for key, value in res.stats.get("seconds", {}).items():
            seconds[key] = seconds.get(key, 0.0) + value
    stats = {"rays": rays, "seconds": seconds, "bands": len(images)}
    return RenderResult(
        linear=split[0].to_rgb(images), stats=stats, encoding=encoding, backend="raytrace"
    )
