"""Friction in every couple (``[friction]``, ``rotcyl.loads.friction``) against closed forms.

* a drag-torque run-down is linear in time: omega = omega0 - T t / J (J constant here);
* a bearing-only run's power_loss_block_bearing is mu r |F_O| |omega| from its own columns;
* the energy balance closes with every couple's loss in energy_dissipated;
* the implicit phi'' converges (fixed point) and satisfies Newton-Euler's block balance with
  the friction loads in it;
* a run from rest sticks below the breakaway torque and starts above it;
* the models without friction refuse it.
"""

from __future__ import annotations

import numpy as np
import pytest

from rotcyl.config.parameters import preset_config
from rotcyl.errors import ConfigError
from rotcyl.loads import AppliedLoads, reactions
from rotcyl.loads.friction import COUPLES, FrictionLaw
from rotcyl.rigid.friction_run import FrictionRigid
from rotcyl.rigid.numeric import RigidModel
from rotcyl.rigid.simulate import simulate_rigid

#: Every couple at once (the steel set's order of magnitude), a gearbox and an output load.
ALL = [
    "mass.piston_mass=2",
    "friction.block_bearing=0.01",
    "friction.block_bearing_radius=0.02",
    "friction.crank_bearing=0.01",
    "friction.crank_bearing_radius=0.015",
    "friction.pin=0.05",
    "friction.pin_radius=0.005",
    "friction.guide=0.1",
    "geometry.guide_length=0.05",
    "friction.piston_seal_force=5",
    "friction.gearbox_efficiency=0.95",
    "friction.valve_plate_torque=0.05",
    "friction.drag_torque=0.02",
    "load.output1_torque=1.0",
    "friction.velocity_scale=0.01",
]


def _balance(res) -> float:  # type: ignore[no-untyped-def]
    e = (
        res["energy_kinetic"]
        + res["energy_potential"]
        + res["energy_dissipated"]
        - res["work_external"]
    )
    return float(np.max(np.abs(e - e[0])) / np.max(np.abs(res["energy_dissipated"])))


def test_drag_torque_run_down_is_linear_in_time() -> None:
    torque = 2.0
    cfg = preset_config(
        "paper", ["simulation.t_end=0.5", "environment.gravity=0", f"friction.drag_torque={torque}"]
    )
    res = simulate_rigid(cfg)
    j = res["reduced_inertia"]
    assert np.ptp(j) < 1e-12  # equal masses, e = 0: J is constant
    # tanh(r omega / v_s) = 1 to round-off while r omega >= 0.37 m/s >> v_s = 1e-3 m/s
    expected = 20.0 - torque / j[0] * res.t
    assert float(expected[-1]) < 19.9  # a visible slow-down
    np.testing.assert_allclose(res["omega_block"], expected, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res["power_loss_drag"], torque * res["omega_block"], rtol=1e-12)
    assert _balance(res) < 1e-9


def test_bearing_only_loss_is_mu_r_force_speed() -> None:
    mu, radius = 0.02, 0.015
    cfg = preset_config(
        "paper",
        [
            "simulation.t_end=0.3",
            "mass.piston_mass=2.5",
            f"friction.block_bearing={mu}",
            f"friction.block_bearing_radius={radius}",
        ],
    )
    res = simulate_rigid(cfg)
    f_o = np.hypot(res["force_O_x"], res["force_O_z"])
    expected = mu * radius * f_o * np.abs(res["omega_block"])
    assert float(np.mean(expected)) > 0.01  # [W]
    np.testing.assert_allclose(res["power_loss_block_bearing"], expected, rtol=1e-12)
    for couple in COUPLES:
        if couple != "block_bearing":
            assert np.all(res[f"power_loss_{couple}"] == 0.0), couple
    assert _balance(res) < 1e-8


@pytest.mark.slow
def test_energy_balance_closes_with_every_couple() -> None:
    res = simulate_rigid(preset_config("paper", ["simulation.t_end=0.08", *ALL]))
    for couple in COUPLES:
        assert float(np.mean(res[f"power_loss_{couple}"])) > 0.0, couple
        assert float(np.min(res[f"power_loss_{couple}"])) >= -1e-12, couple
    # rtol 1e-10 on the integration: the balance holds to ~1e-10 of the dissipated energy
    assert _balance(res) < 1e-8
    # the losses integrate to the dissipated energy (trapezoid over 1 ms samples: ~1e-4)
    total = sum(res[f"power_loss_{c}"] for c in COUPLES)
    integral = float(np.sum(0.5 * (total[1:] + total[:-1]) * np.diff(res.t)))
    assert integral == pytest.approx(float(res["energy_dissipated"][-1]), rel=1e-3)


def test_implicit_acceleration_converges_and_balances() -> None:
    cfg = preset_config("paper", ALL)
    law = FrictionLaw(cfg)
    model = FrictionRigid(cfg, RigidModel(cfg))
    phi = np.linspace(0.05, 2 * np.pi, 23)
    omega = np.full_like(phi, 20.0)
    st = law.solve(phi, omega, model.frictionless)
    # fixed point: contraction ~0.05 per iteration here, 1e-12 in under 15 iterations
    assert st.iterations < 15
    # Newton-Euler's block balance, friction loads included, with the solved phi''
    applied, _, q_f = law.loads(phi, omega, st.reactions, None)
    out = reactions(cfg, phi, omega, st.alpha, applied=applied, include_residual=True)
    np.testing.assert_allclose(out["block_moment_residual"], 0.0, atol=1e-10)
    np.testing.assert_allclose(q_f, st.generalized_force, rtol=1e-9)
    # and friction did change phi'' (by the order of the loss torques / J)
    q0, j = model.frictionless(phi, omega)
    assert float(np.max(np.abs(st.alpha - q0 / j))) > 0.05


@pytest.mark.parametrize(("drive", "moves"), [(0.18, False), (0.22, True)])
def test_sticks_at_rest_below_breakaway(drive: float, moves: bool) -> None:
    # breakaway 2 x a 0.1 N m drag: the block breaks away above 0.2 N m
    cfg = preset_config(
        "paper",
        [
            "simulation.t_end=0.2",
            "environment.gravity=0",
            "initial.omega_block=0",
            "friction.drag_torque=0.1",
            "friction.breakaway=2",
            f"load.block_drive_torque={drive}",
        ],
    )
    res = simulate_rigid(cfg)
    assert res.solver["stuck"] is (not moves)
    if moves:
        assert float(res["omega_block"][-1]) > 0.0
    else:
        assert np.all(res["omega_block"] == 0.0)
        assert np.all(res["phi_block"] == 0.0)


def test_breakaway_with_bearing_friction_under_gravity() -> None:
    # a bearing holds the block at rest against gravity's torque on an unequal piston unit
    base = [
        "simulation.t_end=0.1",
        "initial.omega_block=0",
        "initial.phi_block=1.0",
        "mass.piston_mass=1.2",
        "friction.block_bearing=0.2",
        "friction.crank_bearing=0.2",
        "friction.breakaway=1.5",
    ]
    held = simulate_rigid(
        preset_config(
            "paper",
            [*base, "friction.block_bearing_radius=0.05", "friction.crank_bearing_radius=0.05"],
        )
    )
    free = simulate_rigid(
        preset_config(
            "paper",
            [*base, "friction.block_bearing_radius=0.001", "friction.crank_bearing_radius=0.001"],
        )
    )
    assert held.solver["stuck"] and not free.solver["stuck"]
    assert abs(float(free["phi_block"][-1]) - 1.0) > 1e-6  # it moved (gravity alone: 2e-5 rad)


def test_models_without_friction_refuse_it() -> None:
    from rotcyl.elastic.simulate import simulate_elastic

    cfg = preset_config("paper", ['simulation.model="elastic"', "friction.drag_torque=0.1"])
    with pytest.raises(ConfigError, match="friction"):
        simulate_elastic(cfg)


def test_guide_friction_needs_a_guide_length() -> None:
    with pytest.raises(ConfigError, match="guide_length"):
        simulate_rigid(preset_config("paper", ["friction.guide=0.1"]))


def test_applied_loads_default_to_none() -> None:
    cfg = preset_config("paper")
    a = reactions(cfg, 0.3, 20.0, 0.0)
    b = reactions(cfg, 0.3, 20.0, 0.0, applied=AppliedLoads())
    assert all(np.array_equal(a[k], b[k]) for k in a)


def _air_run(extra: list[str]):  # type: ignore[no-untyped-def]
    from rotcyl.coupled.run import simulate_pneumatic

    return simulate_pneumatic(preset_config("shop-air", ["simulation.t_end=0.1", *extra]))


@pytest.mark.slow
def test_air_run_with_seal_friction() -> None:
    seal = ["friction.piston_seal_force=3", "friction.piston_seal_pressure=0.02"]
    plain = _air_run([])
    res = _air_run([*seal, "friction.velocity_scale=0.01"])
    cfg = res.config
    # the seal law from the run's own columns: (2 F + k A (|p1 - p_a| + |p2 - p_a|)) |s'|
    area = np.pi * cfg.geometry.bore**2 / 4
    p_a = cfg.pneumatics.ambient_pressure
    s_dot = -2 * cfg.geometry.crank_radius * np.sin(res["phi_block"]) * res["omega_block"]
    force = 2 * 3.0 + 0.02 * area * (np.abs(res["p1"] - p_a) + np.abs(res["p2"] - p_a))
    expected = force * s_dot * np.tanh(s_dot / 0.01)
    assert float(np.max(expected)) > 1.0  # [W]
    np.testing.assert_allclose(res["power_loss_piston_seals"], expected, rtol=1e-9, atol=1e-12)
    # the energy balance closes as well as the frictionless run's (rtol 1e-7 here)

    def balance(r) -> float:  # type: ignore[no-untyped-def]
        e = (
            r["energy_kinetic"]
            + r["energy_potential"]
            + r["energy_dissipated"]
            - r["work_external"]
        )
        return float(np.max(np.abs(e - e[0])) / np.max(np.abs(r["work_external"])))

    assert balance(res) < max(10 * balance(plain), 1e-6)
    assert float(res["energy_dissipated"][-1]) > float(plain["energy_dissipated"][-1]) + 0.01
    # friction slows the start
    assert float(res["omega_block"][-1]) < float(plain["omega_block"][-1])


@pytest.mark.slow
def test_breakaway_delays_the_release_of_a_held_start() -> None:
    base = ["friction.block_bearing=0.005", "friction.block_bearing_radius=0.01"]
    kinetic = _air_run(base)
    static = _air_run([*base, "friction.breakaway=3"])
    # the air must first beat three times the bearing friction at rest
    assert static.solver["release_time"] > kinetic.solver["release_time"]


def test_breakaway_widens_the_no_start_bands() -> None:
    import rotcyl

    plain = rotcyl.starting_torque(rotcyl.preset("shop-air"), points=181)
    # a load-independent drag: the load at rest rises by breakaway x drag at every angle
    drag = rotcyl.starting_torque(
        rotcyl.preset("shop-air", ["friction.drag_torque=0.5", "friction.breakaway=2"]), points=181
    )
    np.testing.assert_allclose(drag.load_at_rest - plain.load_at_rest, 1.0, rtol=1e-12)
    assert drag.start_fraction < plain.start_fraction
    # seals loaded by the air at rest: more resistance where a chamber holds pressure
    seals = rotcyl.starting_torque(
        rotcyl.preset("shop-air", ["friction.piston_seal_pressure=0.05"]), points=181
    )
    extra = seals.load_at_rest - plain.load_at_rest
    assert float(np.min(extra)) >= 0.0 and float(np.max(extra)) > 0.1


def test_scalar_path_equals_the_array_path() -> None:
    # a right-hand side solves one state on Python floats; the samples solve arrays
    cfg = preset_config("paper", ALL)
    law = FrictionLaw(cfg)
    model = FrictionRigid(cfg, RigidModel(cfg))
    phi = np.array([0.0, 0.4, 1.7, 3.9])
    omega = np.array([20.0, -3.0, 0.5, 12.0])
    many = law.solve(phi, omega, model.frictionless)
    for k in range(phi.size):
        one = law.solve(np.asarray(phi[k]), np.asarray(omega[k]), model.frictionless)
        assert float(one.alpha) == pytest.approx(float(many.alpha[k]), rel=1e-11, abs=1e-11)
        for col, values in many.reactions.items():
            assert float(one.reactions[col]) == pytest.approx(float(values[k]), abs=1e-9), col
        for couple in COUPLES:
            assert float(one.losses[couple]) == pytest.approx(
                float(many.losses[couple][k]), abs=1e-11
            ), couple
