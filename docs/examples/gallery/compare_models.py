"""Rigid against multibody.

The same config on the Lagrange model derived with sympy and on the independent Exudyn
multibody model: their block speeds agree to round-off of the integrators.
"""

import os
import tempfile
from pathlib import Path

import rotcyl

OUT = Path(os.environ.get("ROTCYL_GALLERY_OUT") or tempfile.mkdtemp(prefix="rotcyl-"))
OUT.mkdir(parents=True, exist_ok=True)

cmp = rotcyl.compare(rotcyl.preset("paper", ["simulation.t_end=0.3"]))
print(cmp.message)
signal = cmp.comparison["signals"]["omega_block"]
print("block speed: max relative difference", f"{signal['max_relative_difference']:.2e}")
cmp.plot().savefig(OUT / "overlay.png", dpi=100)
