"""ISO 6358 flow: continuity at b and at the laminar boundary, choking, reverse flow."""

from __future__ import annotations

import numpy as np
import pytest

from rotcyl.air import flow, valve
from rotcyl.config.air import Pneumatics

C, P1, T1 = 1.0e-8, 6.0e5, 293.15


@pytest.mark.parametrize("b", [0.0, 0.2, 0.3, 0.528, 0.9])
def test_continuity_at_critical_ratio_and_laminar_boundary(b: float) -> None:
    eps = 1e-10
    for r0 in (b, flow.LAMINAR_RATIO):
        lo, hi = flow.flow_function([r0 - eps, r0 + eps], b)
        assert abs(hi - lo) < 1e-6
    # C¹ at the laminar boundary: one-sided slopes agree
    r_l, h = flow.LAMINAR_RATIO, 1e-8
    left = (flow.flow_function(r_l, b) - flow.flow_function(r_l - h, b)) / h
    right = (flow.flow_function(r_l + h, b) - flow.flow_function(r_l, b)) / h
    assert abs(left - right) < 1e-4 * abs(left)
    # monotone: ψ falls as the ratio rises, reaching 0 at r = 1
    r = np.linspace(0.0, 1.0, 20001)
    psi = flow.flow_function(r, b)
    assert np.all(np.diff(psi) <= 1e-15)
    assert psi[-1] == 0.0 and psi[0] == 1.0


def test_choked_flow_independent_of_downstream() -> None:
    b = 0.3
    q = flow.mass_flow(P1, T1, np.linspace(0.0, b * P1, 7), T1, C, b)
    expected = C * flow.RHO_REF * P1 * np.sqrt(flow.T_REF / T1)
    np.testing.assert_allclose(q, expected, rtol=1e-14)


def test_reverse_flow_antisymmetric_and_linear_near_zero() -> None:
    b = 0.3
    p2 = np.array([1e5, 3e5, 5.99e5, 6e5 - 1.0, 6e5])
    t2 = np.array([250.0, 293.15, 330.0, 293.15, 293.15])
    fwd = flow.mass_flow(P1, T1, p2, t2, C, b)
    rev = flow.mass_flow(p2, t2, P1, T1, C, b)
    np.testing.assert_array_equal(fwd, -rev)
    assert fwd[-1] == 0.0
    # laminar region: proportional to Δp, with the slope a / (1 - b)
    a, _, _ = flow.laminar_coefficients(b)
    dp = np.array([1e-3, 1e-2, 1e-1])
    q = flow.mass_flow(P1 + dp, T1, P1, T1, C, b)
    np.testing.assert_allclose(q / dp, C * flow.RHO_REF * a / (1 - b), rtol=1e-6)


def test_inputs_scalar_list_array() -> None:
    s = flow.mass_flow(P1, T1, 2e5, T1, C, 0.3)
    l = flow.mass_flow([P1], [T1], [2e5], [T1], C, 0.3)
    a = flow.mass_flow(np.full((2, 2), P1), T1, 2e5, T1, C, 0.3)
    assert np.shape(s) == () and l.shape == (1,) and a.shape == (2, 2)
    assert float(s) == l[0] == a[1, 1]


def test_valve_ramps_are_c1_and_windows_per_cylinder() -> None:
    pn = Pneumatics(
        supply_pressure=6e5,
        dead_volume=1e-6,
        admission_start=0.0,
        admission_end=2.0,
        exhaust_start=3.0,
        exhaust_end=6.0,
        port_ramp=0.2,
        supply_conductance=1e-8,
        exhaust_conductance=1e-8,
    )
    phi = np.linspace(-7.0, 7.0, 140001)
    supply, exhaust = valve.open_fractions(phi, pn)
    for f in (*supply, *exhaust):
        assert np.all((f >= 0.0) & (f <= 1.0))
        slope = np.diff(f) / np.diff(phi)
        assert np.max(np.abs(np.diff(slope))) < 0.05  # curvature only; a kink would be ~8
    # cylinder 2 is cylinder 1 shifted by pi, and the scalar path agrees
    s1, _ = valve.open_fractions(phi + np.pi, pn)
    np.testing.assert_allclose(s1[1], supply[0], atol=1e-12)
    for x in (0.05, 1.0, 1.9, 2.5, 3.1, 7.0):
        fs, fe = valve.open_fractions(float(x), pn)
        vs, ve = valve.open_fractions(np.array([x]), pn)
        np.testing.assert_allclose(fs, vs[:, 0], atol=1e-14)
        np.testing.assert_allclose(fe, ve[:, 0], atol=1e-14)
