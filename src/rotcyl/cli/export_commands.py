"""The export commands of ``rotcyl``: ``fmu``, ``linearise`` and ``simulate --format``.

Each command is a pair ``add_*_arguments(parser)`` / ``run_*(args) -> int`` that parses,
calls the API, writes and prints one line; :data:`COMMANDS` lists them for the command
table (:func:`add_subcommands` adds them to a sub-parser set). Errors are raised as the
other commands raise them (``ConfigError``, ``OutputError``: exit code 2 in ``main``)::

    rotcyl fmu shop-air --out engine.fmu
    rotcyl linearise steel --speed 50 --out results/ss50
    rotcyl simulate paper --out results/run --format netcdf
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rotcyl.config_text import preset_names

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.parameters import EngineConfig
    from rotcyl.results import Run

#: Time-series formats of ``--format`` (:mod:`rotcyl.export.formats`), csv the default.
FORMATS = ("csv", "parquet", "netcdf", "mat")


def _load(args: argparse.Namespace) -> EngineConfig:
    """CONFIG as a TOML file, or a shipped preset's name, with ``--set``."""
    from rotcyl.parameters import load_config, preset_config

    path = Path(args.config)
    if not path.exists() and args.config in preset_names():
        return preset_config(args.config, args.set)
    return load_config(path, args.set)


def _config_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "config", help="TOML configuration file, or a preset name (see 'rotcyl presets')"
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one config value, e.g. initial.omega_block=30 (repeatable)",
    )


# --------------------------------------------------------------------------- rotcyl fmu


def add_fmu_arguments(p: argparse.ArgumentParser) -> None:
    """CONFIG, --out FILE.fmu, --overwrite, --output COLUMN (repeatable), --set."""
    _config_arguments(p)
    p.add_argument("--out", required=True, help="the FMU file to write (ending in .fmu)")
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace an earlier FMU rotcyl wrote at --out (never another file)",
    )
    p.add_argument(
        "--output",
        action="append",
        default=None,
        metavar="COLUMN",
        help="a column of the run to expose as an FMU output (repeatable; default the "
        "speeds, shaft torques and, with air, the air flow and pressures)",
    )


def run_fmu(args: argparse.Namespace) -> int:
    """``rotcyl fmu``: write the FMU, print one line."""
    from rotcyl import api

    config = _load(args)
    fmu = api.export_fmu(config, args.out, outputs=args.output, overwrite=args.overwrite)
    print(fmu.message)
    return 0


# --------------------------------------------------------------------------- rotcyl linearise


def add_linearise_arguments(p: argparse.ArgumentParser) -> None:
    """CONFIG, --speed W, --out DIR, --overwrite, --no-figures, --set."""
    _config_arguments(p)
    p.add_argument(
        "--speed",
        type=float,
        default=None,
        metavar="W",
        help="block speed of the steady rotation [rad/s] (default initial.omega_block)",
    )
    p.add_argument(
        "--out",
        required=True,
        help="output folder: new, empty, or (with --overwrite) an earlier rotcyl output",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace an earlier rotcyl output in --out (never a folder with other files)",
    )
    p.add_argument(
        "--no-figures",
        action="store_true",
        help="draw no figures: no .png written, every CSV/JSON file the same",
    )


def run_linearise(args: argparse.Namespace) -> int:
    """``rotcyl linearise``: state_space.json/.csv, eigenvalues.csv, figures/; one line."""
    from rotcyl import api
    from rotcyl.output.folder import output_folder, plan_output, write_config_toml

    figures = not args.no_figures
    plan = plan_output(
        args.out,
        option="--out",
        overwrite=args.overwrite,
        inputs=[args.config],
        argv=["rotcyl", *getattr(args, "argv", ["linearise"])],
        config_source=args.config,
        figures=figures,
    )
    config = _load(args)
    with output_folder(plan) as tmp:
        lin = api.linearise(config, args.speed)
        lin.write_into(tmp, figures=figures)
        write_config_toml(tmp, config)
    print(f"{lin.message}; written to {args.out}")
    return 0


# --------------------------------------------------------------------------- simulate --format


def add_format_argument(p: argparse.ArgumentParser) -> None:
    """``--format csv|parquet|netcdf|mat`` of the time series (``rotcyl simulate``)."""
    p.add_argument(
        "--format",
        choices=FORMATS,
        default="csv",
        help="time-series file: timeseries.csv (default), .parquet, .nc (netCDF, units and "
        "config as attributes) or .mat (MATLAB)",
    )


def write_run(run: Run, folder: Path, args: argparse.Namespace) -> None:
    """A run's files in ``folder`` with the time series in ``args.format``.

    For ``_cmd_simulate``: ``write_run(run, tmp, args)`` in place of
    ``run.write_into(tmp, figures=...)``; csv writes the same bytes as before.
    """
    run.write_into(
        folder,
        figures=not getattr(args, "no_figures", False),
        format=getattr(args, "format", "csv"),
    )


#: name -> (help, add_arguments, run) of the commands here.
COMMANDS: dict[str, tuple[str, Callable[[argparse.ArgumentParser], None], Callable[..., int]]] = {
    "fmu": (
        "the engine as an FMI 2.0 co-simulation FMU (inputs load torque, supply pressure)",
        add_fmu_arguments,
        run_fmu,
    ),
    "linearise": (
        "state-space model A, B, C, D about steady rotation: state_space.json/.csv, figure",
        add_linearise_arguments,
        run_linearise,
    ),
}


def add_subcommands(sub: Any) -> None:
    """Add ``fmu`` and ``linearise`` to an ``add_subparsers()`` object (``func`` set)."""
    for name, (text, add, run) in COMMANDS.items():
        p = sub.add_parser(name, help=text)
        add(p)
        p.set_defaults(func=run)
