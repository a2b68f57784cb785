"""Plain-NumPy formulations of the compiled kernels: the oracles of tests/test_kernels.py.

The library has one route per hot loop, the compiled kernel in
``ddgkit._kernels``. Each function here is the vectorised NumPy statement of
what a kernel computes (the library's former NumPy route), with the kernel's
signature. :func:`install` swaps them in for the kernels (and makes the
kernels' fused shortcuts decline), so a public function called under it runs
on NumPy alone; the tests compare that result with the library's to a few
ulps / a tight relative tolerance.
"""

from __future__ import annotations

import sys

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from ddgkit._frame import pow2_scale
from ddgkit.geometry.areas import corner_areas_unit
from ddgkit.geometry.metric import (
    NEXT,
    PREV,
    Metric,
    _apply_policy,
    _twice_area_unit,
    unit_scale_norms,
)
from ddgkit.mesh.edges import EdgeTopology, _pair_base


def dot3(X, Y):
    """Row-wise dot products summed left to right, ``(x + y) + z`` (the kernels' order)."""
    with np.errstate(over="ignore", under="ignore", invalid="ignore"):
        return X[:, 0] * Y[:, 0] + X[:, 1] * Y[:, 1] + X[:, 2] * Y[:, 2]


def unit_rows(X, zero=None):
    nrm = np.sqrt(dot3(X, X))
    ok = nrm > 0
    if zero is not None:
        ok &= ~zero
    out = np.zeros_like(X)
    out[ok] = X[ok] / nrm[ok, None]
    return out


# -- metric, cotangents, angles, areas --------------------------------------------------


def unit_lengths(V, F):
    """(m, 3) side lengths in a power-of-two frame: coordinate-major gathers and norms."""
    if F.shape[0] == 0:
        return np.zeros((0, 3)), 1.0
    X = np.take(np.ascontiguousarray(V.T), F, axis=1)  # (3, m, 3)
    D = np.zeros_like(X)
    np.subtract(X[:, :, 2], X[:, :, 1], out=D[:, :, 0])
    np.subtract(X[:, :, 0], X[:, :, 2], out=D[:, :, 1])
    np.subtract(X[:, :, 1], X[:, :, 0], out=D[:, :, 2])
    return unit_scale_norms(D)


def metric(V, F, degenerate):
    """``geometry.metric.metric_unchecked``: lengths in a power-of-two frame, then the policy."""
    from ddgkit._validate import as_option
    from ddgkit.geometry.metric import DEGENERATE_CHOICES

    as_option(degenerate, DEGENERATE_CHOICES, "degenerate")
    l, s = unit_lengths(V, F)
    l, keep = _apply_policy(l, degenerate, F, V.shape[0])
    return Metric(l, s, keep)


def near_faces(l):
    """``topology.near_faces``: least slack ``sum - 2 * longest`` against the prefilter."""
    from ddgkit._kernels.scale import NEAR_PREFILTER_RTOL

    a, b, c = l[:, 0], l[:, 1], l[:, 2]
    top = np.maximum(np.maximum(a, b), c)
    return np.flatnonzero((a + b + c) - 2.0 * top <= NEAR_PREFILTER_RTOL * top)


def faces_with_marked_side(F, mark):
    """``topology.faces_with_marked_side``: faces with two or more marked corners."""
    return np.flatnonzero(mark[F].sum(axis=1) >= 2)


def cotangents(l, keep):
    l2 = l * l
    num = l2[:, NEXT] + l2[:, PREV] - l2  # 2 |a||b| cos
    twice = _twice_area_unit(l)
    ok = keep & (twice > 0)
    cot = np.zeros_like(l)
    cot[ok] = num[ok] / (2.0 * twice[ok, None])
    return cot


def corner_cot(l, keep, out):
    out[:] = cotangents(l, keep)


def unit_cot(l, out):
    l2 = l * l
    num = l2[:, NEXT] + l2[:, PREV] - l2
    twice = 2.0 * _twice_area_unit(l)
    out[:] = np.divide(num, twice[:, None], out=np.zeros_like(l), where=twice[:, None] > 0)


def corner_angles_lengths(l, keep):
    """Two smaller angles by atan2 of non-negative sums, the largest as pi minus both."""
    order = np.argsort(l, axis=1, kind="stable")
    s = np.take_along_axis(l, order, axis=1)
    a, b, c = s[:, 0], s[:, 1], s[:, 2]
    four_area = 2 * _twice_area_unit(l)
    small = np.arctan2(four_area, b * b + (c - a) * (c + a))
    middle = np.arctan2(four_area, a * a + (c - b) * (c + b))
    large = np.pi - small - middle
    ang = np.zeros_like(l)
    rows = np.arange(l.shape[0])
    ang[rows, order[:, 0]] = small
    ang[rows, order[:, 1]] = middle
    ang[rows, order[:, 2]] = large
    ang[~keep] = 0.0
    return ang


def face_areas_unit(l, keep, out):
    A = 0.5 * _twice_area_unit(l)
    A[~keep] = 0.0
    out[:] = A


def vertex_corner_areas(l, keep, F, n, voronoi, out):
    c = corner_areas_unit(Metric(l, 1.0, keep), "voronoi" if voronoi else "barycentric")
    out += np.bincount(F.ravel(), weights=c.ravel(), minlength=n)


def cotan_matrix(m, F, n):
    """``W`` assembled with ``scipy.sparse`` from the NumPy cotangents."""
    from ddgkit.operators.laplacian import _assemble_edge_weights

    cot = cotangents(m.lengths, m.keep)
    return _assemble_edge_weights(F[:, NEXT].ravel(), F[:, PREV].ravel(), 0.5 * cot.ravel(), n)


# -- connectivity ----------------------------------------------------------------------


def edge_topology(F, n):
    """Unique edges by ``np.unique`` of the keys ``lo * base + hi``."""
    tail = np.roll(F, -1, axis=1)
    head = np.roll(F, -2, axis=1)
    lo = np.minimum(tail, head).ravel()
    hi = np.maximum(tail, head).ravel()
    nn = _pair_base(F)
    uniq, inverse, counts = np.unique(lo * nn + hi, return_inverse=True, return_counts=True)
    E = np.stack([uniq // nn, uniq % nn], axis=1).astype(np.int64)
    FE = inverse.reshape(F.shape).astype(np.int64)
    sign = np.where(tail < head, 1, -1).astype(np.int64)
    return E, FE, sign, counts.astype(np.int64)


def halfedge_arrays(F):
    m = F.shape[0]
    h = np.arange(3 * m, dtype=np.int64)
    k = h % 3
    base = h - k
    return base + (k + 1) % 3, base + (k + 2) % 3, np.roll(F, -1, axis=1).ravel(), h // 3


def face_components(F, n):
    """Vertex components of the face-edge graph (SciPy); faces numbered by their lowest face."""
    m = F.shape[0]
    a = F.ravel()
    b = np.roll(F, -1, axis=1).ravel()
    G = sp.coo_array((np.ones(a.size, dtype=np.int8), (a, b)), shape=(n, n)).tocsr()
    _, lab = connected_components(G, directed=False)
    flab = lab[F[:, 0]].astype(np.int64)
    first = np.full(lab.max() + 1, m, dtype=np.int64)
    np.minimum.at(first, flab, np.arange(m, dtype=np.int64))
    present = np.flatnonzero(first < m)
    order = present[np.argsort(first[present])]
    new = np.full(lab.max() + 1, -1, dtype=np.int64)
    new[order] = np.arange(order.size, dtype=np.int64)
    used = np.zeros(n, dtype=bool)
    used[F.ravel()] = True
    vlab = np.where(used, new[lab], -1).astype(np.int64)
    return order.size, new[flab], vlab


def edge_graph(V, F, n):
    E = EdgeTopology(*edge_topology(F, n)).E
    w = np.linalg.norm(V[E[:, 1]] - V[E[:, 0]], axis=1)
    rows = np.concatenate([E[:, 0], E[:, 1]])
    cols = np.concatenate([E[:, 1], E[:, 0]])
    return sp.csr_array((np.concatenate([w, w]), (rows, cols)), shape=(n, n))


# -- normals ---------------------------------------------------------------------------


def face_cross_unit(V, F):
    """``(C, s, big2)``: cross products and squared longest sides in a 2^k frame."""
    if F.shape[0] == 0:
        return np.zeros((0, 3)), 1.0, np.zeros(0)
    P = V[F]
    a = P[:, 1] - P[:, 0]
    b = P[:, 2] - P[:, 0]
    c = P[:, 2] - P[:, 1]
    s = pow2_scale(float(max(np.abs(a).max(), np.abs(b).max())))
    a, b, c = a / s, b / s, c / s
    C = np.cross(a, b)
    big2 = np.maximum(np.maximum(dot3(a, a), dot3(b, b)), dot3(c, c))
    return C, s, big2


def _zero(C, big2, rtol):
    return np.sqrt(dot3(C, C)) <= 2 * rtol * big2


def unit_face_normals(C, big2, rtol):
    zero = _zero(C, big2, rtol)
    C[:] = unit_rows(C, zero)
    return int(np.flatnonzero(zero)[0]) if zero.any() else -1


def _scatter_rows(values, F, n):
    idx = F.ravel()
    flat = values.reshape(-1, 3)
    out = np.zeros((n, 3))
    for d in range(3):
        out[:, d] = np.bincount(idx, weights=flat[:, d], minlength=n)
    return out


def area_normals_from_cross(C, big2, F, n, rtol, sum_rtol, out):
    """Unit sums of ``A_f n_f`` over each vertex's faces, zero-area faces left out.

    Rows whose sum is at most ``sum_rtol`` of the vertex's total area are zero.
    """
    zero = _zero(C, big2, rtol)
    N_f = unit_rows(C, zero)
    A_f = 0.5 * np.sqrt(dot3(C, C))
    A_f[zero] = 0.0
    S = _scatter_rows(np.repeat((A_f[:, None] * N_f)[:, None, :], 3, axis=1), F, n)
    total = np.bincount(F.ravel(), weights=np.repeat(A_f, 3), minlength=n)
    out[:] = unit_rows(S, np.sqrt(dot3(S, S)) <= sum_rtol * total)
    return int(np.flatnonzero(zero)[0]) if zero.any() else -1


def cotan_laplace_positions(V, F, cot, plus, minus):
    a = np.roll(F, -1, axis=1)
    b = np.roll(F, -2, axis=1)
    w = 0.5 * cot[:, :, None] * (V[a] - V[b])
    n = V.shape[0]
    for d in range(3):
        plus[:, d] += np.bincount(a.ravel(), weights=w[:, :, d].ravel(), minlength=n)
        minus[:, d] += np.bincount(b.ravel(), weights=w[:, :, d].ravel(), minlength=n)


def edge_face_slots(FE, FE_sign, ne, face, sign):
    """The first two (face, sign) of every edge in face order: a stable argsort."""
    order = np.argsort(FE.ravel(), kind="stable")
    e = FE.ravel()[order]
    start = np.searchsorted(e, np.arange(ne))
    count = np.bincount(e, minlength=ne)
    for j in range(2):
        has = count > j
        face[j, has] = order[start[has] + j] // 3
        sign[j, has] = FE_sign.ravel()[order[start[has] + j]]


def edge_max_abs_difference(V, E, two):
    D = V[E[two, 1]] - V[E[two, 0]]
    return float(np.abs(D).max()) if D.size else 0.0


def bending_sin_cos(V, E, two, plus, minus, N, s, sin, cos):
    D = (V[E[two, 1]] - V[E[two, 0]]) / s
    nrm = np.sqrt(dot3(D, D))
    e_hat = D / np.where(nrm > 0, nrm, 1.0)[:, None]
    n1, n2 = N[plus], N[minus]
    sin[two] = dot3(np.cross(n1, n2), e_hat)
    cos[two] = dot3(n1, n2)
    dead = ~(nrm > 0) | ~np.any(n1 != 0, axis=1) | ~np.any(n2 != 0, axis=1)
    sin[two[dead]] = 0.0
    cos[two[dead]] = 1.0


# -- intrinsic Delaunay ----------------------------------------------------------------


def flip_twins(fe, sign, E, count, keep):
    m = fe.shape[0] // 3
    T = np.full(3 * m, -1, dtype=np.int64)
    order = np.argsort(fe, kind="stable")
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    two = np.flatnonzero(count == 2)
    s1 = order[start[two]]
    s2 = order[start[two] + 1]
    Et = E[two]
    ok = (sign[s1] != sign[s2]) & (Et[:, 0] != Et[:, 1]) & (s1 // 3 != s2 // 3)
    ok &= keep[s1 // 3] & keep[s2 // 3]
    T[s1[ok]] = s2[ok]
    T[s2[ok]] = s1[ok]
    return T


def tufted_twins(F, fe, sign, ne, keep, rev_side):
    m = F.shape[0]
    Et = EdgeTopology(*edge_topology(F, int(F.max()) + 1)).E
    k = np.tile(np.arange(3, dtype=np.int64), m)
    f = np.repeat(np.arange(m, dtype=np.int64), 3)
    front = 3 * f + k
    back = 3 * (f + m) + rev_side[k]
    fwd = sign > 0
    P = np.where(fwd, front, back)
    Q = np.where(fwd, back, front)
    ok = keep[f] & (Et[fe, 0] != Et[fe, 1])
    sel = np.flatnonzero(ok)
    order = sel[np.argsort(fe[sel], kind="stable")]
    es = fe[order]
    T = np.full(6 * m, -1, dtype=np.int64)
    if es.size == 0:
        return T
    start = np.flatnonzero(np.concatenate([[True], es[1:] != es[:-1]]))
    cnt = np.diff(np.concatenate([start, [es.size]]))
    group_start = np.repeat(start, cnt)
    pos = np.arange(es.size) - group_start
    nxt = order[group_start + (pos + 1) % np.repeat(cnt, cnt)]
    a, b = P[order], Q[nxt]
    same = a // 3 == b // 3
    a, b = a[~same], b[~same]
    T[a] = b
    T[b] = a
    return T


def _angle_unit(x, y, z):
    """The angle opposite side x (as the kernel's: 0 or pi if degenerate)."""
    tw = _twice_area_unit(np.stack([x, y, z], axis=1))
    num = y * y + z * z - x * x
    return np.where(tw > 0, np.arctan2(2.0 * tw, num), np.where(num >= 0, 0.0, np.pi))


def flip_to_delaunay(l, F, T, tol, max_flips, ang):
    """Vectorised rounds of simultaneous flips (an independent set of the worst edges)."""
    m = F.shape[0]
    sides = np.arange(3 * m, dtype=np.int64)
    n_flips = 0
    while True:
        c = np.empty_like(l)
        unit_cot(l, c)
        c = c.ravel()
        cand = np.flatnonzero(T > sides)
        key = c[cand] + c[T[cand]]
        bad = key < -tol
        if not bad.any():
            return n_flips
        if n_flips > max_flips:
            return -1
        cand, key = cand[bad], key[bad]
        order = np.lexsort((cand, key))
        rank = np.zeros(cand.size, dtype=np.int64)
        rank[order] = np.arange(cand.size)
        R = np.full(3 * m, cand.size, dtype=np.int64)
        R[cand] = rank
        R[T[cand]] = rank
        best = R.reshape(m, 3).min(axis=1)
        sel = (best[cand // 3] == rank) & (best[T[cand] // 3] == rank)
        sa = cand[sel]
        sb = T[sa]
        f, a = sa // 3, sa % 3
        g, b = sb // 3, sb % 3
        a1, a2 = (a + 1) % 3, (a + 2) % 3
        b1, b2 = (b + 1) % 3, (b + 2) % 3
        p, q, r, s = F[f, a], F[f, a1], F[f, a2], F[g, b]
        e, l_rp, l_pq = l[f, a], l[f, a1], l[f, a2]
        l_qs, l_sr = l[g, b1], l[g, b2]
        tw_f = _twice_area_unit(np.stack([e, l_rp, l_pq], axis=1))
        tw_g = _twice_area_unit(np.stack([e, l_qs, l_sr], axis=1))
        px = (l_pq * l_pq - l_rp * l_rp + e * e) / (2 * e)
        sx = (l_qs * l_qs - l_sr * l_sr + e * e) / (2 * e)
        new = np.hypot(px - sx, (tw_f + tw_g) / e)
        if ang.size:  # the signposts: kept edges carried, the new edge's two computed
            a_pq, a_qs = ang[3 * f + a], ang[3 * g + b2]
            a_sr, a_rp = ang[3 * g + b], ang[3 * f + a2]
            ang[3 * f] = a_pq
            ang[3 * f + 1] = a_qs
            ang[3 * f + 2] = a_sr + _angle_unit(l_rp, new, l_sr)
            ang[3 * g] = a_sr
            ang[3 * g + 1] = a_rp
            ang[3 * g + 2] = a_pq + _angle_unit(l_qs, new, l_pq)
        F[f] = np.stack([p, q, s], axis=1)
        F[g] = np.stack([s, r, p], axis=1)
        l[f] = np.stack([l_qs, new, l_pq], axis=1)
        l[g] = np.stack([l_rp, new, l_sr], axis=1)
        perm = sides.copy()
        perm[3 * g + b1] = 3 * f
        perm[3 * f + a2] = 3 * f + 2
        perm[3 * f + a1] = 3 * g
        perm[3 * g + b2] = 3 * g + 2
        surv = np.ones(3 * m, dtype=bool)
        surv[sa] = False
        surv[sb] = False
        x = sides[surv]
        tx = T[x]
        T_new = np.full(3 * m, -1, dtype=np.int64)
        T_new[perm[x]] = np.where(tx >= 0, perm[np.maximum(tx, 0)], -1)
        T_new[3 * f + 1] = 3 * g + 1
        T_new[3 * g + 1] = 3 * f + 1
        T[:] = T_new
        n_flips += int(sa.size)


# -- heat method -----------------------------------------------------------------------


def hat_gradients(l, G, area):
    """Hat gradients in the layout (0, 0), (l2, 0), (x2, y2) of every face; zeros if flat."""
    l0, l1, l2 = l[:, 0], l[:, 1], l[:, 2]
    twice = _twice_area_unit(l)
    ok = (twice > 0) & (l2 > 0)
    safe_l2 = np.where(ok, l2, 1.0)
    x2 = (l2 * l2 + l1 * l1 - l0 * l0) / (2.0 * safe_l2)
    y2 = twice / safe_l2
    safe = np.where(ok, twice, 1.0)
    G[:, 0, 0] = -y2 / safe
    G[:, 0, 1] = (x2 - l2) / safe
    G[:, 1, 0] = -(0.0 - y2) / safe
    G[:, 1, 1] = (0.0 - x2) / safe
    G[:, 2, 0] = -0.0 / safe
    G[:, 2, 1] = l2 / safe
    G[~ok] = 0.0
    area[:] = 0.5 * twice


def heat_poisson_rhs(u, F, G, area, n, tiny):
    g = np.einsum("mk,mkd->md", u[F], G)
    norm = np.linalg.norm(g, axis=1)
    X = np.where(norm[:, None] > tiny, -g / np.maximum(norm, tiny)[:, None], 0.0)
    per = area[:, None] * np.einsum("mkd,md->mk", G, X)
    return np.bincount(F.ravel(), weights=per.ravel(), minlength=n).astype(np.float64)


# -- installing them -------------------------------------------------------------------

def strip_triangles(flat, k, nv):
    """Triangles of strip rows by cumulative maxima (kernel: ``_kernels.ply``)."""
    bad = ((flat < 0) & (flat != -1)) | (flat >= nv)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        return np.zeros((0, 3), dtype=np.int64), i, int(np.repeat(np.arange(k.size), k)[i])
    pos = np.arange(flat.size)
    begins = np.zeros(flat.size, dtype=bool)
    row_starts = np.concatenate([[0], np.cumsum(k)[:-1]])
    begins[row_starts[k > 0]] = True
    begins[1:] |= flat[:-1] == -1
    last_begin = np.maximum.accumulate(np.where(begins, pos, 0))
    t = pos - last_begin - 2  # the triangle's number in its strip
    end = np.flatnonzero((t >= 0) & (flat != -1))
    odd = (t[end] % 2) == 1
    a, b, c = flat[end - 2], flat[end - 1], flat[end]
    F = np.stack([np.where(odd, b, a), np.where(odd, a, b), c], axis=1)
    keep = (F[:, 0] != F[:, 1]) & (F[:, 1] != F[:, 2]) & (F[:, 0] != F[:, 2])
    return np.ascontiguousarray(F[keep], dtype=np.int64), -1, -1


def upper_as_lower_csc(indptr, indices, data, ip, ix, out):
    """Upper triangle of a symmetric CSR read as the lower CSC (kernel: ``_kernels.assembly``)."""
    n = ip.size - 1
    rows = np.repeat(np.arange(n, dtype=np.int64), np.diff(indptr))
    keep = indices >= rows
    ip[0] = 0
    np.cumsum(np.bincount(rows[keep], minlength=n), out=ip[1:])
    k = int(keep.sum())
    ix[:k] = indices[keep]
    out[:k] = data[keep]
    return k


def face_frames(V, F, FG, asum):
    """The exact-geodesic face rows: side lengths, corner frames, vertex angle sums."""
    for k in range(3):  # three columns, vectorised over faces
        p0 = V[F[:, (k + 1) % 3]]
        e = V[F[:, (k + 2) % 3]] - p0
        w = V[F[:, k]] - p0
        lk = np.sqrt(np.einsum("ij,ij->i", e, e))
        safe = np.where(lk > 0, lk, 1.0)
        FG[:, k] = lk
        FG[:, 3 + k] = np.einsum("ij,ij->i", w, e) / safe
        FG[:, 6 + k] = np.linalg.norm(np.cross(w, e), axis=1) / safe
    # corner j is corner k + 1 of side k = j + 2 (mod 3)
    ang = np.arctan2(FG[:, 6:], FG[:, 3:6])[:, [2, 0, 1]]
    asum += np.bincount(F.ravel(), weights=ang.ravel(), minlength=asum.shape[0])


_KERNELS = {
    "geometry": ["corner_cot", "unit_cot", "vertex_corner_areas", "unit_face_normals",
                 "area_normals_from_cross", "cotan_laplace_positions", "edge_max_abs_difference",
                 "bending_sin_cos", "hat_gradients", "heat_poisson_rhs"],
    "assembly": ["face_areas_unit", "edge_graph", "upper_as_lower_csc"],
    "topology": ["corner_angles_lengths", "edge_topology", "halfedge_arrays", "face_components",
                 "edge_face_slots", "flip_twins", "tufted_twins", "near_faces",
                 "faces_with_marked_side"],
    "flips": ["flip_to_delaunay"],
    "ply": ["strip_triangles"],
    "exact_geodesic": ["face_frames"],
}
#: fused shortcuts that return None where the general route must run
_DECLINE = {
    "topology": ["angle_terms_lengths", "halfedges"],
}
#: library helpers bound by name in several modules
_HELPERS = {
    "metric_unchecked": metric,
    "_cotan_matrix": cotan_matrix,
    "face_cross_unit": face_cross_unit,
}


def install(mp):
    """Run the library on these NumPy formulations (``mp``: a pytest MonkeyPatch)."""
    import importlib

    import ddgkit  # noqa: F401  (every module imported)

    here = sys.modules[__name__]
    for mod, names in _KERNELS.items():
        km = importlib.import_module(f"ddgkit._kernels.{mod}")
        for name in names:
            mp.setattr(km, name, getattr(here, name))
    for mod, names in _DECLINE.items():
        km = importlib.import_module(f"ddgkit._kernels.{mod}")
        for name in names:
            mp.setattr(km, name, lambda *a, **k: None)
    km = importlib.import_module("ddgkit._kernels.topology")
    mp.setattr(km, "twins", lambda edge, tail, count: (None, False))  # the sort pairs them
    for modname, mod in list(sys.modules.items()):
        if not modname.startswith("ddgkit") or mod is None:
            continue
        for name, fn in _HELPERS.items():
            if name in vars(mod) and callable(vars(mod)[name]):
                mp.setattr(mod, name, fn)
