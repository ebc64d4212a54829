"""Writing the study: ``study.csv``, ``study.md`` and the PNG plots (matplotlib)."""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..output import atomic_open, save_figure, write_text
from .common import COLUMNS, fit_exponent

__all__ = [
    "read_csv",
    "read_meta",
    "rebuild",
    "scaling_fits",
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
    """Write the rows with the columns of :data:`~vislight.study.common.COLUMNS`."""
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


def rebuild(out: Path, rows: Sequence[dict], meta: dict) -> list[Path]:
    """Write the plots and ``study.md`` of ``rows`` into ``out``; returns the paths."""
    out = Path(out)
    plots = write_plots(rows, out) if rows else []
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


def _num(rows: Sequence[dict], key: str) -> np.ndarray:
    return np.array([float(r[key]) if r.get(key, "") != "" else np.nan for r in rows])


def _pareto(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Indices of the points no other point beats in both x and y (lower is better)."""
    order = np.lexsort((y, x))
    front, best = [], np.inf
    for i in order:
        if y[i] < best:
            front.append(i)
            best = y[i]
    return np.array(front, dtype=int)


_MARKERS = {"numpy+embree": "o", "vtk-builtin": "s", "shader": "^", "raytrace": "D",
            "numpy": "o", "numpy-float32": "v"}  # fmt: skip
_COLOURS = {"flat": "tab:red", "gouraud": "tab:orange", "phong": "tab:blue"}


def _plot_interpolation(rows: Sequence[dict], out: Path, plt: Any) -> list[Path]:
    scenes = [s for s in ("sphere", "plane") if any(r["scene"] == s for r in rows)]
    renderers = list(dict.fromkeys(r["renderer"] for r in rows))
    paths = []
    fig, axes = plt.subplots(len(scenes), len(renderers), figsize=(4.6 * len(renderers),
                             3.9 * len(scenes)), squeeze=False)  # fmt: skip
    for i, scene in enumerate(scenes):
        for ax, renderer in zip(axes[i], renderers, strict=True):
            sub = [r for r in rows if r["scene"] == scene and r["renderer"] == renderer
                   and r["variant"] in _COLOURS]  # fmt: skip
            for interp in ("flat", "gouraud", "phong"):
                s = sorted((r for r in sub if r["variant"] == interp),
                           key=lambda r: float(r["triangles"]))  # fmt: skip
                if not s:
                    continue
                x, y = _num(s, "time_ms"), _num(s, "delta_e_mean")
                ax.plot(x, y, "-o", color=_COLOURS[interp], ms=4, lw=1, label=interp)
                for r, xi, yi in list(zip(s, x, y, strict=True))[:: max(1, len(s) // 4)]:
                    ax.annotate(f"{int(float(r['triangles']))}", (xi, yi), fontsize=6,
                                color=_COLOURS[interp], xytext=(3, 2),
                                textcoords="offset points")  # fmt: skip
            if sub:
                x, y = _num(sub, "time_ms"), _num(sub, "delta_e_mean")
                front = _pareto(x, y)
                ax.plot(x[front], y[front], "k--", lw=0.8, alpha=0.7, label="Pareto front")
            ax.set_xscale("log")
            ax.set_yscale("symlog", linthresh=0.1)
            top = np.nanmax(_num(sub, "delta_e_mean")) if sub else 1.0
            ax.set_ylim(0, max(1.0, 1.4 * top))
            ax.xaxis.set_minor_formatter(matplotlib_null())
            ax.set_xlabel("frame time, ms (median)", fontsize=8)
            ax.set_ylabel("mean CIEDE2000 vs exact", fontsize=8)
            ax.set_title(f"{renderer} on the analytic {scene}", fontsize=9)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=7)
    fig.suptitle("interpolation: error against frame time (labels: triangles)", fontsize=10)
    fig.tight_layout()
    paths.append(out / "interpolation_pareto.png")
    save_figure(fig, paths[-1], dpi=110)
    plt.close(fig)

    fig, axes = plt.subplots(1, len(scenes), figsize=(6.2 * len(scenes), 4.6), squeeze=False)
    for ax, scene in zip(axes[0], scenes, strict=True):
        sub = [r for r in rows if r["scene"] == scene]
        for renderer in dict.fromkeys(r["renderer"] for r in sub):
            for interp in ("flat", "gouraud", "phong"):
                s = [r for r in sub if r["renderer"] == renderer and r["variant"] == interp]
                if s:
                    ax.plot(_num(s, "triangles"), _num(s, "delta_e_mean"),
                            marker=_MARKERS.get(renderer, "o"), color=_COLOURS[interp],
                            ls={"numpy+embree": "-", "vtk-builtin": ":"}.get(renderer, "--"),
                            mfc="none" if renderer == "vtk-builtin" else None,
                            label=f"{renderer} {interp}")  # fmt: skip
        ax.set_xscale("log")
        ax.set_yscale("symlog", linthresh=0.1)
        ax.set_ylim(bottom=0)
        ax.set_xlabel("triangles")
        ax.set_ylabel("mean CIEDE2000 vs exact")
        ax.set_title(f"error against mesh size: {scene} (VTK's gouraud lies on phong)",
                     fontsize=9)  # fmt: skip
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    paths.append(out / "interpolation_error.png")
    save_figure(fig, paths[-1], dpi=110)
    plt.close(fig)
    return paths


def matplotlib_null() -> Any:
    """A tick formatter printing nothing (minor log ticks crowd small panels)."""
    from matplotlib.ticker import NullFormatter

    return NullFormatter()


def _plot_specular(rows: Sequence[dict], out: Path, plt: Any) -> list[Path]:
    alphas = sorted({float(r["alpha"]) for r in rows})
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    xlabel = {"sphere": "angle light-centre-camera, deg", "plane": "light elevation, deg"}
    fig, axes = plt.subplots(len(scenes), len(alphas), figsize=(3.5 * len(alphas),
                             3.3 * len(scenes)), squeeze=False)  # fmt: skip
    for i, scene in enumerate(scenes):
        for ax, a in zip(axes[i], alphas, strict=True):
            sub = [r for r in rows if float(r["alpha"]) == a and r["scene"] == scene]
            for key in dict.fromkeys((r["variant"], r["renderer"]) for r in sub):
                s = sorted((r for r in sub if (r["variant"], r["renderer"]) == key),
                           key=lambda r: float(r["angle_deg"]))  # fmt: skip
                label = key[0] if key[1] == "numpy" else f"{key[0]} ({key[1]})"
                ax.plot(_num(s, "angle_deg"), _num(s, "delta_e_mean"), marker="o", ms=3,
                        ls="-" if key[1] == "numpy" else ":", label=label)  # fmt: skip
            ax.set_title(f"{scene}, alpha = {a:g}", fontsize=9)
            ax.set_xlabel(xlabel.get(scene, "angle, deg"), fontsize=8)
            ax.grid(True, alpha=0.3)
            if scene == "plane":
                ax.invert_xaxis()  # grazing to the right
        axes[i][0].set_ylabel("mean CIEDE2000 vs exact Phong")
    axes[0][-1].legend(fontsize=7)
    fig.suptitle("specular models against exact Phong (analytic surfaces)", fontsize=10)
    fig.tight_layout()
    path = out / "specular.png"
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return [path]


def _plot_precision(rows: Sequence[dict], out: Path, plt: Any) -> list[Path]:
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for variant in dict.fromkeys(r["variant"] for r in rows):
        s = sorted((r for r in rows if r["variant"] == variant), key=lambda r: float(r["offset"]))
        if len(s) < 2:
            continue  # a single-offset row (the 8-bit output's own error) is in the table
        x = np.maximum(_num(s, "offset"), 1.0)
        ax.plot(x, _num(s, "delta_e_mean"), marker="o", label=variant)
    ax.set_xscale("log")
    ax.set_yscale("symlog", linthresh=0.1)
    ax.set_ylim(bottom=0)
    ax.set_xlabel("distance of the scene from the origin (1 = at the origin)")
    ax.set_ylabel("mean CIEDE2000 vs float64 exact")
    ax.set_title("precision far from the origin (sphere radius 1)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    path = out / "precision.png"
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return [path]


def _plot_time_vs_change(rows: Sequence[dict], out: Path, plt: Any, name: str) -> list[Path]:
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for renderer in dict.fromkeys(r["renderer"] for r in rows):
        s = [r for r in rows if r["renderer"] == renderer]
        x, y = _num(s, "time_ms"), _num(s, "delta_e_mean")
        ax.scatter(x, y, marker=_MARKERS.get(renderer, "o"), label=renderer)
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


def _plot_global(rows: Sequence[dict], out: Path, plt: Any) -> list[Path]:
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.0))
    for shadows, colour in (("on", "tab:blue"), ("off", "tab:orange")):
        s = sorted((r for r in rows if str(r["variant"]).endswith(f"shadows={shadows}")),
                   key=lambda r: float(r["depth"]))  # fmt: skip
        depth = _num(s, "depth")
        ax1.plot(depth, _num(s, "time_ms"), "-o", color=colour, label=f"shadows {shadows}")
        ax2.plot(depth, _num(s, "delta_e_mean"), "-o", color=colour, label=f"shadows {shadows}")
        ax2.plot(depth, _num(s, "delta_e_p95"), ":", color=colour, label=f"p95, shadows {shadows}")
    ax1.set_xlabel("max ray depth")
    ax1.set_ylabel("time, ms (median)")
    ax1.set_title("ray tracer: cost of depth and shadows")
    ax2.set_xlabel("max ray depth")
    ax2.set_ylabel("CIEDE2000 vs the deepest image with shadows")
    ax2.set_title("change an extra bounce makes")
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    path = out / "global.png"
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return [path]


def scaling_fits(rows: Sequence[dict]) -> list[dict]:
    """Growth exponent per renderer and kind of work, from the scaling rows."""
    fits = []
    for variant in dict.fromkeys(r["variant"] for r in rows):
        key = {"triangles": "triangles", "lights": "lights", "pixels": "pixels"}[variant]
        for renderer in dict.fromkeys(r["renderer"] for r in rows if r["variant"] == variant):
            s = [r for r in rows if r["variant"] == variant and r["renderer"] == renderer]
            x, t = _num(s, key), _num(s, "time_ms")
            ok = np.isfinite(x) & np.isfinite(t) & (x > 0) & (t > 0)
            if ok.sum() < 2:
                continue
            x, t = x[ok], t[ok]
            # the upper half of the range: where the work, not fixed cost, dominates
            upper = x >= np.sort(x)[len(x) // 2 - (1 if len(x) > 2 else 0)]
            fits.append({"renderer": renderer, "work": variant,
                         "b": fit_exponent(x[upper], t[upper]),
                         "range": f"{x[upper].min():g}..{x[upper].max():g}"})  # fmt: skip
    return fits


def _plot_scaling(rows: Sequence[dict], out: Path, plt: Any) -> list[Path]:
    kinds = [k for k in ("triangles", "lights", "pixels") if any(r["variant"] == k for r in rows)]
    fits = {(f["renderer"], f["work"]): f["b"] for f in scaling_fits(rows)}
    fig, axes = plt.subplots(1, len(kinds), figsize=(4.6 * len(kinds), 4.0), squeeze=False)
    for ax, kind in zip(axes[0], kinds, strict=True):
        sub = [r for r in rows if r["variant"] == kind]
        for renderer in dict.fromkeys(r["renderer"] for r in sub):
            s = sorted((r for r in sub if r["renderer"] == renderer), key=lambda r: float(r[kind]))
            b = fits.get((renderer, kind), math.nan)
            ax.plot(_num(s, kind), _num(s, "time_ms"), marker=_MARKERS.get(renderer, "o"),
                    label=f"{renderer} (b = {b:.2f})")  # fmt: skip
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.xaxis.set_minor_formatter(matplotlib_null())
        if kind == "lights":
            counts = sorted({int(float(r["lights"])) for r in sub})
            ax.set_xticks(counts, [str(c) for c in counts])
        ax.set_xlabel(kind)
        ax.set_ylabel("time, ms (median)")
        ax.set_title(f"cost against {kind}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    path = out / "scaling.png"
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return [path]


def _plot_bars(rows: Sequence[dict], out: Path, plt: Any, name: str) -> list[Path]:
    fig, ax1 = plt.subplots(figsize=(max(5.0, 0.9 * len(rows) + 2), 4.0))
    labels = [f"{r['variant']}\n({r['renderer']})".replace("-", "-\n", 1) for r in rows]
    x = np.arange(len(rows))
    ax1.bar(x - 0.2, _num(rows, "time_ms"), 0.4, color="tab:blue", label="time, ms")
    ax1.set_ylabel("time, ms (median)", color="tab:blue")
    ax2 = ax1.twinx()
    ax2.bar(x + 0.2, _num(rows, "delta_e_mean"), 0.4, color="tab:orange", label="mean dE")
    ax2.set_ylabel("mean CIEDE2000 vs reference", color="tab:orange")
    ax2.set_ylim(0, max(1.0, 1.3 * float(np.nanmax(_num(rows, "delta_e_mean")))))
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


def _plot_colour(rows: Sequence[dict], out: Path, plt: Any) -> list[Path]:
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


def write_plots(rows: Sequence[dict], out: Path) -> list[Path]:
    """One or two PNGs per experiment present in ``rows``; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    paths: list[Path] = []
    by = {e: [r for r in rows if r["experiment"] == e] for e in _experiments(rows)}
    plotters = {
        "interpolation": _plot_interpolation,
        "specular": _plot_specular,
        "precision": _plot_precision,
        "scaling": _plot_scaling,
        "colour": _plot_colour,
        "global": _plot_global,
    }
    for exp, sub in by.items():
        if exp in plotters:
            paths += plotters[exp](sub, out, plt)
        elif exp == "shadows":
            paths += _plot_time_vs_change(sub, out, plt, exp)
        else:
            paths += _plot_bars(sub, out, plt, exp)
    return paths
