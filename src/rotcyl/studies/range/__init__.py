"""How far the vehicle goes on its tank while it follows a speed profile (``rotcyl range``).

:func:`range_study` is the study (``rotcyl.range`` in the package's namespace):

1. ``setup``: the checked arguments, the profile put into ``[control]`` (or a PI on the
   regulator's set pressure tuned to the vehicle when the config has none), the vehicle
   started at the profile's first speed, and the method that holds;
2. ``averaged``: the cycle-averaged engine (a mean-value model over a table of cyclic
   steady states) with the vehicle, the controller and the tank, in seconds;
3. ``full``: every revolution resolved (:func:`rotcyl.coupled.run.simulate_pneumatic`);
4. ``result``: :class:`RangeResult` and its files (``range.csv``, ``summary.json``,
   ``figures/range.png``; the full method's ``timeseries.csv``).

What stops a range: the tank at ``tank.minimum_pressure``, the vehicle speed outside the
tolerance band around the profile (judged once ``grace`` seconds have passed since the
start and since each step), a stall, the end of a profile that is not repeated, or
``max_time``.
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

from rotcyl.config.sections import EngineConfig
from rotcyl.progress import ProgressFn
from rotcyl.studies.range.result import STOPS, RangeResult
from rotcyl.studies.range.setup import DEFAULT_GRACE, DEFAULT_TOLERANCE, Method, prepare

__all__ = ["DEFAULT_GRACE", "DEFAULT_TOLERANCE", "STOPS", "RangeResult", "range_study"]


def range_study(
    config: EngineConfig,
    profile: str | Path | None = None,
    speed: float | None = None,
    *,
    tolerance: float | None = None,
    grace: float | None = None,
    method: Method = "auto",
    max_time: float | None = None,
    output_dt: float | None = None,
    repeat: bool = True,
    workers: int | None = None,
    progress: ProgressFn | None = None,
) -> RangeResult:
    """Distance and time until the tank can no longer hold the speed profile.

    Parameters
    ----------
    config : EngineConfig
        With ``[pneumatics]``, ``[tank]`` and ``[vehicle]``; its ``[control]`` (a PI on an
        actuator of the drive) if it has one, else a PI on the regulator's set pressure
        tuned here.
    profile : str or Path, optional
        A CSV of time and vehicle speed (``rotcyl.series_file``), repeated as a drive cycle
        unless ``repeat`` is False.
    speed : float, optional
        A constant set speed [m/s] (instead of ``profile``).
    tolerance : float, optional
        Speed band around the profile [m/s]; default 2 mph (0.894 m/s).
    grace : float, optional
        Time after the start and after each step before the speed error is judged [s];
        default 10 s.
    method : {"auto", "averaged", "full"}
        ``"auto"``: the averaged engine where it holds, else the full run.
    max_time : float, optional
        Longest run [s]; default half the time the tank's exergy lasts at the road load.
    output_dt : float, optional
        Sampling of the full run [s]; default the shorter of 0.02 s and max_time / 1000.
    repeat : bool
        Repeat a ``profile`` file (a drive cycle) until the range ends.
    workers : int, optional
        Processes for the averaged engine's table (default: the CPUs available).
    progress : callable, optional
        Handed the fraction done [-].

    Returns
    -------
    RangeResult

    Raises
    ------
    ConfigError
        An argument or config the study cannot honour (one line naming it).
    SolverError
        An integration failed.
    """
    start = time.perf_counter()
    setup = prepare(
        config,
        profile,
        speed,
        tolerance=tolerance,
        grace=grace,
        method=method,
        max_time=max_time,
        output_dt=output_dt,
        repeat=repeat,
    )
    if setup.method == "averaged":
        from rotcyl.studies.range.averaged import averaged_range

        result = averaged_range(setup, workers=workers, progress=progress)
    else:
        from rotcyl.studies.range.full import full_range

        result = full_range(setup, progress=progress)
    details = {**result.details, "controller_tuned": setup.tuned or None}
    return replace(result, details=details, wall_time=time.perf_counter() - start)
