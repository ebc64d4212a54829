"""The result of a render: an image (linear RGB), how it is encoded, and what it cost.

One type for every renderer (:class:`RenderResult`), below them all, so that each can
return it without importing another.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vislight.core.color import ENCODINGS, encode, to_uint8
from vislight.plots.effects import Effects

__all__ = ["RaytraceResult", "RenderResult"]


@dataclasses.dataclass
class RenderResult:
    """An image from any renderer, and what it cost.

    Every renderer returns one: :func:`vislight.raytrace` (``backend="raytrace"``),
    :func:`vislight.render` (the backend it chose, and why) and the spectral renderers.
    ``vislight.RaytraceResult`` is this same class under the name it had when only the ray
    tracer returned it.

    Attributes
    ----------
    linear : ndarray, shape (H, W, 3) or (H, W, 4)
        Linear RGB, unclamped (docs/model.md values); the 4th channel is coverage.
    encoding : {"linear", "srgb"}
        How :attr:`image` is encoded.
    stats : dict
        ``rays``: counts by kind (``primary``, ``shadow``, ``reflection``,
        ``refraction``, ``transparency``) and ``shadow_skipped`` (points facing
        away from a shadow-casting light, for which no ray was cast);
        ``seconds``: wall time by phase (``scene``, ``build``, ``trace``,
        ``total``) and worker time by kind of work (``intersect``, ``shadow``,
        ``shade``); ``max_weight``: the largest path weight at each depth;
        ``samples``, ``max_depth``, ``threads``, ``triangles``, ``size``.
    rays : list, optional
        Every batch of rays cast (``raytrace(record_rays=True)``).
    backend : str
        ``"raytrace"``, ``"shader"`` or ``"vtk"`` (empty where not said).
    reason : str
        Why :func:`vislight.render` chose that backend.
    effects : Effects, optional
        What the scene called for (:func:`vislight.plots.effects`).
    layers : list of vislight.plots.overlays.Layer
        GL layers composited over the image, in order, after it is clamped and encoded
        (their colours are display values, as VTK drew them): the ray tracer's GL props
        and 2D overlays. :attr:`linear` is the image without them.
    """

    linear: NDArray[np.float64]
    stats: dict[str, Any]
    encoding: str = "linear"
    rays: list | None = None
    backend: str = ""
    reason: str = ""
    effects: Effects | None = None
    layers: list = dataclasses.field(default_factory=list)

    @property
    def image(self) -> NDArray[np.float64]:
        """The image in :attr:`encoding`: clamped to [0, 1], sRGB-encoded if asked.

        ``"linear"`` returns the linear values clamped to [0, 1] (display clamps:
        docs/model.md, "The colour of a point"); the alpha channel, if any, is kept as is.
        """
        return self.encoded(self.encoding)

    def encoded(self, encoding: str = "linear") -> NDArray[np.float64]:
        """The image clamped and encoded (``"linear"`` or ``"srgb"``)."""
        if encoding not in ENCODINGS:
            raise ValueError(f"encoding must be one of {ENCODINGS}, got {encoding!r}")
        rgb = encode(self.linear[..., :3], encoding)
        alpha = np.clip(self.linear[..., 3:], 0, 1) if self.linear.shape[-1] == 4 else None
        if self.layers and alpha is None:
            for layer in self.layers:
                rgb = layer.over(rgb)
        elif self.layers:  # premultiplied: I a' = C + T (I a), a' = 1 - T (1 - a)
            pre = rgb * alpha
            for layer in self.layers:
                pre = layer.over(pre)
                alpha = 1.0 - layer.transmittance.mean(-1, keepdims=True) * (1.0 - alpha)
            rgb = np.divide(pre, alpha, out=np.zeros_like(pre), where=alpha > 0)
        rgb = np.clip(rgb, 0.0, 1.0)
        if alpha is not None:
            return np.concatenate([rgb, alpha], axis=-1)
        return rgb

    def save(self, path: str | Path, encoding: str | None = None) -> Path:
        """Write the image as an 8-bit PNG or JPEG (by suffix), atomically.

        ``encoding`` defaults to :attr:`encoding`. A path without a suffix gets
        ``.png``; another suffix raises :class:`vislight.io.output.UnsupportedOutputError`,
        a failed write :class:`vislight.io.output.OutputError` (no partial file is left).
        Returns the path written.

        Examples
        --------
        >>> import numpy as np
        >>> from vislight.renderers.result import RenderResult
        >>> import tempfile, os
        >>> res = RenderResult(np.full((2, 2, 3), 0.5), {})
        >>> p = res.save(os.path.join(tempfile.mkdtemp(), "x.png"))
        >>> p.suffix
        '.png'
        """
        from vislight.io.output import write_image

        return write_image(path, self.to_uint8(encoding))

    def to_uint8(self, encoding: str | None = None) -> NDArray[np.uint8]:
        """The 8-bit image :meth:`save` writes (``encoding`` defaults to :attr:`encoding`).

        Examples
        --------
        >>> import numpy as np
        >>> from vislight.renderers.result import RenderResult
        >>> RenderResult(np.full((1, 1, 3), 0.5), {}).to_uint8().tolist()
        [[[128, 128, 128]]]
        """
        enc = self.encoding if encoding is None else encoding
        if self.layers:  # composited in display values, then 8 bits
            return np.floor(self.encoded(enc) * 255 + 0.5).astype(np.uint8)
        rgb = to_uint8(self.linear[..., :3], enc)
        if self.linear.shape[-1] == 4:
            a = np.floor(np.clip(self.linear[..., 3:], 0, 1) * 255 + 0.5).astype(np.uint8)
            rgb = np.concatenate([rgb, a], axis=-1)
        return rgb


#: The same class: the name :func:`vislight.raytrace`'s result had before every renderer
#: returned one type.
RaytraceResult = RenderResult
