"""The ``shop-air`` operating point, and splitting a config into its engine and drive parts.

:data:`SHOP_AIR_TOML` is the text of the preset the lead will ship (with the
``[pneumatics]`` section once ``EngineConfig`` carries it). It runs the paper's geometry
(stroke 75 mm) on 0.6 MPa absolute workshop air. The choices and their reasons:

* bore 32 mm: the paper preset's value and an ISO 15552 size; each chamber sweeps
  A·S = 60.3 cm^3, 121 cm^3 per block revolution (close to the 100 cm^3 of Huang et
  al. 2013, for the README's plausibility check).
* dead volume 3 cm^3 per chamber (5 % of the swept volume): head clearance plus the
  port passage through the turning plate.
* admission 0 → 120° after the cylinder's TDC (cut-off at 75 % of the stroke: a good
  part of the expansion work at a moderate air use), exhaust 170° → 350° (opens 10°
  before BDC for blow-down; closes 10° before TDC, recompressing the residual air a
  little to cushion the dead volume), 10° cosine ramps. Windows do not overlap.
* ISO 6358 paths: supply C = 1.0 dm^3/(s bar) (a 1/4" valve path), exhaust
  C = 1.5 dm^3/(s bar), b = 0.3 for both (typical catalogue values).
* wall heat transfer h = 50 W/(m^2 K) to a wall at 20 °C: between the adiabatic and
  isothermal limits, as in small pneumatic cylinders.
* masses: estimates for a 32 mm engine (aluminium block 3e-3 kg m^2, piston unit
  0.25 kg) with a 0.05 kg m^2 flywheel on output 2, instead of the paper's unit
  placeholders; a 2 N m load on output 2 with light bearing damping.
"""

from __future__ import annotations

import tomllib
from collections.abc import Iterable, Mapping
from typing import Any

from rotcyl.parameters import EngineConfig, build_config
from rotcyl.pneumatics.config import Pneumatics, Tank

SHOP_AIR_TOML = """\
# shop-air: the paper geometry on 0.6 MPa (absolute) workshop air. Reasons in
# rotcyl.pneumatics.shop_air.
preset = "paper"

[geometry]
bore = 0.032                      # [m] paper preset value; 60.3 cm^3 swept per chamber

[mass]                            # estimates for a 32 mm engine (the paper's are unit placeholders)
block_inertia = 3.0e-3            # [kg m^2] aluminium plate and two cylinders
piston_mass = 0.25                # [kg] two pistons, rod and rod stone
piston_inertia = 8.0e-4           # [kg m^2] about its centre of mass (0.2 m long rod)
aux_stone_mass = 0.05             # [kg]
aux_stone_inertia = 1.0e-6        # [kg m^2]
crank_inertia = 2.0e-4            # [kg m^2]
output1_inertia = 1.0e-3          # [kg m^2] gearbox output
output2_inertia = 0.05            # [kg m^2] a flywheel on the plain output

[damping]
block = 1.0e-3                    # [N m s/rad] bearings

[load]
output2_torque = 2.0              # [N m] resisting load on the plain output

[initial]
phi_block = 0.5                   # [rad] away from a dead centre
omega_block = 0.0                 # [rad/s] start from rest

[simulation]
t_end = 5.0                       # [s]
output_dt = 0.001                 # [s]
rtol = 1e-7
atol = 1e-9
method = "LSODA"                  # the chamber equations are stiff

[pneumatics]
supply_pressure = 6.0e5           # [Pa] absolute
supply_temperature = 293.15       # [K]
ambient_pressure = 1.01325e5      # [Pa]
ambient_temperature = 293.15      # [K]
dead_volume = 3.0e-6              # [m^3] per chamber, 5 % of the swept volume
admission_start = 0.0             # [rad] from the cylinder's TDC
admission_end = 2.0943951023931953   # [rad] 120 deg: cut-off at 75 % of the stroke
exhaust_start = 2.9670597283903604   # [rad] 170 deg: 10 deg blow-down lead
exhaust_end = 6.1086523819801535     # [rad] 350 deg: 10 deg recompression
port_ramp = 0.17453292519943295      # [rad] 10 deg cosine ramps
supply_conductance = 1.0e-8       # [m^3/(s Pa)] = 1.0 dm^3/(s bar)
supply_critical_ratio = 0.3       # [-]
exhaust_conductance = 1.5e-8      # [m^3/(s Pa)] = 1.5 dm^3/(s bar)
exhaust_critical_ratio = 0.3      # [-]
wall_heat_coefficient = 50.0      # [W/(m^2 K)]
wall_temperature = 293.15         # [K]
gas = "ideal"
allow_overlap = false
"""

#: The sections this package adds to a config.
DRIVE_SECTIONS = ("pneumatics", "tank")


def split_config(
    data: Mapping[str, Any], overrides: Iterable[str] = ()
) -> tuple[EngineConfig, Pneumatics | None, Tank | None]:
    """Resolve a parsed TOML mapping into the engine config and its drive sections.

    Until ``EngineConfig`` carries ``[pneumatics]`` and ``[tank]`` itself, they are
    taken out here and validated on their own.

    Parameters
    ----------
    data : mapping
        Parsed TOML.
    overrides : iterable of str
        ``--set`` items for the engine sections.

    Returns
    -------
    config, pneumatics, tank
        ``pneumatics`` and ``tank`` are None when their section is absent.

    Raises
    ------
    ValueError
        From the section validators (pydantic ``ValidationError`` is a ValueError).
    """
    engine = {k: v for k, v in data.items() if k not in DRIVE_SECTIONS}
    config = build_config(engine, overrides)
    pn = Pneumatics.model_validate(data["pneumatics"]) if "pneumatics" in data else None
    tank = Tank.model_validate(data["tank"]) if "tank" in data else None
    return config, pn, tank


def shop_air(overrides: Iterable[str] = ()) -> tuple[EngineConfig, Pneumatics]:
    """The shop-air engine config and drive (see :data:`SHOP_AIR_TOML`)."""
    config, pn, _ = split_config(tomllib.loads(SHOP_AIR_TOML), overrides)
    assert pn is not None
    return config, pn
