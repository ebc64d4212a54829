#!/usr/bin/env python
"""The normal matrix
=================

Normals under a non-uniform scale: M n (wrong) against (M^-1)^T n (right).

A unit sphere is stretched by ``M = diag(2, 0.6, 1)`` into an ellipsoid. Its
points transform by ``M``; its normals must transform by the normal matrix
``N = (M^-1)^T`` (docs/model.md, "Normals under a model-view matrix", computed
robustly by :func:`vislight.normal_matrix`).
Transforming them by ``M`` itself tilts them towards the stretched axis, so
they are no longer perpendicular to the surface and the shading lies about
the shape. Both ellipsoids carry their normals as point data and are lit the
same way; arrows show the normals along the equator and one meridian. The
third panel colours the angle between ``M n`` and the true normal.

Run ``python examples/model/normal_matrix.py`` (writes ``normal_matrix.png`` here);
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
# A unit sphere stretched by ``M``. Points move by ``M``; normals must move by the
# normal matrix ``(M^-1)^T``, or they stop being perpendicular to the surface.

M = np.diag([2.0, 0.6, 1.0])
CAMERA = [(3.2, -5.6, 3.8), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)]


TITLE = "Normals under a non-uniform scale: M n (wrong) against (M^-1)^T n (right)."


def ellipsoid(normals: str) -> pv.PolyData:
    """The stretched sphere with normals ``"wrong"`` (M n) or ``"right"`` (N n)."""
    sphere = pv.Sphere(radius=1.0, theta_resolution=72, phi_resolution=48)
    n = np.asarray(sphere.point_data["Normals"], dtype=float)
    out = sphere.copy()
    out.points = sphere.points @ M.T
    if normals == "wrong":
        moved = n @ M.T
        moved /= np.linalg.norm(moved, axis=1, keepdims=True)
    else:
        N = vl.normal_matrix(M)  # (M^-1)^T up to a positive scale: sign(det M) cofactor(M)
        moved = n @ N.T
        moved /= np.linalg.norm(moved, axis=1, keepdims=True)
    out.point_data["Normals"] = moved
    out.point_data.active_normals_name = "Normals"
    return out


def arrow_points(mesh: pv.PolyData) -> np.ndarray:
    """Indices of points on the ring nearest the equator and on the x = 0 meridian, thinned."""
    p = mesh.points
    z_ring = np.min(p[p[:, 2] > 0, 2])
    eq = np.flatnonzero(np.abs(p[:, 2] - z_ring) < 1e-6)
    eq = eq[np.argsort(np.arctan2(p[eq, 1], p[eq, 0]))][::4]
    mer = np.flatnonzero((np.abs(p[:, 0]) < 1e-6) & (p[:, 1] < 0))
    return np.unique(np.r_[eq, mer[::3]])


def normal_arrows(mesh: pv.PolyData, colour) -> callable:
    def setup(pl):
        idx = arrow_points(mesh)
        pts = pv.PolyData(mesh.points[idx])
        pts["n"] = np.asarray(mesh.point_data["Normals"])[idx]
        glyphs = pts.glyph(orient="n", scale=False, factor=0.45)
        pl.add_mesh(glyphs, color=colour, lighting=False)

    return setup


def angle_error_deg(wrong: pv.PolyData, right: pv.PolyData) -> np.ndarray:
    cos = np.sum(wrong.point_data["Normals"] * right.point_data["Normals"], axis=1)
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


# %%
# Left: normals moved by ``M`` (wrong); right: by ``vl.normal_matrix(M)`` (right), with the
# angle error of each normal.


def main(argv: Sequence[str] | None = None) -> int:
    parser = teach.example_parser(TITLE, "normal_matrix.png")
    args = teach.parse_args(parser, argv)
    backend = teach.resolve_backend(args.backend)
    wrong, right = ellipsoid("wrong"), ellipsoid("right")
    material = vl.Material(
        ambient=0.15, diffuse=0.75, specular=0.5, shininess=30, color=(0.9, 0.6, 0.3)
    )
    interpolation = "gouraud" if backend == "reference" else "phong"
    lighting = vl.Lighting(
        [
            vl.AmbientLight(0.2),
            vl.DistantLight((0.6, 0.5, -0.7)),
            vl.PointLight((-3.0, -3.0, 3.0), intensity=0.5),
        ],
        interpolation=interpolation,
        two_sided=False,
    )
    common = dict(
        size=args.size, camera=CAMERA, multi_samples=args.msaa, background=(1.0, 1.0, 1.0)
    )
    images = [
        teach.render_panel(
            wrong,
            lighting,
            backend=backend,
            material=material,
            setup=normal_arrows(wrong, (0.85, 0.1, 0.1)),
            **common,
        ),
        teach.render_panel(
            right,
            lighting,
            backend=backend,
            material=material,
            setup=normal_arrows(right, (0.1, 0.45, 0.1)),
            **common,
        ),
    ]
    err = angle_error_deg(wrong, right)
    shown = right.copy()
    shown["angle between M n and the true normal (deg)"] = err

    def error_map(pl):
        pl.add_mesh(
            shown,
            scalars="angle between M n and the true normal (deg)",
            cmap="magma",
            lighting=False,
            clim=(0, float(err.max())),
            scalar_bar_args=dict(
                title="angle (deg)",
                color=(0.1, 0.1, 0.1),
                vertical=True,
                position_x=0.82,
                position_y=0.1,
                height=0.8,
                width=0.08,
                title_font_size=12,
                label_font_size=11,
                fmt="%.0f",
            ),
        )

    images.append(teach.snapshot(error_map, **common))
    fig = teach.panel_figure(
        images,
        ["wrong: normals M n", "right: normals (M⁻¹)ᵀ n", "error of M n"],
        formulas=[
            "not perpendicular to the surface",
            "N = (M⁻¹)ᵀ = sign(det M) cof(M)",
            f"angle(M n, N n): max {err.max():.1f}°, mean {err.mean():.1f}°",
        ],
        title="The normal matrix: M = diag(2, 0.6, 1) applied to a unit sphere",
        footer=f"panels 1-2 rendered with the {teach.backend_label(backend)} from the normals "
        "stored on the mesh; linear RGB",
    )
    print(f"angle between M n and (M^-1)^T n: max {err.max():.2f} deg, mean {err.mean():.2f} deg")
    teach.finish(fig, args)
    return 0


# %%
# Run as a script, the example writes its PNG into the current folder; in this gallery the
# figure above is that PNG.


if __name__ == "__main__":
    # Exit only on failure, so that sphinx-gallery can run the script too.
    if status := teach.run_example(main, None):
        sys.exit(status)
