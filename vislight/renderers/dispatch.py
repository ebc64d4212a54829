"""``vl.render``: the cheapest renderer that gives the effects a scene calls for.

:func:`vislight.plots.effects` names what a plotter's scene lit by a
:class:`~vislight.Lighting` calls for: the light kinds, and the global effects of
docs/model.md, "Global terms", that only the ray tracer computes (shadows, reflection,
refraction). :func:`render` then draws it with the GLSL ``"shader"`` backend when no global
effect is called for (or VTK's ``"vtk"`` pipeline when the shader backend is
not available) and with the ray tracer otherwise, and says which and why.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from vislight.core.lights import Light
from vislight.plots.effects import GLOBAL_EFFECTS, Effects, effects
from vislight.renderers import registry
from vislight.renderers.lighting import Lighting
from vislight.renderers.result import RenderResult

__all__ = ["GLOBAL_EFFECTS", "Effects", "RenderResult", "effects", "render"]

_log = logging.getLogger("vislight")


def _as_lighting(lighting: Lighting | Light | Sequence[Light]) -> Lighting:
    if isinstance(lighting, Lighting):
        return lighting
    if isinstance(lighting, Light) or (
        isinstance(lighting, Sequence) and not isinstance(lighting, str | bytes)
    ):
        return Lighting(lighting)
    raise TypeError(f"lighting must be a Lighting or lights, got {lighting!r}")


def render(
    plotter: Any,
    lighting: Lighting | Light | Sequence[Light],
    *,
    backend: str = "auto",
    shadows: bool | None = None,
    verbose: bool = False,
    keep: bool = False,
    **kw: Any,
) -> RenderResult:
    """Render a plotter with the cheapest backend that gives the effects called for.

    Parameters
    ----------
    plotter : pyvista.Plotter
    lighting : Lighting, Light or sequence of Light
    backend : {"auto", "vtk", "shader", "raytrace"}
        ``"auto"``: the registry's one rule (:func:`vislight.renderers.registry.auto`),
        the cheapest backend that draws every global effect :func:`effects` names: the
        ray tracer for reflection and refraction, else the ``"shader"`` backend, which
        draws exact shadows (``"vtk"`` if it cannot be imported: then shadows are ray
        traced).
    shadows : bool, optional
        ``False`` turns shadows off (they then call for nothing); ``None`` or
        ``True`` leaves them to each light's ``shadows`` flag: on by default for the
        lights you make, on for lights taken over from a plot
        (:meth:`vislight.Lighting.from_plotter`) only if the plot had
        ``enable_shadows()``, so a taken-over plot is ray traced only for what it had.
    keep : bool
        Leave a GPU backend applied to the plotter afterwards (by default the plotter is
        left as it was found; a lighting already applied to it stays applied).
    verbose : bool
        Print the choice and its reason (it is also logged to the ``vislight``
        logger at INFO level, and kept in :attr:`RenderResult.reason`).
    **kw
        Options of :func:`vislight.raytrace` (``max_depth``, ``samples``, ...),
        used when ray tracing.

    Returns
    -------
    RenderResult
        ``.image`` (float, ``(H, W, 3)``), ``.backend``, ``.reason``, ``.effects``,
        ``.stats`` and ``.save(path)``.

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> pl = pv.Plotter(off_screen=True, window_size=(40, 30))
    >>> _ = vl.set_material(pl.add_mesh(pv.Sphere()), vl.Material(reflectivity=0.5))
    >>> res = vl.render(pl, vl.Lighting([vl.PointLight((0, 0, 5))]), max_depth=1)
    >>> res.backend, res.effects.global_effects
    ('raytrace', ('shadows', 'reflection'))
    """
    allowed = registry.choices("plotter", "image")
    if backend not in allowed:
        raise ValueError(f"backend must be one of {allowed}, got {backend!r}")
    if shadows is not None and not isinstance(shadows, bool):
        raise TypeError(f"shadows must be True, False or None, got {shadows!r}")
    lighting = _as_lighting(lighting)
    eff = effects(plotter, lighting)
    if shadows is False:
        eff = eff.without_shadows()
    chosen = backend
    if backend == "auto":
        chosen, reason = registry.auto(eff.global_effects)
    else:
        reason = f"backend {backend!r} asked for"
        missing = registry.REGISTRY[backend].missing(eff.global_effects)
        if missing:
            reason += f" (global effects not rendered by it: {', '.join(missing)})"
    # scale and alpha mean the same on every backend (a GL screenshot scaled as PyVista's
    # screenshot(scale=...), a transparent background as its alpha): not ignored.
    gl_scale = int(kw.pop("scale", 1)) if chosen != "raytrace" else 1
    gl_alpha = bool(kw.pop("alpha", False)) if chosen != "raytrace" else False
    if chosen != "raytrace" and kw:
        reason += f" (ray-tracing options ignored: {', '.join(sorted(kw))})"
    _log.info("vislight.render: %s, %s; scene: %s", chosen, reason, eff)
    if verbose:
        print(f"vislight.render: {chosen}: {reason}")

    if chosen == "raytrace":
        res = registry.load("raytrace")(plotter, lighting, shadows=shadows is not False, **kw)
        return dataclasses.replace(res, backend=chosen, reason=reason, effects=eff)
    t0 = time.perf_counter()
    if shadows is False and chosen == "shader":
        # no shadows asked for: the same set-up with every light's shadows off
        lighting = Lighting(
            [x if x.kind == "ambient" else x.replace(shadows=False) for x in lighting.lights],
            model=lighting.model,
            blinn_scale=lighting.blinn_scale,
            interpolation=lighting.interpolation,
            two_sided=lighting.two_sided,
        )
    was_applied = lighting.applied_to(plotter) is not None
    try:
        lighting.apply(plotter, backend=chosen)
    except Exception as exc:
        if backend != "auto" or chosen != "shader":
            raise
        chosen = "vtk"
        reason += f" (shader backend failed, {type(exc).__name__}: {exc}; VTK's built-in pipeline)"
        _log.info("vislight.render: falling back to vtk: %s", exc)
        lighting.apply(plotter, backend=chosen)
    plotter.render()
    shot = plotter.screenshot(return_img=True, scale=gl_scale, transparent_background=gl_alpha)
    img = np.asarray(shot, dtype=np.float64)[..., : 4 if gl_alpha else 3] / 255.0
    if not (keep or was_applied):
        lighting.remove(plotter)  # the plotter as it was (VTK's own lighting and properties)
    stats = {"seconds": {"total": time.perf_counter() - t0}, "size": img.shape[1::-1]}
    return RenderResult(img, stats, backend=chosen, reason=reason, effects=eff)
