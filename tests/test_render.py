"""``effects`` names what a scene calls for; ``render`` picks the cheapest backend for it."""

from __future__ import annotations

import dataclasses
import logging

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.renderers import registry


def scene(reflective: bool = False, glass: bool = False) -> pv.Plotter:
    pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    pl.ren_win.SetMultiSamples(0)
    vl.set_material(
        pl.add_mesh(pv.Sphere(center=(0, 0, 0.6)), name="ball"),
        vl.Material(transmission=0.8 if glass else 0.0),
    )
    floor = pl.add_mesh(pv.Plane(i_size=4, j_size=4), name="floor")
    vl.set_material(floor, vl.Material(reflectivity=0.4 if reflective else 0.0))
    pl.camera_position = [(3, -4, 3), (0, 0, 0.4), (0, 0, 1)]
    return pl


LOCAL = [
    vl.AmbientLight(0.1),
    vl.PointLight((2, -2, 3), shadows=False),
    vl.DistantLight((0, 0, -1), shadows=False),
]


def test_effects_names_light_kinds_and_global_effects():
    e = vl.effects(scene(), LOCAL)
    assert e.light_kinds == {"ambient": 1, "point": 1, "distant": 1}
    assert e.global_effects == () and not e.needs_raytracing
    e = vl.effects(scene(reflective=True, glass=True), [vl.SpotLight((0, 0, 4))])
    assert e.global_effects == ("shadows", "reflection", "refraction")
    assert e.reflection == ("floor",) and e.refraction == ("ball",)
    assert e.shadow_lights == (0,)
    assert "reflection on floor" in e.describe() and "1 spot" in str(e)
    # A light that casts shadows but has no diffuse or specular light casts none.
    e = vl.effects(scene(), [vl.PointLight((0, 0, 4), diffuse=0.0, specular=0.0)])
    assert e.shadow_lights == ()
    # Lighting.effects delegates.
    lighting = vl.Lighting([vl.PointLight((0, 0, 4))])
    assert lighting.effects(scene()) == vl.effects(scene(), lighting)


def test_effects_ignores_hidden_actors_and_needs_a_lit_surface_for_shadows():
    pl = scene(reflective=True)
    for actor in pl.renderer.actors.values():
        actor.visibility = False
    e = vl.effects(pl, [vl.PointLight((0, 0, 4))])
    assert e.global_effects == ()


def test_auto_uses_the_gpu_pipeline_without_global_effects():
    pl = scene()
    res = vl.render(pl, LOCAL)
    assert res.backend == ("shader" if registry.available("shader") else "vtk")
    assert "no global effect" in res.reason
    assert res.image.shape == (48, 64, 3)
    assert res.image.max() > 0.1


def test_auto_falls_back_to_vtk_when_the_shader_backend_cannot_import(monkeypatch):
    def missing():
        raise ImportError("x")

    shader = dataclasses.replace(registry.REGISTRY["shader"], loader=missing)
    monkeypatch.setitem(registry.REGISTRY, "shader", shader)
    res = vl.render(scene(), LOCAL)
    assert res.backend == "vtk"
    assert "shader backend unavailable, ImportError: x; VTK's built-in pipeline" in res.reason
    # shadows alone then go to the ray tracer, and the reason says why
    res = vl.render(scene(), [vl.PointLight((2, -2, 3))], max_depth=0)
    assert res.backend == "raytrace" and "shader backend unavailable" in res.reason


def test_auto_ray_traces_global_effects_and_says_why(caplog):
    with caplog.at_level(logging.INFO, logger="vislight"):
        res = vl.render(scene(reflective=True), LOCAL, max_depth=1)
    assert res.backend == "raytrace"
    assert res.reason == "global effects called for: reflection"
    assert res.stats["rays"]["reflection"] > 0 and res.stats["rays"]["shadow"] == 0
    assert "raytrace" in caplog.text
    # Lights cast shadows by default: shadows alone go to the shader backend, which
    # draws them exactly (docs/shader.md, "Shadows"), the ray tracer's image ...
    light = [vl.PointLight((2, -2, 3))]
    res = vl.render(scene(), light)
    assert res.backend == "shader" and "only shadows" in res.reason
    traced = vl.render(scene(), light, backend="raytrace", max_depth=0)
    assert traced.stats["rays"]["shadow"] > 0
    assert np.median(np.abs(traced.image[..., :3] - res.image)) < 2 / 255
    # ... and none when render is told not to draw them.
    res = vl.render(scene(), light, shadows=False)
    assert res.backend == "shader"


def test_explicit_backend_and_options(capsys):
    res = vl.render(scene(reflective=True), LOCAL, backend="vtk", samples=4, verbose=True)
    assert res.backend == "vtk"
    assert "not rendered by it: reflection" in res.reason
    assert "ignored: samples" in res.reason
    assert "vislight.render: vtk" in capsys.readouterr().out
    traced = vl.render(scene(), LOCAL, backend="raytrace", max_depth=0)
    assert traced.backend == "raytrace" and traced.stats["rays"]["primary"] == 64 * 48


def test_local_scene_traced_and_drawn_agree():
    """The same local scene through the ray tracer and the auto-chosen GPU pipeline."""
    traced = vl.render(scene(), LOCAL, backend="raytrace", max_depth=0, alpha=True)
    drawn = vl.render(scene(), LOCAL)
    inside = traced.linear[..., 3] > 0.5
    diff = np.abs(traced.image[..., :3] - drawn.image)[inside]
    assert np.median(diff) < 2 / 255


def test_render_bad_input():
    with pytest.raises(ValueError, match="backend"):
        vl.render(scene(), LOCAL, backend="ospray")
    with pytest.raises(TypeError, match="shadows"):
        vl.render(scene(), LOCAL, shadows="yes")
    with pytest.raises(TypeError, match="lighting"):
        vl.render(scene(), "bright")
    with pytest.raises(TypeError, match="plotter"):
        vl.effects(object(), LOCAL)


def test_demo_ray_traced_with_shadows_and_a_reflective_floor(tmp_path):
    from vislight.apps.demo import render_demo

    info = render_demo(tmp_path / "demo.png", size=(64, 48), backend="auto")
    assert info["backend"] == "raytrace"
    assert info["reason"] == "global effects called for: shadows, reflection"
    assert info["rays"]["shadow"] > 0 and info["rays"]["reflection"] > 0
    assert (tmp_path / "demo.png").stat().st_size > 0
    # The vtk demo is unchanged: no reflective floor there.
    from vislight.apps.demo import demo_plotter

    pl = demo_plotter((32, 24))
    floor = next(a for a in pl.renderer.actors.values() if a.name == "floor")
    assert vl.get_material(floor).reflectivity == 0.0
    pl.close()


def test_render_leaves_the_plotter_as_it_was_unless_kept():
    pl = scene()
    lighting = vl.Lighting(LOCAL)
    vl.render(pl, lighting, backend="vtk")
    assert lighting.applied_to(pl) is None
    vl.render(pl, lighting, backend="vtk", keep=True)
    assert lighting.applied_to(pl) is not None
    # Ray tracing afterwards reads the actors' materials, not VTK's folded properties.
    traced = vl.render(pl, lighting, backend="raytrace", max_depth=0)
    fresh = vl.render(scene(), lighting, backend="raytrace", max_depth=0)
    assert np.array_equal(traced.linear, fresh.linear)
