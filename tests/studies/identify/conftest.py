"""The fixture of the identification tests (the helpers are in ``identify_helpers``)."""

from __future__ import annotations

import pytest

from identify_helpers import true_config


@pytest.fixture(scope="module")
def truth():
    """The true engine of the coast-down tests (``identify_helpers.TRUE``)."""
    return true_config()
