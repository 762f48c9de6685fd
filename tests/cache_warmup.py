"""Fill the session's caches once, before the test workers start.

A clean clone has no derivation cache and no compiled kernels: the first test of each
worker that runs a preset pays its sympy derivation and its numba compiles, 20 to 50 s a
kernel family on this project's machine. The two workers start at the same time and need
the same families, so each compiled them (both wrote the same cache files): in a clean
clone the suite spent about 310 s of test time on compiles, twice the work.

:func:`warm` runs one short ``rotcyl simulate`` of the presets whose kernels most tests
use, :data:`CHAINS` of them in parallel processes (one per core), before the workers
start: every family is compiled once, and a family two chains share waits on the
derivation cache's lock instead of being derived twice. With warm caches it costs about
2 s. The cold paths themselves stay tested: tests/rigid/test_cache.py, test_kernel_cache.py
and the other cache tests use caches of their own.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: The presets each process runs in turn (balanced by their cold compile times: the
#: rigid, elastic and engine kernels against the engine with its tank, about 70 s and
#: 50 s; the derivation they share is done once, under its lock).
CHAINS: tuple[tuple[str, ...], ...] = (("paper", "steel", "shop-air"), ("pneumobil",))
#: Simulated time of each warm-up run [s]: a few steps, the summary and the CSV written.
T_END = 0.05

_SCRIPT = """
import sys
from rotcyl.cli.main import main
out, *names = sys.argv[1:]
failed = [name for name in names if main([
    "simulate", name, "--set", "simulation.t_end={t_end}", "--out", f"{{out}}/run-{{name}}",
    "--no-figures", "--no-progress"])]
sys.exit(f"warm-up runs failed: {{failed}}" if failed else 0)
"""


def warm(chains: tuple[tuple[str, ...], ...] = CHAINS) -> tuple[float, list[str]]:
    """Run the warm-up chains in parallel processes and wait for them.

    The processes inherit the environment (``ROTCYL_CACHE_DIR`` set by the conftest); their
    output folders are in a temporary folder removed afterwards. A failed run does not stop
    the suite (the preset's own tests then fail with their message); its message is
    returned for the session's header.

    Returns
    -------
    seconds : float
        The wall time [s].
    problems : list of str
        The last line of the error output of each chain that failed.
    """
    start = time.perf_counter()
    script = _SCRIPT.format(t_end=T_END)
    with tempfile.TemporaryDirectory(prefix="rotcyl-warmup-") as out:
        logs = [Path(out, f"chain-{k}.err") for k in range(len(chains))]
        processes = []
        for chain, log in zip(chains, logs, strict=True):
            with log.open("w") as err:  # a file, not a pipe: no chain waits on a full pipe
                processes.append(subprocess.Popen(
                    [sys.executable, "-c", script, out, *chain],
                    stdout=subprocess.DEVNULL, stderr=err, env=dict(os.environ),
                ))
        for process in processes:
            process.wait()
        problems = [
            (log.read_text().strip().splitlines() or [f"exit code {process.returncode}"])[-1]
            for process, log in zip(processes, logs, strict=True)
            if process.returncode != 0
        ]
    return time.perf_counter() - start, problems
