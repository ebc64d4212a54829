"""What a scene calls for: the light kinds, and the global effects only the ray tracer draws.

:func:`effects` names what a plotter's scene lit by a :class:`~vislight.Lighting` calls
for: the light kinds, and the global effects of docs/model.md ("Global terms"): shadows,
reflection, refraction. :func:`vislight.render` uses it to choose a renderer.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np

from vislight.core.lights import AmbientLight, Light
from vislight.kernel.model import check_lights
from vislight.plots.actors import get_material

__all__ = ["GLOBAL_EFFECTS", "Effects", "effects"]

#: The global effects (docs/model.md, "Global terms"), in the order they are named.
GLOBAL_EFFECTS = ("shadows", "reflection", "refraction")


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


def _lights_of(lighting: Any) -> tuple[Light, ...]:
    """The lights of a :class:`~vislight.Lighting` (anything with ``.lights``) or of
    a light or sequence of lights (read without importing ``Lighting``, which is above)."""
    if isinstance(lighting, Light) or (
        isinstance(lighting, Sequence) and not isinstance(lighting, str | bytes)
    ):
        return check_lights(lighting)
    lights = getattr(lighting, "lights", None)
    if isinstance(lights, tuple) and all(isinstance(x, Light) for x in lights):
        return lights
    raise TypeError(f"lighting must be a Lighting or lights, got {lighting!r}")


def _shown_actors(plotter: Any):
    if not hasattr(plotter, "renderer"):
        raise TypeError(f"plotter must be a pyvista.Plotter, got {type(plotter).__name__}")
    # Every renderer of the window: the ray tracer traces them all (docs/raytrace.md,
    # "Whole windows").
    renderers = getattr(plotter, "renderers", None) or [plotter.renderer]
    for actor in (a for ren in renderers for a in ren.GetActors()):
        prop = actor.GetProperty()
        if not actor.GetVisibility() or actor.GetMapper() is None or prop is None:
            continue
        if prop.GetOpacity() <= 0:
            continue
        yield actor


def _name(actor: Any) -> str:
    name = getattr(actor, "name", None)
    return name if isinstance(name, str) and name else f"actor@{id(actor):x}"


def effects(plotter: Any, lighting: Any) -> Effects:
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
    lights = _lights_of(lighting)
    kinds: dict[str, int] = {}
    for light in lights:
        kinds[light.kind] = kinds.get(light.kind, 0) + 1
    refl, refr, translucent = [], [], []
    any_lit = False
    for actor in _shown_actors(plotter):
        prop = actor.GetProperty()
        if prop.GetRepresentation() == 1 and not prop.GetRenderLinesAsTubes():
            continue  # plain wireframe: drawn by GL, casts no shadow (points and tubes do)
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
        for i, light in enumerate(lights)
        if any_lit
        and light.shadows
        and not isinstance(light, AmbientLight)
        and bool(np.any(light.matrix[1:] > 0))
    )
    return Effects(kinds, shadow_lights, tuple(refl), tuple(refr), tuple(translucent))
