"""Matplotlib's config folder, made writable before Matplotlib is imported.

Where the default folders cannot be written (a read-only HOME), Matplotlib makes a
temporary folder on every import and warns about it on stderr; :func:`matplotlib_config_dir`
points ``MPLCONFIGDIR`` at a private folder instead. Called by the command line before any
command runs and by :mod:`rotcyl.output.plotting` before it imports Matplotlib.
"""

from __future__ import annotations

import os
import stat
import sys
import tempfile
from pathlib import Path


def _writable_folder(folder: Path) -> bool:
    """Whether ``folder`` exists or can be made, and can be written (Matplotlib's test)."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return False
    return folder.is_dir() and os.access(folder, os.W_OK)


def _private_folder() -> str:
    """A folder of this user's own for Matplotlib: ``<tmp>/rotcyl-matplotlib-<uid>``.

    Reused from run to run (Matplotlib keeps its font cache there), if it is a real
    folder owned by this user and closed to others; else a fresh ``mkdtemp`` folder.
    """
    getuid = getattr(os, "getuid", None)
    if getuid is not None:
        folder = Path(tempfile.gettempdir()) / f"rotcyl-matplotlib-{getuid()}"
        try:
            folder.mkdir(mode=0o700, exist_ok=True)
            info = folder.lstat()
            if (
                stat.S_ISDIR(info.st_mode)
                and info.st_uid == getuid()
                and not info.st_mode & 0o077
                and os.access(folder, os.W_OK)
            ):
                return str(folder)
        except OSError:
            pass
    return tempfile.mkdtemp(prefix="rotcyl-matplotlib-")


def matplotlib_config_dir() -> str | None:
    """Point ``MPLCONFIGDIR`` at a private folder when Matplotlib's default is not writable.

    Matplotlib keeps its configuration and font cache in ``$XDG_CONFIG_HOME/matplotlib``
    and ``$XDG_CACHE_HOME/matplotlib`` (default ``~/.config``, ``~/.cache``; elsewhere
    than Linux ``~/.matplotlib``) unless ``MPLCONFIGDIR`` is set. Where these cannot be
    written it makes a temporary folder on every import and warns about it on stderr.
    Called before this module imports Matplotlib; it changes nothing when
    ``MPLCONFIGDIR`` is set, Matplotlib is already imported, or the defaults are writable.

    Returns
    -------
    str or None
        The folder ``MPLCONFIGDIR`` was set to, or None when it was left alone.
    """
    if os.environ.get("MPLCONFIGDIR") or "matplotlib" in sys.modules:
        return None
    try:
        home = Path.home()
    except (RuntimeError, KeyError):  # no HOME and no password entry
        home = None
    if sys.platform.startswith(("linux", "freebsd")):
        bases = [
            os.environ.get("XDG_CONFIG_HOME") or (home and home / ".config"),
            os.environ.get("XDG_CACHE_HOME") or (home and home / ".cache"),
        ]
        folders = [Path(base) / "matplotlib" if base else None for base in bases]
    else:
        folders = [home / ".matplotlib" if home else None]
    if all(f is not None and _writable_folder(f) for f in folders):
        return None
    try:
        folder = _private_folder()
    except OSError:  # no writable temporary folder either: leave it to Matplotlib
        return None
    os.environ["MPLCONFIGDIR"] = folder
    return folder
