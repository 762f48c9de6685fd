"""The worked example's shipped records and the manual page stay true to the code."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import rotcyl
from rotcyl.cli.main import build_parser
from rotcyl.studies.identify.records import read_record

ROOT = Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "docs" / "examples"


def test_the_bench_records_read_as_the_manual_says() -> None:
    free = read_record(EXAMPLES / "identify" / "coastdown_free.csv")
    fly = read_record(EXAMPLES / "identify" / "coastdown_flywheel.csv")
    ind = read_record(EXAMPLES / "identify" / "indicator.csv")
    assert (free.kind, fly.kind, ind.kind) == ("coastdown", "coastdown", "indicator")
    assert free.overrides == {"load.output2_torque": 0.0, "mass.output2_inertia": 0.0}
    assert fly.overrides["mass.output2_inertia"] == 0.05
    assert free.x.size == 151 and ind.x.size == 72 and ind.speed == 100.0
    assert ind.channels[0].values.min() > 0.9e5  # gauge bar read as absolute pascals


@pytest.mark.slow
def test_the_free_coastdown_alone_is_refused_as_the_manual_shows() -> None:
    config = rotcyl.load_config(EXAMPLES / "identify-bench.toml")
    ident = rotcyl.identify(
        config,
        [EXAMPLES / "identify" / "coastdown_free.csv"],
        {"mass.block_inertia": None, "damping.block": None},
    )
    assert not ident.identifiable
    assert "correlation +0.9998" in ident.message  # the manual's +0.999896


def test_the_manual_names_every_option() -> None:
    parser = build_parser()._subparsers._group_actions[0].choices["identify"]
    flags = {s for a in parser._actions for s in a.option_strings if s.startswith("--")}
    flags.discard("--help")
    text = (ROOT / "docs" / "identify.md").read_text(encoding="utf-8")
    missing = sorted(f for f in flags if not re.search(re.escape(f) + r"\b", text))
    assert missing == []
