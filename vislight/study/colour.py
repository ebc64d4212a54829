"""Colour: RGB against spectral light transport.

The measurements are the spectral module's own benchmark,
``benchmarks/bench_spectral.py``, whose ``rows(quick)`` returns rows with the
study's columns; this module runs it and passes the rows on (filling the
columns it leaves out). Without that file the experiment is "not measured".
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path
from typing import Any

from .common import COLUMNS, Config, make_row

__all__ = ["bench_path", "run"]

#: Columns the study fills itself (the benchmark's own machine/reproduce are replaced).
_OWN = ("experiment", "variant", "renderer", "machine", "reproduce", "note")


def bench_path() -> Path:
    """Where ``bench_spectral.py`` lives: ``benchmarks/`` next to the package."""
    return Path(__file__).resolve().parents[2] / "benchmarks" / "bench_spectral.py"


def run(config: Config, log: Any = print) -> list[dict]:
    """Run ``benchmarks/bench_spectral.py``'s ``rows(quick)``; returns study rows."""
    from . import Missing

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
