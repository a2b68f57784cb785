"""Compiled one-pass reader for the body of an ASCII OFF file (internal).

:func:`parse` reads the vertex and face lines that follow an OFF header
(which :mod:`ddgkit.io.off` parses and checks) straight from the file's
bytes, with no token arrays, in one pass. Like :mod:`.obj` it accepts only
what it reads exactly as the NumPy route of :mod:`ddgkit.io.off` does and
answers "not mine" (status 1) for everything else, which the caller then
reads with the NumPy route, so every error message comes from that route:

- coordinates as in :mod:`.text` (the fast path of ``strtod``; other decimal
  tokens are parsed afterwards by NumPy's own parser);
- faces ``k i_1 ... i_k`` with ``k >= 3`` (``k == 3`` unless polygons are
  asked for) and every index in ``[0, n)``;
- exactly as many content lines as the header declares; blank lines,
  ``#`` comments, CR or CRLF line ends, tabs, vertical tabs and form feeds
  are handled. Anything after a vertex's coordinates or a face's indices on
  its line (normals, colours) is skipped, as the NumPy route skips it.

The caller checks for NUL bytes first (the NumPy route refuses them even in
comments).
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
    next_line,
    parse_float,
    push_hard,
    resolve_hard,
    sign,
    skip_space,
)

__all__ = ["parse"]


@njit(cache=True)
def _index(buf, p, n):
    """(integer token at ``p``, position after it); position -1 when not mine."""
    neg, p = sign(buf, p, n)
    v, nd, p = digits(buf, p, n, 18)
    if nd == 0 or nd > 18 or (p < n and not is_end(buf[p])):
        return 0, -1
    return (-v if neg else v), p


@njit(cache=True)
def _fill(buf, start, X, flat, counts, polygons, pow10, cap):
    """Parse the body into ``X``, ``flat`` and ``counts``.

    Returns ``(status, flat, nflat, hard)``: status 0 or 1 (not mine);
    ``flat`` is grown (doubled) when polygons need more than its size.
    """
    n = buf.shape[0]
    nv, ncoord = X.shape
    nf = counts.shape[0]
    hard = hard_table()
    nh = 0
    iv = 0
    jf = 0
    nflat = 0
    p = start
    while p < n:
        q = skip_space(buf, p, n)
        if q >= n or is_end(buf[q]):  # a blank line or a comment
            p = next_line(buf, q, n)
            continue
        if iv < nv:
            for k in range(ncoord):
                q = skip_space(buf, q, n)
                if q >= n or is_end(buf[q]):
                    return 1, flat, 0, hard[:0]  # too few coordinates
                t0 = q
                q, is_hard = parse_float(buf, q, n, pow10, X[iv], k)
                if q < 0:
                    return 1, flat, 0, hard[:0]
                if is_hard:
                    hard, nh = push_hard(hard, nh, t0, q, ncoord * iv + k, cap)
                    if nh < 0:
                        return 1, flat, 0, hard[:0]
            iv += 1
        elif jf < nf:
            k, q = _index(buf, q, n)
            if q < 0 or k < 3 or (k != 3 and not polygons):
                return 1, flat, 0, hard[:0]
            if nflat + k > flat.shape[0]:
                grown = np.empty(max(2 * flat.shape[0], nflat + k), dtype=np.int64)
                grown[:nflat] = flat[:nflat]
                flat = grown
            for c in range(k):
                q = skip_space(buf, q, n)
                if q >= n or is_end(buf[q]):
                    return 1, flat, 0, hard[:0]  # fewer indices than declared
                idx, q = _index(buf, q, n)
                if q < 0 or idx < 0 or idx >= nv:
                    return 1, flat, 0, hard[:0]
                flat[nflat + c] = idx
            nflat += k
            counts[jf] = k
            jf += 1
        else:
            return 1, flat, 0, hard[:0]  # data after the last face
        p = next_line(buf, q, n)
    if iv < nv or jf < nf:
        return 1, flat, 0, hard[:0]  # fewer lines than the header declares
    return 0, flat, nflat, hard[:nh]


def parse(data, start, nv, nf, ncoord, polygons):
    """``(status, X, flat, counts)`` of the OFF body at byte ``start`` of ``data``.

    ``X`` is ``(nv, ncoord)`` as written (homogeneous coordinates not yet
    divided), ``flat`` the face indices one face after another and
    ``counts`` the corners of each face. Status 1 (and ``None``\\ s): read
    with the NumPy route. One pass, O(bytes); the arrays are allocated from
    the header's counts, which the caller has checked against the file size.
    """
    buf = np.frombuffer(data, dtype=np.uint8)
    X = np.empty((nv, ncoord))
    counts = np.empty(nf, dtype=np.int64)
    flat = np.empty(3 * nf, dtype=np.int64)
    status, flat, nflat, hard = _fill(buf, start, X, flat, counts, polygons, POW10,
                                      hard_cap(buf.shape[0]))
    if status != 0 or not resolve_hard(buf, hard, X.reshape(-1)):
        return 1, None, None, None
    return 0, X, flat[:nflat], counts
