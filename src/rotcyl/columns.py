"""Unit and meaning of every time-series column any rotcyl model writes.

One table serves the result objects (``SimulationResult.units``), the column document of
every output folder and the figures' axis labels. Angles are in radians, everything in SI.
Frames and signs are those of ``docs/conventions.md``: forces are "BY the named neighbour
ON the named body", in the ground frame (x, z) unless they are guide loads, which are in
the block frame (u, w).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType


@dataclass(frozen=True)
class Column:
    """What one column holds.

    Attributes
    ----------
    unit : str
        SI unit (``"-"`` for a dimensionless fraction).
    quantity : str
        Physical quantity, shared by columns that share a scale (e.g. ``"energy"``).
    meaning : str
        One line: what the column is, with its sign convention.
    """

    unit: str
    quantity: str
    meaning: str

    def to_dict(self) -> dict[str, str]:
        """``{"unit", "quantity", "meaning"}``."""
        return {"unit": self.unit, "quantity": self.quantity, "meaning": self.meaning}


def _c(unit: str, quantity: str, meaning: str) -> Column:
    return Column(unit, quantity, meaning)


_ANGLE = "angle"
_SPEED = "angular velocity"
_ENERGY = "energy"
_FORCE = "force"
_TORQUE = "torque"

#: The columns of fixed name.
COLUMNS: Mapping[str, Column] = MappingProxyType(
    {
        "t": _c("s", "time", "time from the start of the run"),
        "phi_block": _c("rad", _ANGLE, "block angle phi, 0 = top dead centre of cylinder 1"),
        "omega_block": _c("rad/s", _SPEED, "block speed phi'"),
        "alpha_block": _c("rad/s^2", "angular acceleration", "block acceleration phi''"),
        "phi_crank": _c("rad", _ANGLE, "crankshaft angle (2 phi in the rigid Tusi couple)"),
        "omega_crank": _c("rad/s", _SPEED, "crankshaft speed"),
        "omega_out1": _c("rad/s", _SPEED, "output shaft 1 speed (behind the gearbox)"),
        "omega_out2": _c("rad/s", _SPEED, "output shaft 2 speed (on the block shaft)"),
        "piston_s": _c("m", "position", "stroke coordinate of the piston unit along u"),
        "piston_x": _c("m", "position", "piston-unit centre of mass, ground x"),
        "piston_z": _c("m", "position", "piston-unit centre of mass, ground z"),
        "piston_vx": _c("m/s", "velocity", "piston-unit centre-of-mass velocity, ground x"),
        "piston_vz": _c("m/s", "velocity", "piston-unit centre-of-mass velocity, ground z"),
        "piston_sdot": _c("m/s", "velocity", "sliding speed of the piston unit in the block"),
        "stone_s": _c("m", "position", "rod stone's stroke coordinate s = 2 r cos phi"),
        "energy_kinetic": _c("J", _ENERGY, "kinetic energy of all bodies"),
        "energy_potential": _c("J", _ENERGY, "potential energy (gravity, and springs)"),
        "energy_dissipated": _c("J", _ENERGY, "energy dissipated since t = 0"),
        "work_external": _c("J", _ENERGY, "work of loads and drive on the system since t = 0"),
        "energy_elastic": _c("J", _ENERGY, "energy stored in the springs"),
        "reduced_inertia": _c("kg m^2", "inertia", "reduced inertia J(phi) on the block"),
        # elastic model
        "theta_out1": _c("rad", _ANGLE, "output shaft 1 angle"),
        "theta_out2": _c("rad", _ANGLE, "output shaft 2 angle"),
        "rod_deflection": _c("m", "position", "rod stretch x - s, positive when stretched"),
        "rod_force": _c("N", _FORCE, "rod tension, positive when stretched"),
        "twist_out1_shaft": _c("rad", _ANGLE, "twist theta1 - i_g phi of output shaft 1"),
        "twist_out2_shaft": _c("rad", _ANGLE, "twist theta2 - phi of output shaft 2"),
        "torque_out1_shaft": _c("N m", _TORQUE, "torque BY the gearbox side ON output shaft 1"),
        "torque_out2_shaft": _c("N m", _TORQUE, "torque BY the block shaft ON output shaft 2"),
        "force_pneumatic": _c("N", _FORCE, "air force (p2 - p1) A on the piston unit along u"),
        # multibody reactions
        "force_O_x": _c("N", _FORCE, "force BY the ground ON the block at bearing O, x"),
        "force_O_z": _c("N", _FORCE, "force BY the ground ON the block at bearing O, z"),
        "force_E_x": _c("N", _FORCE, "force BY the ground ON the crank at E, x (0: removed)"),
        "force_E_z": _c("N", _FORCE, "force BY the ground ON the crank at bearing E, z"),
        "force_pinA_x": _c("N", _FORCE, "force BY the crank ON the piston unit at pin A, x"),
        "force_pinA_z": _c("N", _FORCE, "force BY the crank ON the piston unit at pin A, z"),
        "force_pinB_x": _c("N", _FORCE, "force BY the crank ON the stone at pin B, x"),
        "force_pinB_z": _c("N", _FORCE, "force BY the crank ON the stone at pin B, z"),
        "guide_piston_normal": _c("N", _FORCE, "guide force BY the block ON the piston unit, w"),
        "guide_piston_moment": _c("N m", _TORQUE, "guide couple BY the block ON the piston unit"),
        "guide_stone_normal": _c("N", _FORCE, "groove force BY the block ON the stone, along u"),
        "guide_stone_moment": _c("N m", _TORQUE, "groove couple BY the block ON the stone"),
        # compressed-air drive
        "torque_pneumatic": _c(
            "N m", _TORQUE, "air torque on the block, sum (p_i - p_a) dV_i/dphi"
        ),
        "torque_hold": _c("N m", _TORQUE, "torque of the brake holding the block at the start"),
        "p_supply": _c("Pa", "pressure", "absolute pressure at the valve inlet"),
        "T_supply": _c("K", "temperature", "temperature of the air at the valve inlet"),
        "mass_supply": _c("kg", "mass", "air drawn from the supply since t = 0"),
        "mass_exhaust": _c("kg", "mass", "air discharged to ambient since t = 0"),
        "p_tank": _c("Pa", "pressure", "absolute tank pressure"),
        "T_tank": _c("K", "temperature", "tank air temperature"),
        "m_tank": _c("kg", "mass", "air mass in the tank"),
        "internal_energy_tank": _c("J", _ENERGY, "internal energy of the tank air"),
    }
)

#: Columns of each chamber i = 1, 2: (prefix, unit, quantity, meaning).
_CHAMBER = (
    ("p", "Pa", "pressure", "absolute pressure in chamber {i}"),
    ("T", "K", "temperature", "air temperature in chamber {i}"),
    ("V", "m^3", "volume", "volume of chamber {i} (dead volume included)"),
    ("m", "kg", "mass", "air mass in chamber {i}"),
    ("mdot_supply", "kg/s", "mass flow", "flow from the supply into chamber {i}"),
    ("mdot_exhaust", "kg/s", "mass flow", "flow from chamber {i} to the exhaust"),
    ("valve_supply", "-", "fraction", "open fraction of chamber {i}'s supply port"),
    ("valve_exhaust", "-", "fraction", "open fraction of chamber {i}'s exhaust port"),
    ("work_indicated", "J", _ENERGY, "indicated work of chamber {i} since t = 0"),
    ("enthalpy_in", "J", _ENERGY, "net enthalpy flowing into chamber {i} since t = 0"),
    ("heat_wall", "J", _ENERGY, "heat from the wall into chamber {i} since t = 0"),
    ("internal_energy", "J", _ENERGY, "internal energy of the air in chamber {i}"),
)

_NUMBERED = re.compile(r"^(?P<prefix>[A-Za-z_]+?)(?P<i>[12])$")


def column_info(name: str) -> Column | None:
    """The :class:`Column` of ``name``, or None for a column rotcyl does not know."""
    if name in COLUMNS:
        return COLUMNS[name]
    match = _NUMBERED.match(name)
    if match:
        for prefix, unit, quantity, meaning in _CHAMBER:
            if match["prefix"] == prefix:
                return Column(unit, quantity, meaning.format(i=match["i"]))
    return None


def unit_of(name: str) -> str:
    """The unit of column ``name`` (``""`` for an unknown one)."""
    info = column_info(name)
    return info.unit if info is not None else ""


def columns_document(names: Iterable[str]) -> dict[str, dict[str, str]]:
    """``{name: {"unit", "quantity", "meaning"}}`` for each of ``names``.

    Raises
    ------
    KeyError
        For a column without an entry here (every column a model writes must have one).
    """
    out: dict[str, dict[str, str]] = {}
    for name in names:
        info = column_info(name)
        if info is None:
            raise KeyError(f"column {name!r} has no unit and meaning in rotcyl.columns")
        out[name] = info.to_dict()
    return out
