"""The paper case.

The paper's Section-5 set-up (unit masses and inertias, 20 rad/s) on the rigid model: its
block speed cannot oscillate, since its reduced inertia and potential energy are
constant. `rotcyl.paper()` also runs the multibody model and the imbalanced set-up that
reproduces the paper's swing; here the rigid half, to stay short.
"""

import os
import tempfile
from pathlib import Path

import rotcyl

OUT = Path(os.environ.get("ROTCYL_GALLERY_OUT") or tempfile.mkdtemp(prefix="rotcyl-"))
OUT.mkdir(parents=True, exist_ok=True)

case = rotcyl.paper(with_multibody=False)
print(case.message)
case.plot().savefig(OUT / "block_speed_setups.png", dpi=100)
