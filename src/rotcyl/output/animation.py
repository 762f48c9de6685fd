"""Drawing and writing an :class:`rotcyl.output.animation_plan.Animation`: GIF, MP4, HTML.

A frame of a run is two figures side by side, rendered to pixels and joined: on the
left :func:`rotcyl.output.mechanism.plot_mechanism` at the frame's block angle (the
single whole-engine panel, chambers shaded by pressure for a compressed-air run), on
the right the block speed against time and, for a compressed-air run, the chamber
pressures against time and the p-V loops, each with a marker at the frame. A frame of
the modes is one figure, a bar panel per mode, the bars at ``shape * cos(phase)``.

The HTML page has every frame as a PNG ``data:`` URI and a small inline player (play,
pause, step, a slider): no script, style or image from anywhere else. The files are
written by :mod:`rotcyl.output.animation_files`.
"""

from __future__ import annotations

import base64
import io
import math
from collections.abc import Iterator
from typing import TYPE_CHECKING

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()

import numpy as np  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from rotcyl.output.animation_plan import HTML_HEAD  # noqa: E402
from rotcyl.output.mechanism import plot_mechanism  # noqa: E402

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.output.animation_plan import Animation

#: Size of the data panel beside the mechanism [in] (the mechanism figure is 6.6 x 6.2).
_PANEL_SIZE = (5.4, 6.2)


def render(fig: Figure, dpi: int) -> np.ndarray:
    """``fig`` rendered by Agg at ``dpi``: an RGB array (height, width, 3), uint8."""
    canvas = FigureCanvasAgg(fig)
    fig.set_dpi(dpi)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def _render_fixed(fig: Figure, dpi: int) -> np.ndarray:
    """Render a panel whose layout is computed on its first draw and then kept, so the
    axes stay put from frame to frame (and the layout is not solved again each frame)."""
    image = render(fig, dpi)
    if fig.get_layout_engine() is not None:
        fig.set_layout_engine("none")
    return image


def _join(left: np.ndarray, right: np.ndarray | None) -> np.ndarray:
    """Side by side on white, padded to even width and height (H.264 needs them even)."""
    parts = [left] if right is None else [left, right]
    height = max(p.shape[0] for p in parts)
    width = sum(p.shape[1] for p in parts)
    out = np.full((height + height % 2, width + width % 2, 3), 255, dtype=np.uint8)
    x = 0
    for p in parts:
        out[: p.shape[0], x : x + p.shape[1]] = p
        x += p.shape[1]
    return out


def _drawn_angle(anim: Animation, k: int) -> float:
    """The block angle of frame ``k`` in [0, 2 pi) [rad]: the same drawing as the run's
    unwrapped angle, titled with the angle within the revolution."""
    return float(np.mod(anim.frames["phi_block"][k], 2.0 * math.pi))


def _pressures(anim: Animation, k: int) -> tuple[float, float] | None:
    if "p1" in anim.frames and "p2" in anim.frames:
        return float(anim.frames["p1"][k]), float(anim.frames["p2"][k])
    return None


class RunPanel:
    """The time and p-V panels of a run, drawn once; :meth:`at` moves the markers."""

    def __init__(self, anim: Animation) -> None:
        s = anim.series
        air = all(n in s for n in ("p1", "p2", "V1", "V2"))
        self.anim = anim
        self.fig = Figure(figsize=_PANEL_SIZE, layout="constrained")
        axes = self.fig.subplots(3 if air else 1, 1, squeeze=False)[:, 0]
        speed = axes[0]
        speed.plot(s["t"], s["omega_block"], color="C0", lw=1.0)
        speed.set_xlabel("t [s]")
        speed.set_ylabel("block speed [rad/s]")
        speed.grid(True, alpha=0.3)
        (self.speed_dot,) = speed.plot([], [], "o", color="C3", ms=6, gid="marker:omega_block")
        self.markers: list[tuple[object, str, str | None]] = [(self.speed_dot, "omega_block", None)]
        if air:
            pressure, loop = axes[1], axes[2]
            for i, colour in ((1, "C0"), (2, "C1")):
                pressure.plot(s["t"], s[f"p{i}"] / 1e5, color=colour, lw=1.0, label=f"p{i}")
                loop.plot(
                    1e6 * s[f"V{i}"], s[f"p{i}"] / 1e5, color=colour, lw=0.8, label=f"chamber {i}"
                )
                (dot,) = pressure.plot([], [], "o", color=colour, mec="k", ms=6, gid=f"marker:p{i}")
                (pv,) = loop.plot([], [], "o", color=colour, mec="k", ms=7, gid=f"marker:pv{i}")
                self.markers += [(dot, f"p{i}", None), (pv, f"p{i}", f"V{i}")]
            pressure.set_xlabel("t [s]")
            pressure.set_ylabel("chamber pressure [bar abs]")
            pressure.legend(loc="upper right", fontsize="small")
            pressure.grid(True, alpha=0.3)
            loop.set_xlabel("chamber volume [cm³]")
            loop.set_ylabel("pressure [bar abs]")
            loop.legend(loc="upper right", fontsize="small")
            loop.grid(True, alpha=0.3)
        self.title = self.fig.suptitle("", fontsize=10)

    def at(self, k: int, dpi: int) -> np.ndarray:
        f, t = self.anim.frames, float(self.anim.frame_times[k])
        for line, name, volume in self.markers:
            if volume is None:
                y = f[name][k] / (1e5 if name.startswith("p") else 1.0)
                line.set_data([t], [y])  # type: ignore[attr-defined]
            else:
                line.set_data([1e6 * f[volume][k]], [f[name][k] / 1e5])  # type: ignore[attr-defined]
        self.title.set_text(
            f"t = {t:.4f} s, real-time factor {self.anim.speed:g} ({self.anim.fps} fps)"
        )
        return _render_fixed(self.fig, dpi)


class ModesPanel:
    """A bar panel per mode; :meth:`at` sets the bars to ``shape * cos(phase)``."""

    _LABELS = {
        "phi_block": "block\nangle",
        "theta_out1": "output 1\nangle",
        "theta_out2": "output 2\nangle",
        "piston_x": "piston\nstroke",
    }

    def __init__(self, anim: Animation) -> None:
        self.anim = anim
        modes = anim.modes
        self.fig = Figure(figsize=(7.0, 1.0 + 2.0 * len(modes)), layout="constrained")
        axes = self.fig.subplots(len(modes), 1, squeeze=False)[:, 0]
        self.bars = []
        period = anim.frame_count / anim.fps
        for axis, mode in zip(axes, modes, strict=True):
            names = list(mode["shape"])
            values = np.array([mode["shape"][n] for n in names])
            bars = axis.bar(range(len(names)), values, color="C0", gid=f"mode:{mode['number']}")
            axis.set_xticks(range(len(names)), [self._LABELS.get(n, n) for n in names])
            top = max(float(np.max(np.abs(values))), 1e-12) * 1.1
            axis.set_ylim(-top, top)
            axis.axhline(0.0, color="k", lw=0.6)
            axis.set_ylabel("shape [-]")
            axis.grid(True, axis="y", alpha=0.3)
            axis.set_title(
                f"mode {mode['number']} ({mode['spring']}): {mode['frequency_hz']:.4g} Hz, "
                f"shown {mode['frequency_hz'] * period:.3g}x slower",
                fontsize="medium",
            )
            self.bars.append((bars, values))
        self.fig.suptitle(f"Mode shapes about steady rotation at {anim.speed_rad_s:.4g} rad/s")

    def at(self, k: int, dpi: int) -> np.ndarray:
        c = math.cos(float(self.anim.frame_times[k]))
        for bars, values in self.bars:
            for bar, v in zip(bars, values, strict=True):
                bar.set_height(v * c)
                bar.set_color("C0" if v * c >= 0.0 else "C3")
        return _render_fixed(self.fig, dpi)


def frames(anim: Animation, dpi: int = 80) -> Iterator[np.ndarray]:
    """Every frame of ``anim`` in order, as RGB arrays of one size."""
    if anim.kind == "modes":
        modes = ModesPanel(anim)
        for k in range(anim.frame_count):
            yield _join(modes.at(k, dpi), None)
        return
    panel = RunPanel(anim)
    for k in range(anim.frame_count):
        phi = _drawn_angle(anim, k)
        mech = plot_mechanism(anim.config, phi, detail=False, pressures=_pressures(anim, k))
        yield _join(render(mech, dpi), panel.at(k, dpi))


def render_frame(anim: Animation, index: int, dpi: int = 80) -> np.ndarray:
    """Frame ``index`` of ``anim`` (0-based) as an RGB array."""
    if not 0 <= index < anim.frame_count:
        raise IndexError(f"index = {index} is invalid: allowed is 0 <= index < {anim.frame_count}")
    if anim.kind == "modes":
        return _join(ModesPanel(anim).at(index, dpi), None)
    phi = _drawn_angle(anim, index)
    mech = plot_mechanism(anim.config, phi, detail=False, pressures=_pressures(anim, index))
    return _join(render(mech, dpi), RunPanel(anim).at(index, dpi))


def frame_figure(anim: Animation, index: int = 0, dpi: int = 80) -> Figure:
    """Frame ``index`` of ``anim`` as a Matplotlib figure (the image, no axes)."""
    image = render_frame(anim, index, dpi=dpi)
    height, width = image.shape[:2]
    fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.imshow(image)
    ax.set_axis_off()
    return fig


def _png(image: np.ndarray) -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(image).save(buf, format="PNG", optimize=False)
    return buf.getvalue()


#: The inline player: frames from ``data-frames`` of its element, no external resource.
_PLAYER_JS = """
(function(){
  var box=document.getElementById('%(id)s');
  var frames=JSON.parse(box.getAttribute('data-frames'));
  var img=box.querySelector('img'), slider=box.querySelector('input'),
      label=box.querySelector('span'), button=box.querySelector('button.play');
  var k=0, timer=null, dt=1000/%(fps)d;
  function show(i){k=(i+frames.length)%%frames.length; img.src='data:image/png;base64,'+frames[k];
    slider.value=k; label.textContent='frame '+(k+1)+' / '+frames.length;}
  function play(){ if(timer){clearInterval(timer);timer=null;button.textContent='play';}
    else{timer=setInterval(function(){show(k+1);},dt);button.textContent='pause';} }
  button.onclick=play;
  box.querySelector('button.prev').onclick=function(){show(k-1);};
  box.querySelector('button.next').onclick=function(){show(k+1);};
  slider.oninput=function(){show(parseInt(slider.value,10));};
  show(0);
})();
"""


def animation_player(anim: Animation, dpi: int = 80, element_id: str | None = None) -> str:
    """An HTML fragment that plays ``anim`` (frames embedded as PNG, inline script); its
    element id is ``element_id`` or a new random one (several players on one page)."""
    import json
    import uuid

    element_id = element_id or f"rotcyl-animation-{uuid.uuid4().hex[:12]}"

    encoded = [base64.b64encode(_png(f)).decode("ascii") for f in frames(anim, dpi)]
    data = json.dumps(encoded).replace("&", "&amp;").replace("'", "&#39;")
    first = encoded[0]
    script = _PLAYER_JS % {"id": element_id, "fps": anim.fps}
    return (
        f"<div id='{element_id}' class='rotcyl-animation' data-fps='{anim.fps}' "
        f"data-frame-count='{anim.frame_count}' data-frames='{data}'>"
        f"<img alt='animation frame' src='data:image/png;base64,{first}' "
        "style='max-width:100%'><br>"
        "<button class='prev' type='button'>&lt;</button>"
        "<button class='play' type='button'>play</button>"
        "<button class='next' type='button'>&gt;</button> "
        f"<input type='range' min='0' max='{anim.frame_count - 1}' value='0' "
        "style='width:50%'> <span></span>"
        f"<p>{_escape(anim.message)}</p></div><script>{script}</script>"
    )


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def animation_html(anim: Animation, dpi: int = 80) -> str:
    """``anim`` as one self-contained HTML page."""
    return (
        HTML_HEAD + "<title>rotcyl animation</title></head>"
        "<body style='font-family:sans-serif'>"
        f"{animation_player(anim, dpi)}</body></html>\n"
    )
