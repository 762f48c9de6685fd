"""Modes and the Campbell diagram.

The elastic `steel` preset (steel rod and shafts) linearised about steady rotation: the
natural frequencies by Floquet analysis, and the Campbell diagram with its critical
speeds.
"""

import os
import tempfile
from pathlib import Path

import rotcyl

OUT = Path(os.environ.get("ROTCYL_GALLERY_OUT") or tempfile.mkdtemp(prefix="rotcyl-"))
OUT.mkdir(parents=True, exist_ok=True)

import numpy as np  # noqa: E402

study = rotcyl.modes(rotcyl.preset("steel"), speeds=np.linspace(0.0, 150.0, 16))
print(study.message)
print(study.to_pandas()[["spring", "frequency_hz", "damping_ratio"]])
study.plot().savefig(OUT / "campbell.png", dpi=100)
