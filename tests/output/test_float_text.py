"""The compiled CSV formatter (``rotcyl.output.float_text``) against Python's ``repr``.

Oracle: CPython's ``repr(float)`` (``dtoa`` mode 0), row by row as the writers joined it
before, on random bit patterns (every exponent, both signs, subnormals), integers, short
decimals, values on the layout's edges and the special values.
"""

from __future__ import annotations

import numpy as np
import pytest

from rotcyl.output.float_text import csv_rows, tables


def _repr_rows(block: np.ndarray) -> str:
    return "".join(",".join(map(repr, row)) + "\n" for row in block.tolist())


EDGES = [
    0.0, -0.0, np.nan, np.inf, -np.inf, 5e-324, -5e-324, 2.2250738585072014e-308,
    2.225073858507201e-308, 1.7976931348623157e308, 1e16, 1e15, 9999999999999998.0,
    1e-4, 1e-5, 9.999999999999999e-5, 0.1, 0.2, 0.3, 1.0 / 3.0, 2.0**53, 2.0**53 - 1.0,
    2.0**53 + 2.0, 1e22, 1e23, 5e-5, 9.5, 100.0, 1.0, 2.0, 10.0, 1e100, 1e-100, 1e308,
    1e-307, 600000.0, 293.15, 123456789012345678.0, 0.30000000000000004, 2.0**-1022,
]  # fmt: skip


def test_edge_values_are_repr() -> None:
    block = np.array(EDGES)[:, None]
    assert csv_rows(block) == _repr_rows(block)
    assert csv_rows(block.reshape(2, -1)) == _repr_rows(block.reshape(2, -1))


@pytest.mark.parametrize("seed", [0, 1])
def test_random_bit_patterns_are_repr(seed: int) -> None:
    """Uniform over the 64-bit patterns: every binary exponent, subnormals, NaNs, both signs."""
    rng = np.random.default_rng(seed)
    bits = rng.integers(np.iinfo(np.int64).min, np.iinfo(np.int64).max, size=(40000, 5),
                        dtype=np.int64, endpoint=True)  # fmt: skip
    block = bits.view(np.float64)
    assert csv_rows(block) == _repr_rows(block)


def test_integers_short_decimals_and_scaled_values_are_repr() -> None:
    """Where the shortest digits are few (integers, rounded decimals: Ryu's trailing-zero
    cases) and over the decimal exponents of the layout (fixed from 1e-4 to below 1e16)."""
    rng = np.random.default_rng(5)
    n = 30000
    rounded = [round(v, int(d)) for v, d in zip(rng.standard_normal(n), rng.integers(0, 17, n), strict=True)]
    block = np.column_stack([
        rng.integers(-(10**6), 10**6, n).astype(float),
        np.array(rounded),
        rng.standard_normal(n) * 10.0 ** rng.integers(-30, 30, n),
        rng.integers(0, 2**53, n).astype(float),
        np.ldexp(1.0, rng.integers(-1074, 1024, n)),  # powers of two: the uneven bounds
    ])  # fmt: skip
    assert csv_rows(block) == _repr_rows(block)


def test_empty_and_odd_shapes() -> None:
    assert csv_rows(np.zeros((0, 3))) == ""
    assert csv_rows(np.zeros((2, 0))) == "\n\n"
    assert csv_rows(np.array([[1, 2]])) == "1.0,2.0\n"  # integers are written as floats
    with pytest.raises(ValueError, match="allowed is \\(rows, columns\\)"):
        csv_rows(np.zeros(3))


def test_tables_are_ryu_s() -> None:
    """The first entries of Ryu's published tables: 5^0 at 125 bits is 2^124, and
    2^125 / 5^0 + 1."""
    split, inv = tables()
    assert (int(split[0, 0]), int(split[0, 1])) == (0, 1 << 60)
    assert (int(inv[0, 0]), int(inv[0, 1])) == (1, 1 << 61)
    assert int(split[1, 1]) << 64 | int(split[1, 0]) == 5 << 122
