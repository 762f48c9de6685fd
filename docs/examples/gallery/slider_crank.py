"""Beside a slider-crank.

The paper's engine at 30 rad/s beside a conventional slider-crank of the same stroke,
bore, masses and gas force (here a given profile, F = 300 N cos phi on the piston unit):
the piston side force, the friction of every couple and the shaking force of both.
"""

import os
import tempfile
from pathlib import Path

import rotcyl

OUT = Path(os.environ.get("ROTCYL_GALLERY_OUT") or tempfile.mkdtemp(prefix="rotcyl-"))
OUT.mkdir(parents=True, exist_ok=True)

import numpy as np  # noqa: E402

cfg = rotcyl.preset("paper", ["friction.guide=0.1", "geometry.guide_length=0.03"])
cmp = rotcyl.slider_crank(cfg, rod_ratio=0.25, speed=30.0, gas_force=lambda phi: 300.0 * np.cos(phi))
print(cmp.message)
with rotcyl.figure_options(dpi=80):
    cmp.save(OUT / "slider-crank")
