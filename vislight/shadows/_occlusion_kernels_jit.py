"""Numba kernels of :mod:`vislight.shadows.occlusion`: ambient occlusion rays from numba.

The numba source: :mod:`vislight.shadows.occlusion` calls the front
:mod:`vislight.shadows._occlusion_kernels`, which runs the run functions
(:func:`_point_run`, :func:`_frame_rows`) compiled ahead of time at install
(:mod:`vislight.rays.aot`) and imports this module, and numba, only where that build is
missing or cannot run them.

:func:`point_occlusion` estimates ``A`` at given points (the data function and the
per-vertex variant); :func:`frame_occlusion` is the shader backend's per-pixel pass: the
surface under each pixel exactly as the shadow pass finds it (the rasteriser's triangle
or Embree's first hit, :func:`vislight.shadows._kernels.surface_at`), then ``S``
occlusion rays over the hemisphere of its shading normal, or the per-vertex values
interpolated at the pixel's barycentrics for meshes drawn per vertex. Embree is called
from inside the loops (:mod:`vislight.rays.rtc`). docs/model.md, "Ambient occlusion".

numba caches each kernel keyed on this file alone: after editing only the inlined
helpers (``vislight/shadows/_kernels.py``, ``vislight/rays/_optics_jit.py``,
``vislight/rays/rtc.py``) in a working tree, delete this module's cache.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from vislight.rays import rtc
from vislight.rays._optics_jit import offset_origin
from vislight.shadows._kernels import pixel_ray, ray_triangle, surface_at
from vislight.shadows._kernels_jit import segment_meets_box

__all__ = ["frame_occlusion", "point_occlusion"]

#: Rays per point are counted against this to say "nothing in reach".
_FAR = 1e30


@njit(cache=True, inline="always")
def _free_box(ox, oy, oz, d0, d1, d2, reach, boxes, own, eps):
    """Whether the segment misses every box (grown by ``eps``) but box ``own`` (a mesh
    that cannot occlude this point: -1 for none)."""
    for b in range(boxes.shape[0]):
        if b != own and segment_meets_box(ox, oy, oz, d0, d1, d2, reach, boxes, b, eps):
            return False
    return True


# inlined: a kernel compiled ahead of time calls no other numba function (whose Embree
# calls numba would link as it compiled them, where the build has no Embree)
@njit(cache=True, inline="always")
def occlusion_at(scene, args, f, u, addr, n0, n1, n2, g0, g1, g2, o0, o1, o2, loc, dist,
                 center, eps, boxes, own):  # fmt: skip
    """``A`` at one point: the fraction of the ``S = loc.shape[0]`` directions (local
    frame, ``z`` the unit shading normal ``n``) whose ray meets nothing within ``dist``.

    The frame is Duff et al.'s basis around ``n``; a direction below the face (``d.g <=
    0``, ``g`` the face normal on ``n``'s side) is mirrored about the face, as a reflected
    ray is. Each ray starts from the shadow rays' origin ``o`` (terminator-corrected on
    smooth curved meshes) offset ``eps`` off the face (:func:`offset_origin`) and reaches
    ``dist - t`` (docs/model.md, "Ambient occlusion", "Self-intersection"). A ray that
    meets no box of a mesh that could occlude it (``own``: the point's own mesh where it
    cannot) is unoccluded without a query.
    """
    S = loc.shape[0]
    sign = 1.0 if n2 >= 0.0 else -1.0
    aa = -1.0 / (sign + n2)
    bb = n0 * n1 * aa
    e10, e11, e12 = 1.0 + sign * n0 * n0 * aa, sign * bb, -sign * n0
    e20, e21, e22 = bb, sign + n1 * n1 * aa, -n1
    if g0 * n0 + g1 * n1 + g2 * n2 < 0.0:
        g0, g1, g2 = -g0, -g1, -g2
    seen = 0
    for q in range(S):
        x, y, z = loc[q, 0], loc[q, 1], loc[q, 2]
        d0 = x * e10 + y * e20 + z * n0
        d1 = x * e11 + y * e21 + z * n1
        d2 = x * e12 + y * e22 + z * n2
        cos = d0 * g0 + d1 * g1 + d2 * g2
        if cos <= 0.0:  # below the face: mirrored about it
            d0 -= 2.0 * cos * g0
            d1 -= 2.0 * cos * g1
            d2 -= 2.0 * cos * g2
            cos = -cos
        ox, oy, oz, t = offset_origin(o0, o1, o2, d0, d1, d2, g0, g1, g2, cos, eps)
        reach = min(dist - t, _FAR)
        if reach <= 0.0:
            seen += 1
            continue
        if _free_box(ox, oy, oz, d0, d1, d2, reach, boxes, own, eps):
            seen += 1
            continue
        rtc.set_single(f, u, ox - center[0], oy - center[1], oz - center[2], d0, d1, d2, reach)
        rtc.occluded1(scene, addr, args)
        if f[rtc._TFAR] >= 0.0:
            seen += 1
    return seen / S


@njit(cache=True)
def _point_run(run, runs, scene, args, N, G, Og, loc, dist, center, eps, boxes, home, out):
    f, u, addr = rtc.single()
    n = N.shape[0]
    for k in range(run, n, runs):
        n0, n1, n2 = N[k, 0], N[k, 1], N[k, 2]
        length = np.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        if not length > 0.5:
            out[k] = 1.0  # no normal: no hemisphere (the ambient term as it is)
            continue
        n0, n1, n2 = n0 / length, n1 / length, n2 / length
        out[k] = occlusion_at(scene, args, f, u, addr, n0, n1, n2, G[k, 0], G[k, 1], G[k, 2],
                              Og[k, 0], Og[k, 1], Og[k, 2], loc, dist, center, eps, boxes,
                              home[k])  # fmt: skip


@njit(parallel=True, cache=True)
def point_occlusion(scene, args, N, G, Og, loc, dist, center, eps, boxes, home, out):
    """``A`` at every point ``k``: shading normal ``N[k]``, face normal ``G[k]``, ray
    origin ``Og[k]`` (world); ``home[k]`` the mesh whose box is skipped (-1: none).
    Points are dealt out to :data:`vislight.rays.rtc._RUNS` runs on every core."""
    runs = rtc._RUNS
    for run in prange(runs):
        _point_run(np.int64(run), runs, scene, args, N, G, Og, loc, dist, center, eps, boxes,
                   home, out)  # fmt: skip


@njit(cache=True, inline="always")
def _bilinear(grid, tp, p0, p1, p2):
    """``A`` at world point ``p`` from a plane's texel grid: ``tp`` holds the grid's start
    in ``grid``, its node counts, origin ``(s0, t0)``, spacing, axes ``e1``, ``e2`` (and
    normal); bilinear between the four nodes around ``p`` (clamped to the grid)."""
    off, ns, nt, s0, t0, hh = int(tp[0]), int(tp[1]), int(tp[2]), tp[3], tp[4], tp[5]
    x = ((p0 * tp[6] + p1 * tp[7] + p2 * tp[8]) - s0) / hh
    y = ((p0 * tp[9] + p1 * tp[10] + p2 * tp[11]) - t0) / hh
    x = min(max(x, 0.0), ns - 1.0)
    y = min(max(y, 0.0), nt - 1.0)
    i = min(int(x), ns - 2)
    j = min(int(y), nt - 2)
    fx = x - i
    fy = y - j
    r0 = off + j * ns + i
    r1 = r0 + ns
    low = grid[r0] + fx * (grid[r0 + 1] - grid[r0])
    high = grid[r1] + fx * (grid[r1 + 1] - grid[r1])
    return low + fy * (high - low)


@njit(cache=True)
def _frame_rows(run, runs, scene, args, inv, w, h, center, geom_base, tris, pts, vn, fn,
                mesh_of_tri, smooth_mesh, curved, eye, parallel, two_sided, raster, ray_boxes,
                loc, dist, eps, boxes, free, convex, centroid, vA, mode, tgrid, tparam, tex,
                blocks, col, out):  # fmt: skip
    f, u, addr = rtc.single()
    has_raster = raster.shape[0] > 0
    for i in range(run, h, runs):
        for j in range(w):
            r = i * w + j
            a0, a1, a2, d0, d1, d2, length = pixel_ray(inv, w, h, r)
            in_box = not has_raster
            for b in range(ray_boxes.shape[0]):
                if (ray_boxes[b, 0] <= j <= ray_boxes[b, 1]
                        and ray_boxes[b, 2] <= i <= ray_boxes[b, 3]):  # fmt: skip
                    in_box = True
            if not in_box:
                t = raster[r]
                if t < 0:
                    continue  # the background: A stays 1
                bu, bv = ray_triangle(a0, a1, a2, d0, d1, d2, t, tris, pts)
            else:
                rtc.set_single(f, u, a0 - center[0], a1 - center[1], a2 - center[2],
                               d0, d1, d2, length)  # fmt: skip
                rtc.intersect1(scene, addr, args)
                g = u[rtc._GEOM]
                if g == rtc._INVALID:
                    continue
                t = geom_base[g] + u[rtc._PRIM]
                bu, bv = np.float64(f[rtc._U]), np.float64(f[rtc._V])
            home = mesh_of_tri[t]
            how = mode[home]
            a = -1.0
            S = surface_at(t, bu, bv, tris, pts, vn, fn, mesh_of_tri, smooth_mesh, curved,
                           eye, parallel, d0, d1, d2, two_sided)  # fmt: skip
            nx, ny, nz = S[3], S[4], S[5]
            if how == 1:  # per vertex, interpolated at the barycentrics, on the outer side
                ia, ib, ic = tris[t, 0], tris[t, 1], tris[t, 2]
                if nx * vn[ia, 0] + ny * vn[ia, 1] + nz * vn[ia, 2] > 0.0:
                    a = vA[ia] + bu * (vA[ib] - vA[ia]) + bv * (vA[ic] - vA[ia])
            elif how == 2:  # per texel of the plane's grid, on the grid's side
                tp = tparam[home]
                if nx * tp[12] + ny * tp[13] + nz * tp[14] > 0.0:
                    a = _bilinear(tgrid, tp, S[0], S[1], S[2])
            if a < 0.0:
                nl = np.sqrt(nx * nx + ny * ny + nz * nz)
                if not nl > 0.5:
                    continue
                nx, ny, nz = nx / nl, ny / nl, nz / nl
                own = -1
                if free[home]:
                    own = home  # a plane cannot hide its own sky
                elif convex[home]:
                    ta = tris[t, 0]
                    side = ((centroid[home, 0] - pts[ta, 0]) * nx
                            + (centroid[home, 1] - pts[ta, 1]) * ny
                            + (centroid[home, 2] - pts[ta, 2]) * nz)  # fmt: skip
                    if side < 0.0:
                        own = home  # a convex body's outer side: not its own occluder
                a = occlusion_at(scene, args, f, u, addr, nx, ny, nz, S[6], S[7], S[8],
                                 S[9], S[10], S[11], loc, dist, center, eps, boxes,
                                 own)  # fmt: skip
            if tex.shape[0]:
                q = np.rint(np.float32(a) * np.float32(255.0))
                tex[((i * blocks + col // 4) * w + j) * 4 + col % 4] = np.uint8(q)
            else:
                out[r] = a


@njit(parallel=True, cache=True)
def frame_occlusion(scene, args, inv, w, h, center, geom_base, tris, pts, vn, fn, mesh_of_tri,
                    smooth_mesh, curved, eye, parallel, two_sided, raster, ray_boxes, loc, dist,
                    eps, boxes, free, convex, centroid, vA, mode, tgrid, tparam, tex, blocks,
                    col, out):  # fmt: skip
    """``A`` at the surface point under every pixel of a ``w`` x ``h`` viewport.

    The pixel's triangle as in :func:`vislight.shadows._kernels.frame_visibility`
    (``raster``, or Embree's first hit inside ``ray_boxes``), its point, normals and
    origin (:func:`surface_at`), then per the mesh's ``mode``: 0, rays
    (:func:`occlusion_at`); 1, the per-vertex values ``vA`` (indexed by point)
    interpolated at the barycentrics; 2 (planes), the plane's texel grid (``tgrid``,
    ``tparam``: :func:`_bilinear`); the cached values where the pixel sees the side they
    were computed for (the vertex normals', the grid's), rays elsewhere (two-sided back
    faces).
    Writes ``rint(255 A)`` into channel ``col`` of the texture bytes ``tex``
    (``(H, blocks, W, 4)``, as the shadow pass), or ``A`` into ``out`` (``W H``,
    row 0 at the bottom) where ``tex`` is empty; the background is left as it is.
    """
    runs = min(h, rtc._RUNS)
    for run in prange(runs):
        _frame_rows(np.int64(run), runs, scene, args, inv, w, h, center, geom_base, tris, pts,
                    vn, fn, mesh_of_tri, smooth_mesh, curved, eye, parallel, two_sided, raster,
                    ray_boxes, loc, dist, eps, boxes, free, convex, centroid, vA, mode, tgrid,
                    tparam, tex, blocks, col, out)  # fmt: skip
