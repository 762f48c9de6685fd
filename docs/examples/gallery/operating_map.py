"""An operating map.

The shop-air engine held at constant speeds on constant supply pressures: the cyclic
steady state of each point gives its torque, power, air use and efficiencies (a coarse
3 x 2 grid here; `rotcyl map` runs the points in parallel).
"""

import os
import tempfile
from pathlib import Path

import rotcyl

OUT = Path(os.environ.get("ROTCYL_GALLERY_OUT") or tempfile.mkdtemp(prefix="rotcyl-"))
OUT.mkdir(parents=True, exist_ok=True)

cfg = rotcyl.preset("shop-air")
grid = rotcyl.operating_map(cfg, speeds=[60.0, 120.0, 180.0], pressures=[5e5, 7e5], workers=1)
print(grid.message)
print(grid.to_pandas()[["shaft_power_w", "free_air_consumption_nl_min", "exergy_efficiency"]])
grid.plot().savefig(OUT / "map.png", dpi=100)
