"""Warnings vislight gives when a backend cannot follow MODEL.md exactly."""

from __future__ import annotations

__all__ = ["ApproximationWarning"]


class ApproximationWarning(UserWarning):
    """A backend renders an approximation of what the scene asks for.

    Raised, for example, when VTK's built-in pipeline is asked for Blinn-Phong
    (it has none) or for a light whose specular row differs from its diffuse
    row (VTK uses the diffuse colour for both). Never silent: turn it into an
    error with ``warnings.simplefilter("error", ApproximationWarning)``.
    """
