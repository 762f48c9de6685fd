"""The derivation cache: damaged entries are rebuilt once, with one warning; an unsafe
cache folder is refused (issue 9).

Cold rigid derivations cost seconds, so the good entries are derived once per module (in
the session cache of ``conftest.py``) and every defect case rebuilds through a stand-in
generator that returns a copy of them; one test rebuilds with the real sympy derivation.
"""

from __future__ import annotations

import copy
import json
import os
import stat
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

import rotcyl.elastic.numeric as elastic_numeric
import rotcyl.rigid.numeric as numeric
from rotcyl.config.parameters import preset_config
from rotcyl.elastic.numeric import ElasticModel
from rotcyl.errors import ConfigError
from rotcyl.rigid.numeric import RigidModel

#: Block angles at which the rebuilt models are compared with the good ones [rad].
PHI = np.linspace(-3.0, 3.0, 13)


@pytest.fixture(scope="module")
def good_rigid() -> dict[str, object]:
    """A good rigid payload (from the session cache, derived there once if cold)."""
    return numeric.load_derivation()


@pytest.fixture(scope="module")
def good_elastic() -> dict[str, object]:
    """A good elastic payload of the rod-only variant."""
    return elastic_numeric.load_derivation(("rod",))


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A private, not yet existing cache folder for one test."""
    folder = tmp_path / "cache"
    monkeypatch.setenv("ROTCYL_CACHE_DIR", str(folder))
    return folder


class Counter:
    """Stand-in generator: a copy of a good payload, counting its calls."""

    def __init__(self, payload: dict[str, object]) -> None:
        self.payload = payload
        self.calls = 0

    def __call__(self, *args: object) -> dict[str, object]:
        self.calls += 1
        return copy.deepcopy(self.payload)


def entry(payload: dict[str, object], model: str, key: str) -> dict[str, object]:
    """A valid cache entry (as written by the cache) of ``payload``."""
    return {
        "format": numeric.CACHE_FORMAT,
        "model": model,
        "key": key,
        "checksum": numeric.payload_checksum(payload),
        **copy.deepcopy(payload),
    }


def resign(doc: dict[str, object]) -> dict[str, object]:
    """``doc`` with its checksum recomputed: a consistent entry of a wrong shape."""
    payload = {k: v for k, v in doc.items() if k not in numeric.ENVELOPE}
    return {**doc, "checksum": numeric.payload_checksum(payload)}


def rigid_path() -> Path:
    return numeric.cache_dir() / f"rigid-{numeric.derivation_key()}.json"


def warnings_of(err: str) -> list[str]:
    return [line for line in err.splitlines() if line.startswith("rotcyl: warning:")]


def rigid_j(derivation: dict[str, object]) -> np.ndarray:
    return RigidModel(preset_config("paper"), derivation=derivation).terms(PHI).J


def _drop(doc: dict, name: str) -> dict:
    return {k: v for k, v in doc.items() if k != name}


def _broken_code(doc: dict) -> dict:
    doc = copy.deepcopy(doc)
    doc["code"]["terms"]["source"] = "def _lambdifygenerated(phi,\n    return phi\n"
    return resign(doc)


def _renamed_function(doc: dict) -> dict:
    doc = copy.deepcopy(doc)
    doc["code"]["acceleration"]["function"] = "no_such_function"
    return resign(doc)


def _invalid_utf8(text: str) -> bytes:
    raw = text.encode()
    i = raw.index(b'"source"')
    return raw[:i] + b"\xff\xfe" + raw[i:]


def _elastic_file(good_elastic: dict) -> bytes:
    """The elastic rod entry, as the cache writes it, copied under the rigid name."""
    model = "elastic-rod"
    return json.dumps(entry(good_elastic, model, elastic_numeric.derivation_key())).encode()


def _elastic_relabelled(good_elastic: dict) -> bytes:
    """An elastic payload with a forged rigid envelope (consistent checksum)."""
    return json.dumps(entry(good_elastic, "rigid", numeric.derivation_key())).encode()


#: Defect name -> (bytes of the damaged file from the good entry text and dict, or from
#: the elastic payload) and a word the warning must contain.
RIGID_DEFECTS: dict[str, tuple[Callable[..., bytes], str]] = {
    "empty object": (lambda text, doc, el: b"{}", "no field"),
    "empty array": (lambda text, doc, el: b"[]", "array"),
    "null": (lambda text, doc, el: b"null", "null"),
    "number": (lambda text, doc, el: b"3", "number"),
    "missing text field": (
        lambda text, doc, el: json.dumps(resign(_drop(doc, "latex"))).encode(),
        "latex",
    ),
    "missing code entry": (
        lambda text, doc, el: json.dumps(
            resign({**doc, "code": {"terms": doc["code"]["terms"]}})
        ).encode(),
        "acceleration",
    ),
    "missing checksum": (
        lambda text, doc, el: json.dumps(_drop(doc, "checksum")).encode(),
        "checksum",
    ),
    "old layout": (
        lambda text, doc, el: json.dumps(
            {k: v for k, v in doc.items() if k not in numeric.ENVELOPE}
        ).encode(),
        "no field",
    ),
    "code does not compile": (
        lambda text, doc, el: json.dumps(_broken_code(doc)).encode(),
        "does not compile",
    ),
    "function not defined": (
        lambda text, doc, el: json.dumps(_renamed_function(doc)).encode(),
        "no_such_function",
    ),
    "invalid utf-8": (lambda text, doc, el: _invalid_utf8(text), "UTF-8"),
    "elastic entry": (lambda text, doc, el: _elastic_file(el), "elastic-rod"),
    "elastic payload relabelled": (lambda text, doc, el: _elastic_relabelled(el), "parameters"),
    "wrong checksum": (
        lambda text, doc, el: json.dumps({**doc, "checksum": "0" * 64}).encode(),
        "checksum",
    ),
    "wrong key": (lambda text, doc, el: json.dumps({**doc, "key": "0" * 20}).encode(), "key"),
    "wrong format": (lambda text, doc, el: json.dumps({**doc, "format": 1}).encode(), "format"),
    "truncated": (lambda text, doc, el: text.encode()[: len(text) // 2], "not JSON"),
    "empty file": (lambda text, doc, el: b"", "not JSON"),
}


@pytest.mark.parametrize("defect", list(RIGID_DEFECTS))
def test_damaged_rigid_entry_is_rebuilt_once(
    defect, cache, good_rigid, good_elastic, monkeypatch, capsys
):
    make, why = RIGID_DEFECTS[defect]
    doc = entry(good_rigid, "rigid", numeric.derivation_key())
    path = rigid_path()
    cache.mkdir(mode=0o700)
    path.write_bytes(make(json.dumps(doc), doc, good_elastic))
    generate = Counter(good_rigid)
    monkeypatch.setattr(numeric, "_generate", generate)

    data = numeric.load_derivation()

    warned = warnings_of(capsys.readouterr().err)
    assert len(warned) == 1, warned
    assert str(path) in warned[0] and "damaged" in warned[0] and warned[0].endswith("rebuilding")
    assert why in warned[0]
    assert generate.calls == 1
    np.testing.assert_array_equal(rigid_j(data), rigid_j(good_rigid))
    # the rewritten entry is valid: the next load is a silent hit
    again = numeric.load_derivation()
    assert generate.calls == 1 and capsys.readouterr().err == ""
    assert again == good_rigid
    assert json.loads(path.read_bytes()) == doc


@pytest.mark.slow
def test_real_rebuild_matches_the_good_derivation(cache, good_rigid, capsys):
    """One rebuild through sympy (seconds): a `{}` entry is replaced by a fresh derivation
    whose J equals the good one (the same generated code, so to rounding)."""
    cache.mkdir(mode=0o700)
    rigid_path().write_text("{}")
    data = numeric.load_derivation()
    assert len(warnings_of(capsys.readouterr().err)) == 1
    np.testing.assert_allclose(rigid_j(data), rigid_j(good_rigid), rtol=1e-14, atol=0)
    assert numeric.load_derivation() == data
    assert capsys.readouterr().err == ""


def test_cli_derive_survives_a_damaged_entry(cache, good_rigid, monkeypatch, capsys):
    from rotcyl.cli import main

    cache.mkdir(mode=0o700)
    rigid_path().write_text("null")
    monkeypatch.setattr(numeric, "_generate", Counter(good_rigid))
    assert main(["derive"]) == 0
    captured = capsys.readouterr()
    assert len(warnings_of(captured.err)) == 1
    assert "equation of motion" in captured.out


def test_entry_writable_by_others_is_rebuilt(cache, good_rigid, monkeypatch, capsys):
    cache.mkdir(mode=0o700)
    path = rigid_path()
    path.write_text(json.dumps(entry(good_rigid, "rigid", numeric.derivation_key())))
    path.chmod(0o666)
    generate = Counter(good_rigid)
    monkeypatch.setattr(numeric, "_generate", generate)
    numeric.load_derivation()
    warned = warnings_of(capsys.readouterr().err)
    assert len(warned) == 1 and "writable" in warned[0]
    assert generate.calls == 1
    assert stat.S_IMODE(path.stat().st_mode) == 0o600


def test_fresh_broken_derivation_is_a_runtime_error(cache, good_rigid, monkeypatch):
    bad = copy.deepcopy(good_rigid)
    bad["code"]["terms"]["source"] = "def _lambdifygenerated(:\n"  # type: ignore[index]
    monkeypatch.setattr(numeric, "_generate", Counter(bad))
    with pytest.raises(RuntimeError, match="freshly derived rigid") as info:
        numeric.load_derivation()
    assert "\n" not in str(info.value)
    assert not rigid_path().exists()  # nothing broken is cached


def test_folder_is_created_private_and_entries_0600(cache, good_rigid, monkeypatch):
    monkeypatch.setenv("ROTCYL_CACHE_DIR", str(cache / "nested" / "rotcyl"))
    monkeypatch.setattr(numeric, "_generate", Counter(good_rigid))
    numeric.load_derivation()
    assert stat.S_IMODE(numeric.cache_dir().stat().st_mode) == 0o700
    assert stat.S_IMODE(rigid_path().stat().st_mode) == 0o600
    names = sorted(p.name for p in numeric.cache_dir().iterdir())
    lock = f"{rigid_path().name}.lock"  # the build's lock (rigid/cache_lock.py), private too
    assert names == sorted([rigid_path().name, lock])  # no temporary file left
    assert stat.S_IMODE((numeric.cache_dir() / lock).stat().st_mode) == 0o600


def test_default_folder_under_xdg_cache_home(tmp_path, good_rigid, monkeypatch):
    monkeypatch.delenv("ROTCYL_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    monkeypatch.setattr(numeric, "_generate", Counter(good_rigid))
    numeric.load_derivation()
    folder = tmp_path / "xdg" / "rotcyl"
    assert numeric.cache_dir() == folder and rigid_path().is_file()
    assert stat.S_IMODE(folder.stat().st_mode) == 0o700


def test_existing_0755_folder_of_the_user_is_accepted(cache, good_rigid, monkeypatch, capsys):
    """Like a folder an earlier rotcyl made under the umask: not writable by others."""
    cache.mkdir()
    cache.chmod(0o755)
    monkeypatch.setattr(numeric, "_generate", Counter(good_rigid))
    numeric.load_derivation()
    assert rigid_path().is_file() and capsys.readouterr().err == ""
    assert stat.S_IMODE(cache.stat().st_mode) == 0o755  # left as it is


@pytest.mark.parametrize("mode", [0o770, 0o757, 0o1777, 0o720])
def test_folder_writable_by_others_is_refused(mode, cache, good_rigid, monkeypatch):
    cache.mkdir()
    cache.chmod(mode)
    generate = Counter(good_rigid)
    monkeypatch.setattr(numeric, "_generate", generate)
    with pytest.raises(ConfigError) as info:
        numeric.load_derivation()
    message = str(info.value)
    assert "\n" not in message
    assert str(cache) in message and "writable" in message
    assert "chmod 700" in message and "ROTCYL_CACHE_DIR" in message
    assert generate.calls == 0 and not rigid_path().exists()


def test_folder_owned_by_another_user_is_refused(cache, good_rigid, monkeypatch):
    cache.mkdir(mode=0o700)
    if os.getuid() == 0:
        os.chown(cache, 4242, 4242)  # a real foreign owner
    else:
        other = os.getuid() + 1
        monkeypatch.setattr(os, "getuid", lambda: other)
    generate = Counter(good_rigid)
    monkeypatch.setattr(numeric, "_generate", generate)
    with pytest.raises(ConfigError) as info:
        numeric.load_derivation()
    message = str(info.value)
    assert "\n" not in message
    assert str(cache) in message and "owned by uid" in message and "ROTCYL_CACHE_DIR" in message
    assert generate.calls == 0


def test_unsafe_folder_is_exit_2_in_the_cli(cache, capsys):
    from rotcyl.cli import main

    cache.mkdir()
    cache.chmod(0o777)
    assert main(["derive"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(cache) in err


def test_cache_path_that_is_a_file_is_refused(cache):
    cache.write_text("not a folder")
    with pytest.raises(ConfigError, match="is not a folder"):
        numeric.load_derivation()


def test_folder_that_cannot_be_created_costs_speed_only(cache, good_rigid, monkeypatch, capsys):
    cache.write_text("a file")
    monkeypatch.setenv("ROTCYL_CACHE_DIR", str(cache / "sub"))
    generate = Counter(good_rigid)
    monkeypatch.setattr(numeric, "_generate", generate)
    assert numeric.load_derivation() == good_rigid
    assert numeric.load_derivation() == good_rigid
    assert generate.calls == 2 and capsys.readouterr().err == ""


def test_session_cache_folder_passes(good_rigid):
    """The conftest folder inside the repository (created by rotcyl) is accepted."""
    assert numeric._prepare_folder(numeric.cache_dir())


# ---------------------------------------------------------------------- elastic entries


def elastic_path(kind: str = "elastic") -> Path:
    return numeric.cache_dir() / f"{kind}-rod-{elastic_numeric.derivation_key()}.json"


@pytest.mark.parametrize("defect", ["empty object", "rigid entry", "other variant", "no code"])
def test_damaged_elastic_entry_is_rebuilt_once(
    defect, cache, good_rigid, good_elastic, monkeypatch, capsys
):
    key = elastic_numeric.derivation_key()
    doc = entry(good_elastic, "elastic-rod", key)
    damaged = {
        "empty object": {},
        "rigid entry": entry(good_rigid, "rigid", numeric.derivation_key()),
        "other variant": resign({**doc, "variant": ["output1_shaft", "rod"]}),
        "no code": resign(_drop(doc, "code")),
    }[defect]
    cache.mkdir(mode=0o700)
    elastic_path().write_text(json.dumps(damaged))
    generate = Counter(good_elastic)
    monkeypatch.setattr(elastic_numeric, "_generate", generate)

    data = elastic_numeric.load_derivation(("rod",))

    assert len(warnings_of(capsys.readouterr().err)) == 1
    assert generate.calls == 1
    config = preset_config("paper", ["stiffness.rod=1e6"])
    q, qd = np.array([0.4, 1e-4]), np.array([2.0, 0.0])
    np.testing.assert_array_equal(
        ElasticModel(config, data).accelerations(q, qd),
        ElasticModel(config, good_elastic).accelerations(q, qd),
    )
    assert elastic_numeric.load_derivation(("rod",)) == good_elastic
    assert generate.calls == 1 and capsys.readouterr().err == ""


@pytest.mark.slow
def test_damaged_deflection_entry_is_rebuilt(cache, monkeypatch, capsys):
    """A real rebuild of the rod deflection entry (about a second of sympy)."""
    cache.mkdir(mode=0o700)
    elastic_path("deflection").write_bytes(b"\x00\xff garbage")
    data = elastic_numeric.load_deflection(("rod",))
    assert len(warnings_of(capsys.readouterr().err)) == 1
    assert data["names"] == ["phi", "dr"]
    assert elastic_numeric.load_deflection(("rod",)) == data
    assert capsys.readouterr().err == ""
