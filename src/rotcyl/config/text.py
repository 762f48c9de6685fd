"""Config input text: bounded reading, TOML parsing, and user text shown in one-line errors.

Everything a user types (a config file, a ``--set`` item, a key, a value) may be large or
hold control characters. This module is the one place that turns such input into text:

* :func:`read_config_text` reads a regular file of at most :data:`MAX_CONFIG_BYTES`
  (1 MiB) and decodes it as UTF-8, naming the line and column of a bad byte;
* the same rules serve every other input file (:func:`open_input`,
  :func:`read_input_bytes`, :func:`read_input_text`): a regular file (no directory,
  device or pipe), a size limit checked before reading, UTF-8, no NUL; :func:`csv_rows`
  parses CSV text with every cell at most :data:`MAX_CELL_CHARS` characters;
* :func:`parse_toml` turns every failure of the TOML parser (syntax, nesting too deep for
  the parser, integers too long for Python) into one :class:`ConfigError` line;
* :func:`quote` and :func:`key_text` show a user value or key repr-style, with control
  characters escaped, and truncated to :data:`QUOTE_LIMIT` characters plus ``…``;
* :class:`ConfigError` escapes any control character left in its message, so the message
  is always one line that is safe to print on a terminal;
* :func:`preset_names` and :func:`preset_text` list and read the shipped presets (here, so
  that ``rotcyl presets`` needs nothing but this module).
"""

from __future__ import annotations

import csv
import io
import os
import re
import stat
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

from rotcyl.errors import ConfigError, escape_controls

#: Largest config file read [bytes] (1 MiB); a shipped preset is about 3 kB.
MAX_CONFIG_BYTES = 1 << 20
#: Characters of a user value or key shown in a message before it is cut with ``…``.
QUOTE_LIMIT = 60
#: Characters of a file path shown in a message before it is cut with ``…``.
PATH_LIMIT = 120
#: Largest data file read (a measured record, a designs table) [bytes] (64 MiB).
MAX_TABLE_BYTES = 64 << 20
#: Characters a cell of a data file may have (a number, a key, a unit) [-].
MAX_CELL_CHARS = 256
_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")
_FILE_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISFIFO, "a pipe"),
    (stat.S_ISSOCK, "a socket"),
)


def quote(value: Any, limit: int = QUOTE_LIMIT) -> str:
    """A user value for a message: repr-style, control characters escaped, cut at ``limit``.

    Parameters
    ----------
    value : object
        The value as the user gave it (a string, number, list, table, ...).
    limit : int
        Characters kept of a string (or of the repr of any other value).

    Returns
    -------
    str
        E.g. ``'rigid'``, ``1e-16``, or ``'xxxx…' (1000000 characters)`` for a long string.
    """
    if isinstance(value, str):
        if len(value) <= limit:
            return escape_controls(repr(value))
        return escape_controls(repr(value[:limit] + "…")) + f" ({len(value)} characters)"
    try:
        text = repr(value)
    except (RecursionError, ValueError):  # nested too deeply; an int too long to print
        return f"<{type(value).__name__}>"
    text = escape_controls(text)
    return text if len(text) <= limit else text[:limit] + "…"


def key_text(*parts: Any) -> str:
    """A dotted key for a message: bare TOML key parts as they are, any other part quoted.

    ``key_text("geometry", "stroke")`` is ``geometry.stroke``; a part with a newline, an
    escape character, a dot or a space is shown by :func:`quote`, e.g. ``simulation.'a\\nb'``.
    """
    shown = []
    for part in parts:
        text = str(part)
        if _BARE_KEY.fullmatch(text) and len(text) <= QUOTE_LIMIT:
            shown.append(text)
        else:
            shown.append(quote(text))
    return ".".join(shown)


def config_label(path: str | Path) -> str:
    """``CONFIG 'path'``, the name of a config file in a message (quoted, cut if long)."""
    return f"CONFIG {quote(str(path), PATH_LIMIT)}"


def _file_kind(mode: int) -> str:
    return next((name for test, name in _FILE_KINDS if test(mode)), "not a regular file")


def open_input(path: str | Path, label: str, allowed: str) -> int:
    """Open an input file for reading; returns its descriptor (the caller closes it).

    The one gate of every file rotcyl reads from a user (a config, a measured record, a
    designs table, a sweep journal): the path must name a regular file. A pipe is opened
    without waiting for a writer (``O_NONBLOCK``) and refused, as are a directory and a
    device such as ``/dev/zero``.

    Parameters
    ----------
    path : str or Path
        The file.
    label : str
        Its name in a message, e.g. ``CONFIG 'engine.toml'``.
    allowed : str
        What is allowed, for the message, e.g. ``allowed is a regular TOML file ...``.

    Raises
    ------
    ConfigError
        One line naming the file: it cannot be opened, or it is not a regular file.
    """
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise ConfigError(f"{label} cannot be read: {exc.strerror or type(exc).__name__}") from None
    except ValueError:  # a NUL character in the path
        raise ConfigError(f"{label} cannot be read: the path holds a NUL character") from None
    try:
        mode = os.fstat(fd).st_mode
    except OSError as exc:  # pragma: no cover - fstat of an open descriptor
        os.close(fd)
        raise ConfigError(f"{label} cannot be read: {exc.strerror or type(exc).__name__}") from None
    if not stat.S_ISREG(mode):
        os.close(fd)
        raise ConfigError(f"{label} is {_file_kind(mode)}: {allowed}")
    return fd


def read_input_bytes(path: str | Path, label: str, max_bytes: int, allowed: str) -> bytes:
    """The bytes of a regular input file of at most ``max_bytes`` (:func:`open_input`).

    A file larger than ``max_bytes`` is refused from its size before anything is read, and
    again if it grows while it is read, so no input is ever read whole into memory
    unbounded.

    Raises
    ------
    ConfigError
        One line naming the file and what is allowed.
    """
    fd = open_input(path, label, allowed)
    try:
        size = os.fstat(fd).st_size
        if size > max_bytes:
            raise ConfigError(f"{label} has {size} bytes: {allowed}")
        chunks = []
        got = 0
        while got <= max_bytes:
            chunk = os.read(fd, max_bytes + 1 - got)
            if not chunk:
                break
            chunks.append(chunk)
            got += len(chunk)
    except OSError as exc:
        raise ConfigError(f"{label} cannot be read: {exc.strerror or type(exc).__name__}") from None
    finally:
        os.close(fd)
    if got > max_bytes:
        raise ConfigError(f"{label} has more than {max_bytes} bytes: {allowed}")
    return b"".join(chunks)


def read_input_text(
    path: str | Path, label: str, max_bytes: int, allowed: str, *, kind: str = "text"
) -> str:
    """The UTF-8 text of a regular input file of at most ``max_bytes``.

    A leading byte-order mark is dropped (spreadsheets write one). Text holds no NUL
    character: a binary file that happens to decode (all zeros) is refused too.

    Parameters
    ----------
    path, label, max_bytes, allowed
        As :func:`read_input_bytes`.
    kind : str
        What the text is, in the message of a NUL (``CSV text``, ``TOML text``).

    Raises
    ------
    ConfigError
        One line naming the file: not a regular file, too large, not UTF-8 (the line,
        column and byte offset of the first bad byte), or binary.
    """
    text = decode_utf8(read_input_bytes(path, label, max_bytes, allowed), label)
    text = text.removeprefix("\ufeff")
    nul = text.find("\x00")
    if nul >= 0:
        line = text.count("\n", 0, nul) + 1
        raise ConfigError(
            f"{label} is binary: a NUL byte at line {line}; allowed is UTF-8 {kind}"
        )
    return text


def csv_rows(
    text: str, label: str, max_cell: int = MAX_CELL_CHARS, delimiter: str = ","
) -> list[tuple[int, list[str]]]:
    """The rows of CSV ``text`` with the line each starts on, every cell bounded.

    Parameters
    ----------
    text : str
        The file's text (:func:`read_input_text`).
    label : str
        The file's name in a message.
    max_cell : int
        Characters a cell may have at most (a number, a key or a unit is short).
    delimiter : str
        The cell separator.

    Returns
    -------
    list of (int, list of str)
        ``(line, cells)`` per row; an empty line is an empty row.

    Raises
    ------
    ConfigError
        A row the CSV reader cannot parse, or a cell longer than ``max_cell`` characters
        (naming its line and column).
    """
    reader = csv.reader(io.StringIO(text, newline=""), delimiter=delimiter, strict=True)
    rows: list[tuple[int, list[str]]] = []
    line = 1
    while True:
        try:
            row = next(reader)
        except StopIteration:
            return rows
        except csv.Error as exc:
            if "field larger than field limit" in str(exc):  # the csv module's own bound
                raise ConfigError(
                    f"{label}: a cell at line {reader.line_num} has more than "
                    f"{csv.field_size_limit()} characters: allowed are at most {max_cell}"
                ) from None
            raise ConfigError(
                f"{label} is not valid CSV at line {reader.line_num}: "
                f"{escape_controls(str(exc))[:80]}"
            ) from None
        check_cells(row, label, line, max_cell)
        rows.append((line, row))
        line = reader.line_num + 1


def check_cells(cells: list[str], label: str, line: int, max_cell: int = MAX_CELL_CHARS) -> None:
    """Refuse a cell of more than ``max_cell`` characters (naming its line and column)."""
    for column, cell in enumerate(cells, start=1):
        if len(cell) > max_cell:
            raise ConfigError(
                f"{label}: the cell at line {line}, column {column} has {len(cell)} "
                f"characters ({quote(cell, 20)}): allowed are at most {max_cell}"
            )


def read_config_text(path: str | Path) -> str:
    """The text of a config file: a regular file of at most 1 MiB, UTF-8 encoded.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    str
        The decoded text.

    Raises
    ------
    ConfigError
        One line naming the file, when it cannot be opened or read, is not a regular file
        (a directory, device or pipe such as ``/dev/zero``), is larger than
        :data:`MAX_CONFIG_BYTES`, or is not UTF-8 (naming the line, column and byte offset
        of the first bad byte).
    """
    allowed = f"allowed is a regular TOML file of at most {MAX_CONFIG_BYTES} bytes (1 MiB)"
    return decode_utf8(
        read_input_bytes(path, config_label(path), MAX_CONFIG_BYTES, allowed), config_label(path)
    )


def decode_utf8(data: bytes, label: str) -> str:
    """Decode config bytes as UTF-8, naming the position of the first bad byte.

    Parameters
    ----------
    data : bytes
        The file's content.
    label : str
        The file's name in the message, e.g. ``CONFIG 'engine.toml'``.

    Raises
    ------
    ConfigError
        ``... is not UTF-8: byte 0xe9 at line 2, column 6 (byte offset 22); ...``: the
        line and the column (in characters) count from 1, the byte offset from 0.
    """
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        start = exc.start
        line_start = data.rfind(b"\n", 0, start) + 1
        line = data.count(b"\n", 0, start) + 1
        column = len(data[line_start:start].decode("utf-8")) + 1
        raise ConfigError(
            f"{label} is not UTF-8: byte 0x{data[start]:02x} at line {line}, column {column} "
            f"(byte offset {start}); allowed is UTF-8 text, save the file as UTF-8"
        ) from None


def parse_toml(text: str, source: str) -> dict[str, Any]:
    """Parse TOML text; every failure of the parser is one :class:`ConfigError` line.

    Parameters
    ----------
    text : str
        The TOML document.
    source : str
        Its name in the message, e.g. ``CONFIG 'engine.toml'`` (already quoted).

    Raises
    ------
    ConfigError
        On a syntax error (the parser's message, with line and column), on arrays or
        inline tables nested too deeply for the parser, and on an integer of more than
        Python's 4300 digits.
    """
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        detail = escape_controls(str(exc))[:120]
        raise ConfigError(f"{source}: not valid TOML ({detail})") from None
    except RecursionError:
        raise ConfigError(
            f"{source}: not valid TOML: arrays or inline tables are nested too deeply "
            "for the parser; allowed are a few levels of nesting"
        ) from None
    except ValueError:  # int() refuses an integer of more than 4300 digits
        raise ConfigError(
            f"{source}: not valid TOML: an integer has too many digits; "
            "allowed are integers of at most 4300 digits"
        ) from None


def preset_names() -> list[str]:
    """Names of the presets shipped with the package."""
    folder = resources.files("rotcyl") / "presets"
    return sorted(
        p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml")
    )


def preset_text(name: str) -> str:
    """The TOML text of a shipped preset (with its comments)."""
    names = preset_names()
    if name not in names:
        raise ConfigError(f"preset = {quote(name)} is unknown: allowed are {', '.join(names)}")
    return (resources.files("rotcyl") / "presets" / f"{name}.toml").read_text(encoding="utf-8")
