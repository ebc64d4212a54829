"""The point under the cursor: ``n, l, v, r, h`` and every term of the sum, with numbers.

:func:`pick` finds the surface point under a pixel of a :class:`~vislight.apps.lab.views.View`
(VTK's cell picker through the pixel centre), with the normal the chosen
interpolation shades it with (``docs/model.md``, "Flat, Gouraud, Phong"):

- ``phong``: the vertex normals interpolated at the point (barycentric weights);
- ``flat``: the triangle's face normal;
- ``gouraud``: the terms are evaluated at the three vertices and interpolated
  with the same weights, which is what the vertex stage and the rasteriser do.

The terms come from :func:`vislight.shade_terms` and the per-light vectors and
factors from :func:`vislight.apps.teach.point_vectors` (``docs/model.md``, "The colour
of a point"):
``I = R_a I_a + sum_i [R_a L_a,i + f_att f_spot (R_d L_d,i max(n.l, 0) + R_s L_s,i S)]``,
so the rows of :attr:`Pick.rows` sum to :attr:`Pick.total`, which, clipped to
[0, 1], is the pixel the shader backend draws (:attr:`Pick.pixel`, read back
without markers). The VTK backend departs from the model: there the pixel is VTK's.

Examples
--------
>>> from vislight.apps.lab.state import LabState
>>> from vislight.apps.lab.views import View
>>> view = View((120, 90))
>>> view.configure(LabState())
>>> view.plotter.camera_position = [(0, 0, 6), (0, 0, 0), (0, 1, 0)]
>>> picked = pick(view, 60, 45)
>>> [row["term"] for row in picked.rows]
['global ambient', 'light 1 ambient', 'light 1 diffuse', 'light 1 specular']
>>> bool(abs(picked.total - picked.pixel).max() < 3 / 255)
True
>>> view.close()
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vislight.apps.lab.state import LabState
from vislight.core.geometry import face_normals
from vislight.core.lights import DistantLight, PointLight, SpotLight
from vislight.kernel.model import shade_terms

__all__ = ["Pick", "draw_vectors", "formula", "pick", "repick"]

_VECTOR_NAMES = ("n", "l", "v", "r", "h")


@dataclasses.dataclass
class Pick:
    """What the lab shows for a picked surface point.

    Attributes
    ----------
    side : str
        The view clicked (``"left"`` or ``"right"``).
    display : (float, float)
        The pixel centre picked, VTK display coordinates (origin bottom left).
    point, normal, eye : ndarray, shape (3,)
        ``p``, the unit normal shaded with (flipped on a back face) and the eye.
    cell : int
        The triangle picked; ``weights`` its barycentric weights at ``p``.
    rows : list of dict
        ``{"term", "light", "rgb"}`` for the global ambient and, per light, its
        ambient, diffuse and specular terms (linear RGB, unclamped).
    total : ndarray, shape (3,)
        The sum of the rows (the model's ``I``).
    pixel : ndarray, shape (3,)
        The pixel the view shows there (linear, 8-bit).
    lights : list of dict
        Per light: its label, the dot products and factors (``n.l``, ``r.v``,
        ``n.h``, ``d``, ``f_att``, ``f_spot``, ``S``) and the formula with the
        numbers substituted (:func:`formula`).
    vectors : dict of ndarray
        ``n, l, v, r, h`` for light 1 (what is drawn).
    note : str
        How the pixel relates to the terms (interpolation, backend).
    """

    side: str
    display: tuple[float, float]
    point: NDArray[np.float64]
    normal: NDArray[np.float64]
    eye: NDArray[np.float64]
    cell: int
    weights: NDArray[np.float64]
    rows: list[dict[str, Any]]
    total: NDArray[np.float64]
    pixel: NDArray[np.float64]
    lights: list[dict[str, Any]]
    vectors: dict[str, NDArray[np.float64]]
    note: str

    def to_dict(self) -> dict[str, Any]:
        """Plain numbers for the page's state (JSON)."""

        def vec(a: Any) -> list[float]:
            return [round(float(x), 6) for x in np.asarray(a).ravel()]

        return {
            "side": self.side,
            "display": vec(self.display),
            "point": vec(self.point),
            "normal": vec(self.normal),
            "eye": vec(self.eye),
            "rows": [{**row, "rgb": vec(row["rgb"])} for row in self.rows],
            "total": vec(self.total),
            "clipped": vec(np.clip(self.total, 0.0, 1.0)),
            "pixel": vec(self.pixel),
            "lights": self.lights,
            "note": self.note,
        }


def _rgb(a: Any, digits: int = 3) -> str:
    return "(" + ", ".join(f"{float(x):.{digits}f}" for x in np.asarray(a).ravel()) + ")"


def formula(
    index: int, light: Any, factors: dict[str, float], material: Any, model: str, k: float,
    diffuse: NDArray, specular: NDArray,
) -> list[str]:  # fmt: skip
    """Light ``index``'s part of the sum, one line per factor, numbers substituted.

    Examples
    --------
    >>> import vislight as vl
    >>> lines = formula(1, vl.PointLight((0, 0, 5)), {"n.l": 1.0, "r.v": 1.0, "n.h": 1.0,
    ...     "d": 5.0, "f_att": 1.0, "f_spot": 1.0, "S": 1.0}, vl.Material(), "phong", 4.0,
    ...     [0.7, 0.7, 0.7], [0.3, 0.3, 0.3])
    >>> lines[1].strip()
    'S = max(r.v, 0)^alpha = max(1.000, 0)^32 = 1.000'
    """
    m = light.matrix
    out = []
    if isinstance(light, PointLight):
        a, b, c = light.attenuation
        d = factors["d"]
        out.append(
            f"f_att = 1/(a + b d + c d^2) = 1/({a:g} + {b:g}*{d:.3f} + {c:g}*{d:.3f}^2)"
            f" = {factors['f_att']:.3f}"
        )
    else:
        out.append("f_att = 1 (distant light)")
    if model == "phong":
        out.append(
            f"S = max(r.v, 0)^alpha = max({factors['r.v']:.3f}, 0)^{material.shininess:g}"
            f" = {factors['S']:.3f}"
        )
    else:
        out.append(
            f"S = max(n.h, 0)^(k alpha) = max({factors['n.h']:.3f}, 0)^({k:g}*"
            f"{material.shininess:g}) = {factors['S']:.3f}"
        )
    if factors["n.l"] <= 0:
        out[-1] += "  (n.l <= 0: S = 0)"
    spot = ""
    if isinstance(light, SpotLight):
        cos_t = factors["u.(-l)"]
        inside = "inside" if cos_t >= light.cos_cutoff else "outside"
        out.append(
            f"f_spot = (u.(-l))^e = {cos_t:.3f}^{light.exponent:g} = {factors['f_spot']:.3f}"
            f"  ({inside} the cone, cos(theta_c) = {light.cos_cutoff:.3f})"
        )
        spot = f" * {factors['f_spot']:.3f}"
    out.append(
        f"diffuse = f_att f_spot R_d L_d max(n.l, 0) = {factors['f_att']:.3f}{spot} * "
        f"{_rgb(material.diffuse)} * {_rgb(m[1])} * {max(factors['n.l'], 0.0):.3f}"
        f" = {_rgb(diffuse)}"
    )
    out.append(
        f"specular = f_att f_spot R_s L_s S = {factors['f_att']:.3f}{spot} * "
        f"{_rgb(material.specular)} * {_rgb(m[2])} * {factors['S']:.3f} = {_rgb(specular)}"
    )
    return [f"light {index}: " + out[0]] + ["  " + line for line in out[1:]]


def _weights(cell: Any, pcoords: Any) -> NDArray[np.float64]:
    w = [0.0] * cell.GetNumberOfPoints()
    cell.InterpolateFunctions(pcoords, w)
    return np.asarray(w, dtype=np.float64)


def pick(view: Any, x: float, y: float, *, side: str = "left") -> Pick | None:
    """The :class:`Pick` at display pixel ``(x, y)`` of ``view`` (``None``: background).

    ``(x, y)`` are VTK display coordinates (origin bottom left), as trame's
    remote view reports a click; the pixel's centre is picked.
    """
    from vtkmodules.vtkRenderingCore import vtkCellPicker

    state = view.state
    if state is None or view.actor is None:
        return None
    xi, yi = int(np.floor(x)), int(np.floor(y))
    picker = vtkCellPicker()
    picker.SetTolerance(1e-6)
    picker.PickFromListOn()
    picker.AddPickList(view.actor)
    if not picker.Pick(xi + 0.5, yi + 0.5, 0.0, view.plotter.renderer):
        return None
    if picker.GetActor() is not view.actor or picker.GetCellId() < 0:
        return None
    mesh = view.mesh
    cell_id = int(picker.GetCellId())
    cell = mesh.GetCell(cell_id)
    weights = _weights(cell, picker.GetPCoords())
    ids = [cell.GetPointId(i) for i in range(cell.GetNumberOfPoints())]
    return _evaluate(view, state, side, (xi, yi), np.asarray(picker.GetPickPosition()),
                     cell_id, ids, weights)  # fmt: skip


def repick(view: Any, previous: Pick) -> Pick | None:
    """``previous``'s surface point again, under ``view``'s current state and camera.

    The point stays where it was on the surface (the same triangle and weights),
    so moving a light shows ``l``, ``r`` and ``h`` swing at a fixed point; the
    pixel is read where the point now projects.
    """
    state = view.state
    if state is None or view.mesh is None or previous.cell >= view.mesh.n_cells:
        return None
    cell = view.mesh.GetCell(previous.cell)
    ids = [cell.GetPointId(i) for i in range(cell.GetNumberOfPoints())]
    if len(ids) != len(previous.weights):
        return None
    points = np.asarray(view.mesh.points)[ids]
    point = previous.weights @ points
    ren = view.plotter.renderer
    ren.SetWorldPoint(*point, 1.0)
    ren.WorldToDisplay()
    dx, dy, _ = ren.GetDisplayPoint()
    display = (int(np.floor(dx)), int(np.floor(dy)))
    return _evaluate(view, state, previous.side, display, point, previous.cell, ids,
                     previous.weights)  # fmt: skip


def _evaluate(
    view: Any, state: LabState, side: str, display: tuple[int, int], point: NDArray,
    cell_id: int, ids: list[int], weights: NDArray,
) -> Pick:  # fmt: skip
    from vislight.apps import teach

    mesh = view.mesh
    cam = view.camera
    eye = np.asarray(cam.GetPosition(), dtype=np.float64)
    lighting = state.lighting()
    material = state.material()
    points = np.asarray(mesh.points, dtype=np.float64)
    corners = points[ids]
    face = face_normals(corners, np.array([[0, 1, 2]]))[0]
    to_eye = -np.subtract(cam.GetFocalPoint(), eye) if cam.GetParallelProjection() else eye - point
    front = float(face @ to_eye) >= 0.0  # gl_FrontFacing (counter-clockwise triangles)
    flip = -1.0 if (lighting.two_sided and not front) else 1.0
    normals = np.asarray(mesh.point_data["Normals"], dtype=np.float64)[ids] * flip
    interp = lighting.interpolation
    if interp == "flat":
        n = face * flip
    else:
        n = weights @ normals
    n = n / max(float(np.linalg.norm(n)), 1e-300)
    kw = dict(model=lighting.model, blinn_scale=lighting.blinn_scale, two_sided=False)
    if cam.GetParallelProjection():
        kw["view_direction"] = np.subtract(cam.GetFocalPoint(), eye)
    if any(light.shadows for light in lighting.lights):
        # V at p of each light (docs/model.md, "Shadows"), as the shader's shadow pass
        v = np.asarray(lighting.visibility(point[None], view.plotter), dtype=np.float64)
        kw["visibility"] = [v[:, j] for j in range(v.shape[1])]
    if interp == "gouraud":  # the terms at the vertices, interpolated as the rasteriser does
        if "visibility" in kw:  # V at p for the three corners: linear in the terms
            kw["visibility"] = [np.repeat(x, 3) for x in kw["visibility"]]
        t = shade_terms(corners, normals, eye, lighting.lights, material, **kw)
        mix = lambda a: weights @ np.asarray(a)  # noqa: E731
        global_ambient = mix(t.global_ambient)
        per_light = [(mix(a), mix(d), mix(s)) for a, d, s in
                     zip(t.ambient, t.diffuse, t.specular, strict=True)]  # fmt: skip
        lights_used = t.lights
    else:
        t = shade_terms(point[None], n[None], eye, lighting.lights, material, **kw)
        global_ambient = t.global_ambient[0]
        per_light = [(a[0], d[0], s[0]) for a, d, s in
                     zip(t.ambient, t.diffuse, t.specular, strict=True)]  # fmt: skip
        lights_used = t.lights
    rows = [{"term": "global ambient", "light": 0, "rgb": global_ambient}]
    details = []
    vectors: dict[str, NDArray] = {}
    total = np.array(global_ambient, dtype=np.float64)
    for i, (light, (a, d, s)) in enumerate(zip(lights_used, per_light, strict=True), start=1):
        rows += [
            {"term": f"light {i} ambient", "light": i, "rgb": a},
            {"term": f"light {i} diffuse", "light": i, "rgb": d},
            {"term": f"light {i} specular", "light": i, "rgb": s},
        ]
        total = total + a + d + s
        pv_ = teach.point_vectors(point, n, eye, light, two_sided=False)
        factors = dict(pv_.dots())
        factors["S"] = pv_.specular_factor(material.shininess, lighting.model,
                                            lighting.blinn_scale)  # fmt: skip
        factors.setdefault("f_att", pv_.f_att)
        factors.setdefault("f_spot", pv_.f_spot)
        factors.setdefault("d", pv_.distance if np.isfinite(pv_.distance) else 0.0)
        label = f"{light.kind} light" + (" (distant: l = -w)" if isinstance(light, DistantLight)
                                         else "")  # fmt: skip
        details.append({
            "index": i, "label": label,
            "factors": {key: round(float(v), 6) for key, v in factors.items()},
            "formula": formula(i, light, factors, material, lighting.model,
                               lighting.blinn_scale, d, s),
        })  # fmt: skip
        if i == 1:
            vectors = pv_.vectors()
    pixel = _pixel(view, display)
    notes = {
        "phong": "Phong interpolation: the vertex normals interpolated at p; the rows sum "
        "to the pixel (clipped to [0, 1]).",
        "flat": "flat: the triangle's face normal at p; the rows sum to the pixel.",
        "gouraud": "Gouraud: each row is its value at the triangle's three vertices, "
        "interpolated at p as the rasteriser does; they sum to the pixel.",
    }
    note = notes[interp]
    if state["backend"] == "vtk":
        note += " Backend vtk: the pixel is VTK's own lighting, which departs from the model."
    return Pick(
        side=side, display=(float(display[0]), float(display[1])), point=point, normal=n,
        eye=eye, cell=int(cell_id), weights=np.asarray(weights), rows=rows, total=total,
        pixel=pixel, lights=details, vectors=vectors, note=note,
    )  # fmt: skip


def _pixel(view: Any, display: tuple[int, int]) -> NDArray[np.float64]:
    """The view's pixel at display ``(x, y)``, rendered without markers and vectors."""
    img = view.snapshot()
    h, w = img.shape[:2]
    x = int(np.clip(display[0], 0, w - 1))
    y = int(np.clip(display[1], 0, h - 1))
    return img[h - 1 - y, x]


def draw_vectors(view: Any, picked: Pick | None) -> None:
    """Draw ``n, l, v, r, h`` at the picked point (replacing earlier ones), or clear them."""
    from vislight.apps import teach

    view.clear_overlays("vector")
    for name in _VECTOR_NAMES:
        view.plotter.remove_actor(f"label-{name}", render=False)
    if picked is None or not picked.vectors:
        return
    size = float(view.mesh.length) if view.mesh is not None else 1.0
    actors = teach.add_vectors(
        view.plotter, picked.point, picked.vectors, scale=0.3 * size, font_size=16,
        shaft_radius=0.015,
    )  # fmt: skip
    if view.state is not None and view.state["shadows"]:
        for actor in actors:  # wire arrows cast no shadow on the surface they point from
            actor.GetProperty().SetRepresentationToWireframe()
    view.set_overlays("vector", actors)
