"""Light as a spectrum (vislight.spectral), checked against colour-science directly."""

from __future__ import annotations

import warnings

import colour
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import vislight as vl
from vislight import spectral
from vislight.core.color import ENCODINGS, delta_e, encode, to_uint8, tonemap

CMFS = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
SRGB = colour.RGB_COLOURSPACES["sRGB"]
CHART = colour.SDS_COLOURCHECKERS["ColorChecker N Ohta"]


def colour_xyz(sd, illuminant=None):
    """XYZ straight from colour-science (integration method, its own alignment)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return colour.sd_to_XYZ(sd, CMFS, illuminant, method="Integration") / 100.0


def colour_rgb(xyz):
    """Linear sRGB from colour-science, white-balanced so D65 is (1, 1, 1) (module rule)."""
    to_rgb = lambda x: colour.XYZ_to_RGB(x, SRGB, None, None)  # noqa: E731
    d65 = colour_xyz(colour.SDS_ILLUMINANTS["D65"])
    return to_rgb(xyz) / to_rgb(d65 / d65[1])


def lab(xyz):
    """CIELAB relative to D65 at Y = 1 (the white of a unit-luminance light)."""
    d65 = colour_xyz(colour.SDS_ILLUMINANTS["D65"])
    return colour.XYZ_to_Lab(xyz, colour.XYZ_to_xy(d65))


def de2000(xyz_a, xyz_b):
    return float(colour.delta_E(lab(xyz_a), lab(xyz_b), method="CIE 2000"))


POINTS = np.array([[0.0, 0.0, 0.0], [0.3, -0.2, 0.1], [-0.5, 0.4, -0.2], [1.0, 1.0, 0.0]])
NORMALS = np.array([[0.0, 0.0, 1.0], [0.2, 0.1, 1.0], [-0.3, 0.5, 0.8], [0.0, 0.0, 0.0]])
EYE = (0.5, 0.5, 4.0)


# ----------------------------------------------------------------------------- values
@pytest.mark.parametrize("name", ["A", "D50", "D65", "FL2", "LED-B1", "LED-RGB1"])
def test_illuminant_matches_colour_science(name):
    sd = colour.SDS_ILLUMINANTS[name]
    xyz = colour_xyz(sd)
    xyz = xyz / xyz[1]
    c = vl.illuminant(name)
    assert c.kind == "light" and c.name == name
    np.testing.assert_allclose(c.xyz, xyz, rtol=3e-4, atol=1e-5)
    np.testing.assert_allclose(c.rgb_exact, colour_rgb(xyz), rtol=3e-4, atol=1e-5)


@pytest.mark.parametrize("kelvin", [1500.0, 2700.0, 4000.0, 6500.0, 20000.0])
def test_blackbody_matches_colour_science(kelvin):
    xyz = colour_xyz(colour.sd_blackbody(kelvin, CMFS.shape))
    xyz = 2.5 * xyz / xyz[1]
    c = vl.blackbody(kelvin, intensity=2.5)
    np.testing.assert_allclose(c.xyz, xyz, rtol=1e-9)
    # rtol 2e-5: colour-science extends D65 (the white balance) past 780 nm by its last
    # value, vislight by zero.
    np.testing.assert_allclose(c.rgb_exact, colour_rgb(xyz), rtol=2e-5, atol=1e-12)
    uv = colour.xy_to_UCS_uv(colour.XYZ_to_xy(c.xyz))
    cct, duv = colour.uv_to_CCT(uv, method="Ohno 2013")  # on the Planckian locus
    assert abs(cct - kelvin) < 1e-4 * kelvin and abs(duv) < 1e-5


@pytest.mark.parametrize("patch", list(CHART.keys()))
def test_colorchecker_rgb_matches_colour_science(patch):
    xyz = colour_xyz(CHART[patch], colour.SDS_ILLUMINANTS["D65"])
    c = vl.reflectance("ColorChecker N Ohta", patch)
    assert c.kind == "reflectance"
    np.testing.assert_allclose(c.xyz, xyz, atol=2e-4)
    np.testing.assert_allclose(c.rgb_exact, colour_rgb(xyz), atol=3e-4)
    assert np.all(c.rgb >= 0) and np.all(c.rgb <= 1)


def test_products_match_colour_science_under_each_light():
    m = vl.Material(ambient=0.0, diffuse=1.0, specular=0.0, color=vl.reflectance("dark skin"))
    for name in ("A", "FL2", "LED-B3"):
        light = vl.DistantLight(color=vl.illuminant(name), intensity=0.8)
        # colour-science: XYZ of rho under the illuminant scaled to Y = 1.
        xyz = 0.8 * colour_xyz(CHART["dark skin"], colour.SDS_ILLUMINANTS[name])
        p = vl.spectral_products(light, m)
        np.testing.assert_allclose(p[1], colour_rgb(xyz), atol=3e-4)
        assert np.all(p[[0, 2]] == 0)


def test_d65_is_about_4_6_ciede2000_from_a_6500k_blackbody():
    # Straight from colour-science, both lights at unit luminance, D65 white.
    a = colour_xyz(colour.SDS_ILLUMINANTS["D65"])
    b = colour_xyz(colour.sd_blackbody(6500, CMFS.shape))
    direct = de2000(a / a[1], b / b[1])
    assert 4.5 < direct < 4.75
    # vislight's colours give the same number.
    ours = de2000(vl.illuminant("D65").xyz, vl.blackbody(6500).xyz)
    assert ours == pytest.approx(direct, abs=0.02)
    # ... while D65 is close to its own correlated colour temperature on the D series.
    assert de2000(vl.illuminant("D65").xyz, vl.blackbody(6504).xyz) > 4.0


# ------------------------------------------------------------------------ normalisation
def test_normalisation_unit_luminance_times_intensity():
    assert vl.illuminant("D65").rgb.tolist() == pytest.approx([1, 1, 1], abs=1e-12)
    for c, y in ((vl.blackbody(3000), 1.0), (vl.illuminant("FL2", intensity=3), 3.0),
                 (vl.spectrum(colour.SDS_ILLUMINANTS["E"], intensity=0.25), 0.25)):  # fmt: skip
        assert c.luminance == pytest.approx(y, rel=1e-12)
        assert float(spectral.luminance(c.rgb_exact)) == pytest.approx(y, rel=1e-12)
    white = vl.reflectance(([300, 900], [1.0, 1.0]))
    np.testing.assert_allclose(white.rgb, [1, 1, 1], atol=1e-12)
    assert vl.blackbody(3000).scaled(2).luminance == pytest.approx(2.0)


def test_gamut_policy_desaturate_keeps_luminance_and_hue():
    c = vl.blackbody(1500)
    exact = c.rgb_exact
    assert exact[2] < -0.05 and not c.in_gamut  # 1500 K: negative linear-sRGB blue
    assert c.rgb.min() == 0.0
    y = float(spectral.luminance(exact))
    assert float(spectral.luminance(c.rgb)) == pytest.approx(y, rel=1e-12)
    # Moved towards grey of the same luminance: same direction from the white point.
    d0, d1 = exact - y, c.rgb - y
    assert np.linalg.norm(np.cross(d0, d1)) < 1e-12 * np.linalg.norm(d0) ** 2 + 1e-15
    assert 0 < d1 @ d0 < d0 @ d0
    clipped = vl.blackbody(1500, gamut="clip")
    np.testing.assert_allclose(clipped.rgb, np.maximum(exact, 0), atol=1e-12)
    assert float(spectral.luminance(clipped.rgb)) > y  # clipping adds luminance
    assert vl.blackbody(2700).in_gamut
    cyan = vl.reflectance("cyan")  # ColorChecker cyan: negative red in sRGB
    assert cyan.rgb_exact[0] < 0 and cyan.rgb[0] == 0.0
    assert float(spectral.luminance(cyan.rgb)) == pytest.approx(cyan.luminance, rel=1e-9)


def test_to_gamut_cases():
    np.testing.assert_array_equal(spectral.to_gamut([-1.0, -1.0, -1.0]), [0, 0, 0])
    np.testing.assert_allclose(spectral.to_gamut([0.2, 0.5, 0.1]), [0.2, 0.5, 0.1])
    up = spectral.to_gamut([[1.5, 0.5, 0.2]], upper=1.0)
    assert up.max() == pytest.approx(1.0) and up.min() >= 0
    assert float(spectral.luminance(up[0])) == pytest.approx(
        float(spectral.luminance([1.5, 0.5, 0.2]))
    )
    np.testing.assert_array_equal(spectral.to_gamut([3.0, 3.0, 3.0], upper=1.0), [1, 1, 1])
    np.testing.assert_array_equal(spectral.to_gamut([1.0, -2.0, 0.0], None), [1, -2, 0])
    with pytest.raises(ValueError, match="gamut must be one of"):
        spectral.to_gamut([1, 1, 1], "squash")


# ------------------------------------------------------------- lights and materials keep it
def test_lights_and_materials_remember_spectra():
    bb = vl.blackbody(2700)
    light = vl.SpotLight((0, 0, 5), (0, 0, -1), color=bb, ambient=vl.illuminant("D65").scaled(0.1))
    assert light.spectra["diffuse"] is bb and light.spectra["specular"] is bb
    assert light.spectra["ambient"].name.endswith("D65")
    np.testing.assert_array_equal(light.diffuse, bb.rgb)
    assert light == vl.SpotLight((0, 0, 5), (0, 0, -1), color=tuple(bb.rgb),
                                 ambient=tuple(light.ambient))  # fmt: skip
    moved = light.replace(position=(1, 0, 5))
    assert moved.spectra["diffuse"] is bb and moved.spectra["ambient"] is not None
    recoloured = light.replace(color=vl.illuminant("A"))
    assert recoloured.spectra["diffuse"].name == "A"
    np.testing.assert_array_equal(recoloured.diffuse, vl.illuminant("A").rgb)
    amb = vl.AmbientLight(vl.illuminant("FL2").scaled(0.2))
    assert amb.spectra["ambient"] is not None and amb.replace(intensity=2).spectra["ambient"]
    assert vl.PointLight().spectra == {"ambient": None, "diffuse": None, "specular": None}

    rho = vl.reflectance("orange")
    m = vl.Material(ambient=0.1, diffuse=0.7, specular=0.3, color=rho)
    np.testing.assert_allclose(m.spectra["diffuse"].values, 0.7 * rho.values)
    np.testing.assert_allclose(m.diffuse, 0.7 * rho.rgb)
    assert m.spectra["specular"] is None
    assert m.replace(shininess=5).spectra["diffuse"] == m.spectra["diffuse"]
    assert m.replace(opacity=1.0) == m and light.replace(intensity=1.0) == light  # bit-exact rows
    np.testing.assert_array_equal(rho.scaled(0.7).rgb, 0.7 * rho.rgb)
    assert m == vl.Material(ambient=tuple(m.ambient), diffuse=tuple(m.diffuse))
    with pytest.raises(ValueError, match="light spectrum"):
        vl.Material(color=vl.spectrum(colour.SDS_ILLUMINANTS["D65"], intensity=0.5))


# -------------------------------------------------------------------------- identities
def test_equal_energy_light_on_grey_same_in_rgb_and_spectral():
    grey = vl.reflectance(([360, 830], [0.4, 0.4]), name="grey")
    np.testing.assert_allclose(grey.rgb, [0.4] * 3, atol=1e-12)
    mat = vl.Material(ambient=0.2, diffuse=0.8, specular=0.5, shininess=20, color=grey)
    e = vl.illuminant("E")
    lights = [
        vl.AmbientLight(e.scaled(0.3)),
        vl.PointLight((1, 2, 3), color=e, ambient=e.scaled(0.1)),
    ]
    rgb = vl.shade(POINTS, NORMALS, EYE, lights, mat)
    for result in (
        vl.shade_exact(POINTS, NORMALS, EYE, lights, mat),
        vl.shade(POINTS, NORMALS, EYE, *vl.exact_lights(lights, mat)),
        vl.shade_spectral(POINTS, NORMALS, EYE, lights, mat, bands=5),
        vl.shade_spectral(POINTS, NORMALS, EYE, lights, mat, bands=471),
    ):
        np.testing.assert_allclose(result, rgb, rtol=1e-9, atol=1e-12)


def test_rgb_model_is_exact_under_d65_and_not_under_others():
    d65, a = vl.illuminant("D65"), vl.illuminant("A")
    for patch in ("dark skin", "foliage", "magenta", "yellow"):
        m = vl.Material(color=vl.reflectance(patch), specular=0.0)
        p = vl.spectral_products(vl.PointLight(color=d65), m)
        np.testing.assert_allclose(p, m.matrix * vl.PointLight(color=d65).matrix, atol=1e-12)
        pa = vl.spectral_products(vl.PointLight(color=a), m)
        assert np.abs(pa[1] - m.diffuse * a.rgb).max() > 1e-3


def test_shade_exact_equals_full_spectral_and_renderer_inputs():
    fl2, bb = vl.illuminant("FL2"), vl.blackbody(3200)
    lights = [
        vl.AmbientLight(vl.illuminant("LED-B2").scaled(0.1)),
        vl.PointLight((1, 2, 3), color=fl2, attenuation=(0.5, 0.1, 0.05)),
        vl.SpotLight((0, 0, 4), (0, 0, -1), cutoff=40, exponent=3, color=bb,
                     ambient=bb.scaled(0.05)),
        vl.DistantLight((-1, -1, -2), color=(0.9, 0.6, 0.3)),  # RGB only
    ]  # fmt: skip
    mat = vl.Material(ambient=0.2, diffuse=0.7, specular=(0.6, 0.5, 0.4), shininess=12,
                      color=vl.reflectance("bluish green"))  # fmt: skip
    kw = dict(model="blinn-phong", two_sided=True)
    exact = vl.shade_exact(POINTS, NORMALS, EYE, lights, mat, upsample=True, **kw)
    full = vl.shade_spectral(POINTS, NORMALS, EYE, lights, mat, bands=471, **kw)
    np.testing.assert_allclose(full, exact, rtol=1e-9, atol=1e-12)
    # The renderers' input (gamut-mapped products as lights) gives shade_exact(gamut=...).
    mapped = vl.shade_exact(POINTS, NORMALS, EYE, lights, mat, gamut="desaturate", **kw)
    via_lights = vl.shade(POINTS, NORMALS, EYE, *vl.exact_lights(lights, mat), **kw)
    np.testing.assert_allclose(via_lights, mapped, rtol=1e-12, atol=1e-14)
    # Zero normal (last point): only ambient terms, same in every mode.
    ambient_only = vl.shade_exact(POINTS[3:], NORMALS[3:], EYE, lights, mat)
    assert np.all(np.isfinite(ambient_only)) and ambient_only.max() > 0
    # Fewer bands: an approximation that improves with N.
    err = [np.abs(vl.shade_spectral(POINTS, NORMALS, EYE, lights, mat, bands=n, **kw)
                  - exact).max() for n in (3, 47)]  # fmt: skip
    assert err[1] < err[0]
    # Visibility passes through (ray tracer shadows).
    vis = [None, np.zeros(4), None, np.ones(4)]
    shadowed = vl.shade_exact(POINTS, NORMALS, EYE, lights, mat, visibility=vis)
    assert np.all(shadowed <= vl.shade_exact(POINTS, NORMALS, EYE, lights, mat) + 1e-15)


def test_metameric_pair():
    """Two reflectances equal under D65 and different under A (a metameric black)."""
    t = spectral.spectra._tables()
    rho1 = vl.reflectance("neutral 5 (.70 D)").values
    c = (t.cmf * t.d65[:, None]).T  # (3, K): rho -> XYZ under D65
    f = np.sin(2 * np.pi * (t.wavelengths - 360) / 90.0)
    black = f - c.T @ np.linalg.solve(c @ c.T, c @ f)  # in the null space of c
    black *= 0.9 * min(rho1.min(), 1 - rho1.max()) / np.abs(black).max()
    one = vl.reflectance((t.wavelengths, rho1), name="one")
    two = vl.reflectance((t.wavelengths, rho1 + black), name="two")
    assert np.abs(one.values - two.values).max() > 0.05
    np.testing.assert_allclose(one.rgb, two.rgb, atol=1e-12)  # same colour under D65
    m1, m2 = (vl.Material(ambient=0, diffuse=1.0, specular=0, color=x) for x in (one, two))
    light_a = vl.DistantLight(color=vl.illuminant("A"), intensity=0.5)
    p1, p2 = (vl.spectral_products(light_a, m)[1] for m in (m1, m2))
    assert float(delta_e(p1, p2)) > 1.0  # different under A
    # The RGB model cannot tell them apart under any light.
    np.testing.assert_allclose(m1.diffuse * light_a.matrix[1], m2.diffuse * light_a.matrix[1],
                               atol=1e-12)  # fmt: skip


# -------------------------------------------------------------------------- inputs
def test_spectrum_inputs_agree():
    sd = colour.SDS_LIGHT_SOURCES["3-LED-1 (457/540/605)"]
    a = vl.spectrum(sd)
    b = vl.spectrum((sd.wavelengths, sd.values), name="led")
    np.testing.assert_allclose(a.rgb, b.rgb, atol=1e-12)
    assert b.name == "led" and a.name == sd.name
    few = vl.spectrum(([500.0, 600.0], [1.0, 1.0]))  # two samples: linear interpolation
    assert few.values[(few.wavelengths < 500) | (few.wavelengths > 600)].max() == 0
    s = a.spectrum
    assert isinstance(s, colour.SpectralDistribution)
    np.testing.assert_array_equal(s.values, a.values)
    with pytest.raises(AttributeError):
        a.name = "other"
    assert hash(a) == hash(vl.spectrum(sd)) and a == vl.spectrum(sd)
    np.testing.assert_array_equal(np.asarray(a), a.rgb)
    assert tuple(a) == tuple(float(x) for x in a.rgb) and len(a) == 3 and a[1] == a.rgb[1]


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (lambda: vl.blackbody(0), ValueError, "kelvin must be > 0"),
        (lambda: vl.blackbody(-300), ValueError, "kelvin must be > 0"),
        (lambda: vl.blackbody(float("nan")), ValueError, "finite"),
        (lambda: vl.blackbody("warm"), TypeError, "kelvin"),
        (lambda: vl.blackbody(5), ValueError, "no visible emission"),
        (lambda: vl.spectrum(([400, 500, 600], [1, np.nan, 1])), ValueError, "finite"),
        (lambda: vl.spectrum(([np.nan, 500], [1, 1])), ValueError, "finite"),
        (lambda: vl.spectrum(([], [])), ValueError, "empty"),
        (lambda: vl.spectrum(([500], [1])), ValueError, "empty"),
        (lambda: vl.spectrum(([500, 500], [1, 1])), ValueError, "empty"),
        (lambda: vl.spectrum(([600, 500], [1, 1])), ValueError, "empty"),
        (lambda: vl.spectrum(([-100, 500], [1, 1])), ValueError, "> 0 nm"),
        (lambda: vl.spectrum(([400, 600, 500], [1, 1, 1])), ValueError, "increasing"),
        (lambda: vl.spectrum(([900, 1000], [1, 1])), ValueError, "visible range"),
        (lambda: vl.spectrum(([400, 500], [1, -1])), ValueError, ">= 0"),
        (lambda: vl.spectrum(([400, 500], [0, 0])), ValueError, "no visible emission"),
        (lambda: vl.spectrum(([400, 500], [1])), ValueError, "same length"),
        (lambda: vl.spectrum("D65"), TypeError, "SpectralDistribution"),
        (lambda: vl.spectrum(([400, 500], [1, 1]), kind="glow"), ValueError, "kind"),
        (lambda: vl.reflectance(([400, 500], [0.5, 1.5])), ValueError, r"\[0, 1\]"),
        (lambda: vl.illuminant("D66"), ValueError, "D65"),
        (lambda: vl.illuminant(65), TypeError, "string"),
        (lambda: vl.reflectance("lime"), ValueError, "dark skin"),
        (lambda: vl.reflectance("Kodak", "red"), ValueError, "ColorChecker N Ohta"),
        (lambda: vl.blackbody(2700, gamut="squash"), ValueError, "gamut"),
        (lambda: vl.blackbody(2700).scaled(-1), ValueError, ">= 0"),
        (lambda: vl.reflectance("red").scaled(2), ValueError, "k <= 1"),
        (lambda: vl.Material(color=vl.blackbody(2700)), ValueError, r"\[0, 1\]"),
        (lambda: vl.spectral_products("light", vl.Material()), TypeError, "Light"),
        (lambda: vl.spectral_bands(vl.PointLight(), vl.Material(), 0), ValueError, "bands"),
        (lambda: vl.spectral_bands(vl.PointLight(), vl.Material(), 472), ValueError, "bands"),
        (lambda: vl.exact_lights(vl.PointLight(), vl.Material(), gamut=None), ValueError, "gamut"),
        (lambda: vl.shade_exact(POINTS, NORMALS, EYE, vl.PointLight(), vl.Material(),
                                colors=np.ones((4, 3))), TypeError, "colors"),
    ],
)  # fmt: skip
def test_bad_input(call, error, match):
    with pytest.raises(error, match=match):
        call()


def test_illuminant_names_and_case():
    names = spectral.illuminant_names()
    for required in ("A", "D50", "D65", "FL2", "LED-B1", "LED-RGB1", "LED-V2"):
        assert required in names
    assert vl.illuminant("d65") == vl.illuminant("D65")
    assert len(spectral.reflectance_names()) == 24


# -------------------------------------------------------------------------- output
def test_tonemap_and_encode():
    x = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [4.0, 2.0, 0.5], [100.0, 100.0, 100.0]])
    r = tonemap(x, "reinhard")
    np.testing.assert_allclose(r[1], [0.5] * 3)
    assert r[0].tolist() == [0, 0, 0] and r[3].max() < 1
    np.testing.assert_allclose(r[2] / r[2][0], x[2] / x[2][0])  # hue kept
    np.testing.assert_allclose(tonemap([[2.0, 2.0, 2.0]], "reinhard", white=2.0), [[1, 1, 1]])
    a = tonemap(x, "aces")
    ramp = tonemap(np.linspace(0, 10, 50)[:, None] * [1, 1, 1], "aces")[:, 0]
    assert np.all(np.diff(ramp) >= 0) and np.all(np.diff(ramp[:10]) > 0)
    assert a.max() <= 1 and a[0].tolist() == [0, 0, 0]
    np.testing.assert_allclose(tonemap(x, None, exposure=0.5), 0.5 * x)
    assert ENCODINGS == ("linear", "srgb")
    enc = encode(x, "srgb", tonemap="reinhard")
    np.testing.assert_allclose(enc, colour.cctf_encoding(np.clip(r, 0, 1), function="sRGB"))
    np.testing.assert_array_equal(encode(x), np.clip(x, 0, 1))  # no tone mapping by default
    assert to_uint8(x, tonemap="aces")[1].tolist() == to_uint8(a)[1].tolist()
    with pytest.raises(ValueError, match="tonemap method"):
        tonemap(x, "filmic")


# -------------------------------------------------------------------------- properties
channel = st.floats(-2.0, 5.0, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(st.tuples(channel, channel, channel))
def test_desaturate_keeps_luminance_and_direction(c):
    c = np.array(c)
    y = float(spectral.luminance(c))
    out = spectral.to_gamut(c)
    assert out.min() >= 0
    if y <= 0:
        assert out.tolist() == [0, 0, 0]
        return
    assert float(spectral.luminance(out)) == pytest.approx(y, rel=1e-9, abs=1e-12)
    d0, d1 = c - y, out - y
    assert np.linalg.norm(np.cross(d0, d1)) <= 1e-9 * (1 + np.linalg.norm(d0) ** 2)
    if c.min() >= 0:
        np.testing.assert_allclose(out, c, atol=1e-12)  # in gamut: unchanged
    bounded = spectral.to_gamut(c, upper=1.0)
    assert bounded.min() >= 0 and bounded.max() <= 1


def test_bands_share_lights_and_check_counts():
    lights = [vl.PointLight(color=vl.illuminant("FL2")), vl.DistantLight(color=(0.5, 0.2, 0.9))]
    a = vl.spectral_bands(lights, vl.Material(color=vl.reflectance("red")), 8)
    b = vl.spectral_bands(lights, vl.Material(color=vl.reflectance("blue")), 8)
    assert all(la == lb for (la, _), (lb, _) in zip(a.scenes, b.scenes, strict=True))
    assert a.scenes[3][1] != b.scenes[3][1]
    np.testing.assert_allclose(a.weights.sum(0), spectral.spectra._tables().cmf.sum(0))
    assert a.edges[0, 0] == 360 and a.edges[-1, 1] == 830
    with pytest.raises(ValueError, match="8 entries"):
        a.to_rgb([np.zeros(3)] * 7)


def test_pickle_copy_and_read_only_spectra():
    import copy
    import pickle

    light = vl.SpotLight((0, 0, 3), (0, 0, -1), color=vl.blackbody(3000))
    mat = vl.Material(color=vl.reflectance("orange"))
    for obj in (light, mat, vl.blackbody(3000), vl.PointLight(), vl.Material()):
        for clone in (pickle.loads(pickle.dumps(obj)), copy.deepcopy(obj), copy.copy(obj)):
            assert clone == obj
            if hasattr(obj, "spectra"):
                assert dict(clone.spectra) == dict(obj.spectra)
    np.testing.assert_array_equal(
        vl.spectral_products(pickle.loads(pickle.dumps(light)), mat),
        vl.spectral_products(light, mat),
    )
    with pytest.raises(TypeError, match="read-only"):
        light.spectra["diffuse"] = None
    with pytest.raises(TypeError, match="read-only"):
        mat.spectra.update(diffuse=None)


# -------------------------------------------------------------------------- ray tracer
def _two_meshes(material):
    import pyvista as pv

    pl = pv.Plotter(off_screen=True, window_size=(16, 12))
    vl.set_material(pl.add_mesh(pv.Sphere(radius=0.5, theta_resolution=12)), material)
    vl.set_material(pl.add_mesh(pv.Plane(center=(0, 0, -0.5), i_size=3, j_size=3)), material)
    pl.background_color = (0.2, 0.3, 0.4)
    return pl


def test_raytrace_spectral_full_grid_equals_exact_products():
    """Through shadows and reflections (scalar k_r): 471 bands == exact-product lights."""
    m = vl.Material(ambient=0.1, diffuse=0.7, specular=0.3, shininess=20, reflectivity=0.3,
                    color=vl.reflectance("bluish green"))  # fmt: skip
    fl2 = vl.illuminant("FL2")
    lights = [vl.AmbientLight(fl2.scaled(0.1)), vl.PointLight((1, 1, 3), color=fl2)]
    assert all(vl.spectral_products(li, m).min() >= 0 for li in lights)  # in gamut
    spectral_img = vl.raytrace_spectral(_two_meshes(m), lights, bands=471, max_depth=2, threads=1)
    exact, white = vl.exact_lights(lights, m)
    exact_img = vl.raytrace(_two_meshes(white), exact, max_depth=2)
    assert spectral_img.stats["bands"] == 471 and spectral_img.stats["rays"]["reflection"] > 0
    np.testing.assert_allclose(spectral_img.linear, exact_img.linear, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(spectral_img.linear[0, 0], [0.2, 0.3, 0.4], atol=2e-3)  # bg
    assert np.allclose(vl.raytrace(_two_meshes(m), lights, max_depth=2).linear, exact_img.linear)
    rgb_img = vl.raytrace(_two_meshes(m), lights, max_depth=2, spectral=False)
    assert float(delta_e(rgb_img.linear, exact_img.linear).max()) > 1.0  # RGB is off


def test_raytrace_spectral_rejects_scalar_colours():
    import pyvista as pv

    pl = pv.Plotter(off_screen=True, window_size=(16, 12))
    mesh = pv.Sphere()
    mesh["s"] = mesh.points[:, 2]
    pl.add_mesh(mesh, scalars="s")
    with pytest.raises(TypeError, match="coloured by scalars"):
        vl.raytrace_spectral(pl, [vl.PointLight()], bands=2)
