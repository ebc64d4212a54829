"""The demo scene is what it says: smooth surfaces with real normals."""

from __future__ import annotations

import numpy as np

from vislight.apps.demo import _surface, demo_lighting, demo_plotter


def test_wave_surface_has_smooth_varying_normals():
    surf = _surface()
    n = surf.point_normals
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)
    assert n[:, 2].min() < 0.9  # the wave tilts them: not the plane's (0, 0, 1)
    assert np.all(n[:, 2] > 0)  # and all face up


def test_demo_scene_has_the_four_light_kinds_and_three_meshes():
    assert {light.kind for light in demo_lighting().lights} == {
        "ambient", "distant", "point", "spot",
    }  # fmt: skip
    pl = demo_plotter((64, 48))
    assert {"floor", "sphere", "surface"} <= set(pl.actors)
    pl.close()
