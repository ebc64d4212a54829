"""A light inside a closed shadow caster: it lights nothing outside, and nothing said so.

A marker sphere drawn around a point light (a "bulb") casts shadows like any other
surface, so every shadow ray from outside meets it: the light is put out. This module
finds such a caster: a closed triangle mesh (every edge shared by exactly two
triangles) whose generalised winding number at the light's position is not 0
(Jacobson et al. 2013, "Robust inside-outside segmentation using generalized winding
numbers": the sum of the solid angles of the triangles seen from the point, over
``4 pi``; Van Oosterom and Strackee's formula for each solid angle). The winding number of
a closed surface is a whole number, +-1 inside and 0 outside, so ``|w| > 1/2`` decides.

The renderers warn with :class:`vislight.LightingWarning`, naming the actor and the light
(``vl.set_material(actor, casts_shadows=False)`` is the fix). Distant lights are not
points (a caster cannot enclose one); ambient lights and lights with ``shadows=False``
cast no shadow rays.

Examples
--------
>>> import pyvista as pv
>>> from vislight.shadows.enclosure import encloses
>>> bulb = pv.Sphere(radius=0.1, center=(0, 0, 1)).triangulate()
>>> pts, tris = bulb.points, bulb.regular_faces
>>> encloses(pts, tris, (0, 0, 1)), encloses(pts, tris, (0, 0, 2))
(True, False)
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from vislight.core.diagnostics import LightingWarning
from vislight.core.lights import DistantLight, Light

__all__ = [
    "closed",
    "enclosing_casters",
    "enclosure_messages",
    "encloses",
    "warn_enclosed",
    "winding_number",
]

#: Meshes of more triangles than this are not tested (the sum costs about 40 ns a
#: triangle per light; markers have hundreds).
MAX_TRIANGLES = 2_000_000


def closed(triangles: ArrayLike) -> bool:
    """Whether every edge of the triangles is shared by exactly two of them.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight.shadows.enclosure import closed
    >>> sphere, plane = pv.Sphere().triangulate(), pv.Plane().triangulate()
    >>> closed(sphere.regular_faces), closed(plane.regular_faces)
    (True, False)
    """
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    if t.shape[0] < 4:
        return False
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    e.sort(axis=1)
    key = e[:, 0] * (int(t.max()) + 1) + e[:, 1]  # one integer per undirected edge
    _, counts = np.unique(key, return_counts=True)
    return bool((counts == 2).all())


def winding_number(points: ArrayLike, triangles: ArrayLike, q: ArrayLike) -> float:
    """The generalised winding number of the triangles about point ``q``:
    ``sum Omega_t / (4 pi)``, with ``tan(Omega / 2) = a . (b x c) / (|a||b||c| + (a.b)|c|
    + (b.c)|a| + (c.a)|b|)`` for the corners ``a, b, c`` relative to ``q``.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight.shadows.enclosure import winding_number
    >>> s = pv.Sphere().triangulate()
    >>> round(winding_number(s.points, s.regular_faces, (0, 0, 0)), 6)
    1.0
    """
    p = np.asarray(points, dtype=np.float64) - np.asarray(q, dtype=np.float64)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
    la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
    det = np.einsum("ij,ij->i", a, np.cross(b, c))
    den = (
        la * lb * lc
        + np.einsum("ij,ij->i", a, b) * lc
        + np.einsum("ij,ij->i", b, c) * la
        + np.einsum("ij,ij->i", c, a) * lb
    )
    return float(2.0 * np.arctan2(det, den).sum() / (4.0 * np.pi))


def encloses(points: ArrayLike, triangles: ArrayLike, q: ArrayLike) -> bool:
    """Whether the closed surface ``(points, triangles)`` encloses point ``q`` (``False``
    for a surface that is not closed: it encloses nothing)."""
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    p = np.asarray(points, dtype=np.float64)
    qq = np.asarray(q, dtype=np.float64)
    if t.shape[0] == 0:
        return False
    # column by column: numpy's reduction across rows of 3 is several times slower
    lo = np.array([p[:, k].min() for k in range(p.shape[1])])
    hi = np.array([p[:, k].max() for k in range(p.shape[1])])
    if (qq < lo).any() or (qq > hi).any():
        return False  # outside the box: outside the surface (the cheap test first)
    if t.shape[0] > MAX_TRIANGLES or not closed(t):
        return False
    return abs(winding_number(p, t, qq)) > 0.5


def _shadowing(light: Light) -> bool:
    from vislight.shadows.visibility import casts_shadows

    return casts_shadows(light) and not isinstance(light, DistantLight)


def enclosing_casters(
    meshes: Sequence[Any], lights: Sequence[Light], *, only: tuple[type, ...] | None = None
) -> list[tuple[int, int]]:
    """``(mesh index, light index)`` of every shadow-casting mesh (of
    :class:`vislight.plots.scene.SceneMesh`) that encloses a shadow-casting point or spot
    light (``only``: of these light types alone).

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> pl = pv.Plotter(off_screen=True)
    >>> _ = pl.add_mesh(pv.Plane(i_size=4, j_size=4))
    >>> _ = pl.add_mesh(pv.Sphere(radius=0.1, center=(0, 0, 1)))
    >>> enclosing_casters(vl.Scene.from_plotter(pl).meshes, [vl.PointLight((0, 0, 1))])
    [(1, 0)]
    """
    out = []
    for j, light in enumerate(lights):
        if not _shadowing(light) or (only is not None and not isinstance(light, only)):
            continue
        for i, mesh in enumerate(meshes):
            if not getattr(mesh, "casts_shadows", True) or not hasattr(mesh, "triangles"):
                continue
            if encloses(mesh.points, mesh.triangles, light.position):
                out.append((i, j))
    return out


def enclosure_messages(
    meshes: Sequence[Any],
    lights: Sequence[Light],
    *,
    backend: str,
    only: tuple[type, ...] | None = None,
) -> list[str]:
    """One message per closed caster that encloses a shadow-casting light, naming the
    actor and the light (for :class:`vislight.LightingWarning`)."""
    messages = []
    for i, j in enclosing_casters(meshes, lights, only=only):
        name = getattr(meshes[i], "name", "") or f"mesh {i}"
        messages.append(
            f"{name}: a closed shadow caster encloses lights[{j}] "
            f"({type(lights[j]).__name__} at {tuple(float(x) for x in lights[j].position)}): "
            f"with backend {backend!r} the light is put out for everything outside it; "
            "give the actor casts_shadows=False (vl.set_material(actor, casts_shadows=False)) "
            "or the light shadows=False"
        )
    return messages


def warn_enclosed(
    meshes: Sequence[Any], lights: Sequence[Light], *, backend: str, stacklevel: int = 2
) -> list[str]:
    """Warn (:class:`vislight.LightingWarning`) for each closed caster that encloses a
    shadow-casting light (:func:`enclosure_messages`); returns the messages."""
    messages = enclosure_messages(meshes, lights, backend=backend)
    for message in messages:
        warnings.warn(message, LightingWarning, stacklevel=stacklevel + 1)
    return messages
