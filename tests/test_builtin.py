"""The VTK built-in backend: configuration, undo, and its agreement with the reference
where VTK can express the scene (docs/model.md), with its departures pinned where it cannot."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.plots.readback import rendered_rgb, world_points
from vislight.renderers.builtin import to_vtk_light


def quad_plotter(size=(160, 120)):
    pl = pv.Plotter(off_screen=True, window_size=size)
    pl.ren_win.SetMultiSamples(0)
    pl.set_background((0.0, 0.0, 0.0))
    quad = pv.Plane(i_size=4, j_size=4, i_resolution=1, j_resolution=1)
    actor = pl.add_mesh(quad)
    pl.camera_position = [(0.8, -3.0, 3.2), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)]
    return pl, actor


def test_lights_become_scene_lights_in_world_coordinates(small_plotter):
    small_plotter.add_mesh(pv.Sphere())
    lights = [
        vl.AmbientLight(0.2),
        vl.PointLight((1, 2, 3), attenuation=(0.5, 0.1, 0.01), color=(0.2, 0.4, 0.6)),
        vl.SpotLight((0, 0, 5), (0, 0, -1), cutoff=20, exponent=5, intensity=2),
        vl.DistantLight((1, 0, -1)),
    ]
    vl.Lighting(lights).apply(small_plotter, backend="vtk")
    vtk_lights = list(small_plotter.renderer.GetLights())
    assert len(vtk_lights) == 3  # the ambient light is folded into the materials
    point, spot, distant = vtk_lights
    assert all(x.LightTypeIsSceneLight() for x in vtk_lights)
    assert point.GetPositional() and point.GetConeAngle() >= 90
    assert point.GetAttenuationValues() == pytest.approx((0.5, 0.1, 0.01))
    assert point.GetDiffuseColor() == pytest.approx((0.2, 0.4, 0.6))
    assert spot.GetConeAngle() == pytest.approx(20) and spot.GetExponent() == 5
    assert spot.GetIntensity() == 2
    d = np.subtract(spot.GetFocalPoint(), spot.GetPosition())
    assert d / np.linalg.norm(d) == pytest.approx([0, 0, -1])
    assert not distant.GetPositional()
    d = np.subtract(distant.GetFocalPoint(), distant.GetPosition())
    assert d / np.linalg.norm(d) == pytest.approx(np.array([1, 0, -1]) / np.sqrt(2))


def test_spot_cutoff_90_stays_a_spot():
    light = to_vtk_light(vl.SpotLight(cutoff=90.0))
    assert light.GetConeAngle() < 90.0  # VTK treats >= 90 as "no cone"


def test_ambient_is_folded_into_the_material(small_plotter):
    actor = small_plotter.add_mesh(pv.Sphere())
    vl.set_material(actor, vl.Material(ambient=0.5, diffuse=0.5, specular=0.0))
    lighting = vl.Lighting([vl.AmbientLight((0.2, 0.2, 0.2)),
                            vl.PointLight(ambient=(0.1, 0.1, 0.1))])  # fmt: skip
    lighting.apply(small_plotter)
    prop = actor.GetProperty()
    total = prop.GetAmbient() * np.asarray(prop.GetAmbientColor())
    assert total == pytest.approx(0.5 * np.array([0.3, 0.3, 0.3]))


def test_interpolation_two_sided_update_and_remove(small_plotter):
    actor = small_plotter.add_mesh(pv.Sphere(), color=(0.5, 0.6, 0.7), ambient=0.3)
    before_lights = len(small_plotter.renderer.GetLights())
    before_prop = (actor.prop.ambient, actor.prop.interpolation)
    lighting = vl.Lighting([vl.PointLight()], interpolation="flat", two_sided=False)
    lighting.apply(small_plotter)
    assert actor.prop.interpolation == pv.plotting.opts.InterpolationType.FLAT
    assert not small_plotter.renderer.GetTwoSidedLighting()
    lighting.lights = [vl.PointLight(), vl.DistantLight()]  # updates the plotter
    assert len(small_plotter.renderer.GetLights()) == 2
    lighting.interpolation = "phong"
    assert actor.prop.interpolation == pv.plotting.opts.InterpolationType.PHONG
    assert lighting.remove(small_plotter)
    assert len(small_plotter.renderer.GetLights()) == before_lights
    assert (actor.prop.ambient, actor.prop.interpolation) == before_prop
    assert not lighting.remove(small_plotter)


def test_repeated_apply_does_not_compound_ambient(small_plotter):
    actor = small_plotter.add_mesh(pv.Sphere(), ambient=0.4)
    lighting = vl.Lighting([vl.AmbientLight(0.5), vl.PointLight()])
    for _ in range(3):
        lighting.apply(small_plotter)
    assert actor.prop.ambient == pytest.approx(0.2)


def test_unlit_actors_stay_unlit(small_plotter):
    actor = small_plotter.add_mesh(pv.Sphere(), lighting=False, ambient=0.0)
    vl.Lighting([vl.AmbientLight(0.5), vl.PointLight()]).apply(small_plotter)
    assert not actor.prop.lighting and actor.prop.ambient == 0.0


def test_only_ambient_light_keeps_shading_lit(small_plotter):
    small_plotter.set_background((0, 0, 0))
    actor = small_plotter.add_mesh(pv.Sphere(), color=(1.0, 1.0, 1.0), ambient=0.5, diffuse=1.0)
    vl.Lighting([vl.AmbientLight(0.4)]).apply(small_plotter)
    img = rendered_rgb(small_plotter)
    covered = img.max(-1) > 0
    # Only R_a I_a = 0.5 * 0.4 = 0.2 (not VTK's unlit ambient + diffuse colour).
    assert np.median(img[covered]) == pytest.approx(0.2, abs=1.5 / 255)
    assert actor.prop.lighting


def test_bad_backend_and_plotter():
    lighting = vl.Lighting([vl.PointLight()])
    with pytest.raises(ValueError, match="backend must be one of"):
        lighting.apply(pv.Plotter(off_screen=True), backend="opengl1")
    with pytest.raises(TypeError, match="plotter"):
        lighting.apply("plotter")
    with pytest.raises(ValueError, match="interpolation"):
        vl.Lighting(interpolation="smooth")
    with pytest.raises(ValueError, match="model"):
        vl.Lighting(model="phong2")
    with pytest.raises(TypeError, match="two_sided"):
        vl.Lighting(two_sided="yes")


def _reference_image(pl, actor, lighting):
    pts, covered = world_points(pl)
    cam = pl.camera
    material = vl.get_material(actor)
    ref = vl.shade(pts[covered], np.tile([0.0, 0.0, 1.0], (covered.sum(), 1)), cam.position,
                   lighting.lights, material, model=lighting.model)  # fmt: skip
    return np.clip(ref, 0, 1), covered


def test_builtin_matches_reference_where_vtk_expresses_the_scene():
    """One point light, equal diffuse and specular rows, zero ambient row, Phong."""
    pl, actor = quad_plotter()
    vl.set_material(actor, vl.Material(ambient=0.2, diffuse=0.6, specular=0.5, shininess=20,
                                       color=(0.9, 0.7, 0.4)))  # fmt: skip
    lighting = vl.Lighting([vl.PointLight((0.5, -0.5, 1.5), color=(1.0, 0.95, 0.9),
                                          attenuation=(0.5, 0.2, 0.1))])  # fmt: skip
    lighting.apply(pl, backend="vtk")
    img = rendered_rgb(pl)
    ref, covered = _reference_image(pl, actor, lighting)
    err = np.abs(img[covered] - ref).max(-1)
    assert covered.mean() > 0.5
    assert np.percentile(err, 99) <= 2.0 / 255
    pl.close()


def test_builtin_departure_light_specular_row_is_ignored():
    """VTK feeds only the diffuse row times intensity to both terms: pinned difference."""
    pl, actor = quad_plotter()
    vl.set_material(actor, vl.Material(ambient=0.0, diffuse=0.3, specular=0.7, shininess=30))
    light = vl.PointLight((0.0, -0.6, 1.2), diffuse=(0.8, 0.8, 0.8), specular=(0.0, 0.0, 0.0))
    lighting = vl.Lighting([light])
    with pytest.warns(vl.ApproximationWarning, match="specular row"):
        lighting.apply(pl, backend="vtk")
    img = rendered_rgb(pl)
    ref, covered = _reference_image(pl, actor, lighting)
    err = np.abs(img[covered] - ref).max(-1)
    # The reference has no highlight at all; VTK draws one with the diffuse colour.
    assert err.max() > 0.3
    pl.close()


def test_builtin_warns_for_what_it_cannot_do(small_plotter):
    small_plotter.add_mesh(pv.Sphere())
    with pytest.warns(vl.ApproximationWarning, match="Blinn-Phong"):
        vl.Lighting([vl.PointLight()], model="blinn-phong").apply(small_plotter)
    with pytest.warns(vl.ApproximationWarning, match="Gouraud"):
        vl.Lighting([vl.PointLight()], interpolation="gouraud").apply(small_plotter)
    vl.set_material(small_plotter.add_mesh(pv.Cube()), vl.Material(shininess=500))
    with pytest.warns(vl.ApproximationWarning, match="clamps specular power to 128"):
        vl.Lighting([vl.PointLight()]).apply(small_plotter)


# --- image cache (pytest-pyvista): the built-in backend on a few meshes ----------------------
# pytest-pyvista's error sums vtkImageDifference's thresholded per-pixel error, so it grows
# with window size: windows stay at 160x120, where the threshold is 100 (warning 40). Measured
# on the sphere: a 8% change of the light's intensity scores 57, 17% scores 124, 33% 259.

CACHE_SIZE = (160, 120)


def _cache_plotter(verify_image_cache):
    verify_image_cache.error_value = 100.0
    verify_image_cache.warning_value = 40.0
    pl = pv.Plotter(off_screen=True, window_size=CACHE_SIZE)
    pl.ren_win.SetMultiSamples(0)
    return pl


def _cache_lighting():
    return vl.Lighting([
        vl.AmbientLight(0.15),
        vl.PointLight((2.0, -2.0, 3.0), attenuation=(1.0, 0.0, 0.05), intensity=1.2),
        vl.SpotLight((-2.0, -1.0, 3.0), (0.5, 0.3, -1.0), cutoff=25.0, exponent=4.0,
                     intensity=0.5),
        vl.DistantLight((0.0, 1.0, -1.0), intensity=0.4),
    ])  # fmt: skip


def test_builtin_cache_sphere(verify_image_cache):
    pl = _cache_plotter(verify_image_cache)
    vl.set_material(pl.add_mesh(pv.Sphere(theta_resolution=40, phi_resolution=40)),
                    vl.Material.preset("gold"))  # fmt: skip
    _cache_lighting().apply(pl, backend="vtk")
    pl.camera_position = "xz"
    pl.show()


def test_builtin_cache_plane(verify_image_cache):
    pl = _cache_plotter(verify_image_cache)
    vl.set_material(pl.add_mesh(pv.Plane(i_size=4, j_size=4, i_resolution=8, j_resolution=8)),
                    vl.Material(ambient=0.3, diffuse=0.7, specular=0.3, shininess=20))  # fmt: skip
    _cache_lighting().apply(pl, backend="vtk")
    pl.camera_position = [(0.5, -5.0, 4.0), (0, 0, 0), (0, 0, 1)]
    pl.show()


def test_builtin_cache_scalars(verify_image_cache):
    pl = _cache_plotter(verify_image_cache)
    mesh = pv.ParametricRandomHills(random_seed=1, u_res=40, v_res=40).scale(0.2)
    mesh["height"] = mesh.points[:, 2]
    pl.add_mesh(mesh, scalars="height", cmap="viridis", show_scalar_bar=False, specular=0.4,
                specular_power=30)  # fmt: skip
    _cache_lighting().apply(pl, backend="vtk")
    pl.camera_position = "iso"
    pl.show()
