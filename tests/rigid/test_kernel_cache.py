"""The compiled kernels' cache: private whatever the umask, damage costs a compilation,
and no temporary folder is left behind (``rotcyl.rigid.kernel_cache``).

Each case runs the smallest compiled kernel (the rigid terms, :func:`compiled_terms`) in a
fresh interpreter, as a user's run would, on a cache folder of its own that starts from a
copy of the session's derivation (so no case pays the sympy derivation).
"""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import pytest

CODE = (
    "from rotcyl.rigid.compiled_terms import compiled_terms\n"
    "import numpy as np\n"
    "t = compiled_terms()\n"
    "print(t.path)\n"
    "print(float(t.terms(0.3, np.ones(19), np.zeros(5))[0]))\n"
)


def kernel(
    cache: Path, umask: int = 0o022, tmpdir: Path | None = None, prefix: str = ""
) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "ROTCYL_CACHE_DIR": str(cache)}
    if tmpdir is not None:
        env["TMPDIR"] = str(tmpdir)
    return subprocess.run(
        [sys.executable, "-c", prefix + CODE],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        preexec_fn=lambda: os.umask(umask),
    )


@pytest.fixture()
def cache(tmp_path: Path) -> Path:
    """A cache folder holding the session's rigid derivation, nothing compiled yet."""
    from rotcyl.rigid.numeric import cache_dir, load_derivation

    load_derivation()  # the session's entry exists
    folder = tmp_path / "cache"
    folder.mkdir(mode=0o700)
    for entry in cache_dir().glob("rigid-*.json"):
        shutil.copy2(entry, folder / entry.name)
    return folder


def mode(path: Path) -> int:
    return stat.S_IMODE(os.lstat(path).st_mode)


@pytest.mark.slow
def test_private_under_any_umask_and_damage_costs_a_compilation(cache: Path) -> None:
    """Issues 21 items 21 and 14: under umask 000 the __pycache__ was world-writable; a
    truncated .nbi or a garbage .nbc made every later run fail with UnpicklingError."""
    first = kernel(cache, umask=0o000)
    assert first.returncode == 0, first.stderr[-2000:]
    value = first.stdout.splitlines()[1]
    pycache = cache / "__pycache__"
    assert mode(pycache) == 0o700
    files = sorted(pycache.iterdir())
    assert any(p.suffix == ".nbi" for p in files) and any(p.suffix == ".nbc" for p in files)
    assert all(mode(p) == 0o600 for p in files), {p.name: oct(mode(p)) for p in files}
    index = next(p for p in files if p.suffix == ".nbi")
    data = next(p for p in files if p.suffix == ".nbc" and not p.name.startswith(index.name[:-4]))
    index.write_bytes(index.read_bytes()[:40])  # truncated
    data.write_bytes(os.urandom(3000))  # garbage
    second = kernel(cache)
    assert second.returncode == 0, second.stderr[-2000:]
    assert second.stdout.splitlines()[1] == value  # the same kernel, compiled again
    warned = [ln for ln in second.stderr.splitlines() if ln.strip()]
    assert len(warned) == 2 and all("compiled-kernel cache entry" in ln and "compiling again" in ln for ln in warned)
    third = kernel(cache)
    assert third.returncode == 0 and third.stderr.strip() == "", third.stderr


@pytest.mark.slow
def test_a_pycache_others_could_write_is_cleared(cache: Path) -> None:
    """A planted file in a group- or world-writable __pycache__ is never loaded."""
    assert kernel(cache).returncode == 0
    pycache = cache / "__pycache__"
    os.chmod(pycache, 0o777)
    planted = pycache / "rigid_planted.cpython-311.pyc"
    planted.write_bytes(b"planted")
    again = kernel(cache)
    assert again.returncode == 0, again.stderr[-2000:]
    assert mode(pycache) == 0o700 and not planted.exists()


@pytest.mark.slow
def test_no_temporary_folder_is_left_without_a_cache(cache: Path, tmp_path: Path) -> None:
    """Issue 21 item 22: with a cache it cannot write, each run left a rotcyl-jit-* folder
    in TMPDIR. (A read-only folder cannot be made for root, who runs the CI: the cache's
    __pycache__ is refused in the child instead, the same path of the loader.)"""
    temp = tmp_path / "tmp"
    temp.mkdir()
    refuse = (
        "import rotcyl.rigid.kernel_cache as kc\n"
        "kc.private_pycache = lambda folder: False\n"
    )
    for _ in range(2):
        done = kernel(cache, tmpdir=temp, prefix=refuse)
        assert done.returncode == 0, done.stderr[-2000:]
        assert "rotcyl-jit-" in done.stdout  # it did run from a temporary folder
        assert list(temp.iterdir()) == []
