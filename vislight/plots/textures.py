"""Textures as VTK's OpenGL pipeline samples them, for renderers that do not draw through VTK.

A :class:`Texture` holds an actor's ``vtkTexture`` as plain numbers: the texel
colours (the image mapped to RGBA as ``vtkOpenGLTexture`` uploads it), the wrap
mode, nearest or linear filtering, and whether texels are sRGB. :meth:`Texture.sample`
looks up texture coordinates ``(s, t)`` with the OpenGL rules the GPU follows, and
:func:`modulate` applies the result to a lit colour as VTK's polydata mapper does:

- ``vtkOpenGLPolyDataMapper`` multiplies the fragment's whole lit colour by the
  texture colour (``gl_FragData[0] = gl_FragData[0] * tcolor``, after
  ``//VTK::Light::Impl``): ambient, diffuse *and* specular, and the opacity by the
  texture's alpha. vislight's ``"shader"`` backend replaces only the light code, so it
  modulates the same way; the ray tracer does likewise (docs/raytrace.md, "Textures").
- Texel ``(i, j)`` of a ``W x H`` image (``i`` along x, ``j`` the image-data row, from
  its origin) has its centre at ``s = (i + 0.5) / W``, ``t = (j + 0.5) / H``.

Wrap modes (``vtkTexture.GetWrap``; OpenGL 4.6 spec, section 8.14.2):
``ClampToEdge`` clamps the texel index, ``Repeat`` takes ``s - floor(s)``,
``MirroredRepeat`` mirrors every other period, ``ClampToBorder`` returns the border
colour outside ``[0, 1]`` (and blends towards it within half a texel of the edge with
linear filtering).
"""

from __future__ import annotations

import dataclasses
import warnings
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vislight.core.diagnostics import ApproximationWarning

__all__ = ["WRAPS", "Texture", "modulate"]

#: vtkTexture wrap modes by their VTK value.
WRAPS = ("clamp_to_edge", "repeat", "mirrored_repeat", "clamp_to_border")


def _srgb_to_linear(c: NDArray) -> NDArray:
    """IEC 61966-2-1 decoding, as the GPU decodes an sRGB texture."""
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


@dataclasses.dataclass
class Texture:
    """An image texture and how it is sampled.

    Attributes
    ----------
    texels : ndarray, shape (H, W, 4)
        RGBA in [0, 1], row ``j`` at ``t = (j + 0.5) / H`` (row 0 at ``t`` near 0).
    wrap : {"clamp_to_edge", "repeat", "mirrored_repeat", "clamp_to_border"}
    interpolate : bool
        Linear (bilinear) filtering; ``False``: nearest texel.
    border : ndarray, shape (4,)
        Border colour of ``"clamp_to_border"``.
    srgb : bool
        The texels are sRGB-encoded and are decoded to linear after filtering is
        applied to decoded values (``vtkTexture.UseSRGBColorSpace``).

    Examples
    --------
    >>> import numpy as np
    >>> from vislight.plots.textures import Texture
    >>> tex = Texture(np.array([[[0, 0, 0, 1], [1, 1, 1, 1]]], dtype=float))
    >>> tex.sample([[0.25, 0.5], [0.75, 0.5]])[:, 0].tolist()
    [0.0, 1.0]
    """

    texels: NDArray[np.float64]
    wrap: str = "repeat"
    interpolate: bool = False
    border: NDArray[np.float64] = dataclasses.field(default_factory=lambda: np.zeros(4))
    srgb: bool = False

    def __post_init__(self) -> None:
        t = np.asarray(self.texels, dtype=np.float64)
        if t.ndim != 3 or t.shape[2] != 4 or t.shape[0] < 1 or t.shape[1] < 1:
            raise ValueError(f"Texture.texels must have shape (H, W, 4), got {t.shape}")
        if self.wrap not in WRAPS:
            raise ValueError(f"Texture.wrap must be one of {WRAPS}, got {self.wrap!r}")
        self.texels = t
        self.border = np.asarray(self.border, dtype=np.float64).reshape(4)

    @property
    def size(self) -> tuple[int, int]:
        """``(width, height)`` in texels."""
        return int(self.texels.shape[1]), int(self.texels.shape[0])

    @property
    def opaque(self) -> bool:
        """Whether every texel has alpha 1 (the texture does not change opacity)."""
        return bool(np.all(self.texels[..., 3] >= 1.0))

    @classmethod
    def from_vtk(cls, texture: Any, name: str = "actor") -> Texture:
        """Read a ``vtkTexture`` (or ``pyvista.Texture``) as ``vtkOpenGLTexture`` loads it.

        Colour mode (``vtkTexture.ColorMode``): unsigned-char scalars are texel values
        (1 component: luminance, 2: luminance-alpha, 3: RGB, 4: RGBA) unless the mode is
        ``MAP_SCALARS``; other types, or ``MAP_SCALARS``, go through the texture's lookup
        table (``vtkTexture.MapScalarsToColors``). What cannot be followed exactly gives
        an :class:`~vislight.ApproximationWarning` naming ``name`` and the property:
        mipmaps (sampled at the base level), a texture transform, cube maps, several
        textures blended on one actor.

        Raises
        ------
        ValueError
            If the texture has no image or no scalars.
        """
        from vtkmodules.util.numpy_support import vtk_to_numpy

        alg = texture.GetInputAlgorithm() if texture.GetNumberOfInputConnections(0) else None
        if alg is not None:
            alg.Update()
        image = texture.GetInput()
        if image is None or image.GetPointData().GetScalars() is None:
            raise ValueError(f"{name}: texture has no image scalars to sample")
        if texture.GetCubeMap():
            warnings.warn(
                f"{name}: a cube-map texture is not traced (the mesh is drawn untextured)",
                ApproximationWarning,
                stacklevel=2,
            )
        dims = image.GetDimensions()
        w, h = int(dims[0]), int(dims[1])
        if dims[2] != 1:
            raise ValueError(f"{name}: texture image must be 2D, got dimensions {dims}")
        scalars = image.GetPointData().GetScalars()
        mode = texture.GetColorMode()  # 0 default, 1 map scalars, 2 direct scalars
        uchar = scalars.GetDataType() == 3  # VTK_UNSIGNED_CHAR
        if mode == 1 or (mode == 0 and not uchar):
            rgba = vtk_to_numpy(texture.MapScalarsToColors(scalars)).astype(np.float64) / 255.0
        else:
            raw = vtk_to_numpy(scalars).astype(np.float64).reshape(w * h, -1)
            if uchar:
                raw = raw / 255.0
            nc = raw.shape[1]
            if nc == 1:
                rgba = np.column_stack([raw[:, 0]] * 3 + [np.ones(w * h)])
            elif nc == 2:
                rgba = np.column_stack([raw[:, 0]] * 3 + [raw[:, 1]])
            elif nc == 3:
                rgba = np.column_stack([raw, np.ones(w * h)])
            else:
                rgba = raw[:, :4]
            rgba = np.clip(rgba, 0.0, 1.0)
        if texture.GetMipmap():
            warnings.warn(
                f"{name}: texture Mipmap is on; the tracer samples the base level only "
                "(minified textures alias where the GPU averages)",
                ApproximationWarning,
                stacklevel=2,
            )
        tr = texture.GetTransform()
        if tr is not None:
            m = np.array([[tr.GetMatrix().GetElement(i, j) for j in range(4)] for i in range(4)])
            if not np.allclose(m, np.eye(4)):
                warnings.warn(
                    f"{name}: the texture Transform is not applied by the tracer",
                    ApproximationWarning,
                    stacklevel=2,
                )
        return cls(
            texels=rgba.reshape(h, w, 4),
            wrap=WRAPS[int(texture.GetWrap())],
            interpolate=bool(texture.GetInterpolate()),
            border=np.asarray(texture.GetBorderColor(), dtype=np.float64),
            srgb=bool(texture.GetUseSRGBColorSpace()),
        )

    def _index(self, x: NDArray, n: int) -> tuple[NDArray, NDArray]:
        """Wrapped integer texel indices and whether each is inside (for the border)."""
        if self.wrap == "repeat":
            return np.mod(x, n), np.ones(x.shape, dtype=bool)
        if self.wrap == "mirrored_repeat":  # mirror(i) of the spec: period 2n
            m = np.mod(x, 2 * n)
            return np.where(m >= n, 2 * n - 1 - m, m), np.ones(x.shape, dtype=bool)
        inside = (x >= 0) & (x < n)
        return np.clip(x, 0, n - 1), inside

    def _fetch(self, i: NDArray, j: NDArray) -> NDArray:
        w, h = self.size
        ii, in_i = self._index(i, w)
        jj, in_j = self._index(j, h)
        texels = self.texels
        if self.srgb:  # the GPU decodes before filtering
            texels = np.concatenate([_srgb_to_linear(texels[..., :3]), texels[..., 3:]], -1)
        out = texels[jj, ii]
        if self.wrap == "clamp_to_border":
            out = np.where((in_i & in_j)[:, None], out, self.border[None, :])
        return out

    def sample(self, st: ArrayLike) -> NDArray[np.float64]:
        """RGBA at texture coordinates ``st`` ``(N, 2)``, as the GPU samples (magnified).

        Nearest: texel ``(floor(W s'), floor(H t'))`` with ``s'`` the wrapped coordinate.
        Linear: the four texels around ``(W s - 1/2, H t - 1/2)``, weights the fractional
        parts, each index wrapped (OpenGL 4.6, section 8.14.2).

        Examples
        --------
        >>> import numpy as np
        >>> from vislight.plots.textures import Texture
        >>> tex = Texture(np.array([[[0, 0, 0, 1], [1, 1, 1, 1]]], dtype=float),
        ...               interpolate=True, wrap="clamp_to_edge")
        >>> tex.sample([[0.5, 0.5]])[0, 0].item()
        0.5
        """
        st = np.asarray(st, dtype=np.float64).reshape(-1, 2)
        if not np.all(np.isfinite(st)):
            raise ValueError("texture coordinates must be finite")
        w, h = self.size
        s, t = st[:, 0], st[:, 1]
        if self.wrap == "repeat":  # fract first, as the spec (exact for large coordinates)
            s = s - np.floor(s)
            t = t - np.floor(t)
        u, v = s * w, t * h
        if not self.interpolate:
            i = np.floor(u).astype(np.int64)
            j = np.floor(v).astype(np.int64)
            if self.wrap == "repeat":
                i = np.minimum(i, w - 1)
                j = np.minimum(j, h - 1)
            return self._fetch(i, j)
        u0, v0 = u - 0.5, v - 0.5
        i0 = np.floor(u0).astype(np.int64)
        j0 = np.floor(v0).astype(np.int64)
        a = (u0 - i0)[:, None]
        b = (v0 - j0)[:, None]
        return (
            (1 - a) * (1 - b) * self._fetch(i0, j0)
            + a * (1 - b) * self._fetch(i0 + 1, j0)
            + (1 - a) * b * self._fetch(i0, j0 + 1)
            + a * b * self._fetch(i0 + 1, j0 + 1)
        )


def modulate(lit: NDArray, texel: NDArray) -> NDArray[np.float64]:
    """A lit colour ``(N, 3)`` times the texture colour ``(N, 4)``, as VTK's mapper does.

    ``gl_FragData[0] = gl_FragData[0] * tcolor``: every term of the local colour
    (ambient, diffuse, specular) is scaled by the texel's RGB; the display clamps
    afterwards. The texel's alpha scales the opacity (see :attr:`Texture.opaque`).

    Examples
    --------
    >>> import numpy as np
    >>> from vislight.plots.textures import modulate
    >>> modulate(np.array([[0.5, 1.0, 2.0]]), np.array([[1.0, 0.5, 0.5, 1.0]])).tolist()
    [[0.5, 0.5, 1.0]]
    """
    return lit * texel[:, :3]
