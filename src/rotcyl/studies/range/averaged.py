"""The averaged range run: the engine's cycle-mean response, the vehicle, the controller, the tank.

A mean-value model (Guzzella and Onder, Introduction to Modeling and Control of Internal
Combustion Engine Systems, 2010, ch. 2): over a revolution the tank, the vehicle and the
controller barely change, so the engine enters through its cycle means at the
instantaneous block speed w and supply state (p_s, T_s):

* N(w, p_s, T_s): the mean net torque on the block beyond the config's constant loads,
  shaft work / 2 pi + <Q_mech>, from the cyclic steady state at that prescribed speed
  (:func:`rotcyl.coupled.cycle.steady_cycle`);
* m_rev(w, p_s, T_s): the air it draws per revolution, mdot = m_rev w / 2 pi.

Both are tabulated on Chebyshev-Lobatto nodes in w, p_s and T_s and interpolated by
barycentric Lagrange polynomials (:func:`rotcyl.studies.tank.response.lagrange_basis`),
the node ranges: the profile's speeds widened by twice the tolerance, the supply
pressures from the lowest the run can see to the highest, and the supply temperatures
a pilot run of the tank's balance visits (widened by a quarter of their span).

The state: the tank's air mass and temperature, w, the PI integral, the system's work
counters (:mod:`rotcyl.loads.system_kernel`), the air drawn, its enthalpy, the tank's
heat and the block angle. The block accelerates by
:func:`~rotcyl.loads.system_kernel.shaft_1dof` with N and the mean reduced inertia J
(the same vehicle and controller as the full run), the regulator delivers
p_s = min(u, p_tank) at T_s = T(p_s, h_tank) (isenthalpic), and the tank follows the mass
and energy balances of :func:`rotcyl.studies.tank.balance.integrate_tank`. The run stops
at the same events as the full one.

What it leaves out: the speed ripple within a revolution, the chambers' filling over the
first revolutions, and a controller acting within a revolution (the validity rule of
:func:`rotcyl.studies.range.setup.averaged_validity`).
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from rotcyl.air.exergy import closed_exergy
from rotcyl.air.gas import make_gas
from rotcyl.arrays import FloatArray
from rotcyl.config.sections import EngineConfig
from rotcyl.coupled.cycle import steady_cycle
from rotcyl.errors import SolverError
from rotcyl.loads import system_kernel as sk
from rotcyl.loads.system import pack
from rotcyl.loads.vehicle import output_speed
from rotcyl.progress import ProgressFn, report
from rotcyl.rigid.numeric import RigidModel
from rotcyl.studies.range.result import RangeResult
from rotcyl.studies.range.setup import RangeSetup, profile_speeds
from rotcyl.studies.tank.balance import ConstantResponse, integrate_tank, tank_exergy
from rotcyl.studies.tank.response import TWO_PI, lagrange_basis, load_torque, lobatto_nodes

#: Nodes of the table in block speed, supply pressure and supply temperature [-].
SPEED_NODES, PRESSURE_NODES, TEMPERATURE_NODES = 3, 4, 3
#: Cyclic steady-state tolerance of each node [-] and its revolutions at most.
CYCLE_TOL, MAX_CYCLES = 1e-4, 60
#: Samples of the series [-].
SAMPLES = 401
START_METHOD = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"

# the state of the mean-value model: tank, block speed, the PI integral, the system's work
# counters (z_1 .. z_4 of rotcyl.loads.system_kernel), air drawn, its enthalpy, tank heat,
# block angle
M, T, W, PI = 0, 1, 2, 3
WORKS = slice(4, 3 + sk.N_STATES)
TRACTION = 3 + sk.Z_WHEELS
DRAWN, ENTHALPY, HEAT, ANGLE = 3 + sk.N_STATES, 4 + sk.N_STATES, 5 + sk.N_STATES, 6 + sk.N_STATES
N_STATES = 7 + sk.N_STATES


def node_point(
    task: tuple[EngineConfig, float, float, float, float],
) -> tuple[float, float, int, bool]:
    """One node: (N [N m], m_rev [kg], revolutions, converged) at (w, p_s, T_s)."""
    config, omega, pressure, temperature, constant = task
    pn = config.pneumatics
    assert pn is not None
    drive = config.with_drive(
        pn.model_copy(
            update={"supply_pressure": float(pressure), "supply_temperature": float(temperature)}
        )
    )
    sc = steady_cycle(
        drive, float(omega), tol=CYCLE_TOL, max_cycles=MAX_CYCLES, samples_per_cycle=24
    )
    return sc.metrics.shaft_work / TWO_PI - constant, sc.metrics.air_mass, sc.cycles, sc.converged


class MeanEngine:
    """The tabulated cycle means N(w, p_s, T_s) and m_rev(w, p_s, T_s) (module docstring)."""

    def __init__(
        self,
        speeds: FloatArray,
        pressures: FloatArray,
        temperatures: FloatArray,
        torque: FloatArray,
        air: FloatArray,
    ) -> None:
        self.speeds, self.pressures, self.temperatures = speeds, pressures, temperatures
        self.torque, self.air = torque, air
        self.outside = 0  # evaluations clipped to the table's box

    def __call__(self, omega: float, pressure: float, temperature: float) -> tuple[float, float]:
        """(N [N m], m_rev [kg]) at one point (clipped to the table's box)."""
        point = []
        for x, nodes in (
            (omega, self.speeds),
            (pressure, self.pressures),
            (temperature, self.temperatures),
        ):
            clipped = min(max(x, nodes[0]), nodes[-1])
            if clipped != x and abs(clipped - x) > 1e-9 * max(abs(x), 1.0):
                self.outside += 1
            point.append(lagrange_basis(clipped, nodes))
        b = np.einsum("i,j,k->ijk", *point)
        return float(np.sum(b * self.torque)), float(np.sum(b * self.air))

    def to_dict(self) -> dict[str, Any]:
        """The table for ``summary.json``."""
        return {
            "speeds_rad_s": self.speeds.tolist(),
            "supply_pressures_Pa": self.pressures.tolist(),
            "supply_temperatures_K": self.temperatures.tolist(),
            "mean_net_torque_Nm": self.torque.tolist(),
            "air_per_revolution_kg": self.air.tolist(),
        }


def build_engine(
    setup: RangeSetup, workers: int | None, progress: ProgressFn | None
) -> tuple[MeanEngine, dict[str, Any]]:
    """Tabulate the engine's cycle means over the run's speeds and supply states."""
    cfg = setup.config
    tank, pn, vehicle, ctl = cfg.tank, cfg.pneumatics, cfg.vehicle, cfg.control
    assert tank is not None and pn is not None and vehicle is not None and ctl is not None
    gas = make_gas(pn.gas)
    bare = cfg.constant_supply().model_copy(update={"vehicle": None, "control": None})
    constant = load_torque(RigidModel(cfg))
    low, high, _ = profile_speeds(cfg)
    tol = setup.tolerance
    w_lo = float(output_speed(vehicle, max(low - 2.0 * tol, 0.5 * low)))
    w_hi = float(output_speed(vehicle, high + 2.0 * tol))
    speeds = lobatto_nodes(w_lo, w_hi, SPEED_NODES)
    p_hi = min(ctl.actuator_max, tank.initial_pressure)
    p_lo = max(min(ctl.actuator_min, tank.minimum_pressure), pn.exhaust_sink_pressure * 1.05)
    pressures = lobatto_nodes(p_lo, p_hi, PRESSURE_NODES)
    # pilot: the tank drained at the flow of the highest pressure at the set speed
    w_set = float(output_speed(vehicle, 0.5 * (low + high)))
    probe = node_point((bare, w_set, p_hi, tank.initial_temperature, constant))
    flow = probe[1] * w_set / TWO_PI
    path, _ = integrate_tank(
        gas, tank, pn.ambient_temperature, ConstantResponse(w_set, flow), 0.0, samples=101
    )
    h = np.asarray(gas.state(path.m_tank / tank.volume, path.T_tank).h, dtype=float)
    cold = [
        float(gas.temperature_ph(min(p, pt), hh))
        for p in (p_lo, p_hi)
        for pt, hh in zip(path.p_tank, h, strict=True)
    ]
    t_lo, t_hi = min(cold), max(max(cold), tank.initial_temperature)
    span = t_hi - t_lo
    temperatures = (
        np.array([t_hi])
        if span < 0.2
        else lobatto_nodes(t_lo - 0.25 * span, t_hi, TEMPERATURE_NODES)
    )
    tasks = [
        (bare, float(w), float(p), float(tk), constant)
        for w in speeds
        for p in pressures
        for tk in temperatures
    ]
    results = _run(tasks, workers, progress)
    shape = (speeds.size, pressures.size, temperatures.size)
    torque = np.array([r[0] for r in results]).reshape(shape)
    air = np.array([r[1] for r in results]).reshape(shape)
    facts = {
        "steady_cycles": len(tasks) + 1,
        "revolutions": int(sum(r[2] for r in results) + probe[2]),
        "not_converged": int(sum(1 for r in results if not r[3])),
        "constant_load_torque_Nm": constant,
    }
    return MeanEngine(speeds, pressures, temperatures, torque, air), facts


def _run(tasks: list[Any], workers: int | None, progress: ProgressFn | None) -> list[Any]:
    cpus = workers if workers is not None else len(os.sched_getaffinity(0))
    if cpus <= 1 or len(tasks) <= 1:
        out = []
        for task in tasks:
            out.append(node_point(task))
            report(progress, 0.8 * len(out) / len(tasks))
        return out
    ctx = multiprocessing.get_context(START_METHOD)
    with ProcessPoolExecutor(max_workers=min(cpus, len(tasks)), mp_context=ctx) as pool:
        futures = [pool.submit(node_point, task) for task in tasks]
        out = []
        for f in futures:
            out.append(f.result())
            report(progress, 0.8 * len(out) / len(tasks))
    return out


def averaged_range(
    setup: RangeSetup, workers: int | None = None, progress: ProgressFn | None = None
) -> RangeResult:
    """The range of ``setup`` with the cycle-averaged engine (module docstring)."""
    cfg = setup.config
    tank, pn, vehicle, ctl = cfg.tank, cfg.pneumatics, cfg.vehicle, cfg.control
    assert tank is not None and pn is not None and vehicle is not None and ctl is not None
    gas = make_gas(pn.gas)
    engine, facts = build_engine(setup, workers, progress)
    sp = pack(cfg)
    j_mean = float(np.mean(RigidModel(cfg).terms(np.linspace(0.0, TWO_PI, 720, endpoint=False)).J))
    m0 = float(gas.density(tank.initial_pressure, tank.initial_temperature)) * tank.volume
    t0 = tank.initial_temperature
    g, t_amb = tank.heat_conductance, pn.ambient_temperature
    d = np.zeros(sk.N_DIAG)
    dz = np.zeros(sk.N_STATES)

    def evaluate(t: float, y: FloatArray, out: FloatArray) -> None:
        st = gas.state(y[M] / tank.volume, y[T])
        p_tank, h = float(st.p), float(st.h)
        omega = float(y[W])
        u = sk.actuator(t, omega, omega, float(y[PI]), sp, d)
        p_s = min(u, p_tank)
        t_s = float(y[T]) if p_s >= p_tank else float(gas.temperature_ph(p_s, h))
        torque, m_rev = engine(omega, p_s, t_s)
        alpha = sk.shaft_1dof(t, omega, torque, j_mean, u, sp, dz, d)
        mdot = max(m_rev * omega / TWO_PI, 0.0)
        m = float(y[M])
        q = g * (t_amb - float(y[T]))
        out[M] = -mdot
        out[T] = (
            -mdot * h + q + mdot * float(st.u) + m * float(st.dudrho) * mdot / tank.volume
        ) / (m * float(st.cv))
        out[W] = alpha
        out[PI] = dz[sk.Z_PI]
        out[WORKS] = dz[sk.Z_PI + 1 :]
        out[DRAWN], out[ENTHALPY], out[HEAT], out[ANGLE] = mdot, mdot * h, q, omega
        out[N_STATES:] = (p_tank, p_s, t_s, u, mdot)

    w0 = float(cfg.initial.omega_block)
    y0 = np.zeros(N_STATES)
    y0[M], y0[T], y0[W] = m0, t0, w0
    scale = np.ones(N_STATES)
    e_ref = max(m0 * 3.0e5, 1.0)
    scale[M], scale[T], scale[W] = m0, t0, max(w0, 1.0)
    scale[PI] = ctl.actuator_max - ctl.actuator_min
    scale[WORKS], scale[DRAWN], scale[ENTHALPY], scale[HEAT] = e_ref, m0, e_ref, e_ref
    scale[ANGLE] = max(w0, 1.0) * setup.max_time
    work = np.zeros(N_STATES + 5)

    def rhs(t: float, z: FloatArray) -> FloatArray:
        evaluate(t, z * scale, work)
        return work[:N_STATES] / scale

    def depleted(t: float, z: FloatArray) -> float:
        return (
            float(gas.state(z[M] * scale[M] / tank.volume, z[T] * scale[T]).p)
            - tank.minimum_pressure
        )

    def speed_error(t: float, z: FloatArray) -> float:
        if setup.in_grace(t):
            return setup.tolerance
        omega = z[W] * scale[W]
        return setup.tolerance - abs(sk.set_speed(t, sp) - sk.measured_speed(omega, omega, sp))

    def stalled(t: float, z: FloatArray) -> float:
        return z[W] * scale[W] - 0.25 * engine.speeds[0]

    for ev in (depleted, speed_error, stalled):
        ev.terminal, ev.direction = True, -1.0  # type: ignore[attr-defined]
    report(progress, 0.85)
    sol = solve_ivp(
        rhs,
        (0.0, setup.max_time),
        y0 / scale,
        method="LSODA",
        rtol=1e-8,
        atol=1e-10,
        events=(depleted, speed_error, stalled),
        dense_output=True,
    )
    if not sol.success:
        raise SolverError(f"solve_ivp failed: {sol.message} (range, averaged engine, LSODA)")
    stop = "max_time"
    t_end = float(sol.t[-1])
    z_end = sol.y[:, -1]
    for name, te, ye in zip(
        ("pressure", "speed", "stall"), sol.t_events, sol.y_events, strict=True
    ):
        if te.size:
            stop, t_end, z_end = name, float(te[0]), ye[0]
            break
    if stop == "max_time" and ctl.profile_file is not None and not ctl.profile_repeat:
        stop = "profile_end"
    t = np.linspace(0.0, t_end, SAMPLES)
    zs = sol.sol(t)
    zs[:, -1] = z_end
    ys = zs * scale[:, None]
    series = _series(cfg, t, ys, evaluate, work, d)
    y_end = z_end * scale
    st_end = gas.state(y_end[M] / tank.volume, y_end[T])
    st0 = gas.state(m0 / tank.volume, t0)
    u_change = y_end[M] * float(st_end.u) - m0 * float(st0.u)
    energy_residual = (u_change + y_end[ENTHALPY] - y_end[HEAT]) / max(abs(y_end[ENTHALPY]), 1e-300)
    x0 = tank_exergy(gas, tank, pn.ambient_pressure, pn.ambient_temperature)
    x_end = y_end[M] * closed_exergy(
        gas, y_end[M] / tank.volume, y_end[T], pn.ambient_pressure, pn.ambient_temperature
    )
    details = {
        **facts,
        "table": engine.to_dict(),
        "table_clipped_evaluations": engine.outside,
        "mean_reduced_inertia_kg_m2": j_mean,
        "grace_s": setup.grace,
        "solver": {"method": "LSODA", "rtol": 1e-8, "nfev": int(sol.nfev)},
    }
    report(progress, 1.0)
    return RangeResult(
        method="averaged",
        method_reason=setup.method_reason,
        distance=float((y_end[ANGLE]) * vehicle.wheel_radius / vehicle.final_drive_ratio),
        run_time=t_end,
        stop=stop,
        traction_work=float(y_end[TRACTION]),
        initial_exergy=float(x0),
        final_exergy=float(x_end),
        air_used=float(m0 - y_end[M]),
        initial_mass=m0,
        tank_mass_residual=float((m0 - y_end[M] - y_end[DRAWN]) / m0),
        tank_energy_residual=float(energy_residual),
        series=series,
        config=cfg,
        tolerance=setup.tolerance,
        details=details,
    )


def _series(
    cfg: EngineConfig, t: FloatArray, ys: FloatArray, evaluate: Any, work: FloatArray, d: FloatArray
) -> dict[str, FloatArray]:
    """``range.csv`` from the mean-value states at the sample times."""
    vehicle, ctl = cfg.vehicle, cfg.control
    assert vehicle is not None and ctl is not None
    rows = []
    for k in range(t.size):
        evaluate(float(t[k]), ys[:, k], work)
        rows.append((*work[N_STATES:], d[sk.D_SET], d[sk.D_FTRAC], d[sk.D_FROAD]))
    p_tank, p_s, t_s, u, _mdot, v_set, f_t, f_road = (np.array(c) for c in zip(*rows, strict=True))
    ratio = vehicle.wheel_radius / vehicle.final_drive_ratio
    speed = ys[W] * ratio
    return {
        "t": t,
        "vehicle_speed": speed,
        "set_vehicle_speed": v_set,
        "distance": ys[ANGLE] * ratio,
        "omega_block": ys[W].copy(),
        f"actuator_{ctl.actuator}": u,
        "p_tank": p_tank,
        "T_tank": ys[T].copy(),
        "m_tank": ys[M].copy(),
        "p_supply": p_s,
        "T_supply": t_s,
        "traction_force": f_t,
        "road_load": f_road,
        "power_traction": f_t * speed,
        "work_traction": ys[TRACTION].copy(),
    }
