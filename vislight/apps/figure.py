"""``vislight render``: a report figure of any mesh file, headless and deterministic.

The mesh is read with :func:`pyvista.read` (VTK, PLY, STL, OBJ, ...), optionally
coloured by a scalar array through a colormap, lit by a three-point set-up scaled to
its bounds (:func:`studio_lighting`), and rendered by :func:`vislight.render`.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vislight.apps.demo import CHOICES, parse_size
from vislight.core.diagnostics import plain

__all__ = [
    "EmptyFigureError",
    "RenderError",
    "check_not_empty",
    "render_errors",
    "render_file",
    "report_plotter",
    "studio_lighting",
]


class RenderError(RuntimeError):
    """An exception raised inside VTK's render (a render observer): the image is wrong."""


class EmptyFigureError(ValueError):
    """A rendered figure in which nothing is drawn (every pixel is the background)."""


@contextlib.contextmanager
def render_errors(what: str) -> Iterator[list[BaseException]]:
    """Turn an exception raised inside VTK's render into a :class:`RenderError`.

    VTK calls Python observers (the shader backend's, a user's) from C++ and only
    prints what they raise (through ``sys.excepthook``): the render goes on and the
    image is wrong. Inside this context such an exception is recorded instead of
    printed, and raised as :class:`RenderError` naming ``what`` when the context ends.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight.apps.figure import render_errors
    >>> pl = pv.Plotter(off_screen=True, window_size=(16, 16))
    >>> def fail(*_):
    ...     raise ZeroDivisionError("in an observer")
    >>> _ = pl.renderer.AddObserver("StartEvent", fail)
    >>> with render_errors("figure"):
    ...     _ = pl.screenshot(return_img=True)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    vislight.apps.figure.RenderError: figure: the render failed inside VTK (ZeroDivisionError: ...
    >>> pl.close()
    """
    caught: list[BaseException] = []
    previous = sys.excepthook

    def record(kind: Any, value: BaseException, tb: Any) -> None:
        caught.append(value)

    sys.excepthook = record
    try:
        yield caught
    finally:
        sys.excepthook = previous
    if caught:
        first = caught[0]
        raise RenderError(
            f"{what}: the render failed inside VTK ({type(first).__name__}: {first}); the "
            "image would be wrong, so it is not written"
        ) from first


def check_not_empty(image: Any, background: Sequence[float], meshes: Sequence[str]) -> None:
    """Refuse a rendered image in which every pixel is the ``background`` colour.

    ``meshes`` names what should have been drawn. Raises :class:`EmptyFigureError`:
    nothing is visible (all of it outside the view or the depth range, or smaller than
    a pixel), and "wrote" would be false success.

    Examples
    --------
    >>> import numpy as np
    >>> from vislight.apps.figure import check_not_empty
    >>> check_not_empty(np.full((4, 4, 3), 255, np.uint8), (1, 1, 1), ["a.vtk"])
    ... # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    vislight.apps.figure.EmptyFigureError: figure: every pixel is the background ... 'a.vtk' ...
    """
    from vislight.core.color import to_uint8

    img = np.asarray(image)[..., :3]
    if img.size == 0 or not np.all(img == img.reshape(-1, 3)[0]):
        return
    first = img.reshape(-1, 3)[0].astype(int)
    bg = np.asarray(background, dtype=np.float64).reshape(1, 1, 3)
    shades = [to_uint8(bg, enc).reshape(3).astype(int) for enc in ("linear", "srgb")]
    if any(np.all(np.abs(first - b) <= 2) for b in shades):
        names = ", ".join(repr(m) for m in meshes)
        raise EmptyFigureError(
            f"figure: every pixel is the background colour: nothing of {names} is drawn "
            "(outside the view or the depth range, or smaller than a pixel); the figure is "
            "not written"
        )


def studio_lighting(bounds: Any, eye: Any = None, *, shadows: bool = True):
    """A key, fill and rim light plus ambient, placed relative to ``bounds`` and the eye.

    With the viewing direction ``f`` (from ``eye`` to the box centre; default: the
    ``"iso"`` view from ``+x +y +z``), the key is a point light at twice the diagonal,
    up and to the left of the eye; the fill a dimmer distant light from the right; the
    rim a distant light from behind. Ambient 0.15.

    Examples
    --------
    >>> from vislight.apps.figure import studio_lighting
    >>> [light.kind for light in studio_lighting((0, 1, 0, 1, 0, 1)).lights]
    ['ambient', 'point', 'distant', 'distant']
    """
    from vislight.core.lights import AmbientLight, DistantLight, PointLight
    from vislight.core.validate import as_finite, as_vec3
    from vislight.renderers.lighting import Lighting

    b = as_finite(bounds, "bounds", shape=(6,))
    if np.any(b[1::2] < b[0::2]):
        raise ValueError(f"bounds must be (xmin, xmax, ymin, ymax, zmin, zmax), got {plain(b)}")
    centre = (b[0::2] + b[1::2]) / 2.0
    diag = max(float(np.linalg.norm(b[1::2] - b[0::2])), 1e-12)
    eye_pt = centre + diag * np.ones(3) if eye is None else as_vec3(eye, "eye")
    f = centre - eye_pt
    if not np.linalg.norm(f) > 0:
        raise ValueError(f"eye must differ from the centre of the bounds, got {plain(eye_pt)}")
    f /= np.linalg.norm(f)
    up = np.array([0.0, 0.0, 1.0]) if abs(f[2]) < 0.95 else np.array([0.0, 1.0, 0.0])
    right = np.cross(f, up)
    right /= np.linalg.norm(right)
    up = np.cross(right, f)
    key = centre + 2.0 * diag * (-f - 0.6 * right + 0.8 * up) / np.linalg.norm(
        -f - 0.6 * right + 0.8 * up
    )
    return Lighting(
        [
            AmbientLight(0.15),
            PointLight(key, color=(1.0, 0.97, 0.92), intensity=0.85, shadows=shadows),
            DistantLight(f - 0.9 * right, color=(0.8, 0.86, 1.0), intensity=0.35,
                            shadows=False),
            DistantLight(-f + 0.3 * up, intensity=0.3, shadows=False),
        ]
    )  # fmt: skip


def checker_texture(squares: int = 8, texels: int = 8) -> Any:
    """A red and white checker ``pyvista.Texture`` (``squares`` x ``squares``).

    Examples
    --------
    >>> from vislight.apps.figure import checker_texture
    >>> checker_texture(4, 2).to_array().shape
    (8, 8, 3)
    """
    import pyvista as pv

    k = np.indices((squares * texels, squares * texels)) // texels
    white = (k[0] + k[1]) % 2 == 0
    img = np.zeros(white.shape + (3,), np.uint8)
    img[..., 0] = 220
    img[white] = 240
    return pv.Texture(img)


def report_plotter(
    window_size: tuple[int, int] = (1600, 1200), *, n_points: int = 400, seed: int = 0
) -> tuple[Any, Any]:
    """A report figure with every element: ``(plotter, lighting)``.

    Two subplots. Left: a textured (checker) sphere, a point cloud drawn as spheres,
    streamline-like tubes over a floor, a title. Right: a scalar-coloured surface
    (random hills) with its scalar bar. Used by the tests, the benchmark
    (``benchmarks/bench_figure.py``) and the docs figure (``docs/raytrace.md``).

    Examples
    --------
    >>> from vislight.apps.figure import report_plotter
    >>> pl, lighting = report_plotter((160, 80), n_points=10)
    >>> len(pl.renderers), len(lighting.lights)
    (2, 3)
    >>> pl.close()
    """
    import pyvista as pv

    from vislight.core.lights import AmbientLight, DistantLight, PointLight
    from vislight.core.materials import Material
    from vislight.plots.actors import set_material
    from vislight.renderers.lighting import Lighting

    rng = np.random.default_rng(seed)
    pl = pv.Plotter(off_screen=True, shape=(1, 2), window_size=list(window_size), border=False)
    pl.ren_win.SetMultiSamples(0)
    pl.subplot(0, 0)
    pl.set_background((0.93, 0.94, 0.96), top=(0.75, 0.8, 0.9), all_renderers=False)
    floor = pl.add_mesh(pv.Plane(i_size=6, j_size=6), color=(0.85, 0.85, 0.85), name="floor")
    set_material(floor, Material(ambient=0.3, diffuse=0.7, specular=0.0))
    globe = pv.Sphere(radius=0.8, center=(-1.1, 0.4, 0.8), theta_resolution=60,
                      phi_resolution=60).texture_map_to_sphere(inplace=False)  # fmt: skip
    a = pl.add_mesh(globe, texture=checker_texture(), color="white", name="globe")
    set_material(a, Material(ambient=0.25, diffuse=0.75, specular=0.2, shininess=20.0))
    cloud = rng.normal(size=(n_points, 3)) * (0.35, 0.35, 0.25) + (1.0, -0.4, 0.9)
    pl.add_points(cloud, scalars=cloud[:, 2], cmap="plasma", point_size=10,
                  render_points_as_spheres=True, show_scalar_bar=False,
                  name="cloud")  # fmt: skip
    t = np.linspace(0, 1, 60)
    for k in range(3):
        path = np.column_stack(
            [-2.2 + 4.4 * t, -1.6 + 0.5 * k + 0.3 * np.sin(6 * t + k), 0.25 + 0.2 * t]
        )
        pl.add_mesh(pv.Spline(path, 60), color=(0.1, 0.45, 0.3), line_width=6,
                    render_lines_as_tubes=True, name=f"tube{k}")  # fmt: skip
    pl.camera_position = [(0.0, -7.5, 4.5), (0.0, 0.0, 0.6), (0, 0, 1)]
    pl.add_title("Report figure", font_size=10)
    pl.subplot(0, 1)
    pl.set_background((0.96, 0.96, 0.96), all_renderers=False)
    hills = pv.ParametricRandomHills(random_seed=1, u_res=40, v_res=40).elevation()
    hills.points = (hills.points - hills.center) * (4.0 / max(np.ptp(hills.points[:, 0]), 1e-9))
    pl.add_mesh(hills, scalars="Elevation", cmap="viridis", name="hills", smooth_shading=True,
                scalar_bar_args={"title": "height", "vertical": True, "position_x": 0.78,
                                 "position_y": 0.2, "height": 0.6, "width": 0.1,
                                 "fmt": "%.1f", "n_labels": 3})  # fmt: skip
    pl.camera_position = [(5.0, -6.0, 5.0), (0.0, 0.0, 0.0), (0, 0, 1)]
    lighting = Lighting(
        [
            AmbientLight(0.2),
            PointLight((2.5, -3.0, 6.0), intensity=0.9),
            DistantLight((0.4, 0.6, -1.0), intensity=0.3, shadows=False),
        ]
    )
    return pl, lighting


def render_file(
    path: str | Path,
    output: str | Path,
    *,
    scalars: str | None = None,
    cmap: str = "viridis",
    size: tuple[int, int] = (1600, 1200),
    backend: str = "auto",
    samples: int = 4,
    material: str | None = None,
    shadows: bool = True,
    encoding: str = "linear",
    scale: int = 1,
    transparent_background: bool = False,
    scalar_bar: bool | None = None,
    title: str | None = None,
    show_edges: bool = False,
) -> dict[str, Any]:
    """Render a mesh file to a PNG with vislight's lighting; returns what was done.

    Report options: ``scale`` renders ``scale`` times the pixels of ``size`` (the same
    figure, its text and bars magnified as PyVista's ``screenshot(scale=...)``);
    ``transparent_background`` writes RGBA with the background transparent;
    ``scalar_bar`` shows the bar of ``scalars`` (default: when ``scalars`` is given);
    ``title`` adds a title; ``show_edges`` draws the mesh's edges. The ray tracer
    composites bar, title and edges from VTK's own rendering (``docs/raytrace.md``,
    "Whole windows").

    Examples
    --------
    >>> import pyvista as pv, tempfile, os
    >>> from vislight.apps.figure import render_file
    >>> d = tempfile.mkdtemp()
    >>> pv.Sphere().save(os.path.join(d, "s.vtk"))
    >>> info = render_file(os.path.join(d, "s.vtk"), os.path.join(d, "s.png"), size=(64, 48),
    ...                    backend="shader")
    >>> info["backend"]
    'shader'
    """
    import pyvista as pv

    from vislight.core.limits import MAX_SAMPLES, check_count
    from vislight.core.materials import Material
    from vislight.io.meshfile import check_drawable, read_mesh
    from vislight.io.output import check_output, image_path, write_image
    from vislight.plots.actors import set_material
    from vislight.plots.nonfinite import without_nonfinite
    from vislight.renderers.dispatch import render

    t0 = time.perf_counter()
    if backend not in CHOICES:
        raise ValueError(f"backend must be one of {CHOICES}, got {backend!r}")
    check_count(samples, "samples", 1, MAX_SAMPLES, "MAX_SAMPLES")  # every backend
    out = check_output(image_path(output))  # refused before any work
    src = Path(path)
    mesh = read_mesh(src)  # one named error for a missing, empty, corrupt or unknown file
    mesh = mesh.extract_surface(algorithm=None) if not isinstance(mesh, pv.PolyData) else mesh
    if mesh.n_points == 0:
        raise ValueError(f"path: {str(src)!r} holds no surface to render")
    mesh = without_nonfinite(mesh, src.name)  # NaN/Inf points: a warning, not drawn
    if mesh.n_cells == 0:
        raise ValueError(f"path: {str(src)!r} holds no finite points (all are NaN or Inf)")
    check_drawable(mesh, str(src))  # coincident points, or every face of zero area
    drawn_lines = mesh.GetNumberOfPolys() + mesh.GetNumberOfStrips() == 0
    import matplotlib

    if cmap not in matplotlib.colormaps:
        raise ValueError(f"cmap: unknown colormap {cmap!r}")
    if scalars is not None and scalars not in mesh.array_names:
        raise ValueError(
            f"scalars: {scalars!r} is not an array of the mesh; has {mesh.array_names}"
        )
    if isinstance(scale, bool) or not isinstance(scale, int) or scale < 1:
        raise ValueError(f"scale must be an integer >= 1, got {scale!r}")
    if scalar_bar and scalars is None:
        raise ValueError("scalar_bar: a scalar bar needs scalars= (--scalars NAME)")
    if title is not None and not isinstance(title, str):
        raise TypeError(f"title must be a string, got {title!r}")
    pl = pv.Plotter(off_screen=True, window_size=list(size))
    pl.ren_win.SetMultiSamples(0 if backend in ("raytrace", "auto") else 4)
    pl.set_background((1.0, 1.0, 1.0))
    bar = scalars is not None if scalar_bar is None else bool(scalar_bar)
    kw = dict(scalars=scalars, cmap=cmap, show_scalar_bar=bar, show_edges=bool(show_edges))
    if scalars is None:
        kw["color"] = (0.8, 0.8, 0.82)
    actor = pl.add_mesh(mesh, smooth_shading=True, **kw)
    if title:
        pl.add_title(title)
    # Lines and vertices are drawn unlit, R_a + R_d (docs/model.md, "Lines and
    # vertices"): the grey of the surface colour, not white on the white background.
    grey = (0.8, 0.8, 0.82) if drawn_lines else (1.0, 1.0, 1.0)
    m = Material.preset(material) if material else Material(0.3, 0.7, 0.3, 30.0, color=grey)
    set_material(actor, m)
    pl.camera_position = "iso"
    pl.reset_camera()
    # Lines cast no shadow vislight traces: "auto" then draws them on the GL pipeline.
    shadows = shadows and not drawn_lines
    lighting = studio_lighting(mesh.bounds, pl.camera.position, shadows=shadows)
    if backend in ("vtk", "shader"):
        chosen, reason = backend, f"backend {backend!r} asked for"
        with render_errors(f"figure of {str(src)!r}"):
            lighting.apply(pl, backend=chosen)
            img = pl.screenshot(
                return_img=True, scale=scale, transparent_background=transparent_background
            )
        check_not_empty(img, (1.0, 1.0, 1.0), [str(src)])
        out = write_image(out, np.ascontiguousarray(img))
    else:  # auto or raytrace: render picks and says why; scale and alpha on any backend
        with render_errors(f"figure of {str(src)!r}"):
            res = render(
                pl, lighting, backend=backend, samples=samples, max_depth=2, scale=scale,
                alpha=transparent_background,
            )  # fmt: skip
        check_not_empty(res.to_uint8(encoding), (1.0, 1.0, 1.0), [str(src)])
        out = res.save(out, encoding=encoding)
        chosen, reason = res.backend, res.reason
    size = (size[0] * scale, size[1] * scale)
    pl.close()
    return {"output": str(out), "backend": chosen, "reason": reason, "size": size,
            "seconds": time.perf_counter() - t0}  # fmt: skip


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``vislight render``."""
    parser.add_argument(
        "path", nargs="+", metavar="INPUT",
        help="mesh files pyvista.read understands, scene files (.toml), .pvd series, globs",
    )  # fmt: skip
    parser.add_argument(
        "-o", "--output", default=None,
        help="PNG or JPEG to write (default: PATH.png; no suffix: .png added)",
    )  # fmt: skip
    parser.add_argument("--scalars", default=None, help="colour by this point or cell array")
    parser.add_argument("--cmap", default="viridis", help="colormap for --scalars")
    parser.add_argument("--size", default="1600x1200", help="WxH in pixels (default 1600x1200)")
    parser.add_argument("--backend", default="auto", choices=CHOICES)
    parser.add_argument("--samples", type=int, default=4, help="rays per pixel when ray tracing")
    parser.add_argument("--material", default=None, help="a preset name, e.g. gold")
    parser.add_argument("--no-shadows", action="store_true", help="no shadow from the key light")
    parser.add_argument(
        "--scale", type=int, default=1,
        help="render SCALE times the pixels of --size, overlays magnified (default 1)",
    )  # fmt: skip
    parser.add_argument(
        "--transparent-background", action="store_true",
        help="write RGBA with a transparent background",
    )  # fmt: skip
    parser.add_argument(
        "--scalar-bar", action=argparse.BooleanOptionalAction, default=None,
        help="show the scalar bar of --scalars (default: when --scalars is given)",
    )  # fmt: skip
    parser.add_argument("--title", default=None, help="a title over the figure")
    parser.add_argument("--show-edges", action="store_true", help="draw the mesh's edges")


def run(args: argparse.Namespace) -> int:
    """Entry point of ``vislight render`` for one mesh file (``vislight.apps.batch`` for more)."""
    path = args.path[0] if isinstance(args.path, list) else args.path
    output = args.output or str(Path(path).with_suffix(".png"))
    info = render_file(
        path, output, scalars=args.scalars, cmap=args.cmap, size=parse_size(args.size),
        backend=args.backend, samples=args.samples, material=args.material,
        shadows=not args.no_shadows, scale=args.scale,
        transparent_background=args.transparent_background, scalar_bar=args.scalar_bar,
        title=args.title, show_edges=args.show_edges,
    )  # fmt: skip
    w, h = info["size"]
    print(
        f"wrote {info['output']} ({w}x{h}, backend {info['backend']}) in {info['seconds']:.2f} s"
    )
    print(f"  {info['reason']}")
    return 0
