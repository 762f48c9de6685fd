"""LSODA's own step loop (odeint) against closed forms and against solve_ivp's LSODA.

Oracles: the closed-form solution of a linear oscillator with a time-varying damping
(y'' + c(t) y' + w^2 y = 0 has none; the system used is y' = A y with a constant A, whose
solution is expm(A t) y0), the integral of a narrow pulse (its area, exactly), and the same
segment through ``solve_ivp(method="LSODA")``: the two must agree within a small multiple
of the tolerances (they are two builds of LSODA, so not to the bit).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from rotcyl.coupled.lsoda_loop import lsoda_segment, segment_while_positive
from rotcyl.errors import SolverError

A = np.array([[0.0, 1.0, 0.0], [-40.0, -0.3, 2.0], [0.0, 0.0, -150.0]])  # stiff third mode
Y0 = np.array([1.0, 0.0, 1.0])


def rhs(t: float, y: np.ndarray, scale: float = 1.0) -> np.ndarray:
    return scale * (A @ y)


def jac(t: float, y: np.ndarray, scale: float = 1.0) -> np.ndarray:
    return scale * A


def test_a_linear_system_equals_its_matrix_exponential_and_solve_ivp() -> None:
    t_eval = np.linspace(0.2, 3.0, 57)  # not starting at t0: the start is added and dropped
    t, z = lsoda_segment(rhs, jac, (0.0, 3.0), Y0, t_eval, 1e-10, 1e-12)
    assert np.array_equal(t, t_eval) and z.shape == (3, t_eval.size)
    exact = np.stack([expm(A * tk) @ Y0 for tk in t_eval], axis=1)
    # rtol 1e-10 per step over ~ a thousand steps: a few 1e-8 at most
    np.testing.assert_allclose(z, exact, rtol=0.0, atol=1e-7)
    ref = solve_ivp(rhs, (0.0, 3.0), Y0, method="LSODA", t_eval=t_eval, rtol=1e-10,
                    atol=1e-12, jac=jac)
    np.testing.assert_allclose(z, ref.y, rtol=0.0, atol=1e-7)


def test_extra_arguments_reach_both_functions() -> None:
    t_eval = np.linspace(0.0, 1.0, 11)
    t, z = lsoda_segment(rhs, jac, (0.0, 1.0), Y0, t_eval, 1e-10, 1e-12, (0.5,))
    exact = np.stack([expm(0.5 * A * tk) @ Y0 for tk in t_eval], axis=1)
    np.testing.assert_allclose(z, exact, rtol=0.0, atol=1e-8)


def test_max_step_does_not_jump_a_narrow_pulse() -> None:
    """y' = 1 on [0.5, 0.5 + 1e-3], else 0: with max_step = 2e-4 the pulse is seen, and
    its area (1e-3) is the final value to the tolerance; the span's end is never passed."""
    seen: list[float] = []

    def pulse(t: float, y: np.ndarray) -> np.ndarray:
        seen.append(t)
        return np.array([1.0 if 0.5 <= t <= 0.501 else 0.0])

    t, z = lsoda_segment(pulse, None, (0.0, 1.0), np.zeros(1), np.array([0.0, 1.0]), 1e-9,
                         1e-12, max_step=2e-4)
    assert z[0, -1] == pytest.approx(1e-3, rel=1e-3)
    assert max(seen) <= 1.0


def test_a_failed_integration_is_a_solver_error() -> None:
    def blows_up(t: float, y: np.ndarray) -> np.ndarray:
        return np.array([np.nan if t > 0.1 else 1.0])

    # odeint carries the NaN to the end (then rotcyl's check says so), or, with scipy 1.14,
    # ODEPACK stops on it itself: one line either way
    with pytest.raises(SolverError, match="solve_ivp failed: (non-finite|Excess accuracy)"):
        lsoda_segment(blows_up, None, (0.0, 1.0), np.zeros(1), np.array([0.0, 1.0]), 1e-8, 1e-10)
    with pytest.raises(SolverError, match="solve_ivp failed"):  # LSODA refuses its input
        lsoda_segment(rhs, jac, (0.0, 1.0), Y0, np.array([0.0, 1.0]), -1.0, 1e-10)


def test_a_watched_crossing_stops_lsoda_at_once() -> None:
    """z' = -1 from z = 1 over 100 s: the watched z crosses 0 at t = 1, and LSODA takes no
    step after the first state it meets with z <= 0 (the run is given to solve_ivp from
    the start, so everything past the crossing would be thrown away): the right-hand side
    is never evaluated there. Integrated past it, the span would cost LSODA steps to its
    end (7 of 11 evaluations beyond the crossing here)."""
    calls: list[float] = []

    def rhs(t: float, z: np.ndarray) -> np.ndarray:
        calls.append(float(z[0]))
        return np.array([-1.0])

    found = segment_while_positive(lambda z: float(z[0]), rhs, None, (0.0, 100.0),
                                   np.array([1.0]), np.array([0.0, 50.0, 100.0]), 1e-8, 1e-10)
    assert found is None
    assert calls and min(calls) > 0.0
    # a span that never crosses runs to its end as lsoda_segment does
    t, z = segment_while_positive(lambda z: float(z[0]), lambda t, z: -z, None, (0.0, 5.0),
                                  np.array([1.0]), np.array([0.0, 5.0]), 1e-10, 1e-12)
    np.testing.assert_allclose(z[0], np.exp(-t), rtol=1e-8)
