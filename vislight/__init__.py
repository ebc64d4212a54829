"""vislight: explicit, exact lighting for scientific visualisation on VTK and PyVista.

The lighting model is ``docs/model.md``'s classic local model; :func:`shade` is its
reference implementation, and every renderer is tested against it.

Examples
--------
>>> import vislight as vl
>>> light = vl.PointLight((0, 0, 5), attenuation=(0, 0, 1))
>>> vl.shade([[0, 0, 0]], [[0, 0, 1]], (0, 0, 5), [light], vl.Material()).round(3).tolist()
[[0.04, 0.04, 0.04]]
"""

from __future__ import annotations

import os as _os

# Headless by default: with no display, ask VTK for its EGL window directly
# (Mesa's llvmpipe here) instead of failing on X first. Never needs a window.
if not (_os.environ.get("DISPLAY") or _os.environ.get("WAYLAND_DISPLAY")):
    _os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

# GNU OpenMP (numba's threading layer here) keeps its threads spinning after a parallel
# region by default; on a machine whose cores are shared (and around Embree's own
# threads) the spinning threads take the cores the next pass needs: a 65k-point pass
# measured 14 ms in parallel against 2 ms on one thread, 1.6 ms with passive waiting
# (docs/performance.md). OpenMP reads it when numba first starts it, so it is set here,
# before any of vislight's kernels (light kernel, shadow pass, ray tracer, Embree
# queries) can run; a user's own setting wins.
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from . import batch as batch
from .actors import clear_material, get_interpolation, get_material, set_material
from .batch import render_many
from .conversion import from_pyvista
from .diagnostics import ApproximationWarning, NonFiniteGeometryWarning
from .dispatch import render
from .effects import Effects, effects
from .geometry import face_normals, normal_matrix, transform_normals
from .lighting import INTERPOLATIONS, Lighting
from .lights import AmbientLight, DistantLight, Light, PointLight, SpotLight, resolve_lights
from .materials import PRESETS, Material
from .model import MODELS, Terms, shade, shade_terms
from .renderers.raytrace import raytrace, raytrace_spectral
from .result import RaytraceResult, RenderResult
from .scene import Scene
from .scenefile import SceneFileError, load_scene, save_scene
from .shadows import shadow_mask, visibility
from .spectral import (
    SpectralColor,
    blackbody,
    exact_lights,
    illuminant,
    reflectance,
    shade_exact,
    shade_spectral,
    spectral_bands,
    spectral_products,
    spectrum,
)

__version__ = "0.1.0"

__all__ = [
    "shadow_mask",
    "visibility",
    "INTERPOLATIONS",
    "MODELS",
    "PRESETS",
    "AmbientLight",
    "ApproximationWarning",
    "NonFiniteGeometryWarning",
    "DistantLight",
    "Effects",
    "Light",
    "Lighting",
    "Material",
    "PointLight",
    "RaytraceResult",
    "RenderResult",
    "Scene",
    "SceneFileError",
    "SpectralColor",
    "SpotLight",
    "Terms",
    "blackbody",
    "clear_material",
    "effects",
    "exact_lights",
    "face_normals",
    "from_pyvista",
    "get_interpolation",
    "get_material",
    "illuminant",
    "load_scene",
    "normal_matrix",
    "raytrace",
    "raytrace_spectral",
    "reflectance",
    "render",
    "render_many",
    "resolve_lights",
    "save_scene",
    "set_material",
    "shade",
    "shade_exact",
    "shade_spectral",
    "shade_terms",
    "spectral_bands",
    "spectral_products",
    "spectrum",
    "transform_normals",
]
