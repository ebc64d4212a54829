"""Exact per-pixel references: analytic spheres and planes seen through VTK's camera.

Each pixel's ray is the one VTK rasterises at that pixel's centre: the
inverse of the camera's composite projection matrix (``vtkCamera``'s
``GetCompositeProjectionTransformMatrix`` at the renderer's aspect ratio)
maps the pixel centre at the near and far planes back to world space. The
ray meets the analytic surface (ray-sphere, ray-plane intersection in
float64), and :func:`vislight.shade` is evaluated at the exact hit point with
the exact normal. That is the answer docs/model.md defines for the pixel, free of
tessellation and interpolation; every renderer of the study is held against it.

Shadows (docs/model.md, "Shadows") are exact too: a shadow ray from each hit point
towards each light is intersected with the other analytic objects.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vislight.apps.study.common import TWO_SIDED
from vislight.core.lights import AmbientLight, DistantLight, Light, PointLight
from vislight.core.materials import Material
from vislight.kernel.model import shade

__all__ = [
    "AnalyticPlane",
    "AnalyticSphere",
    "Rays",
    "AnalyticScene",
    "camera_rays",
    "exact_image",
    "trace",
]


@dataclasses.dataclass(frozen=True)
class Rays:
    """One ray per pixel, top row first (the layout of a screenshot).

    ``origins`` and ``directions`` are ``(H, W, 3)`` float64, directions unit
    length. ``eye`` is the centre of projection (``None`` for a parallel
    projection, then ``view_direction`` is where the camera looks).
    """

    origins: NDArray[np.float64]
    directions: NDArray[np.float64]
    eye: NDArray[np.float64] | None
    view_direction: NDArray[np.float64] | None

    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)``."""
        return self.origins.shape[:2]


def camera_rays(plotter: Any) -> Rays:
    """The pixel-centre rays of a PyVista plotter's active camera.

    Pixel ``(row i, column j)`` of a ``W x H`` screenshot has its centre at
    display ``(j + 0.5, H - 1 - i + 0.5)``, that is at normalised device
    coordinates ``x = 2 (j + 0.5) / W - 1``, ``y = 2 (H - i - 0.5) / H - 1``.
    Unprojecting ``z = -1`` and ``z = 1`` with the inverse composite
    projection gives the ray. The camera's clipping range is reset first, as
    PyVista does before a render.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight.apps.study.exact import camera_rays
    >>> pl = pv.Plotter(off_screen=True, window_size=(40, 30))
    >>> _ = pl.add_mesh(pv.Sphere())
    >>> camera_rays(pl).shape
    (30, 40)
    """
    from vislight.plots.readback import unproject

    ren = plotter.renderer
    width, height = (int(v) for v in plotter.window_size)
    ren.ResetCameraClippingRange()
    cam = ren.GetActiveCamera()
    aspect = width / height
    near, far = unproject(plotter, -1.0, aspect=aspect), unproject(plotter, 1.0, aspect=aspect)
    d = far - near
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    if cam.GetParallelProjection():
        vd = np.asarray(cam.GetDirectionOfProjection(), dtype=float)
        return Rays(near, d, None, vd / np.linalg.norm(vd))
    return Rays(near, d, np.asarray(cam.GetPosition(), dtype=float), None)


@dataclasses.dataclass(frozen=True)
class AnalyticSphere:
    """A sphere ``|p - center| = radius``; its mesh is ``pyvista.Sphere``."""

    center: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius: float = 1.0

    def intersect(self, o: NDArray, d: NDArray) -> NDArray[np.float64]:
        """Nearest ``t > eps`` with ``o + t d`` on the sphere (``inf`` where none)."""
        c = np.asarray(self.center, dtype=float)
        oc = o - c
        b = np.einsum("...i,...i->...", oc, d)
        cc = np.einsum("...i,...i->...", oc, oc) - self.radius**2
        disc = b * b - cc
        hit = disc >= 0
        root = np.sqrt(np.where(hit, disc, 0.0))
        eps = 1e-9 * max(1.0, self.radius)
        t0, t1 = -b - root, -b + root
        t = np.where(t0 > eps, t0, np.where(t1 > eps, t1, np.inf))
        return np.where(hit, t, np.inf)

    def normal(self, p: NDArray) -> NDArray[np.float64]:
        """The outward unit normal at points ``p`` on the sphere."""
        return (p - np.asarray(self.center, dtype=float)) / self.radius

    def mesh(self, resolution: int) -> Any:
        """A triangulated ``pyvista.Sphere`` (float64 points) with exact vertex normals."""
        import pyvista as pv

        res = max(3, int(resolution))
        mesh = pv.Sphere(radius=self.radius, theta_resolution=res, phi_resolution=res)
        # float64 points, moved in float64: far from the origin a float32 mesh would
        # already have lost what the precision study measures
        mesh.points = mesh.points.astype(np.float64) + np.asarray(self.center, dtype=float)
        return mesh


@dataclasses.dataclass(frozen=True)
class AnalyticPlane:
    """The rectangle ``z = center.z``, ``|x - cx| <= i_size/2``, ``|y - cy| <= j_size/2``.

    Its normal is ``+z``; its mesh is ``pyvista.Plane`` split into triangles.
    """

    center: tuple[float, float, float] = (0.0, 0.0, 0.0)
    i_size: float = 4.0
    j_size: float = 4.0

    def intersect(self, o: NDArray, d: NDArray) -> NDArray[np.float64]:
        """``t > eps`` with ``o + t d`` on the rectangle (``inf`` where none)."""
        cx, cy, cz = self.center
        dz = d[..., 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (cz - o[..., 2]) / dz
        p = o + np.where(np.isfinite(t), t, 0.0)[..., None] * d
        eps = 1e-9 * max(1.0, self.i_size, self.j_size)
        inside = (
            np.isfinite(t)
            & (t > eps)
            & (np.abs(p[..., 0] - cx) <= self.i_size / 2)
            & (np.abs(p[..., 1] - cy) <= self.j_size / 2)
        )
        return np.where(inside, t, np.inf)

    def normal(self, p: NDArray) -> NDArray[np.float64]:
        """``+z`` at every point."""
        n = np.zeros_like(p)
        n[..., 2] = 1.0
        return n

    def mesh(self, resolution: int) -> Any:
        """``pyvista.Plane`` with ``resolution`` quads per side, triangulated."""
        import pyvista as pv

        res = max(1, int(resolution))
        plane = pv.Plane(
            center=self.center,
            direction=(0.0, 0.0, 1.0),
            i_size=self.i_size,
            j_size=self.j_size,
            i_resolution=res,
            j_resolution=res,
        ).triangulate()
        plane.point_data["Normals"] = np.tile([0.0, 0.0, 1.0], (plane.n_points, 1))
        plane.point_data.active_normals_name = "Normals"
        return plane


@dataclasses.dataclass(frozen=True)
class AnalyticScene:
    """Analytic objects with their materials, lights and a camera.

    ``camera`` is PyVista's ``[position, focal_point, view_up]``;
    ``view_angle`` is in degrees.
    """

    name: str
    objects: tuple[AnalyticSphere | AnalyticPlane, ...]
    materials: tuple[Material, ...]
    lights: tuple[Light, ...]
    camera: tuple[tuple[float, float, float], ...]
    view_angle: float = 30.0

    def replace(self, **changes: Any) -> AnalyticScene:
        """A copy with some fields changed."""
        return dataclasses.replace(self, **changes)

    def plotter(
        self, size: tuple[int, int], resolution: int | Sequence[int] = 64, **mesh_kw: Any
    ) -> Any:
        """An off-screen plotter (MSAA off, black background) holding the meshes.

        Each actor gets its material (:func:`vislight.set_material`); no
        lighting is applied yet.
        """
        import pyvista as pv

        from vislight.plots.actors import set_material

        res = [resolution] * len(self.objects) if np.isscalar(resolution) else list(resolution)
        pl = pv.Plotter(off_screen=True, window_size=list(size))
        pl.ren_win.SetMultiSamples(0)
        pl.set_background((0.0, 0.0, 0.0))
        for k, (obj, mat, r) in enumerate(zip(self.objects, self.materials, res, strict=True)):
            actor = pl.add_mesh(obj.mesh(r), name=f"object{k}", smooth_shading=True, **mesh_kw)
            set_material(actor, mat)
        self.set_camera(pl)
        return pl

    def set_camera(self, pl: Any) -> None:
        """Put the scene's camera on a plotter."""
        pl.camera_position = [tuple(map(float, v)) for v in self.camera]
        pl.camera.view_angle = float(self.view_angle)
        pl.renderer.ResetCameraClippingRange()


def trace(
    objects: Sequence[AnalyticSphere | AnalyticPlane], origins: NDArray, directions: NDArray
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Nearest hit among ``objects``: its ``t`` (``inf`` if none) and index (-1 if none)."""
    best = np.full(origins.shape[:-1], np.inf)
    ids = np.full(origins.shape[:-1], -1, dtype=np.int64)
    for k, obj in enumerate(objects):
        t = obj.intersect(origins, directions)
        closer = t < best
        best = np.where(closer, t, best)
        ids = np.where(closer, k, ids)
    return best, ids


def _visibility(
    scene: AnalyticScene, points: NDArray, normals: NDArray, own: int, lights: Sequence[Light]
) -> list[NDArray | None]:
    """docs/model.md, "Shadows": 1 where the way to each light meets no other object."""
    vis: list[NDArray | None] = []
    size = max(1.0, float(np.abs(points).max()) if points.size else 1.0)
    origins = points + normals * (1e-7 * size)
    for light in lights:
        if isinstance(light, AmbientLight):
            vis.append(None)
            continue
        if not light.shadows:
            vis.append(np.ones(len(points)))
            continue
        if isinstance(light, DistantLight):
            d = np.broadcast_to(-light.direction, points.shape).copy()
            limit = np.full(len(points), np.inf)
        elif isinstance(light, PointLight):
            to_light = light.position - points
            limit = np.linalg.norm(to_light, axis=-1)
            d = to_light / np.maximum(limit, 1e-300)[:, None]
        else:  # pragma: no cover
            raise TypeError(f"unsupported light {light!r}")
        blocked = np.zeros(len(points), dtype=bool)
        for k, obj in enumerate(scene.objects):
            if k == own and isinstance(obj, AnalyticPlane):
                continue  # a plane cannot shadow itself
            blocked |= obj.intersect(origins, d) < limit
        vis.append(np.where(blocked, 0.0, 1.0))
    return vis


def exact_image(
    scene: AnalyticScene,
    rays: Rays,
    *,
    shadows: bool = False,
    model: str = "phong",
    blinn_scale: float = 4.0,
    lights: Sequence[Light] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.float64]]:
    """The exact image of an analytic scene (docs/model.md at every pixel's hit point).

    Returns the linear RGB image ``(H, W, 3)`` (background black), the index
    of the object seen at each pixel (``-1`` for none), and the hit points
    ``(H, W, 3)`` (NaN for none).

    Examples
    --------
    >>> import numpy as np, pyvista as pv
    >>> import vislight as vl
    >>> from vislight.apps.study.exact import AnalyticScene, AnalyticSphere
    >>> from vislight.apps.study.exact import camera_rays, exact_image
    >>> scene = AnalyticScene("s", (AnalyticSphere(),), (vl.Material(),),
    ...                       (vl.PointLight((0, 0, 5)),), ((0, 0, 5), (0, 0, 0), (0, 1, 0)))
    >>> pl = scene.plotter((40, 30), 8)
    >>> img, ids, _ = exact_image(scene, camera_rays(pl))
    >>> bool(ids[15, 20] == 0), bool(ids[0, 0] == -1)
    (True, True)
    """
    lights = tuple(scene.lights if lights is None else lights)
    t, ids = trace(scene.objects, rays.origins, rays.directions)
    image = np.zeros(rays.shape + (3,))
    points = np.full(rays.shape + (3,), np.nan)
    for k, (obj, mat) in enumerate(zip(scene.objects, scene.materials, strict=True)):
        sel = ids == k
        if not sel.any():
            continue
        p = rays.origins[sel] + t[sel][:, None] * rays.directions[sel]
        n = obj.normal(p)
        points[sel] = p
        vis = _visibility(scene, p, n, k, lights) if shadows else None
        image[sel] = shade(
            p, n, rays.eye, lights, mat, model=model, blinn_scale=blinn_scale,
            view_direction=rays.view_direction, visibility=vis, two_sided=TWO_SIDED,
        )  # fmt: skip
    return image, ids, points


def sphere_scene(light_angle: float = 40.0, **material: Any) -> AnalyticScene:
    """The analytic sphere of the study: radius 1 at the origin, one point light.

    ``light_angle`` (degrees) is the angle at the sphere's centre between the
    camera and the light.
    """
    from vislight.core.lights import AmbientLight as Amb

    a = np.radians(light_angle)
    cam = np.array([0.0, -4.0, 0.0])
    light = 5.0 * np.array([np.sin(a), -np.cos(a), 0.35])
    mat = Material(
        **{
            "ambient": 0.1, "diffuse": 0.7, "specular": 0.5, "shininess": 32.0,
            "color": (0.9, 0.55, 0.3), **material,
        }
    )  # fmt: skip
    return AnalyticScene(
        "sphere",
        (AnalyticSphere(),),
        (mat,),
        (Amb((0.1, 0.1, 0.1)), PointLight(tuple(light), intensity=1.0)),
        (tuple(cam), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
        view_angle=36.0,
    )


def plane_scene(**material: Any) -> AnalyticScene:
    """The analytic plane of the study: a 4 x 4 square seen obliquely, a point light close by.

    The light is 0.6 above the plane, so that diffuse and specular terms vary
    strongly across each triangle of a coarse mesh.
    """
    mat = Material(
        **{
            "ambient": 0.1, "diffuse": 0.75, "specular": 0.5, "shininess": 24.0,
            "color": (0.4, 0.6, 0.9), **material,
        }
    )  # fmt: skip
    return AnalyticScene(
        "plane",
        (AnalyticPlane(i_size=4.0, j_size=4.0),),
        (mat,),
        (
            AmbientLight((0.1, 0.1, 0.1)),
            PointLight((0.4, -0.3, 0.6), intensity=1.0, attenuation=(0.2, 0.0, 0.8)),
        ),
        ((0.0, -4.2, 3.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
        view_angle=45.0,
    )


def shadow_scene() -> AnalyticScene:
    """A sphere above a plane, lit by a distant light: the study's shadow scene."""
    from vislight.core.lights import DistantLight as Sun

    return AnalyticScene(
        "sphere-on-plane",
        (AnalyticSphere(center=(0.0, 0.0, 1.0), radius=0.8), AnalyticPlane(i_size=6, j_size=6)),
        (
            Material(ambient=0.1, diffuse=0.7, specular=0.4, shininess=32, color=(0.9, 0.5, 0.3)),
            Material(ambient=0.2, diffuse=0.8, specular=0.0, shininess=1, color=(0.8, 0.8, 0.8)),
        ),
        (AmbientLight((0.15, 0.15, 0.15)), Sun((0.5, 0.4, -1.0), intensity=0.9)),
        ((0.5, -6.0, 4.0), (0.0, 0.2, 0.5), (0.0, 0.0, 1.0)),
        view_angle=40.0,
    )


def camera_of(plotter: Any) -> dict[str, Any]:
    """Position, focal point, view up and view angle of a plotter's camera."""
    cam = plotter.renderer.GetActiveCamera()
    return {
        "position": cam.GetPosition(),
        "focal_point": cam.GetFocalPoint(),
        "view_up": cam.GetViewUp(),
        "view_angle": cam.GetViewAngle(),
    }


def as_points(a: ArrayLike) -> NDArray[np.float64]:
    """``(N, 3)`` float64 view of an array of points."""
    return np.asarray(a, dtype=np.float64).reshape(-1, 3)
