"""Taking over the plots PyVista users already have (issue 10).

PyVista's lighting gallery (``examples/04-lights``: beam shape, light types, light kit and
three lights, mesh lighting properties, attenuation, light actors) rebuilt with built-in
meshes only. Each plot is taken over with ``Lighting.from_plotter`` and applied with each
GL backend; the picture must stay VTK's own: p99 of the per-channel difference over the
covered pixels within 2/255, wherever VTK follows the model (the lone headlight's
``pow(n.z)`` specular is the measured exception, docs/vtk-differences.md).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.core.lights import camera_light_matrix
from vislight.plots.conversion import from_pyvista, has_shadows

SIZE = (200, 150)
TOL = 2.0  # 8-bit steps
BACKENDS = ("vtk", "shader")


def plotter(lighting="light kit", size=SIZE):
    pl = pv.Plotter(off_screen=True, window_size=size, lighting=lighting)
    pl.ren_win.SetMultiSamples(0)
    pl.set_background((0.1, 0.1, 0.1))
    return pl


def shot(pl):
    pl.render()
    return pl.screenshot(return_img=True)[..., :3].astype(np.float64)


def covered(pl):
    depth = pl.get_image_depth(fill_value=np.nan)
    return ~np.isnan(depth)


def errors(a, b, mask):
    d = np.abs(a - b)[mask]
    return float(np.percentile(d, 99)), float(d.max())


# --- PyVista's lighting gallery, built-in meshes only --------------------------------
def hemispheres(pl, centers, rotate=()):
    for i, c in enumerate(centers):
        hemi = pv.Sphere().clip()
        if i in rotate:
            hemi = hemi.rotate_z(180)
        pl.add_mesh(hemi.translate(c), color="cyan", smooth_shading=True)


def beam_directional():
    pl = plotter("none")
    hemispheres(pl, [(-1, 0, 0), (1, 0, 0)], rotate=(1,))
    pl.add_light(pv.Light(position=(0, 0, 0), focal_point=(-1, 0, 0)))
    return pl


def beam_positional():
    pl = plotter("none")
    hemispheres(pl, [(-1, 0, 0), (1, 0, 0)], rotate=(1,))
    light = pv.Light(position=(0, 0, 0), focal_point=(-1, 0, 0))
    light.positional = True
    light.cone_angle = 90
    pl.add_light(light)
    pl.camera_position = [(0.5, -4, 3), (0, 0, 0), (0, 0, 1)]
    return pl


def beam_spot_and_point():
    pl = plotter("none")
    hemispheres(pl, [(0, 0, 0), (0, 1.5, 0)])
    for y, cone in ((0.0, 90.0), (1.5, 89.9)):
        light = pv.Light(position=(0, y, 0), focal_point=(-1, y, 0))
        light.positional = True
        light.cone_angle = cone
        light.attenuation_values = (0, 0, 2)
        pl.add_light(light)
    pl.camera_position = [(-5, 0.75, 2), (0, 0.75, 0), (0, 0, 1)]
    return pl


def beam_exponents():
    pl = plotter("none")
    centers = [(0, 0, 0), (0, 1.5, 0), (0, 0.75, 1.5 * 3**0.5 / 2)]
    hemispheres(pl, centers)
    for center, exponent in zip(centers, [1, 0.3, 5], strict=True):
        light = pv.Light(position=center, focal_point=(center[0] - 1, *center[1:]))
        light.positional = True
        light.cone_angle = 89.9
        light.exponent = exponent
        light.attenuation_values = (0, 0, 2)
        pl.add_light(light)
    pl.camera_position = [(-5, 0.75, 0.6), (0, 0.75, 0.6), (0, 0, 1)]
    return pl


def tan_blob(pl, specular=0.0):
    """The gallery's bunny, built in: a bumpy smooth sphere."""
    mesh = pv.ParametricRandomHills(random_seed=3, number_of_hills=12).scale(0.12)
    pl.add_mesh(pv.Sphere(radius=0.6, center=(0, 0, 0.4), theta_resolution=40), color="tan",
                smooth_shading=True, specular=specular, specular_power=30)  # fmt: skip
    pl.add_mesh(mesh, color="tan", smooth_shading=True, specular=specular)
    pl.camera_position = [(1.5, -3, 2), (0, 0, 0.2), (0, 0, 1)]
    return pl


def headlight(specular=0.0):
    pl = plotter("none")
    light = pv.Light(light_type="headlight")
    light.position, light.focal_point = (1, 2, 3), (4, 5, 6)  # meaningless for a headlight
    pl.add_light(light)
    return tan_blob(pl, specular)


def camera_light():
    pl = plotter("none")
    pl.add_light(pv.Light(position=(1, 0, 0), light_type="camera light"))
    return tan_blob(pl, 0.3)


def scene_light():
    pl = plotter("none")
    pl.add_light(pv.Light(position=(0, 1, 0), light_type="scene light"))
    return tan_blob(pl, 0.3)


def flat_and_smooth(lighting):
    pl = plotter(lighting)
    pl.add_mesh(pv.Sphere(radius=0.5, center=(-0.7, 0, 0)), color="tan", smooth_shading=True,
                specular=0.5, specular_power=20, ambient=0.2)  # fmt: skip
    pl.add_mesh(pv.Cube(center=(0.7, 0, 0)), color="lightblue", specular=0.3, ambient=0.3)
    pl.camera_position = [(1, 2, 4), (0, 0, 0), (0, 1, 0)]
    return pl


def light_kit():
    return flat_and_smooth("light kit")


def three_lights():
    return flat_and_smooth("three lights")


def mesh_properties():
    """Spheres with rising ambient, diffuse, specular and specular power, and an unlit mesh
    with edges (the gallery's 'lighting properties' and 'disabling mesh lighting')."""
    pl = plotter()
    for i, value in enumerate(np.linspace(0, 1, 4)):
        pl.add_mesh(pv.Sphere(radius=0.4, center=(i, 0, 0)), color="orange",
                    smooth_shading=True, ambient=value, diffuse=1 - 0.5 * value)  # fmt: skip
        pl.add_mesh(pv.Sphere(radius=0.4, center=(i, 1, 0)), color="orange",
                    smooth_shading=True, specular=value, specular_power=5 + 30 * value,
                    )  # fmt: skip
    pl.add_mesh(pv.Cone(center=(1.5, 2, 0)), color="brown", show_edges=True, lighting=False)
    pl.camera_position = [(1.5, 1, 5), (1.5, 1, 0), (0, 1, 0)]
    return pl


def attenuation_billboard(x=0.1, z=2.0):
    pl = plotter("none")
    pl.add_mesh(pv.Plane(direction=(1, 0, 0), i_size=6, j_size=6, i_resolution=30,
                         j_resolution=30), color="white")  # fmt: skip
    for values, offset in zip([(1, 0, 0), (0, 2, 0), (0, 0, 2)], [-2, 0, 2], strict=True):
        light = pv.Light(position=(x, offset, z), focal_point=(x, offset, z - 1), color="cyan")
        light.positional = True
        light.cone_angle = 20
        light.intensity = 15
        light.attenuation_values = values
        pl.add_light(light)
    pl.view_yz()
    return pl


def attenuation_far():
    return attenuation_billboard(0.5, 3.0)


def attenuation_screens():
    pl = plotter("none")
    for values, light_x in zip([(2, 0, 0), (0, 2, 0), (0, 0, 2)], [-6, 0, 6], strict=True):
        for plane_y in (2, 5, 10):
            screen = pv.Plane(center=(light_x, plane_y, 0), direction=(0, 1, 0), i_size=5,
                              j_size=5)  # fmt: skip
            pl.add_mesh(screen, color="white")
        light = pv.Light(position=(light_x, 0, 0), focal_point=(light_x, 1, 0), color="cyan")
        light.positional = True
        light.cone_angle = 15
        light.intensity = 5
        light.attenuation_values = values
        light.show_actor()
        pl.add_light(light)
    pl.view_vector((1, -2, 2))
    return pl


def light_actors():
    pl = plotter("none")
    pl.add_mesh(pv.Plane(i_size=4, j_size=4, i_resolution=20, j_resolution=20), color="white")
    rot120 = np.array([[-0.5, -(3**0.5) / 2, 0], [3**0.5 / 2, -0.5, 0], [0, 0, 1]])
    position, focus = np.array([-1.5, -1.5, 3.0]), np.array([-0.5, -0.5, 0.0])
    for color in ("red", "lime", "blue"):
        position, focus = rot120 @ position, rot120 @ focus
        light = pv.Light(position=position, focal_point=focus, color=color)
        light.positional = True
        light.cone_angle = 15
        light.show_actor()
        pl.add_light(light)
    pl.camera_position = [(0, -6, 6), (0, 0, 0), (0, 0, 1)]
    return pl


def ufo(shadows=True):
    """The light-actor gallery's first plot: a spotlight over a body on a floor."""
    pl = plotter("none")
    pl.add_mesh(pv.Sphere(radius=1.5, center=(0, 0, 1.5)), color="white", smooth_shading=True)
    pl.add_mesh(pv.Plane(i_size=30, j_size=25, i_resolution=30, j_resolution=25),
                color="green")  # fmt: skip
    light = pv.Light(position=(0, 0, 10), focal_point=(0, 0, 0), color="white")
    light.positional = True
    light.cone_angle = 40
    light.exponent = 10
    light.intensity = 3
    light.show_actor()
    pl.add_light(light)
    if shadows:
        pl.enable_shadows()
    pl.camera_position = [(28, 30, 22), (0.77, 0, -0.44), (0, 0, 1)]
    return pl


def scalar_hills():
    """Not in the lighting gallery, but in most plots: a surface coloured by scalars."""
    pl = plotter()
    hills = pv.ParametricRandomHills(random_seed=1).elevation()
    pl.add_mesh(hills, cmap="viridis", smooth_shading=True, ambient=0.3, specular=0.4,
                specular_power=30, show_scalar_bar=False)  # fmt: skip
    pl.camera_position = [(30, -40, 35), (0, 0, 1), (0, 0, 1)]
    return pl


GALLERY = {
    "beam-directional": beam_directional,
    "beam-positional": beam_positional,
    "beam-spot-and-point": beam_spot_and_point,
    "beam-exponents": beam_exponents,
    "headlight-diffuse": headlight,
    "camera-light": camera_light,
    "scene-light": scene_light,
    "light-kit": light_kit,
    "three-lights": three_lights,
    "mesh-properties": mesh_properties,
    "attenuation": attenuation_billboard,
    "attenuation-far": attenuation_far,
    "attenuation-screens": attenuation_screens,
    "light-actors": light_actors,
    "light-actors-ufo": lambda: ufo(shadows=False),
    "scalar-colours": scalar_hills,
}


def takeover(build, backend):
    """VTK's own image, the taken-over image, the covered pixels and the lighting."""
    pl = build()
    ref = shot(pl)
    mask = covered(pl)
    lighting = vl.Lighting.from_plotter(pl)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        lighting.apply(pl, backend=backend)
        img = shot(pl)
    return pl, ref, img, mask, lighting, caught


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("case", list(GALLERY))
def test_gallery_plot_is_unchanged_by_the_takeover(case, backend):
    pl, ref, img, mask, lighting, _ = takeover(GALLERY[case], backend)
    assert mask.sum() > 1000, "the plot must show its meshes"
    assert np.abs(ref[mask] - 25.5).max() > 30, "VTK's picture must be lit, not blank"
    p99, worst = errors(ref, img, mask)
    assert p99 <= TOL, (case, backend, p99, worst)
    # the takeover is really in place: VTK's lights are vislight's now
    assert isinstance(lighting.lights[0], vl.AmbientLight)
    assert lighting.applied_to(pl) is not None
    if backend == "shader":
        assert lighting.applied_to(pl).shaded_actors()
    pl.close()


def test_shadows_of_the_ufo_are_kept_by_the_vtk_backend():
    pl, ref, img, mask, lighting, _ = takeover(ufo, "vtk")
    assert has_shadows(pl.renderer)
    spot = lighting.lights[1]
    assert spot.shadows and spot.shadow_strength == 1.0  # enable_shadows: lights cast them
    p99, worst = errors(ref, img, mask)
    assert p99 <= TOL, (p99, worst)
    plain = ufo(shadows=False)
    assert np.abs(shot(plain) - ref)[mask].max() > 50  # the shadow is in the picture
    plain.close()
    pl.close()


def test_lone_headlight_vtk_backend_keeps_vtks_approximation():
    """VTK draws a lone headlight's specular as pow(n.z, alpha): the vtk backend keeps it
    (a headlight-type vtkLight), the shader backend draws the model's (r.v)^alpha."""
    build = lambda: headlight(specular=0.6)  # noqa: E731
    pl, ref, img, mask, lighting, caught = takeover(build, "vtk")
    assert pl.renderer.GetLights().GetItemAsObject(0).LightTypeIsHeadlight()
    assert errors(ref, img, mask)[0] <= TOL
    assert any("lone headlight" in str(w.message) for w in caught)
    pl.close()
    pl, ref, img, mask, _, _ = takeover(build, "shader")
    p99, worst = errors(ref, img, mask)
    assert p99 > TOL  # measured in docs/vtk-differences.md
    pl.close()
    # the difference is all in the specular term: without it both agree
    pl, ref, img, mask, _, _ = takeover(headlight, "shader")
    assert errors(ref, img, mask)[0] <= TOL
    pl.close()


# --- conversion of single lights ------------------------------------------------------
def test_from_pyvista_follows_what_vtk_draws():
    light = pv.Light(position=(1, 2, 3), focal_point=(1, 2, 0), color=(1.0, 0.5, 0.25, 0.5),
                     positional=True, cone_angle=25, exponent=3, intensity=2,
                     shadow_attenuation=0.4, attenuation_values=(0.5, 0.1, 0.01))  # fmt: skip
    light.specular_color = "blue"  # VTK uses the diffuse colour for both terms
    out = from_pyvista(light)
    assert isinstance(out, vl.SpotLight) and out.frame == "world"
    assert out.position.tolist() == [1, 2, 3] and out.direction.tolist() == [0, 0, -1]
    assert out.cutoff == 25 and out.exponent == 3 and out.intensity == 2
    assert out.attenuation == pytest.approx((0.5, 0.1, 0.01))
    assert out.shadow_strength == pytest.approx(0.4) and not out.shadows
    np.testing.assert_allclose(out.diffuse, (1.0, 0.5, 0.25), atol=1 / 255)  # 8-bit colour
    np.testing.assert_allclose(out.specular, out.diffuse)
    np.testing.assert_allclose(out.ambient, 0.0)  # pv.Light(color=) set it; VTK ignores it
    point = from_pyvista(pv.Light(position=(0, 0, 1), positional=True, cone_angle=90))
    assert type(point) is vl.PointLight
    distant = from_pyvista(pv.Light(position=(0, 0, 5), focal_point=(0, 0, 0)))
    assert type(distant) is vl.DistantLight and distant.direction.tolist() == [0, 0, -1]
    head = from_pyvista(pv.Light(light_type="headlight", position=(7, 8, 9)))
    assert head.frame == "camera" and head.direction.tolist() == [0, 0, -1]
    cam = from_pyvista(pv.Light(position=(1, 0, 0), light_type="camera light"))
    assert cam.frame == "camera" and cam.direction.tolist() == [-1, 0, 0]
    import vtk

    raw = vtk.vtkLight()  # a plain vtkLight converts as well
    assert type(from_pyvista(raw)) is vl.DistantLight


def test_from_pyvista_rejects_what_has_no_meaning():
    with pytest.raises(TypeError, match="pyvista.Light or vtkLight"):
        from_pyvista("headlight")
    with pytest.raises(ValueError, match="focal point apart"):
        from_pyvista(pv.Light(position=(1, 1, 1), focal_point=(1, 1, 1)))
    with pytest.raises(ValueError, match="cone_angle 0"):
        from_pyvista(pv.Light(positional=True, cone_angle=0))


def test_light_kit_and_three_lights_are_camera_lights():
    kit = vl.Lighting.from_plotter(plotter())
    kinds = [type(x).__name__ for x in kit.lights]
    assert kinds == ["AmbientLight"] + ["DistantLight"] * 5
    assert all(x.frame == "camera" for x in kit.lights[1:])
    assert sum(x.intensity for x in kit.lights[1:]) > 1  # key, fill, 2 back, headlight
    three = vl.Lighting.from_plotter(plotter("three lights"))
    assert [x.intensity for x in three.lights[1:]] == [1.0, 0.6, 0.5]
    assert not any(x.shadows for x in three.lights)  # no enable_shadows: no shadows
    assert three.interpolation is None


def test_camera_light_matrix_is_vtks():
    pl = plotter()
    pl.add_mesh(pv.Sphere())
    pl.camera_position = [(3, -4, 2), (0.5, 0, 0.2), (0, 0.3, 1)]
    pl.camera.zoom(1.3)
    cam = pl.camera
    theirs = cam.GetCameraLightTransformMatrix()
    ours = camera_light_matrix(cam)
    want = np.array([[theirs.GetElement(i, j) for j in range(4)] for i in range(4)])
    np.testing.assert_allclose(ours, want, atol=1e-12)
    # a camera light's world position, as VTK places it after a render
    light = pv.Light(position=(0.3, 0.6, 1.4), light_type="camera light", positional=True)
    pl.add_light(light)
    shot(pl)
    (placed,) = vl.resolve_lights([from_pyvista(light)], cam)
    np.testing.assert_allclose(placed.position, light.world_position, atol=1e-9)
    pl.close()


def test_shade_refuses_camera_frame_lights():
    light = vl.DistantLight(frame="camera")
    with pytest.raises(ValueError, match="resolve_lights"):
        vl.shade([[0, 0, 0]], [[0, 0, 1]], (0, 0, 5), [light], vl.Material())


# --- camera-frame lights follow the camera --------------------------------------------
@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("kind", ["light kit", "three lights"])
def test_camera_frame_lights_follow_the_camera(kind, backend):
    pl = flat_and_smooth(kind)
    lighting = vl.Lighting.from_plotter(pl)
    lighting.apply(pl, backend=backend)
    before = shot(pl)
    pl.camera.azimuth = 120
    pl.camera.elevation = 25
    pl.camera.zoom(1.2)
    moved = shot(pl)
    # VTK's own picture at the moved camera
    own = flat_and_smooth(kind)
    own.camera_position = pl.camera_position
    own.camera.view_angle = pl.camera.view_angle
    ref = shot(own)
    mask = covered(own)
    assert np.abs(before - moved)[mask].max() > 30  # the view did change
    assert errors(ref, moved, mask)[0] <= TOL
    pl.close()
    own.close()


@pytest.mark.parametrize("backend", BACKENDS)
def test_hand_made_camera_light_moves_with_the_camera(backend):
    """A vislight light in the camera's frame, against VTK's camera light at each view."""
    # shadows=False: VTK's camera light casts none here
    spot = vl.SpotLight((0.4, 0.3, 1.0), (-0.2, -0.1, -1), cutoff=25, exponent=2,
                        frame="camera", attenuation=(1, 0.05, 0), shadows=False)  # fmt: skip
    pl = flat_and_smooth("none")
    vl.Lighting([vl.AmbientLight(1.0), spot]).apply(pl, backend=backend)
    vtk_pl = flat_and_smooth("none")
    vtk_light = pv.Light(position=(0.4, 0.3, 1.0), focal_point=(0.2, 0.2, 0.0),
                         light_type="camera light", positional=True, cone_angle=25,
                         exponent=2, attenuation_values=(1, 0.05, 0))  # fmt: skip
    vtk_pl.add_light(vtk_light)
    for azimuth in (0, 90, 200):
        for p in (pl, vtk_pl):
            p.camera.azimuth = azimuth
        ref = shot(vtk_pl)
        mask = covered(vtk_pl)
        assert errors(ref, shot(pl), mask)[0] <= TOL, azimuth
    pl.close()
    vtk_pl.close()


# --- each actor keeps its shading -----------------------------------------------------
def face_spread(img, pl, point):
    """Spread of the colour over a small patch around the pixel of a world point."""
    pl.renderer.SetWorldPoint(*point, 1.0)
    pl.renderer.WorldToDisplay()
    x, y, _ = pl.renderer.GetDisplayPoint()
    row, col = img.shape[0] - 1 - round(y), round(x)
    patch = img[row - 4 : row + 5, col - 4 : col + 5]
    return float(np.ptp(patch.reshape(-1, 3), axis=0).max())


def flat_cube_smooth_sphere():
    pl = plotter("none")  # a distant light, no specular: a flat face is one colour
    pl.add_light(pv.Light(position=(1.5, 1.0, 6.0), focal_point=(0.2, 0, 0)))
    pl.add_mesh(pv.Sphere(radius=0.5, center=(-0.7, 0, 0)), color="tan", smooth_shading=True)
    cube = pl.add_mesh(pv.Cube(center=(0.7, 0, 0)), color="lightblue")
    pl.camera_position = [(0.5, 0.8, 5), (0, 0, 0), (0, 1, 0)]
    return pl, cube


@pytest.mark.parametrize("backend", [*BACKENDS, "raytrace"])
def test_flat_cube_stays_flat_next_to_a_smooth_sphere(backend):
    pl, cube = flat_cube_smooth_sphere()
    assert cube.GetProperty().GetInterpolation() == 0  # PyVista's flat default
    ref = shot(pl)
    lighting = vl.Lighting.from_plotter(pl)
    if backend == "raytrace":
        img = 255.0 * vl.raytrace(pl, lighting, max_depth=0).image[..., :3]
    else:
        lighting.apply(pl, backend=backend)
        img = shot(pl)
    front = (0.7, 0.0, 0.5)  # the cube's front face
    assert face_spread(img, pl, front) <= 1.0
    assert face_spread(img, pl, (-0.7, 0.0, 0.5)) > 3.0  # the sphere stays smooth
    # against Phong everywhere, the cube's face would be a gradient
    phong = vl.Lighting(lighting.lights, interpolation="phong")
    if backend == "raytrace":
        forced = 255.0 * vl.raytrace(pl, phong, max_depth=0).image[..., :3]
    else:
        phong.apply(pl, backend=backend)
        forced = shot(pl)
    assert face_spread(forced, pl, front) > 3.0
    if backend != "raytrace":
        mask = covered(pl)
        assert errors(ref, img, mask)[0] <= TOL
    pl.close()


def test_set_material_sets_one_actors_interpolation():
    pl, cube = flat_cube_smooth_sphere()
    vl.set_material(cube, interpolation="phong")
    assert vl.get_interpolation(cube) == "phong"
    lighting = vl.Lighting.from_plotter(pl)
    lighting.apply(pl, backend="shader")
    assert face_spread(shot(pl), pl, (0.7, 0.0, 0.5)) > 3.0
    lighting.interpolation = "flat"  # a value on the lighting overrides every actor
    img = shot(pl)
    assert face_spread(img, pl, (0.7, 0.0, 0.5)) <= 1.0
    assert face_spread(img, pl, (-0.7, 0.0, 0.35)) > 0.5  # facets: steps, not a ramp
    with pytest.raises(ValueError, match="interpolation"):
        vl.set_material(cube, interpolation="smooth")
    pl.close()


# --- remove() -------------------------------------------------------------------------
@pytest.mark.parametrize("backend", BACKENDS)
def test_remove_restores_vtks_image_at_once(backend):
    pl = flat_and_smooth("light kit")
    own = shot(pl)
    lighting = vl.Lighting([vl.AmbientLight(0.1), vl.PointLight((3, 3, 3), color="red")])
    lighting.apply(pl, backend=backend)
    changed = pl.screenshot(return_img=True)[..., :3].astype(np.float64)
    assert np.abs(changed - own).max() > 50
    lighting.remove(pl)
    back = pl.screenshot(return_img=True)[..., :3].astype(np.float64)  # no render between
    assert np.abs(back - own).max() <= 1.0
    pl.close()


# --- ambient ----------------------------------------------------------------------------
@pytest.mark.parametrize("backend", BACKENDS)
def test_ambient_keeps_vtks_implicit_white_light(backend):
    pl = plotter()
    pl.add_mesh(pv.Sphere(), color="tan", ambient=0.5, smooth_shading=True)
    ref = shot(pl)
    mask = covered(pl)
    lighting = vl.Lighting.from_plotter(pl)
    assert lighting.lights[0] == vl.AmbientLight(1.0)
    lighting.apply(pl, backend=backend)
    assert errors(ref, shot(pl), mask)[0] <= TOL
    # without VTK's implicit ambient light the ambient term would be lost
    lighting.lights = lighting.lights[1:]
    assert np.abs(shot(pl) - ref)[mask].mean() > 20
    pl.close()


# --- shadow strength ----------------------------------------------------------------------
def test_shadow_strength_half_gives_half_shadows_in_the_reference():
    mat = vl.Material(0.2, 0.7, 0.3, 10)
    light = vl.PointLight((0, 0, 3), shadow_strength=0.5)
    args = ([[0, 0, 0]], [[0, 0, 1]], (0, 1, 4), [light], mat)
    lit = vl.shade_terms(*args, visibility=[np.ones(1)])
    dark = vl.shade_terms(*args, visibility=[np.zeros(1)])
    np.testing.assert_allclose(dark.diffuse[0], 0.5 * lit.diffuse[0])
    np.testing.assert_allclose(dark.specular[0], 0.5 * lit.specular[0])
    np.testing.assert_allclose(dark.ambient[0], lit.ambient[0])  # never shadowed
    full = vl.shade_terms(*args[:3], [light.replace(shadow_strength=1.0)], mat,
                          visibility=[np.zeros(1)])  # fmt: skip
    assert full.diffuse[0].max() == 0.0
    with pytest.raises(ValueError, match="shadow_strength"):
        vl.PointLight(shadow_strength=1.5)


def test_vtk_backend_keeps_shadow_strength_on_its_lights():
    pl = plotter("none")
    pl.add_mesh(pv.Sphere())
    light = vl.DistantLight((0, 0, -1), shadow_strength=0.5)
    vl.Lighting([light]).apply(pl, backend="vtk")
    assert pl.renderer.GetLights().GetItemAsObject(0).GetShadowAttenuation() == 0.5
    pl.close()


def test_vtk_backend_shadow_strength_half_gives_half_shadows():
    """VTK's shadow pass with the converted strength: the shadowed floor receives half
    of the light's diffuse term."""
    results = {}
    for strength in (0.0, 0.5, 1.0):
        pl = ufo()
        lighting = vl.Lighting.from_plotter(pl)
        spot = lighting.lights[1].replace(shadow_strength=strength, intensity=0.8)  # unclipped
        lighting.set_light(1, spot)
        lighting.apply(pl, backend="vtk")
        results[strength] = shot(pl)
        pl.close()
    # the floor next to the sphere's foot: in shadow, inside the spot
    lit, half, full = results[0.0], results[0.5], results[1.0]
    shadowed = (lit - full).max(axis=-1) > 40
    assert shadowed.sum() > 50
    ratio = (lit - half)[shadowed].sum() / (lit - full)[shadowed].sum()
    assert ratio == pytest.approx(0.5, abs=0.05)


# --- nothing changed silently -----------------------------------------------------------
def test_pbr_is_named_once_per_actor_and_property():
    pl = plotter()
    pl.add_mesh(pv.Sphere(), color="white")
    shiny = pl.add_mesh(pv.Sphere(center=(1.2, 0, 0)), pbr=True, metallic=0.8, roughness=0.25,
                        name="shiny")  # fmt: skip
    shiny.prop.anisotropy = 0.3
    lighting = vl.Lighting.from_plotter(pl)
    for backend in BACKENDS:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            lighting.apply(pl, backend=backend)
            shot(pl)
            pl.camera.azimuth = 30
            shot(pl)
            lighting.model = "phong"  # an update re-reads everything
            shot(pl)
        texts = [str(w.message) for w in caught if issubclass(w.category, vl.ApproximationWarning)]
        pbr = [t for t in texts if "pbr" in t.lower()]
        assert len(pbr) == 1, texts
        assert "actor 1 'shiny'" in pbr[0] and "metallic 0.8" in pbr[0]
        assert "roughness 0.25" in pbr[0] and "anisotropy 0.3" in pbr[0]
        assert len(texts) == len(set(texts))  # each warning once
        assert not any("np.float" in t for t in texts)  # numbers printed plainly
    pl.close()


def test_back_face_property_is_named():
    pl = plotter()
    actor = pl.add_mesh(pv.Sphere())
    actor.backface_prop = pv.Property(color="red")
    with pytest.warns(vl.ApproximationWarning, match=r"actor 0: its back-face property"):
        vl.Lighting.from_plotter(pl).apply(pl, backend="shader")
    pl.close()


def test_warnings_print_numbers_plainly():
    pl = plotter()
    pl.add_mesh(pv.Sphere())
    light = vl.PointLight(diffuse=np.float64(0.5), specular=np.array([0.1, 0.2, 0.3]))
    with pytest.warns(vl.ApproximationWarning) as caught:
        vl.Lighting([light]).apply(pl, backend="vtk")
    text = " ".join(str(w.message) for w in caught)
    assert "(0.5, 0.5, 0.5)" in text and "(0.1, 0.2, 0.3)" in text
    assert "np.float64" not in text
    with pytest.raises(ValueError) as info:
        vl.PointLight(attenuation=np.zeros(3))
    assert "np." not in str(info.value) and "(0, 0, 0)" in str(info.value)
    pl.close()


# --- the ray tracer -----------------------------------------------------------------------
def occluder_scene():
    """A flat box (PyVista's flat default) under a sphere, lit from above."""
    pl = plotter("none")
    pl.add_mesh(pv.Cube(center=(0, 0, -0.25), x_length=4, y_length=4, z_length=0.5),
                color="white")  # fmt: skip
    pl.add_mesh(pv.Sphere(radius=0.5, center=(0, 0, 1.0)), color="tan", smooth_shading=True)
    pl.camera_position = [(0, -5, 4), (0, 0, 0), (0, 0, 1)]
    return pl


def traced(pl, lighting, **kw):
    return vl.raytrace(pl, lighting, max_depth=0, **kw).linear[..., :3]


def test_raytraced_shadow_strength_half_gives_half_shadows_on_a_flat_mesh():
    pl = occluder_scene()
    sun = vl.DistantLight((0, 0, -1), color=(0.8, 0.8, 0.8))
    ambient = vl.AmbientLight(0.2)
    none = traced(pl, [ambient, sun], shadows=False)
    full = traced(pl, [ambient, sun])
    half = traced(pl, [ambient, sun.replace(shadow_strength=0.5)])
    shadow = (none - full).max(axis=-1) > 0.1
    assert shadow.sum() > 200  # the sphere's shadow on the flat box is there
    np.testing.assert_allclose(half[shadow], 0.5 * (none[shadow] + full[shadow]), atol=1e-9)
    assert np.array_equal(half[~shadow], none[~shadow])
    pl.close()


def test_ray_tracer_places_camera_frame_lights_at_its_camera():
    pl = occluder_scene()
    head = vl.PointLight((0.3, 0.4, 1.0), frame="camera", attenuation=(1, 0.1, 0))
    lights = [vl.AmbientLight(0.1), head]
    got = traced(pl, lights)
    cam = vl.Scene.from_plotter(pl).camera
    np.testing.assert_array_equal(got, traced(pl, vl.resolve_lights(lights, cam)))
    pl.camera.azimuth = 90
    moved = traced(pl, lights)
    cam = vl.Scene.from_plotter(pl).camera
    np.testing.assert_array_equal(moved, traced(pl, vl.resolve_lights(lights, cam)))
    pl.close()


def test_ray_tracer_names_pbr_once():
    pl = plotter()
    pl.add_mesh(pv.Sphere(), pbr=True, metallic=1.0, roughness=0.1)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        vl.raytrace(pl, vl.Lighting.from_plotter(pl), max_depth=0)
    texts = [str(w.message) for w in caught if "pbr" in str(w.message).lower()]
    assert len(texts) == 1 and "actor 0" in texts[0] and "metallic 1" in texts[0]
    pl.close()


def test_subplots_with_other_lights_are_named():
    pl = pv.Plotter(off_screen=True, shape=(1, 2), window_size=(160, 80))
    pl.add_mesh(pv.Sphere())
    pl.subplot(0, 1)
    pl.renderer.remove_all_lights()
    pl.renderer.add_light(pv.Light(position=(1, 1, 1)))
    pl.add_mesh(pv.Sphere())
    pl.subplot(0, 0)
    with pytest.warns(vl.ApproximationWarning, match="renderer 1 of the plotter has other"):
        kit = vl.Lighting.from_plotter(pl)
    assert len(kit.lights) == 6
    with pytest.warns(vl.ApproximationWarning, match="renderer 0 of the plotter has other"):
        other = vl.Lighting.from_plotter(pl, renderer=pl.renderers[1])
    assert [type(x).__name__ for x in other.lights] == ["AmbientLight", "DistantLight"]
    pl.close()


@pytest.mark.parametrize("shadows", [False, True])
def test_auto_ray_traces_a_taken_over_plot_only_for_its_shadows(shadows):
    pl = ufo(shadows=shadows)
    lighting = vl.Lighting.from_plotter(pl)
    assert any(x.shadows for x in lighting.lights) is shadows
    result = vl.render(pl, lighting, backend="auto")
    assert result.effects.shadows is shadows, result.reason
    if not shadows:  # nothing global: rasterised, no shadows the figure never had
        assert result.backend in ("shader", "vtk"), result.reason
    pl.close()


def test_shader_backend_draws_the_shadows_of_a_shadowed_plot():
    """A plot with enable_shadows: its lights are taken over with shadows=True, and the
    shader backend draws them (VTK's shadow pass would be lost with its lighting code)."""
    images = {}
    for shadows in (False, True):
        pl = ufo(shadows=shadows)
        vl.Lighting.from_plotter(pl).apply(pl, backend="shader")
        images[shadows] = shot(pl)
        mask = covered(pl)
        pl.close()
    darker = (images[False] - images[True]).max(axis=-1) > 40
    assert darker[mask].sum() > 50  # the sphere's shadow on the floor


def test_a_plot_without_lights_is_named():
    pl = plotter("none")
    pl.add_mesh(pv.Sphere())
    with pytest.warns(vl.ApproximationWarning, match="no light"):
        lighting = vl.Lighting.from_plotter(pl)
    assert lighting.lights == (vl.AmbientLight(1.0),)
    pl.close()


def test_shader_shadow_strength_half_gives_half_shadows():
    sun = vl.DistantLight((0.3, 0.2, -1), color=(0.7, 0.7, 0.7))
    images = {}
    for name, lights in {
        "none": [vl.AmbientLight(0.2), sun.replace(shadows=False)],
        "full": [vl.AmbientLight(0.2), sun],
        "half": [vl.AmbientLight(0.2), sun.replace(shadow_strength=0.5)],
    }.items():
        pl = occluder_scene()
        vl.Lighting(lights).apply(pl, backend="shader")
        images[name] = shot(pl)
        pl.close()
    shadow = (images["none"] - images["full"]).max(axis=-1) > 40
    assert shadow.sum() > 200
    want = 0.5 * (images["none"] + images["full"])
    assert np.percentile(np.abs(images["half"] - want)[shadow], 99) <= TOL + 0.5
