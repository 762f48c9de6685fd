"""The compiled kernels' cache on disk: private, checked, and never a reason a run fails.

A generated kernel module (:func:`rotcyl.rigid.compiled_solve.load_module`) lives in the
derivation cache folder; Python writes its bytecode and numba its machine code (an index
``<module>.<function>-<line>.py<ver>.nbi`` and data files ``... .<n>.nbc``, both pickles)
into that folder's ``__pycache__``. Both are executed, so:

* :func:`private_pycache` makes ``__pycache__`` mode 0700 whatever the umask, and clears
  one that is not trusted (owned by another user, writable by its group or others, a
  link): its entries may have been planted. Files of our kernels are made 0600
  (:func:`seal`).
* :func:`check_numba_cache` reads each compiled function's index and walks its data
  files' pickle opcodes without running them (:mod:`pickletools`); a truncated or
  garbled file is removed with one warning line and the function compiles again: a
  damaged cache costs speed, never a run.
* Without a writable cache folder the module goes to one private temporary folder per
  process (:func:`temporary_folder`), removed when the process exits.
"""

from __future__ import annotations

import atexit
import functools
import os
import pickle
import pickletools
import shutil
import stat
import sys
import tempfile
from pathlib import Path
from types import ModuleType
from typing import Any

#: The bytecode folder Python and numba write beside a module.
PYCACHE = "__pycache__"


def _trusted(info: os.stat_result) -> bool:
    """Ours, a real folder, and never writable by its group or others (an older 0755 one
    is trusted, then made 0700; a 0775 one could hold planted files)."""
    owner = not hasattr(os, "getuid") or info.st_uid == os.getuid()
    return owner and stat.S_ISDIR(info.st_mode) and not info.st_mode & 0o022


def private_pycache(folder: Path) -> bool:
    """Make ``folder/__pycache__`` a private folder (mode 0700) of this user.

    Returns
    -------
    bool
        False when it cannot be made private (the kernels then go to a temporary folder).
    """
    cache = folder / PYCACHE
    try:
        info = os.lstat(cache)
    except FileNotFoundError:
        info = None
    except OSError:
        return False
    try:
        if info is not None and not _trusted(info):
            if stat.S_ISDIR(info.st_mode) and not stat.S_ISLNK(info.st_mode):
                shutil.rmtree(cache)  # entries others could write: none is trusted
            else:
                cache.unlink()
            info = None
        if info is None:
            os.mkdir(cache, 0o700)
        if info is None or stat.S_IMODE(info.st_mode) != 0o700:
            os.chmod(cache, 0o700)  # whatever the umask
    except OSError:
        return False
    return True


def seal(module_path: Path) -> None:
    """Files of the module at ``module_path`` in its ``__pycache__``: mode 0600."""
    cache = module_path.parent / PYCACHE
    try:
        entries = list(os.scandir(cache))
    except OSError:
        return
    for entry in entries:
        if not entry.name.startswith(module_path.stem + "."):
            continue
        try:
            info = entry.stat(follow_symlinks=False)
            if stat.S_ISREG(info.st_mode) and stat.S_IMODE(info.st_mode) != 0o600:
                os.chmod(entry.path, 0o600)
        except OSError:
            pass


def _walk_pickles(data: bytes, count: int) -> None:
    """Walk ``count`` pickles in ``data`` opcode by opcode (nothing is run); raises on a
    truncated or garbled one."""
    at = 0
    for _ in range(count):
        end = None
        for opcode, _arg, pos in pickletools.genops(data[at:]):
            if opcode.name == "STOP":
                end = pos + 1
        if end is None:  # pragma: no cover - genops raises first
            raise ValueError("no STOP opcode")
        at += end


def _damage(cache: Any) -> str | None:
    """Why a numba function cache's index or data is damaged, or None."""
    files = cache._cache_file
    try:
        with open(files._index_path, "rb") as fh:
            raw = fh.read()
    except FileNotFoundError:
        return None
    except OSError as exc:
        return f"cannot be read: {exc.strerror or exc}"
    try:
        _walk_pickles(raw, 2)
        overloads = files._load_index()  # numba's own reader, now known to be whole
        if not isinstance(overloads, dict):
            return "an index that is not a table"
        for name in overloads.values():
            try:
                with open(files._data_path(name), "rb") as fh:
                    _walk_pickles(fh.read(), 1)
            except FileNotFoundError:
                continue  # numba compiles that one again
    except (ValueError, EOFError, pickle.UnpicklingError, IndexError, TypeError) as exc:
        return f"{type(exc).__name__}: {' '.join(str(exc).split())[:80]}"
    return None


def check_numba_cache(module: ModuleType) -> None:
    """Remove the damaged numba cache files of the compiled functions of ``module``.

    Each function's files (its index and data files) are removed when one of them is
    truncated or garbled, with one warning line on stderr; the function then compiles
    again on its first call.
    """
    for value in vars(module).values():
        cache = getattr(value, "_cache", None)
        files = getattr(cache, "_cache_file", None)
        if files is None or not hasattr(files, "_index_path"):
            continue
        why = _damage(cache)
        if why is None:
            continue
        index = Path(files._index_path)
        print(
            f"rotcyl: warning: compiled-kernel cache entry {index} is damaged ({why}); "
            "compiling again",
            file=sys.stderr,
        )
        stem = index.name.removesuffix(".nbi")
        for path in index.parent.glob(f"{stem}.*"):
            if path.name == index.name or path.suffix == ".nbc":
                path.unlink(missing_ok=True)


def _remove(folder: str, owner: int) -> None:
    if os.getpid() == owner:  # not in a forked worker that inherited the hook
        shutil.rmtree(folder, ignore_errors=True)


@functools.cache
def temporary_folder(pid: int) -> Path:
    """This process's private temporary folder for generated kernels (mode 0700),
    removed when the process exits; one per process, however many kernels it loads.

    Parameters
    ----------
    pid : int
        The process id (a forked worker makes its own).
    """
    folder = tempfile.mkdtemp(prefix="rotcyl-jit-")
    atexit.register(_remove, folder, pid)
    return Path(folder)
