"""The one-pass frame: the scenes whose every pixel's path is traced in one compiled pass
(:func:`vislight.renderers.raytrace._kernels.frame`), the wavefront's image bit for bit."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from vislight.kernel.specification import (
    pack_lights,
    specular_exponent,
    surface_inputs,
)
from vislight.rays.threads import sample_offsets
from vislight.renderers.raytrace import options
from vislight.renderers.raytrace.options import _CENTRE, _kernels, _numpy_form
from vislight.shadows.visibility import light_samples


class OnePassFrame:
    """The inputs and the call of the one-pass frame (a part of :class:`Tracer`)."""

    def _fused_inputs(self) -> tuple | None:
        """What :func:`._kernels.frame` needs of the scene, or ``None`` where the
        scene asks for more than it does (then the wavefront of :meth:`_trace` traces).

        It traces triangle meshes that are opaque and lit, without textures, with or
        without scalar colours (VTK's colour texture, colours per point or per cell:
        :func:`_color_mode`; not interpolated scalars the lookup table maps at each hit),
        of materials without transmission (mirrors: one ray per path), lit by
        lights without a size and ambient lights without occlusion, through an Embree
        scene of :mod:`.rtc`, with the compiled passes. Packed once per tracer: per object
        its flags, material rows and light rows (those of :meth:`_local`: the same values
        the wavefront hands the light kernel).
        """
        if hasattr(self, "_fused_cache") and options.FUSED:
            return self._fused_cache
        self._fused_cache = None
        geo = self.geometry
        if (
            not options.FUSED
            or _numpy_form()
            or not hasattr(geo.scene, "handle")
            or not geo.meshes
        ):
            return None
        flat_all = self.lighting.interpolation == "flat"
        objs, cast, texels = [], None, 0
        for mi, mesh in enumerate(geo.meshes):
            if geo.kinds[mi] != "mesh" or not mesh.lighting or mesh.translucent:
                return None
            if getattr(mesh, "texture", None) is not None:
                return None
            mode = _color_mode(mesh)
            if mode is None:
                return None
            lights, material, _ = self.shading[mi]
            if mesh.material.transmission != 0:  # the global terms: the mesh's own, as _spawn
                return None
            if any(x.kind == "ambient" and x.occlusion for x in lights):
                return None  # ambient occlusion: the wavefront's _local computes A
            kept = [i for i, x in enumerate(lights) if x.kind != "ambient"]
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
            tex = mesh.color_texture if mode == 1 else None
            rows, width = (0, 0) if tex is None else tex.shape[:2]
            if mode:  # scalar colours replace the colour, coefficients kept (as _local)
                amb = np.full(3, material.ambient_coefficient)
                dif = np.full(3, material.diffuse_coefficient)
            else:
                amb, dif = material.ambient, material.diffuse
            objs.append((
                (not flat, (not flat) and geo.curved[mi] and options.TERMINATOR,
                 mesh.material.is_global, mode, texels, width, rows),
                (float(mesh.opacity), float(mesh.material.reflectivity),
                 specular_exponent(self.lighting.model, material.shininess,
                                   self.lighting.blinn_scale)),
                amb, dif, material.specular, la,
                pack_lights([lights[i] for i in kept]),
                np.array([lights[i].matrix[1] for i in kept]).reshape(-1, 3),
                np.array([lights[i].matrix[2] for i in kept]).reshape(-1, 3),
                [float(lights[i].shadow_factor(0.0)) for i in kept],
            ))  # fmt: skip
            if tex is not None:
                texels += rows * width
        if len({o[6].shape[0] for o in objs}) != 1:
            return None
        f64 = np.float64
        self._fused_cache = (
            np.array([o[0] for o in objs], np.int64),
            np.array([o[1] for o in objs], f64),
            *(np.ascontiguousarray(np.stack([o[i] for o in objs]), f64) for i in range(2, 9)),
            np.array(cast, np.bool_),
            np.array([o[9] for o in objs], f64).reshape(len(objs), -1),
            *_color_arrays(geo, [o[0][3] for o in objs]),
        )  # fmt: skip
        return self._fused_cache

    def _fused(self, packed, w, h, first, last, jobs, block, samples, seed, threads, bg, acc,
               acc_cov, total, bar) -> None:  # fmt: skip
        """Trace pixels ``first:last`` with :func:`._kernels.frame` (the whole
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
        obj, objf, amb, dif, spe, la, lp, ld, ls, cast, factor, pcol, ccol, tex = packed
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
                   pcol, ccol, tex, self.lighting.model == "blinn-phong",
                   bool(self.lighting.two_sided), float(geo.eps), self.min_weight,
                   self.max_depth, s > 0, acc[a:b], acc_cov[a:b], tally,
                   maxw)  # fmt: skip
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


def _color_mode(mesh: Any) -> int | None:
    """How :meth:`.SurfaceShading._colors` colours a mesh's hits, as
    :func:`._kernels_jit._hit_color` takes it: 0 no scalar colours, 1 VTK's colour
    texture, 2 colours per point, 3 per triangle; ``None`` where the lookup table maps
    interpolated scalars at each hit (VTK's own call: the wavefront)."""
    if mesh.point_colors is None and mesh.cell_colors is None:
        return 0
    if getattr(mesh, "color_texture", None) is not None:
        return 1
    if mesh.point_scalars is not None:
        return None
    return 2 if mesh.point_colors is not None else 3


def _color_arrays(geo: Any, modes: list[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The one-pass frame's scalar colours of meshes of colour ``modes`` (:func:`_color_mode`):
    per point of every mesh its colour texture coordinates (mode 1) or colour (2), per
    triangle its colour (3), and the colour textures' RGB texels row by row (mode 1, in
    mesh order); each ``(0, 3)`` where no mesh needs it."""
    f64 = np.float64
    pcol, ccol, tex = np.zeros((0, 3)), np.zeros((0, 3)), [np.zeros((0, 3))]
    if 1 in modes or 2 in modes:
        pcol = np.zeros((geo.points.shape[0], 3))
    if 3 in modes:
        ccol = np.zeros((geo.tris.shape[0], 3))
    for mi, mode in enumerate(modes):
        mesh = geo.meshes[mi]
        if mode == 1:
            a = geo.point_offsets[mi]
            pcol[a : a + mesh.points.shape[0], :2] = mesh.color_tcoords
            tex.append(np.asarray(mesh.color_texture, f64)[..., :3].reshape(-1, 3))
        elif mode == 2:
            a = geo.point_offsets[mi]
            pcol[a : a + mesh.points.shape[0]] = mesh.point_colors
        elif mode == 3:
            ccol[geo.tri_offsets[mi] : geo.tri_offsets[mi + 1]] = mesh.cell_colors
    return pcol, ccol, np.ascontiguousarray(np.concatenate(tex), f64)
