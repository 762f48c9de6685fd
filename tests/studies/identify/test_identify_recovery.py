"""Noise-free records made by rotcyl itself: the fit recovers the true values from 30 % off.

The records are rotcyl's own runs, so the only error left is the solver's: the estimates
must agree with the truth to 1e-6 relative (the rigid runs carry rtol 1e-10; the finite
differences and least squares resolve the optimum far below the 1e-6 asked).
"""

from __future__ import annotations

import numpy as np
import pytest

import rotcyl
from identify_helpers import FLYWHEEL, TRUE, coastdown_csv

#: The start: every fitted value 30 % off the truth.
OFF = {"mass.block_inertia": 1.3, "damping.block": 1.4, "load.output2_torque": 2.6}


@pytest.fixture(scope="module")
def records(tmp_path_factory, truth):
    folder = tmp_path_factory.mktemp("records")
    return [
        coastdown_csv(folder / "free.csv", truth),
        coastdown_csv(folder / "flywheel.csv", truth, FLYWHEEL),
    ]


def test_three_parameters_from_two_coastdowns(records, truth) -> None:
    ident = rotcyl.identify(truth.with_values(OFF), records, dict.fromkeys(TRUE))
    assert ident.best.converged
    for key, value in TRUE.items():
        assert ident.values[key] == pytest.approx(value, rel=1e-6), key
    # the initial speeds, fitted for each coast-down, are the runs' 20 rad/s
    assert ident.values["free:initial.omega_block"] == pytest.approx(20.0, rel=1e-6)
    assert ident.values["flywheel:initial.omega_block"] == pytest.approx(20.0, rel=1e-6)
    assert ident.identifiable, ident.message
    # identified.toml's config holds the estimates and runs as a config of its own
    assert ident.identified.mass.block_inertia == pytest.approx(1.0, rel=1e-6)
    assert ident.identified.initial.omega_block == truth.initial.omega_block  # scoped keys stay out


@pytest.mark.slow
def test_the_pool_route_agrees_with_the_batch(records, truth) -> None:
    """The same fit with every run one by one (compiled kernel: no batch) in 2 processes."""
    cfg = truth.with_values({**OFF, "simulation.kernel": "compiled"})
    ident = rotcyl.identify(cfg, records, dict.fromkeys(TRUE), workers=2)
    assert ident.batched == ()
    for key, value in TRUE.items():
        assert ident.values[key] == pytest.approx(value, rel=1e-6), key


@pytest.mark.slow
def test_multi_start_reaches_the_same_optimum(tmp_path, truth) -> None:
    """Noisy records (a noise-free optimum has a cost at the solver's noise, where two
    starts cannot be told apart by their costs): every Latin-hypercube start in the
    bounds ends at the same optimum."""
    records = [
        coastdown_csv(tmp_path / "free.csv", truth, noise=0.01, seed=3),
        coastdown_csv(tmp_path / "flywheel.csv", truth, FLYWHEEL, noise=0.01, seed=4),
    ]
    bounds = {"mass.block_inertia": (0.5, 2.0), "damping.block": (0.5, 5.0)}
    ident = rotcyl.identify(
        truth.with_values({"mass.block_inertia": 1.3, "damping.block": 1.4}),
        records,
        bounds,
        starts=3,
        seed=1,
    )
    spread = ident.start_spread()
    assert spread["starts"] == 3 and spread["reached_best"] == 3, spread
    assert spread["distinct_optima"] == 1
    assert len({tuple(f.start) for f in ident.fits}) == 3  # the starts differ
    assert ident.fits[0].start[0] == 1.3  # the first is the config's
    assert max(spread["max_relative_deviation_at_best"].values()) < 1e-5


@pytest.mark.slow
def test_indicator_record_of_the_air_drive(tmp_path) -> None:
    """A p(angle) record of the steady cycle at 100 rad/s (as pv-compare simulates it):
    the dead volume from 30 % off. The steady cycle is converged to 1e-6 between
    revolutions, so the model's noise is ~1e-7 and 1e-6 is still the bound."""
    from identify_helpers import write_csv
    from rotcyl.studies.pv_compare.study import simulated_revolution

    truth = rotcyl.preset("shop-air")
    _, _, angle, _, p, _ = simulated_revolution(truth, 100.0, 1, tol=1e-6)
    pick = np.arange(0, angle.size, 10)  # every 5 degrees: 72 samples
    order = np.argsort(angle[pick])
    path = write_csv(
        tmp_path / "indicator.csv",
        {"angle [rad]": angle[pick][order], "pressure [Pa]": p[pick][order]},
        {"kind": "indicator", "speed": 100.0},
    )
    start = truth.with_values({"pneumatics.dead_volume": 3.9e-6})
    ident = rotcyl.identify(start, [path], {"pneumatics.dead_volume": (1e-6, 1e-5)})
    assert ident.values["pneumatics.dead_volume"] == pytest.approx(3.0e-6, rel=1e-6)
