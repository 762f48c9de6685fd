"""Closed-form cycle limits at a slow prescribed speed, a large valve and ~zero dead volume.

Set-up: paper geometry (bore 32 mm, stroke 75 mm: V_s = 60.32 cm^3 per chamber),
p_s = 0.6 MPa, p_a = 101.325 kPa, ω = 1 rad/s, sonic conductance C = 1e-7 m^3/(s Pa)
(10 dm^3/(s bar)) on both paths, 1e-3 rad port ramps, V_dead = 1e-4 V_s, exhaust
from BDC (π) to TDC (2π), admission from TDC to the cut-off θ_c.

What limits the accuracy (measured errors 0.6e-4 … 1.2e-4): the pressure drop that
pushes the flow through the valve (laminar, Δp ≈ ṁ (1 - b)/(a C ρ0) ≈ 11 Pa, 2e-5 of
p_s on admission and again on exhaust, ∝ ω/C), the finite port ramp (the effective
cut-off sits inside the last 1e-3 rad, ≈ 1e-4 in W), the dead volume (≈ 5e-6) and, for
the isothermal cases, the wall temperature lag ΔT ≈ p dV/dt / (h A_wall) (≈ 1e-5 at
h = 1e5 W/(m^2 K)). The solver tolerance (rtol 1e-7) is far below these.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from helpers import quasi_static_drive
from rotcyl.air.chamber import ChamberGeometry
from rotcyl.air.gas import GAMMA_AIR
from rotcyl.config.air import Pneumatics
from rotcyl.coupled.cycle import cycle_metrics, steady_cycle
from rotcyl.studies.starting.study import static_torque

PS, PA = 6.0e5, 101325.0
TOL = 1e-3


@pytest.fixture(scope="module")
def swept(paper_config) -> float:
    g = paper_config.geometry
    return ChamberGeometry(g.bore, g.crank_radius, 1.0).swept_volume


def _drive(
    swept: float, cut_off: float, h: float, gas: str = "ideal", ps: float = PS
) -> Pneumatics:
    return quasi_static_drive(swept, cut_off, h, supply_pressure=ps, ambient_pressure=PA, gas=gas)


def _cycle(paper_config, pn: Pneumatics, kernel: str = "auto"):
    config = paper_config.with_values({"simulation.kernel": kernel}).with_drive(pn)
    sc = steady_cycle(config, 1.0, rtol=1e-7, atol=1e-10, tol=1e-4)
    assert sc.converged
    if kernel != "auto":
        assert sc.result.solver["kernel"] == kernel
    return sc


#: the closed-form limits hold through either right-hand side (simulation.kernel)
KERNELS = pytest.mark.parametrize("kernel", ["compiled", "numpy"])


@KERNELS
@pytest.mark.parametrize("h", [0.0, 1.0e5])
@pytest.mark.slow
def test_full_admission(paper_config, swept: float, h: float, kernel: str) -> None:
    """W = (p_s - p_a) V_s per chamber and cycle: the reservoirs fix p, so any h."""
    m = _cycle(paper_config, _drive(swept, math.pi, h), kernel).metrics
    exact = (PS - PA) * swept
    for w in (m.indicated_work1, m.indicated_work2):
        assert abs(w / exact - 1.0) < TOL


@KERNELS
@pytest.mark.slow
def test_cut_off_isothermal(paper_config, swept: float, kernel: str) -> None:
    """W = p_s V_c (1 + ln(V_e/V_c)) - p_a V_e with V_e = V_s."""
    theta = 2.0 * math.pi / 3.0
    vc = 0.5 * swept * (1.0 - math.cos(theta))
    m = _cycle(paper_config, _drive(swept, theta, 1.0e5), kernel).metrics
    exact = PS * vc * (1.0 + math.log(swept / vc)) - PA * swept
    assert abs(m.indicated_work1 / exact - 1.0) < TOL
    assert abs(m.indicated_work2 / exact - 1.0) < TOL


@KERNELS
@pytest.mark.slow
def test_cut_off_adiabatic(paper_config, swept: float, kernel: str) -> None:
    """Ideal-gas closed form of the adiabatic cut-off cycle.

    Admission at constant p_s into a chamber with no dead volume: the energy balance
    d(p V)/(γ - 1) = c_p T_s dm - p_s dV with p_s V = m R T gives p_s dV = R T_s dm,
    so the air stays at T_s and the work is p_s V_c. Adiabatic expansion to V_e:
    p V^γ = p_s V_c^γ, work p_s V_c (1 - (V_c/V_e)^(γ-1)) / (γ - 1). The blow-down at
    BDC is at constant volume (no work), the exhaust stroke at p_a costs p_a V_e::

        W = p_s V_c + p_s V_c (1 - (V_c/V_e)^(γ-1)) / (γ - 1) - p_a V_e
    """
    g = GAMMA_AIR
    theta = 2.0 * math.pi / 3.0
    vc = 0.5 * swept * (1.0 - math.cos(theta))
    m = _cycle(paper_config, _drive(swept, theta, 0.0), kernel).metrics
    exact = PS * vc + PS * vc * (1.0 - (vc / swept) ** (g - 1.0)) / (g - 1.0) - PA * swept
    assert abs(m.indicated_work1 / exact - 1.0) < TOL
    # the isothermal cycle does more work than the adiabatic one
    assert exact < PS * vc * (1.0 + math.log(swept / vc)) - PA * swept


def test_real_gas_against_ideal_at_shop_pressure(paper_config, swept: float) -> None:
    """Isothermal cycle: W depends on p-V only; the air mass scales with 1/Z(p_s, T)."""
    from rotcyl.air.gas import CoolPropAir

    z = float(CoolPropAir().compressibility(PS, 293.15))
    assert abs(z - 0.998) < 5e-4
    theta = 2.0 * math.pi / 3.0
    ideal = _cycle(paper_config, _drive(swept, theta, 1e5)).metrics
    real = _cycle(paper_config, _drive(swept, theta, 1e5, gas="coolprop")).metrics
    assert abs(real.indicated_work / ideal.indicated_work - 1.0) < abs(1.0 - z)
    ratio = real.air_mass / ideal.air_mass
    assert abs(ratio * z - 1.0) < 2e-4  # differs as Z predicts, to 2e-4


def test_cycle_metrics_consistent(paper_config, swept: float) -> None:
    sc = _cycle(paper_config, _drive(swept, 2.0 * math.pi / 3.0, 0.0))
    m = sc.metrics
    assert m.omega_mean == pytest.approx(1.0, rel=1e-12)
    assert m.speed_fluctuation == pytest.approx(0.0, abs=1e-12)
    # no damping in the paper preset: shaft work = indicated work
    assert m.shaft_work == pytest.approx(m.indicated_work, rel=1e-9)
    assert m.mean_torque == pytest.approx(m.indicated_work / (2 * math.pi), rel=1e-9)
    assert m.free_air_consumption == pytest.approx(
        m.air_mass / 1.185 * 1000.0 * 60.0 / (2 * math.pi), rel=1e-12
    )
    exergy = m.air_mass * 287.0474909 * 293.15 * math.log(PS / PA)
    assert m.isothermal_efficiency == pytest.approx(m.shaft_work / exergy, rel=1e-6)
    assert 0.0 < m.isothermal_efficiency < 1.0
    again = cycle_metrics(sc.result)  # the drive from the run's own config
    assert again.indicated_work == pytest.approx(m.indicated_work, rel=1e-12)
    assert m.mechanical_efficiency == pytest.approx(1.0, rel=1e-9)  # nothing lost


@pytest.mark.slow
def test_mechanical_efficiency_with_a_drag(paper_config, swept: float) -> None:
    # a 0.5 N m drag on the block (tanh(r omega / v_s) = tanh(18.75) = 1 at this speed) takes
    # 2 pi 0.5 J of the indicated work every revolution
    drag = 0.5
    pn = _drive(swept, 2.0 * math.pi / 3.0, 0.0)
    config = paper_config.with_values({"friction.drag_torque": drag})
    # at a prescribed speed every revolution is steady (no change of mechanical energy), so the
    # relation holds for any revolution: a loose cyclic tolerance keeps the run short
    sc = steady_cycle(config.with_drive(pn), 1.0, rtol=1e-7, atol=1e-10, tol=1e-2)
    m = sc.metrics
    expected = 1.0 - 2 * math.pi * drag / m.indicated_work
    assert 0.5 < expected < 0.99
    assert m.mechanical_efficiency == pytest.approx(expected, rel=1e-6)


def test_static_torque_vanishes_at_dead_centres(paper_config, swept: float) -> None:
    pn = _drive(swept, 2.0 * math.pi / 3.0, 0.0)
    phi = np.linspace(0.0, 2.0 * math.pi, 721)
    for closed in ("ambient", "isothermal"):
        st = static_torque(paper_config.with_drive(pn), phi, closed=closed)
        peak = np.max(np.abs(st["torque"]))
        for dc in (0.0, math.pi, 2.0 * math.pi):
            k = int(np.argmin(np.abs(phi - dc)))
            assert abs(st["torque"][k]) < 1e-12 * peak
        # with supply on chamber 1 (0 < φ < θ_c) the torque is (p_s - p_a) 2 r A sin φ
        k = int(np.argmin(np.abs(phi - 1.0)))
        r, a = paper_config.geometry.crank_radius, swept / (4 * paper_config.geometry.crank_radius)
        assert st["torque"][k] == pytest.approx((PS - PA) * 2 * r * a * math.sin(phi[k]), rel=1e-12)
