#!/usr/bin/env python
"""Light types
===========

The light types of docs/model.md, each alone and then all together.

A sphere on a floor under an ambient, a distant, a point and a spot light, and a
headlight: a distant light in the camera's frame (``frame="camera"``), which moves
with the camera as VTK's headlight does (docs/model.md, "Lights in the camera's
frame"). One panel per light (only that light's terms), then their sum. The colour of
a point is the sum over lights, so the last panel is the sum of the others
(before the display clamps at 1).

Run ``python examples/model/light_types.py`` (writes ``light_types.png`` here);
``--output``, ``--size WxH`` (per panel), ``--backend``, ``--show``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import pyvista as pv

import vislight as vl
from vislight.apps import teach

# %%
# The scene: a sphere on a floor, and one light of each kind. Each light is a 3x3
# matrix (rows ambient, diffuse, specular; columns RGB), and ``light.matrix`` shows it.

TITLE = "The light types, each alone and then all together."


def scene() -> list:
    """A sphere on a floor, with their materials."""
    floor = pv.Plane(center=(0, 0, 0), i_size=6.0, j_size=6.0, i_resolution=60, j_resolution=60)
    sphere = pv.Sphere(radius=0.8, center=(0, 0, 0.8), theta_resolution=96, phi_resolution=64)
    return [
        (
            floor,
            vl.Material(
                ambient=0.6, diffuse=0.75, specular=0.05, shininess=5, color=(0.85, 0.85, 0.82)
            ),
        ),
        (
            sphere,
            vl.Material(
                ambient=0.6, diffuse=0.7, specular=0.5, shininess=40, color=(0.25, 0.5, 0.9)
            ),
        ),
    ]


def lights() -> dict[str, vl.Light]:
    """The lights, by kind (the headlight is a distant light in the camera's frame)."""
    return {
        "ambient": vl.AmbientLight((0.3, 0.3, 0.32)),
        "distant": vl.DistantLight((0.4, 1.0, -0.9), color=(1.0, 0.97, 0.9), intensity=1.0),
        "point": vl.PointLight(
            (-1.8, -1.6, 2.0), color=(1.0, 0.75, 0.45), intensity=1.3, attenuation=(1, 0, 0.12)
        ),
        "spot": vl.SpotLight(
            (1.6, -2.4, 3.6),
            (-0.55, 0.9, -1.3),
            cutoff=20.0,
            exponent=6.0,
            color=(0.55, 0.85, 1.0),
            intensity=0.8,
        ),
        "headlight": vl.DistantLight((0, 0, -1), frame="camera", intensity=0.35),
    }


FORMULAS = {
    "ambient": "I = R_a I_a   (no direction)",
    "distant": "l = −w at every point, f_att = 1",
    "point": "f_att = 1 / (a + b d + c d²)",
    "spot": "f_spot = cosᵉθ for θ ≤ θ_c, else 0",
    "headlight": "l = the view axis, in the camera's frame",
    "all": "I = R_a I_a + Σᵢ (terms of light i)",
}


# %%
# One panel per light, then all four: ``teach.compare`` renders each variant with the same
# camera and backend, and writes the formula of the light's term under its panel.


def main(argv: Sequence[str] | None = None) -> int:
    parser = teach.example_parser(
        "The light types, each alone and then all together.", "light_types.png"
    )
    args = teach.parse_args(parser, argv)
    backend = teach.resolve_backend(args.backend)
    ls = lights()
    variants = [
        {
            "title": f"{kind} alone" if kind == "headlight" else f"{kind} light alone",
            "formula": FORMULAS[kind],
            "lights": [light],
        }
        for kind, light in ls.items()
    ]
    variants.append(
        {"title": "all together", "formula": FORMULAS["all"], "lights": list(ls.values())}
    )
    interpolation = "gouraud" if backend == "reference" else "phong"
    lighting = vl.Lighting(list(ls.values()), model="phong", interpolation=interpolation)
    fig = teach.compare(
        scene(),
        variants,
        lighting=lighting,
        backend=backend,
        size=args.size,
        camera=[(2.6, -5.2, 3.2), (0.0, 0.0, 0.5), (0.0, 0.0, 1.0)],
        multi_samples=args.msaa,
        title="Light types: each alone, then combined",
        footer=f"rendered with the {teach.backend_label(backend)}; linear RGB, clamped to [0, 1]",
        background=(0.1, 0.1, 0.12),
        ncols=3,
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
