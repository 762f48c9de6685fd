"""``rotcyl app``: the interactive page in a browser (serves until Ctrl-C)."""

from __future__ import annotations

import argparse
from pathlib import Path

from rotcyl.cli.arguments import arg, positive_int
from rotcyl.cli.command import Command, load_config
from rotcyl.cli.library import ConfigError, app_page_module, preset_names
from rotcyl.config.text import quote


def serve(args: argparse.Namespace) -> int:
    config = load_config(args)  # checked before the server starts
    named = not Path(args.config).exists() and args.config in preset_names() and not args.set
    page = app_page_module.app_page(args.config if named else config)

    def ready(url: str) -> None:
        print(f"rotcyl app: serving {url} (Ctrl-C stops it)", flush=True)

    try:
        page.serve(host=args.host, port=args.port, ready=ready)
    except UnicodeError:  # a name the resolver cannot encode (a label over 63 characters)
        raise ConfigError(
            f"--host {quote(args.host)} is invalid: allowed is a host name or address of this "
            "machine, e.g. 127.0.0.1"
        ) from None
    except OSError as exc:
        raise ConfigError(
            f"--port {args.port} on --host {quote(args.host)} cannot be served "
            f"({exc.strerror or exc}): allowed is a free port, or 0 for any free one"
        ) from None
    return 0


COMMANDS = (
    Command(
        "app",
        help="the interactive page in a browser: sliders, the moving mechanism, live plots",
        arguments=(
            arg(
                "config",
                nargs="?",
                default="paper",
                help="TOML configuration file or shipped preset shown first (default: paper)",
            ),
            arg(
                "--set",
                action="append",
                default=[],
                metavar="KEY=VALUE",
                help="override one config value, e.g. --set initial.omega_block=30 (repeatable)",
            ),
            arg(
                "--port",
                type=positive_int("--port", 0, 65535),
                default=8050,
                help="TCP port (default 8050; 0 takes a free one)",
            ),
            arg(
                "--host",
                default="127.0.0.1",
                help="address to bind (default 127.0.0.1: this machine only)",
            ),
        ),
        action=serve,
    ),
)
