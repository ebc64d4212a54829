"""Teaching helpers: every formula visible, side by side, with its vectors drawn.

Not imported by ``import vislight`` (it pulls in matplotlib); use
``from vislight import teach``. Everything here works off-screen, in a
notebook (the figures are :class:`matplotlib.figure.Figure` objects, which
Jupyter shows inline) and in scripts (``fig.savefig("out.png")``).

- :func:`render` renders one panel (a mesh, or several with their materials,
  under one :class:`~vislight.Lighting`) with a chosen backend and returns the
  image; :func:`compare` renders several variants with one camera and lays
  them side by side with titles and formulas.
- :func:`point_vectors` gives ``n, l, v, r, h`` and every dot product of
  docs/model.md at one surface point; :func:`term_bars` draws each term of the sum
  (ambient, diffuse, specular, per light) as a stacked bar, computed with
  :func:`vislight.shade_terms`.
- :func:`add_vectors` draws vectors as arrows in a PyVista plotter and
  :func:`add_formula` puts a formula on it.

Backends of :func:`render`: ``"vtk"`` (VTK's built-in pipeline), ``"shader"``
(vislight's GLSL, docs/model.md per pixel), ``"raytrace"`` (vislight's ray
tracer) and ``"reference"``: :func:`vislight.shade` evaluated at the vertices
(``"gouraud"``: the colours interpolated across each face, which *is* exact
Gouraud shading of the reference) or at the face centres (``"flat"``), drawn
unlit. ``"auto"`` picks ``"shader"`` when it is installed, else ``"vtk"``.
The reference's colours are stored as 8-bit RGB, so they are clamped to
[0, 1] *before* interpolation: it is exact Gouraud where no vertex colour
exceeds 1 (a shader interpolates unclamped values and clamps per pixel).
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import math
import os
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import as_finite, as_vec3
from .lighting import Lighting
from .lights import AmbientLight, DistantLight, Light, PointLight, SpotLight
from .materials import Material
from .model import check_lights, check_model, shade, shade_terms

__all__ = [
    "BACKENDS",
    "BackendUnavailable",
    "PointVectors",
    "VECTOR_COLORS",
    "Variant",
    "add_formula",
    "add_vectors",
    "available",
    "backend_label",
    "compare",
    "default_camera",
    "example_parser",
    "finish",
    "has_display",
    "panel_figure",
    "parse_args",
    "point_vectors",
    "render",
    "run_example",
    "resolve_backend",
    "snapshot",
    "term_bars",
    "with_options",
]

#: Backends :func:`render` knows ("auto" resolves to one of the others).
BACKENDS = ("auto", "vtk", "shader", "raytrace", "reference")

#: Arrow colours of the five vectors (floats: PyVista reads int tuples as 0-255).
VECTOR_COLORS: dict[str, tuple[float, float, float]] = {
    "n": (0.12, 0.35, 0.85),
    "l": (0.95, 0.55, 0.05),
    "v": (0.10, 0.62, 0.25),
    "r": (0.85, 0.12, 0.15),
    "h": (0.55, 0.20, 0.75),
}

#: Colours of the three terms in :func:`term_bars`.
TERM_COLORS = {"ambient": "#7f8fa6", "diffuse": "#e1812c", "specular": "#f2d33c"}

_WHITE = (1.0, 1.0, 1.0)
_DEPENDENCY = {
    "shader": "vislight.renderers.shader (the GLSL backend, issue 3)",
    "raytrace": "vislight.renderers.raytrace (the ray tracer, issue 4)",
}


class BackendUnavailable(RuntimeError):
    """A backend this demo needs is not part of this installation (yet)."""


# --------------------------------------------------------------------------------------
# backends
# --------------------------------------------------------------------------------------
def available(backend: str) -> bool:
    """Whether ``backend`` can be used in this installation.

    Examples
    --------
    >>> from vislight import teach
    >>> teach.available("vtk"), teach.available("reference")
    (True, True)
    """
    _check_backend(backend)
    if backend in ("vtk", "reference", "auto"):
        return True
    try:
        _backend_module(backend)
    except BackendUnavailable:
        return False
    return True


def resolve_backend(backend: str) -> str:
    """``"auto"`` -> ``"shader"`` when installed, else ``"vtk"``; others unchanged.

    Examples
    --------
    >>> from vislight import teach
    >>> teach.resolve_backend("vtk")
    'vtk'
    """
    _check_backend(backend)
    if backend == "auto":
        return "shader" if available("shader") else "vtk"
    return backend


def _check_backend(backend: str) -> None:
    if not isinstance(backend, str) or backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")


def _backend_module(backend: str) -> Any:
    """Import the module behind ``shader``/``raytrace``; clear error when it is missing."""
    name = {"shader": "vislight.renderers.shader", "raytrace": "vislight.renderers.raytrace"}[
        backend
    ]
    try:
        return importlib.import_module(name)
    except ImportError as exc:
        raise BackendUnavailable(
            f"backend {backend!r} needs {_DEPENDENCY[backend]}, which is not available in "
            f"this installation ({type(exc).__name__}: {exc}). This demo does not fake its "
            "images with another renderer."
        ) from exc


def _raytrace_function() -> Callable[..., Any]:
    import vislight

    fn = getattr(vislight, "raytrace", None)
    if fn is None:
        module = _backend_module("raytrace")
        fn = getattr(module, "raytrace", None)
    if fn is None:
        raise BackendUnavailable(
            "backend 'raytrace' needs vislight.raytrace(plotter, lighting, ...), "
            "which this installation does not define."
        )
    return fn


# --------------------------------------------------------------------------------------
# scenes, cameras
# --------------------------------------------------------------------------------------
SceneLike = Any  # a pyvista DataSet, or a sequence of DataSet / (DataSet, Material) pairs


def _items(mesh: SceneLike, material: Material | None) -> list[tuple[Any, Material]]:
    """Normalise the scene argument into ``[(dataset, material), ...]``."""
    import pyvista as pv

    default = material if material is not None else Material()
    if not isinstance(default, Material):
        raise TypeError(f"material must be a vislight Material, got {material!r}")
    entries = [mesh] if isinstance(mesh, pv.DataSet) else mesh
    if isinstance(entries, str | bytes) or not isinstance(entries, Sequence):
        raise TypeError(
            "mesh must be a pyvista DataSet or a sequence of DataSet / (DataSet, Material), "
            f"got {type(mesh).__name__}"
        )
    out = []
    for i, entry in enumerate(entries):
        if isinstance(entry, pv.DataSet):
            out.append((entry, default))
        elif (
            isinstance(entry, tuple)
            and len(entry) == 2
            and isinstance(entry[0], pv.DataSet)
            and isinstance(entry[1], Material)
        ):
            out.append(entry)
        else:
            raise TypeError(f"mesh[{i}] must be a DataSet or (DataSet, Material), got {entry!r}")
    if not out:
        raise ValueError("mesh must hold at least one dataset, got an empty sequence")
    return out


def default_camera(
    mesh: SceneLike,
    *,
    direction: ArrayLike = (0.45, -1.0, 0.75),
    view_angle: float = 30.0,
    zoom: float = 1.25,
) -> list[tuple[float, float, float]]:
    """A camera position (PyVista's ``[position, focal point, view up]``) framing ``mesh``.

    The camera looks at the centre of the bounds from ``direction``, far enough
    for the sphere around the bounding box to fit the vertical ``view_angle``,
    then ``zoom`` times closer (the box's sphere is loose around most shapes).

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight import teach
    >>> pos, focal, up = teach.default_camera(pv.Sphere(radius=1.0), direction=(0, 0, 1))
    >>> [round(x, 2) for x in pos]
    [0.0, 0.0, 5.34]
    """
    items = _items(mesh, None)
    bounds = np.array([m.bounds for m, _ in items], dtype=float).reshape(-1, 3, 2)
    lo, hi = bounds[:, :, 0].min(0), bounds[:, :, 1].max(0)
    centre = (lo + hi) / 2.0
    radius = max(float(np.linalg.norm(hi - lo)) / 2.0, 1e-9)
    d = as_vec3(direction, "direction")
    d = d / np.linalg.norm(d)
    dist = radius / math.sin(math.radians(view_angle) / 2.0) / zoom
    pos = centre + d * dist
    up = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.99 else np.array([0.0, 1.0, 0.0])
    return [tuple(map(float, pos)), tuple(map(float, centre)), tuple(map(float, up))]


def with_options(
    lighting: Lighting,
    *,
    lights: Light | Sequence[Light] | None = None,
    model: str | None = None,
    blinn_scale: float | None = None,
    interpolation: str | None = None,
    two_sided: bool | None = None,
) -> Lighting:
    """A new :class:`~vislight.Lighting` like ``lighting`` with some options changed.

    Examples
    --------
    >>> import vislight as vl
    >>> from vislight import teach
    >>> base = vl.Lighting([vl.PointLight((0, 0, 5))])
    >>> teach.with_options(base, model="blinn-phong", blinn_scale=1.0).blinn_scale
    1.0
    """
    if not isinstance(lighting, Lighting):
        raise TypeError(f"lighting must be a vislight Lighting, got {lighting!r}")
    return Lighting(
        lighting.lights if lights is None else lights,
        model=lighting.model if model is None else model,
        blinn_scale=lighting.blinn_scale if blinn_scale is None else blinn_scale,
        interpolation=lighting.interpolation if interpolation is None else interpolation,
        two_sided=lighting.two_sided if two_sided is None else two_sided,
    )


# --------------------------------------------------------------------------------------
# rendering one panel
# --------------------------------------------------------------------------------------
def _make_plotter(size: tuple[int, int], background: Any, multi_samples: int) -> Any:
    import pyvista as pv

    pl = pv.Plotter(off_screen=True, window_size=[int(size[0]), int(size[1])])
    pl.ren_win.SetMultiSamples(int(multi_samples))
    pl.set_background(background)
    return pl


def _set_camera(pl: Any, camera: Any, view_angle: float, parallel: bool) -> None:
    pl.camera_position = camera
    pl.camera.view_angle = view_angle
    if parallel:
        pl.enable_parallel_projection()
    pl.reset_camera_clipping_range()


def _vertex_normals(mesh: Any) -> NDArray[np.float64]:
    normals = mesh.point_data.get("Normals")
    if normals is None:
        normals = mesh.compute_normals(
            point_normals=True, cell_normals=False, split_vertices=False, auto_orient_normals=False
        ).point_data["Normals"]
    return np.asarray(normals, dtype=np.float64)


def _reference_mesh(
    mesh: Any, material: Material, lighting: Lighting, eye: NDArray, view_dir: NDArray | None
) -> tuple[Any, str]:
    """The mesh carrying docs/model.md colours (``shade``) as RGB scalars; returns (mesh, name)."""
    import pyvista as pv

    from .geometry import face_normals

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


def render(
    mesh: SceneLike,
    lighting: Lighting,
    *,
    backend: str = "auto",
    material: Material | None = None,
    size: tuple[int, int] = (400, 300),
    camera: Any = None,
    view_angle: float = 30.0,
    parallel: bool = False,
    background: Any = _WHITE,
    multi_samples: int = 4,
    setup: Callable[[Any], None] | None = None,
    max_depth: int = 3,
    shadows: bool = True,
    raytrace_options: Mapping[str, Any] | None = None,
    eye: ArrayLike | None = None,
) -> NDArray[np.uint8]:
    """Render one panel off-screen and return it as an ``(H, W, 3)`` uint8 image.

    Parameters
    ----------
    mesh : pyvista.DataSet or sequence
        One dataset, or several, each optionally paired with its material:
        ``[(floor, Material(...)), (sphere, Material.preset("gold"))]``.
    lighting : Lighting
        The lights and the model options (its ``interpolation``, ``model``...).
    backend : {"auto", "vtk", "shader", "raytrace", "reference"}
        See the module docstring. A missing backend raises
        :class:`BackendUnavailable`, never a silent substitute.
    material : Material, optional
        For datasets given without one (default ``Material()``).
    size : (int, int)
        Width and height in pixels.
    camera : list, optional
        PyVista ``camera_position``; :func:`default_camera` when omitted.
    view_angle : float
        Vertical view angle in degrees.
    parallel : bool
        Parallel projection (``v`` is then constant; docs/model.md, "Notation").
    background : colour
        Float RGB.
    multi_samples : int
        MSAA samples (0 for pixel comparisons and tests).
    setup : callable, optional
        ``setup(plotter)`` after the meshes are added, before lighting: add
        arrows (:func:`add_vectors`), labels (:func:`add_formula`)... Actors
        added with ``lighting=False`` stay unlit.
    max_depth, shadows, raytrace_options
        Passed to :func:`vislight.raytrace` for ``backend="raytrace"``.
    eye : array_like, optional
        ``backend="reference"`` only: the eye the colours are computed for
        (default: the camera position). Lets a figure show, from the side,
        the colours a viewer at ``eye`` sees.

    Returns
    -------
    ndarray, shape (H, W, 3), uint8
        Linear values as the renderer wrote them (no sRGB encoding).

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> from vislight import teach
    >>> lighting = vl.Lighting([vl.PointLight((2, -3, 4))], interpolation="gouraud")
    >>> img = teach.render(pv.Sphere(), lighting, backend="reference", size=(64, 48))
    >>> img.shape, img.dtype
    ((48, 64, 3), dtype('uint8'))
    """
    from .actors import set_material

    _check_backend(backend)
    backend = resolve_backend(backend)
    if not isinstance(lighting, Lighting):
        raise TypeError(f"lighting must be a vislight Lighting, got {lighting!r}")
    items = _items(mesh, material)
    size = _check_size(size)
    if camera is None:
        camera = default_camera([m for m, _ in items], view_angle=view_angle)
    if backend == "shader":
        _backend_module("shader")
    trace = _raytrace_function() if backend == "raytrace" else None

    pl = _make_plotter(size, background, multi_samples)
    try:
        _set_camera(pl, camera, view_angle, parallel)
        if eye is not None and backend != "reference":
            raise ValueError(f"eye is for backend 'reference' only, got backend {backend!r}")
        eye = np.asarray(pl.camera.position if eye is None else as_vec3(eye, "eye"), float)
        view_dir = None
        if parallel:
            view_dir = np.asarray(pl.camera.focal_point) - eye
        for m, mat in items:
            if backend == "reference":
                ref, name = _reference_mesh(m, mat, lighting, eye, view_dir)
                pl.add_mesh(ref, scalars=name, rgb=True, lighting=False, show_scalar_bar=False)
            else:
                set_material(pl.add_mesh(m, show_scalar_bar=False), mat)
        if setup is not None:
            setup(pl)
        _set_camera(pl, camera, view_angle, parallel)
        if backend == "raytrace":
            options = dict(raytrace_options or {})
            result = trace(pl, lighting, max_depth=max_depth, shadows=shadows, **options)
            image = np.asarray(getattr(result, "image", result), dtype=np.float64)
            return _float_to_uint8(image)
        if backend in ("vtk", "shader"):
            lighting.apply(pl, backend=backend)
        pl.render()
        img = pl.screenshot(return_img=True)
        return np.ascontiguousarray(img[..., :3])
    finally:
        lighting.remove(pl)  # the lighting must not keep updating a closed plotter
        pl.close()


def snapshot(
    setup: Callable[[Any], None],
    *,
    size: tuple[int, int] = (400, 300),
    camera: Any,
    view_angle: float = 30.0,
    parallel: bool = False,
    background: Any = _WHITE,
    multi_samples: int = 4,
) -> NDArray[np.uint8]:
    """Render whatever ``setup(plotter)`` adds, with VTK's own lighting, as an image.

    For panels that are not about lighting (a scalar map, a diagram) in a
    figure of :func:`render` panels: same size, camera and background.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight import teach
    >>> cam = [(0, 0, 5), (0, 0, 0), (0, 1, 0)]
    >>> img = teach.snapshot(lambda pl: pl.add_mesh(pv.Sphere(), lighting=False),
    ...                      size=(40, 30), camera=cam)
    >>> img.shape
    (30, 40, 3)
    """
    size = _check_size(size)
    pl = _make_plotter(size, background, multi_samples)
    try:
        setup(pl)
        _set_camera(pl, camera, view_angle, parallel)
        pl.render()
        return np.ascontiguousarray(pl.screenshot(return_img=True)[..., :3])
    finally:
        pl.close()


def _float_to_uint8(image: NDArray) -> NDArray[np.uint8]:
    from .color import to_uint8

    if image.ndim != 3 or image.shape[2] not in (3, 4):
        raise ValueError(f"ray tracer image must be (H, W, 3|4), got shape {image.shape}")
    return to_uint8(image[..., :3], "linear")


def _check_size(size: Any) -> tuple[int, int]:
    try:
        w, h = (int(s) for s in size)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"size must be (width, height), got {size!r}") from exc
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise ValueError(f"size must be within 16..8192 pixels each way, got {size!r}")
    return w, h


# --------------------------------------------------------------------------------------
# side by side
# --------------------------------------------------------------------------------------
@dataclasses.dataclass
class Variant:
    """One panel of :func:`compare`: a title, a formula, and what changes.

    Every field but ``title`` defaults to the value given to :func:`compare`.

    Attributes
    ----------
    title : str
        Panel title (matplotlib mathtext allowed: ``r"$S=\\max(r\\cdot v,0)^\\alpha$"``).
    formula : str, optional
        A second line under the title, usually the formula the panel shows.
    lighting : Lighting, optional
        Replaces the lighting; ``lights``, ``model``, ``blinn_scale``,
        ``interpolation`` and ``two_sided`` then change single options of it.
    backend, material, mesh, setup, max_depth, shadows
        As in :func:`render`.
    """

    title: str = ""
    formula: str | None = None
    lighting: Lighting | None = None
    lights: Light | Sequence[Light] | None = None
    model: str | None = None
    blinn_scale: float | None = None
    interpolation: str | None = None
    two_sided: bool | None = None
    backend: str | None = None
    material: Material | None = None
    mesh: SceneLike = None
    setup: Callable[[Any], None] | None = None
    max_depth: int | None = None
    shadows: bool | None = None

    @classmethod
    def coerce(cls, value: Variant | Mapping[str, Any], index: int = 0) -> Variant:
        """A :class:`Variant` from itself or a dict of its fields (unknown keys rejected)."""
        if isinstance(value, Variant):
            return value
        if not isinstance(value, Mapping):
            raise TypeError(f"variants[{index}] must be a Variant or a dict, got {value!r}")
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(value) - known)
        if unknown:
            raise TypeError(
                f"variants[{index}] has unknown key(s) {unknown}; known: {sorted(known)}"
            )
        return cls(**value)


def compare(
    mesh: SceneLike,
    variants: Sequence[Variant | Mapping[str, Any]],
    *,
    lighting: Lighting | None = None,
    backend: str = "auto",
    material: Material | None = None,
    size: tuple[int, int] = (320, 280),
    camera: Any = None,
    view_angle: float = 30.0,
    parallel: bool = False,
    background: Any = _WHITE,
    multi_samples: int = 4,
    ncols: int | None = None,
    title: str | None = None,
    footer: str | None = None,
    below: Callable[[Any, list[NDArray]], None] | None = None,
    below_height: float = 0.8,
) -> Any:
    """Render ``variants`` of one scene with one camera and lay them side by side.

    Parameters
    ----------
    mesh : pyvista.DataSet or sequence
        As in :func:`render`; a variant may replace it.
    variants : sequence of Variant or dict
        One panel each: ``{"title": "Gouraud", "interpolation": "gouraud"}``.
    lighting : Lighting
        The common lighting (a variant may replace it or change its options).
    backend, material, size, view_angle, parallel, background, multi_samples
        Common defaults, as in :func:`render`; ``size`` is per panel.
    camera : list, optional
        One camera for every panel (the default frames the first scene).
    ncols : int, optional
        Panels per row (all in one row by default).
    title, footer : str, optional
        Figure title, and a small line at the bottom (which backend drew what).
    below : callable, optional
        ``below(ax, images)`` draws a plot under the panels (a profile, a
        curve) in an axes spanning the width; ``images`` are the panels.
    below_height : float
        Height of that plot relative to one row of panels.

    Returns
    -------
    matplotlib.figure.Figure
        Shown inline by Jupyter; ``fig.savefig("out.png")`` in a script. The
        panel images are in ``fig.vislight_images`` (a list of uint8 arrays).

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> from vislight import teach
    >>> lighting = vl.Lighting([vl.PointLight((2, -3, 4))])
    >>> fig = teach.compare(pv.Sphere(), [
    ...     {"title": "flat", "interpolation": "flat"},
    ...     {"title": "Gouraud", "interpolation": "gouraud"}],
    ...     lighting=lighting, backend="reference", size=(80, 60))
    >>> len(fig.vislight_images)
    2
    """
    if lighting is None:
        raise ValueError("lighting must be given (a vislight Lighting), got None")
    if not isinstance(lighting, Lighting):
        raise TypeError(f"lighting must be a vislight Lighting, got {lighting!r}")
    specs = [Variant.coerce(v, i) for i, v in enumerate(variants)]
    if not specs:
        raise ValueError("variants must hold at least one panel, got none")
    if camera is None:
        camera = default_camera([m for m, _ in _items(mesh, material)], view_angle=view_angle)
    images, titles, formulas = [], [], []
    for spec in specs:
        base = spec.lighting if spec.lighting is not None else lighting
        panel_lighting = with_options(
            base,
            lights=spec.lights,
            model=spec.model,
            blinn_scale=spec.blinn_scale,
            interpolation=spec.interpolation,
            two_sided=spec.two_sided,
        )
        images.append(
            render(
                spec.mesh if spec.mesh is not None else mesh,
                panel_lighting,
                backend=spec.backend or backend,
                material=spec.material if spec.material is not None else material,
                size=size,
                camera=camera,
                view_angle=view_angle,
                parallel=parallel,
                background=background,
                multi_samples=multi_samples,
                setup=spec.setup,
                max_depth=3 if spec.max_depth is None else spec.max_depth,
                shadows=True if spec.shadows is None else spec.shadows,
            )
        )
        titles.append(spec.title)
        formulas.append(spec.formula)
    return panel_figure(
        images,
        titles,
        formulas=formulas,
        ncols=ncols,
        title=title,
        footer=footer,
        below=below,
        below_height=below_height,
    )


def panel_figure(
    images: Sequence[NDArray],
    titles: Sequence[str] | None = None,
    *,
    formulas: Sequence[str | None] | None = None,
    ncols: int | None = None,
    title: str | None = None,
    footer: str | None = None,
    below: Callable[[Any, list[NDArray]], None] | None = None,
    below_height: float = 0.8,
    dpi: int = 100,
) -> Any:
    """Lay images out as titled panels in a matplotlib figure (1 image pixel = 1 pixel).

    Examples
    --------
    >>> import numpy as np
    >>> from vislight import teach
    >>> fig = teach.panel_figure([np.zeros((40, 60, 3), np.uint8)] * 2, ["a", "b"])
    >>> [round(x) for x in fig.get_size_inches() * fig.dpi]
    [120, 62]
    """
    from matplotlib.figure import Figure

    images = [np.asarray(im) for im in images]
    if not images:
        raise ValueError("images must hold at least one image, got none")
    n = len(images)
    titles = list(titles) if titles is not None else [""] * n
    formulas = list(formulas) if formulas is not None else [None] * n
    if len(titles) != n or len(formulas) != n:
        raise ValueError(
            f"titles and formulas need one entry per image ({n}), "
            f"got {len(titles)} and {len(formulas)}"
        )
    ncols = n if ncols is None else int(ncols)
    if ncols < 1:
        raise ValueError(f"ncols must be >= 1, got {ncols}")
    nrows = math.ceil(n / ncols)
    h, w = images[0].shape[:2]
    has_formula = any(f for f in formulas)
    head_px = 22 + (18 if has_formula else 0) if any(titles) or has_formula else 4
    top_px = 34 if title else 0
    foot_px = 20 if footer else 0
    below_px = int(round(below_height * h)) + 84 if below is not None else 0
    fig_w = ncols * w
    fig_h = top_px + nrows * (h + head_px) + below_px + foot_px
    fig = Figure(figsize=(fig_w / dpi, fig_h / dpi), dpi=dpi)
    fig.patch.set_facecolor("white")
    for i, (img, t, f) in enumerate(zip(images, titles, formulas, strict=True)):
        row, col = divmod(i, ncols)
        left = col * w / fig_w
        bottom = 1.0 - (top_px + row * (h + head_px) + head_px + h) / fig_h
        ax = fig.add_axes((left, bottom, w / fig_w, h / fig_h))
        ax.imshow(img, interpolation="nearest")
        ax.set_axis_off()
        x_mid = (col + 0.5) * w / fig_w
        y_top = 1.0 - (top_px + row * (h + head_px) + 3) / fig_h
        if t:
            size_t = _fit(t, w, 10.5, 0.64, dpi)
            fig.text(x_mid, y_top, t, ha="center", va="top", fontsize=size_t, weight="bold")
        if f:
            y_f = y_top - (20 if t else 0) / fig_h
            size_f = _fit(f, w, 9.0, 0.56, dpi)
            fig.text(x_mid, y_f, f, ha="center", va="top", fontsize=size_f, color="0.2")
    if title:
        fig.text(0.5, 1.0 - 8 / fig_h, title, ha="center", va="top", fontsize=13, weight="bold")
    if below is not None:
        bottom = (foot_px + 50) / fig_h
        height = (below_px - 84) / fig_h
        ax = fig.add_axes((64 / fig_w, bottom, 1.0 - 84 / fig_w, height))
        below(ax, images)
    if footer:
        fig.text(0.5, 4 / fig_h, footer, ha="center", va="bottom", fontsize=8, color="0.35")
    fig.vislight_images = images
    fig._repr_png_ = lambda: _figure_png(fig)  # Jupyter shows it even without pyplot
    return fig


def _fit(text: str, width_px: int, size: float, em: float, dpi: int) -> float:
    """A font size <= ``size`` at which ``text`` fits ``width_px`` (``em``: mean glyph width)."""
    need = len(text) * em * size * dpi / 72.0
    room = max(width_px - 10, 1)
    return size if need <= room else max(6.0, size * room / need)


def _figure_png(fig: Any) -> bytes:
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=fig.dpi, facecolor="white")
    return buf.getvalue()


# --------------------------------------------------------------------------------------
# the vectors of one point
# --------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class PointVectors:
    """The vectors and factors of docs/model.md at one surface point for one light.

    Attributes
    ----------
    point, n, l, v, r, h : ndarray, shape (3,)
        ``n`` the unit normal, ``l`` towards the light, ``v`` towards the
        viewer, ``r = 2 (n.l) n - l``, ``h = normalize(v + l)``. A vector
        docs/model.md leaves undefined (zero normal, light at the point, ``v + l = 0``)
        is zero.
    n_dot_l, r_dot_v, n_dot_h, u_dot_minus_l : float
        The dot products (``u_dot_minus_l`` is ``cos(theta)`` of a spotlight, else NaN).
    distance : float
        ``d = |q - p|`` (``inf`` for a distant light).
    f_att, f_spot : float
        ``1/(a + b d + c d^2)`` and ``cos(theta)^e`` inside the cone (else 0).
    light : Light
    """

    point: NDArray[np.float64]
    n: NDArray[np.float64]
    l: NDArray[np.float64]  # noqa: E741 - the name in docs/model.md, "Notation"
    v: NDArray[np.float64]
    r: NDArray[np.float64]
    h: NDArray[np.float64]
    n_dot_l: float
    r_dot_v: float
    n_dot_h: float
    u_dot_minus_l: float
    distance: float
    f_att: float
    f_spot: float
    light: Light

    def specular_factor(
        self, shininess: float, model: str = "phong", blinn_scale: float = 4.0
    ) -> float:
        """``S``: ``max(r.v, 0)^alpha`` or ``max(n.h, 0)^(k alpha)``.

        docs/model.md, "The colour of a point".

        0 where ``n.l <= 0`` and where ``v + l = 0`` (Blinn-Phong); 1 for a zero exponent.
        """
        model = check_model(model)
        if self.n_dot_l <= 0:
            return 0.0
        if model == "phong":
            base, expo = max(self.r_dot_v, 0.0), shininess
        else:
            if not np.any(self.h):
                return 0.0
            base, expo = max(self.n_dot_h, 0.0), blinn_scale * shininess
        return 1.0 if expo == 0 else float(base**expo)

    def dots(self) -> dict[str, float]:
        """The dot products and factors, by name (for printing)."""
        out = {"n.l": self.n_dot_l, "r.v": self.r_dot_v, "n.h": self.n_dot_h}
        if isinstance(self.light, SpotLight):
            out["u.(-l)"] = self.u_dot_minus_l
        if isinstance(self.light, PointLight):
            out["d"] = self.distance
            out["f_att"] = self.f_att
        if isinstance(self.light, SpotLight):
            out["f_spot"] = self.f_spot
        return out

    def vectors(self) -> dict[str, NDArray[np.float64]]:
        """``{"n": n, "l": l, "v": v, "r": r, "h": h}`` (for :func:`add_vectors`)."""
        return {"n": self.n, "l": self.l, "v": self.v, "r": self.r, "h": self.h}

    def text(self, digits: int = 3) -> str:
        """One line per quantity, e.g. ``"n.l = 0.707"``."""
        return "\n".join(f"{k} = {val:.{digits}f}" for k, val in self.dots().items())


def _unit(x: NDArray) -> NDArray:
    length = float(np.linalg.norm(x))
    return x / length if length > 1e-12 else np.zeros(3)


def point_vectors(
    point: ArrayLike,
    normal: ArrayLike,
    eye: ArrayLike,
    light: Light,
    *,
    two_sided: bool = False,
) -> PointVectors:
    """``n, l, v, r, h`` and every dot product of docs/model.md at one point, for one light.

    Parameters
    ----------
    point, normal, eye : array_like, shape (3,)
        ``p``, the surface normal (normalised here) and the centre of projection.
    light : PointLight, SpotLight or DistantLight
    two_sided : bool
        Flip ``n`` towards the viewer on a back face (docs/model.md, "Hard cases").

    Examples
    --------
    >>> import vislight as vl
    >>> from vislight import teach
    >>> pv_ = teach.point_vectors((0, 0, 0), (0, 0, 1), (0, -1, 1), vl.PointLight((0, 1, 1)))
    >>> round(pv_.n_dot_l, 4), pv_.r.round(4).tolist()
    (0.7071, [0.0, -0.7071, 0.7071])
    """
    if isinstance(light, AmbientLight) or not isinstance(light, Light):
        raise TypeError(
            f"light must be a PointLight, SpotLight or DistantLight (an ambient light has no "
            f"direction), got {light!r}"
        )
    p = as_vec3(point, "point")
    n = _unit(as_vec3(normal, "normal"))
    v = _unit(as_vec3(eye, "eye") - p)
    if two_sided and float(n @ v) < 0:
        n = -n
    f_att, f_spot, cos_t = 1.0, 1.0, float("nan")
    if isinstance(light, DistantLight):
        l_vec = -np.asarray(light.direction, dtype=float)  # l = -normalize(w)
        d = float("inf")
    else:
        to_light = np.asarray(light.position, dtype=float) - p
        d = float(np.linalg.norm(to_light))
        l_vec = _unit(to_light)
        if d <= 1e-12:
            f_att = 0.0  # light at the point: only its ambient term (docs/model.md, "Hard cases")
        elif light.is_attenuated:
            a, b, c = light.attenuation
            f_att = 1.0 / (a + b * d + c * d * d)  # f_att = 1/(a + b d + c d^2)
        if isinstance(light, SpotLight):
            cos_t = float(np.dot(light.direction, -l_vec))  # cos(theta) = u.(-l)
            inside = cos_t >= light.cos_cutoff and d > 1e-12
            f_spot = float(max(cos_t, 0.0) ** light.exponent) if inside else 0.0
    n_dot_l = float(n @ l_vec)
    r = 2.0 * n_dot_l * n - l_vec  # r = 2 (n.l) n - l
    h = _unit(v + l_vec)  # h = normalize(v + l)
    return PointVectors(
        point=p,
        n=n,
        l=l_vec,
        v=v,
        r=r,
        h=h,
        n_dot_l=n_dot_l,
        r_dot_v=float(r @ v),
        n_dot_h=float(n @ h),
        u_dot_minus_l=cos_t,
        distance=d,
        f_att=f_att,
        f_spot=f_spot,
        light=light,
    )


def _light_label(light: Light, index: int) -> str:
    return f"{light.kind} #{index}"


def term_bars(
    point: ArrayLike,
    normal: ArrayLike,
    eye: ArrayLike,
    lights: Light | Sequence[Light],
    material: Material,
    *,
    model: str = "phong",
    blinn_scale: float = 4.0,
    two_sided: bool = False,
    channel: str = "luminance",
    ax: Any = None,
) -> Any:
    """Each term of the sum at one point as a stacked bar per light.

    The sum is docs/model.md, "The colour of a point".

    The terms come from :func:`vislight.shade_terms`: for each light
    ``R_a L_a`` (ambient), ``f_att f_spot R_d L_d max(n.l, 0)`` (diffuse) and
    ``f_att f_spot R_s L_s S`` (specular); the global ambient ``R_a I_a`` and
    the total ``I`` get bars of their own.

    Parameters
    ----------
    point, normal, eye, lights, material, model, blinn_scale, two_sided
        As in :func:`vislight.shade`, for one point.
    channel : {"luminance", "r", "g", "b", "mean"}
        What a bar's height is: linear luminance ``0.2126 R + 0.7152 G + 0.0722 B``
        (Rec. 709), one channel, or the mean of the three.
    ax : matplotlib Axes, optional
        Where to draw (a new figure's axes when omitted).

    Returns
    -------
    matplotlib.axes.Axes
        Its ``vislight_terms`` attribute holds the :class:`~vislight.Terms`.

    Examples
    --------
    >>> import vislight as vl
    >>> from vislight import teach
    >>> ax = teach.term_bars((0, 0, 0), (0, 0, 1), (0, 0, 5),
    ...                      [vl.AmbientLight(0.1), vl.PointLight((0, 0, 5))], vl.Material())
    >>> [t.get_text() for t in ax.get_xticklabels()]
    ['global\\nambient', 'point #1', 'total I']
    """
    weights = {
        "luminance": np.array([0.2126, 0.7152, 0.0722]),
        "r": np.array([1.0, 0.0, 0.0]),
        "g": np.array([0.0, 1.0, 0.0]),
        "b": np.array([0.0, 0.0, 1.0]),
        "mean": np.full(3, 1.0 / 3.0),
    }
    if channel not in weights:
        raise ValueError(f"channel must be one of {tuple(weights)}, got {channel!r}")
    wgt = weights[channel]
    all_lights = check_lights(lights)
    p = as_finite(point, "point", shape=(3,))[None]
    nrm = as_finite(normal, "normal", shape=(3,))[None]
    terms = shade_terms(
        p,
        nrm,
        eye,
        all_lights,
        material,
        model=model,
        blinn_scale=blinn_scale,
        two_sided=two_sided,
    )
    if ax is None:
        from matplotlib.figure import Figure

        ax = Figure(figsize=(5.0, 3.2), dpi=100).add_subplot()
    labels, stacks = [], []
    g = float(terms.global_ambient[0] @ wgt)
    has_global = any(isinstance(li, AmbientLight) for li in all_lights)
    if has_global:
        labels.append("global\nambient")
        stacks.append({"ambient": g, "diffuse": 0.0, "specular": 0.0})
    index = {id(li): i for i, li in enumerate(all_lights)}
    for light, a, d, s in zip(
        terms.lights, terms.ambient, terms.diffuse, terms.specular, strict=True
    ):
        labels.append(_light_label(light, index[id(light)]))
        stacks.append(
            {
                "ambient": float(a[0] @ wgt),
                "diffuse": float(d[0] @ wgt),
                "specular": float(s[0] @ wgt),
            }
        )
    labels.append("total I")
    stacks.append({k: sum(st[k] for st in stacks) for k in TERM_COLORS})
    x = np.arange(len(labels))
    bottom = np.zeros(len(labels))
    for key, colour in TERM_COLORS.items():
        vals = np.array([st[key] for st in stacks])
        ax.bar(
            x, vals, 0.62, bottom=bottom, color=colour, edgecolor="0.25", linewidth=0.6, label=key
        )
        bottom += vals
    top = float(bottom.max()) if bottom.size else 1.0
    for xi, total in zip(x, bottom, strict=True):
        ax.text(
            xi, total + 0.02 * max(top, 1e-6), f"{total:.3f}", ha="center", va="bottom", fontsize=8
        )
    ax.axvline(len(labels) - 1.5, color="0.6", linewidth=0.8, linestyle=":")
    ax.set_xticks(x, labels, fontsize=8.5)
    ax.set_ylabel(f"{channel} (linear)", fontsize=9)
    ax.set_ylim(0, max(top * 1.18, 1e-3))
    ax.tick_params(axis="y", labelsize=8)
    ax.legend(fontsize=8, frameon=False, loc="upper left")
    ax.spines[["top", "right"]].set_visible(False)
    ax.vislight_terms = terms
    return ax


# --------------------------------------------------------------------------------------
# drawing in a plotter
# --------------------------------------------------------------------------------------
def add_vectors(
    plotter: Any,
    point: ArrayLike,
    vectors: Mapping[str, ArrayLike],
    *,
    scale: float = 1.0,
    colors: Mapping[str, Any] | None = None,
    labels: bool = True,
    font_size: int = 16,
    shaft_radius: float = 0.025,
) -> list[Any]:
    """Draw vectors from ``point`` as unlit arrows, each labelled at its tip.

    Zero vectors are skipped. Arrows are added with ``lighting=False``, so a
    vislight lighting applied later leaves their colour alone.

    Parameters
    ----------
    plotter : pyvista.Plotter
    point : array_like, shape (3,)
    vectors : mapping of str to array_like
        Name -> vector, e.g. ``PointVectors.vectors()``; the length is kept
        (times ``scale``).
    colors : mapping, optional
        Name -> float RGB; :data:`VECTOR_COLORS` for n, l, v, r, h.
    labels : bool
        Write each name at its arrow's tip.

    Returns
    -------
    list
        The arrow actors.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight import teach
    >>> pl = pv.Plotter(off_screen=True, window_size=(80, 60))
    >>> len(teach.add_vectors(pl, (0, 0, 0), {"n": (0, 0, 1), "l": (1, 0, 1)}))
    2
    """
    import pyvista as pv

    p = as_vec3(point, "point")
    colors = {**VECTOR_COLORS, **(colors or {})}
    actors, tips, names, tip_colors = [], [], [], []
    for i, (name, vec) in enumerate(vectors.items()):
        vv = as_vec3(vec, f"vectors[{name!r}]") * float(scale)
        length = float(np.linalg.norm(vv))
        if length <= 1e-12:
            continue
        colour = colors.get(name, (0.2, 0.2, 0.2))
        arrow = pv.Arrow(
            start=p,
            direction=vv,
            scale=length,
            tip_length=0.22,
            tip_radius=0.07,
            shaft_radius=shaft_radius,
            tip_resolution=24,
            shaft_resolution=24,
        )
        actors.append(
            plotter.add_mesh(arrow, color=colour, lighting=False, name=f"vector-{name}-{i}")
        )
        tips.append(p + vv * 1.12)
        names.append(name)
        tip_colors.append(colour)
    if labels and tips:
        for tip, name, colour in zip(tips, names, tip_colors, strict=True):
            plotter.add_point_labels(
                np.array([tip]),
                [name],
                font_size=font_size,
                text_color=colour,
                bold=True,
                shape=None,
                show_points=False,
                always_visible=True,
                name=f"label-{name}",
            )
    return actors


def add_formula(
    plotter: Any,
    text: str,
    *,
    position: str = "upper_left",
    font_size: int = 11,
    color: Any = (0.05, 0.05, 0.05),
) -> Any:
    """Write a formula (plain text) on a plotter, e.g. ``"r = 2 (n.l) n - l"``.

    A thin wrapper of ``plotter.add_text`` with readable defaults.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight import teach
    >>> pl = pv.Plotter(off_screen=True, window_size=(80, 60))
    >>> actor = teach.add_formula(pl, "h = normalize(v + l)")
    """
    return plotter.add_text(text, position=position, font_size=font_size, color=color)


# --------------------------------------------------------------------------------------
# the example scripts' command line
# --------------------------------------------------------------------------------------
def example_parser(
    description: str,
    default_output: str,
    *,
    default_size: str = "320x280",
    backend: str | None = "auto",
    backends: Sequence[str] = ("auto", "vtk", "shader", "reference"),
) -> argparse.ArgumentParser:
    """The shared command line of ``examples/*.py``.

    ``--output`` (PNG, default in the current folder), ``--size WxH`` (each
    panel), ``--msaa N`` (0 in tests), ``--show`` (a window, when a display
    exists) and, where the demo lets you choose, ``--backend``.

    Examples
    --------
    >>> from vislight import teach
    >>> parser = teach.example_parser("demo", "demo.png")
    >>> args = teach.parse_args(parser, ["--size", "160x120", "--msaa", "0"])
    >>> args.size, args.output, args.backend
    ((160, 120), 'demo.png', 'auto')
    """
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("-o", "--output", default=default_output, help="PNG to write")
    parser.add_argument("--size", default=default_size, help="size of each panel, WxH pixels")
    parser.add_argument("--msaa", type=int, default=4, help="MSAA samples (0: off)")
    parser.add_argument("--show", action="store_true", help="also open a window (needs a display)")
    if backend is not None:
        parser.add_argument("--backend", default=backend, choices=list(backends))
    return parser


def parse_args(parser: argparse.ArgumentParser, argv: Sequence[str] | None) -> Any:
    """Parse, turning ``--size`` into a tuple (exit status 2 on a bad size or ``--msaa``).

    Examples
    --------
    >>> from vislight import teach
    >>> teach.parse_args(teach.example_parser("d", "d.png"), ["--size", "64x48"]).size
    (64, 48)
    """
    from .demo import parse_size

    args = parser.parse_args(argv)
    try:
        args.size = parse_size(args.size)
    except ValueError as exc:
        parser.error(str(exc))
    if args.msaa < 0:
        parser.error(f"--msaa must be >= 0, got {args.msaa}")
    return args


def has_display() -> bool:
    """Whether a window can be opened (X11 or Wayland display set).

    Examples
    --------
    >>> from vislight import teach
    >>> isinstance(teach.has_display(), bool)
    True
    """
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def finish(fig: Any, args: Any) -> Path:
    """Save ``fig`` to ``args.output``; show it when ``--show`` and a display exist.

    Without a display ``--show`` says so and only the PNG is written.

    Examples
    --------
    >>> import argparse, numpy as np, tempfile, os
    >>> from vislight import teach
    >>> fig = teach.panel_figure([np.zeros((20, 30, 3), np.uint8)])
    >>> out = os.path.join(tempfile.mkdtemp(), "x.png")
    >>> teach.finish(fig, argparse.Namespace(output=out, show=False)).name  # doctest: +ELLIPSIS
    wrote ...x.png
    'x.png'
    """
    from .output import save_figure

    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    out = save_figure(fig, out, dpi=fig.dpi, facecolor="white")
    print(f"wrote {out}")
    if getattr(args, "show", False):
        if has_display():
            import matplotlib.pyplot as plt
            from matplotlib.image import imread

            img = imread(out)
            h, w = img.shape[:2]
            plt.figure(figsize=(w / 100, h / 100), dpi=100)
            plt.imshow(img)
            plt.axis("off")
            plt.subplots_adjust(0, 0, 1, 1)
            plt.show()
        else:
            print("--show: no display (DISPLAY/WAYLAND_DISPLAY unset); wrote the PNG only")
    return out


def run_example(main: Callable[[Sequence[str] | None], int], argv: Sequence[str] | None) -> int:
    """Run an example's ``main``; a missing backend is a clear message and status 3.

    Examples
    --------
    >>> from vislight import teach
    >>> def main(argv):
    ...     raise teach.BackendUnavailable("backend 'raytrace' needs ...")
    >>> teach.run_example(main, [])
    3
    """
    try:
        return main(argv)
    except BackendUnavailable as exc:
        print(f"{Path(sys.argv[0]).name}: cannot run: {exc}", file=sys.stderr)
        return 3


def backend_label(backend: str) -> str:
    """How a backend is named under a figure.

    Examples
    --------
    >>> from vislight import teach
    >>> teach.backend_label("vtk")
    'VTK built-in pipeline'
    """
    return {
        "vtk": "VTK built-in pipeline",
        "shader": "vislight shader backend (docs/model.md per pixel)",
        "raytrace": "vislight ray tracer",
        "reference": "reference: vislight.shade at vertices/faces, drawn unlit",
    }[resolve_backend(backend)]
