"""Compiled mesh connectivity without an edge table (internal; imported lazily).

Also the angle defect (vertex angle sums plus the boundary-edge counts that
decide between ``2 pi - sum`` and the geodesic curvature) and the half-edge
build. Both bucket the ``3 m`` sides by their lower endpoint in ``O(m)``
instead of sorting an edge table, and both give the arrays of the general
route bit for bit (tests/test_kernels.py).

Measured costs that shaped these kernels (benchmarks/run.py's timing, which
returns freed memory to the OS before every call): fresh memory costs about
0.5 ms per MB in 4 KiB pages, so scratch is allocated by NumPy (huge pages
from 4 MB) and kept small (``int32`` rows); two streams of scattered writes
in one loop cost up to twice as much as the same writes in two loops once
the arrays outgrow the caches; and on a mesh whose vertices lie scattered in
memory (a subdivided mesh) every gather of the positions costs more than
storing the lengths.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit
from .geometry import GATHER_CHUNK, atan_first_quadrant, gather_corners, twice_area
from .scale import NEAR_DEGENERATE_RTOL, NEAR_PREFILTER_RTOL, pow2_scale

#: buckets up to this size are sorted by insertion, larger ones by a merge sort
_BUCKET_INSERTION = 32


@njit(cache=True)
def _edge_table(F, n):
    """Edges sorted by (lo, hi), face-edge map and valences, as ``np.unique`` on lo*base+hi.

    One counting-sort pass buckets the half-edges by ``lo`` (in half-edge
    order); each bucket is then sorted by ``hi`` in place, stably (insertion
    below ``_BUCKET_INSERTION`` entries, a merge sort above, so a vertex of
    huge valence stays O(k log k)). Equal keys are adjacent, numbered in order:
    the order of a stable sort by ``(lo, hi)``.
    """
    m = F.shape[0]
    H = 3 * m
    hi = np.empty(H, dtype=np.int64)
    sign = np.empty(H, dtype=np.int64)
    cnt = np.zeros(n + 1, dtype=np.int64)
    for f in range(m):
        for k in range(3):
            a = F[f, (k + 1) % 3]
            b = F[f, (k + 2) % 3]
            h = 3 * f + k
            if a < b:
                hi[h] = b
                sign[h] = 1
                cnt[a + 1] += 1
            else:
                hi[h] = a
                sign[h] = -1
                cnt[b + 1] += 1
    for i in range(n):
        cnt[i + 1] += cnt[i]
    start = cnt[:n].copy()
    order = np.empty(H, dtype=np.int64)
    for f in range(m):
        for k in range(3):
            h = 3 * f + k
            lo_h = F[f, (k + 1) % 3] + F[f, (k + 2) % 3] - hi[h]
            p = cnt[lo_h]
            order[p] = h
            cnt[lo_h] = p + 1
    FE = np.empty(H, dtype=np.int64)
    counts = np.zeros(H, dtype=np.int64)
    Elo = np.empty(H, dtype=np.int64)
    Ehi = np.empty(H, dtype=np.int64)
    e = -1
    for v in range(n):
        s0 = start[v]
        s1 = cnt[v]  # the bucket's end after the scatter
        if s1 - s0 > _BUCKET_INSERTION:
            seg = order[s0:s1].copy()
            rank = np.argsort(hi[seg], kind="mergesort")
            for q in range(s1 - s0):
                order[s0 + q] = seg[rank[q]]
        else:
            for q in range(s0 + 1, s1):
                h = order[q]
                key = hi[h]
                r = q - 1
                while r >= s0 and hi[order[r]] > key:
                    order[r + 1] = order[r]
                    r -= 1
                order[r + 1] = h
        phi = -1
        for q in range(s0, s1):
            h = order[q]
            if hi[h] != phi:
                e += 1
                phi = hi[h]
                Elo[e] = v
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
    """``(E, FE, FE_sign, edge_face_count)`` of :func:`ddgkit.mesh.edges._edge_topology`.

    Counting sorts over the faces, O(m + n): ``E`` (e, 2) sorted unique
    edges ``(lo, hi)``; ``FE``, ``FE_sign`` (m, 3) the edge opposite each
    corner and +1 where the face traverses it lo to hi; counts (e,).
    """
    F = np.ascontiguousarray(F, dtype=np.int64)
    # bucket by the indices that occur (max(F) + 1), not by n_vertices: the
    # counting sort's table then stays the size of the mesh even when the
    # caller declares billions of (unused) vertices, as _pair_base does
    base = int(F.max()) + 1 if F.size else 1
    E, FE, sign, counts = _edge_table(F, base)
    return E, FE.reshape(F.shape), sign.reshape(F.shape), counts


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
        if (
            sign[g] != sign[h]
            and E[e, 0] != E[e, 1]
            and g // 3 != h // 3
            and keep[g // 3]
            and keep[h // 3]
        ):
            T[g] = h
            T[h] = g
    return T


@njit(cache=True)
def _find(parent, v):
    r = v
    while parent[r] != r:
        r = parent[r]
    while parent[v] != r:  # path compression
        nxt = parent[v]
        parent[v] = r
        v = nxt
    return r


@njit(cache=True, inline="always")
def _union(parent, u, v):
    """Join the sets of ``u`` and ``v``; the larger root joins the smaller (deterministic)."""
    a = _find(parent, u)
    b = _find(parent, v)
    if a != b:
        if a < b:
            parent[b] = a
        else:
            parent[a] = b


@njit(cache=True)
def face_components(F, n):
    """Pieces of a mesh (``_components`` of :mod:`ddgkit.mesh.topology`), union-find.

    Vertices are joined along the face sides; pieces are numbered in the order of
    their lowest face. Returns ``(count, face_labels, vertex_labels)``, ``-1`` for
    vertices no face uses.
    """
    m = F.shape[0]
    parent = np.arange(n, dtype=np.int64)
    used = np.zeros(n, dtype=np.bool_)
    for f in range(m):
        for k in range(3):
            used[F[f, k]] = True
            _union(parent, F[f, k], F[f, (k + 1) % 3])
    new = np.full(n, -1, dtype=np.int64)
    flab = np.empty(m, dtype=np.int64)
    count = 0
    for f in range(m):
        r = _find(parent, F[f, 0])
        if new[r] < 0:
            new[r] = count
            count += 1
        flab[f] = new[r]
    vlab = np.full(n, -1, dtype=np.int64)
    for v in range(n):
        if used[v]:
            vlab[v] = new[_find(parent, v)]
    return count, flab, vlab


@njit(cache=True)
def csr_components(indptr, indices, n):
    """Connected components of the graph of a symmetric CSR pattern, union-find.

    ``scipy.sparse.csgraph.connected_components(S, directed=False)``'s labels
    (pieces numbered in the order of their lowest vertex) and each piece's
    lowest vertex. Returns ``(count, labels, first)``.
    """
    parent = np.arange(n, dtype=np.int64)
    for i in range(n):
        for p in range(indptr[i], indptr[i + 1]):
            j = indices[p]
            if j > i:  # symmetric: the upper triangle joins everything
                _union(parent, i, j)  # a root is its piece's lowest vertex
    labels = np.empty(n, dtype=np.int64)
    first = np.empty(n, dtype=np.int64)
    count = 0
    for v in range(n):
        r = _find(parent, v)
        if r == v:
            labels[v] = count
            first[count] = v
            count += 1
        else:
            labels[v] = labels[r]  # r < v: labelled already
    return count, labels, first[:count].copy()


@njit(cache=True)
def tufted_twins(F, edge, sign, n_edges, keep, rev_side):
    """Twins of the tufted cover's sides (``_tufted_cover`` of intrinsic_delaunay).

    Sides ``3 f + k`` of the mesh and ``3 (f + m) + rev_side[k]`` of its reversed
    copy. The sides of each edge are bucketed in side order (a counting sort: the
    stable argsort by edge of the NumPy route); within an edge's kept, non-loop
    sides ``s_0 < ... < s_{k-1}``, the low -> high side of ``s_i`` is glued to the
    high -> low side of ``s_{i+1 mod k}``, unless both are sides of one face.
    """
    m = F.shape[0]
    H = 3 * m
    T = np.full(2 * H, -1, dtype=np.int64)
    start = np.zeros(n_edges + 1, dtype=np.int64)
    for f in range(m):
        if keep[f]:
            for k in range(3):
                if F[f, (k + 1) % 3] != F[f, (k + 2) % 3]:  # not a loop
                    start[edge[3 * f + k] + 1] += 1
    for e in range(n_edges):
        start[e + 1] += start[e]
    fill = start[:-1].copy()
    na = start[n_edges]
    P = np.empty(na, dtype=np.int64)  # per bucket slot: the side traversing low -> high
    Q = np.empty(na, dtype=np.int64)  # and the one traversing high -> low
    for f in range(m):
        if keep[f]:
            for k in range(3):
                if F[f, (k + 1) % 3] != F[f, (k + 2) % 3]:
                    h = 3 * f + k
                    e = edge[h]
                    front = h
                    back = 3 * (f + m) + rev_side[k]
                    i = fill[e]
                    fill[e] = i + 1
                    if sign[h] > 0:
                        P[i] = front
                        Q[i] = back
                    else:
                        P[i] = back
                        Q[i] = front
    # slot i's low -> high side P[i] is glued to the next slot's high -> low side B[i]
    B = np.empty(na, dtype=np.int64)
    for e in range(n_edges):
        s0 = start[e]
        c = start[e + 1] - s0
        for i in range(c):
            B[s0 + i] = Q[s0 + (i + 1) % c]
    # as the NumPy route: every T[a] = b first, then every T[b] = a
    for i in range(na):
        if P[i] // 3 != B[i] // 3:
            T[P[i]] = B[i]
    for i in range(na):
        if P[i] // 3 != B[i] // 3:
            T[B[i]] = P[i]
    return T


# ---------------------------------------------------------------------------
# angle defect: vertex angle sums and boundary-edge counts in a few streaming passes
#
# Edges are grouped by their lower endpoint: face side (a, b) is filed in row
# min(a, b) as the entry max(a, b), so an edge's entries all sit in one row and
# their number is the number of faces on it (its ``edge_face_count``). Rows are
# ``int32`` (4 bytes a side, no edge table, no sort). The per-face angle work
# runs in blocks of :data:`ANGLE_BLOCK` faces so its buffers stay in cache.

#: faces per block of the angle sweep (buffers of 3 floats a face stay in cache)
ANGLE_BLOCK = 16384


@njit(cache=True, inline="always")
def _count_face(i0, i1, i2, pos, used):
    """:func:`side_rows_count` for one face; False on a repeated vertex."""
    if i0 == i1 or i1 == i2 or i0 == i2:
        return False
    pos[min(i1, i2)] += 1
    pos[min(i2, i0)] += 1
    pos[min(i0, i1)] += 1
    used[i0] = True
    used[i1] = True
    used[i2] = True
    return True


@njit(cache=True)
def side_rows_count(F, keep, pos, used):
    """Count the sides of kept faces by lower endpoint into ``pos`` (n + 1,), mark ``used``.

    ``pos`` must be zero; on return ``pos[v]`` is the end of row ``v`` (an
    inclusive prefix sum) and ``pos[n]`` the number of sides. Returns False
    (and stops) when a kept face repeats a vertex.
    """
    n = pos.shape[0] - 1
    for f in range(F.shape[0]):
        if keep[f] and not _count_face(F[f, 0], F[f, 1], F[f, 2], pos, used):
            return False
    for i in range(1, n + 1):
        pos[i] += pos[i - 1]
    return True


@njit(cache=True, inline="always")
def _angle_args(l0, l1, l2, j, four, xs, xm, ranks):
    """The ``atan2`` arguments of one face's two smaller angles, without branches.

    As :func:`ddgkit.geometry.angles._corner_angles`: ``small = atan2(4A, b^2 +
    (c - a)(c + a))`` and ``middle = atan2(4A, a^2 + (c - b)(c + b))`` with
    ``a <= b <= c`` the sides sorted by a min/max network (exact, ties broken
    as a stable sort); ``ranks[j] = r0 + 3 r1`` holds the
    stable rank (position in ``argsort(kind="stable")``) of corners 0 and 1.
    Comparisons and selects instead of the branches of a sort: the sort's
    branches are unpredictable and, waiting on a square root, cost more than
    the arithmetic.
    """
    r0 = (l1 < l0) + (l2 < l0)
    r1 = (l0 <= l1) + (l2 < l1)
    lo = min(l0, l1)
    hi = max(l0, l1)
    a = min(lo, l2)
    b = max(lo, min(hi, l2))
    c = max(hi, l2)
    four[j] = 2 * twice_area(l0, l1, l2)
    xs[j] = b * b + (c - a) * (c + a)
    xm[j] = a * a + (c - b) * (c + b)
    ranks[j] = r0 + 3 * r1


@njit(cache=True)
def angle_block_lengths(l, f0, f1, four, xs, xm, ranks):
    """``atan2`` arguments of faces ``f0:f1`` from lengths ``l`` (slot ``f - f0``)."""
    for f in range(f0, f1):
        _angle_args(l[f, 0], l[f, 1], l[f, 2], f - f0, four, xs, xm, ranks)


@njit(cache=True)
def angle_block_scatter(F, keep, f0, f1, small, middle, ranks, angle_sum):
    """Add the corner angles of kept faces ``f0:f1`` to ``angle_sum`` and file their sides.

    The angle of rank 0, 1, 2 is ``small``, ``middle`` and ``pi - small -
    middle`` (the three sum to pi), added corner by corner in face
    order, so the sums are ``np.bincount``'s bitwise.
    """
    ang = np.empty(3)
    for f in range(f0, f1):
        if not keep[f]:
            continue
        j = f - f0
        r0 = ranks[j] % 3
        r1 = ranks[j] // 3
        ang[0] = small[j]
        ang[1] = middle[j]
        ang[2] = np.pi - small[j] - middle[j]
        a = F[f, 0]
        b = F[f, 1]
        c = F[f, 2]
        angle_sum[a] += ang[r0]
        angle_sum[b] += ang[r1]
        angle_sum[c] += ang[3 - r0 - r1]


@njit(cache=True)
def angle_block_place(keep, f0, f1, small, middle, ranks, out):
    """The corner angles of faces ``f0:f1`` into ``out`` rows (zero on dropped faces).

    Ranked as in :func:`angle_block_scatter`: the placement of
    ``geometry.angles._corner_angles`` by the stable argsort of the sides.
    """
    for f in range(f0, f1):
        if not keep[f]:
            out[f, 0] = 0.0
            out[f, 1] = 0.0
            out[f, 2] = 0.0
            continue
        j = f - f0
        r0 = ranks[j] % 3
        r1 = ranks[j] // 3
        ang = (small[j], middle[j], np.pi - small[j] - middle[j])
        out[f, 0] = ang[r0]
        out[f, 1] = ang[r1]
        out[f, 2] = ang[3 - r0 - r1]


def corner_angles_lengths(l, keep):
    """Corner angles (m, 3) of unit-frame lengths (``geometry.angles.corner_angles_of``)."""
    l = np.ascontiguousarray(l, dtype=np.float64)
    out = np.empty(l.shape)
    if l.shape[0]:
        _Sweep(l.shape[0]).corners(l, np.ascontiguousarray(keep, dtype=np.bool_), out)
    return out


@njit(cache=True)
def edge_face_slots(FE, FE_sign, ne, face, sign):
    """The first two faces of every edge, in face order, with their traversal signs.

    ``face`` and ``sign`` are (2, ne): slot ``j`` of edge ``e`` is the
    ``j``-th (face, corner) of ``FE`` naming ``e``, read face by face and
    corner by corner, which is the order of a stable argsort of
    ``FE.ravel()``. Later faces of an edge are not kept.
    """
    seen = np.zeros(ne, dtype=np.int8)
    for f in range(FE.shape[0]):
        for k in range(3):
            e = FE[f, k]
            j = seen[e]
            if j < 2:
                face[j, e] = f
                sign[j, e] = FE_sign[f, k]
                seen[e] = j + 1


@njit(cache=True)
def side_rows_fill(F, keep, pos, rows):
    """File the sides of kept faces in the rows counted by :func:`side_rows_count`.

    Side ``(u, w)`` goes into row ``min(u, w)`` as ``max(u, w)``; rows are
    filled from their ends backwards (``pos[v]`` ends as the start of row
    ``v``). A pass of its own, not part of the angle scatter: two streams of
    scattered writes at once cost far more than one after the other once the
    arrays outgrow the caches.
    """
    for f in range(F.shape[0]):
        if not keep[f]:
            continue
        a = F[f, 0]
        b = F[f, 1]
        c = F[f, 2]
        lo = min(b, c)
        p = pos[lo] - 1
        pos[lo] = p
        rows[p] = max(b, c)
        lo = min(c, a)
        p = pos[lo] - 1
        pos[lo] = p
        rows[p] = max(c, a)
        lo = min(a, b)
        p = pos[lo] - 1
        pos[lo] = p
        rows[p] = max(a, b)


@njit(cache=True)
def defects_from_rows(pos, rows, used, angle_sum, geodesic, scratch):
    """Turn ``angle_sum`` into the angle defect in place and fill ``geodesic``; count edges.

    Per row ``v`` the multiplicity of every entry is the number of kept faces
    on that edge; an edge in exactly one face adds one boundary edge at both
    ends (``b``). A vertex's ``b`` is complete once its own row is done (its
    other edges lie in rows of smaller vertices), so its defect
    ``2 pi - sum`` (interior) or geodesic curvature
    ``(2 - b / 2) pi - sum`` (boundary) is written right then, with the
    arithmetic of ``ddgkit.curvature.gaussian._angle_terms``; an empty
    ``geodesic`` is left out. ``scratch`` (2, n) int32 zeros. Returns the
    numbers of distinct edges and of used vertices.
    """
    n = pos.shape[0] - 1
    mark = scratch[0]
    b = scratch[1]
    with_geodesic = geodesic.shape[0] == n
    n_edges = 0
    n_used = 0
    pi = np.pi
    for v in range(n):
        p0 = pos[v]
        p1 = pos[v + 1]
        for p in range(p0, p1):
            mark[rows[p]] += 1
        for p in range(p0, p1):
            w = rows[p]
            k = mark[w]
            if k != 0:
                n_edges += 1
                if k == 1:
                    b[v] += 1
                    b[w] += 1
                mark[w] = 0
        t = angle_sum[v]
        g = 0.0
        if not used[v]:
            angle_sum[v] = 0.0
        elif b[v] == 0:
            angle_sum[v] = 2 * pi - t
            n_used += 1
        else:
            angle_sum[v] = 0.0
            g = (2.0 - 0.5 * b[v]) * pi - t
            n_used += 1
        if with_geodesic:
            geodesic[v] = g
    return n_edges, n_used


class _Sweep:
    """Block buffers of the angle sweep (internal)."""

    def __init__(self, m):
        self.B = B = max(1, min(ANGLE_BLOCK, m))
        self.four = np.empty(B)
        self.xs = np.empty(B)
        self.xm = np.empty(B)
        self.ranks = np.empty(B, dtype=np.int8)

    def _atan(self, k):
        """``atan2`` of the first ``k`` arguments, in place (``geometry.atan_first_quadrant``)."""
        atan_first_quadrant(self.four, self.xs, k)
        atan_first_quadrant(self.four, self.xm, k)

    def finish(self, F, keep, f0, f1, angle_sum):
        """``atan2`` of the block's arguments, then the scatter."""
        self._atan(f1 - f0)
        angle_block_scatter(F, keep, f0, f1, self.xs, self.xm, self.ranks, angle_sum)

    def corners(self, l, keep, out):
        """Every face's three corner angles into ``out`` (m, 3), block by block."""
        m = l.shape[0]
        for f0 in range(0, m, self.B):
            f1 = min(f0 + self.B, m)
            angle_block_lengths(l, f0, f1, self.four, self.xs, self.xm, self.ranks)
            self._atan(f1 - f0)
            angle_block_place(keep, f0, f1, self.xs, self.xm, self.ranks, out)

    def from_lengths(self, l, F, keep, angle_sum):
        """The sweep from lengths ``l``."""
        m = F.shape[0]
        for f0 in range(0, m, self.B):
            f1 = min(f0 + self.B, m)
            angle_block_lengths(l, f0, f1, self.four, self.xs, self.xm, self.ranks)
            self.finish(F, keep, f0, f1, angle_sum)


def _terms(F, keep, pos, used, angle_sum, n_faces, want_geodesic):
    n = angle_sum.shape[0]
    rows = np.empty(int(pos[n]), dtype=np.int32)
    side_rows_fill(F, keep, pos, rows)
    geodesic = np.empty(n if want_geodesic else 0)
    scratch = np.zeros((2, n), dtype=np.int32)
    n_edges, n_used = defects_from_rows(pos, rows, used, angle_sum, geodesic, scratch)
    return angle_sum, geodesic if want_geodesic else None, int(n_used) - int(n_edges) + n_faces


def angle_terms_lengths(l, keep, F, n, want_geodesic=True):
    """Compiled ``(defect, geodesic, chi)`` of ``ddgkit.curvature.gaussian._angle_terms``.

    From the unit-frame lengths ``l`` (m, 3) and the kept faces (``geodesic``
    is None unless ``want_geodesic``); None when a
    kept face repeats a vertex or the mesh is too large for ``int32`` rows
    (the caller's sort-based code handles those).
    """
    m = F.shape[0]
    if m == 0 or max(n, 3 * m) >= 2**31 - 1:  # int32 rows and offsets
        return None
    F = np.ascontiguousarray(F, dtype=np.int64)
    keep = np.ascontiguousarray(keep, dtype=np.bool_)
    l = np.ascontiguousarray(l, dtype=np.float64)
    pos = np.zeros(n + 1, dtype=np.int32)
    used = np.zeros(n, dtype=np.bool_)
    if not side_rows_count(F, keep, pos, used):
        return None
    angle_sum = np.zeros(n)
    _Sweep(m).from_lengths(l, F, keep, angle_sum)
    return _terms(F, keep, pos, used, angle_sum, int(pos[n]) // 3, want_geodesic)


# ---------------------------------------------------------------------------
# half-edges in three passes, no edge table


@njit(cache=True)
def halfedge_build(F, pos, out):
    """Every array of :class:`ddgkit.mesh.halfedge.Halfedges`, with the edge numbering.

    ``pos`` (base + 1,) int64 zeros, ``base > max(F)``; ``out`` (6, 3 m) int64
    receives ``twin, next, prev, vertex, edge, face``. Half-edges are grouped
    by their lower endpoint (a counting sort keyed ``hi << 32 | h``), each
    group sorted by the higher endpoint, so edges come out numbered in
    ``(lo, hi)`` order: the numbering of ``ddgkit.edges`` (``np.unique`` of
    the sorted pairs). The ``face`` row holds the keys until the end (no
    scratch array beyond ``pos``). Returns ``(n_edges, ok)``; ``ok`` is False
    on a face that repeats a vertex, an edge in more than two faces or one
    traversed twice in the same direction (the caller reports those).
    """
    m = F.shape[0]
    H = 3 * m
    base = pos.shape[0] - 1
    twin = out[0]
    nxt = out[1]
    prv = out[2]
    tail = out[3]
    edge = out[4]
    face = out[5]
    for f in range(m):
        a = F[f, 0]
        b = F[f, 1]
        c = F[f, 2]
        if a == b or b == c or a == c:
            return 0, False
        h = 3 * f
        nxt[h] = h + 1
        nxt[h + 1] = h + 2
        nxt[h + 2] = h
        prv[h] = h + 2
        prv[h + 1] = h
        prv[h + 2] = h + 1
        tail[h] = b  # h = 3 f + k runs F[f, k+1] -> F[f, k+2]
        tail[h + 1] = c
        tail[h + 2] = a
        pos[min(b, c)] += 1
        pos[min(c, a)] += 1
        pos[min(a, b)] += 1
    for i in range(base):
        pos[i + 1] += pos[i]
    # file the keys from the row ends backwards, h descending: rows end up in h order
    rows = face
    for h in range(H - 1, -1, -1):
        u = tail[h]
        w = tail[nxt[h]]
        lo = min(u, w)
        p = pos[lo] - 1
        pos[lo] = p
        rows[p] = (max(u, w) << 32) | h
    e = 0
    for v in range(base):
        p0 = pos[v]
        p1 = pos[v + 1]
        # insertion sort by (hi, h): rows are short (about 3 edges, 6 half-edges)
        for p in range(p0 + 1, p1):
            key = rows[p]
            q = p - 1
            while q >= p0 and rows[q] > key:
                rows[q + 1] = rows[q]
                q -= 1
            rows[q + 1] = key
        p = p0
        while p < p1:
            hi = rows[p] >> 32
            g = rows[p] & 0xFFFFFFFF
            q = p + 1
            while q < p1 and (rows[q] >> 32) == hi:
                q += 1
            k = q - p
            if k > 2:
                return e, False
            edge[g] = e
            if k == 2:
                h = rows[p + 1] & 0xFFFFFFFF
                if tail[g] == tail[h]:
                    return e, False
                edge[h] = e
                twin[g] = h
                twin[h] = g
            else:
                twin[g] = -1
            e += 1
            p = q
    for h in range(H):
        face[h] = h // 3
    return e, True


def halfedges(F, n):
    """``(twin, next, prev, vertex, edge, face, n_edges)`` of ``F``; None: use the general route.

    The six arrays are rows of one ``(6, 3 m)`` block (one allocation, large
    enough for the kernel's huge pages); None on the input
    :func:`halfedge_build` rejects (so that the general route names the
    problem) and on meshes too large for its 32-bit keys.
    """
    m = F.shape[0]
    if m == 0 or 3 * m >= 2**32:
        return None
    F = np.ascontiguousarray(F, dtype=np.int64)
    # bucket by the indices that occur when n is far larger than the mesh
    base = n if n <= 4 * m + 16 else int(F.max()) + 1
    if base >= 2**31:
        return None
    pos = np.zeros(base + 1, dtype=np.int64)
    out = np.empty((6, 3 * m), dtype=np.int64)
    n_edges, ok = halfedge_build(F, pos, out)
    if not ok:
        return None
    return (*out, int(n_edges))


# ---------------------------------------------------------------------------
# one gather of the positions: unscaled lengths, scaled afterwards (exactly)


@njit(cache=True, inline="always")
def _norm_probe(d0, d1, d2):
    # length (the operations of geometry._side before scaling), largest and least
    # nonzero |coordinate difference|
    a0 = abs(d0)
    a1 = abs(d1)
    a2 = abs(d2)
    t0 = a0 if a0 > 0.0 else np.inf
    t1 = a1 if a1 > 0.0 else np.inf
    t2 = a2 if a2 > 0.0 else np.inf
    sq = d0 * d0
    sq += d1 * d1
    sq += d2 * d2
    return math.sqrt(sq), max(a0, a1, a2), min(t0, t1, t2)


@njit(cache=True, inline="always")
def _measure_face(P, r0, r1, r2, l, f, big, tiny, margin):
    """Lengths of face ``f``, corners rows ``r0, r1, r2`` of ``P``, into ``l``; probes updated."""
    x0, y0, z0 = P[r0, 0], P[r0, 1], P[r0, 2]
    x1, y1, z1 = P[r1, 0], P[r1, 1], P[r1, 2]
    x2, y2, z2 = P[r2, 0], P[r2, 1], P[r2, 2]
    # side k runs p_{k+1} -> p_{k+2}, as geometry._side(V, i_{k+1}, i_{k+2})
    a = _norm_probe(x2 - x1, y2 - y1, z2 - z1)
    b = _norm_probe(x0 - x2, y0 - y2, z0 - z2)
    c = _norm_probe(x1 - x0, y1 - y0, z1 - z0)
    l[f, 0] = a[0]
    l[f, 1] = b[0]
    l[f, 2] = c[0]
    big = max(big, a[1], b[1], c[1])
    tiny = min(tiny, a[2], b[2], c[2])
    slack = min(b[0] + c[0] - a[0], c[0] + a[0] - b[0], a[0] + b[0] - c[0])
    margin = min(margin, slack - NEAR_DEGENERATE_RTOL * max(a[0], b[0], c[0]))
    return big, tiny, margin


@njit(cache=True)
def measure_faces(V, F, l, chunk=GATHER_CHUNK):
    """Side lengths before scaling into ``l`` (m, 3), with the scale probe, in one pass.

    Returns ``(big, tiny, margin)``: ``big`` is ``geometry.max_abs_side``
    (the same maximum of the same differences), ``tiny`` the least nonzero
    coordinate difference, ``margin`` the least over the faces of
    ``slack - NEAR_DEGENERATE_RTOL * longest`` (``slack`` the face's least
    triangle-inequality slack): positive when no face is near degenerate.
    Dividing by the power of two ``s`` is exact for every length here when
    nothing is near under- or overflow (the caller checks ``tiny`` and
    ``big``), so ``l / s`` is then bitwise the lengths of
    ``geometry.side_lengths`` in the frame scaled by ``s``. The faces go by
    chunks of ``chunk`` faces: their corners are first copied to a small buffer
    (``geometry.gather_corners``), then measured
    from it, so many cache misses on the positions are in flight at once.
    """
    m = F.shape[0]
    big = 0.0
    tiny = np.inf
    margin = np.inf
    b = np.empty((3 * chunk, 3))
    for f0 in range(0, m, chunk):
        k = min(chunk, m - f0)
        gather_corners(V, F, f0, k, b)
        for q in range(k):
            big, tiny, margin = _measure_face(
                b, 3 * q, 3 * q + 1, 3 * q + 2, l, f0 + q, big, tiny, margin
            )
    return big, tiny, margin


@njit(cache=True)
def near_faces(l):
    """The faces (ascending) of (m, 3) lengths ``l`` that may be degenerate.

    Those whose least triangle-inequality slack is at most
    ``NEAR_PREFILTER_RTOL`` of their longest side: a superset of the faces
    ``geometry.metric.degenerate_mask`` refuses, which is then evaluated on
    them alone. O(m) over the stored lengths, the answer copied out of an
    (m,) scratch buffer.
    """
    m = l.shape[0]
    out = np.empty(m, dtype=np.int64)
    k = 0
    for f in range(m):
        a = l[f, 0]
        b = l[f, 1]
        c = l[f, 2]
        slack = min(b + c - a, c + a - b, a + b - c)
        if slack <= NEAR_PREFILTER_RTOL * max(a, b, c):
            out[k] = f
            k += 1
    return out[:k].copy()


@njit(cache=True)
def faces_with_marked_side(F, mark):
    """The faces (ascending) with at least two corners where ``mark`` (n,) bool is set.

    Every face sharing an edge with a face whose corners are all marked is
    among them; O(m), the answer copied out of an (m,) scratch buffer.
    """
    m = F.shape[0]
    out = np.empty(m, dtype=np.int64)
    k = 0
    for f in range(m):
        hits = np.int64(mark[F[f, 0]]) + np.int64(mark[F[f, 1]]) + np.int64(mark[F[f, 2]])
        if hits >= 2:
            out[k] = f
            k += 1
    return out[:k].copy()


def scaled_policy(big, tiny, margin):
    """``inv``, the exact power of two that takes :func:`measure_faces`' lengths to the frame.

    The frame's lengths are ``l * inv``, bitwise those of the default metric
    (``degenerate="mollify"``) because ``margin > 0`` says no face is near
    enough to degenerate for mollification to touch it. None when a face is
    (the caller's general route then decides, face by face) or when some
    value is close enough to under- or overflow that scaling afterwards might
    round differently (the caller then measures in the scaled frame directly).
    """
    s = pow2_scale(big)
    # every difference, square, sum and length stays normal in both frames
    if not (big <= 2.0**510 and tiny >= 2.0**-510 * max(1.0, s) and s >= 2.0**-510):
        return None
    if not margin > 0.0:
        return None
    return 1.0 / s
