"""Gap leakage: laminar and choked limits against closed forms, continuity, and a leaking chamber."""

from __future__ import annotations

import math

import numpy as np
import pytest

import rotcyl
from rotcyl.air.gap import GapSet, viscosity
from rotcyl.coupled.engine import PneumaticEngine

R = 8.314462618 / 0.02896546  # [J/(kg K)] dry air, as CoolProp
GAMMA = 1.4


def sutherland(t: float) -> float:
    """Air viscosity [Pa s], Sutherland's law typed from White, Viscous Fluid Flow, table 1-2."""
    return 1.716e-5 * (t / 273.15) ** 1.5 * (273.15 + 110.4) / (t + 110.4)


def nozzle_choked(area: float, p: float, t: float) -> float:
    """Choked isentropic nozzle mass flow [kg/s] (textbook form, not ISO 6358's)."""
    return (
        area
        * p
        * math.sqrt(GAMMA / (R * t))
        * (2.0 / (GAMMA + 1.0)) ** ((GAMMA + 1.0) / (2.0 * (GAMMA - 1.0)))
    )


def test_viscosity_against_coolprop() -> None:
    cp = pytest.importorskip("CoolProp.CoolProp")
    for t in (250.0, 293.15, 400.0):
        mu = cp.PropsSI("V", "T", t, "P", 1.0e5, "Air")
        # Sutherland's law is good to about 1 % for air in this range (White, table 1-2)
        assert float(viscosity(t)) == pytest.approx(mu, rel=1.5e-2)


def test_laminar_limit_is_compressible_poiseuille() -> None:
    h, w, length = 2.0e-6, 0.05, 0.02  # a long, narrow gap
    gaps = GapSet([h], [w], [length], 0.8, 0.528)
    t = 300.0
    for p_u, p_d in ((6.0e5, 1.0e5), (3.0e5, 2.9e5), (1.2e5, 1.0e5)):
        exact = w * h**3 * (p_u**2 - p_d**2) / (24.0 * sutherland(t) * R * t * length)
        got = float(gaps.mass_flow([p_u], [t], [p_d], [t])[0])
        # the entrance in series takes a share of the pressure drop of the order of
        # ṁ_lam/ṁ_ent (two resistances in series: ṁ ≈ ṁ_lam (1 - ṁ_lam/ṁ_ent))
        ratio = float(
            gaps.laminar([p_u], [t], [p_d], [t])[0] / gaps.entrance([p_u], [t], [p_d], [t])[0]
        )
        assert ratio < 1e-2
        assert got == pytest.approx(exact, rel=ratio + 1e-12)


def test_choked_limit_is_iso6358_of_the_nozzle() -> None:
    h, w, length, cd = 1.0e-3, 0.01, 1.0e-6, 0.8  # a short, open gap: an orifice
    gaps = GapSet([h], [w], [length], cd, 0.528)
    for p_u, t in ((6.0e5, 293.15), (2.0e6, 400.0)):
        p_d = 0.2 * p_u  # below the critical ratio: choked
        exact = nozzle_choked(cd * w * h, p_u, t)
        got = float(gaps.mass_flow([p_u], [t], [p_d], [t])[0])
        ent = float(gaps.entrance([p_u], [t], [p_d], [t])[0])
        lam = float(gaps.laminar([p_u], [t], [p_d], [t])[0])
        assert ent == pytest.approx(exact, rel=1e-12)  # the conductance is the nozzle's
        assert got == pytest.approx(exact, rel=ent / lam)  # the gap in series: first order


def test_continuity_from_laminar_to_choked() -> None:
    """Over gap length and downstream pressure the flow has no jump and keeps its sign."""
    t = 293.15
    lengths = np.geomspace(1e-7, 0.1, 4001)
    gaps = GapSet(np.full(lengths.size, 1e-5), np.full(lengths.size, 0.1), lengths, 0.8, 0.528)
    p_u = np.full(lengths.size, 6.0e5)
    mdot = gaps.mass_flow(p_u, t, np.full(lengths.size, 1.0e5), t)
    # a longer gap passes less; while the gap's own drop leaves its mouth below b p_u
    # the entrance stays choked and passes its choked flow whatever the length
    lam_full, ent_full = gaps.laminar(p_u, t, 1.0e5, t), gaps.entrance(p_u, t, 1.0e5, t)
    k = lam_full / (6.0e5**2 - 1.0e5**2)
    choked = np.sqrt(1.0e5**2 + ent_full / k) <= 0.528 * 6.0e5
    assert 0 < choked.sum() < lengths.size
    np.testing.assert_allclose(mdot[choked], ent_full[choked], rtol=1e-14)
    assert np.all(np.diff(mdot) <= 8.0 * np.spacing(mdot[:-1]))
    assert np.all(np.diff(mdot[~choked]) < 0.0)
    # smooth in ln L: neighbouring samples (Δ ln L = 3.7e-3) differ by at most that fraction
    assert np.max(np.abs(np.diff(np.log(mdot)))) < 4e-3
    lam, ent = gaps.laminar(p_u, t, 1.0e5, t), gaps.entrance(p_u, t, 1.0e5, t)
    # in series the flow is below each part's alone, and above half the smaller (two
    # equal linear resistances in series pass half; the compressible parts, more)
    assert np.all(mdot <= np.minimum(lam, ent) * (1.0 + 1e-14))
    assert np.all(mdot > 0.5 * np.minimum(lam, ent))
    # in the downstream pressure, through the choking ratio and the laminar region to 0
    g1 = GapSet([1e-5], [0.1], [1e-4], 0.8, 0.528)

    def largest_jump(n: int) -> float:
        p_d = np.linspace(0.05e5, 6.0e5, n)
        m = g1.mass_flow(np.full(n, 6.0e5), t, p_d, t)
        assert np.all(np.diff(m) <= 8.0 * np.spacing(m[:-1])) and m[-1] == 0.0  # choked: flat
        return float(np.max(np.abs(np.diff(m))))

    # continuous (and Lipschitz: the ISO region is C¹, p_u² - p_d² smooth): halving the
    # step halves the largest jump
    assert largest_jump(4001) / largest_jump(2001) < 0.55
    # reverse flow is the mirror image
    back = float(g1.mass_flow([2.0e5], [t], [6.0e5], [t])[0])
    assert back == pytest.approx(-float(g1.mass_flow([6.0e5], [t], [2.0e5], [t])[0]), rel=1e-14)


def test_leaking_closed_chamber_empties_as_the_isothermal_closed_form() -> None:
    """Chamber 1, valves shut (φ = 2.5 rad), leaks past its piston; isothermal walls.

    With ṁ = k (p² - p_a²), k = w h³/(24 μ R T L), and p V = m R T at constant T:
    dp/dt = -a (p² - p_a²), a = w h³/(24 μ L V), so
    (p - p_a)/(p + p_a) = (p0 - p_a)/(p0 + p_a) exp(-2 a p_a t).
    """
    h, w, length = 1.0e-5, 1.0, 0.05
    t_wall = 293.15
    cfg = rotcyl.preset(
        "shop-air",
        [
            f"leakage.piston_gap_height={h}",
            f"leakage.piston_gap_width={w}",
            f"leakage.piston_gap_length={length}",
            "pneumatics.wall_heat_coefficient=1e5",  # τ_th ~ 3e-4 s: isothermal to ~1e-5
            f"pneumatics.wall_temperature={t_wall}",
        ],
    )
    phi0, p0 = 2.5, 6.0e5
    geo = cfg.geometry
    area = math.pi * geo.bore**2 / 4.0
    v1 = cfg.pneumatics.dead_volume + 2.0 * geo.crank_radius * area * (1.0 - math.cos(phi0))
    v2 = cfg.pneumatics.dead_volume + 2.0 * geo.crank_radius * area * (1.0 + math.cos(phi0))
    p_a = cfg.pneumatics.ambient_pressure
    masses = np.array([p0 * v1, p_a * v2]) / (R * t_wall)
    eng = PneumaticEngine(cfg, start_chambers=(masses, np.array([t_wall, t_wall])))
    y0 = eng.initial_state(phi0, 0.0)
    t_eval = np.linspace(0.0, 10.0, 11)
    seg, _, _ = eng.integrate(y0, (0.0, 10.0), t_eval, "held", rtol=1e-10, atol=1e-12)
    p1 = np.array([eng.evaluate(seg.y[:, k], "held")[1]["p"][0] for k in range(seg.t.size)])
    a = w * h**3 / (24.0 * sutherland(t_wall) * length * v1)
    c0 = (p0 - p_a) / (p0 + p_a)
    ratio = c0 * np.exp(-2.0 * a * p_a * seg.t)
    exact = p_a * (1.0 + ratio) / (1.0 - ratio)
    assert p1[-1] < 0.5 * p0  # it did empty a good part
    # error budget: the gap's entrance in series takes a share of the flow that the
    # closed form (the gap alone) leaves out, largest at p0; the wall's finite h ~ 1e-5,
    # the solver 1e-9
    gap = GapSet([h], [w], [length], 0.8, 0.528)
    share = 1.0 - float(
        gap.mass_flow([p0], [t_wall], [p_a], [t_wall])[0] / gap.laminar([p0], [t_wall], [p_a], [t_wall])[0]
    )
    assert 0.0 < share < 1e-3
    assert np.max(np.abs(p1 - exact) / (exact - p_a)) < share + 1e-4


def test_piston_gap_carries_the_couette_drag_of_the_moving_skirt() -> None:
    """At equal pressures only the drag flows: ṁ = ρ w h U / 2, U = (dV/dt)/A, out while V grows."""
    from rotcyl.air import flow
    from rotcyl.air.chamber import ChamberGeometry
    from rotcyl.air.gas import IdealGas
    from rotcyl.air.path import AirPath

    cfg = rotcyl.preset(
        "shop-air",
        [
            "leakage.piston_gap_height=2e-5",
            "leakage.piston_gap_width=0.1",
            "leakage.piston_gap_length=0.005",
        ],
    )
    pn, gas = cfg.pneumatics, IdealGas()
    geo = ChamberGeometry(cfg.geometry.bore, cfg.geometry.crank_radius, pn.dead_volume)
    path = AirPath(pn, cfg.leakage, None, None, geo, gas)
    p, t = pn.ambient_pressure, pn.ambient_temperature  # as the piston backs
    volume = np.array([3e-5, 3e-5])
    mass = p * volume / (R * t)
    temp = np.array([t, t])
    b = np.full(4, 0.3)
    supply = (pn.supply_pressure, pn.supply_temperature, gas.cp * pn.supply_temperature)
    rate = np.array([2.0e-3, -2.0e-3])  # [m^3/s]: chamber 1 grows, chamber 2 shrinks
    res = path.rates(
        path.initial(pn.supply_pressure, pn.supply_temperature),
        mass,
        volume,
        gas.state(mass / volume, temp),
        temp,
        supply,
        np.zeros(4),
        b,
        flow.laminar_coefficients(b),
        0.0,
        1e-15,
        True,
        volume_rate=rate,
    )
    speed = rate / (math.pi * cfg.geometry.bore**2 / 4.0)
    exact = p / (R * t) * 0.1 * 2e-5 * speed / 2.0
    assert res.diag["mdot_leak_piston1"] == pytest.approx(exact[0], rel=1e-12)
    assert res.diag["mdot_leak_piston2"] == pytest.approx(exact[1], rel=1e-12)
    assert res.diag["mdot_leak_piston1"] > 0.0 > res.diag["mdot_leak_piston2"]
    at_rest = path.rates(
        path.initial(pn.supply_pressure, pn.supply_temperature),
        mass,
        volume,
        gas.state(mass / volume, temp),
        temp,
        supply,
        np.zeros(4),
        b,
        flow.laminar_coefficients(b),
        0.0,
        1e-15,
        True,
    )
    assert at_rest.diag["mdot_leak_piston1"] == 0.0
