"""Numba kernels of :mod:`vislight.shadows`: the surface under each pixel and its shadow rays.

One pass per hit over Embree's ``(primID, u, v)``: the point, the shading and face
normals, the two-sided flip and Hanika's terminator-corrected ray origin; one pass
per light over the points that face it: the (sampled) directions, the offsets off
the surface and the ray lengths. The formulas are those of
:meth:`vislight.renderers.raytrace.embree.Geometry.hit_data`,
:meth:`~vislight.renderers.raytrace.embree.Geometry.shadow_origins`,
:func:`vislight.renderers.raytrace.optics.offset_origins` and
:func:`vislight.shadows.cone_directions`
(docs/model.md, "Shadows", "Self-intersection", "Lights with a size"); the tests hold
the kernels to them.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

__all__ = ["light_rays", "surface"]


@njit(parallel=True, cache=True)
def surface(prim, u, v, tris, pts, vn, fn, mesh_of_tri, smooth_mesh, curved, eye, parallel,
            vdir, two_sided):  # fmt: skip
    """Points, shading normals (flipped on back faces), face normals and ray origins."""
    n = prim.shape[0]
    P = np.empty((n, 3))
    N = np.empty((n, 3))
    G = np.empty((n, 3))
    Og = np.empty((n, 3))
    for k in prange(n):
        t = prim[k]
        a, b, c = tris[t, 0], tris[t, 1], tris[t, 2]
        uu = np.float64(u[k])
        vv = np.float64(v[k])
        m = mesh_of_tri[t]
        smooth = smooth_mesh[m]
        for j in range(3):
            p0 = pts[a, j]
            P[k, j] = p0 + uu * (pts[b, j] - p0) + vv * (pts[c, j] - p0)
            G[k, j] = fn[t, j]
        if smooth:
            for j in range(3):
                n0 = vn[a, j]
                N[k, j] = n0 + uu * (vn[b, j] - n0) + vv * (vn[c, j] - n0)
        else:
            for j in range(3):
                N[k, j] = G[k, j]
        front = 0.0
        for j in range(3):
            view = -vdir[j] if parallel else eye[j] - P[k, j]
            front += G[k, j] * view
        flip = two_sided and front < 0.0
        if flip:
            for j in range(3):
                N[k, j] = -N[k, j]
        for j in range(3):
            Og[k, j] = P[k, j]
        if smooth and curved[m]:
            # Hanika: P' = P - sum_X w_X min(0, (P - X).n_X) n_X (flipped: max(0, h))
            w = (1.0 - uu - vv, uu, vv)
            corners = (a, b, c)
            for x in range(3):
                q = corners[x]
                h = 0.0
                for j in range(3):
                    h += (P[k, j] - pts[q, j]) * vn[q, j]
                h = max(h, 0.0) if flip else min(h, 0.0)
                h *= w[x]
                for j in range(3):
                    Og[k, j] -= h * vn[q, j]
    return P, N, G, Og


@njit(parallel=True, cache=True)
def light_rays(idx, P, G, Og, distant, pos, ldir, radius, cos_sun, fr, phi, center, eps,
               home, boxes, planar):  # fmt: skip
    """Shadow rays of one light from points ``idx``: ``samples = fr.size`` per point.

    Sample ``i`` of the cone towards the light (axis ``l``, half-angle ``theta_max``):
    ``cos(theta) = 1 - fr[i] (1 - cos(theta_max))``, azimuth ``phi[i]`` (the spiral of
    :func:`vislight.shadows.cone_directions`). ``theta_max``: ``asin(r / d)`` of a
    spherical light (``radius``), the sun's half-angle (``cos_sun``), 0 for one sample.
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
    n_box = boxes.shape[0]
    for kk in prange(n):
        k = idx[kk]
        if distant:
            a0, a1, a2 = ldir[0], ldir[1], ldir[2]
            dist = np.inf
            cmax = cos_sun
        else:
            t0, t1, t2 = pos[0] - P[k, 0], pos[1] - P[k, 1], pos[2] - P[k, 2]
            dist = np.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
            a0, a1, a2 = t0 / dist, t1 / dist, t2 / dist
            cmax = 1.0
            if radius > 0.0:
                s = min(radius / dist, 1.0)
                cmax = np.sqrt(max(0.0, 1.0 - s * s))
        # Duff et al. orthonormal basis around the axis
        sign = 1.0 if a2 >= 0.0 else -1.0
        aa = -1.0 / (sign + a2)
        bb = a0 * a1 * aa
        e10, e11, e12 = 1.0 + sign * a0 * a0 * aa, sign * bb, -sign * a0
        e20, e21, e22 = bb, sign + a1 * a1 * aa, -a1
        g0, g1, g2 = G[k, 0], G[k, 1], G[k, 2]
        side = g0 * a0 + g1 * a1 + g2 * a2
        if side < 0.0:
            g0, g1, g2 = -g0, -g1, -g2
        for i in range(S):
            r = kk * S + i
            if S == 1:
                d0, d1, d2 = a0, a1, a2
            else:
                ct = 1.0 - fr[i] * (1.0 - cmax)
                st = np.sqrt(max(0.0, 1.0 - ct * ct))
                cx = st * np.cos(phi[i])
                cy = st * np.sin(phi[i])
                d0 = cx * e10 + cy * e20 + ct * a0
                d1 = cx * e11 + cy * e21 + ct * a1
                d2 = cx * e12 + cy * e22 + ct * a2
            cos = d0 * g0 + d1 * g1 + d2 * g2
            if S > 1 and cos <= 0.0:
                below[r] = True
            ac = abs(cos)
            t = eps / max(ac, 0.05)
            rest = eps - t * ac
            sg = 1.0 if cos >= 0.0 else -1.0
            ox = Og[k, 0] + t * d0
            oy = Og[k, 1] + t * d1
            oz = Og[k, 2] + t * d2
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
                lift = (Og[k, 0] - P[k, 0]) * d0 + (Og[k, 1] - P[k, 1]) * d1
                lift += (Og[k, 2] - P[k, 2]) * d2
                reach = dist - t - eps - lift
            o32[r, 0] = ox - center[0]
            o32[r, 1] = oy - center[1]
            o32[r, 2] = oz - center[2]
            d32[r, 0] = d0
            d32[r, 1] = d1
            d32[r, 2] = d2
            reach = max(reach, 0.0)
            t32[r] = reach
            if below[r]:
                continue
            for b in range(n_box):  # slab test against the candidate occluders' boxes
                if b == home[k] and planar[b]:
                    continue
                t_in = 0.0
                t_out = reach
                for c in range(3):
                    o_c = (ox, oy, oz)[c]
                    d_c = (d0, d1, d2)[c]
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
                    need[r] = True
                    break
    return o32, d32, t32, below, need


@njit(parallel=True, cache=True)
def pixel_rays(inv, w, h, center):
    """Rays through the pixel centres of a ``w`` x ``h`` viewport (row 0 at the bottom).

    Pixel ``(i, j)``'s normalised device coordinates ``x = 2 (j + 1/2) / w - 1``,
    ``y = 2 (i + 1/2) / h - 1`` at depths -1 (near plane) and 1 (far plane), mapped
    back through ``inv`` (the inverse composite projection matrix): the ray runs
    from the near to the far point, as the rasteriser clips. Float32, relative to
    ``center``.
    """
    n = w * h
    o32 = np.empty((n, 3), np.float32)
    d32 = np.empty((n, 3), np.float32)
    t32 = np.empty(n, np.float32)
    for r in prange(n):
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
        o32[r, 0] = a0 - center[0]
        o32[r, 1] = a1 - center[1]
        o32[r, 2] = a2 - center[2]
        d32[r, 0] = s0 / length
        d32[r, 1] = s1 / length
        d32[r, 2] = s2 / length
        t32[r] = length
    return o32, d32, t32
