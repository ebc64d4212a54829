"""The GL layers of a traced figure draw only what GL adds (issue 22, PyVista's own plots).

Each case is one of PyVista's image tests (``benchmarks/pyvista_suite``) whose traced
picture differed from PyVista's through the GL layers (vislight.plots.overlays), in a
small window.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import pyvista as pv
from pyvista import examples

import vislight as vl
from vislight.plots.overlays import blending_order, overlay_layer, pass_shading, read_window
from vislight.plots.scene import Window


def _plotter(size: tuple[int, int] = (120, 120)) -> pv.Plotter:
    pl = pv.Plotter(off_screen=True, window_size=size)
    pl.ren_win.SetMultiSamples(0)
    return pl


def _spheres() -> pv.MultiBlock:
    blocks = []
    for x in (0.0, 1.0, 2.0):
        s = pv.Sphere(radius=0.45, center=(x, 0, 0))
        s["cell_data"] = s.cell_centers().points[:, 0]
        blocks.append(s)
    return pv.MultiBlock(blocks)


def test_composite_block_colours_stay_out_of_the_stand_ins():
    """``block_attr[i].color`` (scalars shown: GL draws the block's scalars) gave the
    2D layer's stand-in of that block its colour, a flat disc over the traced block
    (PyVista's test_plot_composite_poly_scalars_cell)."""
    pl = _plotter((180, 120))
    _, mapper = pl.add_composite(_spheres(), scalars="cell_data")
    mapper.block_attr[2].color = "blue"  # the middle sphere (0 is the root)
    pl.camera_position = "xy"
    gl = pl.screenshot(return_img=True)
    layer = overlay_layer(pl, Window.from_plotter(pl))
    assert layer is not None  # the scalar bar
    bg = np.round(np.asarray(pl.renderer.GetBackground()) * 255)
    spheres = np.abs(gl - bg).max(-1) > 3
    spheres[60:] = False  # above the bar
    assert spheres[:, 70:110].sum() > 300  # the middle one
    assert layer.color[spheres].max() == 0.0
    assert layer.transmittance[spheres].min() == 1.0


def test_a_hidden_block_stays_hidden_in_the_stand_ins():
    """The stand-in of a composite actor keeps its blocks' visibility, not their colour
    or opacity."""
    from vislight.plots.overlays import _stand_in

    pl = _plotter()
    actor, mapper = pl.add_composite(_spheres(), color="red")
    mapper.block_attr[2].visible = False  # data.GetBlock(1)
    mapper.block_attr[3].color = "blue"
    mapper.block_attr[3].opacity = 0.5
    data = actor.GetMapper().GetInputDataObject(0, 0)
    attrs = _stand_in(actor, 0.0, data).GetMapper().GetCompositeDataDisplayAttributes()
    assert attrs is not mapper.GetCompositeDataDisplayAttributes()
    assert attrs.HasBlockVisibility(data.GetBlock(1))
    assert not attrs.GetBlockVisibility(data.GetBlock(1))
    assert not attrs.HasBlockColor(data.GetBlock(2))
    assert not attrs.HasBlockOpacity(data.GetBlock(2))


def test_edges_are_drawn_once():
    """``show_edges``: the 3D GL layer draws the edges; the 2D layer's stand-ins drew
    them too, and the figure's edges came out darker than GL's (PyVista's
    test_link_views and test_multi_renderers)."""
    pl = _plotter()
    pl.add_mesh(pv.Sphere(), show_edges=True)
    pl.add_text("edges", font_size=6)
    gl = pl.screenshot(return_img=True).astype(float) / 255
    win = Window.from_plotter(pl)
    layer = overlay_layer(pl, win)
    sphere = np.s_[40:80, 40:80]  # below the text
    assert layer.transmittance[sphere].min() == 1.0
    res = vl.raytrace(pl, vl.Lighting.from_plotter(pl), progress=False)
    diff = np.abs(res.encoded("linear")[..., :3] - gl).max(-1)
    assert np.percentile(diff[sphere], 99) <= 2.5 / 255


def _ssao_plot() -> pv.Plotter:
    pl = _plotter()
    pl.add_mesh(pv.ImageData(dimensions=(2, 2, 2)).to_tetrahedra(5).explode())
    pl.set_background((0.3, 0.3, 0.3))  # PyVista's test theme (over white: no difference)
    pl.enable_ssao()
    pl.screenshot(return_img=True)
    return pl


def test_the_ssao_factor_is_read_over_the_plots_background():
    """VTK's SSAO reads the position texture its delegate cleared with the background
    colour: the factor read over white differed from the plot's inside the mesh
    (PyVista's test_ssao_pass, p99 5/255)."""
    pl = _ssao_plot()
    ren = pl.renderer
    with_pass = read_window(pl.ren_win).astype(float) / 255
    factor = pass_shading(pl, Window.from_plotter(pl))
    passes = ren.GetPass()
    ren.SetPass(None)
    plain = read_window(pl.ren_win).astype(float) / 255
    ren.SetPass(passes)
    bg = np.asarray(ren.GetBackground())
    mesh = np.abs(plain - bg).max(-1) > 0.02
    assert mesh.sum() > 2000
    assert (np.abs(with_pass - plain).max(-1)[mesh] > 2 / 255).mean() > 0.2  # SSAO darkens
    diff = np.abs(plain * factor - with_pass).max(-1)
    assert np.percentile(diff[mesh], 99) <= 1.5 / 255
    assert diff.max() <= 2.5 / 255
    np.testing.assert_array_equal(read_window(pl.ren_win), (with_pass * 255).round())


def test_a_volume_of_an_unstructured_grid_is_read_as_drawn():
    """``vtkUnstructuredGridVolumeRayCastMapper``'s artefacts along cell faces moved when
    the window-to-image filter rendered the frame again through its tile path
    (PyVista's test_plot_volume_ugrid: one column, up to 83/255)."""
    pl = _plotter((150, 150))
    pl.add_volume(examples.load_hexbeam(), scalars="sample_point_scalars")
    shot = pl.screenshot(return_img=True)
    np.testing.assert_array_equal(read_window(pl.ren_win), shot)


def _hexbeam(opacity: float, peeling: bool = False) -> pv.Plotter:
    pl = _plotter()
    pl.add_mesh(examples.load_hexbeam(), color="w", opacity=opacity, name="beam")
    if peeling:
        pl.enable_depth_peeling()
    pl.screenshot(return_img=True)
    return pl


def test_drawing_order_blending_is_named():
    """A translucent hexbeam without depth peeling: VTK blends its faces in drawing
    order, the tracer in depth order (PyVista's test_plot_show_vertices_1)."""
    pl = _hexbeam(0.5)
    with pytest.warns(vl.ApproximationWarning, match=r"beam \(renderer 0\).*drawing order"):
        names = blending_order(pl, Window.from_plotter(pl))
    assert names == ["beam"]
    with pytest.warns(vl.ApproximationWarning, match="beam.*without depth peeling"):
        vl.raytrace(pl, vl.Lighting.from_plotter(pl), progress=False, max_depth=0)


@pytest.mark.parametrize("case", ["opaque", "depth peeling", "drawn back to front"])
def test_drawing_order_is_not_named_where_it_is_the_depth_order(case):
    if case == "drawn back to front":  # PyVista's test_opacity_by_array: the same picture
        pl = _plotter()
        u = examples.load_uniform()
        u["opac"] = u["Spatial Point Data"] / u["Spatial Point Data"].max()
        pl.add_mesh(u, scalars="Spatial Point Data", opacity="opac")
        pl.screenshot(return_img=True)
    else:
        pl = _hexbeam(1.0 if case == "opaque" else 0.5, peeling=case == "depth peeling")
    with warnings.catch_warnings():
        warnings.simplefilter("error", vl.ApproximationWarning)
        assert blending_order(pl, Window.from_plotter(pl)) == []


def test_extraction_leaves_unnamed_opacity_arrays_as_they_are():
    """PyVista's wrap names unnamed arrays, and a renamed array is no longer the active
    scalars: an opacity array's mesh drew opaque in GL after the scene was read
    (PyVista's test_opacity_by_array_direct)."""
    pl = _plotter()
    p = pv.Plane(direction=(0, 0, -1))
    pl.add_mesh(p, color="b", opacity=np.linspace(0, 1, p.n_points))
    pl.add_mesh(p.translate((0, 0, 1)), color="r", opacity=np.linspace(0, 1, p.n_cells))
    before = pl.screenshot(return_img=True)
    Window.from_plotter(pl)
    np.testing.assert_array_equal(read_window(pl.ren_win), before)
