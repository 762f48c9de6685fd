"""``--no-figures`` / ``save(..., figures=False)``: no .png, every other data file the same.

A folder written without figures is compared with one written with them from the same
result (the API) or the same command (the CLI): every CSV file byte for byte, every JSON
document equal once its wall times are set aside (they are measured, not computed), and
report.html still written and saying that the figures were not drawn.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

import rotcyl
from helpers import run
from rotcyl.config.parameters import preset_config
from rotcyl.output.folder import MANIFEST_NAME, NO_FIGURES

#: The files whose content is provenance of the writing (times, hashes), not a result.
PROVENANCE = {MANIFEST_NAME, "report.html"}


def _without_wall_times(doc: Any) -> Any:
    if isinstance(doc, dict):
        return {k: _without_wall_times(v) for k, v in doc.items() if "wall_time" not in k}
    if isinstance(doc, list):
        return [_without_wall_times(v) for v in doc]
    return doc


def _files(folder: Path) -> dict[str, Path]:
    return {p.relative_to(folder).as_posix(): p for p in folder.rglob("*") if p.is_file()}


def _assert_same_data(drawn: Path, bare: Path) -> None:
    """``bare`` holds every file of ``drawn`` except its figures, with the same data."""
    with_figures, without = _files(drawn), _files(bare)
    pngs = {rel for rel in with_figures if rel.endswith(".png")}
    assert pngs, "the reference folder should have figures"
    assert not [rel for rel in without if rel.endswith(".png")]
    assert not (bare / "figures").exists()
    assert set(without) == set(with_figures) - pngs
    for rel, path in without.items():
        if rel in PROVENANCE:
            continue
        other = with_figures[rel]
        if rel.endswith(".json"):
            a = json.loads(other.read_text(encoding="utf-8"))
            b = json.loads(path.read_text(encoding="utf-8"))
            assert _without_wall_times(b) == _without_wall_times(a), rel
        else:
            assert path.read_bytes() == other.read_bytes(), rel
    report = (bare / "report.html").read_text(encoding="utf-8")
    assert "id='no-figures'" in report and "Figures were not drawn" in report
    assert "id='no-figures'" not in (drawn / "report.html").read_text(encoding="utf-8")
    manifest = json.loads((bare / MANIFEST_NAME).read_text(encoding="utf-8"))
    assert manifest["figures"] == NO_FIGURES
    assert "figures" not in json.loads((drawn / MANIFEST_NAME).read_text(encoding="utf-8"))


@pytest.mark.slow
def test_api_run_save_without_figures(tmp_path):
    result = rotcyl.simulate(preset_config("paper", ["simulation.t_end=0.2"]))
    result.save(tmp_path / "drawn")
    result.save(tmp_path / "bare", figures=False)
    _assert_same_data(tmp_path / "drawn", tmp_path / "bare")


def test_api_study_save_without_figures(tmp_path):
    study = rotcyl.losses(preset_config("tribo-steel"), points=90)
    study.save(tmp_path / "drawn")
    study.save(tmp_path / "bare", figures=False)
    _assert_same_data(tmp_path / "drawn", tmp_path / "bare")


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "paper", "--set", "simulation.t_end=0.2"],
        ["losses", "tribo-steel", "--points", "90"],
        ["starting-torque", "shop-air", "--points", "72"],
        ["slider-crank", "paper", "--points", "72"],
    ],
    ids=lambda argv: argv[0],
)
@pytest.mark.slow
def test_cli_no_figures(tmp_path, capsys, argv):
    code, out, err = run(capsys, *argv, "--out", str(tmp_path / "drawn"))
    assert code == 0, err
    code, out, err = run(capsys, *argv, "--out", str(tmp_path / "bare"), "--no-figures")
    assert code == 0, err
    _assert_same_data(tmp_path / "drawn", tmp_path / "bare")


def test_animate_does_not_offer_no_figures(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        run(capsys, "animate", "paper", "--out", str(tmp_path / "a.gif"), "--no-figures")
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--no-figures" in err
    assert not (tmp_path / "a.gif").exists()
