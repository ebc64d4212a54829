"""PyVista's own image tests, re-stated as plain plots.

Each function below is the plotting body of one image test of PyVista's
``tests/plotting/test_plotting.py`` (PyVista 0.49, https://github.com/pyvista/pyvista),
with its fixtures inlined, its ``pytest.raises`` / ``assert`` lines dropped and
everything that needs a download left out. Every ``show()`` (or ``.plot()``) gives one
image, named like pytest-pyvista names them (``test_x``, ``test_x_1``, ...).

PyVista is MIT licensed: Copyright (c) 2017-2026 The PyVista Developers. These plot
bodies are adapted from its test suite under that licence, whose text is:

    Permission is hereby granted, free of charge, to any person obtaining a copy of
    this software and associated documentation files (the "Software"), to deal in the
    Software without restriction, including without limitation the rights to use,
    copy, modify, merge, publish, distribute, sublicense, and/or sell copies of the
    Software, and to permit persons to whom the Software is furnished to do so,
    subject to the following conditions: The above copyright notice and this
    permission notice shall be included in all copies or substantial portions of the
    Software. THE SOFTWARE IS PROVIDED "AS IS", WITHOUT WARRANTY OF ANY KIND.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pyvista as pv
from pyvista import examples

#: name -> plot body (each calls show() or .plot() one or more times)
PLOTS: dict[str, Callable[[], None]] = {}

#: PyVista image tests left out, with the reason.
LEFT_OUT = {
    "test_import_3ds, test_import_obj*, test_set_environment_texture_cubemap, "
    "test_remove_environment_texture_cubemap, test_chart_matplotlib_plot, "
    "test_property_pbr (Property.plot draws a downloaded bunny)": "need downloads",
    "test_import_gltf, test_import_vrml, test_add_text_font_file": (
        "need PyVista's test data files (tests/example_files, fonts)"
    ),
    "test_plot_update, test_make_movie, test_interactive_update, test_screenshot*": (
        "no image compared by PyVista"
    ),
}


def plot(func: Callable[[], None]) -> Callable[[], None]:
    PLOTS[func.__name__] = func
    return func


# --- PyVista's fixtures (tests/conftest.py), inlined -------------------------------
def sphere() -> pv.PolyData:
    return examples.load_sphere()


def airplane() -> pv.PolyData:
    return examples.load_airplane()


def uniform() -> pv.ImageData:
    return examples.load_uniform()


def hexbeam() -> pv.UnstructuredGrid:
    return examples.load_hexbeam()


def plane() -> pv.PolyData:
    return pv.Plane(direction=(0, 0, -1))


def tri_cylinder() -> pv.PolyData:
    return pv.Cylinder().triangulate()


def multiblock_poly() -> pv.MultiBlock:
    mesh_a = pv.Sphere(center=(0, 0, 0), direction=(0, 0, -1))
    mesh_a["data_a"] = mesh_a.points[:, 0] * 10
    mesh_a["data_b"] = mesh_a.points[:, 1] * 10
    mesh_a["cell_data"] = mesh_a.cell_centers().points[:, 0]
    mesh_a.point_data.set_array(mesh_a.points[:, 2] * 10, "all_data")
    mesh_b = pv.Sphere(center=(1, 0, 0), direction=(0, 0, -1))
    mesh_b["data_a"] = mesh_b.points[:, 0] * 10
    mesh_b["data_b"] = mesh_b.points[:, 1] * 10
    mesh_b["cell_data"] = mesh_b.cell_centers().points[:, 0]
    mesh_b.point_data.set_array(mesh_b.points[:, 2] * 10, "all_data")
    mesh_c = pv.Sphere(center=(2, 0, 0), direction=(0, 0, -1))
    mesh_c.point_data.set_array(mesh_c.points, "multi-comp")
    mesh_c.point_data.set_array(mesh_c.points[:, 2] * 10, "all_data")
    mblock = pv.MultiBlock()
    mblock.append(mesh_a)
    mblock.append(mesh_b)
    mblock.append(mesh_c)
    return mblock


def multiblock_all() -> pv.MultiBlock:
    return pv.MultiBlock(
        [
            examples.load_uniform(),
            examples.load_rectilinear(),
            examples.load_hexbeam(),
            examples.load_airplane(),
            examples.load_structured(),
        ]
    )


def pointset() -> pv.PointSet:
    return pv.PointSet(np.random.default_rng(0).random((10, 3)))


def multicomp_poly() -> pv.PolyData:
    data = pv.Plane(direction=(0, 0, -1))
    vp = np.empty((data.n_points, 3))
    vp[:, 0] = np.arange(data.n_points)
    vp[:, 1] = np.arange(data.n_points)[::-1]
    vp[:, 2] = 0
    vc = np.empty((data.n_cells, 3))
    vc[:, 0] = np.arange(data.n_cells)
    vc[:, 1] = np.arange(data.n_cells)[::-1]
    vc[:, 2] = 0
    data["vector_values_points"] = vp
    data["vector_values_cells"] = vc
    return data


def colorful_tetrahedron() -> pv.PolyData:
    mesh = pv.Tetrahedron()
    mesh.cell_data["colors"] = [[255, 255, 255], [255, 0, 0], [0, 255, 0], [0, 0, 255]]
    return mesh


# --- the plots ---------------------------------------------------------------------
@plot
def test_pbr():
    texture = examples.load_globe_texture()
    texture.mipmap = True
    texture.interpolate = True
    pl = pv.Plotter(lighting=None)
    pl.set_environment_texture(texture)
    pl.add_light(pv.Light())
    pl.add_mesh(
        sphere(), color="w", pbr=True, metallic=0.8, roughness=0.2, smooth_shading=True, diffuse=1
    )
    pl.add_mesh(
        pv.Sphere(center=(0, 0, 1)),
        color="w",
        pbr=True,
        metallic=0.0,
        roughness=1.0,
        smooth_shading=True,
        diffuse=1,
    )
    pl.show()


@plot
def test_plot_pyvista_ndarray():
    s = sphere()
    pv.plot(s.points)
    pl = pv.Plotter()
    pl.add_points(s.points)
    pl.add_points(s.points + 1)
    pl.show()


@plot
def test_plot_increment_point_size():
    points = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 0], [1, 1, 0]], dtype=np.float32)
    pl = pv.Plotter()
    pl.add_points(points + 1)
    pl.add_lines(points)
    pl.increment_point_size_and_line_width(5)
    pl.show()


@plot
def test_plot():
    s = sphere()
    pv.plot(
        s,
        full_screen=True,
        text="this is a sphere",
        show_bounds=True,
        color="r",
        style="surface",
        line_width=2,
        scalars=np.arange(s.n_points),
        flip_scalars=True,
        cmap="bwr",
        interpolate_before_map=True,
        anti_aliasing=False,
    )


@plot
def test_plot_helper_volume():
    uniform().plot(volume=True, parallel_projection=True, show_scalar_bar=False, show_grid=True)


@plot
def test_plot_helper_two_datasets():
    pv.plot([sphere(), airplane()])


@plot
def test_plot_volume_ugrid():
    pl = pv.Plotter()
    pl.add_volume(examples.load_hexbeam(), scalars="sample_point_scalars")
    pl.show()


@plot
def test_add_title():
    pl = pv.Plotter()
    pl.add_title("Plot Title")
    pl.show()


@plot
def test_lighting_enable_three_lights():
    pl = pv.Plotter()
    pl.add_mesh(sphere())
    pl.enable_3_lights()
    pl.show()


@plot
def test_lighting_add_manual_light():
    pl = pv.Plotter(lighting=None)
    pl.add_mesh(sphere())
    pl.add_light(pv.Light())
    pl.show()


@plot
def test_lighting_remove_manual_light():
    pl = pv.Plotter(lighting=None)
    pl.add_mesh(sphere())
    pl.add_light(pv.Light())
    pl.remove_all_lights()
    pl.show()


@plot
def test_lighting_subplots():
    pl = pv.Plotter(shape="1|1")
    pl.add_mesh(sphere())
    light = pv.Light()
    pl.remove_all_lights()
    pl.subplot(0)
    pl.add_light(light, only_active=True)
    pl.add_light(light, only_active=False)
    pl.subplot(1)
    pl.add_mesh(pv.Sphere())
    pl.remove_all_lights(only_active=True)
    pl.show()


@plot
def test_lighting_init_light_kit():
    pl = pv.Plotter(lighting="light kit")
    pl.add_mesh(sphere())
    pl.show()


@plot
def test_lighting_init_three_lights():
    pl = pv.Plotter(lighting="three lights")
    pl.add_mesh(sphere())
    pl.show()


@plot
def test_lighting_init_none():
    pl = pv.Plotter(lighting="none")
    pl.add_mesh(sphere())
    pl.show()


@plot
def test_plot_bounds_axes_with_no_data():
    pl = pv.Plotter()
    pl.show_bounds()
    pl.show()


@plot
def test_plot_show_grid():
    pl = pv.Plotter()
    pl.show_grid()
    pl.add_mesh(sphere())
    pl.show()


@plot
def test_set_camera_position():
    pl = pv.Plotter()
    pl.add_mesh(sphere())
    pl.camera_position = [(2.0, 5.0, 13.0), (0.0, 0.0, 0.0), (-0.7, -0.5, 0.3)]
    pl.show()


@plot
def test_plot_show_bounds():
    pl = pv.Plotter()
    pl.add_mesh(sphere())
    pl.show_bounds(
        show_xaxis=False,
        show_yaxis=False,
        show_zaxis=False,
        show_xlabels=False,
        show_ylabels=False,
        show_zlabels=False,
        use_2d=True,
    )
    pl.show()


@plot
def test_plot_silhouette_non_poly():
    hb = hexbeam()
    pl = pv.Plotter()
    pl.add_mesh(hb, show_scalar_bar=False)
    pl.add_silhouette(hb, line_width=10)
    pl.show()


@plot
def test_plot_no_silhouette():
    pl = pv.Plotter()
    pl.add_mesh(tri_cylinder())
    pl.show()


@plot
def test_plot_silhouette():
    pl = pv.Plotter()
    pl.add_mesh(tri_cylinder(), silhouette=True)
    pl.show()


@plot
def test_plotter_scale():
    pl = pv.Plotter()
    pl.add_mesh(sphere())
    pl.set_scale(10, 10, 15)
    pl.show()


@plot
def test_plot_add_scalar_bar():
    s = sphere()
    s["test_scalars"] = s.points[:, 2]
    pl = pv.Plotter()
    pl.add_mesh(s)
    pl.add_scalar_bar(
        label_font_size=10, title_font_size=20, title="woa", interactive=True, vertical=True
    )
    pl.add_scalar_bar(background_color="white", n_colors=256)
    pl.show()


@plot
def test_plot_list():
    sphere_a = pv.Sphere(center=(0, 0, 0), radius=0.75)
    sphere_b = pv.Sphere(center=(1, 0, 0), radius=0.5)
    sphere_c = pv.Sphere(center=(2, 0, 0), radius=0.25)
    pv.plot([sphere_a, sphere_b, sphere_c], color="tan")


@plot
def test_add_legend():
    pl = pv.Plotter()
    pl.add_mesh(sphere())
    pl.add_legend(labels=[["sphere", "r"]], border=True, bcolor=None, size=[0.1, 0.1])
    pl.show()


@plot
def test_legend_subplots():
    pl = pv.Plotter(shape=(1, 2))
    pl.add_mesh(sphere(), color="blue", smooth_shading=True, label="Sphere")
    pl.add_legend(bcolor="w")
    pl.subplot(0, 1)
    pl.add_mesh(pv.Cube(), color="r", label="Cube")
    pl.add_legend(bcolor="w")
    pl.show()


@plot
def test_add_axes_twice():
    pl = pv.Plotter()
    pl.add_axes()
    pl.add_axes(interactive=True)
    pl.show()


@plot
def test_add_point_labels():
    pl = pv.Plotter()
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0.5, 0.5, 0.5], [1, 1, 1]])
    n = points.shape[0]
    pl.add_point_labels(points, range(n), show_points=True, point_color="r", point_size=10)
    pl.add_point_labels(points - 1, range(n), show_points=False, point_color="r", point_size=10)
    pl.show()


@plot
def test_set_background():
    pl = pv.Plotter()
    pl.set_background("k")
    pl.background_color = "yellow"
    pl.set_background([0, 0, 0], top=[1, 1, 1])  # Gradient
    pl.show()
    pl = pv.Plotter(shape=(1, 2))
    pl.set_background("orange")
    pl.show()


@plot
def test_add_points():
    pl = pv.Plotter()
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0.5, 0.5, 0.5], [1, 1, 1]])
    pl.add_points(
        points,
        scalars=np.arange(points.shape[0]),
        cmap=None,
        flip_scalars=True,
        show_scalar_bar=False,
    )
    pl.show()


@plot
def test_plot_cell_data():
    s = sphere()
    pl = pv.Plotter()
    pl.add_mesh(
        s,
        interpolate_before_map=True,
        scalars=np.arange(s.n_faces_strict),
        n_colors=10,
        rng=s.n_faces_strict,
        show_scalar_bar=False,
    )
    pl.show()


@plot
def test_plot_arrows():
    cent = np.array([[0, 0, 0], [1, 0, 0]])
    direction = np.array([[1, 1, 1], [-1, -1, -1]])
    pv.plot_arrows(cent, direction)


@plot
def test_add_arrows():
    pl = pv.Plotter()
    pl.add_arrows(
        cent=np.array([0, 0, 0]), direction=np.array([1, 0, 0]), mag=2.2, color="#009900"
    )
    pl.show()


@plot
def test_axes():
    pl = pv.Plotter()
    pl.add_orientation_widget(pv.Cube(), color="b")
    pl.add_mesh(pv.Cube())
    pl.show()


@plot
def test_add_north_arrow():
    pl = pv.Plotter()
    pl.add_north_arrow_widget(viewport=(0, 0, 0.5, 0.5))
    pl.add_mesh(pv.Arrow(direction=(0, 1, 0)))
    pl.show()


@plot
def test_scalars_by_name():
    pl = pv.Plotter()
    pl.add_mesh(examples.load_uniform(), scalars="Spatial Cell Data")
    pl.show()


@plot
def test_multi_block_plot():
    multi = pv.MultiBlock()
    multi.append(examples.load_rectilinear())
    uni = examples.load_uniform()
    uni.cell_data.set_array(np.random.default_rng(0).random(uni.n_cells), "Random Data")
    multi.append(uni)
    multi.append(examples.load_airplane())
    multi.plot(scalars="Random Data")
    multi.plot(multi_colors=True)


@plot
def test_plot_texture():
    pl = pv.Plotter()
    pl.add_mesh(examples.load_globe(), texture=examples.load_globe_texture())
    pl.show()


def _rgb_multiblock(scalars: str) -> pv.MultiBlock:
    faces = [4, 0, 1, 2, 3]
    poly1 = pv.PolyData(
        [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 1.0, 1.0], [1.0, 0.0, 1.0]], faces
    )
    poly2 = pv.PolyData(
        [[0.0, 1.0, 1.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0], [1.0, 1.0, 1.0]], faces
    )
    poly3 = pv.PolyData(
        [[0.0, 0.0, 1.0], [0.0, 1.0, 1.0], [1.0, 1.0, 1.0], [1.0, 0.0, 1.0]], faces
    )
    poly1[scalars] = [np.array([255, 0, 0], dtype=np.uint8)]
    poly2[scalars] = [np.array([0, 255, 0], dtype=np.uint8)]
    poly3[scalars] = [np.array([0, 0, 255], dtype=np.uint8)]
    return pv.MultiBlock((poly1, poly2, poly3))


@plot
def test_plot_rgb_composite():
    pl = pv.Plotter()
    actor = pl.add_mesh(_rgb_multiblock("face_colors"), scalars="face_colors", rgb=True)
    actor.prop.lighting = False
    pl.show()


@plot
def test_plot_rgb_polydata():
    pl = pv.Plotter()
    mesh = pv.merge(_rgb_multiblock("face_colors"))
    actor = pl.add_mesh(mesh, scalars="face_colors", rgb=True)
    actor.prop.lighting = False
    pl.show()


@plot
def test_vector_array():
    mp = multicomp_poly()
    pl = pv.Plotter(shape=(2, 2))
    pl.subplot(0, 0)
    pl.add_mesh(mp, scalars="vector_values_points", show_scalar_bar=False)
    pl.camera_position = "xy"
    pl.camera.tight()
    pl.subplot(0, 1)
    pl.add_mesh(mp.copy(), scalars="vector_values_points", component=0)
    pl.subplot(1, 0)
    pl.add_mesh(mp.copy(), scalars="vector_values_points", component=1)
    pl.subplot(1, 1)
    pl.add_mesh(mp.copy(), scalars="vector_values_points", component=2)
    pl.link_views()
    pl.show()


@plot
def test_camera():
    s = sphere()
    pl = pv.Plotter()
    pl.add_mesh(s)
    pl.view_isometric()
    pl.reset_camera()
    pl.view_xy()
    pl.add_mesh(examples.load_uniform(), reset_camera=True, culling=True)
    pl.view_yz(negative=True)
    pl.show()
    pl = pv.Plotter()
    pl.add_mesh(s)
    pl.camera.zoom(5)
    pl.camera.up = 0, 0, 10
    pl.show()


@plot
def test_multi_renderers():
    pl = pv.Plotter(shape=(2, 2))
    pl.subplot(0, 0)
    pl.add_text("Render Window 0", font_size=30)
    s = pv.Sphere()
    pl.add_mesh(s, scalars=s.points[:, 2], show_scalar_bar=False)
    pl.add_scalar_bar("Z", vertical=True)
    pl.subplot(0, 1)
    pl.add_text("Render Window 1", font_size=30)
    pl.add_mesh(pv.Cube(), show_edges=True)
    pl.subplot(1, 0)
    pl.add_text("Render Window 2", font_size=30)
    pl.add_mesh(pv.Arrow(), color="y", show_edges=True)
    pl.subplot(1, 1)
    pl.add_text("Render Window 3", position=(0.0, 0.0), font_size=30, viewport=True)
    pl.add_mesh(pv.Cone(), color="g", show_edges=True, culling=True)
    pl.add_bounding_box(render_lines_as_tubes=True, line_width=5)
    pl.show_bounds(all_edges=True)
    pl.update_bounds_axes()
    pl.show()


@plot
def test_subplot_groups():
    pl = pv.Plotter(shape=(3, 3), groups=[(1, [1, 2]), (np.s_[:], 0)])
    pl.subplot(0, 0)
    pl.add_mesh(pv.Sphere())
    pl.subplot(0, 1)
    pl.add_mesh(pv.Cube())
    pl.subplot(0, 2)
    pl.add_mesh(pv.Arrow())
    pl.subplot(1, 1)
    pl.add_mesh(pv.Cylinder())
    pl.subplot(2, 1)
    pl.add_mesh(pv.Cone())
    pl.subplot(2, 2)
    pl.add_mesh(pv.Box())
    pl.show()


@plot
def test_link_views():
    s = sphere()
    pl = pv.Plotter(shape=(1, 4))
    pl.subplot(0, 0)
    pl.add_mesh(s, smooth_shading=False, show_edges=False)
    pl.subplot(0, 1)
    pl.add_mesh(s, smooth_shading=True, show_edges=False)
    pl.subplot(0, 2)
    pl.add_mesh(s, smooth_shading=False, show_edges=True)
    pl.subplot(0, 3)
    pl.add_mesh(s, smooth_shading=True, show_edges=True)
    pl.link_views()
    pl.show()


@plot
def test_orthographic_slicer():
    u = uniform()
    u.set_active_scalars("Spatial Cell Data")
    slices = u.slice_orthogonal()
    pl = pv.Plotter(shape=(2, 2))
    pl.subplot(1, 1)
    pl.add_mesh(slices, clim=u.get_data_range())
    pl.add_axes()
    pl.enable()
    pl.subplot(0, 0)
    pl.add_mesh(slices["XY"])
    pl.view_xy()
    pl.disable()
    pl.subplot(0, 1)
    pl.add_mesh(slices["XZ"])
    pl.view_xz(negative=True)
    pl.disable()
    pl.subplot(1, 0)
    pl.add_mesh(slices["YZ"])
    pl.view_yz()
    pl.disable()
    pl.show()


@plot
def test_image_depth_parallel_projection():
    pl = pv.Plotter()
    pl.add_mesh(pv.ParametricRandomHills(), color=True)
    pl.enable_parallel_projection()
    pl.show()


@plot
def test_volume_rendering_from_plotter():
    pl = pv.Plotter()
    pl.add_volume(uniform(), opacity="sigmoid", cmap="jet", n_colors=15)
    pl.show()


@plot
def test_multiblock_volume_rendering():
    u = uniform()
    ds_b = u.copy()
    ds_b.origin = (9.0, 0.0, 0.0)
    data = pv.MultiBlock(dict(a=u.copy(), b=ds_b))
    data["a"].rename_array("Spatial Point Data", "a")
    data["b"].rename_array("Spatial Point Data", "b")
    data.plot(volume=True, multi_colors=True)


@plot
def test_plot_compare_four():
    mesh = examples.load_uniform()
    pv.plot_compare_four(
        mesh.contour(),
        mesh.threshold_percent(0.5),
        mesh.decimate_boundary(0.5),
        mesh.glyph(scale=False, orient=False),
        display_kwargs={"color": "w"},
    )


@plot
def test_plot_depth_peeling():
    pl = pv.Plotter()
    pl.add_mesh(examples.load_airplane())
    pl.enable_depth_peeling()
    pl.disable_depth_peeling()
    pl.show()


@plot
def test_plot_eye_dome_lighting_plotter():
    pl = pv.Plotter()
    pl.add_mesh(airplane())
    pl.enable_eye_dome_lighting()
    pl.show()


@plot
def test_plot_eye_dome_lighting_enable_disable():
    pl = pv.Plotter()
    pl.add_mesh(airplane())
    pl.enable_eye_dome_lighting()
    pl.disable_eye_dome_lighting()
    pl.show()


@plot
def test_opacity_by_array_direct():
    p = plane()
    plane_shift = p.translate((0, 0, 1), inplace=False)
    pl = pv.Plotter()
    pl.add_mesh(p, color="b", opacity=np.linspace(0, 1, p.n_points), show_edges=True)
    pl.add_mesh(plane_shift, color="r", opacity=np.linspace(0, 1, p.n_cells), show_edges=True)
    pl.show()


@plot
def test_opacity_by_array():
    u = uniform()
    u["opac"] = u["Spatial Point Data"] / u["Spatial Point Data"].max()
    pl = pv.Plotter()
    pl.add_mesh(u, scalars="Spatial Point Data", opacity="opac")
    pl.show()


@plot
def test_opacity_by_array_user_transform():
    u = uniform()
    u["Spatial Point Data"] /= u["Spatial Point Data"].max()
    pl = pv.Plotter()
    pl.add_mesh(u, scalars="Spatial Point Data", opacity=[0, 0.2, 0.9, 0.2, 0.1])
    pl.show()


@plot
def test_above_below_scalar_range_annotations():
    pl = pv.Plotter()
    pl.add_mesh(
        examples.load_uniform(),
        clim=[100, 500],
        cmap="viridis",
        below_color="blue",
        above_color="red",
    )
    pl.show()


@plot
def test_user_matrix_silhouette():
    matrix = [[-1, 0, 0, 1], [0, 1, 0, 2], [0, 0, -1, 3], [0, 0, 0, 1]]
    pl = pv.Plotter()
    pl.add_mesh(airplane(), silhouette=dict(line_width=10), user_matrix=matrix)
    pl.show()


@plot
def test_plot_string_array():
    mesh = examples.load_uniform()
    labels = np.empty(mesh.n_cells, dtype="<U10")
    labels[:] = "High"
    labels[mesh["Spatial Cell Data"] < 300] = "Medium"
    labels[mesh["Spatial Cell Data"] < 100] = "Low"
    mesh["labels"] = labels
    pl = pv.Plotter()
    pl.add_mesh(mesh, scalars="labels")
    pl.show()


@plot
def test_cmap_list():
    s = sphere()
    n = s.n_points
    scalars = np.empty(n)
    scalars[: n // 3] = 0
    scalars[n // 3 : 2 * n // 3] = 1
    scalars[2 * n // 3 :] = 2
    s.plot(scalars=scalars, cmap=["red", "green", "blue"])


@plot
def test_default_name_tracking():
    pl = pv.Plotter()
    for i in range(10):
        for j in range(10):
            pl.add_mesh(pv.Sphere(center=(i, j, 0)), color="tan")
    pl.show()


@plot
def test_add_background_image_global():
    pl = pv.Plotter()
    pl.add_mesh(sphere())
    pl.add_background_image(examples.mapfile, as_global=True)
    pl.show()


@plot
def test_add_background_image_not_global():
    pl = pv.Plotter()
    pl.add_mesh(sphere())
    pl.add_background_image(examples.mapfile, as_global=False)
    pl.show()


@plot
def test_add_floor():
    box = pv.Box((-100.0, -90.0, 20.0, 40.0, 100, 105)).outline()
    pl = pv.Plotter()
    pl.add_mesh(box, color="k")
    pl.add_floor(face="-Z", color="red", opacity=1.0)
    pl.show()


@plot
def test_add_remove_floor():
    pl = pv.Plotter()
    pl.add_mesh(sphere())
    pl.add_floor(color="b", line_width=2, lighting=True)
    pl.add_bounding_box()
    pl.add_mesh(pv.Sphere(radius=1.0))
    pl.update_bounds_axes()
    pl.show()


@plot
def test_log_scale():
    u = uniform()
    pl = pv.Plotter()
    pl.add_mesh(u, log_scale=True, clim=[-1, u.get_data_range()[1]])
    pl.show()


@plot
def test_set_focus():
    pl = pv.Plotter()
    pl.add_mesh(pv.Plane(), color="tan", show_edges=True)
    pl.set_focus((-0.5, -0.5, 0))
    pl.show()


@plot
def test_set_viewup():
    pl = pv.Plotter()
    pl.add_mesh(pv.Plane(), color="tan", show_edges=False)
    pl.add_mesh(pv.Plane(center=(0, 0, 1), i_size=0.5, j_size=0.5), color="red", show_edges=False)
    pl.set_viewup((1.0, 1.0, 1.0))
    pl.show()


def _shadow_planes(pl):
    for plane_y in [2, 5, 10]:
        screen = pv.Plane(center=(0, plane_y, 0), direction=(0, -1, 0), i_size=5, j_size=5)
        pl.add_mesh(screen, color="white")


@plot
def test_plot_shadows():
    pl = pv.Plotter(lighting=None)
    _shadow_planes(pl)
    light = pv.Light(
        position=(0, 0, 0),
        focal_point=(0, 1, 0),
        color="cyan",
        intensity=15,
        cone_angle=15,
        positional=True,
        show_actor=True,
        attenuation_values=(2, 0, 0),
    )
    pl.add_light(light)
    pl.view_vector((1, -2, 2))
    pl.disable_shadows()
    pl.enable_shadows()
    pl.enable_shadows()
    pl.show()


@plot
def test_plot_shadows_enable_disable():
    pl = pv.Plotter(lighting=None)
    _shadow_planes(pl)
    light = pv.Light(position=(0, 0, 0), focal_point=(0, 1, 0), color="cyan", intensity=15,
                     cone_angle=15)  # fmt: skip
    light.positional = True
    light.attenuation_values = (2, 0, 0)
    light.show_actor()
    pl.add_light(light)
    pl.view_vector((1, -2, 2))
    pl.enable_shadows()
    pl.disable_shadows()
    pl.show()


@plot
def test_plot_lighting_change_positional_true_false():
    light = pv.Light(positional=True, show_actor=True)
    pl = pv.Plotter(lighting=None)
    pl.add_light(light)
    light.positional = False
    pl.add_mesh(sphere())
    pl.show()


@plot
def test_plot_lighting_change_positional_false_true():
    light = pv.Light(positional=False, show_actor=True)
    pl = pv.Plotter(lighting=None)
    pl.add_light(light)
    light.positional = True
    pl.add_mesh(sphere())
    pl.show()


@plot
def test_scalar_cell_priorities():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [1.5, 1, 0], [0, 0, 1]])
    faces = np.hstack([[3, 0, 1, 2], [3, 0, 3, 2], [3, 0, 1, 3], [3, 1, 2, 3]])
    mesh = pv.PolyData(vertices, faces)
    mesh.cell_data["colors"] = [[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 255]]
    pl = pv.Plotter()
    pl.add_mesh(mesh, scalars="colors", rgb=True, preference="cell")
    pl.show()
    c = pv.Cone()
    c.cell_data["ids"] = list(range(c.n_cells))
    c.plot()


@plot
def test_collision_plot():
    sphere0 = pv.Sphere()
    sphere1 = pv.Sphere(radius=0.6, center=(-1, 0, 0))
    col, _ = sphere0.collision(sphere1, generate_scalars=True)
    pl = pv.Plotter()
    pl.add_mesh(col)
    pl.camera_position = "zy"
    pl.show()


@plot
def test_add_remove_background():
    s = sphere()
    pl = pv.Plotter(shape=(1, 2))
    pl.add_mesh(s, color="w")
    pl.add_background_image(examples.mapfile, as_global=False)
    pl.subplot(0, 1)
    pl.add_mesh(s, color="w")
    pl.add_background_image(examples.mapfile, as_global=False)
    pl.remove_background_image()
    pl.show()


@plot
def test_plot_mesh_background():
    examples.load_globe().plot(texture=pv.Texture(examples.mapfile), background="blue")


@plot
def test_splitting():
    nut = examples.load_nut()
    nut["sample_data"] = nut.points[:, 2]
    nut.plot(smooth_shading=True, split_sharp_edges=True, feature_angle=50, show_scalar_bar=False)


@plot
def test_plot_normals_smooth_shading():
    s = pv.Sphere(phi_resolution=5, theta_resolution=5)
    s.clear_data()
    s.plot_normals(show_mesh=True, color="red", smooth_shading=True)


@plot
def test_splitting_active_cells():
    cube = pv.Cube()
    cube.cell_data["cell_id"] = range(cube.n_cells)
    cube = cube.triangulate().subdivide(1)
    cube.plot(smooth_shading=True, split_sharp_edges=True, show_scalar_bar=False)


@plot
def test_add_cursor():
    pl = pv.Plotter()
    pl.add_mesh(pv.Sphere())
    pl.add_cursor()
    pl.show()


@plot
def test_rectlinear_edge_case():
    rec_grid = pv.RectilinearGrid(np.arange(-10, 10, 5), np.arange(-10, 10, 5), [1])
    rec_grid.plot(show_edges=True, cpos="xy")


@plot
def test_pointset_plot():
    ps = pointset()
    ps.plot()
    pl = pv.Plotter()
    pl.add_mesh(ps, scalars=range(ps.n_points), show_scalar_bar=False)
    pl.show()


@plot
def test_pointset_plot_as_points():
    ps = pointset()
    pl = pv.Plotter()
    pl.add_points(ps, scalars=range(ps.n_points), show_scalar_bar=False)
    pl.show()


@plot
def test_ruler():
    pl = pv.Plotter()
    pl.add_mesh(pv.Sphere())
    pl.add_ruler([-0.6, -0.6, 0], [0.6, -0.6, 0], font_size_factor=1.2)
    pl.view_xy()
    pl.show()


@plot
def test_legend_scale():
    pl = pv.Plotter()
    pl.add_mesh(sphere())
    pl.add_legend_scale(color="red")
    pl.show()


@plot
def test_culling_frontface():
    pl = pv.Plotter()
    pl.add_mesh(sphere(), culling="frontface")
    pl.show()


@plot
def test_add_text():
    pl = pv.Plotter()
    pl.add_text("Upper Left", position="upper_left", font_size=25, color="blue")
    pl.add_text("Center", position=(0.5, 0.5), viewport=True, orientation=-90)
    pl.show()


@plot
def test_plot_categories_int():
    s = sphere()
    s["data"] = s.points[:, 2]
    pl = pv.Plotter()
    pl.add_mesh(s, scalars="data", categories=5, lighting=False)
    pl.show()


@plot
def test_depth_of_field():
    pl = pv.Plotter()
    pl.add_mesh(pv.Sphere(), show_edges=True)
    pl.enable_depth_of_field()
    pl.show()


@plot
def test_blurring():
    pl = pv.Plotter()
    pl.add_mesh(pv.Sphere(), show_edges=True)
    pl.add_blurring()
    pl.show()


@plot
def test_ssaa_pass():
    pl = pv.Plotter()
    pl.add_mesh(pv.Sphere(), show_edges=True)
    pl.enable_anti_aliasing("ssaa")
    pl.show()


@plot
def test_fxaa_pass():
    # not one of PyVista's image tests: enable_anti_aliasing's other pass, as above
    pl = pv.Plotter()
    pl.add_mesh(pv.Sphere(), show_edges=True)
    pl.enable_anti_aliasing("fxaa")
    pl.show()


@plot
def test_ssao_pass():
    ugrid = pv.ImageData(dimensions=(2, 2, 2)).to_tetrahedra(5).explode()
    pl = pv.Plotter()
    pl.add_mesh(ugrid)
    pl.enable_ssao()
    pl.show()


@plot
def test_many_multi_pass():
    pl = pv.Plotter(lighting=None)
    pl.add_mesh(pv.Sphere(), show_edges=True)
    pl.add_light(pv.Light(position=(0, 0, 10)))
    pl.enable_anti_aliasing("ssaa")
    pl.enable_depth_of_field()
    pl.add_blurring()
    pl.enable_shadows()
    pl.enable_eye_dome_lighting()
    pl.show()


@plot
def test_ssaa_shadows():
    # the SSAA + shadows part of test_many_multi_pass on its own
    pl = pv.Plotter(lighting=None)
    pl.add_mesh(pv.Sphere(), show_edges=True)
    pl.add_light(pv.Light(position=(0, 0, 10)))
    pl.enable_anti_aliasing("ssaa")
    pl.enable_shadows()
    pl.show()


@plot
def test_plot_composite_many_options():
    mb = multiblock_poly()
    for block in mb:
        block["data"] = np.arange(block.n_points, dtype=np.uint8)
    pl = pv.Plotter()
    pl.add_composite(
        mb,
        scalars="data",
        annotations={94: "foo", 162: "bar"},
        above_color="k",
        below_color="w",
        clim=[64, 192],
        log_scale=True,
        flip_scalars=True,
        label="my composite",
    )
    pl.add_legend()
    pl.show()


@plot
def test_plot_composite_lookup_table():
    lut = pv.LookupTable("Greens", n_values=8)
    pl = pv.Plotter()
    pl.add_composite(multiblock_poly(), scalars="data_b", cmap=lut)
    pl.show()


@plot
def test_plot_composite_preference_cell():
    multiblock_poly()[:2].plot(preference="cell")


@plot
def test_plot_composite_poly_scalars_opacity():
    pl = pv.Plotter()
    _actor, mapper = pl.add_composite(
        multiblock_poly(),
        scalars="data_a",
        nan_color="green",
        color_missing_with_nan=True,
        smooth_shading=True,
        show_edges=True,
        cmap="bwr",
    )
    mapper.block_attr[1].color = "blue"
    mapper.block_attr[1].opacity = 0.5
    pl.camera_position = "xy"
    pl.show()


@plot
def test_plot_composite_poly_scalars_cell():
    pl = pv.Plotter()
    _actor, mapper = pl.add_composite(multiblock_poly(), scalars="cell_data")
    mapper.block_attr[1].color = "blue"
    pl.camera_position = "xy"
    pl.show()


@plot
def test_plot_composite_poly_no_scalars():
    pl = pv.Plotter()
    _actor, mapper = pl.add_composite(multiblock_poly(), color="red", lighting=False)
    pl.camera_position = "xy"
    mapper.block_attr[2].color = "blue"
    mapper.block_attr[3].visible = False
    pl.show()


@plot
def test_plot_composite_poly_component_norm():
    mb = multiblock_poly()
    for ii, block in enumerate(mb):
        data = block.compute_normals().point_data["Normals"]
        data[:, ii] *= 2
        block["data"] = data
    pl = pv.Plotter()
    pl.add_composite(mb, scalars="data", cmap="bwr")
    pl.show()


@plot
def test_plot_composite_rgba():
    mb = multiblock_poly()
    for i, block in enumerate(mb):
        rgba_value = np.zeros((block.n_points, 3), dtype=np.uint8)
        rgba_value[:, i] = np.linspace(0, 255, block.n_points)
        block["data"] = rgba_value
    pl = pv.Plotter()
    pl.add_composite(mb, scalars="data", rgba=True)
    pl.show()


@plot
def test_multi_plot_scalars():
    res = 5
    p = pv.Plane(j_resolution=res, i_resolution=res, direction=(0, 0, -1))
    p.clear_data()
    kek = np.tile(np.arange(res + 1), (res + 1, 1))
    p.point_data["u"] = kek.flatten().copy()
    p.point_data["v"] = kek.T.flatten().copy()
    pl = pv.Plotter(shape=(1, 2))
    pl.subplot(0, 0)
    pl.add_text('"u" point scalars')
    pl.add_mesh(p, scalars="u", copy_mesh=True)
    pl.subplot(0, 1)
    pl.add_text('"v" point scalars')
    pl.add_mesh(p, scalars="v", copy_mesh=True)
    pl.show()


@plot
def test_bool_scalars():
    s = sphere()
    s["scalars"] = np.zeros(s.n_points, dtype=bool)
    s["scalars"][::2] = 1
    pl = pv.Plotter()
    pl.add_mesh(s)
    pl.show()


@plot
def test_plot_cell():
    examples.plot_cell(examples.cells.Tetrahedron())


@plot
def test_tight_multiple_objects():
    pl = pv.Plotter()
    pl.add_mesh(
        pv.Cone(center=(0.0, -2.0, 0.0), direction=(0.0, -1.0, 0.0), height=1.0, radius=1.0)
    )
    pl.add_mesh(pv.Sphere(center=(0.0, 0.0, 0.0)))
    pl.camera.tight()
    pl.add_axes()
    pl.show()


@plot
def test_backface_params():
    mesh = pv.ParametricCatalanMinimal()
    params = dict(color="blue", smooth_shading=True)
    backface_params = dict(color="red", specular=1.0, specular_power=50.0)
    pl = pv.Plotter()
    pl.add_mesh(mesh, **params, backface_params=backface_params)
    pl.view_xz()
    pl.show()


@plot
def test_remove_bounds_axes():
    pl = pv.Plotter()
    pl.add_mesh(sphere())
    pl.show_bounds(grid="front", location="outer")
    pl.remove_bounds_axes()
    pl.show()


@plot
def test_lookup_table():
    lut = pv.LookupTable("viridis")
    lut.n_values = 8
    lut.below_range_color = "black"
    lut.above_range_color = "grey"
    lut.nan_color = "r"
    lut.nan_opacity = 0.5
    lut.plot()


@plot
def test_plot_nan_color():
    u = uniform()
    arg = u.active_scalars < u.active_scalars.mean()
    u.active_scalars[arg] = np.nan
    pl = pv.Plotter()
    pl.add_mesh(u, nan_opacity=0)
    pl.enable_depth_peeling()
    pl.show()
    pl = pv.Plotter()
    pl.add_mesh(u, nan_opacity=0.5, nan_color="green", scalar_bar_args=dict(nan_annotation=True))
    pl.enable_depth_peeling()
    pl.show()


@plot
def test_plotter_lookup_table():
    s = sphere()
    lut = pv.LookupTable("Reds")
    lut.n_values = 3
    lut.scalar_range = (s.points[:, 2].min(), s.points[:, 2].max())
    s.plot(scalars=s.points[:, 2], cmap=lut)


@plot
def test_plotter_volume_lookup_table():
    u = uniform()
    u.set_active_scalars("Spatial Point Data")
    lut = pv.LookupTable()
    lut.apply_cmap("coolwarm", 255)
    lut.apply_opacity("linear")
    lut.scalar_range = u.get_data_range()
    pl = pv.Plotter()
    pl.add_volume(u, cmap=lut)
    pl.show()


@plot
def test_plot_actor():
    pl = pv.Plotter()
    actor = pl.add_mesh(sphere(), lighting=False, color="b", show_edges=True)
    actor.plot()


@plot
def test_wireframe_color():
    sphere().plot(lighting=False, color="b", style="wireframe")


@plot
def test_view_xyz():
    pl = pv.Plotter()
    pl.add_mesh(colorful_tetrahedron(), scalars="colors", rgb=True, preference="cell")
    pl.view_xy()
    pl.add_axes()
    pl.show()


@plot
def test_plot_points_gaussian():
    sphere().plot(
        color="r",
        style="points_gaussian",
        render_points_as_spheres=False,
        point_size=20,
        opacity=0.5,
    )


@plot
def test_plot_points_gaussian_as_spheres():
    sphere().plot(
        color="b",
        style="points_gaussian",
        render_points_as_spheres=True,
        emissive=True,
        point_size=20,
        opacity=0.5,
    )


@plot
def test_plot_show_vertices():
    sphere().plot(
        color="w",
        show_vertices=True,
        point_size=20,
        lighting=False,
        render_points_as_spheres=True,
        vertex_style="points",
        vertex_opacity=0.1,
        vertex_color="b",
    )
    hexbeam().plot(
        color="w",
        opacity=0.5,
        show_vertices=True,
        point_size=20,
        lighting=True,
        render_points_as_spheres=True,
        vertex_style="points",
        vertex_color="r",
    )
    multiblock_all().plot(
        color="w", show_vertices=True, point_size=3, render_points_as_spheres=True
    )


@plot
def test_plot_individual_cell():
    hexbeam().get_cell(0).plot(color="b")


@plot
def test_plot_algorithm_cone():
    algo = pv.ConeSource()
    algo.SetResolution(8)
    pl = pv.Plotter()
    pl.add_mesh(algo, color="red", silhouette=True)
    pl.show()


@plot
def test_add_ids_algorithm():
    from pyvista.plotting.utilities import algorithms

    alg = algorithms.add_ids_algorithm(pv._vtk.vtkCubeSource())
    pl = pv.Plotter()
    pl.add_mesh(alg, scalars="point_ids")
    pl.show()


@plot
def test_color_cycler():
    pv.global_theme.color_cycler = "default"
    pl = pv.Plotter()
    pl.add_mesh(pv.Cone(center=(0, 0, 0)))
    pl.add_mesh(pv.Cube(center=(1, 0, 0)))
    pl.add_mesh(pv.Sphere(center=(1, 1, 0)))
    pl.add_mesh(pv.Cylinder(center=(0, 1, 0)))
    pl.show()


@plot
def test_plot_texture_flip_x():
    pl = pv.Plotter(window_size=(300, 200), lighting=None)
    mesh = pv.Sphere()
    pl.add_mesh(mesh, scalars=range(mesh.n_points), show_scalar_bar=False)
    pl.background_color = "w"
    texture = pv.Texture(pl.screenshot())
    pl.close()
    texture.flip_x().plot()


@plot
def test_add_remove_scalar_bar():
    s = sphere()
    pl = pv.Plotter()
    pl.add_mesh(s, scalars=s.points[:, 2], show_scalar_bar=False)
    pl.add_scalar_bar(interactive=True)
    pl.remove_scalar_bar()
    pl.show()
