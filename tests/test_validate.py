"""Bad input named, extreme valid input accepted (issue 17; vislight.core.validate)."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.core.geometry import as_direction, unit_rows
from vislight.core.validate import as_finite, as_size

P, N, EYE = [[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]], (0.0, 0.0, 5.0)


def _shade(**kw):
    args = dict(points=P, normals=N, eye=EYE, lights=vl.PointLight((0, 0, 5)),
                material=vl.Material())  # fmt: skip
    args.update(kw)
    return vl.shade(args.pop("points"), args.pop("normals"), args.pop("eye"),
                    args.pop("lights"), args.pop("material"), **args)  # fmt: skip


@pytest.mark.parametrize("name", [5, None, 1.5, ["gold"]])
def test_preset_needs_a_string(name):
    with pytest.raises(TypeError, match=r"Material.preset: name must be a string.*gold"):
        vl.Material.preset(name)


def test_preset_unknown_name():
    with pytest.raises(ValueError, match="unknown name 'unobtainium'"):
        vl.Material.preset("unobtainium")


@pytest.mark.parametrize(
    "size, err, match",
    [((-5, 10), ValueError, "width must be >= 1 pixel, got -5"),
     ((0, 0), ValueError, "width must be >= 1"), ((10, 0), ValueError, "height must be >= 1"),
     ((2.5, 3), TypeError, "two integers"), ((True, 3), TypeError, "two integers"),
     ("64x48", TypeError, "two integers"), ((1, 2, 3), ValueError, r"\(width, height\)"),
     (None, TypeError, "two integers")],
)  # fmt: skip
def test_size_is_checked(size, err, match):
    with pytest.raises(err, match=match):
        as_size(size)


@pytest.mark.parametrize("size", [(-5, 10), (0, 0), (2.5, 3)])
def test_raytrace_size_refused_before_work(size):
    pl = pv.Plotter(off_screen=True, window_size=(16, 12))
    pl.add_mesh(pv.Sphere(theta_resolution=6, phi_resolution=6))
    with pytest.raises((ValueError, TypeError), match="size"):
        vl.raytrace(pl, vl.PointLight((0, 0, 5)), size=size)
    pl.close()


def test_raytrace_numpy_int_size_accepted():
    pl = pv.Plotter(off_screen=True, window_size=(16, 12))
    pl.add_mesh(pv.Sphere(theta_resolution=6, phi_resolution=6))
    res = vl.raytrace(pl, vl.PointLight((0, 0, 5)), size=(np.int64(8), 6), max_depth=0)
    assert res.image.shape == (6, 8, 3)
    pl.close()


def test_closed_plotter_is_refused_by_every_entry():
    pl = pv.Plotter(off_screen=True, window_size=(16, 12))
    pl.add_mesh(pv.Sphere())
    pl.close()
    lighting = vl.Lighting([vl.PointLight((0, 0, 5))])
    for backend in ("vtk", "shader"):
        with pytest.raises(ValueError, match="plotter is closed"):
            lighting.apply(pl, backend=backend)
    with pytest.raises(ValueError, match="plotter is closed"):
        vl.raytrace(pl, lighting)
    with pytest.raises(ValueError, match="plotter is closed"):
        vl.render(pl, lighting, backend="auto")


def test_visibility_is_a_shadow_factor():
    with pytest.raises(TypeError, match="visibility must be a sequence"):
        _shade(visibility=-1)
    with pytest.raises(ValueError, match=r"visibility\[0\] must be in \[0, 1\].*-1.0"):
        _shade(visibility=[np.array([-1.0])])
    with pytest.raises(ValueError, match=r"visibility\[0\] must be in \[0, 1\].*2.0"):
        _shade(visibility=[np.array([2.0])])
    half = _shade(visibility=[np.array([0.5])])
    assert np.all(half >= 0) and np.all(half < _shade())


@pytest.mark.parametrize("value", ["yes", 1, None, "False"])
def test_two_sided_must_be_a_bool(value):
    with pytest.raises(TypeError, match="two_sided must be True or False"):
        _shade(two_sided=value)


@pytest.mark.parametrize("field", ["points", "normals", "eye"])
def test_complex_values_are_refused(field):
    value = {"points": np.array([[0, 0, 1j]]), "normals": [[0, 0, 1 + 1j]],
             "eye": np.array([0, 0, 5 + 0j])}[field]  # fmt: skip
    with pytest.raises(TypeError, match=f"{field} must be real"):
        _shade(**{field: value})


def test_complex_colour_and_light_refused():
    with pytest.raises(TypeError, match="must be real"):
        vl.PointLight((0, 0, 1j))
    with pytest.raises(TypeError, match="must be real"):
        vl.Material(color=np.array([0.1, 0.2, 0.3 + 0j]))


def test_ragged_and_object_arrays_named():
    with pytest.raises(ValueError, match="points must be a regular numeric array"):
        as_finite([[0, 0], [1]], "points")
    with pytest.raises(TypeError, match="points must be numeric"):
        as_finite([["a", "b", "c"]], "points")


@pytest.mark.parametrize("scale", [1e-10, 1.0, 1e78, 1e155, 1e200, 1e300])
def test_normal_length_does_not_change_the_colour(scale):
    base = _shade()
    got = _shade(normals=[[0.0, 0.0, scale]])
    np.testing.assert_allclose(got, base, rtol=1e-12)


def test_zero_normal_rule_kept():
    """docs/model.md, "Hard cases": a normal shorter than 1e-12 is the zero normal."""
    m = vl.Material(ambient=0.2, diffuse=0.7, specular=0.0)
    lights = [vl.AmbientLight(0.5), vl.PointLight((0, 0, 5))]
    got = _shade(normals=[[0.0, 0.0, 1e-13]], lights=lights, material=m)
    np.testing.assert_allclose(got, 0.2 * 0.5, rtol=1e-12)


def test_three_lights_of_1e308_saturate_finite():
    lights = [vl.PointLight((0, 0, 5), intensity=1e308) for _ in range(3)]
    out = _shade(lights=lights)
    assert np.all(np.isfinite(out))
    assert np.all(out == np.finfo(np.float64).max)
    t = vl.shade_terms(P, N, EYE, lights, vl.Material())
    assert np.all(np.isfinite(t.total()))


def test_light_value_overflow_named():
    with pytest.raises(ValueError, match=r"PointLight.intensity x colour must be finite"):
        vl.PointLight((0, 0, 1), color=(2.0, 2.0, 2.0), intensity=1e308)
    vl.PointLight((0, 0, 1), color=(1.0, 1.0, 1.0), intensity=1e308)  # finite: accepted


@pytest.mark.parametrize("direction", [(1e300, 1e300, 0), (1e-300, 0, 0), (-1e308, 0, 1e308)])
def test_extreme_directions_accepted(direction):
    d = np.asarray(direction, dtype=float)
    light = vl.DistantLight(direction)
    expect = d / np.abs(d).max()
    np.testing.assert_allclose(light.direction, expect / np.linalg.norm(expect))
    assert as_direction(direction, "d") == pytest.approx(light.direction)


def test_zero_direction_still_refused():
    with pytest.raises(ValueError, match="non-zero direction"):
        vl.DistantLight((0, 0, 0))


def test_unit_rows_matches_plain_normalisation():
    rng = np.random.default_rng(3)
    v = rng.normal(size=(50, 3))
    np.testing.assert_allclose(unit_rows(v), v / np.linalg.norm(v, axis=1, keepdims=True))
