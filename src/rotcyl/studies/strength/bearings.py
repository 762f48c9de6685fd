"""Bearing checks: the rating life of a rolling bearing (ISO 281) and the p, v, pv of a plain one.

Rolling bearing under a load that varies over the revolution at constant speed: the
equivalent dynamic load is the mean of the load to the life exponent over the
revolutions (ISO 281:2007, and the bearing makers' catalogues, e.g. SKF's "Fluctuating
load")::

    P = ( (1/N) ∫ F^p dN )^(1/p),   p = 3 (ball) or 10/3 (roller)

At constant speed the revolutions grow in proportion to the angle, so the samples of a
uniform angle grid weigh alike. The basic rating life in millions of revolutions is
L10 = (C/P)^p; at a reliability R other than 90 % it is L_n = a1 L10, with ISO 281:2007's
life-modification factor for reliability (its Table 12 reproduced by the Weibull form)::

    a1 = 0.95 [ln(100/R%) / ln(100/90)]^(2/3) + 0.05        (90 % <= R <= 99.95 %)

The contamination and lubrication factor a_ISO is 1 (not modelled). A bearing's static
safety factor is s0 = C0 / P0max with P0 the largest radial load (ISO 76, a radial load).

Plain bearing: the projected pressure p = F / (d B), the sliding speed v = |omega| d / 2
and their product at the worst sample, each against the bearing's allowable value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

#: Life exponent p of ISO 281 by rolling element.
LIFE_EXPONENT: dict[str, float] = {"ball": 3.0, "roller": 10.0 / 3.0}


def equivalent_load(load: ArrayLike, exponent: float) -> float:
    """The equivalent dynamic load of a load varying over uniformly spaced revolutions [N].

    Parameters
    ----------
    load : array_like
        Radial load magnitude at uniformly spaced angles of the revolution, endpoint
        excluded [N].
    exponent : float
        Life exponent p [-] (3 ball, 10/3 roller).

    Returns
    -------
    float
        P = (mean |F|^p)^(1/p) [N].
    """
    f = np.abs(np.asarray(load, dtype=float))
    return float(np.mean(f**exponent) ** (1.0 / exponent))


def reliability_factor(reliability: float) -> float:
    """ISO 281:2007's a1 at the reliability ``reliability`` (0.9 to 0.9995) [-]."""
    if not 0.9 <= reliability <= 0.9995:
        raise ValueError(
            f"reliability = {reliability!r} is invalid: allowed is 0.9 <= reliability <= 0.9995"
        )
    ratio = math.log(1.0 / reliability) / math.log(1.0 / 0.9)
    return 0.95 * ratio ** (2.0 / 3.0) + 0.05


def rating_life(dynamic_rating: float, load: float, exponent: float) -> float:
    """Basic rating life L10 = (C/P)^p in millions of revolutions (inf without load) [-]."""
    if load <= 0.0:
        return math.inf
    return (dynamic_rating / load) ** exponent


@dataclass(frozen=True)
class RollingCheck:
    """A rolling bearing over the revolution.

    Attributes
    ----------
    equivalent_load : float
        P [N].
    peak_load : float
        Largest radial load [N].
    exponent : float
        p [-].
    a1 : float
        Reliability factor [-].
    life_revolutions : float
        L_n = a1 (C/P)^p 10^6 revolutions of the bearing [-].
    life_hours : float
        L_n at the bearing's speed [h].
    static_factor : float or None
        s0 = C0 / P0max [-] (None without C0).
    life_factor : float or None
        (L_n / L_required)^(1/p) [-]: the factor by which the load could grow before the
        life falls to the required one (None without a required life).
    """

    equivalent_load: float
    peak_load: float
    exponent: float
    a1: float
    life_revolutions: float
    life_hours: float
    static_factor: float | None
    life_factor: float | None


def rolling_check(
    load: ArrayLike,
    speed: float,
    dynamic_rating: float,
    static_rating: float | None = None,
    elements: str = "ball",
    reliability: float = 0.9,
    required_hours: float | None = None,
) -> RollingCheck:
    """Rating life and static safety of a rolling bearing over one revolution.

    Parameters
    ----------
    load : array_like
        Radial load magnitude at uniformly spaced angles [N].
    speed : float
        The bearing's relative angular speed [rad/s].
    dynamic_rating, static_rating : float
        C and C0 [N] (C0 optional).
    elements : {"ball", "roller"}
        Rolling elements: life exponent 3 or 10/3.
    reliability : float
        Required reliability [-], 0.9 to 0.9995.
    required_hours : float, optional
        Required life [h].
    """
    p = LIFE_EXPONENT[elements]
    equivalent = equivalent_load(load, p)
    peak = float(np.max(np.abs(np.asarray(load, dtype=float))))
    a1 = reliability_factor(reliability)
    revolutions = a1 * rating_life(dynamic_rating, equivalent, p) * 1.0e6
    per_hour = abs(speed) / (2.0 * math.pi) * 3600.0
    hours = revolutions / per_hour if per_hour > 0.0 else math.inf
    static = None if static_rating is None else (static_rating / peak if peak > 0 else math.inf)
    life = None if required_hours is None else (hours / required_hours) ** (1.0 / p)
    return RollingCheck(equivalent, peak, p, a1, revolutions, hours, static, life)


@dataclass(frozen=True)
class PlainCheck:
    """A plain bearing over the revolution: its worst p, v and pv against the limits.

    Attributes
    ----------
    peak_pressure : float
        max F / (d B) [Pa].
    sliding_speed : float
        |omega| d / 2 [m/s].
    peak_pv : float
        max p v [Pa m/s].
    pressure_factor, speed_factor, pv_factor : float
        Allowable over actual [-].
    """

    peak_pressure: float
    sliding_speed: float
    peak_pv: float
    pressure_factor: float
    speed_factor: float
    pv_factor: float

    @property
    def factor(self) -> float:
        """The smallest of the three factors [-]."""
        return min(self.pressure_factor, self.speed_factor, self.pv_factor)


def plain_check(
    load: ArrayLike,
    speed: float,
    width: float,
    diameter: float,
    max_pressure: float,
    max_speed: float,
    max_pv: float,
) -> PlainCheck:
    """The worst p, v and pv of a plain bearing over the revolution (module docstring)."""
    pressure = np.abs(np.asarray(load, dtype=float)) / (diameter * width)
    v = abs(speed) * diameter / 2.0
    p_peak = float(np.max(pressure))
    pv = float(np.max(pressure * v))

    def ratio(limit: float, value: float) -> float:
        return limit / value if value > 0.0 else math.inf

    return PlainCheck(
        p_peak, v, pv, ratio(max_pressure, p_peak), ratio(max_speed, v), ratio(max_pv, pv)
    )
