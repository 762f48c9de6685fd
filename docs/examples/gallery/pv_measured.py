"""A measured indicator diagram.

The chamber-1 pressure record of a bench test at 100 rad/s
(`docs/examples/identify/indicator.csv`, pressure against angle) against the simulated
loop of the shop-air engine at that speed: the indicated work of both and the pressure
error.
"""

import os
import tempfile
from pathlib import Path

import rotcyl

OUT = Path(os.environ.get("ROTCYL_GALLERY_OUT") or tempfile.mkdtemp(prefix="rotcyl-"))
OUT.mkdir(parents=True, exist_ok=True)
here = Path(__file__).resolve().parents[1]
cmp = rotcyl.pv_compare(rotcyl.preset("shop-air"), here / "identify" / "indicator.csv", speed=100.0)
print(cmp.message)
cmp.plot().savefig(OUT / "pv_compare.png", dpi=100)
