"""Writing the study: ``study.csv``, ``study.md`` and the PNG plots (matplotlib)."""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from vislight.apps.study.common import COLUMNS
from vislight.io.output import atomic_open, write_text

__all__ = [
    "read_csv",
    "read_meta",
    "rebuild",
    "write_csv",
    "write_markdown",
    "write_meta",
    "write_plots",
]

#: Columns shown in study.md (machine and reproduce are given once per section).
MD_COLUMNS = (
    "variant", "renderer", "scene", "triangles", "pixels", "lights", "alpha", "angle_deg",
    "offset", "depth", "time_ms", "time_ratio", "delta_e_mean", "delta_e_p95", "max_abs_255",
    "note",
)  # fmt: skip


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if value.is_integer() and abs(value) < 1e9:
            return str(int(value))
        if abs(value) >= 1e4 or abs(value) < 1e-3:
            return f"{value:.3g}"
        return f"{value:.3f}" if abs(value) < 10 else f"{value:.1f}"
    return str(value)


def _cell(value: Any) -> Any:
    """Integers stay integers through a read-back (``48``, not ``48.0``)."""
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return int(value)
    return value


def write_csv(rows: Sequence[dict], path: Path) -> Path:
    """Write the rows with the columns of :data:`~vislight.apps.study.common.COLUMNS`."""
    path = Path(path)
    with atomic_open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(COLUMNS), extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _cell(row.get(k, "")) for k in COLUMNS})
    return path


def read_csv(path: Path) -> list[dict]:
    """Read ``study.csv`` back (numbers as floats where they parse)."""
    rows = []
    with Path(path).open(encoding="utf-8") as fh:
        for raw in csv.DictReader(fh):
            row: dict[str, Any] = {}
            for k, v in raw.items():
                try:
                    row[k] = float(v) if k not in ("experiment", "variant", "note") else v
                except (TypeError, ValueError):
                    row[k] = v
            rows.append(row)
    return rows


def write_meta(meta: dict, out: Path) -> Path:
    """Write ``study.json``: the machine, command, repeats and what was not measured."""
    path = Path(out) / "study.json"
    write_text(path, json.dumps(meta, indent=1))
    return path


def read_meta(out: Path) -> dict:
    """Read ``study.json`` (empty if there is none)."""
    path = Path(out) / "study.json"
    return json.loads(path.read_text(encoding="utf-8")) if path.exists() else {}


def rebuild(
    out: Path,
    rows: Sequence[dict],
    meta: dict,
    plotters: Mapping[str, Callable[..., list[Path]]] | None = None,
) -> list[Path]:
    """Write the plots and ``study.md`` of ``rows`` into ``out``; returns the paths.

    ``plotters`` maps an experiment to its plot function (each experiment owns its
    plots: ``vislight.apps.study`` passes them); an experiment without one gets bars.
    """
    from vislight.apps.study.scaling import scaling_fits

    out = Path(out)
    plots = write_plots(rows, out, plotters) if rows else []
    plots += sorted(out.glob("*_images.png"))
    scaling = [r for r in rows if r["experiment"] == "scaling"]
    fits = scaling_fits(scaling) if scaling else []
    partial = meta.get("partial")
    header = (
        f"Machine: {meta.get('machine', '?')}.\n\n"
        f"Command: `{meta.get('command', 'vislight study')}` "
        f"({'quick' if meta.get('quick') else 'full'} run, {meta.get('seconds', '?')} s"
        + (f"; re-run since: {', '.join(partial)}" if partial else "")
        + f"). Time: median of {meta.get('repeats', '?')} repeats after a warm-up, variants "
        "alternated. Error: CIEDE2000 mean and p95 over the object's pixels, and the largest "
        "difference in 8-bit steps, of the 8-bit image against the exact reference rounded to "
        "8 bits (colour: float images against exact spectral products)."
    )
    md = write_markdown(rows, out / "study.md", header=header, missing=meta.get("missing"),
                        plots=plots, fits=fits)  # fmt: skip
    return [md, *plots]


def _experiments(rows: Sequence[dict]) -> list[str]:
    seen: list[str] = []
    for r in rows:
        if r["experiment"] not in seen:
            seen.append(r["experiment"])
    return seen


def write_markdown(
    rows: Sequence[dict],
    path: Path,
    *,
    header: str = "",
    missing: dict[str, str] | None = None,
    plots: Sequence[str] = (),
    fits: Sequence[dict] = (),
) -> Path:
    """Write ``study.md``: one table per experiment, the scaling fits, the plots."""
    lines = ["# What accuracy costs: the measured study", ""]
    if header:
        lines += [header, ""]
    for exp in _experiments(rows):
        sub = [r for r in rows if r["experiment"] == exp]
        cols = [c for c in MD_COLUMNS if any(r.get(c, "") != "" for r in sub)]
        lines += [f"## {exp}", "", f"Reproduce: `{sub[0]['reproduce']}`", ""]
        lines.append("| " + " | ".join(cols) + " |")
        lines.append("| " + " | ".join("---" for _ in cols) + " |")
        for r in sub:
            lines.append("| " + " | ".join(_fmt(r.get(c, "")) for c in cols) + " |")
        lines.append("")
    if fits:
        lines += ["## growth exponents (time ~ work^b)", ""]
        lines += ["| renderer | work | b | range |", "| --- | --- | --- | --- |"]
        for f in fits:
            lines.append(f"| {f['renderer']} | {f['work']} | {f['b']:.2f} | {f['range']} |")
        lines.append("")
    if missing:
        lines += ["## not measured", ""]
        for name, why in missing.items():
            lines.append(f"- **{name}**: {why}")
        lines.append("")
    if plots:
        lines += ["## plots", ""]
        for p in plots:
            lines.append(f"![{Path(p).stem}]({Path(p).name})")
        lines.append("")
    write_text(path, "\n".join(lines))
    return Path(path)


def write_plots(
    rows: Sequence[dict],
    out: Path,
    plotters: Mapping[str, Callable[..., list[Path]]] | None = None,
) -> list[Path]:
    """One or two PNGs per experiment present in ``rows``; returns their paths.

    ``plotters``: experiment -> ``plot(rows, out, plt)``, the experiment's own plots;
    experiments without one are drawn as bars (:func:`vislight.apps.study.plotting.bars`).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vislight.apps.study.plotting import bars

    out = Path(out)
    paths: list[Path] = []
    by = {e: [r for r in rows if r["experiment"] == e] for e in _experiments(rows)}
    plotters = plotters or {}
    for exp, sub in by.items():
        plot = plotters.get(exp)
        paths += plot(sub, out, plt) if plot is not None else bars(sub, out, plt, exp)
    return paths
