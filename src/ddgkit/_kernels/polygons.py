"""Compiled polygon tests and ear clipping for the triangulation (internal).

:func:`fan_safe` marks the polygons any fan triangulates correctly: no
repeated corner and (with positions) strictly convex in the best-fit plane,
i.e. with the Newell normal :math:`N = \\sum_i v_i \\times v_{i+1}` every
corner turns left, :math:`((v_i - v_{i-1}) \\times (v_{i+1} - v_i)) \\cdot N > 0`
(beyond rounding), and the turning angles add up to :math:`2 \\pi` (a
pentagram turns left at every corner but winds twice).

:func:`ddgkit.io.polygons` triangulates most polygons with NumPy (a fan from
one corner, or from the next when a fan diagonal would duplicate an edge of
the mesh); the rest -- non-convex polygons, polygons with a repeated vertex,
and polygons every fan of which duplicates an edge -- come here. Each is
clipped ear by ear in its own 2-D coordinates (its projection onto its
best-fit plane, oriented so that it runs counter-clockwise).

The ear cut at each step is the first corner, in polygon order from the
first remaining corner, in the best of these classes:

0. a strictly convex corner whose triangle holds no other remaining corner
   and whose new diagonal is no edge of the mesh and no diagonal already
   chosen (``taken`` holds the existing edge keys ``lo * n + hi``, sorted;
   the diagonals chosen here go into a hash table);
1. the same but the diagonal duplicates an edge (no better ear exists);
2. any strictly convex corner;
3. any corner (a degenerate polygon: collinear or repeated corners).

Each triangle keeps the polygon's corner order, hence its orientation. The
work is ``O(k^3)`` for a polygon of ``k`` corners (``k`` clips, each testing
up to ``k`` corners against up to ``k`` points), which is small for the few
polygons of a mesh file that reach this kernel.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit

__all__ = ["ear_clip", "fan_safe"]

_EMPTY = -1


@njit(cache=True)
def _slot(table, key):
    # linear probing; the multiplier spreads keys lo * n + hi over the table
    mask = table.size - 1
    h = (key * 0x9E3779B1) & mask
    while table[h] != _EMPTY and table[h] != key:
        h = (h + 1) & mask
    return h


@njit(cache=True)
def _known(taken, table, key):
    i = np.searchsorted(taken, key)
    if i < taken.size and taken[i] == key:
        return True
    return table[_slot(table, key)] == key


@njit(cache=True)
def _inside(ax, ay, bx, by, cx, cy, px, py):
    # closed triangle (a, b, c), counter-clockwise
    d1 = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
    d2 = (cx - bx) * (py - by) - (cy - by) * (px - bx)
    d3 = (ax - cx) * (py - cy) - (ay - cy) * (px - cx)
    return d1 >= 0.0 and d2 >= 0.0 and d3 >= 0.0


@njit(cache=True)
def fan_safe(flat, starts, counts, V, geometric):
    """Per polygon: no vertex listed twice and, if ``geometric``, strictly convex."""
    npoly = counts.size
    ok = np.ones(npoly, dtype=np.bool_)
    for p in range(npoly):
        s = starts[p]
        k = counts[p]
        for i in range(k):
            for j in range(i + 1, k):
                if flat[s + i] == flat[s + j]:
                    ok[p] = False
        if not ok[p] or not geometric:
            continue
        nx = 0.0
        ny = 0.0
        nz = 0.0
        for i in range(k):
            a = flat[s + i]
            b = flat[s + (i + 1) % k]
            nx += V[a, 1] * V[b, 2] - V[a, 2] * V[b, 1]
            ny += V[a, 2] * V[b, 0] - V[a, 0] * V[b, 2]
            nz += V[a, 0] * V[b, 1] - V[a, 1] * V[b, 0]
        nn = math.sqrt(nx * nx + ny * ny + nz * nz)
        if not nn > 0.0:
            ok[p] = False
            continue
        turn = 0.0
        for i in range(k):
            a = flat[s + (i - 1) % k]
            b = flat[s + i]
            c = flat[s + (i + 1) % k]
            ux = V[b, 0] - V[a, 0]
            uy = V[b, 1] - V[a, 1]
            uz = V[b, 2] - V[a, 2]
            wx = V[c, 0] - V[b, 0]
            wy = V[c, 1] - V[b, 1]
            wz = V[c, 2] - V[b, 2]
            sn = ((uy * wz - uz * wy) * nx + (uz * wx - ux * wz) * ny
                  + (ux * wy - uy * wx) * nz) / nn
            lu = math.sqrt(ux * ux + uy * uy + uz * uz)
            lw = math.sqrt(wx * wx + wy * wy + wz * wz)
            if not sn > 1e-12 * lu * lw:
                ok[p] = False
                break
            turn += math.atan2(sn, ux * wx + uy * wy + uz * wz)
        if ok[p] and turn > 3.0 * math.pi:
            ok[p] = False
    return ok


@njit(cache=True)
def ear_clip(flat, starts, counts, xy, taken, n):
    """Triangles of the polygons ``flat[starts[i]:starts[i] + counts[i]]``.

    ``xy`` holds each corner's 2-D coordinates (counter-clockwise polygons),
    ``taken`` the sorted keys ``lo * n + hi`` of the edges the mesh already
    has. Returns ``(sum(counts - 2), 3)`` triangles, polygon by polygon.
    """
    npoly = counts.size
    total = 0
    for p in range(npoly):
        total += counts[p] - 2
    out = np.empty((total, 3), dtype=np.int64)
    size = 16
    while size < 2 * total + 2:
        size *= 2
    table = np.full(size, _EMPTY, dtype=np.int64)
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
                        lo = min(u, w)
                        hi = max(u, w)
                        cls = 1 if (u == w or _known(taken, table, lo * n + hi)) else 0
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
            key = min(u, w) * n + max(u, w)
            table[_slot(table, key)] = key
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
