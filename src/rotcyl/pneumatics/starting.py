"""Static starting torque of the air against block angle, and the dead centres.

At rest each chamber's pressure is set by its open ports alone (see
:func:`static_torque`); the torque Q_pneu = (p1 - p2)·2rA·sin φ vanishes at the two dead
centres φ = 0, π whatever the pressures, which is why a start from there stalls.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from rotcyl.numeric import FloatArray
from rotcyl.parameters import EngineConfig
from rotcyl.pneumatics import chamber, flow, valve
from rotcyl.pneumatics.config import Pneumatics


def _steady_pressure(pn: Pneumatics, p_supply: float, f_s: float, f_e: float) -> float:
    """Chamber pressure at rest for given open fractions (flows balance) [Pa]."""
    p_a = pn.ambient_pressure
    if f_s > 0.0 and f_e == 0.0:
        return p_supply
    if f_e > 0.0 and f_s == 0.0:
        return p_a
    t_s = pn.supply_temperature

    def balance(p: float) -> float:
        inflow = flow.mass_flow(
            p_supply, t_s, p, t_s, f_s * pn.supply_conductance, pn.supply_critical_ratio
        )
        outflow = flow.mass_flow(
            p,
            t_s,
            p_a,
            pn.ambient_temperature,
            f_e * pn.exhaust_conductance,
            pn.exhaust_critical_ratio,
        )
        return float(inflow - outflow)

    return float(brentq(balance, p_a, p_supply, xtol=1e-9 * p_supply))


def static_torque(
    config: EngineConfig,
    pneumatics: Pneumatics,
    phi: ArrayLike,
    supply_pressure: float | None = None,
    closed: Literal["ambient", "isothermal"] = "ambient",
) -> dict[str, FloatArray]:
    """Static starting torque of the air against block angle.

    Each chamber is at the pressure its open ports give at rest: the supply pressure
    if only the supply port is open, ambient if only the exhaust is open, the pressure
    where the two ISO 6358 flows balance if both are (overlapping windows). A chamber
    with both ports shut holds

    * ``closed="ambient"``: ambient pressure (a stopped engine's trapped air has leaked
      away; the conservative choice), or
    * ``closed="isothermal"``: the pressure it had when its last port shut, changed
      isothermally with the volume since (the engine creeping forward by hand).

    The torque is Q_pneu = (p1 - p2) 2 r A sin φ; it vanishes at both dead centres
    φ = 0, π whatever the pressures, and wherever p1 = p2.

    Parameters
    ----------
    config : EngineConfig
        Geometry.
    pneumatics : Pneumatics
        Valve and supply.
    phi : array_like
        Block angles [rad].
    supply_pressure : float, optional
        Supply pressure [Pa]; default ``pneumatics.supply_pressure``.
    closed : {"ambient", "isothermal"}
        Pressure of a chamber with both ports shut (see above).

    Returns
    -------
    dict of ndarray
        ``phi`` [rad], ``torque`` [N m], ``p1``, ``p2`` [Pa].
    """
    pn = pneumatics
    p_s = pn.supply_pressure if supply_pressure is None else supply_pressure
    if not p_s > pn.ambient_pressure:
        raise ValueError(f"supply_pressure = {p_s!r} is invalid: allowed is > ambient_pressure")
    phi = np.atleast_1d(np.asarray(phi, dtype=float))
    geo = chamber.ChamberGeometry(
        config.geometry.bore, config.geometry.crank_radius, pn.dead_volume
    )
    volume, dvolume = geo.volumes(phi)
    f_s, f_e = valve.open_fractions(phi, pn)
    pressure = np.empty_like(volume)
    for i, tdc in enumerate(valve.TDC_ANGLES):
        for k in range(phi.size):
            if f_s[i, k] > 0.0 or f_e[i, k] > 0.0:
                pressure[i, k] = _steady_pressure(pn, p_s, float(f_s[i, k]), float(f_e[i, k]))
            elif closed == "ambient":
                pressure[i, k] = pn.ambient_pressure
            else:
                theta = phi[k] - tdc
                since_adm = (theta - pn.admission_end + 1e-9) % (2.0 * math.pi)
                since_exh = (theta - pn.exhaust_end + 1e-9) % (2.0 * math.pi)
                shut_at, p_shut = (
                    (pn.admission_end, p_s)
                    if since_adm < since_exh
                    else (pn.exhaust_end, pn.ambient_pressure)
                )
                v_shut = geo.volumes(float(shut_at + tdc))[0][i]
                pressure[i, k] = p_shut * v_shut / volume[i, k]
    torque = chamber.pneumatic_torque(pressure, dvolume, pn.ambient_pressure)
    return {"phi": phi, "torque": torque, "p1": pressure[0], "p2": pressure[1]}
