"""Natural frequencies, damping ratios and mode shapes about steady rotation; Campbell diagram.

Linearisation
-------------
The equations are written in the deflection coordinates p = [phi, d1, d2, dr]
(:func:`rotcyl.elastic.derive.derive_deflection`) and linearised about steady rotation at
the block speed Omega: phi' = Omega, every deflection and deflection rate zero, p'' = 0::

    M(phi) dp'' + D(phi, Omega) dp' + K(phi, Omega) dp = -R(phi, Omega)

D holds the viscous dampers and the Coriolis (gyroscopic) coupling of the piston unit
sliding in the turning block, K the springs, the centrifugal softening -m_p Omega^2 of the
rod coordinate and gravity; R is the residual of the reference motion, the periodic
excitation. The coefficients are periodic in phi = Omega t (the piston unit's position
changes the inertia the block sees, e in particular). rotcyl uses their **average over
one revolution** (64 angles; the coefficients are trigonometric polynomials of low degree,
so the trapezoidal average is exact): the classical mean-equivalent-inertia model of
torsional-vibration practice. It is exact for the shafts of a symmetric unit (e = 0,
rigid rod: M, D, K then do not depend on phi). What the averaging leaves out is reported:
``band_hz`` is the range of each mode's frequency when the coefficients are frozen at each
angle of the revolution, ``frozen_mean_hz`` its revolution average. A mode much faster than
the rotation advances its phase at the frozen frequency, so it shows ``frozen_mean_hz``;
the averaged matrices drop the second-order effect of the angle-dependent inertia coupling
(e.g. <sin^2 phi> of the rod's coupling to the block) and differ from it by O(modulation^2):
7e-5 relative for a 156 Hz rod at 200 rad/s (tested against the nonlinear simulation). The phi column of K, dR/dphi (a shift of the forcing's phase, not
a restoring force), averages to zero and is set to zero, so the rigid rotation stays a
zero-frequency motion; it is removed, and what remains is one mode per finite spring.

Frequencies: Floquet, with the averaged model as the approximation
--------------------------------------------------------------------
The reported ``frequency_hz``, ``damped_frequency_hz``, ``damping_ratio`` and ``stable``
come from the Floquet analysis of :mod:`rotcyl.studies.modes.floquet`: the linearisation about
the steady periodic motion at constant speed (the springs in their steady periodic
deflection, the block angle kept in the state), the monodromy matrix over one revolution,
its multipliers and the characteristic exponents on the branch continuous with the
averaged eigenvalues. The averaged values stay as ``averaged_frequency_hz``,
``averaged_damped_frequency_hz``, ``averaged_damping_ratio`` and ``averaged_stable``; the
mode shapes, the numbering and the Campbell diagram are those of the averaged model. The
averaging misses the parametric coupling of the deflections to the block angle: small
for a heavy block (5e-5 for the steel preset's rod), 5.7e-3 low for a 156 Hz rod at
200 rad/s with a block inertia of 0.1 kg m^2 and no other (the Floquet value is 1.1e-4
from the nonlinear simulation's ringing there).

Modes
-----
Eigenvalues lambda of the first-order form in (phi', d, d'). Natural frequency |lambda| /
2 pi [Hz], damping ratio -Re(lambda) / |lambda|, damped frequency |Im(lambda)| / 2 pi.
An overdamped mode appears as two real eigenvalues l1, l2 (paired in order); then
|lambda| = sqrt(l1 l2) and zeta = -(l1 + l2) / (2 sqrt(l1 l2)). A mode with a positive
real part is unstable (``stable = False``; centrifugal divergence of the rod above
Omega^2 = k1 / m_p). Mode shapes are given in the absolute coordinates (phi, theta1,
theta2 [rad], x [m]), scaled so that the entry with the largest mass-weighted amplitude
sqrt(M_ii) |q_i| is 1; each mode is named by the spring holding most of its strain energy.

The Campbell diagram is :mod:`rotcyl.studies.modes.campbell`; the modes.json document
:mod:`rotcyl.studies.modes.document`. Their names are re-exported here.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from rotcyl.config.parameters import EngineConfig
from rotcyl.elastic.numeric import ElasticModel, FloatArray
from rotcyl.errors import ConfigError
from rotcyl.progress import ProgressFn, part, report
from rotcyl.studies.modes.campbell import CampbellDiagram as CampbellDiagram  # re-exported
from rotcyl.studies.modes.campbell import CriticalSpeed as CriticalSpeed  # re-exported
from rotcyl.studies.modes.campbell import (
    _check_speeds,
    campbell,
    default_speeds,
)
from rotcyl.studies.modes.document import _csv as _csv  # re-exported
from rotcyl.studies.modes.document import modes_document as modes_document  # re-exported
from rotcyl.studies.modes.floquet import RTOL as FLOQUET_RTOL
from rotcyl.studies.modes.floquet import FloquetResult, floquet_exponents
from rotcyl.studies.modes.linearise import (
    _COORDINATE_LABEL,
    _DEFLECTION_SPRING,
    BASE_ORDERS,
    _angles,
    _eigen,
    _eigen_groups,
    _floquet_values,
    _harmonics,
    _mass_weights,
    _require_springs,
    _spring_stiffness,
    averaged_matrices,
    frozen_matrices,
)

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.studies.modes.study import ModesStudy


@dataclass(frozen=True)
class Mode:
    """One elastic mode at one speed.

    Attributes
    ----------
    number : int
        1, 2, ... in order of frequency.
    spring : str
        The spring holding most of the mode's strain energy.
    frequency_hz : float
        Undamped natural frequency |lambda| / 2 pi [Hz], lambda the Floquet exponent of the
        periodic linearisation (:mod:`rotcyl.studies.modes.floquet`); the averaged value when
        the analysis was run without Floquet (``floquet=False``).
    damped_frequency_hz : float
        |Im lambda| / 2 pi [Hz] (0 when overdamped).
    damping_ratio : float
        -Re lambda / |lambda| [-].
    stable : bool
        False when the mode grows: Floquet, Re lambda > rtol max(|lambda|, |Omega|).
    band_hz : tuple of float
        Smallest and largest frequency with the coefficients frozen over one revolution [Hz].
    frozen_mean_hz : float
        Revolution average of the frozen-angle frequency [Hz]: what a mode much faster than
        the rotation shows (its phase advances at the instantaneous frequency).
    shape : dict of str to float
        Mode shape in the absolute coordinates (``phi_block``, ``theta_out1``, ... [rad, m]).
    deflection_shape : dict of str to float
        The same mode in the spring deflections, same scale [rad, m].
    averaged_frequency_hz, averaged_damped_frequency_hz, averaged_damping_ratio : float
        The same from the revolution-averaged coefficients: the approximation [Hz, Hz, -].
    averaged_stable : bool
        Stability of the averaged model (Re lambda <= 0 to round-off).
    multiplier : complex
        Floquet multiplier exp(lambda T) of the mode (its Im >= 0 root; 1 when averaged
        only) [-].
    """

    number: int
    spring: str
    frequency_hz: float
    damped_frequency_hz: float
    damping_ratio: float
    stable: bool
    band_hz: tuple[float, float]
    frozen_mean_hz: float
    shape: dict[str, float]
    deflection_shape: dict[str, float]
    averaged_frequency_hz: float = math.nan
    averaged_damped_frequency_hz: float = math.nan
    averaged_damping_ratio: float = math.nan
    averaged_stable: bool = True
    multiplier: complex = 1.0 + 0.0j


@dataclass(frozen=True)
class ModalAnalysis:
    """Modes of the engine linearised about steady rotation at one speed.

    Attributes
    ----------
    speed : float
        Block speed Omega [rad/s].
    modes : tuple of Mode
        One per finite spring, by frequency.
    coordinates : tuple of str
        Names of the shape entries.
    mass, damping, stiffness : ndarray
        The revolution-averaged matrices in deflection coordinates [SI].
    excitation_orders : tuple of int
        Engine orders of the excitation (always 1 and 2).
    harmonics : dict of int to float
        Relative amplitude of each harmonic found in the excitation R(phi).
    floquet : FloquetResult or None
        The periodic (Floquet) analysis behind the modes' frequencies; None when run
        without it (``floquet=False``: the frequencies are then the averaged ones).
    """

    speed: float
    modes: tuple[Mode, ...]
    coordinates: tuple[str, ...]
    mass: FloatArray
    damping: FloatArray
    stiffness: FloatArray
    excitation_orders: tuple[int, ...]
    harmonics: dict[int, float] = field(default_factory=dict)
    floquet: FloquetResult | None = None


def _modes_of(
    model: ElasticModel,
    matrices: dict[str, FloatArray],
    weights: FloatArray,
    bands: Sequence[tuple[float, float, float]] | None,
    floquet: FloquetResult | None = None,
) -> tuple[Mode, ...]:
    defl_names = model.deflection_names[1:]
    springs = [_DEFLECTION_SPRING[d] for d in defl_names]
    stiff = _spring_stiffness(model)
    labels = [_COORDINATE_LABEL[c] for c in model.names]
    out = []
    found = _eigen_groups(matrices["mass"], matrices["damping"], matrices["stiffness"])
    groups = [item[5] for item in found]
    for number, (wn, wd, zeta, stable, p_shape, group, lam) in enumerate(found, start=1):
        q_shape = matrices["transform"] @ p_shape
        ref = int(np.argmax(weights * np.abs(q_shape)))
        norm = q_shape[ref] if abs(q_shape[ref]) > 0 else 1.0
        q_real = np.real(q_shape / norm)
        d_real = np.real(p_shape[1:] / norm)
        energy = {
            s: 0.5 * stiff[s] * abs(p_shape[1 + j] / norm) ** 2 for j, s in enumerate(springs)
        }
        band = bands[number - 1] if bands is not None and number - 1 < len(bands) else (wn,) * 3
        if floquet is not None:
            f_wn, f_wd, f_zeta, f_stable, mult = _floquet_values(floquet, lam, groups, group)
        else:
            f_wn, f_wd, f_zeta, f_stable, mult = wn, wd, zeta, bool(stable), 1.0 + 0j
        out.append(
            Mode(
                number=number,
                spring=max(energy, key=energy.__getitem__),
                frequency_hz=f_wn / (2 * math.pi),
                damped_frequency_hz=f_wd / (2 * math.pi),
                damping_ratio=f_zeta,
                stable=bool(f_stable),
                band_hz=(band[0] / (2 * math.pi), band[1] / (2 * math.pi)),
                frozen_mean_hz=band[2] / (2 * math.pi),
                shape={lab: float(v) for lab, v in zip(labels, q_real, strict=True)},
                deflection_shape={s: float(v) for s, v in zip(springs, d_real, strict=True)},
                averaged_frequency_hz=wn / (2 * math.pi),
                averaged_damped_frequency_hz=wd / (2 * math.pi),
                averaged_damping_ratio=zeta,
                averaged_stable=bool(stable),
                multiplier=mult,
            )
        )
    return tuple(out)


def modal_analysis(
    config: EngineConfig,
    speed: float | None = None,
    model: ElasticModel | None = None,
    bands: bool = True,
    floquet: bool = True,
    rtol: float = FLOQUET_RTOL,
) -> ModalAnalysis:
    """Natural frequencies, damping ratios and mode shapes about steady rotation.

    Parameters
    ----------
    config : EngineConfig
        Resolved configuration with at least one finite ``[stiffness]`` value.
    speed : float, optional
        Block speed Omega [rad/s]; default ``initial.omega_block``.
    model : ElasticModel, optional
        A numeric model already bound to ``config``.
    bands : bool
        Also compute the frozen-angle frequency bands (64 more eigenproblems).
    floquet : bool
        Compute the frequencies from the monodromy matrix of the periodic linearisation
        (:mod:`rotcyl.studies.modes.floquet`); False: the averaged values only.
    rtol : float
        Tolerance of the Floquet exponents, relative to max(|lambda|, |speed|) [-].

    Raises
    ------
    ConfigError
        When every spring is rigid.
    RuntimeError
        When the monodromy matrix does not converge or its multipliers cannot be followed.
    """
    if config.friction.any:
        raise ConfigError(
            "[friction] is invalid with the modal analysis: allowed is a configuration without "
            "[friction] (the linearisation of the elastic model has no friction)"
        )
    model = model if model is not None else ElasticModel(config)
    _require_springs(model)
    speed = float(config.initial.omega_block if speed is None else speed)
    avg = averaged_matrices(model, speed)
    weights = _mass_weights(model)
    band_list = None
    if bands:
        per_angle = []
        for phi in _angles():
            fm = frozen_matrices(model, float(phi), speed)
            per_angle.append([w for w, *_ in _eigen(fm["mass"], fm["damping"], fm["stiffness"])])
        width = len(model.variant)
        per_angle_arr = np.array(
            [(row + [math.nan] * width)[:width] for row in per_angle], dtype=float
        )
        band_list = [
            (
                float(np.nanmin(per_angle_arr[:, j])),
                float(np.nanmax(per_angle_arr[:, j])),
                float(np.nanmean(per_angle_arr[:, j])),
            )
            for j in range(per_angle_arr.shape[1])
        ]
    harmonics = _harmonics(avg["residual"])
    orders = tuple(sorted(set(BASE_ORDERS) | set(harmonics)))
    periodic = (
        floquet_exponents(model, speed, rtol=rtol, phi0=float(config.initial.phi_block))
        if floquet
        else None
    )
    return ModalAnalysis(
        speed=speed,
        modes=_modes_of(model, avg, weights, band_list, periodic),
        coordinates=tuple(_COORDINATE_LABEL[c] for c in model.names),
        mass=avg["mass"],
        damping=avg["damping"],
        stiffness=avg["stiffness"],
        excitation_orders=orders,
        harmonics=harmonics,
        floquet=periodic,
    )


#: Share of :func:`modes`'s progress given to the modal analysis (the Campbell speeds
#: have the rest) [-].
ANALYSIS_SHARE = 0.3


def modes(
    config: EngineConfig,
    speeds: Sequence[float] | None = None,
    progress: ProgressFn | None = None,
) -> ModesStudy:
    """Modes at ``initial.omega_block`` and the Campbell diagram over ``speeds`` (no files).

    Parameters
    ----------
    config : EngineConfig
        Resolved configuration with at least one finite ``[stiffness]`` value.
    speeds : sequence of float, optional
        Block speeds of the Campbell diagram [rad/s], 2 to 2000, finite and increasing;
        default :func:`default_speeds` (0 to past the first 1x critical speed, 61 points).
    progress : callable, optional
        Handed the fraction done [-] (:mod:`rotcyl.progress`): the modal analysis to
        :data:`ANALYSIS_SHARE`, then the Campbell speeds one by one.

    Returns
    -------
    ModesStudy
        The modal analysis and the Campbell diagram (:mod:`rotcyl.studies.modes.study`).

    Raises
    ------
    ConfigError
        When every spring is rigid, ``config`` has ``[pneumatics]``, or ``speeds`` is not
        such a sequence.
    RuntimeError
        When the Floquet analysis fails (see :func:`modal_analysis`).
    """
    from rotcyl.studies.modes.study import ModesStudy

    if config.pneumatics is not None:
        raise ConfigError(
            "config has [pneumatics], which modes cannot analyse: allowed is a configuration "
            "without [pneumatics] (the linearisation has no compressed-air drive)"
        )
    grid = None if speeds is None else _check_speeds(speeds)
    model = ElasticModel(config)
    analysis = modal_analysis(config, model=model)
    report(progress, ANALYSIS_SHARE)
    if grid is None:
        grid = default_speeds(analysis, analysis.speed)
    diagram = campbell(
        config,
        grid,
        analysis.excitation_orders,
        model=model,
        progress=part(progress, ANALYSIS_SHARE, 1.0),
    )
    return ModesStudy(config=config, analysis=analysis, diagram=diagram)
