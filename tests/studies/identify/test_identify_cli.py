"""``rotcyl identify`` on the command line: the API's files, one-line errors, clean interrupts."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import rotcyl
from identify_helpers import FLYWHEEL, coastdown_csv
from rotcyl.cli.main import main


def run_cli(*argv: str) -> int:
    try:
        return main(["identify", *argv])
    except SystemExit as exc:  # argparse refuses a flag: exit 2, its one line
        return int(exc.code or 0)


@pytest.fixture(scope="module")
def bench(tmp_path_factory, truth):
    folder = tmp_path_factory.mktemp("bench")
    config = folder / "engine.toml"
    config.write_text(
        'preset = "paper"\n[simulation]\nt_end = 6.0\noutput_dt = 0.05\n'
        "[damping]\nblock = 1.4\n[load]\noutput2_torque = 2.0\n[mass]\nblock_inertia = 1.3\n",
        encoding="utf-8",
    )
    free = coastdown_csv(folder / "free.csv", truth, noise=0.01, seed=5)
    fly = coastdown_csv(folder / "fly.csv", truth, FLYWHEEL, noise=0.01, seed=6)
    return folder, config, free, fly


@pytest.mark.slow
def test_cli_and_api_write_identical_fit_csv(bench, tmp_path, capsys) -> None:
    folder, config, free, fly = bench
    out = tmp_path / "cli"
    code = run_cli(
        str(config),
        "--record",
        str(free),
        "--record",
        f"{fly}:mass.output2_inertia=10.0,name=fly",
        "--fit",
        "mass.block_inertia=0.1:10",
        "--fit",
        "damping.block",
        "--profile",
        "damping.block",
        "--out",
        str(out),
        "--no-progress",
    )
    printed = capsys.readouterr()
    assert code == 0, printed.err
    assert "identify: 4 parameters from 2 records" in printed.out
    ident = rotcyl.identify(
        rotcyl.load_config(config),
        [free, (fly, {"mass.output2_inertia": 10.0, "name": "fly"})],
        {"mass.block_inertia": (0.1, 10.0), "damping.block": None},
        profile="damping.block",
    )
    api_out = ident.save(tmp_path / "api")
    assert (out / "fit.csv").read_bytes() == (api_out / "fit.csv").read_bytes()
    names = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert {
        "fit.csv",
        "identified.toml",
        "residuals_free.csv",
        "residuals_fly.csv",
        "profile.csv",
        "summary.json",
        "report.html",
        "rotcyl.json",
        "config.toml",
        "figures/fit_free.png",
        "figures/correlation.png",
        "figures/profile.png",
    } <= names
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    for key in (
        "cost",
        "residual_rms",
        "condition_number",
        "correlation",
        "iterations",
        "evaluations",
        "wall_time_s",
        "findings",
        "profile",
    ):
        assert key in summary
    manifest = json.loads((out / "rotcyl.json").read_text(encoding="utf-8"))
    for rel, doc in manifest["columns"].items():
        assert all(d["meaning"] != "?" for d in doc.values()), rel


def test_identified_toml_runs_with_rotcyl_simulate(bench, tmp_path, capsys) -> None:
    from rotcyl.cli.main import main

    folder, config, free, _ = bench
    out = tmp_path / "fit"
    assert (
        run_cli(
            str(config),
            "--record",
            f"{free}:initial.omega_block=20",
            "--fit",
            "damping.block",
            "--out",
            str(out),
            "--no-figures",
            "--no-progress",
        )
        == 0
    )
    assert not list(out.rglob("*.png"))
    capsys.readouterr()
    assert (
        main(
            [
                "simulate",
                str(out / "identified.toml"),
                "--out",
                str(tmp_path / "run"),
                "--no-figures",
            ]
        )
        == 0
    )
    fitted = float(
        next(
            line
            for line in (out / "fit.csv").read_text().splitlines()
            if line.startswith("damping.block")
        ).split(",")[3]
    )
    assert rotcyl.load_config(out / "identified.toml").damping.block == fitted


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (
            ["--fit", "damping.block=abc"],
            "--fit 'damping.block=abc' is invalid: allowed is KEY or KEY=LO:HI",
        ),
        (
            ["--fit", "damping.blok"],
            "--fit 'damping.blok' is not a config key; did you mean 'damping.block'?",
        ),
        (
            ["--fit", "damping.block", "--profile", "mass.block_inertia"],
            "--profile 'mass.block_inertia' is invalid",
        ),
        (
            ["--fit", "damping.block=-1:1"],
            "--fit ['damping.block'] = (-1, 1) is outside the valid range",
        ),
    ],
)
def test_bad_arguments_exit_2_in_one_line(bench, tmp_path, capsys, extra, needle) -> None:
    folder, config, free, _ = bench
    out = tmp_path / "out"
    code = run_cli(str(config), "--record", str(free), *extra, "--out", str(out), "--no-progress")
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and needle in err, err
    assert "Traceback" not in err and not out.exists()


def test_a_bad_record_exits_2_in_one_line(bench, tmp_path, capsys) -> None:
    folder, config, _, _ = bench
    bad = tmp_path / "bad.csv"
    bad.write_text(
        '# [record]\n# kind = "coastdown"\nt,omega [rpm]\n0,100\n1,90\n', encoding="utf-8"
    )
    code = run_cli(
        str(config),
        "--record",
        str(bad),
        "--fit",
        "damping.block",
        "--out",
        str(tmp_path / "out"),
        "--no-progress",
    )
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "column 't' states no unit" in err, err


def test_an_interrupt_leaves_nothing_half_written(bench, tmp_path, capsys, monkeypatch) -> None:
    """Ctrl-C after fit.csv is written: exit 130, and neither the folder nor a temporary."""
    from rotcyl.studies.identify import files

    write = files.write_identification

    def interrupted(ident, folder: Path, figures: bool = True) -> None:
        (folder / "fit.csv").write_text("half", encoding="utf-8")
        raise KeyboardInterrupt

    monkeypatch.setattr(files, "write_identification", interrupted)
    folder, config, free, _ = bench
    out = tmp_path / "deep" / "out"
    code = run_cli(
        str(config),
        "--record",
        f"{free}:initial.omega_block=20",
        "--fit",
        "damping.block",
        "--out",
        str(out),
        "--no-progress",
    )
    assert code == 130 and "interrupted by SIGINT" in capsys.readouterr().err
    assert not out.exists() and not (tmp_path / "deep").exists()
    assert write is not files.write_identification
    assert list(tmp_path.iterdir()) == []


def test_a_foreign_output_folder_is_refused(bench, tmp_path, capsys) -> None:
    folder, config, free, _ = bench
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep", encoding="utf-8")
    code = run_cli(str(config), "--record", str(free), "--fit", "damping.block", "--out", str(out))
    err = capsys.readouterr().err
    assert code == 2 and "--out" in err and err.count("\n") == 1
    assert (out / "notes.txt").read_text(encoding="utf-8") == "keep"
