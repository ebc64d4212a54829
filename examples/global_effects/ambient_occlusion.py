#!/usr/bin/env python
"""Ambient occlusion
=================

The same figure lit by ambient light three ways: plain, with VTK's screen-space ambient
occlusion (SSAO), and with vislight's exact occlusion.

The course's ambient term ``R_a L_a`` lights every point alike, so the crevices of a
cluster of spheres and the floor under it get as much ambient light as an open plane.
With ``AmbientLight(occlusion=True)`` the term becomes ``R_a L_a A(p)``, ``A`` the
cosine-weighted fraction of the sky above ``p`` that no surface hides (docs/model.md,
"Ambient occlusion"). Under ``backend="vtk"`` it maps to VTK's SSAO pass, which sees only
the depth buffer (and warns so); the shader backend traces ``A`` with Embree, once per
geometry, and reads it from a texture.

Run ``python examples/global_effects/ambient_occlusion.py`` (writes
``ambient_occlusion.png`` here); ``--output``, ``--size WxH`` (per panel), ``--show``.
"""

from __future__ import annotations

import sys
import warnings
from collections.abc import Sequence

import numpy as np
import pyvista as pv

import vislight as vl
from vislight.apps import teach

TITLE = "Ambient light plain, with VTK's SSAO and with exact occlusion."


# %%
# A molecule-like cluster of spheres resting on a floor.


def scene() -> list:
    floor = pv.Plane(i_size=10.0, j_size=10.0, i_resolution=1, j_resolution=1).triangulate()
    grey = vl.Material(ambient=1.0, diffuse=0.5, specular=0.0, color=(0.85, 0.85, 0.8))
    items = [(floor, grey)]
    rng = np.random.default_rng(7)
    centres = [(0.0, 0.0, 0.7), (1.1, 0.3, 0.55), (-0.8, 0.9, 0.6), (0.2, -1.0, 0.5),
               (-0.4, -0.2, 1.6), (0.6, 0.6, 1.5)]  # fmt: skip
    for c in centres:
        ball = pv.Sphere(radius=c[2] if c[2] < 1 else 0.55, center=c, theta_resolution=64,
                         phi_resolution=48)  # fmt: skip
        tint = 0.55 + 0.35 * rng.random(3)
        items.append((ball, vl.Material(ambient=1.0, diffuse=0.5, specular=0.2, color=tint)))
    return items


# %%
# Three panels: the same ambient light of 0.6 (and a weak sun for the shapes), plain,
# as VTK's SSAO, and exact (64 samples per pixel's point, once per geometry).


def main(argv: Sequence[str] | None = None) -> int:
    parser = teach.example_parser(
        TITLE, "ambient_occlusion.png", backend=None, default_size="320x240"
    )
    args = teach.parse_args(parser, argv)
    sun = vl.DistantLight((-0.5, 0.4, -1.0), intensity=0.35, shadows=False)
    plain = vl.AmbientLight(0.6)
    occluded = vl.AmbientLight(0.6, occlusion=True, samples=64)
    variants = [
        {"title": "ambient, plain", "formula": "R_a L_a", "lights": [plain, sun],
         "backend": "shader"},
        {"title": "VTK's SSAO", "formula": "screen space (backend vtk)",
         "lights": [occluded, sun], "backend": "vtk"},
        {"title": "exact occlusion", "formula": "R_a L_a A(p)", "lights": [occluded, sun],
         "backend": "shader"},
    ]  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", vl.ApproximationWarning)  # SSAO: says it is screen-space
        fig = teach.compare(
            scene(),
            variants,
            lighting=vl.Lighting([plain, sun]),
            backend="shader",
            size=args.size,
            ncols=3,
            camera=[(5.0, -6.5, 4.5), (0.0, 0.0, 0.6), (0.0, 0.0, 1.0)],
            view_angle=30.0,
            multi_samples=args.msaa,
            background=(0.55, 0.65, 0.8),
            title="Ambient occlusion: what hides the sky (vtk SSAO against the shader's exact A)",
            footer="AmbientLight(0.6, occlusion=True, samples=64); a sun of 0.35, no shadows",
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
