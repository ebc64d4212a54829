"""The ray tracer: Whitted-style ray tracing of a PyVista plotter's scene, with Embree.

- :mod:`~vislight.renderers.raytrace.tracer`: :func:`raytrace` and :class:`Tracer`
  (wavefronts of rays, local shading, shadows, reflection and refraction);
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
from vislight.renderers.raytrace.spectral import raytrace_spectral
from vislight.renderers.raytrace.tracer import KINDS, Tracer, raytrace, specular_per_view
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
