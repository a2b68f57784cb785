"""Byte-level primitives of the compiled text readers (internal).

Shared by :mod:`.obj` and :mod:`.off`: white space and line ends, signs,
digit runs, and :func:`parse_float`, which reads a decimal coordinate
exactly as ``strtod`` does when the value is within Clinger's fast path
(at most 18 significant digits, ``m < 2**53``, ``|e| <= 22``: one correctly
rounded multiplication or division of exact doubles) and says "hard"
otherwise, leaving the token to NumPy's parser. Every loop here is
O(bytes read).
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: exact powers of ten (10**0 .. 10**22 are all exactly representable)
POW10 = np.array([10.0**k for k in range(23)])
TWO53 = 2**53

__all__ = ["POW10", "digits", "hard_cap", "hard_table", "is_end", "is_space", "next_line",
           "parse_float", "push_hard", "resolve_hard", "sign", "skip_space"]


@njit(cache=True, inline="always")
def is_space(c):
    return c == 32 or c == 9 or c == 11 or c == 12


@njit(cache=True, inline="always")
def is_end(c):
    # a token ends at white space, a line end or a comment
    return c == 32 or c == 9 or c == 11 or c == 12 or c == 10 or c == 13 or c == 35


@njit(cache=True)
def next_line(buf, p, n):
    while p < n and buf[p] != 10 and buf[p] != 13:
        p += 1
    if p < n and buf[p] == 13 and p + 1 < n and buf[p + 1] == 10:
        return p + 2
    return p + 1


@njit(cache=True)
def skip_space(buf, p, n):
    while p < n and is_space(buf[p]):
        p += 1
    return p


@njit(cache=True, inline="always")
def sign(buf, p, n):
    """(negative, position after an optional '+' or '-')."""
    if p < n and (buf[p] == 45 or buf[p] == 43):
        return buf[p] == 45, p + 1
    return False, p


@njit(cache=True, inline="always")
def digits(buf, p, n, cap):
    """(value of the first ``cap`` digits, number of digits, position after them)."""
    v = 0
    nd = 0
    while p < n and 48 <= buf[p] <= 57:
        if nd < cap:
            v = v * 10 + (buf[p] - 48)
        nd += 1
        p += 1
    return v, nd, p


@njit(cache=True, inline="always")
def mantissa(buf, p, n, m, nsig):
    """Decimal digits at ``p`` appended to ``m`` (``nsig`` significant so far).

    Returns ``(m, nsig, taken, count, p)``: ``taken`` of the ``count`` digits
    read went into ``m`` (leading zeros count as taken; none beyond the 18th
    significant digit).
    """
    taken = 0
    count = 0
    while p < n and 48 <= buf[p] <= 57:
        d = buf[p] - 48
        if nsig > 0 or d != 0:
            nsig += 1
        if nsig <= 18:
            m = m * 10 + d
            taken += 1
        count += 1
        p += 1
    return m, nsig, taken, count, p


@njit(cache=True)
def parse_float(buf, p, n, pow10, out, k):
    """Parse one coordinate at ``p`` into ``out[k]``.

    Returns ``(position after it, hard)``; position -1 when the token is not a
    decimal number (not mine). ``hard``: a decimal number outside the fast path
    (more than 18 significant digits, ``m >= 2**53`` or ``|e| > 22``), left for
    NumPy's parser; ``out[k]`` is then not written.
    """
    neg, p = sign(buf, p, n)
    # integer part, then fraction: m collects the first 18 significant digits
    m, nsig, taken, count, p = mantissa(buf, p, n, 0, 0)
    exp10 = count - taken  # integer digits left out of m still scale it
    seen = count > 0
    if p < n and buf[p] == 46:  # '.'
        m, nsig, taken, count, p = mantissa(buf, p + 1, n, m, nsig)
        exp10 -= taken
        seen = seen or count > 0
    if not seen:
        return -1, False
    if p < n and (buf[p] == 101 or buf[p] == 69):  # 'e' / 'E'
        eneg, p = sign(buf, p + 1, n)
        e, ed, p = digits(buf, p, n, 6)
        if ed == 0:
            return -1, False
        if ed > 5:
            return p if p >= n or is_end(buf[p]) else -1, True
        exp10 += -e if eneg else e
    if p < n and not is_end(buf[p]):
        return -1, False
    if nsig > 18 or m >= TWO53:
        return p, True
    if m == 0:
        x = 0.0
    elif exp10 == 0:
        x = float(m)
    elif 0 < exp10 <= 22:
        x = float(m) * pow10[exp10]
    elif -22 <= exp10 < 0:
        x = float(m) / pow10[-exp10]
    else:
        return p, True
    out[k] = -x if neg else x
    return p, False


# -- hard tokens: the few coordinates outside the fast path, parsed by NumPy afterwards ------


def hard_cap(size):
    """Most hard tokens a file of ``size`` bytes may have before the NumPy route takes over.

    24 bytes a row: at most half the file's size, so the table stays bounded.
    """
    return max(256, size // 48)


@njit(cache=True)
def hard_table():
    """An empty table of hard tokens: rows ``(start, end, flat index of the output)``."""
    return np.empty((256, 3), dtype=np.int64)


@njit(cache=True)
def push_hard(hard, nh, start, end, slot, cap):
    """Append a row to ``hard`` (doubled when full): ``(hard, nh + 1)``, or ``nh = -1``
    once more than ``cap`` rows would be needed."""
    if nh == hard.shape[0]:
        if 2 * nh > cap:
            return hard, -1
        grown = np.empty((2 * nh, 3), dtype=np.int64)
        grown[:nh] = hard
        hard = grown
    hard[nh, 0] = start
    hard[nh, 1] = end
    hard[nh, 2] = slot
    return hard, nh + 1


@njit(cache=True)
def _gather(buf, hard):
    """The hard tokens (rows ``(start, end, _)``), space-separated, for NumPy's parser."""
    size = 0
    for h in range(hard.shape[0]):
        size += hard[h, 1] - hard[h, 0] + 1
    out = np.empty(size, dtype=np.uint8)
    o = 0
    for h in range(hard.shape[0]):
        for p in range(hard[h, 0], hard[h, 1]):
            out[o] = buf[p]
            o += 1
        out[o] = 32
        o += 1
    return out


def resolve_hard(buf, hard, out):
    """Parse the hard tokens with NumPy's rule into ``out[hard[:, 2]]``.

    Returns False when the NumPy route must decide: a token NumPy splits or
    refuses, or a value that is not finite.
    """
    nh = hard.shape[0]
    if nh == 0:
        return True
    text = _gather(buf, hard).tobytes() + b" 1"
    try:
        vals = np.fromstring(text, dtype=np.float64, sep=" ")
    except ValueError:
        return False
    if vals.size != nh + 1 or not np.isfinite(vals[:-1]).all():
        return False
    out[hard[:, 2]] = vals[:-1]
    return True
