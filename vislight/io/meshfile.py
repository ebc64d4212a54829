"""Reading a mesh file for ``vislight render``: every failure is one named error.

:func:`read_mesh` wraps :func:`pyvista.read`: a missing, empty, truncated, corrupt or
unsupported file raises :class:`MeshFileError` (a ``ValueError``) that names the path
and says what is wrong, instead of VTK's log lines and pyvista's ``RuntimeError`` or
``KeyError``. VTK's own error output is silenced while the file is read; what it said
becomes the message. A binary STL is checked against its header's triangle count
before VTK reads it (a header claiming 2^31 triangles is refused, not trusted).

Examples
--------
>>> import os, tempfile
>>> from vislight.io.meshfile import read_mesh, MeshFileError
>>> path = os.path.join(tempfile.mkdtemp(), "empty.vtk")
>>> open(path, "w").close()
>>> try:
...     read_mesh(path)
... except MeshFileError as exc:
...     print(str(exc).rsplit(": ", 1)[1])
the file is empty (0 bytes)
"""

from __future__ import annotations

import contextlib
import os
import struct
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

__all__ = ["MeshFileError", "check_binary_stl", "check_drawable", "read_mesh", "vtk_quiet"]

_STL_HEADER = 84  # 80 bytes of header, then the uint32 triangle count
_STL_TRIANGLE = 50  # normal and 3 vertices (12 float32) and a uint16


class MeshFileError(ValueError):
    """A mesh file that cannot be read; the message names the path and the reason."""


def check_binary_stl(path: str | os.PathLike[str]) -> int | None:
    """The triangle count of a binary STL, checked against the file's size.

    Returns ``None`` for an ASCII STL (its text begins with ``solid`` and the size does
    not match a binary layout). Raises :class:`MeshFileError` when the header's count
    does not match the file's size (truncated, or a header that lies).

    Examples
    --------
    >>> import os, struct, tempfile
    >>> from vislight.io.meshfile import check_binary_stl
    >>> p = os.path.join(tempfile.mkdtemp(), "t.stl")
    >>> with open(p, "wb") as fh:
    ...     _ = fh.write(bytes(80) + struct.pack("<I", 1) + bytes(50))
    >>> check_binary_stl(p)
    1
    """
    p = Path(path)
    size = p.stat().st_size
    with open(p, "rb") as fh:
        head = fh.read(_STL_HEADER)
    if len(head) < _STL_HEADER:
        if head.lstrip().lower().startswith(b"solid"):
            return None
        raise MeshFileError(
            f"path: {str(p)!r} is too short for a binary STL ({size} bytes, the header "
            f"alone is {_STL_HEADER})"
        )
    (count,) = struct.unpack("<I", head[80:84])
    expect = _STL_HEADER + _STL_TRIANGLE * count
    if size == expect:
        return int(count)
    if head.lstrip().lower().startswith(b"solid"):
        return None  # ASCII
    raise MeshFileError(
        f"path: {str(p)!r} is a binary STL whose header claims {count} triangles "
        f"({expect} bytes) but the file has {size} bytes: truncated or corrupt"
    )


@contextlib.contextmanager
def _vtk_quiet(python_warnings: bool = True) -> Iterator[list[str]]:
    """Silence VTK's error output and log; yield the list its messages are collected in
    (with the Python warnings raised meanwhile, unless ``python_warnings`` is False: then
    they pass as they are)."""
    from vtkmodules.vtkCommonCore import vtkLogger, vtkOutputWindow, vtkStringOutputWindow

    messages: list[str] = []
    out = vtkStringOutputWindow()
    previous = vtkOutputWindow.GetInstance()
    vtkOutputWindow.SetInstance(out)
    verbosity = vtkLogger.GetCurrentVerbosityCutoff()
    vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)
    import logging

    root = logging.getLogger()
    level = root.level
    root.setLevel(logging.CRITICAL)  # pyvista's VtkErrorCatcher logs on the root logger
    try:
        if not python_warnings:
            yield messages
        else:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                yield messages
            messages.extend(str(w.message) for w in caught)
    finally:
        text = out.GetOutput()
        if text:
            messages.append(text)
        vtkOutputWindow.SetInstance(previous)
        vtkLogger.SetStderrVerbosity(verbosity)
        root.setLevel(level)


def _first_reason(messages: list[Any]) -> str:
    """The first informative line of what VTK or pyvista said (bytes decoded)."""
    import re

    for msg in messages:
        if isinstance(msg, bytes):
            msg = msg.decode("utf-8", errors="replace")
        for line in str(msg).splitlines():
            line = line.strip().strip('"')
            if not line or re.match(r"^(Warning|ERROR|Error): In .*, line \d+$", line):
                continue
            if line.startswith(("Debug:", "Modified Time", "Reference Count")):
                continue
            line = re.sub(r"^\w+ \(0x[0-9a-f]+\): ", "", line)  # "vtkReader (0x55..): "
            line = re.sub(r"[^\x20-\x7e]+", "?", " ".join(line.split()))  # binary junk
            return line if len(line) <= 160 else line[:157] + "..."
    return ""


vtk_quiet = _vtk_quiet


def read_mesh(
    path: str | os.PathLike[str], dataset: int | None = None, *, surface: bool = False
) -> Any:
    """Read a mesh file with :func:`pyvista.read`, or raise :class:`MeshFileError`.

    A ``MultiBlock`` is combined, or its block ``dataset`` taken; ``surface=True``
    gives the outer surface (a ``PolyData``) of any other dataset. A dataset with no
    points or no cells is refused ("holds no data"). Non-finite points are not
    refused here: the renderers drop them with a warning (:mod:`vislight.plots.nonfinite`).
    """
    import pyvista as pv

    text = os.fspath(path)
    if "\0" in str(text):
        raise MeshFileError(f"path: {str(text)!r} holds a NUL byte, which no file name can")
    p = Path(text)
    try:
        p.exists()
    except OSError as exc:  # a part longer than NAME_MAX
        raise MeshFileError(f"path: cannot use {str(p)!r}: {exc.strerror or exc}") from None
    if not p.exists():
        raise MeshFileError(f"path: no such file {str(p)!r}")
    if not p.is_file():
        raise MeshFileError(f"path: {str(p)!r} is not a file")
    try:
        size = p.stat().st_size
        with open(p, "rb"):
            pass
    except OSError as exc:
        raise MeshFileError(f"path: cannot read {str(p)!r}: {exc.strerror or exc}") from exc
    if size == 0:
        raise MeshFileError(f"path: {str(p)!r}: the file is empty (0 bytes)")
    if p.suffix.lower() == ".stl":
        check_binary_stl(p)
    mesh = None
    error: BaseException | None = None
    with _vtk_quiet() as messages:
        try:
            mesh = pv.read(p)
        except Exception as exc:  # noqa: BLE001 - every reader failure becomes one error
            error = exc
    if error is not None:
        text = str(error)
        if "not able to be automatically read" in text:
            raise MeshFileError(
                f"path: {str(p)!r}: unsupported file type {p.suffix or '(no suffix)'!r}; "
                "vislight reads what pyvista.read reads (.vtk, .vtp, .vtu, .stl, .ply, "
                ".obj, ...)"
            ) from error
        reason = _first_reason(messages) or f"{type(error).__name__}: {text}"
        raise MeshFileError(f"path: cannot read {str(p)!r}: {reason}") from error
    if isinstance(mesh, pv.MultiBlock):
        if dataset is not None:
            if not 0 <= dataset < mesh.n_blocks:
                raise MeshFileError(
                    f"dataset: {str(p)!r} has {mesh.n_blocks} blocks, not {dataset + 1}"
                )
            mesh = mesh[dataset]
            if isinstance(mesh, pv.MultiBlock):
                mesh = mesh.combine() if mesh.n_blocks else None
        else:
            mesh = mesh.combine() if mesh.n_blocks else None
    elif dataset is not None and dataset != 0:
        raise MeshFileError(
            f"dataset: {str(p)!r} holds one dataset, not blocks: dataset = {dataset} picks "
            "nothing (leave it out)"
        )
    if mesh is None or mesh.n_points == 0 or mesh.n_cells == 0:
        reason = _first_reason(messages)
        why = f" (the reader said: {reason})" if reason else ""
        raise MeshFileError(f"path: {str(p)!r} holds no data (no points or cells){why}")
    if surface and not isinstance(mesh, pv.PolyData):
        mesh = mesh.extract_surface(algorithm=None)
        if mesh.n_points == 0:
            raise MeshFileError(f"path: {str(p)!r} holds no surface to render")
    return mesh


def check_drawable(mesh: Any, name: str) -> None:
    """Refuse a mesh that would be drawn as nothing, naming it (``name``).

    Its points all coincide (e.g. float32 coordinates of 1e7 that round to one point),
    or it has faces and every one has zero area (points on a line, or rounded onto two
    points): the figure would be empty. Lines and vertices are not checked for area.

    Examples
    --------
    >>> import numpy as np, pyvista as pv
    >>> from vislight.io.meshfile import check_drawable
    >>> flat = pv.PolyData(np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0.0]]), faces=[3, 0, 1, 2])
    >>> check_drawable(flat, "line.vtk")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    vislight.io.meshfile.MeshFileError: path: 'line.vtk': every one of its 1 faces has zero ...
    """
    import numpy as np
    import pyvista as pv

    ds = pv.wrap(mesh)
    if ds.n_points == 0:
        raise MeshFileError(f"path: {name!r} holds no points to draw")
    b = np.asarray(ds.bounds, dtype=np.float64)
    lo, hi = b[0::2], b[1::2]
    if np.all(np.isfinite(b)) and not np.any(hi > lo):
        raise MeshFileError(
            f"path: all {ds.n_points} points of {name!r} coincide at {tuple(lo.tolist())}: "
            "nothing to draw"
        )
    if not isinstance(ds, pv.PolyData):
        return
    faces = ds.GetNumberOfPolys() + ds.GetNumberOfStrips()
    if faces == 0:
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sized = ds.compute_cell_sizes(length=False, area=True, volume=False)
    area = np.asarray(sized.cell_data["Area"], dtype=np.float64)
    if not np.any(area > 0):
        span = float(np.linalg.norm(hi - lo)) if np.all(np.isfinite(b)) else float("nan")
        distinct = len(np.unique(np.asarray(ds.points), axis=0))
        raise MeshFileError(
            f"path: {name!r}: every one of its {faces} faces has zero area ({distinct} "
            f"distinct points, {span:.3g} across, stored as {np.asarray(ds.points).dtype}): "
            "nothing to draw; a float32 mesh far from the origin loses its shape "
            "(translate it nearer the origin, or store float64)"
        )
