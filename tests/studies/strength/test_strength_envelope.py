"""The safe operating envelope over speed x supply pressure with the air drive."""

from __future__ import annotations

import numpy as np
import pytest

import rotcyl
from rotcyl.config.parameters import load_config

EXAMPLE = "docs/examples/strength-shop-air.toml"


@pytest.fixture(scope="module")
def envelope():
    return rotcyl.strength_envelope(
        load_config(EXAMPLE), [120.0, 240.0], [4e5, 7e5], margin=2.0, workers=1
    )


def test_each_point_is_the_strength_study_at_its_speed_and_pressure(envelope) -> None:
    cfg = load_config(EXAMPLE)
    assert envelope.shape == (2, 2)
    point = envelope.points[1 * 2 + 0]  # pressure-major: 7 bar, 120 rad/s
    assert (point.speed, point.supply_pressure) == (120.0, 7e5)
    pn = cfg.pneumatics.model_copy(update={"supply_pressure": 7e5})
    report = rotcyl.strength(cfg.with_drive(pn), 120.0)
    assert point.min_safety_factor == pytest.approx(report.margin, rel=1e-12)
    assert point.limiting_part == report.weakest.part
    assert point.shortest_life_hours == pytest.approx(report.shortest_life.life_hours, rel=1e-12)


def test_the_map_is_the_same_in_a_pool(envelope) -> None:
    pooled = rotcyl.strength_envelope(
        load_config(EXAMPLE), [120.0, 240.0], [4e5, 7e5], margin=2.0, workers=2
    )
    assert pooled.workers == 2
    np.testing.assert_array_equal(
        pooled.values("min_safety_factor"), envelope.values("min_safety_factor")
    )
    assert [p.limiting_part for p in pooled.points] == [p.limiting_part for p in envelope.points]


def test_the_margin_splits_the_map(envelope, tmp_path) -> None:
    factors = envelope.values("min_safety_factor")
    holds = factors >= envelope.margin
    assert envelope.safe_fraction == pytest.approx(holds.mean())
    frame = envelope.to_pandas()
    assert list(frame["holds_margin"]) == [int(h) for h in holds.ravel()]
    assert frame.attrs["units"]["shortest_life_hours"] == "h"
    # faster is harder on the bearings: the life falls with speed at each pressure
    life = envelope.values("shortest_life_hours")
    assert np.all(life[:, 1] < life[:, 0])
    folder = envelope.save(tmp_path / "env")
    assert (folder / "figures" / "envelope.png").is_file()


def test_bad_arguments_name_the_parameter() -> None:
    cfg = load_config(EXAMPLE)
    with pytest.raises(rotcyl.ConfigError, match="margin = 0 is invalid"):
        rotcyl.strength_envelope(cfg, [100.0], margin=0)
    with pytest.raises(rotcyl.ConfigError, match="speeds\\[0\\] = -1 rad/s is invalid"):
        rotcyl.strength_envelope(cfg, [-1.0])
    with pytest.raises(rotcyl.ConfigError, match="pressures\\[0\\] = 50000 Pa is invalid"):
        rotcyl.strength_envelope(cfg, [100.0], [5e4])
