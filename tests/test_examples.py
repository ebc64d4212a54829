"""The teaching demos: every example runs and writes a real picture (teach itself: test_teach.py).

The examples are run in-process (``main(argv)``) in a temporary folder at a
small size with MSAA off; one is also run as a script, the way a reader runs it.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv

import vislight as vl
from vislight.apps import teach
from vislight.apps.teach.lightcheck import light_problems

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
NAMES = [
    "interpolation",
    "specular_models",
    "light_types",
    "attenuation",
    "spotlight",
    "point_vectors",
    "normal_matrix",
    "raytrace_depth",
    "soft_shadows",
    "ambient_occlusion",
    "colour_temperatures",
    "report_figure",
    "every_element",
    "scene_file",
    "takeover_light_kit",
]


def path_of(name: str) -> Path:
    """An example's script, wherever its gallery section puts it (examples/SECTION/NAME.py)."""
    (path,) = EXAMPLES.glob(f"*/{name}.py")
    return path


def load(name: str):
    spec = importlib.util.spec_from_file_location(f"vislight_example_{name}", path_of(name))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def read_png(path: Path) -> np.ndarray:
    from matplotlib.image import imread

    return imread(path)[..., :3]


def assert_real_picture(img: np.ndarray) -> None:
    """Neither empty nor uniform: many colours, a wide range, real structure."""
    assert img.shape[0] >= 100 and img.shape[1] >= 100, img.shape
    flat = img.reshape(-1, 3)
    assert float(flat.std()) > 0.05
    assert float(np.ptp(flat)) > 0.5
    assert len(np.unique((flat * 255).round().astype(np.uint8), axis=0)) > 200


def test_every_example_is_tested():
    assert sorted(p.stem for p in EXAMPLES.glob("*/*.py")) == sorted(NAMES)


@pytest.mark.parametrize("name", NAMES)
def test_example_writes_a_picture(name, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    size = "160x120" if name != "point_vectors" else "240x220"
    assert load(name).main(["--size", size, "--msaa", "0"]) == 0
    out = tmp_path / f"{name}.png"  # the default output: the current folder
    assert out.is_file()
    assert f"wrote {out.name}" in capsys.readouterr().out
    assert_real_picture(read_png(out))
    assert light_problems(out) == []  # the light shows (docs/check_site.py's check too)


def test_example_runs_as_a_script_with_output_and_show(tmp_path):
    out = tmp_path / "sub" / "att.png"
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = subprocess.run(
        [
            sys.executable,
            str(path_of("attenuation")),
            "--size",
            "160x120",
            "--msaa",
            "0",
            "--output",
            str(out),
            "--show",
            "--backend",
            "reference",
        ],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert "no display" in proc.stdout  # --show without a display: says so, no window
    assert_real_picture(read_png(out))


def test_point_vectors_example_prints_the_dot_products(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    module = load("point_vectors")
    assert module.main(["--size", "200x180", "--msaa", "0", "--theta", "-70", "--phi", "64"]) == 0
    text = capsys.readouterr().out
    p, n = module.surface_point(-70, 64)
    pv_ = teach.point_vectors(p, n, module.EYE, module.LIGHTS[1])
    assert f"n.l = {pv_.n_dot_l:.3f}" in text
    assert f"r.v = {pv_.r_dot_v:.3f}" in text
    assert f"n.h = {pv_.n_dot_h:.3f}" in text


def test_bad_size_is_a_clear_error(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        load("light_types").main(["--size", "big"])
    assert exc.value.code == 2
    assert "size must look like" in capsys.readouterr().err


def test_missing_backend_is_a_clear_failure_not_a_substitute(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "vislight.renderers.shader", None)  # import fails
    assert not teach.available("shader")
    assert teach.resolve_backend("auto") == "vtk"
    status = teach.run_example(load("interpolation").main, ["--size", "64x48"])
    assert status == 3
    err = capsys.readouterr().err
    assert "backend 'shader'" in err and "does not fake" in err


def test_shader_gouraud_matches_the_reference_gouraud_panel():
    """The claim of the interpolation demo: shader Gouraud = shade() at the vertices."""
    demo = load("interpolation")
    sphere = demo.low_poly_sphere()
    colours = vl.shade(sphere.points, sphere.point_data["Normals"], demo.CAMERA[0], demo.LIGHTS,
                       demo.MATERIAL)  # fmt: skip  # fmt: skip
    # The reference draws 8-bit vertex colours, clamped before interpolation: exact
    # where no vertex exceeds 1, which the demo's scene keeps.
    assert colours.max() <= 1.0
    lighting = vl.Lighting(demo.LIGHTS, interpolation="gouraud", two_sided=False)
    fig = teach.compare(
        sphere,
        [{"title": "shader", "backend": "shader"}, {"title": "reference", "backend": "reference"}],
        lighting=lighting, material=demo.MATERIAL, size=(160, 120), multi_samples=0,
        camera=demo.CAMERA,
    )  # fmt: skip
    a, b = (im.astype(int) for im in fig.vislight_images)
    diff = np.abs(a - b).max(axis=-1)
    assert (a.max(axis=-1) > 40).mean() > 0.2  # the sphere covers the panel: not vacuous
    assert a.max() > 200  # and the vertex highlight is in it
    assert np.percentile(diff, 99) <= 2


@pytest.mark.parametrize(
    "opts", [dict(model="phong"), dict(model="blinn-phong", blinn_scale=4.0),
             dict(model="blinn-phong", blinn_scale=1.0)],
)  # fmt: skip
def test_specular_profile_lines_match_the_rendered_pixels(opts):
    """The specular demo's claim: its plotted lines are what the panels show."""
    demo = load("specular_models")
    size = (160, 120)
    cols, p, n = demo.row_points(size)
    m = demo.material_for(20.0)
    lighting = vl.Lighting([demo.LIGHT], interpolation="phong", **opts)
    img = teach.render_panel(
        pv.Sphere(radius=1.0, theta_resolution=180, phi_resolution=120),
        lighting,
        backend="shader",
        material=m,
        size=size,
        camera=demo.CAMERA,
        view_angle=demo.VIEW_ANGLE,
        multi_samples=0,
        background=(0, 0, 0),
    )
    measured = img[size[1] // 2, cols, 0] / 255.0
    expected = np.minimum(vl.shade(p, n, demo.EYE, [demo.LIGHT], m, **opts)[:, 0], 1.0)
    inner = slice(2, -2)  # the silhouette pixels are partly sphere, partly background
    assert expected.max() > 0.8 and len(cols) > 60
    np.testing.assert_allclose(measured[inner], expected[inner], atol=3.0 / 255)


def test_normal_matrix_demo_normals_against_the_analytic_ellipsoid():
    """Right normals are the ellipsoid's gradient direction; M n is not."""
    demo = load("normal_matrix")
    right, wrong = demo.ellipsoid("right"), demo.ellipsoid("wrong")
    a2 = np.diag(demo.M) ** 2
    grad = right.points / a2  # gradient of x^2/a^2 + y^2/b^2 + z^2/c^2
    grad /= np.linalg.norm(grad, axis=1, keepdims=True)
    np.testing.assert_allclose(right.point_data["Normals"], grad, atol=1e-6)
    err = demo.angle_error_deg(wrong, right)
    assert err.max() > 45 and np.all(np.isfinite(err))
    np.testing.assert_allclose(np.linalg.norm(wrong.point_data["Normals"], axis=1), 1.0)
