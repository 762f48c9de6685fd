"""The one-line messages of a rigid (or elastic) solve that stopped, for both kernels.

:func:`rotcyl.rigid.solve.integrate` (scipy) and
:func:`rotcyl.rigid.compiled_solve.integrate_compiled` (compiled) stop with the same lines.
"""

from __future__ import annotations


def budget_message(max_rhs_calls: int, t_stop: float, t_end: float, method: str) -> str:
    """The one line of a run that spent its evaluations at ``t_stop`` [s] (both kernels)."""
    return (
        f"solve_ivp stopped: {max_rhs_calls:.3g} right-hand-side evaluations spent at "
        f"t = {t_stop:.4g} s of simulation.t_end = {t_end:.4g} s (method "
        f"{method}); the run is too long for its time scales: lower simulation.t_end, "
        "the speeds it reaches (initial.omega_block, load.*) or raise simulation.rtol"
    )


#: scipy's message when the step falls below 10 ulp of t (the compiled stepper's too).
TOO_SMALL_STEP = "Required step size is less than spacing between numbers."


def step_message(method: str, t_fail: float, message: str = TOO_SMALL_STEP) -> str:
    """The one line of a solve that failed at ``t_fail`` [s] with the solver's ``message``."""
    hint = ""
    if "spacing between numbers" in message:  # scipy >= 1.17 on a huge rate
        hint = (
            ": the step fell below double precision's spacing, as when the rates are not "
            "finite in double precision (overflow: check the mass.*, load.* and initial.* "
            "values)"
        )
    return f"solve_ivp failed: {message} (method {method}, t = {t_fail:g} s){hint}"
