"""Image-cache tests (pytest-pyvista): the built-in and the shader backends on the same meshes.

Where VTK can express the scene (one point light, equal diffuse and specular
rows, a zero ambient row, Phong), the two backends agree within 2/255 per
pixel. Where it cannot, the test pins the difference (CIEDE2000 mean and 95th
percentile, the largest 8-bit step) to what was measured, so a change in
either backend shows; ``docs/shader.md`` shows those pairs side by side.

Each test renders the built-in image first (cached as ``<name>``) and the
shader image second (``<name>_1``). New images: ``pytest --add_missing_images``.
"""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.core.color import delta_e_stats

SIZE = (160, 120)


def meshes() -> dict[str, tuple[pv.PolyData, dict]]:
    """Name -> (mesh, add_mesh keywords)."""
    sphere = pv.Sphere(theta_resolution=40, phi_resolution=40)
    plane = pv.Plane(i_size=4, j_size=4, i_resolution=8, j_resolution=8)
    hills = pv.ParametricRandomHills(random_seed=1, u_res=40, v_res=40).scale(0.2)
    hills = hills.compute_normals()
    hills["height"] = hills.points[:, 2]
    scalars = dict(scalars="height", cmap="viridis", show_scalar_bar=False)
    return {
        "sphere": (sphere, {}),
        "plane": (plane, {}),
        "plane_below": (plane, {}),
        "hills": (hills, scalars),
    }


CAMERAS = {
    "sphere": [(0.2, -2.2, 1.2), (0, 0, 0), (0, 0, 1)],
    "plane": [(0.5, -5.0, 4.0), (0, 0, 0), (0, 0, 1)],
    "plane_below": [(0.5, -5.0, -4.0), (0, 0, 0), (0, 0, 1)],
    "hills": [(2.2, -2.6, 2.4), (0, 0, 0.1), (0, 0, 1)],
}

MATERIAL = vl.Material(ambient=0.0, diffuse=0.7, specular=0.4, shininess=25, color=(0.9, 0.6, 0.3))


def render(
    backend: str, name: str, lighting: vl.Lighting, material=MATERIAL, size=SIZE
) -> tuple[pv.Plotter, np.ndarray]:
    """Render mesh ``name`` under ``lighting``; returns the open plotter and its image."""
    mesh, kwargs = meshes()[name]
    pl = pv.Plotter(off_screen=True, window_size=size)
    pl.ren_win.SetMultiSamples(0)
    pl.set_background("black")
    actor = pl.add_mesh(mesh, smooth_shading=True, **kwargs)
    vl.set_material(actor, material)
    lighting.apply(pl, backend=backend)
    pl.camera_position = CAMERAS[name]
    pl.show(auto_close=False)
    pl.render()
    return pl, pl.screenshot(return_img=True)[..., :3].astype(float) / 255.0


def pair(name: str, lighting: vl.Lighting, material=MATERIAL, size=SIZE):
    """Both backends' images (the plotters are closed, which caches them)."""
    images = []
    for backend in ("vtk", "shader"):
        pl, img = render(backend, name, lighting, material, size)
        images.append(img)
        pl.close()
    return images


def expressible(name: str) -> vl.Lighting:
    """What VTK's built-in pipeline can express exactly: one point light, equal
    diffuse and specular rows, zero ambient row, Phong (two-sided: VTK always is)."""
    position = {"sphere": (1.5, -2.0, 2.0), "plane": (1.0, -1.0, 1.5)}.get(name, (1.0, -1.5, 1.5))
    # VTK draws no shadows without its shadow pass: compare the local model only
    light = vl.PointLight(position, attenuation=(0.6, 0.1, 0.05), shadows=False)
    return vl.Lighting([light], model="phong", two_sided=True)


@pytest.fixture
def cache(verify_image_cache):
    verify_image_cache.error_value = 100.0
    verify_image_cache.warning_value = 40.0
    return verify_image_cache


@pytest.mark.parametrize("name", ["sphere", "plane", "hills"])
def test_shader_cache_expressible(cache, name):
    builtin, shader = pair(name, expressible(name))
    lit = shader.max(-1) > 0
    assert lit.mean() > 0.1
    diff = np.abs(builtin - shader).max(-1) * 255
    assert diff.max() <= 2.0, (diff.max(), (diff > 2).sum())


#: measured differences of scenes VTK cannot express: delta_e_mean, delta_e_p95, max_abs_255
PINNED = {
    "blinn": (0.354, 2.63, 40.0),  # plain Blinn-Phong (k = 1): a broader highlight
    "gouraud": (0.974, 3.65, 47.0),  # per-vertex colours vs VTK's per-fragment Phong
    "ambient_row": (0.900, 3.05, 51.0),  # a light's ambient row, coloured specular row
    "one_sided": (15.8, 38.5, 157.0),  # VTK lights back faces even with two_sided off
}


def _pinned(stats: dict, key: str) -> None:
    want = PINNED[key]
    got = (stats["delta_e_mean"], stats["delta_e_p95"], stats["max_abs_255"])
    for g, w, label in zip(got, want, ("delta_e_mean", "delta_e_p95", "max_abs_255"), strict=True):
        assert abs(g - w) <= 0.15 * w + 0.3, (key, label, got, want)


def inexpressible() -> dict[str, tuple[str, vl.Lighting, vl.Material]]:
    """Scenes where the built-in pipeline departs from docs/model.md (docs/shader.md)."""
    # shadows=False: these pin the local model's differences (VTK draws no shadows)
    point = vl.PointLight((1.5, -2.0, 2.0), attenuation=(0.6, 0.1, 0.05), shadows=False)
    return {
        "blinn": (
            "sphere",
            vl.Lighting([point], model="blinn-phong", blinn_scale=1.0, two_sided=True),
            MATERIAL,
        ),
        "gouraud": (
            "plane",
            vl.Lighting(
                [vl.PointLight((0.3, -0.3, 0.8), attenuation=(0.2, 0.0, 1.0), shadows=False)],
                interpolation="gouraud",
                two_sided=False,
            ),
            MATERIAL,
        ),  # fmt: skip
        "ambient_row": (
            "hills",
            vl.Lighting(
                [
                    vl.AmbientLight((0.1, 0.1, 0.2)),
                    vl.PointLight(
                        (1.0, -1.5, 1.5),
                        ambient=(0.3, 0.2, 0.1),
                        specular=(0.2, 0.4, 1.0),
                        shadows=False,
                    ),
                ],
                two_sided=False,
            ),
            MATERIAL.replace(ambient=0.5),
        ),  # fmt: skip
        "one_sided": (
            "plane_below",
            vl.Lighting(
                [
                    vl.AmbientLight(0.2),
                    vl.SpotLight((0, -1, -2), (0, 0.3, 1), cutoff=40, shadows=False),
                ],
                two_sided=False,
            ),
            MATERIAL.replace(ambient=0.5),
        ),
    }


@pytest.mark.filterwarnings("ignore::vislight.core.diagnostics.ApproximationWarning")
@pytest.mark.parametrize("key", ["blinn", "gouraud", "ambient_row", "one_sided"])
def test_shader_cache_pinned_difference(cache, key):
    name, lighting, material = inexpressible()[key]
    builtin, shader = pair(name, lighting, material)
    stats = delta_e_stats(builtin, shader)
    _pinned(stats, key)
