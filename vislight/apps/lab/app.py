"""The lab's trame page and server: ``vislight lab``, and :class:`Lab` for scripts and Jupyter.

The page holds one flat state key per scalar of :data:`vislight.apps.lab.state.PARAMETERS`
(bound to the controls), mirrored into the URL's query (``window.history``) so
that a figure can be linked; the server renders both views off-screen with the
chosen backend and streams them as images (trame-vtk's remote view). All the
pages open on one server share one state: a lecture's projector and the
students' laptops show the same scene. A page opened with lab parameters in its
URL sets that state; one opened without keeps the current state and gets its URL.

Work per change, in order: validate (bad values are listed on the page, the last
good state stays), configure the views (values only change uniforms), push the
images, then, once the images are on their way, the ΔE to the exact reference and
the picked point's terms.

Examples
--------
>>> from vislight.apps.lab.app import Lab
>>> lab = Lab("?model=blinn-phong&shininess=8", size=(96, 72))
>>> lab.current["model"], lab.server.state.shininess
('blinn-phong', 8.0)
>>> "vl_shin" in lab.server.state.glsl_left
True
>>> lab.close()
"""

from __future__ import annotations

import argparse
import asyncio
import itertools
import math
import time
import webbrowser
from typing import Any

from vislight.apps.lab.state import (
    IGNORED,
    PARAMETERS,
    SCENES,
    LabError,
    LabState,
    Param,
    parse_query,
)
from vislight.apps.lab.terms import Pick, draw_vectors, pick, repick
from vislight.apps.lab.views import Views

__all__ = ["Lab", "OpenNetworkWarning", "add_arguments", "check_host", "run"]


class OpenNetworkWarning(UserWarning):
    """The lab is served on an interface other machines can reach."""


def check_host(host: Any, port: int = 0) -> str:
    """``host`` if the lab can be served on it; else a ``ValueError`` naming ``--host``.

    The name must resolve and be an address of this machine (it is bound once, on a
    free port, to find out). An address other machines can reach (``0.0.0.0``, ``::``,
    a network interface's address) gives an :class:`OpenNetworkWarning`: whoever can
    reach this machine on the port can use the lab, and it renders on this machine.

    Examples
    --------
    >>> from vislight.apps.lab.app import check_host
    >>> check_host("127.0.0.1")
    '127.0.0.1'
    >>> check_host("not a host!")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: --host: 'not a host!' is not a host name or address (...
    """
    import ipaddress
    import socket
    import warnings

    if not isinstance(host, str) or not host or "\0" in host:
        raise ValueError(f"--host: {host!r} is not a host name or address")
    try:
        infos = socket.getaddrinfo(host, None, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError) as exc:
        why = exc.strerror if isinstance(exc, socket.gaierror) else str(exc)
        raise ValueError(
            f"--host: {host!r} is not a host name or address ({why}); e.g. 127.0.0.1 "
            "(this machine only) or 0.0.0.0 (every interface)"
        ) from None
    family, _, _, _, address = infos[0]
    try:
        with socket.socket(family, socket.SOCK_STREAM) as sock:
            sock.bind((address[0], 0))
    except OSError as exc:
        raise ValueError(
            f"--host: cannot serve on {host!r} ({address[0]}): {exc.strerror or exc}; it must "
            "be an address of this machine"
        ) from None
    ip = ipaddress.ip_address(address[0].split("%")[0])
    if not ip.is_loopback:
        where = "every network interface" if ip.is_unspecified else f"{ip}"
        warnings.warn(
            f"--host {host}: the lab is open to the network ({where}): anyone who can reach "
            f"this machine{f' on port {port}' if port else ''} can use it and make it render; "
            "use --host 127.0.0.1 to keep it to this machine",
            OpenNetworkWarning,
            stacklevel=2,
        )
    return host


_COUNTER = itertools.count(1)
_TITLES = {"scene": "Scene", "model": "Model", "material": "Material", "light 1": "Light 1",
           "light 2": "Light 2", "compare": "Side by side"}  # fmt: skip
_UI_KEYS = [k for p in PARAMETERS for k in p.keys]


class Lab:
    """The lighting lab: a trame server, its page, and the two views.

    Parameters
    ----------
    query : str or mapping
        The initial state as URL parameters (``"?model=phong&shininess=4"``); bad
        ones are listed on the page and left at their defaults.
    scene : str, optional
        A named starting scene (:data:`vislight.apps.lab.state.SCENES`); ``query`` is
        applied on top of it.
    name : str, optional
        The trame server's name (one per lab; made up when omitted).
    size : (int, int)
        The views' initial size (the page resizes them).

    Attributes
    ----------
    server : trame_server.Server
    ui : trame layout
        In Jupyter: ``await lab.ui.ready`` then ``lab.ui`` shows the lab in the cell.
    views : Views
    current : LabState
        The state shown.
    """

    def __init__(
        self,
        query: str | Any = "",
        *,
        scene: str | None = None,
        name: str | None = None,
        size: tuple[int, int] = (640, 480),
    ) -> None:
        from trame.app import get_server

        import vislight.core.color  # noqa: F401  (colour-science loads once, before the first ΔE)

        if scene is not None and scene not in SCENES:
            raise ValueError(f"scene must be one of {', '.join(SCENES)}, got {scene!r}")
        self.server = get_server(name or f"vislight_lab_{next(_COUNTER)}", client_type="vue3")
        state, ctrl = self.server.state, self.server.controller
        base = SCENES[scene] if scene else ""
        initial, problems = parse_query(base)
        if query:
            extra, more = parse_query(query)
            initial = LabState(**{**dict(initial), **_changed(extra)})  # query over scene
            problems += more
        self.views = Views(size)
        self.current = initial
        self.picked: Pick | None = None
        self._pending: asyncio.Task | None = None
        self._followup: asyncio.Task | None = None
        self._applying = False
        self.timings: dict[str, float] = {}
        state.update(initial.to_ui())
        state.update(
            errors=problems, warnings=[], lab_query=initial.to_query(), glsl_left="",
            glsl_right="", glsl_side="left", de_left="", de_right="", title_left="",
            title_right="", pick=None, lab_url_nonce=0, lab_pending=False,
        )  # fmt: skip
        self._apply(initial, push=False)
        state.change(*_UI_KEYS)(self._on_controls)
        self._sizes: dict[str, tuple] = {}
        self._resized = False
        for side in ("left", "right"):
            window = self.views.view(side).render_window
            window.AddObserver("ModifiedEvent", lambda w, _e, s=side: self._on_resize(s, w))
        ctrl.on_server_bind.add(self._bind_routes)
        self.ui = self._build_ui()

    # --- changes --------------------------------------------------------
    def _on_controls(self, **values: Any) -> None:
        if self._applying:
            return
        flat = {k: values.get(k, self.server.state[k]) for k in _UI_KEYS}
        try:
            new = LabState.from_ui(flat)
        except LabError as exc:
            self.server.state.errors = exc.problems
            return
        if new["preset"] != self.current["preset"]:
            new = self.current.replace(preset=new["preset"])  # the preset's rows
        if new != self.current:  # a control moved (not the echo of a state set here)
            self.server.state.errors = []
            self.set_state(new)

    def set_state(self, new: LabState) -> None:
        """Show ``new``: configure the views now, push the images, then ΔE and the pick."""
        self._apply(new, push=True)

    def set_query(self, query: str) -> list[str]:
        """Apply URL parameters (as a page does on load); returns the problems listed."""
        new, problems = parse_query(query)
        self.server.state.errors = problems
        self._apply(new, push=True)
        return problems

    def _apply(self, new: LabState, *, push: bool) -> None:
        t0 = time.perf_counter()
        state = self.server.state
        old = self.current
        self.current = new
        self.views.configure(new)
        if self.picked is not None and (
            (old["mesh"], old["resolution"]) != (new["mesh"], new["resolution"])
            or (self.picked.side == "right" and new["compare"] == "none")
        ):
            self._show_pick(None)  # that point is on a surface no longer shown
        if new.to_ui() != {k: state[k] for k in _UI_KEYS}:
            self._applying = True
            try:
                state.update(new.to_ui())  # preset rows, URL values
            finally:
                self._applying = False
        state.lab_query = new.to_query()
        state.title_left = new.describe("left")
        state.title_right = new.describe("right")
        state.warnings = self._warnings(new)
        state.glsl_left = self._glsl("left")
        state.glsl_right = self._glsl("right") if new["compare"] != "none" else ""
        state.size_style = _size_style(new["size"])
        self.timings["configure"] = time.perf_counter() - t0
        if push:
            self.push()
            self._later()
        else:
            self._followups()

    def _warnings(self, new: LabState) -> list[str]:
        out = []
        for side, view in self.views.views():
            out += [f"{side} view: {w}" for w in view.warnings]
        if new["shadows"]:
            for side, view in self.views.views():
                if view.backend == "vtk":
                    out.append(
                        f"{side} view: shadows: backend vtk draws none here (the shader "
                        "backend and vl.raytrace do)"
                    )
        return out

    def _glsl(self, side: str) -> str:
        view = self.views.view(side)
        if view.state is None or view.lighting is None:
            return ""
        if view.backend != "shader":
            return (
                "// backend vtk: VTK's own shaders light this view; vislight generates no GLSL.\n"
                "// Choose backend shader to read the model's code."
            )
        handle = view.lighting.applied_to(view.plotter)
        text = handle.source(view.actor) if handle is not None else None
        return text or view.lighting.glsl(material=view.state.material())

    def push(self) -> None:
        """Send the views' images to the pages."""
        for side, _view in self.views.views():
            update = getattr(self.server.controller, f"view_{side}_update", None)
            if update is not None and update.exists():
                update()

    def _later(self, delay: float = 0.05) -> None:
        """ΔE and the picked point once the images are on their way (the newest wins)."""
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:
            self._followups()
            return
        if self._followup is not None and not self._followup.done():
            self._followup.cancel()
        self.server.state.lab_pending = True
        self._followup = loop.create_task(self._followups_soon(delay))

    async def _followups_soon(self, delay: float) -> None:
        await asyncio.sleep(delay)
        state = self.server.state
        try:
            jobs = self._delta_e_jobs()  # VTK: here, on the loop's thread
            loop = asyncio.get_running_loop()
            # numpy alone: in a worker thread, so that images keep streaming meanwhile
            texts = await loop.run_in_executor(None, _run_jobs, jobs)
            with state:
                self._show_delta_e(texts)
                self._repick()
        finally:
            if self._followup is asyncio.current_task():  # not replaced by a newer change
                state.lab_pending = False
                state.flush()
        if self.picked is not None or self._resized:
            self._resized = False
            self.push()  # the vectors moved with the light or the camera, or a view resized

    def _followups(self) -> None:
        """ΔE and the picked point, at once (no event loop: scripts, tests, start-up)."""
        t0 = time.perf_counter()
        self._show_delta_e(_run_jobs(self._delta_e_jobs()))
        self._repick()
        self.timings["followups"] = time.perf_counter() - t0

    def _delta_e_jobs(self) -> list[tuple[str, Any, Any]]:
        jobs = []
        for side, view in (("left", self.views.left), ("right", self.views.right)):
            if side == "right" and self.current["compare"] == "none":
                continue
            jobs.append((side, view.state, view.delta_e_job()))
        return jobs

    def _show_delta_e(self, texts: dict[str, str]) -> None:
        state = self.server.state
        state.de_left = texts.get("left", "")
        state.de_right = texts.get("right", "")

    def _repick(self) -> None:
        if self.picked is not None:
            self._show_pick(repick(self.views.view(self.picked.side), self.picked))

    def _on_resize(self, side: str, window: Any) -> None:
        size = tuple(window.GetSize())
        if self._sizes.get(side) != size:
            self._sizes[side] = size
            self._resized = True  # the page resized the view: a new image, ΔE, the pick
            self._later(delay=0.3)

    # --- picking --------------------------------------------------------
    def on_click(self, side: str, event: Any) -> None:
        """A click in a view: pick the surface point under it (background: clear)."""
        if not isinstance(event, dict) or "position" not in event:
            return
        pos = event["position"]
        try:
            x, y = float(pos["x"]), float(pos["y"])
        except (KeyError, TypeError, ValueError):
            return
        if not (math.isfinite(x) and math.isfinite(y)):
            return
        self.pick_at(side, x, y)

    def pick_at(self, side: str, x: float, y: float) -> Pick | None:
        """Pick at display ``(x, y)`` of the view on ``side``, draw the vectors, list the terms."""
        picked = pick(self.views.view(side), x, y, side=side)
        self._show_pick(picked)
        self.push()
        return picked

    def _show_pick(self, picked: Pick | None) -> None:
        self.picked = picked
        for _side, view in self.views.views():
            draw_vectors(view, picked)
        if self.current["compare"] == "none":
            draw_vectors(self.views.right, None)
        self.server.state.pick = None if picked is None else picked.to_dict()

    def on_start_animation(self, side: str) -> None:
        other = "right" if side == "left" else "left"
        view = getattr(self, f"_remote_{other}", None)
        if view is not None and self.current["compare"] != "none":
            view.start_animation()

    def on_end_animation(self, side: str) -> None:
        other = "right" if side == "left" else "left"
        view = getattr(self, f"_remote_{other}", None)
        if view is not None and self.current["compare"] != "none":
            view.stop_animation()
        self.push()
        self._later()

    # --- URL ------------------------------------------------------------
    def on_url(self, search: Any) -> None:
        """A page loaded: its URL's lab parameters set the state; none keeps it."""
        if not isinstance(search, str):
            return
        new, problems = parse_query(search)
        given = [k for k, _ in _pairs(search) if k.lower() not in IGNORED]
        if not given:  # keep the shared state; the page gets its URL
            self.server.state.lab_url_nonce += 1
            return
        self.server.state.errors = problems
        self._show_pick(None)  # a link is a new figure: no point picked yet
        self._apply(new, push=True)

    def _bind_routes(self, wslink_server: Any) -> None:
        """Answer the client's session-manager probe, which would log a 405 otherwise."""
        from aiohttp import web

        async def session(_request: Any) -> Any:
            return web.json_response({"sessionURL": "ws://USE_HOST/ws"})

        app = getattr(wslink_server, "app", None)
        if app is not None:
            app.router.add_post("/paraview/", session)

    # --- page -----------------------------------------------------------
    def _build_ui(self) -> Any:
        from trame.ui.vuetify3 import SinglePageWithDrawerLayout
        from trame.widgets import client, html
        from trame.widgets import vtk as vtk_widgets
        from trame.widgets import vuetify3 as v3

        server = self.server
        layout = SinglePageWithDrawerLayout(server, full_height=True)
        with layout:
            layout.title.set_text("vislight lab")
            server.state.trame__title = "vislight lab"
            client.ClientTriggers(mounted=(self.on_url, "[window.location.search]"))
            client.ClientStateChange(
                value="lab_query + '#' + lab_url_nonce",
                change="window.history.replaceState(null, '', window.location.pathname + "
                "(lab_query ? '?' + lab_query : ''))",
            )
            with layout.toolbar:
                v3.VSpacer()
                html.Code(
                    "?{{ lab_query }}",
                    id="lab-query",
                    classes="text-caption mr-4",
                    style="max-width: 60vw; overflow: hidden; white-space: nowrap;",
                )
            with layout.drawer as drawer:
                drawer.width = 360
                with v3.VExpansionPanels(
                    multiple=True,
                    variant="accordion",
                    v_model=("open_panels", ["scene", "material"]),
                ):
                    groups: dict[str, list[Param]] = {}
                    for p in PARAMETERS:
                        groups.setdefault(p.group, []).append(p)
                    for group, params in groups.items():
                        with v3.VExpansionPanel(value=group, title=_TITLES[group]):
                            with v3.VExpansionPanelText():
                                for p in params:
                                    _control(p, v3, html)
            with layout.content:
                with html.Div(classes="pa-2", style="display: flex; flex-direction: column;"):
                    with v3.VAlert(v_if="errors.length", type="error", density="compact",
                                   id="lab-errors", classes="mb-2"):  # fmt: skip
                        html.Div("{{ e }}", v_for="e in errors", key="e")
                    with v3.VAlert(v_if="warnings.length", type="warning", density="compact",
                                   id="lab-warnings", classes="mb-2"):  # fmt: skip
                        html.Div("{{ w }}", v_for="w in warnings", key="w")
                    with html.Div(
                        style="display: flex; gap: 8px; flex-wrap: nowrap;", id="lab-views"
                    ):
                        for side in ("left", "right"):
                            attrs = {"v_if": "compare != 'none'"} if side == "right" else {}
                            with html.Div(style="flex: 1 1 0; min-width: 0;", **attrs):
                                html.Div("{{ title_" + side + " }}", classes="text-subtitle-2")
                                html.Div("{{ lab_pending ? 'ΔE00: computing...' : de_" + side
                                         + " }}", classes="text-caption",
                                         id=f"de-{side}")  # fmt: skip
                                with html.Div(id=f"view-{side}", style=("size_style",),
                                              classes="lab-view"):  # fmt: skip
                                    remote = vtk_widgets.VtkRemoteView(
                                        self.views.view(side).render_window,
                                        ref=f"view_{side}",
                                        interactive_ratio=1,
                                        still_quality=100,
                                        interactive_quality=80,
                                        picking_modes=("['click']",),
                                        click=(lambda e, s=side: self.on_click(s, e),
                                               "[$event]"),
                                        interactor_events=("events",
                                                           ["StartAnimation", "EndAnimation"]),
                                        StartAnimation=(lambda s=side:
                                                        self.on_start_animation(s)),
                                        EndAnimation=lambda s=side: self.on_end_animation(s),
                                    )  # fmt: skip
                                    setattr(self, f"_remote_{side}", remote)
                                    setattr(server.controller, f"view_{side}_update",
                                            remote.update)  # fmt: skip
                    _pick_panel(v3, html)
                    with v3.VCard(classes="mt-2", variant="outlined"):
                        with v3.VCardTitle(classes="text-subtitle-1 d-flex"):
                            html.Span("GLSL vislight generated for the ")
                            with v3.VBtnToggle(v_model=("glsl_side", "left"), density="compact",
                                               mandatory=True, classes="mx-2"):  # fmt: skip
                                v3.VBtn("left", value="left", size="small")
                                v3.VBtn("right", value="right", size="small",
                                        disabled=("compare == 'none'",))  # fmt: skip
                            html.Span(" view")
                        html.Pre(
                            "{{ glsl_side == 'right' && glsl_right ? glsl_right : glsl_left }}",
                            id="lab-glsl",
                            style="max-height: 360px; overflow: auto; font-size: 11px;"
                            " padding: 8px; background: #f6f6f8;",
                        )
        return layout

    # --- running --------------------------------------------------------
    def start(self, host: str = "127.0.0.1", port: int = 8080, *, open_browser: bool = False,
              **kwargs: Any) -> Any:  # fmt: skip
        """Serve the lab (blocking) at ``http://host:port/``; opens a browser only if asked."""
        return self.server.start(
            host=host, port=port, open_browser=open_browser, timeout=0,
            show_connection_info=False, disable_logging=True, **kwargs,
        )  # fmt: skip

    def close(self) -> None:
        """Release the views (the server is stopped by its own loop)."""
        self.views.close()


def _pairs(search: str) -> list[tuple[str, str]]:
    from urllib.parse import parse_qsl

    return parse_qsl(search.lstrip("?"), keep_blank_values=True)


def _changed(state: LabState) -> dict[str, Any]:
    """The parameters of ``state`` that differ from the defaults."""
    default = LabState()
    return {k: v for k, v in state.items() if v != default[k]}


def _size_style(size: str) -> str:
    if size == "fit":
        return "width: 100%; height: 62vh; position: relative;"
    w, h = size.split("x")
    return f"width: {w}px; height: {h}px; position: relative; flex: none;"


def _run_jobs(jobs: list[tuple[str, Any, Any]]) -> dict[str, str]:
    """Run the ΔE jobs of :meth:`View.delta_e_job`: side -> the text the page shows."""
    return {side: _de_text(None if job is None else job(), st) for side, st, job in jobs}


def _de_text(stats: dict[str, float] | None, state: LabState | None) -> str:
    if state is None:
        return ""
    if stats is None:
        return f"ΔE00: no exact reference for the {state['mesh']}"
    return (
        f"ΔE00 against the exact {state['mesh']}: mean {stats['mean']:.2f}, "
        f"95% {stats['p95']:.2f}, max {stats['max']:.1f} ({stats['pixels']} pixels)"
    )


def _control(p: Param, v3: Any, html: Any) -> None:
    """The control(s) of one parameter."""
    label = p.name
    if p.light == 2 and p.name != "light2":
        show = {"v_if": "light2 != 'none'"}
    else:
        show = {}
    if p.name in ("position", "position2", "attenuation", "attenuation2", "cutoff",
                  "cutoff2", "exponent", "exponent2", "direction", "direction2"):  # fmt: skip
        kind_key = "light" if p.light == 1 else "light2"
        needs = {
            "position": "['point', 'spot']", "attenuation": "['point', 'spot']",
            "cutoff": "['spot']", "exponent": "['spot']", "direction": "['spot', 'distant']",
        }[p.name.rstrip("2")]  # fmt: skip
        show = {"v_if": f"{needs}.includes({kind_key})"}
    if p.name == "k":
        show = {"v_if": "model == 'blinn-phong'"}
    if p.name == "against":
        show = {"v_if": "compare != 'none' && compare != 'resolution'"}
    with html.Div(classes="mb-1", id=f"ctl-{p.name}", **show):
        if p.kind == "choice":
            v3.VSelect(
                v_model=(p.name, p.default), items=(list(p.choices),), label=label,
                density="compact", hide_details=True,
            )  # fmt: skip
        elif p.kind == "bool":
            v3.VSwitch(v_model=(p.name, p.default), label=label, density="compact",
                       hide_details=True, color="primary")  # fmt: skip
        elif p.kind == "size":
            v3.VTextField(v_model=(p.name, p.default), label=label, density="compact",
                          hide_details=True)  # fmt: skip
        elif p.kind in ("float", "int"):
            _slider(p, p.name, p.name, v3, html)
        else:
            html.Div(f"{label}", classes="text-caption")
            comps = {"vec3": "xyz", "color": "rgb", "triple": "abc"}[p.kind]
            for key, comp in zip(p.keys, comps, strict=True):
                _slider(p, key, comp, v3, html)


def _slider(p: Param, key: str, label: str, v3: Any, html: Any) -> None:
    lo, hi, step = p.slider
    if p.kind == "color":
        lo, hi, step = (0.0, 1.0, 0.01) if p.maximum == 1.0 else (0.0, 2.0, 0.01)
    default = p.ui(p.default)[key]
    fmt = key if p.kind == "int" else f"+Number({key}).toFixed(3)"
    with html.Div(id=f"ctl-{key}" if key != p.name else None):
        _vslider(v3, key, default, lo, hi, step, label, fmt)


def _vslider(
    v3: Any, key: str, default: Any, lo: float, hi: float, step: float, label: str, fmt: str
) -> None:
    v3.VSlider(
        v_model=(key, default),
        min=(f"Math.min({lo}, {key})",),
        max=(f"Math.max({hi}, {key})",),
        step=step,
        label=(f"`{label} ${{{fmt}}}`",),
        density="compact",
        hide_details=True,
    )


def _pick_panel(v3: Any, html: Any) -> None:
    with v3.VCard(classes="mt-2", variant="outlined", id="lab-pick"):
        v3.VCardTitle("The point under the cursor", classes="text-subtitle-1")
        with v3.VCardText():
            html.Div("Click a surface point in a view: n, l, v, r, h are drawn there and "
                     "every term of the sum is listed.", v_if="!pick")  # fmt: skip
            with html.Div(v_if="pick"):
                html.Div(
                    "{{ pick.side }} view, p = ("
                    "{{ pick.point.map(x => x.toFixed(3)).join(', ') }}), n = ("
                    "{{ pick.normal.map(x => x.toFixed(3)).join(', ') }})",
                    classes="text-caption",
                )
                html.Div("I = R_a I_a + sum_i [R_a L_a,i + f_att f_spot (R_d L_d,i max(n.l, 0)"
                         " + R_s L_s,i S)]", classes="text-caption font-weight-bold")  # fmt: skip
                with html.Table(id="lab-terms", style="font-size: 12px; border-collapse: "
                                "collapse; margin: 4px 0;"):  # fmt: skip
                    with html.Tr():
                        for head in ("term", "R", "G", "B"):
                            html.Th(head, style="text-align: left; padding: 0 10px 0 0;")
                    with html.Tr(v_for="row in pick.rows", key="row.term"):
                        html.Td("{{ row.term }}", style="padding-right: 10px;")
                        html.Td("{{ row.rgb[0].toFixed(4) }}", style="padding-right: 14px;")
                        html.Td("{{ row.rgb[1].toFixed(4) }}", style="padding-right: 14px;")
                        html.Td("{{ row.rgb[2].toFixed(4) }}", style="padding-right: 14px;")
                    with html.Tr(style="font-weight: bold;", id="lab-total"):
                        html.Td("sum I")
                        html.Td(
                            "{{ pick.total[i].toFixed(4) }}",
                            v_for="i in [0, 1, 2]",
                            key="i",
                            style="padding-right: 14px;",
                        )
                    with html.Tr(id="lab-pixel"):
                        html.Td("the pixel")
                        html.Td(
                            "{{ pick.pixel[i].toFixed(4) }}",
                            v_for="i in [0, 1, 2]",
                            key="i",
                            style="padding-right: 14px;",
                        )
                html.Pre(
                    "{{ l.formula.join('\\n') }}",
                    v_for="l in pick.lights",
                    key="l.index",
                    style="font-size: 11px; margin: 4px 0;",
                    classes="lab-formula",
                )
                html.Div("{{ pick.note }}", classes="text-caption")


# --------------------------------------------------------------------------------------
# the command line
# --------------------------------------------------------------------------------------
def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``vislight lab``."""
    parser.add_argument("--host", default="127.0.0.1", help="interface to serve on")
    parser.add_argument("--port", type=int, default=8080, help="port (0: any free one)")
    parser.add_argument("--scene", default=None, choices=sorted(SCENES),
                        help="a named starting scene (URL parameters apply on top)")  # fmt: skip
    parser.add_argument("--query", default="",
                        help="initial URL parameters, e.g. 'model=phong&shininess=4'")  # fmt: skip
    parser.add_argument("--open", action="store_true", help="open the system's browser")


def run(args: argparse.Namespace) -> int:
    """``vislight lab``: serve the lab until interrupted."""
    if not 0 <= args.port <= 65535:
        raise ValueError(f"port must be in 0..65535, got {args.port}")
    check_host(args.host, args.port)  # before the lab is built
    lab = Lab(args.query, scene=args.scene)
    problems = lab.server.state.errors
    for problem in problems:
        print(f"vislight lab: bad parameter: {problem}")
    if args.open:

        def _open(**_: Any) -> None:
            webbrowser.open(f"http://{args.host}:{lab.server.port}/")

        lab.server.controller.on_server_ready.add(_open)
    lab.server.controller.on_server_ready.add(
        lambda **_: print(
            f"vislight lab: serving http://{args.host}:{lab.server.port}/", flush=True
        )  # fmt: skip
    )
    lab.start(args.host, args.port, open_browser=False)
    return 0
