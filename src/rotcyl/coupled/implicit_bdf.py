"""scipy's BDF for numba: variable order 1-5 (NDF), dense output, terminal events.

Longer than 400 lines: one algorithm, the text of one generated module (its step, Newton
iteration, LU, dense output, event roots and loop call one another as numba globals and
are compiled together, :data:`KERNEL`), so it is kept in one file.

This module is the *source* of a compiled stepper, as :mod:`rotcyl.rigid.explicit_rk` is:
its functions are written in the subset of Python numba compiles, and they call three
globals this module does not define, ``ode_rhs(t, z, args, out)``, ``ode_jac(t, z, args,
out)`` and ``ode_events(t, z, args, g)``. The generated air module
(:mod:`rotcyl.coupled.air_module`) is the air kernel's entry points, those three hooks
and this text, each function compiled with ``numba.njit(cache=True)``, so that the whole
step loop runs as machine code, cached per rigid derivation, and no function is passed as
an argument (numba cannot cache a function that takes another).

The algorithm is scipy's ``BDF`` (``scipy.integrate._ivp.bdf``, 1.17) step for step: the
quasi-constant step size in the backward-difference array ``D`` (changed by ``R U`` on
every step-size change), the NDF coefficients of Shampine and Reichelt (1997) (kappa =
-0.1850, -1/9, -0.0823, -0.0415), the simplified Newton iteration of at most 4 iterations
with its convergence-rate test and tolerance max(10 eps / rtol, min(0.03, rtol^0.5)), one
LU factorisation per step size (refactored on a change of step or Jacobian), the Jacobian
re-evaluated only when Newton fails with a stale one, the step halved when it fails with a
fresh one, the error estimate error_const[k] * d in the RMS norm scaled by atol + rtol
|y_new|, the step factor safety err^(-1/(k+1)) bounded to [0.2, 10] with the safety 0.9
(2 n_max + 1) / (2 n_max + n_iter), the order change by the error estimates of orders k -
1, k, k + 1 once k + 1 equal steps have been taken, the minimum step of 10 ulp of t, the
last step clipped to t_end, and scipy's dense output (the interpolating polynomial of
``D`` after the step). The starting step is scipy's ``select_initial_step`` (order 1).
Events are ``solve_ivp``'s: the sign change of each event function between two accepted
steps in its direction (``find_active_events``), the root by Brent's method on the dense
output to 4 eps (``solve_event_equation``), the earliest root ending the run (every event
here is terminal), with the samples up to it. What differs is rounding: the LU
factorisation and the dot products are this module's loops, not LAPACK's and BLAS's,
and only the block of the iteration matrix on the Jacobian's non-zero columns is
factorised, so a run agrees with ``solve_ivp(method="BDF")`` to rounding on a step; where
rounding tips a Newton or step decision the two part by their local errors (below rtol).

An event function may answer NaN: the value needs Python (the CoolProp phase test of
:meth:`rotcyl.coupled.engine.CoupledEngine.outside_gas`). :func:`bdf_advance` then pauses
with :data:`NEED_EVENTS` after the accepted step, before its events and samples; the
driver fills the values in and calls :func:`bdf_after_step` (or locates the event
itself, :mod:`rotcyl.coupled.bdf_solve`).
"""

import math

import numpy as np

#: Status codes of :func:`bdf_advance` [-].
RUNNING = 0
FINISHED = 1
EVENT = 2
STEP_TOO_SMALL = 3
NEED_EVENTS = 4
ROOT_FAILED = 5

#: Slots of the ``info`` array: time and time of the step before [s], |h| [s], order,
#: equal steps taken, LU up to date (1) [-], rhs and Jacobian evaluations, LU
#: factorisations, accepted steps, next output sample, event index (-1: none) [-], event
#: time [s], Newton tolerance, the Newton iteration's last contraction rate (-1: unknown) [-],
#: the c = h / alpha of the iteration matrix I - c J the LU factors hold [s].
T_NOW, T_OLD, H_ABS, ORDER, N_EQUAL, LU_OK = 0, 1, 2, 3, 4, 5
NFEV, NJEV, NLU, N_STEPS, I_OUT, I_EVENT, T_EVENT, NEWTON_TOL = 6, 7, 8, 9, 10, 11, 12, 13
RATE, C_LU = 14, 15
INFO_SIZE = 16

MAX_ORDER = 5
NEWTON_MAXITER = 4
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
#: Root-finding tolerances of the events (scipy's ``solve_event_equation``) [-].
EPS = 2.220446049250313e-16
ROOT_TOL = 4.0 * EPS
ROOT_MAXITER = 100

#: The functions compiled with ``numba.njit`` (the hooks are compiled besides).
KERNEL = (
    "bdf_coefficients",
    "_norm",
    "_scaled_norm",
    "_lu_factor",
    "_lu_solve",
    "_iteration_solve",
    "_change_d",
    "_newton",
    "_step",
    "bdf_dense",
    "_event_value",
    "_event_root",
    "bdf_start",
    "bdf_after_step",
    "bdf_advance",
)


def ode_rhs(t, z, args, out):  # the placeholders the generated module replaces
    """dz/dt at ``(t, z)`` into ``out``."""
    raise NotImplementedError


def ode_jac(t, z, args, out):
    """d(dz/dt)/dz at ``(t, z)`` into ``out``."""
    raise NotImplementedError


def ode_events(t, z, args, g):
    """The event functions' values at ``(t, z)`` into ``g`` (NaN: ask Python)."""
    raise NotImplementedError


def bdf_coefficients():
    """gamma, alpha and error_const of the NDF orders 0..5, as scipy's BDF computes them."""
    kappa = np.array([0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0])
    gamma = np.zeros(MAX_ORDER + 1)
    for k in range(1, MAX_ORDER + 1):
        gamma[k] = gamma[k - 1] + 1.0 / k
    alpha = (1.0 - kappa) * gamma
    error_const = np.empty(MAX_ORDER + 1)
    for k in range(MAX_ORDER + 1):
        error_const[k] = kappa[k] * gamma[k] + 1.0 / (k + 1)
    return gamma, alpha, error_const


def _norm(x):
    """RMS norm, as scipy's ``common.norm``."""
    s = 0.0
    for v in x:
        s += v * v
    return math.sqrt(s) / math.sqrt(x.size)


def _scaled_norm(factor, x, scale):
    """RMS norm of ``factor * x / scale``."""
    s = 0.0
    for i in range(x.size):
        v = factor * x[i] / scale[i]
        s += v * v
    return math.sqrt(s) / math.sqrt(x.size)


def _lu_factor(a, piv, n):
    """LU factorisation of ``a[:n, :n]`` in place, partial pivoting (rows swapped, ``piv``)."""
    for k in range(n):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                p = i
        piv[k] = p
        if p != k:
            for j in range(n):
                a[k, j], a[p, j] = a[p, j], a[k, j]
        pivot = a[k, k]
        if pivot == 0.0:
            continue  # singular: the solve gives inf or NaN and Newton fails (as LAPACK's)
        for i in range(k + 1, n):
            a[i, k] /= pivot
        for i in range(k + 1, n):
            lik = a[i, k]
            if lik != 0.0:
                for j in range(k + 1, n):
                    a[i, j] -= lik * a[k, j]


def _lu_solve(lu, piv, b):
    """Solve ``A x = b`` in place of ``b`` from :func:`_lu_factor`'s ``lu`` and ``piv``."""
    n = b.size
    for k in range(n):
        p = piv[k]
        if p != k:
            b[k], b[p] = b[p], b[k]
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= lu[i, j] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= lu[i, j] * b[j]
        b[i] = s / lu[i, i]


def _iteration_solve(lu, piv, jac, c, dyn, rest, b, tmp):
    """Solve (I - c J) x = b in place of ``b``, J zero outside the columns ``dyn``.

    ``lu`` holds the LU factors of the block (I - c J)[dyn, dyn] (:func:`_lu_factor` on
    its leading corner): x[dyn] solves it on b[dyn], and the rows ``rest``, whose columns
    of J are zero, follow as x[rest] = b[rest] + c J[rest, dyn] x[dyn]. The same x as a
    solve with the whole matrix, from a factorisation of its non-trivial block only.
    """
    nd = dyn.size
    for k in range(nd):
        tmp[k] = b[dyn[k]]
    _lu_solve(lu, piv, tmp[:nd])
    for k in range(nd):
        b[dyn[k]] = tmp[k]
    for r in rest:
        s = 0.0
        for k in range(nd):
            s += jac[r, dyn[k]] * tmp[k]
        b[r] += c * s


def _change_d(d_arr, order, factor):
    """scipy's ``change_D``: the differences of ``D`` for a step ``factor`` times as long."""
    m = order + 1
    r = np.zeros((m, m))
    u = np.zeros((m, m))
    for j in range(m):
        r[0, j] = 1.0
        u[0, j] = 1.0
    for i in range(1, m):
        for j in range(m):
            if j == 0:
                r[i, j] = 0.0
                u[i, j] = 0.0
            else:
                r[i, j] = r[i - 1, j] * (i - 1 - factor * j) / i
                u[i, j] = u[i - 1, j] * (i - 1 - j) / i
    ru = np.zeros((m, m))
    for i in range(m):
        for k in range(m):
            rik = r[i, k]
            if rik != 0.0:
                for j in range(m):
                    ru[i, j] += rik * u[k, j]
    n = d_arr.shape[1]
    new = np.zeros((m, n))
    for i in range(m):
        for k in range(m):
            c = ru[k, i]
            if c != 0.0:
                for j in range(n):
                    new[i, j] += c * d_arr[k, j]
    for i in range(m):
        for j in range(n):
            d_arr[i, j] = new[i, j]


def _newton(
    t_new, y_predict, c, psi, lu, piv, jac, dyn, rest, scale, tol, args, y, d, f, dy, tmp, info,
    memory,
):
    """scipy's ``solve_bdf_system``: (converged, iterations); ``y`` and ``d`` filled.

    With ``memory`` the first iteration may already converge, judged by the rate of the
    iterations before (``info[RATE]``, as LSODE's ``crate``): scipy's test waits for a
    second iteration to measure a rate, so that every step costs two right-hand sides at
    least. The rate is kept from one solve to the next (each measured rate r updates it to
    max(r, 0.2 rate), LSODE's rule) and forgotten with a new Jacobian and when the step
    fails its error test (which an unconverged iterate would fail: the retry measures the
    rate again).
    """
    n = y.size
    for i in range(n):
        y[i] = y_predict[i]
        d[i] = 0.0
    dy_norm_old = -1.0
    converged = False
    k = 0
    for k in range(NEWTON_MAXITER):
        info[NFEV] += 1.0
        ode_rhs(t_new, y, args, f)
        finite = True
        for i in range(n):
            if not math.isfinite(f[i]):
                finite = False
        if not finite:
            break
        for i in range(n):
            dy[i] = c * f[i] - psi[i] - d[i]
        # the matrix the factors hold (a stale c after a failed error test, as scipy's
        # LU): its rows outside the block with the same c, so that x solves one matrix
        # I - c_lu J and the linear invariants of the system (mass counters) hold
        _iteration_solve(lu, piv, jac, info[C_LU], dyn, rest, dy, tmp)
        dy_norm = _scaled_norm(1.0, dy, scale)
        rate = -1.0
        if dy_norm_old >= 0.0:
            rate = dy_norm / dy_norm_old
            if memory:
                old = info[RATE]
                info[RATE] = rate if old < 0.0 else max(rate, 0.2 * old)
        if rate >= 0.0 and (
            rate >= 1.0 or rate ** (NEWTON_MAXITER - k) / (1.0 - rate) * dy_norm > tol
        ):
            break
        for i in range(n):
            y[i] += dy[i]
            d[i] += dy[i]
        if rate < 0.0 and memory and 0.0 <= info[RATE] < 1.0:
            rate = info[RATE]  # the first iteration, judged by the rate before
        if dy_norm == 0.0 or (rate >= 0.0 and rate / (1.0 - rate) * dy_norm < tol):
            converged = True
            break
        dy_norm_old = dy_norm
    return converged, k + 1


def _step(
    t_bound, args, rtol, atol, max_step, coef, memory, dyn, rest, d_arr, jac, lu, piv, y_out,
    info, work,
):
    """One accepted step of scipy's ``BDF._step_impl`` (0, or :data:`STEP_TOO_SMALL`).

    ``work`` holds 7 rows of scratch: the predictor, psi, scale, d, f, the Newton step and
    the block solve's. J is zero outside the columns ``dyn`` (``rest`` the others).
    ``memory``: Newton's test as :func:`_newton` says (False: scipy's).
    On success ``y_out`` is the new state and ``info`` holds the new time, step and order.
    """
    gamma, alpha, error_const = coef[0], coef[1], coef[2]
    n = y_out.size
    y_predict, psi, scale, d, f, dy, tmp = work[0], work[1], work[2], work[3], work[4], work[5], work[6]
    t = info[T_NOW]
    order = int(info[ORDER])
    min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
    h_abs = info[H_ABS]
    if h_abs > max_step:
        _change_d(d_arr, order, max_step / h_abs)
        h_abs = max_step
        info[N_EQUAL] = 0.0
    elif h_abs < min_step:
        _change_d(d_arr, order, min_step / h_abs)
        h_abs = min_step
        info[N_EQUAL] = 0.0
    lu_ok = info[LU_OK] != 0.0
    current_jac = False
    n_iter = 0
    t_new = t
    while True:
        if h_abs < min_step:
            return STEP_TOO_SMALL
        t_new = t + h_abs
        if t_new - t_bound > 0.0:
            t_new = t_bound
            _change_d(d_arr, order, abs(t_new - t) / h_abs)
            info[N_EQUAL] = 0.0
            lu_ok = False
        h = t_new - t
        h_abs = abs(h)
        for i in range(n):
            s = 0.0
            for k in range(order + 1):
                s += d_arr[k, i]
            y_predict[i] = s
            scale[i] = atol + rtol * abs(s)
            p = 0.0
            for k in range(1, order + 1):
                p += d_arr[k, i] * gamma[k]
            psi[i] = p / alpha[order]
        converged = False
        c = h / alpha[order]
        while not converged:
            if not lu_ok:
                nd = dyn.size
                for i in range(nd):
                    for j in range(nd):
                        lu[i, j] = -c * jac[dyn[i], dyn[j]]
                    lu[i, i] += 1.0
                _lu_factor(lu, piv, nd)
                info[C_LU] = c
                info[NLU] += 1.0
                lu_ok = True
            converged, n_iter = _newton(
                t_new, y_predict, c, psi, lu, piv, jac, dyn, rest, scale, info[NEWTON_TOL], args,
                y_out, d, f, dy, tmp, info, memory,
            )
            if not converged:
                if current_jac:
                    break
                ode_jac(t_new, y_predict, args, jac)
                info[NJEV] += 1.0
                info[RATE] = -1.0
                lu_ok = False
                current_jac = True
        if not converged:
            h_abs *= 0.5
            _change_d(d_arr, order, 0.5)
            info[N_EQUAL] = 0.0
            lu_ok = False
            continue
        safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
        for i in range(n):
            scale[i] = atol + rtol * abs(y_out[i])
        error_norm = _scaled_norm(error_const[order], d, scale)
        if error_norm > 1.0:
            factor = max(MIN_FACTOR, safety * error_norm ** (-1.0 / (order + 1)))
            h_abs *= factor
            _change_d(d_arr, order, factor)
            info[N_EQUAL] = 0.0
            if memory:
                info[RATE] = -1.0  # measure the rate again: the error may be Newton's
        else:
            break
    info[N_EQUAL] += 1.0
    info[T_OLD] = t
    info[T_NOW] = t_new
    info[H_ABS] = h_abs
    info[N_STEPS] += 1.0
    for i in range(n):
        d_arr[order + 2, i] = d[i] - d_arr[order + 1, i]
        d_arr[order + 1, i] = d[i]
    for k in range(order, -1, -1):
        for i in range(n):
            d_arr[k, i] += d_arr[k + 1, i]
    if info[N_EQUAL] < order + 1:
        info[LU_OK] = 1.0 if lu_ok else 0.0
        return 0
    norms = np.empty(3)
    norms[0] = _scaled_norm(error_const[order - 1], d_arr[order], scale) if order > 1 else np.inf
    norms[1] = error_norm
    norms[2] = (
        _scaled_norm(error_const[order + 1], d_arr[order + 2], scale)
        if order < MAX_ORDER
        else np.inf
    )
    best = 0
    best_factor = -1.0
    for k in range(3):
        # norm ** (-1 / (order - 1 + k)); a zero norm allows any step (inf, as numpy's)
        fk = np.inf if norms[k] == 0.0 else norms[k] ** (-1.0 / (order + k))
        if fk > best_factor:
            best_factor = fk
            best = k
    order += best - 1
    info[ORDER] = float(order)
    factor = min(MAX_FACTOR, safety * best_factor)
    info[H_ABS] = h_abs * factor
    _change_d(d_arr, order, factor)
    info[N_EQUAL] = 0.0
    info[LU_OK] = 0.0
    return 0


def bdf_dense(t, d_arr, info, out):
    """The state at ``t`` in the last step [T_OLD, T] from the dense output (scipy's)."""
    order = int(info[ORDER])
    h = info[H_ABS]
    t_new = info[T_NOW]
    n = out.size
    for i in range(n):
        out[i] = d_arr[0, i]
    p = 1.0
    for j in range(order):
        p *= (t - (t_new - h * j)) / (h * (1 + j))
        for i in range(n):
            out[i] += d_arr[j + 1, i] * p


def _event_value(k, t, d_arr, info, args, state, g):
    """Event ``k`` at time ``t`` of the last step, from the dense output."""
    bdf_dense(t, d_arr, info, state)
    ode_events(t, state, args, g)
    return g[k]


def _event_root(k, t_a, t_b, d_arr, info, args, state, g):
    """Brent's root of event ``k`` in [t_a, t_b] on the dense output (xtol = rtol = 4 eps)."""
    a, b = t_a, t_b
    fa = _event_value(k, a, d_arr, info, args, state, g)
    fb = _event_value(k, b, d_arr, info, args, state, g)
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if (fa < 0.0) == (fb < 0.0) or not (math.isfinite(fa) and math.isfinite(fb)):
        return math.nan  # no sign change on the dense output (scipy's brentq raises)
    c, fc = a, fa  # the other end of the bracket
    step_old = b - a  # the step before the last, and the last
    step = step_old
    for _ in range(ROOT_MAXITER):
        if fa != 0.0 and fb != 0.0 and (fa < 0.0) != (fb < 0.0):
            c, fc = a, fa
            step_old = b - a
            step = step_old
        if abs(fc) < abs(fb):  # b is the best estimate
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 0.5 * (ROOT_TOL + ROOT_TOL * abs(b))
        half = 0.5 * (c - b)
        if fb == 0.0 or abs(half) < tol:
            return b
        if abs(step_old) > tol and abs(fb) < abs(fa):
            if a == c:  # secant
                trial = -fb * (b - a) / (fb - fa)
            else:  # inverse quadratic interpolation
                slope_a = (fa - fb) / (a - b)
                slope_c = (fc - fb) / (c - b)
                trial = -fb * (fc * slope_c - fa * slope_a) / (slope_c * slope_a * (fc - fa))
            if 2.0 * abs(trial) < min(abs(step_old), 3.0 * abs(half) - tol):
                step_old = step
                step = trial
            else:
                step_old = half
                step = half
        else:
            step_old = half
            step = half
        a, fa = b, fb
        if abs(step) > tol:
            b += step
        else:
            b += tol if half > 0.0 else -tol
        fb = _event_value(k, b, d_arr, info, args, state, g)
    return b


def bdf_start(t0, y0, t_bound, args, rtol, atol, max_step, first_step, d_arr, jac, info, g, work):
    """scipy's ``BDF.__init__``: the derivative, the first step, J and ``D``; events at t0.

    ``first_step`` <= 0 selects the step as ``select_initial_step`` does (order 1).
    """
    n = y0.size
    for k in range(INFO_SIZE):
        info[k] = 0.0
    info[T_NOW] = t0
    info[T_OLD] = t0
    info[ORDER] = 1.0
    info[I_EVENT] = -1.0
    info[RATE] = -1.0
    info[NEWTON_TOL] = max(10.0 * EPS / rtol, min(0.03, math.sqrt(rtol)))
    f0 = work[0]
    info[NFEV] += 1.0
    ode_rhs(t0, y0, args, f0)
    interval = abs(t_bound - t0)
    if first_step > 0.0:
        h_abs = first_step
    elif interval == 0.0:
        h_abs = 0.0
    else:
        scale = work[1]
        for i in range(n):
            scale[i] = atol + abs(y0[i]) * rtol
        d0 = _scaled_norm(1.0, y0, scale)
        d1 = _scaled_norm(1.0, f0, scale)
        h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h0 = min(h0, interval)
        y1 = work[2]
        for i in range(n):
            y1[i] = y0[i] + h0 * f0[i]
        f1 = work[3]
        info[NFEV] += 1.0
        ode_rhs(t0 + h0, y1, args, f1)
        s = 0.0
        for i in range(n):
            v = (f1[i] - f0[i]) / scale[i]
            s += v * v
        d2 = math.sqrt(s) / math.sqrt(n) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** 0.5
        h_abs = min(100.0 * h0, h1, interval, max_step)
    info[H_ABS] = h_abs
    info[NJEV] += 1.0
    ode_jac(t0, y0, args, jac)
    for i in range(n):
        d_arr[0, i] = y0[i]
        d_arr[1, i] = f0[i] * h_abs
    if g.size:
        ode_events(t0, y0, args, g)


def bdf_after_step(
    t_bound, args, d_arr, info, g, g_new, g_work, directions, t_eval, out, y_event, work
):
    """Events and samples of the step just taken (``solve_ivp``'s loop after ``step()``).

    ``g`` holds the events' values at the step's start and ``g_new`` at its end (no NaN):
    an event whose sign changes in its direction ends the run at its root (the earliest
    of several), ``y_event`` the state there. The samples of ``t_eval`` in the step, up
    to that root, go to ``out``. ``g_work`` is scratch of the events' size. Returns
    :data:`RUNNING`, :data:`FINISHED` (``t_bound`` reached), :data:`EVENT`, or
    :data:`ROOT_FAILED` (the event ``info[I_EVENT]`` changes sign between the steps but
    not on the dense output).
    """
    t_old, t_new = info[T_OLD], info[T_NOW]
    t_end = t_new
    status = RUNNING
    best = -1
    for k in range(g.size):
        up = g[k] <= 0.0 and g_new[k] >= 0.0
        down = g[k] >= 0.0 and g_new[k] <= 0.0
        active = (
            (up and directions[k] > 0.0)
            or (down and directions[k] < 0.0)
            or ((up or down) and directions[k] == 0.0)
        )
        if active:
            root = _event_root(k, t_old, t_new, d_arr, info, args, work[0], g_work)
            if math.isnan(root):
                info[I_EVENT] = float(k)
                return ROOT_FAILED
            if best < 0 or root < t_end:
                best, t_end = k, root
    for k in range(g.size):
        g[k] = g_new[k]
    if best >= 0:
        status = EVENT
        info[I_EVENT] = float(best)
        info[T_EVENT] = t_end
        bdf_dense(t_end, d_arr, info, y_event)
    i_out = int(info[I_OUT])
    m = t_eval.size
    sample = work[0]
    while i_out < m and t_eval[i_out] <= t_end:
        bdf_dense(t_eval[i_out], d_arr, info, sample)
        for i in range(sample.size):
            out[i, i_out] = sample[i]
        i_out += 1
    info[I_OUT] = float(i_out)
    if status == RUNNING and t_new >= t_bound:
        status = FINISHED
    return status


def bdf_advance(
    t_bound, t_pause, max_steps, args, rtol, atol, max_step, coef, memory, dyn, rest, d_arr, jac,
    lu, piv, y, info, g, g_new, g_work, directions, t_eval, out, y_event, work,
):
    """Step until the end, an event, ``t_pause`` or ``max_steps`` steps (then RUNNING).

    Returns a status code; :data:`NEED_EVENTS` when an event value at the new step is NaN
    (``g_new`` holds the others; the driver fills it in and calls :func:`bdf_after_step`).
    """
    for _ in range(max_steps):
        if info[T_NOW] == t_bound:
            return FINISHED
        status = _step(
            t_bound, args, rtol, atol, max_step, coef, memory, dyn, rest, d_arr, jac, lu, piv, y,
            info, work,
        )
        if status != 0:
            return status
        if g.size:
            ode_events(info[T_NOW], y, args, g_new)
            for k in range(g.size):
                if math.isnan(g_new[k]):
                    return NEED_EVENTS
        status = bdf_after_step(
            t_bound, args, d_arr, info, g, g_new, g_work, directions, t_eval, out, y_event, work
        )
        if status != RUNNING:
            return status
        if info[T_NOW] >= t_pause:
            return RUNNING
    return RUNNING
