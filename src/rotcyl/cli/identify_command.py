"""``rotcyl identify``: fit config keys to measured records (the command of :func:`rotcyl.identify`).

::

    rotcyl identify CONFIG --record FILE.csv[:key=value,...] [--record ...]
                    --fit KEY[=LO:HI] [--fit ...] --out DIR
                    [--kind KIND] [--sigma S] [--starts N] [--seed N] [--workers N]
                    [--profile KEY] [--initial-speed fit|first] [--absolute-sigma]
                    [--max-nfev N] [--set KEY=VALUE ...] [--overwrite] [--no-figures]
                    [--no-progress]

``add_arguments(parser)`` declares the arguments on a (sub-)parser; ``run(args)`` parses the
records and keys, calls the API, writes the folder (atomically: an interrupted or failed
fit leaves nothing behind) and prints the result's lines. Exit codes: 0 done; 2 a bad
argument, record or output folder (one line, no traceback); 1 a failed model run;
128 + the signal number when interrupted (130 for Ctrl-C).
"""

from __future__ import annotations

import argparse
import math
import os
import re
import signal
import sys
import tomllib
from pathlib import Path
from typing import Any

from rotcyl.config_text import ConfigError, preset_names

#: The Python parameter of each option, as the library's messages name them.
_FLAGS = {
    "fit key ": "--fit ",
    "fit[": "--fit [",
    "fit is empty": "--fit is missing",
    "records": "--record",
    "starts = ": "--starts ",
    "workers = ": "--workers ",
    "profile = ": "--profile ",
    "sigma = ": "--sigma ",
    "seed = ": "--seed ",
    "max_nfev = ": "--max-nfev ",
    "initial_speed = ": "--initial-speed ",
}


def _positive_int(option: str, high: int) -> Any:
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


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"--sigma {text!r} is invalid: allowed is a number > 0")
    return value


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Declare the arguments of ``rotcyl identify`` on ``p``."""
    p.add_argument(
        "config", help="TOML configuration file, or a preset name (see 'rotcyl presets')"
    )
    p.add_argument(
        "--record",
        action="append",
        default=[],
        required=True,
        metavar="FILE.csv[:key=value,...]",
        help="a measured record (repeatable); after ':' its options (kind, name, sigma, speed, "
        "chamber) and config overrides, e.g. FILE.csv:mass.output2_inertia=0.05",
    )
    p.add_argument(
        "--fit",
        action="append",
        default=[],
        required=True,
        metavar="KEY[=LO:HI]",
        help="a numeric config key to fit, with bounds (repeatable); NAME:KEY for record NAME only",
    )
    p.add_argument(
        "--kind",
        choices=("coastdown", "torque_speed", "indicator", "timeseries"),
        help="the kind of records that name none in their [record] table",
    )
    p.add_argument(
        "--sigma",
        type=_positive_float,
        help="noise of records that give none, in their column's unit",
    )
    p.add_argument(
        "--starts",
        type=_positive_int("--starts", 1000),
        default=1,
        help="local fits (Latin hypercube starts, default 1)",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the starts (default 0)")
    p.add_argument(
        "--workers",
        type=_positive_int("--workers", 4096),
        default=1,
        help="processes for the runs the batch cannot do (default 1)",
    )
    p.add_argument("--profile", metavar="KEY", help="profile likelihood of one fitted key")
    p.add_argument(
        "--initial-speed",
        choices=("fit", "first"),
        default="fit",
        help="a coast-down's initial speed: fitted (default) or its first sample",
    )
    p.add_argument(
        "--absolute-sigma",
        action="store_true",
        help="take the given sigma as exact: covariance (J^T J)^-1",
    )
    p.add_argument(
        "--max-nfev",
        type=_positive_int("--max-nfev", 100000),
        default=200,
        help="evaluations of one local fit at most (default 200)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one config value, e.g. damping.block=0.01 (repeatable)",
    )
    p.add_argument(
        "--out",
        required=True,
        help="output folder: new, empty, or (with --overwrite) an earlier rotcyl output",
    )
    p.add_argument(
        "--overwrite", action="store_true", help="replace an earlier rotcyl output in --out"
    )
    p.add_argument(
        "--no-figures", action="store_true", help="draw no figures (every CSV/JSON file the same)"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def _value(text: str) -> Any:
    """A TOML value (number, boolean, quoted string), else the text itself."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_record(text: str) -> tuple[str, dict[str, Any]]:
    """``FILE.csv[:key=value,...]`` -> ``(FILE.csv, {key: value})``."""
    if os.path.exists(text) or ":" not in text:
        return text, {}
    path, _, rest = text.partition(":")
    options: dict[str, Any] = {}
    for item in rest.split(","):
        key, eq, value = item.partition("=")
        if not eq or not key.strip():
            raise ConfigError(
                f"--record {text!r} is invalid: allowed is FILE.csv[:key=value,...] "
                "(e.g. coast.csv:mass.output2_inertia=0.05,sigma=0.1)"
            )
        options[key.strip()] = _value(value.strip())
    return path, options


def parse_fit(text: str) -> tuple[str, tuple[float, float] | None]:
    """``KEY`` or ``KEY=LO:HI`` -> ``(KEY, None | (LO, HI))``."""
    key, eq, bounds = text.partition("=")
    if not eq:
        return key.strip(), None
    lo, colon, hi = bounds.partition(":")
    try:
        if not colon:
            raise ValueError
        return key.strip(), (float(lo), float(hi))
    except ValueError:
        raise ConfigError(
            f"--fit {text!r} is invalid: allowed is KEY or KEY=LO:HI (e.g. damping.block=0:0.1)"
        ) from None


def as_flags(message: str) -> str:
    """A library message in the words of the command line."""
    for python, flag in _FLAGS.items():
        if message.startswith(python):
            return flag + message[len(python) :]
    if message.startswith("override "):
        return "--set " + message[len("override ") :]
    return message


def _load(args: argparse.Namespace) -> Any:
    from rotcyl.parameters import load_config, preset_config

    if not Path(args.config).exists() and args.config in preset_names():
        return preset_config(args.config, args.set)
    return load_config(Path(args.config), args.set)


def _identify(args: argparse.Namespace) -> int:
    from rotcyl import api
    from rotcyl.output.folder import output_folder, plan_output, write_config_toml

    config = _load(args)
    records = [parse_record(text) for text in args.record]
    fit: dict[str, tuple[float, float] | None] = {}
    for text in args.fit:
        key, bounds = parse_fit(text)
        if key in fit:
            raise ConfigError(f"--fit {key!r} is given twice: allowed is each key once")
        fit[key] = bounds
    figures = not args.no_figures
    plan = plan_output(
        args.out,
        option="--out",
        overwrite=args.overwrite,
        inputs=[args.config, *(path for path, _ in records)],
        argv=["rotcyl", *getattr(args, "argv", sys.argv[1:])],
        config_source=args.config,
        figures=figures,
    )
    with output_folder(plan) as tmp:
        result = api.identify(
            config,
            records,
            fit,
            kind=args.kind,
            sigma=args.sigma,
            initial_speed=args.initial_speed,
            starts=args.starts,
            seed=args.seed,
            workers=args.workers,
            profile=args.profile,
            absolute_sigma=args.absolute_sigma,
            max_nfev=args.max_nfev,
            progress=not args.no_progress,
        )
        result.write_into(tmp, figures=figures)
        write_config_toml(tmp, config)
    print(result.message)
    print(f"written to {args.out}")
    return 0


def run(args: argparse.Namespace) -> int:
    """Run ``rotcyl identify`` with parsed ``args``; returns the exit code."""
    from rotcyl.output.mplconfig import matplotlib_config_dir

    matplotlib_config_dir()
    try:
        return _identify(args)
    except KeyboardInterrupt as exc:
        signum = int(getattr(exc, "signum", signal.SIGINT))
        print(f"rotcyl: interrupted by {signal.Signals(signum).name}", file=sys.stderr)
        return 128 + signum
    except ConfigError as exc:
        print(f"rotcyl: error: {as_flags(str(exc))}", file=sys.stderr)
        return 2
    except OSError as exc:
        from rotcyl.results import OutputError

        if isinstance(exc, OutputError):
            print(f"rotcyl: error: {exc}", file=sys.stderr)
            return 2
        raise
    except RuntimeError as exc:
        line = re.sub(r"\s+", " ", str(exc))
        print(f"rotcyl: failed: {line}", file=sys.stderr)
        return 1
