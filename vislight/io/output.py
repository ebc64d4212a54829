"""Atomic file output: every file vislight writes goes through this module.

A file is written to a temporary file in the target's own folder and renamed into
place with :func:`os.replace`, so a reader sees either the old file or the complete new
one, never a partial one. A failed write (read-only folder, full disk, file-size limit,
missing folder, a folder or device in the way) removes the temporary file and raises
:class:`OutputError` naming the path; nothing is left behind.

Images are encoded by suffix (:data:`IMAGE_FORMATS`): ``.png`` (8-bit PNG, the default
when the name has no suffix) or ``.jpg``/``.jpeg``. Any other suffix is refused with
:class:`UnsupportedOutputError` before anything is rendered. Every writer returns the
path it wrote, which is the path to report ("wrote X").

Examples
--------
>>> import numpy as np, tempfile, os
>>> from vislight.io.output import write_image, write_text
>>> d = tempfile.mkdtemp()
>>> write_image(os.path.join(d, "a"), np.zeros((2, 3, 3), np.uint8)).name
'a.png'
>>> write_text(os.path.join(d, "t.csv"), "x,y\\n").read_text()
'x,y\\n'
"""

from __future__ import annotations

import contextlib
import io
import os
import stat
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "DEFAULT_IMAGE_SUFFIX",
    "IMAGE_FORMATS",
    "OutputError",
    "OutputPathError",
    "UnsupportedOutputError",
    "atomic_open",
    "atomic_path",
    "check_output",
    "encode_image",
    "image_path",
    "save_figure",
    "write_bytes",
    "write_image",
    "write_text",
    "write_with",
]

#: Image suffix -> Pillow format name.
IMAGE_FORMATS: dict[str, str] = {".png": "PNG", ".jpg": "JPEG", ".jpeg": "JPEG"}
#: The suffix given to an image path that has none (``-o name`` writes ``name.png``).
DEFAULT_IMAGE_SUFFIX = ".png"


class OutputError(OSError):
    """A file could not be written; the message names the path and the reason."""


class OutputPathError(OutputError):
    """An output path refused before any work: no folder, a folder or device in the way,
    or a folder that cannot be written (bad input, where :class:`OutputError` at write
    time is a failure)."""


class UnsupportedOutputError(ValueError):
    """An output path whose suffix names a format vislight does not write."""


def image_path(path: str | os.PathLike[str], formats: dict[str, str] | None = None) -> Path:
    """The path an image is written to: ``path``, or ``path + ".png"`` without a suffix.

    Raises :class:`UnsupportedOutputError` for a suffix not in ``formats`` (default
    :data:`IMAGE_FORMATS`), and :class:`OutputPathError` for a suffix-less ``path`` that
    is a folder or a device (``-o /dev/full`` never becomes ``/dev/full.png``).

    Examples
    --------
    >>> from vislight.io.output import image_path
    >>> str(image_path("out/fig")), str(image_path("fig.JPG"))
    ('out/fig.png', 'fig.JPG')
    """
    fmts = IMAGE_FORMATS if formats is None else formats
    p = Path(os.fspath(path))
    if not p.name or p.name in (".", ".."):
        raise UnsupportedOutputError(f"output: {str(path)!r} names no file")
    if not p.suffix:
        if p.is_dir() or (p.exists() and not p.is_file()):
            _checked(p)  # "-o /dev/full", "-o folder": refused as given, not as "name.png"
        return p.with_name(p.name + DEFAULT_IMAGE_SUFFIX)
    if p.suffix.lower() not in fmts:
        raise UnsupportedOutputError(
            f"output: unsupported suffix {p.suffix!r} in {str(path)!r}; "
            f"vislight writes {', '.join(sorted(fmts))}"
        )
    return p


def check_output(path: str | os.PathLike[str]) -> Path:
    """Check, before any work, that ``path`` can be written; returns it as a ``Path``.

    The folder must exist, be a folder and accept a new file (probed by creating and
    removing an empty temporary file); ``path`` itself must not be a folder, a device or
    anything else but a regular file (writing replaces it). Raises
    :class:`OutputPathError` naming the path.

    Examples
    --------
    >>> import tempfile
    >>> from vislight.io.output import check_output, OutputError
    >>> try:
    ...     check_output(tempfile.gettempdir())
    ... except OutputError as exc:
    ...     print("is a folder" in str(exc))
    True
    """
    p = _checked(path)
    try:
        fd, probe = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".probe", dir=p.parent)
    except OSError as exc:
        raise OutputPathError(f"cannot write {str(p)!r}: {_reason(exc)}") from exc
    os.close(fd)
    os.unlink(probe)
    return p


def _checked(path: str | os.PathLike[str]) -> Path:
    p = Path(os.fspath(path))
    if "\0" in str(p):
        raise OutputPathError(f"cannot write {str(p)!r}: a file name cannot hold a NUL byte")
    try:
        return _checked_path(p)
    except OSError as exc:  # a part longer than NAME_MAX, a loop of links
        raise OutputPathError(f"cannot write {str(p)!r}: {_reason(exc)}") from exc


def _checked_path(p: Path) -> Path:
    folder = p.parent
    if not folder.exists():
        raise OutputPathError(f"cannot write {str(p)!r}: folder {str(folder)!r} does not exist")
    if not folder.is_dir():
        raise OutputPathError(f"cannot write {str(p)!r}: {str(folder)!r} is not a folder")
    if p.is_dir():
        raise OutputPathError(f"cannot write {str(p)!r}: it is a folder")
    if p.exists() or p.is_symlink():
        try:
            mode = os.stat(p).st_mode
        except OSError as exc:
            raise OutputPathError(f"cannot write {str(p)!r}: {_reason(exc)}") from exc
        if not stat.S_ISREG(mode):
            raise OutputPathError(f"cannot write {str(p)!r}: it exists and is not a regular file")
    return p


def _umask() -> int:
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    return 0o022


def _reason(exc: BaseException) -> str:
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    return str(exc) or type(exc).__name__


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str], *, require_data: bool = False) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it is renamed onto ``path``.

    For writers that want a file name (VTK writers, ``mesh.save``): the temporary name
    keeps ``path``'s suffix. If the block raises, or leaves no file (or, with
    ``require_data``, an empty one: VTK writers fail silently), the temporary file is
    removed and :class:`OutputError` names ``path``.

    Examples
    --------
    >>> import tempfile, os
    >>> from vislight.io.output import atomic_path
    >>> target = os.path.join(tempfile.mkdtemp(), "m.txt")
    >>> with atomic_path(target) as tmp:
    ...     _ = tmp.write_text("hi")
    >>> open(target).read()
    'hi'
    """
    p = _checked(path)
    try:
        fd, tmp_name = tempfile.mkstemp(
            prefix=f".{p.name}.", suffix=".part" + p.suffix, dir=p.parent
        )
    except OSError as exc:
        raise OutputError(f"cannot write {str(p)!r}: {_reason(exc)}") from exc
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        if not tmp.is_file() or (require_data and tmp.stat().st_size == 0):
            raise OSError(0, "the writer produced no data")
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, p)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        if isinstance(exc, OutputError | KeyboardInterrupt | SystemExit):
            raise
        if isinstance(exc, OSError):
            raise OutputError(f"cannot write {str(p)!r}: {_reason(exc)}") from exc
        raise


@contextlib.contextmanager
def atomic_open(
    path: str | os.PathLike[str], mode: str = "w", encoding: str | None = "utf-8", **kw: Any
) -> Iterator[IO[Any]]:
    """``open(path, mode)`` that writes atomically (``mode`` ``"w"`` or ``"wb"``).

    Examples
    --------
    >>> import tempfile, os
    >>> from vislight.io.output import atomic_open
    >>> target = os.path.join(tempfile.mkdtemp(), "t.csv")
    >>> with atomic_open(target, newline="") as fh:
    ...     _ = fh.write("a,b\\n")
    >>> open(target).read()
    'a,b\\n'
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"mode must be 'w' or 'wb', got {mode!r}")
    with atomic_path(path) as tmp:
        if "b" in mode:
            with open(tmp, mode, **kw) as fh:
                yield fh
        else:
            with open(tmp, mode, encoding=encoding, **kw) as fh:
                yield fh


def write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; returns the path written."""
    with atomic_open(path, "wb") as fh:
        fh.write(data)
    return Path(os.fspath(path))


def write_text(path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically; returns the path written."""
    return write_bytes(path, text.encode(encoding))


def encode_image(rgb: ArrayLike, fmt: str = "PNG") -> bytes:
    """Encode an ``(H, W, 3|4)`` uint8 image (row 0 at the top) as PNG or JPEG bytes."""
    from PIL import Image

    arr = np.ascontiguousarray(rgb)
    if arr.dtype != np.uint8:
        raise TypeError(f"image must be uint8, got dtype {arr.dtype}")
    if arr.ndim != 3 or arr.shape[2] not in (3, 4) or arr.shape[0] < 1 or arr.shape[1] < 1:
        raise ValueError(f"image must have shape (H, W, 3) or (H, W, 4), got {arr.shape}")
    if fmt == "JPEG" and arr.shape[2] == 4:
        arr = np.ascontiguousarray(arr[..., :3])  # JPEG has no alpha
    buf = io.BytesIO()
    img = Image.fromarray(arr, mode="RGBA" if arr.shape[2] == 4 else "RGB")
    if fmt == "JPEG":
        img.save(buf, format="JPEG", quality=95)
    else:
        img.save(buf, format=fmt)
    return buf.getvalue()


def write_image(path: str | os.PathLike[str], rgb: ArrayLike) -> Path:
    """Write an ``(H, W, 3|4)`` uint8 image (row 0 at the top), encoded by suffix.

    ``path`` without a suffix gets ``.png``; the returned path is the one written.
    Raises :class:`UnsupportedOutputError` for another suffix and :class:`OutputError`
    when the write fails (nothing is left behind).
    """
    p = image_path(path)
    return write_bytes(p, encode_image(rgb, IMAGE_FORMATS[p.suffix.lower()]))


def save_figure(fig: Any, path: str | os.PathLike[str], **savefig_kw: Any) -> Path:
    """``fig.savefig(path, **savefig_kw)`` (matplotlib), written atomically.

    The format is the suffix's (matplotlib's own list: png, svg, pdf, ...).
    """
    p = Path(os.fspath(path))
    fmt = p.suffix.lstrip(".").lower() or "png"
    if not p.suffix:
        p = p.with_name(p.name + ".png")
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, **savefig_kw)
    return write_bytes(p, buf.getvalue())


def write_with(path: str | os.PathLike[str], writer: Callable[[Path], Any]) -> Path:
    """Call ``writer(tmp)`` on a temporary path and rename it onto ``path``.

    Examples
    --------
    >>> import pyvista as pv, tempfile, os
    >>> from vislight.io.output import write_with
    >>> p = write_with(os.path.join(tempfile.mkdtemp(), "s.vtk"), pv.Sphere().save)
    >>> p.stat().st_size > 0
    True
    """
    with atomic_path(path, require_data=True) as tmp:
        writer(tmp)
    return Path(os.fspath(path))
