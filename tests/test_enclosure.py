"""A closed shadow caster around a light: found by its winding number, warned about by
every backend (vislight.shadows.enclosure)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.shadows.enclosure import closed, encloses, enclosing_casters, winding_number


def faces(mesh):
    tri = mesh.triangulate()
    return np.asarray(tri.points), tri.regular_faces


@pytest.mark.parametrize(
    ("mesh", "inside", "outside"),
    [
        (pv.Sphere(radius=1.0), (0.3, -0.2, 0.1), (0.0, 0.0, 1.01)),
        (pv.Cube(), (0.49, 0.49, -0.49), (0.51, 0.0, 0.0)),
        # a torus: inside its tube, and in its hole (within the box, not enclosed)
        (pv.ParametricTorus(ringradius=1.0, crosssectionradius=0.3), (1.0, 0, 0), (0, 0, 0)),
    ],
)
def test_winding_number_is_one_inside_and_zero_outside(mesh, inside, outside):
    pts, tris = faces(mesh.clean())
    assert closed(tris)
    assert abs(abs(winding_number(pts, tris, inside)) - 1.0) < 1e-6
    assert abs(winding_number(pts, tris, outside)) < 1e-6
    assert encloses(pts, tris, inside) and not encloses(pts, tris, outside)


def test_a_surface_that_is_not_closed_encloses_nothing():
    hemi = pv.Sphere().clip(normal=(0, 0, 1))  # a bowl: its inside is open to the light
    pts, tris = faces(hemi)
    assert not closed(tris)
    assert not encloses(pts, tris, (0.0, 0.0, -0.1))


def test_winding_reversed_still_encloses():
    pts, tris = faces(pv.Sphere())
    assert encloses(pts, tris[:, ::-1], (0, 0, 0))
    assert winding_number(pts, tris[:, ::-1], (0, 0, 0)) < -0.99


def scene(casts: bool = True):
    pl = pv.Plotter(off_screen=True, window_size=(60, 45))
    pl.add_mesh(pv.Plane(i_size=4, j_size=4), color="white")
    bulb = pl.add_mesh(pv.Sphere(radius=0.2, center=(0, 0, 1)), name="bulb")
    vl.set_material(bulb, casts_shadows=casts)
    pl.camera_position = [(0, -5, 4), (0, 0, 0.3), (0, 0, 1)]
    return pl


@pytest.mark.parametrize(
    ("lights", "expected"),
    [
        ([vl.PointLight((0, 0, 1))], [(1, 0)]),
        ([vl.AmbientLight(0.2), vl.PointLight((3, 0, 1)), vl.PointLight((0, 0, 1))], [(1, 2)]),
        ([vl.SpotLight((0, 0, 1), (0, 0, -1), cutoff=40)], [(1, 0)]),
        ([vl.PointLight((0, 0, 1), shadows=False)], []),  # casts no shadow rays
        ([vl.DistantLight((0, 0, -1))], []),  # not a point
        ([vl.PointLight((0, 0, 1.3))], []),  # outside the bulb
    ],
)
def test_enclosing_casters(lights, expected):
    meshes = vl.Scene.from_plotter(scene()).meshes
    assert enclosing_casters(meshes, lights) == expected


def test_a_caster_that_casts_no_shadow_is_not_reported():
    meshes = vl.Scene.from_plotter(scene(casts=False)).meshes
    assert enclosing_casters(meshes, [vl.PointLight((0, 0, 1))]) == []


def caught(fn):
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        fn()
    return [str(w.message) for w in got if issubclass(w.category, vl.LightingWarning)]


@pytest.mark.parametrize("backend", ["shader", "raytrace", "vtk"])
def test_every_backend_warns_naming_the_actor_and_the_light(backend):
    light = vl.SpotLight((0, 0, 1), (0, 0, -1), cutoff=60)
    lighting = vl.Lighting([vl.AmbientLight(0.1), light])

    def run(pl):
        if backend == "raytrace":
            vl.raytrace(pl, lighting)
            return
        if backend == "vtk":
            pl.enable_shadows()
        lighting.apply(pl, backend=backend)
        pl.screenshot(return_img=True)

    messages = caught(lambda: run(scene()))
    assert len(messages) == 1, messages
    assert messages[0].startswith("bulb: a closed shadow caster encloses lights[1] (SpotLight")
    assert f"backend {backend!r}" in messages[0] and "casts_shadows=False" in messages[0]
    assert caught(lambda: run(scene(casts=False))) == []
    assert issubclass(vl.LightingWarning, vl.ApproximationWarning)
