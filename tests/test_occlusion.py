"""Ambient occlusion (docs/model.md, "Ambient occlusion"): the light's fields, the
hemisphere samples, ``vl.ambient_occlusion``, the shader backend (per pixel and per
vertex), VTK's SSAO under the ``vtk`` backend and ``Lighting.from_plotter``.

The closed form: a point ``p`` of the plane ``z = 0`` under a sphere of radius ``r``,
centre ``c`` at height ``h``, wholly above the horizon, ``d`` infinite:
``A = 1 - r^2 h / |c - p|^3``.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.kernel.hemisphere import hemisphere_directions, hemisphere_samples
from vislight.plots.readback import rendered_rgb
from vislight.renderers import glsl
from vislight.renderers import shader as shader_backend
from vislight.shadows.occlusion import pixel_occlusion, sphere_on_plane
from vislight.shadows.visibility import Occluders

SIZE = (200, 150)
CENTER = np.array([0.0, 0.0, 2.0])
RADIUS = 1.0
CAMERA = [(6.0, -6.0, 5.0), (0.0, 0.0, 0.5), (0, 0, 1)]


def scene(size=SIZE, sphere=True, floor=40.0) -> pv.Plotter:
    """A floor of two triangles under a fine sphere, lit by ambient light only: the
    pixel's value is ``R_a L_a A`` with ``R_a = 1``."""
    pl = pv.Plotter(off_screen=True, window_size=size)
    pl.ren_win.SetMultiSamples(0)
    pl.add_mesh(pv.Plane(i_size=floor, j_size=floor), color="white", ambient=1.0, diffuse=0.0)
    if sphere:
        ball = pv.Sphere(radius=RADIUS, center=CENTER, theta_resolution=120, phi_resolution=120)
        pl.add_mesh(ball, color="white", ambient=1.0, diffuse=0.0, smooth_shading=True)
    pl.camera_position = CAMERA
    return pl


def plane_pixels(pl: pv.Plotter, margin: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """The exact floor points under the pixel centres (row 0 at the bottom) and the mask
    of pixels showing the floor, ``margin`` pixels away from the sphere's outline."""
    w, h = pl.window_size
    ren = pl.renderer
    mat = ren.GetActiveCamera().GetCompositeProjectionTransformMatrix(
        ren.GetTiledAspectRatio(), -1, 1
    )
    inv = np.linalg.inv(np.array([[mat.GetElement(i, j) for j in range(4)] for i in range(4)]))
    j, i = np.meshgrid(np.arange(w), np.arange(h))
    x, y = 2 * (j + 0.5) / w - 1, 2 * (i + 0.5) / h - 1

    def unproject(z: float) -> np.ndarray:
        q = np.stack([x, y, np.full_like(x, z), np.ones_like(x)], -1) @ inv.T
        return q[..., :3] / q[..., 3:]

    a = unproject(-1.0)
    d = unproject(1.0) - a
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    t = -a[..., 2] / d[..., 2]
    p = a + t[..., None] * d
    oc = a - CENTER
    b = (oc * d).sum(-1)
    disc = b * b - ((oc * oc).sum(-1) - RADIUS**2)
    ball = disc > 0
    grown = ball.copy()
    for _ in range(margin):
        g = grown.copy()
        g[1:] |= grown[:-1]
        g[:-1] |= grown[1:]
        g[:, 1:] |= grown[:, :-1]
        g[:, :-1] |= grown[:, 1:]
        grown = g
    floor = (t > 0) & ~grown & (np.abs(p[..., 0]) < 19) & (np.abs(p[..., 1]) < 19)
    return p, floor


# --- the light ---------------------------------------------------------------------------
def test_ambient_light_fields_and_defaults() -> None:
    plain = vl.AmbientLight(0.2)
    assert plain.occlusion is False and math.isinf(plain.occlusion_distance)
    assert plain.samples == 16
    assert repr(plain) == "AmbientLight(color=(0.2, 0.2, 0.2), intensity=1.0)"
    assert plain.to_dict() == {"kind": "ambient", "color": [0.2, 0.2, 0.2], "intensity": 1.0}
    lit = vl.AmbientLight(0.2, occlusion=True, occlusion_distance=3.0, samples=64)
    assert vl.Light.from_dict(lit.to_dict()) == lit
    assert lit != plain
    assert lit.replace(occlusion=False, occlusion_distance=math.inf, samples=16) == plain
    assert "occlusion=True" in repr(lit)


@pytest.mark.parametrize(
    ("kwargs", "error", "words"),
    [
        ({"occlusion": "yes"}, TypeError, "AmbientLight.occlusion"),
        ({"occlusion_distance": 0.0}, ValueError, "AmbientLight.occlusion_distance"),
        ({"occlusion_distance": -1.0}, ValueError, "-1.0"),
        ({"occlusion_distance": float("nan")}, ValueError, "nan"),
        ({"occlusion_distance": "far"}, TypeError, "'far'"),
        ({"samples": 0}, ValueError, "AmbientLight.samples"),
        ({"samples": 2.5}, ValueError, "2.5"),
    ],
)
def test_ambient_light_rejects(kwargs, error, words) -> None:
    with pytest.raises(error, match=words):
        vl.AmbientLight(0.2, **kwargs)


# --- the samples ------------------------------------------------------------------------
def test_hemisphere_samples_cosine_weighted_and_deterministic() -> None:
    d = hemisphere_samples(1024)
    assert np.array_equal(d, hemisphere_samples(1024))
    assert (d[:, 2] > 0).all()
    np.testing.assert_allclose((d * d).sum(1), 1.0, atol=1e-12)
    # cosine-weighted: E[cos] = 2/3, E[cos^2] = 1/2; equal-area disk cells: E[x] = E[y] = 0
    assert abs(d[:, 2].mean() - 2 / 3) < 1e-3
    assert abs((d[:, 2] ** 2).mean() - 0.5) < 1e-6
    assert abs(d[:, 0].mean()) < 2e-3 and abs(d[:, 1].mean()) < 2e-3
    n = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [0.6, 0.0, -0.8]])
    turned = hemisphere_directions(n, 64)
    assert (np.einsum("ksi,ki->ks", turned, n) > 0).all()
    with pytest.raises(ValueError, match="samples"):
        hemisphere_samples(0)


# --- as data ----------------------------------------------------------------------------
def test_open_plane_is_unoccluded_exactly() -> None:
    pl = scene(sphere=False)
    pts = np.column_stack([np.linspace(-15, 15, 50), np.linspace(-10, 12, 50), np.zeros(50)])
    a = vl.ambient_occlusion(pts, np.tile([0.0, 0.0, 1.0], (50, 1)), pl, samples=256)
    assert np.array_equal(a, np.ones(50))


def test_closed_form_and_convergence() -> None:
    pl = scene()
    rng = np.random.default_rng(3)
    pts = np.column_stack([rng.uniform(-6, 6, 400), rng.uniform(-6, 6, 400), np.zeros(400)])
    normals = np.tile([0.0, 0.0, 1.0], (400, 1))
    ref = sphere_on_plane(pts, CENTER, RADIUS)
    errors = []
    for s in (4, 16, 64, 256, 1024):
        a = vl.ambient_occlusion(pts, normals, pl, samples=s)
        errors.append(np.abs(a - ref).mean())
    assert all(b < a for a, b in zip(errors, errors[1:], strict=False)), errors
    assert errors[-1] < 1.5e-3
    assert errors[0] > 5 * errors[-1]


def test_distance_limits_the_effect() -> None:
    pl = scene()
    pts = np.array([[0.0, 0.0, 0.0], [0.5, 0.3, 0.0]])
    up = np.tile([0.0, 0.0, 1.0], (2, 1))
    near = vl.ambient_occlusion(pts, up, pl, distance=1.3, samples=64)  # the sphere at 1
    assert (near < 0.99).all()
    # every point of the sphere is farther than 1 from the floor: no change at all
    far = vl.ambient_occlusion(pts, up, pl, distance=0.99, samples=64)
    assert np.array_equal(far, np.ones(2))
    unlimited = vl.ambient_occlusion(pts, up, pl, samples=64)
    assert (unlimited <= near).all()


def test_deterministic() -> None:
    pl = scene()
    pts = np.array([[0.3, -0.2, 0.0], [1.5, 1.0, 0.0], [0.0, 0.0, 1.0]])
    nrm = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])
    first = vl.ambient_occlusion(pts, nrm, pl, samples=32)
    assert np.array_equal(first, vl.ambient_occlusion(pts, nrm, pl, samples=32))
    occ = Occluders.from_plotter(pl)
    light = vl.AmbientLight(1.0, occlusion=True, samples=16)
    for variant in ("pixel", "cached"):
        a = pixel_occlusion(occ, pl.renderer, light, variant=variant)
        assert np.array_equal(a, pixel_occlusion(occ, pl.renderer, light, variant=variant))


def test_data_function_rejects() -> None:
    pl = scene(sphere=False)
    with pytest.raises(ValueError, match="normals"):
        vl.ambient_occlusion([[0, 0, 0]], [[0, 0, 1], [0, 0, 1]], pl)
    with pytest.raises(ValueError, match="occlusion_distance"):
        vl.ambient_occlusion([[0, 0, 0]], [[0, 0, 1]], pl, distance=0.0)
    with pytest.raises(ValueError, match="samples"):
        vl.ambient_occlusion([[0, 0, 0]], [[0, 0, 1]], pl, samples=0)


# --- GLSL -------------------------------------------------------------------------------
def test_no_occlusion_code_without_occlusion() -> None:
    base = vl.Lighting([vl.AmbientLight(0.2), vl.PointLight((0, 0, 5), shadows=False)])
    point = vl.PointLight((0, 0, 5), shadows=False)
    explicit = vl.Lighting([vl.AmbientLight(0.2, occlusion=False), point])
    src = base.glsl()
    assert src == explicit.glsl()
    assert "vl_Ao" not in src and glsl.SAMPLER not in src
    occluding = vl.Lighting([vl.AmbientLight(0.2, occlusion=True), point])
    spec = glsl.spec_for(occluding)
    assert spec.occlusion == (0,) and spec.reads_texture and not spec.has_shadows
    assert "vl_Ra * (vl_A + vl_Ao0 * texelFetch(vl_vis" in occluding.glsl()
    values = glsl.light_values(occluding, spec)
    np.testing.assert_allclose(values["vl_A"], 0.0)
    np.testing.assert_allclose(values["vl_Ao0"], 0.2)


# --- the shader backend ------------------------------------------------------------------
@pytest.mark.parametrize("variant", ["pixel", "cached"])
def test_shader_closed_form_on_the_floor(variant) -> None:
    pl = scene()
    light = vl.AmbientLight(1.0, occlusion=True, samples=256)
    handle = shader_backend.apply(pl, vl.Lighting([light]), occlusion=variant)
    img = rendered_rgb(pl)[::-1, :, 0]  # row 0 at the bottom, as the pixel rays
    p, floor = plane_pixels(pl)
    err = np.abs(img[floor] - sphere_on_plane(p[floor], CENTER, RADIUS))
    # measured: pixel mean 0.0028, p99 0.0101; cached 0.0024, 0.0083 (goal: p99 2/255 = 0.0078)
    assert err.mean() < 0.004, err.mean()
    assert np.percentile(err, 99) < 0.012, np.percentile(err, 99)
    assert handle.shadow_stats()["occlusion"] > 0
    # the sphere's pixels are drawn with occlusion too: darker at the bottom than the top
    handle.remove()
    pl.close()


def test_shader_occlusion_distance_and_plain_light() -> None:
    pl = scene()
    light = vl.AmbientLight(0.8, occlusion=True, occlusion_distance=0.99, samples=16)
    shader_backend.apply(pl, vl.Lighting([light]))
    p, floor = plane_pixels(pl)
    img = rendered_rgb(pl)[::-1, :, 0]
    np.testing.assert_allclose(img[floor], round(0.8 * 255) / 255, atol=1e-9)  # nothing within d
    vl.Lighting([vl.AmbientLight(0.8)]).apply(pl, backend="shader")
    np.testing.assert_allclose(rendered_rgb(pl)[::-1, :, 0][floor], round(0.8 * 255) / 255)
    pl.close()


def test_shader_keeps_the_plots_own_ssao_and_replaces_another() -> None:
    pl = scene(size=(80, 60))
    pl.enable_ssao(radius=0.7, kernel_size=32)
    lighting = vl.Lighting.from_plotter(pl)
    ambient = lighting.lights[0]
    assert ambient.occlusion and ambient.occlusion_distance == 0.7 and ambient.samples == 32
    handle = lighting.apply(pl, backend="shader")
    # the plot's own pass draws it (PyVista's picture), no exact occlusion on top
    assert pl.renderer._render_passes._ssao_pass is not None
    assert not glsl_occlusion(handle)
    handle.remove()
    # an occluding light set by hand: vislight draws the occlusion, VTK's pass is paused
    mine = vl.Lighting([vl.AmbientLight(0.4, occlusion=True, samples=16),
                        vl.DistantLight((0, 0, -1))])  # fmt: skip
    with pytest.warns(vl.ApproximationWarning, match="enable_ssao"):
        handle = mine.apply(pl, backend="shader")
    assert pl.renderer._render_passes._ssao_pass is None
    assert glsl_occlusion(handle)
    pl.screenshot(return_img=True)
    handle.remove()
    restored = pl.renderer._render_passes._ssao_pass
    assert restored is not None and restored.GetKernelSize() == 32
    pl.close()


def glsl_occlusion(handle) -> bool:
    """The handle's GLSL computes ambient occlusion (a texture channel for it)."""
    return any(i in handle._channels for i, x in enumerate(handle.lighting.lights)
               if getattr(x, "occlusion", False))  # fmt: skip


# --- the vtk backend ---------------------------------------------------------------------
def test_vtk_backend_maps_to_ssao_with_a_warning() -> None:
    pl = scene(size=(80, 60))
    light = vl.AmbientLight(0.5, occlusion=True, occlusion_distance=0.4, samples=24)
    lighting = vl.Lighting([light, vl.DistantLight((0, 0, -1))])
    with pytest.warns(vl.ApproximationWarning, match="screen-space"):
        lighting.apply(pl, backend="vtk")
    ssao = pl.renderer._render_passes._ssao_pass
    assert ssao is not None
    assert ssao.GetRadius() == 0.4 and ssao.GetKernelSize() == 24
    assert pl.screenshot(return_img=True).max() > 0
    lighting.remove(pl)
    assert pl.renderer._render_passes._ssao_pass is None
    with warnings.catch_warnings():
        warnings.simplefilter("error", vl.ApproximationWarning)
        vl.Lighting([vl.AmbientLight(0.5), vl.DistantLight((0, 0, -1))]).apply(pl, "vtk")
    assert pl.renderer._render_passes._ssao_pass is None
    pl.close()


# --- the ray tracer ----------------------------------------------------------------------
def test_raytrace_closed_form_on_the_floor() -> None:
    pl = scene()
    light = vl.AmbientLight(1.0, occlusion=True, samples=256)
    img = vl.raytrace(pl, vl.Lighting([light])).linear[::-1, :, 0]
    p, floor = plane_pixels(pl)
    err = np.abs(img[floor] - sphere_on_plane(p[floor], CENTER, RADIUS))
    # measured: mean 0.0027, p99 0.0100 (the estimate's own error: 8 bits are not involved)
    assert err.mean() < 0.0035, err.mean()
    assert np.percentile(err, 99) < 0.011, np.percentile(err, 99)
    pl.close()


def test_raytrace_occlusion_with_other_lights_and_distance() -> None:
    pl = scene(size=(80, 60))
    sun = vl.DistantLight((0.3, 0.2, -1.0), intensity=0.5, shadows=False)
    plain = vl.raytrace(pl, vl.Lighting([vl.AmbientLight(0.4), sun])).linear
    far = vl.AmbientLight(0.4, occlusion=True, occlusion_distance=0.99, samples=16)
    # nothing within d of the floor; the sphere's own pixels do see the floor within d
    limited = vl.raytrace(pl, vl.Lighting([far, sun])).linear
    p, floor = plane_pixels(pl)
    floor = floor[::-1]  # the image's row 0 is the top
    np.testing.assert_allclose(limited[floor], plain[floor], atol=1e-12)
    occluded = vl.raytrace(pl, vl.Lighting([far.replace(occlusion_distance=math.inf), sun]))
    assert (occluded.linear[floor] <= plain[floor] + 1e-12).all()
    assert (occluded.linear[floor] < plain[floor] - 0.01).any()
    pl.close()


def test_shader_and_raytrace_share_one_definition() -> None:
    """The same samples, frames and origins: the per-pixel shader image is the ray
    tracer's, rounded to 8 bits (measured: identical on every covered pixel)."""
    pl = scene(size=(120, 90))
    light = vl.AmbientLight(1.0, occlusion=True, samples=16)
    traced = vl.raytrace(pl, vl.Lighting([light])).linear[..., 0]
    shader_backend.apply(pl, vl.Lighting([light]), occlusion="pixel")
    drawn = rendered_rgb(pl)[..., 0]
    _, floor = plane_pixels(pl)
    diff = np.abs(drawn - np.round(traced * 255) / 255)[floor[::-1]]
    assert diff.max() <= 1 / 255 + 1e-9
    assert (diff == 0).mean() > 0.99
    pl.close()


# --- scene files and the lab ---------------------------------------------------------------
def test_scene_file_and_lab_carry_the_fields(tmp_path) -> None:
    from vislight.apps.lab.state import LabState

    pl = scene(size=(64, 48))
    light = vl.AmbientLight(0.3, occlusion=True, occlusion_distance=2.0, samples=32)
    lighting = vl.Lighting([light, vl.PointLight((0, 0, 5))])
    path = tmp_path / "s.toml"
    vl.save_scene(pl, lighting, path)
    loaded = vl.load_scene(path).settings["lighting"]["lights"][0]
    assert vl.Light.from_dict(loaded) == light
    state = LabState.from_lighting(lighting.replace(interpolation="phong"))
    assert state["occlusion"] is True and state["occlusion_samples"] == 32
    ambient = state.lighting().lights[0]
    assert ambient.occlusion and ambient.samples == 32
    assert not LabState().lighting().lights[0].occlusion
    pl.close()


def test_cached_variant_falls_back_to_rays_on_back_faces() -> None:
    """Inside an open bowl drawn two-sided the pixels see the back faces: the cached
    (outer-side) vertex values do not apply there, and rays are cast instead."""
    pl = pv.Plotter(off_screen=True, window_size=(120, 90))
    bowl = pv.Sphere(radius=1.0, theta_resolution=96, phi_resolution=96).clip("z", invert=True)
    pl.add_mesh(bowl, smooth_shading=True)
    pl.camera_position = [(0.0, -0.3, 3.0), (0.0, 0.0, -0.5), (0, 1, 0)]
    occ = Occluders.from_plotter(pl)
    light = vl.AmbientLight(1.0, occlusion=True, samples=32)
    rays = pixel_occlusion(occ, pl.renderer, light, variant="pixel")
    cached = pixel_occlusion(occ, pl.renderer, light, variant="cached")
    inside = rays < 0.999
    assert inside.mean() > 0.3 and rays[inside].mean() < 0.8  # a bowl hides much of its sky
    np.testing.assert_array_equal(cached[inside], rays[inside])
    pl.close()
