"""The command line: runs, one-line errors with exit code 2, nothing half-written."""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib

import numpy as np
import pytest

from helpers import run, write_config
from rotcyl.cli import main
from rotcyl.config.parameters import build_config
from rotcyl.output.writers import read_timeseries
from rotcyl.results import BASE_COLUMNS


@pytest.mark.slow
def test_simulate_writes_the_contract(tmp_path, capsys):
    cfg = write_config(
        tmp_path,
        'preset = "paper"\n[geometry]\npiston_com_offset = 0.01\n[simulation]\nt_end = 0.5\n',
    )
    code, out, _ = run(
        capsys,
        "simulate",
        str(cfg),
        "--out",
        str(tmp_path / "run"),
        "--set",
        "initial.omega_block=30",
    )
    assert code == 0, out
    ts = read_timeseries(tmp_path / "run" / "timeseries.csv")
    assert list(ts)[: len(BASE_COLUMNS)] == list(BASE_COLUMNS)
    assert ts["omega_block"][0] == 30.0
    assert len(ts["t"]) == 501
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["model"] == "rigid"
    assert summary["parameters"]["initial"]["omega_block"] == 30.0
    assert summary["energy_balance_residual"] < 1e-9
    assert summary["constraint_residual"] == 0.0
    sig = summary["signals"]["omega_crank"]
    assert sig["mean"] == pytest.approx(2 * summary["signals"]["omega_block"]["mean"], rel=1e-12)
    assert set(sig) == {"mean", "min", "max", "amplitude", "frequency_hz"}
    # the block speed ripples once per revolution (offset): f = mean speed / 2 pi
    f = summary["signals"]["omega_block"]["frequency_hz"]
    assert f == pytest.approx(summary["signals"]["omega_block"]["mean"] / (2 * np.pi), rel=0.02)
    for fig in ("block_speed", "piston_velocity", "output_speeds", "switchboard", "energy"):
        assert (tmp_path / "run" / "figures" / f"{fig}.png").is_file()


@pytest.mark.slow
def test_simulate_mbs_model(tmp_path, capsys):
    cfg = write_config(tmp_path, 'preset = "paper"\n[simulation]\nt_end = 0.2\nmodel = "mbs"\n')
    code, _, _ = run(capsys, "simulate", str(cfg), "--out", str(tmp_path / "m"))
    assert code == 0
    summary = json.loads((tmp_path / "m" / "summary.json").read_text())
    assert summary["model"] == "mbs" and summary["constraint_residual"] < 1e-9
    assert "force_O_x" in read_timeseries(tmp_path / "m" / "timeseries.csv")


@pytest.mark.parametrize(
    ("text", "sets", "needle"),
    [
        ('preset = "paper"\n[geometry]\nstrok = 0.1\n', [], "did you mean 'geometry.stroke'"),
        (
            'preset = "paper"\n[geometry]\nstroke = -0.1\n',
            [],
            "geometry.stroke = -0.1 is out of range",
        ),
        ('preset = "paper"\n', ["transmission.gear_ratio=0"], "transmission.gear_ratio"),
        ('preset = "paper"\n', ["simulation.t_end=nan"], "simulation.t_end"),
        ('preset = "paper"\n[mass]\npiston_mass = "heavy"\n', [], "wrong type"),
        ('preset = "paper"\n[geometry\n', [], "not valid TOML"),
    ],
)
def test_bad_config_exit_2_one_line_nothing_written(tmp_path, capsys, text, sets, needle):
    cfg = write_config(tmp_path, text)
    out_dir = tmp_path / "out"
    args = ["simulate", str(cfg), "--out", str(out_dir)]
    for s in sets:
        args += ["--set", s]
    code, _, err = run(capsys, *args)
    assert code == 2
    assert needle in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not out_dir.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


def test_unwritable_out_dir(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("")
    cfg = write_config(tmp_path, 'preset = "paper"\n[simulation]\nt_end = 0.1\n')
    for cmd in (["simulate", str(cfg)], ["paper"]):
        code, _, err = run(capsys, *cmd, "--out", str(blocker / "out"))
        assert code == 2 and "--out" in err and err.count("\n") == 1
    assert blocker.read_text() == ""


def test_bad_arguments_exit_2_one_line(capsys):
    with pytest.raises(SystemExit) as info:
        main(["simulate"])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err or "config" in err
    with pytest.raises(SystemExit) as info:
        main(["frobnicate"])
    assert info.value.code == 2
    code, _, err = run(capsys, "show-config", "nope")
    assert code == 2 and "paper" in err


def test_console_script_exit_code_and_no_traceback(tmp_path):
    cfg = write_config(tmp_path, 'preset = "paper"\n[damping]\nblock = -1\n')
    proc = subprocess.run(
        [sys.executable, "-m", "rotcyl.cli", "simulate", str(cfg), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip().startswith("rotcyl: error: damping.block")
    assert "Traceback" not in proc.stderr


@pytest.mark.slow
def test_paper_command(tmp_path, capsys):
    code, out, _ = run(capsys, "paper", "--out", str(tmp_path / "paper"))
    assert code == 0
    for name in ("report.md", "summary.json", "figures/block_speed.png", "figures/switchboard.png"):
        assert (tmp_path / "paper" / name).is_file(), name
    assert [p.name for p in tmp_path.iterdir()] == ["paper"]


def test_derive_prints_the_equation(capsys):
    code, out, _ = run(capsys, "derive")
    assert code == 0
    assert "equation of motion" in out and "phi''" in out and "J = " in out
    code, out, _ = run(capsys, "derive", "--latex")
    assert code == 0 and "\\ddot{\\varphi}" in out


def test_presets_and_show_config_round_trip(capsys):
    code, out, _ = run(capsys, "presets")
    assert code == 0 and out.startswith("paper")
    code, out, _ = run(capsys, "show-config", "paper")
    assert code == 0
    assert build_config(tomllib.loads(out)).initial.omega_block == 20.0


@pytest.mark.slow
def test_compare_command(tmp_path, capsys):
    cfg = write_config(
        tmp_path,
        'preset = "paper"\n[geometry]\npiston_com_offset = 0.01\n[simulation]\nt_end = 0.2\n',
    )
    code, out, _ = run(capsys, "compare", str(cfg), "--out", str(tmp_path / "cmp"))
    assert code == 0, out
    doc = json.loads((tmp_path / "cmp" / "comparison.json").read_text())
    assert doc["signals"]["omega_block"]["max_relative_difference"] <= 1e-6
    assert (tmp_path / "cmp" / "comparison.md").is_file()
    code, _, err = run(
        capsys, "compare", str(cfg), "--out", str(tmp_path / "c2"), "--set", "mass.crank_inertia=-1"
    )
    assert code == 2 and "mass.crank_inertia" in err and not (tmp_path / "c2").exists()


def test_version_flag(capsys):
    from rotcyl.output.writers import version

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"rotcyl {version()}"


@pytest.mark.slow
def test_simulate_takes_a_preset_name(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = main(["simulate", "paper", "--out", "run", "--set", "simulation.t_end=0.05"])
    assert code == 0, capsys.readouterr().err
    text = (tmp_path / "run" / "config.toml").read_text(encoding="utf-8")
    assert "from preset 'paper'" in text and "t_end = 0.05" in text
