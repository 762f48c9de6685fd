"""Every result type exported from ``rotcyl`` honours the documented contract.

The README promises that every study result has ``to_pandas()``, ``plot()``, ``summary``,
``message`` and ``save(folder)``. This test finds the result types among the names
``rotcyl`` exports (a new export must be classified here, or the test fails), builds one
of each with a short, cheap case, and checks each part: a DataFrame, a Matplotlib figure,
a JSON document (dict), a non-empty message that speaks of no file, and a save that
writes an output folder (an animation, which is one file, saves to a file).
"""

from __future__ import annotations

import inspect
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import rotcyl
from rotcyl.results import Saveable

ROOT = Path(__file__).resolve().parents[2]

#: Exported names that are not results: errors, the config, the app page, a run's parts.
NOT_RESULTS = {
    "CacheEntryError",
    "MissingExtraError",
    "ConfigError",
    "FrictionNotConverged",
    "MbsSolverError",
    "OutputError",
    "SolverError",
    "StallError",
    "EngineConfig",
    "AppPage",
    "Outcome",  # how a run ended: Run.outcome
    "SimulationResult",  # a run's columns: Run.result
    "Saveable",  # the base class of the results
    "Record",  # a measured record: an input of identify(), not a result
    # the description of the .fmu file export_fmu() writes (the FMU itself is the output;
    # export_fmu(path) is its save): it has to_pandas, summary and message
    "FmuExport",
}


def exported_classes() -> set[str]:
    """The classes among the public names of ``rotcyl`` (those it imports on first use)."""
    names = [n for n in dir(rotcyl) if not n.startswith("_") and n in rotcyl._SOURCES]
    return {n for n in names if inspect.isclass(getattr(rotcyl, n))}


def short(preset: str, *sets: str) -> rotcyl.EngineConfig:
    return rotcyl.preset(preset, list(sets))


def _pv_file(folder: Path) -> Path:
    """An ideal full-pressure loop as a measured record: 6 bar to 120 deg, ambient after."""
    angles = np.linspace(0.0, 355.0, 72)
    pressure = np.where(angles <= 120.0, 6.0, 1.01325)
    path = folder / "indicator.csv"
    path.write_text(
        "angle [deg],p [bar]\n"
        + "".join(f"{a:g},{p:g}\n" for a, p in zip(angles, pressure, strict=True)),
        encoding="utf-8",
    )
    return path


def _coastdown(folder: Path) -> Path:
    """A coast-down of the paper's engine as a measured record (the model's own samples)."""
    run = rotcyl.simulate(
        short("paper", "simulation.t_end=0.5", "simulation.output_dt=0.05", "damping.block=0.05")
    )
    path = folder / "coast.csv"
    rows = ["t [s],omega [rad/s]"]
    rows += [
        f"{t!r},{w!r}" for t, w in zip(run["t"].tolist(), run["omega_block"].tolist(), strict=True)
    ]
    path.write_text("\n".join(rows), encoding="utf-8")
    return path


_BEARING = ["parts.block_bearing='rolling'", "parts.block_bearing_dynamic_rating=9950"]


#: One cheap case of each result type: ``build(tmp_path) -> result``.
BUILDERS: dict[str, Callable[[Path], Any]] = {
    "Run": lambda _: rotcyl.simulate(short("paper", "simulation.t_end=0.2")),
    "RigidBatch": lambda _: rotcyl.simulate_many(
        short("paper", "simulation.t_end=0.2", "load.block_drive_torque=1"),
        {"mass.block_inertia": np.array([1.0, 2.0, 3.0])},
    ),
    "Animation": lambda _: rotcyl.simulate(short("paper", "simulation.t_end=0.1")).animate(
        speed=0.1, fps=10, end=0.02
    ),
    "Comparison": lambda _: rotcyl.compare(short("paper", "simulation.t_end=0.1")),
    "ModesStudy": lambda _: rotcyl.modes(rotcyl.preset("steel"), speeds=[0.0, 20.0]),
    "OperatingMap": lambda _: rotcyl.operating_map(
        rotcyl.preset("shop-air"), [100.0], [6e5], workers=1
    ),
    "FlywheelStudy": lambda _: rotcyl.flywheel(
        short("shop-air", "mass.output2_inertia=0", "damping.block=0.2"), 0.01, speed=150.0
    ),
    "TankRun": lambda _: rotcyl.tank_run(
        short(
            "shop-air",
            "tank.volume=2e-4",
            "tank.initial_pressure=1.2e6",
            "tank.regulator_pressure=6e5",
            "tank.minimum_pressure=6e5",
            "tank.heat_conductance=1e5",
        )
    ),
    "StartingTorque": lambda _: rotcyl.starting_torque(rotcyl.preset("shop-air"), points=73),
    "LossBreakdown": lambda _: rotcyl.losses(rotcyl.preset("tribo-steel"), points=90),
    "PaperCase": lambda _: rotcyl.paper(with_multibody=False),
    "PVComparison": lambda tmp: rotcyl.pv_compare(
        rotcyl.preset("shop-air"), _pv_file(tmp), speed=100.0
    ),
    "SliderCrankComparison": lambda _: rotcyl.slider_crank(rotcyl.preset("paper"), points=90),
    "BalanceStudy": lambda _: rotcyl.balance(
        short("paper", "simulation.t_end=0.4", "mass.aux_stone_mass=0.4")
    ),
    "Sweep": lambda _: rotcyl.sweep(
        short("paper", "simulation.t_end=0.2", "load.block_drive_torque=1"),
        {"mass.block_inertia": (1.0, 3.0, 3)},
        metrics=["signals.omega_block.max"],
    ),
    "Sensitivity": lambda _: rotcyl.sensitivity(
        short("paper", "simulation.t_end=0.2", "load.block_drive_torque=1"),
        {"mass.block_inertia": (1.0, 3.0), "geometry.bore": (0.02, 0.04)},
        "signals.omega_block.mean",
        n=16,
        announce=False,
    ),
    "Optimum": lambda _: rotcyl.optimize(
        short("paper", "environment.gravity=0", "simulation.t_end=0.2"),
        {"mass.output2_inertia": (0.1, 20.0)},
        "max:signals.omega_block.max",
        popsize=3,
        maxiter=2,
    ),
    "StrengthReport": lambda _: rotcyl.strength(
        short("paper", "initial.omega_block=20", *_BEARING)
    ),
    "StrengthEnvelope": lambda _: rotcyl.strength_envelope(
        short("paper", *_BEARING, "parts.block_bearing_static_rating=5000"), [10.0, 20.0], margin=50
    ),
    "TradeStudy": lambda _: rotcyl.trade(
        rotcyl.load_config(ROOT / "docs" / "examples" / "strength-paper-sets.toml"), sets="paper"
    ),
    "MaterialList": lambda _: rotcyl.materials(rotcyl.preset("paper")),
    "Linearisation": lambda _: rotcyl.linearise(rotcyl.preset("steel"), 50.0),
    "Identification": lambda tmp: rotcyl.identify(
        short("paper", "simulation.t_end=0.5", "simulation.output_dt=0.05", "damping.block=0.03"),
        [(_coastdown(tmp), {"kind": "coastdown", "initial.omega_block": 20.0})],
        {"damping.block": (0.0, 1.0)},
    ),
    "RangeResult": lambda _: rotcyl.range(
        rotcyl.preset("pneumobil", ["tank.volume=1e-4", "pneumatics.gas='ideal'"]),
        speed=20.0 / 3.6,
        method="averaged",
        workers=1,
        grace=1.0,
    ),
}


def test_every_exported_class_is_a_result_or_named_as_not_one() -> None:
    """A new export is a result (and gets a case here) or is listed as not one."""
    assert exported_classes() - NOT_RESULTS == set(BUILDERS)
    for name in BUILDERS:
        cls = getattr(rotcyl, name)
        assert name == "Animation" or issubclass(cls, Saveable), name


def _jsonable(doc: Any) -> None:
    json.dumps(
        doc, allow_nan=True, default=lambda o: o.tolist() if hasattr(o, "tolist") else str(o)
    )


@pytest.mark.parametrize("name", sorted(BUILDERS))
@pytest.mark.slow
def test_result_honours_the_contract(name: str, tmp_path: Path) -> None:
    import pandas as pd
    from matplotlib.figure import Figure

    result = BUILDERS[name](tmp_path)
    assert type(result).__name__ == name
    frame = result.to_pandas()
    assert isinstance(frame, pd.DataFrame) and len(frame) > 0
    fig = result.plot()
    assert isinstance(fig, Figure) and fig.axes
    doc = result.summary
    assert isinstance(doc, dict) and doc
    _jsonable(doc)
    message = result.message
    assert isinstance(message, str) and message.strip()
    assert "written" not in message  # a result says what it holds, the CLI where it went
    if name == "Animation":
        path = result.save(tmp_path / "movie.html")
        assert path.is_file() and path.stat().st_size > 0
        return
    folder = result.save(tmp_path / "out")
    files = {p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file()}
    assert {"rotcyl.json", "config.toml", "report.html"} <= files
    assert any(f.endswith(".json") and f != "rotcyl.json" for f in files) or "summary.json" in files
    assert any(f.startswith("figures/") and f.endswith(".png") for f in files), files


@pytest.mark.slow
def test_run_message_is_the_simulate_line_without_the_folder(tmp_path: Path) -> None:
    """``Run.message`` is what ``rotcyl simulate`` prints, the folder left out."""
    import contextlib
    import io

    from rotcyl.cli import main

    cfg = short("paper", "simulation.t_end=0.2")
    run = rotcyl.simulate(cfg)
    out = tmp_path / "cli"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["simulate", "paper", "--set", "simulation.t_end=0.2", "--out", str(out)]) == 0
    line = buf.getvalue().strip()
    assert line == run.message.replace(" s (energy", f" s written to {out} (energy", 1)
    residual = float(run.message.rsplit(" ", 1)[1].rstrip(")"))
    assert math.isclose(residual, run.energy_balance_residual(), rel_tol=1e-2)
