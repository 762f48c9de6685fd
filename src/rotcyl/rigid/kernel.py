"""Which kernel a rigid run takes (``simulation.kernel``), and the compiled one's solve.

``simulation.kernel``:

``"numpy"``
    The reference: ``solve_ivp`` on :meth:`rotcyl.rigid.numeric.RigidModel.rhs`.
``"compiled"``
    The numba right-hand side (:mod:`rotcyl.rigid.compiled_rhs`). With an explicit
    ``simulation.method`` (RK23, RK45, DOP853) the whole solve runs compiled
    (:mod:`rotcyl.rigid.explicit_rk`); with an implicit one (Radau, BDF, LSODA), or with
    ``solve_ivp`` options other than ``max_step`` and ``first_step``, scipy steps on the
    compiled right-hand side. A run with ``[friction]`` (whose phi'' is a fixed point at
    every evaluation, :mod:`rotcyl.rigid.friction_run`) has no compiled path: refused.
``"auto"``
    Compiled where it exists (every frictionless rigid run), else numpy.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import SYMBOL_TABLE, EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.progress import ProgressFn
from rotcyl.rigid.numeric import RigidModel

#: ``solve_ivp`` options the compiled stepper takes itself [-].
STEPPER_OPTIONS = frozenset({"max_step", "first_step"})


def choose_kernel(config: EngineConfig) -> str:
    """``"compiled"`` or ``"numpy"`` for a rigid run of ``config`` (module docstring).

    Raises
    ------
    ConfigError
        ``simulation.kernel = "compiled"`` on a run with friction.
    """
    kernel = config.simulation.kernel
    if config.friction.any:
        if kernel == "compiled":
            raise ConfigError(
                "simulation.kernel = 'compiled' is invalid with [friction]: the rigid run with "
                "friction has no compiled path; allowed are 'auto' and 'numpy'"
            )
        return "numpy"
    return "numpy" if kernel == "numpy" else "compiled"


def model_args(model: RigidModel) -> FloatArray:
    """The compiled ``rhs``'s ``args`` from a bound model: its parameters and unbalances."""
    unbalance = model._unbalance
    if unbalance is None:
        u = np.zeros(5)
    else:
        u = np.array([*unbalance[1], 1.0], dtype=float)
    p = np.asarray(model.params, dtype=float)
    if p.size != len(SYMBOL_TABLE):  # pragma: no cover - the model is built from the table
        raise ValueError("parameter vector of the wrong length")
    return np.concatenate([p, u])


def solve_compiled(
    model: RigidModel,
    method: str,
    t_eval: FloatArray,
    y0: list[float],
    rtol: float,
    atol: float,
    max_rhs_calls: int,
    progress: ProgressFn | None,
    **solver_options: Any,
) -> tuple[FloatArray, dict[str, Any]]:
    """The states at ``t_eval`` from the compiled kernel, and the run's solver facts.

    Returns
    -------
    y : ndarray
        [phi, omega, E_diss, W_ext] at ``t_eval``, shape (4, m).
    facts : dict
        ``nfev``, ``wall_time_s``, ``kernel`` ("compiled"), ``integrator`` and
        ``compile_seconds`` (what loading or compiling the module cost this run [s]).

    Raises
    ------
    SolverError
        As :func:`rotcyl.rigid.solve.integrate`.
    """
    from rotcyl.rigid.compiled_rhs import compiled_rigid

    compiled = compiled_rigid(model._data)
    return solve_module(
        compiled.module,
        model_args(model),
        compiled.compile_seconds,
        method,
        t_eval,
        y0,
        rtol,
        atol,
        max_rhs_calls,
        progress,
        **solver_options,
    )


def solve_module(
    module: Any,
    args: FloatArray,
    compile_seconds: float,
    method: str,
    t_eval: FloatArray,
    y0: list[float] | FloatArray,
    rtol: float,
    atol: float,
    max_rhs_calls: int,
    progress: ProgressFn | None,
    **solver_options: Any,
) -> tuple[FloatArray, dict[str, Any]]:
    """:func:`solve_compiled` on any model's compiled module (``rhs`` and the stepper).

    The explicit pairs of :data:`~rotcyl.rigid.compiled_solve.COMPILED_METHODS` run in the
    compiled stepper when ``solver_options`` holds no more than :data:`STEPPER_OPTIONS`;
    otherwise ``solve_ivp`` steps on ``module.rhs`` (with ``solver_options``, e.g. a
    ``jac``). ``args`` is handed to ``rhs`` as it is; ``compile_seconds`` goes into the facts.
    """
    from rotcyl.rigid.compiled_solve import COMPILED_METHODS, integrate_compiled, python_rhs
    from rotcyl.rigid.solve import integrate

    facts: dict[str, Any] = {"kernel": "compiled", "compile_seconds": compile_seconds}
    if method in COMPILED_METHODS and set(solver_options) <= STEPPER_OPTIONS:
        sol = integrate_compiled(
            module,
            np.asarray(y0, dtype=float),
            t_eval,
            method,
            rtol,
            atol,
            args,
            max_rhs_calls,
            progress=progress,
            **solver_options,
        )
        facts.update(
            integrator=f"compiled {method}",
            nfev=sol.nfev,
            steps=sol.nsteps,
            rejected_steps=sol.nrejected,
            wall_time_s=sol.wall,
        )
        return sol.y, facts
    res, wall = integrate(
        python_rhs(module, args),
        y0,
        t_eval,
        method,
        rtol,
        atol,
        max_rhs_calls,
        progress=progress,
        **solver_options,
    )
    facts.update(
        integrator="scipy solve_ivp on the compiled right-hand side",
        nfev=int(res.nfev),
        njev=int(getattr(res, "njev", 0) or 0),
        wall_time_s=wall,
    )
    return res.y, facts
