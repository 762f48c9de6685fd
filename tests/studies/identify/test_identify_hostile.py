"""A record's numeric options ([record] table, ``--record FILE:key=value``) take the one
number guard: a boolean, a quoted number or an infinity is refused in one line, never
read as 1.0, 1e-3 or an infinite speed."""

from __future__ import annotations

import pytest

from rotcyl.errors import ConfigError
from rotcyl.studies.identify.records import read_record

COASTDOWN = "time [s],n [rpm]\n0,1200\n0.5,1100\n1.0,1010\n"
INDICATOR = "angle [deg],p [bar]\n" + "".join(f"{36 * i},{2 + 0.1 * i}\n" for i in range(10))


@pytest.mark.parametrize("sigma", ["true", '"2.0"', "inf", "nan", "[1.0]", "1" + "0" * 400])
def test_a_sigma_that_is_no_number_is_one_line(tmp_path, sigma: str) -> None:
    path = tmp_path / "coast.csv"
    path.write_text(f'# [record]\n# kind = "coastdown"\n# sigma = {sigma}\n{COASTDOWN}')
    with pytest.raises(ConfigError) as raised:
        read_record(path)
    message = str(raised.value)
    assert "sigma" in message and "coast.csv" in message and "\n" not in message, message


@pytest.mark.parametrize("speed", ["true", '"100"', "inf", "nan", "-5.0", "1" + "0" * 400])
def test_an_indicator_speed_that_is_no_number_is_one_line(tmp_path, speed: str) -> None:
    path = tmp_path / "ind.csv"
    path.write_text(f'# [record]\n# kind = "indicator"\n# speed = {speed}\n{INDICATOR}')
    with pytest.raises(ConfigError, match=r"speed = .* is invalid"):
        read_record(path)
