"""Does a rendered figure show its light? The check behind the gallery and its tests.

A figure whose lights are all put out (a marker that encloses the light and casts
shadows, a light behind every surface) still renders, with no error: its lit surfaces
come out as the ambient term alone, black when that is 0. This module measures it.

A *panel* is one rendered image of a figure (``teach.panel_figure`` writes where each
lies into the PNG, :data:`PANELS_KEY`; a PNG without them is one panel). A pixel *shows
light* when one of its channels reaches :data:`LIT_LEVEL` (of 1), above the ambient
term of the gallery's scenes and the near-black of their shadows. A figure shows its
light when its best panel has at least :data:`MIN_LIT_SHARE` of its pixels lit.

Why the best panel, and all its pixels: a panel's background may be as black as a floor
in shadow (the spotlight figure's is), so "not background" cannot tell them apart, and a
panel may rightly be lit in a small part (a spot of 15 degrees lights 4% of its panel);
the unlit markers, rings and arrows of a figure whose light is put out cover less.
Measured on the 14 gallery figures at 160x120 a panel, MSAA off
(``tests/test_casts_shadows.py`` renders two of them): the two whose bulbs put the light
out had best panels of 0.0 (attenuation) and 0.026 (spotlight); the least best panel of
the 14 fixed figures is 0.23 (specular_models), the spotlight's 0.33. At the gallery's
own sizes: 0.001 and 0.022 against at least 0.30. A figure with one
dark panel among lit ones passes: the check is for a figure that shows no light.

Examples
--------
>>> import numpy as np
>>> from vislight.apps.teach.lightcheck import lit_share
>>> dark = np.zeros((40, 60, 3)); dark[:5] = 0.08  # a background band, the rest black
>>> lit = dark.copy(); lit[10:, :] = 0.6  # the floor lit
>>> round(lit_share(dark), 2), round(lit_share(lit), 2)
(0.0, 0.75)
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

__all__ = [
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
#: A pixel shows light when one of its channels reaches this (of 1).
LIT_LEVEL = 0.12
#: A figure shows its light when its best panel has this share of its pixels lit.
MIN_LIT_SHARE = 0.1


def lit_share(panel: NDArray) -> float:
    """The share of a panel's pixels that show light (a channel at :data:`LIT_LEVEL` or
    more). ``panel`` is ``(H, W, 3)`` in [0, 1], or ``uint8``."""
    img = np.asarray(panel)
    img = img.astype(np.float64) / 255.0 if img.dtype == np.uint8 else img.astype(np.float64)
    if img.size == 0:
        raise ValueError(f"panel must hold pixels, got shape {img.shape}")
    return float((img[..., :3].max(axis=-1) >= LIT_LEVEL).mean())


def panels(path: str | os.PathLike[str]) -> list[NDArray]:
    """The rendered panels of a PNG figure (the whole image when it names none)."""
    from PIL import Image

    with Image.open(Path(os.fspath(path))) as im:
        text = dict(getattr(im, "text", {}) or {})
        img = np.asarray(im.convert("RGB"), dtype=np.float64) / 255.0
    boxes = json.loads(text[PANELS_KEY]) if PANELS_KEY in text else [[0, 0, *img.shape[1::-1]]]
    return [img[y : y + h, x : x + w] for x, y, w, h in boxes]


def light_problems(path: str | os.PathLike[str]) -> list[str]:
    """A line naming the figure at ``path`` when it shows no light (empty: it does).

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> from PIL import Image
    >>> from vislight.apps.teach.lightcheck import light_problems
    >>> p = os.path.join(tempfile.mkdtemp(), "black.png")
    >>> img = np.zeros((40, 60, 3), np.uint8); img[:2] = 250  # a bright rim, the rest dark
    >>> Image.fromarray(img).save(p)
    >>> light_problems(p)[0].split(":")[1].strip()
    'shows no light'
    """
    shares = [lit_share(p) for p in panels(path)]
    best = max(shares)
    if best >= MIN_LIT_SHARE:
        return []
    return [
        f"{Path(os.fspath(path)).name}: shows no light: its best panel (of {len(shares)}) has "
        f"{best:.1%} of its pixels at {LIT_LEVEL:g} or more, at least {MIN_LIT_SHARE:.0%} "
        "must (is a light enclosed by a shadow caster? vl.set_material(actor, "
        "casts_shadows=False) for a marker)"
    ]
