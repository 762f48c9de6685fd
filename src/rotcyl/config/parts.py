"""The ``[parts]`` section: dimensions, materials and bearings of the parts to dimension.

Optional: a config without it is the engine as before, and ``mass.from_parts`` is off.
Each part is a group of keys; a group is checked only when one of its keys is given, and
then its required keys must be given too (one line naming the first missing key):

========  ===========================================================================
group     keys (lengths [m]; ``*_material`` a name of the materials table)
========  ===========================================================================
rod       rod_diameter, rod_length (piston mid-plane to mid-plane); rod_bore, rod_free_length,
          rod_fixity, rod_material, rod_notch_factor
piston    piston_length (of a solid piston of the bore's diameter); piston_material
pin       pin_diameter, pin_overhang (web to pin end); pin_length, pin_material, pin_notch_factor
crank     crank_web_width, crank_web_thickness, crank_shaft_diameter, crank_shaft_overhang;
          crank_material, crank_notch_factor
stone     stone_length (along its groove), stone_width (across), stone_thickness (along y,
          the contact line), stone_crown_radius (flank profile); stone_material
bearings  block_bearing / crank_bearing = "rolling" (…_dynamic_rating [N]; …_static_rating
          [N], …_elements, …_reliability) or "plain" (…_width, …_diameter, …_max_pressure
          [Pa], …_max_speed [m/s], …_max_pv [Pa m/s])
========  ===========================================================================

``material`` is every part's material unless the part names its own; ``plate_material``
and ``cylinder_material`` are the grooves' and the cylinders' (contact and friction).
User materials go in ``[parts.materials.NAME]`` (:class:`rotcyl.config_materials.Material`).

``mass.from_parts = true`` replaces ``mass.piston_mass``, ``mass.piston_inertia``,
``mass.aux_stone_mass`` and ``mass.aux_stone_inertia`` by the values of
:func:`part_masses`: two solid pistons of the bore's diameter at +-rod_length/2 from the
rod stone, the free rod between them and the stone (rod_length - piston_length -
stone_length in all), and two rectangular stones with the pin's bore through them.

Longer than 400 lines: the section documents each of its ~60 keys with its unit (the one
declaration the configuration page and the unit parser read), beside its group checks.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from rotcyl.config.materials import Material, MaterialTable, material_table

_LENGTH = {"gt": 0.0, "le": 10.0}

#: Each group's keys: (required, optional) without the group prefix's own name.
GROUPS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "rod": (
        ("rod_diameter", "rod_length"),
        ("rod_bore", "rod_free_length", "rod_fixity", "rod_material", "rod_notch_factor"),
    ),
    "piston": (("piston_length",), ("piston_material",)),
    "pin": (("pin_diameter", "pin_overhang"), ("pin_length", "pin_material", "pin_notch_factor")),
    "crank": (
        ("crank_web_width", "crank_web_thickness", "crank_shaft_diameter", "crank_shaft_overhang"),
        ("crank_material", "crank_notch_factor"),
    ),
    "stone": (
        ("stone_length", "stone_width", "stone_thickness", "stone_crown_radius"),
        ("stone_material",),
    ),
}
ROLLING_KEYS = ("dynamic_rating", "static_rating", "elements", "reliability")
PLAIN_KEYS = ("width", "diameter", "max_pressure", "max_speed", "max_pv")
#: The material key of each part a material set or the trade study names.
MATERIAL_KEYS: dict[str, str] = {
    "rod": "rod_material",
    "pins": "pin_material",
    "crank": "crank_material",
    "stones": "stone_material",
    "pistons": "piston_material",
    "cylinders": "cylinder_material",
    "plate": "plate_material",
}


class Parts(BaseModel):
    """Dimensions [m], materials and bearings of the parts (module docstring).

    Attributes
    ----------
    material : str or None
        Every part's material unless the part names its own (a name of ``rotcyl
        materials`` or of ``[parts.materials]``).
    surface : {"ground", "machined", "hot-rolled", "as-forged"}
        Surface finish of the stressed parts (Marin factor ka).
    reliability : float
        Reliability of the fatigue strength [-] (Marin factor ke).
    criterion : {"goodman", "gerber", "soderberg"}
        Fatigue criterion.
    required_life : float or None
        The bearings' required life [h]; if given, it gives their life margin
        (L/L_req)^(1/p).
    piston_guide : {"stone", "pistons"}
        Which part carries the piston unit's guide load: the rod stone in its groove, or
        the pistons in their bores.
    rod_diameter : float or None
        Outer diameter of the rod's section [m].
    rod_bore : float
        Bore of a tubular rod [m]; 0: solid.
    rod_length : float or None
        Rod length from piston mid-plane to piston mid-plane [m].
    rod_free_length : float or None
        Buckling length between lateral supports [m]; default the free rod between a
        piston and the stone.
    rod_fixity : {"pinned", "fixed", "fixed-pinned", "fixed-free"}
        The rod's end fixity for buckling (K = 1, 0.5, 0.699, 2).
    rod_material : str or None
        The rod's material.
    rod_notch_factor : float
        Fatigue stress-concentration factor Kf at the rod's root [-], >= 1.
    piston_length : float or None
        Axial length of a solid piston of the bore's diameter [m].
    piston_material : str or None
        The pistons' material.
    pin_diameter : float or None
        Diameter of both crank pins [m].
    pin_overhang : float or None
        Pin length from the web to the pin's end [m]; the stone's load acts at its middle.
    pin_length : float or None
        The pin's length in its stone, for the bearing pressure [m]; default the overhang.
    pin_material : str or None
        The pins' material.
    pin_notch_factor : float
        Fatigue stress-concentration factor Kf at the pin's root [-], >= 1.
    crank_web_width : float or None
        Width of the web arms' rectangular section, in the plane of the crank [m].
    crank_web_thickness : float or None
        Thickness of the web arms' section, along the axis [m].
    crank_shaft_diameter : float or None
        Diameter of the crankshaft at E [m].
    crank_shaft_overhang : float or None
        From the web's mid-plane to the centre of bearing E [m].
    crank_material : str or None
        The crank's material (web and shaft).
    crank_notch_factor : float
        Fatigue stress-concentration factor Kf of the web and shaft [-], >= 1.
    stone_length : float or None
        Each stone's length along its groove [m].
    stone_width : float or None
        Each stone's width across its groove [m].
    stone_thickness : float or None
        Each stone's thickness along y, the contact line [m].
    stone_crown_radius : float or None
        Radius of the stone's crowned flank in the plane of motion (Hertz contact) [m].
    stone_material : str or None
        The stones' material.
    plate_material : str or None
        The plate whose grooves the stones slide in (contact and friction pair).
    cylinder_material : str or None
        The cylinders (bore pressure with ``piston_guide = "pistons"``, friction pair).
    block_bearing, crank_bearing : {"rolling", "plain"} or None
        The kind of bearing O (block) / E (crank); none: not checked.
    block_bearing_dynamic_rating, crank_bearing_dynamic_rating : float or None
        Rolling: dynamic load rating C from the bearing's catalogue [N].
    block_bearing_static_rating, crank_bearing_static_rating : float or None
        Rolling: static load rating C0 from the catalogue [N].
    block_bearing_elements, crank_bearing_elements : {"ball", "roller"}
        Rolling elements: ISO 281's life exponent p = 3 (ball) or 10/3 (roller).
    block_bearing_reliability, crank_bearing_reliability : float
        Rolling: required reliability of the life [-], 0.90 (L10) to 0.9995.
    block_bearing_width, crank_bearing_width : float or None
        Plain: bearing width [m].
    block_bearing_diameter, crank_bearing_diameter : float or None
        Plain: bearing bore diameter [m].
    block_bearing_max_pressure, crank_bearing_max_pressure : float or None
        Plain: allowable mean pressure p [Pa].
    block_bearing_max_speed, crank_bearing_max_speed : float or None
        Plain: allowable sliding speed v [m/s].
    block_bearing_max_pv, crank_bearing_max_pv : float or None
        Plain: allowable product pv [Pa m/s].
    materials : table
        User materials, ``[parts.materials.NAME]`` (:class:`rotcyl.config.materials.Material`).
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=False)

    material: str | None = None
    surface: Literal["ground", "machined", "hot-rolled", "as-forged"] = "machined"
    reliability: float = Field(default=0.99, ge=0.5, le=0.9999)
    criterion: Literal["goodman", "gerber", "soderberg"] = "goodman"
    required_life: float | None = Field(default=None, gt=0.0, le=1.0e7)
    piston_guide: Literal["stone", "pistons"] = "stone"
    rod_diameter: float | None = Field(default=None, **_LENGTH)
    rod_bore: float = Field(default=0.0, ge=0.0, le=10.0)
    rod_length: float | None = Field(default=None, **_LENGTH)
    rod_free_length: float | None = Field(default=None, **_LENGTH)
    rod_fixity: Literal["pinned", "fixed", "fixed-pinned", "fixed-free"] = "pinned"
    rod_material: str | None = None
    rod_notch_factor: float = Field(default=1.0, ge=1.0, le=10.0)
    piston_length: float | None = Field(default=None, **_LENGTH)
    piston_material: str | None = None
    pin_diameter: float | None = Field(default=None, **_LENGTH)
    pin_overhang: float | None = Field(default=None, **_LENGTH)
    pin_length: float | None = Field(default=None, **_LENGTH)
    pin_material: str | None = None
    pin_notch_factor: float = Field(default=1.0, ge=1.0, le=10.0)
    crank_web_width: float | None = Field(default=None, **_LENGTH)
    crank_web_thickness: float | None = Field(default=None, **_LENGTH)
    crank_shaft_diameter: float | None = Field(default=None, **_LENGTH)
    crank_shaft_overhang: float | None = Field(default=None, ge=0.0, le=10.0)
    crank_material: str | None = None
    crank_notch_factor: float = Field(default=1.0, ge=1.0, le=10.0)
    stone_length: float | None = Field(default=None, **_LENGTH)
    stone_width: float | None = Field(default=None, **_LENGTH)
    stone_thickness: float | None = Field(default=None, **_LENGTH)
    stone_crown_radius: float | None = Field(default=None, **_LENGTH)
    stone_material: str | None = None
    plate_material: str | None = None
    cylinder_material: str | None = None
    block_bearing: Literal["rolling", "plain"] | None = None
    block_bearing_dynamic_rating: float | None = Field(default=None, gt=0.0, le=1.0e9)
    block_bearing_static_rating: float | None = Field(default=None, gt=0.0, le=1.0e9)
    block_bearing_elements: Literal["ball", "roller"] = "ball"
    block_bearing_reliability: float = Field(default=0.9, ge=0.9, le=0.9995)
    block_bearing_width: float | None = Field(default=None, **_LENGTH)
    block_bearing_diameter: float | None = Field(default=None, **_LENGTH)
    block_bearing_max_pressure: float | None = Field(default=None, gt=0.0, le=1.0e10)
    block_bearing_max_speed: float | None = Field(default=None, gt=0.0, le=1.0e3)
    block_bearing_max_pv: float | None = Field(default=None, gt=0.0, le=1.0e12)
    crank_bearing: Literal["rolling", "plain"] | None = None
    crank_bearing_dynamic_rating: float | None = Field(default=None, gt=0.0, le=1.0e9)
    crank_bearing_static_rating: float | None = Field(default=None, gt=0.0, le=1.0e9)
    crank_bearing_elements: Literal["ball", "roller"] = "ball"
    crank_bearing_reliability: float = Field(default=0.9, ge=0.9, le=0.9995)
    crank_bearing_width: float | None = Field(default=None, **_LENGTH)
    crank_bearing_diameter: float | None = Field(default=None, **_LENGTH)
    crank_bearing_max_pressure: float | None = Field(default=None, gt=0.0, le=1.0e10)
    crank_bearing_max_speed: float | None = Field(default=None, gt=0.0, le=1.0e3)
    crank_bearing_max_pv: float | None = Field(default=None, gt=0.0, le=1.0e12)
    materials: dict[str, Material] = Field(default_factory=dict)

    def __hash__(self) -> int:  # a frozen config is a cache key (its dicts are not hashable)
        return hash(json.dumps(self.model_dump(), sort_keys=True))

    @model_validator(mode="before")
    @classmethod
    def _no_text_for_numbers(cls, data: Any) -> Any:
        """A number is a number: no bool and no text (pydantic would read ``"0.01"``)."""
        if not isinstance(data, Mapping):
            return data
        for name, value in data.items():
            field = cls.model_fields.get(name)
            if field is None or name == "materials":
                continue
            number = isinstance(value, int | float) and not isinstance(value, bool)
            if "float" in str(field.annotation) and value is not None and not number:
                raise ValueError(
                    f"parts.{name} has the wrong type ({type(value).__name__} {value!r}): "
                    "expected a finite number"
                )
        return data

    @model_validator(mode="after")
    def _groups(self) -> Parts:
        for group, (required, optional) in GROUPS.items():
            given = [k for k in (*required, *optional) if self._given(k)]
            if not given:
                continue
            for key in required:
                if getattr(self, key) is None:
                    raise ValueError(
                        f"missing key parts.{key}: the {group} is given (parts.{given[0]}), so "
                        f"it needs {', '.join('parts.' + k for k in required)}"
                    )
        for bearing in ("block_bearing", "crank_bearing"):
            self._check_bearing(bearing)
        self._check_shapes()
        table = self.table()
        for group in GROUPS:
            if self.has(group):
                self.material_key(group)  # every part given has a known material
        for key in ("plate_material", "cylinder_material", "material"):
            name = getattr(self, key)
            if name is not None:
                table.get(name, f"parts.{key}")
        return self

    def _given(self, key: str) -> bool:
        """Whether ``key`` holds a value other than its default (a dumped config holds all)."""
        return getattr(self, key) != type(self).model_fields[key].default

    def _check_bearing(self, bearing: str) -> None:
        kind = getattr(self, bearing)
        keys = {f"{bearing}_{k}" for k in (*ROLLING_KEYS, *PLAIN_KEYS)}
        given = sorted(k for k in keys if self._given(k))
        if kind is None:
            if given:
                raise ValueError(
                    f"parts.{given[0]} needs parts.{bearing}: allowed are 'rolling' or 'plain'"
                )
            return
        own, other = (ROLLING_KEYS, PLAIN_KEYS) if kind == "rolling" else (PLAIN_KEYS, ROLLING_KEYS)
        wrong = [f"{bearing}_{k}" for k in other if self._given(f"{bearing}_{k}")]
        if wrong:
            raise ValueError(
                f"parts.{wrong[0]} is invalid with parts.{bearing} = {kind!r}: allowed are "
                + ", ".join(f"parts.{bearing}_{k}" for k in own)
            )
        needed = ("dynamic_rating",) if kind == "rolling" else PLAIN_KEYS
        for k in needed:
            if getattr(self, f"{bearing}_{k}") is None:
                what = "its dynamic load rating C [N]" if k == "dynamic_rating" else k
                raise ValueError(
                    f"missing key parts.{bearing}_{k}: a {kind} bearing needs {what}"
                )

    def _check_shapes(self) -> None:
        if self.rod_diameter is not None and not self.rod_bore < self.rod_diameter:
            raise ValueError(
                f"parts.rod_bore = {self.rod_bore} is invalid: allowed is 0 <= rod_bore < "
                f"parts.rod_diameter = {self.rod_diameter} [m]"
            )
        if self.rod_length is not None and not self.rod_segment() > 0.0:
            raise ValueError(
                f"parts.rod_length = {self.rod_length} is too short: allowed is rod_length > "
                "parts.piston_length + parts.stone_length (a free rod between each piston "
                "and the rod stone)"
            )
        if self.stone_length is not None and self.pin_diameter is not None:
            if not self.pin_diameter < min(self.stone_length, self.stone_width or math.inf):
                raise ValueError(
                    f"parts.pin_diameter = {self.pin_diameter} is invalid: the pin's bore must "
                    "fit in the stone; allowed is pin_diameter < parts.stone_length and "
                    "parts.stone_width"
                )

    # ------------------------------------------------------------------ queries

    def has(self, group: str) -> bool:
        """Whether the group's (required) keys are given."""
        return all(getattr(self, k) is not None for k in GROUPS[group][0])

    def table(self) -> MaterialTable:
        """The shipped materials with this section's user materials."""
        return material_table(self.materials)

    def material_key(self, group: str) -> str:
        """The key that names the material of ``group``, checked against the table."""
        key = f"{group}_material"
        name = getattr(self, key) or self.material
        if name is None:
            raise ValueError(
                f"missing key parts.{key}: the {group} needs a material; give it or "
                "parts.material (see 'rotcyl materials')"
            )
        self.table().get(name, f"parts.{key}" if getattr(self, key) else "parts.material")
        return key if getattr(self, key) else "material"

    def material_of(self, group: str) -> tuple[str, Material]:
        """The name and values of the material of ``group`` (``rod``, ..., ``cylinder``)."""
        key = f"{group}_material"
        name = getattr(self, key, None) or self.material
        if name is None:
            raise ValueError(f"missing key parts.{key}: give it or parts.material")
        return name, self.table().get(name, f"parts.{key}")

    def rod_segment(self) -> float:
        """The free rod between a piston and the rod stone [m]: (rod - piston - stone) / 2."""
        lengths = (self.rod_length or 0.0, self.piston_length or 0.0, self.stone_length or 0.0)
        return 0.5 * (lengths[0] - lengths[1] - lengths[2])

    def buckling_length(self) -> float:
        """The rod's free length between lateral supports [m] (default: :meth:`rod_segment`)."""
        return self.rod_free_length if self.rod_free_length is not None else self.rod_segment()


# --------------------------------------------------------------------------- masses


def solid_cylinder(
    density: float, diameter: float, length: float, bore: float = 0.0
) -> tuple[float, float]:
    """Mass [kg] and inertia about a transverse axis through its centre [kg m^2] of a
    (hollow) cylinder: m = rho pi (D^2 - d^2) L / 4, I = m (3 (R^2 + r^2) + L^2) / 12."""
    mass = density * math.pi * (diameter**2 - bore**2) * length / 4.0
    inertia = mass * (3.0 * (diameter**2 + bore**2) / 4.0 + length**2) / 12.0
    return mass, inertia


def drilled_block(
    density: float, length: float, width: float, thickness: float, hole: float = 0.0
) -> tuple[float, float]:
    """Mass [kg] and inertia about the thickness axis through its centre [kg m^2] of a
    rectangular block with a round hole of diameter ``hole`` along that axis."""
    solid = density * length * width * thickness
    drilled = density * math.pi * hole**2 / 4.0 * thickness
    inertia = solid * (length**2 + width**2) / 12.0 - drilled * hole**2 / 8.0
    return solid - drilled, inertia


@dataclass(frozen=True)
class PartMasses:
    """Masses [kg] and inertias [kg m^2] of the moving parts, from their dimensions.

    ``piston``, ``rod`` and ``stone`` are one piston, the free rod (both sides) and one
    stone; ``unit_mass`` and ``unit_inertia`` the piston unit (about its centre, the rod
    stone); ``stone_inertia`` one stone about its centre.
    """

    piston: float
    piston_own_inertia: float
    rod: float
    stone: float
    stone_inertia: float
    unit_mass: float
    unit_inertia: float
    arm: float  # [m] each piston's centre from the rod stone


def part_masses(parts: Parts, bore: float) -> PartMasses:
    """The masses of the piston unit and the stones from ``parts`` (module docstring).

    Raises
    ------
    ValueError
        When the rod, pistons or stones are not given.
    """
    for group in ("rod", "piston", "stone"):
        if not parts.has(group):
            key = GROUPS[group][0][0]
            raise ValueError(
                f"mass.from_parts = true needs the {group} in [parts]: missing key parts.{key}"
            )
    assert None not in (parts.rod_length, parts.rod_diameter, parts.piston_length)
    assert None not in (parts.stone_length, parts.stone_width, parts.stone_thickness)
    rho = {g: parts.material_of(g)[1].density for g in ("rod", "piston", "stone")}
    piston, piston_i = solid_cylinder(rho["piston"], bore, parts.piston_length)
    segment = parts.rod_segment()
    seg_m, seg_i = solid_cylinder(rho["rod"], parts.rod_diameter, segment, parts.rod_bore)
    centre = 0.5 * parts.stone_length + 0.5 * segment
    stone, stone_i = drilled_block(
        rho["stone"], parts.stone_length, parts.stone_width, parts.stone_thickness,
        parts.pin_diameter or 0.0,
    )
    arm = 0.5 * parts.rod_length
    unit_i = 2.0 * (piston_i + piston * arm**2) + 2.0 * (seg_i + seg_m * centre**2) + stone_i
    return PartMasses(
        piston=piston,
        piston_own_inertia=piston_i,
        rod=2.0 * seg_m,
        stone=stone,
        stone_inertia=stone_i,
        unit_mass=2.0 * piston + 2.0 * seg_m + stone,
        unit_inertia=unit_i,
        arm=arm,
    )


def _plain(section: Any) -> dict[str, Any] | None:
    """A section as a dict (a model's ``from_parts`` too: it is left out of its dump)."""
    if isinstance(section, BaseModel):
        flag = {"from_parts": section.from_parts} if hasattr(section, "from_parts") else {}
        return {**section.model_dump(), **flag}
    return dict(section) if isinstance(section, Mapping) else None


def with_part_masses(data: Any) -> Any:
    """A raw config mapping with the masses of ``mass.from_parts`` filled in.

    Leaves ``data`` as it is when ``mass.from_parts`` is not true, or when ``[parts]`` or
    ``[geometry]`` do not validate (their own checks then report the problem).

    Raises
    ------
    ValueError
        ``mass.from_parts = true`` without ``[parts]``, or without its rod, pistons or stones.
    """
    if not isinstance(data, Mapping):
        return data
    mass = _plain(data.get("mass"))
    if not mass or mass.get("from_parts") is not True:
        return data
    raw = data.get("parts")
    if raw is None:
        raise ValueError(
            "mass.from_parts = true needs a [parts] section: allowed is from_parts = false, "
            "or the rod, pistons and stones in [parts]"
        )
    geometry = _plain(data.get("geometry")) or {}
    try:
        parts = raw if isinstance(raw, Parts) else Parts.model_validate(raw)
        bore = float(geometry["bore"])
    except (ValidationError, KeyError, TypeError, ValueError):
        return data
    masses = part_masses(parts, bore)
    mass.update(
        piston_mass=masses.unit_mass,
        piston_inertia=masses.unit_inertia,
        aux_stone_mass=masses.stone,
        aux_stone_inertia=masses.stone_inertia,
    )
    return {**data, "mass": mass}
