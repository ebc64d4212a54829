#!/usr/bin/env python
"""The vectors of one point
========================

The vectors of one point: n, l, v, r, h drawn as arrows, every dot product, every term.

At a chosen point ``p`` of a sphere (``--theta``/``--phi``, degrees), for the
point light: the unit normal ``n``, ``l`` towards the light, ``v`` towards the
eye, the reflection ``r = 2 (n.l) n - l`` and the halfway vector
``h = normalize(v + l)`` (docs/model.md, "Notation"). The dot products of each light
are written on the figure and printed; the bar chart shows each term of the
sum, per light, computed with :func:`vislight.shade_terms`.

Run ``python examples/model/point_vectors.py`` (writes ``point_vectors.png`` here);
``--output``, ``--size WxH`` (the 3D panel), ``--backend``, ``--show``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

import numpy as np
import pyvista as pv
from matplotlib.figure import Figure

import vislight as vl
from vislight.apps import teach

# %%
# One point of a sphere, its viewer and two lights. ``teach.point_vectors`` gives
# n, l, v, r and h there, and every dot product of the model.

EYE = np.array([0.8, -4.6, 2.0])
MATERIAL = vl.Material(
    ambient=0.2, diffuse=0.7, specular=0.5, shininess=24, color=(0.55, 0.7, 0.95)
)
LIGHTS = [
    vl.AmbientLight(0.15),
    vl.PointLight(
        (2.4, -2.2, 2.6),
        color=(1.0, 0.92, 0.8),
        intensity=1.0,
        ambient=(0.05, 0.05, 0.05),
        attenuation=(1.0, 0.05, 0.02),
    ),
    vl.DistantLight((1.0, 0.4, -0.5), color=(0.6, 0.7, 1.0), intensity=0.4),
]


TITLE = "The vectors of one point: n, l, v, r, h drawn as arrows, every dot product, every term."


def surface_point(theta: float, phi: float) -> tuple[np.ndarray, np.ndarray]:
    """Point and outward normal of the unit sphere at azimuth theta, polar angle phi."""
    t, f = np.radians(theta), np.radians(phi)
    n = np.array([np.sin(f) * np.cos(t), np.sin(f) * np.sin(t), np.cos(f)])
    return n.copy(), n


# %%
# The 3D panel draws the vectors as arrows; ``teach.term_bars`` shows each term of the
# formula at that point, per light.


def main(argv: Sequence[str] | None = None) -> int:
    parser = teach.example_parser(TITLE, "point_vectors.png", default_size="460x420", backend=None)
    parser.add_argument("--theta", type=float, default=-70.0, help="azimuth of p (deg)")
    parser.add_argument("--phi", type=float, default=64.0, help="polar angle of p (deg)")
    args = teach.parse_args(parser, argv)
    p, n = surface_point(args.theta, args.phi)
    point_light = LIGHTS[1]
    vecs = [teach.point_vectors(p, n, EYE, light) for light in LIGHTS[1:]]
    first = vecs[0]

    # The figure looks at p from the side (perpendicular to the plane of n and
    # l, where r lies too), so that v, which points at the eye, is not seen end-on. The sphere's
    # colours are those the eye at EYE sees: vislight.shade at the vertices.
    side = np.cross(first.n, first.l)
    side = side / np.linalg.norm(side) if np.linalg.norm(side) > 1e-9 else np.array([1.0, 0, 0])
    if side @ n < 0:
        side = -side
    look = side + 0.55 * n
    focal = p + 0.55 * n
    camera = [tuple(focal + 5.4 * look / np.linalg.norm(look)), tuple(focal), (0.0, 0.0, 1.0)]

    def setup(pl):
        teach.add_vectors(pl, p, first.vectors(), scale=0.9, font_size=18)
        pl.add_mesh(pv.Sphere(radius=0.035, center=p), color=(0.1, 0.1, 0.1), lighting=False)
        for target, name, colour in (
            (point_light.position, "to the light q", "l"),
            (EYE, "to the eye", "v"),
        ):
            end = p + 1.6 * teach.point_vectors(p, n, target, point_light).v
            pl.add_mesh(
                pv.Line(p, end), color=teach.VECTOR_COLORS[colour], line_width=1.5, lighting=False
            )
            pl.add_point_labels(
                np.array([end]),
                [name],
                font_size=12,
                text_color=teach.VECTOR_COLORS[colour],
                shape=None,
                show_points=False,
                always_visible=True,
            )
        teach.add_formula(pl, "r = 2(n.l)n - l\nh = normalize(v + l)", font_size=10)

    sphere = pv.Sphere(radius=1.0, theta_resolution=160, phi_resolution=120)
    lighting = vl.Lighting(LIGHTS, model="phong", interpolation="gouraud")
    image = teach.render_panel(
        sphere,
        lighting,
        backend="reference",
        material=MATERIAL,
        size=args.size,
        camera=camera,
        multi_samples=args.msaa,
        setup=setup,
        background=(1.0, 1.0, 1.0),
        eye=EYE,
    )

    # Layout: the render on the left; the dot products and the bars on the right.
    w, h = args.size
    right_w = max(470, int(0.95 * w))
    fig_w, fig_h = w + right_w, max(h, 400) + 60
    fig = Figure(figsize=(fig_w / 100, fig_h / 100), dpi=100)
    ax_img = fig.add_axes((0, (fig_h - 40 - h) / 2 / fig_h + 20 / fig_h, w / fig_w, h / fig_h))
    ax_img.imshow(image)
    ax_img.set_axis_off()
    fig.text(
        0.5,
        1 - 8 / fig_h,
        "The vectors of one point, and the terms they make",
        ha="center",
        va="top",
        fontsize=13,
        weight="bold",
    )
    lines = [f"p = ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}),  eye = {tuple(EYE.tolist())}"]
    for i, pv_ in enumerate(vecs, start=1):
        light = pv_.light
        s_val = pv_.specular_factor(MATERIAL.shininess, "phong")
        items = [f"{k} = {v:.3f}" for k, v in pv_.dots().items()]
        items.append(f"S = max(r.v, 0)^{MATERIAL.shininess:g} = {s_val:.3f}")
        lines.append(f"{light.kind} light #{i}:")
        lines += ["    " + "   ".join(items[j : j + 3]) for j in range(0, len(items), 3)]
    x0 = (w + 10) / fig_w
    fig.text(
        x0,
        1 - 40 / fig_h,
        "\n".join(lines),
        ha="left",
        va="top",
        fontsize=8.2,
        family="monospace",
        linespacing=1.45,
    )
    ax_bar = fig.add_axes(
        (x0 + 50 / fig_w, 60 / fig_h, (right_w - 80) / fig_w, (fig_h - 250) / fig_h)
    )
    teach.term_bars(p, n, EYE, LIGHTS, MATERIAL, model="phong", ax=ax_bar)
    ax_bar.set_title("each term of the sum I at p, per light", fontsize=9.5)
    fig.text(
        0.5,
        4 / fig_h,
        "sphere: vislight.shade at the vertices for the eye at "
        f"{tuple(EYE.tolist())}, seen from the side; bars: vislight.shade_terms (linear)",
        ha="center",
        va="bottom",
        fontsize=8,
        color="0.35",
    )

    print("\n".join(lines))
    for name, vec in first.vectors().items():
        print(f"{name} = ({vec[0]: .4f}, {vec[1]: .4f}, {vec[2]: .4f})")
    terms = ax_bar.vislight_terms
    for light, a, d, s in zip(
        terms.lights, terms.ambient, terms.diffuse, terms.specular, strict=True
    ):
        print(
            f"{light.kind}: ambient {a[0].round(4)}, diffuse {d[0].round(4)}, "
            f"specular {s[0].round(4)}"
        )
    print(
        f"global ambient {terms.global_ambient[0].round(4)}; total I {terms.total()[0].round(4)}"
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
