"""The sections of an engine configuration: frozen pydantic models, SI units inside.

Each section (``[geometry]``, ``[mass]``, ... ``[simulation]``) is a frozen model that forbids
unknown keys and non-finite numbers; :class:`EngineConfig` joins them and checks what no
single section can (the mechanism has inertia, each finite spring has a mass behind it, a
compressed-air drive runs on the rigid or elastic model). The drive's sections
(``[pneumatics]``, ``[tank]``) are in :mod:`rotcyl.config.air`. The loader that reads TOML,
applies overrides and turns every problem into one :class:`rotcyl.errors.ConfigError`
line is :mod:`rotcyl.config.parameters`; :meth:`EngineConfig.with_values` calls it when called.

The order of :data:`SPRINGS` is the order of the elastic model's coordinates: the elastic
derivation cache key (``rotcyl.elastic.numeric.derivation_key``) hashes this file.

Longer than 400 lines: it is every section model that :class:`EngineConfig` joins, with
the cross-section checks, one place the loader and the elastic cache key read.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from rotcyl.config.air import Pneumatics, Tank, check_tank
from rotcyl.config.air_path import Heat, Leakage, Lines, check_needs_drive
from rotcyl.config.control import Control
from rotcyl.config.losses import Bearings, Friction
from rotcyl.config.parts import Parts, with_part_masses
from rotcyl.config.system import Load, Vehicle, check_system
from rotcyl.errors import ConfigError

#: Springs of the elastic model, in the order of its generalised coordinates.
SPRINGS = ("output1_shaft", "output2_shaft", "rod")

#: Smallest ``simulation.rtol`` [-]: scipy's solve_ivp raises any smaller rtol to 100
#: machine epsilons (with a warning), so a smaller value would not be applied.
RTOL_MIN = 100.0 * sys.float_info.epsilon
#: Default and largest ``simulation.max_samples``: output samples t_end / output_dt + 1 that
#: a run may keep. Measured peak memory of a rigid run (18 columns): 0.56 kB per sample
#: (2e5 samples: +110 MB), so the default bounds it near 1.1 GB; the air drive and the
#: elastic model keep more columns per sample.
MAX_SAMPLES_DEFAULT = 2_000_000
MAX_SAMPLES_LIMIT = 50_000_000


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=False)


class Geometry(_Section):
    """Mechanism geometry.

    Attributes
    ----------
    stroke : float
        Piston stroke S [m]. Crank radius and crank-axis offset |OE| are S/4.
    bore : float
        Cylinder bore [m].
    piston_com_offset : float
        Piston-unit centre of mass from the rod stone (pin A), along +u [m].
    guide_length : float or None
        Length of each slider's contact in its groove [m], over which the guide's normal
        force and moment spread (two end contacts); needed by ``friction.guide``.
    """

    stroke: float = Field(gt=0.0, le=10.0)
    bore: float = Field(gt=0.0, le=10.0)
    piston_com_offset: float = Field(ge=-10.0, le=10.0)
    guide_length: float | None = Field(default=None, gt=0.0, le=10.0)

    @property
    def crank_radius(self) -> float:
        """Crank radius r = |OE| = S/4 [m]."""
        return self.stroke / 4.0


class Mass(_Section):
    """Masses [kg] and moments of inertia [kg m^2] of the bodies.

    Attributes
    ----------
    block_inertia : float
        Functional block (cylinders, valve plate) about O, I1 [kg m^2].
    piston_mass : float
        Piston unit: both pistons, the rod and the rod stone, m1 [kg].
    piston_inertia : float
        Piston unit about its centre of mass, I5 [kg m^2].
    aux_stone_mass : float
        Auxiliary stone in the block's second groove [kg].
    aux_stone_inertia : float
        Auxiliary stone about its centre of mass, I6 [kg m^2].
    crank_inertia : float
        Crankshaft about E, I4 [kg m^2].
    crank_unbalance : float
        Static moment of the crank about E toward pin A, with any counterweight [kg m];
        0: its centre of mass on E.
    block_unbalance : float
        Static moment of the block about O along +u (toward cylinder 1), with any
        counterweight [kg m]; 0: its centre of mass on O.
    output1_inertia : float
        Gearbox-side output shaft 1 about its axis, I2 [kg m^2].
    output2_inertia : float
        Plain output shaft 2 (on the block shaft, the flywheel's place), I3 [kg m^2].
    """

    block_inertia: float = Field(ge=0.0)
    piston_mass: float = Field(ge=0.0)
    piston_inertia: float = Field(ge=0.0)
    aux_stone_mass: float = Field(ge=0.0)
    aux_stone_inertia: float = Field(ge=0.0)
    crank_inertia: float = Field(ge=0.0)
    #: [kg m] static moments, with any counterweight: the crank's about E toward pin A, the
    #: block's about O along +u (toward cylinder 1); 0: the centre of mass on E, on O.
    crank_unbalance: float = Field(default=0.0, ge=-10.0, le=10.0)
    block_unbalance: float = Field(default=0.0, ge=-10.0, le=10.0)
    output1_inertia: float = Field(ge=0.0)
    output2_inertia: float = Field(ge=0.0)
    #: the piston unit's and stones' masses from [parts] (rotcyl.config_parts.with_part_masses)
    from_parts: bool = Field(default=False, exclude=True)  # to_dict writes it when true


class Transmission(_Section):
    """Gearbox between the block and output shaft 1.

    Attributes
    ----------
    gear_ratio : float
        Output-1 speed / block speed, i_g [-].
    """

    gear_ratio: float = Field(gt=0.0, le=1000.0)


class Damping(_Section):
    """Viscous damping (the paper's b1..b4), and the dampers of the elastic model's springs.

    The spring dampers act on the rate of their spring's deflection and default to 0; they
    matter only where the matching ``[stiffness]`` value is finite.

    Attributes
    ----------
    piston : float
        The piston unit sliding in the block, on its sliding speed, b1 [N s/m].
    block : float
        Block bearings, on the block speed, b2 [N m s/rad].
    crank : float
        Crankshaft bearings, on the crank speed, b3 [N m s/rad].
    output : float
        Each output shaft's bearings, on its own speed, b4 [N m s/rad].
    rod : float
        Rod spring damper, on d/dt (x - s) (elastic model) [N s/m].
    output1_shaft : float
        Output-1 shaft damper, on d/dt (theta1 - i_g phi) (elastic model) [N m s/rad].
    output2_shaft : float
        Output-2 shaft damper, on d/dt (theta2 - phi) (elastic model) [N m s/rad].
    """

    piston: float = Field(ge=0.0)  # [N s/m] sliding of the piston unit in the block
    block: float = Field(ge=0.0)  # [N m s/rad] on block speed
    crank: float = Field(ge=0.0)  # [N m s/rad] on crank speed
    output: float = Field(ge=0.0)  # [N m s/rad] each output shaft, on its own speed
    rod: float = Field(default=0.0, ge=0.0)  # [N s/m] rod spring, on d/dt (x - s)
    output1_shaft: float = Field(default=0.0, ge=0.0)  # [N m s/rad] on d/dt (theta1 - i_g phi)
    output2_shaft: float = Field(default=0.0, ge=0.0)  # [N m s/rad] on d/dt (theta2 - phi)


class Stiffness(_Section):
    """Compliance of the elastic model (the paper's k1, k2, k3); ``inf`` means rigid.

    Every key defaults to ``inf``: a config without ``[stiffness]`` is the rigid engine,
    and the elastic model keeps a coordinate only for each finite spring.

    Attributes
    ----------
    rod : float
        k1, connecting rod between the rod stone (pin A) and the piston unit [N/m].
    output1_shaft : float
        k2, torsion of the output-1 shaft between the gearbox output and output 1 [N m/rad].
    output2_shaft : float
        k3, torsion of the output-2 shaft between the block and output 2 [N m/rad].
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=True, strict=False)

    rod: float = Field(default=math.inf, gt=0.0)
    output1_shaft: float = Field(default=math.inf, gt=0.0)
    output2_shaft: float = Field(default=math.inf, gt=0.0)

    def finite(self) -> tuple[str, ...]:
        """Names of the finite springs, in :data:`SPRINGS` order."""
        return tuple(name for name in SPRINGS if math.isfinite(getattr(self, name)))


class Environment(_Section):
    """The engine's surroundings.

    Attributes
    ----------
    gravity : float
        Gravitational acceleration along -z [m/s^2]; 0 for a horizontal plane of motion.
    """

    gravity: float = Field(ge=0.0, le=1000.0)


class Initial(_Section):
    """Initial state: block angle [rad] (0 = TDC of cylinder 1) and speed [rad/s].

    ``springs`` sets the elastic model's initial deflections: ``"quasi_static"`` (the
    deflections that carry the initial loads, with their rates, so the springs start on the
    slow motion) or ``"unstretched"`` (zero deflection and deflection rate).

    Attributes
    ----------
    phi_block : float
        Block angle at t = 0 [rad]; 0 is the top dead centre of cylinder 1.
    omega_block : float
        Block speed at t = 0 [rad/s].
    springs : {"quasi_static", "unstretched"}
        The elastic model's initial deflections: those that carry the initial loads, or
        none.
    """

    phi_block: float
    omega_block: float
    springs: Literal["quasi_static", "unstretched"] = "quasi_static"


class Simulation(_Section):
    """Integration settings.

    Attributes
    ----------
    t_end : float
        Simulated time [s].
    output_dt : float
        Sampling interval of the time series [s]; 0 < output_dt <= t_end.
    rtol : float
        Relative tolerance of the integrator [-].
    atol : float
        Absolute tolerance of the integrator, in the states' SI units [-].
    model : {"rigid", "mbs", "elastic", "mbs-compliant"}
        The model that runs: Lagrange (rigid), Exudyn multibody, the elastic model, or
        the multibody model with compliant bearings.
    method : {"DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA"}
        scipy's integrator of the reduced models (the air drive uses LSODA unless Radau
        or BDF is chosen).
    elastic_method : {"auto", "DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA"}
        The elastic model's integrator; ``"auto"`` picks Radau for a stiff, unexcited
        spring and ``method`` otherwise.
    kernel : {"auto", "compiled", "numpy"}
        The right-hand side: compiled with numba, or the numpy reference; ``"auto"``
        compiles where it can.
    max_samples : int
        Most output samples t_end / output_dt + 1 a run may keep [-] (memory bound).
    """

    t_end: float = Field(gt=0.0, le=1.0e6)  # [s]
    output_dt: float = Field(gt=0.0)  # [s]
    rtol: float = Field(ge=RTOL_MIN, lt=1.0)
    atol: float = Field(gt=0.0)
    model: Literal["rigid", "mbs", "elastic", "mbs-compliant"]
    method: Literal["DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA"] = "DOP853"
    elastic_method: Literal["auto", "DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA"] = "auto"
    kernel: Literal["auto", "compiled", "numpy"] = "auto"  # right-hand side (numba or reference)
    max_samples: int = Field(default=MAX_SAMPLES_DEFAULT, ge=2, le=MAX_SAMPLES_LIMIT)

    def samples(self) -> float:
        """Output samples of a run, t = 0, output_dt, ... and t_end [-] (inf if uncountable)."""
        ratio = self.t_end / self.output_dt
        if not math.isfinite(ratio):
            return math.inf
        return float(math.ceil(ratio - 1e-9) + 1)  # as rotcyl.results.sample_times

    @model_validator(mode="after")
    def _sampling(self) -> Simulation:
        if self.output_dt > self.t_end:
            raise ValueError(
                f"simulation.output_dt = {self.output_dt} is invalid: "
                f"allowed is 0 < output_dt <= t_end = {self.t_end}"
            )
        samples = self.samples()
        if samples > self.max_samples:
            raise ValueError(
                f"simulation.output_dt = {self.output_dt} with simulation.t_end = {self.t_end} "
                f"gives {samples:.0f} output samples: allowed are at most simulation.max_samples"
                f" = {self.max_samples} (raise it up to {MAX_SAMPLES_LIMIT}; ~0.6 kB of memory "
                "each), or a larger output_dt"
            )
        return self


class EngineConfig(_Section):
    """The full, resolved engine configuration (SI units, radians)."""

    def with_values(self, values: Mapping[str, Any]) -> EngineConfig:
        """A validated copy with ``{"section.key": value}`` changed, checked like ``--set``.

        Raises
        ------
        ConfigError
            An unknown key (the closest one suggested) or a value out of range.

        Examples
        --------
        >>> from rotcyl import preset
        >>> preset("paper").with_values({"geometry.bore": 0.029}).geometry.bore
        0.029
        >>> cfg = preset("shop-air").with_values(
        ...     {"simulation.t_end": 0.5, "pneumatics.supply_pressure": 8.0e5}
        ... )
        >>> cfg.simulation.t_end, cfg.pneumatics.supply_pressure
        (0.5, 800000.0)
        >>> from rotcyl import ConfigError
        >>> try:
        ...     preset("paper").with_values({"geometry.boer": 0.029})
        ... except ConfigError as exc:
        ...     print(exc)  # doctest: +ELLIPSIS
        unknown key geometry.boer; did you mean 'geometry.bore'? (allowed in [geometry]: ...)
        """
        from rotcyl.config.parameters import replace  # the loader builds on these models

        return replace(self, values)

    def with_drive(self, pneumatics: Pneumatics, tank: Tank | None = None) -> EngineConfig:
        """A validated copy whose drive is ``pneumatics`` and ``tank`` (none: constant supply).

        For a run on another drive than the config's (a map point at another supply
        pressure, the tank run's regulator outlet). The other sections are carried over;
        the drive's are dumped and validated again (``model_copy(update=...)`` would skip
        their field checks), and so are this model's own checks (``_drive``).

        Raises
        ------
        ConfigError
            A drive the field checks or this config refuse (one line naming the key).

        Examples
        --------
        >>> from rotcyl import preset
        >>> cfg = preset("pneumobil")
        >>> pn = cfg.pneumatics.model_copy(update={"supply_pressure": 7.0e5})
        >>> cfg.with_drive(pn).pneumatics.supply_pressure, cfg.with_drive(pn).tank
        (700000.0, None)
        """
        from pydantic import ValidationError

        from rotcyl.config.checks import explain  # the loader's wording of a bad value

        data: dict[str, Any] = {name: getattr(self, name) for name in type(self).model_fields}
        data["pneumatics"] = pneumatics.model_dump()
        data["tank"] = tank.model_dump() if tank is not None else None
        try:
            return type(self).model_validate(data)
        except ValidationError as exc:
            raise ConfigError(explain(exc)) from None

    def require_pneumatics(self, who: str) -> Pneumatics:
        """``[pneumatics]``, or a ConfigError that ``who`` (a function's name) needs it."""
        if self.pneumatics is None:
            raise ConfigError(
                f"{who} needs a [pneumatics] section: allowed is a compressed-air config "
                "(e.g. rotcyl.preset('shop-air'))"
            )
        return self.pneumatics

    def require_tank(self, who: str) -> Tank:
        """``[tank]``, or a ConfigError that ``who`` needs ``[pneumatics]`` and ``[tank]``."""
        self.require_pneumatics(who)
        if self.tank is None:
            raise ConfigError(
                f"{who} needs a [tank] section: allowed is a config with [pneumatics] and "
                "[tank] (e.g. rotcyl.preset('pneumobil'))"
            )
        return self.tank

    def constant_supply(self) -> EngineConfig:
        """This config without its ``[tank]`` (itself when it has none)."""
        return self if self.tank is None else self.with_drive(self.require_pneumatics("tank"))

    preset: str | None = None
    geometry: Geometry
    mass: Mass
    transmission: Transmission
    damping: Damping
    stiffness: Stiffness = Field(default_factory=Stiffness)
    bearings: Bearings = Field(default_factory=Bearings)
    friction: Friction = Field(default_factory=Friction)
    environment: Environment
    load: Load
    initial: Initial
    simulation: Simulation
    pneumatics: Pneumatics | None = None
    tank: Tank | None = None
    leakage: Leakage | None = None
    lines: Lines | None = None
    heat: Heat | None = None
    parts: Parts | None = None

    @model_validator(mode="before")
    @classmethod
    def _masses_from_parts(cls, data: Any) -> Any:
        return with_part_masses(data)  # mass.from_parts = true: the masses from [parts]

    vehicle: Vehicle | None = None
    control: Control | None = None

    @model_validator(mode="after")
    def _system(self) -> EngineConfig:  # load laws, vehicle, control across sections
        return check_system(self) or self

    @model_validator(mode="after")
    def _drive(self) -> EngineConfig:
        """The compressed-air drive: rigid or elastic model, and a tank needs its drive."""
        check_needs_drive(self.pneumatics, leakage=self.leakage, lines=self.lines, heat=self.heat)
        if self.pneumatics is None:
            if self.tank is not None:
                raise ValueError(
                    "tank: a [tank] needs a [pneumatics] section to feed; "
                    "allowed are [pneumatics] with [tank], or neither"
                )
            return self
        if self.simulation.model not in ("rigid", "elastic"):
            raise ValueError(
                f"simulation.model = {self.simulation.model!r} is invalid with [pneumatics]: "
                "allowed are 'rigid' and 'elastic' (the drive is not coupled to the mbs model)"
            )
        if self.tank is not None:
            check_tank(self.pneumatics, self.tank)
        return self

    @model_validator(mode="after")
    def _has_inertia(self) -> EngineConfig:
        m, g = self.mass, self.geometry
        r, e = g.crank_radius, g.piston_com_offset
        # smallest reduced inertia over a revolution: the piston term is m_p (2r - |e|)^2 at worst
        j_min = (
            m.block_inertia
            + m.piston_inertia
            + m.aux_stone_inertia
            + 4.0 * m.crank_inertia
            + self.transmission.gear_ratio**2 * m.output1_inertia
            + m.output2_inertia
            + 4.0 * r**2 * m.aux_stone_mass
            + m.piston_mass * (2.0 * r - abs(e)) ** 2
        )
        if not j_min > 0.0:
            raise ValueError(
                "mass: the mechanism has no inertia at some angle; "
                "allowed are masses and inertias >= 0 with at least one body carrying inertia"
            )
        self._elastic_inertia()
        return self

    def _elastic_inertia(self) -> None:
        """Each coordinate the elastic model keeps must carry inertia of its own."""
        m, k = self.mass, self.stiffness
        own = {
            "rod": ("mass.piston_mass", m.piston_mass),
            "output1_shaft": ("mass.output1_inertia", m.output1_inertia),
            "output2_shaft": ("mass.output2_inertia", m.output2_inertia),
        }
        for spring in k.finite():
            key, value = own[spring]
            if not value > 0.0:
                raise ValueError(
                    f"{key} = {value} is invalid with stiffness.{spring} = {getattr(k, spring)}: "
                    f"a finite spring needs a mass behind it; allowed are {key} > 0, "
                    f"or stiffness.{spring} = inf (rigid)"
                )
        r, e = self.geometry.crank_radius, self.geometry.piston_com_offset
        ig = self.transmission.gear_ratio
        # the block coordinate's own inertia, without what the finite springs split off
        j_block = (
            m.block_inertia
            + m.piston_inertia
            + m.aux_stone_inertia
            + 4.0 * m.crank_inertia
            + 4.0 * r**2 * m.aux_stone_mass
            + (0.0 if "output1_shaft" in k.finite() else ig**2 * m.output1_inertia)
            + (0.0 if "output2_shaft" in k.finite() else m.output2_inertia)
            + (0.0 if "rod" in k.finite() else m.piston_mass * (2.0 * r - abs(e)) ** 2)
        )
        if k.finite() and not j_block > 0.0:
            raise ValueError(
                "mass: with finite springs ("
                + ", ".join(f"stiffness.{s}" for s in k.finite())
                + ") the block coordinate has no inertia of its own; allowed are "
                "block, piston, stone or crank inertias > 0, or those springs = inf"
            )

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict of the resolved configuration (JSON/TOML ready).

        A rigid spring (``inf`` stiffness) is written as the string ``"inf"``: JSON has no
        infinity, and :func:`build_config` reads ``"inf"`` back as ``inf``.
        """
        data = self.model_dump(mode="python")
        data["stiffness"] = {k: "inf" if v == math.inf else v for k, v in data["stiffness"].items()}
        if data["parts"] is None:  # a config without [parts] reads and writes as before
            del data["parts"]
        data["mass"].update({"from_parts": True} if self.mass.from_parts else {})
        return data

