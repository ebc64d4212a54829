#!/usr/bin/env python
"""Specular models and the 4-alpha rule
====================================

Specular models side by side: Phong at alpha, Blinn-Phong at 4 alpha and at alpha, VTK.

One sphere, one point light, one shininess ``alpha``:

- Phong ``S = max(r.v, 0)^alpha``;
- Blinn-Phong with the course's 4-alpha rule ``S = max(n.h, 0)^(4 alpha)``,
  which gives a highlight close to Phong's in size;
- plain Blinn-Phong ``S = max(n.h, 0)^alpha``: the same exponent spreads the
  highlight much wider, since the angle between n and h is about half the
  angle between r and v;
- VTK's built-in pipeline with the same material.

Under the panels: the profile of the highlight along the image's middle row,
the lines computed with :func:`vislight.shade` at the exact sphere points
under each pixel of that row, the markers read from the rendered images.

Run ``python examples/model/specular_models.py`` (writes ``specular_models.png``
here); ``--output``, ``--size WxH`` (per panel), ``--alpha``, ``--show``.
Needs the shader backend.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence

import numpy as np
import pyvista as pv

import vislight as vl
from vislight.apps import teach

# %%
# One sphere, one point light, one shininess alpha. Phong's ``max(r.v, 0)^alpha`` and
# Blinn-Phong's ``max(n.h, 0)^(4 alpha)`` agree head-on and part at grazing light.

EYE = np.array([0.0, -5.0, 0.0])
CAMERA = [tuple(EYE), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)]
VIEW_ANGLE = 30.0
LIGHT = vl.PointLight((3.0, -4.0, 0.0), intensity=1.0)


TITLE = "Specular models side by side: Phong at alpha, Blinn-Phong at 4 alpha and at alpha, VTK."


def material_for(alpha: float) -> vl.Material:
    """The demo's grey material at shininess ``alpha``."""
    return vl.Material(ambient=0.0, diffuse=0.35, specular=0.6, shininess=alpha)


def row_points(size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The unit-sphere points under the pixel centres of the middle image row.

    Returns the pixel columns that hit, the points and the normals. The camera
    looks along +y from EYE with up +z and a vertical view angle VIEW_ANGLE;
    a pixel's ray goes through its centre, as in OpenGL.
    """
    w, h = size
    row = h // 2
    t = math.tan(math.radians(VIEW_ANGLE) / 2.0)
    cols = np.arange(w)
    x_ndc = (2.0 * (cols + 0.5) / w - 1.0) * t * w / h
    y_ndc = (1.0 - 2.0 * (row + 0.5) / h) * t
    d = np.stack([x_ndc, np.ones(w), np.full(w, y_ndc)], axis=1)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    # |EYE + s d|^2 = 1: s^2 + 2 s (EYE.d) + |EYE|^2 - 1 = 0, nearest root.
    b = d @ EYE
    disc = b * b - (EYE @ EYE - 1.0)
    hit = disc > 0
    s = -b[hit] - np.sqrt(disc[hit])
    p = EYE + s[:, None] * d[hit]
    return cols[hit], p, p.copy()


# %%
# Four panels: Phong at alpha, Blinn-Phong at 4 alpha, Blinn-Phong at alpha, and VTK's
# own pipeline, with the specular term along one row of pixels below.


def main(argv: Sequence[str] | None = None) -> int:
    parser = teach.example_parser(
        TITLE, "specular_models.png", backend=None, default_size="300x300"
    )
    parser.add_argument("--alpha", type=float, default=20.0, help="shininess alpha (default 20)")
    args = teach.parse_args(parser, argv)
    alpha = args.alpha
    sphere = pv.Sphere(radius=1.0, theta_resolution=180, phi_resolution=120)
    material = material_for(alpha)
    lighting = vl.Lighting([LIGHT], model="phong", interpolation="phong")
    cases = [
        ("Phong, α", "S = max(r·v, 0)^α", dict(model="phong"), "shader", "#1f77b4"),
        (
            "Blinn-Phong, 4α",
            "S = max(n·h, 0)^(4α)",
            dict(model="blinn-phong", blinn_scale=4.0),
            "shader",
            "#d62728",
        ),
        (
            "Blinn-Phong, α",
            "S = max(n·h, 0)^α",
            dict(model="blinn-phong", blinn_scale=1.0),
            "shader",
            "#2ca02c",
        ),
        ("VTK built-in", "VTK's own shader, same material", dict(model="phong"), "vtk", "#7f7f7f"),
    ]
    variants = [
        {"title": f"{name} (α = {alpha:g})", "formula": formula, "backend": backend, **opts}
        for name, formula, opts, backend, _ in cases
    ]
    cols, p, n = row_points(args.size)

    def profile(ax, images):
        x = p[:, 0]
        for (name, _, opts, backend, colour), img in zip(cases, images, strict=True):
            measured = img[args.size[1] // 2, cols, 0] / 255.0
            if backend == "shader":
                ref = vl.shade(p, n, EYE, [LIGHT], material, **opts)[:, 0]
                style = {
                    "Phong, α": dict(linewidth=4.5, alpha=0.55),
                    "Blinn-Phong, 4α": dict(linewidth=1.6, linestyle="--"),
                }.get(name, dict(linewidth=2))
                ax.plot(
                    x, np.minimum(ref, 1.0), color=colour, **style, label=f"{name}: vislight.shade"
                )
            every = max(1, len(x) // 60)
            ax.plot(
                x[::every],
                measured[::every],
                "o",
                color=colour,
                markersize=3.5,
                markerfacecolor="none",
                label=f"{name}: pixels",
            )
        ax.set_xlabel("x on the sphere along the middle row of each panel")
        ax.set_ylabel("I (red channel, linear)")
        ax.set_title(
            f"The highlight's profile: lines = vislight.shade, circles = rendered pixels "
            f"(diffuse {material.diffuse[0]:g}, specular {material.specular[0]:g})",
            fontsize=10,
        )
        ax.set_xlim(-1.0, 1.0)
        ax.set_ylim(0, 1.05)
        ax.legend(fontsize=7.5, frameon=False, ncol=2, loc="upper left")
        ax.grid(alpha=0.3)

    fig = teach.compare(
        sphere,
        variants,
        lighting=lighting,
        backend="shader",
        material=material,
        size=args.size,
        camera=CAMERA,
        view_angle=VIEW_ANGLE,
        multi_samples=args.msaa,
        title="Specular models at the same shininess α",
        below=profile,
        below_height=1.1,
        footer="panels 1-3: vislight shader backend; panel 4: VTK built-in pipeline; "
        "point light at (3, -4, 0), camera at (0, -5, 0); linear RGB",
        background=(0.0, 0.0, 0.0),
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
