"""The generated air module (rotcyl.coupled.air_module): no stale machine code from numba's cache.

numba's cache watches only the file of a cached function. The generated module holds the
rigid derivation's source and the air kernel's digest, so a changed derivation (or air
kernel) rewrites the file and numba compiles again; an unchanged one loads from the cache
in a new process. Checked with fresh interpreters on a private cache folder: the cached
machine code of one derivation must not answer for another under the same file name.
"""

from __future__ import annotations

import copy
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rotcyl.coupled.air_module import air_module_text, kernel_digest
from rotcyl.rigid.numeric import cache_dir, derivation_key, load_derivation

#: A fresh interpreter: the generated module under a fixed key, J at 0.3 rad, and whether
#: numba loaded ``rig`` from its cache (hits) or compiled it (misses).
SCRIPT = """
import json, sys
import numpy as np
from rotcyl.coupled.air_module import air_module
from rotcyl.rigid.numeric import load_derivation
from rotcyl.rigid.compiled_terms import parameters, unbalance_vector
import rotcyl

data = load_derivation()
if sys.argv[1] == "changed":
    code = data["code"]["terms"]
    code["source"] = code["source"].replace("return (", "return (1.0 + ", 1)
module = air_module(data, key="stale-test")
cfg = rotcyl.preset("shop-air")
j = float(module.rig(0.3, parameters(cfg), unbalance_vector(cfg))[0])
stats = module.rig.stats
print(json.dumps({"J": j, "hits": sum(stats.cache_hits.values()),
                  "misses": sum(stats.cache_misses.values())}))
"""


def _changed(data: dict[str, object]) -> dict[str, object]:
    """``data`` with 1 kg m^2 added to J in the derived source."""
    out = copy.deepcopy(data)
    code = out["code"]["terms"]  # type: ignore[index]
    assert code["source"].count("return (") == 1
    code["source"] = code["source"].replace("return (", "return (1.0 + ", 1)
    return out


def test_text_follows_the_derivation_and_the_kernel() -> None:
    """A changed derivation or air-kernel digest gives a different module text."""
    data = load_derivation()
    base = air_module_text(data)
    assert base == air_module_text(data, kernel_digest())
    assert kernel_digest() in base
    assert air_module_text(_changed(data)) != base
    assert air_module_text(data, "0" * 64) != base


def _run(folder: Path, which: str) -> dict[str, float]:
    env = dict(os.environ, ROTCYL_CACHE_DIR=str(folder))
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT, which],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_changed_derivation_compiles_again(tmp_path: Path) -> None:
    """Same file name, new derivation: numba compiles it (J moves by 1), no stale code.

    Then the same derivation in another process loads from numba's cache (a hit, same J).
    """
    folder = tmp_path / "cache"
    folder.mkdir(mode=0o700)
    name = f"rigid-{derivation_key()}.json"
    load_derivation()  # the JSON entry, copied so the children need not derive again
    shutil.copy(cache_dir() / name, folder / name)
    first = _run(folder, "plain")
    assert first["misses"] >= 1 and first["hits"] == 0
    again = _run(folder, "plain")
    assert again["hits"] >= 1 and again["misses"] == 0 and again["J"] == first["J"]
    changed = _run(folder, "changed")
    assert changed["misses"] >= 1 and changed["hits"] == 0
    np.testing.assert_allclose(changed["J"] - first["J"], 1.0, rtol=1e-12)
    back = _run(folder, "plain")
    assert back["misses"] >= 1 and back["J"] == first["J"]
