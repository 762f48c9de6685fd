"""The README's numbers of compressed-air runs, computed again (see test_readme_numbers.py)."""

from __future__ import annotations

import pytest

from readme_numbers import run_checks


@pytest.mark.slow
def test_the_quoted_air_numbers_are_computed_again() -> None:
    run_checks("air")
