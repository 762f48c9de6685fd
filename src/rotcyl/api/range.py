"""The vehicle on its tank: how far it follows a speed profile (``rotcyl.range``).

``range_study``  distance and time until the tank can no longer hold the profile, energy
                 per km and the share of the tank's exergy at the wheels; ``rotcyl.range``
                 is this function (named so here, where the builtin is not shadowed)
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Literal

from rotcyl.api.checks import PERCENT
from rotcyl.config.sections import EngineConfig
from rotcyl.progress import progress_bar

if TYPE_CHECKING:  # pragma: no cover - the study is imported when called
    from rotcyl.studies.range.result import RangeResult


def range_study(
    config: EngineConfig,
    profile: str | Path | None = None,
    speed: float | None = None,
    *,
    tolerance: float | None = None,
    grace: float | None = None,
    method: Literal["auto", "averaged", "full"] = "auto",
    max_time: float | None = None,
    output_dt: float | None = None,
    repeat: bool = True,
    workers: int | None = None,
    progress: bool = False,
) -> RangeResult:
    """How far the vehicle follows a speed profile on its tank (``rotcyl.range``).

    Distance and time until the tank can no longer hold the profile, what stopped it (the
    tank's pressure, the speed leaving its tolerance band, a stall), the tank exergy spent
    per km and the share of the tank's exergy that reached the wheels. The averaged engine
    (a mean-value model on a table of cyclic steady states) runs where it holds, else every
    revolution is resolved; the result says which ran and why (docs/system.md, "Range").

    Parameters
    ----------
    config : EngineConfig
        With ``[pneumatics]``, ``[tank]`` and ``[vehicle]`` (e.g. ``preset("pneumobil")``);
        its ``[control]`` if it has one, else a PI on the regulator's set pressure tuned to
        the vehicle.
    profile : str or Path, optional
        A CSV of time and vehicle speed (units in the header), repeated as a drive cycle.
    speed : float, optional
        A constant set speed [m/s], instead of ``profile``.
    tolerance : float, optional
        Speed band [m/s]; default 2 mph (0.894 m/s).
    grace : float, optional
        Time after the start and each step before the speed error is judged [s]; default 10.
    method : {"auto", "averaged", "full"}
        Which engine model runs.
    max_time : float, optional
        Longest run [s].
    output_dt : float, optional
        Sampling of the full run [s].
    repeat : bool
        Repeat a ``profile`` file until the range ends.
    workers : int, optional
        Processes for the averaged engine's table.
    progress : bool
        A progress bar on stderr (drawn only when stderr is a terminal).

    Returns
    -------
    RangeResult
        ``distance``, ``run_time``, ``stop``, ``exergy_per_km``, ``exergy_share``,
        ``message``, ``summary``, ``to_pandas()``, ``plot()``, ``save(dir)``.

    Raises
    ------
    ConfigError
        A config or argument the study cannot honour (one line naming it).
    SolverError
        An integration failed.

    Examples
    --------
    Not run as a doctest: the averaged engine's table of cyclic steady states takes about
    half a minute.

    >>> import rotcyl
    >>> run = rotcyl.range(rotcyl.preset("pneumobil"), speed=5.0)  # doctest: +SKIP
    >>> run.message  # doctest: +SKIP
    'range (averaged): ... km in ... s (mean 18 km/h) until ...'
    """
    from rotcyl.studies.range import range_study as _range

    with progress_bar("range", PERCENT, "%", progress) as bar:
        return _range(
            config,
            profile,
            speed,
            tolerance=tolerance,
            grace=grace,
            method=method,
            max_time=max_time,
            output_dt=output_dt,
            repeat=repeat,
            workers=workers,
            progress=bar,
        )
