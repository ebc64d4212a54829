"""Exact products of light and reflectance spectra, and the lights that carry them.

:func:`spectral_products` integrates each (light, material) pair's rows against the CIE
colour-matching functions, replacing docs/model.md's componentwise ``R * L``;
:func:`exact_lights` and :func:`effective_lights` turn them into lights any renderer
draws, and :func:`shade_exact` is the reference with them.
"""

from __future__ import annotations

from collections.abc import Sequence
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vislight.core.lights import AmbientLight, Light
from vislight.core.materials import Material
from vislight.core.spectra import _check_gamut, _tables, _xyz, to_gamut

__all__ = [
    "effective_lights",
    "exact_lights",
    "shade_exact",
    "spectral_products",
]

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
    """The 3x3 products that replace the componentwise ``R * L`` of docs/model.md.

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
    implements docs/model.md then computes the spectrally exact direct light, at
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
    from vislight.kernel.model import check_lights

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
    docs/model.md's componentwise ``R_row * L_i,row``, desaturated into gamut) and
    a white material (rows of ones, same shininess and global terms): the
    componentwise products any renderer of docs/model.md computes are then the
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
    from vislight.kernel.model import check_lights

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
    """The local model with spectrally exact products, at RGB cost.

    The local model is docs/model.md, "The colour of a point".

    ``I = sum_i sum_rows w_i,row(p) P_i,row`` where ``w`` are the geometric
    factors of docs/model.md (1 for ambient, ``f_att f_spot V max(n.l, 0)`` for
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
    from vislight.kernel.model import check_lights, shade_terms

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
