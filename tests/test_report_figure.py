"""Issue 12: a ray-traced report figure held against the shader backend's GL figure."""

from __future__ import annotations

import numpy as np
import pytest

import vislight as vl
from vislight.apps.figure import report_plotter
from vislight.plots.overlays import overlay_layer
from vislight.plots.scene import Window

SIZE = (240, 120)


@pytest.fixture(scope="module")
def figures():
    """The figure ray traced (shadows off, max_depth=0: the local model) and through GL."""
    pl, lighting = report_plotter(SIZE, n_points=60)
    res = vl.raytrace(pl, lighting, max_depth=0, shadows=False)
    win = Window.from_plotter(pl)
    layer = overlay_layer(pl, win)
    hidden = {}
    for name in ("cloud", "tube0", "tube1", "tube2"):  # GL coverage of points, tubes
        hidden[name] = _without(pl, lighting, name)
    lighting.apply(pl, backend="shader")
    gl = pl.screenshot(return_img=True).astype(float)
    lighting.remove(pl)
    traced_without = {
        name: _without(pl, lighting, name, traced=True) for name in ("cloud", "tube0")
    }
    yield pl, lighting, res, gl, layer, hidden, traced_without, win
    pl.close()


def _actor(pl, name):
    for ren in pl.renderers:
        if name in ren.actors:
            return ren.actors[name]
    raise KeyError(name)


def _without(pl, lighting, name, traced=False):
    actor = _actor(pl, name)
    actor.SetVisibility(False)
    try:
        if traced:
            return vl.raytrace(pl, lighting, max_depth=0, shadows=False).image * 255
        lighting.apply(pl, backend="shader")
        img = pl.screenshot(return_img=True).astype(float)
        lighting.remove(pl)
        return img
    finally:
        actor.SetVisibility(True)


def test_both_subplots_at_their_sizes(figures):
    pl, _, res, gl, _, _, _, win = figures
    assert res.image.shape == gl.shape == (SIZE[1], SIZE[0], 3)
    assert res.stats["renderers"] == 2
    assert [win.pixel_box(i) for i in (0, 1)] == [(0, 0, 120, 120), (120, 0, 120, 120)]
    img = res.image * 255
    # Each subplot's own background at its corners (a gradient on the left).
    np.testing.assert_allclose(img[-1, 0], gl[-1, 0], atol=1.5)
    np.testing.assert_allclose(img[0, 0], gl[0, 0], atol=1.5)
    np.testing.assert_allclose(img[-1, -1], gl[-1, -1], atol=1.5)


def test_overlays_are_identical(figures):
    _, _, res, gl, layer, _, _, _ = figures
    img = np.floor(res.image * 255 + 0.5)
    opaque = layer.transmittance.max(-1) == 0
    assert opaque.sum() > 200  # title, scalar bar, labels
    np.testing.assert_array_equal(img[opaque], gl[opaque])
    # Antialiased overlay pixels over the right subplot's plain background (the same
    # colour under them in both figures): within the 8-bit rounding of the two readbacks.
    partial = (layer.coverage > 0) & ~opaque
    under = np.floor(np.clip(res.linear, 0, 1) * 255 + 0.5)  # the traced image alone
    plain = np.all(under == np.floor(0.96 * 255 + 0.5), axis=-1)
    plain[:, :120] = False
    assert (partial & plain).sum() > 50
    assert np.abs(img - gl)[partial & plain].max() <= 2.0


def test_the_checker_texture_is_there(figures):
    pl, _, res, gl, _, _, _, _ = figures
    img = res.image * 255
    # On the globe (red and white checker), green / red tells a white from a red square
    # whatever the lighting: the same squares in both figures.
    cx, cy = _centre_px(pl, (-1.1, 0.4, 0.8), 0)
    box = (slice(cy - 10, cy + 10), slice(cx - 10, cx + 10))
    ratio_rt = img[box][..., 1] / np.maximum(img[box][..., 0], 1)
    ratio_gl = gl[box][..., 1] / np.maximum(gl[box][..., 0], 1)
    white_rt, white_gl = ratio_rt > 0.5, ratio_gl > 0.5
    assert 0.2 < white_gl.mean() < 0.8  # a checker, not one colour
    assert (white_rt == white_gl).mean() > 0.9


def _centre_px(pl, point, index):
    ren = pl.renderers[index]
    ren.SetWorldPoint(*point, 1.0)
    ren.WorldToDisplay()
    x, y, _ = ren.GetDisplayPoint()
    return int(x), int(SIZE[1] - y)


@pytest.mark.parametrize("name", ["cloud", "tube0"])
def test_points_and_tubes_are_drawn_where_gl_draws_them(figures, name):
    _, _, res, gl, _, hidden, traced_without, _ = figures
    img = res.image * 255
    gl_mask = np.abs(gl - hidden[name]).max(-1) > 12
    rt_mask = np.abs(img - traced_without[name]).max(-1) > 12
    assert gl_mask.sum() > 30
    iou = (gl_mask & rt_mask).sum() / (gl_mask | rt_mask).sum()
    assert iou > 0.7, iou


def test_points_cast_shadows_on_the_plane(figures):
    pl, lighting, res, _, _, _, _, _ = figures
    lit = vl.raytrace(pl, lighting, max_depth=0, shadows=True)
    floor_only = np.abs(lit.linear - res.linear).max(-1) > 0.02
    assert floor_only[:, :120].sum() > 200  # shadows in the left subplot
    # The cloud's own shadows: gone when the cloud is hidden.
    cloud = _actor(pl, "cloud")
    cloud.SetVisibility(False)
    try:
        no_cloud = vl.raytrace(pl, lighting, max_depth=0, shadows=True)
    finally:
        cloud.SetVisibility(True)
    cast = (lit.linear < no_cloud.linear - 0.02).any(-1)  # darker with the cloud
    assert cast.sum() > 30


def test_scale_two_has_twice_the_pixels_and_the_same_overlays_scaled():
    pl, lighting = report_plotter(SIZE, n_points=20)
    res = vl.raytrace(pl, lighting, max_depth=0, shadows=False, scale=2)
    assert res.image.shape == (2 * SIZE[1], 2 * SIZE[0], 3)
    lighting.apply(pl, backend="shader")
    gl2 = pl.screenshot(return_img=True, scale=2).astype(float)
    lighting.remove(pl)
    assert gl2.shape == res.image.shape
    layer = overlay_layer(pl, Window.from_plotter(pl), scale=2)
    one = overlay_layer(pl, Window.from_plotter(pl), scale=1)
    opaque = layer.transmittance.max(-1) == 0
    img = np.floor(res.image * 255 + 0.5)
    np.testing.assert_array_equal(img[opaque], gl2[opaque])
    # Scaled, not merely repeated: about four times the covered area (fonts are hinted
    # at each size, so not exactly 4; measured 3.4 here).
    assert 3.0 < layer.coverage.sum() / one.coverage.sum() < 5.0
    pl.close()
