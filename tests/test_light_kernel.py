"""The light kernel: its compiled form equals its numpy specification (docs/model.md)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import vislight as vl
from vislight.core.geometry import unit_rows
from vislight.kernel import specification as lk

FIELDS = ("l", "distance", "f_att", "f_spot", "n_dot_l", "specular")
TOL = dict(rtol=1e-12, atol=1e-12)


def _assert_same(a: lk.LightSample, b: lk.LightSample) -> None:
    for f in FIELDS:
        x, y = getattr(a, f), getattr(b, f)
        np.testing.assert_allclose(y, x, err_msg=f, **TOL)
    np.testing.assert_array_equal(a.reach, b.reach)
    np.testing.assert_array_equal(a.front, b.front)
    np.testing.assert_array_equal(a.point, b.point)
    assert a.distant is b.distant


coord = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)
unit_ish = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)


@st.composite
def lights(draw):
    kind = draw(st.sampled_from(["distant", "point", "spot"]))
    pos = tuple(draw(coord) for _ in range(3))
    direction = tuple(draw(unit_ish) for _ in range(3))
    if not np.linalg.norm(direction) > 1e-3:
        direction = (0.0, 0.0, -1.0)
    att = draw(
        st.sampled_from([(1, 0, 0), (0, 0, 1), (0.2, 0.1, 0.05), (0, 1e-3, 0), (1e-3, 0, 1e-3)])
    )
    if kind == "distant":
        return vl.DistantLight(direction)
    if kind == "point":
        return vl.PointLight(pos, attenuation=att)
    return vl.SpotLight(
        pos,
        direction,
        cutoff=draw(st.floats(1.0, 90.0)),
        exponent=draw(st.sampled_from([0.0, 1.0, 7.5, 128.0])),
        attenuation=att,
    )


@st.composite
def surfaces(draw):
    n = draw(st.integers(1, 40))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    scale = draw(st.sampled_from([1e-3, 1.0, 1e3]))
    p = rng.normal(size=(n, 3)) * scale
    normals = rng.normal(size=(n, 3))
    normals[rng.random(n) < 0.15] = 0.0  # zero normals
    views = rng.normal(size=(n, 3))
    return p, normals, views


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    light=lights(),
    surf=surfaces(),
    shininess=st.sampled_from([0.0, 1.0, 32.0, 1e4, 1e5]),
    model=st.sampled_from(["phong", "blinn-phong"]),
    k=st.sampled_from([1.0, 4.0]),
)
def test_sample_compiled_equals_numpy(light, surf, shininess, model, k):
    p, normals, views = surf
    n = unit_rows(normals, lk.TINY)
    v = unit_rows(views, lk.TINY)
    kw = dict(shininess=shininess, model=model, blinn_scale=k)
    _assert_same(
        lk.sample_light(light, p, n, v, **kw), lk.sample_light_compiled(light, p, n, v, **kw)
    )


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    ls=st.lists(lights(), min_size=1, max_size=4),
    surf=surfaces(),
    shininess=st.sampled_from([0.0, 10.0, 1e4]),
    model=st.sampled_from(["phong", "blinn-phong"]),
    two_sided=st.booleans(),
    per_point_views=st.booleans(),
)
def test_weights_and_shade_compiled_equal_numpy(
    ls, surf, shininess, model, two_sided, per_point_views
):
    p, normals, views = surf
    kw = dict(shininess=shininess, model=model, two_sided=two_sided)
    if per_point_views:
        kw["views"] = views
    else:
        kw["eye"] = np.array([0.3, -2.0, 5.0])
    rng = np.random.default_rng(len(p))
    vis = [rng.random(len(p)) if i % 2 == 0 else None for i in range(len(ls))]
    wd, ws = lk.light_weights(p, normals, ls, visibility=vis, compiled_form=True, **kw)
    wd0, ws0 = lk.light_weights(p, normals, ls, visibility=vis, compiled_form=False, **kw)
    np.testing.assert_allclose(wd, wd0, **TOL)
    np.testing.assert_allclose(ws, ws0, **TOL)
    mat = vl.Material.preset("jade")
    rows = dict(ambient=mat.ambient, diffuse=mat.diffuse, specular=mat.specular)
    all_lights = [vl.AmbientLight(0.2), *ls]
    got = lk.shade_sum(p, normals, all_lights, visibility=vis, compiled_form=True, **rows, **kw)
    want = lk.shade_sum(p, normals, all_lights, visibility=vis, compiled_form=False, **rows, **kw)
    np.testing.assert_allclose(got, want, **TOL)


def test_parallel_and_serial_forms_agree():
    rng = np.random.default_rng(1)
    n = lk.PARALLEL_MIN + 17
    p, normals = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    ls = [vl.PointLight((1, 2, 3), attenuation=(0.1, 0.1, 0.1)), vl.SpotLight((0, 0, 4))]
    eye = np.array([0.0, 0.0, 6.0])
    big = lk.light_weights(p, normals, ls, eye=eye, shininess=20.0)
    small = [lk.light_weights(p[i : i + 1000], normals[i : i + 1000], ls, eye=eye,
                              shininess=20.0, compiled_form=True)
             for i in range(0, n, 1000)]  # fmt: skip
    np.testing.assert_array_equal(big[0], np.concatenate([s[0] for s in small]))
    np.testing.assert_array_equal(big[1], np.concatenate([s[1] for s in small]))


# --- the hard cases of docs/model.md, in both forms ----------------------------------


@pytest.fixture(params=["numpy", "compiled"])
def sample(request):
    return lk.sample_light if request.param == "numpy" else lk.sample_light_compiled


UP = np.array([[0.0, 0.0, 1.0]])
ORIGIN = np.zeros((1, 3))


def test_the_sample_carries_the_lights_point_and_whether_it_is_distant(sample):
    # pbrt's SampleLi: the light's point, so that no renderer asks the light's type again
    spot = sample(vl.SpotLight((0, 0, 2), (0, 0, -1)), ORIGIN, UP, UP)
    assert spot.point.tolist() == [0.0, 0.0, 2.0] and spot.distant is False
    assert spot.distance.tolist() == [2.0]
    sun = sample(vl.DistantLight((1, 0, -1)), ORIGIN, UP, UP)
    assert sun.distant is True and np.isinf(sun.distance).all()
    np.testing.assert_allclose(sun.point, [-(0.5**0.5), 0.0, 0.5**0.5])
    np.testing.assert_array_equal(sun.point, sun.l[0])  # the direction to it


def test_zero_normal_gives_nothing(sample):
    s = sample(vl.PointLight((0, 0, 1)), ORIGIN, np.zeros((1, 3)), UP, shininess=5.0)
    assert not s.front[0] and s.specular[0] == 0.0 and s.n_dot_l[0] == 0.0


def test_light_at_the_point(sample):
    s = sample(vl.PointLight((1e-14, 0, 0), attenuation=(0, 0, 1)), ORIGIN, UP, UP, shininess=5.0)
    assert not s.reach[0] and s.f_att[0] == 0.0 and not np.any(s.l)


def test_v_plus_l_zero_blinn(sample):
    s = sample(vl.DistantLight((0, 0, 1)), ORIGIN, np.array([[0.0, 0, -1]]), UP,
               shininess=5.0, model="blinn-phong")  # fmt: skip
    # l = (0, 0, -1), v = (0, 0, 1): v + l = 0; n faces l, so front, but S = 0.
    assert s.front[0] and s.specular[0] == 0.0


def test_alpha_zero_and_huge(sample):
    light = vl.PointLight((1, 0, 1))
    eye_v = np.array([[0.0, 0.0, 1.0]])
    assert sample(light, ORIGIN, UP, eye_v, shininess=0.0).specular[0] == 1.0
    s = sample(light, ORIGIN, UP, eye_v, shininess=1e5)
    assert s.specular[0] == 0.0 and np.isfinite(s.specular).all()
    back = sample(light, ORIGIN, -UP, eye_v, shininess=0.0)
    assert back.specular[0] == 0.0  # n.l <= 0: S = 0 even for alpha = 0


def test_spot_cone_edges(sample):
    spot = vl.SpotLight((0, 0, 1), (0, 0, -1), cutoff=30.0, exponent=2.0)
    x_in, x_out = math.tan(math.radians(29.9)), math.tan(math.radians(30.1))
    p = np.array([[x_in, 0, 0], [x_out, 0, 0]])
    s = sample(spot, p, np.repeat(UP, 2, 0), np.repeat(UP, 2, 0))
    assert s.reach.tolist() == [True, False]
    assert s.f_spot[0] == pytest.approx(math.cos(math.radians(29.9)) ** 2)
    assert s.f_spot[1] == 0.0


def test_blinn_exponent_is_k_alpha(sample):
    light = vl.PointLight((1.0, 0.0, 1.0))
    v = np.array([[0.0, 0.0, 1.0]])
    n_h = math.cos(math.radians(22.5))
    for k in (1.0, 4.0):
        s = sample(light, ORIGIN, UP, v, shininess=10.0, model="blinn-phong", blinn_scale=k)
        assert s.specular[0] == pytest.approx(n_h ** (k * 10.0), rel=1e-12)
    assert lk.specular_exponent("blinn-phong", 10.0, 4.0) == 40.0


def test_two_sided_flip_by_face_or_by_view():
    p = np.zeros((2, 3))
    n = np.array([[0.0, 0, -1], [0.0, 0, -1]])
    light = [vl.PointLight((0, 0, 2))]
    eye = np.array([0.0, 0, 5])
    wd, _ = lk.light_weights(p, n, light, eye=eye)
    assert wd.tolist() == [[0.0], [0.0]]
    wd, _ = lk.light_weights(p, n, light, eye=eye, two_sided=True)
    assert wd[:, 0] == pytest.approx([1.0, 1.0])
    ff = np.array([True, False])  # the first face is front-facing: no flip there
    wd, _ = lk.light_weights(p, n, light, eye=eye, two_sided=True, front_facing=ff)
    assert wd[:, 0] == pytest.approx([0.0, 1.0])


def test_pack_lights_dispatch():
    rows = lk.pack_lights([vl.AmbientLight(0.1), vl.DistantLight((0, 0, -1)),
                           vl.PointLight((1, 2, 3)), vl.SpotLight((0, 0, 9))])  # fmt: skip
    assert rows.shape == (3, 14)
    assert rows[:, 0].tolist() == [lk.DISTANT, lk.POINT, lk.SPOT]
    assert rows[2, 13] == 9.0  # the scale of the d = 0 test: max(1, |q|)


def test_shade_on_the_kernel_matches_terms():
    rng = np.random.default_rng(3)
    m = lk.NUMPY_MAX  # 3 non-ambient lights x m points: the compiled kernel
    p, n = rng.normal(size=(m, 3)), rng.normal(size=(m, 3))
    ls = [vl.AmbientLight(0.1), vl.PointLight((2, 2, 2), attenuation=(0, 0, 1)),
          vl.SpotLight((0, 0, 3), cutoff=50), vl.DistantLight((0, 1, -1))]  # fmt: skip
    mat = vl.Material.preset("gold")
    colors = rng.random((m, 3))
    for kw in ({}, {"colors": colors}, {"model": "blinn-phong", "two_sided": True}):
        got = vl.shade(p, n, (0, -3, 4), ls, mat, **kw)
        want = vl.shade_terms(p, n, (0, -3, 4), ls, mat, **kw).total()
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-14)


def test_numpy_blocks_equal_one_compiled_pass():
    rng = np.random.default_rng(4)
    n = lk.BLOCK + 123  # two blocks of the numpy form
    p, normals = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    ls = [vl.AmbientLight(0.1), vl.PointLight((1, 1, 2)), vl.DistantLight((0, 0, -1))]
    rows = dict(ambient=np.full(3, 0.1), diffuse=np.full(3, 0.6), specular=np.full(3, 0.3))
    vis = [rng.random(n), None]
    kw = dict(eye=np.array([0.0, 0.0, 4.0]), shininess=12.0, visibility=vis, **rows)
    a = lk.shade_sum(p, normals, ls, tint=rng.random((n, 3)), compiled_form=False, **kw)
    b = lk.shade_sum(p, normals, ls, tint=np.asarray(a) * 0 + 1, compiled_form=True, **kw)
    c = lk.shade_sum(p, normals, ls, compiled_form=False, **kw)
    np.testing.assert_allclose(b, c, rtol=1e-12, atol=1e-14)
    assert not np.allclose(a, c)  # the tint took effect


def test_cache_fallback_when_no_folder_can_be_written(monkeypatch):
    import numba

    from vislight.kernel import compiled as _light_jit

    real = numba.njit

    def refuse(*args, **kwargs):
        if kwargs.get("cache"):
            raise RuntimeError("cannot cache function 'f': no locator available for file 'x'")
        return real(*args, **kwargs)

    monkeypatch.setattr(numba, "njit", refuse)

    def f(x):
        return x + 1.0

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        g = _light_jit._jit()(f)
    assert g(1.0) == 2.0
    assert any("cannot cache" in str(w.message) for w in caught)


def test_teach_point_vectors_come_from_the_kernel():
    from vislight.apps import teach

    spot = vl.SpotLight((0.3, 0.2, 2.0), (0, 0, -1), cutoff=35, exponent=4,
                        attenuation=(0.5, 0.2, 0.1))  # fmt: skip
    mat = vl.Material(0.0, 0.0, 1.0, 24.0)
    for light in (spot, vl.PointLight((1, 0, 1)), vl.DistantLight((0.3, 0, -1))):
        pv_ = teach.point_vectors((0.1, 0, 0), (0, 0.2, 1), (0, -1, 3), light)
        for model in ("phong", "blinn-phong"):
            t = vl.shade_terms([[0.1, 0, 0]], [[0, 0.2, 1]], (0, -1, 3), light, mat, model=model)
            w = pv_.f_att * pv_.f_spot
            assert t.specular[0][0, 0] == pytest.approx(w * pv_.specular_factor(24.0, model))
            assert t.diffuse == [pytest.approx(np.zeros((1, 3)))]
    # the light at the point: only ambient (f_att = 0)
    at = teach.point_vectors((0, 0, 0), (0, 0, 1), (0, 0, 3), vl.PointLight((0, 0, 0)))
    assert at.f_att == 0.0 and at.specular_factor(10.0) == 0.0


@pytest.mark.parametrize("scale", [1e-300, 1e-151, 1e-150, 1e-3, 1e150, 1e151, 1e300])
def test_compiled_normalisation_equals_the_robust_rule_at_any_scale(scale):
    """The compiled pass divides in-range vectors by their length directly and others by
    their largest component first (_light_jit.unit): the same as the numpy rule. Below
    1e-12 a normal or a view vector is zero (docs/model.md, "Hard cases")."""
    rng = np.random.default_rng(5)
    p = rng.normal(size=(64, 3))
    normals = rng.normal(size=(64, 3)) * scale
    normals[:, 2] = rng.choice([0.0, 1e-200, 1.0], 64) * scale  # components far apart
    views = rng.normal(size=(64, 3)) * scale
    ls = [vl.PointLight((1, 2, 3)), vl.DistantLight((0, 1, -1))]
    eye = np.array([0.0, 0.0, 5.0]) * max(scale, 1.0)  # v = eye - p far out of range too
    for kw in ({"eye": eye}, {"views": views}):
        got = lk.light_weights(p, normals, ls, shininess=8.0, compiled_form=True, **kw)
        want = lk.light_weights(p, normals, ls, shininess=8.0, compiled_form=False, **kw)
        np.testing.assert_allclose(got[0], want[0], **TOL)
        np.testing.assert_allclose(got[1], want[1], **TOL)
        lit = np.count_nonzero(got[0])
        assert lit == 0 if scale < 1e-12 else lit > 10


@pytest.mark.parametrize("form", [True, False])
def test_shade_sum_checks_its_inputs_in_the_pass(form):
    """check_inputs: non-finite points or normals, or a tint outside [0, 1], raise."""
    rng = np.random.default_rng(6)
    n = 2 * lk.NUMPY_MAX
    p, normals, tint = rng.normal(size=(n, 3)), rng.normal(size=(n, 3)), rng.random((n, 3))
    kw = dict(
        eye=np.array([0.0, 0.0, 5.0]),
        ambient=np.full(3, 0.1),
        diffuse=np.full(3, 0.6),
        specular=np.full(3, 0.3),
        shininess=8.0,
        compiled_form=form,
        check_inputs=True,
    )
    ls = [vl.PointLight((1, 1, 2))]
    ok = lk.shade_sum(p, normals, ls, tint=tint, **kw)
    unchecked = {**kw, "check_inputs": False}
    np.testing.assert_array_equal(ok, lk.shade_sum(p, normals, ls, tint=tint, **unchecked))
    for arr, value, match in [
        (p, np.nan, "points must be finite, got nan"),
        (normals, -np.inf, "normals must be finite, got -inf"),
        (tint, 1.0 + 1e-9, r"tint must be in \[0, 1\] \(a colour\), got 1.000000001"),
    ]:
        keep = arr[123, 1]
        arr[123, 1] = value
        with pytest.raises(ValueError, match=match):
            lk.shade_sum(p, normals, ls, tint=tint, **kw)
        with np.errstate(all="ignore"):  # unchecked: no error (garbage in, garbage out)
            lk.shade_sum(p, normals, ls, tint=tint, **unchecked)
        arr[123, 1] = keep
