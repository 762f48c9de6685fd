"""Config input text: bounded reading, TOML parsing, and user text shown in one-line errors.

Everything a user types (a config file, a ``--set`` item, a key, a value) may be large or
hold control characters. This module is the one place that turns such input into text:

* :func:`read_config_text` reads a regular file of at most :data:`MAX_CONFIG_BYTES`
  (1 MiB) and decodes it as UTF-8, naming the line and column of a bad byte;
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
    label = config_label(path)
    limit = f"allowed is a regular TOML file of at most {MAX_CONFIG_BYTES} bytes (1 MiB)"
    # O_NONBLOCK: opening a named pipe must not wait for a writer; it has no effect on files
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise ConfigError(f"{label} cannot be read: {exc.strerror or type(exc).__name__}") from None
    except ValueError:  # a NUL character in the path
        raise ConfigError(f"{label} cannot be read: the path holds a NUL character") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise ConfigError(f"{label} is {_file_kind(info.st_mode)}: {limit}")
        if info.st_size > MAX_CONFIG_BYTES:
            raise ConfigError(f"{label} has {info.st_size} bytes: {limit}")
        chunks = []
        size = 0
        while size <= MAX_CONFIG_BYTES:
            chunk = os.read(fd, MAX_CONFIG_BYTES + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as exc:
        raise ConfigError(f"{label} cannot be read: {exc.strerror or type(exc).__name__}") from None
    finally:
        os.close(fd)
    data = b"".join(chunks)
    if len(data) > MAX_CONFIG_BYTES:
        raise ConfigError(f"{label} has more than {MAX_CONFIG_BYTES} bytes: {limit}")
    return decode_utf8(data, label)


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
