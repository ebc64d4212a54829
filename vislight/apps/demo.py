"""The built-in default scene and the ``vislight demo`` command.

A sphere, a floor and a scientific surface coloured by scalars through a
colormap, under the four light types. Everything is generated; nothing is
downloaded.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np

from vislight.renderers import registry

__all__ = ["demo_lighting", "demo_plotter", "parse_size", "render_demo"]

#: ``vislight demo --backend``: "auto", the plotter backends and the ray tracer
#: (:func:`vislight.renderers.registry.choices`; "auto" is :func:`vislight.render`'s rule).
CHOICES = registry.choices("plotter", "image")


def parse_size(text: str) -> tuple[int, int]:
    """Parse ``"WxH"`` into ``(W, H)``, each between 16 and 8192 pixels."""
    try:
        w_text, h_text = text.lower().split("x")
        w, h = int(w_text), int(h_text)
    except ValueError as exc:
        raise ValueError(f"size must look like 1600x1200, got {text!r}") from exc
    for name, value in (("width", w), ("height", h)):
        if not 16 <= value <= 8192:
            raise ValueError(f"size {name} must be in 16..8192 pixels, got {value}")
    return w, h


def demo_lighting(**kwargs: Any):
    """The demo's four lights: ambient, distant (sun), point and spot.

    Examples
    --------
    >>> from vislight.apps.demo import demo_lighting
    >>> [light.kind for light in demo_lighting().lights]
    ['ambient', 'distant', 'point', 'spot']
    """
    from vislight.core.lights import AmbientLight, DistantLight, PointLight, SpotLight
    from vislight.renderers.lighting import Lighting

    return Lighting(
        [
            AmbientLight((0.16, 0.16, 0.18)),
            DistantLight((-0.5, 0.6, -1.0), color=(1.0, 0.96, 0.9), intensity=0.5),
            PointLight(
                (4.0, -2.5, 3.0), color=(0.7, 0.82, 1.0), intensity=3.5,
                attenuation=(1.0, 0.0, 0.12),
            ),
            SpotLight(
                (-2.6, -3.4, 4.6), (0.3, 0.7, -1.0), cutoff=16.0, exponent=12.0,
                color=(1.0, 0.8, 0.55), intensity=0.9,
            ),
        ],
        **kwargs,
    )  # fmt: skip


def _surface() -> Any:
    """A damped wave z = f(x, y) with its height as scalars."""
    import pyvista as pv

    surf = pv.Plane(
        center=(1.6, 0.6, 0.0), i_size=3.0, j_size=3.0, i_resolution=120, j_resolution=120
    )
    x, y = surf.points[:, 0] - 1.6, surf.points[:, 1] - 0.6
    r = np.hypot(x, y)
    z = 0.55 * np.cos(3.2 * r) * np.exp(-0.55 * r) + 0.15 * np.sin(2.5 * x)
    surf.points[:, 2] = 0.75 + z
    surf["height"] = z
    # pv.Plane carries its own (0, 0, 1) normals, which compute_normals would keep.
    surf.point_data.pop("Normals", None)
    return surf.compute_normals(auto_orient_normals=False, split_vertices=False)


def demo_plotter(
    size: tuple[int, int] = (1600, 1200), *, multi_samples: int = 4, reflective_floor: bool = False
):
    """A PyVista plotter holding the demo scene (no lighting applied yet).

    ``reflective_floor=True`` gives the floor ``reflectivity=0.3`` (a mirror-like
    floor for the ray tracer; the GPU backends ignore it).

    Examples
    --------
    >>> from vislight.apps.demo import demo_plotter
    >>> pl = demo_plotter((160, 120))
    >>> len(pl.renderer.actors) >= 3
    True
    """
    import pyvista as pv

    from vislight.core.materials import Material
    from vislight.plots.actors import set_material

    pl = pv.Plotter(off_screen=True, window_size=list(size))
    pl.ren_win.SetMultiSamples(multi_samples)  # 0 for pixel comparisons and benchmarks
    pl.set_background((0.97, 0.97, 0.98), top=(0.78, 0.82, 0.88))
    floor = pv.Plane(
        center=(0.3, 1.2, 0.0), i_size=12.0, j_size=10.0, i_resolution=96, j_resolution=80
    )
    set_material(
        pl.add_mesh(floor, color=(0.82, 0.82, 0.8), name="floor"),
        Material(
            ambient=0.5,
            diffuse=0.6,
            specular=0.1,
            shininess=10,
            color=(0.78, 0.78, 0.76),
            reflectivity=0.3 if reflective_floor else 0.0,
        ),
    )
    sphere = pv.Sphere(
        radius=0.85, center=(-1.3, -0.2, 0.85), theta_resolution=96, phi_resolution=64
    )
    set_material(  # smooth shading: Phong on the curved meshes, as in the figures
        pl.add_mesh(sphere, name="sphere", smooth_shading=True), Material.preset("gold")
    )
    surf = _surface()
    set_material(
        pl.add_mesh(
            surf,
            scalars="height",
            cmap="viridis",
            show_scalar_bar=False,
            name="surface",
            smooth_shading=True,
        ),  # fmt: skip
        Material(ambient=0.35, diffuse=0.8, specular=0.35, shininess=40),
    )
    pl.camera_position = [(0.7, -8.6, 5.4), (0.25, 0.3, 0.45), (0.0, 0.0, 1.0)]
    pl.camera.view_angle = 30.0
    return pl


def render_demo(
    output: str | Path = "vislight-demo.png",
    *,
    size: tuple[int, int] = (1600, 1200),
    backend: str = "shader",
    samples: int = 1,
) -> dict[str, Any]:
    """Render the demo scene off-screen to a PNG; returns what was done and its cost.

    ``backend="raytrace"`` (or ``"auto"``) traces the scene with shadows and a
    reflective floor, ``samples`` rays per pixel.
    """
    from vislight.io.output import check_output, image_path, write_image

    t0 = time.perf_counter()
    if backend not in CHOICES:
        raise ValueError(f"backend must be one of {CHOICES}, got {backend!r}")
    output = check_output(image_path(output))  # refused before any work
    lighting = demo_lighting()
    if backend not in registry.names("plotter"):
        from vislight.renderers.dispatch import render

        pl = demo_plotter(size, multi_samples=0, reflective_floor=True)
        res = render(pl, lighting, backend=backend, samples=samples, max_depth=2)
        out = res.save(output)
        pl.close()
        return {"output": str(out), "backend": res.backend, "size": size,
                "seconds": time.perf_counter() - t0, "reason": res.reason,
                "rays": res.stats.get("rays")}  # fmt: skip
    pl = demo_plotter(size)
    lighting.apply(pl, backend=backend)
    pl.render()
    out = write_image(output, pl.screenshot(return_img=True))
    pl.close()
    return {"output": str(out), "backend": backend, "size": size,
            "seconds": time.perf_counter() - t0}  # fmt: skip


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``vislight demo``."""
    parser.add_argument(
        "-o", "--output", default="vislight-demo.png",
        help="PNG or JPEG to write (no suffix: .png added)",
    )  # fmt: skip
    parser.add_argument("--size", default="1600x1200", help="WxH in pixels (default 1600x1200)")
    parser.add_argument(
        "--backend",
        default="shader",
        choices=CHOICES,
        help="shader (docs/model.md exactly; default), vtk (VTK's own pipeline), raytrace "
        "(shadows and a reflective floor), auto (the cheapest that gives the effects)",
    )
    parser.add_argument(
        "--samples", type=int, default=1, help="rays per pixel for --backend raytrace/auto"
    )


def run(args: argparse.Namespace) -> int:
    """Entry point of ``vislight demo``."""
    info = render_demo(
        args.output, size=parse_size(args.size), backend=args.backend, samples=args.samples
    )
    w, h = info["size"]
    print(
        f"wrote {info['output']} ({w}x{h}, backend {info['backend']}) in {info['seconds']:.2f} s"
    )
    if "reason" in info:
        print(f"  {info['reason']}; rays: {info['rays']}")
    return 0
