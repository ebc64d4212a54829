"""What this machine can hold, and what the GL backends' float32 uniforms hold.

Refused early, with the numbers, instead of failing late (a SIGABRT inside VTK, a
224 GiB allocation, a black image past the GL size limit, a first frame that takes
minutes). Each backend's own limits (pixels a side, bytes per pixel, lights, scene size)
are in its entry of :mod:`vislight.renderers.registry`; the limits and how they were
measured are in docs/reliability.md.

Examples
--------
>>> from vislight.core.limits import available_memory
>>> available_memory() > 0
True
"""

from __future__ import annotations

import os
from typing import Any

__all__ = [
    "GL_MAX_LIGHT_VALUE",
    "GL_MIN_ACTOR_FRACTION",
    "MAX_LIGHT_SAMPLES",
    "MAX_NESTING",
    "MAX_RETRIES",
    "MAX_SAMPLES",
    "MAX_SWEEP_FIGURES",
    "MEMORY_FRACTION",
    "SCHEDULER_TIMEOUT",
    "WORKERS_PER_CORE",
    "ZOOM_RANGE",
    "ResourceLimitError",
    "available_memory",
    "check_actor_scales",
    "check_count",
    "check_workers",
    "cpu_count",
    "gl_light_scale",
    "max_workers",
]

#: An image may take at most this fraction of the memory available now.
MEMORY_FRACTION = 0.5

#: Largest light value (intensity times a colour component) the GL backends pass to their
#: float32 shaders. float32 ends at 3.4e38; 1e30 leaves room for sums over every light
#: and the attenuation factor. The image is unchanged: display clamps at 1, so a light
#: this bright saturates every pixel it reaches by more than 1e-30 of its value.
GL_MAX_LIGHT_VALUE = 1e30

#: Most ray-traced samples per pixel (``samples=`` of the ray tracer, ``--samples``, a
#: scene file's ``samples``). 4096 samples of a 1600x1200 figure are 7.9e9 camera rays,
#: hours on 2 cores; past it the noise is far below one 8-bit step.
MAX_SAMPLES = 4096

#: Most shadow rays per point of a sized light (``PointLight(radius=..., samples=...)``,
#: ``DistantLight(angle=..., samples=...)``). Each ray-traced sample of a lit point
#: casts this many rays to the light: at 1024 a 160x120 frame with 4 samples per pixel
#: casts 7.9e7 shadow rays per light (seconds on 2 cores); 10**6 ran for minutes. The
#: soft shadow's noise falls as 1/sqrt(samples): 1024 leaves 3% of the penumbra's
#: contrast, below what the camera samples average out.
MAX_LIGHT_SAMPLES = 1024

#: Camera zoom factors a scene file accepts (``camera.zoom``). 1e308 came out as a few
#: flat colours (the view angle underflows); at 1e4 the view is 1/10000 of the scene,
#: a detail of one pixel of the whole figure at 1600x1200 magnified to fill it.
ZOOM_RANGE = (1e-4, 1e4)

#: Most tries again of a failing figure in a batch (``retries=``, ``--retries``).
MAX_RETRIES = 100

#: Most worker processes per CPU core (``render_many(workers=...)``, ``--workers``):
#: each worker renders single-threaded and holds its own GL context and caches (about
#: 0.5 GB), so more than two per core only adds memory and task switching.
WORKERS_PER_CORE = 2

#: Most figures one scene file's ``[sweep]`` may plan. A sweep of 10**6 combinations
#: took 136 s and 6 GB to load; its figures would take days. Split a larger study
#: into several scene files.
MAX_SWEEP_FIGURES = 10_000

#: Deepest nesting of tables and arrays in a scene file. A scene file needs 3 levels
#: (``meshes[0].material.color``); a 5000-deep inline table overflowed Python's
#: recursion in the TOML reader.
MAX_NESTING = 32

#: Seconds to wait for a Dask scheduler given by address (``--scheduler``): a closed
#: port fails within 5 s (this wait and the client's own start; measured 4.06 s at 4),
#: instead of distributed's 30 s default. A scheduler that is up answers in
#: milliseconds.
SCHEDULER_TIMEOUT = 4.0


#: Smallest size of a surface, as a fraction of the scene's diagonal, that the GL
#: backends can show. VTK puts the near clipping plane at 1/1000 of the far one (24-bit
#: depth); to cover a pixel of a 1600-pixel, 30-degree view an object of size ``s`` must
#: be nearer than about ``3000 s``, and the near plane of a scene ``D`` across is about
#: ``D / 1000`` away: below ``s = 3e-7 D`` the object is smaller than a pixel or in front
#: of the near plane, wherever the camera is. A 1e-6 sphere beside a 1e6 one was drawn
#: as nothing without a word.
GL_MIN_ACTOR_FRACTION = 1e-6


class ResourceLimitError(ValueError):
    """Input this machine or backend cannot render in reasonable memory or time."""


def available_memory() -> int:
    """Bytes of memory available now (``MemAvailable``; else physical memory)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not Linux
        return 1 << 40


def gl_light_scale(light: Any, field: str = "light") -> float:
    """The factor (``<= 1``) that keeps ``light``'s values within float32 for GL.

    1 for every light whose largest value (intensity times a row component) is at most
    :data:`GL_MAX_LIGHT_VALUE`; else the factor bringing it there, with a
    :class:`~vislight.ApproximationWarning` naming the light and the value (VTK's and
    the shader's uniforms are float32: 1e39 would overflow to Inf and change pixels).

    Examples
    --------
    >>> import warnings
    >>> from vislight import PointLight
    >>> from vislight.core.limits import gl_light_scale
    >>> gl_light_scale(PointLight((0, 0, 1), intensity=2.0))
    1.0
    >>> with warnings.catch_warnings(record=True):
    ...     warnings.simplefilter("always")
    ...     gl_light_scale(PointLight((0, 0, 1), intensity=1e39))
    1e-09
    """
    import warnings

    import numpy as np

    from vislight.core.diagnostics import ApproximationWarning

    peak = float(np.max(light.matrix))
    if not peak > GL_MAX_LIGHT_VALUE:
        return 1.0
    warnings.warn(
        f"{field} ({light.kind}): intensity x colour {peak:.3g} exceeds what the GL "
        f"backends' float32 uniforms hold; drawn as {GL_MAX_LIGHT_VALUE:.0e} (the same "
        f"image: display clamps at 1)",
        ApproximationWarning,
        stacklevel=3,
    )
    return GL_MAX_LIGHT_VALUE / peak


def cpu_count() -> int:
    """CPU cores this process may run on (its affinity mask; else ``os.cpu_count()``)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def max_workers() -> int:
    """Most worker processes a local batch starts here: :data:`WORKERS_PER_CORE` a core."""
    return WORKERS_PER_CORE * cpu_count()


def check_count(value: Any, field: str, lo: int, hi: int, limit_name: str = "") -> int:
    """``value`` as an int in ``lo..hi``, or a ``ValueError``/``TypeError`` naming ``field``.

    ``limit_name`` names the constant of this module that sets ``hi`` (said in the
    error, with :class:`ResourceLimitError` when ``value`` is past it).

    Examples
    --------
    >>> from vislight.core.limits import check_count, MAX_SAMPLES
    >>> check_count(4, "samples", 1, MAX_SAMPLES)
    4
    >>> check_count(-3, "samples", 1, MAX_SAMPLES)
    Traceback (most recent call last):
    ...
    ValueError: samples must be an integer in 1..4096, got -3
    """
    import numpy as np

    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise TypeError(f"{field} must be an integer in {lo}..{hi}, got {value!r}")
    v = int(value)
    if v < lo:
        raise ValueError(f"{field} must be an integer in {lo}..{hi}, got {v}")
    if v > hi:
        where = f" (vislight.core.limits.{limit_name}; docs/reliability.md)" if limit_name else ""
        raise ResourceLimitError(f"{field} must be an integer in {lo}..{hi}{where}, got {v}")
    return v


def check_workers(workers: Any, field: str = "workers") -> int:
    """Refuse more worker processes than :func:`max_workers` (or fewer than 1).

    Examples
    --------
    >>> from vislight.core.limits import check_workers
    >>> check_workers(1)
    1
    >>> check_workers(10**6)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    vislight.core.limits.ResourceLimitError: workers must be an integer in 1..., got 1000000 ...
    """
    hi = max_workers()
    try:
        return check_count(workers, field, 1, hi)
    except ResourceLimitError:
        raise ResourceLimitError(
            f"{field} must be an integer in 1..{hi}, got {workers} ({cpu_count()} CPU cores "
            f"here, at most vislight.core.limits.WORKERS_PER_CORE = {WORKERS_PER_CORE} worker "
            "processes a core; give scheduler= for a cluster of more machines)"
        ) from None


def check_actor_scales(sizes: Any, extent: float) -> list[str]:
    """Warn about surfaces too small beside the scene for the GL backends to draw.

    ``sizes`` maps actor names to their bounding-box diagonals; ``extent`` is the
    scene's diagonal. Each actor smaller than :data:`GL_MIN_ACTOR_FRACTION` of it gets
    an :class:`~vislight.ApproximationWarning` naming it, the actor that sets the
    scene's size and the ratio. Returns the names warned about.

    Examples
    --------
    >>> import warnings
    >>> from vislight.core.limits import check_actor_scales
    >>> with warnings.catch_warnings(record=True) as w:
    ...     warnings.simplefilter("always")
    ...     check_actor_scales({"tiny": 2e-6, "huge": 2e6}, 2e6)
    ['tiny']
    >>> str(w[0].message)[:60]
    "actor 'tiny' (2e-06 across) is 1e-12 of the scene (2e+06 acr"
    """
    import warnings

    from vislight.core.diagnostics import ApproximationWarning

    d = float(extent)
    if not (d > 0 and d < float("inf")):
        return []
    largest = max(sizes, key=lambda k: sizes[k]) if sizes else None
    small = []
    for name, size in sizes.items():
        size = float(size)
        if size < GL_MIN_ACTOR_FRACTION * d:
            small.append(name)
            warnings.warn(
                f"actor {name!r} ({size:.3g} across) is {size / d:.2g} of the scene "
                f"({d:.3g} across, set by {largest!r}): the GL backends draw it "
                "smaller than a pixel, or clips it at the near plane (VTK keeps a depth "
                f"range of 1000:1; vislight.core.limits.GL_MIN_ACTOR_FRACTION = "
                f"{GL_MIN_ACTOR_FRACTION:g}); draw them in separate figures, or scale them",
                ApproximationWarning,
                stacklevel=3,
            )
    return small
