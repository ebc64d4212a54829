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
