"""``Lighting``: one lighting set-up, applied to PyVista plotters by a backend."""

from __future__ import annotations

import weakref
from collections.abc import Iterable
from typing import Any

from vislight.core.lights import Light
from vislight.core.validate import as_bool, as_scalar
from vislight.kernel.model import check_lights, check_model
from vislight.plots.conversion import plotter_lights

__all__ = ["INTERPOLATIONS", "Lighting"]

#: Interpolation modes (docs/model.md, "Interpolation").
INTERPOLATIONS = ("flat", "gouraud", "phong")


def check_interpolation(value: str | None) -> str | None:
    """Validate an interpolation name (``"flat"``, ``"gouraud"``, ``"phong"``, or ``None``)."""
    if value is None:
        return None
    if not isinstance(value, str) or value.lower() not in INTERPOLATIONS:
        raise ValueError(f"interpolation must be one of {INTERPOLATIONS} or None, got {value!r}")
    return value.lower()


class Lighting:
    """A set of lights and the model choices that go with them.

    Parameters
    ----------
    lights : Light or iterable of Light
        :class:`~vislight.AmbientLight` entries are the global ambient term.
    model : {"phong", "blinn-phong"}
    blinn_scale : float
        ``k`` of Blinn-Phong's ``max(n.h, 0)^(k alpha)`` (docs/model.md, "The colour of a point";
        4 by default).
    interpolation : {None, "flat", "gouraud", "phong"}
        ``None`` (the default): every actor keeps its own interpolation (its VTK
        property's, PyVista's flat default or ``smooth_shading=True``'s Phong, or
        ``vl.set_material(actor, interpolation=...)``); a name overrides it for all.
    two_sided : bool
        Flip back-facing normals towards the viewer.

    Changing any attribute (``lighting.lights = ...``, ``lighting.model = ...``)
    updates every plotter the lighting is applied to.

    Examples
    --------
    >>> import pyvista as pv
    >>> import vislight as vl
    >>> pl = pv.Plotter(off_screen=True, window_size=(120, 90))
    >>> _ = pl.add_mesh(pv.Sphere())
    >>> lighting = vl.Lighting([vl.AmbientLight(0.2), vl.PointLight((2, 2, 4))])
    >>> _ = lighting.apply(pl, backend="vtk")
    >>> len(pl.renderer.lights)
    1
    """

    def __init__(
        self,
        lights: Light | Iterable[Light] = (),
        *,
        model: str = "phong",
        blinn_scale: float = 4.0,
        interpolation: str | None = None,
        two_sided: bool = True,
    ) -> None:
        self._lights = check_lights(lights)
        self._model = check_model(model)
        self._blinn_scale = as_scalar(
            blinn_scale, "blinn_scale", minimum=0.0, exclusive_minimum=True
        )
        self._interpolation = check_interpolation(interpolation)
        self._two_sided = as_bool(two_sided, "two_sided")
        # plotter -> backend handle; weak on plotters so a closed plot is not kept alive
        self._applied: weakref.WeakKeyDictionary[Any, Any] = weakref.WeakKeyDictionary()

    @classmethod
    def from_plotter(cls, plotter: Any, *, renderer: Any = None) -> Lighting:
        """Take over a plotter's own lights (:func:`~vislight.plots.conversion.plotter_lights`).

        The light kit, ``lighting="three lights"``, a lone headlight and lights added
        by hand become vislight lights that draw what VTK draws, plus VTK's implicit
        white ambient light of 1; lights cast shadows only if the plot had
        ``enable_shadows()`` on.

        Examples
        --------
        >>> import pyvista as pv
        >>> import vislight as vl
        >>> pl = pv.Plotter(off_screen=True, lighting="three lights")
        >>> [x.intensity for x in vl.Lighting.from_plotter(pl).lights]
        [1.0, 1.0, 0.6, 0.5]
        """
        lights, two_sided = plotter_lights(plotter, renderer=renderer)
        return cls(lights, model="phong", interpolation=None, two_sided=two_sided)

    # --- attributes -----------------------------------------------------
    @property
    def lights(self) -> tuple[Light, ...]:
        """The lights (a tuple; assign a new sequence to change them)."""
        return self._lights

    @lights.setter
    def lights(self, value: Light | Iterable[Light]) -> None:
        self._lights = check_lights(value)
        self._changed()

    @property
    def model(self) -> str:
        """``"phong"`` or ``"blinn-phong"``."""
        return self._model

    @model.setter
    def model(self, value: str) -> None:
        self._model = check_model(value)
        self._changed()

    @property
    def blinn_scale(self) -> float:
        """``k`` in Blinn-Phong's exponent ``k alpha``."""
        return self._blinn_scale

    @blinn_scale.setter
    def blinn_scale(self, value: float) -> None:
        self._blinn_scale = as_scalar(value, "blinn_scale", minimum=0.0, exclusive_minimum=True)
        self._changed()

    @property
    def interpolation(self) -> str | None:
        """``"flat"``, ``"gouraud"``, ``"phong"``, or ``None`` (each actor its own)."""
        return self._interpolation

    @interpolation.setter
    def interpolation(self, value: str | None) -> None:
        self._interpolation = check_interpolation(value)
        self._changed()

    @property
    def two_sided(self) -> bool:
        """Whether back faces are lit with their normal flipped towards the viewer."""
        return self._two_sided

    @two_sided.setter
    def two_sided(self, value: bool) -> None:
        self._two_sided = as_bool(value, "two_sided")
        self._changed()

    #: The fields of a lighting set-up, as :meth:`replace` and :meth:`__init__` take them.
    FIELDS = ("lights", "model", "blinn_scale", "interpolation", "two_sided")

    def replace(self, **changes: Any) -> Lighting:
        """A new :class:`Lighting` like this one with the given fields replaced.

        The fields are :attr:`FIELDS`; each new value is validated as by the
        constructor. ``interpolation=None`` is a value (every actor keeps its own), not
        "unchanged": leave a field out to keep it. The new lighting is applied to no
        plotter; this one is unchanged.

        Raises
        ------
        TypeError
            A name that is not a field (the message names it and lists the fields).

        Examples
        --------
        >>> import vislight as vl
        >>> base = vl.Lighting([vl.PointLight((0, 0, 5))], interpolation="flat")
        >>> new = base.replace(model="blinn-phong", blinn_scale=1.0)
        >>> new.model, new.blinn_scale, new.interpolation, base.model
        ('blinn-phong', 1.0, 'flat', 'phong')
        """
        unknown = sorted(set(changes) - set(self.FIELDS))
        if unknown:
            raise TypeError(
                f"Lighting.replace: {unknown[0]!r} is not a field; the fields are {self.FIELDS}"
            )
        values = {name: getattr(self, name) for name in self.FIELDS}
        values.update(changes)
        return Lighting(values.pop("lights"), **values)

    def set_light(self, index: int, light: Light) -> None:
        """Replace one light (for example a moved copy, ``light.replace(position=...)``)."""
        lights = list(self._lights)
        if not -len(lights) <= index < len(lights):
            raise IndexError(f"index {index} out of range for {len(lights)} lights")
        lights[index] = light
        self.lights = lights

    def to_dict(self) -> dict[str, Any]:
        """The set-up as plain data: model choices and ``lights`` (each :meth:`Light.to_dict`).

        Examples
        --------
        >>> import vislight as vl
        >>> d = vl.Lighting([vl.AmbientLight(0.2)], model="blinn-phong").to_dict()
        >>> d["model"], d["lights"][0]["kind"]
        ('blinn-phong', 'ambient')
        >>> vl.Lighting.from_dict(d).model
        'blinn-phong'
        """
        return {
            "model": self._model,
            "blinn_scale": float(self._blinn_scale),
            "interpolation": self._interpolation,
            "two_sided": self._two_sided,
            "lights": [light.to_dict() for light in self._lights],
        }

    @classmethod
    def from_dict(cls, data: Any) -> Lighting:
        """Build a :class:`Lighting` from :meth:`to_dict`'s form (missing keys: defaults).

        Examples
        --------
        >>> import vislight as vl
        >>> lighting = vl.Lighting.from_dict({"lights": [{"kind": "point"}]})
        >>> lighting.lights[0].position.tolist()
        [0.0, 0.0, 1.0]
        """
        from vislight.core.lights import check_keys

        allowed = ("model", "blinn_scale", "interpolation", "two_sided", "lights")
        kw = check_keys(data, allowed, "Lighting")
        lights = kw.pop("lights", [])
        if not isinstance(lights, list | tuple):
            raise TypeError(f"Lighting.lights must be a list of light dicts, got {lights!r}")
        return cls([Light.from_dict(d) for d in lights], **kw)

    def __repr__(self) -> str:
        return (
            f"Lighting({list(self._lights)!r}, model={self._model!r}, "
            f"blinn_scale={self._blinn_scale!r}, interpolation={self._interpolation!r}, "
            f"two_sided={self._two_sided!r})"
        )

    # --- backends -------------------------------------------------------
    def apply(self, plotter: Any, backend: str = "vtk") -> Any:
        """Light every actor of ``plotter`` with this set-up.

        ``backend="vtk"`` configures VTK's built-in pipeline (see
        ``docs/vtk-differences.md`` for where it departs from docs/model.md).
        Applying again with another backend replaces the first. Returns the
        backend's handle.
        """
        from vislight.core.validate import check_open_plotter
        from vislight.plots.nonfinite import clean_plotter
        from vislight.renderers.registry import backend as registered

        entry = registered(backend, "plotter")
        apply = entry.load()
        check_open_plotter(plotter)  # a pyvista.Plotter, not closed
        entry.check(plotter, self)  # light count, window size, memory
        clean_plotter(plotter)  # NaN/Inf points are not drawn, with a warning
        self.remove(plotter)
        handle = apply(plotter, self)
        self._applied[plotter] = handle
        return handle

    def remove(self, plotter: Any) -> bool:
        """Undo :meth:`apply` on ``plotter``, restoring VTK's own lighting.

        Returns whether anything was removed.
        """
        handle = self._applied.pop(plotter, None)
        if handle is None:
            return False
        handle.remove()
        # re-render, so that the very next screenshot shows VTK's own lighting
        if getattr(plotter, "_rendered", False) and getattr(plotter, "render_window", None):
            plotter.render()
        return True

    def applied_to(self, plotter: Any) -> Any | None:
        """The backend handle for ``plotter``, or ``None``."""
        return self._applied.get(plotter)

    def glsl(self, **kwargs: Any) -> str:
        """The GLSL the ``"shader"`` backend generates for this set-up (for reading).

        Keyword arguments go to :func:`vislight.renderers.glsl.glsl`
        (``material=``, ``general=``), found through the backend registry
        (:func:`vislight.renderers.registry.source`).

        Examples
        --------
        >>> import vislight as vl
        >>> "f_spot" in vl.Lighting([vl.PointLight()]).glsl()
        False
        """
        from vislight.renderers.registry import source

        return source(self, "shader", **kwargs)

    def effects(self, plotter: Any) -> Any:
        """The light kinds and global effects ``plotter``'s scene calls for under this lighting.

        See :func:`vislight.plots.effects` (shadows, reflection, refraction).

        Examples
        --------
        >>> import pyvista as pv
        >>> import vislight as vl
        >>> pl = pv.Plotter(off_screen=True)
        >>> _ = pl.add_mesh(pv.Sphere())
        >>> vl.Lighting([vl.PointLight((0, 0, 5))]).effects(pl).global_effects
        ('shadows',)
        """
        from vislight.plots.effects import effects

        return effects(plotter, self)

    def visibility(self, points: Any, plotter: Any, *, samples: int | None = None) -> Any:
        """Whether (and how much of) each light reaches each world point: ``(N, L)``.

        See :func:`vislight.visibility` (casters: every visible triangle mesh of
        ``plotter``'s active renderer; docs/model.md, "Shadows").

        Examples
        --------
        >>> import pyvista as pv
        >>> import vislight as vl
        >>> pl = pv.Plotter(off_screen=True)
        >>> _ = pl.add_mesh(pv.Sphere(radius=0.5, center=(0, 0, 1)))
        >>> vl.Lighting([vl.DistantLight((0, 0, -1))]).visibility([[0, 0, 0]], pl).tolist()
        [[0.0]]
        """
        from vislight.shadows.visibility import visibility

        return visibility(points, plotter, self, samples=samples)

    def _changed(self) -> None:
        for handle in list(self._applied.values()):
            handle.update()
