"""Panels side by side: variants of one scene under one camera, with titles and formulas."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vislight.apps.teach.panel import _WHITE, render_panel
from vislight.apps.teach.scenes import SceneLike, _items, default_camera
from vislight.core.lights import Light
from vislight.core.materials import Material
from vislight.renderers.lighting import Lighting

__all__ = [
    "Variant",
    "compare",
    "panel_figure",
]


@dataclasses.dataclass
class Variant:
    """One panel of :func:`compare`: a title, a formula, and what changes.

    Every field but ``title`` defaults to the value given to :func:`compare`.

    Attributes
    ----------
    title : str
        Panel title (matplotlib mathtext allowed: ``r"$S=\\max(r\\cdot v,0)^\\alpha$"``).
    formula : str, optional
        A second line under the title, usually the formula the panel shows.
    lighting : Lighting, optional
        Replaces the lighting; ``lights``, ``model``, ``blinn_scale``,
        ``interpolation`` and ``two_sided`` then change single options of it.
    backend, material, mesh, setup, max_depth, shadows
        As in :func:`render_panel`.
    """

    title: str = ""
    formula: str | None = None
    lighting: Lighting | None = None
    lights: Light | Sequence[Light] | None = None
    model: str | None = None
    blinn_scale: float | None = None
    interpolation: str | None = None
    two_sided: bool | None = None
    backend: str | None = None
    material: Material | None = None
    mesh: SceneLike = None
    setup: Callable[[Any], None] | None = None
    max_depth: int | None = None
    shadows: bool | None = None

    @classmethod
    def coerce(cls, value: Variant | Mapping[str, Any], index: int = 0) -> Variant:
        """A :class:`Variant` from itself or a dict of its fields (unknown keys rejected)."""
        if isinstance(value, Variant):
            return value
        if not isinstance(value, Mapping):
            raise TypeError(f"variants[{index}] must be a Variant or a dict, got {value!r}")
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(value) - known)
        if unknown:
            raise TypeError(
                f"variants[{index}] has unknown key(s) {unknown}; known: {sorted(known)}"
            )
        return cls(**value)


def compare(
    mesh: SceneLike,
    variants: Sequence[Variant | Mapping[str, Any]],
    *,
    lighting: Lighting | None = None,
    backend: str = "auto",
    material: Material | None = None,
    size: tuple[int, int] = (320, 280),
    camera: Any = None,
    view_angle: float = 30.0,
    parallel: bool = False,
    background: Any = _WHITE,
    multi_samples: int = 4,
    ncols: int | None = None,
    title: str | None = None,
    footer: str | None = None,
    below: Callable[[Any, list[NDArray]], None] | None = None,
    below_height: float = 0.8,
) -> Any:
    """Render ``variants`` of one scene with one camera and lay them side by side.

    Parameters
    ----------
    mesh : pyvista.DataSet or sequence
        As in :func:`render_panel`; a variant may replace it.
    variants : sequence of Variant or dict
        One panel each: ``{"title": "Gouraud", "interpolation": "gouraud"}``.
    lighting : Lighting
        The common lighting (a variant may replace it or change its options).
    backend, material, size, view_angle, parallel, background, multi_samples
        Common defaults, as in :func:`render_panel`; ``size`` is per panel.
    camera : list, optional
        One camera for every panel (the default frames the first scene).
    ncols : int, optional
        Panels per row (all in one row by default).
    title, footer : str, optional
        Figure title, and a small line at the bottom (which backend drew what).
    below : callable, optional
        ``below(ax, images)`` draws a plot under the panels (a profile, a
        curve) in an axes spanning the width; ``images`` are the panels.
    below_height : float
        Height of that plot relative to one row of panels.

    Returns
    -------
    matplotlib.figure.Figure
        Shown inline by Jupyter; ``fig.savefig("out.png")`` in a script. The
        panel images are in ``fig.vislight_images`` (a list of uint8 arrays).

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> from vislight.apps import teach
    >>> lighting = vl.Lighting([vl.PointLight((2, -3, 4))])
    >>> fig = teach.compare(pv.Sphere(), [
    ...     {"title": "flat", "interpolation": "flat"},
    ...     {"title": "Gouraud", "interpolation": "gouraud"}],
    ...     lighting=lighting, backend="reference", size=(80, 60))
    >>> len(fig.vislight_images)
    2
    """
    if lighting is None:
        raise ValueError("lighting must be given (a vislight Lighting), got None")
    if not isinstance(lighting, Lighting):
        raise TypeError(f"lighting must be a vislight Lighting, got {lighting!r}")
    specs = [Variant.coerce(v, i) for i, v in enumerate(variants)]
    if not specs:
        raise ValueError("variants must hold at least one panel, got none")
    if camera is None:
        camera = default_camera([m for m, _ in _items(mesh, material)], view_angle=view_angle)
    images, titles, formulas = [], [], []
    for spec in specs:
        base = spec.lighting if spec.lighting is not None else lighting
        changes = {
            "lights": spec.lights,
            "model": spec.model,
            "blinn_scale": spec.blinn_scale,
            "interpolation": spec.interpolation,
            "two_sided": spec.two_sided,
        }  # a variant's None: as the base lighting has it
        panel_lighting = base.replace(**{k: v for k, v in changes.items() if v is not None})
        images.append(
            render_panel(
                spec.mesh if spec.mesh is not None else mesh,
                panel_lighting,
                backend=spec.backend or backend,
                material=spec.material if spec.material is not None else material,
                size=size,
                camera=camera,
                view_angle=view_angle,
                parallel=parallel,
                background=background,
                multi_samples=multi_samples,
                setup=spec.setup,
                max_depth=3 if spec.max_depth is None else spec.max_depth,
                shadows=True if spec.shadows is None else spec.shadows,
            )
        )
        titles.append(spec.title)
        formulas.append(spec.formula)
    return panel_figure(
        images,
        titles,
        formulas=formulas,
        ncols=ncols,
        title=title,
        footer=footer,
        below=below,
        below_height=below_height,
    )


def panel_figure(
    images: Sequence[NDArray],
    titles: Sequence[str] | None = None,
    *,
    formulas: Sequence[str | None] | None = None,
    ncols: int | None = None,
    title: str | None = None,
    footer: str | None = None,
    below: Callable[[Any, list[NDArray]], None] | None = None,
    below_height: float = 0.8,
    dpi: int = 100,
) -> Any:
    """Lay images out as titled panels in a matplotlib figure (1 image pixel = 1 pixel).

    Examples
    --------
    >>> import numpy as np
    >>> from vislight.apps import teach
    >>> fig = teach.panel_figure([np.zeros((40, 60, 3), np.uint8)] * 2, ["a", "b"])
    >>> [round(x) for x in fig.get_size_inches() * fig.dpi]
    [120, 62]
    """
    from matplotlib.figure import Figure

    images = [np.asarray(im) for im in images]
    if not images:
        raise ValueError("images must hold at least one image, got none")
    n = len(images)
    titles = list(titles) if titles is not None else [""] * n
    formulas = list(formulas) if formulas is not None else [None] * n
    if len(titles) != n or len(formulas) != n:
        raise ValueError(
            f"titles and formulas need one entry per image ({n}), "
            f"got {len(titles)} and {len(formulas)}"
        )
    ncols = n if ncols is None else int(ncols)
    if ncols < 1:
        raise ValueError(f"ncols must be >= 1, got {ncols}")
    nrows = math.ceil(n / ncols)
    h, w = images[0].shape[:2]
    has_formula = any(f for f in formulas)
    head_px = 22 + (18 if has_formula else 0) if any(titles) or has_formula else 4
    top_px = 34 if title else 0
    foot_px = 20 if footer else 0
    below_px = int(round(below_height * h)) + 84 if below is not None else 0
    fig_w = ncols * w
    fig_h = top_px + nrows * (h + head_px) + below_px + foot_px
    fig = Figure(figsize=(fig_w / dpi, fig_h / dpi), dpi=dpi)
    fig.patch.set_facecolor("white")
    boxes: list[tuple[int, int, int, int]] = []  # each panel's (x, y, w, h) from the top left
    for i, (img, t, f) in enumerate(zip(images, titles, formulas, strict=True)):
        row, col = divmod(i, ncols)
        left = col * w / fig_w
        bottom = 1.0 - (top_px + row * (h + head_px) + head_px + h) / fig_h
        ax = fig.add_axes((left, bottom, w / fig_w, h / fig_h))
        boxes.append((col * w, top_px + row * (h + head_px) + head_px, w, h))
        ax.imshow(img, interpolation="nearest")
        ax.set_axis_off()
        x_mid = (col + 0.5) * w / fig_w
        y_top = 1.0 - (top_px + row * (h + head_px) + 3) / fig_h
        if t:
            size_t = _fit(t, w, 10.5, 0.64, dpi)
            fig.text(x_mid, y_top, t, ha="center", va="top", fontsize=size_t, weight="bold")
        if f:
            y_f = y_top - (20 if t else 0) / fig_h
            size_f = _fit(f, w, 9.0, 0.56, dpi)
            fig.text(x_mid, y_f, f, ha="center", va="top", fontsize=size_f, color="0.2")
    if title:
        fig.text(0.5, 1.0 - 8 / fig_h, title, ha="center", va="top", fontsize=13, weight="bold")
    if below is not None:
        bottom = (foot_px + 50) / fig_h
        height = (below_px - 84) / fig_h
        ax = fig.add_axes((64 / fig_w, bottom, 1.0 - 84 / fig_w, height))
        below(ax, images)
    if footer:
        fig.text(0.5, 4 / fig_h, footer, ha="center", va="bottom", fontsize=8, color="0.35")
    fig.vislight_images = images
    fig.vislight_panels = boxes  # teach.finish writes them into the PNG (docs/check_site.py)
    fig._repr_png_ = lambda: _figure_png(fig)  # Jupyter shows it even without pyplot
    return fig


def _fit(text: str, width_px: int, size: float, em: float, dpi: int) -> float:
    """A font size <= ``size`` at which ``text`` fits ``width_px`` (``em``: mean glyph width)."""
    need = len(text) * em * size * dpi / 72.0
    room = max(width_px - 10, 1)
    return size if need <= room else max(6.0, size * room / need)


def _figure_png(fig: Any) -> bytes:
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=fig.dpi, facecolor="white")
    return buf.getvalue()
