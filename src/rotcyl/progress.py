"""Progress of long computations: a callable fraction in the library, a tqdm bar at the door.

The library never prints by default. A long computation takes an optional ``progress``
argument, a :data:`ProgressFn`: a callable handed the fraction of the work done, 0 to 1
[-]. None (the default) reports nothing and costs nothing. The front door
(:mod:`rotcyl.api`, with ``progress=True``) hands down a :class:`Progress`, a tqdm bar on
stderr that stays quiet where stderr is not a terminal (a log file, a pipe)::

    with progress_bar("simulate", total=2.0, unit="s") as bar:  # None off a terminal
        result = simulate_rigid(config, progress=bar)

A study that runs several parts hands each one a slice of its own range
(:func:`part`); an integrator reports the simulated time against its end
(:func:`timed_rhs`). Reporting never touches the solver: the right-hand side returns
what it returned before, so a run with progress equals the run without to the last bit.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator
from typing import Any, TextIO

#: A progress report: called with the fraction of the work done, 0 to 1 [-].
ProgressFn = Callable[[float], None]

#: Reports of an integrator per run at most (the right-hand side sees t far more often).
TIME_REPORTS = 200


class Progress:
    """A tqdm progress bar driven by fractions of the work done.

    Parameters
    ----------
    desc : str
        What runs, first on the line (e.g. ``"map"``).
    total : float
        The whole work in ``unit`` (points, simulated seconds, ...).
    unit : str
        What ``total`` counts.
    stream : text stream, optional
        Default ``sys.stderr`` (at construction).
    enabled : bool
        False draws nothing. True draws only on a terminal (tqdm's ``disable=None``).
    """

    def __init__(
        self,
        desc: str,
        total: float = 1.0,
        unit: str = "",
        stream: TextIO | None = None,
        enabled: bool = True,
    ) -> None:
        from tqdm import tqdm  # 85 ms of start-up: paid only when a bar is made

        self.total = float(total) if total > 0 else 1.0
        self.done = 0.0
        self._bar = tqdm(
            total=self.total,
            desc=desc,
            unit=unit,
            file=stream if stream is not None else sys.stderr,
            disable=None if enabled else True,
            bar_format=(
                "{desc}: {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}]"
                if unit == "%"
                else "{desc}: {percentage:3.0f}%|{bar}| {n:.4g}/{total:.4g} "
                + unit
                + " [{elapsed}<{remaining}, {rate_fmt}]"
            ),
            dynamic_ncols=True,
            leave=True,
        )

    @property
    def disabled(self) -> bool:
        """True when nothing is drawn (disabled, or the stream is not a terminal)."""
        return bool(self._bar.disable)

    def __call__(self, fraction: float) -> None:
        """Report ``fraction`` of the work done [-]; never goes back, never past 1."""
        done = min(max(float(fraction), 0.0), 1.0) * self.total
        if done > self.done:
            self._bar.update(done - self.done)
            self.done = done

    def close(self) -> None:
        """Draw the last state and end the line."""
        if self.done >= self.total:  # tqdm throttles: show the 100 % it may have skipped
            self._bar.n = self.total
            self._bar.refresh()
        self._bar.close()

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@contextlib.contextmanager
def progress_bar(
    desc: str,
    total: float = 1.0,
    unit: str = "",
    enabled: bool = True,
    stream: TextIO | None = None,
) -> Iterator[Progress | None]:
    """A :class:`Progress` for the block, or None when nothing would be drawn.

    None when ``enabled`` is False or the stream (default ``sys.stderr``) is not a
    terminal: the computation then runs without any reporting at all.
    """
    if not enabled:
        yield None
        return
    with Progress(desc, total, unit, stream) as bar:
        yield None if bar.disabled else bar


def report(progress: ProgressFn | None, fraction: float) -> None:
    """Hand ``fraction`` [-] to ``progress`` unless it is None."""
    if progress is not None:
        progress(fraction)


def part(progress: ProgressFn | None, start: float, stop: float) -> ProgressFn | None:
    """The slice ``start`` to ``stop`` [-] of ``progress`` as a progress of its own.

    Returns None for None, so a silent run stays silent and free.
    """
    if progress is None:
        return None
    span = stop - start

    def report(fraction: float) -> None:
        progress(start + span * min(max(fraction, 0.0), 1.0))

    return report


def timed_rhs(
    rhs: Callable[..., Any],
    t_end: float,
    progress: ProgressFn | None,
    t_start: float = 0.0,
    reports: int = TIME_REPORTS,
) -> Callable[..., Any]:
    """``rhs(t, y)`` that also reports the simulated time ``t`` against ``t_end`` [s].

    The fraction is ``(t - t_start) / (t_end - t_start)``, the largest ``t`` seen so far,
    reported at most ``reports`` times. With ``progress`` None, ``rhs`` itself is
    returned. The wrapper returns exactly what ``rhs`` returns.
    """
    if progress is None:
        return rhs
    span = t_end - t_start
    if not span > 0.0:
        return rhs
    step = span / max(reports, 1)
    next_t = t_start + step

    def wrapped(t: float, y: Any, *args: Any) -> Any:
        nonlocal next_t
        if t >= next_t:
            progress((t - t_start) / span)
            next_t = t + step
        return rhs(t, y, *args)

    return wrapped
