"""Guards of the three solvers (issue 9): overflow, the step budget, the mbs step from rest.

Oracles: a non-finite or overflowing state must end a run with one RuntimeError line (exit 1
in the CLI), never NaN in the energy balance; a run that cannot finish within its budget is
refused with a line naming what to change; a normal run is unchanged by the guards (the
rigid result is bit-identical to a plain ``solve_ivp`` on the same right-hand side); and a
multibody run from rest under a constant torque agrees with the rigid model to the tolerance
of tests/mbs/test_models_agree.py.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from helpers import run, write_config
from rotcyl.config.parameters import preset_config
from rotcyl.elastic.simulate import simulate_elastic
from rotcyl.errors import SolverError
from rotcyl.mbs import simulate_mbs
from rotcyl.mbs.solve import DEFAULT_MAX_ANGLE_STEP, MAX_STEPS, REFINE_FACTOR, default_step
from rotcyl.results import sample_times
from rotcyl.rigid.numeric import RigidModel
from rotcyl.rigid.simulate import simulate_rigid
from rotcyl.rigid.solve import MAX_RHS_CALLS

#: Every body but the block without mass or inertia: the reduced inertia is the block's.
ONLY_BLOCK = [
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
#: Piston centre of mass off the pin, light block: the speed varies over a revolution,
#: so the integrators pay per revolution (tests/mbs/test_mbs.py's OFFSET, shortened).
VARYING = [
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
#: Valid configs whose states or energies overflow double precision.
OVERFLOWS = {
    # 1/2 J omega^2 = 2e309 J: the state is finite, the kinetic energy is not
    "huge-inertia": ["mass.block_inertia=1e307", "simulation.t_end=0.01"],
    # reduced inertia 1e-300 under 1 N m: alpha = 1e300 rad/s^2, omega^2 overflows
    "tiny-inertia": [
        "mass.block_inertia=1e-300",
        *ONLY_BLOCK,
        "load.block_drive_torque=1",
        "simulation.t_end=0.01",
    ],
}


def rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


# --------------------------------------------------------------------------- 1: overflow


@pytest.mark.parametrize("case", list(OVERFLOWS))
@pytest.mark.parametrize("simulate", [simulate_rigid, simulate_elastic], ids=["rigid", "elastic"])
def test_overflow_raises_one_line(simulate, case: str) -> None:
    """Before: exit 0, 'energy balance residual nan' and nulls in summary.json."""
    with pytest.raises(RuntimeError) as info:
        simulate(preset_config("paper", OVERFLOWS[case]))
    message = str(info.value)
    assert "\n" not in message
    assert "not finite" in message or "Overflow" in message
    assert "mass." in message  # names the keys to check


def test_mbs_overflow_raises() -> None:
    with pytest.raises(RuntimeError, match="mbs solve failed"):
        simulate_mbs(preset_config("paper", ['simulation.model="mbs"', *OVERFLOWS["huge-inertia"]]))


@pytest.mark.parametrize("case", list(OVERFLOWS))
def test_overflow_exits_1_in_the_cli(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], recwarn: pytest.WarningsRecorder, case: str
) -> None:
    cfg = write_config(tmp_path, 'preset = "paper"\n')
    sets = [a for o in OVERFLOWS[case] for a in ("--set", o)]
    code, _, err = run(capsys, "simulate", str(cfg), *sets, "--out", str(tmp_path / "out"))
    assert code == 1
    assert len(err.strip().splitlines()) == 1 and "not finite" in err
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]
    assert not (tmp_path / "out" / "summary.json").exists()


# --------------------------------------------------------------------------- 2: step budget


def test_rigid_at_1e8_rad_s_is_refused_at_once() -> None:
    """Before: ran for ever (in a subprocess, so that the old code fails by timeout)."""
    code = (
        "from rotcyl.config.parameters import preset_config; from rotcyl.rigid.simulate import simulate_rigid\n"
        f"simulate_rigid(preset_config('paper', {[*VARYING, 'initial.omega_block=1e8']!r}))"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONWARNINGS"}
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env
    )
    assert proc.returncode == 1
    last = proc.stderr.strip().splitlines()[-1]
    assert "SolverError: rigid run refused" in last
    assert "initial.omega_block" in last and "simulation.t_end" in last


@pytest.mark.parametrize("simulate", [simulate_elastic, simulate_mbs], ids=["elastic", "mbs"])
def test_elastic_and_mbs_at_1e8_rad_s_are_refused(simulate) -> None:
    cfg = preset_config("paper", [*VARYING, "initial.omega_block=1e8"])
    with pytest.raises(RuntimeError, match="refused") as info:
        simulate(cfg)
    assert "initial.omega_block" in str(info.value) and "\n" not in str(info.value)


def test_mbs_budget_counts_steps() -> None:
    """A step given by hand that would take more than MAX_STEPS steps is refused."""
    cfg = preset_config("paper", ["simulation.t_end=100", "simulation.output_dt=0.01"])
    assert 100 / 1e-5 > MAX_STEPS
    with pytest.raises(RuntimeError, match="mbs run refused.*more than"):
        simulate_mbs(cfg, step=1e-5)


@pytest.mark.parametrize("simulate", [simulate_rigid, simulate_elastic], ids=["rigid", "elastic"])
def test_spent_budget_stops_the_solve(simulate) -> None:
    """The count of right-hand-side evaluations stops a run that passed the check before it.

    At 200 rad/s this run needs ~5300 evaluations (DOP853, rtol 1e-10); 2000 are allowed.
    """
    cfg = preset_config("paper", [*VARYING, "initial.omega_block=200"])
    with pytest.raises(SolverError, match="2e\\+03 right-hand-side evaluations spent") as info:
        simulate(cfg, max_rhs_calls=2000)
    assert "simulation.t_end" in str(info.value)


def test_budget_leaves_a_normal_run_unchanged() -> None:
    """Bit-identical to a plain solve_ivp on the model's right-hand side (the numpy kernel;
    the compiled one against solve_ivp: tests/rigid/test_compiled.py)."""
    cfg = preset_config("paper", [*VARYING, "simulation.t_end=0.5", "simulation.kernel=numpy"])
    model = RigidModel(cfg)
    res = simulate_rigid(cfg, model=model)
    sim = cfg.simulation
    t = sample_times(sim.t_end, sim.output_dt)
    y0 = [cfg.initial.phi_block, cfg.initial.omega_block, 0.0, 0.0]
    sol = solve_ivp(
        model.rhs, (0.0, t[-1]), y0, method="DOP853", t_eval=t, rtol=sim.rtol, atol=sim.atol
    )
    np.testing.assert_array_equal(res["phi_block"], sol.y[0])
    np.testing.assert_array_equal(res["omega_block"], sol.y[1])
    assert res.solver["nfev"] == sol.nfev < MAX_RHS_CALLS


# --------------------------------------------------------------------------- 3: mbs step


def test_mbs_from_rest_without_loads() -> None:
    """Before: 'the energy balance is off by 1.98e+12 ... step far too large' (nothing moves:
    a 4e-24 J round-off measured against a zero energy scale)."""
    cfg = preset_config(
        "paper", ['simulation.model="mbs"', "initial.omega_block=0", "simulation.t_end=0.1"]
    )
    res = simulate_mbs(cfg)
    assert float(np.max(np.abs(res["omega_block"]))) < 1e-12
    assert res.solver["attempts"] == [default_step(cfg)]


@pytest.mark.slow
def test_mbs_run_up_from_rest_agrees_with_rigid() -> None:
    """From rest under 40 N m to ~120 rad/s in 0.5 s (5 revolutions).

    Before: the step stayed at 6.25e-5 s, 5.7x the angle step the default is built on, and
    the speeds were off by 2.6e-6, the piston velocity by 7.7e-5 (relative). After: the run
    is repeated at the step of the speed it reaches; measured 7e-8 and 2e-6.
    """
    cfg = preset_config(
        "paper",
        [*VARYING, "initial.omega_block=0", "load.block_drive_torque=40", "simulation.t_end=0.5"],
    )
    rigid, mbs = simulate_rigid(cfg), simulate_mbs(cfg)
    peak = float(np.max(np.abs(rigid["omega_block"])))
    assert peak > 100.0  # it really runs up
    for column in ("omega_block", "omega_crank", "omega_out1", "omega_out2"):
        assert rel(mbs[column], rigid[column]) <= 1e-6, column
    for column in ("piston_vx", "piston_vz", "energy_kinetic", "work_external"):
        assert rel(mbs[column], rigid[column]) <= 1e-5, column
    assert peak * mbs.solver["step"] <= REFINE_FACTOR * DEFAULT_MAX_ANGLE_STEP
    assert len(mbs.solver["attempts"]) == 2


def test_mbs_steady_run_is_solved_once() -> None:
    """A speed ripple of ~1 % does not repeat the run: its step is the old default."""
    cfg = preset_config("paper", ['simulation.model="mbs"', *VARYING, "simulation.t_end=0.2"])
    res = simulate_mbs(cfg)
    assert res.solver["attempts"] == [default_step(cfg)] == [pytest.approx(6.25e-5)]
    assert math.isclose(res.solver["step"], 6.25e-5)


def test_mbs_failed_first_solve_is_refined(monkeypatch: pytest.MonkeyPatch) -> None:
    """A default-step solve that fails after reaching a high speed is repeated at its step;
    one that fails without outgrowing its step is reported as it is."""
    from rotcyl.mbs import solve

    real, calls = solve._run, []

    def first_fails(config, h, progress=None):
        calls.append(h)
        if len(calls) == 1:
            exc = solve.MbsSolverError("mbs solve failed: Newton did not converge")
            exc.peak_speed = 200.0
            raise exc
        return real(config, h, progress)

    monkeypatch.setattr(solve, "_run", first_fails)
    cfg = preset_config("paper", ['simulation.model="mbs"', "simulation.t_end=0.01"])
    res = simulate_mbs(cfg)
    assert res.solver["attempts"] == calls == [6.25e-5, pytest.approx(1e-3 / 160)]

    def always_fails(config, h, progress=None):
        raise solve.MbsSolverError("mbs solve failed: singular system Jacobian")

    monkeypatch.setattr(solve, "_run", always_fails)
    with pytest.raises(RuntimeError, match="singular"):
        simulate_mbs(cfg)
