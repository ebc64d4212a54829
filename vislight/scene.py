"""A :class:`Scene`: what a PyVista plotter shows, as plain arrays in world space.

The ray tracer (and anything else that does not draw through VTK) works on a
scene extracted from a plotter: per visible actor its triangulated world-space
surface with unit point normals, its :class:`~vislight.Material`, its
scalar-mapped colours (through the mapper's lookup table, as VTK maps them),
its opacity and whether lighting is on; plus the camera, the window size and
the background. :meth:`Camera.rays` generates the primary rays through pixel
centres the way VTK's camera projects.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .actors import get_material
from .geometry import transform_normals
from .materials import Material

__all__ = ["Camera", "Scene", "SceneMesh"]

#: Name of the temporary array that carries the mapped colours through the filters.
_RGB = "_vislight_rgb"
_SCALAR = "_vislight_scalar"


@dataclasses.dataclass
class SceneMesh:
    """One actor's surface in world coordinates.

    Attributes
    ----------
    points : ndarray, shape (V, 3)
        World-space vertex positions (float64; the actor's matrix applied).
    triangles : ndarray, shape (T, 3)
        Vertex indices, counter-clockwise.
    normals : ndarray, shape (V, 3)
        Unit world-space point normals (the normal matrix of
        docs/model.md, "Normals under a model-view matrix").
    face_normals : ndarray, shape (T, 3)
        Unit world-space face normals (zero for degenerate triangles).
    material : Material
    point_colors, cell_colors : ndarray or None
        Scalar-mapped colours in [0, 1] per point ``(V, 3)`` or per triangle ``(T, 3)``.
    point_scalars : ndarray or None
        The one-component scalars per point when VTK interpolates scalars before
        mapping (``lookup_table`` then maps them at each hit point).
    lookup_table : vtkScalarsToColors or None
    opacity : float
    lighting : bool
        ``False`` for actors drawn unlit (VTK draws ``R_a + R_d``).
    name : str
    flat : bool
        Shade with the face normals (flat interpolation, or a mesh without normals).
    """

    points: NDArray[np.float64]
    triangles: NDArray[np.int64]
    normals: NDArray[np.float64]
    face_normals: NDArray[np.float64]
    material: Material
    point_colors: NDArray[np.float64] | None = None
    cell_colors: NDArray[np.float64] | None = None
    point_scalars: NDArray[np.float64] | None = None
    lookup_table: Any = None
    opacity: float = 1.0
    lighting: bool = True
    name: str = ""
    flat: bool = False

    @property
    def n_triangles(self) -> int:
        """Number of triangles."""
        return int(self.triangles.shape[0])

    def map_scalars(self, scalars: NDArray[np.float64]) -> NDArray[np.float64]:
        """Map interpolated scalars through this mesh's lookup table: ``(N, 3)`` in [0, 1]."""
        from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy

        arr = numpy_to_vtk(np.ascontiguousarray(scalars, dtype=np.float64), deep=True)
        # VTK_COLOR_MODE_MAP_SCALARS = 1, component -1 (the scalar itself), VTK_RGB = 3
        rgb = self.lookup_table.MapScalars(arr, 1, -1, 3)
        return vtk_to_numpy(rgb)[:, :3].astype(np.float64) / 255.0


@dataclasses.dataclass
class Camera:
    """A VTK camera as plain numbers.

    Attributes
    ----------
    position, focal_point, view_up : ndarray, shape (3,)
    view_angle : float
        Vertical view angle in degrees (VTK's default ``UseHorizontalViewAngle`` off).
    parallel_projection : bool
    parallel_scale : float
        Half the height of the view in world units (parallel projection).
    """

    position: NDArray[np.float64]
    focal_point: NDArray[np.float64]
    view_up: NDArray[np.float64]
    view_angle: float = 30.0
    parallel_projection: bool = False
    parallel_scale: float = 1.0

    @property
    def direction(self) -> NDArray[np.float64]:
        """Unit direction of projection (from the position to the focal point)."""
        d = self.focal_point - self.position
        return d / np.linalg.norm(d)

    def basis(self) -> tuple[NDArray, NDArray, NDArray]:
        """``(right, up, forward)``: the orthonormal camera frame VTK builds."""
        f = self.direction
        right = np.cross(f, self.view_up)
        right /= np.linalg.norm(right)
        up = np.cross(right, f)
        return right, up, f

    def rays(
        self, width: int, height: int, offsets: NDArray | None = None
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Primary rays through the pixels of a ``width`` x ``height`` image.

        Pixel ``(i, j)`` (column, row from the top) is sampled at
        ``(i + ox, j + oy)`` in pixel units, ``(ox, oy) = (0.5, 0.5)`` (the
        centre) unless ``offsets`` (shape ``(H, W, 2)`` or ``(2,)``) says
        otherwise. As VTK projects: normalised device ``x = 2 (i + ox) / W - 1``
        and ``y = 1 - 2 (j + oy) / H``, then ``dir = f + x a t r + y t u`` with
        ``t = tan(view_angle / 2)`` and aspect ``a = W / H`` (perspective), or
        origins spread over ``+-parallel_scale`` (parallel).

        Returns origins and unit directions, each ``(H * W, 3)``, row-major
        from the top-left pixel.

        Examples
        --------
        >>> import numpy as np
        >>> from vislight.scene import Camera
        >>> cam = Camera(np.array([0.0, 0, 5]), np.zeros(3), np.array([0.0, 1, 0]))
        >>> o, d = cam.rays(3, 3)
        >>> d[4].round(6).tolist()
        [0.0, 0.0, -1.0]
        """
        w, h = int(width), int(height)
        if w < 1 or h < 1:
            raise ValueError(f"image size must be at least 1x1, got {w}x{h}")
        if offsets is None:
            offsets = np.array([0.5, 0.5])
        off = np.broadcast_to(np.asarray(offsets, dtype=np.float64), (h, w, 2)).reshape(-1, 2)
        rows, cols = np.divmod(np.arange(w * h), w)
        return self.pixel_rays(w, h, cols, rows, off)

    def pixel_rays(
        self, width: int, height: int, cols: NDArray, rows: NDArray, offsets: NDArray
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Rays through given pixels: column ``cols``, row ``rows`` (from the top), at
        sub-pixel ``offsets`` ``(N, 2)``; the formula of :meth:`rays`."""
        w, h = int(width), int(height)
        x = 2.0 * (cols + offsets[:, 0]) / w - 1.0
        y = 1.0 - 2.0 * (rows + offsets[:, 1]) / h
        right, up, f = self.basis()
        aspect = w / h
        if self.parallel_projection:
            s = self.parallel_scale
            origins = (
                self.position[None, :]
                + (x * s * aspect)[:, None] * right[None, :]
                + (y * s)[:, None] * up[None, :]
            )
            dirs = np.repeat(f[None, :], x.size, axis=0)
        else:
            t = np.tan(np.radians(self.view_angle) / 2.0)
            dirs = f[None, :] + (x * aspect * t)[:, None] * right + (y * t)[:, None] * up
            dirs /= np.sqrt(np.einsum("ij,ij->i", dirs, dirs))[:, None]
            origins = np.repeat(self.position[None, :], x.size, axis=0)
        return origins, dirs


@dataclasses.dataclass
class Scene:
    """Meshes, camera and background of one renderer, in world coordinates.

    Build it with :meth:`from_plotter`.

    Attributes
    ----------
    meshes : list of SceneMesh
    camera : Camera
    window_size : tuple of int
        ``(width, height)`` in pixels of the renderer's viewport.
    background : ndarray, shape (3,)
        The background colour (the bottom colour of a gradient).
    background_top : ndarray or None
        The top colour of a vertical gradient background, else ``None``.

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    >>> _ = pl.add_mesh(pv.Sphere())
    >>> scene = vl.Scene.from_plotter(pl)
    >>> len(scene.meshes), scene.window_size
    (1, (64, 48))
    """

    meshes: list[SceneMesh]
    camera: Camera
    window_size: tuple[int, int]
    background: NDArray[np.float64]
    background_top: NDArray[np.float64] | None = None

    @classmethod
    def from_plotter(cls, plotter: Any, *, interpolation: str = "phong") -> Scene:
        """Extract the active renderer of a PyVista plotter.

        Visible actors with a surface are taken (points and wireframe
        representations are not traced); ``interpolation="flat"`` replaces the
        point normals by face normals (docs/model.md, "Interpolation").

        Raises
        ------
        TypeError
            If ``plotter`` is not a PyVista plotter.
        ValueError
            If the renderer holds no visible surface (an empty scene).
        """
        if not hasattr(plotter, "renderer") or not hasattr(plotter, "window_size"):
            raise TypeError(f"plotter must be a pyvista.Plotter, got {type(plotter).__name__}")
        ren = plotter.renderer
        meshes = []
        for actor in ren.GetActors():
            mesh = _extract_actor(actor, interpolation=interpolation)
            if mesh is not None:
                meshes.append(mesh)
        if not meshes:
            raise ValueError("scene is empty: the plotter has no visible actor with triangles")
        win_w, win_h = (int(v) for v in plotter.window_size)
        vp = ren.GetViewport()
        size = (
            max(1, round((vp[2] - vp[0]) * win_w)),
            max(1, round((vp[3] - vp[1]) * win_h)),
        )
        # PyVista places a camera that was never set on first access (as on first render).
        cam = plotter.camera
        if cam.GetUseHorizontalViewAngle():
            raise ValueError("camera UseHorizontalViewAngle=True is not supported by the scene")
        camera = Camera(
            position=np.array(cam.GetPosition(), dtype=np.float64),
            focal_point=np.array(cam.GetFocalPoint(), dtype=np.float64),
            view_up=np.array(cam.GetViewUp(), dtype=np.float64),
            view_angle=float(cam.GetViewAngle()),
            parallel_projection=bool(cam.GetParallelProjection()),
            parallel_scale=float(cam.GetParallelScale()),
        )
        bg = np.array(ren.GetBackground(), dtype=np.float64)
        top = (
            np.array(ren.GetBackground2(), dtype=np.float64)
            if ren.GetGradientBackground()
            else None
        )
        return cls(meshes, camera, size, bg, top)

    @property
    def bounds(self) -> NDArray[np.float64]:
        """``(2, 3)``: the minimum and maximum corner of all meshes."""
        lo = np.min([m.points.min(0) for m in self.meshes], axis=0)
        hi = np.max([m.points.max(0) for m in self.meshes], axis=0)
        return np.stack([lo, hi])

    @property
    def center(self) -> NDArray[np.float64]:
        """Centre of the bounding box."""
        return self.bounds.mean(0)

    @property
    def diagonal(self) -> float:
        """Length of the bounding-box diagonal (at least 1e-12)."""
        b = self.bounds
        return max(float(np.linalg.norm(b[1] - b[0])), 1e-12)

    @property
    def n_triangles(self) -> int:
        """Total number of triangles."""
        return sum(m.n_triangles for m in self.meshes)

    def background_image(self, width: int | None = None, height: int | None = None) -> NDArray:
        """The background as an ``(H, W, 3)`` image (a vertical gradient if one is set)."""
        w, h = self.window_size if width is None else (int(width), int(height))
        if self.background_top is None:
            return np.broadcast_to(self.background, (h, w, 3)).copy()
        # VTK's vertical gradient: Background at the bottom, Background2 at the top.
        t = (np.arange(h, dtype=np.float64)[::-1] + 0.5) / h
        col = self.background[None, :] + t[:, None] * (self.background_top - self.background)
        return np.repeat(col[:, None, :], w, axis=1)


def _extract_actor(actor: Any, *, interpolation: str) -> SceneMesh | None:
    """One actor's world-space triangulated surface, or ``None`` if it shows none."""
    import pyvista as pv
    import vtk

    if not actor.GetVisibility():
        return None
    mapper = actor.GetMapper()
    prop = actor.GetProperty()
    if mapper is None or prop is None or prop.GetRepresentation() != 2:  # 2 = surface
        return None
    mapper.Update()
    data = mapper.GetInput()
    if data is None or data.GetNumberOfCells() == 0:
        return None
    ds = pv.wrap(data).copy(deep=False)

    # Scalar colours as VTK maps them (vtkMapper::MapScalars, without the texture path).
    lut = None
    if mapper.GetScalarVisibility():
        cell_flag = vtk.reference(0)
        scalars = vtk.vtkAbstractMapper.GetAbstractScalars(
            data,
            mapper.GetScalarMode(),
            mapper.GetArrayAccessMode(),
            mapper.GetArrayId(),
            mapper.GetArrayName(),
            cell_flag,
        )
        if scalars is not None:
            interp = mapper.GetInterpolateScalarsBeforeMapping()
            mapper.InterpolateScalarsBeforeMappingOff()
            try:
                colors = mapper.MapScalars(data, 1.0)
            finally:
                mapper.SetInterpolateScalarsBeforeMapping(interp)
            if colors is not None:
                from vtkmodules.util.numpy_support import vtk_to_numpy

                rgb = vtk_to_numpy(colors)[:, :3].astype(np.float64) / 255.0
                if int(cell_flag) == 1:
                    ds.cell_data[_RGB] = rgb
                elif int(cell_flag) == 0:
                    ds.point_data[_RGB] = rgb
                    if (
                        interp
                        and scalars.GetNumberOfComponents() == 1
                        and _maps_through_lut(mapper.GetColorMode(), scalars.GetDataType())
                    ):
                        ds.point_data[_SCALAR] = vtk_to_numpy(scalars).astype(np.float64)
                        lut = mapper.GetLookupTable()

    surf = ds if isinstance(ds, pv.PolyData) else ds.extract_surface(algorithm="dataset_surface")
    if not surf.is_all_triangles:
        surf = surf.triangulate()
    if surf.n_cells == 0:
        return None
    if surf.point_data.active_normals is None and interpolation != "flat":
        surf = surf.compute_normals(
            cell_normals=False,
            point_normals=True,
            split_vertices=True,
            auto_orient_normals=False,
            consistent_normals=False,
        )
    tris = surf.regular_faces.astype(np.int64)
    keep = (tris[:, 0] != tris[:, 1]) | (tris[:, 0] != tris[:, 2])  # not all one vertex
    if not keep.all():
        tris = tris[keep]

    M = np.array(
        [[actor.GetMatrix().GetElement(i, j) for j in range(4)] for i in range(4)], dtype=float
    )
    identity = bool(np.array_equal(M, np.eye(4)))  # the common case: skip the transforms
    pts = np.array(surf.points, dtype=np.float64)  # a copy: the scene is a snapshot
    if not identity:
        pts = pts @ M[:3, :3].T + M[:3, 3]
    corners = np.take(pts, tris.ravel(), axis=0).reshape(-1, 3, 3)  # one gather
    e1 = corners[:, 1] - corners[:, 0]
    e2 = corners[:, 2] - corners[:, 0]
    del corners
    # docs/model.md, "Interpolation": (p2 - p1) x (p3 - p1), faster than np.cross
    fn = np.empty_like(e1)
    fn[:, 0] = e1[:, 1] * e2[:, 2] - e1[:, 2] * e2[:, 1]
    fn[:, 1] = e1[:, 2] * e2[:, 0] - e1[:, 0] * e2[:, 2]
    fn[:, 2] = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    fl = np.sqrt(np.einsum("ij,ij->i", fn, fn))[:, None]
    np.divide(fn, fl, out=fn, where=fl > 0)
    fn[fl[:, 0] <= 0] = 0.0
    if interpolation == "flat" or surf.point_data.active_normals is None:
        normals = np.zeros_like(pts)  # unused with flat shading
        flat = True
    else:
        n_obj = np.asarray(surf.point_data.active_normals, dtype=np.float64)
        # docs/model.md, "Normals under a model-view matrix": N = (M^-1)^T
        # (nothing to do for the identity)
        normals = n_obj if identity else transform_normals(M[:3, :3], n_obj)
        nl = np.linalg.norm(normals, axis=1, keepdims=True)
        normals = np.divide(normals, nl, out=np.zeros_like(normals), where=nl > 0)
        flat = False

    pc = np.asarray(surf.point_data[_RGB]) if _RGB in surf.point_data else None
    cc = np.asarray(surf.cell_data[_RGB])[keep] if _RGB in surf.cell_data else None
    ps = np.asarray(surf.point_data[_SCALAR]) if _SCALAR in surf.point_data else None
    return SceneMesh(
        points=pts,
        triangles=tris,
        normals=normals,
        face_normals=fn,
        material=get_material(actor),
        point_colors=pc,
        cell_colors=cc,
        point_scalars=ps,
        lookup_table=lut if ps is not None else None,
        opacity=float(prop.GetOpacity()),
        lighting=bool(prop.GetLighting()),
        name=_actor_name(actor),
        flat=flat,
    )


def _maps_through_lut(color_mode: int, data_type: int) -> bool:
    """Whether VTK maps these scalars through the lookup table (not direct colours)."""
    # VTK_COLOR_MODE_DEFAULT = 0 uses unsigned char (VTK type 3) arrays as colours.
    return color_mode == 1 or (color_mode == 0 and data_type != 3)


def _actor_name(actor: Any) -> str:
    name = getattr(actor, "name", None)
    if isinstance(name, str) and name:
        return name
    return f"{type(actor).__name__}@{id(actor):x}"
