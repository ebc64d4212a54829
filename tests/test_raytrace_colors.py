"""The ray tracer's scalar colours, opacity and coverage against VTK's own picture.

Each plot is a small version of one of PyVista's image tests (benchmarks/pyvista_suite),
drawn by GL and traced with ``vl.raytrace(pl, vl.Lighting.from_plotter(pl))``; the
traced picture must be GL's: p99 of the largest channel difference over the covered
pixels <= 2/255, and the coverage (GL's alpha from a transparent screenshot, the tracer's
``alpha=True`` channel) the same pixels (IoU >= 0.9).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.plots.scene import Scene

SIZE = (120, 120)
SAME = 2.0 / 255.0


def _plotter() -> pv.Plotter:
    pl = pv.Plotter(off_screen=True, window_size=SIZE)
    pl.ren_win.SetMultiSamples(0)  # pixel comparisons: no MSAA edges (the tracer: 1 sample)
    pl.set_background((0.3, 0.3, 0.3))
    return pl


def _gl(pl: pv.Plotter) -> np.ndarray:
    """GL's picture, RGB and alpha in [0, 1] (as the suite reads it)."""
    pl.render()
    rgb = np.asarray(pl.screenshot(return_img=True))[..., :3]
    a = np.asarray(pl.screenshot(transparent_background=True, return_img=True))[..., 3:]
    return np.concatenate([rgb, a], -1).astype(np.float64) / 255.0


def _traced(pl: pv.Plotter) -> np.ndarray:
    with warnings.catch_warnings():
        warnings.simplefilter("error", vl.ApproximationWarning)  # no departure named
        lighting = vl.Lighting.from_plotter(pl)
        rgb = vl.raytrace(pl, lighting, max_depth=0).encoded("linear")[..., :3]
        a = vl.raytrace(pl, lighting, max_depth=0, alpha=True).image[..., 3:]
    return np.round(np.clip(np.concatenate([rgb, a], -1), 0, 1) * 255) / 255


def _compare(pl: pv.Plotter) -> tuple[float, float]:
    """``(p99, iou)`` of the traced picture against GL's."""
    ref = _gl(pl)
    img = _traced(pl)
    a, b = ref[..., 3] > 0.5, img[..., 3] > 0.5
    union = a | b
    assert union.any(), "nothing drawn"
    diff = np.abs(ref[..., :3] - img[..., :3]).max(-1)[union]
    return float(np.percentile(diff, 99)), float((a & b).sum() / union.sum())


def _grid() -> pv.ImageData:
    """A 9x9x9 grid with PyVista's uniform example's kind of point scalars (0 to 729)."""
    g = pv.ImageData(dimensions=(9, 9, 9))
    x, y, z = g.points.T
    g.point_data["s"] = x * y * z
    return g


def test_log_scale_maps_in_texture_space():
    """VTK interpolates the log-scaled texture coordinate, not the scalar: near a zero
    scalar the lowest colour spreads only a sliver into each cell."""
    g = _grid()
    pl = _plotter()
    pl.add_mesh(g, scalars="s", log_scale=True, clim=[-1, 729], show_scalar_bar=False)
    p99, iou = _compare(pl)
    assert p99 <= SAME and iou >= 0.9


def test_below_and_above_range_colours_on_quads():
    """The below/above-range texels at their places in the padded table, and each quad
    split into GL's two triangles (the other diagonal moves colours within the quad)."""
    g = _grid()
    pl = _plotter()
    pl.add_mesh(g, scalars="s", clim=[100, 500], below_color="blue", above_color="red",
                show_scalar_bar=False)  # fmt: skip
    p99, iou = _compare(pl)
    assert p99 <= SAME and iou >= 0.9


def test_nan_opacity_zero_is_not_covered():
    """NaN scalars with ``nan_opacity=0`` (cells with a NaN corner): not drawn by GL, and
    not covered in the tracer's alpha (1 less the weight straight through)."""
    g = _grid()
    s = g.point_data["s"].copy()
    s[s < s.mean()] = np.nan
    g.point_data["s"] = s
    pl = _plotter()
    pl.add_mesh(g, scalars="s", nan_opacity=0, show_scalar_bar=False)
    p99, iou = _compare(pl)
    assert p99 <= SAME and iou >= 0.9


def test_opacity_array_coverage_is_gls_alpha():
    """Per-point opacity: the alpha channel is the blended opacity, as GL's."""
    g = _grid()
    pl = _plotter()
    pl.add_mesh(g, scalars="s", opacity=g.point_data["s"] / 729.0, show_scalar_bar=False)
    p99, iou = _compare(pl)
    assert iou >= 0.9
    assert p99 <= 3 / 255  # the blend through several layers: within 8-bit rounding


def test_composite_log_scale_flipped_with_range_colours():
    """A composite dataset coloured by uint8 point scalars with a log scale, flipped
    colours and below/above-range colours (PyVista's test_plot_composite_many_options)."""
    mb = pv.MultiBlock([pv.Sphere(center=(i, 0, 0), radius=0.4) for i in range(2)])
    for block in mb:
        block["data"] = np.arange(block.n_points, dtype=np.uint8)
    pl = _plotter()
    pl.add_composite(mb, scalars="data", above_color="k", below_color="w", clim=[64, 192],
                     log_scale=True, flip_scalars=True, show_scalar_bar=False)  # fmt: skip
    p99, iou = _compare(pl)
    assert p99 <= SAME and iou >= 0.9


def test_constant_scalars_take_the_ranges_one_colour():
    """Scalars all equal (PyVista's test_plot_arrows: the arrows' magnitude): the range has
    zero width, VTK's texture coordinates are NaN and its texels all one colour."""
    sphere = pv.Sphere(radius=0.4)
    sphere["mag"] = np.full(sphere.n_points, 1.7320508)
    pl = _plotter()
    pl.add_mesh(sphere, scalars="mag", show_scalar_bar=False)
    p99, iou = _compare(pl)
    assert p99 <= SAME and iou >= 0.9


def test_gradient_background_is_opaque_in_the_alpha_channel():
    """VTK draws a gradient background opaque into a transparent screenshot; so does the
    tracer's alpha channel (an empty plot: the background alone)."""
    pl = _plotter()
    pl.set_background([0, 0, 0], top=[1, 1, 1])
    ref = _gl(pl)
    res = vl.raytrace(pl, vl.Lighting.from_plotter(pl), alpha=True)
    assert ref[..., 3].min() == 1.0
    assert res.image[..., 3].min() == 1.0
    pl = _plotter()
    sphere = pv.Sphere(radius=0.2)
    pl.add_mesh(sphere, scalars=sphere.points[:, 2], show_scalar_bar=False)
    pl.set_background([0, 0, 0], top=[1, 1, 1])
    res = vl.raytrace(pl, vl.Lighting.from_plotter(pl), alpha=True, max_depth=0)
    assert res.image[..., 3].min() == 1.0


def test_the_colour_texture_is_vtks():
    """The scene keeps VTK's colour texture and coordinates: 2 rows (numbers, NaN), the
    table plus a below- and an above-range texel."""
    g = _grid()
    pl = _plotter()
    pl.add_mesh(g, scalars="s", clim=[100, 500], n_colors=16, show_scalar_bar=False)
    pl.render()
    mesh = Scene.from_plotter(pl).meshes[0]
    assert mesh.color_texture.shape == (2, 18, 4)
    assert mesh.color_tcoords.shape == (mesh.points.shape[0], 2)
    assert np.all(mesh.color_tcoords[:, 1] == pytest.approx(0.49))


def test_fans_follow_gl():
    from vislight.plots.scene import _fan_triangles

    hexagon = pv.Polygon(n_sides=6)
    tris, of_poly = _fan_triangles(hexagon)
    assert tris.tolist() == [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5]]
    assert of_poly.tolist() == [0, 0, 0, 0]


def test_a_block_pyvista_never_initialised_is_traced():
    """A composite block VTK created can be an instance of PyVista's class whose __init__
    never ran (PyVista's classes override VTK's); the scene copies it through VTK."""
    sphere = pv.Sphere(radius=0.4)
    raw = pv.PolyData.__new__(pv.PolyData)  # as VTK makes them: no __init__
    raw.ShallowCopy(sphere)
    mb = pv.MultiBlock()
    mb.SetBlock(0, raw)
    pl = _plotter()
    pl.add_composite(mb, color="red")
    p99, iou = _compare(pl)
    assert p99 <= SAME and iou >= 0.9


@pytest.mark.parametrize("fused", [True, False])
def test_two_sided_lighting_turns_the_normal_where_the_face_is_back_facing(monkeypatch, fused):
    """A coarse smooth sphere (PyVista's test_plot_normals_smooth_shading): at its rim a
    front-facing triangle's interpolated normal points away from the viewer. GL turns the
    normal by the face (``gl_FrontFacing``), not by ``n.v``; so does the tracer, in the
    one-pass frame and in the wavefront alike."""
    import vislight.renderers.raytrace.options as options

    monkeypatch.setattr(options, "FUSED", fused)
    pl = _plotter()
    s = pv.Sphere(phi_resolution=5, theta_resolution=5)
    s.clear_data()
    pl.add_mesh(s, color="red", smooth_shading=True)
    p99, iou = _compare(pl)
    assert p99 <= SAME and iou >= 0.99, (p99, iou)
    # the rule matters here: by n.v the rim comes out lit where GL leaves it dark
    lighting = vl.Lighting.from_plotter(pl)
    traced = vl.raytrace(pl, lighting, max_depth=0)
    assert ("frame" in traced.stats["seconds"]) is fused
    pl.close()


def test_the_face_rule_changes_the_rim_of_a_coarse_sphere():
    """The light kernel with the face's mask against its ``n.v`` rule on the same hits:
    they differ at the rim (so the test above can fail)."""
    from vislight.kernel.specification import surface_frame

    # a front-facing triangle whose interpolated normal faces away from the viewer
    n = np.array([[0.0, -0.2, -1.0]])
    eye = np.array([0.0, 0.0, 5.0])
    by_nv, _, _ = surface_frame(np.zeros((1, 3)), n, eye=eye, two_sided=True)
    by_face, _, _ = surface_frame(
        np.zeros((1, 3)), n, eye=eye, two_sided=True, front_facing=np.array([True])
    )
    assert by_nv[0, 2] > 0 > by_face[0, 2]
