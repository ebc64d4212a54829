"""Property-based tests (hypothesis): random finite scenes never give NaN or Inf,
and each term stays within its bound (docs/model.md, "The colour of a point")."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import vislight as vl

coord = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)
unit = st.floats(0.0, 1.0)
vec3 = st.tuples(coord, coord, coord)
nonzero_dir = vec3.filter(lambda v: 1e-6 < np.linalg.norm(v))
rgb = st.tuples(unit, unit, unit)
bright = st.tuples(*[st.floats(0.0, 50.0)] * 3)
att = st.tuples(*[st.floats(0.0, 10.0)] * 3).filter(lambda a: max(a) > 1e-3)


@st.composite
def lights(draw):
    kind = draw(st.sampled_from(["ambient", "point", "spot", "distant"]))
    kw = dict(ambient=draw(bright), diffuse=draw(bright), specular=draw(bright))
    if kind == "ambient":
        return vl.AmbientLight(draw(bright))
    if kind == "distant":
        return vl.DistantLight(draw(nonzero_dir), **kw)
    kw["attenuation"] = draw(att)
    if kind == "point":
        return vl.PointLight(draw(vec3), **kw)
    return vl.SpotLight(
        draw(vec3), draw(nonzero_dir), cutoff=draw(st.floats(0.01, 90.0)),
        exponent=draw(st.floats(0.0, 200.0)), **kw,
    )  # fmt: skip


@st.composite
def materials(draw):
    return vl.Material(
        ambient=draw(rgb), diffuse=draw(rgb), specular=draw(rgb),
        shininess=draw(st.one_of(st.just(0.0), st.floats(0.0, 1e5))),
    )  # fmt: skip


def points(n):
    return arrays(np.float64, (n, 3), elements=coord)


def normals(n):
    # include exact zeros (degenerate faces) and tiny vectors
    return arrays(np.float64, (n, 3), elements=st.one_of(st.just(0.0), coord))


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    pts=points(6), nrm=normals(6), eye=vec3, ls=st.lists(lights(), min_size=1, max_size=4),
    m=materials(), model=st.sampled_from(vl.MODELS), k=st.floats(0.1, 8.0),
    two_sided=st.booleans(),
)  # fmt: skip
def test_finite_and_bounded(pts, nrm, eye, ls, m, model, k, two_sided):
    t = vl.shade_terms(pts, nrm, eye, ls, m, model=model, blinn_scale=k, two_sided=two_sided)
    total = t.total()
    assert np.all(np.isfinite(total))
    assert np.all(total >= 0)
    # Global ambient is exactly R_a * I_a.
    i_a = sum((light.matrix[0] for light in ls if light.kind == "ambient"), np.zeros(3))
    assert np.allclose(t.global_ambient, m.ambient * i_a)
    for light, a, d, s in zip(t.lights, t.ambient, t.diffuse, t.specular, strict=True):
        L = light.matrix
        assert np.allclose(a, m.ambient * L[0])  # ambient row: never attenuated
        # f_att at each point, as an independent bound (docs/model.md, "The colour of a point").
        if light.kind == "distant":
            f = np.ones(len(pts))
        else:
            dist = np.linalg.norm(pts - light.position, axis=1)
            a_, b_, c_ = light.attenuation
            with np.errstate(divide="ignore", over="ignore"):
                f = 1.0 / (a_ + b_ * dist + c_ * dist**2)
        f = f[:, None]
        # 0 <= diffuse <= R_d L_d f_att and 0 <= specular <= R_s L_s f_att (cosines, S <= 1).
        assert np.all(d >= 0) and np.all(s >= 0)
        with np.errstate(over="ignore", invalid="ignore"):
            bound_d = m.diffuse * L[1] * f
            bound_s = m.specular * L[2] * f
        ok = np.isfinite(bound_d) & np.isfinite(bound_s)
        assert np.all((d <= bound_d * (1 + 1e-9) + 1e-300)[ok])
        assert np.all((s <= bound_s * (1 + 1e-9) + 1e-300)[ok])


@settings(max_examples=100, deadline=None)
@given(pts=points(5), nrm=normals(5), eye=vec3, light=lights(), m=materials())
def test_back_of_surface_gets_no_direct_light(pts, nrm, eye, light, m):
    """Where n.l <= 0 for every point, only ambient terms remain.

    docs/model.md, "The colour of a point": S = 0 there.
    """
    if light.kind != "distant":
        return
    l_dir = -light.direction
    # Put every normal on the far side of the light.
    flipped = nrm - 2.0 * np.maximum(nrm @ l_dir, 0.0)[:, None] * l_dir[None, :]
    t = vl.shade_terms(pts, flipped, eye, [light], m)
    assert np.all(t.diffuse[0] <= 1e-9 * np.abs(flipped).max(initial=1.0))
    ndotl = flipped @ l_dir
    assert np.all(t.specular[0][ndotl <= 0] == 0)


@settings(max_examples=100, deadline=None)
@given(m=arrays(np.float64, (3, 3), elements=st.floats(-1e3, 1e3)), n=nonzero_dir)
def test_normal_matrix_matches_inverse_transpose(m, n):
    det = np.linalg.det(m)
    N = vl.normal_matrix(m)
    assert np.all(np.isfinite(N))
    if abs(det) > 1e-3 and np.linalg.cond(m) < 1e6:
        expect = np.linalg.inv(m).T @ np.asarray(n)
        got = N @ np.asarray(n)
        expect /= np.linalg.norm(expect)
        got /= np.linalg.norm(got)
        assert np.allclose(got, expect, atol=1e-6)
