"""CLI errors: one line, ``vislight CMD: error: ...``, exit 2 for bad input, 1 for failures."""

from __future__ import annotations

import pytest

from vislight.apps.cli import main


@pytest.fixture(scope="module")
def mesh_file(tmp_path_factory):
    import pyvista as pv

    path = tmp_path_factory.mktemp("mesh") / "s.vtk"
    pv.Sphere(theta_resolution=8, phi_resolution=8).save(path)
    return path


def _one_error_line(capsys, prog: str = "vislight render") -> str:
    cap = capsys.readouterr()
    lines = [line for line in cap.err.splitlines() if line.strip()]
    assert len(lines) == 1, cap.err
    assert lines[0].startswith(f"{prog}: error: ")
    assert "Traceback" not in cap.err
    assert "wrote" not in cap.out
    return lines[0]


@pytest.mark.parametrize("backend", ["shader", "raytrace"])
@pytest.mark.parametrize(
    "name, expect",
    [("x.txt", "unsupported suffix"), ("x.xyz123", "unsupported suffix"),
     ("d", "is a folder"), ("missing/x.png", "does not exist")],
)  # fmt: skip
def test_bad_output_paths(tmp_path, capsys, mesh_file, backend, name, expect):
    (tmp_path / "d.png").mkdir()
    out = tmp_path / name
    args = ["render", str(mesh_file), "-o", str(out), "--size", "32x24", "--backend", backend]
    assert main(args) == 2
    line = _one_error_line(capsys)
    assert expect in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.png"]


@pytest.mark.parametrize("backend", ["vtk", "raytrace"])
def test_dev_full_is_refused_before_rendering(capsys, mesh_file, backend):
    args = ["render", str(mesh_file), "-o", "/dev/full", "--size", "32x24", "--backend", backend]
    assert main(args) == 2
    assert "not a regular file" in _one_error_line(capsys)


def test_no_suffix_reports_the_real_path(tmp_path, capsys, mesh_file):
    out = tmp_path / "fig"
    args = ["render", str(mesh_file), "-o", str(out), "--size", "32x24", "--backend", "raytrace",
            "--samples", "1"]  # fmt: skip
    assert main(args) == 0
    text = capsys.readouterr().out
    assert f"wrote {out}.png " in text
    assert (tmp_path / "fig.png").read_bytes()[:4] == b"\x89PNG"
    assert not out.exists()


@pytest.mark.parametrize("backend", ["vtk", "raytrace"])
def test_jpeg_output_is_jpeg(tmp_path, capsys, mesh_file, backend):
    out = tmp_path / "fig.jpg"
    args = ["render", str(mesh_file), "-o", str(out), "--size", "32x24", "--backend", backend,
            "--samples", "1"]  # fmt: skip
    assert main(args) == 0
    assert out.read_bytes()[:3] == b"\xff\xd8\xff"


def test_usage_error_is_one_line(capsys):
    assert main(["render"]) == 2
    _one_error_line(capsys)
    assert main(["demo", "--backend", "nope"]) == 2
    _one_error_line(capsys, "vislight demo")


def test_debug_shows_the_traceback(tmp_path, capsys, mesh_file):
    args = ["render", str(mesh_file), "-o", str(tmp_path / "x.txt"), "--debug"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "Traceback" in err and "vislight render: error: " in err
    assert main(["--debug", *args[:-1]]) == 2
    assert "Traceback" in capsys.readouterr().err
