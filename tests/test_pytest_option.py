"""``pytest --vislight-backend=...``: pytest-pyvista image tests run under vislight (issue 22)."""

from __future__ import annotations

import pytest

pytest_plugins = ["pytester"]

TEST_FILE = """
import pyvista as pv

pv.OFF_SCREEN = True


def test_sphere(verify_image_cache):
    pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    pl.ren_win.SetMultiSamples(0)
    pl.add_mesh(pv.Sphere(), color="tan", smooth_shading=True)
    pl.show(auto_close=False)
    print("BACKEND", pl.vislight.backend if "vislight" in dir(pl) else None)
    pl.close()


def test_red_light(verify_image_cache):
    # a plot whose lighting vislight changes: the light's colour
    pl = pv.Plotter(off_screen=True, window_size=(64, 48), lighting=None)
    pl.ren_win.SetMultiSamples(0)
    pl.add_light(pv.Light(position=(0, 0, 5), color="red"))
    pl.add_mesh(pv.Sphere(), color="white", smooth_shading=True)
    pl.show()
"""


@pytest.fixture
def project(pytester):
    pytester.makepyfile(test_images=TEST_FILE)
    # the cached images: PyVista's own pictures
    result = pytester.runpytest_subprocess("--reset_image_cache", "-s")
    result.assert_outcomes(passed=2)
    result.stdout.fnmatch_lines(["*BACKEND None*"])
    return pytester


@pytest.mark.parametrize("backend", ["vtk", "shader"])
def test_option_takes_over_every_plotter(project, backend):
    result = project.runpytest_subprocess(f"--vislight-backend={backend}", "-s")
    result.stdout.fnmatch_lines(
        [f"*every PyVista plotter taken over with backend='{backend}'*", f"*BACKEND {backend}*"]
    )
    # the taken-over plots still match PyVista's cached pictures
    result.assert_outcomes(passed=2)


def test_option_rejects_an_unknown_backend(project):
    result = project.runpytest_subprocess("--vislight-backend=raytrace")
    assert result.ret != 0
    result.stderr.fnmatch_lines(["*--vislight-backend*invalid choice*raytrace*"])


def test_without_the_option_nothing_is_taken_over(project):
    result = project.runpytest_subprocess("-s")
    result.assert_outcomes(passed=2)
    result.stdout.fnmatch_lines(["*BACKEND None*"])
    assert "taken over" not in result.stdout.str()
