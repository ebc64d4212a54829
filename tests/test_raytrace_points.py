"""The ray tracer's points against VTK's own pixels (issue 22): plain points on llvmpipe's
pixel grid, points drawn over themselves, sphere points as VTK's sprites, point labels,
glyphs coloured at the top of a degenerate range, emissive Gaussian splats."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import pyvista as pv

import vislight as vl

SAME = 2.0 / 255.0


def _plotter(size=(120, 120)) -> pv.Plotter:
    pl = pv.Plotter(off_screen=True, window_size=list(size))
    pl.ren_win.SetMultiSamples(0)
    return pl


def _gl(pl: pv.Plotter) -> tuple[np.ndarray, np.ndarray]:
    """PyVista's picture (RGB in [0, 1]) and its coverage."""
    rgb = np.asarray(pl.screenshot(return_img=True))[..., :3] / 255.0
    cover = np.asarray(pl.screenshot(transparent_background=True, return_img=True))[..., 3] > 127
    return rgb, cover


def _traced(pl: pv.Plotter) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """The traced picture (rounded to 8 bits, as a screenshot), its coverage, and the
    ApproximationWarnings given."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        lighting = vl.Lighting.from_plotter(pl)
        rgb = vl.raytrace(pl, lighting, progress=False).encoded("linear")[..., :3]
        cover = vl.raytrace(pl, lighting, alpha=True, progress=False).image[..., 3] > 0.5
    said = [str(w.message) for w in caught if issubclass(w.category, vl.ApproximationWarning)]
    return np.round(rgb * 255) / 255, cover, said


def _compare(pl: pv.Plotter) -> tuple[float, float, list[str]]:
    """p99 of the largest channel difference over the pixels either covers, the coverage
    IoU, and the warnings (the rule of benchmarks/pyvista_suite)."""
    ref, ref_cover = _gl(pl)
    img, cover, said = _traced(pl)
    union = ref_cover | cover
    diff = np.abs(ref - img).max(-1)[union]
    return float(np.percentile(diff, 99)), float((ref_cover & cover).sum() / union.sum()), said


@pytest.mark.parametrize("size", [1, 2, 3, 4, 5, 2.5, 7])
@pytest.mark.parametrize("parallel", [True, False])
def test_plain_points_fill_the_pixels_gl_fills(size, parallel):
    """Points at window positions on and off pixel centres and edges (ties of the fill
    rule: a point of even size centred on a pixel centre, odd size on a pixel edge): the
    traced squares cover exactly the pixels llvmpipe fills. Before the snapping to
    1/256 pixel and the fill rule, ties came out a pixel off (test_plot_increment_point_size:
    a 10-pixel point one row too high)."""
    w, h = 100, 80
    pl = _plotter((w, h))
    xs = np.arange(8, 92, 12.0) + np.array([0, 0.5, 0.25, 0.75, 0.6, 1 / 1024, 0.125])
    ys = np.arange(8, 68, 12.0) + np.array([0, 0.5, 0.25, 0.75, 0.3])
    g = np.stack(np.meshgrid(xs, ys), -1).reshape(-1, 2)
    pl.add_points(np.c_[g, np.zeros(len(g))], point_size=size, color="w", lighting=False)
    pl.camera.position = (w / 2, h / 2, 100)
    pl.camera.focal_point = (w / 2, h / 2, 0)
    pl.camera.up = (0, 1, 0)
    if parallel:
        pl.enable_parallel_projection()
        pl.camera.parallel_scale = h / 2
    else:
        pl.camera.view_angle = 2 * np.degrees(np.arctan(h / 2 / 100))
    pl.camera.clipping_range = (1, 200)
    _, ref = _gl(pl)
    _, img, _ = _traced(pl)
    assert ref.sum() > 0
    assert np.array_equal(ref, img)


def test_increment_point_size_is_exact():
    """PyVista's test_plot_increment_point_size: a point of 10 pixels whose window row
    lies on a pixel edge once snapped."""
    pl = _plotter((150, 150))
    points = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 0], [1, 1, 0]], dtype=np.float32)
    pl.add_points(points + 1)
    pl.add_lines(points)
    pl.increment_point_size_and_line_width(5)
    p99, iou, _ = _compare(pl)
    assert p99 <= SAME and iou >= 0.99


@pytest.mark.parametrize("spheres", [False, True])
def test_points_drawn_once_per_cell_blend_as_gl_blends_them(spheres):
    """``show_vertices`` with ``vertex_opacity``: VTK draws a surface's points once per
    cell they belong to (a sphere's vertex about six times, its pole thirty), each time
    blended with the opacity; the traced points blend as one layer of ``1 - (1 - a)^n``.
    Before, every point was blended once (much fainter)."""
    pl = _plotter()
    pl.add_mesh(
        pv.Sphere(theta_resolution=12, phi_resolution=12),
        color="w",
        lighting=False,
        show_vertices=True,
        point_size=12,
        render_points_as_spheres=spheres,
        vertex_style="points",
        vertex_opacity=0.2,
        vertex_color="b",
    )
    _, iou, said = _compare(pl)
    assert iou >= 0.9
    assert any("translucent sphere points" in w for w in said) == spheres
    if spheres:
        name = pl.renderer.actors and [k for k in pl.renderer.actors if "vertices" in k][0]
        assert any(w.startswith(f"{name}:") for w in said)
    # where the points meet the surface they sit on (at its silhouette, near the poles'
    # thirty layers) a few pixels' order differs: under 1% of the pixels (before: 8-30%)
    ref, _ = _gl(pl)
    img, _, _ = _traced(pl)
    assert np.mean(np.abs(ref - img).max(-1) > SAME) < 0.01


def test_a_translucent_sphere_point_blends_once():
    """VTK's sprite is one fragment: a translucent sphere point is blended once (the
    traced sphere's far side is not drawn; before, it was blended twice)."""
    pl = _plotter((60, 60))
    pl.background_color = "white"
    pl.add_points(
        np.zeros((1, 3)),
        point_size=30,
        color="blue",
        render_points_as_spheres=True,
        opacity=0.5,
        lighting=False,
    )
    pl.camera_position = [(0.3, 0.2, 5), (0.3, 0.2, 0), (0, 1, 0)]
    ref, _ = _gl(pl)
    img, _, _ = _traced(pl)
    assert np.abs(ref - img).max() <= SAME


def test_lit_sphere_points_are_shaded_as_vtks_sprites():
    """Lit sphere points off the view axis: VTK shades its sprite with the view-space
    normal ``(x, y, sqrt(1 - x^2 - y^2))`` of the sprite coordinate, seen from the
    point's centre, whatever the perspective, never turned (a point's fragments all face
    the viewer); the traced sphere's own normals differed by up to about 60/255
    (test_plot_show_vertices_1), and its outline by a pixel off the view axis."""
    pl = _plotter()
    pts = np.array([[x, y, 0.0] for x in (-1.5, 0, 1.5) for y in (-1.5, 0, 1.5)])
    pl.add_points(pts, point_size=24, color="r", render_points_as_spheres=True)
    pl.camera_position = [(0, 0, 6), (0, 0, 0), (0, 1, 0)]
    pl.camera.view_angle = 60
    ref, ref_cover = _gl(pl)
    img, cover, _ = _traced(pl)
    assert np.array_equal(ref_cover, cover)
    assert np.percentile(np.abs(ref - img).max(-1)[cover], 99) <= SAME


def test_point_labels_hidden_by_traced_points_as_gl_hides_them():
    """``add_point_labels`` keeps the labels of visible points (vtkSelectVisiblePoints
    reads the depth buffer): the 2D layer is rendered over the traced props' depth, so a
    point behind another keeps its label hidden (before, both labels were drawn)."""
    pl = _plotter((160, 160))
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0.5, 0.5, 0.5], [1, 1, 1]])
    pl.add_point_labels(points, range(6), show_points=True, point_color="r", point_size=10)
    p99, _, _ = _compare(pl)
    assert p99 <= SAME


def test_glyphs_at_the_top_of_a_degenerate_range_keep_one_colour():
    """``pv.plot_arrows``-style glyphs with one magnitude: the range is a single value,
    and the scalar interpolated at a hit must not round above it (it came out in the
    top colour at random pixels). Interpolated scalars stay within their corners."""
    pl = _plotter()
    cent = np.array([[0, 0, 0], [1, 0, 0]])
    direction = np.array([[1, 1, 1], [-1, -1, -1]])
    pdata = pv.vector_poly_data(cent, direction)
    pl.add_mesh(pdata.glyph(orient="vectors", scale="mag"), show_scalar_bar=False)
    p99, iou, _ = _compare(pl)
    assert p99 <= SAME and iou >= 0.99


def test_emissive_gaussian_points_are_added_as_gl_adds_them():
    """``style="points_gaussian"`` with ``emissive=True``: VTK adds the splats to what
    lies under them (``glBlendFunc(GL_SRC_ALPHA, GL_ONE)``); the GL layer adds them to the
    traced picture (before, composited as coverage: up to 52/255 off over a grey
    background), and the missing alpha is named with the actor."""
    pl = _plotter()
    pl.background_color = (0.3, 0.3, 0.3)
    actor = pl.add_mesh(
        pv.Sphere(),
        color="b",
        style="points_gaussian",
        render_points_as_spheres=True,
        emissive=True,
        point_size=12,
        opacity=0.5,
    )
    ref, _ = _gl(pl)
    img, _, said = _traced(pl)
    assert np.percentile(np.abs(ref - img).max(-1), 99) <= SAME
    name = vl.actor_name(actor) if hasattr(vl, "actor_name") else None
    hit = [s for s in said if "points_gaussian" in s and "alpha" in s]
    assert hit
    if name is not None:
        assert any(name in s for s in hit)
