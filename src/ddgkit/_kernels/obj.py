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

from .text import (
    POW10,
    digits,
    hard_cap,
    hard_table,
    is_end,
    is_space,
    next_line,
    parse_float,
    push_hard,
    resolve_hard,
    sign,
    skip_space,
)


@njit(cache=True)
def _line_kind(buf, p, n):
    """(kind, position after the keyword): 1 for ``v``, 2 for ``f``, 0 otherwise."""
    while p < n and is_space(buf[p]):
        p += 1
    if p >= n:
        return 0, p
    c = buf[p]
    if (c == 118 or c == 102) and (p + 1 >= n or is_end(buf[p + 1])):
        return (1 if c == 118 else 2), p + 1
    return 0, p


@njit(cache=True)
def _parse_corner(buf, p, n):
    """(index as written, new position); position -1 when not mine."""
    neg, p = sign(buf, p, n)
    v, nd, p = digits(buf, p, n, 18)
    if nd == 0 or nd > 18:
        return 0, -1
    if p < n and buf[p] == 47:  # '/': texture and normal indices are not read
        while p < n and not is_end(buf[p]):
            p += 1
    elif p < n and not is_end(buf[p]):
        return 0, -1
    return (-v if neg else v), p


@njit(cache=True)
def _count(buf, start):
    """Numbers of ``v`` and ``f`` lines, or ``(-1, -1)`` for a file with a NUL or a backslash."""
    n = buf.shape[0]
    for p in range(start, n):
        if buf[p] == 0 or buf[p] == 92:
            return -1, -1
    nv = 0
    nf = 0
    p = start
    while p < n:
        kind, _ = _line_kind(buf, p, n)
        if kind == 1:
            nv += 1
        elif kind == 2:
            nf += 1
        p = next_line(buf, p, n)
    return nv, nf


@njit(cache=True)
def _fill(buf, start, V, F, pow10, cap):
    """Parse into ``V`` and ``F``: ``(status, hard[:nh])``, status 0, or 1: not mine.

    Row ``h`` of ``hard`` is ``(start, end, flat index in V)`` of the ``h``-th hard
    coordinate (see :func:`.text.push_hard`; at most ``cap`` rows).
    """
    n = buf.shape[0]
    nv_total = V.shape[0]
    hard = hard_table()
    nh = 0
    iv = 0
    jf = 0
    p = start
    while p < n:
        kind, q = _line_kind(buf, p, n)
        if kind == 1:
            for k in range(3):
                q = skip_space(buf, q, n)
                if q >= n or is_end(buf[q]):
                    return 1, hard[:0]  # fewer than 3 coordinates
                t0 = q
                q, is_hard = parse_float(buf, q, n, pow10, V[iv], k)
                if q < 0:
                    return 1, hard[:0]
                if is_hard:
                    hard, nh = push_hard(hard, nh, t0, q, 3 * iv + k, cap)
                    if nh < 0:
                        return 1, hard[:0]  # too many for a bounded table: the NumPy route
            iv += 1
        elif kind == 2:
            for k in range(4):
                q = skip_space(buf, q, n)
                if q >= n or is_end(buf[q]):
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
        p = next_line(buf, q if kind else p, n)
    return 0, hard[:nh]


def parse(data):
    """``(status, V, F)``: status 0 with the arrays, or 1 (read with the NumPy route).

    ``data`` is any buffer of the file's bytes (``bytes``, a memory map). Two
    passes over it, O(bytes); besides ``V`` and ``F`` it allocates only the
    table of hard tokens, at most 1/48 of the file's size in rows.
    """
    buf = np.frombuffer(data, dtype=np.uint8)
    start = 3 if buf[:3].tobytes() == b"\xef\xbb\xbf" else 0
    nv, nf = _count(buf, start)
    if nv < 0:  # a NUL or a backslash: the NumPy route
        return 1, None, None
    V = np.empty((nv, 3))
    F = np.empty((nf, 3), dtype=np.int64)
    status, hard = _fill(buf, start, V, F, POW10, hard_cap(buf.shape[0]))
    if status != 0 or not resolve_hard(buf, hard, V.reshape(-1)):
        return 1, None, None
    return 0, V, F
