"""Every column of every CSV file rotcyl writes has a unit and a meaning in rotcyl.json."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from helpers import run
from rotcyl.columns import column_info, columns_document

COMMANDS = {
    "simulate": ["simulate", "paper", "--set", "simulation.t_end=0.05"],
    "simulate-mbs": ["simulate", "paper", "--set", "simulation.t_end=0.02", "--set", "simulation.model=mbs"],
    "simulate-elastic": ["simulate", "steel", "--set", "simulation.t_end=0.01"],
    "simulate-air": ["simulate", "shop-air", "--set", "simulation.t_end=0.05"],
    "simulate-air-elastic": [
        "simulate", "shop-air", "--set", "simulation.t_end=0.002",
        "--set", "simulation.model=elastic", "--set", "stiffness.rod=1e7",
    ],
    "simulate-air-path": [
        "simulate", "docs/examples/shop-air-losses.toml", "--set", "simulation.t_end=0.02",
        "--set", "heat.wall='lumped'", "--set", "heat.wall_heat_capacity=5",
    ],
    "starting-torque": ["starting-torque", "shop-air", "--points", "16"],
    "balance": ["balance", "paper", "--set", "simulation.t_end=0.35"],
    "modes": ["modes", "steel", "--speeds", "0:100:3"],
    "map": ["map", "shop-air", "--speeds", "60:60:1", "--pressures", "6e5:6e5:1", "--workers", "1"],
}


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_csv_column_is_documented(name: str, tmp_path: Path, capsys) -> None:
    out = tmp_path / "out"
    code, _, err = run(capsys, *COMMANDS[name], "--out", str(out))
    assert code == 0, err
    manifest = json.loads((out / "rotcyl.json").read_text(encoding="utf-8"))
    csvs = sorted(p.relative_to(out).as_posix() for p in out.rglob("*.csv"))
    assert csvs and sorted(manifest["columns"]) == csvs
    for rel in csvs:
        header = (out / rel).read_text(encoding="utf-8").splitlines()[0].split(",")
        doc = manifest["columns"][rel]
        assert list(doc) == header
        unknown = [c for c, d in doc.items() if d["meaning"] == "?"]
        assert unknown == [], f"{rel}: undocumented columns {unknown}"


def test_time_series_units_follow_si() -> None:
    assert column_info("p2").unit == "Pa"
    assert column_info("mdot_exhaust1").unit == "kg/s"
    assert column_info("force_pinB_z").unit == "N"
    assert column_info("no_such_column") is None
    with pytest.raises(KeyError, match="no_such_column"):
        columns_document(["t", "no_such_column"])


def test_api_run_units_cover_every_column() -> None:
    import rotcyl

    run_ = rotcyl.simulate(rotcyl.preset("shop-air", ["simulation.t_end=0.05"]))
    assert all(run_.units[c] for c in run_.column_names)
    frame = run_.to_pandas()
    assert frame.attrs["units"]["p1"] == "Pa" and frame.index.name == "t"
    assert list(frame.columns) == run_.column_names[1:]
