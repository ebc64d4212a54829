"""The kernels compiled ahead of time (vislight.rays._aot) against numba's, to the bit."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.core.lights import resolve_lights
from vislight.rays import aot, rtc
from vislight.shadows import _kernels as kern
from vislight.shadows.visibility import Occluders, pixel_visibility


def test_extension_is_built_from_these_sources():
    """``pip install`` built the extension, from exactly the files in this tree."""
    import importlib

    module = aot._module()
    assert module is not None, "vislight.rays._aot or _aot_tracer was not built (setup.py)"
    assert tuple(module.stamp()) == aot.source_digest()
    assert sorted(aot.EXPORTS) == sorted(n for n in aot.EXPORTS if hasattr(module, n))
    for name in aot.MODULES:  # each module: the digest, and its exports only
        part = importlib.import_module(f"vislight.rays.{name}")
        assert tuple(part.stamp()) == aot.source_digest()
        held = {n for n in aot.EXPORTS if hasattr(part, n)}
        assert held == {n for n in aot.EXPORTS if aot.module_of(n) == name} != set()


def test_constants_are_the_numba_kernels():
    from vislight.shadows import _kernels_jit as jit

    assert (kern.TILE, kern.RASTER_RUNS, kern.MAP_SIZE) == (
        jit.TILE,
        jit.RASTER_RUNS,
        jit.MAP_SIZE,
    )


def test_argument_types_are_checked():
    """An argument of another type than the export's goes to numba (which compiles a
    specialisation for it); the check names dtype, dimensions, order and writability."""
    a = np.zeros((4, 3))
    assert aot.matches(("f8[:, ::1]", "i8", "b1", "f8"), (a, 3, True, 1.0))
    assert not aot.matches(("f8[:, ::1]",), (a.astype(np.float32),))
    assert not aot.matches(("f8[:, ::1]",), (a[:, :2],))  # not C-contiguous
    assert not aot.matches(("f8[::1]",), (a,))  # 2 dimensions
    assert not aot.matches(("i8",), (True,))  # a bool is not an integer to numba
    assert not aot.matches(("f8",), (1,))  # nor an integer a float
    ro = a.copy()
    ro.flags.writeable = False
    assert not aot.matches(("f8[:, ::1]",), (ro,))


@pytest.mark.parametrize("primary", ["raster", "rays"])
@pytest.mark.parametrize("texels", [0, 1])
def test_frame_visibility_is_numbas_to_the_bit(monkeypatch, primary, texels, three_light_scene):
    """The whole pixel pass (rasteriser, shadow rays, texture bytes) of the extension
    equals numba's parallel kernels bit for bit."""
    pl, lights = three_light_scene
    pl.screenshot(return_img=True)
    occ = Occluders.from_renderer(pl.renderer)
    cam = pl.renderer.GetActiveCamera()
    resolved = resolve_lights(lights, cam)
    kw = dict(size=(96, 72), primary=primary, texels=texels)
    fast = pixel_visibility(occ, pl.renderer, resolved, **kw)
    monkeypatch.setenv("VISLIGHT_KERNELS", "jit")
    assert not aot.available()
    slow = pixel_visibility(occ, pl.renderer, resolved, **kw)
    if texels:
        assert np.array_equal(fast.texels, slow.texels)
        assert 0 < (fast.texels[..., :3] < 255).mean() < 1  # shadows, and light
    else:
        assert np.array_equal(fast.visibility, slow.visibility)
        assert np.array_equal(fast.covered, slow.covered)
        assert np.array_equal(fast.reached, slow.reached)
        assert 0 < fast.visibility.mean() < 1
    pl.close()


def test_rasterize_is_numbas_to_the_bit(monkeypatch):
    rng = np.random.default_rng(3)
    pts = rng.uniform(-1, 1, (300, 3))
    tris = rng.integers(0, 300, (400, 3)).astype(np.int64)
    mat = np.eye(4)
    mat[3, 2] = -0.5
    mat[3, 3] = 2.0
    args = (mat, 64, 48, pts, tris, 4, np.zeros(0, np.int64))
    rest = (np.zeros(0, np.int64), np.zeros(0, np.int64))
    z_fast = np.zeros(64 * 48)
    fast = kern.rasterize(*args, z_fast, *rest)
    monkeypatch.setenv("VISLIGHT_KERNELS", "jit")
    z_slow = np.zeros(64 * 48)
    slow = kern.rasterize(*args, z_slow, *rest)
    assert np.array_equal(fast, slow) and np.array_equal(z_fast, z_slow)
    assert 0.1 < (fast >= 0).mean() < 0.9  # triangles, and background


def test_ray_queries_are_numbas_to_the_bit(monkeypatch):
    scene = rtc.RtcScene()
    ball = pv.Sphere(theta_resolution=40, phi_resolution=40)
    scene.add_triangles(np.asarray(ball.points), ball.regular_faces)
    scene.commit()
    rng = np.random.default_rng(0)
    o = rng.uniform(-1, 1, (5000, 3)) + [0, 0, 3]
    d = np.tile([0.0, 0.0, -1.0], (5000, 1))
    ran = []
    real = aot.run
    monkeypatch.setattr(aot, "run", lambda *a: ran.append(real(*a)) or ran[-1])
    fast = rtc.nearest(scene, o, d, np.full(5000, np.inf))
    fast_any = rtc.occluded(scene, o, d, np.full(5000, 2.6))
    frozen = np.full(5000, 2.6, np.float32)  # a float32 tfar of the rays' length: no copy
    frozen.flags.writeable = False
    assert np.array_equal(rtc.occluded(scene, o, d, frozen), fast_any)
    assert ran == [True] * 3  # all through the extension's cast_run, not numba's _cast
    monkeypatch.setenv("VISLIGHT_KERNELS", "jit")
    slow = rtc.nearest(scene, o, d, np.full(5000, np.inf))
    slow_any = rtc.occluded(scene, o, d, np.full(5000, 2.6))
    hit = fast.prim >= 0  # Embree leaves u and v as they were on a miss
    assert np.array_equal(fast.prim, slow.prim) and np.array_equal(fast.geom, slow.geom)
    assert np.array_equal(fast.tfar, slow.tfar)
    assert np.array_equal(fast.u[hit], slow.u[hit]) and np.array_equal(fast.v[hit], slow.v[hit])
    assert np.array_equal(fast_any, slow_any)
    assert 0 < (fast.prim >= 0).mean() < 1 and 0 < fast_any.mean() < 1


def test_a_shadowed_figure_loads_no_numba(tmp_path, heavy_modules_loaded):
    """A new process's first shadowed figure of the shader backend imports neither numba
    nor the whole of VTK (docs/performance.md, "Start-up")."""
    script = (
        "import sys, pyvista as pv, vislight as vl\n"
        "pl = pv.Plotter(off_screen=True, window_size=(80, 60))\n"
        "pl.add_mesh(pv.Plane(i_size=6, j_size=6)); pl.add_mesh(pv.Sphere(center=(0, 0, 1)))\n"
        "vl.Lighting([vl.SpotLight((2, -2, 5), (-2, 2, -5), cutoff=50)]).apply(pl, 'shader')\n"
        "img = pl.screenshot(return_img=True)\n"
        "assert img.min() < 60 < img.max(), 'a shadow on a lit floor'\n"
        "print(sorted(m for m in ('numba', 'vtk', 'vtkmodules.all') if m in sys.modules))\n"
    )
    assert heavy_modules_loaded(script) == "[]"


def test_the_light_kernel_alone_loads_no_numba(heavy_modules_loaded):
    """``vl.shade`` and ``vl.shade_terms`` called first in a new process, no renderer
    imported (inputs past the numpy path's size): the extension's passes, no numba."""
    script = (
        "import sys, numpy as np, vislight as vl\n"
        "rng = np.random.default_rng(0)\n"
        "p, n = rng.normal(size=(20000, 3)), rng.normal(size=(20000, 3))\n"
        "lights = [vl.PointLight((1, 2, 3)), vl.DistantLight((1, -1, -1))]\n"
        "c = vl.shade(p, n, (0.5, -4, 2), lights, vl.Material(0.1, 0.5, 0.8, 17.0))\n"
        "t = vl.shade_terms(p, n, (0.5, -4, 2), lights, vl.Material(0.1, 0.5, 0.8, 17.0))\n"
        "assert c.max() > 0 and t.diffuse[0].max() > 0\n"
        "print(sorted(m for m in ('numba', 'vtk', 'vtkmodules.all') if m in sys.modules))\n"
    )
    assert heavy_modules_loaded(script) == "[]"


def test_an_occlusion_figure_loads_no_numba(heavy_modules_loaded):
    """A new process's first ambient-occlusion figures (the shader backend's per-pixel
    pass, and the tracer's occlusion rays) and its first ray-traced figure of an area
    light import no numba: their kernels were compiled at install."""
    script = (
        "import sys, pyvista as pv, vislight as vl\n"
        "def plot():\n"
        "    pl = pv.Plotter(off_screen=True, window_size=(80, 60))\n"
        "    pl.set_background('black')\n"
        "    for m in (pv.Plane(i_size=6, j_size=6), pv.Sphere(center=(0, 0, 0.5))):\n"
        "        vl.set_material(pl.add_mesh(m), vl.Material(1.0, 0.0, 0.0, 1.0))\n"
        "    pl.camera_position = [(3, -3, 2), (0, 0, 0.3), (0, 0, 1)]\n"
        "    return pl\n"
        "lit = vl.Lighting([vl.AmbientLight(0.6, occlusion=True)])\n"
        "pl = plot(); lit.apply(pl, 'shader'); img = pl.screenshot(return_img=True)\n"
        "assert len(set(img[..., 0].ravel().tolist())) > 10, 'ambient light alone: A'\n"
        "res = vl.raytrace(plot(), lit)\n"
        "area = vl.Lighting([vl.PointLight((1, -2, 3), radius=0.3, samples=8)])\n"
        "assert vl.raytrace(plot(), area).stats['rays']['shadow'] > 0\n"
        "lit = res.linear[..., 0][res.linear[..., 0] > 0]\n"
        "assert len(set(lit.round(4).tolist())) > 8, 'ambient light alone: shades of A'\n"
        "print(sorted(m for m in ('numba', 'vtk', 'vtkmodules.all') if m in sys.modules))\n"
    )
    assert heavy_modules_loaded(script) == "[]"


@pytest.mark.parametrize("variant", ["cached", "pixel"])
def test_pixel_occlusion_is_numbas_to_the_bit(monkeypatch, variant, three_light_scene):
    """The shader backend's occlusion pass (rasterised pixels, per-vertex and per-texel
    values, occlusion rays) of the extension equals numba's parallel kernels bit for bit,
    and so do the occlusion rays at given points."""
    from vislight.shadows.occlusion import ambient_occlusion, pixel_occlusion

    pl, _ = three_light_scene
    pl.screenshot(return_img=True)
    occ = Occluders.from_renderer(pl.renderer)
    light = vl.AmbientLight(0.5, occlusion=True, samples=8, occlusion_distance=2.0)
    rng = np.random.default_rng(5)
    pts = np.c_[rng.uniform(-2, 2, (200, 2)), np.zeros(200)]
    up = np.tile([0.0, 0.0, 1.0], (200, 1))
    fast = pixel_occlusion(occ, pl.renderer, light, variant=variant, size=(96, 72))
    fast_pts = ambient_occlusion(pts, up, pl, distance=2.0, samples=8)
    monkeypatch.setenv("VISLIGHT_KERNELS", "jit")
    assert not aot.available()
    occ = Occluders.from_renderer(pl.renderer)  # no per-geometry cache from the first
    slow = pixel_occlusion(occ, pl.renderer, light, variant=variant, size=(96, 72))
    slow_pts = ambient_occlusion(pts, up, pl, distance=2.0, samples=8)
    assert np.array_equal(fast, slow) and np.array_equal(fast_pts, slow_pts)
    assert 0 < fast.min() < 1 and fast.max() == 1  # occluded, and the background
    assert fast_pts.min() < 1 == fast_pts.max()  # near the sphere and the cube, and not
    pl.close()


@pytest.mark.parametrize("kind", ["point", "distant"])
def test_light_maps_are_numbas_to_the_bit(monkeypatch, kind, three_light_scene):
    """A light's maps (the caster meshes' depths per texel) of the extension equal
    numba's parallel kernel bit for bit."""
    from vislight.shadows.visibility import _light_maps

    pl, _ = three_light_scene
    geo = Occluders.from_renderer(pl.renderer).geometry
    light = vl.PointLight((0.3, 0.2, 3.0)) if kind == "point" else vl.DistantLight((-0.3, 0.2, -1))
    for _ in range(2):  # the maps come on the light's second frame
        fast, kinds, frames = _light_maps(geo, [light], np.array([1]))
    monkeypatch.setenv("VISLIGHT_KERNELS", "jit")
    geo.__dict__.pop("_vislight_light_maps")
    for _ in range(2):
        slow, kinds_slow, frames_slow = _light_maps(geo, [light], np.array([1]))
    assert kinds.tolist() == kinds_slow.tolist() == [1 if kind == "point" else 2]
    assert np.array_equal(frames, frames_slow)
    assert np.array_equal(fast, slow, equal_nan=True)
    assert np.isfinite(fast[0, 1]).mean() > 0.01  # the casters mark texels
    pl.close()


def test_setup_builds_the_modules_the_loader_loads():
    """``setup.py`` names the kernels' extensions itself (it declares them before the
    build's dependencies can be imported): the same as :data:`vislight.rays.aot.MODULES`."""
    import ast
    from pathlib import Path

    tree = ast.parse((Path(__file__).resolve().parent.parent / "setup.py").read_text())
    names = next(
        ast.literal_eval(node.value)
        for node in tree.body
        if isinstance(node, ast.Assign)
        and getattr(node.targets[0], "id", "") == "KERNEL_EXTENSIONS"
    )
    assert names == tuple(f"vislight.rays.{m}" for m in aot.MODULES)
