"""Harmonic orders of the shaking force and moment over one revolution of the block.

Over the last complete block revolution of a run, each shaking signal is read as a
function of the block angle (a cubic spline through the samples, the angle only ever
increasing) and expanded in a Fourier series of phi::

    F(phi) = F_0 + sum_k [a_k cos(k phi) + b_k sin(k phi)],   order k of the block speed

Order k of the block is order k/2 of the crank (the crank turns at 2 phi). A force is a
vector in the x-z plane; its order k traces an ellipse, which splits into a circle turning
with the block (``forward``, +phi) and one turning against it (``backward``)::

    F_x + i F_z = sum_k [P_k exp(i k phi) + N_k exp(-i k phi)]

A rotating unbalance (a first moment turning at k phi) is purely forward of order k, and a
counterweight turning with it cancels it. The phases are measured from phi = 0 (top dead
centre of cylinder 1). On a steady revolution the orders are exact; when the speed still
drifts over the revolution (a run-up), the series describes that revolution only.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

from rotcyl.arrays import FloatArray
from rotcyl.lazy_columns import column_part
from rotcyl.results import SimulationResult

#: Orders of the block speed reported (1 .. MAX_ORDER).
MAX_ORDER = 8
#: Angles the revolution is resampled at (a power of two; >> MAX_ORDER).
POINTS = 1024


def last_revolution(result: SimulationResult) -> tuple[int, float]:
    """First sample index and the time [s] where the run's last full revolution starts.

    Raises
    ------
    ValueError
        When the run holds no complete revolution in which the block angle only increases
        (or only decreases).
    """
    phi = np.asarray(result["phi_block"], dtype=float)
    sign = 1.0 if phi[-1] >= phi[0] else -1.0
    rel = sign * (phi - phi[-1])  # <= 0 where the block has still to turn to the end
    before = np.flatnonzero(rel <= -2.0 * math.pi)
    if before.size == 0:
        raise ValueError("the block turns less than one revolution")
    k = int(before[-1])
    if np.any(sign * np.diff(phi[k:]) <= 0.0):
        raise ValueError("the block does not turn one way over the last revolution")
    t = np.asarray(result.t, dtype=float)
    target = -2.0 * math.pi
    t_start = float(np.interp(target, rel[k : k + 2], t[k : k + 2]))
    return k, t_start


def fourier_orders(
    phi: FloatArray, values: FloatArray, max_order: int = MAX_ORDER
) -> tuple[complex, np.ndarray]:
    """Mean and complex coefficients c_k (k = 1..max_order) of a signal over one revolution.

    Parameters
    ----------
    phi : ndarray
        Block angles, strictly monotonic, spanning at least 2 pi [rad].
    values : ndarray
        The signal at those angles [any unit].
    max_order : int
        Highest order returned.

    Returns
    -------
    mean : float
        F_0.
    coefficients : ndarray of complex
        c_k with F = F_0 + sum_k 2 Re(c_k exp(i k phi)), so a_k = 2 Re c_k, b_k = -2 Im c_k.
    """
    return fourier_orders_of(phi, [values], max_order)[0]


def fourier_orders_of(
    phi: FloatArray, signals: list[FloatArray], max_order: int = MAX_ORDER
) -> list[tuple[complex, np.ndarray]]:
    """:func:`fourier_orders` of several signals at the same angles (the resampling grid
    and the Fourier basis computed once; the same numbers as one at a time)."""
    order = np.argsort(phi)
    start = float(phi[-1]) - 2.0 * math.pi if phi[-1] > phi[0] else float(phi[-1])
    grid = start + 2.0 * math.pi * np.arange(POINTS) / POINTS
    k = np.arange(1, max_order + 1)
    basis = np.exp(-1j * np.outer(k, grid))  # absolute phase: measured from phi = 0
    out = []
    for values in signals:
        samples = CubicSpline(phi[order], values[order])(grid)
        # two real products, not complex @ real: that mixed product goes through a complex
        # BLAS call that takes ~20 ms on a busy machine instead of ~10 us (the same sums)
        coefficients = (np.dot(basis.real, samples) + 1j * np.dot(basis.imag, samples)) / POINTS
        out.append((float(np.mean(samples)), coefficients))
    return out


def shaking_orders(result: SimulationResult, max_order: int = MAX_ORDER) -> dict[str, Any]:
    """The ``shaking`` entry of summary.json: orders of the shaking force and moment.

    Returns
    -------
    dict
        ``complete`` False with a ``reason``, or: ``t_start``, ``t_end`` [s] of the last
        revolution, ``speed_mean`` and ``speed_variation`` (max - min) over it [rad/s],
        ``mean`` (``force_x``, ``force_z`` [N], ``moment`` [N m]), ``peak_force`` (largest
        |F| [N]) and ``peak_moment`` [N m], and ``orders``: one entry per order k of the
        block speed with ``crank_order`` (k / 2), the amplitudes ``force_x``, ``force_z``
        (of a_k cos + b_k sin) [N], ``forward`` and ``backward`` (radii of the circles
        turning with and against the block) [N] and ``moment`` [N m].
    """
    try:
        k0, t_start = last_revolution(result)
    except ValueError as exc:
        return {"complete": False, "reason": f"no complete revolution in the run ({exc})"}
    phi = np.asarray(result["phi_block"], dtype=float)[k0:]
    # the last revolution only (a rigid run's lazy columns: computed for it, not kept)
    fx, fz, mo = (
        np.asarray(column_part(result.columns, name, k0), dtype=float)
        for name in ("shaking_force_x", "shaking_force_z", "shaking_moment")
    )
    omega = np.asarray(result["omega_block"], dtype=float)[k0:]
    (mean_x, cx), (mean_z, cz), (mean_m, cm) = fourier_orders_of(phi, [fx, fz, mo], max_order)
    # exp(i k phi) turns with the block whichever way it turns: forward stays forward
    orders = [
        {
            "order": k + 1,
            "crank_order": (k + 1) / 2.0,
            "force_x": float(2.0 * abs(cx[k])),
            "force_z": float(2.0 * abs(cz[k])),
            "forward": float(abs(cx[k] + 1j * cz[k])),
            "backward": float(abs(cx[k] - 1j * cz[k])),
            "moment": float(2.0 * abs(cm[k])),
        }
        for k in range(max_order)
    ]
    return {
        "complete": True,
        "t_start": t_start,
        "t_end": float(result.t[-1]),
        "speed_mean": float(np.mean(omega)),
        "speed_variation": float(np.ptp(omega)),
        "mean": {"force_x": mean_x, "force_z": mean_z, "moment": mean_m},
        "peak_force": float(np.max(np.hypot(fx, fz))),
        "peak_moment": float(np.max(np.abs(mo))),
        "orders": orders,
    }
