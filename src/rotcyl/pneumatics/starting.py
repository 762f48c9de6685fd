"""Static starting torque of the air against block angle, and the dead centres.

At rest each chamber's pressure is set by its open ports alone (see
:func:`static_torque`); the torque Q_pneu = (p1 - p2)·2rA·sin φ vanishes at the two dead
centres φ = 0, π whatever the pressures, which is why a start from there stalls.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from rotcyl.numeric import FloatArray
from rotcyl.parameters import ConfigError, EngineConfig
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


def start_bands(phi: FloatArray, starts: FloatArray) -> list[tuple[float, float]]:
    """Angle ranges [rad] of one revolution where ``starts`` is False (no start).

    ``phi`` is a uniform grid over [0, 2π) and ``starts`` a boolean per angle; a band
    that wraps through 2π is returned as (start, end) with end > 2π.
    """
    n = phi.size
    blocked = ~np.asarray(starts, dtype=bool)
    if not blocked.any():
        return []
    if blocked.all():
        return [(0.0, 2.0 * math.pi)]
    step = 2.0 * math.pi / n
    first = int(np.argmax(~blocked))  # begin scanning at a starting angle, so no band is cut
    bands, begin = [], None
    for j in range(first, first + n + 1):
        k = j % n
        if blocked[k] and begin is None:
            begin = j
        elif not blocked[k] and begin is not None:
            bands.append((phi[begin % n] + step * (begin // n) * n, phi[k] + step * (j // n) * n))
            begin = None
    return [(float(a), float(b)) for a, b in bands]


def write_starting_torque(
    config: EngineConfig,
    folder: Path,
    pressure: float | None = None,
    points: int = 721,
    closed: Literal["ambient", "isothermal"] = "ambient",
) -> dict[str, Any]:
    """``rotcyl starting-torque``: the static torque against angle and where a start fails.

    The engine starts from rest at angle φ when the air's static torque beats the load
    there: Q_pneu(φ) + Q_mech(φ) - V'(φ) > 0 (at rest the damping is zero; Q_mech holds
    the constant load torques reflected to the block, V' gravity).

    Parameters
    ----------
    config : EngineConfig
        A config with ``[pneumatics]``.
    folder : Path
        Output folder: ``starting_torque.csv``, ``summary.json``,
        ``figures/starting_torque.png``.
    pressure : float, optional
        Absolute supply pressure [Pa]; default ``pneumatics.supply_pressure``.
    points : int
        Angles over one revolution (uniform, endpoint excluded).
    closed : {"ambient", "isothermal"}
        Pressure of a chamber with both ports shut (see :func:`static_torque`).

    Returns
    -------
    dict
        The summary, with a one-line ``message``.

    Raises
    ------
    ConfigError
        When ``pressure`` is not above the ambient pressure.
    """
    from rotcyl import plotting
    from rotcyl.numeric import RigidModel
    from rotcyl.results import write_json, write_text_atomic

    pn = config.pneumatics
    assert pn is not None
    p_s = pn.supply_pressure if pressure is None else float(pressure)
    if not p_s > pn.ambient_pressure:
        raise ConfigError(
            f"--pressure {p_s:g} is invalid: allowed is an absolute supply pressure above "
            f"pneumatics.ambient_pressure = {pn.ambient_pressure:g} Pa"
        )
    phi = np.linspace(0.0, 2.0 * math.pi, points, endpoint=False)
    st = static_torque(config, pn, phi, supply_pressure=p_s, closed=closed)
    terms = RigidModel(config).terms(phi)
    resisting = terms.dV - terms.Q  # torque the air must beat at rest [N m]
    net = st["torque"] - resisting
    starts = net > 0.0
    bands = start_bands(phi, starts)
    rows = ["phi_deg,phi_rad,torque_nm,load_at_rest_nm,net_torque_nm,starts,p1_pa,p2_pa"]
    for k in range(phi.size):
        rows.append(
            f"{math.degrees(phi[k]):.6g},{phi[k]:.17g},{st['torque'][k]:.17g},"
            f"{resisting[k]:.17g},{net[k]:.17g},{int(starts[k])},"
            f"{st['p1'][k]:.17g},{st['p2'][k]:.17g}"
        )
    write_text_atomic(folder / "starting_torque.csv", "\n".join(rows) + "\n")
    k_max, k_min = int(np.argmax(st["torque"])), int(np.argmin(st["torque"]))
    fraction = float(np.mean(starts))
    band_text = ", ".join(f"{math.degrees(a):.1f}-{math.degrees(b):.1f}" for a, b in bands)
    message = (
        f"static starting torque at {p_s / 1e5:g} bar: {st['torque'][k_max]:.4g} N m peak at "
        f"{math.degrees(phi[k_max]):.1f} deg; starts under the load from "
        f"{100 * fraction:.1f} % of the angles"
        + (f"; no start in [deg] {band_text}" if bands else "")
    )
    doc = {
        "supply_pressure": p_s,
        "ambient_pressure": pn.ambient_pressure,
        "closed_chamber": closed,
        "points": points,
        "dead_centres_deg": [0.0, 180.0],
        "max_torque": float(st["torque"][k_max]),
        "max_torque_angle_deg": math.degrees(phi[k_max]),
        "min_torque": float(st["torque"][k_min]),
        "min_torque_angle_deg": math.degrees(phi[k_min]),
        "mean_load_at_rest": float(np.mean(resisting)),
        "start_fraction": fraction,
        "no_start_bands_deg": [[math.degrees(a), math.degrees(b)] for a, b in bands],
        "message": message,
    }
    write_json(folder / "summary.json", doc)
    fig = plotting.plot_starting_torque(phi, st["torque"], resisting, starts, p_s)
    plotting.save(fig, folder / "figures" / "starting_torque.png")
    return doc
