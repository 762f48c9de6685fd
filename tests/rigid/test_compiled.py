"""The compiled rigid kernel (simulation.kernel) against its oracles.

- its right-hand side against the numpy reference (RigidModel.rhs) on random states and
  random parameter vectors, <= 1e-12 of the size of the terms summed;
- the compiled RK23/RK45/DOP853 against scipy's solve_ivp on the same problem: the same
  algorithm, so the same steps and evaluations (to the few steps a rounding-level flip of
  an accept/reject decision moves) and states equal far inside the tolerance;
- closed forms through the compiled path (the energy integral of a free run for each
  method; tests/rigid/test_simulate.py runs its closed forms through both kernels);
- the guards (evaluation budget, non-finite derivative and overflow) with the scipy path's
  one-line messages, and the refusal of kernel "compiled" where no compiled path exists.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import rotcyl
from rotcyl.config.parameters import SYMBOL_TABLE, preset_config
from rotcyl.errors import ConfigError, SolverError
from rotcyl.results import sample_times
from rotcyl.rigid.compiled_rhs import compiled_rigid, rigid_args
from rotcyl.rigid.compiled_solve import integrate_compiled
from rotcyl.rigid.kernel import model_args
from rotcyl.rigid.numeric import RigidModel
from rotcyl.rigid.simulate import simulate_rigid

#: Piston centre of mass off the pin: J and V vary, so the speed varies over a revolution.
OFFSET = ["geometry.piston_com_offset=0.05", "mass.piston_mass=30"]
COMPILED = "simulation.kernel=compiled"


@pytest.fixture(scope="module")
def module():
    return compiled_rigid().module


def closed_form_speed(cfg, phi: np.ndarray) -> np.ndarray:
    """Free run: 1/2 J w^2 + V = E0 with the hand-derived J, V (tests/rigid/test_simulate.py)."""
    from helpers import hand_J_V

    j0, v0 = hand_J_V(np.asarray(cfg.initial.phi_block), cfg)
    e0 = 0.5 * j0 * cfg.initial.omega_block**2 + v0
    j, v = hand_J_V(phi, cfg)
    return np.sqrt(2 * (e0 - v) / j)


# ------------------------------------------------------------- the right-hand side


@pytest.mark.parametrize("unbalance", [False, True])
def test_compiled_rhs_equals_the_numpy_rhs(module, unbalance: bool) -> None:
    """Same expressions in the same order: equal to rounding on random designs and states."""
    rng = np.random.default_rng(11 + unbalance)
    names = [row[0] for row in SYMBOL_TABLE]
    for _ in range(20):
        values = {"damping.block": rng.uniform(0, 2), "load.block_drive_torque": rng.uniform(-5, 5)}
        if unbalance:
            values.update(
                {
                    "mass.crank_unbalance": rng.uniform(-0.05, 0.05),
                    "mass.block_unbalance": rng.uniform(-0.05, 0.05),
                }
            )
        cfg = preset_config("paper").with_values(values)
        model = RigidModel(cfg)
        p = np.array(model.params) * rng.uniform(0.2, 3.0, len(names)) + rng.uniform(
            0, 1, len(names)
        )
        for fixed in ("r", "g"):  # the unbalance gravity reads them from the config
            p[names.index(fixed)] = model.params[names.index(fixed)]
        model.params = tuple(float(x) for x in p)
        args = model_args(model)
        assert args[-1] == (1.0 if unbalance else 0.0)
        for _ in range(25):
            y = np.array([rng.uniform(-20, 20), rng.uniform(-300, 300), 0.0, 0.0])
            got = np.empty(4)
            module.rhs(0.0, y, args, got)
            want = np.asarray(model.rhs(0.0, y), dtype=float)
            j, dj, _, dv, c, q = model.terms_at(y[0])
            w = y[1]
            # the size of what is summed: a difference of large terms has its rounding
            scale = np.array(
                [abs(w), (abs(q) + abs(0.5 * dj * w * w) + abs(dv) + abs(c * w)) / abs(j)]
                + [abs(c) * w * w, abs(q * w)]
            )
            np.testing.assert_allclose(got, want, rtol=0.0, atol=1e-12 * np.max(scale))


# --------------------------------------------------- the stepper against scipy's


@pytest.mark.parametrize("method", ["DOP853", "RK45", "RK23"])
def test_compiled_stepper_follows_solve_ivp(module, method: str) -> None:
    """Three revolutions of the offset case, rtol 1e-8.

    The same algorithm and tableau: the evaluations agree to 1 % (a rounding-level flip of
    one accept/reject decision moves a step), and the states agree to 100 rtol of their
    size: each side's global error is a few rtol (the closed form checks that below), so
    two solutions that differ only in the rounding of the same steps differ by far less.
    """
    rtol, atol = 1e-8, 1e-10
    cfg = preset_config("paper", [*OFFSET, "simulation.t_end=0.94"])
    model = RigidModel(cfg)
    t = sample_times(cfg.simulation.t_end, cfg.simulation.output_dt)
    y0 = np.array([0.0, 20.0, 0.0, 0.0])
    ref = solve_ivp(model.rhs, (0.0, t[-1]), y0, method=method, t_eval=t, rtol=rtol, atol=atol)
    got = integrate_compiled(module, y0, t, method, rtol, atol, rigid_args(cfg), 10**7)
    assert ref.success
    assert got.nfev == pytest.approx(ref.nfev, rel=0.01)
    for k in (0, 1):
        size = float(np.max(np.abs(ref.y[k])))
        np.testing.assert_allclose(got.y[k], ref.y[k], rtol=0.0, atol=100 * rtol * size)
    # and each against the energy integral, to the same order
    for y in (ref.y, got.y):
        err = np.max(np.abs(y[1] - closed_form_speed(cfg, y[0]))) / 20.0
        assert err < 100 * rtol


@pytest.mark.parametrize("method", ["DOP853", "RK45", "RK23"])
def test_each_compiled_method_keeps_the_energy_integral(method: str) -> None:
    """100 revolutions (offset + gravity) at simulation.rtol 1e-10 through simulate_rigid."""
    t_end = 100 * 2 * np.pi / 20.0
    cfg = preset_config(
        "paper",
        [*OFFSET, COMPILED, f"simulation.t_end={t_end}", f"simulation.method={method}"],
    )
    res = simulate_rigid(cfg)
    assert res.solver["kernel"] == "compiled" and res.solver["integrator"] == f"compiled {method}"
    err = np.max(np.abs(res["omega_block"] - closed_form_speed(cfg, res["phi_block"]))) / 20.0
    # rtol 1e-10 per step, accumulated over 1200 (DOP853) to 64000 (RK23) steps: measured
    # speed errors 1e-10 .. 2e-9 and energy residuals 1e-9 .. 8e-9 (as solve_ivp's)
    assert err < 1e-8
    assert res.energy_balance_residual() < 2e-8


def test_progress_does_not_change_the_steps() -> None:
    """The stepper pauses for progress between steps, never inside one."""
    cfg = preset_config("paper", [*OFFSET, COMPILED, "simulation.t_end=2"])
    seen: list[float] = []
    quiet, shown = simulate_rigid(cfg), simulate_rigid(cfg, progress=seen.append)
    np.testing.assert_array_equal(quiet["omega_block"], shown["omega_block"])
    assert quiet.solver["nfev"] == shown.solver["nfev"]
    assert len(seen) > 10 and seen[-1] == 1.0 and np.all(np.diff(seen) >= 0)


@pytest.mark.parametrize("method", ["Radau", "LSODA"])
def test_implicit_methods_step_with_scipy_on_the_compiled_rhs(method: str) -> None:
    """Radau/BDF/LSODA: scipy's stepper, the compiled right-hand side (equal to rounding)."""
    base = [*OFFSET, "simulation.t_end=0.5", f"simulation.method={method}"]
    compiled = simulate_rigid(preset_config("paper", [*base, COMPILED]))
    reference = simulate_rigid(preset_config("paper", [*base, "simulation.kernel=numpy"]))
    assert compiled.solver["integrator"].startswith("scipy solve_ivp")
    assert reference.solver["kernel"] == "numpy"
    np.testing.assert_allclose(
        compiled["omega_block"], reference["omega_block"], rtol=0.0, atol=1e-7
    )


def test_summary_records_the_kernel() -> None:
    for kernel in ("auto", "compiled", "numpy"):
        cfg = preset_config("paper", ["simulation.t_end=0.1", f"simulation.kernel={kernel}"])
        solver = rotcyl.simulate(cfg).summary["solver"]
        assert solver["kernel"] == ("numpy" if kernel == "numpy" else "compiled")
        if kernel != "numpy":
            assert solver["compile_seconds"] >= 0.0 and solver["integrator"] == "compiled DOP853"


# ------------------------------------------------------------------ guards, refusals


def test_spent_budget_stops_the_compiled_solve() -> None:
    """tests/rigid/test_solver_guards.py's case: ~5300 evaluations needed, 2000 allowed."""
    cfg = preset_config(
        "paper",
        [
            "geometry.piston_com_offset=0.01",
            "mass.piston_mass=2.0",
            "mass.block_inertia=0.05",
            "initial.omega_block=200",
            COMPILED,
        ],
    )
    with pytest.raises(SolverError, match="2e\\+03 right-hand-side evaluations spent") as info:
        simulate_rigid(cfg, max_rhs_calls=2000)
    assert "simulation.t_end" in str(info.value) and "\n" not in str(info.value)


def test_non_finite_derivative_is_one_line(module) -> None:
    """NaN parameters: the first evaluation fails, with its time and state, as the scipy path."""
    cfg = preset_config("paper")
    args = rigid_args(cfg)
    args[: len(SYMBOL_TABLE)] = np.nan
    with pytest.raises(SolverError) as info:
        integrate_compiled(
            module,
            np.array([0.0, 20.0, 0, 0]),
            np.array([0.0, 1.0]),
            "DOP853",
            1e-8,
            1e-10,
            args,
            1000,
        )
    message = str(info.value)
    assert message == "solve_ivp failed: non-finite acceleration at t = 0 s, state [0, 20, 0, 0]"


@pytest.mark.parametrize(
    "overrides",
    [
        ["mass.block_inertia=1e307", "simulation.t_end=0.01"],
        [
            "mass.block_inertia=1e-300",
            *(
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
            ),
            "load.block_drive_torque=1",
            "simulation.t_end=0.01",
        ],
    ],
    ids=["huge-inertia", "tiny-inertia"],
)
def test_overflow_is_one_line_on_the_compiled_path(overrides: list[str]) -> None:
    with pytest.raises(RuntimeError) as info:
        simulate_rigid(preset_config("paper", [*overrides, COMPILED]))
    message = str(info.value)
    assert "\n" not in message and ("not finite" in message or "Overflow" in message)
    assert "mass." in message


def test_compiled_with_friction_is_refused_in_one_line() -> None:
    cfg = preset_config("paper", ["friction.block_bearing=0.01", COMPILED])
    with pytest.raises(ConfigError) as info:
        simulate_rigid(cfg)
    message = str(info.value)
    assert "\n" not in message and "simulation.kernel" in message and "[friction]" in message
    auto = simulate_rigid(
        preset_config("paper", ["friction.block_bearing=0.01", "simulation.t_end=0.1"])
    )
    assert auto.solver["kernel"] == "numpy"


def test_compiled_elastic_runs_and_its_absolute_formulation_is_refused_in_one_line() -> None:
    """The elastic model has its compiled path (tests/elastic/test_compiled.py); what stays
    uncompiled, its absolute-coordinate check, is refused in one line."""
    from rotcyl.elastic.simulate import simulate_elastic

    cfg = preset_config("paper", ['simulation.model="elastic"', COMPILED, "simulation.t_end=0.05"])
    assert simulate_elastic(cfg).solver["kernel"] == "compiled"
    with pytest.raises(ConfigError) as info:
        simulate_elastic(cfg, formulation="absolute")
    message = str(info.value)
    assert "\n" not in message and "simulation.kernel" in message and "elastic" in message


def test_max_step_is_honoured_as_solve_ivp_does() -> None:
    """``max_step`` bounds every step: at least t_end / max_step steps, as scipy's count."""
    base = [*OFFSET, "simulation.t_end=0.5"]
    compiled = simulate_rigid(preset_config("paper", [*base, COMPILED]), max_step=0.004)
    reference = simulate_rigid(
        preset_config("paper", [*base, "simulation.kernel=numpy"]), max_step=0.004
    )
    assert compiled.solver["integrator"] == "compiled DOP853"
    assert compiled.solver["steps"] >= 0.5 / 0.004
    assert compiled.solver["nfev"] == pytest.approx(reference.solver["nfev"], rel=0.01)
    np.testing.assert_allclose(
        compiled["omega_block"], reference["omega_block"], rtol=0.0, atol=1e-9
    )


@pytest.mark.parametrize("model", ["mbs", "mbs-compliant"])
def test_compiled_kernel_is_refused_by_the_multibody_model(model: str) -> None:
    """Exudyn steps its own model: kernel = "compiled" there is one ConfigError line."""
    cfg = rotcyl.preset(
        "paper",
        [f"simulation.model='{model}'", "simulation.kernel='compiled'", "simulation.t_end=0.01"],
    )
    with pytest.raises(rotcyl.ConfigError) as info:
        rotcyl.simulate(cfg)
    assert "\n" not in str(info.value) and "simulation.kernel" in str(info.value)


def test_compiled_kernel_is_refused_by_simulate_many_and_sweeps_take_the_pool() -> None:
    """The batch is vectorised numpy: simulate_many refuses "compiled"; a sweep runs it design by design."""
    from rotcyl.studies.design.sweep import batchable

    cfg = rotcyl.preset("paper", ["simulation.kernel='compiled'", "simulation.t_end=0.1"])
    with pytest.raises(rotcyl.ConfigError, match="simulation.kernel"):
        rotcyl.simulate_many(cfg, {"load.block_drive_torque": [0.0, 1.0]})
    assert not batchable(cfg, ["load.block_drive_torque"])
    assert batchable(cfg.with_values({"simulation.kernel": "auto"}), ["load.block_drive_torque"])
