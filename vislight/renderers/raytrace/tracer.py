"""Whitted-style ray tracing of a PyVista plotter's scene, with Embree.

The local colour at every hit point is the local model of docs/model.md, "The colour of a point",
the formulas of
:func:`vislight.shade_terms` (the reference, which the tests hold the tracer to)
evaluated in the hits' own layout, with the per-light geometry shared by the
shadow test and the shading; the tracer adds the global terms
of docs/model.md, "Global terms" and nothing the scene does not call for:

- one shadow ray per light and point, only for lights with ``shadows=True``
  and only for points that face the light (``n.l > 0``, inside a spot's cone);
- reflected and refracted rays only from materials with ``reflectivity`` or
  ``transmission`` above 0, up to ``max_depth`` and while the path weight
  stays above ``min_weight``;
- rays are traced as wavefronts (all rays of one depth of a block of pixels at once),
  each step one compiled pass over the rays (:mod:`._tracer_kernels`: camera rays,
  Embree's queries, hit data, shadow rays, mirror rays, accumulation; numpy with
  ``VISLIGHT_NO_NUMBA=1``), no Python loop per ray; scenes of opaque, lit triangle
  meshes without textures, scalar colours or glass, under lights without a size, in one
  compiled pass per image instead (:func:`._tracer_kernels.frame`, each pixel's whole
  path with no arrays between the steps; the wavefront's image bit for bit);
- where a light or a material carries a spectrum, a mesh is shaded with the
  spectrally exact products of :func:`vislight.spectral.effective_lights`,
  computed once per material (issue 6).

Intersection is Intel Embree 4 through its C API (:mod:`.rtc`), with one acceleration
structure built per render, cast from the compiled passes on every core
(docs/performance.md: the tracer against raw Embree and Mitsuba 3).
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import os
import sys
import threading
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vislight.core.color import ENCODINGS
from vislight.core.lights import AmbientLight, DistantLight, Light, resolve_lights
from vislight.core.limits import check_image_memory, check_scene_extent
from vislight.core.materials import Material
from vislight.core.validate import as_size, check_open_plotter
from vislight.kernel.specification import (
    light_weights,
    pack_lights,
    sample_light_compiled,
    shade_sum,
    specular_exponent,
    surface_frame,
    surface_inputs,
)
from vislight.plots.scene import Scene, SceneMesh
from vislight.plots.textures import modulate
from vislight.rays.embree import shared_geometry
from vislight.rays.optics import _norm, offset_origins, schlick
from vislight.rays.threads import default_threads, sample_offsets
from vislight.renderers.lighting import Lighting
from vislight.renderers.result import RenderResult
from vislight.shadows.visibility import light_samples
from vislight.spectral.products import effective_lights

__all__ = ["KINDS", "Tracer", "raytrace", "specular_per_view"]

#: Ray kinds counted in :attr:`RenderResult.stats`.
KINDS = ("primary", "shadow", "reflection", "refraction", "transparency")

#: Start shadow rays of smoothly shaded meshes from Hanika's terminator-corrected point
#: (:meth:`Geometry.shadow_origins`); False: from the hit point on the flat triangle.
_TERMINATOR = True

#: Trace the scenes :meth:`Tracer._fused_inputs` accepts with the one-pass frame of
#: :func:`._tracer_kernels.frame`; False: always the wavefront (for comparisons).
_FUSED = True

#: Layers a ray may pass through straight (opacity < 1) on one path.
_MAX_LAYERS = 32
#: The sub-pixel position of a single sample: the pixel's centre (:func:`sample_offsets`).
_CENTRE = np.full((1, 2), 0.5)
#: Empty arguments of the compiled accumulation (no values, no background).
_NO_VALUES = np.zeros((0, 3))
_NO_BG = np.zeros((0, 3))


def _numpy_form() -> bool:
    """Trace with the numpy form of every pass (``VISLIGHT_NO_NUMBA=1``), not the
    compiled one of :mod:`._tracer_kernels` (the same arithmetic)."""
    return os.environ.get("VISLIGHT_NO_NUMBA", "") not in ("", "0")


def _kernels() -> Any:
    """:mod:`._tracer_kernels`, imported on first use (numba's start is paid then)."""
    from vislight.renderers.raytrace import _kernels as _tracer_kernels

    return _tracer_kernels


@dataclasses.dataclass
class _Counts:
    rays: dict[str, int]
    seconds: dict[str, float]
    max_weight: dict[int, float]
    shadow_skipped: int = 0
    record: list | None = None
    pending_shadow: float = 0.0

    @classmethod
    def new(cls, record: bool) -> _Counts:
        return cls(
            {k: 0 for k in KINDS},
            {"intersect": 0.0, "shadow": 0.0, "shade": 0.0},
            {},
            0,
            [] if record else None,
        )

    def merge(self, other: _Counts) -> None:
        for k, v in other.rays.items():
            self.rays[k] += v
        for k, v in other.seconds.items():
            self.seconds[k] += v
        for k, v in other.max_weight.items():
            self.max_weight[k] = max(self.max_weight.get(k, 0.0), v)
        self.shadow_skipped += other.shadow_skipped
        if self.record is not None and other.record is not None:
            self.record.extend(other.record)


class Tracer:
    """A scene prepared for tracing: Embree's BVH built once, lights and materials read.

    Parameters
    ----------
    scene : Scene
    lighting : Lighting
    max_depth : int
        Deepest secondary ray (the primary ray is depth 0), ``>= 0``.
    shadows : bool
        Cast shadow rays for the lights that ask for them (``Light.shadows``).
    min_weight : float
        Secondary rays whose path weight falls below this are not traced.
    spectral : bool
        Where a mesh's material or a light carries a spectrum (and the mesh is
        not coloured by scalars), shade it with the spectrally exact products
        of :func:`vislight.spectral.effective_lights` (one 3x3 matrix per light
        and material, computed here once); ``False`` keeps the componentwise RGB
        products (to measure their error).

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> from vislight.renderers.raytrace import Tracer
    >>> pl = pv.Plotter(off_screen=True, window_size=(32, 24))
    >>> _ = pl.add_mesh(pv.Sphere())
    >>> tracer = Tracer(vl.Scene.from_plotter(pl), vl.Lighting([vl.PointLight((0, 0, 5))]))
    >>> tracer.render().linear.shape
    (24, 32, 3)
    """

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
        if not isinstance(shadows, bool):
            raise TypeError(f"shadows must be True or False, got {shadows!r}")
        if not (isinstance(min_weight, int | float) and 0.0 <= float(min_weight) < 1.0):
            raise ValueError(f"min_weight must be in [0, 1), got {min_weight!r}")
        self.min_weight = float(min_weight)
        if not isinstance(spectral, bool):
            raise TypeError(f"spectral must be True or False, got {spectral!r}")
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
            and not isinstance(light, AmbientLight)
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

    # --- rendering ------------------------------------------------------
    def render(
        self,
        *,
        samples: int = 1,
        seed: int = 0,
        alpha: bool = False,
        threads: int | None = None,
        progress: bool | None = None,
        chunk: int = 65536,
        record_rays: bool = False,
        size: tuple[int, int] | None = None,
        tile: tuple[int, int] | None = None,
    ) -> RenderResult:
        """Trace the image; see :func:`raytrace` for the parameters.

        ``tile=(k, n)`` traces only the ``k``-th of ``n`` contiguous shares of the
        image's blocks of pixels (row-major; a block is ``max(256, chunk // samples)``
        pixels, the unit the jitter is seeded by): ``.linear`` is then ``(m, 3|4)``, the
        pixels ``stats["tile"] = (start, stop)`` of the flattened image, bit for bit
        those of the whole render (the same blocks, computed the same way).
        """
        samples = _check_int(samples, "samples", 1)
        chunk = _check_int(chunk, "chunk", 1)
        if threads is None:
            threads = default_threads()
        threads = _check_int(threads, "threads", 1)
        self._parallel = None if threads == 1 else False
        w, h = as_size(self.scene.window_size if size is None else size, "size")
        check_image_memory(w, h, "raytrace")  # before any allocation
        t_start = time.perf_counter()
        if self.scene.background_top is None:  # one colour: a view, not an image
            bg = np.broadcast_to(np.asarray(self.scene.background, np.float64), (w * h, 3))
        else:
            bg = self.scene.background_image(w, h).reshape(-1, 3)
        n_pix = w * h
        # One job per block of pixels, all its samples summed in a fixed order: the
        # image does not depend on how the threads interleave (deterministic).
        block = max(256, chunk // samples)
        jobs = list(range(0, n_pix, block))
        first, last = 0, n_pix
        if tile is not None:
            k, n = (_check_int(x, "tile", 0) for x in tile)
            if not 0 <= k < n:
                raise ValueError(f"tile must be (k, n) with 0 <= k < n, got {tile!r}")
            jobs = jobs[k * len(jobs) // n : (k + 1) * len(jobs) // n]
            first, last = (jobs[0], min(jobs[-1] + block, n_pix)) if jobs else (0, 0)
        # Colour and coverage apart: the colour is the image without a copy when no alpha
        # channel is asked for.
        acc = np.zeros((last - first, 3))
        acc_cov = np.zeros(last - first)
        total = _Counts.new(record_rays)
        lock = threading.Lock()

        def work(start: int) -> int:
            stop = min(start + block, n_pix)
            counts = _Counts.new(record_rays)
            for s in range(samples):
                # one sample: every pixel's centre (sample_offsets' rows, as one row)
                off = (
                    _CENTRE
                    if samples == 1
                    else sample_offsets(samples, s, stop - start, seed, start)
                )
                o, d = self._primary(w, h, off, start, stop)
                rgb, cov = self._trace(o, d, bg[start:stop], counts)
                acc[start - first : stop - first] += rgb
                acc_cov[start - first : stop - first] += cov
            with lock:
                total.merge(counts)
            return (stop - start) * samples

        if progress is None:
            progress = sys.stderr.isatty() and n_pix * samples >= 1_000_000
        from tqdm.auto import tqdm

        bar = tqdm(
            total=(last - first) * samples,
            unit="px",
            desc="raytrace",
            disable=not progress,
            leave=False,
        )
        fused = None if record_rays else self._fused_inputs()
        try:
            if fused is not None and jobs:
                self._fused(fused, w, h, first, last, jobs, block, samples, seed, threads,
                            bg, acc, acc_cov, total, bar)  # fmt: skip
            elif threads == 1 or len(jobs) == 1:
                for job in jobs:
                    bar.update(work(job))
            else:
                with concurrent.futures.ThreadPoolExecutor(threads) as pool:
                    for n in pool.map(work, jobs):
                        bar.update(n)
        finally:
            bar.close()
        if samples > 1:
            acc /= samples
            acc_cov /= samples
        if alpha:
            acc = np.concatenate([acc, acc_cov[:, None]], axis=1)
        img = acc.reshape(h, w, acc.shape[1]) if tile is None else acc
        t_total = time.perf_counter() - t_start
        stats = {
            "rays": dict(total.rays),
            "shadow_skipped": total.shadow_skipped,
            "seconds": {
                "build": self.build_seconds,
                "trace": t_total,
                **{k: v for k, v in total.seconds.items()},
            },
            "max_weight": dict(sorted(total.max_weight.items())),
            "samples": samples,
            "max_depth": self.max_depth,
            "threads": threads,
            "triangles": int(self.geometry.tris.shape[0]),
            "spheres": int(self.geometry.n_spheres),
            "discs": int(self.geometry.prim_center.shape[0] - self.geometry.n_spheres),
            "segments": int(self.geometry.seg_a.shape[0]),
            "size": (w, h),
        }
        if tile is not None:
            stats["tile"] = (first, last)
        return RenderResult(img, stats, rays=total.record, backend="raytrace")

    def _fused_inputs(self) -> tuple | None:
        """What :func:`._tracer_kernels.frame` needs of the scene, or ``None`` where the
        scene asks for more than it does (then the wavefront of :meth:`_trace` traces).

        It traces triangle meshes that are opaque and lit, without textures or scalar
        colours, of materials without transmission (mirrors: one ray per path), lit by
        lights without a size, through an Embree scene of :mod:`.rtc`, with the compiled
        passes. Packed once per tracer: per object its flags, material rows and light
        rows (those of :meth:`_local`: the same values the wavefront hands the light
        kernel).
        """
        if hasattr(self, "_fused_cache") and _FUSED:
            return self._fused_cache
        self._fused_cache = None
        geo = self.geometry
        if not _FUSED or _numpy_form() or not hasattr(geo.scene, "handle") or not geo.meshes:
            return None
        flat_all = self.lighting.interpolation == "flat"
        objs, cast = [], None
        for mi, mesh in enumerate(geo.meshes):
            if geo.kinds[mi] != "mesh" or not mesh.lighting or mesh.opacity != 1.0:
                return None
            if getattr(mesh, "texture", None) is not None or any(
                getattr(mesh, k, None) is not None
                for k in ("point_colors", "cell_colors", "point_scalars")
            ):
                return None
            lights, material, _ = self.shading[mi]
            if mesh.material.transmission != 0:  # the global terms: the mesh's own, as _spawn
                return None
            kept = [i for i, x in enumerate(lights) if not isinstance(x, AmbientLight)]
            c = tuple(i in self.shadow_set for i in kept)
            if cast is None:
                cast = c
            big = [i for i in kept if i in self.shadow_set and light_samples(lights[i]) != 1]
            if c != cast or big:
                return None
            flat = mesh.flat or flat_all
            la = np.zeros(3)
            for light in lights:  # as light_kernel.shade_sum sums them
                la = la + light.matrix[0]
            objs.append((
                (not flat, (not flat) and geo.curved[mi] and _TERMINATOR, mesh.material.is_global),
                (float(mesh.opacity), float(mesh.material.reflectivity),
                 specular_exponent(self.lighting.model, material.shininess,
                                   self.lighting.blinn_scale)),
                material.ambient, material.diffuse, material.specular, la,
                pack_lights([lights[i] for i in kept]),
                np.array([lights[i].matrix[1] for i in kept]).reshape(-1, 3),
                np.array([lights[i].matrix[2] for i in kept]).reshape(-1, 3),
                [float(lights[i].shadow_factor(0.0)) for i in kept],
            ))  # fmt: skip
        if len({o[6].shape[0] for o in objs}) != 1:
            return None
        f64 = np.float64
        self._fused_cache = (
            np.array([o[0] for o in objs], np.int64),
            np.array([o[1] for o in objs], f64),
            *(np.ascontiguousarray(np.stack([o[i] for o in objs]), f64) for i in range(2, 9)),
            np.array(cast, np.bool_),
            np.array([o[9] for o in objs], f64).reshape(len(objs), -1),
        )  # fmt: skip
        return self._fused_cache

    def _fused(self, packed, w, h, first, last, jobs, block, samples, seed, threads, bg, acc,
               acc_cov, total, bar) -> None:  # fmt: skip
        """Trace pixels ``first:last`` with :func:`._tracer_kernels.frame` (the whole
        frame per pixel, no wavefront arrays), sample by sample, into ``acc`` and
        ``acc_cov``; counts into ``total``.

        The offsets of sample ``s`` are those the wavefront draws block by block
        (:func:`sample_offsets` of each job), so the image is the wavefront's."""
        from vislight.rays import rtc

        geo = self.geometry
        cam = self.scene.camera
        kern = _kernels()
        fn = kern.frame  # on every core, whatever ``threads`` (as the wavefront's passes)
        right, up, fwd = cam.basis()
        eye, views = None, None
        if cam.parallel_projection:
            views = -(cam.direction / np.linalg.norm(cam.direction))
        else:
            eye = cam.position
        g = surface_inputs(np.zeros((0, 3)), np.zeros((0, 3)), eye, views,
                           bool(self.lighting.two_sided), None)  # fmt: skip
        rows = bg[:1] if bg.strides[0] == 0 else bg[first:last]
        rows = np.ascontiguousarray(rows, dtype=np.float64)
        n = last - first
        runs = max(1, min((n + 1023) // 1024, 16))
        tally = np.zeros((runs, 4), np.int64)
        maxw = np.full((runs, self.max_depth + 1), -1.0)
        obj, objf, amb, dif, spe, la, lp, ld, ls, cast, factor = packed
        # progress: a few calls (a bar to move); else the whole range in one
        step = n
        if not bar.disable:
            step = max(1024, -(-n // 20) // 1024 * 1024)
        t0 = time.perf_counter()
        for s in range(samples):
            if samples == 1:
                off = _CENTRE
            else:
                off = np.concatenate([
                    sample_offsets(samples, s, min(j + block, w * h) - j, seed, j) for j in jobs
                ])  # fmt: skip
            for a in range(0, n, step):
                b = min(n, a + step)
                fn(geo.scene.handle, rtc.query_arguments(True), rtc.query_arguments(False),
                   np.asarray(cam.position, np.float64), right, up, np.asarray(fwd, np.float64),
                   w, h, first + a, off if off.shape[0] == 1 else off[a:b],
                   float(np.tan(np.radians(cam.view_angle) / 2.0)),
                   bool(cam.parallel_projection), float(cam.parallel_scale), g.V, g.eye_mode,
                   g.escale, rows if rows.shape[0] == 1 else rows[a:b], geo.center,
                   geo.geom_base, geo.tris, geo.points, geo.vnormals, geo.fnormals,
                   geo.tri_offsets[1:], obj, objf, amb, dif, spe, la, lp, ld, ls, cast, factor,
                   self.lighting.model == "blinn-phong", bool(self.lighting.two_sided),
                   float(geo.eps), self.min_weight, self.max_depth, acc[a:b], acc_cov[a:b],
                   tally, maxw)  # fmt: skip
                bar.update(b - a)
        total.seconds["frame"] = time.perf_counter() - t0
        tot = tally.sum(axis=0)
        total.rays["primary"] += int(tot[0])
        total.rays["shadow"] += int(tot[1])
        total.shadow_skipped += int(tot[2])
        total.rays["reflection"] += int(tot[3])
        best = maxw.max(axis=0)
        total.max_weight[0] = 1.0
        for d in range(1, best.shape[0]):
            if best[d] >= 0.0:
                total.max_weight[d] = float(best[d])

    def _primary(self, w: int, h: int, offsets: NDArray, start: int, stop: int):
        """Primary rays for pixels ``start:stop`` (row-major, top-left first), sampled at
        sub-pixel ``offsets`` ``(stop - start, 2)``: the formula of
        :meth:`vislight.plots.scene.Camera.pixel_rays`, in one compiled pass."""
        cam = self.scene.camera
        if _numpy_form():
            rows, cols = np.divmod(np.arange(start, stop), w)
            return cam.pixel_rays(w, h, cols, rows, offsets)
        n = stop - start
        right, up, fwd = cam.basis()
        o, d = np.empty((n, 3)), np.empty((n, 3))
        off = np.ascontiguousarray(offsets, dtype=np.float64).reshape(-1, 2)
        kern = _kernels()
        fn = kern.camera_rays if self._parallel is None else kern.camera_rays_serial
        fn(np.asarray(cam.position, np.float64), right, up, np.asarray(fwd, np.float64),
           w, h, start, off, float(np.tan(np.radians(cam.view_angle) / 2.0)),
           bool(cam.parallel_projection), float(cam.parallel_scale), o, d)  # fmt: skip
        return o, d

    def _nearest(self, o: NDArray, d: NDArray, coherent: bool) -> dict[str, NDArray]:
        """Nearest hits of rays ``o + t d`` (:meth:`Geometry.intersect`; on the calling
        thread when the tracer's workers share the cores): ``primID`` global (-1: a
        miss), ``u``, ``v``, ``tfar``."""
        geo = self.geometry
        if _numpy_form() or not hasattr(geo.scene, "handle"):
            return geo.intersect(o, d, coherent=coherent)
        from vislight.rays import rtc

        n = o.shape[0]
        prim = np.empty(n, np.int64)
        u, v, t = np.empty(n, np.float32), np.empty(n, np.float32), np.empty(n, np.float32)
        kern = _kernels()
        fn = kern.nearest if self._parallel is None else kern.nearest_serial
        fn(geo.scene.handle, rtc.query_arguments(coherent), np.ascontiguousarray(o),
           np.ascontiguousarray(d), geo.center, geo.geom_base, prim, u, v, t)  # fmt: skip
        return {"primID": prim, "u": u, "v": v, "tfar": t}

    # --- one wavefront per depth ------------------------------------------
    def _trace(self, o: NDArray, d: NDArray, bg: NDArray, counts: _Counts):
        """Trace primary rays ``o, d`` (one per pixel of ``bg``); returns colour and coverage."""
        n = o.shape[0]
        out = np.zeros((n, 3))
        pix = np.arange(n)
        weight = np.ones(n)
        depth = 0
        layers = np.zeros(n, dtype=np.int64)
        coverage = np.zeros(n)
        primary = True
        # No pixel twice in the wavefront: the camera rays, and the children of such a
        # wavefront when they are of one kind (one ray per parent at most). Sums into such
        # pixels need no per-pixel pre-sum (the same values).
        unique = True
        while pix.size:
            if primary:
                counts.rays["primary"] += int(pix.size)
            t0 = time.perf_counter()
            hit = self._nearest(o, d, primary)
            counts.seconds["intersect"] += time.perf_counter() - t0
            if counts.record is not None:
                counts.record.append(("intersect", o.copy(), d.copy(), None))
            prim = np.asarray(hit["primID"])
            if _numpy_form():
                miss = prim < 0
                if primary:
                    coverage[pix[~miss]] = 1.0
                # A ray that meets nothing returns the background colour (docs/model.md,
                # "Depth").
                pm = pix[miss]
                _accumulate(out, pm, weight[miss, None] * bg[pm], unique=primary)
                m = ~miss
                if not np.any(m):
                    break
                children = self._shade_hits(
                    o[m], d[m], np.asarray(hit["tfar"])[m], prim[m], np.asarray(hit["u"])[m],
                    np.asarray(hit["v"])[m], pix[m], weight[m], layers[m], depth, primary,
                    out, counts,
                )  # fmt: skip
            else:  # the hits grouped by object in one pass; each group gathered once
                kern = _kernels()
                n_obj = len(self.geometry.meshes)
                order = np.empty(prim.shape[0], np.int64)
                starts = np.empty(n_obj + 2, np.int64)
                kern.sort_hits(prim, self.geometry.mesh_of_tri, order, starts)
                if primary:
                    coverage[:] = prim >= 0
                if starts[1]:  # the background colour (docs/model.md, "Depth")
                    kern.accumulate_repeated(out, pix, order[: starts[1]], 1.0, weight,
                                             _NO_VALUES, bg, unique)  # fmt: skip
                if starts[1] == prim.shape[0]:
                    break
                groups = []
                for mi in range(n_obj):
                    a, b = int(starts[mi + 1]), int(starts[mi + 2])
                    if b > a:
                        groups.append((mi, slice(None) if b - a == prim.shape[0] else order[a:b]))
                children = self._shade_hits(
                    o, d, np.asarray(hit["tfar"]), prim, np.asarray(hit["u"]),
                    np.asarray(hit["v"]), pix, weight, layers, depth, primary, out, counts,
                    groups=groups, unique=unique,
                )  # fmt: skip
            primary = False
            depth += 1
            if not children:
                break
            unique = unique and len(children) == 1
            if len(children) == 1:
                o, d, pix, weight, layers = children[0][:5]
            else:
                o = np.concatenate([c[0] for c in children])
                d = np.concatenate([c[1] for c in children])
                pix = np.concatenate([c[2] for c in children])
                weight = np.concatenate([c[3] for c in children])
                layers = np.concatenate([c[4] for c in children])
            for c in children:
                counts.rays[c[5]] += int(c[0].shape[0])
            counts.max_weight[depth] = max(counts.max_weight.get(depth, 0.0), float(weight.max()))
        counts.max_weight.setdefault(0, 1.0)
        return out, coverage

    def _shade_hits(
        self, o, d, t, prim, u, v, pix, weight, layers, depth, primary, out, counts,
        groups=None, unique=None,
    ) -> list[tuple]:  # fmt: skip
        """Shade the hit points of one wavefront into ``out``; return the child rays.

        ``groups``: ``(object, rows)`` of the hits on each object; by default every row is
        a hit, grouped here. ``unique``: no pixel twice in ``pix`` (default: ``primary``)."""
        if unique is None:
            unique = primary
        geo = self.geometry
        flat_all = self.lighting.interpolation == "flat"
        if groups is None:
            mesh_id = geo.mesh_of_tri[prim]
            present = np.flatnonzero(np.bincount(mesh_id, minlength=len(geo.meshes)))
            groups = [
                (mi, slice(None) if present.size == 1 else np.flatnonzero(mesh_id == mi))
                for mi in present
            ]
        children: list[tuple] = []
        for mi, sel in groups:
            mesh = geo.meshes[mi]
            mesh_kind = geo.kinds[mi] == "mesh"
            flat = mesh_kind and (mesh.flat or flat_all)
            if mesh_kind and not isinstance(sel, slice) and not _numpy_form():
                pr, us, vs, ds, ps, ns, ngs = self._mesh_group(sel, prim, u, v, d, not flat)
            else:
                pr, us, vs = prim[sel], u[sel, None], v[sel, None]
                ds = d[sel]
                if mesh_kind:
                    ps, ns, ngs = self._hit_data(pr, us, vs, smooth=not flat)
            if mesh_kind:
                colors = self._colors(mesh, mi, pr, us, vs)
            else:  # spheres, discs, tubes: exact surfaces (docs/raytrace.md, "Points")
                flat = True
                ts = np.asarray(t[sel], dtype=np.float64)
                ps, ns, ngs, along = geo.primitive_hits(mi, pr, o[sel], ds, ts)
                colors = _primitive_colors(mesh, pr - geo.first[mi], along)
            t0 = time.perf_counter()
            if mesh.lighting:
                lights, material, _ = self.shading[mi]
                bary = None if flat or not geo.curved[mi] else (pr, us, vs)
                local = self._local(
                    ps, ns, ngs, ds, lights, material, colors, primary, counts, bary=bary
                )
            else:
                mat = mesh.material
                if colors is None:
                    local = np.broadcast_to(mat.ambient + mat.diffuse, ps.shape)
                else:  # VTK unlit: (k_a + k_d) c
                    local = (mat.ambient_coefficient + mat.diffuse_coefficient) * colors
            if getattr(mesh, "texture", None) is not None:  # VTK: lit colour * texel
                local = modulate(local, mesh.texture.sample(self._tcoords(mesh, mi, pr, us, vs)))
            # Shading time, less the shadow rays cast from inside it (counted apart).
            counts.seconds["shade"] += time.perf_counter() - t0 - counts.pending_shadow
            counts.pending_shadow = 0.0
            w = weight[sel]
            px = pix[sel]
            if unique and local.shape[0] == px.shape[0] and not _numpy_form():
                kern = _kernels()
                fn = kern.accumulate if self._parallel is None else kern.accumulate_serial
                fn(out, px, float(mesh.opacity), w, np.ascontiguousarray(local, np.float64))
            elif local.shape[0] == px.shape[0] and not _numpy_form():
                _kernels().accumulate_repeated(
                    out, px, np.arange(px.shape[0]), float(mesh.opacity), w,
                    np.ascontiguousarray(local, np.float64), _NO_BG, False,
                )  # fmt: skip
            else:
                _accumulate(out, px, (mesh.opacity * w)[:, None] * local, unique=primary)
            children += self._spawn(mesh, ps, ds, ns, ngs, px, w, layers[sel], depth)
        return children

    def _hit_data(self, prim: NDArray, u: NDArray, v: NDArray, smooth: bool):
        """Hit points, shading normals (the face normals unless ``smooth``) and face
        normals on the triangles (:meth:`Geometry.hit_data`, in one compiled pass)."""
        geo = self.geometry
        if _numpy_form():
            p, n, ng = geo.hit_data(prim, u, v, smooth=smooth)
            return p, (ng.copy() if n is None else n), ng
        m = prim.shape[0]
        p, n, ng = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
        kern = _kernels()
        fn = kern.mesh_hits if self._parallel is None else kern.mesh_hits_serial
        fn(prim, np.reshape(u, -1), np.reshape(v, -1), geo.tris, geo.points, geo.vnormals,
           geo.fnormals, smooth, p, n, ng)  # fmt: skip
        return p, n, ng

    def _mesh_group(self, idx: NDArray, prim, u, v, d, smooth: bool):
        """Rows ``idx`` of a wavefront's hits on one mesh: ``prim``, ``u``, ``v`` (as
        ``(M, 1)``), ``d`` and the hit data of :meth:`_hit_data`, in one compiled pass."""
        geo = self.geometry
        m = idx.shape[0]
        pr = np.empty(m, np.int64)
        us, vs = np.empty(m, np.float32), np.empty(m, np.float32)
        ds, p, n, ng = (np.empty((m, 3)) for _ in range(4))
        kern = _kernels()
        fn = kern.mesh_group if self._parallel is None else kern.mesh_group_serial
        fn(idx, prim, np.asarray(u, np.float32), np.asarray(v, np.float32),
           np.ascontiguousarray(d, np.float64), geo.tris, geo.points, geo.vnormals,
           geo.fnormals, smooth, pr, us, vs, ds, p, n, ng)  # fmt: skip
        return pr, us[:, None], vs[:, None], ds, p, n, ng

    def _tcoords(self, mesh: SceneMesh, mesh_index: int, prim, u, v) -> NDArray:
        """Texture coordinates at the hit points, interpolated as VTK's rasteriser does
        (barycentric on the triangle; perspective-correct, which on a triangle in space is
        the barycentric interpolation of the hit point)."""
        t = self.geometry.tris[prim] - self.geometry.point_offsets[mesh_index]
        tc = mesh.tcoords
        return (1.0 - u - v) * tc[t[:, 0]] + u * tc[t[:, 1]] + v * tc[t[:, 2]]

    def _colors(self, mesh: SceneMesh, mesh_index: int, prim, u, v) -> NDArray | None:
        """Scalar-mapped colours at the hit points (``None`` without scalar colouring)."""
        if mesh.point_colors is None and mesh.cell_colors is None:
            return None
        geo = self.geometry
        t = geo.tris[prim] - geo.point_offsets[mesh_index]
        b0 = 1.0 - u - v
        if mesh.point_scalars is not None:
            s = mesh.point_scalars
            sv = (b0 * s[t[:, 0], None] + u * s[t[:, 1], None] + v * s[t[:, 2], None])[:, 0]
            with self._lut_lock:  # VTK's lookup table is not documented thread-safe
                return mesh.map_scalars(sv)
        if mesh.point_colors is not None:
            c = mesh.point_colors
            return np.clip(b0 * c[t[:, 0]] + u * c[t[:, 1]] + v * c[t[:, 2]], 0.0, 1.0)
        return mesh.cell_colors[prim - geo.tri_offsets[mesh_index]]

    def _local(self, p, n, ng, d, lights, material, colors, primary, counts, bary=None) -> NDArray:
        """The local colour at hit points, with shadow visibility ``V``.

        docs/model.md, "The colour of a point", through the light kernel
        (:func:`vislight.kernel.specification.shade_sum`: one compiled pass over the hits, the
        formulas of :func:`vislight.shade_terms`, which the tests hold this to). The
        viewer: the eye (or the view direction) for primary rays, as in the reference;
        the ray's own origin (``v = -d``) for secondary rays. The shadow rays need ``l``,
        ``d`` and where each shadow-casting light reaches a front face: the kernel's
        :func:`~vislight.kernel.specification.sample_light_compiled`, in the same frame.
        ``bary``: ``(prim, u, v)`` of smoothly shaded hits, for the shadow terminator
        correction of :meth:`Geometry.shadow_origins` (``None``: flat shading).
        """
        lighting = self.lighting
        cam = self.scene.camera
        eye = views = None
        if not primary:
            views = -d
        elif cam.parallel_projection:
            views = -(cam.direction / np.linalg.norm(cam.direction))
        else:
            eye = cam.position
        vis = None
        casting = [i for i, x in enumerate(lights) if i in self.shadow_set]
        compiled = (
            casting and not _numpy_form() and all(light_samples(lights[i]) == 1 for i in casting)
        )
        if compiled:
            vis = self._visibility_compiled(p, n, ng, lights, casting, eye, views, bary, counts)
        elif casting:
            nu, vu, flip = surface_frame(p, n, eye=eye, views=views, two_sided=lighting.two_sided)
            geom = []
            for i in casting:
                s = sample_light_compiled(lights[i], p, nu, vu, parallel=self._parallel)
                dist = None if isinstance(lights[i], DistantLight) else s.distance
                geom.append((i, lights[i], s.l, dist, s.n_dot_l, s.front, True, s.reach))
            found = dict(
                zip(casting, self._visibility(p, ng, geom, counts, bary, flip), strict=True)
            )
            # V per non-ambient light; a light's shadow_strength s: 1 - s (1 - V).
            vis = [
                None if found.get(i) is None else light.shadow_factor(found[i])
                for i, light in enumerate(lights)
                if not isinstance(light, AmbientLight)
            ]
        if colors is not None:  # scalar colours replace the colour, coefficients kept
            tint = colors
            amb = np.full(3, material.ambient_coefficient)
            dif = np.full(3, material.diffuse_coefficient)
        else:
            tint, amb, dif = None, material.ambient, material.diffuse
        return shade_sum(
            p, n, lights, ambient=amb, diffuse=dif, specular=material.specular,
            shininess=material.shininess, tint=tint, eye=eye, views=views,
            model=lighting.model, blinn_scale=lighting.blinn_scale,
            two_sided=lighting.two_sided, visibility=vis, parallel=self._parallel,
            compiled_form=True,
        )  # fmt: skip

    def _visibility_compiled(self, p, n, ng, lights, casting, eye, views, bary, counts) -> list:
        """The shadow factors of :meth:`_visibility` for lights without a size, from the
        compiled passes of :mod:`._tracer_kernels`: where each light reaches a front face
        (the light kernel's ``front``, in the frame it shades in), a ray from the
        terminator-corrected start, ``eps`` off the face, stopping short of a point light,
        cast into Embree as it is made (or, when the rays are recorded, written into
        float32 buffers and cast in one ``occluded`` query), and ``1 - s (1 - V)`` per
        light and point. Returns one ``(N,)`` factor (or ``None``) per non-ambient light
        of ``lights``."""
        geo = self.geometry
        t0 = time.perf_counter()
        kern = _kernels()
        par = self._parallel is None
        npts = p.shape[0]
        two_sided = bool(self.lighting.two_sided)
        g = surface_inputs(p, n, eye, views, two_sided, None)  # as the light kernel takes them
        P, N, V, eye_mode, escale = g.P, g.N, g.V, g.eye_mode, g.escale
        LP = pack_lights([lights[i] for i in casting])
        K = LP.shape[0]
        from vislight.rays import rtc

        terminator = bary is not None and _TERMINATOR
        if terminator:
            prim = np.ascontiguousarray(bary[0], dtype=np.int64)
            u = np.ascontiguousarray(np.reshape(bary[1], -1), dtype=np.float32)
            v = np.ascontiguousarray(np.reshape(bary[2], -1), dtype=np.float32)
        else:
            prim = np.zeros(0, np.int64)
            u = v = np.zeros(0, np.float32)
        NG = np.ascontiguousarray(ng, dtype=np.float64)
        factor = np.array([lights[i].shadow_factor(0.0) for i in casting], np.float64)
        vis = np.empty((K, npts))
        found: dict[int, NDArray] = {}
        # Cast from inside one pass (no ray buffers), unless the rays are recorded or the
        # geometry is not an Embree scene of :mod:`.rtc`.
        scene = getattr(geo.scene, "handle", 0) if counts.record is None else 0
        if scene:
            tally = np.zeros((max(1, min((npts + 1023) // 1024, 16)), 2), np.int64)
            (kern.shadow_cast if par else kern.shadow_cast_serial)(
                P, N, NG, V, eye_mode, escale, two_sided, LP, terminator, prim, u, v,
                geo.tris, geo.points, geo.vnormals, geo.center, float(geo.eps), scene,
                rtc.query_arguments(False), factor, vis, tally,
            )  # fmt: skip
            total = int(tally[:, 0].sum())
            counts.shadow_skipped += int(tally[:, 1].sum())
            if total:
                found = {i: vis[k] for k, i in enumerate(casting)}
        else:
            front = np.empty((K, npts), np.bool_)
            reach = np.empty((K, npts), np.bool_)
            (kern.shadow_front if par else kern.shadow_front_serial)(
                P, N, V, eye_mode, escale, two_sided, LP, front, reach
            )
            counts.shadow_skipped += int(np.count_nonzero(reach)) - int(np.count_nonzero(front))
            pos = np.cumsum(front, dtype=np.int64).reshape(K, npts)
            total = int(pos[-1, -1]) if npts else 0
            pos -= 1
            if total:
                orig = np.empty((total, 3), np.float32)
                dirs = np.empty((total, 3), np.float32)
                tfar = np.empty(total, np.float32)
                (kern.shadow_rays if par else kern.shadow_rays_serial)(
                    P, N, NG, V, eye_mode, escale, two_sided, LP, front, pos, terminator, prim,
                    u, v, geo.tris, geo.points, geo.vnormals, geo.center, float(geo.eps), orig,
                    dirs, tfar,
                )  # fmt: skip
                blocked = self._occluded(orig, dirs, tfar)
                if counts.record is not None:
                    counts.record.append(("occluded", orig + geo.center, dirs, tfar))
                (kern.shadow_visibility if par else kern.shadow_visibility_serial)(
                    front, pos, blocked, factor, vis
                )
                found = {i: vis[k] for k, i in enumerate(casting) if front[k].any()}
        counts.rays["shadow"] += total
        dt = time.perf_counter() - t0
        counts.seconds["shadow"] += dt
        counts.pending_shadow = dt
        return [found.get(i) for i, x in enumerate(lights) if not isinstance(x, AmbientLight)]

    def _occluded(self, orig: NDArray, dirs: NDArray, tfar: NDArray) -> NDArray:
        """Whether each float32 segment (Embree's frame) is blocked: one query."""
        geo = self.geometry
        if hasattr(geo, "occluded"):
            return np.asarray(geo.occluded(orig, dirs, tfar), dtype=np.bool_)
        res = geo.scene.run(orig, dirs, dists=tfar, query="OCCLUDED")
        return np.asarray(res) == 0  # embreex: 0 when blocked, -1 when not

    def _visibility(self, p, ng, geom, counts, bary=None, flip=None) -> list:
        """Shadow factor ``V`` (docs/model.md, "Shadows") per entry of ``geom``; ``None``: 1.

        Only points that face a shadow-casting light (``n.l > 0``) and that it reaches
        get a ray; the rays of all lights go to Embree in one ``OCCLUDED`` call. With
        ``bary`` (smooth shading) the rays start from the terminator-corrected points
        of :meth:`Geometry.shadow_origins`, computed once for the points any light
        needs, then ``eps`` off the face as before (docs/model.md, "Self-intersection").
        """
        out: list[NDArray | None] = [None] * len(geom)
        if not self.shadow_lights:
            return out
        geo = self.geometry
        t0 = time.perf_counter()
        pc = p - geo.center  # Embree's frame (float32 relative to the scene's centre)
        batches = []
        total = 0
        for k, (i, light, l_vec, dist, _, front, _, reach) in enumerate(geom):
            if i not in self.shadow_set:
                continue
            idx = np.flatnonzero(front)
            counts.shadow_skipped += int(np.count_nonzero(reach)) - int(idx.size)
            if not idx.size:
                continue  # no point faces the light: V is not needed
            # Start eps off the face, towards the light (self-intersection).
            li = np.broadcast_to(l_vec[0], (idx.size, 3)) if dist is None else l_vec[idx]
            ngi = ng[idx]
            batches.append((k, idx, li, ngi, dist, light))
            total += idx.size
        lift = None  # P' - P (terminator correction) at the points that need a ray
        if batches and bary is not None and _TERMINATOR:
            if len(batches) == 1:
                sel = batches[0][1]
            else:
                need = np.zeros(p.shape[0], dtype=bool)
                for _, idx, *_ in batches:
                    need[idx] = True
                sel = np.flatnonzero(need)
            prim, u, v = bary
            ps = p[sel]
            moved = geo.shadow_origins(
                ps, prim[sel], u[sel], v[sel], None if flip is None else flip[sel]
            )
            pc[sel] = moved - geo.center
            if any(b[4] is not None for b in batches):  # point lights: nearer / farther
                lift = np.zeros_like(p)
                lift[sel] = moved - ps
        # Lights with a size: the sampled fraction of the light, the shader's very rays
        # (docs/model.md, "Lights with a size"; vislight.shadows.visibility, one definition).
        soft = [b for b in batches if light_samples(b[5]) > 1]
        if soft:
            from vislight.shadows.visibility import sampled_visibility

            starts = pc + geo.center
            for k, idx, _, _, _, light in soft:
                out[k] = np.ones(p.shape[0])
                out[k][idx] = sampled_visibility(geo, p, starts, ng, idx, light)
                counts.rays["shadow"] += int(idx.size) * light_samples(light)
            batches = [b for b in batches if light_samples(b[5]) == 1]
            total = sum(b[1].size for b in batches)
        if batches:
            # All lights' rays in one float32 batch, written in place (no concatenation).
            orig = np.empty((total, 3), np.float32)
            dirs = np.empty((total, 3), np.float32)
            tfar = np.empty(total, np.float32)
            start = 0
            for _, idx, li, ngi, dist, _ in batches:
                sl = slice(start, start + idx.size)
                cos = np.einsum("ij,ij->i", ngi, li)
                orig[sl], skip = offset_origins(pc[idx], li, ngi, cos, geo.eps)
                dirs[sl] = li
                if dist is None:
                    tfar[sl] = 1e30
                else:  # stop short of the light itself (its nearest point on the ray)
                    reach = dist[idx] - skip - geo.eps
                    if lift is not None:
                        reach -= np.einsum("ij,ij->i", lift[idx], li)
                    tfar[sl] = np.maximum(reach, 0.0)
                start += idx.size
            blocked = geo.occluded(orig, dirs, tfar)
            if counts.record is not None:
                counts.record.append(("occluded", orig + geo.center, dirs, tfar))
            counts.rays["shadow"] += int(orig.shape[0])
            start = 0
            for k, idx, *_ in batches:
                vi = np.ones(p.shape[0])
                vi[idx[blocked[start : start + idx.size]]] = 0.0
                start += idx.size
                out[k] = vi
        dt = time.perf_counter() - t0
        counts.seconds["shadow"] += dt
        counts.pending_shadow = dt
        return out

    def _spawn(self, mesh, p, d, n, ng, pix, w, layers, depth) -> list[tuple]:
        """Reflected, refracted and pass-through rays.

        docs/model.md, "Reflection and transmission".
        """
        mat = mesh.material
        a = mesh.opacity
        out: list[tuple] = []
        eps = self.geometry.eps
        thr = self.min_weight
        if a < 1.0:
            # Straight through a translucent surface (VTK-style opacity blending).
            wt = (1.0 - a) * w
            keep = (wt > thr) & (layers < _MAX_LAYERS)
            if np.any(keep):
                dk, ngk = d[keep], ng[keep]
                orig, _ = offset_origins(p[keep], dk, ngk, np.einsum("ij,ij->i", dk, ngk), eps)
                out.append((orig, dk, pix[keep], wt[keep], layers[keep] + 1, "transparency"))
        if not mat.is_global or depth >= self.max_depth:
            return out
        if mat.transmission == 0 and not _numpy_form():  # a mirror: one compiled pass
            refl_w = a * w * mat.reflectivity
            keep = refl_w > thr
            pos = np.cumsum(keep, dtype=np.int64)
            m = int(pos[-1]) if pos.size else 0
            if m:
                pos -= 1
                orig, r = np.empty((m, 3)), np.empty((m, 3))
                kern = _kernels()
                fn = kern.reflect_rays if self._parallel is None else kern.reflect_rays_serial
                f64 = [np.ascontiguousarray(x, dtype=np.float64) for x in (p, d, n, ng)]
                fn(*f64, keep, pos, eps, orig, r)
                out.append((orig, r, pix[keep], refl_w[keep], layers[keep], "reflection"))
            return out
        nlen = _norm(n)[:, None]
        n = np.divide(n, nlen, out=ng.copy(), where=nlen > 1e-12)
        dn = np.einsum("ij,ij->i", d, n)
        nf = np.where((dn < 0)[:, None], n, -n)  # shading normal facing the incoming ray
        cos_i = np.abs(dn)
        kr = np.full(p.shape[0], mat.reflectivity)
        refl_w = a * w * kr
        if mat.transmission > 0:
            entering = np.einsum("ij,ij->i", d, ng) < 0
            eta = np.where(entering, 1.0 / mat.ior, mat.ior)
            k = 1.0 - eta**2 * (1.0 - cos_i**2)
            tir = k < 0
            cos_t = np.sqrt(np.maximum(k, 0.0))
            t_dir = eta[:, None] * d + (eta * cos_i - cos_t)[:, None] * nf  # Snell's law
            F = schlick(
                cos_i, cos_t, np.where(entering, 1.0, mat.ior), np.where(entering, mat.ior, 1.0)
            )
            F[tir] = 1.0  # total internal reflection
            refl_w = refl_w + a * w * mat.transmission * F
            wt = a * w * mat.transmission * (1.0 - F)
            keep = wt > thr
            if np.any(keep):
                td = t_dir[keep]
                td /= _norm(td)[:, None]
                ngk = ng[keep]
                cos = np.einsum("ij,ij->i", td, ngk)
                cos[cos == 0] = -1e-12  # grazing: go through
                orig, _ = offset_origins(p[keep], td, ngk, cos, eps)
                out.append((orig, td, pix[keep], wt[keep], layers[keep], "refraction"))
        keep = refl_w > thr
        if np.any(keep):
            dk, nk, ngk = d[keep], nf[keep], ng[keep]
            r = dk - 2.0 * np.einsum("ij,ij->i", dk, nk)[:, None] * nk  # d - 2 (d.n) n
            # A shading normal can send r below the surface: reflect about the face then.
            incoming_side = -np.sign(np.einsum("ij,ij->i", dk, ngk))
            bad = np.sign(np.einsum("ij,ij->i", r, ngk)) != incoming_side
            if np.any(bad):
                gb = ngk[bad]
                r[bad] = dk[bad] - 2.0 * np.einsum("ij,ij->i", dk[bad], gb)[:, None] * gb
            r /= _norm(r)[:, None]
            cos = np.einsum("ij,ij->i", r, ngk)
            cos = np.where(cos == 0, 1e-12 * np.where(incoming_side == 0, 1.0, incoming_side), cos)
            orig, _ = offset_origins(p[keep], r, ngk, cos, eps)
            out.append((orig, r, pix[keep], refl_w[keep], layers[keep], "reflection"))
        return out


def _facing(camera: Any, points: Any) -> NDArray:
    """Unit normals of camera-facing discs: towards the eye (the view direction reversed
    for a parallel camera)."""
    if camera.parallel_projection:
        return np.tile(-camera.direction, (points.n_points, 1))
    v = camera.position[None, :] - points.centers
    n = np.sqrt(np.einsum("ij,ij->i", v, v))[:, None]
    return np.divide(v, n, out=np.tile(-camera.direction, (points.n_points, 1)), where=n > 0)


def _primitive_colors(obj: Any, local: NDArray, along: NDArray | None) -> NDArray | None:
    """Scalar colours of spheres or discs (per point) or tubes (per vertex, linear along
    each segment), ``None`` without scalar colouring."""
    if obj.colors is None:
        return None
    if along is None:
        return obj.colors[local]
    seg = obj.segments[local]
    a = along[:, None]
    return (1.0 - a) * obj.colors[seg[:, 0]] + a * obj.colors[seg[:, 1]]


def _accumulate(out: NDArray, pix: NDArray, values: NDArray, *, unique: bool) -> None:
    """``out[pix] += values``, also where ``pix`` repeats (several rays of one pixel)."""
    if unique:
        out[pix] += values
        return
    n = out.shape[0]
    for c in range(out.shape[1]):
        out[:, c] += np.bincount(pix, weights=values[:, c], minlength=n)


def specular_per_view(
    points: NDArray,
    normals: NDArray,
    views: NDArray,
    lights: Sequence[Light],
    material: Material,
    *,
    model: str = "phong",
    blinn_scale: float = 4.0,
    visibility: Sequence[NDArray | None] | None = None,
) -> NDArray[np.float64]:
    """The specular terms summed over lights, with one view vector per point.

    The terms of docs/model.md, "The colour of a point".

    :func:`vislight.shade` takes one eye; a secondary ray's viewer is its own
    origin (``v = -d``). This evaluates the same formulas (``S`` for Phong or
    Blinn-Phong, ``f_att``, ``f_spot``, ``S = 0`` where ``n.l <= 0``) with
    ``views`` given per point; ``tests/test_raytrace.py`` holds it to
    :func:`vislight.shade_terms` where the views share one eye.

    Examples
    --------
    >>> import numpy as np
    >>> from vislight import PointLight, Material
    >>> from vislight.renderers.raytrace import specular_per_view
    >>> p, n = np.zeros((1, 3)), np.array([[0.0, 0, 1]])
    >>> specular_per_view(p, n, n, [PointLight((0, 0, 5))], Material()).round(3).tolist()
    [[0.3, 0.3, 0.3]]
    """
    kept = [x for x in lights if not isinstance(x, AmbientLight)]
    vis = None
    if visibility is not None:
        vis = [
            None if v is None else light.shadow_factor(v)
            for light, v in zip(lights, visibility, strict=True)
            if not isinstance(light, AmbientLight)
        ]
    _, ws = light_weights(
        points, normals, kept, views=views, shininess=material.shininess, model=model,
        blinn_scale=blinn_scale, visibility=vis,
    )  # fmt: skip
    ls = np.array([x.matrix[2] for x in kept]).reshape(-1, 3)
    return ws @ (material.specular * ls)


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


def raytrace(
    plotter: Any,
    lighting: Lighting | Light | Sequence[Light],
    *,
    max_depth: int = 3,
    samples: int = 1,
    shadows: bool = True,
    min_weight: float = 1e-3,
    seed: int = 0,
    alpha: bool = False,
    encoding: str = "linear",
    threads: int | None = None,
    progress: bool | None = None,
    size: tuple[int, int] | None = None,
    record_rays: bool = False,
    spectral: bool = True,
    scale: int = 1,
    overlays: bool = True,
) -> RenderResult:
    """Ray-trace a PyVista plotter's whole window: the local model plus global terms.

    Every renderer of the window (subplots) is traced in its viewport with its own
    camera and background (docs/model.md, "The colour of a point", plus "Global
    terms"); meshes with their textures, points as spheres or camera-facing discs,
    tubes as cylinders. The GL pipeline's 2D layer (scalar bars, text, legends, the
    axes widget) and the 3D props the tracer does not trace (volumes, plain lines,
    edges) are composited from VTK's own rendering (:mod:`vislight.plots.overlays`), so the
    figure is the GL figure plus the global effects.

    Parameters
    ----------
    plotter : pyvista.Plotter
        Its renderers' visible props, cameras, viewports, window size and backgrounds.
    lighting : Lighting, Light or sequence of Light
        The lights and model choices (a bare light list uses :class:`Lighting`'s defaults).
    max_depth : int
        Deepest secondary ray (primary = depth 0); 0 gives the local model (with shadows).
    samples : int
        Rays per pixel: 1 samples the pixel centre (as VTK does); more are stratified
        and jittered with ``seed``, and averaged in linear RGB.
    shadows : bool
        Hard shadows for the lights whose ``shadows`` is on (one ray per light and point).
    min_weight : float
        Secondary rays whose path weight is below this are not traced.
    seed : int
        Seed of the jitter (the output is the same for the same seed).
    alpha : bool
        Add a 4th channel: the fraction of samples that hit a surface (and, in
        :attr:`RenderResult.image`, the overlays' coverage).
    encoding : {"linear", "srgb"}
        Encoding of :attr:`RenderResult.image` and the default of ``save``.
    threads : int, optional
        Worker threads over blocks of pixels; by default 2 when a second core is free,
        else 1 (:func:`default_threads`). The image is the same either way.
    progress : bool, optional
        Show a tqdm progress bar (default: on a terminal, for 1M rays or more).
    size : (int, int), optional
        ``(width, height)``: render as if the window had this size (its 2D actors too).
    record_rays : bool
        Keep every batch of rays cast (for benchmarks replaying them through Embree).
    spectral : bool
        Spectrally exact direct light (issue 6) for meshes whose material or lights
        carry a spectrum: each (light, material) pair's products are integrated once
        (:func:`vislight.spectral.effective_lights`); ``False`` uses the componentwise
        RGB products. Meshes coloured by scalars always use RGB.
    scale : int
        Resolution beyond the window: ``scale`` times its pixels, the same figure (the
        overlays magnified as PyVista's ``screenshot(scale=...)`` magnifies them).
    overlays : bool
        Composite the GL layers (``False``: the traced image only).

    Returns
    -------
    RenderResult
        ``.image`` (with the overlays), ``.linear`` (traced, without them), ``.layers``,
        ``.stats`` (ray counts by kind, seconds by phase) and ``.save(path)``.

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> pl = pv.Plotter(off_screen=True, window_size=(40, 30))
    >>> _ = pl.add_mesh(pv.Sphere())
    >>> res = vl.raytrace(pl, vl.Lighting([vl.PointLight((0, 0, 5))]), max_depth=0)
    >>> res.image.shape, res.stats["rays"]["primary"]
    ((30, 40, 3), 1200)
    """
    from vislight.plots.overlays import gl_layer, overlay_layer
    from vislight.plots.scene import Window

    t0 = time.perf_counter()
    if isinstance(lighting, Light) or (
        isinstance(lighting, Sequence) and not isinstance(lighting, str | bytes)
    ):
        lighting = Lighting(lighting)
    if not isinstance(lighting, Lighting):
        raise TypeError(f"lighting must be a Lighting or lights, got {lighting!r}")
    if encoding not in ENCODINGS:
        raise ValueError(f"encoding must be one of {ENCODINGS}, got {encoding!r}")
    _check_int(max_depth, "max_depth", 0)
    _check_int(samples, "samples", 1)
    scale = _check_int(scale, "scale", 1)
    if not isinstance(overlays, bool):
        raise TypeError(f"overlays must be True or False, got {overlays!r}")
    check_open_plotter(plotter)
    if not hasattr(plotter, "renderer") or not hasattr(plotter, "window_size"):
        raise TypeError(f"plotter must be a pyvista.Plotter, got {type(plotter).__name__}")
    old_size = tuple(int(v) for v in plotter.window_size)
    if size is not None:
        size = as_size(size, "size")
    w_out, h_out = old_size if size is None else size
    check_image_memory(w_out * scale, h_out * scale, "raytrace")  # before any allocation
    if size is not None:
        plotter.window_size = list(size)
    try:
        window = Window.from_plotter(plotter, interpolation=lighting.interpolation)
        _warn_departures(plotter, overlays)
        t_scene = time.perf_counter() - t0
        width, height = window.size
        out: NDArray | None = None  # the image, allocated unless one renderer fills it
        parts: list[RenderResult] = []
        for i, scene in enumerate(window.scenes):
            x0, y0, w, h = window.pixel_box(i, scale)
            if scene.is_empty:
                img = scene.background_image(w, h)
                if alpha:
                    img = np.concatenate([img, np.zeros((h, w, 1))], axis=-1)
            else:
                tracer = Tracer(
                    scene,
                    lighting,
                    max_depth=max_depth,
                    shadows=shadows,
                    min_weight=min_weight,
                    spectral=spectral,
                )
                part = tracer.render(
                    samples=samples,
                    seed=seed,
                    alpha=alpha,
                    threads=threads,
                    progress=progress,
                    size=(w, h),
                    record_rays=record_rays,
                )
                parts.append(part)
                img = part.linear
            full = (x0, y0, w, h) == (0, 0, width * scale, height * scale)
            if out is None and full and len(window.scenes) == 1:
                out = img  # the one renderer fills the window: its image is the figure
                continue
            if out is None:
                out = np.zeros((height * scale, width * scale, 4 if alpha else 3))
            hh, ww = min(h, out.shape[0] - y0), min(w, out.shape[1] - x0)
            out[y0 : y0 + hh, x0 : x0 + ww] = img[:hh, :ww]
        if out is None:
            out = np.zeros((height * scale, width * scale, 4 if alpha else 3))
        t1 = time.perf_counter()
        layers = []
        if overlays:
            layers = [
                layer
                for layer in (
                    gl_layer(plotter, window, lighting, scale=scale),
                    overlay_layer(plotter, window, scale=scale),
                )
                if layer is not None
            ]
        else:
            gl_props = [name for sc in window.scenes for name in sc.gl_props]
            if gl_props:
                import warnings

                from vislight.core.diagnostics import ApproximationWarning

                warnings.warn(
                    f"{', '.join(gl_props)}: not traced and, with overlays=False, not drawn "
                    "(plain lines, wireframes, volumes come from the GL layer)",
                    ApproximationWarning,
                    stacklevel=2,
                )
        t_overlays = time.perf_counter() - t1
    finally:
        if size is not None:
            plotter.window_size = list(old_size)
    stats = _merge_stats(parts)
    stats["size"] = (width * scale, height * scale)
    stats["renderers"] = len(window.scenes)
    stats["layers"] = len(layers)
    stats["seconds"]["scene"] = t_scene
    stats["seconds"]["overlays"] = t_overlays
    stats["seconds"]["total"] = time.perf_counter() - t0
    rays = None
    if record_rays:
        rays = [r for p in parts for r in (p.rays or [])]
    return RenderResult(
        out, stats, encoding=encoding, rays=rays, backend="raytrace", layers=layers
    )


def _merge_stats(parts: Sequence[RenderResult]) -> dict[str, Any]:
    """The stats of several renderers' traces: counts and times summed."""
    if len(parts) == 1:
        return dict(parts[0].stats)
    stats: dict[str, Any] = {
        "rays": {k: 0 for k in KINDS},
        "shadow_skipped": 0,
        "seconds": {},
        "max_weight": {},
    }
    for key in ("triangles", "spheres", "discs", "segments"):
        stats[key] = 0
    for p in parts:
        ps = p.stats
        for k, v in ps["rays"].items():
            stats["rays"][k] = stats["rays"].get(k, 0) + v
        stats["shadow_skipped"] += ps["shadow_skipped"]
        for k, v in ps["seconds"].items():
            stats["seconds"][k] = stats["seconds"].get(k, 0.0) + v
        for k, v in ps["max_weight"].items():
            stats["max_weight"][k] = max(stats["max_weight"].get(k, 0.0), v)
        for key in ("triangles", "spheres", "discs", "segments"):
            stats[key] += ps[key]
        for key in ("samples", "max_depth", "threads"):
            stats[key] = ps[key]
    if not parts:
        stats["seconds"] = {"build": 0.0, "trace": 0.0}
    return stats


def _warn_departures(plotter: Any, overlays: bool) -> None:
    """Name what the plotter's actors ask for that the tracer does not draw, once each."""
    from vislight.core.diagnostics import WarnOnce
    from vislight.plots.actors import actor_departures

    warn = WarnOnce()
    for ren in plotter.renderers:
        for index, actor in enumerate(ren.GetActors()):
            if not actor.GetVisibility() or actor.GetProperty() is None:
                continue
            for problem in actor_departures(
                actor, index, backend="raytrace", renderer=ren, edges=not overlays
            ):
                warn(problem, stacklevel=4)
