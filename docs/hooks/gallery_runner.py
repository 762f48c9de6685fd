"""Run the gallery scripts for the site build: each in a fork of one warm process.

``python gallery_runner.py`` reads a JSON list of tasks on standard input, each
``{"script": path, "out": folder, "log": folder}``, and writes a JSON list of results
``{"script", "code", "stdout", "stderr"}`` in the same order on standard output.

The process imports what every script imports (rotcyl, numpy, scipy, Matplotlib with
Agg) once, then runs each script as ``__main__`` in a child forked from it: the script
starts in its output folder with ``ROTCYL_GALLERY_OUT`` and ``ROTCYL_QUICKSTART_OUT``
set, as it would from a shell, in a process of its own (nothing it changes reaches the
next script), without paying the 1.6 s of imports again. :data:`PARALLEL` scripts run at
a time; one that runs longer than its timeout is killed and reported as failed. Where
``os.fork`` is missing, each script is a new interpreter instead.
"""

from __future__ import annotations

import json
import os
import runpy
import signal
import subprocess
import sys
import time
import traceback
from pathlib import Path

#: Scripts run at a time [-].
PARALLEL = max(1, min(2, os.cpu_count() or 1))


def _preload() -> None:
    """Import what the scripts share (before any fork)."""
    os.environ["MPLBACKEND"] = "Agg"
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401
    import numpy  # noqa: F401
    import scipy.integrate  # noqa: F401
    import scipy.optimize  # noqa: F401

    import rotcyl
    import rotcyl.api.runs  # noqa: F401
    import rotcyl.output.plotting  # noqa: F401

    rotcyl.preset("paper")


def _child(task: dict[str, str]) -> None:
    """In the forked child: run the script as ``__main__``; never returns."""
    code = 1
    try:
        out, log = Path(task["out"]), Path(task["log"])
        for fd, name in ((1, "stdout"), (2, "stderr")):
            handle = os.open(log / name, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
            os.dup2(handle, fd)
            os.close(handle)
        sys.stdout = open(1, "w", encoding="utf-8", closefd=False)  # noqa: SIM115
        sys.stderr = open(2, "w", encoding="utf-8", closefd=False)  # noqa: SIM115
        os.chdir(out)
        os.environ["ROTCYL_GALLERY_OUT"] = str(out)
        os.environ["ROTCYL_QUICKSTART_OUT"] = str(out)
        sys.argv = [task["script"]]
        sys.path[0] = str(Path(task["script"]).parent)
        runpy.run_path(task["script"], run_name="__main__")
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        if exc.code not in (None, 0) and not isinstance(exc.code, int):
            print(exc.code, file=sys.stderr)
    except BaseException:  # noqa: BLE001 - reported to the site build
        traceback.print_exc()
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)


def _subprocess(task: dict[str, str], timeout: float) -> int:
    """Without fork: the script in a new interpreter."""
    env = {**os.environ, "MPLBACKEND": "Agg", "ROTCYL_GALLERY_OUT": task["out"],
           "ROTCYL_QUICKSTART_OUT": task["out"]}
    log = Path(task["log"])
    with open(log / "stdout", "w") as stdout, open(log / "stderr", "w") as stderr:
        try:
            return subprocess.run([sys.executable, task["script"]], cwd=task["out"], env=env,
                                  stdout=stdout, stderr=stderr, timeout=timeout,
                                  check=False).returncode
        except subprocess.TimeoutExpired:
            return -1


def run_all(tasks: list[dict[str, str]], timeout: float) -> list[dict[str, object]]:
    """Every task's ``{"script", "code", "stdout", "stderr"}`` (module docstring)."""
    codes: dict[int, int] = {}
    if hasattr(os, "fork"):
        _preload()
        waiting = list(range(len(tasks)))
        running: dict[int, tuple[int, float]] = {}  # pid: (task, start)
        while waiting or running:
            while waiting and len(running) < PARALLEL:
                i = waiting.pop(0)
                pid = os.fork()
                if pid == 0:
                    _child(tasks[i])
                running[pid] = (i, time.monotonic())
            pid, status = os.waitpid(-1, os.WNOHANG)
            if pid == 0:
                for other, (_, start) in running.items():
                    if time.monotonic() - start > timeout:
                        os.kill(other, signal.SIGKILL)
                time.sleep(0.02)
                continue
            i, _ = running.pop(pid)
            codes[i] = os.waitstatus_to_exitcode(status)
    else:  # pragma: no cover - not a Unix
        codes = {i: _subprocess(task, timeout) for i, task in enumerate(tasks)}
    results = []
    for i, task in enumerate(tasks):
        log = Path(task["log"])
        results.append({
            "script": task["script"],
            "code": codes[i],
            "stdout": (log / "stdout").read_text(encoding="utf-8", errors="replace"),
            "stderr": (log / "stderr").read_text(encoding="utf-8", errors="replace"),
        })
    return results


if __name__ == "__main__":
    request = json.loads(sys.stdin.read())
    answer = run_all(request["tasks"], float(request["timeout"]))
    sys.stdout.write(json.dumps(answer))
