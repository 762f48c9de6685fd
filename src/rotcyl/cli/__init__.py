"""The ``rotcyl`` command line: a table of commands -> :mod:`rotcyl.api` -> files -> one line.

Layout
------
``main``       :func:`main` and :func:`build_parser`: the parser built from the table,
               ``--version``, signals, exit codes, library messages said as flags
``command``    :class:`~rotcyl.cli.command.Command` (one declaration) and
               :class:`~rotcyl.cli.command.Study`, which runs the shared steps: check the
               flags, load CONFIG with ``--set``, plan ``--out`` (refused before any work),
               call the API with progress, save (``--no-figures``, ``--overwrite``), print
``arguments``  one argument as data (:func:`~rotcyl.cli.arguments.arg`), checked number
               types, and the groups many commands share (CONFIG with --out and --set,
               --no-progress, --study, --seed, --workers)
``library``    every name taken from the rest of rotcyl, imported on first use
``commands/``  one module per command or family, listed in ``commands.MODULES``
``ranges``, ``sweep_args``, ``gas_profile``   parsers of flag values (``a:b:n``,
               ``KEY=LOW:HIGH``, a gas-force file)

Adding a command
----------------
A study that writes an output folder is one declaration in a new module
``rotcyl/cli/commands/NAME.py``, added to ``commands.MODULES`` where ``rotcyl --help``
should list it::

    from rotcyl.cli.arguments import PROGRESS, arg, positive_int, progress, run_arguments
    from rotcyl.cli.command import Study
    from rotcyl.cli.library import api

    COMMANDS = (
        Study(
            "strength",
            help="stresses of the rod and pins over a revolution: CSV, summary.json, figures/",
            arguments=(
                *run_arguments("TOML configuration file"),
                arg("--points", type=positive_int("--points", 36, 100000), default=720,
                    help="angles over the revolution (default 720)"),
                PROGRESS,
            ),
            call=lambda args, config: api.strength(
                config, points=args.points, progress=progress(args)
            ),
            flags=("points",),  # the library's "points = ..." is said "--points ..."
        ),
    )

The call returns the API's result (``write_into(folder, figures=...)`` and ``message``);
everything else is shared. Optional hooks: ``check(args)`` parses flags before the config
is read (``--speeds a:b:n``), ``prepare(args, config)`` reads inputs that need the config,
``inputs`` names the file arguments (never accepted as ``--out``), ``message(result, args)``
words the printed line, ``load(args)`` replaces CONFIG (``paper``). A command that writes
no folder is a :class:`~rotcyl.cli.command.Command` with ``action(args) -> exit code``.
A module imports only the light parts of the command line at start-up (``--help`` loads no
model); what it runs is reached through :mod:`rotcyl.cli.library` when it runs.
"""

from rotcyl.cli.main import FLAGS, as_flags, build_parser, main

__all__ = ["FLAGS", "as_flags", "build_parser", "main"]
