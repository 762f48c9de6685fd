"""Which kernel an elastic run takes (``simulation.kernel``), and the compiled one's solve.

``simulation.kernel``:

``"numpy"``
    The reference: ``solve_ivp`` on
    :meth:`rotcyl.elastic.numeric.ElasticModel.rhs_deflection` and its analytic Jacobian.
``"compiled"``
    The numba right-hand side and Jacobian (:mod:`rotcyl.elastic.compiled_rhs`) of the
    deflection coordinates. With an explicit method (RK23, RK45, DOP853) the whole solve
    runs compiled (:mod:`rotcyl.rigid.explicit_rk`); with an implicit one (Radau, the
    stiff choice of ``simulation.elastic_method = "auto"``, BDF, LSODA) scipy steps on the
    compiled right-hand side with the compiled Jacobian (one numba call each). The
    ``formulation="absolute"`` check of :func:`rotcyl.elastic.simulate.simulate_elastic`
    has no compiled path: refused.
``"auto"``
    Compiled where it exists (every run in the deflection coordinates), else numpy.

The elastic model refuses ``[friction]`` itself, whatever the kernel.
"""

from __future__ import annotations

from typing import Any

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.elastic.numeric import ElasticModel
from rotcyl.errors import ConfigError
from rotcyl.progress import ProgressFn

#: Methods for which scipy is handed a Jacobian [-].
IMPLICIT_METHODS = ("Radau", "BDF", "LSODA")


def choose_kernel(config: EngineConfig, formulation: str = "deflection") -> str:
    """``"compiled"`` or ``"numpy"`` for an elastic run of ``config`` (module docstring).

    Raises
    ------
    ConfigError
        ``simulation.kernel = "compiled"`` with ``formulation = "absolute"``.
    """
    kernel = config.simulation.kernel
    if formulation != "deflection":
        if kernel == "compiled":
            raise ConfigError(
                "simulation.kernel = 'compiled' is invalid with the elastic model's "
                f"formulation {formulation!r}: only the deflection coordinates are compiled; "
                "allowed are 'auto' and 'numpy'"
            )
        return "numpy"
    return "numpy" if kernel == "numpy" else "compiled"


def solve_compiled(
    model: ElasticModel,
    method: str,
    t_eval: FloatArray,
    y0: FloatArray,
    rtol: float,
    atol: float,
    max_rhs_calls: int,
    progress: ProgressFn | None,
    **solver_options: Any,
) -> tuple[FloatArray, dict[str, Any], Any]:
    """The states at ``t_eval`` from the compiled kernel, the solver facts and ``rhs(t, y)``.

    Returns
    -------
    y : ndarray
        [p, p', E_diss, W_ext] at ``t_eval``, shape (2 n + 2, m).
    facts : dict
        ``nfev``, ``njev``, ``wall_time_s``, ``kernel`` ("compiled"), ``integrator`` and
        ``compile_seconds`` (what loading or compiling the module cost this run [s]).
    rhs : callable
        The compiled right-hand side as ``rhs(t, y)`` (for the result columns).

    Raises
    ------
    SolverError
        As :func:`rotcyl.rigid.solve.integrate`.
    """
    from rotcyl.elastic.compiled_rhs import compiled_elastic, elastic_args, python_jacobian
    from rotcyl.rigid.compiled_solve import python_rhs
    from rotcyl.rigid.kernel import solve_module

    args = elastic_args(model)
    compiled = compiled_elastic(model.variant, args, stepper=method not in IMPLICIT_METHODS)
    options = dict(solver_options)
    if method in IMPLICIT_METHODS:
        options.setdefault("jac", python_jacobian(compiled.module, args, 2 * model.n + 2))
    y, facts = solve_module(
        compiled.module,
        args,
        compiled.compile_seconds,
        method,
        t_eval,
        y0,
        rtol,
        atol,
        max_rhs_calls,
        progress,
        **options,
    )
    facts.setdefault("njev", 0)
    return y, facts, python_rhs(compiled.module, args)
