"""Colour: RGB against spectral light transport.

The measurements are the spectral module's own benchmark,
``benchmarks/bench_spectral.py``, whose ``rows(quick)`` returns rows with the
study's columns; this module runs it and passes the rows on (filling the
columns it leaves out). Without that file the experiment is "not measured".
"""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vislight.apps.study.common import COLUMNS, Config, make_row
from vislight.io.output import save_figure

__all__ = ["bench_path", "run"]

#: Columns the study fills itself (the benchmark's own machine/reproduce are replaced).
_OWN = ("experiment", "variant", "renderer", "machine", "reproduce", "note")


def bench_path() -> Path:
    """Where ``bench_spectral.py`` lives: ``benchmarks/`` next to the package."""
    return Path(__file__).resolve().parents[2] / "benchmarks" / "bench_spectral.py"


def run(config: Config, log: Any = print) -> list[dict]:
    """Run ``benchmarks/bench_spectral.py``'s ``rows(quick)``; returns study rows."""
    from vislight.apps.study import Missing

    path = bench_path()
    if not path.exists():
        raise Missing(f"{path.name} (from the spectral issue) is not there yet")
    spec = importlib.util.spec_from_file_location("vislight_bench_spectral", path)
    module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
    try:
        spec.loader.exec_module(module)  # type: ignore[union-attr]
        raw = module.rows(config.quick)
    except Exception as exc:
        raise Missing(f"{path.name} failed: {type(exc).__name__}: {exc}") from exc
    rows = []
    for r in raw:
        values = {k: r[k] for k in COLUMNS if k in r and k not in _OWN}
        values.setdefault("pixels", r.get("points", ""))
        values.setdefault("time_ratio", r.get("ratio_vs_rgb", ""))
        extra = {k: r[k] for k in ("light", "mode", "bands") if r.get(k) is not None}
        values["note"] = "; ".join(
            [f"{k}={v}" for k, v in extra.items()]
            + ["from benchmarks/bench_spectral.py rows(); reference: exact spectral products"]
        )
        for key in ("triangles", "time_ms", "delta_e_mean", "delta_e_p95", "max_abs_255"):
            value = values.get(key, "")
            if value == "" or value is None:
                values[key] = 0 if key == "triangles" else math.nan
        variant = str(r.get("variant", "?"))
        renderer = str(r.get("renderer", "numpy"))
        rows.append(make_row("colour", variant, renderer, config, **values))
    log(f"  colour: {len(rows)} rows from {path.name}")
    return rows


def plot_colour(rows: Sequence[dict], out: Path, plt: Any) -> list[Path]:
    """This experiment's plots of ``rows`` into the folder ``out``; returns their paths."""

    def split(r: dict) -> tuple[str, str]:
        light, _, mode = str(r["variant"]).partition(" / ")
        return light, mode or light

    lights = list(dict.fromkeys(split(r)[0] for r in rows))
    modes = list(dict.fromkeys(split(r)[1] for r in rows))
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.2))
    width = 0.8 / max(1, len(modes))
    x = np.arange(len(lights))
    for k, mode in enumerate(modes):
        err = [next((float(r["delta_e_mean"]) for r in rows if split(r) == (li, mode)), np.nan)
               for li in lights]  # fmt: skip
        ax1.bar(x + (k - (len(modes) - 1) / 2) * width, err, width, label=mode)
    ax1.set_xticks(x, lights, fontsize=8, rotation=20)
    ax1.set_ylabel("mean CIEDE2000 vs exact spectral")
    ax1.set_title("colour: error of each mode, by light")
    ax1.legend(fontsize=7)
    ax1.grid(True, axis="y", alpha=0.3)

    def ratio(r: dict) -> float:
        value = r.get("time_ratio", "")
        return float(value) if value not in ("", None) else np.nan

    med = [np.nanmedian([ratio(r) for r in rows if split(r)[1] == m]) for m in modes]
    ax2.bar(np.arange(len(modes)), med, color="tab:gray")
    for k, value in enumerate(med):
        ax2.annotate(f"{value:.2f}x", (k, value), ha="center", fontsize=7, xytext=(0, 2),
                     textcoords="offset points")  # fmt: skip
    ax2.set_xticks(np.arange(len(modes)), modes, fontsize=8, rotation=20)
    ax2.set_yscale("log")
    ax2.set_ylabel("time / rgb time (median over groups)")
    ax2.set_title("colour: cost of each mode")
    ax2.grid(True, axis="y", which="both", alpha=0.3)
    fig.tight_layout()
    path = out / "colour.png"
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return [path]
