"""The gap law is the entrance and the gap in series, against an independent series solution.

Oracle: for each gap and pressure pair, the pressure p_1 at the gap's mouth is found by
scipy's ``brentq`` from the two flows as rotcyl's other modules give them, the ISO 6358
entrance (:func:`rotcyl.air.flow.mass_flow`) from p_u to p_1 and the Poiseuille flow
(:func:`rotcyl.air.gap.poiseuille_flow`) from p_1 to p_d; the flow through both at that
p_1 is the series solution. The gap law (its Newton iteration in z = p_1 - p_d) must
agree with it over 0.05-5 bar of pressure difference for gaps from orifice-like to
long and narrow, on the numpy path and in the compiled kernel, and reach both limits.

It also measures how far the earlier quadrature blend was from the series solution (up
to 13 % high at small differences, the reason it is no longer the law).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from rotcyl.air import flow
from rotcyl.air.gap import GapSet, poiseuille_flow

P_AMBIENT = 1.01325e5  # [Pa]
T = 293.15  # [K]
#: Pressure differences of the check [Pa]: 0.05 to 5 bar.
DIFFERENCES = np.geomspace(0.05e5, 5.0e5, 25)
#: Gaps (height, width, length) [m]: the example file's piston and plate gaps, and gaps
#: from an orifice (entrance-limited) to a long capillary (laminar), both in between.
GAPS = [
    (10e-6, 0.1005, 0.005),  # docs/examples/shop-air-losses.toml: piston
    (5e-6, 0.03, 0.008),  # its valve plate
    (5e-6, 0.02, 0.01),  # its rod bushing
    (50e-6, 0.1, 1e-3),  # a worn, short land: entrance and gap comparable
    (0.15e-3, 2e-3, 1e-3),  # a ring's end gap (docs/examples/huang-2013.toml)
    (0.2e-3, 0.01, 1e-5),  # an orifice-like gap
    (2e-6, 0.05, 0.05),  # a long capillary
]
CD, B = 0.8, 0.528


def series_oracle(gaps: GapSet, g: int, p_u: float, p_d: float) -> tuple[float, float]:
    """brentq on p_1 of: ISO entrance p_u -> p_1 equals Poiseuille p_1 -> p_d.

    Returns the flow [kg/s] and the oracle's own relative rounding error: the ISO
    function forms y = (1 - p_1/p_u)/(1 - b), which loses digits as p_1 -> p_u (a long
    gap), about eps / y.
    """
    h, w, ell = gaps.height[g], gaps.width[g], gaps.length[g]

    def entrance(p1: float) -> float:
        return float(flow.mass_flow(p_u, T, p1, T, gaps.conductance[g], B))

    def gap(p1: float) -> float:
        return float(poiseuille_flow(p1, T, p_d, T, h, w, ell))

    p1 = brentq(lambda p: entrance(p) - gap(p), p_d, p_u, xtol=1e-300, rtol=1e-15)
    y = (1.0 - p1 / p_u) / (1.0 - B)
    return 0.5 * (entrance(p1) + gap(p1)), np.finfo(float).eps / max(y, 1e-300)


@pytest.fixture(scope="module")
def gap_set() -> GapSet:
    h, w, ell = (np.array(v) for v in zip(*GAPS, strict=True))
    return GapSet(h, w, ell, CD, B)


def flows(gaps: GapSet, p_u: float, p_d: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = gaps.height.size
    args = (np.full(n, p_u), np.full(n, T), np.full(n, p_d), np.full(n, T))
    return gaps.mass_flow(*args), gaps.laminar(*args), gaps.entrance(*args)


def test_the_gap_law_is_the_series_solution(gap_set: GapSet) -> None:
    """Within 1e-11 plus the oracle's rounding (10 eps/y) of the oracle; the issue asks
    1 %. Both solve the same equation, to the Newton step's 1e-15 of the smaller pressure
    drop and brentq's 1e-15 of p_1; worst seen 1.9e-9, on the capillary, where the
    oracle's y is 1e-7."""
    worst = 0.0
    for dp in DIFFERENCES:
        got, _, _ = flows(gap_set, P_AMBIENT + dp, P_AMBIENT)
        for g in range(len(GAPS)):
            want, rounding = series_oracle(gap_set, g, P_AMBIENT + dp, P_AMBIENT)
            error = abs(got[g] / want - 1.0)
            assert error < 1e-11 + 10.0 * rounding, (GAPS[g], dp, error)
            worst = max(worst, error)
    assert worst < 1e-2  # what the issue asks, by a margin of seven orders


def test_the_compiled_kernel_computes_the_same_law(gap_set: GapSet) -> None:
    """The compiled kernel compiles the very function: equal to rounding."""
    from rotcyl.coupled.compiled_air import series_flow

    a, c, y_l = gap_set.coefficients
    for dp in DIFFERENCES[::4]:
        p_u = P_AMBIENT + dp
        got, lam, ent = flows(gap_set, p_u, P_AMBIENT)
        for g in range(len(GAPS)):
            k = lam[g] / (p_u**2 - P_AMBIENT**2)
            m_choked = gap_set.conductance[g] * flow.RHO_REF * p_u * math.sqrt(flow.T_REF / T)
            guess = lam[g] * ent[g] / math.hypot(lam[g], ent[g])
            compiled = series_flow(p_u, P_AMBIENT, k, m_choked, B, a[g], c[g], y_l[g], guess)
            assert compiled == pytest.approx(got[g], rel=1e-13)


def test_limits_long_gap_is_laminar_short_gap_is_the_orifice() -> None:
    """Over 0.05-5 bar: a long narrow gap passes its Poiseuille flow, a short wide one its
    entrance's ISO 6358 flow, each to 1e-4 (the other part's resistance, 1e-4 and less
    of the total here)."""
    long = GapSet([2e-6], [0.05], [0.5], CD, B)
    short = GapSet([0.5e-3], [0.01], [1e-7], CD, B)
    for dp in DIFFERENCES:
        p_u = P_AMBIENT + dp
        got, lam, ent = flows(long, p_u, P_AMBIENT)
        assert lam[0] / ent[0] < 1e-4
        assert got[0] == pytest.approx(lam[0], rel=1e-4)
        got, lam, ent = flows(short, p_u, P_AMBIENT)
        assert ent[0] / lam[0] < 1e-4
        assert got[0] == pytest.approx(ent[0], rel=1e-4)


def test_small_differences_are_two_linear_resistances_in_series(gap_set: GapSet) -> None:
    """Δp -> 0: G_lam = 2 K p, G_ent = C ρ0 sqrt(T0/T) a / (1 - b); ṁ = Δp / (1/G_lam + 1/G_ent)."""
    a, _, _ = gap_set.coefficients
    dp = 1e-3  # [Pa]
    got, lam, _ = flows(gap_set, P_AMBIENT + dp, P_AMBIENT)
    g_lam = lam / dp  # ≈ 2 K p to 1e-8
    g_ent = gap_set.conductance * flow.RHO_REF * math.sqrt(flow.T_REF / T) * a / (1.0 - B)
    np.testing.assert_allclose(got, dp / (1.0 / g_lam + 1.0 / g_ent), rtol=1e-7)
    back, _, _ = flows(gap_set, P_AMBIENT, P_AMBIENT + dp)
    np.testing.assert_array_equal(back, -got)  # reverse flow: the mirror image


def test_the_quadrature_blend_was_not_within_one_percent(gap_set: GapSet) -> None:
    """What the review measured: the blend is up to ~13 % high at small differences."""
    worst = 0.0
    for dp in DIFFERENCES:
        got, lam, ent = flows(gap_set, P_AMBIENT + dp, P_AMBIENT)
        blend = gap_set.blend(lam, ent)
        worst = max(worst, float(np.max(np.abs(blend / got - 1.0))))
    assert 0.05 < worst < 0.2, worst
