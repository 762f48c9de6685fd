"""Where the moving layer of the mechanism sketch goes: new artists, or the kept ones moved.

:func:`rotcyl.output.mechanism.draw_moving_parts` draws the parts that move with the block
angle through a :class:`NewArtists` (each a new artist added to the axes, as a full draw
does), :func:`~rotcyl.output.mechanism.update_moving_parts` through a :class:`MovedArtists`:
the artists of an earlier draw, in the same order, given the new angle's geometry (the
vertices of a box, the ends of a line or an arrow, a text's place and words, an arc's
sweep, a chamber's shade) and nothing else, so an animation frame costs the drawing, not
the making of some thirty artists (~10 ms a frame). A moved artist is the artist a new
draw would make: its every other property is the same from frame to frame.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import Any

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon
from matplotlib.text import Text


def box_corners(
    u: np.ndarray, w: np.ndarray, u0: float, u1: float, w0: float, w1: float
) -> np.ndarray:
    """The corners of the block-frame rectangle u in [u0, u1], w in [w0, w1] [m]."""
    return np.array([a * u + b * w for a, b in ((u0, w0), (u1, w0), (u1, w1), (u0, w1))])


class NewArtists:
    """Each part a new artist in ``ax`` (the sketch as a full draw makes it)."""

    def __init__(self, ax: Axes) -> None:
        self.ax = ax
        self.first_text = len(ax.texts)

    def box(self, u: np.ndarray, w: np.ndarray, u0: float, u1: float, w0: float, w1: float,
            limits: bool = False, shade: bool = False, **style: Any) -> None:
        """A rectangle of the block frame; ``limits``: through ``add_patch`` (the data
        limits updated), else ``add_artist``; ``shade``: its face colour ``fc`` changes
        from frame to frame (for :class:`MovedArtists`)."""
        patch = Polygon(box_corners(u, w, u0, u1, w0, w1), closed=True, **style)
        if limits:
            self.ax.add_patch(patch)
        else:
            self.ax.add_artist(patch)

    def patch(self, make: Callable[[], Patch], move: Callable[[Any], None] | None = None) -> None:
        """``make()`` added (``move`` is for :class:`MovedArtists`)."""
        self.ax.add_artist(make())

    def line(self, x: Sequence[float], y: Sequence[float], **style: Any) -> None:
        """A line without updating the data limits; every style explicit."""
        self.ax.add_artist(Line2D(x, y, **style))

    def text(self, x: float, y: float, s: str, **style: Any) -> None:
        self.ax.text(x, y, s, **style)

    def clip_texts(self) -> None:
        """The texts added since this layer began clipped to the axes."""
        for text in self.ax.texts[self.first_text :]:
            text.set_clip_on(True)


class MovedArtists:
    """The artists of an earlier draw of the moving layer, in its order, given the new
    geometry (the module docstring)."""

    def __init__(self, artists: Sequence[Artist]) -> None:
        self._artists: Iterator[Artist] = iter(artists)
        self._count = len(artists)
        self.used = 0

    def _next(self, kind: type) -> Any:
        artist = next(self._artists)
        self.used += 1
        if not isinstance(artist, kind):  # pragma: no cover - a changed sketch
            raise TypeError(f"moving part {self.used} is a {type(artist).__name__}, "
                            f"not a {kind.__name__}")
        return artist

    def box(self, u: np.ndarray, w: np.ndarray, u0: float, u1: float, w0: float, w1: float,
            limits: bool = False, shade: bool = False, **style: Any) -> None:
        patch = self._next(Polygon)
        patch.set_xy(box_corners(u, w, u0, u1, w0, w1))
        if shade:  # a chamber's shade follows its pressure
            patch.set_facecolor(style["fc"])

    def patch(self, make: Callable[[], Patch], move: Callable[[Any], None] | None = None) -> None:
        artist = self._next(Patch)
        if move is not None:
            move(artist)
            artist.stale = True

    def line(self, x: Sequence[float], y: Sequence[float], **style: Any) -> None:
        self._next(Line2D).set_data(x, y)

    def text(self, x: float, y: float, s: str, **style: Any) -> None:
        text = self._next(Text)
        text.set_position((x, y))
        text.set_text(s)
        if "rotation" in style:
            text.set_rotation(style["rotation"])

    def clip_texts(self) -> None:
        """Nothing: the kept texts are clipped already."""

    def check_used(self) -> None:
        """Every kept artist was moved (the sketch made as many parts as before)."""
        if self.used != self._count:  # pragma: no cover - a changed sketch
            raise ValueError(f"{self._count} moving parts kept, {self.used} drawn")
