"""Light as a spectrum: colour temperatures, CIE illuminants and spectral materials.

Light is an intensity function of wavelength; three RGB numbers only
approximate it. This module turns spectra into the linear-sRGB colours that
every ``color=``/``ambient=``/``diffuse=``/``specular=`` argument accepts, and
keeps each spectrum, so that the product of a light and a reflectance can be
computed exactly (integrated against the CIE 1931 2-degree colour-matching
functions) instead of componentwise (MODEL.md, "Light and material matrices":
``R * L`` is the element-wise product of matching rows).

Conventions (see ``docs/colour.md``):

- **Grid.** Every spectrum is aligned to the CMFs' grid, 360-830 nm in 1 nm
  steps, with colour-science's interpolation (Sprague or cubic spline; linear
  below 6 samples). Lights are zero outside the range they are given on (a
  narrow-band source stays narrow); reflectances are extended by their end
  values (colour-science's default). Lights are clipped at 0, reflectances to
  [0, 1] after interpolation.
- **RGB.** ``rgb = M' XYZ`` with ``XYZ = sum(S(l) cmf(l)) dl`` and ``M'`` the
  sRGB XYZ-to-RGB matrix white-balanced (by ~1e-4) so that the D65 spectrum
  maps to exactly (1, 1, 1) at unit luminance.
- **Lights** are scaled to luminance ``Y = intensity`` (``Y = 1`` by default):
  ``illuminant("D65").rgb == (1, 1, 1)``.
- **Reflectances** are seen under D65: ``rgb = M' XYZ(rho * D65)``, so that
  ``rho = 1`` is (1, 1, 1) and the componentwise RGB product is exact under
  D65 light.
- **Out of gamut** (a 1500 K blackbody has negative linear-sRGB blue; the
  ColorChecker cyan negative red): ``gamut="desaturate"`` (the default) mixes
  the colour with the grey of the same luminance just enough to bring every
  channel to >= 0 (and reflectances to <= 1). That keeps the luminance (the
  normalised quantity) and the dominant wavelength (the chromaticity moves
  along the line to the D65 white point); only purity is lost.
  ``gamut="clip"`` clips channels instead (changing luminance and hue).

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

import dataclasses
import functools
import sys
from collections.abc import Sequence
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import as_finite, as_scalar, frozen
from .lights import AmbientLight, Light
from .materials import Material

__all__ = [
    "GAMUT_POLICIES",
    "Bands",
    "SpectralColor",
    "blackbody",
    "effective_lights",
    "exact_lights",
    "illuminant",
    "illuminant_names",
    "luminance",
    "raytrace_spectral",
    "reflectance",
    "reflectance_names",
    "shade_exact",
    "shade_spectral",
    "spectral_bands",
    "spectral_products",
    "spectrum",
    "to_gamut",
]

#: Out-of-gamut policies: ``None`` keeps negative channels (reference use only).
GAMUT_POLICIES = ("desaturate", "clip", None)

#: The chart :func:`reflectance` reads when only a patch name is given.
DEFAULT_CHART = "ColorChecker N Ohta"

_KINDS = ("light", "reflectance")


# --------------------------------------------------------------------------- tables
@dataclasses.dataclass(frozen=True)
class _Tables:
    wavelengths: NDArray  # (K,) nm, 360..830 step 1
    cmf: NDArray  # (K, 3) CIE 1931 2-degree x, y, z bar
    dl: float  # grid step (nm)
    xyz_to_rgb: NDArray  # M' (3, 3)
    rgb_to_xyz: NDArray  # M'^-1
    lum: NDArray  # (3,) luminance of linear RGB: row Y of M'^-1
    d65: NDArray  # (K,) D65 scaled to Y = 1
    basis: NDArray  # (K, 3) RGB -> reflectance basis (Mallett & Yuksel 2019), exact under M'


@functools.cache
def _tables() -> _Tables:
    import colour  # deferred: importing colour-science takes ~1.7 s

    cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
    shape = cmfs.shape
    wl = np.asarray(shape.wavelengths, dtype=np.float64)
    cmf = np.asarray(cmfs.values, dtype=np.float64)
    dl = float(shape.interval)
    d65 = _align(colour.SDS_ILLUMINANTS["D65"], "light", wl, colour)
    d65 = d65 / (d65 @ cmf[:, 1] * dl)
    m = np.asarray(colour.RGB_COLOURSPACES["sRGB"].matrix_XYZ_to_RGB, dtype=np.float64)
    white = m @ (d65 @ cmf * dl)
    m_bal = m / white[:, None]  # D65 at Y = 1 -> exactly (1, 1, 1)
    inv = np.linalg.inv(m_bal)
    basis_sd = colour.recovery.MSDS_BASIS_FUNCTIONS_sRGB_MALLETT2019
    basis = np.asarray(basis_sd.copy().align(shape).values, dtype=np.float64)
    # Make the basis reproduce its RGB exactly under our convention (a ~1e-4 fix).
    a = m_bal @ ((basis * d65[:, None]).T @ cmf * dl).T  # column j: rgb of basis j
    basis = basis @ np.linalg.inv(a)
    for arr in (wl, cmf, m_bal, inv, d65, basis):
        arr.setflags(write=False)
    return _Tables(wl, cmf, dl, m_bal, inv, frozen(inv[1]), d65, basis)


def _colour():
    import colour

    return colour


def _align(sd: Any, kind: str, wl: NDArray, colour: Any) -> NDArray:
    """Values of ``sd`` on the grid ``wl`` (module conventions)."""
    shape = colour.SpectralShape(wl[0], wl[-1], wl[1] - wl[0])
    kwargs: dict[str, Any] = {}
    if kind == "light":
        kwargs["extrapolator_kwargs"] = {"method": "Constant", "left": 0.0, "right": 0.0}
    if len(sd.wavelengths) < 6:
        kwargs["interpolator"] = colour.LinearInterpolator
    try:
        out = sd.copy().align(shape, **kwargs)
    except (ValueError, TypeError):  # a spline that cannot be built: fall back to linear
        out = sd.copy().align(shape, interpolator=colour.LinearInterpolator, **kwargs)
    vals = np.asarray(out.values, dtype=np.float64)
    return np.clip(vals, 0.0, None if kind == "light" else 1.0)


@functools.cache
def _dataset_values(dataset: str, key: str) -> NDArray:
    """Aligned values of a shipped illuminant or colour-checker patch (cached, read-only)."""
    colour = _colour()
    if dataset == "illuminant":
        sd, kind = colour.SDS_ILLUMINANTS[key], "light"
    else:
        sd, kind = colour.SDS_COLOURCHECKERS[dataset][key], "reflectance"
    return frozen(_align(sd, kind, _tables().wavelengths, colour))


def _xyz(values: NDArray) -> NDArray:
    t = _tables()
    return values @ t.cmf * t.dl


def luminance(rgb: ArrayLike) -> NDArray[np.float64]:
    """Luminance ``Y`` of linear-sRGB colours (about 0.2126 R + 0.7152 G + 0.0722 B).

    Examples
    --------
    >>> from vislight.spectral import luminance
    >>> round(float(luminance([1.0, 1.0, 1.0])), 12)
    1.0
    """
    return np.asarray(rgb, dtype=np.float64) @ _tables().lum


# --------------------------------------------------------------------------- gamut
def _check_gamut(gamut: Any) -> str | None:
    if gamut not in GAMUT_POLICIES:
        raise ValueError(f"gamut must be one of {GAMUT_POLICIES}, got {gamut!r}")
    return gamut


def to_gamut(
    rgb: ArrayLike, gamut: str | None = "desaturate", *, upper: float | None = None
) -> NDArray[np.float64]:
    """Bring linear-sRGB colours into ``[0, upper]`` (``upper=None``: no upper bound).

    ``"desaturate"`` replaces ``c`` by ``Y + t (c - Y)`` with the largest
    ``t`` in [0, 1] that puts every channel in range, ``Y`` the luminance of
    ``c``: luminance and dominant wavelength stay, purity drops. A colour with
    ``Y <= 0`` becomes black; with ``upper`` and ``Y > upper``, grey ``upper``.
    ``"clip"`` clips each channel; ``None`` returns the colours unchanged.

    Examples
    --------
    >>> from vislight.spectral import to_gamut, luminance
    >>> c = to_gamut([1.0, 0.5, -0.1])
    >>> float(c.min()), bool(abs(luminance(c) - luminance([1.0, 0.5, -0.1])) < 1e-12)
    (0.0, True)
    """
    gamut = _check_gamut(gamut)
    c = as_finite(rgb, "rgb")
    if c.shape[-1:] != (3,):
        raise ValueError(f"rgb must end in 3 channels, got shape {c.shape}")
    if gamut is None:
        return c.copy()
    if gamut == "clip":
        return np.clip(c, 0.0, upper)
    y = luminance(c)[..., None]
    lo = c.min(axis=-1, keepdims=True)
    t = np.ones_like(y)
    with np.errstate(divide="ignore", invalid="ignore"):
        neg = (lo < 0) & (y > 0)
        t = np.where(neg, y / np.where(neg, y - lo, 1.0), t)
        if upper is not None:
            hi = c.max(axis=-1, keepdims=True)
            over = (y + t * (hi - y) > upper) & (y < upper)
            t = np.where(over, np.minimum(t, (upper - y) / np.where(over, hi - y, 1.0)), t)
    out = y + t * (c - y)
    out = np.where(y <= 0, 0.0, out)
    if upper is not None:
        out = np.where(y >= upper, upper, out)
    return np.clip(out, 0.0, upper)  # removes rounding residue (~1e-17) only


# --------------------------------------------------------------------------- colour type
class SpectralColor:
    """A linear-sRGB colour that remembers the spectrum it came from.

    Accepted wherever vislight takes a colour (it has ``.rgb``); ``tuple(c)``
    gives the three floats for PyVista (``add_mesh(color=tuple(c))``); lights and
    materials keep it in their ``spectra`` mapping so that
    :func:`spectral_products` can integrate light times reflectance.

    Attributes
    ----------
    rgb : ndarray, shape (3,)
        Linear sRGB after the gamut policy (read-only).
    rgb_exact : ndarray, shape (3,)
        Linear sRGB before it (may be negative).
    values : ndarray, shape (471,)
        The spectrum on the 360-830 nm, 1 nm grid: a light's scaled to its
        luminance, a reflectance's as given.
    kind : {"light", "reflectance"}
    name : str
    gamut : str or None
        The policy that made ``rgb``.

    Examples
    --------
    >>> import vislight as vl
    >>> c = vl.blackbody(2700)
    >>> c.kind, round(float(c.luminance), 6)
    ('light', 1.0)
    """

    __slots__ = ("_gamut", "_kind", "_name", "_rgb", "_rgb_exact", "_values")

    #: Marks spectral colours for lights and materials (no import of this module there).
    is_spectral = True

    def __init__(
        self, values: ArrayLike, kind: str, name: str, *, gamut: str | None = "desaturate"
    ) -> None:
        if kind not in _KINDS:
            raise ValueError(f"SpectralColor.kind must be one of {_KINDS}, got {kind!r}")
        t = _tables()
        v = as_finite(values, "SpectralColor.values", shape=(len(t.wavelengths),))
        if np.any(v < 0):
            raise ValueError("SpectralColor.values must be >= 0")
        if kind == "reflectance" and np.any(v > 1):
            raise ValueError("SpectralColor.values of a reflectance must be <= 1")
        gamut = _check_gamut(gamut)
        if gamut is None:
            raise ValueError("SpectralColor.gamut must be 'desaturate' or 'clip' (rgb >= 0)")
        light_values = v if kind == "light" else v * t.d65
        exact = t.xyz_to_rgb @ _xyz(light_values)
        rgb = to_gamut(exact, gamut, upper=1.0 if kind == "reflectance" else None)
        set_ = object.__setattr__
        set_(self, "_values", frozen(v))
        set_(self, "_kind", kind)
        set_(self, "_name", str(name))
        set_(self, "_gamut", gamut)
        set_(self, "_rgb_exact", frozen(exact))
        set_(self, "_rgb", frozen(rgb))

    def __setattr__(self, key: str, value: Any) -> None:
        raise AttributeError(f"SpectralColor is immutable (cannot set {key!r})")

    rgb = property(lambda self: self._rgb, doc="Linear sRGB, gamut policy applied.")
    rgb_exact = property(lambda self: self._rgb_exact, doc="Linear sRGB before the policy.")
    values = property(lambda self: self._values, doc="Spectrum on the 1 nm grid.")
    kind = property(lambda self: self._kind, doc='"light" or "reflectance".')
    name = property(lambda self: self._name, doc="A label.")
    gamut = property(lambda self: self._gamut, doc="The gamut policy used for rgb.")

    @property
    def wavelengths(self) -> NDArray[np.float64]:
        """The grid, 360-830 nm in 1 nm steps."""
        return _tables().wavelengths

    @property
    def spectrum(self):
        """The spectrum as a ``colour.SpectralDistribution`` (a fresh copy)."""
        colour = _colour()
        return colour.SpectralDistribution(
            np.array(self._values), np.array(self.wavelengths), name=self._name
        )

    @property
    def emission(self) -> NDArray[np.float64]:
        """The spectrum as light: a light's values, a reflectance's times unit D65."""
        return self._values if self._kind == "light" else self._values * _tables().d65

    @property
    def xyz(self) -> NDArray[np.float64]:
        """CIE XYZ of :attr:`emission` (``Y`` = luminance; D65 white has ``Y = 1``)."""
        return _xyz(self.emission)

    @property
    def luminance(self) -> float:
        """``Y`` of :attr:`xyz`."""
        return float(self.xyz[1])

    @property
    def in_gamut(self) -> bool:
        """True when the gamut policy changed nothing (to 1e-12)."""
        return bool(np.allclose(self._rgb, self._rgb_exact, rtol=0, atol=1e-12))

    def scaled(self, k: float) -> SpectralColor:
        """The same colour with its spectrum (and rgb) multiplied by ``k >= 0``.

        Examples
        --------
        >>> import vislight as vl
        >>> round(vl.blackbody(3000).scaled(2).luminance, 6)
        2.0
        """
        k = as_scalar(k, "SpectralColor.scaled k", minimum=0.0)
        if self._kind == "reflectance" and k > 1:
            raise ValueError(f"a reflectance can only be scaled by k <= 1, got {k!r}")
        # Exactly k * rgb, as Material(color=c, diffuse=k) computes its row.
        return _make(self._values * k, self._kind, f"{k:g} x {self._name}", self._gamut,
                     self._rgb * k, self._rgb_exact * k)  # fmt: skip

    def __reduce__(self):
        state = (self._values, self._kind, self._name, self._gamut, self._rgb, self._rgb_exact)
        return (_make, tuple(np.array(x) if isinstance(x, np.ndarray) else x for x in state))

    def __copy__(self) -> SpectralColor:
        return self  # immutable

    def __deepcopy__(self, memo: dict) -> SpectralColor:
        return self

    def __len__(self) -> int:
        return 3

    def __iter__(self):
        return iter(float(x) for x in self._rgb)

    def __getitem__(self, index: Any) -> Any:
        return self._rgb[index]

    def __array__(self, dtype: Any = None, copy: Any = None) -> NDArray:
        return np.array(self._rgb, dtype=dtype)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SpectralColor):
            return NotImplemented
        return (self._kind, self._gamut) == (other._kind, other._gamut) and bool(
            np.array_equal(self._values, other._values)
        )

    def __hash__(self) -> int:
        return hash((self._kind, self._gamut, self._values.tobytes()))

    def __repr__(self) -> str:
        rgb = tuple(round(float(x), 4) for x in self._rgb)
        return f"SpectralColor({self._name!r}, {self._kind}, rgb={rgb})"


def _make(
    values: NDArray, kind: str, name: str, gamut: str, rgb: NDArray, rgb_exact: NDArray
) -> SpectralColor:
    """A :class:`SpectralColor` from known parts (scaling, unpickling): no recomputation."""
    out = object.__new__(SpectralColor)
    for key, value in (("_values", frozen(values)), ("_kind", kind), ("_name", name),
                       ("_gamut", gamut), ("_rgb", frozen(rgb)),
                       ("_rgb_exact", frozen(rgb_exact))):  # fmt: skip
        object.__setattr__(out, key, value)
    return out


# --------------------------------------------------------------------------- inputs
def _as_spectrum(sd: Any, field: str, kind: str) -> tuple[NDArray, str]:
    """Validate ``sd`` (colour-science distribution or (wavelengths, values))."""
    colour_mod = sys.modules.get("colour")
    name = None
    if colour_mod is not None and isinstance(sd, colour_mod.SpectralDistribution):
        wl, vals, name = np.asarray(sd.wavelengths), np.asarray(sd.values), sd.name
    elif isinstance(sd, Sequence) and not isinstance(sd, str | bytes) and len(sd) == 2:
        wl, vals = sd
    else:
        raise TypeError(
            f"{field} must be a colour.SpectralDistribution or (wavelengths, values), "
            f"got {type(sd).__name__}"
        )
    wl = as_finite(wl, f"{field} wavelengths")
    vals = as_finite(vals, f"{field} values")
    if wl.ndim != 1 or vals.shape != wl.shape:
        raise ValueError(
            f"{field}: wavelengths and values must be 1-D of the same length, "
            f"got shapes {wl.shape} and {vals.shape}"
        )
    if wl.size < 2 or wl[-1] <= wl[0]:
        raise ValueError(f"{field}: the wavelength range is empty ({wl.size} sample(s): {wl})")
    if np.any(wl <= 0):
        raise ValueError(f"{field}: wavelengths must be > 0 nm, got {wl.min()!r}")
    if np.any(np.diff(wl) <= 0):
        raise ValueError(f"{field}: wavelengths must be strictly increasing")
    if wl[-1] < 360 or wl[0] > 830:
        raise ValueError(
            f"{field}: wavelengths {wl[0]:g}-{wl[-1]:g} nm miss the visible range 360-830 nm"
        )
    if np.any(vals < 0):
        raise ValueError(f"{field}: values must be >= 0, got {vals.min()!r}")
    if kind == "reflectance" and np.any(vals > 1):
        raise ValueError(f"{field}: a reflectance must be in [0, 1], got {vals.max()!r}")
    colour = _colour()
    sdist = colour.SpectralDistribution(vals, wl)
    return _align(sdist, kind, _tables().wavelengths, colour), str(name or "spectrum")


def _light(values: NDArray, name: str, intensity: Any, gamut: Any, field: str) -> SpectralColor:
    k = as_scalar(intensity, f"{field}.intensity", minimum=0.0)
    y = float(_xyz(values)[1])
    if not (np.isfinite(y) and y > 0):
        raise ValueError(f"{field}: {name!r} has no visible emission (luminance {y!r})")
    return SpectralColor(values * (k / y), "light", name, gamut=gamut)


def spectrum(
    sd: Any,
    *,
    intensity: float = 1.0,
    kind: str = "light",
    name: str | None = None,
    gamut: str = "desaturate",
) -> SpectralColor:
    """A colour from any spectral distribution.

    Parameters
    ----------
    sd : colour.SpectralDistribution or (wavelengths, values)
        Wavelengths in nm, strictly increasing, positive, overlapping 360-830 nm;
        values finite and >= 0 (in [0, 1] for a reflectance).
    intensity : float
        A light's luminance ``Y``; must stay 1 for a reflectance (use ``scaled``).
    kind : {"light", "reflectance"}
    name : str, optional
    gamut : {"desaturate", "clip"}
        Out-of-gamut policy for ``rgb``.

    Examples
    --------
    >>> import vislight as vl
    >>> green = vl.spectrum(([500, 520, 540, 560, 580, 600], [0, 1, 2, 2, 1, 0]))
    >>> round(green.luminance, 6), bool(green.rgb[1] > green.rgb[0])
    (1.0, True)
    """
    if kind not in _KINDS:
        raise ValueError(f"spectrum kind must be one of {_KINDS}, got {kind!r}")
    values, default = _as_spectrum(sd, "spectrum", kind)
    label = default if name is None else str(name)
    if kind == "reflectance":
        if as_scalar(intensity, "spectrum.intensity") != 1.0:
            raise ValueError("spectrum.intensity applies to lights; scale a reflectance with "
                             "SpectralColor.scaled(k)")  # fmt: skip
        return SpectralColor(values, "reflectance", label, gamut=gamut)
    return _light(values, label, intensity, gamut, "spectrum")


def blackbody(
    kelvin: float, *, intensity: float = 1.0, gamut: str = "desaturate"
) -> SpectralColor:
    """The colour of a Planckian radiator at ``kelvin``, at luminance ``intensity``.

    Planck's law through ``colour.sd_blackbody``, normalised to ``Y = intensity``.
    Below about 1900 K the linear-sRGB blue is negative: see ``gamut``.

    Examples
    --------
    >>> import vislight as vl
    >>> c = vl.blackbody(1500)
    >>> c.in_gamut, float(c.rgb.min())
    (False, 0.0)
    """
    t_k = as_scalar(kelvin, "blackbody.kelvin", minimum=0.0, exclusive_minimum=True)
    colour = _colour()
    t = _tables()
    shape = colour.SpectralShape(t.wavelengths[0], t.wavelengths[-1], t.dl)
    with np.errstate(over="ignore", under="ignore", divide="ignore", invalid="ignore"):
        values = np.asarray(colour.sd_blackbody(t_k, shape).values, dtype=np.float64)
    values = np.where(np.isfinite(values), values, 0.0)
    peak = values.max()
    if peak > 0:
        values = values / peak  # keep the numbers O(1) before normalising
    return _light(values, f"blackbody {t_k:g} K", intensity, gamut, "blackbody")


@functools.cache
def illuminant_names() -> tuple[str, ...]:
    """Names :func:`illuminant` accepts: colour-science's ``SDS_ILLUMINANTS``."""
    return tuple(sorted(_colour().SDS_ILLUMINANTS.keys()))


def _lookup(name: Any, names: Sequence[str], field: str, what: str) -> str:
    if not isinstance(name, str):
        raise TypeError(f"{field} must be a string, got {name!r}")
    if name in names:
        return name
    folded = {n.lower(): n for n in names}
    if name.lower() in folded:
        return folded[name.lower()]
    raise ValueError(f"{field}: unknown {what} {name!r}; valid: {', '.join(names)}")


def illuminant(name: str, *, intensity: float = 1.0, gamut: str = "desaturate") -> SpectralColor:
    """A CIE illuminant colour-science ships (``"A"``, ``"D50"``, ``"D65"``, ``"FL2"``, ...).

    The LED series is ``"LED-B1"`` ... ``"LED-B5"``, ``"LED-BH1"``,
    ``"LED-RGB1"``, ``"LED-V1"``, ``"LED-V2"``; see :func:`illuminant_names`.
    Matching ignores case. Scaled to luminance ``Y = intensity``.

    Examples
    --------
    >>> import vislight as vl
    >>> vl.illuminant("A").rgb.round(3).tolist()
    [1.845, 0.826, 0.233]
    """
    key = _lookup(name, illuminant_names(), "illuminant", "illuminant")
    values = _dataset_values("illuminant", key)
    return _light(values, key, intensity, gamut, "illuminant")


def reflectance_names(chart: str = DEFAULT_CHART) -> tuple[str, ...]:
    """Patch names of one of colour-science's ``SDS_COLOURCHECKERS`` charts."""
    colour = _colour()
    key = _lookup(chart, tuple(colour.SDS_COLOURCHECKERS.keys()), "reflectance chart", "chart")
    return tuple(colour.SDS_COLOURCHECKERS[key].keys())


def reflectance(
    source: Any, patch: str | None = None, *, name: str | None = None, gamut: str = "desaturate"
) -> SpectralColor:
    """A spectral reflectance: a colour-checker patch, or any spectrum in [0, 1].

    Parameters
    ----------
    source : str or colour.SpectralDistribution or (wavelengths, values)
        A chart of ``colour.SDS_COLOURCHECKERS`` (then ``patch`` names the
        patch), or a patch name of the default chart ``"ColorChecker N Ohta"``,
        or a spectrum.
    patch : str, optional

    Its ``rgb`` is the colour under D65 (white = (1, 1, 1)).

    Examples
    --------
    >>> import vislight as vl
    >>> vl.reflectance("ColorChecker N Ohta", "red").rgb.round(3).tolist()
    [0.446, 0.028, 0.042]
    """
    if not isinstance(source, str):
        if patch is not None:
            raise TypeError("reflectance: patch applies only to a chart name")
        return spectrum(source, kind="reflectance", name=name, gamut=gamut)
    colour = _colour()
    charts = tuple(colour.SDS_COLOURCHECKERS.keys())
    if patch is None:
        chart = DEFAULT_CHART
        patch = source
    else:
        chart = _lookup(source, charts, "reflectance chart", "chart")
    key = _lookup(patch, tuple(colour.SDS_COLOURCHECKERS[chart].keys()), "reflectance patch",
                  f"patch of {chart!r}")  # fmt: skip
    values = _dataset_values(chart, key)
    return SpectralColor(values, "reflectance", name or f"{chart}: {key}", gamut=gamut)


# --------------------------------------------------------------------------- products
_ROWS = ("ambient", "diffuse", "specular")


def _spectra(obj: Any) -> Any:
    return getattr(obj, "spectra", None) or MappingProxyType({})


def _light_row_values(light: Light, row: str, upsample: bool) -> NDArray | None:
    """Emission spectrum of one light row, intensity applied; None if only RGB is known."""
    sc = _spectra(light).get(row)
    if sc is not None:
        return sc.emission * light.intensity
    rgb = getattr(light, row)
    if not upsample and not (rgb[0] == rgb[1] == rgb[2]):
        return None
    t = _tables()
    rho = np.full(t.wavelengths.shape, rgb[0]) if rgb[0] == rgb[1] == rgb[2] else t.basis @ rgb
    return rho * t.d65 * light.intensity  # an RGB light is D65 shaped by its colour


def _material_row_values(material: Material, row: str, upsample: bool) -> NDArray | None:
    sc = _spectra(material).get(row)
    if sc is not None:
        if sc.kind != "reflectance":
            raise ValueError(
                f"Material.{row}: {sc.name!r} is a light spectrum, not a reflectance; "
                "use vislight.reflectance(...)"
            )
        return sc.values
    rgb = getattr(material, row)
    if rgb[0] == rgb[1] == rgb[2]:
        return np.full(_tables().wavelengths.shape, rgb[0])  # grey: a flat reflectance
    return _tables().basis @ rgb if upsample else None


def spectral_products(
    light: Light, material: Material, *, gamut: str | None = None, upsample: bool = False
) -> NDArray[np.float64]:
    """The 3x3 products that replace MODEL.md's componentwise ``R * L``.

    Row ``j`` (ambient, diffuse, specular) is ``M' XYZ(S_j(l) rho_j(l))``:
    light times reflectance integrated against the CIE 1931 2-degree CMFs,
    intensity included. A row known only as RGB counts as a flat reflectance
    (grey material row) or D65-shaped light (grey light row), exactly what the
    componentwise product assumes; a coloured RGB-only row is upsampled with
    the Mallett-Yuksel (2019) sRGB basis when the other side has a spectrum or
    ``upsample=True``, else the product stays componentwise.

    Parameters
    ----------
    light : Light
    material : Material
    gamut : {None, "desaturate", "clip"}
        Applied to each row; ``None`` keeps the exact values.
    upsample : bool
        Also upsample rows where neither side has a spectrum (as
        :func:`shade_spectral` does).

    Examples
    --------
    >>> import vislight as vl
    >>> m = vl.Material(color=vl.reflectance("red"), specular=0.0)
    >>> p = vl.spectral_products(vl.PointLight(color=vl.illuminant("D65")), m)
    >>> bool(abs(p[1] - m.diffuse).max() < 1e-12)  # exact under D65
    True
    """
    if not isinstance(light, Light):
        raise TypeError(f"light must be a vislight Light, got {light!r}")
    if not isinstance(material, Material):
        raise TypeError(f"material must be a vislight Material, got {material!r}")
    gamut = _check_gamut(gamut)
    t = _tables()
    out = np.zeros((3, 3))
    for j, row in enumerate(_ROWS):
        lrow, mrow = getattr(light, row), getattr(material, row)
        if not (np.any(lrow > 0) and np.any(mrow > 0)) or light.intensity == 0:
            continue
        has_spec = _spectra(light).get(row) is not None or _spectra(material).get(row) is not None
        up = upsample or has_spec
        s = _light_row_values(light, row, up)
        r = _material_row_values(material, row, up)
        if s is None or r is None:
            out[j] = mrow * lrow * light.intensity  # no spectral information: RGB model
        else:
            out[j] = t.xyz_to_rgb @ _xyz(s * r)
    out = to_gamut(out, gamut)
    out.setflags(write=False)
    return out


def _white_material(material: Material) -> Material:
    return Material(
        ambient=1.0, diffuse=1.0, specular=1.0, shininess=material.shininess,
        opacity=material.opacity, reflectivity=material.reflectivity,
        transmission=material.transmission, ior=material.ior, name=material.name,
    )  # fmt: skip


def _with_rows(light: Light, rows: NDArray) -> Light:
    a, d, s = (tuple(float(x) for x in r) for r in rows)
    if isinstance(light, AmbientLight):
        return light.replace(color=a, intensity=1.0)
    return light.replace(ambient=a, diffuse=d, specular=s, intensity=1.0)


def exact_lights(
    lights: Light | Sequence[Light],
    material: Material,
    *,
    gamut: str = "desaturate",
    upsample: bool = False,
) -> tuple[tuple[Light, ...], Material]:
    """Lights and a material whose componentwise products are the spectral products.

    Each light keeps its geometry and gets the rows of
    :func:`spectral_products` (intensity 1); the material is white (rows of
    ones) with the original shininess and global terms. Any renderer that
    implements MODEL.md then computes the spectrally exact direct light, at
    RGB cost: ``shade(p, n, eye, *exact_lights(lights, m))``. Light rows must
    be >= 0, so ``gamut`` is ``"desaturate"`` or ``"clip"``.

    Examples
    --------
    >>> import vislight as vl
    >>> lights, white = vl.exact_lights([vl.PointLight(color=vl.blackbody(2700))],
    ...                                 vl.Material(color=vl.reflectance("orange")))
    >>> white.diffuse.tolist()
    [1.0, 1.0, 1.0]
    """
    from .model import check_lights

    if _check_gamut(gamut) is None:
        raise ValueError("exact_lights needs gamut='desaturate' or 'clip': light rows are >= 0")
    lights = check_lights(lights)
    out = tuple(
        _with_rows(li, spectral_products(li, material, gamut=gamut, upsample=upsample))
        for li in lights
    )
    return out, _white_material(material)


def _has_spectra(obj: Any) -> bool:
    return any(v is not None for v in _spectra(obj).values())


def effective_lights(
    lights: Light | Sequence[Light],
    material: Material | None,
    *,
    scalar_colors: bool = False,
) -> tuple[tuple[Light, ...], Material | None, bool]:
    """The light rows and material a renderer feeds one surface with ``material``.

    Where a light row or the material carries a spectrum (``.spectra``) and
    the surface is not coloured by scalars, these are :func:`exact_lights`
    (same geometry, rows = the spectral products ``P_i,row`` that replace
    MODEL.md's componentwise ``R_row * L_i,row``, desaturated into gamut) and
    a white material (rows of ones, same shininess and global terms): the
    componentwise products any MODEL.md renderer computes are then the
    spectral ones, at no cost per pixel. Otherwise (no spectrum, no material,
    or scalar-mapped colours, which are RGB without a spectrum) the lights
    and the material are returned unchanged. The shader backend
    (:func:`vislight.renderers.glsl.effective`) and the ray tracer both use it.

    Returns
    -------
    lights : tuple of Light
    material : Material or None
    is_spectral : bool
        Whether the rows are the spectral products.

    Examples
    --------
    >>> import vislight as vl
    >>> from vislight.spectral import effective_lights
    >>> lights = [vl.PointLight((0, 0, 5), color=vl.illuminant("A"))]
    >>> m = vl.Material(color=vl.reflectance("dark skin"))
    >>> lit, white, spectral = effective_lights(lights, m)
    >>> spectral, white.diffuse.tolist()
    (True, [1.0, 1.0, 1.0])
    >>> effective_lights(lights, m, scalar_colors=True)[2]
    False
    """
    from .model import check_lights

    if material is not None and not isinstance(material, Material):
        raise TypeError(f"material must be a vislight Material, got {material!r}")
    lights = check_lights(lights)
    spectral = (
        material is not None
        and not scalar_colors
        and (_has_spectra(material) or any(_has_spectra(light) for light in lights))
    )
    if spectral:
        lights, material = exact_lights(lights, material)
    return lights, material, bool(spectral)


def _reject_colors(kwargs: dict[str, Any], who: str) -> None:
    if kwargs.get("colors") is not None:
        raise TypeError(
            f"{who}: colors= (scalar-mapped RGB) has no spectrum; give the material a "
            "spectral colour instead, or use vislight.shade"
        )


def _unit_light(light: Light, specular: bool) -> Light:
    one = (1.0, 1.0, 1.0)
    if isinstance(light, AmbientLight):
        return light.replace(color=one, intensity=1.0)
    return light.replace(ambient=one, diffuse=one, specular=one if specular else (0.0,) * 3,
                         intensity=1.0)  # fmt: skip


def shade_exact(
    points: ArrayLike,
    normals: ArrayLike,
    eye: ArrayLike | None,
    lights: Light | Sequence[Light],
    material: Material,
    *,
    gamut: str | None = None,
    upsample: bool = False,
    **kwargs: Any,
) -> NDArray[np.float64]:
    """MODEL.md's local model with spectrally exact products, at RGB cost.

    ``I = sum_i sum_rows w_i,row(p) P_i,row`` where ``w`` are the geometric
    factors of MODEL.md (1 for ambient, ``f_att f_spot V max(n.l, 0)`` for
    diffuse, ``f_att f_spot V S`` for specular), from one
    :func:`vislight.shade_terms` call on white lights and material, and ``P``
    the rows of :func:`spectral_products`. Equals :func:`shade_spectral` on
    the full 1 nm grid. ``kwargs`` are :func:`vislight.shade`'s (not ``colors``).

    Parameters
    ----------
    gamut : {None, "desaturate", "clip"}
        Applied to the products; ``None`` (exact, may be negative where a
        product is outside sRGB) or ``"desaturate"`` (what the renderers get
        from :func:`exact_lights`).

    Examples
    --------
    >>> import vislight as vl
    >>> m = vl.Material(color=vl.reflectance("foliage"))
    >>> vl.shade_exact([[0, 0, 0]], [[0, 0, 1]], (0, 0, 5),
    ...                [vl.PointLight((0, 0, 5), color=vl.illuminant("A"))], m).shape
    (1, 3)
    """
    from .model import check_lights, shade_terms

    _reject_colors(kwargs, "shade_exact")
    lights = check_lights(lights)
    if not isinstance(material, Material):
        raise TypeError(f"material must be a vislight Material, got {material!r}")
    products = [spectral_products(li, material, gamut=gamut, upsample=upsample) for li in lights]
    units = [
        _unit_light(li, bool(np.any(p[2] != 0))) for li, p in zip(lights, products, strict=True)
    ]
    terms = shade_terms(points, normals, eye, units, _white_material(material), **kwargs)
    out = np.zeros_like(terms.global_ambient)
    it = iter(range(len(terms.lights)))
    for li, p in zip(lights, products, strict=True):
        if isinstance(li, AmbientLight):
            out += p[0]  # global ambient R_a * I_a: weight 1 everywhere
            continue
        k = next(it)
        for j, term in enumerate((terms.ambient[k], terms.diffuse[k], terms.specular[k])):
            if np.any(p[j] != 0):
                out += term[:, :1] * p[j]
    return out


# --------------------------------------------------------------------------- bands
@dataclasses.dataclass(frozen=True)
class Bands:
    """A scene split into ``N`` wavelength bands, each a grey MODEL.md scene.

    Attributes
    ----------
    edges : ndarray, shape (N, 2)
        First and last grid wavelength (nm) of each band.
    weights : ndarray, shape (N, 3)
        ``sum over the band of cmf(l) dl``: band radiance to XYZ.
    scenes : list of (tuple of Light, Material)
        Per band: lights and material with grey rows (the band means of the
        spectra). Render each (any MODEL.md renderer) and combine with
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
    from .model import check_lights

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
    from .model import shade

    _reject_colors(kwargs, "shade_spectral")
    split = spectral_bands(lights, material, bands)
    rad = [shade(points, normals, eye, lk, mk, **kwargs)[:, 0] for lk, mk in split.scenes]
    return split.to_rgb(rad)


def _background_bands(rgb: NDArray, groups_split: Bands) -> NDArray:
    """Per-band grey values of an RGB background (a D65-shaped emission, upsampled)."""
    t = _tables()
    c = np.asarray(rgb, dtype=np.float64)
    rho = np.full(t.wavelengths.shape, c[0]) if c[0] == c[1] == c[2] else t.basis @ c
    emission = rho * t.d65
    lo, hi = groups_split.edges[:, 0], groups_split.edges[:, 1]
    idx = [(t.wavelengths >= a) & (t.wavelengths <= b) for a, b in zip(lo, hi, strict=True)]
    return np.array([max(float(emission[i].mean()), 0.0) for i in idx])


def raytrace_spectral(
    plotter: Any,
    lighting: Any,
    *,
    bands: int = 16,
    max_depth: int = 3,
    samples: int = 1,
    shadows: bool = True,
    min_weight: float = 1e-3,
    seed: int = 0,
    threads: int | None = None,
    size: tuple[int, int] | None = None,
    encoding: str = "linear",
):
    """The ray tracer, fully spectral: one grey trace per wavelength band.

    Each band is the scene with every mesh's material and every light replaced
    by their band means (:func:`spectral_bands`); the background is treated
    as a D65-shaped emission of its colour. The band images are integrated
    against the CMFs (:meth:`Bands.to_rgb`). Costs ``bands`` traces (and BVH
    builds). With ``bands=471`` and one material it equals
    :func:`vislight.raytrace` on :func:`exact_lights` (MODEL.md's ``k_r``,
    ``k_t`` are scalars, so exact products are exact through every bounce).

    Parameters
    ----------
    plotter : pyvista.Plotter
    lighting : Lighting, Light or sequence of Light
    bands : int
    max_depth, samples, shadows, min_weight, seed, threads, size, encoding
        As :func:`vislight.raytrace`.

    Returns
    -------
    RaytraceResult
        ``.linear`` the linear RGB image (unclamped); ``.stats`` summed over
        the bands (``rays``, ``seconds``) plus ``bands``.

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> pl = pv.Plotter(off_screen=True, window_size=(20, 15))
    >>> _ = vl.set_material(pl.add_mesh(pv.Sphere()), vl.Material(color=vl.reflectance("red")))
    >>> res = vl.raytrace_spectral(pl, [vl.PointLight((0, 0, 5), color=vl.illuminant("A"))],
    ...                            bands=4, max_depth=0)
    >>> res.linear.shape, res.stats["bands"]
    ((15, 20, 3), 4)
    """
    from .lighting import Lighting
    from .renderers.raytrace import RaytraceResult, Tracer
    from .scene import Scene

    if isinstance(lighting, Light) or (
        isinstance(lighting, Sequence) and not isinstance(lighting, str | bytes)
    ):
        lighting = Lighting(lighting)
    if not isinstance(lighting, Lighting):
        raise TypeError(f"lighting must be a Lighting or lights, got {lighting!r}")
    scene = Scene.from_plotter(plotter, interpolation=lighting.interpolation)
    for m in scene.meshes:
        if any(x is not None for x in (m.point_colors, m.cell_colors, m.point_scalars)):
            raise TypeError(
                f"raytrace_spectral: mesh {m.name!r} is coloured by scalars (RGB without a "
                "spectrum); give it a spectral material instead"
            )
    lights = tuple(lighting.lights)
    split = [spectral_bands(lights, m.material, bands) for m in scene.meshes]
    if not split:
        split = [spectral_bands(lights, Material(), bands)]
    bg = _background_bands(scene.background, split[0])
    bg_top = (
        None if scene.background_top is None else _background_bands(scene.background_top, split[0])
    )
    images, rays, seconds = [], {}, {}
    for k in range(len(split[0].scenes)):
        meshes = [
            dataclasses.replace(m, material=s.scenes[k][1])
            for m, s in zip(scene.meshes, split, strict=True)
        ]
        scene_k = dataclasses.replace(
            scene,
            meshes=meshes,
            background=np.full(3, bg[k]),
            background_top=None if bg_top is None else np.full(3, bg_top[k]),
        )
        lighting_k = Lighting(
            split[0].scenes[k][0], model=lighting.model, blinn_scale=lighting.blinn_scale,
            interpolation=lighting.interpolation, two_sided=lighting.two_sided,
        )  # fmt: skip
        tracer = Tracer(scene_k, lighting_k, max_depth=max_depth, shadows=shadows,
                        min_weight=min_weight)  # fmt: skip
        res = tracer.render(samples=samples, seed=seed, threads=threads, size=size)
        images.append(res.linear[..., 0])
        for key, value in res.stats.get("rays", {}).items():
            rays[key] = rays.get(key, 0) + value
        for key, value in res.stats.get("seconds", {}).items():
            seconds[key] = seconds.get(key, 0.0) + value
    stats = {"rays": rays, "seconds": seconds, "bands": len(images)}
    return RaytraceResult(linear=split[0].to_rgb(images), stats=stats, encoding=encoding)
