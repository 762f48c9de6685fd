"""The system's right-hand side in the subset of Python that numba compiles.

This module is both the numpy kernel's code and the *source* of the compiled kernels: the
numpy paths call these functions as plain Python; a compiled model's generated module
holds this module's text (:func:`rotcyl.loads.system.kernel_text`) and compiles every
name of :data:`SYSTEM_KERNEL` with ``numba.njit``, so both kernels evaluate the same formulas and
a change here recompiles the generated modules (their text changes). It imports nothing
of rotcyl and no name here may come from elsewhere.

Everything the functions need is one flat float array ``sp`` packed by
:func:`rotcyl.loads.system.pack` (indices below). The system's own states ``z`` (five,
after the model's) and their rates ``dz``:

====  =========================================================  ====================
z     entry                                                      unit
====  =========================================================  ====================
0     PI integral state I                                        actuator unit
1     work into the load laws, int T_law w_out dt                J
2     electrical energy of the generator, int eta k w_out^2 dt   J
3     work into the vehicle at output 2, int T_s w_2 dt          J
4     work of the traction force, int F_t v dt                   J
====  =========================================================  ====================

The vehicle on output 2 (docs/system.md): the shaft torque T_s = J_dt a_2 + kappa W with
W = J_m a_2 + R the torque the final drive passes on to the wheels (reduced to output 2),
J_m = m r_w^2 / i_f^2, R = F_road r_w / i_f, and kappa = 1/eta when W > 0 (the engine
drives the wheels), eta when W < 0 (the wheels drive the engine). The sign of W does not
depend on kappa (Sherman-Morrison on the mass matrix), so the branch is chosen from
kappa = 1 and is then consistent; a_2 is continuous where W changes sign.
"""

import math

import numpy as np

# ----------------------------------------------------------------------- sp: the header
LAW_OUTPUT = 0  # 1 or 2: the output the laws act on (0: no laws)
POLY_ON, POLY_A, POLY_B, POLY_C = 1, 2, 3, 4
GEN_K, GEN_ETA = 5, 6
TAB_N, TAB_OFF, TAB_EXTRAP = 7, 8, 9
FILE_N, FILE_OFF = 10, 11
VEH_ON, V_MASS, V_RADIUS, V_RATIO, V_ETA = 12, 13, 14, 15, 16
V_CRR, V_CDA, V_RHO, V_SIN, V_COS, V_G, V_JDT, V_WIND, V_SCALE = 17, 18, 19, 20, 21, 22, 23, 24, 25
CTRL = 26  # actuator: 0 none, 1 supply pressure, 2 cut-off angle, 3 drive torque
MEAS = 27  # measured speed: 0 vehicle speed, 1 block speed
KP, KI, TT, UMIN, UMAX, U0 = 28, 29, 30, 31, 32, 33
PROF_KIND, PROF_N, PROF_OFF, PROF_PERIOD, PROF_SPEED = 34, 35, 36, 37, 38
GEAR = 39  # i_g, output-1 speed over block speed
HEADER = 40

CTRL_NONE, CTRL_PRESSURE, CTRL_CUTOFF, CTRL_TORQUE = 0, 1, 2, 3
PROFILE_CONSTANT, PROFILE_STEPS, PROFILE_LINEAR = 0, 1, 2

# ----------------------------------------------------------------------- z: the states
N_STATES = 5
Z_PI, Z_LOAD, Z_ELEC, Z_VEHICLE, Z_WHEELS = 0, 1, 2, 3, 4

# ----------------------------------------------------------------------- d: diagnostics
# (D_QSYS: the system's generalised force on the block, inertia and efficiency included;
# D_QREST: its part without them, q - R, the torque a held shaft feels)
D_SET, D_MEAS, D_U, D_URAW = 0, 1, 2, 3
D_TLAW, D_TGEN, D_PELEC, D_PLAW = 4, 5, 6, 7
D_VSPEED, D_FROAD, D_FTRAC, D_TVEH, D_PVEH, D_PLOSS, D_VACC = 8, 9, 10, 11, 12, 13, 14
D_QSYS, D_OUTSIDE, D_ALPHA, D_QREST = 15, 16, 17, 18
N_DIAG = 19

#: The functions a compiled module compiles with ``numba.njit``.
SYSTEM_KERNEL = (
    "interpolate",
    "law_torque",
    "road_load",
    "set_speed",
    "measured_speed",
    "actuator",
    "drive_factor",
    "finish",
    "_static_1dof",
    "shaft_1dof",
    "force_1dof",
    "table_1dof",
)


def interpolate(x, sp, off, n, extrapolate):
    """Piecewise-linear y(x) of the table at ``sp[off:off+n]`` (x) and ``sp[off+n:off+2n]`` (y).

    Returns (y, outside): outside is 1.0 when x lies beyond the table; with
    ``extrapolate`` the end segments continue, else the end value is held (and the caller
    refuses the run).
    """
    xs = sp[off : off + n]
    ys = sp[off + n : off + 2 * n]
    outside = 0.0
    if x < xs[0] or x > xs[n - 1]:
        outside = 1.0
        if extrapolate == 0.0:
            return (ys[0] if x < xs[0] else ys[n - 1]), outside
    k = np.searchsorted(xs, x) - 1
    if k < 0:
        k = 0
    if k > n - 2:
        k = n - 2
    w = (x - xs[k]) / (xs[k + 1] - xs[k])
    return ys[k] + w * (ys[k + 1] - ys[k]), outside


def law_torque(t, w, sp, d):
    """The laws' torque resisting their output at its speed ``w`` [rad/s] and time ``t`` [s].

    Writes D_TLAW, D_TGEN, D_PELEC, D_PLAW and D_OUTSIDE of ``d``.
    """
    torque = 0.0
    outside = 0.0
    if sp[POLY_ON] != 0.0:
        torque += sp[POLY_A] + sp[POLY_B] * w + sp[POLY_C] * w * w
    if sp[TAB_N] > 0.0:
        value, out = interpolate(w, sp, int(sp[TAB_OFF]), int(sp[TAB_N]), sp[TAB_EXTRAP])
        torque += value
        outside = max(outside, out)
    if sp[FILE_N] > 0.0:
        value, _ = interpolate(t, sp, int(sp[FILE_OFF]), int(sp[FILE_N]), 0.0)
        torque += value
    generator = sp[GEN_K] * w
    torque += generator
    d[D_TLAW] = torque
    d[D_TGEN] = generator
    d[D_PELEC] = sp[GEN_ETA] * generator * w
    d[D_PLAW] = torque * w
    d[D_OUTSIDE] = outside
    return torque


def road_load(w2, sp, d):
    """Road load at output-2 speed ``w2`` [rad/s]: R [N m] at output 2 (before the drive's losses).

    Writes D_VSPEED and D_FROAD. F_road = C_rr m g cos(theta) tanh(v / v_s)
    + m g sin(theta) + rho C_d A (v + v_w) |v + v_w| / 2, v = w2 r_w / i_f.
    """
    v = w2 * sp[V_RADIUS] / sp[V_RATIO]
    weight = sp[V_MASS] * sp[V_G]
    rolling = sp[V_CRR] * weight * sp[V_COS] * math.tanh(v / sp[V_SCALE])
    air = v + sp[V_WIND]
    drag = 0.5 * sp[V_RHO] * sp[V_CDA] * air * abs(air)
    force = rolling + weight * sp[V_SIN] + drag
    d[D_VSPEED] = v
    d[D_FROAD] = force
    return force * sp[V_RADIUS] / sp[V_RATIO]


def set_speed(t, sp):
    """The profile's set speed at time ``t`` [s] (m/s or rad/s, as the measure)."""
    kind = sp[PROF_KIND]
    if kind == PROFILE_CONSTANT:
        return sp[PROF_SPEED]
    n = int(sp[PROF_N])
    off = int(sp[PROF_OFF])
    if sp[PROF_PERIOD] > 0.0:
        t0 = sp[off]
        t = t0 + (t - t0) % sp[PROF_PERIOD]
    if kind == PROFILE_STEPS:
        k = np.searchsorted(sp[off : off + n], t, side="right") - 1
        if k < 0:
            k = 0
        return sp[off + n + k]
    value, _ = interpolate(t, sp, off, n, 0.0)
    return value


def measured_speed(w_block, w2, sp):
    """The controlled speed: the vehicle's [m/s] from output 2, or the block's [rad/s]."""
    if sp[MEAS] == 0.0:
        return w2 * sp[V_RADIUS] / sp[V_RATIO]
    return w_block


def actuator(t, w_block, w2, pi_state, sp, d):
    """The PI controller's output u (clipped) at time ``t``; 0 without a controller.

    Writes D_SET, D_MEAS, D_U, D_URAW.
    """
    if sp[CTRL] == CTRL_NONE:
        d[D_SET] = 0.0
        d[D_MEAS] = 0.0
        d[D_U] = 0.0
        d[D_URAW] = 0.0
        return 0.0
    target = set_speed(t, sp)
    speed = measured_speed(w_block, w2, sp)
    raw = sp[U0] + sp[KP] * (target - speed) + pi_state
    u = min(max(raw, sp[UMIN]), sp[UMAX])
    d[D_SET] = target
    d[D_MEAS] = speed
    d[D_U] = u
    d[D_URAW] = raw
    return u


def drive_factor(w_wheel_side, sp):
    """kappa from the sign of W: 1/eta while the engine drives the wheels, eta while they drive it."""
    if w_wheel_side > 0.0:
        return 1.0 / sp[V_ETA]
    if w_wheel_side < 0.0:
        return sp[V_ETA]
    return 1.0


def finish(w_out_law, w2, a2, kappa, w_wheel, t_shaft, dz, d, sp):
    """The system's state rates ``dz`` and the vehicle's diagnostics, once a_2 is known."""
    if sp[CTRL] != CTRL_NONE:
        dz[Z_PI] = sp[KI] * (d[D_SET] - d[D_MEAS]) + (d[D_U] - d[D_URAW]) / sp[TT]
    else:
        dz[Z_PI] = 0.0
    dz[Z_LOAD] = d[D_PLAW]
    dz[Z_ELEC] = d[D_PELEC]
    dz[Z_VEHICLE] = t_shaft * w2
    dz[Z_WHEELS] = w_wheel * w2
    if sp[VEH_ON] != 0.0:
        ratio = sp[V_RATIO] / sp[V_RADIUS]
        d[D_FTRAC] = w_wheel * ratio
        d[D_VACC] = a2 / ratio
        d[D_TVEH] = t_shaft
        d[D_PVEH] = t_shaft * w2
        d[D_PLOSS] = (kappa - 1.0) * w_wheel * w2
    else:
        d[D_VSPEED] = d[D_FROAD] = d[D_FTRAC] = d[D_VACC] = 0.0
        d[D_TVEH] = d[D_PVEH] = d[D_PLOSS] = 0.0


def _static_1dof(t, omega, u, sp, d):
    """The velocity-dependent part of the system's force on the block (laws, drive torque)."""
    q = 0.0
    out = sp[LAW_OUTPUT]
    if out != 0.0:
        ratio = sp[GEAR] if out == 1.0 else 1.0
        q -= ratio * law_torque(t, ratio * omega, sp, d)
    else:
        d[D_TLAW] = d[D_TGEN] = d[D_PELEC] = d[D_PLAW] = d[D_OUTSIDE] = 0.0
    if sp[CTRL] == CTRL_TORQUE:
        q += u
    return q


def shaft_1dof(t, omega, n_mech, j, u, sp, dz, d):
    """Free block acceleration [rad/s^2] of a rigid mechanism (w_1 = i_g w, w_2 = w) with the system.

    Parameters
    ----------
    t, omega : float
        Time [s] and block speed [rad/s].
    n_mech : float
        Net torque of everything else on the block [N m] (Q - J'/2 w^2 - V' - c w, air included).
    j : float
        Reduced inertia of the mechanism [kg m^2].
    u : float
        The actuator (:func:`actuator`).
    sp, dz, d : ndarray
        Packed system, out: state rates and diagnostics (D_QSYS: the system's generalised
        force on the block, whose power rides on W_ext).
    """
    q = _static_1dof(t, omega, u, sp, d)
    if sp[VEH_ON] == 0.0:
        alpha = (n_mech + q) / j
        finish(omega, omega, alpha, 1.0, 0.0, 0.0, dz, d, sp)
        d[D_QSYS] = q
        d[D_QREST] = q
        d[D_ALPHA] = alpha
        return alpha
    r = road_load(omega, sp, d)
    d[D_QREST] = q - r
    ratio = sp[V_RADIUS] / sp[V_RATIO]
    j_m = sp[V_MASS] * ratio * ratio
    j_dt = sp[V_JDT]
    a0 = (n_mech + q - r) / (j + j_dt + j_m)
    kappa = drive_factor(j_m * a0 + r, sp)
    alpha = (n_mech + q - kappa * r) / (j + j_dt + kappa * j_m)
    w_wheel = j_m * alpha + r
    t_shaft = j_dt * alpha + kappa * w_wheel
    finish(omega, omega, alpha, kappa, w_wheel, t_shaft, dz, d, sp)
    d[D_QSYS] = q - t_shaft
    d[D_ALPHA] = alpha
    return alpha


def force_1dof(t, omega, alpha, u, sp, dz, d):
    """The system's generalised force on the block [N m] at a given block acceleration.

    For a shaft held or driven at a prescribed speed (``alpha`` = 0 there): the same
    formulas as :func:`shaft_1dof`, the vehicle's branch from its W at ``alpha`` (kappa = 1
    at rest, where no power flows).
    """
    q = _static_1dof(t, omega, u, sp, d)
    t_shaft = 0.0
    w_wheel = 0.0
    kappa = 1.0
    d[D_QREST] = q
    if sp[VEH_ON] != 0.0:
        r = road_load(omega, sp, d)
        d[D_QREST] = q - r
        ratio = sp[V_RADIUS] / sp[V_RATIO]
        w_wheel = sp[V_MASS] * ratio * ratio * alpha + r
        # at rest no power flows through the final drive: no loss either way
        kappa = drive_factor(w_wheel, sp) if omega != 0.0 else 1.0
        t_shaft = sp[V_JDT] * alpha + kappa * w_wheel
    finish(omega, omega, alpha, kappa, w_wheel, t_shaft, dz, d, sp)
    d[D_QSYS] = q - t_shaft
    d[D_ALPHA] = alpha
    return q - t_shaft


def table_1dof(ts, omegas, n_mech, js, pis, free, sp):
    """The diagnostics of many samples of a rigid mechanism, one row each (N_DIAG columns).

    ``free`` 1.0: the block's acceleration from :func:`shaft_1dof`; 0.0: the shaft held
    or prescribed (acceleration 0, :func:`force_1dof`). Rows of ``pis`` are the PI states.
    """
    n = ts.size
    out = np.zeros((n, N_DIAG))
    dz = np.zeros(N_STATES)
    for k in range(n):
        row = out[k]
        u = actuator(ts[k], omegas[k], omegas[k], pis[k], sp, row)
        if free != 0.0:
            shaft_1dof(ts[k], omegas[k], n_mech[k], js[k], u, sp, dz, row)
        else:
            force_1dof(ts[k], omegas[k], 0.0, u, sp, dz, row)
    return out
