"""Each backend's limits (vislight.renderers.registry): what cannot work is refused early."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.core import limits
from vislight.core.limits import ResourceLimitError
from vislight.renderers import registry


def test_huge_raytrace_refused_before_allocating():
    pl = pv.Plotter(off_screen=True, window_size=(16, 12))
    pl.add_mesh(pv.Sphere(theta_resolution=6, phi_resolution=6))
    with pytest.raises(ResourceLimitError, match=r"100000x100000 needs about .* GiB.*available"):
        vl.raytrace(pl, vl.PointLight((0, 0, 5)), size=(100_000, 100_000))
    pl.close()


@pytest.mark.parametrize("backend", ["vtk", "shader"])
def test_gl_window_past_the_framebuffer_limit_refused(backend):
    pl = pv.Plotter(off_screen=True, window_size=(registry.GL_MAX_SIZE + 1, 16))
    pl.add_mesh(pv.Sphere(theta_resolution=6, phi_resolution=6))
    lighting = vl.Lighting([vl.PointLight((0, 0, 5))])
    match = r"16385x16 is larger than the GL backends.*raytrace"
    with pytest.raises(ResourceLimitError, match=match):
        lighting.apply(pl, backend=backend)
    pl.close()


@pytest.mark.parametrize("backend", ["vtk", "shader"])
def test_gl_window_beyond_memory_refused(backend, monkeypatch):
    monkeypatch.setattr(limits, "available_memory", lambda: 1 << 20)  # 1 MiB free
    pl = pv.Plotter(off_screen=True, window_size=(400, 300))
    pl.add_mesh(pv.Sphere(theta_resolution=6, phi_resolution=6))
    with pytest.raises(ResourceLimitError, match=r"window_size 400x300 needs about .* GiB"):
        vl.Lighting([vl.PointLight((0, 0, 5))]).apply(pl, backend=backend)
    pl.close()


def test_memory_estimate_grows_with_pixels_and_samples():
    per_px = registry.REGISTRY["raytrace"].limits.bytes_per_pixel
    assert registry.image_bytes(200, 100, "raytrace") == 200 * 100 * per_px
    assert registry.image_bytes(10, 10, "vtk", multi_samples=8) > registry.image_bytes(
        10, 10, "vtk"
    )
    assert registry.image_bytes(10, 10, "raytrace", multi_samples=8) == 100 * per_px


@pytest.mark.parametrize("backend", ["vtk", "shader"])
def test_too_many_lights_refused_with_the_alternative(backend):
    n = registry.REGISTRY[backend].limits.max_lights + 1
    lights = [vl.PointLight((i, 0, 5), intensity=0.01) for i in range(n)]
    pl = pv.Plotter(off_screen=True, window_size=(16, 12))
    pl.add_mesh(pv.Sphere(theta_resolution=6, phi_resolution=6))
    match = rf"{n} lights, the '{backend}' backend.*raytrace"
    with pytest.raises(ResourceLimitError, match=match):
        vl.Lighting(lights).apply(pl, backend=backend)
    pl.close()


def test_ambient_lights_do_not_count():
    limit = registry.REGISTRY["vtk"].limits.max_lights
    lights = [vl.AmbientLight(0.001) for _ in range(limit + 5)] + [vl.PointLight((0, 0, 5))]
    pl = pv.Plotter(off_screen=True, window_size=(16, 12))
    pl.add_mesh(pv.Sphere(theta_resolution=6, phi_resolution=6))
    vl.Lighting(lights).apply(pl, backend="vtk")
    pl.close()


def test_the_raytracer_takes_many_lights():
    lights = [vl.PointLight((i * 0.01, 0, 5), intensity=0.002) for i in range(500)]
    pl = pv.Plotter(off_screen=True, window_size=(12, 10))
    pl.add_mesh(pv.Sphere(theta_resolution=6, phi_resolution=6))
    img = vl.raytrace(pl, lights, max_depth=0, shadows=False).image
    assert img.shape == (10, 12, 3) and np.all(np.isfinite(img))
    pl.close()


def _gl_image(backend: str, intensity: float) -> np.ndarray:
    pl = pv.Plotter(off_screen=True, window_size=(64, 48))
    pl.ren_win.SetMultiSamples(0)
    pl.add_mesh(pv.Sphere())
    pl.add_mesh(pv.Plane(center=(0, 0, -0.6)))
    vl.Lighting([vl.PointLight((1, 1, 3), intensity=intensity)]).apply(pl, backend=backend)
    pl.render()
    img = pl.screenshot(return_img=True)
    pl.close()
    return img


@pytest.mark.parametrize("backend", ["vtk", "shader"])
def test_float32_overflow_clamped_with_a_warning(backend):
    ref = _gl_image(backend, 1e30)
    with pytest.warns(vl.ApproximationWarning, match=r"1e\+39 exceeds .* float32"):
        img = _gl_image(backend, 1e39)
    assert np.array_equal(img, ref)
    with warnings.catch_warnings():
        warnings.simplefilter("error", vl.ApproximationWarning)
        _gl_image(backend, 1e29)  # within float32: no warning


@pytest.mark.parametrize("scale, ok", [(1e-30, False), (1e-9, True), (1e11, True), (1e30, False)])
def test_raytrace_scene_extent(scale, ok):
    s = pv.Sphere(theta_resolution=8, phi_resolution=8)
    s.points = s.points.astype(np.float64) * scale
    pl = pv.Plotter(off_screen=True, window_size=(24, 18))
    pl.add_mesh(s)
    pl.reset_camera()
    lights = [vl.PointLight(tuple(np.array([1.0, 2.0, 3.0]) * scale))]
    if ok:
        res = vl.raytrace(pl, lights, max_depth=0, alpha=True)
        assert res.linear[..., 3].mean() > 0.1  # the sphere is there
    else:
        with pytest.raises(ResourceLimitError, match="the ray tracer draws scenes"):
            vl.raytrace(pl, lights, max_depth=0)
    pl.close()


@pytest.mark.parametrize(
    "value, error",
    [(True, TypeError), (2.0, TypeError), ("3", TypeError), (0, ValueError),
     (limits.MAX_SAMPLES + 1, ResourceLimitError)],
)  # fmt: skip
def test_check_count_names_the_field_and_the_limit(value, error):
    with pytest.raises(error, match=r"samples must be an integer in 1\.\.4096"):
        limits.check_count(value, "samples", 1, limits.MAX_SAMPLES, "MAX_SAMPLES")
    assert limits.check_count(np.int64(7), "samples", 1, limits.MAX_SAMPLES) == 7


def test_workers_are_bounded_by_the_cores_here():
    n = limits.max_workers()
    assert n == limits.WORKERS_PER_CORE * limits.cpu_count() >= limits.WORKERS_PER_CORE
    assert limits.check_workers(n) == n
    with pytest.raises(ResourceLimitError, match=f"1..{n}, got {n + 1}"):
        limits.check_workers(n + 1)


def test_actor_scales_warn_only_past_the_fraction():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert limits.check_actor_scales({"a": 1e-5, "b": 10.0}, 10.0) == []
        assert limits.check_actor_scales({"a": 1.0}, float("inf")) == []
    with pytest.warns(vl.ApproximationWarning, match=r"actor 'a' .* set by 'b'"):
        assert limits.check_actor_scales({"a": 1e-6, "b": 10.0}, 10.0) == ["a"]
