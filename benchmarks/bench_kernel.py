"""What ``vl.shade`` costs against a hand-written numba kernel of the same model.

``vl.shade`` runs on the light kernel (:mod:`vislight.kernel.specification`); the baseline is
the shortest numba kernel a user would write for the same model and the same inputs
(one fused loop over points and lights, ``parallel=True``, float64), without any of
``vl.shade``'s input checks. Both are compiled before timing. Timed interleaved
(a, b, a, b, ...), median of repeats, in one process: the ratios taken in the same run
are what count (docs/benchmarks.md).

Also measured: the light kernel alone (``light_kernel.shade_sum``, what ``vl.shade`` runs
after its checks) against the same baseline; the growth of ``vl.shade``'s time with points
and with lights, as the exponent ``b`` of ``t ~ c x^b`` fitted on a log-log line; and the
first-call cost (numba's import, loading the cached kernels, or compiling them anew with
an empty ``NUMBA_CACHE_DIR``) in fresh processes.

Run ``python benchmarks/bench_kernel.py`` (``--quick`` for a short check, ``--json FILE``
to keep the numbers).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

import numba
import numpy as np
from numba import prange

import vislight as vl
from vislight.kernel.specification import shade_sum

N_FRAME = 1024 * 768  # a 1024x768 frame's worth of points: 786k


@numba.njit(parallel=True, fastmath=False, error_model="numpy", cache=True)
def hand_kernel(P, N, eye, LP, LD, LS, kd, ks, ka, LA, alpha, out):  # pragma: no cover
    """Phong with point lights (attenuation a + b d + c d^2), written directly."""
    for i in prange(P.shape[0]):
        nx, ny, nz = N[i, 0], N[i, 1], N[i, 2]
        nl = np.sqrt(nx * nx + ny * ny + nz * nz)
        if nl > 0:
            nx, ny, nz = nx / nl, ny / nl, nz / nl
        vx, vy, vz = eye[0] - P[i, 0], eye[1] - P[i, 1], eye[2] - P[i, 2]
        vl_ = np.sqrt(vx * vx + vy * vy + vz * vz)
        vx, vy, vz = vx / vl_, vy / vl_, vz / vl_
        r, g, b = ka[0] * LA[0], ka[1] * LA[1], ka[2] * LA[2]
        for k in range(LP.shape[0]):
            lx, ly, lz = LP[k, 0] - P[i, 0], LP[k, 1] - P[i, 1], LP[k, 2] - P[i, 2]
            d = np.sqrt(lx * lx + ly * ly + lz * lz)
            lx, ly, lz = lx / d, ly / d, lz / d
            ndl = nx * lx + ny * ly + nz * lz
            if ndl <= 0:
                continue
            f = 1.0 / (LP[k, 3] + LP[k, 4] * d + LP[k, 5] * d * d)
            rv = 2.0 * ndl * (nx * vx + ny * vy + nz * vz) - (lx * vx + ly * vy + lz * vz)
            s = max(rv, 0.0) ** alpha
            r += f * (kd[0] * LD[k, 0] * ndl + ks[0] * LS[k, 0] * s)
            g += f * (kd[1] * LD[k, 1] * ndl + ks[1] * LS[k, 1] * s)
            b += f * (kd[2] * LD[k, 2] * ndl + ks[2] * LS[k, 2] * s)
        out[i, 0], out[i, 1], out[i, 2] = r, g, b


def scene(n_points: int, n_lights: int, seed: int = 0):
    """Points on a unit sphere seen from (0, 0, 5), ``n_lights`` attenuated point lights."""
    rng = np.random.default_rng(seed)
    n = rng.normal(size=(n_points, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    p = n.copy()
    lights = [vl.AmbientLight(0.1)] + [
        vl.PointLight(
            tuple(3.0 * rng.normal(size=3) + (0, 0, 2)),
            color=tuple(rng.random(3)),
            attenuation=(0.5, 0.05, 0.02),
        )
        for _ in range(n_lights)
    ]
    return p, n, (0.0, 0.0, 5.0), lights, vl.Material.preset("jade")


def hand_args(p, n, eye, lights, mat):
    pts = [x for x in lights if isinstance(x, vl.PointLight)]
    lp = np.array([[*x.position, *x.attenuation] for x in pts])
    ld = np.array([x.matrix[1] for x in pts])
    ls = np.array([x.matrix[2] for x in pts])
    la = sum(x.matrix[0] for x in lights)
    out = np.empty_like(p)
    return (p, n, np.array(eye), lp, ld, ls, mat.diffuse, mat.specular, mat.ambient, la,
            mat.shininess, out)  # fmt: skip


def interleaved(fns: dict, repeats: int) -> dict:
    for f in fns.values():
        f()  # warm-up (and compilation)
    times: dict[str, list] = {k: [] for k in fns}
    for _ in range(repeats):
        for k, f in fns.items():
            t0 = time.perf_counter()
            f()
            times[k].append(time.perf_counter() - t0)
    return {k: statistics.median(v) for k, v in times.items()}


def ratio_vs_hand(n_points: int, n_lights: int, repeats: int) -> dict:
    """``vl.shade`` and the light kernel alone (``shade_sum`` on checked inputs, into a
    preallocated output as the baseline writes) against the hand-written kernel."""
    p, n, eye, lights, mat = scene(n_points, n_lights)
    args = hand_args(p, n, eye, lights, mat)
    ref = vl.shade(p, n, eye, lights, mat)
    hand_kernel(*args)
    err = float(np.abs(args[-1] - ref).max())
    out, e = np.empty_like(p), np.asarray(eye, dtype=np.float64)
    rows = dict(ambient=mat.ambient, diffuse=mat.diffuse, specular=mat.specular)
    t = interleaved(
        {"vislight": lambda: vl.shade(p, n, eye, lights, mat), "hand": lambda: hand_kernel(*args),
         "kernel": lambda: shade_sum(p, n, lights, eye=e, shininess=mat.shininess, out=out,
                                     **rows)},
        repeats,
    )  # fmt: skip
    return {"points": n_points, "lights": n_lights, "vislight_s": t["vislight"],
            "hand_s": t["hand"], "kernel_s": t["kernel"], "ratio": t["vislight"] / t["hand"],
            "kernel_ratio": t["kernel"] / t["hand"], "max_abs_diff": err}  # fmt: skip


def exponent(xs, ts) -> float:
    """``b`` of ``t ~ c x^b`` (least squares on logs)."""
    return float(np.polyfit(np.log(xs), np.log(ts), 1)[0])


def growth(repeats: int, quick: bool) -> dict:
    sizes = [N_FRAME // 16, N_FRAME // 4, N_FRAME] if quick else [
        N_FRAME // 64, N_FRAME // 16, N_FRAME // 4, N_FRAME, 4 * N_FRAME]  # fmt: skip

    def time_shade(n_points: int, n_lights: int) -> float:
        p, n, eye, lights, mat = scene(n_points, n_lights)
        return interleaved({"x": lambda: vl.shade(p, n, eye, lights, mat)}, repeats)["x"]

    t_pts = [time_shade(s, 1) for s in sizes]
    nl = [1, 2, 4, 8, 16]
    t_l = [time_shade(N_FRAME // 4, k) for k in nl]
    return {"points": sizes, "seconds_by_points": t_pts,
            "exponent_points": exponent(sizes, t_pts), "lights": nl,
            "seconds_by_lights": t_l, "exponent_lights": exponent(nl, t_l)}  # fmt: skip


_FIRST_CALL = """
import time
t0 = time.perf_counter()
import numpy as np, vislight as vl
t1 = time.perf_counter()
p, n = np.zeros((100_000, 3)), np.ones((100_000, 3))  # past NUMPY_MAX: the compiled pass
vl.shade(p, n, (0, 0, 5), vl.PointLight((0, 0, 3)), vl.Material())
t2 = time.perf_counter()
vl.shade(p, n, (0, 0, 5), vl.PointLight((0, 0, 3)), vl.Material())
t3 = time.perf_counter()
print(t1 - t0, t2 - t1, t3 - t2)
"""


def first_call(repeats: int, cold: int) -> dict:
    """``import vislight`` and the first compiled ``shade`` in fresh processes: ``repeats``
    on the warm numba cache, ``cold`` with an empty ``NUMBA_CACHE_DIR`` (compiled anew)."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))

    def run(env) -> list[float]:
        out = subprocess.run([sys.executable, "-c", _FIRST_CALL], capture_output=True,
                             text=True, env=env, check=True).stdout.split()  # fmt: skip
        return [float(x) for x in out]

    a = np.array([run(env) for _ in range(repeats)])
    res = {"import_s": float(np.median(a[:, 0])), "first_shade_s": float(np.median(a[:, 1])),
           "second_shade_s": float(np.median(a[:, 2]))}  # fmt: skip
    if cold:
        colds = []
        for _ in range(cold):
            with tempfile.TemporaryDirectory() as folder:
                colds.append(run(dict(env, NUMBA_CACHE_DIR=folder))[1])
        res["first_shade_cold_s"] = float(np.median(colds))
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json")
    args = ap.parse_args()
    reps = 5 if args.quick else 15
    res = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, numba {numba.__version__} "
        f"({numba.config.NUMBA_NUM_THREADS} threads)",
        "vs_hand": [ratio_vs_hand(N_FRAME, k, reps) for k in (1, 8)],
        "first_call": first_call(3 if args.quick else 7, 1 if args.quick else 3),
        "growth": growth(3 if args.quick else 7, args.quick),
    }
    for r in res["vs_hand"]:
        print(f"shade {r['points']} points x {r['lights']} lights: vislight "
              f"{r['vislight_s']*1e3:.1f} ms, hand-written numba {r['hand_s']*1e3:.1f} ms, "
              f"ratio {r['ratio']:.2f} "
              f"(max |diff| {r['max_abs_diff']:.1e}); the light kernel alone "
              f"{r['kernel_s']*1e3:.1f} ms, ratio {r['kernel_ratio']:.2f}")  # fmt: skip
    fc = res["first_call"]
    print(f"fresh process: import vislight {fc['import_s']:.2f} s, first shade (100k points) "
          f"{fc['first_shade_s']:.2f} s, second {fc['second_shade_s']*1e3:.2f} ms; first "
          f"shade compiling anew (empty NUMBA_CACHE_DIR) "
          f"{fc.get('first_shade_cold_s', float('nan')):.2f} s")  # fmt: skip
    g = res["growth"]
    print(f"growth: time ~ points^{g['exponent_points']:.2f}, ~ lights^{g['exponent_lights']:.2f}")
    print(res["machine"])
    if args.json:
        from vislight.io.output import write_text

        write_text(args.json, json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
