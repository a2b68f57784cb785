"""Compiled polygon triangulation: convexity test, fan choice, ear clipping (internal).

:func:`fan_safe` marks the polygons any fan triangulates correctly: no
repeated corner and (with positions) strictly convex in the best-fit plane,
i.e. with the Newell normal :math:`N = \\sum_i v_i \\times v_{i+1}` every
corner turns left, :math:`((v_i - v_{i-1}) \\times (v_{i+1} - v_i)) \\cdot N > 0`
(beyond rounding), and the turning angles add up to :math:`2 \\pi` (a
pentagram turns left at every corner but winds twice).

The edges of the mesh, which a diagonal must not repeat, and the diagonals
are held as rows by their lower vertex (:func:`edge_rows`, a counting sort
in O(corners)): ``nbr[off[lo]:off[lo + 1]]`` holds, sorted, ``8 hi + code``
for every polygon side ``(lo, hi)`` (code :data:`SIDE`, duplicates kept)
and a reserved slot (code :data:`FREE`) for every diagonal of the fan from
a polygon's first corner, the one most polygons take. The first entry of a
key decides: a side, or the diagonal's state, which the fan rounds and the
ear clipper update in place (:data:`CHOSEN`, or :data:`PROPOSED` plus the
round in which a losing polygon proposed it). A diagonal without a slot
(another fan, an ear) lives in an open-addressing hash table of keys ``lo *
n + hi`` with the same codes.

:func:`fan_rounds` gives every fan-safe polygon the first of its fans from
corners 0, 1, 2, 3 whose diagonals are no edge, no diagonal chosen before,
and no diagonal proposed by a polygon of lower index in the same round; the
rest -- non-convex polygons, polygons with a repeated vertex, and polygons
every fan of which duplicates an edge -- go to :func:`ear_clip`. Each is
clipped ear by ear in its own 2-D coordinates (its projection onto its
best-fit plane, oriented so that it runs counter-clockwise).

The ear cut at each step is the first corner, in polygon order from the
first remaining corner, in the best of these classes:

0. a strictly convex corner whose triangle holds no other remaining corner
   and whose new diagonal is no edge of the mesh and no diagonal already
   chosen (by a fan or by an earlier ear);
1. the same but the diagonal duplicates an edge (no better ear exists);
2. any strictly convex corner;
3. any corner (a degenerate polygon: collinear or repeated corners).

Each triangle keeps the polygon's corner order, hence its orientation. The
work is ``O(k^3)`` for a polygon of ``k`` corners (``k`` clips, each testing
up to ``k`` corners against up to ``k`` points), which is small for the few
polygons of a mesh file that reach this kernel. :func:`fill` writes the
triangles of all polygons, fans and clipped ones, in polygon order.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit

__all__ = ["ear_clip", "edge_rows", "fan_rounds", "fan_safe", "fill"]

#: rows of at most this many entries are sorted by insertion
_SHORT_ROW = 16


# -- the table of edges and diagonals ------------------------------------------------------

#: entry codes (the low 3 bits of an entry of ``nbr``): a polygon side, a reserved
#: diagonal slot not yet used, a chosen diagonal, a key proposed (not chosen) in round r
SIDE = 0
FREE = 1
CHOSEN = 2
PROPOSED = 3
_EMPTY = -1


@njit(cache=True)
def _lower(off, nbr, lo, x):
    """First index of row ``lo`` whose entry is at least ``x`` (rows sort by ``hi``)."""
    a = np.int64(off[lo])
    b = np.int64(off[lo + 1])
    while a < b:
        m = (a + b) >> 1
        if nbr[m] < x:
            a = m + 1
        else:
            b = m
    return a


@njit(cache=True)
def _slot(keys, key):
    # linear probing; the multiplier spreads keys lo * n + hi over the table
    h = (np.uint64(key) * np.uint64(0x9E3779B97F4A7C15)) >> np.uint64(20)
    i = np.int64(h % np.uint64(keys.size))
    while keys[i] != _EMPTY and keys[i] != key:
        i = i + 1 if i + 1 < keys.size else np.int64(0)
    return i


@njit(cache=True)
def _new_table(entries):
    """Keys and codes for ``entries`` keys at load at most 1/2."""
    size = 2 * entries + 17
    return np.full(size, _EMPTY, dtype=np.int64), np.zeros(size, dtype=np.int8)


@njit(cache=True)
def _room(keys, codes, entries):
    """The table, rehashed to twice the size if ``entries`` keys would fill over half."""
    if keys.size >= 2 * entries + 17:
        return keys, codes
    nk, nc = _new_table(2 * entries)
    for i in range(keys.size):
        if keys[i] != _EMPTY:
            j = _slot(nk, keys[i])
            nk[j] = keys[i]
            nc[j] = codes[i]
    return nk, nc


@njit(cache=True)
def _code(off, nbr, keys, codes, lo, hi, n):
    """The code of the key ``(lo, hi)``: SIDE, FREE (nothing yet), CHOSEN or PROPOSED + r."""
    i = _lower(off, nbr, lo, 8 * hi)
    if i < off[lo + 1] and nbr[i] >> 3 == hi:
        return nbr[i] & 7
    j = _slot(keys, lo * n + hi)
    return FREE if keys[j] == _EMPTY else codes[j]


@njit(cache=True)
def _mark(off, nbr, keys, codes, used, lo, hi, n, code):
    """Give ``(lo, hi)`` (no side) the ``code``: in its reserved slot, else in the hash table.

    Returns the table (grown if needed) and its number of keys.
    """
    i = _lower(off, nbr, lo, 8 * hi)
    if i < off[lo + 1] and nbr[i] >> 3 == hi:
        nbr[i] = 8 * hi + code
        return keys, codes, used
    key = lo * n + hi
    j = _slot(keys, key)
    if keys[j] == _EMPTY:
        keys, codes = _room(keys, codes, used + 1)
        j = _slot(keys, key)
        keys[j] = key
        used += 1
    codes[j] = code
    return keys, codes, used


# -- convexity -----------------------------------------------------------------------------


@njit(cache=True)
def fan_safe(flat, counts, V, geometric):
    """Per polygon of more than 3 corners: no vertex listed twice and, if ``geometric``,
    strictly convex (False for triangles, which need no diagonal)."""
    npoly = counts.size
    ok = np.zeros(npoly, dtype=np.bool_)
    kmax = 3
    for p in range(npoly):
        kmax = max(kmax, counts[p])
    P = np.empty((kmax, 3))
    E = np.empty((kmax, 4))  # sides P[i] -> P[i + 1] and their lengths
    s = 0
    for p in range(npoly):
        k = counts[p]
        s0 = s
        s += k
        if k <= 3:
            continue
        good = True
        for i in range(k):
            for j in range(i + 1, k):
                if flat[s0 + i] == flat[s0 + j]:
                    good = False
        if good and geometric:
            good = _convex(flat, s0, k, V, P, E)
        ok[p] = good
    return ok


@njit(cache=True)
def _convex(flat, s, k, V, P, E):
    for i in range(k):
        v = flat[s + i]
        P[i, 0] = V[v, 0]
        P[i, 1] = V[v, 1]
        P[i, 2] = V[v, 2]
    nx = 0.0
    ny = 0.0
    nz = 0.0
    for i in range(k):
        b = i + 1 if i + 1 < k else 0
        nx += P[i, 1] * P[b, 2] - P[i, 2] * P[b, 1]
        ny += P[i, 2] * P[b, 0] - P[i, 0] * P[b, 2]
        nz += P[i, 0] * P[b, 1] - P[i, 1] * P[b, 0]
        ex = P[b, 0] - P[i, 0]
        ey = P[b, 1] - P[i, 1]
        ez = P[b, 2] - P[i, 2]
        E[i, 0] = ex
        E[i, 1] = ey
        E[i, 2] = ez
        E[i, 3] = ex * ex + ey * ey + ez * ez  # squared length
    if _clearly_convex(k, E, nx, ny, nz):
        return True
    nn = math.sqrt(nx * nx + ny * ny + nz * nz)
    if not nn > 0.0:
        return False
    # every corner turns left (u: the side into corner i, w: the side out of it), and
    # the turning angles add up to less than 3 pi
    turn = 0.0
    for i in range(k):
        a = i - 1 if i > 0 else k - 1
        ux, uy, uz = E[a, 0], E[a, 1], E[a, 2]
        wx, wy, wz = E[i, 0], E[i, 1], E[i, 2]
        sn = ((uy * wz - uz * wy) * nx + (uz * wx - ux * wz) * ny
              + (ux * wy - uy * wx) * nz) / nn
        if not sn > 1e-12 * math.sqrt(E[a, 3]) * math.sqrt(E[i, 3]):
            return False
        turn += math.atan2(sn, ux * wx + uy * wy + uz * wz)
    return not turn > 3.0 * math.pi


@njit(cache=True)
def _clearly_convex(k, E, nx, ny, nz):
    """A sufficient test for :func:`_convex`, without roots, divisions or arc tangents.

    With ``c = (u x w) . N`` (``N`` the Newell normal), the exact test at a
    corner is ``c / |N| > 1e-12 |u| |w|``; ``c > 0`` and ``c^2 > 4e-24 |u|^2
    |w|^2 |N|^2`` imply it with a factor 2 to spare for rounding. The corner
    turns by ``atan2(c / |N|, u . w) <= pi/2 + t``, ``t = max(0, -u . w) |N| /
    c``; with every ``t`` below ``(2.8 pi - k pi / 2) / k`` the turns add up to
    at most 2.8 pi, under the exact test's 3 pi (never for ``k >= 6``). False
    means "not known", not "not convex". Squared side lengths are ``E[:, 3]``.
    """
    cap = (2.8 * math.pi - 0.5 * k * math.pi) / k  # the bound on each t, 0.1 pi to spare
    if not cap > 0.0:
        return False
    nn2 = nx * nx + ny * ny + nz * nz
    for i in range(k):
        a = i - 1 if i > 0 else k - 1
        ux, uy, uz = E[a, 0], E[a, 1], E[a, 2]
        wx, wy, wz = E[i, 0], E[i, 1], E[i, 2]
        c = (uy * wz - uz * wy) * nx + (uz * wx - ux * wz) * ny + (ux * wy - uy * wx) * nz
        if not (c > 0.0 and c * c > 4e-24 * E[a, 3] * E[i, 3] * nn2):
            return False
        dot = ux * wx + uy * wy + uz * wz
        if dot < 0.0 and not dot * dot * nn2 < cap * cap * c * c:
            return False
    return True


# -- edges and fans ------------------------------------------------------------------------


@njit(cache=True)
def edge_rows(flat, counts, ok, off, nbr):
    """Fill ``off`` (zeros, ``n + 1`` entries) and ``nbr``: the rows of the sides and slots.

    A side ``(a, b)``, ``a != b``, of any polygon puts ``8 max(a, b) + SIDE``
    into the row of ``min(a, b)``; every diagonal ``(v_0, v_j)`` of the fan
    from the first corner of a polygon with ``ok`` reserves a slot ``8 hi +
    FREE`` (the fan most polygons take). Rows are sorted. Returns the number
    of entries (``nbr`` needs at least that many). O(entries) plus the
    sorts of the rows.
    """
    npoly = counts.size
    n = off.size - 1
    for sweep in range(2):  # count the entries of each row, then place them
        s = 0
        for p in range(npoly):
            k = counts[p]
            for i in range(k):
                a = flat[s + i]
                b = flat[s + i + 1] if i + 1 < k else flat[s]
                if a != b:
                    lo = min(a, b)
                    if sweep == 0:
                        off[lo + 1] += 1
                    else:  # off[lo] runs through row lo, ending at the next row's start
                        nbr[off[lo]] = 8 * max(a, b) + SIDE
                        off[lo] += 1
            if ok[p]:
                u = flat[s]
                for j in range(2, k - 1):
                    w = flat[s + j]
                    lo = min(u, w)
                    if sweep == 0:
                        off[lo + 1] += 1
                    else:
                        nbr[off[lo]] = 8 * max(u, w) + FREE
                        off[lo] += 1
            s += k
        if sweep == 0:
            for v in range(n):
                off[v + 1] += off[v]
    for v in range(n, 0, -1):
        off[v] = off[v - 1]
    off[0] = 0
    for v in range(n):
        a = np.int64(off[v])
        b = np.int64(off[v + 1])
        if b - a > _SHORT_ROW:
            nbr[a:b].sort()
        else:
            for i in range(a + 1, b):
                x = nbr[i]
                j = i - 1
                while j >= a and nbr[j] > x:
                    nbr[j + 1] = nbr[j]
                    j -= 1
                nbr[j + 1] = x
    return off[n]


@njit(cache=True)
def fan_rounds(flat, counts, ok, off, nbr, n, rounds):
    """The fan corner of each polygon (-1: none) and the hash table of diagonals.

    In round ``r`` every polygon with ``ok``, no fan yet and more than ``r``
    corners proposes its fan from corner ``r``, whose diagonals are
    ``(v_r, v_{r+j})``, ``j = 2 .. k-2``. It takes that fan if no diagonal is
    a side, a diagonal chosen before, or proposed in this round by a polygon
    of lower index. The codes go into the reserved slots of ``nbr``, and for
    keys without one into the returned hash table ``(keys, codes, used)``.
    """
    npoly = counts.size
    rot = np.full(npoly, -1, dtype=np.int8)
    kmax = 0
    for p in range(npoly):
        kmax = max(kmax, counts[p])
    keys, codes = _new_table(0)
    used = 0
    at = np.empty(kmax, dtype=np.int64)  # where each diagonal's key sits in nbr (-1: not)
    for r in range(min(rounds, kmax)):
        cand = 0
        mine = PROPOSED + r
        s = 0
        for p in range(npoly):
            k = counts[p]
            s0 = s
            s += k
            if not ok[p] or rot[p] >= 0 or r >= k:
                continue
            cand += 1
            u = flat[s0 + r]
            free = True
            for j in range(2, k - 1):
                c = r + j
                w = flat[s0 + (c - k if c >= k else c)]
                lo = min(u, w)
                hi = max(u, w)
                i = _lower(off, nbr, lo, 8 * hi)
                if i < off[lo + 1] and nbr[i] >> 3 == hi:
                    at[j] = i
                    c = nbr[i] & 7
                else:
                    at[j] = -1
                    c = _code(off, nbr, keys, codes, lo, hi, n)
                if c == SIDE or c == CHOSEN or c == mine:
                    free = False
                    break
            for j in range(2, k - 1):  # the keys taken, or proposed by this loser
                c = r + j
                w = flat[s0 + (c - k if c >= k else c)]
                lo = min(u, w)
                hi = max(u, w)
                if free and at[j] >= 0:  # the usual case: a reserved slot
                    nbr[at[j]] = 8 * hi + CHOSEN
                    continue
                c = CHOSEN if free else _code(off, nbr, keys, codes, lo, hi, n)
                if c != SIDE and (free or c != CHOSEN):
                    keys, codes, used = _mark(off, nbr, keys, codes, used, lo, hi, n,
                                              CHOSEN if free else mine)
            if free:
                rot[p] = r
        if cand == 0:
            break
    return rot, keys, codes, used


@njit(cache=True)
def fill(flat, counts, rot, ear, F):
    """Write the triangles of every polygon into ``F``, polygon by polygon.

    A triangle stays as it is, a polygon with ``rot >= 0`` is the fan
    ``(v_r, v_{r+j}, v_{r+j+1})``, ``j = 1 .. k-2``, and the others take
    their triangles from ``ear`` in order.
    """
    npoly = counts.size
    t = 0
    e = 0
    s = 0
    for p in range(npoly):
        k = counts[p]
        if k == 3:
            F[t, 0] = flat[s]
            F[t, 1] = flat[s + 1]
            F[t, 2] = flat[s + 2]
            t += 1
        elif rot[p] >= 0:
            r = np.int64(rot[p])
            for j in range(1, k - 1):
                F[t, 0] = flat[s + r]
                F[t, 1] = flat[s + (r + j) % k]
                F[t, 2] = flat[s + (r + j + 1) % k]
                t += 1
        else:
            for _ in range(k - 2):
                F[t, 0] = ear[e, 0]
                F[t, 1] = ear[e, 1]
                F[t, 2] = ear[e, 2]
                t += 1
                e += 1
        s += k
    return t


# -- ear clipping --------------------------------------------------------------------------


@njit(cache=True)
def _inside(ax, ay, bx, by, cx, cy, px, py):
    # closed triangle (a, b, c), counter-clockwise
    d1 = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
    d2 = (cx - bx) * (py - by) - (cy - by) * (px - bx)
    d3 = (ax - cx) * (py - cy) - (ay - cy) * (px - cx)
    return d1 >= 0.0 and d2 >= 0.0 and d3 >= 0.0


@njit(cache=True)
def ear_clip(flat, starts, counts, xy, off, nbr, keys, codes, used, n):
    """Triangles of the polygons ``flat[starts[i]:starts[i] + counts[i]]``.

    ``xy`` holds each corner's 2-D coordinates (counter-clockwise polygons),
    ``off``/``nbr`` and ``keys``/``codes``/``used`` the sides and diagonals of
    :func:`edge_rows` and :func:`fan_rounds` (the diagonals cut here are
    added as chosen). Returns ``(sum(counts - 2), 3)`` triangles, polygon by
    polygon.
    """
    npoly = counts.size
    total = 0
    for p in range(npoly):
        total += counts[p] - 2
    out = np.empty((total, 3), dtype=np.int64)
    kmax = 3
    for p in range(npoly):
        kmax = max(kmax, counts[p])
    prev = np.empty(kmax, dtype=np.int64)
    nxt = np.empty(kmax, dtype=np.int64)
    t = 0
    for p in range(npoly):
        s = starts[p]
        k = counts[p]
        for i in range(k):
            prev[i] = (i - 1) % k
            nxt[i] = (i + 1) % k
        first = 0
        left = k
        while left > 3:
            best = -1
            best_class = 4
            i = first
            for _ in range(left):
                a = prev[i]
                c = nxt[i]
                ax, ay = xy[s + a, 0], xy[s + a, 1]
                bx, by = xy[s + i, 0], xy[s + i, 1]
                cx, cy = xy[s + c, 0], xy[s + c, 1]
                cross = (bx - ax) * (cy - by) - (by - ay) * (cx - bx)
                cls = 3
                if cross > 0.0:
                    cls = 2
                    empty = True
                    j = nxt[c]
                    while j != a:
                        px, py = xy[s + j, 0], xy[s + j, 1]
                        same = ((px == ax and py == ay) or (px == bx and py == by)
                                or (px == cx and py == cy))
                        if not same and _inside(ax, ay, bx, by, cx, cy, px, py):
                            empty = False
                            break
                        j = nxt[j]
                    if empty:
                        u = flat[s + a]
                        w = flat[s + c]
                        known = u == w
                        if not known:
                            c = _code(off, nbr, keys, codes, min(u, w), max(u, w), n)
                            known = c == SIDE or c == CHOSEN
                        cls = 1 if known else 0
                if cls < best_class:
                    best_class = cls
                    best = i
                    if cls == 0:
                        break
                i = nxt[i]
            a = prev[best]
            c = nxt[best]
            out[t, 0] = flat[s + a]
            out[t, 1] = flat[s + best]
            out[t, 2] = flat[s + c]
            t += 1
            u = flat[s + a]
            w = flat[s + c]
            if u != w and _code(off, nbr, keys, codes, min(u, w), max(u, w), n) != SIDE:
                keys, codes, used = _mark(off, nbr, keys, codes, used, min(u, w), max(u, w), n,
                                          CHOSEN)
            nxt[a] = c
            prev[c] = a
            first = a  # the next ear is most likely next to this one
            left -= 1
        a = prev[first]
        c = nxt[first]
        out[t, 0] = flat[s + a]
        out[t, 1] = flat[s + first]
        out[t, 2] = flat[s + c]
        t += 1
    return out
