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
    "as_bool",
    "as_color",
    "as_finite",
    "as_scalar",
    "as_size",
    "as_vec3",
    "check_open_plotter",
    "check_shade_arguments",
    "frozen",
]


def frozen(arr: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return ``arr`` marked read-only (used by the immutable value types)."""
    arr = np.array(arr, dtype=np.float64, copy=True)
    arr.setflags(write=False)
    return arr


def _short(value: Any) -> str:
    from vislight.core.diagnostics import plain  # numbers written plainly, never np.float64(...)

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
        raw = np.asarray(value)
    except (TypeError, ValueError) as exc:  # ragged sequences
        raise ValueError(f"{field} must be a regular numeric array, got {_short(value)}") from exc
    if raw.dtype.kind == "c":
        raise TypeError(f"{field} must be real, got complex values in {_short(value)}")
    if raw.dtype.kind not in "biuf":
        if raw.dtype.kind == "O" and any(isinstance(x, complex) for x in raw.ravel()):
            raise TypeError(f"{field} must be real, got complex values in {_short(value)}")
        if (
            raw.dtype.kind in "USO"
            and raw.size
            and not all(isinstance(x, numbers.Real) for x in raw.ravel())
        ):
            raise TypeError(f"{field} must be numeric, got {_short(value)}")
    try:
        arr = np.asarray(raw, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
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
        raise ValueError(f"{field} must be finite, got {float(bad)!r} in {_short(value)}")
    return arr


def as_vec3(value: ArrayLike, field: str) -> NDArray[np.float64]:
    """Validate a finite 3-vector."""
    if isinstance(value, Iterable) and not isinstance(value, str | bytes | np.ndarray):
        value = list(value)
        if len(value) != 3:
            raise ValueError(f"{field} must have 3 components, got {len(value)}: {_short(value)}")
    return as_finite(value, field, shape=(3,))


def as_bool(value: Any, field: str) -> bool:
    """Validate ``True`` or ``False`` (numpy booleans too; not ``"yes"``, not ``1``)."""
    if not isinstance(value, bool | np.bool_):
        raise TypeError(f"{field} must be True or False, got {_short(value)}")
    return bool(value)


def as_size(value: Any, field: str = "size") -> tuple[int, int]:
    """Validate an image size ``(width, height)``: two integers >= 1.

    Memory is checked separately (:func:`vislight.renderers.registry.check_image_memory`).

    Examples
    --------
    >>> from vislight.core.validate import as_size
    >>> as_size((64, 48))
    (64, 48)
    >>> as_size((2.5, 3))
    Traceback (most recent call last):
    ...
    TypeError: size must be two integers (width, height), got (2.5, 3)
    """
    if isinstance(value, str | bytes) or not isinstance(value, Iterable):
        raise TypeError(f"{field} must be two integers (width, height), got {_short(value)}")
    items = list(value)
    if len(items) != 2:
        raise ValueError(f"{field} must be (width, height), got {_short(value)}")
    out = []
    for item in items:
        ok_int = isinstance(item, numbers.Integral | np.integer) and not isinstance(
            item, bool | np.bool_
        )
        if not ok_int:
            raise TypeError(f"{field} must be two integers (width, height), got {_short(value)}")
        out.append(int(item))
    for name, n in zip(("width", "height"), out, strict=True):
        if n < 1:
            raise ValueError(f"{field} {name} must be >= 1 pixel, got {n} in {_short(value)}")
    return out[0], out[1]


def check_open_plotter(plotter: Any, field: str = "plotter") -> Any:
    """Validate a PyVista plotter that is not closed (``pl.close()`` frees its window).

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight.core.validate import check_open_plotter
    >>> pl = pv.Plotter(off_screen=True, window_size=(8, 8))
    >>> pl.close()
    >>> check_open_plotter(pl)
    Traceback (most recent call last):
    ...
    ValueError: plotter is closed (pl.close() was called): make a new pyvista.Plotter
    """
    if getattr(plotter, "_closed", False) is True:
        raise ValueError(f"{field} is closed (pl.close() was called): make a new pyvista.Plotter")
    if not hasattr(plotter, "renderers"):
        raise TypeError(f"{field} must be a pyvista.Plotter, got {type(plotter).__name__}")
    if getattr(plotter, "render_window", 1) is None:
        raise ValueError(f"{field} is closed (pl.close() was called): make a new pyvista.Plotter")
    return plotter


def check_shade_arguments(
    points: ArrayLike,
    normals: ArrayLike,
    two_sided: Any,
    visibility: Any,
    *,
    defer_finite: bool = False,
) -> tuple[NDArray[np.float64], NDArray[np.float64], bool, tuple | None]:
    """The checks of :func:`vislight.shade` on its array and flag arguments.

    Returns ``points`` ``(N, 3)``, ``normals`` as given (the light kernel normalises
    them with :func:`vislight.core.geometry.unit_rows` in its own pass), ``two_sided``
    as a bool, and ``visibility`` as a tuple of ``(N,)`` arrays in [0, 1] or ``None``
    each (its length against the lights is checked by the caller).

    ``defer_finite=True``: where ``points`` and ``normals`` are float64 arrays of
    shape ``(N, 3)``, their finiteness is left to the caller, who checks it in the
    pass that reads them (:func:`vislight.kernel.specification.shade_sum` with
    ``check_inputs=True``) and, on failure, calls this again without deferring to raise
    the error in order. Other inputs are checked here as usual.
    """
    if defer_finite and _float_rows(points) and _float_rows(normals):
        if normals.shape != points.shape:
            return check_shade_arguments(points, normals, two_sided, visibility)
        p, n = np.asarray(points), np.asarray(normals)  # a subclass as a plain array
        return _shade_flags(p, n, two_sided, visibility)
    p = as_finite(points, "points")
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (N, 3), got shape {p.shape}")
    n = as_finite(normals, "normals")
    if n.shape != p.shape:
        raise ValueError(f"normals must have the shape of points {p.shape}, got shape {n.shape}")
    return _shade_flags(p, n, two_sided, visibility)


def _float_rows(x: Any) -> bool:
    return isinstance(x, np.ndarray) and x.dtype == np.float64 and x.ndim == 2 and x.shape[1] == 3


def _shade_flags(p, n, two_sided, visibility):
    """The rest of :func:`check_shade_arguments`, once ``p`` and ``n`` have their shapes."""
    flag = as_bool(two_sided, "two_sided")
    vis = None
    if visibility is not None:
        if isinstance(visibility, str | bytes) or not isinstance(visibility, Iterable):
            raise TypeError(
                "visibility must be a sequence with one (N,) array or None per light, "
                f"got {_short(visibility)}"
            )
        vis_list = []
        for i, entry in enumerate(visibility):
            if entry is None:
                vis_list.append(None)
                continue
            v = as_finite(entry, f"visibility[{i}]")
            if v.shape != (p.shape[0],):
                raise ValueError(
                    f"visibility[{i}] must have shape ({p.shape[0]},), got shape {v.shape}"
                )
            if v.size and (v.min() < 0.0 or v.max() > 1.0):
                bad = v[(v < 0) | (v > 1)][0]
                raise ValueError(
                    f"visibility[{i}] must be in [0, 1] (a shadow factor), got {float(bad)!r}"
                )
            vis_list.append(v)
        vis = tuple(vis_list)
    return p, n, flag, vis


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
