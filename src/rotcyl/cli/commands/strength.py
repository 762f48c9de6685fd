"""``rotcyl strength``, ``rotcyl trade`` and ``rotcyl materials``: the parts dimensioned.

::

    rotcyl strength CONFIG --out DIR [--speed W] [--criterion goodman|gerber|soderberg]
    rotcyl strength CONFIG --out DIR --speeds A:B:N [--pressures A:B:N] [--margin 1.5]
    rotcyl trade CONFIG --out DIR [--materials PART=M1,M2 ...] [--sets paper|NAME,...]
    rotcyl materials [CONFIG] [--out DIR]
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from typing import Any

from rotcyl.cli.arguments import OUT, arg, bounded_float, figure_style, workers
from rotcyl.cli.command import Command, Study, Values, config_of, output_folder
from rotcyl.cli.library import ConfigError, api

#: Largest envelope the command runs (``--speeds`` x ``--pressures``).
MAX_ENVELOPE_POINTS = 2500

_CONFIG = arg(
    "config", help="TOML configuration file with [parts], or a preset name (see 'rotcyl presets')"
)
_SET = arg(
    "--set",
    action="append",
    default=[],
    metavar="KEY=VALUE",
    help="override one config value, e.g. parts.rod_diameter=0.012 (repeatable)",
)
_SPEED = arg(
    "--speed",
    type=bounded_float("--speed", 1e-6, 1e5),
    default=None,
    help="block speed [rad/s] (default: the operating point)",
)


# --------------------------------------------------------------------------- strength


def check_strength(args: argparse.Namespace) -> Values:
    """``--speeds`` / ``--pressures`` as arrays (the envelope), or none (one point)."""
    from rotcyl.cli.ranges import parse_range

    if args.pressures is not None and args.speeds is None:
        raise ConfigError("--pressures needs --speeds: allowed is --speeds A:B:N [--pressures A:B:N]")
    if args.speeds is not None and args.speed is not None:
        raise ConfigError("--speed is invalid with --speeds: allowed is one of them")
    if args.speeds is None:
        return {}
    speeds = parse_range(
        args.speeds, "--speeds", "block speeds in rad/s", "50:300:6", minimum_count=1, above=0.0
    )
    pressures = None
    if args.pressures is not None:
        pressures = parse_range(
            args.pressures,
            "--pressures",
            "absolute supply pressures in Pa",
            "3e5:8e5:6",
            minimum_count=1,
            above=0.0,
        )
    count = speeds.size * (1 if pressures is None else pressures.size)
    if count > MAX_ENVELOPE_POINTS:
        raise ConfigError(
            f"--speeds x --pressures is {count} points: allowed are at most {MAX_ENVELOPE_POINTS}"
        )
    return {"speeds": speeds, "pressures": pressures}


def call_strength(args: argparse.Namespace, config: Any) -> Any:
    """The parts at one operating point, or the envelope over ``--speeds`` (x ``--pressures``)."""
    if args.speeds is None:
        return api.strength(config, args.speed, criterion=args.criterion)
    if args.criterion is not None:
        from rotcyl.studies.strength.study import with_criterion

        config = with_criterion(config, args.criterion)
    return api.strength_envelope(
        config, args.speeds, args.pressures, margin=args.margin, workers=args.workers
    )


# --------------------------------------------------------------------------- trade


def parse_materials(items: Sequence[str]) -> dict[str, list[str]]:
    """``["rod=a,b", "pins=c"]`` -> ``{"rod": ["a", "b"], "pins": ["c"]}`` (one-line errors)."""
    out: dict[str, list[str]] = {}
    for item in items:
        part, sep, names = item.partition("=")
        chosen = [n.strip() for n in names.split(",") if n.strip()]
        if not sep or not part.strip() or not chosen:
            raise ConfigError(
                f"--materials {item!r} is invalid: expected PART=M1,M2, e.g. "
                "rod=steel-42CrMo4,aluminium-7075"
            )
        if part.strip() in out:
            raise ConfigError(f"--materials {part.strip()} is given twice: allowed is once per part")
        out[part.strip()] = chosen
    return out


def check_trade(args: argparse.Namespace) -> Values:
    """``--materials`` as a mapping and ``--sets`` as names (at least one of them)."""
    materials = parse_materials(args.materials)
    sets: Any = None
    if args.sets is not None:
        names = [n.strip() for n in args.sets.split(",") if n.strip()]
        sets = "paper" if names == ["paper"] else names
    if not materials and sets is None:
        raise ConfigError("trade needs --materials or --sets: allowed is at least one of them")
    return {"materials": materials or None, "sets": sets}


# --------------------------------------------------------------------------- materials


def materials(args: argparse.Namespace) -> int:
    """``rotcyl materials``: the table printed, or with ``--out`` its CSV and sources."""
    config = config_of(args.config, args.set) if args.config is not None else None
    result = api.materials(config)
    if args.out is None:
        print(result.text())
        print(result.message)
        return 0
    style = figure_style(args)
    with output_folder(args, config, [args.config] if args.config else []) as tmp, style:
        result.write_into(tmp, figures=not args.no_figures)
    print(f"{result.message}; written to {args.out}")
    return 0


COMMANDS = (
    Study(
        "strength",
        help="the parts at the operating point (stresses, fatigue, buckling, contact, bearing "
        "life), or the safe operating envelope with --speeds: CSV, summary.json, figures",
        arguments=(
            _CONFIG,
            *OUT,
            _SET,
            _SPEED,
            arg(
                "--criterion",
                choices=["goodman", "gerber", "soderberg"],
                default=None,
                help="fatigue criterion (default parts.criterion, goodman)",
            ),
            arg(
                "--speeds",
                metavar="A:B:N",
                default=None,
                help="the safe operating envelope over N block speeds from A to B [rad/s]",
            ),
            arg(
                "--pressures",
                metavar="A:B:N",
                default=None,
                help="... and N absolute supply pressures from A to B [Pa] (with [pneumatics])",
            ),
            arg(
                "--margin",
                type=bounded_float("--margin", 1e-3, 1e3),
                default=1.5,
                help="the safety factor whose contour the envelope draws (default 1.5)",
            ),
            workers(
                4096,
                help="parallel processes of the envelope (default: one per CPU core)",
                default=None,
            ),
        ),
        check=check_strength,
        call=call_strength,
        flags=("speed", "speeds", "pressures", "margin", "workers", "criterion"),
    ),
    Study(
        "trade",
        help="material trade study at the operating point: trade.csv, Pareto front, figure",
        arguments=(
            _CONFIG,
            *OUT,
            _SET,
            arg(
                "--materials",
                action="append",
                default=[],
                metavar="PART=M1,M2",
                help="materials tried for one part (rod, pins, crank, stones, pistons, "
                "cylinders, plate), repeatable: every combination is an option",
            ),
            arg(
                "--sets",
                default=None,
                metavar="paper|NAME,...",
                help="named material sets of 'rotcyl materials' ('paper': steel, prototype, "
                "bronze)",
            ),
            arg(
                "--speed",
                type=bounded_float("--speed", 1e-6, 1e5),
                default=None,
                help="block speed [rad/s] (default: each option's operating point)",
            ),
            arg(
                "--keep-friction",
                action="store_true",
                help="keep the config's [friction] (default: the materials' friction pairs)",
            ),
        ),
        check=check_trade,
        call=lambda args, config: api.trade(
            config,
            args.materials,
            sets=args.sets,
            speed=args.speed,
            friction_from_materials=not args.keep_friction,
        ),
        flags=("speed", "materials", "sets"),
    ),
    Command(
        "materials",
        help="the materials table of [parts] (every value with its source in --out)",
        arguments=(
            arg(
                "config",
                nargs="?",
                default=None,
                help="TOML configuration file with [parts], or a preset name (its user "
                "materials)",
            ),
            _SET,
            arg(
                "--out",
                default=None,
                help="output folder: new, empty, or (with --overwrite) an earlier rotcyl output",
            ),
            *OUT[1:],
        ),
        action=materials,
    ),
)
