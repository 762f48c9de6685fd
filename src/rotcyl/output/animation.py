"""Drawing and writing an :class:`rotcyl.output.animation_plan.Animation`: GIF, MP4, HTML.

A frame of a run is two figures side by side, rendered to pixels and joined: on the
left :func:`rotcyl.output.mechanism.plot_mechanism` at the frame's block angle (the
single whole-engine panel, chambers shaded by pressure for a compressed-air run), on
the right the block speed against time and, for a compressed-air run, the chamber
pressures against time and the p-V loops, each with a marker at the frame. A frame of
the modes is one figure, a bar panel per mode, the bars at ``shape * cos(phase)``.

The HTML page and its player are :mod:`rotcyl.output.animation_page`'s; the files are
written by :mod:`rotcyl.output.animation_files`.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import TYPE_CHECKING

from rotcyl.output.mplconfig import matplotlib_config_dir
from rotcyl.progress import ProgressFn, report

matplotlib_config_dir()

import numpy as np  # noqa: E402
from matplotlib.artist import Artist  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from rotcyl.output.mechanism import (  # noqa: E402
    draw_moving_parts,
    draw_static_parts,
    plot_mechanism,
    sketch_dimensions,
    sketch_title,
    update_moving_parts,
)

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


def _sorted(artists: list[Artist]) -> list[Artist]:
    """In the order a full draw draws them: by zorder, then as added."""
    return sorted(artists, key=lambda a: a.get_zorder())


class Blitter:
    """A figure drawn once whole, then frame by frame only in its moving artists.

    The first frame is a full draw (its layout is computed then and kept); the figure is
    then drawn once more without its moving artists, and that background is kept. A
    frame restores the background and draws the moving artists over it in the order a
    full draw would (:func:`_sorted`): the same pixels as a full draw of the frame,
    without redrawing the axes, ticks, labels or long curves each time.
    """

    def __init__(self, fig: Figure) -> None:
        self.fig = fig
        self.canvas = FigureCanvasAgg(fig)
        self.backgrounds: dict[str, object] = {}
        self.dpi: int | None = None

    def full(self, dpi: int) -> np.ndarray:
        """A full draw at ``dpi``; the layout is computed and then kept."""
        self.fig.set_dpi(dpi)
        self.canvas.draw()
        if self.fig.get_layout_engine() is not None:
            self.fig.set_layout_engine("none")
        self.dpi = dpi
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()

    def keep_background(self, name: str = "") -> None:
        """Draw the figure as it now is (without its moving artists) and keep it as the
        background ``name``."""
        self.canvas.draw()
        self.backgrounds[name] = self.canvas.copy_from_bbox(self.fig.bbox)

    def frame(self, artists: list[tuple[Axes | Figure, Artist]], name: str = "") -> np.ndarray:
        """The background ``name`` with ``artists`` (each with the axes or figure it is
        in) drawn."""
        self.canvas.restore_region(self.backgrounds[name])
        for owner, artist in sorted(artists, key=lambda pair: pair[1].get_zorder()):
            owner.draw_artist(artist)
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()


class MechanismPanel:
    """:func:`rotcyl.output.mechanism.plot_mechanism` (whole engine) drawn once; each frame
    redraws the parts that move with the block over the static plate, ground axes and
    axes frame (:class:`Blitter`). The moving parts are made once (on the second frame)
    and then moved to each frame's angle (:func:`~rotcyl.output.mechanism.update_moving_parts`),
    not made again."""

    def __init__(self, anim: Animation) -> None:
        self.anim = anim
        self.config = anim.config
        self.blit: Blitter | None = None
        self.moving: list[Artist] | None = None

    def at(self, k: int, dpi: int) -> np.ndarray:
        phi, pressures = _drawn_angle(self.anim, k), _pressures(self.anim, k)
        if self.blit is None or self.blit.dpi != dpi:
            fig = plot_mechanism(self.config, phi, detail=False, pressures=pressures)
            self.blit = Blitter(fig)
            image = self.blit.full(dpi)
            self.ax = fig.axes[0]
            self.title = fig.texts[0]  # the suptitle
            for artist in self._drawn():
                artist.remove()
            draw_static_parts(self.ax, self.config)
            self.title.set_text("")
            self.blit.keep_background()
            self.moving = None
            return image
        if self.moving is None:
            self.moving = draw_moving_parts(self.ax, self.config, phi, pressures)
        else:
            update_moving_parts(self.moving, self.config, phi, pressures)
        self.title.set_text(sketch_title(self.config, sketch_dimensions(self.config), phi))
        return self.blit.frame([(self.ax, a) for a in self.moving] + [(self.blit.fig, self.title)])

    def _drawn(self) -> list[Artist]:
        """The artists the sketch added to the axes (patches, lines, texts)."""
        return [*self.ax.patches, *self.ax.lines, *self.ax.texts]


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
        self.legends: list[tuple[Axes, Artist]] = []
        self.blit: Blitter | None = None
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
            self.legends.append((pressure, pressure.legend(loc="upper right", fontsize="small")))
            pressure.grid(True, alpha=0.3)
            loop.set_xlabel("chamber volume [cm³]")
            loop.set_ylabel("pressure [bar abs]")
            self.legends.append((loop, loop.legend(loc="upper right", fontsize="small")))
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
        # the markers and the title move, and a full draw draws the axes' spines (cheap
        # lines) over a marker at an edge, and a legend over a marker that reaches it: the
        # spines are drawn again each frame, the legends only when a marker touches one
        # (over a background without them, "bare"); the rest is drawn once (Blitter)
        markers: list[tuple[Axes | Figure, Artist]] = [
            (line.axes, line) for line, _, _ in self.markers  # type: ignore[attr-defined]
        ]
        spines = [(ax, spine) for ax in self.fig.axes for spine in ax.spines.values()]
        title: list[tuple[Axes | Figure, Artist]] = [(self.fig, self.title)]
        if self.blit is None or self.blit.dpi != dpi:
            self.blit = Blitter(self.fig)
            image = self.blit.full(dpi)
            for _, artist in markers + title + spines:
                artist.set_visible(False)
            self.blit.keep_background("spineless")
            for _, artist in self.legends:
                artist.set_visible(False)
            self.blit.keep_background("bare")
            for _, artist in markers + title + spines + self.legends:
                artist.set_visible(True)
            return image
        if self._touches_a_legend(markers):
            return self.blit.frame(markers + spines + self.legends + title, "bare")
        return self.blit.frame(markers + spines + title, "spineless")

    def _touches_a_legend(self, markers: list[tuple[Axes | Figure, Artist]]) -> bool:
        """Whether a marker's extent overlaps a legend's (in pixels)."""
        renderer = self.blit.canvas.get_renderer()  # type: ignore[union-attr]
        legends = [legend.get_window_extent(renderer) for _, legend in self.legends]
        return any(
            marker.get_window_extent(renderer).overlaps(legend)
            for _, marker in markers
            for legend in legends
        )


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


def frames(
    anim: Animation, dpi: int = 80, progress: ProgressFn | None = None
) -> Iterator[np.ndarray]:
    """Every frame of ``anim`` in order, as RGB arrays of one size; ``progress`` is handed
    the fraction of the frames drawn [-] (:mod:`rotcyl.progress`)."""
    if anim.kind == "modes":
        modes = ModesPanel(anim)
        for k in range(anim.frame_count):
            yield _join(modes.at(k, dpi), None)
            report(progress, (k + 1) / anim.frame_count)
        return
    panel, mechanism = RunPanel(anim), MechanismPanel(anim)
    for k in range(anim.frame_count):
        yield _join(mechanism.at(k, dpi), panel.at(k, dpi))
        report(progress, (k + 1) / anim.frame_count)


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

