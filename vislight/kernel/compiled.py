"""The light kernel compiled: :mod:`vislight.kernel.specification`'s arithmetic in numba.

Imported only by :func:`vislight.kernel.specification.compiled` (numba's import and the
kernels' loading cost a first call, not ``import vislight``). The formulas are those of
:func:`vislight.kernel.specification.sample_light` (docs/model.md, "The colour of a point" and
"Hard cases"), in the same order of operations but for the normalisation of in-range
vectors (:func:`unit`), so that the two agree to rounding (``tests/test_light_kernel.py``
holds them to 1e-12).

The cache: numba keeps compiled code next to this file (``vislight/__pycache__``, as in
a clone or an editable install) or, where that folder is read-only (site-packages), in
the user's cache folder (``NUMBA_CACHE_DIR``, else ``~/.cache/numba``). Where no folder
can be written, numba refuses ``cache=True`` at decoration time; the kernels are then
compiled in memory on each run (the same code, a slower first call), with a warning.

prange indices are unsigned: ``i - i`` (not ``0``) keeps a row index of the same type.
"""

from __future__ import annotations

import types
import warnings
from typing import Any

import numba
import numpy as np
from numba import prange

__all__ = ["sample", "sample_serial", "shade", "shade_serial", "weights", "weights_serial"]

_OPTIONS = dict(error_model="numpy", fastmath=False, nogil=True)
#: The largest float64: where a colour past float64's range saturates.
_TOP = float(np.finfo(np.float64).max)


def _jit(**options: Any) -> Any:
    """``numba.njit(cache=True)`` where a cache folder can be written, else in memory."""

    def decorate(fn: Any) -> Any:
        try:
            return numba.njit(cache=True, **_OPTIONS, **options)(fn)
        except RuntimeError as exc:  # numba: "cannot cache function ...: no locator"
            warnings.warn(
                f"vislight: numba cannot cache its kernels ({exc}); compiling in memory",
                RuntimeWarning,
                stacklevel=2,
            )
            return numba.njit(cache=False, **_OPTIONS, **options)(fn)

    return decorate


def _serial(fn: Any) -> Any:
    """``fn`` compiled for the calling thread only (``prange`` runs as ``range``).

    A copy under its own name: numba's cache index is named by the function's qualified
    name and does not tell a parallel compilation from a serial one.
    """
    copy = types.FunctionType(fn.__code__, fn.__globals__, fn.__name__ + "_serial")
    copy.__qualname__ = fn.__qualname__ + "_serial"
    copy.__doc__ = fn.__doc__
    return _jit(parallel=False)(copy)


@_jit(inline="always")
def one(lp, px, py, pz, ps, nx, ny, nz, n_ok, vx, vy, vz, blinn, expo, full):  # pragma: no cover
    """One light (a packed row) at one point; ``ps = max(|px|, |py|, |pz|)``.

    Returns ``(lx, ly, lz, d, f_att, f_spot, n.l, reach, front, S)``. With ``full`` False
    (the caller needs only the weights), ``f_att`` and ``f_spot`` are left at 0 where
    ``n.l <= 0`` or the normal is zero, where they multiply nothing.
    """
    kind = lp[0]
    if kind == 0.0:  # distant: l = -normalize(w), no attenuation
        lx, ly, lz = lp[1], lp[2], lp[3]
        dist = np.inf
        reach = True
    else:
        tx, ty, tz = lp[1] - px, lp[2] - py, lp[3] - pz
        dist = np.sqrt(tx * tx + ty * ty + tz * tz)
        reach = dist > 1e-12 * max(ps, lp[13])  # d = 0: only the light's ambient row
        if reach:
            lx, ly, lz = tx / dist, ty / dist, tz / dist
        else:
            lx, ly, lz = 0.0, 0.0, 0.0
    ndotl = nx * lx + ny * ly + nz * lz
    if not full and not (n_ok and ndotl > 0.0):
        return lx, ly, lz, dist, 0.0, 0.0, ndotl, reach, False, 0.0
    f_att = 1.0 if reach else 0.0
    f_spot = 1.0
    if kind != 0.0:
        if lp[12] != 0.0:
            denom = lp[9] + lp[10] * dist + lp[11] * dist * dist  # a + b d + c d^2
            if reach and denom > 0.0:
                f_att = 1.0 / denom
            else:
                reach = False
                f_att = 0.0
        if kind == 2.0:  # spot: cos(theta) = u.(-l), f_spot = cos^e inside the cone
            cos_t = -(lx * lp[4] + ly * lp[5] + lz * lp[6])
            if reach and cos_t >= lp[7]:
                f_spot = max(cos_t, 0.0) ** lp[8]
            else:
                reach = False
                f_spot = 0.0
    front = reach and n_ok and ndotl > 0.0
    s = 0.0
    if front:
        if blinn:  # S = max(n.h, 0)^(k alpha), h = normalize(v + l); v + l = 0: S = 0
            hx, hy, hz = vx + lx, vy + ly, vz + lz
            hl = np.sqrt(hx * hx + hy * hy + hz * hz)
            if hl > 1e-12:
                base = max((nx * hx + ny * hy + nz * hz) / hl, 0.0)
                s = 1.0 if expo == 0.0 else base**expo
        else:  # S = max(r.v, 0)^alpha, r.v = 2 (n.l)(n.v) - l.v
            nv = nx * vx + ny * vy + nz * vz
            lv = lx * vx + ly * vy + lz * vz
            base = max(2.0 * ndotl * nv - lv, 0.0)
            s = 1.0 if expo == 0.0 else base**expo
    return lx, ly, lz, dist, f_att, f_spot, ndotl, reach, front, s


@_jit(inline="always")
def unit(x, y, z, tiny):  # pragma: no cover
    """``(x, y, z)`` normalised at any scale, zero if not longer than ``tiny``; and ``!= 0``.

    The rule of :func:`vislight.core.geometry.unit_rows`: a vector whose squares could leave
    float64's range is divided by its largest component first. In ``[1e-150, 1e150]``
    the squares and their sum cannot overflow or lose the result to underflow, so the
    vector is divided by its length directly (the same value to rounding, 3 divisions
    fewer: about 15% of the kernel's time at 1 light).
    """
    big = max(max(abs(x), abs(y)), abs(z))
    if big >= 1e-150 and big <= 1e150:
        norm = np.sqrt(x * x + y * y + z * z)
        if not norm > tiny:
            return 0.0, 0.0, 0.0, False
        return x / norm, y / norm, z / norm, True
    if not big > 0.0:
        return 0.0, 0.0, 0.0, False
    x, y, z = x / big, y / big, z / big
    norm = np.sqrt(x * x + y * y + z * z)
    if not big * norm > tiny:
        return 0.0, 0.0, 0.0, False
    return x / norm, y / norm, z / norm, True


@_jit(inline="always")
def frame(i, P, N, V, eye_mode, escale, two_sided, ff):  # pragma: no cover
    """Point ``i``: ``p``, ``max_j |p_j|``, unit ``n`` (flipped two-sided), ``n != 0``, ``v``."""
    px, py, pz = P[i, 0], P[i, 1], P[i, 2]
    nx, ny, nz, n_ok = unit(N[i, 0], N[i, 1], N[i, 2], 1e-12)
    if eye_mode:  # v = normalize(eye - p)
        vx, vy, vz = V[0, 0] - px, V[0, 1] - py, V[0, 2] - pz
        eps = 1e-12 * escale
    else:  # one view vector per point, or one for all
        j = i if V.shape[0] > 1 else i - i
        vx, vy, vz = V[j, 0], V[j, 1], V[j, 2]
        eps = 1e-12
    vx, vy, vz, _ = unit(vx, vy, vz, eps)
    if two_sided:  # a back face is lit with n flipped towards the viewer
        if ff.shape[0] > 0:
            flip = ff[i] == 0
        else:
            flip = nx * vx + ny * vy + nz * vz < 0.0
        if flip:
            nx, ny, nz = -nx, -ny, -nz
    ps = max(max(abs(px), abs(py)), abs(pz))
    return px, py, pz, ps, nx, ny, nz, n_ok, vx, vy, vz


@_jit(inline="always")
def ambient(amb, dif, c0, c1, c2, LA):  # pragma: no cover
    """The ambient term ``R_a L_a`` (``R_a = amb c``) and the diffuse row ``R_d = dif c``
    of a point of colour ``c`` (ones without scalar colours): where :func:`shade`'s sum
    starts."""
    r0 = amb[0] * c0 * LA[0]
    g0 = amb[1] * c1 * LA[1]
    b0 = amb[2] * c2 * LA[2]
    return r0, g0, b0, dif[0] * c0, dif[1] * c1, dif[2] * c2


@_jit(inline="always")
def add_light(r, vk, dr, dg, db, spe, LDk, LSk, r0, g0, b0):  # pragma: no cover
    """The colour ``(r0, g0, b0)`` plus one light's ``f V (R_d L_d max(n.l, 0) + R_s L_s S)``,
    for :func:`one`'s result ``r`` where it reaches a front face (``r[8]``); ``vk`` the
    shadow factor ``V``, ``LDk``, ``LSk`` the light's diffuse and specular rows."""
    w = r[4] * r[5] * vk
    wd = w * r[6]
    ws = w * r[9]
    r0 += wd * (dr * LDk[0]) + ws * (spe[0] * LSk[0])
    g0 += wd * (dg * LDk[1]) + ws * (spe[1] * LSk[1])
    b0 += wd * (db * LDk[2]) + ws * (spe[2] * LSk[2])
    return r0, g0, b0


@_jit(inline="always")
def saturate(r0, g0, b0):  # pragma: no cover
    """A colour past float64's range at its largest value (docs/model.md, "Hard cases"):
    inf becomes the largest float, NaN stays NaN."""
    top = _TOP
    return (top if r0 > top else r0), (top if g0 > top else g0), (top if b0 > top else b0)


def sample(lp, P, N, V, blinn, expo, L, D, F, R, out_reach, out_front):  # pragma: no cover
    """:func:`one` at every point; ``N``, ``V`` unit (or zero) rows; ``R``: f_spot, n.l, S.

    ``D`` is the distance to the light (``inf`` for a distant one); the light's point and
    the distant flag of :class:`~vislight.kernel.specification.LightSample` are the packed
    row's ``lp[1:4]`` and ``lp[0] == 0``, read by the caller.
    """
    for i in prange(P.shape[0]):
        j = i if V.shape[0] > 1 else i - i
        nx, ny, nz = N[i, 0], N[i, 1], N[i, 2]
        n_ok = nx * nx + ny * ny + nz * nz > 0.25
        px, py, pz = P[i, 0], P[i, 1], P[i, 2]
        ps = max(max(abs(px), abs(py)), abs(pz))
        r = one(lp, px, py, pz, ps, nx, ny, nz, n_ok, V[j, 0], V[j, 1], V[j, 2], blinn, expo, True)
        L[i, 0], L[i, 1], L[i, 2] = r[0], r[1], r[2]
        D[i] = r[3]
        F[i] = r[4]
        R[i, 0], R[i, 1], R[i, 2] = r[5], r[6], r[9]
        out_reach[i] = r[7]
        out_front[i] = r[8]


def weights(
    P, N, V, eye_mode, escale, two_sided, ff, LP, blinn, expo, vis, WD, WS
):  # pragma: no cover
    """Per point and light: ``f_att f_spot V max(n.l, 0)`` into WD, ``... S`` into WS."""
    K = LP.shape[0]
    for i in prange(P.shape[0]):
        px, py, pz, ps, nx, ny, nz, n_ok, vx, vy, vz = frame(
            i, P, N, V, eye_mode, escale, two_sided, ff
        )
        for k in range(K):
            r = one(LP[k], px, py, pz, ps, nx, ny, nz, n_ok, vx, vy, vz, blinn, expo, False)
            if r[8]:
                w = r[4] * r[5] * vis[k, i if vis.shape[1] > 1 else i - i]
                WD[i, k] = w * r[6]
                WS[i, k] = w * r[9]
            else:
                WD[i, k] = 0.0
                WS[i, k] = 0.0


def shade(
    P, N, V, eye_mode, escale, two_sided, ff, LP, blinn, expo, vis,
    tint, amb, dif, spe, LA, LD, LS, out,
):  # pragma: no cover  # fmt: skip
    """The colour: ``R_a L_a + sum_k f V (R_d L_d,k max(n.l, 0) + R_s L_s,k S)``.

    ``R_a = amb tint[i]``, ``R_d = dif tint[i]`` (``tint``: scalar colours, or one row of
    ones); ``LA`` the sum of every light's ambient row (never attenuated). A sum past
    float64's range saturates at its largest value (docs/model.md, "Hard cases").

    Returns the number of points whose ``P`` or ``N`` row holds a NaN or an infinity
    (``x - x`` is 0 exactly for every finite ``x``, NaN otherwise) or whose ``tint`` is
    not in [0, 1]: the input checks in the same pass, for the caller to raise on.
    """
    K = LP.shape[0]
    bad = 0
    for i in prange(P.shape[0]):
        z = (P[i, 0] - P[i, 0]) + (P[i, 1] - P[i, 1]) + (P[i, 2] - P[i, 2])
        z += (N[i, 0] - N[i, 0]) + (N[i, 1] - N[i, 1]) + (N[i, 2] - N[i, 2])
        px, py, pz, ps, nx, ny, nz, n_ok, vx, vy, vz = frame(
            i, P, N, V, eye_mode, escale, two_sided, ff
        )
        t = i if tint.shape[0] > 1 else i - i
        c0, c1, c2 = tint[t, 0], tint[t, 1], tint[t, 2]
        if z != 0.0 or not (0.0 <= c0 <= 1.0 and 0.0 <= c1 <= 1.0 and 0.0 <= c2 <= 1.0):
            bad += 1
        r0, g0, b0, dr, dg, db = ambient(amb, dif, c0, c1, c2, LA)
        for k in range(K):
            r = one(LP[k], px, py, pz, ps, nx, ny, nz, n_ok, vx, vy, vz, blinn, expo, False)
            if r[8]:
                vk = vis[k, i if vis.shape[1] > 1 else i - i]
                r0, g0, b0 = add_light(r, vk, dr, dg, db, spe, LD[k], LS[k], r0, g0, b0)
        out[i, 0], out[i, 1], out[i, 2] = saturate(r0, g0, b0)
    return bad


sample_serial = _serial(sample)
sample = _jit(parallel=True)(sample)
weights_serial = _serial(weights)
weights = _jit(parallel=True)(weights)
shade_serial = _serial(shade)
shade = _jit(parallel=True)(shade)
