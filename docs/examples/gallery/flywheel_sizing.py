"""Sizing a flywheel.

The flywheel that keeps the shop-air engine's speed within a coefficient of fluctuation
of 0.02 at its running speed, from the turning-moment diagram, verified by a run with it.
"""

import os
import tempfile
from pathlib import Path

import rotcyl

OUT = Path(os.environ.get("ROTCYL_GALLERY_OUT") or tempfile.mkdtemp(prefix="rotcyl-"))
OUT.mkdir(parents=True, exist_ok=True)

study = rotcyl.flywheel(rotcyl.preset("shop-air"), cs=0.02)
print(study.message)
study.plot().savefig(OUT / "turning_moment.png", dpi=100)
