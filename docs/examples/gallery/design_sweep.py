"""A sweep, its sensitivity and an optimum.

Many designs of one config: a grid sweep of two keys on the rigid model (batched in one
integration), the Sobol' indices of one metric, and the design that maximises it.
"""

import os
import tempfile
from pathlib import Path

import rotcyl

OUT = Path(os.environ.get("ROTCYL_GALLERY_OUT") or tempfile.mkdtemp(prefix="rotcyl-"))
OUT.mkdir(parents=True, exist_ok=True)

cfg = rotcyl.preset("paper", ["simulation.t_end=0.3", "load.block_drive_torque=5"])
vary = {"mass.output2_inertia": (0.5, 2.0, 4), "geometry.piston_com_offset": (0.0, 0.02, 3)}
sweep = rotcyl.sweep(cfg, vary, metrics=["signals.omega_block.max", "signals.omega_block.amplitude"])
print(sweep.message)
with rotcyl.figure_options(dpi=90):
    sweep.save(OUT / "sweep")
bounds = {k: v[:2] for k, v in vary.items()}
sens = rotcyl.sensitivity(cfg, bounds, "signals.omega_block.max", n=16)
print(sens.message)
sens.plot().savefig(OUT / "sensitivity.png", dpi=90)
best = rotcyl.optimize(cfg, bounds, "max:signals.omega_block.max", popsize=3, maxiter=2, seed=1)
print(best.message)
