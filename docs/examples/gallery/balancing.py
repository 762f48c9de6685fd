"""Balancing.

The counterweights that cancel the shaking force of an engine with a piston/stone mass
difference and a centre-of-mass offset, found from the kinematics and verified by
running the balanced engine.
"""

import os
import tempfile
from pathlib import Path

import rotcyl

OUT = Path(os.environ.get("ROTCYL_GALLERY_OUT") or tempfile.mkdtemp(prefix="rotcyl-"))
OUT.mkdir(parents=True, exist_ok=True)

cfg = rotcyl.preset(
    "paper",
    ["simulation.t_end=0.4", "mass.aux_stone_mass=0.4", "geometry.piston_com_offset=0.01"],
)
study = rotcyl.balance(cfg)
print(study.message)
print(study.to_pandas().head(3))
study.plot().savefig(OUT / "shaking_orders.png", dpi=100)
