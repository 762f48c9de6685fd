"""Elastic simulation against its oracles: the rigid model (all springs inf, and the limit
k -> inf at the rate theory predicts), energy conservation, closed-form steady states under
load, and a second coordinate set."""

from __future__ import annotations

import numpy as np
import pytest

from rotcyl.config.parameters import SPRINGS, preset_config
from rotcyl.elastic.numeric import ElasticModel
from rotcyl.elastic.simulate import choose_method, initial_state, simulate_elastic
from rotcyl.errors import SolverError
from rotcyl.results import BASE_COLUMNS
from rotcyl.rigid.simulate import simulate_rigid

#: A case in which every spring carries load: the speed varies (offset piston centre, heavy
#: unit), both outputs are loaded and the block is driven.
LOADED = [
    "geometry.piston_com_offset=0.05",
    "mass.piston_mass=30",
    "load.output1_torque=2",
    "load.output2_torque=1",
    "load.block_drive_torque=3",
]
#: Reference stiffnesses, scaled by kappa in the rigid-limit sweeps [N/m, N m/rad]; at
#: kappa = 100 the softest elastic mode (the shafts, ~50 Hz) is 16x the rotation.
REFERENCE = {"rod": 1e5, "output1_shaft": 1e3, "output2_shaft": 1e3}


def stiff(kappa, springs=SPRINGS):
    return [f"stiffness.{s}={REFERENCE[s] * kappa}" for s in springs]


@pytest.mark.parametrize(
    "overrides",
    [
        [],
        [
            *LOADED,
            "damping.piston=3",
            "damping.block=0.2",
            "damping.output=0.05",
            "mass.aux_stone_mass=4",
        ],
    ],
    ids=["paper", "loaded-damped"],
)
def test_all_springs_rigid_reproduce_the_rigid_model(overrides):
    c = preset_config("paper", overrides)
    rigid, elastic = simulate_rigid(c), simulate_elastic(c)
    assert elastic.solver["method"] == "DOP853" and elastic.solver["coordinates"] == ["phi"]
    for name in BASE_COLUMNS:
        scale = max(np.max(np.abs(rigid[name])), 1e-6)  # alpha_block is roundoff in "paper"
        assert np.max(np.abs(elastic[name] - rigid[name])) <= 1e-9 * scale, name
    np.testing.assert_array_equal(elastic["twist_out1_shaft"], 0.0)


def _errors(results, reference, columns):
    return {
        c: np.array(
            [np.max(np.abs(r[c] - reference[c])) / np.max(np.abs(reference[c])) for r in results]
        )
        for c in columns
    }


def _slope(kappas, errors):
    return float(np.polyfit(np.log10(kappas), np.log10(errors), 1)[0])


def test_rigid_limit_quasi_static_start_converges_as_one_over_k():
    """Theory: started on the slow (quasi-static) motion, the springs only deflect by the
    loads they carry, d = F/k, and the motion differs from the rigid one by O(d) = O(1/k):
    log-log slope -1. The next term is O((Omega_h / omega_el)^2) relative, Omega_h the
    harmonics of the slow motion and omega_el the softest elastic mode: ~1.6e-2 at the
    softest springs here, falling 10x per decade, which bends the fitted slope by < 0.005;
    the integration error (rtol 1e-11) is below 1e-3 of the smallest difference. Tested
    to 0.01. Speeds, shaft torques and the rod force all converge, the loads to the rigid
    model's constraint reactions."""
    kappas = np.array([1e2, 1e3, 1e4, 1e5])
    common = [*LOADED, "simulation.t_end=0.3", "simulation.output_dt=0.005"]
    tight = ["simulation.rtol=1e-11", "simulation.atol=1e-13", 'simulation.elastic_method="DOP853"']
    reference = simulate_elastic(preset_config("paper", common + tight))  # all rigid
    rigid = simulate_rigid(preset_config("paper", common + tight))
    np.testing.assert_allclose(reference["omega_block"], rigid["omega_block"], rtol=1e-12)
    runs = [simulate_elastic(preset_config("paper", common + tight + stiff(k))) for k in kappas]
    columns = [
        "omega_block",
        "omega_out1",
        "omega_out2",
        "torque_out1_shaft",
        "torque_out2_shaft",
        "rod_force",
    ]
    errors = _errors(runs, reference, columns)
    print("rigid-limit slopes", {n: round(_slope(kappas, e), 5) for n, e in errors.items()})
    for name, err in errors.items():
        assert np.all(np.diff(np.log10(err)) < 0), (name, err)
        assert _slope(kappas, err) == pytest.approx(-1.0, abs=0.01), (name, err)
    assert errors["omega_block"][-1] < 1e-7


def test_rigid_limit_unstretched_start_rings_as_one_over_sqrt_k():
    """Theory: unstretched at t = 0, the rod takes its load F suddenly and rings about the
    quasi-static deflection with amplitude F/k; the ring's velocity is (F/k) omega_fast
    ~ F / sqrt(k m_p): slope -1/2. The ring is isolated as the difference from the
    quasi-static start (the slow O(1/k) part cancels). On the piston unit's velocity the
    next term is O((Omega/omega_fast)^2) < 5e-3, tested to 0.01. The block feels the ring
    through the rod (torque F 2 r sin phi, response ~ F/(J omega_fast)) and through Coriolis
    (2 m_p x x' Omega, response ~ F 4 r Omega/(J omega_fast^2)): a relative correction
    2 Omega/omega_fast, 0.07 at the softest rod, which steepens its slope by up to 0.05."""
    kappas = np.array([1e2, 1e3, 1e4])
    common = [
        *LOADED,
        "simulation.t_end=0.15",
        "simulation.output_dt=0.0002",
        "simulation.rtol=1e-11",
        "simulation.atol=1e-13",
        'simulation.elastic_method="DOP853"',
    ]
    ring = {"piston_vx": [], "omega_block": []}
    for k in kappas:
        rod = stiff(k, ["rod"])
        loud = simulate_elastic(
            preset_config("paper", [*common, *rod, 'initial.springs="unstretched"'])
        )
        quiet = simulate_elastic(preset_config("paper", [*common, *rod]))
        for name, values in ring.items():
            values.append(np.max(np.abs(loud[name] - quiet[name])) / np.max(np.abs(quiet[name])))
    assert _slope(kappas, ring["piston_vx"]) == pytest.approx(-0.5, abs=0.01), ring
    assert -0.56 <= _slope(kappas, ring["omega_block"]) <= -0.5, ring
    print("ring slopes", _slope(kappas, ring["piston_vx"]), _slope(kappas, ring["omega_block"]))


@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
@pytest.mark.parametrize("start", ["unstretched", "quasi_static"])
@pytest.mark.slow
def test_free_undamped_run_conserves_energy_with_the_elastic_energy(start, kernel):
    """No damping, no load: E_kin + E_gravity + E_elastic is constant. Unstretched, the
    springs ring and their energy swings; the offset and unequal masses make gravity work."""
    c = preset_config(
        "paper",
        [
            "geometry.piston_com_offset=0.02",
            "mass.piston_mass=3",
            "mass.aux_stone_mass=0.5",
            "stiffness.rod=1e6",
            "stiffness.output1_shaft=3e3",
            "stiffness.output2_shaft=5e3",
            f'initial.springs="{start}"',
            "simulation.t_end=0.5",
            "simulation.rtol=1e-12",
            "simulation.atol=1e-14",
            f'simulation.kernel="{kernel}"',
        ],
    )
    res = simulate_elastic(c)
    assert res.solver["kernel"] == kernel
    total = res["energy_kinetic"] + res["energy_potential"]
    drift = np.max(np.abs(total - total[0])) / np.max(np.abs(res["energy_kinetic"]))
    print("energy drift", start, drift, np.ptp(res["energy_elastic"]))
    assert drift <= 1e-8
    assert res.energy_balance_residual() <= 1e-8
    np.testing.assert_array_equal(res["energy_dissipated"], 0.0)
    # the elastic energy is really in the balance: it swings by far more than the residual
    assert np.ptp(res["energy_elastic"]) > 1e4 * drift * np.max(res["energy_kinetic"])
    np.testing.assert_array_less(-1e-15, res["energy_elastic"])


def test_damped_loaded_run_balances_energy():
    c = preset_config(
        "paper",
        [
            *LOADED,
            *stiff(1e2),
            "damping.rod=20",
            "damping.output1_shaft=0.5",
            "damping.output2_shaft=0.3",
            "damping.piston=4",
            "damping.block=0.1",
            "damping.crank=0.05",
            "damping.output=0.02",
            'initial.springs="unstretched"',
            "simulation.t_end=0.5",
            "simulation.rtol=1e-12",
            "simulation.atol=1e-14",
        ],
    )
    res = simulate_elastic(c)
    assert res.energy_balance_residual() <= 1e-8
    assert res["energy_dissipated"][-1] > 0 and np.all(np.diff(res["energy_dissipated"]) >= -1e-12)


@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
def test_steady_loaded_rotation_closed_form_twists_and_torques(kernel):
    """Drive = T_2 + i_g T_1 and a symmetric unit (constant J, constant V): the rigid engine
    turns uniformly, and the elastic one holds constant twists, theta1 - i_g phi = -T_1/k2 and
    theta2 - phi = -T_2/k3 (the outputs lag), carrying torque_out = +T_1, +T_2 (BY the spring ON
    its output), exactly."""
    k2, k3, T1, T2 = 2.0e3, 7.0e3, 2.0, 1.0
    c = preset_config(
        "paper",
        [
            f"stiffness.output1_shaft={k2}",
            f"stiffness.output2_shaft={k3}",
            f"load.output1_torque={T1}",
            f"load.output2_torque={T2}",
            f"load.block_drive_torque={T2 + 0.5 * T1}",
            "simulation.t_end=0.5",
            "simulation.atol=1e-16",  # the twists are states: atol bounds their error
            f'simulation.kernel="{kernel}"',
        ],
    )
    res = simulate_elastic(c)
    assert res.solver["kernel"] == kernel
    np.testing.assert_allclose(res["twist_out1_shaft"], -T1 / k2, rtol=1e-9)
    np.testing.assert_allclose(res["twist_out2_shaft"], -T2 / k3, rtol=1e-9)
    np.testing.assert_allclose(res["torque_out1_shaft"], T1, rtol=1e-9)
    np.testing.assert_allclose(res["torque_out2_shaft"], T2, rtol=1e-9)
    np.testing.assert_allclose(res["omega_out1"], 0.5 * 20.0, rtol=1e-10)
    np.testing.assert_allclose(res["omega_block"], 20.0, rtol=1e-10)


def test_rod_force_in_steady_rotation_closed_form():
    """Symmetric unit turning at Omega: in the block the piston unit obeys
    m_p x'' - m_p x Omega^2 + k1 (x - 2 r cos phi) = -m_p g sin phi, so the rod tension is
    k1 / (k1 - 2 m_p Omega^2) (4 m_p r Omega^2 cos phi - m_p g sin phi): the reciprocating
    inertia (the centre runs on the crank circle at 2 r Omega) and gravity. The block speed
    itself deviates from Omega by O(1/k1) ~ 1e-9 here, far below the 1e-6 tested."""
    k1, w = 1e8, 20.0
    c = preset_config("paper", [f"stiffness.rod={k1}", "simulation.t_end=0.5"])
    res = simulate_elastic(c)
    r, g, phi = 0.075 / 4, 9.81, res["phi_block"]
    expected = k1 / (k1 - 2 * w**2) * (4 * r * w**2 * np.cos(phi) - g * np.sin(phi))
    np.testing.assert_allclose(res["rod_force"], expected, rtol=0, atol=1e-6 * 30.0)
    np.testing.assert_allclose(res["rod_deflection"], res["rod_force"] / k1, rtol=1e-12)
    np.testing.assert_allclose(res["piston_s"] - res["stone_s"], res["rod_deflection"], atol=1e-15)


def test_deflection_and_absolute_coordinates_agree():
    """Second formulation: integrate the absolute coordinates of the printed equations
    instead of the deflection coordinates. The absolute state carries each deflection as a
    small difference of large numbers, so the loads agree to what that leaves (rtol * |x| /
    |d| ~ 1e-6), the motion to the tolerance."""
    c = preset_config(
        "paper",
        [
            *LOADED,
            *stiff(1e2),
            "damping.rod=10",
            "simulation.t_end=0.5",
            "simulation.rtol=1e-11",
            "simulation.atol=1e-13",
        ],
    )
    model = ElasticModel(c)
    a = simulate_elastic(c, model=model, formulation="absolute", method="DOP853")
    b = simulate_elastic(c, model=model, method="DOP853")
    for name in ("omega_block", "omega_out1", "omega_out2", "piston_vx", "piston_vz"):
        np.testing.assert_allclose(a[name], b[name], atol=1e-9 * np.max(np.abs(b[name])))
    for name in ("rod_force", "torque_out1_shaft", "torque_out2_shaft", "energy_elastic"):
        np.testing.assert_allclose(a[name], b[name], atol=1e-6 * np.max(np.abs(b[name])))


def test_columns_and_solver_facts():
    c = preset_config("paper", [*stiff(1e2), "simulation.t_end=0.05"])
    res = simulate_elastic(c)
    assert res.column_names[: len(BASE_COLUMNS)] == list(BASE_COLUMNS)
    for extra in (
        "theta_out1",
        "theta_out2",
        "piston_sdot",
        "rod_deflection",
        "rod_force",
        "twist_out1_shaft",
        "torque_out1_shaft",
        "twist_out2_shaft",
        "torque_out2_shaft",
        "energy_elastic",
    ):
        assert extra in res.columns
    np.testing.assert_allclose(res["phi_crank"], 2 * res["phi_block"])
    for key in ("method", "reason", "f_fast_hz", "f_slow_hz", "finite_springs"):
        assert key in res.solver


def test_integrator_choice_rule():
    """Radau for the steel preset (fast rod mode, unresolved, quiet start); DOP853 for soft
    springs, for an unstretched start (the fast modes ring) and for output_dt that resolves
    the mode; an explicit simulation.elastic_method wins."""

    def choice(name, overrides):
        c = preset_config(name, overrides)
        m = ElasticModel(c)
        q, qd = initial_state(m)
        p, pd = m.to_deflection(q, qd)
        return choose_method(m, np.concatenate((p, pd, [0.0, 0.0])), jacobian=m.jacobian_deflection)

    method, facts = choice("steel", [])
    assert method == "Radau" and facts["reason"].startswith("stiff")
    assert facts["f_fast_hz"] == pytest.approx(3468.7, rel=1e-3)
    assert choice("paper", stiff(1e1))[0] == "DOP853"
    assert choice("steel", ['initial.springs="unstretched"'])[0] == "DOP853"
    assert choice("steel", ["simulation.output_dt=1e-4"])[0] == "DOP853"
    method, facts = choice("steel", ['simulation.elastic_method="BDF"'])
    assert method == "BDF" and facts["reason"] == "simulation.elastic_method"


def test_steel_preset_run_is_stiff_and_accurate():
    """The benchmark case, shortened: Radau, energy balanced, speeds on the rigid ones to the
    O(1/k) of steel (~1e-9)."""
    c = preset_config("steel", ["simulation.t_end=0.3"])
    res = simulate_elastic(c)
    rig = simulate_rigid(c)
    assert res.solver["method"] == "Radau"
    assert res.energy_balance_residual() < 1e-10
    np.testing.assert_allclose(res["omega_block"], rig["omega_block"], rtol=1e-8)
    # reciprocating inertia and gravity load the rod: 4 m_p r w^2 = 30 N and m_p g
    assert np.max(res["rod_force"]) == pytest.approx(np.hypot(30.0, 9.81), rel=1e-4)


def test_solver_failure_raises(monkeypatch):
    def broken(self, t, y):
        return np.full_like(y, np.nan)

    monkeypatch.setattr(ElasticModel, "rhs_deflection", broken)
    with pytest.raises(SolverError, match="solve_ivp failed"):
        simulate_elastic(
            preset_config(
                "paper", [*stiff(1e2), "simulation.t_end=0.05", 'simulation.kernel="numpy"']
            )
        )
