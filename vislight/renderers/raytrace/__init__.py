"""The ray tracer: Whitted-style ray tracing of a PyVista plotter's scene, with Embree.

The tracer is made of parts, each one concept:

- :mod:`~vislight.renderers.raytrace.frontend`: :func:`raytrace`, plotter to image (the
  scene read, the GL layers composited, what is not traced named);
- :mod:`~vislight.renderers.raytrace.preparation`: the set-up a tracer keeps between
  frames (Embree's BVH, lights, shading rows);
- :mod:`~vislight.renderers.raytrace.integrator`: :class:`Tracer`, which only composes the
  parts below: camera rays and nearest hits (:mod:`~vislight.renderers.raytrace.camera`),
  then per depth local shading, shadow rays and
  secondary rays;
- :mod:`~vislight.renderers.raytrace.surface` (hit data, the local model through the light
  kernel), :mod:`~vislight.renderers.raytrace.shadow` (shadow rays),
  :mod:`~vislight.renderers.raytrace.secondary` (mirror, Snell, transparency),
  :mod:`~vislight.renderers.raytrace.frame` (the one-pass frame);
- :mod:`~vislight.renderers.raytrace._kernels`: the compiled passes;
  :mod:`~vislight.renderers.raytrace.options` and :mod:`~vislight.renderers.raytrace.counts`:
  switches and counters;
- :mod:`~vislight.rays.embree`: the Embree adapter (:class:`Geometry`: the
  scene's meshes merged into one Embree geometry);
- :mod:`~vislight.rays.optics`: Schlick's Fresnel factor, ray origins off
  the surface;
- :mod:`~vislight.rays.threads`: how many worker threads, where each pixel
  sample lies;
- :mod:`~vislight.renderers.raytrace.spectral`: :func:`raytrace_spectral`, one grey trace
  per wavelength band.

The image comes back as the :class:`~vislight.renderers.result.RenderResult` every renderer
returns.

Examples
--------
>>> import pyvista as pv
>>> import vislight as vl
>>> from vislight.renderers.raytrace import raytrace
>>> pl = pv.Plotter(off_screen=True, window_size=(20, 15))
>>> _ = pl.add_mesh(pv.Sphere())
>>> raytrace(pl, [vl.PointLight((0, 0, 5))], max_depth=0).backend
'raytrace'
"""

from __future__ import annotations

from vislight.rays.embree import Geometry
from vislight.rays.optics import offset_origins, schlick
from vislight.rays.threads import default_threads, sample_offsets
from vislight.renderers.raytrace.counts import KINDS
from vislight.renderers.raytrace.frontend import raytrace
from vislight.renderers.raytrace.integrator import Tracer
from vislight.renderers.raytrace.spectral import raytrace_spectral
from vislight.renderers.raytrace.surface import specular_per_view
from vislight.renderers.result import RaytraceResult, RenderResult

__all__ = [
    "KINDS",
    "Geometry",
    "RaytraceResult",
    "RenderResult",
    "Tracer",
    "default_threads",
    "offset_origins",
    "raytrace",
    "raytrace_spectral",
    "sample_offsets",
    "schlick",
    "specular_per_view",
]
