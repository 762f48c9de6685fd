"""Two processes missing one cache entry: one builds it, the other waits and reads it.

Oracle: a count of the generator's calls, kept in a file each call appends to; two
forked processes ask for the same entry at once, through the public ``cached_json``.
"""

from __future__ import annotations

import multiprocessing
import os
import time
from pathlib import Path

import pytest

from rotcyl.rigid.numeric import cached_json


def _ask(folder: str, calls: str, results: str) -> None:
    os.environ["ROTCYL_CACHE_DIR"] = folder

    def generate() -> dict[str, object]:
        with open(calls, "a", encoding="utf-8") as fh:
            fh.write("x")
        time.sleep(0.5)  # long enough for the other process to miss the entry too
        return {"value": 42}

    payload = cached_json(Path(folder) / "entry.json", generate, model="test", key="k",
                          validate=lambda p: None)
    with open(results, "a", encoding="utf-8") as fh:
        fh.write(f"{payload['value']}\n")


@pytest.mark.skipif("fork" not in multiprocessing.get_all_start_methods(), reason="needs fork")
def test_two_processes_derive_an_entry_once(tmp_path: Path) -> None:
    folder = tmp_path / "cache"
    calls, results = tmp_path / "calls", tmp_path / "results"
    context = multiprocessing.get_context("fork")
    workers = [context.Process(target=_ask, args=(str(folder), str(calls), str(results)))
               for _ in range(2)]
    for w in workers:
        w.start()
    for w in workers:
        w.join(60)
        assert w.exitcode == 0
    assert calls.read_text() == "x"  # generated once
    assert results.read_text().split() == ["42", "42"]  # both got it
