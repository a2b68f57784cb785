"""Compiled row walk of a binary PLY element with list properties (internal).

A row of such an element has no fixed size: each list property is a count
followed by that many items. :func:`walk` reads the counts one row after
another, in one O(rows + lists) pass, and returns where every row starts
and how long each of its lists is; :mod:`ddgkit.io.ply` then reads the
values with NumPy (as one strided view when every row has the same shape)
or, for rows of different shapes, has :func:`pack` copy the bytes of one
list property's items into a buffer, a block of rows at a time.
:func:`strip_triangles` turns triangle strips into triangles in one pass.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["pack", "strip_triangles", "walk"]


@njit(cache=True)
def _count(buf, pos, size, signed, big):
    """The integer of ``size`` bytes at ``pos`` (either byte order)."""
    v = np.int64(0)
    for b in range(size):
        byte = np.int64(buf[pos + (size - 1 - b if big else b)])
        v |= byte << (8 * b)
    if signed and v >= (np.int64(1) << (8 * size - 1)):
        v -= np.int64(1) << (8 * size)
    return v


@njit(cache=True)
def walk(buf, start, n, sizes, csizes, csigned, big):
    """Row starts and list lengths of ``n`` rows from byte ``start``.

    Property ``q`` is a scalar of ``sizes[q]`` bytes when ``csizes[q] == 0``,
    else a list: a count of ``csizes[q]`` bytes (signed if ``csigned[q]``)
    and that many items of ``sizes[q]`` bytes. Returns ``(status, row, at,
    value, prop, end, starts, lens)``: status 0 with ``end`` the offset after
    the last row; 1 the file ends inside the count at ``at`` of row ``row``;
    2 row ``row`` (from ``at``) runs past the end; 3 the count at ``at`` of
    property ``prop`` is the negative ``value``.
    """
    size = buf.shape[0]
    nlists = 0
    for q in range(sizes.shape[0]):
        if csizes[q] > 0:
            nlists += 1
    starts = np.empty(n, dtype=np.int64)
    lens = np.empty((n, nlists), dtype=np.int64)
    pos = start
    for r in range(n):
        starts[r] = pos
        j = 0
        for q in range(sizes.shape[0]):
            if csizes[q] == 0:
                pos += sizes[q]
                continue
            if pos + csizes[q] > size:
                return 1, r, pos, 0, q, pos, starts, lens
            c = _count(buf, pos, csizes[q], csigned[q], big)
            if c < 0:
                return 3, r, pos, c, q, pos, starts, lens
            lens[r, j] = c
            j += 1
            pos += csizes[q] + c * sizes[q]
            if pos > size:  # a huge count: stop before the next count would be read
                return 2, r, starts[r], 0, q, pos, starts, lens
        if pos > size:
            return 2, r, starts[r], 0, 0, pos, starts, lens
    return 0, n, pos, 0, 0, pos, starts, lens


@njit(cache=True)
def pack(buf, starts, lens, sizes, csizes, q, row, out):
    """Copy the item bytes of list property ``q`` of rows ``row, row + 1, ...`` into ``out``.

    ``starts`` and ``lens`` are :func:`walk`'s row starts and list lengths,
    ``sizes``/``csizes`` its property sizes. Whole rows are copied while they
    fit (at least one row, so ``out`` must hold the longest). Returns the next
    row and the number of bytes written.
    """
    n = starts.shape[0]
    at = 0
    while row < n:
        pos = starts[row]
        j = 0
        for p in range(q):  # skip the properties before q
            if csizes[p] == 0:
                pos += sizes[p]
            else:
                pos += csizes[p] + lens[row, j] * sizes[p]
                j += 1
        pos += csizes[q]
        nbytes = lens[row, j] * sizes[q]
        if at + nbytes > out.shape[0]:
            break
        for b in range(nbytes):
            out[at + b] = buf[pos + b]
        at += nbytes
        row += 1
    return row, at


@njit(cache=True)
def strip_triangles(flat, k, nv):
    """Triangles of the strips ``flat`` (rows of ``k[r]`` entries, ``-1`` restarts).

    A strip ``v0 v1 v2 v3 ...`` gives ``(v0, v1, v2)``, ``(v2, v1, v3)``,
    ``(v2, v3, v4)``, ...: every second triangle has its first two corners
    swapped, so all keep the strip's orientation. Triangles with a repeated
    corner (the usual padding between strips) are dropped. Returns
    ``(F, position, row)``: ``(m, 3)`` int64 triangles and ``-1, -1``, or,
    at the first entry that is neither ``-1`` nor in ``[0, nv)``, an empty
    ``F``, its position in ``flat`` and its row.
    """
    n = flat.size
    out = np.empty((max(n - 2, 0), 3), dtype=np.int64)
    m = 0
    p = 0
    for r in range(k.size):
        end = p + k[r]
        begin = p  # where the current strip began
        while p < end:
            c = flat[p]
            if c == -1:
                begin = p + 1
            elif c < 0 or c >= nv:
                return out[:0], p, r
            else:
                t = p - begin - 2  # the triangle's number in its strip
                if t >= 0:
                    a = flat[p - 2]
                    b = flat[p - 1]
                    if t % 2 == 1:
                        a, b = b, a
                    if a != b and b != c and a != c:
                        out[m, 0] = a
                        out[m, 1] = b
                        out[m, 2] = c
                        m += 1
            p += 1
    return out[:m], -1, -1
