"""Rigid simulation against closed forms: energy conservation, the energy integral of a
free run, its period by quadrature, exponential run-down, constant-torque spin-up, and
convergence under tolerance refinement."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from helpers import hand_J_V
from rotcyl.config.parameters import preset_config
from rotcyl.errors import SolverError
from rotcyl.results import sample_times
from rotcyl.rigid.numeric import RigidModel
from rotcyl.rigid.simulate import simulate_rigid

R = 0.075 / 4
J_PAPER = 1 + 1 + 1 + 4 * 1 + 0.25 * 1 + 1 + 4 * R**2 * (1 + 1)  # hand sum, paper values




#: Both kernels of ``simulation.kernel``: the closed forms hold through each (the default,
#: "auto", is the compiled one for a frictionless rigid run).
KERNELS = ["compiled", "numpy"]


def revolutions(n, omega=20.0):
    return n * 2 * np.pi / omega


@pytest.mark.parametrize(
    "overrides",
    [
        [],  # symmetric paper case
        ["geometry.piston_com_offset=0.012"],
        ["geometry.piston_com_offset=-0.02", "mass.piston_mass=2.0", "mass.aux_stone_mass=0.3"],
    ],
    ids=["symmetric", "offset", "offset-unequal-masses"],
)
@pytest.mark.parametrize("kernel", KERNELS)
def test_free_run_conserves_energy_over_100_revolutions(overrides, kernel):
    t_end = revolutions(100)
    c = preset_config(
        "paper",
        [
            *overrides,
            f"simulation.kernel={kernel}",
            f"simulation.t_end={t_end}",
            "simulation.output_dt=0.002",
            "simulation.rtol=1e-12",
            "simulation.atol=1e-12",
        ],
    )
    res = simulate_rigid(c)
    assert res.energy_balance_residual() <= 1e-9
    # the closed form of a free run: 1/2 J(phi) w^2 + V(phi) = E0
    J, V = hand_J_V(res["phi_block"], c)
    e0 = 0.5 * J[0] * 20.0**2 + V[0]
    w_exact = np.sqrt(2 * (e0 - V) / J)
    np.testing.assert_allclose(res["omega_block"], w_exact, rtol=1e-9)
    assert res["phi_block"][-1] > 2 * np.pi * 99


def test_symmetric_paper_case_keeps_its_speed(paper_config):
    res = simulate_rigid(paper_config)
    np.testing.assert_allclose(res["omega_block"], 20.0, rtol=1e-12)
    np.testing.assert_allclose(res["phi_block"], 20.0 * res.t, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(res["reduced_inertia"], J_PAPER, rtol=1e-14)


@pytest.mark.parametrize("kernel", KERNELS)
def test_free_run_period_matches_quadrature(kernel):
    """Period of one revolution: T = integral of dphi / w(phi) from the energy integral."""
    c = preset_config(
        "paper",
        [
            f"simulation.kernel={kernel}",
            "geometry.piston_com_offset=0.03",
            "mass.piston_mass=40",
            "simulation.t_end=1.0",
            "simulation.output_dt=0.0005",
        ],
    )
    res = simulate_rigid(c)
    J0, V0 = hand_J_V(0.0, c)
    e0 = 0.5 * J0 * 400.0 + V0

    def inv_speed(phi):
        J, V = hand_J_V(phi, c)
        return 1.0 / np.sqrt(2 * (e0 - V) / J)

    period, _ = quad(inv_speed, 0.0, 2 * np.pi, epsabs=1e-14, epsrel=1e-13)
    # time at which phi reaches 2 pi, by cubic Hermite interpolation of the samples
    phi, w, t = res["phi_block"], res["omega_block"], res.t
    k = int(np.searchsorted(phi, 2 * np.pi))
    from scipy.interpolate import CubicHermiteSpline

    t_hit = CubicHermiteSpline(phi[k - 2 : k + 2], t[k - 2 : k + 2], 1.0 / w[k - 2 : k + 2])(
        2 * np.pi
    )
    assert float(t_hit) == pytest.approx(period, rel=1e-9)
    assert np.ptp(w) > 0.05  # this case really does oscillate


@pytest.mark.parametrize("kernel", KERNELS)
def test_viscous_run_down_is_exponential(kernel):
    b = 0.8
    c = preset_config(
        "paper",
        [
            f"damping.block={b}",
            "simulation.t_end=10.0",
            "simulation.output_dt=0.01",
            f"simulation.kernel={kernel}",
        ],
    )
    res = simulate_rigid(c)
    exact = 20.0 * np.exp(-b * res.t / J_PAPER)
    np.testing.assert_allclose(res["omega_block"], exact, rtol=1e-9)
    dissipated = 0.5 * J_PAPER * (20.0**2 - exact**2)
    np.testing.assert_allclose(res["energy_dissipated"], dissipated, rtol=1e-8, atol=1e-9)
    assert res.energy_balance_residual() < 1e-9


@pytest.mark.parametrize("kernel", KERNELS)
def test_constant_drive_spins_up_linearly(kernel):
    T = 3.0
    c = preset_config(
        "paper",
        [
            f"simulation.kernel={kernel}",
            f"load.block_drive_torque={T}",
            "load.output1_torque=1.0",
            "load.output2_torque=0.5",
            "initial.omega_block=0.0",
        ],
    )
    res = simulate_rigid(c)
    net = T - 0.5 - 0.5 * 1.0  # T_d - T_2 - i_g T_1
    np.testing.assert_allclose(res["omega_block"], net * res.t / J_PAPER, atol=1e-10)
    np.testing.assert_allclose(
        res["work_external"], 0.5 * net**2 * res.t**2 / J_PAPER, rtol=1e-9, atol=1e-12
    )
    assert res.energy_balance_residual() < 1e-9


def test_start_from_rest_under_gravity_swings_like_a_pendulum():
    """m_p > m_s: V = dm g r sin 2phi. Released at rest away from the minimum, it swings
    back and forth; energy stays balanced and the speed changes sign."""
    c = preset_config(
        "paper",
        [
            "mass.piston_mass=200",
            "initial.omega_block=0.0",
            "initial.phi_block=0.2",
            "simulation.t_end=5.0",
        ],
    )
    res = simulate_rigid(c)
    assert res["omega_block"].min() < 0 < res["omega_block"].max()
    assert res.energy_balance_residual() < 1e-8


def test_kinematic_couplings_at_every_sample():
    c = preset_config(
        "paper",
        ["geometry.piston_com_offset=0.01", "damping.piston=5", "transmission.gear_ratio=0.37"],
    )
    res = simulate_rigid(c)
    np.testing.assert_array_equal(res["omega_crank"], 2 * res["omega_block"])
    np.testing.assert_array_equal(res["phi_crank"], 2 * res["phi_block"])
    np.testing.assert_allclose(res["omega_out1"], 0.37 * res["omega_block"], rtol=1e-15)
    np.testing.assert_array_equal(res["omega_out2"], res["omega_block"])


@pytest.mark.parametrize("kernel", KERNELS)
def test_energy_balance_with_everything_on(kernel):
    c = preset_config(
        "paper",
        [
            f"simulation.kernel={kernel}",
            "geometry.piston_com_offset=0.01",
            "mass.piston_mass=3",
            "damping.piston=20",
            "damping.block=0.1",
            "damping.crank=0.05",
            "damping.output=0.02",
            "load.output1_torque=2",
            "load.output2_torque=1",
            "load.block_drive_torque=5",
        ],
    )
    res = simulate_rigid(c)
    assert res.energy_balance_residual() < 1e-9
    assert res["energy_dissipated"][-1] > 0 and np.all(np.diff(res["energy_dissipated"]) >= -1e-12)


def test_alpha_column_is_the_derivative_of_omega():
    c = preset_config("paper", ["geometry.piston_com_offset=0.05", "mass.piston_mass=30"])
    res = simulate_rigid(c)
    w, dt = res["omega_block"], res.t[1] - res.t[0]
    # five-point central difference: truncation ~ dt^4 |w^(5)| / 30 ~ 1e-12 * (2 w)^4 |alpha|
    fd = (w[:-4] - 8 * w[1:-3] + 8 * w[3:-1] - w[4:]) / (12 * dt)
    np.testing.assert_allclose(
        fd, res["alpha_block"][2:-2], atol=1e-6 * np.max(np.abs(res["alpha_block"]))
    )


@pytest.mark.parametrize("kernel", KERNELS)
def test_error_converges_under_tolerance_refinement(kernel):
    overrides = [
        "geometry.piston_com_offset=0.05",
        "mass.piston_mass=30",
        "simulation.t_end=3.0",
        f"simulation.kernel={kernel}",
    ]
    errors = []
    for rtol in (1e-5, 1e-7, 1e-9, 1e-11):
        c = preset_config("paper", [*overrides, f"simulation.rtol={rtol}", "simulation.atol=1e-14"])
        res = simulate_rigid(c, method="RK45")
        J, V = hand_J_V(res["phi_block"], c)
        exact = np.sqrt(2 * (0.5 * J[0] * 400 + V[0] - V) / J)
        errors.append(np.max(np.abs(res["omega_block"] - exact)) / 20.0)
    assert all(a > b for a, b in zip(errors, errors[1:], strict=False)), errors
    assert errors[-1] < 1e-9 < errors[0]


def test_solver_failure_raises(monkeypatch, paper_config):
    """The numpy kernel's right-hand side broken (the compiled one: tests/rigid/test_compiled.py)."""

    def broken(self, t, y):
        return [np.nan, np.nan, np.nan, np.nan]

    monkeypatch.setattr(RigidModel, "rhs", broken)
    with pytest.raises(SolverError, match="solve_ivp failed"):
        simulate_rigid(paper_config.with_values({"simulation.kernel": "numpy"}))


def test_sample_grid():
    np.testing.assert_allclose(sample_times(1.0, 0.25), [0, 0.25, 0.5, 0.75, 1.0])
    t = sample_times(1.0, 0.3)
    assert t[-1] == 1.0 and len(t) == 5
