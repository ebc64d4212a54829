#!/usr/bin/env python
"""Distance attenuation
====================

Distance attenuation: the curve f_att = 1/(a + b d + c d^2) and a plane lit by it.

A point light hangs at height 1 over a large plane; each panel uses one
``(a, b, c)``. Under the panels, the curves themselves: the brightness of the
plane at distance ``d`` from the light is ``f_att(d)`` times
``R_d L_d max(n.l, 0)`` (docs/model.md, "The colour of a point"), and ``n.l = 1/d``
here, since the light is at height 1.

Run ``python examples/model/attenuation.py`` (writes ``attenuation.png`` here);
``--output``, ``--size WxH`` (per panel), ``--backend``, ``--show``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import numpy as np
import pyvista as pv

import vislight as vl
from vislight.apps import teach

# %%
# Each case is one triple ``(a, b, c)`` of ``1/(a + b d + c d^2)``; the light hangs at
# height 1 over a large plane, so ``d`` grows from 1 under the light to the plane's edge.

#: (a, b, c) and a colour for each panel and curve.
CASES = [
    ((1.0, 0.0, 0.0), "none: (1, 0, 0)", "#444444"),
    ((1.0, 0.7, 0.0), "linear: (1, 0.7, 0)", "#1f77b4"),
    ((1.0, 0.0, 0.5), "quadratic: (1, 0, 0.5)", "#2ca02c"),
    ((0.0, 0.0, 1.0), "inverse square: (0, 0, 1)", "#d62728"),
]
LIGHT = (0.0, 0.0, 1.0)


TITLE = "Distance attenuation: the curve f_att = 1/(a + b d + c d^2) and a plane lit by it."


# %%
# The figure: the attenuation curve of each case, and the plane it lights.


def main(argv: Sequence[str] | None = None) -> int:
    parser = teach.example_parser(TITLE, "attenuation.png")
    args = teach.parse_args(parser, argv)
    backend = teach.resolve_backend(args.backend)
    plane = pv.Plane(
        center=(0, 0, 0), i_size=10.0, j_size=10.0, i_resolution=200, j_resolution=200
    )
    material = vl.Material(ambient=0.0, diffuse=0.95, specular=0.0, color=(1.0, 0.92, 0.75))

    def bulb(pl):
        # the bulb encloses the light: it casts no shadow, or it would put the light out
        marker = pl.add_mesh(
            pv.Sphere(radius=0.06, center=LIGHT), color=(1.0, 0.85, 0.2), lighting=False
        )
        vl.set_material(marker, casts_shadows=False)

    variants = [
        {
            "title": name,
            "formula": f"f_att = 1/({a:g} + {b:g} d + {c:g} d²)",
            "lights": [vl.PointLight(LIGHT, attenuation=(a, b, c))],
            "setup": bulb,
        }
        for (a, b, c), name, _ in CASES
    ]
    interpolation = "gouraud" if backend == "reference" else "phong"

    def curves(ax, images):
        d = np.linspace(0.0, 5.0, 400)
        for (a, b, c), name, colour in CASES:
            with np.errstate(divide="ignore"):
                f = 1.0 / (a + b * d + c * d * d)
            ax.plot(d, f, color=colour, linewidth=2, label=name)
            on_plane = d >= 1.0
            ax.plot(d[on_plane], f[on_plane] / d[on_plane], color=colour, linewidth=1.2,
                    linestyle="--")  # fmt: skip
        ax.plot([], [], color="0.3", linestyle="--", linewidth=1.2,
                label="dashed: f_att(d) n.l, the plane's brightness (n.l = 1/d)")  # fmt: skip
        ax.axvspan(0, 1, color="0.92", zorder=0)
        ax.text(0.5, 0.2, "d < 1: no point\nof the plane", ha="center", fontsize=8, color="0.4")
        ax.set_xlim(0, 5)
        ax.set_ylim(0, 2.7)
        ax.set_xlabel("distance d from the light")
        ax.set_ylabel("f_att(d)")
        ax.set_title(
            "f_att = 1 / (a + b d + c d²); the light is at height 1 above the plane", fontsize=10
        )
        ax.legend(fontsize=8.5, frameon=True, framealpha=0.95, edgecolor="none")
        ax.grid(alpha=0.3)

    fig = teach.compare(
        plane,
        variants,
        lighting=vl.Lighting([], interpolation=interpolation),
        backend=backend,
        material=material,
        size=args.size,
        camera=[(0.0, -5.0, 5.0), (0.0, 0.5, 0.0), (0.0, 0.0, 1.0)],
        view_angle=40.0,
        multi_samples=args.msaa,
        title="Distance attenuation of a point light",
        footer=f"rendered with the {teach.backend_label(backend)}; linear RGB",
        below=curves,
        below_height=0.9,
        background=(0.08, 0.08, 0.1),
    )
    teach.finish(fig, args)
    return 0


# %%
# Run as a script, the example writes its PNG into the current folder; in this gallery the
# figure above is that PNG.


if __name__ == "__main__":
    # Exit only on failure, so that sphinx-gallery can run the script too.
    if status := teach.run_example(main, None):
        sys.exit(status)
