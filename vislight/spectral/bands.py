"""N-band spectral mode: a scene split into wavelength bands, each a grey scene.

:func:`spectral_bands` splits lights and a material into band means;
:func:`shade_spectral` shades each band with the reference and integrates the band
images against the colour-matching functions (:meth:`Bands.to_rgb`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vislight.core.lights import Light
from vislight.core.materials import Material
from vislight.core.spectra import _tables
from vislight.spectral.products import (
    _ROWS,
    _light_row_values,
    _material_row_values,
    _reject_colors,
    _with_rows,
)

__all__ = [
    "Bands",
    "background_bands",
    "shade_spectral",
    "spectral_bands",
]


# --------------------------------------------------------------------------- bands
@dataclasses.dataclass(frozen=True)
class Bands:
    """A scene split into ``N`` wavelength bands, each a grey scene of docs/model.md.

    Attributes
    ----------
    edges : ndarray, shape (N, 2)
        First and last grid wavelength (nm) of each band.
    weights : ndarray, shape (N, 3)
        ``sum over the band of cmf(l) dl``: band radiance to XYZ.
    scenes : list of (tuple of Light, Material)
        Per band: lights and material with grey rows (the band means of the
        spectra). Render each (any renderer) and combine with
        :meth:`to_rgb`.
    """

    edges: NDArray[np.float64]
    weights: NDArray[np.float64]
    scenes: list[tuple[tuple[Light, ...], Material]]

    def to_rgb(self, radiances: Sequence[ArrayLike]) -> NDArray[np.float64]:
        """Combine per-band grey radiances (``N`` arrays of shape (...) or (..., 3)).

        Returns linear RGB ``M' sum_k L_k W_k`` of shape (..., 3).
        """
        if len(radiances) != len(self.scenes):
            raise ValueError(
                f"radiances must have {len(self.scenes)} entries, got {len(radiances)}"
            )
        xyz = None
        for rad, w in zip(radiances, self.weights, strict=True):
            r = np.asarray(rad, dtype=np.float64)
            if r.ndim and r.shape[-1] == 3:
                r = r[..., 0]
            term = r[..., None] * w
            xyz = term if xyz is None else xyz + term
        return xyz @ _tables().xyz_to_rgb.T


def spectral_bands(lights: Light | Sequence[Light], material: Material, bands: int = 16) -> Bands:
    """Split lights and a material into ``bands`` equal-width bands over 360-830 nm.

    Band values are means over the band's 1 nm samples (box bands); the
    band's CMF weight is the CMFs' sum over it. ``bands=471`` is the full
    grid (exact). Equal-width bands measured better than bands of equal CMF
    weight (docs/colour.md). RGB-only rows are upsampled as in
    :func:`spectral_products` with ``upsample=True``.

    Examples
    --------
    >>> import vislight as vl
    >>> b = vl.spectral_bands([vl.PointLight(color=vl.illuminant("FL2"))], vl.Material(), 8)
    >>> b.weights.shape, len(b.scenes)
    ((8, 3), 8)
    """
    from vislight.kernel.model import check_lights

    lights = check_lights(lights)
    if not isinstance(material, Material):
        raise TypeError(f"material must be a vislight Material, got {material!r}")
    t = _tables()
    k_max = len(t.wavelengths)
    if (
        isinstance(bands, bool)
        or not isinstance(bands, int | np.integer)
        or not 1 <= bands <= k_max
    ):
        raise ValueError(f"bands must be an integer in 1..{k_max}, got {bands!r}")
    groups = np.array_split(np.arange(k_max), int(bands))
    edges = np.array([[t.wavelengths[g[0]], t.wavelengths[g[-1]]] for g in groups])
    weights = np.array([t.cmf[g].sum(axis=0) * t.dl for g in groups])

    def means(v: NDArray) -> NDArray:
        return np.array([v[g].mean() for g in groups])

    light_rows = []
    for li in lights:
        rows = []
        for row in _ROWS:
            v = _light_row_values(li, row, True)
            rows.append(np.zeros(len(groups)) if v is None else np.maximum(means(v), 0.0))
        light_rows.append(rows)
    mat_rows = [np.clip(means(_material_row_values(material, row, True)), 0.0, 1.0)
                for row in _ROWS]  # fmt: skip
    scenes = []
    for k in range(len(groups)):
        lk = tuple(
            _with_rows(li, np.array([[r[k]] * 3 for r in rows]))
            for li, rows in zip(lights, light_rows, strict=True)
        )
        mk = material.replace(ambient=(float(mat_rows[0][k]),) * 3,
                              diffuse=(float(mat_rows[1][k]),) * 3,
                              specular=(float(mat_rows[2][k]),) * 3)  # fmt: skip
        scenes.append((lk, mk))
    edges.setflags(write=False)
    weights.setflags(write=False)
    return Bands(edges, weights, scenes)


def shade_spectral(
    points: ArrayLike,
    normals: ArrayLike,
    eye: ArrayLike | None,
    lights: Light | Sequence[Light],
    material: Material,
    *,
    bands: int = 16,
    **kwargs: Any,
) -> NDArray[np.float64]:
    """The fully spectral reference: :func:`vislight.shade` once per wavelength band.

    Each band is a grey scene (:func:`spectral_bands`); the band radiances are
    integrated against the CMFs to XYZ and converted to linear RGB (unclamped,
    may be negative outside sRGB). Costs ``bands`` times :func:`vislight.shade`.
    ``bands=471`` equals :func:`shade_exact` with ``gamut=None, upsample=True``.

    Examples
    --------
    >>> import vislight as vl
    >>> m = vl.Material(color=vl.reflectance("cyan"))
    >>> vl.shade_spectral([[0, 0, 0]], [[0, 0, 1]], (0, 0, 5),
    ...                   [vl.PointLight((0, 0, 5), color=vl.illuminant("FL2"))], m, bands=8).shape
    (1, 3)
    """
    from vislight.kernel.model import shade

    _reject_colors(kwargs, "shade_spectral")
    split = spectral_bands(lights, material, bands)
    rad = [shade(points, normals, eye, lk, mk, **kwargs)[:, 0] for lk, mk in split.scenes]
    return split.to_rgb(rad)


def background_bands(rgb: NDArray, groups_split: Bands) -> NDArray:
    """Per-band grey values of an RGB background (a D65-shaped emission, upsampled)."""
    t = _tables()
    c = np.asarray(rgb, dtype=np.float64)
    rho = np.full(t.wavelengths.shape, c[0]) if c[0] == c[1] == c[2] else t.basis @ c
    emission = rho * t.d65
    lo, hi = groups_split.edges[:, 0], groups_split.edges[:, 1]
    idx = [(t.wavelengths >= a) & (t.wavelengths <= b) for a, b in zip(lo, hi, strict=True)]
    return np.array([max(float(emission[i].mean()), 0.0) for i in idx])
