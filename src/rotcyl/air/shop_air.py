"""The ``shop-air`` operating point: the shipped preset ``presets/shop-air.toml``.

:data:`SHOP_AIR_TOML` is the text of that preset (with a comment on every value). It
runs the paper's geometry (stroke 75 mm) on 0.6 MPa absolute workshop air. The choices
and their reasons:

* bore 32 mm: the paper preset's value and an ISO 15552 size; each chamber sweeps
  A·S = 60.3 cm^3, 121 cm^3 per block revolution (close to the 100 cm^3 of Huang et
  al. 2013, for the README's plausibility check).
* dead volume 3 cm^3 per chamber (5 % of the swept volume): head clearance plus the
  port passage through the turning plate.
* admission 0 → 120° after the cylinder's TDC (cut-off at 75 % of the stroke: a good
  part of the expansion work at a moderate air use), exhaust 170° → 350° (opens 10°
  before BDC for blow-down; closes 10° before TDC, recompressing the residual air a
  little to cushion the dead volume), 10° cosine ramps. Windows do not overlap.
* ISO 6358 paths: supply C = 4 dm^3/(s bar) (a 3/8" line and an 8 mm port through
  the turning plate, effective area S ≈ 5 C = 20 mm^2), exhaust C = 6 dm^3/(s bar) (a
  wider slot, no line), b = 0.3 for both (typical catalogue values). A 1/4" path of
  C = 1 dm^3/(s bar) chokes the engine: its mean torque falls from 6.2 N m at 30 rad/s to
  0.3 N m at 100 rad/s; with these values it is 8.7 and 6.9 N m.
* wall heat transfer h = 50 W/(m^2 K) to a wall at 20 °C: between the adiabatic and
  isothermal limits, as in small pneumatic cylinders.
* masses: estimates for a 32 mm engine (aluminium block 3e-3 kg m^2, piston unit
  0.25 kg) with a 0.05 kg m^2 flywheel on output 2, instead of the paper's unit
  placeholders; a 2 N m load on output 2 with light bearing damping.
"""

from __future__ import annotations

from collections.abc import Iterable

from rotcyl.config.air import Pneumatics
from rotcyl.config.parameters import EngineConfig, preset_config, preset_text

#: Name of the shipped preset.
PRESET = "shop-air"

#: The TOML text of the shipped ``shop-air`` preset.
SHOP_AIR_TOML = preset_text(PRESET)


def shop_air(overrides: Iterable[str] = ()) -> tuple[EngineConfig, Pneumatics]:
    """The shop-air engine config and its drive (``--set`` style overrides allowed)."""
    config = preset_config(PRESET, overrides)
    assert config.pneumatics is not None
    return config, config.pneumatics
