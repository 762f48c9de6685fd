"""The animation of a modes study: one period of each mode shape, all in phase."""

from __future__ import annotations

from typing import TYPE_CHECKING

from rotcyl.output.animation_plan import Animation, modes_document_animation

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.studies.modes.study import ModesStudy

def modes_animation(study: ModesStudy, *, fps: int = 25, frames_per_period: int = 24) -> Animation:
    """Plan the animation of the mode shapes: one period of each, all in phase.

    Parameters
    ----------
    study : ModesStudy
        The result of :func:`rotcyl.modes`.
    fps : int
        Frames per second [1/s], 1 to 60.
    frames_per_period : int
        Frames of the one period shown, 4 to 600.

    Raises
    ------
    ConfigError
        A bad ``fps`` or ``frames_per_period``, or a study without modes.
    """
    return modes_document_animation(
        study.config, study.summary, fps=fps, frames_per_period=frames_per_period
    )
