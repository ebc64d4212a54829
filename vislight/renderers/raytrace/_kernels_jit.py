"""The ray tracer's compiled passes: camera rays, Embree's queries, hit data, shadow
rays, mirror rays, accumulation.

The numba source of the passes: the tracer reaches them through the front
:mod:`vislight.renderers.raytrace._kernels`, which runs them compiled ahead of time at
install (:mod:`vislight.rays.aot`) and imports this module, and numba, only where that
build is missing or cannot run them. Each pass replaces a chain of numpy operations of
the wavefront
(gathers, temporaries, casts to float32) by one loop over the rays, with the same
arithmetic in the same order, so that the image is the one the numpy form gave (to
rounding where an operation's order differs: ``tests/test_raytrace.py``).

The physics of the light stays in the light kernel: the shadow-ray pass asks
:func:`vislight.kernel.compiled.frame` for the surface frame and
:func:`vislight.kernel.compiled.one`
for ``l``, ``d`` and where the light reaches a front face (attenuation, the spot cone),
the same compiled functions :func:`vislight.kernel.specification.shade_sum` shades with; the
one-pass frame sums the colour with that kernel's own per-light terms
(:func:`vislight.kernel.compiled.ambient`, ``add_light``, ``saturate``).

Embree is called from inside the passes (:mod:`.rtc`'s ``rtcIntersect1`` and
``occluded1``, a shadow ray that passes through objects that cast no shadow; no GIL):
:func:`nearest` casts a wavefront's rays, :func:`shadow_cast`
makes each shadow ray, casts it and keeps only the shadow factor, and :func:`frame`
traces whole paths pixel by pixel (camera ray, hit, shadow rays, shading, mirror rays)
with no arrays between the steps, for the scenes :meth:`.Tracer._fused_inputs` accepts.

Most passes of the wavefront exist twice: ``NAME`` (``parallel=True``, for a caller on
one thread) and ``NAME_serial`` (for the tracer's worker threads, which share the cores
already), under their own names because numba's cache index does not tell the two
compilations apart; :func:`sort_hits` and :func:`accumulate_repeated` run on one thread
only (their order is the result's). :func:`frame`, the whole image in one pass, is
compiled in parallel only (the tracer calls it once, from one thread). Ray buffers are
float32 in Embree's frame (world minus the scene's centre); points, normals and colours
are float64.

prange indices are unsigned: ``i - i`` (not ``0``) keeps a row index of the same type.
"""

from __future__ import annotations

import types
from typing import Any

import numpy as np
from numba import prange  # OMP_WAIT_POLICY: set by vislight/__init__.py

from vislight.kernel import compiled as lj
from vislight.rays import _rtc_jit, rtc  # noqa: F401  (_rtc_jit: Embree's queries known to numba)
from vislight.rays._optics_jit import offset_origin

__all__ = [
    "accumulate",
    "accumulate_repeated",
    "camera_rays",
    "frame",
    "mesh_group",
    "mesh_hits",
    "nearest",
    "reflect_rays",
    "shadow_cast",
    "shadow_front",
    "shadow_rays",
    "shadow_visibility",
    "sort_hits",
]

#: Pixels per side of the square tiles :func:`frame` traces in turn.
_TILE = 32
#: Columns of pixels of one packet of :func:`frame`'s camera rays; its rows ``ph`` are an
#: argument of :func:`_frame_run`: 4 (4x4, ``rtcIntersect16``) where Embree traces 16
#: rays natively (AVX-512), else 2 or 1 (``_kernels.packet_rows``), so that a kernel compiled
#: ahead of time on another machine still casts the packets this CPU traces natively.
_PW = 4


_PH = rtc.native_packet() // _PW  # numba's frame: the width of the machine it compiles on

_jit = lj._jit  # the light kernel's options and its fallback where no cache can be written


def _both(fn: Any) -> tuple[Any, Any]:
    """``fn`` compiled in parallel and, under its own name, for the calling thread."""
    copy = types.FunctionType(fn.__code__, fn.__globals__, fn.__name__ + "_serial")
    copy.__qualname__ = fn.__qualname__ + "_serial"
    copy.__doc__ = fn.__doc__
    return _jit(parallel=True)(fn), _jit(parallel=False)(copy)


@_jit(inline="always")
def _pixel_ray(
    pos, right, up, fwd, w, h, row, col, ox_, oy_, tan_half, parallel, pscale
):  # pragma: no cover
    """The ray through the pixel in ``row``, ``col`` (from the top left) at sub-pixel
    ``(ox_, oy_)``: the formula of :meth:`vislight.plots.scene.Camera.pixel_rays` (origin,
    unit direction)."""
    aspect = w / h
    x = 2.0 * (col + ox_) / w - 1.0
    y = 1.0 - 2.0 * (row + oy_) / h
    if parallel:
        a = x * pscale * aspect
        b = y * pscale
        o0 = pos[0] + a * right[0] + b * up[0]
        o1 = pos[1] + a * right[1] + b * up[1]
        o2 = pos[2] + a * right[2] + b * up[2]
        return o0, o1, o2, fwd[0], fwd[1], fwd[2]
    a = x * aspect * tan_half
    b = y * tan_half
    d0 = fwd[0] + a * right[0] + b * up[0]
    d1 = fwd[1] + a * right[1] + b * up[1]
    d2 = fwd[2] + a * right[2] + b * up[2]
    norm = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    return pos[0], pos[1], pos[2], d0 / norm, d1 / norm, d2 / norm


def _camera_rays(pos, right, up, fwd, w, h, start, off, tan_half, parallel, pscale,
                 O, D):  # noqa: E741  # pragma: no cover  # fmt: skip
    """Rays through pixels ``start ...`` (row-major): :func:`_pixel_ray`."""
    one_off = off.shape[0] == 1
    for j in prange(O.shape[0]):
        k = j - j if one_off else j
        pix = start + j
        row = pix // w
        O[j, 0], O[j, 1], O[j, 2], D[j, 0], D[j, 1], D[j, 2] = _pixel_ray(
            pos, right, up, fwd, w, h, row, pix - row * w, off[k, 0], off[k, 1], tan_half,
            parallel, pscale,
        )  # fmt: skip


@_jit(inline="always")
def _camera_packet(pf, pu, pv, ph, row1, col1, first, n, one_off, off, pos, right, up, fwd, w,
                   h, tan_half, parallel, pscale, center, inf, R):  # pragma: no cover  # fmt: skip
    """The camera rays (:func:`_pixel_ray`, cast to float32 in Embree's frame) of the
    ``_PW x ph`` pixels from ``row1``, ``col1`` as the lanes of the packet ``pf``,
    ``pu``, ``pv`` (:func:`vislight.rays._rtc_jit.packet`), row by row; lanes of pixels
    outside the image or the range ``first ... first + n - 1`` invalid. ``R[lane]``: the
    lane's ray in float64 (origin, direction), for its shading: computed once."""
    rtc.clear_lanes(pv)
    for lane in range(_PW * ph):
        row = row1 + lane // _PW
        col = col1 + lane % _PW
        pix = row * w + col
        if col < w and first <= pix < first + n:
            k0 = 0 if one_off else pix - first
            ox, oy, oz, dx, dy, dz = _pixel_ray(
                pos, right, up, fwd, w, h, row, col, off[k0, 0], off[k0, 1], tan_half,
                parallel, pscale,
            )  # fmt: skip
            R[lane, 0], R[lane, 1], R[lane, 2] = ox, oy, oz
            R[lane, 3], R[lane, 4], R[lane, 5] = dx, dy, dz
            rtc.set_lane(
                pf, pu, pv, _PW * ph, lane, np.float32(ox - center[0]),
                np.float32(oy - center[1]), np.float32(oz - center[2]), np.float32(dx),
                np.float32(dy), np.float32(dz), inf,
            )  # fmt: skip


@_jit(inline="always")
def _surface(t, uj, vj, tris, points, vnormals, fnormals, smooth):  # pragma: no cover
    """The hit on triangle ``t`` at barycentrics ``uj``, ``vj`` (float64):
    ``p = p0 + u (p1 - p0) + v (p2 - p0)`` from the float64 vertices, the interpolated
    vertex normal (``smooth``; else the face normal) and the face normal."""
    a, b, c = tris[t, 0], tris[t, 1], tris[t, 2]
    p0, p1, p2 = points[a, 0], points[a, 1], points[a, 2]
    px = p0 + uj * (points[b, 0] - p0) + vj * (points[c, 0] - p0)
    py = p1 + uj * (points[b, 1] - p1) + vj * (points[c, 1] - p1)
    pz = p2 + uj * (points[b, 2] - p2) + vj * (points[c, 2] - p2)
    gx, gy, gz = fnormals[t, 0], fnormals[t, 1], fnormals[t, 2]
    if smooth:
        n0, n1, n2 = vnormals[a, 0], vnormals[a, 1], vnormals[a, 2]
        nx = n0 + uj * (vnormals[b, 0] - n0) + vj * (vnormals[c, 0] - n0)
        ny = n1 + uj * (vnormals[b, 1] - n1) + vj * (vnormals[c, 1] - n1)
        nz = n2 + uj * (vnormals[b, 2] - n2) + vj * (vnormals[c, 2] - n2)
    else:
        nx, ny, nz = gx, gy, gz
    return px, py, pz, nx, ny, nz, gx, gy, gz


def _mesh_hits(prim, u, v, tris, points, vnormals, fnormals, smooth, P, N, NG):  # pragma: no cover
    """Hit points, shading normals and face normals of hits on meshes (:func:`_surface`)."""
    for j in prange(prim.shape[0]):
        (P[j, 0], P[j, 1], P[j, 2], N[j, 0], N[j, 1], N[j, 2], NG[j, 0], NG[j, 1],
         NG[j, 2]) = _surface(prim[j], np.float64(u[j]), np.float64(v[j]), tris, points,
                              vnormals, fnormals, smooth)  # fmt: skip


def _mesh_group(idx, prim, u, v, d, tris, points, vnormals, fnormals, smooth,
                PR, U, V, DS, P, N, NG):  # pragma: no cover  # fmt: skip
    """The rows ``idx`` of a wavefront's hits on one mesh gathered (``PR``, ``U``, ``V``,
    ``DS``) and their hit data (:func:`_surface`) in one pass."""
    for j in prange(idx.shape[0]):
        i = idx[j]
        t = prim[i]
        PR[j] = t
        U[j] = u[i]
        V[j] = v[i]
        for k in range(3):
            DS[j, k] = d[i, k]
        (P[j, 0], P[j, 1], P[j, 2], N[j, 0], N[j, 1], N[j, 2], NG[j, 0], NG[j, 1],
         NG[j, 2]) = _surface(t, np.float64(u[i]), np.float64(v[i]), tris, points, vnormals,
                              fnormals, smooth)  # fmt: skip


def _shadow_front(P, N, V, eye_mode, escale, two_sided, ff, LP, FRONT, REACH):  # pragma: no cover
    """Where each shadow-casting light (packed rows ``LP``) reaches a front face
    (``FRONT[k, i]``, the light kernel's ``front``) and where it reaches at all
    (``REACH[k, i]``), in the frame the kernel shades in (``ff``: the light kernel's
    front-facing mask, empty for ``n.v < 0``)."""
    for i in prange(P.shape[0]):
        px, py, pz, ps, nx, ny, nz, n_ok, vx, vy, vz = lj.frame(
            i, P, N, V, eye_mode, escale, two_sided, ff
        )
        for k in range(LP.shape[0]):
            r = lj.one(LP[k], px, py, pz, ps, nx, ny, nz, n_ok, vx, vy, vz, False, 0.0, True)
            REACH[k, i] = r[7]
            FRONT[k, i] = r[8]


@_jit(inline="always")
def _start(
    i, px, py, pz, nx, ny, nz, N, terminator, prim, u, v, tris, points, vnormals
):  # pragma: no cover
    """Where point ``i``'s shadow rays start: :func:`_start_at` of row ``i``."""
    if terminator:
        return _start_at(px, py, pz, nx, ny, nz, N[i, 0], N[i, 1], N[i, 2], prim[i], u[i],
                         v[i], tris, points, vnormals)  # fmt: skip
    return px, py, pz


@_jit(inline="always")
def _start_at(
    px, py, pz, nx, ny, nz, qx, qy, qz, t, ut, vt, tris, points, vnormals
):  # pragma: no cover
    """Hanika's terminator-corrected start of a point's shadow rays,
    ``p - sum_X w_X min(0, (p - X).n_X) n_X`` (:meth:`Geometry.shadow_origins`) on
    triangle ``t`` at float32 barycentrics ``ut``, ``vt``; the corner normals turned
    where two-sided lighting turned the shading normal ``n`` (the unit of the
    interpolated normal ``q``), which :func:`vislight.kernel.compiled.frame` gave."""
    sx, sy, sz = px, py, pz
    # n is unit(q) or, turned, -unit(q) (0 where q is): turned exactly where q.n < 0
    flip = qx * nx + qy * ny + qz * nz < 0.0
    w_one = np.float32(1.0)
    wts = (w_one - ut - vt, ut, vt)  # float32 weights, as numpy forms them
    for c in range(3):
        x = tris[t, c]
        mx, my, mz = vnormals[x, 0], vnormals[x, 1], vnormals[x, 2]
        hh = (px - points[x, 0]) * mx + (py - points[x, 1]) * my
        hh = hh + (pz - points[x, 2]) * mz
        if flip:
            hh = max(hh, 0.0)
        else:
            hh = min(hh, 0.0)
        hh = hh * np.float64(wts[c])
        sx = sx - hh * mx
        sy = sy - hh * my
        sz = sz - hh * mz
    return sx, sy, sz


@_jit(inline="always")
def _ray(kind, r, sx, sy, sz, px, py, pz, center, gx, gy, gz, eps, terminator):  # pragma: no cover
    """The float32 shadow ray to a light (``r``: :func:`vislight.kernel.compiled.one`'s result)
    from the start ``s``: moved ``eps`` off the face along the ray
    (:func:`.optics.offset_origins`), in Embree's frame; ``tfar`` ``1e30`` for a distant
    light (``kind`` 0), else short of the light, ``d - t - eps - (s - p).l``, at least 0."""
    lx, ly, lz, dist = r[0], r[1], r[2], r[3]
    cx, cy, cz = sx - center[0], sy - center[1], sz - center[2]
    cos = gx * lx + gy * ly + gz * lz
    ox, oy, oz, tt = offset_origin(cx, cy, cz, lx, ly, lz, gx, gy, gz, cos, eps)
    if kind == 0.0:  # distant
        tfar = np.float32(1e30)
    else:  # stop short of the light itself (its nearest point on the ray)
        reach = dist - tt - eps
        if terminator:
            reach -= (sx - px) * lx + (sy - py) * ly + (sz - pz) * lz
        tfar = np.float32(max(reach, 0.0))
    o0, o1, o2 = np.float32(ox), np.float32(oy), np.float32(oz)
    return o0, o1, o2, np.float32(lx), np.float32(ly), np.float32(lz), tfar


def _shadow_rays(
    P, N, NG, V, eye_mode, escale, two_sided, ff, LP, FRONT, POS, terminator,
    prim, u, v, tris, points, vnormals, center, eps, O32, D32, T32,
):  # pragma: no cover  # fmt: skip
    """The shadow rays of :meth:`Tracer._visibility`, one per ``FRONT[k, i]``, written at
    row ``POS[k, i]`` of ``O32``, ``D32``, ``T32`` (:func:`_start`, :func:`_ray`)."""
    for i in prange(P.shape[0]):
        anyf = False
        for k in range(LP.shape[0]):
            if FRONT[k, i]:
                anyf = True
        if not anyf:
            continue
        px, py, pz, ps, nx, ny, nz, n_ok, vx, vy, vz = lj.frame(
            i, P, N, V, eye_mode, escale, two_sided, ff
        )
        sx, sy, sz = _start(i, px, py, pz, nx, ny, nz, N, terminator, prim, u, v, tris,
                            points, vnormals)  # fmt: skip
        gx, gy, gz = NG[i, 0], NG[i, 1], NG[i, 2]
        for k in range(LP.shape[0]):
            if not FRONT[k, i]:
                continue
            r = lj.one(LP[k], px, py, pz, ps, nx, ny, nz, n_ok, vx, vy, vz, False, 0.0, True)
            o0, o1, o2, d0, d1, d2, tfar = _ray(LP[k, 0], r, sx, sy, sz, px, py, pz, center,
                                                gx, gy, gz, eps, terminator)  # fmt: skip
            j = POS[k, i]
            O32[j, 0], O32[j, 1], O32[j, 2] = o0, o1, o2
            D32[j, 0], D32[j, 1], D32[j, 2] = d0, d1, d2
            T32[j] = tfar


def _shadow_cast(
    P, N, NG, V, eye_mode, escale, two_sided, ff, LP, terminator, prim, u, v, tris, points,
    vnormals, center, eps, scene, args, factor, VIS, TALLY,
):  # pragma: no cover  # fmt: skip
    """:func:`_shadow_front`, :func:`_shadow_rays`, Embree's occlusion query
    (``rtcOccluded1``) and :func:`_shadow_visibility` in one pass: ``VIS[k, i]`` is
    ``factor[k]`` where light ``k``'s ray from point ``i`` is blocked, else 1; ``TALLY``
    ``(runs, 2)``: the rays cast and the points the light reaches but that face away."""
    n = P.shape[0]
    blocks = (n + 1023) // 1024
    runs = TALLY.shape[0]
    for c in prange(runs):
        f, fu, addr = rtc.single()
        rays = 0
        skipped = 0
        for b in range(c, blocks, runs):
            for i in range(b * 1024, min(n, (b + 1) * 1024)):
                px, py, pz, ps, nx, ny, nz, n_ok, vx, vy, vz = lj.frame(
                    i, P, N, V, eye_mode, escale, two_sided, ff
                )
                started = False
                sx, sy, sz = px, py, pz
                for k in range(LP.shape[0]):
                    r = lj.one(LP[k], px, py, pz, ps, nx, ny, nz, n_ok, vx, vy, vz, False, 0.0,
                               True)  # fmt: skip
                    if not r[8]:  # not front: no ray, V not needed
                        VIS[k, i] = 1.0
                        if r[7]:
                            skipped += 1
                        continue
                    if not started:
                        sx, sy, sz = _start(i, px, py, pz, nx, ny, nz, N, terminator, prim, u,
                                            v, tris, points, vnormals)  # fmt: skip
                        started = True
                    o0, o1, o2, d0, d1, d2, tfar = _ray(
                        LP[k, 0], r, sx, sy, sz, px, py, pz, center, NG[i, 0], NG[i, 1],
                        NG[i, 2], eps, terminator,
                    )  # fmt: skip
                    rtc.set_single(f, fu, o0, o1, o2, d0, d1, d2, tfar)
                    rtc.occluded1(scene, addr, args)
                    VIS[k, i] = factor[k] if f[rtc._TFAR] < 0.0 else 1.0  # -inf: occluded
                    rays += 1
        TALLY[c, 0] = rays
        TALLY[c, 1] = skipped


def _shadow_visibility(FRONT, POS, blocked, factor, VIS):  # pragma: no cover
    """The shadow factor per light and point: ``factor[k]`` where light ``k``'s ray is
    blocked, else 1 (docs/model.md, "Shadows")."""
    for i in prange(FRONT.shape[1]):
        for k in range(FRONT.shape[0]):
            if FRONT[k, i] and blocked[POS[k, i]]:
                VIS[k, i] = factor[k]
            else:
                VIS[k, i] = 1.0


def _nearest(scene, args, O, D, center, geom_base, PRIM, U, V, TF):  # noqa: E741  # pragma: no cover
    """Nearest hits of the float64 rays ``O + t D``, cast to float32 in Embree's frame
    (``O - center``) as :meth:`Geometry.intersect` casts them, one ``rtcIntersect1``
    each (:func:`.rtc.nearest`'s query): ``PRIM`` the global element (-1: a miss)."""
    n = O.shape[0]
    blocks = (n + 1023) // 1024
    runs = min(blocks, 16)
    inf = np.float32(np.inf)
    for c in prange(runs):
        f, u, addr = rtc.single()
        for b in range(c, blocks, runs):
            for i in range(b * 1024, min(n, (b + 1) * 1024)):
                rtc.set_single(
                    f, u, np.float32(O[i, 0] - center[0]), np.float32(O[i, 1] - center[1]),
                    np.float32(O[i, 2] - center[2]), np.float32(D[i, 0]), np.float32(D[i, 1]),
                    np.float32(D[i, 2]), inf,
                )  # fmt: skip
                rtc.intersect1(scene, addr, args)
                g = u[rtc._GEOM]
                if g == rtc._INVALID:
                    PRIM[i] = -1
                else:
                    PRIM[i] = geom_base[g] + u[rtc._PRIM]
                U[i] = f[rtc._U]
                V[i] = f[rtc._V]
                TF[i] = f[rtc._TFAR]


@_jit(inline="always")
def _hit_color(mode, t, ut, vt, tris, PCOL, CCOL, TEX, base, width, rows):  # pragma: no cover
    """The scalar colour of a hit on triangle ``t`` at float32 barycentrics ``ut``, ``vt``,
    as :meth:`.SurfaceShading._colors` gives it: ``mode`` 1 VTK's colour texture (its
    ``width x rows`` texels from row ``base`` of ``TEX``) at the interpolated coordinates
    ``(s, t)`` of ``PCOL``, nearest, clamped to the edge (:meth:`SceneMesh.colors_at`); 2
    the colours per point ``PCOL`` interpolated, clipped to [0, 1]; 3 the triangle's
    colour ``CCOL[t]``. The weights float32 ``1 - u - v``, ``u``, ``v`` and the sums in
    float64 in numpy's order."""
    if mode == 3:
        return CCOL[t, 0], CCOL[t, 1], CCOL[t, 2]
    a, b, c = tris[t, 0], tris[t, 1], tris[t, 2]
    w0 = np.float64(np.float32(1.0) - ut - vt)
    wu, wv = np.float64(ut), np.float64(vt)
    x0 = w0 * PCOL[a, 0] + wu * PCOL[b, 0] + wv * PCOL[c, 0]
    x1 = w0 * PCOL[a, 1] + wu * PCOL[b, 1] + wv * PCOL[c, 1]
    if mode == 2:
        x2 = w0 * PCOL[a, 2] + wu * PCOL[b, 2] + wv * PCOL[c, 2]
        return min(max(x0, 0.0), 1.0), min(max(x1, 0.0), 1.0), min(max(x2, 0.0), 1.0)
    if x0 != x0:  # NaN coordinates (a scalar range of zero width): texel 0, as numpy's
        x0 = 0.0
    if x1 != x1:
        x1 = 0.0
    fi = np.floor(x0 * width)
    fj = np.floor(x1 * rows)
    fi = min(max(fi, 0.0), np.float64(width - 1))
    fj = min(max(fj, 0.0), np.float64(rows - 1))
    k = base + np.int64(fj) * width + np.int64(fi)
    return TEX[k, 0], TEX[k, 1], TEX[k, 2]


@_jit()
def _frame_run(
    c, n, runs, K, one_off, one_bg, inf, r_first, t_cols, tiles, r_last, ph,
    scene, coherent, incoherent, pos, right, up, fwd, w, h, first, off, tan_half, parallel_cam,
    pscale, V0, eye_mode0, escale0, bg, center, geom_base, tris, points, vnormals, fnormals,
    tri_ends, OBJ, OBJF, AMB, DIF, SPE, LA, LP, LD, LS, CAST, FACTOR, PCOL, CCOL, TEX, blinn,
    two_sided, eps, thr, max_depth, add, ACC, COV, TALLY, MAXW,
):  # pragma: no cover  # fmt: skip
    """Run ``c`` of :func:`frame`: its tiles ``c, c + runs, ...``, camera rays in packets
    of ``_PW x ph`` pixels."""
    f, fu, addr = rtc.single()
    pf, pu, paddr, pv, pvaddr = rtc.packet(_PW * ph)
    ff = np.zeros(1, np.uint8)  # the hit's face front-facing to its ray (gl_FrontFacing)
    P1 = np.empty((1, 3))
    N1 = np.empty((1, 3))
    V1 = np.empty((1, 3))
    R = np.empty((_PW * ph, 6))  # the packet's rays in float64 (_camera_packet)
    n_cam = 0
    n_shadow = 0
    skipped = 0
    n_mirror = 0
    for b in range(c, tiles, runs):
        tr = b // t_cols
        col0 = (b - tr * t_cols) * _TILE
        row0 = r_first + tr * _TILE
        for pk in range((_TILE // _PW) * (_TILE // ph)):  # the tile's packets in turn
            row1 = row0 + (pk // (_TILE // _PW)) * ph
            col1 = col0 + (pk % (_TILE // _PW)) * _PW
            if row1 > r_last or col1 >= w:
                continue
            _camera_packet(pf, pu, pv, ph, row1, col1, first, n, one_off, off, pos, right, up,
                           fwd, w, h, tan_half, parallel_cam, pscale, center, inf,
                           R)  # fmt: skip
            rtc.intersect_packet(_PW * ph, pvaddr, scene, paddr, coherent)
            for lane in range(_PW * ph):
                if pv[lane] == 0:
                    continue
                row = row1 + lane // _PW
                col = col1 + lane % _PW
                pix = row * w + col
                j = pix - first
                ox, oy, oz = R[lane, 0], R[lane, 1], R[lane, 2]
                dx, dy, dz = R[lane, 3], R[lane, 4], R[lane, 5]
                n_cam += 1
                kb = 0 if one_bg else j
                cr, cg, cb = 0.0, 0.0, 0.0
                hit = 0.0  # the camera ray's coverage
                wgt = 1.0
                depth = 0
                while True:
                    if depth == 0:  # the camera ray: its lane's hit, as the ray alone has it
                        rtc.lane_hit(pf, pu, _PW * ph, lane, inf, f, fu, addr, scene, coherent)
                    else:
                        rtc.set_single(
                            f, fu, np.float32(ox - center[0]), np.float32(oy - center[1]),
                            np.float32(oz - center[2]), np.float32(dx), np.float32(dy),
                            np.float32(dz), inf,
                        )  # fmt: skip
                        rtc.intersect1(scene, addr, incoherent)
                    g = fu[rtc._GEOM]
                    if g == rtc._INVALID:  # the background (docs/model.md, "Depth")
                        fw = 1.0 * wgt
                        cr += fw * bg[kb, 0]
                        cg += fw * bg[kb, 1]
                        cb += fw * bg[kb, 2]
                        break
                    t = geom_base[g] + fu[rtc._PRIM]
                    ut = f[rtc._U]
                    vt = f[rtc._V]
                    if depth == 0:
                        hit = 1.0
                    m = np.searchsorted(tri_ends, t, side="right")
                    px, py, pz, qx, qy, qz, gx, gy, gz = _surface(
                        t, np.float64(ut), np.float64(vt), tris, points, vnormals, fnormals,
                        OBJ[m, 0] != 0,
                    )  # fmt: skip
                    P1[0, 0], P1[0, 1], P1[0, 2] = px, py, pz
                    N1[0, 0], N1[0, 1], N1[0, 2] = qx, qy, qz
                    # the viewer: the eye (or the view direction) for camera rays, as the
                    # reference; the ray's own origin (v = -d) for the others
                    if depth > 0:
                        V1[0, 0], V1[0, 1], V1[0, 2] = -dx, -dy, -dz
                    ff[0] = 1 if dx * gx + dy * gy + dz * gz < 0.0 else 0
                    _, _, _, ps, nx, ny, nz, n_ok, vx, vy, vz = lj.frame(
                        0, P1, N1, V0 if depth == 0 else V1, eye_mode0 and depth == 0,
                        escale0 if depth == 0 else 1.0, two_sided, ff,
                    )  # fmt: skip
                    c0, c1, c2 = 1.0, 1.0, 1.0  # scalar colours: the rows are coefficients
                    if OBJ[m, 3] != 0:
                        c0, c1, c2 = _hit_color(OBJ[m, 3], t, ut, vt, tris, PCOL, CCOL, TEX,
                                                OBJ[m, 4], OBJ[m, 5], OBJ[m, 6])  # fmt: skip
                    r0, g0, b0, dr, dg, db = lj.ambient(AMB[m], DIF[m], c0, c1, c2, LA[m])
                    started = False
                    sx, sy, sz = px, py, pz
                    for k in range(K):
                        r = lj.one(LP[m, k], px, py, pz, ps, nx, ny, nz, n_ok, vx, vy, vz,
                                   blinn, OBJF[m, 2], False)  # fmt: skip
                        vk = 1.0
                        if CAST[k]:
                            if r[8]:
                                if not started:
                                    if OBJ[m, 1]:
                                        sx, sy, sz = _start_at(px, py, pz, nx, ny, nz, qx, qy,
                                                               qz, t, ut, vt, tris, points,
                                                               vnormals)  # fmt: skip
                                    started = True
                                s0, s1, s2, e0, e1, e2, tfar = _ray(
                                    LP[m, k, 0], r, sx, sy, sz, px, py, pz, center, gx, gy, gz,
                                    eps, OBJ[m, 1] != 0,
                                )  # fmt: skip
                                rtc.set_single(f, fu, s0, s1, s2, e0, e1, e2, tfar)
                                rtc.occluded1(scene, addr, incoherent)
                                if f[rtc._TFAR] < 0.0:  # -inf: occluded
                                    vk = FACTOR[m, k]
                                n_shadow += 1
                            elif r[7]:  # reached before attenuation and the cone
                                rf = lj.one(LP[m, k], px, py, pz, ps, nx, ny, nz, n_ok, vx, vy,
                                            vz, False, 0.0, True)  # fmt: skip
                                if rf[7]:
                                    skipped += 1
                        if r[8]:
                            r0, g0, b0 = lj.add_light(r, vk, dr, dg, db, SPE[m], LD[m, k],
                                                      LS[m, k], r0, g0, b0)  # fmt: skip
                    r0, g0, b0 = lj.saturate(r0, g0, b0)
                    fw = OBJF[m, 0] * wgt
                    cr += fw * r0
                    cg += fw * g0
                    cb += fw * b0
                    if OBJ[m, 2] == 0 or depth >= max_depth:
                        break
                    refl_w = OBJF[m, 0] * wgt * OBJF[m, 1]
                    if not refl_w > thr:
                        break
                    ox, oy, oz, dx, dy, dz = _reflect(
                        px, py, pz, dx, dy, dz, qx, qy, qz, gx, gy, gz, eps
                    )
                    wgt = refl_w
                    depth += 1
                    n_mirror += 1
                    if refl_w > MAXW[c, depth]:
                        MAXW[c, depth] = refl_w
                if add:
                    ACC[j, 0] += cr
                    ACC[j, 1] += cg
                    ACC[j, 2] += cb
                    COV[j] += hit  # + 0.0 where it misses: the same value
                else:  # the first sample: what 0.0 + the sum gives, not read first
                    ACC[j, 0] = 0.0 + cr
                    ACC[j, 1] = 0.0 + cg
                    ACC[j, 2] = 0.0 + cb
                    COV[j] = hit
    TALLY[c, 0] += n_cam
    TALLY[c, 1] += n_shadow
    TALLY[c, 2] += skipped
    TALLY[c, 3] += n_mirror


def _frame(
    scene, coherent, incoherent, pos, right, up, fwd, w, h, first, off, tan_half,
    parallel_cam, pscale, V0, eye_mode0, escale0, bg, center, geom_base, tris, points,
    vnormals, fnormals, tri_ends, OBJ, OBJF, AMB, DIF, SPE, LA, LP, LD, LS, CAST, FACTOR,
    PCOL, CCOL, TEX, blinn, two_sided, eps, thr, max_depth, add, ACC, COV, TALLY, MAXW,
):  # pragma: no cover  # fmt: skip
    """The whole wavefront loop of :meth:`Tracer._trace` for one sample per pixel, one
    pixel at a time, with no arrays between the steps: the camera ray
    (:func:`_pixel_ray`), Embree's nearest hit (cast in packets of ``_PW x _PH`` pixels,
    :func:`_camera_packet`, each hit as its ray alone has it: ``rtc.lane_hit``), the hit
    data (:func:`_surface`), the
    light kernel's frame (:func:`vislight.kernel.compiled.frame`) and, per light, its
    :func:`vislight.kernel.compiled.one`, the shadow ray of a casting light where it reaches a
    front face (:func:`_start_at`, :func:`_ray`, ``rtcOccluded1``), the sum of
    :func:`vislight.kernel.compiled.shade` (its ``ambient``, ``add_light``, ``saturate``),
    then the mirror ray (:func:`_reflect`) while the path weight stays above ``thr``, up
    to ``max_depth``; a ray that meets nothing adds the background ``bg``. The same
    arithmetic in the same order per pixel as the passes of the wavefront, so the same
    image.

    For pixels ``first + j`` of ``ACC`` (colour) and ``COV`` (1 where the camera ray
    hits, else 0), added to where ``add``, else written (the first sample: every pixel of
    the range is written once, ``0.0 + sum``, the bits the sum added to zeros gives, so
    that the arrays need no zeros first): objects (mesh ``m`` ends before triangle
    ``tri_ends[m]``: a search in a few numbers, not a gather from a table per triangle)
    are triangle meshes, opaque and lit, with
    ``OBJ[m] = (smooth, terminator correction, mirror, colour mode, texel base, texture
    width, texture rows)``, ``OBJF[m] = (opacity,
    reflectivity, specular exponent)``, the material rows ``AMB``, ``DIF``, ``SPE``, the
    sum of the ambient rows ``LA`` and the packed lights ``LP`` with their rows ``LD``,
    ``LS`` (docs/model.md, "The colour of a point"); ``CAST[k]``: light ``k`` casts
    shadows, ``FACTOR[m, k]`` its ``1 - s``. Scalar colours (colour mode not 0: the
    colour of :func:`_hit_color` multiplies the rows ``AMB``, ``DIF``, then the material's
    coefficients): ``PCOL`` per point (of every mesh; empty where none needs it) the
    colour or VTK's colour texture coordinates, ``CCOL`` per triangle the colour,
    ``TEX`` the colour textures' texels (RGB), row by row. ``TALLY`` ``(runs, 4)``:
    camera rays, shadow rays, points a casting light reaches that face away, mirror
    rays; ``MAXW[run, d]`` the largest path weight at depth ``d`` (-1: none).
    """
    n = ACC.shape[0]
    runs = TALLY.shape[0]
    K = LP.shape[1]
    one_off = off.shape[0] == 1
    one_bg = bg.shape[0] == 1
    inf = np.float32(np.inf)
    # tiles of _TILE x _TILE pixels over the rows of the range (neighbours in both
    # directions one after the other: Embree's nodes and the triangles stay in cache)
    r_first = first // w
    r_last = (first + n - 1) // w
    t_cols = (w + _TILE - 1) // _TILE
    tiles = ((r_last - r_first) // _TILE + 1) * t_cols
    for c in prange(runs):  # one call per run, its index an int64 (one compilation)
        _frame_run(
            np.int64(c), n, runs, K, one_off, one_bg, inf, r_first, t_cols, tiles, r_last,
            _PH, scene, coherent, incoherent, pos, right, up, fwd, w, h, first, off,
            tan_half, parallel_cam, pscale, V0, eye_mode0, escale0, bg, center,
            geom_base, tris, points, vnormals, fnormals, tri_ends, OBJ, OBJF, AMB, DIF,
            SPE, LA, LP, LD, LS, CAST, FACTOR, PCOL, CCOL, TEX, blinn, two_sided, eps, thr,
            max_depth, add, ACC, COV, TALLY, MAXW,
        )  # fmt: skip


def _accumulate(out, pix, scale, w, values):  # pragma: no cover
    """``out[pix] += (scale w)[:, None] values`` for pixels that do not repeat."""
    bcast = values.shape[0] == 1
    for j in prange(pix.shape[0]):
        f = scale * w[j]
        r = j - j if bcast else j
        for c in range(3):
            out[pix[j], c] += f * values[r, c]


def _sort_hits(prim, mesh_of_tri, order, starts):  # pragma: no cover
    """Ray indices grouped, each group in ascending order: the misses (``prim < 0``),
    then the hits of object 0, 1, ... (``mesh_of_tri``); group ``g`` is
    ``order[starts[g]:starts[g + 1]]`` (a stable counting sort, one thread)."""
    n_groups = starts.shape[0] - 1
    count = np.zeros(n_groups, np.int64)
    for i in range(prim.shape[0]):
        g = 0 if prim[i] < 0 else mesh_of_tri[prim[i]] + 1
        count[g] += 1
    starts[0] = 0
    for g in range(n_groups):
        starts[g + 1] = starts[g] + count[g]
        count[g] = starts[g]
    for i in range(prim.shape[0]):
        g = 0 if prim[i] < 0 else mesh_of_tri[prim[i]] + 1
        order[count[g]] = i
        count[g] += 1


def _accumulate_repeated(out, pix, idx, scale, w, values, bg, unique):  # pragma: no cover
    """``out[pix[idx]] += (scale w[idx])[:, None] values``; where pixels may repeat (not
    ``unique``), summed per pixel in ray order first (as ``np.bincount``). ``bg`` (not
    empty): the values are the background at each ray's pixel, ``values`` unused. One
    thread (the order of the sums)."""
    tmp = out if unique else np.zeros_like(out)
    for r in range(idx.shape[0]):
        j = idx[r]
        p = pix[j]
        f = scale * w[j]
        for c in range(3):
            tmp[p, c] += f * (bg[p, c] if bg.shape[0] else values[r, c])
    if unique:
        return
    for p in range(out.shape[0]):
        for c in range(3):
            out[p, c] += tmp[p, c]


@_jit(inline="always")
def _reflect(px, py, pz, dx, dy, dz, mx, my, mz, gx, gy, gz, eps):  # pragma: no cover
    """The mirror ray of :meth:`Tracer._spawn` at ``p`` for the incoming ``d``: ``d``
    reflected about the unit shading normal (of ``m``) turned towards the incoming ray
    (about the face ``g`` where that would send it below the surface), from ``p`` moved
    ``eps`` off the face (:func:`.optics.offset_origins`)."""
    nlen = np.sqrt(mx * mx + my * my + mz * mz)
    if nlen > 1e-12:
        mx, my, mz = mx / nlen, my / nlen, mz / nlen
    else:
        mx, my, mz = gx, gy, gz
    dn = dx * mx + dy * my + dz * mz
    if not dn < 0.0:
        mx, my, mz = -mx, -my, -mz
    dk = dx * mx + dy * my + dz * mz
    rx, ry, rz = dx - 2.0 * dk * mx, dy - 2.0 * dk * my, dz - 2.0 * dk * mz
    dg = dx * gx + dy * gy + dz * gz
    side = -np.sign(dg)
    if np.sign(rx * gx + ry * gy + rz * gz) != side:
        rx, ry, rz = dx - 2.0 * dg * gx, dy - 2.0 * dg * gy, dz - 2.0 * dg * gz
    rl = np.sqrt(rx * rx + ry * ry + rz * rz)
    rx, ry, rz = rx / rl, ry / rl, rz / rl
    cos = rx * gx + ry * gy + rz * gz
    if cos == 0.0:
        cos = 1e-12 * (1.0 if side == 0.0 else side)
    ox, oy, oz, _ = offset_origin(px, py, pz, rx, ry, rz, gx, gy, gz, cos, eps)
    return ox, oy, oz, rx, ry, rz


def _reflect_rays(p, d, n, ng, keep, pos, eps, O, R):  # noqa: E741  # pragma: no cover
    """Mirror rays (:func:`_reflect`) where ``keep``, at row ``pos[i]``."""
    for i in prange(p.shape[0]):
        if not keep[i]:
            continue
        j = pos[i]
        O[j, 0], O[j, 1], O[j, 2], R[j, 0], R[j, 1], R[j, 2] = _reflect(
            p[i, 0], p[i, 1], p[i, 2], d[i, 0], d[i, 1], d[i, 2], n[i, 0], n[i, 1], n[i, 2],
            ng[i, 0], ng[i, 1], ng[i, 2], eps,
        )  # fmt: skip


camera_rays, camera_rays_serial = _both(_camera_rays)
mesh_hits, mesh_hits_serial = _both(_mesh_hits)
mesh_group, mesh_group_serial = _both(_mesh_group)
nearest, nearest_serial = _both(_nearest)
shadow_front, shadow_front_serial = _both(_shadow_front)
shadow_rays, shadow_rays_serial = _both(_shadow_rays)
shadow_cast, shadow_cast_serial = _both(_shadow_cast)
shadow_visibility, shadow_visibility_serial = _both(_shadow_visibility)
accumulate, accumulate_serial = _both(_accumulate)
sort_hits = _jit()(_sort_hits)
accumulate_repeated = _jit()(_accumulate_repeated)
reflect_rays, reflect_rays_serial = _both(_reflect_rays)
frame = _jit(parallel=True)(_frame)  # one pass over the image: always on every core
