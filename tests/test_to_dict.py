"""Lights, materials, Lighting and spectral colours round-trip through plain dicts."""

from __future__ import annotations

import json
import tomllib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import vislight as vl
from vislight.apps.scenefile import dumps_toml

finite = st.floats(-50, 50, allow_nan=False, allow_infinity=False)
positive = st.floats(0, 5, allow_nan=False, allow_infinity=False)
unit = st.floats(0, 1, allow_nan=False, allow_infinity=False)
vec = st.tuples(finite, finite, finite)
rgb = st.tuples(positive, positive, positive)
direction = vec.filter(lambda v: np.linalg.norm(v) > 1e-3)


def _spectral_colours():
    return st.one_of(
        st.builds(
            lambda t, y: vl.blackbody(t, intensity=y), st.floats(1000, 12000), st.floats(0.01, 3)
        ),  # fmt: skip
        st.builds(
            lambda n, y: vl.illuminant(n, intensity=y),
            st.sampled_from(["A", "D65", "FL2", "LED-B1"]),
            st.floats(0.01, 3),
        ),  # fmt: skip
        st.builds(
            lambda v: vl.spectrum(([400, 480, 560, 640, 720], v)),
            st.lists(st.floats(0.1, 2), min_size=5, max_size=5),
        ),  # fmt: skip
    )


reflectances = st.one_of(
    st.builds(
        vl.reflectance, st.sampled_from(["dark skin", "foliage", "cyan", "white 9.5 (.05 D)"])
    ),
    st.builds(
        lambda v: vl.reflectance(([400, 500, 600, 700], v)),
        st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4),
    ),  # fmt: skip
)
colour = st.one_of(rgb, _spectral_colours())

lights = st.one_of(
    st.builds(lambda c, i: vl.AmbientLight(c, intensity=i), colour, positive),
    st.builds(
        lambda p, c, i, a, s: vl.PointLight(p, color=c, intensity=i, attenuation=a, shadows=s),
        vec,
        colour,
        positive,
        st.tuples(st.floats(0.1, 2), positive, positive),
        st.booleans(),
    ),  # fmt: skip
    st.builds(
        lambda p, d, cut, e, c, amb: vl.SpotLight(
            p, d, cutoff=cut, exponent=e, color=c, ambient=amb
        ),
        vec,
        direction,
        st.floats(1, 90),
        positive,
        colour,
        rgb,
    ),  # fmt: skip
    st.builds(
        lambda d, dif, spec: vl.DistantLight(d, diffuse=dif, specular=spec),
        direction,
        colour,
        colour,
    ),  # fmt: skip
)

materials = st.one_of(
    st.builds(
        lambda a, d, s, n, kr, o: vl.Material(
            a, d, s, n, reflectivity=kr, transmission=0, opacity=o
        ),
        unit,
        unit,
        unit,
        st.floats(0, 200),
        unit,
        unit,
    ),  # fmt: skip
    st.builds(
        lambda c, a, d: vl.Material(a, d, color=c),
        st.one_of(rgb.map(lambda v: tuple(min(x, 1.0) for x in v)), reflectances),
        unit,
        unit,
    ),  # fmt: skip
    st.builds(vl.Material.preset, st.sampled_from(sorted(vl.PRESETS))),
    st.builds(lambda t, ior: vl.Material(transmission=t, ior=ior), unit, st.floats(1, 2.5)),
)


def _same_spectra(a, b):
    return all((x is None and y is None) or x == y for x, y in
               zip(a.spectra.values(), b.spectra.values(), strict=True))  # fmt: skip


def _through_toml(d):
    return tomllib.loads(dumps_toml({"x": d}))["x"]


@settings(max_examples=60, deadline=None)
@given(lights)
def test_light_round_trip(light):
    d = light.to_dict()
    assert json.loads(json.dumps(d)) == d  # plain data
    for again in (vl.Light.from_dict(d), vl.Light.from_dict(_through_toml(d))):
        assert type(again) is type(light) and again == light
        assert _same_spectra(again, light)
        assert np.array_equal(again.matrix, light.matrix)


@settings(max_examples=60, deadline=None)
@given(materials)
def test_material_round_trip(material):
    d = material.to_dict()
    assert json.loads(json.dumps(d)) == d
    for again in (vl.Material.from_dict(d), vl.Material.from_dict(_through_toml(d))):
        assert again == material and again.name == material.name
        assert again.ambient_coefficient == material.ambient_coefficient
        assert again.diffuse_coefficient == material.diffuse_coefficient
        assert _same_spectra(again, material)


@settings(max_examples=25, deadline=None)
@given(st.lists(lights, max_size=4), st.sampled_from(vl.MODELS),
       st.sampled_from(vl.INTERPOLATIONS), st.booleans(), st.floats(0.5, 8))  # fmt: skip
def test_lighting_round_trip(ls, model, interpolation, two_sided, k):
    lighting = vl.Lighting(ls, model=model, interpolation=interpolation, two_sided=two_sided,
                           blinn_scale=k)  # fmt: skip
    again = vl.Lighting.from_dict(_through_toml(lighting.to_dict()))
    assert again.lights == lighting.lights
    assert (again.model, again.interpolation, again.two_sided, again.blinn_scale) == (
        model, interpolation, two_sided, k)  # fmt: skip


@settings(max_examples=40, deadline=None)
@given(st.one_of(_spectral_colours(), reflectances,
                 reflectances.map(lambda r: r.scaled(0.37))))  # fmt: skip
def test_spectral_colour_round_trip(c):
    d = c.to_dict()
    again = vl.SpectralColor.from_dict(_through_toml(d))
    assert again == c and np.array_equal(again.rgb, c.rgb) and again.kind == c.kind


def test_named_spectra_are_written_by_name():
    assert vl.illuminant("A", intensity=0.5).to_dict() == {"illuminant": "A", "intensity": 0.5}
    assert vl.blackbody(2700).to_dict() == {"blackbody": 2700.0, "intensity": 1.0}
    d = vl.reflectance("dark skin").scaled(0.5).to_dict()
    assert d == {"reflectance": "dark skin", "chart": "ColorChecker N Ohta", "scale": 0.5}
    assert "samples" in vl.spectrum(([400, 700], [1, 2])).to_dict()


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: vl.Light.from_dict({"kind": "lamp"}), "Light.kind"),
        (lambda: vl.Light.from_dict({"kind": "point", "positon": [0, 0, 1]}), "positon"),
        (lambda: vl.Material.from_dict({"shine": 3}), "Material.shine"),
        (lambda: vl.Material.from_dict({"preset": "unobtainium"}), "unobtainium"),
        (lambda: vl.Lighting.from_dict({"lights": 3}), "Lighting.lights"),
        (
            lambda: vl.SpectralColor.from_dict({"illuminant": "A", "blackbody": 3000}),
            "exactly one",
        ),
        (lambda: vl.PointLight.from_dict({"kind": "ambient"}), "not a PointLight"),
    ],
)
def test_bad_dicts_name_the_key(call, message):
    with pytest.raises((ValueError, TypeError), match=message):
        call()
