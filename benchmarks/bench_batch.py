"""What a batch costs: frames per minute serially and on Dask, and where the time goes.

Measured, in one run on this machine:

1. **Frames per minute**, a 12-frame time series (a 20k-triangle surface, ray traced
   with shadows, 320x240, 1 sample): serially in this process (``workers=1``) and on a
   ``distributed.LocalCluster`` of 2 single-threaded worker processes, alternating
   serial, cluster, serial, cluster, ... (``--repeats``), median of the repeats. The
   cluster is started once, before; its start is reported on its own. Each repeat
   renders into a fresh folder (no resume).
2. **The scheduler's overhead per task**: ``client.submit`` of a no-op and its result,
   one at a time (round trip) and 200 at once (throughput), against a local call.
3. **A worker's first task against later ones**: on a fresh cluster, the first figure a
   worker renders (its plugin has imported vislight; the first render still opens a GL
   context and builds its BVH) against the median of its later ones; and the import of
   vislight in a fresh interpreter.
4. **BVH reuse**: a sweep of 6 camera azimuths over a 200k-triangle sphere, serially,
   with the worker's geometry cache on (one BVH) and off (six), alternating.

Absolute times vary from run to run (2 cores, Mesa llvmpipe); the ratios within a run
are the figures to quote (docs/benchmarks.md). Run
``python benchmarks/bench_batch.py`` (``--quick`` for a short check, ``--json FILE``).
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
from pathlib import Path

import numpy as np
import pyvista as pv

import vislight as vl  # noqa: I001  (sets the headless EGL window first)
from vislight.apps import batch
from vislight.io.output import write_text


def _series(folder: Path, n: int, res: int) -> list[str]:
    paths = []
    for k in range(n):
        surf = pv.Plane(i_resolution=res, j_resolution=res, i_size=2, j_size=2)
        x, y = surf.points[:, 0], surf.points[:, 1]
        surf.points[:, 2] = 0.3 * np.sin(3 * x + 0.4 * k) * np.cos(2 * y)
        surf["height"] = surf.points[:, 2]
        p = folder / f"wave_{k:03d}.vtk"
        surf.save(p)
        paths.append(str(p))
    return paths


def _noop(x: int) -> int:
    return x


def frames_per_minute(folder: Path, client, repeats: int, n: int, size) -> dict:
    paths = _series(folder, n, 100)  # 2 x 100 x 100 = 20k triangles
    opts = dict(size=size, backend="raytrace", samples=1, scalars="height", progress=False)
    serial, dask = [], []
    for r in range(repeats):  # alternating: serial, cluster, serial, cluster, ...
        t0 = time.perf_counter()
        m = vl.render_many(paths, folder / f"serial{r}", **opts)
        serial.append(time.perf_counter() - t0)
        assert m["summary"]["ok"] == n
        t0 = time.perf_counter()
        m = vl.render_many(paths, folder / f"dask{r}", client=client, **opts)
        dask.append(time.perf_counter() - t0)
        assert m["summary"]["ok"] == n
    same = all(
        (folder / f"serial0/{p.name}").read_bytes() == p.read_bytes()
        for p in (folder / "dask0").glob("*.png")
    )
    s, d = statistics.median(serial), statistics.median(dask)
    return {"frames": n, "size": list(size), "serial_s": serial, "dask_s": dask,
            "serial_fpm": 60 * n / s, "dask_fpm": 60 * n / d, "speedup": s / d,
            "byte_identical": same}  # fmt: skip


def scheduler_overhead(client, n: int) -> dict:
    client.submit(_noop, -1, pure=False).result()  # warm
    t0 = time.perf_counter()
    for i in range(n // 4):
        client.submit(_noop, i, pure=False).result()
    round_trip = (time.perf_counter() - t0) / (n // 4)
    t0 = time.perf_counter()
    client.gather([client.submit(_noop, i, pure=False) for i in range(n)])
    throughput = (time.perf_counter() - t0) / n
    t0 = time.perf_counter()
    for i in range(n):
        _noop(i)
    local = (time.perf_counter() - t0) / n
    return {"round_trip_ms": 1e3 * round_trip, "batched_ms_per_task": 1e3 * throughput,
            "local_call_us": 1e6 * local, "tasks": n}  # fmt: skip


def first_task(folder: Path, n: int, size) -> dict:
    from distributed import Client, LocalCluster

    (folder / "first").mkdir()
    paths = _series(folder / "first", n, 100)
    t0 = time.perf_counter()
    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                      dashboard_address=None) as lc, Client(lc) as client:  # fmt: skip
        start = time.perf_counter() - t0
        m = vl.render_many(paths, folder / "first-out", client=client, size=size,
                           backend="raytrace", samples=1, progress=False)  # fmt: skip
    figs = m["figures"]
    first = [f["seconds"] for f in figs if f["first_task"]]
    later = [f["seconds"] for f in figs if not f["first_task"]]
    code = "import time; t = time.perf_counter(); import vislight, pyvista.plotting; " \
           "print(time.perf_counter() - t)"  # fmt: skip
    imports = [float(subprocess.run([sys.executable, "-c", code], capture_output=True,
                                    text=True, check=True).stdout.split()[-1])
               for _ in range(2)]  # fmt: skip
    return {"cluster_start_s": start, "first_task_s": first,
            "later_task_median_s": statistics.median(later),
            "first_over_later": statistics.median(first) / statistics.median(later),
            "import_vislight_s": min(imports)}  # fmt: skip


def bvh_reuse(folder: Path, repeats: int, size) -> dict:
    sphere = pv.Sphere(theta_resolution=320, phi_resolution=320)  # ~200k triangles
    sphere.save(folder / "ball.vtk")
    (folder / "turn.toml").write_text(
        f'size = [{size[0]}, {size[1]}]\nbackend = "raytrace"\nsamples = 1\n'
        '[[meshes]]\npath = "ball.vtk"\n[sweep]\ncamera.azimuth = [0, 30, 60, 90, 120, 150]\n'
    )
    on, off = [], []

    for r in range(repeats):
        for kept, store in ((True, on), (False, off)):
            real = batch.keep_geometries
            if not kept:  # a worker without the cache: every figure builds its BVH
                batch.keep_geometries = lambda on=True, real=real: real(False)
            try:
                t0 = time.perf_counter()
                vl.render_many([str(folder / "turn.toml")], folder / f"turn{r}{kept}",
                               progress=False)  # fmt: skip
                store.append(time.perf_counter() - t0)
            finally:
                batch.keep_geometries = real
                batch.keep_geometries(False)
    return {"triangles": sphere.n_cells, "figures": 6, "cache_on_s": on, "cache_off_s": off,
            "off_over_on": statistics.median(off) / statistics.median(on)}  # fmt: skip


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    from distributed import Client, LocalCluster

    n = 6 if args.quick else 12
    size = (160, 120) if args.quick else (320, 240)
    repeats = 1 if args.quick else args.repeats
    out: dict = {"machine": f"{platform.machine()}, {os.cpu_count()} cores"}
    with tempfile.TemporaryDirectory() as d:
        folder = Path(d)
        t0 = time.perf_counter()
        with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                          dashboard_address=None) as lc, Client(lc) as client:  # fmt: skip
            out["cluster_start_s"] = time.perf_counter() - t0
            out["fpm"] = frames_per_minute(folder, client, repeats, n, size)
            out["overhead"] = scheduler_overhead(client, 50 if args.quick else 200)
        out["first"] = first_task(folder, n, size)
        out["bvh"] = bvh_reuse(folder, repeats, size)
    f, o, fi, b = out["fpm"], out["overhead"], out["first"], out["bvh"]
    print(out["machine"])
    print(
        f"frames/min ({f['frames']} frames {f['size'][0]}x{f['size'][1]} ray traced): "
        f"serial {f['serial_fpm']:.1f}, 2 workers {f['dask_fpm']:.1f} "
        f"(x{f['speedup']:.2f}); byte-identical: {f['byte_identical']}"
    )
    print(
        f"scheduler: round trip {o['round_trip_ms']:.1f} ms/task, batched "
        f"{o['batched_ms_per_task']:.2f} ms/task, local call {o['local_call_us']:.2f} us"
    )
    print(
        f"cluster start {out['cluster_start_s']:.1f} s; first task "
        f"{[round(x, 2) for x in fi['first_task_s']]} s vs later median "
        f"{fi['later_task_median_s']:.2f} s (x{fi['first_over_later']:.1f}); "
        f"import vislight {fi['import_vislight_s']:.1f} s"
    )
    print(
        f"BVH reuse ({b['triangles']} triangles, {b['figures']} figures): cache off/on "
        f"x{b['off_over_on']:.2f} (on {statistics.median(b['cache_on_s']):.1f} s, off "
        f"{statistics.median(b['cache_off_s']):.1f} s)"
    )
    print(f"load at end {out['load_at_end']:.1f}")
    if args.json:
        write_text(args.json, json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
