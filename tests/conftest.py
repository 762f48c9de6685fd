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


@pytest.fixture(scope="session")
def paper_config():
    from rotcyl.config.parameters import preset_config

    return preset_config("paper")
