"""Shadows: vislight.shadows.visibility (visibility, shadow_mask, sampling); the shader's shadows.

Small windows (160x120, MSAA off). The analytic references: a sphere of radius ``R``
at ``C`` hides a light from a floor point ``p`` exactly when the ray (distant light) or
segment (point light) from ``p`` towards the light passes within ``R`` of ``C``.
"""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.plots.readback import rendered_rgb, world_points
from vislight.renderers import glsl
from vislight.renderers import shader as shader_backend
from vislight.shadows.visibility import cone_directions

SIZE = (160, 120)
CENTER = np.array([0.0, 0.0, 0.8])
RADIUS = 0.5
CAMERAS = {
    "oblique": [(4.0, -5.0, 4.0), (0.0, 0.0, 0.3), (0, 0, 1)],
    "above": [(0.3, -0.5, 7.0), (0.0, 0.0, 0.0), (0, 1, 0)],
    "low": [(-5.5, -2.0, 1.6), (0.0, 0.0, 0.4), (0, 0, 1)],
}


def plotter(size=SIZE) -> pv.Plotter:
    pl = pv.Plotter(off_screen=True, window_size=size)
    pl.ren_win.SetMultiSamples(0)
    return pl


def sphere_scene(camera="oblique") -> pv.Plotter:
    pl = plotter()
    pl.add_mesh(pv.Plane(i_size=8, j_size=8, i_resolution=4, j_resolution=4), color="white")
    ball = pv.Sphere(radius=RADIUS, center=CENTER, theta_resolution=96, phi_resolution=96)
    pl.add_mesh(ball, color="tan", smooth_shading=True)
    pl.camera_position = CAMERAS[camera]
    return pl


def analytic_hidden(p: np.ndarray, light: vl.Light) -> np.ndarray:
    """Whether the exact sphere hides ``light`` from points ``p``."""
    if isinstance(light, vl.DistantLight):
        d = np.broadcast_to(-light.direction, p.shape)
        t_max = np.full(p.shape[0], np.inf)
    else:
        to = light.position - p
        t_max = np.linalg.norm(to, axis=1)
        d = to / t_max[:, None]
    t = np.clip(np.einsum("ij,ij->i", CENTER - p, d), 0.0, t_max)
    closest = p + t[:, None] * d
    return np.linalg.norm(closest - CENTER, axis=1) < RADIUS


def near_outline(truth: np.ndarray, wrong: np.ndarray) -> bool:
    """Every wrong pixel has a pixel of the other class within one pixel (3x3)."""
    pad = np.pad(truth, 1, mode="edge")
    h, w = truth.shape
    any_in = np.zeros_like(truth)
    any_out = np.zeros_like(truth)
    for di in range(3):
        for dj in range(3):
            win = pad[di : di + h, dj : dj + w]
            any_in |= win
            any_out |= ~win
    return bool((any_in & any_out)[wrong].all())


def floor_shadow(pl, lighting) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rendered shadow (darker than the same frame without shadows) and the analytic one,
    on the floor pixels; returns (rendered, analytic, floor)."""
    handle = shader_backend.apply(pl, lighting, shadows=False)
    plain = rendered_rgb(pl)
    handle.remove()
    lighting.apply(pl, backend="shader")
    shadowed = rendered_rgb(pl)
    pts, covered = world_points(pl)
    floor = covered & (np.abs(np.nan_to_num(pts[..., 2], nan=9.0)) < 1e-3)
    rendered = floor & ((plain - shadowed).max(-1) > 0.05)
    truth = np.zeros(floor.shape, dtype=bool)
    light = lighting.lights[1]
    truth[floor] = analytic_hidden(pts[floor], light)
    return rendered, truth, floor


@pytest.mark.parametrize("camera", sorted(CAMERAS))
def test_sphere_shadow_matches_the_analytic_outline(camera):
    light = vl.PointLight((1.0, 1.2, 4.0), intensity=0.7)
    lighting = vl.Lighting([vl.AmbientLight(0.2), light])
    pl = sphere_scene(camera)
    rendered, truth, floor = floor_shadow(pl, lighting)
    assert truth.sum() > 50, "the shadow must be in view"
    wrong = rendered != truth
    assert near_outline(truth, wrong), int(wrong.sum())
    # after a camera move and after a light move (same plotter, next render)
    pl.camera.azimuth += 25.0
    rendered, truth, floor = floor_shadow(pl, lighting)
    assert near_outline(truth, rendered != truth)
    lighting.set_light(1, light.replace(position=(-1.5, 0.5, 3.0)))
    rendered, truth, floor = floor_shadow(pl, lighting)
    assert truth.sum() > 50
    assert near_outline(truth, rendered != truth)
    pl.close()


def test_distant_light_shadow_and_mask_match_the_outline():
    sun = vl.DistantLight((0.4, -0.3, -1.0), intensity=0.8)
    lighting = vl.Lighting([vl.AmbientLight(0.2), sun])
    pl = sphere_scene("oblique")
    rendered, truth, floor = floor_shadow(pl, lighting)
    assert truth.sum() > 50
    assert near_outline(truth, rendered != truth)
    mask = vl.shadow_mask(pl, lighting)
    assert mask.shape == (SIZE[1], SIZE[0], 2)
    assert (mask[..., 0] == 1).all()  # the ambient light: never shadowed
    hidden = floor & (mask[..., 1] < 1)
    assert near_outline(truth, hidden != truth)
    pl.close()


def test_visibility_of_world_points():
    pl = sphere_scene()
    lighting = vl.Lighting([vl.AmbientLight(0.1), vl.PointLight((0, 0, 4)), vl.DistantLight()])
    pts = np.array([[0.0, 0.0, 0.0], [3.0, 3.0, 0.0], [0.0, 0.0, 2.0]])
    vis = lighting.visibility(pts, pl)
    assert vis.tolist() == [[1.0, 0.0, 0.0], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0]]
    assert np.array_equal(vl.visibility(pts, pl, lighting), vis)
    with pytest.raises(ValueError, match="points"):
        vl.visibility([[0.0, 0.0]], pl, lighting)
    with pytest.raises(ValueError, match="finite"):
        vl.visibility([[0.0, np.nan, 0.0]], pl, lighting)
    pl.close()


def test_no_acne_on_a_coarse_smooth_sphere():
    """A lone smooth sphere casts no shadow on itself: the terminator correction (Hanika)
    keeps the faceted mesh from shadowing its own lit side."""
    pl = plotter()
    pl.add_mesh(
        pv.Sphere(theta_resolution=10, phi_resolution=10), color="white", smooth_shading=True
    )
    pl.camera_position = [(2.0, -2.5, 1.5), (0, 0, 0), (0, 0, 1)]
    for light in (vl.PointLight((1.5, 1.0, 1.2)), vl.DistantLight((-1.0, 0.3, -0.2))):
        lighting = vl.Lighting([vl.AmbientLight(0.1), light])
        handle = shader_backend.apply(pl, lighting, shadows=False)
        plain = rendered_rgb(pl)
        handle.remove()
        lighting.apply(pl, backend="shader")
        assert np.abs(rendered_rgb(pl) - plain).max() <= 1.5 / 255
        lighting.remove(pl)
    pl.close()


def test_no_leak_where_a_thin_caster_touches_the_receiver():
    pl = plotter()
    pl.add_mesh(pv.Plane(i_size=4, j_size=4))
    pl.add_mesh(pv.Box((-0.01, 0.01, -1.0, 1.0, 0.0, 1.0)))  # a 2 cm wall standing on it
    lighting = vl.Lighting([vl.DistantLight((1.0, 0.0, -0.6))])  # low sun from -x
    gaps = np.array([1e-4, 1e-3, 1e-2, 0.5])
    behind = np.stack([0.01 + gaps, np.zeros(4), np.zeros(4)], axis=-1)
    front = np.stack([-0.01 - gaps, np.zeros(4), np.zeros(4)], axis=-1)
    assert (lighting.visibility(behind, pl) == 0).all()  # no light under the wall's foot
    assert (lighting.visibility(front, pl) == 1).all()
    pl.close()


def test_half_strength_gives_half_shadows():
    light = vl.PointLight((1.0, 1.2, 4.0), intensity=0.7)
    pl = sphere_scene()
    images = {}
    for s in (0.0, 0.5, 1.0):
        vl.Lighting([vl.AmbientLight(0.2), light.replace(shadow_strength=s)]).apply(
            pl, backend="shader"
        )
        images[s] = rendered_rgb(pl)
    shadow = (images[0.0] - images[1.0]).max(-1) > 0.1
    assert shadow.sum() > 50
    half = (images[0.0] + images[1.0]) / 2
    assert np.abs(images[0.5] - half)[shadow].max() <= 1.5 / 255
    assert np.array_equal(images[0.5][~shadow], images[1.0][~shadow])
    pl.close()


def test_spotlight_shadow_lies_inside_its_cone():
    spot = vl.SpotLight((0.4, 0.0, 3.0), (0.0, 0.0, -1.0), cutoff=25, intensity=0.8)
    lighting = vl.Lighting([vl.AmbientLight(0.2), spot])
    pl = sphere_scene("above")
    rendered, truth, floor = floor_shadow(pl, lighting)
    pts, _ = world_points(pl)
    to = pts - spot.position
    cos = -to[..., 2] / np.linalg.norm(to, axis=-1)
    inside = np.nan_to_num(cos) >= spot.cos_cutoff
    assert rendered.sum() > 30
    assert (inside | ~rendered).all()  # every shadowed pixel is lit by the cone
    assert near_outline(truth & inside, rendered != (truth & inside))
    pl.close()


def test_camera_frame_light_shadow_follows_the_camera():
    light = vl.PointLight((0.6, 0.8, 1.0), frame="camera", intensity=0.8)
    lighting = vl.Lighting([vl.AmbientLight(0.2), light])
    pl = sphere_scene()
    lighting.apply(pl, backend="shader")
    first = rendered_rgb(pl)
    pl.camera.azimuth += 60.0
    moved = rendered_rgb(pl)
    (world,) = vl.resolve_lights([light], pl.camera)
    fixed = vl.Lighting([vl.AmbientLight(0.2), world])
    fixed.apply(pl, backend="shader")
    expected = rendered_rgb(pl)
    assert np.abs(moved - expected).max() <= 1.5 / 255
    mask_cam = vl.shadow_mask(pl, lighting)[..., 1]
    assert np.array_equal(mask_cam, vl.shadow_mask(pl, fixed)[..., 1])
    assert (mask_cam < 1).sum() > 30 and np.abs(first - moved).max() > 0.1
    pl.close()


def test_remove_removes_the_shadows():
    pl = sphere_scene()
    before = rendered_rgb(pl)
    lighting = vl.Lighting([vl.AmbientLight(0.2), vl.PointLight((1.0, 1.2, 4.0))])
    handle = lighting.apply(pl, backend="shader")
    shaded = handle.shaded_actors()
    assert all("vl_vis" in handle.source(a) for a in shaded)
    lighting.remove(pl)
    assert np.array_equal(rendered_rgb(pl), before)
    for actor in shaded:
        assert actor.GetShaderProperty().GetFragmentCustomUniforms().GetNumberOfUniforms() == 0
    pl.close()


def test_a_scene_without_shadows_has_no_shadow_code():
    lit = vl.Lighting([vl.PointLight(shadows=False), vl.DistantLight(shadows=False)])
    assert "vl_vis" not in lit.glsl() and "vl_str" not in lit.glsl()
    assert "vl_vis" in vl.Lighting([vl.PointLight()]).glsl()
    strength0 = vl.Lighting([vl.PointLight(shadow_strength=0.0)])
    assert "vl_vis" not in strength0.glsl()  # nothing to darken
    spec = glsl.spec_for(vl.Lighting([vl.PointLight()] * 5))
    assert spec.blocks == 2  # 4 lights per block of the visibility texture


def test_shader_shadows_equal_the_ray_tracer():
    """The shader's shadowed image against the ray tracer's max_depth=0 image (the same
    local model and the same shadow rays): p99 of the error within 2/255 and under 0.5%
    of the pixels beyond 3/255 (triangle edges and silhouettes, where the rasteriser and
    Embree may pick different sides of an edge)."""
    pl = sphere_scene()
    lighting = vl.Lighting(
        [
            vl.AmbientLight(0.15),
            vl.PointLight((1.0, 1.2, 4.0), intensity=0.5),
            vl.SpotLight((-1.5, 1.0, 3.5), (0.4, -0.3, -1.0), cutoff=35, intensity=0.4),
            vl.DistantLight((-0.6, 0.4, -1.0), intensity=0.3, shadow_strength=0.7),
        ]
    )
    lighting.apply(pl, backend="shader")
    img = rendered_rgb(pl)
    ref = vl.raytrace(pl, lighting, max_depth=0).image[..., :3]
    err = np.abs(img - ref).max(-1)
    assert np.percentile(err, 99) <= 2.0 / 255, np.percentile(err, 99) * 255
    assert (err > 3.0 / 255).mean() < 0.005, int((err > 3.0 / 255).sum())
    pl.close()


def test_shader_shadows_in_subplots_equal_the_ray_tracer():
    """Two subplots with their own cameras (one parallel): each viewport's shadows come
    from its own camera and tile (the rasterised triangles under its pixels), as the ray
    tracer's whole-window image has them, within the tolerance above."""
    pl = pv.Plotter(off_screen=True, window_size=(2 * SIZE[0], SIZE[1]), shape=(1, 2))
    pl.ren_win.SetMultiSamples(0)
    for index, camera in enumerate(("oblique", "low")):
        pl.subplot(0, index)
        pl.add_mesh(pv.Plane(i_size=8, j_size=8, i_resolution=4, j_resolution=4), color="white")
        ball = pv.Sphere(radius=RADIUS, center=CENTER, theta_resolution=96, phi_resolution=96)
        pl.add_mesh(ball, color="tan", smooth_shading=True)
        pl.camera_position = CAMERAS[camera]
        if index == 1:
            pl.enable_parallel_projection()
    lighting = vl.Lighting([vl.AmbientLight(0.15), vl.PointLight((1.0, 1.2, 4.0), intensity=0.8)])
    lighting.apply(pl, backend="shader")
    img = rendered_rgb(pl)
    ref = vl.raytrace(pl, lighting, max_depth=0).image[..., :3]
    err = np.abs(img - ref).max(-1)
    for half in (err[:, : SIZE[0]], err[:, SIZE[0] :]):
        assert np.percentile(half, 99) <= 2.0 / 255, np.percentile(half, 99) * 255
        assert (half > 3.0 / 255).mean() < 0.005, int((half > 3.0 / 255).sum())
    dark = np.asarray(img).mean(-1) < 0.5 * np.median(np.asarray(img).mean(-1))
    assert dark[:, : SIZE[0]].any() and dark[:, SIZE[0] :].any()  # a shadow in each
    pl.close()


def test_gouraud_and_scalar_coloured_receivers_are_shadowed():
    pl = plotter()
    floor = pv.Plane(i_size=8, j_size=8, i_resolution=40, j_resolution=40)
    floor["h"] = floor.points[:, 0]
    pl.add_mesh(floor, scalars="h", cmap="viridis", show_scalar_bar=False)
    pl.add_mesh(pv.Sphere(radius=RADIUS, center=CENTER), smooth_shading=True)
    pl.camera_position = CAMERAS["oblique"]
    light = vl.PointLight((1.0, 1.2, 4.0), intensity=0.7)
    for interp in ("phong", "gouraud"):
        lighting = vl.Lighting([vl.AmbientLight(0.2), light], interpolation=interp)
        rendered, truth, _ = floor_shadow(pl, lighting)
        wrong = rendered != truth
        # Gouraud interpolates the terms of the vertices; V is per pixel: same outline
        assert truth.sum() > 50 and near_outline(truth, wrong), int(wrong.sum())
    pl.close()


# --- lights with a size ------------------------------------------------------


def edge_scene() -> tuple[pv.Plotter, float, float]:
    """A large square occluder at height h with an edge along y at x = 0 (covering x < 0)."""
    pl = plotter()
    h = 1.0
    pl.add_mesh(pv.Plane(center=(-3.0, 0, h), i_size=6, j_size=6))
    pl.add_mesh(pv.Plane(i_size=0.1, j_size=0.1, center=(9.0, 9.0, 0.0)))  # a floor marker
    return pl, h, 4.0


def test_penumbra_width_matches_the_geometry():
    pl, h, height = edge_scene()
    r = 0.3
    light = vl.PointLight((0.0, 0.0, height), radius=r, samples=256)
    lighting = vl.Lighting([light])
    # a sphere of radius r at height H seen over an edge at height h: the penumbra on
    # the floor spans x = +-w/2 with w/2 = H' tan(asin(r / D)) ... to first order r h / (H - h)
    half = r * h / (height - h)
    x = np.linspace(-3 * half, 3 * half, 241)
    pts = np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=-1)
    vis = lighting.visibility(pts, pl)[:, 0]
    assert (vis[x < -1.08 * half] == 0).all()
    assert (vis[x > 1.08 * half] == 1).all()
    inner = np.abs(x) < 0.9 * half
    assert ((vis[inner] > 0) & (vis[inner] < 1)).all()
    assert abs(np.interp(0.0, x, vis) - 0.5) < 0.02  # the edge halves the light
    assert (np.diff(vis) >= -1e-12).all()  # monotone across the penumbra
    pl.close()


def test_soft_shadow_converges_with_samples():
    pl, h, height = edge_scene()
    x = np.linspace(-0.15, 0.15, 61)
    pts = np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=-1)

    def vis(light, n):
        return vl.Lighting([light]).visibility(pts, pl, samples=n)[:, 0]

    for light in (
        vl.PointLight((0.0, 0.0, height), radius=0.3),
        vl.DistantLight((0.0, 0.0, -1.0), angle=10.0),
    ):
        ref = vis(light, 4096)
        errors = [np.abs(vis(light, n) - ref).mean() for n in (4, 16, 64, 256)]
        assert errors[-1] < 0.01 and errors[-1] < errors[0] / 4, errors
    # radius 0 and angle 0 are exactly the hard shadow
    hard = vl.Lighting([vl.PointLight((0.0, 0.0, height))]).visibility(pts, pl)
    zero = vl.Lighting([vl.PointLight((0.0, 0.0, height), radius=0.0)]).visibility(pts, pl)
    assert np.array_equal(hard, zero) and set(np.unique(hard)) == {0.0, 1.0}
    pl.close()


def test_soft_shadows_in_the_shader_have_a_penumbra():
    pl = sphere_scene("above")
    soft = vl.PointLight((1.0, 1.2, 4.0), radius=0.4, samples=32, intensity=0.7)
    lighting = vl.Lighting([vl.AmbientLight(0.2), soft])
    lighting.apply(pl, backend="shader")
    mask = vl.shadow_mask(pl, lighting)[..., 1]
    partial = (mask > 0) & (mask < 1)
    assert partial.sum() > 30  # a penumbra
    img = rendered_rgb(pl)
    ref = vl.raytrace(pl, lighting, max_depth=0).image[..., :3]
    err = np.abs(img - ref).max(-1)
    assert np.percentile(err, 99) <= 2.0 / 255  # the tracer samples the same light
    pl.close()


def test_cone_directions_are_stratified_and_inside_the_cone():
    axis = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    d = cone_directions(axis, np.cos(np.radians(20.0)), 64)
    cos = np.einsum("nsk,nk->ns", d, axis)
    assert np.allclose(np.linalg.norm(d, axis=-1), 1.0)
    assert (cos >= np.cos(np.radians(20.0)) - 1e-12).all()
    # equal solid angle per sample: cos(theta) evenly spread over [cos_max, 1]
    assert np.allclose(np.sort(cos[0]), np.sort(cos[1]))
    assert np.allclose(np.diff(np.sort(cos[0])), (1 - np.cos(np.radians(20.0))) / 64)
    assert np.array_equal(cone_directions(axis, 0.5, 1)[:, 0], axis)


def test_light_size_keywords_are_validated():
    with pytest.raises(ValueError, match="PointLight.radius"):
        vl.PointLight(radius=-1.0)
    with pytest.raises(ValueError, match="DistantLight.angle"):
        vl.DistantLight(angle=180.0)
    with pytest.raises(ValueError, match="SpotLight.samples"):
        vl.SpotLight(radius=0.1, samples=0)
    light = vl.SpotLight(radius=0.2, samples=9)
    assert light.replace(intensity=2.0).samples == 9 and "radius=0.2" in repr(light)


def test_enable_shadows_taken_over_keeps_its_shadows():
    """PyVista's intent: a plot with enable_shadows(), taken over with from_plotter,
    keeps its shadows under the shader backend (exact ones; VTK's pass is paused)."""
    pl = sphere_scene()
    pl.remove_all_lights()
    pl.add_light(
        pv.Light(position=(1.0, 1.2, 4.0), focal_point=(0, 0, 0.5), positional=True,
                 cone_angle=60, intensity=0.8, light_type="scene light")
    )  # fmt: skip
    pl.enable_shadows()
    lighting = vl.Lighting.from_plotter(pl)
    assert any(x.shadows for x in lighting.lights)
    handle = lighting.apply(pl, backend="shader")
    assert pl.renderer._render_passes._shadow_map_pass is None  # paused while applied
    img = rendered_rgb(pl)
    ref = vl.raytrace(pl, lighting, max_depth=0).image[..., :3]
    err = np.abs(img - ref).max(-1)
    assert np.percentile(err, 99) <= 2.0 / 255
    assert (vl.shadow_mask(pl, lighting)[..., 1] < 1).sum() > 100
    handle.remove()
    assert pl.renderer._render_passes._shadow_map_pass is not None  # PyVista's again
    pl.close()


def test_points_and_wireframes_are_named_as_not_shadowed():
    pl = sphere_scene()
    pl.add_mesh(pv.Sphere(center=(2, 0, 1), radius=0.3), style="wireframe")
    lighting = vl.Lighting([vl.AmbientLight(0.2), vl.PointLight((1.0, 1.2, 4.0))])
    with pytest.warns(vl.ApproximationWarning, match="actor 2: representation 'wireframe'"):
        lighting.apply(pl, backend="shader")
        rendered_rgb(pl)
    pl.close()


# --- the one-pass frame kernel against the array path it fuses ------------------------
def _reference_pixel_visibility(occ, ren, lights, w, h, two_sided=True, need_facing=True):
    """The visibility per pixel through numpy and separate Embree calls: pixel rays from
    the inverse projection, Geometry.intersect, hit_data and shadow_origins (numpy), the
    light kernel's numpy specification, sampled_visibility."""
    from vislight.kernel.specification import sample_light
    from vislight.shadows.visibility import casts_shadows, light_samples, sampled_visibility

    geo = occ.geometry
    cam = ren.GetActiveCamera()
    mat = cam.GetCompositeProjectionTransformMatrix(ren.GetTiledAspectRatio(), -1, 1)
    inv = np.linalg.inv(np.array([[mat.GetElement(i, j) for j in range(4)] for i in range(4)]))
    i, j = np.divmod(np.arange(w * h), w)
    ndc = np.stack([2 * (j + 0.5) / w - 1, 2 * (i + 0.5) / h - 1], axis=1)

    def unproject(z):
        q = np.column_stack([ndc, np.full(len(ndc), z), np.ones(len(ndc))]) @ inv.T
        return q[:, :3] / q[:, 3:]

    near, far = unproject(-1.0), unproject(1.0)
    seg = far - near
    length = np.linalg.norm(seg, axis=1)
    d = seg / length[:, None]
    o32 = (near - geo.center).astype(np.float32)
    hits = geo.nearest32(o32, d.astype(np.float32), length.astype(np.float32))
    hit = np.flatnonzero(hits.prim >= 0)
    prim = hits.prim[hit]
    u = hits.u[hit].astype(np.float64)[:, None]
    v = hits.v[hit].astype(np.float64)[:, None]
    smooth = ~np.array([m.flat for m in geo.meshes])[geo.mesh_of_tri[prim]]
    p, n_s, ng = geo.hit_data(prim, u, v, True)
    n = np.where(smooth[:, None], n_s, ng)
    view = -d[hit] if cam.GetParallelProjection() else np.asarray(cam.GetPosition()) - p
    flip = two_sided & (np.einsum("ij,ij->i", ng, view) < 0)
    n = np.where(flip[:, None], -n, n)
    curved = np.array(geo.curved)[geo.mesh_of_tri[prim]] & smooth
    lifted = geo.shadow_origins(p, prim, u, v, flip)
    origins = np.where(curved[:, None], lifted, p)
    home = geo.mesh_of_tri[prim].astype(np.int64)
    vis = np.ones((w * h, len(lights)))
    reached = np.zeros((w * h, len(lights)), bool)
    for k, light in enumerate(lights):
        if not casts_shadows(light):
            continue
        s = sample_light(light, p, n, np.zeros((1, 3)))
        mask = s.front if need_facing else s.reach
        reached[hit, k] = mask
        idx = np.flatnonzero(mask)
        vis[hit[idx], k] = sampled_visibility(
            geo, p, origins, ng, idx, light, light_samples(light), home
        )
    covered = np.zeros(w * h, bool)
    covered[hit] = True
    return vis, covered, reached


def _kernel_scene(size, projection, fine=False):
    """A floor, a smooth ball and a cube (and, with ``fine``, a small sphere of more
    triangles per pixel of its screen box than the rasteriser takes), seen obliquely."""
    pl = plotter(size)
    pl.add_mesh(pv.Plane(i_size=8, j_size=8, i_resolution=3, j_resolution=3), color="white")
    ball = pv.Sphere(radius=RADIUS, center=CENTER, theta_resolution=48, phi_resolution=48)
    pl.add_mesh(ball, color="tan", smooth_shading=True)
    if fine:
        small = pv.Sphere(radius=0.25, center=(1.6, -1.2, 0.4), theta_resolution=90,
                          phi_resolution=90)  # fmt: skip
        pl.add_mesh(small, smooth_shading=True)
    pl.add_mesh(pv.Cube(center=(1.4, 0.6, 0.3), x_length=0.6, y_length=0.6, z_length=0.6))
    pl.camera_position = CAMERAS["oblique"]
    if projection == "parallel":
        pl.enable_parallel_projection()
    pl.render()
    return pl


@pytest.mark.parametrize("primary", ["raster", "rays", "auto"])
@pytest.mark.parametrize("projection", ["perspective", "parallel"])
@pytest.mark.parametrize("need_facing", [True, False])
def test_frame_kernel_equals_the_array_path(projection, need_facing, primary):
    """pixel_visibility's one compiled pass (primary ray, surface, light kernel, culling,
    shadow rays per pixel) gives what the separate numpy/Embree steps give: the same
    covered pixels, the same reach, the same visibility (hard, soft, spot, distant)."""
    from vislight.shadows.visibility import Occluders, pixel_visibility

    pl = _kernel_scene((96, 72), projection)
    lights = [
        vl.AmbientLight(0.2),
        vl.PointLight((2.0, -1.0, 4.0)),
        vl.SpotLight((-2.0, 1.0, 4.0), (2.0, -1.0, -3.5), cutoff=30),
        vl.DistantLight((-0.3, 0.5, -1.0)),
        vl.PointLight((1.0, 2.0, 3.0), radius=0.4, samples=8),
        vl.DistantLight((0.5, 0.2, -1.0), angle=6.0, samples=5),
        vl.PointLight((0.0, 0.0, 5.0), shadows=False),
    ]
    occ = Occluders.from_renderer(pl.renderer)
    vis, covered, reached = _reference_pixel_visibility(
        occ, pl.renderer, lights, 96, 72, need_facing=need_facing
    )
    assert 0.02 < float(np.mean(vis < 1)) < 0.9  # shadows are there to compare
    # frame 1: no light maps yet; frames 2 and 3: the hard lights' maps cull rays
    for frame in range(3):
        got = pixel_visibility(
            occ, pl.renderer, lights, size=(96, 72), need_facing=need_facing, primary=primary
        )
        np.testing.assert_array_equal(got.covered.ravel(), covered)
        np.testing.assert_array_equal(got.reached.reshape(-1, len(lights)), reached)
        diff = np.abs(got.visibility.reshape(-1, len(lights)) - vis)
        assert np.count_nonzero(diff > 1e-6) == 0, (frame, np.argwhere(diff > 1e-6))
    kinds = [e[0] for e in occ.geometry._vislight_light_maps.values()
             if isinstance(e, tuple) and len(e) == 3]  # fmt: skip
    assert sorted(kinds) == [1, 1, 2]  # the point, the spot and the hard sun: mapped
    pl.close()


@pytest.mark.parametrize("projection", ["perspective", "parallel"])
@pytest.mark.parametrize("need_facing", [True, False])
def test_renderer_texels_are_the_visibility_where_it_counts(projection, need_facing):
    """A renderer's call (``texels=``: tiles settled by the light maps, the convex ball
    not its own caster, a fine mesh cast for rather than rasterised) gives the texture
    bytes of the full pass's visibility wherever the light reaches the shaded side
    (Gouraud: wherever it reaches), and 255 where nothing is drawn."""
    from vislight.shadows.visibility import Occluders, pixel_visibility

    w, h = 160, 120
    pl = _kernel_scene((w, h), projection, fine=True)
    lights = [
        vl.PointLight((2.0, -1.0, 4.0)),
        vl.SpotLight((-2.0, 1.0, 4.0), (2.0, -1.0, -3.5), cutoff=30),
        vl.DistantLight((-0.3, 0.5, -1.0)),
        vl.PointLight((1.0, 2.0, 3.0), radius=0.4, samples=8),
        vl.DistantLight((0.5, 0.2, -1.0)),
    ]
    occ = Occluders.from_renderer(pl.renderer)
    for frame in range(3):  # frames 2 and 3: the hard lights' maps settle tiles
        full = pixel_visibility(occ, pl.renderer, lights, size=(w, h), need_facing=need_facing)
        got = pixel_visibility(
            occ, pl.renderer, lights, size=(w, h), need_facing=need_facing, texels=2
        )
        assert got.texels.shape == (h, 2, w, 4) and got.visibility is None
        want = np.rint(full.visibility * np.float32(255.0)).astype(np.uint8)
        for m in range(len(lights)):
            tex = got.texels[:, m // 4, :, m % 4]
            where = full.reached[..., m]
            np.testing.assert_array_equal(tex[where], want[..., m][where], err_msg=f"{frame} {m}")
            if not need_facing:
                np.testing.assert_array_equal(tex, want[..., m])
            assert (tex[~full.covered] == 255).all()
        assert (got.texels[:, 1, :, 1:] == 255).all()  # no light there
    assert (want < 255).any() and (want == 255).any()
    pl.close()


@pytest.mark.parametrize("bad", [-1, 1.5, float("nan"), True, "2"])
def test_texels_must_be_a_count_of_blocks(bad):
    """``texels=`` names itself and the value when it is not a whole number >= 0."""
    from vislight.shadows.visibility import Occluders, pixel_visibility

    pl = _kernel_scene((32, 24), "perspective")
    occ = Occluders.from_renderer(pl.renderer)
    with pytest.raises(ValueError, match=r"texels must be a whole number.*got"):
        pixel_visibility(occ, pl.renderer, [vl.PointLight((0, 0, 5))], texels=bad)
    pl.close()


def test_edge_table_and_winding():
    """Each mesh's edges once, with the third corners of their triangles (open edges
    and edges of three triangles told apart), as a dictionary of every triangle's edges
    gives them; closed, consistently wound meshes get the sign of their volume."""
    from vislight.shadows.visibility import Occluders, _edges, _winding

    fan = pv.PolyData(
        np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1.0]]),
        faces=[3, 0, 1, 2, 3, 0, 1, 3, 3, 0, 1, 4],
    )  # one edge, three triangles
    flipped = pv.Sphere(center=(4, 0, 0)).triangulate()
    flipped.faces = flipped.faces.reshape(-1, 4)[:, [0, 1, 3, 2]].ravel()  # wound inwards
    meshes = [pv.Plane(), pv.Sphere(center=(0, 0, 2)), pv.ParametricTorus().translate((3, 3, 0)),
              flipped, fan]  # fmt: skip
    pl = plotter()
    for mesh in meshes:
        pl.add_mesh(mesh)
    geo = Occluders.from_renderer(pl.renderer).geometry
    ea, eb, c1, c2, lo, hi = _edges(geo)
    toff = geo.tri_offsets
    for m in range(len(meshes)):
        want = {}
        for tri in geo.tris[toff[m] : toff[m + 1]]:
            for e in range(3):
                u, v = sorted((int(tri[e]), int(tri[(e + 1) % 3])))
                want.setdefault((u, v), []).append(int(tri[(e + 2) % 3]))
        got = {(int(ea[q]), int(eb[q])): (int(c1[q]), int(c2[q])) for q in range(lo[m], hi[m])}
        assert set(got) == set(want)
        for k, thirds in want.items():
            a, b = got[k]
            if len(thirds) == 1:
                assert (a, b) == (thirds[0], -1)
            elif len(thirds) == 2:
                assert sorted((a, b)) == sorted(thirds)
            else:
                assert b == -2 and a in thirds
    assert _winding(geo).tolist() == [0, 1, 1, -1, 0]
    pl.close()


def test_convex_meshes_are_told_from_the_others():
    """Only closed, connected, convex meshes may skip themselves as casters: a sphere,
    a cube and a cone are; a sphere with one point pushed in, a torus, two spheres in
    one mesh and an open plane are not."""
    from vislight.shadows.visibility import Occluders, _convex

    dented = pv.Sphere(center=(6, 0, 0), theta_resolution=30, phi_resolution=30)
    k = int(np.argmin(np.abs(dented.points[:, 2])))  # a point on the equator
    dented.points[k] = (dented.points[k] - (6, 0, 0)) * 0.9 + (6, 0, 0)
    meshes = {
        "sphere": (pv.Sphere(center=(0, 0, 1)), True),
        "cube": (pv.Cube(center=(2, 0, 0)).triangulate(), True),
        "cone": (pv.Cone(center=(0, 3, 0)), True),
        "dented": (dented, False),
        "torus": (pv.ParametricTorus().translate((0, -3, 0)), False),
        "two": (pv.Sphere(center=(4, 4, 0)).merge(pv.Sphere(center=(4, 6, 0))), False),
        "plane": (pv.Plane(center=(0, 0, -1)), False),
    }
    pl = plotter()
    for mesh, _ in meshes.values():
        pl.add_mesh(mesh)
    convex, _ = _convex(Occluders.from_renderer(pl.renderer).geometry)
    assert convex.tolist() == [want for _, want in meshes.values()]
    pl.close()


@pytest.mark.parametrize("kind", ["point", "distant"])
def test_light_maps_decide_only_what_embree_agrees_with(kind):
    """The light maps settle a shadow ray only where Embree agrees: a ray they call free
    meets no triangle, one they call hidden meets one; they free most of the rays that
    miss the casters and settle most of those that a caster hides well above them. The
    casters: a closed sphere, a cone, a torus (closed, not convex) and an open, bent
    sheet (its open edges bound what it covers)."""
    from vislight.shadows import _kernels as kern
    from vislight.shadows.visibility import Occluders, _light_maps

    pl = plotter()
    ball = pv.Sphere(radius=0.3, center=(0.2, -0.1, 1.0), theta_resolution=24, phi_resolution=24)
    pl.add_mesh(ball)
    pl.add_mesh(pv.Cone(center=(-0.8, 0.5, 0.8), direction=(1, 1, 0.3), height=0.6, radius=0.2))
    pl.add_mesh(
        pv.ParametricTorus(ringradius=0.3, crosssectionradius=0.08).translate((0.7, 0.6, 0.9))
    )
    sheet = pv.Plane(
        center=(-0.5, -0.6, 1.1), i_size=0.6, j_size=0.4, i_resolution=6, j_resolution=4
    )
    sheet.points[:, 2] += 0.2 * sheet.points[:, 0] ** 2
    pl.add_mesh(sheet.triangulate())
    geo = Occluders.from_renderer(pl.renderer).geometry
    rng = np.random.default_rng(4)
    o = rng.uniform([-1.2, -1.2, -0.5], [1.2, 1.2, 1.3], size=(40_000, 3))
    if kind == "point":
        light = vl.PointLight((0.3, 0.2, 3.0))
        d = light.position - o
        t = np.linalg.norm(d, axis=1)
        d /= t[:, None]
        code = 1
    else:
        light = vl.DistantLight((-0.3, 0.2, -1.0))
        d = np.broadcast_to(-light.direction, o.shape).copy()
        t = np.full(o.shape[0], 1e30)
        code = 2
    for _ in range(2):  # the maps come on the light's second frame
        depths, kinds, frames = _light_maps(geo, [light], np.array([1]))
    assert kinds.tolist() == [code]
    pos = np.asarray(getattr(light, "position", np.zeros(3)), dtype=float)[None]
    margin = 32 * geo.eps
    verdict = np.array([
        kern.map_verdict(depths, 0, code, *p, pos, frames, depths.shape[3], -1, margin)
        for p in o
    ])  # fmt: skip
    blocked = geo.occluded(o - geo.center, d, t)
    assert 0.05 < blocked.mean() < 0.9
    assert not (verdict == 1)[blocked].any()  # never frees a hidden ray
    assert not (verdict == 2)[~blocked].any()  # never hides a free one
    assert (verdict == 1)[~blocked].mean() > 0.8
    low = blocked & (o[:, 2] < 0.3)  # well below every caster
    assert (verdict == 2)[low].mean() > 0.5


@pytest.mark.parametrize("view", ["oblique", "head-on", "inside"])
def test_rasterised_triangles_are_the_ray_cast_ones(view):
    """The triangle under each pixel by rasterisation equals Embree's first hit of the
    pixel's ray but for pixel centres on an edge (where both meet the same point), and
    leaves no hole: a plane seen head-on with pixel centres on its triangles' diagonals
    is covered at every pixel."""
    from vislight.shadows import _kernels as kern
    from vislight.shadows.visibility import Occluders, _heavy_meshes

    w, h = 160, 120
    pl = plotter((w, h))
    pl.add_mesh(pv.Plane(i_size=6, j_size=6, i_resolution=6, j_resolution=6))
    ball = pv.Sphere(radius=RADIUS, center=CENTER, theta_resolution=64, phi_resolution=64)
    pl.add_mesh(ball, smooth_shading=True)
    if view == "head-on":
        pl.camera_position = [(0, 0, 6), (0, 0, 0), (0, 1, 0)]
        pl.enable_parallel_projection()
        pl.camera.parallel_scale = 1.5
    elif view == "inside":  # in a room: walls behind the eye and across the near plane
        pl.add_mesh(pv.Box(bounds=(-3, 3, -3, 3, -0.01, 3)).triangulate())
        pl.camera_position = [(2.5, -2.5, 1.2), (0.0, 0.0, 0.8), (0, 0, 1)]
        pl.camera.clipping_range = (0.05, 20.0)
    else:
        pl.camera_position = CAMERAS["oblique"]
    pl.render()
    ren = pl.renderer
    geo = Occluders.from_renderer(ren).geometry
    m = ren.GetActiveCamera().GetCompositeProjectionTransformMatrix(
        ren.GetTiledAspectRatio(), -1, 1
    )
    mat = np.array([[m.GetElement(i, j) for j in range(4)] for i in range(4)])
    cull = _heavy_meshes(geo, mat, w, h)[2]
    if view != "inside":
        assert cull[1] != 0  # the closed ball's back faces are dropped before filling
    tri = kern.rasterize(mat, w, h, geo.points, geo.tris, 4, np.zeros(0, np.int64), np.zeros(0),
                         geo.mesh_of_tri, cull)  # fmt: skip
    inv = np.linalg.inv(mat)
    i, j = np.divmod(np.arange(w * h), w)
    ndc = np.stack([2 * (j + 0.5) / w - 1, 2 * (i + 0.5) / h - 1], axis=1)
    ends = [np.column_stack([ndc, np.full(w * h, z), np.ones(w * h)]) @ inv.T for z in (-1, 1)]
    near, far = (e[:, :3] / e[:, 3:] for e in ends)
    length = np.linalg.norm(far - near, axis=1)
    d = (far - near) / length[:, None]
    hits = geo.nearest32(near - geo.center, d, length)
    same = tri == hits.prim
    assert same.mean() > (0.97 if view == "head-on" else 0.995)  # head-on: centres on edges
    if view != "oblique":
        assert (tri >= 0).all()  # no hole along the diagonals, none in the room
    # where they differ, both name a triangle through the same point of the ray
    for r in np.flatnonzero(~same):
        assert tri[r] >= 0 and hits.prim[r] >= 0, r
        for t in (tri[r], hits.prim[r]):
            a, b, c = geo.points[geo.tris[t]]
            n = np.cross(b - a, c - a)
            s = np.dot(a - near[r], n) / np.dot(d[r], n)
            assert abs(s - hits.tfar[r]) < 1e-5 * geo.diagonal
    pl.close()
