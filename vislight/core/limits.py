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
    "MAX_LIGHTS",
    "MEMORY_FRACTION",
    "RAYTRACE_EXTENT",
    "ResourceLimitError",
    "available_memory",
    "check_backend_limits",
    "check_image_memory",
    "check_light_count",
    "check_scene_extent",
    "gl_light_scale",
    "image_bytes",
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
