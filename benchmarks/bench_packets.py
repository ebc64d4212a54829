"""Embree's ray packets against single rays: the camera and shadow rays of one figure.

The scene is ``bench_mitsuba``'s direct-light figure: a sphere of 318,400 triangles on a
floor, 1024x768, a point light. Its camera rays are recorded from ``vl.raytrace``
(``record_rays=True``: one ray per pixel, in Embree's float32 frame) and replayed through
the figure's Embree scene, in the order the one-pass frame traces pixels (32x32 tiles):

- **single**: one ray at a time (:func:`vislight.rays._rtc_jit._cast`, ``rtcIntersect1``,
  the coherent hint the frame gives camera rays), the pixels of each tile row by row;
- **packets** of 2x2, 4x2 and 4x4 pixels (``rtcIntersect4/8/16``,
  :func:`vislight.rays._rtc_jit._cast_packets`), the packets of each tile in turn, each
  hit through :func:`~vislight.rays._rtc_jit.lane_hit` (a hit near a triangle's edge
  cast again alone: the single ray's hit to the bit); also as Embree gives them (no
  second cast), and with the incoherent flag.

The shadow rays are made from those hits: from each hit point facing the light (its
face normal turned to the eye), towards the point light, the origin moved off the
surface along the ray, ``tfar`` short of the light; cast one at a time
(``rtcOccluded1``) and as packets of the same pixels (``rtcOccluded4/8/16``, the lanes of
pixels without a shadow ray invalid).

Each variant on one core and on two (``numba.set_num_threads``), interleaved (single,
packets, single, ...), after a warm-up, ``--repeats`` times; reported: the median time
of each and, per repeat, the ratio of the single-ray time to the packet time (median
and range). The hits (primitive, geometry, ``t``, ``u``, ``v`` as float32 bits on every
hit; the occlusion flags) are compared with the single rays' and every difference is
reported: the packets are used only where they are the same to the bit.

Run ``python benchmarks/bench_packets.py`` (``--repeats N``, ``--json FILE``).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numba
import numpy as np

import vislight as vl
from vislight.rays import _rtc_jit, rtc
from vislight.renderers.raytrace import Tracer

sys.path.insert(0, str(Path(__file__).parent))
from bench_mitsuba import LIGHTS, figure_plotter  # noqa: E402

TILE = 32
#: Packet shapes (columns x rows of pixels) by width.
SHAPES = {4: (2, 2), 8: (4, 2), 16: (4, 4)}


def tile_order(w: int, h: int, pw: int = 1, ph: int = 1) -> np.ndarray:
    """Pixel indices (row-major) in the frame's order: 32x32 tiles row by row of tiles,
    inside a tile ``pw x ph`` packets row by row, inside a packet its pixels row by row
    (``pw = ph = 1``: the single rays' order, each tile's pixels row by row)."""
    rows, cols = np.divmod(np.arange(w * h), w)
    key = (rows // TILE) * ((w + TILE - 1) // TILE) + cols // TILE
    tr, tc = rows % TILE, cols % TILE
    packet = (tr // ph) * (TILE // pw) + tc // pw
    within = (tr % ph) * pw + tc % pw
    return np.lexsort((within, packet, key))


def shadow_rays(geo, o, d, hits, light):
    """One shadow ray per hit pixel whose face (turned to the eye) faces the light."""
    hit = hits.prim >= 0
    t = np.where(hit, hits.tfar, 0.0).astype(np.float64)
    p = o.astype(np.float64) + t[:, None] * d.astype(np.float64)
    tri = geo.tris[np.maximum(hits.prim, 0)]
    pts = geo.points - geo.center
    n = np.cross(pts[tri[:, 1]] - pts[tri[:, 0]], pts[tri[:, 2]] - pts[tri[:, 0]])
    n *= np.where(np.einsum("ij,ij->i", n, d) > 0, -1.0, 1.0)[:, None]
    to = np.asarray(light, np.float64) - geo.center - p
    dist = np.linalg.norm(to, axis=1)
    ld = to / np.maximum(dist, 1e-30)[:, None]
    valid = hit & (np.einsum("ij,ij->i", n, ld) > 0)
    eps = geo.eps
    so = (p + eps * ld).astype(np.float32)
    st = np.maximum(dist - 2 * eps, 0).astype(np.float32)
    return np.ascontiguousarray(so), np.ascontiguousarray(ld.astype(np.float32)), st, valid


def _outputs(n: int):
    return (
        np.full(n, -7, np.int64), np.full(n, -7, np.int32), np.zeros(n, np.float32),
        np.zeros(n, np.float32), np.zeros(n, np.float32), np.zeros(n, np.bool_),
    )  # fmt: skip


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=9)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)

    pl = figure_plotter()
    lighting = vl.Lighting(LIGHTS)
    rec = vl.raytrace(pl, lighting, max_depth=0, progress=False, record_rays=True)
    tracer = Tracer(vl.Scene.from_plotter(pl), lighting, max_depth=0)
    pl.close()
    geo = tracer.geometry
    w, h = rec.image.shape[1], rec.image.shape[0]
    cam = [(o, d) for kind, o, d, _ in rec.rays if kind == "intersect"]
    o_all = np.concatenate([c[0] for c in cam])[: w * h]
    d_all = np.concatenate([c[1] for c in cam])[: w * h]
    if o_all.shape[0] != w * h:
        raise RuntimeError(f"expected {w * h} camera rays, recorded {o_all.shape[0]}")
    o32 = np.ascontiguousarray(o_all - geo.center, dtype=np.float32)
    d32 = np.ascontiguousarray(d_all, dtype=np.float32)
    n = w * h
    inf = np.full(n, np.inf, np.float32)
    base = np.ascontiguousarray(geo.geom_base, dtype=np.int64)
    coherent, incoherent = rtc.query_arguments(True), rtc.query_arguments(False)
    every = np.ones(n, np.bool_)

    orders = {1: tile_order(w, h)}
    for width, (pw, ph) in SHAPES.items():
        orders[width] = tile_order(w, h, pw, ph)
    cams = {k: (np.ascontiguousarray(o32[ix]), np.ascontiguousarray(d32[ix]))
            for k, ix in orders.items()}  # fmt: skip
    light = next(lt for lt in LIGHTS if isinstance(lt, vl.PointLight)).position
    ref = rtc.nearest(geo.scene, o32, d32, inf, geom_base=base, coherent=True)
    so, sd, st, sv = shadow_rays(geo, o32, d32, ref, light)
    shadows = {k: tuple(np.ascontiguousarray(x[ix]) for x in (so, sd, st, sv))
               for k, ix in orders.items()}  # fmt: skip

    def single_cam():
        o, d = cams[1]
        out = _outputs(n)
        _rtc_jit._cast(geo.scene.handle, coherent, o, d, inf, False, base, *out)
        return out

    def packet_cam(width, flag=coherent, exact=True):
        o, d = cams[width]
        out = _outputs(n)
        _rtc_jit._cast_packets(geo.scene.handle, flag, o, d, inf, False, width, every, exact,
                               base, *out)  # fmt: skip
        return out

    def single_shadow():
        o, d, t, v = shadows[1]
        out = _outputs(n)
        idx = np.flatnonzero(v)  # only the rays there are (untimed: as the frame's)
        oo, dd, tt = o[idx], d[idx], t[idx]
        t0 = time.perf_counter()
        _rtc_jit._cast(geo.scene.handle, incoherent, oo, dd, tt, True, base, *out[:5],
                       out[5][: idx.size])  # fmt: skip
        return time.perf_counter() - t0, (idx, out[5][: idx.size])

    def packet_shadow(width):
        o, d, t, v = shadows[width]
        out = _outputs(n)
        t0 = time.perf_counter()
        _rtc_jit._cast_packets(geo.scene.handle, incoherent, o, d, t, True, width, v, False,
                               base, *out)  # fmt: skip
        return time.perf_counter() - t0, out[5]

    def timed(fn):
        def run():
            t0 = time.perf_counter()
            out = fn()
            return time.perf_counter() - t0, out

        return run

    variants = {"camera single": timed(single_cam)}
    for width in SHAPES:
        variants[f"camera packets of {width}"] = timed(lambda wd=width: packet_cam(wd))
    variants["camera packets of 8, as Embree gives them"] = timed(
        lambda: packet_cam(8, coherent, False)
    )
    variants["camera packets of 8, incoherent flag"] = timed(lambda: packet_cam(8, incoherent))
    variants["shadow single"] = single_shadow
    for width in SHAPES:
        variants[f"shadow packets of {width}"] = lambda wd=width: packet_shadow(wd)

    # --- bit identity: every packet variant against the single rays, pixel by pixel
    report: dict = {"rays": {"camera": n, "shadow": int(sv.sum())}, "identity": {}}
    cam1 = single_cam()
    inv1 = np.empty(n, np.int64)
    inv1[orders[1]] = np.arange(n)
    _, (idx1, occ1) = single_shadow()
    occ_by_pixel = np.zeros(n, np.bool_)
    occ_by_pixel[orders[1][idx1]] = occ1
    cases = (("", coherent, True), (", as Embree gives them", coherent, False),
             (", incoherent flag", incoherent, True))  # fmt: skip
    for width in SHAPES:
        for flag_name, flag, exact in cases:
            outp = packet_cam(width, flag, exact)
            inv = np.empty(n, np.int64)
            inv[orders[width]] = np.arange(n)
            a = [x[inv1] for x in cam1[:5]]
            b = [x[inv] for x in outp[:5]]
            hit = a[0] >= 0
            diff = {"prim": int((a[0] != b[0]).sum()), "geom": int((a[1] != b[1]).sum())}
            for name, k in (("t", 4), ("u", 2), ("v", 3)):
                diff[name] = int((a[k][hit].view(np.uint32) != b[k][hit].view(np.uint32)).sum())
            report["identity"][f"camera packets of {width}{flag_name}"] = diff
        _, occp = packet_shadow(width)
        occ_px = np.zeros(n, np.bool_)
        occ_px[orders[width]] = occp
        report["identity"][f"shadow packets of {width}"] = {
            "occluded": int((occ_px != occ_by_pixel).sum())
        }
    print(f"{n} camera rays, {report['rays']['shadow']} shadow rays ({w}x{h})")
    for name, diff in report["identity"].items():
        print(f"  {name}: differences {diff}")

    report["timing"] = {}
    for threads in (1, 2):
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
        for fn in variants.values():
            fn()  # warm-up (compiled and cached before)
        times: dict[str, list[float]] = {k: [] for k in variants}
        for _ in range(args.repeats):
            for name, fn in variants.items():
                times[name].append(fn()[0])
        rows = {}
        for name, ts in times.items():
            kind = name.split()[0]
            base_ts = times[f"{kind} single"]
            ratios = [b / t for b, t in zip(base_ts, ts, strict=True)]
            rows[name] = {
                "median_s": statistics.median(ts),
                "speedup_median": statistics.median(ratios),
                "speedup_range": [min(ratios), max(ratios)],
            }
        report["timing"][f"{threads} thread(s)"] = rows
        print(f"{threads} thread(s), {args.repeats} repeats, interleaved:")
        for name, r in rows.items():
            lo, hi = r["speedup_range"]
            print(f"  {name:40s} {r['median_s'] * 1e3:7.1f} ms   single / this "
                  f"{r['speedup_median']:.2f} ({lo:.2f}-{hi:.2f})")  # fmt: skip
    if args.json:
        args.json.write_text(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
