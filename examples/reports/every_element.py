#!/usr/bin/env python
"""Every element of a PyVista window, ray traced
===============================================

A report figure is a whole plot: two subplots, a textured sphere, a point cloud drawn as
spheres, streamline-like tubes over a floor, a title, and a scalar-coloured surface with
its scalar bar. ``vl.raytrace(plotter, lighting)`` traces every renderer of the window in
its viewport, with its camera and background, and composites what VTK draws in 2D (the
title, the bar) from VTK's own rendering: the GL figure, plus shadows and reflections.

- the checker texture is sampled as VTK samples it and multiplies the lit colour;
- the points are Embree's analytic spheres of the GL point size at the focal distance,
  and cast shadows on the floor;
- the tubes are cylinders of the GL line width, with round joints;
- the title and the scalar bar are VTK's own pixels.

Run ``python examples/reports/every_element.py`` (writes ``every_element.png`` here);
``--output``, ``--size WxH`` (the whole window), ``--backend raytrace|shader``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from vislight.apps import teach

TITLE = "Every element of a PyVista window, ray traced"

# %%
# The plotter: :func:`vislight.apps.figure.report_plotter` builds it with plain PyVista calls
# (``add_mesh(texture=...)``, ``add_points(render_points_as_spheres=True)``,
# ``add_mesh(render_lines_as_tubes=True)``, ``add_title``, a scalar bar).


def main(argv: Sequence[str] | None = None) -> int:
    import vislight as vl
    from vislight.apps.figure import report_plotter
    from vislight.io.output import write_image

    parser = teach.example_parser(
        TITLE, "every_element.png", default_size="800x400", backend="raytrace",
        backends=("raytrace", "shader"),
    )  # fmt: skip
    args = teach.parse_args(parser, argv)
    pl, lighting = report_plotter(args.size, n_points=400)
    if args.backend == "raytrace":
        res = vl.raytrace(pl, lighting, max_depth=1, samples=4 if args.msaa else 1)
        out = res.save(args.output)
    else:
        lighting.apply(pl, backend="shader")
        out = write_image(args.output, pl.screenshot(return_img=True))
    pl.close()
    print(f"wrote {out.name}")
    return 0


# %%
# Run as a script, the example writes its PNG into the current folder; in this gallery the
# figure above is that PNG.

if __name__ == "__main__":
    # Exit only on failure, so that sphinx-gallery can run the script too.
    if status := teach.run_example(main, None):
        sys.exit(status)
