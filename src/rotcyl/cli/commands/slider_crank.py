"""``rotcyl slider-crank``: the engine beside a slider-crank of the same stroke and masses."""

from __future__ import annotations

import argparse
from typing import Any

from rotcyl.cli.arguments import arg, bounded_float, positive_int, run_arguments
from rotcyl.cli.command import Study, Values
from rotcyl.cli.library import api


def prepare(args: argparse.Namespace, config: Any) -> Values:
    """``--gas-force FILE`` as a profile F(phi), with the config's bore for pressures."""
    from rotcyl.cli.gas_profile import read_gas_profile

    if args.gas_force is None:
        return {"gas_profile": None}
    return {"gas_profile": read_gas_profile(args.gas_force, config.geometry.bore)}


def call(args: argparse.Namespace, config: Any) -> Any:
    return api.slider_crank(
        config,
        args.rod_ratio,
        speed=args.speed,
        gas_force=args.gas_profile,
        split=args.split,
        rod_mass=args.rod_mass,
        rod_inertia=args.rod_inertia,
        points=args.points,
    )


COMMANDS = (
    Study(
        "slider-crank",
        help="the engine beside a slider-crank of the same stroke, bore, masses and friction: "
        "CSV, summary.json, figures/",
        arguments=(
            *run_arguments("TOML configuration file ([pneumatics] gives the gas force)"),
            arg(
                "--rod-ratio",
                type=bounded_float("--rod-ratio", 0.01, 0.95),
                default=0.25,
                help="crank radius / rod length lambda of the slider-crank (default 0.25)",
            ),
            arg(
                "--speed",
                type=bounded_float("--speed", 1e-3, 1e4),
                default=None,
                help="output speed [rad/s] (default initial.omega_block, or the running speed "
                "under the load when that is 0)",
            ),
            arg(
                "--gas-force",
                metavar="FILE",
                default=None,
                help="gas force over a revolution from a CSV file: phi,force [rad, N] on the "
                "piston unit along +u, or phi,p1,p2 [rad, Pa] (default: the [pneumatics] "
                "drive's cyclic steady state; none without [pneumatics])",
            ),
            arg(
                "--split",
                choices=("mbs", "axial"),
                default="mbs",
                help="the engine's indeterminate radial load: as the multibody model (bearing "
                "E carries no x-load, default) or pin A passing the gas force along the "
                "cylinder axis",
            ),
            arg(
                "--rod-mass",
                type=bounded_float("--rod-mass", 0.0, 1e4),
                default=None,
                help="slider-crank rod mass [kg] (default mass.aux_stone_mass)",
            ),
            arg(
                "--rod-inertia",
                type=bounded_float("--rod-inertia", 0.0, 1e4),
                default=None,
                help="slider-crank rod inertia about its centre [kg m^2] (default a uniform "
                "rod)",
            ),
            arg(
                "--points",
                type=positive_int("--points", 36, 100000),
                default=720,
                help="angles over the revolution (default 720)",
            ),
        ),
        prepare=prepare,
        inputs=("config", "gas_force"),
        call=call,
        flags=("rod_ratio", "speed", "split", "rod_mass", "rod_inertia", "points"),
    ),
)
