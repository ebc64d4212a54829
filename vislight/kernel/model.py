"""The reference lighting model: docs/model.md's local model at given points.

Every renderer of vislight is tested against :func:`shade`. The per-light geometry
(``l``, ``d``, ``f_att``, ``f_spot``, ``n.l``, ``S``) is the light kernel's
(:mod:`vislight.kernel.specification`: a numpy specification and its compiled form, held
equal); this module validates the inputs and assembles the terms. :func:`shade` runs
in one compiled pass over the points (no temporaries per light: 10M points take the
memory of their inputs and output); :func:`shade_terms` keeps the terms apart.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vislight.core.diagnostics import plain
from vislight.core.lights import AmbientLight, Light
from vislight.core.materials import Material
from vislight.core.validate import as_scalar, as_vec3, check_shade_arguments
from vislight.kernel.specification import light_weights, shade_sum

__all__ = ["MODELS", "Terms", "shade", "shade_terms", "check_model", "check_lights"]

#: The specular models (docs/model.md, "The colour of a point").
MODELS = ("phong", "blinn-phong")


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
        with np.errstate(over="ignore"):
            for a, d, s in zip(self.ambient, self.diffuse, self.specular, strict=True):
                out += a + d + s
        # A sum past float64's range saturates at its largest value (docs/model.md,
        # "Hard cases"): finite, and white once displayed.
        return np.minimum(out, np.finfo(np.float64).max, out=out)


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
    model, lights, k, p, n_raw, two_sided, visibility = _check(
        points, normals, lights, material, model, blinn_scale, two_sided, visibility
    )
    g = _inputs(p, eye, view_direction, material, colors, visibility, front_facing, lights)
    kept = tuple(x for x in lights if not isinstance(x, AmbientLight))
    wd, ws = light_weights(
        p, n_raw, kept, eye=g.eye, views=g.views, shininess=material.shininess, model=model,
        blinn_scale=k, two_sided=two_sided, front_facing=g.front_facing,
        visibility=g.visibility,
    )  # fmt: skip
    ra, rd, rs = g.ra, g.rd, material.specular
    npts = p.shape[0]
    g_amb = np.zeros((npts, 3))
    for light in lights:
        if isinstance(light, AmbientLight):
            g_amb += ra * light.matrix[0]  # global ambient: R_a * I_a
    amb, dif, spe = [], [], []
    for j, light in enumerate(kept):
        L = light.matrix
        amb.append(np.broadcast_to(ra * L[0], (npts, 3)).copy())  # never attenuated
        dif.append(wd[:, j, None] * (rd * L[1]))  # f_att f_spot V R_d L_d max(n.l, 0)
        spe.append(ws[:, j, None] * (rs * L[2]))  # f_att f_spot V R_s L_s S
    return Terms(g_amb, amb, dif, spe, kept)


def _check(
    points, normals, lights, material, model, blinn_scale, two_sided, visibility, defer=False
):
    model = check_model(model)
    lights = check_lights(lights)
    if not isinstance(material, Material):
        raise TypeError(f"material must be a vislight Material, got {material!r}")
    k = as_scalar(blinn_scale, "blinn_scale", minimum=0.0, exclusive_minimum=True)
    # Shapes, finiteness (``defer``: that of float64 points and normals is left to the
    # kernel's pass), real values, two_sided a bool, visibility in [0, 1].
    p, n_raw, two_sided, visibility = check_shade_arguments(
        points, normals, two_sided, visibility, defer_finite=defer
    )  # the light kernel normalises n robustly in its own pass
    return model, lights, k, p, n_raw, two_sided, visibility


@dataclasses.dataclass
class _Inputs:
    """Validated inputs of :func:`shade_terms` and :func:`shade`, as the kernel takes them."""

    eye: NDArray | None
    views: NDArray | None
    front_facing: NDArray | None
    visibility: list | None
    ra: NDArray | None
    rd: NDArray | None
    tint: NDArray | None
    amb_row: NDArray
    dif_row: NDArray


def _inputs(
    p, eye, view_direction, material, colors, visibility, front_facing, lights, defer=False
):
    npts = p.shape[0]
    for i, light in enumerate(lights):
        if getattr(light, "frame", "world") != "world":
            raise ValueError(
                f"lights[{i}] has frame={light.frame!r}: place it at a camera first with "
                "vl.resolve_lights(lights, camera) (docs/model.md, lights in the camera's frame)"
            )
    # v: towards the viewer (docs/model.md, "Notation"); constant for parallel projection.
    e = views = None
    if view_direction is not None:
        vd = as_vec3(view_direction, "view_direction")
        if not np.linalg.norm(vd) > 0:
            raise ValueError(f"view_direction must be non-zero, got {plain(vd)}")
        views = -vd / np.linalg.norm(vd)
    else:
        if eye is None:
            raise ValueError("eye must be given (or view_direction for a parallel projection)")
        e = as_vec3(eye, "eye")
    ff = None
    if front_facing is not None:
        # A face's side is its geometric orientation when known (as gl_FrontFacing);
        # without faces the pointwise rule n.v < 0 stands in for it (docs/model.md,
        # "Hard cases"). They differ only at silhouettes.
        ff = np.asarray(front_facing)
        if ff.shape != (npts,) or ff.dtype != np.bool_:
            raise ValueError(
                f"front_facing must be a boolean array of shape ({npts},), "
                f"got {ff.dtype} of shape {ff.shape}"
            )
    tint = None
    if colors is not None and defer and _float_rows(colors, p.shape):
        # Scalar colours for shade: their range, [0, 1], is checked in the kernel's pass.
        ra = rd = None  # (shade_terms' per-point rows: not needed)
        tint = colors
        amb_row = np.full(3, material.ambient_coefficient)
        dif_row = np.full(3, material.diffuse_coefficient)
    elif colors is not None:
        ra_pts, rd_pts = material.with_colors(colors)
        if ra_pts.shape != p.shape:
            raise ValueError(f"colors must have shape {p.shape}, got {ra_pts.shape}")
        ra, rd = ra_pts, rd_pts
        tint = np.asarray(colors, dtype=np.float64)
        amb_row = np.full(3, material.ambient_coefficient)
        dif_row = np.full(3, material.diffuse_coefficient)
    else:
        ra, rd = material.ambient, material.diffuse
        amb_row, dif_row = ra, rd
    vis = None
    if visibility is not None:
        if len(visibility) != len(lights):
            raise ValueError(
                f"visibility must have one entry per light ({len(lights)}), got {len(visibility)}"
            )
        vis = []  # each entry checked (finite, (N,), in [0, 1]) by check_shade_arguments
        for light, x in zip(lights, visibility, strict=True):
            if not isinstance(light, AmbientLight):
                # 1 - s (1 - V): docs/model.md "Shadows"
                vis.append(None if x is None else light.shadow_factor(x))
    return _Inputs(e, views, ff, vis, ra, rd, tint, amb_row, dif_row)


def _float_rows(x, shape) -> bool:
    return isinstance(x, np.ndarray) and x.dtype == np.float64 and x.shape == shape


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
    args = (points, normals, lights, material, model, blinn_scale, two_sided, visibility)
    try:
        # The O(N) checks of float64 arrays (points and normals finite, colours in
        # [0, 1]) are made in the kernel's own pass over them, not in passes of their own.
        model, lights, k, p, n_raw, two_sided, vis = _check(*args, defer=True)
        g = _inputs(p, eye, view_direction, material, colors, vis, front_facing, lights, True)
        with np.errstate(over="ignore"):  # saturated in shade_sum
            # A sum past float64's range saturates at its largest value (docs/model.md,
            # "Hard cases"): finite, and white once displayed.
            return shade_sum(
                p, n_raw, lights, ambient=g.amb_row, diffuse=g.dif_row,
                specular=material.specular, shininess=material.shininess, tint=g.tint,
                eye=g.eye, views=g.views, model=model, blinn_scale=k, two_sided=two_sided,
                front_facing=g.front_facing, visibility=g.visibility, check_inputs=True,
            )  # fmt: skip
    except (TypeError, ValueError):
        # Bad input: every check again, none deferred, in the documented order: the
        # first error and its message are those of the checks made one by one.
        try:
            model, lights, k, p, n_raw, two_sided, vis = _check(*args)
            _inputs(p, eye, view_direction, material, colors, vis, front_facing, lights)
        except (TypeError, ValueError) as first:
            raise first from None  # its traceback alone, not the deferred check's too
        raise
