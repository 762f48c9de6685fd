"""The command line as a table of commands: the same surface as before, the shared steps
written once, a new command one declaration, and messages in the words of the flags."""

from __future__ import annotations

import argparse
import errno
import json
from pathlib import Path
from typing import Any

import pytest

import rotcyl
from helpers import run
from rotcyl.cli import as_flags, build_parser, main
from rotcyl.cli.arguments import OUT, arg, run_arguments
from rotcyl.cli.command import Command, Study
from rotcyl.cli.commands import MODULES, commands

#: Every command of ``rotcyl --help``, in its order (recorded before the table).
COMMAND_ORDER = (
    "simulate", "compare", "paper", "derive", "modes", "map", "flywheel", "tank",
    "starting-torque", "sweep", "sensitivity", "optimize", "app", "animate", "slider-crank",
    "balance", "losses", "pv-compare", "fmu", "linearise", "identify", "strength", "trade",
    "materials", "range", "presets", "show-config",
)  # fmt: skip

#: every command that writes figures takes their options (added after the recording)
_OUT = ("--no-figures", "--out", "--overwrite", "--figure-format", "--dpi", "--style")
_RUN = ("config", "--set", *_OUT)
_STUDY = ("--study", "--speed", "--no-progress")

#: The flags and positionals of each command, recorded from the parser before the table.
FLAGS: dict[str, set[str]] = {
    "animate": {"--dpi", "--fps", "--frames-per-period", "--from", "--max-frames", "--modes",
                "--no-progress", "--out", "--overwrite", "--set", "--speed", "--to", "source"},
    "app": {"--host", "--port", "--set", "config"},
    "balance": {"--counterweight-radius", "--crank-only", *_RUN},
    "compare": {"--no-progress", *_RUN},
    "derive": {"--latex", "--model"},
    "flywheel": {"--cs", "--no-progress", "--speed", *_RUN},
    "losses": {"--points", *_RUN},
    "map": {"--max-points", "--no-progress", "--pressures", "--speeds", "--tol", "--workers",
            *_RUN},
    "modes": {"--no-progress", "--speeds", *_RUN},
    "optimize": {"--constraint", "--maxiter", "--objective", "--popsize", "--seed", "--tol",
                 "--vary", "--workers", *_STUDY, *_RUN},
    "paper": {"--no-progress", *_OUT},
    "presets": set(),
    "pv-compare": {"--chamber", "--measured", "--speed", *_RUN},
    "sensitivity": {"--method", "--metric", "--n", "--seed", "--vary", "--workers", *_STUDY,
                    *_RUN},
    "show-config": {"preset", "--units"},
    "simulate": {"--format", "--no-progress", *_RUN},
    "fmu": {"--out", "--output", "--overwrite", "--set", "config"},
    "linearise": {"--speed", *_RUN},
    "identify": {"--absolute-sigma", "--fit", "--initial-speed", "--kind", "--max-nfev",
                 "--no-progress", "--profile", "--record", "--seed", "--sigma", "--starts",
                 "--workers", *_RUN},
    "strength": {"--criterion", "--margin", "--pressures", "--speed", "--speeds", "--workers",
                 *_RUN},
    "range": {"--grace", "--max-time", "--method", "--no-progress", "--no-repeat", "--output-dt",
              "--profile", "--speed", "--tolerance", "--workers", *_RUN},
    "trade": {"--keep-friction", "--materials", "--sets", "--speed", *_RUN},
    "materials": {"config", "--set", *_OUT},
    "slider-crank": {"--gas-force", "--points", "--rod-inertia", "--rod-mass", "--rod-ratio",
                     "--speed", "--split", *_RUN},
    "starting-torque": {"--closed", "--points", "--pressure", *_RUN},
    "sweep": {"--dask", "--designs", "--metrics", "--n", "--pareto", "--resume", "--sample",
              "--scheduler", "--seed", "--vary", "--workers", *_STUDY, *_RUN},
    "tank": {"--method", "--no-progress", *_RUN},
}  # fmt: skip

#: The defaults other than None, False and [] (recorded before the table).
DEFAULTS: dict[str, dict[str, Any]] = {
    "animate": {"dpi": 80, "fps": 25, "frames_per_period": 24, "max_frames": 1500, "speed": 1.0},
    "app": {"config": "paper", "host": "127.0.0.1", "port": 8050},
    "derive": {"model": "rigid"},
    "losses": {"points": 720},
    "map": {"max_points": 2500, "tol": 1e-4},
    "optimize": {"maxiter": 40, "popsize": 10, "seed": 0, "study": "simulate", "tol": 1e-6,
                 "workers": 1},
    "pv-compare": {"chamber": 1},
    "sensitivity": {"method": "sobol", "n": 256, "seed": 0, "study": "simulate", "workers": 1},
    "slider-crank": {"points": 720, "rod_ratio": 0.25, "split": "mbs"},
    "starting-torque": {"closed": "ambient", "points": 721},
    "sweep": {"seed": 0, "study": "simulate", "workers": 1},
    "tank": {"method": "averaged"},
    "simulate": {"format": "csv"},
    "strength": {"margin": 1.5},
    "range": {"method": "auto", "repeat": True},
    "identify": {"initial_speed": "fit", "max_nfev": 200, "seed": 0, "starts": 1, "workers": 1},
}  # fmt: skip


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def _help(capsys: pytest.CaptureFixture[str], *argv: str) -> str:
    with pytest.raises(SystemExit) as info:
        main([*argv, "--help"])
    assert info.value.code == 0
    return capsys.readouterr().out


# --------------------------------------------------------------------------- the surface


def test_rotcyl_help_lists_the_same_commands_in_the_same_order(capsys) -> None:
    text = _help(capsys)
    assert "{" + ",".join(COMMAND_ORDER) + "}" in text.replace("\n", "").replace(" ", "")
    assert tuple(_subparsers()) == COMMAND_ORDER
    assert tuple(c.name for c in commands()) == COMMAND_ORDER


@pytest.mark.parametrize("command", COMMAND_ORDER)
def test_each_command_help_lists_the_same_flags(command, capsys) -> None:
    parser = _subparsers()[command]
    options = {s for a in parser._actions for s in a.option_strings} - {"-h", "--help"}
    positionals = {a.dest for a in parser._actions if not a.option_strings}
    assert options | positionals == FLAGS[command]
    text = _help(capsys, command)
    for flag in options:
        assert flag in text, flag
    defaults = {
        a.dest: a.default
        for a in parser._actions
        if not (a.default is None or a.default is False or a.default in ([], argparse.SUPPRESS))
    }
    if "--figure-format" in options:  # the figure options' own default (added since)
        assert defaults.pop("figure_format") == "png"
    assert defaults == DEFAULTS.get(command, {})


def test_every_command_module_declares_its_commands() -> None:
    assert len(MODULES) == len(set(MODULES))
    for command in commands():
        assert isinstance(command, Command) and command.help
        for name in command.flags:  # a parameter the messages name is one of its arguments
            assert name in {a.dest for a in command.arguments}, (command.name, name)


# --------------------------------------------------------------------------- messages


DESIGN = {
    "sweep": ["--vary", "mass.piston_mass=0.5:2", "--sample", "lhs", "--n", "4", "--metrics", "x"],
    "sensitivity": ["--vary", "mass.piston_mass=0.5:2", "--metric", "x"],
    "optimize": ["--vary", "mass.piston_mass=0.5:2", "--objective", "max:x"],
}


@pytest.mark.parametrize("command", DESIGN)
@pytest.mark.parametrize("seed", ["-1", "4294967296", "x"])
def test_a_seed_out_of_range_is_one_line_exit_2(command, seed, capsys, tmp_path) -> None:
    """Was a ValueError traceback from numpy (issue 21, item 9)."""
    with pytest.raises(SystemExit) as info:
        main([command, "paper", *DESIGN[command], "--seed", seed, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert info.value.code == 2 and err.count("\n") == 1
    assert f"--seed '{seed}' is invalid: allowed is an integer 0 <= n <= 4294967295" in err
    assert not (tmp_path / "o").exists()


def test_the_largest_seed_is_accepted() -> None:
    args = build_parser().parse_args(["sweep", "paper", "--metrics", "x", "--out", "o",
                                      "--seed", "4294967295"])  # fmt: skip
    assert args.seed == 2**32 - 1


@pytest.mark.parametrize(
    ("message", "said"),
    [
        (
            "start = 99.0, end = 0.05 is invalid: allowed is 0 <= start <= end <= 0.05 s "
            "(the run's time)",
            "--from 99.0, --to 0.05 is invalid: allowed is 0 <= --from <= --to <= 0.05 s "
            "(the run's time)",
        ),
        (
            "speed = 1e-05 gives 50001 frames: allowed are at most max_frames = 1500 "
            "(choose speed >= 0.000334, a shorter window, or a larger max_frames)",
            "--speed 1e-05 gives 50001 frames: allowed are at most --max-frames 1500 "
            "(choose speed >= 0.000334, a shorter window, or a larger --max-frames)",
        ),
        ("fps = 3 is invalid for a GIF: allowed are 1, 2", "--fps 3 is invalid for a GIF: allowed are 1, 2"),
        ("an end = 3 in the middle", "an end = 3 in the middle"),  # not a parameter's message
    ],
)
def test_animate_messages_name_the_flags(message, said) -> None:
    """The animation's window and frame limits were said as ``start =`` (issue 21, item 19)."""
    assert as_flags(message, "animate") == said


def test_messages_of_other_commands_keep_their_words() -> None:
    assert as_flags("tol = 0.0 is invalid: allowed is a relative change > 0", "map") == (
        "--tol 0.0 is invalid: allowed is a relative change > 0"
    )
    assert as_flags("speeds[1] = -3 rad/s is invalid: x", "map") == "--speeds[1] -3 rad/s is invalid: x"
    assert as_flags("speed = 0.0 is invalid: allowed is a block speed > 0 [rad/s]", "flywheel") == (
        "--speed 0.0 is invalid: allowed is a block speed > 0 [rad/s]"
    )
    assert as_flags("tol = 0.0 is invalid", "simulate") == "tol = 0.0 is invalid"
    assert as_flags("override 'x' is invalid: one override per value", None) == (
        "--set 'x' is invalid: one --set per value"
    )


@pytest.mark.parametrize(
    ("argv", "said"),
    [
        (["map", "paper", "--speeds", "60:60:1", "--pressures", "6e5:6e5:1"],
         "rotcyl map needs a [pneumatics] section: allowed is a compressed-air config "
         "(e.g. the preset shop-air)"),
        (["flywheel", "paper", "--cs", "0.05"], "rotcyl flywheel needs a [pneumatics] section"),
        (["tank", "shop-air"], "rotcyl tank needs a [tank] section: allowed is a config with "
         "[pneumatics] and [tank] (e.g. the preset pneumobil)"),
    ],
    ids=["map", "flywheel", "tank"],
)
def test_a_missing_section_is_said_as_the_command(argv, said, tmp_path, capsys) -> None:
    """Was ``operating_map() needs ... rotcyl.preset('shop-air')`` (issue 20, section 1)."""
    code, _, err = run(capsys, *argv, "--out", str(tmp_path / "o"), "--no-progress")
    assert code == 2 and err.count("\n") == 1 and said in err
    assert "()" not in err and "rotcyl.preset" not in err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("command", DESIGN)
@pytest.mark.parametrize(("speed", "said"), [
    ([], "--study steady-cycle needs --speed W: allowed is a block speed > 0 rad/s"),
    (["--speed", "-3"], "--speed -3.0 is invalid: allowed is a block speed > 0 rad/s for --study steady-cycle"),
    (["--speed", "nan"], "--speed nan is invalid"),
])  # fmt: skip
def test_steady_cycle_without_a_speed_names_the_flags(command, speed, said, tmp_path, capsys) -> None:
    """Was ``study 'steady-cycle' needs speed > 0 [rad/s]: got None``: refused before the config."""
    code, _, err = run(capsys, command, "shop-air", *DESIGN[command], "--study", "steady-cycle",
                       *speed, "--out", str(tmp_path / "o"))  # fmt: skip
    assert code == 2 and err.count("\n") == 1 and said in err
    assert list(tmp_path.iterdir()) == []  # neither the folder nor a sweep journal


def test_animate_window_outside_the_run_names_the_flags(tmp_path, capsys) -> None:
    code, _, _ = run(capsys, "simulate", "paper", "--set", "simulation.t_end=0.02",
                     "--out", str(tmp_path / "run"), "--no-figures")  # fmt: skip
    assert code == 0
    code, _, err = run(capsys, "animate", str(tmp_path / "run"), "--out", str(tmp_path / "a.gif"),
                       "--fps", "10", "--from", "99")  # fmt: skip
    assert code == 2 and err.count("\n") == 1
    assert "--from 99.0, --to 0.02 is invalid" in err and "start" not in err
    assert not (tmp_path / "a.gif").exists()


def test_sensitivity_sample_size_names_the_flag(tmp_path, capsys) -> None:
    code, _, err = run(capsys, "sensitivity", "paper", "--vary", "mass.piston_mass=0.5:2",
                       "--metric", "signals.omega_block.max", "--n", "3",
                       "--out", str(tmp_path / "o"), "--no-progress")  # fmt: skip
    assert code == 2 and err == "rotcyl: error: --n 3 is invalid for Sobol' indices: allowed is a power of 2 >= 2\n"
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("number", [errno.ENOSPC, errno.EFBIG, errno.EDQUOT])
def test_animate_on_a_full_disk_is_one_line(number, tmp_path, capsys, monkeypatch) -> None:
    """Was an OSError traceback where simulate gives one line (issue 21, item 13)."""

    class Movie:
        message = "animation"

        def save(self, *_args: Any, **_kwargs: Any) -> None:
            raise OSError(number, "No space left on device")

    monkeypatch.setattr(rotcyl.api, "animate", lambda *_a, **_k: Movie())
    code, out, err = run(capsys, "animate", str(tmp_path), "--out", str(tmp_path / "a.html"))
    assert code == 2 and out == ""
    assert err.startswith("rotcyl: error: --out '") and err.count("\n") == 1
    assert err.endswith(" cannot be written: No space left on device\n")


# --------------------------------------------------------------------------- a new command


class Toy:
    """A study result: a file, and its message."""

    message = "toy of 2 points"

    def __init__(self, config: Any, points: int) -> None:
        self.config, self.points = config, points

    def write_into(self, folder: Path, figures: bool = True) -> None:
        (folder / "toy.json").write_text(json.dumps({"points": self.points, "figures": figures}))


TOY = Study(
    "toy",
    help="a toy study",
    arguments=(*run_arguments(), arg("--points", type=int, default=2)),
    call=lambda args, config: Toy(config, args.points),
)


def _run_toy(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    args = build_parser([TOY]).parse_args(["toy", *argv])
    args.argv = ["toy", *argv]
    code = args.command_.run(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_a_new_study_is_one_declaration(tmp_path, capsys) -> None:
    out = tmp_path / "toy"
    code, stdout, _ = _run_toy(capsys, "paper", "--out", str(out), "--points", "5",
                               "--set", "initial.omega_block=3", "--no-figures")  # fmt: skip
    assert code == 0 and stdout == "toy of 2 points\n"
    assert json.loads((out / "toy.json").read_text()) == {"points": 5, "figures": False}
    assert "omega_block = 3" in (out / "config.toml").read_text()  # the resolved config
    assert (out / "rotcyl.json").exists()
    # the shared rules of --out: an earlier output needs --overwrite, then is replaced
    with pytest.raises(OSError, match="--overwrite"):
        _run_toy(capsys, "paper", "--out", str(out))
    code, _, _ = _run_toy(capsys, "paper", "--out", str(out), "--overwrite")
    assert code == 0 and json.loads((out / "toy.json").read_text())["figures"] is True


def test_a_new_study_that_fails_leaves_nothing(tmp_path, capsys) -> None:
    def fail(_args: argparse.Namespace, _config: Any) -> Any:
        raise RuntimeError("no convergence")

    broken = Study("broken", help="fails", arguments=OUT, call=fail, load=lambda _a: None, inputs=())
    args = build_parser([broken]).parse_args(["broken", "--out", str(tmp_path / "b")])
    args.argv = ["broken"]
    with pytest.raises(RuntimeError):
        broken.run(args)
    assert list(tmp_path.iterdir()) == []
