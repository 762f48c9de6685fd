"""The Dash page: layout, the two callbacks, and a local server.

``AppPage(configs)`` builds the page for one or more base configs (a dropdown chooses
one; its values set the sliders). The first callback resets the sliders when the base
changes; the second runs the config the sliders give and redraws every figure and the
table. A config the project refuses (:class:`~rotcyl.errors.ConfigError`) or a
failed solve shows its one-line message in the page; nothing reaches the browser as a
traceback (the server runs without Dash's debug mode).

:meth:`AppPage.serve` runs the page on a threaded WSGI server bound to 127.0.0.1 by
default; ``port = 0`` takes a free port (the URL is passed to ``ready``).
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import dash
from dash import Input, Output, State, dcc, html

from rotcyl.app import figures
from rotcyl.app.controls import CONTROLS, overrides, positions, run_config
from rotcyl.app.view import NUMBERS, AppView, compute_view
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
        self.dash = dash.Dash(__name__, title="rotcyl", update_title=None)
        self.dash.layout = self._layout()
        self._callbacks()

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
        config = self.base(base)
        return compute_view(run_config(config, overrides(config, moved)))

    # ----------------------------------------------------------------- layout

    def _slider(self, control: Any, position: float | None) -> html.Div:
        return html.Div(
            [
                html.Label(f"{control.label} [{'log10 ' if control.log else ''}{control.unit}]",
                           htmlFor=control.dom_id),
                dcc.Slider(
                    id=control.dom_id, min=control.low, max=control.high, step=control.step,
                    value=control.low if position is None else position, disabled=position is None,
                    marks=control.marks(), tooltip={"placement": "bottom", "always_visible": False},
                    allow_direct_input=False,
                ),
            ],
            className="control",
            style={"marginBottom": "6px"},
        )

    def _layout(self) -> html.Div:
        first = next(iter(self.configs))
        start = positions(self.configs[first])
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
                                *[self._slider(c, start[c.key]) for c in CONTROLS],
                            ],
                            style={"width": "330px", "flex": "none", "padding": "8px"},
                        ),
                        html.Div(
                            [
                                html.Div(id="status", style={"fontWeight": "bold"}),
                                html.Div(id="error", role="alert",
                                         style={"color": "#a00000", "whiteSpace": "pre-wrap"}),
                                html.Table(html.Tbody(rows), id="numbers"),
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

        @self.dash.callback(
            [Output(s, "value") for s in sliders] + [Output(s, "disabled") for s in sliders],
            Input("base", "value"),
            prevent_initial_call=True,
        )
        def reset(base: str) -> list[Any]:
            try:
                start = positions(self.base(base))
            except ConfigError:
                return [dash.no_update] * (2 * len(CONTROLS))
            values = [c.low if start[c.key] is None else start[c.key] for c in CONTROLS]
            return values + [start[c.key] is None for c in CONTROLS]

        outputs = (
            [Output(name, "figure") for name, _ in GRAPHS]
            + [Output(f"number-{name}", "children") for name, _, _ in NUMBERS]
            + [Output("status", "children"), Output("error", "children"), Output("notes", "children"),
               Output("graphs", "style")]
        )

        @self.dash.callback(
            outputs,
            Input("base", "value"),
            [Input(s, "value") for s in sliders],
            State("graphs", "style"),
        )
        def redraw(base: str, *rest: Any) -> list[Any]:
            values, style = rest[:-1], rest[-1]  # Dash passes the slider values one by one
            moved = {c.key: v for c, v in zip(CONTROLS, values, strict=True)}
            style = dict(style or {})
            try:
                view = self.view(base, moved)
            except (ConfigError, RuntimeError, ValueError) as exc:
                style["opacity"] = 0.35
                blank = [""] * len(NUMBERS)
                message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
                return [dash.no_update] * len(GRAPHS) + blank + [
                    "not run: the values are refused", message, "", style]
            style["opacity"] = 1.0
            shown = [number_text(view.numbers[n]) if n in view.numbers else "" for n, _, _ in NUMBERS]
            status = f"{view.run.model} run of {view.numbers['t_end']:.4g} s"
            notes = [html.P(line) for line in view.notes]
            return [make(view) for _, make in GRAPHS] + shown + [status, "", notes, style]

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
