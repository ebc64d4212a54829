"""Many figures in one run: mesh files, scene files, time series and sweeps, on Dask.

:func:`plan` turns inputs into figure jobs: a mesh file is one figure; a scene
file one, or one per combination of its ``[sweep]``; a time series (a ParaView
``.pvd`` collection, a glob such as ``"run/frame_*.vtk"``, or numbered files
given together) one per frame, all frames with one camera (fitted to the union
of the frames' bounds) and one colour range (the union of the frames' scalar
ranges), unless the scene or ``clim=`` fixes them. :func:`render_many` renders
the jobs, in this process or on a Dask cluster, and writes one PNG per figure
and ``manifest.json`` into the output folder.

Each job carries a hash of what produces it (its settings with every input
file replaced by the digest of its bytes, and the versions of vislight, VTK
and numpy); a run skips a figure whose output exists with the hash and PNG
digest the manifest recorded, so an interrupted batch resumes. A failing
figure is retried, then recorded as failed; it never stops the batch.

Images do not depend on the process, the number of threads or the worker that
renders them: the same batch gives the same bytes serially and on a cluster
(``docs/batch.md``).

Examples
--------
>>> import os, tempfile
>>> import pyvista as pv
>>> import vislight as vl
>>> d = tempfile.mkdtemp()
>>> for k in range(3):
...     pv.Sphere(center=(k, 0, 0)).save(os.path.join(d, f"f_{k}.vtk"))
>>> jobs = vl.batch.plan([os.path.join(d, "f_*.vtk")], size=(64, 48), backend="shader")
>>> [j.output for j in jobs]
['f_0000.png', 'f_0001.png', 'f_0002.png']
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import dataclasses
import functools
import glob
import hashlib
import json
import os
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vislight.io.series import GLOB as _GLOB
from vislight.io.series import NUMBERED as _NUMBERED
from vislight.io.series import frames_of, read_pvd
from vislight.io.series import numbered as _numbered

__all__ = ["FigureJob", "add_arguments", "plan", "render_many", "run"]

#: Name of the manifest written into the output folder.
MANIFEST = "manifest.json"

#: Mesh-file options that ``plan`` passes to each mesh figure (and series frame).
MESH_OPTIONS = ("scalars", "cmap", "clim", "material", "interpolation")
#: Figure options (as in a scene file) that ``plan`` passes to mesh figures.
FIGURE_OPTIONS = ("size", "backend", "samples", "max_depth", "seed", "shadows", "encoding")


# --------------------------------------------------------------------------- jobs
@dataclasses.dataclass
class FigureJob:
    """One figure to render.

    Attributes
    ----------
    index : int
        Position in the batch.
    input : str
        What it comes from: a file, ``"run.pvd"`` with ``frame``, a scene with ``sweep``.
    output : str
        PNG file name inside the output folder.
    settings : dict
        The validated scene settings (:class:`vislight.apps.scenefile.SceneSpec`).
    label : dict
        ``frame``/``time`` of a series frame, the ``sweep`` values of a sweep.
    hash : str
        SHA-256 of what produces the figure (see the module docstring).
    """

    index: int
    input: str
    output: str
    settings: dict[str, Any]
    label: dict[str, Any]
    hash: str = ""

    @property
    def key(self) -> str:
        """The Dask task key (readable: index and hash)."""
        return f"vislight-figure-{self.index}-{self.hash[:16]}"


def file_digest(path: str | Path) -> str:
    """SHA-256 of a file's bytes (hex); within one :func:`plan`, each file is read once."""
    if _DIGESTS is None:
        return _digest(path)
    key = os.path.abspath(path)
    if key not in _DIGESTS:
        _DIGESTS[key] = _digest(path)
    return _DIGESTS[key]


#: The digests of the files one plan() has read (None outside a plan).
_DIGESTS: dict[str, str] | None = None


def _digest(path: str | Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


@functools.cache
def _versions() -> dict[str, str]:
    from vtkmodules.vtkCommonCore import vtkVersion

    import vislight

    return {"vislight": vislight.__version__, "vtk": vtkVersion.GetVTKVersion(),
            "numpy": np.__version__}  # fmt: skip


def job_hash(settings: Mapping[str, Any], digests: Mapping[str, str]) -> str:
    """The hash of what produces a figure: settings (paths -> digests) and versions."""
    s = json.loads(json.dumps(settings))
    for m in s["meshes"]:
        m["path"] = digests[m["path"]]
    blob = json.dumps({"settings": s, "versions": _versions()}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()


def _is_scene(path: str) -> bool:
    return Path(path).suffix.lower() == ".toml"


def scan_frame(paths: Sequence[str], scalars: str | None) -> dict[str, Any]:
    """Bounds, scalar range and digests of one frame's files (a task of its own)."""
    from vislight.io.meshfile import read_mesh

    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    rng = [np.inf, -np.inf]
    for p in paths:
        mesh = read_mesh(p, surface=True)
        b = np.asarray(mesh.bounds, dtype=np.float64)
        lo, hi = np.minimum(lo, b[0::2]), np.maximum(hi, b[1::2])
        if scalars is not None:
            if scalars not in mesh.array_names:
                raise ValueError(f"scalars: {scalars!r} is not an array of {p!r}; "
                                 f"has {mesh.array_names}")  # fmt: skip
            a = np.asarray(mesh[scalars], dtype=np.float64)
            a = np.linalg.norm(a, axis=-1) if a.ndim > 1 else a
            if a.size:
                rng = [min(rng[0], float(np.nanmin(a))), max(rng[1], float(np.nanmax(a)))]
    return {"bounds": [float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1]),
                       float(lo[2]), float(hi[2])],
            "range": rng if np.isfinite(rng).all() else None,
            "digests": {p: file_digest(p) for p in paths}}  # fmt: skip


def _series_jobs(
    name: str,
    frames: Sequence[tuple[float | int, list[str]]],
    template: Mapping[str, Any],
    mapper: Callable,
    fixed_camera: bool,
    index: int = 0,
) -> list[tuple[str, dict, dict, dict]]:
    """Per frame: (output stem, settings, label, digests); one camera and colour range.

    ``template["meshes"][index]`` is the series' mesh: each frame puts its files (the
    parts of a ``.pvd`` timestep) in its place; the other meshes stay as they are and
    count in the camera's bounds.
    """
    import copy

    from vislight.io.meshfile import read_mesh

    mesh_t = {k: v for k, v in template["meshes"][index].items() if k != "series"}
    static = [m for k, m in enumerate(template["meshes"]) if k != index]
    scans = mapper(scan_frame, [(files, mesh_t.get("scalars")) for _, files in frames])
    boxes = [s["bounds"] for s in scans]
    boxes += [list(read_mesh(m["path"], m.get("dataset"), surface=True).bounds) for m in static]
    lo = np.min([b[0::2] for b in boxes], axis=0)
    hi = np.max([b[1::2] for b in boxes], axis=0)
    union = [float(x) for pair in zip(lo, hi, strict=True) for x in pair]
    ranges = [s["range"] for s in scans if s["range"] is not None]
    clim = None
    if ranges:
        clim = [min(r[0] for r in ranges), max(r[1] for r in ranges)]
        if not clim[0] < clim[1]:
            clim = [clim[0], clim[0] + 1.0]
    static_digests = {m["path"]: file_digest(m["path"]) for m in static}
    out = []
    for n, ((t, files), scan) in enumerate(zip(frames, scans, strict=True)):
        s = copy.deepcopy(dict(template))
        parts = []
        for f in files:
            m = {**copy.deepcopy(mesh_t), "path": f}
            if "scalars" in m and "clim" not in mesh_t and clim is not None:
                m["clim"] = clim
            parts.append(m)
        s["meshes"] = s["meshes"][:index] + parts + s["meshes"][index + 1 :]
        if not fixed_camera:
            s["camera"]["bounds"] = union
        digests = {**static_digests, **scan["digests"]}
        out.append((f"{name}_{n:04d}", s, {"frame": n, "time": t}, digests))
    return out


def _serial_map(fn: Callable, args: Sequence[tuple]) -> list[Any]:
    return [fn(*a) for a in args]


def plan(
    inputs: Sequence[str | Path],
    *,
    mapper: Callable | None = None,
    series: bool = True,
    **options: Any,
) -> list[FigureJob]:
    """Figure jobs for ``inputs`` (mesh files, scene files, ``.pvd``, globs).

    Parameters
    ----------
    inputs : sequence of path
        Numbered mesh files given together (``f_1.vtk f_2.vtk ...``) form a series
        unless ``series=False``.
    mapper : callable, optional
        ``mapper(fn, list of argument tuples) -> list of results``: where the
        series frames are scanned (bounds, ranges, digests); by default here.
    **options
        For mesh files and series: ``scalars``, ``cmap``, ``clim``, ``material``,
        ``interpolation``, ``size``, ``backend``, ``samples``, ``max_depth``,
        ``seed``, ``shadows``, ``encoding``. Scene files carry their own settings.
    """
    global _DIGESTS
    outer, _DIGESTS = _DIGESTS, {} if _DIGESTS is None else _DIGESTS
    try:
        return _plan(inputs, mapper=mapper, series=series, **options)
    finally:
        _DIGESTS = outer


def _plan(
    inputs: Sequence[str | Path], *, mapper: Callable | None, series: bool, **options: Any
) -> list[FigureJob]:
    from vislight.apps.scenefile import expand_sweep, load_scene, scene_from_mesh

    mapper = mapper or _serial_map
    unknown = set(options) - set(MESH_OPTIONS) - set(FIGURE_OPTIONS)
    if unknown:
        raise TypeError(f"plan: unknown option(s) {sorted(unknown)}")
    if not inputs:
        raise ValueError("inputs: nothing to render")
    expanded: list[str | list[str]] = []
    for item in inputs:
        text = str(item)
        if _GLOB.search(text) and not Path(text).exists():
            found = sorted(glob.glob(text))
            if not found:
                raise ValueError(f"inputs: {text!r} matches no file")
            groups = _numbered(found)
            expanded.extend(groups if series else [[f] for f in found])
            continue
        if not Path(text).is_file():
            raise ValueError(f"inputs: no such file {text!r}")
        expanded.append(text)
    # Numbered files given one by one (a shell glob) form series too.
    flat: list[list[str]] = []
    loose = [x for x in expanded if isinstance(x, str)]
    grouped = {tuple(g) for g in (_numbered(loose) if series else [])}
    seen: set[str] = set()
    for x in expanded:
        if isinstance(x, list):
            flat.append(x)
            continue
        if x in seen:
            continue
        group = next((list(g) for g in grouped if x in g), [x])
        seen.update(group)
        flat.append(group)

    figures: list[tuple[str, str, dict, dict, dict]] = []  # input, stem, settings, label, digests
    mesh_kw = {k: v for k, v in options.items() if v is not None}
    for group in flat:
        first = group[0]
        if len(group) > 1:
            template = scene_from_mesh(first, **mesh_kw)
            frames = [(n, [f]) for n, f in enumerate(group)]
            name = _NUMBERED.match(Path(first).name).group(1).rstrip("_-.") or "frame"
            for stem, s, label, dg in _series_jobs(name, frames, template, mapper, False):
                figures.append((label_input(group, label), stem, s, label, dg))
        elif Path(first).suffix.lower() == ".pvd":
            frames = read_pvd(first)
            template = scene_from_mesh(frames[0][1][0], **mesh_kw)
            for stem, s, label, dg in _series_jobs(Path(first).stem, frames, template, mapper,
                                                   False):  # fmt: skip
                figures.append((first, stem, s, label, dg))
        elif _is_scene(first):
            spec = load_scene(first)
            variants = expand_sweep(spec)
            for n, (values, s) in enumerate(variants):
                stem = Path(first).stem if len(variants) == 1 else f"{Path(first).stem}-{n:03d}"
                label = {"sweep": values} if values else {}
                at = [k for k, m in enumerate(s["meshes"]) if "series" in m]
                if at:  # a series in a scene: its camera and clim, if given, are kept
                    cam = s["camera"]
                    fixed = cam.get("view") is None or "bounds" in cam
                    frames = frames_of(s["meshes"][at[0]]["series"])
                    for fstem, fs, flabel, dg in _series_jobs(stem, frames, s, mapper, fixed,
                                                              at[0]):  # fmt: skip
                        figures.append((first, fstem, fs, {**label, **flabel}, dg))
                    continue
                digests = {m["path"]: file_digest(m["path"]) for m in s["meshes"]}
                figures.append((first, stem, s, label, digests))
        else:
            s = scene_from_mesh(first, **mesh_kw)
            figures.append((first, Path(first).stem, s, {}, {s["meshes"][0]["path"]:
                                                              file_digest(first)}))  # fmt: skip
    # Outputs keep the inputs' folders below their common folder: a/s.vtk and b/s.vtk
    # give a/s.png and b/s.png (inputs in one folder give plain names).
    folders = [Path(os.path.abspath(source)).parent for source, *_ in figures]
    root = Path(os.path.commonpath([str(f) for f in folders])) if folders else Path(".")
    jobs, names = [], collections.Counter()
    for n, ((source, stem, s, label, digests), where) in enumerate(
        zip(figures, folders, strict=True)
    ):
        rel = where.relative_to(root).as_posix()
        name = f"{rel}/{stem}" if rel != "." else stem
        names[name] += 1
        out = f"{name}.png" if names[name] == 1 else f"{name}-{names[name]}.png"
        jobs.append(FigureJob(n, source, out, s, label, job_hash(s, digests)))
    return jobs


def label_input(group: Sequence[str], label: Mapping[str, Any]) -> str:
    """The input of a numbered-series frame: its own file."""
    return group[int(label["frame"])]


# --------------------------------------------------------------------------- tasks
class _Cache:
    """This process's meshes and tracers, kept between tasks (a worker's cache).

    Meshes are keyed by (path, dataset, size, mtime); tracers (with their BVH) by
    the figure's hash, so the tiles of one figure on one worker share one build.
    """

    def __init__(self, meshes: int = 16, tracers: int = 2) -> None:
        self.meshes: collections.OrderedDict = collections.OrderedDict()
        self.tracers: collections.OrderedDict = collections.OrderedDict()
        self.limits = (meshes, tracers)
        self.tasks = 0

    @staticmethod
    def _put(table: collections.OrderedDict, key: Any, value: Any, limit: int) -> Any:
        table[key] = value
        table.move_to_end(key)
        while len(table) > limit:
            table.popitem(last=False)
        return value

    def mesh(self, path: str, dataset: int | None) -> Any:
        from vislight.io.meshfile import read_mesh

        st = os.stat(path)
        key = (path, dataset, st.st_size, st.st_mtime_ns)
        if key in self.meshes:
            self.meshes.move_to_end(key)
            return self.meshes[key].copy(deep=False)
        return self._put(
            self.meshes, key, read_mesh(path, dataset, surface=True), self.limits[0]
        ).copy(deep=False)

    def meshes_of(self, settings: Mapping[str, Any]) -> list[Any]:
        return [self.mesh(m["path"], m.get("dataset")) for m in settings["meshes"]]

    def tracer(self, job: FigureJob) -> Any:
        if job.hash in self.tracers:
            self.tracers.move_to_end(job.hash)
            return self.tracers[job.hash]
        from vislight.apps.scenefile import build_plotter
        from vislight.plots.scene import Window
        from vislight.renderers.raytrace import Tracer

        s = job.settings
        pl, lighting = build_plotter(s, self.meshes_of(s))
        try:
            # Only backend "raytrace" is tiled: what "auto" picks is vl.render's choice
            # (the shader draws shadows too), so an "auto" figure is rendered whole by it.
            traced = s["backend"] == "raytrace"
            window = Window.from_plotter(pl, interpolation=lighting.interpolation)
            overlays = any(m["scalar_bar"] for m in s["meshes"])  # GL layers: drawn whole
            if not traced or overlays or len(window.scenes) != 1:
                return self._put(self.tracers, job.hash, None, self.limits[1])
            scene = window.scenes[0]
            tracer = Tracer(scene, lighting, max_depth=s["max_depth"], shadows=s["shadows"])
        finally:
            pl.close()
        return self._put(self.tracers, job.hash, tracer, self.limits[1])


_CACHE = _Cache()


def keep_geometries(on: bool = True) -> None:
    """Keep the tracer's BVHs between figures in this process (a worker's cache), or not.

    Sets :data:`vislight.rays.embree.GEOMETRY_CACHE` and
    :data:`vislight.plots.scene.SURFACE_CACHE` (both on by default): figures with the
    same triangles (a sweep over lights, materials or the camera) then build one BVH,
    and a plot's unchanged surfaces are extracted once.
    """
    from vislight.plots import scene
    from vislight.rays import embree

    if on and embree.GEOMETRY_CACHE is None:
        embree.GEOMETRY_CACHE = collections.OrderedDict()
    if on and scene.SURFACE_CACHE is None:
        scene.SURFACE_CACHE = collections.OrderedDict()
    if not on:
        embree.GEOMETRY_CACHE = None
        scene.SURFACE_CACHE = None


def _geometry_cache_on() -> bool:
    from vislight.rays import embree

    return embree.GEOMETRY_CACHE is not None


def _where() -> str:
    import socket

    return f"{socket.gethostname()}:{os.getpid()}"


def render_job(job: FigureJob, outdir: str) -> dict[str, Any]:
    """Render one figure and write its PNG atomically; returns its manifest fields.

    Runs in whichever process renders (this one, or a Dask worker), with the
    process's cache of meshes.
    """
    from vislight.apps.scenefile import render_settings
    from vislight.io.output import write_image

    t0 = time.perf_counter()
    keep_geometries()
    first = _CACHE.tasks == 0
    _CACHE.tasks += 1
    with _vtk_messages() as said:
        img, info = render_settings(job.settings, _CACHE.meshes_of(job.settings))
    target = Path(outdir) / job.output
    target.parent.mkdir(parents=True, exist_ok=True)
    path = write_image(target, img)
    return {"backend": info["backend"], "reason": info["reason"], "rays": info["rays"],
            "seconds": time.perf_counter() - t0, "sha256": file_digest(path),
            "worker": _where(), "first_task": first, "vtk": said}  # fmt: skip


def render_tile(job: FigureJob, tile: int, tiles: int) -> dict[str, Any]:
    """Ray-trace tile ``tile`` of ``tiles`` of a figure: its pixels as uint8 (a task).

    Returns ``{"pixels": (n, 3) uint8 or None, "rays", "seconds", ...}``; a figure
    that is not ray traced gives ``None`` pixels (its first tile task then renders
    it whole, see :func:`stitch`).
    """
    from vislight.core.color import to_uint8

    t0 = time.perf_counter()
    keep_geometries()
    first = _CACHE.tasks == 0
    _CACHE.tasks += 1
    tracer = _CACHE.tracer(job)
    s = job.settings
    if tracer is None:
        return {"pixels": None, "rays": 0, "seconds": time.perf_counter() - t0,
                "worker": _where(), "first_task": first}  # fmt: skip
    res = tracer.render(samples=s["samples"], seed=s["seed"], size=tuple(s["size"]),
                        tile=(tile, tiles))  # fmt: skip
    pixels = to_uint8(res.linear[..., :3], s["encoding"])
    return {"pixels": pixels, "start": res.stats["tile"][0], "rays":
            int(sum(res.stats["rays"].values())), "seconds": time.perf_counter() - t0,
            "worker": _where(), "first_task": first}  # fmt: skip


def stitch(job: FigureJob, outdir: str, *parts: dict[str, Any]) -> dict[str, Any]:
    """Join the tiles of a figure into its PNG (written atomically); manifest fields."""
    from vislight.io.output import write_image

    t0 = time.perf_counter()
    if any(p["pixels"] is None for p in parts):  # not ray traced: render it whole
        rec = render_job(job, outdir)
        rec["tiles"] = 1
        return rec
    w, h = job.settings["size"]
    ordered = sorted(parts, key=lambda p: p["start"])
    flat = np.concatenate([p["pixels"].reshape(-1, 3) for p in ordered])
    if flat.shape[0] != w * h:
        raise RuntimeError(f"tiles cover {flat.shape[0]} pixels, the image has {w * h}")
    target = Path(outdir) / job.output
    target.parent.mkdir(parents=True, exist_ok=True)
    path = write_image(target, flat.reshape(h, w, 3))
    return {"backend": "raytrace", "reason": f"ray traced in {len(parts)} tiles",
            "rays": sum(p["rays"] for p in parts),
            "seconds": sum(p["seconds"] for p in parts) + time.perf_counter() - t0,
            "sha256": file_digest(path), "worker": _where(), "tiles": len(parts),
            "first_task": any(p["first_task"] for p in parts)}  # fmt: skip


# --------------------------------------------------------------------------- engines
def _load_manifest(outdir: Path) -> dict[str, dict]:
    """The records of the folder's manifest by output name ({} without one).

    A manifest that is not JSON (a write cut short outside vislight) is rendered over;
    one that is JSON but not a vislight manifest (a list, a number, figures that are
    not records) is refused: the folder holds someone else's ``manifest.json``.
    """
    p = outdir / MANIFEST
    if not p.is_file():
        return {}
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (ValueError, OSError):
        return {}  # an unreadable manifest: everything is rendered again
    figures = data.get("figures", []) if isinstance(data, dict) else None
    if not isinstance(figures, list):
        what = type(figures if isinstance(data, dict) else data).__name__
        where = "its figures are" if isinstance(data, dict) else "it holds"
        raise ValueError(
            f"output: {str(p)!r} is not a vislight manifest ({where} a JSON {what}, not "
            "records of figures): remove it, or write the batch into another folder"
        )
    return {f["output"]: f for f in figures if isinstance(f, dict) and "output" in f}


def _done(prev: Mapping[str, Any] | None, job: FigureJob, outdir: Path) -> bool:
    if not prev or prev.get("hash") != job.hash or prev.get("status") not in ("ok", "skipped"):
        return False
    path = outdir / job.output
    return path.is_file() and prev.get("sha256") == file_digest(path)


def _record(job: FigureJob, **fields: Any) -> dict[str, Any]:
    rec = {"index": job.index, "input": job.input, "output": job.output, **job.label,
           "settings": job.settings, "hash": job.hash}  # fmt: skip
    rec.update(fields)
    return rec


class _Manifest:
    """The manifest, rewritten atomically (at most every ``interval`` s, and at the end)."""

    def __init__(self, outdir: Path, jobs: Sequence[FigureJob], engine: dict, interval: float):
        self.path = outdir / MANIFEST
        self.records: dict[int, dict] = {}
        self.jobs = jobs
        self.engine = engine
        self.interval = interval
        self.last = 0.0
        self.t0 = time.perf_counter()

    def add(self, rec: dict[str, Any]) -> None:
        self.records[rec["index"]] = rec
        if time.perf_counter() - self.last >= self.interval:
            self.write()

    def data(self) -> dict[str, Any]:
        import vislight

        figures = [self.records.get(j.index) or _record(j, status="pending") for j in self.jobs]
        counts = collections.Counter(f["status"] for f in figures)
        return {"vislight": vislight.__version__, "engine": self.engine,
                "summary": {"figures": len(figures), **{k: counts.get(k, 0) for k in
                            ("ok", "skipped", "failed", "pending")},
                            "seconds": time.perf_counter() - self.t0},
                "figures": figures}  # fmt: skip

    def write(self) -> dict[str, Any]:
        from vislight.io.output import write_text

        data = self.data()
        # Strict JSON: NaN and Infinity are refused (no JSON reader takes them).
        write_text(self.path, json.dumps(data, indent=1, default=_jsonable,
                                         allow_nan=False) + "\n")  # fmt: skip
        self.last = time.perf_counter()
        return data


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return repr(value)


def _error_text(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}".strip()


def _run_serial(jobs, outdir, tiles, retries, manifest, bar) -> None:
    for job in jobs:
        attempts, last = 0, None
        while attempts <= retries:
            attempts += 1
            try:
                if tiles > 1:
                    parts = [render_tile(job, k, tiles) for k in range(tiles)]
                    rec = stitch(job, str(outdir), *parts)
                else:
                    rec = render_job(job, str(outdir))
                manifest.add(_record(job, status="ok", attempts=attempts, error=None, **rec))
                break
            except Exception as exc:  # a failed figure never stops the batch
                last = exc
        else:
            manifest.add(_record(job, status="failed", attempts=attempts,
                                 error=_error_text(last)))  # fmt: skip
        bar.update(1)


def _submit(client, job: FigureJob, outdir: Path, tiles: int, retries: int, round_: int):
    key = job.key if round_ == 0 else f"{job.key}-again-{round_}"
    if tiles > 1:
        parts = [client.submit(render_tile, job, k, tiles, key=f"{key}-tile-{k}",
                               retries=retries, pure=False) for k in range(tiles)]  # fmt: skip
        return client.submit(stitch, job, str(outdir), *parts, key=key, retries=retries,
                             pure=False)  # fmt: skip
    return client.submit(render_job, job, str(outdir), key=key, retries=retries, pure=False)


def _lost(exc: BaseException | None) -> bool:
    """An error of the cluster (a worker lost), not of the figure."""
    import concurrent.futures

    from distributed.comm.core import CommClosedError
    from distributed.scheduler import KilledWorker

    return isinstance(exc, KilledWorker | CommClosedError | concurrent.futures.CancelledError)


def _run_dask(client, jobs, outdir, tiles, retries, manifest, bar) -> None:
    from distributed import as_completed

    owner: dict[str, tuple[FigureJob, int]] = {}
    first = []
    for job in jobs:
        fut = _submit(client, job, outdir, tiles, retries, 0)
        owner[fut.key] = (job, 0)
        first.append(fut)
    pending = as_completed(first)
    for fut in pending:
        job, round_ = owner.pop(fut.key)
        rec, exc = None, None
        try:
            if fut.status == "finished":  # Dask does not say how many tries it took
                rec = _record(job, status="ok", attempts=None, error=None, **fut.result())
            else:
                exc = fut.exception()
        except Exception as err:  # the result was lost with its worker
            exc = err
        if rec is None and _lost(exc) and round_ < retries + 1:  # the cluster's fault: again
            again = _submit(client, job, outdir, tiles, retries, round_ + 1)
            owner[again.key] = (job, round_ + 1)
            pending.add(again)
            fut.release()
            continue
        if rec is None:
            rec = _record(job, status="failed", attempts=retries + 1, error=_error_text(exc))
        manifest.add(rec)
        bar.update(1)
        fut.release()


class VislightWorker:
    """A Dask worker plugin: off-screen (EGL) rendering and vislight imported at start.

    Registered by :func:`render_many` on every worker, so that a worker's first
    figure does not pay for the imports (pyvista's plotting and matplotlib, about 5 s
    here) or for opening GL; its first tracer still builds its BVH, and the worker
    keeps BVHs for the figures after it (:func:`keep_geometries`).
    """

    name = "vislight"
    idempotent = True

    def setup(self, worker: Any = None) -> None:
        if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
        import pyvista
        import pyvista.plotting  # noqa: F401  (lazy in pyvista: ~5 s of a first figure)

        import vislight  # noqa: F401
        import vislight.apps.batch  # noqa: F401
        import vislight.renderers.raytrace  # noqa: F401

        keep_geometries()
        pyvista.Plotter(off_screen=True, window_size=(16, 16)).close()  # GL (EGL) opened once

    def teardown(self, worker: Any = None) -> None:
        pass


def _plugin() -> Any:
    from distributed.diagnostics.plugin import WorkerPlugin

    class _Plugin(VislightWorker, WorkerPlugin):
        pass

    return _Plugin()


def render_many(
    inputs: Sequence[str | Path] | str | Path,
    output: str | Path,
    client: Any = None,
    *,
    workers: int = 1,
    scheduler: str | None = None,
    tiles: int = 1,
    retries: int = 2,
    resume: bool = True,
    progress: bool | None = None,
    series: bool = True,
    **options: Any,
) -> dict[str, Any]:
    """Render many figures into the folder ``output``; returns the manifest.

    Parameters
    ----------
    inputs : path or sequence of paths
        Mesh files, scene files (``.toml``), ``.pvd`` collections, globs.
    output : path
        Folder for the PNGs and ``manifest.json`` (created if missing).
    client : distributed.Client, optional
        Render on this cluster (a notebook's client); nothing is started or closed.
    workers : int
        Without ``client``/``scheduler``: 1 renders in this process; more start a
        ``distributed.LocalCluster`` of that many single-threaded worker processes,
        closed at the end.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``) to use.
    tiles : int
        Split each ray-traced figure into this many tiles, rendered as separate
        tasks and stitched (bit-identical to the whole figure).
    retries : int
        How often a failing figure is tried again before it is reported failed.
    resume : bool
        Skip figures whose output exists with the hash and digest the folder's
        manifest recorded.
    progress : bool, optional
        A tqdm progress bar (default: when stderr is a terminal).
    series : bool
        Numbered files given together form a time series.
    **options
        As :func:`plan` (for mesh files and series).

    Returns
    -------
    dict
        The manifest: ``figures`` (one record per figure: ``input``, ``output``,
        ``settings``, ``backend``, ``seconds``, ``rays``, ``status``, ``hash``,
        ``sha256``, ``worker``, ``attempts``, ``error``), ``summary``, ``engine``.

    Examples
    --------
    >>> import os, tempfile
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> d = tempfile.mkdtemp(); pv.Sphere().save(os.path.join(d, "s.vtk"))
    >>> m = vl.render_many([os.path.join(d, "s.vtk")], os.path.join(d, "out"),
    ...                    size=(64, 48), backend="shader")
    >>> m["summary"]["ok"], m["figures"][0]["output"]
    (1, 's.png')
    """
    from tqdm.auto import tqdm

    if isinstance(inputs, str | Path):
        inputs = [inputs]
    check_batch_options(workers=workers, tiles=tiles, retries=retries, local=client is None
                        and scheduler is None)  # fmt: skip
    if client is not None and scheduler is not None:
        raise ValueError("give client or scheduler, not both")
    outdir = Path(output)
    if outdir.exists() and not outdir.is_dir():
        raise ValueError(f"output: {str(outdir)!r} is not a folder")
    outdir.mkdir(parents=True, exist_ok=True)
    with folder_lock(outdir), cluster(workers, scheduler, client) as client:
        if client is not None:
            client.register_plugin(_plugin())

            def mapper(fn, args):
                return client.gather([client.submit(fn, *a, pure=False) for a in args])
        else:
            mapper = None
        jobs = plan(inputs, mapper=mapper, series=series, **options)
        engine = {"workers": len(client.scheduler_info()["workers"]) if client else 1,
                  "scheduler": client.scheduler.address if client else None,
                  "tiles": tiles, "retries": retries}  # fmt: skip
        manifest = _Manifest(outdir, jobs, engine, interval=1.0)
        previous = _load_manifest(outdir) if resume else {}
        todo = []
        for job in jobs:
            prev = previous.get(job.output)
            if _done(prev, job, outdir):
                keep = {k: prev.get(k) for k in ("backend", "reason", "seconds", "rays",
                                                 "sha256", "worker", "attempts")}  # fmt: skip
                manifest.records[job.index] = _record(job, **keep, status="skipped", error=None)
            else:
                todo.append(job)
        if progress is None:
            progress = sys.stderr.isatty()
        with tqdm(total=len(jobs), initial=len(jobs) - len(todo), unit="fig",
                  desc="vislight render", disable=not progress) as bar:  # fmt: skip
            if client is None:
                kept = _geometry_cache_on()
                try:
                    _run_serial(todo, outdir, tiles, retries, manifest, bar)
                finally:
                    keep_geometries(kept)  # this process as it was
            else:
                _run_dask(client, todo, outdir, tiles, retries, manifest, bar)
        _remove_partial(outdir, jobs)
        return manifest.write()


def check_batch_options(*, workers: Any = 1, tiles: Any = 1, retries: Any = 2,
                        local: bool = True) -> None:  # fmt: skip
    """Refuse batch options out of range, naming the option and the limit.

    ``workers`` (local processes) up to :func:`vislight.core.limits.max_workers`,
    ``retries`` up to :data:`~vislight.core.limits.MAX_RETRIES`, ``tiles`` up to 4096.

    Examples
    --------
    >>> from vislight.apps.batch import check_batch_options
    >>> check_batch_options(retries=-1)
    Traceback (most recent call last):
    ...
    ValueError: retries must be an integer in 0..100, got -1
    """
    from vislight.core.limits import MAX_RETRIES, check_count, check_workers

    if local:
        check_workers(workers)
    else:
        check_count(workers, "workers", 1, 1 << 20)
    check_count(tiles, "tiles", 1, 4096)
    check_count(retries, "retries", 0, MAX_RETRIES, "MAX_RETRIES")


#: The lock file of an output folder being written (``folder_lock``).
LOCK = ".vislight-render.lock"


class FolderLockedError(ValueError):
    """An output folder another ``vislight render`` is writing into."""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process: alive
        return True
    return True


@contextlib.contextmanager
def folder_lock(outdir: str | Path):
    """Hold ``outdir``'s lock file while a batch writes into it: one writer a folder.

    The lock (``.vislight-render.lock``, created atomically) holds the writer's pid,
    host and start time. A second batch into the folder is refused with
    :class:`FolderLockedError` naming them; a lock left by a process of this host that
    no longer runs is taken over. The lock is removed at the end.

    Examples
    --------
    >>> import tempfile
    >>> from vislight.apps.batch import folder_lock
    >>> d = tempfile.mkdtemp()
    >>> with folder_lock(d):
    ...     with folder_lock(d):
    ...         pass  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    vislight.apps.batch.FolderLockedError: output: ... is being written by another batch (pid ...
    """
    import socket

    path = Path(outdir) / LOCK
    me = {"pid": os.getpid(), "host": socket.gethostname(), "since": time.time()}
    for _ in range(3):
        try:
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except PermissionError as exc:
            raise ValueError(
                f"output: cannot write into {str(Path(outdir))!r}: {exc.strerror or exc}"
            ) from None
        except FileExistsError:
            try:
                other = json.loads(path.read_text(encoding="utf-8"))
                pid, host = int(other["pid"]), str(other["host"])
            except (OSError, ValueError, KeyError, TypeError):
                other, pid, host = {}, None, "?"
            if other and host == me["host"] and not _alive(pid):
                path.unlink(missing_ok=True)  # its writer is gone: a stale lock
                continue
            since = other.get("since") if isinstance(other, dict) else None
            when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(since)) if since else "?"
            raise FolderLockedError(
                f"output: {str(Path(outdir))!r} is being written by another batch (pid {pid} "
                f"on host {host!r}, since {when}): wait for it to finish, or write into "
                f"another folder; if that process is gone, remove {str(path)!r}"
            ) from None
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(me, fh)
        break
    else:  # pragma: no cover - three stale locks in a row
        raise FolderLockedError(f"output: cannot take the lock {str(path)!r}")
    try:
        yield path
    finally:
        path.unlink(missing_ok=True)


@contextlib.contextmanager
def _vtk_messages():
    """What VTK says while a figure renders: kept for the figure's record (its ``vtk``
    field), not printed on stderr. Python warnings pass as they are."""
    from vislight.io.meshfile import _first_reason, vtk_quiet

    said: list[str] = []
    raw: list[str] = []
    try:
        with vtk_quiet(python_warnings=False) as raw:
            yield said
    finally:
        reason = _first_reason(raw)
        if reason:
            said.append(reason)


def _remove_partial(outdir: Path, jobs: Sequence[FigureJob]) -> None:
    """Temporary files a killed worker left mid-write (``vislight.io.output``'s ``.NAME.*.part``).

    The figure itself was rendered again by another worker; its temporary file is junk.
    """
    for job in jobs:
        out = outdir / job.output
        if not out.parent.is_dir():
            continue
        for junk in out.parent.glob(f".{glob.escape(out.name)}.*.part*"):
            junk.unlink(missing_ok=True)


@contextlib.contextmanager
def cluster(workers: int = 1, scheduler: str | None = None, client: Any = None):
    """The Dask client to run on, or ``None`` to run in this process.

    ``client`` as it is; else a client of ``scheduler``; else, for ``workers > 1``,
    a ``distributed.LocalCluster`` of ``workers`` single-threaded worker processes on
    loopback. What it starts, it closes.

    Examples
    --------
    >>> from vislight.apps.batch import cluster
    >>> with cluster(1) as client:
    ...     print(client)
    None
    """
    if client is not None:
        yield client
    elif scheduler is not None:
        from distributed import Client

        from vislight.core.limits import SCHEDULER_TIMEOUT

        try:
            own = Client(scheduler, timeout=SCHEDULER_TIMEOUT)
        except (OSError, TimeoutError, ValueError) as exc:
            raise ValueError(
                f"scheduler: no Dask scheduler answers at {scheduler!r} within "
                f"{SCHEDULER_TIMEOUT:g} s ({type(exc).__name__}: {exc})"
            ) from None
        with own:
            yield own
    elif workers > 1:
        import logging

        from distributed import Client, LocalCluster

        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                          host="127.0.0.1", dashboard_address=None,
                          silence_logs=logging.ERROR) as local, Client(local) as own:  # fmt: skip
            yield own
    else:
        yield None


# --------------------------------------------------------------------------- command line
def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``vislight render``: :mod:`vislight.apps.figure`'s and the batch options."""
    from vislight.apps import figure

    figure.add_arguments(parser)
    g = parser.add_argument_group("many figures (docs/batch.md)")
    g.add_argument(
        "--workers",
        type=int,
        default=1,
        help="1: render here; N > 1: a local Dask cluster of N processes",
    )
    g.add_argument("--scheduler", default=None, help="address of a running Dask scheduler")
    g.add_argument(
        "--tiles",
        type=int,
        default=1,
        help="split each ray-traced figure into N tiles (separate tasks)",
    )
    g.add_argument("--retries", type=int, default=2, help="tries again before a figure fails")
    g.add_argument(
        "--no-resume",
        action="store_true",
        help="render every figure, even those the manifest says are done",
    )
    g.add_argument(
        "--no-series",
        action="store_true",
        help="numbered files are separate figures, not a time series",
    )
    g.add_argument("--clim", default=None, help="colour range LO,HI for --scalars")


def _usable(path: str, field: str) -> None:
    """Refuse a path no file can have (a NUL byte, a part longer than NAME_MAX)."""
    if "\0" in path:
        raise ValueError(f"{field}: {path!r} holds a NUL byte, which no file name can")
    try:
        Path(path).exists()
    except OSError as exc:
        raise ValueError(f"{field}: cannot use {path!r}: {exc.strerror or exc}") from None


def wants_batch(args: argparse.Namespace) -> bool:
    """Whether ``vislight render`` was given a batch rather than one figure and one file.

    A batch: several inputs, a glob, a ``.pvd`` series, a scene with a ``[sweep]``,
    an output that is a folder (exists, or ends with ``/``), or a batch option
    (``--workers``, ``--scheduler``, ``--tiles``).
    """
    inputs = [str(p) for p in args.path]
    out = args.output
    for p in inputs:
        _usable(p, "INPUT")
    if out is not None:
        _usable(out, "--output")
    many = len(inputs) > 1 or any(_GLOB.search(p) and not Path(p).exists() for p in inputs)
    many |= any(p.lower().endswith(".pvd") for p in inputs)
    if len(inputs) == 1 and _is_scene(inputs[0]) and Path(inputs[0]).is_file():
        try:
            import tomllib

            many |= "sweep" in tomllib.loads(Path(inputs[0]).read_text(encoding="utf-8"))
        except (ValueError, OSError):
            pass  # load_scene reports it
    folder = out is not None and (Path(out).is_dir() or out.endswith(("/", os.sep)))
    batchy = args.workers != 1 or args.scheduler is not None or args.tiles != 1
    return many or folder or batchy


def run(args: argparse.Namespace) -> int:
    """``vislight render INPUT [INPUT ...] --output DIR``: exit 0, or 1 if a figure failed.

    One mesh file and one image file: :func:`vislight.apps.figure.run`; one scene file:
    :func:`vislight.apps.scenefile.render_scene`.
    """
    from vislight.apps.demo import parse_size

    check_batch_options(workers=args.workers, tiles=args.tiles, retries=args.retries,
                        local=args.scheduler is None)  # fmt: skip
    if not wants_batch(args):
        path = str(args.path[0])
        if not _is_scene(path):
            from vislight.apps import figure

            return figure.run(args)
        from vislight.apps.scenefile import render_scene

        info = render_scene(path, args.output)
        w, h = info["size"]
        print(f"wrote {info['output']} ({w}x{h}, backend {info['backend']}) in "
              f"{info['seconds']:.2f} s")  # fmt: skip
        print(f"  {info['reason']}")
        return 0
    if args.output is None:
        raise ValueError("--output: a batch needs an output folder")
    if args.output.lower().endswith((".png", ".jpg", ".jpeg")):
        raise ValueError(f"--output: a batch writes into a folder, got {args.output!r}")
    clim = None
    if args.clim is not None:
        try:
            clim = [float(x) for x in args.clim.split(",")]
            assert len(clim) == 2 and clim[0] < clim[1]
        except (ValueError, AssertionError):
            raise ValueError(f"clim must be LO,HI with LO < HI, got {args.clim!r}") from None
    options = dict(scalars=args.scalars, cmap=args.cmap, clim=clim,
                   size=list(parse_size(args.size)), backend=args.backend,
                   samples=args.samples, material=args.material,
                   shadows=not args.no_shadows)  # fmt: skip
    m = render_many(args.path, args.output, workers=args.workers, scheduler=args.scheduler,
                    tiles=args.tiles, retries=args.retries, resume=not args.no_resume,
                    series=not args.no_series, **options)  # fmt: skip
    s = m["summary"]
    print(
        f"wrote {s['ok']} figure(s) into {args.output} ({s['skipped']} already done, "
        f"{s['failed']} failed) in {s['seconds']:.1f} s"
    )
    print(f"  manifest: {Path(args.output) / MANIFEST}")
    for f in m["figures"]:
        if f["status"] == "failed":
            print(f"  failed: {f['output']} ({f['input']}): {f['error']}", file=sys.stderr)
    return 1 if s["failed"] else 0


def _iter_ok(manifest: Mapping[str, Any]) -> Iterable[dict]:
    return (f for f in manifest["figures"] if f["status"] in ("ok", "skipped"))
