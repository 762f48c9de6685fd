"""Every command that writes a folder, on a tiny case: every column of every CSV file it
writes has a unit and a meaning in the registry (and so on the columns page), and no text
of any figure it draws runs off the figure.

The figures are measured as they are saved: :func:`rotcyl.output.plotting.save` is wrapped
so that each figure is drawn by the Agg renderer (the layout engine placed) and the window
extent of every visible text (titles, labels, tick labels, legends, annotations) is
compared with the figure's own box, allowing one pixel of rounding.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from matplotlib.text import Text

from helpers import run
from rotcyl.columns import file_column_info
from rotcyl.output import plotting

EXAMPLES = Path(__file__).resolve().parents[2] / "docs" / "examples"
#: Allowed overhang of a text past the figure's edge [px] (rounding of the extents).
SLACK = 1.0

COMMANDS: dict[str, list[str]] = {
    "simulate": ["simulate", "paper", "--set", "simulation.t_end=0.05"],
    "simulate-mbs": ["simulate", "paper", "--set", "simulation.t_end=0.02", "--set", "simulation.model=mbs"],
    "simulate-elastic": ["simulate", "steel", "--set", "simulation.t_end=0.01"],
    "simulate-air": ["simulate", "shop-air", "--set", "simulation.t_end=0.05"],
    "simulate-air-elastic": [
        "simulate", "shop-air", "--set", "simulation.t_end=0.002",
        "--set", "simulation.model=elastic", "--set", "stiffness.rod=1e7",
    ],
    "simulate-air-path": [
        "simulate", str(EXAMPLES / "shop-air-losses.toml"), "--set", "simulation.t_end=0.02",
        "--set", "heat.wall='lumped'", "--set", "heat.wall_heat_capacity=5",
    ],
    "compare": ["compare", "paper", "--set", "simulation.t_end=0.05"],
    "paper": ["paper"],
    "modes": ["modes", "steel", "--speeds", "0:100:3"],
    "map": ["map", "shop-air", "--speeds", "60:90:2", "--pressures", "6e5:6e5:1", "--workers", "1"],
    "flywheel": ["flywheel", "shop-air", "--cs", "0.05"],
    "starting-torque": ["starting-torque", "shop-air", "--points", "16"],
    "sweep": [
        "sweep", "paper", "--set", "simulation.t_end=0.1", "--vary", "geometry.bore=0.02:0.04:3",
        "--vary", "mass.piston_mass=0.5:1:2",
        "--metrics", "signals.omega_block.mean,energy_balance_residual",
        "--pareto", "signals.omega_block.mean,-energy_balance_residual",
    ],
    "sensitivity": [
        "sensitivity", "paper", "--set", "simulation.t_end=0.1", "--set", "load.block_drive_torque=2",
        "--vary", "mass.output2_inertia=0.5:2", "--vary", "mass.piston_mass=0.5:1",
        "--metric", "signals.omega_block.max", "--n", "8",
    ],
    "sensitivity-morris": [
        "sensitivity", "paper", "--set", "simulation.t_end=0.1", "--set", "load.block_drive_torque=2",
        "--vary", "mass.output2_inertia=0.5:2", "--vary", "mass.piston_mass=0.5:1",
        "--metric", "signals.omega_block.max", "--method", "morris", "--n", "4",
    ],
    "optimize": [
        "optimize", "paper", "--set", "simulation.t_end=0.1", "--set", "load.block_drive_torque=2",
        "--vary", "mass.output2_inertia=0.5:2", "--objective", "max:signals.omega_block.max",
        "--constraint", "signals.omega_block.max<=21", "--popsize", "3", "--maxiter", "2",
    ],
    "slider-crank": ["slider-crank", "paper", "--speed", "30", "--points", "90"],
    "balance": ["balance", "paper", "--set", "simulation.t_end=0.35"],
    "losses": ["losses", "tribo-steel", "--points", "90"],
    "pv-compare": [
        "pv-compare", "shop-air", "--measured", str(EXAMPLES / "identify" / "indicator.csv"),
        "--speed", "100",
    ],
    "identify": [
        "identify", str(EXAMPLES / "identify-bench.toml"),
        "--record", str(EXAMPLES / "identify" / "coastdown_free.csv"), "--fit", "damping.block",
    ],
    "strength": ["strength", str(EXAMPLES / "strength-shop-air.toml")],
    "trade": ["trade", str(EXAMPLES / "strength-paper-sets.toml"), "--sets", "paper"],
    "materials": ["materials"],
    "linearise": ["linearise", "steel", "--speed", "20"],
}
#: The long ones (a tank to depletion; the vehicle's range on a 0.1 L tank, every revolution).
SLOW = {
    "tank": ["tank", "pneumobil"],
    "range": [
        "range", "pneumobil", "--speed", "5.56", "--method", "full", "--output-dt", "0.01",
        "--grace", "1", "--set", "tank.volume=1e-4", "--set", "pneumatics.gas='ideal'",
    ],
}


def _text_off_figure(fig) -> list[str]:
    """Every drawn text that leaves the figure, as ``'text' (side by N px)``.

    Each axes is measured by its tight box (its title, axis labels, the tick labels that are
    drawn, its legend and annotations); the figure's own texts (``suptitle``) and legends by
    their extents.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    canvas.draw()  # what savefig does: the layout engine places everything
    renderer = canvas.get_renderer()
    box = fig.bbox
    items = []
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        name = ax.get_title() or ax.get_ylabel() or ax.get_xlabel() or "an axes"
        items.append((f"axes {name[:50]!r}", ax.get_tightbbox(renderer)))
    for text in [*fig.texts, *fig.legends]:
        if text.get_visible():
            label = text.get_text() if isinstance(text, Text) else "a legend"
            items.append((repr(label[:50]), text.get_window_extent(renderer)))
    bad = []
    for label, extent in items:
        if extent is None or extent.width == 0 or extent.height == 0:
            continue
        over = {
            "left": box.x0 - extent.x0,
            "right": extent.x1 - box.x1,
            "bottom": box.y0 - extent.y0,
            "top": extent.y1 - box.y1,
        }
        bad += [f"{label} ({side} by {amount:.0f} px)" for side, amount in over.items() if amount > SLACK]
    return bad


@pytest.fixture
def measured(monkeypatch: pytest.MonkeyPatch) -> dict[str, list[str]]:
    """``{figure file: texts off it}`` of every figure saved while the test runs."""
    found: dict[str, list[str]] = {}
    original = plotting.save

    def save(fig, path: Path, dpi: int | None = None) -> Path:
        found[Path(path).name] = _text_off_figure(fig)
        return original(fig, path, dpi)

    monkeypatch.setattr(plotting, "save", save)
    return found


def _check(name: str, argv: list[str], tmp_path: Path, capsys, measured) -> None:
    out = tmp_path / "out"
    code, _, err = run(capsys, *argv, "--out", str(out))
    assert code == 0, err
    manifest = json.loads((out / "rotcyl.json").read_text(encoding="utf-8"))
    csvs = sorted(p.relative_to(out).as_posix() for p in out.rglob("*.csv"))
    assert sorted(manifest["columns"]) == csvs
    for rel in csvs:
        header = (out / rel).read_text(encoding="utf-8").splitlines()
        header = next(line for line in header if not line.startswith("#")).split(",")
        undocumented = [c for c in header if file_column_info(rel, c) is None]
        assert undocumented == [], f"{name} {rel}: columns without a unit and meaning"
        assert all(d["meaning"] != "?" for d in manifest["columns"][rel].values())
    pictures = sorted(p.name for p in out.rglob("*.png"))
    if name != "materials":
        assert pictures, f"{name} drew no figure"
    assert set(pictures) <= set(measured), "a figure was saved around plotting.save"
    off = {fig: texts for fig, texts in measured.items() if texts}
    assert off == {}, f"{name}: text off the figure"


@pytest.mark.parametrize("name", sorted(COMMANDS))
@pytest.mark.slow
def test_every_column_documented_and_every_text_inside(
    name: str, tmp_path: Path, capsys, measured
) -> None:
    _check(name, COMMANDS[name], tmp_path, capsys, measured)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SLOW))
def test_the_long_commands_too(name: str, tmp_path: Path, capsys, measured) -> None:
    _check(name, SLOW[name], tmp_path, capsys, measured)


def test_the_measure_finds_a_title_off_the_figure() -> None:
    """The check itself: a title wider than its figure is reported, a short one is not."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(3.0, 2.0), layout="constrained")
    ax = fig.subplots()
    ax.set_title("a title far too long for a figure only three inches wide, by a lot")
    assert _text_off_figure(fig)
    ax.set_title("short")
    assert _text_off_figure(fig) == []


@pytest.mark.slow
def test_figure_formats(tmp_path: Path, capsys) -> None:
    """``--figure-format svg`` and ``pdf`` write those files (the same names), ``--dpi``
    sets a PNG's resolution; a bad style is refused before any work (exit 2)."""
    for fmt, magic in (("svg", b"<?xml"), ("pdf", b"%PDF")):
        out = tmp_path / fmt
        code, _, err = run(
            capsys, "starting-torque", "shop-air", "--points", "16", "--figure-format", fmt, "--out", str(out)
        )
        assert code == 0, err
        written = sorted(p.name for p in (out / "figures").iterdir())
        assert written == [f"starting_torque.{fmt}"]
        assert (out / "figures" / written[0]).read_bytes().startswith(magic)
    sizes = {}
    for dpi in ("60", "120"):
        out = tmp_path / f"dpi{dpi}"
        code, _, err = run(
            capsys, "starting-torque", "shop-air", "--points", "16", "--dpi", dpi, "--style", "ggplot",
            "--out", str(out),
        )
        assert code == 0, err
        from PIL import Image

        sizes[dpi] = Image.open(out / "figures" / "starting_torque.png").size
    # pixels scale with the resolution: twice the dpi, twice the width and height
    assert sizes["120"][0] == pytest.approx(2 * sizes["60"][0], abs=2)
    assert sizes["120"][1] == pytest.approx(2 * sizes["60"][1], abs=2)
    code, _, err = run(capsys, "starting-torque", "shop-air", "--style", "nosuch", "--out", str(tmp_path / "x"))
    assert code == 2 and "--style 'nosuch' is invalid" in err and not (tmp_path / "x").exists()
