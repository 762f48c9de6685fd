"""Running on a tank.

The `pneumobil` preset: a 20 MPa tank behind a regulator drives the engine until the tank
reaches its minimum pressure (the averaged method: a cycle-averaged response of the
engine, integrated over the tank's blow-down).
"""

import os
import tempfile
from pathlib import Path

import rotcyl

OUT = Path(os.environ.get("ROTCYL_GALLERY_OUT") or tempfile.mkdtemp(prefix="rotcyl-"))
OUT.mkdir(parents=True, exist_ok=True)

run = rotcyl.tank_run(rotcyl.preset("pneumobil"))
print(run.message)
run.plot().savefig(OUT / "tank_run.png", dpi=100)
