"""The one registry of backends: each name, what kind of renderer it is, where it lives.

Every way vislight draws a scene is registered here, the numpy reference included:

========== ========= ==================================== =========================
name       kind      entry point                          what it is
========== ========= ==================================== =========================
vtk        plotter   ``vislight.renderers.builtin.apply`` VTK's pipeline, configured
shader     plotter   ``vislight.renderers.shader.apply``  vislight's GLSL in VTK
raytrace   image     ``vislight.renderers.raytrace``      Whitted ray tracing, Embree
reference  colours   ``vislight.renderers.reference``     the reference, drawn unlit
========== ========= ==================================== =========================

A *plotter* backend's ``apply(plotter, lighting)`` lights the plotter and returns a handle
(``update()``, ``remove()``; :class:`~vislight.renderers.handle.PlotterHandle`); an
*image* backend renders a plotter into a :class:`~vislight.renderers.result.RenderResult`; the
*colours* backend returns a mesh carrying the reference's colours. :meth:`Lighting.apply
<vislight.Lighting.apply>`, :func:`vislight.render` and :func:`vislight.apps.teach.render_panel`
all look their backends up here. The registry names modules by their import path and
imports one only when it is used, so it imports nothing of vislight: the
:class:`~vislight.Lighting` below every renderer reaches them without an import circle.

Examples
--------
>>> from vislight.renderers import registry as backends
>>> backends.names()
('vtk', 'shader', 'raytrace', 'reference')
>>> backends.names("plotter")
('vtk', 'shader')
>>> backends.get_backend("vtk").__name__
'vislight.renderers.builtin'
"""

from __future__ import annotations

import dataclasses
import importlib
from types import ModuleType
from typing import Any

__all__ = [
    "BACKENDS",
    "KINDS",
    "PLOTTER_BACKENDS",
    "REGISTRY",
    "Backend",
    "BackendUnavailable",
    "available",
    "backend",
    "get_backend",
    "load",
    "names",
    "source",
]

#: The kinds of backend: lights a plotter, renders an image, colours a mesh.
KINDS = ("plotter", "image", "colors")


class BackendUnavailable(RuntimeError):
    """A backend is registered but cannot be imported in this installation."""


@dataclasses.dataclass(frozen=True)
class Backend:
    """One registered backend.

    Attributes
    ----------
    name : str
    kind : {"plotter", "image", "colors"}
    module : str
        Import path of the module implementing it.
    entry : str
        The function of ``module`` that is the backend (``apply`` for plotter backends).
    description : str
        What it is, in a few words (error messages, labels).
    source : str, optional
        ``"module:function"`` generating the program it runs for a lighting (the GLSL).
    """

    name: str
    kind: str
    module: str
    entry: str
    description: str
    source: str | None = None


#: Name -> :class:`Backend`, in the order they are offered.
REGISTRY: dict[str, Backend] = {
    b.name: b
    for b in (
        Backend(
            "vtk", "plotter", "vislight.renderers.builtin", "apply", "VTK's built-in pipeline"
        ),
        Backend(
            "shader",
            "plotter",
            "vislight.renderers.shader",
            "apply",
            "vislight.renderers.shader (the GLSL backend)",
            source="vislight.renderers.glsl:glsl",
        ),
        Backend(
            "raytrace",
            "image",
            "vislight.renderers.raytrace",
            "raytrace",
            "vislight.renderers.raytrace (the ray tracer)",
        ),
        Backend(
            "reference",
            "colors",
            "vislight.renderers.reference",
            "colored_mesh",
            "the numpy reference at vertices or faces, drawn unlit",
        ),
    )
}

#: Plotter backend name -> module implementing it (``apply(plotter, lighting)``).
BACKENDS = {b.name: b.module for b in REGISTRY.values() if b.kind == "plotter"}

#: The plotter backends, in the order they are offered.
PLOTTER_BACKENDS = tuple(BACKENDS)


def names(*kinds: str) -> tuple[str, ...]:
    """The registered backend names, of the given kinds (all by default), in order."""
    bad = [k for k in kinds if k not in KINDS]
    if bad:
        raise ValueError(f"kind must be one of {KINDS}, got {bad[0]!r}")
    return tuple(b.name for b in REGISTRY.values() if not kinds or b.kind in kinds)


def backend(name: str, *kinds: str) -> Backend:
    """The registered backend ``name`` (of one of ``kinds``, when given).

    Raises
    ------
    ValueError
        ``name`` is not registered (among ``kinds``); the message lists those that are.
    """
    allowed = names(*kinds)
    if not isinstance(name, str) or name not in allowed:
        raise ValueError(f"backend must be one of {allowed}, got {name!r}")
    return REGISTRY[name]


def _import(b: Backend) -> ModuleType:
    try:
        return importlib.import_module(b.module)
    except Exception as exc:  # any import failure means: not usable here
        raise BackendUnavailable(
            f"backend {b.name!r} needs {b.description}, which is not available in this "
            f"installation ({type(exc).__name__}: {exc})"
        ) from exc


def load(name: str, *kinds: str) -> Any:
    """The function that is backend ``name`` (``apply``, ``raytrace``, ...), imported.

    Raises
    ------
    ValueError
        ``name`` is not registered.
    BackendUnavailable
        Its module cannot be imported here (the message names it and why).
    """
    b = backend(name, *kinds)
    return getattr(_import(b), b.entry)


def available(name: str) -> bool:
    """Whether backend ``name`` can be imported in this installation.

    Examples
    --------
    >>> from vislight.renderers import registry as backends
    >>> backends.available("reference")
    True
    """
    try:
        load(name)
    except BackendUnavailable:
        return False
    return True


def get_backend(name: str) -> ModuleType:
    """Import the module of a plotter backend by name (its ``apply`` lights a plotter).

    Raises
    ------
    ValueError
        ``name`` is not a plotter backend (the message lists them).
    """
    return importlib.import_module(backend(name, "plotter").module)


def source(lighting: Any, name: str = "shader", **kwargs: Any) -> str:
    """The program backend ``name`` generates for ``lighting`` (the GLSL of ``"shader"``).

    Keyword arguments go to the generator (``material=``, ``general=`` for the GLSL).

    Examples
    --------
    >>> import vislight as vl
    >>> from vislight.renderers.registry import source
    >>> "f_spot" in source(vl.Lighting([vl.PointLight()]))
    False
    """
    generating = tuple(n for n, b in REGISTRY.items() if b.source)
    if not isinstance(name, str) or name not in generating:
        raise ValueError(f"backend must be one of {generating}, got {name!r}")
    module, function = str(REGISTRY[name].source).split(":")
    return getattr(importlib.import_module(module), function)(lighting, **kwargs)
