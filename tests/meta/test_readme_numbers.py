"""Every number the README and docs/*.md quote, with a check tag, is computed again.

The mechanism (``tests/readme_numbers.py``): after the paragraph or code block that quotes
numbers, an HTML comment ``<!-- check: NAME: v1; v2; ... -->`` names a computation of
:data:`readme_numbers.CHECKS` and lists the numbers as printed. This test

* finds every tag in README.md and docs/**/*.md (so a paragraph moved to a docs page with
  its tag stays checked);
* checks that each listed number is printed in the tag's section (from its heading to the
  tag), so a number edited without its tag fails;
* runs the computation and compares each result with its printed number to the printed
  digit (half a unit of the last digit; a string exactly);
* checks that every computation is used by a tag and every tag names one.

The air-run computations (minutes of compressed-air runs) are in
``test_readme_numbers_air.py``, so that the two run on different workers.
"""

from __future__ import annotations

import pytest

import readme_numbers
from readme_numbers import printed_equal, run_checks, tags


def test_the_comparison_to_the_printed_digit() -> None:
    assert printed_equal("110.4", 110.351) and not printed_equal("111", 110.35)
    assert printed_equal("6.43e-09", 6.4349e-9) and not printed_equal("2.84e-09", 6.43e-9)
    assert printed_equal("-0.01125", -0.01125) and printed_equal("374", 374.19)
    assert printed_equal("120.3-188.2", "120.3-188.2")


def test_every_tag_names_a_check_and_every_check_is_quoted() -> None:
    found = tags()
    named = {name for _, name, _, _ in found}
    assert named - set(readme_numbers.CHECKS) == set(), "tags naming no check"
    assert set(readme_numbers.CHECKS) - named == set(), "checks no tag quotes"


def test_every_tagged_number_is_printed_before_its_tag() -> None:
    missing = [
        f"{doc}: {name}: {value!r}"
        for doc, name, values, window in tags()
        for value in values
        if value != "*" and value not in window
    ]
    assert missing == []


@pytest.mark.parametrize("group", ["fast"])
@pytest.mark.slow
def test_the_quoted_numbers_are_computed_again(group: str) -> None:
    run_checks(group)
