"""The rotary valve: open fraction of each chamber's supply and exhaust port.

The turning plate uncovers a port while the block angle sweeps a window measured from
the cylinder's own top dead centre: θ_1 = φ for cylinder 1 (TDC at φ = 0) and
θ_2 = φ - π for cylinder 2 (TDC at φ = π). Within a window [start, end] of length
L = end - start, with x = (θ - start) mod 2π and the ramp width δ::

    f(x) = (1 - cos(π x / δ)) / 2            0 <= x < δ        (opening)
    f(x) = 1                                 δ <= x <= L - δ
    f(x) = (1 - cos(π (L - x) / δ)) / 2      L - δ < x <= L    (closing)
    f(x) = 0                                 x > L

f is C¹ in φ (value and slope match at every joint). The port's sonic conductance is
f·C; its critical ratio b is kept (an area-scaled orifice).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray
from rotcyl.config.air import Pneumatics

#: Block angle of each cylinder's top dead centre [rad]: cylinder 1, cylinder 2.
TDC_ANGLES = (0.0, math.pi)


def window_fraction(theta: ArrayLike, start: float, end: float, ramp: float) -> FloatArray:
    """Open fraction of one port window at local angles θ.

    Parameters
    ----------
    theta : array_like
        Angle from the cylinder's TDC [rad] (any real value; taken mod 2π).
    start, end : float
        Window limits [rad], 0 < end - start <= 2π.
    ramp : float
        Opening (and closing) ramp width [rad], 0 < ramp <= (end - start)/2.

    Returns
    -------
    ndarray
        Open fraction in [0, 1] [-].
    """
    length = end - start
    x = np.mod(np.asarray(theta, dtype=float) - start, 2.0 * math.pi)
    rising = 0.5 * (1.0 - np.cos(math.pi * np.clip(x, 0.0, ramp) / ramp))
    falling = 0.5 * (1.0 - np.cos(math.pi * np.clip(length - x, 0.0, ramp) / ramp))
    return np.where(x > length, 0.0, np.minimum(rising, falling))


def window_fraction_scalar(theta: float, start: float, end: float, ramp: float) -> float:
    """:func:`window_fraction` for one angle (fast path of the right-hand side) [-]."""
    x = (theta - start) % (2.0 * math.pi)
    length = end - start
    if x > length:
        return 0.0
    if x < ramp:
        return 0.5 * (1.0 - math.cos(math.pi * x / ramp))
    if length - x < ramp:
        return 0.5 * (1.0 - math.cos(math.pi * (length - x) / ramp))
    return 1.0


def open_fractions(
    phi: ArrayLike, pneumatics: Pneumatics, admission_end: float | None = None
) -> tuple[FloatArray, FloatArray]:
    """Supply and exhaust open fractions of both chambers at block angles φ.

    Parameters
    ----------
    phi : array_like
        Block angle [rad].
    pneumatics : Pneumatics
        Valve windows and ramp.
    admission_end : float, optional
        Cut-off angle [rad] instead of ``pneumatics.admission_end`` (a controller's).

    Returns
    -------
    supply, exhaust : ndarray
        Shape ``(2, *phi.shape)``: chamber 1 then chamber 2, open fraction [-].
    """
    pn = pneumatics
    cutoff = pn.admission_end if admission_end is None else admission_end
    if isinstance(phi, float):
        out = [
            [window_fraction_scalar(phi - tdc, start, end, pn.port_ramp) for tdc in TDC_ANGLES]
            for start, end in (
                (pn.admission_start, cutoff),
                (pn.exhaust_start, pn.exhaust_end),
            )
        ]
        return np.array(out[0]), np.array(out[1])
    phi = np.asarray(phi, dtype=float)
    theta = np.stack([phi - tdc for tdc in TDC_ANGLES])
    supply = window_fraction(theta, pn.admission_start, cutoff, pn.port_ramp)
    exhaust = window_fraction(theta, pn.exhaust_start, pn.exhaust_end, pn.port_ramp)
    return supply, exhaust
