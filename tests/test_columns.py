"""The column registry: SI units and meanings (the files of every command are checked
against it in tests/output/test_every_output.py)."""

from __future__ import annotations

import pytest

from rotcyl.columns import column_info, columns_document

# Every CSV file of every command against the registry: tests/output/test_every_output.py.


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
