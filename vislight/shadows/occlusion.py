"""Ambient occlusion as data: how much of the sky each point sees (docs/model.md,
"Ambient occlusion").

With ``AmbientLight(occlusion=True)`` the light's term at ``p`` is ``R_a L_a A(p)``,

    A(p) = (1/pi) * integral over the hemisphere of n of V(p, w, d) (n . w) dw,

``V = 1`` where the ray from ``p`` towards ``w`` meets nothing within the light's
``occlusion_distance`` ``d``. ``A`` is estimated with the light's ``samples``
directions of equal cosine-weighted measure
(:func:`vislight.kernel.hemisphere.hemisphere_samples`), each ray from the shadow
rays' offset origin, traced with Embree from compiled kernels
(:mod:`vislight.shadows._occlusion_kernels`):

- :func:`ambient_occlusion`: ``A`` at given points and normals of a plotter's scene;
- :func:`pixel_occlusion`: ``A`` at the surface under every pixel of a view (the
  shader backend's per-pixel variant), or computed once per geometry and interpolated
  per pixel (the view-independent variant): per vertex (:func:`vertex_occlusion`) and
  per texel of planar meshes (:func:`plane_occlusion`).

Examples
--------
>>> import pyvista as pv
>>> import vislight as vl
>>> pl = pv.Plotter(off_screen=True)
>>> _ = pl.add_mesh(pv.Plane(i_size=40, j_size=40))
>>> _ = pl.add_mesh(pv.Sphere(radius=1.0, center=(0, 0, 2), theta_resolution=64,
...                           phi_resolution=64))
>>> a = vl.ambient_occlusion([[0, 0, 0], [15, 0, 0]], [[0, 0, 1], [0, 0, 1]], pl,
...                          samples=256)
>>> round(float(a[0]), 2), round(float(a[1]), 2)  # the closed form: 1 - 1*2/8, 0.9994
(0.75, 1.0)
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vislight.core.lights import AmbientLight
from vislight.core.validate import as_finite
from vislight.kernel.hemisphere import hemisphere_samples

__all__ = [
    "VARIANTS",
    "PLANE_TEXELS",
    "VERTEX_PIXELS",
    "ambient_occlusion",
    "occlusion_at_points",
    "pixel_occlusion",
    "plane_occlusion",
    "sphere_on_plane",
    "vertex_occlusion",
]

#: The shader backend's two ways of computing ``A``: ``"pixel"`` (rays from the surface
#: under every pixel, every frame) and ``"cached"`` (view-independent: computed once per
#: geometry and interpolated per pixel while only the camera moves; per vertex on meshes
#: fine enough for it, per texel of a grid in the plane on planar meshes, per pixel on
#: the rest).
VARIANTS = ("pixel", "cached")
#: ``"cached"`` draws a mesh per vertex where it has at least one vertex per this many
#: pixels of its screen box (a 4 x 4 pixel cell).
VERTEX_PIXELS = 16.0
#: Texels along the longer side of a planar mesh's grid (``"cached"``).
PLANE_TEXELS = 512


def _check(distance: Any, samples: Any) -> tuple[float, int]:
    light = AmbientLight(occlusion=True, occlusion_distance=distance, samples=samples)
    return light.occlusion_distance, light.samples


def sphere_on_plane(points: ArrayLike, center: ArrayLike, radius: float) -> NDArray[np.float64]:
    """The closed form ``A = 1 - r^2 h / |c - p|^3`` at points of the plane ``z = 0``
    under a sphere of radius ``r`` whose centre ``c`` is at height ``h`` (the whole
    sphere above each point's horizon, ``d`` infinite; docs/model.md, "Ambient
    occlusion").

    Examples
    --------
    >>> sphere_on_plane([[0.0, 0.0, 0.0]], (0.0, 0.0, 2.0), 1.0).tolist()
    [0.75]
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    c = np.asarray(center, dtype=np.float64)
    dist = np.linalg.norm(c - p, axis=1)
    return 1.0 - radius**2 * (c[2] - p[:, 2]) / dist**3


def ambient_occlusion(
    points: ArrayLike,
    normals: ArrayLike,
    plotter: Any,
    *,
    distance: float = math.inf,
    samples: int = 16,
) -> NDArray[np.float64]:
    """``A`` (``(N,)``, in [0, 1]) at world ``points`` with unit ``normals`` of
    ``plotter``'s scene (every visible triangle mesh of its active renderer occludes).

    docs/model.md, "Ambient occlusion": ``samples`` directions of equal
    cosine-weighted measure around each normal, rays from ``eps`` off the point
    (the offset of "Self-intersection") reaching ``distance``. Deterministic. A zero
    normal gives 1. ``plotter`` may also be a :class:`vislight.shadows.visibility.Occluders`.

    Examples
    --------
    >>> import pyvista as pv
    >>> pl = pv.Plotter(off_screen=True)
    >>> _ = pl.add_mesh(pv.Plane(i_size=4, j_size=4))
    >>> ambient_occlusion([[0, 0, 0]], [[0, 0, 1]], pl).tolist()  # an open plane
    [1.0]
    """
    from vislight.shadows.visibility import Occluders

    dist, n_s = _check(distance, samples)
    p = as_finite(points, "points", shape=(None, 3)).reshape(-1, 3)
    n = as_finite(normals, "normals", shape=(None, 3)).reshape(-1, 3)
    if n.shape != p.shape:
        raise ValueError(f"normals must match points {p.shape}, got {n.shape}")
    occ = plotter if isinstance(plotter, Occluders) else Occluders.from_plotter(plotter)
    return occlusion_at_points(occ.geometry, p, n, n, p, dist, n_s)


def occlusion_at_points(
    geometry: Any,
    points: NDArray,
    normals: NDArray,
    face_normals: NDArray,
    origins: NDArray,
    distance: float,
    samples: int,
) -> NDArray[np.float64]:
    """``A`` at ``points`` (``(N,)``) of an Embree geometry
    (:class:`vislight.rays.embree.Geometry`): hemispheres around the unit shading
    ``normals``, rays from ``origins`` (the shadow rays' starts) offset off the
    ``face_normals``; the ray tracer's call (docs/model.md, "Ambient occlusion").

    Every ray is queried where the geometry holds more than triangle meshes (spheres,
    tubes: the box culling knows only meshes).
    """
    from vislight.rays import rtc
    from vislight.shadows import _occlusion_kernels as kern
    from vislight.shadows.visibility import _boxes

    n_pts = points.shape[0]
    out = np.ones(n_pts)
    if not n_pts:
        return out
    only_meshes = all(k == "mesh" for k in getattr(geometry, "kinds", ("mesh",)))
    if only_meshes:
        boxes, _ = _boxes(geometry)
    else:
        boxes = np.array([[[-np.inf] * 3, [np.inf] * 3]])
    f64 = np.float64
    kern.point_occlusion(
        geometry.scene.handle, rtc.query_arguments(False),
        np.ascontiguousarray(normals, f64), np.ascontiguousarray(face_normals, f64),
        np.ascontiguousarray(origins, f64), hemisphere_samples(int(samples)), float(distance),
        np.asarray(geometry.center, dtype=f64), float(geometry.eps), boxes,
        np.full(n_pts, -1, np.int64), out,
    )  # fmt: skip
    return out


def vertex_occlusion(occluders: Any, distance: float, samples: int) -> NDArray[np.float64]:
    """``A`` at every vertex of the occluders' geometry (``(points,)``), with its vertex
    normal; cached on the geometry per ``(distance, samples)``: computed once while
    only the camera moves (the view-independent variant).

    A vertex of a planar mesh, or of a convex body on its outer side, does not query its
    own mesh.
    """
    from vislight.rays import rtc
    from vislight.shadows import _occlusion_kernels as kern
    from vislight.shadows.visibility import _boxes, _convex

    geo = occluders.geometry
    cache = geo.__dict__.setdefault("_vislight_vertex_occlusion", {})
    key = (float(distance), int(samples))
    if key in cache:
        return cache[key]
    boxes, planar = _boxes(geo)
    convex, centroid = _convex(geo)
    n_p = geo.points.shape[0]
    mesh_of_point = np.repeat(np.arange(len(geo.point_offsets) - 1), np.diff(geo.point_offsets))
    free = np.zeros(len(geo.point_offsets) - 1, dtype=bool)
    free[: planar.shape[0]] = planar[: free.shape[0]]
    nrm = np.ascontiguousarray(geo.vnormals, dtype=np.float64)
    outward = np.einsum("ij,ij->i", geo.points - centroid[mesh_of_point], nrm) > 0
    skip = free[mesh_of_point] | (convex[mesh_of_point] & outward)
    home = np.where(skip, mesh_of_point, -1).astype(np.int64)
    if boxes.shape[0] != free.shape[0]:  # one box around everything: nothing to skip
        home[:] = -1
    out = np.ones(n_p)
    kern.point_occlusion(
        geo.scene.handle, rtc.query_arguments(False), nrm, nrm,
        np.ascontiguousarray(geo.points, dtype=np.float64), hemisphere_samples(int(samples)),
        float(distance), np.asarray(geo.center, dtype=np.float64), float(geo.eps), boxes, home,
        out,
    )  # fmt: skip
    cache[key] = out
    return out


def plane_occlusion(
    occluders: Any, mesh: int, distance: float, samples: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``A`` on a grid of texels in the plane of planar mesh ``mesh`` (the side of its
    face normal), once per geometry and ``(distance, samples)``; the grid's values and
    its parameters ``(offset 0, ns, nt, s0, t0, spacing, e1, e2, normal)`` (15 floats)
    for :func:`vislight.shadows._occlusion_kernels.frame_occlusion`.

    :data:`PLANE_TEXELS` texels along the longer side of the mesh's extent in its plane;
    the nodes are the sample points (bilinear between them).
    """
    from vislight.kernel.hemisphere import hemisphere_frame

    geo = occluders.geometry
    cache = geo.__dict__.setdefault("_vislight_plane_occlusion", {})
    key = (int(mesh), float(distance), int(samples))
    if key in cache:
        return cache[key]
    off = geo.point_offsets
    toff = geo.tri_offsets
    pts = geo.points[off[mesh] : off[mesh + 1]]
    fn = geo.fnormals[toff[mesh] : toff[mesh + 1]]
    good = np.flatnonzero(np.einsum("ij,ij->i", fn, fn) > 0.5)
    n = fn[good[0]] / np.linalg.norm(fn[good[0]])
    e1, e2 = (x[0] for x in hemisphere_frame(n[None, :]))
    s_, t_ = pts @ e1, pts @ e2
    s0, t0 = float(s_.min()), float(t_.min())
    spacing = max(float(np.ptp(s_)), float(np.ptp(t_)), 1e-12) / PLANE_TEXELS
    ns = int(np.ceil(np.ptp(s_) / spacing)) + 1
    nt = int(np.ceil(np.ptp(t_) / spacing)) + 1
    ns, nt = max(ns, 2), max(nt, 2)
    height = float(pts[0] @ n)
    si, ti = np.meshgrid(s0 + spacing * np.arange(ns), t0 + spacing * np.arange(nt))
    world = si.reshape(-1, 1) * e1 + ti.reshape(-1, 1) * e2 + height * n
    normals = np.broadcast_to(n, world.shape)
    from vislight.rays import rtc
    from vislight.shadows import _occlusion_kernels as kern
    from vislight.shadows.visibility import _boxes

    boxes, planar = _boxes(geo)
    own = mesh if boxes.shape[0] == len(geo.meshes) and planar[mesh] else -1
    values = np.ones(world.shape[0])
    kern.point_occlusion(
        geo.scene.handle, rtc.query_arguments(False), np.ascontiguousarray(normals),
        np.ascontiguousarray(normals), np.ascontiguousarray(world),
        hemisphere_samples(int(samples)), float(distance), np.asarray(geo.center, np.float64),
        float(geo.eps), boxes, np.full(world.shape[0], own, np.int64), values,
    )  # fmt: skip
    params = np.array([0.0, ns, nt, s0, t0, spacing, *e1, *e2, *n])
    cache[key] = (values, params)
    return values, params


def pixel_occlusion(
    occluders: Any,
    renderer: Any,
    light: AmbientLight,
    *,
    two_sided: bool = True,
    size: tuple[int, int] | None = None,
    variant: str = "cached",
    texels: NDArray | None = None,
    blocks: int = 1,
    channel: int = 0,
) -> NDArray[np.float64] | None:
    """``A`` of an occluding ambient ``light`` at the surface under every pixel of
    ``renderer``'s current view: ``(H, W)``, row 0 at the bottom, 1 on the background.

    The surface under each pixel is found as the shader's shadow pass finds it
    (:func:`vislight.shadows.visibility.pixel_visibility`: the rasteriser's triangle, or
    Embree's first hit on meshes of many triangles per pixel), with its shading normal
    (flipped on back faces when ``two_sided``) and the shadow rays' origin.
    ``variant="cached"`` (view-independent) takes ``A`` on smooth meshes with at least one
    vertex per :data:`VERTEX_PIXELS` pixels of their screen box from :func:`vertex_occlusion`,
    on the other planar meshes from :func:`plane_occlusion` (both once per geometry),
    interpolated at the pixel; the rest get per-pixel rays.

    ``texels`` (a renderer's call): the flat bytes of the visibility texture
    ``(H, blocks, W, 4)``; ``rint(255 A)`` is written into channel ``channel`` where a
    surface is drawn and ``None`` returned.
    """
    from vislight.rays import rtc
    from vislight.shadows import _kernels as skern
    from vislight.shadows import _occlusion_kernels as kern
    from vislight.shadows.visibility import (
        RASTER_BANDS,
        _boxes,
        _convex,
        _heavy_meshes,
        _mesh_boxes,
        _raster_subset,
    )

    if variant not in VARIANTS:
        raise ValueError(f"variant must be one of {VARIANTS}, got {variant!r}")
    if not isinstance(light, AmbientLight):
        raise TypeError(f"light must be an AmbientLight, got {light!r}")
    if size is None:
        w, h = (int(v) for v in renderer.GetSize())
    else:
        w, h = (int(v) for v in size)
    cam = renderer.GetActiveCamera()
    aspect = renderer.GetTiledAspectRatio()
    mat = cam.GetCompositeProjectionTransformMatrix(aspect, -1, 1)
    composite = np.array([[mat.GetElement(i, j) for j in range(4)] for i in range(4)])
    inv = np.linalg.inv(composite)
    geo = occluders.geometry
    n_m = len(geo.meshes)
    smooth_mesh = np.array([not getattr(m, "flat", True) for m in geo.meshes], dtype=bool)
    curved = np.array(geo.curved, dtype=bool) & smooth_mesh
    boxes, planar = _boxes(geo)
    free = np.zeros(n_m, dtype=bool)
    if boxes.shape[0] == n_m:
        free[: planar.shape[0]] = planar
        convex, centroid = _convex(geo)
    else:  # one box around everything: no mesh is skipped
        convex, centroid = np.zeros(n_m, dtype=bool), np.zeros((n_m, 3))
    heavy, ray_boxes, cull = _heavy_meshes(geo, composite, w, h)
    use = ~heavy
    if heavy.all():
        raster = np.zeros(0, np.int64)
        ray_boxes = np.zeros((0, 4), np.int64)
    else:
        sub_pts, sub_tris, ids, tri_mesh = _raster_subset(geo, use)
        raster = skern.rasterize(composite, w, h, sub_pts, sub_tris, RASTER_BANDS, ids,
                                 np.zeros(0), tri_mesh, cull)  # fmt: skip
    mode = np.zeros(n_m, dtype=np.int64)
    v_a = np.zeros(0)
    grids = [np.zeros(0)]
    tparam = np.zeros((n_m, 15))
    if variant == "cached":
        counts = np.diff(geo.point_offsets)
        for m, (lo, hi) in enumerate(_mesh_boxes(geo)):
            corners = [[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                       for z in (lo[2], hi[2])]  # fmt: skip
            q = np.array(corners) @ composite.T
            if (q[:, 3] <= 0).any():
                area = float(w * h)
            else:
                x = np.clip((q[:, 0] / q[:, 3] + 1) * 0.5 * w, 0, w)
                y = np.clip((q[:, 1] / q[:, 3] + 1) * 0.5 * h, 0, h)
                area = max(float(np.ptp(x) * np.ptp(y)), 1.0)
            if smooth_mesh[m] and counts[m] * VERTEX_PIXELS >= area:
                mode[m] = 1  # smooth: the vertex normals are the shading normals
            elif m < free.shape[0] and free[m]:
                mode[m] = 2
                values, params = plane_occlusion(
                    occluders, m, light.occlusion_distance, light.samples
                )
                tparam[m] = params
                tparam[m, 0] = sum(g.shape[0] for g in grids)
                grids.append(values)
        if (mode == 1).any():
            v_a = vertex_occlusion(occluders, light.occlusion_distance, light.samples)
    if texels is None:
        out = np.ones(w * h)
        tex = np.zeros(0, np.uint8)
    else:
        out = np.zeros(0)
        tex = texels.reshape(-1)
    kern.frame_occlusion(
        geo.scene.handle, rtc.query_arguments(True), inv, w, h,
        np.asarray(geo.center, dtype=np.float64), geo.geom_base, geo.tris, geo.points,
        geo.vnormals, geo.fnormals, geo.mesh_of_tri, smooth_mesh, curved,
        np.asarray(cam.GetPosition(), dtype=np.float64), bool(cam.GetParallelProjection()),
        bool(two_sided), raster, ray_boxes, hemisphere_samples(light.samples),
        float(light.occlusion_distance), float(geo.eps), boxes, free, convex, centroid, v_a,
        mode, np.concatenate(grids), tparam, tex, int(blocks), int(channel), out,
    )  # fmt: skip
    return None if texels is not None else out.reshape(h, w)
