"""``vislight study``: what accuracy costs in time, measured.

On scenes whose exact per-pixel answer is known (:mod:`vislight.apps.study.exact`),
each choice a user makes (interpolation, specular model, precision, global
effects, colour, specialisation) is rendered, timed and held against the
exact answer. The results go to ``study.csv``, ``study.md`` and PNG plots in
the output folder (``docs/study/`` by default); ``docs/accuracy.md`` reads them.

Each experiment is a module with ``run(config, log) -> list of rows`` and its own
plots, ``plot_<name>(rows, out, plt)``; :data:`EXPERIMENTS` is the registry. An
experiment whose renderer is not installed raises :class:`Missing`; the study
then lists it under "not measured" instead of inventing figures.

Examples
--------
>>> from vislight.apps.study import EXPERIMENTS
>>> "interpolation" in EXPERIMENTS
True
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from vislight.apps.study.common import COLUMNS, REQUIRED, Config, machine

__all__ = [
    "COLUMNS",
    "EXPERIMENTS",
    "REQUIRED",
    "Config",
    "Missing",
    "add_arguments",
    "main",
    "plotters",
    "replot",
    "run",
    "run_study",
]

#: Experiment name -> module (each has ``run(config, log) -> rows``), in running order.
EXPERIMENTS: dict[str, str] = {
    "interpolation": "vislight.apps.study.interpolation",
    "specular": "vislight.apps.study.specular",
    "precision": "vislight.apps.study.precision",
    "shadows": "vislight.apps.study.global_effects",
    "global": "vislight.apps.study.global_effects",
    "colour": "vislight.apps.study.colour",
    "soft_shadows": "vislight.apps.study.soft_shadows",
    "occlusion": "vislight.apps.study.occlusion",
    "specialisation": "vislight.apps.study.specialisation",
    "scaling": "vislight.apps.study.scaling",
}


#: Experiments whose finding is a time (ratios of variants, growth exponents). With a
#: cluster (``--workers``/``--scheduler``) they run last, one after another on one
#: worker with nothing else running: their variants are timed in alternation inside one
#: process, and other tasks on the same machine would load some repeats and not others.
#: The other experiments' findings are errors, which do not depend on load: they run
#: side by side on the cluster (their ``time_ms`` then carries that load; ratios within
#: one experiment still hold, as it times its variants in alternation).
TIMING = ("soft_shadows", "occlusion", "specialisation", "scaling")


class Missing(RuntimeError):
    """Raised by an experiment whose renderer or module does not exist (yet)."""


def _entry(name: str, module_name: str | None = None) -> Callable[..., list[dict]]:
    module = importlib.import_module(module_name or EXPERIMENTS[name])
    return getattr(module, f"run_{name}", None) or module.run


def _run_one(
    name: str, module_name: str, config: Config
) -> tuple[list[dict], str | None, list[str], float]:
    """One experiment (a cluster task): rows, why it is missing (or None), log, seconds."""
    lines: list[str] = []
    t1 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            rows = _entry(name, module_name)(config, lines.append)
    except Missing as exc:
        return [], str(exc), lines, time.perf_counter() - t1
    return rows, None, lines, time.perf_counter() - t1


def _on_cluster(names, config, log, client) -> tuple[list[dict], dict[str, str]]:
    """Error experiments side by side on ``client``, then the timing ones on one worker."""
    from distributed import as_completed

    errors = [n for n in names if n not in TIMING]
    timing = [n for n in names if n in TIMING]
    results: dict[str, tuple] = {}
    futures = {client.submit(_run_one, n, EXPERIMENTS[n], config, pure=False,
                             key=f"study-{n}"): n for n in errors}  # fmt: skip
    for fut in as_completed(list(futures)):
        results[futures[fut]] = fut.result()
        log(f"{futures[fut]}: done on the cluster")
    worker = sorted(client.scheduler_info()["workers"])[0]
    for n in timing:  # alone, in order, on one worker
        log(f"{n} ... (timing: alone on {worker})")
        fut = client.submit(_run_one, n, EXPERIMENTS[n], config, pure=False, workers=[worker],
                            allow_other_workers=False, key=f"study-{n}")  # fmt: skip
        results[n] = fut.result()
    rows: list[dict] = []
    missing: dict[str, str] = {}
    for n in names:  # in the registry's order, as a serial run
        new, why, lines, seconds = results[n]
        for line in lines:
            log(line)
        if why is not None:
            missing[n] = why
            log(f"{n}: not measured: {why}")
            continue
        rows += new
        log(f"{n}: {len(new)} rows in {seconds:.1f} s")
    return rows, missing


def plotters(names: Sequence[str] | None = None) -> dict[str, Callable[..., list]]:
    """Experiment -> its own plot function (``plot_<name>(rows, out, plt)`` in its module).

    Examples
    --------
    >>> from vislight.apps.study import plotters
    >>> plotters(["specular"])["specular"].__name__
    'plot_specular'
    """
    out = {}
    for name in EXPERIMENTS if names is None else names:
        module = importlib.import_module(EXPERIMENTS[name])
        plot = getattr(module, f"plot_{name}", None) or getattr(module, "plot", None)
        if plot is not None:
            out[name] = plot
    return out


def run_study(
    output: str | Path = "docs/study",
    *,
    quick: bool = False,
    only: Sequence[str] | None = None,
    log: Callable[[str], Any] = print,
    client: Any = None,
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
    client : distributed.Client, optional
        Run on this Dask cluster: the error experiments side by side, then the
        :data:`TIMING` ones alone on one worker (see there).

    Returns
    -------
    dict
        ``rows`` (list of dicts), ``missing`` (name -> reason), ``paths``
        (written files) and ``seconds``.

    Examples
    --------
    >>> from vislight.apps.study import run_study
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
    if client is not None:  # workers write galleries into output: give them its full path
        config = dataclasses.replace(config, output=str(out.resolve()))
        rows, missing = _on_cluster(names, config, log, client)
        names_run: list[str] = []
    else:
        names_run = names
    for name in names_run:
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
    from vislight.apps.study import report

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
    paths = [out / "study.csv", out / "study.json"] + report.rebuild(out, rows, meta, plotters())
    return {"rows": rows, "missing": meta["missing"], "paths": paths, "seconds": seconds}


def replot(output: str | Path = "docs/study") -> list[Path]:
    """Rewrite ``study.md`` and the plots of ``output`` from its ``study.csv``."""
    from vislight.apps.study import report

    out = Path(output)
    if not (out / "study.csv").exists():
        raise ValueError(f"output: no study.csv in {str(out)!r} to replot")
    rows = report.read_csv(out / "study.csv")
    return report.rebuild(out, rows, report.read_meta(out), plotters())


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
    parser.add_argument(
        "--workers",
        type=int,
        default=1,
        help="N > 1: error experiments on a local Dask cluster of N processes",
    )
    parser.add_argument("--scheduler", default=None, help="address of a running Dask scheduler")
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
    from vislight.apps.batch import cluster

    if args.workers < 1:
        raise ValueError(f"workers must be >= 1, got {args.workers}")
    with cluster(args.workers, args.scheduler) as client:
        result = run_study(args.output, quick=args.quick, only=only, client=client)
    print(f"wrote {len(result['rows'])} rows to {args.output} in {result['seconds']:.1f} s")
    for name, why in result["missing"].items():
        print(f"not measured: {name}: {why}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m vislight.apps.study`` / ``benchmarks/study.py``: as ``vislight study``."""
    parser = argparse.ArgumentParser(prog="vislight study", description=__doc__.splitlines()[0])
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
