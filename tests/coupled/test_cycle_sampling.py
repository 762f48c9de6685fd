"""steady_cycle samples only the revolutions likely to be last: the same result as sampling all.

The oracle is the loop as it was, every revolution sampled at ``samples_per_cycle`` + 1
instants, written out here. The solver's steps do not depend on the sample times, so the
revolutions, the cycle count and the last revolution's columns agree to rounding (the
ends of a revolution come from the solver's interpolant evaluated at two instants or at
721, a matrix product of another shape): 1e-12 of each column's scale.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rotcyl
from rotcyl.coupled.cycle import likely_last, steady_cycle
from rotcyl.coupled.engine import M_SUPPLY, WORK, PneumaticEngine
from rotcyl.coupled.run import assemble_result, solver_settings


def _all_sampled(cfg, omega: float, tol: float, max_cycles: int, samples: int = 720):
    """The steady-cycle loop with every revolution sampled (the reference)."""
    eng = PneumaticEngine(cfg.constant_supply())
    method, rtol, atol = solver_settings(cfg, None, None, None)
    pn = cfg.pneumatics
    shortest = min(pn.admission_end - pn.admission_start, pn.exhaust_end - pn.exhaust_start)
    period = 2.0 * math.pi / omega
    y, t0, previous, change = eng.initial_state(0.0, omega), 0.0, None, math.inf
    for cycle in range(1, max_cycles + 1):  # noqa: B007
        t_eval = t0 + period * np.linspace(0.0, 1.0, samples + 1)
        t_eval[-1] = t0 + period
        seg, _, _ = eng.integrate(
            y,
            (t0, t0 + period),
            t_eval,
            "prescribed",
            method=method,
            rtol=rtol,
            atol=atol,
            max_step=shortest / (8.0 * omega),
        )
        w = float(np.sum(seg.y[WORK, -1] - seg.y[WORK, 0]))
        m = float(np.sum(seg.y[M_SUPPLY, -1] - seg.y[M_SUPPLY, 0]))
        if previous is not None:
            change = max(abs(w - previous[0]) / abs(w), abs(m - previous[1]) / abs(m))
        previous = (w, m)
        y, t0 = seg.y[:, -1].copy(), t0 + period
        if change <= tol:
            break
    return cycle, change, assemble_result(eng, [seg], {})


@pytest.mark.parametrize(
    ("kernel", "omega", "tol", "max_cycles"),
    [
        ("compiled", 100.0, 1e-4, 40),  # converges at 4, predicted: sampled once
        ("compiled", 20.0, 1e-4, 40),  # converges at 3
        ("compiled", 100.0, 0.5, 40),  # converges at 2, unsampled: integrated again
        ("compiled", 100.0, 1e-12, 2),  # max_cycles runs out
        ("numpy", 100.0, 1e-4, 40),
    ],
)
@pytest.mark.slow
def test_steady_cycle_equals_every_revolution_sampled(
    kernel: str, omega: float, tol: float, max_cycles: int
) -> None:
    cfg = rotcyl.preset("shop-air", [f"simulation.kernel='{kernel}'"])
    cycles, change, ref = _all_sampled(cfg, omega, tol, max_cycles)
    sc = steady_cycle(cfg, omega, tol=tol, max_cycles=max_cycles)
    assert sc.cycles == cycles
    assert sc.change == pytest.approx(change, rel=1e-9)
    np.testing.assert_array_equal(sc.result.t, ref.t)
    assert set(sc.result.columns) == set(ref.columns)
    for name, col in ref.columns.items():
        scale = max(float(np.max(np.abs(col))), 1e-300)
        err = float(np.max(np.abs(sc.result.columns[name] - col))) / scale
        assert err <= 1e-12, f"{name}: {err:.2e}"


def test_likely_last() -> None:
    """No prediction before two changes exist; then last change times the ratio vs 10 tol."""
    assert not likely_last([], 1e-4)
    assert likely_last([1e-3], 1e-4)  # 1e-4 predicted
    assert not likely_last([2e-2], 1e-4)  # 2e-3 predicted
    assert likely_last([1e-2, 1e-4], 1e-4)  # ratio 1e-2
    assert not likely_last([1e-1, 9e-2], 1e-4)  # slow: 8e-2 predicted
