"""The ray tracer on whole windows: spheres, discs, tubes, textures, subplots, overlays."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

import vislight as vl


def _plotter(size=(96, 72), **kw) -> pv.Plotter:
    pl = pv.Plotter(off_screen=True, window_size=list(size), **kw)
    pl.ren_win.SetMultiSamples(0)
    pl.set_background("black")
    return pl


LIGHT = vl.Lighting([vl.AmbientLight(0.1), vl.DistantLight((-0.3, -0.2, -1))])


def _top_down(pl, scale=1.5):
    pl.camera_position = [(0, 0, 10), (0, 0, 0), (0, 1, 0)]
    pl.camera.parallel_projection = True
    pl.camera.parallel_scale = scale


def test_point_spheres_are_exact_spheres():
    """One point as a sphere against the same sphere tessellated: the same pixels covered,
    and the shading difference is the tessellation's, shrinking as 1 / resolution (the
    largest at the outline: 0.021 at 100x100 facets, 0.0051 at 400, 0.0013 at 1600)."""
    pl = _plotter()
    pl.add_points(np.zeros((1, 3)), point_size=40, render_points_as_spheres=True, color="w")
    _top_down(pl)
    res = vl.raytrace(pl, LIGHT, max_depth=0, alpha=True)
    # the traced sphere holds VTK's sprite (a disc of 20 pixels; the rays outside it
    # pass through): 0.1% larger
    r = 20 * 3.0 / 72
    assert vl.Scene.from_plotter(pl).points[0].radius == pytest.approx(1.001 * r)
    assert res.stats["spheres"] == 1 and res.stats["triangles"] == 0
    errors = []
    for facets in (100, 400):
        ref = _plotter()
        sphere = pv.Sphere(radius=r, theta_resolution=facets, phi_resolution=facets)
        ref.add_mesh(sphere, color="w")
        _top_down(ref)
        want = vl.raytrace(ref, LIGHT, max_depth=0, alpha=True)
        cov, cov_ref = res.linear[..., 3] > 0, want.linear[..., 3] > 0
        assert np.count_nonzero(cov != cov_ref) <= 2  # at most a pixel centre on the outline
        both = cov & cov_ref
        errors.append(np.abs(res.linear[both] - want.linear[both])[:, :3].max())
    assert errors[1] < errors[0] / 3 and errors[1] < 1e-2


def test_plain_points_are_squares_and_tubes_are_cylinders():
    """A plain point is VTK's square of point_size pixels, unlit; a tube a cylinder."""
    pl = _plotter()
    pl.add_points(np.array([[-0.8, 0, 0]]), point_size=20, color="w")  # a plain point
    line = pv.Line((0.0, -1, 0), (0.0, 1, 0))
    pl.add_mesh(line, render_lines_as_tubes=True, line_width=16, color="w")
    _top_down(pl)
    res = vl.raytrace(pl, LIGHT, max_depth=0, alpha=True)
    assert res.stats["triangles"] == 2 and res.stats["segments"] == 1
    cov = res.linear[..., 3] > 0
    px = 3.0 / 72  # world size of a pixel
    j, i = np.mgrid[0:72, 0:96]
    x, y = (i + 0.5 - 48) * px, (36 - j - 0.5) * px
    square = (np.abs(x + 0.8) < 10 * px) & (np.abs(y) < 10 * px)
    tube = (np.abs(x) < 8 * px) & (np.abs(y) < 1 + 8 * px) & (np.hypot(np.abs(y) - 1, x) < 8 * px)
    tube |= (np.abs(x) < 8 * px) & (np.abs(y) <= 1)
    far = np.abs(np.abs(x) - 8 * px) > px  # away from the tube's outline
    assert np.array_equal(cov[far], (square | tube)[far])
    assert np.count_nonzero(square) == 400  # 20 x 20 pixels
    # Unlit, as VTK draws points without normals: one colour, ambient + diffuse.
    assert np.ptp(res.linear[square][:, 0]) == 0 and res.linear[square][0, 0] == 1.0
    # A tube's shading varies across it, as a cylinder's.
    across = res.linear[36, 40:56, 0]
    assert np.ptp(across[across > 0]) > 0.1


def test_textures_are_sampled_at_the_hit():
    """A textured plane, unlit, top-down: the tracer's pixels are the texels VTK draws."""
    img = np.random.default_rng(3).integers(0, 256, (6, 9, 3)).astype(np.uint8)
    pl = _plotter()
    actor = pl.add_mesh(pv.Plane(i_size=2, j_size=2), texture=pv.Texture(img), lighting=False,
                        color="white")  # fmt: skip
    vl.set_material(actor, vl.Material(ambient=0.0, diffuse=1.0, color=(1.0, 1.0, 1.0)))
    _top_down(pl, 1.0)
    gl = pl.screenshot(return_img=True).astype(float)
    res = vl.raytrace(pl, LIGHT, max_depth=0)
    got = np.floor(res.image * 255 + 0.5)
    inner = np.zeros(gl.shape[:2], bool)
    inner[2:-2, 14:-14] = True  # inside the plane
    assert np.abs(got - gl)[inner].max() <= 1.0


def test_reflections_see_textures():
    checker = np.zeros((2, 2, 3), np.uint8)
    checker[0, 0] = checker[1, 1] = 255
    pl = _plotter()
    wall = pv.Plane(center=(0, 1, 0.5), direction=(0, -1, 0), i_size=1, j_size=1)
    a = pl.add_mesh(wall, texture=pv.Texture(checker), lighting=False)
    vl.set_material(a, vl.Material(ambient=0.0, diffuse=1.0))
    mirror = pl.add_mesh(pv.Plane(i_size=4, j_size=4), color="black")
    vl.set_material(mirror, vl.Material(ambient=0, diffuse=0, specular=0, reflectivity=1.0))
    pl.camera_position = [(0, -3, 1.5), (0, 1, -0.5), (0, 0, 1)]
    direct = vl.raytrace(pl, LIGHT, max_depth=0).linear[..., 0]
    seen = vl.raytrace(pl, LIGHT, max_depth=1).linear[..., 0]
    mirrored = (seen > 0.9) & (direct < 0.1)  # white squares seen in the black mirror
    assert mirrored.sum() > 50
    # The reflection of the checker: its white squares, mirrored below the wall's edge.
    rows = np.flatnonzero(mirrored.any(1))
    assert rows.min() > np.flatnonzero((direct > 0.9).any(1)).max() - 12


def test_whole_window_two_subplots_each_at_its_size():
    pl = _plotter(size=(120, 60), shape=(1, 2))
    pl.add_mesh(pv.Sphere(), color="w")
    pl.set_background("red", all_renderers=False)
    pl.subplot(0, 1)
    pl.set_background("blue", all_renderers=False)
    pl.add_mesh(pv.Cube(), color="w")
    res = vl.raytrace(pl, LIGHT, max_depth=0, alpha=True)
    assert res.linear.shape == (60, 120, 4) and res.stats["renderers"] == 2
    np.testing.assert_allclose(res.linear[0, 0, :3], (1, 0, 0))
    np.testing.assert_allclose(res.linear[0, -1, :3], (0, 0, 1))
    left, right = res.linear[:, :60, 3] > 0, res.linear[:, 60:, 3] > 0
    assert left.sum() > 300 and right.sum() > 300
    two = vl.raytrace(pl, LIGHT, max_depth=0, scale=2)
    assert two.linear.shape == (120, 240, 3)
    with pytest.raises(ValueError, match="scale must be >= 1"):
        vl.raytrace(pl, LIGHT, scale=0)


def test_gl_props_are_named_when_overlays_are_off():
    pl = _plotter()
    pl.add_mesh(pv.Sphere(), color="w")
    pl.add_mesh(pv.Line((0, 0, 0), (1, 1, 1)), name="plain line")
    with pytest.warns(vl.ApproximationWarning, match="plain line: not traced"):
        vl.raytrace(pl, LIGHT, max_depth=0, overlays=False)
    res = vl.raytrace(pl, LIGHT, max_depth=0)  # the GL layer draws it
    assert res.stats["layers"] == 1
