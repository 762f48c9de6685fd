"""Tank runs: closed-form checks of the tank balance, averaged vs full, ``rotcyl tank``.

Oracles: the ideal-gas closed forms of a tank drained at a constant mass flow
(isothermal: m = pV/RT; adiabatic: isentropic p ∝ ρ^γ), CoolProp's compressibility
and enthalpy flash called directly, a quadrature of the isothermal expansion work, and
the full coupled simulation for the cycle-averaged method.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from helpers import run, write_config
from rotcyl.air.gas import GAMMA_AIR, R_AIR, CoolPropAir, IdealGas
from rotcyl.air.shop_air import shop_air
from rotcyl.cli import main
from rotcyl.config.air import Tank
from rotcyl.config.parameters import preset_config
from rotcyl.coupled.cycle import steady_cycle
from rotcyl.coupled.engine import PneumaticEngine
from rotcyl.errors import SolverError
from rotcyl.output.writers import read_timeseries
from rotcyl.studies.map.operating import mean_hold_torque
from rotcyl.studies.tank.averaged import tank_averaged, temperature_range
from rotcyl.studies.tank.balance import (
    ConstantResponse,
    integrate_tank,
    isothermal_exergy,
    supply_state,
)
from rotcyl.studies.tank.response import (
    ResponseTable,
    lagrange_basis,
    lobatto_nodes,
    supply_pneumatics,
)
from rotcyl.studies.tank.run import tank_full

T_A = 293.15
P_A = 101325.0


def ideal_mass(p: float, volume: float, temperature: float = T_A) -> float:
    return p * volume / (R_AIR * temperature)


# --------------------------------------------------------------------------- closed forms


@pytest.mark.parametrize("p0", [1.2e6, 2.0e7])
def test_exergy_formula_matches_quadrature_of_isothermal_expansion(p0: float) -> None:
    """X = ∫ (p - p_a) dV over the isothermal expansion of the tank air to p_a."""
    v0 = 0.01
    pv = p0 * v0  # isothermal: p V = const
    work, _ = quad(lambda v: pv / v - P_A, v0, pv / P_A, epsabs=0.0, epsrel=1e-12, limit=200)
    assert isothermal_exergy(v0, p0, P_A) == pytest.approx(work, rel=1e-10)
    # the same as the flow exergy R T_a ln(p/p_a) of each kilogram drawn, p = m R T_a / V
    flow, _ = quad(
        lambda m: R_AIR * T_A * math.log(m * R_AIR * T_A / v0 / P_A),
        P_A * v0 / (R_AIR * T_A),
        pv / (R_AIR * T_A),
        epsrel=1e-12,
    )
    assert isothermal_exergy(v0, p0, P_A) == pytest.approx(flow, rel=1e-10)
    assert isothermal_exergy(v0, P_A, P_A) == 0.0


def _tank(**kw: float) -> Tank:
    base = {
        "volume": 0.01,
        "initial_pressure": 2.0e6,
        "regulator_pressure": 6.0e5,
        "minimum_pressure": 3.0e5,
        "heat_conductance": 0.0,
    }
    return Tank(**(base | kw))


def test_isothermal_tank_drains_at_constant_flow_as_closed_form() -> None:
    """G → ∞: T = T_a, so m = pV/(R T_a); at a constant ṁ the regulator drops out at
    t = (m0 - m(p_reg))/ṁ and the tank reaches p_min at (m0 - m(p_min))/ṁ.

    The wall holds the tank at the quasi-steady G (T_a - T) = ṁ R T, 8.4e-5 K below T_a
    (time constant m c_v / G = 2e-5 s): the masses follow T_a to 3e-7, hence 1e-6.
    """
    tank = _tank(heat_conductance=1.0e7)
    mdot, speed, torque = 0.01, 250.0, 2.0
    series, end = integrate_tank(IdealGas(), tank, T_A, ConstantResponse(speed, mdot), torque)
    m0, v = ideal_mass(2.0e6, 0.01), 0.01
    assert end["event"] == "depleted"
    assert end["initial_mass"] == pytest.approx(m0, rel=1e-12)
    assert end["regulator_time"] == pytest.approx((m0 - ideal_mass(6e5, v)) / mdot, rel=1e-6)
    assert end["run_time"] == pytest.approx((m0 - ideal_mass(3e5, v)) / mdot, rel=1e-6)
    assert series.p_tank[-1] == pytest.approx(3.0e5, rel=1e-9)
    np.testing.assert_allclose(series.T_tank[1:], T_A / (1.0 + mdot * R_AIR / 1.0e7), rtol=1e-9)
    # mass balance: tank mass drop = air used by the engine (the ∫ṁ dt counter)
    assert end["air_used"] == pytest.approx(m0 - series.m_tank[-1], rel=1e-9)
    np.testing.assert_allclose(m0 - series.m_tank, mdot * series.t, rtol=1e-7, atol=1e-12)
    assert end["shaft_work"] == pytest.approx(torque * speed * end["run_time"], rel=1e-8)
    # the supply: the regulator pressure, then the tank's own
    assert np.all(np.isclose(series.p_supply, np.minimum(series.p_tank, 6e5), rtol=1e-12))


def test_adiabatic_ideal_gas_tank_follows_the_isentrope() -> None:
    """G = 0, ideal gas: the air left in the tank expands isentropically, p ∝ ρ^γ and
    T ∝ p^((γ-1)/γ); the first law of the tank closes to the integration tolerance."""
    tank = _tank(heat_conductance=0.0)
    mdot = 0.02
    series, end = integrate_tank(IdealGas(), tank, T_A, ConstantResponse(200.0, mdot), 1.0)
    m0 = ideal_mass(2.0e6, 0.01)
    ratio = 3.0e5 / 2.0e6
    assert end["run_time"] == pytest.approx(
        m0 * (1.0 - ratio ** (1.0 / GAMMA_AIR)) / mdot, rel=1e-7
    )
    assert series.T_tank[-1] == pytest.approx(T_A * ratio ** (1.0 - 1.0 / GAMMA_AIR), rel=1e-7)
    rho = series.m_tank / 0.01
    np.testing.assert_allclose(series.p_tank, 2.0e6 * (rho / rho[0]) ** GAMMA_AIR, rtol=1e-7)
    np.testing.assert_allclose(series.T_supply, series.T_tank, rtol=1e-12)  # ideal: h = cp T
    assert abs(end["energy_residual"]) < 1e-7
    assert end["heat_in"] == 0.0


@dataclass(frozen=True)
class StallingEngine:
    """Constant speed and flow, stalling at a fixed supply pressure."""

    pressure: float

    def __call__(self, supply_pressure: float, supply_temperature: float) -> tuple[float, float]:
        return 100.0, 0.01

    def stall_pressure(self, supply_temperature: float) -> float:
        return self.pressure


def test_run_ends_stalled_at_the_stall_pressure() -> None:
    tank = _tank(heat_conductance=1.0e7, minimum_pressure=2.0e5)
    series, end = integrate_tank(IdealGas(), tank, T_A, StallingEngine(4.0e5), 2.0)
    assert end["event"] == "stalled"
    m0 = ideal_mass(2.0e6, 0.01)
    assert end["run_time"] == pytest.approx((m0 - ideal_mass(4e5, 0.01)) / 0.01, rel=1e-6)
    assert series.p_supply[-1] == pytest.approx(4.0e5, rel=1e-9)
    # an engine stalled at the initial supply state: the run ends at once
    _, end = integrate_tank(IdealGas(), tank, T_A, StallingEngine(6.0e5), 2.0)
    assert end["event"] == "stalled" and end["run_time"] == 0.0 and end["shaft_work"] == 0.0


def test_real_gas_tank_mass_at_20_mpa_differs_by_z() -> None:
    """m_ideal / m_real = Z(20 MPa, 20 °C) = p / (ρ R T), ρ from CoolProp directly.

    With the ideal gas's R (CODATA 2018); CoolProp's own Z uses Lemmon's R = 8.31451
    J/(mol K), 5.7e-6 smaller, and the published value is 1.026.
    """
    import CoolProp.CoolProp as cp

    tank = Tank(volume=0.01, initial_pressure=2.0e7, regulator_pressure=6e5, minimum_pressure=1.9e7)
    flow = ConstantResponse(250.0, 0.5)
    _, ideal = integrate_tank(IdealGas(), tank, T_A, flow, 2.0)
    _, real = integrate_tank(CoolPropAir(), tank, T_A, flow, 2.0)
    z = 2.0e7 / (cp.PropsSI("D", "P", 2.0e7, "T", T_A, "Air") * R_AIR * T_A)
    assert ideal["initial_mass"] / real["initial_mass"] == pytest.approx(z, rel=1e-9)
    assert z == pytest.approx(cp.PropsSI("Z", "P", 2.0e7, "T", T_A, "Air"), rel=1e-5)
    assert z == pytest.approx(1.026, abs=1e-3)


def test_regulator_cools_real_gas_isenthalpically() -> None:
    """T_s = T(p_reg, h_tank): Joule–Thomson cooling of ≈ 35 K from 20 to 0.6 MPa."""
    import CoolProp.CoolProp as cp

    gas = CoolPropAir()
    tank = Tank(volume=0.01, initial_pressure=2.0e7, regulator_pressure=6e5, minimum_pressure=8e5)
    m = float(gas.density(2.0e7, T_A)) * 0.01
    s = supply_state(gas, tank, m, T_A)
    h = cp.PropsSI("H", "P", 2.0e7, "T", T_A, "Air")
    assert s["p"] == pytest.approx(2.0e7, rel=1e-9)
    assert s["p_supply"] == 6.0e5
    assert s["T_supply"] == pytest.approx(cp.PropsSI("T", "P", 6.0e5, "H", h, "Air"), rel=1e-7)
    assert 25.0 < T_A - s["T_supply"] < 45.0


def test_lagrange_basis_is_exact_for_polynomials_and_at_nodes() -> None:
    nodes = lobatto_nodes(180.0, 260.0, 4)
    assert nodes[0] == 180.0 and nodes[-1] == 260.0
    cubic = np.polynomial.Polynomial([1.0, -2e-2, 3e-4, -1e-6])
    for x in (181.3, 200.0, 233.3, 259.9, 265.0):  # 265: slightly extrapolated
        assert lagrange_basis(x, nodes) @ cubic(nodes) == pytest.approx(cubic(x), rel=1e-12)
    np.testing.assert_array_equal(lagrange_basis(float(nodes[2]), nodes), [0, 0, 1, 0])
    np.testing.assert_array_equal(lagrange_basis(5.0, np.array([1.0])), [1.0])


def test_response_table_interpolates_speed_squared_and_air_in_mapped_pressure() -> None:
    """A table of ω*² and m_rev that are polynomials of degree < nodes in (ξ, T_s) is exact."""
    temps = lobatto_nodes(200.0, 290.0, 3)
    xi = lobatto_nodes(0.0, 1.0, 3)
    low = 2.0e5 + 100.0 * (temps - 200.0)  # stall edge rising with T_s [Pa]

    def speed2(x: float, t: float) -> float:
        return 1.0e4 + 5.0e4 * x - 2.0e4 * x * x + 30.0 * (t - 200.0) * x

    def air(x: float, t: float) -> float:
        return 3e-4 + 1e-4 * x - 1e-6 * (t - 200.0) + 1e-9 * (t - 200.0) ** 2 * x

    table = ResponseTable(
        temperatures=temps,
        xi=xi,
        pressure_high=6.0e5,
        pressure_low=low,
        stalled=(True, True, True),
        speed=np.sqrt([[speed2(x, t) for x in xi] for t in temps]),
        air_per_revolution=np.array([[air(x, t) for x in xi] for t in temps]),
        stall_speed=100.0,
        evaluations=0,
    )
    for p, t in ((3.1e5, 213.0), (5.5e5, 260.0), (2.6e5, 288.0)):
        lo = 2.0e5 + 100.0 * (t - 200.0)
        x = (p - lo) / (6.0e5 - lo)
        speed, mdot = table(p, t)
        assert speed == pytest.approx(math.sqrt(speed2(x, t)), rel=1e-12)
        assert mdot == pytest.approx(speed * air(x, t) / (2.0 * math.pi), rel=1e-12)
        assert table.stall_pressure(t) == pytest.approx(lo, rel=1e-12)


def test_temperature_range_widens_only_away_from_the_start() -> None:
    path = np.linspace(290.0, 250.0, 11)
    assert temperature_range(path, 290.0, 0.25) == (240.0, 290.0)
    assert temperature_range(path[::-1], 250.0, 0.25) == (250.0, 300.0)
    assert temperature_range(np.full(3, 280.0), 280.0, 0.25) == (280.0, 280.0)


def test_supply_state_outside_the_engine_model_is_one_line() -> None:
    _, pn = shop_air()
    assert supply_pneumatics(pn, 7e5, 250.0).supply_temperature == 250.0
    with pytest.raises(SolverError, match="T_s = 90 K") as info:
        supply_pneumatics(pn, 7e5, 90.0)
    assert "\n" not in str(info.value)


# --------------------------------------------------------------------------- full coupled run


def test_tank_run_to_depletion() -> None:
    config, pn = shop_air()
    tank = Tank(volume=2e-4, initial_pressure=1.2e6, regulator_pressure=6e5, minimum_pressure=6e5)
    out = tank_full(config.with_drive(pn, tank), t_end=5.0)
    res = out.result
    assert res is not None
    assert out.depleted and not out.stalled
    assert res["p_tank"][-1] == pytest.approx(6e5, rel=1e-6)
    m = res["m1"] + res["m2"] + res["m_tank"] + res["mass_exhaust"]
    assert np.max(np.abs(m - m[0])) < 1e-9 * m[0]  # tank + chambers + exhaust
    drawn = res["m_tank"][0] - res["m_tank"]
    np.testing.assert_allclose(drawn, res["mass_supply"], atol=1e-10 * res["m_tank"][0])
    assert out.initial_mass == pytest.approx(ideal_mass(1.2e6, 2e-4), rel=1e-12)
    assert out.air_used == pytest.approx(res["mass_supply"][-1], rel=1e-9)
    assert 0.0 < out.exergy_fraction < 1.0


# --------------------------------------------------------------------------- averaged vs full

#: A small isothermal tank that the regulator holds at 0.6 MPa to the end: 0.5 L at 2 MPa,
#: 8.3 g of air, 25 revolutions (0.57 s). Isothermal (G = 1e5 W/K) so that T_s = T_a and
#: ω* stay constant: the heavy flywheel (J = 0.055 kg m², ½ J ω*² = 2 kJ, a speed time
#: constant of seconds) could not follow a changing ω* within 25 revolutions.
SMALL_TANK = """preset = "shop-air"
[simulation]
t_end = 1.0
[tank]
volume = 5.0e-4
initial_pressure = 2.0e6
regulator_pressure = 6.0e5
minimum_pressure = 6.0e5
heat_conductance = 1.0e5
"""


def _cli(*argv: str) -> tuple[int, str]:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(list(argv))
    return code, buf.getvalue()


@pytest.fixture(scope="module")
def small_runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, object]:
    """`rotcyl tank` on the small tank, averaged, then full started at the pilot's ω*."""
    folder = tmp_path_factory.mktemp("tank")
    cfg = folder / "small.toml"
    cfg.write_text(SMALL_TANK, encoding="utf-8")
    code, line_avg = _cli("tank", str(cfg), "--out", str(folder / "avg"))
    assert code == 0
    avg = json.loads((folder / "avg" / "summary.json").read_text())
    omega = avg["details"]["pilot"]["speed"]
    code, line_full = _cli(
        "tank", str(cfg), "--method", "full", "--out", str(folder / "full"),
        "--set", f"initial.omega_block={omega!r}",
    )  # fmt: skip
    assert code == 0
    full = json.loads((folder / "full" / "summary.json").read_text())
    return {"folder": folder, "avg": avg, "full": full, "lines": (line_avg, line_full)}


@pytest.mark.slow
def test_cli_writes_the_tank_outputs(small_runs: dict) -> None:
    folder: Path = small_runs["folder"]
    for name, doc, line in zip(("avg", "full"), (small_runs["avg"], small_runs["full"]),
                               small_runs["lines"], strict=True):  # fmt: skip
        out = folder / name
        assert (out / "figures" / "tank_run.png").stat().st_size > 10_000
        series = read_timeseries(out / "tank.csv")
        assert list(series) == [
            "t", "p_tank", "T_tank", "m_tank", "p_supply", "T_supply", "speed", "power",
            "mass_flow",
        ]  # fmt: skip
        assert series["p_tank"][-1] == pytest.approx(6.0e5, rel=1e-6)
        assert doc["depleted"] and not doc["stalled"]
        assert doc["method"] == {"avg": "averaged", "full": "full"}[name]
        assert doc["air_used_NL"] == pytest.approx(doc["air_used_kg"] / 1.185e-3, rel=1e-12)
        assert doc["mean_power_W"] == pytest.approx(doc["shaft_work_J"] / doc["run_time_s"])
        assert doc["exergy_fraction"] == pytest.approx(doc["shaft_work_J"] / doc["exergy_J"])
        assert line.count("\n") == 1 and line.strip() == doc["message"]
        assert "depleted" in line and f"{doc['run_time_s']:.4g} s" in line
    assert not (folder / "avg" / "timeseries.csv").exists()
    assert "m_tank" in read_timeseries(folder / "full" / "timeseries.csv")


def test_averaged_agrees_with_full(small_runs: dict) -> None:
    """Tolerances from the discreteness of the full run, not from its result.

    Each chamber takes its air in one admission pulse a revolution, half a revolution
    apart: the full run's tank mass falls in steps of m_rev/2, which fixes depletion only
    to ±T_rev/4 against the averaged line. The chambers start at ambient pressure, so
    the first admissions also charge the dead volumes (2 V_dead ρ_s = 0.04 g ≈ 0.13
    m_rev, earlier by 0.13 T_rev). Together < T_rev/2 in run time, and as much of the
    load's work, T_load ω* T_rev/2 = π T_load. Both runs end at p = p_reg and
    T = T_a to within ṁ_peak R T_a / G < 0.1 K: the air used agrees to 0.1 K / T_a of the
    air left (3.6 g), 1.5e-4 of the air used.
    """
    avg, full = small_runs["avg"], small_runs["full"]
    omega = avg["details"]["pilot"]["speed"]
    t_rev = 2.0 * math.pi / omega
    torque = avg["details"]["load_torque"]
    assert torque == pytest.approx(2.0, rel=1e-12)  # the 2 N m load on output 2, i = 1
    assert abs(avg["run_time_s"] - full["run_time_s"]) < 0.5 * t_rev
    assert abs(avg["shaft_work_J"] - full["shaft_work_J"]) < math.pi * torque
    assert avg["air_used_kg"] == pytest.approx(full["air_used_kg"], rel=1.5e-4)
    assert avg["run_time_s"] > 20.0 * t_rev  # the check spans 20+ revolutions
    assert avg["exergy_J"] == full["exergy_J"]


def test_averaged_run_time_is_air_over_flow(small_runs: dict) -> None:
    """Isothermal and regulated throughout: t = (m0 - m(p_reg, T_a)) / ṁ, ṁ = m_rev ω*/2π."""
    avg = small_runs["avg"]
    pilot = avg["details"]["pilot"]
    mdot = pilot["speed"] * pilot["air_per_revolution"] / (2.0 * math.pi)
    # the wall holds the tank at G (T_a - T) = ṁ R T, 0.012 K below T_a
    air = ideal_mass(2.0e6, 5e-4) - ideal_mass(6.0e5, 5e-4, T_A / (1.0 + mdot * R_AIR / 1.0e5))
    assert avg["air_used_kg"] == pytest.approx(air, rel=1e-6)
    assert avg["run_time_s"] == pytest.approx(air / mdot, rel=1e-6)
    assert avg["details"]["table"]["temperatures"] == [T_A]  # a single node: T_s = T_a


def test_averaged_run_below_the_regulator_ends_at_the_stall(small_runs: dict) -> None:
    """The small tank with p_min = 0.15 MPa, below the stall under the 2 N m load.

    Down to the regulator pressure it is the run above; then p_s = p_tank falls and the
    run ends stalled where the drive just keeps the stall speed: the mean holding torque
    at ω_stall changes sign there (checked at ±1 %, directly with the steady cycle).
    """
    config = preset_config("shop-air")
    tank = Tank(
        volume=5e-4,
        initial_pressure=2.0e6,
        regulator_pressure=6.0e5,
        minimum_pressure=1.5e5,
        heat_conductance=1.0e5,
    )
    out = tank_averaged(config.with_drive(config.pneumatics, tank), pressure_nodes=2, workers=1)
    assert out.stalled and not out.depleted
    assert out.details["regulator_time"] == pytest.approx(small_runs["avg"]["run_time_s"], rel=1e-6)
    s = out.series
    p_end, t_end, omega = s.p_supply[-1], s.T_supply[-1], out.details["stall_speed"]
    assert 1.5e5 < p_end < 6.0e5 and s.speed[-1] == pytest.approx(omega, rel=1e-6)
    assert out.air_used == pytest.approx(out.initial_mass - s.m_tank[-1], rel=1e-9)
    for p, sign in ((0.99 * p_end, 1.0), (1.01 * p_end, -1.0)):
        drive = config.with_drive(supply_pneumatics(config.pneumatics, p, t_end))
        eng = PneumaticEngine(drive)
        cycle = steady_cycle(drive, omega, engine=eng, samples_per_cycle=24)
        assert sign * mean_hold_torque(eng, cycle) > 0.0


# --------------------------------------------------------------------------- CLI errors


def test_cli_without_tank_is_exit_2_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cfg = write_config(tmp_path, 'preset = "shop-air"\n')
    code, out, err = run(capsys, "tank", str(cfg), "--out", str(tmp_path / "t"))
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "[tank]" in err
    assert not (tmp_path / "t").exists()


def test_cli_full_run_too_short_names_t_end(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cfg = write_config(tmp_path, SMALL_TANK.replace("t_end = 1.0", "t_end = 0.02"))
    code, _, err = run(
        capsys, "tank", str(cfg), "--method", "full", "--out", str(tmp_path / "t"),
        "--set", "initial.omega_block=270.0",
    )  # fmt: skip
    assert code == 2 and err.count("\n") == 1
    assert "simulation.t_end = 0.02" in err and "too short" in err
    assert not (tmp_path / "t").exists()


def test_cli_engine_stalled_at_the_regulator_pressure(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """At 0.2 MPa the shop-air engine cannot carry its 2 N m (its stall is near 0.22 MPa)."""
    text = SMALL_TANK.replace("regulator_pressure = 6.0e5", "regulator_pressure = 2.0e5")
    cfg = write_config(
        tmp_path, text.replace("minimum_pressure = 6.0e5", "minimum_pressure = 2.0e5")
    )
    code, out, _ = run(capsys, "tank", str(cfg), "--out", str(tmp_path / "t"))
    assert code == 0 and "stalled" in out
    doc = json.loads((tmp_path / "t" / "summary.json").read_text())
    assert doc["stalled"] and not doc["depleted"]
    assert doc["run_time_s"] == 0.0 and doc["shaft_work_J"] == 0.0
