"""A progress line for long commands, on stderr by default."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """A progress line on a stream: redrawn with ``\\r`` on a terminal, else a line per 10 %.

    Off a terminal (a log file, a pipe) a plain line is written at the first finished
    item and then at every further 10 % step.

    Parameters
    ----------
    total : int
        Number of points.
    stream : text stream, optional
        Default ``sys.stderr``.
    enabled : bool
        False draws nothing.
    width : int
        Characters of the bar.
    label : str
        What is counted, first on the line (e.g. ``"map"``).
    unit : str
        The counted items (e.g. ``"points"``).
    """

    def __init__(
        self,
        total: int,
        stream: TextIO | None = None,
        enabled: bool = True,
        width: int = 30,
        label: str = "map",
        unit: str = "points",
    ) -> None:
        self.total = max(total, 1)
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.width = width
        self.start = time.perf_counter()
        self.tty = enabled and bool(getattr(self.stream, "isatty", lambda: False)())
        self._step = -1
        self.label, self.unit = label, unit

    def line(self, done: int) -> str:
        """The progress text after ``done`` points."""
        filled = round(self.width * done / self.total)
        bar = "#" * filled + " " * (self.width - filled)
        elapsed = time.perf_counter() - self.start
        return f"{self.label} [{bar}] {done}/{self.total} {self.unit}, {elapsed:.1f} s"

    def update(self, done: int) -> None:
        """Report ``done`` finished items."""
        if not self.enabled:
            return
        if self.tty:
            self.stream.write("\r" + self.line(done))
            if done >= self.total:
                self.stream.write("\n")
        else:
            step = (10 * done) // self.total
            if step <= self._step:
                return
            self._step = step
            self.stream.write(self.line(done) + "\n")
        self.stream.flush()
