"""What every experiment of the study shares: the row format, timing and error.

A *row* is one measurement: a dict with the keys of :data:`COLUMNS`. Error is
always measured on the 8-bit image a renderer shows (the reference rounded
the way OpenGL rounds, :func:`vislight.core.color.to_uint8`), as CIEDE2000 mean and
95th percentile plus the largest difference in 8-bit steps
(:func:`vislight.core.color.delta_e_stats`). Time is the median of repeats after a
warm-up; variants compared with each other are timed in alternation, so that
load from other processes falls on all of them alike.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import platform
import statistics
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vislight.core.color import delta_e_stats, to_uint8
from vislight.io.output import save_figure

__all__ = [
    "COLUMNS",
    "REQUIRED",
    "TWO_SIDED",
    "Config",
    "image_error",
    "frame_timer",
    "save_gallery",
    "gl_renderer",
    "machine",
    "make_row",
    "reproduce",
    "time_alternating",
    "time_median",
]

#: The columns of ``study.csv``, in order. The first seven are the issue's minimum.
COLUMNS = (
    "experiment",
    "variant",
    "triangles",
    "time_ms",
    "delta_e_mean",
    "delta_e_p95",
    "max_abs_255",
    "renderer",
    "scene",
    "pixels",
    "lights",
    "alpha",
    "angle_deg",
    "offset",
    "depth",
    "time_ratio",
    "machine",
    "reproduce",
    "note",
)

#: Two-sided lighting in the study's scenes. Off: they are closed surfaces (a
#: sphere) or seen from the front (the plane). docs/model.md's two-sided rule
#: ("Hard cases") flips a
#: normal wherever ``n.v < 0``; on a coarse mesh interpolated normals near the
#: silhouette do face away, and flipping them lights the rim from behind (the
#: interpolation study measures this as the ``phong-two-sided`` variant).
TWO_SIDED = False

#: Columns every row must fill with a finite number.
REQUIRED = ("triangles", "time_ms", "delta_e_mean", "delta_e_p95", "max_abs_255")


@dataclasses.dataclass(frozen=True)
class Config:
    """Sizes of one run of the study.

    ``quick`` (the test's setting) uses small windows, coarse meshes and few
    repeats, so that the whole study runs in well under a minute.

    Examples
    --------
    >>> from vislight.apps.study.common import Config
    >>> Config(quick=True).size
    (160, 120)
    """

    quick: bool = False
    output: str | None = None

    @property
    def size(self) -> tuple[int, int]:
        """Window size (width, height) of the accuracy images."""
        return (160, 120) if self.quick else (640, 480)

    @property
    def repeats(self) -> int:
        """Timed repeats per variant (after one warm-up)."""
        return 3 if self.quick else 15

    @property
    def resolutions(self) -> tuple[int, ...]:
        """Sphere resolutions (theta = phi) of the interpolation study."""
        return (8, 16, 32) if self.quick else (6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 256)

    @property
    def plane_resolutions(self) -> tuple[int, ...]:
        """Plane subdivisions per side of the interpolation study."""
        return (1, 4) if self.quick else (1, 2, 4, 8, 16, 32, 64)

    @property
    def flag(self) -> str:
        """The command-line flag that selects this configuration."""
        return " --quick" if self.quick else ""


def reproduce(experiment: str, config: Config) -> str:
    """The command that re-runs the measurement of a row."""
    return f"vislight study --only {experiment}{config.flag} --output DIR"


@functools.cache
def gl_renderer() -> str:
    """The OpenGL renderer string of an off-screen VTK window (e.g. Mesa llvmpipe)."""
    try:
        import pyvista as pv

        info = pv.GPUInfo()
        return f"{info.renderer}; {info.version}"
    except Exception as exc:  # pragma: no cover - depends on the machine
        return f"unknown GL ({type(exc).__name__})"


@functools.cache
def machine() -> str:
    """A one-line description of the machine: CPU, cores, OS, GL renderer."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:  # pragma: no cover - not Linux
        pass
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return f"{cpu}, {cores} cores, {platform.system()} {platform.release()}; GL {gl_renderer()}"


def make_row(experiment: str, variant: str, renderer: str, config: Config, **values: Any) -> dict:
    """A row with every column of :data:`COLUMNS` (missing ones empty).

    Examples
    --------
    >>> from vislight.apps.study.common import Config, make_row
    >>> row = make_row("interpolation", "phong", "numpy", Config(True), triangles=96)
    >>> row["variant"], row["triangles"], row["alpha"]
    ('phong', 96, '')
    """
    unknown = set(values) - set(COLUMNS)
    if unknown:
        raise ValueError(f"unknown study columns {sorted(unknown)}")
    row = {c: "" for c in COLUMNS}
    row.update(experiment=experiment, variant=variant, renderer=renderer, machine=machine())
    row["reproduce"] = reproduce(experiment, config)
    row.update(values)
    return row


def image_error(
    image: ArrayLike, reference: ArrayLike, mask: ArrayLike | None = None
) -> dict[str, float]:
    """Error of a rendered image against the exact reference, on the 8-bit display.

    ``image`` is uint8 (a screenshot) or linear float (rounded here with
    :func:`~vislight.core.color.to_uint8`); ``reference`` is linear float and is
    rounded the same way, so that a perfect renderer scores 0 and the error
    of the 8-bit output format itself is not counted. ``mask`` selects the
    object's pixels.

    Examples
    --------
    >>> import numpy as np
    >>> from vislight.apps.study.common import image_error
    >>> image_error(np.full((2, 2, 3), 0.5), np.full((2, 2, 3), 0.5))["delta_e_mean"]
    0.0
    """
    img = np.asarray(image)
    if img.dtype != np.uint8:
        img = to_uint8(img[..., :3])
    ref = to_uint8(np.asarray(reference)[..., :3])
    return delta_e_stats(img[..., :3], ref, mask=mask)


def time_median(fn: Callable[[], Any], repeats: int, warmup: int = 1) -> float:
    """Median wall time of ``fn()`` in milliseconds, after ``warmup`` calls."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def time_alternating(
    fns: Mapping[str, Callable[[], Any]],
    repeats: int,
    warmup: int = 1,
    setup: Mapping[str, Callable[[], Any]] | None = None,
) -> dict[str, float]:
    """Median times (ms) of several variants, run in turn: A B C A B C ...

    ``setup[name]()`` (untimed) runs before each timed call of ``name``, for
    instance to switch a shared plotter to that variant and draw one frame.
    """
    setup = setup or {}
    times: dict[str, list[float]] = {k: [] for k in fns}
    for name, fn in fns.items():
        if name in setup:
            setup[name]()
        for _ in range(warmup):
            fn()
    for _ in range(repeats):
        for name, fn in fns.items():
            if name in setup:
                setup[name]()
            t0 = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t0)
    return {k: 1e3 * statistics.median(v) for k, v in times.items()}


def frame_timer(plotter: Any) -> Callable[[], None]:
    """A function drawing one complete frame of ``plotter`` (render, then glFinish)."""
    win = plotter.render_window

    def frame() -> None:
        win.Render()
        win.WaitForCompletion()

    return frame


def fit_exponent(work: ArrayLike, times: ArrayLike) -> float:
    """Growth exponent ``b`` of ``time ~ work^b``: the least-squares log-log slope.

    Examples
    --------
    >>> from vislight.apps.study.common import fit_exponent
    >>> round(fit_exponent([1, 2, 4, 8], [3, 6, 12, 24]), 6)
    1.0
    """
    x = np.log(np.asarray(work, dtype=float))
    y = np.log(np.asarray(times, dtype=float))
    if x.size < 2:
        return math.nan
    return float(np.polyfit(x, y, 1)[0])


def save_gallery(config: Config, name: str, panels: Mapping[str, ArrayLike]) -> str | None:
    """Save example images side by side as ``{name}_images.png`` in the output folder.

    ``panels`` maps a title to an image (uint8, or linear float shown through
    :func:`~vislight.core.color.to_uint8`). Returns the path, or ``None`` when the
    run has no output folder.
    """
    if not config.output:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    count = len(panels)
    cols = min(count, 4)
    rows = (count + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.4 * cols, 2.9 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, (title, img) in zip(axes.ravel(), panels.items(), strict=False):
        arr = np.asarray(img)
        if arr.dtype != np.uint8:
            arr = to_uint8(arr[..., :3])
        ax.imshow(arr[..., :3], interpolation="nearest")
        ax.set_title(title, fontsize=8)
    fig.tight_layout()
    path = os.path.join(config.output, f"{name}_images.png")
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def screenshot(plotter: Any) -> NDArray[np.uint8]:
    """The current frame as uint8 RGB (rendered first), top row first."""
    plotter.render()
    return np.asarray(plotter.screenshot(return_img=True))[..., :3]


def depth_mask(plotter: Any) -> NDArray[np.bool_]:
    """Pixels covered by any surface (from the z-buffer), top row first."""
    depth = plotter.get_image_depth(fill_value=np.nan)
    return ~np.isnan(np.asarray(depth))
