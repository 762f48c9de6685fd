"""The statistics against closed forms: a model linear in its parameter, and an exponential.

1. A constant drive torque T on the paper mechanism (equal masses: J constant, no
   gravity torque) and no damping: ω(t) = ω0 + T t / J, linear in T. Least squares gives
   T̂ = J Σ t (ω - ω0) / Σ t², SE = J σ / √(Σ t²) (σ taken as exact), or √s² times that with
   s² = Σ r² / (n - 1) estimated; for a linear model the profile interval is the Wald one.
2. A viscous block damper b: ω(t) = ω0 exp(-b t / J); SE_b = σ / √(Σ (t ω / J)²), the
   derivative in closed form, against the finite-difference Jacobian of the fit.

J = I_b + I_p + I_s + 4 I_c + i_g² I_o1 + I_o2 + (m_p + m_s) (2 r)² = 8.2528125 kg m^2 in
the paper preset (every body's speed is a fixed multiple of the block's).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

import rotcyl
from identify_helpers import write_csv

J = 8.2528125
SIGMA = 0.02


def _record(tmp_path, config, name: str, seed: int):
    run = rotcyl.simulate(config)
    t = run["t"]
    omega = run["omega_block"] + np.random.default_rng(seed).normal(0.0, SIGMA, t.size)
    path = write_csv(
        tmp_path / f"{name}.csv",
        {"t [s]": t, "omega [rad/s]": omega},
        {"kind": "coastdown", "sigma": SIGMA, "initial.omega_block": 20.0},
    )
    return path, t, omega


@pytest.fixture(scope="module")
def drive(tmp_path_factory):
    cfg = rotcyl.preset(
        "paper",
        [
            "simulation.t_end=2",
            "simulation.output_dt=0.02",
            "environment.gravity=0",
            "load.block_drive_torque=3",
        ],
    )
    path, t, omega = _record(tmp_path_factory.mktemp("drive"), cfg, "drive", seed=11)
    return cfg, path, t, omega


def test_a_linear_model_against_its_closed_form(drive) -> None:
    cfg, path, t, omega = drive
    start = cfg.with_values({"load.block_drive_torque": 2.0})
    exact = rotcyl.identify(start, [path], ["load.block_drive_torque"], absolute_sigma=True)
    scaled = rotcyl.identify(
        start, [path], ["load.block_drive_torque"], profile="load.block_drive_torque"
    )
    t_hat = J * np.sum(t * (omega - 20.0)) / np.sum(t * t)
    se = J * SIGMA / np.sqrt(np.sum(t * t))
    residual = omega - (20.0 + t_hat * t / J)
    s2 = np.sum((residual / SIGMA) ** 2) / (t.size - 1)
    # the rigid run's rtol 1e-10 on ω ~ 20 rad/s, against σ = 0.02: estimates agree to 1e-7
    assert exact.values["load.block_drive_torque"] == pytest.approx(t_hat, rel=1e-7)
    assert exact.uncertainty.standard_error[0] == pytest.approx(se, rel=1e-6)
    assert exact.uncertainty.quantile == pytest.approx(stats.norm.ppf(0.975))
    assert scaled.uncertainty.s2 == pytest.approx(s2, rel=1e-6)
    assert scaled.uncertainty.standard_error[0] == pytest.approx(np.sqrt(s2) * se, rel=1e-6)
    q = stats.t.ppf(0.975, t.size - 1)
    assert scaled.uncertainty.quantile == pytest.approx(q)
    lower, upper = scaled.to_pandas().loc["load.block_drive_torque", ["ci95_lower", "ci95_upper"]]
    assert (lower, upper) == pytest.approx(
        (t_hat - q * np.sqrt(s2) * se, t_hat + q * np.sqrt(s2) * se), rel=1e-7
    )
    # the profile of a linear model is a parabola whose 95 % interval is the Wald one; the
    # crossing is interpolated linearly between grid points 2/3 SE apart: 1 % of the SE
    prof = scaled.profile
    half = q * np.sqrt(s2) * se
    assert prof.lower == pytest.approx(t_hat - half, abs=0.01 * se)
    assert prof.upper == pytest.approx(t_hat + half, abs=0.01 * se)
    assert np.allclose(prof.delta, ((prof.values - t_hat) / (np.sqrt(s2) * se)) ** 2, rtol=1e-4)


def test_an_exponential_decay_against_its_derivative(tmp_path) -> None:
    cfg = rotcyl.preset(
        "paper", ["simulation.t_end=3", "simulation.output_dt=0.05", "damping.block=2"]
    )
    path, t, _ = _record(tmp_path, cfg, "decay", seed=12)
    ident = rotcyl.identify(
        cfg.with_values({"damping.block": 1.4}), [path], ["damping.block"], absolute_sigma=True
    )
    b = ident.values["damping.block"]
    derivative = -(t / J) * 20.0 * np.exp(-b * t / J)
    se = SIGMA / np.sqrt(np.sum(derivative**2))
    # central differences with h = 4.6e-4 relative: truncation h^2 ~ 2e-7
    assert ident.uncertainty.standard_error[0] == pytest.approx(se, rel=1e-5)
    assert abs(b - 2.0) < 3 * se  # the estimate is as far from the truth as its noise allows


def test_progress_counts_model_evaluations_up_to_one(drive) -> None:
    from rotcyl.studies.identify import identify

    cfg, path, _, _ = drive
    seen: list[float] = []
    identify(
        cfg.with_values({"load.block_drive_torque": 2.0}),
        [path],
        ["load.block_drive_torque"],
        progress=seen.append,
    )
    assert seen and seen[-1] == 1.0
    assert all(0.0 <= a <= b <= 1.0 for a, b in zip(seen[:-1], seen[1:], strict=True))
