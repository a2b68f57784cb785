"""Triangular solves with a supernodal Cholesky factor ``P M P^T = L L^T`` (internal).

The factor is CHOLMOD's supernodal layout (see ``cholmod_factor`` in CHOLMOD's
``cholmod_core.h``), read in place from the factor cvxopt computes
(:mod:`ddgkit.solvers` reads and checks it):

- ``sup`` (nsuper + 1): supernode ``S`` holds the columns ``sup[S] .. sup[S+1]-1``;
- ``pi`` (nsuper + 1) and ``ss``: its row indices are ``ss[pi[S] .. pi[S+1]-1]``,
  the supernode's own columns first, then the rows below them, increasing;
- ``px`` (nsuper + 1) and ``Lx``: its values are the ``nr x nc`` column-major block
  at ``Lx[px[S]:]`` (``nr`` rows, ``nc`` columns); only the lower trapezoid is
  used (CHOLMOD leaves the strict upper triangle of the top square unspecified).

Each supernode's work is done in a small dense buffer ``w`` (its rows): the
forward solve ``L y = b`` updates column by column (``w[j+1:] -= L[j+1:, j] y_j``,
contiguous), the backward solve ``L^T x = y`` takes one dot product per column.
The slices below are views, so the loops index from zero and the compiler
vectorises them (indexing ``Lx[base + i]`` with a start it cannot prove
non-negative keeps numba's wrap-around test in the loop and the loop scalar:
measured 2.5x slower). The backward dot products are compiled with
``fastmath={"reassoc"}`` (a sum reassociated for SIMD lanes: a different
rounding, the same for every call on one machine); the forward solve is
plain IEEE arithmetic. The diagonal enters as its reciprocals ``rd``
(computed once per factor): a product per column instead of a division for
each right-hand side (divisions cost about 0.3 ms of a three-column pass at
50k unknowns).

A right-hand side that vanishes outside a few rows (a heat source) changes
only the supernodes on the elimination-tree paths from those rows to the
root: :func:`reach` lists them and :func:`forward` skips the rest, whose
entries stay exactly zero (bitwise the full forward solve).
"""

from __future__ import annotations

import numpy as np

from ._jit import njit


@njit(cache=True)
def _supernode(sup, pi, px, ss, S):
    """Supernode ``S``: first column, columns, rows, start of its values, rows below."""
    c0 = sup[S]
    nc = sup[S + 1] - c0
    r0 = pi[S]
    nr = pi[S + 1] - r0
    return c0, nc, nr, px[S], ss[r0 + nc : r0 + nr]


@njit(cache=True, nogil=True, error_model="numpy")
def forward(sup, pi, px, ss, Lx, rd, B, w, todo):
    """Solve ``L Y = B`` in place for the supernodes ``todo`` (increasing).

    ``B`` is ``(k, n)`` C-ordered, one right-hand side per row, in the factor's
    (permuted) order; ``w`` a buffer of at least the largest supernode's rows.
    """
    k = B.shape[0]
    for t in range(todo.shape[0]):
        S = todo[t]
        c0, nc, nr, base, rows = _supernode(sup, pi, px, ss, S)
        m = nr - nc
        for q in range(k):
            b = B[q]
            bs = b[c0 : c0 + nc]
            for i in range(nc):
                w[i] = bs[i]
            for i in range(m):
                w[nc + i] = 0.0
            for j in range(nc):
                Lc = Lx[base + j * nr + j : base + (j + 1) * nr]
                wc = w[j:nr]
                yj = wc[0] * rd[c0 + j]
                wc[0] = yj
                for i in range(1, nr - j):
                    wc[i] -= Lc[i] * yj
            for i in range(nc):
                bs[i] = w[i]
            wr = w[nc:nr]
            for i in range(m):
                b[rows[i]] += wr[i]


@njit(cache=True, nogil=True, fastmath={"reassoc"}, error_model="numpy")
def backward(sup, pi, px, ss, Lx, rd, B, w, todo):
    """Solve ``L^T X = Y`` in place for the supernodes ``todo``, taken from the last.

    As :func:`forward`; ``todo`` increasing (all of them, or the parts of a
    parallel solve, see :mod:`ddgkit._cholmod_factor`).
    """
    k = B.shape[0]
    for t in range(todo.shape[0] - 1, -1, -1):
        S = todo[t]
        c0, nc, nr, base, rows = _supernode(sup, pi, px, ss, S)
        m = nr - nc
        for q in range(k):
            b = B[q]
            bs = b[c0 : c0 + nc]
            for i in range(nc):
                w[i] = bs[i]
            wr = w[nc:nr]
            for i in range(m):
                wr[i] = b[rows[i]]
            for j in range(nc - 1, -1, -1):
                Lc = Lx[base + j * nr + j + 1 : base + (j + 1) * nr]
                wc = w[j + 1 : nr]
                acc = 0.0
                for i in range(nr - j - 1):
                    acc += Lc[i] * wc[i]
                w[j] = (w[j] - acc) * rd[c0 + j]
            for i in range(nc):
                bs[i] = w[i]


@njit(cache=True, nogil=True, error_model="numpy")
def forward3(sup, pi, px, ss, Lx, rd, B, q0, w3, todo):
    """:func:`forward` for the three right-hand sides ``B[q0:q0+3]`` together.

    One pass over the factor for the three (the coordinates of a mesh, say):
    each entry of ``L`` is loaded once for three updates. ``w3`` is (3, rows).
    """
    b0, b1, b2 = B[q0], B[q0 + 1], B[q0 + 2]
    w0, w1, w2 = w3[0], w3[1], w3[2]
    for t in range(todo.shape[0]):
        S = todo[t]
        c0, nc, nr, base, rows = _supernode(sup, pi, px, ss, S)
        for i in range(nc):
            w0[i] = b0[c0 + i]
            w1[i] = b1[c0 + i]
            w2[i] = b2[c0 + i]
        for i in range(nc, nr):
            w0[i] = 0.0
            w1[i] = 0.0
            w2[i] = 0.0
        for j in range(nc):
            Lc = Lx[base + j * nr + j : base + (j + 1) * nr]
            d = rd[c0 + j]
            y0 = w0[j] * d
            y1 = w1[j] * d
            y2 = w2[j] * d
            w0[j] = y0
            w1[j] = y1
            w2[j] = y2
            v0, v1, v2 = w0[j:nr], w1[j:nr], w2[j:nr]
            for i in range(1, nr - j):
                lij = Lc[i]
                v0[i] -= lij * y0
                v1[i] -= lij * y1
                v2[i] -= lij * y2
        for i in range(nc):
            b0[c0 + i] = w0[i]
            b1[c0 + i] = w1[i]
            b2[c0 + i] = w2[i]
        for i in range(nr - nc):
            r = rows[i]
            b0[r] += w0[nc + i]
            b1[r] += w1[nc + i]
            b2[r] += w2[nc + i]


@njit(cache=True, nogil=True, fastmath={"reassoc"}, error_model="numpy")
def backward3(sup, pi, px, ss, Lx, rd, B, q0, w3, todo):
    """:func:`backward` for the three right-hand sides ``B[q0:q0+3]`` together."""
    b0, b1, b2 = B[q0], B[q0 + 1], B[q0 + 2]
    w0, w1, w2 = w3[0], w3[1], w3[2]
    for t in range(todo.shape[0] - 1, -1, -1):
        S = todo[t]
        c0, nc, nr, base, rows = _supernode(sup, pi, px, ss, S)
        for i in range(nc):
            w0[i] = b0[c0 + i]
            w1[i] = b1[c0 + i]
            w2[i] = b2[c0 + i]
        for i in range(nr - nc):
            r = rows[i]
            w0[nc + i] = b0[r]
            w1[nc + i] = b1[r]
            w2[nc + i] = b2[r]
        for j in range(nc - 1, -1, -1):
            Lc = Lx[base + j * nr + j + 1 : base + (j + 1) * nr]
            v0, v1, v2 = w0[j + 1 : nr], w1[j + 1 : nr], w2[j + 1 : nr]
            a0 = 0.0
            a1 = 0.0
            a2 = 0.0
            for i in range(nr - j - 1):
                lij = Lc[i]
                a0 += lij * v0[i]
                a1 += lij * v1[i]
                a2 += lij * v2[i]
            d = rd[c0 + j]
            w0[j] = (w0[j] - a0) * d
            w1[j] = (w1[j] - a1) * d
            w2[j] = (w2[j] - a2) * d
        for i in range(nc):
            b0[c0 + i] = w0[i]
            b1[c0 + i] = w1[i]
            b2[c0 + i] = w2[i]


@njit(cache=True)
def reach(parent, col_super, cols, mark):
    """Supernodes on the elimination-tree paths from the columns ``cols`` to the root.

    ``parent[S]``: the supernode of the first row below ``S`` (-1 at a root);
    ``col_super[j]``: the supernode of column ``j``; ``mark`` (nsuper,) all
    False, returned so. Returns the supernodes, increasing (children first).
    """
    out = np.empty(mark.shape[0], dtype=np.int64)
    cnt = 0
    for t in range(cols.shape[0]):
        S = col_super[cols[t]]
        while S >= 0 and not mark[S]:
            mark[S] = True
            out[cnt] = S
            cnt += 1
            S = parent[S]
    res = np.sort(out[:cnt])
    for t in range(cnt):
        mark[res[t]] = False
    return res


@njit(cache=True)
def gather_rows(b2, iperm, Y, nz):
    """``Y[q, iperm[r]] = b2[r, q]`` (``iperm``: the inverse of the factor's permutation).

    Reads ``b2`` in order and writes ``Y`` at random (twice as fast as
    random reads when ``b2`` is not in cache). The places ``iperm[r]`` of the
    first rows ``r`` with a non-zero go to ``nz``; returns the number of such
    rows (all counted, at most ``len(nz)`` recorded).
    """
    n, k = b2.shape
    cnt = 0
    cap = nz.shape[0]
    for r in range(n):
        i = iperm[r]
        hit = False
        for q in range(k):
            v = b2[r, q]
            Y[q, i] = v
            if v != 0.0:
                hit = True
        if hit:
            if cnt < cap:
                nz[cnt] = i
            cnt += 1
    return cnt


@njit(cache=True)
def scatter_rows(Y, perm, out):
    """``out[perm[i], q] = Y[q, i]`` (the inverse of :func:`gather_rows`)."""
    k, n = Y.shape
    for i in range(n):
        r = perm[i]
        for q in range(k):
            out[r, q] = Y[q, i]


@njit(cache=True, nogil=True)
def merge_part(Y, Yb, own, shared):
    """Merge a two-thread forward solve: ``Y[:, own] = Yb[:, own]``, then
    ``Y[:, shared] += Yb[:, shared]``.

    ``Yb`` is the second part's copy (its ``shared`` columns started at zero,
    so they hold that part's updates alone).
    """
    for q in range(Y.shape[0]):
        y = Y[q]
        yb = Yb[q]
        for t in range(own.shape[0]):
            y[own[t]] = yb[own[t]]
        for t in range(shared.shape[0]):
            y[shared[t]] += yb[shared[t]]


@njit(cache=True)
def subtree_sums(parent, work):
    """``work`` summed over each supernode's subtree (children come before parents)."""
    out = work.copy()
    for S in range(parent.shape[0]):
        if parent[S] >= 0:
            out[parent[S]] += out[S]
    return out


@njit(cache=True)
def inherit_group(parent, group):
    """Give every unlabelled supernode (-1) its parent's label, top down."""
    for S in range(parent.shape[0] - 1, -1, -1):
        if group[S] < 0 and parent[S] >= 0:
            group[S] = group[parent[S]]


@njit(cache=True, nogil=True)
def transpose(a, out):
    """``out[...] = a.T`` (2-D; numpy's transposed copy of a tall ``(k, n)`` array into
    ``(n, k)`` is about three times slower). Three columns (positions) take a loop
    that touches each row once: about twice as fast as the general one, close to a
    plain copy of the same bytes."""
    r, c = out.shape
    if r > c and c == 3:  # (3, n) -> (n, 3)
        a0, a1, a2 = a[0], a[1], a[2]
        for i in range(r):
            out[i, 0] = a0[i]
            out[i, 1] = a1[i]
            out[i, 2] = a2[i]
        return
    if c > r and r == 3:  # (n, 3) -> (3, n)
        o0, o1, o2 = out[0], out[1], out[2]
        for j in range(c):
            o0[j] = a[j, 0]
            o1[j] = a[j, 1]
            o2[j] = a[j, 2]
        return
    for i in range(r):
        for j in range(c):
            out[i, j] = a[j, i]


@njit(cache=True, nogil=True)
def scaled_transpose(s, a, out):
    """``out[j, i] = s[i] * a[i, j]`` (``a`` is ``(n, k)``, ``out`` ``(k, n)``); whether
    every product is finite (``p * 0`` is 0 for finite ``p``, NaN for NaN and inf)."""
    n, k = a.shape
    if k == 3:  # one pass over the rows, three independent sums
        o0, o1, o2 = out[0], out[1], out[2]
        t0 = 0.0
        t1 = 0.0
        t2 = 0.0
        for i in range(n):
            si = s[i]
            p0 = si * a[i, 0]
            p1 = si * a[i, 1]
            p2 = si * a[i, 2]
            o0[i] = p0
            o1[i] = p1
            o2[i] = p2
            t0 += p0 * 0.0
            t1 += p1 * 0.0
            t2 += p2 * 0.0
        return t0 + t1 + t2 == 0.0
    t = 0.0
    for i in range(n):
        si = s[i]
        for j in range(k):
            p = si * a[i, j]
            out[j, i] = p
            t += p * 0.0
    return t == 0.0
