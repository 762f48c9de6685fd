"""The ``[leakage]``, ``[lines]`` and ``[heat]`` configuration sections (the air path's losses).

Each section is optional; without it the drive is today's: no leakage, every port
straight to ambient or to a supply held at its set point, and the constant wall heat
coefficient of ``[pneumatics]`` at a fixed wall temperature. Like ``[pneumatics]`` they
are frozen pydantic models that forbid unknown keys and non-finite numbers; a problem
raises ``ValueError`` with one line naming the key, its value and what is allowed.

Example (every loss on; the physics is in :mod:`rotcyl.air.gap`, :mod:`rotcyl.air.lines`
and :mod:`rotcyl.air.heat`)::

    [leakage]                          # each path is a gap: height x width x length [m]
    piston_gap_height = 10e-6          # chamber <-> piston back (ambient), each piston
    piston_gap_width = 0.1005          # [m] the piston's circumference, pi bore
    piston_gap_length = 0.005          # [m] land length along the flow
    chambers_gap_height = 5e-6         # chamber 1 <-> chamber 2
    chambers_gap_width = 0.02
    chambers_gap_length = 0.01
    plate_supply_gap_height = 5e-6     # valve inlet <-> exhaust, across the valve plate
    plate_supply_gap_width = 0.03
    plate_supply_gap_length = 0.008
    plate_chamber_gap_height = 5e-6    # each chamber port <-> exhaust, across the plate
    plate_chamber_gap_width = 0.03
    plate_chamber_gap_length = 0.008
    discharge_coefficient = 0.8        # [-] of the gap entrance, 0 < Cd <= 1
    critical_ratio = 0.528             # [-] ISO 6358 b of the gap entrance, 0 <= b <= 0.99

    [lines]
    exhaust_volume = 2.0e-4            # [m^3] exhaust line and muffler, > 0
    muffler_conductance = 3.0e-8       # [m^3/(s Pa)] ISO 6358 C of the muffler to ambient
    muffler_critical_ratio = 0.3       # [-]
    supply_volume = 1.0e-4             # [m^3] line between regulator and valve, > 0
    supply_line_conductance = 4.0e-8   # [m^3/(s Pa)] ISO 6358 C of regulator outlet + line
    supply_line_critical_ratio = 0.3   # [-]
    regulator_droop = 0.0              # [Pa s/kg] fall of the regulator outlet pressure per kg/s

    [heat]
    model = "annand"                   # "constant" (pneumatics.wall_heat_coefficient) or "annand"
    annand_a = 0.49                    # [-] Nu = a Re^b
    annand_b = 0.7                     # [-]
    wall = "lumped"                    # "fixed" (pneumatics.wall_temperature) or "lumped"
    wall_heat_capacity = 200.0         # [J/K] of each cylinder's wall, > 0
    wall_conductance = 0.5             # [W/K] wall to ambient, >= 0
    wall_initial_temperature = 293.15  # [K] 100..1000 (default: pneumatics.wall_temperature)
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

#: The leakage paths of ``[leakage]``, in the order of their columns.
LEAK_PATHS = ("piston", "chambers", "plate_supply", "plate_chamber")


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=False)


_GAP = Field(default=None, gt=0.0, le=0.1)  # [m] heights and lengths
_WIDTH = Field(default=None, gt=0.0, le=10.0)  # [m] widths (a piston's circumference)


class Leakage(_Section):
    """Leakage gaps of the engine (see :mod:`rotcyl.air.gap` for the flow law).

    A path leaks when its ``*_gap_height`` is given; its width and length must then be
    given too. Heights and lengths are in (0, 0.1] m, widths in (0, 10] m.

    Attributes
    ----------
    piston_gap_height, piston_gap_width, piston_gap_length : float or None
        Gap past each piston, chamber i <-> its piston back at ambient pressure [m].
    chambers_gap_height, chambers_gap_width, chambers_gap_length : float or None
        Gap between the two chambers [m].
    plate_supply_gap_height, plate_supply_gap_width, plate_supply_gap_length : float or None
        Gap across the valve plate from the valve inlet to the exhaust [m].
    plate_chamber_gap_height, plate_chamber_gap_width, plate_chamber_gap_length : float or None
        Gap across the valve plate from each chamber's port to the exhaust [m].
    discharge_coefficient : float
        Discharge coefficient of every gap entrance (vena contracta) [-].
    critical_ratio : float
        ISO 6358 critical pressure ratio b of every gap entrance [-]; 0.528 is the
        isentropic nozzle of air.
    """

    piston_gap_height: float | None = _GAP
    piston_gap_width: float | None = _WIDTH
    piston_gap_length: float | None = _GAP
    chambers_gap_height: float | None = _GAP
    chambers_gap_width: float | None = _WIDTH
    chambers_gap_length: float | None = _GAP
    plate_supply_gap_height: float | None = _GAP
    plate_supply_gap_width: float | None = _WIDTH
    plate_supply_gap_length: float | None = _GAP
    plate_chamber_gap_height: float | None = _GAP
    plate_chamber_gap_width: float | None = _WIDTH
    plate_chamber_gap_length: float | None = _GAP
    discharge_coefficient: float = Field(default=0.8, gt=0.0, le=1.0)  # [-]
    critical_ratio: float = Field(default=0.528, ge=0.0, le=0.99)  # [-]

    @model_validator(mode="after")
    def _complete(self) -> Leakage:
        for path in LEAK_PATHS:
            height = getattr(self, f"{path}_gap_height")
            for part in ("width", "length"):
                value = getattr(self, f"{path}_gap_{part}")
                if height is not None and value is None:
                    raise ValueError(
                        f"leakage.{path}_gap_{part} is missing: allowed is 0 < {part} <= "
                        f"{'10' if part == 'width' else '0.1'} [m] "
                        f"whenever leakage.{path}_gap_height is given"
                    )
                if height is None and value is not None:
                    raise ValueError(
                        f"leakage.{path}_gap_{part} = {value!r} is given without "
                        f"leakage.{path}_gap_height: allowed is a height 0 < h <= 0.1 [m] with it"
                    )
        return self

    def gaps(self) -> dict[str, tuple[float, float, float]]:
        """``{path: (height, width, length)}`` of the paths that leak [m]."""
        out: dict[str, tuple[float, float, float]] = {}
        for path in LEAK_PATHS:
            height = getattr(self, f"{path}_gap_height")
            if height is not None:
                out[path] = (
                    float(height),
                    float(getattr(self, f"{path}_gap_width")),
                    float(getattr(self, f"{path}_gap_length")),
                )
        return out


class Lines(_Section):
    """Exhaust line with muffler, and supply line behind a drooping regulator.

    The exhaust line is on when ``exhaust_volume`` is given, the supply line when
    ``supply_volume`` is; each then needs its conductance. See :mod:`rotcyl.air.lines`.

    Attributes
    ----------
    exhaust_volume : float or None
        Volume of the exhaust manifold, line and muffler [m^3], in (0, 1].
    muffler_conductance : float or None
        ISO 6358 sonic conductance C of the muffler to ambient [m^3/(s Pa)], in (0, 1].
    muffler_critical_ratio : float
        Its critical pressure ratio b [-].
    supply_volume : float or None
        Volume of the line from the regulator to the valve [m^3], in (0, 1].
    supply_line_conductance : float or None
        ISO 6358 C of the regulator outlet and line into that volume [m^3/(s Pa)].
    supply_line_critical_ratio : float
        Its critical pressure ratio b [-].
    regulator_droop : float
        Regulator flow characteristic: outlet pressure p_set - droop * mdot [Pa s/kg],
        in [0, 1e12]; 0 holds the set point at any flow.
    """

    exhaust_volume: float | None = Field(default=None, gt=0.0, le=1.0)  # [m^3]
    muffler_conductance: float | None = Field(default=None, gt=0.0, le=1.0)  # [m^3/(s Pa)]
    muffler_critical_ratio: float = Field(default=0.3, ge=0.0, le=0.99)  # [-]
    supply_volume: float | None = Field(default=None, gt=0.0, le=1.0)  # [m^3]
    supply_line_conductance: float | None = Field(default=None, gt=0.0, le=1.0)
    supply_line_critical_ratio: float = Field(default=0.3, ge=0.0, le=0.99)  # [-]
    regulator_droop: float = Field(default=0.0, ge=0.0, le=1.0e12)  # [Pa s/kg]

    @model_validator(mode="after")
    def _complete(self) -> Lines:
        pairs = (
            ("exhaust_volume", "muffler_conductance"),
            ("supply_volume", "supply_line_conductance"),
        )
        for volume, conductance in pairs:
            v, c = getattr(self, volume), getattr(self, conductance)
            if (v is None) != (c is None):
                given, missing = (volume, conductance) if c is None else (conductance, volume)
                raise ValueError(
                    f"lines.{missing} is missing: allowed is lines.{volume} > 0 [m^3] together "
                    f"with lines.{conductance} > 0 [m^3/(s Pa)], or neither (lines.{given} is given)"
                )
        if self.regulator_droop > 0.0 and self.supply_volume is None:
            raise ValueError(
                f"lines.regulator_droop = {self.regulator_droop!r} needs a supply line: allowed "
                "is lines.supply_volume and lines.supply_line_conductance with it, or droop 0"
            )
        return self

    @property
    def has_exhaust(self) -> bool:
        """Whether the exhaust line is modelled."""
        return self.exhaust_volume is not None

    @property
    def has_supply(self) -> bool:
        """Whether the supply line is modelled."""
        return self.supply_volume is not None


class Heat(_Section):
    """Wall heat transfer of the chambers: coefficient and wall temperature.

    Attributes
    ----------
    model : {"constant", "annand"}
        ``"constant"``: ``pneumatics.wall_heat_coefficient``. ``"annand"``: Annand's
        correlation Nu = a Re^b on the bore and the mean piston speed
        (:mod:`rotcyl.air.heat`).
    annand_a, annand_b : float
        Coefficients of the correlation [-]: a in (0, 10], b in (0, 1].
    wall : {"fixed", "lumped"}
        ``"fixed"``: the wall stays at ``pneumatics.wall_temperature``. ``"lumped"``:
        each cylinder's wall is one heat capacity exchanging heat with its chamber air
        and, through ``wall_conductance``, with the ambient.
    wall_heat_capacity : float or None
        Heat capacity of each cylinder's wall [J/K], in (0, 1e9]; needed with
        ``wall = "lumped"``.
    wall_conductance : float
        Conductance from each wall to the ambient temperature [W/K], in [0, 1e9].
    wall_initial_temperature : float or None
        Wall temperature at the start [K], 100..1000; default
        ``pneumatics.wall_temperature``.
    """

    model: Literal["constant", "annand"] = "constant"
    annand_a: float = Field(default=0.49, gt=0.0, le=10.0)  # [-]
    annand_b: float = Field(default=0.7, gt=0.0, le=1.0)  # [-]
    wall: Literal["fixed", "lumped"] = "fixed"
    wall_heat_capacity: float | None = Field(default=None, gt=0.0, le=1.0e9)  # [J/K]
    wall_conductance: float = Field(default=0.0, ge=0.0, le=1.0e9)  # [W/K]
    wall_initial_temperature: float | None = Field(default=None, ge=100.0, le=1000.0)  # [K]

    @model_validator(mode="after")
    def _complete(self) -> Heat:
        if self.wall == "lumped" and self.wall_heat_capacity is None:
            raise ValueError(
                "heat.wall_heat_capacity is missing: allowed is 0 < wall_heat_capacity <= 1e9 "
                "[J/K] with heat.wall = 'lumped'"
            )
        return self


def check_needs_drive(pneumatics: Any, **sections: Any) -> None:
    """Refuse an air-path section (``leakage=...``) given without ``[pneumatics]``.

    Also refuses ``pneumatics.exhaust_pressure`` together with an exhaust line.

    Raises
    ------
    ValueError
        One line naming the first such section.
    """
    if pneumatics is not None:
        lines_ = sections.get("lines")
        if (
            getattr(pneumatics, "exhaust_pressure", None) is not None
            and lines_ is not None
            and lines_.has_exhaust
        ):
            raise ValueError(
                "pneumatics.exhaust_pressure: an imposed back-pressure and lines.exhaust_volume "
                "(an exhaust line that computes its own) exclude each other; allowed is one of them"
            )
        return
    for name, section in sections.items():
        if section is not None:
            raise ValueError(
                f"{name}: a [{name}] section needs a [pneumatics] section (the air it acts "
                f"on); allowed are [pneumatics] with [{name}], or neither"
            )
