"""PyVista's own image tests under vislight's three backends.

Every plot of ``plots.py`` (PyVista's ``tests/plotting/test_plotting.py``, re-stated on
built-in meshes) is drawn plainly by PyVista, then taken over by each backend, and each
picture is compared with PyVista's:

- ``vtk`` / ``shader``: ``vl.Lighting.from_plotter(pl).apply(pl, backend=...)`` and a
  screenshot;
- ``raytrace``: ``vl.raytrace(pl, vl.Lighting.from_plotter(pl))``, the coverage from a
  second trace with ``alpha=True``.

Each result is one of ``same`` (p99 of the per-pixel difference over the covered pixels
<= 2/255), ``warned`` (differs, and a ``vl.ApproximationWarning`` was given),
``silent`` (differs, no warning) or ``error`` (an exception). The ray tracer's coverage is
also compared: IoU of the pixels covered in PyVista's picture and in the traced one.

Run (2 cores, Mesa llvmpipe: about 10 minutes for all plots and three backends)::

    python benchmarks/pyvista_suite/run.py --backends vtk,shader,raytrace

It writes ``benchmarks/pyvista_suite/results/latest.json`` and the tables of
``docs/pyvista-suite.md`` (``--no-docs`` leaves the docs alone); ``-k WORD`` runs the
plots whose name contains WORD, ``--save-images DIR`` keeps every picture.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
import traceback
import warnings
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path.insert(0, str(HERE))

SAME = 2.0 / 255.0  # p99 threshold
CHUNK = 20  # plots per worker process
IOU_GOOD = 0.9


def _rgba(pl: Any) -> np.ndarray:
    """The window's picture as RGB in [0, 1] plus coverage (alpha) in [0, 1]."""
    rgb = np.asarray(pl.screenshot(transparent_background=False, return_img=True))[..., :3]
    rgba = np.asarray(pl.screenshot(transparent_background=True, return_img=True))
    alpha = rgba[..., 3] if rgba.shape[-1] == 4 else np.full(rgb.shape[:2], 255)
    return np.concatenate([rgb, alpha[..., None]], axis=-1).astype(np.float64) / 255.0


def compare(ref: np.ndarray, img: np.ndarray) -> dict[str, float]:
    """p99 / max of |img - ref| over the covered pixels of either, and the coverage IoU."""
    if ref.shape[:2] != img.shape[:2]:
        return {"p99": 1.0, "max": 1.0, "iou": 0.0, "shape": list(img.shape[:2])}
    a, b = ref[..., 3] > 0.5, img[..., 3] > 0.5
    union = a | b
    diff = np.abs(ref[..., :3] - img[..., :3]).max(-1)
    region = diff[union] if union.any() else diff.ravel()
    inter = float((a & b).sum())
    iou = inter / float(union.sum()) if union.any() else 1.0
    return {
        "p99": float(np.percentile(region, 99)),
        "max": float(region.max()),
        "iou": iou,
        "changed": float((diff > SAME).mean()),
    }


def _approx(caught: list[warnings.WarningMessage]) -> tuple[list[str], list[str]]:
    import vislight as vl

    ours, others = [], []
    for w in caught:
        text = f"{w.category.__name__}: {w.message}"
        (ours if issubclass(w.category, vl.ApproximationWarning) else others).append(text)
    return sorted(set(ours)), sorted(set(others))


def take_over(pl: Any, backend: str, ref: np.ndarray, images: dict | None) -> dict[str, Any]:
    """Draw ``pl`` under ``backend`` and compare it with ``ref`` (PyVista's picture)."""
    import vislight as vl

    out: dict[str, Any] = {}
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            lighting = vl.Lighting.from_plotter(pl)
            if backend == "raytrace":
                # the picture a user gets (no alpha: colours not premultiplied, as GL's
                # screenshot), and the coverage from a second trace with alpha=True
                rgb = vl.raytrace(pl, lighting, progress=False).encoded("linear")[..., :3]
                cover = vl.raytrace(pl, lighting, alpha=True, progress=False).image
                alpha = cover[..., 3:] if cover.shape[-1] == 4 else np.ones(rgb.shape[:2] + (1,))
                img = np.round(np.clip(np.concatenate([rgb, alpha], axis=-1), 0, 1) * 255) / 255
            else:
                lighting.apply(pl, backend=backend)
                try:
                    pl.render()
                    img = _rgba(pl)
                finally:
                    lighting.remove(pl)
        except Exception as exc:  # noqa: BLE001 - the benchmark records every failure
            out.update(
                result="error",
                error=f"{type(exc).__name__}: {exc}",
                where=traceback.format_exc(limit=-3).strip().splitlines()[-3:],
            )
            img = None
    out["seconds"] = round(time.perf_counter() - t0, 3)
    out["warnings"], out["other_warnings"] = _approx(caught)
    if img is None:
        return out
    m = compare(ref, img)
    out.update({k: round(v, 4) if isinstance(v, float) else v for k, v in m.items()})
    if m["p99"] <= SAME:
        out["result"] = "same"
    else:
        out["result"] = "warned" if out["warnings"] else "silent"
    if images is not None:
        images[backend] = img
    return out


class Harness:
    """The ``before_close_callback`` every plot's ``show()`` calls before it closes."""

    def __init__(self, backends: list[str], save: Path | None, journal: Any = None) -> None:
        self.backends = backends
        self.save = save
        self.journal = journal  # a text file: one JSON line per image, as it is done
        self.records: list[dict[str, Any]] = []
        self.test = ""
        self.n = 0

    def __call__(self, pl: Any) -> None:
        name = self.test if self.n == 0 else f"{self.test}_{self.n}"
        self.n += 1
        rec: dict[str, Any] = {"plot": name, "window": list(pl.window_size)}
        first = _rgba(pl)
        pl.render()
        ref = _rgba(pl)  # the steady picture: a few plots change after their first render
        unsteady = compare(first, ref)["p99"]
        if unsteady > SAME:
            rec["unsteady_p99"] = round(unsteady, 4)
        images: dict[str, np.ndarray] | None = {"pyvista": ref} if self.save else None
        for backend in self.backends:
            rec[backend] = take_over(pl, backend, ref, images)
        if self.save and images:
            from PIL import Image

            self.save.mkdir(parents=True, exist_ok=True)
            row = np.concatenate([im[..., :3] for im in images.values()], axis=1)
            Image.fromarray((row * 255).round().astype(np.uint8)).save(self.save / f"{name}.png")
        self.records.append(rec)
        if self.journal is not None:
            self.journal.write(json.dumps({"record": rec}) + "\n")
            self.journal.flush()
        print(
            f"{name:55s} "
            + " ".join(
                f"{b}={rec[b]['result']}"
                + (f"(p99 {rec[b]['p99'] * 255:.0f})" if "p99" in rec[b] else "")
                for b in self.backends
            ),
            flush=True,
        )


def run(
    backends: list[str],
    names: list[str],
    size: int,
    save: Path | None,
    journal: Any = None,
) -> dict:
    """Draw the plots ``names`` in this process (see :func:`run_isolated`)."""
    import plots
    import pyvista as pv
    from pyvista.plotting import themes

    harness = Harness(backends, save, journal)
    original_show = pv.Plotter.show

    def show(self, *args, **kwargs):  # every show() hands its plotter to the harness
        kwargs["before_close_callback"] = harness
        kwargs.setdefault("auto_close", True)
        return original_show(self, *args, **kwargs)

    pv.Plotter.show = show
    pv.OFF_SCREEN = True
    failed_plots = {}
    plots_run = 0
    t0 = time.perf_counter()
    try:
        for name in names:
            body = plots.PLOTS[name]
            if journal is not None:
                journal.write(json.dumps({"start": name}) + "\n")
                journal.flush()
            pv.global_theme.load_theme(themes._TestingTheme())
            pv.global_theme.window_size = [size, size]
            harness.test, harness.n = name, 0
            plots_run += 1
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    body()
            except Exception as exc:  # noqa: BLE001
                failed_plots[name] = f"{type(exc).__name__}: {exc}"
                if journal is not None:
                    journal.write(json.dumps({"failed": name, "why": failed_plots[name]}) + "\n")
                    journal.flush()
                print(f"{name}: the plot itself failed: {exc}", flush=True)
            pv.close_all()
    finally:
        pv.Plotter.show = original_show
    import vislight

    return {
        "pyvista": pv.__version__,
        "vtk": pv.vtk_version_info and ".".join(map(str, pv.vtk_version_info)),
        "vislight": getattr(vislight, "__version__", "?"),
        "machine": f"{platform.machine()}, Mesa llvmpipe",
        "window": [size, size],
        "backends": backends,
        "seconds": round(time.perf_counter() - t0, 1),
        "plots_run": plots_run,
        "plots_failed_plainly": failed_plots,
        "left_out": plots.LEFT_OUT,
        "records": harness.records,
    }


def run_isolated(backends: list[str], names: list[str], size: int, save: Path | None) -> dict:
    """Draw the plots in worker processes; a plot that crashes one is an error, not the end.

    A worker draws the plots in order and writes each image's record as it is done; if it
    dies (a segmentation fault in a GL driver, say), the image it was drawing is recorded
    as an ``error`` for every backend and a new worker goes on with the next plot.
    """
    import subprocess
    import tempfile

    t0 = time.perf_counter()
    records: list[dict] = []
    failed: dict[str, str] = {}
    todo = list(names)
    while todo:
        # a fresh worker every CHUNK plots: a long-lived GL context crashed once in llvmpipe
        batch, rest = todo[:CHUNK], todo[CHUNK:]
        todo = batch
        with tempfile.NamedTemporaryFile("r", suffix=".jsonl", delete=False) as tmp:
            journal = Path(tmp.name)
        cmd = [sys.executable, __file__, "--worker", str(journal), "--size", str(size)]
        cmd += ["--backends", ",".join(backends), "--only", ",".join(todo)]
        if save is not None:
            cmd += ["--save-images", str(save)]
        rc = subprocess.run(cmd, check=False).returncode
        started, done = None, set()
        for line in journal.read_text().splitlines():
            item = json.loads(line)
            if "start" in item:
                started = item["start"]
                done.add(started)
            elif "record" in item:
                records.append(item["record"])
            elif "failed" in item:
                failed[item["failed"]] = item["why"]
        journal.unlink()
        todo = [n for n in todo if n not in done] + rest
        if rc != 0 and started is not None:
            crash = {"result": "error", "error": f"the process crashed (exit code {rc})"}
            n = sum(1 for r in records if r["plot"].startswith(started))
            plot = started if n == 0 else f"{started}_{n}"
            records.append({"plot": plot, **{b: dict(crash) for b in backends}})
            print(f"{plot}: crashed (exit code {rc}); going on with the next plot", flush=True)
        elif rc != 0:
            raise RuntimeError(f"a worker failed before drawing anything (exit code {rc})")
    import plots
    import pyvista as pv

    import vislight

    return {
        "pyvista": pv.__version__,
        "vtk": ".".join(map(str, pv.vtk_version_info)),
        "vislight": getattr(vislight, "__version__", "?"),
        "machine": f"{platform.machine()}, Mesa llvmpipe",
        "window": [size, size],
        "backends": backends,
        "seconds": round(time.perf_counter() - t0, 1),
        "plots_run": len(names),
        "plots_failed_plainly": failed,
        "left_out": plots.LEFT_OUT,
        "records": records,
    }


def summary(data: dict) -> dict[str, dict[str, int]]:
    out = {}
    for b in data["backends"]:
        counts = {"same": 0, "warned": 0, "silent": 0, "error": 0}
        for rec in data["records"]:
            counts[rec[b]["result"]] += 1
        if b == "raytrace":
            counts["iou<0.9"] = sum(
                1 for rec in data["records"] if rec[b].get("iou", 0.0) < IOU_GOOD
            )
            # the goal for the tracer: its coverage is GL's (IoU >= 0.9) on every
            # plot, apart from what it warns about
            counts["iou<0.9 silent"] = sum(
                1
                for rec in data["records"]
                if rec[b].get("iou", 0.0) < IOU_GOOD and not rec[b].get("warnings")
            )
        out[b] = counts
    return out


def markdown(data: dict) -> str:
    s = summary(data)
    lines = [
        "| backend | same (p99 <= 2/255) | differs, a warning says why | differs silently "
        "| error | raytrace IoU < 0.9 | of which without a warning |",
        "|---|---|---|---|---|---|---|",
    ]
    for b, c in s.items():
        lines.append(
            f"| {b} | {c['same']} | {c['warned']} | {c['silent']} | {c['error']} "
            f"| {c.get('iou<0.9', '')} | {c.get('iou<0.9 silent', '')} |"
        )
    lines += ["", "| plot | " + " | ".join(data["backends"]) + " |"]
    lines.append("|---" * (len(data["backends"]) + 1) + "|")
    for rec in data["records"]:
        cells = []
        for b in data["backends"]:
            r = rec[b]
            cell = r["result"]
            if "p99" in r:
                cell += f" {r['p99'] * 255:.0f}"
            if b == "raytrace" and "iou" in r:
                cell += f", IoU {r['iou']:.2f}"
            cells.append(cell)
        lines.append(f"| {rec['plot']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def write_docs(data: dict, path: Path) -> None:
    begin, end = "<!-- results: begin -->", "<!-- results: end -->"
    text = path.read_text() if path.exists() else f"{begin}\n{end}\n"
    head, _, rest = text.partition(begin)
    _, _, tail = rest.partition(end)
    block = (
        f"{begin}\n\nMeasured with PyVista {data['pyvista']}, VTK {data['vtk']}, "
        f"{data['window'][0]}x{data['window'][1]} windows, 2 cores, Mesa llvmpipe; "
        f"{len(data['records'])} images from {data.get('plots_run', '?')} plots, "
        f"{data['seconds']:.0f} s in all. Each cell: the result and the p99 difference "
        f"in 1/255 (raytrace: and the IoU of the covered pixels).\n\n{markdown(data)}\n\n{end}"
    )
    path.write_text(head + block + tail)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--backends", default="vtk,shader,raytrace")
    p.add_argument("-k", dest="keyword", default=None)
    p.add_argument("--size", type=int, default=300, help="window side in pixels")
    p.add_argument("--out", type=Path, default=HERE / "results" / "latest.json")
    p.add_argument("--save-images", type=Path, default=None)
    p.add_argument("--no-docs", action="store_true")
    p.add_argument("--in-process", action="store_true", help="no worker processes")
    p.add_argument("--worker", type=Path, default=None, help=argparse.SUPPRESS)
    p.add_argument("--only", default=None, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    backends = [b.strip() for b in args.backends.split(",") if b.strip()]
    for b in backends:
        if b not in ("vtk", "shader", "raytrace"):
            p.error(f"--backends: {b!r} is not one of vtk, shader, raytrace")
    import plots

    if args.only is not None:
        names = args.only.split(",")
    else:
        names = [n for n in plots.PLOTS if args.keyword is None or args.keyword in n]
    if args.worker is not None:  # one worker of run_isolated: its journal is the output
        with args.worker.open("a") as journal:
            run(backends, names, args.size, args.save_images, journal)
        return 0
    if args.in_process:
        data = run(backends, names, args.size, args.save_images)
    else:
        data = run_isolated(backends, names, args.size, args.save_images)
    data["summary"] = summary(data)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(data, indent=1) + "\n")
    print(json.dumps(data["summary"], indent=1))
    if not args.no_docs and args.keyword is None:
        write_docs(data, ROOT / "docs" / "pyvista-suite.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
