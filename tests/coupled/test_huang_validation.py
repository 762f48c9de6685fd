"""Single-acting drive and imposed back-pressure (the Huang et al. 2013 validation case).

``pneumatics.active_chambers = 1`` holds chamber 2 at the ambient state and shuts its
valves; ``pneumatics.exhaust_pressure`` imposes the exhaust ports' back-pressure. The
oracles: the double-acting run's chamber 1 (at a prescribed speed the chambers do not
interact without leaks), the ambient state itself, the closed-form swept volume of the
example engine, the imposed pressure, and the balances of a run with every loss on.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import rotcyl
from rotcyl.air.chamber import ChamberGeometry
from rotcyl.air.gas import make_gas
from rotcyl.coupled.cycle import balance_residuals, steady_cycle
from rotcyl.coupled.path_columns import system_balance_residuals
from rotcyl.coupled.run import simulate_pneumatic
from rotcyl.errors import ConfigError

HUANG = Path(__file__).resolve().parents[2] / "docs" / "examples" / "huang-2013.toml"
P_AMB, T_AMB = 101325.0, 293.15
RHO_AMB = float(make_gas("ideal").density(P_AMB, T_AMB))


@pytest.mark.parametrize(
    ("overrides", "key"),
    [
        (["pneumatics.active_chambers=0"], "pneumatics.active_chambers"),
        (["pneumatics.active_chambers=3"], "pneumatics.active_chambers"),
        (["pneumatics.active_chambers=true"], "pneumatics.active_chambers"),
        (["pneumatics.active_chambers=1.5"], "pneumatics.active_chambers"),
        (["pneumatics.exhaust_pressure=5e4"], "pneumatics.exhaust_pressure"),
        (["pneumatics.exhaust_pressure=6e5"], "pneumatics.exhaust_pressure"),
        (["pneumatics.exhaust_pressure=-1"], "pneumatics.exhaust_pressure"),
        (
            [
                "pneumatics.exhaust_pressure=1.5e5",
                "lines.exhaust_volume=5e-5",
                "lines.muffler_conductance=1.2e-7",
            ],
            "pneumatics.exhaust_pressure",
        ),
    ],
)
def test_new_keys_refused_out_of_range(overrides: list[str], key: str) -> None:
    with pytest.raises(ConfigError) as info:
        rotcyl.preset("shop-air", overrides)
    message = str(info.value)
    assert key in message and "\n" not in message


def test_single_acting_is_chamber_one_of_the_double_acting_engine() -> None:
    omega = 100.0
    double = steady_cycle(rotcyl.preset("shop-air"), omega, tol=1e-6, samples_per_cycle=180)
    single = steady_cycle(
        rotcyl.preset("shop-air", ["pneumatics.active_chambers=1"]),
        omega,
        tol=1e-6,
        samples_per_cycle=180,
    )
    c = single.result.columns
    # chamber 2 is the ambient air in its volume: p, T exact, m to the solver's accuracy
    np.testing.assert_allclose(c["p2"], P_AMB, rtol=1e-12)
    np.testing.assert_allclose(c["T2"], T_AMB, rtol=1e-12)
    m_amb = RHO_AMB * c["V2"]  # integrated as dm/dt = rho_a dV/dt: to the solver's atol
    np.testing.assert_allclose(c["m2"], m_amb, rtol=0.0, atol=1e-6 * float(np.max(m_amb)))
    assert np.all(c["valve_supply2"] == 0.0) and np.all(c["valve_exhaust2"] == 0.0)
    ms, md = single.metrics, double.metrics
    assert ms.indicated_work2 == 0.0
    # its indicated work and air are chamber 1's of the double-acting engine (the two
    # chambers do not interact at a prescribed speed; both converged to 1e-6)
    assert ms.indicated_work == pytest.approx(md.indicated_work1, rel=1e-5)
    assert ms.air_mass == pytest.approx(0.5 * md.air_mass, rel=1e-4)
    np.testing.assert_allclose(c["p1"], double.result.columns["p1"], rtol=1e-4)


def test_huang_example_sweeps_the_papers_displacement() -> None:
    cfg = rotcyl.load_config(HUANG)
    g = cfg.geometry
    geo = ChamberGeometry(g.bore, g.crank_radius, cfg.pneumatics.dead_volume)
    closed_form = math.pi / 4.0 * g.bore**2 * g.stroke
    assert geo.swept_volume == pytest.approx(closed_form, rel=1e-12)
    assert closed_form == pytest.approx(100.0e-6, rel=1e-12)  # the paper's 100 cm^3
    assert cfg.pneumatics.active_chambers == 1
    # compression ratio 9 of the original engine: V_dead = V_s / 8
    assert cfg.pneumatics.dead_volume == pytest.approx(closed_form / 8.0, rel=1e-12)


@pytest.mark.slow
def test_imposed_back_pressure_is_the_exhaust_pressure() -> None:
    p_e = 1.5e5
    base = ["pneumatics.exhaust_pressure=1.5e5"]
    path = steady_cycle(
        rotcyl.preset("shop-air", [*base, "heat.model='constant'"]),
        100.0,
        tol=1e-5,
        samples_per_cycle=90,
    )
    plain = steady_cycle(rotcyl.preset("shop-air", base), 100.0, tol=1e-5, samples_per_cycle=90)
    np.testing.assert_allclose(path.result.columns["p_exhaust"], p_e, rtol=1e-15)
    # two implementations (plain right-hand side, air-path network) of the same sink
    assert path.metrics.indicated_work == pytest.approx(plain.metrics.indicated_work, rel=1e-4)
    # an open exhaust port drives its chamber towards p_e, not the ambient
    c = plain.result.columns
    assert np.min(c["p1"]) > 0.99 * p_e
    # and the back-pressure costs work against discharging to the ambient
    free = steady_cycle(rotcyl.preset("shop-air"), 100.0, tol=1e-5, samples_per_cycle=90)
    assert plain.metrics.indicated_work < free.metrics.indicated_work


def test_balances_close_single_acting_with_every_loss_on() -> None:
    """The Huang example with its air path (ring leak, Annand heat, back-pressure) and a
    lumped wall, from rest: chamber 2's vent keeps both balances closed."""
    cfg = rotcyl.load_config(
        HUANG,
        [
            "pneumatics.exhaust_pressure=1.5e5",
            "leakage.piston_gap_height=1.5e-4",
            "leakage.piston_gap_width=2e-3",
            "leakage.piston_gap_length=1e-3",
            "leakage.chambers_gap_height=5e-6",
            "leakage.chambers_gap_width=0.02",
            "leakage.chambers_gap_length=0.01",
            "heat.model='annand'",
            "heat.wall='lumped'",
            "heat.wall_heat_capacity=5",
            "heat.wall_conductance=0.5",
            "heat.wall_initial_temperature=320",
        ],
    )
    run = simulate_pneumatic(cfg, t_end=0.1, last_revolution_samples=0)
    assert not run.solver["stalled"]
    np.testing.assert_allclose(run["p2"], P_AMB, rtol=1e-12)
    np.testing.assert_allclose(run["p_exhaust"], 1.5e5, rtol=1e-15)
    res = {**balance_residuals(run), **system_balance_residuals(run)}
    assert res["mass_balance_residual"] < 1e-12
    assert res["system_mass_residual"] < 1e-12
    assert res["air_energy_residual"] < 1e-5
    assert res["system_energy_residual"] < 1e-5


def test_starting_torque_refuses_the_new_modes() -> None:
    from rotcyl.studies.starting.study import static_torque

    with pytest.raises(ConfigError, match="pneumatics.active_chambers"):
        static_torque(rotcyl.preset("shop-air", ["pneumatics.active_chambers=1"]), [0.5])


def test_elastic_engine_runs_single_acting() -> None:
    """The vent is the drive's, so the elastic mechanism gets it too."""
    cfg = rotcyl.preset(
        "shop-air",
        ["pneumatics.active_chambers=1", "simulation.model=elastic", "stiffness.rod=1e7"],
    )
    run = simulate_pneumatic(cfg, t_end=0.01, last_revolution_samples=0)
    assert run.model == "elastic-pneumatic"
    np.testing.assert_allclose(run["p2"], P_AMB, rtol=1e-12)
    assert np.max(run["p1"]) > 3.0 * P_AMB  # chamber 1 still fills and drives
    res = balance_residuals(run)
    assert res["mass_balance_residual"] < 1e-12 and res["air_energy_residual"] < 1e-5
