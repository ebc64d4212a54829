"""The ray tracer's switches and shared constants.

:data:`TERMINATOR` and :data:`FUSED` choose between two exact ways of tracing (for
comparisons and tests); :func:`_kernels` imports the compiled passes on first use.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

#: Start shadow rays of smoothly shaded meshes from Hanika's terminator-corrected point
#: (:meth:`Geometry.shadow_origins`); False: from the hit point on the flat triangle.
TERMINATOR = True

#: Trace the scenes :meth:`Tracer._fused_inputs` accepts with the one-pass frame of
#: :func:`._kernels.frame`; False: always the wavefront (for comparisons).
FUSED = True

#: Layers a ray may pass through straight (opacity < 1) on one path.
MAX_LAYERS = 32
#: The sub-pixel position of a single sample: the pixel's centre (:func:`sample_offsets`).
_CENTRE = np.full((1, 2), 0.5)
#: Empty arguments of the compiled accumulation (no values, no background).
_NO_VALUES = np.zeros((0, 3))
_NO_BG = np.zeros((0, 3))


def _numpy_form() -> bool:
    """Trace with the numpy form of every pass (``VISLIGHT_NO_NUMBA=1``), not the
    compiled one of :mod:`._kernels` (the same arithmetic)."""
    return os.environ.get("VISLIGHT_NO_NUMBA", "") not in ("", "0")


def _kernels() -> Any:
    """:mod:`._kernels`, imported on first use (numba's start is paid then)."""
    from vislight.renderers.raytrace import _kernels as _tracer_kernels

    return _tracer_kernels
