"""Air-path elements too fast for a lumped model are refused at the config, in one line.

Oracles: the filling time constant of a line of volume V behind a sonic conductance C at
the supply pressure p_s, tau = V / (C p_s) (ISO 6358, isothermal filling), and a lumped
wall's C/G, both by hand; the refusal names both keys. Issue 21 items 7 and 17: an
exhaust line of 1e-300 m^3 ran for minutes with overflow warnings, a wall of 1e-300 J/K
failed with two scipy warnings and "Unexpected istate in LSODA", naming no key.
"""

from __future__ import annotations

import time
import warnings

import pytest

import rotcyl
from rotcyl.config.air_path import MIN_LINE_TIME, MIN_WALL_TIME

P_S = rotcyl.preset("shop-air").pneumatics.supply_pressure


@pytest.mark.parametrize(
    ("volume", "conductance"),
    [("exhaust_volume", "muffler_conductance"), ("supply_volume", "supply_line_conductance")],
)
def test_a_line_filling_faster_than_a_microsecond_is_refused(volume: str, conductance: str) -> None:
    c = 1.0e-7
    at_limit = MIN_LINE_TIME * c * P_S * 1.001  # tau just above the limit: accepted
    cfg = rotcyl.preset("shop-air", [f"lines.{volume}={at_limit!r}", f"lines.{conductance}={c!r}"])
    assert getattr(cfg.lines, volume) == at_limit
    for v, cond in ((at_limit / 1.01, c), (1e-300, 1.0), (1e-3, 1.0)):
        start = time.monotonic()
        with pytest.raises(rotcyl.ConfigError) as raised:
            rotcyl.preset("shop-air", [f"lines.{volume}={v!r}", f"lines.{conductance}={cond!r}"])
        assert time.monotonic() - start < 5.0
        text = str(raised.value)
        assert f"lines.{volume}" in text and f"lines.{conductance}" in text and "\n" not in text
        tau = v / (cond * P_S)
        assert f"{tau:.2g} s" in text


def test_realistic_lines_are_accepted() -> None:
    """A 3/8-inch hose and a sintered silencer (docs/examples/shop-air-losses.toml)."""
    cfg = rotcyl.preset(
        "shop-air",
        ["lines.exhaust_volume=5e-5", "lines.muffler_conductance=1.2e-7",
         "lines.supply_volume=1e-4", "lines.supply_line_conductance=4e-8"],
    )
    assert cfg.lines.exhaust_volume / (cfg.lines.muffler_conductance * P_S) > 100 * MIN_LINE_TIME


def test_a_lumped_wall_too_light_or_too_fast_is_refused() -> None:
    lumped = 'heat.wall="lumped"'
    with pytest.raises(rotcyl.ConfigError, match=r"heat.wall_heat_capacity = 1e-300 is out of range"):
        rotcyl.preset("shop-air", [lumped, "heat.wall_heat_capacity=1e-300", "heat.wall_conductance=1e9"])
    with pytest.raises(rotcyl.ConfigError) as raised:
        rotcyl.preset("shop-air", [lumped, "heat.wall_heat_capacity=1e-2", "heat.wall_conductance=1e9"])
    text = str(raised.value)
    assert "heat.wall_heat_capacity" in text and "heat.wall_conductance" in text and "1e-11 s" in text
    c, g = 5.0, 0.5
    assert c / g > MIN_WALL_TIME
    cfg = rotcyl.preset("shop-air", [lumped, f"heat.wall_heat_capacity={c}", f"heat.wall_conductance={g}"])
    assert cfg.heat.wall_heat_capacity == c


def test_solver_warnings_go_into_the_failure_line() -> None:
    """A failed solve names the first warning the solver gave, and none is printed."""
    from rotcyl.rigid.solve import quiet_solver, warned

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # anything escaping the block would raise here
        with quiet_solver() as caught:
            warnings.warn("lsoda: Repeated convergence failures\n (perhaps bad Jacobian)", UserWarning, stacklevel=1)
            import numpy as np

            np.float64(1e308) * 10.0  # an overflow, silenced
    assert warned(caught) == "; the solver warned: lsoda: Repeated convergence failures (perhaps bad Jacobian)"
    assert warned([]) == ""
