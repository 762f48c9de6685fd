"""Joint reactions of the reduced models (Newton-Euler, ``rotcyl.loads``) against oracles.

* the multibody model's Lagrange-multiplier reactions (an independent formulation: Exudyn
  bodies and joints) in its own split (``bearings.crank_radial_stiffness = 0``);
* each body's balance read back from the written columns, with accelerations by finite
  differences of the position and velocity columns (no closed-form kinematics);
* the block's moment balance, which is the equation of motion: it vanishes with the
  Lagrange model's phi'' (rigid run and compressed-air run, gas force included);
* the constant-speed closed form F_E,z = 4 r Omega^2 (m_s - m_p) sin 2 phi (old split).
"""

from __future__ import annotations

import numpy as np
import pytest

from rotcyl.config.parameters import preset_config
from rotcyl.loads import REACTION_COLUMNS, AppliedLoads, reactions
from rotcyl.mbs import REACTION_COLUMNS as MBS_COLUMNS
from rotcyl.mbs import simulate_mbs
from rotcyl.rigid.simulate import simulate_rigid

#: A case with every term of the balances: unequal masses, an offset piston centre, gravity,
#: every damper, a drive and both output torques, distinct inertias.
GENERAL = [
    "simulation.t_end=0.3",
    "mass.piston_mass=2.3",
    "mass.aux_stone_mass=0.7",
    "geometry.piston_com_offset=0.004",
    "damping.piston=3.0",
    "damping.block=0.05",
    "damping.crank=0.02",
    "damping.output=0.01",
    "load.block_drive_torque=2.0",
    "load.output1_torque=0.5",
    "load.output2_torque=0.3",
    "mass.piston_inertia=0.01",
    "mass.aux_stone_inertia=0.002",
    "mass.crank_inertia=0.03",
    "mass.block_inertia=0.2",
    "bearings.crank_radial_stiffness=0",
]


def _scale(columns: dict[str, np.ndarray] | object) -> float:
    return max(float(np.max(np.abs(columns[k]))) for k in REACTION_COLUMNS)  # type: ignore[index]


def test_same_columns_as_the_multibody_model() -> None:
    assert REACTION_COLUMNS == MBS_COLUMNS


@pytest.fixture(scope="module")
def general_runs():  # type: ignore[no-untyped-def]
    rigid = simulate_rigid(preset_config("paper", GENERAL))
    mbs = simulate_mbs(preset_config("paper", [*GENERAL, 'simulation.model="mbs"']))
    return rigid, mbs


def test_rigid_reactions_match_the_multibody_model(general_runs) -> None:  # type: ignore[no-untyped-def]
    rigid, mbs = general_runs
    scale = _scale(mbs)
    assert scale > 50.0  # the reactions are not trivial (88.5 N here)
    np.testing.assert_allclose(mbs["t"], rigid["t"])
    late = rigid["t"] > 0.02  # the multibody start transient, O(step), has decayed
    for col in REACTION_COLUMNS:
        err = (rigid[col] - mbs[col]) / scale
        # the multibody multipliers carry a noise floor of ~3e-7 rms, 1.5e-6 at worst, of the
        # largest reaction (rotcyl.mbs.solve; the same at half the step: Newton and
        # conditioning, not truncation): rms within 1e-6, every sample within 2e-6
        assert float(np.sqrt(np.mean(err[late] ** 2))) < 1.0e-6, col
        assert float(np.max(np.abs(err[late]))) < 2.0e-6, col
    assert np.all(rigid["force_E_x"] == 0.0)


def test_block_moment_balance_is_the_lagrange_equation(general_runs) -> None:  # type: ignore[no-untyped-def]
    rigid, _ = general_runs
    out = reactions(
        rigid.config,
        rigid["phi_block"],
        rigid["omega_block"],
        rigid["alpha_block"],
        include_residual=True,
    )
    # Newton-Euler's block balance with the Lagrange model's phi'': zero to round-off (the
    # torques are ~10 N m, so 1e-12 is a few hundred ulps)
    assert float(np.max(np.abs(out["block_moment_residual"]))) < 1e-12
    # and it is not zero for a wrong phi'' (I_b alone is 0.2 kg m^2)
    wrong = reactions(
        rigid.config,
        rigid["phi_block"],
        rigid["omega_block"],
        rigid["alpha_block"] + 1.0,
        include_residual=True,
    )
    assert float(np.min(np.abs(wrong["block_moment_residual"]))) > 0.2


def test_each_body_balances_from_the_columns(general_runs) -> None:  # type: ignore[no-untyped-def]
    rigid, _ = general_runs
    cfg = rigid.config
    m, d, g = cfg.mass, cfg.damping, cfg.environment.gravity
    r, e = cfg.geometry.crank_radius, cfg.geometry.piston_com_offset
    t, phi, omega, alpha = rigid.t, rigid["phi_block"], rigid["omega_block"], rigid["alpha_block"]
    c, s = np.cos(phi), np.sin(phi)
    f = {k: rigid[k] for k in REACTION_COLUMNS}
    scale = _scale(f)
    # crank (massless, centre E): forces and moment about E, exactly
    np.testing.assert_allclose(
        f["force_E_x"] - f["force_pinA_x"] - f["force_pinB_x"], 0.0, atol=1e-12 * scale
    )
    np.testing.assert_allclose(
        f["force_E_z"] - f["force_pinA_z"] - f["force_pinB_z"], 0.0, atol=1e-12 * scale
    )
    psi = rigid["phi_crank"]
    e2x, e2z = np.cos(psi), np.sin(psi)
    moment = r * (
        e2x * (f["force_pinB_z"] - f["force_pinA_z"])
        - e2z * (f["force_pinB_x"] - f["force_pinA_x"])
    )
    np.testing.assert_allclose(
        moment, 2 * m.crank_inertia * alpha + 2 * d.crank * omega, atol=1e-12 * scale
    )
    # piston unit: accelerations by central differences of the velocity columns (1 ms
    # samples of a 2 omega = 40 rad/s motion: truncation (40 * 1e-3)^2 / 6 = 3e-4 of the
    # inertial force); sliding speed by differences of piston_s
    k = slice(1, -1)
    ax = np.gradient(rigid["piston_vx"], t)[k]
    az = np.gradient(rigid["piston_vz"], t)[k]
    sdot = np.gradient(rigid["piston_s"], t)[k]
    ux, uz, wx, wz = c[k], s[k], -s[k], c[k]
    fu = -d.piston * sdot
    for comp, (uu, ww, acc, grav) in {"x": (ux, wx, ax, 0.0), "z": (uz, wz, az, -g)}.items():
        lhs = m.piston_mass * acc
        rhs = (
            f[f"force_pinA_{comp}"][k]
            + f["guide_piston_normal"][k] * ww
            + fu * uu
            + m.piston_mass * grav
        )
        np.testing.assert_allclose(lhs, rhs, atol=1e-3 * scale, err_msg=comp)
    # piston unit's moment about its centre: I_p phi'' = M_p + (A - P) x (F_A + N_p w)
    fa_w = -s * f["force_pinA_x"] + c * f["force_pinA_z"]
    np.testing.assert_allclose(
        m.piston_inertia * alpha,
        f["guide_piston_moment"] - e * (fa_w + f["guide_piston_normal"]),
        atol=1e-12 * scale,
    )
    # block (massless, centre O): F_O = N_p w + N_s u + F_u u (the piston damper's reaction)
    sdot_all = -2 * r * s * omega
    fu_all = -d.piston * sdot_all
    np.testing.assert_allclose(
        f["force_O_x"],
        -s * f["guide_piston_normal"] + c * (f["guide_stone_normal"] + fu_all),
        atol=1e-12 * scale,
    )
    np.testing.assert_allclose(
        f["force_O_z"],
        c * f["guide_piston_normal"] + s * (f["guide_stone_normal"] + fu_all),
        atol=1e-12 * scale,
    )
    # output shafts
    ig = cfg.transmission.gear_ratio
    np.testing.assert_allclose(
        f["torque_out1_shaft"],
        ig * m.output1_inertia * alpha + cfg.load.output1_torque + d.output * ig * omega,
        atol=1e-12 * scale,
    )


@pytest.mark.parametrize("masses", [(2.0, 1.0), (0.5, 1.5)])
def test_constant_speed_closed_form(masses: tuple[float, float]) -> None:
    m_p, m_s = masses
    cfg = preset_config(
        "paper",
        [
            "simulation.t_end=0.2",
            "environment.gravity=0",
            f"mass.piston_mass={m_p}",
            f"mass.aux_stone_mass={m_s}",
            "bearings.crank_radial_stiffness=0",
        ],
    )
    res = simulate_rigid(cfg)
    omega, phi = res["omega_block"], res["phi_block"]
    assert np.ptp(omega) < 1e-9  # no gravity, no torque: J is constant, so is the speed
    r = cfg.geometry.crank_radius
    expected = 4 * r * omega**2 * (m_s - m_p) * np.sin(2 * phi)
    assert float(np.max(np.abs(expected))) > 10.0
    np.testing.assert_allclose(res["force_E_z"], expected, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res["force_E_x"], 0.0, atol=0)
    k = (m_p - m_s) * 4 * r * omega**2 * np.cos(2 * phi)
    np.testing.assert_allclose(res["guide_piston_normal"], k * np.sin(phi), atol=1e-9)
    np.testing.assert_allclose(res["guide_stone_normal"], -k * np.cos(phi), atol=1e-9)


def test_compressed_air_run_balances_with_the_gas_force() -> None:
    from rotcyl.coupled.run import simulate_pneumatic

    cfg = preset_config("shop-air", ["simulation.t_end=0.15", "bearings.crank_radial_stiffness=0"])
    res = simulate_pneumatic(cfg)
    area = np.pi * cfg.geometry.bore**2 / 4
    gas = -(res["p1"] - res["p2"]) * area
    assert float(np.max(np.abs(gas))) > 100.0  # the air does load the piston unit
    args = (cfg, res["phi_block"], res["omega_block"], res["alpha_block"])
    free = res["torque_hold"] == 0.0
    with_gas = reactions(
        *args,
        applied=AppliedLoads(axial_piston=gas, torque_O=res["torque_hold"]),
        include_residual=True,
    )
    scale = float(np.max(np.abs(res["torque_pneumatic"])))
    assert float(np.max(np.abs(with_gas["block_moment_residual"][free]))) < 1e-9 * scale
    # the columns the run wrote are these reactions
    for col in REACTION_COLUMNS:
        np.testing.assert_allclose(res[col], with_gas[col], rtol=1e-12, atol=1e-9, err_msg=col)
    # without the gas force the block would not balance (the gas torque is the drive)
    bare = reactions(
        *args, applied=AppliedLoads(torque_O=res["torque_hold"]), include_residual=True
    )
    assert float(np.max(np.abs(bare["block_moment_residual"][free]))) > 0.1 * scale


def test_elastic_run_with_rigid_springs_writes_the_rigid_reactions() -> None:
    from rotcyl.elastic.simulate import simulate_elastic

    over = [*GENERAL[:-1], "simulation.t_end=0.1"]
    rigid = simulate_rigid(preset_config("paper", over))
    elastic = simulate_elastic(preset_config("paper", [*over, 'simulation.model="elastic"']))
    scale = _scale(rigid)
    for col in REACTION_COLUMNS:
        # same equation of motion, same tolerances: the states agree to ~1e-9
        np.testing.assert_allclose(elastic[col], rigid[col], atol=1e-7 * scale, err_msg=col)
