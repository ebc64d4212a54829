"""``vislight study``: the measured accuracy-versus-time study."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

import vislight as vl
from vislight.apps.cli import main
from vislight.apps.study import COLUMNS, REQUIRED, run_study
from vislight.apps.study import colour as colour_study
from vislight.apps.study.common import image_error
from vislight.apps.study.exact import camera_rays, exact_image, sphere_scene
from vislight.apps.study.precision import local_phong

ISSUE_COLUMNS = ("experiment", "variant", "triangles", "time_ms", "delta_e_mean",
                 "delta_e_p95", "max_abs_255")  # fmt: skip


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    status = main(["study", "--quick", "--output", str(out)])
    with (out / "study.csv").open(encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        header = reader.fieldnames
        rows = list(reader)
    return {"status": status, "out": out, "header": header, "rows": rows}


def test_quick_runs_and_writes_csv_md_and_plots(quick):
    assert quick["status"] == 0
    out = quick["out"]
    md = (out / "study.md").read_text(encoding="utf-8")
    assert "| variant |" in md and "## interpolation" in md and "Machine:" in md
    pngs = sorted(p.name for p in out.glob("*.png"))
    for name in ("interpolation_pareto.png", "specular.png", "precision.png", "scaling.png"):
        assert name in pngs
        assert (out / name).stat().st_size > 10_000  # a real plot, not an empty canvas
        assert f"]({name})" in md


def test_table_has_the_expected_columns_and_finite_values(quick):
    header, rows = quick["header"], quick["rows"]
    assert list(header) == list(COLUMNS)
    assert set(ISSUE_COLUMNS) <= set(header)
    assert len(rows) > 50
    experiments = {r["experiment"] for r in rows}
    assert {"interpolation", "specular", "precision", "shadows", "scaling"} <= experiments
    for r in rows:
        for key in REQUIRED:
            value = float(r[key])
            assert math.isfinite(value), (r["experiment"], r["variant"], key, r[key])
        assert float(r["time_ms"]) > 0
        assert r["renderer"] and r["machine"] and r["reproduce"].startswith("vislight study")


def _sphere(rows, renderer):
    out = {}
    for r in rows:
        if (r["experiment"], r["scene"], r["renderer"]) == ("interpolation", "sphere", renderer):
            out.setdefault(int(r["triangles"]), {})[r["variant"]] = float(r["delta_e_mean"])
    return out


def test_sphere_error_order_is_physical_flat_gouraud_phong(quick):
    checked = 0
    for renderer in ("numpy+embree", "shader"):
        by_res = _sphere(quick["rows"], renderer)
        if renderer == "numpy+embree":
            assert len(by_res) >= 3
        for tri, err in by_res.items():
            assert err["flat"] > err["gouraud"] > err["phong"], (renderer, tri, err)
            checked += 1
    assert checked >= 3


def test_error_falls_as_the_mesh_is_refined(quick):
    by_res = _sphere(quick["rows"], "numpy+embree")
    tris = sorted(by_res)
    for interp in ("flat", "gouraud", "phong"):
        errs = [by_res[t][interp] for t in tris]
        assert errs[0] > errs[-1], (interp, errs)


def test_phong_on_the_plane_is_exact_and_gouraud_is_not(quick):
    rows = [r for r in quick["rows"] if r["experiment"] == "interpolation"
            and r["scene"] == "plane" and r["renderer"] == "numpy+embree"]  # fmt: skip
    phong = [float(r["delta_e_mean"]) for r in rows if r["variant"] == "phong"]
    gouraud = [float(r["delta_e_mean"]) for r in rows if r["variant"] == "gouraud"]
    assert max(phong) < 0.05
    assert min(gouraud) > 1.0


def test_precision_eye_space_beats_world_space_far_away(quick):
    rows = [r for r in quick["rows"] if r["experiment"] == "precision"]
    far = max(float(r["offset"]) for r in rows)
    err = {(r["variant"], r["renderer"]): float(r["delta_e_mean"]) for r in rows
           if float(r["offset"]) == far}  # fmt: skip
    assert err[("float32-world", "numpy")] > 0.1
    assert err[("float32-eye", "numpy")] < 0.05
    assert err[("float64-world", "numpy")] < 0.05
    # the GPU keeps float64 data precise (VTK shifts the coordinates); float32 data is lost
    gpu64, gpu32 = (
        err[("gpu, float64 mesh", "vtk-builtin")],
        err[("gpu, float32 mesh", "vtk-builtin")],
    )
    near = {(r["variant"], r["renderer"]): float(r["delta_e_mean"]) for r in rows
            if float(r["offset"]) == 0}  # fmt: skip
    assert gpu64 < near[("gpu, float64 mesh", "vtk-builtin")] + 0.05
    assert gpu32 > gpu64 + 0.3


def test_exact_camera_model_matches_vtk_pixel_for_pixel():
    scene = sphere_scene()
    pl = scene.plotter((160, 120), 200)
    vl.Lighting(scene.lights).apply(pl, backend="vtk")
    pl.render()
    img = np.asarray(pl.screenshot(return_img=True))[..., :3]
    covered = ~np.isnan(pl.get_image_depth(fill_value=np.nan))
    ref, ids, _ = exact_image(scene, camera_rays(pl))
    pl.close()
    assert (covered != (ids == 0)).sum() <= 4  # the same pixels are the sphere's
    stats = image_error(img, ref, covered & (ids == 0))
    assert stats["delta_e_mean"] < 0.1
    assert stats["max_abs_255"] <= 2


def test_local_phong_in_float64_is_the_reference():
    rng = np.random.default_rng(1)
    p = rng.normal(size=(200, 3))
    n = rng.normal(size=(200, 3))
    lights = [vl.AmbientLight(0.1), vl.PointLight((2, 1, 3), attenuation=(1, 0.1, 0.05)),
              vl.PointLight((-3, 0, 1), color=(0.5, 0.7, 1.0))]  # fmt: skip
    mat = vl.Material(ambient=0.2, diffuse=0.6, specular=0.5, shininess=20, color="orange")
    ours = local_phong(p, n, (0, 0, 5), lights, mat, np.float64)
    ref = vl.shade(p, n, (0, 0, 5), lights, mat)
    np.testing.assert_allclose(ours, ref, atol=1e-12)


def test_missing_dependency_is_reported_not_faked(tmp_path, monkeypatch):
    monkeypatch.setattr(colour_study, "bench_path", lambda: tmp_path / "absent.py")
    result = run_study(tmp_path, quick=True, only=["colour"], log=lambda s: None)
    assert result["rows"] == []
    assert "colour" in result["missing"]
    assert "not measured" in (tmp_path / "study.md").read_text(encoding="utf-8")


def test_unknown_experiment_is_rejected(tmp_path):
    with pytest.raises(ValueError, match="only"):
        run_study(tmp_path, quick=True, only=["nope"])


def test_partial_run_keeps_the_other_experiments_and_replot_rebuilds(quick, tmp_path):
    import shutil

    from vislight.apps.study import replot

    out = tmp_path / "study"
    shutil.copytree(quick["out"], out)
    before = [r for r in quick["rows"] if r["experiment"] != "shadows"]
    result = run_study(out, quick=True, only=["shadows"], log=lambda s: None)
    rows = list(csv.DictReader((out / "study.csv").open(encoding="utf-8")))
    assert len([r for r in rows if r["experiment"] != "shadows"]) == len(before)
    assert len([r for r in rows if r["experiment"] == "shadows"]) == len(
        [r for r in result["rows"] if r["experiment"] == "shadows"]
    )
    assert [r["triangles"] for r in rows if r["experiment"] == "interpolation"] == [
        r["triangles"] for r in before if r["experiment"] == "interpolation"
    ]  # integers stay integers through the merge
    (out / "study.md").unlink()
    paths = replot(out)
    assert (out / "study.md").exists() and any(p.name == "scaling.png" for p in paths)
