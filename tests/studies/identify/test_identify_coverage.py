"""Gaussian noise of known sigma, 20 seeded repeats: the intervals and standard errors are honest.

Each repeat adds fresh noise (sigma = 0.01 rad/s, stated in the records) to the same two
coast-downs and fits the block inertia and the block damping. A correct 95 % interval
contains the truth in 19 of 20 repeats on average; at least 17 is asked (the binomial
probability of 16 or fewer is 1.6 %). The reported standard errors must agree with the
scatter of the 20 estimates within 30 % (the sample standard deviation of 20 values
scatters by 1/sqrt(2 * 19) = 16 % itself).
"""

from __future__ import annotations

import numpy as np
import pytest

import rotcyl
from identify_helpers import FLYWHEEL, TRUE, coastdown_csv

SIGMA = 0.01
REPEATS = 20
KEYS = ("mass.block_inertia", "damping.block")
TRUTH = (1.0, 2.0)


@pytest.mark.slow
def test_intervals_cover_the_truth_and_errors_match_the_scatter(tmp_path) -> None:
    # 3 s records (61 samples) suffice for two keys: their correlation is about 0.9
    truth = rotcyl.preset("paper", ["simulation.t_end=3", "simulation.output_dt=0.05"]).with_values(
        TRUE
    )
    # 10 % off: what is tested here is the statistics at the optimum, not the path to it
    start = truth.with_values({"mass.block_inertia": 1.1, "damping.block": 1.8})
    known_start = {"initial.omega_block": 20.0}  # the runs start at exactly 20 rad/s
    estimates, errors, covered = [], [], []
    for seed in range(REPEATS):
        records = [
            (
                coastdown_csv(
                    tmp_path / f"free{seed}.csv",
                    truth,
                    noise=SIGMA,
                    seed=2 * seed,
                    sigma_option=True,
                ),
                known_start,
            ),
            (
                coastdown_csv(
                    tmp_path / f"fly{seed}.csv",
                    truth,
                    FLYWHEEL,
                    noise=SIGMA,
                    seed=2 * seed + 1,
                    sigma_option=True,
                ),
                known_start,
            ),
        ]
        table = rotcyl.identify(start, records, dict.fromkeys(KEYS)).to_pandas()
        estimates.append(table.loc[list(KEYS), "estimate"].to_numpy())
        errors.append(table.loc[list(KEYS), "standard_error"].to_numpy())
        lower = table.loc[list(KEYS), "ci95_lower"].to_numpy()
        upper = table.loc[list(KEYS), "ci95_upper"].to_numpy()
        covered.append((lower <= TRUTH) & (np.array(TRUTH) <= upper))
    count = np.sum(covered, axis=0)
    scatter = np.std(estimates, axis=0, ddof=1)
    ratio = np.mean(errors, axis=0) / scatter
    assert np.all(count >= 17), f"coverage {count} of {REPEATS}"
    assert np.all(np.abs(ratio - 1.0) <= 0.3), f"SE / scatter {ratio}"
