"""Strength of the parts.

Stresses, fatigue, buckling, contact and bearing life of every part of the shop-air
engine as dimensioned in `docs/examples/strength-shop-air.toml`, over one steady
revolution at its operating point.
"""

import os
import tempfile
from pathlib import Path

import rotcyl

OUT = Path(os.environ.get("ROTCYL_GALLERY_OUT") or tempfile.mkdtemp(prefix="rotcyl-"))
OUT.mkdir(parents=True, exist_ok=True)

here = Path(__file__).resolve().parents[1]
report = rotcyl.strength(rotcyl.load_config(here / "strength-shop-air.toml"))
print(report.message)
print(report.to_pandas()[["check", "safety_factor", "limited_by"]].head(8))
report.plot().savefig(OUT / "stress_histories.png", dpi=100)
