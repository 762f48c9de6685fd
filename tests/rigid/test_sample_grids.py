"""Any ``simulation.t_end`` and ``output_dt`` in range run, on every model and kernel.

The sample grid 0, dt, 2 dt, ..., t_end ends on t_end exactly, while t_end / dt is
seldom exact in binary. The compiled steppers clip their last step to t_end and must fill
the last sample from that step, whatever ``t_old + h`` rounds to (it can round below
t_end, which once left the sample unfilled: "non-finite or incomplete solution").

Oracles: the paper preset turns at a constant 20 rad/s (J and V constant, no load), so
phi(t) = 20 t at every sample; the grid is :func:`rotcyl.results.sample_times`'s; every
column is finite. The pairs are drawn by hypothesis (fixed seed), with the pair of the
report (0.105 s, 0.005 s) always among them.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import rotcyl
from rotcyl.results import sample_times
from rotcyl.rigid.compiled_rhs import compiled_rigid, rigid_args
from rotcyl.rigid.compiled_solve import COMPILED_METHODS, integrate_compiled

SPEED = 20.0  # [rad/s] the paper preset's constant speed


def grid_settings(max_examples: int) -> settings:
    """Reproducible draws (fixed seed, no example database), no deadline."""
    return settings(
        max_examples=max_examples,
        derandomize=True,
        database=None,
        deadline=None,
        suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
    )


@st.composite
def grids(draw: st.DrawFn, longest: float) -> tuple[float, float]:
    """A t_end in (0, longest] and an output_dt in (0, t_end], both arbitrary floats.

    Between 1 and 400 samples: a ratio drawn first keeps the runs short while t_end and
    dt stay arbitrary doubles (never a tidy multiple unless drawn so).
    """
    t_end = draw(st.floats(1e-4, longest, allow_nan=False, allow_infinity=False))
    ratio = draw(st.floats(1.0, 400.0))
    return t_end, t_end / ratio


@pytest.fixture(scope="module")
def rigid_module():
    return compiled_rigid().module


@pytest.mark.parametrize("method", COMPILED_METHODS)
@grid_settings(150)
@example(grid=(0.105, 0.005))
@example(grid=(0.3, 0.1))
@example(grid=(1e-4, 1e-4))
@given(grid=grids(longest=2.0))
@pytest.mark.slow
def test_compiled_stepper_fills_every_sample(rigid_module, method: str, grid) -> None:
    """The stepper alone: every sample filled, the last one at t_end, phi = 20 t.

    At rtol 1e-10 the free run's phase error after 40 rad is a few 1e-9 rad: 1e-7 is far
    above it and far below any unfilled (NaN) or misplaced sample.
    """
    t_end, dt = grid
    cfg = rotcyl.preset("paper")
    t = sample_times(t_end, dt)
    assert t[-1] == t_end
    y0 = np.array([0.0, SPEED, 0.0, 0.0])
    sol = integrate_compiled(rigid_module, y0, t, method, 1e-10, 1e-12, rigid_args(cfg), 10**7)
    assert np.all(np.isfinite(sol.y))
    np.testing.assert_allclose(sol.y[0], SPEED * t, rtol=0.0, atol=1e-7)
    np.testing.assert_allclose(sol.y[1], SPEED, rtol=0.0, atol=1e-7)


#: (name, preset, overrides): every model the config chooses, and every kernel it offers.
CASES = [
    ("rigid, compiled", "paper", {"simulation.kernel": "compiled"}),
    ("rigid, numpy", "paper", {"simulation.kernel": "numpy"}),
    (
        "rigid, RK45 compiled",
        "paper",
        {"simulation.kernel": "compiled", "simulation.method": "RK45"},
    ),
    (
        "elastic rigid springs, compiled",
        "paper",
        {"simulation.model": "elastic", "simulation.kernel": "compiled"},
    ),
    (
        "elastic rigid springs, numpy",
        "paper",
        {"simulation.model": "elastic", "simulation.kernel": "numpy"},
    ),
    (
        "elastic soft rod, compiled DOP853",
        "paper",
        {"simulation.model": "elastic", "stiffness.rod": 1.0e5, "simulation.kernel": "compiled"},
    ),
    ("mbs", "paper", {"simulation.model": "mbs"}),
    ("mbs-compliant", "paper", {"simulation.model": "mbs-compliant"}),
    ("air, compiled", "shop-air", {"simulation.kernel": "compiled"}),
    ("air, numpy", "shop-air", {"simulation.kernel": "numpy"}),
    (
        "air on the elastic model",
        "shop-air",
        {"simulation.model": "elastic", "stiffness.rod": 1.0e7},
    ),
]


@pytest.mark.parametrize(("name", "preset", "overrides"), CASES, ids=[c[0] for c in CASES])
@grid_settings(4)
@example(grid=(0.105, 0.005))
@given(grid=grids(longest=0.12))
@pytest.mark.slow
def test_every_model_and_kernel_runs_any_grid(name: str, preset: str, overrides, grid) -> None:
    """Through ``rotcyl.simulate``: the grid, finite columns, and phi = 20 t where it holds.

    The rigid and rigid-spring elastic runs of the paper preset keep 20 rad/s to the solver tolerance
    (1e-7 rad is far above it); the multibody runs to the generalized-alpha step's error
    (1e-5 rad); the air runs start from rest, so only the grid and finiteness are checked.
    """
    t_end, dt = grid
    cfg = rotcyl.preset(preset).with_values(
        {**overrides, "simulation.t_end": t_end, "simulation.output_dt": dt}
    )
    run = rotcyl.simulate(cfg)
    grid = sample_times(t_end, dt)
    if preset == "paper":
        np.testing.assert_array_equal(run.t, grid)
    else:  # a held start from rest adds its release time as one sample
        assert run.t[-1] == t_end
        assert np.all(np.isin(grid, run.t)) and run.t.size - grid.size in (0, 1)
    for column in ("phi_block", "omega_block", "energy_kinetic"):
        assert np.all(np.isfinite(run[column])), column
    if preset == "paper" and "stiffness.rod" not in overrides:  # the soft rod rings
        tol = 1e-5 if name.startswith("mbs") else 1e-7
        np.testing.assert_allclose(run["phi_block"], SPEED * run.t, rtol=0.0, atol=tol)
