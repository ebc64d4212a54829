"""Colour as physics: the bridge to colour-science.

Linear RGB here is linear sRGB (Rec. 709 primaries, D65 white). This module
holds the encodings and the perceptual error measure (CIEDE2000) that every
accuracy figure of vislight uses.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vislight.core.validate import as_finite

__all__ = ["ENCODINGS", "TONEMAPS", "delta_e", "delta_e_stats", "encode", "to_uint8", "tonemap"]

#: Output encodings; never applied silently.
ENCODINGS = ("linear", "srgb")

#: Tone-mapping operators for HDR values (``None``: none, the display clamps).
TONEMAPS = (None, "reinhard", "aces")

# Rec. 709 / sRGB luminance weights of linear RGB.
_LUMA = np.array([0.2126, 0.7152, 0.0722])


def tonemap(
    rgb: ArrayLike,
    method: str | None = "reinhard",
    *,
    exposure: float = 1.0,
    white: float | None = None,
) -> NDArray[np.float64]:
    """Map HDR linear RGB (values above 1) to displayable linear RGB; optional.

    ``x = exposure * rgb`` first, then:

    - ``"reinhard"``: Reinhard et al. (2002), eq. 4, on the luminance ``Y`` of
      ``x``: ``Y' = Y (1 + Y / white^2) / (1 + Y)``, colour scaled by
      ``Y' / Y`` (hue and saturation kept; ``white``, the smallest luminance
      mapped to 1, defaults to infinity: ``Y' = Y / (1 + Y)``). A saturated
      channel may still exceed 1 and is clamped by :func:`encode`.
    - ``"aces"``: Narkowicz's (2015) fit of the ACES filmic curve per channel,
      ``x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14)``, clipped to [0, 1].
    - ``None``: only the exposure.

    Output stays linear: encode it with :func:`encode` (``"srgb"`` for display).

    Examples
    --------
    >>> from vislight.core.color import tonemap
    >>> tonemap([[1.0, 1.0, 1.0]]).round(3).tolist()
    [[0.5, 0.5, 0.5]]
    """
    from vislight.core.validate import as_scalar

    if method not in TONEMAPS:
        raise ValueError(f"tonemap method must be one of {TONEMAPS}, got {method!r}")
    k = as_scalar(exposure, "tonemap.exposure", minimum=0.0)
    x = k * np.maximum(as_finite(rgb, "rgb"), 0.0)
    if x.shape[-1:] != (3,):
        raise ValueError(f"rgb must end in 3 channels, got shape {x.shape}")
    if method is None:
        return x
    if method == "aces":
        return np.clip(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0)
    y = x @ _LUMA
    if white is None:
        y_out = y / (1.0 + y)
    else:
        w = as_scalar(white, "tonemap.white", minimum=0.0, exclusive_minimum=True)
        y_out = y * (1.0 + y / (w * w)) / (1.0 + y)
    scale = np.divide(y_out, y, out=np.zeros_like(y), where=y > 0)
    return x * scale[..., None]


def encode(
    rgb: ArrayLike,
    encoding: str = "linear",
    *,
    tonemap: str | None = None,
    exposure: float = 1.0,
) -> NDArray[np.float64]:
    """Clamp linear RGB to [0, 1] and optionally sRGB-encode.

    Display clamps each channel (docs/model.md, "The colour of a point").

    With ``tonemap`` (``"reinhard"`` or ``"aces"``, see :func:`tonemap`), HDR
    values are tone mapped first; by default they are only clamped.

    Examples
    --------
    >>> from vislight.core.color import encode
    >>> encode([[0.5, 2.0, -1.0]], "srgb").round(4).tolist()
    [[0.7354, 1.0, 0.0]]
    """
    if encoding not in ENCODINGS:
        raise ValueError(f"encoding must be one of {ENCODINGS}, got {encoding!r}")
    x = as_finite(rgb, "rgb")
    if tonemap is not None or exposure != 1.0:
        x = _tonemap(x, tonemap, exposure=exposure)
    x = np.clip(x, 0.0, 1.0)
    if encoding == "srgb":
        import colour

        x = np.clip(colour.cctf_encoding(x, function="sRGB"), 0.0, 1.0)
    return x


def to_uint8(
    rgb: ArrayLike, encoding: str = "linear", *, tonemap: str | None = None, exposure: float = 1.0
) -> NDArray[np.uint8]:
    """Quantise to 8 bits after :func:`encode` (round half up, as OpenGL does)."""
    x = encode(rgb, encoding, tonemap=tonemap, exposure=exposure)
    return np.floor(x * 255.0 + 0.5).astype(np.uint8)


_tonemap = tonemap  # encode's keyword shadows the function's name


def _as_float_image(img: ArrayLike, field: str) -> NDArray[np.float64]:
    arr = np.asarray(img)
    if arr.dtype == np.uint8:
        arr = arr.astype(np.float64) / 255.0
    arr = as_finite(arr, field)
    if arr.shape[-1] == 4:
        arr = arr[..., :3]
    if arr.shape[-1] != 3:
        raise ValueError(f"{field} must end in 3 (RGB) or 4 (RGBA) channels, got {arr.shape}")
    return arr


def delta_e(a: ArrayLike, b: ArrayLike, *, encoding: str = "linear") -> NDArray[np.float64]:
    """Per-pixel CIEDE2000 difference between two images or colour arrays.

    Parameters
    ----------
    a, b : array_like, shape (..., 3) or (..., 4)
        Floats, or uint8 (read as ``/255``). Alpha is ignored.
    encoding : {"linear", "srgb"}
        How the values are encoded: ``"linear"`` for vislight's linear RGB
        (also what VTK writes, since VTK applies no transfer function),
        ``"srgb"`` for sRGB-encoded values.

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> from vislight.core.color import delta_e
    >>> float(delta_e([0.5, 0.5, 0.5], [0.5, 0.5, 0.5]))
    0.0
    """
    import colour

    if encoding not in ENCODINGS:
        raise ValueError(f"encoding must be one of {ENCODINGS}, got {encoding!r}")
    x = np.clip(_as_float_image(a, "a"), 0.0, 1.0)
    y = np.clip(_as_float_image(b, "b"), 0.0, 1.0)
    if x.shape != y.shape:
        raise ValueError(f"a and b must have the same shape, got {x.shape} and {y.shape}")
    if encoding == "srgb":
        x = colour.cctf_decoding(x, function="sRGB")
        y = colour.cctf_decoding(y, function="sRGB")
    space = colour.RGB_COLOURSPACES["sRGB"]
    lab = []
    for img in (x, y):
        xyz = colour.RGB_to_XYZ(img, space, apply_cctf_decoding=False)
        lab.append(colour.XYZ_to_Lab(xyz, space.whitepoint))
    return np.asarray(colour.delta_E(lab[0], lab[1], method="CIE 2000"), dtype=np.float64)


def delta_e_stats(
    a: ArrayLike, b: ArrayLike, *, mask: ArrayLike | None = None, encoding: str = "linear"
) -> dict[str, float]:
    """Mean and 95th percentile of CIEDE2000, and the max error in 8-bit steps.

    ``mask`` (boolean, the image's shape without channels) selects the pixels
    counted, for example an object's pixels.

    Examples
    --------
    >>> import numpy as np
    >>> from vislight.core.color import delta_e_stats
    >>> delta_e_stats(np.zeros((2, 2, 3)), np.zeros((2, 2, 3)))["max_abs_255"]
    0.0
    """
    de = delta_e(a, b, encoding=encoding)
    x = np.clip(_as_float_image(a, "a"), 0, 1)
    y = np.clip(_as_float_image(b, "b"), 0, 1)
    diff = np.abs(x - y).max(axis=-1) * 255.0
    if mask is not None:
        m = np.asarray(mask, dtype=bool)
        if m.shape != de.shape:
            raise ValueError(f"mask must have shape {de.shape}, got {m.shape}")
        de, diff = de[m], diff[m]
    if de.size == 0:
        raise ValueError("mask selects no pixels")
    return {
        "delta_e_mean": float(de.mean()),
        "delta_e_p95": float(np.percentile(de, 95)),
        "max_abs_255": float(diff.max()),
    }
