"""One rule for meshes of lines or vertices only: drawn unlit, R_a + R_d, in both GL backends."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

import vislight as vl

COLOR = (0.8, 0.3, 0.2)
MATERIAL = vl.Material(0.2, 0.7, 0.0, 10, color=COLOR)


def _render(backend: str, mesh, *, remove: bool = False):
    pl = pv.Plotter(off_screen=True, window_size=(96, 72))
    pl.ren_win.SetMultiSamples(0)
    pl.set_background((0.0, 0.0, 0.0))
    actor = pl.add_mesh(mesh, color=COLOR, line_width=3, smooth_shading=True)
    vl.set_material(actor, MATERIAL)
    lighting = vl.Lighting([vl.AmbientLight(0.1), vl.DistantLight((0, 0, -1))])
    lighting.apply(pl, backend=backend)
    pl.render()
    img = pl.screenshot(return_img=True)
    lit = bool(actor.GetProperty().GetLighting())
    if remove:
        lighting.remove(pl)
        lit = bool(actor.GetProperty().GetLighting())
    pl.close()
    return img, lit


@pytest.mark.parametrize("backend", ["vtk", "shader"])
@pytest.mark.parametrize("kind", ["edges", "outline", "vertices"])
def test_lines_are_unlit_in_both_backends(backend, kind):
    sphere = pv.Sphere(theta_resolution=12, phi_resolution=12)  # carries point normals
    mesh = {"edges": sphere.extract_all_edges(), "outline": sphere.outline(),
            "vertices": pv.PolyData(sphere.points)}[kind]  # fmt: skip
    img, lit = _render(backend, mesh)
    assert not lit
    drawn = img[np.any(img > 0, axis=-1)]
    assert len(drawn) > 10
    expect = np.floor(np.asarray(COLOR) * (0.2 + 0.7) * 255 + 0.5)  # R_a + R_d
    colours = np.unique(drawn.reshape(-1, 3), axis=0)
    assert len(colours) == 1 and np.abs(colours[0] - expect).max() <= 1


@pytest.mark.parametrize("backend", ["vtk", "shader"])
def test_remove_turns_lighting_back_on(backend):
    _, lit = _render(backend, pv.Sphere().extract_all_edges(), remove=True)
    assert lit


@pytest.mark.parametrize("backend", ["vtk", "shader"])
def test_surfaces_stay_lit(backend):
    img, lit = _render(backend, pv.Sphere(theta_resolution=24, phi_resolution=24))
    assert lit
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 20
