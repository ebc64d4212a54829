"""GL layers of a figure (vislight.plots.overlays): premultiplied, exact where opaque, restored."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.plots.overlays import Layer, gl_layer, overlay_layer, read_window
from vislight.plots.scene import Window


def _figure() -> pv.Plotter:
    pl = pv.Plotter(off_screen=True, shape=(1, 2), window_size=(200, 100))
    pl.ren_win.SetMultiSamples(0)
    s = pv.Sphere()
    s["height"] = s.points[:, 2]
    pl.add_mesh(s, scalars="height")
    pl.add_title("Figure", font_size=8)
    pl.add_axes()
    pl.subplot(0, 1)
    pl.add_mesh(pv.Cube(), color="orange")
    pl.add_text("b", position="lower_left", font_size=8)
    pl.set_background("white", top="lightblue")
    pl.screenshot(return_img=True)  # PyVista places the cameras on the first render
    return pl


def _three_d_only(pl: pv.Plotter, scale: int = 1) -> np.ndarray:
    """The GL figure without its 2D layer (2D actors hidden, widget renderers off)."""
    hidden = []
    for ren in pl.renderers:
        props = ren.GetViewProps()
        props.InitTraversal()
        for a in [props.GetNextProp() for _ in range(props.GetNumberOfItems())]:
            if a.GetVisibility() and not a.IsA("vtkProp3D"):
                a.SetVisibility(False)
                hidden.append(a)
    widget = [r for r in pl.ren_win.GetRenderers() if all(r is not m for m in pl.renderers)]
    for r in widget:
        r.SetDraw(False)
    img = read_window(pl.ren_win, scale)
    for a in hidden:
        a.SetVisibility(True)
    for r in widget:
        r.SetDraw(True)
    return img


@pytest.mark.parametrize("scale", [1, 2])
def test_overlay_layer_over_the_3d_image_is_the_gl_figure(scale):
    pl = _figure()
    full = read_window(pl.ren_win, scale).astype(float)
    under = _three_d_only(pl, scale).astype(float) / 255
    layer = overlay_layer(pl, Window.from_plotter(pl), scale=scale)
    assert layer.color.shape == (100 * scale, 200 * scale, 3)
    got = np.floor(layer.over(under) * 255 + 0.5)  # to 8 bits, as the PNG
    diff = np.abs(got - full)
    opaque = layer.transmittance.max(-1) == 0
    assert opaque.sum() > 50 * scale**2  # the title, the bar, the text
    assert diff[opaque].max() < 1e-9  # exact where the overlay is opaque
    # Antialiased edges: the two 8-bit readbacks each round, so within two levels.
    assert diff.max() <= 2.0
    assert (diff > 1).mean() < 0.002
    # and the plotter is as it was
    np.testing.assert_array_equal(read_window(pl.ren_win, scale), full.astype(np.uint8))


def test_overlay_layer_scales_its_fonts():
    pl = _figure()
    win = Window.from_plotter(pl)
    one = overlay_layer(pl, win, scale=1).coverage.sum()
    two = overlay_layer(pl, win, scale=2).coverage.sum()
    assert two == pytest.approx(4 * one, rel=0.15)


def test_gl_layer_draws_volumes_and_lines_behind_and_in_front_of_traced_surfaces():
    pl = pv.Plotter(off_screen=True, window_size=(120, 90))
    pl.ren_win.SetMultiSamples(0)
    pl.set_background("black")
    vol = pv.ImageData(dimensions=(10, 10, 10), spacing=(0.2, 0.2, 0.2), origin=(-1, -1, -1))
    vol["v"] = np.linspace(0, 1, vol.n_points)
    pl.add_volume(vol, scalars="v", opacity="linear", show_scalar_bar=False)
    pl.add_mesh(pv.Sphere(radius=0.4, center=(0, 0, 1.3)), color="red", name="ball")
    pl.add_mesh(pv.Line((-1.5, -1.5, 2), (1.5, 1.5, 2)), color="blue", line_width=4)
    pl.camera_position = [(0, 0, 6), (0, 0, 0), (0, 1, 0)]
    pl.screenshot(return_img=True)
    full = read_window(pl.ren_win).astype(float)
    win = Window.from_plotter(pl)
    assert len(win.scenes[0].gl_props) == 2
    layer = gl_layer(pl, win)
    # Under the layer, the traced surface: here the same sphere as GL draws it alone.
    for name in list(pl.actors):
        if name != "ball":
            pl.remove_actor(name)
    under = read_window(pl.ren_win).astype(float) / 255
    diff = np.abs(layer.over(under) * 255 - full)
    assert np.percentile(diff, 99) <= 2.0
    # The blue line in front of the sphere is opaque in the layer; the sphere, in front of
    # the volume, hides it (the layer transmits everything there); the volume beside it
    # is translucent.
    t = layer.transmittance.mean(-1)
    assert (t == 0).sum() > 50
    assert t[53, 68] == 1.0  # on the sphere, off the line: nothing in front of it
    assert ((t > 0.05) & (t < 0.95)).sum() > 100  # the translucent volume


def test_no_layers_where_there_is_nothing_to_draw():
    pl = pv.Plotter(off_screen=True, window_size=(40, 30))
    pl.add_mesh(pv.Sphere())
    win = Window.from_plotter(pl)
    assert overlay_layer(pl, win) is None
    assert gl_layer(pl, win) is None
    with pytest.raises(ValueError, match="layer is 1x1 px, the image 2x2"):
        Layer(np.zeros((1, 1, 3)), np.ones((1, 1, 3))).over(np.zeros((2, 2, 3)))


def test_background_images_lie_under_the_traced_image(tmp_path):
    """A background image (its own renderer behind the plot's) is read from GL and the
    missed rays return it: the figure's background is GL's, no warning, and the traced
    sphere is traced (the layers do not hold a stale GL frame)."""
    import warnings

    img = tmp_path / "bg.png"
    from PIL import Image

    Image.fromarray(np.full((8, 8, 3), 200, np.uint8)).save(img)
    pl = pv.Plotter(off_screen=True, window_size=(40, 30))
    pl.ren_win.SetMultiSamples(0)
    pl.add_mesh(pv.Sphere(), color="red")
    pl.add_title("t")
    pl.add_background_image(str(img))
    gl = pl.screenshot(return_img=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error", vl.ApproximationWarning)
        res = vl.raytrace(pl, vl.Lighting.from_plotter(pl), max_depth=0)
    assert res.linear[4, 20] == pytest.approx([200 / 255] * 3)  # the image, under the trace
    red, green = res.linear[15, 20, :2]
    assert red > 0.3 and green < 0.05  # the sphere, traced
    assert all(layer.coverage[15, 20] == 0 for layer in res.layers)
    corner = (np.clip(res.image[1, 1], 0, 1) * 255 + 0.5).astype(int)  # letterbox: black
    assert np.abs(corner - gl[1, 1, :3].astype(int)).max() <= 1
