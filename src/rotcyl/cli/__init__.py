"""The ``rotcyl`` command line: argparse -> :mod:`rotcyl.api` -> the result's files -> one line.

``main``   the parser, the commands, exit codes, signals, the output-folder rules
``derive`` ``rotcyl derive``: the derived equations, printed
"""

from rotcyl.cli.main import FLAGS, as_flags, build_parser, main

__all__ = ["FLAGS", "as_flags", "build_parser", "main"]
