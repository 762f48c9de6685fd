"""The ``rotcyl`` command line: ``main(argv) -> int``.

Exit codes: 0 success; 2 user error (bad config, argument or output folder), printed
as one line without traceback; 1 a failed computation (e.g. the solver), also one line;
128 + N when stopped by signal N (Ctrl-C, SIGTERM, SIGHUP), after every output under
construction is removed.

The parser is built from the table of commands (:mod:`rotcyl.cli.commands`); this module
holds what every command shares: the parser's one-line errors, ``--version``, the signal
policy and the mapping of errors to exit codes and messages in the words of the command
line (flags, not Python parameters).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import re
import signal
import sys
import threading
from collections.abc import Iterator, Sequence
from types import FrameType
from typing import Any, NoReturn

from rotcyl.cli import library as lib
from rotcyl.cli.command import Command
from rotcyl.cli.commands import commands
from rotcyl.config.text import quote


class Interrupted(KeyboardInterrupt):
    """A termination signal (Ctrl-C's SIGINT, SIGTERM, SIGHUP) turned into an exception.

    Raised in the main thread by the handlers :func:`main` installs, so every output
    folder under construction is removed on the way out.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


#: Signals that :func:`main` turns into :class:`Interrupted`.
_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)

#: Seconds after which a signal that arrived inside a compiler callback is sent again.
_RETRY_S = 0.05


def _in_compiler_callback(frame: FrameType | None) -> bool:
    """Whether the stack holds a frame of llvmlite, i.e. a ctypes callback of LLVM.

    Python ignores (prints and drops) an exception raised in a ctypes callback, so a
    signal raised there while numba compiles a kernel would be lost: the run went on, or
    numba failed later with "no compiled object yet".
    """
    while frame is not None:
        if str(frame.f_globals.get("__name__", "")).startswith("llvmlite."):
            return True
        frame = frame.f_back
    return False


def _raise_interrupted(signum: int, frame: FrameType | None) -> None:
    if _in_compiler_callback(frame):
        # not here: the same signal again once LLVM's callback has returned
        timer = threading.Timer(_RETRY_S, os.kill, (os.getpid(), signum))
        timer.daemon = True
        timer.start()
        return
    raise Interrupted(signum)


@contextlib.contextmanager
def _signals_raise() -> Iterator[None]:
    """SIGINT, SIGTERM and SIGHUP raise :class:`Interrupted` while the block runs.

    In the main thread only (where Python runs signal handlers). A signal that arrives
    while LLVM calls back into Python (numba compiling a kernel) is acted on within
    :data:`_RETRY_S` of the callback's return instead of being lost in it.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {sig: signal.signal(sig, _raise_interrupted) for sig in _SIGNALS}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit code 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")

    def _check_value(self, action: argparse.Action, value: Any) -> None:
        # argparse's own message repeats the whole value; a user value is cut at 60 characters
        if action.choices is not None and value not in action.choices:
            choices = ", ".join(map(repr, action.choices))
            raise argparse.ArgumentError(
                action, f"invalid choice: {quote(value)} (choose from {choices})"
            )


class _VersionAction(argparse.Action):
    """``--version``: the installed version, looked up only when asked for."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: Any) -> None:
        kwargs.setdefault("help", "show program's version number and exit")
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, *_args: Any, **_kwargs: Any) -> None:
        sys.stdout.write(f"rotcyl {lib.writers.version()}\n")  # on stdout, as argparse's own
        parser.exit()


def build_parser(table: Sequence[Command] | None = None) -> argparse.ArgumentParser:
    """The argument parser of ``rotcyl``: one sub-parser per command of ``table``.

    Each sub-parser stores its :class:`~rotcyl.cli.command.Command` as ``args.command_``
    (and its name as ``args.command``).
    """
    parser = _Parser(
        prog="rotcyl", description="The engine with rotating cylinders: models and the paper case."
    )
    parser.add_argument("--version", action=_VersionAction)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for command in commands() if table is None else table:
        p = sub.add_parser(command.name, help=command.help)
        for argument in command.arguments:
            argument.add_to(p)
        p.set_defaults(command_=command)
    return parser


#: The command of each function of the API that a library message may name.
API_COMMANDS = {
    "simulate": "simulate",
    "compare": "compare",
    "modes": "modes",
    "operating_map": "map",
    "flywheel": "flywheel",
    "tank_run": "tank",
    "starting_torque": "starting-torque",
    "paper": "paper",
    "sweep": "sweep",
    "sensitivity": "sensitivity",
    "optimize": "optimize",
    "slider_crank": "slider-crank",
    "balance": "balance",
    "losses": "losses",
    "pv_compare": "pv-compare",
    "animate": "animate",
    "app_page": "app",
}

#: Keyword arguments the library's messages suggest, in the words of the command line.
KEYWORDS = (
    (re.compile(r"study='steady-cycle', speed=W"), "--study steady-cycle --speed W"),
    (re.compile(r"study='([\w-]+)'"), r"--study \1"),
    (re.compile(r"\boverwrite=True"), "--overwrite"),
    (re.compile(r"\bfigures=False"), "--no-figures"),
    (re.compile(r"\bmethod='full'"), "--method full"),
)


def keywords_as_flags(message: str) -> str:
    """The keyword arguments a library message suggests (``study='steady-cycle',
    speed=W``, ``overwrite=True``) as the command line's flags."""
    for pattern, flag in KEYWORDS:
        message = pattern.sub(flag, message)
    return message


#: The Python parameters of each command's options, as the library's messages name them.
FLAGS: dict[str, tuple[str, ...]] = {c.name: c.flags for c in commands() if c.flags}


def as_flags(message: str, command: str | Command | None) -> str:
    """A library message in the command line's words: ``tol = 0.0 ...`` -> ``--tol 0.0 ...``.

    A function that needs a section (``operating_map() needs``) is the command
    (``rotcyl map needs``), a preset ``rotcyl.preset('shop-air')`` is ``the preset
    shop-air``. Only a message that starts with one of the command's parameters has its
    parameters changed (an element index such as ``speeds[1]`` is kept): each ``NAME = ``
    that starts a clause, a parameter between two comparisons (``0 <= start <= end``) and
    a parameter with an underscore (``max_frames``) become the flag (``--from``,
    ``--max-frames``); so does a parameter that starts the message with the file it names
    (``profile 'speed.csv' is not a file``).
    """
    if message.startswith("override "):  # a config override is a --set item here
        return "--set " + message[len("override ") :].replace(
            "one override per value", "one --set per value"
        )
    if command is not None and not isinstance(command, Command):
        command = next((c for c in commands() if c.name == command), None)
    if command is None:
        return message
    # "operating_map() needs a [pneumatics] section ... (e.g. rotcyl.preset('shop-air'))"
    message = re.sub(r"^[A-Za-z_]\w*\(\) needs ", f"rotcyl {command.name} needs ", message)
    message = re.sub(r"\brotcyl\.preset\('([\w.-]+)'\)", r"the preset \1", message)
    # "not supported by modes(): ... (simulate() runs the drive)": each function is the
    # command that runs it; a function inside the library is the command that ran
    message = re.sub(
        r"(?<![\w.])([A-Za-z_]\w*)\(\)",
        lambda m: f"rotcyl {API_COMMANDS.get(m[1], command.name)}",
        message,
    )
    flags = command.flag_names()
    if not flags:
        return message
    names = "|".join(sorted(map(re.escape, flags), key=len, reverse=True))
    # "profile '/x/speed.csv' is not a file": a parameter that names a file
    message = re.sub(rf"^({names}) (?=')", lambda m: f"{flags[m[1]]} ", message)
    if not re.match(rf"({names})(\[\d+\])? = ", message):
        return message
    message = re.sub(
        rf"(^|, |at most )({names})(\[\d+\])? = ",
        lambda m: f"{m[1]}{flags[m[2]]}{m[3] or ''} ",
        message,
    )
    between = "(?:(?<=<= )|(?<=>= )|(?<=< )|(?<=> ))"  # 0 <= start <= end
    message = re.sub(rf"{between}({names})(?= [<>])", lambda m: flags[m[1]], message)
    underscored = [re.escape(n) for n in flags if "_" in n]
    if underscored:
        message = re.sub(
            rf"(?<![\w-])({'|'.join(underscored)})\b", lambda m: flags[m[1]], message
        )
    return message


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    lib.mplconfig.matplotlib_config_dir()  # before any command's figures import Matplotlib
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    command = None
    try:
        with _signals_raise():
            args = parser.parse_args(argv)
            args.argv = argv
            command = args.command_
            return command.run(args)
    except KeyboardInterrupt as exc:
        signum = getattr(exc, "signum", signal.SIGINT)
        print(f"rotcyl: interrupted by {signal.Signals(signum).name}", file=sys.stderr)
        return 128 + int(signum)
    except lib.ConfigError as exc:
        print(f"rotcyl: error: {keywords_as_flags(as_flags(str(exc), command))}", file=sys.stderr)
        return 2
    except OSError as exc:
        if lib.is_output_error(exc):
            print(f"rotcyl: error: {keywords_as_flags(as_flags(str(exc), command))}", file=sys.stderr)
            return 2
        if not isinstance(exc, BrokenPipeError):
            raise
        # output piped into e.g. `head`, which stopped reading
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except RuntimeError as exc:
        print(f"rotcyl: failed: {keywords_as_flags(as_flags(str(exc), command))}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
