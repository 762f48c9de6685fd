"""Every error rotcyl raises on purpose, in one place (all exported from :mod:`rotcyl`).

A user error is one line that names the key or argument and what is allowed:

* :class:`ConfigError` (a ``ValueError``): a configuration or argument the library cannot
  honour; the command line exits with code 2;
* :class:`OutputError` (an ``OSError``): an output folder or file that cannot be written;
  exit code 2;
* :class:`MissingExtraError` (a :class:`ConfigError` and an ``ImportError``): a feature
  whose optional dependency is not installed, with the ``pip install`` that brings it;
  exit code 2.

A failure of the numerics is never returned as a result:

* :class:`SolverError` (a ``RuntimeError``): the time integration failed;
  :class:`StallError` is the one where the drive cannot carry the load at any speed;
* :class:`MbsSolverError`: the multibody solve failed;
* :class:`FrictionNotConverged`: the implicit friction equation did not converge;
* :class:`CacheEntryError`: a derivation cache entry that cannot be used (rebuilt once).
"""

from __future__ import annotations

#: Longest message a ConfigError keeps [characters]; a backstop, messages are far shorter.
MESSAGE_LIMIT = 1000


def escape_controls(text: str) -> str:
    """``text`` with every non-printable character written as its escape (``\\n``, ``\\x1b``).

    Parameters
    ----------
    text : str
        Any text.

    Returns
    -------
    str
        The text on one line; printable characters (and the space) are kept as they are.
    """
    if text.isprintable():
        return text
    return "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in text)


class ConfigError(ValueError):
    """A user error in a configuration: one line, naming the key and what is allowed.

    The message is kept on one line: control characters are escaped and a message over
    :data:`MESSAGE_LIMIT` characters is cut (the builders of messages quote user text with
    :func:`quote`, so this is a backstop).
    """

    def __init__(self, message: str) -> None:
        text = escape_controls(str(message))
        if len(text) > MESSAGE_LIMIT:
            text = text[: MESSAGE_LIMIT - 1] + "…"
        super().__init__(text)


class MissingExtraError(ConfigError, ImportError):
    """A feature needs an optional dependency that is not installed (one line with the fix).

    Attributes
    ----------
    extra : str
        The extra of ``rotcyl`` that brings it (``"mbs"`` for ``pip install 'rotcyl[mbs]'``).
    """

    def __init__(self, message: str, extra: str = "") -> None:
        super().__init__(message)
        self.extra = extra


class OutputError(OSError):
    """An output folder or file that cannot be written (a user error, exit code 2)."""


class SolverError(RuntimeError):
    """The time integration failed; never returned as a result."""


class StallError(SolverError):
    """The drive cannot carry the load even at low speed: no running speed exists."""


class MbsSolverError(RuntimeError):
    """The multibody solve failed; never returned as a result.

    ``peak_speed`` is the largest block speed [rad/s] among the samples recorded before the
    failure (0 when none were), which lets :func:`simulate_mbs` refine a default step.
    """

    peak_speed: float = 0.0


class CacheEntryError(ValueError):
    """A derivation cache entry that cannot be used; the message says why (one line)."""


class FrictionNotConverged(RuntimeError):
    """The implicit friction equation did not converge (friction near self-locking)."""


__all__ = [
    "CacheEntryError",
    "ConfigError",
    "FrictionNotConverged",
    "MbsSolverError",
    "MissingExtraError",
    "OutputError",
    "SolverError",
    "StallError",
    "escape_controls",
]
