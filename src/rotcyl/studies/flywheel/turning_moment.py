"""The turning-moment diagram of one revolution at constant speed, and its fluctuation energy.

At a constant block speed ω, the cyclic steady state gives the net torque on the block::

    T_net(φ) = Q_pneu + Q_mech - V' - ½ J' ω² - c ω        (= -T_hold of the prescribed run)

and the fluctuation energy E(φ) = ∫_{φ0}^{φ} (T_net - mean T_net) dφ with its swing
ΔE = max E - min E. T_net is sampled uniformly over one revolution: a periodic function,
so E comes from its Fourier series (each harmonic integrated exactly) and its extremes from
the trigonometric interpolant on a 16 times finer grid. A second estimate uses the
solver's own work counters for the pneumatic part (``quadrature_check``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.coupled.cycle import SteadyCycle, steady_cycle
from rotcyl.coupled.engine import PneumaticEngine

#: Uniform samples of the turning-moment diagram over one revolution.
SAMPLES = 720
#: Refinement of the trigonometric interpolant that locates the extremes of E.
REFINE = 16


def periodic_integral(values: ArrayLike, refine: int = 1) -> FloatArray:
    """Integral of a periodic function's deviation from its mean, from its Fourier series.

    Parameters
    ----------
    values : array_like
        f at n uniform angles φ_j = φ0 + 2π j / n over one period (endpoint excluded).
    refine : int
        Evaluate the integral at ``refine`` times as many uniform angles.

    Returns
    -------
    ndarray
        F(φ) = ∫_{φ0}^{φ} (f - mean f) dφ at the n·refine angles (F(φ0) = 0), [unit of
        f · rad]. Each harmonic is integrated exactly; the Nyquist term is dropped.
    """
    f = np.asarray(values, dtype=float)
    n = f.size
    coef = np.fft.rfft(f - f.mean())
    k = np.arange(coef.size)
    out = np.zeros(n * refine // 2 + 1, dtype=complex)
    out[1 : coef.size] = coef[1:] / (1j * k[1:])
    if n % 2 == 0:
        out[coef.size - 1] = 0.0
    integral = np.fft.irfft(out, n=n * refine) * refine
    return integral - integral[0]


@dataclass(frozen=True)
class TurningMoment:
    """The turning-moment diagram of one revolution at a constant speed.

    Attributes
    ----------
    speed : float
        Block speed ω [rad/s].
    phi : ndarray
        Uniform block angles of the revolution, endpoint excluded [rad].
    net_torque : ndarray
        T_net at ``phi`` [N m].
    pneumatic_torque : ndarray
        Q_pneu at ``phi`` [N m].
    energy : ndarray
        Fluctuation energy E at ``phi``, E(phi[0]) = 0 [J].
    mean_torque : float
        Mean of T_net [N m] (minus the mean holding torque).
    energy_swing : float
        ΔE = max E - min E [J].
    phi_energy_max, phi_energy_min : float
        Where E is largest and smallest [rad], in [0, 2π).
    mean_inertia : float
        Mean reduced inertia J of the mechanism over the revolution [kg m^2].
    hold_check : float
        max |T_net + T_hold| / max |T_net| [-]: T_net against the prescribed run's torque.
    quadrature_check : float
        max |E - E_counters| / ΔE [-], E_counters from the solver's work counters.
    steady : SteadyCycle
        The cyclic steady state it comes from.
    """

    speed: float
    phi: FloatArray
    net_torque: FloatArray
    pneumatic_torque: FloatArray
    energy: FloatArray
    mean_torque: float
    energy_swing: float
    phi_energy_max: float
    phi_energy_min: float
    mean_inertia: float
    hold_check: float
    quadrature_check: float
    steady: SteadyCycle


def turning_moment(
    config: EngineConfig,
    speed: float,
    *,
    engine: PneumaticEngine | None = None,
    steady: SteadyCycle | None = None,
    **cycle_options: Any,
) -> TurningMoment:
    """Turning-moment diagram and fluctuation energy at the constant speed ``speed``.

    Parameters
    ----------
    config : EngineConfig
        Mechanism, loads and the drive, ``[pneumatics]`` (a ``[tank]`` is not used).
    speed : float
        Block speed, > 0 [rad/s] (the steady cycle's own when ``steady`` is given).
    engine : PneumaticEngine, optional
        A prepared engine for ``config`` without its tank
        (:meth:`~rotcyl.config.parameters.EngineConfig.constant_supply`).
    steady : SteadyCycle, optional
        The cyclic steady state at ``speed``, sampled uniformly (computed if omitted).
    **cycle_options
        Passed to :func:`rotcyl.coupled.cycle.steady_cycle`.

    Returns
    -------
    TurningMoment
    """
    config.require_pneumatics("turning_moment()")
    eng = engine if engine is not None else PneumaticEngine(config.constant_supply())
    if steady is None:
        options = {"samples_per_cycle": SAMPLES, **cycle_options}
        steady = steady_cycle(config, speed, engine=eng, **options)
    res = steady.result
    omega = steady.metrics.omega_mean
    phi_run = res["phi_block"][:-1]  # the last sample closes the revolution
    terms = eng.rigid.terms(phi_run)
    pneu = res["torque_pneumatic"][:-1]
    net = pneu + terms.Q - terms.dV - 0.5 * terms.dJ * omega**2 - terms.c * omega
    scale = max(float(np.max(np.abs(net))), 1e-300)
    hold_check = float(np.max(np.abs(net + res["torque_hold"][:-1]))) / scale

    energy = periodic_integral(net)
    fine = periodic_integral(net, REFINE)
    swing = float(np.ptp(fine))
    phi0 = float(phi_run[0])
    step = 2.0 * math.pi / fine.size
    phi_max = (phi0 + step * int(np.argmax(fine))) % (2.0 * math.pi)
    phi_min = (phi0 + step * int(np.argmin(fine))) % (2.0 * math.pi)

    # the same E with the pneumatic work from the solver's counters, not the samples
    work = res["work_indicated1"] + res["work_indicated2"]
    x = phi_run - phi0
    counters = (
        work[:-1]
        - work[0]
        - x * (work[-1] - work[0]) / (2.0 * math.pi)
        + periodic_integral(terms.Q - terms.c * omega)
        - (terms.V - terms.V[0])
        - 0.5 * omega**2 * (terms.J - terms.J[0])
    )
    mean = float(np.mean(net))
    quad = float(np.max(np.abs(energy - counters)) / swing) if swing > 0.0 else 0.0
    return TurningMoment(
        speed=omega,
        phi=np.mod(phi_run, 2.0 * math.pi),
        net_torque=net,
        pneumatic_torque=pneu,
        energy=energy,
        mean_torque=mean,
        energy_swing=swing,
        phi_energy_max=phi_max,
        phi_energy_min=phi_min,
        mean_inertia=float(np.mean(terms.J)),
        hold_check=hold_check,
        quadrature_check=quad,
        steady=steady,
    )
