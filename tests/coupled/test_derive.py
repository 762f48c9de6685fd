"""The sympy derivation of the drive against the numeric chamber code, and ``derive``."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from helpers import run
from rotcyl.air.chamber import ChamberGeometry, chamber_rates, pneumatic_torque
from rotcyl.air.gas import IdealGas
from rotcyl.coupled.derive import derive_pneumatic, pneumatic_text


@pytest.fixture(scope="module")
def derivation():
    return derive_pneumatic()


@pytest.mark.slow
def test_volumes_and_torque_match_the_numeric_code(derivation) -> None:
    d, s = derivation, derivation.symbols
    geo = ChamberGeometry(bore=0.04, crank_radius=0.02, dead_volume=4e-6)
    values = {s["r"]: geo.crank_radius, s["A"]: geo.piston_area, s["V_d"]: geo.dead_volume}
    rng = np.random.default_rng(5)
    for phi in rng.uniform(-7.0, 7.0, 12):
        volume, dvolume = geo.volumes(float(phi))
        at = {**values, d.phi: phi}
        for i in (0, 1):
            assert float(d.volumes[i].subs(at)) == pytest.approx(volume[i], rel=1e-14)
            assert float(d.volume_derivatives[i].subs(at)) == pytest.approx(
                dvolume[i], rel=1e-12, abs=1e-18
            )
        p = rng.uniform(1e5, 1e6, 2)
        torque = d.torque.subs({**at, s["p1"]: p[0], s["p2"]: p[1], s["p_a"]: 101325.0})
        expected = pneumatic_torque(p[:, None], dvolume[:, None], 101325.0)[0]
        assert float(torque) == pytest.approx(expected, rel=1e-12, abs=1e-12)


@pytest.mark.slow
def test_temperature_rate_matches_the_numeric_chamber(derivation) -> None:
    """The sympy-solved first law against chamber_rates for the ideal gas."""
    d, s = derivation, derivation.symbols
    gas = IdealGas()
    geo = ChamberGeometry(bore=0.032, crank_radius=0.01875, dead_volume=3e-6)
    rng = np.random.default_rng(11)
    for _ in range(8):
        phi, omega = rng.uniform(0.0, 6.28), rng.uniform(-80.0, 80.0)
        temp, rho = rng.uniform(220.0, 400.0), rng.uniform(1.0, 8.0)
        volume, dvolume = geo.volumes(float(phi))
        mass = rho * volume[:1]
        state = gas.state(mass / volume[:1], np.array([temp]))
        mdot_s, mdot_e, heat = rng.uniform(-1e-3, 1e-3, 3)
        h_s = float(gas.enthalpy(6e5, 293.15))
        h_a = float(gas.enthalpy(101325.0, 293.15))
        rates = chamber_rates(
            mass,
            volume[:1],
            dvolume[:1] * omega,
            state,
            np.array([mdot_s]),
            h_s,
            np.array([mdot_e]),
            h_a,
            np.array([heat]),
        )
        h_in = h_s if mdot_s > 0 else float(state.h[0])
        h_out = float(state.h[0]) if mdot_e > 0 else h_a
        at = {
            d.phi: phi,
            s["omega"]: omega,
            s["r"]: geo.crank_radius,
            s["A"]: geo.piston_area,
            s["V_d"]: geo.dead_volume,
            s["m"]: float(mass[0]),
            s["T"]: temp,
            s["R"]: gas.gas_constant,
            s["c_v"]: gas.cv,
            s["mdot_s"]: mdot_s,
            s["mdot_e"]: mdot_e,
            s["h_s"]: h_in,
            s["h_e"]: h_out,
            s["Qdot"]: heat,
        }
        assert float(d.temperature_rate.subs(at)) == pytest.approx(float(rates.dT[0]), rel=1e-10)
        assert float(sp.sympify(d.mass_rate).subs(at)) == pytest.approx(float(rates.dm[0]))


@pytest.mark.slow
def test_cli_prints_the_pneumatic_equations(capsys, derivation) -> None:
    code, out, _ = run(capsys, "derive", "--model", "pneumatic")
    assert code == 0
    assert "Q_pneu = 2*A*r*(p1 - p2)*sin(phi)" in out
    assert "V1 = " in out and "dT/dt = " in out and "ISO 6358" in out
    latex = pneumatic_text(derivation, latex=True)
    assert "\\sin{\\left(\\phi \\right)}" in latex["Q_pneu"]
