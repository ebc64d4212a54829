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
  each step one compiled pass over the rays (:mod:`._kernels`: camera rays,
  Embree's queries, hit data, shadow rays, mirror rays, accumulation; numpy with
  ``VISLIGHT_NO_NUMBA=1``), no Python loop per ray; scenes of opaque, lit triangle
  meshes without textures, scalar colours or glass, under lights without a size, in one
  compiled pass per image instead (:func:`._kernels.frame`, each pixel's whole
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
import sys
import threading
import time

import numpy as np
from numpy.typing import NDArray

from vislight.core.validate import as_size
from vislight.plots.textures import modulate
from vislight.rays.threads import default_threads, sample_offsets
from vislight.renderers.raytrace.camera import CameraRays
from vislight.renderers.raytrace.counts import _Counts
from vislight.renderers.raytrace.frame import OnePassFrame
from vislight.renderers.raytrace.options import _CENTRE, _NO_BG, _NO_VALUES, _kernels, _numpy_form
from vislight.renderers.raytrace.preparation import Prepared, _check_int
from vislight.renderers.raytrace.secondary import SecondaryRays
from vislight.renderers.raytrace.shadow import ShadowRays
from vislight.renderers.raytrace.surface import (
    SurfaceShading,
    _primitive_alpha,
    _primitive_colors,
)
from vislight.renderers.registry import check_image_memory
from vislight.renderers.result import RenderResult


class Tracer(Prepared, CameraRays, SurfaceShading, ShadowRays, SecondaryRays, OnePassFrame):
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
        if self.scene.uniform_background:  # one colour: a view, not an image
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
        fused = None if record_rays else self._fused_inputs()
        # Colour and coverage apart: the colour is the image without a copy when no alpha
        # channel is asked for. The one-pass frame writes every pixel of its first sample
        # (no zeros needed); the wavefront adds each sample.
        start = np.empty if fused is not None and jobs else np.zeros
        acc = start((last - first, 3))
        acc_cov = start(last - first)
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
            if (  # an image or a gradient behind: opaque where it is drawn
                getattr(self.scene, "background_alpha", None) is not None
                or getattr(self.scene, "background_opaque", False)
            ):
                under = self.scene.background_coverage(w, h).reshape(-1)[first:last]
                acc_cov = acc_cov + (1.0 - acc_cov) * under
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

    # --- one wavefront per depth ------------------------------------------
    def _trace(self, o: NDArray, d: NDArray, bg: NDArray, counts: _Counts):
        """Trace primary rays ``o, d`` (one per pixel of ``bg``); returns colour and coverage."""
        n = o.shape[0]
        out = np.zeros((n, 3))
        pix = np.arange(n)
        weight = np.ones(n)
        depth = 0
        layers = np.zeros(n, dtype=np.int64)
        # Coverage as GL's alpha: 1 less what the camera ray carries past every surface
        # straight through translucent ones (the weight of the straight-through rays that
        # meet nothing; straight-through rays are those with one layer per depth; a sphere
        # point sprite's discarded fragment is such a layer, of alpha 0).
        uncovered = np.zeros(n)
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
                straight = miss & (layers == depth)
                np.add.at(uncovered, pix[straight], weight[straight])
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
                gone = order[: starts[1]]
                straight = gone[layers[gone] == depth]
                np.add.at(uncovered, pix[straight], weight[straight])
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
        return out, np.clip(1.0 - uncovered, 0.0, 1.0)

    def _shade_hits(
        self, o, d, t, prim, u, v, pix, weight, layers, depth, primary, out, counts,
        groups=None, unique=None,
    ) -> list[tuple]:  # fmt: skip
        """Shade the hit points of one wavefront into ``out``; return the child rays.

        ``groups``: ``(object, rows)`` of the hits on each object; by default every row is
        a hit, grouped here. ``unique``: no pixel twice in ``pix`` (default: ``primary``).
        Hits GL would not have drawn (outside a sphere point's sprite, its far side) get
        alpha 0: the ray passes through them, and the pixel is covered only if it meets
        something drawn (the coverage of :meth:`_trace`)."""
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
            sprite = None  # (point, normal, inside) of VTK's sphere impostor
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
                if getattr(mesh, "impostor", False):
                    sprite = self._sprites(mesh, pr - geo.first[mi], o[sel], ds, ps, ns, primary)
            t0 = time.perf_counter()
            if mesh.lighting:
                lights, material, _ = self.shading[mi]
                bary = None if flat or not geo.curved[mi] else (pr, us, vs)
                # the point and normal shaded (VTK's sprite for a camera ray on a sphere
                # point; the secondary rays leave from the hit itself)
                sp, sn = (ps, ns) if sprite is None else sprite[:2]
                # a triangle's face decides two-sided lighting, as gl_FrontFacing (its
                # winding's normal against the ray; the one-pass frame's test, term by term)
                front = None
                if mesh_kind:
                    front = ds[:, 0] * ngs[:, 0] + ds[:, 1] * ngs[:, 1] + ds[:, 2] * ngs[:, 2] < 0
                local = self._local(
                    sp, sn, sn if sn is not ns else ngs, ds, lights, material, colors, primary,
                    counts, bary=bary, two_sided=None if sprite is None else False, front=front,
                )  # fmt: skip
            else:
                mat = mesh.material
                if colors is None:
                    local = np.broadcast_to(mat.ambient + mat.diffuse, ps.shape)
                else:  # VTK unlit: (k_a + k_d) c
                    local = (mat.ambient_coefficient + mat.diffuse_coefficient) * colors
            if getattr(mesh, "texture", None) is not None:  # VTK: lit colour * texel
                local = modulate(local, mesh.texture.sample(self._tcoords(mesh, mi, pr, us, vs)))
            # Per-hit opacity (mapped alpha times the actor's): blended as a constant is.
            alpha = (
                self._alpha(mesh, mi, pr, us, vs)
                if mesh_kind
                else _primitive_alpha(mesh, pr - geo.first[mi])
            )
            if sprite is not None and not sprite[2].all():  # outside the sprite's disc
                inside = sprite[2]
                alpha = np.where(inside, float(mesh.opacity) if alpha is None else alpha, 0.0)
            scale = float(mesh.opacity)
            if alpha is not None:
                local = alpha[:, None] * local
                scale = 1.0
            # Shading time, less the shadow rays cast from inside it (counted apart).
            counts.seconds["shade"] += time.perf_counter() - t0 - counts.pending_shadow
            counts.pending_shadow = 0.0
            w = weight[sel]
            px = pix[sel]
            if unique and local.shape[0] == px.shape[0] and not _numpy_form():
                kern = _kernels()
                fn = kern.accumulate if self._parallel is None else kern.accumulate_serial
                fn(out, px, scale, w, np.ascontiguousarray(local, np.float64))
            elif local.shape[0] == px.shape[0] and not _numpy_form():
                _kernels().accumulate_repeated(
                    out, px, np.arange(px.shape[0]), scale, w,
                    np.ascontiguousarray(local, np.float64), _NO_BG, False,
                )  # fmt: skip
            else:
                _accumulate(out, px, (scale * w)[:, None] * local, unique=primary)
            children += self._spawn(mesh, ps, ds, ns, ngs, px, w, layers[sel], depth, alpha=alpha)
        return children


def _accumulate(out: NDArray, pix: NDArray, values: NDArray, *, unique: bool) -> None:
    """``out[pix] += values``, also where ``pix`` repeats (several rays of one pixel)."""
    if unique:
        out[pix] += values
        return
    n = out.shape[0]
    for c in range(out.shape[1]):
        out[:, c] += np.bincount(pix, weights=values[:, c], minlength=n)
