"""Materials: a 3x3 reflectance matrix ``R`` plus shininess ``alpha``.

``R`` has rows ambient, diffuse, specular and columns R, G, B, entries in
[0, 1] (docs/model.md, "Light and material matrices"). The global terms of the ray
tracer add ``reflectivity`` ``k_r``, ``transmission`` ``k_t`` and ``ior``
(docs/model.md, "Global terms"), with ``k_r + k_t <= 1``.
"""

from __future__ import annotations

import dataclasses
import numbers
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vislight.core.lights import SpectraMap, check_keys, decode_colour, plain_data
from vislight.core.validate import as_color, as_finite, as_scalar, frozen

__all__ = ["Material", "PRESETS"]


def _row(value: Any, color: NDArray, field: str) -> tuple[NDArray, float]:
    """A row given as a coefficient (times ``color``) or as a colour of its own.

    Returns the row and its coefficient (what VTK calls ambient/diffuse/specular).
    """
    if isinstance(value, numbers.Real | np.floating | np.integer) and not isinstance(value, bool):
        k = as_scalar(value, field, minimum=0.0, maximum=1.0)
        return k * color, k
    row = as_color(value, field, maximum=1.0)
    k = float(row.max())
    return row, k


def _row_spectrum(value: Any, color: Any, field: str) -> Any:
    """The :class:`vislight.spectral.SpectralColor` behind a row, else None.

    A row given as a spectral colour keeps it; a coefficient times a spectral
    ``color`` keeps that colour scaled by the coefficient.
    """
    spectral = lambda v: getattr(type(v), "is_spectral", False) is True  # noqa: E731
    if spectral(value):
        out = value
    elif spectral(color) and isinstance(value, numbers.Real | np.floating | np.integer):
        out = color.scaled(float(value))
    else:
        return None
    if out.kind != "reflectance":
        raise ValueError(
            f"{field}: {out.name!r} is a light spectrum; a material needs a reflectance "
            "(vislight.reflectance or vislight.spectrum(..., kind='reflectance'))"
        )
    return out


@dataclasses.dataclass(frozen=True, eq=False, init=False)
class Material:
    """Surface reflectance: ``R`` (3x3), shininess ``alpha`` and global terms.

    Parameters
    ----------
    ambient, diffuse, specular : float or colour
        A coefficient in [0, 1] (multiplying ``color`` for ambient and diffuse,
        white for specular, as VTK's property does) or a colour of its own.
    shininess : float
        The Phong exponent ``alpha >= 0``.
    color : colour, optional
        Base colour of the ambient and diffuse rows (default white).
    opacity : float
        In [0, 1]; 1 is opaque.
    reflectivity, transmission : float
        ``k_r`` and ``k_t`` of the ray tracer, ``k_r + k_t <= 1``.
    ior : float
        Index of refraction (> 0) for transmitted rays.
    name : str, optional
        A label (the presets carry theirs).

    Attributes
    ----------
    spectra : mapping
        Row name (``"ambient"``, ``"diffuse"``, ``"specular"``) to the spectral
        reflectance (:class:`~vislight.spectral.SpectralColor`) the row was
        made from, or None for a row given as RGB. Used by
        :mod:`vislight.spectral`; not part of equality or the hash.

    Examples
    --------
    >>> from vislight import Material
    >>> m = Material(ambient=0.1, diffuse=0.7, specular=0.3, shininess=32, color="red")
    >>> m.matrix.round(2).tolist()
    [[0.1, 0.0, 0.0], [0.7, 0.0, 0.0], [0.3, 0.3, 0.3]]
    """

    ambient: NDArray[np.float64]
    diffuse: NDArray[np.float64]
    specular: NDArray[np.float64]
    shininess: float
    opacity: float
    reflectivity: float
    transmission: float
    ior: float
    ambient_coefficient: float
    diffuse_coefficient: float
    name: str | None
    spectra: Mapping[str, Any]

    def __init__(
        self,
        ambient: Any = 0.1,
        diffuse: Any = 0.7,
        specular: Any = 0.3,
        shininess: float = 32.0,
        *,
        color: Any = None,
        opacity: float = 1.0,
        reflectivity: float = 0.0,
        transmission: float = 0.0,
        ior: float = 1.5,
        name: str | None = None,
    ) -> None:
        base = np.ones(3) if color is None else as_color(color, "Material.color", maximum=1.0)
        a, ka = _row(ambient, base, "Material.ambient")
        d, kd = _row(diffuse, base, "Material.diffuse")
        s, _ = _row(specular, np.ones(3), "Material.specular")
        kr = as_scalar(reflectivity, "Material.reflectivity", minimum=0.0, maximum=1.0)
        kt = as_scalar(transmission, "Material.transmission", minimum=0.0, maximum=1.0)
        if kr + kt > 1.0 + 1e-12:
            raise ValueError(
                f"Material.reflectivity + Material.transmission must be <= 1, "
                f"got {kr!r} + {kt!r} = {kr + kt!r}"
            )
        if name is not None and not isinstance(name, str):
            raise TypeError(f"Material.name must be a string, got {name!r}")
        set_ = object.__setattr__
        set_(self, "ambient", frozen(a))
        set_(self, "diffuse", frozen(d))
        set_(self, "specular", frozen(s))
        set_(self, "shininess", as_scalar(shininess, "Material.shininess", minimum=0.0))
        set_(self, "opacity", as_scalar(opacity, "Material.opacity", minimum=0.0, maximum=1.0))
        set_(self, "reflectivity", kr)
        set_(self, "transmission", kt)
        set_(self, "ior", as_scalar(ior, "Material.ior", minimum=0.0, exclusive_minimum=True))
        set_(self, "ambient_coefficient", ka)
        set_(self, "diffuse_coefficient", kd)
        set_(self, "name", name)
        spectra = {
            "ambient": _row_spectrum(ambient, color, "Material.ambient"),
            "diffuse": _row_spectrum(diffuse, color, "Material.diffuse"),
            "specular": _row_spectrum(specular, None, "Material.specular"),
        }
        set_(self, "spectra", SpectraMap(spectra))

    @property
    def matrix(self) -> NDArray[np.float64]:
        """The 3x3 reflectance matrix ``R`` (rows ambient, diffuse, specular)."""
        m = np.stack([self.ambient, self.diffuse, self.specular])
        m.setflags(write=False)
        return m

    @property
    def has_specular(self) -> bool:
        """True when the specular row is not all zero."""
        return bool(np.any(self.specular > 0))

    @property
    def is_global(self) -> bool:
        """True when the material asks the ray tracer for secondary rays."""
        return self.reflectivity > 0 or self.transmission > 0

    @classmethod
    def from_matrix(cls, R: ArrayLike, shininess: float = 32.0, **kwargs: Any) -> Material:
        """Build a material from its 3x3 reflectance matrix.

        Examples
        --------
        >>> from vislight import Material
        >>> Material.from_matrix([[0.1] * 3, [0.5, 0.2, 0.1], [1, 1, 1]], 10).shininess
        10.0
        """
        m = as_finite(R, "Material.matrix", shape=(3, 3))
        if np.any(m < 0) or np.any(m > 1):
            bad = m[(m < 0) | (m > 1)][0]
            raise ValueError(f"Material.matrix entries must be in [0, 1], got {bad!r}")
        return cls(
            ambient=tuple(m[0]), diffuse=tuple(m[1]), specular=tuple(m[2]),
            shininess=shininess, **kwargs,
        )  # fmt: skip

    @classmethod
    def preset(cls, name: str) -> Material:
        """One of the classic named materials (see :data:`PRESETS`).

        Examples
        --------
        >>> from vislight import Material
        >>> Material.preset("gold").shininess
        51.2
        """
        if not isinstance(name, str):
            raise TypeError(
                f"Material.preset: name must be a string, got {name!r}; known: {sorted(PRESETS)}"
            )
        key = name.lower().replace(" ", "_").replace("-", "_")
        if key not in PRESETS:
            raise ValueError(f"Material.preset: unknown name {name!r}; known: {sorted(PRESETS)}")
        a, d, s, alpha = PRESETS[key]
        return cls(ambient=a, diffuse=d, specular=s, shininess=alpha, name=key)

    @classmethod
    def from_property(cls, prop: Any) -> Material:
        """Read what a ``vtkProperty`` (or ``pyvista.Property``) expresses.

        Rows are coefficient times colour: ``R_a = ambient * ambient_color`` and so on.

        Examples
        --------
        >>> import pyvista as pv
        >>> from vislight import Material
        >>> prop = pv.Property(ambient=0.2, diffuse=0.6, specular=0.4, specular_power=20)
        >>> Material.from_property(prop).shininess
        20.0
        """
        for attr in ("GetAmbient", "GetDiffuseColor", "GetSpecularPower"):
            if not hasattr(prop, attr):
                raise TypeError(f"prop must be a vtkProperty, got {type(prop).__name__}")
        clip = lambda c: tuple(float(x) for x in np.clip(c, 0.0, 1.0))  # noqa: E731
        return cls(
            ambient=clip(prop.GetAmbient() * np.asarray(prop.GetAmbientColor())),
            diffuse=clip(prop.GetDiffuse() * np.asarray(prop.GetDiffuseColor())),
            specular=clip(prop.GetSpecular() * np.asarray(prop.GetSpecularColor())),
            shininess=prop.GetSpecularPower(),
            opacity=prop.GetOpacity(),
        )._with_coefficients(prop.GetAmbient(), prop.GetDiffuse())

    def _with_coefficients(self, ka: float, kd: float) -> Material:
        object.__setattr__(self, "ambient_coefficient", float(np.clip(ka, 0, 1)))
        object.__setattr__(self, "diffuse_coefficient", float(np.clip(kd, 0, 1)))
        return self

    def to_property(self, prop: Any) -> Any:
        """Write this material into a ``vtkProperty`` as far as it can express it.

        The coefficients go to ``ambient``/``diffuse``/``specular`` and the row
        colours divided by them to the colours, so that VTK's scalar colouring
        (which replaces the colour, keeps the coefficient) behaves as in
        :func:`vislight.shade` with ``colors=``. VTK clamps the specular power to
        128; a material kept on an actor by :func:`vislight.set_material` keeps its
        full shininess for vislight's own renderers. Returns ``prop``.

        Examples
        --------
        >>> import pyvista as pv
        >>> from vislight import Material
        >>> Material.preset("gold").to_property(pv.Property()).GetSpecularPower()
        51.2
        """
        if not hasattr(prop, "SetAmbientColor"):
            raise TypeError(f"prop must be a vtkProperty, got {type(prop).__name__}")

        def split(row: NDArray, k: float) -> tuple[float, tuple[float, float, float]]:
            if k <= 0:
                return 0.0, (1.0, 1.0, 1.0)
            return k, tuple(float(x) for x in np.clip(row / k, 0.0, 1.0))

        ka, ca = split(self.ambient, self.ambient_coefficient)
        kd, cd = split(self.diffuse, self.diffuse_coefficient)
        ks, cs = split(self.specular, float(self.specular.max()))
        prop.SetAmbient(ka)
        prop.SetAmbientColor(ca)
        prop.SetDiffuse(kd)
        prop.SetDiffuseColor(cd)
        prop.SetSpecular(ks)
        prop.SetSpecularColor(cs)
        prop.SetSpecularPower(self.shininess)
        prop.SetOpacity(self.opacity)
        return prop

    def with_colors(self, colors: ArrayLike) -> tuple[NDArray, NDArray]:
        """Per-point ambient and diffuse rows when scalar colours replace the colour.

        As in VTK, a mapped colour ``c`` takes the place of the material's
        colour: ``R_a = k_a c`` and ``R_d = k_d c`` (coefficients kept).
        ``colors`` is ``(N, 3)`` in [0, 1]; returns two ``(N, 3)`` arrays.
        """
        c = as_finite(colors, "colors", shape=(None, 3))
        if np.any(c < 0) or np.any(c > 1):
            raise ValueError("colors must be in [0, 1]")
        return self.ambient_coefficient * c, self.diffuse_coefficient * c

    def replace(self, **changes: Any) -> Material:
        """Return a copy with some constructor arguments changed.

        Examples
        --------
        >>> from vislight import Material
        >>> Material().replace(shininess=100).shininess
        100.0
        """
        kw = dict(
            ambient=tuple(self.ambient), diffuse=tuple(self.diffuse),
            specular=tuple(self.specular), shininess=self.shininess, opacity=self.opacity,
            reflectivity=self.reflectivity, transmission=self.transmission, ior=self.ior,
            name=self.name,
        )  # fmt: skip
        for row in ("ambient", "diffuse", "specular"):  # keep unchanged spectra
            if row not in changes and "color" not in changes and self.spectra[row] is not None:
                kw[row] = self.spectra[row]
        kw.update(changes)
        out = Material(**kw)
        if not {"ambient", "diffuse", "color"} & changes.keys():
            out._with_coefficients(self.ambient_coefficient, self.diffuse_coefficient)
        return out

    def to_dict(self) -> dict[str, Any]:
        """The material as plain data: its rows, shininess and global terms.

        A row made from a spectrum is written as the spectrum's dict. The
        ambient and diffuse coefficients (what scalar colouring keeps, see
        :meth:`with_colors`) are written when they are not the row's maximum.

        Examples
        --------
        >>> from vislight import Material
        >>> d = Material.preset("gold").to_dict()
        >>> d["shininess"], d["name"], Material.from_dict(d) == Material.preset("gold")
        (51.2, 'gold', True)
        """
        out: dict[str, Any] = {}
        for row in ("ambient", "diffuse", "specular"):
            spectral = self.spectra[row]
            out[row] = plain_data(spectral if spectral is not None else getattr(self, row))
        for key in ("shininess", "opacity", "reflectivity", "transmission", "ior"):
            out[key] = float(getattr(self, key))
        if self.name is not None:
            out["name"] = self.name
        for row, key in (("ambient", "ambient_coefficient"), ("diffuse", "diffuse_coefficient")):
            if getattr(self, key) != float(getattr(self, row).max()):
                out[key] = float(getattr(self, key))
        return out

    @classmethod
    def from_dict(cls, data: Any) -> Material:
        """Build a material from :meth:`to_dict`'s form, or from constructor arguments.

        Also accepts ``preset`` (a name of :data:`PRESETS`, other keys then override
        it) and a bare preset name.

        Examples
        --------
        >>> from vislight import Material
        >>> Material.from_dict({"preset": "gold", "shininess": 10}).shininess
        10.0
        >>> Material.from_dict("chrome").name
        'chrome'
        """
        if isinstance(data, str):
            return cls.preset(data)
        allowed = ("ambient", "diffuse", "specular", "shininess", "color", "opacity",
                   "reflectivity", "transmission", "ior", "name", "preset",
                   "ambient_coefficient", "diffuse_coefficient")  # fmt: skip
        kw = check_keys(data, allowed, "Material")
        coefficients = (kw.pop("ambient_coefficient", None), kw.pop("diffuse_coefficient", None))
        for key in ("ambient", "diffuse", "specular", "color"):
            if key in kw:
                kw[key] = decode_colour(kw[key], f"Material.{key}")
        preset = kw.pop("preset", None)
        if preset is not None:
            out = cls.preset(preset)
            out = out.replace(**kw) if kw else out
        else:
            out = cls(**kw)
        if coefficients != (None, None):
            ka = out.ambient_coefficient if coefficients[0] is None else coefficients[0]
            kd = out.diffuse_coefficient if coefficients[1] is None else coefficients[1]
            ka = as_scalar(ka, "Material.ambient_coefficient", minimum=0.0, maximum=1.0)
            kd = as_scalar(kd, "Material.diffuse_coefficient", minimum=0.0, maximum=1.0)
            out._with_coefficients(ka, kd)
        return out

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Material):
            return NotImplemented
        return bool(
            np.array_equal(self.matrix, other.matrix)
            and (self.shininess, self.opacity, self.reflectivity, self.transmission, self.ior)
            == (other.shininess, other.opacity, other.reflectivity, other.transmission, other.ior)
        )

    def __hash__(self) -> int:
        return hash((self.matrix.tobytes(), self.shininess, self.opacity, self.reflectivity))

    def __repr__(self) -> str:
        r = lambda v: tuple(round(float(x), 4) for x in v)  # noqa: E731
        extra = "".join(
            f", {k}={getattr(self, k)!r}"
            for k, default in (("opacity", 1.0), ("reflectivity", 0.0), ("transmission", 0.0))
            if getattr(self, k) != default
        )
        label = f", name={self.name!r}" if self.name else ""
        return (
            f"Material(ambient={r(self.ambient)}, diffuse={r(self.diffuse)}, "
            f"specular={r(self.specular)}, shininess={self.shininess!r}{extra}{label})"
        )


#: Classic OpenGL materials (ambient, diffuse, specular, shininess), from the
#: table in McReynolds & Blythe, *Advanced Graphics Programming Using OpenGL*
#: (Morgan Kaufmann, 2005), shininess given there as a fraction of 128.
PRESETS: dict[str, tuple[tuple, tuple, tuple, float]] = {
    "emerald": ((0.0215, 0.1745, 0.0215), (0.07568, 0.61424, 0.07568),
                (0.633, 0.727811, 0.633), 0.6 * 128),
    "jade": ((0.135, 0.2225, 0.1575), (0.54, 0.89, 0.63),
             (0.316228, 0.316228, 0.316228), 0.1 * 128),
    "obsidian": ((0.05375, 0.05, 0.06625), (0.18275, 0.17, 0.22525),
                 (0.332741, 0.328634, 0.346435), 0.3 * 128),
    "pearl": ((0.25, 0.20725, 0.20725), (1.0, 0.829, 0.829),
              (0.296648, 0.296648, 0.296648), 0.088 * 128),
    "ruby": ((0.1745, 0.01175, 0.01175), (0.61424, 0.04136, 0.04136),
             (0.727811, 0.626959, 0.626959), 0.6 * 128),
    "turquoise": ((0.1, 0.18725, 0.1745), (0.396, 0.74151, 0.69102),
                  (0.297254, 0.30829, 0.306678), 0.1 * 128),
    "brass": ((0.329412, 0.223529, 0.027451), (0.780392, 0.568627, 0.113725),
              (0.992157, 0.941176, 0.807843), 0.21794872 * 128),
    "bronze": ((0.2125, 0.1275, 0.054), (0.714, 0.4284, 0.18144),
               (0.393548, 0.271906, 0.166721), 0.2 * 128),
    "chrome": ((0.25, 0.25, 0.25), (0.4, 0.4, 0.4),
               (0.774597, 0.774597, 0.774597), 0.6 * 128),
    "copper": ((0.19125, 0.0735, 0.0225), (0.7038, 0.27048, 0.0828),
               (0.256777, 0.137622, 0.086014), 0.1 * 128),
    "gold": ((0.24725, 0.1995, 0.0745), (0.75164, 0.60648, 0.22648),
             (0.628281, 0.555802, 0.366065), 0.4 * 128),
    "silver": ((0.19225, 0.19225, 0.19225), (0.50754, 0.50754, 0.50754),
               (0.508273, 0.508273, 0.508273), 0.4 * 128),
    "black_plastic": ((0.0, 0.0, 0.0), (0.01, 0.01, 0.01), (0.5, 0.5, 0.5), 0.25 * 128),
    "red_plastic": ((0.0, 0.0, 0.0), (0.5, 0.0, 0.0), (0.7, 0.6, 0.6), 0.25 * 128),
    "white_plastic": ((0.0, 0.0, 0.0), (0.55, 0.55, 0.55), (0.7, 0.7, 0.7), 0.25 * 128),
    "black_rubber": ((0.02, 0.02, 0.02), (0.01, 0.01, 0.01), (0.4, 0.4, 0.4), 0.078125 * 128),
}  # fmt: skip
