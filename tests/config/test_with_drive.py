"""One config object carries the drive (issue 10): ``EngineConfig.with_drive`` and the
functions that read ``config.pneumatics`` / ``config.tank`` instead of a second argument.

Before, the drive travelled beside the config (``PneumaticEngine(config, pneumatics,
tank)``, ``steady_cycle(config, pneumatics, omega)``, ...), safe only if the two agreed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotcyl import ConfigError, preset_config
from rotcyl.config.air import Tank
from rotcyl.coupled.engine import PneumaticEngine
from rotcyl.coupled.run import simulate_pneumatic
from rotcyl.studies.starting.study import static_torque
from rotcyl.studies.tank.run import tank_full


def test_with_drive_is_the_config_with_that_drive_and_no_tank_by_default() -> None:
    tanked = preset_config("pneumobil")
    assert tanked.tank is not None
    assert tanked.with_drive(tanked.pneumatics, tanked.tank) == tanked
    plain = tanked.with_drive(tanked.pneumatics)
    assert plain.tank is None and plain.pneumatics == tanked.pneumatics
    assert plain.geometry is tanked.geometry  # the other sections carried over
    assert tanked.constant_supply() == plain
    shop = preset_config("shop-air")
    assert shop.constant_supply() is shop


def test_with_drive_validates_the_drive_and_the_whole_config() -> None:
    shop = preset_config("shop-air")
    pn = shop.pneumatics
    # model_copy(update=...) skips the field checks; with_drive runs them again
    bad = pn.model_copy(update={"supply_pressure": -1.0})
    with pytest.raises(ConfigError, match=r"^pneumatics\.supply_pressure = -1\.0 "):
        shop.with_drive(bad)
    # the model's own check: a tank regulated above the supply's ambient, fed by the drive
    tank = Tank(volume=1e-3, initial_pressure=1e6, regulator_pressure=6e5, minimum_pressure=6e5)
    low = pn.model_copy(update={"ambient_pressure": 7e5, "supply_pressure": 8e5})
    with pytest.raises(ConfigError, match="tank"):
        shop.with_drive(low, tank)
    mbs = preset_config("paper", ["simulation.model=mbs"])
    with pytest.raises(ConfigError, match=r"mbs.*\[pneumatics\]"):
        mbs.with_drive(pn)


def test_without_pneumatics_each_function_names_the_section() -> None:
    paper = preset_config("paper")
    for call in (
        lambda: PneumaticEngine(paper),
        lambda: simulate_pneumatic(paper),
        lambda: static_torque(paper, [0.5]),
    ):
        with pytest.raises(ConfigError, match=r"needs a \[pneumatics\] section"):
            call()
    with pytest.raises(ConfigError, match=r"tank_full\(\) needs a \[tank\] section"):
        tank_full(preset_config("shop-air"))


def test_the_old_second_argument_is_refused() -> None:
    shop = preset_config("shop-air")
    with pytest.raises(TypeError):
        PneumaticEngine(shop, shop.pneumatics)  # type: ignore[misc]


def test_the_drive_read_is_the_configs() -> None:
    """static_torque on a config whose drive supplies 8 bar = the 8 bar override."""
    shop = preset_config("shop-air")
    phi = np.linspace(0.1, 2.0 * math.pi - 0.1, 9)
    eight = shop.with_drive(shop.pneumatics.model_copy(update={"supply_pressure": 8e5}))
    direct = static_torque(shop, phi, supply_pressure=8e5)
    via = static_torque(eight, phi)
    np.testing.assert_array_equal(via["torque"], direct["torque"])
    assert not np.array_equal(static_torque(shop, phi)["torque"], direct["torque"])
