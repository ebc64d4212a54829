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
    "MEMORY_FRACTION",
    "ResourceLimitError",
    "available_memory",
    "gl_light_scale",
]

#: An image may take at most this fraction of the memory available now.
MEMORY_FRACTION = 0.5

#: Largest light value (intensity times a colour component) the GL backends pass to their
#: float32 shaders. float32 ends at 3.4e38; 1e30 leaves room for sums over every light
#: and the attenuation factor. The image is unchanged: display clamps at 1, so a light
#: this bright saturates every pixel it reaches by more than 1e-30 of its value.
GL_MAX_LIGHT_VALUE = 1e30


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
