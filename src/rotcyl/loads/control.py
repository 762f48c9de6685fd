"""Speed control (``[control]``): a PI controller on an actuator of the drive, packed for the kernels.

The controller (docs/system.md, "Control") makes a measured speed (the vehicle's or the
block's) follow a profile (constant, steps or a CSV file) by acting on the regulator's
set pressure, the cut-off angle (``pneumatics.admission_end``) or a drive torque on the
block::

    e = v_set(t) - v,   u_raw = u0 + K_p e + I,   u = clip(u_raw, u_min, u_max)
    I' = K_i e + (u - u_raw) / T_t

The integral I is a state of the ODE like the engine's own, so the solver's error
control and its events see it; the back-calculation term winds I back while u sits on a
limit (Astrom and Hagglund, Advanced PID Control, 2006, sec. 3.5; T_t defaults to the
integral time K_p / K_i).

:func:`pi_gains` gives the gains that place the poles of a first-order plant
J w' = u - b w - T_L under PI control (the closed-form case the tests use).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray
from rotcyl.config.control import Control
from rotcyl.config.system import nominal_actuator
from rotcyl.loads import system_kernel as sk
from rotcyl.loads.laws import offset
from rotcyl.series_file import read_series

_ACTUATOR = {
    "supply_pressure": sk.CTRL_PRESSURE,
    "cutoff": sk.CTRL_CUTOFF,
    "drive_torque": sk.CTRL_TORQUE,
}


def pack_control(config: object, sp: FloatArray, data: list[FloatArray]) -> None:
    """Write ``config.control`` into the header ``sp`` and its profile onto ``data``."""
    ctl: Control | None = getattr(config, "control", None)
    if ctl is None:
        return
    sp[sk.CTRL] = float(_ACTUATOR[ctl.actuator])
    sp[sk.MEAS] = 0.0 if ctl.measure == "vehicle_speed" else 1.0
    sp[sk.KP], sp[sk.KI], sp[sk.TT] = ctl.proportional_gain, ctl.integral_gain, ctl.tracking
    sp[sk.UMIN], sp[sk.UMAX] = ctl.actuator_min, ctl.actuator_max
    sp[sk.U0] = bias(config)
    if ctl.speed is not None:
        sp[sk.PROF_KIND], sp[sk.PROF_SPEED] = sk.PROFILE_CONSTANT, ctl.speed
        return
    if ctl.steps is not None:
        table = np.array(ctl.steps, dtype=float)
        sp[sk.PROF_KIND] = sk.PROFILE_STEPS
        t, v = table[:, 0], table[:, 1]
    else:
        assert ctl.profile_file is not None
        series = read_series(ctl.profile_file, "speed", "control.profile_file")
        sp[sk.PROF_KIND] = sk.PROFILE_LINEAR
        t, v = series.t, series.value
        if ctl.profile_repeat:
            sp[sk.PROF_PERIOD] = float(t[-1] - t[0])
    sp[sk.PROF_N], sp[sk.PROF_OFF] = t.size, offset(data)
    data.append(np.concatenate([t, v]))


def bias(config: object) -> float:
    """u0 of ``config.control`` [actuator unit]: its ``actuator_bias``, or the nominal value."""
    ctl: Control = config.control  # type: ignore[attr-defined]
    u0 = ctl.actuator_bias if ctl.actuator_bias is not None else nominal_actuator(config)  # type: ignore[arg-type]
    return min(max(u0, ctl.actuator_min), ctl.actuator_max)


def pi_gains(
    inertia: float, damping: float, natural_frequency: float, damping_ratio: float = 1.0
) -> tuple[float, float]:
    """K_p and K_i that give J w' = u - b w - T_L under PI control the poles wanted.

    The closed loop of the error is J e'' + (b + K_p) e' + K_i e = 0 (a constant load and
    set speed), so K_i = J w_n^2 and K_p = 2 zeta w_n J - b.

    Parameters
    ----------
    inertia : float
        J [kg m^2] (a torque actuator on a block speed).
    damping : float
        b [N m s/rad].
    natural_frequency : float
        w_n [rad/s].
    damping_ratio : float
        zeta [-].

    Returns
    -------
    (float, float)
        K_p [N m s/rad], K_i [N m/rad].

    Raises
    ------
    ValueError
        When the poles need K_p < 0 (the plant's own damping is already larger).

    Examples
    --------
    >>> pi_gains(2.0, 0.0, 5.0)
    (20.0, 50.0)
    """
    kp = 2.0 * damping_ratio * natural_frequency * inertia - damping
    ki = inertia * natural_frequency**2
    if kp < 0.0 or not math.isfinite(kp + ki):
        raise ValueError(
            f"natural_frequency = {natural_frequency!r} with damping_ratio = {damping_ratio!r} "
            f"needs K_p = {kp:.4g} < 0: allowed are poles faster than the plant's own"
        )
    return kp, ki


def pi_step_error(t: ArrayLike, inertia: float, damping: float, kp: float, ki: float) -> FloatArray:
    """e(t) / e(0) after a step of the set speed, closed form (the loop of :func:`pi_gains`).

    The plant J w' = u - b w - T_L from steady state, the PI unsaturated: J e'' + (b + K_p) e'
    + K_i e = 0 with e(0) = 1 and e'(0) = -K_p / J (the proportional part jumps with the step).

    Parameters
    ----------
    t : array_like
        Time since the step [s].
    inertia, damping, kp, ki : float
        J [kg m^2], b [N m s/rad], K_p [N m s/rad], K_i [N m/rad].
    """
    t = np.asarray(t, dtype=float)
    a, b, c = inertia, damping + kp, ki
    disc = b * b - 4.0 * a * c
    de0 = -kp / inertia
    if abs(disc) <= 1e-12 * b * b:  # critical damping: a double root
        r = -b / (2.0 * a)
        return (1.0 + (de0 - r) * t) * np.exp(r * t)
    if disc > 0.0:
        r1 = (-b + math.sqrt(disc)) / (2.0 * a)
        r2 = (-b - math.sqrt(disc)) / (2.0 * a)
        c2 = (de0 - r1) / (r2 - r1)
        return (1.0 - c2) * np.exp(r1 * t) + c2 * np.exp(r2 * t)
    sigma, wd = -b / (2.0 * a), math.sqrt(-disc) / (2.0 * a)
    return np.exp(sigma * t) * (np.cos(wd * t) + (de0 - sigma) / wd * np.sin(wd * t))


def pi_settling_time(
    inertia: float, damping: float, kp: float, ki: float, band: float = 0.02
) -> float:
    """Time after a step until the error stays within ``band`` of the step [s] (closed form).

    Examples
    --------
    >>> kp, ki = pi_gains(2.0, 0.0, 5.0)
    >>> round(pi_settling_time(2.0, 0.0, kp, ki), 3)
    1.078
    """
    b = damping + kp
    decay = b / (2.0 * inertia)  # the slowest envelope's rate (complex or double roots)
    disc = b * b - 4.0 * inertia * ki
    if disc > 0.0:
        decay = (b - math.sqrt(disc)) / (2.0 * inertia)
    horizon = 40.0 / decay
    t = np.linspace(0.0, horizon, 400_001)
    outside = np.flatnonzero(np.abs(pi_step_error(t, inertia, damping, kp, ki)) > band)
    return float(t[min(outside[-1] + 1, t.size - 1)]) if outside.size else 0.0
