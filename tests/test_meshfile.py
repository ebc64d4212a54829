"""vislight.io.meshfile: a bad mesh file is one named error (API and CLI)."""

from __future__ import annotations

import struct

import numpy as np
import pytest
import pyvista as pv

from vislight.apps.cli import main
from vislight.io.meshfile import MeshFileError, check_binary_stl, read_mesh


def _files(tmp_path):
    tri = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0)
    files = {
        "empty.vtk": b"",
        "header-only.vtk": b"# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\n",
        "random.vtk": np.random.default_rng(0).bytes(3000),
        "random.ply": b"ply\n" + np.random.default_rng(1).bytes(3000),
        "random.stl": np.random.default_rng(2).bytes(3000),
        "huge.stl": bytes(80) + struct.pack("<I", 2**31) + tri,
        "x.xyz123": b"1 2 3\n",
    }
    for name, data in files.items():
        (tmp_path / name).write_bytes(data)
    return files


EXPECT = {
    "empty.vtk": "the file is empty",
    "header-only.vtk": "holds no data",
    "random.vtk": "cannot read",
    "random.ply": "holds no data|cannot read",
    "random.stl": "binary STL whose header claims",
    "huge.stl": "claims 2147483648 triangles",
    "x.xyz123": "unsupported file type '.xyz123'",
}


@pytest.mark.parametrize("name", sorted(EXPECT))
def test_bad_files_named(tmp_path, name):
    _files(tmp_path)
    with pytest.raises(MeshFileError, match=EXPECT[name]) as info:
        read_mesh(tmp_path / name)
    assert name in str(info.value)
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize("name", sorted(EXPECT))
def test_cli_one_line_exit_2(tmp_path, capfd, name):
    _files(tmp_path)
    out = tmp_path / "o.png"
    assert main(["render", str(tmp_path / name), "-o", str(out), "--size", "32x24"]) == 2
    err = capfd.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err  # VTK's own log lines silenced
    assert lines[0].startswith("vislight render: error: path: ")
    assert not out.exists()


def test_missing_and_folder(tmp_path):
    with pytest.raises(MeshFileError, match="no such file"):
        read_mesh(tmp_path / "nope.vtk")
    with pytest.raises(MeshFileError, match="is not a file"):
        read_mesh(tmp_path)


def test_good_files_still_read(tmp_path):
    pv.Sphere().save(tmp_path / "s.stl")  # binary
    pv.Sphere().save(tmp_path / "a.stl", binary=False)
    pv.Sphere().save(tmp_path / "s.vtk")
    assert check_binary_stl(tmp_path / "s.stl") == pv.Sphere().n_cells
    assert check_binary_stl(tmp_path / "a.stl") is None
    for name in ("s.stl", "a.stl", "s.vtk"):
        assert read_mesh(tmp_path / name).n_cells == pv.Sphere().n_cells
