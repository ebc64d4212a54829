"""The ray tracer's and the light kernel's passes compiled ahead of time
(vislight.rays._aot) against numba's, to the bit (the shader's passes and the ray
queries: tests/test_aot.py)."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.rays import aot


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
def test_area_lights_are_numbas_to_the_bit(monkeypatch, threads, three_light_scene):
    """Sized lights (the light kernel's per-point terms, ``sample``, and the shadow rays
    of ``light_rays``) through the extension equal numba's kernels bit for bit: a traced
    image with a spherical point light and a sun, and ``vl.visibility`` of their samples."""
    monkeypatch.delenv("VISLIGHT_KERNELS", raising=False)
    pl, _ = three_light_scene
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


def test_a_raytraced_figure_loads_no_numba(heavy_modules_loaded):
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
    assert heavy_modules_loaded(script) == "[]"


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
