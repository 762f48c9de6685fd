"""Operating point: the steady running speed where the mean holding torque vanishes.

Oracles: the revolution integral of the loads by hand (damping and a constant load
torque through the kinematic speed ratio), and the free-running engine, whose mean
speed must approach the constant-speed balance as its speed fluctuation shrinks.
"""

from __future__ import annotations

import math

import pytest

from rotcyl.air.shop_air import shop_air
from rotcyl.coupled.cycle import cycle_metrics
from rotcyl.coupled.engine import PneumaticEngine
from rotcyl.coupled.run import simulate_pneumatic
from rotcyl.errors import StallError
from rotcyl.kinematics import body_rotations
from rotcyl.studies.map.operating import mechanical_work, running_speed

# A light flywheel and heavy block damping: the free run settles in a few tenths of a
# second (time constant J / (damping + torque-speed slope) ~ 0.1 s).
FAST = ["damping.block=0.05"]


def test_mechanical_work_by_hand() -> None:
    config, _ = shop_air(["mass.output2_inertia=0.002", *FAST])
    engine = PneumaticEngine(config)
    omega = 80.0
    # output 2 turns with the speed ratio the kinematics give (constant for this mechanism)
    ratio = float(body_rotations(0.3, 1.0, 0.0, config.transmission.gear_ratio)["output2"].rate)
    expected = 2.0 * math.pi * (config.damping.block * omega + config.load.output2_torque * ratio)
    assert mechanical_work(engine, omega) == pytest.approx(expected, rel=1e-12)


def _free_mean_speed(inertia: float, t_end: float) -> tuple[float, float, float]:
    config, _ = shop_air([f"mass.output2_inertia={inertia}", *FAST])
    engine = PneumaticEngine(config)
    op = running_speed(config, guess=80.0, engine=engine)
    started = config.model_copy(
        update={"initial": config.initial.model_copy(update={"omega_block": op.speed})}
    )
    run = simulate_pneumatic(
        started, t_end=t_end, engine=PneumaticEngine(started, rigid=engine.rigid)
    )
    last = cycle_metrics(run)
    return op.speed, last.omega_mean, last.speed_fluctuation


def test_free_run_settles_at_the_running_speed_in_proportion_to_cs() -> None:
    """|mean free speed - w*| / w* shrinks in proportion to Cs (a 4x flywheel halves Cs).

    First order: the drive torque depends on the speed, and the speed ripple is
    correlated with the angle, so the indicated work of a free revolution differs from
    the constant-speed one by a term linear in the ripple. Both runs have settled (the
    transient time constant is ~0.1-0.2 s; t_end is ten of them).
    """
    w1, free1, cs1 = _free_mean_speed(0.002, 1.0)
    w2, free2, cs2 = _free_mean_speed(0.0085, 1.6)
    err1, err2 = abs(free1 / w1 - 1.0), abs(free2 / w2 - 1.0)
    assert 0.02 < cs1 < 0.2 and cs2 < 0.6 * cs1
    # the shift is a small part of the ripple, and scales with it within a factor 1.5
    assert err1 < 0.1 * cs1 and err2 < 0.1 * cs2
    assert (cs1 / cs2) / 1.5 < err1 / err2 < 1.5 * (cs1 / cs2)


def test_stall_under_an_impossible_load_is_an_error() -> None:
    config, _ = shop_air(["load.output2_torque=40.0"])
    with pytest.raises(StallError, match="stalls under this load"):
        running_speed(config, guess=20.0)
