"""A vehicle's range on its tank.

The `pneumobil` preset drives a road vehicle through output 2; `rotcyl.range` tunes a PI
controller on the regulator's set pressure so the vehicle holds 20 km/h, and follows it
until the tank can no longer hold the speed. Here on a 0.1 L tank (ideal gas, so the run is
short), with the averaged method: the engine's cycle-averaged response, integrated over the
tank's blow-down.
"""

import os
import tempfile
from pathlib import Path

import rotcyl

OUT = Path(os.environ.get("ROTCYL_GALLERY_OUT") or tempfile.mkdtemp(prefix="rotcyl-"))
OUT.mkdir(parents=True, exist_ok=True)

cfg = rotcyl.preset("pneumobil", ["tank.volume=1e-4", "pneumatics.gas='ideal'"])
trip = rotcyl.range(cfg, speed=20 / 3.6, method="averaged", workers=1, grace=1.0)
print(trip.message)
trip.plot().savefig(OUT / "vehicle_range.png", dpi=100)
