#!/usr/bin/env python
"""Flat, Gouraud and Phong interpolation
=====================================

Flat, Gouraud and Phong interpolation on a low-poly sphere under the same light.

Same mesh (a 12 x 8 UV sphere), same point light, same material; only where
docs/model.md is evaluated changes:

- flat: once per face, with the face normal ``normalize((p2 - p1) x (p3 - p1))``;
- Gouraud: at the vertices, the colours interpolated across each face (the
  highlight falls apart: it exists only where a vertex catches it);
- Phong: per pixel, with the normals interpolated and renormalised.

The fourth panel is the reference's own Gouraud: :func:`vislight.shade` at
the vertices, drawn as RGB vertex colours with lighting off. It matches the
shader's Gouraud panel (within 2/255 at the 99th percentile, tested), since no
vertex colour here exceeds 1 (the 8-bit vertex colours clamp before
interpolating; a shader clamps after).

Run ``python examples/model/interpolation.py`` (writes ``interpolation.png`` here);
``--output``, ``--size WxH`` (per panel), ``--show``. Needs the shader backend.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import pyvista as pv

import vislight as vl
from vislight.apps import teach

# %%
# One low-poly sphere, one point light, one material: only where the model is
# evaluated changes (per face, per vertex, per pixel).

#: The scene: a 12 x 8 UV sphere; the light sits where vertex 57's mirror
#: direction points, so that one vertex catches the highlight exactly.
MATERIAL = vl.Material(
    ambient=0.15, diffuse=0.6, specular=0.35, shininess=40, color=(0.35, 0.55, 0.95)
)
LIGHTS = [vl.AmbientLight(0.25), vl.PointLight((-1.12, -3.0, 3.76), intensity=1.0)]
CAMERA = [(1.2, -4.6, 2.2), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)]


TITLE = "Flat, Gouraud and Phong interpolation on a low-poly sphere under the same light."


def low_poly_sphere() -> pv.PolyData:
    """The 12 x 8 UV sphere with its (smooth) vertex normals."""
    return pv.Sphere(radius=1.0, theta_resolution=12, phi_resolution=8)


# %%
# Three panels, one per interpolation; Gouraud misses the highlight that falls between
# vertices, Phong catches it.


def main(argv: Sequence[str] | None = None) -> int:
    parser = teach.example_parser(TITLE, "interpolation.png", backend=None)
    args = teach.parse_args(parser, argv)
    sphere = low_poly_sphere()
    material = MATERIAL
    # A closed sphere shows no back faces: one-sided lighting, the plain model.
    lighting = vl.Lighting(LIGHTS, model="phong", two_sided=False)
    variants = [
        {
            "title": "flat",
            "formula": "one face normal, (p₂−p₁)×(p₃−p₁)",
            "interpolation": "flat",
        },
        {
            "title": "Gouraud",
            "formula": "I at the vertices, colours interpolated",
            "interpolation": "gouraud",
        },
        {
            "title": "Phong",
            "formula": "n interpolated, renormalised, I per pixel",
            "interpolation": "phong",
        },
        {
            "title": "reference Gouraud",
            "formula": "vislight.shade at the vertices, unlit",
            "interpolation": "gouraud",
            "backend": "reference",
        },
    ]
    fig = teach.compare(
        sphere,
        variants,
        lighting=lighting,
        backend="shader",
        material=material,
        size=args.size,
        camera=CAMERA,
        multi_samples=args.msaa,
        title="Interpolation: where the lighting model is evaluated",
        footer="panels 1-3: vislight shader backend; panel 4: vislight.shade at the vertices "
        "(exact Gouraud of the reference); linear RGB",
        background=(0.1, 0.1, 0.12),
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
