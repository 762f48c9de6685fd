"""The commands strength, trade and materials, through rotcyl's command line."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from rotcyl.cli.main import main
from rotcyl.config.parameters import load_config
from rotcyl.studies.strength.study import strength

SETS = "docs/examples/strength-paper-sets.toml"  # no air drive: every revolution is quick


def run(capsys, name: str, *argv: str) -> tuple[int, str, str]:
    try:
        code = main([name, *argv])
    except SystemExit as exc:  # argparse refuses a flag: exit 2, its one line
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def _documented(folder: Path) -> None:
    manifest = json.loads((folder / "rotcyl.json").read_text(encoding="utf-8"))
    csvs = sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*.csv"))
    assert csvs and sorted(manifest["columns"]) == csvs
    for rel, doc in manifest["columns"].items():
        assert [c for c, d in doc.items() if d["meaning"] == "?"] == [], rel
        header = (folder / rel).read_text(encoding="utf-8").splitlines()[0].split(",")
        assert list(doc) == header


@pytest.mark.slow
def test_strength_writes_its_folder(tmp_path: Path, capsys) -> None:
    out = tmp_path / "s"
    code, text, err = run(capsys, "strength", SETS, "--out", str(out), "--speed", "60")
    assert code == 0, err
    assert text.startswith("strength at 60 rad/s (constant speed): weakest ") and text.count("\n") == 1
    for name in ("strength.csv", "stress_history.csv", "summary.json", "report.html",
                 "rotcyl.json", "config.toml", "figures/stress_histories.png"):
        assert (out / name).is_file(), name
    _documented(out)
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["speed_rad_s"] == 60.0 and summary["source"] == "constant_speed"
    # config.toml reproduces the study
    again = strength(load_config(out / "config.toml"), 60.0)
    assert again.margin == pytest.approx(summary["margin"], rel=1e-12)
    # an earlier output is replaced only with --overwrite
    code, _, err = run(capsys, "strength", SETS, "--out", str(out))
    assert code == 2 and "--overwrite" in err and err.count("\n") == 1
    code, _, err = run(capsys, "strength", SETS, "--out", str(out), "--overwrite", "--no-figures")
    assert code == 0, err
    assert not (out / "figures").exists()


@pytest.mark.parametrize(
    "extra, words",
    [
        (["--set", "parts.rod_diameter=-0.01"], "parts.rod_diameter = -0.01 is out of range"),
        (["--set", "parts.rod_material='pmma'"], "parts.rod_material = 'pmma' has no fatigue strength"),
        (["--set", "parts.block_bearing_dynamic_rating=0"], "parts.block_bearing_dynamic_rating = 0"),
        (["--pressures", "3e5:6e5:2"], "--pressures needs --speeds"),
        (["--speeds", "20:60:3", "--pressures", "3e5:6e5:2"], "pressures are invalid without [pneumatics]"),
        (["--speeds", "60:20:3"], "--speeds '60:20:3' is invalid"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path: Path, capsys, extra, words) -> None:
    out = tmp_path / "bad"
    code, text, err = run(capsys, "strength", SETS, "--out", str(out), *extra)
    assert code == 2
    assert words in err, err
    assert err.count("\n") == 1 and "Traceback" not in err and text == ""
    assert not out.exists()  # refused before anything was written


def test_a_config_without_parts_is_refused(tmp_path: Path, capsys) -> None:
    code, _, err = run(capsys, "strength", "paper", "--out", str(tmp_path / "p"))
    assert code == 2 and "needs a [parts] section" in err


def test_an_argument_out_of_range_is_refused_by_the_parser(capsys) -> None:
    code, _, err = run(capsys, "strength", SETS, "--out", "x", "--speed", "0")
    assert code == 2 and "--speed '0' is invalid" in err and err.count("\n") <= 2


@pytest.mark.slow
def test_envelope_over_speed_without_an_air_drive(tmp_path: Path, capsys) -> None:
    out = tmp_path / "e"
    code, text, err = run(capsys, "strength", SETS, "--out", str(out), "--speeds", "20:80:4",
                          "--margin", "10")
    assert code == 0, err
    assert text.startswith("strength envelope of 4 points")
    rows = (out / "envelope.csv").read_text(encoding="utf-8").splitlines()
    assert len(rows) == 5 and (out / "figures" / "envelope.png").is_file()
    _documented(out)
    cfg = load_config(SETS)
    for row in rows[1:]:
        cells = row.split(",")
        speed, factor = float(cells[0]), float(cells[4])
        assert factor == pytest.approx(strength(cfg, speed).margin, rel=1e-12)
        assert cells[7] == str(int(factor >= 10))


def test_trade_of_the_paper_sets(tmp_path: Path, capsys) -> None:
    out = tmp_path / "t"
    code, text, err = run(capsys, "trade", SETS, "--out", str(out), "--sets", "paper")
    assert code == 0, err
    assert text.startswith("trade of 3 options")
    _documented(out)
    rows = {r.split(",")[0]: r.split(",") for r in
            (out / "trade.csv").read_text(encoding="utf-8").splitlines()[1:]}
    # the friction of each set is the paper's (tribo-* presets): f_A -> guide, f_B -> pin
    assert [float(rows[s][4]) for s in ("steel", "prototype", "bronze")] == [0.04, 0.40, 0.10]
    assert [float(rows[s][5]) for s in ("steel", "prototype", "bronze")] == [0.08, 0.80, 0.10]
    assert (out / "figures" / "trade.png").is_file()
    code, _, err = run(capsys, "trade", SETS, "--out", str(tmp_path / "t2"), "--materials", "rod")
    assert code == 2 and "--materials 'rod' is invalid" in err


def test_materials_prints_and_writes_the_table(tmp_path: Path, capsys) -> None:
    code, text, _ = run(capsys, "materials")
    assert code == 0 and "steel-42CrMo4" in text and "14 materials" in text
    out = tmp_path / "m"
    code, text, err = run(capsys, "materials", "--out", str(out))
    assert code == 0, err
    _documented(out)
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    entry = summary["materials"]["aluminium-7075"]
    assert entry["endurance_limit"] == 159e6 and "5e8 cycles" in entry["sources"]["endurance_limit"]
    assert not (out / "config.toml").exists()
    assert math.isclose(summary["materials"]["steel-42CrMo4"]["fatigue_strength_pa"], 550e6)
