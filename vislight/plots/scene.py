"""A :class:`Scene`: what a PyVista plotter shows, as plain arrays in world space.

The ray tracer (and anything else that does not draw through VTK) works on a
scene extracted from a plotter: per visible actor its triangulated world-space
surface with unit point normals, its :class:`~vislight.Material`, its
scalar-mapped colours (through the mapper's lookup table, as VTK maps them),
its opacity and whether lighting is on; plus the camera, the window size and
the background. :meth:`Camera.rays` generates the primary rays through pixel
centres the way VTK's camera projects.

A :class:`Window` holds one :class:`Scene` per renderer of the plotter's window
(subplots), each with its viewport. Besides triangles a scene holds points drawn
as spheres or camera-facing discs (:class:`ScenePoints`), lines drawn as tubes
(:class:`SceneTubes`), textures (:class:`~vislight.plots.textures.Texture`), and the
names of what it leaves to the GL pipeline (plain lines, volumes, other props:
:attr:`Scene.gl_props`, composited by :mod:`vislight.plots.overlays`).

**Point and line sizes.** VTK draws a point of size ``P`` (and a line of width
``P``) as ``P`` pixels on screen at any depth. Plain points become what VTK draws: a
square of ``P`` pixels facing the camera at each point's depth, two triangles in
:attr:`Scene.meshes`, unlit unless they have normals and a smooth interpolation (as VTK
lights points). Points rendered as spheres become spheres of radius ``r = (P / 2) *
pixel(z)``, ``pixel(z)`` the world size of one pixel at the point's depth ``z`` along
the view: ``2 z tan(view_angle / 2) / H`` for a perspective camera, ``2 parallel_scale /
H`` for a parallel one (``H``: the renderer's height in pixels, at scale 1), so that
each covers the ``P`` pixels VTK's sphere impostor covers. Tubes have one world-space
radius, the line width at the focal distance (:meth:`Scene.pixel_size`): nearer parts
are wider on screen, farther ones narrower, as real cylinders are.

**Composite datasets** (``pv.MultiBlock``) are traced block by block, as the composite
mapper draws them: each visible block with its own colour and opacity from the
mapper's block attributes (``mapper.block_attr``; a block without its own takes its
parent's), and a block without the coloured array in the lookup table's NaN colour
where the mapper says so (``color_missing_with_nan=True``). Face culling
(``culling="back"|"front"``) drops the triangles GL culls from the scene's camera, and
the scalars' mapped alpha (``opacity="linear"``, opacity arrays) is kept per point or
per triangle (:attr:`SceneMesh.point_alpha`).
"""

from __future__ import annotations

import collections
import dataclasses
import os
import threading
import warnings
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vislight.core.diagnostics import ApproximationWarning
from vislight.core.geometry import transform_normals
from vislight.core.materials import Material
from vislight.plots.actors import actor_name, get_casts_shadows, get_interpolation, get_material
from vislight.plots.nonfinite import without_nonfinite
from vislight.plots.textures import Texture

__all__ = ["Camera", "Scene", "SceneMesh", "ScenePoints", "SceneTubes", "Window"]

#: Name of the temporary array that carries the mapped colours through the filters.
_RGB = "_vislight_rgb"
_SCALAR = "_vislight_scalar"
_ALPHA = "_vislight_alpha"
_CTC = "_vislight_color_tcoords"


@dataclasses.dataclass
class SceneMesh:
    """One actor's surface in world coordinates.

    Extracted from a plot (:meth:`Scene.from_plotter`), its ``points``, ``triangles``,
    ``normals`` and ``face_normals`` can be read-only arrays that the next extraction of
    the same unchanged polygon mesh shares (:data:`SURFACE_CACHE`): copy one to change it.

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
    tcoords : ndarray or None, shape (V, 2)
        Texture coordinates per point (with :attr:`texture`).
    texture : Texture or None
        The actor's texture, sampled at the interpolated ``tcoords``; it multiplies
        the lit colour (:func:`vislight.plots.textures.modulate`).
    casts_shadows : bool
        ``False``: drawn and shadowed, but hides no light
        (``vl.set_material(actor, casts_shadows=False)``).
    point_alpha, cell_alpha : ndarray or None
        The scalars' mapped alpha per point ``(V,)`` (interpolated at a hit) or per
        triangle ``(T,)`` (an opacity transfer function, ``opacity="linear"``, an opacity
        array); a hit's opacity is ``opacity`` times it, as VTK blends the fragment.
    color_tcoords : ndarray or None, shape (V, 2)
        Where VTK interpolates scalars before mapping, its colour texture coordinates
        per point (``vtkMapper::MapScalarsToTexture``: ``s`` the scalar's place in the
        table's range, in log space for a log scale, padded by one texel each side for
        the below- and above-range colours; ``t`` 1 at a NaN scalar, 0.49 elsewhere).
    color_texture : ndarray or None, shape (2, W, 4)
        VTK's colour texture for them (RGBA in [0, 1]; row 0 the table over its padded
        range, row 1 the NaN colour), sampled nearest at the interpolated
        :attr:`color_tcoords` (:meth:`colors_at`), as GL samples it.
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
    tcoords: NDArray[np.float64] | None = None
    texture: Texture | None = None
    casts_shadows: bool = True
    point_alpha: NDArray[np.float64] | None = None
    cell_alpha: NDArray[np.float64] | None = None
    color_tcoords: NDArray[np.float64] | None = None
    color_texture: NDArray[np.float64] | None = None

    @property
    def translucent(self) -> bool:
        """Some of it lets light through: :attr:`opacity` below 1, or an alpha array."""
        return self.opacity < 1.0 or self.point_alpha is not None or self.cell_alpha is not None

    @property
    def n_triangles(self) -> int:
        """Number of triangles."""
        return int(self.triangles.shape[0])

    def map_scalars(self, scalars: NDArray[np.float64], alpha: bool = False) -> NDArray:
        """Map interpolated scalars through this mesh's lookup table: ``(N, 3)`` in [0, 1]
        (``(N, 4)`` with the alpha where ``alpha``)."""
        from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy

        arr = numpy_to_vtk(np.ascontiguousarray(scalars, dtype=np.float64), deep=True)
        # VTK_COLOR_MODE_MAP_SCALARS = 1, component -1 (the scalar itself), VTK_RGB(A) = 3, 4
        out = self.lookup_table.MapScalars(arr, 1, -1, 4 if alpha else 3)
        return vtk_to_numpy(out)[:, : 4 if alpha else 3].astype(np.float64) / 255.0

    def colors_at(self, corners: NDArray, u: NDArray, v: NDArray) -> NDArray[np.float64]:
        """RGBA ``(N, 4)`` of VTK's colour texture at hits on triangles of point ids
        ``corners`` ``(N, 3)`` with barycentrics ``u``, ``v`` ``(N, 1)``.

        The texture coordinates are interpolated barycentrically (GL's
        perspective-correct interpolation on a triangle in space) and the texel looked up
        nearest with the coordinates clamped to the edge, as ``vtkOpenGLPolyDataMapper``
        samples its colour texture (no filtering, ``RepeatOff``).

        Examples
        --------
        >>> import numpy as np
        >>> from vislight.core.materials import Material
        >>> tex = np.zeros((2, 4, 4))
        >>> tex[0, :, 0] = [0.0, 0.25, 0.75, 1.0]  # red ramp; row 1 the NaN colour
        >>> tex[1] = [0.0, 1.0, 0.0, 1.0]
        >>> m = SceneMesh(np.zeros((3, 3)), np.array([[0, 1, 2]]), np.zeros((3, 3)),
        ...               np.zeros((1, 3)), Material(), point_colors=np.zeros((3, 3)),
        ...               color_tcoords=np.array([[0.1, 0.49], [0.9, 0.49], [0.9, 1.0]]),
        ...               color_texture=tex)
        >>> c = m.colors_at(np.array([[0, 1, 2]] * 2), np.array([[0.4], [0.0]]),
        ...                 np.array([[0.0], [0.5]]))
        >>> c[:, :3].tolist()  # s = 0.42 -> texel 1; t = 0.745 -> the NaN row
        [[0.25, 0.0, 0.0], [0.0, 1.0, 0.0]]
        """
        tc = self.color_tcoords
        tex = self.color_texture
        b0 = 1.0 - u - v
        st = b0 * tc[corners[:, 0]] + u * tc[corners[:, 1]] + v * tc[corners[:, 2]]
        rows, width = tex.shape[0], tex.shape[1]
        # A scalar range of zero width gives VTK NaN coordinates (0 times an infinite
        # inverse width) and a row of texels all the range's one colour: any of them.
        st = np.nan_to_num(st, nan=0.0)
        i = np.clip(np.floor(st[:, 0] * width), 0, width - 1).astype(np.int64)
        j = np.clip(np.floor(st[:, 1] * rows), 0, rows - 1).astype(np.int64)
        return tex[j, i]

    def scalars_at(
        self, corners: NDArray, u: NDArray, v: NDArray
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_] | None]:
        """The scalars interpolated at hits on triangles of point ids ``corners``
        ``(N, 3)`` with barycentrics ``u``, ``v`` ``(N, 1)``, and where VTK draws the NaN
        colour (``None``: no NaN scalar).

        As VTK's colour texture (``vtkMapper::MapScalarsToTexture``): a NaN point's
        texture coordinate is the middle of the range with ``t = 1``, a number's
        ``t = 0.49``; the texture's NaN row is looked up where the interpolated
        ``t >= 0.5``, i.e. where the NaN corners' weight is at least 1/51.
        """
        s = self.point_scalars
        b0 = 1.0 - u - v
        nan_pts = np.isnan(s)
        if not nan_pts.any():
            sv = b0 * s[corners[:, 0], None] + u * s[corners[:, 1], None]
            return _between_corners((sv + v * s[corners[:, 2], None])[:, 0], s[corners]), None
        lo, hi = self.lookup_table.GetRange()
        f = np.where(nan_pts, 0.5 * (lo + hi), s)
        sv = (b0 * f[corners[:, 0], None] + u * f[corners[:, 1], None])[:, 0]
        sv = _between_corners(sv + (v * f[corners[:, 2], None])[:, 0], f[corners])
        w = nan_pts.astype(np.float64)
        wv = (b0 * w[corners[:, 0], None] + u * w[corners[:, 1], None])[:, 0]
        wv = wv + (v * w[corners[:, 2], None])[:, 0]
        return sv, 0.49 + 0.51 * wv >= 0.5


def _between_corners(sv: NDArray, corner_values: NDArray) -> NDArray[np.float64]:
    """Interpolated values held within their corners' range: a convex combination lies
    there, but its rounding may not (equal corners at the top of a lookup table's range
    would map to the colour above it)."""
    return np.clip(sv, corner_values.min(axis=1), corner_values.max(axis=1))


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
    viewport_size : tuple of int or None
        ``(width, height)`` in pixels of the viewport the camera projects onto, where
        known (a scene from a plotter): plain points are drawn on its pixel grid.
    """

    position: NDArray[np.float64]
    focal_point: NDArray[np.float64]
    view_up: NDArray[np.float64]
    view_angle: float = 30.0
    parallel_projection: bool = False
    parallel_scale: float = 1.0
    viewport_size: tuple[int, int] | None = None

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
        >>> from vislight.plots.scene import Camera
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
class ScenePoints:
    """One actor's points, traced as spheres or as camera-facing discs.

    Attributes
    ----------
    centers : ndarray, shape (N, 3)
        World-space centres.
    radius : float or ndarray, shape (N,)
        World-space radius: half the point size at the focal distance (module docs);
        per point (at its depth) for spheres seen by a perspective camera, which VTK
        draws ``point_size`` pixels across at any depth.
    spheres : bool
        ``True`` for ``render_points_as_spheres`` (true spheres), ``False`` for
        camera-facing discs of the same radius (a scene from a plotter holds plain
        points as VTK's screen-space squares instead, in :attr:`Scene.meshes`).
    colors : ndarray or None, shape (N, 3)
        Scalar-mapped colours in [0, 1] per point.
    material : Material
    opacity : float
    lighting : bool
    name : str
    point_size : float
        The actor's point size in pixels.
    alphas : ndarray or None, shape (N,)
        Opacity per point (times :attr:`opacity`), where it varies: a point GL draws
        ``n`` times over itself (once per cell it belongs to, in the points
        representation) blends as one of opacity ``1 - (1 - a)^n``.
    """

    centers: NDArray[np.float64]
    radius: float | NDArray[np.float64]
    spheres: bool
    material: Material
    colors: NDArray[np.float64] | None = None
    opacity: float = 1.0
    lighting: bool = True
    name: str = ""
    point_size: float = 1.0
    casts_shadows: bool = True
    alphas: NDArray[np.float64] | None = None
    #: Camera rays shade these spheres as VTK's sphere impostors (a scene from a plotter).
    impostor: bool = False

    @property
    def n_points(self) -> int:
        """Number of points."""
        return int(self.centers.shape[0])


@dataclasses.dataclass
class SceneTubes:
    """One actor's lines drawn as tubes (``render_lines_as_tubes``), traced as cylinders.

    Attributes
    ----------
    points : ndarray, shape (V, 3)
        World-space vertices.
    segments : ndarray, shape (S, 2)
        Vertex indices of each straight segment (polylines split into segments).
    radius : float
        World-space radius: half the line width at the focal distance (module docs).
    colors : ndarray or None, shape (V, 3)
        Scalar-mapped colours per vertex (interpolated along a segment).
    material, opacity, lighting, name, line_width
        As for :class:`ScenePoints` (``line_width`` in pixels).
    """

    points: NDArray[np.float64]
    segments: NDArray[np.int64]
    radius: float
    material: Material
    colors: NDArray[np.float64] | None = None
    opacity: float = 1.0
    lighting: bool = True
    name: str = ""
    line_width: float = 1.0
    casts_shadows: bool = True

    @property
    def n_segments(self) -> int:
        """Number of segments."""
        return int(self.segments.shape[0])


@dataclasses.dataclass
class Scene:
    """Meshes, points, tubes, camera and background of one renderer, in world coordinates.

    Build it with :meth:`from_plotter` (one renderer) or :meth:`Window.from_plotter`
    (every renderer of the window).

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
    points : list of ScenePoints
    tubes : list of SceneTubes
    viewport : tuple of float
        ``(xmin, ymin, xmax, ymax)`` of the renderer in the window, normalised.
    gl_props : list of str
        Names of the 3D props left to the GL pipeline (plain lines, wireframes,
        volumes, glyph mappers, ...): :mod:`vislight.plots.overlays` composites them
        with their depth.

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
    points: list[ScenePoints] = dataclasses.field(default_factory=list)
    tubes: list[SceneTubes] = dataclasses.field(default_factory=list)
    viewport: tuple[float, float, float, float] = (0.0, 0.0, 1.0, 1.0)
    gl_props: list[str] = dataclasses.field(default_factory=list)
    #: The VTK props traced (for the GL passes of :mod:`vislight.plots.overlays`).
    traced_props: list[Any] = dataclasses.field(default_factory=list, repr=False)
    #: What the renderer draws behind everything that is more than :attr:`background`
    #: and :attr:`background_top` hold (a horizontal or radial gradient, a textured
    #: background): it is then read from GL (:func:`vislight.plots.overlays.backgrounds`).
    background_from_gl: bool = False
    #: The background as GL draws it, ``(H, W, 3)`` in [0, 1] (read from GL where
    #: :attr:`background_from_gl`, or where a background image lies behind the window);
    #: :meth:`background_image` returns it.
    background_pixels: NDArray[np.float64] | None = dataclasses.field(default=None, repr=False)
    #: ``(H, W)``: how opaque the background is where a background image is drawn (1
    #: there, 0 elsewhere; ``None`` without one): the alpha channel of missed rays.
    background_alpha: NDArray[np.float64] | None = dataclasses.field(default=None, repr=False)
    #: A gradient background (any of VTK's modes): opaque in the alpha channel, as VTK
    #: draws it into PyVista's ``screenshot(transparent_background=True)``.
    background_opaque: bool = False

    @classmethod
    def from_plotter(
        cls, plotter: Any, *, interpolation: str | None = None, renderer: Any = None
    ) -> Scene:
        """Extract one renderer of a PyVista plotter (default: the active one).

        Visible actors with a surface become :class:`SceneMesh` (textured where the
        actor has a texture and the data texture coordinates), points become
        :class:`ScenePoints`, lines drawn as tubes :class:`SceneTubes`; anything else
        is named in :attr:`gl_props`. Each actor is shaded with its own interpolation
        (:func:`vislight.get_interpolation`: PyVista's flat default, or Phong with
        ``smooth_shading=True``) unless ``interpolation`` overrides it for all; flat
        replaces the point normals by face normals (docs/model.md, "Interpolation").

        Raises
        ------
        TypeError
            If ``plotter`` is not a PyVista plotter.
        ValueError
            If the renderer holds nothing to trace (an empty scene).
        """
        _check_plotter(plotter)
        ren = plotter.renderer if renderer is None else renderer
        if isinstance(renderer, int):
            ren = plotter.renderers[renderer]
        scene = cls.from_renderer(ren, tuple(plotter.window_size), interpolation=interpolation)
        if scene.is_empty:
            raise ValueError("scene is empty: the plotter has no visible actor with triangles")
        return scene

    @classmethod
    def from_renderer(
        cls, ren: Any, window_size: tuple[int, int], *, interpolation: str | None = None
    ) -> Scene:
        """Extract one ``vtkRenderer`` of a window of ``window_size`` pixels (may be empty).

        ``interpolation=None``: each actor its own (:func:`vislight.get_interpolation`).
        """
        win_w, win_h = (int(v) for v in window_size)
        vp = tuple(float(v) for v in ren.GetViewport())
        x0, y0, w, h = _viewport_pixels(vp, win_w, win_h)
        size = (max(1, w), max(1, h))
        # PyVista places a camera that was never set on first render: do the same.
        pv_cam = getattr(ren, "camera", None)
        if pv_cam is not None and hasattr(pv_cam, "is_set") and not pv_cam.is_set:
            ren.camera_position = ren.get_default_cam_pos()
            ren.ResetCamera()
            pv_cam.is_set = True
        cam = ren.GetActiveCamera()
        if cam.GetUseHorizontalViewAngle():
            raise ValueError("camera UseHorizontalViewAngle=True is not supported by the scene")
        camera = Camera(
            position=np.array(cam.GetPosition(), dtype=np.float64),
            focal_point=np.array(cam.GetFocalPoint(), dtype=np.float64),
            view_up=np.array(cam.GetViewUp(), dtype=np.float64),
            view_angle=float(cam.GetViewAngle()),
            parallel_projection=bool(cam.GetParallelProjection()),
            parallel_scale=float(cam.GetParallelScale()),
            viewport_size=size,
        )
        bg = np.array(ren.GetBackground(), dtype=np.float64)
        top = (
            np.array(ren.GetBackground2(), dtype=np.float64)
            if ren.GetGradientBackground()
            else None
        )
        # VTK_GRADIENT_VERTICAL is 0: the gradient traced from the two colours; the other
        # modes (horizontal, radial) and textured backgrounds are read from GL.
        vertical = not hasattr(ren, "GetGradientMode") or ren.GetGradientMode() == 0
        scene = cls([], camera, size, bg, top if vertical else None, viewport=vp)  # type: ignore[arg-type]
        scene.background_opaque = top is not None
        scene.background_from_gl = bool(
            (top is not None and not vertical)
            or (ren.GetTexturedBackground() and ren.GetBackgroundTexture() is not None)
        )
        pixel = scene.pixel_size()
        props = ren.GetViewProps()
        props.InitTraversal()
        for _ in range(props.GetNumberOfItems()):
            prop = props.GetNextProp()
            if not prop.GetVisibility() or not prop.IsA("vtkProp3D"):
                continue  # hidden, or 2D (vislight.plots.overlays draws those)
            if not _traceable(prop):
                scene.gl_props.append(_actor_name(prop))
                continue
            own = (
                get_interpolation(prop, interpolation)
                if hasattr(prop, "GetProperty") and hasattr(prop.GetProperty(), "GetInterpolation")
                else (interpolation or "phong")
            )
            traced = gl = False
            for mesh, pts, tubes, leaf_gl in _extract_parts(
                prop, interpolation=own, pixel=pixel, camera=camera, height=size[1]
            ):
                squares = isinstance(pts, SceneMesh)  # plain points: VTK's squares
                for part, into in (
                    (mesh, scene.meshes),
                    (pts, scene.meshes if squares else scene.points),
                    (tubes, scene.tubes),
                ):
                    if part is not None:
                        into.append(part)
                        traced = True
                gl = gl or leaf_gl
            if gl:
                scene.gl_props.append(_actor_name(prop))
            if traced:
                scene.traced_props.append(prop)
        return scene

    @property
    def is_empty(self) -> bool:
        """Nothing to trace: no mesh, point or tube that is not fully transparent."""
        return not any(o.opacity > 0 for o in (*self.meshes, *self.points, *self.tubes))

    def pixel_size(self) -> float:
        """World size of one pixel at the focal distance (the point-size rule).

        ``2 d tan(view_angle / 2) / H`` (perspective, ``d`` the camera's distance to
        its focal point), ``2 parallel_scale / H`` (parallel); ``H`` the height of
        :attr:`window_size`.

        Examples
        --------
        >>> import numpy as np
        >>> from vislight.plots.scene import Camera, Scene
        >>> cam = Camera(np.array([0.0, 0, 1]), np.zeros(3), np.array([0.0, 1, 0]), 90.0)
        >>> round(Scene([], cam, (10, 100), np.zeros(3)).pixel_size(), 6)
        0.02
        """
        h = self.window_size[1]
        cam = self.camera
        if cam.parallel_projection:
            return 2.0 * cam.parallel_scale / h
        d = float(np.linalg.norm(cam.focal_point - cam.position))
        return float(2.0 * d * np.tan(np.radians(cam.view_angle) / 2.0) / h)

    def _corners(self) -> list[NDArray]:
        out = [np.stack([m.points.min(0), m.points.max(0)]) for m in self.meshes]
        out += [
            np.stack([p.centers.min(0) - np.max(p.radius), p.centers.max(0) + np.max(p.radius)])
            for p in self.points
            if p.n_points
        ]
        out += [
            np.stack([t.points.min(0) - t.radius, t.points.max(0) + t.radius])
            for t in self.tubes
            if t.points.shape[0]
        ]
        return out

    @property
    def bounds(self) -> NDArray[np.float64]:
        """``(2, 3)``: the minimum and maximum corner of all meshes, points and tubes."""
        c = self._corners()
        if not c:
            return np.zeros((2, 3))
        return np.stack([np.min([b[0] for b in c], axis=0), np.max([b[1] for b in c], axis=0)])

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

    @property
    def uniform_background(self) -> bool:
        """The background is one colour (:attr:`background`)."""
        return self.background_top is None and self.background_pixels is None

    def background_coverage(self, width: int, height: int) -> NDArray[np.float64]:
        """``(H, W)``: :attr:`background_alpha` at this size (ones behind a gradient,
        :attr:`background_opaque`; zeros without either)."""
        if self.background_alpha is None:
            fill = 1.0 if self.background_opaque else 0.0
            return np.full((int(height), int(width)), fill)
        a = self.background_alpha
        if a.shape != (height, width):
            rows = np.minimum((np.arange(height) + 0.5) * a.shape[0] // height, a.shape[0] - 1)
            cols = np.minimum((np.arange(width) + 0.5) * a.shape[1] // width, a.shape[1] - 1)
            a = a[rows.astype(int)][:, cols.astype(int)]
        return np.array(a, dtype=np.float64)

    def background_image(self, width: int | None = None, height: int | None = None) -> NDArray:
        """The background as an ``(H, W, 3)`` image: :attr:`background_pixels` where GL's
        was read (resampled to the nearest pixel at another size), else a vertical
        gradient if one is set, else the colour."""
        w, h = self.window_size if width is None else (int(width), int(height))
        if self.background_pixels is not None:
            px = self.background_pixels
            if px.shape[:2] == (h, w):
                return px.copy()
            rows = np.minimum((np.arange(h) + 0.5) * px.shape[0] // h, px.shape[0] - 1)
            cols = np.minimum((np.arange(w) + 0.5) * px.shape[1] // w, px.shape[1] - 1)
            return px[rows.astype(int)][:, cols.astype(int)].copy()
        if self.background_top is None:
            return np.broadcast_to(self.background, (h, w, 3)).copy()
        # VTK's vertical gradient: Background at the bottom, Background2 at the top.
        t = (np.arange(h, dtype=np.float64)[::-1] + 0.5) / h
        col = self.background[None, :] + t[:, None] * (self.background_top - self.background)
        return np.repeat(col[:, None, :], w, axis=1)


@dataclasses.dataclass
class Window:
    """Every renderer of a plotter's window: one :class:`Scene` per subplot.

    Attributes
    ----------
    scenes : list of Scene
        In the window's drawing order (later ones on top where viewports overlap),
        each with its :attr:`Scene.viewport` and :attr:`Scene.window_size`.
    size : tuple of int
        ``(width, height)`` of the window in pixels.
    renderers : list
        The ``vtkRenderer`` of each scene (for the GL passes).

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight.plots.scene import Window
    >>> pl = pv.Plotter(off_screen=True, shape=(1, 2), window_size=(80, 40))
    >>> _ = pl.add_mesh(pv.Sphere())
    >>> pl.subplot(0, 1)
    >>> _ = pl.add_mesh(pv.Cube())
    >>> [s.window_size for s in Window.from_plotter(pl).scenes]
    [(40, 40), (40, 40)]
    """

    scenes: list[Scene]
    size: tuple[int, int]
    renderers: list[Any] = dataclasses.field(default_factory=list, repr=False)

    @classmethod
    def from_plotter(cls, plotter: Any, *, interpolation: str | None = None) -> Window:
        """Extract every renderer of ``plotter`` (its subplots, in drawing order).

        Renderers of the render window that are not the plotter's (the axes widget,
        PyVista's border and background renderers) are drawn by the GL pipeline
        (:mod:`vislight.plots.overlays`). A window with nothing to trace (a volume, text
        or a background alone) gives scenes that are :attr:`Scene.is_empty`: the GL
        layers then draw all of it.

        Raises
        ------
        TypeError
            If ``plotter`` is not a PyVista plotter.
        """
        _check_plotter(plotter)
        if getattr(plotter, "_first_time", False) and hasattr(plotter, "_on_first_render_request"):
            # What PyVista does before its first screenshot places the cameras (the figure
            # traced is the figure PyVista would show); its GL render is left to the layers
            # that need one (vislight.plots.overlays): the data come from the mappers.
            # PyVista's own first screenshot or show() still renders (and finds the cameras
            # placed): its first-time flag is left as it was.
            plotter._on_first_render_request()
            plotter._first_time = True
        size = tuple(int(v) for v in plotter.window_size)
        mine = {id(r): r for r in plotter.renderers}
        scenes, rens = [], []
        coll = plotter.ren_win.GetRenderers()
        coll.InitTraversal()
        for _ in range(coll.GetNumberOfItems()):
            ren = coll.GetNextItem()
            if id(ren) not in mine or not ren.GetDraw():
                continue
            scenes.append(Scene.from_renderer(ren, size, interpolation=interpolation))
            rens.append(ren)
        return cls(scenes, size, rens)  # type: ignore[arg-type]

    def pixel_box(self, index: int, scale: int = 1) -> tuple[int, int, int, int]:
        """``(x0, y0, w, h)`` of scene ``index`` in the window image, rows from the top.

        VTK rounds viewport corners to pixels as ``vtkViewport::GetTiledSize`` does;
        the same corners here, times ``scale``.
        """
        W, H = self.size
        x0, y0, w, h = _viewport_pixels(self.scenes[index].viewport, W, H)
        w, h = max(1, w), max(1, h)
        return x0 * scale, (H - y0 - h) * scale, w * scale, h * scale


def _viewport_pixels(vp: tuple, width: int, height: int) -> tuple[int, int, int, int]:
    """``(x0, y0, w, h)`` of a normalised viewport, rows from the bottom, rounded as
    ``vtkViewport::GetTiledSizeAndOrigin`` rounds (``int(x + 0.5)`` per corner)."""
    x0 = int(np.floor(vp[0] * width + 0.5))
    y0 = int(np.floor(vp[1] * height + 0.5))
    x1 = int(np.floor(vp[2] * width + 0.5))
    y1 = int(np.floor(vp[3] * height + 0.5))
    return x0, y0, x1 - x0, y1 - y0


def _check_plotter(plotter: Any) -> None:
    if not hasattr(plotter, "renderer") or not hasattr(plotter, "window_size"):
        raise TypeError(f"plotter must be a pyvista.Plotter, got {type(plotter).__name__}")


def _traceable(prop: Any) -> bool:
    """An actor whose data the tracer reads: a vtkActor with a (composite) polydata or
    dataset mapper. Volumes, image slices, assemblies and glyph mappers are not."""
    if not prop.IsA("vtkActor") or prop.IsA("vtkAssembly"):
        return False
    mapper = prop.GetMapper()
    if mapper is None:
        return False
    if mapper.IsA("vtkGlyph3DMapper") or mapper.IsA("vtkPointGaussianMapper"):
        return False
    return bool(mapper.IsA("vtkPolyDataMapper") or mapper.IsA("vtkDataSetMapper"))


def _extract_actor(actor: Any, *, interpolation: str, pixel: float = 1.0) -> tuple | None:
    """One actor's traced parts ``(mesh, points, tubes, gl)`` (no camera: no culling, points
    as spheres or discs), or ``None`` if it shows none; a composite dataset's visible
    blocks' triangles as one mesh (the shadow casters' geometry)."""
    parts = _extract_parts(actor, interpolation=interpolation, pixel=pixel)
    if not parts:
        return None
    meshes = [p[0] for p in parts if p[0] is not None]
    if len(parts) == 1 or len(meshes) < 2:
        return (meshes[0] if meshes else None, *parts[0][1:])
    offsets = np.cumsum([0] + [m.points.shape[0] for m in meshes])
    merged = dataclasses.replace(
        meshes[0],
        points=np.concatenate([m.points for m in meshes]),
        triangles=np.concatenate([m.triangles + o for m, o in zip(meshes, offsets, strict=False)]),
        normals=np.concatenate([m.normals for m in meshes]),
        face_normals=np.concatenate([m.face_normals for m in meshes]),
        point_colors=None,
        cell_colors=None,
        point_scalars=None,
        point_alpha=None,
        cell_alpha=None,
        color_tcoords=None,
        color_texture=None,
        tcoords=None,
        texture=None,
        flat=any(m.flat for m in meshes),
    )
    return merged, parts[0][1], parts[0][2], any(p[3] for p in parts)


def _extract_parts(
    actor: Any,
    *,
    interpolation: str,
    pixel: float = 1.0,
    camera: Camera | None = None,
    height: int = 1,
) -> list[tuple]:
    """One actor's traced parts, one ``(mesh, points, tubes, gl)`` per dataset it draws
    (a composite dataset's visible blocks, else its one dataset; none where it shows
    nothing).

    ``mesh``: its triangles (surface representation); ``points``: its vertex cells, or
    every point in the points representation; ``tubes``: its line cells (or a
    wireframe's edges) when drawn as tubes; ``gl``: whether something of it is left to
    the GL pipeline (plain lines and wireframes keep their pixel width there).
    """
    import pyvista as pv

    mapper = actor.GetMapper()
    prop = actor.GetProperty()
    if mapper is None or prop is None:
        return []
    mapper.Update()
    data = mapper.GetInputDataObject(0, 0)
    if data is None:
        return []
    name = _actor_name(actor)
    # PyVista names every unnamed array it wraps ("Unnamed_<i>"), the plot's own arrays
    # too (the copies below share them), and a renamed array is no longer its data's
    # active scalars: PyVista's unnamed opacity arrays then drew opaque in GL, in the GL
    # layers and in the plot after tracing (test_opacity_by_array_direct). The names are
    # given back.
    unnamed = _unnamed_arrays(data)
    try:
        if data.IsA("vtkMultiBlockDataSet"):
            leaves = _blocks(mapper, data, name)
        else:
            leaves = [(data, name, None, None)]
        out = []
        for ds, leaf_name, color, opacity in leaves:
            parts = _extract_data(
                actor, pv.wrap(ds), leaf_name, interpolation, pixel, camera, height, color, opacity
            )
            if parts is not None:
                out.append(parts)
    finally:
        for array, old in unnamed:
            if array.GetName() != old:
                array.SetName(old)
    return out


def _unnamed_arrays(data: Any) -> list[tuple[Any, Any]]:
    """``(array, its name)`` for each array of ``data`` without a name (every block)."""
    from vtkmodules.vtkCommonDataModel import vtkDataObjectTreeIterator

    leaves = [data]
    if data.IsA("vtkDataObjectTree"):
        leaves = []
        it = vtkDataObjectTreeIterator()
        it.SetDataSet(data)
        it.InitTraversal()
        while not it.IsDoneWithTraversal():
            leaves.append(it.GetCurrentDataObject())
            it.GoToNextItem()
    out = []
    for leaf in leaves:
        for get in ("GetPointData", "GetCellData", "GetFieldData"):
            attrs = getattr(leaf, get, lambda: None)()
            for i in range(attrs.GetNumberOfArrays() if attrs is not None else 0):
                array = attrs.GetAbstractArray(i)
                if array is not None and not array.GetName():
                    out.append((array, array.GetName()))
    return out


def _blocks(mapper: Any, data: Any, name: str) -> list[tuple]:
    """The visible leaves of a composite dataset as the composite mapper draws them:
    ``(dataset, name, colour or None, opacity or None)`` per leaf, each block's colour,
    opacity and visibility from the mapper's block attributes (``mapper.block_attr``),
    a block without its own taking its parent's (as ``vtkCompositePolyDataMapper``)."""
    attrs = (
        mapper.GetCompositeDataDisplayAttributes()
        if hasattr(mapper, "GetCompositeDataDisplayAttributes")
        else None
    )
    out: list[tuple] = []

    def walk(obj: Any, index: int, visible: bool, color: Any, opacity: Any) -> int:
        if attrs is not None and obj is not None:
            if attrs.HasBlockVisibility(obj):
                visible = bool(attrs.GetBlockVisibility(obj))
            if attrs.HasBlockColor(obj):
                color = np.array(attrs.GetBlockColor(obj), dtype=np.float64)
            if attrs.HasBlockOpacity(obj):
                opacity = float(attrs.GetBlockOpacity(obj))
        if obj is not None and obj.IsA("vtkMultiBlockDataSet"):
            nxt = index + 1
            for i in range(obj.GetNumberOfBlocks()):
                nxt = walk(obj.GetBlock(i), nxt, visible, color, opacity)
            return nxt
        if obj is not None and visible and obj.IsA("vtkDataSet") and obj.GetNumberOfPoints():
            out.append((obj, f"{name} block {index}", color, opacity))
        return index + 1

    walk(data, 0, True, None, None)
    return out


def _extract_data(
    actor: Any,
    ds: Any,
    name: str,
    interpolation: str,
    pixel: float,
    camera: Camera | None,
    height: int = 1,
    color: NDArray | None = None,
    opacity: float | None = None,
) -> tuple | None:
    """The traced parts of one dataset ``ds`` drawn by ``actor`` (a composite block's
    ``color`` and ``opacity`` replacing the property's), or ``None`` if it shows none."""
    import pyvista as pv

    mapper = actor.GetMapper()
    prop = actor.GetProperty()
    if ds.n_points == 0:
        return None
    # A shallow copy made through VTK: a composite block VTK created can be a PyVista
    # object whose __init__ never ran (PyVista's classes override VTK's), and PyVista's
    # copy() then fails reading its metadata.
    copy = type(ds)()
    copy.ShallowCopy(ds)
    ds = copy
    lut = _map_colors(ds, mapper)
    if _RGB not in ds.point_data and _RGB not in ds.cell_data:
        fill = _missing_scalars_color(ds, mapper) if color is None else color
        if fill is not None:
            ds.point_data[_RGB] = np.tile(np.asarray(fill[:3], np.float64), (ds.n_points, 1))
            if len(fill) > 3 and fill[3] < 1:
                ds.point_data[_ALPHA] = np.full(ds.n_points, float(fill[3]))
    M = np.array(
        [[actor.GetMatrix().GetElement(i, j) for j in range(4)] for i in range(4)], dtype=float
    )
    rep = prop.GetRepresentation()  # 0 points, 1 wireframe, 2 surface
    mesh = pts = tubes = None
    gl = False
    if rep == 0:
        pts = _points(ds, np.arange(ds.n_points), actor, M, pixel, name, camera, height)
    else:
        poly = ds if isinstance(ds, pv.PolyData) else None
        if rep == 2:
            if poly is None or poly.n_faces or poly.n_strips:
                mesh = _surface(ds, actor, M, interpolation, lut, name, camera)
            if poly is not None and poly.n_verts:
                ids = _cell_points(poly.GetVerts())
                pts = _points(ds, ids, actor, M, pixel, name, camera, height)
            lines = poly.GetLines() if poly is not None and poly.n_lines else None
            line_ds = poly
        else:  # wireframe: the polygons' edges (VTK draws edges, not triangles)
            edges = ds.extract_all_edges()
            lines = edges.GetLines() if edges.n_lines else None
            line_ds = edges
        if lines is not None:
            if prop.GetRenderLinesAsTubes():
                tubes = _tubes(line_ds, lines, actor, M, pixel, name)
            else:
                gl = True
    if opacity is not None:
        for part in (mesh, pts, tubes):
            if part is not None:
                part.opacity = opacity
    if mesh is None and pts is None and tubes is None and not gl:
        return None
    return mesh, pts, tubes, gl


def _missing_scalars_color(ds: Any, mapper: Any) -> NDArray | None:
    """The lookup table's NaN colour (RGBA) for a block without the mapped array, where
    the mapper colours missing arrays with it (``color_missing_with_nan=True``)."""
    if not (
        mapper.GetScalarVisibility()
        and hasattr(mapper, "GetColorMissingArraysWithNanColor")
        and mapper.GetColorMissingArraysWithNanColor()
    ):
        return None
    lut = mapper.GetLookupTable()
    if lut is None or not hasattr(lut, "GetNanColor"):
        return None
    return np.array(lut.GetNanColor(), dtype=np.float64)


def _map_colors(ds: Any, mapper: Any) -> Any:
    """Scalar colours as VTK maps them (``vtkMapper::MapScalars``) into ``_RGB`` arrays;
    where the scalars are interpolated before mapping, returns ``(lookup table, colour
    texture or None)`` (:func:`_color_texture`), else ``None``."""
    from vtkmodules.vtkCommonCore import reference
    from vtkmodules.vtkRenderingCore import vtkAbstractMapper

    if not mapper.GetScalarVisibility():
        return None
    data = ds
    cell_flag = reference(0)
    scalars = vtkAbstractMapper.GetAbstractScalars(
        data,
        mapper.GetScalarMode(),
        mapper.GetArrayAccessMode(),
        mapper.GetArrayId(),
        mapper.GetArrayName(),
        cell_flag,
    )
    if scalars is None:
        return None
    interp = mapper.GetInterpolateScalarsBeforeMapping()
    mapper.InterpolateScalarsBeforeMappingOff()
    try:
        colors = mapper.MapScalars(data, 1.0)
    finally:
        mapper.SetInterpolateScalarsBeforeMapping(interp)
    if colors is None:
        return None
    from vtkmodules.util.numpy_support import vtk_to_numpy

    rgba = vtk_to_numpy(colors)
    rgb = rgba[:, :3].astype(np.float64) / 255.0
    # The mapped alpha (an opacity transfer function, opacity="linear", an opacity
    # array): VTK blends each fragment with it, times the property's opacity.
    alpha = rgba[:, 3].astype(np.float64) / 255.0 if rgba.shape[1] == 4 else None
    if alpha is not None and alpha.min() >= 1.0:
        alpha = None
    if int(cell_flag) == 1:
        ds.cell_data[_RGB] = rgb
        if alpha is not None:
            ds.cell_data[_ALPHA] = alpha
    elif int(cell_flag) == 0:
        ds.point_data[_RGB] = rgb
        if alpha is not None:
            ds.point_data[_ALPHA] = alpha
        if interp and _maps_through_lut(mapper.GetColorMode(), scalars.GetDataType()):
            texture = _color_texture(ds, mapper)
            if texture is not None:
                if scalars.GetNumberOfComponents() == 1:
                    ds.point_data[_SCALAR] = vtk_to_numpy(scalars).astype(np.float64)
                return mapper.GetLookupTable(), texture
            if scalars.GetNumberOfComponents() == 1:
                ds.point_data[_SCALAR] = vtk_to_numpy(scalars).astype(np.float64)
                return mapper.GetLookupTable(), None
    return None


def _color_texture(ds: Any, mapper: Any) -> NDArray | None:
    """VTK's colour texture for scalars interpolated before mapping, its coordinates per
    point put into ``ds`` (``_CTC``); ``None`` where VTK colours the vertices instead.

    A fresh mapper with the actor's mapper's colouring settings maps ``ds``'s scalars
    (``vtkMapper::MapScalars`` with ``InterpolateScalarsBeforeMapping``): VTK decides
    whether it colours by texture (``CanUseTextureMapForColoring``) and makes the
    coordinates (``MapScalarsToTexture``: a log scale's coordinates in log space, NaN at
    ``t = 1``) and the texture (the table over its range padded by one texel each side
    for the below- and above-range colours; a second row of NaN colour) exactly as it
    does for the picture. A fresh mapper: VTK's own caches these by its input's time.
    """
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkRenderingCore import vtkPolyDataMapper

    fresh = vtkPolyDataMapper()
    fresh.ShallowCopy(mapper)
    fresh.SetInterpolateScalarsBeforeMapping(True)
    if fresh.MapScalars(ds, 1.0) is not None:
        return None
    coords, image = fresh.GetColorCoordinates(), fresh.GetColorTextureMap()
    if coords is None or image is None or coords.GetNumberOfTuples() != ds.n_points:
        return None
    nx, ny, _ = image.GetDimensions()
    texels = vtk_to_numpy(image.GetPointData().GetScalars()).astype(np.float64) / 255.0
    if texels.shape[1] == 3:
        texels = np.concatenate([texels, np.ones((texels.shape[0], 1))], axis=1)
    elif texels.shape[1] != 4:
        return None  # luminance textures: VTK's lookup tables give RGBA
    ds.point_data[_CTC] = vtk_to_numpy(coords).astype(np.float64)[:, :2]
    return texels.reshape(ny, nx, 4)


def _world(points: NDArray, M: NDArray) -> NDArray:
    pts = np.array(points, dtype=np.float64)  # a copy: the scene is a snapshot
    if not np.array_equal(M, np.eye(4)):
        pts = pts @ M[:3, :3].T + M[:3, 3]
    return pts


def _cell_points(cells: Any) -> NDArray[np.int64]:
    """All point ids of a vtkCellArray, in order."""
    from vtkmodules.util.numpy_support import vtk_to_numpy

    return vtk_to_numpy(cells.GetConnectivityArray()).astype(np.int64)


def _scale_of(M: NDArray) -> float:
    """The actor matrix's mean scale (radii are in world units, not scaled by it)."""
    return float(np.cbrt(abs(np.linalg.det(M[:3, :3])))) or 1.0


def _points(
    ds: Any,
    ids: NDArray,
    actor: Any,
    M: NDArray,
    pixel: float,
    name: str,
    camera: Camera | None = None,
    window_height: int = 1,
):
    """Points ``ids`` of ``ds``: :class:`ScenePoints` spheres where the actor renders
    points as spheres, else (with ``camera``) VTK's screen-space squares as a
    :class:`SceneMesh` (:func:`_squares`)."""
    prop = actor.GetProperty()
    size = float(prop.GetPointSize())
    ids, times = _drawn_points(ds, ids, prop)
    if ids.size == 0:
        return None
    colors = None
    if _RGB in ds.point_data:
        colors = np.asarray(ds.point_data[_RGB])[ids]
    elif _RGB in ds.cell_data:
        warnings.warn(
            f"{name}: cell scalars on points are traced with the actor's colour",
            ApproximationWarning,
            stacklevel=4,
        )
    if camera is not None and not prop.GetRenderPointsAsSpheres():
        return _squares(ds, ids, actor, M, name, camera, window_height, colors, times)
    opacity = float(prop.GetOpacity())
    alphas = _repeated_alpha(ds, ids, times, opacity)
    if alphas is not None:
        opacity = 1.0
    centers = _world(np.asarray(ds.points)[ids], M)
    radius: float | NDArray = 0.5 * size * pixel
    impostor = camera is not None and bool(prop.GetRenderPointsAsSpheres())
    if impostor:  # the sphere's outline holds the sprite's disc (a little larger)
        radius = radius * _SPRITE_MARGIN
    if camera is not None and not camera.parallel_projection:
        # VTK's sphere impostors are P pixels across at any depth: the radius at each
        # point's depth z along the view (the focal distance's pixel scaled by z / d).
        z = (centers - camera.position[None, :]) @ camera.direction
        d = float(np.linalg.norm(camera.focal_point - camera.position))
        front = z > 0
        if not front.any():
            return None
        if not front.all():
            centers, z = centers[front], z[front]
            colors = None if colors is None else colors[front]
            alphas = None if alphas is None else alphas[front]
        radius = 0.5 * size * pixel * z / d
        if impostor:
            # VTK's sprite is a disc of P pixels in the image; the outline of a sphere
            # of radius r seen at distance D off the view axis is as wide as that disc
            # only for the radius r D / z (and wider in the radial direction): the camera
            # rays outside the disc pass through (:meth:`SurfaceShading._impostor_hits`)
            dist = np.linalg.norm(centers - camera.position[None, :], axis=1)
            radius = radius * _SPRITE_MARGIN * dist / z
    if impostor and (opacity < 1.0 or alphas is not None):
        warnings.warn(
            f"{name}: translucent sphere points: where their sprites cross a surface or each "
            "other, a true sphere's depth decides what lies in front, not VTK's sprite depth "
            "(the centre's less n_z r per fragment): a few pixels there differ",
            ApproximationWarning,
            stacklevel=4,
        )
    return ScenePoints(
        centers=centers,
        radius=radius,
        spheres=bool(prop.GetRenderPointsAsSpheres()),
        material=get_material(actor),
        colors=colors,
        opacity=opacity,
        lighting=bool(prop.GetLighting()),
        name=name,
        point_size=size,
        casts_shadows=get_casts_shadows(actor),
        alphas=alphas,
        impostor=impostor,
    )


def _drawn_points(ds: Any, ids: NDArray, prop: Any) -> tuple[NDArray, NDArray]:
    """The distinct points GL draws of ``ids`` and how many times each: in the points
    representation VTK draws every cell's points (``vtkOpenGLIndexBufferObject``'s
    point index buffers of the verts, lines, polygons and strips), a point once per cell
    it belongs to, and no point outside a cell; otherwise the vertex cells' ``ids``."""
    if prop.GetRepresentation() == 0 and hasattr(ds, "GetPolys"):
        cells = [ds.GetVerts(), ds.GetLines(), ds.GetPolys(), ds.GetStrips()]
        parts = [_cell_points(c) for c in cells if c is not None and c.GetNumberOfCells()]
        ids = np.concatenate(parts) if parts else np.zeros(0, dtype=np.int64)
    uniq, times = np.unique(np.asarray(ids, dtype=np.int64), return_counts=True)
    return uniq, times


def _repeated_alpha(ds: Any, ids: NDArray, times: NDArray, opacity: float) -> NDArray | None:
    """The opacity per point of points drawn ``times`` over themselves (``None`` where it
    is the actor's one ``opacity``): ``n`` layers of ``a`` (the mapped alpha times the
    opacity) blend as one of ``1 - (1 - a)^n`` (the same colour each time)."""
    a = (
        np.asarray(ds.point_data[_ALPHA], np.float64)[ids] * opacity
        if _ALPHA in ds.point_data
        else None
    )
    if a is None and (opacity >= 1.0 or times.max(initial=1) <= 1):
        return None
    if a is None:
        a = np.full(ids.shape[0], opacity)
    return 1.0 - (1.0 - np.clip(a, 0.0, 1.0)) ** times


def _squares(
    ds: Any,
    ids: NDArray,
    actor: Any,
    M: NDArray,
    name: str,
    camera: Camera,
    window_height: int,
    colors: NDArray | None,
    times: NDArray | None = None,
) -> SceneMesh | None:
    """Plain points as VTK draws them: squares of ``point_size`` pixels on screen.

    Each point becomes a square facing the camera (two triangles) in the plane through
    it parallel to the image: with the camera's pixel grid known
    (:attr:`Camera.viewport_size`) the very pixels GL fills (:func:`_pixel_squares`),
    else a side of ``P`` pixels at its depth ``z`` along the view,
    ``P * 2 z tan(view_angle / 2) / H`` (perspective), ``P * 2 parallel_scale / H``
    (parallel).
    Lit as VTK lights points: only with point normals and an interpolation other than
    flat, else unlit (``R_a + R_d``, as VTK draws points without normals).
    """
    prop = actor.GetProperty()
    size = float(prop.GetPointSize())
    centers = _world(np.asarray(ds.points)[ids], M)
    right, up, fwd = camera.basis()
    z = (centers - camera.position[None, :]) @ fwd
    front = np.ones(centers.shape[0], dtype=bool) if camera.parallel_projection else z > 0
    ok = front & np.isfinite(centers).all(axis=1)  # behind the eye: GL clips it
    if not ok.any():
        return None
    centers, z, ids = centers[ok], z[ok], ids[ok]
    if camera.viewport_size is not None:
        corners = _pixel_squares(centers, z, size, camera)
    else:  # no pixel grid known: a square of P pixels centred on the point
        if camera.parallel_projection:
            half = np.full(centers.shape[0], size * camera.parallel_scale / window_height)
        else:
            t = np.tan(np.radians(camera.view_angle) / 2.0)
            half = size * z * t / window_height
        half = half[:, None]
        corners = np.stack(
            [
                centers - half * right - half * up,
                centers + half * right - half * up,
                centers + half * right + half * up,
                centers - half * right + half * up,
            ],
            axis=1,
        ).reshape(-1, 3)
    base = 4 * np.arange(centers.shape[0], dtype=np.int64)[:, None]
    tris = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]], axis=0)
    n_obj = ds.point_data.active_normals
    lit = bool(prop.GetLighting()) and prop.GetInterpolation() != 0 and n_obj is not None
    if lit:
        n = np.asarray(n_obj, dtype=np.float64)[ids]
        if not np.array_equal(M, np.eye(4)):
            n = transform_normals(M[:3, :3], n)
        nl = np.linalg.norm(n, axis=1, keepdims=True)
        normals = np.repeat(np.divide(n, nl, out=np.zeros_like(n), where=nl > 0), 4, axis=0)
    else:
        normals = np.zeros_like(corners)
    pc = None if colors is None else np.repeat(colors[ok], 4, axis=0)
    opacity = float(prop.GetOpacity())
    times = np.ones(ids.shape[0], np.int64) if times is None else times[ok]
    pa = _repeated_alpha(ds, ids, times, opacity)
    if pa is not None:
        pa, opacity = np.repeat(pa, 4, axis=0), 1.0
    return SceneMesh(
        points=corners,
        triangles=tris,
        normals=normals,
        face_normals=np.tile(-fwd, (tris.shape[0], 1)),
        material=get_material(actor),
        point_colors=pc,
        opacity=opacity,
        lighting=lit,
        name=f"{name} points",
        flat=not lit,
        point_alpha=pa,
    )


#: How much larger than VTK's sprite a sphere point's traced sphere is (its outline holds
#: the sprite's disc; the rays outside the disc pass through).
_SPRITE_MARGIN = 1.001

#: llvmpipe's sub-pixel precision: window positions snap to 1/256 pixel
#: (``FIXED_ORDER`` 8 of ``lp_setup_point.c``).
_SUBPIXEL = 256.0


def _pixel_squares(centers: NDArray, z: NDArray, size: float, camera: Camera) -> NDArray:
    """The corners ``(4 N, 3)`` of the squares of pixels GL fills for points of ``size``.

    As Mesa's llvmpipe rasterises a point (``lp_setup_point.c``, non-legacy points): the
    window position ``X`` (pixel centres at ``k + 1/2``) snapped to 1/256 of a pixel
    after the half-pixel offset, ``s = rint(256 (X - 1/2)) / 256``, the width
    ``P = max(1, rint(256 P) / 256)``, and pixel ``k`` filled where ``s - P/2 <= k <
    s + P/2`` (left and bottom edges in, right and top out), in ``x`` and in ``y``
    (window ``y`` up). Each square's edges are put on the pixel boundaries ``k0`` and
    ``k1`` of that range, in the plane through the point parallel to the image, so the
    camera rays through pixel centres hit exactly the pixels GL fills.
    """
    w, h = camera.viewport_size  # type: ignore[misc]
    right, up, fwd = camera.basis()
    rel = centers - camera.position[None, :]
    aspect = w / h
    if camera.parallel_projection:
        sx = np.full(z.shape, camera.parallel_scale * aspect)
        sy = np.full(z.shape, camera.parallel_scale)
    else:
        t = np.tan(np.radians(camera.view_angle) / 2.0)
        sx, sy = z * t * aspect, z * t
    p = max(1.0, np.rint(size * _SUBPIXEL) / _SUBPIXEL)
    edges = []
    for axis, extent, n in ((right, sx, w), (up, sy, h)):
        ndc = (rel @ axis) / extent
        win = (ndc + 1.0) * 0.5 * n
        s = np.rint((win - 0.5) * _SUBPIXEL) / _SUBPIXEL
        k0, k1 = np.ceil(s - p / 2), np.ceil(s + p / 2)
        # the pixel boundaries k0 and k1 back in the point's plane, as offsets along axis
        edges.append(((2.0 * k0 / n - 1.0) * extent, (2.0 * k1 / n - 1.0) * extent))
    (x0, x1), (y0, y1) = edges
    base = camera.position[None, :] + z[:, None] * fwd[None, :]
    corners = np.stack(
        [
            base + x0[:, None] * right + y0[:, None] * up,
            base + x1[:, None] * right + y0[:, None] * up,
            base + x1[:, None] * right + y1[:, None] * up,
            base + x0[:, None] * right + y1[:, None] * up,
        ],
        axis=1,
    )
    return corners.reshape(-1, 3)


def _tubes(ds: Any, lines: Any, actor: Any, M: NDArray, pixel: float, name: str):
    from vtkmodules.util.numpy_support import vtk_to_numpy

    prop = actor.GetProperty()
    conn = vtk_to_numpy(lines.GetConnectivityArray()).astype(np.int64)
    offs = vtk_to_numpy(lines.GetOffsetsArray()).astype(np.int64)
    if conn.size < 2:
        return None
    # Consecutive ids of one polyline form a segment; pairs across cells do not.
    start = np.arange(conn.size - 1)
    last = np.zeros(conn.size, dtype=bool)
    last[offs[1:] - 1] = True
    seg = np.column_stack([conn[:-1], conn[1:]])[~last[start]]
    seg = seg[seg[:, 0] != seg[:, 1]]
    if seg.shape[0] == 0:
        return None
    colors = np.asarray(ds.point_data[_RGB]) if _RGB in ds.point_data else None
    width = float(prop.GetLineWidth())
    return SceneTubes(
        points=_world(np.asarray(ds.points), M),
        segments=seg,
        radius=0.5 * width * pixel,
        material=get_material(actor),
        colors=colors,
        opacity=float(prop.GetOpacity()),
        lighting=bool(prop.GetLighting()),
        name=name,
        line_width=width,
        casts_shadows=get_casts_shadows(actor),
    )


def _surface(
    ds: Any,
    actor: Any,
    M: NDArray,
    interpolation: str,
    lut: Any,
    name: str,
    camera: Camera | None = None,
):
    """The triangulated world-space surface of ``ds`` as a SceneMesh (or ``None``).

    With ``camera``, the property's face culling (``culling="back"|"front"``) drops
    the triangles GL would cull from that view: a triangle faces the camera where its
    winding normal points to the eye (:func:`_facing_camera`)."""
    import pyvista as pv

    prop = actor.GetProperty()
    surf = ds if isinstance(ds, pv.PolyData) else ds.extract_surface(algorithm="dataset_surface")
    if surf.n_strips:
        surf = surf.triangulate()
    identity = bool(np.array_equal(M, np.eye(4)))  # the common case: skip the transforms
    # A polygon mesh seen before, unchanged (VTK's modified times): its triangles and
    # normals as extracted then (SURFACE_CACHE).
    key = _surface_key(surf, M, interpolation) if surf is ds else None
    held = _held_surface(key)
    if held is not None:
        tris, of_poly, keep, pts, fn, normals, flat = held
    else:
        # NaN/Inf points (or normals) and their cells are dropped, with a warning naming
        # the actor: one of them would make the scene's bounds NaN (docs/reliability.md).
        clean = without_nonfinite(surf, _actor_name(actor))
        if clean.n_cells == 0 or clean.GetNumberOfPolys() == 0:
            return None
        tris, of_poly = _fan_triangles(clean)
        keep = (tris[:, 0] != tris[:, 1]) | (tris[:, 0] != tris[:, 2])  # not all one vertex
        if not keep.all():
            tris = tris[keep]
        pts = _world(clean.points, M)
        fn = _face_normals(pts, tris)
        if interpolation == "flat" or clean.point_data.active_normals is None:
            normals = np.zeros_like(pts)  # unused with flat shading
            flat = True
        else:
            n_obj = np.asarray(clean.point_data.active_normals, dtype=np.float64)
            # docs/model.md, "Normals under a model-view matrix": N = (M^-1)^T
            # (nothing to do for the identity)
            normals = n_obj if identity else transform_normals(M[:3, :3], n_obj)
            nl = np.linalg.norm(normals, axis=1, keepdims=True)
            normals = np.divide(normals, nl, out=np.zeros_like(normals), where=nl > 0)
            flat = False
        if clean is surf:  # nothing dropped: kept for the next extraction
            _hold_surface(key, (tris, of_poly, keep, pts, fn, normals, flat))
        surf = clean
    back, front = bool(prop.GetBackfaceCulling()), bool(prop.GetFrontfaceCulling())
    if camera is not None and (back or front):
        facing = _facing_camera(pts, tris, fn, camera)
        shown = np.zeros_like(facing) if back and front else (facing if back else ~facing)
        shown |= ~fn.any(axis=1)  # degenerate: no face to cull (GL draws none either)
        sel = np.flatnonzero(keep)[shown]
        keep = np.zeros_like(keep)
        keep[sel] = True
        tris, fn = tris[shown], fn[shown]
        if tris.shape[0] == 0:
            return None

    pc = np.asarray(surf.point_data[_RGB]) if _RGB in surf.point_data else None
    cc = ca = None
    # Verts and lines come first in a vtkPolyData's cell order: skip their colours; each
    # polygon's colour goes to every triangle of its fan.
    faces = (surf.GetNumberOfVerts() + surf.GetNumberOfLines() + of_poly)[keep]
    if _RGB in surf.cell_data:
        cc = np.asarray(surf.cell_data[_RGB])[faces]
    if _ALPHA in surf.cell_data:
        ca = np.asarray(surf.cell_data[_ALPHA], dtype=np.float64)[faces]
    pa = np.asarray(surf.point_data[_ALPHA], np.float64) if _ALPHA in surf.point_data else None
    ps = np.asarray(surf.point_data[_SCALAR]) if _SCALAR in surf.point_data else None
    ctc = np.asarray(surf.point_data[_CTC], np.float64) if _CTC in surf.point_data else None
    table, ctex = lut if lut is not None else (None, None)
    if ctex is None:
        ctc = None
    elif pa is None and ctex[..., 3].min() < 1.0:  # texels between the points' may be
        pa = np.ones(pts.shape[0])  # translucent: the hits take the texture's alpha
    tex, tc = _texture(actor, surf, name)
    return SceneMesh(
        points=pts,
        triangles=tris,
        normals=normals,
        face_normals=fn,
        material=get_material(actor),
        point_colors=pc,
        cell_colors=cc,
        point_scalars=ps,
        lookup_table=table if ps is not None else None,
        opacity=float(prop.GetOpacity()),
        lighting=bool(prop.GetLighting()),
        name=name,
        flat=flat,
        tcoords=tc,
        texture=tex,
        casts_shadows=get_casts_shadows(actor),
        point_alpha=pa,
        cell_alpha=ca,
        color_tcoords=ctc,
        color_texture=ctex,
    )


def _fan_triangles(surf: Any) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """The polygons of ``surf`` as GL draws them: each polygon ``(p0, ..., pk)`` as the fan
    ``(p0, p_i, p_i+1)`` (``vtkOpenGLIndexBufferObject::AppendTriangleIndexBuffer``),
    and the polygon of each triangle.

    A quad's two triangles are the ones VTK's picture interpolates colours and normals
    over (``vtkTriangleFilter`` may take the other diagonal, which moves colours within
    the quad by up to half their change across it).

    Examples
    --------
    >>> import pyvista as pv
    >>> quad = pv.PolyData([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], faces=[4, 0, 1, 2, 3])
    >>> tris, of_poly = _fan_triangles(quad)
    >>> tris.tolist(), of_poly.tolist()
    ([[0, 1, 2], [0, 2, 3]], [0, 0])
    """
    from vtkmodules.util.numpy_support import vtk_to_numpy

    polys = surf.GetPolys()
    offsets = vtk_to_numpy(polys.GetOffsetsArray()).astype(np.int64)
    conn = vtk_to_numpy(polys.GetConnectivityArray()).astype(np.int64)
    sizes = np.diff(offsets)
    per = np.maximum(sizes - 2, 0)
    if per.size and (per == 1).all():  # all triangles: the connectivity as it is
        return conn.reshape(-1, 3), np.arange(per.size, dtype=np.int64)
    of_poly = np.repeat(np.arange(per.size, dtype=np.int64), per)
    first = offsets[:-1][of_poly]
    i = np.arange(of_poly.size, dtype=np.int64) - np.repeat(np.cumsum(per) - per, per) + 1
    tris = np.stack([conn[first], conn[first + i], conn[first + i + 1]], axis=1)
    return tris, of_poly


#: Surfaces of polygon meshes kept for the next extraction of the same data (``None``: off):
#: a second frame of a plot (only the camera, the lights or the materials changed)
#: takes its triangles, world points and normals from here instead of fanning,
#: transforming and normalising them again. An entry is used only while the data's
#: points, polygons and normals are the same VTK objects with the same modified times
#: (VTK's own test for drawing them again: a change made through PyVista or VTK is
#: seen, one written behind VTK's back is not, in GL either) and the actor's matrix and
#: interpolation are the same; its arrays are read-only. Turned off and on with
#: :data:`vislight.rays.embree.GEOMETRY_CACHE` by :func:`vislight.batch.keep_geometries`.
SURFACE_CACHE: collections.OrderedDict | None = collections.OrderedDict()
#: How many bytes the surfaces in :data:`SURFACE_CACHE` may hold, their arrays and the VTK
#: data they keep alive (least recently used dropped; the newest is always kept). A
#: sphere of 318k triangles holds about 40 MB.
SURFACE_CACHE_BYTES = 256 * 2**20
_SURFACE_LOCK = threading.Lock()


def _surface_key(surf: Any, M: NDArray, interpolation: str) -> tuple | None:
    """What :data:`SURFACE_CACHE` finds a surface by: its points, polygons and point
    normals (the VTK objects, held), their modified times, and the entry's name in the
    cache (their ids, the matrix, the interpolation); ``None`` where the cache is off."""
    if SURFACE_CACHE is None:
        return None
    sources = (surf.GetPoints(), surf.GetPolys(), surf.GetPointData().GetNormals())
    times = tuple(-1 if o is None else int(o.GetMTime()) for o in sources)
    ident = (*(id(o) for o in sources), M.tobytes(), interpolation == "flat")
    return sources, times, ident


def _held_surface(key: tuple | None) -> tuple | None:
    """The arrays :func:`_hold_surface` kept under ``key``, or ``None``."""
    cache = SURFACE_CACHE
    if key is None or cache is None:
        return None
    sources, times, ident = key
    with _SURFACE_LOCK:
        entry = cache.get(ident)
        if entry is None:
            return None
        held_sources, held_times, arrays, _ = entry
        if held_times != times or any(
            a is not b for a, b in zip(held_sources, sources, strict=True)
        ):
            return None
        cache.move_to_end(ident)
        return arrays


def _hold_surface(key: tuple | None, arrays: tuple) -> None:
    """Keep ``arrays`` (made read-only) under ``key`` in :data:`SURFACE_CACHE`."""
    cache = SURFACE_CACHE
    if key is None or cache is None:
        return
    sources, times, ident = key
    size = 0
    for a in arrays:
        if isinstance(a, np.ndarray):
            a.flags.writeable = False
            size += a.nbytes
    size += sum(1024 * int(o.GetActualMemorySize()) for o in sources if o is not None)
    with _SURFACE_LOCK:
        cache[ident] = (sources, times, arrays, size)
        cache.move_to_end(ident)
        while len(cache) > 1 and sum(e[3] for e in cache.values()) > SURFACE_CACHE_BYTES:
            cache.popitem(last=False)


def _facing_camera(pts: NDArray, tris: NDArray, fn: NDArray, camera: Camera) -> NDArray:
    """Per triangle, whether its winding normal ``fn`` points to the camera: towards the
    eye from the triangle's first corner (perspective), against the view direction
    (parallel). A flat triangle faces one way all over, the way GL's winding test sees
    it on screen."""
    if camera.parallel_projection:
        return fn @ -camera.direction > 0
    to_eye = camera.position[None, :] - pts[tris[:, 0]]
    return np.einsum("ij,ij->i", fn, to_eye) > 0


#: Meshes of this many triangles or more get their face normals from the compiled pass of
#: :mod:`vislight.plots._kernels` (the same values; numba's start is not worth it below).
COMPILED_MIN = 65536


def _face_normals(pts: NDArray, tris: NDArray) -> NDArray[np.float64]:
    """Unit face normals ``(p2 - p1) x (p3 - p1)`` normalised, zero for a degenerate
    triangle (docs/model.md, "Interpolation")."""
    if tris.shape[0] >= COMPILED_MIN and os.environ.get("VISLIGHT_NO_NUMBA", "") in ("", "0"):
        from vislight.plots._kernels import face_normals

        fn = np.empty((tris.shape[0], 3))
        face_normals(np.ascontiguousarray(pts), np.ascontiguousarray(tris), fn)
        return fn
    corners = np.take(pts, tris.ravel(), axis=0).reshape(-1, 3, 3)  # one gather
    e1 = corners[:, 1] - corners[:, 0]
    e2 = corners[:, 2] - corners[:, 0]
    del corners
    # faster than np.cross
    fn = np.empty_like(e1)
    fn[:, 0] = e1[:, 1] * e2[:, 2] - e1[:, 2] * e2[:, 1]
    fn[:, 1] = e1[:, 2] * e2[:, 0] - e1[:, 0] * e2[:, 2]
    fn[:, 2] = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    fl = np.sqrt(np.einsum("ij,ij->i", fn, fn))[:, None]
    np.divide(fn, fl, out=fn, where=fl > 0)
    fn[fl[:, 0] <= 0] = 0.0
    return fn


def _texture(actor: Any, surf: Any, name: str) -> tuple[Texture | None, NDArray | None]:
    """The actor's texture and the surface's texture coordinates (both or neither)."""
    prop = actor.GetProperty()
    if prop.GetNumberOfTextures():
        warnings.warn(
            f"{name}: property textures (PBR or several blended textures) are not traced",
            ApproximationWarning,
            stacklevel=4,
        )
    texture = actor.GetTexture()
    tc = surf.point_data.active_texture_coordinates
    if texture is None or tc is None:
        return None, None  # VTK draws no texture without coordinates either
    tex = Texture.from_vtk(texture, name=name)
    if not tex.opaque:
        warnings.warn(
            f"{name}: the texture's alpha is not traced (the surface keeps its opacity)",
            ApproximationWarning,
            stacklevel=4,
        )
    return tex, np.asarray(tc, dtype=np.float64)[:, :2].copy()


def _maps_through_lut(color_mode: int, data_type: int) -> bool:
    """Whether VTK maps these scalars through the lookup table (not direct colours)."""
    # VTK_COLOR_MODE_DEFAULT = 0 uses unsigned char (VTK type 3) arrays as colours.
    return color_mode == 1 or (color_mode == 0 and data_type != 3)


_actor_name = actor_name  # the one definition is in actors.py
