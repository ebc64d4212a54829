"""The light kernel: everything the model needs of one light at many surface points.

For points ``p``, unit normals ``n``, unit view vectors ``v`` and a light, the kernel
gives ``l``, ``d``, the attenuation ``f_att = 1/(a + b d + c d^2)``, the spot factor
``f_spot``, ``n.l`` and the specular factor ``S`` of Phong or of Blinn-Phong with
``k alpha`` (docs/model.md, "The colour of a point" and "Hard cases"): the analogue of
pbrt's ``Light::SampleLi``. Every renderer's numpy path shades through it, and the
light-kind dispatch lives here only (:func:`pack_lights`).

It comes in two forms held equal by ``tests/test_light_kernel.py`` (to 1e-12 on random
inputs and on the hard cases):

- :func:`sample_light`, vectorised float64 numpy: the readable specification;
- :func:`sample_light_compiled`, :func:`light_weights` and :func:`shade_sum`, the same
  arithmetic compiled with numba (``parallel=True``, float64, cached on disk; see
  :func:`compiled`), one pass over the points with no temporaries per light.

Examples
--------
>>> import numpy as np
>>> from vislight import PointLight
>>> from vislight.kernel.specification import sample_light
>>> s = sample_light(PointLight((0, 0, 2), attenuation=(0, 0, 1)), np.zeros((1, 3)),
...                  np.array([[0.0, 0, 1]]), np.array([[0.0, 0, 1]]), shininess=10.0)
>>> float(s.distance[0]), float(s.f_att[0]), float(s.n_dot_l[0]), float(s.specular[0])
(2.0, 0.25, 1.0, 1.0)
"""

from __future__ import annotations

import dataclasses
import os
import threading
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vislight.core.geometry import unit_rows
from vislight.core.lights import AmbientLight, DistantLight, Light, PointLight, SpotLight
from vislight.core.validate import as_finite

__all__ = [
    "DISTANT",
    "KIND_NAMES",
    "POINT",
    "SPOT",
    "TINY",
    "LightSample",
    "compiled",
    "light_weights",
    "pack_lights",
    "sample_light",
    "sample_light_compiled",
    "shade_sum",
    "specular_exponent",
    "surface_frame",
    "surface_inputs",
]

#: Below this length a vector counts as zero (docs/model.md, "Hard cases": zero normal,
#: light at the point, ``v + l = 0``): relative to 1 for unit vectors and to
#: ``max(1, |p|, |q|)`` for distances.
TINY = 1e-12

#: Light kinds in a packed light row (:func:`pack_lights`).
DISTANT, POINT, SPOT = 0.0, 1.0, 2.0
#: A packed row's kind -> the light's ``kind`` name.
KIND_NAMES = {DISTANT: "distant", POINT: "point", SPOT: "spot"}
#: Columns of a packed row: kind; q (point, spot) or l (distant); spot axis u;
#: cos(theta_c); spot exponent e; a, b, c; attenuated (0/1); max(1, |q|_inf).
_NCOL = 14


def specular_exponent(model: str, shininess: float, blinn_scale: float = 4.0) -> float:
    """The exponent of ``S``: ``alpha`` (Phong) or ``k alpha`` (Blinn-Phong, the 4-alpha rule).

    docs/model.md, "The colour of a point": near the mirror direction the angle between
    ``r`` and ``v`` is twice the angle between ``n`` and ``h``, and
    ``cos(2t)^alpha ~ cos(t)^(4 alpha)``; ``k = blinn_scale`` (4 by default, 1 for plain
    Blinn-Phong). The one place this product is formed.

    Examples
    --------
    >>> from vislight.kernel.specification import specular_exponent
    >>> specular_exponent("phong", 10.0), specular_exponent("blinn-phong", 10.0)
    (10.0, 40.0)
    """
    if model == "phong":
        return float(shininess)
    if model == "blinn-phong":
        return float(blinn_scale) * float(shininess)
    raise ValueError(f"model must be one of ('phong', 'blinn-phong'), got {model!r}")


def pack_lights(lights: Sequence[Light]) -> NDArray[np.float64]:
    """The non-ambient lights as rows of numbers: the one light-kind dispatch.

    Returns ``(K, 14)`` float64: kind (0 distant, 1 point, 2 spot), then ``q`` (or
    ``l = -direction`` for a distant light), the spot axis ``u``, ``cos(theta_c)``, the
    spot exponent ``e``, the attenuation ``a, b, c``, whether it is attenuated, and
    ``max(1, |q|)`` (the scale of the ``d = 0`` test). Ambient lights are skipped (they
    have no geometry: docs/model.md, "The colour of a point").

    Examples
    --------
    >>> from vislight import DistantLight, SpotLight
    >>> from vislight.kernel.specification import pack_lights
    >>> pack_lights([DistantLight((0, 0, -1))])[0, :4].tolist()
    [0.0, -0.0, -0.0, 1.0]
    >>> int(pack_lights([SpotLight((0, 0, 1))])[0, 0])
    2
    """
    rows = []
    for light in lights:
        row = np.zeros(_NCOL)
        if isinstance(light, AmbientLight):
            continue
        if isinstance(light, DistantLight):
            row[0] = DISTANT
            row[1:4] = -light.direction  # l = -normalize(w)
        elif isinstance(light, PointLight):
            row[0] = SPOT if isinstance(light, SpotLight) else POINT
            row[1:4] = light.position
            row[9:12] = light.attenuation
            row[12] = 1.0 if light.is_attenuated else 0.0
            row[13] = max(1.0, float(np.abs(light.position).max()))
            if isinstance(light, SpotLight):
                row[4:7] = light.direction
                row[7] = light.cos_cutoff
                row[8] = light.exponent
        else:
            raise TypeError(f"unsupported light {light!r}")
        rows.append(row)
    return np.array(rows).reshape(-1, _NCOL)


def _dot(a: NDArray, b: NDArray) -> NDArray:
    """Row dot products, summed x, y, z in that order (as the compiled form does)."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


@dataclasses.dataclass(frozen=True)
class LightSample:
    """What the model needs of one light at ``N`` points (each array ``(N,)`` or ``(N, 3)``).

    Attributes
    ----------
    l : ndarray, (N, 3)
        Unit vector towards the light (zero where the light is at the point).
    distance : ndarray
        ``d = |q - p|``; ``inf`` for a distant light.
    f_att : ndarray
        ``1/(a + b d + c d^2)`` (1 unattenuated or distant); 0 where the light does not
        reach (``d = 0``).
    f_spot : ndarray
        ``max(u.(-l), 0)^e`` inside a spot's cone, 0 outside; 1 for other lights.
    n_dot_l : ndarray
    reach : ndarray of bool
        The light reaches the point: ``d > 0`` and, for a spot, inside the cone.
    front : ndarray of bool
        ``reach``, a non-zero normal and ``n.l > 0``: where diffuse and specular count.
    specular : ndarray
        ``S``: ``max(r.v, 0)^alpha`` or ``max(n.h, 0)^(k alpha)`` where ``front`` (and
        ``v + l != 0``), 1 there for a zero exponent, else 0.
    point : ndarray, (3,)
        The light's point ``q`` (point and spot lights); for a distant light ``l``, the
        direction to its point at infinity (OpenGL's light position with ``w = 0``).
    distant : bool
        The light is distant: ``point`` is a direction and ``distance`` is ``inf``.
        With ``point`` and ``distance``, what pbrt's ``SampleLi`` gives of the light's
        point: a shadow ray runs from ``p`` along ``l`` for ``distance`` (no end if
        ``distant``); no renderer asks the light's type again.
    """

    l: NDArray[np.float64]  # noqa: E741 - the model's name
    distance: NDArray[np.float64]
    f_att: NDArray[np.float64]
    f_spot: NDArray[np.float64]
    n_dot_l: NDArray[np.float64]
    reach: NDArray[np.bool_]
    front: NDArray[np.bool_]
    specular: NDArray[np.float64]
    point: NDArray[np.float64]
    distant: bool

    @property
    def weight(self) -> NDArray[np.float64]:
        """``f_att f_spot`` where ``front``, else 0: the factor of diffuse and specular."""
        return np.where(self.front, self.f_att * self.f_spot, 0.0)

    @property
    def diffuse(self) -> NDArray[np.float64]:
        """``f_att f_spot max(n.l, 0)`` (0 where not ``front``)."""
        return self.weight * np.maximum(self.n_dot_l, 0.0)


def sample_light(
    light: Light,
    points: NDArray,
    normals: NDArray,
    views: NDArray,
    *,
    shininess: float = 0.0,
    model: str = "phong",
    blinn_scale: float = 4.0,
    dtype: Any = np.float64,
) -> LightSample:
    """The kernel, as vectorised float64 numpy: the readable specification.

    Parameters
    ----------
    light : DistantLight, PointLight or SpotLight
    points : ndarray, (N, 3)
    normals : ndarray, (N, 3)
        Unit normals; zero rows (a zero normal) give ``front = False``.
    views : ndarray, (N, 3) or (3,)
        Unit vectors towards the viewer (one for all points under a parallel projection).
    shininess, model, blinn_scale
        ``alpha``, ``"phong"`` or ``"blinn-phong"``, and ``k``.
    dtype : numpy float type
        The arithmetic: float64 (every renderer), or float32 to see what a shader's
        float32 does with the same inputs (:mod:`vislight.apps.study.precision`).

    Returns
    -------
    LightSample

    Examples
    --------
    >>> import numpy as np
    >>> from vislight import DistantLight
    >>> from vislight.kernel.specification import sample_light
    >>> s = sample_light(DistantLight((0, 0, -1)), np.zeros((2, 3)),
    ...                  np.array([[0.0, 0, 1], [0, 0, -1]]), np.array([0.0, 0, 1]))
    >>> s.front.tolist(), s.n_dot_l.tolist()
    ([True, False], [1.0, -1.0])
    >>> s.distant, s.point.tolist()  # the direction to the light's point at infinity
    (True, [-0.0, -0.0, 1.0])
    """
    (row,) = pack_lights([light])
    kind = row[0]
    row = row.astype(dtype, copy=False)
    p = np.asarray(points, dtype=dtype)
    n = np.asarray(normals, dtype=dtype)
    v = np.broadcast_to(np.asarray(views, dtype=dtype), p.shape)
    npts = p.shape[0]
    expo = specular_exponent(model, shininess, blinn_scale)
    one, zero = np.ones(1, dtype), np.zeros(1, dtype)
    with np.errstate(under="ignore", over="ignore", invalid="ignore", divide="ignore"):
        if kind == DISTANT:
            l_vec = np.broadcast_to(row[1:4], p.shape).copy()
            dist = np.full(npts, np.inf, dtype)
            reach = np.ones(npts, dtype=bool)
            f_att = np.ones(npts, dtype)
            f_spot = np.ones(npts, dtype)
        else:
            to = row[1:4] - p
            dist = np.sqrt(_dot(to, to))
            # d = 0 (below TINY max(1, |p|, |q|)): only the light's ambient row.
            scale = np.maximum(np.abs(p).max(axis=1), row[13])
            reach = dist > TINY * scale
            l_vec = np.zeros_like(p)
            np.divide(to, dist[:, None], out=l_vec, where=reach[:, None])
            f_att = np.where(reach, one, zero)
            if row[12]:
                a, b, c = row[9:12]
                denom = a + b * dist + c * dist * dist  # f_att = 1/(a + b d + c d^2)
                reach &= denom > 0
                f_att = np.zeros(npts, dtype)
                np.divide(one, denom, out=f_att, where=reach)
            if kind == SPOT:
                cos_t = -_dot(l_vec, row[4:7])  # cos(theta) = u.(-l)
                reach &= cos_t >= row[7]
                f_spot = np.zeros(npts, dtype)
                # Inside the cone cos(theta) >= cos(90 deg) = 0; 0 ** 0 = 1.
                f_spot[reach] = np.power(np.maximum(cos_t[reach], 0.0), row[8])
            else:
                f_spot = np.ones(npts, dtype)
        n_dot_l = _dot(n, l_vec)
        n_ok = _dot(n, n) > 0.25  # unit or zero rows
        front = reach & n_ok & (n_dot_l > 0)
        if model == "phong":
            # r = 2 (n.l) n - l, so r.v = 2 (n.l)(n.v) - l.v
            base = np.maximum(2 * n_dot_l * _dot(n, v) - _dot(l_vec, v), zero)
            defined = front
        else:
            h = v + l_vec  # h = normalize(v + l); v + l = 0: S = 0
            h_len = np.sqrt(_dot(h, h))
            defined = front & (h_len > TINY)
            base = np.zeros(npts, dtype)
            np.divide(_dot(n, h), h_len, out=base, where=defined)
            base = np.maximum(base, zero)
        if expo == 0.0:
            spec = np.where(defined, one, zero)  # alpha = 0: S = 1 where n.l > 0
        else:
            spec = np.where(defined, np.power(base, row.dtype.type(expo)), zero)  # underflows
    q, far = row[1:4].copy(), bool(kind == DISTANT)
    return LightSample(l_vec, dist, f_att, f_spot, n_dot_l, reach, front, spec, q, far)


# --- the compiled form (vislight/kernel/compiled.py) -------------------------------------

#: Fewer points x lights than this run on the calling thread (:func:`compiled`).
PARALLEL_MIN = 32768
#: Points per block of the numpy specification in :func:`shade_sum` (bounded temporaries).
BLOCK = 65536
#: Up to this many points x lights, :func:`light_weights` and :func:`shade_sum` evaluate the
#: numpy specification (the same values to 1e-12): small calls (one point in
#: :mod:`vislight.apps.teach`, a test) never pay numba's start (about 0.3-0.5 s per process).
NUMPY_MAX = 4096

_LOCK = threading.Lock()
_COMPILED: dict[str, Any] = {}
#: :func:`compiled`'s entries where they were compiled ahead of time (each runs numba's
#: kernel where it cannot): set by :mod:`vislight.rays.aot` on its import (this wing
#: imports nothing above it).
AHEAD: dict[str, Any] = {}


def compiled() -> dict[str, Any]:
    """The compiled kernels of :mod:`vislight.kernel.compiled` (numba is imported on first use).

    ``"sample"``, ``"weights"`` and ``"shade"`` run over the points in parallel
    (``numba.prange``, the GIL released); ``"weights_serial"`` and ``"shade_serial"`` are
    the same code on the calling thread, for small inputs (below :data:`PARALLEL_MIN`
    point-lights, where waking the worker threads costs more than it saves) and for
    callers that keep threads of their own. Set ``VISLIGHT_NO_NUMBA=1`` to get the numpy
    specification through the same entry points (a debugging aid, slow).
    """
    if not _COMPILED:
        with _LOCK:
            if not _COMPILED and AHEAD:
                _COMPILED.update(AHEAD)
            if not _COMPILED:
                from vislight.kernel import compiled as _light_jit

                _COMPILED.update(
                    sample=_light_jit.sample,
                    sample_serial=_light_jit.sample_serial,
                    weights=_light_jit.weights,
                    weights_serial=_light_jit.weights_serial,
                    shade=_light_jit.shade,
                    shade_serial=_light_jit.shade_serial,
                )
    return _COMPILED


def _no_numba() -> bool:
    return os.environ.get("VISLIGHT_NO_NUMBA", "") not in ("", "0")


def _use_compiled(compiled_form: bool | None, work: int) -> bool:
    if _no_numba() or compiled_form is False:
        return False
    return compiled_form is True or work > NUMPY_MAX


def sample_light_compiled(
    light: Light,
    points: NDArray,
    normals: NDArray,
    views: NDArray,
    *,
    shininess: float = 0.0,
    model: str = "phong",
    blinn_scale: float = 4.0,
    parallel: bool | None = None,
) -> LightSample:
    """:func:`sample_light`, compiled (same arguments, same result to 1e-12).

    ``parallel``: as for :func:`light_weights`.

    Examples
    --------
    >>> import numpy as np
    >>> from vislight import PointLight
    >>> from vislight.kernel.specification import sample_light_compiled
    >>> s = sample_light_compiled(PointLight((0, 0, 2)), np.zeros((1, 3)),
    ...                           np.array([[0.0, 0, 1]]), np.array([0.0, 0, 1]))
    >>> float(s.distance[0]), bool(s.front[0])
    (2.0, True)
    """
    if _no_numba():
        return sample_light(
            light, points, normals, views, shininess=shininess, model=model,
            blinn_scale=blinn_scale,
        )  # fmt: skip
    lp = pack_lights([light])[0]
    p = np.ascontiguousarray(points, dtype=np.float64)
    n = np.ascontiguousarray(normals, dtype=np.float64)
    v = np.ascontiguousarray(np.asarray(views, dtype=np.float64).reshape(-1, 3))
    npts = p.shape[0]
    expo = specular_exponent(model, shininess, blinn_scale)
    L = np.empty((npts, 3))
    D = np.empty(npts)
    F = np.empty(npts)
    R = np.empty((npts, 3))
    reach = np.empty(npts, dtype=np.bool_)
    front = np.empty(npts, dtype=np.bool_)
    par = npts >= PARALLEL_MIN if parallel is None else parallel
    fn = compiled()["sample" if par else "sample_serial"]
    fn(lp, p, n, v, model == "blinn-phong", expo, L, D, F, R, reach, front)
    return LightSample(
        L, D, F, R[:, 0].copy(), R[:, 1].copy(), reach, front, R[:, 2].copy(), lp[1:4].copy(),
        bool(lp[0] == DISTANT),
    )  # fmt: skip


@dataclasses.dataclass
class _Geometry:
    """The surface frame inputs, as the compiled kernels take them."""

    P: NDArray
    N: NDArray
    V: NDArray
    eye_mode: bool
    escale: float
    two_sided: bool
    ff: NDArray


def surface_inputs(
    points: NDArray,
    normals: NDArray,
    eye: NDArray | None,
    views: NDArray | None,
    two_sided: bool,
    front_facing: NDArray | None,
) -> _Geometry:
    """Points, normals and the viewer as the compiled kernels take them: float64 rows,
    the view rows (``views``) or the eye (``eye_mode``, with ``escale = max(1, |eye|)``
    for the ``d = 0`` test), the two-sided flag and the front-facing mask (``uint8``).

    Examples
    --------
    >>> import numpy as np
    >>> g = surface_inputs(np.zeros((2, 3)), np.ones((2, 3)), np.array([0.0, 0, 5]), None,
    ...                    True, None)
    >>> g.eye_mode, g.escale, g.V.shape
    (True, 5.0, (1, 3))
    """
    p = np.ascontiguousarray(points, dtype=np.float64)
    n = np.ascontiguousarray(normals, dtype=np.float64)
    if views is not None:
        v = np.ascontiguousarray(np.asarray(views, dtype=np.float64).reshape(-1, 3))
        eye_mode, escale = False, 1.0
    else:
        e = np.asarray(eye, dtype=np.float64).reshape(1, 3)
        v = np.ascontiguousarray(e)
        eye_mode, escale = True, max(1.0, float(np.abs(e).max()))
    ff = np.zeros(0, np.uint8) if front_facing is None else np.ascontiguousarray(front_facing)
    return _Geometry(p, n, v, eye_mode, escale, bool(two_sided), ff.astype(np.uint8))


def _frame_numpy(g: _Geometry) -> tuple[NDArray, NDArray, NDArray | None]:
    """Unit normals (flipped for two-sided lighting), unit views and the flipped mask."""
    n = unit_rows(g.N, TINY)
    if g.eye_mode:
        v = unit_rows(g.V[0] - g.P, TINY * g.escale)
    else:
        v = unit_rows(np.broadcast_to(g.V, g.P.shape), TINY)
    flip = None
    if g.two_sided:
        flip = (g.ff == 0) if g.ff.shape[0] else (_dot(n, v) < 0)
        n[flip] *= -1.0
    return n, v, flip


def surface_frame(
    points: NDArray,
    normals: NDArray,
    *,
    eye: NDArray | None = None,
    views: NDArray | None = None,
    two_sided: bool = False,
    front_facing: NDArray | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_] | None]:
    """The frame the kernel shades in: unit ``n``, unit ``v`` and where ``n`` was flipped.

    docs/model.md, "Notation" and "Hard cases": ``n`` normalised (a zero normal stays
    zero); ``v = normalize(eye - p)`` (zero where the eye is at the point) or the given
    ``views`` normalised; with ``two_sided``, ``n`` turned towards the viewer on back
    faces (``front_facing`` False, else ``n.v < 0``). The same rules as the compiled
    passes of :func:`light_weights` and :func:`shade_sum`; for :func:`sample_light`.

    Examples
    --------
    >>> import numpy as np
    >>> from vislight.kernel.specification import surface_frame
    >>> n, v, flip = surface_frame(np.zeros((1, 3)), np.array([[0.0, 0, -2]]),
    ...                            eye=np.array([0.0, 0, 5]), two_sided=True)
    >>> (n + 0.0).tolist(), v.tolist(), flip.tolist()
    ([[0.0, 0.0, 1.0]], [[0.0, 0.0, 1.0]], [True])
    """
    return _frame_numpy(surface_inputs(points, normals, eye, views, two_sided, front_facing))


def _vis_array(visibility: Sequence[NDArray | None] | None, k: int, npts: int) -> NDArray:
    if visibility is None or all(x is None for x in visibility):
        return np.ones((k, 1))
    out = np.ones((k, npts))
    for i, x in enumerate(visibility):
        if x is not None:
            out[i] = x
    return out


def light_weights(
    points: NDArray,
    normals: NDArray,
    lights: Sequence[Light],
    *,
    eye: NDArray | None = None,
    views: NDArray | None = None,
    shininess: float = 0.0,
    model: str = "phong",
    blinn_scale: float = 4.0,
    two_sided: bool = False,
    front_facing: NDArray | None = None,
    visibility: Sequence[NDArray | None] | None = None,
    compiled_form: bool | None = None,
    parallel: bool | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Per point and non-ambient light: ``f_att f_spot V max(n.l, 0)`` and ``f_att f_spot V S``.

    The frame first (docs/model.md, "The colour of a point" and "Hard cases"):
    ``n`` normalised (a zero normal stays zero), ``v = normalize(eye - p)`` or the given
    ``views`` normalised (one row for all points, or one per point), and with
    ``two_sided`` ``n`` flipped on back faces (``front_facing`` False, else
    ``n.v < 0``). ``visibility`` is one ``(N,)`` shadow factor or ``None`` per
    non-ambient light. Returns two ``(N, K)`` arrays.

    ``compiled_form``: ``True`` the compiled kernel, ``False`` :func:`sample_light` (the
    specification), ``None`` the compiled kernel above :data:`NUMPY_MAX` points x lights.
    ``parallel``: ``False`` runs the compiled kernel on the calling thread (for callers
    with threads of their own), ``None`` in parallel from :data:`PARALLEL_MIN` on.

    Examples
    --------
    >>> import numpy as np
    >>> from vislight import PointLight
    >>> from vislight.kernel.specification import light_weights
    >>> wd, ws = light_weights(np.zeros((1, 3)), np.array([[0.0, 0, 1]]),
    ...                        [PointLight((0, 0, 2))], eye=np.array([0.0, 0, 5]))
    >>> wd.tolist(), ws.tolist()
    ([[1.0]], [[1.0]])
    """
    g = surface_inputs(points, normals, eye, views, two_sided, front_facing)
    lp = pack_lights(lights)
    npts, k = g.P.shape[0], lp.shape[0]
    vis = _vis_array(visibility, k, npts)
    expo = specular_exponent(model, shininess, blinn_scale)
    if not _use_compiled(compiled_form, npts * k):
        n, v, _ = _frame_numpy(g)
        wd = np.zeros((npts, k))
        ws = np.zeros((npts, k))
        kept = [x for x in lights if not isinstance(x, AmbientLight)]
        for j, light in enumerate(kept):
            s = sample_light(
                light, g.P, n, v, shininess=shininess, model=model, blinn_scale=blinn_scale
            )
            w = s.weight * (vis[j] if vis.shape[1] > 1 else vis[j, 0])
            wd[:, j] = w * s.n_dot_l
            ws[:, j] = w * s.specular
        wd[wd < 0] = 0.0  # -0.0 where not front
        return wd, ws
    wd = np.empty((npts, k))
    ws = np.empty((npts, k))
    par = npts * max(k, 1) >= PARALLEL_MIN if parallel is None else parallel
    fn = compiled()["weights" if par else "weights_serial"]
    fn(g.P, g.N, g.V, g.eye_mode, g.escale, g.two_sided, g.ff, lp,
       model == "blinn-phong", expo, vis, wd, ws)  # fmt: skip
    return wd, ws


def shade_sum(
    points: NDArray,
    normals: NDArray,
    lights: Sequence[Light],
    *,
    ambient: NDArray,
    diffuse: NDArray,
    specular: NDArray,
    shininess: float,
    tint: NDArray | None = None,
    eye: NDArray | None = None,
    views: NDArray | None = None,
    model: str = "phong",
    blinn_scale: float = 4.0,
    two_sided: bool = False,
    front_facing: NDArray | None = None,
    visibility: Sequence[NDArray | None] | None = None,
    out: NDArray | None = None,
    compiled_form: bool | None = None,
    parallel: bool | None = None,
    check_inputs: bool = False,
) -> NDArray[np.float64]:
    """The colour ``I`` (docs/model.md, "The colour of a point") in one compiled pass.

    ``ambient``, ``diffuse``, ``specular``: the material rows ``R_a``, ``R_d``, ``R_s``
    (3,); ``tint`` ``(N, 3)``: scalar-mapped colours multiplying ``R_a`` and ``R_d``
    (pass the coefficients as rows then, as VTK does). The ambient rows of every light,
    ambient lights included, are summed (never attenuated); the other arguments are
    those of :func:`light_weights`. Returns ``(N, 3)`` linear RGB (into ``out`` if
    given); a sum past float64's range saturates at its largest value (docs/model.md,
    "Hard cases"). The compiled pass needs no memory beyond its inputs and output; the
    numpy specification (small inputs, ``compiled_form=False`` or ``VISLIGHT_NO_NUMBA=1``)
    runs in blocks of :data:`BLOCK` points, so that its temporaries stay bounded.

    ``check_inputs``: raise a ``ValueError`` naming the field and the value if
    ``points`` or ``normals`` hold a NaN or an infinity (that of
    :func:`vislight.core.validate.as_finite`) or ``tint`` a value outside [0, 1]. The
    compiled pass counts such points as it reads them: the checks cost no pass of
    their own.

    Examples
    --------
    >>> import numpy as np
    >>> from vislight import AmbientLight, PointLight
    >>> from vislight.kernel.specification import shade_sum
    >>> shade_sum(np.zeros((1, 3)), np.array([[0.0, 0, 1]]),
    ...           [AmbientLight(0.5), PointLight((0, 0, 2))], eye=np.array([0.0, 0, 5]),
    ...           ambient=np.full(3, 0.2), diffuse=np.full(3, 0.5),
    ...           specular=np.full(3, 0.25), shininess=8.0).tolist()
    [[0.85, 0.85, 0.85]]
    """
    g = surface_inputs(points, normals, eye, views, two_sided, front_facing)
    kept = [x for x in lights if not isinstance(x, AmbientLight)]
    lp = pack_lights(kept)
    npts, k = g.P.shape[0], lp.shape[0]
    la = np.zeros(3)
    for light in lights:
        la = la + light.matrix[0]
    ld = np.array([x.matrix[1] for x in kept]).reshape(-1, 3)
    ls = np.array([x.matrix[2] for x in kept]).reshape(-1, 3)
    t = np.ones((1, 3)) if tint is None else np.ascontiguousarray(tint, dtype=np.float64)
    amb = np.asarray(ambient, dtype=np.float64)
    dif = np.asarray(diffuse, dtype=np.float64)
    spe = np.asarray(specular, dtype=np.float64)
    if out is None:
        out = np.empty((npts, 3))
    vis = _vis_array(visibility, k, npts)
    if not _use_compiled(compiled_form, npts * k):
        if check_inputs:
            _check_inputs(points, normals, t)
        for a in range(0, npts, BLOCK):
            b = min(a + BLOCK, npts)
            wd, ws = light_weights(
                g.P[a:b], g.N[a:b], kept, eye=eye,
                views=None if views is None else (g.V if g.V.shape[0] == 1 else g.V[a:b]),
                shininess=shininess, model=model, blinn_scale=blinn_scale,
                two_sided=two_sided, front_facing=None if front_facing is None else g.ff[a:b] > 0,
                visibility=[np.broadcast_to(x, (npts,))[a:b] for x in vis],
                compiled_form=False,
            )  # fmt: skip
            tb = t if t.shape[0] == 1 else t[a:b]
            out[a:b] = amb * tb * la + (dif * tb) * (wd @ ld) + ws @ (spe * ls)
        return np.minimum(out, np.finfo(np.float64).max, out=out)
    expo = specular_exponent(model, shininess, blinn_scale)
    par = npts * max(k, 1) >= PARALLEL_MIN if parallel is None else parallel
    fn = compiled()["shade" if par else "shade_serial"]
    bad = fn(g.P, g.N, g.V, g.eye_mode, g.escale, g.two_sided, g.ff, lp,
             model == "blinn-phong", expo, vis, t, amb, dif, spe, la, ld, ls, out)  # fmt: skip
    if bad and check_inputs:
        _check_inputs(points, normals, t)
    return out


def _check_inputs(points: NDArray, normals: NDArray, tint: NDArray) -> None:
    """The checks of ``shade_sum(check_inputs=True)``, one by one (the first error raised)."""
    as_finite(points, "points")
    as_finite(normals, "normals")
    ok = (tint >= 0.0) & (tint <= 1.0)
    if not np.all(ok):
        bad = tint[~ok][0]
        raise ValueError(f"tint must be in [0, 1] (a colour), got {float(bad)!r}")
