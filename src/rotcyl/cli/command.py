"""A command of ``rotcyl`` as one declaration, and the steps the studies share.

:class:`Command` is a name, a help line, its arguments and the function that runs it.
:class:`Study` is a command that writes an output folder; it declares only its arguments
and its call of the API, and runs the shared steps::

    check the flags -> load CONFIG (with --set) -> plan --out (refused before any work)
    -> call the API (with progress) -> result.write_into(folder, figures=not --no-figures)
    -> config.toml, manifest, move into place -> print the one-line message
"""

from __future__ import annotations

import argparse
import contextlib
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rotcyl.cli import library as lib
from rotcyl.cli.arguments import Arg, figure_style, figures

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.config.parameters import EngineConfig

#: The values a step adds to the parsed arguments (``{"speeds": array, ...}``).
Values = Mapping[str, Any]


@dataclass(frozen=True)
class Command:
    """One sub-command: ``rotcyl NAME ARGUMENTS``.

    Attributes
    ----------
    name : str
        The sub-command, e.g. ``"flywheel"``.
    help : str
        Its line in ``rotcyl --help``.
    arguments : tuple of Arg
        Its arguments, in the order ``--help`` lists them.
    action : callable
        ``action(args) -> exit code``: the whole command (a :class:`Study` runs the
        shared steps instead).
    flags : tuple of str
        The Python parameters of its API call that the library's messages may name
        (``"tol"`` in ``tol = 0.0 is invalid``); each is said as the flag of the argument
        with that destination (``--tol``; ``start`` -> ``--from``).
    """

    name: str
    help: str
    arguments: tuple[Arg, ...] = ()
    action: Callable[[argparse.Namespace], int] | None = None
    flags: tuple[str, ...] = ()

    def run(self, args: argparse.Namespace) -> int:
        """Run the command on the parsed ``args``; returns the exit code."""
        if self.action is None:  # pragma: no cover - a declaration without an action
            raise NotImplementedError(self.name)
        return int(self.action(args))

    def flag_names(self) -> dict[str, str]:
        """``{python parameter: flag}`` of :attr:`flags`."""
        by_dest = {a.dest: a.flags[0] for a in self.arguments if a.flags[0].startswith("--")}
        return {name: by_dest.get(name, "--" + name.replace("_", "-")) for name in self.flags}


def written_to(result: Any, args: argparse.Namespace) -> str:
    """The result's message and where it went: ``...; written to OUT``."""
    return f"{result.message}; written to {args.out}"


def result_message(result: Any, _args: argparse.Namespace) -> str:
    """The result's own one-line message."""
    return str(result.message)


@dataclass(frozen=True)
class Study(Command):
    """A command that runs one study of the API on CONFIG and saves it into ``--out``.

    Attributes
    ----------
    call : callable
        ``call(args, config) -> result``: the API call; the result has
        ``write_into(folder, figures=...)`` and ``message``.
    check : callable, optional
        ``check(args) -> values``: flags parsed or checked before the config is read
        (e.g. ``--speeds a:b:n``); the values are added to ``args``.
    prepare : callable, optional
        ``prepare(args, config) -> values``: inputs that need the config (e.g. a file
        read with its bore), before the output folder is planned.
    inputs : tuple of str
        The arguments that name files the study reads (refused as ``--out``); ``None``
        values are skipped, a list names each of its files.
    message : callable
        ``message(result, args) -> str``: the line printed once the folder is in place.
    load : callable, optional
        ``load(args) -> config``: by default :func:`load_config` (CONFIG with --set).
    save : callable, optional
        ``save(args) -> options``: keywords of ``result.write_into`` beyond ``figures``
        (e.g. ``{"format": "netcdf"}`` of ``rotcyl simulate --format``).
    """

    call: Callable[[argparse.Namespace, EngineConfig], Any] | None = None
    check: Callable[[argparse.Namespace], Values] | None = None
    prepare: Callable[[argparse.Namespace, EngineConfig], Values] | None = None
    inputs: tuple[str, ...] = ("config",)
    message: Callable[[Any, argparse.Namespace], str] = result_message
    load: Callable[[argparse.Namespace], EngineConfig] | None = None
    save: Callable[[argparse.Namespace], Values] | None = None

    def run(self, args: argparse.Namespace) -> int:
        if self.call is None:  # pragma: no cover - a declaration without a call
            raise NotImplementedError(self.name)
        if self.check is not None:
            args = with_values(args, self.check(args))
        style = figure_style(args)  # a bad --style is refused before any work
        config = (self.load or load_config)(args)
        if self.prepare is not None:
            args = with_values(args, self.prepare(args, config))
        read = [
            str(path)
            for name in self.inputs
            for path in _paths(getattr(args, name))
        ]
        with output_folder(args, config, read) as tmp:
            result = self.call(args, config)
            options = {} if self.save is None else self.save(args)
            with style:
                result.write_into(tmp, figures=figures(args), **options)
        print(self.message(result, args))
        return 0


def _paths(value: Any) -> list[Any]:
    """The files an argument names: none (``None``), one, or each of a list."""
    if value is None:
        return []
    return list(value) if isinstance(value, list | tuple) else [value]


def with_values(args: argparse.Namespace, values: Values) -> argparse.Namespace:
    """``args`` with ``values`` added (a new namespace; a value replaces its flag's)."""
    return argparse.Namespace(**{**vars(args), **values})


def load_config(args: argparse.Namespace) -> EngineConfig:
    """The command's config: CONFIG as a TOML file, or a shipped preset's name, with --set."""
    return config_of(args.config, args.set)


def config_of(source: str, sets: Sequence[str]) -> EngineConfig:
    """The config ``source`` names (a TOML file, or a preset when no such file exists)."""
    path = Path(source)
    if not path.exists() and source in lib.preset_names():
        return lib.parameters.preset_config(source, sets)
    return lib.parameters.load_config(path, sets)


@contextlib.contextmanager
def output_folder(
    args: argparse.Namespace, config: EngineConfig | None, inputs: Sequence[str] = ()
) -> Iterator[Path]:
    """The checked output folder ``--out`` of a command (refused before any computation).

    Yields the temporary folder to write into; on success ``config.toml`` (the resolved
    ``config``) and the manifest are added and the folder is moved into place.
    """
    plan = lib.folder.plan_output(
        args.out,
        option="--out",
        overwrite=args.overwrite,
        inputs=inputs,
        argv=["rotcyl", *args.argv],
        config_source=getattr(args, "config", None),
        figures=figures(args),
    )
    with lib.folder.output_folder(plan) as tmp:
        yield tmp
        if config is not None:
            lib.folder.write_config_toml(tmp, config)
