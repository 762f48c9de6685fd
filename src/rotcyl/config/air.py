"""The ``[pneumatics]`` and ``[tank]`` configuration sections (docs/conventions.md, section 7).

Both are frozen pydantic models that forbid unknown keys and non-finite numbers, like
the sections of :class:`rotcyl.config.parameters.EngineConfig`. A validator that finds a
problem raises ``ValueError`` with one line that names the key, its value and what is
allowed; the configuration loader turns it into the command line's message.

All quantities are SI (pressures absolute [Pa], temperatures [K], angles [rad]).

Valve angles are measured from each cylinder's own top dead centre (TDC), in the
direction of rotation: cylinder 1 has its TDC at block angle φ = 0, cylinder 2 at
φ = π. A window is the arc ``[start, end]`` of that local angle; ``end`` may exceed
2π (a window that runs past TDC), and its length ``end - start`` lies in (0, 2π].
The port opens over ``port_ramp`` after ``start`` and closes over ``port_ramp`` before
``end`` (see :mod:`rotcyl.air.valve`).

Example (the shop-air operating point, :data:`rotcyl.air.shop_air.SHOP_AIR_TOML`)::

    [pneumatics]
    supply_pressure = 6.0e5            # [Pa] absolute, > ambient_pressure, <= 1e8
    supply_temperature = 293.15        # [K] 100..1000
    ambient_pressure = 1.01325e5       # [Pa] absolute, 1e3..1e7
    ambient_temperature = 293.15       # [K] 100..1000
    dead_volume = 3.0e-6               # [m^3] per chamber, 0 < V_dead <= 1
    admission_start = 0.0              # [rad] from the cylinder's TDC, 0 <= start < 2 pi
    admission_end = 2.0944             # [rad] start < end <= start + 2 pi
    exhaust_start = 2.9671             # [rad]
    exhaust_end = 6.1087               # [rad]
    port_ramp = 0.1745                 # [rad] 0 < ramp <= half the shortest window
    supply_conductance = 1.0e-8        # [m^3/(s Pa)] ISO 6358 C, 0 < C <= 1
    supply_critical_ratio = 0.3        # [-] ISO 6358 b, 0 <= b <= 0.99
    exhaust_conductance = 1.5e-8       # [m^3/(s Pa)]
    exhaust_critical_ratio = 0.3       # [-]
    wall_heat_coefficient = 50.0       # [W/(m^2 K)] 0 (adiabatic) .. 1e12 (isothermal limit)
    wall_temperature = 293.15          # [K] 100..1000
    gas = "ideal"                      # "ideal" or "coolprop"
    allow_overlap = false              # true: a chamber may see supply and exhaust at once
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

TWO_PI = 2.0 * math.pi

#: Shared tolerance [rad] when comparing window edges (touching windows are allowed).
ANGLE_TOLERANCE = 1e-12


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=False)


def arcs_overlap(a_start: float, a_end: float, b_start: float, b_end: float) -> bool:
    """Whether two arcs of a circle share interior points (touching is not overlap).

    Parameters
    ----------
    a_start, a_end, b_start, b_end : float
        Arc limits [rad], each with ``0 < end - start <= 2 pi``.

    Returns
    -------
    bool
        True when the open arcs intersect.
    """
    len_a, len_b = a_end - a_start, b_end - b_start
    d_ba = (b_start - a_start) % TWO_PI
    d_ab = (a_start - b_start) % TWO_PI
    return d_ba < len_a - ANGLE_TOLERANCE or d_ab < len_b - ANGLE_TOLERANCE


class Pneumatics(_Section):
    """Compressed-air drive: supply, ambient, chambers, rotary valve, flow paths, heat.

    Attributes
    ----------
    supply_pressure : float
        Regulated supply pressure, absolute [Pa]; must exceed ``ambient_pressure``.
        Replaced by the regulator output when a ``[tank]`` is given.
    supply_temperature : float
        Temperature of the supply air [K]. With a tank, the throttled tank air is used.
    ambient_pressure : float
        Exhaust and piston-back pressure, absolute [Pa].
    ambient_temperature : float
        Temperature of air drawn back through the exhaust [K].
    dead_volume : float
        Clearance volume of each chamber at its TDC, ports included [m^3]; > 0.
    admission_start, admission_end : float
        Supply window of each chamber, from its cylinder's TDC [rad].
    exhaust_start, exhaust_end : float
        Exhaust window of each chamber, from its cylinder's TDC [rad].
    port_ramp : float
        Angle over which a port opens (and closes) with a C¹ cosine ramp [rad].
    supply_conductance, exhaust_conductance : float
        ISO 6358 sonic conductance C of the fully open path [m^3/(s Pa)].
        (1 dm^3/(s bar) = 1e-8 m^3/(s Pa).)
    supply_critical_ratio, exhaust_critical_ratio : float
        ISO 6358 critical pressure ratio b [-].
    wall_heat_coefficient : float
        Heat transfer coefficient h between chamber air and wall [W/(m^2 K)]; the wall
        area follows the geometry: A_wall = 2 A + π bore V/A. 0 gives adiabatic
        chambers, a very large value the isothermal limit.
    wall_temperature : float
        Cylinder wall temperature [K].
    gas : {"ideal", "coolprop"}
        Equation of state of air: calorically perfect ideal gas, or CoolProp's
        Helmholtz-energy equation for air (Lemmon et al. 2000).
    allow_overlap : bool
        Allow valve windows that connect one chamber to supply and exhaust at once.
    exhaust_pressure : float or None
        Imposed back-pressure, absolute [Pa], into which the exhaust ports (and the plate
        leaks) discharge, e.g. a measured engine-outlet pressure; the air that leaves
        there leaves the engine. None (default): the ambient pressure. Allowed is
        ``ambient_pressure <= exhaust_pressure < supply_pressure``, and not together
        with ``lines.exhaust_volume`` (a line computes its own back-pressure).
    active_chambers : {1, 2}
        2 (default): both chambers work. 1: single-acting, only chamber 1 works; the
        valves of chamber 2 never open and its air is held at the ambient state (the
        chamber vented to the atmosphere through an unrestricted opening, like the
        crankcase side of a single-acting cylinder), so it exerts no gas force.
    """

    supply_pressure: float = Field(gt=0.0, le=1.0e8)  # [Pa]
    supply_temperature: float = Field(default=293.15, ge=100.0, le=1000.0)  # [K]
    ambient_pressure: float = Field(default=101325.0, ge=1.0e3, le=1.0e7)  # [Pa]
    ambient_temperature: float = Field(default=293.15, ge=100.0, le=1000.0)  # [K]
    dead_volume: float = Field(gt=0.0, le=1.0)  # [m^3]
    admission_start: float = Field(ge=0.0, lt=TWO_PI)  # [rad]
    admission_end: float = Field(gt=0.0, le=2.0 * TWO_PI)  # [rad]
    exhaust_start: float = Field(ge=0.0, lt=TWO_PI)  # [rad]
    exhaust_end: float = Field(gt=0.0, le=2.0 * TWO_PI)  # [rad]
    port_ramp: float = Field(gt=0.0, le=math.pi)  # [rad]
    supply_conductance: float = Field(gt=0.0, le=1.0)  # [m^3/(s Pa)]
    supply_critical_ratio: float = Field(default=0.3, ge=0.0, le=0.99)  # [-]
    exhaust_conductance: float = Field(gt=0.0, le=1.0)  # [m^3/(s Pa)]
    exhaust_critical_ratio: float = Field(default=0.3, ge=0.0, le=0.99)  # [-]
    wall_heat_coefficient: float = Field(default=0.0, ge=0.0, le=1.0e12)  # [W/(m^2 K)]
    wall_temperature: float = Field(default=293.15, ge=100.0, le=1000.0)  # [K]
    gas: Literal["ideal", "coolprop"] = "ideal"
    allow_overlap: bool = False
    exhaust_pressure: float | None = Field(default=None, gt=0.0, le=1.0e8)  # [Pa]
    active_chambers: Literal[1, 2] = 2

    @field_validator("active_chambers", mode="before")
    @classmethod
    def _chambers_not_boolean(cls, value: object) -> object:
        if isinstance(value, bool):
            raise ValueError(
                f"pneumatics.active_chambers = {value!r} is invalid: allowed are 1 or 2 "
                "(a number of chambers, not a boolean)"
            )
        return value

    @property
    def exhaust_sink_pressure(self) -> float:
        """Pressure the exhaust ports discharge into without an exhaust line [Pa]."""
        return self.ambient_pressure if self.exhaust_pressure is None else self.exhaust_pressure

    @model_validator(mode="after")
    def _consistent(self) -> Pneumatics:
        if not self.supply_pressure > self.ambient_pressure:
            raise ValueError(
                f"pneumatics.supply_pressure = {self.supply_pressure!r} is invalid: allowed is "
                f"ambient_pressure = {self.ambient_pressure!r} < supply_pressure <= 1e8 [Pa]"
            )
        p_e = self.exhaust_pressure
        if p_e is not None and not self.ambient_pressure <= p_e < self.supply_pressure:
            raise ValueError(
                f"pneumatics.exhaust_pressure = {p_e!r} is invalid: allowed is ambient_pressure "
                f"= {self.ambient_pressure!r} <= exhaust_pressure < supply_pressure = "
                f"{self.supply_pressure!r} [Pa]"
            )
        windows = {
            "admission": (self.admission_start, self.admission_end),
            "exhaust": (self.exhaust_start, self.exhaust_end),
        }
        for name, (start, end) in windows.items():
            length = end - start
            if not 0.0 < length <= TWO_PI + ANGLE_TOLERANCE:
                raise ValueError(
                    f"pneumatics.{name}_end = {end!r} is invalid: allowed is "
                    f"{name}_start = {start!r} < {name}_end <= {name}_start + 2 pi [rad]"
                )
            if 2.0 * self.port_ramp > length + ANGLE_TOLERANCE:
                raise ValueError(
                    f"pneumatics.port_ramp = {self.port_ramp!r} is invalid: allowed is "
                    f"0 < port_ramp <= half the {name} window = {0.5 * length!r} [rad]"
                )
        if self.gas == "coolprop":
            _check_gaseous(
                "pneumatics",
                (
                    ("supply_temperature", self.supply_pressure, self.supply_temperature),
                    ("ambient_temperature", self.ambient_pressure, self.ambient_temperature),
                ),
            )
        if not self.allow_overlap and arcs_overlap(*windows["admission"], *windows["exhaust"]):
            raise ValueError(
                "pneumatics.exhaust_start/exhaust_end: the exhaust window "
                f"{_arc(self.exhaust_start, self.exhaust_end)} overlaps the admission window "
                f"{_arc(self.admission_start, self.admission_end)} and would connect a chamber "
                "to supply and exhaust at once; allowed are disjoint (touching) windows, or set "
                "pneumatics.allow_overlap = true"
            )
        return self


def _arc(start: float, end: float) -> str:
    """A valve window for a message: ``[2.96706, 6.10865] rad = [170, 350] deg``."""
    return (
        f"[{start:.6g}, {end:.6g}] rad = [{math.degrees(start):.4g}, {math.degrees(end):.4g}] deg"
    )


class Tank(_Section):
    """A finite air tank behind a pressure regulator.

    The regulator delivers ``min(regulator_pressure, p_tank)`` with the tank air's
    enthalpy (isenthalpic throttling). The run ends when the tank pressure reaches
    ``minimum_pressure``.

    Attributes
    ----------
    volume : float
        Inner volume of the tank [m^3].
    initial_pressure : float
        Tank pressure at the start, absolute [Pa]; must exceed ``regulator_pressure``.
    initial_temperature : float
        Tank air temperature at the start [K].
    regulator_pressure : float
        Regulator set (outlet) pressure, absolute [Pa]; must exceed the ambient pressure.
    minimum_pressure : float
        Tank pressure at which the run ends [Pa]; ambient < minimum < initial pressure.
        Equal to ``regulator_pressure`` means "while the regulator can hold its set point".
    heat_conductance : float
        Tank wall h·A to the ambient temperature [W/K]; 0 is an adiabatic tank.

    Example::

        [tank]
        volume = 0.010                 # [m^3] 0 < V <= 100
        initial_pressure = 2.0e7       # [Pa] > regulator_pressure, <= 1e8
        initial_temperature = 293.15   # [K] 100..1000
        regulator_pressure = 6.0e5     # [Pa] > pneumatics.ambient_pressure
        minimum_pressure = 6.0e5       # [Pa] ambient < minimum < initial
        heat_conductance = 0.0         # [W/K] >= 0
    """

    volume: float = Field(gt=0.0, le=100.0)  # [m^3]
    initial_pressure: float = Field(gt=0.0, le=1.0e8)  # [Pa]
    initial_temperature: float = Field(default=293.15, ge=100.0, le=1000.0)  # [K]
    regulator_pressure: float = Field(gt=0.0, le=1.0e8)  # [Pa]
    minimum_pressure: float = Field(gt=0.0, le=1.0e8)  # [Pa]
    heat_conductance: float = Field(default=0.0, ge=0.0, le=1.0e9)  # [W/K]

    @model_validator(mode="after")
    def _consistent(self) -> Tank:
        if not self.initial_pressure > self.regulator_pressure:
            raise ValueError(
                f"tank.initial_pressure = {self.initial_pressure!r} is invalid: the tank cannot "
                "serve its regulator; allowed is initial_pressure > regulator_pressure = "
                f"{self.regulator_pressure!r} [Pa]"
            )
        if not self.minimum_pressure < self.initial_pressure:
            raise ValueError(
                f"tank.minimum_pressure = {self.minimum_pressure!r} is invalid: allowed is "
                f"ambient < minimum_pressure < initial_pressure = {self.initial_pressure!r} [Pa]"
            )
        return self


def _check_gaseous(section: str, states: tuple[tuple[str, float, float], ...]) -> None:
    """Refuse (key, p [Pa], T [K]) states where CoolProp air is not a single-phase gas.

    Raises
    ------
    ValueError
        One line naming ``section.key``, the state and why.
    """
    from rotcyl.air.gas import CoolPropAir  # CoolProp only for a CoolProp drive

    try:
        gas = CoolPropAir()
    except ImportError:  # pragma: no cover - depends on the environment
        return
    for key, pressure, temperature in states:
        reason = gas.pt_outside_gas(pressure, temperature)
        if reason:
            raise ValueError(
                f"{section}.{key} = {temperature!r} is invalid with pneumatics.gas = 'coolprop' "
                f"at {pressure:g} Pa: the air is not a single-phase gas there ({reason}); "
                "allowed is a temperature above the dew point of air at that pressure [K]"
            )


def check_tank(pneumatics: Pneumatics, tank: Tank) -> None:
    """Cross-check a tank against the ambient of the drive (and CoolProp air's gas region).

    Raises
    ------
    ValueError
        When the regulator or minimum pressure is at or below the ambient pressure, or
        (``pneumatics.gas = "coolprop"``) the tank air at its initial state, or that air
        throttled to the regulator pressure, is not a single-phase gas.
    """
    for key in ("regulator_pressure", "minimum_pressure"):
        value = getattr(tank, key)
        if not value > pneumatics.ambient_pressure:
            raise ValueError(
                f"tank.{key} = {value!r} is invalid: allowed is > pneumatics.ambient_pressure "
                f"= {pneumatics.ambient_pressure!r} [Pa]"
            )
    if pneumatics.gas == "coolprop":
        _check_gaseous(
            "tank", (("initial_temperature", tank.initial_pressure, tank.initial_temperature),)
        )
        from rotcyl.air.gas import CoolPropAir

        gas = CoolPropAir()
        h0 = float(gas.enthalpy(tank.initial_pressure, tank.initial_temperature))
        try:
            t_out = float(gas.temperature_ph(tank.regulator_pressure, h0))
            reason = gas.pt_outside_gas(tank.regulator_pressure, t_out)
        except ValueError as exc:
            t_out, reason = float("nan"), " ".join(str(exc).split())
        if reason:
            raise ValueError(
                f"tank.initial_temperature = {tank.initial_temperature!r} is invalid with "
                "pneumatics.gas = 'coolprop': the tank air throttled to regulator_pressure = "
                f"{tank.regulator_pressure:g} Pa leaves the regulator at {t_out:.4g} K, not a "
                f"single-phase gas ({reason}); allowed is a warmer tank [K]"
            )
