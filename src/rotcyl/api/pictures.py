"""Pictures of the mechanism: drawn to scale at one angle, or moving through a run.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from rotcyl.api.runs import simulate
from rotcyl.config.parameters import EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.results import Run

if TYPE_CHECKING:  # pragma: no cover - the studies are imported when called
    from matplotlib.figure import Figure

    from rotcyl.output.animation_plan import Animation
    from rotcyl.studies.modes.study import ModesStudy




def plot_mechanism(
    config: EngineConfig,
    phi: float,
    *,
    detail: bool = True,
    pressures: tuple[float, float] | None = None,
) -> Figure:
    """The mechanism drawn to scale at block angle ``phi`` [rad] (a Matplotlib Figure).

    The block with both cylinders, the piston unit, both stones in their grooves, the
    crank with its pins, the points O, E, A, B, the axes u, w, x, z and the angle φ,
    labelled; ``pressures`` = (p1, p2) [Pa] shades the chambers. See
    :func:`rotcyl.output.mechanism.plot_mechanism`.

    Examples
    --------
    >>> import math, rotcyl
    >>> fig = rotcyl.plot_mechanism(rotcyl.preset("paper"), math.radians(30.0))
    >>> [a.get_title() for a in fig.axes]
    ['the engine, to scale', 'detail: plate, grooves, stones and crank']
    >>> b = fig.findobj(lambda a: a.get_gid() == "joint:B")[0]
    >>> round(float(b.get_xdata()[0]), 6), round(float(b.get_ydata()[0]), 6)
    (0.009375, -0.016238)
    """
    from rotcyl.output.mechanism import plot_mechanism as _plot

    return _plot(config, phi, detail=detail, pressures=pressures)


def animate(
    source: Run | ModesStudy | EngineConfig | str | Path,
    *,
    speed: float = 1.0,
    fps: int = 25,
    start: float | None = None,
    end: float | None = None,
    max_frames: int = 1500,
    frames_per_period: int = 24,
) -> Animation:
    """The animation of a run (the mechanism moving) or of the mode shapes.

    Parameters
    ----------
    source : Run, ModesStudy, EngineConfig or path
        A run (:func:`simulate`), a modes study (:func:`modes`), a config (simulated
        first, as :func:`simulate`), or the folder of ``rotcyl simulate`` or
        ``rotcyl modes``.
    speed : float
        Real-time factor of a run: simulated seconds per animation second [-]
        (1 = real time, 0.1 = ten times slower).
    fps : int
        Frames per second [1/s].
    start, end : float, optional
        The animated window of a run [s]; default the whole run.
    max_frames : int
        Refuse a run's animation of more frames than this.
    frames_per_period : int
        Frames of the one period of each mode shape.

    Returns
    -------
    Animation
        ``.save("engine.gif" | ".mp4" | ".html")``, ``.to_html()``, ``.frame(k)``,
        ``.frame_count``, ``.duration`` [s], ``.message``; a notebook shows it inline.

    Raises
    ------
    ConfigError
        A bad option, or a folder that is not a run or modes output.

    Examples
    --------
    >>> import rotcyl
    >>> run = rotcyl.simulate(rotcyl.preset("paper", ["simulation.t_end=0.2"]))
    >>> movie = rotcyl.animate(run, speed=0.5, fps=10)
    >>> movie.frame_count, movie.duration
    (5, 0.5)
    >>> movie.message
    'animation of t = 0 to 0.2 s: 5 frames at 10 fps (0.5 s), real-time factor 0.5'
    """
    from rotcyl.output import animation_plan as plan
    from rotcyl.studies.modes.study import ModesStudy

    run_options = {"speed": speed, "fps": fps, "start": start, "end": end, "max_frames": max_frames}
    if isinstance(source, str | Path):
        from rotcyl.run_folder import read_output_folder

        config, result, document = read_output_folder(source, option="source")
        if result is not None:
            return plan.run_animation(result, **run_options)
        assert document is not None
        return plan.modes_document_animation(
            config, document, fps=fps, frames_per_period=frames_per_period
        )
    if isinstance(source, ModesStudy):
        from rotcyl.studies.modes.animation import modes_animation

        return modes_animation(source, fps=fps, frames_per_period=frames_per_period)
    if isinstance(source, EngineConfig):
        source = simulate(source)
    if isinstance(source, Run):
        return plan.run_animation(source.result, **run_options)
    raise ConfigError(
        f"source = {type(source).__name__} is invalid: allowed are a Run, a ModesStudy, "
        "an EngineConfig or the path of a run or modes folder"
    )
