"""Bad and extreme input through scene files, batches, the CLI, sized lights and the lab.

Each case ends in an error naming the file, key or line and the value, a warning naming
the actor, or a correct figure (docs/reliability.md); none in a raw traceback, a silent
default or "wrote" for a wrong picture.
"""

from __future__ import annotations

import json
import os
import socket
import warnings

import numpy as np
import pytest
import pyvista as pv
from PIL import Image

import vislight as vl
from vislight.apps.cli import main
from vislight.apps.scenefile import (
    SceneFileError,
    build_plotter,
    load_scene,
    render_settings,
    save_scene,
)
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
    pl2, _ = build_plotter(s)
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
    pl2, _ = build_plotter(s)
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


# --------------------------------------------------------------------------- batches
BATCH = {"size": (32, 24), "backend": "vtk"}


def test_same_stems_in_different_folders_keep_their_folders(tmp_path):
    for sub, shape in (("a", pv.Sphere()), ("b", pv.Cube()), ("b/c", pv.Cone())):
        (tmp_path / sub).mkdir(parents=True)
        shape.triangulate().save(tmp_path / sub / "s.vtk")
    inputs = [str(tmp_path / sub / "s.vtk") for sub in ("a", "b", "b/c")]
    m = vl.render_many(inputs, tmp_path / "out", **BATCH)
    outs = [f["output"] for f in m["figures"]]
    assert outs == ["a/s.png", "b/s.png", "b/c/s.png"]
    digests = set()
    for f in m["figures"]:
        from vislight.apps.batch import file_digest

        assert file_digest(tmp_path / "out" / f["output"]) == f["sha256"]
        digests.add(f["sha256"])
    assert len(digests) == 3  # three different pictures, none overwritten


def test_one_writer_per_output_folder(tmp_path):
    from vislight.apps.batch import LOCK, FolderLockedError, folder_lock

    pv.Sphere().save(tmp_path / "s.vtk")
    out = tmp_path / "out"
    out.mkdir()
    with folder_lock(out):
        with pytest.raises(FolderLockedError) as info:
            vl.render_many([str(tmp_path / "s.vtk")], out, **BATCH)
    assert f"pid {os.getpid()}" in str(info.value) and socket.gethostname() in str(info.value)
    assert not (out / LOCK).exists() and not (out / "s.png").exists()
    # a lock left by a process that is gone is taken over
    (out / LOCK).write_text(json.dumps({"pid": 2**22 + 12345, "host": socket.gethostname()}))
    assert vl.render_many([str(tmp_path / "s.vtk")], out, **BATCH)["summary"]["ok"] == 1
    assert not (out / LOCK).exists()


def _pvd(folder, timesteps, files=None):
    pv.Sphere().save(folder / "f.vtp")
    files = files or ["f.vtp"] * len(timesteps)
    pairs = zip(timesteps, files, strict=True)
    sets = "".join(f'<DataSet timestep="{t}" file="{f}"/>' for t, f in pairs)
    (folder / "run.pvd").write_text(f'<VTKFile type="Collection"><Collection>{sets}'
                                    "</Collection></VTKFile>")  # fmt: skip
    return folder / "run.pvd"


@pytest.mark.parametrize("t", ["nan", "inf", "-Infinity"])
def test_non_finite_pvd_timestep_is_refused_naming_file_and_value(tmp_path, t):
    path = _pvd(tmp_path, ["0", t])
    with pytest.raises(ValueError, match=rf"run.pvd: DataSet 1 timestep = '{t}'.*finite"):
        vl.render_many([str(path)], tmp_path / "out", **BATCH)


def test_a_pvd_that_lists_itself_is_a_clear_error(tmp_path):
    path = _pvd(tmp_path, ["0", "1"], ["f.vtp", "run.pvd"])
    with pytest.raises(ValueError, match="'run.pvd' is the collection itself"):
        vl.render_many([str(path)], tmp_path / "out", **BATCH)


def test_the_manifest_is_strict_json(tmp_path):
    path = _pvd(tmp_path, ["0", "1.5"])
    vl.render_many([str(path)], tmp_path / "out", **BATCH)
    text = (tmp_path / "out" / "manifest.json").read_text()

    def refuse(name):
        raise ValueError(f"not strict JSON: {name}")

    data = json.loads(text, parse_constant=refuse)
    assert [f["time"] for f in data["figures"]] == [0.0, 1.5]


@pytest.mark.parametrize("content", ["[1, 2]", "3", '{"figures": 7}'])
def test_a_manifest_that_is_not_one_is_a_clear_error(tmp_path, content):
    pv.Sphere().save(tmp_path / "s.vtk")
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "manifest.json").write_text(content)
    with pytest.raises(ValueError, match="is not a vislight manifest"):
        vl.render_many([str(tmp_path / "s.vtk")], tmp_path / "out", **BATCH)


def test_a_corrupt_mesh_in_a_batch_names_the_file_and_keeps_stderr_clean(tmp_path, capfd):
    pv.Sphere().save(tmp_path / "good.vtk")
    (tmp_path / "bad.vtk").write_bytes(b"# vtk DataFile Version 3.0\nx\nBINARY\n" + bytes(200))
    m = vl.render_many([str(tmp_path / "good.vtk"), str(tmp_path / "bad.vtk")],
                       tmp_path / "out", retries=0, **BATCH)  # fmt: skip
    bad = [f for f in m["figures"] if f["status"] == "failed"]
    assert len(bad) == 1 and "bad.vtk" in bad[0]["error"]
    err = capfd.readouterr().err
    assert "ERR|" not in err and "vtkDataReader" not in err, err


def test_a_scheduler_at_a_closed_port_fails_after_the_stated_timeout(tmp_path):
    pv.Sphere().save(tmp_path / "s.vtk")
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    with pytest.raises(
        ValueError, match=rf"scheduler: no Dask scheduler answers at .*:{port}"
    ) as e:
        vl.render_many([str(tmp_path / "s.vtk")], tmp_path / "out",
                       scheduler=f"tcp://127.0.0.1:{port}", **BATCH)  # fmt: skip
    # distributed says how long it waited: the stated limit, not its 30 s default
    assert f"after {limits.SCHEDULER_TIMEOUT:g} s" in str(e.value)


@pytest.mark.parametrize(
    "kw, match",
    [({"retries": -1}, "retries must be an integer in 0..100, got -1"),
     ({"retries": 10**6}, "MAX_RETRIES"),
     ({"workers": 1000}, "CPU cores here"),
     ({"workers": 0}, "workers must be")],
)  # fmt: skip
def test_batch_options_out_of_range_are_refused(tmp_path, kw, match):
    pv.Sphere().save(tmp_path / "s.vtk")
    with pytest.raises(ValueError, match=match):
        vl.render_many([str(tmp_path / "s.vtk")], tmp_path / "out", **kw, **BATCH)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("opt", [["--retries", "-1"], ["--workers", "1000"]])
def test_cli_batch_options_are_checked_for_one_figure_too(tmp_path, capsys, opt):
    pv.Sphere().save(tmp_path / "s.vtk")
    assert main(["render", str(tmp_path / "s.vtk"), "-o", str(tmp_path / "s.png"), *opt]) == 2
    err = capsys.readouterr().err
    assert err.startswith("vislight render: error: ") and opt[0][2:] in err
    assert not (tmp_path / "s.png").exists()


# --------------------------------------------------------------------------- the CLI
@pytest.fixture
def sphere(tmp_path):
    path = tmp_path / "s.vtk"
    pv.Sphere(theta_resolution=8, phi_resolution=8).save(path)
    return path


def _error(capsys) -> str:
    cap = capsys.readouterr()
    assert "wrote" not in cap.out and "Traceback" not in cap.err
    lines = [line for line in cap.err.splitlines() if "error:" in line]
    assert len(lines) == 1, cap.err
    return lines[0]


@pytest.mark.parametrize("samples", ["-3", "0", str(limits.MAX_SAMPLES + 1)])
@pytest.mark.parametrize("backend", ["shader", "raytrace"])
def test_cli_samples_out_of_range_are_refused(sphere, capsys, samples, backend):
    out = sphere.with_suffix(".png")
    args = ["render", str(sphere), "-o", str(out), "--size", "32x24", "--backend", backend]
    assert main([*args, "--samples", samples]) == 2
    assert "samples must be an integer in 1..4096" in _error(capsys)
    assert not out.exists()


@pytest.mark.parametrize("backend", ["shader", "raytrace"])
def test_a_render_time_exception_fails_the_command(sphere, capsys, monkeypatch, backend):
    import vislight.renderers.dispatch as dispatch
    from vislight.renderers.lighting import Lighting

    def broken(*_):
        raise np.linalg.LinAlgError("Singular matrix")

    if backend == "shader":  # an observer on the renderer, as the shader backend has
        original = Lighting.apply

        def apply_then_break(self, plotter, backend="vtk"):
            handle = original(self, plotter, backend=backend)
            plotter.renderer.AddObserver("StartEvent", broken)
            return handle

        monkeypatch.setattr(Lighting, "apply", apply_then_break)
    else:  # vl.render with a VTK render inside it that fails in an observer
        render = dispatch.render

        def render_then_break(plotter, *a, **kw):
            plotter.renderer.AddObserver("StartEvent", broken)
            plotter.render_window.Render()  # a GL render inside vl.render
            return render(plotter, *a, **kw)

        monkeypatch.setattr(dispatch, "render", render_then_break)
    out = sphere.with_suffix(".png")
    args = ["render", str(sphere), "-o", str(out), "--size", "32x24", "--backend", backend,
            "--samples", "1"]  # fmt: skip
    status = main(args)
    line = _error(capsys)
    assert status == 1 and "LinAlgError: Singular matrix" in line and "not written" in line
    assert not out.exists()


def test_a_render_time_exception_fails_a_scene_file(folder, capsys, monkeypatch):
    from vislight.renderers.lighting import Lighting

    original = Lighting.apply

    def apply_then_break(self, plotter, backend="vtk"):
        handle = original(self, plotter, backend=backend)
        plotter.renderer.AddObserver("StartEvent", lambda *_: 1 / 0)
        return handle

    monkeypatch.setattr(Lighting, "apply", apply_then_break)
    (folder / "s.toml").write_text('size = [32, 24]\nbackend = "shader"\n' + MESH)
    assert main(["render", str(folder / "s.toml")]) == 1
    assert "ZeroDivisionError" in _error(capsys)
    assert not (folder / "s.png").exists()


def test_zero_area_triangles_are_an_error_naming_the_mesh(tmp_path, capsys):
    pts = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0.0]])
    pv.PolyData(pts, faces=[3, 0, 1, 2, 3, 1, 2, 3]).save(tmp_path / "flat.vtk")
    assert main(["render", str(tmp_path / "flat.vtk"), "-o", str(tmp_path / "f.png")]) == 2
    line = _error(capsys)
    assert "flat.vtk" in line and "every one of its 2 faces has zero area" in line


def test_a_float32_mesh_collapsing_to_two_points_is_an_error(tmp_path, capsys, folder):
    s = pv.Sphere(theta_resolution=8, phi_resolution=8)
    s.points = (s.points.astype(np.float64) + (1e7 + 0.5, 1e7, 1e7)).astype(np.float32)
    assert len(np.unique(s.points, axis=0)) == 2  # float32 steps by 1 at 1e7
    s.save(tmp_path / "far.vtk")
    assert main(["render", str(tmp_path / "far.vtk"), "-o", str(tmp_path / "f.png")]) == 2
    line = _error(capsys)
    assert "far.vtk" in line and "zero area" in line and "float32" in line
    (folder / "far.toml").write_text(f'[[meshes]]\npath = "{tmp_path / "far.vtk"}"\n')
    assert main(["render", str(folder / "far.toml")]) == 2
    assert "far.vtk" in _error(capsys)


def test_an_empty_picture_is_never_wrote(folder, capsys):
    pv.Sphere(radius=1e-6).save(folder / "tiny.vtk")
    pv.Sphere(radius=1.0, center=(1e6, 0, 0)).save(folder / "unit.vtk")
    for backend in ("vtk", "shader"):
        (folder / "e.toml").write_text(
            f'size = [64, 48]\nbackend = "{backend}"\n[[meshes]]\npath = "tiny.vtk"\n'
            '[[meshes]]\npath = "unit.vtk"\n'
        )
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            assert main(["render", str(folder / "e.toml")]) == 2
        line = _error(capsys)
        assert "nothing of 'tiny.vtk', 'unit.vtk' is drawn" in line
        assert not (folder / "e.png").exists()


# --------------------------------------------------------------------------- geometry
def _inf_sphere():
    s = pv.Sphere(theta_resolution=16, phi_resolution=16).elevation()
    s.points[5] = (np.inf, 0.0, 0.0)
    return s


@pytest.mark.parametrize("backend", ["vtk", "shader", "raytrace"])
@pytest.mark.parametrize("scalars", [None, "Elevation"])
def test_inf_points_are_dropped_with_a_warning_and_the_camera_fits(backend, scalars):
    s = _inf_sphere()
    clean = pv.Sphere(theta_resolution=16, phi_resolution=16).elevation()
    images = []
    for mesh in (s, clean):
        pl = pv.Plotter(off_screen=True, window_size=(64, 48))
        pl.add_mesh(mesh, scalars=scalars, name="ball", show_scalar_bar=False)
        pl.reset_camera()  # fitted while the Inf point counts
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            res = vl.render(pl, vl.Lighting([vl.PointLight((0, 0, 5))]), backend=backend,
                            samples=1)  # fmt: skip
        named = [w for w in caught if issubclass(w.category, vl.NonFiniteGeometryWarning)]
        assert len(named) == (1 if mesh is s else 0)
        if named:
            assert "actor 'ball'" in str(named[0].message) and "Inf" in str(named[0].message)
        images.append(res.to_uint8())
        pl.close()
    drawn = [np.any(img != 255, axis=-1) for img in images]
    assert drawn[0].sum() > 0.5 * drawn[1].sum()  # the sphere, not a blank image
    if backend != "raytrace":  # GL: the camera is fitted again to what is drawn
        assert np.mean(drawn[0] == drawn[1]) > 0.97


@pytest.mark.parametrize("backend", ["vtk", "shader"])
def test_a_tiny_object_beside_a_huge_one_is_named(backend):
    pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    pl.add_mesh(pv.Sphere(radius=1e-6), name="tiny")
    pl.add_mesh(pv.Sphere(radius=1e6, center=(3e6, 0, 0)), name="huge")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        vl.render(pl, vl.Lighting([vl.PointLight((0, 0, 5))]), backend=backend)
    said = [str(w.message) for w in caught if issubclass(w.category, vl.ApproximationWarning)]
    assert len(said) == 1 and "actor 'tiny'" in said[0] and "'huge'" in said[0]
    pl.close()
    pl = pv.Plotter(off_screen=True, window_size=(64, 48))  # ordinary sizes: no warning
    pl.add_mesh(pv.Sphere(radius=1e-3), name="small")
    pl.add_mesh(pv.Sphere(radius=1.0, center=(3, 0, 0)), name="big")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        vl.render(pl, vl.Lighting([vl.PointLight((0, 0, 5))]), backend=backend)
    assert not [w for w in caught if issubclass(w.category, vl.ApproximationWarning)]
    pl.close()


# --------------------------------------------------------------------------- the lab
@pytest.mark.parametrize("host", ["not a host!", "", "999.1.1.1"])
def test_lab_host_that_is_not_one_names_the_option(capsys, host):
    assert main(["lab", "--host", host, "--port", "0"]) == 2
    line = _error(capsys)
    assert line.startswith("vislight lab: error: --host: ") and repr(host) in line


def test_lab_host_of_another_machine_is_refused(capsys):
    assert main(["lab", "--host", "192.0.2.1", "--port", "0"]) == 2  # TEST-NET-1
    assert "it must be an address of this machine" in _error(capsys)


def test_lab_on_every_interface_warns_that_it_is_open():
    from vislight.apps.lab.app import OpenNetworkWarning, check_host

    with pytest.warns(OpenNetworkWarning, match=r"--host 0.0.0.0: the lab is open to the network"):
        check_host("0.0.0.0", 8080)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert check_host("127.0.0.1") == "127.0.0.1" and check_host("localhost") == "localhost"


@pytest.mark.parametrize("which", ["mesh", "scene", "output"])
def test_cli_paths_no_file_can_have_name_the_option(tmp_path, capsys, sphere, which):
    long = "a" * 300
    args = {"mesh": [f"{long}.vtk"], "scene": [f"{long}.toml"],
            "output": [str(sphere), "-o", str(tmp_path / f"{long}.png")]}[which]  # fmt: skip
    assert main(["render", *args]) == 2
    line = _error(capsys)
    assert ("--output: " if which == "output" else "INPUT: ") in line
    assert "File name too long" in line


def test_output_with_a_long_name_is_an_output_path_error(tmp_path):
    from vislight.io.output import OutputPathError, check_output

    with pytest.raises(OutputPathError, match="File name too long"):
        check_output(tmp_path / ("b" * 300 + ".png"))
    with pytest.raises(OutputPathError, match="NUL byte"):
        check_output(str(tmp_path / "a\0.png"))


def test_a_texture_that_is_not_an_image_names_the_key(folder, capsys):
    (folder / "bad.png").write_text("not an image")
    (folder / "t.toml").write_text(MESH + 'texture = "bad.png"\n')
    assert main(["render", str(folder / "t.toml")]) == 2
    line = _error(capsys)
    assert "meshes[0].texture: cannot read the image" in line and "bad.png" in line


def test_a_dataset_index_for_a_file_of_one_dataset_is_refused(folder, capsys):
    (folder / "d.toml").write_text(MESH + "dataset = 3\n")
    assert main(["render", str(folder / "d.toml")]) == 2
    assert "dataset = 3 picks nothing" in _error(capsys)
