"""Materials and shading attached to VTK/PyVista actors.

An actor keeps the :class:`~vislight.Material` given by :func:`set_material`
for vislight's own renderers; VTK's property gets what it can express. An
actor without one uses its property as its material, so that
``add_mesh(..., ambient=, diffuse=, specular=, specular_power=)`` keeps working.

Each actor also keeps its own interpolation (:func:`get_interpolation`): the one its
VTK property was given (PyVista's flat default, ``smooth_shading=True`` for Phong),
or one set with ``set_material(..., interpolation=)``; ``Lighting(interpolation=...)``
overrides it for every actor. :func:`actor_departures` names what an actor asks for
that vislight's model does not draw (PBR, back-face properties, ...).

An actor casts shadows unless ``set_material(actor, casts_shadows=False)`` says otherwise
(:func:`get_casts_shadows`): it is then still drawn and still receives shadows, but
shadow rays pass through it, as renderers let an object be invisible to shadow rays; a
marker drawn around a light then does not put the light out (docs/model.md, "Shadows").
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vislight.core.diagnostics import actor_label, plain
from vislight.core.materials import Material

__all__ = [
    "actor_departures",
    "actor_name",
    "clear_material",
    "get_casts_shadows",
    "get_interpolation",
    "get_material",
    "set_material",
]

_ATTR = "_vislight_material"
_INTERP_ATTR = "_vislight_interpolation"
_CASTS_ATTR = "_vislight_casts_shadows"

#: VTK's vtkProperty interpolation codes -> the names of docs/model.md, "Interpolation"
#: (PBR is drawn as Phong).
VTK_INTERPOLATION = {0: "flat", 1: "gouraud", 2: "phong", 3: "phong"}
_VTK_PBR = 3


def _check_interpolation(value: Any) -> str:
    names = ("flat", "gouraud", "phong")
    if not isinstance(value, str) or value.lower() not in names:
        raise ValueError(f"interpolation must be one of {names} or None, got {value!r}")
    return value.lower()


def _check_actor(actor: Any) -> None:
    if not hasattr(actor, "GetProperty") or not hasattr(actor, "GetMapper"):
        raise TypeError(f"actor must be a vtkActor or pyvista.Actor, got {type(actor).__name__}")


def set_material(
    actor: Any,
    material: Material | None = None,
    *,
    interpolation: str | None = None,
    casts_shadows: bool | None = None,
) -> Any:
    """Give an actor a vislight material, its own interpolation and/or whether it casts
    shadows; returns the actor.

    The material is kept on the actor for vislight's renderers, and written
    into its ``vtkProperty`` as far as VTK can express it
    (:meth:`Material.to_property`). ``interpolation`` (``"flat"``,
    ``"gouraud"``, ``"phong"``) is this actor's shading under a
    ``Lighting(interpolation=None)`` (the default); it is also written into the
    property (VTK draws Gouraud as Phong). ``casts_shadows=False``: the actor is drawn
    and receives shadows, but hides no light from anything (every backend: the shader's
    and the ray tracer's shadow rays pass through it, VTK's shadow map leaves it out;
    docs/model.md, "Shadows"); ``True`` (every actor's default) undoes that.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight import Material, set_material, get_material
    >>> pl = pv.Plotter(off_screen=True)
    >>> actor = set_material(pl.add_mesh(pv.Sphere()), Material.preset("jade"))
    >>> get_material(actor).name
    'jade'
    >>> set_material(actor, interpolation="flat").GetProperty().GetInterpolation()
    0
    >>> get_casts_shadows(set_material(actor, casts_shadows=False))
    False
    """
    _check_actor(actor)
    if material is None and interpolation is None and casts_shadows is None:
        raise TypeError("set_material needs a material, an interpolation or casts_shadows")
    if material is not None and not isinstance(material, Material):
        raise TypeError(f"material must be a vislight Material, got {material!r}")
    if casts_shadows is not None and not isinstance(casts_shadows, (bool, np.bool_)):
        raise TypeError(f"casts_shadows must be True or False, got {casts_shadows!r}")
    interp = None if interpolation is None else _check_interpolation(interpolation)
    if casts_shadows is not None:
        setattr(actor, _CASTS_ATTR, bool(casts_shadows))
    if material is not None:
        setattr(actor, _ATTR, material)
        material.to_property(actor.GetProperty())
    if interp is not None:
        setattr(actor, _INTERP_ATTR, interp)
        actor.GetProperty().SetInterpolation({"flat": 0, "gouraud": 1, "phong": 2}[interp])
    return actor


def get_material(actor: Any) -> Material:
    """The material vislight uses for an actor: its own, or one read from its property.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight import get_material
    >>> pl = pv.Plotter(off_screen=True)
    >>> get_material(pl.add_mesh(pv.Sphere(), specular_power=12.0)).shininess
    12.0
    """
    _check_actor(actor)
    material = getattr(actor, _ATTR, None)
    if isinstance(material, Material):
        return material
    return Material.from_property(actor.GetProperty())


def get_casts_shadows(actor: Any) -> bool:
    """Whether ``actor`` hides lights from what lies behind it (:func:`set_material`'s
    ``casts_shadows``; ``True`` unless set otherwise).

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight import get_casts_shadows, set_material
    >>> pl = pv.Plotter(off_screen=True)
    >>> marker = pl.add_mesh(pv.Sphere(radius=0.1), lighting=False)
    >>> get_casts_shadows(marker), get_casts_shadows(set_material(marker, casts_shadows=False))
    (True, False)
    """
    return bool(getattr(actor, _CASTS_ATTR, True))


def has_material(actor: Any) -> bool:
    """Whether :func:`set_material` gave this actor a material."""
    return isinstance(getattr(actor, _ATTR, None), Material)


def clear_material(actor: Any) -> None:
    """Forget the actor's vislight material, interpolation and ``casts_shadows`` (its VTK
    property stays)."""
    _check_actor(actor)
    for attr in (_ATTR, _INTERP_ATTR, _CASTS_ATTR):
        if hasattr(actor, attr):
            delattr(actor, attr)


def get_interpolation(
    actor: Any, override: str | None = None, *, vtk_interpolation: int | None = None
) -> str:
    """The interpolation vislight draws ``actor`` with: ``"flat"``, ``"gouraud"`` or ``"phong"``.

    ``override`` (a ``Lighting``'s ``interpolation``) wins when given; then the one
    :func:`set_material` gave the actor; then its VTK property's (or
    ``vtk_interpolation``, the property's value before a backend changed it): flat 0,
    Gouraud 1, Phong 2, and PBR 3 drawn as Phong.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight import get_interpolation
    >>> pl = pv.Plotter(off_screen=True)
    >>> get_interpolation(pl.add_mesh(pv.Cube())), get_interpolation(
    ...     pl.add_mesh(pv.Sphere(), smooth_shading=True))
    ('flat', 'phong')
    """
    if override is not None:
        return _check_interpolation(override)
    own = getattr(actor, _INTERP_ATTR, None)
    if isinstance(own, str):
        return own
    if vtk_interpolation is None:
        prop = actor.GetProperty()
        vtk_interpolation = 2 if prop is None else prop.GetInterpolation()
    return VTK_INTERPOLATION.get(int(vtk_interpolation), "phong")


def actor_departures(
    actor: Any,
    index: int,
    *,
    backend: str,
    renderer: Any = None,
    edges: bool = True,
    prop: Any = None,
) -> list[str]:
    """What ``actor`` asks for that ``backend`` draws differently, one message each.

    Each message names the actor (:func:`vislight.core.diagnostics.actor_label`) and the
    property: physically based rendering (metallic, roughness, anisotropy, the
    environment) drawn as Phong, a back-face property that is not used, and, with
    ``edges=True``, edge visibility that is lost (``edges=False`` for a backend that
    keeps VTK's edges). ``prop`` is the property to read (the actor's by default; a
    backend that changed it passes the copy it saved).

    Examples
    --------
    >>> import pyvista as pv
    >>> pl = pv.Plotter(off_screen=True)
    >>> actor = pl.add_mesh(pv.Sphere(), pbr=True, metallic=0.8, roughness=0.2)
    >>> actor_departures(actor, 0, backend="shader")[0].split(":")[0]
    'actor 0'
    """
    prop = actor.GetProperty() if prop is None else prop
    label = actor_label(actor, index)
    out = []
    if prop.GetInterpolation() == _VTK_PBR:
        lost = [f"metallic {plain(prop.GetMetallic())}", f"roughness {plain(prop.GetRoughness())}"]
        if prop.GetAnisotropy() > 0:
            lost.append(f"anisotropy {plain(prop.GetAnisotropy())}")
        if renderer is not None and renderer.GetUseImageBasedLighting():
            lost.append("the environment (image-based lighting)")
        out.append(
            f"{label}: physically based rendering (pbr=True) is drawn with docs/model.md's Phong "
            f"model by backend {backend!r}: {', '.join(lost)} are lost "
            f"(the colour, ambient/diffuse/specular coefficients are kept)"
        )
    backface = getattr(actor, "GetBackfaceProperty", None) and actor.GetBackfaceProperty()
    if backface is not None and backend != "vtk":  # VTK draws its own back-face property
        out.append(
            f"{label}: its back-face property is not used by backend {backend!r}: back faces "
            "get the front material (two-sided lighting decides their normal)"
        )
    if edges and prop.GetEdgeVisibility() and prop.GetRepresentation() == 2:
        out.append(f"{label}: edge visibility (show_edges=True) is lost with backend {backend!r}")
    return out


def actor_name(actor: Any) -> str:
    """The name messages use for an actor: PyVista's ``name``, else type and id.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight.plots.actors import actor_name
    >>> actor_name(pv.Plotter(off_screen=True).add_mesh(pv.Sphere(), name="ball"))
    'ball'
    """
    name = getattr(actor, "name", None)
    if isinstance(name, str) and name:
        return name
    return f"{type(actor).__name__}@{id(actor):x}"
