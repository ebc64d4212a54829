"""``vislight study``: what accuracy costs in time, measured.

On scenes whose exact per-pixel answer is known (:mod:`vislight.study.exact`),
each choice a user makes (interpolation, specular model, precision, global
effects, colour, specialisation) is rendered, timed and held against the
exact answer. The results go to ``study.csv``, ``study.md`` and PNG plots in
the output folder (``docs/study/`` by default); ``docs/accuracy.md`` reads them.

Each experiment is a module with ``run(config, log) -> list of rows``. An
experiment whose renderer is not installed raises :class:`Missing`; the study
then lists it under "not measured" instead of inventing figures.

Examples
--------
>>> from vislight.study import EXPERIMENTS
>>> "interpolation" in EXPERIMENTS
True
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from .common import COLUMNS, REQUIRED, Config, machine

__all__ = [
    "COLUMNS",
    "EXPERIMENTS",
    "REQUIRED",
    "Config",
    "Missing",
    "add_arguments",
    "main",
    "replot",
    "run",
    "run_study",
]

#: Experiment name -> module (each has ``run(config, log) -> rows``), in running order.
EXPERIMENTS: dict[str, str] = {
    "interpolation": "vislight.study.interpolation",
    "specular": "vislight.study.specular",
    "precision": "vislight.study.precision",
    "shadows": "vislight.study.global_effects",
    "global": "vislight.study.global_effects",
    "colour": "vislight.study.colour",
    "specialisation": "vislight.study.specialisation",
    "scaling": "vislight.study.scaling",
}


class Missing(RuntimeError):
    """Raised by an experiment whose renderer or module does not exist (yet)."""


def _entry(name: str) -> Callable[..., list[dict]]:
    module = importlib.import_module(EXPERIMENTS[name])
    return getattr(module, f"run_{name}", None) or module.run


def run_study(
    output: str | Path = "docs/study",
    *,
    quick: bool = False,
    only: Sequence[str] | None = None,
    log: Callable[[str], Any] = print,
) -> dict[str, Any]:
    """Run the study and write ``study.csv``, ``study.md`` and the plots into ``output``.

    Parameters
    ----------
    output : path
        Folder to write into (created).
    quick : bool
        Small windows, coarse meshes, few repeats: well under a minute.
    only : sequence of str, optional
        Names from :data:`EXPERIMENTS` to run (default all).
    log : callable
        Receives one line of progress at a time.

    Returns
    -------
    dict
        ``rows`` (list of dicts), ``missing`` (name -> reason), ``paths``
        (written files) and ``seconds``.

    Examples
    --------
    >>> from vislight.study import run_study
    >>> result = run_study("/tmp/vl-study", quick=True, only=["specular"], log=lambda s: None)
    >>> sorted(result["rows"][0])[:3]
    ['alpha', 'angle_deg', 'delta_e_mean']
    """
    if isinstance(only, str):
        raise TypeError(f"only must be a sequence of experiment names, got {only!r}")
    names = list(EXPERIMENTS) if only is None else list(only)
    if not names:
        raise ValueError(f"only: no experiment named; choose from {list(EXPERIMENTS)}")
    for name in names:
        if name not in EXPERIMENTS:
            raise ValueError(f"only: unknown experiment {name!r}; choose from {list(EXPERIMENTS)}")
    out = Path(output)
    out.mkdir(parents=True, exist_ok=True)
    config = Config(quick=quick, output=str(out))
    t0 = time.perf_counter()
    rows: list[dict] = []
    missing: dict[str, str] = {}
    for name in names:
        t1 = time.perf_counter()
        log(f"{name} ...")
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                new = _entry(name)(config, log)
        except Missing as exc:
            missing[name] = str(exc)
            log(f"{name}: not measured: {exc}")
            continue
        rows += new
        log(f"{name}: {len(new)} rows in {time.perf_counter() - t1:.1f} s")
    from . import report

    seconds = time.perf_counter() - t0
    meta = {
        "machine": machine(),
        "command": f"vislight study{' --quick' if quick else ''} --output {output}",
        "quick": quick,
        "repeats": config.repeats,
        "seconds": round(seconds, 1),
        "missing": missing,
    }
    if only and (out / "study.csv").exists():
        # a partial run updates its experiments in place and keeps the others
        kept = [r for r in report.read_csv(out / "study.csv") if r["experiment"] not in names]
        rows = kept + rows
        old = report.read_meta(out)
        meta["missing"] = {k: v for k, v in old.get("missing", {}).items() if k not in names}
        meta["missing"].update(missing)
        meta["command"] = old.get("command", meta["command"])
        meta["seconds"] = old.get("seconds", meta["seconds"])
        meta["quick"] = old.get("quick", quick)
        meta["partial"] = sorted(set(old.get("partial", [])) | set(names))
    report.write_csv(rows, out / "study.csv")
    report.write_meta(meta, out)
    paths = [out / "study.csv", out / "study.json"] + report.rebuild(out, rows, meta)
    return {"rows": rows, "missing": meta["missing"], "paths": paths, "seconds": seconds}


def replot(output: str | Path = "docs/study") -> list[Path]:
    """Rewrite ``study.md`` and the plots of ``output`` from its ``study.csv``."""
    from . import report

    out = Path(output)
    if not (out / "study.csv").exists():
        raise ValueError(f"output: no study.csv in {str(out)!r} to replot")
    return report.rebuild(out, report.read_csv(out / "study.csv"), report.read_meta(out))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``vislight study``."""
    parser.add_argument(
        "--quick",
        action="store_true",
        help="small windows, coarse meshes, few repeats (under a minute)",
    )
    parser.add_argument("--output", default="docs/study", help="folder to write into")
    parser.add_argument(
        "--replot", action="store_true", help="only rewrite study.md and the plots from study.csv"
    )
    parser.add_argument(
        "--only", default=None, help=f"comma-separated experiments, from {','.join(EXPERIMENTS)}"
    )
    # fmt: skip


def run(args: argparse.Namespace) -> int:
    """Entry point of ``vislight study``."""
    if args.replot:
        paths = replot(args.output)
        print(f"rewrote {len(paths)} files in {args.output}")
        return 0
    only = None
    if args.only is not None:
        only = [s.strip() for s in args.only.split(",") if s.strip()]
        if not only:
            raise ValueError(
                f"--only: no experiment named in {args.only!r}; "
                f"choose from {','.join(EXPERIMENTS)}"
            )
    result = run_study(args.output, quick=args.quick, only=only)
    print(f"wrote {len(result['rows'])} rows to {args.output} in {result['seconds']:.1f} s")
    for name, why in result["missing"].items():
        print(f"not measured: {name}: {why}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m vislight.study`` / ``benchmarks/study.py``: the same as ``vislight study``."""
    parser = argparse.ArgumentParser(prog="vislight study", description=__doc__.splitlines()[0])
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
