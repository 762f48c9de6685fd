"""What the records cannot determine is named, with its correlation and the remedy.

Physics: a free coast-down obeys J ω' = -b ω (- T), so it determines b / J (and T / J)
only; in the paper's mechanism (equal piston and stone masses) the reduced inertia J does
not vary with the angle at all, so the block inertia and the damping are exactly
collinear. A second coast-down with a known added inertia ΔI decays at b / (J + ΔI) and
separates them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rotcyl
from identify_helpers import FLYWHEEL, coastdown_csv

KEYS = {"mass.block_inertia": None, "damping.block": None}
START = {"mass.block_inertia": 1.3, "damping.block": 1.4}


def test_free_coastdown_alone_is_flagged(tmp_path, truth) -> None:
    free = coastdown_csv(tmp_path / "free.csv", truth, noise=0.01, seed=1)
    ident = rotcyl.identify(truth.with_values(START), [free], KEYS)
    assert not ident.identifiable
    kinds = {f.kind for f in ident.uncertainty.findings}
    assert kinds & {"correlated", "direction"}, ident.message
    finding = next(f for f in ident.uncertainty.findings if f.kind in ("correlated", "direction"))
    assert set(finding.keys) == set(KEYS)
    assert "\n" not in finding.text
    assert "known added inertia" in finding.text and "mass.output2_inertia" in finding.text
    rho = ident.uncertainty.correlation[0, 1]
    assert not np.isfinite(rho) or abs(rho) >= 0.999
    assert "NOT identifiable" in ident.message.splitlines()[0]
    # what is determined is the ratio: b / J of the estimate is the true one, 2 / 8.2528
    j_rest = 8.2528125 - 1.0  # every inertia reduced to the block but the block's own
    ratio = ident.values["damping.block"] / (ident.values["mass.block_inertia"] + j_rest)
    assert ratio == pytest.approx(2.0 / 8.2528125, rel=5e-3)


@pytest.mark.slow
def test_with_the_added_inertia_record_it_is_identified(tmp_path, truth) -> None:
    records = [
        coastdown_csv(tmp_path / "free.csv", truth, noise=0.01, seed=1),
        coastdown_csv(tmp_path / "fly.csv", truth, FLYWHEEL, noise=0.01, seed=2),
    ]
    ident = rotcyl.identify(truth.with_values(START), records, KEYS)
    assert ident.identifiable, ident.message
    assert abs(ident.uncertainty.correlation[0, 1]) < 0.99
    for key, value in (("mass.block_inertia", 1.0), ("damping.block", 2.0)):
        lo, hi = ident.to_pandas().loc[key, ["ci95_lower", "ci95_upper"]]
        assert lo < value < hi  # this seed's intervals hold the truth
        assert ident.to_pandas().loc[key, "standard_error"] < 0.05 * value


def test_a_key_the_records_do_not_depend_on(tmp_path, truth) -> None:
    """The bore does not enter the rigid mechanism: its column is zero."""
    free = coastdown_csv(tmp_path / "free.csv", truth, noise=0.01, seed=1)
    ident = rotcyl.identify(
        truth,
        [(free, {"initial.omega_block": 20.0})],
        {"damping.block": None, "geometry.bore": None},
    )
    assert not ident.identifiable
    finding = next(f for f in ident.uncertainty.findings if f.kind == "no_effect")
    assert finding.keys == ("geometry.bore",)
    assert math.isinf(ident.to_pandas().loc["geometry.bore", "standard_error"])
    assert ident.values["damping.block"] == pytest.approx(2.0, rel=0.02)
