"""Exhaust and supply lines: steady line pressure against closed forms, regulator droop."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import rotcyl
from rotcyl.air import flow
from rotcyl.air.chamber import ChamberGeometry
from rotcyl.air.gas import IdealGas
from rotcyl.air.lines import regulator_flow
from rotcyl.air.path import AirPath
from rotcyl.config.air_path import Lines
from rotcyl.coupled.cycle import steady_cycle

RHO0, T0 = 1.185, 293.15  # ISO 8778 reference


def steady_line_pressure(mdot: float, t: float, p_a: float, c: float, b: float) -> float:
    """Pressure of a volume that passes mdot to p_a through an ISO 6358 (C, b) element.

    Choked: p = K. On the subsonic ellipse, K² (1-b)² = p² (1-b)² - (p_a - b p)²:
    (1 - 2b) p² + 2 b p_a p - (p_a² + K² (1-b)²) = 0, K = mdot / (C ρ0 sqrt(T0/T)).
    """
    k = mdot / (c * RHO0 * math.sqrt(T0 / t))
    if p_a / k <= b:
        return k
    return (
        -b * p_a + math.sqrt(b * b * p_a * p_a + (1 - 2 * b) * (p_a**2 + k * k * (1 - b) ** 2))
    ) / (1 - 2 * b)


@pytest.mark.parametrize(
    ("p_ch", "c_muffler", "b_muffler"),
    [(1.0e6, 5.0e-9, 0.3), (1.0e6, 8.0e-9, 0.3), (1.0e6, 6.0e-9, 0.1), (4.0e6, 5.0e-9, 0.3)],
)
def test_exhaust_line_at_constant_flow_settles_at_the_closed_form(
    p_ch: float, c_muffler: float, b_muffler: float
) -> None:
    """A chamber held at p_ch blows through its (choked) exhaust port into the line.

    The last case chokes the muffler too (p_a / p_e < b), the others run it subsonic.
    """
    cfg = rotcyl.preset("shop-air")
    pn, gas = cfg.pneumatics, IdealGas()
    geo = ChamberGeometry(cfg.geometry.bore, cfg.geometry.crank_radius, pn.dead_volume)
    lines = Lines(
        exhaust_volume=2.0e-4, muffler_conductance=c_muffler, muffler_critical_ratio=b_muffler
    )
    path = AirPath(pn, None, lines, None, geo, gas)
    t_ch = 320.0
    volume = np.array([1e-4, 1e-4])
    mass = p_ch * volume / (gas.gas_constant * t_ch)
    temp = np.array([t_ch, t_ch])
    state = gas.state(mass / volume, temp)
    c_port = 1.0e-9
    conductance = np.array([0.0, 0.0, c_port, 0.0])
    b = np.array([0.3] * 4)
    coeffs = flow.laminar_coefficients(b)
    k = path.exhaust_index
    supply = (pn.supply_pressure, pn.supply_temperature, gas.cp * pn.supply_temperature)

    def rhs(t: float, x: np.ndarray) -> np.ndarray:
        z = path.initial(pn.supply_pressure, pn.supply_temperature)
        z[k : k + 2] = x
        res = path.rates(
            z, mass, volume, state, temp, supply, conductance, b, coeffs, 0.0, 1e-15, True
        )
        return res.extra[k : k + 2]

    x0 = path.initial(pn.supply_pressure, pn.supply_temperature)[k : k + 2]
    sol = solve_ivp(rhs, (0.0, 60.0), x0, method="LSODA", rtol=1e-11, atol=[1e-14, 1e-9])
    m_e, t_e = sol.y[:, -1]
    p_e = m_e * gas.gas_constant * t_e / lines.exhaust_volume
    mdot = c_port * RHO0 * p_ch * math.sqrt(T0 / t_ch)  # the port is choked: p_e / p_ch < 0.3
    assert p_e / p_ch < 0.3
    assert t_e == pytest.approx(t_ch, rel=1e-8)  # adiabatic line: h_in = h_out at steady state
    assert p_e == pytest.approx(
        steady_line_pressure(mdot, t_ch, pn.ambient_pressure, c_muffler, b_muffler), rel=1e-7
    )
    assert p_e > 1.2 * pn.ambient_pressure  # a real back-pressure


def test_mean_back_pressure_rises_with_speed() -> None:
    # a muffler of twice the exhaust port's conductance; a small line settles in few cycles
    cfg = rotcyl.preset(
        "shop-air", ["lines.exhaust_volume=5e-5", "lines.muffler_conductance=1.2e-7"]
    )
    means = []
    for omega in (60.0, 180.0):
        sc = steady_cycle(cfg, omega, tol=1e-3, samples_per_cycle=90)
        assert sc.converged
        p_e = sc.result["p_exhaust"]
        means.append(float(np.mean(p_e[:-1])))  # uniform samples over one revolution
    assert means[0] > cfg.pneumatics.ambient_pressure
    assert means[1] > means[0] * 1.05


def test_regulator_droop_solves_its_characteristic() -> None:
    b = 0.3
    coeffs = flow.laminar_coefficients(b)
    c, t = 4.0e-8, 293.15
    for droop, p_line in ((0.0, 4.0e5), (2.0e7, 4.0e5), (5.0e8, 5.5e5), (1.0e9, 1.0e5)):
        mdot, p_r = regulator_flow(6.0e5, t, p_line, droop, c, b, coeffs)
        assert p_r == pytest.approx(6.0e5 - droop * mdot, rel=1e-15)
        iso = float(flow.mass_flow(p_r, t, p_line, t, c, b))
        assert mdot == pytest.approx(iso, rel=1e-10)  # the flow the outlet pressure drives
        if droop > 0.0:
            assert mdot < float(flow.mass_flow(6.0e5, t, p_line, t, c, b))
    assert regulator_flow(6.0e5, t, 6.2e5, 1e7, c, b, coeffs) == (0.0, 6.0e5)  # non-relieving
