"""Unit and meaning of every time-series column any rotcyl model writes.

One table serves the result objects (``SimulationResult.units``), the column document of
every output folder and the figures' axis labels. Angles are in radians, everything in SI.
Frames and signs are those of ``docs/conventions.md``: forces are "BY the named neighbour
ON the named body", in the ground frame (x, z) unless they are guide loads, which are in
the block frame (u, w).

Longer than 400 lines: it is one lookup table (``unit_of``, the manifests' column
documents and the report pages all read it), most of it one line per column; split by
model or file, a column written by several models would need its entry in several places.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from rotcyl.columns_system import RANGE_COLUMNS, SYSTEM_COLUMNS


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
_STRESS = "stress"
_FACTOR = "safety factor"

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
        "force_E_x": _c("N", _FORCE, "force BY the ground ON the crank at E, x (the split load)"),
        "force_E_z": _c("N", _FORCE, "force BY the ground ON the crank at bearing E, z"),
        "force_pinA_x": _c("N", _FORCE, "force BY the crank ON the piston unit at pin A, x"),
        "force_pinA_z": _c("N", _FORCE, "force BY the crank ON the piston unit at pin A, z"),
        "force_pinB_x": _c("N", _FORCE, "force BY the crank ON the stone at pin B, x"),
        "force_pinB_z": _c("N", _FORCE, "force BY the crank ON the stone at pin B, z"),
        "guide_piston_normal": _c("N", _FORCE, "guide force BY the block ON the piston unit, w"),
        "guide_piston_moment": _c("N m", _TORQUE, "guide couple BY the block ON the piston unit"),
        "guide_stone_normal": _c("N", _FORCE, "groove force BY the block ON the stone, along u"),
        "guide_stone_moment": _c("N m", _TORQUE, "groove couple BY the block ON the stone"),
        # shaking loads (every model; rotcyl.rigid.shaking): BY the frame ON the engine
        "shaking_force_x": _c(
            "N", _FORCE, "shaking force: sum of the forces BY the frame ON the engine, x"
        ),
        "shaking_force_z": _c(
            "N", _FORCE, "shaking force: sum of the forces BY the frame ON the engine, z"
        ),
        "shaking_moment": _c(
            "N m", _TORQUE, "moment about O (+phi) of all BY the frame ON the engine"
        ),
        # friction (rotcyl.loads.friction) and the compliant bearings (mbs-compliant)
        "power_loss_block_bearing": _c("W", "power", "friction loss of the block bearing at O"),
        "power_loss_crank_bearing": _c("W", "power", "friction loss of the crank bearing at E"),
        "power_loss_pins": _c("W", "power", "friction loss of both crank pins in their stones"),
        "power_loss_guides": _c("W", "power", "friction loss of the piston unit and stone guides"),
        "power_loss_piston_seals": _c("W", "power", "friction loss of both piston seals"),
        "power_loss_valve_plate": _c("W", "power", "loss of the valve plate's drag torque"),
        "power_loss_gearbox": _c("W", "power", "mesh loss of the output-1 gear"),
        "power_loss_drag": _c("W", "power", "loss of the other drag torque on the block"),
        "bearing_shift": _c("m", "position", "radial (x) shift of the block centre in its bearing"),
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
        # the air path ([leakage], [lines], [heat]; rotcyl.air.path)
        "mdot_leak_chambers": _c("kg/s", "mass flow", "leak flow from chamber 1 to chamber 2"),
        "mdot_leak_plate_supply": _c(
            "kg/s", "mass flow", "leak flow across the valve plate, valve inlet to exhaust"
        ),
        "p_exhaust": _c("Pa", "pressure", "absolute pressure at the exhaust ports (exhaust line)"),
        "p_valve_inlet": _c("Pa", "pressure", "absolute pressure at the valve inlet (supply line)"),
        "T_valve_inlet": _c("K", "temperature", "air temperature at the valve inlet"),
        "mdot_muffler": _c("kg/s", "mass flow", "flow from the exhaust line to ambient"),
        "mdot_regulator": _c("kg/s", "mass flow", "flow from the regulator into the supply line"),
        "p_regulator": _c("Pa", "pressure", "regulator outlet pressure, set point less droop"),
        "m_exhaust_line": _c("kg", "mass", "air mass in the exhaust line"),
        "T_exhaust_line": _c("K", "temperature", "air temperature in the exhaust line"),
        "m_supply_line": _c("kg", "mass", "air mass in the supply line"),
        "T_supply_line": _c("K", "temperature", "air temperature in the supply line"),
        "internal_energy_lines": _c("J", _ENERGY, "internal energy of the air in both lines"),
        "mass_leak": _c("kg", "mass", "net leakage out of both chambers since t = 0"),
        "mass_from_supply": _c("kg", "mass", "air drawn from the supply or regulator since t = 0"),
        "mass_to_ambient": _c("kg", "mass", "air discharged to ambient (all paths) since t = 0"),
        "enthalpy_from_supply": _c("J", _ENERGY, "enthalpy drawn from the supply since t = 0"),
        "enthalpy_to_ambient": _c("J", _ENERGY, "enthalpy discharged to ambient since t = 0"),
        "heat_wall_ambient": _c("J", _ENERGY, "heat from the ambient into both walls since t = 0"),
        # load laws, vehicle and control (rotcyl.columns_system)
        **{name: _c(*entry) for name, entry in SYSTEM_COLUMNS.items()},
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
    ("mdot_leak_piston", "kg/s", "mass flow", "leak flow from chamber {i} past its piston"),
    ("mdot_leak_plate", "kg/s", "mass flow", "leak flow from chamber {i} across the plate"),
    ("T_wall", "K", "temperature", "wall temperature of cylinder {i}"),
    ("heat_coefficient", "W/(m^2 K)", "heat transfer coefficient", "wall heat coefficient, {i}"),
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


# --------------------------------------------------------------------------- study tables

_RPM = _c("rpm", "rotational speed", "block speed in revolutions per minute")

#: The columns of each study's CSV file, by file name (time series files use the table
#: above: ``timeseries.csv``, ``timeseries_rigid.csv``, ``timeseries_mbs.csv``).
STUDY_COLUMNS: Mapping[str, Mapping[str, Column]] = MappingProxyType(
    {
        "state_space.csv": {  # rotcyl.export.state_space
            "matrix": _c("-", "text", "A, B, C or D of z' = A z + B u, y = C z + D u"),
            "row": _c("-", "text", "the entry's state (A, B) or output (C, D)"),
            "column": _c("-", "text", "the entry's state (A, C) or input (B, D)"),
            "value": _c("SI", "matrix entry", "the entry, in row unit per column unit (per s for A, B)"),
            "row_unit": _c("-", "text", "unit of the row's quantity"),
            "column_unit": _c("-", "text", "unit of the column's quantity"),
        },
        "eigenvalues.csv": {  # rotcyl.export.state_space
            "number": _c("-", "count", "1, 2, ... by increasing magnitude"),
            "real": _c("1/s", "rate", "real part of the eigenvalue of A"),
            "imag": _c("1/s", "rate", "imaginary part of the eigenvalue of A"),
            "frequency_hz": _c("Hz", "frequency", "|lambda| / 2 pi"),
            "damping_ratio": _c("-", "fraction", "-Re lambda / |lambda|"),
        },
        "map.csv": {
            "speed_rad_s": _c("rad/s", _SPEED, "prescribed block speed of the point"),
            "speed_rpm": _RPM,
            "supply_pressure_pa": _c("Pa", "pressure", "absolute supply pressure of the point"),
            "status": _c("-", "status", "ok, not_converged or failed"),
            "cycles": _c("-", "count", "revolutions integrated"),
            "cyclic_change": _c("-", "fraction", "relative change over the last revolution"),
            "mean_torque_nm": _c("N m", _TORQUE, "mean shaft torque over a revolution"),
            "shaft_power_w": _c("W", "power", "mean shaft power"),
            "indicated_work_j": _c("J", _ENERGY, "indicated work of both chambers per revolution"),
            "shaft_work_j": _c("J", _ENERGY, "shaft work per revolution"),
            "air_mass_per_cycle_kg": _c("kg", "mass", "air drawn per revolution"),
            "free_air_consumption_nl_min": _c(
                "NL/min", "volume flow", "air use in normal litres per minute"
            ),
            "exergy_efficiency": _c("-", "fraction", "shaft work / flow exergy of the air used"),
            "isothermal_efficiency": _c(
                "-", "fraction", "shaft work / (m R T_a ln(p_s/p_a)) of the air used"
            ),
            "mechanical_efficiency": _c(
                "-", "fraction", "shaft work / indicated work (dampers and friction)"
            ),
            "energy_balance_residual": _c("-", "fraction", "mechanical energy balance, relative"),
            "mass_balance_residual": _c("-", "fraction", "air mass balance, relative"),
            "air_energy_residual": _c("-", "fraction", "chambers' first law, relative"),
            "efficiency_reason": _c("-", "text", "why the efficiencies are empty, if they are"),
            "reason": _c("-", "text", "why a point failed or did not converge"),
        },
        "turning_moment.csv": {
            "phi": _c("rad", _ANGLE, "block angle over one revolution"),
            "net_torque": _c("N m", _TORQUE, "net torque on the block at the operating point"),
            "fluctuation_energy": _c("J", _ENERGY, "integral of the net torque from the start"),
            "pneumatic_torque": _c("N m", _TORQUE, "air torque on the block"),
        },
        "tank.csv": {
            "t": _c("s", "time", "time from the start of the tank run"),
            "p_tank": _c("Pa", "pressure", "absolute tank pressure"),
            "T_tank": _c("K", "temperature", "tank air temperature"),
            "m_tank": _c("kg", "mass", "air mass in the tank"),
            "p_supply": _c("Pa", "pressure", "regulator outlet pressure"),
            "T_supply": _c("K", "temperature", "regulator outlet temperature"),
            "speed": _c("rad/s", _SPEED, "running block speed"),
            "power": _c("W", "power", "shaft power"),
            "mass_flow": _c("kg/s", "mass flow", "air flow drawn from the tank"),
        },
        "starting_torque.csv": {
            "phi_deg": _c("deg", _ANGLE, "block angle"),
            "phi_rad": _c("rad", _ANGLE, "block angle"),
            "torque_nm": _c("N m", _TORQUE, "static air torque on the block"),
            "load_at_rest_nm": _c("N m", _TORQUE, "load torque at rest, reflected to the block"),
            "net_torque_nm": _c("N m", _TORQUE, "air torque plus load at rest"),
            "starts": _c("-", "flag", "1 where the engine starts from rest"),
            "p1_pa": _c("Pa", "pressure", "static pressure in chamber 1"),
            "p2_pa": _c("Pa", "pressure", "static pressure in chamber 2"),
        },
        "slider_crank.csv": {
            "angle": _c("rad", _ANGLE, "block angle phi of the Tusi engine = crank angle theta"),
            "angle_deg": _c("deg", _ANGLE, "the same angle in degrees"),
            "tusi_gas_force": _c("N", _FORCE, "net gas force on the Tusi piston unit along +u"),
            "tusi_piston_lateral": _c(
                "N", _FORCE, "force across the cylinder axis on the piston unit, guide + pin"
            ),
            "tusi_guide_piston_normal": _c(
                "N", _FORCE, "cylinder guide ON piston unit along w, in the chosen split"
            ),
            "tusi_guide_stone_normal": _c(
                "N", _FORCE, "groove ON auxiliary stone along u, in the chosen split"
            ),
            "tusi_force_O": _c("N", _FORCE, "magnitude of the block bearing load at O"),
            "tusi_force_E": _c("N", _FORCE, "magnitude of the crank bearing load at E"),
            "tusi_force_pinA": _c("N", _FORCE, "magnitude of the crank pin load at A"),
            "tusi_force_pinB": _c("N", _FORCE, "magnitude of the crank pin load at B"),
            "tusi_shaft_torque": _c("N m", _TORQUE, "torque the Tusi engine delivers at the speed"),
            "tusi_reduced_inertia": _c("kg m^2", "inertia", "Tusi reduced inertia J(phi)"),
            "tusi_shaking_force_x": _c("N", _FORCE, "force BY the Tusi engine ON its frame, x"),
            "tusi_shaking_force_z": _c("N", _FORCE, "force BY the Tusi engine ON its frame, z"),
            "slider_gas_force": _c("N", _FORCE, "gas force on the slider-crank piston along +x"),
            "slider_piston_x": _c("m", "length", "slider-crank piston pin position on the axis"),
            "slider_rod_angle": _c("rad", _ANGLE, "slider-crank rod angle beta"),
            "slider_side_force": _c("N", _FORCE, "cylinder wall ON slider-crank piston along +z"),
            "slider_side_force_gas": _c("N", _FORCE, "its gas part, -F tan(beta), F along +x"),
            "slider_force_O": _c("N", _FORCE, "magnitude of the slider-crank main bearing load"),
            "slider_force_crank_pin": _c("N", _FORCE, "magnitude of the crank pin load"),
            "slider_force_piston_pin": _c("N", _FORCE, "magnitude of the piston pin load"),
            "slider_shaft_torque": _c("N m", _TORQUE, "torque the slider-crank delivers"),
            "slider_reduced_inertia": _c("kg m^2", "inertia", "slider-crank reduced inertia"),
            "slider_shaking_force_x": _c("N", _FORCE, "force BY the slider-crank ON its frame, x"),
            "slider_shaking_force_z": _c("N", _FORCE, "force BY the slider-crank ON its frame, z"),
        },
        "losses.csv": {
            "couple": _c("-", "text", "friction couple (power_loss_<couple> of a run)"),
            "energy_per_revolution_j": _c("J", _ENERGY, "the couple's loss over one revolution"),
            "mean_power_w": _c("W", "power", "the couple's mean loss power"),
            "share": _c("-", "fraction", "the couple's share of the friction loss"),
        },
        "modes.csv": {
            "mode": _c("-", "count", "mode number, by frequency"),
            "spring": _c("-", "text", "the spring holding most of the mode's strain energy"),
            "frequency_hz": _c("Hz", "frequency", "natural frequency (Floquet)"),
            "damped_frequency_hz": _c("Hz", "frequency", "damped frequency (Floquet)"),
            "damping_ratio": _c("-", "fraction", "damping ratio (Floquet)"),
            "stable": _c("-", "flag", "the mode decays or stays bounded (Floquet)"),
            "band_min_hz": _c("Hz", "frequency", "lowest frozen-angle frequency"),
            "band_max_hz": _c("Hz", "frequency", "highest frozen-angle frequency"),
            "frozen_mean_hz": _c("Hz", "frequency", "mean of the frozen-angle frequencies"),
            "averaged_frequency_hz": _c("Hz", "frequency", "natural frequency, averaged model"),
            "averaged_damped_frequency_hz": _c("Hz", "frequency", "damped, averaged model"),
            "averaged_damping_ratio": _c("-", "fraction", "damping ratio, averaged model"),
            "averaged_stable": _c("-", "flag", "stable in the averaged model"),
            "floquet_multiplier_abs": _c("-", "fraction", "modulus of the Floquet multiplier"),
            "floquet_multiplier_phase_rad": _c("rad", _ANGLE, "phase of the Floquet multiplier"),
        },
        "shaking_orders.csv": {
            "order": _c("-", "count", "order k of the block speed"),
            "crank_order": _c("-", "count", "order of the crank speed, k / 2"),
            **{
                f"{quantity}_{tag}": _c(unit, kind, f"{meaning}, {text}")
                for tag, text in (("before", "as configured"), ("after", "balanced"))
                for quantity, unit, kind, meaning in (
                    ("forward", "N", _FORCE, "shaking force circle turning with the block"),
                    ("backward", "N", _FORCE, "shaking force circle turning against the block"),
                    ("force_x", "N", _FORCE, "shaking force amplitude, x"),
                    ("force_z", "N", _FORCE, "shaking force amplitude, z"),
                    ("moment", "N m", _TORQUE, "shaking moment amplitude about O"),
                )
            },
        },
        "shaking.csv": {
            "t": _c("s", "time", "time from the start of the runs"),
            **{
                f"{name}_{tag}": _c(
                    COLUMNS[name].unit, COLUMNS[name].quantity, f"{COLUMNS[name].meaning}; {text}"
                )
                for tag, text in (("before", "as configured"), ("after", "balanced"))
                for name in ("phi_block", "shaking_force_x", "shaking_force_z", "shaking_moment")
            },
        },
        "pv_measured.csv": {
            "angle_rad": _c("rad", _ANGLE, "measured angle from the chamber's TDC (empty: none)"),
            "volume_m3": _c("m^3", "volume", "chamber volume, measured or from the angle"),
            "p_measured_pa": _c("Pa", "pressure", "measured absolute chamber pressure"),
            "p_simulated_pa": _c("Pa", "pressure", "simulated pressure at the measured angle"),
        },
        "pv_simulated.csv": {
            "angle_rad": _c("rad", _ANGLE, "angle from the chamber's TDC over the revolution"),
            "volume_m3": _c("m^3", "volume", "simulated chamber volume"),
            "pressure_pa": _c("Pa", "pressure", "simulated absolute chamber pressure"),
        },
        "campbell.csv": {
            "speed_rad_s": _c("rad/s", _SPEED, "block speed"),
            "speed_rpm": _RPM,
        },
        "critical_speeds.csv": {
            "campbell_curve": _c("-", "text", "the campbell.csv column of the crossing mode"),
            "spring": _c("-", "text", "the mode's spring"),
            "order": _c("-", "count", "engine order of the crossing line"),
            "speed_rad_s": _c("rad/s", _SPEED, "critical block speed"),
            "speed_rpm": _RPM,
            "frequency_hz": _c("Hz", "frequency", "frequency at the crossing"),
        },
        # the strength study (rotcyl.studies.strength)
        "strength.csv": {
            "part": _c("-", "text", "the part checked (rod, pin_A, ..., crank_bearing)"),
            "check": _c("-", "text", "what is checked"),
            "material": _c("-", "text", "the part's material (part / counterpart for a contact)"),
            "section": _c("-", "text", "where the stresses are taken"),
            "peak_force_n": _c("N", _FORCE, "largest force on the section over the revolution"),
            "peak_moment_nm": _c("N m", _TORQUE, "largest bending moment on the section"),
            "max_stress_pa": _c("Pa", _STRESS, "largest von Mises stress, contact or bearing pressure"),
            "mean_stress_pa": _c("Pa", _STRESS, "von Mises mean stress at the worst point, with Kf"),
            "alternating_stress_pa": _c(
                "Pa", _STRESS, "von Mises alternating stress at the worst point, with Kf"
            ),
            "static_safety_factor": _c("-", _FACTOR, "yield strength / largest von Mises stress"),
            "fatigue_safety_factor": _c("-", _FACTOR, "by the criterion of parts.criterion"),
            "buckling_safety_factor": _c("-", _FACTOR, "critical load / peak compression"),
            "contact_safety_factor": _c("-", _FACTOR, "1.79 Y of the weaker body / Hertz p0"),
            "bearing_safety_factor": _c(
                "-", _FACTOR, "plain: least of p, v, pv; rolling: C0/P0 and (L/L_req)^(1/p)"
            ),
            "safety_factor": _c("-", _FACTOR, "the smallest of the part's factors"),
            "limited_by": _c("-", "text", "which factor is the smallest"),
            "life_revolutions": _c("-", "count", "rolling bearing life L_n = a1 L10, revolutions"),
            "life_hours": _c("h", "time", "rolling bearing life L_n at its speed"),
            "surface_factor": _c("-", "fraction", "Marin ka of the part's surface"),
            "size_factor": _c("-", "fraction", "Marin kb of the part's size"),
            "reliability_factor": _c("-", "fraction", "Marin ke of parts.reliability"),
            "endurance_limit_pa": _c("Pa", _STRESS, "the part's endurance limit Se"),
        },
        "stress_history.csv": {
            "phi_rad": _c("rad", _ANGLE, "block angle over the revolution"),
            "phi_deg": _c("deg", _ANGLE, "the same angle in degrees"),
            "rod_force_1_n": _c("N", _FORCE, "axial force at the root of rod half 1, tension > 0"),
            "rod_force_2_n": _c("N", _FORCE, "axial force at the root of rod half 2, tension > 0"),
            "rod_moment_1_nm": _c("N m", _TORQUE, "bending moment at the root of rod half 1"),
            "rod_moment_2_nm": _c("N m", _TORQUE, "bending moment at the root of rod half 2"),
            "rod_stress_pa": _c("Pa", _STRESS, "largest normal stress at the rod's roots"),
            "pin_A_force_n": _c("N", _FORCE, "magnitude of the stone's load on pin A"),
            "pin_A_stress_pa": _c("Pa", _STRESS, "largest bending stress at pin A's root"),
            "pin_B_force_n": _c("N", _FORCE, "magnitude of the stone's load on pin B"),
            "pin_B_stress_pa": _c("Pa", _STRESS, "largest bending stress at pin B's root"),
            "crank_web_A_stress_pa": _c("Pa", _STRESS, "largest corner stress of web arm A"),
            "crank_web_B_stress_pa": _c("Pa", _STRESS, "largest corner stress of web arm B"),
            "crank_shaft_stress_pa": _c("Pa", _STRESS, "largest von Mises stress of the shaft at E"),
            "rod_stone_pressure_pa": _c("Pa", _STRESS, "Hertz peak pressure, rod stone's ends"),
            "rod_stone_half_width_m": _c("m", "length", "Hertz half-width, rod stone's ends"),
            "aux_stone_pressure_pa": _c("Pa", _STRESS, "Hertz peak pressure, aux stone's ends"),
            "aux_stone_half_width_m": _c("m", "length", "Hertz half-width, aux stone's ends"),
            "piston_1_pressure_pa": _c("Pa", _STRESS, "piston 1's skirt pressure on its bore"),
            "piston_2_pressure_pa": _c("Pa", _STRESS, "piston 2's skirt pressure on its bore"),
            "block_bearing_load_n": _c("N", _FORCE, "radial load of bearing O, |F_O|"),
            "crank_bearing_load_n": _c("N", _FORCE, "radial load of bearing E, |F_E|"),
        },
        "envelope.csv": {
            "speed_rad_s": _c("rad/s", _SPEED, "block speed of the point"),
            "speed_rpm": _RPM,
            "supply_pressure_pa": _c("Pa", "pressure", "absolute supply pressure (empty: none)"),
            "status": _c("-", "status", "ok, not_converged or failed"),
            "min_safety_factor": _c("-", _FACTOR, "smallest safety factor of all parts"),
            "limiting_part": _c("-", "text", "the part of the smallest factor"),
            "limiting_check": _c("-", "text", "the factor that is smallest"),
            "holds_margin": _c("-", "flag", "1 where every part holds the margin"),
            "shortest_life_hours": _c("h", "time", "shortest rolling-bearing life"),
            "life_part": _c("-", "text", "the bearing of the shortest life"),
            "reason": _c("-", "text", "why a point failed or did not converge"),
        },
        "trade.csv": {
            "label": _c("-", "text", "the material set, or part=material items"),
            "moving_mass_kg": _c("kg", "mass", "piston unit plus auxiliary stone"),
            "reduced_inertia_kgm2": _c("kg m^2", "inertia", "mean reduced inertia J(phi)"),
            "mechanical_efficiency": _c("-", "fraction", "simulated, at the operating point"),
            "friction_guide": _c("-", "coefficient", "friction.guide from the materials"),
            "friction_pin": _c("-", "coefficient", "friction.pin from the materials"),
            "speed_rad_s": _c("rad/s", _SPEED, "block speed of the operating point"),
            "min_safety_factor": _c("-", _FACTOR, "the weakest part's safety factor"),
            "limiting_part": _c("-", "text", "the weakest part"),
            "limiting_check": _c("-", "text", "its smallest factor"),
            "shortest_life_hours": _c("h", "time", "shortest rolling-bearing life"),
            "life_part": _c("-", "text", "the bearing of the shortest life"),
            "pareto": _c("-", "flag", "1 on the Pareto front"),
        },
        "materials.csv": {
            "name": _c("-", "text", "the material's name in [parts]"),
            "origin": _c("-", "text", "shipped table or the config's [parts.materials]"),
            "friction_class": _c("-", "text", "the surface's class in the friction pairs"),
            "density_kg_m3": _c("kg/m^3", "density", "density"),
            "youngs_modulus_pa": _c("Pa", _STRESS, "Young's modulus"),
            "poisson_ratio": _c("-", "fraction", "Poisson's ratio"),
            "yield_strength_pa": _c("Pa", _STRESS, "yield strength Sy"),
            "ultimate_strength_pa": _c("Pa", _STRESS, "ultimate tensile strength Sut"),
            "fatigue_strength_pa": _c("Pa", _STRESS, "rotating-beam fatigue strength Se'"),
            "fatigue_cycles": _c("-", "count", "cycles of Se' (empty: an endurance limit)"),
            "description": _c("-", "text", "grade and condition"),
        },
        "fit.csv": {
            "key": _c("-", "text", "fitted config key (RECORD:key: for that record only)"),
            "unit": _c("-", "text", "SI unit of the key; the value columns are in it"),
            "initial": _c("(unit)", "parameter", "start value: the config's"),
            "estimate": _c("(unit)", "parameter", "least-squares estimate"),
            "standard_error": _c("(unit)", "parameter", "standard error, sqrt of the covariance diagonal"),
            "ci95_lower": _c("(unit)", "parameter", "95 % interval, lower end (t quantile)"),
            "ci95_upper": _c("(unit)", "parameter", "95 % interval, upper end (t quantile)"),
            "lower_bound": _c("(unit)", "parameter", "lower bound of the fit"),
            "upper_bound": _c("(unit)", "parameter", "upper bound of the fit"),
            "at_bound": _c("-", "flag", "1 where the estimate sits on a bound"),
        },
        "profile.csv": {
            "value": _c("(unit)", "parameter", "value the profiled key is held at (fit.csv unit)"),
            "delta": _c("-", "fraction", "(S - S_min) / s^2 of the fit with the key held"),
        },
        "range.csv": {name: _c(*entry) for name, entry in RANGE_COLUMNS.items()},
    }
)

#: Columns of study files named by pattern: (file, regex, unit, quantity, meaning).
_STUDY_PATTERNS: tuple[tuple[str, str, str, str, str], ...] = (
    ("modes.csv", r"shape_(\w+)", "-", "mode shape", "mode-shape entry of coordinate {0}"),
    ("modes.csv", r"deflection_(\w+)", "-", "fraction", "share of strain energy in {0}"),
    ("campbell.csv", r"order(\d+)_hz", "Hz", "frequency", "engine order {0} line"),
    ("campbell.csv", r"(\w+)_hz", "Hz", "frequency", "natural frequency of the {0} mode"),
    ("slider_crank.csv", r"tusi_power_loss_(\w+)", "W", "power", "Tusi friction loss in {0}"),
    ("slider_crank.csv", r"slider_power_loss_(\w+)", "W", "power", "slider-crank loss in {0}"),
    ("envelope.csv", r"factor_(\w+)", "-", "safety factor", "smallest safety factor of {0}"),
)


#: Units of the identification channels that are not time-series columns.
_CHANNEL_UNITS = {
    "mean_torque": ("N m", _TORQUE, "mean shaft torque of a steady cycle"),
    "air_flow": ("kg/s", "mass flow", "air flow of a steady cycle"),
    "free_air_consumption": ("NL/min", "volume flow", "free-air consumption of a steady cycle"),
    "p": ("Pa", "pressure", "absolute pressure of the record's chamber"),
}
_RESIDUAL_SUFFIXES = {
    "measured": "measured",
    "sigma": "noise standard deviation of",
    "initial": "model at the start values:",
    "fitted": "model at the estimates:",
    "residual": "fitted minus measured:",
}
_RESIDUAL_X = {
    "t": _c("s", "time", "time of the record's sample"),
    "speed_rad_s": _c("rad/s", _SPEED, "block speed of the steady point"),
    "angle_rad": _c("rad", _ANGLE, "angle from the chamber's TDC"),
}


def _residual_column(column: str) -> Column | None:
    """A column of ``residuals_<record>.csv``: the abscissa, or ``<channel>_<suffix>``."""
    if column in _RESIDUAL_X:
        return _RESIDUAL_X[column]
    channel, _, suffix = column.rpartition("_")
    if suffix == "normalized":
        return _c("-", "fraction", f"residual / sigma of {channel}")
    if suffix not in _RESIDUAL_SUFFIXES:
        return None
    info = column_info(channel)
    if info is not None:
        unit, quantity, meaning = info.unit, info.quantity, info.meaning
    elif channel in _CHANNEL_UNITS:
        unit, quantity, meaning = _CHANNEL_UNITS[channel]
    else:
        return None
    if channel == "phi_block":
        meaning = "block angle from the record's first sample"
    return _c(unit, quantity, f"{_RESIDUAL_SUFFIXES[suffix]} {meaning}")


def file_column_info(file_name: str, column: str) -> Column | None:
    """The :class:`Column` of ``column`` in a CSV file rotcyl writes, or None."""
    name = file_name.rsplit("/", 1)[-1]
    if name.startswith("timeseries"):
        return column_info(column)
    if name in ("sweep.csv", "samples.csv", "history.csv", "sensitivity.csv"):
        from rotcyl.metrics import design_column_info  # keys and metrics (rotcyl.metrics)

        return design_column_info(name, column)
    if name.startswith("residuals_"):
        return _residual_column(column)
    if name == "profile.csv" and "." in column:
        return _c("(unit)", "parameter", f"{column} at the profile point (fit.csv unit)")
    table = STUDY_COLUMNS.get(name, {})
    if column in table:
        return table[column]
    for file, pattern, unit, quantity, meaning in _STUDY_PATTERNS:
        match = re.fullmatch(pattern, column)
        if file == name and match:
            return Column(unit, quantity, meaning.format(*match.groups()))
    return None


def csv_columns_document(file_name: str, header: Iterable[str]) -> dict[str, dict[str, str]]:
    """``{column: {"unit", "quantity", "meaning"}}`` of one CSV file's header.

    A column without an entry is documented as unknown (a test keeps that list empty).
    """
    out: dict[str, dict[str, str]] = {}
    for column in header:
        info = file_column_info(file_name, column)
        out[column] = (
            info.to_dict() if info is not None else {"unit": "", "quantity": "", "meaning": "?"}
        )
    return out
