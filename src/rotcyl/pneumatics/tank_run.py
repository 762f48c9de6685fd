"""Running on a finite tank behind a regulator, to depletion or the minimum pressure."""

from __future__ import annotations

import math
from typing import Any

from rotcyl.parameters import EngineConfig
from rotcyl.pneumatics.config import Pneumatics, Tank
from rotcyl.pneumatics.run import simulate_pneumatic
from rotcyl.simulate import SolverError


def tank_run(
    config: EngineConfig,
    pneumatics: Pneumatics,
    tank: Tank,
    **options: Any,
) -> dict[str, Any]:
    """Run on the tank to depletion (or to ``tank.minimum_pressure``) under the load.

    The tank's isothermal exergy (ideal gas, at the ambient temperature T_a)::

        X = p_a V [ (p0/p_a) ln(p0/p_a) - p0/p_a + 1 ]   with p0 the initial pressure

    Parameters
    ----------
    config : EngineConfig
        Mechanism, loads, initial state; ``simulation.t_end`` bounds the run.
    pneumatics : Pneumatics
        The drive (its supply pressure is replaced by the regulator's).
    tank : Tank
        The tank.
    **options
        Passed to :func:`rotcyl.pneumatics.run.simulate_pneumatic`.

    Returns
    -------
    dict
        ``result``, ``run_time`` [s], ``shaft_work`` [J], ``exergy`` [J],
        ``exergy_fraction`` [-], ``depleted``, ``stalled``.
    """
    result = simulate_pneumatic(config, pneumatics, tank, **options)
    c = result.columns
    load_work = -(c["work_external"][-1] - c["work_indicated1"][-1] - c["work_indicated2"][-1])
    ratio = tank.initial_pressure / pneumatics.ambient_pressure
    exergy = pneumatics.ambient_pressure * tank.volume * (ratio * math.log(ratio) - ratio + 1.0)
    if not (result.solver["depleted"] or result.solver["stalled"]):
        raise SolverError(
            "tank run did not end: raise simulation.t_end (the tank was not depleted "
            f"by t = {result.t[-1]:g} s)"
        )
    return {
        "result": result,
        "run_time": float(result.t[-1]),
        "shaft_work": float(load_work),
        "exergy": exergy,
        "exergy_fraction": float(load_work / exergy),
        "depleted": bool(result.solver["depleted"]),
        "stalled": bool(result.solver["stalled"]),
    }
