"""Compiled one-pass reader for the common case of Wavefront OBJ (internal).

:func:`parse` reads ``v`` and ``f`` lines straight from the file's bytes, with
no token arrays: one counting pass, one parsing pass. It accepts only what it
can read exactly as the NumPy route of :mod:`ddgkit.io.obj` does, and answers
"not mine" (status 1) for everything else, which the caller then reads with
the NumPy route (so every error message comes from that route):

- coordinates with at most 18 significant digits whose value ``m * 10**e`` has
  an integer ``m < 2**53`` and ``|e| <= 22``. Then ``m`` and ``10**|e|`` are
  exact doubles and one multiplication or division rounds the exact decimal
  value correctly, which is what ``strtod`` (and NumPy's parser) return
  (Clinger's fast path). Longer mantissas, larger exponents, ``inf``/``nan``
  or hexadecimal floats go to the NumPy route;
- triangles whose corners are ``i``, ``i/t``, ``i//n`` or ``i/t/n`` with
  ``i`` a valid index (positive, or negative counting back from the latest
  vertex); polygons, bad indices and anything that does not parse go to the
  NumPy route;
- files without a NUL byte or a backslash (a ``\\`` line continuation is left
  to the NumPy route). A UTF-8 byte-order mark, CR or CRLF line ends, tabs,
  vertical tabs, form feeds, comments and ignored statements are handled.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: exact powers of ten (10**0 .. 10**22 are all exactly representable)
_POW10 = np.array([10.0**k for k in range(23)])
_TWO53 = 2**53


@njit(cache=True, inline="always")
def _is_space(c):
    return c == 32 or c == 9 or c == 11 or c == 12


@njit(cache=True, inline="always")
def _is_end(c):
    # a token ends at white space, a line end or a comment
    return c == 32 or c == 9 or c == 11 or c == 12 or c == 10 or c == 13 or c == 35


@njit(cache=True)
def _line_kind(buf, p, n):
    """(kind, position after the keyword): 1 for ``v``, 2 for ``f``, 0 otherwise."""
    while p < n and _is_space(buf[p]):
        p += 1
    if p >= n:
        return 0, p
    c = buf[p]
    if (c == 118 or c == 102) and (p + 1 >= n or _is_end(buf[p + 1])):
        return (1 if c == 118 else 2), p + 1
    return 0, p


@njit(cache=True)
def _next_line(buf, p, n):
    while p < n and buf[p] != 10 and buf[p] != 13:
        p += 1
    if p < n and buf[p] == 13 and p + 1 < n and buf[p + 1] == 10:
        return p + 2
    return p + 1


@njit(cache=True)
def _skip_space(buf, p, n):
    while p < n and _is_space(buf[p]):
        p += 1
    return p


@njit(cache=True, inline="always")
def _sign(buf, p, n):
    """(negative, position after an optional '+' or '-')."""
    if p < n and (buf[p] == 45 or buf[p] == 43):
        return buf[p] == 45, p + 1
    return False, p


@njit(cache=True, inline="always")
def _digits(buf, p, n, cap):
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
def _mantissa(buf, p, n, m, digits):
    """Decimal digits at ``p`` appended to ``m`` (``digits`` significant so far).

    Returns ``(m, digits, taken, count, p)``: ``taken`` of the ``count`` digits
    read went into ``m`` (leading zeros count as taken; none beyond the 18th
    significant digit).
    """
    taken = 0
    count = 0
    while p < n and 48 <= buf[p] <= 57:
        d = buf[p] - 48
        if digits > 0 or d != 0:
            digits += 1
        if digits <= 18:
            m = m * 10 + d
            taken += 1
        count += 1
        p += 1
    return m, digits, taken, count, p


@njit(cache=True)
def _parse_float(buf, p, n, pow10, out, k):
    """Parse one coordinate at ``p`` into ``out[k]``.

    Returns ``(position after it, hard)``; position -1 when the token is not a
    decimal number (not mine). ``hard``: a decimal number outside the fast path
    (more than 18 significant digits, ``m >= 2**53`` or ``|e| > 22``), left for
    NumPy's parser; ``out[k]`` is then not written.
    """
    neg, p = _sign(buf, p, n)
    # integer part, then fraction: m collects the first 18 significant digits
    m, digits, taken, count, p = _mantissa(buf, p, n, 0, 0)
    exp10 = count - taken  # integer digits left out of m still scale it
    seen = count > 0
    if p < n and buf[p] == 46:  # '.'
        m, digits, taken, count, p = _mantissa(buf, p + 1, n, m, digits)
        exp10 -= taken
        seen = seen or count > 0
    if not seen:
        return -1, False
    if p < n and (buf[p] == 101 or buf[p] == 69):  # 'e' / 'E'
        eneg, p = _sign(buf, p + 1, n)
        e, ed, p = _digits(buf, p, n, 6)
        if ed == 0:
            return -1, False
        if ed > 5:
            return p if p >= n or _is_end(buf[p]) else -1, True
        exp10 += -e if eneg else e
    if p < n and not _is_end(buf[p]):
        return -1, False
    if digits > 18 or m >= _TWO53:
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


@njit(cache=True)
def _parse_corner(buf, p, n):
    """(index as written, new position); position -1 when not mine."""
    neg, p = _sign(buf, p, n)
    v, nd, p = _digits(buf, p, n, 18)
    if nd == 0 or nd > 18:
        return 0, -1
    if p < n and buf[p] == 47:  # '/': texture and normal indices are not read
        while p < n and not _is_end(buf[p]):
            p += 1
    elif p < n and not _is_end(buf[p]):
        return 0, -1
    return (-v if neg else v), p


@njit(cache=True)
def _count(buf, start):
    """Numbers of ``v`` and ``f`` lines."""
    n = buf.shape[0]
    nv = 0
    nf = 0
    p = start
    while p < n:
        kind, _ = _line_kind(buf, p, n)
        if kind == 1:
            nv += 1
        elif kind == 2:
            nf += 1
        p = _next_line(buf, p, n)
    return nv, nf


@njit(cache=True)
def _fill(buf, start, V, F, pow10):
    """Parse into ``V`` and ``F``: ``(status, hard[:nh])``, status 0, or 1: not mine.

    Row ``h`` of ``hard`` is ``(start, end, flat index in V)`` of the ``h``-th hard
    coordinate (grown by doubling: no memory for files without them).
    """
    n = buf.shape[0]
    nv_total = V.shape[0]
    hard = np.empty((256, 3), dtype=np.int64)
    nh = 0
    iv = 0
    jf = 0
    p = start
    while p < n:
        kind, q = _line_kind(buf, p, n)
        if kind == 1:
            for k in range(3):
                q = _skip_space(buf, q, n)
                if q >= n or _is_end(buf[q]):
                    return 1, hard[:0]  # fewer than 3 coordinates
                t0 = q
                q, is_hard = _parse_float(buf, q, n, pow10, V[iv], k)
                if q < 0:
                    return 1, hard[:0]
                if is_hard:
                    if nh == hard.shape[0]:
                        grown = np.empty((2 * nh, 3), dtype=np.int64)
                        grown[:nh] = hard
                        hard = grown
                    hard[nh, 0] = t0
                    hard[nh, 1] = q
                    hard[nh, 2] = 3 * iv + k
                    nh += 1
            iv += 1
        elif kind == 2:
            for k in range(4):
                q = _skip_space(buf, q, n)
                if q >= n or _is_end(buf[q]):
                    if k == 3:
                        break
                    return 1, hard[:0]  # fewer than 3 corners
                if k == 3:
                    return 1, hard[:0]  # a polygon
                raw, q = _parse_corner(buf, q, n)
                if q < 0 or raw == 0:
                    return 1, hard[:0]
                idx = raw - 1 if raw > 0 else iv + raw  # iv: vertices defined so far
                if idx < 0 or idx >= nv_total:
                    return 1, hard[:0]
                F[jf, k] = idx
            jf += 1
        p = _next_line(buf, q if kind else p, n)
    return 0, hard[:nh]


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


def parse(data: bytes):
    """``(status, V, F)``: status 0 with the arrays, or 1 (read with the NumPy route)."""
    if b"\x00" in data or b"\\" in data:  # NUL or a backslash: the NumPy route
        return 1, None, None
    buf = np.frombuffer(data, dtype=np.uint8)
    start = 3 if data.startswith(b"\xef\xbb\xbf") else 0
    nv, nf = _count(buf, start)
    V = np.empty((nv, 3))
    F = np.empty((nf, 3), dtype=np.int64)
    status, hard = _fill(buf, start, V, F, _POW10)
    if status != 0:
        return 1, None, None
    nh = hard.shape[0]
    if nh:
        # the NumPy route's own parser for the tokens outside the fast path
        text = _gather(buf, hard).tobytes() + b" 1"
        try:
            vals = np.fromstring(text, dtype=np.float64, sep=" ")
        except ValueError:
            return 1, None, None
        if vals.size != nh + 1 or not np.isfinite(vals[:-1]).all():
            return 1, None, None  # non-finite, or a token NumPy splits: its route decides
        V.reshape(-1)[hard[:, 2]] = vals[:-1]
    return 0, V, F
