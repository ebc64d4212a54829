#!/usr/bin/env python
"""Taking over a light-kit plot
=============================

A PyVista plot as people make it: the default light kit, a flat cube and a smooth sphere
with PyVista's ``ambient=``, ``specular=`` and ``specular_power=``. One call,
``vl.Lighting.from_plotter``, turns its lights into vislight lights that draw what VTK
draws: the light kit's five lights in the camera's frame (``frame="camera"``), and VTK's
implicit white ambient light of 1 that VTK applies to every material's ``ambient=``.

The panels: VTK's own picture; the same plot taken over by the shader backend (the model,
per pixel); the camera moved, VTK and vislight again (the light kit moves with the camera
in both); and the taken-over lighting with one vislight light added, a spotlight casting
half-strength shadows (``shadow_strength=0.5``) in the ray tracer.

Run ``python examples/pyvista_plots/takeover_light_kit.py`` (writes
``takeover_light_kit.png`` here); ``--output``, ``--size WxH`` (per panel), ``--show``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import numpy as np
import pyvista as pv

import vislight as vl
from vislight.apps import teach

# %%
# The plot, as a PyVista user writes it: nothing of vislight in it. The cube is flat
# (PyVista's default), the sphere smooth; each keeps its shading when taken over.

TITLE = "A light-kit plot taken over by vislight"
CAMERA = [(2.0, 3.0, 4.5), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)]


def plot(size: tuple[int, int], msaa: int) -> pv.Plotter:
    """PyVista's default light kit, a smooth sphere and a flat cube on a floor."""
    pl = pv.Plotter(off_screen=True, window_size=list(size))
    pl.ren_win.SetMultiSamples(msaa)
    pl.set_background((0.12, 0.12, 0.14))
    pl.add_mesh(pv.Sphere(radius=0.6, center=(-0.8, 0.1, 0.0)), color="tan",
                smooth_shading=True, specular=0.6, specular_power=30, ambient=0.15)  # fmt: skip
    pl.add_mesh(pv.Cube(center=(0.8, 0.0, 0.0)), color="lightblue", specular=0.3, ambient=0.2)
    pl.add_mesh(pv.Plane(center=(0, -0.6, 0), direction=(0, 1, 0), i_size=5, j_size=4),
                color=(0.62, 0.62, 0.6), ambient=0.1)  # fmt: skip
    pl.camera_position = CAMERA
    return pl


def shot(pl: pv.Plotter) -> np.ndarray:
    pl.render()
    return np.ascontiguousarray(pl.screenshot(return_img=True)[..., :3])


# %%
# The figure: VTK's own and the taken-over picture side by side, before and after the
# camera moves, and one light added to the taken-over set.


def main(argv: Sequence[str] | None = None) -> int:
    parser = teach.example_parser(TITLE, "takeover_light_kit.png", default_size="260x200",
                                  backend=None)  # fmt: skip
    args = teach.parse_args(parser, argv)
    images, titles = [], []

    own = plot(args.size, args.msaa)
    images.append(shot(own))
    titles.append("VTK's own (light kit)")
    taken = plot(args.size, args.msaa)
    lighting = vl.Lighting.from_plotter(taken)
    lighting.apply(taken, backend="shader")
    images.append(shot(taken))
    titles.append("taken over, shader backend")

    for pl in (own, taken):
        pl.camera.azimuth = 120
    images.append(shot(own))
    titles.append("camera moved: VTK's own")
    images.append(shot(taken))
    titles.append("camera moved: taken over")
    lighting.remove(taken)

    spot = vl.SpotLight((-3.0, 2.5, 0.5), (1.0, -0.9, -0.1), cutoff=40, exponent=2,
                        intensity=0.7, shadow_strength=0.5)  # fmt: skip
    added = vl.Lighting([*lighting.lights, spot])
    images.append(vl.raytrace(taken, added, max_depth=0).image)
    titles.append("+ a spotlight, half shadows")
    for pl in (own, taken):
        pl.close()
    images = [
        (np.clip(im, 0, 1) * 255).astype(np.uint8) if im.dtype != np.uint8 else im for im in images
    ]
    fig = teach.panel_figure(
        images,
        titles,
        ncols=3,
        title=TITLE,
        footer="Lighting.from_plotter: the light kit as camera-frame lights, "
        "plus VTK's implicit ambient light of 1",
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
