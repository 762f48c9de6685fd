"""Progress bars (issue 10): tqdm on a terminal, silent elsewhere, never a change in a result."""

from __future__ import annotations

import io
import sys

import numpy as np
import pytest

import rotcyl
from helpers import run
from rotcyl import api
from rotcyl.cli.main import build_parser
from rotcyl.progress import Progress, part, progress_bar, timed_rhs


class Tty(io.StringIO):
    """A fake terminal: tqdm draws on it."""

    def isatty(self) -> bool:
        return True


def last_line(text: str) -> str:
    """The last state of a bar redrawn with carriage returns."""
    lines = [line for line in text.replace("\r", "\n").splitlines() if line.strip()]
    return lines[-1] if lines else ""


# --------------------------------------------------------------------------- the module


def test_progress_on_a_terminal_reaches_100_percent_and_never_goes_back() -> None:
    tty = Tty()
    with Progress("map", 4, "points", stream=tty) as bar:
        for done in (1, 2, 1, 3, 4):  # a report that goes back is ignored
            bar(done / 4)
        assert bar.done == 4.0
    text = tty.getvalue()
    assert "map: 100%" in last_line(text) and "4/4 points" in last_line(text)
    assert text.endswith("\n")


def test_progress_off_a_terminal_or_disabled_writes_nothing() -> None:
    log = io.StringIO()  # isatty() is False: a log file or a pipe
    with Progress("map", 10, "points", stream=log) as bar:
        assert bar.disabled
        for k in range(11):
            bar(k / 10)
    tty = Tty()
    with Progress("map", 10, "points", stream=tty, enabled=False) as bar:
        bar(1.0)
    assert log.getvalue() == "" and tty.getvalue() == ""
    with progress_bar("x", stream=log) as none:
        assert none is None  # nothing to draw: the computation is not even wrapped
    with progress_bar("x", stream=Tty(), enabled=False) as none:
        assert none is None


def test_part_maps_a_slice_and_timed_rhs_reports_time_without_touching_the_values() -> None:
    seen: list[float] = []
    half = part(seen.append, 0.5, 1.0)
    assert half is not None
    half(0.0), half(0.5), half(2.0)
    assert seen == [0.5, 0.75, 1.0]
    assert part(None, 0.0, 1.0) is None

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        return -y * t

    assert timed_rhs(rhs, 2.0, None) is rhs
    reports: list[float] = []
    wrapped = timed_rhs(rhs, 2.0, reports.append, reports=4)
    y = np.array([1.0, 2.0])
    for t in np.linspace(0.0, 2.0, 101):
        assert np.array_equal(wrapped(t, y), rhs(t, y))
    # throttled: at most one report per quarter of the run, rising to the end
    assert 3 <= len(reports) <= 5 and reports == sorted(reports) and reports[-1] == 1.0


# --------------------------------------------------------------------------- the api


def _same_run(a: rotcyl.Run, b: rotcyl.Run) -> None:
    assert np.array_equal(a.t, b.t)
    assert sorted(a.result.columns) == sorted(b.result.columns)
    for name, values in a.result.columns.items():
        assert np.array_equal(values, b.result.columns[name], equal_nan=True), name


def _with_tty(monkeypatch: pytest.MonkeyPatch) -> Tty:
    tty = Tty()
    monkeypatch.setattr(sys, "stderr", tty)
    return tty


@pytest.mark.parametrize(
    ("name", "overrides"),
    [
        ("paper", ["simulation.t_end=0.1"]),
        ("paper", ["simulation.t_end=0.02", "simulation.model=mbs"]),
        ("steel", ["simulation.t_end=0.01"]),
        ("shop-air", ["simulation.t_end=0.05"]),
    ],
    ids=["rigid", "mbs", "elastic", "air"],
)
def test_simulate_with_progress_reaches_100_percent_and_equals_the_run_without(
    name: str, overrides: list[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    config = rotcyl.preset(name, overrides)
    quiet = api.simulate(config)
    tty = _with_tty(monkeypatch)
    shown = api.simulate(config, progress=True)
    text = tty.getvalue()
    assert "simulate: 100%" in last_line(text), text[-300:]
    assert text.count("\r") >= 2  # drawn as it goes, not only at the end
    _same_run(quiet, shown)


@pytest.mark.slow
def test_studies_with_progress_reach_100_percent_and_equal_the_runs_without(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    steel = rotcyl.preset("steel")
    quiet_modes = api.modes(steel, [0.0, 50.0, 100.0])
    shop = rotcyl.preset("shop-air")
    quiet_map = api.operating_map(shop, [60.0], [5e5, 6e5], workers=1, max_cycles=2)
    tty = _with_tty(monkeypatch)
    shown_modes = api.modes(steel, [0.0, 50.0, 100.0], progress=True)
    assert "modes: 100%" in last_line(tty.getvalue())
    tty = _with_tty(monkeypatch)
    shown_map = api.operating_map(shop, [60.0], [5e5, 6e5], workers=1, max_cycles=2, progress=True)
    assert "map: 100%" in last_line(tty.getvalue()) and "2/2 points" in tty.getvalue()
    assert np.array_equal(quiet_modes.diagram.frequencies_hz, shown_modes.diagram.frequencies_hz)
    assert quiet_modes.analysis.modes == shown_modes.analysis.modes
    for a, b in zip(quiet_map.points, shown_map.points, strict=True):
        assert a.metrics == b.metrics and a.cycles == b.cycles and a.residuals == b.residuals


def test_compare_with_progress_reaches_100_percent_and_equals_the_run_without(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    config = rotcyl.preset("paper", ["simulation.t_end=0.02"])
    quiet = api.compare(config)
    tty = _with_tty(monkeypatch)
    shown = api.compare(config, progress=True)
    assert "compare: 100%" in last_line(tty.getvalue())
    for a, b in ((quiet.rigid, shown.rigid), (quiet.mbs, shown.mbs)):
        for name, values in a.columns.items():
            assert np.array_equal(values, b.columns[name], equal_nan=True), name


def test_progress_off_a_terminal_prints_nothing(capsys: pytest.CaptureFixture[str]) -> None:
    api.simulate(rotcyl.preset("paper", ["simulation.t_end=0.05"]), progress=True)
    api.modes(rotcyl.preset("steel"), [0.0, 100.0], progress=True)
    out, err = capsys.readouterr()
    assert out == "" and err == ""


# --------------------------------------------------------------------------- the CLI

LONG_COMMANDS = ("simulate", "compare", "paper", "flywheel", "tank", "modes", "map")


def test_every_long_command_accepts_no_progress() -> None:
    parser = build_parser()
    needs = {
        "paper": [],
        "flywheel": ["shop-air", "--cs", "0.05"],
        "map": ["shop-air", "--speeds", "60:60:1", "--pressures", "6e5:6e5:1"],
    }
    for command in LONG_COMMANDS:
        argv = [command, *needs.get(command, ["paper"]), "--out", "x", "--no-progress"]
        assert parser.parse_args(argv).no_progress is True, command
        assert parser.parse_args(argv[:-1]).no_progress is False, command


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "paper", "--set", "simulation.t_end=0.05"],
        ["compare", "paper", "--set", "simulation.t_end=0.02"],
        ["modes", "steel", "--speeds", "0:100:3"],
        ["map", "shop-air", "--speeds", "60:60:1", "--pressures", "6e5:6e5:1", "--workers", "1"],
    ],
    ids=lambda argv: argv[0],
)
@pytest.mark.slow
def test_cli_runs_with_no_progress_and_draws_nothing(argv, tmp_path, capsys, monkeypatch) -> None:
    tty = _with_tty(monkeypatch)  # even on a terminal --no-progress draws nothing
    code, stdout, _ = run(capsys, *argv, "--out", str(tmp_path / "out"), "--no-progress")
    assert code == 0 and stdout.count("\n") >= 1
    assert tty.getvalue() == ""


@pytest.mark.parametrize(
    ("argv", "function"),
    [
        (["paper"], "paper"),
        (["flywheel", "shop-air", "--cs", "0.05"], "flywheel"),
        (["tank", "pneumobil"], "tank_run"),
    ],
    ids=["paper", "flywheel", "tank"],
)
def test_cli_hands_the_flag_to_the_api(argv, function, tmp_path, capsys, monkeypatch) -> None:
    """The slow commands, in-process with the study stubbed: --no-progress reaches the api."""
    seen: list[bool] = []

    class Stop(RuntimeError):
        pass

    def stub(*args: object, progress: bool = False, **kwargs: object) -> None:
        seen.append(progress)
        raise Stop("stubbed study")

    monkeypatch.setattr(api, function, stub)
    for extra, expected in (([], True), (["--no-progress"], False)):
        out = str(tmp_path / f"out{len(seen)}")
        code, _, stderr = run(capsys, *argv, "--out", out, *extra)
        assert code == 1 and "stubbed study" in stderr
        assert seen[-1] is expected
