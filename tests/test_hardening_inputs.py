"""Bad and extreme input through scene files, batches, the CLI, sized lights and the lab.

Each case ends in an error naming the file, key or line and the value, a warning naming
the actor, or a correct figure (docs/reliability.md); none in a raw traceback, a silent
default or "wrote" for a wrong picture.
"""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from PIL import Image

import vislight as vl
from vislight.apps.cli import main
from vislight.apps.scenefile import SceneFileError, load_scene, render_settings, save_scene
from vislight.core import limits

MESH = '[[meshes]]\npath = "ball.vtk"\n'


@pytest.fixture
def folder(tmp_path):
    pv.Sphere(theta_resolution=12, phi_resolution=12).elevation().save(tmp_path / "ball.vtk")
    return tmp_path


def _load_error(folder, text: str | bytes, name: str = "bad.toml") -> SceneFileError:
    path = folder / name
    (path.write_bytes if isinstance(text, bytes) else path.write_text)(text)
    with pytest.raises(SceneFileError) as info:
        load_scene(path)
    assert name in str(info.value) and "\n" not in str(info.value)
    return info.value


# --------------------------------------------------------------------------- scene files
def test_invalid_utf8_names_the_file_line_and_byte(folder):
    err = _load_error(folder, b'size = [64, 48]\ntitle = "caf\xe9"\n' + MESH.encode())
    assert err.line == 2 and "not UTF-8" in str(err) and "0xe9" in str(err)


def test_deep_inline_table_is_refused_not_a_recursion_error(folder):
    text = "x = " + "{a = " * 5000 + "1" + "}" * 5000 + "\n" + MESH
    err = _load_error(folder, text)
    assert err.line == 1 and "nested 5000 deep" in str(err) and "MAX_NESTING" in str(err)


def test_a_path_part_past_name_max_names_the_key(folder):
    err = _load_error(folder, f'[[meshes]]\npath = "{"a" * 300}.vtk"\n')
    assert err.key == "meshes[0].path" and err.line == 2 and "cannot be used" in str(err)


def test_a_nul_byte_in_a_path_names_the_key(folder):
    err = _load_error(folder, '[[meshes]]\npath = "ball\\u0000.vtk"\n')
    assert err.key == "meshes[0].path" and "NUL" in str(err)
    with pytest.raises(SceneFileError, match="NUL"):
        load_scene(str(folder / "a\0.toml"))


def test_a_mesh_path_that_is_the_scene_file_itself(folder):
    err = _load_error(folder, '[[meshes]]\npath = "bad.toml"\n')
    assert err.key == "meshes[0].path" and "the scene file itself" in str(err)


@pytest.mark.parametrize(
    "up, expect",
    [([0, 0, 0], "must not be [0, 0, 0]"), ([2, 2, 2], "parallel to the view direction"),
     ([-1e-9, -1e-9, -1e-9], "parallel to the view direction")],
)  # fmt: skip
def test_view_up_parallel_or_zero_is_refused_at_load(folder, up, expect):
    cam = f"[camera]\nposition = [1, 1, 1]\nfocal_point = [0, 0, 0]\nview_up = {up}\n"
    err = _load_error(folder, MESH + cam)
    assert err.key == "camera.view_up" and err.line == 6 and expect in str(err)


def test_view_up_without_a_position_is_refused(folder):
    err = _load_error(folder, MESH + "[camera]\nview = 'xy'\nview_up = [0, 1, 0]\n")
    assert err.key == "camera.view_up" and "position" in str(err)


@pytest.mark.parametrize("zoom", [1e308, 1e5, 1e-5, 0])
def test_zoom_is_bounded(folder, zoom):
    err = _load_error(folder, MESH + f"[camera]\nzoom = {zoom!r}\n")
    lo, hi = limits.ZOOM_RANGE
    assert err.key == "camera.zoom" and f"[{lo}, {hi}]" in str(err)


def test_samples_past_the_limit_is_refused(folder):
    err = _load_error(folder, f"samples = {limits.MAX_SAMPLES + 1}\n" + MESH)
    assert err.key == "samples" and str(limits.MAX_SAMPLES) in str(err)


def test_explicit_colour_wins_over_the_files_active_scalars(folder):
    (folder / "c.toml").write_text(
        'size = [48, 36]\nbackend = "vtk"\n[[lights]]\nkind = "ambient"\ncolor = 1.0\n'
        '[[meshes]]\npath = "ball.vtk"\ncolor = [1.0, 0.0, 0.0]\n'
        "material = {ambient = 1.0, diffuse = 0.0, specular = 0.0}\n"
    )  # ball.vtk's active scalars are its Elevation
    img, _ = render_settings(load_scene(folder / "c.toml").settings)
    drawn = img[np.any(img != 255, axis=-1)]
    assert len(drawn) > 100
    # red, and red blended with the white background at the rim; no viridis
    assert np.all(drawn[:, 0] == 255) and np.all(drawn[:, 1] == drawn[:, 2])
    assert np.mean(np.all(drawn == (255, 0, 0), axis=-1)) > 0.8


def test_colour_and_scalars_together_are_refused(folder):
    err = _load_error(folder, MESH + 'scalars = "Elevation"\ncolor = [1, 0, 0]\n')
    assert err.key == "meshes[0].color" and "not both" in str(err)


def test_a_sweep_of_a_million_is_refused_at_once(folder):
    keys = "\n".join(f"'lights.0.intensity{k}' = [{', '.join(['1'] * 10)}]" for k in range(6))
    text = "[[lights]]\nkind = 'point'\n" + MESH + "[sweep]\n" + keys + "\n"
    err = _load_error(folder, text)
    assert err.key == "sweep" and "1000000 figures" in str(err)
    assert str(limits.MAX_SWEEP_FIGURES) in str(err)


def test_a_sweep_is_validated_once_per_value_and_built_lazily(folder):
    text = MESH + "[sweep]\ncamera.azimuth = [0, 10, 20, 30]\ncamera.elevation = [0, 5, 10]\n"
    (folder / "s.toml").write_text(text)
    spec = load_scene(folder / "s.toml")
    assert len(spec.variants) == 12 and len(spec.variants.done) == 1  # only the first
    assert spec.variants[11]["camera"]["azimuth"] == 30.0
    assert len(spec.variants.done) == 2


def test_cli_render_of_a_huge_sweep_is_a_one_line_error(folder, capsys):
    keys = "\n".join(f"camera.roll{k} = [{', '.join(['1'] * 10)}]" for k in range(6))
    (folder / "big.toml").write_text(MESH + "[sweep]\n" + keys + "\n")
    assert main(["render", str(folder / "big.toml"), "-o", str(folder / "out")]) == 2
    err = capsys.readouterr().err
    assert "1000000 figures" in err and err.count("\n") == 1


# --------------------------------------------------------------------------- save_scene
def _round_trip(pl, tmp_path, **kw):
    lighting = vl.Lighting([vl.AmbientLight(0.3), vl.PointLight((0, 0, 5), shadows=False)])
    path = save_scene(pl, lighting, tmp_path / "saved.toml", backend="vtk", **kw)
    return load_scene(path).settings


def test_save_scene_keeps_textures_points_listed_colormaps_and_edges(tmp_path):
    from matplotlib.colors import ListedColormap

    from vislight.apps.figure import checker_texture

    pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    globe = pv.Sphere(theta_resolution=16, phi_resolution=16).texture_map_to_sphere()
    tex = checker_texture(4, 2)
    pl.add_mesh(globe, texture=tex, show_edges=True, edge_color="red")
    cloud = pv.PolyData(np.random.default_rng(0).normal(size=(20, 3)))
    pl.add_points(cloud, point_size=7, render_points_as_spheres=True, color="blue")
    cmap = ListedColormap(["red", "green", "blue"])
    hills = pv.Sphere(center=(3, 0, 0)).elevation()
    pl.add_mesh(hills, scalars="Elevation", cmap=cmap, show_scalar_bar=False)
    s = _round_trip(pl, tmp_path)
    g, c, h = s["meshes"]
    assert g["show_edges"] is True and g["edge_color"] == [1.0, 0.0, 0.0]
    saved = np.asarray(Image.open(g["texture"]))
    assert np.array_equal(saved, tex.to_array()[::-1])
    assert c["style"] == "points" and c["points_as_spheres"] is True and c["point_size"] == 7.0
    bands = np.unique(np.asarray(h["cmap"]["listed"]), axis=0)  # its three flat bands
    assert len(bands) == 3 and len(h["cmap"]["listed"]) == 256
    # and they are drawn again as they were
    pl2, _ = vl.apps.scenefile.build_plotter(s)
    actors = list(pl2.renderer.GetActors())
    assert actors[0].GetTexture() is not None and actors[0].GetProperty().GetEdgeVisibility()
    assert actors[1].GetProperty().GetRenderPointsAsSpheres()

    def table(actor):
        lut = actor.GetMapper().GetLookupTable()
        return [lut.GetTableValue(k) for k in range(lut.GetNumberOfTableValues())]

    assert table(actors[2]) == table(list(pl.renderer.GetActors())[2])
    pl.close()
    pl2.close()


def test_save_scene_keeps_a_colour_over_active_scalars(tmp_path):
    pl = pv.Plotter(off_screen=True, window_size=(48, 36))
    a = pl.add_mesh(pv.Sphere().elevation(), color="red", name="ball")
    assert not a.GetMapper().GetScalarVisibility()
    s = _round_trip(pl, tmp_path)
    pl2, _ = vl.apps.scenefile.build_plotter(s)
    assert not list(pl2.renderer.GetActors())[0].GetMapper().GetScalarVisibility()
    pl.close()
    pl2.close()


def test_save_scene_refuses_subplots_unless_one_is_picked(tmp_path):
    from vislight.apps.figure import report_plotter

    pl, lighting = report_plotter((160, 80), n_points=10)
    with pytest.raises(ValueError, match=r"2 subplots \(shape \(1, 2\)\).*subplot=\(row, col\)"):
        save_scene(pl, lighting, tmp_path / "r.toml")
    path = save_scene(pl, lighting, tmp_path / "r.toml", subplot=(0, 1))
    s = load_scene(path).settings
    assert s["size"] == [80, 80] and s["meshes"][0]["scalar_bar"] is True
    with pytest.raises(ValueError, match="vtkCornerAnnotation"):  # its title
        save_scene(pl, lighting, tmp_path / "l.toml", subplot=(0, 0))
    pl.close()


def test_save_scene_refuses_what_it_cannot_hold_naming_it(tmp_path):
    lighting = vl.Lighting([vl.PointLight((0, 0, 5))])
    pl = pv.Plotter(off_screen=True, window_size=(48, 36))
    pl.add_mesh(pv.Spline(np.random.default_rng(1).normal(size=(5, 3)), 20),
                render_lines_as_tubes=True, line_width=5, name="path")  # fmt: skip
    with pytest.raises(ValueError, match="actor 'path': lines drawn as tubes"):
        save_scene(pl, lighting, tmp_path / "t.toml")
    pl.close()
    pl = pv.Plotter(off_screen=True, window_size=(48, 36))
    pl.add_mesh(pv.Sphere())
    pl.add_title("hello")
    with pytest.raises(ValueError, match="vtkCornerAnnotation"):
        save_scene(pl, lighting, tmp_path / "t.toml")
    pl.close()


# --------------------------------------------------------------------------- sized lights
def test_sized_light_samples_are_bounded():
    vl.PointLight((0, 0, 5), radius=0.1, samples=limits.MAX_LIGHT_SAMPLES)
    with pytest.raises(limits.ResourceLimitError, match="MAX_LIGHT_SAMPLES"):
        vl.PointLight((0, 0, 5), radius=0.1, samples=10**6)
    with pytest.raises(limits.ResourceLimitError, match="at most 1024"):
        vl.DistantLight((0, 0, -1), angle=1.0, samples=10**6)
    with pytest.raises(ValueError, match="MAX_LIGHT_SAMPLES"):
        vl.Light.from_dict({"kind": "point", "position": [0, 0, 1], "radius": 0.1,
                            "samples": 10**6})  # fmt: skip
