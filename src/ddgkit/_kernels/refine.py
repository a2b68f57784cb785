"""Compiled intrinsic Delaunay refinement (internal).

Data layout of :mod:`ddgkit._kernels.flips`: faces ``F`` (m, 3), side
lengths ``l`` (m, 3) with column ``k`` opposite corner ``k``, and the twin
array ``T`` over the ``3 m`` sides, with two codes for a side without twin:
``-2`` a boundary side that may be split, ``-1`` a side that is left alone
(non-manifold, orientation mismatch, dropped face, loop).

One step of the refinement takes a face whose smallest angle is below the
bound, lays it out in the plane, and walks the straight segment from its
centroid to its circumcentre through the triangulation, laying each face
out across the side it is entered by (edge lengths only). At the end point
a vertex is inserted (the face split in three); if the walk is stopped by a
boundary side, or the end point sees a boundary side of its face at an
angle of at least 90 degrees (it encroaches on the side's diametral disk),
the boundary side is split at its midpoint instead. Lawson flips from the
new vertex's neighbourhood restore the Delaunay property, and the faces
touched are checked again. Faces at a wedge (a fan of corners joined
across sides with a twin) of angle sum below 60 degrees are not refined
for their angles, and no split puts a vertex closer to a corner of the
face or side it splits than that corner's floor (``vmin``). Arrays grow by
doubling; the number of inserted vertices is capped by the caller.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit
from .flips import flip_side
from .geometry import twice_area as _twice_area  # Kahan's Heron formula

__all__ = ["refine_delaunay", "min_angles", "corner_angles", "twice_areas", "small_wedges"]


@njit(cache=True)
def _cot(l, f, k):
    l0 = l[f, 0]
    l1 = l[f, 1]
    l2 = l[f, 2]
    tw = 2.0 * _twice_area(l0, l1, l2)
    if not tw > 0.0:
        return 0.0
    q0 = l0 * l0
    q1 = l1 * l1
    q2 = l2 * l2
    if k == 0:
        return (q1 + q2 - q0) / tw
    if k == 1:
        return (q2 + q0 - q1) / tw
    return (q0 + q1 - q2) / tw


@njit(cache=True)
def _min_angle(l, f):
    # the smallest angle of face f (radians), from atan2(4 A, l_j^2 + l_k^2 - l_i^2)
    l0 = l[f, 0]
    l1 = l[f, 1]
    l2 = l[f, 2]
    tw = 2.0 * _twice_area(l0, l1, l2)
    q0 = l0 * l0
    q1 = l1 * l1
    q2 = l2 * l2
    a0 = math.atan2(tw, q1 + q2 - q0)
    a1 = math.atan2(tw, q2 + q0 - q1)
    a2 = math.atan2(tw, q0 + q1 - q2)
    return min(a0, min(a1, a2))


@njit(cache=True)
def corner_angles(l):
    """(m, 3) corner angles (radians), corner ``k`` opposite side ``k``."""
    out = np.empty((l.shape[0], 3))
    for f in range(l.shape[0]):
        l0 = l[f, 0]
        l1 = l[f, 1]
        l2 = l[f, 2]
        tw = 2.0 * _twice_area(l0, l1, l2)
        q0 = l0 * l0
        q1 = l1 * l1
        q2 = l2 * l2
        out[f, 0] = math.atan2(tw, q1 + q2 - q0)
        out[f, 1] = math.atan2(tw, q2 + q0 - q1)
        out[f, 2] = math.atan2(tw, q0 + q1 - q2)
    return out


@njit(cache=True)
def min_angles(l):
    """Smallest angle of every face (radians), (m,)."""
    out = np.empty(l.shape[0])
    for f in range(l.shape[0]):
        out[f] = _min_angle(l, f)
    return out


@njit(cache=True)
def _layout(l, f, Q):
    # corner 0 at the origin, corner 1 on the x axis, corner 2 above it
    l0 = l[f, 0]
    l1 = l[f, 1]
    l2 = l[f, 2]
    Q[0, 0] = 0.0
    Q[0, 1] = 0.0
    Q[1, 0] = l2
    Q[1, 1] = 0.0
    Q[2, 0] = (l1 * l1 + l2 * l2 - l0 * l0) / (2.0 * l2)
    Q[2, 1] = _twice_area(l0, l1, l2) / l2


@njit(cache=True)
def _bary(Q, x, y, b):
    # barycentric coordinates of (x, y) in the laid-out face Q
    tot = 0.0
    for k in range(3):
        ax = Q[(k + 1) % 3, 0] - x
        ay = Q[(k + 1) % 3, 1] - y
        bx = Q[(k + 2) % 3, 0] - x
        by = Q[(k + 2) % 3, 1] - y
        b[k] = ax * by - ay * bx
        tot += b[k]
    if tot == 0.0:  # a flat face: no interior (not reached on faces of positive area)
        tot = 1e-300
    for k in range(3):
        b[k] /= tot


@njit(cache=True)
def _set_side(T, s, o, f, olds, news):
    # side s (new) takes twin o (an old side, possibly of the rewritten face f)
    for i in range(olds.shape[0]):
        if o == olds[i]:
            o = news[i]
            break
    T[s] = o
    if o >= 0 and o // 3 != f:
        T[o] = s


@njit(cache=True)
def _grow_int(a, need):
    if need <= a.shape[0]:
        return a
    out = np.empty(max(need, 2 * a.shape[0]), dtype=np.int64)
    out[: a.shape[0]] = a
    return out


@njit(cache=True)
def _corner_angle(L, f, k):
    # the angle of face f at its corner k (radians)
    i = L[f, k]
    j = L[f, (k + 1) % 3]
    h = L[f, (k + 2) % 3]
    return math.atan2(2.0 * _twice_area(i, j, h), j * j + h * h - i * i)


@njit(cache=True)
def _wedge_sum(L, TT, f, k):
    # the angle sum of the wedge of corner k of face f: the fan of corners at
    # its vertex reached across sides with a twin (all of its star if closed)
    tot = _corner_angle(L, f, k)
    g = f
    c = k
    for _ in range(L.shape[0]):
        # side c + 1 of g ends at corner c; corner i + 1 of its twin side i is the vertex
        sd = TT[3 * g + (c + 1) % 3]
        if sd < 0:
            break
        g = sd // 3
        c = (sd % 3 + 1) % 3
        if g == f and c == k:
            return tot  # around the whole star
        tot += _corner_angle(L, g, c)
    g = f
    c = k
    for _ in range(L.shape[0]):
        # side c + 2 of g starts at corner c; corner i + 2 of its twin side i is the vertex
        sd = TT[3 * g + (c + 2) % 3]
        if sd < 0:
            break
        g = sd // 3
        c = (sd % 3 + 2) % 3
        tot += _corner_angle(L, g, c)
    return tot


@njit(cache=True)
def _at_cone(L, FF, TT, f, k, small, cone):
    # corner k of face f is at a wedge of angle sum below cone: small[v] is 1 if
    # every wedge of input vertex v is, 2 if some are (then the wedge is summed)
    v = FF[f, k]
    if v >= small.shape[0] or small[v] == 0:
        return False
    if small[v] == 1:
        return True
    return _wedge_sum(L, TT, f, k) < cone


@njit(cache=True)
def _needs_refinement(L, FF, TT, f, small, cone, bound, vsize):
    # too large (circumradius above the mean size bound of its corners), or an
    # angle below the bound and no corner at a small cone
    tw = _twice_area(L[f, 0], L[f, 1], L[f, 2])
    if not tw > 0.0:
        return False
    max_r = (vsize[FF[f, 0]] + vsize[FF[f, 1]] + vsize[FF[f, 2]]) / 3.0
    if L[f, 0] * L[f, 1] * L[f, 2] > 2.0 * max_r * tw:
        return True
    if _min_angle(L, f) >= bound:
        return False
    for k in range(3):
        if _at_cone(L, FF, TT, f, k, small, cone):
            return False
    return True


@njit(cache=True)
def _encroached(L, f, k):
    # side k of face f is seen from the opposite corner at more than 90 degrees
    i = L[f, k]
    j = L[f, (k + 1) % 3]
    h = L[f, (k + 2) % 3]
    return j * j + h * h - i * i < 0.0


@njit(cache=True)
def _push_encroached(L, FF, TT, f, small, cone, segs, ns):
    # push the boundary sides of f that its opposite corner encroaches on (sides
    # with an endpoint at a small cone are left: splitting them need not end)
    for k in range(3):
        sd = 3 * f + k
        if TT[sd] == -2 and _encroached(L, f, k):
            if (_at_cone(L, FF, TT, f, (k + 1) % 3, small, cone)
                    or _at_cone(L, FF, TT, f, (k + 2) % 3, small, cone)):
                continue
            segs = _grow_int(segs, ns + 1)
            segs[ns] = sd
            ns += 1
    return segs, ns


@njit(cache=True)
def _has_free_side(TT, f):
    return TT[3 * f] < 0 or TT[3 * f + 1] < 0 or TT[3 * f + 2] < 0


@njit(cache=True)
def _encroached_point(L, TT, g, Q, x, y):
    # a side without twin of face g (laid out as Q) whose diametral disk holds (x, y)
    for k in range(3):
        if TT[3 * g + k] < 0:
            ax = Q[(k + 1) % 3, 0] - x
            ay = Q[(k + 1) % 3, 1] - y
            bx = Q[(k + 2) % 3, 0] - x
            by = Q[(k + 2) % 3, 1] - y
            if ax * bx + ay * by < 0.0:
                return 3 * g + k
    return -1


@njit(cache=True)
def _across(L, Q, k, h, j, Qn):
    # lay out face h, whose side j is side k of the face laid out as Q, on the
    # other side of that side; False if h (or the side) has no area / length
    ax = Q[(k + 1) % 3, 0]
    ay = Q[(k + 1) % 3, 1]
    cbx = Q[(k + 2) % 3, 0]
    cby = Q[(k + 2) % 3, 1]
    e = L[h, j]
    dx = ax - cbx
    dy = ay - cby
    dn = math.hypot(dx, dy)
    tw = _twice_area(L[h, 0], L[h, 1], L[h, 2])
    if not dn > 0.0 or not e > 0.0 or not tw > 0.0:
        return False
    ex = dx / dn
    ey = dy / dn
    lb = L[h, (j + 2) % 3]
    la = L[h, (j + 1) % 3]
    u = (lb * lb - la * la + e * e) / (2.0 * e)
    w = tw / e
    Qn[(j + 1) % 3, 0] = cbx
    Qn[(j + 1) % 3, 1] = cby
    Qn[(j + 2) % 3, 0] = ax
    Qn[(j + 2) % 3, 1] = ay
    Qn[j, 0] = cbx + u * ex - w * ey
    Qn[j, 1] = cby + u * ey + w * ex
    return True


@njit(cache=True)
def refine_delaunay(l, F, T, nv, small, cone, bound, vsize, vmin, candidates, max_insert, tol,
                    max_flips, max_steps):
    """Delaunay refinement of a Delaunay intrinsic triangulation.

    ``small`` (nv,) int8 marks the input vertices at a wedge (a fan of
    corners joined across sides with a twin: a vertex's whole star, unless
    it is a bow tie or on an edge left alone) of angle sum below ``cone``
    (radians): 1 if all their wedges are, 2 if some are (the corner's wedge
    is then summed when needed); faces with a corner at such a wedge are
    never refined for their angles, nor their boundary sides split for
    encroachment; ``bound`` is the angle bound
    (radians), ``vsize`` (nv,) the circumradius bound at every vertex
    (``inf``: none; a face's bound is the mean of its corners', an inserted
    vertex takes the mean of the corners of the face or side it splits);
    ``vmin`` (nv,) the shortest distance a new vertex may have to a corner
    of the face (or side) it splits (an inserted vertex takes the smallest
    of theirs): a split closer than that is not made, which ends the
    geometric cascades of splits that no bound on the angles can end (the
    shadow of a sharp corner); ``candidates`` the faces to look at first. Returns ``(l, F, T, nv,
    inserted, flips, status, vsize)`` with the arrays trimmed to the faces
    (vertices) in use;
    ``status`` is 0, or -1 if more than ``max_flips`` flips were needed.
    """
    m = F.shape[0]
    cap = max(2 * m, 16)
    vs = np.empty(max(2 * nv, 16))
    vs[:nv] = vsize
    vsize = vs
    vm = np.empty(vs.shape[0])
    vm[:nv] = vmin
    vmin = vm
    L = np.empty((cap, 3))
    FF = np.empty((cap, 3), dtype=np.int64)
    TT = np.full(3 * cap, -1, dtype=np.int64)
    L[:m] = l
    FF[:m] = F
    TT[: 3 * m] = T
    nf = m
    queue = np.empty(max(16, candidates.shape[0] * 2), dtype=np.int64)
    qn = candidates.shape[0]
    queue[:qn] = candidates
    head = 0
    stack = np.empty(64, dtype=np.int64)
    dest = np.empty(4, dtype=np.int64)
    moved = np.empty(4, dtype=np.int64)
    twin = np.empty(4, dtype=np.int64)
    Q = np.empty((3, 2))
    Qn = np.empty((3, 2))
    b = np.empty(3)
    bp = np.empty(3)
    olds = np.empty(3, dtype=np.int64)
    news = np.empty(3, dtype=np.int64)
    segs = np.empty(64, dtype=np.int64)
    ns = 0
    for f in range(m):
        segs, ns = _push_encroached(L, FF, TT, f, small, cone, segs, ns)
    inserted = 0
    flips = 0
    while inserted < max_insert:
        hit = -1  # a side without twin: split it (if -2) instead of inserting
        g = -1
        f = -1  # the bad face whose circumcentre is inserted
        # --- 1. encroached boundary sides first (Ruppert) ------------------------
        while ns > 0:
            ns -= 1
            sd = segs[ns]
            if TT[sd] == -2 and _encroached(L, sd // 3, sd % 3):
                hit = sd
                break
        if hit < 0:
            # --- 2. a bad face: its circumcentre, found by walking ---------------
            if head >= qn:
                break
            f = queue[head]
            head += 1
            if not _needs_refinement(L, FF, TT, f, small, cone, bound, vsize):
                continue
            _layout(L, f, Q)
            bx = Q[1, 0]
            cx = Q[2, 0]
            cy = Q[2, 1]
            tx = 0.5 * bx
            ty = (cx * cx + cy * cy - bx * cx) / (2.0 * cy)
            px = (bx + cx) / 3.0
            py = cy / 3.0
            g = f
            entry = -1
            ended = False
            for _ in range(max_steps):
                _bary(Q, tx, ty, b)
                if b[0] >= 0.0 and b[1] >= 0.0 and b[2] >= 0.0:
                    ended = True
                    break
                _bary(Q, px, py, bp)
                best = -1
                tb = np.inf
                for k in range(3):
                    if k != entry and b[k] < 0.0:
                        den = bp[k] - b[k]
                        tk = max(bp[k], 0.0) / den if den > 0.0 else 0.0
                        if tk < tb:
                            tb = tk
                            best = k
                if best < 0:
                    ended = True
                    break
                sd = TT[3 * g + best]
                if sd < 0:
                    hit = 3 * g + best
                    ended = True
                    break
                px = px + tb * (tx - px)
                py = py + tb * (ty - py)
                h = sd // 3
                j = sd % 3
                if not _across(L, Q, best, h, j, Qn):
                    break
                Q[:, :] = Qn
                g = h
                entry = j
            if not ended:
                continue  # the walk did not end: give up on this face
            if hit < 0:
                # the end point is in face g: clamp it into the face, then check
                # whether it encroaches on a side without twin of g or of a neighbour
                _bary(Q, tx, ty, b)
                tot = 0.0
                for k in range(3):
                    b[k] = max(b[k], 1e-6)
                    tot += b[k]
                tx = 0.0
                ty = 0.0
                for k in range(3):
                    b[k] /= tot
                    tx += b[k] * Q[k, 0]
                    ty += b[k] * Q[k, 1]
                hit = _encroached_point(L, TT, g, Q, tx, ty)
                if hit < 0:
                    for k in range(3):
                        sd = TT[3 * g + k]
                        if sd >= 0 and _has_free_side(TT, sd // 3):
                            if _across(L, Q, k, sd // 3, sd % 3, Qn):
                                hit = _encroached_point(L, TT, sd // 3, Qn, tx, ty)
                                if hit >= 0:
                                    break
            if hit >= 0 and TT[hit] != -2:
                continue  # stopped by a side that may not be split
        # --- grow the arrays for up to two new faces -----------------------------
        if nf + 2 > cap:
            cap = 2 * cap
            L2 = np.empty((cap, 3))
            F2 = np.empty((cap, 3), dtype=np.int64)
            T2 = np.full(3 * cap, -1, dtype=np.int64)
            L2[:nf] = L[:nf]
            F2[:nf] = FF[:nf]
            T2[: 3 * nf] = TT[: 3 * nf]
            L = L2
            FF = F2
            TT = T2
        if nv + 1 > vsize.shape[0]:
            vs = np.empty(2 * vsize.shape[0])
            vs[:nv] = vsize[:nv]
            vsize = vs
            vm = np.empty(vs.shape[0])
            vm[:nv] = vmin[:nv]
            vmin = vm
        top = 0
        if hit >= 0:
            # split the boundary side of face g = (c0, c1, c2) opposite corner k
            g = hit // 3
            k = hit % 3
            if not _twice_area(L[g, 0], L[g, 1], L[g, 2]) > 0.0:
                continue
            k1 = (k + 1) % 3
            k2 = (k + 2) % 3
            c0 = FF[g, k]
            c1 = FF[g, k1]
            c2 = FF[g, k2]
            half = 0.5 * L[g, k]
            _layout(L, g, Q)
            mx = 0.5 * (Q[k1, 0] + Q[k2, 0])
            my = 0.5 * (Q[k1, 1] + Q[k2, 1])
            med = math.hypot(mx - Q[k, 0], my - Q[k, 1])
            vmv = min(vmin[c1], vmin[c2])
            if half < vmv or med < min(vmv, vmin[c0]):
                continue  # a split this close to a vertex: the refinement cannot end here
            v = nv
            nv += 1
            inserted += 1
            vsize[v] = 0.5 * (vsize[c1] + vsize[c2])
            vmin[v] = vmv
            la = L[g, k2]  # c0-c1
            lb = L[g, k1]  # c2-c0
            for i in range(3):
                olds[i] = 3 * g + i
            o_a = TT[3 * g + k2]
            o_b = TT[3 * g + k1]
            r = nf
            nf += 1
            news[k] = -2
            news[k2] = 3 * g + 2  # c0-c1 stays in g as side 2
            news[k1] = 3 * r + 1  # c2-c0 goes to r as side 1
            # g' = (c0, c1, v), r = (c0, v, c2)
            FF[g, 0] = c0
            FF[g, 1] = c1
            FF[g, 2] = v
            FF[r, 0] = c0
            FF[r, 1] = v
            FF[r, 2] = c2
            L[g, 0] = half
            L[g, 1] = med
            L[g, 2] = la
            L[r, 0] = half
            L[r, 1] = lb
            L[r, 2] = med
            TT[3 * g] = -2
            TT[3 * r] = -2
            _set_side(TT, 3 * g + 2, o_a, g, olds, news)
            _set_side(TT, 3 * r + 1, o_b, g, olds, news)
            TT[3 * g + 1] = 3 * r + 2
            TT[3 * r + 2] = 3 * g + 1
            stack = _grow_int(stack, top + 3)
            for sd in (3 * g + 2, 3 * r + 1, 3 * g + 1):
                if TT[sd] >= 0:
                    stack[top] = sd
                    top += 1
            queue = _grow_int(queue, qn + 3)
            queue[qn] = g
            queue[qn + 1] = r
            qn += 2
            if f >= 0:  # the bad face stays in the queue (Ruppert)
                queue[qn] = f
                qn += 1
            segs, ns = _push_encroached(L, FF, TT, g, small, cone, segs, ns)
            segs, ns = _push_encroached(L, FF, TT, r, small, cone, segs, ns)
        else:
            # split face g = (c0, c1, c2) at (tx, ty) into three
            d0 = math.hypot(tx - Q[0, 0], ty - Q[0, 1])
            d1 = math.hypot(tx - Q[1, 0], ty - Q[1, 1])
            d2 = math.hypot(tx - Q[2, 0], ty - Q[2, 1])
            c0 = FF[g, 0]
            c1 = FF[g, 1]
            c2 = FF[g, 2]
            vmv = min(vmin[c0], min(vmin[c1], vmin[c2]))
            if min(d0, min(d1, d2)) < vmv:
                continue  # as for a side: too close to a vertex
            v = nv
            nv += 1
            inserted += 1
            vsize[v] = (vsize[c0] + vsize[c1] + vsize[c2]) / 3.0
            vmin[v] = vmv
            l0 = L[g, 0]
            l1 = L[g, 1]
            l2 = L[g, 2]
            o0 = TT[3 * g]
            o1 = TT[3 * g + 1]
            o2 = TT[3 * g + 2]
            p = nf
            r = nf + 1
            nf += 2
            for i in range(3):
                olds[i] = 3 * g + i
            news[0] = 3 * p + 2
            news[1] = 3 * r + 2
            news[2] = 3 * g + 2
            # g' = (c0, c1, v), p = (c1, c2, v), r = (c2, c0, v)
            FF[g, 0] = c0
            FF[g, 1] = c1
            FF[g, 2] = v
            FF[p, 0] = c1
            FF[p, 1] = c2
            FF[p, 2] = v
            FF[r, 0] = c2
            FF[r, 1] = c0
            FF[r, 2] = v
            L[g, 0] = d1
            L[g, 1] = d0
            L[g, 2] = l2
            L[p, 0] = d2
            L[p, 1] = d1
            L[p, 2] = l0
            L[r, 0] = d0
            L[r, 1] = d2
            L[r, 2] = l1
            _set_side(TT, 3 * g + 2, o2, g, olds, news)
            _set_side(TT, 3 * p + 2, o0, g, olds, news)
            _set_side(TT, 3 * r + 2, o1, g, olds, news)
            TT[3 * g] = 3 * p + 1
            TT[3 * p + 1] = 3 * g
            TT[3 * p] = 3 * r + 1
            TT[3 * r + 1] = 3 * p
            TT[3 * r] = 3 * g + 1
            TT[3 * g + 1] = 3 * r
            stack = _grow_int(stack, top + 3)
            for sd in (3 * g + 2, 3 * p + 2, 3 * r + 2):
                if TT[sd] >= 0:
                    stack[top] = sd
                    top += 1
            queue = _grow_int(queue, qn + 3)
            queue[qn] = g
            queue[qn + 1] = p
            queue[qn + 2] = r
            qn += 3
            for fc in (g, p, r):
                segs, ns = _push_encroached(L, FF, TT, fc, small, cone, segs, ns)
        # --- Lawson flips around the new vertex -----------------------------------
        while top > 0:
            top -= 1
            sa = stack[top]
            sb = TT[sa]
            if sb < 0:
                continue
            fa = sa // 3
            fb = sb // 3
            if fa == fb:
                continue
            if not _cot(L, fa, sa % 3) + _cot(L, fb, sb % 3) < -tol:
                continue
            if flips >= max_flips:
                return L[:nf], FF[:nf], TT[: 3 * nf], nv, inserted, flips, -1, vsize[:nv]
            flip_side(L, FF, TT, sa, moved, dest, twin)
            flips += 1
            stack = _grow_int(stack, top + 4)
            for i in range(4):
                if TT[dest[i]] >= 0:
                    stack[top] = dest[i]
                    top += 1
            queue = _grow_int(queue, qn + 2)
            queue[qn] = fa
            queue[qn + 1] = fb
            qn += 2
            segs, ns = _push_encroached(L, FF, TT, fa, small, cone, segs, ns)
            segs, ns = _push_encroached(L, FF, TT, fb, small, cone, segs, ns)
        # compact the queue when its consumed head is large
        if head > 4096 and head > qn // 2:
            queue[: qn - head] = queue[head:qn]
            qn -= head
            head = 0
    return (L[:nf].copy(), FF[:nf].copy(), TT[: 3 * nf].copy(), nv, inserted, flips, 0,
            vsize[:nv].copy())


@njit(cache=True)
def small_wedges(l, T, keep, cone):
    """(m, 3) bool: corners of kept faces whose wedge has an angle sum below ``cone``.

    A wedge is the fan of corners at one vertex joined across sides with a
    twin (``T >= 0``); each wedge is walked once, so the work is O(m).
    """
    m = l.shape[0]
    out = np.zeros((m, 3), dtype=np.bool_)
    seen = np.zeros((m, 3), dtype=np.bool_)
    walk = np.empty(3 * m + 1, dtype=np.int64)
    for f0 in range(m):
        if not keep[f0]:
            continue
        for k0 in range(3):
            if seen[f0, k0]:
                continue
            # the corners of the wedge: one way round, then the other from the start
            nw = 0
            walk[nw] = 3 * f0 + k0
            nw += 1
            seen[f0, k0] = True
            tot = _corner_angle(l, f0, k0)
            for d in range(2):
                g = f0
                c = k0
                for _ in range(3 * m):
                    # side c + 1 ends at corner c (the twin's corner i + 1); side
                    # c + 2 starts there (the twin's corner i + 2)
                    sd = T[3 * g + (c + 1 + d) % 3]
                    if sd < 0:
                        break
                    g = sd // 3
                    c = (sd % 3 + 1 + d) % 3
                    if seen[g, c]:
                        break  # back at the start: the star is closed
                    seen[g, c] = True
                    walk[nw] = 3 * g + c
                    nw += 1
                    tot += _corner_angle(l, g, c)
            if tot < cone:
                for i in range(nw):
                    out[walk[i] // 3, walk[i] % 3] = True
    return out


@njit(cache=True)
def twice_areas(l):
    """Twice the area of every face (Kahan's Heron formula), (m,)."""
    out = np.empty(l.shape[0])
    for f in range(l.shape[0]):
        out[f] = _twice_area(l[f, 0], l[f, 1], l[f, 2])
    return out
