"""``rotcyl fmu`` and ``rotcyl linearise``: the engine for other tools.

``fmu`` writes one file (an FMI 2.0 co-simulation FMU), ``linearise`` an output folder
(``state_space.json``/``.csv``, ``eigenvalues.csv``, figures); ``simulate --format`` is
declared with ``simulate`` (:data:`FORMAT`)::

    rotcyl fmu shop-air --out engine.fmu
    rotcyl linearise steel --speed 50 --out results/ss50
    rotcyl simulate paper --out results/run --format netcdf
"""

from __future__ import annotations

import argparse

from rotcyl.cli.arguments import arg, bounded_float, run_arguments
from rotcyl.cli.command import Command, Study, load_config, written_to
from rotcyl.cli.library import api

#: Time-series formats of ``rotcyl simulate --format`` (:mod:`rotcyl.output.formats`).
FORMATS = ("csv", "parquet", "netcdf", "mat")

#: ``--format`` of ``rotcyl simulate``: csv (the default, the same bytes as ever) or another.
FORMAT = arg(
    "--format",
    choices=FORMATS,
    default="csv",
    help="time-series file: timeseries.csv (default), .parquet, .nc (netCDF, units and "
    "config as attributes) or .mat (MATLAB)",
)


def fmu(args: argparse.Namespace) -> int:
    """``rotcyl fmu``: write the FMU at ``--out``, print one line."""
    config = load_config(args)
    result = api.export_fmu(config, args.out, outputs=args.output, overwrite=args.overwrite)
    print(result.message)
    return 0


_CONFIG, _OUT, _OVERWRITE, _NO_FIGURES, *_FIGURE_OPTIONS, _SET = run_arguments()

COMMANDS = (
    Command(
        "fmu",
        help="the engine as an FMI 2.0 co-simulation FMU (inputs load torque, supply pressure)",
        arguments=(
            _CONFIG,
            arg("--out", required=True, help="the FMU file to write (ending in .fmu)"),
            arg(
                "--overwrite",
                action="store_true",
                help="replace an earlier FMU rotcyl wrote at --out (never another file)",
            ),
            arg(
                "--output",
                action="append",
                default=None,
                metavar="COLUMN",
                help="a column of the run to expose as an FMU output (repeatable; default the "
                "speeds, shaft torques and, with air, the air flow and pressures)",
            ),
            _SET,
        ),
        action=fmu,
    ),
    Study(
        "linearise",
        help="state-space model A, B, C, D about steady rotation: state_space.json/.csv, figure",
        arguments=(
            *run_arguments(),
            arg(
                "--speed",
                type=bounded_float("--speed", 1e-6, 1e5),
                default=None,
                metavar="W",
                help="block speed of the steady rotation [rad/s] (default initial.omega_block)",
            ),
        ),
        call=lambda args, config: api.linearise(config, args.speed),
        message=written_to,
        flags=("speed",),
    ),
)
