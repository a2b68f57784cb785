"""Compiled mesh connectivity without an edge table (internal; imported lazily)."""

from __future__ import annotations

import numpy as np

from ._jit import njit


@njit(cache=True)
def edge_counts(F, keep, n, boundary):
    """Per-vertex boundary-edge counts of the kept faces, and the number of edges.

    ``boundary[v]`` (n,) is incremented once per edge at ``v`` lying in
    exactly one kept face (as ``edge_face_count == 1`` of
    :func:`ddgkit.mesh.edges.edge_topology`). Returns ``(n_edges, used,
    ok)``; ``used`` (n,) marks vertices of kept faces; ``ok`` is False when a
    kept face repeats a vertex (the caller then takes the general route).
    """
    m = F.shape[0]
    used = np.zeros(n, dtype=np.bool_)
    count = np.zeros(n + 1, dtype=np.int64)
    for f in range(m):
        if not keep[f]:
            continue
        a = F[f, 0]
        b = F[f, 1]
        c = F[f, 2]
        if a == b or b == c or a == c:
            return 0, used, False
        count[a + 1] += 2
        count[b + 1] += 2
        count[c + 1] += 2
        used[a] = True
        used[b] = True
        used[c] = True
    for i in range(n):
        count[i + 1] += count[i]
    nbr = np.empty(count[n], dtype=np.int64)
    fill = count[:-1].copy()
    for f in range(m):
        if not keep[f]:
            continue
        for k in range(3):
            v = F[f, k]
            p = fill[v]
            nbr[p] = F[f, (k + 1) % 3]
            nbr[p + 1] = F[f, (k + 2) % 3]
            fill[v] = p + 2
    # per row: multiplicity of each neighbour = number of kept faces on that edge
    stamp = np.full(n, -1, dtype=np.int64)
    mult = np.zeros(n, dtype=np.int64)
    half = 0
    for v in range(n):
        for p in range(count[v], count[v + 1]):
            w = nbr[p]
            if stamp[w] != v:
                stamp[w] = v
                mult[w] = 0
                half += 1
            mult[w] += 1
        for p in range(count[v], count[v + 1]):
            if mult[nbr[p]] == 1:
                boundary[v] += 1
    return half // 2, used, True
