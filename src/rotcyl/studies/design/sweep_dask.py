"""A sweep's designs on a Dask distributed cluster, in chunks, rows back as they finish.

``scheduler="local"`` starts a :class:`distributed.LocalCluster` of ``workers`` processes
(one thread each) for the sweep and closes it after; any other value is the address of a
running scheduler (``tcp://host:port``), whose workers must have rotcyl installed. The
designs go out in chunks: :data:`rotcyl.rigid.batch.CHUNK` designs per task on the
batched rigid path, and about four tasks per worker otherwise, so that a slow design does
not hold the others back. Results are the same as on the local paths: the same functions
run the same designs (:func:`rotcyl.studies.design.sweep.batch_chunk`,
:func:`rotcyl.studies.design.sweep.design_chunk`).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any

from rotcyl.config.parameters import EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.progress import ProgressFn
from rotcyl.rigid.batch import CHUNK
from rotcyl.studies.design.space import DesignSpace


def _client(scheduler: str, workers: int) -> tuple[Any, Any]:
    """A Dask client, and the LocalCluster this sweep started (None for an address)."""
    from distributed import Client, LocalCluster  # run_on_dask checked the extra
    if scheduler == "local":
        cluster = LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        )
        return Client(cluster), cluster
    if not scheduler.startswith(("tcp://", "tls://", "inproc://", "ucx://")):
        raise ConfigError(
            f"scheduler {scheduler!r} is invalid: allowed are 'local' or an address tcp://HOST:PORT"
        )
    try:
        return Client(scheduler, timeout="10s"), None
    except (OSError, TimeoutError) as exc:
        raise ConfigError(f"scheduler {scheduler!r} cannot be reached ({exc})") from None


def run_on_dask(
    config: EngineConfig,
    space: DesignSpace,
    metrics: tuple[str, ...],
    tasks: Sequence[tuple[Any, ...]],
    execution: str,
    scheduler: str,
    workers: int,
    progress: ProgressFn | None,
) -> Iterator[tuple[int, list[float], str, str]]:
    """The rows of ``tasks`` (``(config, design, metrics, run, index)``) as they finish."""
    from rotcyl.extras import require

    require("dask")  # the one-line hint when the extra is not installed
    from distributed import as_completed

    from rotcyl.studies.design.sweep import batch_chunk, design_chunk

    client, cluster = _client(scheduler, workers)
    try:
        if execution == "batch":
            indices = [t[-1] for t in tasks]
            futures = [
                client.submit(
                    batch_chunk,
                    config,
                    space.keys,
                    space.values[indices[lo : lo + CHUNK]],
                    metrics,
                    indices[lo : lo + CHUNK],
                    pure=False,
                )
                for lo in range(0, len(indices), CHUNK)
            ]
        else:
            size = max(1, len(tasks) // (4 * max(1, len(client.scheduler_info()["workers"]))))
            futures = [
                client.submit(design_chunk, list(tasks[lo : lo + size]), pure=False)
                for lo in range(0, len(tasks), size)
            ]
        done = 0
        for future in as_completed(futures):
            rows = future.result()
            done += len(rows)
            yield from rows
            if progress is not None:
                progress(done / len(tasks))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
