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
