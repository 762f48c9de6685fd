"""The Dash page: layout, its callbacks, and a local server.

``AppPage(configs)`` builds the page for one or more base configs (a dropdown chooses
one; its values set the sliders). Each slider has a number entry beside it, in the
slider's display unit, that shows its value at all times (no tooltip over the marks) and
takes a typed value (exact, not snapped to the steps). The first callback keeps sliders
and entries together and resets them when the base changes; the second runs the config
the sliders give and redraws every figure and the table; two buttons download the
config that ran (``config.toml``, which ``rotcyl simulate`` runs again) and its
``timeseries.csv``. A config the project refuses (:class:`~rotcyl.errors.ConfigError`)
or a failed solve shows its one-line message in the page, with the valve angles in the
sliders' degrees (:func:`~rotcyl.app.controls.in_slider_units`); nothing reaches the
browser as a traceback (the server runs without Dash's debug mode). Every request passes
:mod:`rotcyl.app.requests` first (Host, size, a registered callback's exact inputs) and,
in each callback, :mod:`rotcyl.app.values` (each value against its control).

Longer than 400 lines: the layout and its callbacks (controls, redraw, downloads) share
the control ids and the value checks built from that layout; apart, each would repeat them.

:meth:`AppPage.serve` runs the page on a threaded WSGI server bound to 127.0.0.1 by
default; ``port = 0`` takes a free port (the URL is passed to ``ready``).
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import dash
from dash import Input, Output, State, dcc, html

from rotcyl.app import figures
from rotcyl.app.controls import (
    CONTROLS,
    entries,
    in_slider_units,
    overrides,
    positions,
    run_config,
)
from rotcyl.app.requests import MAX_REQUEST_BYTES, RequestGuard
from rotcyl.app.values import ValueChecks, checked_callback
from rotcyl.app.view import NUMBERS, AppView, compute_view, download_text
from rotcyl.config.parameters import EngineConfig, preset_config, preset_names
from rotcyl.errors import ConfigError

#: The graphs of the page: (id, figure function).
GRAPHS: tuple[tuple[str, Callable[[AppView], Any]], ...] = (
    ("graph-mechanism", figures.mechanism_figure),
    ("graph-speed", figures.speed_figure),
    ("graph-piston", figures.piston_figure),
    ("graph-inertia", figures.inertia_figure),
    ("graph-pv", figures.pv_figure),
    ("graph-torque", figures.torque_figure),
)


def number_text(value: float) -> str:
    """A number as the page's table shows it (6 significant digits)."""
    return f"{value:.6g}"


class AppPage:
    """The interactive page for a set of base configs.

    Parameters
    ----------
    configs : mapping of str to EngineConfig
        Base configs by the name the dropdown shows; the first one is shown first.
    presets : sequence of str
        Shipped presets the dropdown offers besides, loaded when first chosen (a preset
        with a real gas imports CoolProp, which takes seconds).
    """

    def __init__(self, configs: Mapping[str, EngineConfig], presets: Sequence[str] = ()) -> None:
        if not configs:
            raise ConfigError("configs is empty: allowed is at least one base config")
        self.configs = dict(configs)
        self.names = list(self.configs) + [p for p in presets if p not in self.configs]
        self._last: tuple[tuple[Any, ...], AppView] | None = None  # the view shown last
        self._lock = threading.Lock()
        self.dash = dash.Dash(__name__, title="rotcyl", update_title=None)
        self.dash.layout = self._layout()
        # a slider is named as its entry's label names both ("bore [mm]")
        self.checks = ValueChecks(
            self.dash.layout, {c.dom_id: f"{c.label} [{c.unit}]" for c in CONTROLS}
        )
        self._callbacks()
        server = self.dash.server
        server.config["MAX_CONTENT_LENGTH"] = MAX_REQUEST_BYTES
        #: the gate of every request (Host, size, a registered callback's exact inputs)
        self.guard = RequestGuard(server.wsgi_app, lambda: self.dash.callback_map)
        server.wsgi_app = self.guard  # type: ignore[method-assign]

    # ----------------------------------------------------------------- computing

    def base(self, name: str) -> EngineConfig:
        """The base config ``name`` (a preset is loaded on first use and kept)."""
        if name not in self.configs:
            if name not in self.names:
                raise ConfigError(f"base = {name!r} is invalid: allowed are {', '.join(self.names)}")
            self.configs[name] = preset_config(name)
        return self.configs[name]

    def view(self, base: str, moved: Mapping[str, float | None]) -> AppView:
        """The page's answer for the base config ``base`` and slider positions ``moved``.

        Raises
        ------
        ConfigError
            The combination is refused; RuntimeError: the solver failed.
        """
        key = (base, *(moved.get(c.key) for c in CONTROLS))
        with self._lock:
            if self._last is not None and self._last[0] == key:
                return self._last[1]
        config = self.base(base)
        view = compute_view(run_config(config, overrides(config, moved)))
        with self._lock:
            self._last = (key, view)
        return view

    def download(self, what: str, base: str, moved: Mapping[str, float | None]) -> tuple[str, str]:
        """``(file name, text)`` of ``what`` of the run the page shows
        (:func:`~rotcyl.app.view.download_text`); ConfigError: a refused combination."""
        return download_text(self.view(base, moved), what)

    # ----------------------------------------------------------------- layout

    def _slider(self, control: Any, position: float | None, typed: float | None) -> html.Div:
        at = control.low if position is None else position
        head = html.Div(
            [
                html.Label(f"{control.label} [{control.unit}]", htmlFor=control.entry_id),
                dcc.Input(
                    id=control.entry_id, type="number", debounce=True, step="any",
                    value=control.entry_text(at) if typed is None else typed,
                    disabled=position is None,
                    style={"width": "88px"},  # no min/max: a value outside is clipped, shown
                ),
            ],
            style={"display": "flex", "justifyContent": "space-between", "alignItems": "center"},
        )
        return html.Div(
            [
                head,
                dcc.Slider(
                    id=control.dom_id, min=control.low, max=control.high, step=control.step,
                    value=at, disabled=position is None, marks=control.marks(),
                    allow_direct_input=False,
                ),
            ],
            className="control",
            style={"marginBottom": "6px"},
        )

    def _layout(self) -> html.Div:
        first = next(iter(self.configs))
        start, typed = positions(self.configs[first]), entries(self.configs[first])
        graphs = [
            dcc.Graph(id=name, style={"height": "380px"}, config={"displaylogo": False})
            for name, _ in GRAPHS
        ]
        rows = [
            html.Tr([html.Td(f"{label} [{unit}]"), html.Td("", id=f"number-{name}")])
            for name, label, unit in NUMBERS
        ]
        return html.Div(
            [
                html.H2("rotcyl: the engine with rotating cylinders"),
                html.Div(
                    [
                        html.Div(
                            [
                                html.Label("base config", htmlFor="base"),
                                dcc.Dropdown(id="base", options=self.names, value=first,
                                             clearable=False),
                                *[self._slider(c, start[c.key], typed[c.key]) for c in CONTROLS],
                            ],
                            style={"width": "330px", "flex": "none", "padding": "8px"},
                        ),
                        html.Div(
                            [
                                html.Div(id="status", style={"fontWeight": "bold"}),
                                html.Div(id="error", role="alert",
                                         style={"color": "#a00000", "whiteSpace": "pre-wrap"}),
                                html.Table(html.Tbody(rows), id="numbers"),
                                html.Div(
                                    [
                                        html.Button("download config.toml", id="download-config-button"),
                                        html.Button("download timeseries.csv", id="download-timeseries-button",
                                                    style={"marginLeft": "8px"}),
                                        dcc.Download(id="download-config"),
                                        dcc.Download(id="download-timeseries"),
                                    ],
                                    style={"margin": "6px 0"},
                                ),
                                html.Div(id="notes"),
                                dcc.Loading(
                                    html.Div(graphs, id="graphs", style={
                                        "display": "grid", "gridTemplateColumns": "1fr 1fr"}),
                                    type="circle", delay_show=400,
                                ),
                            ],
                            style={"flex": "1", "padding": "8px"},
                        ),
                    ],
                    style={"display": "flex"},
                ),
            ],
            style={"fontFamily": "sans-serif"},
        )

    # ----------------------------------------------------------------- callbacks

    def _callbacks(self) -> None:
        sliders = [c.dom_id for c in CONTROLS]
        entry_ids = [c.entry_id for c in CONTROLS]
        n = len(CONTROLS)

        base_input = [Input("base", "value")]
        control_inputs = [
            *base_input,
            *(Input(s, "value") for s in sliders),
            *(Input(e, "value") for e in entry_ids),
        ]

        @self.dash.callback(
            [Output(s, "value") for s in sliders]
            + [Output(s, "disabled") for s in sliders]
            + [Output(e, "value") for e in entry_ids]
            + [Output(e, "disabled") for e in entry_ids],
            *control_inputs,
            prevent_initial_call=True,
        )
        @checked_callback(self.checks, control_inputs, lambda _: [dash.no_update] * (4 * n))
        def controls(base: str, *values: Any) -> list[Any]:
            """The base resets sliders and entries; a slider sets its entry; a typed number
            sets its slider (a value out of range: the range's end, in both)."""
            keep = [dash.no_update] * (4 * n)
            trigger = dash.ctx.triggered_id
            if trigger == "base":
                try:
                    config = self.base(base)
                except ConfigError:
                    return keep
                start, typed = positions(config), entries(config)
                at = [c.low if start[c.key] is None else start[c.key] for c in CONTROLS]
                off = [start[c.key] is None for c in CONTROLS]
                shown = [
                    c.entry_text(p) if typed[c.key] is None else typed[c.key]
                    for c, p in zip(CONTROLS, at, strict=True)
                ]
                return at + off + shown + off
            out = list(keep)
            if trigger in sliders:
                i = sliders.index(trigger)
                if values[i] is not None:
                    out[2 * n + i] = CONTROLS[i].entry_text(float(values[i]))
            elif trigger in entry_ids:
                i = entry_ids.index(trigger)
                typed = values[n + i]
                if typed is None:  # emptied or not a number: show the slider's value again
                    out[2 * n + i] = CONTROLS[i].entry_text(float(values[i]))
                    return out
                position = CONTROLS[i].position_of(float(typed))
                out[i] = position
                if CONTROLS[i].shown(position) != float(typed):
                    out[2 * n + i] = CONTROLS[i].entry_text(position)
            return out

        for button, target, what in (
            ("download-config-button", "download-config", "config.toml"),
            ("download-timeseries-button", "download-timeseries", "timeseries.csv"),
        ):
            self._download_callback(button, target, what, sliders)

        outputs = (
            [Output(name, "figure") for name, _ in GRAPHS]
            + [Output(f"number-{name}", "children") for name, _, _ in NUMBERS]
            + [Output("status", "children"), Output("error", "children"), Output("notes", "children"),
               Output("graphs", "style")]
        )

        slider_inputs = [Input(s, "value") for s in sliders]
        style_state = State("graphs", "style")

        def refused(message: str, style: dict[str, Any] | None = None) -> list[Any]:
            shown = {**(style or {}), "opacity": 0.35}
            blank = [""] * len(NUMBERS)
            return [dash.no_update] * len(GRAPHS) + blank + [
                "not run: the values are refused", message, "", shown]

        @self.dash.callback(outputs, *base_input, slider_inputs, style_state)
        @checked_callback(self.checks, [*base_input, *slider_inputs, style_state], refused)
        def redraw(base: str, *rest: Any) -> list[Any]:
            values, style = rest[:-1], rest[-1]  # Dash passes the slider values one by one
            moved = {c.key: v for c, v in zip(CONTROLS, values, strict=True)}
            style = dict(style or {})
            try:
                view = self.view(base, moved)
            except (ConfigError, RuntimeError, ValueError) as exc:
                message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
                return refused(in_slider_units(message), style)
            style["opacity"] = 1.0
            shown = [number_text(view.numbers[n]) if n in view.numbers else "" for n, _, _ in NUMBERS]
            status = f"{view.run.model} run of {view.numbers['t_end']:.4g} s"
            notes = [html.P(line) for line in view.notes]
            return [make(view) for _, make in GRAPHS] + shown + [status, "", notes, style]

    def _download_callback(self, button: str, target: str, what: str, sliders: list[str]) -> None:
        dependencies = [
            Input(button, "n_clicks"),
            State("base", "value"),
            *(State(s, "value") for s in sliders),
        ]

        # outputs as a list, as every callback of the page declares them (the request gate)
        @self.dash.callback([Output(target, "data")], *dependencies, prevent_initial_call=True)
        @checked_callback(self.checks, dependencies, lambda _: [dash.no_update])
        def download(_clicks: int, base: str, *values: Any) -> Any:
            moved = {c.key: v for c, v in zip(CONTROLS, values, strict=True)}
            try:
                name, text = self.download(what, base, moved)
            except (ConfigError, RuntimeError, ValueError):
                return [dash.no_update]  # a refused combination: its message is shown already
            return [dcc.send_string(text, name)]

    # ----------------------------------------------------------------- serving

    def serve(
        self,
        host: str = "127.0.0.1",
        port: int = 8050,
        ready: Callable[[str], None] | None = None,
    ) -> None:
        """Serve the page until interrupted (KeyboardInterrupt or a signal turned into one).

        Parameters
        ----------
        host : str
            Address to bind; 127.0.0.1 (this machine only) by default.
        port : int
            TCP port; 0 takes a free one.
        ready : callable, optional
            Called with the page's URL once the server listens.

        Raises
        ------
        OSError
            The address cannot be bound (e.g. the port is in use).
        """
        import socket
        import socketserver

        from werkzeug.serving import make_server

        logging.getLogger("werkzeug").setLevel(logging.ERROR)
        self.guard.allow_host(host)  # the Host header of the bound name is answered too
        # bound here, so a port in use is an OSError for the caller (werkzeug would print
        # and exit the process); werkzeug serves on this socket
        family = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0][0]
        listening = socket.create_server((host, port), family=family)
        try:
            server = make_server(host, port, self.dash.server, threaded=True, fd=listening.fileno())
            try:
                if ready is not None:
                    ready(f"http://{host}:{listening.getsockname()[1]}/")
                # the standard library's loop: werkzeug's override swallows KeyboardInterrupt,
                # and the caller is to see the interruption (the CLI's exit code 128 + signal)
                socketserver.BaseServer.serve_forever(server)
            finally:
                server.server_close()
        finally:
            listening.close()


def app_page(config: EngineConfig | str = "paper") -> AppPage:
    """The interactive page of ``rotcyl app``: sliders in, live figures out.

    Parameters
    ----------
    config : EngineConfig or str
        The base config shown first: a shipped preset's name, or a config (named
        ``config`` in the page's dropdown). The dropdown offers the shipped presets too.

    Returns
    -------
    AppPage
        ``.serve(host="127.0.0.1", port=8050)`` runs it until interrupted; ``.dash`` is the
        Dash app (a WSGI app in ``.dash.server``); ``.view(base, positions)`` computes
        what the page shows for slider positions.

    Raises
    ------
    ConfigError
        An unknown preset name.

    Examples
    --------
    >>> import rotcyl
    >>> page = rotcyl.app_page("paper")
    >>> page.names[:4]
    ['paper', 'pneumobil', 'shop-air', 'steel']
    >>> view = page.view("paper", {"initial.omega_block": 30.0})
    >>> view.config.simulation.t_end == 2 * (2 * 3.141592653589793) / 30.0
    True
    >>> round(view.numbers["omega_mean"], 3), view.run.model
    (30.0, 'rigid')
    """
    if isinstance(config, str):
        first = {config: preset_config(config)}
    else:
        first = {"config": config}
    return AppPage(first, presets=preset_names())
