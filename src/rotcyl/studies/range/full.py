"""The full range run: every revolution of the engine, the vehicle and the controller resolved.

The coupled simulation (:func:`rotcyl.coupled.run.simulate_pneumatic`) of the engine on
its tank with ``[vehicle]`` and ``[control]`` (:mod:`rotcyl.loads.system`), stopped by the
first terminal event: the tank at ``tank.minimum_pressure`` (``"pressure"``), the vehicle
speed outside the tolerance band once the grace has passed
(:func:`rotcyl.coupled.events.speed_error_event`, ``"speed"``), a stall, or the end
of the profile or of ``max_time``.

The tank's balances are checked on the run's samples: the mass it lost against the air
drawn through the supply (both integrated states: exact to the solver's tolerance) and its
first law U - U0 = -int h dm_drawn + int G (T_a - T) dt, the first integral as the tank
air's enthalpy (slow) times the drawn mass between samples (an integrated state, so the
flow's pulses within a revolution need no resolving), the heat by the trapezoidal rule:
both to second order in ``output_dt`` times the tank's rates (reverse flow back into the
regulator, with the chamber's enthalpy, is counted at the tank's).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.integrate import trapezoid

from rotcyl.air.exergy import closed_exergy
from rotcyl.arrays import FloatArray
from rotcyl.coupled.engine import PneumaticEngine
from rotcyl.coupled.run import simulate_pneumatic
from rotcyl.progress import ProgressFn
from rotcyl.studies.range.result import RangeResult
from rotcyl.studies.range.setup import RangeSetup
from rotcyl.studies.tank.balance import tank_exergy

_EVENT_STOP = {"depleted": "pressure", "speed_error": "speed", "stall": "stall"}


def full_range(setup: RangeSetup, progress: ProgressFn | None = None) -> RangeResult:
    """The range of ``setup`` with every revolution resolved (module docstring)."""
    cfg = setup.config
    tank, pn = cfg.tank, cfg.pneumatics
    assert tank is not None and pn is not None and cfg.control is not None
    engine = PneumaticEngine(cfg)
    engine.speed_tolerance = setup.tolerance
    engine.speed_grace = setup.speed_grace
    run = simulate_pneumatic(
        cfg, engine=engine, events=("speed_error",), last_revolution_samples=0, progress=progress
    )
    c = run.columns
    event = run.solver.get("event")
    if run.solver.get("stalled"):
        stop = "stall"
    elif event in _EVENT_STOP:
        stop = _EVENT_STOP[event]
    elif cfg.control.profile_file is not None and not cfg.control.profile_repeat:
        stop = "profile_end"
    else:
        stop = "max_time"
    gas = engine.gas
    m0 = float(engine.tank_mass0)
    m_end = float(c["m_tank"][-1])
    drawn_key = "mass_from_supply" if "mass_from_supply" in c else "mass_supply"
    drawn = float(c[drawn_key][-1] - c[drawn_key][0])
    energy_residual, out_enthalpy = _tank_first_law(engine, run.t, c)
    x0 = tank_exergy(gas, tank, pn.ambient_pressure, pn.ambient_temperature)
    x_end = m_end * closed_exergy(
        gas,
        m_end / tank.volume,
        float(c["T_tank"][-1]),
        pn.ambient_pressure,
        pn.ambient_temperature,
    )
    series = _series(run.t, c, cfg.control.actuator)
    details: dict[str, Any] = {
        "solver": {k: v for k, v in run.solver.items() if _plain(v)},
        "grace_s": setup.grace,
        "enthalpy_out_J": out_enthalpy,
        "samples": int(run.t.size),
    }
    return RangeResult(
        method="full",
        method_reason=setup.method_reason,
        distance=float(c["distance"][-1]),
        run_time=float(run.t[-1]),
        stop=stop,
        traction_work=float(c["work_traction"][-1]),
        initial_exergy=float(x0),
        final_exergy=float(x_end),
        air_used=m0 - m_end,
        initial_mass=m0,
        tank_mass_residual=(m0 - m_end - drawn) / m0,
        tank_energy_residual=energy_residual,
        series=series,
        config=cfg,
        tolerance=setup.tolerance,
        details=details,
        result=run,
    )


def _plain(value: Any) -> bool:
    return value is None or isinstance(value, bool | int | float | str)


def _tank_first_law(engine: PneumaticEngine, t: FloatArray, c: Any) -> tuple[float, float]:
    """(U - U0 + int h_out dt - Q) / int h_out dt of the tank over the samples, and int h_out dt [J]."""
    tank, pn = engine.tank, engine.pn
    assert tank is not None
    gas = engine.gas
    if "enthalpy_from_supply" in c:  # the air path integrates it
        h_out = float(c["enthalpy_from_supply"][-1] - c["enthalpy_from_supply"][0])
    else:
        # the tank air's enthalpy (slow) times the mass drawn between samples (an integrated
        # state, exact however the flow pulses within a revolution)
        h_tank = np.asarray(gas.state(c["m_tank"] / tank.volume, c["T_tank"]).h, dtype=float)
        drawn = np.diff(c["mass_supply"])
        h_out = float(np.sum(0.5 * (h_tank[1:] + h_tank[:-1]) * drawn))
    heat = float(trapezoid(tank.heat_conductance * (pn.ambient_temperature - c["T_tank"]), t))
    u = c["internal_energy_tank"]
    residual = (float(u[-1] - u[0]) + h_out - heat) / max(abs(h_out), 1e-300)
    return residual, h_out


def _series(t: FloatArray, c: Any, actuator: str) -> dict[str, FloatArray]:
    """``range.csv`` from the full run's columns."""
    name = f"actuator_{actuator}"
    out = {"t": np.asarray(t, dtype=float).copy()}
    for key in (
        "vehicle_speed",
        "set_vehicle_speed",
        "distance",
        "omega_block",
        name,
        "p_tank",
        "T_tank",
        "m_tank",
        "p_supply",
        "T_supply",
        "traction_force",
        "road_load",
        "power_traction",
        "work_traction",
    ):
        out[key] = np.asarray(c[key], dtype=float).copy()
    if not math.isfinite(float(out["distance"][-1])):  # pragma: no cover - checked by the run
        raise ValueError("non-finite distance")
    return out
