"""The ray tracer: Whitted-style ray tracing of a PyVista plotter's scene, with Embree.

- :mod:`~vislight.renderers.raytrace.tracer`: :func:`raytrace` and :class:`Tracer`
  (wavefronts of rays, local shading, shadows, reflection and refraction);
- :mod:`~vislight.renderers.raytrace.embree`: the Embree adapter (:class:`Geometry`: the
  scene's meshes merged into one Embree geometry);
- :mod:`~vislight.renderers.raytrace.optics`: Schlick's Fresnel factor, ray origins off
  the surface;
- :mod:`~vislight.renderers.raytrace.threads`: how many worker threads, where each pixel
  sample lies;
- :mod:`~vislight.renderers.raytrace.spectral`: :func:`raytrace_spectral`, one grey trace
  per wavelength band.

The image comes back as the :class:`~vislight.result.RenderResult` every renderer returns.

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

from ...result import RaytraceResult, RenderResult
from .embree import Geometry
from .optics import offset_origins, schlick
from .spectral import raytrace_spectral
from .threads import default_threads, sample_offsets
from .tracer import KINDS, Tracer, raytrace, specular_per_view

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
