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


@njit(cache=True)
def _edge_table(F, n):
    """Edges sorted by (lo, hi), face-edge map and valences, as ``np.unique`` on lo*base+hi.

    Two counting-sort passes (by ``hi``, then stably by ``lo``) put the
    half-edges in key order; equal keys are adjacent, numbered in order.
    """
    m = F.shape[0]
    H = 3 * m
    lo = np.empty(H, dtype=np.int64)
    hi = np.empty(H, dtype=np.int64)
    for f in range(m):
        for k in range(3):
            a = F[f, (k + 1) % 3]
            b = F[f, (k + 2) % 3]
            h = 3 * f + k
            if a < b:
                lo[h] = a
                hi[h] = b
            else:
                lo[h] = b
                hi[h] = a
    # pass 1: half-edges by hi
    cnt = np.zeros(n + 1, dtype=np.int64)
    for h in range(H):
        cnt[hi[h] + 1] += 1
    for i in range(n):
        cnt[i + 1] += cnt[i]
    by_hi = np.empty(H, dtype=np.int64)
    for h in range(H):
        p = cnt[hi[h]]
        by_hi[p] = h
        cnt[hi[h]] = p + 1
    # pass 2: stable by lo
    cnt[:] = 0
    for h in range(H):
        cnt[lo[h] + 1] += 1
    for i in range(n):
        cnt[i + 1] += cnt[i]
    order = np.empty(H, dtype=np.int64)
    for q in range(H):
        h = by_hi[q]
        p = cnt[lo[h]]
        order[p] = h
        cnt[lo[h]] = p + 1
    FE = np.empty(H, dtype=np.int64)
    sign = np.empty(H, dtype=np.int64)
    for f in range(m):
        for k in range(3):
            sign[3 * f + k] = 1 if F[f, (k + 1) % 3] < F[f, (k + 2) % 3] else -1
    counts = np.zeros(H, dtype=np.int64)
    Elo = np.empty(H, dtype=np.int64)
    Ehi = np.empty(H, dtype=np.int64)
    e = -1
    plo = -1
    phi = -1
    for q in range(H):
        h = order[q]
        if lo[h] != plo or hi[h] != phi:
            e += 1
            plo = lo[h]
            phi = hi[h]
            Elo[e] = plo
            Ehi[e] = phi
        FE[h] = e
        counts[e] += 1
    ne = e + 1
    E = np.empty((ne, 2), dtype=np.int64)
    for i in range(ne):
        E[i, 0] = Elo[i]
        E[i, 1] = Ehi[i]
    return E, FE, sign, counts[:ne].copy()


def edge_topology(F, n):
    """Compiled :func:`ddgkit.mesh.edges._edge_topology` (identical arrays)."""
    from ..mesh.edges import EdgeTopology

    F = np.ascontiguousarray(F, dtype=np.int64)
    # bucket by the indices that occur (max(F) + 1), not by n_vertices: the
    # counting sort's table then stays the size of the mesh even when the
    # caller declares billions of (unused) vertices, as _pair_base does
    base = int(F.max()) + 1 if F.size else 1
    E, FE, sign, counts = _edge_table(F, base)
    return EdgeTopology(E, FE.reshape(F.shape), sign.reshape(F.shape), counts)


@njit(cache=True)
def twins(edge, tail, count):
    """Twin of every half-edge (-1 on a boundary) from its edge id.

    ``count`` (e,) <= 2 everywhere (checked by the caller). Returns
    ``(twin, ok)``; ``ok`` is False when two half-edges of an edge share their
    tail (inconsistent orientation; the caller reports it).
    """
    H = edge.shape[0]
    first = np.full(count.shape[0], -1, dtype=np.int64)
    twin = np.full(H, -1, dtype=np.int64)
    for h in range(H):
        e = edge[h]
        if count[e] != 2:
            continue
        g = first[e]
        if g < 0:
            first[e] = h
        else:
            if tail[g] == tail[h]:
                return twin, False
            twin[g] = h
            twin[h] = g
    return twin, True


@njit(cache=True)
def halfedge_arrays(F):
    """``next``, ``prev``, tail ``vertex`` and ``face`` of half-edge ``h = 3 f + k``."""
    m = F.shape[0]
    nxt = np.empty(3 * m, dtype=np.int64)
    prv = np.empty(3 * m, dtype=np.int64)
    tail = np.empty(3 * m, dtype=np.int64)
    face = np.empty(3 * m, dtype=np.int64)
    for f in range(m):
        b = 3 * f
        for k in range(3):
            nxt[b + k] = b + (k + 1) % 3
            prv[b + k] = b + (k + 2) % 3
            tail[b + k] = F[f, (k + 1) % 3]
            face[b + k] = f
    return nxt, prv, tail, face


@njit(cache=True)
def flip_twins(edge, sign, E, count, keep):
    """Twin side of every face side for edge flipping, -1 where not flippable.

    As ``_initial_twins`` of :mod:`ddgkit.operators.intrinsic_delaunay`: an
    edge with exactly two sides, oppositely oriented, in two different kept
    faces, and not a loop.
    """
    H = edge.shape[0]
    first = np.full(count.shape[0], -1, dtype=np.int64)
    T = np.full(H, -1, dtype=np.int64)
    for h in range(H):
        e = edge[h]
        if count[e] != 2:
            continue
        g = first[e]
        if g < 0:
            first[e] = h
            continue
        if (sign[g] != sign[h] and E[e, 0] != E[e, 1] and g // 3 != h // 3
                and keep[g // 3] and keep[h // 3]):
            T[g] = h
            T[h] = g
    return T
