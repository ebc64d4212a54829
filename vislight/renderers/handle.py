"""The handle base class of the GL backends: what ``apply`` changed, and how to undo it.

``apply(plotter, lighting)`` of the ``"vtk"`` and ``"shader"`` backends returns a
:class:`PlotterHandle`. It saves each renderer's lights, two-sided flag and automatic
light creation when it is made (:class:`RendererState`), keeps one state per actor it
touched, and :meth:`PlotterHandle.remove` restores exactly what VTK had: the actors (each
backend says how, :meth:`PlotterHandle._restore_actor`) and then the renderers. A backend
writes :meth:`PlotterHandle.update` (re-read the lighting).

Examples
--------
>>> import pyvista as pv
>>> import vislight as vl
>>> from vislight.renderers.handle import PlotterHandle
>>> pl = pv.Plotter(off_screen=True, window_size=(40, 30))
>>> _ = pl.add_mesh(pv.Sphere())
>>> before = len(pl.renderer.lights)  # PyVista's light kit
>>> handle = vl.Lighting([vl.PointLight((0, 0, 5))]).apply(pl, backend="vtk")
>>> isinstance(handle, PlotterHandle), len(pl.renderer.lights)
(True, 1)
>>> handle.remove()
>>> len(pl.renderer.lights) == before
True
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

from vislight.core.diagnostics import WarnOnce

__all__ = ["PlotterHandle", "RendererState", "lines_only", "relight", "unlit_if_lines_only"]


def lines_only(mapper: Any) -> bool:
    """Whether a mapper draws only lines or vertices (PolyData with cells, no polygons)."""
    data = None
    if mapper is not None and mapper.GetNumberOfInputPorts():
        data = mapper.GetInputDataObject(0, 0)
    if data is None or not data.IsA("vtkPolyData") or data.GetNumberOfCells() == 0:
        return False
    return data.GetNumberOfPolys() + data.GetNumberOfStrips() == 0


def unlit_if_lines_only(actor: Any, unlit: dict[int, Any]) -> bool:
    """Draw a mesh of lines or vertices only unlit (docs/model.md, "Lines and vertices").

    Both GL backends follow the rule: the model needs a surface normal, a line has
    none, so such an actor gets its lighting turned off and VTK draws ``R_a + R_d``
    (as for any actor with lighting off). ``unlit`` remembers the actor so that the
    handle's ``remove()`` turns its lighting back on (:func:`relight`). Returns whether
    the actor is drawn unlit by this rule.
    """
    prop = actor.GetProperty() if hasattr(actor, "GetProperty") else None
    if id(actor) in unlit:
        return True
    if prop is None or not prop.GetLighting() or not lines_only(actor.GetMapper()):
        return False
    if prop.GetRenderPointsAsSpheres() or prop.GetRenderLinesAsTubes():
        return False  # VTK draws these as lit spheres and tubes: they have a normal
    prop.LightingOff()
    unlit[id(actor)] = actor
    return True


def relight(unlit: dict[int, Any]) -> None:
    """Undo :func:`unlit_if_lines_only` for every actor it turned off."""
    for actor in unlit.values():
        actor.GetProperty().LightingOn()
    unlit.clear()


@dataclasses.dataclass
class RendererState:
    """A renderer's own lighting settings, as they were before a backend was applied."""

    renderer: Any
    lights: list
    two_sided: bool
    auto_light: bool
    observer: int = -1  # a StartEvent observer the backend added, if any

    @classmethod
    def save(cls, renderer: Any) -> RendererState:
        """The settings of ``renderer`` now."""
        return cls(
            renderer,
            list(renderer.GetLights()),
            bool(renderer.GetTwoSidedLighting()),
            bool(renderer.GetAutomaticLightCreation()),
        )

    def restore(self) -> None:
        """Put the saved lights and settings back (and drop the backend's observer)."""
        ren = self.renderer
        if self.observer >= 0:
            ren.RemoveObserver(self.observer)
            self.observer = -1
        ren.RemoveAllLights()
        for light in self.lights:
            ren.AddLight(light)
        ren.SetTwoSidedLighting(self.two_sided)
        ren.SetAutomaticLightCreation(self.auto_light)


class PlotterHandle:
    """What a GL backend's ``apply`` did to a plotter, so it can be updated and undone.

    Parameters
    ----------
    plotter : pyvista.Plotter
    lighting : Lighting
    on_start : callable, optional
        ``on_start(renderer, event)``, observed on every renderer's ``StartEvent``
        (the shader backend feeds its uniforms there).

    Attributes
    ----------
    plotter, lighting
    """

    def __init__(
        self, plotter: Any, lighting: Any, *, on_start: Callable[[Any, str], None] | None = None
    ) -> None:
        self.plotter = plotter
        self.lighting = lighting
        self._renderers: list[RendererState] = []
        self._actors: dict[int, Any] = {}
        self._warn = WarnOnce()  # each departure once per apply
        self._unlit: dict[int, Any] = {}  # lines-only actors drawn unlit (unlit_if_lines_only)
        for ren in plotter.renderers:
            state = RendererState.save(ren)
            if on_start is not None:
                state.observer = ren.AddObserver("StartEvent", on_start)
            self._renderers.append(state)

    def update(self) -> None:
        """Re-read the lighting and write it into VTK again."""
        raise NotImplementedError

    def _restore_actor(self, state: Any) -> None:
        """Undo what the backend did to one actor (``state`` is the backend's own)."""
        raise NotImplementedError

    def remove(self) -> None:
        """Restore what VTK had before: every actor touched, then each renderer's lights."""
        for state in self._actors.values():
            self._restore_actor(state)
        self._actors.clear()
        relight(self._unlit)
        for rstate in self._renderers:
            rstate.restore()
