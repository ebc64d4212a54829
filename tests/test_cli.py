"""The command line: ``vislight demo`` renders the default scene headless."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from vislight.apps.cli import main
from vislight.apps.demo import parse_size


@pytest.mark.parametrize("backend", [None, "vtk", "shader"])
def test_demo_writes_a_real_picture(tmp_path, capsys, backend):
    out = tmp_path / "demo.png"
    extra = [] if backend is None else ["--backend", backend]
    assert main(["demo", "-o", str(out), "--size", "240x180", *extra]) == 0
    img = np.asarray(Image.open(out).convert("RGB"))
    assert img.shape == (180, 240, 3)
    assert img.std() > 20  # not empty, not uniform
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 500
    text = capsys.readouterr().out
    assert "wrote" in text and str(out) in text and " s" in text
    assert f"backend {backend or 'shader'}" in text


def test_python_dash_m_works(tmp_path):
    out = tmp_path / "m.png"
    res = subprocess.run([sys.executable, "-m", "vislight", "demo", "-o", str(out), "--size",
                          "64x48"], capture_output=True, text=True, timeout=120)  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert out.stat().st_size > 0


@pytest.mark.parametrize("text", ["1600", "0x100", "axb", "100x99999"])
def test_bad_size_is_a_clear_error(text, capsys):
    with pytest.raises(ValueError, match="size"):
        parse_size(text)
    assert main(["demo", "--size", text, "-o", "/nonexistent/x.png"]) == 2
    assert "size" in capsys.readouterr().err
