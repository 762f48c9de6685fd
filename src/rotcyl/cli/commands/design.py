"""The design studies: ``rotcyl sweep``, ``sensitivity`` and ``optimize`` over config keys."""

from __future__ import annotations

import argparse
import math
from typing import Any

from rotcyl.cli.arguments import (
    PROGRESS,
    STUDY,
    arg,
    bounded_float,
    positive_int,
    progress,
    run_arguments,
    seed,
    workers,
)
from rotcyl.cli.command import Study, Values, written_to
from rotcyl.cli.library import ConfigError, api
from rotcyl.config.text import quote


def each_design(args: argparse.Namespace) -> dict[str, Any]:
    """The keywords the three studies share: the seed, the workers and the study of a design."""
    return {
        "seed": args.seed,
        "workers": args.workers,
        "study": args.study,
        "speed": args.speed,
        "progress": progress(args),
    }


def check_study(args: argparse.Namespace) -> None:
    """``--study steady-cycle`` needs ``--speed W``, a block speed > 0 [rad/s]."""
    if args.study != "steady-cycle":
        return
    if args.speed is None:
        raise ConfigError("--study steady-cycle needs --speed W: allowed is a block speed > 0 rad/s")
    if not (math.isfinite(args.speed) and args.speed > 0.0):
        raise ConfigError(
            f"--speed {quote(args.speed)} is invalid: allowed is a block speed > 0 rad/s "
            "for --study steady-cycle"
        )


def check_sweep(args: argparse.Namespace) -> Values:
    from rotcyl.cli.sweep_args import journal_path, parse_list, parse_vary

    check_study(args)
    sampled = args.sample is not None
    if args.designs is not None and (args.vary or sampled):
        raise ConfigError("--designs is invalid with --vary or --sample: allowed is one of them")
    if args.designs is None and not args.vary:
        raise ConfigError("rotcyl sweep needs --vary KEY=LOW:HIGH[:N] (repeatable) or --designs")
    if sampled and args.n is None:
        raise ConfigError("--sample needs --n: allowed is an integer >= 1 designs")
    return {
        "vary": parse_vary(args.vary, sampled) if args.vary else None,
        "metrics": parse_list(args.metrics, "--metrics"),
        "pareto": parse_list(args.pareto, "--pareto", count=2),
        "journal": journal_path(args.out),
    }


def call_sweep(args: argparse.Namespace, config: Any) -> Any:
    return api.sweep(
        config,
        args.vary,
        metrics=args.metrics,
        sample=args.sample,
        n=args.n,
        designs=args.designs,
        pareto=args.pareto,
        journal=args.journal,
        resume=args.resume,
        scheduler=args.scheduler,
        **each_design(args),
    )


def sweep_message(result: Any, args: argparse.Namespace) -> str:
    args.journal.unlink(missing_ok=True)  # the sweep's own journal, now in the folder's table
    return written_to(result, args)


def ranges(command: str) -> Any:
    """``check`` of sensitivity and optimize: ``--vary KEY=LOW:HIGH``, at least one."""

    def check(args: argparse.Namespace) -> Values:
        from rotcyl.cli.sweep_args import parse_vary

        vary = parse_vary(args.vary, sampled=True)
        if not vary:
            raise ConfigError(f"rotcyl {command} needs --vary KEY=LOW:HIGH (repeatable)")
        check_study(args)
        return {"vary": vary}

    return check


def call_sensitivity(args: argparse.Namespace, config: Any) -> Any:
    return api.sensitivity(
        config,
        args.vary,
        args.metric,
        method=args.method,
        n=args.n,
        **each_design(args),
    )


def call_optimize(args: argparse.Namespace, config: Any) -> Any:
    return api.optimize(
        config,
        args.vary,
        args.objective,
        constraints=args.constraint,
        popsize=args.popsize,
        maxiter=args.maxiter,
        tol=args.tol,
        **each_design(args),
    )


def vary(what: str, metavar: str = "KEY=LOW:HIGH") -> Any:
    return arg("--vary", action="append", default=[], metavar=metavar, help=what)


COMMANDS = (
    Study(
        "sweep",
        help="many designs of a config: sweep.csv, sweep.parquet, summary.json, figures/",
        arguments=(
            *run_arguments(),
            vary(
                "a config key to vary: LOW:HIGH:N on the grid, LOW:HIGH with --sample "
                "(repeatable)",
                metavar="KEY=LOW:HIGH[:N]",
            ),
            arg("--sample", choices=["lhs", "sobol", "halton"], help="draw --n designs"),
            arg("--n", type=positive_int("--n", 1, 10_000_000), help="designs to draw"),
            seed("sample"),
            arg("--designs", help="a CSV file of designs: a header of keys, one row each"),
            arg(
                "--metrics",
                required=True,
                help="comma-separated summary.json paths, e.g. "
                "signals.omega_block.max,cycle.shaft_power",
            ),
            arg("--pareto", help="two of the metrics for the Pareto figure (-M: minimised)"),
            workers(help="processes for designs run one by one (default 1)"),
            arg(
                "--resume",
                action="store_true",
                help="continue an interrupted sweep into the same --out from its journal",
            ),
            arg(
                "--scheduler",
                "--dask",
                dest="scheduler",
                metavar="ADDRESS",
                help="run on Dask: 'local' (a LocalCluster of --workers processes) or "
                "tcp://HOST:PORT",
            ),
            PROGRESS,
            *STUDY,
        ),
        check=check_sweep,
        call=call_sweep,
        inputs=("config", "designs"),
        message=sweep_message,
        flags=("study", "speed", "scheduler"),
    ),
    Study(
        "sensitivity",
        help="Sobol' or Morris indices of one metric: sensitivity.csv, samples.csv, figures/",
        arguments=(
            *run_arguments(),
            vary("a range (repeatable)"),
            arg("--metric", required=True, help="a summary.json path, e.g. cycle.shaft_power"),
            arg("--method", choices=["sobol", "morris"], default="sobol"),
            arg(
                "--n",
                type=positive_int("--n", 2, 1_000_000),
                default=256,
                help="Sobol': base sample (a power of 2; N (K + 2) designs); Morris: "
                "trajectories",
            ),
            seed("sample"),
            workers(),
            PROGRESS,
            *STUDY,
        ),
        check=ranges("sensitivity"),
        call=call_sensitivity,
        message=written_to,
        flags=("n", "study", "speed"),
    ),
    Study(
        "optimize",
        help="the design that optimises a metric under constraints: best.toml, history.csv",
        arguments=(
            *run_arguments(),
            vary("a bound (repeatable)"),
            arg("--objective", required=True, help="max:METRIC or min:METRIC"),
            arg(
                "--constraint",
                action="append",
                default=[],
                metavar="METRIC>=X",
                help="METRIC>=X or METRIC<=X (repeatable)",
            ),
            arg("--popsize", type=positive_int("--popsize", 2, 1000), default=10),
            arg("--maxiter", type=positive_int("--maxiter", 1, 100_000), default=40),
            arg("--tol", type=bounded_float("--tol", 1e-15, 1.0), default=1e-6),
            seed("optimiser"),
            workers(),
            PROGRESS,
            *STUDY,
        ),
        check=ranges("optimize"),
        call=call_optimize,
        message=written_to,
        flags=("study", "speed"),
    ),
)
