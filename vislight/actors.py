"""Materials attached to VTK/PyVista actors.

An actor keeps the :class:`~vislight.Material` given by :func:`set_material`
for vislight's own renderers; VTK's property gets what it can express. An
actor without one uses its property as its material, so that
``add_mesh(..., ambient=, diffuse=, specular=, specular_power=)`` keeps working.
"""

from __future__ import annotations

from typing import Any

from .materials import Material

__all__ = ["get_material", "set_material", "clear_material"]

_ATTR = "_vislight_material"


def _check_actor(actor: Any) -> None:
    if not hasattr(actor, "GetProperty") or not hasattr(actor, "GetMapper"):
        raise TypeError(f"actor must be a vtkActor or pyvista.Actor, got {type(actor).__name__}")


def set_material(actor: Any, material: Material) -> Any:
    """Give an actor a vislight material; returns the actor.

    The material is kept on the actor for vislight's renderers, and written
    into its ``vtkProperty`` as far as VTK can express it
    (:meth:`Material.to_property`).

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight import Material, set_material, get_material
    >>> pl = pv.Plotter(off_screen=True)
    >>> actor = set_material(pl.add_mesh(pv.Sphere()), Material.preset("jade"))
    >>> get_material(actor).name
    'jade'
    """
    _check_actor(actor)
    if not isinstance(material, Material):
        raise TypeError(f"material must be a vislight Material, got {material!r}")
    setattr(actor, _ATTR, material)
    material.to_property(actor.GetProperty())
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


def has_material(actor: Any) -> bool:
    """Whether :func:`set_material` gave this actor a material."""
    return isinstance(getattr(actor, _ATTR, None), Material)


def clear_material(actor: Any) -> None:
    """Forget the actor's vislight material (its VTK property stays as it is)."""
    _check_actor(actor)
    if hasattr(actor, _ATTR):
        delattr(actor, _ATTR)
