"""The reference lighting model: docs/model.md as vectorised float64 numpy.

Every renderer of vislight is tested against :func:`shade`. The arrays are
kept as structures of arrays, ``(3, N)``, internally (faster than ``(N, 3)``
row sums; see ``MEASURED.md``) and exchanged as ``(N, 3)``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import as_finite, as_scalar, as_vec3
from .lights import AmbientLight, DistantLight, Light, PointLight, SpotLight
from .materials import Material

__all__ = ["MODELS", "Terms", "shade", "shade_terms", "check_model", "check_lights"]

#: The specular models (docs/model.md, "The colour of a point").
MODELS = ("phong", "blinn-phong")

#: Below this length a vector counts as zero (docs/model.md, "Hard cases": zero normal,
#: light at the point, ``v + l = 0``). Lengths are relative to 1 for unit
#: vectors and relative to the coordinates for distances.
_TINY = 1e-12


def check_model(model: str) -> str:
    """Validate a specular model name (``"phong"`` or ``"blinn-phong"``)."""
    if not isinstance(model, str) or model.lower() not in MODELS:
        raise ValueError(f"model must be one of {MODELS}, got {model!r}")
    return model.lower()


def check_lights(lights: Light | Iterable[Light]) -> tuple[Light, ...]:
    """Validate a light or a sequence of lights; returns a tuple."""
    if isinstance(lights, Light):
        return (lights,)
    if isinstance(lights, str | bytes) or not isinstance(lights, Iterable):
        raise TypeError(f"lights must be a Light or a sequence of Lights, got {lights!r}")
    out = tuple(lights)
    for i, light in enumerate(out):
        if not isinstance(light, Light):
            raise TypeError(f"lights[{i}] must be a vislight Light, got {light!r}")
    return out


def _normalize(v: NDArray, eps: float = _TINY) -> tuple[NDArray, NDArray]:
    """Normalise columns of a ``(3, N)`` array; zero (below ``eps``) stays zero.

    Returns the unit vectors and the boolean mask of the non-zero ones.
    """
    norm = np.sqrt(np.einsum("ij,ij->j", v, v))
    ok = norm > eps
    out = np.zeros_like(v)
    np.divide(v, norm, out=out, where=ok)
    return out, ok


def _dot(a: NDArray, b: NDArray) -> NDArray:
    if a.ndim == 1:
        return np.einsum("i,ij->j", a, b)
    return np.einsum("ij,ij->j", a, b)


@dataclasses.dataclass(frozen=True)
class Terms:
    """The terms of the sum at each point, kept apart (each ``(N, 3)``).

    The sum is docs/model.md, "The colour of a point".

    Attributes
    ----------
    global_ambient : ndarray
        ``R_a * I_a`` from the :class:`AmbientLight` s.
    ambient, diffuse, specular : list of ndarray
        One entry per non-ambient light, in the order given: ``R_a * L_a``,
        ``f_att f_spot R_d L_d max(n.l, 0)`` and ``f_att f_spot R_s L_s S``.
    lights : tuple of Light
        The non-ambient lights the lists refer to.
    """

    global_ambient: NDArray[np.float64]
    ambient: list[NDArray[np.float64]]
    diffuse: list[NDArray[np.float64]]
    specular: list[NDArray[np.float64]]
    lights: tuple[Light, ...]

    def total(self) -> NDArray[np.float64]:
        """The colour ``I``: the sum of every term (linear, unclamped)."""
        out = self.global_ambient.copy()
        for a, d, s in zip(self.ambient, self.diffuse, self.specular, strict=True):
            out += a + d + s
        return out


def shade_terms(
    points: ArrayLike,
    normals: ArrayLike,
    eye: ArrayLike | None,
    lights: Light | Sequence[Light],
    material: Material,
    *,
    model: str = "phong",
    blinn_scale: float = 4.0,
    two_sided: bool = False,
    view_direction: ArrayLike | None = None,
    colors: ArrayLike | None = None,
    visibility: Sequence[ArrayLike | None] | None = None,
    front_facing: ArrayLike | None = None,
) -> Terms:
    """Evaluate the local model at each point and return the terms one by one.

    The model is docs/model.md, "The colour of a point".

    Same arguments as :func:`shade`.

    Examples
    --------
    >>> import numpy as np
    >>> from vislight import PointLight, Material, shade_terms
    >>> t = shade_terms([[0, 0, 0]], [[0, 0, 1]], (0, 0, 5), [PointLight((0, 0, 5))], Material())
    >>> np.round(t.diffuse[0], 3).tolist()
    [[0.7, 0.7, 0.7]]
    """
    model = check_model(model)
    lights = check_lights(lights)
    if not isinstance(material, Material):
        raise TypeError(f"material must be a vislight Material, got {material!r}")
    k = as_scalar(blinn_scale, "blinn_scale", minimum=0.0, exclusive_minimum=True)
    p = as_finite(points, "points")
    n_raw = as_finite(normals, "normals")
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (N, 3), got shape {p.shape}")
    if n_raw.shape != p.shape:
        raise ValueError(
            f"normals must have the shape of points {p.shape}, got shape {n_raw.shape}"
        )
    npts = p.shape[0]
    P = p.T  # (3, N)

    # v: towards the viewer (docs/model.md, "Notation"); constant for parallel projection.
    if view_direction is not None:
        vd = as_vec3(view_direction, "view_direction")
        if not np.linalg.norm(vd) > 0:
            raise ValueError(f"view_direction must be non-zero, got {tuple(vd)}")
        V = np.repeat((-vd / np.linalg.norm(vd))[:, None], npts, axis=1)
    else:
        if eye is None:
            raise ValueError("eye must be given (or view_direction for a parallel projection)")
        e = as_vec3(eye, "eye")
        scale = max(1.0, float(np.abs(e).max()))
        V, _ = _normalize(e[:, None] - P, _TINY * scale)

    # n: unit normal; a zero normal stays zero, so only ambient terms survive.
    N, n_ok = _normalize(n_raw.T)
    if two_sided:
        # Back face: flip n towards the viewer (docs/model.md, "Hard cases"). A face's side is its
        # geometric orientation when known (front_facing, as gl_FrontFacing); without faces
        # the pointwise rule n.v < 0 stands in for it. They differ only at silhouettes.
        if front_facing is not None:
            ff = np.asarray(front_facing)
            if ff.shape != (npts,) or ff.dtype != np.bool_:
                raise ValueError(
                    f"front_facing must be a boolean array of shape ({npts},), "
                    f"got {ff.dtype} of shape {ff.shape}"
                )
            flip = ~ff
        else:
            flip = _dot(N, V) < 0
        N[:, flip] *= -1.0

    if colors is not None:
        ra_pts, rd_pts = material.with_colors(colors)
        if ra_pts.shape != p.shape:
            raise ValueError(f"colors must have shape {p.shape}, got {ra_pts.shape}")
        Ra, Rd = ra_pts.T, rd_pts.T
    else:
        Ra, Rd = material.ambient[:, None], material.diffuse[:, None]
    Rs = material.specular[:, None]
    alpha = material.shininess

    if visibility is not None and len(visibility) != len(lights):
        raise ValueError(
            f"visibility must have one entry per light ({len(lights)}), got {len(visibility)}"
        )

    for i, light in enumerate(lights):
        if getattr(light, "frame", "world") != "world":
            raise ValueError(
                f"lights[{i}] has frame={light.frame!r}: place it at a camera first with "
                "vl.resolve_lights(lights, camera) (docs/model.md, lights in the camera's frame)"
            )

    zeros = np.zeros((3, npts))
    g_amb = zeros.copy()
    amb, dif, spe, kept = [], [], [], []
    with np.errstate(under="ignore", over="ignore", invalid="ignore", divide="ignore"):
        for i, light in enumerate(lights):
            L = light.matrix
            if isinstance(light, AmbientLight):
                g_amb += Ra * L[0][:, None]  # global ambient: R_a * I_a
                continue
            kept.append(light)
            amb.append((Ra * L[0][:, None] * np.ones((1, npts))).T)  # never attenuated

            if isinstance(light, DistantLight):
                l_vec = np.repeat(-light.direction[:, None], npts, axis=1)
                lit = np.ones(npts, dtype=bool)
                f = np.ones(npts)
            elif isinstance(light, PointLight):
                to_light = light.position[:, None] - P
                d = np.sqrt(np.einsum("ij,ij->j", to_light, to_light))
                scale = np.maximum(1.0, np.maximum(np.abs(P).max(0), np.abs(light.position).max()))
                lit = d > _TINY * scale  # d = 0: only the ambient terms of this light
                l_vec = np.zeros_like(P)
                np.divide(to_light, d, out=l_vec, where=lit)
                a, b, c = light.attenuation
                f = np.ones(npts)
                if light.is_attenuated:
                    denom = a + b * d + c * d * d
                    lit &= denom > 0
                    np.divide(1.0, denom, out=f, where=lit)
                if isinstance(light, SpotLight):
                    cos_t = -_dot(light.direction, l_vec)  # u . (-l)
                    inside = lit & (cos_t >= light.cos_cutoff)
                    f_spot = np.zeros(npts)
                    # cos_t >= cos(90 deg) = 0 inside; 0 ** 0 = 1 by definition.
                    f_spot[inside] = np.power(np.maximum(cos_t[inside], 0.0), light.exponent)
                    f = f * f_spot
            else:  # pragma: no cover - check_lights admits only these
                raise TypeError(f"unsupported light {light!r}")

            ndotl = _dot(N, l_vec)
            front = lit & n_ok & (ndotl > 0)
            w = np.where(front, f, 0.0)
            if visibility is not None and visibility[i] is not None:
                vis = as_finite(visibility[i], f"visibility[{i}]")
                if vis.shape != (npts,):
                    raise ValueError(f"visibility[{i}] must have shape ({npts},), got {vis.shape}")
                w = w * light.shadow_factor(vis)  # 1 - s (1 - V): docs/model.md "Shadows"
            dif.append((Rd * L[1][:, None] * (w * np.maximum(ndotl, 0.0))).T)

            if not (material.has_specular and np.any(L[2] > 0)):
                spe.append(zeros.T.copy())
                continue
            if model == "phong":
                R = 2.0 * ndotl * N - l_vec  # r = 2 (n.l) n - l
                base = np.maximum(_dot(R, V), 0.0)
                expo = alpha
                defined = front
            else:
                H, h_ok = _normalize(V + l_vec)  # v + l = 0: S = 0
                base = np.maximum(_dot(N, H), 0.0)
                expo = k * alpha
                defined = front & h_ok
            if expo == 0.0:
                S = np.where(defined, 1.0, 0.0)  # alpha = 0: S = 1 where n.l > 0
            else:
                S = np.where(defined, np.power(base, expo), 0.0)  # underflows to 0
            spe.append((Rs * L[2][:, None] * (w * S)).T)

    return Terms(g_amb.T, amb, dif, spe, tuple(kept))


def shade(
    points: ArrayLike,
    normals: ArrayLike,
    eye: ArrayLike | None,
    lights: Light | Sequence[Light],
    material: Material,
    *,
    model: str = "phong",
    blinn_scale: float = 4.0,
    two_sided: bool = False,
    view_direction: ArrayLike | None = None,
    colors: ArrayLike | None = None,
    visibility: Sequence[ArrayLike | None] | None = None,
    front_facing: ArrayLike | None = None,
) -> NDArray[np.float64]:
    """The colour of each point under the local model (linear, unclamped).

    The model is docs/model.md, "The colour of a point".

    Parameters
    ----------
    points, normals : array_like, shape (N, 3)
        Surface points ``p`` and normals ``n`` (normalised here; a zero normal
        gives only the ambient terms).
    eye : array_like, shape (3,)
        Centre of projection; ``v = normalize(eye - p)``.
    lights : Light or sequence of Light
        :class:`AmbientLight` entries form the global ambient ``I_a``.
    material : Material
    model : {"phong", "blinn-phong"}
        Phong ``S = max(r.v, 0)^alpha`` or Blinn-Phong ``S = max(n.h, 0)^(k alpha)``.
    blinn_scale : float
        ``k`` of the halfway rule (4 by default, 1 for plain Blinn-Phong).
    two_sided : bool
        Flip back-facing normals towards the viewer.
    view_direction : array_like, optional
        For a parallel projection: the direction the camera looks; ``v`` is its
        opposite at every point and ``eye`` is ignored.
    colors : array_like, shape (N, 3), optional
        Scalar-mapped colours replacing the material colour of the ambient and
        diffuse rows (coefficients kept), as VTK does.
    visibility : sequence, optional
        Per-light visibility ``V`` in [0, 1] (docs/model.md, "Shadows"): one ``(N,)``
        array or ``None`` per light; the light's diffuse and specular terms are
        multiplied by ``1 - s (1 - V)``, ``s`` its ``shadow_strength``.
    front_facing : array_like of bool, shape (N,), optional
        With ``two_sided``: whether each point's face is front-facing (as
        ``gl_FrontFacing``); back faces get ``-n``. Without it, ``n.v < 0`` decides.

    Returns
    -------
    ndarray, shape (N, 3)
        Linear RGB, float64, never NaN or Inf for finite input.

    Examples
    --------
    >>> from vislight import PointLight, Material, shade
    >>> shade([[0, 0, 0]], [[0, 0, 1]], (0, 0, 5), PointLight((0, 0, 5)), Material()).tolist()
    [[1.0, 1.0, 1.0]]
    """
    return shade_terms(
        points, normals, eye, lights, material, model=model, blinn_scale=blinn_scale,
        two_sided=two_sided, view_direction=view_direction, colors=colors,
        visibility=visibility, front_facing=front_facing,
    ).total()  # fmt: skip
