"""LSODA with its own step loop: a segment without events, integrated by ``odeint``.

``solve_ivp(method="LSODA")`` drives the Fortran LSODA one step at a time from Python
(about 30 us of Python a step, around a right-hand side of a few us); ``odeint`` calls the
same LSODA, whose loop then runs in Fortran and calls back only the right-hand side and
the Jacobian. For a segment with no event to locate (a revolution at a prescribed speed)
:func:`lsoda_segment` takes that path, with ``solve_ivp``'s settings: the same tolerances,
the same largest step (``hmax``), the end of the span as a critical time LSODA never
steps past (``tcrit``, as ``solve_ivp`` passes its ``t_bound``) and LSODA's own first
step for the whole span (:func:`first_step`: LSODA's own rule with the end of the span as
its first output time, so that the steps never depend on the sample times); the samples
are LSODA's interpolant at the sample times, as ``solve_ivp``'s dense output is. The two drivers do not take the very same steps (scipy builds them from two
copies of LSODA), so they agree to the tolerances, not to the bit
(``tests/coupled/test_lsoda_loop.py``): on the shop-air map to 5e-7 of a cycle's work at
rtol = 1e-7, against the cycle tolerance of 1e-4.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.errors import SolverError

#: Steps LSODA may take between two sample times [-] (a revolution sampled at its two
#: ends only is one interval of a few thousand steps).
MAX_STEPS = 10_000_000
#: ``solve_ivp`` options this path honours; any other sends a segment to ``solve_ivp``.
OPTIONS = frozenset({"max_step"})


#: LSODA's unit roundoff [-].
UNIT_ROUNDOFF = float(np.finfo(float).eps)


def first_step(
    f0: FloatArray, z0: FloatArray, t0: float, t1: float, rtol: float, atol: float,
    max_step: float,
) -> float:
    """LSODA's initial step for the output time ``t1`` [s] (DLSODA's rule, as it computes
    it when none is given): h0 = 1 / sqrt(1 / (tol w0^2) + tol max_i (f_i / ewt_i)^2) with
    tol = rtol within [100 u, 1e-3], w0 = max(|t0|, |t1|) and ewt = rtol |z0| + atol, at
    most |t1 - t0| and ``max_step`` (0: no bound).

    ``odeint`` would otherwise take the first *sample* time as that output time, so that
    a revolution sampled densely would start with another step than one sampled at its
    ends only.
    """
    tol = min(max(rtol, 100.0 * UNIT_ROUNDOFF), 1e-3)
    w0 = max(abs(t0), abs(t1))
    weights = 1.0 / (rtol * np.abs(z0) + atol)
    norm = float(np.max(np.abs(f0) * weights)) if f0.size else 0.0
    h0 = min(1.0 / math.sqrt(1.0 / (tol * w0 * w0) + tol * norm * norm), abs(t1 - t0))
    if max_step > 0.0:
        h0 = min(h0, max_step)
    return h0


def lsoda_segment(
    rhs: Callable[[float, FloatArray], FloatArray],
    jac: Callable[[float, FloatArray], FloatArray] | None,
    t_span: tuple[float, float],
    z0: FloatArray,
    t_eval: FloatArray,
    rtol: float,
    atol: float,
    args: tuple[Any, ...] = (),
    **options: Any,
) -> tuple[FloatArray, FloatArray]:
    """The state at ``t_eval`` of ``z' = rhs(t, z)`` from ``z0`` at ``t_span[0]``.

    Parameters
    ----------
    rhs, jac : callable
        ``rhs(t, z, *args)`` and its Jacobian ``jac(t, z, *args)`` [d rhs_i / d z_j]
        (``solve_ivp``'s convention); ``jac`` None: LSODA's finite differences.
    t_span : (float, float)
        Start and end [s]; LSODA never steps past the end.
    z0 : ndarray
        Initial state.
    t_eval : ndarray
        Increasing sample times within ``t_span`` [s].
    rtol, atol : float
        LSODA's tolerances.
    args : tuple
        Further arguments of ``rhs`` and ``jac`` (a compiled kernel's arrays: then no
        Python function stands between LSODA and the kernel).
    **options
        ``max_step`` [s] (:data:`OPTIONS`).

    Returns
    -------
    t, z : ndarray
        ``t_eval`` and the states there, shape (n, len(t_eval)).

    Raises
    ------
    SolverError
        LSODA stopped before the end (its message in one line), or a sample is not finite.
    """
    from scipy.integrate import ODEintWarning, odeint

    t0, t1 = float(t_span[0]), float(t_span[1])
    times = np.asarray(t_eval, dtype=float)
    lead = times.size == 0 or times[0] != t0
    grid = np.concatenate([[t0], times]) if lead else times
    start = np.asarray(z0, dtype=float)
    hmax = float(options.get("max_step", 0.0))
    hmax = 0.0 if not math.isfinite(hmax) else hmax
    h0 = first_step(np.asarray(rhs(t0, start, *args), dtype=float), start, t0, t1, rtol,
                    atol, hmax)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ODEintWarning)
        try:
            z, info = odeint(
                rhs, start, grid, args=args, Dfun=jac, tfirst=True, rtol=rtol, atol=atol,
                h0=h0, hmax=hmax, mxstep=MAX_STEPS, tcrit=np.array([t1]), full_output=True,
                printmessg=False,
            )
        except ODEintWarning as exc:
            raise SolverError(f"solve_ivp failed: {str(exc).splitlines()[0]} (method LSODA)") from None
    if info["message"] != "Integration successful.":
        raise SolverError(f"solve_ivp failed: {info['message']} (method LSODA)")
    if not np.all(np.isfinite(z)):
        raise SolverError("solve_ivp failed: non-finite solution (method LSODA)")
    z = z[1:] if lead else z
    return times, np.ascontiguousarray(z.T)


def segment_while_positive(
    watch: Callable[[FloatArray], float],
    rhs: Callable[..., FloatArray],
    jac: Callable[..., FloatArray] | None,
    t_span: tuple[float, float],
    z0: FloatArray,
    t_eval: FloatArray,
    rtol: float,
    atol: float,
    args: tuple[Any, ...] = (),
    **options: Any,
) -> tuple[FloatArray, FloatArray] | None:
    """:func:`lsoda_segment` if ``watch(z)`` stays > 0 at every state the right-hand side
    is evaluated at after the start (a superset of the solver's step ends, where
    ``solve_ivp`` looks for a terminal event on that value): ``(t, z)``; None when it does
    not, or when LSODA fails (then ``solve_ivp`` locates the event, or says what fails,
    from the segment's start).

    LSODA stops at the first state whose watched value is not positive: the right-hand
    side raises, ``odeint`` passes the exception on at once, and no step is taken beyond
    the event (a stall early in a long span would otherwise be integrated past, through
    a motion the run never has, before ``solve_ivp`` starts again).
    """
    t0 = float(t_span[0])

    def watched(t: float, z: FloatArray, *rest: Any) -> FloatArray:
        if t > t0 and not watch(z) > 0.0:
            raise _Crossed
        return rhs(t, z, *rest)

    try:
        return lsoda_segment(watched, jac, t_span, z0, t_eval, rtol, atol, args, **options)
    except (SolverError, _Crossed):
        return None


class _Crossed(Exception):
    """The watched value of :func:`segment_while_positive` is not positive."""
