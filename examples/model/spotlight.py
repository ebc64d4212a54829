#!/usr/bin/env python
"""The spotlight's cone and exponent
=================================

The spotlight's cone and exponent: f_spot = cos(theta)^e inside theta <= theta_c.

A spotlight 3 units above a plane points straight down. The top row changes
the cut-off angle ``theta_c`` with exponent 0 (a hard-edged disc); the bottom
row keeps ``theta_c = 40 deg`` and raises the exponent ``e``, which softens the
disc towards its centre. The white circle on the plane marks the cut-off,
radius ``3 tan(theta_c)``. Under the panels: ``f_spot`` against ``theta``.

Run ``python examples/model/spotlight.py`` (writes ``spotlight.png`` here);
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
# A spotlight 3 units above a plane, pointing down; each case is one cutoff and one
# exponent of ``f_spot = cos(theta)^e`` inside the cone.

HEIGHT = 3.0
#: (cutoff in degrees, exponent, colour of the curve)
CASES = [
    (15.0, 0.0, "#9467bd"),
    (25.0, 0.0, "#1f77b4"),
    (40.0, 0.0, "#444444"),
    (40.0, 5.0, "#2ca02c"),
    (40.0, 30.0, "#ff7f0e"),
    (40.0, 120.0, "#d62728"),
]


TITLE = "The spotlight's cone and exponent: f_spot = cos(theta)^e inside theta <= theta_c."


def cone_outline(cutoff: float):
    """The cut-off circle on the plane, drawn unlit (a ``setup`` callback)."""

    def setup(pl):
        radius = HEIGHT * np.tan(np.radians(cutoff))
        t = np.linspace(0, 2 * np.pi, 181)
        ring = np.c_[radius * np.cos(t), radius * np.sin(t), np.full_like(t, 0.01)]
        pl.add_mesh(
            pv.lines_from_points(ring), color=(1.0, 1.0, 1.0), line_width=1.5, lighting=False
        )
        # the bulb encloses the light: it must not cast shadows, or it would put the light out
        bulb = pl.add_mesh(
            pv.Sphere(radius=0.08, center=(0, 0, HEIGHT)), color=(1.0, 0.85, 0.2), lighting=False
        )
        vl.set_material(bulb, casts_shadows=False)
        for x in (-radius, radius):
            pl.add_mesh(
                pv.Line((0, 0, HEIGHT), (x, 0, 0.01)),
                color=(1.0, 0.85, 0.2),
                line_width=1.0,
                lighting=False,
            )

    return setup


# %%
# Top row: the cutoff changes; bottom row: the exponent. The drawn circle is the cone's
# edge on the plane.


def main(argv: Sequence[str] | None = None) -> int:
    parser = teach.example_parser(TITLE, "spotlight.png", default_size="300x240")
    args = teach.parse_args(parser, argv)
    backend = teach.resolve_backend(args.backend)
    plane = pv.Plane(
        center=(0, 0, 0), i_size=18.0, j_size=18.0, i_resolution=180, j_resolution=180
    )
    material = vl.Material(ambient=0.0, diffuse=0.9, specular=0.0, color=(0.95, 0.95, 0.9))
    variants = []
    for cutoff, exponent, _ in CASES:
        spot = vl.SpotLight(
            (0, 0, HEIGHT),
            (0, 0, -1),
            cutoff=cutoff,
            exponent=exponent,
            color=(1.0, 0.9, 0.7),
            intensity=1.0,
        )
        variants.append(
            {
                "title": f"θ_c = {cutoff:g}°, e = {exponent:g}",
                "formula": "f_spot = 1 inside the cone"
                if exponent == 0
                else f"f_spot = cos^{exponent:g} θ",
                "lights": [spot],
                "setup": cone_outline(cutoff),
            }
        )
    interpolation = "gouraud" if backend == "reference" else "phong"

    def curves(ax, images):
        theta = np.linspace(0.0, 50.0, 501)
        cos_t = np.cos(np.radians(theta))
        for cutoff, exponent, colour in CASES:
            f = np.where(theta <= cutoff, cos_t**exponent, 0.0)
            ax.plot(
                theta, f, color=colour, linewidth=2, label=f"θ_c = {cutoff:g}°, e = {exponent:g}"
            )
        ax.set_xlim(0, 50)
        ax.set_ylim(0, 1.08)
        ax.set_xlabel("θ, the angle between the spot axis u and −l (degrees)")
        ax.set_ylabel("f_spot")
        ax.set_title("cos θ = u·(−l);  f_spot = cosᵉθ where θ ≤ θ_c, else 0", fontsize=10)
        ax.legend(fontsize=8, frameon=False, ncol=2)
        ax.grid(alpha=0.3)

    fig = teach.compare(
        plane,
        variants,
        lighting=vl.Lighting([], interpolation=interpolation),
        backend=backend,
        material=material,
        size=args.size,
        ncols=3,
        camera=[(0.0, -6.0, 7.4), (0.0, 0.2, 0.7), (0.0, 0.0, 1.0)],
        view_angle=36.0,
        multi_samples=args.msaa,
        title="Spotlight: cut-off angle (top) and exponent (bottom)",
        footer=f"rendered with the {teach.backend_label(backend)}; linear RGB",
        below=curves,
        below_height=1.0,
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
