"""Time series on disk: ParaView ``.pvd`` collections, globs and numbered files.

A time series is a list of frames, each a time and the files of its parts. It comes
from a ``.pvd`` collection (:func:`read_pvd`), from a glob such as
``"run/step_*.vtk"`` (:func:`expand`), or from numbered files given together, whose
names differ only in one run of digits (:func:`numbered`).

Examples
--------
>>> from vislight.io.series import numbered
>>> numbered(["a/s_2.vtk", "a/s_10.vtk", "a/s_1.vtk", "b.vtk"])
[['a/s_1.vtk', 'a/s_2.vtk', 'a/s_10.vtk'], ['b.vtk']]
"""

from __future__ import annotations

import collections
import glob
import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["GLOB", "NUMBERED", "expand", "frames_of", "is_series", "numbered", "read_pvd"]

#: A path with glob characters.
GLOB = re.compile(r"[*?\[]")
#: A file name with a run of digits: prefix, number, suffix.
NUMBERED = re.compile(r"^(.*?)(\d+)(\D*)$")


def read_pvd(path: str | Path) -> list[tuple[float, list[str]]]:
    """A ParaView ``.pvd`` collection: ``[(time, [files of its parts]), ...]`` by time.

    Examples
    --------
    >>> import tempfile, os
    >>> from vislight.io.series import read_pvd
    >>> d = tempfile.mkdtemp(); p = os.path.join(d, "run.pvd")
    >>> for name in ("a.vtu", "b.vtu"):
    ...     _ = open(os.path.join(d, name), "w").write("")
    >>> _ = open(p, "w").write('<VTKFile type="Collection"><Collection>'
    ...     '<DataSet timestep="1" file="b.vtu"/><DataSet timestep="0" file="a.vtu"/>'
    ...     '</Collection></VTKFile>')
    >>> [(t, [os.path.basename(f) for f in fs]) for t, fs in read_pvd(p)]
    [(0.0, ['a.vtu']), (1.0, ['b.vtu'])]
    """
    p = Path(path)
    try:
        root = ET.parse(p).getroot()
    except (ET.ParseError, OSError) as exc:
        raise ValueError(f"{p}: not a readable .pvd collection ({exc})") from None
    frames: dict[float, list[str]] = collections.defaultdict(list)
    for n, ds in enumerate(root.iter("DataSet")):
        file = ds.get("file")
        if not file:
            raise ValueError(f"{p}: DataSet {n} has no file attribute")
        try:
            t = float(ds.get("timestep", n))
        except ValueError:
            raise ValueError(f"{p}: DataSet {n} timestep = {ds.get('timestep')!r}") from None
        if not math.isfinite(t):
            raise ValueError(
                f"{p}: DataSet {n} timestep = {ds.get('timestep')!r}: a time must be a finite "
                "number"
            )
        try:
            full = (p.parent / file).resolve()
            found = full.is_file()
        except OSError as exc:
            raise ValueError(f"{p}: DataSet {n} file {file!r}: {exc.strerror or exc}") from None
        if not found:
            raise ValueError(f"{p}: DataSet {n} file {file!r} does not exist")
        if full.suffix.lower() == ".pvd":
            what = "the collection itself" if full == p.resolve() else "another collection"
            raise ValueError(
                f"{p}: DataSet {n} file {file!r} is {what}: a .pvd lists mesh files "
                "(.vtu, .vtp, .vtk, ...), not collections"
            )
        frames[t].append(str(full))
    if not frames:
        raise ValueError(f"{p}: the collection holds no DataSet")
    return sorted(frames.items())


def numbered(paths: Sequence[str]) -> list[list[str]]:
    """Group files whose names differ only in one run of digits (>= 2 files a group)."""
    groups: dict[tuple, list[tuple[int, str]]] = {}
    order: list[Any] = []
    for p in paths:
        m = NUMBERED.match(Path(p).name)
        if m is None or Path(p).suffix.lower() in (".toml", ".pvd"):
            order.append([p])
            continue
        key = (str(Path(p).parent), m.group(1), m.group(3))
        if key not in groups:
            groups[key] = []
            order.append(key)
        groups[key].append((int(m.group(2)), p))
    out = []
    for item in order:
        if isinstance(item, list):
            out.append(item)
        elif len(groups[item]) == 1:
            out.append([groups[item][0][1]])
        else:
            out.append([p for _, p in sorted(groups[item])])
    return out


def is_series(path: str | Path) -> bool:
    """A ``.pvd`` collection, or a glob that names no file itself."""
    text = str(path)
    return text.lower().endswith(".pvd") or (bool(GLOB.search(text)) and not Path(text).exists())


def expand(pattern: str | Path) -> list[str]:
    """The files a glob matches, numbered files in the order of their numbers.

    Examples
    --------
    >>> from vislight.io.series import expand
    >>> expand("/nonexistent/*.vtk")
    Traceback (most recent call last):
    ...
    ValueError: '/nonexistent/*.vtk' matches no file
    """
    found = sorted(glob.glob(str(pattern)))
    if not found:
        raise ValueError(f"{str(pattern)!r} matches no file")
    return [f for group in numbered(found) for f in group]


def frames_of(path: str | Path) -> list[tuple[float, list[str]]]:
    """The frames of a ``.pvd`` collection or a glob: ``[(time, [files]), ...]``.

    A glob's frames are numbered 0, 1, ... in the order of :func:`expand`.
    """
    if str(path).lower().endswith(".pvd"):
        return read_pvd(path)
    return [(float(n), [f]) for n, f in enumerate(expand(path))]
