"""Does a rendered figure show its light? The check behind the gallery and its tests.

A figure whose lights are all put out (a marker that encloses the light and casts
shadows, a light behind every surface) still renders, with no error: its lit surfaces
come out as the ambient term alone, black when that is 0. This module measures it.

A *panel* is one rendered image of a figure (``teach.panel_figure`` writes where each
lies into the PNG, :data:`PANELS_KEY`; a PNG without them is one panel). Its
*background* is the colour of most of its border pixels; a pixel *shows light* when it
differs from the background by more than :data:`BACKGROUND_TOLERANCE` and one of its
channels reaches :data:`LIT_LEVEL`. A panel shows its light when at least
:data:`MIN_LIT_SHARE` of its non-background pixels do.

Measured on the 14 gallery figures at 160x120 a panel (``docs/check_site.py``): the
two figures whose marker put the light out had lit shares of at most 0.02 in every
panel (the marker itself); the lowest share of a panel of the other figures is 0.4.

Examples
--------
>>> import numpy as np
>>> from vislight.apps.teach.lightcheck import lit_share
>>> dark = np.zeros((40, 60, 3)); dark[:5] = 0.1  # a background band, the rest black
>>> lit = dark.copy(); lit[10:, :] = 0.6  # the floor lit
>>> round(lit_share(dark), 2), round(lit_share(lit), 2)
(0.0, 1.0)
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "BACKGROUND_TOLERANCE",
    "LIT_LEVEL",
    "MIN_LIT_SHARE",
    "PANELS_KEY",
    "light_problems",
    "lit_share",
    "panels",
]

#: The PNG text key that holds the rendered panels' boxes ``[[x, y, w, h], ...]`` (pixels,
#: from the top left), written by ``teach.finish``.
PANELS_KEY = "vislight:panels"
#: A pixel differing from the background by more than this (any channel, of 1) is not
#: background.
BACKGROUND_TOLERANCE = 3.0 / 255.0
#: A pixel shows light when one of its channels reaches this (of 1): above the ambient
#: term of the gallery's scenes (0 to 0.05) and the near-black of a shadow.
LIT_LEVEL = 0.12
#: A panel shows its light when this share of its non-background pixels does.
MIN_LIT_SHARE = 0.2


def _background(img: NDArray) -> NDArray:
    """The most common colour of the border pixels (quantised to 8 bits)."""
    border = np.concatenate([img[0], img[-1], img[:, 0], img[:, -1]])
    q = np.round(border * 255.0).astype(np.int64)
    keys, counts = np.unique(q[:, 0] * 65536 + q[:, 1] * 256 + q[:, 2], return_counts=True)
    top = int(keys[np.argmax(counts)])
    return np.array([top // 65536, (top // 256) % 256, top % 256], dtype=np.float64) / 255.0


def lit_share(panel: NDArray) -> float:
    """The share of a panel's non-background pixels that show light (1.0 for a panel
    that is all background: nothing to light). ``panel`` is ``(H, W, 3)`` in [0, 1] or
    ``uint8``."""
    img = np.asarray(panel)
    img = img.astype(np.float64) / 255.0 if img.dtype == np.uint8 else img.astype(np.float64)
    img = img[..., :3]
    bg = _background(img)
    fore = np.abs(img - bg).max(axis=-1) > BACKGROUND_TOLERANCE
    if not fore.any():
        return 1.0
    lit = fore & (img.max(axis=-1) >= LIT_LEVEL)
    return float(lit.sum() / fore.sum())


def panels(path: str | os.PathLike[str]) -> list[NDArray]:
    """The rendered panels of a PNG figure (the whole image when it names none)."""
    from PIL import Image

    with Image.open(Path(os.fspath(path))) as im:
        text = dict(getattr(im, "text", {}) or {})
        img = np.asarray(im.convert("RGB"), dtype=np.float64) / 255.0
    boxes = json.loads(text[PANELS_KEY]) if PANELS_KEY in text else [[0, 0, *img.shape[1::-1]]]
    return [img[y : y + h, x : x + w] for x, y, w, h in boxes]


def light_problems(path: str | os.PathLike[str]) -> list[str]:
    """One line per panel of the figure at ``path`` that shows no light (empty: all do).

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> from PIL import Image
    >>> from vislight.apps.teach.lightcheck import light_problems
    >>> p = os.path.join(tempfile.mkdtemp(), "black.png")
    >>> img = np.zeros((40, 60, 3), np.uint8); img[:5] = 25
    >>> Image.fromarray(img).save(p)
    >>> light_problems(p)[0].split(":")[1].strip()
    'panel 0 shows no light'
    """
    out = []
    for i, panel in enumerate(panels(path)):
        share = lit_share(panel)
        if share < MIN_LIT_SHARE:
            out.append(
                f"{Path(os.fspath(path)).name}: panel {i} shows no light: {share:.0%} of its "
                f"non-background pixels reach {LIT_LEVEL:g} (at least {MIN_LIT_SHARE:.0%} "
                "must; is a light enclosed by a shadow caster?)"
            )
    return out
