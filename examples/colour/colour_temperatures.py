#!/usr/bin/env python
"""Colour temperatures and illuminants
===================================

The same ColorChecker patches under candlelight, a tungsten bulb, daylight and a
fluorescent tube: light colours that are spectra, and the exact light x reflectance
products.

Six spheres, each painted with one measured reflectance of the X-Rite ColorChecker
(``vl.reflectance``), lit by one point light whose colour is a spectrum: a blackbody at
a temperature (``vl.blackbody``) or a CIE illuminant (``vl.illuminant``). Each panel is
one light. The colour of a point is ``R x L`` per row; for spectral lights and materials
vislight swaps the componentwise RGB product for the integral of the two spectra
(docs/colour.md), computed once per light and material, so the exact colour costs nothing
per pixel.

Run ``python examples/colour/colour_temperatures.py`` (writes ``colour_temperatures.png``
here); ``--output``, ``--size WxH`` (per panel), ``--backend``, ``--show``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import pyvista as pv

import vislight as vl
from vislight.apps import teach

# %%
# The patches: six ColorChecker reflectances, each a sphere with a spectral diffuse row.
# A reflectance is a spectrum too; ``material.matrix`` shows its RGB under equal energy.

PATCHES = ["dark skin", "blue sky", "foliage", "orange", "purplish blue", "yellow green"]


def scene() -> list:
    """Six spheres in a row on a grey floor, each one ColorChecker patch."""
    floor = pv.Plane(center=(0, 0, -0.45), i_size=9.0, j_size=4.0)
    items = [(floor, vl.Material(ambient=0.2, diffuse=0.6, specular=0.0, color=0.6))]
    for i, name in enumerate(PATCHES):
        sphere = pv.Sphere(radius=0.45, center=(1.1 * (i - 2.5), 0.0, 0.0))
        material = vl.Material(
            ambient=0.2, diffuse=0.85, specular=0.15, shininess=20, color=vl.reflectance(name)
        )
        items.append((sphere, material))
    return items


# %%
# The lights: each panel one point light, its colour a spectrum normalised to luminance 1.
# Warm temperatures pull every patch towards orange; the fluorescent tube's spiky spectrum
# shifts some patches more than its RGB colour alone predicts.

LIGHTS = {
    "candle, 1900 K": vl.blackbody(1900),
    "tungsten, 2856 K (CIE A)": vl.illuminant("A"),
    "daylight, 6504 K (D65)": vl.illuminant("D65"),
    "cool fluorescent (FL2)": vl.illuminant("FL2"),
}

TITLE = "ColorChecker patches under blackbodies and CIE illuminants"


def lighting_for(color) -> vl.Lighting:
    """An ambient fill and one point light of the given spectral colour."""
    return vl.Lighting(
        [
            vl.AmbientLight(color=color, intensity=0.4),
            vl.PointLight((-1.5, -4.0, 3.0), color=color, intensity=2.2, attenuation=(1, 0, 0)),
        ]
    )


# %%
# The figure: one panel per light, the same camera, the same materials; only the light's
# spectrum changes.


def main(argv: Sequence[str] | None = None) -> int:
    parser = teach.example_parser(TITLE, "colour_temperatures.png", default_size="360x150")
    args = teach.parse_args(parser, argv)
    backend = teach.resolve_backend(args.backend)
    variants = [
        {"title": label, "formula": "L(λ) · R(λ), integrated", "lighting": lighting_for(color)}
        for label, color in LIGHTS.items()
    ]
    interpolation = "gouraud" if backend == "reference" else "phong"
    lighting = vl.Lighting(lighting_for(LIGHTS["daylight, 6504 K (D65)"]).lights)
    lighting.interpolation = interpolation
    fig = teach.compare(
        scene(),
        variants,
        lighting=lighting,
        backend=backend,
        size=args.size,
        camera=[(0.0, -6.2, 1.4), (0.0, 0.0, -0.05), (0.0, 0.0, 1.0)],
        multi_samples=args.msaa,
        title="The same reflectances under four light spectra",
        footer=f"rendered with the {teach.backend_label(backend)}; linear RGB, clamped to [0, 1]",
        background=(0.08, 0.08, 0.09),
        ncols=2,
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
