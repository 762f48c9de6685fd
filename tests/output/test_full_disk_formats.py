"""Every time-series format of ``rotcyl simulate --format`` on a disk that fills up.

The file-size limit (``RLIMIT_FSIZE``, as ``prlimit --fsize``) makes each write past 60 kB
fail with EFBIG, as a full disk does with ENOSPC: the command must say so in one line with
exit code 2, print no traceback (HDF5 printed several from its finalisers and the process
crashed at exit), and leave nothing behind. Each case is its own process (the limit is a
process's); a 1 s run writes about 300 kB of time series.
"""

from __future__ import annotations

import resource
import subprocess
import sys
from pathlib import Path

import pytest

from rotcyl.output.formats import FORMATS

LIMIT_BYTES = 60_000


def _limited() -> None:  # pragma: no cover - runs in the child
    resource.setrlimit(resource.RLIMIT_FSIZE, (LIMIT_BYTES, LIMIT_BYTES))


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.slow
def test_a_full_disk_is_one_line_for_every_format(fmt: str, tmp_path: Path) -> None:
    if fmt == "parquet":
        pytest.importorskip("pyarrow")
    if fmt == "netcdf":
        pytest.importorskip("xarray")
    argv = [sys.executable, "-m", "rotcyl.cli", "simulate", "paper", "--set", "simulation.t_end=1.0",
            "--format", fmt, "--out", str(tmp_path / "run"), "--no-figures", "--no-progress"]
    done = subprocess.run(argv, capture_output=True, text=True, preexec_fn=_limited, timeout=300)
    assert done.returncode == 2, (done.returncode, done.stderr[-2000:])
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr[-2000:]
    assert lines[0].startswith("rotcyl: error: --out") and "too large" in lines[0].lower(), lines
    assert list(tmp_path.iterdir()) == []
