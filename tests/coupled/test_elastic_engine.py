"""The compressed-air drive on the elastic engine, against independent oracles: the virtual
work of the pressures, the rigid-pneumatic run (every spring rigid, and the limit k -> inf
at the rate theory predicts), static equilibrium by hand, and the energy and mass balances."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from helpers import write_config
from rotcyl.cli import main
from rotcyl.config.parameters import preset_config
from rotcyl.coupled.cycle import cycle_metrics
from rotcyl.coupled.elastic_engine import ElasticPneumaticEngine
from rotcyl.coupled.engine import PneumaticEngine
from rotcyl.coupled.run import forward_part, simulate_pneumatic
from rotcyl.output.writers import read_timeseries
from rotcyl.results import BASE_COLUMNS, SimulationResult

#: Module fixtures of whole runs (or derivations) that every test here shares: the
#: module runs in make test, not in make test-fast.
pytestmark = pytest.mark.slow

STEEL = preset_config("steel").stiffness
STEEL_SPRINGS = [
    f"stiffness.rod={STEEL.rod}",
    f"stiffness.output1_shaft={STEEL.output1_shaft}",
    f"stiffness.output2_shaft={STEEL.output2_shaft}",
]
ELASTIC = 'simulation.model="elastic"'
#: Columns of a rigid-pneumatic result that the elastic-pneumatic one must carry too.
PNEUMATIC = (
    "p1",
    "p2",
    "T1",
    "T2",
    "V1",
    "V2",
    "m1",
    "m2",
    "mdot_supply1",
    "mdot_supply2",
    "mdot_exhaust1",
    "mdot_exhaust2",
    "valve_supply1",
    "valve_supply2",
    "valve_exhaust1",
    "valve_exhaust2",
    "torque_pneumatic",
    "torque_hold",
    "p_supply",
    "mass_supply",
    "mass_exhaust",
    "work_indicated1",
    "work_indicated2",
    "enthalpy_in1",
    "enthalpy_in2",
    "heat_wall1",
    "heat_wall2",
    "internal_energy1",
    "internal_energy2",
)
SPRING_COLUMNS = ("rod_force", "rod_deflection", "torque_out1_shaft", "torque_out2_shaft")


def area(config) -> float:
    return math.pi * config.geometry.bore**2 / 4


# --------------------------------------------------------------------------- air force


@pytest.mark.parametrize(
    "springs",
    [STEEL_SPRINGS[:1], STEEL_SPRINGS[1:], STEEL_SPRINGS],
    ids=["rod", "shafts", "all"],
)
def test_generalised_force_is_the_virtual_work_of_the_pressures(springs):
    """Oracle: Q_j = sum (p_i - p_a) dV_i/dp_j by central differences of the volumes
    V1 = V_d + A (2r - s), V2 = V_d + A (2r + s), s the model's own piston_s; and in the
    absolute coordinates (Q_q = H^-T Q_p) Q_x = (p2 - p1) A, Q_phi = 0 with a rod spring,
    Q_phi = (p1 - p2) 2 r A sin(phi) without. Truncation ~h^2 and round-off ~1e-16 s / h
    of h = 1e-7 are below 1e-8 of Q."""
    c = preset_config("shop-air", [ELASTIC, *springs])
    eng = ElasticPneumaticEngine(c)
    model, n, lay, pn = eng.model, eng.n, eng.layout, c.pneumatics
    y = eng.initial_state(1.1, 3.0)
    y[1:n] += 1e-4 * np.arange(1, n)  # deflections far from zero
    volume = eng.volumes(eng.stroke_gradient(y[:n])[0])
    y[lay.mass] = eng.gas.density(np.array([5e5, 2e5]), 300.0) * volume
    y[lay.temp] = 300.0
    _, d = eng.evaluate(y, "free")
    np.testing.assert_allclose(d["p"], [5e5, 2e5], rtol=1e-12)
    r, a, v_d = c.geometry.crank_radius, area(c), pn.dead_volume

    def volumes(p):
        zero = np.zeros((n, 1))
        q, qd, qdd = model.to_absolute(p[:, None], zero, zero)
        s = model.observables(q, qd, qdd)["piston_s"][0]
        return np.array([v_d + a * (2 * r - s), v_d + a * (2 * r + s)])

    p0 = y[:n]
    np.testing.assert_allclose(d["V"], volumes(p0), rtol=1e-13)
    h = 1e-7
    q_fd = np.array(
        [
            np.sum((d["p"] - pn.ambient_pressure) * (volumes(p0 + h * e) - volumes(p0 - h * e)))
            / (2 * h)
            for e in np.eye(n)
        ]
    )
    q_gen = d["force_generalised"]
    np.testing.assert_allclose(q_gen, q_fd, rtol=1e-8, atol=1e-8 * np.max(np.abs(q_fd)))
    # absolute coordinates: H = dq/dp from the model's map at unit rates
    zero = np.zeros((n, n))
    _, jac, _ = model.to_absolute(np.repeat(p0[:, None], n, axis=1), np.eye(n), zero)
    q_abs = np.linalg.solve(jac.T, q_gen)
    expected = np.zeros(n)
    gas = (d["p"][1] - d["p"][0]) * a
    if "x" in model.names:
        expected[model.names.index("x")] = gas
    else:
        expected[0] = -gas * 2 * r * math.sin(y[0])
    np.testing.assert_allclose(q_abs, expected, atol=1e-10 * abs(gas))
    assert d["force_pneumatic"] == pytest.approx(gas, rel=1e-14)
    assert d["torque_pneumatic"] == pytest.approx(-gas * 2 * r * math.sin(y[0]), rel=1e-12)


# --------------------------------------------------------------------------- rigid model


def test_all_springs_rigid_reproduce_the_rigid_pneumatic_run():
    """Every spring inf: the elastic engine has the block angle alone and must give the
    rigid-pneumatic run, start from rest (fill, release) and first revolution included.
    Tolerance: at rtol 1e-9 each run's own global error against a run at rtol 1e-12 is
    3-4e-7 of the column's largest value (worst: mdot_supply2, measured); the two differ
    by 1e-7, tested to 1e-6. Cycle metrics, integrals over a revolution, to 1e-7."""
    common = ["simulation.t_end=0.4", "simulation.rtol=1e-9", "simulation.atol=1e-11"]
    rigid_c = preset_config("shop-air", common)
    rigid = simulate_pneumatic(rigid_c)
    c = preset_config("shop-air", [*common, ELASTIC])
    elastic = simulate_pneumatic(c)
    assert (rigid.model, elastic.model) == ("rigid-pneumatic", "elastic-pneumatic")
    assert elastic.solver["coordinates"] == ["phi"] and not elastic.solver["stalled"]
    assert elastic.solver["release_time"] == pytest.approx(rigid.solver["release_time"], 1e-12)
    np.testing.assert_allclose(elastic.t, rigid.t, rtol=1e-12)
    for name in (*BASE_COLUMNS, *PNEUMATIC):
        scale = max(np.max(np.abs(rigid[name])), 1e-300)
        assert np.max(np.abs(elastic[name] - rigid[name])) <= 1e-6 * scale, name
    m_r, m_e = cycle_metrics(rigid), cycle_metrics(elastic)
    for key in ("indicated_work", "shaft_work", "air_mass", "omega_mean"):
        assert getattr(m_e, key) == pytest.approx(getattr(m_r, key), rel=1e-7), key


#: Reference stiffnesses scaled by kappa in the rigid-limit sweep [N/m, N m/rad].
REFERENCE = {"rod": 1e7, "output1_shaft": 1e4, "output2_shaft": 1e5}


@pytest.fixture(scope="module")
def running_start():
    """A state of the running engine from a rigid-pneumatic start-up: the block at ~100 deg,
    before the cut-off (120 deg) of cylinder 1, at ~40 rad/s."""
    tight = ["simulation.rtol=1e-9", "simulation.atol=1e-11"]
    c = preset_config("shop-air", tight)
    run = simulate_pneumatic(c, t_end=0.35)
    k = int(np.argmax((run.t > 0.25) & (np.mod(run["phi_block"], 2 * math.pi) > 1.75)))
    chambers = (np.array([run["m1"][k], run["m2"][k]]), np.array([run["T1"][k], run["T2"][k]]))
    overrides = [
        *tight,
        f"initial.phi_block={float(run['phi_block'][k])!r}",
        f"initial.omega_block={float(run['omega_block'][k])!r}",
        "simulation.t_end=0.02",
        "simulation.output_dt=0.0005",
    ]
    return overrides, chambers


def _elastic_run(overrides, chambers):
    c = preset_config("shop-air", [ELASTIC, *overrides])
    engine = ElasticPneumaticEngine(c, start_chambers=chambers)
    return simulate_pneumatic(c, engine=engine)


@pytest.mark.parametrize(
    "springs", [("rod",), ("output1_shaft", "output2_shaft")], ids=["rod", "shafts"]
)
def test_rigid_limit_converges_as_one_over_k(running_start, springs):
    """Theory: started on the slow motion (the chambers in a state of the running engine,
    the springs at their quasi-static deflections and rates, the air's force included),
    the springs deflect by the loads they carry, d = F/k, and the run differs from the rigid
    one by O(d) = O(1/k): log-log slope -1 over kappa = 10, 100 (the softest mode, the
    shafts at kappa = 10, at 1e4 rad/s, 250 times the rotation). The O(1/k^2) terms and the
    integration error (rtol 1e-9, < 1e-2 of the smallest difference) bend it by < 0.03
    (measured: -0.988 to -1.02), tested to 0.05. The reference, every spring rigid, is
    checked against the rigid-pneumatic engine from the same state."""
    overrides, chambers = running_start
    reference = _elastic_run(overrides, chambers)
    c = preset_config("shop-air", overrides)
    rigid = simulate_pneumatic(c, engine=PneumaticEngine(c, start_chambers=chambers))
    np.testing.assert_allclose(reference["omega_block"], rigid["omega_block"], rtol=1e-9)
    assert np.ptp(np.mod(reference["phi_block"], 2 * math.pi)) > 0.5  # through the cut-off
    kappas = np.array([10.0, 100.0])
    runs = [
        _elastic_run(
            [*overrides, *(f"stiffness.{s}={REFERENCE[s] * k}" for s in springs)], chambers
        )
        for k in kappas
    ]
    columns = ["omega_block", "omega_out2", "p1", "p2", "rod_force", "torque_out2_shaft"]
    for name in columns:
        err = [
            np.max(np.abs(r[name] - reference[name])) / np.max(np.abs(reference[name]))
            for r in runs
        ]
        slope = float(np.diff(np.log10(err))[0])
        print("rigid limit", springs, name, err, slope)
        assert slope == pytest.approx(-1.0, abs=0.05), (name, err)
    for r in runs:
        assert r.energy_balance_residual() < 1e-9


# --------------------------------------------------------------------------- held start


@pytest.mark.parametrize("springs", [STEEL_SPRINGS, STEEL_SPRINGS[1:]], ids=["all", "rigid-rod"])
def test_held_filled_state_is_in_static_equilibrium(springs):
    """Oracle by hand: a load too large for the air (100 N m on output 2, 3 N m on output 1)
    keeps the block held; after 30 ms the chambers are full (p1 = p_s) and empty (p2 = p_a)
    and still. Then the rod carries the gas force, rod_force = (p2 - p1) A (tension positive;
    the rigid rod's reaction with the air's share), each shaft its load, and the brake
    T_hold = T_2 + i_g T_1 - (p1 - p2) 2 r A sin(phi). Gravity off; the spring dampers decay
    the ringing of the sudden fill (rod at zeta = 0.2, e^-120 by the end)."""
    k = STEEL.rod
    c = preset_config(
        "shop-air",
        [
            ELASTIC,
            *springs,
            f"damping.rod={0.4 * math.sqrt(k * 0.25)}",
            "damping.output1_shaft=0.05",
            "damping.output2_shaft=1.0",
            "environment.gravity=0",
            "load.output2_torque=100",
            "load.output1_torque=3",
            "simulation.t_end=0.03",
        ],
    )
    res = simulate_pneumatic(c)
    assert res.solver["stalled"] and res.solver["stall_time"] == 0.0
    np.testing.assert_array_equal(res["omega_block"], 0.0)
    p1, p2 = res["p1"][-1], res["p2"][-1]
    assert p1 == pytest.approx(c.pneumatics.supply_pressure, rel=1e-4)
    gas = (p2 - p1) * area(c)
    assert res["rod_force"][-1] == pytest.approx(gas, rel=1e-9)
    assert res["force_pneumatic"][-1] == pytest.approx(gas, rel=1e-14)
    assert res["torque_out2_shaft"][-1] == pytest.approx(100.0, rel=1e-9)
    assert res["torque_out1_shaft"][-1] == pytest.approx(3.0, rel=1e-9)
    lever = 2 * c.geometry.crank_radius * area(c) * math.sin(c.initial.phi_block)
    hold = 100.0 + c.transmission.gear_ratio * 3.0 - (p1 - p2) * lever
    assert res["torque_hold"][-1] == pytest.approx(hold, rel=1e-9)
    assert res.energy_balance_residual() < 1e-9


def test_overload_at_speed_stalls():
    """A running engine under a load the air cannot carry stops: the rigid-mode speed falls
    through 0 and ends the run, as in the rigid engine."""
    c = preset_config(
        "shop-air",
        [ELASTIC, "stiffness.rod=1e8", "initial.omega_block=5", "load.output2_torque=60"],
    )
    res = simulate_pneumatic(c, t_end=0.05)
    assert res.solver["stalled"] and 0.0 < res.solver["stall_time"] < 0.02
    assert res["omega_block"][-1] == pytest.approx(0.0, abs=1e-3)


# --------------------------------------------------------------------------- command line


@pytest.fixture(scope="module")
def steel_run(tmp_path_factory):
    """``rotcyl simulate`` of shop-air on the elastic engine with steel springs, 10 ms."""
    folder = tmp_path_factory.mktemp("steel")
    text = (
        'preset = "shop-air"\n[simulation]\nmodel = "elastic"\nt_end = 0.01\noutput_dt = 0.0002\n'
        f"[stiffness]\nrod = {STEEL.rod}\noutput1_shaft = {STEEL.output1_shaft}\n"
        f"output2_shaft = {STEEL.output2_shaft}\n"
    )
    code = main(["simulate", str(write_config(folder, text)), "--out", str(folder / "run")])
    assert code == 0
    return folder / "run"


def test_cli_writes_the_elastic_pneumatic_run(steel_run):
    cols = read_timeseries(steel_run / "timeseries.csv")
    names = list(cols)
    assert names[: len(BASE_COLUMNS)] == list(BASE_COLUMNS)
    for name in (*PNEUMATIC, *SPRING_COLUMNS, "force_pneumatic", "energy_elastic"):
        assert name in names, name
    assert cols["t"][-1] == pytest.approx(0.01)
    doc = json.loads((steel_run / "summary.json").read_text())
    assert doc["model"] == "elastic-pneumatic" and doc["stalled"] is False
    assert doc["solver"]["finite_springs"] == ["output1_shaft", "output2_shaft", "rod"]
    assert doc["cycle"]["complete"] is False  # 10 ms: no revolution
    for name in ("block_speed.png", "pv_diagram.png", "torque_angle.png", "energy.png"):
        assert (steel_run / "figures" / name).stat().st_size > 0, name
    # the block swings against the output-2 flywheel (~200 Hz) and turns back for a moment
    # after the release: no stall, the rigid-mode speed keeps rising
    assert cols["omega_block"].min() < 0.0 < cols["omega_block"][-1]


def test_cli_run_balances_energy_and_mass(steel_run):
    """Energy: E_kin + E_gravity + E_elastic + E_diss - W_ext (air work included) below the
    solver's rtol 1e-7. Mass: supply = exhaust + the chambers' change, to round-off of the
    counters. First law per chamber, U - U0 = H_in + Q_wall - integral of p dV, to 1e-6 of
    the enthalpy (rtol 1e-7 on each of the terms)."""
    doc = json.loads((steel_run / "summary.json").read_text())
    assert doc["energy_balance_residual"] < 1e-7
    c = read_timeseries(steel_run / "timeseries.csv")
    m = c["m1"] + c["m2"]
    residual = c["mass_supply"] - c["mass_exhaust"] - (m - m[0])
    assert np.max(np.abs(residual)) < 1e-9 * c["mass_supply"][-1]
    p_a = preset_config("shop-air").pneumatics.ambient_pressure
    for i in ("1", "2"):
        u = c[f"internal_energy{i}"]
        p_dv = c[f"work_indicated{i}"] + p_a * (c[f"V{i}"] - c[f"V{i}"][0])
        rhs = c[f"enthalpy_in{i}"] + c[f"heat_wall{i}"] - p_dv
        assert np.max(np.abs(u - u[0] - rhs)) < 1e-6 * np.max(np.abs(c[f"enthalpy_in{i}"]))
    # the air's work is the pneumatic power integrated: W_ext - indicated = the loads' work
    w_ind = c["work_indicated1"] + c["work_indicated2"]
    load = -2.0 * (c["theta_out2"] - c["theta_out2"][0])  # 2 N m on output 2
    np.testing.assert_allclose(c["work_external"] - w_ind, load, atol=1e-6 * np.max(w_ind))


def test_cycle_search_starts_after_the_block_turned_back(steel_run):
    """cycle_metrics looks for the last revolution in an increasing block angle; the
    steel run's block turns back once after the release, so the CLI hands it the rest."""
    cols = read_timeseries(steel_run / "timeseries.csv")
    config = preset_config("shop-air", [ELASTIC, *STEEL_SPRINGS])
    result = SimulationResult(model="elastic-pneumatic", config=config, t=cols["t"], columns=cols)
    part = forward_part(result)
    back = np.flatnonzero(np.diff(cols["phi_block"]) < 0)
    assert back.size and part.t[0] == cols["t"][back[-1] + 1]
    assert np.all(np.diff(part["phi_block"]) >= 0) and forward_part(part) is part
    np.testing.assert_array_equal(part["p1"], cols["p1"][back[-1] + 1 :])
