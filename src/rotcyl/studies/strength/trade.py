"""Material trade study: every combination of part materials at the operating point.

Each option is the config with its parts' materials set (``parts.<part>_material``) and
``mass.from_parts = true``, so a material moves the masses and the dynamics. With
``friction_from_materials`` (the default) the friction coefficients follow the materials'
classes through the table's friction pairs, as the paper's couples and ``rotcyl losses``
read them: ``friction.guide`` from the pistons on the cylinders (the paper's f_A),
``friction.pin`` from the stones on the plate (f_B); the pins' friction radius is their
radius (``friction.pin_radius``, when the config has none) and, when the guide has
friction and ``geometry.guide_length`` is not set, the guide length is the stone's length
(the rod stone guides the unit) or the rod's (``piston_guide = "pistons"``).

Each option reports its moving mass (piston unit and auxiliary stone) [kg], the
revolution-mean reduced inertia [kg m^2], the simulated mechanical efficiency (the steady
cycle's shaft over indicated work with an air drive, else output over drive work at
constant speed), the smallest safety factor and its part, and the shortest bearing life.
An option is on the Pareto front when no other is at least as good in every objective
(lighter, stronger, more efficient, longer-lived) and better in one.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.config.materials import MATERIAL_PARTS, MaterialTable
from rotcyl.config.parts import MATERIAL_KEYS, Parts
from rotcyl.config.sections import EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.results import Saveable

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    from matplotlib.figure import Figure

#: Combinations a trade study may hold.
MAX_OPTIONS = 200


@dataclass(frozen=True)
class TradeOption:
    """One material combination at the operating point.

    Attributes
    ----------
    label : str
        The set's name, or ``part=material`` items joined by ``,``.
    materials : dict of str to str
        The material of each part varied.
    moving_mass : float
        Piston unit plus auxiliary stone [kg].
    reduced_inertia : float
        Mean reduced inertia J over the revolution [kg m^2].
    mechanical_efficiency : float or None
        [-] (None: no output work, or not steady).
    friction_guide, friction_pin : float
        The coefficients used [-].
    speed : float
        Block speed of the operating point [rad/s].
    min_safety_factor : float
        The weakest part's factor [-].
    limiting_part, limiting_check : str
    shortest_life_hours : float
        [h] (NaN without a rolling bearing).
    life_part : str
    pareto : bool
        On the Pareto front.
    """

    label: str
    materials: dict[str, str]
    moving_mass: float
    reduced_inertia: float
    mechanical_efficiency: float | None
    friction_guide: float
    friction_pin: float
    speed: float
    min_safety_factor: float
    limiting_part: str
    limiting_check: str
    shortest_life_hours: float
    life_part: str
    pareto: bool = False


#: The [parts] group of each part a material set names (cylinders and plate have none).
GROUP_OF: dict[str, str] = {
    "rod": "rod", "pins": "pin", "crank": "crank", "stones": "stone", "pistons": "piston",
}


def _dimensioned(parts: Parts, part: str) -> bool:
    return part not in GROUP_OF or parts.has(GROUP_OF[part])


def _options(
    parts: Parts,
    table: MaterialTable,
    materials: Mapping[str, Sequence[str]] | None,
    sets: str | Sequence[str] | Mapping[str, Mapping[str, str]] | None,
) -> list[tuple[str, dict[str, str]]]:
    out: list[tuple[str, dict[str, str]]] = []
    if isinstance(sets, str):
        sets = ["steel", "prototype", "bronze"] if sets == "paper" else [sets]
    if isinstance(sets, Mapping):
        for name, entry in sets.items():
            out.append((str(name), {str(k): str(v) for k, v in entry.items()}))
    elif sets is not None:
        for name in sets:
            if name not in table.sets:
                raise ConfigError(
                    f"sets = {name!r} is unknown: allowed are 'paper' or {', '.join(table.sets)}"
                )
            entry = {k: v for k, v in table.sets[name].items() if k != "description"}
            out.append((name, entry))
    # a set names every part; keep those the config dimensions (a material of a part
    # without its keys would be a part without its size)
    out = [(label, {p: m for p, m in chosen.items() if _dimensioned(parts, p)})
           for label, chosen in out]
    if materials:
        varied = list(materials)
        for combo in itertools.product(*(list(materials[p]) for p in varied)):
            chosen = dict(zip(varied, combo, strict=True))
            out.append((",".join(f"{p}={m}" for p, m in chosen.items()), chosen))
    if not out:
        raise ConfigError("trade() needs materials or sets: allowed is at least one option")
    if len(out) > MAX_OPTIONS:
        raise ConfigError(
            f"trade() has {len(out)} combinations: allowed are at most {MAX_OPTIONS}"
        )
    for _label, chosen in out:
        for part, name in chosen.items():
            if part not in MATERIAL_PARTS:
                raise ConfigError(
                    f"materials part {part!r} is unknown: allowed are {', '.join(MATERIAL_PARTS)}"
                )
            table.get(name, f"materials {part}")
    return out


def _material(parts: Parts, chosen: Mapping[str, str], part: str) -> str | None:
    return chosen.get(part) or getattr(parts, MATERIAL_KEYS[part]) or parts.material


def _friction_values(
    config: EngineConfig, parts: Parts, table: MaterialTable, chosen: Mapping[str, str]
) -> dict[str, Any]:
    """The friction keys of one option from its materials' pairs (module docstring)."""
    values: dict[str, Any] = {}
    for couple, (a, b), key in (
        ("guide", ("pistons", "cylinders"), "friction.guide"),
        ("pin", ("stones", "plate"), "friction.pin"),
    ):
        names = (_material(parts, chosen, a), _material(parts, chosen, b))
        if names[0] is None or names[1] is None:
            missing = a if names[0] is None else b
            raise ConfigError(
                f"missing key parts.{MATERIAL_KEYS[missing]}: the {couple} friction needs the "
                f"{a}' and the {b}' materials"
            )
        classes = [table.materials[n].friction_class for n in names]
        pair = table.coefficient(couple, str(classes[0]), str(classes[1]))
        if pair is None:
            known = "; ".join(
                f"{'/'.join(p.surfaces)}" for p in table.pairs if p.couple == couple
            )
            raise ConfigError(
                f"no {couple} friction pair for {a} {names[0]!r} ({classes[0]}) on {b} "
                f"{names[1]!r} ({classes[1]}): allowed are the pairs {known}, or "
                "friction_from_materials=False (the config's [friction])"
            )
        values[key] = pair.coefficient
    if config.friction.pin_radius == 0.0 and parts.pin_diameter is not None:
        values["friction.pin_radius"] = 0.5 * parts.pin_diameter
    if config.geometry.guide_length is None and values["friction.guide"] > 0.0:
        length = parts.rod_length if parts.piston_guide == "pistons" else parts.stone_length
        if length is not None:
            values["geometry.guide_length"] = length
    return values


def option_config(
    config: EngineConfig,
    chosen: Mapping[str, str],
    friction_from_materials: bool = True,
) -> EngineConfig:
    """``config`` with the materials ``chosen`` (part -> name), ``mass.from_parts`` and the
    friction of the materials (module docstring)."""
    from rotcyl.studies.strength.study import require_parts

    parts = require_parts(config)
    values: dict[str, Any] = {f"parts.{MATERIAL_KEYS[p]}": m for p, m in chosen.items()}
    values["mass.from_parts"] = True
    if friction_from_materials:
        values.update(_friction_values(config, parts, parts.table(), chosen))
    return config.with_values(values)


def _pareto(options: list[TradeOption]) -> list[bool]:
    def objectives(o: TradeOption) -> list[float]:
        eff = o.mechanical_efficiency
        return [
            -o.moving_mass,
            o.min_safety_factor if math.isfinite(o.min_safety_factor) else math.inf,
            -math.inf if eff is None else eff,
            o.shortest_life_hours if math.isfinite(o.shortest_life_hours) else math.inf,
        ]

    obj = [objectives(o) for o in options]
    front = []
    for i, a in enumerate(obj):
        dominated = any(
            all(bj >= aj for aj, bj in zip(a, b, strict=True))
            and any(bj > aj for aj, bj in zip(a, b, strict=True))
            for j, b in enumerate(obj)
            if j != i
        )
        front.append(not dominated)
    return front


@dataclass(frozen=True)
class TradeStudy(Saveable):
    """Material combinations compared at the operating point: the result of :func:`trade`.

    Attributes
    ----------
    config : EngineConfig
        The configuration traded on.
    options : tuple of TradeOption
        One per combination, in the order given (sets first).
    wall_time : float
        [s]
    """

    config: EngineConfig = field(repr=False)
    options: tuple[TradeOption, ...]
    wall_time: float = 0.0

    @property
    def front(self) -> tuple[TradeOption, ...]:
        """The options on the Pareto front."""
        return tuple(o for o in self.options if o.pareto)

    @property
    def message(self) -> str:
        """The one line ``rotcyl trade`` prints."""
        best = max(self.options, key=lambda o: o.min_safety_factor)
        light = min(self.options, key=lambda o: o.moving_mass)
        return (
            f"trade of {len(self.options)} options, {len(self.front)} on the Pareto front; "
            f"strongest {best.label} (safety factor {best.min_safety_factor:.3g}), lightest "
            f"{light.label} ({light.moving_mass:.3g} kg)"
        )

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document."""
        from rotcyl.studies.strength.files_grid import trade_summary

        return trade_summary(self)

    def to_pandas(self) -> pandas.DataFrame:
        """``trade.csv`` as a DataFrame indexed by ``label``; units in ``attrs["units"]``."""
        from rotcyl.studies.strength.files_grid import trade_frame

        return trade_frame(self)

    def plot(self) -> Figure:
        """The figure ``figures/trade.png``."""
        from rotcyl.studies.strength.figures import plot_trade

        return plot_trade(self)

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write ``trade.csv``, ``summary.json`` and ``figures/trade.png``."""
        from rotcyl.studies.strength.files_grid import write_trade

        write_trade(self, Path(folder), figures)


def trade(
    config: EngineConfig,
    materials: Mapping[str, Sequence[str]] | None = None,
    *,
    sets: str | Sequence[str] | Mapping[str, Mapping[str, str]] | None = None,
    speed: float | None = None,
    friction_from_materials: bool = True,
) -> TradeStudy:
    """Every combination of part materials, and the named sets, at the operating point.

    Parameters
    ----------
    config : EngineConfig
        With ``[parts]`` holding the rod, pistons and stones (``mass.from_parts``).
    materials : mapping of str to sequence of str, optional
        Part (``rod``, ``pins``, ``crank``, ``stones``, ``pistons``, ``cylinders``,
        ``plate``) to the materials tried; every combination is an option.
    sets : str, sequence of str or mapping, optional
        ``"paper"`` (the paper's steel, prototype and bronze sets), names of the table's
        sets, or ``{name: {part: material}}``.
    speed : float, optional
        Block speed [rad/s]; default each option's operating point.
    friction_from_materials : bool
        Set ``friction.guide`` and ``friction.pin`` from the materials' pairs.

    Raises
    ------
    ConfigError
        No option, too many, an unknown part, material or set, a missing friction pair.
    """
    from rotcyl.rigid.numeric import RigidModel
    from rotcyl.studies.strength.study import require_parts, strength

    started = time.perf_counter()
    parts = require_parts(config)
    listed = _options(parts, parts.table(), materials, sets)
    options = []
    phi = np.linspace(0.0, 2.0 * math.pi, 360, endpoint=False)
    for label, chosen in listed:
        cfg = option_config(config, chosen, friction_from_materials)
        report = strength(cfg, speed)
        weakest, life = report.weakest, report.shortest_life
        options.append(
            TradeOption(
                label=label,
                materials=dict(chosen),
                moving_mass=cfg.mass.piston_mass + cfg.mass.aux_stone_mass,
                reduced_inertia=float(np.mean(RigidModel(cfg).terms(phi).J)),
                mechanical_efficiency=report.revolution.mechanical_efficiency,
                friction_guide=cfg.friction.guide,
                friction_pin=cfg.friction.pin,
                speed=report.speed,
                min_safety_factor=math.nan if weakest is None else float(weakest.safety_factor or math.nan),
                limiting_part="" if weakest is None else weakest.part,
                limiting_check="" if weakest is None else weakest.limited_by,
                shortest_life_hours=math.nan if life is None else float(life.life_hours or math.nan),
                life_part="" if life is None else life.part,
            )
        )
    front = _pareto(options)
    marked = tuple(
        TradeOption(**{**o.__dict__, "pareto": on}) for o, on in zip(options, front, strict=True)
    )
    return TradeStudy(config, marked, time.perf_counter() - started)
