"""The shadow pass's compiled kernels: those built ahead of time where they are, else numba's.

:mod:`vislight.shadows.visibility` calls these. Each is the function of the same name in
:mod:`vislight.shadows._kernels_jit` (the numba source, and its documentation), run
through :mod:`vislight.rays.aot` when the extension built at install time has it and
the arguments have the types it was built for: no numba import, no compilation, the
same results to the bit. Otherwise (and for every other name of
:mod:`~vislight.shadows._kernels_jit`, looked up through this module) numba's kernel is
used, compiled on first use and cached.

Examples
--------
>>> import numpy as np
>>> from vislight.shadows import _kernels as kern
>>> key, third, forward = kern.edge_keys(np.array([[0, 1, 2]], np.int64), 3)
>>> key.tolist(), third.tolist(), forward.tolist()
([1, 6, 2], [2, 0, 1], [True, True, False])
"""

from __future__ import annotations

from typing import Any

import numpy as np

from vislight.rays import aot, rtc

__all__ = [
    "edge_groups", "edge_keys", "frame_visibility", "light_depths", "light_rays", "rasterize",
    "signed_volume",
]  # fmt: skip

#: :data:`vislight.shadows._kernels_jit.TILE`, ``RASTER_RUNS`` and ``MAP_SIZE``
#: (the same values, without numba's import; ``tests/test_aot.py`` holds them equal)
TILE, RASTER_RUNS, MAP_SIZE = 8, 16, 256


def _jit() -> Any:
    from vislight.shadows import _kernels_jit

    return _kernels_jit


def __getattr__(name: str) -> Any:
    """Every other name of :mod:`vislight.shadows._kernels_jit` (numba loads then)."""
    if name.startswith("__"):
        raise AttributeError(name)
    return getattr(_jit(), name)


def _serial(name: str, args: tuple) -> Any:
    done, out = aot.call(name, args)
    return out if done else getattr(_jit(), name)(*args)


def edge_keys(tris: Any, n_points: Any) -> Any:
    """:func:`vislight.shadows._kernels_jit.edge_keys`."""
    return _serial("edge_keys", (tris, n_points))


def edge_groups(key: Any, order: Any, third: Any, forward: Any, n_points: Any) -> Any:
    """:func:`vislight.shadows._kernels_jit.edge_groups`."""
    return _serial("edge_groups", (key, order, third, forward, n_points))


def signed_volume(pts: Any, tris: Any) -> Any:
    """:func:`vislight.shadows._kernels_jit.signed_volume`."""
    return _serial("signed_volume", (pts, tris))


def light_rays(*args: Any) -> tuple:
    """:func:`vislight.shadows._kernels_jit.light_rays` (the same arguments and results):
    its runs of points on a pool of threads, the outputs made here."""
    idx, fr = args[0], args[8]
    n, S = int(idx.shape[0]), int(fr.shape[0])
    out = (
        np.empty((n * S, 3), np.float32), np.empty((n * S, 3), np.float32),
        np.empty(n * S, np.float32), np.zeros(n * S, np.bool_), np.zeros(n * S, np.bool_),
    )  # fmt: skip
    runs = min(n, rtc._RUNS)
    if aot.run("light_rays_run", runs, (runs, *args, *out)):
        return out
    return _jit().light_rays(*args)


def frame_visibility(*args: Any) -> None:
    """:func:`vislight.shadows._kernels_jit.frame_visibility` (the same arguments): its
    runs of tile rows on a pool of threads."""
    h = args[4]
    runs = min((h + TILE - 1) // TILE, rtc._RUNS) if isinstance(h, int) else -1
    if runs < 0 or not aot.run("frame_run", runs, (runs, *args)):
        _jit().frame_visibility(*args)


def rasterize(mat: Any, w: Any, h: Any, pts: Any, tris: Any, bands: Any, ids: Any, zbuf: Any,
              tri_mesh: Any, cull: Any) -> Any:  # fmt: skip
    """:func:`vislight.shadows._kernels_jit.rasterize`: its three passes (points,
    triangles, bands) on a pool of threads."""
    args = (mat, w, h, pts, tris, bands, ids, zbuf, tri_mesh, cull)
    kinds = aot.EXPORTS["sort_run"][2]
    ok = (
        aot.available()
        and aot.matches(("f8[:, ::1]", "i8", "i8", "f8[:, ::1]", "i8[:, ::1]", "i8"), args[:6])
        and aot.matches(kinds[-4:-2], (cull, tri_mesh))
        and aot.matches(("i8[::1]", "f8[::1]"), (ids, zbuf))
        and bands > 0
    )
    if not ok:
        return _jit().rasterize(*args)
    n_pts = pts.shape[0]
    clip = np.empty((n_pts, 4))
    scr = np.empty((n_pts, 3))
    code = np.empty(n_pts, np.int64)
    aot.run("project_run", RASTER_RUNS, (RASTER_RUNS, mat, w, h, pts, clip, scr, code))
    n = tris.shape[0]
    rows = (h + bands - 1) // bands
    first = np.empty(n, np.int64)
    last = np.empty(n, np.int64)
    sort = (RASTER_RUNS, bands, rows, h, tris, code, scr, cull, tri_mesh, first, last)
    aot.run("sort_run", RASTER_RUNS, sort)
    tri = np.full(w * h, -1, np.int32)  # as numba's kernel
    aot.run("raster_band", bands, (rows, w, h, n, first, last, tris, clip, scr, ids, zbuf, tri))
    return tri


def light_depths(kind: Any, pos: Any, frame: Any, pts: Any, tris: Any, mesh_lo: Any,
                 mesh_hi: Any, ea: Any, eb: Any, c1: Any, c2: Any, edge_lo: Any, edge_hi: Any,
                 size: Any, near: Any, parts: Any) -> Any:  # fmt: skip
    """:func:`vislight.shadows._kernels_jit.light_depths`: per caster mesh, its parts
    and then its faces on a pool of threads (the same steps, in the same order)."""
    args = (kind, pos, frame, pts, tris, mesh_lo, mesh_hi, ea, eb, c1, c2, edge_lo, edge_hi,
            size, near)  # fmt: skip
    kinds = aot.EXPORTS["depth_part_run"][2][3:18]
    if not (aot.available() and aot.matches(kinds, args) and aot.matches(("i8",), (parts,))):
        return _jit().light_depths(*args, parts)
    faces = 6 if kind == 1 else 1
    out = np.full((4, 6, size, size), np.inf, np.float32)
    out[2] = -1.0
    Z = np.full((parts, faces, size, size), -np.inf)
    Zn = np.full((parts, faces, size, size), np.inf)
    C = np.zeros((parts, faces, size, size), np.bool_)
    B = np.zeros((parts, faces, size, size), np.bool_)
    span = np.empty((parts, faces, 4), np.int64)
    for m in range(mesh_lo.shape[0]):
        span[:, :, 0] = size
        span[:, :, 1] = -1
        span[:, :, 2] = size
        span[:, :, 3] = -1
        aot.run("depth_part_run", parts, (m, parts, *args, Z, Zn, C, B, span))
        aot.run("depth_fold_run", faces, (m, parts, size, Z, Zn, C, B, span, out))
    return out
