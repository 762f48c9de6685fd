"""The compiled BDF stepper (``rotcyl.coupled.implicit_bdf``) against solve_ivp.

Oracles: scipy's ``solve_ivp(method="BDF")`` on the same compiled right-hand side (the
stepper is its algorithm step for step: with scipy's Newton test the two runs differ only
by rounding), solve_ivp's LSODA (another method: the runs agree to the solver's global
error), LSODA at a tolerance 1000 times tighter (convergence under refinement), the
depletion event's defining pressure, and the tank's mass balance.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rotcyl.air.shop_air import shop_air
from rotcyl.config.air import Tank
from rotcyl.config.parameters import preset_config
from rotcyl.coupled.bdf_solve import solve_bdf
from rotcyl.coupled.engine import PneumaticEngine
from rotcyl.coupled.run import simulate_pneumatic
from rotcyl.errors import SolverError


def _small_tank(method: str, **values: object):
    """Shop air on a 0.2 L tank at 1.2 MPa: depleted at the 0.6 MPa regulator in ~0.3 s."""
    config, pn = shop_air()
    tank = Tank(volume=2e-4, initial_pressure=1.2e6, regulator_pressure=6e5, minimum_pressure=6e5)
    return config.with_drive(pn, tank).with_values(
        {"simulation.method": method, "simulation.t_end": 5.0, **values}
    )


def _pneumobil(method: str, t_end: float, **values: object):
    """The pneumobil preset (CoolProp air, 20 MPa tank, vehicle) from rest."""
    return preset_config("pneumobil").with_values(
        {"simulation.method": method, "simulation.t_end": t_end, **values}
    )


def test_step_for_step_as_solve_ivp_bdf() -> None:
    """With scipy's Newton test the stepper runs scipy's algorithm: the same solution.

    The stepper factorises only the iteration matrix's dynamic block with its own loops
    (not LAPACK's), so the two runs part by rounding; a Newton or step decision on the
    edge then goes the other way now and then (measured: 146 steps and 413 right-hand
    sides against 385), and from there the runs differ by their local errors: below rtol
    on states of order 1, and the step counts within 10 %.
    """
    config, _ = shop_air()
    engine = PneumaticEngine(config.with_values({"simulation.method": "BDF"}))
    air = engine.compiled_air()
    dynamic = np.array(engine.dynamic_indices("free"), dtype=np.int64)
    z0 = engine.initial_state(0.5, 60.0) / engine.scale
    fun, jac = air.solver_functions(0, dynamic)
    t_eval = np.linspace(0.0, 0.02, 21)
    rtol, atol = 1e-7, 1e-9
    ref = solve_ivp(fun, (0.0, 0.02), z0, method="BDF", t_eval=t_eval, rtol=rtol, atol=atol,
                    jac=jac)  # fmt: skip
    module, args, directions = air.stepper(0, dynamic, (), (0.0, 0.0))
    sol = solve_bdf(module, z0, (0.0, 0.02), t_eval, args, directions, rtol, atol,
                    scipy_newton=True, dynamic=dynamic)  # fmt: skip
    assert ref.status == 0 and sol.event == -1
    assert sol.nsteps > 100
    assert sol.z.shape == ref.y.shape
    scale = np.maximum(np.abs(ref.y), 1.0)
    assert np.max(np.abs(sol.z - ref.y) / scale) < rtol
    assert abs(sol.nfev - ref.nfev) < 0.1 * ref.nfev
    assert abs(sol.nlu - ref.nlu) <= 0.1 * ref.nlu + 1


@pytest.fixture(scope="module")
def tank_runs() -> dict[str, object]:
    """The small tank to depletion: compiled BDF, LSODA, and LSODA 1000x tighter."""
    return {
        "bdf": simulate_pneumatic(_small_tank("BDF")),
        "lsoda": simulate_pneumatic(_small_tank("LSODA")),
        "bdf_loose": simulate_pneumatic(_small_tank("BDF", **{"simulation.rtol": 1e-5})),
        "ref": simulate_pneumatic(
            _small_tank("LSODA", **{"simulation.rtol": 1e-10, "simulation.atol": 1e-12})
        ),
    }


def test_tank_depletion_agrees_with_lsoda(tank_runs: dict) -> None:
    """The same depletion time, work and air as LSODA to the global error of rtol = 1e-7.

    The error of both is a few rtol per unit of the solution times the amplification of
    the valve events (measured: LSODA's own error against rtol 1e-10 is ~1e-6 here), so
    1e-5 relative holds for both with margin and would catch a wrong step or event.
    """
    bdf, lsoda = tank_runs["bdf"], tank_runs["lsoda"]
    assert bdf.solver["integrator"] == "compiled BDF"
    assert "integrator" not in lsoda.solver
    assert bdf.solver["depleted"] and lsoda.solver["depleted"]
    t_b, t_l = float(bdf.t[-1]), float(lsoda.t[-1])
    assert t_b == pytest.approx(t_l, rel=1e-5)
    for key in ("work_external", "mass_supply", "omega_block"):
        scale = float(np.max(np.abs(lsoda.columns[key])))
        assert abs(bdf.columns[key][-1] - lsoda.columns[key][-1]) < 1e-5 * scale, key


def test_tank_depletion_event_is_located_on_the_dense_output(tank_runs: dict) -> None:
    """At the depletion event the tank is at its minimum pressure (Brent's root to 4 eps in
    time: the pressure's error is its rate times that, and the dense output's error)."""
    res = tank_runs["bdf"]
    assert res.columns["p_tank"][-1] == pytest.approx(6e5, rel=1e-8)


def test_tank_mass_balance_closes(tank_runs: dict) -> None:
    """Tank + chambers + exhaust hold the initial mass; the drawn air is the supply counter."""
    res = tank_runs["bdf"]
    m = res["m1"] + res["m2"] + res["m_tank"] + res["mass_exhaust"]
    assert np.max(np.abs(m - m[0])) < 1e-9 * m[0]
    drawn = res["m_tank"][0] - res["m_tank"]
    np.testing.assert_allclose(drawn, res["mass_supply"], atol=1e-10 * res["m_tank"][0])


def test_converges_under_tolerance_refinement(tank_runs: dict) -> None:
    """The depletion time's error against rtol 1e-10 falls as the tolerance is tightened."""
    ref = float(tank_runs["ref"].t[-1])
    err_loose = abs(float(tank_runs["bdf_loose"].t[-1]) - ref)
    err = abs(float(tank_runs["bdf"].t[-1]) - ref)
    assert err < 1e-6 * ref
    assert err < 0.1 * err_loose or err_loose < 1e-7 * ref


@pytest.mark.parametrize("t_end", [0.3])
def test_pneumobil_start_up_agrees_with_lsoda(t_end: float) -> None:
    """From rest on CoolProp air with the vehicle: the release event and the state at the
    end agree with LSODA's to the global error (the release root on each dense output:
    to rtol of its time; the speed to 1e-5 of its value, as the tank test says)."""
    bdf = simulate_pneumatic(_pneumobil("BDF", t_end))
    lsoda = simulate_pneumatic(_pneumobil("LSODA", t_end))
    assert bdf.solver["integrator"] == "compiled BDF"
    assert bdf.solver["release_time"] == pytest.approx(lsoda.solver["release_time"], rel=1e-4)
    for key in ("omega_block", "p_tank", "work_external"):
        a, b = bdf.columns[key], lsoda.columns[key]
        assert a.shape == b.shape
        assert np.max(np.abs(a - b)) < 1e-5 * np.max(np.abs(b)), key


def test_non_finite_initial_state_is_a_solver_error() -> None:
    config, _ = shop_air()
    engine = PneumaticEngine(config.with_values({"simulation.method": "BDF"}))
    air = engine.compiled_air()
    dynamic = np.array(engine.dynamic_indices("free"), dtype=np.int64)
    z0 = engine.initial_state(0.5, 60.0) / engine.scale
    z0[2] = math.nan
    module, args, directions = air.stepper(0, dynamic, (), (0.0, 0.0))
    with pytest.raises(SolverError, match="non-finite initial state"):
        solve_bdf(module, z0, (0.0, 0.01), np.array([0.01]), args, directions, 1e-7, 1e-9)


def test_unknown_solver_option_names_it() -> None:
    config, _ = shop_air()
    engine = PneumaticEngine(config.with_values({"simulation.method": "BDF"}))
    y0 = engine.initial_state(0.5, 60.0)
    with pytest.raises(ValueError, match="'vectorized' is invalid for method 'BDF'"):
        engine.integrate(y0, (0.0, 0.01), np.array([0.01]), "free", method="BDF",
                         vectorized=True)  # fmt: skip


def test_every_event_runs_in_the_compiled_stepper() -> None:
    """The hooks know every event; the speed error needs a set speed: refused in both paths."""
    engine = PneumaticEngine(shop_air()[0].with_values({"simulation.method": "BDF"}))
    assert engine.compiled_stepper_ready(("stall", "depleted", "gas_range", "release"))
    numpy = PneumaticEngine(shop_air()[0].with_values({"simulation.kernel": "numpy"}))
    assert not numpy.compiled_stepper_ready(("stall",))
    system = PneumaticEngine(_pneumobil("BDF", 1.0))
    assert system.compiled_stepper_ready(("stall", "depleted", "speed_error", "gas_range"))
    y0 = engine.initial_state(0.5, 60.0)
    for eng in (engine, numpy):
        with pytest.raises(ValueError, match="'speed_error' is invalid"):
            eng.integrate(y0, (0.0, 0.01), np.array([0.01]), "free", method="BDF",
                          events=("speed_error",))  # fmt: skip


def test_a_grace_the_stepper_cannot_call_is_refused() -> None:
    engine = PneumaticEngine(_pneumobil("BDF", 1.0))
    engine.speed_grace = lambda t: t < 1.0  # type: ignore[assignment]
    y0 = engine.initial_state(0.5, 20.0)
    with pytest.raises(TypeError, match="speed_grace = .* is invalid"):
        engine.integrate(y0, (0.0, 0.01), np.array([0.01]), "free", method="BDF",
                         events=("speed_error",))  # fmt: skip


@pytest.mark.slow
def test_pneumobil_tank_run_agrees_with_lsoda() -> None:
    """``tank_run(method="full")`` of the pneumobil (CoolProp air, vehicle) on a 0.2 L tank,
    from rest to depletion: the compiled stepper against solve_ivp's LSODA.

    The same run time, shaft work and air to 1e-5 (the global error of rtol = 1e-7, as the
    small tank's test says), and for each its tank's mass balance to rounding: the mass
    lost is the supply counter's (two integrated states).
    """
    from rotcyl.studies.tank.run import tank_run

    runs = {}
    for method in ("BDF", "LSODA"):
        cfg = _pneumobil(method, 30.0, **{"tank.volume": 2e-4})
        runs[method] = tank_run(cfg, method="full")
    bdf, lsoda = runs["BDF"], runs["LSODA"]
    assert bdf.details["solver"]["integrator"] == "compiled BDF"
    assert "integrator" not in lsoda.details["solver"]
    assert bdf.depleted and lsoda.depleted
    assert bdf.run_time == pytest.approx(lsoda.run_time, rel=1e-5)
    assert bdf.shaft_work == pytest.approx(lsoda.shaft_work, rel=1e-5)
    assert bdf.air_used == pytest.approx(lsoda.air_used, rel=1e-5)
    for run in (bdf, lsoda):
        drawn = run.details["air_drawn_counter"]
        assert abs(run.air_used - drawn) < 1e-10 * run.initial_mass
