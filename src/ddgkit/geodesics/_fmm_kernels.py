"""Compiled inner loops of fast marching (internal; imported lazily).

This module is imported only by :func:`ddgkit.fast_marching_distance`, so
``import ddgkit`` never imports numba (a core dependency). Every function
is compiled with ``cache=True``.

Layout conventions (trusted, already validated):

* ``F`` (m, 3) int64 triangles, ``L`` (m, 3) float64 side lengths, column
  ``k`` opposite corner ``k``;
* ``nbr`` (m, 3) int64: the face across the side opposite corner ``k``, or -1
  on a boundary or non-manifold edge;
* ``vf_ptr``/``vf_idx``: CSR map vertex -> incident faces;
* ``split_*`` (m, 3): for an obtuse corner, the vertex ``c`` found by unfolding
  and the unfolded lengths |wc|, |ac|, |bc| (``split_c == -1`` elsewhere);
* ``dep_ptr``/``dep_face``/``dep_corner``: CSR map vertex c -> (face, corner)
  pairs whose virtual triangles use ``c``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: how many triangles an obtuse corner may unfold across before giving up
MAX_UNFOLD = 16

_FAR = 0
_TRIAL = 1
_KNOWN = 2


@njit(cache=True)
def _third(F, f, p, q):
    """Corner of face f whose vertex is neither p nor q (-1 if none)."""
    for k in range(3):
        v = F[f, k]
        if v != p and v != q:
            return k
    return -1


@njit(cache=True)
def unfold_obtuse(F, L, nbr, split_c, split_lwc, split_lac, split_lbc, max_steps):
    """Find, for every obtuse corner, a vertex splitting it into two acute angles.

    Kimmel and Sethian (1998), Sec. 4: the triangles beyond the side opposite
    the obtuse corner ``w`` are unfolded into the plane of the face until a
    vertex ``c`` falls inside the section of directions making an acute
    angle with both sides ``wa`` and ``wb``. Fills the ``split_*`` arrays.
    """
    m = F.shape[0]
    for f in range(m):
        for k in range(3):
            k1 = (k + 1) % 3
            k2 = (k + 2) % 3
            lab = L[f, k]
            lwa = L[f, k2]  # side w-a is opposite b = corner k2
            lwb = L[f, k1]
            if lwa <= 0.0 or lwb <= 0.0:  # zero-length side: no angle to split
                continue
            cos_w = (lwa * lwa + lwb * lwb - lab * lab) / (2.0 * lwa * lwb)
            if cos_w >= 0.0:
                continue
            if cos_w < -1.0:
                cos_w = -1.0
            sin_w = math.sqrt(max(0.0, 1.0 - cos_w * cos_w))
            ax, ay = lwa, 0.0
            bx, by = lwb * cos_w, lwb * sin_w
            # current edge (p, q) with planar positions P (a side) and Q (b side)
            p = F[f, k1]
            q = F[f, k2]
            px, py, qx, qy = ax, ay, bx, by
            cur = f
            ccur = k
            for _ in range(max_steps):
                g = nbr[cur, ccur]
                if g < 0:
                    break
                kr = _third(F, g, p, q)
                if kr < 0:
                    break
                r = F[g, kr]
                kp = _third(F, g, q, r)
                kq = _third(F, g, p, r)
                lpr = L[g, kq]  # side p-r is opposite q
                lqr = L[g, kp]
                ex, ey = qx - px, qy - py
                lpq = math.sqrt(ex * ex + ey * ey)
                if lpq <= 0.0:
                    break
                ux, uy = ex / lpq, ey / lpq
                nx, ny = -uy, ux
                if nx * (-px) + ny * (-py) > 0.0:  # point the normal away from w
                    nx, ny = -nx, -ny
                x = (lpr * lpr - lqr * lqr + lpq * lpq) / (2.0 * lpq)
                y = math.sqrt(max(0.0, lpr * lpr - x * x))
                rx = px + x * ux + y * nx
                ry = py + x * uy + y * ny
                dot_a = rx * ax + ry * ay
                dot_b = rx * bx + ry * by
                cr_a = ax * ry - ay * rx  # > 0: r is counter-clockwise of a
                cr_b = rx * by - ry * bx  # > 0: r is clockwise of b
                if dot_a > 0.0 and dot_b > 0.0 and cr_a > 0.0 and cr_b > 0.0:
                    split_c[f, k] = r
                    split_lwc[f, k] = math.sqrt(rx * rx + ry * ry)
                    split_lac[f, k] = math.sqrt((rx - ax) ** 2 + (ry - ay) ** 2)
                    split_lbc[f, k] = math.sqrt((rx - bx) ** 2 + (ry - by) ** 2)
                    break
                cur = g
                if dot_b <= 0.0 or cr_a <= 0.0:
                    # r lies on the a side of the section: continue across (r, q)
                    ccur = kp
                    p = r
                    px, py = rx, ry
                else:
                    ccur = kq
                    q = r
                    qx, qy = rx, ry


@njit(cache=True)
def build_adjacency(F, n):
    """Vertex -> faces CSR map and the face across each side (-1 if none or many).

    A side shared by more than two faces (non-manifold) or by one (boundary)
    gets -1, so unfolding stops there.
    """
    m = F.shape[0]
    count = np.zeros(n + 1, dtype=np.int64)
    for f in range(m):
        for k in range(3):
            count[F[f, k] + 1] += 1
    vf_ptr = np.cumsum(count)
    fill = vf_ptr[:-1].copy()
    vf_idx = np.zeros(3 * m, dtype=np.int64)
    for f in range(m):
        for k in range(3):
            v = F[f, k]
            vf_idx[fill[v]] = f
            fill[v] += 1
    nbr = np.full((m, 3), -1, dtype=np.int64)
    for f in range(m):
        for k in range(3):
            p = F[f, (k + 1) % 3]
            q = F[f, (k + 2) % 3]
            found = -1
            hits = 0
            for j in range(vf_ptr[p], vf_ptr[p + 1]):
                g = vf_idx[j]
                if g == f:
                    continue
                if F[g, 0] == q or F[g, 1] == q or F[g, 2] == q:
                    if g != found:
                        hits += 1
                        found = g
            if hits == 1:
                nbr[f, k] = found
    return vf_ptr, vf_idx, nbr


@njit(cache=True)
def _planar_update(da, db, la, lb, c):
    """Distance at w from a planar front through a and b (inf if not causal).

    The triangle (w, a, b) has sides |wa| = la, |wb| = lb, |ab| = c. The front
    is the circle of a virtual point source s on the far side of ab with
    |sa| = da and |sb| = db; the update is |sw| when the segment sw crosses ab.
    """
    if c <= 0.0:
        return np.inf
    xw = (la * la - lb * lb + c * c) / (2.0 * c)
    yw = math.sqrt(max(0.0, la * la - xw * xw))
    sx = (da * da - db * db + c * c) / (2.0 * c)
    sy2 = da * da - sx * sx
    if sy2 < 0.0:
        return np.inf
    sy = -math.sqrt(sy2)
    den = yw - sy
    if den <= 0.0:
        return np.inf
    xi = sx + (-sy / den) * (xw - sx)
    if xi < 0.0 or xi > c:
        return np.inf
    return math.sqrt((xw - sx) ** 2 + (yw - sy) ** 2)


@njit(cache=True)
def _face_update(F, L, f, k, d, state, split_c, split_lwc, split_lac, split_lbc):
    """Best tentative distance at corner k of face f from accepted corners."""
    k1 = (k + 1) % 3
    k2 = (k + 2) % 3
    a = F[f, k1]
    b = F[f, k2]
    lwa = L[f, k2]
    lwb = L[f, k1]
    ka = state[a] == _KNOWN
    kb = state[b] == _KNOWN
    best = np.inf
    if ka:
        best = min(best, d[a] + lwa)
    if kb:
        best = min(best, d[b] + lwb)
    c = split_c[f, k]
    if c < 0:
        if ka and kb:
            best = min(best, _planar_update(d[a], d[b], lwa, lwb, L[f, k]))
        return best
    if state[c] == _KNOWN:
        lwc = split_lwc[f, k]
        best = min(best, d[c] + lwc)
        if ka:
            best = min(best, _planar_update(d[a], d[c], lwa, lwc, split_lac[f, k]))
        if kb:
            best = min(best, _planar_update(d[c], d[b], lwc, lwb, split_lbc[f, k]))
    return best


@njit(cache=True)
def _sift_up(heap_v, heap_d, pos, i):
    v = heap_v[i]
    dv = heap_d[i]
    while i > 0:
        parent = (i - 1) >> 1
        if heap_d[parent] <= dv:
            break
        heap_v[i] = heap_v[parent]
        heap_d[i] = heap_d[parent]
        pos[heap_v[i]] = i
        i = parent
    heap_v[i] = v
    heap_d[i] = dv
    pos[v] = i


@njit(cache=True)
def _sift_down(heap_v, heap_d, pos, i, size):
    v = heap_v[i]
    dv = heap_d[i]
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and heap_d[child + 1] < heap_d[child]:
            child += 1
        if heap_d[child] >= dv:
            break
        heap_v[i] = heap_v[child]
        heap_d[i] = heap_d[child]
        pos[heap_v[i]] = i
        i = child
    heap_v[i] = v
    heap_d[i] = dv
    pos[v] = i


@njit(cache=True)
def march(
    F, L, vf_ptr, vf_idx, dep_ptr, dep_face, dep_corner,
    split_c, split_lwc, split_lac, split_lbc, sources, d,
):
    """Fast marching from ``sources`` (distance 0); fills ``d`` (inf = unreached)."""
    n = d.shape[0]
    state = np.zeros(n, dtype=np.int8)
    pos = np.full(n, -1, dtype=np.int64)
    heap_v = np.zeros(n, dtype=np.int64)
    heap_d = np.zeros(n, dtype=np.float64)
    size = 0
    for s in sources:
        if state[s] == _FAR:
            d[s] = 0.0
            state[s] = _TRIAL
            heap_v[size] = s
            heap_d[size] = 0.0
            pos[s] = size
            size += 1
    while size > 0:
        v = heap_v[0]
        size -= 1
        pos[v] = -1
        if size > 0:
            heap_v[0] = heap_v[size]
            heap_d[0] = heap_d[size]
            pos[heap_v[0]] = 0
            _sift_down(heap_v, heap_d, pos, 0, size)
        state[v] = _KNOWN
        # faces around v, then the obtuse corners whose virtual triangles use v
        n_face = vf_ptr[v + 1] - vf_ptr[v]
        n_dep = dep_ptr[v + 1] - dep_ptr[v]
        for j in range(n_face * 3 + n_dep):
            if j < n_face * 3:
                f = vf_idx[vf_ptr[v] + j // 3]
                k = j % 3
            else:
                f = dep_face[dep_ptr[v] + j - n_face * 3]
                k = dep_corner[dep_ptr[v] + j - n_face * 3]
            w = F[f, k]
            if state[w] == _KNOWN:
                continue
            cand = _face_update(F, L, f, k, d, state, split_c, split_lwc, split_lac, split_lbc)
            if cand < d[w]:
                d[w] = cand
                if state[w] == _FAR:
                    state[w] = _TRIAL
                    heap_v[size] = w
                    heap_d[size] = cand
                    pos[w] = size
                    size += 1
                    _sift_up(heap_v, heap_d, pos, size - 1)
                else:
                    i = pos[w]
                    heap_d[i] = cand
                    _sift_up(heap_v, heap_d, pos, i)
