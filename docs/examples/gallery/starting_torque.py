"""Starting from rest.

The static torque of the shop-air engine against its block angle, with chamber 1 or 2 on
the supply, and the angles from which it cannot start under its load.
"""

import os
import tempfile
from pathlib import Path

import rotcyl

OUT = Path(os.environ.get("ROTCYL_GALLERY_OUT") or tempfile.mkdtemp(prefix="rotcyl-"))
OUT.mkdir(parents=True, exist_ok=True)

static = rotcyl.starting_torque(rotcyl.preset("shop-air"), points=181)
print(static.message)
static.plot().savefig(OUT / "starting_torque.png", dpi=100)
