"""vislight.plots.readback: the world point under every pixel, read from the depth buffer.

Against planes whose equation is known: every covered pixel's point lies on the plane
(to the depth buffer's precision), inside the plane's bounds, and on its pixel's ray;
uncovered pixels are masked and NaN.
"""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

from vislight.plots.readback import rendered_rgb, unproject, world_points


def _plotter(size=(64, 48), parallel=False):
    pl = pv.Plotter(off_screen=True, window_size=list(size))
    pl.ren_win.SetMultiSamples(0)
    if parallel:
        pl.enable_parallel_projection()
    return pl


@pytest.mark.parametrize("parallel", [False, True])
def test_world_points_lie_on_a_known_tilted_plane(parallel):
    normal = np.array([0.3, -0.4, 1.0]) / np.linalg.norm([0.3, -0.4, 1.0])
    centre = np.array([0.2, -0.1, 0.3])
    pl = _plotter(parallel=parallel)
    pl.add_mesh(pv.Plane(center=centre, direction=normal, i_size=1.5, j_size=1.0))
    pl.camera_position = [(0.5, -1.0, 4.0), (0.2, -0.1, 0.3), (0, 1, 0)]
    if parallel:
        pl.camera.parallel_scale = 1.2  # half the view's height, world units
    pts, covered = world_points(pl)
    assert pts.shape == (48, 64, 3) and covered.dtype == bool
    assert 0.1 < covered.mean() < 0.95  # the plane, and background around it
    on = pts[covered]
    distance = (on - centre) @ normal
    assert np.abs(distance).max() < 2e-3  # 24-bit depth over the clipping range
    assert np.isnan(pts[~covered]).all()
    # inside the plane's extent (its diagonal from the centre)
    assert np.linalg.norm(on - centre, axis=1).max() <= np.hypot(0.75, 0.5) + 1e-2


def test_each_point_is_on_its_pixels_ray():
    pl = _plotter()
    pl.add_mesh(pv.Plane(center=(0, 0, 0), direction=(0, 0, 1), i_size=3, j_size=3))
    pl.camera_position = [(0.4, -0.7, 3.0), (0, 0, 0), (0, 1, 0)]
    pts, covered = world_points(pl)
    near, far = unproject(pl, -1.0), unproject(pl, 1.0)
    d = far - near
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    off_ray = np.cross(pts - near, d)[covered]
    assert np.linalg.norm(off_ray, axis=1).max() < 1e-6
    np.testing.assert_allclose(pts[covered][:, 2], 0.0, atol=2e-3)


def test_unproject_near_plane_centre_is_on_the_view_axis():
    pl = _plotter(size=(33, 25))  # odd sizes: a pixel centre on the axis
    pl.add_mesh(pv.Sphere())
    pl.camera_position = [(0, 0, 5), (0, 0, 0), (0, 1, 0)]
    pl.render()
    near = unproject(pl, -1.0)
    centre = near[12, 16]
    np.testing.assert_allclose(centre[:2], 0.0, atol=1e-9)
    assert 0.0 < centre[2] < 5.0  # between the eye and the focal point
    # rows go down the image: the top row is above the axis
    assert near[0, 16, 1] > 0 > near[-1, 16, 1]


def test_rendered_rgb_is_the_screenshot_in_zero_one():
    pl = _plotter(size=(32, 24))
    pl.set_background((1.0, 0.0, 0.0))
    img = rendered_rgb(pl)
    assert img.shape == (24, 32, 3) and img.dtype == np.float64
    np.testing.assert_allclose(img[0, 0], (1.0, 0.0, 0.0))


def test_an_empty_scene_covers_nothing():
    pl = _plotter(size=(32, 24))
    pts, covered = world_points(pl)
    assert not covered.any() and np.isnan(pts).all()


def test_the_tracers_camera_rays_are_the_depth_buffers_rays():
    """Scene.camera (what the ray tracer shoots) and readback.unproject agree per pixel."""
    from vislight.plots.scene import Scene

    pl = _plotter(size=(40, 30))
    pl.add_mesh(pv.Sphere())
    pl.camera_position = [(1.0, -2.0, 3.0), (0.1, 0.0, 0.0), (0, 0, 1)]
    pl.render()
    origins, dirs = Scene.from_plotter(pl).camera.rays(40, 30)
    near, far = unproject(pl, -1.0).reshape(-1, 3), unproject(pl, 1.0).reshape(-1, 3)
    d = far - near
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    np.testing.assert_allclose(dirs, d, atol=1e-9)
