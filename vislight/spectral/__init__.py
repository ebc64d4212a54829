"""Light as a spectrum: spectra, their exact products, and the N-band spectral mode.

- :mod:`~vislight.core.spectra`: colour temperatures, CIE illuminants, reflectances
  (:class:`SpectralColor`, :func:`blackbody`, :func:`illuminant`, :func:`reflectance`);
- :mod:`~vislight.spectral.products`: exact (light, material) products and the lights
  that carry them (:func:`spectral_products`, :func:`exact_lights`,
  :func:`effective_lights`, :func:`shade_exact`);
- :mod:`~vislight.spectral.bands`: the N-band mode (:func:`spectral_bands`,
  :func:`shade_spectral`).

All three sit below the renderers; spectral ray tracing is a renderer,
:func:`vislight.renderers.raytrace.spectral.raytrace_spectral` (``vl.raytrace_spectral``).

Examples
--------
>>> import vislight as vl
>>> vl.illuminant("D65").rgb.round(6).tolist()
[1.0, 1.0, 1.0]
>>> light = vl.PointLight((0, 0, 5), color=vl.blackbody(2700))
>>> skin = vl.Material(color=vl.reflectance("ColorChecker N Ohta", "dark skin"))
>>> vl.spectral_products(light, skin).shape
(3, 3)
"""

from __future__ import annotations

from vislight.core import spectra
from vislight.core.spectra import (
    DEFAULT_CHART,
    GAMUT_POLICIES,
    SpectralColor,
    blackbody,
    illuminant,
    illuminant_names,
    luminance,
    reflectance,
    reflectance_names,
    spectrum,
    to_gamut,
)
from vislight.spectral import bands, products
from vislight.spectral.bands import Bands, shade_spectral, spectral_bands
from vislight.spectral.products import (
    effective_lights,
    exact_lights,
    shade_exact,
    spectral_products,
)

__all__ = [
    "DEFAULT_CHART",
    "GAMUT_POLICIES",
    "Bands",
    "SpectralColor",
    "bands",
    "blackbody",
    "effective_lights",
    "exact_lights",
    "illuminant",
    "illuminant_names",
    "luminance",
    "products",
    "reflectance",
    "reflectance_names",
    "shade_exact",
    "shade_spectral",
    "spectra",
    "spectral_bands",
    "spectral_products",
    "spectrum",
    "to_gamut",
]
