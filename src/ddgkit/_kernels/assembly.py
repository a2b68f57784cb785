"""Compiled sparse assembly writing CSR directly (internal; imported lazily).

A symmetric matrix with one value per (face, corner) pair -- the pair being
the side opposite the corner, ``(F[f, k+1], F[f, k+2])`` -- plus a diagonal is
assembled row by row: every pair is appended to both of its rows, each row is
sorted by column (two counting-sort passes), duplicates are summed in face
order and exact zeros dropped. The result is canonical CSR (sorted,
no duplicates, no stored zeros), the same sparsity SciPy's ``U + U.T`` route
in :func:`ddgkit.operators.laplacian._assemble_symmetric` produces. A pair
with equal ends (a face with a repeated vertex) contributes nothing, as in
that route (its ``+w`` and ``-w`` cancel there).

The lumped mass matrix needs no assembly: its diagonal goes to a CSR without
a copy (:func:`diag_csr_owned`).
"""

from __future__ import annotations

import numpy as np

from ._jit import njit
from .geometry import twice_area


@njit(cache=True, inline="always")
def _file_face_pairs(F, off, f, fill, col, val):
    """File face ``f``'s pairs ``k = 0, 1, 2`` (loop pairs skipped) under both their ends.

    Pair ``(i, j)`` with value ``off[f, k]`` puts ``j`` at ``fill[i]`` and ``i``
    at ``fill[j]``, advancing both: the order every fill of this module sums in.
    """
    for k in range(3):
        i = F[f, (k + 1) % 3]
        j = F[f, (k + 2) % 3]
        if i != j:
            w = off[f, k]
            p = fill[i]
            col[p] = j
            val[p] = w
            fill[i] = p + 1
            p = fill[j]
            col[p] = i
            val[p] = w
            fill[j] = p + 1


@njit(cache=True)
def _fill_rows(F, off, diag, n, indptr, cols, vals, graph=False):
    """Rows of ``off`` (m, 3) pairs + ``diag`` (n,), sorted and merged; returns nnz.

    With ``graph`` there is no diagonal, a duplicated pair keeps its first
    value instead of the sum, and zeros are stored (an edge graph).

    Two counting-sort passes, no comparisons: entries are first bucketed by
    column (pair ``(i, j)`` puts row ``j`` in bucket ``i`` and row ``i`` in
    bucket ``j``), then the buckets are read in column order and each entry
    appended to its row, so every row comes out sorted by column with its
    duplicates adjacent, in face order.
    """
    m = F.shape[0]
    count = np.zeros(n, dtype=np.int64) if graph else np.ones(n, dtype=np.int64)
    for f in range(m):
        for k in range(3):
            i = F[f, (k + 1) % 3]
            j = F[f, (k + 2) % 3]
            if i != j:
                count[i] += 1
                count[j] += 1
    pos = np.empty(n + 1, dtype=np.int64)
    pos[0] = 0
    for i in range(n):
        pos[i + 1] = pos[i] + count[i]
    cap = pos[n]
    brow = np.empty(cap, dtype=cols.dtype)
    bval = np.empty(cap, dtype=np.float64)
    fill = pos[:-1].copy()
    if not graph:
        for i in range(n):
            brow[fill[i]] = i
            bval[fill[i]] = diag[i]
            fill[i] += 1
    for f in range(m):
        _file_face_pairs(F, off, f, fill, brow, bval)
    # the matrix is symmetric, so row r holds as many entries as bucket r
    for i in range(n):
        fill[i] = pos[i]
    for c in range(n):
        for p in range(pos[c], pos[c + 1]):
            r = brow[p]
            q = fill[r]
            cols[q] = c
            vals[q] = bval[p]
            fill[r] = q + 1
    return _merge_sorted_rows(pos, cols, vals, n, indptr, cols, vals, graph)


@njit(cache=True, inline="always")
def _count_entries(F, count):
    """Add to ``count[r + 1]`` the off-diagonal entries of every row ``r``.

    Two per corner of an ordinary face; a face repeating a vertex gives one
    to each end of each of its non-loop pairs.
    """
    for f in range(F.shape[0]):
        a = F[f, 0]
        b = F[f, 1]
        c = F[f, 2]
        if a == b or b == c or a == c:
            for k in range(3):
                i = F[f, (k + 1) % 3]
                j = F[f, (k + 2) % 3]
                if i != j:
                    count[i + 1] += 1
                    count[j + 1] += 1
            continue
        count[a + 1] += 2
        count[b + 1] += 2
        count[c + 1] += 2


@njit(cache=True, inline="always")
def _bucket_rows_tri(F, off, diag, n, col, val):
    """Every entry filed under its row, in face order (the diagonal first).

    Returns the (n + 1,) row starts into ``col``/``val`` (``6 m + n``
    entries). The matrix is symmetric, so row ``i`` also lists column ``i``'s
    entries. A face that repeats a vertex (an intrinsic triangulation's loop
    side, after flips) files its non-loop pairs one at a time in pair order
    ``k = 0, 1, 2``: its two pairs then land in the same row and column, in
    the order :func:`_fill_rows` sums them, so the sums stay bitwise its.
    """
    m = F.shape[0]
    # row starts in the scratch's index type (int32 below 2**31 entries): the random
    # increments of `fill` then touch half the cache lines (2M faces: 15 % faster)
    pos = np.ones(n + 1, dtype=col.dtype)
    pos[0] = 0
    _count_entries(F, pos)
    for i in range(n):
        pos[i + 1] += pos[i]
    fill = pos[:-1].copy()
    for i in range(n):
        col[fill[i]] = i
        val[fill[i]] = diag[i]
        fill[i] += 1
    for f in range(m):
        a = F[f, 0]
        b = F[f, 1]
        c = F[f, 2]
        if a == b or b == c or a == c:
            _file_face_pairs(F, off, f, fill, col, val)
            continue
        w0 = off[f, 0]  # pair (b, c)
        w1 = off[f, 1]  # pair (c, a)
        w2 = off[f, 2]  # pair (a, b)
        p = fill[a]
        col[p] = b
        val[p] = w2
        col[p + 1] = c
        val[p + 1] = w1
        fill[a] = p + 2
        p = fill[b]
        col[p] = c
        val[p] = w0
        col[p + 1] = a
        val[p + 1] = w2
        fill[b] = p + 2
        p = fill[c]
        col[p] = a
        val[p] = w1
        col[p + 1] = b
        val[p + 1] = w0
        fill[c] = p + 2
    return pos


@njit(cache=True, inline="always")
def _merge_sorted_rows(pos, src_col, src_val, n, indptr, cols, vals, graph=False):
    """Sum the adjacent duplicates of rows already sorted by column, drop exact zeros.

    ``graph``: keep one entry per column with its first value, zeros too (the
    adjacency pattern). Writes may overwrite the source (``cols is src_col``):
    the output never overtakes the read position. Returns nnz.
    """
    out = 0
    indptr[0] = 0
    for i in range(n):
        p = pos[i]
        e = pos[i + 1]
        while p < e:
            cc = src_col[p]
            v = src_val[p]
            p += 1
            while p < e and src_col[p] == cc:
                if not graph:
                    v += src_val[p]
                p += 1
            if graph or v != 0.0:
                cols[out] = cc
                vals[out] = v
                out += 1
        indptr[i + 1] = out
    return out


@njit(cache=True)
def _fill_rows_tri_sorted(F, off, diag, n, indptr, col, val):
    """:func:`_fill_rows` unrolled per triangle, in one scatter: output over scratch.

    The matrix is symmetric, so bucketing every entry by its row already gives
    row ``i`` its entries in face order; each row is then summed, sorted and
    stripped of exact zeros by :func:`_merge_rows`. Writes never overtake the
    read position, so ``col`` and ``val`` (``6 m + n`` entries, allocated by
    NumPy) hold the result in their first ``nnz`` entries. Every sum adds the
    same terms in the same order as :func:`_fill_rows`, so the result is
    bitwise its.
    """
    pos = _bucket_rows_tri(F, off, diag, n, col, val)
    mark = np.full(n, -1, dtype=col.dtype)  # the index type again: stamps stay in cache
    where = np.empty(n, dtype=col.dtype)
    tc = np.empty(_RANK_MAX, dtype=col.dtype)
    tv = np.empty(_RANK_MAX, dtype=np.float64)
    indptr[0] = 0
    return _merge_rows(0, n, pos, 0, 0, indptr, col, val, mark, where, tc, tv)


#: rows with up to this many distinct columns are placed by rank, branch-free
_RANK_MAX = 32


@njit(cache=True)
def _merge_rows(i0, i1, pos, base, out, indptr, col, val, mark, where, tc, tv):
    """Sum rows ``i0:i1`` into ``out:`` and set their ``indptr``; returns the new end.

    Row ``i`` lists its entries in face order at ``base + pos[i - i0]`` up to
    the next row's start. A per-column stamp (``mark``/``where``: the output
    slot of a column already seen in this row) sums duplicates in face order
    and leaves the distinct columns in first-appearance order; those (about
    seven per row of a triangle mesh, against thirteen entries before the
    sums) are placed by rank (the count of smaller columns, no branches to
    mispredict) or, above ``_RANK_MAX``, by an insertion sort; exact zeros
    are dropped. ``out`` stays at or behind the read position.
    """
    for i in range(i0, i1):
        p0 = base + pos[i - i0]
        p1 = base + pos[i - i0 + 1]
        start = out
        for p in range(p0, p1):
            c = col[p]
            v = val[p]
            if mark[c] == i:
                val[where[c]] += v
            else:
                mark[c] = i
                where[c] = out
                col[out] = c
                val[out] = v
                out += 1
        L = out - start
        if L <= _RANK_MAX:
            for a in range(L):
                tc[a] = col[start + a]
                tv[a] = val[start + a]
            for a in range(L):
                ca = tc[a]
                r = 0
                for b in range(L):
                    r += tc[b] < ca
                col[start + r] = ca
                val[start + r] = tv[a]
        else:
            for p in range(start + 1, out):  # insertion sort
                cc = col[p]
                v = val[p]
                q = p - 1
                while q >= start and col[q] > cc:
                    col[q + 1] = col[q]
                    val[q + 1] = val[q]
                    q -= 1
                col[q + 1] = cc
                val[q + 1] = v
        k = start
        for p in range(start, out):  # drop exact zeros, as _merge_sorted_rows does
            if val[p] != 0.0:
                col[k] = col[p]
                val[k] = val[p]
                k += 1
        out = k
        indptr[i + 1] = out
    return out


@njit(cache=True)
def cotan_weights(l, keep, F, n, off, diag):
    """Edge weights ``-cot/2`` per corner into ``off`` and their row sums into ``diag``.

    The cotangent of corner ``k`` is computed exactly as in
    :func:`ddgkit.geometry.cotan._cotangents` (zero on dropped or zero-area
    faces).
    """
    for f in range(F.shape[0]):
        l0 = l[f, 0]
        l1 = l[f, 1]
        l2 = l[f, 2]
        tw = twice_area(l0, l1, l2)
        ok = keep[f] and tw > 0.0
        q0 = l0 * l0
        q1 = l1 * l1
        q2 = l2 * l2
        den = 2.0 * tw
        for k in range(3):
            if ok:
                if k == 0:
                    num = q1 + q2 - q0
                elif k == 1:
                    num = q2 + q0 - q1
                else:
                    num = q0 + q1 - q2
                w = 0.5 * (num / den)
            else:
                w = 0.0
            off[f, k] = -w
            i = F[f, (k + 1) % 3]
            j = F[f, (k + 2) % 3]
            if i != j:
                diag[i] += w
                diag[j] += w


@njit(cache=True)
def face_areas_unit(l, keep, out):
    """Half of Kahan's Heron value per face (unit frame), zero on dropped faces."""
    for f in range(l.shape[0]):
        out[f] = 0.5 * twice_area(l[f, 0], l[f, 1], l[f, 2]) if keep[f] else 0.0


def symmetric_csr(F, off, diag, n):
    """Canonical symmetric CSR (scipy csr_array) from per-pair values and a diagonal."""
    import scipy.sparse as sp

    m = F.shape[0]
    cap = 6 * m + n
    it = np.int32 if cap < 2**31 - 1 else np.int64
    indptr = np.empty(n + 1, dtype=it)
    cols = np.empty(cap, dtype=it)
    vals = np.empty(cap, dtype=np.float64)
    nnz = _fill_rows_tri_sorted(F, off, diag, n, indptr, cols, vals)
    # the result sits at the front of the scratch: keep views (no copy, a lower
    # peak; the arrays hold 6 m + n entries for about 3 m + n stored ones)
    A = sp.csr_array((vals[:nnz], cols[:nnz], indptr), shape=(n, n), copy=False)
    A.has_sorted_indices = True
    A.has_canonical_format = True
    return A


@njit(cache=True)
def upper_as_lower_csc(indptr, indices, data, ip, ix, out):
    """The upper triangle of a symmetric CSR matrix, read as the lower one in CSC.

    Row ``i``'s entries with column ``j >= i`` are column ``i`` of the lower
    triangle (row ``j``), in the CSR's column order (sorted input: sorted
    output). Fills ``ip`` (n + 1 column pointers), ``ix`` and ``out`` (at
    least as long as the upper triangle; any integer type) and returns the
    number of entries written. One pass, no row index array.
    """
    n = ip.size - 1
    k = 0
    ip[0] = 0
    for i in range(n):
        for p in range(indptr[i], indptr[i + 1]):
            j = indices[p]
            if j >= i:
                ix[k] = j
                out[k] = data[p]
                k += 1
        ip[i + 1] = k
    return k


@njit(cache=True)
def pair_lengths(V, F, out):
    """``out[f, k] = |V[hi] - V[lo]|`` for the pair opposite corner ``k`` (lo < hi).

    Oriented from the lower to the higher index, like the rows of
    :func:`ddgkit.edges`, so both faces of an edge give the same value.
    """
    for f in range(F.shape[0]):
        for k in range(3):
            i = F[f, (k + 1) % 3]
            j = F[f, (k + 2) % 3]
            if j < i:
                i, j = j, i
            d0 = V[j, 0] - V[i, 0]
            d1 = V[j, 1] - V[i, 1]
            d2 = V[j, 2] - V[i, 2]
            out[f, k] = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


def edge_graph(V, F, n):
    """Symmetric (n, n) CSR whose entry (i, j) is the length of edge ij (zeros stored)."""
    import scipy.sparse as sp

    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)
    m = F.shape[0]
    w = np.empty((m, 3))
    pair_lengths(V, F, w)
    cap = 6 * m
    it = np.int32 if max(cap, n) < 2**31 - 1 else np.int64
    indptr = np.empty(n + 1, dtype=it)
    cols = np.empty(cap, dtype=it)
    vals = np.empty(cap, dtype=np.float64)
    nnz = _fill_rows(F, w, np.zeros(0), n, indptr, cols, vals, True)
    A = sp.csr_array((vals[:nnz].copy(), cols[:nnz].copy(), indptr), shape=(n, n), copy=False)
    A.has_sorted_indices = True
    A.has_canonical_format = True
    return A


def diag_csr_owned(x):
    """``diags_array(x, format="csr")`` (zeros not stored, int32 indices) that takes over ``x``."""
    import scipy.sparse as sp

    k = x.shape[0]
    it = np.int32 if k < 2**31 - 1 else np.int64
    nz = x != 0
    if nz.all():
        idx = np.arange(k, dtype=it)
        indptr = np.arange(k + 1, dtype=it)
        data = x
    else:
        idx = np.flatnonzero(nz).astype(it)
        indptr = np.zeros(k + 1, dtype=it)
        np.cumsum(nz, out=indptr[1:])
        data = x[nz]
    A = sp.csr_array((data, idx, indptr), shape=(k, k), copy=False)
    A.has_sorted_indices = True
    A.has_canonical_format = True
    return A
