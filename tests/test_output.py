"""Atomic outputs (vislight.io.output): no partial file, errors that name the path."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from PIL import Image

from vislight.io.output import (
    OutputError,
    OutputPathError,
    UnsupportedOutputError,
    atomic_open,
    check_output,
    image_path,
    save_figure,
    write_bytes,
    write_image,
    write_text,
    write_with,
)

RGB = np.arange(4 * 5 * 3, dtype=np.uint8).reshape(4, 5, 3)


def _leftovers(folder) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def test_png_round_trip_and_default_suffix(tmp_path):
    out = write_image(tmp_path / "fig", RGB)
    assert out == tmp_path / "fig.png"
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert np.array_equal(np.asarray(Image.open(out)), RGB)
    assert _leftovers(tmp_path) == ["fig.png"]


@pytest.mark.parametrize("suffix", [".jpg", ".jpeg", ".JPG"])
def test_jpeg_by_suffix(tmp_path, suffix):
    out = write_image(tmp_path / f"fig{suffix}", RGB)
    assert out.read_bytes()[:3] == b"\xff\xd8\xff"
    assert Image.open(out).format == "JPEG"


@pytest.mark.parametrize("name", ["fig.txt", "fig.xyz123", "fig.tiff"])
def test_unsupported_suffix_is_refused(tmp_path, name):
    with pytest.raises(UnsupportedOutputError, match=r"unsupported suffix.*\.png"):
        write_image(tmp_path / name, RGB)
    assert _leftovers(tmp_path) == []
    assert issubclass(UnsupportedOutputError, ValueError)


def test_image_path_names_no_file():
    with pytest.raises(UnsupportedOutputError, match="names no file"):
        image_path("..")


def test_missing_folder(tmp_path):
    target = tmp_path / "nope" / "x.png"
    with pytest.raises(OutputPathError, match="does not exist") as info:
        write_image(target, RGB)
    assert str(target) in str(info.value)
    assert not (tmp_path / "nope").exists()


def test_path_is_a_folder(tmp_path):
    (tmp_path / "d.png").mkdir()
    with pytest.raises(OutputPathError, match="is a folder"):
        write_image(tmp_path / "d.png", RGB)
    assert _leftovers(tmp_path / "d.png") == []


def test_parent_is_a_file(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(OutputPathError, match="not a folder"):
        check_output(tmp_path / "f" / "x.png")


def test_device_is_refused():
    with pytest.raises(OutputPathError, match="not a regular file"):
        write_bytes("/dev/full", b"abc")
    with pytest.raises(OutputPathError, match="not a regular file"):
        check_output("/dev/null")


def test_read_only_folder(tmp_path, monkeypatch):
    """A folder that refuses new files (simulated: the suite may run as root)."""
    import tempfile

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkstemp", refuse)
    with pytest.raises(OutputPathError, match="Permission denied") as info:
        check_output(tmp_path / "x.png")
    assert str(tmp_path / "x.png") in str(info.value)
    with pytest.raises(OutputError, match="Permission denied"):
        write_image(tmp_path / "x.png", RGB)
    assert _leftovers(tmp_path) == []


def test_file_size_limit_leaves_nothing(tmp_path):
    """Under RLIMIT_FSIZE the write fails with EFBIG: no partial file, old file kept."""
    (tmp_path / "big.png").write_bytes(b"old")
    code = textwrap.dedent(f"""
        import resource, sys, numpy as np
        from vislight.io.output import write_image, OutputError
        resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))
        rng = np.random.default_rng(0)
        try:
            write_image({str(tmp_path / "big.png")!r},
                        rng.integers(0, 255, (200, 200, 3), dtype=np.uint8))
        except OutputError as exc:
            print("ERR", exc)
            sys.exit(1)
    """)
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60)  # fmt: skip
    assert res.returncode == 1, res.stderr
    assert "ERR cannot write" in res.stdout and "big.png" in res.stdout
    assert _leftovers(tmp_path) == ["big.png"]
    assert (tmp_path / "big.png").read_bytes() == b"old"


def test_failing_writer_leaves_nothing_and_keeps_old(tmp_path):
    target = tmp_path / "t.csv"
    target.write_text("old")
    with pytest.raises(RuntimeError, match="boom"):
        with atomic_open(target) as fh:
            fh.write("half")
            raise RuntimeError("boom")
    assert target.read_text() == "old"
    assert _leftovers(tmp_path) == ["t.csv"]


def test_writer_that_writes_nothing(tmp_path):
    with pytest.raises(OutputError, match="no data"):
        write_with(tmp_path / "m.vtk", lambda p: None)
    assert _leftovers(tmp_path) == []


def test_replaces_and_keeps_usual_permissions(tmp_path):
    target = tmp_path / "t.txt"
    target.write_text("old")
    write_text(target, "new")
    assert target.read_text() == "new"
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask


def test_save_figure(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(1, 1))
    out = save_figure(fig, tmp_path / "p.png", dpi=20)
    plt.close(fig)
    assert out.read_bytes()[:4] == b"\x89PNG"
    assert _leftovers(tmp_path) == ["p.png"]


def test_write_with_a_vtk_writer(tmp_path):
    import pyvista as pv

    out = write_with(tmp_path / "s.vtk", pv.Sphere().save)
    assert pv.read(out).n_points == pv.Sphere().n_points
    assert _leftovers(tmp_path) == ["s.vtk"]
