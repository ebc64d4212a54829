"""What the study's plots share: columns as arrays, Pareto fronts, markers, two generic plots.

Each experiment draws its own plots (``plot_<name>(rows, out, plt)`` in its module);
:func:`bars` and :func:`time_vs_change` are the plots of experiments with nothing more
particular to show.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vislight.io.output import save_figure

__all__ = [
    "INTERP_COLOURS",
    "MARKERS",
    "bars",
    "column",
    "matplotlib_null",
    "pareto",
    "time_vs_change",
]


def column(rows: Sequence[dict], key: str) -> np.ndarray:
    return np.array([float(r[key]) if r.get(key, "") != "" else np.nan for r in rows])


def pareto(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Indices of the points no other point beats in both x and y (lower is better)."""
    order = np.lexsort((y, x))
    front, best = [], np.inf
    for i in order:
        if y[i] < best:
            front.append(i)
            best = y[i]
    return np.array(front, dtype=int)


MARKERS = {"numpy+embree": "o", "vtk-builtin": "s", "shader": "^", "raytrace": "D",
            "numpy": "o", "numpy-float32": "v"}  # fmt: skip


INTERP_COLOURS = {"flat": "tab:red", "gouraud": "tab:orange", "phong": "tab:blue"}


def matplotlib_null() -> Any:
    """A tick formatter printing nothing (minor log ticks crowd small panels)."""
    from matplotlib.ticker import NullFormatter

    return NullFormatter()


def time_vs_change(rows: Sequence[dict], out: Path, plt: Any, name: str) -> list[Path]:
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for renderer in dict.fromkeys(r["renderer"] for r in rows):
        s = [r for r in rows if r["renderer"] == renderer]
        x, y = column(s, "time_ms"), column(s, "delta_e_mean")
        ax.scatter(x, y, marker=MARKERS.get(renderer, "o"), label=renderer)
        for r, xi, yi in zip(s, x, y, strict=True):
            ax.annotate(r["variant"], (xi, yi), fontsize=7, xytext=(3, 3),
                        textcoords="offset points")  # fmt: skip
    ax.set_xscale("log")
    ax.xaxis.set_minor_formatter(matplotlib_null())
    ax.set_xlabel("time, ms (median)")
    ax.set_ylabel("mean CIEDE2000 vs reference")
    ax.set_title(f"{name}: time against error")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    path = out / f"{name}.png"
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return [path]


def bars(rows: Sequence[dict], out: Path, plt: Any, name: str) -> list[Path]:
    fig, ax1 = plt.subplots(figsize=(max(5.0, 0.9 * len(rows) + 2), 4.0))
    labels = [f"{r['variant']}\n({r['renderer']})".replace("-", "-\n", 1) for r in rows]
    x = np.arange(len(rows))
    ax1.bar(x - 0.2, column(rows, "time_ms"), 0.4, color="tab:blue", label="time, ms")
    ax1.set_ylabel("time, ms (median)", color="tab:blue")
    ax2 = ax1.twinx()
    ax2.bar(x + 0.2, column(rows, "delta_e_mean"), 0.4, color="tab:orange", label="mean dE")
    ax2.set_ylabel("mean CIEDE2000 vs reference", color="tab:orange")
    ax2.set_ylim(0, max(1.0, 1.3 * float(np.nanmax(column(rows, "delta_e_mean")))))
    for xi, r in zip(x, rows, strict=True):
        if r.get("time_ratio", "") not in ("", None):
            ax1.annotate(
                f"{float(r['time_ratio']):.2f}x",
                (xi - 0.2, float(r["time_ms"])),
                ha="center",
                fontsize=7,
                xytext=(0, 2),
                textcoords="offset points",
            )
    # fmt: skip
    ax1.set_xticks(x, labels, fontsize=7)
    ax1.set_title(f"{name}: time and error")
    fig.tight_layout()
    path = out / f"{name}.png"
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return [path]
