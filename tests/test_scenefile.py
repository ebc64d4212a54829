"""Scene files (``vislight.apps.scenefile``): read, validate with named errors, render, write."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from PIL import Image

import vislight as vl
from vislight.apps.cli import main
from vislight.apps.scenefile import (
    SceneFileError,
    build_plotter,
    dumps_toml,
    expand_sweep,
    key_lines,
    load_scene,
    loads_scene,
    render_settings,
)
from vislight.core import color

GOOD = """\
# a figure
size = [64, 48]
backend = "raytrace"
samples = 1

[camera]
view = "iso"
azimuth = 30

[lighting]
model = "blinn-phong"

[[lights]]
kind = "ambient"
color = 0.15

[[lights]]
kind = "point"
position = [3, 3, 5]
color = {blackbody = 3200}
intensity = 0.9

[[meshes]]
path = "ball.vtk"
scalars = "Elevation"
cmap = "magma"
material = {preset = "gold", shininess = 20}
"""


@pytest.fixture
def folder(tmp_path):
    pv.Sphere(theta_resolution=12, phi_resolution=12).elevation().save(tmp_path / "ball.vtk")
    return tmp_path


def test_a_scene_file_is_read_and_rendered(folder):
    spec = loads_scene(GOOD, base=folder)
    s = spec.settings
    assert s["size"] == [64, 48] and s["lighting"]["model"] == "blinn-phong"
    assert s["meshes"][0]["path"] == str(folder / "ball.vtk")
    assert s["lighting"]["lights"][1]["diffuse"] == {"blackbody": 3200.0, "intensity": 1.0}
    pl, lighting = build_plotter(s)
    assert lighting.lights[1] == vl.PointLight((3, 3, 5), color=vl.blackbody(3200),
                                               intensity=0.9)  # fmt: skip
    assert vl.get_material(pl.renderer.actors["mesh0"]).shininess == 20
    pl.close()
    img, info = render_settings(s)
    assert img.shape == (48, 64, 3) and info["backend"] == "raytrace" and info["rays"] > 0
    assert img.std() > 10


def test_cli_renders_a_scene_file(folder, capsys):
    (folder / "fig.toml").write_text(GOOD)
    assert main(["render", str(folder / "fig.toml")]) == 0
    assert "wrote" in capsys.readouterr().out
    assert np.asarray(Image.open(folder / "fig.png")).shape == (48, 64, 3)


BAD = [
    ("samples = -3\n[[meshes]]\npath = 'ball.vtk'\n", "samples", 1, "-3"),
    ("smaples = 3\n[[meshes]]\npath = 'ball.vtk'\n", "smaples", 1, "did you mean 'samples'"),
    (
        "[[meshes]]\npath = 'ball.vtk'\n\n[[lights]]\nkind = 'point'\nintensity = -1\n",
        "lights[0].intensity",
        6,
        "-1",
    ),
    (
        "[[meshes]]\npath = 'ball.vtk'\n[[meshes]]\npath = 'nope.vtk'\n",
        "meshes[1].path",
        4,
        "'nope.vtk'",
    ),
    (
        "[[meshes]]\npath = 'ball.vtk'\nmaterial = {preset = 'gold', shinyness = 3}\n",
        "meshes[0].material.shinyness",
        3,
        "3",
    ),
    ("[[meshes]]\npath = 'ball.vtk'\ncmap = 'no-such-map'\n", "meshes[0].cmap", 3, "no-such-map"),
    (
        "[[meshes]]\npath = 'ball.vtk'\n[[lights]]\nkind = 'spot'\n\ncutoff = 120\n",
        "lights[0].cutoff",
        6,
        "120",
    ),
    (
        "[[meshes]]\npath = 'ball.vtk'\n[[lights]]\nkind = 'point'\ncolor = {illuminant = 'Q'}\n",
        "lights[0].color",
        5,
        "illuminant",
    ),
    (
        "[camera]\nposition = [1, 1, 1]\n[[meshes]]\npath = 'ball.vtk'\n",
        "camera",
        1,
        "focal_point",
    ),
    (
        "[[meshes]]\npath = 'ball.vtk'\n[sweep]\ncamera.azimuth = ['a', 2]\n",
        "camera.azimuth",
        4,
        "'a'",
    ),
    (
        "[[meshes]]\npath = 'ball.vtk'\n[sweep]\n'lights.3.intensity' = [1, 2]\n",
        "sweep.lights.3.intensity",
        4,
        "not in the scene",
    ),
    ("size = [10, 10\n", "", 1, "not valid TOML"),
    ("size = [64, 48]\nsamples = = 3\n", "", 2, "not valid TOML"),
    ("backend = 'povray'\n[[meshes]]\npath = 'ball.vtk'\n", "backend", 1, "povray"),
    ("size = [64, 48]\n", "meshes", None, "at least one"),
]


@pytest.mark.parametrize(("text", "key", "line", "shown"), BAD)
def test_bad_scene_files_name_key_line_and_value(folder, text, key, line, shown):
    (folder / "bad.toml").write_text(text)
    with pytest.raises(SceneFileError) as info:
        load_scene(folder / "bad.toml")
    err = info.value
    assert err.key == key and err.line == line
    assert shown in str(err)
    where = f"bad.toml:{line}: " if line else "bad.toml: "
    assert where in str(err) and str(err).count("\n") == 0


def test_bad_scene_file_is_a_one_line_cli_error(folder, capsys):
    (folder / "bad.toml").write_text("samples = 0\n[[meshes]]\npath = 'ball.vtk'\n")
    assert main(["render", str(folder / "bad.toml")]) == 2
    err = capsys.readouterr().err
    assert "bad.toml:1: samples = 0" in err and err.count("\n") == 1


def test_key_lines_follow_tables_arrays_and_inline_tables():
    text = ('a = 1\n[[m]]\nx = 1\n[[m]]\n# c\n"y z" = {p = 1, q = [1,\n 2]}\nw = 3\n'
            '[m.sub]\nv = 1\n[t]\nk.j = 2\n')  # fmt: skip
    lines = key_lines(text)
    assert lines[("a",)] == 1 and lines[("m", 0, "x")] == 3
    assert lines[("m", 1, "y z", "q")] == 6 and lines[("m", 1, "w")] == 8
    assert lines[("m", 1, "sub", "v")] == 10 and lines[("t", "k", "j")] == 12


def test_sweep_variants(folder):
    text = GOOD + '\n[sweep]\ncamera.azimuth = [0, 90]\n"meshes.0.material" = ["jade", "ruby"]\n'
    (folder / "s.toml").write_text(text)
    spec = load_scene(folder / "s.toml")
    variants = expand_sweep(spec)
    assert [v for v, _ in variants] == [
        {"camera.azimuth": a, "meshes.0.material": m}
        for a in (0, 90) for m in ("jade", "ruby")
    ]  # fmt: skip
    assert variants[3][1]["meshes"][0]["material"]["name"] == "ruby"
    assert variants[3][1]["camera"]["azimuth"] == 90.0
    zipped = text.replace("[sweep]\n", '[sweep]\ncombine = "zip"\n')
    (folder / "z.toml").write_text(zipped)
    assert len(expand_sweep(load_scene(folder / "z.toml"))) == 2


def test_save_scene_round_trips_a_live_plot(folder, tmp_path):
    pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    mesh = pv.read(folder / "ball.vtk")
    a = pl.add_mesh(
        mesh, scalars="Elevation", cmap="plasma", clim=[0.1, 0.9], show_scalar_bar=False
    )
    vl.set_material(a, vl.Material(color=vl.reflectance("dark skin"), reflectivity=0.2))
    pl.camera_position = [(3, 2, 4), (0, 0, 0), (0, 0, 1)]
    lighting = vl.Lighting(
        [
            vl.AmbientLight(0.1),
            vl.SpotLight((0, 0, 4), (0, 0.2, -1), cutoff=25, color=vl.illuminant("FL2")),
        ],
        model="blinn-phong",
    )
    path = vl.save_scene(pl, lighting, tmp_path / "saved.toml", backend="raytrace", samples=1)
    spec = load_scene(path)
    s = spec.settings
    assert s["meshes"][0]["scalars"] == "Elevation" and s["meshes"][0]["cmap"] == "plasma"
    assert s["meshes"][0]["clim"] == [0.1, 0.9]
    assert vl.Material.from_dict(s["meshes"][0]["material"]) == vl.get_material(a)
    assert vl.Lighting.from_dict(s["lighting"]).lights == lighting.lights
    assert s["camera"]["position"] == [3.0, 2.0, 4.0]
    # The saved scene renders the same picture as the live plot.
    live = vl.render(pl, lighting, backend="raytrace", samples=1, max_depth=2)
    img, _ = render_settings(s)
    assert np.array_equal(img, color.to_uint8(live.linear, "linear"))
    pl.close()


def test_dumps_toml_round_trips_through_tomllib():
    import tomllib

    data = {"a": 1, "b": [1.5, -2e-300, 3.0], "s": 'q"\\\n', "t": {"x": True, "y": [[1, 2]]},
            "arr": [{"k": "point", "p": [0.1, 0.2, 0.3]}, {"k": "ambient", "c": {"z": 1}}],
            "weird key": 0.1}  # fmt: skip
    assert tomllib.loads(dumps_toml(data)) == data
