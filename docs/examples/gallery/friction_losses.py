"""Friction losses.

Each friction couple's loss over one revolution of the `tribo-steel` preset (the paper's
steel material set) at its operating point, and the simulated mechanical efficiency beside
the paper's product formula.
"""

import os
import tempfile
from pathlib import Path

import rotcyl

OUT = Path(os.environ.get("ROTCYL_GALLERY_OUT") or tempfile.mkdtemp(prefix="rotcyl-"))
OUT.mkdir(parents=True, exist_ok=True)

study = rotcyl.losses(rotcyl.preset("tribo-steel"))
print(study.message)
print(study.to_pandas())
study.plot().savefig(OUT / "loss_breakdown.png", dpi=100)
