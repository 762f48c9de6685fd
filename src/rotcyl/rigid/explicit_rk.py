"""Explicit embedded Runge-Kutta pairs for numba: scipy's RK23, RK45 and DOP853, compiled.

This module is the *source* of a compiled stepper, not a stepper one calls: its functions
are written in the subset of Python numba compiles, and they call a global ``rhs(t, y,
args, out)`` that this module does not define. A model's compiled module
(:mod:`rotcyl.rigid.compiled_run`) is this text followed by the model's ``rhs`` and
``numba.njit(cache=True)`` on every name of :data:`KERNEL`, written to the derivation
cache folder, so that machine code is cached per model and no function is passed as an
argument (numba cannot cache a function that takes another as argument).

The algorithm is scipy's (``scipy.integrate._ivp.rk``, 1.17), step for step: the starting
step of ``select_initial_step``, the RMS error norm with scale atol + rtol max(|y|, |y_new|)
(DOP853: the 5th/3rd-order blended norm), the step factor 0.9 err^(-1/(q+1)) bounded to
[0.2, 10] (not above 1 right after a rejection), the minimum step of 10 ulp of t, the
last step clipped to t_end, and dense output at the sample times inside each accepted step
(RK23/RK45: ``K^T P``; DOP853: the 7th-order interpolant with its three extra stages). The
tableaus are passed in (taken from scipy's classes by the driver). Sums run in the order of
scipy's ``np.dot``, so results agree with ``solve_ivp`` to rounding (1e-13 relative on a
step, accumulating like any round-off, far below the tolerance).

Guards, as :func:`rotcyl.rigid.solve.integrate` has them: every ``rhs`` evaluation is
counted against a budget (stop *before* the call that would exceed it) and the sum of each
derivative must be finite; either stops the run with a status code and the time and state
in ``bad``.
"""

import math

import numpy as np

#: Status codes of :func:`rk_advance` [-].
RUNNING = 0
FINISHED = 1
BUDGET_SPENT = 2
NON_FINITE = 3
STEP_TOO_SMALL = 4

#: Slots of the ``info`` array: time [s], |h| of the next step [s], rhs evaluations,
#: next output sample, accepted steps, rejected steps [-].
T, H_ABS, NFEV, I_OUT, N_STEPS, N_REJECTED = 0, 1, 2, 3, 4, 5
INFO_SIZE = 6

#: Method kinds: a pair with ``K^T P`` dense output (RK23, RK45), or DOP853.
KIND_RK = 0
KIND_DOP853 = 1

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0

#: The functions compiled with ``numba.njit`` (the model's ``rhs`` is compiled besides).
KERNEL = ("_rms", "_evaluate", "rk_start", "rk_advance", "_dense_rk", "_dense_dop853")


def rhs(t, y, args, out):  # the placeholder a model's module replaces
    """d y/dt at ``(t, y)`` into ``out``; defined by each model's compiled module."""
    raise NotImplementedError


def _rms(x):
    """RMS norm, as scipy's ``common.norm``."""
    s = 0.0
    for v in x:
        s += v * v
    return math.sqrt(s) / math.sqrt(x.size)


def _evaluate(t, y, args, out, info, max_calls, bad):
    """One counted, checked ``rhs`` call; returns 0 or a status code (state in ``bad``)."""
    if info[NFEV] + 1.0 > max_calls:
        bad[0] = t
        bad[1:] = y
        return BUDGET_SPENT
    info[NFEV] += 1.0
    rhs(t, y, args, out)
    s = 0.0
    for v in out:
        s += v
    if not math.isfinite(s):
        bad[0] = t
        bad[1:] = y
        return NON_FINITE
    return 0


def rk_start(y0, t_end, args, rtol, atol, max_step, first_step, order, y, f, info, max_calls, bad):
    """Initial derivative and step (scipy's ``select_initial_step`` unless ``first_step`` > 0).

    ``order`` is the error estimator's order. Fills ``y``, ``f`` and ``info``; returns 0 or
    a status code.
    """
    n = y0.size
    y[:] = y0
    for k in range(INFO_SIZE):
        info[k] = 0.0
    status = _evaluate(0.0, y, args, f, info, max_calls, bad)
    if status != 0:
        return status
    if first_step > 0.0:
        info[H_ABS] = first_step
        return 0
    interval = abs(t_end)
    if interval == 0.0:
        info[H_ABS] = 0.0
        return 0
    scale = np.empty(n)
    for k in range(n):
        scale[k] = atol + abs(y0[k]) * rtol
    d0 = _rms(y0 / scale)
    d1 = _rms(f / scale)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, interval)
    y1 = y0 + h0 * f
    f1 = np.empty(n)
    status = _evaluate(h0, y1, args, f1, info, max_calls, bad)
    if status != 0:
        return status
    d2 = _rms((f1 - f) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (order + 1))
    info[H_ABS] = min(100.0 * h0, h1, interval, max_step)
    return 0


def _dense_rk(t_old, t_new, h, y_old, K, P, t_eval, info, out):
    """Samples of ``t_eval`` in (t_old, t_new] from ``y_old + h K^T P x^k`` (RK23, RK45).

    ``t_new`` is the step's end as the stepper holds it (``t_end`` exactly on the last
    step), not ``t_old + h``, which can round below it and leave the last sample unfilled.
    """
    n = y_old.size
    m = t_eval.size
    nq = P.shape[1]
    ns = P.shape[0]
    q = np.zeros((n, nq))
    for i in range(n):
        for j in range(nq):
            s = 0.0
            for r in range(ns):
                s += K[r, i] * P[r, j]
            q[i, j] = s
    i_out = int(info[I_OUT])
    while i_out < m and t_eval[i_out] <= t_new:
        x = (t_eval[i_out] - t_old) / h
        for i in range(n):
            p = 1.0
            s = 0.0
            for j in range(nq):
                p *= x
                s += q[i, j] * p
            out[i, i_out] = h * s + y_old[i]
        i_out += 1
    info[I_OUT] = i_out


def _dense_dop853(
    t_old, t_new, h, y_old, y, f, K, A, C, D, n_stages, t_eval, args, info, max_calls, bad, out
):
    """Samples in (t_old, t_new] from DOP853's 7th-order interpolant; 0 or a status.

    ``t_new`` is the step's end as the stepper holds it (as in :func:`_dense_rk`).
    """
    n = y_old.size
    m = t_eval.size
    n_ext = K.shape[0]
    ytmp = np.empty(n)
    for s in range(n_stages + 1, n_ext):
        for i in range(n):
            acc = 0.0
            for r in range(s):
                acc += K[r, i] * A[s, r]
            ytmp[i] = y_old[i] + acc * h
        status = _evaluate(t_old + C[s] * h, ytmp, args, K[s], info, max_calls, bad)
        if status != 0:
            return status
    n_f = 3 + D.shape[0]
    F = np.empty((n_f, n))
    for i in range(n):
        delta = y[i] - y_old[i]
        F[0, i] = delta
        F[1, i] = h * K[0, i] - delta
        F[2, i] = 2.0 * delta - h * (f[i] + K[0, i])
        for k in range(D.shape[0]):
            acc = 0.0
            for r in range(n_ext):
                acc += D[k, r] * K[r, i]
            F[3 + k, i] = h * acc
    i_out = int(info[I_OUT])
    while i_out < m and t_eval[i_out] <= t_new:
        x = (t_eval[i_out] - t_old) / h
        for i in range(n):
            v = 0.0
            for k in range(n_f):
                v += F[n_f - 1 - k, i]
                if k % 2 == 0:
                    v *= x
                else:
                    v *= 1.0 - x
            out[i, i_out] = v + y_old[i]
        i_out += 1
    info[I_OUT] = i_out
    return 0


def rk_advance(
    kind,
    A,
    B,
    C,
    E,
    E3,
    P,
    n_stages,
    exponent,
    y,
    f,
    K,
    t_end,
    t_pause,
    rtol,
    atol,
    max_step,
    args,
    t_eval,
    out,
    info,
    max_calls,
    bad,
):
    """Step from ``info[T]`` until past ``t_pause`` or to ``t_end``, filling ``out`` at ``t_eval``.

    Parameters are scipy's tableau (``A`` and ``C`` with DOP853's extra stages in their
    rows beyond ``n_stages``; ``E3`` and ``P`` are DOP853's E3 and D), ``exponent`` =
    -1/(error order + 1), the state ``y``, its derivative ``f``, the stage storage ``K``
    (rows: stages + 1, or DOP853's 16), and the run's arrays. Returns a status code:
    RUNNING (paused after ``t_pause``), FINISHED, BUDGET_SPENT, NON_FINITE or
    STEP_TOO_SMALL (``info[T]`` the time it stopped at).
    """
    n = y.size
    y_new = np.empty(n)
    ytmp = np.empty(n)
    scale = np.empty(n)
    err = np.empty(n)
    err3 = np.empty(n)
    y_old = np.empty(n)
    t = info[T]
    if t == t_end:  # scipy: nothing to step; samples at t_end come from the start
        i_out = int(info[I_OUT])
        while i_out < t_eval.size and t_eval[i_out] <= t:
            out[:, i_out] = y
            i_out += 1
        info[I_OUT] = i_out
        return FINISHED
    while True:
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        h_abs = info[H_ABS]
        if h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        rejected = False
        while True:
            if h_abs < min_step:
                info[T] = t
                return STEP_TOO_SMALL
            h = h_abs
            t_new = t + h
            if t_new - t_end > 0.0:
                t_new = t_end
            h = t_new - t
            h_abs = abs(h)
            for i in range(n):
                K[0, i] = f[i]
            for s in range(1, n_stages):
                for i in range(n):
                    acc = 0.0
                    for r in range(s):
                        acc += K[r, i] * A[s, r]
                    ytmp[i] = y[i] + acc * h
                status = _evaluate(t + C[s] * h, ytmp, args, K[s], info, max_calls, bad)
                if status != 0:
                    info[T] = t
                    return status
            for i in range(n):
                acc = 0.0
                for r in range(n_stages):
                    acc += K[r, i] * B[r]
                y_new[i] = y[i] + h * acc
            status = _evaluate(t + h, y_new, args, K[n_stages], info, max_calls, bad)
            if status != 0:
                info[T] = t
                return status
            for i in range(n):
                scale[i] = atol + max(abs(y[i]), abs(y_new[i])) * rtol
            if kind == KIND_DOP853:
                for i in range(n):
                    a5 = 0.0
                    a3 = 0.0
                    for r in range(n_stages + 1):
                        a5 += K[r, i] * E[r]
                        a3 += K[r, i] * E3[r]
                    err[i] = a5 / scale[i]
                    err3[i] = a3 / scale[i]
                e5 = 0.0
                e3 = 0.0
                for i in range(n):
                    e5 += err[i] * err[i]
                    e3 += err3[i] * err3[i]
                if e5 == 0.0 and e3 == 0.0:
                    error_norm = 0.0
                else:
                    error_norm = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)
            else:
                for i in range(n):
                    acc = 0.0
                    for r in range(n_stages + 1):
                        acc += K[r, i] * E[r]
                    err[i] = acc * h / scale[i]
                error_norm = _rms(err)
            if error_norm < 1.0:
                if error_norm == 0.0:
                    factor = MAX_FACTOR
                else:
                    factor = min(MAX_FACTOR, SAFETY * error_norm**exponent)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                break
            h_abs *= max(MIN_FACTOR, SAFETY * error_norm**exponent)
            rejected = True
            info[N_REJECTED] += 1.0
        t_old = t
        for i in range(n):
            y_old[i] = y[i]
            y[i] = y_new[i]
            f[i] = K[n_stages, i]
        t = t_new
        info[T] = t
        info[H_ABS] = h_abs
        info[N_STEPS] += 1.0
        i_out = int(info[I_OUT])
        if i_out < t_eval.size and t_eval[i_out] <= t:
            if kind == KIND_DOP853:
                status = _dense_dop853(
                    t_old,
                    t,
                    h,
                    y_old,
                    y,
                    f,
                    K,
                    A,
                    C,
                    P,
                    n_stages,
                    t_eval,
                    args,
                    info,
                    max_calls,
                    bad,
                    out,
                )
                if status != 0:
                    return status
            else:
                _dense_rk(t_old, t, h, y_old, K, P, t_eval, info, out)
        if t - t_end >= 0.0:
            return FINISHED
        if t >= t_pause:
            return RUNNING
