"""Wall heat by Annand's correlation and the lumped wall, against independent solutions."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

import rotcyl
from rotcyl.coupled.engine import PneumaticEngine

R = 8.314462618 / 0.02896546  # [J/(kg K)]
CV = R / 0.4


def mu_air(t: float) -> float:
    """Sutherland's law for air viscosity [Pa s] (White, Viscous Fluid Flow, table 1-2)."""
    return 1.716e-5 * (t / 273.15) ** 1.5 * (273.15 + 110.4) / (t + 110.4)


def k_air(t: float) -> float:
    """Sutherland's law for air conductivity [W/(m K)] (White, table 1-3)."""
    return 0.0241 * (t / 273.15) ** 1.5 * (273.15 + 194.0) / (t + 194.0)


def chamber1(cfg: rotcyl.EngineConfig, phi: float) -> tuple[float, float, float]:
    """V1 [m^3], dV1/dφ [m^3/rad] and the wall area [m^2] at block angle φ."""
    g, pn = cfg.geometry, cfg.pneumatics
    area = math.pi * g.bore**2 / 4.0
    v = pn.dead_volume + 2.0 * g.crank_radius * area * (1.0 - math.cos(phi))
    dv = 2.0 * g.crank_radius * area * math.sin(phi)
    return v, dv, 2.0 * area + math.pi * g.bore * v / area


@pytest.mark.parametrize("omega", [50.0, 200.0])
def test_closed_chamber_with_annand_against_an_independent_ode(omega: float) -> None:
    """Chamber 1 between admission cut-off and exhaust (φ in 2.15 .. 2.9 rad: both ports shut).

    m c_v dT/dt = h A_wall (T_w - T) - p dV/dt with h = a k/D (ρ Ū D/μ)^b, Ū = 4 r ω/π.
    """
    a, b, t_wall = 0.49, 0.7, 360.0
    cfg = rotcyl.preset(
        "shop-air",
        [
            "heat.model='annand'",
            f"heat.annand_a={a}",
            f"heat.annand_b={b}",
            f"pneumatics.wall_temperature={t_wall}",
        ],
    )
    g = cfg.geometry
    phi0, phi1 = 2.15, 2.9
    p0, t0 = 4.0e5, 250.0
    v0, _, _ = chamber1(cfg, phi0)
    m = p0 * v0 / (R * t0)
    v2 = cfg.pneumatics.dead_volume + 2.0 * g.crank_radius * math.pi * g.bore**2 / 4 * (
        1 + math.cos(phi0)
    )
    start = (np.array([m, 1.0e5 * v2 / (R * 293.15)]), np.array([t0, 293.15]))
    eng = PneumaticEngine(cfg, start_chambers=start)
    y0 = eng.initial_state(phi0, omega)
    t_end = (phi1 - phi0) / omega
    t_eval = np.linspace(0.0, t_end, 9)
    seg, _, _ = eng.integrate(y0, (0.0, t_end), t_eval, "prescribed", rtol=1e-11, atol=1e-13)
    p_engine = np.array([eng.evaluate(seg.y[:, k], "prescribed")[1]["p"][0] for k in range(9)])

    u_p = 4.0 * g.crank_radius * omega / math.pi

    def rhs(t: float, x: np.ndarray) -> np.ndarray:
        temp = x[0]
        v, dv, area = chamber1(cfg, phi0 + omega * t)
        re = (m / v) * u_p * g.bore / mu_air(temp)
        h = a * k_air(temp) / g.bore * re**b
        p = m * R * temp / v
        return np.array([(h * area * (t_wall - temp) - p * dv * omega) / (m * CV)])

    sol = solve_ivp(rhs, (0.0, t_end), [t0], t_eval=t_eval, method="DOP853", rtol=1e-12, atol=1e-12)
    v_t = np.array([chamber1(cfg, phi0 + omega * t)[0] for t in sol.t])
    p_ode = m * R * sol.y[0] / v_t
    # both solved to ~1e-10; the heat moves p by more than 1e-3, so the check has teeth
    adiabatic = p0 * (v0 / v_t[-1]) ** 1.4
    assert abs(p_ode[-1] - adiabatic) / adiabatic > 1e-3
    assert np.max(np.abs(p_engine - p_ode) / p_ode) < 1e-8


def held_closed_chamber(extra: list[str]) -> tuple[PneumaticEngine, np.ndarray, float, float]:
    """An engine held at φ = 2.5 rad (chamber 1 shut) with chamber 1's air at 400 K."""
    cfg = rotcyl.preset(
        "shop-air", ["pneumatics.wall_heat_coefficient=200", "heat.wall='lumped'", *extra]
    )
    v1, _, area = chamber1(cfg, 2.5)
    m1 = 3.0e5 * v1 / (R * 400.0)
    eng = PneumaticEngine(cfg, start_chambers=(np.array([m1, 1e-5]), np.array([400.0, 293.15])))
    return eng, eng.initial_state(2.5, 0.0), m1, area


def wall_index(eng: PneumaticEngine) -> int:
    return eng.drive.extra_offset(eng.layout) + eng.drive.path.wall_index


def test_insulated_wall_settles_at_the_energy_weighted_mean() -> None:
    c_w = 0.5  # [J/K] a thin liner, so that it settles within a second
    eng, y0, m1, _ = held_closed_chamber(
        [f"heat.wall_heat_capacity={c_w}", "heat.wall_initial_temperature=300"]
    )
    seg, _, _ = eng.integrate(y0, (0.0, 2.0), np.array([0.0, 2.0]), "held", rtol=1e-11, atol=1e-13)
    t_gas, t_wall = seg.y[4, -1], seg.y[wall_index(eng), -1]
    expected = (m1 * CV * 400.0 + c_w * 300.0) / (m1 * CV + c_w)  # energy conservation, G = 0
    assert t_gas == pytest.approx(expected, rel=1e-8)
    assert t_wall == pytest.approx(expected, rel=1e-8)


def test_wall_to_ambient_follows_the_two_node_closed_form() -> None:
    """Gas (m c_v) -- hA -- wall (C_w) -- G -- ambient: x' = M x, x = (T - T_a, T_w - T_a)."""
    c_w, g_w, h = 0.5, 0.05, 200.0
    eng, y0, m1, area = held_closed_chamber(
        [
            f"heat.wall_heat_capacity={c_w}",
            f"heat.wall_conductance={g_w}",
            "heat.wall_initial_temperature=350",
        ]
    )
    t_a = eng.pn.ambient_temperature
    ha = h * area
    mat = np.array([[-ha / (m1 * CV), ha / (m1 * CV)], [ha / c_w, -(ha + g_w) / c_w]])
    x0 = np.array([400.0 - t_a, 350.0 - t_a])
    times = np.array([0.0, 0.5, 2.0, 10.0, 60.0, 400.0])
    seg, _, _ = eng.integrate(y0, (0.0, 400.0), times, "held", rtol=1e-11, atol=1e-13)
    k = wall_index(eng)
    for j, t in enumerate(times):
        exact = t_a + expm(mat * t) @ x0
        assert seg.y[4, j] == pytest.approx(exact[0], abs=1e-6)
        assert seg.y[k, j] == pytest.approx(exact[1], abs=1e-6)
    # the closed-form steady state, both at the ambient temperature (slowest mode ~12 s)
    assert seg.y[k, -1] == pytest.approx(t_a, abs=1e-3)
