"""What an animation shows, frame by frame: ``Animation``, planned from a run or the modes.

Pure: no files, no figures. The frames of a run sit at the times
``t_k = t_start + k * speed / fps`` (k = 0, 1, ... while t_k <= t_end), so the animation
plays at the stated real-time factor ``speed`` (1 = real time, 0.1 = ten times slower)
and lasts ``frame_count / fps`` seconds; every shown quantity is the run's output sample
interpolated linearly to the frame time (the samples are the solver's dense output on
``simulation.output_dt``; a frame time on a sample gives that sample exactly). The first
frame is the state at ``t_start``.

The mode shapes have no time of their own to keep: each mode completes one period of
``shape * cos(2 pi k / frames_per_period)`` in ``frames_per_period / fps`` seconds of
animation, so mode i is slowed down by ``frequency_hz_i * frames_per_period / fps``.

Drawing and writing are in :mod:`rotcyl.output.animation` and
:mod:`rotcyl.output.animation_files`; the modes' plan from a study is
:func:`rotcyl.studies.modes.animation.modes_animation`.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.output.sampled import Sampled

#: The mark every animation file carries (a GIF comment, an MP4 comment tag, an HTML meta).
MARK = "written by rotcyl"
#: The first characters of every HTML animation: the page's mark sits at a fixed place
#: (:func:`rotcyl.output.animation_files.check_target` recognises rotcyl's own by it).
HTML_HEAD = (
    "<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
    f"<meta name='generator' content='{MARK} animate'>"
)

#: Frame rates a GIF shows exactly (its frame times are whole centiseconds) [1/s].
GIF_FRAME_RATES = (1, 2, 4, 5, 10, 20, 25, 50)
#: The file formats, by suffix.
FORMATS = ("gif", "mp4", "html")
#: Columns shown beside the mechanism of a run, when the run has them.
RUN_SERIES = ("omega_block", "p1", "p2", "V1", "V2")


@dataclass(frozen=True)
class Animation:
    """The frames of an animation of the mechanism (a run) or of the mode shapes.

    Attributes
    ----------
    kind : {"run", "modes"}
        The mechanism through a run, or the mode shapes oscillating.
    config : EngineConfig
        The resolved configuration (its geometry is drawn).
    fps : int
        Frames per second of the animation [1/s].
    speed : float
        Real-time factor of a run's animation: simulated seconds per animation second
        [-] (``nan`` for the modes).
    frame_times : ndarray
        Simulated time of each frame [s] (a run), or the phase 2 pi k / frames_per_period
        of each frame [rad] (the modes).
    frames : dict of str to ndarray
        Per frame: ``phi_block`` [rad] and, as the run has them, ``omega_block``
        [rad/s], ``p1``, ``p2`` [Pa], ``V1``, ``V2`` [m^3] (a run).
    series : dict of str to ndarray
        The run's samples over the animated window (``t`` [s] and the same columns), for
        the time and p-V panels.
    modes : tuple of dict
        Per mode (``kind == "modes"``): ``number``, ``spring``, ``frequency_hz`` [Hz],
        ``shape`` (coordinate -> value, [rad, m], largest mass-weighted entry 1).
    speed_rad_s : float
        The speed the modes belong to [rad/s] (``nan`` for a run).
    """

    kind: Literal["run", "modes"]
    config: EngineConfig
    fps: int
    speed: float
    frame_times: FloatArray
    frames: dict[str, FloatArray]
    series: dict[str, FloatArray] = field(default_factory=dict)
    modes: tuple[dict[str, Any], ...] = ()
    speed_rad_s: float = math.nan

    @property
    def frame_count(self) -> int:
        """Number of frames."""
        return int(len(self.frame_times))

    @property
    def duration(self) -> float:
        """Length of the animation: frame_count / fps [s]."""
        return self.frame_count / self.fps

    @property
    def message(self) -> str:
        """One line: what is shown, the frame count, the duration and the time scale."""
        head = f"{self.frame_count} frames at {self.fps} fps ({self.duration:g} s)"
        if self.kind == "run":
            t0, t1 = float(self.frame_times[0]), float(self.frame_times[-1])
            return f"animation of t = {t0:g} to {t1:g} s: {head}, real-time factor {self.speed:g}"
        period = self.frame_count / self.fps
        slow = ", ".join(
            f"mode {m['number']} {m['frequency_hz']:.4g} Hz slowed {m['frequency_hz'] * period:.3g}x"
            for m in self.modes
        )
        return f"mode shapes at {self.speed_rad_s:g} rad/s: {head}, one period each; {slow}"

    @property
    def summary(self) -> dict[str, Any]:
        """What is shown: kind, frames, rate, duration, time scale and the modes."""
        doc: dict[str, Any] = {
            "kind": self.kind,
            "frame_count": self.frame_count,
            "fps": self.fps,
            "duration_s": self.duration,
            "message": self.message,
        }
        if self.kind == "run":
            doc.update(
                real_time_factor=self.speed,
                t_start=float(self.frame_times[0]),
                t_end=float(self.frame_times[-1]),
            )
        else:
            doc.update(
                speed_rad_s=self.speed_rad_s,
                modes=[{k: v for k, v in m.items() if k != "shape"} for m in self.modes],
            )
        return doc

    def to_pandas(self) -> Any:
        """One row per frame: its time [s] (the modes: phase [rad]) and what it shows."""
        import pandas as pd

        index = pd.Index(np.asarray(self.frame_times), name="t" if self.kind == "run" else "phase")
        return pd.DataFrame({k: np.asarray(v) for k, v in self.frames.items()}, index=index)

    def plot(self, index: int = 0, dpi: int = 80) -> Any:
        """Frame ``index`` as a Matplotlib figure."""
        from rotcyl.output.animation import frame_figure

        return frame_figure(self, index, dpi=dpi)

    def to_html(self, dpi: int = 80) -> str:
        """The animation as one self-contained HTML page (frames embedded as PNG)."""
        from rotcyl.output.animation_page import animation_html

        return animation_html(self, dpi=dpi)

    def _repr_html_(self) -> str:  # a notebook shows the animation inline
        from rotcyl.output.animation_page import animation_player

        return animation_player(self, dpi=72)

    def frame(self, index: int, dpi: int = 80) -> np.ndarray:
        """Frame ``index`` as an RGB image, shape (height, width, 3), uint8."""
        from rotcyl.output.animation import render_frame

        return render_frame(self, index, dpi=dpi)

    def save(
        self,
        path: str | os.PathLike[str],
        overwrite: bool = False,
        dpi: int = 80,
        progress: bool = False,
    ) -> Path:
        """Write the animation to ``path``: ``.gif`` (Pillow), ``.mp4`` (H.264 through the
        ffmpeg of imageio-ffmpeg) or ``.html`` (self-contained page). ``progress`` draws
        a bar of the frames drawn on stderr, only when stderr is a terminal.

        An existing file is replaced only with ``overwrite`` and only when rotcyl wrote
        it; the file is written to a temporary sibling and renamed into place.

        Raises
        ------
        ConfigError
            An unknown suffix, or a frame rate a GIF cannot show.
        OutputError
            A path rotcyl may not write (one line).
        """
        from rotcyl.output.animation_files import write_animation
        from rotcyl.progress import progress_bar

        with progress_bar("animate", float(self.frame_count), "frames", progress) as bar:
            return write_animation(self, path, overwrite=overwrite, dpi=dpi, progress=bar)


def _check_rate(fps: int) -> int:
    if isinstance(fps, bool) or not isinstance(fps, int | np.integer) or not 1 <= fps <= 60:
        raise ConfigError(f"fps = {fps!r} is invalid: allowed is an integer 1 <= fps <= 60")
    return int(fps)


def run_animation(
    result: Sampled,
    *,
    speed: float = 1.0,
    fps: int = 25,
    start: float | None = None,
    end: float | None = None,
    max_frames: int = 1500,
) -> Animation:
    """Plan the animation of a run: frames at the real-time factor ``speed``.

    Parameters
    ----------
    result : SimulationResult
        The run (its ``t``, ``phi_block`` and, as present, the columns of :data:`RUN_SERIES`).
    speed : float
        Simulated seconds per animation second [-], > 0.
    fps : int
        Frames per second [1/s], 1 to 60.
    start, end : float, optional
        The animated window [s]; default the whole run.
    max_frames : int
        Refuse an animation of more frames than this.

    Raises
    ------
    ConfigError
        A bad ``speed``, ``fps``, window, or more than ``max_frames`` frames.
    """
    fps = _check_rate(fps)
    speed = float(speed)
    if not (math.isfinite(speed) and speed > 0.0):
        raise ConfigError(f"speed = {speed!r} is invalid: allowed is a real-time factor > 0")
    t = np.asarray(result.t, dtype=float)
    t0 = float(t[0]) if start is None else float(start)
    t1 = float(t[-1]) if end is None else float(end)
    if not (float(t[0]) <= t0 <= t1 <= float(t[-1])) or not (math.isfinite(t0 + t1)):
        raise ConfigError(
            f"start = {t0!r}, end = {t1!r} is invalid: allowed is "
            f"{float(t[0]):g} <= start <= end <= {float(t[-1]):g} s (the run's time)"
        )
    step = speed / fps
    count = int(math.floor((t1 - t0) / step * (1.0 + 1e-12) + 1e-9)) + 1
    if count > max_frames:
        need = (t1 - t0) * fps / (max_frames - 1)
        raise ConfigError(
            f"speed = {speed:g} gives {count} frames: allowed are at most max_frames = "
            f"{max_frames} (choose speed >= {need:.3g}, a shorter window, or a larger max_frames)"
        )
    times = t0 + step * np.arange(count)
    times[-1] = min(times[-1], t1)
    names = [n for n in ("phi_block", *RUN_SERIES) if n in result.columns]
    frames = {n: np.interp(times, t, np.asarray(result.columns[n], dtype=float)) for n in names}
    inside = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
    series = {"t": t[inside], **{n: np.asarray(result.columns[n])[inside] for n in names}}
    return Animation(
        kind="run",
        config=result.config,
        fps=fps,
        speed=speed,
        frame_times=times,
        frames=frames,
        series=series,
    )




def modes_document_animation(
    config: EngineConfig,
    document: dict[str, Any],
    *,
    fps: int = 25,
    frames_per_period: int = 24,
) -> Animation:
    """Plan the animation of the mode shapes from a ``modes.json`` document (see
    :func:`rotcyl.studies.modes.animation.modes_animation`)."""
    fps = _check_rate(fps)
    if not (isinstance(frames_per_period, int | np.integer) and 4 <= frames_per_period <= 600):
        raise ConfigError(
            f"frames_per_period = {frames_per_period!r} is invalid: allowed is an integer "
            "4 <= n <= 600"
        )
    try:
        modes = tuple(
            {
                "number": int(m["mode"]),
                "spring": str(m["spring"]),
                "frequency_hz": float(m["frequency_hz"]),
                "shape": {str(k): float(v) for k, v in m["shape"].items()},
            }
            for m in document["modes"]
        )
        speed = float(document["speed_rad_s"])
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(
            f"the modes document is incomplete ({exc!r}): allowed is modes.json"
        ) from None
    if not modes:
        raise ConfigError(
            "the modes study has no modes: allowed is a config with a finite [stiffness]"
        )
    phase = 2.0 * math.pi * np.arange(int(frames_per_period)) / int(frames_per_period)
    return Animation(
        kind="modes",
        config=config,
        fps=fps,
        speed=math.nan,
        frame_times=phase,
        frames={"phase": phase},
        modes=modes,
        speed_rad_s=speed,
    )
