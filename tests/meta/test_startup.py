"""Start-up: the light commands load none of the heavy libraries (checked in sys.modules).

Not a timing test: what ``rotcyl presets`` and parsing a command line import is read from
a fresh interpreter's ``sys.modules``; the public names stay reachable on first use.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import rotcyl

#: Libraries that cost start-up time and are needed by the models or the figures only.
HEAVY = ("scipy", "sympy", "matplotlib", "exudyn", "CoolProp", "pandas", "dash", "numba")

_PROBE = """
import contextlib, io, json, sys
{body}
print(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}})))
"""


def _loaded(body: str) -> set[str]:
    proc = subprocess.run(
        [sys.executable, "-c", _PROBE.format(body=body)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    return set(json.loads(proc.stdout.strip().splitlines()[-1]))


@pytest.mark.parametrize(
    "body",
    [
        "import rotcyl",
        "import rotcyl.cli\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    assert rotcyl.cli.main(['presets']) == 0\n",
        "import rotcyl.cli\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    assert rotcyl.cli.main(['show-config', 'paper']) == 0\n",
        "from rotcyl.cli import build_parser\n"
        "args = build_parser().parse_args(['simulate', 'paper', '--out', 'x', '--no-figures'])\n"
        "assert args.no_figures and args.config == 'paper'\n",
    ],
    ids=["import", "presets", "show-config", "parse"],
)
def test_light_paths_load_no_heavy_library(body):
    loaded = _loaded(body)
    assert not loaded & set(HEAVY), sorted(loaded & set(HEAVY))
    assert "pydantic" not in loaded  # the config models: built only when a config is read


def test_an_unknown_preset_is_still_one_line_exit_2(capsys):
    from rotcyl.cli.main import main

    assert main(["show-config", "no-such"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is unknown: allowed are" in err


def test_public_names_resolve_on_first_use():
    import rotcyl.api
    import rotcyl.config.parameters
    import rotcyl.results

    for name in rotcyl.__all__:
        value = getattr(rotcyl, name)
        module, _, attribute = rotcyl._SOURCES[name].partition(":")  # "module:attribute"
        assert value is getattr(sys.modules[module], attribute or name), name
    assert rotcyl.__version__ == rotcyl.output.writers.version()
    assert rotcyl.ConfigError is rotcyl.errors.ConfigError
    assert rotcyl.api is sys.modules["rotcyl.api"]  # a sub-module, as before
    assert set(rotcyl.__all__) <= set(dir(rotcyl))
    with pytest.raises(AttributeError, match="no_such_name"):
        rotcyl.no_such_name  # noqa: B018


def test_version_flag_still_prints_the_version(capsys):
    from rotcyl.cli.main import main

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"rotcyl {rotcyl.__version__}"
