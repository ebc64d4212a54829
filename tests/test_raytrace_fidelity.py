"""The ray tracer against PyVista's GL picture, one case per cause of issue 22.

The plots are those of ``benchmarks/raytrace_fidelity.py`` (built from PyVista's
documented API); each is screenshot by GL and traced with
``vl.raytrace(pl, vl.Lighting.from_plotter(pl))``. A case holds when the trace does not
raise and covers what GL covers (coverage IoU >= 0.9) in GL's colours (median largest
channel difference where both cover <= 24/255), or when a warning names the renderer
or actor and the feature drawn differently.
"""

from __future__ import annotations

import importlib.util
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.plots.scene import Scene


def _load():
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "raytrace_fidelity.py"
    spec = importlib.util.spec_from_file_location("raytrace_fidelity", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


rf = _load()
CASES = {c.name: c for c in rf.CASES}


def _same(name: str, **options) -> rf.Outcome:
    out = rf.measure(CASES[name], **options)
    assert out.error is None, out.error
    assert out.iou >= 0.9, f"{name}: coverage IoU {out.iou:.3f}"
    assert out.colour <= rf.COLOUR, f"{name}: colour difference {out.colour}"
    return out


def _scene(build) -> Scene:
    pl = rf.plotter()
    build(pl)
    pl.screenshot(return_img=True)  # the camera PyVista places
    return Scene.from_plotter(pl)


@pytest.mark.parametrize("name", ["composite_multi_colors", "composite_block_attrs",
                                  "composite_nan_color"])  # fmt: skip
def test_composite_datasets_keep_each_blocks_colour_opacity_and_visibility(name):
    _same(name)


def test_composite_block_attributes_per_block():
    scene = _scene(rf.composite_block_attrs)
    by_name = {m.name.rsplit(" ", 1)[-1]: m for m in scene.meshes}
    assert sorted(by_name) == ["1", "2", "4"]  # block 3 hidden
    np.testing.assert_allclose(by_name["1"].point_colors[0], (1, 0, 0))
    np.testing.assert_allclose(by_name["2"].point_colors[0], (0, 0, 1))
    assert by_name["4"].opacity == 0.5 and by_name["1"].opacity == 1.0
    nan = _scene(rf.composite_nan_color)
    missing = [m for m in nan.meshes if m.name.endswith(("block 3", "block 4"))]
    assert len(missing) == 2
    for m in missing:  # no "z" array: the lookup table's NaN colour
        np.testing.assert_allclose(
            m.point_colors, np.tile(pv.Color("green").float_rgb, (len(m.points), 1))
        )


@pytest.mark.parametrize(
    "name",
    ["volume_only", "text_only", "title_only", "background_gradient", "background_radial",
     "lines_only", "wireframe_only", "points_gaussian"],
)  # fmt: skip
def test_scenes_without_triangles_are_traced_and_composited(name):
    out = _same(name)
    assert out.colour <= 2


@pytest.mark.parametrize(
    "name",
    ["opacity_linear", "opacity_point_array", "opacity_cell_array", "nan_opacity",
     "user_transform"],
)  # fmt: skip
def test_per_point_and_per_cell_opacity_is_traced(name):
    _same(name)


def test_opacity_arrays_reach_the_scene():
    point = _scene(rf.opacity_point_array).meshes[0]
    assert point.point_alpha is not None and point.point_alpha.min() < 0.1
    cell = _scene(rf.opacity_cell_array).meshes[0]
    assert cell.cell_alpha is not None and cell.cell_alpha.shape == (cell.n_triangles,)


@pytest.mark.parametrize("name", ["culling_back", "culling_front", "culling_front_closed"])
def test_culling_is_honoured(name):
    _same(name)


def test_culling_drops_the_faces_gl_culls():
    plain = _scene(lambda pl: pl.add_mesh(pv.Sphere(), color="w")).meshes[0]
    back = _scene(rf.culling_front_closed).meshes[0]
    assert back.n_triangles == 6  # of the cube's 12: the three faces turned away remain
    front = _scene(lambda pl: pl.add_mesh(pv.Sphere(), color="w", culling="back")).meshes[0]
    assert 0.3 * plain.n_triangles < front.n_triangles < 0.7 * plain.n_triangles


@pytest.mark.parametrize("name", ["eye_dome_lighting", "eye_dome_points", "ssao"])
def test_eye_dome_lighting_and_ssao_are_kept(name):
    """The passes' factor read from GL over white stand-ins, times the traced figure."""
    out = _same(name)
    assert out.colour <= 2 and not out.warnings


@pytest.mark.parametrize(
    ("build", "feature"),
    [(rf.eye_dome_lighting, "eye-dome lighting"), (rf.ssao, "screen-space ambient occlusion")],
)
def test_shading_passes_are_named_without_overlays(build, feature):
    pl = rf.plotter()
    build(pl)
    with pytest.warns(vl.ApproximationWarning, match=f"renderer 0: {feature}"):
        vl.raytrace(pl, vl.Lighting.from_plotter(pl), max_depth=0, overlays=False)


@pytest.mark.parametrize(
    ("name", "feature"),
    [("depth_of_field", "depth of field"), ("ssaa", "anti-aliasing")],
)
def test_render_passes_are_named(name, feature):
    out = rf.measure(CASES[name])
    assert out.error is None
    named = [w for w in out.warnings if w.startswith("renderer 0:") and feature in w]
    assert len(named) == 1, out.warnings


def test_anti_aliasing_is_kept_by_samples():
    out = rf.measure(CASES["ssaa"], samples=4)
    assert not any("anti-aliasing" in w for w in out.warnings)
    assert out.iou >= 0.9


@pytest.mark.parametrize("name", ["point_squares", "point_spheres", "vertices_opacity"])
def test_points_follow_vtks_squares_or_spheres(name):
    out = _same(name)
    if name == "point_squares":
        assert out.iou == 1.0  # the same pixels, square for square


def test_background_image_is_in_the_figure_and_no_warning_says_otherwise():
    out = _same("background_image")
    assert not any("background" in w for w in out.warnings)
    assert out.colour == 0


def test_edges_of_a_translucent_surface_are_named():
    out = rf.measure(CASES["translucent_edges"])
    assert out.verdict == "warned"
    assert any(w.startswith("ball: the edges (show_edges)") for w in out.warnings)


def test_no_case_raises_or_differs_silently():
    """The whole table: every case the same as GL, or warned about."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        verdicts = {c.name: rf.measure(c).verdict for c in rf.CASES}
    assert all(v in ("same", "warned") for v in verdicts.values()), verdicts


def test_background_image_is_opaque_in_the_alpha_channel():
    """As in PyVista's transparent screenshot: a background image counts as drawn."""
    pl = rf.plotter()
    rf.background_image(pl)
    pl.screenshot(return_img=True)  # the first render places the camera
    gl = pl.screenshot(transparent_background=True, return_img=True)[..., 3] / 255.0
    res = vl.raytrace(pl, vl.Lighting.from_plotter(pl), max_depth=0, alpha=True)
    assert np.abs(res.linear[..., 3] - gl).max() <= 1 / 255 + 1e-12
    assert 0.3 < gl.mean() < 1.0  # the image letterboxed: some of the window is not


def test_nan_scalars_follow_vtks_colour_texture():
    """Interpolated before mapping, a hit takes the NaN colour where its NaN corners
    weigh 1/51 or more (VTK's texture: t = 1 at NaN points, 0.49 elsewhere)."""
    pl = rf.plotter()
    rf.nan_opacity(pl)
    mesh = Scene.from_plotter(pl).meshes[0]
    nan = np.isnan(mesh.point_scalars)[mesh.triangles]
    k = np.flatnonzero(nan.sum(1) == 1)[:1]
    corner = int(np.argmax(nan[k[0]]))
    bary = np.zeros((3, 3))
    bary[:, corner] = [1 / 51 + 1e-9, 1 / 51 - 1e-6, 0.0]  # the NaN corner's weight
    rest = [i for i in range(3) if i != corner][0]
    bary[:, rest] = 1.0 - bary[:, corner]
    _, flag = mesh.scalars_at(mesh.triangles[np.repeat(k, 3)], bary[:, 1:2], bary[:, 2:3])
    assert flag.tolist() == [True, False, False]


def test_spectral_tracing_names_a_background_it_cannot_draw():
    pl = rf.plotter()
    pl.add_mesh(pv.Sphere())
    rf.background_radial(pl)
    with pytest.warns(vl.ApproximationWarning, match="raytrace_spectral: the renderer's back"):
        vl.raytrace_spectral(pl, [vl.PointLight((0, 0, 5))], bands=2, max_depth=0)
