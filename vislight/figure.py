"""``vislight render``: a report figure of any mesh file, headless and deterministic.

The mesh is read with :func:`pyvista.read` (VTK, PLY, STL, OBJ, ...), optionally
coloured by a scalar array through a colormap, lit by a three-point set-up scaled to
its bounds (:func:`studio_lighting`), and rendered by :func:`vislight.render`.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np

from .demo import BACKENDS, parse_size

__all__ = ["render_file", "studio_lighting"]


def studio_lighting(bounds: Any, eye: Any = None, *, shadows: bool = True):
    """A key, fill and rim light plus ambient, placed relative to ``bounds`` and the eye.

    With the viewing direction ``f`` (from ``eye`` to the box centre; default: the
    ``"iso"`` view from ``+x +y +z``), the key is a point light at twice the diagonal,
    up and to the left of the eye; the fill a dimmer distant light from the right; the
    rim a distant light from behind. Ambient 0.15.

    Examples
    --------
    >>> from vislight.figure import studio_lighting
    >>> [light.kind for light in studio_lighting((0, 1, 0, 1, 0, 1)).lights]
    ['ambient', 'point', 'distant', 'distant']
    """
    import vislight as vl

    from ._validate import as_finite, as_vec3

    b = as_finite(bounds, "bounds", shape=(6,))
    if np.any(b[1::2] < b[0::2]):
        raise ValueError(f"bounds must be (xmin, xmax, ymin, ymax, zmin, zmax), got {tuple(b)}")
    centre = (b[0::2] + b[1::2]) / 2.0
    diag = max(float(np.linalg.norm(b[1::2] - b[0::2])), 1e-12)
    eye_pt = centre + diag * np.ones(3) if eye is None else as_vec3(eye, "eye")
    f = centre - eye_pt
    if not np.linalg.norm(f) > 0:
        raise ValueError(f"eye must differ from the centre of the bounds, got {tuple(eye_pt)}")
    f /= np.linalg.norm(f)
    up = np.array([0.0, 0.0, 1.0]) if abs(f[2]) < 0.95 else np.array([0.0, 1.0, 0.0])
    right = np.cross(f, up)
    right /= np.linalg.norm(right)
    up = np.cross(right, f)
    key = centre + 2.0 * diag * (-f - 0.6 * right + 0.8 * up) / np.linalg.norm(
        -f - 0.6 * right + 0.8 * up
    )
    return vl.Lighting(
        [
            vl.AmbientLight(0.15),
            vl.PointLight(key, color=(1.0, 0.97, 0.92), intensity=0.85, shadows=shadows),
            vl.DistantLight(f - 0.9 * right, color=(0.8, 0.86, 1.0), intensity=0.35,
                            shadows=False),
            vl.DistantLight(-f + 0.3 * up, intensity=0.3, shadows=False),
        ]
    )  # fmt: skip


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
) -> dict[str, Any]:
    """Render a mesh file to a PNG with vislight's lighting; returns what was done.

    Examples
    --------
    >>> import pyvista as pv, tempfile, os
    >>> from vislight.figure import render_file
    >>> d = tempfile.mkdtemp()
    >>> pv.Sphere().save(os.path.join(d, "s.vtk"))
    >>> info = render_file(os.path.join(d, "s.vtk"), os.path.join(d, "s.png"), size=(64, 48),
    ...                    backend="shader")
    >>> info["backend"]
    'shader'
    """
    import pyvista as pv

    import vislight as vl

    from .meshfile import read_mesh
    from .output import check_output, image_path, write_image
    from .render import render

    t0 = time.perf_counter()
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    out = check_output(image_path(output))  # refused before any work
    src = Path(path)
    mesh = read_mesh(src)  # one named error for a missing, empty, corrupt or unknown file
    mesh = mesh.extract_surface(algorithm=None) if not isinstance(mesh, pv.PolyData) else mesh
    if mesh.n_points == 0:
        raise ValueError(f"path: {str(src)!r} holds no surface to render")
    import matplotlib

    if cmap not in matplotlib.colormaps:
        raise ValueError(f"cmap: unknown colormap {cmap!r}")
    if scalars is not None and scalars not in mesh.array_names:
        raise ValueError(
            f"scalars: {scalars!r} is not an array of the mesh; has {mesh.array_names}"
        )
    pl = pv.Plotter(off_screen=True, window_size=list(size))
    pl.ren_win.SetMultiSamples(0 if backend in ("raytrace", "auto") else 4)
    pl.set_background((1.0, 1.0, 1.0))
    kw = dict(scalars=scalars, cmap=cmap, show_scalar_bar=scalars is not None)
    if scalars is None:
        kw["color"] = (0.8, 0.8, 0.82)
    actor = pl.add_mesh(mesh, smooth_shading=True, **kw)
    m = vl.Material.preset(material) if material else vl.Material(0.3, 0.7, 0.3, 30.0)
    vl.set_material(actor, m)
    pl.camera_position = "iso"
    pl.reset_camera()
    lighting = studio_lighting(mesh.bounds, pl.camera.position, shadows=shadows)
    if backend in ("vtk", "shader"):
        lighting.apply(pl, backend=backend)
        pl.render()
        out = write_image(out, pl.screenshot(return_img=True))
        chosen, reason = backend, f"backend {backend!r} asked for"
    else:
        res = render(pl, lighting, backend=backend, samples=samples, max_depth=2)
        out = res.save(out, encoding=encoding)
        chosen, reason = res.backend, res.reason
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
    parser.add_argument("--backend", default="auto", choices=BACKENDS)
    parser.add_argument("--samples", type=int, default=4, help="rays per pixel when ray tracing")
    parser.add_argument("--material", default=None, help="a preset name, e.g. gold")
    parser.add_argument("--no-shadows", action="store_true", help="no shadow from the key light")


def run(args: argparse.Namespace) -> int:
    """Entry point of ``vislight render`` for one mesh file (``vislight.batch`` for more)."""
    path = args.path[0] if isinstance(args.path, list) else args.path
    output = args.output or str(Path(path).with_suffix(".png"))
    info = render_file(
        path, output, scalars=args.scalars, cmap=args.cmap, size=parse_size(args.size),
        backend=args.backend, samples=args.samples, material=args.material,
        shadows=not args.no_shadows,
    )  # fmt: skip
    w, h = info["size"]
    print(
        f"wrote {info['output']} ({w}x{h}, backend {info['backend']}) in {info['seconds']:.2f} s"
    )
    print(f"  {info['reason']}")
    return 0
