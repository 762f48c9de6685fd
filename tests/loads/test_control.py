"""The PI controller ([control]) on a plant with a closed form, and on the air engine.

The plant: a constant-inertia engine (massless piston unit and stone) with only block
damping b, under a constant load T_L, driven by the controller's torque u (actuator
"drive_torque", measure "block_speed"): J w' = u - b w - T_L. Started in steady state
(u0 = b w0 + T_L), a step of the set speed by D gives the error D e(t) of
:func:`rotcyl.loads.control.pi_step_error` (the closed form of J e'' + (b + K_p) e' + K_i e = 0,
e(0) = 1, e'(0) = -K_p / J), here computed by hand as well.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rotcyl
from rotcyl import ConfigError
from rotcyl.loads.control import pi_gains, pi_settling_time, pi_step_error

PLANT = (
    "damping.block=0.4",
    "load.output2_torque=1.0",
    "simulation.output_dt=0.002",
)


@pytest.fixture
def plant(constant_inertia: tuple[str, ...]) -> list[str]:
    """The constant-inertia engine (conftest.py) with block damping b = 0.4 and T_L = 1 N m."""
    return [*constant_inertia, *PLANT]


def _controlled(plant: list[str], kp: float, ki: float, extra: tuple[str, ...] = ()) -> list[str]:
    return [
        *plant,
        "control.actuator='drive_torque'",
        "control.measure='block_speed'",
        "control.steps=[[0, 20], [0.5, 25]]",
        f"control.proportional_gain={kp}",
        f"control.integral_gain={ki}",
        "control.actuator_min=-1000",
        "control.actuator_max=1000",
        f"control.actuator_bias={0.4 * 20.0 + 1.0}",  # steady at 20 rad/s: b w0 + T_L
        *extra,
    ]


def test_the_closed_form_of_the_step_error_is_the_hand_derived_one() -> None:
    j, b, kp, ki = 3.0, 0.4, 5.0, 2.0
    t = np.linspace(0.0, 5.0, 11)
    # J s^2 + (b + K_p) s + K_i: roots (-5.4 +- sqrt(5.4^2 - 24)) / 6, both real
    disc = math.sqrt(5.4**2 - 4 * 3.0 * 2.0)
    r1, r2 = (-5.4 + disc) / 6.0, (-5.4 - disc) / 6.0
    c2 = (-kp / j - r1) / (r2 - r1)
    hand = (1 - c2) * np.exp(r1 * t) + c2 * np.exp(r2 * t)
    assert np.allclose(pi_step_error(t, j, b, kp, ki), hand, rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("zeta", [1.0, 0.6])
@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
def test_pi_holds_a_speed_step_within_its_settling_time(
    zeta: float, kernel: str, plant: list[str], hand_inertia
) -> None:
    cfg0 = rotcyl.preset("paper", plant)
    j = hand_inertia(cfg0)
    kp, ki = pi_gains(j, 0.4, 8.0, zeta)
    settle = pi_settling_time(j, 0.4, kp, ki)
    cfg = rotcyl.preset(
        "paper",
        _controlled(
            plant, kp, ki, (f"simulation.t_end={0.5 + 3 * settle}", f"simulation.kernel='{kernel}'")
        ),
    )
    run = rotcyl.simulate(cfg)
    t, w = run.t, run["omega_block"]
    before = t < 0.5
    assert np.max(np.abs(w[before] - 20.0)) < 1e-9  # in steady state until the step
    after = t >= 0.5
    expected = 25.0 - 5.0 * pi_step_error(t[after] - 0.5, j, 0.4, kp, ki)
    assert np.max(np.abs(w[after] - expected)) < 1e-7
    settled = t >= 0.5 + settle
    assert np.max(np.abs(w[settled] - 25.0)) <= 0.02 * 5.0 + 1e-7
    assert abs(w[-1] - 25.0) < 1e-3 * 5.0  # no steady error: the integral takes the load
    assert np.allclose(run["set_omega_block"], np.where(before, 20.0, 25.0))
    assert run.summary["energy_balance_residual"] < 1e-9


def test_anti_windup_settles_the_integral_against_its_limit(plant: list[str], hand_inertia) -> None:
    cfg0 = rotcyl.preset("paper", plant)
    j = hand_inertia(cfg0)
    kp, ki = pi_gains(j, 0.4, 8.0, 1.0)
    b = 4.0  # J / b ~ 2 s: the saturated plant settles within the run
    u_max = b * 22.0 + 1.0  # enough for 22 rad/s only: the step to 25 saturates
    cfg = rotcyl.preset(
        "paper",
        _controlled(
            plant,
            kp,
            ki,
            (
                f"control.actuator_max={u_max}",
                "control.tracking_time=0.3",
                f"damping.block={b}",
                f"control.actuator_bias={b * 20.0 + 1.0}",
                "simulation.t_end=40",
                "simulation.output_dt=0.01",
            ),
        ),
    )
    run = rotcyl.simulate(cfg)
    assert np.max(run["actuator_drive_torque"]) <= u_max + 1e-12
    w_end = run["omega_block"][-1]
    assert math.isclose(w_end, 22.0, rel_tol=1e-6)  # u = u_max = b w + T_L
    # steady back-calculation: K_i e + (u - u_raw) / T_t = 0, so u_raw - u = K_i e T_t
    error = 25.0 - w_end
    excess = run["actuator_drive_torque_unclipped"][-1] - run["actuator_drive_torque"][-1]
    assert math.isclose(excess, ki * error * 0.3, rel_tol=1e-5)


def test_a_profile_file_in_km_per_hour_drives_the_vehicle(tmp_path, plant: list[str]) -> None:
    path = tmp_path / "cycle.csv"
    path.write_text("t [s],speed [km/h]\n0,21.6\n0.5,21.6\n1.0,25.2\n1.5,21.6\n")  # a closed cycle
    cfg = rotcyl.preset(
        "paper",
        [
            *plant,
            "vehicle.mass=50",
            "vehicle.wheel_radius=0.3",
            "vehicle.final_drive_ratio=1",
            "vehicle.rolling_resistance=0.01",
            "control.actuator='drive_torque'",
            f"control.profile_file='{path}'",
            "control.profile_repeat=true",
            "control.proportional_gain=1700",
            "control.integral_gain=17000",
            "control.actuator_min=-500",
            "control.actuator_max=500",
            "simulation.t_end=3.0",
            "initial.omega_block=20",
        ],
    )
    run = rotcyl.simulate(cfg)
    # the profile repeats every 1.5 s: at 2.0 s it is 0.5 s into it again (21.6 km/h = 6 m/s)
    k = int(np.argmin(np.abs(run.t - 2.0)))
    assert math.isclose(run["set_vehicle_speed"][k], 6.0, rel_tol=1e-12)
    # gains for w_n = 20 rad/s on this plant (m_e = m + J i^2 / r^2 = 142 kg): the error at a
    # corner of the ramps (an acceleration step of 2 m/s^2) stays below 2 / w_n = 0.1 m/s
    assert np.max(np.abs(run["vehicle_speed"] - run["set_vehicle_speed"])[run.t > 0.3]) < 0.1


@pytest.mark.parametrize("actuator", ["supply_pressure", "cutoff"])
@pytest.mark.slow
def test_air_engine_holds_a_block_speed_on_either_kernel(actuator: str) -> None:
    gains = {
        "supply_pressure": ("1.1e5", "5.5e5", "2e5", "6e5", "4e5"),
        "cutoff": ("0.08", "1.0", "1.0", "2.3", "1.6"),
    }[actuator]
    kp, ki, low, high, bias = gains
    base = [
        "initial.omega_block=200",
        "simulation.t_end=1.5",
        "simulation.output_dt=0.002",
        f"control.actuator='{actuator}'",
        "control.measure='block_speed'",
        "control.speed=200",
        f"control.proportional_gain={kp}",
        f"control.integral_gain={ki}",
        f"control.actuator_min={low}",
        f"control.actuator_max={high}",
        f"control.actuator_bias={bias}",
    ]
    runs = [
        rotcyl.simulate(rotcyl.preset("shop-air", [*base, f"simulation.kernel='{k}'"]))
        for k in ("numpy", "compiled")
    ]
    for run in runs:
        late = run.t > 1.2
        assert np.max(np.abs(run["omega_block"][late] - 200.0)) < 1.0  # a revolution's ripple
        assert run.summary["energy_balance_residual"] < 1e-5
    name = f"actuator_{actuator}"
    assert np.allclose(runs[0][name], runs[1][name], rtol=1e-4)


@pytest.mark.parametrize(
    ("overrides", "match"),
    [
        (["control.speed=5", "control.steps=[[0, 5]]"], r"^control: both speed and steps given"),
        ([], r"^control: no profile given"),
        (["control.speed=5", "control.actuator_min=10"], r"^control\.actuator_min = 10"),
        (
            ["control.speed=5", "control.measure='block_speed'", "control.actuator='cutoff'"],
            r"^control\.actuator = 'cutoff' needs a \[pneumatics\]",
        ),
        (["control.speed=5"], r"^control\.measure = 'vehicle_speed' needs a \[vehicle\]"),
        (["control.steps=[[1, 5], [0, 6]]"], r"^control\.steps times .* do not increase"),
    ],
)
def test_bad_control_input_is_one_line_naming_the_key(overrides: list[str], match: str) -> None:
    base = [
        "control.actuator='drive_torque'",
        "control.proportional_gain=1",
        "control.integral_gain=1",
        "control.actuator_min=0",
        "control.actuator_max=5",
    ]
    with pytest.raises(ConfigError, match=match) as exc:
        rotcyl.preset("paper", [*base, *overrides])
    assert "\n" not in str(exc.value)


def test_actuator_limits_are_checked_against_the_drive() -> None:
    base = [
        "control.actuator='supply_pressure'",
        "control.measure='block_speed'",
        "control.speed=100",
        "control.proportional_gain=1",
        "control.integral_gain=1",
    ]
    with pytest.raises(
        ConfigError,
        match=r"^control\.actuator_max = 700000.0 is invalid .* pneumatics\.supply_pressure",
    ):
        rotcyl.preset("shop-air", [*base, "control.actuator_min=2e5", "control.actuator_max=7e5"])
    with pytest.raises(ConfigError, match=r"^control\.actuator_min = 50000.0 is invalid"):
        rotcyl.preset("shop-air", [*base, "control.actuator_min=5e4", "control.actuator_max=5e5"])
    cut = [
        "control.actuator='cutoff'",
        "control.measure='block_speed'",
        "control.speed=100",
        "control.proportional_gain=1",
        "control.integral_gain=1",
        "control.actuator_min=0.5",
    ]
    with pytest.raises(
        ConfigError, match=r"^control\.actuator_max = 4\.0 is invalid as pneumatics\.admission_end"
    ):
        rotcyl.preset("shop-air", [*cut, "control.actuator_max=4.0"])
