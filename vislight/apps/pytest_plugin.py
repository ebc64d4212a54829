"""``pytest --vislight-backend=shader``: a project's PyVista image tests under vislight.

Registered as a ``pytest11`` entry point, so it is there in every pytest run once
vislight is installed, and does nothing unless the option is given. With
``--vislight-backend=vtk`` or ``=shader``, every ``pyvista.Plotter`` is taken over
(``plotter.vislight.apply(backend=...)``: its own lights, through
:meth:`vislight.Lighting.from_plotter`) when it is shown, before pytest-pyvista's
``verify_image_cache`` compares its picture with the cached one. The project's image
cache then tells what vislight changes in its figures; every
:class:`vislight.ApproximationWarning` is a pytest warning naming the actor and the
property drawn differently.

Examples
--------
>>> from vislight.apps import pytest_plugin
>>> pytest_plugin.BACKENDS
('vtk', 'shader')
"""

from __future__ import annotations

from typing import Any

#: The backends the option takes (the GL ones: pytest-pyvista compares GL screenshots).
BACKENDS = ("vtk", "shader")

_STATE: dict[str, Any] = {}


def pytest_addoption(parser: Any) -> None:
    """Add ``--vislight-backend``."""
    group = parser.getgroup("vislight")
    group.addoption(
        "--vislight-backend",
        choices=BACKENDS,
        default=None,
        help="take over every PyVista plotter with this vislight backend when it is shown "
        "(before pytest-pyvista compares its image)",
    )


def take_over(plotter: Any, backend: str) -> None:
    """Apply ``backend`` to ``plotter`` with its own lights, unless it already has it.

    Examples
    --------
    >>> import pyvista as pv
    >>> from vislight.apps.pytest_plugin import take_over
    >>> pl = pv.Plotter(off_screen=True, window_size=(32, 24))
    >>> _ = pl.add_mesh(pv.Sphere())
    >>> take_over(pl, "vtk")
    >>> pl.vislight.backend
    'vtk'
    >>> pl.close()
    """
    import vislight.apps.plugin  # noqa: F401  (registers plotter.vislight)

    if getattr(plotter, "render_window", None) is None:  # closed: nothing to take over
        return
    component = plotter.vislight
    if component.backend != backend:
        component.apply(backend=backend)


def pytest_configure(config: Any) -> None:
    """Wrap ``pyvista.Plotter.show`` so that each shown plotter is taken over first."""
    backend = config.getoption("vislight_backend", default=None)
    if backend is None:
        return
    import pyvista as pv

    original = pv.Plotter.show

    def show(self: Any, *args: Any, **kwargs: Any) -> Any:
        take_over(self, backend)
        return original(self, *args, **kwargs)

    show.__wrapped__ = original  # type: ignore[attr-defined]
    _STATE["show"] = original
    pv.Plotter.show = show


def pytest_report_header(config: Any) -> str | None:
    """Say which backend takes the plots over."""
    backend = config.getoption("vislight_backend", default=None)
    if backend is None:
        return None
    return f"vislight: every PyVista plotter taken over with backend={backend!r}"


def pytest_unconfigure(config: Any) -> None:
    """Restore ``pyvista.Plotter.show``."""
    original = _STATE.pop("show", None)
    if original is not None:
        import pyvista as pv

        pv.Plotter.show = original
