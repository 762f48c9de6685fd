"""A state-space model.

The paper's engine with a load, linearised about steady rotation at 20 rad/s: the
matrices A, B, C, D of
z' = A z + B u, y = C z + D u, their eigenvalues, and the frequency response from the
load torque to the block speed.
"""

import os
import tempfile
from pathlib import Path

import rotcyl

OUT = Path(os.environ.get("ROTCYL_GALLERY_OUT") or tempfile.mkdtemp(prefix="rotcyl-"))
OUT.mkdir(parents=True, exist_ok=True)

lin = rotcyl.linearise(rotcyl.preset("steel"), speed=20.0)
print(lin.message)
lin.plot().savefig(OUT / "frequency_response.png", dpi=100)
