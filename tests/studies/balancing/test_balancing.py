"""Shaking force and moment, their orders, the counterweights and ``rotcyl balance``.

Oracles: the multibody model's frame reactions (an independent formulation: Lagrange
multipliers of Exudyn's joints, no closed-form kinematics); the closed forms of the Tusi
couple's first moment S = [(m_p - m_s) r + U] e(2 phi) + (m_p e + U_b) u(phi) about E;
finite differences of the elastic model's own piston velocity.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import rotcyl
from helpers import run
from rotcyl.errors import ConfigError
from rotcyl.rigid.shaking import SHAKING_COLUMNS
from rotcyl.studies.balancing.study import counterweights

#: A loaded, damped, unbalanced engine with a piston-unit offset and an odd gear ratio,
#: so that every term of the shaking force and moment is exercised.
LOADED = [
    "mass.crank_unbalance=0.3",
    "mass.block_unbalance=-0.2",
    "mass.aux_stone_mass=0.6",
    "geometry.piston_com_offset=0.01",
    "damping.block=0.1",
    "damping.crank=0.05",
    "damping.output=0.02",
    "damping.piston=0.4",
    "load.output1_torque=0.5",
    "load.output2_torque=-0.2",
    "load.block_drive_torque=0.3",
    "transmission.gear_ratio=0.7",
]


def _weight(cfg: rotcyl.EngineConfig) -> float:
    return (cfg.mass.piston_mass + cfg.mass.aux_stone_mass) * cfg.environment.gravity


def test_rigid_shaking_equals_the_multibody_frame_reactions() -> None:
    runs = {
        model: rotcyl.simulate(
            rotcyl.preset("paper", ["simulation.t_end=0.15", f"simulation.model={model}", *LOADED])
        )
        for model in ("rigid", "mbs")
    }
    rigid, mbs = runs["rigid"], runs["mbs"]
    # the dynamics agree first (the unbalances enter through gravity only)
    assert np.max(np.abs(rigid["omega_block"] - mbs["omega_block"])) < 1e-6
    force = max(np.max(np.abs(rigid[c])) for c in SHAKING_COLUMNS[:2])
    moment = np.max(np.abs(rigid["shaking_moment"]))
    assert force > 400.0 and moment > 10.0  # far from zero: the check can fail
    # the multibody reactions agree with Newton-Euler to ~1.5e-6 of the largest reaction
    # after a start transient of ~2e-6 (rotcyl.mbs.solve); 5e-6 leaves a margin
    for name, scale in zip(SHAKING_COLUMNS, (force, force, moment), strict=True):
        assert np.max(np.abs(rigid[name] - mbs[name])) < 5e-6 * scale, name
    # sum of the ground reactions, as the column document says
    np.testing.assert_allclose(
        mbs["shaking_force_z"], mbs["force_O_z"] + mbs["force_E_z"], rtol=0, atol=1e-12 * force
    )


def test_crank_counterweight_cancels_the_crank_order_force_for_any_motion() -> None:
    # gravity on and e = 0: the speed varies (gravity works on the sliders), yet
    # S = [(m_p - m_s) r + U] e(2 phi) vanishes identically at U = -(m_p - m_s) r
    cfg = rotcyl.preset("paper", ["simulation.t_end=0.5", "mass.aux_stone_mass=0.3"])
    r = cfg.geometry.crank_radius
    before = rotcyl.simulate(cfg)
    phi, omega, alpha = before["phi_block"], before["omega_block"], before["alpha_block"]
    # closed form: F = d^2 S / dt^2 + weight, S = (m_p - m_s) r e(2 phi)
    c = (1.0 - 0.3) * r
    ex, ez = np.cos(2 * phi), np.sin(2 * phi)
    fx = c * (-2 * alpha * ez - 4 * omega**2 * ex)
    fz = c * (2 * alpha * ex - 4 * omega**2 * ez) + _weight(cfg)
    scale = c * 4 * np.max(omega**2)
    assert np.ptp(omega) > 1e-3  # the speed does vary
    assert np.max(np.abs(before["shaking_force_x"] - fx)) < 1e-12 * scale
    assert np.max(np.abs(before["shaking_force_z"] - fz)) < 1e-12 * scale

    u_star = counterweights(cfg).crank_unbalance
    assert u_star == pytest.approx(-(1.0 - 0.3) * r, rel=1e-14)
    after = rotcyl.simulate(cfg.with_values({"mass.crank_unbalance": u_star}))
    # round-off: the kinematics sum terms of size scale with opposite signs
    assert np.max(np.abs(after["shaking_force_x"])) < 1e-12 * scale
    assert np.max(np.abs(after["shaking_force_z"] - _weight(cfg))) < 1e-12 * scale


def test_the_offset_leaves_a_block_order_unbalance_a_block_counterweight_cancels() -> None:
    e, m_s = 0.012, 0.5
    cfg = rotcyl.preset(
        "paper",
        ["simulation.t_end=0.4", f"mass.aux_stone_mass={m_s}", f"geometry.piston_com_offset={e}"],
    )
    weights = counterweights(cfg)
    r = cfg.geometry.crank_radius
    # the offset adds nothing to the crank counterweight; the block's is -m_p e
    assert weights.offset_term == 0.0
    assert weights.crank_unbalance == pytest.approx(-(1.0 - m_s) * r, rel=1e-14)
    assert weights.block_unbalance == pytest.approx(-1.0 * e, rel=1e-14)
    crank_only = rotcyl.simulate(cfg.with_values({"mass.crank_unbalance": weights.crank_unbalance}))
    phi, omega, alpha = (crank_only[c] for c in ("phi_block", "omega_block", "alpha_block"))
    # what is left is m_p e (alpha w - omega^2 u), the offset turning with the block
    ux, uz = np.cos(phi), np.sin(phi)
    fx = e * (-alpha * uz - omega**2 * ux)
    fz = e * (alpha * ux - omega**2 * uz) + _weight(cfg)
    scale = e * np.max(omega**2)
    assert np.max(np.abs(crank_only["shaking_force_x"] - fx)) < 1e-10 * scale
    assert np.max(np.abs(crank_only["shaking_force_z"] - fz)) < 1e-10 * scale
    both = rotcyl.simulate(
        cfg.with_values(
            {
                "mass.crank_unbalance": weights.crank_unbalance,
                "mass.block_unbalance": weights.block_unbalance,
            }
        )
    )
    assert np.max(np.abs(both["shaking_force_x"])) < 1e-10 * scale
    assert np.max(np.abs(both["shaking_force_z"] - _weight(cfg))) < 1e-10 * scale


@pytest.mark.parametrize(("m_p", "m_s", "r_mm"), [(1.0, 0.4, 18.75), (0.3, 0.9, 7.0)])
def test_summary_orders_at_constant_speed(m_p: float, m_s: float, r_mm: float) -> None:
    # no gravity, no offset, no load: J is constant, the speed exactly constant, and the
    # only shaking is the crank-order circle (m_p - m_s) r (2 omega)^2, turning forward
    cfg = rotcyl.preset(
        "paper",
        [
            "simulation.t_end=0.5",
            "environment.gravity=0",
            f"mass.piston_mass={m_p}",
            f"mass.aux_stone_mass={m_s}",
            f"geometry.stroke={4 * r_mm / 1000}",
        ],
    )
    shaking = rotcyl.simulate(cfg).summary["shaking"]
    assert shaking["complete"] and shaking["speed_variation"] < 1e-9
    expected = abs(m_p - m_s) * r_mm / 1000 * (2 * 20.0) ** 2
    orders = {o["order"]: o for o in shaking["orders"]}
    assert orders[2]["crank_order"] == 1.0
    # the revolution is resampled by a cubic spline of 1 ms samples (0.02 rad): its
    # error is ~(0.04 rad)^4 / 384 of the signal, < 1e-7
    assert orders[2]["forward"] == pytest.approx(expected, rel=1e-7)
    assert orders[2]["force_x"] == pytest.approx(expected, rel=1e-7)
    assert orders[2]["backward"] < 1e-7 * expected
    for k in (1, 3, 4, 5, 6, 7, 8):
        assert orders[k]["forward"] < 1e-7 * expected and orders[k]["backward"] < 1e-7 * expected
    # the moment: d/dt H_O = omega^2 d/dphi [2 r^2 (m_p - m_s) cos 2 phi] at constant speed
    moment = 4 * (r_mm / 1000) ** 2 * abs(m_p - m_s) * 20.0**2
    assert orders[2]["moment"] == pytest.approx(moment, rel=1e-7)


def test_elastic_shaking_is_the_rate_of_its_own_momentum() -> None:
    cfg = rotcyl.preset(
        "paper",
        [
            "simulation.model=elastic",
            "simulation.t_end=0.08",
            "simulation.output_dt=2e-5",
            "stiffness.rod=2e5",
            "damping.rod=5",
            "mass.aux_stone_mass=0.5",
        ],
    )
    res = rotcyl.simulate(cfg)
    assert np.max(np.abs(res["rod_deflection"])) > 1e-6  # the rod does stretch
    t = res.t
    # the piston unit's velocity from the model's own observables, differentiated
    apx, apz = np.gradient(res["piston_vx"], t), np.gradient(res["piston_vz"], t)
    # the stone stays on the loop: B = -2 r sin(phi) w, from the block motion
    from rotcyl import kinematics

    stone = kinematics.aux_stone_com(
        res["phi_block"], res["omega_block"], res["alpha_block"], cfg.geometry.crank_radius
    )
    fx = 1.0 * apx + 0.5 * stone.ax
    fz = 1.0 * apz + 0.5 * stone.az + _weight(cfg)
    inner = slice(5, -5)  # one-sided differences at the ends
    scale = np.max(np.hypot(res["shaking_force_x"], res["shaking_force_z"] - _weight(cfg)))
    # central differences at 2e-5 s: error h^2/6 |v'''| ~ (omega_rod h)^2 / 6 of the force
    # with the rod mode at ~450 rad/s: ~1.4e-5; 1e-4 leaves a margin
    assert np.max(np.abs(res["shaking_force_x"][inner] - fx[inner])) < 1e-4 * scale
    assert np.max(np.abs(res["shaking_force_z"][inner] - fz[inner])) < 1e-4 * scale


def test_a_counterweight_needs_an_inertia_in_the_multibody_model() -> None:
    with pytest.raises(ConfigError, match="mass.crank_inertia = 0 is invalid"):
        rotcyl.simulate(
            rotcyl.preset(
                "paper",
                ["simulation.model=mbs", "mass.crank_inertia=0", "mass.crank_unbalance=0.01"],
            )
        )


def test_elastic_counterweights_converge_to_the_rigid_engine_at_rate_one_over_k() -> None:
    extra = [
        "simulation.t_end=0.5",
        "geometry.piston_com_offset=0.01",
        "mass.aux_stone_mass=0.5",
        "mass.crank_unbalance=0.2",
        "mass.block_unbalance=-0.1",
    ]
    rigid = rotcyl.simulate(rotcyl.preset("paper", extra))
    # all springs rigid: the elastic model is the rigid one, counterweights included
    same = rotcyl.simulate(rotcyl.preset("paper", [*extra, "simulation.model=elastic"]))
    assert np.max(np.abs(same["omega_block"] - rigid["omega_block"])) < 1e-12
    errors = []
    for k in (1e5, 1e6, 1e7):
        run_ = rotcyl.simulate(
            rotcyl.preset(
                "steel",
                [*extra, "stiffness.output1_shaft=inf", "stiffness.output2_shaft=inf",
                 f"stiffness.rod={k}"],
            )
        )  # fmt: skip
        assert run_.energy_balance_residual() < 1e-9  # V_U is in its potential energy
        errors.append(float(np.max(np.abs(run_["omega_block"] - rigid["omega_block"]))))
    slopes = np.diff(np.log10(errors))  # per decade of stiffness
    # the quasi-static rod stretch, hence the speed difference, is proportional to 1/k
    assert np.all(np.abs(slopes + 1.0) < 0.02), errors


@pytest.mark.slow
def test_elastic_coordinate_sets_agree_with_counterweights() -> None:
    from rotcyl.elastic.simulate import simulate_elastic

    cfg = rotcyl.preset(
        "steel",
        ["simulation.t_end=0.2", "mass.crank_unbalance=0.2", "mass.block_unbalance=-0.1"],
    )
    deflection = simulate_elastic(cfg)
    absolute = simulate_elastic(cfg, formulation="absolute")
    # two formulations of the same equations, each with the term added its own way
    # (f_0 -= V_U' in deflection coordinates, M^-1 e_0 (-V_U') in absolute ones), both
    # integrated at rtol 1e-10
    assert np.max(np.abs(deflection["omega_block"] - absolute["omega_block"])) < 1e-8
    assert deflection.energy_balance_residual() < 1e-9


@pytest.mark.slow
def test_balance_cli_writes_a_balanced_config_that_simulate_runs(tmp_path: Path, capsys) -> None:
    out = tmp_path / "bal"
    code, stdout, err = run(
        capsys,
        "balance",
        "paper",
        "--set",
        "simulation.t_end=0.4",
        "--set",
        "mass.aux_stone_mass=0.4",
        "--set",
        "geometry.piston_com_offset=0.01",
        "--out",
        str(out),
    )
    assert code == 0, err
    assert "mass.crank_unbalance = -0.01125 kg m, mass.block_unbalance = -0.01 kg m" in stdout
    for name in ("shaking_orders.csv", "shaking.csv", "summary.json", "balanced.toml"):
        assert (out / name).is_file(), name
    assert (out / "figures" / "shaking_orders.png").is_file()
    assert (out / "figures" / "shaking_locus.png").is_file()
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    before, after = summary["before"]["orders"], summary["after"]["orders"]
    assert before[1]["forward"] == pytest.approx(0.6 * 0.075 / 4 * 40.0**2, rel=1e-3)
    assert before[0]["forward"] == pytest.approx(0.01 * 20.0**2, rel=1e-3)
    assert after[0]["forward"] < 1e-9 and after[1]["forward"] < 1e-9
    header = (out / "shaking_orders.csv").read_text(encoding="utf-8").splitlines()[0]
    assert header.startswith("order,crank_order,forward_before,forward_after")
    # the balanced config runs as it is
    again = tmp_path / "again"
    code, _, err = run(capsys, "simulate", str(out / "balanced.toml"), "--out", str(again))
    assert code == 0, err
    shaking = json.loads((again / "summary.json").read_text(encoding="utf-8"))["shaking"]
    assert max(o["forward"] for o in shaking["orders"]) < 1e-9
    assert shaking["mean"]["force_z"] == pytest.approx(1.4 * 9.81, rel=1e-12)


def test_a_run_without_a_revolution_has_no_orders() -> None:
    shaking = rotcyl.simulate(rotcyl.preset("paper", ["simulation.t_end=0.1"])).summary["shaking"]
    assert shaking["complete"] is False and "revolution" in shaking["reason"]
    full = rotcyl.simulate(rotcyl.preset("paper", ["simulation.t_end=0.4"])).summary["shaking"]
    assert full["complete"] and math.isfinite(full["peak_force"])


def test_unbalanced_rigid_model_is_one_equation_of_motion() -> None:
    from rotcyl.rigid.numeric import RigidModel

    cfg = rotcyl.preset("paper", ["mass.crank_unbalance=0.05", "mass.block_unbalance=-0.03"])
    rigid = RigidModel(cfg)
    phi = np.linspace(0.0, 2 * np.pi, 37)
    omega = 20.0 + np.sin(phi)
    t = rigid.terms(phi)
    # V gains g (U sin 2 phi + U_b sin phi) over the balanced engine's, from the positions
    plain = RigidModel(cfg.with_values({"mass.crank_unbalance": 0, "mass.block_unbalance": 0}))
    g = cfg.environment.gravity
    np.testing.assert_allclose(
        t.V - plain.terms(phi).V, g * (0.05 * np.sin(2 * phi) - 0.03 * np.sin(phi)), atol=1e-15
    )
    # and the three evaluation paths (terms, acceleration, rhs) carry it alike
    form = (t.Q - 0.5 * t.dJ * omega**2 - t.dV - t.c * omega) / t.J
    np.testing.assert_allclose(rigid.acceleration(phi, omega), form, rtol=1e-12, atol=1e-12)
    rhs = [rigid.rhs(0.0, np.array([p, w, 0.0, 0.0]))[1] for p, w in zip(phi, omega, strict=True)]
    np.testing.assert_allclose(rhs, form, rtol=1e-12, atol=1e-12)
    assert float(rigid.terms_at(0.3)[3]) == pytest.approx(float(rigid.terms(0.3).dV), rel=1e-15)


def test_compressed_air_run_shaking_is_the_rate_of_its_momentum() -> None:
    # the air run's block acceleration comes from the coupled engine (air torque included);
    # its shaking force must be the rate of the momentum of its own sampled velocities
    from rotcyl import kinematics

    res = rotcyl.simulate(
        rotcyl.preset("shop-air", ["simulation.t_end=0.05", "simulation.output_dt=2e-5"])
    )
    cfg = res.config
    assert res.summary["shaking"]["complete"] is False  # 0.05 s from rest: no revolution
    stone = kinematics.aux_stone_com(
        res["phi_block"], res["omega_block"], res["alpha_block"], cfg.geometry.crank_radius
    )
    after_release = slice(250, -5)  # the brake holds the block at the start: a kink
    for comp in ("x", "z"):
        rate = np.gradient(res[f"piston_v{comp}"], res.t)
        expected = cfg.mass.piston_mass * rate + cfg.mass.aux_stone_mass * getattr(
            stone, f"a{comp}"
        )
        if comp == "z":
            expected = expected + _weight(cfg)
        got = res[f"shaking_force_{comp}"]
        scale = np.max(np.abs(got))
        assert scale > 0.5  # the pistons do accelerate
        # central differences at 2e-5 s while the engine runs up: ~1e-7 of the force
        assert np.max(np.abs(got - expected)[after_release]) < 1e-5 * scale, comp


@pytest.mark.slow
def test_balance_on_the_multibody_model_leaves_only_reaction_noise() -> None:
    # the multibody model knows nothing of the first-moment formula: its frame reactions
    # with the two pinned counterweights must sum to the weight alone
    cfg = rotcyl.preset(
        "paper",
        [
            "simulation.t_end=0.33",
            "simulation.model=mbs",
            "mass.aux_stone_mass=0.4",
            "geometry.piston_com_offset=0.01",
        ],
    )
    study = rotcyl.balance(cfg)
    frame = study.to_pandas()
    # (m_p - m_s) r (2 omega)^2 and m_p e omega^2 at 20 rad/s; the offset and gravity make
    # the speed ripple by ~1e-4, which shifts these by as much
    assert frame.loc[2, "forward_before"] == pytest.approx(18.0, rel=5e-4)
    assert frame.loc[1, "forward_before"] == pytest.approx(4.0, rel=5e-4)
    # reactions agree with Newton-Euler to ~1.5e-6 of the largest (rotcyl.mbs.solve); the
    # balanced ones are the weight, so what is left is below 1e-6 of the unbalanced force
    assert frame.loc[1, "forward_after"] < 1e-6 * 18.0
    assert frame.loc[2, "forward_after"] < 1e-6 * 18.0
    peak = study.orders_after["peak_force"]
    assert peak == pytest.approx(1.4 * 9.81, rel=1e-6)


def test_balance_runs_the_model_the_config_asks_for() -> None:
    """``rotcyl.balance`` chooses the model as ``rotcyl.simulate`` does
    (:func:`rotcyl.models.select`): an ``mbs-compliant`` config is run on the compliant
    multibody model, not on the rigid one, before and after the counterweights, and its
    run is the run ``rotcyl.simulate`` makes of the same config."""
    cfg = rotcyl.preset("paper", ["simulation.model=mbs-compliant", "simulation.t_end=0.35"])
    study = rotcyl.balance(cfg)
    assert study.before.model == "mbs-compliant"
    assert study.after.model == "mbs-compliant"
    run = rotcyl.simulate(cfg)
    assert run.model == "mbs-compliant"
    np.testing.assert_array_equal(study.before["omega_block"], run["omega_block"])


@pytest.mark.parametrize("radius", [None, 0.05])
def test_the_counterweights_inertia_is_in_the_balanced_config(
    tmp_path: Path, capsys, radius
) -> None:
    """A counterweight of static moment U at radius ρ is a mass |U|/ρ with inertia |U| ρ
    about its axis (default ρ = r): balanced.toml adds it to mass.crank_inertia (the crank
    counterweight -(m_p - m_s) r) and mass.block_inertia (the block one -m_p e), and the
    balanced rigid run's reduced inertia grows by 4 ΔI_c + ΔI_b (J = I_b + 4 I_c + ...)."""
    import tomllib

    sets = ["simulation.t_end=0.4", "mass.aux_stone_mass=0.4", "geometry.piston_com_offset=0.01"]
    cfg = rotcyl.preset("paper", sets)
    r, m = cfg.geometry.crank_radius, cfg.mass
    rho = r if radius is None else radius
    d_crank = abs(-(m.piston_mass - m.aux_stone_mass) * r) * rho  # [kg m^2]
    d_block = abs(-m.piston_mass * 0.01) * rho
    argv = ["balance", "paper", *[a for s in sets for a in ("--set", s)], "--no-figures"]
    if radius is not None:
        argv += ["--counterweight-radius", str(radius)]
    code, _, err = run(capsys, *argv, "--out", str(tmp_path / "b"))
    assert code == 0, err
    balanced = tomllib.loads((tmp_path / "b" / "balanced.toml").read_text(encoding="utf-8"))
    assert balanced["mass"]["crank_inertia"] == pytest.approx(m.crank_inertia + d_crank, rel=1e-12)
    assert balanced["mass"]["block_inertia"] == pytest.approx(m.block_inertia + d_block, rel=1e-12)
    doc = json.loads((tmp_path / "b" / "summary.json").read_text(encoding="utf-8"))
    assert doc["counterweights"]["radius"] == pytest.approx(rho)
    assert doc["counterweights"]["crank_inertia_added"] == pytest.approx(d_crank, rel=1e-12)
    study = rotcyl.balance(cfg, counterweight_radius=radius)
    # J(phi) = J0 + 4 m_p r e cos(phi) (README): the runs reach other angles, so compare J0
    j0 = [
        run["reduced_inertia"] - 4.0 * m.piston_mass * r * 0.01 * np.cos(run["phi_block"])
        for run in (study.before, study.after)
    ]
    assert max(np.ptp(j) for j in j0) < 1e-14 * j0[0][0]
    assert j0[1][0] - j0[0][0] == pytest.approx(4.0 * d_crank + d_block, rel=1e-9)
    # the crank counterweight alone leaves the block as configured
    only = rotcyl.balance(cfg, crank_only=True, counterweight_radius=radius)
    assert only.balanced_config.mass.block_inertia == m.block_inertia
    assert only.balanced_config.mass.crank_inertia == pytest.approx(m.crank_inertia + d_crank)


def test_a_counterweight_radius_must_be_positive(capsys, tmp_path: Path) -> None:
    with pytest.raises(rotcyl.ConfigError, match=r"counterweight_radius = 0\.0 is invalid"):
        rotcyl.balance(rotcyl.preset("paper"), counterweight_radius=0.0)
    argv = ["balance", "paper", "--counterweight-radius", "-1", "--out", str(tmp_path / "x")]
    with pytest.raises(SystemExit) as exit_:  # argparse's own one line, exit code 2
        run(capsys, *argv)
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and "--counterweight-radius '-1' is invalid" in err
    assert len(err.strip().splitlines()) == 1
