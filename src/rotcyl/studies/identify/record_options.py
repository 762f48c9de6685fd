"""A record's options and config overrides: its ``[record]`` table, or ``key=value`` items.

The comment header of a record file may hold a ``[record]`` table in TOML (each line after
its ``#``); it ends at the first comment line that is not TOML or at another table::

    # [record]
    # kind = "coastdown"
    # mass.output2_inertia = 0.05

Dotted keys (``mass.output2_inertia``, or a sub-table ``[record.mass]``) are config
overrides of that record; the others are the options :data:`OPTIONS` and
``sigma_<column>``.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Mapping
from typing import Any

from rotcyl.config.text import quote
from rotcyl.csv_table import CsvTable as Table
from rotcyl.errors import ConfigError

#: Options a record may carry (besides ``sigma_<column>`` and dotted config keys).
OPTIONS = ("kind", "name", "sigma", "speed", "chamber")
_TOML_LINE = re.compile(r"""^\s*(\[[^\]]*\]|[A-Za-z0-9_."'-]+\s*=.*)?\s*$""")


def record_table(table: Table) -> dict[str, Any]:
    """The ``[record]`` table of the comment header (TOML), or {}."""
    lines = [c[1:] if c.startswith(" ") else c for c in table.comments]
    start = next((i for i, ln in enumerate(lines) if ln.strip() == "[record]"), None)
    if start is None:
        return {}
    block = ["[record]"]
    for ln in lines[start + 1 :]:
        if ln.strip().startswith("[") or not _TOML_LINE.match(ln.split("#", 1)[0]):
            break
        block.append(ln)
    try:
        return dict(tomllib.loads("\n".join(block))["record"])
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{table.where}: its [record] table is not TOML: {exc}") from None


def _flatten(data: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(_flatten(value, f"{name}."))
        else:
            out[name] = value
    return out


def split_options(where: str, items: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``(options, overrides)`` of a record's key-value items: dotted keys are overrides."""
    options, overrides = {}, {}
    for key, value in _flatten(items).items():
        if "." in key:
            overrides[key] = value
        elif key in OPTIONS or key.startswith("sigma_"):
            options[key] = value
        else:
            raise ConfigError(
                f"{where}: record option {quote(key)} is unknown: allowed are "
                f"{', '.join(OPTIONS)}, sigma_<column> and config keys section.key"
            )
    return options, overrides
