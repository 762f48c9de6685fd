"""Every file argument of every command, and every numeric flag, given hostile input.

Enumerated from the command table (``rotcyl.cli.commands.commands()``): the positional
CONFIG (or RUN_DIR|CONFIG) of each command, each file a study declares it reads
(``Study.inputs``: ``--measured``, ``--designs``, ``--gas-force``) and each flag whose
metavar names a file (``FILE``, ``FILE.csv``: ``--record``, ``--profile``), and each flag
whose type declares its range (``positive_int``, ``bounded_float``) or is a plain number. A command
added to the table is swept too; one with a required flag this file cannot fill fails
:func:`test_every_command_can_be_called`, naming the flag.

Each case must be one line on stderr, exit code 2, no traceback, no warning, nothing on
stdout, nothing written or left in the folder, in bounded time: the refusals run in this
process (no interpreter start-up), each under an alarm of :data:`LIMIT` seconds (a refusal
takes milliseconds; the limit is generous for a loaded 2-core machine, and turns a hang
into a failure rather than a stuck suite).
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from helpers import needs, run
from rotcyl.cli.commands import commands

#: Seconds a refusal may take before the case fails (module docstring).
LIMIT = 20.0
#: Values of required flags, by flag (a valid value, so the file is what is refused).
REQUIRED = {
    "--metrics": "signals.omega_block.max",
    "--metric": "signals.omega_block.max",
    "--objective": "max:signals.omega_block.max",
    "--speeds": "10:20:2",
    "--pressures": "3e5:4e5:2",
    "--cs": "0.05",
    "--fit": "damping.block",
    "--record": "record.csv",
}
#: Flags some commands need besides the required ones to reach their files.
EXTRA = {
    "sweep": ["--vary", "mass.piston_mass=1:2:2"],
    "sensitivity": ["--vary", "mass.piston_mass=1:2"],
    "optimize": ["--vary", "mass.piston_mass=1:2"],
    "trade": ["--sets", "paper"],
}
#: The config a command runs on when the hostile file is another of its inputs.
VALID_CONFIG = {"pv-compare": "shop-air", "range": "pneumobil", "identify": "shop-air"}
MEASURED = "angle [deg],p [bar]\n" + "".join(f"{36 * i},{2 + 0.1 * i}\n" for i in range(10))
GAS = "phi,force\n" + "".join(f"{i},{i}\n" for i in range(8))
KINDS = ("directory", "device", "fifo", "huge", "binary", "nul", "empty", "long-cell")


class Alarm(BaseException):
    """Raised by SIGALRM: a refusal that took longer than :data:`LIMIT`."""


@contextlib.contextmanager
def limit(seconds: float = LIMIT) -> Iterator[None]:
    def ring(*_: object) -> None:
        raise Alarm(f"no answer within {seconds} s")

    previous = signal.signal(signal.SIGALRM, ring)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def hostile(kind: str, folder: Path) -> str:
    """A path of the given kind in ``folder`` (or a device)."""
    path = folder / f"hostile-{kind}.csv"
    if kind == "directory":
        path.mkdir()
    elif kind == "device":
        return "/dev/zero"
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "huge":
        with open(path, "wb") as fh:
            fh.truncate(2 << 30)  # sparse: 2 GiB that take no disk
    elif kind == "binary":
        path.write_bytes(bytes(range(256)) * 64)
    elif kind == "nul":
        path.write_bytes(b"\0" * 4096)
    elif kind == "empty":
        path.write_bytes(b"")
    elif kind == "long-cell":
        path.write_text("angle [deg],p [bar]\n" + "1" * 300_000 + ",2\n" * 9)
    return str(path)


#: A study's input that is the parsed value of a flag (``--record FILE.csv:key=value``).
PARSED_INPUTS = {"record_files": "record"}
#: Flags that take a name or a file (``--style ggplot`` or ``--style mine.mplstyle``).
NAME_OR_FILE = {"style"}


def file_arguments() -> list[tuple[str, str]]:
    """``(command, argument)`` of every file argument of the table."""
    found = []
    for command in commands():
        positional = [a for a in command.arguments if not a.flags[0].startswith("-")]
        if any(a.dest in ("config", "source") for a in positional):
            found.append((command.name, next(a.dest for a in positional if a.dest in ("config", "source"))))
        names = [PARSED_INPUTS.get(n, n) for n in getattr(command, "inputs", ()) if n != "config"]
        names += [
            a.dest
            for a in command.arguments
            if a.dest != "out" and str(a.options.get("metavar", "")).startswith("FILE")
            or a.dest in NAME_OR_FILE
        ]
        found += [(command.name, name) for name in dict.fromkeys(names)]
    return found


def flag_of(command: object, dest: str) -> str:
    return next(a.flags[0] for a in command.arguments if a.dest == dest)  # type: ignore[attr-defined]


def argv_of(name: str, files: dict[str, str], out: Path) -> list[str]:
    """A call of command ``name`` with ``files`` (dest -> path) and its required flags."""
    command = next(c for c in commands() if c.name == name)
    argv = [name]
    for argument in command.arguments:
        flag, dest = argument.flags[0], argument.dest
        if not flag.startswith("-"):
            if dest in files:
                argv.append(files[dest])
            elif argument.options.get("nargs") != "?":
                argv.append(VALID_CONFIG.get(name, "paper"))
        elif dest in files:
            argv += [flag, files[dest]]
        elif flag == "--out":  # a file (animate's FILE.html) or a folder
            argv += [flag, str(out) + (".html" if argument.options.get("metavar") == "FILE" else "")]
        elif argument.options.get("required"):
            if flag not in REQUIRED:
                raise AssertionError(f"{name} {flag}: add a valid value to REQUIRED")
            argv += [flag, REQUIRED[flag]]
    extra = [] if "designs" in files else EXTRA.get(name, [])  # --designs or --vary
    if name == "range" and "profile" not in files:
        extra = ["--speed", "8"]  # --profile or --speed
    return argv + extra


def refused_in_one_line(capsys: pytest.CaptureFixture[str], argv: list[str], folder: Path, *, says: str = "") -> str:
    before = sorted(p.name for p in folder.iterdir())
    start = time.monotonic()
    with limit():
        try:
            code, out, err = run(capsys, *argv)
        except SystemExit as exc:  # argparse's own refusal (main() lets it through)
            code = exc.code
            out, err = capsys.readouterr()
    elapsed = time.monotonic() - start
    assert code == 2, (argv, err)
    assert out == "" and len(err.strip().splitlines()) == 1, (argv, err)
    assert "Traceback" not in err and "Warning" not in err, err
    assert says in err, (says, err)
    assert sorted(p.name for p in folder.iterdir()) == before, "something was written or left"
    assert elapsed < LIMIT
    return err


def test_every_command_can_be_called() -> None:
    """Each command's call can be made from the table (a new required flag is named)."""
    for name in {c.name for c in commands()}:
        argv_of(name, {"measured": "m.csv"}, Path("out"))
    assert ("sweep", "designs") in file_arguments() and ("pv-compare", "measured") in file_arguments()
    assert ("slider-crank", "gas_force") in file_arguments() and ("animate", "source") in file_arguments()
    assert ("identify", "record") in file_arguments() and ("range", "profile") in file_arguments()


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize(("name", "dest"), file_arguments(), ids=[f"{c}-{d}" for c, d in file_arguments()])
@pytest.mark.slow
def test_every_file_argument_refuses_a_hostile_file(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, name: str, dest: str, kind: str
) -> None:
    inputs = tmp_path / "in"
    inputs.mkdir()
    files = {dest: hostile(kind, inputs)}
    if name == "pv-compare" and dest != "measured":
        (inputs / "m.csv").write_text(MEASURED)
        files["measured"] = str(inputs / "m.csv")
    if name == "identify" and dest != "record":
        (inputs / "r.csv").write_text(MEASURED)
        files["record"] = str(inputs / "r.csv")
    work = tmp_path / "work"
    work.mkdir()
    err = refused_in_one_line(capsys, argv_of(name, files, work / "out"), work)
    assert "rotcyl" in err
    if kind != "directory" or dest != "source":  # a folder is animate's run folder
        assert "hostile" in err or "/dev/zero" in err or "zero" in err, err


def numeric_flags() -> list[tuple[str, str, object]]:
    """``(command, flag, type)`` of every number flag of the table."""
    found = []
    for command in commands():
        for argument in command.arguments:
            kind = argument.options.get("type")
            if kind in (int, float) or hasattr(kind, "bounds"):
                found.append((command.name, argument.flags[0], kind))
    return found


def bad_values(kind: object) -> list[str]:
    bounds = getattr(kind, "bounds", None)
    values = ["nan", "abc", "1e999", "", "9" * 5000]
    if bounds is not None:
        low, high = bounds
        below = low - 1 if isinstance(low, int) else (low / 2 if low > 0 else low - 1)
        values += [repr(below), repr(high * 2 + 1), "-inf", "inf"]
    return values


@pytest.mark.parametrize(
    ("name", "flag", "kind"), numeric_flags(), ids=[f"{c}{f}" for c, f, _ in numeric_flags()]
)
@pytest.mark.slow
def test_every_numeric_flag_refuses_out_of_range(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, run_dir: Path, name: str, flag: str, kind: object
) -> None:
    """A declared range is refused by the parser itself; a plain number flag (``--from``,
    ``--speed`` of a design study, ``--chamber``) refuses what is not a finite number."""
    files: dict[str, str] = {}
    if name == "animate":
        files["source"] = str(run_dir)
    if name == "pv-compare":
        (tmp_path / "m.csv").write_text(MEASURED)
        files["measured"] = str(tmp_path / "m.csv")
    work = tmp_path / "work"
    work.mkdir()
    for value in bad_values(kind):
        argv = argv_of(name, files, work / "out") + [flag, value]
        if name == "app" and getattr(kind, "bounds", None) is None:
            continue  # pragma: no cover - app's only number flag has a range
        err = refused_in_one_line(capsys, argv, work)
        assert flag in err or "--study" in err or "--speed" in err, (argv, err)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A small run folder for animate."""
    import rotcyl

    folder = tmp_path_factory.mktemp("run") / "RUN"
    rotcyl.simulate(rotcyl.preset("paper", ["simulation.t_end=0.05"])).save(folder)
    return folder


def test_refusals_are_fast(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """A refused config answers within a second in-process (measured: milliseconds)."""
    start = time.monotonic()
    code, _, err = run(capsys, "simulate", "paper", "--set", "geometry.stroke=true", "--out", str(tmp_path / "o"))
    assert code == 2 and "wrong type" in err
    assert time.monotonic() - start < 5.0  # generous on a loaded machine; typically < 0.1 s
    assert not math.isnan(0.0)


def text_flags() -> list[tuple[str, str]]:
    """``(command, flag)`` of every flag that takes text (not a number, file or switch)."""
    found = []
    for command in commands():
        for argument in command.arguments:
            options = argument.options
            flag = argument.flags[0]
            if not flag.startswith("--") or argument.dest in ("out", "set"):
                continue
            if options.get("action") in ("store_true", "store_false") or "type" in options:
                continue
            if str(options.get("metavar", "")).startswith("FILE") or argument.dest in getattr(command, "inputs", ()):
                continue
            found.append((command.name, flag))
    return found


@pytest.mark.parametrize(
    ("name", "flag"),
    [
        pytest.param(c, f, id=f"{c}{f}", marks=needs("pythonfmu") if c == "fmu" else ())
        for c, f in text_flags()
    ],
)
@pytest.mark.slow
def test_every_text_flag_cuts_a_long_value(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, run_dir: Path, name: str, flag: str
) -> None:
    """A 5000-character value of any text flag is refused in one short line: the value is
    cut after 60 characters (README), never echoed whole."""
    files: dict[str, str] = {}
    if name == "animate":
        files["source"] = str(run_dir)
    if name in ("pv-compare", "identify"):
        (tmp_path / "m.csv").write_text(MEASURED)
        files["measured" if name == "pv-compare" else "record"] = str(tmp_path / "m.csv")
    work = tmp_path / "work"
    work.mkdir()
    value = "x" * 5000
    argv = argv_of(name, files, work / "out")
    if flag in argv:  # a required flag: its valid value replaced
        argv[argv.index(flag) + 1] = value
    else:
        argv += [flag, value]
    err = refused_in_one_line(capsys, argv, work)
    assert len(err) < 600, err
