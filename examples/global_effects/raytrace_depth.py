#!/usr/bin/env python
"""Ray-tracing depth
=================

Ray-tracing depth 0, 1, 2 and 3 side by side, with shadows on (top) and off (bottom).

Three spheres on a floor: a mirror (reflectivity 0.85), a glass ball
(transmission 0.9, ior 1.5) and a matte red one; the floor reflects a little.
docs/model.md, "Global terms": ``I = I_local + k_r I(reflected) + k_t (F I(reflected)
+ (1 - F) I(refracted))``, with Schlick's ``F``. Depth 0 is the local model
alone; each extra level lets one more bounce through (the mirror shows the
others at depth 1, the others' reflections in it at depth 2...). With shadows
on, a light's diffuse and specular terms are multiplied by its visibility V.

Run ``python examples/global_effects/raytrace_depth.py`` (writes ``raytrace_depth.png`` here);
``--output``, ``--size WxH`` (per panel), ``--show``. Needs the ray tracer.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import pyvista as pv

import vislight as vl
from vislight.apps import teach

# %%
# Three spheres on a floor: a mirror, a glass ball and a matte one. Each bounce of the
# ray tracer adds what the local model cannot give: reflections, refraction, shadows.

TITLE = "Ray-tracing depth 0, 1, 2 and 3 side by side, with shadows on (top) and off (bottom)."


def scene() -> list:
    floor = pv.Plane(center=(0, 0, 0), i_size=9.0, j_size=9.0, i_resolution=1, j_resolution=1)
    res = dict(theta_resolution=96, phi_resolution=64)
    return [
        (
            floor.triangulate(),
            vl.Material(
                ambient=0.3, diffuse=0.7, specular=0.0, color=(0.8, 0.8, 0.75), reflectivity=0.25
            ),
        ),
        (
            pv.Sphere(radius=0.9, center=(-1.05, 0.4, 0.9), **res),
            vl.Material(
                ambient=0.1,
                diffuse=0.1,
                specular=0.8,
                shininess=200,
                color=(0.9, 0.9, 0.95),
                reflectivity=0.85,
            ),
        ),
        (
            pv.Sphere(radius=0.65, center=(0.9, -0.6, 0.65), **res),
            vl.Material(
                ambient=0.05,
                diffuse=0.05,
                specular=0.9,
                shininess=300,
                color=(0.9, 0.95, 1.0),
                reflectivity=0.05,
                transmission=0.9,
                ior=1.5,
            ),
        ),
        (
            pv.Sphere(radius=0.5, center=(1.1, 1.3, 0.5), **res),
            vl.Material(
                ambient=0.3, diffuse=0.8, specular=0.4, shininess=40, color=(0.85, 0.15, 0.1)
            ),
        ),
    ]


# %%
# Depth 0 to 3 side by side, shadows on (top) and off (bottom).


def main(argv: Sequence[str] | None = None) -> int:
    parser = teach.example_parser(
        TITLE, "raytrace_depth.png", backend=None, default_size="320x240"
    )
    args = teach.parse_args(parser, argv)
    lighting = vl.Lighting(
        [
            vl.AmbientLight(0.25),
            vl.PointLight((3.0, -3.0, 5.0), intensity=0.9),
            vl.DistantLight((-0.3, 0.5, -1.0), intensity=0.3, shadows=True),
        ]
    )
    formulas = {
        0: "I = I_local (no secondary rays)",
        1: "+ k_r I(reflected) + k_t (...) once",
        2: "two bounces",
        3: "three bounces",
    }
    variants = []
    for shadows in (True, False):
        for depth in range(4):
            variants.append(
                {
                    "title": f"max_depth = {depth}, shadows {'on' if shadows else 'off'}",
                    "formula": formulas[depth]
                    if shadows
                    else ("V = 1 for every light" if depth == 0 else None),
                    "backend": "raytrace",
                    "max_depth": depth,
                    "shadows": shadows,
                }
            )
    fig = teach.compare(
        scene(),
        variants,
        lighting=lighting,
        backend="raytrace",
        size=args.size,
        ncols=4,
        camera=[(1.5, -7.0, 3.6), (0.0, 0.2, 0.6), (0.0, 0.0, 1.0)],
        view_angle=34.0,
        multi_samples=args.msaa,
        background=(0.55, 0.65, 0.8),
        title="Whitted ray tracing: recursion depth (left to right), shadows (top) and none",
        footer="vislight ray tracer (vislight.raytrace), 1 sample per pixel; linear RGB",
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
