"""The lab's views, picked terms and page logic, without a browser (small off-screen windows)."""

from __future__ import annotations

import numpy as np
import pytest

from vislight.apps.cli import main
from vislight.apps.lab.app import Lab
from vislight.apps.lab.state import SCENES, LabState
from vislight.apps.lab.terms import pick
from vislight.apps.lab.views import ExactSurface, View, make_mesh, reference_image

SIZE = (160, 120)
CAMERA = [(0.0, -0.5, 6.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)]


def view_of(query: str) -> View:
    view = View(SIZE)
    view.configure(LabState.from_query(query))
    view.plotter.camera_position = CAMERA
    view.plotter.reset_camera_clipping_range()
    return view


@pytest.mark.parametrize("name", ["sphere", "plane", "torus"])
def test_meshes_are_triangles_with_unit_normals(name):
    mesh = make_mesh(name, 12)
    assert mesh.is_all_triangles
    assert np.allclose(np.linalg.norm(mesh.point_data["Normals"], axis=1), 1.0, atol=1e-6)
    with pytest.raises(ValueError, match="mesh must be one of"):
        make_mesh("teapot", 12)


def test_exact_sphere_and_plane_intersections():
    o = np.array([[0.0, 0.0, 5.0], [3.0, 0.0, 5.0], [0.0, 0.0, 0.0]])
    d = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, -1.0], [0.0, 0.0, 1.0]])
    p, n, hit = ExactSurface("sphere").intersect(o, d)
    assert hit.tolist() == [True, False, True]
    assert np.allclose(p[0], (0, 0, 1)) and np.allclose(p[2], (0, 0, 1))  # from inside
    p, n, hit = ExactSurface("plane").intersect(o, d)
    assert hit.tolist() == [True, False, False]  # outside |x| <= 2, and parallel/behind


def test_reference_is_the_model_on_the_exact_surface():
    view = view_of("mesh=plane&light=point&position=0,0,2")
    img, hit = reference_image(view.plotter, view.state)
    assert hit.sum() > 1000 and img.shape == (SIZE[1], SIZE[0], 3)
    # the plane under the light is brightest right below it (the centre of the view)
    h, w = hit.shape
    assert img[h // 2, w // 2].sum() >= img[hit].sum(axis=-1).max() - 0.05
    view.close()


def test_delta_e_orders_interpolations_as_the_model_says():
    phong = view_of("resolution=64&shininess=60")
    gouraud = view_of("resolution=8&shininess=60&interpolation=gouraud")
    flat = view_of("resolution=8&shininess=60&interpolation=flat")
    de = [v.delta_e()["mean"] for v in (phong, gouraud, flat)]
    assert de[0] < 1.0 < de[1] < de[2], de
    plane = view_of("mesh=plane&light=spot&position=0,0,3&direction=0,0,-1&cutoff=40")
    assert plane.delta_e()["mean"] < 0.2  # flat and exact normals: the shader is the model
    torus = view_of("mesh=torus")
    assert torus.delta_e() is None  # no exact reference
    for v in (phong, gouraud, flat, plane, torus):
        v.close()


@pytest.mark.parametrize(
    "query",
    [
        "shininess=16",
        "shininess=16&interpolation=flat&resolution=12",
        "shininess=16&interpolation=gouraud&resolution=12",
        "light=spot&position=1,-1,3&direction=-0.3,0.3,-1&cutoff=35&exponent=3"
        "&attenuation=1,0.1,0.02&light2=distant&intensity2=0.5&global_ambient=0.2",
        "model=blinn-phong&k=3&shininess=10&light_specular=1,0.5,0.2",
    ],
)
def test_picked_terms_sum_to_the_pixel(query):
    view = view_of(query)
    checked = 0
    for x, y in [(80, 60), (70, 70), (95, 50), (60, 45)]:
        picked = pick(view, x, y)
        assert picked is not None
        rows = np.array([row["rgb"] for row in picked.rows])
        assert np.allclose(rows.sum(axis=0), picked.total)
        assert np.abs(np.clip(picked.total, 0, 1) - picked.pixel).max() <= 3 / 255, (x, y)
        assert len(picked.lights) == len(view.state.lights()) - 1
        checked += 1
    assert checked == 4
    view.close()


def test_pick_on_the_background_is_none_and_vectors_are_unit():
    view = view_of("shininess=8")
    assert pick(view, 2, 2) is None
    picked = pick(view, 80, 60)
    for name in ("n", "l", "v", "h"):
        assert np.isclose(np.linalg.norm(picked.vectors[name]), 1.0)
    lines = picked.lights[0]["formula"]
    assert lines[0].startswith("light 1: f_att = 1/(a + b d + c d^2) = 1/(1 + 0*")
    view.close()


def test_lab_lists_bad_values_and_keeps_the_last_good_state():
    lab = Lab("shininess=12&cutoff=200", size=(96, 72))
    state = lab.server.state
    assert state.errors == ["cutoff must be <= 90, got '200'"]
    assert lab.current["shininess"] == 12.0
    problems = lab.set_query("model=fancy&resolution=20")
    assert problems == ["model must be one of phong, blinn-phong, got 'fancy'"]
    assert lab.current["resolution"] == 20  # the good one applied
    lab._on_controls(**{**LabState().to_ui(), "cutoff": 500})  # a bad page value
    assert state.errors == ["cutoff must be <= 90, got 500"]
    assert lab.current["resolution"] == 20  # unchanged
    lab.close()


def test_glsl_changes_with_structure_not_values():
    lab = Lab("light2=none", size=(96, 72))
    first = lab.server.state.glsl_left
    lab.set_state(lab.current.replace(shininess=3, position=(1, 1, 1)))
    assert lab.server.state.glsl_left == first
    lab.set_state(lab.current.replace(light2="spot"))
    assert "spot" in lab.server.state.glsl_left and lab.server.state.glsl_left != first
    lab.set_state(lab.current.replace(backend="vtk"))
    assert "backend vtk" in lab.server.state.glsl_left
    lab.close()


def test_vtk_backend_departures_are_named_on_the_page():
    lab = Lab("backend=vtk&model=blinn-phong", size=(96, 72))
    assert any("left view" in w and "Blinn" in w for w in lab.server.state.warnings), (
        lab.server.state.warnings
    )
    lab.close()


def test_every_scene_is_valid():
    for name, query in SCENES.items():
        assert LabState.from_query(query) is not None, name
    lab = Lab(scene="spot", size=(96, 72))
    assert lab.current["light"] == "spot" and lab.current["mesh"] == "plane"
    lab.close()
    with pytest.raises(ValueError, match="scene must be one of"):
        Lab(scene="nowhere")


def test_cli_rejects_a_bad_port(capsys):
    assert main(["lab", "--port", "70000"]) == 2
    assert "port must be in 0..65535, got 70000" in capsys.readouterr().err


def test_shadows_parameter_reaches_the_lights_and_the_picked_terms():
    state = LabState.from_query("shadows=1&light2=spot")
    assert all(light.shadows for light in state.lights()[1:])
    assert not any(light.shadows for light in LabState().lights()[1:])
    view = view_of("shadows=1&shininess=16")
    picked = pick(view, 80, 60)  # a convex sphere: nothing shadows its lit side
    assert np.abs(np.clip(picked.total, 0, 1) - picked.pixel).max() <= 3 / 255
    view.close()
    lab = Lab("shadows=1&backend=vtk", size=(96, 72))
    assert any("backend vtk draws none" in w for w in lab.server.state.warnings)
    lab.close()
