"""Frames of one plot reuse their set-up: a second ``vl.raytrace`` after a camera move or
new lights builds no new BVH, and its image is the one a fresh build gives."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.plots.scene import SceneMesh
from vislight.rays import embree


def _plot() -> pv.Plotter:
    pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    pl.add_mesh(pv.Sphere(), smooth_shading=True)
    pl.add_mesh(pv.Plane(i_size=4, j_size=4).translate((0, 0, -0.5)))
    return pl


def test_second_frame_after_a_camera_move_reuses_the_bvh(monkeypatch):
    built = []
    real = embree.Geometry.__init__

    def counting(self, *args, **kwargs):
        built.append(1)
        real(self, *args, **kwargs)

    embree.GEOMETRY_CACHE.clear()
    monkeypatch.setattr(embree.Geometry, "__init__", counting)
    pl = _plot()
    lighting = vl.Lighting([vl.AmbientLight(0.2), vl.PointLight((2, -2, 3))])
    vl.raytrace(pl, lighting, max_depth=0)
    pl.camera.azimuth = 25.0
    moved = vl.raytrace(pl, lighting, max_depth=0)
    relit = vl.raytrace(pl, vl.Lighting([vl.DistantLight((1, 1, -1))]), max_depth=0)
    assert len(built) == 1  # one BVH for three frames
    monkeypatch.setattr(embree, "GEOMETRY_CACHE", None)  # every frame builds its own
    fresh = vl.raytrace(pl, lighting, max_depth=0)
    assert len(built) == 2
    np.testing.assert_array_equal(moved.linear, fresh.linear)
    assert relit.linear.max() > 0


def test_changed_triangles_build_a_new_bvh():
    embree.GEOMETRY_CACHE.clear()
    pl = _plot()
    lighting = vl.Lighting([vl.PointLight((2, -2, 3))])
    vl.raytrace(pl, lighting, max_depth=0)
    pl.add_mesh(pv.Cube(center=(1.2, 0, 0), x_length=0.3, y_length=0.3, z_length=0.3))
    vl.raytrace(pl, lighting, max_depth=0)
    assert len(embree.GEOMETRY_CACHE) == 2  # the old and the new triangles


def _counting_builds(monkeypatch) -> list:
    built: list = []
    real = embree.Geometry.__init__

    def counting(self, *args, **kwargs):
        built.append(1)
        real(self, *args, **kwargs)

    monkeypatch.setattr(embree.Geometry, "__init__", counting)
    return built


def _scene_mesh(**changes) -> SceneMesh:
    sphere = pv.Sphere(theta_resolution=60, phi_resolution=60).compute_normals()
    arrays = {
        "points": np.array(sphere.points, float),
        "triangles": sphere.faces.reshape(-1, 4)[:, 1:].astype(np.int64),
        "normals": np.array(sphere.point_data["Normals"], float),
        "face_normals": np.array(sphere.cell_data["Normals"], float),
    }
    for name, (index, value) in changes.items():
        arrays[name].reshape(-1)[index] = value
    return SceneMesh(material=vl.Material(), **arrays)


@pytest.mark.parametrize("name", ["points", "triangles", "normals", "face_normals"])
def test_an_array_changed_between_the_sampled_values_builds_a_new_bvh(monkeypatch, name):
    # the cache's key samples a few hundred values of each array; a change anywhere else
    # is found by comparing the arrays themselves
    embree.GEOMETRY_CACHE.clear()
    built = _counting_builds(monkeypatch)
    first = embree.shared_geometry([_scene_mesh()])
    again = embree.shared_geometry([_scene_mesh()])
    assert len(built) == 1 and again.scene is first.scene  # the same bits: reused
    size = getattr(
        first,
        {"normals": "vnormals", "face_normals": "fnormals", "triangles": "tris"}.get(name, name),
    )
    step = size.size // embree._KEY_SAMPLES
    assert step > 2  # flat index 1 is not sampled
    value = 5 if name == "triangles" else 0.123
    changed = embree.shared_geometry([_scene_mesh(**{name: (1, value)})])
    assert len(built) == 2 and changed.scene is not first.scene
    embree.shared_geometry([_scene_mesh(**{name: (1, value)})])
    assert len(built) == 2  # and that one is reused in turn


def test_the_same_bits_tell_minus_zero_and_nan_apart():
    a = np.array([0.0, 1.0, np.nan])
    assert embree._same_bits(a, a.copy())
    assert not embree._same_bits(a, np.array([-0.0, 1.0, np.nan]))
    assert not embree._same_bits(a, a.astype(np.float32))
    assert not embree._same_bits(a[:2], a)


def test_flat_shading_toggled_builds_a_new_bvh(monkeypatch):
    embree.GEOMETRY_CACHE.clear()
    built = _counting_builds(monkeypatch)
    pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    actor = pl.add_mesh(pv.Sphere(), smooth_shading=True)
    lighting = vl.Lighting([vl.PointLight((2, -2, 3))])
    vl.raytrace(pl, lighting, max_depth=0)
    actor.prop.interpolation = "flat"
    vl.raytrace(pl, lighting, max_depth=0)
    assert len(built) == 2


def _gl_renders(pl: pv.Plotter) -> list:
    count: list = []
    pl.ren_win.AddObserver("StartEvent", lambda *_: count.append(1))
    return count


def test_a_traced_figure_without_gl_layers_renders_nothing_in_gl():
    pl = _plot()
    renders = _gl_renders(pl)
    res = vl.raytrace(pl, vl.Lighting([vl.PointLight((2, -2, 3))]), max_depth=0)
    assert renders == [] and res.layers == []
    assert (res.linear.max(-1) > 0).mean() > 0.3  # the sphere and the floor are there
    # PyVista's own first screenshot still renders, with the cameras the tracer saw
    camera = pl.camera_position
    assert pl.screenshot(return_img=True).shape == (48, 64, 3) and len(renders) >= 1
    assert pl.camera_position == camera


def test_a_figure_with_an_overlay_renders_it():
    pl = _plot()
    pl.add_text("a title", font_size=10)
    renders = _gl_renders(pl)
    res = vl.raytrace(pl, vl.Lighting([vl.PointLight((2, -2, 3))]), max_depth=0)
    assert len(renders) >= 1 and len(res.layers) == 1


def _surface_calls(monkeypatch) -> list:
    """Every fan triangulation the scene's extraction makes (a surface not reused)."""
    from vislight.plots import scene

    calls: list = []
    real = scene._fan_triangles

    def counting(surf):
        calls.append(1)
        return real(surf)

    monkeypatch.setattr(scene, "_fan_triangles", counting)
    return calls


def _fresh_linear(pl: pv.Plotter, lighting: vl.Lighting, monkeypatch) -> np.ndarray:
    """The plot traced with nothing kept from before (no surface, no BVH)."""
    from vislight.plots import scene

    with monkeypatch.context() as m:
        m.setattr(scene, "SURFACE_CACHE", None)
        m.setattr(embree, "GEOMETRY_CACHE", None)
        return vl.raytrace(pl, lighting, max_depth=0).linear


def test_a_second_frame_reuses_the_surfaces_as_read_only_arrays(monkeypatch):
    from vislight.plots import scene

    scene.SURFACE_CACHE.clear()
    calls = _surface_calls(monkeypatch)
    pl = _plot()
    lighting = vl.Lighting([vl.AmbientLight(0.2), vl.PointLight((2, -2, 3))])
    vl.raytrace(pl, lighting, max_depth=0)
    assert len(calls) == 2  # the sphere and the plane
    first = vl.Scene.from_plotter(pl).meshes
    pl.camera.azimuth = 25.0
    moved = vl.raytrace(pl, lighting, max_depth=0)
    assert len(calls) == 2  # nothing triangulated again
    again = vl.Scene.from_plotter(pl).meshes
    for a, b in zip(first, again, strict=True):
        for name in ("points", "triangles", "normals", "face_normals"):
            assert getattr(a, name) is getattr(b, name)
            assert not getattr(b, name).flags.writeable  # nobody can change them in place
    with pytest.raises(ValueError, match="read-only"):
        again[0].points[0, 0] = 1.0
    np.testing.assert_array_equal(moved.linear, _fresh_linear(pl, lighting, monkeypatch))


def _sphere_plot() -> tuple[pv.Plotter, pv.PolyData, object]:
    pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    sphere = pv.Sphere()
    actor = pl.add_mesh(sphere, smooth_shading=True)
    pl.add_mesh(pv.Plane(i_size=4, j_size=4).translate((0, 0, -0.5)))
    return pl, sphere, actor


@pytest.mark.parametrize("change", ["points", "normals", "position", "interpolation"])
def test_a_surface_changed_through_pyvista_is_extracted_again(monkeypatch, change):
    from vislight.plots import scene

    scene.SURFACE_CACHE.clear()
    pl, sphere, actor = _sphere_plot()
    mesh = actor.mapper.dataset  # the data the mapper draws (PyVista's copy of it)
    lighting = vl.Lighting([vl.AmbientLight(0.2), vl.PointLight((2, -2, 3))])
    before = vl.raytrace(pl, lighting, max_depth=0).linear
    calls = _surface_calls(monkeypatch)
    if change == "points":  # through PyVista's array: VTK's modified time moves
        mesh.points[:, 2] *= 0.5
    elif change == "normals":
        mesh.point_data["Normals"][:] = -np.asarray(mesh.point_data["Normals"])
    elif change == "position":
        actor.position = (0.3, 0.0, 0.0)
    else:
        actor.prop.interpolation = "flat"
    after = vl.raytrace(pl, lighting, max_depth=0).linear
    assert len(calls) == 1  # the changed sphere, not the plane
    assert not np.array_equal(before, after)
    np.testing.assert_array_equal(after, _fresh_linear(pl, lighting, monkeypatch))


def test_culled_surfaces_are_culled_again_from_each_camera(monkeypatch):
    from vislight.plots import scene

    scene.SURFACE_CACHE.clear()
    pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    pl.add_mesh(pv.Sphere(), culling="front", smooth_shading=True)
    lighting = vl.Lighting([vl.AmbientLight(0.2), vl.PointLight((0, 0, 0), shadows=False)])
    vl.raytrace(pl, lighting, max_depth=0)
    calls = _surface_calls(monkeypatch)
    for azimuth in (40.0, 80.0):
        pl.camera.azimuth = azimuth
        moved = vl.raytrace(pl, lighting, max_depth=0).linear
        assert calls == []  # the triangles reused, the culling made anew
        assert moved.max() > 0  # the inside of the sphere, lit from its centre
        np.testing.assert_array_equal(moved, _fresh_linear(pl, lighting, monkeypatch))
        calls.clear()


def test_points_that_are_not_finite_are_warned_about_in_every_frame():
    from vislight.plots import scene

    scene.SURFACE_CACHE.clear()
    pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    sphere = pv.Sphere()
    sphere.points[5] = np.nan
    pl.add_mesh(sphere, name="broken")
    lighting = vl.Lighting([vl.PointLight((2, -2, 3))])
    for _ in range(2):  # a dropped point is never kept: each frame says so
        with pytest.warns(vl.NonFiniteGeometryWarning, match="broken"):
            vl.raytrace(pl, lighting, max_depth=0)
    assert len(scene.SURFACE_CACHE) == 0


def test_keep_geometries_turns_both_caches_off_and_on(monkeypatch):
    from vislight.plots import scene

    monkeypatch.setattr(scene, "SURFACE_CACHE", scene.SURFACE_CACHE)
    monkeypatch.setattr(embree, "GEOMETRY_CACHE", embree.GEOMETRY_CACHE)
    vl.batch.keep_geometries(False)
    assert scene.SURFACE_CACHE is None and embree.GEOMETRY_CACHE is None
    calls = _surface_calls(monkeypatch)
    pl = _plot()
    lighting = vl.Lighting([vl.PointLight((2, -2, 3))])
    vl.raytrace(pl, lighting, max_depth=0)
    vl.raytrace(pl, lighting, max_depth=0)
    assert len(calls) == 4  # every frame extracts both surfaces
    vl.batch.keep_geometries(True)
    assert scene.SURFACE_CACHE is not None and embree.GEOMETRY_CACHE is not None


def test_the_surfaces_kept_stay_within_their_byte_budget(monkeypatch):
    from vislight.plots import scene

    scene.SURFACE_CACHE.clear()
    monkeypatch.setattr(scene, "SURFACE_CACHE_BYTES", 1)
    pl = _plot()
    vl.raytrace(pl, vl.Lighting([vl.PointLight((2, -2, 3))]), max_depth=0)
    assert len(scene.SURFACE_CACHE) == 1  # only the newest surface, the plane
    (entry,) = scene.SURFACE_CACHE.values()
    assert entry[3] > entry[2][0].nbytes  # its arrays and the VTK data it holds
