"""The paper case: its Section-5 numbers, our values beside them, and what a consistent
model says about the ones it cannot reproduce.

Reference: Dizo et al., Applied Sciences 11:7504 (2021), Section 5 (MATLAB model vs
Simpack multibody model). The paper uses "amplitude" in two senses; each row below
states the sense it uses, and our value is measured in that same sense.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import brentq

from rotcyl.config.parameters import EngineConfig, replace
from rotcyl.results import SimulationResult
from rotcyl.rigid.numeric import RigidModel, load_derivation

#: Measures of a signal, by the paper's sense of the word.
SENSES: dict[str, tuple[str, Callable[[np.ndarray], float]]] = {
    "mean": ("mean value", lambda x: float(np.mean(x))),
    "peak": ("peak value (largest value of the signal)", lambda x: float(np.max(x))),
    "peak_abs": (
        "peak of a zero-mean harmonic (largest absolute value)",
        lambda x: float(np.max(np.abs(x))),
    ),
    "half_ptp": ("half of peak-to-peak", lambda x: float(0.5 * np.ptp(x))),
}


@dataclass(frozen=True)
class PaperRow:
    """One quantity of the paper's Section-5 comparison.

    Attributes
    ----------
    quantity : str
        What is compared, with unit.
    column : str
        The timeseries column it is measured on.
    sense : str
        Key of :data:`SENSES`: how the paper's number is taken from the signal.
    matlab, simpack : float
        The paper's values.
    """

    quantity: str
    column: str
    sense: str
    matlab: float
    simpack: float

    def measure(self, result: SimulationResult) -> float:
        """Our value, in the paper's sense of this row."""
        return SENSES[self.sense][1](result[self.column])


PAPER_ROWS: tuple[PaperRow, ...] = (
    PaperRow("block angular velocity, mean [rad/s]", "omega_block", "mean", 19.60, 19.60),
    PaperRow("block angular velocity, 'amplitude' [rad/s]", "omega_block", "peak", 20.01, 20.00),
    PaperRow("piston velocity amplitude, x [m/s]", "piston_vx", "peak_abs", 0.7650, 0.7599),
    PaperRow("piston velocity amplitude, z [m/s]", "piston_vz", "peak_abs", 0.7499, 0.7499),
    PaperRow("output 1 angular velocity [rad/s]", "omega_out1", "mean", 10.00, 10.11),
    PaperRow("output 2 angular velocity [rad/s]", "omega_out2", "mean", 20.00, 20.15),
    PaperRow("switchboard angular velocity, mean [rad/s]", "omega_block", "mean", 19.60, 19.60),
    PaperRow(
        "switchboard angular velocity, amplitude [rad/s]", "omega_block", "half_ptp", 0.40, 0.45
    ),
)

#: The block-speed swing the paper reports: peak 20.0 rad/s (its initial speed),
#: amplitude 0.40 rad/s (half of peak-to-peak), hence a minimum of 19.2 rad/s.
PAPER_PEAK_SPEED = 20.0
PAPER_SPEED_AMPLITUDE = 0.40


def paper_value(column: str, sense: str, pick: Callable[[float, float], float] = max) -> float:
    """The paper's value of the row measured on ``column`` in ``sense``, over its two models.

    Parameters
    ----------
    column, sense : str
        The row's timeseries column and :data:`SENSES` key.
    pick : callable
        How to combine the MATLAB and Simpack values (default: the larger).
    """
    for row in PAPER_ROWS:
        if row.column == column and row.sense == sense:
            return float(pick(row.matlab, row.simpack))
    raise KeyError(f"no paper row on {column!r} in the sense {sense!r}")


def piston_velocity_bound(crank_radius: float, peak_block_speed: float) -> float:
    """Largest piston velocity component any run with a block speed up to ``peak_block_speed`` has [m/s].

    With a symmetric piston unit (e = 0) its centre is pin A, which runs on the crank circle
    (radius r about E) at the angle 2 phi: A = E + r (cos 2phi, sin 2phi), so its speed is
    |v_A| = 2 r |phi'| at every instant, whatever makes the block speed vary (imbalance,
    torque ripple, anything). Each component is bounded by the speed: |v_x|, |v_z| <= 2 r
    max |phi'|; it is reached only where the speed peak meets the component's peak.

    Parameters
    ----------
    crank_radius : float
        r [m].
    peak_block_speed : float
        Largest block speed of the run [rad/s].
    """
    return 2.0 * crank_radius * abs(peak_block_speed)


@dataclass(frozen=True)
class SpeedSwingSource:
    """A mechanism asymmetry that makes the block speed swing, sized from the model.

    Attributes
    ----------
    name : str
        The asymmetry.
    key : str
        The config key that carries it.
    value : float or None
        The value that gives the paper's swing, or None when no value can.
    unit : str
        Unit of ``value``.
    phi0 : float or None
        Initial block angle that puts the start at the speed peak [rad].
    largest_swing : float or None
        The largest speed amplitude (half peak-to-peak) this asymmetry can give at all,
        over the searched range [rad/s]; None when it grows without bound.
    note : str
        One-line physical reading.
    """

    name: str
    key: str
    value: float | None
    unit: str
    phi0: float | None
    largest_swing: float | None
    note: str


def energy_swing(reduced_inertia: float, peak: float, amplitude: float) -> float:
    """Kinetic-energy swing that moves a rigid rotor between ``peak`` and ``peak - 2 amplitude`` [J].

    Parameters
    ----------
    reduced_inertia : float
        J [kg m^2] (constant, or its value where the speed peaks).
    peak, amplitude : float
        Peak speed and half peak-to-peak amplitude [rad/s].
    """
    low = peak - 2.0 * amplitude
    return 0.5 * reduced_inertia * (peak**2 - low**2)


def free_speed_profile(
    model: RigidModel, phi0: float, omega0: float, phi: np.ndarray
) -> np.ndarray:
    """Block speed over angle in a conservative run, from 1/2 J w^2 + V = E0 [rad/s].

    Returns NaN where the energy does not reach (the run would reverse there).
    """
    t0 = model.terms(np.array([phi0]))
    e0 = 0.5 * t0.J[0] * omega0**2 + t0.V[0]
    terms = model.terms(phi)
    w2 = 2.0 * (e0 - terms.V) / terms.J
    return np.where(w2 >= 0.0, np.sqrt(np.clip(w2, 0.0, None)), np.nan)


def _swing(
    config: EngineConfig, values: dict[str, float], peak: float, derivation: dict[str, Any]
) -> tuple[float, float]:
    """Speed amplitude (half pk-pk) of the free run that starts at its speed peak, and that angle.

    The speed of a free run peaks where its acceleration changes sign from + to -:
    J(phi0) phi'' = -1/2 J'(phi0) w0^2 - V'(phi0) = 0. Each such angle is tried as the
    start with w0 = ``peak``; the one whose run really peaks at its start, with the
    largest swing, is returned. (0, 0) when nothing varies with angle.
    """
    model = RigidModel(replace(config, values), derivation)
    phi = np.linspace(0.0, 2.0 * np.pi, 4097)
    acc = model.acceleration(phi, np.full_like(phi, peak))
    scale = float(np.max(np.abs(acc)))
    if scale <= 1e-12 * peak**2:
        return 0.0, 0.0
    best = (0.0, 0.0)
    for k in np.flatnonzero((acc[:-1] > 0.0) & (acc[1:] <= 0.0)):
        phi0 = brentq(lambda x: float(model.acceleration(x, peak)), phi[k], phi[k + 1], xtol=1e-14)
        w = free_speed_profile(model, phi0, peak, phi)
        if np.any(np.isnan(w)) or float(np.max(w)) > peak * (1.0 + 1e-9):
            continue  # the run reverses, or peaks elsewhere
        amp = 0.5 * (peak - float(np.min(w)))
        if amp > best[0]:
            best = (amp, float(phi0))
    return best


def size_speed_swing_sources(
    config: EngineConfig, derivation: dict[str, Any] | None = None
) -> list[SpeedSwingSource]:
    """Size each asymmetry that can make the paper's block speed swing, from the model.

    With the paper's symmetric piston unit (e = 0) both pins run on the crank circle at
    2 r phi', so J is constant; with equal piston and stone masses V is constant too,
    and a free run keeps its initial speed exactly. A swing of the block speed needs
    either J(phi) or V(phi) to vary, or a varying torque. For each candidate this finds
    the value that gives the paper's swing (peak 20.0, amplitude 0.40 rad/s) in a free
    run that starts at its speed peak, or says that none can.
    """
    peak, target = PAPER_PEAK_SPEED, PAPER_SPEED_AMPLITUDE
    mass = config.mass
    derivation = derivation if derivation is not None else load_derivation()
    out: list[SpeedSwingSource] = []

    # (a) gravity acting on a piston/stone mass imbalance: V = (m_p - m_s) g r sin 2phi
    def amp_mass(dm: float) -> float:
        return _swing(config, {"mass.piston_mass": mass.aux_stone_mass + dm}, peak, derivation)[0]

    hi = 1.0
    while amp_mass(hi) < target and hi < 1e7:
        hi *= 4.0
    if config.environment.gravity > 0 and amp_mass(hi) >= target:
        dm = brentq(lambda d: amp_mass(d) - target, 0.0, hi, xtol=1e-10, rtol=1e-12)
        phi0 = _swing(config, {"mass.piston_mass": mass.aux_stone_mass + dm}, peak, derivation)[1]
        out.append(
            SpeedSwingSource(
                "piston/stone mass imbalance under gravity",
                "mass.piston_mass - mass.aux_stone_mass",
                dm,
                "kg",
                phi0,
                None,
                f"V = (m_p - m_s) g r sin 2phi swings by 2 (m_p - m_s) g r = {2 * dm * config.environment.gravity * config.geometry.crank_radius:.4g} J, "
                "twice per revolution",
            )
        )

    # (b) piston centre-of-mass offset e: J = J0 + m_p (e^2 + 4 r e cos phi), V = m_p g e sin phi
    offsets = np.concatenate([np.linspace(0.0, 0.2, 41)[1:], np.geomspace(0.2, 10.0, 50)])
    amps = np.array(
        [
            _swing(config, {"geometry.piston_com_offset": float(e)}, peak, derivation)[0]
            for e in offsets
        ]
    )
    k = int(np.argmax(amps >= target)) if np.any(amps >= target) else -1
    if k >= 0:
        lo_e = offsets[k - 1] if k > 0 else 0.0
        e_val = brentq(
            lambda e: (
                _swing(config, {"geometry.piston_com_offset": float(e)}, peak, derivation)[0]
                - target
            ),
            lo_e,
            offsets[k],
            xtol=1e-10,
        )
        phi0 = _swing(config, {"geometry.piston_com_offset": e_val}, peak, derivation)[1]
        out.append(
            SpeedSwingSource(
                "piston centre-of-mass offset",
                "geometry.piston_com_offset",
                e_val,
                "m",
                phi0,
                float(np.max(amps)),
                "J(phi) and V(phi) vary once per revolution",
            )
        )
    else:
        j = int(np.argmax(amps))
        out.append(
            SpeedSwingSource(
                "piston centre-of-mass offset",
                "geometry.piston_com_offset",
                None,
                "m",
                None,
                float(amps[j]),
                f"no offset can: the swing peaks at {amps[j]:.3g} rad/s near e = {offsets[j]:.3g} m, "
                "because the offset also adds m_p e^2 to the inertia it modulates",
            )
        )
    return out


def torque_ripple_for_swing(reduced_inertia: float, order: int = 2) -> float:
    """Amplitude of a torque ripple T_a cos(order phi) that gives the paper's swing [N m].

    Over half a ripple period the ripple does the work 2 T_a / order, which must equal
    the kinetic-energy swing (for a constant reduced inertia).
    """
    de = energy_swing(reduced_inertia, PAPER_PEAK_SPEED, PAPER_SPEED_AMPLITUDE)
    return de * order / 2.0
