"""The arguments of the commands: one ``add_argument`` call as data, checked types, and
the groups many commands share (CONFIG with --out and --set, --no-progress, --study).

A refused value is one line naming the flag and what is allowed (argparse prints it with
the command's name, exit code 2).
"""

from __future__ import annotations

import argparse
import contextlib
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

#: The largest seed of the samplers and the optimiser (numpy's seeds are 32-bit).
MAX_SEED = 2**32 - 1


@dataclass(frozen=True)
class Arg:
    """One argument of a command: the ``add_argument`` call, as data.

    Attributes
    ----------
    flags : tuple of str
        ``("--out",)``, ``("--scheduler", "--dask")`` or a positional name ``("config",)``.
    options : mapping
        The keywords of :meth:`argparse.ArgumentParser.add_argument` (``type``,
        ``default``, ``help``, ...).
    """

    flags: tuple[str, ...]
    options: Mapping[str, Any] = field(default_factory=dict)

    @property
    def dest(self) -> str:
        """The attribute the value is stored under (argparse's rule)."""
        if "dest" in self.options:
            return str(self.options["dest"])
        longs = [f for f in self.flags if f.startswith("--")]
        return (longs or list(self.flags))[0].lstrip("-").replace("-", "_")

    def add_to(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument(*self.flags, **self.options)


def arg(*flags: str, **options: Any) -> Arg:
    """An :class:`Arg`, written as the ``add_argument`` call it stands for."""
    return Arg(flags, options)


def positive_int(option: str, low: int = 1, high: int = 4096) -> Callable[[str], int]:
    """The type of an integer flag with ``low <= n <= high``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = low - 1
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(
                f"{option} {text!r} is invalid: allowed is an integer {low} <= n <= {high}"
            )
        return value

    return parse


def bounded_float(option: str, low: float, high: float) -> Callable[[str], float]:
    """The type of a number flag with ``low <= x <= high`` (NaN refused)."""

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


def cpu_count() -> int:
    """CPU cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return os.cpu_count() or 1


# --------------------------------------------------------------------------- shared groups

#: --out, --overwrite and --no-figures (see the README's rules for output folders).
OUT = (
    arg(
        "--out",
        required=True,
        help="output folder: new, empty, or (with --overwrite) an earlier rotcyl output",
    ),
    arg(
        "--overwrite",
        action="store_true",
        help="replace an earlier rotcyl output in --out (never a folder with other files)",
    ),
    arg(
        "--no-figures",
        action="store_true",
        help="draw no figures: no .png written, every CSV/JSON file the same; faster, less memory",
    ),
    arg(
        "--figure-format",
        choices=["png", "svg", "pdf"],
        default="png",
        help="file format of the figures (default png)",
    ),
    arg(
        "--dpi",
        type=positive_int("--dpi", 30, 1200),
        default=None,
        help="resolution of the figures [dots per inch], 30 to 1200 (default 120)",
    ),
    arg(
        "--style",
        default=None,
        metavar="STYLE",
        help="Matplotlib style of the figures: a name (e.g. ggplot, seaborn-v0_8-paper) or "
        "a .mplstyle file",
    ),
)


def run_arguments(config_help: str = "TOML configuration file") -> tuple[Arg, ...]:
    """CONFIG, --out (with --overwrite, --no-figures) and the repeatable --set."""
    return (
        arg("config", help=f"{config_help}, or a preset name (see 'rotcyl presets')"),
        *OUT,
        arg(
            "--set",
            action="append",
            default=[],
            metavar="KEY=VALUE",
            help="override one config value, e.g. initial.omega_block=30 (repeatable)",
        ),
    )


#: --no-progress of the long commands (the bar is drawn only when stderr is a terminal).
PROGRESS = arg(
    "--no-progress",
    action="store_true",
    help="no progress bar on stderr (it is drawn only when stderr is a terminal)",
)

#: --study and --speed of the design studies (sweep, sensitivity, optimize).
STUDY = (
    arg(
        "--study",
        choices=["simulate", "steady-cycle"],
        default="simulate",
        help="each design: a simulate run, or the steady cycle at --speed (air, rigid model)",
    ),
    arg("--speed", type=float, help="block speed of the steady-cycle study [rad/s]"),
)


def seed(of: str) -> Arg:
    """--seed of a sampler or optimiser: an integer 0 to 2^32 - 1 (numpy's range)."""
    return arg(
        "--seed",
        type=positive_int("--seed", 0, MAX_SEED),
        default=0,
        help=f"seed of the {of} (default 0)",
    )


def workers(high: int = 512, help: str | None = None, default: int | None = 1) -> Arg:
    """--workers: parallel processes, 1 to ``high``."""
    options: dict[str, Any] = {"type": positive_int("--workers", 1, high), "default": default}
    if help is not None:
        options["help"] = help
    return Arg(("--workers",), options)


def progress(args: argparse.Namespace) -> bool:
    """Whether the study draws its progress bar (not ``--no-progress``)."""
    return not args.no_progress


def figures(args: argparse.Namespace) -> bool:
    """Whether the command draws its figures (not ``--no-figures``)."""
    return not getattr(args, "no_figures", False)


def figure_style(args: argparse.Namespace) -> contextlib.AbstractContextManager[None]:
    """The context the command's figures are saved in: ``--figure-format``, ``--dpi`` and
    ``--style`` (nothing to do without figures or with the defaults).

    Raises
    ------
    ConfigError
        A style Matplotlib does not have, named as ``--style``; call it before any work.
    """
    fmt = getattr(args, "figure_format", "png")
    dpi = getattr(args, "dpi", None)
    style = getattr(args, "style", None)
    if not figures(args) or (fmt == "png" and dpi is None and style is None):
        return contextlib.nullcontext()
    from rotcyl.errors import ConfigError
    from rotcyl.output.figure_options import check_figure_options, figure_options

    try:
        check_figure_options(fmt, dpi, style)
    except ConfigError as exc:
        raise ConfigError("--" + str(exc).replace(" = ", " ", 1)) from None
    return figure_options(fmt, dpi, style)
