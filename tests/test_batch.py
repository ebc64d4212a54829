"""``vislight.apps.batch``: many figures, serially and on Dask, byte for byte the same."""

from __future__ import annotations

import json
import os
import threading
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv
from PIL import Image

import vislight as vl
from vislight.apps.batch import MANIFEST, plan, read_pvd
from vislight.apps.cli import main
from vislight.renderers.raytrace import Tracer

SIZE = (64, 48)
FIELDS = ("input", "output", "settings", "backend", "seconds", "rays", "status", "hash")


def _frames(folder: Path, n: int = 12, stem: str = "wave") -> list[Path]:
    """A tiny time series: a surface whose height grows, with its height as scalars."""
    paths = []
    for k in range(n):
        surf = pv.Plane(i_resolution=8, j_resolution=8)
        surf.points[:, 2] = 0.05 * (k + 1) * np.sin(4 * surf.points[:, 0])
        surf["height"] = surf.points[:, 2]
        p = folder / f"{stem}_{k:02d}.vtk"
        surf.save(p)
        paths.append(p)
    return paths


def _pngs(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.glob("*.png"))}


OPTIONS = dict(size=SIZE, backend="raytrace", samples=1, scalars="height")


@pytest.fixture(scope="module")
def series(tmp_path_factory):
    folder = tmp_path_factory.mktemp("series")
    paths = _frames(folder)
    out = folder / "serial"
    manifest = vl.render_many([str(p) for p in paths], out, **OPTIONS)
    return folder, paths, out, manifest


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as c:  # fmt: skip
        yield c


def test_series_is_one_camera_and_one_colour_range(series):
    _, paths, out, manifest = series
    figs = manifest["figures"]
    assert [f["output"] for f in figs] == [f"wave_{k:04d}.png" for k in range(12)]
    assert len({json.dumps(f["settings"]["camera"]) for f in figs}) == 1
    clims = {tuple(f["settings"]["meshes"][0]["clim"]) for f in figs}
    assert len(clims) == 1
    lo, hi = clims.pop()
    heights = np.concatenate([pv.read(p)["height"] for p in paths])
    assert (lo, hi) == (heights.min(), heights.max())
    first, last = (np.asarray(Image.open(out / f["output"])) for f in (figs[0], figs[-1]))
    assert first.shape == (48, 64, 3) and not np.array_equal(first, last)


def test_manifest_is_complete(series):
    _, paths, out, manifest = series
    on_disk = json.loads((out / MANIFEST).read_text())
    assert on_disk["figures"] == json.loads(json.dumps(manifest["figures"]))
    assert manifest["summary"]["ok"] == 12 and manifest["summary"]["failed"] == 0
    for f, p in zip(manifest["figures"], paths, strict=True):
        for field in FIELDS:
            assert f[field] is not None, field
        assert f["input"] == str(p) and f["status"] == "ok" and f["backend"] == "raytrace"
        assert f["rays"] >= 64 * 48 and f["seconds"] > 0 and len(f["hash"]) == 64
        assert (out / f["output"]).is_file()
    assert len({f["hash"] for f in manifest["figures"]}) == 12
    assert not list(out.glob(".*.part*"))  # no temporary file left


def test_resume_skips_finished_figures(series, tmp_path):
    _, paths, out, _ = series
    run = tmp_path / "run"
    run.mkdir()
    for name in ("wave_0000.png", "wave_0001.png", "wave_0002.png"):
        (run / name).write_bytes((out / name).read_bytes())
    m = json.loads((out / MANIFEST).read_text())
    (run / MANIFEST).write_text(json.dumps({**m, "figures": m["figures"][:3]}))
    (run / "wave_0002.png").write_bytes(b"not the figure")  # a damaged output is redone
    again = vl.render_many([str(p) for p in paths], run, **OPTIONS)
    status = [f["status"] for f in again["figures"]]
    assert status == ["skipped", "skipped"] + ["ok"] * 10
    assert _pngs(run) == _pngs(out)
    third = vl.render_many([str(p) for p in paths], run, **OPTIONS)
    assert third["summary"]["skipped"] == 12
    changed = vl.render_many([str(p) for p in paths], run, **{**OPTIONS, "samples": 2})
    assert changed["summary"]["ok"] == 12  # other settings: another hash, rendered again


def test_failed_figure_is_retried_reported_and_does_not_stop(tmp_path, capsys):
    good = tmp_path / "good.vtk"
    pv.Sphere(theta_resolution=8, phi_resolution=8).save(good)
    bad = tmp_path / "bad.vtk"
    pv.Sphere(theta_resolution=8, phi_resolution=8).save(bad)
    scene = tmp_path / "scalars.toml"  # an array that bad.vtk lacks: fails at render time
    scene.write_text('size = [64, 48]\nbackend = "shader"\n[[meshes]]\npath = "bad.vtk"\n'
                     'scalars = "nope"\n')  # fmt: skip
    m = vl.render_many([str(good), str(scene)], tmp_path / "out", size=SIZE, backend="shader",
                       retries=1)  # fmt: skip
    ok, failed = m["figures"]
    assert ok["status"] == "ok" and failed["status"] == "failed"
    assert failed["attempts"] == 2 and "nope" in failed["error"]
    assert m["summary"]["failed"] == 1
    code = main(["render", str(good), str(scene), "--output", str(tmp_path / "cli"),
                 "--size", "64x48", "--backend", "shader", "--retries", "0"])  # fmt: skip
    assert code == 1
    assert "failed: scalars.png" in capsys.readouterr().err


def test_pvd_collection_and_sweep(tmp_path):
    frames = _frames(tmp_path, 3, "step")
    pvd = tmp_path / "run.pvd"
    rows = "".join(f'<DataSet timestep="{0.5 * k}" file="{p.name}"/>' for k, p in
                   enumerate(frames))  # fmt: skip
    pvd.write_text(f'<VTKFile type="Collection"><Collection>{rows}</Collection></VTKFile>')
    assert [t for t, _ in read_pvd(pvd)] == [0.0, 0.5, 1.0]
    scene = tmp_path / "sweep.toml"
    scene.write_text(
        'size = [64, 48]\nbackend = "shader"\n[[lights]]\nkind = "ambient"\ncolor = 0.2\n'
        '[[lights]]\nkind = "point"\nposition = [0, 0, 3]\n[[meshes]]\npath = "step_00.vtk"\n'
        '[sweep]\n"lights.1.position" = [[0, 0, 3], [2, 0, 3]]\ncamera.azimuth = [0, 40]\n'
    )
    jobs = plan([str(pvd), str(scene)], size=SIZE, backend="shader")
    assert [j.output for j in jobs] == ["run_0000.png", "run_0001.png", "run_0002.png",
                                        "sweep-000.png", "sweep-001.png", "sweep-002.png",
                                        "sweep-003.png"]  # fmt: skip
    assert [j.label.get("time") for j in jobs[:3]] == [0.0, 0.5, 1.0]
    assert jobs[5].label["sweep"] == {"lights.1.position": [2, 0, 3], "camera.azimuth": 0}
    assert jobs[5].settings["lighting"]["lights"][1]["position"] == [2.0, 0.0, 3.0]
    m = vl.render_many([str(pvd), str(scene)], tmp_path / "out", size=SIZE, backend="shader")
    assert m["summary"]["ok"] == 7
    imgs = [np.asarray(Image.open(tmp_path / "out" / j.output)) for j in jobs[3:]]
    assert all(not np.array_equal(imgs[0], im) for im in imgs[1:])  # each variant differs


def test_cli_batch_writes_folder_and_manifest(tmp_path, capsys):
    paths = _frames(tmp_path, 2)
    out = tmp_path / "figs"
    code = main(["render", *map(str, paths), "--output", str(out), "--size", "64x48",
                 "--backend", "shader", "--scalars", "height", "--clim=-1,1"])  # fmt: skip
    assert code == 0
    text = capsys.readouterr().out
    assert "wrote 2 figure(s)" in text and "manifest" in text
    m = json.loads((out / MANIFEST).read_text())
    assert [f["settings"]["meshes"][0]["clim"] for f in m["figures"]] == [[-1.0, 1.0]] * 2


def test_series_on_two_workers_is_byte_identical(series, cluster, tmp_path):
    from distributed import Client

    _, paths, out, _ = series
    with Client(cluster) as client:
        m = vl.render_many([str(p) for p in paths], tmp_path / "dask", client=client, **OPTIONS)
    assert m["summary"]["ok"] == 12
    assert _pngs(tmp_path / "dask") == _pngs(out)
    assert len({f["worker"] for f in m["figures"]}) == 2  # both workers rendered


class _KillOnce:
    """Fault injection: the worker that starts figure 5 dies in the middle of it, once."""

    name = "kill-once"

    def __init__(self, marker: str) -> None:
        self.marker = marker

    def transition(self, key, start, finish, **kwargs):
        if finish == "executing" and "figure-5-" in str(key) and not os.path.exists(self.marker):
            Path(self.marker).write_text(str(os.getpid()))
            threading.Timer(0.05, os._exit, (1,)).start()


def test_losing_a_worker_mid_batch_still_gives_every_frame(series, cluster, tmp_path):
    from distributed import Client
    from distributed.diagnostics.plugin import WorkerPlugin

    class KillOnce(_KillOnce, WorkerPlugin):
        pass

    _, paths, out, _ = series
    marker = tmp_path / "killed"
    with Client(cluster) as client:
        client.register_plugin(KillOnce(str(marker)))
        try:
            m = vl.render_many([str(p) for p in paths], tmp_path / "dask", client=client,
                               **OPTIONS)  # fmt: skip
        finally:
            client.unregister_worker_plugin("kill-once")
    assert marker.exists()  # a worker was killed
    failed = [(f["output"], f["error"]) for f in m["figures"] if f["status"] != "ok"]
    assert m["summary"]["ok"] == 12, failed
    assert _pngs(tmp_path / "dask") == _pngs(out)
    assert not list((tmp_path / "dask").glob(".*.part*"))


TILED = """\
size = [128, 96]
backend = "raytrace"
samples = 16
max_depth = 2
[[lights]]
kind = "ambient"
color = 0.1
[[lights]]
kind = "point"
position = [1, 2, 4]
[[meshes]]
path = "ball.vtk"
material = {reflectivity = 0.3}
[[meshes]]
path = "floor.vtk"
"""


@pytest.fixture(scope="module")
def tiled(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tiles")
    pv.Sphere(theta_resolution=16, phi_resolution=16).save(folder / "ball.vtk")
    pv.Plane(center=(0, 0, -0.5), i_size=3, j_size=3).save(folder / "floor.vtk")
    (folder / "poster.toml").write_text(TILED)
    assert main(["render", str(folder / "poster.toml"), "-o", str(folder / "whole.png")]) == 0
    return folder


def test_tiles_stitch_bit_for_bit(tiled):
    m = vl.render_many([str(tiled / "poster.toml")], tiled / "tiles", tiles=3)
    (fig,) = m["figures"]
    assert fig["status"] == "ok" and fig["tiles"] == 3 and fig["backend"] == "raytrace"
    assert (tiled / "tiles" / "poster.png").read_bytes() == (tiled / "whole.png").read_bytes()
    # 128 x 96 pixels at 16 samples are 3 blocks of 4096 pixels: each tile one block
    from vislight.apps.scenefile import build_plotter, load_scene

    pl, lighting = build_plotter(load_scene(tiled / "poster.toml").settings)
    tracer = Tracer(vl.Scene.from_plotter(pl), lighting, max_depth=2)
    pl.close()
    parts = [tracer.render(samples=16, tile=(k, 3)) for k in range(3)]
    assert [p.stats["tile"] for p in parts] == [(0, 4096), (4096, 8192), (8192, 12288)]
    whole = tracer.render(samples=16)
    assert np.array_equal(np.concatenate([p.linear for p in parts]).reshape(96, 128, 3),
                          whole.linear)  # fmt: skip


def test_tiles_on_two_workers(tiled, cluster):
    from distributed import Client

    with Client(cluster) as client:
        m = vl.render_many([str(tiled / "poster.toml")], tiled / "dask-tiles", client=client,
                           tiles=3)  # fmt: skip
    assert m["figures"][0]["status"] == "ok"
    assert (tiled / "dask-tiles" / "poster.png").read_bytes() == (
        tiled / "whole.png").read_bytes()  # fmt: skip


def test_a_sweep_builds_its_bvh_once_per_process(tiled):
    from vislight.rays import embree

    scene = TILED + "[sweep]\ncamera.azimuth = [0, 20, 40]\n"
    (tiled / "turn.toml").write_text(scene.replace("samples = 16", "samples = 1"))
    built = []
    was = embree.GEOMETRY_CACHE
    was.clear()  # geometries kept by earlier tests of this process
    real = embree.Geometry.__init__

    def counting(self, meshes):
        built.append(len(meshes))
        real(self, meshes)

    embree.Geometry.__init__ = counting
    try:
        m = vl.render_many([str(tiled / "turn.toml")], tiled / "turn")
    finally:
        embree.Geometry.__init__ = real
    assert m["summary"]["ok"] == 3 and built == [2]
    assert embree.GEOMETRY_CACHE is was  # the caller's process is left as it was


def test_study_on_a_cluster_times_alone_on_one_worker(cluster, tmp_path, monkeypatch):
    from distributed import Client

    import vislight.apps.study as study
    import vislight.apps.study.report as report

    names = ["err1", "err2", "err3", "time1", "time2"]
    monkeypatch.setattr(study, "EXPERIMENTS", {n: "_study_fake" for n in names})
    monkeypatch.setattr(study, "TIMING", ("time1", "time2"))
    for name in ("rebuild", "write_csv", "write_meta"):  # the fake rows are not the study's
        monkeypatch.setattr(report, name, lambda *a, **k: [])
    lines = []
    with Client(cluster) as client:
        result = study.run_study(tmp_path, only=names, client=client, log=lines.append)
    rows = result["rows"]
    assert len(rows) == 5 and not result["missing"]
    errors, timing = rows[:3], rows[3:]
    assert len({r["variant"] for r in timing}) == 1  # one worker
    assert min(r["start"] for r in timing) >= max(r["end"] for r in errors)  # nothing beside
    assert timing[1]["start"] >= timing[0]["end"]  # one after another
    assert any("fake ran in" in line for line in lines)


def test_a_series_in_a_scene_file_keeps_the_scene_camera_and_clim(tmp_path):
    frames = _frames(tmp_path, 3, "step")
    pv.Plane(center=(0, 0, -0.3), i_size=4, j_size=4).save(tmp_path / "floor.vtk")
    scene = tmp_path / "run.toml"
    scene.write_text(
        'size = [64, 48]\nbackend = "shader"\n'
        "[camera]\nposition = [3, -3, 3]\nfocal_point = [0, 0, 0]\nview_up = [0, 0, 1]\n"
        '[[meshes]]\npath = "floor.vtk"\n'
        '[[meshes]]\npath = "step_*.vtk"\nscalars = "height"\nclim = [-1, 1]\n'
    )
    jobs = plan([str(scene)])
    assert [j.output for j in jobs] == ["run_0000.png", "run_0001.png", "run_0002.png"]
    for j, f in zip(jobs, frames, strict=True):
        floor, mesh = j.settings["meshes"]
        assert mesh["path"] == str(f) and mesh["clim"] == [-1.0, 1.0] and "series" not in mesh
        assert j.settings["camera"]["position"] == [3.0, -3.0, 3.0]
        assert "bounds" not in j.settings["camera"]  # the scene's camera, not a fitted one
    free = tmp_path / "free.toml"  # no camera in the scene: fitted to all frames and the floor
    free.write_text(scene.read_text().split("[camera]")[0] + "[[meshes]]\npath = 'floor.vtk'\n"
                    "[[meshes]]\npath = 'step_*.vtk'\n")  # fmt: skip
    (j0, *_rest) = plan([str(free)])
    assert j0.settings["camera"]["bounds"][:2] == [-2.0, 2.0]  # the 4 x 4 floor
    m = vl.render_many([str(scene)], tmp_path / "out")
    assert m["summary"]["ok"] == 3


def test_a_temporary_file_left_by_a_killed_worker_is_removed(tmp_path):
    good = tmp_path / "good.vtk"
    pv.Sphere(theta_resolution=8, phi_resolution=8).save(good)
    out = tmp_path / "out"
    out.mkdir()
    junk = out / ".good.png.abc123.part.png"  # what a worker killed mid-write leaves
    junk.write_bytes(b"\x89PNG partial")
    m = vl.render_many([str(good)], out, size=SIZE, backend="shader")
    assert m["summary"]["ok"] == 1 and not junk.exists() and (out / "good.png").is_file()
