"""``rotcyl balance``: the crank counterweight against the shaking force."""

from __future__ import annotations

from rotcyl.cli.arguments import arg, run_arguments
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
        ),
        call=lambda args, config: api.balance(config, crank_only=args.crank_only),
        message=written_to,
    ),
)
