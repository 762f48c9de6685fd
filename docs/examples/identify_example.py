"""Calibrate the model to bench records: the worked example of docs/identify.md.

Three synthetic bench records of the built engine (made by rotcyl itself from the
shop-air preset, with measurement noise) are in ``docs/examples/identify/``:

* ``coastdown_free.csv``: the engine spun up to about 570 rpm and let coast, air off,
  brake uncoupled; block speed in rpm at 50 Hz, noise 0.5 rpm;
* ``coastdown_flywheel.csv``: the same with a known steel disc of 0.1 kg m^2 added to
  output 2 (``mass.output2_inertia = 0.15`` in its ``[record]`` table);
* ``indicator.csv``: the pressure of chamber 1 at 100 rad/s on 0.6 MPa air, gauge, every
  5 degrees, noise 0.05 bar.

The config ``docs/examples/identify-bench.toml`` holds the values of the drawings. The
example fits the block inertia and damping to the free coast-down alone (refused as not
identifiable: a coast-down determines only loss / inertia), then the three keys to all
three records, and prints the estimates beside the true values::

    python docs/examples/identify_example.py          # fit (about a minute)
    python docs/examples/identify_example.py --make   # first write the records again
    python docs/examples/identify_example.py --out results/identify   # also save the folder

The same fit on the command line::

    rotcyl identify docs/examples/identify-bench.toml \\
        --record docs/examples/identify/coastdown_free.csv \\
        --record docs/examples/identify/coastdown_flywheel.csv \\
        --record docs/examples/identify/indicator.csv \\
        --fit mass.block_inertia --fit damping.block --fit pneumatics.dead_volume=1e-6:1e-5 \\
        --out results/identify
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import rotcyl

HERE = Path(__file__).resolve().parent
RECORDS = HERE / "identify"
CONFIG = HERE / "identify-bench.toml"
#: The built engine's values (the shop-air preset's), which the fit should find.
TRUE = {"mass.block_inertia": 3.0e-3, "damping.block": 1.0e-3, "pneumatics.dead_volume": 3.0e-6}
FIT = {"mass.block_inertia": None, "damping.block": None, "pneumatics.dead_volume": (1e-6, 1e-5)}
RPM = 30.0 / np.pi


def _mechanism(config: rotcyl.EngineConfig) -> rotcyl.EngineConfig:
    """The config without its air drive (a coast-down runs with the air off)."""
    from rotcyl.config.parameters import build_config

    data = config.to_dict()
    for section in ("pneumatics", "tank", "leakage", "lines", "heat"):
        data.pop(section, None)
    data.pop("preset", None)
    return build_config(data)


def _write(path: Path, header: list[str], columns: list[np.ndarray], table: dict) -> None:
    lines = [f"# {table.pop('#')}", "# [record]"]
    lines += [f"# {k} = {v!r}".replace("'", '"') for k, v in table.items()]
    lines.append(",".join(header))
    lines += [",".join(f"{v:.6f}" for v in row) for row in zip(*columns, strict=True)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def make_records() -> None:
    """Write the three bench records from the true engine, with seeded noise."""
    RECORDS.mkdir(exist_ok=True)
    rng = np.random.default_rng(2024)
    truth = rotcyl.load_config(CONFIG).with_values({**TRUE, "simulation.rtol": 1e-10,
                                                   "simulation.atol": 1e-12})
    coast = _mechanism(truth).with_values({
        "load.output2_torque": 0.0, "initial.omega_block": 60.0,
        "simulation.t_end": 3.0, "simulation.output_dt": 0.02,
    })
    for name, extra, text in (
        ("coastdown_free", {"mass.output2_inertia": 0.0},
         "coast-down, air off, brake and flywheel off"),
        ("coastdown_flywheel", {"mass.output2_inertia": 0.05},
         "coast-down with the 0.05 kg m^2 flywheel on output 2"),
    ):
        run = rotcyl.simulate(coast.with_values(extra))
        rpm = run["omega_block"] * RPM + rng.normal(0.0, 0.5, run["t"].size)
        table = {"#": f"Bench record: {text}", "kind": "coastdown", "sigma": 0.5,
                 "load.output2_torque": 0.0, **extra}
        _write(RECORDS / f"{name}.csv", ["t [s]", "n [rpm]"], [run["t"], rpm], table)
    from rotcyl.studies.pv_compare.study import simulated_revolution

    _, _, angle, _, p, _ = simulated_revolution(truth, 100.0, 1, tol=1e-6)
    pick = np.argsort(angle)[::10]  # every 5 degrees of the 720 samples
    order = np.argsort(angle[pick])
    gauge = (p[pick][order] - truth.pneumatics.ambient_pressure) / 1e5
    gauge += rng.normal(0.0, 0.05, gauge.size)
    table = {"#": "Bench record: chamber 1 indicator at 100 rad/s, 0.6 MPa abs supply",
             "kind": "indicator", "speed": 100.0, "chamber": 1, "sigma": 0.05}
    _write(RECORDS / "indicator.csv", ["angle [deg]", "p [barg]"],
           [np.degrees(angle[pick][order]), gauge], table)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--make", action="store_true", help="write the bench records first")
    parser.add_argument("--out", help="save the identification folder here")
    args = parser.parse_args()
    if args.make:
        make_records()
    config = rotcyl.load_config(CONFIG)
    free = RECORDS / "coastdown_free.csv"

    print("1. The free coast-down alone, block inertia and damping:")
    alone = rotcyl.identify(config, [free], {"mass.block_inertia": None, "damping.block": None})
    print(alone.message, "\n")

    print("2. All three records, three keys:")
    records = [free, RECORDS / "coastdown_flywheel.csv", RECORDS / "indicator.csv"]
    ident = rotcyl.identify(config, records, FIT, progress=True)
    print(ident.message, "\n")
    table = ident.to_pandas().loc[list(TRUE), ["unit", "initial", "estimate", "standard_error"]]
    table["true"] = list(TRUE.values())
    table["error / SE"] = (table["estimate"] - table["true"]) / table["standard_error"]
    print(table.to_string(float_format=lambda v: f"{v:.4g}"))
    if args.out:
        print("written to", ident.save(args.out, overwrite=True))


if __name__ == "__main__":
    main()
