"""Compiled local Delaunay fans of a point cloud (internal; ``ddgkit.pointcloud.laplacian``).

For every point its ``k`` neighbours, projected to its tangent plane, are
given as 2-D coordinates relative to the point (the origin). The triangles of
the planar Delaunay triangulation of ``{0} U {p_j}`` that contain the origin
are the fan of the origin's Voronoi neighbours: the Voronoi cell of 0 is
``{x : x . a_j <= 1}`` with ``a_j = 2 p_j / |p_j|^2``, whose edges are the
vertices of the convex hull of ``{0} U {a_j}`` other than 0 (polar duality).
Consecutive hull vertices ``(h, h')`` (counter-clockwise), neither of them the
origin, are the triangles ``(0, h, h')``; where the origin is on the hull its
two hull edges are the unbounded directions of its cell and give no triangle.
Andrew's monotone chain on ``k + 1`` points: O(k log k) per point (an
insertion sort, k is small).
"""

from __future__ import annotations

import numpy as np

from ._jit import njit

__all__ = ["local_fans", "project_neighbors", "neighbor_covariance", "tufted_cover"]


@njit(cache=True)
def _cross(ox, oy, ax, ay, bx, by):
    return (ax - ox) * (by - oy) - (ay - oy) * (bx - ox)


@njit(cache=True)
def neighbor_covariance(P, idx, C):
    """``C[i] = sum_j (p_j - p_i)(p_j - p_i)^T`` over the neighbours ``idx[i]``."""
    n, k = idx.shape
    for i in range(n):
        c00 = c01 = c02 = c11 = c12 = c22 = 0.0
        for j in range(k):
            q = idx[i, j]
            x = P[q, 0] - P[i, 0]
            y = P[q, 1] - P[i, 1]
            z = P[q, 2] - P[i, 2]
            c00 += x * x
            c01 += x * y
            c02 += x * z
            c11 += y * y
            c12 += y * z
            c22 += z * z
        C[i, 0, 0] = c00
        C[i, 0, 1] = c01
        C[i, 0, 2] = c02
        C[i, 1, 0] = c01
        C[i, 1, 1] = c11
        C[i, 1, 2] = c12
        C[i, 2, 0] = c02
        C[i, 2, 1] = c12
        C[i, 2, 2] = c22


@njit(cache=True)
def project_neighbors(P, idx, N, X):
    """``X[i, j]``: neighbour ``idx[i, j]`` relative to ``p_i`` in a tangent basis of ``N[i]``.

    The basis is ``bx = t x n / |t x n|``, ``by = n x bx`` with ``t = e_x``, or
    ``e_y`` where ``|n_x| > 0.9`` (any basis: the Delaunay triangulation is
    rotation invariant).
    """
    n, k = idx.shape
    for i in range(n):
        n0 = N[i, 0]
        n1 = N[i, 1]
        n2 = N[i, 2]
        if abs(n0) > 0.9:
            t0, t1, t2 = 0.0, 1.0, 0.0
        else:
            t0, t1, t2 = 1.0, 0.0, 0.0
        x0 = t1 * n2 - t2 * n1
        x1 = t2 * n0 - t0 * n2
        x2 = t0 * n1 - t1 * n0
        r = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
        x0 /= r
        x1 /= r
        x2 /= r
        y0 = n1 * x2 - n2 * x1
        y1 = n2 * x0 - n0 * x2
        y2 = n0 * x1 - n1 * x0
        for j in range(k):
            q = idx[i, j]
            d0 = P[q, 0] - P[i, 0]
            d1 = P[q, 1] - P[i, 1]
            d2 = P[q, 2] - P[i, 2]
            X[i, j, 0] = d0 * x0 + d1 * x1 + d2 * x2
            X[i, j, 1] = d0 * y0 + d1 * y1 + d2 * y2


@njit(cache=True)
def local_fans(X, rel_shift, tri, count):
    """Fill ``tri[i, t] = (a, b)`` (neighbour slots) and ``count[i]`` for every point.

    ``X`` (n, k, 2) projected neighbours; a neighbour closer to the origin than
    ``rel_shift`` times the farthest is moved by that much along ``x`` (a
    projection onto the point itself has no direction). ``tri`` (n, k, 2).
    """
    n, k, _ = X.shape
    m = k + 1
    ax = np.empty(m)
    ay = np.empty(m)
    order = np.empty(m, dtype=np.int64)
    hull = np.empty(2 * m + 1, dtype=np.int64)
    for i in range(n):
        far = 0.0
        for j in range(k):
            r = X[i, j, 0] * X[i, j, 0] + X[i, j, 1] * X[i, j, 1]
            if r > far:
                far = r
        far = np.sqrt(far)
        # slot 0 is the origin, slot j + 1 neighbour j
        ax[0] = 0.0
        ay[0] = 0.0
        for j in range(k):
            x = X[i, j, 0]
            y = X[i, j, 1]
            if x * x + y * y < (rel_shift * far) ** 2:
                x += rel_shift * far
            r = x * x + y * y
            ax[j + 1] = 2.0 * x / r
            ay[j + 1] = 2.0 * y / r
        # sort by (x, y): insertion sort
        for j in range(m):
            order[j] = j
        for j in range(1, m):
            v = order[j]
            q = j - 1
            while q >= 0 and (ax[order[q]] > ax[v]
                              or (ax[order[q]] == ax[v] and ay[order[q]] > ay[v])):
                order[q + 1] = order[q]
                q -= 1
            order[q + 1] = v
        # monotone chain, counter-clockwise, collinear points dropped
        h = 0
        for j in range(m):
            v = order[j]
            while h >= 2 and _cross(ax[hull[h - 2]], ay[hull[h - 2]], ax[hull[h - 1]],
                                    ay[hull[h - 1]], ax[v], ay[v]) <= 0.0:
                h -= 1
            hull[h] = v
            h += 1
        lower = h + 1
        for j in range(m - 2, -1, -1):
            v = order[j]
            while h >= lower and _cross(ax[hull[h - 2]], ay[hull[h - 2]], ax[hull[h - 1]],
                                        ay[hull[h - 1]], ax[v], ay[v]) <= 0.0:
                h -= 1
            hull[h] = v
            h += 1
        h -= 1  # the last point repeats the first
        c = 0
        for t in range(h):
            a = hull[t]
            b = hull[(t + 1) % h]
            if a != 0 and b != 0:
                tri[i, c, 0] = a - 1
                tri[i, c, 1] = b - 1
                c += 1
        count[i] = c


@njit(cache=True)
def tufted_cover(F, P, factor, gc_order, l_out, T):
    """Mollified side lengths ``l_out`` (m, 3) and the cover's twins ``T`` (6 m,).

    Side ``3 f + k`` runs from ``F[f, k+1]`` to ``F[f, k+2]``; its copy in the
    reversed face ``f + m`` is side ``3 (f + m) + (0, 2, 1)[k]``. The sides are
    grouped by edge (a counting sort by the low vertex, then by the high one,
    stable in side order); around each edge the slots are ordered by
    decreasing angle about the axis (low -> high, or the first side's
    direction with ``gc_order``), equal angles by side order (or
    geometry-central's order: the first side, then the others backwards), and
    the side of slot ``i`` that runs along the axis is glued to the side of
    slot ``i + 1`` that runs against it. Mollification: every length grows by
    ``max(0, max_f delta - (l_a + l_b - l_c))``, ``delta = factor * mean edge``.
    """
    m = F.shape[0]
    n = P.shape[0]
    H = 3 * m
    A = np.empty(H, dtype=np.int64)
    B = np.empty(H, dtype=np.int64)
    for f in range(m):
        for k in range(3):
            A[3 * f + k] = F[f, (k + 1) % 3]
            B[3 * f + k] = F[f, (k + 2) % 3]
    # counting sort of the sides by their low vertex
    start = np.zeros(n + 1, dtype=np.int64)
    for h in range(H):
        start[min(A[h], B[h]) + 1] += 1
    for v in range(n):
        start[v + 1] += start[v]
    fill = start[:-1].copy()
    S = np.empty(H, dtype=np.int64)
    for h in range(H):
        lo = min(A[h], B[h])
        S[fill[lo]] = h
        fill[lo] += 1
    # within a low vertex, by the high vertex (insertion sort, stable)
    for v in range(n):
        for i in range(start[v] + 1, start[v + 1]):
            h = S[i]
            key = max(A[h], B[h])
            j = i - 1
            while j >= start[v] and max(A[S[j]], B[S[j]]) > key:
                S[j + 1] = S[j]
                j -= 1
            S[j + 1] = h
    # edge groups: their starts in S and the edge length
    gstart = np.empty(H + 1, dtype=np.int64)
    ne = 0
    for i in range(H):
        if i == 0:
            gstart[ne] = i
            ne += 1
        else:
            h0 = S[i - 1]
            h1 = S[i]
            if min(A[h0], B[h0]) != min(A[h1], B[h1]) or max(A[h0], B[h0]) != max(A[h1], B[h1]):
                gstart[ne] = i
                ne += 1
    gstart[ne] = H
    total = 0.0
    for e in range(ne):
        h = S[gstart[e]]
        dx = P[A[h], 0] - P[B[h], 0]
        dy = P[A[h], 1] - P[B[h], 1]
        dz = P[A[h], 2] - P[B[h], 2]
        le = np.sqrt(dx * dx + dy * dy + dz * dz)
        total += le
        for i in range(gstart[e], gstart[e + 1]):
            s = S[i]
            l_out[s // 3, s % 3] = le
    if factor > 0.0 and m > 0:
        delta = factor * total / ne
        eps = 0.0
        for f in range(m):
            for k in range(3):
                x = delta - (l_out[f, (k + 1) % 3] + l_out[f, (k + 2) % 3] - l_out[f, k])
                if x > eps:
                    eps = x
        if eps > 0.0:
            for f in range(m):
                for k in range(3):
                    l_out[f, k] += eps
    rev = (0, 2, 1)
    cap = 0
    for e in range(ne):
        c = gstart[e + 1] - gstart[e]
        if c > cap:
            cap = c
    ang = np.empty(cap)
    rank = np.empty(cap, dtype=np.int64)
    slot = np.empty(cap, dtype=np.int64)
    for e in range(ne):
        g0 = gstart[e]
        c = gstart[e + 1] - g0
        first = S[g0]
        if gc_order:
            tail = A[first]
            tip = B[first]
        else:
            tail = min(A[first], B[first])
            tip = max(A[first], B[first])
        ax0 = P[tip, 0] - P[tail, 0]
        ax1 = P[tip, 1] - P[tail, 1]
        ax2 = P[tip, 2] - P[tail, 2]
        r = np.sqrt(ax0 * ax0 + ax1 * ax1 + ax2 * ax2)
        ax0 /= r
        ax1 /= r
        ax2 /= r
        if abs(ax0) > 0.9:
            t0, t1, t2 = 0.0, 1.0, 0.0
        else:
            t0, t1, t2 = 1.0, 0.0, 0.0
        # b0 = t x ax, b1 = ax x b0
        b00 = t1 * ax2 - t2 * ax1
        b01 = t2 * ax0 - t0 * ax2
        b02 = t0 * ax1 - t1 * ax0
        r = np.sqrt(b00 * b00 + b01 * b01 + b02 * b02)
        b00 /= r
        b01 /= r
        b02 /= r
        b10 = ax1 * b02 - ax2 * b01
        b11 = ax2 * b00 - ax0 * b02
        b12 = ax0 * b01 - ax1 * b00
        for p in range(c):
            s = S[g0 + p]
            o = F[s // 3, s % 3]
            v0 = P[o, 0] - P[tail, 0]
            v1 = P[o, 1] - P[tail, 1]
            v2 = P[o, 2] - P[tail, 2]
            ang[p] = np.arctan2(v0 * b10 + v1 * b11 + v2 * b12, v0 * b00 + v1 * b01 + v2 * b02)
            if gc_order:
                rank[p] = 0 if p == 0 else c - p
            else:
                rank[p] = p
            slot[p] = p
        # decreasing angle, then increasing rank (insertion sort: c is small)
        for i in range(1, c):
            q = slot[i]
            j = i - 1
            while j >= 0 and (ang[slot[j]] < ang[q]
                              or (ang[slot[j]] == ang[q] and rank[slot[j]] > rank[q])):
                slot[j + 1] = slot[j]
                j -= 1
            slot[j + 1] = q
        for i in range(c):
            s = S[g0 + slot[i]]
            s2 = S[g0 + slot[(i + 1) % c]]
            back = 3 * (s // 3 + m) + rev[s % 3]
            along = s if A[s] == tail else back
            back2 = 3 * (s2 // 3 + m) + rev[s2 % 3]
            against = back2 if A[s2] == tail else s2
            T[along] = against
            T[against] = along
