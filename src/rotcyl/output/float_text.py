"""CSV rows of float64 values as Python's ``repr`` writes them, formatted in compiled code.

A long run's ``timeseries.csv`` is millions of numbers; ``repr(float)`` (CPython's
``dtoa``, mode 0: the shortest text that reads back to the same double, the nearest to it
of those) costs about 0.5 µs a value from Python. :func:`csv_rows` writes the same text
for a whole block in one numba call: the shortest digits by the Ryu algorithm (Ulf Adams,
"Ryū: fast float-to-string conversion", PLDI 2018; shortest, correctly rounded, ties to
the even digit, as ``dtoa``), laid out by ``repr``'s rules (``float_repr_style
"short"``): exponent form for a decimal exponent below -4 or from 16 on (``1e-05``,
``1.5e+16``, two exponent digits at least), else positional with at least one digit after
the point (``100.0``, ``0.0001``); ``nan``, ``inf``, ``-inf``, ``-0.0``.

The tables of 5^i (shifted to 125 bits) and of 2^j / 5^i are computed here with Python's
integers. ``tests/output/test_float_text.py`` compares the text with ``repr`` on random
bit patterns of every exponent, subnormals, integers and the edge values.
"""

from __future__ import annotations

import functools

import numba
import numpy as np

#: Bits of the tables' entries [-].
POW5_BITCOUNT = 125
POW5_INV_BITCOUNT = 125
#: Entries of the tables: 5^i for i < 326 (negative binary exponents), 2^j / 5^i for
#: i < 342 (positive ones) [-].
POW5_TABLE_SIZE = 326
POW5_INV_TABLE_SIZE = 342
#: Characters a value takes at most: sign, 17 digits, point, ``e-308`` [-].
MAX_VALUE_CHARS = 25

_MASK32 = np.uint64(0xFFFFFFFF)
_U32 = np.uint64(32)
_ZERO = np.uint64(0)
_FIVE = np.uint64(5)
_TEN = np.uint64(10)


@functools.lru_cache(maxsize=1)
def tables() -> tuple[np.ndarray, np.ndarray]:
    """(5^i at 125 bits, 2^j / 5^i + 1 at 125 bits) as (low, high) 64-bit words."""
    split = np.zeros((POW5_TABLE_SIZE, 2), dtype=np.uint64)
    for i in range(POW5_TABLE_SIZE):
        pow5 = 5**i
        shift = pow5.bit_length() - POW5_BITCOUNT
        value = pow5 >> shift if shift >= 0 else pow5 << -shift
        split[i] = (value & (2**64 - 1), value >> 64)
    inv = np.zeros((POW5_INV_TABLE_SIZE, 2), dtype=np.uint64)
    for i in range(POW5_INV_TABLE_SIZE):
        pow5 = 5**i
        j = pow5.bit_length() - 1 + POW5_INV_BITCOUNT
        value = (1 << j) // pow5 + 1
        inv[i] = (value & (2**64 - 1), value >> 64)
    return split, inv


_SPLIT, _INV = tables()


@numba.njit(cache=True)
def _umul128(a, b):  # pragma: no cover - compiled
    """The 128-bit product of two uint64: (low, high)."""
    a_lo = a & _MASK32
    a_hi = a >> _U32
    b_lo = b & _MASK32
    b_hi = b >> _U32
    b00 = a_lo * b_lo
    b01 = a_lo * b_hi
    b10 = a_hi * b_lo
    b11 = a_hi * b_hi
    mid1 = b10 + (b00 >> _U32)
    mid2 = b01 + (mid1 & _MASK32)
    high = b11 + (mid1 >> _U32) + (mid2 >> _U32)
    low = (mid2 << _U32) | (b00 & _MASK32)
    return low, high


@numba.njit(cache=True)
def _mul_shift(m, mul_lo, mul_hi, j):  # pragma: no cover - compiled
    """(m * (mul_hi 2^64 + mul_lo)) >> j for 64 < j < 128, m below 2^55."""
    _, high0 = _umul128(m, mul_lo)
    low1, high1 = _umul128(m, mul_hi)
    total = high0 + low1
    if total < high0:
        high1 += np.uint64(1)
    dist = np.uint64(j - 64)
    return np.int64((high1 << (np.uint64(64) - dist)) | (total >> dist))


@numba.njit(cache=True)
def _pow5_factor(value):  # pragma: no cover - compiled
    count = 0
    while value > 0 and value % 5 == 0:
        value //= 5
        count += 1
    return count


@numba.njit(cache=True)
def _pow5_bits(e):  # pragma: no cover - compiled
    """ceil(log2(5^e)) for 0 < e < 3529 (1 for e = 0)."""
    return ((e * 1217359) >> 19) + 1


@numba.njit(cache=True)
def _drop_digit(ur, up, um):  # pragma: no cover - compiled
    """The three bounds with their last digit removed, and the digit removed from ``ur``."""
    return ur // _TEN, up // _TEN, um // _TEN, ur % _TEN


@numba.njit(cache=True)
def shortest(mantissa, exponent):  # pragma: no cover - compiled
    """The shortest decimal (digits, decimal exponent) of the finite positive double of
    IEEE fields ``mantissa`` and ``exponent`` (Ryu's ``d2d``; the tables are compiled in
    as constants, so a call passes no array)."""
    split, inv = _SPLIT, _INV
    if exponent == 0:
        e2 = 1 - 1023 - 52 - 2
        m2 = mantissa
    else:
        e2 = exponent - 1023 - 52 - 2
        m2 = (np.int64(1) << 52) | mantissa
    accept_bounds = (m2 & 1) == 0
    mv = 4 * m2
    mm_shift = 1 if (mantissa != 0 or exponent <= 1) else 0
    vm_trailing = False
    vr_trailing = False
    if e2 >= 0:
        q = ((e2 * 78913) >> 18) - (1 if e2 > 3 else 0)
        e10 = q
        k = POW5_INV_BITCOUNT + _pow5_bits(q) - 1
        i = -e2 + q + k
        lo, hi = inv[q, 0], inv[q, 1]
        vr = _mul_shift(np.uint64(mv), lo, hi, i)
        vp = _mul_shift(np.uint64(mv + 2), lo, hi, i)
        vm = _mul_shift(np.uint64(mv - 1 - mm_shift), lo, hi, i)
        if q <= 21:
            if mv % 5 == 0:
                vr_trailing = _pow5_factor(mv) >= q
            elif accept_bounds:
                vm_trailing = _pow5_factor(mv - 1 - mm_shift) >= q
            elif _pow5_factor(mv + 2) >= q:
                vp -= 1
    else:
        q = ((-e2 * 732923) >> 20) - (1 if -e2 > 1 else 0)
        e10 = q + e2
        i = -e2 - q
        k = _pow5_bits(i) - POW5_BITCOUNT
        j = q - k
        lo, hi = split[i, 0], split[i, 1]
        vr = _mul_shift(np.uint64(mv), lo, hi, j)
        vp = _mul_shift(np.uint64(mv + 2), lo, hi, j)
        vm = _mul_shift(np.uint64(mv - 1 - mm_shift), lo, hi, j)
        if q <= 1:
            vr_trailing = True
            if accept_bounds:
                vm_trailing = mm_shift == 1
            else:
                vp -= 1
        elif q < 63:
            vr_trailing = (mv & ((np.int64(1) << q) - 1)) == 0
    # the digits removed in unsigned arithmetic (a division by 10 is then a multiplication)
    ur, up, um = np.uint64(vr), np.uint64(vp), np.uint64(vm)
    removed = 0
    last = _ZERO
    if vm_trailing or vr_trailing:
        while up // _TEN > um // _TEN:
            vm_trailing = vm_trailing and um % _TEN == _ZERO
            vr_trailing = vr_trailing and last == _ZERO
            ur, up, um, last = _drop_digit(ur, up, um)
            removed += 1
        if vm_trailing:
            while um % _TEN == _ZERO:
                vr_trailing = vr_trailing and last == _ZERO
                ur, up, um, last = _drop_digit(ur, up, um)
                removed += 1
        if vr_trailing and last == _FIVE and ur % np.uint64(2) == _ZERO:
            last = np.uint64(4)  # an exact tie: to the even digit
        round_up = (ur == um and (not accept_bounds or not vm_trailing)) or last >= _FIVE
    else:
        round_up = False
        while up // _TEN > um // _TEN:
            ur, up, um, last = _drop_digit(ur, up, um)
            round_up = last >= _FIVE
            removed += 1
        round_up = ur == um or round_up
    output = np.int64(ur) + (1 if round_up else 0)
    return output, e10 + removed


_NAN = np.frombuffer(b"nan", dtype=np.uint8).copy()
_INF = np.frombuffer(b"inf", dtype=np.uint8).copy()


@numba.njit(cache=True)
def _rows(block, bits):  # pragma: no cover - compiled
    """The rows' text as bytes (``bits``: the doubles' 64 bits). One loop with no call
    that takes an array: each value's text is written here."""
    rows, cols = block.shape
    buf = np.empty(rows * (cols * (MAX_VALUE_CHARS + 1) + 1), dtype=np.uint8)
    digits = np.empty(20, dtype=np.uint8)
    pos = 0
    for r in range(rows):
        for c in range(cols):
            if c:
                buf[pos] = 44  # ","
                pos += 1
            x = block[r, c]
            b = bits[r, c]
            if x != x:
                for ch in _NAN:
                    buf[pos] = ch
                    pos += 1
                continue
            if b < 0:
                buf[pos] = 45  # "-"
                pos += 1
            if x == np.inf or x == -np.inf:
                for ch in _INF:
                    buf[pos] = ch
                    pos += 1
                continue
            mantissa = b & ((np.int64(1) << 52) - 1)
            exponent = (b >> 52) & 0x7FF
            if mantissa == 0 and exponent == 0:
                buf[pos] = 48
                buf[pos + 1] = 46
                buf[pos + 2] = 48
                pos += 3  # "0.0"
                continue
            value, e10 = shortest(mantissa, exponent)
            rest = np.uint64(value)
            n = 0
            while rest > _ZERO:
                digits[n] = 48 + np.uint8(rest % _TEN)
                rest //= _TEN
                n += 1
            # digits[n - 1] is the first; the value is 0.d1d2... x 10^point
            point = e10 + n
            if point <= -4 or point > 16:
                buf[pos] = digits[n - 1]
                pos += 1
                if n > 1:
                    buf[pos] = 46
                    pos += 1
                    for k in range(n - 2, -1, -1):
                        buf[pos] = digits[k]
                        pos += 1
                buf[pos] = 101  # "e"
                e = point - 1
                buf[pos + 1] = 45 if e < 0 else 43
                pos += 2
                e = abs(e)
                if e >= 100:
                    buf[pos] = 48 + e // 100
                    pos += 1
                buf[pos] = 48 + (e // 10) % 10
                buf[pos + 1] = 48 + e % 10
                pos += 2
            elif point <= 0:
                buf[pos] = 48
                buf[pos + 1] = 46
                pos += 2
                for _ in range(-point):
                    buf[pos] = 48
                    pos += 1
                for k in range(n - 1, -1, -1):
                    buf[pos] = digits[k]
                    pos += 1
            else:
                for k in range(n - 1, -1, -1):
                    if n - 1 - k == point:
                        buf[pos] = 46
                        pos += 1
                    buf[pos] = digits[k]
                    pos += 1
                if point >= n:
                    for _ in range(point - n):
                        buf[pos] = 48
                        pos += 1
                    buf[pos] = 46
                    buf[pos + 1] = 48
                    pos += 2
        buf[pos] = 10
        pos += 1
    return buf[:pos]


def csv_rows(block: np.ndarray) -> str:
    """The CSV text of ``block`` (rows, columns; float64): each row its values' ``repr``
    joined by commas, a newline after each, as ``"".join(",".join(map(repr, row)) + "\\n"
    for row in block.tolist())`` writes it."""
    data = np.ascontiguousarray(block, dtype=np.float64)
    if data.ndim != 2:
        raise ValueError(f"block of shape {data.shape} is invalid: allowed is (rows, columns)")
    if data.shape[0] == 0:
        return ""
    if data.shape[1] == 0:
        return "\n" * data.shape[0]
    return _rows(data, data.view(np.int64)).tobytes().decode("ascii")
