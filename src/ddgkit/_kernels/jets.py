"""Compiled least-squares fits of osculating jets, one small problem per vertex (internal).

:func:`k_rings` gathers the k-rings, :func:`ball_rings` the connected parts of
balls. For each vertex ``w = verts[t]`` with
neighbours ``idx[ptr[rows[t]]:ptr[rows[t] + 1]]`` (its k-ring, ``w`` included)
:func:`jet_fit` writes the neighbours in the frame ``(u[w], v[w], N[w])`` at
``V[w]``, divides them by the largest tangential distance ``s`` and fits the
degree-``d`` height function ``z = sum c_ij x^i y^j`` by least squares through
the normal equations, solved by a Cholesky factorisation. The Cholesky pivots
are the diagonal of the R factor of the Vandermonde matrix (up to sign), so a
fit counts as rank deficient when one is at most ``rank_rtol`` times the
largest. Outputs per vertex: ``out[t] = (a10, a01, a20, a11, a02)`` in
physical units (``a_ij = c_ij s^(1 - i - j)``) and ``ok[t]``. Inputs are
trusted: ``V``, ``N``, ``u``, ``v`` (n, 3) float64; ``ptr``, ``idx``,
``rows``, ``verts`` int64; ``d`` in 2..4.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit


@njit(cache=True)
def k_rings(aptr, adj, verts, k):
    """The ``k``-ring of each vertex of ``verts`` (itself first), as CSR ``(ptr, idx)``.

    ``aptr``, ``adj`` is the vertex adjacency (CSR, no self loops). A breadth-first
    walk of ``k`` levels per vertex with a stamp array; O(sum of the ring sizes and of
    their neighbours' valences).
    """
    n = aptr.shape[0] - 1
    stamp = np.full(n, -1, dtype=np.int64)
    buf = np.empty(n, dtype=np.int64)
    ptr = np.zeros(verts.shape[0] + 1, dtype=np.int64)
    for sweep in range(2):  # count, then fill
        if sweep == 1:
            idx = np.empty(ptr[-1], dtype=np.int64)
            stamp[:] = -1
        for t in range(verts.shape[0]):
            w = verts[t]
            buf[0] = w
            stamp[w] = t
            size = 1
            lo = 0
            for _ in range(k):
                hi = size
                for q in range(lo, hi):
                    x = buf[q]
                    for e in range(aptr[x], aptr[x + 1]):
                        y = adj[e]
                        if stamp[y] != t:
                            stamp[y] = t
                            buf[size] = y
                            size += 1
                lo = hi
                if lo == size:
                    break
            if sweep == 0:
                ptr[t + 1] = ptr[t] + size
            else:
                for q in range(size):
                    idx[ptr[t] + q] = buf[q]
    return ptr, idx


@njit(cache=True)
def ball_rings(V, aptr, adj, verts, r):
    """The vertices reachable from each of ``verts`` inside its ball of radius ``r[t]``.

    A breadth-first walk over the edges that never enters a vertex farther than
    ``r[t]`` (Euclidean) from the centre ``verts[t]`` (itself first), as CSR
    ``(ptr, idx)``: the part of the surface inside the ball that is connected to the
    centre within it, so a nearby sheet of the surface is not taken. O(sum of the
    neighbourhood sizes and of their valences).
    """
    n = aptr.shape[0] - 1
    stamp = np.full(n, -1, dtype=np.int64)
    buf = np.empty(n, dtype=np.int64)
    ptr = np.zeros(verts.shape[0] + 1, dtype=np.int64)
    for sweep in range(2):  # count, then fill
        if sweep == 1:
            idx = np.empty(ptr[-1], dtype=np.int64)
            stamp[:] = -1
        for t in range(verts.shape[0]):
            w = verts[t]
            r2 = r[t] * r[t]
            buf[0] = w
            stamp[w] = t
            size = 1
            q = 0
            while q < size:
                x = buf[q]
                q += 1
                for e in range(aptr[x], aptr[x + 1]):
                    y = adj[e]
                    if stamp[y] == t:
                        continue
                    stamp[y] = t
                    dx = V[y, 0] - V[w, 0]
                    dy = V[y, 1] - V[w, 1]
                    dz = V[y, 2] - V[w, 2]
                    if dx * dx + dy * dy + dz * dz <= r2:
                        buf[size] = y
                        size += 1
            if sweep == 0:
                ptr[t + 1] = ptr[t] + size
            else:
                for q2 in range(size):
                    idx[ptr[t] + q2] = buf[q2]
    return ptr, idx


@njit(cache=True)
def jet_fit(V, N, u, v, ptr, idx, rows, verts, d, rank_rtol, out, ok):
    """Fit every vertex's jet; O(sum over vertices of b c^2 + c^3), ``c`` unknowns.

    Vertex ``verts[t]`` has the neighbourhood ``idx[ptr[r]:ptr[r + 1]]``, ``r = rows[t]``.
    """
    c = (d + 1) * (d + 2) // 2
    pi = np.empty(c, dtype=np.int64)
    pj = np.empty(c, dtype=np.int64)
    k = 0
    for tot in range(d + 1):  # by total degree: columns 1, 2 are x, y; 3, 4, 5 are x2, xy, y2
        for i in range(tot, -1, -1):
            pi[k] = i
            pj[k] = tot - i
            k += 1
    G = np.empty((c, c))
    b = np.empty(c)
    m = np.empty(c)
    px = np.empty(d + 1)
    py = np.empty(d + 1)
    for t in range(verts.shape[0]):
        w = verts[t]
        r0 = ptr[rows[t]]
        r1 = ptr[rows[t] + 1]
        p0 = V[w, 0]
        p1 = V[w, 1]
        p2 = V[w, 2]
        s2 = 0.0
        for q in range(r0, r1):
            j = idx[q]
            d0 = V[j, 0] - p0
            d1 = V[j, 1] - p1
            d2 = V[j, 2] - p2
            x = d0 * u[w, 0] + d1 * u[w, 1] + d2 * u[w, 2]
            y = d0 * v[w, 0] + d1 * v[w, 1] + d2 * v[w, 2]
            s2 = max(s2, x * x + y * y)
        s = math.sqrt(s2) if s2 > 0.0 else 1.0
        for a in range(c):
            b[a] = 0.0
            for e in range(c):
                G[a, e] = 0.0
        for q in range(r0, r1):
            j = idx[q]
            d0 = V[j, 0] - p0
            d1 = V[j, 1] - p1
            d2 = V[j, 2] - p2
            x = (d0 * u[w, 0] + d1 * u[w, 1] + d2 * u[w, 2]) / s
            y = (d0 * v[w, 0] + d1 * v[w, 1] + d2 * v[w, 2]) / s
            z = (d0 * N[w, 0] + d1 * N[w, 1] + d2 * N[w, 2]) / s
            px[0] = 1.0
            py[0] = 1.0
            for e in range(1, d + 1):
                px[e] = px[e - 1] * x
                py[e] = py[e - 1] * y
            for a in range(c):
                m[a] = px[pi[a]] * py[pj[a]]
            for a in range(c):
                ma = m[a]
                b[a] += ma * z
                for e in range(a + 1):
                    G[a, e] += ma * m[e]
        # Cholesky G = L L^T in the lower triangle, pivots checked against the largest
        good = True
        big = 0.0
        for a in range(c):
            acc = G[a, a]
            for e in range(a):
                acc -= G[a, e] * G[a, e]
            if acc <= 0.0:
                good = False
                break
            piv = math.sqrt(acc)
            big = max(big, piv)
            G[a, a] = piv
            for r in range(a + 1, c):
                acc2 = G[r, a]
                for e in range(a):
                    acc2 -= G[r, e] * G[a, e]
                G[r, a] = acc2 / piv
        if good:
            for a in range(c):
                if G[a, a] <= rank_rtol * big:
                    good = False
                    break
        ok[t] = good
        if not good:
            for a in range(5):
                out[t, a] = 0.0
            continue
        for a in range(c):  # forward: L y = b
            acc = b[a]
            for e in range(a):
                acc -= G[a, e] * b[e]
            b[a] = acc / G[a, a]
        for a in range(c - 1, -1, -1):  # back: L^T x = y
            acc = b[a]
            for e in range(a + 1, c):
                acc -= G[e, a] * b[e]
            b[a] = acc / G[a, a]
        out[t, 0] = b[1]
        out[t, 1] = b[2]
        out[t, 2] = b[3] / s
        out[t, 3] = b[4] / s
        out[t, 4] = b[5] / s
