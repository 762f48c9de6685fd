"""A sweep's designs on a Dask distributed cluster, in chunks, rows back as they finish.

``scheduler="local"`` starts a :class:`distributed.LocalCluster` of ``workers`` processes
(one thread each) for the sweep and closes it after; any other value is the address of a
running scheduler (``tcp://host:port`` or ``tls://host:port``), whose workers must have
rotcyl installed. The address is checked (its form, then that the port answers) before
the sweep writes anything. The designs go out in chunks: :data:`rotcyl.rigid.batch.CHUNK`
designs per task on the batched rigid path, and about four tasks per worker otherwise, so
that a slow design does not hold the others back; chunks are made and submitted as
earlier ones finish (a few per worker in flight), so a sweep of millions of designs never
holds them all. Results are the same as on the local paths: the same functions run the
same designs (:func:`rotcyl.studies.design.sweep.batch_chunk`,
:func:`rotcyl.studies.design.sweep.design_chunk`).

Dask's own loggers are quieted while the cluster runs and shuts down, and a local cluster's
processes ignore Ctrl-C (this process closes them): an interrupted sweep prints rotcyl's
one line, not Dask's warnings about closing workers nor the workers' tracebacks.
"""

from __future__ import annotations

import contextlib
import itertools
import logging
import os
import signal
import socket
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any
from urllib.parse import urlsplit

from rotcyl.config.text import quote
from rotcyl.errors import ConfigError

if TYPE_CHECKING:  # pragma: no cover - checking an address loads none of these
    import numpy as np

    from rotcyl.config.parameters import EngineConfig
    from rotcyl.progress import ProgressFn
    from rotcyl.studies.design.space import DesignSpace

#: Address schemes of a running scheduler rotcyl connects to.
SCHEMES = ("tcp", "tls")
#: Seconds to wait for a scheduler's port to answer before refusing the address [s].
CONNECT_TIMEOUT = 1.0
#: Chunks in flight per worker [-].
IN_FLIGHT = 2
#: The loggers of Dask and of the event loop it runs on.
LOGGERS = ("distributed", "tornado", "asyncio", "bokeh")


def _allowed() -> str:
    return "allowed are 'local' or an address tcp://HOST:PORT (or tls://HOST:PORT)"


def check_scheduler(scheduler: object) -> tuple[str, int] | None:
    """Check a scheduler's address by its form; ``(host, port)``, or None for ``local``.

    Raises
    ------
    ConfigError
        ``scheduler = ... is invalid: allowed are 'local' or an address tcp://HOST:PORT``:
        not a string, another scheme (``inproc://`` names a scheduler inside this very
        process), a malformed host (``tcp://[::1``) or a port outside 1 to 65535.
    """
    if not isinstance(scheduler, str):
        raise ConfigError(f"scheduler = {quote(scheduler)} is invalid: {_allowed()}")
    if scheduler == "local":
        return None
    bad = ConfigError(f"scheduler = {quote(scheduler)} is invalid: {_allowed()}")
    try:
        parts = urlsplit(scheduler)
        host, port = parts.hostname, parts.port
    except ValueError:  # an unclosed IPv6 bracket, a port that is not a number
        raise bad from None
    if parts.scheme not in SCHEMES or not host or port is None or not 1 <= port <= 65535:
        raise bad
    if parts.path not in ("", "/") or parts.query or parts.fragment or parts.username:
        raise bad
    return host, port


def _check_reachable(scheduler: str, host: str, port: int) -> None:
    """Refuse, within :data:`CONNECT_TIMEOUT`, an address whose port does not answer."""
    try:
        with socket.create_connection((host, port), timeout=CONNECT_TIMEOUT):
            pass
    except (OSError, UnicodeError) as exc:  # refused, no route, unknown host, timeout
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else type(exc).__name__
        raise ConfigError(
            f"scheduler = {quote(scheduler)} cannot be reached ({why}): allowed is the "
            "address of a running Dask scheduler, or 'local'"
        ) from None


@contextlib.contextmanager
def quiet_dask() -> Iterator[None]:
    """Dask's loggers at ERROR while the block runs (and its workers' too), restored after."""
    import dask

    loggers = [logging.getLogger(name) for name in LOGGERS]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL)
    quiet = {"distributed": "critical", "distributed.nanny": "critical", "tornado": "critical"}
    try:
        with dask.config.set({"logging": quiet}):  # the worker processes' logging
            yield
    finally:
        for lg, level in zip(loggers, levels, strict=True):
            lg.setLevel(level)


#: The environment a local cluster's processes start with: Dask's loggers at CRITICAL
#: (read by each worker process when it imports distributed).
QUIET_ENVIRONMENT = {
    "DASK_LOGGING__DISTRIBUTED": "critical",
    "DASK_LOGGING__TORNADO": "critical",
}


@contextlib.contextmanager
def _quiet_workers() -> Iterator[None]:
    """Start a local cluster's processes quiet: SIGINT ignored, so they inherit that
    (Python keeps an ignored SIGINT ignored), and their loggers at CRITICAL. Ctrl-C, which
    the terminal sends to every process of the group, then reaches only this process,
    which closes the cluster; the workers print neither a traceback nor a warning."""
    import threading

    saved = {name: os.environ.get(name) for name in QUIET_ENVIRONMENT}
    os.environ.update(QUIET_ENVIRONMENT)
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        yield
    finally:
        if main:
            signal.signal(signal.SIGINT, previous)
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


#: The local scheduler's options: no dashboard, and its HTTP server (Dask starts one for
#: its health routes even without a dashboard, on port 8787 by default, and prints three
#: lines of warning when that port is taken, as by another cluster) on a free port of the
#: loopback interface.
LOCAL_SCHEDULER = {"dashboard_address": "127.0.0.1:0"}


def _client(scheduler: str, workers: int) -> tuple[Any, Any]:
    """A Dask client, and the LocalCluster this sweep started (None for an address)."""
    address = check_scheduler(scheduler)
    from distributed import Client, LocalCluster  # run_on_dask checked the extra

    if address is None:
        with _quiet_workers():
            cluster = LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                scheduler_kwargs=LOCAL_SCHEDULER,
            )
        return Client(cluster), cluster
    _check_reachable(scheduler, *address)
    try:
        return Client(scheduler, timeout="10s"), None
    except (OSError, TimeoutError, ValueError) as exc:
        raise ConfigError(
            f"scheduler = {quote(scheduler)} cannot be reached "
            f"({quote(str(exc).splitlines()[0] if str(exc) else type(exc).__name__)})"
        ) from None


def run_on_dask(
    config: EngineConfig,
    space: DesignSpace,
    metrics: tuple[str, ...],
    run: Any,
    todo: np.ndarray,
    execution: str,
    scheduler: str,
    workers: int,
    progress: ProgressFn | None,
) -> Iterator[tuple[int, list[float], str, str]]:
    """The rows of the designs ``todo`` as they finish."""
    from rotcyl.extras import require

    require("dask")  # the one-line hint when the extra is not installed
    from distributed import as_completed

    from rotcyl.rigid.batch import CHUNK
    from rotcyl.studies.design.sweep import batch_chunk, design_chunk, tasks_of

    with quiet_dask():
        client, cluster = _client(scheduler, workers)
        try:
            count = max(1, len(client.scheduler_info()["workers"]))
            if execution == "batch":
                size = CHUNK
            else:
                size = max(1, len(todo) // (4 * count))

            def submit(part: np.ndarray) -> Any:
                if execution == "batch":
                    indices = part.tolist()
                    return client.submit(
                        batch_chunk, config, space.keys, space.values[indices], metrics,
                        indices, pure=False,
                    )
                tasks = list(tasks_of(config, space, metrics, run, part))
                return client.submit(design_chunk, tasks, pure=False)

            chunks = (todo[lo : lo + size] for lo in range(0, len(todo), size))
            pending = as_completed([submit(p) for p in itertools.islice(chunks, IN_FLIGHT * count)])
            done = 0
            for future in pending:
                rows = future.result()
                done += len(rows)
                yield from rows
                if progress is not None:
                    progress(done / len(todo))
                following = next(chunks, None)
                if following is not None:
                    pending.add(submit(following))
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
