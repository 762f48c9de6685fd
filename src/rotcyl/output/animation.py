"""Drawing and writing an :class:`rotcyl.studies.animation.Animation`: GIF, MP4, HTML.

A frame of a run is two figures side by side, rendered to pixels and joined: on the
left :func:`rotcyl.output.mechanism.plot_mechanism` at the frame's block angle (the
single whole-engine panel, chambers shaded by pressure for a compressed-air run), on
the right the block speed against time and, for a compressed-air run, the chamber
pressures against time and the p-V loops, each with a marker at the frame. A frame of
the modes is one figure, a bar panel per mode, the bars at ``shape * cos(phase)``.

Writers: GIF through Pillow (frame times in whole centiseconds, so ``fps`` must be one
of :data:`~rotcyl.studies.animation.GIF_FRAME_RATES`), MP4 (H.264, yuv420p) through the
ffmpeg binary the ``imageio-ffmpeg`` package ships, HTML as one page with every frame a
PNG ``data:`` URI and a small inline player (play, pause, step, a slider): no script,
style or image from anywhere else. Every file carries ``written by rotcyl`` (a GIF
comment, an MP4 ``comment`` tag, an HTML ``meta``), so a later ``overwrite`` replaces only
a file rotcyl wrote.
"""

from __future__ import annotations

import base64
import io
import math
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()

import numpy as np  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from rotcyl.output.mechanism import plot_mechanism  # noqa: E402
from rotcyl.parameters import ConfigError  # noqa: E402
from rotcyl.results import OutputError  # noqa: E402
from rotcyl.studies.animation import FORMATS, GIF_FRAME_RATES  # noqa: E402

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.studies.animation import Animation

#: The mark every animation file carries (see the module docstring).
MARK = "written by rotcyl"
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
        phi = float(anim.frames["phi_block"][k])
        mech = plot_mechanism(anim.config, phi, detail=False, pressures=_pressures(anim, k))
        yield _join(render(mech, dpi), panel.at(k, dpi))


def render_frame(anim: Animation, index: int, dpi: int = 80) -> np.ndarray:
    """Frame ``index`` of ``anim`` (0-based) as an RGB array."""
    if not 0 <= index < anim.frame_count:
        raise IndexError(f"index = {index} is invalid: allowed is 0 <= index < {anim.frame_count}")
    if anim.kind == "modes":
        return _join(ModesPanel(anim).at(index, dpi), None)
    phi = float(anim.frames["phi_block"][index])
    mech = plot_mechanism(anim.config, phi, detail=False, pressures=_pressures(anim, index))
    return _join(render(mech, dpi), RunPanel(anim).at(index, dpi))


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


def animation_player(anim: Animation, dpi: int = 80, element_id: str = "rotcyl-animation") -> str:
    """An HTML fragment that plays ``anim`` (frames embedded as PNG, inline script)."""
    import json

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
        "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
        f"<meta name='generator' content='{MARK} animate'>"
        "<title>rotcyl animation</title></head>"
        "<body style='font-family:sans-serif'>"
        f"{animation_player(anim, dpi)}</body></html>\n"
    )


def _write_gif(anim: Animation, path: Path, dpi: int) -> None:
    from PIL import Image

    images = [Image.fromarray(f) for f in frames(anim, dpi)]
    images[0].save(
        path,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=round(1000 / anim.fps),
        loop=0,
        comment=f"{MARK} animate".encode("ascii"),
    )


def _write_mp4(anim: Animation, path: Path, dpi: int) -> None:
    import imageio_ffmpeg

    writer = None
    try:
        for image in frames(anim, dpi):
            if writer is None:
                writer = imageio_ffmpeg.write_frames(
                    str(path),
                    (image.shape[1], image.shape[0]),
                    fps=anim.fps,
                    codec="libx264",
                    pix_fmt_out="yuv420p",
                    quality=8,
                    macro_block_size=2,
                    output_params=["-metadata", f"comment={MARK} animate", "-f", "mp4"],
                    ffmpeg_log_level="error",
                )
                writer.send(None)
            writer.send(np.ascontiguousarray(image))
    finally:
        if writer is not None:
            writer.close()


def _write_html(anim: Animation, path: Path, dpi: int) -> None:
    path.write_text(animation_html(anim, dpi), encoding="utf-8")


_WRITERS: dict[str, Callable[[Animation, Path, int], None]] = {
    "gif": _write_gif,
    "mp4": _write_mp4,
    "html": _write_html,
}


def _ours(path: Path) -> bool:
    """True when the file at ``path`` carries :data:`MARK` (rotcyl wrote it)."""
    try:
        return MARK.encode("ascii") in path.read_bytes()
    except OSError:
        return False


def _check_gif_rate(fps: int) -> None:
    if fps not in GIF_FRAME_RATES:
        raise ConfigError(
            f"fps = {fps} is invalid for a GIF: allowed are "
            + ", ".join(str(r) for r in GIF_FRAME_RATES)
            + " (GIF frame times are whole centiseconds)"
        )


def check_target(
    path: str | os.PathLike[str], overwrite: bool, option: str = "path", fps: int | None = None
) -> Path:
    """Check an animation file's path before any work; returns it, absolute.

    Raises
    ------
    ConfigError
        A suffix other than .gif, .mp4, .html, or (given ``fps``) a frame rate a GIF
        cannot show.
    OutputError
        A link, a folder, a missing folder, or an existing file rotcyl did not write (or
        wrote, without ``overwrite``).
    """
    text = os.fspath(path)
    target = Path(os.path.abspath(Path(text).expanduser()))
    suffix = target.suffix.lower().lstrip(".")
    if suffix not in FORMATS:
        raise ConfigError(
            f"{option} {text!r} is invalid: allowed is a file name ending in "
            + ", ".join(f".{f}" for f in FORMATS)
        )
    if suffix == "gif" and fps is not None:
        _check_gif_rate(fps)
    if target.is_symlink():
        raise OutputError(f"{option} {text!r} is refused: it is a symbolic link")
    if not target.parent.is_dir():
        raise OutputError(f"{option} {text!r} is refused: its folder does not exist")
    if not os.access(target.parent, os.W_OK | os.X_OK):
        raise OutputError(f"{option} {text!r} is refused: its folder is not writable")
    if target.exists():
        if not target.is_file():
            raise OutputError(f"{option} {text!r} is refused: it exists and is not a file")
        if not _ours(target):
            raise OutputError(
                f"{option} {text!r} is refused: it exists and rotcyl did not write it"
            )
        if not overwrite:
            raise OutputError(
                f"{option} {text!r} is refused: it holds an earlier rotcyl animation: "
                "add --overwrite to replace it"
            )
    return target


def write_animation(
    anim: Animation, path: str | os.PathLike[str], overwrite: bool = False, dpi: int = 80
) -> Path:
    """Write ``anim`` to ``path`` by its suffix (see the module docstring); returns it.

    The file is built as a temporary sibling and renamed into place; on any failure the
    temporary is removed and ``path`` is left as it was.
    """
    target = check_target(path, overwrite)
    suffix = target.suffix.lower().lstrip(".")
    if suffix == "gif":
        _check_gif_rate(anim.fps)
    fd, tmp_name = tempfile.mkstemp(
        prefix=f".{target.stem}.", suffix=f".tmp.{suffix}", dir=target.parent
    )
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        _WRITERS[suffix](anim, tmp, dpi)
        mask = os.umask(0o022)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return target
