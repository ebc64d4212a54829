"""Shadow rays: which lights reach the hits (docs/model.md, "Shadows")."""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import NDArray

from vislight.kernel.specification import (
    pack_lights,
    surface_inputs,
)
from vislight.rays.optics import offset_origins
from vislight.renderers.raytrace import options
from vislight.renderers.raytrace.options import _kernels
from vislight.shadows.visibility import light_samples


class ShadowRays:
    """Shadow rays from the hits to the lights (a part of :class:`Tracer`)."""

    def _visibility_compiled(
        self, p, n, ng, lights, casting, eye, views, bary, counts, two_sided=None, front=None
    ) -> list:
        """The shadow factors of :meth:`_visibility` for lights without a size, from the
        compiled passes of :mod:`._kernels`: where each light reaches a front face
        (the light kernel's ``front``, in the frame it shades in), a ray from the
        terminator-corrected start, ``eps`` off the face, stopping short of a point light,
        cast into Embree as it is made (or, when the rays are recorded, written into
        float32 buffers and cast in one ``occluded`` query), and ``1 - s (1 - V)`` per
        light and point. ``front``: where each point's face is front-facing to its ray
        (the light kernel's ``front_facing``; ``None``: the ``n.v`` rule). Returns one
        ``(N,)`` factor (or ``None``) per non-ambient light of ``lights``."""
        geo = self.geometry
        t0 = time.perf_counter()
        kern = _kernels()
        par = self._parallel is None
        npts = p.shape[0]
        two_sided = bool(self.lighting.two_sided if two_sided is None else two_sided)
        g = surface_inputs(p, n, eye, views, two_sided, front)  # as the light kernel takes them
        P, N, V, eye_mode, escale = g.P, g.N, g.V, g.eye_mode, g.escale
        LP = pack_lights([lights[i] for i in casting])
        K = LP.shape[0]
        from vislight.rays import rtc

        terminator = bary is not None and options.TERMINATOR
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
                P, N, NG, V, eye_mode, escale, two_sided, g.ff, LP, terminator, prim, u, v,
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
                P, N, V, eye_mode, escale, two_sided, g.ff, LP, front, reach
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
                    P, N, NG, V, eye_mode, escale, two_sided, g.ff, LP, front, pos, terminator,
                    prim,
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
        return [found.get(i) for i, x in enumerate(lights) if x.kind != "ambient"]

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
        if batches and bary is not None and options.TERMINATOR:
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
