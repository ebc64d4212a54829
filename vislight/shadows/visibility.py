"""Shadows as data: which lights reach which points (docs/model.md, "Shadows").

The visibility ``V`` of a light at a point is the fraction of the light the point
sees: 1 or 0 for a point light, a spotlight or a distant light, and for a light
with a size (``PointLight(radius=r)``, ``SpotLight(radius=r)``, a sun
``DistantLight(angle=deg)``) the fraction of the solid angle the light subtends
that no surface hides (docs/model.md, "Lights with a size"). It is computed with
Embree shadow rays against every triangle of the scene (:class:`Occluders`):

- :func:`visibility`: ``V`` per world point and light of a plotter's scene;
- :func:`shadow_mask`: ``V`` per pixel and light of the plotter's current view
  (the exact world point under each pixel centre by a primary ray, the
  terminator-corrected origin of docs/model.md "Self-intersection");
- :func:`cone_directions`: the stratified, deterministic light samples that the
  shader backend and the ray tracer share (one definition).

A shadowed point keeps its ambient terms and receives ``1 - s (1 - V)`` of the
light's diffuse and specular terms, ``s`` the light's ``shadow_strength``.

Examples
--------
>>> import numpy as np
>>> import pyvista as pv
>>> import vislight as vl
>>> pl = pv.Plotter(off_screen=True, window_size=(64, 48))
>>> _ = pl.add_mesh(pv.Plane(i_size=4, j_size=4))
>>> _ = pl.add_mesh(pv.Sphere(radius=0.5, center=(0, 0, 1)))
>>> lighting = vl.Lighting([vl.PointLight((0, 0, 5))])
>>> vl.visibility([[0, 0, 0], [1.5, 1.5, 0]], pl, lighting)[:, 0].tolist()
[0.0, 1.0]
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vislight.core.lights import Light
from vislight.kernel.specification import DISTANT, pack_lights

__all__ = [
    "Occluders",
    "PixelShadows",
    "casters",
    "casts_shadows",
    "cone_directions",
    "light_samples",
    "pixel_visibility",
    "sampled_visibility",
    "shadow_mask",
    "visibility",
]

#: The golden angle: successive samples of the Vogel spiral turn by it.
_GOLDEN = np.pi * (3.0 - np.sqrt(5.0))


def casts_shadows(light: Light) -> bool:
    """Whether a light's shadows change a picture: ``shadows=True``, a strength above 0 and a
    non-zero diffuse or specular row.

    Examples
    --------
    >>> import vislight as vl
    >>> casts_shadows(vl.PointLight()), casts_shadows(vl.PointLight(shadows=False))
    (True, False)
    """
    if light.kind == "ambient" or not light.shadows:
        return False
    return light.shadow_strength > 0.0 and bool(light.matrix[1:].any())


def light_samples(light: Light, samples: int | None = None) -> int:
    """How many shadow rays per point a light gets: 1 for a light without a size.

    ``samples`` overrides the light's own ``samples`` (the keyword of a light with
    ``radius`` or ``angle``).

    Examples
    --------
    >>> import vislight as vl
    >>> light_samples(vl.PointLight()), light_samples(vl.PointLight(radius=0.1, samples=9))
    (1, 9)
    """
    if _half_angle(light) is None and not getattr(light, "radius", 0.0):
        return 1
    n = getattr(light, "samples", 16) if samples is None else samples
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise ValueError(f"samples must be an integer >= 1, got {n!r}")
    return int(n)


def _half_angle(light: Light) -> float | None:
    """Half the angular diameter of a sun in radians (``None``: no size)."""
    angle = float(getattr(light, "angle", 0.0) or 0.0)  # a DistantLight's only
    return np.radians(angle) / 2.0 if angle > 0 else None


def cone_directions(axis: NDArray, cos_max: NDArray | float, samples: int) -> NDArray:
    """Stratified directions filling cones: ``(N, samples, 3)`` unit vectors.

    The cone of point ``k`` has unit ``axis[k]`` and half-angle ``acos(cos_max[k])``;
    its solid angle is cut into ``samples`` cells of equal solid angle along a Vogel
    (golden-angle) spiral, and sample ``i`` is the centre of cell ``i``:
    ``cos(theta_i) = 1 - (i + 1/2) (1 - cos_max) / samples``, ``phi_i = i * golden``.
    Deterministic, the same pattern at every point; ``samples = 1`` gives the axis.
    The light sampling of docs/model.md ("Lights with a size"), shared by the shader
    backend and the ray tracer.

    Examples
    --------
    >>> import numpy as np
    >>> d = cone_directions(np.array([[0.0, 0, 1]]), 0.5, 8)
    >>> d.shape, bool((d[0, :, 2] >= 0.5).all())
    ((1, 8, 3), True)
    """
    axis = np.asarray(axis, dtype=np.float64)
    n = axis.shape[0]
    if samples == 1:
        return axis[:, None, :].copy()
    cos_max = np.broadcast_to(np.asarray(cos_max, dtype=np.float64), (n,))
    i = np.arange(samples, dtype=np.float64)
    t = (i + 0.5) / samples  # (S,)
    cos_t = 1.0 - t[None, :] * (1.0 - cos_max[:, None])  # (N, S)
    sin_t = np.sqrt(np.maximum(0.0, 1.0 - cos_t * cos_t))
    phi = i * _GOLDEN
    e1, e2 = _basis(axis)
    cx = sin_t * np.cos(phi)[None, :]
    cy = sin_t * np.sin(phi)[None, :]
    return (
        cx[..., None] * e1[:, None, :]
        + cy[..., None] * e2[:, None, :]
        + cos_t[..., None] * axis[:, None, :]
    )


def _basis(n: NDArray) -> tuple[NDArray, NDArray]:
    """Two unit vectors completing each unit row of ``n`` to an orthonormal frame.

    Duff et al., "Building an Orthonormal Basis, Revisited" (JCGT 2017): no branch,
    no normalisation, continuous except across ``z = 0``'s sign.
    """
    sign = np.where(n[:, 2] >= 0.0, 1.0, -1.0)
    a = -1.0 / (sign + n[:, 2])
    b = n[:, 0] * n[:, 1] * a
    e1 = np.stack([1.0 + sign * n[:, 0] ** 2 * a, sign * b, -sign * n[:, 0]], axis=-1)
    e2 = np.stack([b, sign + n[:, 1] ** 2 * a, -n[:, 1]], axis=-1)
    return e1, e2


class Occluders:
    """The triangles that cast shadows, in one Embree BVH built once.

    Parameters
    ----------
    meshes : sequence of SceneMesh
        World-space triangle meshes (:class:`vislight.plots.scene.SceneMesh`).

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> pl = pv.Plotter(off_screen=True)
    >>> _ = pl.add_mesh(pv.Sphere())
    >>> Occluders(vl.Scene.from_plotter(pl).meshes).n_triangles
    1680
    """

    def __init__(self, meshes: Sequence[Any]) -> None:
        from vislight.rays.embree import Geometry  # the project's Embree adapter

        if not meshes:
            raise ValueError("Occluders need at least one triangle mesh, got none")
        self.geometry = Geometry(list(meshes))

    @classmethod
    def from_plotter(cls, plotter: Any) -> Occluders:
        """Every visible triangle mesh of the plotter's active renderer."""
        occ = cls.from_renderer(plotter.renderer)
        if occ is None:
            raise ValueError("no shadow casters: the plotter shows no triangle mesh")
        return occ

    @classmethod
    def from_renderer(cls, renderer: Any) -> Occluders | None:
        """Every visible triangle mesh of ``renderer`` (``None`` if it shows none).

        Each mesh keeps the normals the GL pipeline shades it with: its point normals,
        or its face normals when it has none or is drawn flat.
        """
        meshes = [m for m in (_caster_mesh(a) for a in casters(renderer)[1]) if m is not None]
        return cls(meshes) if meshes else None

    @property
    def n_triangles(self) -> int:
        """Number of triangles."""
        return int(self.geometry.tris.shape[0])

    # --- Embree, through one small interface ------------------------------------
    def occluded(self, o: NDArray, d: NDArray, tfar: NDArray) -> NDArray[np.bool_]:
        """Whether each segment ``o + t d``, ``0 <= t <= tfar``, meets a triangle.

        ``o`` in world coordinates (float64); 16-ray packets on every core.
        """
        geo = self.geometry
        return geo.occluded(np.asarray(o, dtype=np.float64) - geo.center, d, tfar)

    def nearest(self, o: NDArray, d: NDArray, tfar: NDArray) -> dict[str, NDArray]:
        """Nearest hits along rays: ``primID`` (-1: none), barycentric ``u``, ``v``."""
        geo = self.geometry
        hits = geo.nearest32(np.asarray(o, dtype=np.float64) - geo.center, d, tfar)
        return {"primID": hits.prim, "u": hits.u, "v": hits.v}

    # --- visibility -----------------------------------------------------------
    def visibility(
        self,
        points: NDArray,
        lights: Sequence[Light],
        *,
        face_normals: NDArray | None = None,
        origins: NDArray | None = None,
        active: Sequence[NDArray | None] | None = None,
        samples: int | None = None,
    ) -> NDArray[np.float64]:
        """``V`` ``(N, len(lights))`` of each light at world ``points`` ``(N, 3)``.

        ``face_normals`` (unit, ``(N, 3)``) of the surfaces the points lie on set the
        side the rays leave from (docs/model.md, "Self-intersection": ``eps`` off the
        face, on the side of the light); without them the rays start ``eps`` along
        themselves. ``origins`` are terminator-corrected starts (points lifted off
        smooth meshes); ``active[j]`` a mask of the points that need light ``j``'s
        rays (elsewhere ``V = 1``: a point facing away from a light needs none).
        Lights with ``shadows=False`` (and ambient lights) give 1.
        """
        p = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
        n = p.shape[0]
        out = np.ones((n, len(lights)))
        starts = p if origins is None else np.ascontiguousarray(origins, dtype=np.float64)
        for j, light in enumerate(lights):
            if not casts_shadows(light):
                continue
            mask = None if active is None else active[j]
            idx = np.arange(n) if mask is None else np.flatnonzero(mask)
            if not idx.size:
                continue
            if face_normals is None:
                g = _towards(light, p)  # no surface: the rays leave along themselves
            else:
                g = np.ascontiguousarray(face_normals, dtype=np.float64)
            out[idx, j] = self.light_visibility(
                p, starts, g, idx, light, light_samples(light, samples)
            )
        return out

    def light_visibility(
        self,
        p: NDArray,
        origins: NDArray,
        face_normals: NDArray,
        idx: NDArray,
        light: Light,
        samples: int,
    ) -> NDArray[np.float64]:
        """``V`` of one light at the points ``p[idx]`` (rays from ``origins[idx]``)."""
        return sampled_visibility(self.geometry, p, origins, face_normals, idx, light, samples)


def casters(renderer: Any) -> tuple[tuple, list]:
    """The renderer's shadow-casting actors, and what their geometry depends on.

    Visible actors drawn as surfaces; the token holds per actor its identity and its,
    its mapper's and its input's modification times (the actor's covers its matrix
    and property), so that a changed token means the occluders must be rebuilt.
    """
    token = []
    actors = []
    coll = renderer.GetActors()
    coll.InitTraversal()
    for _ in range(coll.GetNumberOfItems()):
        actor = coll.GetNextActor()
        prop = actor.GetProperty()
        mapper = actor.GetMapper()
        if not actor.GetVisibility() or mapper is None or prop is None:
            continue
        if prop.GetRepresentation() != 2:  # VTK_SURFACE
            continue
        data = mapper.GetInputDataObject(0, 0) if mapper.GetNumberOfInputPorts() else None
        mtime = None if data is None else data.GetMTime()
        token.append((id(actor), actor.GetMTime(), mapper.GetMTime(), mtime))
        actors.append(actor)
    return tuple(token), actors


def _caster_mesh(actor: Any) -> Any:
    """An actor's world-space triangles, with the normals the GL pipeline shades with."""
    from vislight.plots.scene import _extract_actor

    prop = actor.GetProperty()
    mapper = actor.GetMapper()
    data = mapper.GetInputDataObject(0, 0) if mapper.GetNumberOfInputPorts() else None
    no_normals = (
        data is not None and data.IsA("vtkPolyData") and data.GetPointData().GetNormals() is None
    )
    flat = prop.GetInterpolation() == 0 or no_normals  # VTK_FLAT
    parts = _extract_actor(actor, interpolation="flat" if flat else "phong")
    return None if parts is None else parts[0]  # the triangles (points and tubes: not yet)


def sampled_visibility(
    geometry: Any,
    p: NDArray,
    origins: NDArray,
    face_normals: NDArray,
    idx: NDArray,
    light: Light,
    samples: int | None = None,
    home: NDArray | None = None,
) -> NDArray[np.float64]:
    """``V`` of one light at points ``p[idx]``: the fraction of its samples no triangle hides.

    ``geometry`` is the Embree adapter (:class:`vislight.rays.embree.Geometry`);
    rays start from ``origins`` (terminator-corrected points) ``eps`` off the faces
    ``face_normals`` on the light's side. ``samples`` (default: the light's own, 1 for a
    light without a size) directions of :func:`cone_directions` (docs/model.md, "Lights
    with a size"); a sample behind the receiver's own plane is hidden. The shader
    backend's shadows and the ray tracer's both call this.
    """
    from vislight.shadows import _kernels as kern

    n_s = light_samples(light, samples)
    row = pack_lights([light])[0]  # kind, q or l, ...
    distant = bool(row[0] == DISTANT)
    half = _half_angle(light)
    radius = 0.0 if distant else float(getattr(light, "radius", 0.0) or 0.0)
    fr, phi = _spiral(n_s)
    boxes, planar = _boxes(geometry)
    if home is None:
        home = np.full(p.shape[0], -1, dtype=np.int64)
    o, d, t, below, need = kern.light_rays(
        np.asarray(idx, dtype=np.int64), np.ascontiguousarray(p, dtype=np.float64),
        np.ascontiguousarray(face_normals, dtype=np.float64),
        np.ascontiguousarray(origins, dtype=np.float64), row, distant,
        radius, float(np.cos(half)) if half is not None else 1.0, fr, phi,
        np.asarray(geometry.center, dtype=np.float64), float(geometry.eps),
        np.asarray(home, dtype=np.int64), boxes, planar,
    )  # fmt: skip
    traced = np.flatnonzero(need)  # the rays that meet a box that could hide the light
    blocked = below.copy()
    blocked[traced] = geometry.occluded(o[traced], d[traced], t[traced])
    seen = ~blocked.reshape(-1, n_s)
    if n_s == 1:
        return seen[:, 0].astype(np.float64)
    return seen.sum(axis=1) / n_s


def _boxes(geometry: Any) -> tuple[NDArray, NDArray]:
    """Bounding boxes ``(M, 2, 3)`` of the triangle meshes and whether each is planar
    (cached on the geometry: it does not change)."""
    cached = getattr(geometry, "_vislight_boxes", None)
    if cached is not None:
        return cached
    meshes = [m for m in geometry.meshes if hasattr(m, "triangles")][: _MAX_BOXES + 1]
    if len(meshes) > _MAX_BOXES:  # too many to test one by one: one box around them all
        lo, hi = geometry.points.min(0), geometry.points.max(0)
        out = (np.array([[lo, hi]]), np.zeros(1, dtype=bool))
    else:
        # a mesh that casts no shadow: a box at infinity, which no segment meets
        boxes = np.array([
            [m.points.min(0), m.points.max(0)] if _casts(m) else np.full((2, 3), np.inf)
            for m in meshes
        ]).reshape(-1, 2, 3)  # fmt: skip
        planar = np.array([_is_planar(m, geometry.eps) for m in meshes], dtype=bool)
        out = (boxes, planar)
    try:
        geometry._vislight_boxes = out
    except AttributeError:  # pragma: no cover - a geometry with slots
        pass
    return out


def _casts(mesh: Any) -> bool:
    """Whether a scene object hides lights (``vl.set_material(actor, casts_shadows=False)``
    makes one that does not)."""
    return bool(getattr(mesh, "casts_shadows", True))


#: Above this many meshes the culling tests one box around the whole scene.
_MAX_BOXES = 64


def _is_planar(mesh: Any, tol: float) -> bool:
    """All of a mesh's points on one plane (it cannot hide a light from itself)."""
    fn = mesh.face_normals
    ok = np.einsum("ij,ij->i", fn, fn) > 0.5
    if not ok.any():
        return True
    n = fn[np.flatnonzero(ok)[0]]
    return bool(np.ptp(mesh.points @ n) <= tol)


def _spiral(samples: int) -> tuple[NDArray, NDArray]:
    """The fractions ``(i + 1/2) / S`` and azimuths ``i * golden`` of :func:`cone_directions`."""
    i = np.arange(samples, dtype=np.float64)
    return (i + 0.5) / samples, i * _GOLDEN


def _towards(light: Light, p: NDArray) -> NDArray:
    """Unit vectors from the points towards the light (its centre)."""
    row = pack_lights([light])[0]  # q, or l = -w for a distant light
    if row[0] == DISTANT:
        return np.ascontiguousarray(np.broadcast_to(row[1:4], p.shape), dtype=np.float64)
    to = row[1:4] - p
    d = np.sqrt(np.einsum("ij,ij->i", to, to))[:, None]
    return np.divide(to, d, out=np.tile([0.0, 0.0, 1.0], (p.shape[0], 1)), where=d > 0)


class PixelShadows:
    """Visibility of each light at the surface point under every pixel of a view.

    Attributes
    ----------
    visibility : ndarray, shape (H, W, L), float32
        ``V`` per pixel and light, row 0 at the *bottom* (OpenGL's order); 1 where
        no surface is hit.
    covered : ndarray, shape (H, W), bool
        Pixels whose centre ray hits a triangle.
    reached : ndarray, shape (H, W, L), bool
        Points the light reaches on their shaded side: ``d > 0``, inside a spot's cone
        and, unless every point was asked for, facing it (``n.l > 0``).
    texels : ndarray, shape (H, blocks, W, 4), uint8, or None
        A renderer's call (``texels=blocks``): ``rint(255 V)`` as the shader's texture
        (light ``m`` in block ``m // 4``, component ``m % 4``), 255 elsewhere; the
        three arrays above are then ``None``.
    seconds : dict
        Wall time: ``rays`` (the one compiled pass: the point under each pixel, its
        normals and offsets, the shadow rays).
    """

    def __init__(
        self,
        visibility: NDArray | None,
        covered: NDArray | None,
        reached: NDArray | None,
        seconds: dict,
        texels: NDArray | None = None,
    ) -> None:
        self.visibility = visibility
        self.covered = covered
        self.reached = reached
        self.seconds = seconds
        self.texels = texels


def pixel_visibility(
    occluders: Occluders,
    renderer: Any,
    lights: Sequence[Light],
    *,
    two_sided: bool = True,
    size: tuple[int, int] | None = None,
    samples: int | None = None,
    need_facing: bool = True,
    primary: str = "auto",
    texels: int = 0,
) -> PixelShadows:
    """``V`` per pixel of ``renderer``'s current view and per light of ``lights``.

    The point under pixel ``(column j, row i from the bottom)`` of the
    renderer's (tiled) viewport is where the ray through its centre, unprojected
    through the inverse of the camera's composite projection matrix (as the
    rasteriser projects), meets the triangle of ``occluders`` drawn there: the point
    the rasteriser shades. ``primary="raster"`` finds that triangle by rasterising the
    occluders with the camera's matrix (a depth test per pixel centre, as GL does;
    :func:`vislight.shadows._kernels.rasterize`), ``"rays"`` by Embree's first hit of the
    pixel's ray; they differ only where a pixel centre lies on an edge or two surfaces
    are within rounding of each other; ``"auto"`` rasterises the meshes with fewer than
    :data:`RAYS_PER_TRIANGLE` triangles per pixel of their screen box and casts rays
    inside the boxes of the others (docs/shader.md, "Shadows"). Its shading normal
    (interpolated point normal or face normal, flipped on back faces when
    ``two_sided``) decides which lights
    it faces (``n.l > 0``; elsewhere no ray is needed: the diffuse and specular
    terms are 0); smooth meshes start their shadow rays from Hanika's
    terminator-corrected point (docs/model.md, "Self-intersection").
    ``need_facing=False`` casts rays for every covered pixel (Gouraud, whose
    interpolated terms need ``V`` where the pixel's own ``n.l <= 0``).

    ``texels=blocks`` (a renderer's call) computes only what a renderer draws with:
    ``V`` where each light reaches the shaded side, settled tile by tile where the
    lights' maps allow (:func:`vislight.shadows._kernels.frame_visibility`), returned as
    the RGBA8 texture of ``blocks`` blocks of 4 lights (``PixelShadows.texels``,
    ``(H, blocks, W, 4)``; ``visibility``, ``covered`` and ``reached`` are ``None``).
    """
    import time

    from vislight.rays import rtc
    from vislight.shadows import _kernels as kern

    t0 = time.perf_counter()
    if isinstance(texels, bool) or not isinstance(texels, (int, np.integer)) or texels < 0:
        raise ValueError(f"texels must be a whole number of blocks, 0 or more, got {texels!r}")
    texels = int(texels)
    if size is None:
        w, h = (int(v) for v in renderer.GetSize())
    else:
        w, h = size
    cam = renderer.GetActiveCamera()
    aspect = renderer.GetTiledAspectRatio()
    mat = cam.GetCompositeProjectionTransformMatrix(aspect, -1, 1)
    composite = np.array([[mat.GetElement(i, j) for j in range(4)] for i in range(4)])
    inv = np.linalg.inv(composite)
    geo = occluders.geometry
    n_l = len(lights)
    cast = [j for j, light in enumerate(lights) if casts_shadows(light)]
    rays = _light_arrays([lights[j] for j in cast], samples)
    smooth_mesh = np.array([not getattr(m, "flat", True) for m in geo.meshes], dtype=bool)
    curved = np.array(geo.curved, dtype=bool) & smooth_mesh
    boxes, planar = _boxes(geo)
    depths, map_kind, map_frame = _light_maps(geo, [lights[j] for j in cast], rays[-1])
    if map_kind.any():  # only maps use it: from a light's second frame on
        convex, centroid = _convex(geo)
    else:
        convex, centroid = np.zeros(len(geo.meshes), dtype=bool), np.zeros((len(geo.meshes), 3))
    tiles = texels > 0
    zbuf = np.zeros(0)
    ray_boxes = np.zeros((0, 4), np.int64)
    heavy, boxes_px, cull = _heavy_meshes(geo, composite, int(w), int(h))
    if primary == "auto":  # measured: rasterising costs per triangle, rays per pixel
        use = ~heavy
        ray_boxes = boxes_px
    else:
        use = np.ones(len(heavy), dtype=bool)
    if primary == "auto" and heavy.all():
        raster = np.zeros(0, np.int32)
        ray_boxes = np.zeros((0, 4), np.int64)
    elif primary in ("auto", "raster"):
        sub_pts, sub_tris, ids, tri_mesh = _raster_subset(geo, use)
        if geo.tris.shape[0] >= 2**31 - 1:
            raise ValueError(f"{geo.tris.shape[0]} triangles: more than the rasteriser indexes")
        zbuf = np.full(w * h, np.inf) if tiles else zbuf  # the rasteriser's depth buffer
        raster = kern.rasterize(composite, int(w), int(h), sub_pts, sub_tris, RASTER_BANDS,
                                ids, zbuf, tri_mesh, cull)  # fmt: skip
    elif primary == "rays":
        raster = np.zeros(0, np.int32)
    else:
        raise ValueError(f"primary must be 'auto', 'raster' or 'rays', got {primary!r}")
    if tiles:
        tex = np.full(h * texels * w * 4, 255, np.uint8)
        vis = np.zeros((0, max(n_l, 1)), np.float32)
        reached = np.zeros((0, max(n_l, 1)), dtype=bool)
        covered = np.zeros(0, dtype=bool)
    else:
        tex = np.zeros(0, np.uint8)
        vis = np.ones((h * w, n_l), np.float32)
        reached = np.zeros((h * w, n_l), dtype=bool)
        covered = np.empty(h * w, dtype=bool)
    kern.frame_visibility(
        geo.scene.handle, rtc.query_arguments(True), inv, int(w), int(h),
        np.asarray(geo.center, dtype=np.float64), geo.geom_base, geo.tris, geo.points,
        geo.vnormals, geo.fnormals, geo.mesh_of_tri, smooth_mesh, curved,
        np.asarray(cam.GetPosition(), dtype=np.float64), bool(cam.GetParallelProjection()),
        bool(two_sided), pack_lights([lights[j] for j in cast]).reshape(-1, 14),
        np.array(cast, dtype=np.int64), *rays, float(geo.eps), boxes, planar, convex, centroid,
        depths, map_kind, map_frame, bool(need_facing), raster, zbuf, ray_boxes,
        tiles, vis, covered, reached, tex, int(texels),
    )  # fmt: skip
    seconds = {"rays": time.perf_counter() - t0}
    if tiles:
        return PixelShadows(None, None, None, seconds, tex.reshape(h, texels, w, 4))
    return PixelShadows(
        vis.reshape(h, w, n_l), covered.reshape(h, w), reached.reshape(h, w, n_l), seconds
    )


#: Bands of rows rasterised in parallel (each with its own depth buffer).
RASTER_BANDS = 4
#: A mesh is cast for (not rasterised) when it has more triangles than this many times
#: the pixels of its screen box (measured, docs/shader.md "Shadows": rasterising costs
#: about 60 ns per triangle on one core, a first-hit ray about 330 ns per pixel).
RAYS_PER_TRIANGLE = 8.0
#: Light maps kept per geometry (least recently used dropped).
_MAPS_KEPT = 16
#: Hard lights of a frame that get a map (3 MiB each, and as much again for the frame's
#: stack of them): the first ones; the others cast every ray the boxes leave.
_MAPS_PER_FRAME = 8


def _heavy_meshes(geometry: Any, composite: NDArray, w: int, h: int) -> tuple:
    """Which triangle meshes to cast rays for rather than rasterise (more triangles than
    pixels in their screen box, by :data:`RAYS_PER_TRIANGLE`), those boxes
    ``(x0, x1, y0, y1)`` (inclusive pixel bounds, grown by a pixel: the projection of
    each mesh's bounding box, the whole viewport where a corner lies behind the eye),
    and per mesh the winding whose back faces the rasteriser may drop (:func:`_winding`,
    0 for a mesh whose box reaches the near plane: from inside, back faces show)."""
    boxes = _mesh_boxes(geometry)
    counts = np.diff(geometry.tri_offsets)
    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)])
    heavy = np.zeros(len(counts), dtype=bool)
    cull = _winding(geometry).copy()
    out = []
    for m, (lo, hi) in enumerate(boxes):
        if counts[m] == 0:
            continue
        c = np.where(corners == 0, lo, hi)
        q = np.column_stack([c, np.ones(8)]) @ composite.T
        if not ((q[:, 3] > 0) & (q[:, 2] > -q[:, 3])).all():
            cull[m] = 0  # across the near plane: its inner faces may show
        if (q[:, 3] <= 0).any():
            box = (0, w - 1, 0, h - 1)
        else:
            x = (q[:, 0] / q[:, 3] + 1) * 0.5 * w
            y = (q[:, 1] / q[:, 3] + 1) * 0.5 * h
            box = (
                max(0, int(np.floor(x.min())) - 1),
                min(w - 1, int(np.ceil(x.max())) + 1),
                max(0, int(np.floor(y.min())) - 1),
                min(h - 1, int(np.ceil(y.max())) + 1),
            )
        if box[0] > box[1] or box[2] > box[3]:
            continue  # off screen: drawn nowhere (either way)
        area = (box[1] - box[0] + 1) * (box[3] - box[2] + 1)
        if counts[m] > RAYS_PER_TRIANGLE * area:
            heavy[m] = True
            out.append(box)
    return heavy, np.array(out, dtype=np.int64).reshape(-1, 4), cull


def _mesh_boxes(geometry: Any) -> NDArray:
    """Bounding boxes ``(M, 2, 3)`` of every triangle mesh (cached on the geometry)."""
    cached = geometry.__dict__.get("_vislight_mesh_boxes")
    if cached is None:
        off = geometry.point_offsets
        cached = np.array([
            [geometry.points[off[m]:off[m + 1]].min(0), geometry.points[off[m]:off[m + 1]].max(0)]
            if off[m + 1] > off[m] else [np.zeros(3), np.zeros(3)]
            for m in range(len(off) - 1)
        ]).reshape(-1, 2, 3)  # fmt: skip
        geometry._vislight_mesh_boxes = cached
    return cached


def _raster_subset(geometry: Any, use: NDArray) -> tuple[NDArray, ...]:
    """The points, triangles (renumbered), triangle ids and each triangle's mesh of the
    meshes ``use`` picks, for :func:`vislight.shadows._kernels.rasterize` (cached per
    choice on the geometry)."""
    if use.all():
        return geometry.points, geometry.tris, np.zeros(0, np.int64), geometry.mesh_of_tri
    cache = geometry.__dict__.setdefault("_vislight_raster_subsets", {})
    key = tuple(np.flatnonzero(use).tolist())
    if key not in cache:
        toff, poff = geometry.tri_offsets, geometry.point_offsets
        pts, tris, ids = [], [], []
        base = 0
        for m in key:
            pts.append(geometry.points[poff[m] : poff[m + 1]])
            tris.append(geometry.tris[toff[m] : toff[m + 1]] - poff[m] + base)
            ids.append(np.arange(toff[m], toff[m + 1]))
            base += poff[m + 1] - poff[m]
        cache.clear()  # one choice kept: it changes only with the view's scale
        all_ids = np.concatenate(ids).astype(np.int64) if ids else np.zeros(0, np.int64)
        cache[key] = (
            np.concatenate(pts) if pts else np.zeros((0, 3)),
            np.concatenate(tris).astype(geometry.tris.dtype) if tris else geometry.tris[:0],
            all_ids,
            np.asarray(geometry.mesh_of_tri)[all_ids],
        )
    return cache[key]


def _edges(geometry: Any) -> tuple[NDArray, ...]:
    """Every triangle mesh's edges, once each: ends ``ea``, ``eb``, the third corners of
    its triangles ``c1``, ``c2`` (``c2 = -1``: an open edge, ``-2``: shared by more than
    two triangles) and each mesh's range ``lo``, ``hi`` (cached on the geometry, with
    ``geometry._vislight_wound``: per mesh, whether it is closed and its two triangles
    at every edge run it in opposite directions)."""
    cached = geometry.__dict__.get("_vislight_edges")
    if cached is not None:
        return cached
    from vislight.shadows import _kernels as kern

    toff = geometry.tri_offsets
    n_points = int(geometry.points.shape[0])
    parts = []
    lo, hi, wound = [], [], []
    count = 0
    for m in range(len(toff) - 1):
        key, third, forward = kern.edge_keys(geometry.tris[toff[m] : toff[m + 1]], n_points)
        ea, eb, c1, c2, ok = kern.edge_groups(key, np.argsort(key), third, forward, n_points)
        wound.append(bool(ok))
        parts.append((ea, eb, c1, c2))
        lo.append(count)
        count += ea.size
        hi.append(count)
    cat = [
        np.concatenate([p[i] for p in parts]).astype(np.int64) if parts else np.zeros(0, np.int64)
        for i in range(4)
    ]
    cached = (*cat, np.array(lo, np.int64), np.array(hi, np.int64))
    geometry._vislight_edges = cached
    geometry._vislight_wound = np.array(wound, dtype=bool)
    return cached


#: The most points of a mesh that :func:`_convex` tests.
CONVEX_POINTS = 100_000


def _convex(geometry: Any) -> tuple[NDArray, NDArray]:
    """Which triangle meshes bound a convex body, and each mesh's vertex centroid
    (cached on the geometry).

    A mesh is taken as convex when it is closed (every edge shared by exactly two
    triangles), connected, every triangle's plane has the centroid strictly on one
    side, at every edge each triangle's third corner lies on the centroid's side of
    the other triangle's plane (no dihedral angle past 180 degrees; to ``1e-7`` of the
    scene's diagonal in height, the rounding of float32 vertices: a lat-long sphere's
    planar quads), and the volume of the cones from the centroid over its triangles
    equals that of the points' convex hull (to ``1e-6``): a dent too gentle for the
    local test still shows there. A closed, connected, locally convex surface bounds a
    convex body, so the plane of each of its triangles holds the mesh on its inner side:
    a segment whose ends lie outside that plane (by the shadow ray's offset, leaving it
    at an angle) cannot meet the mesh. Meshes of more than :data:`CONVEX_POINTS` points
    are not tested (the hull's cost: 0.2 s for 50k points, 4 s for 500k).
    """
    cached = geometry.__dict__.get("_vislight_convex")
    if cached is not None:
        return cached
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    ea, eb, c1, c2, lo, hi = _edges(geometry)
    poff = geometry.point_offsets
    pts = geometry.points
    n_m = len(lo)
    convex = np.zeros(n_m, dtype=bool)
    centroid = np.zeros((n_m, 3))
    for m in range(n_m):
        e = slice(int(lo[m]), int(hi[m]))
        if hi[m] == lo[m] or (c2[e] < 0).any() or poff[m + 1] - poff[m] > CONVEX_POINTS:
            continue
        used = np.unique(np.concatenate([ea[e], eb[e]]))
        cen = pts[used].mean(0)
        centroid[m] = cen
        size = int(poff[m + 1] - poff[m])
        graph = coo_matrix(
            (np.ones(hi[m] - lo[m]), (ea[e] - poff[m], eb[e] - poff[m])), shape=(size, size)
        )
        _, labels = connected_components(graph, directed=False)
        if np.unique(labels[used - poff[m]]).size != 1:
            continue
        a, b = pts[ea[e]], pts[eb[e]]
        ok = True
        for own, other in ((c1[e], c2[e]), (c2[e], c1[e])):
            n = np.cross(b - a, pts[own] - a)
            length = np.linalg.norm(n, axis=1)
            inner = np.einsum("ij,ij->i", n, cen - a)
            far = np.einsum("ij,ij->i", n, pts[other] - a)
            tol = 1e-7 * geometry.diagonal * length
            if not (np.abs(inner) > tol).all() or (far * np.sign(inner) < -tol).any():
                ok = False
                break
        if ok:
            from scipy.spatial import ConvexHull

            tri = geometry.tris[geometry.tri_offsets[m] : geometry.tri_offsets[m + 1]]
            q = pts[tri] - cen
            cones = np.abs(np.einsum("ij,ij->i", q[:, 0], np.cross(q[:, 1], q[:, 2]))).sum() / 6
            try:
                hull = ConvexHull(pts[used]).volume
            except Exception:  # noqa: BLE001 - qhull: flat or degenerate point sets
                hull = np.inf
            ok = abs(hull - cones) <= 1e-6 * hull
        convex[m] = ok
    cached = (convex, centroid)
    geometry._vislight_convex = cached
    return cached


def _winding(geometry: Any) -> NDArray:
    """Per triangle mesh: +1 when it is closed and wound counter-clockwise seen from
    outside (every edge shared by two triangles that run it in opposite directions,
    :func:`_edges`, and a positive signed volume), -1 when wound the other way, 0
    otherwise (cached)."""
    cached = geometry.__dict__.get("_vislight_winding")
    if cached is not None:
        return cached
    from vislight.shadows import _kernels as kern

    _edges(geometry)
    toff = geometry.tri_offsets
    out = np.zeros(len(toff) - 1, np.int64)
    p = geometry.points
    for m in np.flatnonzero(geometry._vislight_wound):
        t = geometry.tris[toff[m] : toff[m + 1]]
        if t.shape[0] < 4:
            continue
        vol = kern.signed_volume(p, t)
        out[m] = 1 if vol > 0 else (-1 if vol < 0 else 0)
    geometry._vislight_winding = out
    return out


def _light_maps(geometry: Any, lights: Sequence[Light], counts: NDArray) -> tuple:
    """Per shadow-casting light, its light-space maps of the casters, or none
    (:func:`vislight.shadows._kernels.light_depths`: per texel, the nearest caster
    meshes' depths and a depth beyond which a caster surely hides the light).

    A hard light (one sample) gets maps on the second frame that shows it unchanged
    (position or direction), and keeps them while the geometry and the light stay: a
    light that moves every frame (a camera light) never pays for them. Returns the maps
    ``(K, 4, 6, n, n)``, their kinds (0 none, 1 point, 2 distant) and the frames
    ``(K, 12)``: a distant grid's ``e1``, ``e2``, ``lox``, ``loy``, ``scale`` and the
    light's direction ``w``.
    """
    from vislight.rays.threads import default_threads
    from vislight.shadows import _kernels as kern

    size = kern.MAP_SIZE
    cache = geometry.__dict__.setdefault("_vislight_light_maps", {})
    keys, kinds = [], np.zeros(len(lights), np.int64)
    frames = np.zeros((len(lights), 12))
    rows = pack_lights(lights)  # kind, q or l = -w, ...
    for k, (count, row) in enumerate(zip(counts, rows, strict=True)):
        if count != 1 or k >= _MAPS_PER_FRAME:
            keys.append(None)
            continue
        distant = bool(row[0] == DISTANT)
        vec = -row[1:4] if distant else row[1:4]  # w or q
        key = ("distant" if distant else "point", *np.asarray(vec, dtype=np.float64).tolist())
        keys.append(key)
        if key not in cache:
            cache[key] = None  # seen once: maps from the next frame on, if it stays
            while len(cache) > _MAPS_KEPT:
                cache.pop(next(iter(cache)))
            continue
        entry = cache.pop(key)  # re-insert: most recently used last
        if entry is None:
            parts = default_threads()
            *edges, e_lo, e_hi = _edges(geometry)
            toff = geometry.tri_offsets
            lo, hi = np.asarray(toff[:-1], np.int64), np.asarray(toff[1:], np.int64)
            # the maps hold the casters alone: a mesh that casts no shadow has no range
            passes = ~np.array([_casts(m) for m in geometry.meshes[: len(lo)]], dtype=bool)
            hi = np.where(passes, lo, hi)
            edges = (*edges, e_lo, np.where(passes, e_lo, e_hi))
            near = 64.0 * float(geometry.eps)
            if distant:
                wdir = vec / np.linalg.norm(vec)
                e1, e2 = (b[0] for b in _basis(-wdir[None, :]))
                x, y = geometry.points @ e1, geometry.points @ e2
                span = max(float(np.ptp(x)), float(np.ptp(y)), 1e-300) * (1.0 + 1e-6)
                lox, loy = float(x.min()) - 1e-6 * span, float(y.min()) - 1e-6 * span
                scale = size / (span * (1.0 + 4e-6))
                frame = np.concatenate([e1, e2, [lox, loy, scale], wdir])
                depth = kern.light_depths(2, np.zeros(3), frame, geometry.points, geometry.tris,
                                          lo, hi, *edges, size, near, parts)  # fmt: skip
                entry = (2, frame, depth)
            else:
                pos = np.array(vec, dtype=np.float64)  # writable: one signature
                depth = kern.light_depths(1, pos, np.zeros(12), geometry.points, geometry.tris,
                                          lo, hi, *edges, size, near, parts)  # fmt: skip
                entry = (1, np.zeros(12), depth)
        cache[key] = entry
        kinds[k] = entry[0]
        frames[k] = entry[1]
    stack_key = ("stack", *keys, *kinds.tolist())
    stack = cache.get(stack_key) if kinds.any() else None
    if stack is None:
        shape = (len(lights), 4, 6, size, size) if kinds.any() else (len(lights), 4, 1, 1, 1)
        stack = np.full(shape, np.inf, np.float32)
        for k, key in enumerate(keys):
            if kinds[k]:
                stack[k] = cache[key][2]
        if kinds.any():
            cache[stack_key] = stack
    return stack, kinds, frames


def _light_arrays(lights: Sequence[Light], samples: int | None) -> tuple:
    """Per shadow-casting light, what its shadow rays need (as :func:`sampled_visibility`
    takes it): distant or not, position (the light maps' centre), radius,
    ``cos`` of a sun's half-angle, the spiral's fractions and azimuths (padded to the
    largest sample count) and the sample count."""
    k = len(lights)
    counts = [light_samples(light, samples) for light in lights]
    top = max(counts, default=1)
    distant = np.zeros(k, dtype=bool)
    pos = np.zeros((k, 3))
    radius = np.zeros(k)
    cos_sun = np.ones(k)
    fr = np.zeros((k, top))
    phi = np.zeros((k, top))
    rows = pack_lights(lights)  # kind, q or l, ...
    for i, (light, row) in enumerate(zip(lights, rows, strict=True)):
        distant[i] = row[0] == DISTANT
        half = _half_angle(light)
        if not distant[i]:
            pos[i] = row[1:4]
            radius[i] = float(getattr(light, "radius", 0.0) or 0.0)
        if half is not None:
            cos_sun[i] = np.cos(half)
        fr[i, : counts[i]], phi[i, : counts[i]] = _spiral(counts[i])
    return distant, pos, radius, cos_sun, fr, phi, np.array(counts, dtype=np.int64)


def _lighting_of(lighting: Any) -> Any:
    """``lighting`` itself (anything with ``lights``, like a Lighting) or a light list."""
    import types

    from vislight.kernel.model import check_lights

    if hasattr(lighting, "lights"):
        return lighting
    if lighting is None:
        raise TypeError("lighting is required: a vislight Lighting or a list of lights")
    return types.SimpleNamespace(
        lights=check_lights(lighting), two_sided=True, interpolation="phong"
    )


def visibility(
    points: ArrayLike,
    plotter: Any,
    lighting: Any,
    *,
    samples: int | None = None,
) -> NDArray[np.float64]:
    """Whether (and how much of) each light reaches each world point: ``V`` ``(N, L)``.

    Casters are every visible triangle mesh of ``plotter``'s active renderer.
    Column ``j`` belongs to ``lighting.lights[j]`` (ambient lights and lights with
    ``shadows=False``: 1). Rays start ``eps`` (1e-5 of the scene's diagonal) along
    themselves, so a point on a surface is not shadowed by that surface itself;
    points on a surface facing away from the light are *not* tested against it (see
    :func:`shadow_mask` for the view's surface points). ``samples`` overrides the
    sample count of lights with a size.

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> pl = pv.Plotter(off_screen=True)
    >>> _ = pl.add_mesh(pv.Sphere(radius=0.5, center=(0, 0, 1)))
    >>> lighting = vl.Lighting([vl.DistantLight((0, 0, -1))])
    >>> vl.visibility([[0, 0, 0], [0, 0, 2]], pl, lighting).ravel().tolist()
    [0.0, 1.0]
    """
    lighting = _lighting_of(lighting)
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim == 1:
        pts = pts.reshape(1, -1)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"points must have shape (N, 3), got {np.shape(points)}")
    if not np.isfinite(pts).all():
        raise ValueError("points must be finite (NaN or Inf found)")
    from vislight.core.lights import resolve_lights

    occ = Occluders.from_renderer(plotter.renderer)
    lights = resolve_lights(lighting.lights, plotter.camera)
    if occ is None:
        return np.ones((pts.shape[0], len(lights)))
    return occ.visibility(pts, lights, samples=samples)


def shadow_mask(plotter: Any, lighting: Any, *, samples: int | None = None) -> NDArray[np.float64]:
    """``V`` per pixel and light of ``plotter``'s current view: ``(H, W, L)``, row 0 at the top.

    The surface point under each pixel centre (see :func:`pixel_visibility`) and
    each light of ``lighting.lights`` that casts shadows: ``V`` where the light
    reaches the point's shaded side, 0 where it does not (the point faces away from
    it, or lies outside a spot's cone). 1 where the pixel shows the background, for
    ambient lights and for lights with ``shadows=False``. ``V < 1`` is the shadowed
    area; for lights with a size it is fractional in the penumbra. This is what the
    shader backend draws with (there ``V`` only matters where the light reaches).

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    >>> _ = pl.add_mesh(pv.Plane(i_size=4, j_size=4))
    >>> _ = pl.add_mesh(pv.Sphere(radius=0.5, center=(0, 0, 1)))
    >>> mask = vl.shadow_mask(pl, vl.Lighting([vl.PointLight((0, 0, 5))]))
    >>> mask.shape, bool((mask < 1).any())
    ((48, 64, 1), True)
    """
    from vislight.core.lights import resolve_lights

    lighting = _lighting_of(lighting)
    cam = plotter.camera  # PyVista places a camera that was never set on first access
    ren = plotter.renderer
    occ = Occluders.from_renderer(ren)
    w, h = (int(v) for v in plotter.window_size)
    vp = ren.GetViewport()
    size = (max(1, round((vp[2] - vp[0]) * w)), max(1, round((vp[3] - vp[1]) * h)))
    n_l = len(lighting.lights)
    if occ is None:
        return np.ones((size[1], size[0], n_l))
    res = pixel_visibility(
        occ,
        ren,
        resolve_lights(lighting.lights, cam),
        two_sided=bool(getattr(lighting, "two_sided", True)),
        size=size,
        samples=samples,
    )
    vis = res.visibility.astype(np.float64)
    shadowed = res.covered[..., None] & ~res.reached
    for j, light in enumerate(lighting.lights):
        if casts_shadows(light):  # the light does not reach the shaded side: 0
            vis[..., j][shadowed[..., j]] = 0.0
    return vis[::-1]
