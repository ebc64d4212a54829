"""The kernels compiled ahead of time (vislight.rays._aot) against numba's, to the bit."""

from __future__ import annotations

import os
import subprocess
import sys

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
    module = aot._module()
    assert module is not None, "vislight.rays._aot was not built (see setup.py)"
    assert tuple(module.stamp()) == aot.source_digest()
    assert sorted(aot.EXPORTS) == sorted(n for n in aot.EXPORTS if hasattr(module, n))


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


def _scene(size=(96, 72)):
    pl = pv.Plotter(off_screen=True, window_size=size)
    pl.add_mesh(pv.Plane(i_size=6, j_size=6, i_resolution=4, j_resolution=4))
    pl.add_mesh(pv.Sphere(radius=0.5, center=(0, 0, 0.8)), smooth_shading=True)
    pl.add_mesh(pv.Cube(center=(1.2, 0.6, 0.4), x_length=0.5, y_length=0.5, z_length=0.8))
    pl.camera_position = [(3.5, -4.0, 3.0), (0, 0, 0.4), (0, 0, 1)]
    lights = [
        vl.SpotLight((1.5, -1.0, 4.0), (-1.5, 1.0, -4.0), cutoff=45),
        vl.PointLight((-2.0, 1.0, 3.0), radius=0.2, samples=4),
        vl.DistantLight((0.4, 0.3, -1.0)),
    ]
    return pl, lights


@pytest.mark.parametrize("primary", ["raster", "rays"])
@pytest.mark.parametrize("texels", [0, 1])
def test_frame_visibility_is_numbas_to_the_bit(monkeypatch, primary, texels):
    """The whole pixel pass (rasteriser, shadow rays, texture bytes) of the extension
    equals numba's parallel kernels bit for bit."""
    pl, lights = _scene()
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


def _heavy_modules_loaded(script: str) -> str:
    """Run ``script`` in a new process (the kernels as installed: no ``VISLIGHT_KERNELS``)
    and give its last line: the heavy modules it printed as loaded."""
    env = {k: v for k, v in os.environ.items() if k != "VISLIGHT_KERNELS"}
    out = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, env=env, timeout=300
    )
    assert out.returncode == 0, out.stderr
    return out.stdout.strip().splitlines()[-1]


def test_a_shadowed_figure_loads_no_numba(tmp_path):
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
    assert _heavy_modules_loaded(script) == "[]"


def test_the_light_kernel_alone_loads_no_numba():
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
    assert _heavy_modules_loaded(script) == "[]"


def test_an_occlusion_figure_loads_no_numba():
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
    assert _heavy_modules_loaded(script) == "[]"


@pytest.mark.parametrize("variant", ["cached", "pixel"])
def test_pixel_occlusion_is_numbas_to_the_bit(monkeypatch, variant):
    """The shader backend's occlusion pass (rasterised pixels, per-vertex and per-texel
    values, occlusion rays) of the extension equals numba's parallel kernels bit for bit,
    and so do the occlusion rays at given points."""
    from vislight.shadows.occlusion import ambient_occlusion, pixel_occlusion

    pl, _ = _scene()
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
def test_light_maps_are_numbas_to_the_bit(monkeypatch, kind):
    """A light's maps (the caster meshes' depths per texel) of the extension equal
    numba's parallel kernel bit for bit."""
    from vislight.shadows.visibility import _light_maps

    pl, _ = _scene()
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


def test_tracer_constants_are_the_numba_kernels():
    from vislight.renderers.raytrace import _kernels as front
    from vislight.renderers.raytrace import _kernels_jit as jit

    assert front.TILE == jit._TILE
    assert front.PACKET_COLUMNS == jit._PW
    # numba's frame casts the packets of the CPU it compiles on; the extension's front
    # asks this CPU when it runs: the same packets here
    assert front.packet_rows() == jit._PH
    assert front.PACKET_COLUMNS * front.packet_rows() in (4, 8, 16)


def _traced_scene(parallel: bool):
    """What the one-pass frame traces: a smooth mirror sphere (terminator-corrected), a
    flat box, a mirror floor, three shadow-casting light kinds (one attenuated, with
    shadow_strength < 1) and one casting none."""
    pl = pv.Plotter(off_screen=True, window_size=(72, 54))
    pl.set_background((0.1, 0.2, 0.3))
    sphere = pl.add_mesh(pv.Sphere(theta_resolution=24, phi_resolution=24), smooth_shading=True)
    vl.set_material(
        sphere, vl.Material(0.1, 0.6, 0.4, 20, color=(0.2, 0.5, 0.9), reflectivity=0.3)
    )
    vl.set_material(pl.add_mesh(pv.Box().translate((1.5, 0, 0))), vl.Material(0.2, 0.5, 0.3, 8))
    floor = pl.add_mesh(pv.Plane(i_size=8, j_size=8).translate((0, 0, -1)))
    vl.set_material(floor, vl.Material(0.2, 0.6, 0.1, 10, reflectivity=0.5))
    pl.camera_position = [(1, -5, 3), (0.5, 0, 0), (0, 0, 1)]
    if parallel:
        pl.enable_parallel_projection()
    lights = [
        vl.AmbientLight(0.1),
        vl.SpotLight((2, -2, 4), (-2, 2, -4), cutoff=30, shadows=True),
        vl.DistantLight((-1, -1, -1), shadows=True),
        vl.PointLight((-2, 1, 3), attenuation=(1, 0.1, 0.01), shadow_strength=0.6),
        vl.PointLight((0, -4, 1), intensity=0.3, shadows=False),
    ]
    return pl, lights


def _assert_same_frames(fast, slow) -> None:
    """Two one-pass frames the same to the bit: image, ray counts, path weights (with
    shadow and mirror rays)."""
    assert "frame" in fast.stats["seconds"] and "frame" in slow.stats["seconds"]
    np.testing.assert_array_equal(fast.linear, slow.linear)
    for key in ("rays", "shadow_skipped", "max_weight"):
        assert fast.stats[key] == slow.stats[key], key
    assert fast.stats["rays"]["shadow"] > 0 and fast.stats["rays"]["reflection"] > 0


@pytest.mark.parametrize(
    ("parallel", "two_sided", "samples"), [(False, False, 1), (True, True, 1), (False, False, 3)]
)
def test_one_pass_frame_is_numbas_to_the_bit(monkeypatch, parallel, two_sided, samples):
    """The ray tracer's one-pass frame of the extension (its runs of tiles on the thread
    pool) equals numba's parallel kernel bit for bit: image, coverage, ray counts and
    path weights, with shadows, mirrors (2 bounces) and several samples."""
    monkeypatch.delenv("VISLIGHT_KERNELS", raising=False)  # the extension, then numba
    pl, lights = _traced_scene(parallel)
    lighting = vl.Lighting(lights, two_sided=two_sided, model="blinn-phong")
    ran = []
    real_run = aot.run
    monkeypatch.setattr(aot, "run", lambda name, *a: ran.append(name) or real_run(name, *a))
    kw = dict(max_depth=2, alpha=True, samples=samples, progress=False)
    fast = vl.raytrace(pl, lighting, **kw)
    assert "trace_frame_run" in ran  # the extension traced it
    monkeypatch.setenv("VISLIGHT_KERNELS", "jit")
    slow = vl.raytrace(pl, lighting, **kw)
    pl.close()
    _assert_same_frames(fast, slow)
    assert 0.3 < fast.linear[..., 3].mean() < 1.0  # objects, and the background


@pytest.mark.parametrize("points", [3000, 20000])  # 3 lights: serial, then in parts
def test_shade_terms_weights_are_numbas_to_the_bit(monkeypatch, points):
    """``vl.shade_terms``'s per-light weights (the light kernel's ``weights``, on the
    calling thread for few points, in parts on the pool for many) through the extension
    equal numba's kernel bit for bit."""
    monkeypatch.delenv("VISLIGHT_KERNELS", raising=False)
    from vislight.kernel import specification

    ran = []
    real_call, real_map = aot.call, aot.map_calls
    monkeypatch.setattr(aot, "call", lambda name, *a: ran.append(name) or real_call(name, *a))
    monkeypatch.setattr(aot, "map_calls", lambda n, *a: ran.append(n) or real_map(n, *a))
    rng = np.random.default_rng(4)
    p = rng.normal(size=(points, 3))
    n = rng.normal(size=(points, 3))
    lights = [
        vl.PointLight((1, 2, 3), attenuation=(0.5, 0.1, 0.02)),
        vl.SpotLight((0, 0, 4), (0, 0.1, -1), cutoff=40, exponent=3),
        vl.DistantLight((1, -1, -1)),
    ]
    mat = vl.Material(0.1, 0.5, 0.8, 17.0)
    vis = [rng.random(points), None, rng.random(points) > 0.3]
    terms = [vl.shade_terms(p, n, (0.5, -4, 2), lights, mat, visibility=vis, model=m)
             for m in ("phong", "blinn-phong")]  # fmt: skip
    assert "light_weights" in ran
    monkeypatch.setenv("VISLIGHT_KERNELS", "jit")
    specification._COMPILED.clear()  # numba's kernels from here on
    try:
        slow = [vl.shade_terms(p, n, (0.5, -4, 2), lights, mat, visibility=vis, model=m)
                for m in ("phong", "blinn-phong")]  # fmt: skip
    finally:
        specification._COMPILED.clear()
    for fast, jit in zip(terms, slow, strict=True):
        for a, b in zip(fast.diffuse + fast.specular, jit.diffuse + jit.specular, strict=True):
            np.testing.assert_array_equal(a, b)
    assert np.abs(terms[0].specular[0]).max() > 0 and np.abs(terms[0].diffuse[2]).max() > 0


@pytest.mark.parametrize("threads", [1, 2])
def test_area_lights_are_numbas_to_the_bit(monkeypatch, threads):
    """Sized lights (the light kernel's per-point terms, ``sample``, and the shadow rays
    of ``light_rays``) through the extension equal numba's kernels bit for bit: a traced
    image with a spherical point light and a sun, and ``vl.visibility`` of their samples."""
    monkeypatch.delenv("VISLIGHT_KERNELS", raising=False)
    pl, _ = _scene()
    lights = [
        vl.AmbientLight(0.1),
        vl.PointLight((-2.0, 1.0, 3.0), radius=0.3, samples=6),
        vl.DistantLight((0.4, 0.3, -1.0), angle=4.0, samples=5),
    ]
    ran = []
    real_run, real_call = aot.run, aot.call
    monkeypatch.setattr(aot, "run", lambda name, *a: ran.append(name) or real_run(name, *a))
    monkeypatch.setattr(aot, "call", lambda name, *a: ran.append(name) or real_call(name, *a))
    rng = np.random.default_rng(2)
    pts = np.c_[rng.uniform(-2, 2, (300, 2)), np.zeros(300)]
    fast = vl.raytrace(pl, vl.Lighting(lights), max_depth=0, threads=threads, progress=False)
    fast_v = vl.visibility(pts, pl, vl.Lighting(lights))
    assert "light_rays_run" in ran and "light_sample" in ran
    monkeypatch.setenv("VISLIGHT_KERNELS", "jit")
    slow = vl.raytrace(pl, vl.Lighting(lights), max_depth=0, threads=threads, progress=False)
    slow_v = vl.visibility(pts, pl, vl.Lighting(lights))
    pl.close()
    np.testing.assert_array_equal(fast.linear, slow.linear)
    np.testing.assert_array_equal(fast_v, slow_v)
    assert ((0 < fast_v[:, 1]) & (fast_v[:, 1] < 1)).any()  # penumbrae
    assert fast.stats["rays"]["shadow"] > 0


@pytest.mark.parametrize("parallel", [False, True])
def test_one_pass_frame_of_scalar_colours_is_numbas_to_the_bit(monkeypatch, parallel):
    """Scalar colours in the extension's one-pass frame (VTK's colour texture with below-,
    above-range and NaN colours and a log scale, direct colours per point, colours per
    cell, on a mirror sphere and under a mirror floor) equal numba's bit for bit."""
    monkeypatch.delenv("VISLIGHT_KERNELS", raising=False)  # the extension, then numba
    pl, lights = _traced_scene(parallel)
    sphere = pv.Sphere(radius=0.45, center=(-1.2, -0.5, 0.2))
    sphere["h"] = np.where(np.arange(sphere.n_points) % 13 == 0, np.nan, sphere.points[:, 2])
    pl.add_mesh(sphere, scalars="h", clim=[0.0, 0.4], below_color="red", above_color="blue",
                nan_color="magenta", smooth_shading=True, show_scalar_bar=False)  # fmt: skip
    box = pv.Box(bounds=(-0.4, 0.4, 1.2, 2.0, -1.0, -0.2)).triangulate()
    box.cell_data["c"] = np.arange(box.n_cells, dtype=float)
    pl.add_mesh(box, scalars="c", cmap="plasma", show_scalar_bar=False)
    wave = pv.Plane(center=(0, 0, 1.6), i_size=1.5, j_size=1.5, i_resolution=12, j_resolution=12)
    wave["v"] = 10.0 ** (2 * (wave.points[:, 0] + 1))
    pl.add_mesh(wave, scalars="v", log_scale=True, show_scalar_bar=False)
    rgb = pv.Plane(center=(1.5, 1.5, 0.2), i_size=1.0, j_size=1.0)
    rgb = rgb.rotate_x(60, point=(1.5, 1.5, 0.2))
    rgb["rgb"] = (np.abs(rgb.points) * 300 % 255).astype(np.uint8)
    pl.add_mesh(rgb, scalars="rgb", rgb=True)
    from vislight.renderers.raytrace.frame import _color_mode

    assert {_color_mode(m) for m in vl.Scene.from_plotter(pl).meshes} == {0, 1, 2, 3}
    lighting = vl.Lighting(lights, model="blinn-phong")
    ran = []
    real_run = aot.run
    monkeypatch.setattr(aot, "run", lambda name, *a: ran.append((name, real_run(name, *a)))
                        or ran[-1][1])  # fmt: skip
    kw = dict(max_depth=2, alpha=True, progress=False)
    fast = vl.raytrace(pl, lighting, **kw)
    assert ("trace_frame_run", True) in ran  # the extension traced it
    monkeypatch.setenv("VISLIGHT_KERNELS", "jit")
    slow = vl.raytrace(pl, lighting, **kw)
    pl.close()
    _assert_same_frames(fast, slow)


def test_face_normals_compiled_are_numpys_to_the_bit(monkeypatch):
    """Scene extraction's face normals: the extension's loop and the numpy columns give
    the same bits, degenerate (zero) and overflowing (NaN) triangles included."""
    from vislight.plots import _kernels as pk

    monkeypatch.delenv("VISLIGHT_KERNELS", raising=False)
    ball = pv.Sphere(theta_resolution=60, phi_resolution=60)
    pts = np.ascontiguousarray(ball.points, np.float64)
    tris = np.ascontiguousarray(ball.regular_faces, np.int64)
    tris[5] = [tris[5, 0], tris[5, 0], tris[5, 1]]  # degenerate: zero
    pts[tris[9, 0]] = 1e200  # its squares overflow: NaN kept
    fast = np.full((len(tris), 3), -7.0)
    assert pk.compiled is not None and pk.compiled(pts, tris, fast)
    slow = np.full((len(tris), 3), -7.0)
    pk.face_normals_numpy(pts, tris, slow)
    assert np.array_equal(fast, slow, equal_nan=True)
    assert np.array_equal(fast[5], np.zeros(3)) and np.isnan(fast[9]).any()
    unit = np.abs(np.linalg.norm(fast, axis=1) - 1.0) < 1e-12
    assert unit.mean() > 0.95  # but for the triangles about the far point
    assert not pk.compiled(pts[:100].astype(np.float32), tris[:10], fast)  # other types
    monkeypatch.setenv("VISLIGHT_KERNELS", "jit")
    assert not pk.compiled(pts, tris, fast)


def test_a_raytraced_figure_loads_no_numba():
    """A new process's first ray-traced figure (a sphere of more triangles than
    scene.COMPILED_MIN on a plane, a shadow-casting point light) imports neither numba
    nor the whole of VTK: the one-pass frame and the face normals compiled at install."""
    script = (
        "import sys, pyvista as pv, vislight as vl\n"
        "from vislight.plots import scene\n"
        "pl = pv.Plotter(off_screen=True, window_size=(80, 60))\n"
        "pl.add_mesh(pv.Plane(i_size=6, j_size=6))\n"
        "ball = pv.Sphere(center=(0, 0, 1), theta_resolution=200, phi_resolution=200)\n"
        "assert ball.n_cells >= scene.COMPILED_MIN\n"
        "pl.add_mesh(ball, smooth_shading=True)\n"
        "res = vl.raytrace(pl, [vl.AmbientLight(0.1), vl.PointLight((2, -2, 5))])\n"
        "img = res.image\n"
        "assert 'frame' in res.stats['seconds'] and res.stats['rays']['shadow'] > 0\n"
        "assert img.min() < 0.2 < 0.5 < img.max(), 'a shadow on a lit floor'\n"
        "print(sorted(m for m in ('numba', 'vtk', 'vtkmodules.all') if m in sys.modules))\n"
    )
    assert _heavy_modules_loaded(script) == "[]"


def _wavefront_scene():
    """What the wavefront traces: glass, a translucent box, scalar colours, a mirror
    sphere and floor, three shadow-casting light kinds and one casting none."""
    pl, lights = _traced_scene(False)
    glass = pl.add_mesh(pv.Sphere(radius=0.4, center=(-1.2, -0.5, 0.2)))
    vl.set_material(glass, vl.Material(0.1, 0.6, 0.4, 20, transmission=0.5, ior=1.5))
    vl.set_material(pl.add_mesh(pv.Box().translate((0, 1.5, 0))), vl.Material(opacity=0.5))
    wave = pv.Plane(center=(0, 0, 1.6), i_size=1.5, j_size=1.5, i_resolution=12, j_resolution=12)
    wave["h"] = np.sin(wave.points[:, 0] * 3)
    pl.add_mesh(wave, scalars="h", cmap="viridis", show_scalar_bar=False)
    return pl, lights


@pytest.mark.parametrize(("threads", "record"), [(1, False), (2, False), (1, True)])
def test_wavefront_passes_are_numbas_to_the_bit(monkeypatch, threads, record):
    """The wavefront's passes of the extension (each pass per part of its rows on the
    thread pool for ``threads=1``, whole on the tracer's threads for 2) and the light
    kernel's shading equal numba's bit for bit: image, ray counts, recorded rays."""
    monkeypatch.delenv("VISLIGHT_KERNELS", raising=False)  # the extension, then numba
    pl, lights = _wavefront_scene()
    lighting = vl.Lighting(lights)
    monkeypatch.setattr(aot, "threads", lambda: 3)  # three parts where rows allow
    ran = set()
    for name in ("call", "map_calls"):
        real = getattr(aot, name)

        def spy(export, *a, _real=real, _name=name):
            out = _real(export, *a)
            if (out[0] if _name == "call" else out is not None) is True:
                ran.add(export)
            return out

        monkeypatch.setattr(aot, name, spy)
    kw = dict(max_depth=3, alpha=True, threads=threads, record_rays=record, progress=False)
    fast = vl.raytrace(pl, lighting, **kw)
    monkeypatch.setenv("VISLIGHT_KERNELS", "jit")
    slow = vl.raytrace(pl, lighting, **kw)
    pl.close()
    assert "frame" not in fast.stats["seconds"]  # the wavefront traced it
    np.testing.assert_array_equal(fast.linear, slow.linear)
    for key in ("rays", "shadow_skipped", "max_weight"):
        assert fast.stats[key] == slow.stats[key], key
    rays = fast.stats["rays"]
    assert min(rays["shadow"], rays["reflection"], rays["refraction"], rays["transparency"]) > 0
    passes = {"camera_rays", "nearest", "mesh_group", "accumulate", "reflect_rays"}
    passes |= {"shadow_front", "shadow_rays", "shadow_visibility"} if record else {"shadow_cast"}
    if threads == 1:
        assert {f"trace_{p}" for p in passes} | {"light_shade"} <= ran, ran
    assert {"trace_sort_hits", "trace_accumulate_repeated"} <= ran, ran
    if record:
        assert len(fast.rays) == len(slow.rays) > 0
        for got, want in zip(fast.rays, slow.rays, strict=True):
            assert got[0] == want[0]
            for x, y in zip(got[1:], want[1:], strict=True):
                assert (x is None and y is None) or np.array_equal(x, y)
