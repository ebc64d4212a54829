"""The ray tracer against analytic scenes and against the local reference model.

Every scene here has a known answer: the outline of a sphere's shadow, the
mirror image of an object, the lateral shift of a line seen through a glass
slab (Snell's law), and docs/model.md's local model at exact hit points.
"""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv
from scipy.ndimage import binary_dilation, binary_erosion

import vislight as vl
from vislight.core.color import delta_e_stats
from vislight.plots.scene import Scene
from vislight.renderers.raytrace import Tracer, schlick, specular_per_view
from vislight.renderers.raytrace.counts import _Counts

W, H = 160, 120


def plotter(size=(W, H), background=(0.0, 0.0, 0.0)) -> pv.Plotter:
    pl = pv.Plotter(off_screen=True, window_size=list(size))
    pl.ren_win.SetMultiSamples(0)
    pl.set_background(background)
    return pl


def top_down(pl: pv.Plotter, center=(0.0, 0.0), scale=1.5) -> None:
    """Parallel projection looking straight down -z, half height ``scale``."""
    cx, cy = center
    pl.camera_position = [(cx, cy, 20.0), (cx, cy, 0.0), (0.0, 1.0, 0.0)]
    pl.camera.parallel_projection = True
    pl.camera.parallel_scale = scale


def pixel_xy(center, scale, size=(W, H)):
    """World (x, y) of every pixel centre of a :func:`top_down` view: ``(H, W)`` each."""
    w, h = size
    i = np.arange(w) + 0.5
    j = np.arange(h) + 0.5
    x = center[0] + (2 * i / w - 1) * scale * w / h
    y = center[1] + (1 - 2 * j / h) * scale
    return np.meshgrid(x, y)


def unlit(pl, mesh, color, **kw):
    """An actor drawn unlit with exactly ``color`` (ambient 0, diffuse 1)."""
    actor = pl.add_mesh(mesh, color=color, lighting=False, ambient=0.0, diffuse=1.0, **kw)
    return vl.set_material(actor, vl.Material(0.0, 1.0, 0.0, 1.0, color=color))


BLACK = vl.Material(0.0, 0.0, 0.0, 1.0)


# --- hard shadows --------------------------------------------------------------------
def test_sphere_shadow_matches_analytic_outline():
    """A distant light at 45 deg: the shadow of a sphere (radius r, centre height h) on
    z = 0 is the ellipse centred at x = h tan(a), semi-axes r / cos(a) and r."""
    r, h, a = 0.5, 1.5, np.radians(45.0)
    center, scale = (1.0, 0.0), 1.5
    pl = plotter()
    sphere = pv.Sphere(radius=r, center=(0, 0, h), theta_resolution=256, phi_resolution=128)
    vl.set_material(pl.add_mesh(sphere), vl.Material(0.1, 0.7, 0.0, 1.0))
    plane = pv.Plane(center=(1, 0, 0), i_size=6, j_size=6)
    vl.set_material(pl.add_mesh(plane), vl.Material(0.1, 0.7, 0.0, 1.0))
    top_down(pl, center, scale)
    light = vl.DistantLight((np.sin(a), 0.0, -np.cos(a)))
    res = vl.raytrace(pl, vl.Lighting([light, vl.AmbientLight(1.0)]), max_depth=0)
    img = res.linear[..., 0]
    x, y = pixel_xy(center, scale)
    on_plane = np.hypot(x, y) > r + 0.05  # not covered by the sphere seen from above
    lit_value = 0.7 * np.cos(a)
    shadowed = img < 0.5 * lit_value
    inside = ((x - h * np.tan(a)) / (r / np.cos(a))) ** 2 + (y / r) ** 2 < 1.0
    band = binary_dilation(inside, iterations=1) & ~binary_erosion(inside, iterations=1)
    check = on_plane & ~band
    assert np.count_nonzero(inside & check) > 1000
    assert np.array_equal(shadowed[check], inside[check])
    # Shadowed pixels keep exactly the ambient term; lit ones the full diffuse term.
    assert np.allclose(img[check & inside], 0.1, atol=1e-6)
    assert np.allclose(img[check & ~inside], 0.1 + lit_value, atol=1e-5)
    assert res.stats["rays"]["shadow"] > 0


def test_point_light_shadow_and_no_acne_on_a_plane():
    """A point light above a plane and nothing between: every shadow ray is unblocked
    (no acne), so shadows on and off give the same image; a blocker then darkens the
    analytic disc below it (similar triangles)."""
    pl = plotter()
    vl.set_material(
        pl.add_mesh(pv.Plane(i_size=6, j_size=6, i_resolution=40, j_resolution=40)),
        vl.Material(0.1, 0.7, 0.3, 8.0),
    )
    top_down(pl)
    lighting = vl.Lighting(
        [vl.PointLight((0.3, 0.2, 3.0), attenuation=(1, 0, 0.05)), vl.AmbientLight(1.0)]
    )
    on = vl.raytrace(pl, lighting, max_depth=0, shadows=True)
    off = vl.raytrace(pl, lighting, max_depth=0, shadows=False)
    assert np.array_equal(on.linear, off.linear)
    assert on.stats["rays"]["shadow"] == W * H
    assert off.stats["rays"]["shadow"] == 0

    # A small disc at height 1 under the light at height 3: shadow radius 1.5 x.
    disc = pv.Disc(center=(0.3, 0.2, 1.0), inner=0.0, outer=0.4, c_res=256)
    vl.set_material(pl.add_mesh(disc), BLACK)
    res = vl.raytrace(pl, lighting, max_depth=0)
    x, y = pixel_xy((0, 0), 1.5)
    rr = np.hypot(x - 0.3, y - 0.2)
    ring = (rr > 0.4 + 0.05) & (rr < 0.6 - 0.03)  # seen past the disc, inside its shadow
    outside = rr > 0.6 + 0.03
    assert np.all(res.linear[ring] == pytest.approx(0.1, abs=1e-6))
    assert np.all(res.linear[outside][:, 0] > 0.15)


def test_shadow_rays_only_for_lights_that_cast_them_and_points_facing_them():
    pl = plotter()
    vl.set_material(pl.add_mesh(pv.Sphere(radius=0.8)), vl.Material())
    pl.camera_position = [(0, -5, 0), (0, 0, 0), (0, 0, 1)]
    lit = vl.PointLight((0, -5, 0))
    dark = vl.DistantLight((0, 0, -1), shadows=False)
    res = vl.raytrace(pl, vl.Lighting([lit, dark]), max_depth=0)
    hits = int(np.count_nonzero(vl.raytrace(pl, [lit], alpha=True).linear[..., 3]))
    # The light at the eye faces every visible point: one ray per hit; none for `dark`.
    assert res.stats["rays"]["shadow"] == hits
    back = vl.raytrace(pl, vl.Lighting([vl.PointLight((0, 5, 0))]), max_depth=0)
    # A light behind the sphere faces almost no visible point: no rays for the rest.
    assert back.stats["rays"]["shadow"] < 0.05 * hits
    assert back.stats["shadow_skipped"] > 0.9 * hits


# --- reflection ----------------------------------------------------------------------
def test_mirror_plane_shows_the_object_where_geometry_puts_it():
    """A perfect black mirror (k_r = 1) at z = 0 and an unlit red sphere above it: the
    reflection is exactly the primary-ray image of the sphere mirrored to z -> -z."""
    c, r = np.array([0.0, 0.0, 0.7]), 0.5
    pl = plotter()
    unlit(
        pl,
        pv.Sphere(radius=r, center=c, theta_resolution=256, phi_resolution=128),
        (1.0, 0.0, 0.0),
    )
    mirror = pl.add_mesh(pv.Plane(i_size=8, j_size=8))
    vl.set_material(mirror, vl.Material(0.0, 0.0, 0.0, 1.0, reflectivity=1.0))
    pl.camera_position = [(0.0, -6.0, 2.5), (0.0, 0.0, 0.2), (0.0, 0.0, 1.0)]
    pl.camera.view_angle = 30.0
    res = vl.raytrace(pl, vl.Lighting([vl.AmbientLight(0.2)]), max_depth=1)
    scene = vl.Scene.from_plotter(pl)
    o, d = scene.camera.rays(W, H)

    def hits_sphere(center):
        oc = o - center
        b = np.einsum("ij,ij->i", oc, d)
        disc = b * b - (np.einsum("ij,ij->i", oc, oc) - r * r)
        t = -b - np.sqrt(np.maximum(disc, 0))
        return ((disc > 0) & (t > 0)).reshape(H, W)

    real = hits_sphere(c)
    virtual = hits_sphere(c * [1, 1, -1]) & ~real
    red = res.linear[..., 0] > 0.5
    for mask in (real, virtual):
        band = binary_dilation(mask, iterations=1) & ~binary_erosion(mask, iterations=1)
        assert np.count_nonzero(mask & ~band) > 200
        assert np.array_equal(
            red[~band & (mask | ~(real | virtual))], mask[~band & (mask | ~(real | virtual))]
        )
    inner = binary_erosion(virtual, iterations=2)
    assert np.allclose(res.linear[inner], [1.0, 0.0, 0.0], atol=1e-9)
    assert res.stats["rays"]["reflection"] > 0


def test_reflection_rays_only_from_reflective_materials():
    pl = plotter()
    vl.set_material(pl.add_mesh(pv.Sphere()), vl.Material())
    vl.set_material(pl.add_mesh(pv.Plane(i_size=4, j_size=4)), vl.Material())
    res = vl.raytrace(pl, [vl.PointLight((0, 0, 5))], max_depth=3)
    assert res.stats["rays"]["reflection"] == res.stats["rays"]["refraction"] == 0


# --- refraction ----------------------------------------------------------------------
def _slab_scene(ior: float, theta: float, thickness: float):
    pl = plotter()
    # Glass slab between z = -t and z = 0: no local colour, all transmission.
    slab = pv.Box(bounds=(-6, 6, -6, 6, -thickness, 0.0))
    vl.set_material(pl.add_mesh(slab), vl.Material(0.0, 0.0, 0.0, 1.0, transmission=1.0, ior=ior))
    # A red line (thin strip along y) on the plane z = -t - 0.5, seen through the slab.
    line = pv.Plane(center=(0, 0, -thickness - 0.5), i_size=0.1, j_size=6)
    unlit(pl, line, (1.0, 0.0, 0.0))
    d = np.array([np.sin(theta), 0.0, -np.cos(theta)])
    focal = np.array([0.0, 0.0, -thickness - 0.5])
    pl.camera_position = [tuple(focal - 10 * d), tuple(focal), (0.0, 1.0, 0.0)]
    pl.camera.parallel_projection = True
    pl.camera.parallel_scale = 1.0
    return pl


def _line_center(img) -> float:
    """Column of the red line's centre (intensity-weighted), in pixels, averaged over rows."""
    red = img[..., 0]
    cols = np.arange(red.shape[1]) + 0.5
    return float(np.mean((red * cols).sum(1) / red.sum(1)))


def test_glass_slab_shifts_a_line_by_snells_law():
    theta, t, ior = np.radians(40.0), 0.8, 1.5
    images = {}
    for n in (1.0, ior):
        res = vl.raytrace(_slab_scene(n, theta, t), [vl.AmbientLight(0.0)], max_depth=4)
        images[n] = res.linear
        assert res.stats["rays"]["refraction"] > 0
    theta_t = np.arcsin(np.sin(theta) / ior)
    shift_world = t * np.sin(theta - theta_t) / np.cos(theta_t)  # lateral displacement
    shift_px = shift_world / (2.0 / H)  # parallel scale 1: 2 world units per H pixels
    # Inside the slab the ray bends towards the normal and travels less far along +x,
    # so the line is seen by rays further along the camera's right (cos t, 0, sin t).
    measured = _line_center(images[ior]) - _line_center(images[1.0])
    assert measured == pytest.approx(shift_px, abs=0.15)
    assert shift_px > 5  # the test would see a wrong law
    # ior = 1: no bend, only Fresnel's (tiny) reflection: the line where it lies.
    assert _line_center(images[1.0]) == pytest.approx(W / 2, abs=0.1)


def test_total_internal_reflection_and_schlick():
    # Normal incidence: F = R0 = ((1 - 1.5) / 2.5)^2 = 0.04; grazing: F -> 1.
    assert schlick(np.array([1.0]), np.array([1.0]), 1.0, 1.5)[0] == pytest.approx(0.04)
    assert schlick(np.array([0.0]), np.array([0.5]), 1.0, 1.5)[0] == pytest.approx(1.0)
    # Leaving glass, Schlick takes the cosine on the air side.
    assert schlick(np.array([0.9]), np.array([0.3]), 1.5, 1.0)[0] == pytest.approx(
        0.04 + 0.96 * 0.7**5
    )
    # From inside a glass block (camera inside), rays meet the top face at 60 deg from
    # the normal: beyond the critical angle asin(1/1.5) = 41.8 deg, total internal
    # reflection, no refracted ray; at 30 deg both rays are traced.
    for angle, refracted in ((60.0, 0), (30.0, 64)):
        pl = plotter()
        block = pv.Box(bounds=(-5, 5, -5, 5, -1, 0))
        vl.set_material(pl.add_mesh(block), vl.Material(0, 0, 0, 1, transmission=1.0, ior=1.5))
        a = np.radians(angle)
        pl.camera_position = [(0, 0, -0.5), (np.sin(a), 0, -0.5 + np.cos(a)), (0, 1, 0)]
        pl.camera.view_angle = 2.0
        res = vl.raytrace(pl, [vl.AmbientLight(0.0)], max_depth=1, size=(8, 8))
        assert res.stats["rays"]["refraction"] == refracted
        assert res.stats["rays"]["reflection"] == 64  # TIR (F = 1) or Fresnel's share


# --- the local model -------------------------------------------------------------------
def test_depth0_matches_reference_at_exact_hit_points_on_a_plane():
    """max_depth 0, shadows off: the plane z = 0 seen in perspective and in parallel,
    under all light kinds, equals vislight.shade at the analytic hit points."""
    lights = [
        vl.AmbientLight(0.15),
        vl.PointLight((1, -1, 2), attenuation=(1, 0.1, 0.05), color=(1.0, 0.9, 0.8)),
        vl.SpotLight((-1, 0.5, 2.5), (0.3, -0.1, -1), cutoff=25, exponent=6, intensity=0.7),
        vl.DistantLight((0.2, 0.4, -1), intensity=0.4),
    ]
    mat = vl.Material(0.2, 0.6, 0.5, 24.0, color=(0.3, 0.6, 0.9))
    for parallel in (False, True):
        for model in ("phong", "blinn-phong"):
            pl = plotter()
            plane = pv.Plane(i_size=20, j_size=20, i_resolution=3, j_resolution=3)
            vl.set_material(pl.add_mesh(plane), mat)
            pl.camera_position = [(0.5, -3, 2.5), (0, 0, 0), (0, 0, 1)]
            pl.camera.parallel_projection = parallel
            lighting = vl.Lighting(lights, model=model)
            res = vl.raytrace(pl, lighting, max_depth=0, shadows=False)
            scene = vl.Scene.from_plotter(pl)
            o, d = scene.camera.rays(W, H)
            t = -o[:, 2] / d[:, 2]
            p = o + t[:, None] * d
            n = np.tile([0.0, 0.0, 1.0], (p.shape[0], 1))
            kw = {"view_direction": scene.camera.direction} if parallel else {}
            eye = None if parallel else scene.camera.position
            ref = vl.shade(p, n, eye, lights, mat, model=model, two_sided=True, **kw)
            np.testing.assert_allclose(res.linear.reshape(-1, 3), ref, atol=2e-6)


def test_depth0_on_a_sphere_matches_reference_at_analytic_hits():
    """A finely tessellated sphere: the traced colour equals shade() at the analytic
    sphere's hit points and normals up to the tessellation (stated: mean < 2e-3)."""
    r = 1.0
    pl = plotter()
    sphere = pv.Sphere(radius=r, theta_resolution=256, phi_resolution=128)
    mat = vl.Material(0.1, 0.7, 0.4, 30.0)
    vl.set_material(pl.add_mesh(sphere, smooth_shading=True), mat)
    pl.camera_position = [(0, -4, 1), (0, 0, 0), (0, 0, 1)]
    lights = [vl.PointLight((2, -3, 3)), vl.AmbientLight(0.1)]
    res = vl.raytrace(pl, lights, max_depth=0, shadows=False, alpha=True)
    scene = vl.Scene.from_plotter(pl)
    o, d = scene.camera.rays(W, H)
    b = np.einsum("ij,ij->i", o, d)
    disc = b * b - (np.einsum("ij,ij->i", o, o) - r * r)
    hit = disc > 0
    t = -b - np.sqrt(np.maximum(disc, 0))
    p = o + t[:, None] * d
    ref = vl.shade(p[hit], p[hit] / r, scene.camera.position, lights, mat, two_sided=True)
    got = res.linear.reshape(-1, 4)
    inner = binary_erosion(hit.reshape(H, W), iterations=2).ravel()
    diff = np.abs(
        got[inner, :3]
        - vl.shade(p[inner], p[inner], scene.camera.position, lights, mat, two_sided=True)
    )
    assert diff.mean() < 2e-3 and diff.max() < 0.05
    assert ref.shape[0] == np.count_nonzero(hit)
    assert np.array_equal(got[inner, 3], np.ones(np.count_nonzero(inner)))


def _local_scene():
    pl = plotter()
    sphere = pv.Sphere(radius=0.6, center=(0, 0, 0.6), theta_resolution=64, phi_resolution=32)
    vl.set_material(pl.add_mesh(sphere), vl.Material(0.2, 0.6, 0.5, 20, color=(0.9, 0.5, 0.2)))
    vl.set_material(pl.add_mesh(pv.Plane(i_size=4, j_size=4)), vl.Material(0.2, 0.7, 0.1, 10))
    pl.camera_position = [(3, -4, 3), (0, 0, 0.4), (0, 0, 1)]
    return pl


def test_depth0_matches_gpu_backends_image():
    """The same local model on the GPU: the shader backend's image (and VTK's own,
    which expresses this diffuse-and-Phong scene) within mean Delta E 0.5, p95 1.5,
    on pixels away from silhouettes (MSAA off, 160x120)."""
    lighting = vl.Lighting(
        [
            vl.AmbientLight(0.2),
            vl.PointLight((2, -2, 3), attenuation=(1, 0, 0.05)),
            vl.SpotLight((-2, -1, 3), (0.5, 0.2, -1), cutoff=30, exponent=4, intensity=0.6),
            vl.DistantLight((0.3, 0.5, -1), intensity=0.3),
        ]
    )
    # the shader backend draws the shadows too (docs/shader.md, "Shadows"); VTK does not
    traced = {
        shadows: vl.raytrace(_local_scene(), lighting, max_depth=0, shadows=shadows, alpha=True)
        for shadows in (True, False)
    }
    for backend in ("shader", "vtk"):
        rt = traced[backend == "shader"]
        mask = binary_erosion(rt.linear[..., 3] > 0.5, iterations=1)
        pl = _local_scene()
        lighting.apply(pl, backend=backend)
        pl.render()
        img = pl.screenshot(return_img=True)[..., :3] / 255.0
        lighting.remove(pl)
        pl.close()
        st = delta_e_stats(np.clip(rt.linear[..., :3], 0, 1), img, mask=mask)
        assert st["delta_e_mean"] < 0.5, (backend, st)
        assert st["delta_e_p95"] < 1.5, (backend, st)


def test_specular_per_view_equals_reference_for_one_eye():
    rng = np.random.default_rng(3)
    p = rng.normal(size=(500, 3))
    n = rng.normal(size=(500, 3))
    eye = np.array([0.5, -4.0, 2.0])
    lights = [
        vl.PointLight((1, 2, 3), attenuation=(0.5, 0.1, 0.02)),
        vl.SpotLight((0, 0, 4), (0, 0.1, -1), cutoff=40, exponent=3),
        vl.DistantLight((1, -1, -1), specular=(0.5, 0.8, 1.0)),
        vl.AmbientLight(0.3),
    ]
    mat = vl.Material(0.1, 0.5, 0.8, 17.0)
    vis = [rng.random(500) > 0.3, None, rng.random(500), None]
    for model in ("phong", "blinn-phong"):
        terms = vl.shade_terms(p, n, eye, lights, mat, model=model, visibility=vis)
        ref = sum(terms.specular)
        got = specular_per_view(p, n, eye - p, lights, mat, model=model, visibility=vis)
        np.testing.assert_allclose(got, ref, atol=1e-12)


def test_scalar_colors_through_the_lookup_table():
    """A plane coloured by its x coordinate through viridis: the traced colour equals
    shade(colors=...) at each hit with VTK's colour-texture texel there (VTK interpolates
    the scalars' texture coordinates, then looks the texel up; here, where the scalars
    are x itself, that is the table's colour of x but at the texels' edges)."""
    pl = plotter()
    plane = pv.Plane(i_size=4, j_size=4, i_resolution=8, j_resolution=8)
    plane["x"] = plane.points[:, 0]
    actor = pl.add_mesh(plane, scalars="x", cmap="viridis", show_scalar_bar=False)
    mat = vl.Material(0.3, 0.6, 0.0, 1.0)
    vl.set_material(actor, mat)
    top_down(pl, scale=1.5)
    light = vl.DistantLight((0, 0, -1))
    res = vl.raytrace(pl, [light], max_depth=0)
    x, y = pixel_xy((0, 0), 1.5)
    lut = actor.GetMapper().GetLookupTable()
    from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy

    colors = vtk_to_numpy(lut.MapScalars(numpy_to_vtk(x.ravel().copy()), 1, -1, 3)) / 255.0
    # VTK's texture coordinate s is linear in the scalar (here x): the texel at s
    mesh = Scene.from_plotter(pl).meshes[0]
    order = np.argsort(mesh.point_scalars)
    s = np.interp(x.ravel(), mesh.point_scalars[order], mesh.color_tcoords[order, 0])
    tex = mesh.color_texture
    last = tex.shape[1] - 1
    texel = tex[0, np.clip(np.floor(s * tex.shape[1]).astype(int), 0, last), :3]
    # the texel is the table's colour of x but where x lies on a texel's edge
    assert np.mean(np.abs(texel - colors).max(1) < 1e-9) > 0.85
    p = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], 1)
    n = np.tile([0, 0, 1.0], (x.size, 1))

    def shaded(texels):
        return vl.shade(p, n, None, [light], mat, view_direction=(0, 0, -1), colors=texels)

    traced = res.linear.reshape(-1, 3)
    # Pixels whose texture coordinate lies on a texel's edge (here every fifth column
    # meets one to float32's precision) take either texel: float32 barycentrics round
    # them one way or the other, and which way depends on Embree's ISA (AVX2, AVX-512).
    lo = np.clip(np.floor(s * tex.shape[1] - 1e-4).astype(int), 0, last)
    hi = np.clip(np.floor(s * tex.shape[1] + 1e-4).astype(int), 0, last)
    edge = lo != hi
    assert 0 < edge.mean() < 0.25
    diff = np.abs(traced - shaded(texel)).max(1)
    assert diff[~edge].max() < 2e-6
    either = np.minimum(
        np.abs(traced - shaded(tex[0, lo, :3])).max(1),
        np.abs(traced - shaded(tex[0, hi, :3])).max(1),
    )
    assert either[edge].max() < 2e-6


def test_actor_matrix_is_applied():
    pl = plotter()
    actor = pl.add_mesh(pv.Cube(), smooth_shading=True)  # point normals kept
    actor.position = (3.0, 0.0, 0.0)
    actor.scale = (2.0, 1.0, 1.0)
    scene = vl.Scene.from_plotter(pl)
    lo, hi = scene.bounds
    np.testing.assert_allclose(lo, [2.0, -0.5, -0.5])
    np.testing.assert_allclose(hi, [4.0, 0.5, 0.5])
    # Unit normals after the non-uniform scale: (M^-1)^T keeps them perpendicular.
    np.testing.assert_allclose(np.linalg.norm(scene.meshes[0].normals, axis=1), 1.0)


def test_camera_rays_match_vtk_projection():
    """An unlit sphere: the pixels the tracer covers are those VTK rasterises (away
    from the silhouette), in perspective and parallel projection."""
    for parallel in (False, True):
        pl = plotter()
        unlit(
            pl,
            pv.Sphere(radius=0.7, center=(0.3, 0.1, 0), theta_resolution=128, phi_resolution=64),
            (1.0, 1.0, 1.0),
        )
        pl.camera_position = [(1, -3, 2), (0, 0, 0), (0, 0, 1)]
        pl.camera.parallel_projection = parallel
        res = vl.raytrace(pl, [vl.AmbientLight(0.0)], max_depth=0)
        pl.render()
        vtk_mask = pl.screenshot(return_img=True)[..., 0] > 127
        rt_mask = res.linear[..., 0] > 0.5
        band = binary_dilation(vtk_mask) & ~binary_erosion(vtk_mask)
        assert np.count_nonzero(vtk_mask) > 1000
        assert np.array_equal(rt_mask[~band], vtk_mask[~band])


# --- energy, determinism, sampling --------------------------------------------------
def test_energy_never_increases_along_a_path():
    """Two facing mirrors (k_r = 0.9) and a glass sphere in front of a white background
    with no light: every pixel is <= the background, each extra bounce adds at most
    its path weight, and the recorded path weights never grow with depth."""
    pl = plotter(background=(1.0, 1.0, 1.0))
    for z in (0.0, 2.0):
        mirror = pl.add_mesh(pv.Plane(center=(0, 0, z), i_size=6, j_size=6))
        vl.set_material(mirror, vl.Material(0, 0, 0, 1, reflectivity=0.9))
    glass = pl.add_mesh(
        pv.Sphere(radius=0.4, center=(0, 0, 1), theta_resolution=48), smooth_shading=True
    )
    vl.set_material(glass, vl.Material(0, 0, 0, 1, reflectivity=0.05, transmission=0.95))
    pl.camera_position = [(4, -0.5, 1.0), (0, 0, 1.0), (0, 0, 1)]
    previous = None
    for depth in range(0, 6):
        res = vl.raytrace(pl, [vl.AmbientLight(0.0)], max_depth=depth, min_weight=0.0)
        img = res.linear
        assert img.max() <= 1.0 + 1e-12
        weights = list(res.stats["max_weight"].values())
        assert all(b <= a + 1e-12 for a, b in zip(weights, weights[1:], strict=False))
        assert weights[0] == 1.0 and max(weights) <= 1.0
        if previous is not None:
            assert np.all(img >= previous - 1e-12)  # more bounces only add light
            # The new depth's rays of a pixel share their parent's weight (k_r + k_t <= 1,
            # F + (1 - F) = 1), and each returns at most 1 here: the light added is at
            # most the largest path weight one depth up.
            added = np.max(img - previous)
            assert added <= res.stats["max_weight"][depth - 1] + 1e-12
        previous = img


def test_deterministic_and_stratified_supersampling():
    pl = _local_scene()
    lighting = [vl.PointLight((2, -2, 3)), vl.AmbientLight(0.1)]
    a = vl.raytrace(pl, lighting, samples=4, threads=2, size=(64, 48))
    b = vl.raytrace(pl, lighting, samples=4, threads=1, size=(64, 48))
    c = vl.raytrace(pl, lighting, samples=4, seed=1, size=(64, 48))
    one = vl.raytrace(pl, lighting, samples=1, size=(64, 48))
    assert np.array_equal(a.linear, b.linear)
    assert not np.array_equal(a.linear, c.linear)
    assert a.stats["rays"]["primary"] == 4 * 64 * 48
    # Anti-aliasing: edges get intermediate values; flat regions agree with 1 sample.
    assert np.abs(a.linear - one.linear).mean() < 0.02
    assert len(np.unique(a.linear[..., 0].round(4))) > len(np.unique(one.linear[..., 0].round(4)))


def test_result_encoding_alpha_and_save(tmp_path):
    pl = _local_scene()
    res = vl.raytrace(pl, [vl.PointLight((2, -2, 3))], alpha=True, encoding="srgb", size=(40, 30))
    assert res.image.shape == (30, 40, 4)
    lin = res.encoded("linear")
    assert np.all(res.image[..., :3] >= lin[..., :3] - 1e-12)  # sRGB brightens
    assert set(np.unique(res.image[..., 3])) <= {0.0, 1.0}
    path = res.save(tmp_path / "x.png")
    back = pv.read(path)
    assert back.dimensions[:2] == (40, 30)
    assert res.stats["seconds"]["total"] > 0
    assert set(res.stats["rays"]) >= {"primary", "shadow", "reflection", "refraction"}


def test_translucent_surface_blends_what_is_behind():
    pl = plotter()
    unlit(pl, pv.Plane(center=(0, 0, 0), i_size=8, j_size=8), (0.0, 0.0, 1.0))
    glass = unlit(
        pl, pv.Plane(center=(0, 0, 1), i_size=8, j_size=8), (1.0, 0.0, 0.0), opacity=0.25
    )
    vl.set_material(glass, vl.Material(0, 1.0, 0, 1, color=(1.0, 0, 0), opacity=0.25))
    top_down(pl)
    res = vl.raytrace(pl, [vl.AmbientLight(0.0)], max_depth=0)
    np.testing.assert_allclose(res.linear[H // 2, W // 2], [0.25, 0.0, 0.75], atol=1e-12)
    assert res.stats["rays"]["transparency"] == W * H


# --- bad input ------------------------------------------------------------------------
def test_bad_input_is_a_clear_error():
    pl = _local_scene()
    lights = [vl.PointLight((0, 0, 5))]
    with pytest.raises(ValueError, match="max_depth"):
        vl.raytrace(pl, lights, max_depth=-1)
    with pytest.raises(TypeError, match="max_depth"):
        vl.raytrace(pl, lights, max_depth=1.5)
    with pytest.raises(ValueError, match="samples"):
        vl.raytrace(pl, lights, samples=0)
    with pytest.raises(ValueError, match="encoding"):
        vl.raytrace(pl, lights, encoding="gamma")
    with pytest.raises(ValueError, match="ior"):
        vl.Material(transmission=0.5, ior=0.0)
    with pytest.raises(ValueError, match="ior"):
        vl.Material(ior=-1.5)
    with pytest.raises(ValueError, match="reflectivity \\+ Material.transmission"):
        vl.Material(reflectivity=0.6, transmission=0.5)
    with pytest.raises(TypeError, match="plotter"):
        vl.raytrace("not a plotter", lights)
    with pytest.raises(TypeError, match="lighting"):
        vl.raytrace(pl, "bright")
    # Nothing to trace is a valid plot: the figure is the background, as VTK draws it.
    empty = plotter()
    empty.set_background((0.2, 0.3, 0.4))
    img = vl.raytrace(empty, lights).linear
    np.testing.assert_allclose(img, np.broadcast_to(empty.renderer.GetBackground(), img.shape))
    hidden = plotter()
    hidden.add_mesh(pv.Sphere()).visibility = False
    hidden.set_background((0.2, 0.3, 0.4))
    np.testing.assert_allclose(vl.raytrace(hidden, lights).linear, img)
    with pytest.raises(ValueError, match="empty"):
        vl.Scene.from_plotter(hidden)  # one scene's arrays: nothing to hold
    scene = vl.Scene.from_plotter(pl)
    with pytest.raises(TypeError, match="lighting"):
        Tracer(scene, lights)
    with pytest.raises(ValueError, match="min_weight"):
        Tracer(scene, vl.Lighting(lights), min_weight=2.0)


def test_gradient_background_and_progress_bar(capsys):
    """Missed rays return the background as VTK draws it: a vertical gradient from
    Background (bottom) to Background2 (top), sampled at pixel centres."""
    pl = plotter()
    pl.set_background((0.0, 0.0, 0.0), top=(1.0, 0.5, 0.25))
    vl.set_material(pl.add_mesh(pv.Sphere(radius=0.1)), vl.Material())
    res = vl.raytrace(pl, [vl.AmbientLight(0.1)], max_depth=0, progress=True)
    col = res.linear[:, 0]
    expected = (np.arange(H)[::-1] + 0.5) / H
    top = np.array(pl.renderer.GetBackground2())  # PyVista stores colours in 8 bits
    np.testing.assert_allclose(col, expected[:, None] * top[None, :], atol=1e-12)
    # VTK's own gradient agrees to one 8-bit step.
    pl.render()
    vtk_col = pl.screenshot(return_img=True)[:, 0, 0] / 255.0
    assert np.abs(vtk_col - expected).max() <= 1.5 / 255
    assert "raytrace" in capsys.readouterr().err  # the tqdm bar, asked for


def test_cell_scalars_and_flat_interpolation():
    """Cell scalars colour whole triangles (no interpolation); flat interpolation shades
    a tessellated sphere with its face normals (piecewise-constant under a distant light)."""
    pl = plotter()
    plane = pv.Plane(i_size=4, j_size=4, i_resolution=2, j_resolution=2)
    plane.cell_data["c"] = np.arange(plane.n_cells, dtype=float)
    actor = pl.add_mesh(plane, scalars="c", cmap="viridis", show_scalar_bar=False)
    vl.set_material(actor, vl.Material(0.0, 1.0, 0.0, 1.0))
    top_down(pl, scale=1.5)
    res = vl.raytrace(pl, [vl.DistantLight((0, 0, -1))], max_depth=0)
    colors = {tuple(np.round(c, 6)) for c in res.linear.reshape(-1, 3)}
    assert len(colors) == 4  # one colour per cell
    from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy

    lut = actor.GetMapper().GetLookupTable()
    mapped = vtk_to_numpy(lut.MapScalars(numpy_to_vtk(np.arange(4.0)), 1, -1, 3)) / 255.0
    assert colors == {tuple(np.round(c, 6)) for c in mapped}

    pl = plotter()
    sphere = pv.Sphere(theta_resolution=8, phi_resolution=8)
    vl.set_material(pl.add_mesh(sphere), vl.Material(0.1, 0.7, 0.0, 1.0))  # no specular
    pl.camera_position = [(0, -4, 0), (0, 0, 0), (0, 0, 1)]
    light = [vl.DistantLight((0, 1, 0))]
    flat = vl.raytrace(pl, vl.Lighting(light, interpolation="flat"), max_depth=0)
    smooth = vl.raytrace(pl, vl.Lighting(light, interpolation="phong"), max_depth=0)
    n_flat = len(np.unique(flat.linear[..., 0].round(9)))
    n_smooth = len(np.unique(smooth.linear[..., 0].round(9)))
    assert n_flat <= sphere.n_cells + 1 < n_smooth / 4  # a value per face (+ background)


def test_reflection_shades_like_the_mirrored_scene_seen_directly():
    """A perfect mirror at z = 0: the reflection of a shiny sphere under a point and a spot
    light equals, pixel by pixel, the direct view of the scene mirrored in z (sphere and
    lights mirrored, no mirror): the secondary rays' per-view specular against the
    primary rays' reference shading."""
    c, r = np.array([0.0, 0.0, 0.8]), 0.5
    flip = np.array([1.0, 1.0, -1.0])
    lights = [
        vl.PointLight((1.0, -1.0, 3.0), attenuation=(1, 0.1, 0.02)),
        vl.SpotLight((-1.0, -2.0, 2.5), (0.4, 0.8, -0.7), cutoff=35, exponent=5),
        vl.DistantLight((0.3, 0.2, -1.0), intensity=0.3),
    ]
    mirrored = [
        lights[0].replace(position=lights[0].position * flip),
        lights[1].replace(
            position=lights[1].position * flip, direction=lights[1].direction * flip
        ),
        lights[2].replace(direction=lights[2].direction * flip),
    ]
    mat = vl.Material(0.0, 0.6, 0.7, 25.0, color=(0.9, 0.6, 0.3))
    camera = [(0.3, -5.0, 1.5), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)]

    def sphere(center):
        return pv.Sphere(radius=r, center=center, theta_resolution=96, phi_resolution=48)

    for model in ("phong", "blinn-phong"):
        pl = plotter()
        vl.set_material(pl.add_mesh(sphere(c)), mat)
        mirror = pl.add_mesh(pv.Plane(i_size=20, j_size=20))
        vl.set_material(mirror, vl.Material(0.0, 0.0, 0.0, 1.0, reflectivity=1.0))
        pl.camera_position = camera
        seen = vl.raytrace(pl, vl.Lighting(lights, model=model), max_depth=1, shadows=False)

        direct_pl = plotter()
        virtual = sphere(c)  # the same triangles mirrored, normals with them
        virtual.points *= flip
        virtual.point_data["Normals"] *= flip
        vl.set_material(direct_pl.add_mesh(virtual), mat)
        direct_pl.camera_position = camera
        direct = vl.raytrace(
            direct_pl, vl.Lighting(mirrored, model=model), max_depth=0, shadows=False, alpha=True
        )
        scene = vl.Scene.from_plotter(pl)
        o, d = scene.camera.rays(W, H)
        oc = o - c
        b = np.einsum("ij,ij->i", oc, d)
        real = (b * b - (np.einsum("ij,ij->i", oc, oc) - r * r) > 0).reshape(H, W)
        region = binary_erosion((direct.linear[..., 3] > 0.5) & ~real, iterations=2)
        assert np.count_nonzero(region) > 300
        assert direct.linear[..., :3][region].max() > 0.5  # a highlight is in the region
        np.testing.assert_allclose(seen.linear[region], direct.linear[..., :3][region], atol=1e-5)


def test_volume_meshes_are_traced_by_their_surface():
    """A non-PolyData actor (an unstructured grid): its outer surface is extracted,
    triangulated and given normals; the cube it shows covers what VTK draws."""
    pl = plotter()
    grid = pv.ImageData(dimensions=(4, 4, 4), spacing=(0.5, 0.5, 0.5), origin=(-0.75,) * 3)
    unlit(pl, grid.cast_to_unstructured_grid(), (1.0, 1.0, 1.0))
    pl.camera_position = [(3, -4, 2.5), (0, 0, 0), (0, 0, 1)]
    scene = vl.Scene.from_plotter(pl)
    assert scene.meshes[0].n_triangles == 6 * 9 * 2  # the surface only, in triangles
    res = vl.raytrace(pl, [vl.AmbientLight(0.0)], max_depth=0)
    pl.render()
    vtk_mask = pl.screenshot(return_img=True)[..., 0] > 127
    band = binary_dilation(vtk_mask) & ~binary_erosion(vtk_mask)
    assert np.array_equal((res.linear[..., 0] > 0.5)[~band], vtk_mask[~band])


# --- spectrally exact direct light (issue 6) -----------------------------------------
def _spectral_lights():
    return [
        vl.AmbientLight(vl.illuminant("D50").scaled(0.1)),
        vl.PointLight((1, -1, 2), color=vl.blackbody(2700), attenuation=(1, 0.1, 0.02)),
        vl.SpotLight(
            (-1, 0.5, 2.5),
            (0.3, -0.1, -1),
            cutoff=30,
            exponent=4,
            color=vl.illuminant("FL2"),
            intensity=0.7,
        ),  # fmt: skip
    ]


def test_depth0_spectral_material_equals_shade_exact_at_hit_points():
    """A ColorChecker reflectance under a blackbody, a D50 ambient and an FL2 spot: the
    tracer at max_depth 0 gives vislight.shade_exact (exact products, desaturated into
    gamut, as exact_lights feeds them) at the analytic hit points; spectral=False gives
    the componentwise RGB model (vislight.shade), which differs visibly."""
    lights = _spectral_lights()
    mat = vl.Material(0.2, 0.6, 0.4, 24.0, color=vl.reflectance("orange"))
    pl = plotter()
    plane = pv.Plane(i_size=20, j_size=20, i_resolution=3, j_resolution=3)
    vl.set_material(pl.add_mesh(plane), mat)
    pl.camera_position = [(0.5, -3, 2.5), (0, 0, 0), (0, 0, 1)]
    res = vl.raytrace(pl, lights, max_depth=0)
    scene = vl.Scene.from_plotter(pl)
    o, d = scene.camera.rays(W, H)
    p = o + (-o[:, 2] / d[:, 2])[:, None] * d
    n = np.tile([0.0, 0.0, 1.0], (p.shape[0], 1))
    eye = scene.camera.position
    ref = vl.shade_exact(p, n, eye, lights, mat, gamut="desaturate", two_sided=True)
    np.testing.assert_allclose(res.linear.reshape(-1, 3), ref, atol=2e-6)
    rgb = vl.raytrace(pl, lights, max_depth=0, spectral=False)
    np.testing.assert_allclose(
        rgb.linear.reshape(-1, 3), vl.shade(p, n, eye, lights, mat, two_sided=True), atol=2e-6
    )
    assert delta_e_stats(rgb.linear, res.linear)["delta_e_p95"] > 1.0


def test_spectral_products_computed_once_per_material_and_rgb_for_scalars():
    lights = _spectral_lights()
    orange = vl.Material(color=vl.reflectance("orange"))
    pl = plotter()
    for x in (-1.0, 0.0):
        vl.set_material(pl.add_mesh(pv.Sphere(radius=0.4, center=(x, 0, 0))), orange)
    grey = pv.Sphere(radius=0.4, center=(1, 0, 0))
    grey["s"] = grey.points[:, 2]
    vl.set_material(pl.add_mesh(grey, scalars="s"), orange)
    tracer = Tracer(vl.Scene.from_plotter(pl), vl.Lighting(lights))
    a, b, c = tracer.shading
    assert a is b and a[2] and a[1].diffuse.tolist() == [1.0, 1.0, 1.0]
    for light, exact in zip(lights, a[0], strict=True):
        np.testing.assert_allclose(
            exact.matrix, vl.spectral_products(light, orange, gamut="desaturate"), atol=1e-12
        )
    assert not c[2] and c[0] == tuple(lights)  # scalar colours: RGB without a spectrum
    rgb = Tracer(vl.Scene.from_plotter(pl), vl.Lighting(lights), spectral=False)
    assert not any(s[2] for s in rgb.shading)
    with pytest.raises(TypeError, match="spectral"):
        Tracer(vl.Scene.from_plotter(pl), vl.Lighting(lights), spectral="yes")


def test_reflections_spectral_bands_agree_with_exact_products():
    """One reflective material (docs/model.md's k_r is a scalar): the fully spectral tracer
    on the full grid equals the exact-products tracer through shadows and two bounces;
    with 16 bands it stays within a small CIEDE2000."""
    mat = vl.Material(0.1, 0.7, 0.3, 20.0, reflectivity=0.4, color=vl.reflectance("purple"))
    lights = [vl.AmbientLight(vl.illuminant("A").scaled(0.1)),
              vl.PointLight((1, 1, 3), color=vl.illuminant("A"))]  # fmt: skip
    assert all(vl.spectral_products(li, mat).min() >= 0 for li in lights)  # in gamut

    def scene():
        pl = plotter((32, 24), background=(0.2, 0.3, 0.4))
        vl.set_material(pl.add_mesh(pv.Sphere(radius=0.5, theta_resolution=12)), mat)
        floor = pv.Plane(center=(0, 0, -0.5), i_size=3, j_size=3)
        vl.set_material(pl.add_mesh(floor), mat)
        pl.camera_position = [(0, -3, 1.5), (0, 0, -0.2), (0, 0, 1)]
        return pl

    exact = vl.raytrace(scene(), lights, max_depth=2, threads=1)
    assert exact.stats["rays"]["reflection"] > 0 and exact.stats["rays"]["shadow"] > 0
    full = vl.raytrace_spectral(scene(), lights, bands=471, max_depth=2, threads=1)
    np.testing.assert_allclose(full.linear, exact.linear, rtol=1e-9, atol=1e-12)
    coarse = vl.raytrace_spectral(scene(), lights, bands=16, max_depth=2, threads=1)
    assert delta_e_stats(coarse.linear, exact.linear)["delta_e_p95"] < 1.0


@pytest.mark.parametrize("model", ["phong", "blinn-phong"])
def test_local_shading_equals_reference_terms_for_every_light_kind(model):
    """The tracer's fused local shading against vislight.shade_terms (primary rays:
    the camera's eye or view direction) and against shade_terms without specular plus
    specular_per_view (secondary rays, v = -d), with scalar colours and two-sided
    lighting, at random points and normals (some facing away, some zero)."""
    lights = [
        vl.AmbientLight(0.15),
        vl.PointLight((1, -1, 2), attenuation=(1, 0.1, 0.05), color=(1.0, 0.9, 0.8)),
        vl.SpotLight((-1, 0.5, 2.5), (0.3, -0.1, -1), cutoff=40, exponent=6, intensity=0.7),
        vl.DistantLight((0.2, 0.4, -1), intensity=0.4, specular=(0.5, 0.2, 0.9)),
    ]
    mat = vl.Material(0.2, 0.6, 0.5, 24.0, color=(0.3, 0.6, 0.9))
    rng = np.random.default_rng(3)
    p = rng.normal(size=(4000, 3)) * 0.5
    n = rng.normal(size=(4000, 3))
    n[:50] = 0.0
    d = rng.normal(size=(4000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    colors = rng.random((4000, 3))
    for parallel in (False, True):
        pl = plotter((16, 12))
        pl.add_mesh(pv.Sphere())
        pl.camera_position = [(0.5, -3, 2.5), (0, 0, 0), (0, 0, 1)]
        pl.camera.parallel_projection = parallel
        lighting = vl.Lighting(lights, model=model, two_sided=True)
        tracer = Tracer(vl.Scene.from_plotter(pl), lighting, shadows=False)
        cam = tracer.scene.camera
        kw = dict(model=model, two_sided=True)
        view = {"view_direction": cam.direction} if parallel else {}
        eye = None if parallel else cam.position
        counts = _Counts.new(False)
        for c in (None, colors):
            got = tracer._local(p, n.copy(), n, d, tracer.lights, mat, c, True, counts)
            ref = vl.shade(p, n, eye, lights, mat, colors=c, **view, **kw)
            np.testing.assert_allclose(got, ref, rtol=1e-10, atol=1e-12)
        got = tracer._local(p, n.copy(), n, d, tracer.lights, mat, colors, False, counts)
        # Secondary rays: the viewer is the ray's origin; two-sided flips n towards -d.
        nf = n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
        nf[np.einsum("ij,ij->i", nf, -d) < 0] *= -1.0
        ref = vl.shade(p, nf, (0, 0, 0), lights, mat.replace(specular=0.0), colors=colors,
                       model=model)  # fmt: skip
        ref += specular_per_view(p, nf, -d, lights, mat, model=model)
        np.testing.assert_allclose(got, ref, rtol=1e-10, atol=1e-12)


# --- shadow terminator (Hanika 2021) ---------------------------------------------------
def _coarse_sphere_scene(resolution):
    pl = plotter()
    kw = (
        {}
        if resolution is None
        else {"theta_resolution": resolution, "phi_resolution": resolution}
    )
    vl.set_material(pl.add_mesh(pv.Sphere(**kw), smooth_shading=True), vl.Material.preset("gold"))
    pl.camera_position = [(0, -3, 0), (0, 0, 0), (0, 0, 1)]
    return pl


@pytest.mark.parametrize("resolution", [None, 16])
@pytest.mark.parametrize(
    "light",
    [vl.DistantLight((1.0, 0.6, 0.3)), vl.PointLight((-6.0, -3.6, -1.8))],
    ids=["distant", "point"],
)
def test_shadow_boundary_on_a_smooth_sphere_follows_the_shading_terminator(
    monkeypatch, resolution, light
):
    """One light and a convex sphere: self-shadowing may only darken points with
    n.l <= 0, which the shading already leaves unlit, so shadows on and off agree. From
    the flat triangle (no correction) the rays of the points with n.l > 0 > n_g.l run
    into the sphere: a staircase of dark triangles along the terminator."""
    import vislight.renderers.raytrace.options as rt

    lighting = vl.Lighting([vl.AmbientLight(0.2), light], two_sided=False)
    pl = _coarse_sphere_scene(resolution)
    off = vl.raytrace(pl, lighting, max_depth=0, shadows=False).linear
    on = vl.raytrace(pl, lighting, max_depth=0).linear
    assert np.abs(on - off).max() < 1e-12
    monkeypatch.setattr(rt, "TERMINATOR", False)
    before = vl.raytrace(pl, lighting, max_depth=0).linear
    assert np.count_nonzero(np.abs(before - off).max(-1) > 1 / 255) > 20


def test_terminator_correction_keeps_real_shadows_and_spares_flat_meshes(monkeypatch):
    """A small sphere still shadows a big smooth one; flat-shaded meshes and planes with
    one normal are traced from the hit point exactly as before."""
    import vislight.renderers.raytrace.options as rt

    light = vl.DistantLight((-1.0, 1.0, 0.0))  # from +x, -y
    lighting = vl.Lighting([vl.AmbientLight(0.2), light], two_sided=False)
    pl = _coarse_sphere_scene(24)
    vl.set_material(
        pl.add_mesh(pv.Sphere(radius=0.15, center=(0.8, -0.8, 0.0)), smooth_shading=True),
        vl.Material.preset("gold"),
    )
    pl.camera_position = [(0, -4, 0), (0, 0, 0), (0, 0, 1)]
    on = vl.raytrace(pl, lighting, max_depth=0).linear
    off = vl.raytrace(pl, lighting, max_depth=0, shadows=False).linear
    shadowed = np.abs(on - off).max(-1) > 0.05
    assert np.count_nonzero(shadowed) > 30
    # Flat interpolation and a floor: the same image with and without the correction.
    flat = vl.Lighting([vl.AmbientLight(0.2), light], interpolation="flat", two_sided=False)
    pl.add_mesh(pv.Plane(center=(0, 0, -0.6), i_size=4, j_size=4, i_resolution=8))
    scene = vl.Scene.from_plotter(pl)
    images = {}
    for corrected in (True, False):
        monkeypatch.setattr(rt, "TERMINATOR", corrected)
        images[corrected] = vl.raytrace(pl, flat, max_depth=0).linear
        geo = Tracer(scene, lighting).geometry
        assert geo.curved == [True, True, False]
    np.testing.assert_array_equal(images[True], images[False])


def test_shadow_origins_project_onto_the_corner_tangent_planes():
    """P' = P + sum_X w_X t_X, t_X = (P - X) - min(0, (P - X).n_X) n_X (Hanika 2021)."""
    pl = plotter((8, 6))
    pl.add_mesh(pv.Sphere(radius=1.0, theta_resolution=12, phi_resolution=12), smooth_shading=True)
    geo = Tracer(vl.Scene.from_plotter(pl), vl.Lighting([vl.DistantLight((0, 0, -1))])).geometry
    rng = np.random.default_rng(3)
    prim = rng.integers(0, geo.tris.shape[0], 2000)
    u, v = rng.random(2000), rng.random(2000)
    out = u + v > 1
    u[out], v[out] = 1 - u[out], 1 - v[out]
    p, _, _ = geo.hit_data(prim, u[:, None], v[:, None], smooth=False)
    got = geo.shadow_origins(p, prim, u, v)
    # The formula as written, term by term.
    x = geo.points[geo.tris[prim]]
    nx = geo.vnormals[geo.tris[prim]]
    d = p[:, None, :] - x
    t = d - np.minimum(np.einsum("ijk,ijk->ij", d, nx), 0.0)[..., None] * nx
    w = np.column_stack([1 - u - v, u, v])
    np.testing.assert_allclose(got, p + np.einsum("ij,ijk->ik", w, t), atol=1e-12)
    # On a unit sphere (radial normals) P' is lifted outwards, off the chord, and no
    # farther than the tangent planes reach within an edge e of their corner.
    r0, r1 = np.linalg.norm(p - geo.center, axis=1), np.linalg.norm(got - geo.center, axis=1)
    inner = (u > 0.05) & (v > 0.05) & (u + v < 0.95)
    assert np.all(r1[inner] > r0[inner] + 1e-4)
    e = np.linalg.norm(x - np.roll(x, 1, axis=1), axis=2).max(1)
    assert np.all(r1 <= np.sqrt(1.0 + e**2))
    # Corners stay put; normals flipped to face a viewer inside: no lift (concave side).
    corner = geo.shadow_origins(x[:, 1], prim, np.ones(2000), np.zeros(2000))
    np.testing.assert_allclose(corner, x[:, 1], atol=1e-12)
    flipped = geo.shadow_origins(p, prim, u, v, np.ones(2000, bool))
    np.testing.assert_allclose(flipped, p, atol=1e-12)


def test_terminator_with_two_sided_lighting_leaves_only_silhouette_pixels(monkeypatch):
    """The issue's scene (two-sided, a spot light, 2 bounces): with the correction, shadows
    on and off differ only within 2 px of the silhouette, where an interpolated normal
    facing away from the viewer is flipped (lit from behind the sphere, and shadowed by
    it); without it, along the terminator too."""
    import vislight.renderers.raytrace.options as rt

    pl = plotter()
    vl.set_material(pl.add_mesh(pv.Sphere(), smooth_shading=True), vl.Material.preset("gold"))
    lighting = vl.Lighting(
        [vl.AmbientLight(0.2), vl.SpotLight((0, -2, 3), (0, 1, -1.5), cutoff=25)]
    )
    off = vl.raytrace(pl, lighting, max_depth=2, shadows=False, alpha=True).linear
    covered = off[..., 3] > 0
    band = covered & ~binary_erosion(covered, iterations=2)
    interior = {}
    for corrected in (True, False):
        monkeypatch.setattr(rt, "TERMINATOR", corrected)
        on = vl.raytrace(pl, lighting, max_depth=2, alpha=True).linear
        differ = np.abs(on - off)[..., :3].max(-1) > 1 / 255
        interior[corrected] = int(np.count_nonzero(differ & ~band))
    assert interior[True] == 0
    assert interior[False] > 20


def _floor_and_lights(pl, parallel: bool) -> list:
    """A mirror floor and the camera of the kernel scenes, and their three shadow-casting
    light kinds (one attenuated with shadow_strength < 1) with an ambient light."""
    vl.set_material(
        pl.add_mesh(pv.Plane(i_size=8, j_size=8).translate((0, 0, -1))),
        vl.Material(0.2, 0.6, 0.1, 10, reflectivity=0.5),
    )
    pl.camera_position = [(1, -5, 3), (0.5, 0, 0), (0, 0, 1)]
    if parallel:
        pl.enable_parallel_projection()
    return [
        vl.AmbientLight(0.1),
        vl.SpotLight((2, -2, 4), (-2, 2, -4), cutoff=30, shadows=True),
        vl.DistantLight((-1, -1, -1), shadows=True),
        vl.PointLight((-2, 1, 3), attenuation=(1, 0.1, 0.01), shadow_strength=0.6),
    ]


def _kernel_scene(two_sided: bool, parallel: bool):
    """Smooth and flat meshes, a glass and a translucent one, a mirror floor, three
    shadow-casting light kinds (one with shadow_strength < 1): every compiled pass."""
    pl = plotter((64, 48))
    vl.set_material(
        pl.add_mesh(pv.Sphere(theta_resolution=24, phi_resolution=24)),
        vl.Material(0.1, 0.6, 0.4, 20, color=(0.2, 0.5, 0.9), transmission=0.5, ior=1.5),
    )
    vl.set_material(pl.add_mesh(pv.Box().translate((1.5, 0, 0))), vl.Material(opacity=0.5))
    vl.set_material(
        pl.add_mesh(pv.Sphere(theta_resolution=16, phi_resolution=16).translate((-1.5, 0, 0))),
        vl.Material(0.2, 0.6, 0.3, 10, reflectivity=0.3),
    )
    return pl, vl.Lighting(_floor_and_lights(pl, parallel), two_sided=two_sided)


@pytest.mark.parametrize(("two_sided", "parallel"), [(False, False), (True, False), (False, True)])
def test_compiled_passes_equal_their_numpy_form(monkeypatch, two_sided, parallel):
    """The tracer's compiled passes (camera rays, hit data, shadow rays with the
    terminator correction, mirror rays, accumulation) give the image of their numpy
    form (``VISLIGHT_NO_NUMBA=1``): the same arithmetic, to rounding."""
    pl, lighting = _kernel_scene(two_sided, parallel)
    images, stats, rays = [], [], []
    # the compiled form casts shadow rays inside its pass, or into buffers when recording
    runs = [("0", 1, True), ("0", 2, True), ("1", 1, True), ("1", 2, True)]
    runs += [("0", 1, False), ("0", 2, False)]
    for numpy_form, threads, record in runs:
        monkeypatch.setenv("VISLIGHT_NO_NUMBA", numpy_form)
        res = vl.raytrace(
            pl, lighting, max_depth=3, threads=threads, alpha=True, record_rays=record
        )
        images.append(res.linear)
        stats.append((res.stats["rays"], res.stats["shadow_skipped"]))
        rays.append(res.rays)
    assert images[0][..., 3].mean() > 0.5 and images[0][..., :3].max() > 0.1
    for img, st in zip(images[1:], stats[1:], strict=True):
        np.testing.assert_allclose(img, images[0], rtol=0, atol=1e-12)
        assert st == stats[0]
    # the very rays: shadow rays (origins, directions, lengths) and secondary rays
    for batches in (rays[2],):  # threads=1 of each form: the same batches in order
        assert [b[0] for b in batches] == [b[0] for b in rays[0]]
        for got, want in zip(batches, rays[0], strict=True):
            np.testing.assert_allclose(got[1], want[1], rtol=0, atol=1e-6)
            np.testing.assert_allclose(got[2], want[2], rtol=0, atol=1e-6)
            if want[3] is not None:
                np.testing.assert_allclose(got[3], want[3], rtol=1e-6, atol=1e-6)
    assert stats[0][0]["shadow"] > 0 and stats[0][0]["reflection"] > 0
    assert stats[0][0]["refraction"] > 0 and stats[0][0]["transparency"] > 0


def _one_pass_scene(two_sided: bool, parallel: bool):
    """What the one-pass frame traces: a smooth (curved: terminator-corrected) mirror
    sphere, a flat box, a mirror floor (paths of two bounces), three shadow-casting light
    kinds (one attenuated with shadow_strength < 1) and one that casts none."""
    pl = plotter((64, 48), background=(0.1, 0.2, 0.3))
    vl.set_material(
        pl.add_mesh(pv.Sphere(theta_resolution=24, phi_resolution=24), smooth_shading=True),
        vl.Material(0.1, 0.6, 0.4, 20, color=(0.2, 0.5, 0.9), reflectivity=0.3),
    )
    vl.set_material(pl.add_mesh(pv.Box().translate((1.5, 0, 0))), vl.Material(0.2, 0.5, 0.3, 8))
    lights = [*_floor_and_lights(pl, parallel), vl.PointLight((0, -4, 1), intensity=0.3,
                                                              shadows=False)]  # fmt: skip
    return pl, vl.Lighting(lights, two_sided=two_sided, model="blinn-phong")


@pytest.mark.parametrize(
    ("two_sided", "parallel", "samples"), [(False, False, 1), (True, False, 1), (False, True, 4)]
)
def test_one_pass_frame_is_the_wavefront_image(monkeypatch, two_sided, parallel, samples):
    """The one-pass frame (camera ray, hit, shadow rays, shading and mirror rays per pixel,
    no arrays between) gives the wavefront's image bit for bit, on one thread and two,
    and its numpy form's to 1e-12, with the same ray counts."""
    import vislight.renderers.raytrace.options as tracer_module

    pl, lighting = _one_pass_scene(two_sided, parallel)
    kw = dict(max_depth=2, alpha=True, samples=samples)
    runs = {}
    for name, fused, numpy_form, threads in [
        ("fused_1", True, "0", 1), ("fused_2", True, "0", 2),
        ("wavefront", False, "0", 2), ("numpy", True, "1", 2),
    ]:  # fmt: skip
        monkeypatch.setattr(tracer_module, "FUSED", fused)
        monkeypatch.setenv("VISLIGHT_NO_NUMBA", numpy_form)
        runs[name] = vl.raytrace(pl, lighting, threads=threads, **kw)
    assert "frame" in runs["fused_1"].stats["seconds"]  # the one pass traced it
    assert "frame" not in runs["wavefront"].stats["seconds"]
    want = runs["wavefront"]
    assert want.linear[..., 3].mean() > 0.5 and want.stats["rays"]["reflection"] > 0
    assert want.stats["rays"]["shadow"] > 0 and want.stats["shadow_skipped"] > 0
    for name in ("fused_1", "fused_2"):
        np.testing.assert_array_equal(runs[name].linear, want.linear)
    np.testing.assert_allclose(runs["numpy"].linear, want.linear, rtol=0, atol=1e-12)
    for res in runs.values():
        for key in ("rays", "shadow_skipped", "max_weight"):
            assert res.stats[key] == want.stats[key], key


@pytest.mark.parametrize("samples", [1, 3])
def test_the_one_pass_frame_writes_every_pixel_of_its_first_sample(monkeypatch, samples):
    """The frame's first sample writes its pixels (it reads nothing from the image, which
    starts unset): arrays that start as NaN give the image that zeros give, bit for bit."""
    import vislight.renderers.raytrace.integrator as integrator
    import vislight.renderers.raytrace.options as tracer_module

    pl, lighting = _one_pass_scene(False, False)
    kw = dict(max_depth=2, alpha=True, samples=samples)
    monkeypatch.setattr(tracer_module, "FUSED", True)
    started: list = []

    class _Numpy:  # numpy, whose empty() arrays start as NaN
        def __getattr__(self, name):
            return getattr(np, name)

        @staticmethod
        def empty(shape, *args, **kwargs):
            if args or kwargs:  # the wavefront's index arrays
                return np.empty(shape, *args, **kwargs)
            started.append(shape)  # the image's float64 arrays
            return np.full(shape, np.nan)

    monkeypatch.setattr(integrator, "np", _Numpy())
    unset = vl.raytrace(pl, lighting, **kw)
    assert len(started) == 2  # the colour and the coverage
    monkeypatch.setattr(tracer_module, "FUSED", False)  # the wavefront, from zeros
    want = vl.raytrace(pl, lighting, **kw)
    assert "frame" in unset.stats["seconds"] and "frame" not in want.stats["seconds"]
    assert np.isfinite(unset.linear).all()
    np.testing.assert_array_equal(unset.linear, want.linear)


def _scalar_colour_scene(parallel: bool):
    """The one-pass frame's scalar colours: point scalars through VTK's colour texture
    (a colormap with below-, above-range and NaN colours, on a smooth mirror sphere; a
    log-scaled table), cell scalars, direct RGB colours per point and point scalars
    coloured per vertex, on the mirror floor under the kernel scenes' lights."""
    pl = plotter((64, 48), background=(0.1, 0.2, 0.3))
    ball = pv.Sphere(theta_resolution=24, phi_resolution=24)
    h = ball.points[:, 2].copy()
    h[::17] = np.nan
    ball["h"] = h
    vl.set_material(
        pl.add_mesh(ball, scalars="h", clim=[-0.3, 0.3], below_color="red", above_color="blue",
                    nan_color="magenta", cmap="viridis", smooth_shading=True,
                    show_scalar_bar=False),
        vl.Material(0.2, 0.6, 0.4, 20, reflectivity=0.3),
    )  # fmt: skip
    box = pv.Box(bounds=(1.1, 2.1, -0.5, 0.5, -1.0, 0.0)).triangulate()
    box.cell_data["c"] = np.arange(box.n_cells, dtype=float)
    pl.add_mesh(box, scalars="c", cmap="plasma", show_scalar_bar=False)

    def facing(center):  # a plane turned to the camera
        plane = pv.Plane(center=center, i_size=1.0, j_size=1.0, i_resolution=6, j_resolution=6)
        return plane.rotate_x(50, point=center)

    log = facing((-1.4, 0.3, 0.0))
    log["v"] = 10.0 ** (3 * (log.points[:, 0] + 1.9))
    pl.add_mesh(log, scalars="v", log_scale=True, cmap="coolwarm", show_scalar_bar=False)
    rgb = facing((0.3, 1.3, 0.6))
    rgb["rgb"] = (np.abs(rgb.points) * 300 % 255).astype(np.uint8)
    pl.add_mesh(rgb, scalars="rgb", rgb=True, smooth_shading=True)
    tilt = facing((1.6, 1.3, 0.6))
    tilt["x"] = tilt.points[:, 0]
    pl.add_mesh(tilt, scalars="x", interpolate_before_map=False, show_scalar_bar=False)
    lights = _floor_and_lights(pl, parallel)
    return pl, vl.Lighting(lights, model="blinn-phong")


@pytest.mark.parametrize("parallel", [False, True])
def test_one_pass_frame_of_scalar_colours_is_the_wavefront_image(monkeypatch, parallel):
    """Scalar colours in the one-pass frame (VTK's colour texture at the interpolated
    coordinates, nearest, its below-, above-range and NaN texels and a log scale; colours
    per point interpolated; colours per cell), primary and mirrored hits: the
    wavefront's image bit for bit, on one thread and two, its numpy form's to 1e-12."""
    import vislight.renderers.raytrace.options as tracer_module
    from vislight.renderers.raytrace.frame import _color_mode

    pl, lighting = _scalar_colour_scene(parallel)
    meshes = vl.Scene.from_plotter(pl).meshes
    assert {_color_mode(m) for m in meshes} == {0, 1, 2, 3}  # none left to the wavefront
    kw = dict(max_depth=2, alpha=True)
    runs = {}
    for name, fused, numpy_form, threads in [
        ("fused_1", True, "0", 1), ("fused_2", True, "0", 2),
        ("wavefront", False, "0", 2), ("numpy", True, "1", 2),
    ]:  # fmt: skip
        monkeypatch.setattr(tracer_module, "FUSED", fused)
        monkeypatch.setenv("VISLIGHT_NO_NUMBA", numpy_form)
        runs[name] = vl.raytrace(pl, lighting, threads=threads, **kw)
    pl.close()
    assert "frame" in runs["fused_1"].stats["seconds"]  # the one pass traced it
    assert "frame" not in runs["wavefront"].stats["seconds"]
    want = runs["wavefront"]
    assert want.stats["rays"]["reflection"] > 0 and want.stats["rays"]["shadow"] > 0
    # the colours differ: red, blue and magenta texels and the tables' colours are seen
    colours = np.unique(np.round(want.linear[..., :3].reshape(-1, 3), 2), axis=0)
    assert colours.shape[0] > 500
    for name in ("fused_1", "fused_2"):
        np.testing.assert_array_equal(runs[name].linear, want.linear)
    np.testing.assert_allclose(runs["numpy"].linear, want.linear, rtol=0, atol=1e-12)
    for res in runs.values():
        for key in ("rays", "shadow_skipped", "max_weight"):
            assert res.stats[key] == want.stats[key], key


def test_scalars_the_lookup_table_maps_at_each_hit_take_the_wavefront():
    """Point scalars interpolated before mapping where VTK colours by no texture (the
    lookup table's own call at each hit): the wavefront traces."""
    from vislight.plots.scene import SceneMesh
    from vislight.renderers.raytrace.frame import _color_mode

    tri = (np.zeros((3, 3)), np.array([[0, 1, 2]]), np.zeros((3, 3)), np.zeros((1, 3)))
    mesh = SceneMesh(*tri, vl.Material(), point_colors=np.zeros((3, 3)),
                     point_scalars=np.zeros(3))  # fmt: skip
    assert _color_mode(mesh) is None
    assert _color_mode(SceneMesh(*tri, vl.Material(), cell_colors=np.zeros((1, 3)))) == 3


def test_scenes_the_one_pass_frame_does_not_trace_take_the_wavefront():
    """Glass and translucency (several rays per path): the wavefront traces."""
    pl, lighting = _kernel_scene(False, False)  # a glass and a translucent mesh
    assert "frame" not in vl.raytrace(pl, lighting, max_depth=1).stats["seconds"]


def test_one_pass_frame_of_a_tile_or_in_steps_is_that_of_the_whole_image():
    """The one-pass frame traces square tiles clipped to the pixels asked for: a tile of
    the image (``tile=``) and the image traced in steps (with a progress bar) are the
    whole image's pixels bit for bit."""
    pl, lighting = _one_pass_scene(False, False)
    pl.window_size = [100, 70]  # rows that tiles and steps cut in the middle
    tracer = Tracer(vl.Scene.from_plotter(pl), lighting, max_depth=2)
    whole = tracer.render(alpha=True, progress=False)
    assert "frame" in whole.stats["seconds"]
    flat = whole.linear.reshape(-1, 4)
    for k in range(3):
        part = tracer.render(alpha=True, progress=False, tile=(k, 3), chunk=1024)
        a, b = part.stats["tile"]
        assert 0 < a < 7000 or k == 0
        np.testing.assert_array_equal(part.linear, flat[a:b])
    stepped = tracer.render(alpha=True, progress=True)
    np.testing.assert_array_equal(stepped.linear, whole.linear)
