"""The fourth renderer: the numpy reference evaluated on a mesh and drawn unlit.

Backend ``"reference"`` of :mod:`vislight.renderers.registry`: :func:`colored_mesh` shades a mesh
with :func:`vislight.shade` at its vertices (Gouraud) or face centres (flat) and returns
it carrying the colours, for VTK to draw without lighting. Per-pixel Phong is not
available this way (it needs ``"shader"`` or ``"raytrace"``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from vislight.core.geometry import face_normals
from vislight.core.materials import Material
from vislight.kernel.model import shade

__all__ = ["colored_mesh"]


def _vertex_normals(mesh: Any) -> NDArray[np.float64]:
    normals = mesh.point_data.get("Normals")
    if normals is None:
        normals = mesh.compute_normals(
            point_normals=True, cell_normals=False, split_vertices=False, auto_orient_normals=False
        ).point_data["Normals"]
    return np.asarray(normals, dtype=np.float64)


def colored_mesh(
    mesh: Any, material: Material, lighting: Any, eye: NDArray, view_dir: NDArray | None
) -> tuple[Any, str]:
    """The mesh carrying the reference's colours (``shade``) as RGB scalars.

    ``"gouraud"``: the colours at the vertices, interpolated across each face by VTK
    (exact Gouraud shading of the reference where no vertex colour exceeds 1, since the
    colours are clamped to [0, 1] before interpolation); ``"flat"``: at the face centres,
    one colour per face. ``eye`` is the viewer the colours are for, ``view_dir`` the view
    direction of a parallel projection (``None``: perspective). Returns the mesh and the
    name of its colour array, to draw unlit (``add_mesh(mesh, scalars=name, rgb=True,
    lighting=False)``).

    Examples
    --------
    >>> import numpy as np
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> from vislight.renderers.reference import colored_mesh
    >>> lighting = vl.Lighting([vl.PointLight((0, 0, 5))], interpolation="flat")
    >>> mesh, name = colored_mesh(pv.Plane(), vl.Material(), lighting, np.array([0, 0, 5.0]), None)
    >>> mesh.cell_data[name].shape[1]
    3
    """
    import pyvista as pv

    surf = mesh.extract_surface(algorithm=None) if not hasattr(mesh, "faces") else mesh
    surf = surf.triangulate()
    kw = dict(
        model=lighting.model,
        blinn_scale=lighting.blinn_scale,
        two_sided=lighting.two_sided,
        view_direction=view_dir,
    )
    if lighting.interpolation == "phong":
        raise ValueError(
            "backend 'reference' draws interpolation 'flat' (docs/model.md evaluated at each face "
            "centre) or 'gouraud' (at each vertex, colours interpolated); per-pixel 'phong' "
            "needs backend 'shader' or 'raytrace', got interpolation 'phong'"
        )
    out = surf.copy()
    if lighting.interpolation == "gouraud" and lighting.two_sided:
        # Two-sided Gouraud: a back *face* uses its vertices' flipped normals, a front
        # face the normals as they are (docs/model.md's rule is per face; flipping per vertex
        # by n.v would light silhouette vertices of front faces from behind). So each
        # triangle gets its own three vertices, coloured for its own orientation.
        tris = surf.regular_faces
        normals = _vertex_normals(surf)
        corners = surf.points[tris].reshape(-1, 3)
        n_corner = normals[tris].reshape(-1, 3)
        fn = face_normals(surf.points, tris)
        p1 = surf.points[tris[:, 0]]
        to_eye = -view_dir[None, :] if view_dir is not None else eye[None, :] - p1
        back = np.repeat(np.einsum("ij,ij->i", fn, to_eye) < 0, 3)
        kw["two_sided"] = False
        rgb = shade(corners, np.where(back[:, None], -n_corner, n_corner), eye,
                    lighting.lights, material, **kw)  # fmt: skip
        faces = np.c_[np.full(len(tris), 3), np.arange(3 * len(tris)).reshape(-1, 3)]
        out = pv.PolyData(corners, faces.ravel())
        out.point_data["vislight_rgb"] = np.clip(rgb, 0.0, 1.0)
    elif lighting.interpolation == "gouraud":
        normals = _vertex_normals(surf)
        rgb = shade(surf.points, normals, eye, lighting.lights, material, **kw)
        out.point_data["vislight_rgb"] = np.clip(rgb, 0.0, 1.0)
    else:
        tris = surf.regular_faces
        centres = surf.points[tris].mean(axis=1)
        normals = face_normals(surf.points, tris)
        rgb = shade(centres, normals, eye, lighting.lights, material, **kw)
        out.cell_data["vislight_rgb"] = np.clip(rgb, 0.0, 1.0)
    return out, "vislight_rgb"
