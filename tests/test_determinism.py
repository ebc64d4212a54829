"""Determinism: the same scene gives the same bytes (each backend, the demo, the tracer)."""

from __future__ import annotations

import numpy as np
import pytest

import vislight as vl
from vislight.apps.cli import main
from vislight.apps.demo import demo_lighting, demo_plotter


def _gl_png(backend: str, path) -> bytes:
    pl = demo_plotter((96, 72), multi_samples=0)
    res = vl.render(pl, demo_lighting(), backend=backend)
    pl.close()
    return res.save(path).read_bytes()


@pytest.mark.parametrize("backend", ["vtk", "shader"])
def test_gl_backend_twice_same_bytes(tmp_path, backend):
    a = _gl_png(backend, tmp_path / "a.png")
    b = _gl_png(backend, tmp_path / "b.png")
    assert a == b
    assert len(a) > 1000


def test_raytrace_samples_twice_same_bytes(tmp_path):
    def once(name, threads):
        pl = demo_plotter((64, 48), multi_samples=0, reflective_floor=True)
        res = vl.raytrace(pl, demo_lighting(), max_depth=2, samples=4, seed=3, threads=threads)
        pl.close()
        return res.linear, res.save(tmp_path / name).read_bytes()

    lin_a, a = once("a.png", 1)
    lin_b, b = once("b.png", 2)  # threads interleave differently: same image
    assert np.array_equal(lin_a, lin_b) and a == b
    pl = demo_plotter((64, 48), multi_samples=0, reflective_floor=True)
    other = vl.raytrace(pl, demo_lighting(), max_depth=2, samples=4, seed=4).linear
    pl.close()
    assert not np.array_equal(other, lin_a)  # the seed matters: the test can fail


@pytest.mark.parametrize("backend", ["shader", "raytrace"])
def test_demo_twice_same_bytes(tmp_path, capsys, backend):
    outs = [tmp_path / "1.png", tmp_path / "2.png"]
    for out in outs:
        args = ["demo", "-o", str(out), "--size", "64x48", "--backend", backend]
        assert main(args + (["--samples", "2"] if backend == "raytrace" else [])) == 0
    assert outs[0].read_bytes() == outs[1].read_bytes()
    capsys.readouterr()
