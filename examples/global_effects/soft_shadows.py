#!/usr/bin/env python
"""Soft shadows
============

Hard and soft shadows drawn by the shader backend: a point light, spherical lights of
growing radius, and a sun with an angular diameter.

A light with a size (``PointLight(radius=r)``, ``SpotLight(radius=r)``,
``DistantLight(angle=a)``) keeps its shading but its visibility ``V`` becomes the
fraction of the light a point sees (docs/model.md, "Lights with a size"): a shadowed
point receives ``1 - s (1 - V)`` of the light's diffuse and specular terms. The
penumbra widens with the light's size and with the distance from the caster; where the
sphere touches the floor the shadow stays sharp. ``radius=0`` is exactly the hard
shadow. The shader backend traces the visibility of the point under each pixel (Embree
shadow rays, ``samples`` stratified directions per light) and reads it from a texture.

Run ``python examples/global_effects/soft_shadows.py`` (writes ``soft_shadows.png`` here);
``--output``, ``--size WxH`` (per panel), ``--show``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import pyvista as pv

import vislight as vl
from vislight.apps import teach

# %%
# A sphere resting on a floor, lit from above and to the side; a little ambient light
# keeps the shadows from going black.

TITLE = "Hard and soft shadows drawn by the shader backend."


def scene() -> list:
    floor = pv.Plane(i_size=8.0, j_size=8.0, i_resolution=1, j_resolution=1).triangulate()
    ball = pv.Sphere(radius=0.8, center=(0, 0, 0.8), theta_resolution=96, phi_resolution=64)
    return [
        (floor, vl.Material(ambient=0.3, diffuse=0.8, specular=0.0, color=(0.85, 0.85, 0.8))),
        (ball, vl.Material(ambient=0.3, diffuse=0.7, specular=0.4, shininess=40,
                           color=(0.8, 0.35, 0.2))),
    ]  # fmt: skip


# %%
# One panel per light: a point light, spheres of radius 0.25 and 0.75 at the same place,
# and a sun of 10 degrees. Each casts its shadow with 64 samples per pixel.


def main(argv: Sequence[str] | None = None) -> int:
    parser = teach.example_parser(TITLE, "soft_shadows.png", backend=None, default_size="320x240")
    args = teach.parse_args(parser, argv)
    ambient = vl.AmbientLight(0.25)
    where = (1.5, -1.0, 3.5)
    panels = [
        ("point light (radius 0)", "V = 0 or 1", vl.PointLight(where)),
        ("radius 0.25", "V = the part of the sphere seen",
         vl.PointLight(where, radius=0.25, samples=64)),
        ("radius 0.75", "a wider penumbra", vl.PointLight(where, radius=0.75, samples=64)),
        ("sun, angle 10 deg", "DistantLight(angle=10)",
         vl.DistantLight((-0.4, 0.3, -1.0), angle=10.0, samples=64)),
    ]  # fmt: skip
    variants = [
        {"title": title, "formula": formula, "lights": [ambient, light], "backend": "shader"}
        for title, formula, light in panels
    ]
    fig = teach.compare(
        scene(),
        variants,
        lighting=vl.Lighting([ambient, vl.PointLight(where)]),
        backend="shader",
        size=args.size,
        ncols=4,
        camera=[(4.0, -6.0, 4.5), (0.0, 0.0, 0.5), (0.0, 0.0, 1.0)],
        view_angle=30.0,
        multi_samples=args.msaa,
        background=(0.55, 0.65, 0.8),
        title="Soft shadows: the light's size sets the penumbra (shader backend)",
        footer="vislight shader backend: exact per-pixel visibility, 64 samples per light",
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
