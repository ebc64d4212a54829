"""The one registry of backends: a name, and the module that implements it.

A plotter backend module exposes ``apply(plotter, lighting) -> handle``; the handle has
``update()`` (re-read the lighting) and ``remove()`` (restore VTK's own state). The
registry names modules by their import path and imports them only when asked, so it
imports nothing of vislight itself: :class:`~vislight.Lighting` (below every renderer)
looks its backends up here without an import circle.

Examples
--------
>>> from vislight.backends import PLOTTER_BACKENDS, get_backend
>>> PLOTTER_BACKENDS
('vtk', 'shader')
>>> get_backend("vtk").__name__
'vislight.renderers.builtin'
"""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import Any

__all__ = ["BACKENDS", "PLOTTER_BACKENDS", "SOURCES", "get_backend", "source"]

#: Plotter backend name -> module implementing it (``apply(plotter, lighting)``).
BACKENDS = {
    "vtk": "vislight.renderers.builtin",
    "shader": "vislight.renderers.shader",
}

#: The plotter backends, in the order they are offered.
PLOTTER_BACKENDS = tuple(BACKENDS)

#: Backend name -> ``"module:function"`` giving the program it generates for a lighting.
SOURCES = {"shader": "vislight.renderers.glsl:glsl"}


def get_backend(name: str) -> ModuleType:
    """Import the module of a plotter backend by name.

    Raises
    ------
    ValueError
        ``name`` is not a registered backend (the message lists them).
    """
    if not isinstance(name, str) or name not in BACKENDS:
        raise ValueError(f"backend must be one of {tuple(BACKENDS)}, got {name!r}")
    return importlib.import_module(BACKENDS[name])


def source(lighting: Any, backend: str = "shader", **kwargs: Any) -> str:
    """The program ``backend`` generates for ``lighting`` (the GLSL of ``"shader"``).

    Keyword arguments go to the generator (``material=``, ``general=`` for the GLSL).

    Examples
    --------
    >>> import vislight as vl
    >>> from vislight.backends import source
    >>> "f_spot" in source(vl.Lighting([vl.PointLight()]))
    False
    """
    if not isinstance(backend, str) or backend not in SOURCES:
        raise ValueError(f"backend must be one of {tuple(SOURCES)}, got {backend!r}")
    module, function = SOURCES[backend].split(":")
    return getattr(importlib.import_module(module), function)(lighting, **kwargs)
