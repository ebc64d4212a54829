"""What a new process pays for its first figure: vislight against plain PyVista.

Every measurement is a whole process (``python -c ...`` or ``vislight demo``), started
from nothing, timed from its start to its exit, so that imports, numba's start, cache
loads and compilation all count. The figures:

- ``demo``: ``vislight demo -o FILE`` (the README's first command: the shader backend
  with exact shadows, 1600x1200);
- ``shadowed``: a sphere on a plane at 400x300 under one shadow-casting spotlight, the
  shader backend (``lighting.apply(pl, backend="shader")`` + ``screenshot``);
- ``raytraced``: the same scene through ``vl.raytrace`` (the one-pass frame);
- ``raytraced_point``: the same sphere on the plane under one shadow-casting point light,
  through ``vl.raytrace``;
- ``demo_raytrace``: ``vislight demo --backend raytrace -o FILE`` (the demo scene, traced
  by the wavefront: scalar colours, a mirror floor);
- ``pyvista``: the same scene in plain PyVista with ``enable_shadows()`` (VTK's shadow
  maps), the baseline: ``shadowed`` and ``demo`` are given against it;
- ``import``: ``import pyvista, vislight`` against ``import pyvista`` alone.

Each Python figure also reports whether numba was imported (``numba`` in the output:
the states where it was, per figure); the kernels compiled at install time load none.

Each in three states of the caches:

- ``warm``: as installed, numba's cache filled (each figure run once first);
- ``cold``: numba's cache empty (``NUMBA_CACHE_DIR`` a new empty folder per process):
  what a new environment pays where the kernels compiled at install time
  (``vislight.rays._aot``) are used and numba compiles the rest;
- ``jit``: numba's cache empty and ``VISLIGHT_KERNELS=jit``: what a new environment
  pays with every kernel compiled by numba on first use (vislight without the install
  step);
- ``jitwarm``: ``VISLIGHT_KERNELS=jit`` with numba's cache filled: numba's start and its
  cached code, what every new process paid before the install step.

The states and figures are timed interleaved (each repeat runs every one in turn), so a
change of load hits them alike; the figures are medians, the ratios taken from them.
``--fresh-venv`` also makes a new virtual environment, times ``pip install`` of this
tree into it (the install-time compile included) and its first ``vislight demo``
against a second one.

``--kernels`` times, in one process per figure with numba's cache empty and
``VISLIGHT_KERNELS=jit``, the first call of every numba dispatcher (its compilation):
where a new environment's time goes, kernel by kernel.

Run ``python benchmarks/bench_startup.py`` (``--quick``: 1 repeat, no ``jit`` demo;
``--json FILE`` keeps the numbers). On 2 shared cores a cold ``jit`` figure takes
minutes: ``--states warm,cold`` leaves it out.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

SCENE = """
import pyvista as pv
pl = pv.Plotter(off_screen=True, window_size=(400, 300))
pl.add_mesh(pv.Plane(i_size=6, j_size=6), color="white")
pl.add_mesh(pv.Sphere(center=(0, 0, 1)), color="tan", smooth_shading=True)
"""
LIGHTS = (
    "lighting = vl.Lighting([vl.AmbientLight(0.15), "
    "vl.SpotLight((2, -2, 5), (-2, 2, -5), cutoff=50, shadows=True)])\n"
)
SCRIPTS = {
    "shadowed": "import vislight as vl\n"
    + SCENE
    + LIGHTS
    + "lighting.apply(pl, backend='shader')\npl.screenshot(OUT)\n",
    "raytraced": "import vislight as vl\n"
    + SCENE
    + LIGHTS
    + "vl.raytrace(pl, lighting).save(OUT)\n",
    "pyvista": SCENE
    + "pl.add_light(pv.Light(position=(2, -2, 5), focal_point=(0, 0, 0), positional=True, "
    "cone_angle=50))\npl.enable_shadows()\npl.screenshot(OUT)\n",
    "raytraced_point": "import vislight as vl\n"
    + SCENE
    + "lighting = vl.Lighting([vl.AmbientLight(0.15), vl.PointLight((2, -2, 5), shadows=True)])\n"
    + "vl.raytrace(pl, lighting).save(OUT)\n",
    "import": "import pyvista\nimport vislight\n",
    "import_pyvista": "import pyvista\n",
}


#: Appended to each Python figure: whether numba was imported, on stderr.
NUMBA_PROBE = "\nimport sys\nprint('NUMBA', 'numba' in sys.modules, file=sys.stderr)\n"
#: ``figure/state`` keys whose process imported numba (filled by :func:`_time`).
NUMBA_LOADED: set[str] = set()


def _command(figure: str, python: str, out: str) -> list[str]:
    if figure in ("demo", "demo_raytrace"):
        exe = os.path.join(os.path.dirname(python), "vislight")
        extra = ["--backend", "raytrace"] if figure == "demo_raytrace" else []
        return [exe, "demo", *extra, "-o", out]
    return [python, "-c", f"OUT = {out!r}\n" + SCRIPTS[figure] + NUMBA_PROBE]


def _env(state: str, scratch: str) -> dict[str, str]:
    env = dict(os.environ)
    env.pop("VISLIGHT_KERNELS", None)
    env["VTK_DEFAULT_OPENGL_WINDOW"] = "vtkEGLRenderWindow"  # both sides headless EGL
    if state in ("cold", "jit"):
        env["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="numba-", dir=scratch)
    if state in ("jit", "jitwarm"):
        env["VISLIGHT_KERNELS"] = "jit"
    return env


def _time(figure: str, state: str, python: str, scratch: str) -> float:
    out = os.path.join(scratch, f"{figure}-{state}.png")
    env = _env(state, scratch)
    t0 = time.perf_counter()
    done = subprocess.run(_command(figure, python, out), env=env, capture_output=True, text=True)
    seconds = time.perf_counter() - t0
    if done.returncode:
        raise RuntimeError(f"{figure} ({state}) failed:\n{done.stderr[-2000:]}")
    if "NUMBA True" in done.stderr:
        NUMBA_LOADED.add(f"{figure}/{state}")
    if state != "warm" and "NUMBA_CACHE_DIR" in env:
        shutil.rmtree(env["NUMBA_CACHE_DIR"], ignore_errors=True)
    return seconds


def measure(figures: list[str], states: list[str], repeats: int, python: str) -> dict:
    """Median seconds per ``figure/state``, timed interleaved after one warm run each."""
    scratch = tempfile.mkdtemp(prefix="bench-startup-")
    try:
        for figure in figures:  # warm numba's own cache (and the OS's file cache)
            for state in {"warm", "jitwarm"} & {"warm", *states}:
                _time(figure, state, python, scratch)
        runs: dict[str, list[float]] = {}
        for _ in range(repeats):
            for state in states:
                for figure in figures:
                    if figure in ("pyvista", "import", "import_pyvista") and state != "warm":
                        continue  # no numba in these
                    if state == "jit" and figure.startswith("demo") and QUICK:
                        continue
                    key = f"{figure}/{state}"
                    runs.setdefault(key, []).append(_time(figure, state, python, scratch))
                    print(f"{key}: {runs[key][-1]:.2f} s", flush=True)
        return {k: statistics.median(v) for k, v in runs.items()}
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def fresh_venv(root: str) -> dict:
    """A new venv: ``pip install`` of ``root`` (timed), then two ``vislight demo`` runs."""
    scratch = tempfile.mkdtemp(prefix="bench-venv-")
    try:
        venv = os.path.join(scratch, "venv")
        subprocess.run([sys.executable, "-m", "venv", venv], check=True)
        python = os.path.join(venv, "bin", "python")
        t0 = time.perf_counter()
        subprocess.run([python, "-m", "pip", "install", "-q", root], check=True)
        install = time.perf_counter() - t0
        env = _env("warm", scratch)
        env.pop("NUMBA_CACHE_DIR", None)
        demos = []
        for k in range(2):
            out = os.path.join(scratch, f"demo{k}.png")
            t0 = time.perf_counter()
            subprocess.run(_command("demo", python, out), env=env, check=True,
                           capture_output=True)  # fmt: skip
            demos.append(time.perf_counter() - t0)
        return {"install": install, "first_demo": demos[0], "second_demo": demos[1],
                "first_over_second": demos[0] / demos[1]}  # fmt: skip
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


QUICK = False
#: The figures given against plain PyVista's and against their own warm run.
FIGURES = ("shadowed", "raytraced", "raytraced_point", "demo", "demo_raytrace")

#: Runs a figure's script with every numba dispatcher's first call timed (compile or load).
KERNEL_TIMER = """
import sys, time
from numba.core import dispatcher
orig = dispatcher.Dispatcher._compile_for_args
depth, rec = [0], []
def timed(self, *a, **k):
    depth[0] += 1
    t0 = time.perf_counter()
    try:
        return orig(self, *a, **k)
    finally:
        depth[0] -= 1
        rec.append((depth[0], self.py_func.__module__ + "." + self.py_func.__qualname__,
                    time.perf_counter() - t0))
dispatcher.Dispatcher._compile_for_args = timed
import atexit
atexit.register(lambda: print("KERNELS", repr(rec), file=sys.stderr))
"""


def kernel_compile_times(figure: str, python: str) -> dict:
    """Seconds of each numba dispatcher's first call in a new environment (nested calls
    are part of their caller's), and of the whole process."""
    scratch = tempfile.mkdtemp(prefix="bench-kernels-")
    try:
        out = os.path.join(scratch, "out.png")
        env = _env("jit", scratch)
        if figure == "demo":
            code = KERNEL_TIMER + f"sys.argv = ['vislight', 'demo', '-o', {out!r}]\n"
            code += "from vislight.apps.cli import main\nmain()\n"
        else:
            code = KERNEL_TIMER + f"OUT = {out!r}\n" + SCRIPTS[figure]
        t0 = time.perf_counter()
        done = subprocess.run([python, "-c", code], env=env, capture_output=True, text=True)
        total = time.perf_counter() - t0
        line = [x for x in done.stderr.splitlines() if x.startswith("KERNELS ")]
        if done.returncode or not line:
            raise RuntimeError(f"{figure} failed:\n{done.stderr[-2000:]}")
        import ast

        rec = ast.literal_eval(line[-1][len("KERNELS ") :])
        return {"process": total, **{name: s for d, name, s in rec if d == 0}}
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def main(argv: list[str] | None = None) -> int:
    global QUICK
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--states", default="warm,cold,jit")
    parser.add_argument(
        "--figures",
        default="import,import_pyvista,pyvista,shadowed,raytraced,raytraced_point,demo,"
        "demo_raytrace",
    )
    parser.add_argument("--fresh-venv", action="store_true")
    parser.add_argument("--kernels", action="store_true")
    parser.add_argument("--json", default=None)
    args = parser.parse_args(argv)
    QUICK = args.quick
    repeats = 1 if args.quick else args.repeats
    res = measure(args.figures.split(","), args.states.split(","), repeats, sys.executable)
    ratios = {}
    base = res.get("pyvista/warm")
    for key, value in res.items():
        if base and key.split("/")[0] in FIGURES:
            ratios[f"{key} - pyvista"] = value - base
            ratios[f"{key} / pyvista"] = value / base
    if "import/warm" in res and "import_pyvista/warm" in res:
        ratios["import vislight beyond pyvista"] = res["import/warm"] - res["import_pyvista/warm"]
    for figure in FIGURES:
        for state in ("cold", "jit", "jitwarm"):
            if f"{figure}/{state}" in res and f"{figure}/warm" in res:
                ratios[f"{figure}/{state} / {figure}/warm"] = (
                    res[f"{figure}/{state}"] / res[f"{figure}/warm"]
                )
    out = {"seconds": res, "ratios": ratios, "numba_imported": sorted(NUMBA_LOADED),
           "load": os.getloadavg()[0]}  # fmt: skip
    if args.kernels:
        out["kernels"] = {
            f: kernel_compile_times(f, sys.executable) for f in ("shadowed", "raytraced")
        }
    if args.fresh_venv:
        out["fresh_venv"] = fresh_venv(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    print(json.dumps(out, indent=1))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
