"""Fuzzing (issue 17): every bad input is a named ValueError/TypeError, never a crash.

Property tests over the public constructors and ``shade`` with extreme floats, wrong
shapes, wrong types, complex values and NaN/Inf; the CLI over bad sizes; renders of
adversarial mesh files each in its own process with a time limit, so that a crash
(SIGABRT, SIGSEGV) or a hang fails one test, not the suite. Bounded: small sizes and a
few dozen examples each, to stay quick on 2 cores.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import array_shapes, arrays

import vislight as vl
from vislight.apps.demo import parse_size

FUZZ = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])

extreme = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-308, 5e-324, 1e308, -1e308, 1e39, 1e-300, 1e300]),
)
scalarish = st.one_of(
    extreme,
    st.integers(-(10**30), 10**30),
    st.complex_numbers(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.none(),
    st.text(max_size=4),
)
vectorish = st.one_of(
    st.lists(scalarish, min_size=0, max_size=5),
    st.tuples(extreme, extreme, extreme),
    arrays(np.float64, array_shapes(max_dims=2, max_side=4), elements=extreme),
    arrays(np.complex128, (3,), elements=st.complex_numbers(max_magnitude=1e3)),
    scalarish,
)


def _check_outcome(make, field: str) -> object | None:
    """``make()`` either returns, or raises ValueError/TypeError naming ``field``."""
    try:
        return make()
    except (ValueError, TypeError) as exc:
        assert field in str(exc), f"message does not name {field!r}: {exc}"
        return None


def _finite_light(light) -> None:
    assert np.all(np.isfinite(light.matrix))
    for attr in ("position", "direction"):
        if hasattr(light, attr):
            assert np.all(np.isfinite(getattr(light, attr)))
    if hasattr(light, "direction"):
        assert np.linalg.norm(light.direction) == pytest.approx(1.0)


@FUZZ
@given(position=vectorish, intensity=scalarish)
def test_point_light(position, intensity):
    light = _check_outcome(lambda: vl.PointLight(position), "position")
    if light is not None:
        _finite_light(light)
    light = _check_outcome(lambda: vl.PointLight((0, 0, 1), intensity=intensity), "intensity")
    if light is not None:
        _finite_light(light)


@FUZZ
@given(direction=vectorish, color=vectorish)
def test_distant_light(direction, color):
    light = _check_outcome(lambda: vl.DistantLight(direction), "direction")
    if light is not None:
        _finite_light(light)
    light = _check_outcome(lambda: vl.DistantLight((0, 0, -1), color=color), "color")
    if light is not None:
        _finite_light(light)


@FUZZ
@given(cutoff=scalarish, exponent=scalarish, attenuation=vectorish)
def test_spot_light(cutoff, exponent, attenuation):
    for field, kw in (("cutoff", dict(cutoff=cutoff)), ("exponent", dict(exponent=exponent)),
                      ("attenuation", dict(attenuation=attenuation))):  # fmt: skip
        light = _check_outcome(lambda kw=kw: vl.SpotLight((0, 0, 5), (0, 0, -1), **kw), field)
        if light is not None:
            _finite_light(light)


@FUZZ
@given(value=scalarish, color=vectorish)
def test_material(value, color):
    for field in ("ambient", "diffuse", "specular", "shininess"):
        m = _check_outcome(lambda field=field: vl.Material(**{field: value}), field)
        if m is not None:
            assert np.all(np.isfinite(m.ambient)) and np.isfinite(m.shininess)
    m = _check_outcome(lambda: vl.Material(color=color), "color")
    if m is not None:
        assert np.all((m.diffuse >= 0) & np.isfinite(m.diffuse))


@FUZZ
@given(name=scalarish)
def test_material_preset(name):
    _check_outcome(lambda: vl.Material.preset(name), "Material.preset")


@FUZZ
@given(model=scalarish, two_sided=scalarish, lights=st.one_of(scalarish, vectorish))
def test_lighting(model, two_sided, lights):
    _check_outcome(lambda: vl.Lighting([vl.AmbientLight(0.1)], model=model), "model")
    _check_outcome(lambda: vl.Lighting([vl.AmbientLight(0.1)], two_sided=two_sided), "two_sided")
    _check_outcome(lambda: vl.Lighting(lights), "lights")


shapes = st.tuples(st.integers(0, 4), st.integers(1, 4))


@FUZZ
@given(
    points=st.one_of(arrays(np.float64, shapes, elements=extreme), vectorish),
    normals=st.one_of(arrays(np.float64, shapes, elements=extreme), vectorish),
    eye=vectorish,
    two_sided=scalarish,
)
def test_shade_arrays(points, normals, eye, two_sided):
    lights = [vl.AmbientLight(0.1), vl.PointLight((1, 2, 3)), vl.DistantLight((0, 0, -1))]
    try:
        out = vl.shade(points, normals, eye, lights, vl.Material(), two_sided=two_sided)
    except (ValueError, TypeError) as exc:
        fields = ("points", "normals", "eye", "two_sided")
        assert any(f in str(exc) for f in fields), str(exc)
        return
    assert out.shape == np.asarray(points).shape
    assert np.all(np.isfinite(out)) and np.all(out >= 0)


@FUZZ
@given(
    pts=arrays(np.float64, (3, 3), elements=st.floats(-1e300, 1e300)),
    nrm=arrays(np.float64, (3, 3), elements=st.floats(-1e300, 1e300)),
    intensity=st.floats(0, 1e308),
    visibility=st.one_of(st.none(), arrays(np.float64, (3,), elements=extreme)),
)
def test_shade_extreme_finite_values(pts, nrm, intensity, visibility):
    """Finite input, however extreme: a finite, non-negative result or a named error."""
    lights = [vl.PointLight((0, 0, 5), intensity=intensity), vl.SpotLight((1, 0, 5))]
    vis = None if visibility is None else [visibility, None]
    try:
        out = vl.shade(pts, nrm, (0, 0, 9), lights, vl.Material(), visibility=vis)
    except ValueError as exc:
        assert "visibility[0]" in str(exc)
        return
    assert np.all(np.isfinite(out)) and np.all(out >= 0)


@FUZZ
@given(m=arrays(np.float64, (3, 3), elements=st.floats(-1e300, 1e300)), scale=extreme)
def test_normal_matrix_any_scale(m, scale):
    with np.errstate(over="ignore", invalid="ignore"):
        scaled = m * scale  # may hold Inf/NaN: then a named error
    n = _check_outcome(lambda: vl.normal_matrix(scaled), "M")
    if n is not None:
        assert np.all(np.isfinite(n)) and np.abs(n).max() <= 2.0


@FUZZ
@given(text=st.text(alphabet="0123456789xX-.e ", max_size=14))
def test_cli_size_text(text):
    try:
        w, h = parse_size(text)
    except ValueError as exc:
        assert "size" in str(exc)
        return
    assert 16 <= w <= 8192 and 16 <= h <= 8192


@pytest.mark.parametrize(
    "size", ["100000x100000", "0x0", "-5x10", "2.5x3", "x", "", "64", "64x48x2", "1e3x10"]
)
def test_cli_bad_sizes_one_line(size, capsys, tmp_path):
    from vislight.apps.cli import main

    assert main(["demo", "--size", size, "-o", str(tmp_path / "d.png")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("vislight demo: error: ") and "size" in err[0]
    assert not (tmp_path / "d.png").exists()


# --- renders in their own process, with a time limit -------------------------------


def _write_meshes(folder: Path) -> dict[str, Path]:
    import pyvista as pv

    s = pv.Sphere(theta_resolution=10, phi_resolution=10)
    cases = {}

    def save(name, mesh):
        path = folder / name
        mesh.save(path)
        cases[name] = path

    a = s.copy()
    a.points[3] = np.nan
    save("nan.vtk", a)
    a = s.copy()
    a.points[3] = np.inf
    save("inf.vtk", a)
    a = s.copy()
    a.points[:] = np.nan
    save("allnan.vtk", a)
    a = s.copy()
    a.points[:] = 1.0
    save("coincident.vtk", a)
    a = s.copy()
    a.points *= 1e30
    save("huge.vtk", a)
    save("lines.vtk", s.extract_all_edges())
    save("triangle.vtk", pv.Triangle())
    (folder / "random.stl").write_bytes(np.random.default_rng(5).bytes(999))
    cases["random.stl"] = folder / "random.stl"
    return cases


RENDER_CASES = [
    ("nan.vtk", "auto", 0), ("nan.vtk", "vtk", 0), ("inf.vtk", "shader", 0),
    ("inf.vtk", "raytrace", 0), ("allnan.vtk", "auto", 2), ("coincident.vtk", "vtk", 2),
    ("huge.vtk", "raytrace", 2), ("huge.vtk", "shader", 0), ("lines.vtk", "auto", 0),
    ("triangle.vtk", "raytrace", 0), ("random.stl", "auto", 2),
]  # fmt: skip


@pytest.fixture(scope="module")
def adversarial(tmp_path_factory):
    return _write_meshes(tmp_path_factory.mktemp("adversarial"))


@pytest.mark.parametrize("name, backend, status", RENDER_CASES)
def test_adversarial_render_in_a_subprocess(adversarial, tmp_path, name, backend, status):
    out = tmp_path / "fig.png"
    cmd = [sys.executable, "-m", "vislight", "render", str(adversarial[name]), "-o", str(out),
           "--size", "48x36", "--samples", "1", "--backend", backend]  # fmt: skip
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    assert res.returncode == status, res.stderr  # a signal would be negative
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert all(line.startswith("vislight render: ") for line in lines), res.stderr
    if status == 0:
        from PIL import Image

        img = np.asarray(Image.open(out).convert("RGB"))
        assert img.std() > 0, "a uniform image with exit status 0"
        assert f"wrote {out}" in res.stdout
    else:
        assert not out.exists() and "wrote" not in res.stdout
