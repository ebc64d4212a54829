"""``vislight render``: a report figure of a mesh file, headless."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from PIL import Image

from vislight.apps.cli import main
from vislight.apps.figure import render_file, studio_lighting


@pytest.fixture
def mesh_file(tmp_path):
    path = tmp_path / "hills.vtk"
    pv.ParametricRandomHills(random_seed=1, u_res=30, v_res=30).elevation().save(path)
    return path


@pytest.mark.parametrize("backend", ["shader", "raytrace"])
def test_render_writes_a_lit_picture(mesh_file, tmp_path, backend):
    out = tmp_path / "fig.png"
    info = render_file(mesh_file, out, scalars="Elevation", size=(96, 72), backend=backend,
                       samples=1)  # fmt: skip
    assert info["backend"] == backend
    img = np.asarray(Image.open(out).convert("RGB")).astype(float)
    assert img.shape == (72, 96, 3)
    covered = img.min(-1) < 250  # not the white background
    assert covered.mean() > 0.2
    assert img[covered].std() > 10  # lit, not flat


def test_cli_render_auto_says_what_it_chose(mesh_file, tmp_path, capsys):
    out = tmp_path / "auto.png"
    assert main(["render", str(mesh_file), "-o", str(out), "--size", "64x48", "--samples",
                 "1"]) == 0  # fmt: skip
    text = capsys.readouterr().out
    # Only the key light's shadow is called for: the shader backend draws it exactly.
    assert "backend shader" in text and "only shadows called for" in text
    assert main(["render", str(mesh_file), "-o", str(out), "--size", "64x48",
                 "--no-shadows"]) == 0  # fmt: skip
    assert "no global effect called for" in capsys.readouterr().out
    # --scale and --transparent-background hold whichever backend auto picks.
    assert main(["render", str(mesh_file), "-o", str(out), "--size", "64x48", "--scale", "2",
                 "--transparent-background"]) == 0  # fmt: skip
    assert np.asarray(Image.open(out)).shape == (96, 128, 4)
    assert "ray-tracing options ignored: alpha" not in capsys.readouterr().out


def test_render_bad_input(mesh_file, tmp_path, capsys):
    with pytest.raises(ValueError, match="path: no such file"):
        render_file(tmp_path / "nope.vtk", tmp_path / "x.png")
    with pytest.raises(ValueError, match="scalars: 'height'"):
        render_file(mesh_file, tmp_path / "x.png", scalars="height")
    with pytest.raises(ValueError, match="cmap: unknown colormap 'nope'"):
        render_file(mesh_file, tmp_path / "x.png", cmap="nope")
    with pytest.raises(ValueError, match="backend must be one of"):
        render_file(mesh_file, tmp_path / "x.png", backend="opengl")
    assert main(["render", str(mesh_file), "--size", "10x10"]) == 2
    assert "size" in capsys.readouterr().err


def test_studio_lighting_faces_the_eye():
    lighting = studio_lighting((-1, 1, -1, 1, -1, 1), eye=(10, 0, 0))
    key = lighting.lights[1]
    assert key.position[0] > 1  # on the eye's side of the box
    with pytest.raises(ValueError, match="bounds"):
        studio_lighting((1, 0, 0, 1, 0, 1))
    with pytest.raises(ValueError, match="eye must differ"):
        studio_lighting((-1, 1, -1, 1, -1, 1), eye=(0, 0, 0))


@pytest.mark.parametrize("backend", ["shader", "raytrace"])
def test_report_options_scale_transparency_title_bar_edges(mesh_file, tmp_path, backend):
    def run(name, *extra):
        out = tmp_path / f"{name}.png"
        args = ["render", str(mesh_file), "-o", str(out), "--size", "80x60", "--samples", "1",
                "--backend", backend, "--scalars", "Elevation", *extra]  # fmt: skip
        assert main(args) == 0
        return np.asarray(Image.open(out)).astype(float)

    plain = run("plain", "--no-scalar-bar")
    assert plain.shape == (60, 80, 3)
    assert run("scaled", "--scale", "2", "--no-scalar-bar").shape == (120, 160, 3)
    clear = run("clear", "--transparent-background", "--no-scalar-bar")
    assert clear.shape == (60, 80, 4)
    assert clear[0, 0, 3] == 0 and clear[30, 40, 3] == 255  # corner clear, mesh opaque
    titled = run("titled", "--title", "Hills", "--no-scalar-bar")
    assert (np.abs(titled - plain).max(-1) > 100).sum() > 20  # the title's glyphs
    barred = run("barred", "--scalar-bar")
    assert np.abs(barred - plain).max(-1).astype(bool).sum() > 50
    edged = run("edged", "--show-edges", "--no-scalar-bar")
    assert np.abs(edged - plain).max(-1).astype(bool).sum() > 100


def test_scalar_bar_needs_scalars(mesh_file, tmp_path):
    with pytest.raises(ValueError, match="scalar_bar: a scalar bar needs scalars"):
        render_file(mesh_file, tmp_path / "x.png", scalar_bar=True)
    with pytest.raises(ValueError, match="scale must be an integer >= 1, got 0"):
        render_file(mesh_file, tmp_path / "x.png", scale=0)
