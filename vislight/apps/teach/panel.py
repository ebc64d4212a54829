"""Rendering one panel of a teaching figure off-screen, with any registered backend.

:func:`render_panel` renders a mesh (or several, with their materials) under one
:class:`~vislight.Lighting` and returns the image; :func:`snapshot` renders whatever a
set-up function adds, with VTK's own lighting.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vislight.apps.teach.backends import _check_backend, load, resolve_backend
from vislight.apps.teach.scenes import SceneLike, _items, default_camera
from vislight.core.lights import resolve_lights
from vislight.core.materials import Material
from vislight.core.validate import as_vec3
from vislight.renderers.lighting import Lighting

__all__ = [
    "render_panel",
    "snapshot",
]

#: The default background: white.
_WHITE = (1.0, 1.0, 1.0)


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


def render_panel(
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
    >>> from vislight.apps import teach
    >>> lighting = vl.Lighting([vl.PointLight((2, -3, 4))], interpolation="gouraud")
    >>> img = teach.render_panel(pv.Sphere(), lighting, backend="reference", size=(64, 48))
    >>> img.shape, img.dtype
    ((48, 64, 3), dtype('uint8'))
    """
    from vislight.plots.actors import set_material

    _check_backend(backend)
    backend = resolve_backend(backend)
    if not isinstance(lighting, Lighting):
        raise TypeError(f"lighting must be a vislight Lighting, got {lighting!r}")
    items = _items(mesh, material)
    size = _check_size(size)
    if camera is None:
        camera = default_camera([m for m, _ in items], view_angle=view_angle)
    # Through the one registry (vislight.renderers.registry); a missing backend stops here.
    draw = load(backend)  # apply, raytrace or colored_mesh

    pl = _make_plotter(size, background, multi_samples)
    try:
        _set_camera(pl, camera, view_angle, parallel)
        if eye is not None and backend != "reference":
            raise ValueError(f"eye is for backend 'reference' only, got backend {backend!r}")
        eye = np.asarray(pl.camera.position if eye is None else as_vec3(eye, "eye"), float)
        view_dir = None
        if parallel:
            view_dir = np.asarray(pl.camera.focal_point) - eye
        placed = lighting  # the reference takes world lights: camera-frame ones placed here
        if backend == "reference" and any(x.frame == "camera" for x in lighting.lights):
            placed = lighting.replace(lights=resolve_lights(lighting.lights, pl.camera))
        for m, mat in items:
            if backend == "reference":
                ref, name = draw(m, mat, placed, eye, view_dir)
                pl.add_mesh(ref, scalars=name, rgb=True, lighting=False, show_scalar_bar=False)
            else:
                set_material(pl.add_mesh(m, show_scalar_bar=False), mat)
        if setup is not None:
            setup(pl)
        _set_camera(pl, camera, view_angle, parallel)
        if backend == "raytrace":
            options = dict(raytrace_options or {})
            result = draw(pl, lighting, max_depth=max_depth, shadows=shadows, **options)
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
    figure of :func:`render_panel` panels: same size, camera and background.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight.apps import teach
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
    from vislight.core.color import to_uint8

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
