"""The slider-crank beside the Tusi engine: each model against an independent oracle.

Oracles: the exact closed form x = R cos(theta) + sqrt(l^2 - R^2 sin^2 theta) and its
derivatives by complex step / central differences; the reduced inertia by hand at the
dead centre and at 90 deg; the energy of a free run from the kinematics (not from the
derivation); Newton-Euler against the Lagrange equation (two formulations); the two-force
rod's side force; the hand solution of the Tusi loads under a gas force
(:mod:`rotcyl.conventional.tusi`); the multibody model's reaction columns.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from helpers import run
from rotcyl.config.parameters import preset_config
from rotcyl.conventional import (
    SliderCrankModel,
    SliderCrankParameters,
    motion,
    slider_crank_loads,
    tusi_equivalent_angle,
    tusi_loads,
)
from rotcyl.errors import ConfigError
from rotcyl.mbs import REACTION_COLUMNS, simulate_mbs
from rotcyl.rigid.numeric import RigidModel
from rotcyl.studies.slider_crank.merits import shaking_orders
from rotcyl.studies.slider_crank.study import slider_crank_comparison

R, L = 0.0375, 0.12  # lambda = 0.3125
MASSES = dict(rod_com=0.045, rod_mass=0.08, rod_inertia=1.3e-4, piston_mass=0.3)
PARAMS = SliderCrankParameters(R, L, crank_inertia=0.02, gravity=9.81, **MASSES)
THETA = np.linspace(0.0, 2.0 * math.pi, 37)


def _x(theta: np.ndarray) -> np.ndarray:
    return R * np.cos(theta) + np.sqrt(L**2 - (R * np.sin(theta)) ** 2)


def test_kinematics_against_the_exact_closed_form() -> None:
    omega, alpha = 31.0, -240.0
    mo = motion(THETA, omega, alpha, R, L, MASSES["rod_com"])
    np.testing.assert_allclose(mo.x, _x(THETA), rtol=0, atol=1e-15)
    np.testing.assert_allclose(
        mo.beta, np.arctan2(R * np.sin(THETA), np.sqrt(L**2 - (R * np.sin(THETA)) ** 2)), atol=1e-15
    )
    # dx/dtheta by complex step of the closed form; d2x/dtheta2 by complex step of the
    # hand-differentiated dx/dtheta (both exact to round-off, no step-size error)
    step = 1e-30

    def dx(th: np.ndarray) -> np.ndarray:
        sn, cs = np.sin(th), np.cos(th)
        return -R * sn - R**2 * sn * cs / np.sqrt(L**2 - (R * sn) ** 2)

    d1 = np.imag(_x(THETA + step * 1j)) / step
    np.testing.assert_allclose(d1, dx(THETA), rtol=0, atol=1e-16)  # the hand derivative
    d2 = np.imag(dx(THETA + step * 1j)) / step
    np.testing.assert_allclose(mo.x_dot, d1 * omega, rtol=0, atol=1e-13)
    np.testing.assert_allclose(mo.x_ddot, d2 * omega**2 + d1 * alpha, rtol=0, atol=1e-12)

    # the rod angle's rates the same way: beta' = lambda cos / sqrt(1 - lambda^2 sin^2)
    def dbeta(th: np.ndarray) -> np.ndarray:
        return R / L * np.cos(th) / np.sqrt(1.0 - (R / L * np.sin(th)) ** 2)

    b1 = np.imag(np.arcsin(R / L * np.sin(THETA + step * 1j))) / step
    np.testing.assert_allclose(b1, dbeta(THETA), rtol=0, atol=1e-15)
    b2 = np.imag(dbeta(THETA + step * 1j)) / step
    np.testing.assert_allclose(mo.beta_dot, b1 * omega, atol=1e-12)
    np.testing.assert_allclose(mo.beta_ddot, b2 * omega**2 + b1 * alpha, atol=1e-10)
    gx, gz = mo.rod_com[:2]
    cx, cz = mo.crank_pin[:2]
    np.testing.assert_allclose(np.hypot(gx - cx, gz - cz), MASSES["rod_com"], atol=1e-15)
    np.testing.assert_allclose(np.hypot(mo.x - cx, cz), L, atol=1e-15)


def test_the_equivalent_tusi_angle_puts_the_piston_at_the_same_place() -> None:
    phi = tusi_equivalent_angle(THETA, R, L)
    np.testing.assert_allclose(R * np.cos(phi), _x(THETA) - L, atol=1e-15)
    # the same stroke: down (phi in [0, pi]) while theta is in [0, pi]
    inner = (THETA > 1e-9) & (np.abs(THETA - math.pi) > 1e-9) & (THETA < 2 * math.pi - 1e-9)
    assert np.all(np.sign(np.sin(phi[inner])) == np.sign(np.sin(THETA[inner])))


def test_reduced_inertia_by_hand_at_two_angles() -> None:
    model = SliderCrankModel(PARAMS)
    j0, j90 = model.terms(np.array([0.0, math.pi / 2])).J
    # theta = 0: piston at rest, the rod turns about the piston pin at beta' = lambda theta'
    a_pin = L - MASSES["rod_com"]
    hand0 = 0.02 + (MASSES["rod_inertia"] + MASSES["rod_mass"] * a_pin**2) * (R / L) ** 2
    # theta = 90 deg: beta' = 0, rod and piston translate with the crank pin's speed R theta'
    hand90 = 0.02 + (MASSES["rod_mass"] + MASSES["piston_mass"]) * R**2
    assert j0 == pytest.approx(hand0, rel=1e-14)
    assert j90 == pytest.approx(hand90, rel=1e-14)


def _energy(theta: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """T + V of the slider-crank from the kinematics alone (not from the derivation)."""
    mo = motion(theta, omega, 0.0, R, L, MASSES["rod_com"])
    _, gz, gvx, gvz, _, _ = mo.rod_com
    kinetic = 0.5 * (
        PARAMS.crank_inertia * omega**2
        + MASSES["rod_mass"] * (gvx**2 + gvz**2)
        + MASSES["rod_inertia"] * mo.beta_dot**2
        + MASSES["piston_mass"] * mo.x_dot**2
    )
    return kinetic + MASSES["rod_mass"] * PARAMS.gravity * gz


def test_the_equation_of_motion_conserves_the_energy_of_the_kinematics() -> None:
    model = SliderCrankModel(PARAMS)

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        return [y[1], float(model.acceleration(y[0], y[1]))]

    sol = solve_ivp(
        rhs, (0.0, 1.0), [0.3, 25.0], method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True
    )
    assert sol.success
    t = np.linspace(0.0, 1.0, 2001)
    theta, omega = sol.sol(t)
    assert theta[-1] - theta[0] > 3 * 2 * math.pi  # several revolutions of varying speed
    assert np.ptp(omega) > 0.1  # the speed really varies with J(theta)
    energy = _energy(theta, omega)
    # DOP853 at rtol 1e-12 over ~4 revolutions: the drift stays near 1e-11 of E; a wrong
    # J' or V' in the derivation breaks it at the 1e-3 level (the speed ripple's size)
    assert np.ptp(energy) / energy[0] < 1e-9


def test_newton_euler_agrees_with_lagrange() -> None:
    model = SliderCrankModel(PARAMS)
    omega = 20.0 + 5.0 * np.sin(THETA)
    alpha = 300.0 * np.cos(2.0 * THETA)
    force = -150.0 + 80.0 * np.cos(THETA)
    loads = slider_crank_loads(PARAMS, THETA, omega, alpha, force)
    lagrange = model.shaft_torque(THETA, omega, alpha, force)
    scale = np.max(np.abs(lagrange))
    np.testing.assert_allclose(loads.shaft_torque, lagrange, rtol=0, atol=1e-12 * scale)
    # the whole mechanism: ground reactions + gas + weights = sum of m a (shaking force)
    mo = loads.motion
    gax, gaz = mo.rod_com[4:]
    fx = loads.force_O[0] + force
    fz = loads.force_O[1] + loads.side_force - (MASSES["rod_mass"] + MASSES["piston_mass"]) * 9.81
    np.testing.assert_allclose(
        fx,
        MASSES["rod_mass"] * gax + MASSES["piston_mass"] * mo.x_ddot,
        atol=1e-12 * np.max(np.abs(fx)),
    )
    np.testing.assert_allclose(fz, MASSES["rod_mass"] * gaz, atol=1e-12 * np.max(np.abs(fx)))


def test_side_force_is_the_gas_force_times_tan_beta_plus_inertia() -> None:
    force = -400.0 * np.cos(0.5 * THETA) ** 2
    bare = SliderCrankParameters(R, L, 0.06, 0.0, 0.0, 0.0, 0.0, 9.81)
    n = slider_crank_loads(bare, THETA, 40.0, 0.0, force).side_force
    tan_beta = np.tan(motion(THETA, 0.0, 0.0, R, L).beta)
    np.testing.assert_allclose(n, -force * tan_beta, rtol=0, atol=1e-12 * 400)
    # a piston mass on a massless rod: N = m_p g + (m_p x'' - F) tan(beta) (two-force rod)
    heavy = SliderCrankParameters(R, L, 0.06, 0.0, 0.0, 0.3, 0.0, 9.81)
    loads = slider_crank_loads(heavy, THETA, 40.0, 150.0, force)
    hand = 0.3 * 9.81 + (0.3 * loads.motion.x_ddot - force) * tan_beta
    np.testing.assert_allclose(loads.side_force, hand, rtol=0, atol=1e-12 * 400)


def _bare_tusi(**extra: float):
    zero = [
        f"mass.{k}=0"
        for k in (
            "piston_mass",
            "piston_inertia",
            "aux_stone_mass",
            "aux_stone_inertia",
            "crank_inertia",
            "output1_inertia",
            "output2_inertia",
        )
    ]
    return preset_config(
        "paper", ["environment.gravity=9.81", *zero, *(f"{k}={v}" for k, v in extra.items())]
    )


@pytest.mark.parametrize("offset", [0.0, 0.01])
def test_tusi_guide_load_has_no_gas_part(offset: float) -> None:
    cfg = _bare_tusi(**{"geometry.piston_com_offset": offset})
    phi = np.linspace(0.0, 2.0 * math.pi, 73)
    force = 250.0 - 400.0 * np.sin(phi) + 60.0 * np.cos(3 * phi)
    r = cfg.geometry.crank_radius
    for split in ("mbs", "axial"):
        tl = tusi_loads(cfg, phi, 20.0, 0.0, force, split)
        # no inertia: the piston unit's lateral load (guide + pin) is zero at every angle
        assert np.all(tl.lateral_piston == 0.0)
        # and the block gets the gas torque Q = -2 r F sin(phi) through the guides
        np.testing.assert_allclose(
            -tl.reactions["shaft_torque"], -2 * r * force * np.sin(phi), atol=1e-12 * 700 * r
        )
    # hand solution (module docstring): the multibody split loads the cylinder guide with
    # F sin(2 phi); the axial split leaves it none and loads the stone's groove with F
    mbs = tusi_loads(cfg, phi, 20.0, 0.0, force, "mbs").reactions
    axial = tusi_loads(cfg, phi, 20.0, 0.0, force, "axial").reactions
    np.testing.assert_allclose(mbs["guide_piston_normal"], force * np.sin(2 * phi), atol=1e-11)
    np.testing.assert_allclose(mbs["guide_stone_normal"], -force * np.cos(2 * phi), atol=1e-11)
    np.testing.assert_allclose(axial["guide_piston_normal"], 0.0, atol=1e-11)
    np.testing.assert_allclose(axial["guide_stone_normal"], force, atol=1e-11)


def test_tusi_newton_euler_agrees_with_the_rigid_lagrange_model() -> None:
    cfg = preset_config(
        "paper",
        ["geometry.piston_com_offset=0.01", "mass.piston_mass=1.7", "mass.aux_stone_mass=0.4"],
    )
    phi = np.linspace(0.0, 2.0 * math.pi, 61)
    omega, alpha = 18.0 + 3.0 * np.cos(phi), 40.0 * np.sin(2 * phi)
    force = 120.0 * np.cos(phi)
    tl = tusi_loads(cfg, phi, omega, alpha, force, "mbs")
    terms = RigidModel(cfg).terms(phi)
    r = cfg.geometry.crank_radius
    delivered = (
        -2 * r * force * np.sin(phi) - terms.J * alpha - 0.5 * terms.dJ * omega**2 - terms.dV
    )
    scale = np.max(np.abs(delivered))
    np.testing.assert_allclose(-tl.reactions["shaft_torque"], delivered, atol=1e-12 * scale)


#: Reaction accuracy of the multibody model, relative to its largest reaction: the
#: index-3 multipliers carry a noise floor of 4e-6 to 7e-6 (tests/mbs/test_reaction_split.py);
#: 3x margin.
MBS_FLOOR = 2e-5


def test_tusi_loads_match_the_multibody_reaction_columns() -> None:
    cfg = preset_config(
        "paper",
        [
            'simulation.model="mbs"',
            "simulation.t_end=0.3",
            "mass.piston_mass=1.6",
            "geometry.piston_com_offset=0.008",
            "load.output2_torque=3.0",
            "mass.block_inertia=0.05",
            "mass.output1_inertia=0.05",
            "mass.output2_inertia=0.05",
            "mass.crank_inertia=0.02",
            "mass.piston_inertia=0.01",
            "mass.aux_stone_inertia=0.01",
        ],
    )
    res = simulate_mbs(cfg)
    # the load decelerates the block (J is constant in the Tusi couple: alpha = -T / J)
    assert np.min(np.abs(res["alpha_block"])) > 5.0
    tl = tusi_loads(cfg, res["phi_block"], res["omega_block"], res["alpha_block"], 0.0, "mbs")
    scale = max(float(np.max(np.abs(res[k]))) for k in REACTION_COLUMNS)
    for name in REACTION_COLUMNS:
        if name.startswith("torque_"):
            continue
        np.testing.assert_allclose(
            tl.reactions[name], res[name], atol=MBS_FLOOR * scale, err_msg=name
        )


def test_shaking_orders_of_a_rotating_and_a_reciprocating_force() -> None:
    th = np.linspace(0.0, 2.0 * math.pi, 64, endpoint=False)
    rotating = (5.0 * np.cos(2 * th + 0.3), 5.0 * np.sin(2 * th + 0.3))
    orders = shaking_orders(*rotating)
    assert orders[2] == pytest.approx(5.0, rel=1e-13)
    assert max(orders[:2] + orders[3:]) < 1e-13
    orders = shaking_orders(3.0 * np.cos(th) + 1.0, 0.0 * th)
    assert orders[1] == pytest.approx(3.0, rel=1e-13) and orders[0] == pytest.approx(1.0)


def _given(phi: np.ndarray) -> np.ndarray:
    return -300.0 * np.sin(phi) - 80.0 * np.sin(2 * phi)


def test_comparison_orders_inertia_and_indicated_work() -> None:
    cfg = preset_config("shop-air")
    cmp = slider_crank_comparison(cfg, 0.3, speed=40.0, gas_force=_given, points=720)
    t, s = cmp.results["tusi"], cmp.results["slider_crank"]
    m = cfg.mass
    r = cfg.geometry.crank_radius
    # Tusi: the piston unit and the stone run on the crank circle at 2 Omega on opposite
    # sides of E: only order 2, of (m_p - m_s) r (2 Omega)^2
    assert t["shaking_orders"][2] == pytest.approx(
        (m.piston_mass - m.aux_stone_mass) * 4 * r * 1600
    )
    assert max(t["shaking_orders"][1:2] + t["shaking_orders"][3:]) < 1e-9
    # and its reduced inertia is constant (m_p (s'^2 + s^2) = 4 r^2 m_p): no variation
    assert t["reduced_inertia"]["variation"] < 1e-14
    # the same mean reduced inertia by construction, the same indicator diagram: the
    # indicated power agrees to the quadrature error of 720 points
    assert s["reduced_inertia"]["mean"] == pytest.approx(t["reduced_inertia"]["mean"], rel=1e-12)
    assert s["indicated_power"] == pytest.approx(t["indicated_power"], rel=1e-4)
    # the slider-crank's shaking force: primary (m_p + m_r) R Omega^2 (x-semi-axis of the
    # reciprocating plus the rotating part of a uniform rod), secondary near lambda of it
    big_r = 2 * r
    assert s["shaking_orders"][1] == pytest.approx(
        (m.piston_mass + m.aux_stone_mass) * big_r * 1600, rel=1e-9
    )


def test_equal_masses_balance_the_tusi_engine() -> None:
    cfg = preset_config("shop-air", ["mass.aux_stone_mass=0.25"])
    cmp = slider_crank_comparison(cfg, 0.25, speed=60.0, gas_force=_given, points=360)
    assert max(cmp.results["tusi"]["shaking_orders"][1:]) < 1e-9


def test_friction_losses_follow_the_loads() -> None:
    cfg = preset_config(
        "shop-air",
        [
            "friction.guide=0.1",
            "geometry.guide_length=0.03",
            "friction.block_bearing=0.002",
            "friction.block_bearing_radius=0.01",
        ],
    )
    cmp = slider_crank_comparison(cfg, 0.25, speed=40.0, gas_force=_given, points=360)
    c = cmp.columns
    mo = motion(c["angle"], 40.0, 0.0, 0.0375, 0.15)
    np.testing.assert_allclose(
        c["slider_power_loss_cylinder_wall"],
        0.1 * np.abs(c["slider_side_force"]) * np.abs(mo.x_dot),
        rtol=1e-12,
    )
    np.testing.assert_allclose(
        c["tusi_power_loss_block_bearing"], 0.002 * 0.01 * c["tusi_force_O"] * 40.0, rtol=1e-12
    )
    s = cmp.results["slider_crank"]
    assert 0.0 < s["mechanical_efficiency"] < 1.0
    with pytest.raises(ConfigError, match="geometry.guide_length"):
        slider_crank_comparison(
            preset_config("shop-air", ["friction.guide=0.1"]),
            0.25,
            speed=40.0,
            gas_force=_given,
            points=36,
        )


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"rod_ratio": 1.0}, "rod_ratio"),
        ({"rod_ratio": 0.25, "speed": -1.0}, "speed"),
        ({"rod_ratio": 0.25, "split": "half"}, "split"),
        ({"rod_ratio": 0.25, "points": 3}, "points"),
        ({"rod_ratio": 0.25, "rod_mass": -1.0}, "rod_mass"),
    ],
)
def test_bad_arguments_are_config_errors(kwargs: dict, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        slider_crank_comparison(preset_config("shop-air"), gas_force=_given, **kwargs)


def test_without_air_the_engines_run_on_their_inertia_alone() -> None:
    cfg = preset_config("paper", ["environment.gravity=0"])  # no [pneumatics]
    cmp = slider_crank_comparison(cfg, 0.25, points=72)
    assert cmp.results["gas_force"].startswith("none")
    assert cmp.speed == 20.0  # initial.omega_block
    c = cmp.columns
    assert np.all(c["tusi_gas_force"] == 0.0) and np.all(c["slider_side_force_gas"] == 0.0)
    # the multibody split's closed form with equal masses (tests/mbs/test_reaction_split.py):
    # no guide loads at constant speed
    assert np.max(np.abs(c["tusi_guide_piston_normal"])) < 1e-12
    # no gas work, no mean torque: no torque fluctuation ratio (null in summary.json)
    for engine in ("tusi", "slider_crank"):
        assert math.isnan(cmp.results[engine]["torque"]["fluctuation"])
    assert cmp.message.endswith("torque fluctuation none (no mean torque) vs none (no mean torque)")


@pytest.mark.slow
def test_command_line(tmp_path: Path, capsys) -> None:
    out = tmp_path / "sc"
    code, stdout, err = run(
        capsys,
        "slider-crank",
        "shop-air",
        "--speed",
        "30",
        "--points",
        "72",
        "--rod-ratio",
        "0.3",
        "--out",
        str(out),
    )
    assert code == 0, err
    assert stdout.startswith("slider-crank (lambda 0.3) vs Tusi at 30 rad/s")
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["slider_crank"]["rod_ratio"] == pytest.approx(0.3)
    assert "cyclic steady state" in summary["gas_force"]
    for name in ("side_force", "friction_loss", "shaking_orders", "inertia_torque"):
        assert (out / "figures" / f"{name}.png").stat().st_size > 1000
    manifest = json.loads((out / "rotcyl.json").read_text(encoding="utf-8"))
    doc = manifest["columns"]["slider_crank.csv"]
    header = (out / "slider_crank.csv").read_text(encoding="utf-8").splitlines()[0].split(",")
    assert list(doc) == header and not [c for c, d in doc.items() if d["meaning"] == "?"]
    # a given profile: F = -300 sin(phi) on a 5 deg grid, as force and as pressures
    phi = np.linspace(0.0, 2.0 * math.pi, 73)
    (tmp_path / "f.csv").write_text(
        "phi,force\n" + "".join(f"{float(p)!r},{-300 * math.sin(p)!r}\n" for p in phi),
        encoding="utf-8",
    )
    area = 0.25 * math.pi * 0.032**2
    (tmp_path / "p.csv").write_text(
        "phi,p1,p2\n"
        + "".join(f"{float(p)!r},{4e5!r},{4e5 - 300 * math.sin(p) / area!r}\n" for p in phi),
        encoding="utf-8",
    )
    cmp = slider_crank_comparison(
        preset_config("shop-air"), 0.25, speed=30.0, points=72, gas_force=lambda p: -300 * np.sin(p)
    )
    for name in ("f", "p"):
        code, _, err = run(
            capsys,
            "slider-crank",
            "shop-air",
            "--speed",
            "30",
            "--points",
            "72",
            "--gas-force",
            str(tmp_path / f"{name}.csv"),
            "--out",
            str(tmp_path / f"out_{name}"),
        )
        assert code == 0, err
        got = json.loads((tmp_path / f"out_{name}" / "summary.json").read_text(encoding="utf-8"))
        # linear interpolation of a sine on a 5 deg grid: at most (0.087^2 / 8) 300 N = 0.3 N
        assert got["slider_crank"]["side_force_gas_peak"] == pytest.approx(
            cmp.results["slider_crank"]["side_force_gas_peak"], abs=0.3 * math.tan(0.26)
        )
        assert got["gas_force_peak"] == pytest.approx(300.0, abs=0.3)
    (tmp_path / "bad.csv").write_text("angle,force\n0,1\n", encoding="utf-8")
    code, _, err = run(
        capsys,
        "slider-crank",
        "shop-air",
        "--speed",
        "30",
        "--gas-force",
        str(tmp_path / "bad.csv"),
        "--out",
        str(tmp_path / "b"),
    )
    assert code == 2 and "--gas-force" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "b").exists()
    code, _, err = run(
        capsys, "slider-crank", "paper", "--points", "36", "--out", str(tmp_path / "paper")
    )
    assert code == 0 and (tmp_path / "paper" / "slider_crank.csv").exists(), err
    with pytest.raises(SystemExit) as exc:  # argparse refuses it before any work
        run(capsys, "slider-crank", "shop-air", "--rod-ratio", "2", "--out", str(tmp_path / "q"))
    assert exc.value.code == 2 and "--rod-ratio" in capsys.readouterr().err


@pytest.mark.slow
def test_a_warm_start_compiles_the_cached_derivation_without_sympy(tmp_path: Path) -> None:
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from rotcyl.conventional.numeric import SliderCrankModel, SliderCrankParameters\n"
        "m = SliderCrankModel(SliderCrankParameters(0.03, 0.1, 0.05, 0.1, 1e-4, 0.2, 0.01, 9.81))\n"
        "print(float(m.terms(0.0).J), 'sympy' in sys.modules)\n"
    )
    env = {**__import__("os").environ, "ROTCYL_CACHE_DIR": str(tmp_path / "cache")}
    outs = [
        subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
        ).stdout.split()
        for _ in range(2)
    ]
    assert outs[0][1] == "True" and outs[1][1] == "False"  # cold derives, warm does not
    assert outs[0][0] == outs[1][0]
    assert len(list((tmp_path / "cache").glob("slider-crank-*.json"))) == 1


def test_the_api_function_is_not_shadowed_by_a_subpackage() -> None:
    import rotcyl
    import rotcyl.conventional  # noqa: F401 - the import under test
    import rotcyl.studies.slider_crank.study  # noqa: F401

    assert callable(rotcyl.slider_crank)
    assert rotcyl.slider_crank.__module__.startswith("rotcyl.api.")  # the front door's
