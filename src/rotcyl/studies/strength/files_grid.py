"""The files of the envelope and trade folders: ``envelope.csv``, ``trade.csv``, summaries.

Writers only, as :mod:`.files` (whose cell and JSON conventions they share).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rotcyl.output.writers import version, write_json, write_text_atomic
from rotcyl.studies.strength.files import csv_text, json_number, units_of

if TYPE_CHECKING:  # pragma: no cover
    import pandas

    from rotcyl.studies.strength.envelope import EnvelopePoint, StrengthEnvelope
    from rotcyl.studies.strength.trade import TradeOption, TradeStudy

#: Columns of ``envelope.csv`` before the per-part factors ``factor_<part>``.
ENVELOPE_COLUMNS: tuple[str, ...] = (
    "speed_rad_s",
    "speed_rpm",
    "supply_pressure_pa",
    "status",
    "min_safety_factor",
    "limiting_part",
    "limiting_check",
    "holds_margin",
    "shortest_life_hours",
    "life_part",
    "reason",
)

#: Columns of ``trade.csv``.
TRADE_COLUMNS: tuple[str, ...] = (
    "label",
    "moving_mass_kg",
    "reduced_inertia_kgm2",
    "mechanical_efficiency",
    "friction_guide",
    "friction_pin",
    "speed_rad_s",
    "min_safety_factor",
    "limiting_part",
    "limiting_check",
    "shortest_life_hours",
    "life_part",
    "pareto",
)


def _part_names(env: StrengthEnvelope) -> list[str]:
    names: list[str] = []
    for p in env.points:
        names.extend(n for n in p.part_factors if n not in names)
    return names


def _envelope_row(env: StrengthEnvelope, p: EnvelopePoint, parts: list[str]) -> list[Any]:
    holds = "" if p.status == "failed" else int(p.min_safety_factor >= env.margin)
    return [
        p.speed, p.speed * 30.0 / math.pi, p.supply_pressure, p.status, p.min_safety_factor,
        p.limiting_part, p.limiting_check, holds, p.shortest_life_hours, p.life_part, p.reason,
        *(p.part_factors.get(n, math.nan) for n in parts),
    ]


def envelope_header(env: StrengthEnvelope) -> list[str]:
    """The header of ``envelope.csv``."""
    return [*ENVELOPE_COLUMNS, *(f"factor_{n}" for n in _part_names(env))]


def envelope_csv(env: StrengthEnvelope) -> str:
    """The ``envelope.csv`` text: one row per grid point, pressure-major."""
    parts = _part_names(env)
    return csv_text(envelope_header(env), (_envelope_row(env, p, parts) for p in env.points))


def envelope_frame(env: StrengthEnvelope) -> pandas.DataFrame:
    """``envelope.csv`` as a DataFrame (units in ``attrs["units"]``)."""
    import pandas as pd

    parts = _part_names(env)
    header = envelope_header(env)
    frame = pd.DataFrame([_envelope_row(env, p, parts) for p in env.points], columns=header)
    frame.attrs["units"] = units_of("envelope.csv", header)
    return frame


def envelope_summary(env: StrengthEnvelope) -> dict[str, Any]:
    """The ``summary.json`` document of an envelope."""
    done = [p for p in env.points if p.status != "failed"]
    worst = min(done, key=lambda p: p.min_safety_factor) if done else None
    lives = [p for p in done if math.isfinite(p.shortest_life_hours)]
    shortest = min(lives, key=lambda p: p.shortest_life_hours) if lives else None
    limiting: dict[str, int] = {}
    for p in done:
        limiting[p.limiting_part] = limiting.get(p.limiting_part, 0) + 1
    return json_number(
        {
            "rotcyl_version": version(),
            "speeds_rad_s": env.speeds.tolist(),
            "pressures_pa": None if env.pressures is None else env.pressures.tolist(),
            "margin": env.margin,
            "points": len(env.points),
            "failed": sum(p.status == "failed" for p in env.points),
            "not_converged": sum(p.status == "not_converged" for p in env.points),
            "safe_fraction": env.safe_fraction,
            "lowest_safety_factor": None if worst is None else worst.min_safety_factor,
            "lowest_at": None if worst is None else {
                "speed_rad_s": worst.speed, "supply_pressure_pa": worst.supply_pressure,
                "part": worst.limiting_part, "check": worst.limiting_check,
            },
            "shortest_life_hours": None if shortest is None else shortest.shortest_life_hours,
            "shortest_life_at": None if shortest is None else {
                "speed_rad_s": shortest.speed, "supply_pressure_pa": shortest.supply_pressure,
                "bearing": shortest.life_part,
            },
            "points_limited_by": limiting,
            "workers": env.workers,
            "wall_time_s": env.wall_time,
            "message": env.message,
        }
    )


def write_envelope(env: StrengthEnvelope, folder: Path, figures: bool = True) -> None:
    """``envelope.csv``, ``summary.json`` and ``figures/envelope.png``."""
    write_text_atomic(folder / "envelope.csv", envelope_csv(env))
    write_json(folder / "summary.json", env.summary)
    if figures:
        from rotcyl.output import plotting

        plotting.save(env.plot(), folder / "figures" / "envelope.png")


def _trade_row(o: TradeOption) -> list[Any]:
    return [
        o.label, o.moving_mass, o.reduced_inertia, o.mechanical_efficiency, o.friction_guide,
        o.friction_pin, o.speed, o.min_safety_factor, o.limiting_part, o.limiting_check,
        o.shortest_life_hours, o.life_part, int(o.pareto),
    ]


def trade_csv(trade: TradeStudy) -> str:
    """The ``trade.csv`` text: one row per option."""
    return csv_text(TRADE_COLUMNS, (_trade_row(o) for o in trade.options))


def trade_frame(trade: TradeStudy) -> pandas.DataFrame:
    """``trade.csv`` as a DataFrame indexed by ``label`` (units in ``attrs["units"]``)."""
    import pandas as pd

    frame = pd.DataFrame([_trade_row(o) for o in trade.options], columns=list(TRADE_COLUMNS))
    frame["pareto"] = frame["pareto"].astype(bool)
    frame["mechanical_efficiency"] = frame["mechanical_efficiency"].astype(float)
    frame = frame.set_index("label")
    frame.attrs["units"] = units_of("trade.csv", TRADE_COLUMNS)
    return frame


def trade_summary(trade: TradeStudy) -> dict[str, Any]:
    """The ``summary.json`` document of a trade study."""
    return json_number(
        {
            "rotcyl_version": version(),
            "options": [
                {**{k: v for k, v in o.__dict__.items()}, "materials": o.materials}
                for o in trade.options
            ],
            "pareto_front": [o.label for o in trade.front],
            "objectives": [
                "min moving_mass_kg", "max min_safety_factor", "max mechanical_efficiency",
                "max shortest_life_hours",
            ],
            "wall_time_s": trade.wall_time,
            "message": trade.message,
        }
    )


def write_trade(trade: TradeStudy, folder: Path, figures: bool = True) -> None:
    """``trade.csv``, ``summary.json`` and ``figures/trade.png``."""
    write_text_atomic(folder / "trade.csv", trade_csv(trade))
    write_json(folder / "summary.json", trade.summary)
    if figures:
        from rotcyl.output import plotting

        plotting.save(trade.plot(), folder / "figures" / "trade.png")
