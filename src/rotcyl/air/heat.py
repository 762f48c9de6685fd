"""Wall heat transfer of the chambers: Annand's correlation and a lumped wall.

Coefficient. ``[heat] model = "constant"`` keeps ``pneumatics.wall_heat_coefficient``.
``"annand"`` uses Annand's correlation for reciprocating machines (Annand, Proc. Instn
Mech. Engrs 177, 1963; one of the in-cylinder correlations PDSim offers), without its
radiation term (air, not flame)::

    Nu = h D / k = a Re^b,    Re = ρ Ū_p D / μ

with the bore D, the chamber air's density ρ and, by Sutherland's law
(:mod:`rotcyl.air.gap`), its viscosity μ(T) and conductivity k(T), and the mean piston
speed Ū_p = 2 S n = 4 r |ω| / π (stroke S = 4 r, two strokes per block revolution,
n = |ω|/2π). Annand gives a = 0.35 ... 0.8 (0.49 a common choice) and b = 0.7. The
engine at rest has Ū_p = 0, so h = 0 (no forced convection).

Wall. ``[heat] wall = "fixed"`` keeps ``pneumatics.wall_temperature``. ``"lumped"`` gives
each cylinder's wall one heat capacity C_w, exchanging heat with its chamber air and,
through the conductance G, with the ambient temperature T_a::

    C_w dT_w/dt = -Q̇_gas + G (T_a - T_w),    Q̇_gas = h A_wall (T_w - T)

At a constant gas temperature T and coefficient h the wall settles at
T_w = (G T_a + h A_wall T) / (G + h A_wall).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.air.gap import conductivity, viscosity
from rotcyl.arrays import FloatArray


def mean_piston_speed(crank_radius: float, omega: float) -> float:
    """Ū_p = 4 r |ω| / π [m/s] for crank radius [m] and block speed [rad/s]."""
    return 4.0 * crank_radius * abs(omega) / math.pi


def annand_coefficient(
    density: ArrayLike,
    temperature: ArrayLike,
    piston_speed: float,
    bore: float,
    a: float,
    b: float,
) -> FloatArray:
    """Annand's heat transfer coefficient h = a (k/D) Re^b [W/(m^2 K)].

    Parameters
    ----------
    density, temperature : array_like
        Chamber air density [kg/m^3] and temperature [K].
    piston_speed : float
        Mean piston speed Ū_p [m/s].
    bore : float
        Cylinder bore D [m].
    a, b : float
        Coefficients of Nu = a Re^b [-].
    """
    t = np.asarray(temperature, dtype=float)
    reynolds = np.asarray(density, dtype=float) * piston_speed * bore / viscosity(t)
    return a * conductivity(t) / bore * reynolds**b


def wall_rate(
    heat_to_gas: ArrayLike,
    wall_temperature: ArrayLike,
    ambient_temperature: float,
    heat_capacity: float,
    conductance: float,
) -> tuple[FloatArray, FloatArray]:
    """dT_w/dt of the lumped walls and the heat from the ambient into them.

    Parameters
    ----------
    heat_to_gas : array_like
        Q̇_gas, heat from each wall into its chamber air [W].
    wall_temperature : array_like
        T_w [K].
    ambient_temperature : float
        T_a [K].
    heat_capacity, conductance : float
        C_w [J/K] and G [W/K].

    Returns
    -------
    rate, heat_from_ambient : ndarray
        dT_w/dt [K/s] and G (T_a - T_w) [W].
    """
    q_amb = conductance * (ambient_temperature - np.asarray(wall_temperature, dtype=float))
    return (q_amb - np.asarray(heat_to_gas, dtype=float)) / heat_capacity, q_amb
