"""``plotter.vislight``: vislight as a PyVista plotter component (issue 22).

PyVista's extension point (``pyvista.plotter_components`` entry point) gives every
plotter a ``vislight`` attribute without ``import vislight``; the plugin module is
imported on first touch only.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest
import pyvista as pv

import vislight as vl


def _fresh(code: str) -> str:
    """Run ``code`` in a fresh interpreter; return its stdout."""
    out = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    return out.stdout


def test_entry_point_declared():
    from importlib.metadata import entry_points

    eps = {ep.name: ep.value for ep in entry_points(group="pyvista.plotter_components")}
    assert eps.get("vislight") == "vislight.apps.plugin"


def test_no_import_needed_and_imported_on_first_touch():
    out = _fresh(
        """
        import sys
        import pyvista as pv
        pl = pv.Plotter(off_screen=True, window_size=(48, 32))
        _ = pl.add_mesh(pv.Sphere(), smooth_shading=True)
        before = sorted(m for m in sys.modules if m.split(".")[0] == "vislight")
        print("before", before)
        print("listed", "vislight" in dir(pl))
        c = pl.vislight
        print("after", "vislight.apps.plugin" in sys.modules, type(c).__name__)
        print("same", pl.vislight is c)
        pl.vislight.apply(backend="vtk")
        print("backend", pl.vislight.backend)
        pl.close()
        print("closed", pl.vislight.backend)
        """
    )
    lines = dict(line.split(" ", 1) for line in out.strip().splitlines())
    assert lines["before"] == "[]"  # nothing of vislight until the attribute is touched
    assert lines["listed"] == "True"  # tab completion sees it, still without importing
    assert lines["after"] == "True VislightComponent"
    assert lines["same"] == "True"
    assert lines["backend"] == "vtk"
    assert lines["closed"] == "None"  # released by __plotter_close__


@pytest.fixture
def pl():
    p = pv.Plotter(off_screen=True, window_size=(80, 60))
    p.ren_win.SetMultiSamples(0)
    p.set_background("black")
    p.add_mesh(pv.Sphere(), color="tan", smooth_shading=True)
    yield p
    p.close()


def test_apply_takes_over_the_plots_lights(pl):
    pl.render()
    plain = pl.screenshot(return_img=True).astype(int)
    handle = pl.vislight.apply()  # shader by default
    assert pl.vislight.backend == "shader" and pl.vislight.applied
    assert handle is pl.vislight.lighting.applied_to(pl)
    expected = [type(x).__name__ for x in vl.Lighting.from_plotter(pl).lights]
    assert [type(x).__name__ for x in pl.vislight.lighting.lights] == expected
    pl.render()
    taken = pl.screenshot(return_img=True).astype(int)
    assert np.percentile(np.abs(taken - plain), 99) <= 2  # PyVista's picture kept
    assert pl.vislight.remove() is True
    assert pl.vislight.remove() is False
    assert pl.vislight.backend is None


def test_apply_with_a_given_lighting_and_set_lighting_reapplies(pl):
    red = vl.Lighting([vl.PointLight((0, 0, 5), color=(1.0, 0.0, 0.0))])
    pl.vislight.apply(backend="vtk", lighting=red)
    assert pl.vislight.lighting is red
    pl.render()
    img = pl.screenshot(return_img=True).astype(int)
    covered = img.sum(-1) > 80
    assert img[covered][:, 1:].max() < 10  # green and blue gone: red light only
    blue = vl.Lighting([vl.PointLight((0, 0, 5), color=(0.0, 0.0, 1.0))])
    pl.vislight.lighting = blue  # re-applied with the same backend
    assert pl.vislight.backend == "vtk" and blue.applied_to(pl) is not None
    assert red.applied_to(pl) is None
    pl.render()
    img = pl.screenshot(return_img=True).astype(int)
    assert img[..., 0].max() < 60 and img[..., 2].max() > 100


def test_bad_lighting_named(pl):
    with pytest.raises(TypeError, match="plotter.vislight.lighting must be a vislight.Lighting"):
        pl.vislight.lighting = [vl.PointLight()]
    with pytest.raises(TypeError, match="lighting must be a Lighting"):
        pl.vislight.apply(lighting="bright")


def test_raytrace_and_render_give_the_same_result_as_the_functions(pl):
    lighting = vl.Lighting([vl.PointLight((0, 0, 5))])
    pl.vislight.lighting = lighting
    res = pl.vislight.raytrace(max_depth=0)
    ref = vl.raytrace(pl, lighting, max_depth=0)
    assert type(res) is type(ref)
    np.testing.assert_array_equal(res.image, ref.image)
    res = pl.vislight.render(backend="vtk")
    assert res.backend == "vtk"
    np.testing.assert_array_equal(res.image, vl.render(pl, lighting, backend="vtk").image)


def test_shadow_mask_and_save_scene(pl, tmp_path):
    pl.add_mesh(pv.Plane(center=(0, 0, -1), i_size=5, j_size=5))
    lighting = vl.Lighting([vl.PointLight((0, 0, 5))])
    pl.vislight.lighting = lighting
    mask = pl.vislight.shadow_mask()
    np.testing.assert_array_equal(mask, vl.shadow_mask(pl, lighting))
    assert (mask < 1).any()  # the sphere's shadow on the plane
    path = pl.vislight.save_scene(tmp_path / "scene.toml")
    assert path.exists()
    assert "point" in path.read_text()  # the lighting written with the meshes


def test_close_releases_the_backend():
    p = pv.Plotter(off_screen=True, window_size=(40, 30))
    p.add_mesh(pv.Sphere())
    p.vislight.apply(backend="shader")
    lighting = p.vislight.lighting
    p.close()
    assert p.vislight.backend is None
    assert lighting.applied_to(p) is None
