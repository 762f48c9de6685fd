"""Materials of the parts: the shipped table (``materials.toml``) and user materials.

A :class:`Material` holds what the strength study needs of a material, each value in SI
units with its source: density [kg/m^3], Young's modulus and the strengths [Pa], Poisson's
ratio [-], and the fatigue strength of a polished rotating-beam specimen, Se' [Pa], either
measured (``endurance_limit``, at ``endurance_cycles`` where the material has no true
endurance limit) or by a rule (``endurance_rule = "steel"``: Se' = 0.5 Sut for
Sut <= 1400 MPa, 700 MPa above; Budynas and Nisbett, Shigley's Mechanical Engineering
Design, 10th ed., 2015, Eq. 6-8). A material with neither has no fatigue strength, and a
part of it cannot be checked for fatigue.

The shipped table also holds friction coefficients by pair of surfaces
(:class:`FrictionPair`, for the material trade study) and the paper's three material sets.
:func:`shipped_table` reads it once; :func:`material_table` adds a config's user materials
(``[parts.materials.NAME]``, which may not reuse a shipped name).
"""

from __future__ import annotations

import functools
import json
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from rotcyl.errors import ConfigError

#: Shigley's rule for steels: Se' = 0.5 Sut up to this Sut, and this / 2 above [Pa].
STEEL_RULE_LIMIT = 1400.0e6
#: A material name: a bare TOML key (letters, digits, ``-`` and ``_``).
NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]{0,59}")
#: The parts a material set (and the trade study) names a material for.
MATERIAL_PARTS: tuple[str, ...] = (
    "rod",
    "pins",
    "crank",
    "stones",
    "pistons",
    "cylinders",
    "plate",
)


class Material(BaseModel):
    """One material: density, elasticity, strengths and fatigue strength (SI units).

    Attributes
    ----------
    description : str
        What it is (grade, condition).
    friction_class : str or None
        The surface's class in the friction pairs (``steel``, ``ptfe``, ...).
    density : float
        [kg/m^3]
    youngs_modulus : float
        E [Pa]
    poisson_ratio : float
        nu [-]
    yield_strength, ultimate_strength : float
        Sy, Sut [Pa] (a brittle material: its tensile strength for both).
    endurance_limit : float or None
        Se' of a polished rotating-beam specimen [Pa].
    endurance_cycles : float or None
        The cycles at which ``endurance_limit`` holds, for a material without a true
        endurance limit [-]; None: an endurance limit (infinite life).
    endurance_rule : {"steel"} or None
        Derive Se' from Sut (module docstring) instead of ``endurance_limit``.
    sources : dict of str to str
        The source of each value, by field name.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=True)

    description: str = ""
    friction_class: str | None = None
    density: float = Field(gt=0.0, le=1.0e5)
    youngs_modulus: float = Field(gt=0.0, le=1.0e13)
    poisson_ratio: float = Field(ge=0.0, lt=0.5)
    yield_strength: float = Field(gt=0.0, le=1.0e11)
    ultimate_strength: float = Field(gt=0.0, le=1.0e11)
    endurance_limit: float | None = Field(default=None, gt=0.0, le=1.0e11)
    endurance_cycles: float | None = Field(default=None, ge=1.0e3, le=1.0e12)
    endurance_rule: Literal["steel"] | None = None
    sources: dict[str, str] = Field(default_factory=dict)

    def __hash__(self) -> int:  # hashable like the other frozen sections (sources is a dict)
        return hash(json.dumps(self.model_dump(), sort_keys=True))

    @model_validator(mode="before")
    @classmethod
    def _numbers(cls, data: Any) -> Any:
        """Integers are numbers too (TOML ``210e9`` and ``7850`` alike)."""
        if isinstance(data, Mapping):
            return {
                k: float(v) if isinstance(v, int) and not isinstance(v, bool) else v
                for k, v in data.items()
            }
        return data

    @model_validator(mode="after")
    def _consistent(self) -> Material:
        if self.yield_strength > self.ultimate_strength:
            raise ValueError(
                f"yield_strength = {self.yield_strength:g} Pa exceeds ultimate_strength = "
                f"{self.ultimate_strength:g} Pa: allowed is yield_strength <= ultimate_strength"
            )
        if self.endurance_limit is not None and self.endurance_rule is not None:
            raise ValueError(
                "endurance_limit and endurance_rule are both given: allowed is one of them"
            )
        if self.endurance_cycles is not None and self.endurance_limit is None:
            raise ValueError("endurance_cycles needs endurance_limit (the strength at them)")
        return self

    def fatigue_strength(self) -> float | None:
        """Se' [Pa]: the measured value, the rule's, or None when the material has neither."""
        if self.endurance_limit is not None:
            return self.endurance_limit
        if self.endurance_rule == "steel":
            return min(0.5 * self.ultimate_strength, 0.5 * STEEL_RULE_LIMIT)
        return None


class FrictionPair(BaseModel):
    """The friction coefficient of one couple between two surface classes.

    Attributes
    ----------
    couple : {"guide", "pin"}
        The couple: ``guide`` the pistons in their cylinders (``friction.guide``), ``pin``
        the stones in the plate (``friction.pin``).
    surfaces : tuple of str
        The two friction classes, in either order.
    coefficient : float
        Coulomb coefficient [-].
    source : str
        Where it comes from.
    """

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    couple: Literal["guide", "pin"]
    surfaces: tuple[str, str]
    coefficient: float = Field(ge=0.0, le=2.0)
    source: str

    def joins(self, a: str, b: str) -> bool:
        """Whether this pair is between the classes ``a`` and ``b`` (either order)."""
        return sorted(self.surfaces) == sorted((a, b))


@dataclass(frozen=True)
class MaterialTable:
    """Materials by name, the friction pairs and the named material sets.

    Attributes
    ----------
    materials : dict of str to Material
        Every material, shipped ones first.
    pairs : tuple of FrictionPair
        Friction coefficients by couple and pair of surfaces.
    sets : dict of str to dict
        Named material sets: ``{"description": ..., part: material name}`` for the parts of
        :data:`MATERIAL_PARTS`.
    user : tuple of str
        The names that came from the config (``[parts.materials]``).
    """

    materials: dict[str, Material]
    pairs: tuple[FrictionPair, ...]
    sets: dict[str, dict[str, str]]
    user: tuple[str, ...] = ()

    def get(self, name: str, key: str) -> Material:
        """The material ``name``, or a ConfigError naming ``key`` and the names allowed."""
        if name not in self.materials:
            raise ConfigError(
                f"{key} = {name!r} is unknown: allowed are the materials of 'rotcyl materials' "
                f"({', '.join(self.materials)}) or a [parts.materials.NAME] of the config"
            )
        return self.materials[name]

    def coefficient(self, couple: str, a: str, b: str) -> FrictionPair | None:
        """The friction pair of ``couple`` between classes ``a`` and ``b`` (None: not known)."""
        return next((p for p in self.pairs if p.couple == couple and p.joins(a, b)), None)


def _read(document: Mapping[str, Any], label: str) -> dict[str, Material]:
    out: dict[str, Material] = {}
    for name, entry in document.items():
        if not NAME.fullmatch(str(name)):
            raise ConfigError(
                f"{label}.{name!r} is an invalid material name: allowed are letters, digits, "
                "'-' and '_' (at most 60)"
            )
        try:
            out[str(name)] = Material.model_validate(entry)
        except ValidationError as exc:
            err = exc.errors(include_url=False)[0]
            where = ".".join(str(p) for p in err["loc"])
            msg = str(err["msg"]).removeprefix("Value error, ")
            raise ConfigError(f"{label}.{name}{'.' + where if where else ''}: {msg}") from None
    return out


@functools.lru_cache(maxsize=1)
def shipped_table() -> MaterialTable:
    """The table shipped with rotcyl (``rotcyl/config/materials.toml``), read and checked once."""
    text = (resources.files("rotcyl.config") / "materials.toml").read_text(encoding="utf-8")
    doc = tomllib.loads(text)
    materials = _read(doc["materials"], "materials")
    pairs = tuple(FrictionPair.model_validate({**p, "surfaces": tuple(p["surfaces"])})
                  for p in doc["friction_pairs"])
    sets = {name: dict(entry) for name, entry in doc["sets"].items()}
    for name, entry in sets.items():
        for part, material in entry.items():
            if part != "description" and material not in materials:  # pragma: no cover
                raise ConfigError(f"sets.{name}.{part} = {material!r} is not in the table")
    return MaterialTable(materials=materials, pairs=pairs, sets=sets)


def material_table(user: Mapping[str, Material] | None = None) -> MaterialTable:
    """The shipped table with the user materials ``user`` added (a name may not repeat).

    Raises
    ------
    ConfigError
        A user material that reuses a shipped name.
    """
    base = shipped_table()
    if not user:
        return base
    for name in user:
        if name in base.materials:
            raise ConfigError(
                f"parts.materials.{name} reuses a shipped material's name: allowed are new "
                "names (the shipped entry keeps its sourced values)"
            )
    return MaterialTable(
        materials={**base.materials, **user},
        pairs=base.pairs,
        sets=base.sets,
        user=tuple(user),
    )
