"""NaN/Inf points: dropped with a warning naming the actor and the count, in every backend."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.plots.nonfinite import nonfinite_points, without_nonfinite

LIGHTING = vl.Lighting([vl.AmbientLight(0.1), vl.PointLight((1, 2, 5))])


def _sphere(bad: float | None):
    s = pv.Sphere(theta_resolution=16, phi_resolution=16)
    if bad is not None:
        s.points[7] = (bad, 0.0, 0.0)
    return s


def _image(backend: str, mesh) -> np.ndarray:
    pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    pl.ren_win.SetMultiSamples(0)
    pl.add_mesh(mesh, name="bad")
    pl.add_mesh(pv.Cube(center=(1.6, 0, 0)), name="clean")
    pl.camera_position = [(0.5, -6, 2), (0.5, 0, 0), (0, 0, 1)]
    if backend == "raytrace":
        img = vl.raytrace(pl, LIGHTING, max_depth=0).image
    else:
        LIGHTING.apply(pl, backend=backend)
        pl.render()
        img = pl.screenshot(return_img=True) / 255.0
    pl.close()
    return img


@pytest.mark.parametrize("backend", ["raytrace", "vtk", "shader"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_figure_without_the_bad_points(backend, bad):
    mesh = _sphere(bad)
    with pytest.warns(vl.NonFiniteGeometryWarning, match=r"actor 'bad': 1 of 226 points"):
        img = _image(backend, mesh)
    # the user's mesh is untouched
    assert np.isfinite(mesh.points).sum() == 3 * 226 - 1 - 2 * np.isfinite(bad)
    clean = mesh.remove_points(ind=[7], pass_point_ids=False, pass_cell_ids=False)
    ref = _image(backend, clean)
    assert np.array_equal(img, ref)
    assert img.std() > 0.05  # a figure, not a blank


def test_normals_count_too():
    s = pv.Sphere(theta_resolution=8, phi_resolution=8)
    s.point_data["Normals"][3] = np.nan
    assert np.flatnonzero(nonfinite_points(s)).tolist() == [3]
    with pytest.warns(vl.NonFiniteGeometryWarning, match="1 of 50 points"):
        clean = without_nonfinite(s, "s")
    assert np.isfinite(clean.point_data["Normals"]).all()


def test_clean_mesh_is_returned_as_is():
    s = pv.Sphere()
    assert without_nonfinite(s, "s") is s


def test_all_points_bad_is_an_empty_scene():
    s = pv.Sphere(theta_resolution=6, phi_resolution=6)
    s.points[:] = np.nan
    pl = pv.Plotter(off_screen=True, window_size=(16, 12))
    pl.add_mesh(s)
    pl.set_background("black")
    with pytest.warns(vl.NonFiniteGeometryWarning):
        img = vl.raytrace(pl, LIGHTING).linear
    assert not img.any()  # the background alone, as VTK draws no point of it
    pl.close()
