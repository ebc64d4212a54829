"""Which backends the teaching figures can use: the registry's, and ``"auto"``.

The backends are those of the one registry (:mod:`vislight.renderers.registry`): ``"vtk"``,
``"shader"``, ``"raytrace"`` and ``"reference"``. A missing one raises
:class:`~vislight.renderers.registry.BackendUnavailable`, never a silent substitute.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from vislight.renderers import registry
from vislight.renderers.registry import BACKENDS, BackendUnavailable

__all__ = [
    "BACKENDS",
    "BackendUnavailable",
    "available",
    "load",
    "resolve_backend",
]


def available(backend: str) -> bool:
    """Whether ``backend`` can be used in this installation.

    Examples
    --------
    >>> from vislight.apps import teach
    >>> teach.available("vtk"), teach.available("reference")
    (True, True)
    """
    _check_backend(backend)
    return backend == "auto" or registry.available(backend)


def resolve_backend(backend: str) -> str:
    """``"auto"`` -> the registry's rule for a panel (no global effect: ``"shader"``
    when installed, else ``"vtk"``; :func:`vislight.renderers.registry.auto`); others
    unchanged.

    Examples
    --------
    >>> from vislight.apps import teach
    >>> teach.resolve_backend("vtk")
    'vtk'
    """
    _check_backend(backend)
    if backend == "auto":
        return registry.auto()[0]
    return backend


def _check_backend(backend: str) -> None:
    if not isinstance(backend, str) or backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")


def load(backend: str) -> Callable[..., Any]:
    """The registered function behind ``backend``; a clear error when it is missing.

    Raises
    ------
    BackendUnavailable
        The backend cannot be imported here: the demo stops rather than fake its
        images with another renderer.
    """
    _check_backend(backend)
    try:
        return registry.load(resolve_backend(backend))
    except BackendUnavailable as exc:
        raise BackendUnavailable(
            f"{exc}. This demo does not fake its images with another renderer."
        ) from exc
