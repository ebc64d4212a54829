"""Shared test fixtures: headless, small, deterministic plotters."""

from __future__ import annotations

import pytest

import vislight  # noqa: F401  (sets the headless EGL window before VTK opens one)


@pytest.fixture
def small_plotter():
    """A 160x120 off-screen plotter with MSAA off (pixel comparisons need it off)."""
    import pyvista as pv

    pl = pv.Plotter(off_screen=True, window_size=(160, 120))
    pl.ren_win.SetMultiSamples(0)
    yield pl
    pl.close()


@pytest.fixture(autouse=True)
def _close_the_plotters_a_test_opened():
    """Close every PyVista plotter a test opened and left open, after the test.

    An open off-screen plotter keeps its EGL context and framebuffers (about 7 MB each
    under llvmpipe: 150 of them, 1.4 GB) for as long as the process lives, since PyVista
    holds every plotter until it is closed; a whole test run that kept them all crashed
    once inside llvmpipe (a segmentation fault in a render). With this, the run's peak is
    about 1 GB. Plotters that existed before the test (a module's fixture) are left open.
    """
    from pyvista.plotting import plotter as pv_plotter

    before = set(pv_plotter._ALL_PLOTTERS)
    yield
    for key in set(pv_plotter._ALL_PLOTTERS) - before:
        pl = pv_plotter._ALL_PLOTTERS.get(key)
        if pl is not None:
            pl.close()


@pytest.fixture
def heavy_modules_loaded():
    """A function: run a script in a new process (the kernels as installed, no
    ``VISLIGHT_KERNELS``) and give its last line, the heavy modules it printed as
    loaded."""
    import os
    import subprocess
    import sys

    def run(script: str) -> str:
        env = {k: v for k, v in os.environ.items() if k != "VISLIGHT_KERNELS"}
        out = subprocess.run(
            [sys.executable, "-c", script], capture_output=True, text=True, env=env, timeout=300
        )
        assert out.returncode == 0, out.stderr
        return out.stdout.strip().splitlines()[-1]

    return run


@pytest.fixture
def three_light_scene():
    """``(plotter, lights)``: a 96x72 plot of a floor, a smooth sphere and a box under a
    spot light, a sized point light (4 samples) and a distant light."""
    import pyvista as pv

    import vislight as vl

    pl = pv.Plotter(off_screen=True, window_size=(96, 72))
    pl.add_mesh(pv.Plane(i_size=6, j_size=6, i_resolution=4, j_resolution=4))
    pl.add_mesh(pv.Sphere(radius=0.5, center=(0, 0, 0.8)), smooth_shading=True)
    pl.add_mesh(pv.Cube(center=(1.2, 0.6, 0.4), x_length=0.5, y_length=0.5, z_length=0.8))
    pl.camera_position = [(3.5, -4.0, 3.0), (0, 0, 0.4), (0, 0, 1)]
    lights = [
        vl.SpotLight((1.5, -1.0, 4.0), (-1.5, 1.0, -4.0), cutoff=45),
        vl.PointLight((-2.0, 1.0, 3.0), radius=0.2, samples=4),
        vl.DistantLight((0.4, 0.3, -1.0)),
    ]
    yield pl, lights
    pl.close()
