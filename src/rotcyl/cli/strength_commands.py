"""The commands of the strength study: ``strength``, ``trade`` and ``materials``.

Each command is ``add_arguments(parser)`` (its options on an argparse parser) and
``run(args) -> int`` (parse, call the API, save under the output-folder rules, print one
line). ``run`` reports a user error itself, on one line in the command line's words, with
exit code 2 (1 for a failed computation), so it can be called from any command table::

    rotcyl strength CONFIG --out DIR [--speed W] [--criterion goodman|gerber|soderberg]
    rotcyl strength CONFIG --out DIR --speeds A:B:N [--pressures A:B:N] [--margin 1.5] [--workers N]
    rotcyl trade CONFIG --out DIR [--materials PART=M1,M2 ...] [--sets paper|NAME,...] [--speed W]
    rotcyl materials [CONFIG] [--out DIR]

The three command tables: :data:`COMMANDS` (name -> (help, add_arguments, run)).
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rotcyl.config_text import ConfigError, preset_names

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.parameters import EngineConfig

#: Largest envelope the command runs (``--speeds`` x ``--pressures``).
MAX_ENVELOPE_POINTS = 2500
#: The Python parameter of each option, as the library's messages name them.
FLAGS: tuple[str, ...] = (
    "speed", "speeds", "pressures", "margin", "workers", "criterion", "materials", "sets",
)


# --------------------------------------------------------------------------- shared


def _common(p: argparse.ArgumentParser, config_required: bool = True) -> None:
    help_ = "TOML configuration file with [parts], or a preset name (see 'rotcyl presets')"
    if config_required:
        p.add_argument("config", help=help_)
    else:
        p.add_argument("config", nargs="?", default=None, help=help_ + " (its user materials)")
    p.add_argument(
        "--set", action="append", default=[], metavar="KEY=VALUE",
        help="override one config value, e.g. parts.rod_diameter=0.012 (repeatable)",
    )


def _out(p: argparse.ArgumentParser, required: bool = True) -> None:
    p.add_argument(
        "--out", required=required,
        help="output folder: new, empty, or (with --overwrite) an earlier rotcyl output",
    )
    p.add_argument(
        "--overwrite", action="store_true",
        help="replace an earlier rotcyl output in --out (never a folder with other files)",
    )
    p.add_argument(
        "--no-figures", action="store_true",
        help="draw no figures: no .png written, every CSV/JSON file the same",
    )


def _load(args: argparse.Namespace) -> EngineConfig:
    """CONFIG as a TOML file, or a shipped preset's name (a file of that name wins)."""
    from rotcyl.parameters import load_config, preset_config

    path = Path(args.config)
    if not path.exists() and args.config in preset_names():
        return preset_config(args.config, args.set)
    return load_config(path, args.set)


@contextmanager
def _folder(args: argparse.Namespace, config: EngineConfig | None, command: str) -> Iterator[Path]:
    """The checked output folder (refused before any computation); ``config.toml`` and the
    manifest are added on success."""
    from rotcyl.output.folder import output_folder, plan_output, write_config_toml

    plan = plan_output(
        args.out,
        option="--out",
        overwrite=args.overwrite,
        inputs=[args.config] if getattr(args, "config", None) else [],
        argv=["rotcyl", *getattr(args, "argv", [command])],
        config_source=getattr(args, "config", None),
        figures=not args.no_figures,
    )
    with output_folder(plan) as tmp:
        yield tmp
        if config is not None:
            write_config_toml(tmp, config)


def as_flags(message: str) -> str:
    """A library message in the command line's words (``speed = 0 ...`` -> ``--speed 0 ...``)."""
    if message.startswith("override "):
        return "--set " + message[len("override ") :]
    pattern = re.compile(rf"^({'|'.join(FLAGS)})(\[\d+\])? = ")
    return pattern.sub(lambda m: f"--{m[1]}{m[2] or ''} ", message, count=1)


def _guarded(body: Callable[[argparse.Namespace], int], args: argparse.Namespace) -> int:
    """Run ``body``; a user error is one line and exit 2, a failed computation exit 1."""
    from rotcyl.results import OutputError

    try:
        return body(args)
    except ConfigError as exc:
        print(f"rotcyl: error: {as_flags(str(exc))}", file=sys.stderr)
        return 2
    except OutputError as exc:
        print(f"rotcyl: error: {exc}", file=sys.stderr)
        return 2
    except RuntimeError as exc:
        print(f"rotcyl: failed: {' '.join(str(exc).split())}", file=sys.stderr)
        return 1


def _number(option: str, low: float, high: float) -> Callable[[str], float]:
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = float("nan")
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(
                f"{option} {text!r} is invalid: allowed is a number {low:g} <= x <= {high:g}"
            )
        return value

    return parse


def _count(option: str, high: int) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = 0
        if not 1 <= value <= high:
            raise argparse.ArgumentTypeError(
                f"{option} {text!r} is invalid: allowed is an integer 1 <= n <= {high}"
            )
        return value

    return parse


# --------------------------------------------------------------------------- strength


def add_strength_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``rotcyl strength``."""
    _common(p)
    _out(p)
    p.add_argument("--speed", type=_number("--speed", 1e-6, 1e5), default=None,
                   help="block speed [rad/s] (default: the operating point)")
    p.add_argument("--criterion", choices=["goodman", "gerber", "soderberg"], default=None,
                   help="fatigue criterion (default parts.criterion, goodman)")
    p.add_argument("--speeds", metavar="A:B:N", default=None,
                   help="the safe operating envelope over N block speeds from A to B [rad/s]")
    p.add_argument("--pressures", metavar="A:B:N", default=None,
                   help="... and N absolute supply pressures from A to B [Pa] (with [pneumatics])")
    p.add_argument("--margin", type=_number("--margin", 1e-3, 1e3), default=1.5,
                   help="the safety factor whose contour the envelope draws (default 1.5)")
    p.add_argument("--workers", type=_count("--workers", 4096), default=None,
                   help="parallel processes of the envelope (default: one per CPU core)")


def _strength(args: argparse.Namespace) -> int:
    from rotcyl import api
    from rotcyl.cli.ranges import parse_range

    if args.pressures is not None and args.speeds is None:
        raise ConfigError("--pressures needs --speeds: allowed is --speeds A:B:N [--pressures A:B:N]")
    if args.speeds is not None and args.speed is not None:
        raise ConfigError("--speed is invalid with --speeds: allowed is one of them")
    config = _load(args)
    if args.speeds is None:
        with _folder(args, config, "strength") as tmp:
            result: Any = api.strength(config, args.speed, criterion=args.criterion)
            result.write_into(tmp, figures=not args.no_figures)
        print(result.message)
        return 0
    speeds = parse_range(args.speeds, "--speeds", "block speeds in rad/s", "50:300:6",
                         minimum_count=1, above=0.0)
    pressures = None
    if args.pressures is not None:
        pressures = parse_range(args.pressures, "--pressures", "absolute supply pressures in Pa",
                                "3e5:8e5:6", minimum_count=1, above=0.0)
    count = speeds.size * (1 if pressures is None else pressures.size)
    if count > MAX_ENVELOPE_POINTS:
        raise ConfigError(
            f"--speeds x --pressures is {count} points: allowed are at most {MAX_ENVELOPE_POINTS}"
        )
    if args.criterion is not None:
        from rotcyl.studies.strength.study import with_criterion

        config = with_criterion(config, args.criterion)
    with _folder(args, config, "strength") as tmp:
        result = api.strength_envelope(
            config, speeds, pressures, margin=args.margin, workers=args.workers
        )
        result.write_into(tmp, figures=not args.no_figures)
    print(result.message)
    return 0


def run_strength(args: argparse.Namespace) -> int:
    """``rotcyl strength``: the parts at the operating point, or the envelope over a grid."""
    return _guarded(_strength, args)


# --------------------------------------------------------------------------- trade


def add_trade_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``rotcyl trade``."""
    _common(p)
    _out(p)
    p.add_argument("--materials", action="append", default=[], metavar="PART=M1,M2",
                   help="materials tried for one part (rod, pins, crank, stones, pistons, "
                   "cylinders, plate), repeatable: every combination is an option")
    p.add_argument("--sets", default=None, metavar="paper|NAME,...",
                   help="named material sets of 'rotcyl materials' ('paper': steel, prototype, bronze)")
    p.add_argument("--speed", type=_number("--speed", 1e-6, 1e5), default=None,
                   help="block speed [rad/s] (default: each option's operating point)")
    p.add_argument("--keep-friction", action="store_true",
                   help="keep the config's [friction] (default: the materials' friction pairs)")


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


def _trade(args: argparse.Namespace) -> int:
    from rotcyl import api

    materials = parse_materials(args.materials)
    sets: Any = None
    if args.sets is not None:
        names = [n.strip() for n in args.sets.split(",") if n.strip()]
        sets = "paper" if names == ["paper"] else names
    if not materials and sets is None:
        raise ConfigError("trade needs --materials or --sets: allowed is at least one of them")
    config = _load(args)
    with _folder(args, config, "trade") as tmp:
        result = api.trade(config, materials or None, sets=sets, speed=args.speed,
                           friction_from_materials=not args.keep_friction)
        result.write_into(tmp, figures=not args.no_figures)
    print(result.message)
    return 0


def run_trade(args: argparse.Namespace) -> int:
    """``rotcyl trade``: material combinations at the operating point, their Pareto front."""
    return _guarded(_trade, args)


# --------------------------------------------------------------------------- materials


def add_materials_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``rotcyl materials``."""
    _common(p, config_required=False)
    _out(p, required=False)


def _materials(args: argparse.Namespace) -> int:
    from rotcyl import api

    config = _load(args) if args.config is not None else None
    result = api.materials(config)
    if args.out is None:
        print(result.text())
        print(result.message)
        return 0
    with _folder(args, config, "materials") as tmp:
        result.write_into(tmp, figures=not args.no_figures)
    print(f"{result.message}; written to {args.out}")
    return 0


def run_materials(args: argparse.Namespace) -> int:
    """``rotcyl materials``: the table (printed, or with ``--out`` its CSV and sources)."""
    return _guarded(_materials, args)


#: name -> (help, add_arguments, run) of each command, for the command table.
COMMANDS: dict[str, tuple[str, Callable[[argparse.ArgumentParser], None],
                          Callable[[argparse.Namespace], int]]] = {
    "strength": (
        "the parts at the operating point (stresses, fatigue, buckling, contact, bearing "
        "life), or the safe operating envelope with --speeds: CSV, summary.json, figures",
        add_strength_arguments,
        run_strength,
    ),
    "trade": (
        "material trade study at the operating point: trade.csv, Pareto front, figure",
        add_trade_arguments,
        run_trade,
    ),
    "materials": (
        "the materials table of [parts] (every value with its source in --out)",
        add_materials_arguments,
        run_materials,
    ),
}
