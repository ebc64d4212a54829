"""The renderers, one module each, side by side (see docs/architecture.md).

Each plotter backend module exposes ``apply(plotter, lighting) -> handle``;
the handle has ``update()`` (re-read the lighting) and ``remove()`` (restore
VTK's own state). The registry of backends is :mod:`vislight.renderers.registry`.
"""

from __future__ import annotations

from vislight.renderers.registry import BACKENDS, REGISTRY, Backend

__all__ = ["BACKENDS", "REGISTRY", "Backend"]
