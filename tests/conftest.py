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
