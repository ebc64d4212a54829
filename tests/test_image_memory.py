"""The GL backends' memory estimate (vislight.renderers.registry.check_image_memory): a poster
of 8192x8192 is accepted on a machine with 22 GiB available, what cannot fit is refused
with the numbers, and the rasteriser's buffers are the ones the estimate counts."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

from vislight.core import limits
from vislight.renderers import registry

GIB = 2**30


@pytest.mark.parametrize("backend", ["vtk", "shader"])
def test_a_poster_of_8192_squared_fits_in_22_gib(backend, monkeypatch):
    monkeypatch.setattr(limits, "available_memory", lambda: 22 * GIB)
    registry.check_image_memory(8192, 8192, backend)  # no error
    need = registry.image_bytes(8192, 8192, backend)
    assert need < 0.5 * 22 * GIB
    # measured 45 (vtk) and 50 (shader) bytes a pixel (benchmarks/gl_memory.py): the
    # estimate is above what is allocated, and not three times it as it was (160)
    assert 45 <= registry.REGISTRY[backend].limits.bytes_per_pixel <= 64


@pytest.mark.parametrize("backend", ["vtk", "shader"])
def test_what_does_not_fit_is_refused_with_the_numbers(backend, monkeypatch):
    monkeypatch.setattr(limits, "available_memory", lambda: 4 * GIB)
    with pytest.raises(limits.ResourceLimitError, match=r"size 8192x8192 needs about .* GiB"):
        registry.check_image_memory(8192, 8192, backend)


def test_multisampling_adds_to_the_estimate():
    plain = registry.image_bytes(1000, 1000, "shader")
    assert registry.image_bytes(1000, 1000, "shader", multi_samples=4) == plain + 32 * 10**6


def test_the_rasteriser_draws_into_the_callers_depth_buffer():
    """With a depth buffer given (a renderer's call) the rasteriser keeps no other: the
    buffer ends holding the depth of the triangle drawn at each pixel, +inf elsewhere,
    and the triangle per pixel is int32 (12 bytes a pixel in all)."""
    import vislight as vl
    from vislight.shadows import _kernels as kern
    from vislight.shadows.visibility import Occluders

    pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    pl.add_mesh(pv.Sphere(radius=0.5))
    pl.camera_position = [(0, -3, 1), (0, 0, 0), (0, 0, 1)]
    geo = Occluders(vl.Scene.from_plotter(pl).meshes).geometry
    cam = pl.renderer.GetActiveCamera()
    m = cam.GetCompositeProjectionTransformMatrix(64 / 48, -1, 1)
    mat = np.array([[m.GetElement(i, j) for j in range(4)] for i in range(4)])
    none = np.zeros(0, np.int64)
    plain = kern.rasterize(mat, 64, 48, geo.points, geo.tris, 4, none, np.zeros(0), none, none)
    zbuf = np.full(64 * 48, np.inf)
    tri = kern.rasterize(mat, 64, 48, geo.points, geo.tris, 4, none, zbuf, none, none)
    assert tri.dtype == np.int32 and np.array_equal(tri, plain)
    assert np.isfinite(zbuf[tri >= 0]).all() and np.isinf(zbuf[tri < 0]).all()
    assert (tri >= 0).sum() > 300
