"""The reference model against values worked out by hand, rule by rule (docs/model.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import vislight as vl
from vislight.kernel import specification

UP = [[0.0, 0.0, 1.0]]
ORIGIN = [[0.0, 0.0, 0.0]]
MAT = vl.Material(ambient=0.1, diffuse=0.6, specular=0.5, shininess=10.0)


def test_diffuse_lambert_cosine():
    # Light at 45 degrees, distance sqrt(2): n.l = cos 45.
    light = vl.PointLight((1.0, 0.0, 1.0))
    out = vl.shade(ORIGIN, UP, (0, 0, 10), light, vl.Material(0.0, 0.6, 0.0))
    assert out == pytest.approx(np.full((1, 3), 0.6 * math.cos(math.pi / 4)))


def test_phong_specular_by_hand():
    # l = (1,0,1)/sqrt2, r = 2(n.l)n - l = (-1,0,1)/sqrt2; eye along (-1,0,1): r.v = 1.
    light = vl.PointLight((1.0, 0.0, 1.0))
    eye = (-3.0, 0.0, 3.0)
    t = vl.shade_terms(ORIGIN, UP, eye, light, MAT)
    assert t.specular[0] == pytest.approx(np.full((1, 3), 0.5))
    # Eye straight above: r.v = cos 45; S = cos(45)^10.
    t = vl.shade_terms(ORIGIN, UP, (0, 0, 3), light, MAT)
    assert t.specular[0][0, 0] == pytest.approx(0.5 * math.cos(math.pi / 4) ** 10)


def test_blinn_phong_four_alpha_rule():
    light = vl.PointLight((1.0, 0.0, 1.0))
    eye = (0.0, 0.0, 3.0)
    # h = normalize(v + l) makes 22.5 degrees with n.
    n_h = math.cos(math.radians(22.5))
    for k in (4.0, 1.0):
        t = vl.shade_terms(ORIGIN, UP, eye, light, MAT, model="blinn-phong", blinn_scale=k)
        assert t.specular[0][0, 1] == pytest.approx(0.5 * n_h ** (k * 10.0))
    # Near the mirror direction, angle(r, v) = 2 angle(n, h) in the plane of incidence, and
    # cos(2t)^alpha ~ cos(t)^(4 alpha): eye 35 degrees off the normal, r at 45: r.v at 10.
    t35 = math.radians(35)
    eye = (-3 * math.sin(t35), 0.0, 3 * math.cos(t35))
    phong = vl.shade_terms(ORIGIN, UP, eye, light, MAT).specular[0][0, 1]
    blinn4 = vl.shade_terms(ORIGIN, UP, eye, light, MAT, model="blinn-phong").specular[0][0, 1]
    assert phong == pytest.approx(0.5 * math.cos(math.radians(10)) ** 10)
    assert blinn4 == pytest.approx(0.5 * math.cos(math.radians(5)) ** 40)
    assert blinn4 == pytest.approx(phong, rel=0.01)


def test_attenuation_inverse_square_and_general():
    for abc, d in (((0, 0, 1), 2.0), ((1, 0.5, 0.25), 3.0), ((2, 0, 0), 7.0)):
        a, b, c = abc
        light = vl.PointLight((0, 0, d), attenuation=abc, ambient=(0.3, 0.3, 0.3))
        t = vl.shade_terms(ORIGIN, UP, (0, 0, 100), light, vl.Material(1.0, 1.0, 0.0))
        assert t.diffuse[0][0, 0] == pytest.approx(1.0 / (a + b * d + c * d * d))
        # The light's own ambient row is never attenuated.
        assert t.ambient[0][0, 0] == pytest.approx(0.3)


def test_distant_light_direction_is_travel_direction():
    down = vl.DistantLight((0, 0, -1))
    up = vl.DistantLight((0, 0, 1))
    m = vl.Material(0.0, 1.0, 0.0)
    assert vl.shade(ORIGIN, UP, (0, 0, 5), down, m)[0, 0] == pytest.approx(1.0)
    assert vl.shade(ORIGIN, UP, (0, 0, 5), up, m)[0, 0] == 0.0
    # No attenuation for distant lights, whatever the distance.
    far = np.array([[1e4, -1e4, 0.0]])
    assert vl.shade(far, UP, (0, 0, 5), down, m)[0, 0] == pytest.approx(1.0)


def test_spot_cone_and_exponent():
    spot = vl.SpotLight((0, 0, 1), (0, 0, -1), cutoff=30.0, exponent=2.0)
    m = vl.Material(0.0, 1.0, 0.0)
    x_in = math.tan(math.radians(20))  # 20 degrees off axis: inside
    x_out = math.tan(math.radians(35))  # outside
    pts = np.array([[x_in, 0, 0], [x_out, 0, 0]])
    out = vl.shade(pts, UP * 2, (0, 0, 5), spot, m)
    cos20 = math.cos(math.radians(20))
    # f_spot = cos^e, times n.l = cos 20.
    assert out[0, 0] == pytest.approx(cos20**2 * cos20)
    assert out[1, 0] == 0.0


def test_spot_exactly_on_cutoff_is_inside():
    spot = vl.SpotLight((0, 0, 1), (0, 0, -1), cutoff=45.0, exponent=0.0)
    x = 1.0 - 1e-12  # a hair inside 45 degrees, robust to rounding
    out = vl.shade([[x, 0, 0]], UP, (0, 0, 5), spot, vl.Material(0.0, 1.0, 0.0))
    assert out[0, 0] == pytest.approx(math.cos(math.radians(45)), rel=1e-6)


def test_global_ambient_and_light_ambient_rows():
    amb = vl.AmbientLight((0.2, 0.4, 0.6))
    light = vl.PointLight((0, 0, -1), ambient=(0.1, 0.1, 0.1))  # behind: only ambient
    m = vl.Material(ambient=(0.5, 0.5, 1.0), diffuse=0.5, specular=0.5)
    out = vl.shade(ORIGIN, UP, (0, 0, 5), [amb, light], m)
    assert out[0] == pytest.approx([0.5 * 0.3, 0.5 * 0.5, 1.0 * 0.7])


def test_componentwise_rgb_products():
    light = vl.PointLight((0, 0, 1), diffuse=(1.0, 0.5, 0.0), specular=(0.0, 0.0, 2.0))
    m = vl.Material(ambient=0.0, diffuse=(0.2, 0.4, 0.8), specular=(1.0, 1.0, 0.5), shininess=1)
    t = vl.shade_terms(ORIGIN, UP, (0, 0, 5), light, m)
    assert t.diffuse[0][0] == pytest.approx([0.2, 0.2, 0.0])
    assert t.specular[0][0] == pytest.approx([0.0, 0.0, 1.0])


def test_intensity_scales_every_row():
    light = vl.PointLight((0, 0, 1), ambient=(0.1, 0.1, 0.1), intensity=3.0)
    assert light.matrix == pytest.approx(3.0 * np.array([[0.1] * 3, [1.0] * 3, [1.0] * 3]))
    one = vl.shade(ORIGIN, UP, (0, 0, 5), light.replace(intensity=1.0), MAT)
    three = vl.shade(ORIGIN, UP, (0, 0, 5), light, MAT)
    assert three == pytest.approx(3.0 * one)


def test_output_is_linear_and_unclamped():
    bright = vl.PointLight((0, 0, 1), intensity=10.0)
    out = vl.shade(ORIGIN, UP, (0, 0, 5), bright, vl.Material(0, 1, 1, 1))
    assert out[0, 0] > 1.0


def test_specular_zero_behind_light():
    # n.l <= 0: no specular even where r.v would be positive.
    light = vl.PointLight((1, 0, -0.1))
    t = vl.shade_terms(ORIGIN, UP, (-1, 0, -0.1), light, MAT)
    assert t.specular[0][0, 0] == 0.0
    t = vl.shade_terms(ORIGIN, UP, (-1, 0, -0.1), light, MAT, model="blinn-phong")
    assert t.specular[0][0, 0] == 0.0


def test_parallel_projection_uses_constant_view():
    light = vl.DistantLight((-1, 0, -1))
    pts = np.array([[0, 0, 0], [5, 0, 0], [-5, 0, 0]], dtype=float)
    out = vl.shade(pts, UP * 3, None, light, MAT, view_direction=(1, 0, -1))
    assert np.allclose(out, out[0])
    persp = vl.shade(pts, UP * 3, (-3, 0, 3), light, MAT)
    assert not np.allclose(persp, persp[0])


def test_scalar_colours_replace_material_colour():
    m = vl.Material(ambient=0.2, diffuse=0.5, specular=0.0, color=(1.0, 0.0, 0.0))
    light = vl.DistantLight((0, 0, -1))
    amb = vl.AmbientLight((1.0, 1.0, 1.0))
    colors = np.array([[0.0, 1.0, 0.0]])
    out = vl.shade(ORIGIN, UP, (0, 0, 5), [amb, light], m, colors=colors)
    assert out[0] == pytest.approx([0.0, 0.2 + 0.5, 0.0])


def test_two_sided_flips_back_faces():
    light = vl.PointLight((0, 0, -1))
    m = vl.Material(0.0, 1.0, 0.0)
    one = vl.shade(ORIGIN, UP, (0, 0, -5), light, m)
    two = vl.shade(ORIGIN, UP, (0, 0, -5), light, m, two_sided=True)
    assert one[0, 0] == 0.0
    assert two[0, 0] == pytest.approx(1.0)


def test_two_sided_by_face_orientation():
    # A front face whose interpolated normal leans away from the eye (a silhouette) is not
    # flipped when the face orientation is given; the pointwise rule would flip it.
    light = vl.PointLight((0, 0, -1))
    m = vl.Material(0.0, 1.0, 0.0)
    eye = (0, 0, -5)
    by_face = vl.shade(ORIGIN, UP, eye, light, m, two_sided=True, front_facing=[True])
    pointwise = vl.shade(ORIGIN, UP, eye, light, m, two_sided=True)
    back = vl.shade(ORIGIN, UP, eye, light, m, two_sided=True, front_facing=[False])
    assert by_face[0, 0] == 0.0 and pointwise[0, 0] == pytest.approx(1.0)
    assert back[0, 0] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="front_facing"):
        vl.shade(ORIGIN, UP, eye, light, m, two_sided=True, front_facing=[1])


def test_visibility_scales_direct_terms_only():
    light = vl.PointLight((0, 0, 1), ambient=(0.5, 0.5, 0.5))
    lit = vl.shade(ORIGIN, UP, (0, 0, 5), light, MAT)
    shadowed = vl.shade(ORIGIN, UP, (0, 0, 5), light, MAT, visibility=[np.zeros(1)])
    assert shadowed[0] == pytest.approx([0.05, 0.05, 0.05])
    assert lit[0, 0] > shadowed[0, 0]


def test_terms_sum_to_total():
    rng = np.random.default_rng(1)
    pts = rng.normal(size=(50, 3))
    nrm = rng.normal(size=(50, 3))
    lights = [
        vl.AmbientLight(0.2),
        vl.PointLight((1, 2, 3), ambient=0.1, attenuation=(1, 0.1, 0.01)),
        vl.SpotLight((0, 0, 4), (0, 0, -1), cutoff=40, exponent=3),
        vl.DistantLight((1, -1, -1), color="orange"),
    ]
    t = vl.shade_terms(pts, nrm, (0, 0, 8), lights, MAT)
    total = t.global_ambient + sum(
        a + d + s for a, d, s in zip(t.ambient, t.diffuse, t.specular, strict=True)
    )
    assert vl.shade(pts, nrm, (0, 0, 8), lights, MAT) == pytest.approx(total)
    assert len(t.lights) == 3


# --- docs/model.md, "Hard cases" -----------------------------------------------------------------


def test_zero_normal_gives_only_ambient():
    lights = [vl.AmbientLight(0.2), vl.PointLight((0, 0, 1), ambient=(0.1, 0.1, 0.1))]
    out = vl.shade(ORIGIN, [[0.0, 0.0, 0.0]], (0, 0, 5), lights, MAT, two_sided=True)
    assert np.all(np.isfinite(out))
    assert out[0] == pytest.approx([0.1 * 0.3] * 3)


def test_light_at_the_point_gives_only_its_ambient():
    light = vl.PointLight((0, 0, 0), ambient=(0.4, 0.4, 0.4), attenuation=(0, 0, 1))
    out = vl.shade(ORIGIN, UP, (0, 0, 5), light, MAT)
    assert np.all(np.isfinite(out))
    assert out[0] == pytest.approx([0.04] * 3)


def test_v_plus_l_zero_gives_no_specular():
    # Eye exactly opposite the light direction (v = -l): h undefined.
    light = vl.DistantLight((0, 0, -1))
    t = vl.shade_terms(ORIGIN, UP, (0, 0, -5), light, MAT, model="blinn-phong")
    assert np.all(np.isfinite(t.specular[0]))
    assert t.specular[0][0, 0] == 0.0


def test_alpha_zero_is_one_where_lit():
    m = vl.Material(0.0, 0.0, 1.0, shininess=0.0)
    light = vl.PointLight((1, 0, 1))
    for model in vl.MODELS:
        # Eye placed so that r.v < 0 and n.h = 0 would give pow(0, 0) elsewhere.
        t = vl.shade_terms(ORIGIN, UP, (1, 0, 1e-3), light, m, model=model)
        assert t.specular[0][0, 0] == pytest.approx(1.0)
    behind = vl.shade_terms(ORIGIN, UP, (0, 0, 5), vl.PointLight((0, 0, -1)), m)
    assert behind.specular[0][0, 0] == 0.0


@pytest.mark.parametrize("alpha", [1e4, 1e6, 1e300])
def test_huge_shininess_underflows_without_nan(alpha):
    m = vl.Material(0.0, 0.0, 1.0, shininess=alpha)
    pts = np.array([[0, 0, 0], [0.3, 0, 0]])
    light = vl.PointLight((0, 0, 1))
    for model in vl.MODELS:
        out = vl.shade(pts, UP * 2, (0, 0, 1), light, m, model=model)
        assert np.all(np.isfinite(out))
        assert out[0, 0] == pytest.approx(1.0)  # exactly the mirror direction
        assert out[1, 0] == 0.0


def test_eye_at_the_point_is_finite():
    out = vl.shade(ORIGIN, UP, (0, 0, 0), vl.PointLight((0, 0, 1)), MAT, model="blinn-phong")
    assert np.all(np.isfinite(out))


# --- bad input ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"points": [[np.nan, 0, 0]]}, "points"),
        ({"normals": [[0, 0, np.inf]]}, "normals"),
        ({"points": [[0, 0]], "normals": [[0, 0]]}, "points must have shape"),
        ({"normals": [[0, 0, 1], [0, 0, 1]]}, "normals must have the shape"),
        ({"eye": (0, np.nan, 1)}, "eye"),
        ({"eye": (0, 1)}, "eye"),
        ({"model": "cook-torrance"}, "model"),
        ({"blinn_scale": 0.0}, "blinn_scale"),
        ({"material": "gold"}, "material"),
        ({"lights": ["light"]}, r"lights\[0\]"),
        ({"visibility": [np.ones(1), np.ones(1)]}, "visibility"),
    ],
)
def test_bad_input_names_the_field(kwargs, match):
    args = dict(
        points=ORIGIN, normals=UP, eye=(0, 0, 5), lights=[vl.PointLight((0, 0, 1))], material=MAT
    )
    args.update(kwargs)
    model_kw = {k: args.pop(k) for k in ("model", "blinn_scale", "visibility") if k in args}
    with pytest.raises((ValueError, TypeError), match=match):
        vl.shade(args["points"], args["normals"], args["eye"], args["lights"], args["material"],
                 **model_kw)  # fmt: skip


def test_eye_or_view_direction_required():
    with pytest.raises(ValueError, match="eye"):
        vl.shade(ORIGIN, UP, None, vl.PointLight(), MAT)
    with pytest.raises(ValueError, match="view_direction"):
        vl.shade(ORIGIN, UP, None, vl.PointLight(), MAT, view_direction=(0, 0, 0))


# --- the finiteness check in the kernel's pass (float64 arrays past NUMPY_MAX) ------------

N_COMPILED = 2 * specification.NUMPY_MAX  # shade runs the compiled pass


def _compiled_inputs():
    rng = np.random.default_rng(3)
    return rng.normal(size=(N_COMPILED, 3)), rng.normal(size=(N_COMPILED, 3))


@pytest.mark.parametrize(
    ("field", "value", "row"),
    [("points", np.nan, 5000), ("normals", np.inf, N_COMPILED - 1), ("points", -np.inf, 0)],
)
def test_a_nonfinite_input_found_in_the_compiled_pass_names_the_field_and_value(field, value, row):
    from vislight.core.validate import as_finite

    p, nrm = _compiled_inputs()
    bad = p if field == "points" else nrm
    bad[row, 1] = value
    with pytest.raises(ValueError) as got:
        vl.shade(p, nrm, (0, 0, 9), vl.PointLight((0, 0, 5)), MAT)
    with pytest.raises(ValueError) as want:  # the check the numpy path makes first
        as_finite(bad, field)
    assert str(got.value) == str(want.value)
    assert str(got.value).startswith(f"{field} must be finite, got {float(value)!r} in ")


@pytest.mark.parametrize(
    "change",
    [
        {"two_sided": "yes"},
        {"eye": (0, 1)},
        {"normals": "short"},
        {"visibility": "above one"},
        {"front_facing": np.ones(3, bool)},
        {"lights": [vl.PointLight((0, 0, 5), frame="camera")]},
    ],
)
def test_a_nonfinite_input_is_reported_before_the_checks_that_follow_it(change):
    """The deferred finiteness check keeps the order of the checks: points come first."""
    p, nrm = _compiled_inputs()
    p[17, 2] = np.nan
    args = dict(normals=nrm, eye=(0, 0, 9), lights=[vl.PointLight((0, 0, 5))])
    kw = {}
    for key, value in change.items():
        if key == "normals":
            args["normals"] = nrm[:-1]
        elif key == "visibility":
            kw["visibility"] = [np.full(N_COMPILED, 2.0)]
        elif key in args:
            args[key] = value
        else:
            kw[key] = value
    with pytest.raises(ValueError, match=r"^points must be finite, got nan in "):
        vl.shade(p, args["normals"], args["eye"], args["lights"], MAT, **kw)
    p[17, 2] = 0.0  # the same call with finite points names the other field
    with pytest.raises((ValueError, TypeError)) as other:
        vl.shade(p, args["normals"], args["eye"], args["lights"], MAT, **kw)
    assert not str(other.value).startswith("points")


@pytest.mark.parametrize(
    ("value", "message"),
    [(1.5, "colors must be in [0, 1]"), (-0.25, "colors must be in [0, 1]"),
     (np.nan, "colors must be finite, got nan in "), (np.inf, "colors must be finite, got inf")],
)  # fmt: skip
def test_colors_checked_in_the_compiled_pass_give_the_errors_of_the_checks(value, message):
    p, nrm = _compiled_inputs()
    colors = np.full((N_COMPILED, 3), 0.5)
    colors[N_COMPILED // 2, 2] = value
    light = vl.PointLight((0, 0, 5))
    with pytest.raises(ValueError) as got:
        vl.shade(p, nrm, (0, 0, 9), light, MAT, colors=colors)
    assert str(got.value).startswith(message)
    with pytest.raises(ValueError) as want:  # the material's own check of the colours
        MAT.with_colors(colors)
    assert str(got.value) == str(want.value)
    # the colours' check comes before that of visibility's length, as one by one
    with pytest.raises(ValueError, match=r"^colors must be "):
        vl.shade(p, nrm, (0, 0, 9), light, MAT, colors=colors, visibility=[None, None])
    with pytest.raises(ValueError, match=r"^colors must be "):  # range, then shape
        vl.shade(p, nrm, (0, 0, 9), light, MAT, colors=colors[:-1])
    colors[N_COMPILED // 2, 2] = 1.0  # and with every colour in range, it is shaded
    with pytest.raises(ValueError, match=r"^colors must have shape"):
        vl.shade(p, nrm, (0, 0, 9), light, MAT, colors=colors[:-1])
    assert np.all(np.isfinite(vl.shade(p, nrm, (0, 0, 9), light, MAT, colors=colors)))


def test_checks_before_the_points_still_come_first():
    p, nrm = _compiled_inputs()
    p[0, 0] = np.nan
    with pytest.raises(ValueError, match="model must be one of"):
        vl.shade(p, nrm, (0, 0, 9), vl.PointLight((0, 0, 5)), MAT, model="cook-torrance")
    with pytest.raises(ValueError, match="blinn_scale"):
        vl.shade(p, nrm, (0, 0, 9), vl.PointLight((0, 0, 5)), MAT, blinn_scale=-1.0)


def test_a_sum_past_float64s_range_saturates_in_the_compiled_pass():
    """docs/model.md, "Hard cases": finite (the largest float64), never Inf."""
    p = np.zeros((N_COMPILED, 3))
    nrm = np.tile([0.0, 0.0, 1.0], (N_COMPILED, 1))
    lights = [vl.DistantLight((0, 0, -1), intensity=1e308) for _ in range(3)]
    white = vl.Material(ambient=0.0, diffuse=1.0, specular=0.0)
    for n_pts in (N_COMPILED, 1):  # the compiled pass and the numpy specification
        out = vl.shade(p[:n_pts], nrm[:n_pts], (0, 0, 9), lights, white)
        assert np.all(out == np.finfo(np.float64).max)
