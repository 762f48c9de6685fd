"""Coupled engine: mass and energy bookkeeping, stalls, dead-centre start, tank, real gas."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotcyl.air.shop_air import shop_air
from rotcyl.config.air import Tank
from rotcyl.coupled.cycle import cycle_metrics
from rotcyl.coupled.engine import PneumaticEngine
from rotcyl.coupled.run import simulate_pneumatic
from rotcyl.studies.starting.study import static_torque


@pytest.fixture(scope="module")
def shop():
    return shop_air()


@pytest.fixture(scope="module", params=["compiled", "numpy"])
def run(shop, request):
    """The start-up through either right-hand side (simulation.kernel): the checks hold for both."""
    config, _ = shop
    res = simulate_pneumatic(config.with_values({"simulation.kernel": request.param}), t_end=0.6)
    assert res.solver["kernel"] == request.param
    return res


@pytest.mark.slow
def test_start_from_rest_runs_up(run) -> None:
    assert not run.solver["stalled"]
    assert 0.0 < run.solver["release_time"] < 0.01
    assert run["omega_block"][-1] > 20.0
    for name in (
        "p1",
        "p2",
        "T1",
        "T2",
        "V1",
        "V2",
        "mdot_supply1",
        "mdot_exhaust2",
        "torque_pneumatic",
    ):
        assert np.all(np.isfinite(run[name]))


@pytest.mark.slow
def test_mass_conservation(run) -> None:
    m = run["m1"] + run["m2"]
    residual = run["mass_supply"] - run["mass_exhaust"] - (m - m[0])
    assert np.max(np.abs(residual)) < 1e-9 * run["mass_supply"][-1]


def test_first_law_per_chamber(run, shop) -> None:
    """ΔU = enthalpy in + heat - ∫p dV, with ∫p dV = W_ind(gauge) + p_a ΔV."""
    _, pn = shop
    for i in ("1", "2"):
        u = run[f"internal_energy{i}"]
        p_dv = run[f"work_indicated{i}"] + pn.ambient_pressure * (run[f"V{i}"] - run[f"V{i}"][0])
        rhs = run[f"enthalpy_in{i}"] + run[f"heat_wall{i}"] - p_dv
        scale = np.max(np.abs(run[f"enthalpy_in{i}"]))
        assert np.max(np.abs(u - u[0] - rhs)) < 1e-5 * scale


def test_indicated_work_is_mechanical_gain_plus_dissipation(run, shop) -> None:
    config, _ = shop
    assert run.energy_balance_residual() < 1e-6
    # W_ext = load work + pneumatic work: the load is 2 N m on output 2
    w_ind = run["work_indicated1"] + run["work_indicated2"]
    load = -config.load.output2_torque * (run["phi_block"] - run["phi_block"][0])
    np.testing.assert_allclose(run["work_external"] - w_ind, load, atol=1e-6 * np.max(w_ind))
    # the torque column is the generalised force of the pressures
    area = math.pi * config.geometry.bore**2 / 4
    lever = 2 * config.geometry.crank_radius * area * np.sin(run["phi_block"])
    q = (run["p1"] - run["p2"]) * lever
    np.testing.assert_allclose(
        run["torque_pneumatic"], q, rtol=1e-12, atol=1e-12 * np.max(np.abs(q))
    )


def test_cycle_metrics_of_free_run(run, shop) -> None:
    _, pn = shop
    m = cycle_metrics(run)
    assert m.indicated_work > 0 and m.air_mass > 0
    assert m.speed_fluctuation > 0
    # 0.6 s from rest the engine is still running up: most of the indicated work goes into
    # the flywheel, so no efficiency is reported for this revolution (issue 9)
    assert not m.steady
    assert m.mechanical_energy_change > 1e-3 * m.indicated_work
    assert m.exergy_efficiency is None and m.isothermal_efficiency is None
    assert "not steady" in m.efficiency_reason


def test_dead_centre_start_stalls_honestly(shop) -> None:
    config, pn = shop
    for phi0 in (0.0, math.pi):
        cfg = config.model_copy(
            update={"initial": config.initial.model_copy(update={"phi_block": phi0})}
        )
        res = simulate_pneumatic(cfg, t_end=0.05)
        assert res.solver["stalled"] and res.solver["stall_time"] == 0.0
        assert np.all(res["omega_block"] == 0.0) and np.all(res["phi_block"] == phi0)
        # the chambers did fill: the valve works, the lever arm is zero
        assert max(res["p1"][-1], res["p2"][-1]) >= pn.ambient_pressure
    st = static_torque(config, np.array([0.0, math.pi]))
    assert np.all(np.abs(st["torque"]) < 1e-10)


@pytest.mark.parametrize("kernel", ["compiled", "numpy"])
@pytest.mark.slow
def test_overload_stalls_cleanly(shop, kernel: str) -> None:
    config, _ = shop
    config = config.with_values({"simulation.kernel": kernel})
    cfg = config.model_copy(
        update={
            "load": config.load.model_copy(update={"output2_torque": 40.0}),
            "initial": config.initial.model_copy(update={"omega_block": 20.0}),
        }
    )
    res = simulate_pneumatic(cfg, t_end=2.0)
    assert res.solver["stalled"]
    assert 0.0 < res.solver["stall_time"] < 2.0
    assert abs(res["omega_block"][-1]) < 1e-6
    assert res.t[-1] == pytest.approx(res.solver["stall_time"])


@pytest.mark.parametrize("kernel", ["compiled", "numpy"])
@pytest.mark.slow
def test_prescribed_speed_energy_balance(shop, kernel: str) -> None:
    config, _ = shop
    config = config.with_values({"simulation.kernel": kernel})
    # The energy counters are integrated with the state, so the residual is an
    # integration error: below rtol, and shrinking with it.
    coarse = simulate_pneumatic(config, prescribed_speed=30.0, t_end=0.25)
    fine = simulate_pneumatic(config, prescribed_speed=30.0, t_end=0.25, rtol=1e-9, atol=1e-11)
    np.testing.assert_allclose(coarse["omega_block"], 30.0)
    assert coarse.energy_balance_residual() < config.simulation.rtol
    assert fine.energy_balance_residual() < 1e-9


@pytest.mark.parametrize(("p", "z_expected"), [(6.0e5, 0.998), (2.0e7, 1.026)])
def test_real_gas_tank_mass_follows_z(shop, p: float, z_expected: float) -> None:
    config, pn = shop
    tank = Tank(volume=0.01, initial_pressure=p, regulator_pressure=5.9e5, minimum_pressure=5.9e5)
    ideal = PneumaticEngine(config.with_drive(pn, tank))
    real = PneumaticEngine(config.with_drive(pn.model_copy(update={"gas": "coolprop"}), tank))
    z = ideal.tank_mass0 / real.tank_mass0
    assert z == pytest.approx(z_expected, abs=1e-3)
