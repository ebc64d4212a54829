"""Texture lookup as VTK's OpenGL pipeline samples it (vislight.plots.textures)."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.plots.textures import Texture, modulate


def _uv_map(w: int = 8, h: int = 6) -> Texture:
    """The analytic UV map: texel (i, j) has R = i / (w - 1), G = j / (h - 1)."""
    i, j = np.meshgrid(np.arange(w), np.arange(h))
    rgba = np.stack(
        [i / (w - 1), j / (h - 1), np.zeros_like(i, float), np.ones_like(i, float)], -1
    )
    return Texture(rgba.astype(float), wrap="clamp_to_edge")


def test_nearest_lookup_of_the_uv_map_returns_the_texel_under_s_t():
    tex = _uv_map()
    rng = np.random.default_rng(1)
    st = rng.random((500, 2))
    got = tex.sample(st)
    assert np.array_equal(got[:, 0], np.floor(st[:, 0] * 8) / 7)
    assert np.array_equal(got[:, 1], np.floor(st[:, 1] * 6) / 5)


def test_linear_lookup_of_the_uv_map_is_the_analytic_ramp():
    tex = _uv_map()
    tex.interpolate = True
    rng = np.random.default_rng(2)
    st = rng.random((500, 2))
    got = tex.sample(st)
    # Bilinear filtering reproduces a linear ramp exactly between texel centres, and
    # clamps to the edge texel within half a texel of the border.
    r = np.clip((8 * st[:, 0] - 0.5) / 7, 0, 1)
    g = np.clip((6 * st[:, 1] - 0.5) / 5, 0, 1)
    np.testing.assert_allclose(got[:, 0], r, atol=1e-12)
    np.testing.assert_allclose(got[:, 1], g, atol=1e-12)


def test_wrap_modes_outside_the_unit_square():
    tex = _uv_map()
    st = np.array([[1.3, 0.5], [-0.2, 0.5]])
    tex.wrap = "repeat"
    np.testing.assert_allclose(
        tex.sample(st)[:, 0], [np.floor(0.3 * 8) / 7, np.floor(0.8 * 8) / 7]
    )
    tex.wrap = "mirrored_repeat"  # 1.3 -> 0.7, -0.2 -> 0.2
    np.testing.assert_allclose(
        tex.sample(st)[:, 0], [np.floor(0.7 * 8) / 7, np.floor(0.2 * 8) / 7]
    )
    tex.wrap = "clamp_to_edge"
    np.testing.assert_allclose(tex.sample(st)[:, 0], [1.0, 0.0])
    tex.wrap = "clamp_to_border"
    tex.border = np.array([0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(tex.sample(st), [tex.border, tex.border])


def test_modulate_scales_the_whole_lit_colour():
    lit = np.array([[0.2, 0.4, 1.5]])
    assert modulate(lit, np.array([[0.5, 1.0, 0.0, 1.0]])).tolist() == [[0.1, 0.4, 0.0]]


@pytest.mark.parametrize("interpolate", [False, True])
@pytest.mark.parametrize("wrap", [0, 1, 2, 3])
def test_lookup_matches_vtk_gl_rendering(interpolate, wrap):
    """A textured plane drawn unlit by VTK, top-down, against Texture.sample at each pixel."""
    w, h = 48, 36
    plane = pv.Plane(i_size=2, j_size=2, i_resolution=1, j_resolution=1)
    plane.active_texture_coordinates = plane.active_texture_coordinates * 2.3 - 0.6
    img = np.random.default_rng(0).integers(0, 256, (5, 7, 3)).astype(np.uint8)
    tex = pv.Texture(img)
    tex.SetInterpolate(interpolate)
    tex.SetWrap(wrap)
    tex.SetBorderColor(0.2, 0.4, 0.6, 1.0)
    pl = pv.Plotter(off_screen=True, window_size=(w, h))
    pl.ren_win.SetMultiSamples(0)
    pl.add_mesh(plane, texture=tex, lighting=False, color="white")
    pl.camera_position = [(0, 0, 5), (0, 0, 0), (0, 1, 0)]
    pl.camera.parallel_projection = True
    pl.camera.parallel_scale = 1.0
    gl = pl.screenshot(return_img=True).astype(float)
    pl.close()
    ours = Texture.from_vtk(tex)
    assert ours.wrap == ("clamp_to_edge", "repeat", "mirrored_repeat", "clamp_to_border")[wrap]
    j, i = np.mgrid[0:h, 0:w]
    x = (2 * (i + 0.5) / w - 1) * w / h
    y = 1 - 2 * (j + 0.5) / h
    inside = (abs(x) < 0.98) & (abs(y) < 0.98)
    st = np.column_stack([((x + 1) / 2).ravel(), ((y + 1) / 2).ravel()]) * 2.3 - 0.6
    got = ours.sample(st)[:, :3].reshape(h, w, 3) * 255
    diff = np.abs(got - gl)[inside]
    # Nearest is exact; linear within the GPU's 8-bit filter weights (llvmpipe).
    assert diff.max() <= (0.01 if not interpolate else 2.0)


def test_texture_from_vtk_colour_modes_and_warnings():
    lum = pv.Texture(np.array([[10, 200]], dtype=np.uint8))  # one component: luminance
    t = Texture.from_vtk(lum)
    np.testing.assert_allclose(t.texels[0, :, 0], [10 / 255, 200 / 255])
    assert t.opaque
    tex = pv.Texture((np.zeros((2, 2, 3)) + 128).astype(np.uint8))
    tex.SetMipmap(True)
    with pytest.warns(vl.ApproximationWarning, match="globe: texture Mipmap"):
        Texture.from_vtk(tex, name="globe")
    with pytest.raises(ValueError, match="texels must have shape"):
        Texture(np.zeros((2, 2, 3)))
    with pytest.raises(ValueError, match="wrap must be one of"):
        Texture(np.zeros((2, 2, 4)), wrap="tile")
    with pytest.raises(ValueError, match="texture coordinates must be finite"):
        _uv_map().sample([[np.nan, 0.0]])
