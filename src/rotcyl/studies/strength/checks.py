"""One check per part: its stresses over the revolution against its material.

Each function takes the revolution and the parts and returns :class:`PartCheck` rows and
the histories the figures draw (:mod:`.stresses` for the load paths, :mod:`.fatigue`,
:mod:`.buckling`, :mod:`.contact` and :mod:`.bearings` for the criteria). A safety factor
is an allowable over an actual stress (static, fatigue, contact, plain bearing) or load
(buckling, a rolling bearing's C0 / P0 and its life margin (L/L_req)^(1/p)); a part's
``safety_factor`` is the smallest of its factors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.parts import PartMasses, Parts
from rotcyl.errors import ConfigError
from rotcyl.studies.strength import bearings, buckling, contact, fatigue, stresses
from rotcyl.studies.strength.parts import RectangleSection, RoundSection
from rotcyl.studies.strength.revolution import Revolution

#: The factors a row may have, in the order of the CSV columns.
FACTORS: tuple[str, ...] = ("static", "fatigue", "buckling", "contact", "bearing")


@dataclass(frozen=True)
class PartCheck:
    """The check of one part over the revolution.

    Attributes
    ----------
    part : str
        ``rod``, ``pin_A``, ``pin_B``, ``crank_web_A``, ``crank_web_B``, ``crank_shaft``,
        ``rod_stone``, ``aux_stone``, ``piston_1``, ``piston_2``, ``block_bearing``,
        ``crank_bearing``.
    check : str
        What is checked (``axial+bending``, ``bending+shear``, ``contact``, ...).
    material : str
        The material's name (two for a contact: part / counterpart).
    section : str
        Where the stresses are taken.
    peak_force : float
        Largest force on the section [N].
    peak_moment : float
        Largest bending moment [N m] (NaN where none).
    max_stress : float
        Largest von Mises stress, contact or bearing pressure [Pa].
    mean_stress, alternating_stress : float
        sigma'_m, sigma'_a at the worst point, with Kf [Pa] (NaN where no fatigue).
    static_factor, fatigue_factor, buckling_factor, contact_factor, bearing_factor : float or None
        The part's factors [-] (None: not applicable).
    life_revolutions, life_hours : float or None
        A rolling bearing's life L_n [-], [h].
    details : dict
        Everything else (Marin factors, slenderness, half-width, p, v, pv, ...).
    """

    part: str
    check: str
    material: str
    section: str
    peak_force: float
    peak_moment: float
    max_stress: float
    mean_stress: float = math.nan
    alternating_stress: float = math.nan
    static_factor: float | None = None
    fatigue_factor: float | None = None
    buckling_factor: float | None = None
    contact_factor: float | None = None
    bearing_factor: float | None = None
    life_revolutions: float | None = None
    life_hours: float | None = None
    details: dict[str, Any] = field(default_factory=dict)

    def factors(self) -> dict[str, float]:
        """The factors that apply, by name [-]."""
        out = {k: getattr(self, f"{k}_factor") for k in FACTORS}
        return {k: float(v) for k, v in out.items() if v is not None}

    @property
    def safety_factor(self) -> float | None:
        """The smallest factor [-] (None: none applies)."""
        f = self.factors()
        return min(f.values()) if f else None

    @property
    def limited_by(self) -> str:
        """The name of the smallest factor (``""`` when none applies)."""
        f = self.factors()
        return min(f, key=lambda k: f[k]) if f else ""


def _endurance(parts: Parts, group: str, diameter: float | None) -> fatigue.MarinFactors:
    """The part's Marin factors and Se, or a ConfigError naming its material key."""
    name, mat = parts.material_of(group)
    strength = mat.fatigue_strength()
    if strength is None:
        key = parts.material_key(group)
        raise ConfigError(
            f"parts.{key} = {name!r} has no fatigue strength, which the fatigue check of the "
            f"{group} needs: allowed are materials with endurance_limit or endurance_rule "
            "(see 'rotcyl materials'), or a [parts.materials.NAME] with endurance_limit"
        )
    return fatigue.marin(strength, mat.ultimate_strength, parts.surface, diameter, parts.reliability)


def _round_check(
    part: str,
    check: str,
    section: str,
    group: str,
    parts: Parts,
    bending: FloatArray,
    axial: FloatArray | float,
    shear: FloatArray | float,
    size_diameter: float | None,
    notch: float,
    peak_force: float,
    peak_moment: float,
    details: dict[str, Any],
    extra_static: float | None = None,
) -> PartCheck:
    name, mat = parts.material_of(group)
    factors = _endurance(parts, group, size_diameter)
    cyc = fatigue.section_cycle(
        bending,
        axial,
        shear,
        yield_strength=mat.yield_strength,
        ultimate_strength=mat.ultimate_strength,
        endurance=factors.endurance_limit,
        notch_factor=notch,
        criterion=parts.criterion,
    )
    static = cyc.static_factor if extra_static is None else min(cyc.static_factor, extra_static)
    return PartCheck(
        part=part,
        check=check,
        material=name,
        section=section,
        peak_force=peak_force,
        peak_moment=peak_moment,
        max_stress=cyc.max_von_mises,
        mean_stress=cyc.mean,
        alternating_stress=cyc.alternating,
        static_factor=static,
        fatigue_factor=cyc.fatigue_factor,
        details={**details, "marin": factors.to_dict(), "worst_point": cyc.point},
    )


def check_rod(
    rev: Revolution, parts: Parts, masses: PartMasses
) -> tuple[list[PartCheck], dict[str, FloatArray]]:
    """The rod: both halves' roots (axial + bending) and buckling under the peak compression."""
    assert parts.rod_diameter is not None
    loads = stresses.rod_loads(rev, parts, masses)
    sec = RoundSection(parts.rod_diameter, parts.rod_bore)
    fibre = np.array([1.0, -1.0])[:, None]
    name, mat = parts.material_of("rod")
    bent = bool(np.any(loads.moment != 0.0))
    size = fatigue.round_nonrotating_diameter(parts.rod_diameter) if bent else None
    halves = []
    for k in range(2):
        bending = fibre * loads.moment[k] / sec.section_modulus
        halves.append(
            _round_check(
                "rod", "axial+bending+buckling",
                f"root of half {k + 1} at the rod stone", "rod", parts, bending,
                loads.tension[k] / sec.area, 0.0, size, parts.rod_notch_factor,
                float(np.max(np.abs(loads.tension[k]))), float(np.max(np.abs(loads.moment[k]))),
                {"half": k + 1},
            )
        )
    worst = min(halves, key=lambda c: (c.fatigue_factor or math.inf, c.static_factor or math.inf))
    col = buckling.column(
        sec.area, sec.second_moment, parts.buckling_length(), parts.rod_fixity,
        mat.youngs_modulus, mat.yield_strength,
    )
    compression = float(max(np.max(-loads.tension), 0.0))
    buckle = col.critical_load / compression if compression > 0.0 else math.inf
    details = {
        **worst.details,
        "peak_compression_n": compression,
        "peak_tension_n": float(max(np.max(loads.tension), 0.0)),
        "critical_load_n": col.critical_load,
        "slenderness": col.slenderness,
        "transition_slenderness": col.transition,
        "buckling_regime": col.regime,
        "free_length_m": parts.buckling_length(),
        "fixity": parts.rod_fixity,
        "mass_scale": rev.config.mass.piston_mass / masses.unit_mass,
    }
    row = PartCheck(**{**worst.__dict__, "buckling_factor": buckle, "details": details})
    histories = {
        "rod_force_1_n": loads.tension[0],
        "rod_force_2_n": loads.tension[1],
        "rod_moment_1_nm": loads.moment[0],
        "rod_moment_2_nm": loads.moment[1],
        "rod_stress_pa": np.max(
            np.abs(loads.tension / sec.area) + np.abs(loads.moment) / sec.section_modulus, axis=0
        ),
    }
    return [row], histories


def check_pins(rev: Revolution, parts: Parts) -> tuple[list[PartCheck], dict[str, FloatArray]]:
    """Both crank pins at their roots: bending (turning with the crank) and shear."""
    sec = RoundSection(parts.pin_diameter or math.nan)
    arm = 0.5 * (parts.pin_overhang or math.nan)
    _, mat = parts.material_of("pin")
    rows, hist = [], {}
    for pin in ("A", "B"):
        f_par, f_perp = stresses.pin_load(rev, pin)
        force = np.hypot(f_par, f_perp)
        bending = stresses.round_bending(arm * f_par, arm * f_perp, sec.section_modulus)
        tau = sec.max_transverse_shear_factor * float(np.max(force)) / sec.area
        shear_static = mat.yield_strength / (math.sqrt(3.0) * tau) if tau > 0 else math.inf
        length = parts.pin_length or 2.0 * arm
        rows.append(
            _round_check(
                f"pin_{pin}", "bending+shear", "root at the crank web (load at mid-overhang)",
                "pin", parts, bending, 0.0, 0.0, sec.diameter, parts.pin_notch_factor,
                float(np.max(force)), float(np.max(force)) * arm,
                {"max_shear_pa": tau, "bearing_pressure_pa": float(np.max(force)) / (sec.diameter * length)},
                shear_static,
            )
        )
        hist[f"pin_{pin}_force_n"] = force
        hist[f"pin_{pin}_stress_pa"] = np.max(np.abs(bending), axis=0)
    return rows, hist


def check_crank(rev: Revolution, parts: Parts) -> tuple[list[PartCheck], dict[str, FloatArray]]:
    """The web arms at the shaft (corners) and the shaft at bearing E."""
    assert None not in (parts.crank_web_width, parts.crank_web_thickness, parts.crank_shaft_diameter)
    web = RectangleSection(parts.crank_web_width, parts.crank_web_thickness)
    size = fatigue.rectangle_diameter(parts.crank_web_width, parts.crank_web_thickness)
    corners = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, 1.0], [-1.0, -1.0]])
    rows, hist = [], {}
    for pin in ("A", "B"):
        ld = stresses.arm_loads(rev, parts, pin)
        bending = (
            corners[:, :1] * ld.in_plane / web.in_plane_modulus
            + corners[:, 1:] * ld.out_of_plane / web.out_of_plane_modulus
        )
        shear = web.torsion_stress(1.0) * ld.torque  # linear in the torque
        rows.append(
            _round_check(
                f"crank_web_{pin}", "bending+pull+torsion", f"arm to pin {pin} at the shaft",
                "crank", parts, bending, ld.pull / web.area, shear, size, parts.crank_notch_factor,
                float(np.max(np.abs(ld.pull))),
                float(np.max(np.hypot(ld.in_plane, ld.out_of_plane))), {},
            )
        )
        hist[f"crank_web_{pin}_stress_pa"] = np.max(
            np.abs(bending + ld.pull / web.area), axis=0
        )
    shaft = RoundSection(parts.crank_shaft_diameter)
    m_par, m_perp, torque = stresses.shaft_loads(rev, parts)
    bending = stresses.round_bending(m_par, m_perp, shaft.section_modulus)
    tau = torque / shaft.torsion_modulus
    rows.append(
        _round_check(
            "crank_shaft", "bending+torsion", "shaft at the centre of bearing E", "crank", parts,
            bending, 0.0, tau, parts.crank_shaft_diameter, parts.crank_notch_factor,
            float(np.max(stresses.bearing_load(rev, "E"))), float(np.max(np.hypot(m_par, m_perp))),
            {"peak_torque_nm": float(np.max(np.abs(torque)))},
        )
    )
    hist["crank_shaft_stress_pa"] = np.max(np.sqrt(bending**2 + 3.0 * tau**2), axis=0)
    return rows, hist


def check_stones(rev: Revolution, parts: Parts) -> tuple[list[PartCheck], dict[str, FloatArray]]:
    """Each stone's end contacts on its groove's flank (Hertz line contact)."""
    assert parts.stone_length is not None and parts.stone_thickness is not None
    assert parts.stone_crown_radius is not None
    s_name, s_mat = parts.material_of("stone")
    p_name, p_mat = parts.material_of("plate")
    modulus = contact.contact_modulus(
        s_mat.youngs_modulus, s_mat.poisson_ratio, p_mat.youngs_modulus, p_mat.poisson_ratio
    )
    radius = contact.relative_radius(parts.stone_crown_radius)
    weaker = min(s_mat.yield_strength, p_mat.yield_strength)
    allowed = contact.YIELD_PRESSURE_FACTOR * weaker
    rows, hist = [], {}
    stones = ("aux",) if parts.piston_guide == "pistons" else ("rod", "aux")
    for stone in stones:
        ends = stresses.stone_end_loads(rev, stone, parts.stone_length)
        hz = contact.line_contact(ends, parts.stone_thickness, radius, modulus)
        k = np.unravel_index(int(np.argmax(hz.peak_pressure)), hz.peak_pressure.shape)
        p0 = float(hz.peak_pressure[k])
        rows.append(
            PartCheck(
                part=f"{stone}_stone",
                check="contact",
                material=f"{s_name} / {p_name}",
                section="end contacts of the crowned flank on the groove",
                peak_force=float(np.max(np.abs(ends))),
                peak_moment=math.nan,
                max_stress=p0,
                contact_factor=allowed / p0 if p0 > 0.0 else math.inf,
                details={
                    "half_width_m": float(hz.half_width[k]),
                    "max_shear_pa": float(hz.max_shear[k]),
                    "shear_depth_m": float(hz.shear_depth[k]),
                    "contact_modulus_pa": modulus,
                    "allowed_peak_pressure_pa": allowed,
                    "limited_by_surface": "stone" if s_mat.yield_strength <= p_mat.yield_strength else "plate",
                },
            )
        )
        hist[f"{stone}_stone_pressure_pa"] = np.max(hz.peak_pressure, axis=0)
        hist[f"{stone}_stone_half_width_m"] = np.max(hz.half_width, axis=0)
    return rows, hist


def check_pistons(
    rev: Revolution, parts: Parts, masses: PartMasses
) -> tuple[list[PartCheck], dict[str, FloatArray]]:
    """The pistons on their bores when they guide the unit (``piston_guide = "pistons"``)."""
    assert parts.piston_length is not None
    loads = stresses.rod_loads(rev, parts, masses)
    assert loads.guide is not None
    pi_name, pi_mat = parts.material_of("piston")
    c_name, c_mat = parts.material_of("cylinder")
    allowed = min(pi_mat.yield_strength, c_mat.yield_strength)
    area = rev.config.geometry.bore * parts.piston_length
    rows, hist = [], {}
    for k in range(2):
        p = np.abs(loads.guide[k]) / area
        peak = float(np.max(p))
        rows.append(
            PartCheck(
                part=f"piston_{k + 1}", check="bearing pressure", material=f"{pi_name} / {c_name}",
                section="skirt on the bore (projected area)", peak_force=float(np.max(np.abs(loads.guide[k]))),
                peak_moment=math.nan, max_stress=peak,
                bearing_factor=allowed / peak if peak > 0.0 else math.inf,
                details={"allowed_pressure_pa": allowed},
            )
        )
        hist[f"piston_{k + 1}_pressure_pa"] = p
    return rows, hist


def check_bearings(rev: Revolution, parts: Parts) -> tuple[list[PartCheck], dict[str, FloatArray]]:
    """Bearing O (block) and E (crank): rating life or p, v, pv."""
    rows, hist = [], {}
    for joint, key in (("O", "block_bearing"), ("E", "crank_bearing")):
        kind = getattr(parts, key)
        if kind is None:
            continue
        load = stresses.bearing_load(rev, joint)
        speed = stresses.bearing_speed(joint, rev.speed)
        hist[f"{key}_load_n"] = load

        def get(name: str, key: str = key) -> Any:
            return getattr(parts, f"{key}_{name}")

        if kind == "rolling":
            rc = bearings.rolling_check(
                load, speed, get("dynamic_rating"), get("static_rating"), get("elements"),
                get("reliability"), parts.required_life,
            )
            factors = [f for f in (rc.static_factor, rc.life_factor) if f is not None]
            rows.append(
                PartCheck(
                    part=key, check="rolling", material="", section=f"bearing {joint}",
                    peak_force=rc.peak_load, peak_moment=math.nan, max_stress=math.nan,
                    bearing_factor=min(factors) if factors else None,
                    life_revolutions=rc.life_revolutions, life_hours=rc.life_hours,
                    details={"equivalent_load_n": rc.equivalent_load, "life_exponent": rc.exponent,
                             "reliability": get("reliability"), "a1": rc.a1, "speed_rad_s": speed,
                             "l10_revolutions": rc.life_revolutions / rc.a1,
                             "l10_hours": rc.life_hours / rc.a1,
                             "static_factor": rc.static_factor, "life_factor": rc.life_factor},
                )
            )
        else:
            pc = bearings.plain_check(
                load, speed, get("width"), get("diameter"), get("max_pressure"),
                get("max_speed"), get("max_pv"),
            )
            rows.append(
                PartCheck(
                    part=key, check="plain", material="", section=f"bearing {joint}",
                    peak_force=float(np.max(load)), peak_moment=math.nan,
                    max_stress=pc.peak_pressure, bearing_factor=pc.factor,
                    details={"sliding_speed_m_s": pc.sliding_speed, "peak_pv_pa_m_s": pc.peak_pv,
                             "pressure_factor": pc.pressure_factor, "speed_factor": pc.speed_factor,
                             "pv_factor": pc.pv_factor, "speed_rad_s": speed},
                )
            )
    return rows, hist
