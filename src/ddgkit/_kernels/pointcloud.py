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

__all__ = ["local_fans"]


@njit(cache=True)
def _cross(ox, oy, ax, ay, bx, by):
    return (ax - ox) * (by - oy) - (ay - oy) * (bx - ox)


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
