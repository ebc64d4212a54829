"""Numba kernels of :mod:`vislight.shadows.visibility`: the surface under a pixel, its shadow rays.

:func:`frame_visibility` is the shader backend's whole shadow pass in one compiled loop
over the pixels, Embree called from inside it (:mod:`vislight.rays.rtc`):
the ray through the pixel centre and its hit, the point with its shading and face
normals, the two-sided flip and Hanika's terminator-corrected origin
(:func:`surface_at`), and per light the light kernel's reach
(:func:`vislight.kernel.compiled.one`), the (sampled) shadow rays with their offsets off the
surface and lengths (:func:`light_frame`, :func:`sample_ray`), the exact culling by the
occluders' boxes (:func:`meets_boxes`) and the occlusion query. No per-pixel arrays are
made between the steps. :func:`light_rays` makes the same shadow rays as arrays, for
points given by the caller (:func:`vislight.shadows.visibility.sampled_visibility`: the ray tracer
and :func:`vislight.shadows.visibility.visibility`). The formulas are those of
:meth:`vislight.rays.embree.Geometry.hit_data`,
:meth:`~vislight.rays.embree.Geometry.shadow_origins`,
:func:`vislight.rays.optics.offset_origins` and
:func:`vislight.shadows.visibility.cone_directions` (docs/model.md, "Shadows", "Self-intersection",
"Lights with a size"); ``tests/test_shadows.py`` holds the frame kernel to those numpy
forms, pixel for pixel.

numba caches each kernel next to this file, keyed on this file alone: the kernels inline
the light kernel (``vislight/kernel/compiled.py``), the ray-origin offset
(``vislight/rays/_optics_jit.py``) and Embree's queries
(``vislight/rays/rtc.py``), so after editing only those files in a working
tree, delete ``vislight/shadows/__pycache__/_kernels_jit.*`` (an install replaces every file
and so every cache).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from vislight.kernel.compiled import one
from vislight.rays import _rtc_jit, rtc  # noqa: F401  (_rtc_jit: Embree's queries known to numba)
from vislight.rays._optics_jit import offset_origin

__all__ = ["frame_visibility", "light_rays"]


@njit(cache=True, inline="always")
def surface_at(t, uu, vv, tris, pts, vn, fn, mesh_of_tri, smooth_mesh, curved, eye, parallel,
               v0, v1, v2, two_sided):  # fmt: skip
    """The point on triangle ``t`` at barycentrics ``(uu, vv)``: ``(P, N, G, O)``.

    ``P`` from the float64 corners, ``N`` the interpolated vertex normal (face normal
    ``G`` on flat meshes), turned to face the viewer on back faces when ``two_sided``,
    and ``O`` Hanika's terminator-corrected shadow-ray origin on curved smooth meshes:
    ``P' = P - sum_X w_X min(0, (P - X).n_X) n_X`` (``max(0, h)`` where flipped)
    (docs/model.md, "Interpolation", "Self-intersection"). Returned as 12 floats.
    """
    a, b, c = tris[t, 0], tris[t, 1], tris[t, 2]
    m = mesh_of_tri[t]
    smooth = smooth_mesh[m]
    p0 = pts[a, 0] + uu * (pts[b, 0] - pts[a, 0]) + vv * (pts[c, 0] - pts[a, 0])
    p1 = pts[a, 1] + uu * (pts[b, 1] - pts[a, 1]) + vv * (pts[c, 1] - pts[a, 1])
    p2 = pts[a, 2] + uu * (pts[b, 2] - pts[a, 2]) + vv * (pts[c, 2] - pts[a, 2])
    g0, g1, g2 = fn[t, 0], fn[t, 1], fn[t, 2]
    if smooth:
        n0 = vn[a, 0] + uu * (vn[b, 0] - vn[a, 0]) + vv * (vn[c, 0] - vn[a, 0])
        n1 = vn[a, 1] + uu * (vn[b, 1] - vn[a, 1]) + vv * (vn[c, 1] - vn[a, 1])
        n2 = vn[a, 2] + uu * (vn[b, 2] - vn[a, 2]) + vv * (vn[c, 2] - vn[a, 2])
    else:
        n0, n1, n2 = g0, g1, g2
    if parallel:
        front = -(g0 * v0 + g1 * v1 + g2 * v2)
    else:
        front = g0 * (eye[0] - p0) + g1 * (eye[1] - p1) + g2 * (eye[2] - p2)
    flip = two_sided and front < 0.0
    if flip:
        n0, n1, n2 = -n0, -n1, -n2
    o0, o1, o2 = p0, p1, p2
    if smooth and curved[m]:
        w0 = 1.0 - uu - vv
        for x in range(3):
            q = a if x == 0 else (b if x == 1 else c)
            wx = w0 if x == 0 else (uu if x == 1 else vv)
            h = (p0 - pts[q, 0]) * vn[q, 0] + (p1 - pts[q, 1]) * vn[q, 1]
            h += (p2 - pts[q, 2]) * vn[q, 2]
            h = max(h, 0.0) if flip else min(h, 0.0)
            h *= wx
            o0 -= h * vn[q, 0]
            o1 -= h * vn[q, 1]
            o2 -= h * vn[q, 2]
    return p0, p1, p2, n0, n1, n2, g0, g1, g2, o0, o1, o2


@njit(cache=True)
def light_frame(a0, a1, a2, dist, g0, g1, g2, distant, radius, cos_sun, basis):
    """Per point and light, from the light kernel's ``l = (a0, a1, a2)`` and distance
    ``d`` (:func:`vislight.kernel.compiled.one`: the one definition of both): the cone's
    ``cos(theta_max)`` (``asin(r / d)`` of a spherical light, the sun's half-angle, 1 for
    a point), Duff et al.'s orthonormal basis around ``l`` (``basis``: only samples off
    the axis need it) and the face normal turned to the light's side. 16 floats."""
    if distant:
        cmax = cos_sun
    else:
        cmax = 1.0
        if radius > 0.0:
            s = min(radius / dist, 1.0)
            cmax = np.sqrt(max(0.0, 1.0 - s * s))
    e10 = e11 = e12 = e20 = e21 = e22 = 0.0
    if basis:
        sign = 1.0 if a2 >= 0.0 else -1.0
        aa = -1.0 / (sign + a2)
        bb = a0 * a1 * aa
        e10, e11, e12 = 1.0 + sign * a0 * a0 * aa, sign * bb, -sign * a0
        e20, e21, e22 = bb, sign + a1 * a1 * aa, -a1
    side = g0 * a0 + g1 * a1 + g2 * a2
    if side < 0.0:
        g0, g1, g2 = -g0, -g1, -g2
    return a0, a1, a2, dist, cmax, e10, e11, e12, e20, e21, e22, g0, g1, g2, 0.0, 0.0


@njit(cache=True)
def sample_ray(fr_i, phi_i, S, F, p0, p1, p2, o0, o1, o2, distant, radius, eps):
    """Sample ``i`` of a light's cone from a point (``F``: :func:`light_frame`): origin
    ``eps`` off the face on the light's side (mostly along the ray), direction, length
    (short of the light) and ``below`` (behind the receiver's own plane). 8 values."""
    a0, a1, a2, dist, cmax = F[0], F[1], F[2], F[3], F[4]
    g0, g1, g2 = F[11], F[12], F[13]
    if S == 1:
        d0, d1, d2 = a0, a1, a2
    else:
        ct = 1.0 - fr_i * (1.0 - cmax)
        st = np.sqrt(max(0.0, 1.0 - ct * ct))
        cx = st * np.cos(phi_i)
        cy = st * np.sin(phi_i)
        d0 = cx * F[5] + cy * F[8] + ct * a0
        d1 = cx * F[6] + cy * F[9] + ct * a1
        d2 = cx * F[7] + cy * F[10] + ct * a2
    cos = d0 * g0 + d1 * g1 + d2 * g2
    below = S > 1 and cos <= 0.0
    ox, oy, oz, t = offset_origin(o0, o1, o2, d0, d1, d2, g0, g1, g2, cos, eps)
    if distant:
        reach = 1e30
    elif radius > 0.0:
        c = (d0 * a0 + d1 * a1 + d2 * a2) * dist
        disc = max(radius * radius - dist * dist + c * c, 0.0)
        reach = c - np.sqrt(disc) - t - eps
    else:
        # stop short of the light itself; a lifted origin is nearer or farther
        lift = (o0 - p0) * d0 + (o1 - p1) * d1 + (o2 - p2) * d2
        reach = dist - t - eps - lift
    return ox, oy, oz, d0, d1, d2, max(reach, 0.0), below


@njit(cache=True, inline="always")
def planar_of(planar, mesh):
    """Whether mesh ``mesh`` is planar (only the first ``planar.size`` meshes are known)."""
    return mesh < planar.shape[0] and planar[mesh]


@njit(cache=True, inline="always")
def segment_meets_box(ox, oy, oz, d0, d1, d2, reach, boxes, b, eps):
    """Whether the segment ``o + t d``, ``0 <= t <= reach``, meets box ``b`` of ``boxes``
    (``(M, 2, 3)``: lower and upper corners) grown by ``eps``: the slab test."""
    t_in = 0.0
    t_out = reach
    for c in range(3):
        o_c = ox if c == 0 else (oy if c == 1 else oz)
        d_c = d0 if c == 0 else (d1 if c == 1 else d2)
        lo = boxes[b, 0, c] - eps
        hi = boxes[b, 1, c] + eps
        if d_c == 0.0:
            if o_c < lo or o_c > hi:
                t_out = -1.0
        else:
            ta = (lo - o_c) / d_c
            tb = (hi - o_c) / d_c
            if ta > tb:
                ta, tb = tb, ta
            t_in = max(t_in, ta)
            t_out = min(t_out, tb)
    return t_in <= t_out


@njit(cache=True)
def meets_boxes(ox, oy, oz, d0, d1, d2, reach, boxes, planar, home, eps):
    """Whether the segment meets the bounding box (grown by ``eps``) of a mesh that could
    hide the light; a planar mesh cannot hide a light from its own points (``home``)."""
    for b in range(boxes.shape[0]):
        if b == home and planar[b]:
            continue
        if segment_meets_box(ox, oy, oz, d0, d1, d2, reach, boxes, b, eps):
            return True
    return False


@njit(cache=True)
def _light_rays_run(run, runs, idx, P, G, Og, lp, distant, radius, cos_sun, fr, phi, center,
                    eps, home, boxes, planar, o32, d32, t32, below, need):  # fmt: skip
    """Run ``run`` of :func:`light_rays`: points ``run, run + runs, ...`` of ``idx``, their
    rays written into ``o32``, ``d32``, ``t32``, ``below``, ``need`` (rows ``kk S ...``)."""
    n = idx.shape[0]
    S = fr.shape[0]
    for kk in range(run, n, runs):
        k = idx[kk]
        p0, p1, p2 = P[k, 0], P[k, 1], P[k, 2]
        ps = max(max(abs(p0), abs(p1)), abs(p2))
        lk = one(lp, p0, p1, p2, ps, 0.0, 0.0, 0.0, False, 0.0, 0.0, 0.0, False, 0.0, False)
        F = light_frame(lk[0], lk[1], lk[2], lk[3], G[k, 0], G[k, 1], G[k, 2], distant, radius,
                        cos_sun, S > 1)  # fmt: skip
        for i in range(S):
            r = kk * S + i
            ox, oy, oz, d0, d1, d2, reach, low = sample_ray(
                fr[i], phi[i], S, F, P[k, 0], P[k, 1], P[k, 2], Og[k, 0], Og[k, 1], Og[k, 2],
                distant, radius, eps,
            )  # fmt: skip
            o32[r, 0] = ox - center[0]
            o32[r, 1] = oy - center[1]
            o32[r, 2] = oz - center[2]
            d32[r, 0] = d0
            d32[r, 1] = d1
            d32[r, 2] = d2
            t32[r] = reach
            below[r] = low
            if not low:
                need[r] = meets_boxes(ox, oy, oz, d0, d1, d2, reach, boxes, planar, home[k], eps)


@njit(parallel=True, cache=True)
def light_rays(idx, P, G, Og, lp, distant, radius, cos_sun, fr, phi, center, eps, home, boxes,
               planar):  # fmt: skip
    """Shadow rays of one light from points ``idx``: ``samples = fr.size`` per point.

    Sample ``i`` of the cone towards the light (axis ``l``, half-angle ``theta_max``):
    ``cos(theta) = 1 - fr[i] (1 - cos(theta_max))``, azimuth ``phi[i]`` (the spiral of
    :func:`vislight.shadows.visibility.cone_directions`). ``theta_max``: ``asin(r / d)`` of a
    spherical light (``radius``), the sun's half-angle (``cos_sun``), 0 for one sample;
    ``l`` and the distance from the light kernel (``lp``: the light's packed row).
    Origins are ``eps`` off the face on the light's side (mostly along the ray),
    relative to ``center`` (Embree's frame), float32. Returns origins, directions,
    lengths, ``below`` (a sample behind the receiver's own plane: hidden by it) and
    ``need``: whether the ray meets the bounding box (``boxes``, ``(M, 2, 3)``, grown by
    ``eps``) of a mesh that could hide the light, so that Embree must trace it; a planar
    mesh (``planar``) cannot hide a light from its own points (``home``: the mesh of each
    point, -1 for none). A ray that meets no such box is unoccluded: exact culling.
    """
    n = idx.shape[0]
    S = fr.shape[0]
    o32 = np.empty((n * S, 3), np.float32)
    d32 = np.empty((n * S, 3), np.float32)
    t32 = np.empty(n * S, np.float32)
    below = np.zeros(n * S, np.bool_)
    need = np.zeros(n * S, np.bool_)
    runs = min(n, rtc._RUNS)
    for run in prange(runs):
        _light_rays_run(np.int64(run), runs, idx, P, G, Og, lp, distant, radius, cos_sun, fr,
                        phi, center, eps, home, boxes, planar, o32, d32, t32, below,
                        need)  # fmt: skip
    return o32, d32, t32, below, need


@njit(cache=True, inline="always")
def pixel_ray(inv, w, h, r):
    """The ray through the centre of pixel ``r`` (row-major, row 0 at the bottom) of a
    ``w`` x ``h`` viewport: near point, unit direction and length to the far plane.

    Pixel ``(i, j)``'s normalised device coordinates ``x = 2 (j + 1/2) / w - 1``,
    ``y = 2 (i + 1/2) / h - 1`` at depths -1 (near plane) and 1 (far plane), mapped back
    through ``inv`` (the inverse composite projection matrix): the ray runs from the near
    to the far point, as the rasteriser clips.
    """
    i = r // w
    j = r - i * w
    x = 2.0 * (j + 0.5) / w - 1.0
    y = 2.0 * (i + 0.5) / h - 1.0
    # near (z = -1) and far (z = 1) points, homogeneous division (no allocation)
    hn = inv[3, 0] * x + inv[3, 1] * y - inv[3, 2] + inv[3, 3]
    hf = inv[3, 0] * x + inv[3, 1] * y + inv[3, 2] + inv[3, 3]
    a0 = (inv[0, 0] * x + inv[0, 1] * y - inv[0, 2] + inv[0, 3]) / hn
    a1 = (inv[1, 0] * x + inv[1, 1] * y - inv[1, 2] + inv[1, 3]) / hn
    a2 = (inv[2, 0] * x + inv[2, 1] * y - inv[2, 2] + inv[2, 3]) / hn
    s0 = (inv[0, 0] * x + inv[0, 1] * y + inv[0, 2] + inv[0, 3]) / hf - a0
    s1 = (inv[1, 0] * x + inv[1, 1] * y + inv[1, 2] + inv[1, 3]) / hf - a1
    s2 = (inv[2, 0] * x + inv[2, 1] * y + inv[2, 2] + inv[2, 3]) / hf - a2
    length = np.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
    return a0, a1, a2, s0 / length, s1 / length, s2 / length, length


#: Pixels along a side of a tile: the unit the frame kernel classifies (and hands out).
TILE = 8


@njit(cache=True, inline="always")
def _unproject(inv, x, y, z, C, q):
    """Row ``q`` of ``C``: the world point at normalised device coordinates ``(x, y, z)``;
    whether it lies in front of the eye (``w > 0``)."""
    hw = inv[3, 0] * x + inv[3, 1] * y + inv[3, 2] * z + inv[3, 3]
    if not hw > 0.0:
        return False
    for r in range(3):
        C[q, r] = (inv[r, 0] * x + inv[r, 1] * y + inv[r, 2] * z + inv[r, 3]) / hw
    return True


@njit(cache=True, inline="always")
def _put(vis, tex, r, w, col, blocks, value):
    """The visibility of light column ``col`` at pixel ``r``: into ``vis`` ``(W H, L)``
    (float32) or, where ``tex`` is given, as the texture's byte (``(H, blocks, W, 4)``:
    column ``col`` in block ``col // 4``, component ``col % 4``; ``rint(255 V)`` in
    float32, as :meth:`vislight.renderers.shader.ShaderHandle` quantises)."""
    if tex.shape[0]:
        i = r // w
        j = r - i * w
        q = np.rint(np.float32(value) * np.float32(255.0))
        tex[((i * blocks + col // 4) * w + j) * 4 + col % 4] = np.uint8(q)
    else:
        vis[r, col] = value


@njit(cache=True)
def _frame_run(run, runs, scene, args, inv, w, h, center, geom_base, tris, pts, vn, fn,
               mesh_of_tri, smooth_mesh, curved, eye, parallel, two_sided, LP, cols,
               distant, pos, radius, cos_sun, fr, phi, n_s, eps, boxes, planar, convex,
               centroid, depths, map_kind, map_frame, need_facing, raster, zbuf, ray_boxes,
               tiles, vis, covered, reached, tex, blocks):  # fmt: skip
    """The rows of tiles ``run``, ``run + runs``, ... of :func:`frame_visibility` (its
    parallel loop calls this compiled function: the loop's own compilation stays
    small)."""
    K = LP.shape[0]
    tw = (w + TILE - 1) // TILE
    th = (h + TILE - 1) // TILE
    margin = 32.0 * eps
    has_raster = raster.shape[0] > 0
    f, u, addr = rtc.single()
    C = np.empty((8, 3))
    state = np.zeros(max(K, 1), np.int64)
    for tile in range(tw * ((th - run + runs - 1) // runs)):  # tile rows run, run + runs...
        ti = run + (tile // tw) * runs
        tj = tile % tw
        i0 = ti * TILE
        i1 = min(h, i0 + TILE)
        j0 = tj * TILE
        j1 = min(w, j0 + TILE)
        rays_here = not has_raster
        for b in range(ray_boxes.shape[0]):
            if (ray_boxes[b, 0] < j1 and ray_boxes[b, 1] >= j0 and ray_boxes[b, 2] < i1
                    and ray_boxes[b, 3] >= i0):  # fmt: skip
                rays_here = True
        for k in range(K):
            state[k] = 0
        if tiles and not rays_here:
            any_cov = False
            plain = True
            home = -2
            zlo = np.inf
            zhi = -np.inf
            last = -1
            for i in range(i0, i1):
                for j in range(j0, j1):
                    t = raster[i * w + j]
                    if t < 0:
                        continue
                    z = zbuf[i * w + j]
                    zlo = min(zlo, z)
                    zhi = max(zhi, z)
                    if t == last:
                        continue
                    last = t
                    any_cov = True
                    m = mesh_of_tri[t]
                    if smooth_mesh[m] and curved[m]:
                        plain = False
                    home = m if home == -2 or home == m else -1
            if not any_cov:
                continue  # the background: nothing to shade
            if plain:
                own = home >= 0 and planar_of(planar, home)
                tile_skip = home if own else -1
                xa = 2.0 * (j0 + 0.5) / w - 1.0
                xb = 2.0 * (j1 - 0.5) / w - 1.0
                ya = 2.0 * (i0 + 0.5) / h - 1.0
                yb = 2.0 * (i1 - 0.5) / h - 1.0
                dz = 1e-9 + 1e-9 * (zhi - zlo)
                front = True
                for q in range(8):
                    x = xa if q & 1 == 0 else xb
                    y = ya if q & 2 == 0 else yb
                    z = zlo - dz if q & 4 == 0 else zhi + dz
                    front = front and _unproject(inv, x, y, z, C, q)
                settled = front
                for k in range(K):
                    # where the pixels themselves are not asked (Gouraud), a blocked
                    # tile is left to them: 1 stays outside the light's reach there
                    if front and n_s[k] == 1:
                        state[k] = tile_verdict(depths, k, map_kind[k], C, pos,
                                                map_frame, depths.shape[3], tile_skip,
                                                margin, 32.0 * eps)  # fmt: skip
                        if state[k] == 2 and not need_facing:
                            state[k] = 0
                    if state[k] == 0:
                        settled = False
                    elif state[k] == 2:
                        for i in range(i0, i1):
                            for j in range(j0, j1):
                                if raster[i * w + j] >= 0:
                                    _put(vis, tex, i * w + j, w, cols[k], blocks, 0.0)
                if settled:
                    continue
        for i in range(i0, i1):
            for j in range(j0, j1):
                r = i * w + j
                a0, a1, a2, d0, d1, d2, length = pixel_ray(inv, w, h, r)
                in_box = not has_raster
                for b in range(ray_boxes.shape[0]):
                    if (ray_boxes[b, 0] <= j <= ray_boxes[b, 1]
                            and ray_boxes[b, 2] <= i <= ray_boxes[b, 3]):  # fmt: skip
                        in_box = True
                if not in_box:
                    t = raster[r]
                    if t < 0:  # the background
                        if covered.shape[0]:
                            covered[r] = False
                        continue
                    bu, bv = ray_triangle(a0, a1, a2, d0, d1, d2, t, tris, pts)
                else:
                    rtc.set_single(f, u, a0 - center[0], a1 - center[1], a2 - center[2],
                                   d0, d1, d2, length)  # fmt: skip
                    rtc.intersect1(scene, addr, args)
                    g = u[rtc._GEOM]
                    if g == rtc._INVALID:
                        if covered.shape[0]:
                            covered[r] = False
                        continue
                    t = geom_base[g] + u[rtc._PRIM]
                    bu, bv = np.float64(f[rtc._U]), np.float64(f[rtc._V])
                if covered.shape[0]:
                    covered[r] = True
                S = surface_at(t, bu, bv, tris, pts, vn, fn, mesh_of_tri, smooth_mesh,
                               curved, eye, parallel, d0, d1, d2, two_sided)  # fmt: skip
                p0, p1, p2 = S[0], S[1], S[2]
                nx, ny, nz = S[3], S[4], S[5]
                ps = max(max(abs(p0), abs(p1)), abs(p2))
                n_ok = nx * nx + ny * ny + nz * nz > 0.25
                home = mesh_of_tri[t]
                own = planar_of(planar, home)  # a plane: not its own caster
                # a convex mesh: not its own caster for rays leaving its outer side
                hull = not own and convex[home]
                if hull:
                    ta = tris[t, 0]
                    g0, g1, g2 = fn[t, 0], fn[t, 1], fn[t, 2]
                    side = ((centroid[home, 0] - pts[ta, 0]) * g0
                            + (centroid[home, 1] - pts[ta, 1]) * g1
                            + (centroid[home, 2] - pts[ta, 2]) * g2)  # fmt: skip
                    if side > 0.0:
                        g0, g1, g2 = -g0, -g1, -g2
                for k in range(K):
                    if state[k] != 0:
                        continue
                    lk = one(LP[k], p0, p1, p2, ps, nx, ny, nz, n_ok, 0.0, 0.0, 0.0, False,
                             0.0, not need_facing)  # fmt: skip
                    ok = lk[8] if need_facing else lk[7]
                    if reached.shape[0]:
                        reached[r, cols[k]] = ok
                    if not ok:
                        continue
                    F = light_frame(lk[0], lk[1], lk[2], lk[3], S[6], S[7], S[8],
                                    distant[k], radius[k], cos_sun[k], n_s[k] > 1)  # fmt: skip
                    seen = 0
                    for q in range(n_s[k]):
                        ox, oy, oz, e0, e1, e2, reach, low = sample_ray(
                            fr[k, q], phi[k, q], n_s[k], F, p0, p1, p2, S[9], S[10],
                            S[11], distant[k], radius[k], eps,
                        )  # fmt: skip
                        if low:
                            continue
                        skip = home if own else -1
                        if hull and map_kind[k] != 0:
                            above = ((ox - pts[ta, 0]) * g0 + (oy - pts[ta, 1]) * g1
                                     + (oz - pts[ta, 2]) * g2)  # fmt: skip
                            # the ray leaves the plane at an angle (sin > 1e-3) and, to a
                            # point light, ends beyond it
                            lit = e0 * g0 + e1 * g1 + e2 * g2 > 1e-3
                            if not distant[k]:
                                up = ((pos[k, 0] - pts[ta, 0]) * g0
                                      + (pos[k, 1] - pts[ta, 1]) * g1
                                      + (pos[k, 2] - pts[ta, 2]) * g2)  # fmt: skip
                                lit = lit and up > eps
                            if above > 0.0 and lit:
                                skip = home
                        verdict = map_verdict(depths, k, map_kind[k], ox, oy, oz, pos,
                                              map_frame, depths.shape[3], skip,
                                              margin)  # fmt: skip
                        if verdict == 1:
                            seen += 1
                            continue
                        if verdict == 2:
                            continue
                        if not meets_boxes(ox, oy, oz, e0, e1, e2, reach, boxes, planar,
                                           home, eps):  # fmt: skip
                            seen += 1
                            continue
                        rtc.set_single(f, u, ox - center[0], oy - center[1], oz - center[2],
                                       e0, e1, e2, reach)  # fmt: skip
                        rtc.occluded1(scene, addr, args)
                        if f[rtc._TFAR] >= 0.0:
                            seen += 1
                    _put(vis, tex, r, w, cols[k], blocks, seen / n_s[k])


@njit(parallel=True, cache=True)
def frame_visibility(scene, args, inv, w, h, center, geom_base, tris, pts, vn, fn,
                     mesh_of_tri, smooth_mesh, curved, eye, parallel, two_sided, LP, cols,
                     distant, pos, radius, cos_sun, fr, phi, n_s, eps, boxes, planar, convex,
                     centroid, depths, map_kind, map_frame, need_facing, raster, zbuf, ray_boxes,
                     tiles, vis, covered, reached, tex, blocks):  # fmt: skip
    """Visibility of the lights at the surface point under every pixel, in one pass.

    Per pixel: the ray through its centre (:func:`pixel_ray`) and the triangle under it
    (``raster``, :func:`rasterize`'s triangle per pixel, met by the ray at
    :func:`ray_triangle`; or Embree's first hit, ``rtcIntersect1``, where ``raster`` is
    empty or the pixel lies in one of ``ray_boxes``, ``(x0, x1, y0, y1)`` inclusive), the
    point, normals and terminator-corrected origin (:func:`surface_at`); per
    shadow-casting light ``k`` (column ``cols[k]``): the light kernel's ``reach``/``front``
    (:func:`vislight.kernel.compiled.one`, the packed row ``LP[k]``) and, where the light
    reaches the shaded side, ``n_s[k]`` shadow rays (:func:`light_frame`,
    :func:`sample_ray`), each decided by the light's maps where it has them
    (``map_kind[k]``, :func:`map_verdict`: free, or covered by nearer casters) or
    culled by the occluders' boxes (:func:`meets_boxes`), the rest cast with
    ``rtcOccluded1``. Writes ``vis`` (``(W H, L)``, the fraction of unhidden samples;
    left as it is where no ray is needed) or the texture bytes ``tex`` (:func:`_put`),
    ``covered`` and ``reached``.

    With ``tiles``, only what a renderer needs is computed: the visibility where the
    light reaches the shaded side (``covered`` and ``reached`` are not written). The
    pixels go by tiles of :data:`TILE` x :data:`TILE`; a tile of rasterised pixels on
    meshes without a terminator-corrected origin is bounded by the hull of its corner
    pixel rays between its least and greatest depth (``zbuf``), and a light whose maps
    decide every ray from that hull (:func:`tile_verdict`) is settled for the whole
    tile: nothing to do where every ray is free, 0 at its pixels where every ray is
    blocked. The same arithmetic as :func:`pixel_ray`, :func:`surface_at` and
    :func:`light_rays` with Embree's queries between them (docs/model.md, "Shadows",
    "Self-intersection", "Lights with a size").
    """
    runs = min((h + TILE - 1) // TILE, rtc._RUNS)
    for run in prange(runs):
        # np.int64: the loop index is typed unsigned in one of numba's passes, and a
        # second signature would compile the whole pass twice
        _frame_run(np.int64(run), runs, scene, args, inv, w, h, center, geom_base, tris, pts,
                   vn, fn, mesh_of_tri, smooth_mesh, curved, eye, parallel, two_sided, LP, cols,
                   distant, pos, radius, cos_sun, fr, phi, n_s, eps, boxes, planar, convex,
                   centroid, depths, map_kind, map_frame, need_facing, raster, zbuf, ray_boxes,
                   tiles, vis, covered, reached, tex, blocks)  # fmt: skip


@njit(cache=True)
def clip_polygon(poly, nxt, k, a, b, sign):
    """Clip the polygon ``poly[:k]`` (rows of coordinates) to the half-space
    ``x_a + sign x_b >= 0`` (Sutherland-Hodgman), in place; returns its new corner count.
    ``nxt`` is scratch of ``poly``'s shape (room for ``k + 1`` corners)."""
    kk = 0
    for e in range(k):
        p0 = poly[e]
        p1 = poly[(e + 1) % k]
        d0 = p0[a] + sign * p0[b]
        d1 = p1[a] + sign * p1[b]
        if d0 >= 0.0:
            for r in range(poly.shape[1]):
                nxt[kk, r] = p0[r]
            kk += 1
        if (d0 >= 0.0) != (d1 >= 0.0):
            s = d0 / (d0 - d1)
            for r in range(poly.shape[1]):
                nxt[kk, r] = p0[r] + s * (p1[r] - p0[r])
            kk += 1
    for e in range(kk):
        for r in range(poly.shape[1]):
            poly[e, r] = nxt[e, r]
    return kk


# --- light-space maps: which casters a direction from the light can meet -------------
#: Texels along a side of a light map's face (a cube map around a point light, one
#: orthographic grid across a distant light).
MAP_SIZE = 256


@njit(cache=True, inline="always")
def _light_coords(kind, q0, q1, q2, pos, k, frame, size):
    """A point in light ``k``'s map: face, grid coordinates (texel units), depth, and
    whether it lies strictly inside its face's pyramid (a distant grid: always).

    Point maps: the cube face of the direction from the light (its largest component;
    ties to the lower axis), ``(v_b / z + 1) size / 2`` and ``(v_c / z + 1) size / 2``,
    and ``z``, the coordinate along the face's axis (``s v_a``); face -2 at the light.
    Distant maps: face 0, ``(x - lox) scale`` and ``(y - loy) scale`` of the point's
    projection on ``e1``, ``e2``, and ``p . w`` (``w``: the direction the light travels,
    ``frame[k, 9:12]``). Larger depths lie farther from the light along the same ray.
    """
    if kind == 1:
        v0, v1, v2 = q0 - pos[k, 0], q1 - pos[k, 1], q2 - pos[k, 2]
        a0, a1, a2 = abs(v0), abs(v1), abs(v2)
        if a0 >= a1 and a0 >= a2:
            axis, z, x, y, neg = 0, a0, v1, v2, v0 < 0.0
        elif a1 >= a2:
            axis, z, x, y, neg = 1, a1, v2, v0, v1 < 0.0
        else:
            axis, z, x, y, neg = 2, a2, v0, v1, v2 < 0.0
        if not z > 0.0:
            return -2, 0.0, 0.0, 0.0, False
        return (2 * axis + (1 if neg else 0), (x / z + 1.0) * (size / 2.0),
                (y / z + 1.0) * (size / 2.0), z, z > abs(x) and z > abs(y))  # fmt: skip
    x = q0 * frame[k, 0] + q1 * frame[k, 1] + q2 * frame[k, 2]
    y = q0 * frame[k, 3] + q1 * frame[k, 4] + q2 * frame[k, 5]
    depth = q0 * frame[k, 9] + q1 * frame[k, 10] + q2 * frame[k, 11]
    return 0, (x - frame[k, 6]) * frame[k, 8], (y - frame[k, 7]) * frame[k, 8], depth, True


@njit(cache=True, inline="always")
def map_texel(k, kind, ox, oy, oz, pos, frame, size):
    """The texel of light ``k``'s map that holds the ray from ``(ox, oy, oz)`` towards
    the light, and the point's depth from the light there: ``(face, j, i, depth)``
    (:func:`_light_coords`; a point map's texel clamped to its face, face -1 outside a
    distant grid: no caster projects there; face -2: no texel, the point at the light).
    """
    face, gx, gy, depth, _ = _light_coords(kind, ox, oy, oz, pos, k, frame, size)
    if face < 0:
        return -2, 0, 0, 0.0
    i = int(np.floor(gx))
    j = int(np.floor(gy))
    if kind == 1:
        return face, min(size - 1, max(0, j)), min(size - 1, max(0, i)), depth
    if i < 0 or j < 0 or i >= size or j >= size:
        return -1, 0, 0, depth
    return 0, j, i, depth


@njit(cache=True, inline="always")
def nearest_other(depths, k, face, j, i, skip):
    """The least depth of a caster in texel ``(face, j, i)`` of light ``k``'s maps but
    mesh ``skip``'s (:func:`light_depths`: the nearest mesh, and the next one)."""
    if depths[k, 2, face, j, i] == skip:
        return depths[k, 3, face, j, i]
    return depths[k, 1, face, j, i]


@njit(cache=True, inline="always")
def map_verdict(depths, k, kind, ox, oy, oz, pos, frame, size, skip, margin):
    """A hard shadow ray from ``(ox, oy, oz)`` towards light ``k`` by its maps alone
    (:func:`light_depths`): 1 unoccluded for sure (every caster in its texel but mesh
    ``skip``, the receiver's own planar or convex mesh, lies deeper than the origin by
    more than ``margin``: the segment to the light is nearer than all of them), 2
    occluded for sure (the texel is covered by casters whose every point there lies
    nearer the light than the origin by more than ``margin``), 0 unknown (Embree must
    answer). The margin grows by ``1e-6`` of the depth: the maps' float32 rounding."""
    if kind == 0:
        return 0
    face, j, i, depth = map_texel(k, kind, ox, oy, oz, pos, frame, size)
    if face == -1:
        return 1
    if face < 0:
        return 0
    tol = margin + 1e-6 * abs(depth)  # the maps hold float32 depths
    if depth < nearest_other(depths, k, face, j, i, skip) - tol:
        return 1
    if depth > depths[k, 0, face, j, i] + tol:
        return 2
    return 0


@njit(cache=True, inline="always")
def _grid_of(kind, q0, q1, q2, pos, k, frame, size):
    """Face, grid coordinates and depth of a point in light ``k``'s map
    (:func:`_light_coords`); face -1 where the point is not strictly inside one pyramid
    of a point map (or at the light)."""
    face, gx, gy, depth, strict = _light_coords(kind, q0, q1, q2, pos, k, frame, size)
    if face < 0 or not strict:
        return -1, 0.0, 0.0, depth
    return face, gx, gy, depth


#: Most texels a tile's box may span before the tile is left to its pixels.
TILE_TEXELS = 400


@njit(cache=True)
def tile_verdict(depths, k, kind, C, pos, frame, size, skip, margin, shift):
    """Light ``k`` at every point of a convex region (the hull of the 8 corners ``C``):
    1 unoccluded for every ray from it (or from within ``shift`` of it), 2 occluded for
    every such ray, 0 unknown.

    The region's directions from a point light lie in the box of its corners' grid
    coordinates when every corner is strictly inside one face's pyramid (the pyramid
    and the region are convex, and the light's projection keeps segments straight); a
    distant light projects it into the box of its corners' projections. That box is
    grown by one texel and by ``shift`` (in texels at the region's nearest depth), so
    that it holds every origin's texel of :func:`map_verdict`. Depth is linear, so the
    region's depths lie between those of its corners (widened by ``shift``): if every
    caster in those texels (but mesh ``skip``, the region's own planar mesh) lies deeper
    than the region's deepest point by ``margin``, every ray is free; if every texel is
    covered (:func:`light_depths`) by casters nearer than its nearest point by
    ``margin``, every ray is blocked.
    """
    if kind == 0:
        return 0
    face, x, y, dmin = _grid_of(kind, C[0, 0], C[0, 1], C[0, 2], pos, k, frame, size)
    if face < 0:
        return 0
    x0 = x1 = x
    y0 = y1 = y
    dmax = dmin
    for q in range(1, 8):
        f, x, y, d = _grid_of(kind, C[q, 0], C[q, 1], C[q, 2], pos, k, frame, size)
        if f != face:
            return 0
        x0, x1 = min(x0, x), max(x1, x)
        y0, y1 = min(y0, y), max(y1, y)
        dmin = min(dmin, d)
        dmax = max(dmax, d)
    if kind == 1:
        if not dmin > 0.0:
            return 0
        grow = 1.0 + shift * (size / 2.0) * 2.0 / dmin
    else:
        grow = 1.0 + shift * frame[k, 8]
    i0 = int(np.floor(x0 - grow))
    i1 = int(np.floor(x1 + grow))
    j0 = int(np.floor(y0 - grow))
    j1 = int(np.floor(y1 + grow))
    if kind == 1 and (i0 < 0 or j0 < 0 or i1 >= size or j1 >= size):
        return 0  # an origin could fall in the next face: left to the pixels
    if kind == 2 and (i1 < 0 or j1 < 0 or i0 >= size or j0 >= size):
        return 1  # wholly off the grid: no caster projects there
    i0, i1 = max(i0, 0), min(i1, size - 1)
    j0, j1 = max(j0, 0), min(j1, size - 1)
    if (i1 - i0 + 1) * (j1 - j0 + 1) > TILE_TEXELS:
        return 0
    nearest = np.inf
    deepest = -np.inf
    for j in range(j0, j1 + 1):
        for i in range(i0, i1 + 1):
            nearest = min(nearest, nearest_other(depths, k, face, j, i, skip))
            deepest = max(deepest, depths[k, 0, face, j, i])
    tol = margin + 1e-6 * max(abs(dmin), abs(dmax))  # the maps hold float32 depths
    if dmax + 2.0 * shift < nearest - tol:
        return 1
    if dmin - 2.0 * shift > deepest + tol:
        return 2
    return 0


@njit(cache=True, inline="always")
def _project_face(kind, face, q0, q1, q2, pos, frame, size):
    """A point in face ``face``'s grid of a map (point maps: any point in front of the
    face's plane through the light, ``z > 0``): grid ``x``, ``y`` and depth."""
    if kind == 1:
        axis = face // 2
        s = 1.0 if face % 2 == 0 else -1.0
        b = (axis + 1) % 3
        c = (axis + 2) % 3
        qa = q0 if axis == 0 else (q1 if axis == 1 else q2)
        qb = q0 if b == 0 else (q1 if b == 1 else q2)
        qc = q0 if c == 0 else (q1 if c == 1 else q2)
        z = s * (qa - pos[axis])
        return (
            ((qb - pos[b]) / z + 1.0) * (size / 2.0),
            ((qc - pos[c]) / z + 1.0) * (size / 2.0),
            z,
        )
    x = q0 * frame[0] + q1 * frame[1] + q2 * frame[2]
    y = q0 * frame[3] + q1 * frame[4] + q2 * frame[5]
    return (
        (x - frame[6]) * frame[8],
        (y - frame[7]) * frame[8],
        q0 * frame[9] + q1 * frame[10] + q2 * frame[11],
    )


@njit(cache=True, inline="always")
def _whole_piece(face, a, b, c, corners, out_face, out):
    """The whole triangle (or segment) as the one piece of :func:`_face_pieces`, in
    ``face``; returns 1."""
    out_face[0] = face
    for q in range(corners):
        v = a if q == 0 else (b if q == 1 else c)
        for r in range(3):
            out[0, q, r] = v[r]
    out[0, 7, 0] = corners
    return 1


@njit(cache=True, inline="always")
def _texel_box(x0, x1, y0, y1, size):
    """The texels of a map's face that hold ``[x0, x1] x [y0, y1]`` (grid coordinates),
    grown by one each way (rounding): ``i0, i1, j0, j1``, inclusive."""
    i0 = max(0, int(np.floor(x0)) - 1)
    i1 = min(size - 1, int(np.floor(x1)) + 1)
    j0 = max(0, int(np.floor(y0)) - 1)
    j1 = min(size - 1, int(np.floor(y1)) + 1)
    return i0, i1, j0, j1


@njit(cache=True)
def _face_pieces(kind, pos, a, b, c, corners, poly, nxt, out_face, out):
    """The pieces of a triangle (``corners`` 3, or a segment: 2) in each face of a map:
    world-space corners clipped to the face's pyramid (point maps; a distant map has one
    face, nothing clipped). Writes faces to ``out_face`` and corners (up to 7) to
    ``out[piece]``; returns the piece count and whether one piece reaches the light."""
    if kind == 2:
        return _whole_piece(0, a, b, c, corners, out_face, out), False
    # most pieces lie strictly inside one face's pyramid (convex): that face, unclipped
    q0, q1, q2 = a[0] - pos[0], a[1] - pos[1], a[2] - pos[2]
    aq0, aq1, aq2 = abs(q0), abs(q1), abs(q2)
    axis = 0 if (aq0 >= aq1 and aq0 >= aq2) else (1 if aq1 >= aq2 else 2)
    bb = (axis + 1) % 3
    cc = (axis + 2) % 3
    s = 1.0 if pos[axis] <= a[axis] else -1.0
    inside = True
    for q in range(corners):
        v = a if q == 0 else (b if q == 1 else c)
        z = s * (v[axis] - pos[axis])
        if not (z > abs(v[bb] - pos[bb]) and z > abs(v[cc] - pos[cc])):
            inside = False
    if inside:
        return _whole_piece(2 * axis + (0 if s > 0.0 else 1), a, b, c, corners, out_face,
                            out), False  # fmt: skip
    count = 0
    through = False
    for axis in range(3):
        bb = (axis + 1) % 3
        cc = (axis + 2) % 3
        for sgn in range(2):
            s = 1.0 if sgn == 0 else -1.0
            k = 0
            for q in range(corners):
                v = a if q == 0 else (b if q == 1 else c)
                poly[k, 0] = s * (v[axis] - pos[axis])
                poly[k, 1] = v[bb] - pos[bb]
                poly[k, 2] = v[cc] - pos[cc]
                k += 1
            for plane in range(4):
                k = clip_polygon(poly, nxt, k, 0, 1 if plane < 2 else 2,
                                 -1.0 if plane % 2 == 0 else 1.0)  # fmt: skip
                if k == 0:
                    break
            if k == 0:
                continue
            f = 2 * axis + sgn
            out_face[count] = f
            for e in range(k):
                if poly[e, 0] <= 1e-300:
                    through = True
                out[count, e, axis] = s * poly[e, 0] + pos[axis]
                out[count, e, bb] = poly[e, 1] + pos[bb]
                out[count, e, cc] = poly[e, 2] + pos[cc]
            out[count, 7, 0] = k
            count += 1
    return count, through


@njit(cache=True)
def _depth_part(m, part, parts, kind, pos, frame, pts, tris, mesh_lo, mesh_hi, ea, eb, c1,
                c2, edge_lo, edge_hi, size, near, Z, Zn, C, B, span):  # fmt: skip
    """Part ``part`` of mesh ``m``'s triangles and edges for :func:`light_depths`: its
    marks in the part's scratch (a compiled function of its own, called with an
    ``int64`` index: the parallel loop's compilation stays small)."""
    poly = np.empty((8, 3))
    nxt = np.empty((8, 3))
    pf = np.empty(6, np.int64)
    piece = np.empty((6, 8, 3))
    a = np.empty(3)
    b = np.empty(3)
    c = np.empty(3)
    gx = np.empty(8)
    gy = np.empty(8)
    for t in range(mesh_lo[m] + part, mesh_hi[m], parts):
        for r in range(3):
            a[r] = pts[tris[t, 0], r]
            b[r] = pts[tris[t, 1], r]
            c[r] = pts[tris[t, 2], r]
        count, through = _face_pieces(kind, pos, a, b, c, 3, poly, nxt, pf, piece)
        for e in range(count):
            f = pf[e]
            k = int(piece[e, 7, 0])
            zmax = -np.inf
            zmin = np.inf
            x0, x1, y0, y1 = np.inf, -np.inf, np.inf, -np.inf
            for q in range(k):
                x, y, z = _project_face(kind, f, piece[e, q, 0], piece[e, q, 1],
                                        piece[e, q, 2], pos, frame, size)  # fmt: skip
                gx[q], gy[q] = x, y
                zmax, zmin = max(zmax, z), min(zmin, z)
                x0, x1 = min(x0, x), max(x1, x)
                y0, y1 = min(y0, y), max(y1, y)
            if through:
                zmin = -np.inf
            if through or (kind == 1 and not zmin > near):
                zmax = np.inf  # too near the light: no bound here
                x0, x1, y0, y1 = (0.0, size, 0.0, size) if through else (x0, x1, y0, y1)
            i0, i1, j0, j1 = _texel_box(x0, x1, y0, y1, size)
            span[part, f, 0] = min(span[part, f, 0], i0)
            span[part, f, 1] = max(span[part, f, 1], i1)
            span[part, f, 2] = min(span[part, f, 2], j0)
            span[part, f, 3] = max(span[part, f, 3], j1)
            for j in range(j0, j1 + 1):
                for i in range(i0, i1 + 1):
                    if zmax > Z[part, f, j, i]:
                        Z[part, f, j, i] = zmax
                    if zmin < Zn[part, f, j, i]:
                        Zn[part, f, j, i] = zmin
            if through:
                continue
            # texel centres inside the piece (a fan of its corners)
            for q in range(1, k - 1):
                ax, ay = gx[0], gy[0]
                bx, by = gx[q], gy[q]
                cx, cy = gx[q + 1], gy[q + 1]
                area = (bx - ax) * (cy - ay) - (cx - ax) * (by - ay)
                if not abs(area) > 1e-9:
                    continue
                sg = 1.0 if area > 0.0 else -1.0
                lo_i = max(0, int(np.ceil(min(ax, min(bx, cx)) - 0.5)))
                hi_i = min(size - 1, int(np.floor(max(ax, max(bx, cx)) - 0.5)))
                lo_j = max(0, int(np.ceil(min(ay, min(by, cy)) - 0.5)))
                hi_j = min(size - 1, int(np.floor(max(ay, max(by, cy)) - 0.5)))
                for j in range(lo_j, hi_j + 1):
                    py = j + 0.5
                    for i in range(lo_i, hi_i + 1):
                        px = i + 0.5
                        e0 = sg * ((bx - ax) * (py - ay) - (by - ay) * (px - ax))
                        e1 = sg * ((cx - bx) * (py - by) - (cy - by) * (px - bx))
                        e2 = sg * ((ax - cx) * (py - cy) - (ay - cy) * (px - cx))
                        if e0 >= 0.0 and e1 >= 0.0 and e2 >= 0.0:
                            C[part, f, j, i] = True
    for e in range(edge_lo[m] + part, edge_hi[m], parts):
        for r in range(3):
            a[r] = pts[ea[e], r]
            b[r] = pts[eb[e], r]
        bound = c2[e] < 0
        if not bound:
            if kind == 1:
                u0, u1, u2 = a[0] - pos[0], a[1] - pos[1], a[2] - pos[2]
                v0, v1, v2 = b[0] - pos[0], b[1] - pos[1], b[2] - pos[2]
                o0, o1, o2 = pos[0], pos[1], pos[2]
            else:
                u0, u1, u2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
                v0, v1, v2 = frame[9], frame[10], frame[11]
                o0, o1, o2 = a[0], a[1], a[2]
            n0 = u1 * v2 - u2 * v1
            n1 = u2 * v0 - u0 * v2
            n2 = u0 * v1 - u1 * v0
            w0 = pts[c1[e], 0] - o0
            w1 = pts[c1[e], 1] - o1
            w2 = pts[c1[e], 2] - o2
            s1 = n0 * w0 + n1 * w1 + n2 * w2
            l1 = np.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
            w0 = pts[c2[e], 0] - o0
            w1 = pts[c2[e], 1] - o1
            w2 = pts[c2[e], 2] - o2
            s2 = n0 * w0 + n1 * w1 + n2 * w2
            l2 = np.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
            tol = 1e-9 * np.sqrt(n0 * n0 + n1 * n1 + n2 * n2) * max(l1, l2)
            bound = not ((s1 > tol and s2 < -tol) or (s1 < -tol and s2 > tol))
        if not bound:
            continue
        count, through = _face_pieces(kind, pos, a, b, a, 2, poly, nxt, pf, piece)
        for q in range(count):
            f = pf[q]
            k = int(piece[q, 7, 0])
            x0, x1, y0, y1 = np.inf, -np.inf, np.inf, -np.inf
            if through:
                x0, x1, y0, y1 = 0.0, size, 0.0, size
            else:
                for r in range(k):
                    x, y, z = _project_face(kind, f, piece[q, r, 0], piece[q, r, 1],
                                            piece[q, r, 2], pos, frame, size)  # fmt: skip
                    x0, x1 = min(x0, x), max(x1, x)
                    y0, y1 = min(y0, y), max(y1, y)
            i0, i1, j0, j1 = _texel_box(x0, x1, y0, y1, size)
            for j in range(j0, j1 + 1):
                for i in range(i0, i1 + 1):
                    B[part, f, j, i] = True


@njit(cache=True)
def _depth_fold(m, f, parts, size, Z, Zn, C, B, span, out):
    """Face ``f`` of mesh ``m``'s marks folded into :func:`light_depths`'s maps, and the
    scratch reset where it was marked."""
    D = out[0]
    i0, i1, j0, j1 = size, -1, size, -1
    for part in range(parts):
        i0, i1 = min(i0, span[part, f, 0]), max(i1, span[part, f, 1])
        j0, j1 = min(j0, span[part, f, 2]), max(j1, span[part, f, 3])
    for j in range(j0, j1 + 1):
        for i in range(i0, i1 + 1):
            z = -np.inf
            zn = np.inf
            cov = False
            bnd = False
            for part in range(parts):
                z = max(z, Z[part, f, j, i])
                zn = min(zn, Zn[part, f, j, i])
                cov = cov or C[part, f, j, i]
                bnd = bnd or B[part, f, j, i]
            if cov and not bnd and z < D[f, j, i]:
                D[f, j, i] = z
            if zn < out[1, f, j, i]:  # the nearest mesh so far
                out[3, f, j, i] = out[1, f, j, i]
                out[1, f, j, i] = zn
                out[2, f, j, i] = m
            elif zn < out[3, f, j, i]:
                out[3, f, j, i] = zn
            for part in range(parts):  # back to the initial scratch
                Z[part, f, j, i] = -np.inf
                Zn[part, f, j, i] = np.inf
                C[part, f, j, i] = False
                B[part, f, j, i] = False


@njit(cache=True)
def _depth_part_run(part, m, parts, kind, pos, frame, pts, tris, mesh_lo, mesh_hi, ea, eb, c1,
                    c2, edge_lo, edge_hi, size, near, Z, Zn, C, B, span):  # fmt: skip
    """:func:`_depth_part` with its part first (a run of :mod:`vislight.rays.aot`)."""
    _depth_part(m, part, parts, kind, pos, frame, pts, tris, mesh_lo, mesh_hi, ea, eb, c1, c2,
                edge_lo, edge_hi, size, near, Z, Zn, C, B, span)  # fmt: skip


@njit(cache=True)
def _depth_fold_run(f, m, parts, size, Z, Zn, C, B, span, out):
    """:func:`_depth_fold` with its face first (a run of :mod:`vislight.rays.aot`)."""
    _depth_fold(m, f, parts, size, Z, Zn, C, B, span, out)


@njit(parallel=True, cache=True)
def light_depths(kind, pos, frame, pts, tris, mesh_lo, mesh_hi, ea, eb, c1, c2, edge_lo,
                 edge_hi, size, near, parts):  # fmt: skip
    """A light's maps, ``(4, 6, size, size)`` float32 (a distant map: face 0 alone is
    filled). Per texel: ``[0]`` a depth beyond which every ray in the texel is occluded
    (``+inf`` where that is not known); ``[1]`` the least depth of the nearest caster
    mesh there (each triangle's pieces mark their projected box, grown by a texel, with
    their least corner depth), ``[2]`` that mesh (-1: none), ``[3]`` the least depth of
    the next mesh (:func:`nearest_other`).

    Per caster mesh ``m`` (triangles ``mesh_lo[m]:mesh_hi[m]``, edges
    ``edge_lo[m]:edge_hi[m]``): a texel is *covered* by the mesh when its centre lies in
    the projection of one of the mesh's triangles and no edge of the mesh that can
    bound the union of those projections passes within a texel of it; an edge bounds
    it only where it is open (``c2 = -1``), shared by more than two triangles
    (``c2 = -2``) or where its two triangles' third corners (``c1``, ``c2``) lie on the
    same side of the plane through the edge and the light (or on it, to rounding):
    elsewhere the two triangles' projections lie on either side of the edge's. The
    union of projections is then the whole texel, so every ray in its directions meets a
    triangle of the mesh, at a point no deeper than the deepest corner of the triangles
    marked there (depth is linear on a triangle: ``z`` along the face's axis from a
    point light, ``p . w`` along a distant light's direction). A texel marked by a
    triangle that comes within ``near`` of a point light is left unknown (the shadow
    ray stops short of the light). The texel's depth is the least such bound over the
    meshes covering it.
    """
    faces = 6 if kind == 1 else 1
    out = np.full((4, 6, size, size), np.inf, np.float32)  # float32: rounding < margin
    out[2] = -1.0
    n_meshes = mesh_lo.shape[0]
    Z = np.empty((parts, faces, size, size))
    Zn = np.empty((parts, faces, size, size))
    C = np.empty((parts, faces, size, size), np.bool_)
    B = np.empty((parts, faces, size, size), np.bool_)
    Z[:] = -np.inf
    Zn[:] = np.inf
    C[:] = False
    B[:] = False
    # the texels each mesh marks, per part and face (i0, i1, j0, j1): a mesh's fold and
    # the scratch's reset stay within them (many small meshes cost what they mark)
    span = np.empty((parts, faces, 4), np.int64)
    for m in range(n_meshes):
        span[:, :, 0] = size
        span[:, :, 1] = -1
        span[:, :, 2] = size
        span[:, :, 3] = -1
        for part in prange(parts):
            _depth_part(m, np.int64(part), parts, kind, pos, frame, pts, tris, mesh_lo,
                        mesh_hi, ea, eb, c1, c2, edge_lo, edge_hi, size, near, Z, Zn, C, B,
                        span)  # fmt: skip
        for f in prange(faces):
            _depth_fold(m, np.int64(f), parts, size, Z, Zn, C, B, span, out)
    return out


# --- the casters' topology: edges, winding -----------------------------------------
@njit(cache=True)
def edge_keys(tris, n_points):
    """Per edge of each triangle (``3 T``: edges 01, 12, 20 of every triangle in turn):
    a key of its two ends, smaller first (``a (n + 1) + b``), its triangle's third
    corner, and whether the triangle runs it from the smaller end."""
    n = tris.shape[0]
    key = np.empty(3 * n, np.int64)
    third = np.empty(3 * n, np.int64)
    forward = np.empty(3 * n, np.bool_)
    for e in range(3):
        for t in range(n):
            u = np.int64(tris[t, e])
            v = np.int64(tris[t, (e + 1) % 3])
            r = e * n + t
            key[r] = min(u, v) * (n_points + 1) + max(u, v)
            third[r] = tris[t, (e + 2) % 3]
            forward[r] = u < v
    return key, third, forward


@njit(cache=True)
def edge_groups(key, order, third, forward, n_points):
    """The edges once each from :func:`edge_keys` sorted (``order``): ends, third
    corners ``c1``, ``c2`` (-1 open, -2 shared by more than two triangles) and whether
    every edge has two triangles running it in opposite directions."""
    m = key.shape[0]
    groups = 0
    for q in range(m):
        if q == 0 or key[order[q]] != key[order[q - 1]]:
            groups += 1
    ea = np.empty(groups, np.int64)
    eb = np.empty(groups, np.int64)
    c1 = np.empty(groups, np.int64)
    c2 = np.empty(groups, np.int64)
    wound = m > 0
    g = -1
    size = 0
    for q in range(m + 1):
        if q == m or q == 0 or key[order[q]] != key[order[q - 1]]:
            if g >= 0:  # close group g
                if size == 2:
                    c2[g] = third[order[q - 1]]
                    if forward[order[q - 1]] == forward[order[q - 2]]:
                        wound = False
                else:
                    c2[g] = -1 if size == 1 else -2
                    wound = False
            if q == m:
                break
            g += 1
            size = 0
            k = key[order[q]]
            ea[g] = k // (n_points + 1)
            eb[g] = k - ea[g] * (n_points + 1)
            c1[g] = third[order[q]]
        size += 1
    return ea, eb, c1, c2, wound


@njit(cache=True)
def signed_volume(pts, tris):
    """Six times the signed volume a mesh's triangles bound (``sum a . (b x c)``)."""
    vol = 0.0
    for t in range(tris.shape[0]):
        a, b, c = tris[t, 0], tris[t, 1], tris[t, 2]
        cx = pts[b, 1] * pts[c, 2] - pts[b, 2] * pts[c, 1]
        cy = pts[b, 2] * pts[c, 0] - pts[b, 0] * pts[c, 2]
        cz = pts[b, 0] * pts[c, 1] - pts[b, 1] * pts[c, 0]
        vol += pts[a, 0] * cx + pts[a, 1] * cy + pts[a, 2] * cz
    return vol


# --- the triangle under each pixel, by rasterisation --------------------------------
@njit(cache=True, inline="always")
def _edge_setup(ax, ay, bx, by):
    """An edge from ``a`` to ``b``: whether it is evaluated from ``a`` (its
    lexicographically smaller end, so that the two triangles of a shared edge round it
    identically: watertight) and whether centres on it are its triangle's (the
    top-left rule: ``dy < 0``, or ``dy == 0`` and ``dx < 0``)."""
    dx = bx - ax
    dy = by - ay
    return (ax < bx or (ax == bx and ay <= by)), (dy < 0.0 or (dy == 0.0 and dx < 0.0))


@njit(cache=True, inline="always")
def _edge_value(ax, ay, bx, by, from_a, px, py):
    """The edge function of ``a -> b`` at ``(px, py)``, evaluated from the end
    :func:`_edge_setup` chose (positive inside a counter-clockwise triangle)."""
    if from_a:
        return (bx - ax) * (py - ay) - (by - ay) * (px - ax)
    return -((ax - bx) * (py - by) - (ay - by) * (px - bx))


@njit(cache=True, inline="always")
def _raster_triangle(sx, sy, sz, t, w, row0, row1, depth, tri, zbuf):
    """Scan-convert one screen-space triangle into rows ``row0 <= i < row1``: pixel
    centres inside it (edge functions; an edge's own centres go to one side only, the
    top-left rule, so that two triangles sharing an edge never both or neither take a
    centre on it) whose depth ``z/w`` (affine in screen space) is nearest so far."""
    x0, x1, x2 = sx[0], sx[1], sx[2]
    y0, y1, y2 = sy[0], sy[1], sy[2]
    area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    if area == 0.0 or not np.isfinite(area):
        return
    if area < 0.0:  # counter-clockwise from here on (no culling: both faces drawn)
        x1, x2 = x2, x1
        y1, y2 = y2, y1
        z1, z2 = sz[2], sz[1]
        area = -area
    else:
        z1, z2 = sz[1], sz[2]
    z0 = sz[0]
    lo_y = max(row0, int(np.ceil(min(y0, min(y1, y2)) - 0.5)))
    hi_y = min(row1 - 1, int(np.floor(max(y0, max(y1, y2)) - 0.5)))
    lo_x = max(0, int(np.ceil(min(x0, min(x1, x2)) - 0.5)))
    hi_x = min(w - 1, int(np.floor(max(x0, max(x1, x2)) - 0.5)))
    if lo_y > hi_y or lo_x > hi_x:
        return
    # edge e runs from vertex e+1 to e+2 (opposite vertex e); top-left: dy < 0, or
    # dy == 0 and dx < 0 (a shared edge runs opposite ways in its two triangles)
    f0, t0 = _edge_setup(x1, y1, x2, y2)
    f1, t1 = _edge_setup(x2, y2, x0, y0)
    f2, t2 = _edge_setup(x0, y0, x1, y1)
    inv = 1.0 / area
    for i in range(lo_y, hi_y + 1):
        py = i + 0.5
        for j in range(lo_x, hi_x + 1):
            px = j + 0.5
            lam0 = _edge_value(x1, y1, x2, y2, f0, px, py)
            if lam0 < 0.0 or (lam0 == 0.0 and not t0):
                continue
            lam1 = _edge_value(x2, y2, x0, y0, f1, px, py)
            if lam1 < 0.0 or (lam1 == 0.0 and not t1):
                continue
            lam2 = _edge_value(x0, y0, x1, y1, f2, px, py)
            if lam2 < 0.0 or (lam2 == 0.0 and not t2):
                continue
            z = (lam0 * z0 + lam1 * z1 + lam2 * z2) * inv
            k = (i - row0) * w + j
            if z < depth[k]:
                depth[k] = z  # zbuf itself where the caller gave one
                tri[i * w + j] = t


@njit(cache=True)
def _raster_band(band, rows, w, h, n, first, last, tris, clip, scr, ids, zbuf, tri):
    """Band ``band`` of :func:`rasterize` (rows ``band rows`` on): its own depth buffer,
    its triangles scan-converted, those across the near or far plane clipped first
    (a compiled function of its own: the parallel loop's compilation stays small)."""
    row0 = band * rows
    row1 = min(h, row0 + rows)
    if row0 >= row1:
        return
    if zbuf.shape[0]:  # the caller's depth buffer (filled with +inf) is the band's
        depth = zbuf[row0 * w : row1 * w]
    else:
        depth = np.full((row1 - row0) * w, np.inf)
    poly = np.empty((6, 4))
    nxt = np.empty((6, 4))
    sx = np.empty(3)
    sy = np.empty(3)
    sz = np.empty(3)
    for t in range(n):
        if last[t] < band or first[t] > band:
            continue
        tid = ids[t] if ids.shape[0] else t
        if first[t] >= 0:
            for q in range(3):
                v = tris[t, q]
                sx[q] = scr[v, 0]
                sy[q] = scr[v, 1]
                sz[q] = scr[v, 2]
            _raster_triangle(sx, sy, sz, tid, w, row0, row1, depth, tri, zbuf)
            continue
        # clip against z >= -w and z <= w (Sutherland-Hodgman), then a fan
        k = 3
        for q in range(3):
            v = tris[t, q]
            for r in range(4):
                poly[q, r] = clip[v, r]
        for plane in range(2):  # w + z >= 0, then w - z >= 0
            k = clip_polygon(poly, nxt, k, 3, 2, 1.0 if plane == 0 else -1.0)
            if k == 0:
                break
        for f in range(1, k - 1):
            ok = True
            for q in range(3):
                e = 0 if q == 0 else f + q - 1
                if poly[e, 3] <= 0.0:
                    ok = False
                iw = 1.0 / poly[e, 3] if poly[e, 3] > 0.0 else 0.0
                sx[q] = (poly[e, 0] * iw + 1.0) * 0.5 * w
                sy[q] = (poly[e, 1] * iw + 1.0) * 0.5 * h
                sz[q] = poly[e, 2] * iw
            if ok:
                _raster_triangle(sx, sy, sz, tid, w, row0, row1, depth, tri, zbuf)


#: Runs of :func:`rasterize`'s projection and sorting passes (a run: a slice of the
#: points or triangles, in order).
RASTER_RUNS = 16


@njit(cache=True)
def _project_run(run, runs, mat, w, h, pts, clip, scr, code):
    """Run ``run`` of ``runs`` (a slice of the points) of :func:`rasterize`'s first pass:
    each point in clip space, its outcodes and its screen position."""
    n_pts = pts.shape[0]
    step = (n_pts + runs - 1) // runs
    for p in range(run * step, min(n_pts, (run + 1) * step)):
        for r in range(4):
            clip[p, r] = (mat[r, 0] * pts[p, 0] + mat[r, 1] * pts[p, 1] + mat[r, 2] * pts[p, 2]
                          + mat[r, 3])  # fmt: skip
        cw = clip[p, 3]
        oc = 0
        for r in range(3):
            if clip[p, r] < -cw:
                oc |= 1 << (2 * r)
            if clip[p, r] > cw:
                oc |= 2 << (2 * r)
        if cw <= 0.0:
            oc |= 64
        code[p] = oc
        if oc & (48 | 64) == 0:  # in front of the eye, between the near and far planes
            iw = 1.0 / cw
            scr[p, 0] = (clip[p, 0] * iw + 1.0) * 0.5 * w
            scr[p, 1] = (clip[p, 1] * iw + 1.0) * 0.5 * h
            scr[p, 2] = clip[p, 2] * iw


@njit(cache=True)
def _sort_run(run, runs, bands, rows, h, tris, code, scr, cull, tri_mesh, first, last):
    """Run ``run`` of ``runs`` (a slice of the triangles) of :func:`rasterize`'s second pass:
    the bands each triangle reaches (``first``, ``last``), -1 for none, -2 to clip."""
    n = tris.shape[0]
    step = (n + runs - 1) // runs
    for t in range(run * step, min(n, (run + 1) * step)):
        a, b, c = tris[t, 0], tris[t, 1], tris[t, 2]
        first[t] = -1
        last[t] = -2
        if code[a] & code[b] & code[c] & 63:  # wholly outside one plane of the volume
            continue
        if (code[a] | code[b] | code[c]) & (48 | 64):  # crosses the near or far plane
            first[t] = -2
            last[t] = bands - 1
            continue
        xa, xb, xc = scr[a, 0], scr[b, 0], scr[c, 0]
        ya, yb, yc = scr[a, 1], scr[b, 1], scr[c, 1]
        if cull.shape[0]:
            keep = cull[tri_mesh[t]]
            if keep != 0 and keep * ((xb - xa) * (yc - ya) - (xc - xa) * (yb - ya)) < 0.0:
                continue  # a back face of a closed mesh: behind its front faces
        lo, hi = min(ya, min(yb, yc)), max(ya, max(yb, yc))
        # no pixel centre (j + 1/2, i + 1/2) in its box: a sub-pixel triangle between them
        if np.ceil(lo - 0.5) > np.floor(hi - 0.5):
            continue
        if np.ceil(min(xa, min(xb, xc)) - 0.5) > np.floor(max(xa, max(xb, xc)) - 0.5):
            continue
        b0 = max(0, int(np.floor(lo - 0.5)) // rows)
        b1 = min(bands - 1, int(np.floor(hi + 0.5)) // rows)
        if hi >= 0.0 and lo <= h and b0 <= b1:
            first[t] = b0
            last[t] = b1


@njit(parallel=True, cache=True)
def rasterize(mat, w, h, pts, tris, bands, ids, zbuf, tri_mesh, cull):
    """The triangle drawn at every pixel centre of a ``w`` x ``h`` viewport (row 0 at the
    bottom), -1 where none: the nearest of the triangles whose projection covers it.

    ``mat`` is the camera's composite projection matrix (world to clip space, what the
    rasteriser uses). A first parallel pass projects every point (clip space, outcodes,
    screen position), a second sorts the triangles: outside one plane of the view volume
    or between pixel centres (dropped), across the near or far plane (clipped), or the
    bands of rows they reach; then ``bands`` bands are filled in parallel, each with its
    own depth buffer and only its triangles: scan conversion with a depth test on ``z/w``
    (:func:`_raster_triangle`); triangles crossing the near or far plane
    (``-w <= z <= w``) are clipped in clip space
    first (:func:`clip_polygon`) and drawn as a fan. The same decision as GL's rasteriser
    up to its depth precision and its tie rule: the triangle it shades at the pixel.

    ``ids`` names the triangles in what is written (``ids[t]`` for row ``t`` of ``tris``;
    empty: ``t`` itself), so that a subset of a scene's triangles can be drawn; ``zbuf``
    (``w h`` floats filled with ``+inf``, or empty) is the depth buffer itself: it ends
    holding the depth ``z/w`` of the triangle drawn at each pixel centre (``+inf`` at the
    background); without one each band fills a buffer of its own. The triangle per
    pixel is ``int32``: with ``zbuf``, 12 bytes a pixel in all. ``cull[tri_mesh[t]]`` (or nothing,
    where ``cull`` is empty) drops a triangle facing away: +1 keeps those counter-clockwise
    on the screen, -1 the clockwise ones, 0 both (the caller's choice: a closed,
    consistently wound mesh wholly beyond the near plane shows only its outer faces).
    """
    n_pts = pts.shape[0]
    clip = np.empty((n_pts, 4))
    scr = np.empty((n_pts, 3))  # x, y, z/w of the points inside the near and far planes
    code = np.empty(n_pts, np.int64)  # outcodes: bit 2 r (+1) outside -w <= x_r (<= w)
    for c in prange(RASTER_RUNS):
        _project_run(np.int64(c), RASTER_RUNS, mat, w, h, pts, clip, scr, code)
    n = tris.shape[0]
    rows = (h + bands - 1) // bands
    first = np.empty(n, np.int64)  # the bands a triangle reaches (-1: none; -2: clip it)
    last = np.empty(n, np.int64)
    for c in prange(RASTER_RUNS):
        _sort_run(np.int64(c), RASTER_RUNS, bands, rows, h, tris, code, scr, cull, tri_mesh,
                  first, last)  # fmt: skip
    tri = np.full(w * h, -1, np.int32)  # 4 bytes a pixel (the caller keeps ids < 2**31)
    for band in prange(bands):
        _raster_band(np.int64(band), rows, w, h, n, first, last, tris, clip, scr, ids, zbuf, tri)
    return tri


@njit(cache=True, inline="always")
def ray_triangle(a0, a1, a2, d0, d1, d2, t, tris, pts):
    """Barycentrics ``(u, v)`` where the ray ``a + s d`` meets triangle ``t``'s plane
    (Moller-Trumbore in float64), moved onto the triangle (rasterised pixel centres on
    an edge may fall a rounding step outside)."""
    ia, ib, ic = tris[t, 0], tris[t, 1], tris[t, 2]
    e10, e11, e12 = pts[ib, 0] - pts[ia, 0], pts[ib, 1] - pts[ia, 1], pts[ib, 2] - pts[ia, 2]
    e20, e21, e22 = pts[ic, 0] - pts[ia, 0], pts[ic, 1] - pts[ia, 1], pts[ic, 2] - pts[ia, 2]
    p0 = d1 * e22 - d2 * e21
    p1 = d2 * e20 - d0 * e22
    p2 = d0 * e21 - d1 * e20
    det = e10 * p0 + e11 * p1 + e12 * p2
    if det == 0.0:
        return 1.0 / 3.0, 1.0 / 3.0
    inv = 1.0 / det
    s0, s1, s2 = a0 - pts[ia, 0], a1 - pts[ia, 1], a2 - pts[ia, 2]
    u = (s0 * p0 + s1 * p1 + s2 * p2) * inv
    q0 = s1 * e12 - s2 * e11
    q1 = s2 * e10 - s0 * e12
    q2 = s0 * e11 - s1 * e10
    v = (d0 * q0 + d1 * q1 + d2 * q2) * inv
    u = max(u, 0.0)
    v = max(v, 0.0)
    if u + v > 1.0:
        s = u + v
        u, v = u / s, v / s
    return u, v
