"""The page's Plotly figures, drawn from an :class:`~rotcyl.app.view.AppView`.

Each function takes the view and returns a Plotly figure as a plain dict (``data``,
``layout``, ``frames``; the form ``dcc.Graph`` sends to the browser, built without
``plotly.graph_objects``' validation, which costs seconds on the animation's frames);
none recomputes the physics. The mechanism figure carries its own animation (Plotly frames
played in the browser, with a play button and an angle scrubber), so moving the drawing
sends nothing to the server. Lengths are drawn in millimetres.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from rotcyl.app.sketch import PARTS, outlines
from rotcyl.app.view import AppView
from rotcyl.output.mechanism import sketch_dimensions

#: Frames of the mechanism animation over one revolution of the run.
FRAMES = 30
#: Shortest time a frame is shown [ms]; faster runs play in slow motion.
FRAME_MS = 60.0

_STYLE: dict[str, dict[str, object]] = {
    "plate": {"line": {"color": "#52667a", "width": 1.5}, "fill": "toself", "fillcolor": "#d9e2ec"},
    "grooves": {"line": {"color": "#52667a", "width": 1}},
    "cylinders": {"line": {"color": "#52667a", "width": 1.5}},
    "rod": {"line": {"color": "#e8a33d", "width": 4}},
    "piston1": {"line": {"color": "#7a4f10", "width": 1}, "fill": "toself", "fillcolor": "#e8a33d"},
    "piston2": {"line": {"color": "#7a4f10", "width": 1}, "fill": "toself", "fillcolor": "#e8a33d"},
    "rod_stone": {"line": {"color": "#7a4f10", "width": 1}, "fill": "toself", "fillcolor": "#e8a33d"},
    "aux_stone": {"line": {"color": "#173d27", "width": 1}, "fill": "toself", "fillcolor": "#2f7d4f"},
    "crank_circle": {"line": {"color": "#b03030", "width": 1, "dash": "dash"}},
    "crank": {"line": {"color": "#b03030", "width": 5}},
    "axes": {"line": {"color": "#1f4e99", "width": 1.5}},
}
_JOINT_NAMES = ["O", "E", "A", "B"]
_MM = 1e3

Figure = dict[str, Any]


def _list(values: np.ndarray) -> list[float | None]:
    """Values for the browser in mm, to 1e-4 mm: NaN (a break between polylines) as null."""
    return [None if not math.isfinite(v) else round(float(v), 4) for v in values]


def _traces(parts: dict[str, np.ndarray]) -> list[dict[str, Any]]:
    traces: list[dict[str, Any]] = []
    for name in PARTS:
        xz = parts[name] * _MM
        trace = {"type": "scatter", "x": _list(xz[:, 0]), "y": _list(xz[:, 1]), "name": name}
        if name == "joints":
            trace.update(mode="markers+text", text=_JOINT_NAMES, textposition="top right",
                         marker={"size": 8, "color": "black"}, hoverinfo="text+x+y")
        elif name == "axis_tips":
            trace.update(mode="text", text=["u", "w"], textfont={"color": "#1f4e99", "size": 14},
                         hoverinfo="text")
        else:
            trace.update(mode="lines", hoverinfo="name", **_STYLE[name])
        traces.append(trace)
    return traces


def animation_samples(view: AppView) -> tuple[np.ndarray, np.ndarray]:
    """Times [s] and block angles [rad] of the animation's frames.

    :data:`FRAMES` instants evenly spread over the run's first revolution, its end left out
    (it is the first frame again), or over the whole run if the block does not turn a full
    revolution forward; the angle read from the run.
    """
    t, phi = view.column("t"), view.column("phi_block")
    turned = phi[-1] >= phi[0] + 2.0 * math.pi and bool(np.all(np.diff(phi) > 0.0))
    # the revolution's end on the sampled angle (linear between samples: <= 1e-3 of a frame)
    end = float(np.interp(phi[0] + 2.0 * math.pi, phi, t)) if turned else t[-1]
    times = np.linspace(t[0], end, FRAMES, endpoint=not turned)
    return times, np.interp(times, t, phi)


def mechanism_figure(view: AppView) -> Figure:
    """The mechanism to scale, animated through the run's first revolution."""
    d = sketch_dimensions(view.config)
    times, angles = animation_samples(view)
    real_ms = 1e3 * (times[1] - times[0]) if times.size > 1 else FRAME_MS
    frame_ms = max(real_ms, FRAME_MS)
    frames = [
        {"data": _traces(outlines(d, float(phi))), "name": f"{k}", "traces": list(range(len(PARTS)))}
        for k, phi in enumerate(angles)
    ]
    reach = (d.extent + 0.6 * d.bore) * _MM
    steps = [
        {
            "args": [[f"{k}"], {"frame": {"duration": 0, "redraw": True}, "mode": "immediate"}],
            "label": f"{math.degrees(phi) % 360:.0f}",
            "method": "animate",
        }
        for k, phi in enumerate(angles)
    ]
    play = {"frame": {"duration": frame_ms, "redraw": True}, "fromcurrent": True, "mode": "immediate",
            "transition": {"duration": 0}}
    slow = f"{frame_ms / real_ms:.3g} x slower than real time" if real_ms > 0 else "the run stands still"
    layout = dict(
        title={"text": f"mechanism from t = {times[0]:.3g} s (play: {slow})"},
        showlegend=False,
        xaxis={"range": [-reach, reach], "title": "x [mm]", "constrain": "domain"},
        yaxis={"range": [-reach, reach], "title": "z [mm]", "scaleanchor": "x", "scaleratio": 1},
        margin={"l": 50, "r": 10, "t": 40, "b": 40},
        updatemenus=[
            {
                "type": "buttons", "showactive": False, "x": 0.0, "y": -0.12, "xanchor": "left",
                "buttons": [
                    {"label": "play", "method": "animate", "args": [None, play]},
                    {"label": "pause", "method": "animate",
                     "args": [[None], {"frame": {"duration": 0}, "mode": "immediate"}]},
                ],
            }
        ],
        sliders=[{"steps": steps, "x": 0.2, "len": 0.8, "y": -0.05,
                  "currentvalue": {"prefix": "phi [deg] = "}}],
    )
    return {"data": frames[0]["data"], "layout": layout, "frames": frames}


def _lines(title: str, xtitle: str, ytitle: str, series: list[tuple[str, np.ndarray, np.ndarray]]) -> Figure:
    data = [
        {"type": "scatter", "mode": "lines", "name": name, "x": np.asarray(x, float).tolist(),
         "y": np.asarray(y, float).tolist()}
        for name, x, y in series
    ]
    layout = {"title": {"text": title}, "xaxis": {"title": {"text": xtitle}},
              "yaxis": {"title": {"text": ytitle}}, "margin": {"l": 60, "r": 10, "t": 40, "b": 40},
              "legend": {"orientation": "h"}}
    return {"data": data, "layout": layout}


def speed_figure(view: AppView) -> Figure:
    """Block speed against time."""
    return _lines("block speed", "t [s]", "omega_block [rad/s]",
                  [("omega_block", view.column("t"), view.column("omega_block"))])


def piston_figure(view: AppView) -> Figure:
    """Piston-unit centre-of-mass velocity components against time."""
    t = view.column("t")
    return _lines("piston-unit velocity", "t [s]", "velocity [m/s]",
                  [("piston_vx", t, view.column("piston_vx")), ("piston_vz", t, view.column("piston_vz"))])


def inertia_figure(view: AppView) -> Figure:
    """Reduced inertia J against the block angle over the run's angles (mod 360 deg)."""
    if "reduced_inertia" not in view.run.column_names:
        return _empty("reduced inertia J(phi)", f"the {view.run.model} model has no reduced inertia")
    deg = np.degrees(view.column("phi_block")) % 360.0
    order = np.argsort(deg, kind="stable")
    return _lines("reduced inertia J(phi)", "phi [deg]", "J [kg m^2]",
                  [("reduced_inertia", deg[order], view.column("reduced_inertia")[order])])


def _empty(title: str, why: str) -> Figure:
    layout = {"title": {"text": title}, "xaxis": {"visible": False}, "yaxis": {"visible": False},
              "annotations": [{"text": why, "showarrow": False, "xref": "paper", "yref": "paper",
                               "x": 0.5, "y": 0.5}]}
    return {"data": [], "layout": layout}


_NO_AIR = "no [pneumatics] in this config: choose a compressed-air preset (shop-air)"


def pv_figure(view: AppView) -> Figure:
    """Both chambers' p-V loops over the run's last revolution (with air)."""
    if not view.has_air:
        return _empty("p-V loop", _NO_AIR)
    last = view.last_revolution()
    series = [(f"chamber {i}", view.column(f"V{i}")[last] * 1e6, view.column(f"p{i}")[last] * 1e-6) for i in (1, 2)]
    return _lines("p-V loop, last revolution", "V [cm^3]", "p [MPa abs]", series)


def torque_figure(view: AppView) -> Figure:
    """The air's torque on the block against the block angle, last revolution (with air)."""
    if not view.has_air:
        return _empty("air torque against angle", _NO_AIR)
    last = view.last_revolution()
    phi = view.column("phi_block")[last]
    deg = np.degrees(phi - phi[0]) + math.degrees(phi[0] % (2.0 * math.pi))
    return _lines("air torque, last revolution", "phi [deg]", "torque [N m]",
                  [("torque_pneumatic", deg, view.column("torque_pneumatic")[last])])
