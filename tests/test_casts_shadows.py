"""casts_shadows=False: an actor drawn and shadowed that hides no light, in every backend.

The scene of most tests: a white floor, a point light at height 1, and a "bulb" (a
sphere of radius 0.2 around the light). With the bulb casting shadows every floor pixel
is in its shadow (ambient 0: black); with ``casts_shadows=False`` the floor is lit.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.apps.teach.lightcheck import light_problems

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SIZE = (80, 60)
#: Floor pixels of the bulb scene (below the bulb, away from it), row 0 at the top.
FLOOR = (slice(40, 55), slice(10, 70))


def bulb_scene(casts: bool | None, *, lit_bulb: bool = False):
    pl = pv.Plotter(off_screen=True, window_size=SIZE)
    pl.add_mesh(pv.Plane(i_size=4, j_size=4, i_resolution=8, j_resolution=8), color="white")
    bulb = pl.add_mesh(
        pv.Sphere(radius=0.2, center=(0, 0, 1)), color="yellow", lighting=lit_bulb, name="bulb"
    )
    if casts is not None:
        vl.set_material(bulb, casts_shadows=casts)
    pl.camera_position = [(0, -5, 4), (0, 0, 0.3), (0, 0, 1)]
    return pl, bulb


def floor_brightness(img) -> float:
    return float(np.asarray(img, dtype=np.float64)[FLOOR][..., :3].mean())


# --- the flag ------------------------------------------------------------------------
def test_flag_defaults_to_true_and_round_trips():
    pl, bulb = bulb_scene(None)
    assert vl.get_casts_shadows(bulb) is True
    assert vl.set_material(bulb, casts_shadows=False) is bulb
    assert vl.get_casts_shadows(bulb) is False
    vl.set_material(bulb, casts_shadows=True)
    assert vl.get_casts_shadows(bulb) is True
    vl.set_material(bulb, casts_shadows=False)
    vl.clear_material(bulb)
    assert vl.get_casts_shadows(bulb) is True


@pytest.mark.parametrize("bad", [0, 1, "no", None])
def test_flag_refuses_what_is_not_a_bool(bad):
    pl, bulb = bulb_scene(None)
    if bad is None:
        with pytest.raises(TypeError, match="needs a material"):
            vl.set_material(bulb)
        return
    with pytest.raises(TypeError, match="casts_shadows must be True or False"):
        vl.set_material(bulb, casts_shadows=bad)


def test_scene_keeps_the_flag():
    pl, _ = bulb_scene(False)
    scene = vl.Scene.from_plotter(pl)
    assert [m.casts_shadows for m in scene.meshes] == [True, False]


# --- Embree: masks -------------------------------------------------------------------
def test_shadow_rays_pass_through_a_geometry_that_casts_none():
    from vislight.rays import rtc

    tri = np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0]], np.float32)
    o = np.array([[0, 0, -1]], np.float32)
    d = np.array([[0, 0, 1]], np.float32)
    t = np.array([5.0], np.float32)
    for casts in (True, False):
        scene = rtc.RtcScene()
        scene.add_triangles(tri, np.array([[0, 1, 2]], np.uint32), casts_shadows=casts)
        scene.commit()
        assert rtc.occluded(scene, o, d, t).tolist() == [casts]
        assert rtc.nearest(scene, o, d, t).prim.tolist() == [0]  # the eye still meets it


def test_mixed_geometry_keeps_every_global_index():
    from vislight.rays.embree import Geometry

    pl = pv.Plotter(off_screen=True)
    for k in range(4):
        pl.add_mesh(pv.Sphere(radius=0.3, center=(k, 0, 0)))
    meshes = vl.Scene.from_plotter(pl).meshes
    o = np.column_stack([np.linspace(-0.5, 3.5, 400), np.full(400, -2.0), np.zeros(400)])
    d = np.tile([0.0, 1.0, 0.0], (400, 1))
    ref = Geometry(meshes).intersect(o, d)
    for m, casts in zip(meshes, (True, False, False, True), strict=True):
        m.casts_shadows = casts
    mixed = Geometry(meshes)
    assert len(mixed.geom_base) - 1 == 3  # runs: cast, pass (two meshes), cast
    hits = mixed.intersect(o, d)
    assert np.array_equal(hits["primID"], ref["primID"])
    assert (hits["primID"] >= 0).sum() > 100
    far = np.full(400, 10.0, np.float32)
    blocked = mixed.occluded((o - mixed.center).astype(np.float32), d.astype(np.float32), far)
    owner = mixed.mesh_of_tri[ref["primID"][ref["primID"] >= 0]]
    assert blocked[ref["primID"] >= 0].tolist() == [bool(mixed.casts[x]) for x in owner]


# --- every backend -------------------------------------------------------------------
LIGHT = vl.PointLight((0, 0, 1))


def render(backend: str, casts: bool) -> np.ndarray:
    if backend == "vtk":  # VTK bakes shadow maps for spot lights alone
        pl, _ = bulb_scene(casts, lit_bulb=True)
        pl.enable_shadows()
        light = vl.SpotLight((0, 0, 1), (0, 0, -1), cutoff=80)
    else:
        pl, _ = bulb_scene(casts)
        light = LIGHT
    lighting = vl.Lighting([vl.AmbientLight(0.0), light])
    if backend == "raytrace":
        return np.asarray(vl.raytrace(pl, lighting).image, dtype=np.float64) * 255.0
    lighting.apply(pl, backend=backend)
    return np.asarray(pl.screenshot(return_img=True), dtype=np.float64)


@pytest.mark.filterwarnings("ignore::vislight.LightingWarning")
@pytest.mark.parametrize("backend", ["shader", "raytrace", "vtk"])
def test_a_bulb_that_casts_no_shadow_leaves_the_floor_lit(backend):
    put_out = floor_brightness(render(backend, True))
    lit = floor_brightness(render(backend, False))
    assert put_out < 3.0, put_out  # the bulb hides the light from every floor pixel
    assert lit > 60.0, lit


def _plate_scene(ball: bool, plate: bool = True):
    pl = pv.Plotter(off_screen=True, window_size=SIZE)
    pl.add_mesh(pv.Plane(i_size=6, j_size=6), color="white")
    if ball:
        actor = pl.add_mesh(pv.Sphere(radius=0.5, center=(1.5, 0, 0.5)), color="red")
        vl.set_material(actor, casts_shadows=False)
    if plate:
        pl.add_mesh(pv.Plane(center=(1.5, 0, 2.0), i_size=1.6, j_size=1.6), color="white")
    pl.camera_position = [(0, -8, 5), (0.5, 0, 0.5), (0, 0, 1)]
    return pl


def test_a_non_caster_is_drawn_and_receives_shadows():
    """A plate above a ball that casts no shadow: the ball is drawn, and in the plate's
    shadow; without the plate nothing is shadowed (the ball hides no light)."""
    lighting = vl.Lighting([vl.AmbientLight(0.1), vl.DistantLight((0, 0, -1))])
    with_ball = np.asarray(vl.raytrace(_plate_scene(True, plate=False), lighting).image)
    without = np.asarray(vl.raytrace(_plate_scene(False, plate=False), lighting).image)
    ball = np.abs(with_ball - without).max(axis=-1) > 0.05
    assert ball.sum() > 40  # drawn
    mask = vl.shadow_mask(_plate_scene(True), lighting)[..., 1]  # column 1: the sun
    assert (mask[ball] < 0.5).mean() > 0.3  # its top under the plate: shadowed
    alone = vl.shadow_mask(_plate_scene(True, plate=False), lighting)[..., 1]
    assert alone[~ball].min() == 1.0  # nothing else casts: the ball shadows no floor pixel
    cast = _plate_scene(False, plate=False)
    cast.add_mesh(pv.Sphere(radius=0.5, center=(1.5, 0, 0.5)))
    assert (vl.shadow_mask(cast, lighting)[..., 1] < 0.5).sum() > 20  # a caster would


# --- the two examples ----------------------------------------------------------------
def _example(name: str):
    (path,) = EXAMPLES.glob(f"*/{name}.py")
    spec = importlib.util.spec_from_file_location(f"vislight_example_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("name", ["attenuation", "spotlight"])
def test_the_examples_floors_are_lit(name, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert _example(name).main(["--size", "160x120", "--msaa", "0"]) == 0
    assert light_problems(tmp_path / f"{name}.png") == []


@pytest.mark.filterwarnings("ignore::vislight.LightingWarning")
@pytest.mark.parametrize("name", ["attenuation", "spotlight"])
def test_the_light_check_fails_when_the_bulbs_cast(name, tmp_path, monkeypatch, capsys):
    """The examples as they were (bulbs casting shadows): the check names every panel."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(vl, "set_material", lambda actor, **kw: actor)
    assert _example(name).main(["--size", "160x120", "--msaa", "0"]) == 0
    problems = light_problems(tmp_path / f"{name}.png")
    assert len(problems) == 1 and "shows no light" in problems[0]


# --- scene files -----------------------------------------------------------------------
def test_scene_files_keep_the_flag(tmp_path):
    from vislight.apps.scenefile import build_plotter

    pl, _ = bulb_scene(False, lit_bulb=True)
    lighting = vl.Lighting([vl.AmbientLight(0.0), LIGHT])
    path = vl.save_scene(pl, lighting, tmp_path / "bulb.toml")
    assert "casts_shadows = false" in path.read_text()
    spec = vl.load_scene(path)
    assert [m["casts_shadows"] for m in spec.settings["meshes"]] == [True, False]
    built, _ = build_plotter(spec.settings)
    assert sorted(vl.get_casts_shadows(a) for a in built.renderer.actors.values()) == [
        False,
        True,
    ]


def test_scene_files_refuse_a_flag_that_is_not_a_bool(tmp_path):
    pv.Sphere().save(tmp_path / "s.vtp")
    (tmp_path / "s.toml").write_text('[[meshes]]\npath = "s.vtp"\ncasts_shadows = "no"\n')
    with pytest.raises(vl.SceneFileError, match="casts_shadows"):
        vl.load_scene(tmp_path / "s.toml")


def test_points_and_tubes_that_cast_no_shadow_pass_shadow_rays():
    """Spheres (points drawn as spheres) and tubes are Embree geometries of their own kind:
    the flag splits them as it splits triangle meshes."""
    from vislight.rays.embree import Geometry

    pl = pv.Plotter(off_screen=True, window_size=SIZE)
    pl.add_mesh(pv.Plane(i_size=4, j_size=4), color="white")
    balls = pl.add_points(
        np.array([[-1.0, 0, 1], [1.0, 0, 1]]), render_points_as_spheres=True, point_size=20
    )
    tube = pl.add_mesh(pv.Line((-1, 1, 1), (1, 1, 1)), render_lines_as_tubes=True, line_width=20)
    vl.set_material(balls, casts_shadows=False)
    vl.set_material(tube, casts_shadows=False)
    scene = vl.Scene.from_plotter(pl)
    assert [p.casts_shadows for p in scene.points] == [False]
    assert [t.casts_shadows for t in scene.tubes] == [False]
    geo = Geometry(scene.meshes, scene.points, scene.tubes)
    o = np.array([[-1.0, 0, 3], [0.0, 1, 3]])  # above a ball, above the tube
    d = np.tile([0.0, 0.0, -1.0], (2, 1))
    hits = geo.intersect(o, d)
    assert (geo.mesh_of_tri[hits["primID"]] > 0).all()  # the eye meets them
    far = np.full(2, 1.5, np.float32)  # down to z = 1.5 - 3 = below them, above the floor
    o32 = (o - geo.center).astype(np.float32)
    assert not geo.occluded(o32, d.astype(np.float32), far).any()
    for p in scene.points + scene.tubes:
        p.casts_shadows = True
    assert (
        Geometry(scene.meshes, scene.points, scene.tubes)
        .occluded(o32, d.astype(np.float32), far)
        .all()
    )
