"""Shared fixtures: an isolated derivation cache per test session, and config helpers."""

from __future__ import annotations

import os
from pathlib import Path

import pytest


def pytest_configure(config: pytest.Config) -> None:
    # One private cache per session: the first test pays the sympy derivation (the cold
    # path is then exercised too), the rest are warm. Set before rotcyl reads it.
    if "ROTCYL_CACHE_DIR" not in os.environ:
        root = Path(config.rootpath) / ".pytest_cache" / "rotcyl-derivation"
        os.environ["ROTCYL_CACHE_DIR"] = str(root)


def pytest_sessionstart(session: pytest.Session) -> None:
    # The controller of two or more xdist workers fills the caches before they start
    # (tests/cache_warmup.py: a clean clone otherwise compiles each kernel in each worker).
    config = session.config
    if hasattr(config, "workerinput") or (config.getoption("numprocesses", None) or 0) < 2:
        return
    from cache_warmup import warm

    seconds, problems = warm()
    reporter = config.pluginmanager.get_plugin("terminalreporter")
    if reporter is not None:
        reporter.write_line(f"rotcyl caches warmed in {seconds:.1f} s (tests/cache_warmup.py)")
        for line in problems:
            reporter.write_line(f"rotcyl cache warm-up: {line}")


@pytest.fixture(scope="session")
def paper_config():
    from rotcyl.config.parameters import preset_config

    return preset_config("paper")
