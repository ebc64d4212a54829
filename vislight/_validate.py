"""Input validation shared by every public constructor and function.

Every check raises ``ValueError`` or ``TypeError`` whose message names the
field and the offending value, as the project's standards require.
"""

from __future__ import annotations

import numbers
from collections.abc import Iterable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "as_color",
    "as_direction",
    "as_finite",
    "as_scalar",
    "as_vec3",
    "frozen",
]


def frozen(arr: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return ``arr`` marked read-only (used by the immutable value types)."""
    arr = np.array(arr, dtype=np.float64, copy=True)
    arr.setflags(write=False)
    return arr


def _short(value: Any) -> str:
    from .diagnostics import plain  # numbers written plainly, never np.float64(...)

    text = plain(value)
    return text if len(text) <= 80 else text[:77] + "..."


def as_scalar(
    value: Any,
    field: str,
    *,
    minimum: float | None = None,
    maximum: float | None = None,
    exclusive_minimum: bool = False,
) -> float:
    """Validate one finite real number, optionally within bounds."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real | np.floating | np.integer):
        raise TypeError(f"{field} must be a real number, got {_short(value)}")
    x = float(value)
    if not np.isfinite(x):
        raise ValueError(f"{field} must be finite, got {x!r}")
    if minimum is not None:
        if exclusive_minimum and x <= minimum:
            raise ValueError(f"{field} must be > {minimum}, got {x!r}")
        if not exclusive_minimum and x < minimum:
            raise ValueError(f"{field} must be >= {minimum}, got {x!r}")
    if maximum is not None and x > maximum:
        raise ValueError(f"{field} must be <= {maximum}, got {x!r}")
    return x


def as_finite(value: ArrayLike, field: str, *, shape: tuple[int | None, ...] | None = None):
    """Validate a finite float64 array, optionally of a given shape (``None`` = any)."""
    if isinstance(value, str | bytes):
        raise TypeError(f"{field} must be numeric, got {_short(value)}")
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{field} must be numeric, got {_short(value)}") from exc
    if shape is not None:
        ok = arr.ndim == len(shape) and all(
            want is None or got == want for got, want in zip(arr.shape, shape, strict=True)
        )
        if not ok:
            want = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
            raise ValueError(f"{field} must have shape {want}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = arr[~np.isfinite(arr)].ravel()[0]
        raise ValueError(f"{field} must be finite, got {bad!r} in {_short(value)}")
    return arr


def as_vec3(value: ArrayLike, field: str) -> NDArray[np.float64]:
    """Validate a finite 3-vector."""
    if isinstance(value, Iterable) and not isinstance(value, str | bytes | np.ndarray):
        value = list(value)
        if len(value) != 3:
            raise ValueError(f"{field} must have 3 components, got {len(value)}: {_short(value)}")
    return as_finite(value, field, shape=(3,))


def as_direction(value: ArrayLike, field: str) -> NDArray[np.float64]:
    """Validate a non-zero finite 3-vector and return it normalised."""
    v = as_vec3(value, field)
    norm = float(np.linalg.norm(v))
    if norm == 0.0 or not np.isfinite(norm):
        raise ValueError(f"{field} must be a non-zero direction, got {_short(value)}")
    return v / norm


def as_color(value: Any, field: str, *, maximum: float | None = None) -> NDArray[np.float64]:
    """Parse a colour as PyVista accepts it and return linear RGB floats.

    Accepted: a colour name or hex string (PyVista's table, numbers used as
    linear values exactly as VTK uses them), a sequence of three floats, a
    grey level (one float), or an integer triple in 0-255 as PyVista reads it.
    Integer triples that are all 0 or 1 are ambiguous between the two readings
    (PyVista takes ``(1, 1, 1)`` as almost black) and are rejected.

    Values must be finite and ``>= 0``; with ``maximum`` they must not exceed it
    (reflectances use ``maximum=1``; lights may be brighter than 1).
    """
    if isinstance(value, str):
        import pyvista as pv

        try:
            rgb = np.asarray(pv.Color(value).float_rgb, dtype=np.float64)
        except ValueError as exc:
            raise ValueError(f"{field}: unknown colour {value!r}") from exc
        return rgb
    if hasattr(value, "float_rgb"):  # pyvista.Color
        value = value.float_rgb
    rgb_attr = getattr(value, "rgb", None)  # vislight's spectral colours
    if rgb_attr is not None and not isinstance(value, np.ndarray | tuple | list):
        value = rgb_attr() if callable(rgb_attr) else rgb_attr
    if isinstance(value, bool):
        raise TypeError(f"{field} must be a colour, got {value!r}")
    if isinstance(value, numbers.Real | np.floating | np.integer):
        value = [float(value)] * 3
    seq = value if isinstance(value, np.ndarray) else None
    if seq is None:
        try:
            seq = list(value)
        except TypeError as exc:
            raise TypeError(f"{field} must be a colour, got {_short(value)}") from exc
        if len(seq) != 3:
            raise ValueError(f"{field} must have 3 components (R, G, B), got {_short(value)}")
        if any(isinstance(c, bool) for c in seq):
            raise TypeError(f"{field} must be a colour, got {_short(value)}")
        all_int = all(isinstance(c, numbers.Integral) for c in seq)
    else:
        all_int = np.issubdtype(seq.dtype, np.integer)
    arr = as_finite(seq, field, shape=(3,))
    if all_int:
        if np.all((arr == 0) | (arr == 1)) and np.any(arr == 1):
            raise ValueError(
                f"{field} = {_short(value)} is ambiguous: integer colours are read as 0-255 "
                "like PyVista; write floats such as (1.0, 1.0, 1.0) for linear values"
            )
        if np.any(arr > 255):
            raise ValueError(f"{field} integer components must be in 0-255, got {_short(value)}")
        arr = arr / 255.0
    if np.any(arr < 0):
        raise ValueError(f"{field} components must be >= 0, got {_short(value)}")
    if maximum is not None and np.any(arr > maximum):
        raise ValueError(
            f"{field} components must be in [0, {maximum:g}] (a reflectance), got {_short(value)}"
        )
    return arr
