"""Tests of the independent Exudyn multibody model (``simulation.model = "mbs"``).

The oracles are derived by hand in this file: the reduced inertia J(phi), the potential
V(phi), the loop-closure kinematics and the 1-DOF equation of motion. Nothing is taken
from ``rotcyl.rigid.derive`` or ``rotcyl.rigid.numeric``.

    J(phi) = I_b + I_p + I_s + 4 I_c + ig^2 I_o1 + I_o2
             + m_p (4r^2 + 4 r e cos phi + e^2) + 4 r^2 m_s
    V(phi) = g [(m_p - m_s) r sin 2phi + m_p e sin phi]
    J phi'' + J'/2 phi'^2 + V' + c(phi) phi' = Q
    c(phi) = b_p 4 r^2 sin^2 phi + b_b + 4 b_c + b_o (1 + ig^2),   Q = T_d - T_2 - ig T_1
"""

from __future__ import annotations

import math
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest
from exudyn import itemInterface as eii
from scipy.integrate import solve_ivp

from rotcyl.config.parameters import EngineConfig, preset_config
from rotcyl.mbs import REACTION_COLUMNS, build_mbs, constraint_analysis, simulate_mbs
from rotcyl.mbs.analysis import constraint_jacobian
from rotcyl.results import BASE_COLUMNS, SimulationResult

#: Module fixtures of whole runs (or derivations) that every test here shares: the
#: module runs in make test, not in make test-fast.
pytestmark = pytest.mark.slow

TOL = 1e-6  # relative accuracy of speeds and piston velocity at the default step
#: relative accuracy of the reactions (Lagrange multipliers are second order like the
#: states, with a larger error constant: ~1.5e-6 of the largest reaction at the default step)
REACTION_TOL = 5e-6

MBS = ['simulation.model="mbs"']
#: the paper case (symmetric: the speed is exactly constant)
PAPER = MBS
#: piston centre of mass off the pin, unequal masses, small inertias: the speed varies
OFFSET = [
    *MBS,
    "geometry.piston_com_offset=0.01",
    "mass.piston_mass=2.0",
    "mass.aux_stone_mass=0.5",
    "mass.block_inertia=0.05",
    "mass.piston_inertia=0.01",
    "mass.aux_stone_inertia=0.02",
    "mass.crank_inertia=0.01",
    "mass.output1_inertia=0.04",
    "mass.output2_inertia=0.03",
]
#: OFFSET plus every damper, the loads and the drive
LOADED = [
    *OFFSET,
    "damping.piston=20.0",
    "damping.block=0.02",
    "damping.crank=0.01",
    "damping.output=0.015",
    "load.output1_torque=0.4",
    "load.output2_torque=0.3",
    "load.block_drive_torque=1.2",
]


def config(overrides: list[str]) -> EngineConfig:
    return preset_config("paper", overrides)


# --------------------------------------------------------------------------- oracles


def params(cfg: EngineConfig) -> SimpleNamespace:
    m = cfg.mass
    return SimpleNamespace(
        r=cfg.geometry.crank_radius,
        e=cfg.geometry.piston_com_offset,
        ig=cfg.transmission.gear_ratio,
        g=cfg.environment.gravity,
        mp=m.piston_mass,
        ms=m.aux_stone_mass,
        Ip=m.piston_inertia,
        Is=m.aux_stone_inertia,
        Ib=m.block_inertia,
        Ic=m.crank_inertia,
        Io1=m.output1_inertia,
        Io2=m.output2_inertia,
        d=cfg.damping,
        load=cfg.load,
    )


def reduced_inertia(p: SimpleNamespace, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """J(phi) [kg m^2] and dJ/dphi."""
    const = p.Ib + p.Ip + p.Is + 4 * p.Ic + p.ig**2 * p.Io1 + p.Io2 + 4 * p.r**2 * p.ms
    j = const + p.mp * (4 * p.r**2 + 4 * p.r * p.e * np.cos(phi) + p.e**2)
    return j, -4 * p.mp * p.r * p.e * np.sin(phi)


def potential(p: SimpleNamespace, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """V(phi) [J] and dV/dphi."""
    v = p.g * ((p.mp - p.ms) * p.r * np.sin(2 * phi) + p.mp * p.e * np.sin(phi))
    dv = p.g * (2 * (p.mp - p.ms) * p.r * np.cos(2 * phi) + p.mp * p.e * np.cos(phi))
    return v, dv


def closed_form_speed(
    p: SimpleNamespace, phi: np.ndarray, phi0: float, omega0: float
) -> np.ndarray:
    """Block speed from energy conservation, 1/2 J w^2 + V = E0 (free run, w > 0)."""
    e0 = 0.5 * reduced_inertia(p, phi0)[0] * omega0**2 + potential(p, phi0)[0]
    return np.sqrt(2 * (e0 - potential(p, phi)[0]) / reduced_inertia(p, phi)[0])


def closed_form_acceleration(p: SimpleNamespace, phi: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """phi'' of the 1-DOF equation of motion [rad/s^2]."""
    j, dj = reduced_inertia(p, phi)
    _, dv = potential(p, phi)
    c = (
        p.d.piston * 4 * p.r**2 * np.sin(phi) ** 2
        + p.d.block
        + 4 * p.d.crank
        + p.d.output * (1 + p.ig**2)
    )
    q = p.load.block_drive_torque - p.load.output2_torque - p.ig * p.load.output1_torque
    return (q - 0.5 * dj * omega**2 - dv - c * omega) / j


def piston_kinematics(
    p: SimpleNamespace, phi, omega, alpha
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pin A (position, acceleration) and piston COM (velocity, acceleration), ground frame."""
    c2, s2 = np.cos(2 * phi), np.sin(2 * phi)
    u = np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    w = np.stack([-np.sin(phi), np.cos(phi)], axis=-1)
    e2 = np.stack([c2, s2], axis=-1)
    de2 = np.stack([-s2, c2], axis=-1)
    a_pin = p.r * (2 * alpha[..., None] * de2 - 4 * omega[..., None] ** 2 * e2)
    v_com = 2 * p.r * omega[..., None] * de2 + p.e * omega[..., None] * w
    a_com = a_pin + p.e * (alpha[..., None] * w - omega[..., None] ** 2 * u)
    return a_pin, v_com, a_com


def reference_speed(cfg: EngineConfig, t: np.ndarray) -> np.ndarray:
    """Independent 1-DOF reference: solve_ivp (DOP853, rtol 1e-12) on the hand-derived EOM."""
    p = params(cfg)

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        return [y[1], float(closed_form_acceleration(p, np.array(y[0]), np.array(y[1])))]

    y0 = [cfg.initial.phi_block, cfg.initial.omega_block]
    sol = solve_ivp(rhs, (0.0, t[-1]), y0, method="DOP853", t_eval=t, rtol=1e-12, atol=1e-12)
    assert sol.success
    return sol.y[1]


def rel_err(x: np.ndarray, ref: np.ndarray) -> float:
    return float(np.max(np.abs(x - ref)) / np.max(np.abs(ref)))


@pytest.fixture(scope="module")
def runs() -> dict[str, SimulationResult]:
    """One default-step run of each case, shared by the tests."""
    return {
        name: simulate_mbs(config(over))
        for name, over in (("paper", PAPER), ("offset", OFFSET), ("loaded", LOADED))
    }


# --------------------------------------------------------------------------- result shape


def test_result_contract(runs: dict[str, SimulationResult]) -> None:
    res = runs["paper"]
    assert isinstance(res, SimulationResult)
    assert res.model == "mbs"
    names = list(res.columns)
    assert names[: len(BASE_COLUMNS)] == list(BASE_COLUMNS)
    assert set(REACTION_COLUMNS) <= set(names)
    np.testing.assert_allclose(res.t, np.arange(2001) * 1e-3, rtol=0, atol=1e-12)
    assert all(np.all(np.isfinite(v)) for v in res.columns.values())
    assert res.constraint_residual is not None and res.constraint_residual < 1e-10
    assert res.solver["step"] == pytest.approx(6.25e-5)


def test_uneven_end_time() -> None:
    res = simulate_mbs(config([*OFFSET, "simulation.t_end=0.0105"]))
    np.testing.assert_allclose(res.t, [*(np.arange(11) * 1e-3), 0.0105], atol=1e-12)
    p = params(res.config)
    om = closed_form_speed(p, res["phi_block"], 0.0, 20.0)
    assert rel_err(res["omega_block"], om) < TOL


def test_never_imports_the_lagrange_model() -> None:
    code = (
        "import sys, rotcyl.mbs; "
        "bad = [m for m in ('rotcyl.rigid.derive', 'rotcyl.rigid.numeric', 'rotcyl.rigid.simulate') "
        "if m in sys.modules]; "
        "sys.exit(1 if bad else 0)"
    )
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


# ------------------------------------------------------------------ 1: free run vs closed form


@pytest.mark.parametrize("case", ["paper", "offset"])
def test_free_run_matches_closed_form(runs: dict[str, SimulationResult], case: str) -> None:
    res = runs[case]
    p = params(res.config)
    phi, omega = res["phi_block"], res["omega_block"]
    assert rel_err(omega, closed_form_speed(p, phi, 0.0, 20.0)) < TOL
    _, v_com, _ = piston_kinematics(p, phi, omega, np.zeros_like(phi))
    v = np.stack([res["piston_vx"], res["piston_vz"]], axis=1)
    assert float(np.max(np.abs(v - v_com)) / np.max(np.abs(v_com))) < TOL
    # the stroke coordinate and the shafts follow the loop closure and the gearbox
    np.testing.assert_allclose(res["piston_s"], 2 * p.r * np.cos(phi), rtol=0, atol=1e-12)
    np.testing.assert_allclose(res["phi_crank"], 2 * phi, rtol=0, atol=1e-10)
    np.testing.assert_allclose(res["omega_out1"], p.ig * omega, rtol=1e-9)
    np.testing.assert_allclose(res["omega_out2"], omega, rtol=1e-9)


def test_paper_case_speed_is_constant(runs: dict[str, SimulationResult]) -> None:
    """Symmetric unit-mass case: J and V are constant, so the speed stays 20 rad/s."""
    assert rel_err(runs["paper"]["omega_block"], np.full(2001, 20.0)) < TOL


# --------------------------------------------------------------------------- 2: damped, loaded


@pytest.mark.parametrize(
    "case",
    [
        "loaded",
        # from rest at phi0 = 0.7, spun up by the drive against block damping
        ["initial.omega_block=0.0", "initial.phi_block=0.7", "load.block_drive_torque=2.0"],
        # turning backwards from phi0 = -2
        ["initial.omega_block=-15.0", "initial.phi_block=-2.0", "damping.crank=0.01"],
    ],
    ids=["loaded", "from_rest", "backwards"],
)
def test_run_matches_reference(runs: dict[str, SimulationResult], case: str | list[str]) -> None:
    res = runs["loaded"] if case == "loaded" else simulate_mbs(config([*OFFSET, *case]))
    ig = res.config.transmission.gear_ratio
    omega = reference_speed(res.config, res.t)
    assert rel_err(res["omega_block"], omega) < TOL
    assert rel_err(res["omega_crank"], 2 * omega) < TOL
    assert rel_err(res["omega_out1"], ig * omega) < TOL
    assert rel_err(res["omega_out2"], omega) < TOL
    # it is a real test: the speed changes a lot
    assert omega.max() - omega.min() > 0.3
    assert res.energy_balance_residual() < 1e-6


# --------------------------------------------------------------------------- 3: convergence


def test_step_convergence_order() -> None:
    cfg = config([*OFFSET, "simulation.t_end=1.0"])
    p = params(cfg)
    errors = []
    for step in (5e-4, 2.5e-4, 1.25e-4):  # generalized-alpha: second order
        res = simulate_mbs(cfg, step=step)
        errors.append(
            float(
                np.max(
                    np.abs(res["omega_block"] - closed_form_speed(p, res["phi_block"], 0.0, 20.0))
                )
            )
        )
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(orders - 2.0) <= 0.3), (errors, orders)


# --------------------------------------------------------------------------- 4: energy


def test_energy_conserved_in_free_run(runs: dict[str, SimulationResult]) -> None:
    for case in ("paper", "offset"):
        res = runs[case]
        assert np.all(res["energy_dissipated"] == 0.0) and np.all(res["work_external"] == 0.0)
        assert res.energy_balance_residual() < 1e-7


def test_energy_balance_with_damping(runs: dict[str, SimulationResult]) -> None:
    res = runs["loaded"]
    assert res.energy_balance_residual() < 1e-6
    assert np.all(np.diff(res["energy_dissipated"]) > 0.0)
    # the external work follows the loads and the shaft angles
    cfg, phi = res.config, res["phi_block"]
    ld, ig = cfg.load, cfg.transmission.gear_ratio
    expect = (ld.block_drive_torque - ld.output2_torque - ig * ld.output1_torque) * (phi - phi[0])
    np.testing.assert_allclose(res["work_external"], expect, rtol=1e-9, atol=1e-12)


# --------------------------------------------------------------------------- 5: DOF / redundancy


def test_one_dof_no_redundancy_over_a_revolution() -> None:
    cfg = config(OFFSET)
    phi = np.linspace(0.0, 2 * np.pi, 72, endpoint=False)
    assert np.any(np.isclose(phi, np.pi / 2)) and np.any(np.isclose(phi, 3 * np.pi / 2))
    ana = constraint_analysis(cfg, phi)
    assert ana.n_coordinates == 14 and ana.n_constraints == 13
    assert np.all(ana.degrees_of_freedom == 1)
    assert np.all(ana.redundant_constraints == 0)
    # uniformly regular, not just full rank at the samples
    assert ana.min_singular_value.min() > 0.5 * cfg.geometry.crank_radius


def _alternative(cfg: EngineConfig, phi: float, kind: str) -> np.ndarray:
    """Constraint Jacobian with another choice of the left-out equation."""
    model = build_mbs(cfg, phi0=phi, omega0=0.0)
    mbs, r = model.mbs, cfg.geometry.crank_radius
    ground = mbs.AddMarker(
        eii.MarkerNodeCoordinate(nodeNumber=mbs.AddNode(eii.NodePointGround()), coordinate=0)
    )
    crank_x = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=model.nodes["crank"], coordinate=0))
    mbs.AddObject(
        eii.ObjectConnectorCoordinate(markerNumbers=[ground, crank_x], offset=r)
    )  # x_E = r
    if kind == "bearing_E_z":
        mbs.SetObjectParameter(model.joints["bearing_E_z"], "activeConnector", False)
    elif kind != "none":  # drop a groove normal, keep its rotation lock
        mbs.SetObjectParameter(model.joints[f"guide_{kind}"], "activeConnector", False)
        m0 = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=model.nodes["block"], coordinate=2))
        m1 = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=model.nodes[kind], coordinate=2))
        mbs.AddObject(eii.ObjectConnectorCoordinate(markerNumbers=[m0, m1]))
    mbs.Assemble()
    jac = constraint_jacobian(model)
    return jac[np.any(jac != 0.0, axis=1)]  # inactive connectors give zero rows


@pytest.mark.parametrize(
    ("kind", "singular_at"),
    [
        ("none", None),  # all 12 planar equations: redundant everywhere
        ("bearing_E_z", None),  # dropping E_z instead: singular everywhere
        ("stone", (np.pi / 2, 3 * np.pi / 2)),  # where pin A passes O (s = 0)
        ("piston", (0.0, np.pi)),  # where pin B passes O (a = 0)
    ],
)
def test_other_choices_are_singular(kind: str, singular_at: tuple[float, ...] | None) -> None:
    cfg = config(OFFSET)
    r = cfg.geometry.crank_radius
    phi = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
    smin = np.array(
        [np.linalg.svd(_alternative(cfg, a, kind), compute_uv=False).min() for a in phi]
    )
    if singular_at is None:
        assert np.all(smin < 1e-12 * r)
    else:
        bad = np.any(np.isclose(phi[:, None], np.array(singular_at)[None, :]), axis=1)
        assert np.all(smin[bad] < 1e-12 * r)
        assert np.all(smin[~bad] > 1e-3 * r)


# --------------------------------------------------------------------------- 6: reactions


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """z component of a x b in the (x, z) plane, positive from +x toward +z."""
    return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]


def _newton_euler_residuals(res: SimulationResult, alpha: np.ndarray) -> dict[str, np.ndarray]:
    """Force and moment balance of each body, from the reactions and the closed-form kinematics."""
    p = params(res.config)
    c = res.columns
    phi, omega = c["phi_block"], c["omega_block"]
    u = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    w = np.stack([-np.sin(phi), np.cos(phi)], axis=1)
    e2 = np.stack([np.cos(2 * phi), np.sin(2 * phi)], axis=1)
    pin_a = np.array([p.r, 0.0]) + p.r * e2
    pin_b = np.array([p.r, 0.0]) - p.r * e2
    a_pin, _, a_com = piston_kinematics(p, phi, omega, alpha)
    weight = np.array([0.0, -p.g])
    f_a = np.stack([c["force_pinA_x"], c["force_pinA_z"]], axis=1)
    f_b = np.stack([c["force_pinB_x"], c["force_pinB_z"]], axis=1)
    f_o = np.stack([c["force_O_x"], c["force_O_z"]], axis=1)
    f_e = np.stack([c["force_E_x"], c["force_E_z"]], axis=1)
    n_p, m_p = c["guide_piston_normal"][:, None] * w, c["guide_piston_moment"]
    n_s, m_s = c["guide_stone_normal"][:, None] * u, c["guide_stone_moment"]
    sdot = -2 * p.r * np.sin(phi) * omega
    damp = -p.d.piston * sdot[:, None] * u  # on the piston unit at A
    t1, t2 = c["torque_out1_shaft"], c["torque_out2_shaft"]
    lever = -p.e * u  # A - COM of the piston unit
    return {
        "piston_force": p.mp * a_com - (f_a + n_p + damp + p.mp * weight),
        "piston_moment": p.Ip * alpha - (_cross(lever, f_a + n_p + damp) + m_p),
        "stone_force": p.ms * (-a_pin) - (f_b + n_s + p.ms * weight),  # a_B = -a_A
        "stone_moment": p.Is * alpha - m_s,
        "crank_force": f_e - f_a - f_b,  # massless, centre fixed
        "crank_moment": p.Ic * 2 * alpha
        - (
            _cross(pin_a - [p.r, 0.0], -f_a)
            + _cross(pin_b - [p.r, 0.0], -f_b)
            - p.d.crank * 2 * omega
        ),
        "block_force": f_o - n_p - n_s - damp,  # massless, centre fixed
        "block_moment": p.Ib * alpha
        - (
            p.load.block_drive_torque
            - p.d.block * omega
            + _cross(pin_a, -n_p - damp)
            - m_p
            + _cross(pin_b, -n_s)
            - m_s
            - p.ig * t1
            - t2
        ),
        "out1_moment": p.Io1 * p.ig * alpha
        - (t1 - p.load.output1_torque - p.d.output * p.ig * omega),
        "out2_moment": p.Io2 * alpha - (t2 - p.load.output2_torque - p.d.output * omega),
    }


def test_reactions_newton_euler_constant_speed() -> None:
    """Symmetric case with gravity and unequal inertias: the speed is exactly constant."""
    cfg = config(
        [
            *MBS,
            "mass.piston_mass=1.5",
            "mass.aux_stone_mass=1.5",
            "mass.piston_inertia=0.2",
            "mass.aux_stone_inertia=0.3",
            "mass.block_inertia=0.7",
            "simulation.t_end=0.5",
        ]
    )
    res = simulate_mbs(cfg)
    late = res.t >= 0.005  # the O(step) start transient of the index-3 multipliers is over
    scale = float(np.max(np.abs(np.stack([res[k] for k in REACTION_COLUMNS]))))
    assert scale > 10.0  # the reactions are not trivially small
    for name, value in _newton_euler_residuals(res, np.zeros_like(res.t)).items():
        assert float(np.max(np.abs(value[late]))) < REACTION_TOL * scale, name
        assert float(np.max(np.abs(value))) < 1e-4 * scale, name  # the start transient is small
    # the consequence of leaving out the x equation of the bearing at E
    assert np.all(res["force_E_x"] == 0.0)
    np.testing.assert_allclose(res["force_pinA_x"] + res["force_pinB_x"], 0.0, atol=1e-9 * scale)


@pytest.mark.parametrize("case", ["offset", "loaded"])
def test_reactions_newton_euler_varying_speed(runs: dict[str, SimulationResult], case: str) -> None:
    """Offset piston, damping and loads: the body accelerations follow the 1-DOF equation."""
    res = runs[case]
    p = params(res.config)
    alpha = closed_form_acceleration(p, res["phi_block"], res["omega_block"])
    late = res.t >= 0.005
    assert rel_err(res["alpha_block"][late], alpha[late]) < 1e-5
    scale = float(np.max(np.abs(np.stack([res[k] for k in REACTION_COLUMNS]))))
    for name, value in _newton_euler_residuals(res, alpha).items():
        assert float(np.max(np.abs(value[late]))) < REACTION_TOL * scale, name
        assert float(np.max(np.abs(value))) < 1e-4 * scale, name


# --------------------------------------------------------------------------- failures


def test_singular_system_raises() -> None:
    cfg = config(OFFSET)
    massless = cfg.mass.model_copy(update={k: 0.0 for k in type(cfg.mass).model_fields})
    bad = cfg.model_copy(update={"mass": massless})  # bypasses validation on purpose
    with pytest.raises(RuntimeError, match="mbs solve failed"):
        simulate_mbs(bad)


def test_far_too_large_step_raises() -> None:
    """A fixed step this coarse would "succeed" with a 30 % wrong speed."""
    with pytest.raises(RuntimeError, match="mbs solve failed: the energy balance"):
        simulate_mbs(config([*OFFSET, "simulation.output_dt=0.05"]), step=0.05)


def test_bad_step_is_rejected() -> None:
    with pytest.raises(ValueError, match="step"):
        simulate_mbs(config(OFFSET), step=-1.0)


def test_step_is_fitted_to_output_interval() -> None:
    res = simulate_mbs(config([*OFFSET, "simulation.t_end=0.01"]), step=3e-4)
    assert res.solver["step"] == pytest.approx(2.5e-4)
    assert math.isclose(res.t[-1], 0.01)
