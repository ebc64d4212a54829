"""The vectors of one surface point: ``n, l, v, r, h``, every dot product, each term.

:func:`point_vectors` gives them for one light; :func:`term_bars` draws each term of the
sum (ambient, diffuse, specular, per light) as a stacked bar.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vislight.core.geometry import unit_rows
from vislight.core.lights import AmbientLight, Light, PointLight, SpotLight
from vislight.core.materials import Material
from vislight.core.validate import as_finite, as_vec3
from vislight.kernel.model import check_lights, check_model, shade_terms
from vislight.kernel.specification import sample_light, surface_frame

__all__ = [
    "TERM_COLORS",
    "VECTOR_COLORS",
    "PointVectors",
    "point_vectors",
    "term_bars",
]

#: Arrow colours of the five vectors (floats: PyVista reads int tuples as 0-255).
VECTOR_COLORS: dict[str, tuple[float, float, float]] = {
    "n": (0.12, 0.35, 0.85),
    "l": (0.95, 0.55, 0.05),
    "v": (0.10, 0.62, 0.25),
    "r": (0.85, 0.12, 0.15),
    "h": (0.55, 0.20, 0.75),
}

#: Colours of the three terms in :func:`term_bars`.
TERM_COLORS = {"ambient": "#7f8fa6", "diffuse": "#e1812c", "specular": "#f2d33c"}


@dataclasses.dataclass(frozen=True)
class PointVectors:
    """The vectors and factors of docs/model.md at one surface point for one light.

    Attributes
    ----------
    point, n, l, v, r, h : ndarray, shape (3,)
        ``n`` the unit normal, ``l`` towards the light, ``v`` towards the
        viewer, ``r = 2 (n.l) n - l``, ``h = normalize(v + l)``. A vector
        docs/model.md leaves undefined (zero normal, light at the point, ``v + l = 0``)
        is zero.
    n_dot_l, r_dot_v, n_dot_h, u_dot_minus_l : float
        The dot products (``u_dot_minus_l`` is ``cos(theta)`` of a spotlight, else NaN).
    distance : float
        ``d = |q - p|`` (``inf`` for a distant light).
    f_att, f_spot : float
        ``1/(a + b d + c d^2)`` and ``cos(theta)^e`` inside the cone (else 0).
    light : Light
    """

    point: NDArray[np.float64]
    n: NDArray[np.float64]
    l: NDArray[np.float64]  # noqa: E741 - the name in docs/model.md, "Notation"
    v: NDArray[np.float64]
    r: NDArray[np.float64]
    h: NDArray[np.float64]
    n_dot_l: float
    r_dot_v: float
    n_dot_h: float
    u_dot_minus_l: float
    distance: float
    f_att: float
    f_spot: float
    light: Light

    def specular_factor(
        self, shininess: float, model: str = "phong", blinn_scale: float = 4.0
    ) -> float:
        """``S``: ``max(r.v, 0)^alpha`` or ``max(n.h, 0)^(k alpha)``.

        docs/model.md, "The colour of a point".

        0 where ``n.l <= 0`` and where ``v + l = 0`` (Blinn-Phong); 1 for a zero exponent.
        """
        model = check_model(model)
        s = sample_light(self.light, self.point[None], self.n[None], self.v[None],
                         shininess=shininess, model=model, blinn_scale=blinn_scale)  # fmt: skip
        return float(s.specular[0])

    def dots(self) -> dict[str, float]:
        """The dot products and factors, by name (for printing)."""
        out = {"n.l": self.n_dot_l, "r.v": self.r_dot_v, "n.h": self.n_dot_h}
        if isinstance(self.light, SpotLight):
            out["u.(-l)"] = self.u_dot_minus_l
        if isinstance(self.light, PointLight):
            out["d"] = self.distance
            out["f_att"] = self.f_att
        if isinstance(self.light, SpotLight):
            out["f_spot"] = self.f_spot
        return out

    def vectors(self) -> dict[str, NDArray[np.float64]]:
        """``{"n": n, "l": l, "v": v, "r": r, "h": h}`` (for :func:`add_vectors`)."""
        return {"n": self.n, "l": self.l, "v": self.v, "r": self.r, "h": self.h}

    def text(self, digits: int = 3) -> str:
        """One line per quantity, e.g. ``"n.l = 0.707"``."""
        return "\n".join(f"{k} = {val:.{digits}f}" for k, val in self.dots().items())


def point_vectors(
    point: ArrayLike,
    normal: ArrayLike,
    eye: ArrayLike,
    light: Light,
    *,
    two_sided: bool = False,
) -> PointVectors:
    """``n, l, v, r, h`` and every dot product of docs/model.md at one point, for one light.

    Parameters
    ----------
    point, normal, eye : array_like, shape (3,)
        ``p``, the surface normal (normalised here) and the centre of projection.
    light : PointLight, SpotLight or DistantLight
    two_sided : bool
        Flip ``n`` towards the viewer on a back face (docs/model.md, "Hard cases").

    Examples
    --------
    >>> import vislight as vl
    >>> from vislight.apps import teach
    >>> pv_ = teach.point_vectors((0, 0, 0), (0, 0, 1), (0, -1, 1), vl.PointLight((0, 1, 1)))
    >>> round(pv_.n_dot_l, 4), pv_.r.round(4).tolist()
    (0.7071, [0.0, -0.7071, 0.7071])
    """
    if isinstance(light, AmbientLight) or not isinstance(light, Light):
        raise TypeError(
            f"light must be a PointLight, SpotLight or DistantLight (an ambient light has no "
            f"direction), got {light!r}"
        )
    p = as_vec3(point, "point")
    # The light kernel's frame and its sample of the light (docs/model.md, "Notation").
    nn, vv, _ = surface_frame(p[None], as_vec3(normal, "normal")[None],
                              eye=as_vec3(eye, "eye"), two_sided=two_sided)  # fmt: skip
    n, v = nn[0], vv[0]
    s = sample_light(light, p[None], nn, vv)
    l_vec, d = s.l[0], float(s.distance[0])
    f_att, f_spot = float(s.f_att[0]), float(s.f_spot[0])
    # cos(theta) = u.(-l), shown for a spotlight (the kernel tests the cone with it).
    cos_t = float(light.direction @ -l_vec) if isinstance(light, SpotLight) else float("nan")
    n_dot_l = float(s.n_dot_l[0])
    r = 2.0 * n_dot_l * n - l_vec  # r = 2 (n.l) n - l
    h = unit_rows(v + l_vec, 1e-12)  # h = normalize(v + l)
    return PointVectors(
        point=p,
        n=n,
        l=l_vec,
        v=v,
        r=r,
        h=h,
        n_dot_l=n_dot_l,
        r_dot_v=float(r @ v),
        n_dot_h=float(n @ h),
        u_dot_minus_l=cos_t,
        distance=d,
        f_att=f_att,
        f_spot=f_spot,
        light=light,
    )


def _light_label(light: Light, index: int) -> str:
    return f"{light.kind} #{index}"


def term_bars(
    point: ArrayLike,
    normal: ArrayLike,
    eye: ArrayLike,
    lights: Light | Sequence[Light],
    material: Material,
    *,
    model: str = "phong",
    blinn_scale: float = 4.0,
    two_sided: bool = False,
    channel: str = "luminance",
    ax: Any = None,
) -> Any:
    """Each term of the sum at one point as a stacked bar per light.

    The sum is docs/model.md, "The colour of a point".

    The terms come from :func:`vislight.shade_terms`: for each light
    ``R_a L_a`` (ambient), ``f_att f_spot R_d L_d max(n.l, 0)`` (diffuse) and
    ``f_att f_spot R_s L_s S`` (specular); the global ambient ``R_a I_a`` and
    the total ``I`` get bars of their own.

    Parameters
    ----------
    point, normal, eye, lights, material, model, blinn_scale, two_sided
        As in :func:`vislight.shade`, for one point.
    channel : {"luminance", "r", "g", "b", "mean"}
        What a bar's height is: linear luminance ``0.2126 R + 0.7152 G + 0.0722 B``
        (Rec. 709), one channel, or the mean of the three.
    ax : matplotlib Axes, optional
        Where to draw (a new figure's axes when omitted).

    Returns
    -------
    matplotlib.axes.Axes
        Its ``vislight_terms`` attribute holds the :class:`~vislight.Terms`.

    Examples
    --------
    >>> import vislight as vl
    >>> from vislight.apps import teach
    >>> ax = teach.term_bars((0, 0, 0), (0, 0, 1), (0, 0, 5),
    ...                      [vl.AmbientLight(0.1), vl.PointLight((0, 0, 5))], vl.Material())
    >>> [t.get_text() for t in ax.get_xticklabels()]
    ['global\\nambient', 'point #1', 'total I']
    """
    weights = {
        "luminance": np.array([0.2126, 0.7152, 0.0722]),
        "r": np.array([1.0, 0.0, 0.0]),
        "g": np.array([0.0, 1.0, 0.0]),
        "b": np.array([0.0, 0.0, 1.0]),
        "mean": np.full(3, 1.0 / 3.0),
    }
    if channel not in weights:
        raise ValueError(f"channel must be one of {tuple(weights)}, got {channel!r}")
    wgt = weights[channel]
    all_lights = check_lights(lights)
    p = as_finite(point, "point", shape=(3,))[None]
    nrm = as_finite(normal, "normal", shape=(3,))[None]
    terms = shade_terms(
        p,
        nrm,
        eye,
        all_lights,
        material,
        model=model,
        blinn_scale=blinn_scale,
        two_sided=two_sided,
    )
    if ax is None:
        from matplotlib.figure import Figure

        ax = Figure(figsize=(5.0, 3.2), dpi=100).add_subplot()
    labels, stacks = [], []
    g = float(terms.global_ambient[0] @ wgt)
    has_global = any(isinstance(li, AmbientLight) for li in all_lights)
    if has_global:
        labels.append("global\nambient")
        stacks.append({"ambient": g, "diffuse": 0.0, "specular": 0.0})
    index = {id(li): i for i, li in enumerate(all_lights)}
    for light, a, d, s in zip(
        terms.lights, terms.ambient, terms.diffuse, terms.specular, strict=True
    ):
        labels.append(_light_label(light, index[id(light)]))
        stacks.append(
            {
                "ambient": float(a[0] @ wgt),
                "diffuse": float(d[0] @ wgt),
                "specular": float(s[0] @ wgt),
            }
        )
    labels.append("total I")
    stacks.append({k: sum(st[k] for st in stacks) for k in TERM_COLORS})
    x = np.arange(len(labels))
    bottom = np.zeros(len(labels))
    for key, colour in TERM_COLORS.items():
        vals = np.array([st[key] for st in stacks])
        ax.bar(
            x, vals, 0.62, bottom=bottom, color=colour, edgecolor="0.25", linewidth=0.6, label=key
        )
        bottom += vals
    top = float(bottom.max()) if bottom.size else 1.0
    for xi, total in zip(x, bottom, strict=True):
        ax.text(
            xi, total + 0.02 * max(top, 1e-6), f"{total:.3f}", ha="center", va="bottom", fontsize=8
        )
    ax.axvline(len(labels) - 1.5, color="0.6", linewidth=0.8, linestyle=":")
    ax.set_xticks(x, labels, fontsize=8.5)
    ax.set_ylabel(f"{channel} (linear)", fontsize=9)
    ax.set_ylim(0, max(top * 1.18, 1e-3))
    ax.tick_params(axis="y", labelsize=8)
    ax.legend(fontsize=8, frameon=False, loc="upper left")
    ax.spines[["top", "right"]].set_visible(False)
    ax.vislight_terms = terms
    return ax
