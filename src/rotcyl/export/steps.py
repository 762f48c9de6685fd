"""A run whose config values change at given times: piecewise-constant loads and pressures.

::

    run = simulate_steps(cfg, [(0.5, {"load.output2_torque": 2.0})])

runs ``cfg`` to t = 0.5 s, then goes on from the state it reached with output 2 loaded by
2 N m, to ``simulation.t_end``. Each piece is the native run of its config continued from
the state the one before it ended in (:class:`rotcyl.export.stepper.Stepper`): a load step
on a dynamometer, a change of supply pressure, the reference of the FMU's co-simulation.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from rotcyl.config.sections import EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.results import Outcome, Run, SimulationResult, sample_times
from rotcyl.summary import summary

#: Sections whose values act only at the start of a run, or set its time grid.
_FIXED_SECTIONS = ("initial", "simulation")


def _check_steps(
    config: EngineConfig, steps: Sequence[tuple[float, Mapping[str, Any]]]
) -> list[tuple[float, EngineConfig]]:
    """The times and configs of the pieces after the first (checked, one line each)."""
    t_end, dt = config.simulation.t_end, config.simulation.output_dt
    out: list[tuple[float, EngineConfig]] = []
    previous = 0.0
    current = config
    for item in steps:
        try:
            time, values = item
            time = float(time)
        except (TypeError, ValueError):
            raise ConfigError(
                f"steps entry {item!r} is invalid: allowed is (time [s], {{'section.key': value}})"
            ) from None
        if not (math.isfinite(time) and previous < time < t_end):
            raise ConfigError(
                f"steps time {time!r} is invalid: allowed are increasing times with "
                f"0 < time < simulation.t_end = {t_end!r} [s]"
            )
        k = time / dt
        if abs(k - round(k)) > 1e-6:
            raise ConfigError(
                f"steps time {time!r} is invalid: allowed are multiples of "
                f"simulation.output_dt = {dt!r} [s] (a change falls on a sample)"
            )
        for key in values:
            if str(key).partition(".")[0] in _FIXED_SECTIONS:
                raise ConfigError(
                    f"steps key {key!r} is invalid: [initial] and [simulation] act at the start "
                    "of a run only; allowed are the other sections' keys (e.g. "
                    "load.output2_torque, pneumatics.supply_pressure)"
                )
        current = current.with_values(dict(values))
        out.append((round(k) * dt, current))
        previous = time
    return out


def simulate_steps(config: EngineConfig, steps: Sequence[tuple[float, Mapping[str, Any]]]) -> Run:
    """One run of ``config`` whose values change at the given times.

    Parameters
    ----------
    config : EngineConfig
        The run's config from t = 0: the rigid engine, or the compressed-air engine on
        the rigid or elastic mechanism (:func:`rotcyl.export.stepper.require_steppable`).
    steps : sequence of (float, mapping)
        ``(time [s], {"section.key": value})``: from ``time`` on, the values are changed
        (and kept until a later entry changes them again). Times increase, lie inside
        (0, ``simulation.t_end``) and on the sample grid (multiples of
        ``simulation.output_dt``); keys are those of ``EngineConfig.with_values``, except
        ``[initial]`` and ``[simulation]``.

    Returns
    -------
    Run
        The columns of every piece on one time grid (cumulative columns, such as the
        energies and the air drawn, run on across the pieces); the summary's
        ``parameters`` are ``config``'s, ``steps`` lists the changes. A stall or a
        depleted tank ends the run as in :func:`rotcyl.simulate`.

    Raises
    ------
    ConfigError
        A bad entry of ``steps`` or a value out of range (one line), or a model whose
        run cannot be continued (the elastic model without air, the multibody models).
    SolverError
        The integration failed.

    Examples
    --------
    >>> import rotcyl
    >>> cfg = rotcyl.preset("paper", ["simulation.t_end=0.2"])
    >>> run = rotcyl.simulate_steps(cfg, [(0.1, {"load.output2_torque": 1.0})])
    >>> run.model, float(run.t[-1]), len(run.t)
    ('rigid', 0.2, 201)
    """
    from rotcyl.export.stepper import Stepper

    pieces = _check_steps(config, steps)
    stepper = Stepper(config, on_stall="stop")
    grid = sample_times(config.simulation.t_end, config.simulation.output_dt)
    first = stepper.sample()
    parts: dict[str, list[np.ndarray]] = {k: [np.array([v])] for k, v in first.items()}
    bounds = [t for t, _ in pieces] + [float(grid[-1])]
    configs = [config] + [c for _, c in pieces]
    dt = config.simulation.output_dt
    for t_stop, cfg in zip(bounds, configs, strict=True):
        if stepper.stopped:
            break
        if cfg is not stepper.config:
            stepper.set_config(cfg)
        got = stepper.advance(t_stop, dt)
        for name, values in got.items():
            parts.setdefault(name, []).append(values)
    columns = {k: np.concatenate(v) for k, v in parts.items()}
    n = columns["t"].size
    # the samples on the one grid of the run (a stall's last sample is where it stalled)
    on_grid = np.minimum(n, grid.size)
    t = columns["t"].copy()
    close = np.abs(t[:on_grid] - grid[:on_grid]) <= 1e-9 * dt
    t[:on_grid][close] = grid[:on_grid][close]
    columns["t"] = t
    solver = {
        "method": "continued",
        "pieces": len(configs),
        "steps": [{"time": tt, **dict(v)} for tt, (_, v) in zip(bounds, steps, strict=False)],
        "stalled": stepper.stop_reason == "stall",
        "stall_time": stepper.t if stepper.stop_reason == "stall" else None,
        "depleted": stepper.stop_reason == "depleted",
    }
    result = SimulationResult(
        model=stepper.model, config=config, t=t, columns=columns, solver=solver
    )
    outcome = Outcome(
        stalled=solver["stalled"],
        stall_time=solver["stall_time"],
        stall_reason="the block speed fell to zero under load" if solver["stalled"] else None,
        depleted=solver["depleted"],
    )
    extra = {"steps": solver["steps"], "stalled": outcome.stalled}
    return Run(result, summary(result, extra), outcome)
