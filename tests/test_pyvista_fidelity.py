"""PyVista's plots taken over by the GL backends, cause by cause (issue 22).

Each case is a kind of plot from PyVista's own image tests
(benchmarks/pyvista_suite) that a GL backend once drew differently without a word.
Taken over with ``Lighting.from_plotter`` and applied with ``vtk`` and ``shader``, it
must give PyVista's picture (p99 of the per-pixel difference over the covered pixels
<= 2/255) or warn with an ``ApproximationWarning`` that says what is drawn differently,
and the warning must match the picture.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import pyvista as pv
from pyvista.core.errors import InvalidMeshWarning

import vislight as vl

SIZE = (160, 120)
BACKENDS = ("vtk", "shader")


def _shot(pl):
    pl.render()
    rgb = pl.screenshot(transparent_background=False, return_img=True)[..., :3]
    alpha = pl.screenshot(transparent_background=True, return_img=True)[..., 3]
    return rgb.astype(np.float64), alpha > 127


def take_over(pl, backend):
    """PyVista's picture, the taken-over one, and the warnings (texts) of the takeover."""
    pl.show(auto_close=False)
    ref, ref_cover = _shot(pl)
    lighting = vl.Lighting.from_plotter(pl)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        lighting.apply(pl, backend=backend)
        img, cover = _shot(pl)
    lighting.remove(pl)
    after, _ = _shot(pl)
    np.testing.assert_array_equal(after, ref)  # remove() gives PyVista's picture back
    diff = np.abs(img - ref).max(-1)
    union = ref_cover | cover
    p99 = float(np.percentile(diff[union], 99)) if union.any() else 0.0
    approx = [str(w.message) for w in caught if issubclass(w.category, vl.ApproximationWarning)]
    return {"p99": p99, "warnings": approx, "caught": caught, "img": img, "ref": ref,
            "cover": cover, "ref_cover": ref_cover}  # fmt: skip


def plotter(**kw):
    pl = pv.Plotter(off_screen=True, window_size=SIZE, **kw)
    pl.ren_win.SetMultiSamples(0)
    return pl


def multiblock():
    blocks = pv.MultiBlock()
    for i in range(4):
        sphere = pv.Sphere(center=(1.1 * i, 0, 0), direction=(0, 0, -1), radius=0.5)
        if i < 3:
            sphere["data"] = sphere.points[:, 0] * 10
        blocks.append(sphere)
    return blocks


def _composite_cases():
    def multi_colors(pl):
        pl.add_mesh(multiblock(), multi_colors=True)

    def block_colour_opacity_visibility(pl):
        _, mapper = pl.add_composite(multiblock(), color="red", smooth_shading=True)
        pl.camera_position = "xy"
        mapper.block_attr[1].color = "blue"
        mapper.block_attr[2].opacity = 0.5
        mapper.block_attr[3].visible = False

    def nan_colour(pl):
        _, mapper = pl.add_composite(
            multiblock(), scalars="data", nan_color="green", color_missing_with_nan=True
        )
        mapper.block_attr[0].color = "yellow"
        pl.camera_position = "xy"

    return {f.__name__: f for f in (multi_colors, block_colour_opacity_visibility, nan_colour)}


COMPOSITE = _composite_cases()


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("case", sorted(COMPOSITE))
def test_composite_blocks_keep_their_colour_opacity_and_visibility(case, backend):
    pl = plotter()
    COMPOSITE[case](pl)
    res = take_over(pl, backend)
    pl.close()
    assert res["p99"] <= 2.0, (case, backend, res["p99"], res["warnings"])
    assert res["warnings"] == []


def _ssao(pl):
    pl.add_mesh(pv.ImageData(dimensions=(2, 2, 2)).to_tetrahedra(5).explode())
    pl.enable_ssao()


def _edl(pl):
    pl.add_mesh(pv.Sphere(), color="tan")
    pl.add_mesh(pv.Cube(center=(0.6, 0, 0)))
    pl.enable_eye_dome_lighting()


def _fxaa(pl):
    pl.add_mesh(pv.Sphere(), show_edges=True)
    pl.enable_anti_aliasing("fxaa")


def _ssaa(pl):
    pl.add_mesh(pv.Sphere(), show_edges=True)
    pl.enable_anti_aliasing("ssaa")


def _dof(pl):
    pl.add_mesh(pv.Sphere(), show_edges=True)
    pl.enable_depth_of_field()


def _blur(pl):
    pl.add_mesh(pv.Sphere(), show_edges=True)
    pl.add_blurring()


PASSES = {"ssao": _ssao, "edl": _edl, "fxaa": _fxaa, "ssaa": _ssaa, "dof": _dof, "blur": _blur}


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("name", sorted(PASSES))
def test_render_passes_are_kept(name, backend):
    pl = plotter()
    PASSES[name](pl)
    res = take_over(pl, backend)
    pl.close()
    assert res["p99"] <= 2.0, (name, backend, res["p99"], res["warnings"])
    assert res["warnings"] == []


def test_ssao_darkening_is_really_there():
    # the plot's SSAO, drawn under the shader as exact occlusion, is not a no-op
    pl = plotter()
    _ssao(pl)
    with_ssao = take_over(pl, "shader")["img"]
    pl.close()
    pl = plotter()
    pl.add_mesh(pv.ImageData(dimensions=(2, 2, 2)).to_tetrahedra(5).explode())
    without = take_over(pl, "shader")["img"]
    pl.close()
    assert np.abs(with_ssao - without).max() > 40


def _shadow_plot(ssaa=False):
    pl = plotter(lighting=None)
    pl.add_mesh(pv.Sphere(), show_edges=True)
    pl.add_mesh(pv.Plane(center=(0, 0, -0.6), i_size=3, j_size=3))
    pl.add_light(pv.Light(position=(0, 0, 10)))
    if ssaa:
        pl.enable_anti_aliasing("ssaa")
    pl.enable_shadows()
    return pl


def test_shader_names_its_exact_shadows_once():
    pl = _shadow_plot()
    res = take_over(pl, "shader")
    pl.close()
    named = [w for w in res["warnings"] if "shadow map" in w]
    assert len(named) == 1 and "renderer 0" in named[0]


def test_ssaa_with_shadows_is_not_black_and_is_named():
    pl = _shadow_plot(ssaa=True)
    res = take_over(pl, "shader")
    pl.close()
    assert any("'ssaa') is paused" in w for w in res["warnings"])
    # the lit sphere keeps PyVista's brightness (it came out black but for one patch)
    lit = res["ref_cover"] & (res["ref"].mean(-1) > 100)
    assert lit.sum() > 200
    assert np.median(res["img"][lit].mean(-1)) > 0.8 * np.median(res["ref"][lit].mean(-1))


def test_vtk_shadows_are_kept_without_a_warning():
    pl = _shadow_plot()
    res = take_over(pl, "vtk")
    pl.close()
    assert res["p99"] <= 2.0
    assert not [w for w in res["warnings"] if "shadow" in w]


def _backface(pl):
    pl.add_mesh(
        pv.ParametricCatalanMinimal(),
        color="blue",
        smooth_shading=True,
        backface_params=dict(color="red", specular=1.0, specular_power=50.0),
    )
    pl.view_xz()


def test_vtk_keeps_the_back_face_property_without_a_warning():
    pl = plotter()
    _backface(pl)
    res = take_over(pl, "vtk")
    pl.close()
    assert res["p99"] <= 2.0
    assert not [w for w in res["warnings"] if "back-face" in w]


def test_shader_draws_back_faces_with_the_front_material_as_it_says():
    pl = plotter()
    _backface(pl)
    res = take_over(pl, "shader")
    pl.close()
    assert any("back faces get the front material" in w for w in res["warnings"])
    # every back face is drawn (the coverage is PyVista's) ...
    assert (res["cover"] == res["ref_cover"]).mean() > 0.99
    # ... in the front material: blue, no red back face left
    img = res["img"][res["cover"]]
    assert (img[:, 0] > img[:, 2] + 30).mean() < 0.01
    assert (res["ref"][res["ref_cover"]][:, 0] > 100).mean() > 0.1  # PyVista's had red


@pytest.mark.parametrize("backend", BACKENDS)
def test_taken_over_text_plot_gives_no_pyvista_warning(backend):
    pl = plotter()
    pl.add_text("Upper Left", position="upper_left", font_size=25, color="blue")
    pl.add_text("Center", position=(0.5, 0.5), viewport=True, orientation=-90)
    res = take_over(pl, backend)
    pl.close()
    assert res["p99"] <= 2.0
    assert not [w for w in res["caught"] if issubclass(w.category, InvalidMeshWarning)]


@pytest.mark.parametrize("backend", BACKENDS)
def test_opacity_arrays_are_kept(backend):
    plane = pv.Plane(direction=(0, 0, -1))
    pl = plotter()
    pl.add_mesh(plane, color="b", opacity=np.linspace(0, 1, plane.n_points), show_edges=True)
    pl.add_mesh(
        plane.translate((0, 0, 1), inplace=False),
        color="r",
        opacity=np.linspace(0, 1, plane.n_cells),
    )
    res = take_over(pl, backend)
    pl.close()
    assert res["p99"] <= 2.0
    assert res["warnings"] == []


@pytest.mark.parametrize("backend", BACKENDS)
def test_points_as_spheres_stay_lit(backend):
    pl = plotter()
    pl.add_points(pv.Sphere(radius=0.5).points[::7], render_points_as_spheres=True,
                  point_size=15, color="red")  # fmt: skip
    res = take_over(pl, backend)
    pl.close()
    assert res["p99"] <= 2.0


def _translucent_edges(pl):
    plane = pv.Plane(direction=(0, 0, -1))
    pl.add_mesh(plane, color="r", opacity=np.linspace(0, 1, plane.n_cells), show_edges=True)


def test_shader_names_edges_on_translucent_faces():
    pl = plotter()
    _translucent_edges(pl)
    res = take_over(pl, "shader")
    pl.close()
    named = [w for w in res["warnings"] if "show_edges=True on translucent faces" in w]
    assert named and "actor 0" in named[0]
    assert res["p99"] > 2.0  # the warning is there because the picture differs


def test_vtk_keeps_edges_on_translucent_faces():
    pl = plotter()
    _translucent_edges(pl)
    res = take_over(pl, "vtk")
    pl.close()
    assert res["p99"] <= 2.0 and res["warnings"] == []
