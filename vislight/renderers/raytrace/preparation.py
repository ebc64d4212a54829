"""The tracer's set-up: a scene prepared once (Embree's BVH, lights, materials, shading
rows), which every frame of a :class:`~vislight.renderers.raytrace.integrator.Tracer` reuses."""

from __future__ import annotations

import threading
import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vislight.core.lights import Light, resolve_lights
from vislight.core.materials import Material
from vislight.core.validate import as_bool
from vislight.plots.scene import Scene
from vislight.rays.embree import shared_geometry
from vislight.renderers.lighting import Lighting
from vislight.renderers.registry import check_scene_extent
from vislight.spectral.products import effective_lights


class Prepared:
    """The scene, lights and materials read, and Embree's BVH built, once per tracer."""

    def __init__(
        self,
        scene: Scene,
        lighting: Lighting,
        *,
        max_depth: int = 3,
        shadows: bool = True,
        min_weight: float = 1e-3,
        spectral: bool = True,
    ) -> None:
        if not isinstance(scene, Scene):
            raise TypeError(f"scene must be a vislight Scene, got {type(scene).__name__}")
        if not isinstance(lighting, Lighting):
            raise TypeError(f"lighting must be a vislight Lighting, got {lighting!r}")
        self.max_depth = _check_int(max_depth, "max_depth", 0)
        shadows = as_bool(shadows, "shadows")
        if not (isinstance(min_weight, int | float) and 0.0 <= float(min_weight) < 1.0):
            raise ValueError(f"min_weight must be in [0, 1), got {min_weight!r}")
        self.min_weight = float(min_weight)
        spectral = as_bool(spectral, "spectral")
        meshes = [m for m in scene.meshes if m.opacity > 0.0]
        if not meshes and not any(p.opacity > 0 for p in scene.points + scene.tubes):
            raise ValueError("scene is empty: every mesh has opacity 0")
        for m in meshes:
            _check_material(m.material, m.name)
        self.scene = scene
        self.lighting = lighting
        # camera-frame lights placed at the camera traced (docs/model.md, "Lights in the
        # camera's frame")
        self.lights = resolve_lights(lighting.lights, scene.camera)
        self.shadow_lights = tuple(
            i
            for i, light in enumerate(self.lights)
            if shadows
            and light.shadows
            and light.kind != "ambient"
            and bool(np.any(light.matrix[1:] > 0))
        )
        # Per mesh, the light rows and material its local shading uses (issue 6): the
        # spectral products where a spectrum is given, computed once per material.
        self.shading: list[tuple[tuple[Light, ...], Material, bool]] = []
        cache: dict[int, tuple[tuple[Light, ...], Material, bool]] = {}
        points = [p for p in scene.points if p.opacity > 0.0 and p.n_points]
        tubes = [t for t in scene.tubes if t.opacity > 0.0 and t.n_segments]
        for m in points + tubes:
            _check_material(m.material, m.name)
        spheres = [p for p in points if p.spheres]
        discs = [p for p in points if not p.spheres]
        objects = meshes + spheres + discs + tubes  # the order of Geometry.meshes
        for m in objects:
            scalar = any(
                getattr(m, k, None) is not None
                for k in ("point_colors", "cell_colors", "point_scalars", "colors")
            )
            if not spectral:
                self.shading.append((self.lights, m.material, False))
                continue
            key = (id(m.material), scalar)  # spectra are not part of Material equality
            if key not in cache:
                cache[key] = effective_lights(self.lights, m.material, scalar_colors=scalar)
            self.shading.append(cache[key])
        self.shadow_set = frozenset(self.shadow_lights)
        if self.shadow_lights:  # a closed caster around a light puts it out: say so
            from vislight.shadows.enclosure import warn_enclosed

            warn_enclosed(meshes, self.lights, backend="raytrace", stacklevel=4)
        t0 = time.perf_counter()
        self.geometry = shared_geometry(  # a batch worker's cache, else built
            meshes,
            spheres + discs,
            tubes,
            disc_normals=[_facing(scene.camera, p) for p in spheres + discs],
        )
        self.build_seconds = time.perf_counter() - t0
        check_scene_extent(self.geometry.diagonal)  # Embree traces in float32
        self._lut_lock = threading.Lock()
        #: Light kernel threads: its own (None) when the tracer runs on one thread, the
        #: calling thread (False) when the tracer's worker threads share the cores.
        self._parallel: bool | None = None


def _facing(camera: Any, points: Any) -> NDArray:
    """Unit normals of camera-facing discs: towards the eye (the view direction reversed
    for a parallel camera)."""
    if camera.parallel_projection:
        return np.tile(-camera.direction, (points.n_points, 1))
    v = camera.position[None, :] - points.centers
    n = np.sqrt(np.einsum("ij,ij->i", v, v))[:, None]
    return np.divide(v, n, out=np.tile(-camera.direction, (points.n_points, 1)), where=n > 0)


def _check_int(value: Any, field: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise TypeError(f"{field} must be an integer, got {value!r}")
    if value < minimum:
        raise ValueError(f"{field} must be >= {minimum}, got {value!r}")
    return int(value)


def _check_material(material: Material, name: str) -> None:
    """Materials validate themselves; re-check what the tracer relies on."""
    if material.ior <= 0:
        raise ValueError(f"{name}: Material.ior must be > 0, got {material.ior!r}")
    if material.reflectivity + material.transmission > 1.0 + 1e-12:
        raise ValueError(
            f"{name}: Material.reflectivity + Material.transmission must be <= 1, got "
            f"{material.reflectivity!r} + {material.transmission!r}"
        )
