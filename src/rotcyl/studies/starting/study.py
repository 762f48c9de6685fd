"""Static starting torque of the air against block angle, and the dead centres.

At rest each chamber's pressure is set by its open ports alone (see
:func:`static_torque`); the torque Q_pneu = (p1 - p2)·2rA·sin φ vanishes at the two dead
centres φ = 0, π whatever the pressures, which is why a start from there stalls.

Longer than 400 lines: by a few lines; the static chamber pressures, the torque they give
and the no-start bands are one computation whose result (:class:`StartingTorque`) carries
its CSV, summary and figure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from rotcyl.air import chamber, flow, valve
from rotcyl.arrays import FloatArray
from rotcyl.config.air import Pneumatics
from rotcyl.config.parameters import EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.results import Saveable

if TYPE_CHECKING:
    import pandas
    from matplotlib.figure import Figure

#: Columns of ``starting_torque.csv``, in order, with their units.
CSV_COLUMNS: dict[str, str] = {
    "phi_deg": "deg",
    "phi_rad": "rad",
    "torque_nm": "N m",
    "load_at_rest_nm": "N m",
    "net_torque_nm": "N m",
    "starts": "-",
    "p1_pa": "Pa",
    "p2_pa": "Pa",
}

#: What a chamber with both ports shut holds (see :func:`static_torque`).
CLOSED_CHOICES = ("ambient", "isothermal")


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
        Geometry and the drive, ``[pneumatics]`` (valve and supply).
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

    Raises
    ------
    ConfigError
        When ``config`` has no ``[pneumatics]`` section.
    """
    pn = config.require_pneumatics("static_torque()")
    if pn.active_chambers != 2 or pn.exhaust_pressure is not None:
        raise ConfigError(
            "pneumatics.active_chambers/exhaust_pressure: static_torque() works on the "
            "double-acting engine discharging to the ambient; allowed is active_chambers = 2 "
            "without exhaust_pressure"
        )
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


@dataclass(frozen=True)
class StartingTorque(Saveable):
    """The static starting torque over one revolution: the result of ``rotcyl starting-torque``.

    Attributes
    ----------
    config : EngineConfig
        The resolved configuration (with ``[pneumatics]``).
    supply_pressure : float
        Absolute supply pressure [Pa].
    closed : {"ambient", "isothermal"}
        Pressure of a chamber with both ports shut (see :func:`static_torque`).
    phi : ndarray
        Block angles, uniform over [0, 2π), endpoint excluded [rad].
    torque : ndarray
        Static torque of the air on the block [N m].
    load_at_rest : ndarray
        Torque the air must beat at rest, V'(φ) - Q_mech(φ) [N m].
    p1, p2 : ndarray
        Chamber pressures at rest [Pa].
    bands : list of (float, float)
        Angle ranges of no start [rad] (:func:`start_bands`; a band through 2π ends
        beyond 2π).
    """

    config: EngineConfig = field(repr=False)
    supply_pressure: float
    closed: Literal["ambient", "isothermal"]
    phi: FloatArray = field(repr=False)
    torque: FloatArray = field(repr=False)
    load_at_rest: FloatArray = field(repr=False)
    p1: FloatArray = field(repr=False)
    p2: FloatArray = field(repr=False)
    bands: list[tuple[float, float]]

    # ------------------------------------------------------------------ the data

    @property
    def points(self) -> int:
        """Angles over the revolution."""
        return int(self.phi.size)

    @property
    def net_torque(self) -> FloatArray:
        """Air torque less the load at rest [N m]."""
        return self.torque - self.load_at_rest

    @property
    def starts(self) -> np.ndarray:
        """Whether the engine starts from rest at each angle (net torque > 0)."""
        return self.net_torque > 0.0

    @property
    def start_fraction(self) -> float:
        """Fraction of the angles the engine starts from [-]."""
        return float(np.mean(self.starts))

    @property
    def message(self) -> str:
        """The one line ``rotcyl starting-torque`` prints."""
        k_max = int(np.argmax(self.torque))
        band_text = ", ".join(f"{math.degrees(a):.1f}-{math.degrees(b):.1f}" for a, b in self.bands)
        return (
            f"static starting torque at {self.supply_pressure / 1e5:g} bar: "
            f"{self.torque[k_max]:.4g} N m peak at {math.degrees(self.phi[k_max]):.1f} deg; "
            f"starts under the load from {100 * self.start_fraction:.1f} % of the angles"
            + (f"; no start in [deg] {band_text}" if self.bands else "")
        )

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document."""
        pn = self.config.pneumatics
        assert pn is not None
        k_max, k_min = int(np.argmax(self.torque)), int(np.argmin(self.torque))
        return {
            "supply_pressure": self.supply_pressure,
            "ambient_pressure": pn.ambient_pressure,
            "closed_chamber": self.closed,
            "points": self.points,
            "dead_centres_deg": [0.0, 180.0],
            "max_torque": float(self.torque[k_max]),
            "max_torque_angle_deg": math.degrees(self.phi[k_max]),
            "min_torque": float(self.torque[k_min]),
            "min_torque_angle_deg": math.degrees(self.phi[k_min]),
            "mean_load_at_rest": float(np.mean(self.load_at_rest)),
            "start_fraction": self.start_fraction,
            "no_start_bands_deg": [[math.degrees(a), math.degrees(b)] for a, b in self.bands],
            "message": self.message,
        }

    # ------------------------------------------------------------------ the views

    def csv_text(self) -> str:
        """The ``starting_torque.csv`` text (:data:`CSV_COLUMNS`, one row per angle)."""
        net, starts = self.net_torque, self.starts
        rows = [",".join(CSV_COLUMNS)]
        for k in range(self.points):
            rows.append(
                f"{math.degrees(self.phi[k]):.6g},{self.phi[k]:.17g},{self.torque[k]:.17g},"
                f"{self.load_at_rest[k]:.17g},{net[k]:.17g},{int(starts[k])},"
                f"{self.p1[k]:.17g},{self.p2[k]:.17g}"
            )
        return "\n".join(rows) + "\n"

    def to_pandas(self) -> pandas.DataFrame:
        """The ``starting_torque.csv`` table as a DataFrame indexed by ``phi`` [rad].

        Columns: the CSV's others (``phi_deg`` [deg], ``torque_nm``, ...; ``starts`` as
        0/1); units in ``frame.attrs["units"]``. The values are the unrounded ones
        (the CSV rounds ``phi_deg`` to 6 digits).
        """
        import pandas as pd

        data = {
            "phi_deg": np.degrees(self.phi),
            "torque_nm": self.torque,
            "load_at_rest_nm": self.load_at_rest,
            "net_torque_nm": self.net_torque,
            "starts": self.starts.astype(int),
            "p1_pa": self.p1,
            "p2_pa": self.p2,
        }
        frame = pd.DataFrame(data, index=pd.Index(np.asarray(self.phi), name="phi"))
        units = {"phi": "rad", **{k: v for k, v in CSV_COLUMNS.items() if k != "phi_rad"}}
        frame.attrs["units"] = units
        return frame

    def plot(self) -> Figure:
        """The figure ``figures/starting_torque.png``: torque, load at rest, no-start zones."""
        from rotcyl.studies.starting.figures import plot_starting_torque

        return plot_starting_torque(
            self.phi, self.torque, self.load_at_rest, self.starts, self.supply_pressure
        )

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write ``starting_torque.csv``, ``summary.json`` and ``figures/starting_torque.png``
        into the existing ``folder``."""
        from rotcyl.output.writers import write_json, write_text_atomic

        folder = Path(folder)
        write_text_atomic(folder / "starting_torque.csv", self.csv_text())
        write_json(folder / "summary.json", self.summary)
        if figures:
            from rotcyl.output import plotting

            plotting.save(self.plot(), folder / "figures" / "starting_torque.png")


def starting_torque(
    config: EngineConfig,
    *,
    pressure: float | None = None,
    points: int = 721,
    closed: Literal["ambient", "isothermal"] = "ambient",
) -> StartingTorque:
    """The static starting torque against block angle, and where a start fails.

    The engine starts from rest at angle φ when the air's static torque beats the load
    there: Q_pneu(φ) + Q_mech(φ) - V'(φ) > 0 (at rest the damping is zero; Q_mech holds
    the constant load torques reflected to the block, V' gravity). With ``[friction]`` the
    load at rest adds the breakaway friction torque
    (:func:`rotcyl.loads.friction.breakaway_torque`), which widens the no-start bands.

    Parameters
    ----------
    config : EngineConfig
        A config with ``[pneumatics]`` (any ``simulation.model``: no dynamics).
    pressure : float, optional
        Absolute supply pressure [Pa]; default ``pneumatics.supply_pressure``.
    points : int
        Angles over one revolution (uniform, endpoint excluded), 8 to 100000.
    closed : {"ambient", "isothermal"}
        Pressure of a chamber with both ports shut (see :func:`static_torque`).

    Returns
    -------
    StartingTorque
        The torque, the load at rest and the no-start bands.

    Raises
    ------
    ConfigError
        Without ``[pneumatics]``, or ``pressure`` not above the ambient pressure,
        ``points`` out of range, ``closed`` not one of the choices.
    """
    from rotcyl.rigid.numeric import RigidModel

    pn = config.pneumatics
    if pn is None:
        raise ConfigError(
            "starting torque: the config has no [pneumatics] section; allowed is a config "
            "with [pneumatics]"
        )
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)):
        raise ConfigError(f"points = {points!r} is invalid: allowed is an integer 8 to 100000")
    if not 8 <= points <= 100000:
        raise ConfigError(f"points = {points!r} is invalid: allowed is 8 to 100000")
    if closed not in CLOSED_CHOICES:
        raise ConfigError(f"closed = {closed!r} is invalid: allowed are 'ambient', 'isothermal'")
    p_s = pn.supply_pressure if pressure is None else float(pressure)
    if not p_s > pn.ambient_pressure:
        raise ConfigError(
            f"pressure = {p_s:g} is invalid: allowed is an absolute supply pressure above "
            f"pneumatics.ambient_pressure = {pn.ambient_pressure:g} Pa"
        )
    phi = np.linspace(0.0, 2.0 * math.pi, int(points), endpoint=False)
    st = static_torque(config, phi, supply_pressure=p_s, closed=closed)
    terms = RigidModel(config).terms(phi)
    resisting = terms.dV - terms.Q  # torque the air must beat at rest [N m]
    if config.friction.any:  # and the static friction at rest, gas force and seals included
        from rotcyl.loads import AppliedLoads
        from rotcyl.loads.friction import FrictionLaw, breakaway_torque

        gas = AppliedLoads(
            axial_piston=-(st["p1"] - st["p2"]) * math.pi * config.geometry.bore**2 / 4
        )
        gauge = (st["p1"] - pn.ambient_pressure, st["p2"] - pn.ambient_pressure)
        resisting = resisting + breakaway_torque(FrictionLaw(config), phi, gas, gauge)
    bands = start_bands(phi, st["torque"] - resisting > 0.0)
    return StartingTorque(
        config=config,
        supply_pressure=p_s,
        closed=closed,
        phi=phi,
        torque=st["torque"],
        load_at_rest=resisting,
        p1=st["p1"],
        p2=st["p2"],
        bands=bands,
    )
