"""Issue 9: exergy efficiency, unsteady cycles, balance residuals, real-gas tank exergy,
the real-gas range and the dense last revolution.

Oracles: the ideal-gas exergies in closed form (computed here by hand from R, c_p), direct
CoolProp property calls (``PropsSI`` at (p, T), not the model's (ρ, T) path), the
quasi-static isothermal cycle with complete expansion (W/m = R T_w ln(p_s/p_a) for any
supply temperature, so η_ex = R T_a ln(p_s/p_a) / ψ_s with T_w = T_a) and the second
law (η_ex <= 1).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import trapezoid

from helpers import quasi_static_drive
from rotcyl.air.chamber import ChamberGeometry
from rotcyl.air.exergy import (
    closed_exergy,
    flow_exergy,
    ideal_closed_exergy,
    ideal_flow_exergy,
)
from rotcyl.air.gas import CoolPropAir, IdealGas
from rotcyl.air.shop_air import shop_air
from rotcyl.config.air import Tank
from rotcyl.config.parameters import preset_config
from rotcyl.coupled.cycle import balance_residuals, cycle_metrics, steady_cycle
from rotcyl.coupled.run import forward_part, simulate_pneumatic
from rotcyl.errors import ConfigError
from rotcyl.studies.map.files import map_csv, map_summary
from rotcyl.studies.map.study import CSV_COLUMNS, operating_map
from rotcyl.studies.tank.balance import isothermal_exergy, tank_exergy

PS, PA, TA = 6.0e5, 101325.0, 293.15
R = 8.314462618 / 0.02896546
CP = 3.5 * R


# --------------------------------------------------------------------------- exergy oracles


@pytest.mark.parametrize("t_s", [200.0, TA, 400.0])
def test_ideal_flow_exergy_by_hand(t_s: float) -> None:
    hand = R * TA * math.log(PS / PA) + CP * ((t_s - TA) - TA * math.log(t_s / TA))
    gas = IdealGas()
    assert flow_exergy(gas, PS, t_s, PA, TA) == pytest.approx(hand, rel=1e-13)
    assert ideal_flow_exergy(gas, PS, t_s, PA, TA) == pytest.approx(hand, rel=1e-13)
    # away from T_a the stream carries more exergy than its isothermal part
    assert hand >= R * TA * math.log(PS / PA) * (1.0 - 1e-15)
    assert flow_exergy(gas, PA, TA, PA, TA) == pytest.approx(0.0, abs=1e-9)


def _props(name: str, p: float, t: float) -> float:
    import CoolProp.CoolProp as cp

    return float(cp.PropsSI(name, "P", p, "T", t, "Air"))


@pytest.mark.parametrize(("p", "t"), [(PS, 200.0), (PS, TA), (2.0e7, 293.15)])
def test_coolprop_flow_exergy_is_h_minus_t0_s_from_propssi(p: float, t: float) -> None:
    direct = (
        _props("H", p, t) - _props("H", PA, TA) - TA * (_props("S", p, t) - _props("S", PA, TA))
    )
    assert flow_exergy(CoolPropAir(), p, t, PA, TA) == pytest.approx(direct, rel=1e-9)


def test_coolprop_flow_exergy_near_ideal_conditions() -> None:
    """At 1.5 bar and 300 K air is ideal to ~1e-4 (Z - 1 ≈ -2e-4): both exergies agree."""
    real = flow_exergy(CoolPropAir(), 1.5e5, 300.0, PA, TA)
    ideal = ideal_flow_exergy(IdealGas(), 1.5e5, 300.0, PA, TA)
    assert real == pytest.approx(ideal, rel=2e-3)


def test_ideal_tank_exergy_closed_form_and_isothermal_limit() -> None:
    gas = IdealGas()
    for t0 in (250.0, TA, 350.0):
        tank = Tank(
            volume=0.01,
            initial_pressure=2.0e7,
            initial_temperature=t0,
            regulator_pressure=6.0e5,
            minimum_pressure=6.0e5,
        )
        m0 = 2.0e7 * 0.01 / (R * t0)
        hand = m0 * ideal_closed_exergy(gas, 2.0e7, t0, PA, TA)
        assert tank_exergy(gas, tank, PA, TA) == pytest.approx(hand, rel=1e-12)
        if t0 == TA:
            assert hand == pytest.approx(isothermal_exergy(0.01, 2.0e7, PA), rel=1e-12)
    rho = 2.0e7 / (R * 350.0)
    assert closed_exergy(gas, rho, 350.0, PA, TA) == pytest.approx(
        ideal_closed_exergy(gas, 2.0e7, 350.0, PA, TA), rel=1e-12
    )


def test_coolprop_tank_exergy_from_propssi() -> None:
    """m0 [(u - u0) + p0 (v - v0) - T0 (s - s0)] with every property from PropsSI at (p, T):
    3.7 % below the ideal-gas isothermal exergy at 20 MPa (the old, ideal-gas figure)."""
    tank = Tank(
        volume=0.01,
        initial_pressure=2.0e7,
        initial_temperature=TA,
        regulator_pressure=6.0e5,
        minimum_pressure=6.0e5,
    )
    p, t = 2.0e7, TA
    rho, rho0 = _props("D", p, t), _props("D", PA, TA)
    per_kg = (
        _props("U", p, t)
        - _props("U", PA, TA)
        + PA * (1.0 / rho - 1.0 / rho0)
        - TA * (_props("S", p, t) - _props("S", PA, TA))
    )
    x = tank_exergy(CoolPropAir(), tank, PA, TA)
    assert x == pytest.approx(rho * 0.01 * per_kg, rel=1e-9)
    ratio = isothermal_exergy(0.01, p, PA) / x
    assert 1.035 < ratio < 1.040


# --------------------------------------------------------------------------- efficiencies of real runs


@pytest.fixture(scope="module")
def swept(paper_config) -> float:
    g = paper_config.geometry
    return ChamberGeometry(g.bore, g.crank_radius, 1.0).swept_volume


def _complete_expansion_drive(swept: float, t_s: float):
    """Quasi-static isothermal drive whose cut-off expands the air exactly to p_a at BDC."""
    v_dead = 1e-4 * swept
    # V(θ_c) = V_dead + V_s (1 - cos θ_c)/2 = (p_a/p_s)(V_s + V_dead)
    cos_c = 1.0 - 2.0 * ((PA / PS) * (swept + v_dead) - v_dead) / swept
    pn = quasi_static_drive(swept, math.acos(cos_c), 1.0e5, supply_pressure=PS)
    return pn.model_copy(update={"supply_temperature": t_s})


@pytest.mark.parametrize("t_s", [200.0, TA, 400.0])
def test_exergy_efficiency_is_at_most_one_at_cold_ambient_and_hot_supply(
    paper_config, swept: float, t_s: float
) -> None:
    """Isothermal walls at T_a, complete expansion: W/m = R T_a ln(p_s/p_a) for any T_s.

    Before issue 9 the only figure was W/(m R T_s ln r): 1.465 at 200 K supply, beyond the
    second law; η_ex is 0.887 there (0.9997 at T_a, 0.904 at 400 K). Tolerance 3e-3: the quasi-static set-up's errors (≈ 1e-4 each, see
    test_pneumatics_cycle) and the port ramps at the cut-off of this shorter admission.
    """
    pn = _complete_expansion_drive(swept, t_s)
    sc = steady_cycle(paper_config.with_drive(pn), 1.0, rtol=1e-7, atol=1e-10, tol=1e-4)
    assert sc.converged
    m = sc.metrics
    psi = R * TA * math.log(PS / PA) + CP * ((t_s - TA) - TA * math.log(t_s / TA))
    assert m.supply_exergy == pytest.approx(psi, rel=1e-12)
    assert m.steady and m.efficiency_reason is None
    assert m.exergy_efficiency <= 1.0
    assert m.exergy_efficiency == pytest.approx(R * TA * math.log(PS / PA) / psi, rel=3e-3)
    # the isothermal efficiency is defined at T_a: it equals η_ex at T_s = T_a ...
    iso = m.shaft_work / (m.air_mass * R * TA * math.log(PS / PA))
    assert m.isothermal_efficiency == pytest.approx(iso, rel=1e-12)
    if t_s == TA:
        assert m.isothermal_efficiency == pytest.approx(m.exergy_efficiency, rel=1e-12)
    # ... and here stays at its quasi-static limit 1 for any T_s (the walls bring the air
    # to T_a), while η_ex < 1 off T_a: the walls destroy the supply's thermal exergy
    assert m.isothermal_efficiency == pytest.approx(1.0, abs=3e-3)
    if t_s != TA:
        assert m.exergy_efficiency < 0.91


def test_exergy_efficiency_of_shop_air_is_below_one_with_cold_supply() -> None:
    config, pn = shop_air()
    for t_s in (200.0, 400.0):
        cold = config.with_drive(pn.model_copy(update={"supply_temperature": t_s}))
        m = steady_cycle(cold, 100.0).metrics
        assert 0.0 < m.exergy_efficiency < 1.0


def test_no_air_reports_none_with_a_reason() -> None:
    """A supply path that passes (almost) nothing: 0/0, not a number (before: ~1e12)."""
    config, pn = shop_air()
    pn = pn.model_copy(update={"supply_conductance": 1e-18})
    omega = 50.0
    res = simulate_pneumatic(
        config.with_drive(pn),
        prescribed_speed=omega,
        t_end=1.2 * 2 * math.pi / omega,
        last_revolution_samples=0,
    )
    m = cycle_metrics(res)
    assert m.exergy_efficiency is None and m.isothermal_efficiency is None
    assert m.efficiency_reason.startswith("no air used")
    assert m.to_dict()["exergy_efficiency"] is None


def test_stalling_run_reports_no_efficiency() -> None:
    """12 N m on output 2 from 100 rad/s: the block decelerates and stalls at 1.49 s. Its
    last revolution's shaft work includes the kinetic energy given up (75.4 J of shaft
    work from 55.7 J of indicated work), so W/(m R T ln r) came out above 1 before."""
    config, _ = shop_air()
    cfg = config.model_copy(
        update={
            "load": config.load.model_copy(update={"output2_torque": 12.0}),
            "initial": config.initial.model_copy(update={"omega_block": 100.0}),
        }
    )
    res = simulate_pneumatic(cfg, t_end=3.0, last_revolution_samples=0)
    assert res.solver["stalled"]
    m = cycle_metrics(forward_part(res))
    assert m.shaft_work > m.indicated_work  # the kinetic energy given up
    assert not m.steady and m.mechanical_energy_change < -1e-3 * m.indicated_work
    assert m.exergy_efficiency is None and m.isothermal_efficiency is None
    assert "not steady" in m.efficiency_reason


# --------------------------------------------------------------------------- residuals in the map


def test_map_csv_and_summary_carry_residuals_and_exergy_efficiency() -> None:
    config, _ = shop_air()
    opmap = operating_map(config, [100.0], [6.0e5], workers=1)
    point = opmap.points[0]
    for name in ("energy_balance_residual", "mass_balance_residual", "air_energy_residual"):
        assert name in CSV_COLUMNS
        assert 0.0 <= point.residuals[name] < 1e-5
    doc = map_summary(opmap, config)
    assert doc["residuals"] == pytest.approx(point.residuals)
    assert doc["peak_efficiency"]["exergy_efficiency"] == pytest.approx(
        point.metrics.exergy_efficiency
    )
    header, row = map_csv(opmap).splitlines()[:2]
    values = dict(zip(header.split(","), row.split(","), strict=True))
    assert float(values["exergy_efficiency"]) == pytest.approx(point.metrics.exergy_efficiency)
    assert float(values["energy_balance_residual"]) == point.residuals["energy_balance_residual"]
    assert values["efficiency_reason"] == ""


def test_balance_residuals_shrink_with_the_tolerance() -> None:
    config, _ = shop_air()
    coarse = simulate_pneumatic(config, t_end=0.2, last_revolution_samples=0)
    fine = simulate_pneumatic(config, t_end=0.2, rtol=1e-10, atol=1e-12, last_revolution_samples=0)
    rc, rf = balance_residuals(coarse), balance_residuals(fine)
    assert rc["mass_balance_residual"] < 1e-12  # the mass counters are exact sums
    assert rf["air_energy_residual"] < rc["air_energy_residual"]
    assert rf["energy_balance_residual"] < rc["energy_balance_residual"]


# --------------------------------------------------------------------------- real-gas range


def test_coolprop_states_outside_the_gas_region_are_named() -> None:
    gas = CoolPropAir()
    assert gas.outside_gas(1.2, 293.15) == ""
    assert gas.outside_gas(float(gas.density(2.0e7, 293.15)), 293.15) == ""
    assert gas.outside_gas(2.3, 70.0).startswith("two-phase")
    assert "lowest temperature" in gas.outside_gas(2.3, 50.0)
    assert "dew temperature 81.6" in gas.pt_outside_gas(1.0e5, 80.0)
    assert gas.pt_outside_gas(1.0e5, 82.0) == ""


def test_closed_chamber_expanded_into_two_phase_stops_with_one_line() -> None:
    """1 bar, 150 K air, supply path shut (C = 1e-15), chamber 1 expanded from its clearance
    at a prescribed speed: adiabatically it cools past the gas region. Before issue 9 the
    run went on to p = 3.4e-9 Pa, T = 54 K without a word."""
    config, _ = shop_air(
        [
            "pneumatics.gas='coolprop'",
            "pneumatics.ambient_pressure=1e5",
            "pneumatics.ambient_temperature=150",
            "pneumatics.supply_temperature=150",
            "pneumatics.wall_temperature=150",
            "pneumatics.wall_heat_coefficient=0",
            "pneumatics.supply_conductance=1e-15",
            "initial.phi_block=0.01",
        ]
    )
    with pytest.raises(RuntimeError) as info:
        simulate_pneumatic(config, prescribed_speed=30.0, t_end=0.1, output_dt=1e-3)
    text = str(info.value)
    assert "\n" not in text
    assert "chamber 1" in text and "single-phase gas region" in text
    for needle in ("t = ", "p = ", " Pa", "T = ", " K"):
        assert needle in text


@pytest.mark.parametrize(
    ("preset", "overrides", "key"),
    [
        ("shop-air", ["pneumatics.supply_temperature=100"], "pneumatics.supply_temperature"),
        (
            "shop-air",
            [
                "pneumatics.supply_pressure=2e6",
                "pneumatics.ambient_pressure=1.5e6",
                "pneumatics.ambient_temperature=105",
            ],
            "pneumatics.ambient_temperature",
        ),
        ("pneumobil", ["tank.initial_temperature=100"], "tank.initial_temperature"),
    ],
)
def test_config_starting_outside_the_gas_region_is_refused(
    preset: str, overrides: list[str], key: str
) -> None:
    with pytest.raises(ConfigError) as info:
        preset_config(preset, ["pneumatics.gas='coolprop'", *overrides])
    text = str(info.value)
    assert text.startswith(key) and "\n" not in text and "dew" in text
    preset_config(preset, ["pneumatics.gas='ideal'", *overrides])  # the ideal gas has no dome


# --------------------------------------------------------------------------- dense last revolution


def test_last_revolution_is_sampled_densely_from_the_solver() -> None:
    """The p–V loop of the last revolution: 721 instants from the solver's solution, where
    the 1 ms output grid of a 1 s run holds 59. The loop's area ∮(p - p_a) dV (trapezoid)
    matches the run's indicated-work counter over the revolution to 3e-5 (measured
    2.8e-5); the coarse loop misses by 2.4e-3."""
    config, pn = shop_air()
    res = simulate_pneumatic(config, t_end=1.0, output_dt=1e-3)
    dense = res.last_revolution
    assert dense is not None
    assert dense["t"][0] in res.t  # the restart state, then the revolution
    loop = {name: values[1:] for name, values in dense.items()}
    coarse = res.t >= loop["t"][0]
    assert loop["t"].size == 721 > 10 * np.count_nonzero(coarse)
    span = loop["phi_block"][-1] - loop["phi_block"][0]
    assert span == pytest.approx(2.0 * math.pi, abs=1e-6)
    assert loop["t"][-1] == res.t[-1]
    assert loop["p1"][-1] == pytest.approx(res["p1"][-1], rel=1e-5)  # same run, restarted
    t_a, t_b = loop["t"][0], loop["t"][-1]
    pa = pn.ambient_pressure
    work = sum(
        np.interp(t_b, res.t, res[f"work_indicated{i}"])
        - np.interp(t_a, res.t, res[f"work_indicated{i}"])
        for i in (1, 2)
    )
    area = sum(trapezoid(loop[f"p{i}"] - pa, loop[f"V{i}"]) for i in (1, 2))
    assert area == pytest.approx(work, rel=1e-4)
    assert forward_part(res).last_revolution is dense


def test_cli_refuses_a_supply_in_the_two_phase_region_with_exit_2(tmp_path, capsys) -> None:
    from helpers import run, write_config

    cfg = write_config(tmp_path, 'preset = "shop-air"\n[pneumatics]\ngas = "coolprop"\n')
    code, out, err = run(
        capsys,
        "simulate",
        str(cfg),
        "--out",
        str(tmp_path / "out"),
        "--set",
        "pneumatics.supply_temperature=100",
    )
    assert code == 2 and out == ""
    line = err.strip()
    assert "\n" not in line and "pneumatics.supply_temperature" in line and "dew" in line
    assert not (tmp_path / "out").exists()
