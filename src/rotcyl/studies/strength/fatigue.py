"""Fatigue of a part under a stress cycle: Marin factors and the mean-stress criteria.

Reference: R. G. Budynas, J. K. Nisbett, Shigley's Mechanical Engineering Design, 10th ed.,
McGraw-Hill, 2015 (sections and tables below are that edition's).

The endurance limit of the part is Se = ka kb kc kd ke kf Se' (Marin, Sec. 6-9) with:

* ka, surface: a Sut^b, Sut in MPa (Table 6-2: ground 1.58/-0.085, machined or
  cold-drawn 4.51/-0.265, hot-rolled 57.7/-0.718, as-forged 272/-0.995), at most 1;
* kb, size: 1.24 d^-0.107 for 2.79 <= d <= 51 mm, 1.51 d^-0.157 for 51 < d <= 254 mm
  (the 254 mm value above), at most 1 (no credit for a part smaller than the 7.62 mm
  rotating-beam specimen, which the fit would give), d the diameter of a part whose
  load turns relative to it (a pin, a shaft), or an effective diameter of a part bent in
  one plane: 0.370 d for a round bar, 0.808 sqrt(h b) for a rectangle (the 95 %
  stress-area equivalents); 1 for a part loaded axially only;
* kc, load: 1 (the axial share is divided by 0.85 instead, Sec. 6-14, and shear enters
  through von Mises);
* kd, temperature: 1 (room temperature); kf, miscellaneous: 1;
* ke, reliability: 1 - 0.08 z_a with z_a the standard normal variate of the reliability
  (Table 6-5: 0.814 at 99 %).

Stresses of a cycle (Sec. 6-14): at each point of a section the normal stress splits into
bending and axial parts and the shear stress is one part; the alternating and mean von
Mises stresses are::

    sigma'_a = Kf sqrt( (sigma_a,b + sigma_a,ax / 0.85)^2 + 3 tau_a^2 )
    sigma'_m = Kf sqrt( max(sigma_m, 0)^2 + 3 tau_m^2 )

with amplitudes and means from the extremes of the cycle ((max - min)/2, (max + min)/2)
and Kf the part's fatigue stress-concentration factor (on both, Sec. 6-10). A compressive
normal mean takes no penalty (Sec. 6-12: the failure line is flat there; the yield check
bounds it). The safety factor at a point, on the load line through the origin
(Sec. 6-12)::

    Goodman    1/n = sigma'_a / Se + sigma'_m / Sut
    Soderberg  1/n = sigma'_a / Se + sigma'_m / Sy
    Gerber     n = (1/2) (Sut/sigma'_m)^2 (sigma'_a/Se) [-1 + sqrt(1 + (2 sigma'_m Se / (Sut sigma'_a))^2)]

The static safety factor against yield is Sy / max sigma_vm over the cycle, on the nominal
stresses (a ductile part: no Kf; Sec. 3-13).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.stats import norm

from rotcyl.arrays import FloatArray

#: Surface factor constants (a [MPa^-b], b) of Shigley's Table 6-2.
SURFACE_FACTORS: dict[str, tuple[float, float]] = {
    "ground": (1.58, -0.085),
    "machined": (4.51, -0.265),
    "hot-rolled": (57.7, -0.718),
    "as-forged": (272.0, -0.995),
}
#: Axial load factor kc (Shigley, Sec. 6-9), by which the axial amplitude is divided.
AXIAL_LOAD_FACTOR = 0.85
CRITERIA: tuple[str, ...] = ("goodman", "gerber", "soderberg")


def surface_factor(surface: str, ultimate_strength: float) -> float:
    """ka = a Sut^b (Sut in MPa), at most 1 [-]."""
    a, b = SURFACE_FACTORS[surface]
    return min(1.0, a * (ultimate_strength / 1.0e6) ** b)


def size_factor(diameter: float | None) -> float:
    """kb of a (effective) diameter [m], at most 1; None: axial loading only, kb = 1 [-]."""
    if diameter is None:
        return 1.0
    d = diameter * 1.0e3
    if d <= 51.0:
        return min(1.0, 1.24 * max(d, 2.79) ** -0.107)
    return 1.51 * min(d, 254.0) ** -0.157


def round_nonrotating_diameter(diameter: float) -> float:
    """Effective diameter of a round bar bent in one plane, 0.370 d [m]."""
    return 0.370 * diameter


def rectangle_diameter(height: float, width: float) -> float:
    """Effective diameter of a rectangle bent in one plane, 0.808 sqrt(h b) [m]."""
    return 0.808 * math.sqrt(height * width)


def reliability_factor(reliability: float) -> float:
    """ke = 1 - 0.08 z_a at the reliability ``reliability`` [-] (Table 6-5)."""
    return 1.0 - 0.08 * float(norm.ppf(reliability))


@dataclass(frozen=True)
class MarinFactors:
    """The factors of Se = ka kb kc kd ke kf Se' and the result [-], [Pa]."""

    surface: float
    size: float
    load: float
    temperature: float
    reliability: float
    miscellaneous: float
    fatigue_strength: float
    endurance_limit: float

    def to_dict(self) -> dict[str, Any]:
        """``{"surface": ka, ..., "endurance_limit": Se}``."""
        return asdict(self)


def marin(
    fatigue_strength: float,
    ultimate_strength: float,
    surface: str,
    diameter: float | None,
    reliability: float,
) -> MarinFactors:
    """The part's endurance limit from the specimen's Se' [Pa] (module docstring)."""
    ka = surface_factor(surface, ultimate_strength)
    kb, ke = size_factor(diameter), reliability_factor(reliability)
    return MarinFactors(ka, kb, 1.0, 1.0, ke, 1.0, fatigue_strength, ka * kb * ke * fatigue_strength)


def safety_factor(
    alternating: float,
    mean: float,
    endurance: float,
    ultimate: float,
    yield_strength: float,
    criterion: str = "goodman",
) -> float:
    """Fatigue safety factor of a von Mises cycle (sigma'_a, sigma'_m >= 0) [-] (inf: no cycle)."""
    a, m = max(alternating, 0.0), max(mean, 0.0)
    if criterion not in CRITERIA:
        raise ValueError(f"criterion = {criterion!r} is invalid: allowed are {', '.join(CRITERIA)}")
    if a == 0.0 and m == 0.0:
        return math.inf
    if criterion == "goodman":
        return 1.0 / (a / endurance + m / ultimate)
    if criterion == "soderberg":
        return 1.0 / (a / endurance + m / yield_strength)
    if m == 0.0:
        return endurance / a
    if a == 0.0:
        return ultimate / m
    ratio = 2.0 * m * endurance / (ultimate * a)
    return 0.5 * (ultimate / m) ** 2 * (a / endurance) * (-1.0 + math.sqrt(1.0 + ratio**2))


@dataclass(frozen=True)
class PointCycle:
    """The stress cycle at the worst point of a section.

    Attributes
    ----------
    point : int
        Index of the point (fibre) in the section's list.
    alternating, mean : float
        sigma'_a, sigma'_m with Kf [Pa].
    max_von_mises : float
        Largest nominal von Mises stress over the cycle at any point [Pa].
    fatigue_factor : float or None
        Fatigue safety factor at the worst point (None: no fatigue strength).
    static_factor : float
        Sy / max_von_mises [-].
    """

    point: int
    alternating: float
    mean: float
    max_von_mises: float
    fatigue_factor: float | None
    static_factor: float


def _amplitude_mean(x: FloatArray) -> tuple[FloatArray, FloatArray]:
    hi, lo = np.max(x, axis=-1), np.min(x, axis=-1)
    return 0.5 * (hi - lo), 0.5 * (hi + lo)


def section_cycle(
    bending: ArrayLike,
    axial: ArrayLike,
    shear: ArrayLike,
    *,
    yield_strength: float,
    ultimate_strength: float,
    endurance: float | None,
    notch_factor: float = 1.0,
    criterion: str = "goodman",
) -> PointCycle:
    """The worst point of a section over a cycle (module docstring).

    Parameters
    ----------
    bending, axial, shear : array_like
        Bending and axial normal stress and shear stress [Pa], shape (points, samples)
        (or broadcastable: an axial stress the same at every point).
    yield_strength, ultimate_strength : float
        Sy, Sut [Pa].
    endurance : float or None
        The part's Se [Pa]; None: no fatigue check (``fatigue_factor`` None).
    notch_factor : float
        Kf [-].
    criterion : {"goodman", "gerber", "soderberg"}

    Returns
    -------
    PointCycle
        At the point of the lowest fatigue factor (of the highest von Mises without one).
    """
    b, ax, sh = np.broadcast_arrays(
        np.atleast_2d(np.asarray(bending, dtype=float)),
        np.atleast_2d(np.asarray(axial, dtype=float)),
        np.atleast_2d(np.asarray(shear, dtype=float)),
    )
    vm = np.sqrt((b + ax) ** 2 + 3.0 * sh**2)
    peak = float(np.max(vm))
    static = yield_strength / peak if peak > 0.0 else math.inf
    sa, _ = _amplitude_mean(b + ax / AXIAL_LOAD_FACTOR)
    _, sm = _amplitude_mean(b + ax)
    ta, tm = _amplitude_mean(sh)
    alt = notch_factor * np.sqrt(sa**2 + 3.0 * ta**2)
    mean = notch_factor * np.sqrt(np.maximum(sm, 0.0) ** 2 + 3.0 * tm**2)
    if endurance is None:
        k = int(np.argmax(np.max(vm, axis=-1)))
        return PointCycle(k, float(alt[k]), float(mean[k]), peak, None, static)
    factors = [
        safety_factor(float(a), float(m), endurance, ultimate_strength, yield_strength, criterion)
        for a, m in zip(alt, mean, strict=True)
    ]
    k = int(np.argmin(factors))
    return PointCycle(k, float(alt[k]), float(mean[k]), peak, factors[k], static)
