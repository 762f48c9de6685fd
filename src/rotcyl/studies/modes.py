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
come from the Floquet analysis of :mod:`rotcyl.studies.floquet`: the linearisation about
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

Campbell diagram
----------------
Natural frequencies against block speed, with the engine-order lines f = k |Omega| / 2 pi.
The orders drawn are 1 and 2 (2 = crank order and the two power strokes per revolution)
and every other harmonic of the excitation R(phi) found by FFT over a revolution. A
critical speed is a crossing of an order line with a frequency curve, found by root
finding on f_i(Omega) - k Omega / 2 pi between grid points.
"""

from __future__ import annotations

import cmath
import csv
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.optimize import brentq, linear_sum_assignment

from rotcyl.elastic.numeric import ElasticModel, FloatArray
from rotcyl.parameters import ConfigError, EngineConfig
from rotcyl.studies.floquet import RTOL as FLOQUET_RTOL
from rotcyl.studies.floquet import (
    FloquetResult,
    first_order_matrix,
    floquet_exponents,
)

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.studies.modes_study import ModesStudy

#: Angles over one revolution for the averages and the frozen-angle bands.
N_ANGLES = 64
#: Highest engine order searched in the excitation.
MAX_ORDER = 12
#: Orders always drawn: the block speed and the crank / power-stroke order.
BASE_ORDERS = (1, 2)
#: Absolute coordinate of each deflection coordinate, and the spring behind it.
_DEFLECTION_SPRING = {"d1": "output1_shaft", "d2": "output2_shaft", "dr": "rod"}
_COORDINATE_LABEL = {
    "phi": "phi_block",
    "theta1": "theta_out1",
    "theta2": "theta_out2",
    "x": "piston_x",
}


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
        periodic linearisation (:mod:`rotcyl.studies.floquet`); the averaged value when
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


@dataclass(frozen=True)
class CriticalSpeed:
    """A crossing of an engine-order line with a natural-frequency curve.

    ``mode`` is the curve (column of :attr:`CampbellDiagram.frequencies_hz`, 1-based),
    ``spring`` the spring whose mode it follows.
    """

    mode: int
    spring: str
    order: int
    speed: float  # [rad/s]
    frequency_hz: float

    @property
    def rpm(self) -> float:
        """Block speed [1/min]."""
        return self.speed * 60.0 / (2 * math.pi)


@dataclass(frozen=True)
class CampbellDiagram:
    """Natural frequencies over a speed range, and the critical speeds.

    Attributes
    ----------
    speeds : ndarray
        Block speeds [rad/s], shape (n,).
    frequencies_hz : ndarray
        Natural frequency of each spring's mode at each speed [Hz], shape (n, modes);
        NaN where a mode diverges.
    springs : tuple of str
        The spring whose mode each column follows.
    orders : tuple of int
        Engine orders drawn.
    critical : tuple of CriticalSpeed
        Order-line crossings, by speed.
    """

    speeds: FloatArray
    frequencies_hz: FloatArray
    springs: tuple[str, ...]
    orders: tuple[int, ...]
    critical: tuple[CriticalSpeed, ...]


# --------------------------------------------------------------------------- linearisation


def _angles(n: int = N_ANGLES) -> FloatArray:
    return 2 * np.pi * np.arange(n) / n


def frozen_matrices(model: ElasticModel, phi: float, speed: float) -> dict[str, FloatArray]:
    """M, D, K of the linearisation at one block angle, K's phi column set to zero."""
    lin = model.linear(phi, speed)
    lin["stiffness"] = lin["stiffness"].copy()
    lin["stiffness"][:, 0] = 0.0
    return lin


def averaged_matrices(
    model: ElasticModel, speed: float, n_angles: int = N_ANGLES
) -> dict[str, FloatArray]:
    """Revolution averages of M, D, K, H and the sampled excitation R (see module docstring).

    Returns
    -------
    dict
        ``mass``, ``damping``, ``stiffness``, ``transform`` (averaged), ``residual`` (each
        angle, shape (n_angles, n)) and ``phase_column`` (the largest |dR/dphi| average,
        relative, before it is set to zero: a check of the averaging, ~1e-16).
    """
    samples = [model.linear(phi, speed) for phi in _angles(n_angles)]
    avg = {
        k: np.mean([s[k] for s in samples], axis=0)
        for k in ("mass", "damping", "stiffness", "transform")
    }
    col = np.abs(avg["stiffness"][:, 0])
    scale = max(float(np.max(np.abs([s["stiffness"][:, 0] for s in samples]))), 1e-300)
    avg["phase_column"] = np.asarray(float(np.max(col)) / scale)
    avg["stiffness"] = avg["stiffness"].copy()
    avg["stiffness"][:, 0] = 0.0
    avg["residual"] = np.array([s["residual"] for s in samples])
    return avg


def _roots(
    mass: FloatArray, damping: FloatArray, stiffness: FloatArray
) -> tuple[np.ndarray, np.ndarray, list[tuple[int, ...]]]:
    """Eigenvalues, eigenvectors and elastic-mode groups of M p'' + D p' + K p = 0.

    K[:, 0] = 0 (phi cyclic). Each group is ``(i,)`` for an oscillating mode (the root with
    Im > 0) or ``(i1, i2)`` for two real roots paired in order; the rigid-rate root is left
    out. Groups come in no particular order.
    """
    m = mass.shape[0] - 1
    lam, vec = np.linalg.eig(first_order_matrix(mass, damping, stiffness))
    # the rigid-rate eigenvalue: real, with its motion mostly the block's speed
    scale = float(np.max(np.abs(lam))) or 1.0
    real = [i for i in range(lam.size) if abs(lam[i].imag) <= 1e-9 * scale]

    def block_share(i: int) -> float:
        v = vec[:, i]
        kin = np.concatenate(([v[0]], v[m + 1 :]))  # phi', d'
        total = float(np.real(np.conj(kin) @ mass @ kin))
        return float(mass[0, 0] * abs(v[0]) ** 2) / max(total, 1e-300)

    rigid = max(real, key=block_share) if real else None
    groups: list[tuple[int, ...]] = [(i,) for i in range(lam.size) if lam[i].imag > 1e-9 * scale]
    leftover = sorted((lam[i].real, i) for i in real if i != rigid)
    groups += [(i1, i2) for (_, i1), (_, i2) in zip(leftover[0::2], leftover[1::2], strict=False)]
    return lam, vec, groups


def _root_values(roots: Sequence[complex], scale: float) -> tuple[float, float, float, bool]:
    """(natural angular frequency, damped angular frequency, damping ratio, stable) of a group.

    One root: |lambda|, |Im lambda|, -Re lambda / |lambda|. Two roots: a complex pair
    (taken as its Im >= 0 member) or two real roots l1, l2: sqrt(l1 l2), 0,
    -(l1 + l2) / (2 sqrt(l1 l2)); NaN when l1 l2 <= 0 (divergence).
    """
    if len(roots) == 2 and all(abs(r.imag) <= 1e-9 * scale for r in roots):
        l1, l2 = (float(r.real) for r in roots)
        prod = l1 * l2
        if prod > 0:
            wn = math.sqrt(prod)
            return wn, 0.0, -(l1 + l2) / (2 * wn), max(l1, l2) <= 1e-12 * scale
        return math.nan, 0.0, math.nan, False
    root = max(roots, key=lambda r: r.imag)
    wn = float(abs(root))
    return wn, float(abs(root.imag)), float(-root.real / wn), bool(root.real <= 1e-12 * scale)


def _eigen(
    mass: FloatArray, damping: FloatArray, stiffness: FloatArray
) -> list[tuple[float, float, float, bool, np.ndarray]]:
    """Elastic modes of M p'' + D p' + K p = 0 with K[:, 0] = 0 (phi cyclic).

    Returns (natural angular frequency, damped angular frequency, damping ratio, stable,
    displacement eigenvector in p) for each elastic mode, by frequency.
    """
    return [item[:5] for item in _eigen_groups(mass, damping, stiffness)]


def _eigen_groups(
    mass: FloatArray, damping: FloatArray, stiffness: FloatArray
) -> list[tuple[float, float, float, bool, np.ndarray, tuple[int, ...], np.ndarray]]:
    """:func:`_eigen`, each mode also with its root group and all the eigenvalues."""
    m = mass.shape[0] - 1
    lam, vec, groups = _roots(mass, damping, stiffness)
    scale = float(np.max(np.abs(lam))) or 1.0
    out = []
    for group in groups:
        wn, wd, zeta, stable = _root_values([complex(lam[i]) for i in group], scale)
        first = group[0]
        v = vec[:, first]
        root = lam[first]
        head = v[0] / root if root else 0.0
        shape = np.concatenate(([head], v[1 : m + 1])).astype(complex)
        out.append((wn, wd, zeta, stable, shape, group, lam))
    out.sort(key=lambda item: (math.isnan(item[0]), item[0]))
    return out


def _harmonics(residual: FloatArray) -> dict[int, float]:
    """Relative amplitude of each harmonic 1..MAX_ORDER of the sampled excitation."""
    spectrum = np.abs(np.fft.rfft(residual, axis=0)) / residual.shape[0]  # (harmonics, eqs)
    out: dict[int, float] = {}
    for eq in range(residual.shape[1]):
        col = spectrum[:, eq]
        top = float(np.max(col[1 : MAX_ORDER + 1])) if col.size > 1 else 0.0
        floor = 1e-12 * (float(col[0]) + top)
        if top <= floor:
            continue
        for k in range(1, min(MAX_ORDER, col.size - 1) + 1):
            rel = float(col[k]) / top
            if col[k] > floor and rel > 1e-6:
                out[k] = max(out.get(k, 0.0), rel)
    return dict(sorted(out.items()))


def _mass_weights(model: ElasticModel) -> FloatArray:
    """sqrt of the revolution-averaged diagonal of the absolute mass matrix."""
    from rotcyl.elastic.simulate import rigid_state

    diag = []
    for phi in _angles():
        q, qd = rigid_state(model, float(phi), 0.0)
        diag.append(np.diag(model.matrices(q, qd)["M"]))
    return np.sqrt(np.mean(diag, axis=0))


def _spring_stiffness(model: ElasticModel) -> dict[str, float]:
    k = model.config.stiffness
    return {s: float(getattr(k, s)) for s in model.variant}


def _floquet_values(
    floquet: FloquetResult, lam: np.ndarray, groups: list[tuple[int, ...]], group: tuple[int, ...]
) -> tuple[float, float, float, bool, complex]:
    """Floquet (wn, wd, zeta, stable, multiplier) of the averaged root group ``group``.

    ``lam`` are the averaged eigenvalues the ``groups`` index (rigid rotation left out); they
    are matched one to one to the non-rigid roots the Floquet exponents were followed from.
    """
    old = sorted(i for g in groups for i in g)
    new = [i for i in range(floquet.exponents.size) if i not in floquet.rigid]
    rows, cols = linear_sum_assignment(np.abs(lam[old][:, None] - floquet.averaged[new][None, :]))
    match = {old[r]: new[c] for r, c in zip(rows, cols, strict=True)}
    roots = [complex(floquet.exponents[match[i]]) for i in group]
    scale = max(float(np.max(np.abs(floquet.exponents))), abs(floquet.speed), 1e-300)
    wn, wd, zeta, _ = _root_values(roots, scale)
    margin = [floquet.rtol * max(abs(r), abs(floquet.speed)) for r in roots]
    stable = all(r.real <= tol for r, tol in zip(roots, margin, strict=True))
    if math.isnan(wn):
        stable = False
    top = max(roots, key=lambda r: r.imag)
    mult = complex(np.exp(top * floquet.period)) if math.isfinite(floquet.period) else 1.0 + 0j
    return wn, wd, zeta, stable, mult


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


def _require_springs(model: ElasticModel) -> None:
    if not model.variant:
        raise ConfigError(
            "every [stiffness] value is inf (rigid), so the engine has no elastic mode: give "
            "stiffness.rod, stiffness.output1_shaft or stiffness.output2_shaft a finite value"
        )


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
        (:mod:`rotcyl.studies.floquet`); False: the averaged values only.
    rtol : float
        Tolerance of the Floquet exponents, relative to max(|lambda|, |speed|) [-].

    Raises
    ------
    ConfigError
        When every spring is rigid.
    RuntimeError
        When the monodromy matrix does not converge or its multipliers cannot be followed.
    """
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


def _spring_frequencies(model: ElasticModel, speed: float) -> FloatArray:
    """Natural frequency of each finite spring's mode [Hz], in ``model.variant`` order.

    Each mode is assigned to the spring holding most of its strain energy, so that a curve
    of the Campbell diagram follows one physical mode through crossings of the curves;
    should two modes claim the same spring (strong coupling), they are taken by frequency.
    """
    avg = averaged_matrices(model, speed)
    stiff = _spring_stiffness(model)
    springs = [_DEFLECTION_SPRING[d] for d in model.deflection_names[1:]]
    found = _eigen(avg["mass"], avg["damping"], avg["stiffness"])
    freqs = np.array([wn / (2 * math.pi) for wn, *_ in found])
    owner = []
    for *_, shape in found:
        energy = [stiff[s] * abs(shape[1 + j]) ** 2 for j, s in enumerate(springs)]
        owner.append(springs[int(np.argmax(energy))])
    if len(set(owner)) != len(owner) or len(owner) != len(model.variant):
        return np.sort(freqs)
    return np.array([freqs[owner.index(s)] for s in model.variant])


def campbell(
    config: EngineConfig,
    speeds: Sequence[float],
    orders: Sequence[int] | None = None,
    model: ElasticModel | None = None,
) -> CampbellDiagram:
    """Natural frequencies over ``speeds`` [rad/s], engine orders and critical speeds.

    Parameters
    ----------
    orders : sequence of int, optional
        Engine orders; default those of :func:`modal_analysis` at ``initial.omega_block``.
    """
    model = model if model is not None else ElasticModel(config)
    _require_springs(model)
    speeds = np.asarray(speeds, dtype=float)
    if orders is None:
        orders = modal_analysis(config, model=model, bands=False, floquet=False).excitation_orders
    freqs = np.array([_spring_frequencies(model, float(w)) for w in speeds])
    springs = tuple(model.variant)
    critical: list[CriticalSpeed] = []
    for order in orders:
        for j in range(freqs.shape[1]):

            def gap(w: float, j: int = j, order: int = order) -> float:
                return float(_spring_frequencies(model, w)[j] - order * abs(w) / (2 * math.pi))

            g = freqs[:, j] - order * np.abs(speeds) / (2 * math.pi)
            for i in range(len(speeds) - 1):
                a, b = g[i], g[i + 1]
                if not (np.isfinite(a) and np.isfinite(b)):
                    continue
                if a == 0.0:
                    root = float(speeds[i])
                elif a * b < 0.0:
                    root = float(
                        brentq(gap, speeds[i], speeds[i + 1], xtol=1e-12, rtol=1e-13, maxiter=200)
                    )
                else:
                    continue
                f = order * abs(root) / (2 * math.pi)
                critical.append(CriticalSpeed(j + 1, springs[j], int(order), root, f))
            if g[-1] == 0.0:
                root = float(speeds[-1])
                critical.append(
                    CriticalSpeed(
                        j + 1, springs[j], int(order), root, order * abs(root) / (2 * math.pi)
                    )
                )
    critical.sort(key=lambda c: (abs(c.speed), c.order, c.mode))
    return CampbellDiagram(
        speeds=speeds,
        frequencies_hz=freqs,
        springs=springs,
        orders=tuple(int(o) for o in orders),
        critical=tuple(critical),
    )


# --------------------------------------------------------------------------- command line


def default_speeds(analysis: ModalAnalysis, speed: float) -> FloatArray:
    """0 to max(2 |speed|, 1.5 x the speed where the 1x line meets the lowest mode), 61 points."""
    finite = [m.frequency_hz for m in analysis.modes if math.isfinite(m.frequency_hz)]
    lowest = min(finite) if finite else 0.0
    top = max(2 * abs(speed), 1.5 * 2 * math.pi * lowest, 1.0)
    return np.linspace(0.0, top, 61)


def _csv(rows: Sequence[Sequence[object]]) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    for row in rows:
        writer.writerow([repr(float(v)) if isinstance(v, float) else v for v in row])
    return buf.getvalue()


def _floquet_document(floquet: FloquetResult | None) -> dict[str, Any] | None:
    """modes.json's ``floquet``: the reference motion and the numerics of the monodromy."""
    if floquet is None:
        return None
    return {
        "reference": (
            "phi = phi0 + speed t exactly, springs in their steady periodic deflection at "
            "that speed, block carried by the angle-dependent torque this motion needs"
            if math.isfinite(floquet.period)
            else "rest at initial.phi_block, zero deflections (speed 0: no period)"
        ),
        "period_s": floquet.period if math.isfinite(floquet.period) else None,
        "magnus_steps_per_revolution": floquet.steps,
        "exponent_change_last_refinement_per_s": floquet.error,
        "rtol": floquet.rtol,
        "homotopy_steps": floquet.homotopy_steps,
        "reference_angles": floquet.reference_angles,
        "reference_residual": floquet.reference_residual,
    }


def modes_document(analysis: ModalAnalysis, diagram: CampbellDiagram) -> dict[str, Any]:
    """The modes.json document."""
    return {
        "speed_rad_s": analysis.speed,
        "speed_rpm": analysis.speed * 60 / (2 * math.pi),
        "linearisation": (
            "deflection coordinates about steady rotation (phi' = speed, deflections 0); "
            "coefficients averaged over one revolution; band_hz = frozen-angle range"
        ),
        "frequencies": (
            "frequency_hz, damped_frequency_hz, damping_ratio, stable: Floquet analysis of "
            "the periodic linearisation about the steady periodic motion at constant speed "
            "(monodromy matrix over one revolution; see floquet); averaged_*: the "
            "revolution-averaged approximation; campbell: averaged"
            if analysis.floquet is not None
            else "averaged only (floquet=False): frequency_hz = averaged_frequency_hz"
        ),
        "floquet": _floquet_document(analysis.floquet),
        "coordinates": list(analysis.coordinates),
        "modes": [
            {
                "mode": m.number,
                "spring": m.spring,
                "frequency_hz": m.frequency_hz,
                "damped_frequency_hz": m.damped_frequency_hz,
                "damping_ratio": m.damping_ratio,
                "stable": m.stable,
                "band_hz": list(m.band_hz),
                "frozen_mean_hz": m.frozen_mean_hz,
                "averaged_frequency_hz": m.averaged_frequency_hz,
                "averaged_damped_frequency_hz": m.averaged_damped_frequency_hz,
                "averaged_damping_ratio": m.averaged_damping_ratio,
                "averaged_stable": m.averaged_stable,
                "floquet_multiplier_abs": abs(m.multiplier),
                "floquet_multiplier_phase_rad": cmath.phase(m.multiplier),
                "shape": m.shape,
                "deflection_shape": m.deflection_shape,
            }
            for m in analysis.modes
        ],
        "excitation_orders": list(analysis.excitation_orders),
        "excitation_harmonics": {str(k): v for k, v in analysis.harmonics.items()},
        "campbell": {
            "speeds_rad_s": diagram.speeds.tolist(),
            "frequencies_hz": diagram.frequencies_hz.tolist(),
            "springs": list(diagram.springs),
            "orders": list(diagram.orders),
        },
        "critical_speeds": [
            {
                "campbell_curve": c.mode,  # column of campbell.frequencies_hz, not modes.csv's number
                "spring": c.spring,
                "order": c.order,
                "speed_rad_s": c.speed,
                "speed_rpm": c.rpm,
                "frequency_hz": c.frequency_hz,
            }
            for c in diagram.critical
        ],
    }


def _check_speeds(speeds: Sequence[float]) -> FloatArray:
    """``speeds`` as a float array, or a ConfigError naming the parameter."""
    try:
        grid = np.asarray(speeds, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(
            f"speeds = {speeds!r} is invalid: allowed is a sequence of block speeds [rad/s]"
        ) from None
    if grid.ndim != 1 or grid.size < 2 or grid.size > 2000:
        raise ConfigError(
            f"speeds = {speeds!r} is invalid: allowed is a 1-D sequence of 2 to 2000 block "
            "speeds [rad/s]"
        )
    if not np.all(np.isfinite(grid)) or np.any(np.diff(grid) <= 0.0):
        raise ConfigError(
            f"speeds = {grid.tolist()!r} is invalid: allowed are finite block speeds [rad/s] "
            "in increasing order"
        )
    return grid


def modes(config: EngineConfig, speeds: Sequence[float] | None = None) -> ModesStudy:
    """Modes at ``initial.omega_block`` and the Campbell diagram over ``speeds`` (no files).

    Parameters
    ----------
    config : EngineConfig
        Resolved configuration with at least one finite ``[stiffness]`` value.
    speeds : sequence of float, optional
        Block speeds of the Campbell diagram [rad/s], 2 to 2000, finite and increasing;
        default :func:`default_speeds` (0 to past the first 1x critical speed, 61 points).

    Returns
    -------
    ModesStudy
        The modal analysis and the Campbell diagram (:mod:`rotcyl.studies.modes_study`).

    Raises
    ------
    ConfigError
        When every spring is rigid, ``config`` has ``[pneumatics]``, or ``speeds`` is not
        such a sequence.
    RuntimeError
        When the Floquet analysis fails (see :func:`modal_analysis`).
    """
    from rotcyl.studies.modes_study import ModesStudy

    if config.pneumatics is not None:
        raise ConfigError(
            "config has [pneumatics], which modes cannot analyse: allowed is a configuration "
            "without [pneumatics] (the linearisation has no compressed-air drive)"
        )
    grid = None if speeds is None else _check_speeds(speeds)
    model = ElasticModel(config)
    analysis = modal_analysis(config, model=model)
    if grid is None:
        grid = default_speeds(analysis, analysis.speed)
    diagram = campbell(config, grid, analysis.excitation_orders, model=model)
    return ModesStudy(config=config, analysis=analysis, diagram=diagram)


def write_modes(
    config: EngineConfig, folder: Path, speeds: Sequence[float] | None = None
) -> dict[str, Any]:
    """``rotcyl modes``: modes.csv, modes.json, campbell.csv, critical_speeds.csv, figures/.

    A thin wrapper of :func:`modes` and :meth:`ModesStudy.write_into`.

    Returns
    -------
    dict
        The modes.json document, with the one-line report as ``message``.
    """
    study = modes(config, speeds)
    study.write_into(Path(folder))
    return {**study.summary, "message": study.message}
