"""The cheapest renderer that gives the effects a scene calls for.

:func:`effects` names what a plotter's scene lit by a :class:`~vislight.Lighting`
calls for: the light kinds, and the global effects of MODEL.md ("Global
terms") that only the ray tracer computes (shadows, reflection, refraction).
:func:`render` then draws it with the GLSL ``"shader"`` backend when no global
effect is called for (or VTK's ``"vtk"`` pipeline when the shader backend is
not available) and with the ray tracer otherwise, and says which and why.
"""

from __future__ import annotations

import dataclasses
import importlib
import logging
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from .actors import get_material
from .lighting import Lighting
from .lights import AmbientLight, Light
from .renderers.raytrace import RaytraceResult, raytrace

__all__ = ["BACKENDS", "Effects", "RenderResult", "effects", "render"]

#: What :func:`render` accepts as ``backend``.
BACKENDS = ("auto", "raytrace", "shader", "vtk")

#: The global effects (MODEL.md, "Global terms"), in the order they are named.
GLOBAL_EFFECTS = ("shadows", "reflection", "refraction")

_log = logging.getLogger("vislight")


@dataclasses.dataclass(frozen=True)
class Effects:
    """What a scene calls for.

    Attributes
    ----------
    light_kinds : dict
        Light kind (``"ambient"``, ``"point"``, ``"spot"``, ``"distant"``) to count.
    shadow_lights : tuple of int
        Indices into ``lighting.lights`` of the lights that cast shadows
        (``shadows=True`` and a non-zero diffuse or specular row), when any lit
        surface is shown.
    reflection, refraction : tuple of str
        Names of the shown actors whose material has ``reflectivity`` /
        ``transmission`` above 0.
    translucent : tuple of str
        Actors with opacity below 1 (blended by every backend; not a global effect).
    """

    light_kinds: dict[str, int]
    shadow_lights: tuple[int, ...]
    reflection: tuple[str, ...]
    refraction: tuple[str, ...]
    translucent: tuple[str, ...] = ()

    @property
    def shadows(self) -> bool:
        """Whether any light casts shadows onto a lit surface."""
        return bool(self.shadow_lights)

    @property
    def global_effects(self) -> tuple[str, ...]:
        """The global effects called for (``"shadows"``, ``"reflection"``, ``"refraction"``)."""
        present = {
            "shadows": self.shadows,
            "reflection": bool(self.reflection),
            "refraction": bool(self.refraction),
        }
        return tuple(name for name in GLOBAL_EFFECTS if present[name])

    @property
    def needs_raytracing(self) -> bool:
        """True when a global effect is called for."""
        return bool(self.global_effects)

    def without_shadows(self) -> Effects:
        """The same effects with shadows turned off (``render(..., shadows=False)``)."""
        return dataclasses.replace(self, shadow_lights=())

    def describe(self) -> str:
        """One line naming the lights and the global effects."""
        kinds = ", ".join(f"{n} {k}" for k, n in self.light_kinds.items()) or "no lights"
        parts = []
        if self.shadow_lights:
            parts.append(f"shadows from light(s) {list(self.shadow_lights)}")
        if self.reflection:
            parts.append(f"reflection on {', '.join(self.reflection)}")
        if self.refraction:
            parts.append(f"refraction through {', '.join(self.refraction)}")
        glob = "; ".join(parts) if parts else "no global effect"
        return f"{kinds}; {glob}"

    def __str__(self) -> str:
        return self.describe()


def _as_lighting(lighting: Lighting | Light | Sequence[Light]) -> Lighting:
    if isinstance(lighting, Lighting):
        return lighting
    if isinstance(lighting, Light) or (
        isinstance(lighting, Sequence) and not isinstance(lighting, str | bytes)
    ):
        return Lighting(lighting)
    raise TypeError(f"lighting must be a Lighting or lights, got {lighting!r}")


def _shown_actors(plotter: Any):
    if not hasattr(plotter, "renderer"):
        raise TypeError(f"plotter must be a pyvista.Plotter, got {type(plotter).__name__}")
    for actor in plotter.renderer.GetActors():
        prop = actor.GetProperty()
        if not actor.GetVisibility() or actor.GetMapper() is None or prop is None:
            continue
        if prop.GetOpacity() <= 0:
            continue
        yield actor


def _name(actor: Any) -> str:
    name = getattr(actor, "name", None)
    return name if isinstance(name, str) and name else f"actor@{id(actor):x}"


def effects(plotter: Any, lighting: Lighting | Light | Sequence[Light]) -> Effects:
    """Name the light kinds and global effects a plotter's scene calls for.

    Lights cast shadows unless made with ``shadows=False`` (``Light.shadows``),
    so a lit scene calls for shadows by default; reflection and refraction come
    from actor materials (``Material(reflectivity=..., transmission=...)``).

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> pl = pv.Plotter(off_screen=True)
    >>> _ = pl.add_mesh(pv.Sphere())
    >>> e = vl.effects(pl, vl.Lighting([vl.PointLight((0, 0, 5), shadows=False)]))
    >>> e.light_kinds, e.global_effects
    ({'point': 1}, ())
    """
    lighting = _as_lighting(lighting)
    kinds: dict[str, int] = {}
    for light in lighting.lights:
        kinds[light.kind] = kinds.get(light.kind, 0) + 1
    refl, refr, translucent = [], [], []
    any_lit = False
    for actor in _shown_actors(plotter):
        prop = actor.GetProperty()
        if prop.GetRepresentation() != 2:  # points/wireframe: not traced
            continue
        any_lit |= bool(prop.GetLighting())
        material = get_material(actor)
        if material.reflectivity > 0:
            refl.append(_name(actor))
        if material.transmission > 0:
            refr.append(_name(actor))
        if prop.GetOpacity() < 1:
            translucent.append(_name(actor))
    shadow_lights = tuple(
        i
        for i, light in enumerate(lighting.lights)
        if any_lit
        and light.shadows
        and not isinstance(light, AmbientLight)
        and bool(np.any(light.matrix[1:] > 0))
    )
    return Effects(kinds, shadow_lights, tuple(refl), tuple(refr), tuple(translucent))


@dataclasses.dataclass
class RenderResult(RaytraceResult):
    """An image from :func:`render`, with the backend chosen and why.

    Attributes
    ----------
    backend : str
        ``"raytrace"``, ``"shader"`` or ``"vtk"``.
    reason : str
        Why that backend (the effects called for, a fallback).
    effects : Effects
    """

    backend: str = ""
    reason: str = ""
    effects: Effects | None = None


def _shader_available() -> tuple[bool, str]:
    try:
        importlib.import_module("vislight.renderers.shader")
    except Exception as exc:  # any import failure means: not usable here
        return False, f"{type(exc).__name__}: {exc}"
    return True, ""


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
    backend : {"auto", "raytrace", "shader", "vtk"}
        ``"auto"``: the ray tracer when :func:`effects` names a global effect,
        else the ``"shader"`` backend (``"vtk"`` if it cannot be imported).
    shadows : bool, optional
        ``False`` turns shadows off (they then call for nothing); ``None`` or
        ``True`` leaves them to each light's ``shadows`` flag.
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
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if shadows is not None and not isinstance(shadows, bool):
        raise TypeError(f"shadows must be True, False or None, got {shadows!r}")
    lighting = _as_lighting(lighting)
    eff = effects(plotter, lighting)
    if shadows is False:
        eff = eff.without_shadows()
    chosen = backend
    if backend == "auto":
        if eff.needs_raytracing:
            chosen = "raytrace"
            reason = f"global effects called for: {', '.join(eff.global_effects)}"
        else:
            ok, why = _shader_available()
            chosen = "shader" if ok else "vtk"
            reason = "no global effect called for: the local model on the GPU pipeline"
            if not ok:
                reason += f" (shader backend unavailable, {why}; VTK's built-in pipeline)"
    else:
        reason = f"backend {backend!r} asked for"
        missing = [e for e in eff.global_effects] if backend != "raytrace" else []
        if missing:
            reason += f" (global effects not rendered by it: {', '.join(missing)})"
    if chosen != "raytrace" and kw:
        reason += f" (ray-tracing options ignored: {', '.join(sorted(kw))})"
    _log.info("vislight.render: %s, %s; scene: %s", chosen, reason, eff)
    if verbose:
        print(f"vislight.render: {chosen}: {reason}")

    if chosen == "raytrace":
        res = raytrace(plotter, lighting, shadows=shadows is not False, **kw)
        return RenderResult(
            res.linear,
            res.stats,
            res.encoding,
            res.rays,
            backend=chosen,
            reason=reason,
            effects=eff,
        )
    t0 = time.perf_counter()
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
    img = np.asarray(plotter.screenshot(return_img=True), dtype=np.float64)[..., :3] / 255.0
    if not (keep or was_applied):
        lighting.remove(plotter)  # the plotter as it was (VTK's own lighting and properties)
    stats = {"seconds": {"total": time.perf_counter() - t0}, "size": img.shape[1::-1]}
    return RenderResult(img, stats, backend=chosen, reason=reason, effects=eff)
