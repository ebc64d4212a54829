"""The renderers, one module each, side by side (see docs/architecture.md).

Each plotter backend module exposes ``apply(plotter, lighting) -> handle``;
the handle has ``update()`` (re-read the lighting) and ``remove()`` (restore
VTK's own state).
"""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["BACKENDS", "get_backend"]

#: Backend name -> module implementing it.
BACKENDS = {
    "vtk": "vislight.renderers.builtin",
    "shader": "vislight.renderers.shader",
}


def get_backend(name: str) -> ModuleType:
    """Import the module of a plotter backend by name."""
    if not isinstance(name, str) or name not in BACKENDS:
        raise ValueError(f"backend must be one of {tuple(BACKENDS)}, got {name!r}")
    return importlib.import_module(BACKENDS[name])
