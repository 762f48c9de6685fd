"""The loss sections of an engine configuration: ``[bearings]`` and ``[friction]``.

``[bearings]`` holds the compliances that decide the statically indeterminate radial load
shared by the bearings at O and E (force method over the loop's joints, see
``docs/conventions.md``). ``[friction]`` holds the friction of every couple, driven by the
reactions the model computes. Both are optional: a config without them has stiff bearings
with the defaults below and no friction, so its motion is that of the frictionless model.

Units: stiffnesses [N/m], radii [m], torques [N m], forces [N], coefficients [-].
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=False)


class Bearings(_Section):
    """Joint compliances of the mechanism's closed loop [N/m].

    The radial load along OE circulates through ground - O - block - guides - sliders -
    pins - crank - E - ground; rigid mechanics leaves it undetermined, and these
    stiffnesses decide it (minimum complementary energy). A ``crank_radial_stiffness`` of
    0 is a bearing at E that carries no radial load (the multibody model's split).

    Attributes
    ----------
    block_radial_stiffness : float
        Radial stiffness of the block bearing at O [N/m].
    crank_radial_stiffness : float
        Radial stiffness of the crank bearing at E [N/m]; 0: E carries no radial load.
    pin_stiffness : float
        Contact stiffness of each crank pin in its stone [N/m].
    guide_stiffness : float
        Contact stiffness of each slider (piston unit, stone) in its groove, normal to the
        groove [N/m].

    The defaults are those of the ``tribo-*`` presets, each with its source there: a
    deep-groove ball bearing of 20-25 mm bore (1e8-5e8 N/m, Harris and Kotzalas, Rolling
    Bearing Analysis, 2006), the Hertz line contact of an 8 mm steel pin (Johnson, Contact
    Mechanics, 1985, Sec. 4.3) and a flat 40 mm steel guide contact (Johnson, Sec. 5.8).
    """

    block_radial_stiffness: float = Field(default=2.0e8, gt=0.0, le=1.0e13)
    crank_radial_stiffness: float = Field(default=2.0e8, ge=0.0, le=1.0e13)
    pin_stiffness: float = Field(default=1.0e8, gt=0.0, le=1.0e13)
    guide_stiffness: float = Field(default=5.0e8, gt=0.0, le=1.0e13)


class Friction(_Section):
    """Friction of every couple, from the loads the model computes (default: none).

    Attributes
    ----------
    block_bearing, block_bearing_radius : float
        Coefficient [-] and friction radius [m] of the bearing at O: torque
        mu r |F_O| against the block's rotation.
    crank_bearing, crank_bearing_radius : float
        Coefficient [-] and friction radius [m] of the bearing at E, against the crank's
        rotation.
    pin, pin_radius : float
        Coefficient [-] and friction radius [m] of both crank pins in their stones,
        against each pin's relative rotation.
    guide : float
        Coefficient [-] of the piston unit and the stone sliding in their grooves: mu |N| against the
        sliding speed, the normal load from the guide normal force and moment spread
        over ``geometry.guide_length``.
    piston_seal_force : float
        Seal friction of each piston at zero pressure difference [N].
    piston_seal_pressure : float
        Seal friction per unit gas force (p - p_a) A of each piston [-] (air drive only).
    valve_plate_torque : float
        Load-independent drag of the valve plate on the block [N m].
    drag_torque : float
        Other load-independent drag on the block [N m].
    gearbox_efficiency : float
        Mesh efficiency of the output-1 gear [-], 1: lossless.
    velocity_scale : float
        Sliding speed [m/s] that regularises Coulomb's sign: the friction force is
        mu N tanh(v / velocity_scale) (for the load-independent couples v = r phi', r the
        crank radius). Smaller is closer to Coulomb and costs more steps at each reversal.
    breakaway : float
        Static over kinetic coefficient ratio [-] (>= 1) that the motion must overcome
        to start from rest.
    """

    block_bearing: float = Field(default=0.0, ge=0.0, le=2.0)
    block_bearing_radius: float = Field(default=0.0, ge=0.0, le=10.0)
    crank_bearing: float = Field(default=0.0, ge=0.0, le=2.0)
    crank_bearing_radius: float = Field(default=0.0, ge=0.0, le=10.0)
    pin: float = Field(default=0.0, ge=0.0, le=2.0)
    pin_radius: float = Field(default=0.0, ge=0.0, le=10.0)
    guide: float = Field(default=0.0, ge=0.0, le=2.0)
    piston_seal_force: float = Field(default=0.0, ge=0.0, le=1.0e6)
    piston_seal_pressure: float = Field(default=0.0, ge=0.0, le=1.0)
    valve_plate_torque: float = Field(default=0.0, ge=0.0, le=1.0e5)
    drag_torque: float = Field(default=0.0, ge=0.0, le=1.0e5)
    gearbox_efficiency: float = Field(default=1.0, gt=0.0, le=1.0)
    velocity_scale: float = Field(default=1.0e-3, gt=0.0, le=10.0)
    breakaway: float = Field(default=1.0, ge=1.0, le=10.0)

    @property
    def any(self) -> bool:
        """True when any couple has friction (the motion differs from the frictionless one)."""
        zero = Friction()
        return any(
            getattr(self, name) != getattr(zero, name)
            for name in type(self).model_fields
            if name not in ("velocity_scale", "breakaway")
        )
