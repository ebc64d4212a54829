"""Warnings vislight gives when a backend cannot follow docs/model.md exactly; their wording."""

from __future__ import annotations

import numbers
import warnings
from typing import Any

import numpy as np

__all__ = [
    "ApproximationWarning",
    "LightingWarning",
    "NonFiniteGeometryWarning",
    "WarnOnce",
    "actor_label",
    "plain",
]


class ApproximationWarning(UserWarning):
    """A backend renders an approximation of what the scene asks for.

    Raised, for example, when VTK's built-in pipeline is asked for Blinn-Phong
    (it has none) or for a light whose specular row differs from its diffuse
    row (VTK uses the diffuse colour for both). Never silent: turn it into an
    error with ``warnings.simplefilter("error", ApproximationWarning)``.
    """


class LightingWarning(ApproximationWarning):
    """The scene's lighting defeats itself: a closed shadow caster encloses a light that
    casts shadows, so the light reaches nothing outside it
    (:mod:`vislight.shadows.enclosure`). Names the actor and the light; the fix is
    ``vl.set_material(actor, casts_shadows=False)`` (a marker drawn around its light).
    """


def plain(value: Any) -> str:
    """A number, or a sequence or array of them, written plainly for a message.

    NumPy scalars print as Python numbers (``1.0``, not ``np.float64(1.0)``),
    sequences as tuples; anything else as its ``repr``.

    Examples
    --------
    >>> import numpy as np
    >>> plain((np.float64(1.0), np.float32(0.5), 2))
    '(1, 0.5, 2)'
    >>> plain(np.array([0.25, 1.0]))
    '(0.25, 1)'
    """
    if isinstance(value, bool | np.bool_):
        return repr(bool(value))
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return f"{float(value):.6g}"
    if isinstance(value, np.ndarray):
        value = value.tolist() if value.ndim else value.item()
        if not isinstance(value, list):
            return plain(value)
    if isinstance(value, list | tuple):
        inner = ", ".join(plain(v) for v in value)
        return f"({inner},)" if len(value) == 1 else f"({inner})"
    return repr(value)


def actor_label(actor: Any, index: int) -> str:
    """How a warning names an actor: ``actor 'name'`` when it has a name, else its index.

    Examples
    --------
    >>> class A: ...
    >>> actor_label(A(), 2)
    'actor 2'
    """
    name = getattr(actor, "name", None)
    if isinstance(name, str) and name and "(Addr=" not in name:
        return f"actor {index} {name!r}"
    return f"actor {index}"


class WarnOnce:
    """Give each :class:`ApproximationWarning` message once (per owner, e.g. a backend handle).

    Examples
    --------
    >>> import warnings
    >>> once = WarnOnce()
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     once("actor 0: metallic is lost")
    ...     once("actor 0: metallic is lost")
    >>> len(caught)
    1
    """

    def __init__(self) -> None:
        self._given: set[str] = set()

    def __call__(
        self, message: str, *, stacklevel: int = 3, category: type[Warning] | None = None
    ) -> None:
        if message in self._given:
            return
        self._given.add(message)
        warnings.warn(message, category or ApproximationWarning, stacklevel=stacklevel)


class NonFiniteGeometryWarning(UserWarning):
    """A mesh has points with NaN or Inf: they and their cells are not drawn.

    The message names the actor and the counts (:mod:`vislight.plots.nonfinite`; the same
    rule in every backend, docs/reliability.md). Make it an error with
    ``warnings.simplefilter("error", NonFiniteGeometryWarning)``.
    """
