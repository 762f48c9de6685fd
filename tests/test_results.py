"""Signal metrics against known signals; atomic writers; CSV round trip."""

from __future__ import annotations

import numpy as np
import pytest

from rotcyl.errors import OutputError
from rotcyl.output.folder import output_folder, plan_output
from rotcyl.output.writers import read_timeseries, write_timeseries
from rotcyl.results import BASE_COLUMNS, SimulationResult
from rotcyl.signals import dominant_frequency, signal_metrics


def test_metrics_of_a_sine():
    t = np.arange(0, 2.0, 0.001)
    x = 3.0 + 0.5 * np.sin(2 * np.pi * 6.37 * t + 0.3)
    m = signal_metrics(t, x)
    # 12.74 periods in the record: the windowed, refined DFT peak finds 6.37 Hz to << 1 bin (0.5 Hz)
    assert m["frequency_hz"] == pytest.approx(6.37, rel=2e-3)
    # samples can straddle a peak: at most 1 - cos(pi f dt) relative below the true amplitude
    assert m["amplitude"] == pytest.approx(0.5, rel=1 - np.cos(np.pi * 6.37 * 0.001))
    assert m["mean"] == pytest.approx(3.0, abs=0.5 / (2 * np.pi * 6.37 * 2.0) * 2)
    assert m["min"] < m["mean"] < m["max"]


def test_frequency_of_a_longer_record_is_sharper():
    t = np.arange(0, 20.0, 0.001)
    assert dominant_frequency(t, np.cos(2 * np.pi * 3.1831 * t)) == pytest.approx(3.1831, rel=1e-4)


def test_constant_signal_has_zero_frequency():
    t = np.linspace(0, 1, 101)
    m = signal_metrics(t, np.full_like(t, 20.0))
    assert m["frequency_hz"] == 0.0 and m["amplitude"] == 0.0


def _result(n=5, paper_config=None):
    t = np.linspace(0, 1, n)
    cols = {c: np.linspace(0, 1, n) * (i + 1) for i, c in enumerate(BASE_COLUMNS)}
    cols["t"] = t
    cols["extra"] = -t
    return SimulationResult("rigid", paper_config, t, cols)


def test_csv_round_trip(tmp_path, paper_config):
    res = _result(paper_config=paper_config)
    write_timeseries(tmp_path / "ts.csv", res)
    back = read_timeseries(tmp_path / "ts.csv")
    assert list(back) == [*BASE_COLUMNS, "extra"]
    for name in back:
        np.testing.assert_array_equal(back[name], res[name])


def test_result_rejects_missing_columns(paper_config):
    with pytest.raises(ValueError, match="missing"):
        SimulationResult("rigid", paper_config, np.zeros(3), {"t": np.zeros(3)})


def test_output_folder_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out"
    with pytest.raises(RuntimeError), output_folder(plan_output(target)) as tmp:
        (tmp / "half.csv").write_text("x")
        raise RuntimeError("boom")
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []


def test_output_folder_refuses_a_folder_with_other_files(tmp_path):
    target = tmp_path / "out"
    target.mkdir()
    (target / "old.txt").write_text("old")
    for overwrite in (False, True):
        with pytest.raises(OutputError, match="not a rotcyl output"):
            plan_output(target, overwrite=overwrite)
    assert [p.name for p in target.iterdir()] == ["old.txt"]


def test_output_folder_replaces_its_own_output_when_asked(tmp_path):
    target = tmp_path / "out"
    with output_folder(plan_output(target)) as tmp:
        (tmp / "old.txt").write_text("old")
    # in the words of the interface that named the folder: a Python argument or --out
    with pytest.raises(OutputError, match="pass overwrite=True"):
        plan_output(target)
    with pytest.raises(OutputError, match="add --overwrite"):
        plan_output(target, option="--out")
    with output_folder(plan_output(target, overwrite=True)) as tmp:
        (tmp / "new.txt").write_text("new")
    assert sorted(p.name for p in target.iterdir()) == ["new.txt", "report.html", "rotcyl.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_unwritable_target(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(OutputError, match="not a folder"):
        plan_output(blocker / "out")
    with pytest.raises(OutputError, match="not a folder"):
        plan_output(blocker)


def test_energy_residual_of_a_run_at_rest_is_measured_against_gravity(paper_config):
    """A run in which nothing moves (mbs from rest, no load) holds only round-off in its
    energies: 4e-24 J against a zero scale printed a residual of 1e13 before."""
    n = 5
    t = np.linspace(0.0, 1.0, n)
    cols = {c: np.zeros(n) for c in BASE_COLUMNS}
    cols["t"] = t
    cols["energy_kinetic"] = np.array([0.0, 4e-24, 1e-24, 0.0, 2e-24])
    res = SimulationResult("mbs", paper_config, t, cols)
    m, r = paper_config.mass, paper_config.geometry.crank_radius
    scale = 9.81 * (m.piston_mass + m.aux_stone_mass) * 2.0 * r
    assert res.energy_balance_residual() == pytest.approx(4e-24 / scale, rel=1e-12)
