"""Compiled ball sums of the normal-cycle curvature measure (internal).

For every vertex ``v`` with ball radius ``r[v]``, a breadth-first walk from
``v`` over the vertices inside the ball visits every edge with an end inside
(each once, by a stamp array), clips the edge segment to the ball and adds

* ``w_e * beta_e * |e ∩ B| * e_hat e_hat^T`` (six entries of the symmetric
  3 x 3 tensor, ``T[v]``), and
* ``w_e * area_e * |e ∩ B| / |e|`` (``area[v]``),

where ``area_e`` is the edge's share of its faces' area and ``w_e`` is 1
(``smooth`` False) or ``(1 - d^2 / r^2)^2`` with ``d`` the distance from
``v`` to the midpoint of ``e ∩ B`` (``smooth`` True); with ``taper`` also times
``s^2 (3 - 2 s)``, ``s = min(1, d_b / r)``, ``d_b`` the distance to the
boundary (``dist``, per vertex, linear along the edge) at that midpoint. Inputs are trusted:
``V`` (n, 3) float64, ``E`` (e, 2) int64, ``ptr`` (n + 1,) and ``adj`` (2e,)
int64 the vertex-to-edge incidence in CSR form, ``beta``, ``area_e`` (e,)
float64, ``r``, ``dist`` (n,) float64, ``T`` (n, 6) and ``area`` (n,) float64 outputs.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit


@njit(cache=True, inline="always")
def _clip_mid(ax, ay, az, dx, dy, dz, r2):
    # (fraction inside |x| <= r, squared distance of the inside part's midpoint, its parameter)
    A = dx * dx + dy * dy + dz * dz
    if A <= 0.0:
        return 0.0, 0.0, 0.0
    B = ax * dx + ay * dy + az * dz
    C = ax * ax + ay * ay + az * az - r2
    disc = B * B - A * C
    if disc <= 0.0:
        return 0.0, 0.0, 0.0
    s = math.sqrt(disc)
    t0 = max((-B - s) / A, 0.0)
    t1 = min((-B + s) / A, 1.0)
    if t1 <= t0:
        return 0.0, 0.0, 0.0
    tm = 0.5 * (t0 + t1)
    mx = ax + tm * dx
    my = ay + tm * dy
    mz = az + tm * dz
    return t1 - t0, mx * mx + my * my + mz * mz, tm


@njit(cache=True)
def ball_sums(V, E, ptr, adj, beta, area_e, r, smooth, dist, taper, T, area):
    """Sum the clipped, weighted edge tensor and area of every ball, O(sum of ball sizes)."""
    n = V.shape[0]
    ne = E.shape[0]
    vstamp = np.full(n, -1, dtype=np.int64)
    estamp = np.full(ne, -1, dtype=np.int64)
    stack = np.empty(n, dtype=np.int64)
    for v in range(n):
        px = V[v, 0]
        py = V[v, 1]
        pz = V[v, 2]
        r2 = r[v] * r[v]
        if not r2 > 0.0:  # an empty ball (zero radius: all edges at v have length 0)
            for q6 in range(6):
                T[v, q6] = 0.0
            area[v] = 0.0
            continue
        stack[0] = v
        top = 1
        vstamp[v] = v
        t0 = 0.0
        t1 = 0.0
        t2 = 0.0
        t3 = 0.0
        t4 = 0.0
        t5 = 0.0
        a = 0.0
        while top > 0:
            top -= 1
            w = stack[top]
            for k in range(ptr[w], ptr[w + 1]):
                e = adj[k]
                if estamp[e] == v:
                    continue
                estamp[e] = v
                i = E[e, 0]
                j = E[e, 1]
                ax = V[i, 0] - px
                ay = V[i, 1] - py
                az = V[i, 2] - pz
                dx = V[j, 0] - V[i, 0]
                dy = V[j, 1] - V[i, 1]
                dz = V[j, 2] - V[i, 2]
                bx = ax + dx
                by = ay + dy
                bz = az + dz
                di = ax * ax + ay * ay + az * az
                dj = bx * bx + by * by + bz * bz
                l2 = dx * dx + dy * dy + dz * dz
                if l2 <= 0.0:  # a zero-length edge holds no measure
                    frac = 0.0
                    dm = 0.0
                    tm = 0.0
                elif di < r2 and dj < r2:  # wholly inside: no clipping
                    frac = 1.0
                    mx = ax + 0.5 * dx
                    my = ay + 0.5 * dy
                    mz = az + 0.5 * dz
                    dm = mx * mx + my * my + mz * mz
                    tm = 0.5
                else:
                    frac, dm, tm = _clip_mid(ax, ay, az, dx, dy, dz, r2)
                if smooth and frac > 0.0:
                    q = 1.0 - dm / r2
                    frac *= q * q
                    if taper:
                        # boundary taper: s^2 (3 - 2 s), s = min(1, d / r), d the distance
                        # to the boundary interpolated to the midpoint
                        sb = ((1.0 - tm) * dist[i] + tm * dist[j]) / r[v]
                        if sb < 1.0:
                            frac *= sb * sb * (3.0 - 2.0 * sb)
                if frac > 0.0:
                    a += area_e[e] * frac
                    # beta |e ∩ B| e_hat e_hat^T = beta frac (d d^T) / |d|
                    c = beta[e] * frac / math.sqrt(l2)
                    t0 += c * dx * dx
                    t1 += c * dx * dy
                    t2 += c * dx * dz
                    t3 += c * dy * dy
                    t4 += c * dy * dz
                    t5 += c * dz * dz
                if i == w:
                    x = j
                    dx2 = dj
                else:
                    x = i
                    dx2 = di
                if vstamp[x] != v and dx2 < r2:
                    vstamp[x] = v
                    stack[top] = x
                    top += 1
        T[v, 0] = t0
        T[v, 1] = t1
        T[v, 2] = t2
        T[v, 3] = t3
        T[v, 4] = t4
        T[v, 5] = t5
        area[v] = a
