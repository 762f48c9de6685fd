"""The elastic model's compiled kernel (simulation.kernel) against the numpy reference.

The compiled module evaluates the cached derivation's own expressions in the same order;
the only differences allowed are rounding: libm's sin/cos and LAPACK's LU solve of
M_p p'' = f_p, whose error is bounded by ~cond(M_p) eps ||p''||. Hence 1e-12 relative, per
right-hand-side component (each scaled by its own size: the rates are in different units)
and per Jacobian row in the infinity norm (a row is the gradient of one rate; its entries'
rounding is relative to the row's largest, not to each entry, some of which are sums that
cancel to ~0).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotcyl.config.parameters import preset_config
from rotcyl.elastic.compiled_rhs import compiled_elastic, elastic_args, python_jacobian
from rotcyl.elastic.numeric import ElasticModel
from rotcyl.elastic.simulate import simulate_elastic
from rotcyl.errors import ConfigError
from rotcyl.rigid.compiled_solve import python_rhs

#: Relative agreement of compiled and numpy right-hand sides (module docstring) [-].
RHS_RTOL = 1e-12


def _random_config(rng: np.random.Generator, unbalance: bool):
    u = rng.uniform
    overrides = [
        f"geometry.piston_com_offset={u(-0.03, 0.03)}",
        f"mass.piston_mass={u(0.5, 5.0)}",
        f"mass.aux_stone_mass={u(0.1, 2.0)}",
        f"load.output1_torque={u(-3, 3)}",
        f"load.output2_torque={u(-3, 3)}",
        f"load.block_drive_torque={u(-3, 3)}",
        f"damping.piston={u(0, 5)}",
        f"damping.block={u(0, 0.5)}",
        f"damping.crank={u(0, 0.1)}",
        f"damping.output={u(0, 0.1)}",
        f"damping.rod={u(0, 50)}",
        f"damping.output1_shaft={u(0, 1)}",
        f"damping.output2_shaft={u(0, 1)}",
        f"stiffness.rod={10 ** u(5, 9)}",
        f"stiffness.output1_shaft={10 ** u(3, 6)}",
        f"stiffness.output2_shaft={10 ** u(3, 6)}",
    ]
    if unbalance:
        overrides += [
            f"mass.crank_unbalance={u(-0.05, 0.05)}",
            f"mass.block_unbalance={u(-0.05, 0.05)}",
        ]
    return preset_config("paper", overrides)


def _random_state(rng: np.random.Generator, n: int) -> np.ndarray:
    """[phi, d1, d2, dr, rates, E_diss, W_ext]: angles over a turn, deflections and rates
    of the size the springs take (1e-2 rad, 1e-4 m), speeds up to 50 rad/s."""
    u = rng.uniform
    deflection = [u(-1e-2, 1e-2), u(-1e-2, 1e-2), u(-1e-4, 1e-4)][: n - 1]
    rates = [u(-1.0, 1.0), u(-1.0, 1.0), u(-1e-2, 1e-2)][: n - 1]
    return np.array([u(0, 2 * math.pi), *deflection, u(-50, 50), *rates, u(0, 10), u(-10, 10)])


@pytest.mark.parametrize("unbalance", [False, True], ids=["balanced", "counterweights"])
def test_compiled_rhs_and_jacobian_match_numpy(unbalance):
    rng = np.random.default_rng(13 + unbalance)
    worst_rhs = worst_jac = 0.0
    for _ in range(8):
        model = ElasticModel(_random_config(rng, unbalance))
        args = elastic_args(model)
        module = compiled_elastic(model.variant, args, stepper=False).module
        n = model.n
        rhs, jac = python_rhs(module, args), python_jacobian(module, args, 2 * n + 2)
        for _ in range(10):
            y = _random_state(rng, n)
            ref, got = model.rhs_deflection(0.0, y), rhs(0.0, y)
            worst_rhs = max(worst_rhs, float(np.max(np.abs(got - ref) / np.abs(ref))))
            jref, jgot = model.jacobian_deflection(0.0, y), jac(0.0, y)
            rows = np.max(np.abs(jref), axis=1)
            nonzero = rows > 0  # the rows of E_diss', W_ext' and p' of a rigid coordinate
            np.testing.assert_array_equal(jgot[~nonzero], 0.0)
            err = np.max(np.abs(jgot - jref), axis=1)[nonzero] / rows[nonzero]
            worst_jac = max(worst_jac, float(np.max(err)))
    print("worst relative rhs", worst_rhs, "jacobian rows", worst_jac)
    assert worst_rhs <= RHS_RTOL
    assert worst_jac <= RHS_RTOL


@pytest.mark.slow
def test_steel_run_compiled_matches_numpy():
    """The stiff steel preset (Radau, the compiled Jacobian) and the same run forced to
    DOP853 (the compiled stepper) agree with the numpy kernel within the run's tolerance
    (simulation.rtol) of each column's scale, the energies of the kinetic energy's: the
    steps are the same up to rounding (same evaluations; measured: ~1e-12)."""
    for extra in ([], ['simulation.elastic_method="DOP853"']):
        runs = {}
        for kernel in ("numpy", "compiled"):
            c = preset_config(
                "steel", ["simulation.t_end=0.2", f'simulation.kernel="{kernel}"', *extra]
            )
            runs[kernel] = simulate_elastic(c)
        ref, got = runs["numpy"], runs["compiled"]
        rtol = ref.config.simulation.rtol
        assert got.solver["kernel"] == "compiled" and ref.solver["kernel"] == "numpy"
        assert got.solver["method"] == ref.solver["method"] == ("DOP853" if extra else "Radau")
        if extra:  # the compiled stepper is scipy's DOP853 step for step
            assert got.solver["nfev"] == ref.solver["nfev"]
        else:  # Radau's Newton iterations may take another count on a rounding difference
            assert got.solver["nfev"] == pytest.approx(ref.solver["nfev"], rel=0.02)
        worst = 0.0
        energy = np.max(np.abs(ref["energy_kinetic"]))
        for name in (
            "phi_block",
            "omega_block",
            "piston_x",
            "piston_vz",
            "rod_force",
            "rod_deflection",
            "energy_kinetic",
            "energy_elastic",
            "energy_potential",
        ):
            scale = energy if name.startswith("energy") else np.max(np.abs(ref[name]))
            err = np.max(np.abs(got[name] - ref[name])) / scale
            assert err <= rtol, name
            worst = max(worst, err)
        print(got.solver["method"], "worst relative difference", worst)
        assert abs(got.energy_balance_residual() - ref.energy_balance_residual()) <= rtol


def test_kernel_choice_and_refusal():
    c = preset_config("steel", ["simulation.t_end=0.02"])
    assert simulate_elastic(c).solver["kernel"] == "compiled"  # "auto"
    absolute = simulate_elastic(c, formulation="absolute")
    assert absolute.solver["kernel"] == "numpy"
    compiled = preset_config("steel", ["simulation.t_end=0.02", 'simulation.kernel="compiled"'])
    with pytest.raises(ConfigError, match="simulation.kernel") as info:
        simulate_elastic(compiled, formulation="absolute")
    assert "\n" not in str(info.value)
