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
for name in names:
    main(["simulate", name, "--set", "simulation.t_end={t_end}", "--out", f"{{out}}/{{name}}",
          "--no-figures", "--no-progress"])
"""


def warm(chains: tuple[tuple[str, ...], ...] = CHAINS) -> float:
    """Run the warm-up chains in parallel processes and wait for them.

    The processes inherit the environment (``ROTCYL_CACHE_DIR`` set by the conftest); their
    output folders are in a temporary folder removed afterwards, and their exit codes and
    messages are ignored: a preset that fails here fails in its own tests.

    Returns
    -------
    float
        The wall time [s].
    """
    start = time.perf_counter()
    script = _SCRIPT.format(t_end=T_END)
    with tempfile.TemporaryDirectory(prefix="rotcyl-warmup-") as out:
        processes = [
            subprocess.Popen(
                [sys.executable, "-c", script, out, *chain],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=dict(os.environ),
                cwd=Path(out),
            )
            for chain in chains
        ]
        for process in processes:
            process.wait()
    return time.perf_counter() - start
