# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
# ---

# %% [markdown]
# # rotcyl quick start
#
# The Python front door in a few minutes: a preset, a changed value, a run, its
# DataFrame, a figure, a sweep of 50 runs, one study and the files of a run.
# Everything comes from `import rotcyl`; every number is in SI units, and `run.units`
# gives the unit of every column.
#
# Run it as a script (`python docs/examples/quickstart.py`, about 5 s once the
# equations of motion are cached; the first run of a fresh installation also derives
# them, a few seconds more) or open the same cells as the notebook
# `docs/examples/quickstart.ipynb` in Jupyter. Files go to the folder `OUT` below: the
# environment variable `ROTCYL_QUICKSTART_OUT` if set, otherwise a new temporary folder.

# %%
import os
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

import rotcyl

OUT = Path(os.environ.get("ROTCYL_QUICKSTART_OUT") or tempfile.mkdtemp(prefix="rotcyl-"))
OUT.mkdir(parents=True, exist_ok=True)
print(f"rotcyl {rotcyl.__version__}; files go to {OUT}")

# %% [markdown]
# ## 1. A preset
#
# A preset is a shipped, validated configuration (`rotcyl.preset_names()` lists them).
# `shop-air` is the paper's mechanism (stroke 75 mm, so crank radius r = S/4 = 18.75 mm)
# on 0.6 MPa absolute workshop air, started from rest under a 2 N m load on output 2.
# Its values are attributes by section: lengths in [m], masses in [kg], inertias in
# [kg m^2], pressures in [Pa] absolute, times in [s].

# %%
print(rotcyl.preset_names())
cfg = rotcyl.preset("shop-air")
print("bore [m]:", cfg.geometry.bore, " stroke [m]:", cfg.geometry.stroke)
print("supply pressure [Pa abs]:", cfg.pneumatics.supply_pressure)
print("load on output 2 [N m]:", cfg.load.output2_torque, " t_end [s]:", cfg.simulation.t_end)

# %% [markdown]
# ## 2. Change values
#
# `with_values` returns a validated copy (the config itself is frozen). Keys are
# `section.key`, as in the TOML files and the command line's `--set`. Here: a 29 mm bore
# and a 0.5 s run (the start-up only; the preset's 5 s reach the steady speed). A bad
# key or value raises `rotcyl.ConfigError` with one line naming the key and what is
# allowed.

# %%
cfg = cfg.with_values({"geometry.bore": 0.029, "simulation.t_end": 0.5})
print("bore [m]:", cfg.geometry.bore)
try:
    cfg.with_values({"geometry.bore": -1.0})
except rotcyl.ConfigError as exc:
    print("ConfigError:", exc)

# %% [markdown]
# ## 3. Run
#
# `rotcyl.simulate` runs the model the config asks for: with a `[pneumatics]` section,
# the compressed-air engine on the rigid mechanism (`simulation.model = "rigid"`).
# `run.outcome` says whether the engine stalled; `run.summary` is the `summary.json`
# document, whose `cycle` holds the metrics of the last complete revolution (work in
# [J], power in [W], air mass in [kg]).

# %%
run = rotcyl.simulate(cfg)
print(run.model, run.outcome)
cycle = run.summary["cycle"]
print(
    f"last revolution: mean speed {cycle['omega_mean']:.1f} rad/s, "
    f"indicated work {cycle['indicated_work']:.1f} J, shaft power {cycle['shaft_power']:.1f} W"
)

# %% [markdown]
# ## 4. The DataFrame
#
# `run.to_pandas()` gives every column indexed by time `t` [s]; `run.units` maps each
# column to its SI unit (also in `frame.attrs["units"]`). `omega_block` is the block
# speed [rad/s], `p1` and `p2` the chamber pressures [Pa], `torque_pneumatic` the air's
# torque on the block [N m].

# %%
frame = run.to_pandas()
print(frame[["omega_block", "p1", "p2", "torque_pneumatic"]].tail())
print({name: run.units[name] for name in ("omega_block", "p1", "torque_pneumatic", "m1")})

# %% [markdown]
# ## 5. A figure
#
# `run.plot(*columns)` returns a Matplotlib `Figure` (one panel per unit, no pyplot
# state); save it where you like.

# %%
fig = run.plot("omega_block")
fig.savefig(OUT / "omega_block.png", dpi=80)
print("wrote", OUT / "omega_block.png")

# %% [markdown]
# ## 6. A sweep: 50 output-2 inertias
#
# One run per value, one metric per run, collected into a DataFrame. The `paper` preset
# has no air, no friction and no load; its symmetric piston unit (`e = 0`) and equal
# piston and stone masses keep the reduced inertia J and the potential energy constant,
# so its block turns at a constant 20 rad/s. Drive it with a constant torque
# T_d = 10 N m (`load.block_drive_torque`) for t_end = 0.2 s and Newton's law gives the
# end speed in closed form,
#
#     omega(t_end) = omega_0 + T_d t_end / (J_0 + I_o2),
#     J_0 = I_b + I_p + I_s + 4 I_c + i_g^2 I_o1 + 4 r^2 (m_p + m_s)   [kg m^2],
#
# (output 2 turns with the block, the crank at twice its speed): the sweep checks the
# model against it.

# %%
base = rotcyl.preset("paper").with_values(
    {"simulation.t_end": 0.2, "load.block_drive_torque": 10.0}
)
m, r = base.mass, base.geometry.stroke / 4.0
j0 = (
    m.block_inertia
    + m.piston_inertia
    + m.aux_stone_inertia
    + 4.0 * m.crank_inertia
    + base.transmission.gear_ratio**2 * m.output1_inertia
    + 4.0 * r**2 * (m.piston_mass + m.aux_stone_mass)
)  # [kg m^2] the reduced inertia without output 2
rows = []
for inertia in np.geomspace(0.1, 10.0, 50):  # [kg m^2]
    swept = rotcyl.simulate(base.with_values({"mass.output2_inertia": float(inertia)}))
    rows.append({"output2_inertia": inertia, "omega_end": float(swept["omega_block"][-1])})
sweep = pd.DataFrame(rows)
sweep["omega_closed_form"] = (
    base.initial.omega_block
    + base.load.block_drive_torque * base.simulation.t_end / (j0 + sweep["output2_inertia"])
)
sweep["relative_error"] = sweep["omega_end"] / sweep["omega_closed_form"] - 1.0
sweep.attrs["units"] = {
    "output2_inertia": "kg m^2",
    "omega_end": "rad/s",
    "omega_closed_form": "rad/s",
    "relative_error": "-",
}
print(sweep.iloc[::7].to_string(index=False))
print(f"largest |relative error|: {sweep['relative_error'].abs().max():.1e}")

# %% [markdown]
# ## 7. A study: the starting torque
#
# Each study is a function of `rotcyl` returning a frozen result object with
# `message`, `summary`, `to_pandas()`, `plot()` and `save(folder)` (also `compare`,
# `modes`, `operating_map`, `flywheel`, `tank_run` and `paper`). The starting torque is
# the air's static torque [N m] against the block angle with the engine at rest, beside
# the load it must overcome; angles where the net torque is negative cannot start.
# With chamber 1 on supply and chamber 2 on exhaust it is (p1 - p2) dV1/dphi,
# dV1/dphi = 2 r A sin(phi), A = pi bore^2 / 4 (virtual work).

# %%
start = rotcyl.starting_torque(rotcyl.preset("shop-air"))
print(start.message)
static = start.to_pandas()
print(static[["phi_deg", "torque_nm", "load_at_rest_nm", "p1_pa", "p2_pa"]].iloc[::90])
start.plot().savefig(OUT / "starting_torque.png", dpi=80)

# %% [markdown]
# ## 8. Save a run
#
# `run.save(folder)` writes the files `rotcyl simulate` writes: `timeseries.csv` (the
# columns, SI units), `summary.json`, `figures/`, the resolved `config.toml` and
# `rotcyl.json`. The folder must be new or empty, or an earlier rotcyl output with
# `overwrite=True` (so this script can run again into the same `OUT`).

# %%
folder = run.save(OUT / "shop-air-bore29", overwrite=True)
print("saved", folder, sorted(p.name for p in folder.iterdir()))
