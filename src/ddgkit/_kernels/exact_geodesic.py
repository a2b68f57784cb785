"""Compiled window propagation of the exact polyhedral distance (internal).

Used by :mod:`ddgkit.geodesics.exact`. Layout (trusted, already validated):

* ``FI`` (m, 12) int64, per face: the corners (columns 0-2; side ``k`` of
  face ``f`` runs from corner ``k + 1`` to corner ``k + 2`` (mod 3) and is
  opposite corner ``k``), the face across each side (3-5; -1 when the
  propagation is cut there: boundary, non-manifold or degenerate), that
  side's index in it (6-8) and the edge id of each side (9-11);
* ``FG`` (m, 9) float64, per face: the side lengths (0-2) and corner ``k`` in
  the frame of side ``k`` (corner ``k + 1`` at the origin, corner ``k + 2``
  at ``(L, 0)``): x (3-5) and y > 0 (6-8). One row each, so a step reads a
  few cache lines of a face, not one per quantity;
* ``pseudo`` (n,) bool: vertices that may emit windows (saddles, boundary
  and non-manifold vertices; flat vertices do not);
* ``vf_ptr``, ``vf_face``, ``vf_corner``: CSR map vertex -> (face, corner).

A window lives on side ``k`` of face ``f`` and propagates into ``f``: an
interval ``[b0, b1]`` of the side (distance from corner ``k + 1``), an
unfolded source ``(sx, sy)`` with ``sy <= 0`` in the side's frame, and the
source's own distance ``sig``; a point ``x`` of the interval is at distance
``sig + |(x, 0) - (sx, sy)|``. The windows are rows of one float64 table
(see ``_B0`` .. ``_NEXT``), linked per edge in nearly sorted order of
their intervals.

Speed notes (measured on nefertiti, 100k faces, 2M windows): numba counts
references atomically for every array passed to a function that it does not
inline, so the per-window steps take scalars only and the admission of a
window is written out inside :func:`propagate`; the heap and the tables grow
in an outer loop around the loop of steps (an array reassigned inside that
loop would be counted on every step). Together these took the propagation from 3.4 s to
1.4 s; ``sqrt`` in place of libm's ``hypot`` to 1.0 s; a 4-ary heap, growth
outside the loop of steps, a window table sized for 24 windows per face and
the per-face rows to 0.85 s.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit


@njit(cache=True)
def face_frames(V, F, FG, asum):
    """Each face's ``FG`` row (side lengths, corners in their sides' frames) and angle sums.

    Side ``k`` has length ``|e|`` with ``e = V[c2] - V[c1]`` (``c1, c2`` the
    corners ``k + 1``, ``k + 2``); corner ``k`` sits at ``(w . e, |w x e|) / |e|``
    with ``w = V[ck] - V[c1]`` (divided by 1 for a zero-length side). The
    angle at corner ``k + 1`` is ``atan2(y, x)`` of side ``k``'s frame, added
    to ``asum`` of that vertex (in face order).
    """
    for f in range(F.shape[0]):
        for k in range(3):
            i0 = F[f, (k + 1) % 3]
            i1 = F[f, (k + 2) % 3]
            i2 = F[f, k]
            ex = V[i1, 0] - V[i0, 0]
            ey = V[i1, 1] - V[i0, 1]
            ez = V[i1, 2] - V[i0, 2]
            wx = V[i2, 0] - V[i0, 0]
            wy = V[i2, 1] - V[i0, 1]
            wz = V[i2, 2] - V[i0, 2]
            lk = math.sqrt(ex * ex + ey * ey + ez * ez)
            safe = lk if lk > 0.0 else 1.0
            cx = wy * ez - wz * ey
            cy = wz * ex - wx * ez
            cz = wx * ey - wy * ex
            FG[f, k] = lk
            FG[f, 3 + k] = (wx * ex + wy * ey + wz * ez) / safe
            FG[f, 6 + k] = math.sqrt(cx * cx + cy * cy + cz * cz) / safe
        for j in range(3):  # corner j is corner k + 1 of side k = j + 2 (mod 3)
            k = (j + 2) % 3
            asum[F[f, j]] += math.atan2(FG[f, 6 + k], FG[f, 3 + k])


@njit(cache=True)
def vertex_fans(F, n, nbr, vf_ptr, vf_face, vf_corner):
    """``True`` for vertices whose faces do not form one fan across manifold sides."""
    m = F.shape[0]
    stamp = np.full(m, -1, dtype=np.int64)
    stack = np.empty(max(m, 1), dtype=np.int64)
    out = np.zeros(n, dtype=np.bool_)
    for v in range(n):
        lo = vf_ptr[v]
        hi = vf_ptr[v + 1]
        if hi - lo < 2:
            continue
        f0 = vf_face[lo]
        stamp[f0] = v
        top = 0
        stack[0] = f0
        top = 1
        seen = 1
        while top > 0:
            top -= 1
            f = stack[top]
            c = 0
            for j in range(3):
                if F[f, j] == v:
                    c = j
            for s in ((c + 1) % 3, (c + 2) % 3):  # the two sides through v
                g = nbr[f, s]
                if g >= 0 and stamp[g] != v:
                    stamp[g] = v
                    stack[top] = g
                    top += 1
                    seen += 1
        if seen != hi - lo:
            out[v] = True
    return out


@njit(cache=True)
def _hyp(x, y):
    """``sqrt(x^2 + y^2)``, without libm's ``hypot`` guards (a quarter of the time).

    The propagation runs in a unit frame (the mesh scaled to an extent near
    1), so the squares neither overflow nor underflow to a distance that
    matters next to the pruning tolerance.
    """
    return math.sqrt(x * x + y * y)


@njit(cache=True)
def _grow(a):
    """``a`` copied into an array of twice its rows (1-d or 2-d)."""
    b = np.empty((2 * a.shape[0],) + a.shape[1:], dtype=a.dtype)
    b[: a.shape[0]] = a
    return b


#: columns of the window table ``W`` (one row of eight float64 per window, so
#: that reading a window touches one or two cache lines): the interval, the
#: unfolded source, its distance, the face and side it enters (side -1: dead)
#: and the next window on the same edge (-1: none; indices are exact in float64)
_B0, _B1, _SX, _SY, _SIG, _F, _K, _NEXT = 0, 1, 2, 3, 4, 5, 6, 7
_NCOL = 8


@njit(cache=True)
def _heap_push(hk, hi, size, key, item):
    """Add ``item`` with ``key`` to a 4-ary min-heap of ``size`` items (room assumed).

    Four children per node halve the depth of a binary heap: a pop, the
    common operation here, makes half as many poorly predicted moves.
    """
    i = size
    while i > 0:
        p = (i - 1) >> 2
        if hk[p] <= key:
            break
        hk[i] = hk[p]
        hi[i] = hi[p]
        i = p
    hk[i] = key
    hi[i] = item


@njit(cache=True)
def _heap_pop(hk, hi, size):
    """Remove the top of a 4-ary heap of ``size`` items (the caller read it first)."""
    size -= 1
    key = hk[size]
    item = hi[size]
    i = 0
    while True:
        c = 4 * i + 1
        if c >= size:
            break
        last = min(c + 4, size)
        best = c
        bk = hk[c]
        for j in range(c + 1, last):
            if hk[j] < bk:
                bk = hk[j]
                best = j
        if bk >= key:
            break
        hk[i] = bk
        hi[i] = hi[best]
        i = best
    if size > 0:
        hk[i] = key
        hi[i] = item


@njit(cache=True)
def _trim(b0, b1, lth, sx, sy, sig, d0, d1, tol):
    """Cut the parts of ``[b0, b1]`` where the window loses to a side's endpoints.

    ``d0 + x`` and ``d1 + (lth - x)`` are true path lengths to the point ``x``
    (through the endpoints, along the side); ``sig + |x - s| - x`` never
    increases with ``x``, so the part beaten by corner 0 is a prefix and the
    part beaten by corner 1 a suffix. Returns ``(b0, b1, alive)``.
    """
    if sig + _hyp(b0 - sx, sy) > d0 + b0 + tol:
        if sig + _hyp(b1 - sx, sy) > d0 + b1 + tol:
            return b0, b1, False
        dd = d0 - sig
        den = 2.0 * (sx + dd)
        if den > 0.0:
            t = (sx * sx + sy * sy - dd * dd) / den
            if t > b0:
                b0 = min(t, b1)
    if sig + _hyp(b1 - sx, sy) > d1 + (lth - b1) + tol:
        if sig + _hyp(b0 - sx, sy) > d1 + (lth - b0) + tol:
            return b0, b1, False
        dd = d1 - sig
        mx = lth - sx
        den = 2.0 * (mx + dd)
        if den > 0.0:
            t = lth - (mx * mx + sy * sy - dd * dd) / den
            if t < b1:
                b1 = max(t, b0)
    return b0, b1, b1 > b0


@njit(cache=True)
def _beaten(t0, t1, sx, sy, sig, px, py, dp, tol):
    """Whether the window ``[t0, t1]`` loses everywhere to the vertex at ``p``.

    ``dp + |x - p|`` is a true path length when ``p`` is a corner of the face
    the window enters. The points where ``|x - s| - |x - p| > dp - sig`` form
    a convex set (one side of a hyperbola branch) when ``dp > sig``, so the
    window is beaten everywhere when it is beaten at both ends.
    """
    c = dp - sig + tol
    if not c > 0.0:
        return False
    if _hyp(t0 - sx, sy) - _hyp(t0 - px, py) <= c:
        return False
    return _hyp(t1 - sx, sy) - _hyp(t1 - px, py) > c


@njit(cache=True)
def _ray_hit(sx, sy, b, ax, ay, qx, qy):
    """Where the ray from ``s`` through ``(b, 0)`` meets ``a + u (q - a)``: ``u`` in [0, 1]."""
    dx = b - sx
    dy = -sy
    num = dx * (sy - ay) - dy * (sx - ax)
    den = dx * (qy - ay) - dy * (qx - ax)
    if den == 0.0:
        return 0.0
    u = num / den
    if u < 0.0:
        return 0.0
    if u > 1.0:
        return 1.0
    return u


@njit(cache=True)
def _dist(t, x, y, sig):
    return sig + _hyp(t - x, y)


@njit(cache=True)
def _piece_label(u0, u1, dstart, dend, xn, yn, sn, xo, yo, so, tol, same):
    """Which window is shorter on ``[u0, u1]`` (a piece between crossings).

    ``dstart`` and ``dend``: the new window's distance minus the old one's at
    ``u0`` and ``u1``. 1: the old is shorter, -1: the new, 0: a tie (only when
    both enter the same face), -2: undecided (the midpoint and the ends
    disagree: nobody loses there, which guards against a lost root).
    """
    dl = _dist(0.5 * (u0 + u1), xn, yn, sn) - _dist(0.5 * (u0 + u1), xo, yo, so)
    if dl > tol and dstart > -tol and dend > -tol:
        return 1
    if dl < -tol and dstart < tol and dend < tol:
        return -1
    if same and abs(dl) <= tol and abs(dstart) <= tol and abs(dend) <= tol:
        return 0
    return -2


@njit(cache=True)
def _clip_pair(a0, a1, xn, yn, sn, b0, b1, xo, yo, so, tol, same):
    """Trim a new window ``a`` and an old one ``b`` on one edge against each other.

    Both in the edge's canonical coordinates. Where the two distance
    functions are within ``tol`` the old window is kept if the two enter the
    same face (``same``), both otherwise. Only a part at an
    end of an interval is cut (a window beaten in its middle keeps it), so
    every window stays one interval. Returns ``(a0, a1, b0, b1)``; an
    interval with ``a1 < a0`` is dead.
    """
    p0 = max(a0, b0)
    p1 = min(a1, b1)
    if not p1 > p0:
        return a0, a1, b0, b1
    # clear cases first: one window's smallest value on the overlap above the
    # other's largest (the distances are convex in t: largest at an end)
    hn0 = _dist(p0, xn, yn, sn)
    hn1 = _dist(p1, xn, yn, sn)
    ho0 = _dist(p0, xo, yo, so)
    ho1 = _dist(p1, xo, yo, so)
    if xn <= p0:
        nmin = hn0
    elif xn >= p1:
        nmin = hn1
    else:
        nmin = sn - yn
    if xo <= p0:
        omin = ho0
    elif xo >= p1:
        omin = ho1
    else:
        omin = so - yo
    if nmin > max(ho0, ho1) + tol:
        return (max(a0, p1) if p0 == a0 else a0), (min(a1, p0) if p1 == a1 else a1), b0, b1
    if omin > max(hn0, hn1) + tol:
        return a0, a1, (max(b0, p1) if p0 == b0 else b0), (min(b1, p0) if p1 == b1 else b1)
    # where the two distances are equal: squared twice, a quadratic in t
    c = so - sn
    A = 2.0 * (xo - xn)
    B = xn * xn + yn * yn - xo * xo - yo * yo - c * c
    qa = A * A - 4.0 * c * c
    qb = 2.0 * A * B + 8.0 * c * c * xo
    qc = B * B - 4.0 * c * c * (xo * xo + yo * yo)
    r1 = np.inf
    r2 = np.inf
    if qa != 0.0:
        disc = qb * qb - 4.0 * qa * qc
        if disc >= 0.0:
            q = -0.5 * (qb + math.copysign(math.sqrt(disc), qb))
            r1 = q / qa
            if q != 0.0:
                r2 = qc / q
    elif qb != 0.0:
        r1 = -qc / qb
    if r2 < r1:
        r1, r2 = r2, r1
    # the overlap cut at the roots inside it: npc <= 3 pieces between the
    # points x (a tuple, so that the pieces need no scratch arrays)
    x1 = p1
    x2 = p1
    npc = 1
    if p0 < r1 < p1:
        x1 = r1
        npc = 2
    if p0 < r2 < p1 and r2 != r1:
        if npc == 1:
            x1 = r2
        else:
            x2 = r2
        npc += 1
    pts = (p0, x1, x2, p1)  # x1 and x2 default to p1, so pts[npc] == p1
    # the new distance minus the old at the points (known at the overlap's ends)
    e0 = hn0 - ho0
    e3 = hn1 - ho1
    e1 = e3 if npc == 1 else _dist(x1, xn, yn, sn) - _dist(x1, xo, yo, so)
    e2 = e3 if npc < 3 else _dist(x2, xn, yn, sn) - _dist(x2, xo, yo, so)
    # lab: 1 old better, -1 new better, 0 tie, -2 undecided (nobody loses)
    l0 = _piece_label(p0, x1, e0, e1, xn, yn, sn, xo, yo, so, tol, same)
    l1 = _piece_label(x1, x2, e1, e2, xn, yn, sn, xo, yo, so, tol, same) if npc > 1 else 0
    l2 = _piece_label(x2, p1, e2, e3, xn, yn, sn, xo, yo, so, tol, same) if npc > 2 else 0
    lab = (l0, l1, l2)
    # the new window loses where lab >= 0, the old one where lab == -1
    na0, na1, nb0, nb1 = a0, a1, b0, b1
    if p0 == a0:
        i = 0
        while i < npc and lab[i] >= 0:
            i += 1
        na0 = pts[i]
    if p1 == a1:
        i = npc - 1
        while i >= 0 and lab[i] >= 0:
            i -= 1
        na1 = pts[i + 1]
    if p0 == a0 and p1 == a1 and na0 >= na1:
        na1 = -1.0
        na0 = 0.0
    if p0 == b0:
        i = 0
        while i < npc and lab[i] == -1:
            i += 1
        nb0 = pts[i]
    if p1 == b1:
        i = npc - 1
        while i >= 0 and lab[i] == -1:
            i -= 1
        nb1 = pts[i + 1]
    if p0 == b0 and p1 == b1 and nb0 >= nb1:
        nb1 = -1.0
        nb0 = 0.0
    return na0, na1, nb0, nb1


@njit(cache=True)
def propagate(FI, FG, n_edges, pseudo, vf_ptr, vf_face, vf_corner, sources, targets, d, tol,
              rows):
    """Exact distance from ``sources`` into ``d`` (in place; ``inf`` = unreached).

    With a non-empty ``targets`` the propagation stops once every target's
    distance is below the smallest key left in the queue. Returns the number
    of windows created. ``rows``: the window table's first size (it doubles
    when full; the caller reserves about as many rows as it expects windows,
    as untouched pages cost nothing and each doubling copies the table).
    """
    n = d.shape[0]
    maxdeg = 1
    for v in range(n):
        maxdeg = max(maxdeg, vf_ptr[v + 1] - vf_ptr[v])
    # one step pushes at most 5 items per face of a vertex (two vertices, a
    # window and its two ends) or 7 for a window, and creates at most one
    # window per face of a vertex or two for a window: with that much room left
    # at the top of a step, its pushes never reallocate
    push_max = 5 * maxdeg + 8
    W = np.empty((max(rows, 1), _NCOL))
    head = np.full(n_edges, -1, dtype=np.int64)
    nw = 0
    hk = np.empty(sources.shape[0] + push_max + 16)
    hi = np.empty(hk.shape[0], dtype=np.int64)
    hsize = 0
    emitted = np.full(n, np.inf)
    for s in sources:
        d[s] = 0.0
    for s in sources:
        _heap_push(hk, hi, hsize, 0.0, -(s + 1))
        hsize += 1
    nt = targets.shape[0]
    bound = -1.0
    pops = 0
    next_check = 0
    # candidate windows of one step (a vertex: one per incident face)
    ccap = maxdeg + 2
    cg = np.empty(ccap, dtype=np.int64)
    ck = np.empty(ccap, dtype=np.int64)
    c0 = np.empty(ccap)
    c1 = np.empty(ccap)
    cx_ = np.empty(ccap)
    cy_ = np.empty(ccap)
    cs = np.empty(ccap)
    finished = False
    while not finished:
        # the tables grow out here, never inside the loop of steps: numba
        # would count references to a reassigned array on every step
        if hsize + push_max > hk.shape[0]:
            hk = _grow(hk)
            hi = _grow(hi)
        if nw + ccap > W.shape[0]:
            W = _grow(W)
        finished = True
        while hsize > 0:
            if hsize + push_max > hk.shape[0] or nw + ccap > W.shape[0]:
                finished = False
                break
            key = hk[0]
            item = hi[0]
            _heap_pop(hk, hi, hsize)
            hsize -= 1
            pops += 1
            if nt > 0 and (key > bound or (bound == np.inf and pops >= next_check)):
                # every target is final once the queue's smallest key passes them all
                # (re-read while some is still unreached, every max(64, nt / 4) pops)
                bound = 0.0
                for t in targets:
                    if d[t] > bound:
                        bound = d[t]
                next_check = pops + max(64, nt // 4)
                if key > bound:
                    break
            nc = 0
            if item < 0:
                # a vertex emits windows from its (final) distance
                v = -item - 1
                dv = d[v]
                if key > dv or dv >= emitted[v]:
                    continue
                emitted[v] = dv
                for p in range(vf_ptr[v], vf_ptr[v + 1]):
                    f = vf_face[p]
                    c = vf_corner[p]
                    c1_ = (c + 1) % 3
                    c2_ = (c + 2) % 3
                    a = FI[f, c1_]
                    b = FI[f, c2_]
                    for u, du in ((a, dv + FG[f, c2_]), (b, dv + FG[f, c1_])):
                        if du < d[u]:
                            d[u] = du
                            if pseudo[u]:
                                _heap_push(hk, hi, hsize, du, -(u + 1))
                                hsize += 1
                    g = FI[f, 3 + c]
                    if g < 0:
                        continue
                    kg = FI[f, 6 + c]
                    lg = FG[g, kg]
                    cg[nc] = g
                    ck[nc] = kg
                    c0[nc] = 0.0
                    c1[nc] = lg
                    cx_[nc] = FG[f, 3 + c] if FI[g, (kg + 1) % 3] == a else lg - FG[f, 3 + c]
                    cy_[nc] = -FG[f, 6 + c]
                    cs[nc] = dv
                    nc += 1
            else:
                # a window propagates across its face
                w = item
                k = int(W[w, _K])
                if k < 0:
                    continue
                f = int(W[w, _F])
                sx = W[w, _SX]
                sy = W[w, _SY]
                sig = W[w, _SIG]
                k1 = (k + 1) % 3
                k2 = (k + 2) % 3
                vc = FI[f, k]
                lth = FG[f, k]
                b0 = W[w, _B0]
                b1 = W[w, _B1]
                cx = FG[f, 3 + k]
                cy = FG[f, 6 + k]
                xc = sx + (cx - sx) * (-sy) / (cy - sy)
                if xc >= b0 - tol and xc <= b1 + tol:
                    dc = sig + _hyp(cx - sx, cy - sy)
                    if dc < d[vc]:
                        d[vc] = dc
                        if pseudo[vc]:
                            _heap_push(hk, hi, hsize, dc, -(vc + 1))
                            hsize += 1
                for side in range(2):
                    # side 0: corner k+1 (origin) -> corner k (C), opposite corner k+2
                    # side 1: corner k (C) -> corner k+2 ((lth, 0)), opposite corner k+1
                    if side == 0:
                        if not b0 < xc:
                            continue
                        j = k2
                        ax = 0.0
                        u0 = _ray_hit(sx, sy, b0, 0.0, 0.0, cx, cy)
                        u1 = 1.0 if b1 >= xc else _ray_hit(sx, sy, b1, 0.0, 0.0, cx, cy)
                        x0 = u0 * cx
                        y0 = u0 * cy
                        x1 = u1 * cx
                        y1 = u1 * cy
                    else:
                        if not b1 > xc:
                            continue
                        j = k1
                        ax = lth
                        u0 = 1.0 if b0 <= xc else _ray_hit(sx, sy, b0, lth, 0.0, cx, cy)
                        u1 = _ray_hit(sx, sy, b1, lth, 0.0, cx, cy)
                        x0 = lth + u0 * (cx - lth)
                        y0 = u0 * cy
                        x1 = lth + u1 * (cx - lth)
                        y1 = u1 * cy
                    g = FI[f, 3 + j]
                    if g < 0:
                        continue
                    kg = FI[f, 6 + j]
                    lg = FG[g, kg]
                    # the side's endpoints in this frame: (ax, 0) and C
                    if FI[g, (kg + 1) % 3] == vc:
                        qx0 = cx
                        qy0 = cy
                        qx1 = ax
                        qy1 = 0.0
                    else:
                        qx0 = ax
                        qy0 = 0.0
                        qx1 = cx
                        qy1 = cy
                    ex = qx1 - qx0
                    ey = qy1 - qy0
                    el = _hyp(ex, ey)
                    ex /= el
                    ey /= el
                    rx = sx - qx0
                    ry = sy - qy0
                    t0 = (x0 - qx0) * ex + (y0 - qy0) * ey
                    t1 = (x1 - qx0) * ex + (y1 - qy0) * ey
                    if t0 > t1:
                        t0, t1 = t1, t0
                    if t0 < tol * lg:
                        t0 = 0.0
                    if t1 > lg - tol * lg:
                        t1 = lg
                    if not t1 > t0:
                        continue
                    cg[nc] = g
                    ck[nc] = kg
                    c0[nc] = t0
                    c1[nc] = t1
                    cx_[nc] = rx * ex + ry * ey
                    cy_[nc] = -abs(ex * ry - ey * rx)
                    cs[nc] = sig
                    nc += 1
            for i in range(nc):
                # admit candidate i on side kg of face g: cut by the side's
                # endpoints, dropped when the face's third corner beats it
                # everywhere, then trimmed against (and trimming) the windows
                # already on the edge (written out here, not as a function: numba
                # would count references to every array passed, 2M times)
                g = cg[i]
                kg = ck[i]
                nsx = cx_[i]
                nsy = cy_[i]
                sig = cs[i]
                lg = FG[g, kg]
                q0 = FI[g, (kg + 1) % 3]
                q1 = FI[g, (kg + 2) % 3]
                t0, t1, ok = _trim(c0[i], c1[i], lg, nsx, nsy, sig, d[q0], d[q1], tol)
                if not ok:
                    continue
                if _beaten(t0, t1, nsx, nsy, sig, FG[g, 3 + kg], FG[g, 6 + kg], d[FI[g, kg]], tol):
                    continue
                # canonical coordinates of the edge: from its lower vertex
                flip = q0 > q1
                if flip:
                    a0 = lg - t1
                    a1 = lg - t0
                    xn = lg - nsx
                else:
                    a0 = t0
                    a1 = t1
                    xn = nsx
                e = FI[g, 9 + kg]
                # the edge's windows are listed by the start of their interval
                # (canonical coordinates; clipping can move a start, so the
                # order is only nearly sorted, and a window the scan then
                # misses is merely not clipped, never wrong): the scan stops
                # at the first window starting past the new one's end
                prev = -1
                ins = -1  # the new window goes after this one (-1: first)
                o = head[e]
                while o >= 0:
                    nxt = int(W[o, _NEXT])
                    ko = int(W[o, _K])
                    if ko < 0:  # unlink dead windows
                        if prev < 0:
                            head[e] = nxt
                        else:
                            W[prev, _NEXT] = nxt
                        o = nxt
                        continue
                    fo = int(W[o, _F])
                    lo = FG[fo, ko]
                    oflip = FI[fo, (ko + 1) % 3] > FI[fo, (ko + 2) % 3]
                    if oflip:
                        b0 = lo - W[o, _B1]
                        b1 = lo - W[o, _B0]
                        xo = lo - W[o, _SX]
                    else:
                        b0 = W[o, _B0]
                        b1 = W[o, _B1]
                        xo = W[o, _SX]
                    if b0 >= a1:
                        break
                    if b0 <= a0:
                        ins = o
                    if min(a1, b1) > max(a0, b0):  # overlapping: clip both
                        a0, a1, nb0, nb1 = _clip_pair(a0, a1, xn, nsy, sig, b0, b1, xo,
                                                      W[o, _SY], W[o, _SIG], tol, fo == g)
                        if nb1 < nb0:
                            W[o, _K] = -1.0
                        elif nb0 != b0 or nb1 != b1:
                            if oflip:
                                W[o, _B0] = lo - nb1
                                W[o, _B1] = lo - nb0
                            else:
                                W[o, _B0] = nb0
                                W[o, _B1] = nb1
                        if a1 < a0:
                            break
                    prev = o
                    o = nxt
                if not a1 > a0:
                    continue
                if flip:
                    t0 = lg - a1
                    t1 = lg - a0
                else:
                    t0 = a0
                    t1 = a1
                w = nw
                nw += 1
                W[w, _B0] = t0
                W[w, _B1] = t1
                W[w, _SX] = nsx
                W[w, _SY] = nsy
                W[w, _SIG] = sig
                W[w, _F] = g
                W[w, _K] = kg
                if ins < 0:
                    W[w, _NEXT] = head[e]
                    head[e] = w
                else:
                    W[w, _NEXT] = W[ins, _NEXT]
                    W[ins, _NEXT] = w
                # an interval reaching an end of its side gives that vertex a distance
                for end in range(2):
                    if end == 0:
                        if t0 != 0.0:
                            continue
                        u = FI[g, (kg + 1) % 3]
                        du = sig + _hyp(nsx, nsy)
                    else:
                        if t1 != lg:
                            continue
                        u = FI[g, (kg + 2) % 3]
                        du = sig + _hyp(lg - nsx, nsy)
                    if du < d[u]:
                        d[u] = du
                        if pseudo[u]:
                            _heap_push(hk, hi, hsize, du, -(u + 1))
                            hsize += 1
                if nsx < t0:
                    lb = sig + _hyp(t0 - nsx, nsy)
                elif nsx > t1:
                    lb = sig + _hyp(t1 - nsx, nsy)
                else:
                    lb = sig - nsy
                _heap_push(hk, hi, hsize, lb, w)
                hsize += 1
    return nw
