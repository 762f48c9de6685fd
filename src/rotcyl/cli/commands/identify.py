"""``rotcyl identify``: fit config keys to measured records (:func:`rotcyl.identify`).

::

    rotcyl identify CONFIG --record FILE.csv[:key=value,...] [--record ...]
                    --fit KEY[=LO:HI] [--fit ...] --out DIR
                    [--kind KIND] [--sigma S] [--starts N] [--seed N] [--workers N]
                    [--profile KEY] [--initial-speed fit|first] [--absolute-sigma]
                    [--max-nfev N] [--set KEY=VALUE ...] [--overwrite] [--no-figures]
                    [--no-progress]

The records and keys are parsed before the config is read; the folder is written
atomically (an interrupted or failed fit leaves nothing behind). Exit codes as every
command's: 0 done, 2 a bad argument, record or output folder, 1 a failed model run,
128 + the signal number when interrupted.
"""

from __future__ import annotations

import argparse
import math
import os
import tomllib
from typing import Any

from rotcyl.cli.arguments import PROGRESS, arg, positive_int, progress, run_arguments, seed
from rotcyl.cli.command import Study, Values
from rotcyl.cli.library import api
from rotcyl.errors import ConfigError

#: Library messages that name a Python argument in a phrase of their own, said as the flag.
_PHRASES = {
    "fit key ": "--fit ",
    "fit[": "--fit [",
    "fit is empty": "--fit is missing",
    "records": "--record",
}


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


def check(args: argparse.Namespace) -> Values:
    """The records and the keys to fit, parsed (each key once)."""
    records = [parse_record(text) for text in args.record]
    fit: dict[str, tuple[float, float] | None] = {}
    for text in args.fit:
        key, bounds = parse_fit(text)
        if key in fit:
            raise ConfigError(f"--fit {key!r} is given twice: allowed is each key once")
        fit[key] = bounds
    return {"records": records, "fit_keys": fit, "record_files": [p for p, _ in records]}


def call(args: argparse.Namespace, config: Any) -> Any:
    """:func:`rotcyl.identify`, its messages in the command line's words."""
    try:
        return api.identify(
            config,
            args.records,
            args.fit_keys,
            kind=args.kind,
            sigma=args.sigma,
            initial_speed=args.initial_speed,
            starts=args.starts,
            seed=args.seed,
            workers=args.workers,
            profile=args.profile,
            absolute_sigma=args.absolute_sigma,
            max_nfev=args.max_nfev,
            progress=progress(args),
        )
    except ConfigError as exc:
        message = str(exc)
        for python, flag in _PHRASES.items():
            if message.startswith(python):
                raise ConfigError(flag + message[len(python) :]) from None
        raise


def _sigma(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"--sigma {text!r} is invalid: allowed is a number > 0")
    return value


def _message(result: Any, args: argparse.Namespace) -> str:
    return f"{result.message}\nwritten to {args.out}"


COMMANDS = (
    Study(
        "identify",
        help="fit config keys to measured records (coast-downs, torque-speed points, "
        "indicator records, time series): fit.csv, identified.toml, residuals, figures",
        arguments=(
            *run_arguments(),
            arg(
                "--record",
                action="append",
                default=[],
                required=True,
                metavar="FILE.csv[:key=value,...]",
                help="a measured record (repeatable); after ':' its options (kind, name, sigma, "
                "speed, chamber) and config overrides, e.g. FILE.csv:mass.output2_inertia=0.05",
            ),
            arg(
                "--fit",
                action="append",
                default=[],
                required=True,
                metavar="KEY[=LO:HI]",
                help="a numeric config key to fit, with bounds (repeatable); NAME:KEY for record "
                "NAME only",
            ),
            arg(
                "--kind",
                choices=("coastdown", "torque_speed", "indicator", "timeseries"),
                help="the kind of records that name none in their [record] table",
            ),
            arg("--sigma", type=_sigma, help="noise of records that give none, in their column's unit"),
            arg(
                "--starts",
                type=positive_int("--starts", 1, 1000),
                default=1,
                help="local fits (Latin hypercube starts, default 1)",
            ),
            seed("starts"),
            arg(
                "--workers",
                type=positive_int("--workers", 1, 4096),
                default=1,
                help="processes for the runs the batch cannot do (default 1)",
            ),
            arg("--profile", metavar="KEY", help="profile likelihood of one fitted key"),
            arg(
                "--initial-speed",
                choices=("fit", "first"),
                default="fit",
                help="a coast-down's initial speed: fitted (default) or its first sample",
            ),
            arg(
                "--absolute-sigma",
                action="store_true",
                help="take the given sigma as exact: covariance (J^T J)^-1",
            ),
            arg(
                "--max-nfev",
                type=positive_int("--max-nfev", 1, 100000),
                default=200,
                help="evaluations of one local fit at most (default 200)",
            ),
            PROGRESS,
        ),
        check=check,
        call=call,
        inputs=("config", "record_files"),
        message=_message,
        flags=("starts", "workers", "profile", "sigma", "seed", "max_nfev", "initial_speed"),
    ),
)
