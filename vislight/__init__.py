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

import importlib
import os as _os
from typing import TYPE_CHECKING, Any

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

# Every public name, and the module that defines it. They load on first use (PEP 562), so
# `import vislight` imports no renderer, no numba and no Embree: a plot pays for a backend
# only when it uses one (docs/performance.md, start-up).
_PUBLIC: dict[str, str] = {
    "AmbientLight": "vislight.core.lights",
    "ApproximationWarning": "vislight.core.diagnostics",
    "blackbody": "vislight.spectral",
    "clear_material": "vislight.plots.actors",
    "DistantLight": "vislight.core.lights",
    "Effects": "vislight.plots.effects",
    "effects": "vislight.plots.effects",
    "exact_lights": "vislight.spectral",
    "face_normals": "vislight.core.geometry",
    "from_pyvista": "vislight.plots.conversion",
    "get_casts_shadows": "vislight.plots.actors",
    "get_interpolation": "vislight.plots.actors",
    "get_material": "vislight.plots.actors",
    "illuminant": "vislight.spectral",
    "INTERPOLATIONS": "vislight.renderers.lighting",
    "Light": "vislight.core.lights",
    "Lighting": "vislight.renderers.lighting",
    "load_scene": "vislight.apps.scenefile",
    "Material": "vislight.core.materials",
    "MODELS": "vislight.kernel.model",
    "LightingWarning": "vislight.core.diagnostics",
    "NonFiniteGeometryWarning": "vislight.core.diagnostics",
    "normal_matrix": "vislight.core.geometry",
    "PointLight": "vislight.core.lights",
    "PRESETS": "vislight.core.materials",
    "raytrace": "vislight.renderers.raytrace",
    "raytrace_spectral": "vislight.renderers.raytrace",
    "RaytraceResult": "vislight.renderers.result",
    "reflectance": "vislight.spectral",
    "render": "vislight.renderers.dispatch",
    "render_many": "vislight.apps.batch",
    "RenderResult": "vislight.renderers.result",
    "resolve_lights": "vislight.core.lights",
    "save_scene": "vislight.apps.scenefile",
    "Scene": "vislight.plots.scene",
    "SceneFileError": "vislight.apps.scenefile",
    "set_material": "vislight.plots.actors",
    "shade": "vislight.kernel.model",
    "shade_exact": "vislight.spectral",
    "shade_spectral": "vislight.spectral",
    "shade_terms": "vislight.kernel.model",
    "ambient_occlusion": "vislight.shadows.occlusion",
    "shadow_mask": "vislight.shadows.visibility",
    "spectral_bands": "vislight.spectral",
    "spectral_products": "vislight.spectral",
    "SpectralColor": "vislight.spectral",
    "spectrum": "vislight.spectral",
    "SpotLight": "vislight.core.lights",
    "Terms": "vislight.kernel.model",
    "transform_normals": "vislight.core.geometry",
    "visibility": "vislight.shadows.visibility",
}

#: The products reached as attributes: ``vl.batch``, ``vl.teach``, ``vl.lab``, ``vl.study``.
_SUBPACKAGES = {name: f"vislight.apps.{name}" for name in ("batch", "lab", "study", "teach")}


def __getattr__(name: str) -> Any:
    """Load a public name from its module on first use (PEP 562)."""
    if name in _PUBLIC:
        if _PUBLIC[name].startswith("vislight.kernel."):
            # the light kernel's passes compiled at install: rays.aot hands them to the
            # kernel wing (which imports nothing above it) as it is imported, a few ms
            importlib.import_module("vislight.rays.aot")
        value = getattr(importlib.import_module(_PUBLIC[name]), name)
    elif name in _SUBPACKAGES:
        value = importlib.import_module(_SUBPACKAGES[name])
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_PUBLIC) | set(_SUBPACKAGES))


if TYPE_CHECKING:  # the names as static tools see them
    from vislight.apps import batch as batch
    from vislight.apps import lab as lab
    from vislight.apps import study as study
    from vislight.apps import teach as teach
    from vislight.apps.batch import render_many
    from vislight.apps.scenefile import SceneFileError, load_scene, save_scene
    from vislight.core.diagnostics import (
        ApproximationWarning,
        LightingWarning,
        NonFiniteGeometryWarning,
    )
    from vislight.core.geometry import face_normals, normal_matrix, transform_normals
    from vislight.core.lights import (
        AmbientLight,
        DistantLight,
        Light,
        PointLight,
        SpotLight,
        resolve_lights,
    )
    from vislight.core.materials import PRESETS, Material
    from vislight.kernel.model import MODELS, Terms, shade, shade_terms
    from vislight.plots.actors import (
        clear_material,
        get_casts_shadows,
        get_interpolation,
        get_material,
        set_material,
    )
    from vislight.plots.conversion import from_pyvista
    from vislight.plots.effects import Effects, effects
    from vislight.plots.scene import Scene
    from vislight.renderers.dispatch import render
    from vislight.renderers.lighting import INTERPOLATIONS, Lighting
    from vislight.renderers.raytrace import raytrace, raytrace_spectral
    from vislight.renderers.result import RaytraceResult, RenderResult
    from vislight.shadows.occlusion import ambient_occlusion
    from vislight.shadows.visibility import shadow_mask, visibility
    from vislight.spectral import (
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
    "ambient_occlusion",
    "shadow_mask",
    "visibility",
    "INTERPOLATIONS",
    "MODELS",
    "PRESETS",
    "AmbientLight",
    "ApproximationWarning",
    "LightingWarning",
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
    "get_casts_shadows",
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
