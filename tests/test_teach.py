"""vislight.apps.teach: the maths of the teaching helpers, their panels and figures.

``point_vectors`` and ``term_bars`` against the reference (``shade_terms``); the panels
of ``render_panel`` and ``compare`` against the exact colours; the backends through the
one registry (:mod:`vislight.renderers.registry`), the reference drawn by
:mod:`vislight.renderers.reference`.
"""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from hypothesis import given, settings
from hypothesis import strategies as st

import vislight as vl
from vislight.apps import teach
from vislight.renderers import registry as backends


def test_teach_backends_are_the_registrys():
    assert teach.BACKENDS == ("auto", *backends.names())
    assert teach.available("reference") and teach.available("vtk")
    assert teach.resolve_backend("auto") in ("shader", "vtk")
    with pytest.raises(ValueError, match="backend must be one of"):
        teach.available("opengl")


def test_reference_backend_colours_are_the_reference_at_the_vertices():
    """Gouraud: the colour array is vl.shade at each vertex, clamped to [0, 1]."""
    from vislight.renderers.reference import colored_mesh

    mesh = pv.Sphere(theta_resolution=12, phi_resolution=8)
    lighting = vl.Lighting([vl.PointLight((1, 2, 3))], interpolation="gouraud", two_sided=False)
    material = vl.Material.preset("jade")
    eye = np.array([0.0, -3.0, 2.0])
    out, name = colored_mesh(mesh, material, lighting, eye, None)
    normals = np.asarray(out.point_data["Normals"], dtype=float)
    expected = vl.shade(out.points, normals, eye, lighting.lights, material)
    np.testing.assert_allclose(out.point_data[name], np.clip(expected, 0, 1), atol=1e-12)
    assert backends.load("reference") is colored_mesh


# --- teach.point_vectors ------------------------------------------------------------------
unit = st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 3).filter(
    lambda t: np.linalg.norm(t) > 0.1
)
coord = st.tuples(*[st.floats(-5, 5, allow_nan=False)] * 3)


@settings(max_examples=60, deadline=None)
@given(n=unit, q=coord, eye=coord)
def test_vectors_satisfy_the_model_identities(n, q, eye):
    p = np.zeros(3)
    if np.linalg.norm(q) < 1e-3 or np.linalg.norm(eye) < 1e-3:
        return
    pv_ = teach.point_vectors(p, n, eye, vl.PointLight(q))
    nn, ll = pv_.n, pv_.l
    np.testing.assert_allclose(np.linalg.norm(nn), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(ll), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(pv_.v), 1.0, atol=1e-12)
    np.testing.assert_allclose(pv_.r, 2 * (nn @ ll) * nn - ll, atol=1e-12)  # r = 2(n.l)n - l
    np.testing.assert_allclose(np.linalg.norm(pv_.r), 1.0, atol=1e-9)  # a reflection keeps length
    if np.linalg.norm(pv_.v + ll) > 1e-6:
        np.testing.assert_allclose(np.linalg.norm(pv_.h), 1.0, atol=1e-12)  # |h| = 1
        np.testing.assert_allclose(np.cross(pv_.h, pv_.v + ll), 0.0, atol=1e-9)  # h || v + l
    np.testing.assert_allclose(pv_.n_dot_l, nn @ ll, atol=1e-12)
    np.testing.assert_allclose(pv_.r_dot_v, pv_.r @ pv_.v, atol=1e-12)
    np.testing.assert_allclose(pv_.distance, np.linalg.norm(q), rtol=1e-12)


@pytest.mark.parametrize("model", ["phong", "blinn-phong"])
@pytest.mark.parametrize(
    "light",
    [
        vl.PointLight((1.0, -2.0, 3.0), attenuation=(1.0, 0.3, 0.1), color=(1.0, 0.8, 0.6)),
        vl.SpotLight((0.5, -1.0, 3.0), (-0.1, 0.3, -1.0), cutoff=30, exponent=7),
        vl.DistantLight((-0.4, 0.5, -1.0), intensity=0.7),
    ],
)
def test_vectors_rebuild_the_terms_of_shade_terms(light, model):
    p, n, eye = np.array([0.1, 0.2, 0.0]), np.array([0.1, -0.2, 1.0]), (-0.5, 1.5, 3.0)
    m = vl.Material(ambient=0.2, diffuse=(0.6, 0.5, 0.4), specular=0.5, shininess=17)
    pv_ = teach.point_vectors(p, n, eye, light)
    terms = vl.shade_terms([p], [n], eye, [light], m, model=model)
    weight = pv_.f_att * pv_.f_spot
    L = light.matrix
    diffuse = weight * m.diffuse * L[1] * max(pv_.n_dot_l, 0.0)
    specular = weight * m.specular * L[2] * pv_.specular_factor(m.shininess, model)
    assert weight > 0 and pv_.n_dot_l > 0  # the case is lit: the check means something
    np.testing.assert_allclose(terms.diffuse[0][0], diffuse, rtol=1e-12)
    np.testing.assert_allclose(terms.specular[0][0], specular, rtol=1e-12, atol=1e-15)
    assert specular.max() > 1e-3


def test_vectors_of_a_distant_light_and_outside_a_spot_cone():
    d = teach.point_vectors((0, 0, 0), (0, 0, 1), (0, -1, 1), vl.DistantLight((0, 0.6, -0.8)))
    np.testing.assert_allclose(d.l, (0.0, -0.6, 0.8))  # l = -normalize(w)
    assert d.distance == float("inf") and d.f_att == 1.0 and d.f_spot == 1.0
    assert "d" not in d.dots() and "f_spot" not in d.dots()
    spot = vl.SpotLight((3, 0, 1), (0, 0, -1), cutoff=20)  # p is ~72 deg off its axis
    s = teach.point_vectors((0, 0, 0), (0, 0, 1), (0, -1, 1), spot)
    assert s.f_spot == 0.0 and s.u_dot_minus_l < spot.cos_cutoff
    assert {"u.(-l)", "f_spot", "f_att", "d"} <= set(s.dots())


def test_vectors_hard_cases_stay_finite():
    at = teach.point_vectors((0, 0, 0), (0, 0, 1), (0, 0, 5), vl.PointLight((0, 0, 0)))
    assert at.f_att == 0.0 and not np.any(at.l)  # light at the point: ambient only
    opposite = teach.point_vectors((0, 0, 0), (0, 0, 1), (0, 0, 5), vl.PointLight((0, 0, -5)))
    assert not np.any(opposite.h)  # v + l = 0: h undefined, zero; S = 0
    assert opposite.specular_factor(10, "blinn-phong") == 0.0
    lit = teach.point_vectors((0, 0, 0), (0, 0, 1), (0, 1, 5), vl.PointLight((0, -1, 5)))
    assert lit.specular_factor(0.0) == 1.0  # alpha = 0: S = 1 where n.l > 0
    assert np.isfinite(lit.specular_factor(1e5))
    back = teach.point_vectors(
        (0, 0, 0), (0, 0, -1), (0, 0, 5), vl.PointLight((0, 1, 5)), two_sided=True
    )
    np.testing.assert_allclose(back.n, (0, 0, 1))


def test_vectors_reject_an_ambient_light_and_bad_input():
    with pytest.raises(TypeError, match="ambient light has no direction"):
        teach.point_vectors((0, 0, 0), (0, 0, 1), (0, 0, 5), vl.AmbientLight(0.2))
    with pytest.raises(ValueError, match="point"):
        teach.point_vectors((0, np.nan, 0), (0, 0, 1), (0, 0, 5), vl.PointLight((0, 0, 2)))


# --- teach.term_bars ------------------------------------------------------------------------
def test_term_bars_stack_to_the_colour_of_shade():
    lights = [vl.AmbientLight(0.1), vl.PointLight((1, -2, 3)), vl.DistantLight((0, 1, -1))]
    m = vl.Material(ambient=0.3, diffuse=(0.7, 0.4, 0.2), specular=0.5, shininess=8)
    p, n, eye = (0, 0, 0), (0, 0, 1), (0, -3, 3)
    ax = teach.term_bars(p, n, eye, lights, m, channel="r")
    labels = [t.get_text() for t in ax.get_xticklabels()]
    assert labels == ["global\nambient", "point #1", "distant #2", "total I"]
    tops = {}
    for patch in ax.patches:
        x = round(patch.get_x() + patch.get_width() / 2)
        tops[x] = max(tops.get(x, 0.0), patch.get_y() + patch.get_height())
    colour = vl.shade([p], [n], eye, lights, m)[0]
    assert tops[3] == pytest.approx(colour[0], rel=1e-12)  # the total bar is I (red)
    assert sum(tops[i] for i in range(3)) == pytest.approx(colour[0], rel=1e-12)
    np.testing.assert_allclose(ax.vislight_terms.total()[0], colour)
    with pytest.raises(ValueError, match="channel"):
        teach.term_bars(p, n, eye, lights, m, channel="alpha")


# --- rendering and figures ------------------------------------------------------------------
def test_reference_flat_panel_shows_the_exact_colour():
    """A quad facing a parallel camera, flat: every covered pixel is shade() at its centre."""
    quad = pv.Plane(
        center=(0, 0, 0), direction=(0, 0, 1), i_size=4, j_size=4, i_resolution=1, j_resolution=1
    )
    light = vl.DistantLight((0.3, 0.2, -1.0), color=(1.0, 0.7, 0.4))
    m = vl.Material(ambient=0.2, diffuse=0.6, specular=0.0, color=(0.9, 0.8, 0.7))
    lighting = vl.Lighting([vl.AmbientLight(0.2), light], interpolation="flat")
    img = teach.render_panel(
        quad,
        lighting,
        backend="reference",
        material=m,
        size=(64, 48),
        camera=[(0, 0, 10), (0, 0, 0), (0, 1, 0)],
        parallel=True,
        multi_samples=0,
        background=(0.0, 0.0, 0.0),
    )
    expected = vl.shade(
        [[0, 0, 0]], [[0, 0, 1]], None, lighting.lights, m, view_direction=(0, 0, -1)
    )[0]
    centre = img[24, 32].astype(float) / 255.0
    np.testing.assert_allclose(centre, expected, atol=1.0 / 255)


def test_compare_builds_titled_panels_with_one_camera():
    lighting = vl.Lighting([vl.PointLight((2, -3, 4))], interpolation="gouraud")
    fig = teach.compare(
        pv.Sphere(),
        [{"title": "A", "formula": "f"}, teach.Variant(title="B", model="blinn-phong")],
        lighting=lighting,
        backend="reference",
        size=(80, 60),
        multi_samples=0,
        title="T",
        footer="F",
    )
    assert len(fig.vislight_images) == 2
    texts = {t.get_text() for t in fig.texts}
    assert {"A", "f", "B", "T", "F"} <= texts
    assert tuple(round(x) for x in fig.get_size_inches() * fig.dpi)[0] == 160
    assert fig._repr_png_().startswith(b"\x89PNG")  # what a notebook displays
    a, b = fig.vislight_images
    assert (a.max(-1) > 0).sum() == (b.max(-1) > 0).sum()  # same camera: same silhouette
    assert not np.array_equal(a, b)  # different model: different shading


def test_compare_and_render_reject_bad_input():
    lighting = vl.Lighting([vl.PointLight((2, -3, 4))], interpolation="gouraud")
    with pytest.raises(TypeError, match="unknown key"):
        teach.compare(pv.Sphere(), [{"titel": "x"}], lighting=lighting)
    with pytest.raises(ValueError, match="at least one"):
        teach.compare(pv.Sphere(), [], lighting=lighting)
    with pytest.raises(ValueError, match="lighting"):
        teach.compare(pv.Sphere(), [{"title": "x"}])
    with pytest.raises(ValueError, match="backend"):
        teach.render_panel(pv.Sphere(), lighting, backend="opengl")
    with pytest.raises(ValueError, match="phong"):
        teach.render_panel(
            pv.Sphere(), lighting.replace(interpolation="phong"), backend="reference"
        )
    with pytest.raises(ValueError, match="size"):
        teach.render_panel(pv.Sphere(), lighting, backend="reference", size=(4, 4))
    with pytest.raises(TypeError, match="mesh"):
        teach.render_panel("sphere", lighting, backend="reference")
    with pytest.raises(ValueError, match="eye is for backend 'reference'"):
        teach.render_panel(pv.Sphere(), lighting, backend="vtk", eye=(0, 0, 5))


def test_add_vectors_draws_each_nonzero_vector_with_a_label():
    pl = pv.Plotter(off_screen=True, window_size=(160, 120))
    pl.ren_win.SetMultiSamples(0)
    actors = teach.add_vectors(pl, (0, 0, 0), {"n": (0, 0, 1), "l": (1, 0, 1), "h": (0, 0, 0)})
    assert len(actors) == 2  # the zero vector is skipped
    for actor in actors:
        assert not actor.prop.lighting  # unlit: a lighting applied later leaves them alone
    n_actor = actors[0]
    np.testing.assert_allclose(n_actor.mapper.dataset.bounds[5], 1.0, atol=1e-6)  # length kept
    teach.add_formula(pl, "r = 2(n.l)n - l")
    pl.camera_position = [(3, -3, 2), (0, 0, 0.5), (0, 0, 1)]
    pl.render()
    img = pl.screenshot(return_img=True)
    pl.close()
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 3


def test_default_camera_frames_the_bounds():
    pos, focal, up = teach.default_camera(
        pv.Sphere(radius=2.0, center=(1, 2, 3)), direction=(0, 0, 1), view_angle=30, zoom=1.0
    )
    np.testing.assert_allclose(focal, (1, 2, 3), atol=1e-6)
    np.testing.assert_allclose(
        pos[2] - 3, np.linalg.norm([4, 4, 4]) / 2 / np.sin(np.radians(15)), rtol=1e-2
    )
    assert up == (0.0, 1.0, 0.0)


def test_reference_two_sided_gouraud_flips_per_face_like_the_shader():
    """An open cap seen from below: its inside (back faces) lit with flipped normals."""
    cap = pv.Sphere(radius=1.0, theta_resolution=16, phi_resolution=12, end_phi=110)
    m = vl.Material(ambient=0.2, diffuse=0.6, specular=0.3, shininess=10, color=(0.9, 0.6, 0.3))
    lights = [vl.AmbientLight(0.2), vl.PointLight((1.5, -2.0, -2.5))]
    cam = [(1.0, -3.5, -2.5), (0, 0, 0.2), (0, 0, 1)]

    def panel(backend, two_sided):
        lighting = vl.Lighting(lights, interpolation="gouraud", two_sided=two_sided)
        return teach.render_panel(cap, lighting, backend=backend, material=m, size=(160, 120),
                            camera=cam, multi_samples=0).astype(int)  # fmt: skip

    ref, shader = panel("reference", True), panel("shader", True)
    one_sided = panel("reference", False)
    assert (np.abs(ref - one_sided).max(-1) > 20).mean() > 0.05  # back faces are in view
    assert np.percentile(np.abs(ref - shader).max(-1), 99) <= 2


def test_render_leaves_the_lighting_free_to_change():
    lighting = vl.Lighting([vl.PointLight((2, -3, 4))])
    teach.render_panel(pv.Sphere(), lighting, backend="vtk", size=(64, 48), multi_samples=0)
    lighting.model = "blinn-phong"  # no closed plotter left to update
    assert lighting.model == "blinn-phong"
    assert not list(lighting._applied.keys())
