"""The operating point: the steady running speed of the engine under its load.

At a prescribed constant speed ω the cyclic steady state gives the indicated work of a
revolution W_ind(ω). Over that revolution the inertia and gravity terms of the equation
of motion integrate to zero (½J'ω² and V' are derivatives of periodic functions), so
the mean torque that holds the speed is::

    T_hold(ω) = [∮ (c ω - Q_mech) dφ - W_ind(ω)] / 2π

The engine runs freely at ω* where T_hold(ω*) = 0: the indicated work of a revolution
pays exactly the damping and the loads. The mechanical integral is a smooth periodic
function of φ, so the trapezoid rule on a uniform grid converges spectrally; W_ind
comes from the integrated counters. ω* is the root of T_hold, bracketed by expanding
from a first guess and refined by Brent's method.

This is the constant-speed operating point. A free-running engine fluctuates about it
by its speed-fluctuation coefficient C_s, and its mean speed differs from ω* at first
order in C_s: the drive torque depends on the speed, and the ripple is correlated with
the angle. On shop-air with a light flywheel the shift is 0.036 C_s (C_s = 0.077 gives
+0.28 %, tested to shrink in proportion to C_s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import brentq

from rotcyl.config.sections import EngineConfig
from rotcyl.coupled.cycle import SteadyCycle, steady_cycle
from rotcyl.coupled.engine import PneumaticEngine
from rotcyl.errors import SolverError, StallError
from rotcyl.loads.system import steady_torque

#: Uniform angles of the mechanical revolution integral (spectrally accurate).
QUADRATURE_POINTS = 720


@dataclass(frozen=True)
class OperatingPoint:
    """The steady running speed and the cycle there.

    Attributes
    ----------
    speed : float
        Steady running block speed ω* [rad/s].
    cycle : SteadyCycle
        The cyclic steady state at ω*.
    hold_torque : float
        Mean holding torque left at ω* [N m] (≈ 0: the root's residual).
    load_work : float
        Work of the damping and loads per revolution at ω* [J].
    evaluations : int
        Steady cycles computed to find ω*.
    """

    speed: float
    cycle: SteadyCycle
    hold_torque: float
    load_work: float
    evaluations: int


def mechanical_work(engine: PneumaticEngine, omega: float) -> float:
    """∮ (c ω - Q_mech + T_sys) dφ over one revolution at the constant speed ω [J].

    T_sys: the speed laws' and the vehicle's steady torque on the block
    (:func:`rotcyl.loads.system.steady_torque`, 0 without them).
    """
    phi = np.linspace(0.0, 2.0 * math.pi, QUADRATURE_POINTS, endpoint=False)
    terms = engine.rigid.terms(phi)
    system = 2.0 * math.pi * steady_torque(engine.system, omega)
    return float(np.mean(terms.c * omega - terms.Q) * 2.0 * math.pi) + system


def mean_hold_torque(engine: PneumaticEngine, steady: SteadyCycle) -> float:
    """Mean torque holding the steady revolution at its speed [N m] (< 0: the engine drives)."""
    omega = steady.metrics.omega_mean
    return (mechanical_work(engine, omega) - steady.metrics.indicated_work) / (2.0 * math.pi)


def running_speed(
    config: EngineConfig,
    *,
    guess: float = 30.0,
    tol: float = 1e-4,
    speed_rtol: float = 1e-4,
    max_speed: float = 5000.0,
    engine: PneumaticEngine | None = None,
    **cycle_options: Any,
) -> OperatingPoint:
    """Steady running speed of the engine under the loads of ``config``.

    Parameters
    ----------
    config : EngineConfig
        Mechanism, loads, damping and the drive, ``[pneumatics]`` (a ``[tank]`` is not
        used). Another drive: :meth:`~rotcyl.config.parameters.EngineConfig.with_drive`.
    guess : float
        First speed tried [rad/s].
    tol : float
        Cyclic steady-state tolerance of each steady cycle [-].
    speed_rtol : float
        Relative tolerance of ω* [-].
    max_speed : float
        Largest speed searched [rad/s].
    engine : PneumaticEngine, optional
        A prepared engine for ``config`` without its tank
        (:meth:`~rotcyl.config.parameters.EngineConfig.constant_supply`).
    **cycle_options
        Passed to :func:`rotcyl.coupled.cycle.steady_cycle`.

    Returns
    -------
    OperatingPoint

    Raises
    ------
    StallError
        When the drive cannot carry the load even at low speed (the engine stalls).
    SolverError
        When no speed up to ``max_speed`` balances it, or a steady cycle fails.
    """
    config.require_pneumatics("running_speed()")
    eng = engine if engine is not None else PneumaticEngine(config.constant_supply())
    cache: dict[float, tuple[float, SteadyCycle]] = {}

    def hold(omega: float) -> float:
        if omega not in cache:
            cyc = steady_cycle(config, omega, tol=tol, engine=eng, **cycle_options)
            cache[omega] = (mean_hold_torque(eng, cyc), cyc)
        return cache[omega][0]

    lo = hi = guess
    if hold(guess) < 0.0:  # the engine drives at the guess: look faster for the balance
        while hold(hi) < 0.0:
            lo, hi = hi, hi * 2.0
            if hi > max_speed:
                raise SolverError(
                    f"no running speed up to {max_speed:g} rad/s: the drive still exceeds the "
                    "load there (add a load or damping)"
                )
    else:  # the load wins at the guess: look slower
        floor = 0.02 * guess  # the indicated work is near its quasi-static limit by then
        while hold(lo) >= 0.0:
            hi, lo = lo, lo / 4.0
            if lo < floor:
                work = cache[hi][1].metrics.indicated_work
                raise StallError(
                    f"the engine stalls under this load: even at {hi:g} rad/s the indicated "
                    f"work of a revolution ({work:.4g} J) does not pay the damping and loads "
                    f"({mechanical_work(eng, hi):.4g} J)"
                )
    speed = float(brentq(hold, lo, hi, xtol=speed_rtol * lo, rtol=speed_rtol))
    residual = hold(speed)
    return OperatingPoint(
        speed=speed,
        cycle=cache[speed][1],
        hold_torque=residual,
        load_work=mechanical_work(eng, speed),
        evaluations=len(cache),
    )
