"""One process at a time builds a cache entry: an advisory lock beside it.

Two processes that miss the same derivation-cache entry (two test workers, two commands
started together) would both derive it with sympy, or both compile the same generated
module with numba. :func:`cache_lock` holds an exclusive ``flock`` on
``<cache folder>/<name>.lock`` while a block builds the entry: the second process waits,
then finds the entry built and only reads it. Where the folder cannot be written, or the
platform has no ``fcntl``, the block runs unlocked (it costs speed, never correctness:
each entry is still written atomically).
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator


@contextlib.contextmanager
def cache_lock(name: str) -> Iterator[None]:
    """Hold the lock ``name`` of the derivation cache folder while the block runs."""
    from rotcyl.rigid.numeric import _prepare_folder, cache_dir

    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    folder = cache_dir()
    fd = -1
    if _prepare_folder(folder):
        try:
            fd = os.open(folder / f"{name}.lock", os.O_RDWR | os.O_CREAT, 0o600)
        except OSError:
            fd = -1
    if fd < 0:
        yield
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # releases the lock
