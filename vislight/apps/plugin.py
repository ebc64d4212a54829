"""``plotter.vislight``: vislight as a PyVista plotter component.

PyVista (>= 0.48) finds this module through the ``pyvista.plotter_components`` entry
point of vislight's ``pyproject.toml`` and imports it the first time a plotter's
``vislight`` attribute is touched, so every ``pv.Plotter`` has ``pl.vislight`` without
``import vislight``; until then nothing of vislight is imported. The component holds
the plot's :class:`~vislight.Lighting` (by default its own lights, taken over with
:meth:`~vislight.Lighting.from_plotter`) and the backend it is applied with, and
releases that backend when the plotter closes (PyVista's ``__plotter_close__`` hook).

Examples
--------
>>> import pyvista as pv
>>> pl = pv.Plotter(off_screen=True, window_size=(64, 48))
>>> _ = pl.add_mesh(pv.Sphere(), smooth_shading=True)
>>> _ = pl.vislight.apply(backend="vtk")
>>> [type(x).__name__ for x in pl.vislight.lighting.lights][:2]
['AmbientLight', 'DistantLight']
>>> pl.vislight.backend
'vtk'
>>> pl.vislight.remove()
True
>>> pl.close()
"""

from __future__ import annotations

import weakref
from pathlib import Path
from typing import Any

import pyvista as pv

__all__ = ["VislightComponent"]


@pv.register_plotter_component("vislight")
class VislightComponent:
    """vislight's lighting for one plotter: ``plotter.vislight``.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The plotter this component belongs to (held weakly).

    Examples
    --------
    >>> import pyvista as pv
    >>> pl = pv.Plotter(off_screen=True, window_size=(32, 24))
    >>> pl.vislight.applied, pl.vislight.backend
    (False, None)
    >>> pl.close()
    """

    def __init__(self, plotter: Any) -> None:
        self._plotter = weakref.ref(plotter)
        self._lighting: Any = None
        self._backend: str | None = None

    # --- state ----------------------------------------------------------
    @property
    def plotter(self) -> Any:
        """The plotter (``RuntimeError`` once it is gone)."""
        pl = self._plotter()
        if pl is None:
            raise RuntimeError("plotter.vislight: the plotter no longer exists")
        return pl

    @property
    def lighting(self) -> Any:
        """The :class:`~vislight.Lighting` in use.

        Until one is set or applied, the plot's own lights taken over
        (:meth:`vislight.Lighting.from_plotter`), made on first read and kept. Setting
        it while a backend is applied re-applies that backend with the new lighting.

        Examples
        --------
        >>> import pyvista as pv
        >>> import vislight as vl
        >>> pl = pv.Plotter(off_screen=True, window_size=(32, 24))
        >>> pl.vislight.lighting = vl.Lighting([vl.PointLight((0, 0, 5))])
        >>> type(pl.vislight.lighting.lights[0]).__name__
        'PointLight'
        >>> pl.close()
        """
        if self._lighting is None:
            from vislight.renderers.lighting import Lighting

            self._lighting = Lighting.from_plotter(self.plotter)
        return self._lighting

    @lighting.setter
    def lighting(self, value: Any) -> None:
        from vislight.renderers.lighting import Lighting

        if not isinstance(value, Lighting):
            raise TypeError(
                f"plotter.vislight.lighting must be a vislight.Lighting, got {value!r}"
            )
        backend = self._backend
        if backend is not None:
            self.remove()
        self._lighting = value
        if backend is not None:
            self.apply(backend=backend)

    @property
    def backend(self) -> str | None:
        """The backend applied (``"vtk"`` or ``"shader"``), or ``None``."""
        return self._backend

    @property
    def applied(self) -> bool:
        """Whether a backend is applied to the plotter."""
        return self._backend is not None

    # --- GL backends ----------------------------------------------------
    def apply(self, backend: str = "shader", lighting: Any = None) -> Any:
        """Light the plot with vislight's ``backend`` (:meth:`vislight.Lighting.apply`).

        Parameters
        ----------
        backend : {"shader", "vtk"}
            The GL backend.
        lighting : vislight.Lighting, optional
            The lighting to apply; by default :attr:`lighting` (the plot's own lights,
            taken over).

        Returns
        -------
        object
            The backend's handle.

        Examples
        --------
        >>> import pyvista as pv
        >>> pl = pv.Plotter(off_screen=True, window_size=(32, 24))
        >>> _ = pl.add_mesh(pv.Sphere())
        >>> _ = pl.vislight.apply()
        >>> pl.vislight.backend
        'shader'
        >>> pl.close()
        """
        from vislight.renderers.lighting import Lighting

        if lighting is not None and not isinstance(lighting, Lighting):
            raise TypeError(
                f"plotter.vislight.apply: lighting must be a Lighting, got {lighting!r}"
            )
        self.remove()
        if lighting is not None:
            self._lighting = lighting
        handle = self.lighting.apply(self.plotter, backend=backend)
        self._backend = backend
        return handle

    def remove(self) -> bool:
        """Undo :meth:`apply`: VTK's own lighting again. Returns whether anything was removed."""
        if self._backend is None or self._lighting is None:
            self._backend = None
            return False
        self._backend = None
        pl = self._plotter()
        if pl is None:
            return False
        return bool(self._lighting.remove(pl))

    # --- pictures -------------------------------------------------------
    def raytrace(self, **kwargs: Any) -> Any:
        """Ray trace the plot with :attr:`lighting`: :func:`vislight.raytrace`'s ``RenderResult``.

        Examples
        --------
        >>> import pyvista as pv
        >>> pl = pv.Plotter(off_screen=True, window_size=(32, 24))
        >>> _ = pl.add_mesh(pv.Sphere())
        >>> pl.vislight.raytrace(max_depth=0).image.shape
        (24, 32, 3)
        >>> pl.close()
        """
        from vislight.renderers.raytrace import raytrace

        return raytrace(self.plotter, self.lighting, **kwargs)

    def render(self, backend: str = "auto", **kwargs: Any) -> Any:
        """Render the plot with :attr:`lighting`: :func:`vislight.render`'s ``RenderResult``.

        Examples
        --------
        >>> import pyvista as pv
        >>> pl = pv.Plotter(off_screen=True, window_size=(32, 24))
        >>> _ = pl.add_mesh(pv.Sphere())
        >>> pl.vislight.render(backend="vtk").backend
        'vtk'
        >>> pl.close()
        """
        from vislight.renderers.dispatch import render

        return render(self.plotter, self.lighting, backend=backend, **kwargs)

    def shadow_mask(self, **kwargs: Any) -> Any:
        """:func:`vislight.shadow_mask` of the current view under :attr:`lighting`: ``(H, W, L)``.

        Examples
        --------
        >>> import pyvista as pv
        >>> import vislight as vl
        >>> pl = pv.Plotter(off_screen=True, window_size=(32, 24))
        >>> _ = pl.add_mesh(pv.Sphere())
        >>> pl.vislight.lighting = vl.Lighting([vl.PointLight((0, 0, 5))])
        >>> pl.vislight.shadow_mask().shape
        (24, 32, 1)
        >>> pl.close()
        """
        from vislight.shadows.visibility import shadow_mask

        return shadow_mask(self.plotter, self.lighting, **kwargs)

    def save_scene(self, path: str | Path, **kwargs: Any) -> Path:
        """Write the plot and :attr:`lighting` as a scene file (:func:`vislight.save_scene`).

        Examples
        --------
        >>> import os, tempfile
        >>> import pyvista as pv
        >>> pl = pv.Plotter(off_screen=True, window_size=(32, 24))
        >>> _ = pl.add_mesh(pv.Sphere())
        >>> p = pl.vislight.save_scene(os.path.join(tempfile.mkdtemp(), "s.toml"))
        >>> p.name
        's.toml'
        >>> pl.close()
        """
        from vislight.apps.scenefile import save_scene

        return save_scene(self.plotter, self.lighting, path, **kwargs)

    # --- PyVista's lifecycle --------------------------------------------
    def __plotter_close__(self) -> None:
        """Release the applied backend's handles when the plotter closes."""
        try:
            self.remove()
        finally:
            self._lighting = None

    def __repr__(self) -> str:
        return f"<plotter.vislight: backend={self._backend!r}>"
