"""The vehicle on output 2 ([vehicle]) against the road-load closed forms.

A constant-inertia engine (massless piston unit and stone, no damping; J summed by hand)
drives, or is driven by, the vehicle through a final drive of ratio i and efficiency eta.
With a = dw_2/dt, J_m = m r^2 / i^2 and R = F_road r / i, the block obeys
(J + J_dt + kappa J_m) a = Q - kappa R, kappa = 1/eta while the engine drives, eta while
the wheels drive it. Hand-derived cases:

* on a grade at constant speed, the drive torque that holds it is R / eta, and the
  traction force equals C_rr m g cos(theta) + m g sin(theta) + rho C_d A v^2 / 2;
* coasting (no torque on the engine), the final drive carries W = R (J + J_dt) /
  (J + J_dt + kappa J_m) > 0 to the wheels: the engine's own inertia pushes the vehicle,
  so kappa = 1/eta. On rolling resistance alone (v >> the regularising speed) the
  deceleration is constant: v(t) = v0 - C_rr m g kappa (r/i)^2 / (J + J_dt + kappa J_m) t;
* on drag alone, m_e v' = -c v^2 gives v0 / (1 + c v0 t / m_e),
  m_e = (J + J_dt + kappa J_m) i^2 / (kappa r^2), c = rho C_d A / 2.

Tolerances: rtol 1e-10 integrations of smooth motions agree with the closed forms to
~1e-9; the rolling case keeps v/v_s > 100, where tanh(v/v_s) = 1 to 1e-80.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rotcyl
from rotcyl import ConfigError

CONSTANT = ("simulation.output_dt=0.01",)  # with the constant-inertia engine (conftest.py)
#: A light vehicle on the paper engine: m, r, i, J_dt.
VEHICLE = [
    "vehicle.mass=80",
    "vehicle.wheel_radius=0.3",
    "vehicle.final_drive_ratio=2.5",
    "vehicle.drivetrain_inertia=0.2",
    "vehicle.air_density=1.2",
]


def test_steady_speed_on_a_grade_takes_the_road_load_torque(constant_inertia) -> None:
    m, r, i, eta, crr, cda, grade, g = 80.0, 0.3, 2.5, 0.9, 0.012, 0.45, 0.06, 9.80665
    v = 20.0 * r / i  # the paper's 20 rad/s block speed
    theta = math.atan(grade)
    road = crr * m * g * math.cos(theta) + m * g * math.sin(theta) + 0.5 * 1.2 * cda * v * v
    torque = road * r / i / eta  # the engine drives: R / eta at output 2
    cfg = rotcyl.preset(
        "paper",
        [
            *constant_inertia,
            *CONSTANT,
            *VEHICLE,
            f"vehicle.final_drive_efficiency={eta}",
            f"vehicle.rolling_resistance={crr}",
            f"vehicle.drag_area={cda}",
            f"vehicle.grade={grade}",
            f"load.block_drive_torque={torque}",
            "vehicle.rolling_speed_scale=1e-4",
            "simulation.t_end=1.0",
        ],
    )
    run = rotcyl.simulate(cfg)
    assert np.max(np.abs(run["omega_block"] - 20.0)) < 1e-9
    assert np.allclose(run["vehicle_speed"], v, rtol=1e-10)
    assert np.allclose(run["road_load"], road, rtol=1e-10)
    assert np.allclose(run["traction_force"], road, rtol=1e-8)
    assert np.allclose(run["torque_vehicle"], torque, rtol=1e-8)
    # the final drive loses (1 - eta) of what it is given
    assert np.allclose(run["power_driveline_loss"], (1 - eta) * torque * 20.0, rtol=1e-8)
    assert np.allclose(run["distance"], v * run.t, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
@pytest.mark.parametrize("eta", [1.0, 0.8])
def test_coasting_on_rolling_resistance_decelerates_linearly(
    kernel: str, eta: float, constant_inertia, hand_inertia
) -> None:
    m, r, i, crr, g, jdt = 80.0, 0.3, 2.5, 0.015, 9.80665, 0.2
    cfg = rotcyl.preset(
        "paper",
        [
            *constant_inertia,
            *CONSTANT,
            *VEHICLE,
            f"vehicle.final_drive_efficiency={eta}",
            f"vehicle.rolling_resistance={crr}",
            "vehicle.rolling_speed_scale=1e-4",
            "simulation.t_end=1.0",
            f"simulation.kernel='{kernel}'",
        ],
    )
    run = rotcyl.simulate(cfg)
    j = hand_inertia(cfg)
    jm = m * (r / i) ** 2
    kappa = 1.0 / eta  # the engine's inertia drives the wheels while both coast
    decel = crr * m * g * kappa * (r / i) ** 2 / (j + jdt + kappa * jm)  # [m/s^2]
    v0 = 20.0 * r / i
    assert np.max(np.abs(run["vehicle_speed"] - (v0 - decel * run.t))) < 1e-9
    assert run.summary["energy_balance_residual"] < 1e-10


def test_coasting_on_drag_alone_follows_one_over_one_plus_kt(
    constant_inertia, hand_inertia
) -> None:
    m, r, i, eta, cda, jdt = 80.0, 0.3, 2.5, 0.85, 0.6, 0.2
    cfg = rotcyl.preset(
        "paper",
        [
            *constant_inertia,
            *CONSTANT,
            *VEHICLE,
            f"vehicle.final_drive_efficiency={eta}",
            f"vehicle.drag_area={cda}",
            "initial.omega_block=200",
            "simulation.t_end=3.0",
        ],
    )
    run = rotcyl.simulate(cfg)
    j = hand_inertia(cfg)
    kappa = 1.0 / eta
    m_e = (j + jdt + kappa * m * (r / i) ** 2) * (i / r) ** 2 / kappa
    c = 0.5 * 1.2 * cda
    v0 = 200.0 * r / i
    expected = v0 / (1.0 + c * v0 * run.t / m_e)
    assert np.max(np.abs(run["vehicle_speed"] / expected - 1.0)) < 1e-9


def test_the_vehicle_energy_closes_and_the_traction_work_is_the_vehicle_energy(
    constant_inertia,
) -> None:
    m, crr, cda = 80.0, 0.01, 0.5
    cfg = rotcyl.preset(
        "paper",
        [
            *constant_inertia,
            *CONSTANT,
            *VEHICLE,
            "vehicle.final_drive_efficiency=0.9",
            f"vehicle.rolling_resistance={crr}",
            f"vehicle.drag_area={cda}",
            "vehicle.grade=0.03",
            "load.block_drive_torque=15",
            "mass.piston_mass=0.8",
            "simulation.t_end=2.0",
            "simulation.output_dt=0.001",
        ],
    )
    run = rotcyl.simulate(cfg)
    assert run.summary["energy_balance_residual"] < 1e-9  # the engine's own, vehicle external
    v, t = run["vehicle_speed"], run.t
    # traction work = kinetic energy of the vehicle's mass + the road load's work
    road_work = np.concatenate(
        [
            [0.0],
            np.cumsum(
                0.5 * np.diff(t) * (run["road_load"] * v)[1:]
                + 0.5 * np.diff(t) * (run["road_load"] * v)[:-1]
            ),
        ]
    )
    expected = 0.5 * m * (v**2 - v[0] ** 2) + road_work
    assert np.max(np.abs(run["work_traction"] - expected)) < 1e-5 * np.max(np.abs(expected))
    # work into the final drive = traction work + drive-train kinetic energy + its losses
    loss = np.concatenate(
        [
            [0.0],
            np.cumsum(
                0.5
                * np.diff(t)
                * (run["power_driveline_loss"][1:] + run["power_driveline_loss"][:-1])
            ),
        ]
    )
    w2 = run["omega_out2"]
    drive_train = 0.5 * 0.2 * (w2**2 - w2[0] ** 2)
    lhs = run["work_vehicle"]
    rhs = run["work_traction"] + drive_train + loss
    assert np.max(np.abs(lhs - rhs)) < 1e-5 * np.max(np.abs(lhs))


@pytest.mark.slow
def test_elastic_model_with_stiff_shafts_follows_the_rigid_one() -> None:
    common = [
        *VEHICLE,
        "vehicle.final_drive_efficiency=0.9",
        "vehicle.rolling_resistance=0.01",
        "vehicle.drag_area=0.4",
        "load.block_drive_torque=8",
        "load.torque_speed=[0.1, 0.02]",
        "load.law_output=1",
        "simulation.t_end=0.5",
        "simulation.output_dt=0.005",
    ]
    rigid = rotcyl.simulate(rotcyl.preset("paper", common))
    elastic = rotcyl.simulate(
        rotcyl.preset(
            "paper",
            [
                *common,
                "simulation.model='elastic'",
                "stiffness.output2_shaft=1e7",
                "stiffness.output1_shaft=1e7",
            ],
        )
    )
    assert elastic.summary["energy_balance_residual"] < 1e-8
    # the springs start deflected by the constant loads only (initial.springs =
    # "quasi_static"), so the vehicle's and the laws' torques make them ring: O(k^-1/2) in
    # speed (3e-4 of the traction power at k = 1e7), the mean motion O(1/k)
    for name in ("vehicle_speed", "distance", "work_traction", "work_load_law"):
        scale = np.max(np.abs(rigid[name])) + 1e-12
        assert np.max(np.abs(elastic[name] - rigid[name])) < 1e-3 * scale, name


def test_the_pneumobil_preset_runs_its_vehicle() -> None:
    cfg = rotcyl.preset("pneumobil", ["simulation.t_end=0.3", "pneumatics.gas='ideal'"])
    assert cfg.vehicle is not None and cfg.load.output2_torque == 0.0
    run = rotcyl.simulate(cfg)
    assert run["vehicle_speed"][-1] > 0.0 and run["distance"][-1] > 0.0
    assert run.summary["energy_balance_residual"] < 1e-5


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("vehicle.mass=-1", "vehicle.mass"),
        ("vehicle.final_drive_efficiency=0", "vehicle.final_drive_efficiency"),
        ("vehicle.grade=2", "vehicle.grade"),
        ("vehicle.wheel_radius=0", "vehicle.wheel_radius"),
    ],
)
def test_bad_vehicle_input_is_one_line_naming_the_key(override: str, key: str) -> None:
    with pytest.raises(ConfigError) as exc:
        rotcyl.preset("pneumobil", [override])
    assert "\n" not in str(exc.value) and str(exc.value).startswith(key)


def test_a_vehicle_needs_its_mass_radius_and_ratio() -> None:
    with pytest.raises(ConfigError, match=r"^missing key vehicle\.wheel_radius"):
        rotcyl.preset("paper", ["vehicle.mass=100", "vehicle.final_drive_ratio=3"])
