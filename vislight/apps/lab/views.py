"""The lab's views: meshes, off-screen plotters sharing one camera, and ΔE to the exact surface.

Each :class:`View` is a PyVista plotter rendered off-screen (EGL) with an
interactor that trame drives from the browser's mouse events; :class:`Views`
holds the left view and, when the state compares a choice, the right one, both
looking through **one** ``vtkCamera``.

The exact reference (``docs/model.md``, "Using the reference") is the model
evaluated by :func:`vislight.shade` on the *exact* surface under each pixel
centre: the ray of the pixel (through the inverse of the camera's projection,
:func:`vislight.plots.readback.unproject`) meets the ideal sphere or plane
analytically, and the normal there is the surface's own. The rendered image is
compared with it in CIEDE2000 (:func:`vislight.core.color.delta_e`) over the pixels
either covers, so a tessellated silhouette, a Gouraud-smeared highlight or
VTK's own departures all count. The torus has no exact reference here.

Examples
--------
>>> from vislight.apps.lab.views import make_mesh
>>> mesh = make_mesh("sphere", 12)
>>> mesh.n_cells > 0 and "Normals" in mesh.point_data
True
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vislight.apps.lab.state import LabState
from vislight.core.color import delta_e
from vislight.core.diagnostics import ApproximationWarning
from vislight.core.lights import DistantLight, PointLight, SpotLight
from vislight.plots.actors import set_material
from vislight.plots.readback import unproject

__all__ = [
    "BACKGROUND",
    "MAX_DELTA_E_PIXELS",
    "Camera",
    "ExactSurface",
    "View",
    "Views",
    "exact_surface",
    "make_mesh",
    "reference_image",
]

#: The views' background (linear RGB).
BACKGROUND = (0.11, 0.12, 0.14)
#: ΔE is evaluated on a regular grid of at most this many pixels of the image.
MAX_DELTA_E_PIXELS = 60_000
#: Sizes of the generated surfaces.
SPHERE_RADIUS = 1.0
PLANE_HALF = 2.0
TORUS_RADII = (1.0, 0.4)


def make_mesh(name: str, resolution: int) -> Any:
    """The lab's surface ``name`` at ``resolution`` (triangles, with point normals).

    ``"sphere"``: radius 1 at the origin, ``resolution`` segments around and half
    as many from pole to pole; ``"plane"``: the square ``[-2, 2]^2`` at ``z = 0``,
    ``resolution`` quads a side; ``"torus"``: ring radius 1, tube 0.4.

    Examples
    --------
    >>> from vislight.apps.lab.views import make_mesh
    >>> make_mesh("plane", 4).n_cells
    32
    """
    import pyvista as pv

    res = int(resolution)
    if res < 3:
        raise ValueError(f"resolution must be >= 3, got {resolution!r}")
    if name == "sphere":
        mesh = pv.Sphere(
            radius=SPHERE_RADIUS, theta_resolution=res, phi_resolution=max(3, res // 2 + 1)
        )
    elif name == "plane":
        mesh = pv.Plane(
            i_size=2 * PLANE_HALF, j_size=2 * PLANE_HALF, i_resolution=res, j_resolution=res
        )
        mesh.point_data.pop("Normals", None)
        mesh.point_data["Normals"] = np.tile([0.0, 0.0, 1.0], (mesh.n_points, 1))
    elif name == "torus":
        ring, tube = TORUS_RADII
        mesh = pv.ParametricTorus(
            ringradius=ring, crosssectionradius=tube, u_res=res, v_res=max(3, res // 2),
            w_res=1,
        )  # fmt: skip
        mesh.point_data.pop("Normals", None)  # VTK's parametric ones are not unit
    else:
        raise ValueError(f"mesh must be one of sphere, plane, torus, got {name!r}")
    mesh = mesh.triangulate().clean()
    if name != "plane" or "Normals" not in mesh.point_data:
        mesh = mesh.compute_normals(
            point_normals=True, cell_normals=False, split_vertices=False,
            auto_orient_normals=name != "plane", consistent_normals=True,
        )  # fmt: skip
    return mesh


@dataclasses.dataclass(frozen=True)
class ExactSurface:
    """An ideal surface the lab can intersect a ray with exactly.

    ``kind`` is ``"sphere"`` (radius :data:`SPHERE_RADIUS` at the origin) or
    ``"plane"`` (``z = 0``, ``|x|, |y| <= PLANE_HALF``).
    """

    kind: str

    def intersect(
        self, origins: NDArray[np.float64], directions: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
        """The first hit of each ray ``o + t d`` (``t > 0``): points, normals, hit mask.

        Examples
        --------
        >>> import numpy as np
        >>> from vislight.apps.lab.views import ExactSurface
        >>> p, n, hit = ExactSurface("sphere").intersect(
        ...     np.array([[0.0, 0.0, 5.0]]), np.array([[0.0, 0.0, -1.0]]))
        >>> p.round(6).tolist(), bool(hit[0])
        ([[0.0, 0.0, 1.0]], True)
        """
        o = np.asarray(origins, dtype=np.float64)
        d = np.asarray(directions, dtype=np.float64)
        d = d / np.linalg.norm(d, axis=-1, keepdims=True)
        if self.kind == "sphere":
            b = np.einsum("...i,...i", o, d)
            c = np.einsum("...i,...i", o, o) - SPHERE_RADIUS**2
            disc = b * b - c
            hit = disc >= 0
            root = np.sqrt(np.where(hit, disc, 0.0))
            t = -b - root
            t = np.where(t > 0, t, -b + root)
            hit &= t > 0
            p = o + t[..., None] * d
            n = p / SPHERE_RADIUS
        else:
            with np.errstate(divide="ignore", invalid="ignore"):
                t = -o[..., 2] / d[..., 2]
            p = o + np.where(np.isfinite(t), t, 0.0)[..., None] * d
            hit = np.isfinite(t) & (t > 0)
            hit &= (np.abs(p[..., 0]) <= PLANE_HALF) & (np.abs(p[..., 1]) <= PLANE_HALF)
            n = np.broadcast_to(np.array([0.0, 0.0, 1.0]), p.shape).copy()
        return p, n, hit


def exact_surface(mesh: str) -> ExactSurface | None:
    """The exact surface behind the lab's mesh ``mesh`` (``None``: it has none here)."""
    return ExactSurface(mesh) if mesh in ("sphere", "plane") else None


@dataclasses.dataclass(frozen=True)
class Camera:
    """What the reference needs of a view's camera: every pixel's ray, the eye, the projection.

    ``near`` and ``far`` are the world points of each pixel centre on the near and
    far planes (:func:`vislight.plots.readback.unproject`); ``view_direction`` is set
    for a parallel projection.
    """

    near: NDArray[np.float64]
    far: NDArray[np.float64]
    eye: NDArray[np.float64]
    view_direction: NDArray[np.float64] | None

    @classmethod
    def of(cls, plotter: Any, step: int = 1) -> Camera:
        """The camera of ``plotter``'s active renderer, every ``step``-th pixel."""
        cam = plotter.renderer.GetActiveCamera()
        eye = np.asarray(cam.GetPosition(), dtype=np.float64)
        view_dir = None
        if cam.GetParallelProjection():
            view_dir = np.subtract(cam.GetFocalPoint(), cam.GetPosition())
        return cls(
            unproject(plotter, -1.0)[::step, ::step], unproject(plotter, 1.0)[::step, ::step],
            eye, view_dir,
        )  # fmt: skip


def reference_image(
    plotter: Any, state: LabState, *, step: int = 1, camera: Camera | None = None
) -> tuple[NDArray[np.float64], NDArray[np.bool_]] | None:
    """The exact reference of ``state``'s scene as ``plotter``'s camera sees it.

    Every ``step``-th pixel centre (rows and columns) of the plotter's window:
    the model (:func:`vislight.shade`, linear, clipped to [0, 1]) on the exact
    surface, :data:`BACKGROUND` where the ray misses. Returns the image and the
    mask of pixels on the surface, or ``None`` for a mesh without an exact
    surface. With ``camera`` (:meth:`Camera.of`, taken earlier) it touches no
    VTK object, so it may run in a worker thread.
    """
    from vislight.kernel.model import shade

    surface = exact_surface(state["mesh"])
    if surface is None:
        return None
    cam = camera if camera is not None else Camera.of(plotter, step)
    p, n, hit = surface.intersect(cam.near, cam.far - cam.near)
    image = np.empty(p.shape, dtype=np.float64)
    image[...] = BACKGROUND
    if hit.any():
        lighting = state.lighting()
        kw: dict[str, Any] = {}
        if cam.view_direction is not None:
            kw["view_direction"] = cam.view_direction
            to_eye = -cam.view_direction
        else:
            to_eye = cam.eye - p[hit]
        # a face of the exact surface faces the eye where n.(eye - p) > 0 (two-sided: flip)
        front = np.einsum("ij,ij->i", n[hit], np.broadcast_to(to_eye, n[hit].shape)) >= 0
        rgb = shade(
            p[hit], n[hit], cam.eye, lighting.lights, state.material(), model=lighting.model,
            blinn_scale=lighting.blinn_scale, two_sided=lighting.two_sided,
            front_facing=front, **kw,
        )  # fmt: skip
        image[hit] = np.clip(rgb, 0.0, 1.0)
    return image, hit


def _quantise(image: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.round(np.clip(image, 0.0, 1.0) * 255.0) / 255.0


class View:
    """One off-screen plotter of the lab, its mesh, lighting and backend.

    Parameters
    ----------
    size : (int, int)
        Initial window size (trame resizes it to the page's view).
    camera : vtkCamera, optional
        The camera to look through (shared between the lab's views).
    """

    def __init__(self, size: tuple[int, int] = (640, 480), camera: Any = None) -> None:
        import pyvista as pv
        from vtkmodules.vtkInteractionStyle import vtkInteractorStyleTrackballCamera
        from vtkmodules.vtkRenderingUI import vtkGenericRenderWindowInteractor

        pl = pv.Plotter(off_screen=True, window_size=list(size))
        pl.ren_win.SetMultiSamples(0)  # pixel-exact: ΔE and the picked pixel
        pl.set_background(BACKGROUND)
        if camera is not None:
            pl.renderer.SetActiveCamera(camera)
        iren = vtkGenericRenderWindowInteractor()
        iren.SetRenderWindow(pl.ren_win)
        iren.SetInteractorStyle(vtkInteractorStyleTrackballCamera())
        self.interactor = iren
        self.plotter = pl
        self.actor: Any = None
        self.mesh: Any = None
        self.lighting: Any = None
        self.backend: str | None = None
        self.state: LabState | None = None
        self.warnings: list[str] = []
        self._mesh_key: tuple | None = None
        self._overlays: dict[str, Any] = {}

    @property
    def render_window(self) -> Any:
        """The ``vtkRenderWindow`` trame streams."""
        return self.plotter.ren_win

    @property
    def camera(self) -> Any:
        """The ``vtkCamera`` this view looks through."""
        return self.plotter.renderer.GetActiveCamera()

    def configure(self, state: LabState) -> None:
        """Show ``state``: mesh, material, lighting, backend and the light markers.

        Values only change uniforms (the shader backend never recompiles for
        them); a new mesh or backend re-applies the lighting. What the backend
        cannot draw is kept in :attr:`warnings` (``vl.ApproximationWarning``).
        """
        pl = self.plotter
        key = (state["mesh"], state["resolution"])
        new_mesh = key != self._mesh_key
        if new_mesh:
            self.mesh = make_mesh(*key)
            if self.lighting is not None:
                self.lighting.remove(pl)
                self.lighting = None
            self.actor = pl.add_mesh(self.mesh, name="surface", color="white", smooth_shading=True)
            self._mesh_key = key
        set_material(self.actor, state.material())
        new = state.lighting()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ApproximationWarning)
            if self.lighting is None or self.backend != state["backend"]:
                if self.lighting is not None:
                    self.lighting.remove(pl)
                self.lighting = new
                self.backend = state["backend"]
                self.lighting.apply(pl, backend=self.backend)
            else:
                self._assign(new)
        self.warnings = sorted(
            {str(w.message) for w in caught if issubclass(w.category, ApproximationWarning)}
        )
        self.state = state
        self._markers(state)

    def _assign(self, new: Any) -> None:
        """Change only what differs (each assignment updates the backend)."""
        old = self.lighting
        for name in ("model", "blinn_scale", "interpolation", "two_sided"):
            if getattr(old, name) != getattr(new, name):
                setattr(old, name, getattr(new, name))
        if old.lights != new.lights:
            old.lights = new.lights

    def _markers(self, state: LabState) -> None:
        """Unlit markers: a small sphere at each point light, an arrow for each direction."""
        import pyvista as pv

        for name in [k for k in self._overlays if k.startswith("marker")]:
            self.plotter.remove_actor(self._overlays.pop(name), render=False)
        for i, light in enumerate(state.lights()[1:], start=1):
            colour = tuple(float(x) for x in np.clip(light.diffuse, 0.0, 1.0))
            # points and lines only: they are never shadow casters (no triangles)
            if isinstance(light, PointLight):
                where = np.asarray(light.position, dtype=float)
                parts = [pv.PolyData(where[None])]
                if isinstance(light, SpotLight):
                    parts.append(pv.Line(where, where + 0.6 * light.direction))
            elif isinstance(light, DistantLight):
                start = -2.6 * np.asarray(light.direction)
                parts = [pv.PolyData(start[None]), pv.Line(start, start + 0.8 * light.direction)]
            else:  # pragma: no cover - the state builds only these
                continue
            for j, mesh in enumerate(parts):
                name = f"marker-{i}-{j}"
                self._overlays[name] = self.plotter.add_mesh(
                    mesh, color=colour, lighting=False, name=name, line_width=3, point_size=14,
                    render_points_as_spheres=True, render=False,
                )  # fmt: skip

    def set_overlays(self, name: str, actors: list[Any]) -> None:
        """Remember actors drawn over the scene (hidden for ΔE and the picked pixel)."""
        for i, actor in enumerate(actors):
            self._overlays[f"{name}-{i}"] = actor

    def clear_overlays(self, prefix: str) -> None:
        """Remove the overlay actors whose name starts with ``prefix``."""
        for key in [k for k in self._overlays if k.startswith(prefix)]:
            self.plotter.remove_actor(self._overlays.pop(key), render=False)

    def _show_overlays(self, visible: bool) -> None:
        for actor in self._overlays.values():
            actor.SetVisibility(visible)

    def snapshot(self) -> NDArray[np.float64]:
        """The scene as rendered, without markers and vectors, as linear floats."""
        self._show_overlays(False)
        labels = [a for n, a in self.plotter.renderer.actors.items() if n.startswith("label-")]
        for actor in labels:
            actor.SetVisibility(False)
        try:
            self.plotter.render()
            img = self.plotter.screenshot(return_img=True)[..., :3].astype(np.float64) / 255.0
        finally:
            self._show_overlays(True)
            for actor in labels:
                actor.SetVisibility(True)
            self.plotter.render()
        return img

    def delta_e(self) -> dict[str, float] | None:
        """CIEDE2000 of this view against the exact reference (``None``: none exists).

        Over the pixels the rendered surface or the exact one covers, on a regular
        grid of at most :data:`MAX_DELTA_E_PIXELS` pixels: ``mean``, ``p95``,
        ``max`` and ``pixels`` (how many were compared).
        """
        job = self.delta_e_job()
        return None if job is None else job()

    def delta_e_job(self) -> Callable[[], dict[str, float]] | None:
        """:meth:`delta_e` in two halves: the image and camera now, the numbers later.

        Reads the rendered image and the camera (VTK, this thread) and returns a
        function of numpy alone that computes the numbers, which the lab runs in
        a worker thread so that the server keeps streaming images meanwhile.
        """
        if self.state is None or exact_surface(self.state["mesh"]) is None:
            return None
        img = self.snapshot()
        h, w = img.shape[:2]
        step = max(1, int(np.ceil(np.sqrt(h * w / MAX_DELTA_E_PIXELS))))
        camera = Camera.of(self.plotter, step)
        state, got = self.state, img[::step, ::step]

        def compute() -> dict[str, float]:
            ref = reference_image(None, state, camera=camera)
            assert ref is not None
            ref_img, hit = ref
            drawn = np.any(np.abs(got - np.asarray(BACKGROUND)) > 1.5 / 255.0, axis=-1)
            mask = hit | drawn
            if not mask.any():
                return {"mean": 0.0, "p95": 0.0, "max": 0.0, "pixels": 0}
            de = delta_e(got[mask], _quantise(ref_img[mask]))
            return {
                "mean": float(de.mean()),
                "p95": float(np.percentile(de, 95)),
                "max": float(de.max()),
                "pixels": int(mask.sum()),
            }

        return compute

    def close(self) -> None:
        """Release the plotter."""
        if self.lighting is not None:
            self.lighting.remove(self.plotter)
        self.plotter.close()


class Views:
    """The lab's left view and, when a choice is compared, the right one: one camera.

    Examples
    --------
    >>> from vislight.apps.lab.state import LabState
    >>> from vislight.apps.lab.views import Views
    >>> views = Views(size=(80, 60))
    >>> views.configure(LabState(compare="model"))
    >>> views.right.lighting.model, views.left.camera is views.right.camera
    ('blinn-phong', True)
    >>> views.close()
    """

    def __init__(self, size: tuple[int, int] = (640, 480)) -> None:
        self.left = View(size)
        self.right = View(size, camera=self.left.camera)
        self.state: LabState | None = None
        self._framed: str | None = None

    def views(self) -> list[tuple[str, View]]:
        """``[("left", view), ("right", view)]``, the right one only when comparing."""
        out = [("left", self.left)]
        if self.state is not None and self.state["compare"] != "none":
            out.append(("right", self.right))
        return out

    def view(self, side: str) -> View:
        """The view on ``side`` (``"left"`` or ``"right"``)."""
        if side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        return self.left if side == "left" else self.right

    def configure(self, state: LabState) -> None:
        """Show ``state`` in the left view and its variant in the right one."""
        self.state = state
        self.left.configure(state)
        variant = state.variant()
        if variant is not None:
            self.right.configure(variant)
        if self._framed != state["mesh"]:
            self.frame(state["mesh"])

    def frame(self, mesh: str) -> None:
        """Point the shared camera at the mesh (``vislight.apps.teach.default_camera``)."""
        from vislight.apps import teach

        assert self.left.mesh is not None
        position = teach.default_camera(self.left.mesh, direction=(0.45, -1.0, 0.75))
        pl = self.left.plotter
        pl.camera_position = position
        pl.camera.view_angle = 30.0
        pl.reset_camera_clipping_range()
        self.right.plotter.reset_camera_clipping_range()
        self._framed = mesh

    def close(self) -> None:
        """Release both plotters."""
        self.left.close()
        self.right.close()
