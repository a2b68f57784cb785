"""Compiled walk around every vertex's fan of corners (internal; no ddgkit import).

Corner ``c = 3 f + k`` is corner ``k`` of face ``f`` (vertex ``F[f, k]``); side
``3 f + k`` is the side opposite corner ``k``, from ``F[f, k+1]`` to ``F[f, k+2]``.
``T`` pairs the two sides of every interior, consistently oriented edge
(``-1`` elsewhere), as ``flip_twins`` in :mod:`.topology` builds it.
"""

from __future__ import annotations

import numpy as np

from ._jit import njit


@njit(cache=True)
def vertex_fans(F, theta, T, keep, n):  # pragma: no cover - compiled
    """Cumulative corner angles around each vertex's fan, counter-clockwise.

    Returns ``(phi, total, start, n_starts, bad)``: ``phi[c]`` the sum of the
    corner angles met walking from the vertex's first corner ``start[v]`` up
    to (not including) corner ``c``; ``total[v]`` the angle sum; ``n_starts[v]``
    the boundary corners (corners whose incoming side has no twin: 0 for an
    interior vertex, 1 for a manifold boundary vertex); ``bad`` the first
    vertex whose corners are not one fan (several boundary corners, or a walk
    that does not visit every corner), else -1.

    The first corner of a vertex is its boundary corner, else its lowest
    corner index. Faces with ``keep[f]`` false (dropped) are left out: their
    corners get ``phi = 0`` and the edges they leave behind are boundary.
    The successor of corner ``(f, k)`` is the corner of the same vertex
    across the side ``3 f + (k+1) % 3`` (from ``F[f, k+2]`` to ``F[f, k]``):
    its twin ``3 g + j`` leaves the vertex at corner ``(g, (j + 1) % 3)``.
    """
    m = F.shape[0]
    count = np.zeros(n, dtype=np.int64)
    n_starts = np.zeros(n, dtype=np.int64)
    start = np.full(n, -1, dtype=np.int64)
    for f in range(m):
        if not keep[f]:
            continue
        for k in range(3):
            v = F[f, k]
            count[v] += 1
            if T[3 * f + (k + 2) % 3] < 0:  # no corner before this one
                n_starts[v] += 1
                if start[v] < 0:
                    start[v] = 3 * f + k
    for f in range(m):
        if not keep[f]:
            continue
        for k in range(3):
            v = F[f, k]
            if start[v] < 0:
                start[v] = 3 * f + k
    phi = np.zeros(3 * m)
    total = np.zeros(n)
    bad = -1
    for v in range(n):
        c = start[v]
        if c < 0:
            continue
        acc = 0.0
        seen = 0
        while True:
            f = c // 3
            k = c % 3
            phi[c] = acc
            acc += theta[f, k]
            seen += 1
            t = T[3 * f + (k + 1) % 3]
            if t < 0 or seen > count[v]:
                break
            c = 3 * (t // 3) + (t % 3 + 1) % 3
            if c == start[v]:
                break
        total[v] = acc
        if bad < 0 and (seen != count[v] or n_starts[v] > 1):
            bad = v
    return phi, total, start, n_starts, bad


@njit(cache=True)
def _slot(indptr, indices, i, j):  # pragma: no cover - compiled
    for p in range(indptr[i], indptr[i + 1]):
        if indices[p] == j:
            return p
    return -1


@njit(cache=True)
def connection_values(F, w, cr, ci, indptr, indices, re, im):  # pragma: no cover - compiled
    """Sum each side's connection-Laplacian entries into the slots of a CSR pattern.

    Side ``(i, j) = (F[f,k], F[f,k+1])`` with weight ``w[f,k]`` and transport
    ``cr + i ci`` adds ``-w r`` at ``(j, i)``, ``-w conj(r)`` at ``(i, j)`` and
    ``w`` at ``(i, i)`` and ``(j, j)``. Returns the first side whose slot is
    missing from the pattern, else -1. O(m * valence).
    """
    for f in range(F.shape[0]):
        for k in range(3):
            i = F[f, k]
            j = F[f, (k + 1) % 3]
            a = w[f, k] * cr[f, k]
            b = w[f, k] * ci[f, k]
            pji = _slot(indptr, indices, j, i)
            pij = _slot(indptr, indices, i, j)
            pii = _slot(indptr, indices, i, i)
            pjj = _slot(indptr, indices, j, j)
            if pji < 0 or pij < 0 or pii < 0 or pjj < 0:
                return 3 * f + k
            re[pji] -= a
            im[pji] -= b
            re[pij] -= a
            im[pij] += b
            re[pii] += w[f, k]
            re[pjj] += w[f, k]
    return -1
