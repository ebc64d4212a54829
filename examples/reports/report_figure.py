#!/usr/bin/env python
"""A report figure of a mesh file
================================

``vislight render``: any mesh file, lit and ray traced with shadows, headless and
deterministic, at the resolution a report needs.

A report figure starts from a file a simulation wrote. This example writes one (a damped
wave with its height as a point array), then renders it the way a report writer does, with
one command::

    vislight render wave.vtk --scalars height --size 1600x1200 -o wave.png

The mesh is coloured by ``--scalars`` through ``--cmap``, lit by a key, fill and rim set-up
placed relative to its bounds and the camera (``vislight.apps.figure.studio_lighting``), and
rendered by ``--backend auto``: ray traced with the key light's shadow. The same command on
the same file gives the same bytes on every run.

Run ``python examples/reports/report_figure.py`` (writes ``report_figure.png`` here);
``--output``, ``--size WxH``, ``--backend``.
"""

from __future__ import annotations

import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pyvista as pv

# %%
from vislight.apps import cli, teach

# The file a simulation would write: a damped wave over a square, its height kept as the
# point array ``height``.

TITLE = "vislight render: a report figure of a mesh file"


def write_mesh(folder: Path) -> Path:
    """A damped radial wave as a VTK file with a ``height`` point array."""
    x, y = np.meshgrid(np.linspace(-4, 4, 160), np.linspace(-4, 4, 160))
    r = np.hypot(x, y)
    z = np.cos(2.2 * r) * np.exp(-0.35 * r)
    wave = pv.StructuredGrid(x, y, z).extract_surface(algorithm=None)
    wave["height"] = wave.points[:, 2]
    path = folder / "wave.vtk"
    wave.save(path)
    return path


# %%
# The figure: ``vislight render`` on that file. In a script, ``vislight.apps.cli.main`` runs the
# same command line as the shell does.


def main(argv: Sequence[str] | None = None) -> int:
    parser = teach.example_parser(
        TITLE,
        "report_figure.png",
        default_size="800x600",
        backend="auto",
        backends=("auto", "raytrace", "shader", "vtk"),
    )
    args = teach.parse_args(parser, argv)
    with tempfile.TemporaryDirectory() as folder:
        mesh = write_mesh(Path(folder))
        w, h = args.size
        return cli.main(
            [
                "render",
                str(mesh),
                "--scalars",
                "height",
                "--size",
                f"{w}x{h}",
                "--backend",
                args.backend,
                "-o",
                args.output,
            ]
        )


# %%
# Run as a script, the example writes its PNG into the current folder; in this gallery the
# figure above is that PNG.

if __name__ == "__main__":
    # Exit only on failure, so that sphinx-gallery can run the script too.
    if status := teach.run_example(main, None):
        sys.exit(status)
