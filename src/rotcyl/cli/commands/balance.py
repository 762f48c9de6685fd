"""``rotcyl balance``: the crank counterweight against the shaking force."""

from __future__ import annotations

from rotcyl.cli.arguments import arg, bounded_float, run_arguments
from rotcyl.cli.command import Study, written_to
from rotcyl.cli.library import api

COMMANDS = (
    Study(
        "balance",
        help="crank counterweight against the shaking force, verified by a re-run: "
        "shaking_orders.csv, shaking.csv, summary.json, balanced.toml, figures/",
        arguments=(
            *run_arguments(),
            arg(
                "--crank-only",
                action="store_true",
                help="add the crank counterweight only (keep mass.block_unbalance as "
                "configured)",
            ),
            arg(
                "--counterweight-radius",
                type=bounded_float("--counterweight-radius", 1e-6, 100.0),
                default=None,
                metavar="R",
                help="radius of the counterweights about their axes [m] (default: the crank "
                "radius); each adds |U| R to its body's inertia in balanced.toml",
            ),
        ),
        call=lambda args, config: api.balance(
            config, crank_only=args.crank_only, counterweight_radius=args.counterweight_radius
        ),
        message=written_to,
        flags=("counterweight_radius",),
    ),
)
