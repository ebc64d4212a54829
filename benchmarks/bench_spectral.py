"""What the RGB approximation of light costs in colour, and what exactness costs in time.

A ColorChecker chart (the 24 Ohta patches, 6 x 4, each a Material of
ambient 0.1, diffuse 0.8, white specular 0.2, shininess 20) on a plane,
1024 x 768 points (786k; 256 x 192 with ``--quick``), lit by one point light
and a weak ambient light of the same spectrum, for each named light. The
light's intensity puts its brightest linear-sRGB channel at 1, so images stay
displayable. Modes:

- ``rgb``: :func:`vislight.shade`, docs/model.md's componentwise ``R * L``;
- ``exact``: :func:`vislight.shade_exact` (products integrated against the
  CMFs, gamut=None): the reference, equal to ``shade_spectral(bands=471)``
  (tests/test_spectral.py);
- ``exact-lights``: :func:`vislight.shade` on :func:`vislight.exact_lights`
  (desaturated products: what the shader and ray tracer are fed);
- ``spectral-N``: :func:`vislight.shade_spectral` with N bands.

The last rows ("raytrace / <mode>") do the same for the ray tracer
(:func:`raytrace_rows`).

CIEDE2000 (vislight.core.color.delta_e, linear values clamped to [0, 1]) of each
mode's image against the reference. Times: median of ``repeats`` runs after
one warm-up for rgb/exact modes; spectral modes run once per light (their cost
does not depend on the light).

Run: ``python benchmarks/bench_spectral.py [--quick]``.
"""

from __future__ import annotations

import argparse
import functools
import statistics
import time
from collections.abc import Callable

import numpy as np

import vislight as vl
from vislight.core import color
from vislight.core.color import delta_e_stats

LIGHTS: dict[str, Callable[[], vl.SpectralColor]] = {
    "A": lambda: vl.illuminant("A"),
    "D65": lambda: vl.illuminant("D65"),
    "FL2": lambda: vl.illuminant("FL2"),
    "LED-B1": lambda: vl.illuminant("LED-B1"),
    "blackbody 2700 K": lambda: vl.blackbody(2700),
}


#: The patch used for the one-material timing (ColorChecker "bluish green", under FL2).
LIGHT_PATCH = 5


def chart(width: int, height: int):
    """Points, normals and patch index of a 6 x 4 chart filling a width x height grid."""
    x = (np.arange(width) + 0.5) / width
    y = (np.arange(height) + 0.5) / height
    gx, gy = np.meshgrid(x, y)
    pts = np.stack([(gx - 0.5) * 3.0, (0.5 - gy) * 2.25, np.zeros_like(gx)], -1).reshape(-1, 3)
    nrm = np.tile([0.0, 0.0, 1.0], (pts.shape[0], 1))
    patch = np.minimum((gy * 4).astype(int), 3) * 6 + np.minimum((gx * 6).astype(int), 5)
    return pts, nrm, patch.ravel()


def _scene(name: str):
    c = LIGHTS[name]()
    k = 1.0 / float(c.rgb.max())  # brightest channel at 1
    c = c.scaled(k)
    lights = [vl.AmbientLight(c.scaled(0.1)), vl.PointLight((0.8, 0.6, 2.5), color=c)]
    mats = [
        vl.Material(ambient=0.1, diffuse=0.8, specular=0.2, shininess=20,
                    color=vl.reflectance("ColorChecker N Ohta", p))
        for p in vl.spectral.reflectance_names()
    ]  # fmt: skip
    return lights, mats


def _render(mode: str, pts, nrm, patch, lights, mats) -> np.ndarray:
    out = np.empty_like(pts)
    eye = (0.0, 0.0, 3.0)
    for i, m in enumerate(mats):
        sel = patch == i
        p, n = pts[sel], nrm[sel]
        if mode == "rgb":
            out[sel] = vl.shade(p, n, eye, lights, m)
        elif mode == "exact":
            out[sel] = vl.shade_exact(p, n, eye, lights, m)
        elif mode == "exact-lights":
            out[sel] = vl.shade(p, n, eye, *vl.exact_lights(lights, m))
        else:
            out[sel] = vl.shade_spectral(p, n, eye, lights, m, bands=int(mode.split("-")[1]))
    return out


def _interleaved(fns: dict[str, Callable[[], np.ndarray]], repeats: int):
    """Median ms of each function, runs interleaved (a drift of the machine hits them alike)."""
    imgs = {k: f() for k, f in fns.items()}  # warm-up, and the images
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(repeats):
        for k, f in fns.items():
            t0 = time.perf_counter()
            f()
            times[k].append((time.perf_counter() - t0) * 1e3)
    return {k: statistics.median(v) for k, v in times.items()}, imgs


def _once(fn: Callable[[], np.ndarray]):
    t0 = time.perf_counter()
    img = fn()
    return (time.perf_counter() - t0) * 1e3, img


def _row(variant, mode, ms, rgb_ms, img, ref, points, light) -> dict:
    return {
        "experiment": "colour",
        "variant": variant,
        "triangles": 0,
        "time_ms": ms,
        **delta_e_stats(img, ref),
        "light": light,
        "mode": mode,
        "bands": int(mode.split("-")[1]) if mode.startswith("spectral") else None,
        "points": points,
        "ratio_vs_rgb": ms / rgb_ms,
    }


def rows(quick: bool = True, *, repeats: int | None = None) -> list[dict]:
    """One row per (light, mode): time_ms and CIEDE2000 against the exact reference.

    Keys: experiment ("colour"), variant ("<light> / <mode>"), triangles (0:
    point samples, no mesh), time_ms, delta_e_mean, delta_e_p95, max_abs_255,
    plus light, mode, bands, points, ratio_vs_rgb (time over the rgb mode's of
    the same run and light). The last rows ("one material / <mode>") time the
    modes on a single material covering every point (no per-patch overhead).
    """
    width, height = (256, 192) if quick else (1024, 768)
    bands = (4, 16) if quick else (4, 16, 47)
    reps = repeats or (3 if quick else 5)
    pts, nrm, patch = chart(width, height)
    npts = width * height
    shape = (height, width, 3)
    out = []
    for name in LIGHTS:
        lights, mats = _scene(name)
        cheap = {
            mode: functools.partial(_render, mode, pts, nrm, patch, lights, mats)
            for mode in ("rgb", "exact-lights", "exact")
        }
        ms, imgs = _interleaved(cheap, reps)
        for b in bands:
            mode = f"spectral-{b}"
            ms[mode], imgs[mode] = _once(
                functools.partial(_render, mode, pts, nrm, patch, lights, mats)
            )
        ref = imgs["exact"].reshape(shape)
        for mode in ms:
            out.append(_row(f"{name} / {mode}", mode, ms[mode], ms["rgb"],
                            imgs[mode].reshape(shape), ref, npts, name))  # fmt: skip
    # One material on every point: the per-call cost without 24 patches' overhead.
    lights, mats = _scene("FL2")
    m, eye = mats[LIGHT_PATCH], (0.0, 0.0, 3.0)
    one = {
        "rgb": lambda: vl.shade(pts, nrm, eye, lights, m),
        "exact-lights": lambda: vl.shade(pts, nrm, eye, *vl.exact_lights(lights, m)),
        "exact": lambda: vl.shade_exact(pts, nrm, eye, lights, m),
    }
    ms, imgs = _interleaved(one, reps)
    ref = imgs["exact"].reshape(shape)
    for mode in ms:
        img = imgs[mode].reshape(shape)
        out.append(
            _row(f"one material / {mode}", mode, ms[mode], ms["rgb"], img, ref, npts, "FL2")
        )
    out.extend(raytrace_rows(quick, reps))
    return out


def _raytrace_plotter(material: vl.Material, size: tuple[int, int]):
    import pyvista as pv

    pl = pv.Plotter(off_screen=True, window_size=size)
    pl.ren_win.SetMultiSamples(0)
    vl.set_material(pl.add_mesh(pv.Sphere(radius=0.5, theta_resolution=60, phi_resolution=60)),
                    material)  # fmt: skip
    vl.set_material(pl.add_mesh(pv.Plane(center=(0, 0, -0.5), i_size=3, j_size=3)), material)
    pl.camera_position = [(2.5, -2.5, 1.5), (0.0, 0.0, -0.2), (0.0, 0.0, 1.0)]
    return pl


def raytrace_rows(quick: bool, repeats: int) -> list[dict]:
    """The ray tracer (shadows, reflections, max_depth 2): RGB, exact products, N bands.

    A sphere on a plane, one material (ColorChecker "bluish green", reflectivity
    0.3), under FL2 (point light plus ambient 0.1); every product is in sRGB, so
    ``raytrace`` on :func:`vislight.exact_lights` is the exact reference
    (equal to 471 bands, tests/test_spectral.py).
    """
    size = (160, 120) if quick else (320, 240)
    bands = (4, 16) if quick else (4, 16, 47)
    m = vl.Material(ambient=0.1, diffuse=0.7, specular=0.3, shininess=20, reflectivity=0.3,
                    color=vl.reflectance("bluish green"))  # fmt: skip
    fl2 = vl.illuminant("FL2")
    lights = [vl.AmbientLight(fl2.scaled(0.1)), vl.PointLight((1.0, -1.0, 3.0), color=fl2)]
    exact, white = vl.exact_lights(lights, m)
    pl_m, pl_w = _raytrace_plotter(m, size), _raytrace_plotter(white, size)
    fns = {
        "rgb": lambda: vl.raytrace(pl_m, lights, max_depth=2).linear,
        "exact-lights": lambda: vl.raytrace(pl_w, exact, max_depth=2).linear,
    }
    ms, imgs = _interleaved(fns, repeats)
    for b in bands:
        ms[f"spectral-{b}"], imgs[f"spectral-{b}"] = _once(
            lambda b=b: vl.raytrace_spectral(pl_m, lights, bands=b, max_depth=2).linear
        )
    out = []
    for mode in ms:
        out.append(_row(f"raytrace / {mode}", mode, ms[mode], ms["rgb"], imgs[mode],
                        imgs["exact-lights"], size[0] * size[1], "FL2"))  # fmt: skip
    for pl in (pl_m, pl_w):
        pl.close()
    return out


def product_errors() -> list[dict]:
    """CIEDE2000 of the componentwise product per light and patch (flat, n.l = 1)."""
    table = []
    for name in LIGHTS:
        c = LIGHTS[name]()
        light = vl.DistantLight(color=c.scaled(1.0 / float(c.rgb.max())))
        for patch in vl.spectral.reflectance_names():
            m = vl.Material(ambient=0.0, diffuse=1.0, specular=0.0,
                            color=vl.reflectance("ColorChecker N Ohta", patch))  # fmt: skip
            exact = vl.spectral_products(light, m)[1]
            rgb = m.diffuse * light.matrix[1]
            table.append({
                "light": name, "patch": patch,
                "delta_e": float(color.delta_e(rgb, exact)),
            })  # fmt: skip
    return table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="256x192 points, bands 4 and 16")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print("Per-patch CIEDE2000 of R*L against the spectral product (flat, n.l = 1):")
    prod = product_errors()
    print(f"{'light':>18} {'mean':>6} {'p95':>6} {'max':>6}  worst patch")
    for name in LIGHTS:
        de = [r for r in prod if r["light"] == name]
        v = np.array([r["delta_e"] for r in de])
        worst = max(de, key=lambda r: r["delta_e"])["patch"]
        print(f"{name:>18} {v.mean():6.2f} {np.percentile(v, 95):6.2f} {v.max():6.2f}  {worst}")
    print()
    table = rows(args.quick, repeats=args.repeats)
    print(f"{'variant':<36} {'points':>7} {'time_ms':>9} {'x rgb':>6} "
          f"{'dE mean':>8} {'dE p95':>7} {'max/255':>8}")  # fmt: skip
    for r in table:
        print(
            f"{r['variant']:<36} {r['points']:>7} {r['time_ms']:9.1f} {r['ratio_vs_rgb']:6.2f} "
            f"{r['delta_e_mean']:8.3f} {r['delta_e_p95']:7.3f} {r['max_abs_255']:8.2f}"
        )


if __name__ == "__main__":
    main()
