"""``rotcyl animate``: the mechanism moving through a run (or the mode shapes) as a file."""

from __future__ import annotations

import argparse
import errno
from pathlib import Path
from typing import Any

from rotcyl.cli.arguments import PROGRESS, arg, bounded_float, positive_int, progress
from rotcyl.cli.command import Command, config_of
from rotcyl.cli.library import ConfigError, OutputError, animation_files, api, quote

#: Errors of writing the file (a full disk, a quota, a file-size limit, a read-only
#: mount, permissions): one line, exit code 2, as for the output folders.
WRITE_ERRORS = frozenset(
    {errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS, errno.EACCES, errno.EPERM, errno.EIO}
)


def animate(args: argparse.Namespace) -> int:
    animation_files.check_target(args.out, args.overwrite, option="--out", fps=args.fps)
    folder = Path(args.source)
    if folder.is_dir() and args.set:
        raise ConfigError("--set is invalid with a folder: allowed only with a CONFIG")
    if folder.is_dir() and args.modes:
        raise ConfigError("--modes is invalid with a folder: allowed only with a CONFIG")
    source: Any = args.source if folder.is_dir() else config_of(args.source, args.set)
    if args.modes:
        # the modes are at initial.omega_block; the Campbell speeds (two, the fewest) are unused
        source = api.modes(source, [0.0, max(source.initial.omega_block, 1.0)])
    movie = api.animate(
        source,
        speed=args.speed,
        fps=args.fps,
        start=args.start,
        end=args.end,
        max_frames=args.max_frames,
        frames_per_period=args.frames_per_period,
    )
    try:
        movie.save(args.out, overwrite=args.overwrite, dpi=args.dpi, progress=progress(args))
    except OSError as exc:
        if isinstance(exc, OutputError) or exc.errno not in WRITE_ERRORS:
            raise
        raise OutputError(
            f"--out {quote(args.out)} cannot be written: {exc.strerror or exc}"
        ) from None
    print(f"{movie.message}; written to {args.out}")
    return 0


COMMANDS = (
    Command(
        "animate",
        help="the mechanism moving through a run (or the mode shapes): GIF, MP4 or HTML",
        arguments=(
            arg(
                "source",
                metavar="RUN_DIR|CONFIG",
                help="a folder of 'rotcyl simulate' or 'rotcyl modes', or a TOML configuration "
                "file or preset name (simulated first)",
            ),
            arg(
                "--out",
                required=True,
                metavar="FILE",
                help="the animation: FILE.gif, FILE.mp4 or FILE.html",
            ),
            arg(
                "--overwrite",
                action="store_true",
                help="replace an earlier rotcyl animation in --out",
            ),
            arg(
                "--set",
                action="append",
                default=[],
                metavar="KEY=VALUE",
                help="override one config value of CONFIG (repeatable)",
            ),
            arg(
                "--modes",
                action="store_true",
                help="animate the mode shapes of CONFIG at initial.omega_block instead of a run",
            ),
            arg(
                "--speed",
                type=bounded_float("--speed", 1e-6, 1e6),
                default=1.0,
                help="real-time factor: simulated seconds per animation second (default 1, "
                "real time; 0.1 plays ten times slower)",
            ),
            arg(
                "--fps",
                type=positive_int("--fps", 1, 60),
                default=25,
                help="frames per second (default 25; a GIF needs 1, 2, 4, 5, 10, 20, 25 or 50)",
            ),
            arg("--from", dest="start", type=float, default=None, metavar="T",
                help="window start [s]"),
            arg("--to", dest="end", type=float, default=None, metavar="T", help="window end [s]"),
            arg(
                "--max-frames",
                type=positive_int("--max-frames", 1, 100000),
                default=1500,
                help="refuse an animation of more frames than this (default 1500)",
            ),
            arg(
                "--frames-per-period",
                type=positive_int("--frames-per-period", 4, 600),
                default=24,
                help="frames of the one period of each mode shape (default 24)",
            ),
            arg(
                "--dpi",
                type=positive_int("--dpi", 20, 300),
                default=80,
                help="pixels per inch of the frames (default 80: 960 x 496 for a run)",
            ),
            PROGRESS,
        ),
        action=animate,
        flags=("speed", "fps", "start", "end", "max_frames", "frames_per_period"),
    ),
)
