"""ISO 6358 mass flow through a pneumatic path, with a C¹ laminar region and reverse flow.

ISO 6358-1:2013 describes a component by its sonic conductance C [m^3/(s Pa)] and its
critical pressure ratio b [-]. With the upstream state (p_u, T_u) and the downstream
pressure p_d, r = p_d / p_u and the ISO 8778 reference T0 = 293.15 K,
ρ0 = 1.185 kg/m^3::

    ṁ = C ρ0 p_u sqrt(T0 / T_u) ψ(r)

    ψ(r) = 1                                   r <= b          (choked)
    ψ(r) = sqrt(1 - ((r - b)/(1 - b))^2)       b < r <= r_l    (subsonic ellipse)
    ψ(r) = a y + c y^3,  y = (1 - r)/(1 - b)   r_l < r <= 1    (laminar)

The ellipse has an infinite slope at r → 1 (ṁ ∝ sqrt(Δp)), so an ODE driven by it is
not Lipschitz at Δp = 0. Like ISO 6358-1:2013 we replace it above r_l = 0.999 by a
function that vanishes linearly in Δp. ISO uses a straight line (continuous, with a
kink at r_l); rotcyl uses the odd cubic a y + c y^3 whose value *and slope* match the
ellipse at r_l, so ψ is C¹ on [0, 1]. With y_l = (1 - r_l)/(1 - b) and
ψ_l = sqrt(y_l (2 - y_l)) the coefficients are::

    c = -1 / (2 ψ_l y_l^2),     a = ψ_l / y_l - c y_l^2      (a > 0, c < 0)

and dψ/dy = a + 3 c y^2 >= ψ'(y_l) > 0 on the whole laminar interval: the flow grows
monotonically with Δp.

Reverse flow: the upstream side is whichever pressure is higher, so
``mass_flow(p1, T1, p2, T2) == -mass_flow(p2, T2, p1, T1)`` exactly. Near Δp = 0,
ṁ ≈ C ρ0 sqrt(T0/T_u) a Δp / (1 - b): continuous through zero, with a derivative of
one sign; the derivative is continuous too when both sides have the same temperature
(otherwise it jumps by sqrt(T1/T2)).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray

#: ISO 8778 standard reference atmosphere: temperature [K].
T_REF = 293.15
#: ISO 8778 standard reference atmosphere: pressure [Pa].
P_REF = 1.0e5
#: ISO 8778 standard reference atmosphere: air density (65 % relative humidity) [kg/m^3].
RHO_REF = 1.185
#: Pressure ratio above which the flow is laminar (ISO 6358-1:2013) [-].
LAMINAR_RATIO = 0.999


def laminar_coefficients(
    critical_ratio: ArrayLike, laminar_ratio: float = LAMINAR_RATIO
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Coefficients of the laminar cubic ψ = a y + c y^3.

    Parameters
    ----------
    critical_ratio : array_like
        Critical pressure ratio b, with b < laminar_ratio [-].
    laminar_ratio : float
        Pressure ratio r_l where the laminar region begins [-].

    Returns
    -------
    a, c, y_l : ndarray
        Linear and cubic coefficients [-] and the laminar boundary in y [-].
    """
    b = np.asarray(critical_ratio, dtype=float)
    if np.any(b >= laminar_ratio):
        raise ValueError(f"critical ratio b must be below the laminar ratio {laminar_ratio}")
    y_l = (1.0 - laminar_ratio) / (1.0 - b)
    psi_l = np.sqrt(y_l * (2.0 - y_l))
    c = -1.0 / (2.0 * psi_l * y_l**2)
    a = psi_l / y_l - c * y_l**2
    return a, c, y_l


def flow_function(
    pressure_ratio: ArrayLike, critical_ratio: ArrayLike, laminar_ratio: float = LAMINAR_RATIO
) -> FloatArray:
    """ISO 6358 flow function ψ(r) for 0 <= r <= 1, with the C¹ laminar region.

    Parameters
    ----------
    pressure_ratio : array_like
        Downstream / upstream absolute pressure r, in [0, 1] [-].
    critical_ratio : array_like
        Critical pressure ratio b [-].
    laminar_ratio : float
        Start of the laminar region r_l [-].

    Returns
    -------
    ndarray
        ψ in [0, 1] [-].
    """
    r = np.asarray(pressure_ratio, dtype=float)
    b = np.asarray(critical_ratio, dtype=float)
    return _psi(r, b, *laminar_coefficients(b, laminar_ratio))


def _psi(r: FloatArray, b: FloatArray, a: FloatArray, c: FloatArray, y_l: FloatArray) -> FloatArray:
    y = np.minimum(np.maximum((1.0 - r) / (1.0 - b), 0.0), 1.0)
    ellipse = np.sqrt(y * (2.0 - y))
    laminar = (a + c * y * y) * y
    return np.where(y < y_l, laminar, ellipse)


def mass_flow(
    p_from: ArrayLike,
    t_from: ArrayLike,
    p_to: ArrayLike,
    t_to: ArrayLike,
    conductance: ArrayLike,
    critical_ratio: ArrayLike,
    laminar_ratio: float = LAMINAR_RATIO,
    coefficients: tuple[FloatArray, FloatArray, FloatArray] | None = None,
) -> FloatArray:
    """Signed ISO 6358 mass flow from one side of a path to the other.

    Parameters
    ----------
    p_from, t_from : array_like
        Pressure [Pa] (absolute) and temperature [K] on the "from" side.
    p_to, t_to : array_like
        Pressure [Pa] and temperature [K] on the "to" side.
    conductance : array_like
        Sonic conductance C of the (partly) open path [m^3/(s Pa)]; 0 is closed.
    critical_ratio : array_like
        Critical pressure ratio b [-].
    laminar_ratio : float
        Start of the laminar region r_l [-].
    coefficients : tuple of ndarray, optional
        ``laminar_coefficients(critical_ratio, laminar_ratio)``, precomputed (speed).

    Returns
    -------
    ndarray
        Mass flow [kg/s], positive from "from" to "to"; negative for reverse flow.
    """
    p1, t1, p2, t2, cond, b = np.broadcast_arrays(
        *(
            np.asarray(v, dtype=float)
            for v in (p_from, t_from, p_to, t_to, conductance, critical_ratio)
        )
    )
    forward = p1 >= p2
    p_up = np.where(forward, p1, p2)
    t_up = np.where(forward, t1, t2)
    p_dn = np.where(forward, p2, p1)
    ratio = np.divide(p_dn, p_up, out=np.ones_like(p_up), where=p_up > 0.0)
    if coefficients is None:
        coefficients = laminar_coefficients(b, laminar_ratio)
    psi = _psi(ratio, b, *coefficients)
    magnitude = cond * RHO_REF * p_up * np.sqrt(T_REF / t_up) * psi
    return np.where(forward, magnitude, -magnitude)
