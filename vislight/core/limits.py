"""What can work: image sizes, memory and light counts each backend handles.

Refused early, with the numbers, instead of failing late (a SIGABRT inside VTK, a
224 GiB allocation, a black image past the GL size limit, a first frame that takes
minutes). The limits and how they were measured are in docs/reliability.md.

Examples
--------
>>> from vislight.core.limits import check_image_memory, image_bytes
>>> image_bytes(1600, 1200, "raytrace") < 1 << 30
True
>>> check_image_memory(100_000, 100_000, "raytrace")
Traceback (most recent call last):
...
vislight.core.limits.ResourceLimitError: size 100000x100000 needs about ... GiB with backend ...
"""

from __future__ import annotations

import os
from typing import Any

from vislight.core.validate import as_size

__all__ = [
    "BYTES_PER_PIXEL",
    "GL_MAX_LIGHT_VALUE",
    "GL_MAX_SIZE",
    "GL_MIN_ACTOR_FRACTION",
    "MAX_LIGHTS",
    "MAX_LIGHT_SAMPLES",
    "MAX_NESTING",
    "MAX_RETRIES",
    "MAX_SAMPLES",
    "MAX_SWEEP_FIGURES",
    "MEMORY_FRACTION",
    "RAYTRACE_EXTENT",
    "SCHEDULER_TIMEOUT",
    "WORKERS_PER_CORE",
    "ZOOM_RANGE",
    "ResourceLimitError",
    "available_memory",
    "check_actor_scales",
    "check_backend_limits",
    "check_count",
    "check_image_memory",
    "check_light_count",
    "check_scene_extent",
    "check_workers",
    "cpu_count",
    "gl_light_scale",
    "image_bytes",
    "max_workers",
]

#: Largest width or height the GL backends draw (Mesa llvmpipe's framebuffer limit,
#: 16384; past it VTK renders a black image without a word: measured).
GL_MAX_SIZE = 16384

#: Peak bytes per pixel, rounded up from what was measured (docs/reliability.md). The ray
#: tracer: 98 (its float64 accumulation, background and result; maximum resident memory
#: at 3000x2000 less that at 100x100). The GL backends: the growth of the maximum resident
#: memory from 2048x2048 to 4096x4096, a shadowed figure written as a PNG: ``vtk`` 45
#: (llvmpipe's framebuffers, about 36, and the screenshot), ``shader`` 50 (the same, its
#: visibility texture, 4 a block of 4 lights, and its shadow pass: the rasteriser's depth
#: buffer and triangle per pixel, 12, freed before the screenshot).
BYTES_PER_PIXEL: dict[str, int] = {"raytrace": 160, "vtk": 56, "shader": 64}

#: An image may take at most this fraction of the memory available now.
MEMORY_FRACTION = 0.5

#: Most non-ambient lights each GL backend takes: beyond them the first frame takes
#: more than about 10 s on a 2-core llvmpipe machine (measured: docs/reliability.md).
#: The ray tracer has no such limit (1000 lights take about 1 s). Change it here if your
#: machine compiles shaders faster.
MAX_LIGHTS: dict[str, int] = {"vtk": 64, "shader": 128}


#: Largest light value (intensity times a colour component) the GL backends pass to their
#: float32 shaders. float32 ends at 3.4e38; 1e30 leaves room for sums over every light
#: and the attenuation factor. The image is unchanged: display clamps at 1, so a light
#: this bright saturates every pixel it reaches by more than 1e-30 of its value.
GL_MAX_LIGHT_VALUE = 1e30


#: Range of scene sizes (bounding-box diagonal, world units) the ray tracer draws. Embree
#: traces in float32: a unit sphere scaled by 1e14 or more, or by 1e-20 or less, comes
#: out as a blank image (measured; 1e13 and 1e-15 are still exact).
RAYTRACE_EXTENT = (1e-12, 1e12)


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


def image_bytes(width: int, height: int, backend: str, *, multi_samples: int = 0) -> int:
    """Estimated peak bytes to render a ``width x height`` image with ``backend``.

    ``multi_samples`` adds the GL multisample framebuffer (8 bytes per sample per pixel).
    """
    per_px = BYTES_PER_PIXEL.get(backend, max(BYTES_PER_PIXEL.values()))
    if backend != "raytrace":
        per_px += 8 * max(int(multi_samples), 0)
    return int(width) * int(height) * per_px


def check_image_memory(
    width: int, height: int, backend: str, *, multi_samples: int = 0, field: str = "size"
) -> None:
    """Refuse an image that needs more than :data:`MEMORY_FRACTION` of available memory,
    or (GL backends) is larger than :data:`GL_MAX_SIZE` on a side.

    Raises :class:`ResourceLimitError` with the estimate and what is available.
    """
    w, h = as_size((width, height), field)
    if backend in ("vtk", "shader") and max(w, h) > GL_MAX_SIZE:
        raise ResourceLimitError(
            f"{field} {w}x{h} is larger than the GL backends draw ({GL_MAX_SIZE} pixels a "
            f"side; past it the image comes out black): use a smaller size, or "
            f"backend='raytrace', which has no such limit"
        )
    need = image_bytes(w, h, backend, multi_samples=multi_samples)
    have = available_memory()
    if need > MEMORY_FRACTION * have:
        raise ResourceLimitError(
            f"{field} {w}x{h} needs about {need / 2**30:.2g} GiB with backend {backend!r}; "
            f"this machine has {have / 2**30:.3g} GiB available (at most "
            f"{MEMORY_FRACTION:.0%} is used for one image): render a smaller size, or tiles"
        )


def check_light_count(n_lights: int, backend: str) -> None:
    """Refuse more non-ambient lights than :data:`MAX_LIGHTS` allows for ``backend``.

    Examples
    --------
    >>> from vislight.core.limits import check_light_count
    >>> check_light_count(1000, "raytrace")
    >>> check_light_count(1000, "vtk")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    vislight.core.limits.ResourceLimitError: lights: 1000 lights, the 'vtk' backend ...
    """
    limit = MAX_LIGHTS.get(backend)
    if limit is None or n_lights <= limit:
        return
    others = [f"{b!r} up to {n}" for b, n in MAX_LIGHTS.items() if b != backend and n > limit]
    more = ", ".join(others + ["'raytrace' (no limit; 1000 lights take about 1 s)"])
    raise ResourceLimitError(
        f"lights: {n_lights} lights, the {backend!r} backend handles at most {limit} in "
        f"reasonable time (its shader compile grows with the light count; see "
        f"docs/reliability.md); backends that take more: {more}. "
        f"vislight.core.limits.MAX_LIGHTS[{backend!r}] sets the limit"
    )


def check_backend_limits(plotter: Any, lighting: Any, backend: str) -> None:
    """The checks of a GL backend before it is applied: light count, window size, memory."""
    n = sum(1 for light in lighting.lights if light.kind != "ambient")
    check_light_count(n, backend)
    size = tuple(int(x) for x in plotter.window_size)
    ms = 0
    ren_win = getattr(plotter, "render_window", None)
    if ren_win is not None and hasattr(ren_win, "GetMultiSamples"):
        ms = int(ren_win.GetMultiSamples())
    check_image_memory(size[0], size[1], backend, multi_samples=ms, field="window_size")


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


def check_scene_extent(diagonal: float) -> None:
    """Refuse a scene the ray tracer cannot draw in float32 (:data:`RAYTRACE_EXTENT`).

    Examples
    --------
    >>> from vislight.core.limits import check_scene_extent
    >>> check_scene_extent(3.0)
    >>> check_scene_extent(3e30)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    vislight.core.limits.ResourceLimitError: scene: the ray tracer draws scenes 1e-12 to 1e+12 ...
    """
    lo, hi = RAYTRACE_EXTENT
    d = float(diagonal)
    if lo < d <= hi:  # the tracer's diagonal is floored at 1e-12: that floor is refused
        return
    raise ResourceLimitError(
        f"scene: the ray tracer draws scenes {lo:g} to {hi:g} across (Embree traces in "
        f"float32), this one is {d:.3g}: scale it (e.g. mesh.scale({1.0 / d:.0e})), or use a "
        "GL backend (vtk, shader)"
    )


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
