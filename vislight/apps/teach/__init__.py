"""Teaching helpers: every formula visible, side by side, with its vectors drawn.

Not imported by ``import vislight`` (it pulls in matplotlib); use
``from vislight import teach``. Everything here works off-screen, in a
notebook (the figures are :class:`matplotlib.figure.Figure` objects, which
Jupyter shows inline) and in scripts (``fig.savefig("out.png")``).

- :func:`render_panel` renders one panel (a mesh, or several with their materials,
  under one :class:`~vislight.Lighting`) with a chosen backend and returns the
  image; :func:`compare` renders several variants with one camera and lays
  them side by side with titles and formulas.
- :func:`point_vectors` gives ``n, l, v, r, h`` and every dot product of
  docs/model.md at one surface point; :func:`term_bars` draws each term of the sum
  (ambient, diffuse, specular, per light) as a stacked bar, computed with
  :func:`vislight.shade_terms`.
- :func:`add_vectors` draws vectors as arrows in a PyVista plotter and
  :func:`add_formula` puts a formula on it.

Backends of :func:`render_panel` (the registry's, :mod:`vislight.renderers.registry`):
``"vtk"`` (VTK's built-in pipeline), ``"shader"`` (vislight's GLSL, docs/model.md per
pixel), ``"raytrace"`` (vislight's ray tracer) and ``"reference"``:
:func:`vislight.shade` evaluated at the vertices (``"gouraud"``: the colours interpolated
across each face, which *is* exact Gouraud shading of the reference) or at the face
centres (``"flat"``), drawn unlit (:mod:`vislight.renderers.reference`). ``"auto"``
picks ``"shader"`` when it is installed, else ``"vtk"``. The reference's colours are
stored as 8-bit RGB, so they are clamped to [0, 1] *before* interpolation: it is exact
Gouraud where no vertex colour exceeds 1 (a shader interpolates unclamped values and
clamps per pixel).

The package follows the figures' parts: :mod:`~vislight.apps.teach.backends`,
:mod:`~vislight.apps.teach.scenes`, :mod:`~vislight.apps.teach.panel` (one panel),
:mod:`~vislight.apps.teach.side_by_side`, :mod:`~vislight.apps.teach.vectors` (one point),
:mod:`~vislight.apps.teach.drawing` (in a plotter) and :mod:`~vislight.apps.teach.scripts` (the
example scripts' command line).
"""

from __future__ import annotations

from vislight.apps.teach.backends import BACKENDS, BackendUnavailable, available, resolve_backend
from vislight.apps.teach.drawing import add_formula, add_vectors
from vislight.apps.teach.panel import render_panel, snapshot
from vislight.apps.teach.scenes import default_camera
from vislight.apps.teach.scripts import (
    backend_label,
    example_parser,
    finish,
    has_display,
    parse_args,
    run_example,
)
from vislight.apps.teach.side_by_side import Variant, compare, panel_figure
from vislight.apps.teach.vectors import (
    TERM_COLORS,
    VECTOR_COLORS,
    PointVectors,
    point_vectors,
    term_bars,
)

__all__ = [
    "BACKENDS",
    "TERM_COLORS",
    "VECTOR_COLORS",
    "BackendUnavailable",
    "PointVectors",
    "Variant",
    "add_formula",
    "add_vectors",
    "available",
    "backend_label",
    "compare",
    "default_camera",
    "example_parser",
    "finish",
    "has_display",
    "panel_figure",
    "parse_args",
    "point_vectors",
    "render_panel",
    "resolve_backend",
    "run_example",
    "snapshot",
    "term_bars",
]
