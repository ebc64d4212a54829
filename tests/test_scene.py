"""Scene extraction of a whole PyVista window: renderers, points, tubes, textures, GL props."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.plots.scene import Scene, Window


def _plotter(**kw) -> pv.Plotter:
    pl = pv.Plotter(off_screen=True, **kw)
    pl.ren_win.SetMultiSamples(0)
    return pl


def test_every_subplot_with_its_viewport_camera_and_background():
    pl = _plotter(shape=(1, 2), window_size=(160, 80))
    pl.add_mesh(pv.Sphere())
    pl.set_background("red", top="blue", all_renderers=False)
    pl.subplot(0, 1)
    pl.add_mesh(pv.Cube())
    pl.set_background("green", all_renderers=False)
    pl.camera_position = [(5, 0, 0), (0, 0, 0), (0, 0, 1)]
    win = Window.from_plotter(pl)
    assert [s.window_size for s in win.scenes] == [(80, 80), (80, 80)]
    assert [s.viewport for s in win.scenes] == [(0.0, 0.0, 0.5, 1.0), (0.5, 0.0, 1.0, 1.0)]
    assert [win.pixel_box(i) for i in (0, 1)] == [(0, 0, 80, 80), (80, 0, 80, 80)]
    assert win.pixel_box(1, scale=2) == (160, 0, 160, 160)
    first, second = win.scenes
    np.testing.assert_allclose(first.background, (1, 0, 0))
    np.testing.assert_allclose(first.background_top, (0, 0, 1))
    assert second.background_top is None
    np.testing.assert_allclose(second.camera.position, (5, 0, 0))
    assert first.meshes[0].n_triangles != second.meshes[0].n_triangles
    # An empty subplot is kept (its background is part of the figure).
    pl2 = _plotter(shape=(1, 2), window_size=(40, 20))
    pl2.add_mesh(pv.Sphere())
    assert Window.from_plotter(pl2).scenes[1].is_empty
    # A window with nothing to trace is a window of empty scenes (the GL layers draw it).
    assert all(sc.is_empty for sc in Window.from_plotter(_plotter(window_size=(20, 20))).scenes)
    with pytest.raises(ValueError, match="scene is empty"):
        Scene.from_plotter(_plotter(window_size=(20, 20)))


def test_points_as_spheres_are_the_gl_point_size_at_their_depth():
    pl = _plotter(window_size=(120, 100))
    pts = np.random.default_rng(0).random((50, 3))
    pl.add_points(pts, point_size=12, render_points_as_spheres=True, scalars=pts[:, 0])
    pl.camera_position = [(0.5, 0.5, 4), (0.5, 0.5, 0.5), (0, 1, 0)]
    scene = Scene.from_plotter(pl)
    assert not scene.meshes and len(scene.points) == 1
    p = scene.points[0]
    assert p.spheres and p.n_points == 50
    np.testing.assert_allclose(p.centers, pts)
    # The documented rule: half the point size, in world units at the point's depth, the
    # sphere that holds VTK's sprite (D / z larger at the distance D off the view axis,
    # and 0.1%).
    pixel = 2 * 3.5 * np.tan(np.radians(30) / 2) / 100
    assert scene.pixel_size() == pytest.approx(pixel)
    z = 4 - pts[:, 2]
    dist = np.linalg.norm(pts - np.array([0.5, 0.5, 4]), axis=1)
    np.testing.assert_allclose(p.radius, 1.001 * 6 * pixel * z / 3.5 * dist / z)
    assert p.impostor
    assert p.colors.shape == (50, 3) and np.ptp(p.colors[:, 0]) > 0.3


def test_plain_points_are_screen_squares_of_the_point_size():
    """VTK draws a plain point as a square of point_size pixels at any depth: each point
    is a camera-facing square of that many pixels at its depth, on the pixel grid (its
    centre within half a pixel of the point), unlit (no normals)."""
    pl = _plotter(window_size=(120, 100))
    pts = np.random.default_rng(0).random((50, 3))
    pl.add_points(pts, point_size=12, scalars=pts[:, 0])
    pl.camera_position = [(0.5, 0.5, 4), (0.5, 0.5, 0.5), (0, 1, 0)]
    scene = Scene.from_plotter(pl)
    assert not scene.points and len(scene.meshes) == 1
    sq = scene.meshes[0]
    assert sq.n_triangles == 100 and not sq.lighting
    corners = sq.points.reshape(50, 4, 3)
    pixel = 2 * (4 - pts[:, 2]) * np.tan(np.radians(15)) / 100
    # half a pixel, and the 1/256 pixel llvmpipe snaps the position to
    assert np.all(np.abs(corners.mean(1) - pts)[:, :2] <= (0.5 + 1 / 256) * pixel[:, None])
    side = corners[:, 1, 0] - corners[:, 0, 0]
    np.testing.assert_allclose(side, 12 * pixel)
    np.testing.assert_allclose(corners[:, :, 2], pts[:, None, 2].repeat(4, 1))  # facing
    assert sq.point_colors.shape == (200, 3)


def test_the_point_size_rule_matches_gl_sphere_coverage_at_the_focal_point():
    pl = _plotter(window_size=(120, 100))
    pl.set_background("black")
    pl.add_points(np.zeros((1, 3)), point_size=20, render_points_as_spheres=True,
                  color="white", lighting=False)  # fmt: skip
    pl.camera_position = [(0, 0, 5), (0, 0, 0), (0, 1, 0)]
    covered = int((pl.screenshot(return_img=True).max(-1) > 20).sum())
    radius_px = Scene.from_plotter(pl).points[0].radius / Scene.from_plotter(pl).pixel_size()
    assert radius_px == pytest.approx(10 * 1.001)  # the sphere holding the sprite's disc
    assert covered == pytest.approx(np.pi * radius_px**2, rel=0.03)


def test_lines_as_tubes_become_segments_plain_lines_and_volumes_stay_gl():
    pl = _plotter(window_size=(60, 40))
    spline = pv.Spline(np.array([[0, 0, 0], [1, 1, 0], [2, 0, 1], [3, 1, 1.0]]), 20)
    pl.add_mesh(spline, render_lines_as_tubes=True, line_width=8)
    pl.add_mesh(pv.Line((0, 0, 0), (1, 1, 1)), line_width=3, name="plain")
    vol = pv.ImageData(dimensions=(4, 4, 4))
    vol["v"] = np.arange(64.0)
    pl.add_volume(vol, name="vol", show_scalar_bar=False)
    scene = Scene.from_plotter(pl)
    (tubes,) = scene.tubes
    assert tubes.n_segments == 19
    assert np.all(tubes.segments[:, 1] == tubes.segments[:, 0] + 1)
    assert tubes.radius == pytest.approx(4 * scene.pixel_size())
    assert set(scene.gl_props) == {"plain", "vol"}


def test_textured_mesh_carries_its_texture_and_coordinates():
    pl = _plotter(window_size=(40, 30))
    sphere = pv.Sphere()
    sphere.texture_map_to_sphere(inplace=True)
    img = np.zeros((8, 8, 3), np.uint8)
    img[::2, ::2] = 255
    pl.add_mesh(sphere, texture=pv.Texture(img))
    (mesh,) = Scene.from_plotter(pl).meshes
    assert mesh.texture is not None and mesh.texture.size == (8, 8)
    assert mesh.tcoords.shape == (mesh.points.shape[0], 2)
    pl2 = _plotter(window_size=(40, 30))
    pl2.add_mesh(pv.Sphere())
    assert Scene.from_plotter(pl2).meshes[0].texture is None


def test_mixed_polydata_splits_into_triangles_points_and_lines():
    mesh = pv.Plane(i_resolution=2, j_resolution=2) + pv.PolyData(np.array([[0.0, 0, 1]]))
    mesh = mesh.merge(pv.Line((0, 0, 0), (0, 0, 1)), merge_points=False)
    pl = _plotter(window_size=(40, 30))
    actor = pl.add_mesh(mesh, name="mixed", render_points_as_spheres=True, point_size=5)
    vl.set_material(actor, vl.Material(diffuse=0.5))
    scene = Scene.from_plotter(pl)
    assert scene.meshes[0].n_triangles == 8
    assert scene.points[0].n_points == 1
    assert scene.gl_props == ["mixed"]  # its plain line stays with GL
    assert scene.meshes[0].material.diffuse_coefficient == 0.5


def test_compiled_face_normals_are_the_numpy_ones(monkeypatch):
    """Large meshes take their face normals from a compiled pass: the same values (to an
    ulp: numpy's einsum orders its sums by platform), degenerate triangles (zero normal)
    included."""
    import vislight.plots.scene as scene_module

    mesh = pv.Sphere(theta_resolution=30, phi_resolution=30)
    faces = mesh.regular_faces.copy()
    faces[5] = [faces[5, 0], faces[5, 0], faces[5, 1]]  # two corners the same: degenerate
    mesh = pv.PolyData(mesh.points, np.hstack([np.full((len(faces), 1), 3), faces]).ravel())
    pl = pv.Plotter(off_screen=True)
    pl.add_mesh(mesh)
    monkeypatch.setattr(scene_module, "COMPILED_MIN", 1)
    got = [vl.Scene.from_plotter(pl).meshes[0].face_normals]
    monkeypatch.setenv("VISLIGHT_NO_NUMBA", "1")
    got.append(vl.Scene.from_plotter(pl).meshes[0].face_normals)
    pl.close()
    assert got[0].shape == (len(faces), 3)
    assert np.array_equal(got[0][5], np.zeros(3))
    np.testing.assert_allclose(got[0], got[1], rtol=0, atol=4e-16)
    np.testing.assert_allclose(np.linalg.norm(np.delete(got[0], 5, axis=0), axis=1), 1.0)
