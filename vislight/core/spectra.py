"""Light as a spectrum: colour temperatures, CIE illuminants and spectral materials.

Light is an intensity function of wavelength; three RGB numbers only
approximate it. This module turns spectra into the linear-sRGB colours that
every ``color=``/``ambient=``/``diffuse=``/``specular=`` argument accepts, and
keeps each spectrum, so that the product of a light and a reflectance can be
computed exactly (integrated against the CIE 1931 2-degree colour-matching
functions) instead of componentwise (docs/model.md, "Light and material matrices":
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
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vislight.core.validate import as_finite, as_scalar, frozen

__all__ = [
    "DEFAULT_CHART",
    "GAMUT_POLICIES",
    "SpectralColor",
    "blackbody",
    "illuminant",
    "illuminant_names",
    "luminance",
    "reflectance",
    "reflectance_names",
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

    def to_dict(self) -> dict[str, Any]:
        """The colour as plain data, by its spectrum's name where that rebuilds it exactly.

        ``{"illuminant": "A", "intensity": Y}``, ``{"blackbody": 2700, "intensity": Y}``
        or ``{"reflectance": "dark skin", "chart": ..., "scale": k}``; otherwise the
        samples on the 1 nm grid (``{"samples": [...471 values], "kind": ...}``) with
        the rgb they gave. :meth:`from_dict` returns an equal colour either way.

        Examples
        --------
        >>> import vislight as vl
        >>> vl.illuminant("A").to_dict()
        {'illuminant': 'A', 'intensity': 1.0}
        >>> c = vl.blackbody(2700, intensity=0.5)
        >>> vl.SpectralColor.from_dict(c.to_dict()) == c
        True
        """
        extra = {} if self._gamut == "desaturate" else {"gamut": self._gamut}
        for candidate in self._named_forms():
            try:
                rebuilt = SpectralColor.from_dict({**candidate, **extra})
            except (ValueError, TypeError, KeyError):
                continue
            if rebuilt == self and np.array_equal(rebuilt.rgb, self._rgb):
                return {**candidate, **extra}
        return {
            "samples": [float(x) for x in self._values],
            "kind": self._kind,
            "name": self._name,
            "rgb": [float(x) for x in self._rgb],
            "rgb_exact": [float(x) for x in self._rgb_exact],
            **extra,
        }

    def _named_forms(self) -> list[dict[str, Any]]:
        """Candidate name-based dicts (checked by :meth:`to_dict` before use)."""
        import re

        lum = self.luminance
        intensities = list(dict.fromkeys([float(f"{lum:.12g}"), float(f"{lum:.6g}"), lum]))
        name = self._name
        if self._kind == "light":
            if name in illuminant_names():
                return [{"illuminant": name, "intensity": y} for y in intensities]
            m = re.fullmatch(r"blackbody (\S+) K", name)
            if m:
                return [{"blackbody": float(m.group(1)), "intensity": y} for y in intensities]
            return []
        m = re.fullmatch(r"(?:(\S+) x )?(.+?): (.+)", name)
        if not m:
            return []
        scale = {} if m.group(1) is None else {"scale": float(m.group(1))}
        return [{"reflectance": m.group(3), "chart": m.group(2), **scale}]

    @classmethod
    def from_dict(cls, data: Any, *, field: str = "colour") -> SpectralColor:
        """A spectral colour from :meth:`to_dict`'s forms, or a spectrum given by samples.

        ``{"wavelengths": [...], "values": [...], "kind": "light"}`` is
        :func:`spectrum`'s input (any wavelengths, normalised as it does);
        ``{"samples": [...]}`` are the 471 values of the 1 nm grid, taken as they are.

        Examples
        --------
        >>> import vislight as vl
        >>> vl.SpectralColor.from_dict({"reflectance": "dark skin"}).kind
        'reflectance'
        >>> vl.SpectralColor.from_dict({"wavelengths": [400, 700], "values": [1, 1]}).kind
        'light'
        """
        forms = ("illuminant", "blackbody", "reflectance", "samples", "wavelengths")
        allowed = (*forms, "values", "intensity", "kind", "name", "gamut", "chart", "scale",
                   "rgb", "rgb_exact")  # fmt: skip
        if not isinstance(data, dict):
            raise TypeError(f"{field}: a spectral colour is a table, got {type(data).__name__}")
        kw = dict(data)
        for key in kw:
            if key not in allowed:
                raise ValueError(
                    f"{field}.{key}: unknown key {key!r}; valid: {', '.join(allowed)}"
                )
        given = [f for f in forms if f in kw]
        if len(given) != 1:
            raise ValueError(
                f"{field}: a spectral colour needs exactly one of {', '.join(forms)}, "
                f"got {sorted(kw)}"
            )
        form = given[0]
        gamut = kw.get("gamut", "desaturate")
        intensity = kw.get("intensity", 1.0)
        if form == "illuminant":
            out = illuminant(kw["illuminant"], intensity=intensity, gamut=gamut)
        elif form == "blackbody":
            out = blackbody(kw["blackbody"], intensity=intensity, gamut=gamut)
        elif form == "reflectance":
            chart = kw.get("chart")
            out = (reflectance(kw["reflectance"], gamut=gamut) if chart is None
                   else reflectance(chart, kw["reflectance"], gamut=gamut))  # fmt: skip
        elif form == "wavelengths":
            if "values" not in kw:
                raise ValueError(f"{field}: 'wavelengths' needs 'values' beside it")
            sd = (kw["wavelengths"], kw["values"])
            out = spectrum(sd, intensity=intensity, kind=kw.get("kind", "light"),
                           name=kw.get("name"), gamut=gamut)  # fmt: skip
        else:
            kind = kw.get("kind", "light")
            values = as_finite(kw["samples"], f"{field}.samples",
                               shape=(len(_tables().wavelengths),))  # fmt: skip
            out = SpectralColor(values, kind, kw.get("name", "spectrum"), gamut=gamut)
            # The rgb the colour had when written (a scaled colour keeps k * rgb, which
            # need not be the gamut-mapped rgb of its scaled samples): kept exactly.
            if "rgb" in kw or "rgb_exact" in kw:
                rgb = as_finite(kw.get("rgb", out.rgb), f"{field}.rgb", shape=(3,))
                exact = as_finite(kw.get("rgb_exact", out.rgb_exact), f"{field}.rgb_exact",
                                  shape=(3,))  # fmt: skip
                if np.any(rgb < 0):
                    raise ValueError(f"{field}.rgb must be >= 0, got {rgb.tolist()}")
                out = _make(out.values, kind, out.name, gamut, rgb, exact)
        if "scale" in kw:
            out = out.scaled(kw["scale"])
        return out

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
