"""Numba kernels of :mod:`vislight.shadows`: the surface under each pixel and its shadow rays.

:func:`frame_visibility` is the shader backend's whole shadow pass in one compiled loop
over the pixels, Embree called from inside it (:mod:`vislight.renderers.raytrace.rtc`):
the ray through the pixel centre and its hit, the point with its shading and face
normals, the two-sided flip and Hanika's terminator-corrected origin
(:func:`surface_at`), and per light the light kernel's reach
(:func:`vislight._light_jit.one`), the (sampled) shadow rays with their offsets off the
surface and lengths (:func:`light_frame`, :func:`sample_ray`), the exact culling by the
occluders' boxes (:func:`meets_boxes`) and the occlusion query. No per-pixel arrays are
made between the steps. :func:`light_rays` makes the same shadow rays as arrays, for
points given by the caller (:func:`vislight.shadows.sampled_visibility`: the ray tracer
and :func:`vislight.shadows.visibility`). The formulas are those of
:meth:`vislight.renderers.raytrace.embree.Geometry.hit_data`,
:meth:`~vislight.renderers.raytrace.embree.Geometry.shadow_origins`,
:func:`vislight.renderers.raytrace.optics.offset_origins` and
:func:`vislight.shadows.cone_directions` (docs/model.md, "Shadows", "Self-intersection",
"Lights with a size"); ``tests/test_shadows.py`` holds the frame kernel to those numpy
forms, pixel for pixel.

numba caches each kernel next to this file, keyed on this file alone: the kernels inline
the light kernel (``vislight/_light_jit.py``) and Embree's queries
(``vislight/renderers/raytrace/rtc.py``), so after editing only those files in a working
tree, delete ``vislight/__pycache__/_shadow_kernels.*`` (an install replaces every file
and so every cache).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ._light_jit import one
from .renderers.raytrace import rtc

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
    ``d`` (:func:`vislight._light_jit.one`: the one definition of both): the cone's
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
    ac = abs(cos)
    t = eps / max(ac, 0.05)
    rest = eps - t * ac
    sg = 1.0 if cos >= 0.0 else -1.0
    ox = o0 + t * d0
    oy = o1 + t * d1
    oz = o2 + t * d2
    if rest > 0.0:
        ox += rest * sg * g0
        oy += rest * sg * g1
        oz += rest * sg * g2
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


@njit(cache=True)
def meets_boxes(ox, oy, oz, d0, d1, d2, reach, boxes, planar, home, eps):
    """Whether the segment meets the bounding box (grown by ``eps``) of a mesh that could
    hide the light; a planar mesh cannot hide a light from its own points (``home``)."""
    for b in range(boxes.shape[0]):
        if b == home and planar[b]:
            continue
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
        if t_in <= t_out:
            return True
    return False


@njit(parallel=True, cache=True)
def light_rays(idx, P, G, Og, lp, distant, radius, cos_sun, fr, phi, center, eps, home, boxes,
               planar):  # fmt: skip
    """Shadow rays of one light from points ``idx``: ``samples = fr.size`` per point.

    Sample ``i`` of the cone towards the light (axis ``l``, half-angle ``theta_max``):
    ``cos(theta) = 1 - fr[i] (1 - cos(theta_max))``, azimuth ``phi[i]`` (the spiral of
    :func:`vislight.shadows.cone_directions`). ``theta_max``: ``asin(r / d)`` of a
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
    for kk in prange(n):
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


@njit(parallel=True, cache=True)
def frame_visibility(scene, args, inv, w, h, center, geom_base, tris, pts, vn, fn,
                     mesh_of_tri, smooth_mesh, curved, eye, parallel, two_sided, LP, cols,
                     distant, pos, radius, cos_sun, fr, phi, n_s, eps, boxes, planar,
                     maps, map_kind, map_frame, need_facing, raster, vis, covered,
                     reached):  # fmt: skip
    """Visibility of the lights at the surface point under every pixel, in one pass.

    Per pixel: the ray through its centre (:func:`pixel_ray`) and the triangle under it
    (``raster``, :func:`rasterize`'s triangle per pixel, met by the ray at
    :func:`ray_triangle`; or, when ``raster`` is empty, Embree's first hit,
    ``rtcIntersect1``), the point, normals and terminator-corrected origin
    (:func:`surface_at`); per shadow-casting light ``k`` (column ``cols[k]``): the light
    kernel's ``reach``/``front`` (:func:`vislight._light_jit.one`, the packed row
    ``LP[k]``) and, where the light reaches the shaded side, ``n_s[k]`` shadow rays
    (:func:`light_frame`, :func:`sample_ray`), culled by the occluders' boxes
    (:func:`meets_boxes`) and by the light's map where it has one (``map_kind[k]``,
    :func:`map_free`; ``map_frame[k]``: ``e1``, ``e2``, ``lox``, ``loy``, ``scale`` of a
    distant light's grid), and cast with ``rtcOccluded1``. Writes ``vis`` (``(W H, L)``,
    the fraction of unhidden samples; left as it is where no ray is needed), ``covered``
    and ``reached``. The same arithmetic as :func:`pixel_rays`, :func:`surface` and
    :func:`light_rays` with Embree's queries between them (docs/model.md, "Shadows",
    "Self-intersection", "Lights with a size").
    """
    n = w * h
    blocks = (n + rtc._BLOCK - 1) // rtc._BLOCK
    runs = min(blocks, rtc._RUNS)
    K = LP.shape[0]
    for run in prange(runs):
        f, u, addr = rtc.single()
        for blk in range(run, blocks, runs):
            for r in range(blk * rtc._BLOCK, min(n, (blk + 1) * rtc._BLOCK)):
                if raster.shape[0] and raster[r] < 0:  # the background
                    covered[r] = False
                    continue
                a0, a1, a2, d0, d1, d2, length = pixel_ray(inv, w, h, r)
                if raster.shape[0]:
                    t = raster[r]
                    bu, bv = ray_triangle(a0, a1, a2, d0, d1, d2, t, tris, pts)
                else:
                    rtc.set_single(f, u, a0 - center[0], a1 - center[1], a2 - center[2], d0,
                                   d1, d2, length)  # fmt: skip
                    rtc.intersect1(scene, addr, args)
                    g = u[rtc._GEOM]
                    if g == rtc._INVALID:
                        covered[r] = False
                        continue
                    t = geom_base[g] + u[rtc._PRIM]
                    bu, bv = np.float64(f[rtc._U]), np.float64(f[rtc._V])
                covered[r] = True
                S = surface_at(t, bu, bv, tris, pts, vn, fn, mesh_of_tri, smooth_mesh, curved,
                               eye, parallel, d0, d1, d2, two_sided)  # fmt: skip
                p0, p1, p2 = S[0], S[1], S[2]
                nx, ny, nz = S[3], S[4], S[5]
                ps = max(max(abs(p0), abs(p1)), abs(p2))
                n_ok = nx * nx + ny * ny + nz * nz > 0.25
                home = mesh_of_tri[t]
                own = home < 63 and planar_of(planar, home)  # a plane: not its own caster
                home_bit = _mask_bit(home) if own else np.uint64(0)
                for k in range(K):
                    lk = one(LP[k], p0, p1, p2, ps, nx, ny, nz, n_ok, 0.0, 0.0, 0.0, False,
                             0.0, not need_facing)  # fmt: skip
                    ok = lk[8] if need_facing else lk[7]
                    reached[r, cols[k]] = ok
                    if not ok:
                        continue
                    F = light_frame(lk[0], lk[1], lk[2], lk[3], S[6], S[7], S[8], distant[k],
                                    radius[k], cos_sun[k], n_s[k] > 1)  # fmt: skip
                    seen = 0
                    for i in range(n_s[k]):
                        ox, oy, oz, e0, e1, e2, reach, low = sample_ray(
                            fr[k, i], phi[k, i], n_s[k], F, p0, p1, p2, S[9], S[10], S[11],
                            distant[k], radius[k], eps,
                        )  # fmt: skip
                        if low:
                            continue
                        if map_free(maps, k, map_kind[k], ox, oy, oz, pos, map_frame,
                                    maps.shape[2], home_bit):  # fmt: skip
                            seen += 1
                            continue
                        if not meets_boxes(ox, oy, oz, e0, e1, e2, reach, boxes, planar, home,
                                           eps):  # fmt: skip
                            seen += 1
                            continue
                        rtc.set_single(f, u, ox - center[0], oy - center[1], oz - center[2],
                                       e0, e1, e2, reach)  # fmt: skip
                        rtc.occluded1(scene, addr, args)
                        if f[rtc._TFAR] >= 0.0:
                            seen += 1
                    vis[r, cols[k]] = seen / n_s[k]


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
def _mask_bit(mesh):
    """The bit of a caster mesh in a map texel (meshes past 63 share bit 63)."""
    return np.uint64(1) << np.uint64(min(mesh, 63))


@njit(cache=True, inline="always")
def _mark(m, face, x0, x1, y0, y1, lox, loy, scale, size, bit):
    """OR ``bit`` into the texels of ``m[face]`` covering ``[x0, x1] x [y0, y1]`` (grid
    coordinates ``(x - lox) * scale``, ``(y - loy) * scale``), grown by one texel each
    way (rounding)."""
    if x1 < x0 or y1 < y0:
        return
    i0 = max(0, int(np.floor((x0 - lox) * scale)) - 1)
    i1 = min(size - 1, int(np.floor((x1 - lox) * scale)) + 1)
    j0 = max(0, int(np.floor((y0 - loy) * scale)) - 1)
    j1 = min(size - 1, int(np.floor((y1 - loy) * scale)) + 1)
    for j in range(j0, j1 + 1):
        for i in range(i0, i1 + 1):
            m[face, j, i] |= bit


@njit(parallel=True, cache=True)
def point_light_map(pos, pts, tris, mesh_of_tri, size, parts):
    """A cube map around a point light at ``pos``: per face (``2 axis + (sign < 0)``)
    and texel, the bits of the caster meshes with a triangle in that texel's directions.

    Face ``(a, s)`` holds the directions ``v`` with ``s v_a >= |v_b|, |v_c|``
    (``b = a + 1``, ``c = a + 2`` mod 3) at ``(v_b, v_c) / (s v_a)`` in ``[-1, 1]^2``.
    A triangle whose corners all lie strictly inside one face's pyramid marks the box of
    its projected corners there (the pyramid is convex); any other is clipped
    (:func:`clip_polygon`) to the four planes of each face's pyramid, and the box of its
    clipped corners marked: conservative, so that a texel
    without a bit has no caster along any of its directions. A triangle through the
    light marks the whole face. ``parts`` maps are filled in parallel, then OR-ed.
    """
    n = tris.shape[0]
    maps = np.zeros((parts, 6, size, size), np.uint64)
    scale = size / 2.0
    for part in prange(parts):
        m = maps[part]
        poly = np.empty((8, 3))
        nxt = np.empty((8, 3))
        for t in range(part, n, parts):
            bit = _mask_bit(mesh_of_tri[t])
            # Most triangles lie inside one face's pyramid (every corner strictly inside
            # it, and the pyramid is convex): that face alone, no clipping.
            v0 = tris[t, 0]
            q0 = pts[v0, 0] - pos[0]
            q1 = pts[v0, 1] - pos[1]
            q2 = pts[v0, 2] - pos[2]
            aq0, aq1, aq2 = abs(q0), abs(q1), abs(q2)
            if aq0 >= aq1 and aq0 >= aq2:
                axis = 0
            elif aq1 >= aq2:
                axis = 1
            else:
                axis = 2
            b = (axis + 1) % 3
            c = (axis + 2) % 3
            s = 1.0 if pos[axis] <= pts[v0, axis] else -1.0
            inside = True
            x0, x1, y0, y1 = 1.0, -1.0, 1.0, -1.0
            for q in range(3):
                v = tris[t, q]
                z = s * (pts[v, axis] - pos[axis])
                x = pts[v, b] - pos[b]
                y = pts[v, c] - pos[c]
                if not (z > abs(x) and z > abs(y)):
                    inside = False
                    break
                x, y = x / z, y / z
                x0, x1 = min(x0, x), max(x1, x)
                y0, y1 = min(y0, y), max(y1, y)
            if inside:
                face = 2 * axis + (0 if s > 0.0 else 1)
                _mark(m, face, x0, x1, y0, y1, -1.0, -1.0, scale, size, bit)
                continue
            for axis in range(3):
                b = (axis + 1) % 3
                c = (axis + 2) % 3
                for sgn in range(2):
                    s = 1.0 if sgn == 0 else -1.0
                    face = 2 * axis + sgn
                    k = 0
                    for q in range(3):
                        v = tris[t, q]
                        poly[k, 0] = s * (pts[v, axis] - pos[axis])  # z
                        poly[k, 1] = pts[v, b] - pos[b]  # x
                        poly[k, 2] = pts[v, c] - pos[c]  # y
                        k += 1
                    for plane in range(4):  # z - x >= 0, z + x >= 0, z - y >= 0, z + y >= 0
                        k = clip_polygon(poly, nxt, k, 0, 1 if plane < 2 else 2,
                                         -1.0 if plane % 2 == 0 else 1.0)  # fmt: skip
                        if k == 0:
                            break
                    if k == 0:
                        continue
                    x0, x1, y0, y1 = 1.0, -1.0, 1.0, -1.0
                    whole = False
                    for e in range(k):
                        z = poly[e, 0]
                        if z <= 1e-300:  # the triangle passes through the light
                            whole = True
                            break
                        x = poly[e, 1] / z
                        y = poly[e, 2] / z
                        x0, x1 = min(x0, x), max(x1, x)
                        y0, y1 = min(y0, y), max(y1, y)
                    if whole:
                        x0, x1, y0, y1 = -1.0, 1.0, -1.0, 1.0
                    _mark(m, face, x0, x1, y0, y1, -1.0, -1.0, scale, size, bit)
    out = maps[0]
    for part in range(1, parts):
        out |= maps[part]
    return out


@njit(parallel=True, cache=True)
def distant_light_map(e1, e2, lox, loy, scale, pts, tris, mesh_of_tri, size, parts):
    """An orthographic map across a distant light: per texel of the plane spanned by
    ``e1``, ``e2`` (both normal to the light's direction; grid coordinates
    ``(x - lox) * scale``, ``(y - loy) * scale``), the bits of the caster meshes whose
    triangles project into it (each triangle's projected box, grown by a texel)."""
    n = tris.shape[0]
    maps = np.zeros((parts, 1, size, size), np.uint64)
    for part in prange(parts):
        m = maps[part]
        for t in range(part, n, parts):
            x0, x1, y0, y1 = np.inf, -np.inf, np.inf, -np.inf
            for q in range(3):
                v = tris[t, q]
                x = pts[v, 0] * e1[0] + pts[v, 1] * e1[1] + pts[v, 2] * e1[2]
                y = pts[v, 0] * e2[0] + pts[v, 1] * e2[1] + pts[v, 2] * e2[2]
                x0, x1 = min(x0, x), max(x1, x)
                y0, y1 = min(y0, y), max(y1, y)
            _mark(m, 0, x0, x1, y0, y1, lox, loy, scale, size, _mask_bit(mesh_of_tri[t]))
    out = maps[0]
    for part in range(1, parts):
        out |= maps[part]
    return out


@njit(cache=True, inline="always")
def map_free(maps, k, kind, ox, oy, oz, pos, frame, size, home_bit):
    """Whether a hard shadow ray from ``(ox, oy, oz)`` towards the light meets no caster
    for sure: its texel holds no bit but the receiver's own planar mesh's
    (``home_bit``). The segment to a point light lies along one direction from it, the
    ray to a distant light projects to one point: one texel holds every caster it can
    meet. ``kind``: 0 no map, 1 point map, 2 distant map; ``maps[k]`` the light's map,
    ``pos[k]`` its position, ``frame[k]`` a distant grid's ``e1``, ``e2``, ``lox``,
    ``loy``, ``scale`` (indexed in place: no array views in the pixel loop, whose
    reference counts the threads would contend for)."""
    if kind == 0:
        return False
    if kind == 1:
        v0, v1, v2 = ox - pos[k, 0], oy - pos[k, 1], oz - pos[k, 2]
        a0, a1, a2 = abs(v0), abs(v1), abs(v2)
        if a0 >= a1 and a0 >= a2:
            axis, z, x, y, neg = 0, a0, v1, v2, v0 < 0.0
        elif a1 >= a2:
            axis, z, x, y, neg = 1, a1, v2, v0, v1 < 0.0
        else:
            axis, z, x, y, neg = 2, a2, v0, v1, v2 < 0.0
        if z <= 0.0:
            return False
        face = 2 * axis + (1 if neg else 0)
        i = min(size - 1, max(0, int(np.floor((x / z + 1.0) * (size / 2.0)))))
        j = min(size - 1, max(0, int(np.floor((y / z + 1.0) * (size / 2.0)))))
        return (maps[k, face, j, i] & ~home_bit) == 0
    x = ox * frame[k, 0] + oy * frame[k, 1] + oz * frame[k, 2]
    y = ox * frame[k, 3] + oy * frame[k, 4] + oz * frame[k, 5]
    i = int(np.floor((x - frame[k, 6]) * frame[k, 8]))
    j = int(np.floor((y - frame[k, 7]) * frame[k, 8]))
    if i < 0 or j < 0 or i >= size or j >= size:
        return True  # no caster projects out there
    return (maps[k, 0, j, i] & ~home_bit) == 0


# --- the triangle under each pixel, by rasterisation --------------------------------
@njit(cache=True, inline="always")
def _raster_triangle(sx, sy, sz, t, w, row0, row1, depth, tri):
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
    ax = (x1, x2, x0)
    ay = (y1, y2, y0)
    bx = (x2, x0, x1)
    by = (y2, y0, y1)
    inv = 1.0 / area
    for i in range(lo_y, hi_y + 1):
        py = i + 0.5
        for j in range(lo_x, hi_x + 1):
            px = j + 0.5
            inside = True
            lam0 = lam1 = lam2 = 0.0
            for e in range(3):
                dx = bx[e] - ax[e]
                dy = by[e] - ay[e]
                # evaluated from the edge's lexicographically smaller end, so that the two
                # triangles of a shared edge round it identically (watertight)
                if ax[e] < bx[e] or (ax[e] == bx[e] and ay[e] <= by[e]):
                    ef = dx * (py - ay[e]) - dy * (px - ax[e])
                else:
                    ef = -((ax[e] - bx[e]) * (py - by[e]) - (ay[e] - by[e]) * (px - bx[e]))
                if ef < 0.0 or (ef == 0.0 and not (dy < 0.0 or (dy == 0.0 and dx < 0.0))):
                    inside = False
                    break
                if e == 0:
                    lam0 = ef
                elif e == 1:
                    lam1 = ef
                else:
                    lam2 = ef
            if not inside:
                continue
            z = (lam0 * z0 + lam1 * z1 + lam2 * z2) * inv
            k = (i - row0) * w + j
            if z < depth[k]:
                depth[k] = z
                tri[i * w + j] = t


@njit(parallel=True, cache=True)
def rasterize(mat, w, h, pts, tris, bands):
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
    """
    n_pts = pts.shape[0]
    clip = np.empty((n_pts, 4))
    scr = np.empty((n_pts, 3))  # x, y, z/w of the points inside the near and far planes
    code = np.empty(n_pts, np.int64)  # outcodes: bit 2 r (+1) outside -w <= x_r (<= w)
    for p in prange(n_pts):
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
    n = tris.shape[0]
    rows = (h + bands - 1) // bands
    first = np.empty(n, np.int64)  # the bands a triangle reaches (-1: none; -2: clip it)
    last = np.empty(n, np.int64)
    for t in prange(n):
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
    tri = np.full(w * h, -1, np.int64)
    for band in prange(bands):
        row0 = band * rows
        row1 = min(h, row0 + rows)
        if row0 >= row1:
            continue
        depth = np.full((row1 - row0) * w, np.inf)
        poly = np.empty((6, 4))
        nxt = np.empty((6, 4))
        sx = np.empty(3)
        sy = np.empty(3)
        sz = np.empty(3)
        for t in range(n):
            if last[t] < band or first[t] > band:
                continue
            if first[t] >= 0:
                for q in range(3):
                    v = tris[t, q]
                    sx[q] = scr[v, 0]
                    sy[q] = scr[v, 1]
                    sz[q] = scr[v, 2]
                _raster_triangle(sx, sy, sz, t, w, row0, row1, depth, tri)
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
                    _raster_triangle(sx, sy, sz, t, w, row0, row1, depth, tri)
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
