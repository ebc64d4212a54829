"""The example scripts' command line: one parser, one way to finish and to fail."""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from vislight.apps.teach.backends import BackendUnavailable, resolve_backend
from vislight.apps.teach.lightcheck import PANELS_KEY

__all__ = [
    "backend_label",
    "example_parser",
    "finish",
    "has_display",
    "parse_args",
    "run_example",
]


def example_parser(
    description: str,
    default_output: str,
    *,
    default_size: str = "320x280",
    backend: str | None = "auto",
    backends: Sequence[str] = ("auto", "vtk", "shader", "reference"),
) -> argparse.ArgumentParser:
    """The shared command line of ``examples/*.py``.

    ``--output`` (PNG, default in the current folder), ``--size WxH`` (each
    panel), ``--msaa N`` (0 in tests), ``--show`` (a window, when a display
    exists) and, where the demo lets you choose, ``--backend``.

    Examples
    --------
    >>> from vislight.apps import teach
    >>> parser = teach.example_parser("demo", "demo.png")
    >>> args = teach.parse_args(parser, ["--size", "160x120", "--msaa", "0"])
    >>> args.size, args.output, args.backend
    ((160, 120), 'demo.png', 'auto')
    """
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("-o", "--output", default=default_output, help="PNG to write")
    parser.add_argument("--size", default=default_size, help="size of each panel, WxH pixels")
    parser.add_argument("--msaa", type=int, default=4, help="MSAA samples (0: off)")
    parser.add_argument("--show", action="store_true", help="also open a window (needs a display)")
    if backend is not None:
        parser.add_argument("--backend", default=backend, choices=list(backends))
    return parser


def parse_args(parser: argparse.ArgumentParser, argv: Sequence[str] | None) -> Any:
    """Parse, turning ``--size`` into a tuple (exit status 2 on a bad size or ``--msaa``).

    Examples
    --------
    >>> from vislight.apps import teach
    >>> teach.parse_args(teach.example_parser("d", "d.png"), ["--size", "64x48"]).size
    (64, 48)
    """
    from vislight.apps.demo import parse_size

    args = parser.parse_args(argv)
    try:
        args.size = parse_size(args.size)
    except ValueError as exc:
        parser.error(str(exc))
    if args.msaa < 0:
        parser.error(f"--msaa must be >= 0, got {args.msaa}")
    return args


def has_display() -> bool:
    """Whether a window can be opened (X11 or Wayland display set).

    Examples
    --------
    >>> from vislight.apps import teach
    >>> isinstance(teach.has_display(), bool)
    True
    """
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def finish(fig: Any, args: Any) -> Path:
    """Save ``fig`` to ``args.output``; show it when ``--show`` and a display exist.

    Without a display ``--show`` says so and only the PNG is written.

    Examples
    --------
    >>> import argparse, numpy as np, tempfile, os
    >>> from vislight.apps import teach
    >>> fig = teach.panel_figure([np.zeros((20, 30, 3), np.uint8)])
    >>> out = os.path.join(tempfile.mkdtemp(), "x.png")
    >>> teach.finish(fig, argparse.Namespace(output=out, show=False)).name  # doctest: +ELLIPSIS
    wrote ...x.png
    'x.png'
    """
    from vislight.io.output import save_figure

    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    kw = {}
    if out.suffix.lower() in (".png", "") and getattr(fig, "vislight_panels", None):
        # where the rendered panels are, for the light check (vislight.apps.teach.lightcheck)
        kw["metadata"] = {PANELS_KEY: json.dumps([list(b) for b in fig.vislight_panels])}
    out = save_figure(fig, out, dpi=fig.dpi, facecolor="white", **kw)
    print(f"wrote {out}")
    if getattr(args, "show", False):
        if has_display():
            import matplotlib.pyplot as plt
            from matplotlib.image import imread

            img = imread(out)
            h, w = img.shape[:2]
            plt.figure(figsize=(w / 100, h / 100), dpi=100)
            plt.imshow(img)
            plt.axis("off")
            plt.subplots_adjust(0, 0, 1, 1)
            plt.show()
        else:
            print("--show: no display (DISPLAY/WAYLAND_DISPLAY unset); wrote the PNG only")
    return out


def run_example(main: Callable[[Sequence[str] | None], int], argv: Sequence[str] | None) -> int:
    """Run an example's ``main``; a missing backend is a clear message and status 3.

    Examples
    --------
    >>> from vislight.apps import teach
    >>> def main(argv):
    ...     raise teach.BackendUnavailable("backend 'raytrace' needs ...")
    >>> teach.run_example(main, [])
    3
    """
    try:
        return main(argv)
    except BackendUnavailable as exc:
        print(f"{Path(sys.argv[0]).name}: cannot run: {exc}", file=sys.stderr)
        return 3


def backend_label(backend: str) -> str:
    """How a backend is named under a figure.

    Examples
    --------
    >>> from vislight.apps import teach
    >>> teach.backend_label("vtk")
    'VTK built-in pipeline'
    """
    return {
        "vtk": "VTK built-in pipeline",
        "shader": "vislight shader backend (docs/model.md per pixel)",
        "raytrace": "vislight ray tracer",
        "reference": "reference: vislight.shade at vertices/faces, drawn unlit",
    }[resolve_backend(backend)]
