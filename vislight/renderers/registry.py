"""The one registry of backends: each backend, what it is, what it draws, what it handles.

Every way vislight draws a scene is one :class:`Backend` entry here, the numpy reference
included:

========== ========= ========================================= ===========================
name       kind      function (loaded on first use)            what it draws
========== ========= ========================================= ===========================
vtk        plotter   ``vislight.renderers.builtin.apply``      VTK's pipeline, no shadows
shader     plotter   ``vislight.renderers.shader.apply``       vislight's GLSL, shadows
raytrace   image     ``vislight.renderers.raytrace.raytrace``  every global effect
reference  colors    ``vislight.renderers.reference.colored_mesh`` the reference, unlit
========== ========= ========================================= ===========================

An entry owns what the rest of vislight asks of a backend: the function itself (each
entry's loader imports it on first use, :meth:`Backend.load`), its kind, the global effects
it draws (:meth:`Backend.missing`), its limits (:class:`Limits`: pixels a side, memory
per pixel, lights, scene size; :meth:`Backend.check_image`, :meth:`Backend.check_lights`,
:meth:`Backend.check_scene`) and, for the shader, the program it generates
(:func:`source`). :func:`auto` is the one ``"auto"`` rule and :data:`BACKENDS` the one
list of names (``"auto"`` first); :func:`choices` is that list for some kinds.

A *plotter* backend's ``apply(plotter, lighting)`` lights the plotter and returns a handle
(``update()``, ``remove()``; :class:`~vislight.renderers.handle.PlotterHandle`); an
*image* backend renders a plotter into a :class:`~vislight.renderers.result.RenderResult`;
the *colors* backend returns a mesh carrying the reference's colours.
:meth:`Lighting.apply <vislight.Lighting.apply>`, :func:`vislight.render`, the demo and
:func:`vislight.apps.teach.render_panel` all look their backends up here.

The loaders import a backend when it is first used (``importlib``: the registry imports
nothing of the renderers at import time), so the backends and :class:`~vislight.Lighting`
read their limits here without an import circle.

Examples
--------
>>> from vislight.renderers import registry
>>> registry.names()
('vtk', 'shader', 'raytrace', 'reference')
>>> registry.names("plotter")
('vtk', 'shader')
>>> registry.load("vtk").__module__
'vislight.renderers.builtin'
>>> registry.REGISTRY["shader"].limits.max_lights
128
>>> registry.auto(("shadows", "reflection"))[0]
'raytrace'
"""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Callable, Sequence
from typing import Any

from vislight.core import limits as _machine
from vislight.core.limits import MEMORY_FRACTION, ResourceLimitError
from vislight.core.validate import as_size
from vislight.plots.effects import GLOBAL_EFFECTS

__all__ = [
    "AUTO_ORDER",
    "BACKENDS",
    "GL_MAX_SIZE",
    "KINDS",
    "REGISTRY",
    "Backend",
    "BackendUnavailable",
    "Limits",
    "auto",
    "available",
    "backend",
    "check_backend_limits",
    "check_image_memory",
    "check_light_count",
    "check_scene_extent",
    "choices",
    "image_bytes",
    "load",
    "names",
    "source",
]

#: The kinds of backend: lights a plotter, renders an image, colours a mesh.
KINDS = ("plotter", "image", "colors")

#: Largest width or height the GL backends draw (Mesa llvmpipe's framebuffer limit,
#: 16384; past it VTK renders a black image without a word: measured).
GL_MAX_SIZE = 16384


class BackendUnavailable(RuntimeError):
    """A backend is registered but cannot be imported in this installation."""


@dataclasses.dataclass
class Limits:
    """What one backend handles (docs/reliability.md, how each was measured).

    Attributes
    ----------
    bytes_per_pixel : int
        Peak bytes per pixel, rounded up from what was measured (docs/reliability.md). The
        ray tracer: 98 (its float64 accumulation, background and result; maximum resident
        memory at 3000x2000 less that at 100x100), 160. The GL backends: the growth of the
        maximum resident memory from 2048x2048 to 4096x4096, a shadowed figure written as
        a PNG (``benchmarks/gl_memory.py``): ``vtk`` 43 (llvmpipe's framebuffers, about 36,
        and the screenshot), 56; ``shader`` 50 (the same, its visibility texture, 4 a block
        of 4 lights, and its shadow pass: the rasteriser's depth buffer and triangle per
        pixel, 12, freed before the screenshot), 64.
    max_lights : int or None
        Most non-ambient lights drawn in reasonable time: beyond them a GL backend's first
        frame takes more than about 10 s on 2 cores, Mesa llvmpipe (its shader compile
        grows with the light count). ``None``: no limit (the ray tracer: 1000 lights take
        about 1 s). Set it higher if your machine compiles shaders faster.
    max_size : int or None
        Largest width or height drawn (:data:`GL_MAX_SIZE` for the GL backends).
    multisamples : bool
        The GL multisample framebuffer counts (8 bytes per sample per pixel).
    extent : (float, float) or None
        Range of scene sizes (bounding-box diagonal, world units) drawn. Embree traces in
        float32: a unit sphere scaled by 1e14 or more, or by 1e-20 or less, comes out
        as a blank image (measured; 1e13 and 1e-15 are still exact).
    """

    bytes_per_pixel: int = 160
    max_lights: int | None = None
    max_size: int | None = None
    multisamples: bool = False
    extent: tuple[float, float] | None = None


@dataclasses.dataclass(frozen=True)
class Backend:
    """One registered backend.

    Attributes
    ----------
    name : str
    kind : {"plotter", "image", "colors"}
    description : str
        What it is, in a few words (error messages, labels).
    loader : callable
        ``loader()`` imports the backend and returns its function (``apply`` for a
        plotter backend); :meth:`load` calls it.
    limits : Limits
    draws : tuple of str
        The global effects (:data:`vislight.plots.effects.GLOBAL_EFFECTS`) it draws.
    generator : callable, optional
        ``generator()`` returns the function generating the program it runs for a
        lighting (the GLSL of ``"shader"``).
    """

    name: str
    kind: str
    description: str
    loader: Callable[[], Callable[..., Any]]
    limits: Limits = dataclasses.field(default_factory=Limits)
    draws: tuple[str, ...] = ()
    generator: Callable[[], Callable[..., Any]] | None = None

    def load(self) -> Callable[..., Any]:
        """The backend's function, imported.

        Raises
        ------
        BackendUnavailable
            It cannot be imported here (the message names it and why).
        """
        try:
            return self.loader()
        except Exception as exc:  # any import failure means: not usable here
            raise BackendUnavailable(
                f"backend {self.name!r} needs {self.description}, which is not available "
                f"in this installation ({type(exc).__name__}: {exc})"
            ) from exc

    def missing(self, global_effects: Sequence[str]) -> tuple[str, ...]:
        """The global effects of ``global_effects`` it does not draw, in their order.

        Examples
        --------
        >>> from vislight.renderers.registry import REGISTRY
        >>> REGISTRY["shader"].missing(("shadows", "reflection"))
        ('reflection',)
        """
        return tuple(e for e in global_effects if e not in self.draws)

    def image_bytes(self, width: int, height: int, *, multi_samples: int = 0) -> int:
        """Estimated peak bytes to render a ``width x height`` image with it."""
        per_px = self.limits.bytes_per_pixel
        if self.limits.multisamples:
            per_px += 8 * max(int(multi_samples), 0)
        return int(width) * int(height) * per_px

    def check_image(
        self, width: int, height: int, *, multi_samples: int = 0, field: str = "size"
    ) -> None:
        """Refuse an image larger than :attr:`Limits.max_size` on a side, or that needs
        more than :data:`~vislight.core.limits.MEMORY_FRACTION` of the memory available.

        Raises :class:`~vislight.core.limits.ResourceLimitError` with the estimate and
        what is available.
        """
        w, h = as_size((width, height), field)
        top = self.limits.max_size
        if top is not None and max(w, h) > top:
            raise ResourceLimitError(
                f"{field} {w}x{h} is larger than the GL backends draw ({top} pixels a "
                f"side; past it the image comes out black): use a smaller size, or "
                f"backend='raytrace', which has no such limit"
            )
        need = self.image_bytes(w, h, multi_samples=multi_samples)
        have = _machine.available_memory()
        if need > MEMORY_FRACTION * have:
            raise ResourceLimitError(
                f"{field} {w}x{h} needs about {need / 2**30:.2g} GiB with backend "
                f"{self.name!r}; this machine has {have / 2**30:.3g} GiB available (at most "
                f"{MEMORY_FRACTION:.0%} is used for one image): render a smaller size, or tiles"
            )

    def check_lights(self, n_lights: int) -> None:
        """Refuse more non-ambient lights than :attr:`Limits.max_lights`.

        Examples
        --------
        >>> from vislight.renderers.registry import REGISTRY
        >>> REGISTRY["raytrace"].check_lights(1000)
        >>> REGISTRY["vtk"].check_lights(1000)  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        vislight.core.limits.ResourceLimitError: lights: 1000 lights, the 'vtk' backend ...
        """
        limit = self.limits.max_lights
        if limit is None or n_lights <= limit:
            return
        others = [
            f"{b.name!r} up to {b.limits.max_lights}"
            for b in REGISTRY.values()
            if b.name != self.name and b.limits.max_lights and b.limits.max_lights > limit
        ]
        more = ", ".join(others + ["'raytrace' (no limit; 1000 lights take about 1 s)"])
        raise ResourceLimitError(
            f"lights: {n_lights} lights, the {self.name!r} backend handles at most {limit} in "
            f"reasonable time (its shader compile grows with the light count; see "
            f"docs/reliability.md); backends that take more: {more}. "
            f"vislight.renderers.registry.REGISTRY[{self.name!r}].limits.max_lights sets "
            f"the limit"
        )

    def check_scene(self, diagonal: float) -> None:
        """Refuse a scene outside :attr:`Limits.extent` (the ray tracer's float32 range).

        Examples
        --------
        >>> from vislight.renderers.registry import REGISTRY
        >>> REGISTRY["raytrace"].check_scene(3.0)
        >>> REGISTRY["raytrace"].check_scene(3e30)  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        vislight.core.limits.ResourceLimitError: scene: the ray tracer draws scenes 1e-12 to ...
        """
        if self.limits.extent is None:
            return
        lo, hi = self.limits.extent
        d = float(diagonal)
        if lo < d <= hi:  # the tracer's diagonal is floored at 1e-12: that floor is refused
            return
        raise ResourceLimitError(
            f"scene: the ray tracer draws scenes {lo:g} to {hi:g} across (Embree traces in "
            f"float32), this one is {d:.3g}: scale it (e.g. mesh.scale({1.0 / d:.0e})), or "
            "use a GL backend (vtk, shader)"
        )

    def check(self, plotter: Any, lighting: Any) -> None:
        """The checks before a plotter backend is applied: light count, window size, memory."""
        self.check_lights(sum(1 for light in lighting.lights if light.kind != "ambient"))
        size = tuple(int(x) for x in plotter.window_size)
        ms = 0
        ren_win = getattr(plotter, "render_window", None)
        if ren_win is not None and hasattr(ren_win, "GetMultiSamples"):
            ms = int(ren_win.GetMultiSamples())
        self.check_image(size[0], size[1], multi_samples=ms, field="window_size")


def _function(module: str, name: str) -> Callable[[], Callable[..., Any]]:
    """A loader: ``module.name``, imported when called."""

    def loader() -> Callable[..., Any]:
        return getattr(importlib.import_module(module), name)

    loader.__qualname__ = loader.__name__ = f"load_{name}"
    return loader


_GL = {"max_size": GL_MAX_SIZE, "multisamples": True}

#: Name -> :class:`Backend`, in the order they are offered.
REGISTRY: dict[str, Backend] = {
    b.name: b
    for b in (
        Backend(
            "vtk",
            "plotter",
            "VTK's built-in pipeline",
            _function("vislight.renderers.builtin", "apply"),
            Limits(bytes_per_pixel=56, max_lights=64, **_GL),
        ),
        Backend(
            "shader",
            "plotter",
            "vislight.renderers.shader (the GLSL backend)",
            _function("vislight.renderers.shader", "apply"),
            Limits(bytes_per_pixel=64, max_lights=128, **_GL),
            draws=("shadows",),  # exact shadows (docs/shader.md, "Shadows")
            generator=_function("vislight.renderers.glsl", "glsl"),
        ),
        Backend(
            "raytrace",
            "image",
            "vislight.renderers.raytrace (the ray tracer)",
            _function("vislight.renderers.raytrace", "raytrace"),
            Limits(extent=(1e-12, 1e12)),
            draws=GLOBAL_EFFECTS,
        ),
        Backend(
            "reference",
            "colors",
            "the numpy reference at vertices or faces, drawn unlit",
            _function("vislight.renderers.reference", "colored_mesh"),
        ),
    )
}

#: Every name a backend argument takes: ``"auto"`` (:func:`auto`), then the registry's.
BACKENDS = ("auto", *REGISTRY)

#: The backends ``"auto"`` considers, cheapest first (:func:`auto`).
AUTO_ORDER = ("shader", "vtk", "raytrace")


def names(*kinds: str) -> tuple[str, ...]:
    """The registered backend names, of the given kinds (all by default), in order."""
    bad = [k for k in kinds if k not in KINDS]
    if bad:
        raise ValueError(f"kind must be one of {KINDS}, got {bad[0]!r}")
    return tuple(b.name for b in REGISTRY.values() if not kinds or b.kind in kinds)


def choices(*kinds: str) -> tuple[str, ...]:
    """:data:`BACKENDS` of the given kinds: ``"auto"`` and their names.

    Examples
    --------
    >>> from vislight.renderers.registry import choices
    >>> choices("plotter", "image")
    ('auto', 'vtk', 'shader', 'raytrace')
    """
    return ("auto", *names(*kinds))


def backend(name: str, *kinds: str) -> Backend:
    """The registered backend ``name`` (of one of ``kinds``, when given).

    Raises
    ------
    ValueError
        ``name`` is not registered (among ``kinds``); the message lists those that are.
    """
    allowed = names(*kinds)
    if not isinstance(name, str) or name not in allowed:
        raise ValueError(f"backend must be one of {allowed}, got {name!r}")
    return REGISTRY[name]


def load(name: str, *kinds: str) -> Callable[..., Any]:
    """The function that is backend ``name`` (``apply``, ``raytrace``, ...), imported.

    Raises
    ------
    ValueError
        ``name`` is not registered.
    BackendUnavailable
        It cannot be imported here (the message names it and why).
    """
    return backend(name, *kinds).load()


def available(name: str) -> bool:
    """Whether backend ``name`` can be imported in this installation.

    Examples
    --------
    >>> from vislight.renderers import registry
    >>> registry.available("reference")
    True
    """
    try:
        load(name)
    except BackendUnavailable:
        return False
    return True


def auto(global_effects: Sequence[str] = ()) -> tuple[str, str]:
    """The one ``"auto"`` rule: the cheapest backend drawing every global effect called for.

    The first of :data:`AUTO_ORDER` (the GLSL shader, VTK's pipeline, the ray tracer)
    that draws all of ``global_effects`` and can be imported here. Returns its name and
    the reason, in words.

    Examples
    --------
    >>> from vislight.renderers.registry import auto
    >>> auto(("reflection",))
    ('raytrace', 'global effects called for: reflection')
    >>> auto()[0] in ("shader", "vtk")
    True
    """
    effects = tuple(global_effects)
    skipped = []
    drawing = [REGISTRY[n] for n in AUTO_ORDER if not REGISTRY[n].missing(effects)]
    for b in drawing:
        try:
            b.load()
        except BackendUnavailable as exc:
            cause = exc.__cause__
            skipped.append(f"{b.name} backend unavailable, {type(cause).__name__}: {cause}")
            continue
        reason = _reason(effects, b.name)
        if skipped:
            reason += f" ({'; '.join(skipped)}; {b.description})"
        return b.name, reason
    return drawing[-1].name, _reason(effects, drawing[-1].name)  # its load says why


def _reason(effects: tuple[str, ...], chosen: str) -> str:
    if not effects:
        return "no global effect called for: the local model on the GPU pipeline"
    if effects == ("shadows",) and chosen == "shader":
        return "only shadows called for: the shader backend draws them exactly"
    return f"global effects called for: {', '.join(effects)}"


def source(lighting: Any, name: str = "shader", **kwargs: Any) -> str:
    """The program backend ``name`` generates for ``lighting`` (the GLSL of ``"shader"``).

    Keyword arguments go to the generator (``material=``, ``general=`` for the GLSL).

    Examples
    --------
    >>> import vislight as vl
    >>> from vislight.renderers.registry import source
    >>> "f_spot" in source(vl.Lighting([vl.PointLight()]))
    False
    """
    generating = tuple(n for n, b in REGISTRY.items() if b.generator)
    if not isinstance(name, str) or name not in generating:
        raise ValueError(f"backend must be one of {generating}, got {name!r}")
    generator = REGISTRY[name].generator
    assert generator is not None
    return generator()(lighting, **kwargs)


# --- the checks by name (for callers holding a backend's name) ---------------------------


def image_bytes(width: int, height: int, backend: str, *, multi_samples: int = 0) -> int:
    """Estimated peak bytes to render a ``width x height`` image with ``backend``.

    Examples
    --------
    >>> from vislight.renderers.registry import image_bytes
    >>> image_bytes(1600, 1200, "raytrace") < 1 << 30
    True
    """
    return REGISTRY[backend].image_bytes(width, height, multi_samples=multi_samples)


def check_image_memory(
    width: int, height: int, backend: str, *, multi_samples: int = 0, field: str = "size"
) -> None:
    """:meth:`Backend.check_image` of backend ``backend``.

    Examples
    --------
    >>> from vislight.renderers.registry import check_image_memory
    >>> check_image_memory(100_000, 100_000, "raytrace")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    vislight.core.limits.ResourceLimitError: size 100000x100000 needs about ... GiB ...
    """
    REGISTRY[backend].check_image(width, height, multi_samples=multi_samples, field=field)


def check_light_count(n_lights: int, backend: str) -> None:
    """:meth:`Backend.check_lights` of backend ``backend``."""
    REGISTRY[backend].check_lights(n_lights)


def check_scene_extent(diagonal: float, backend: str = "raytrace") -> None:
    """:meth:`Backend.check_scene` of backend ``backend`` (the ray tracer by default)."""
    REGISTRY[backend].check_scene(diagonal)


def check_backend_limits(plotter: Any, lighting: Any, backend: str) -> None:
    """:meth:`Backend.check` of backend ``backend``: light count, window size, memory."""
    REGISTRY[backend].check(plotter, lighting)
