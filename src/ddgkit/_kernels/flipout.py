"""Compiled FlipOut: shortening an edge path of an intrinsic triangulation by edge flips.

Arrays in, arrays out; no ddgkit import. The triangulation is the layout of
:mod:`ddgkit._kernels.flips`: faces ``F`` (m, 3), side lengths ``l`` (m, 3)
(column ``k`` opposite corner ``k``) and the twin array ``T`` over the
``3 m`` sides (side ``3 f + k`` runs from ``F[f, k+1]`` to ``F[f, k+2]``; -1
where unpaired). On top of it:

* ``phi`` (m, 3): the angle, in the tangent space of vertex ``F[f, k]``
  (rescaled by ``rescale[v]``, counter-clockwise, the convention of
  :mod:`ddgkit.geometry.tangent`), of the edge ``F[f, k] -> F[f, k+1]``: the
  signposts that say where an intrinsic edge leaves its vertex on the input
  surface;
* ``eid`` (3 m,): the edge of each side, and ``sideA`` / ``sideB`` (e,): the
  sides of each edge (``sideB`` -1 on the boundary). Sides move when a
  neighbouring edge is flipped; edges keep their number, so a path is a list
  of edges with a direction (``d = 0``: along ``sideA``).

A path is a linked list of nodes (an edge and a direction each); the
*joint* of node ``j`` is the vertex between it and its successor. A joint
whose smaller wedge angle is below ``pi - tol`` is shortened by FlipOut
(Sharp and Crane 2020): inside that wedge, every edge from the joint whose
far vertex has an angle below ``pi`` (between the two wedge triangles) is
flipped away, and the two path edges are replaced by the outer boundary of
what remains, which is shorter. Joints are taken smallest angle first.
"""

from __future__ import annotations

import heapq
import math

import numpy as np

from ._jit import njit
from .flips import flip_side
from .geometry import twice_area as _twice_area
from .tracing import _layout, trace_faces


@njit(cache=True)
def _angle(l, f, k):  # pragma: no cover - compiled
    """Corner angle ``k`` of face ``f`` (atan2 of Kahan's area and the law of cosines)."""
    a = l[f, k]
    b = l[f, (k + 1) % 3]
    c = l[f, (k + 2) % 3]
    return math.atan2(2.0 * _twice_area(a, b, c), b * b + c * c - a * a)


@njit(cache=True)
def edge_sides(eid, T, n_edges):  # pragma: no cover - compiled
    """``(sideA, sideB)``: the lowest side of each edge and its twin (-1 if unpaired)."""
    sa = np.full(n_edges, -1, dtype=np.int64)
    sb = np.full(n_edges, -1, dtype=np.int64)
    for s in range(eid.shape[0]):
        e = eid[s]
        if sa[e] < 0:
            sa[e] = s
            sb[e] = T[s]
    return sa, sb


@njit(cache=True)
def predecessor_path(pred, source, target):  # pragma: no cover - compiled
    """Vertices from ``source`` to ``target`` along a shortest-path tree (-9999: none)."""
    k = 0
    v = target
    while v != source and v >= 0:
        v = pred[v]
        k += 1
    out = np.empty(k + 1, dtype=np.int64)
    v = target
    for i in range(k, -1, -1):
        out[i] = v
        v = pred[v] if v >= 0 else v
    return out


@njit(cache=True)
def _side(sideA, sideB, e, d):  # pragma: no cover - compiled
    return sideA[e] if d == 0 else sideB[e]


@njit(cache=True)
def _tail(F, sideA, e, d):  # pragma: no cover - compiled
    s = sideA[e]
    f = s // 3
    j = s % 3
    return F[f, (j + 1) % 3] if d == 0 else F[f, (j + 2) % 3]


@njit(cache=True)
def _wedge(l, T, s0, s1, cf, ck):  # pragma: no cover - compiled
    """Corners counter-clockwise from the one whose first edge is side ``s0`` to the one
    whose second edge is side ``s1``: ``(count, angle)``; ``(-1, inf)`` if an unpaired
    side (the boundary) comes first or a side is missing."""
    if s0 < 0 or s1 < 0:
        return -1, np.inf
    f = s0 // 3
    k = (s0 % 3 + 1) % 3
    total = 0.0
    r = 0
    cap = cf.shape[0]
    while r < cap:
        cf[r] = f
        ck[r] = k
        r += 1
        total += _angle(l, f, k)
        s2 = 3 * f + (k + 1) % 3
        if s2 == s1:
            return r, total
        h = T[s2]
        if h < 0:
            return -1, np.inf
        f = h // 3
        k = (h % 3 + 1) % 3
    return -1, np.inf


@njit(cache=True)
def _wrap(x, w):  # pragma: no cover - compiled
    if x >= w:
        return x - w
    return x


@njit(cache=True)
def _flip(F, l, T, phi, rescale, wrap, eid, sideA, sideB, flipped, sa):  # pragma: no cover
    """Flip the edge of side ``sa`` (:func:`.flips.flip_side`; its twin must be in
    another face), carrying the edge ids, each edge's two sides and the signposts."""
    sb = T[sa]
    f = sa // 3
    a = sa % 3
    g = sb // 3
    b = sb % 3
    # f = (p, q, r) with the flipped edge q-r; g = (s, r, q); new f = (p, q, s), g = (s, r, p)
    p = F[f, a]
    sv = F[g, b]
    ph_p = phi[f, a]
    ph_r = phi[f, (a + 2) % 3]
    ph_s = phi[g, b]
    ph_q = phi[g, (b + 2) % 3]
    E = eid[sa]
    flipped[E] = True
    moved = np.empty(4, dtype=np.int64)
    dest = np.empty(4, dtype=np.int64)
    twin = np.empty(4, dtype=np.int64)
    flip_side(l, F, T, sa, moved, dest, twin)
    # the four outer sides' edges (eid is not touched by the flip): old slot -> new slot
    ed = np.empty(4, dtype=np.int64)
    slotA = np.empty(4, dtype=np.bool_)
    for i in range(4):
        ed[i] = eid[moved[i]]
        slotA[i] = sideA[ed[i]] == moved[i]
    for i in range(4):
        eid[dest[i]] = ed[i]
        if slotA[i]:
            sideA[ed[i]] = dest[i]
        else:
            sideB[ed[i]] = dest[i]
    eid[3 * f + 1] = E
    eid[3 * g + 1] = E
    sideA[E] = 3 * f + 1
    sideB[E] = 3 * g + 1
    # signposts: the new edge leaves p between p->q and p->r, and s between s->r and s->q
    phi[f, 0] = ph_p
    phi[f, 1] = ph_q
    phi[g, 0] = ph_s
    phi[g, 1] = ph_r
    phi[f, 2] = _wrap(ph_s + rescale[sv] * _angle(l, g, 0), wrap[sv])
    phi[g, 2] = _wrap(ph_p + rescale[p] * _angle(l, f, 0), wrap[p])


@njit(cache=True)
def _grow(a, cap):  # pragma: no cover - compiled
    out = np.empty(cap, dtype=a.dtype)
    out[: a.shape[0]] = a
    return out


@njit(cache=True)
def _joint_angle(F, l, T, sideA, sideB, pE, pD, j, k, cf, ck):  # pragma: no cover
    """``(left, right)`` wedge angles at the joint between nodes ``j`` and ``k``."""
    e0 = pE[j]
    d0 = pD[j]
    e1 = pE[k]
    d1 = pD[k]
    s_in = _side(sideA, sideB, e0, d0)
    r_in = _side(sideA, sideB, e0, 1 - d0)
    s_out = _side(sideA, sideB, e1, d1)
    r_out = _side(sideA, sideB, e1, 1 - d1)
    left = _wedge(l, T, s_out, s_in, cf, ck)[1]
    right = _wedge(l, T, r_in, r_out, cf, ck)[1]
    return left, right


@njit(cache=True)
def flipout(F, l, T, phi, rescale, wrap, eid, sideA, sideB, flipped, inpath,
            pE, pD, pfixed, closed, tol, max_flips):  # pragma: no cover - compiled
    """Shorten the path ``pE, pD`` (edges, directions) in place of the triangulation.

    ``pfixed[i]``: the joint after node ``i`` may not move (a waypoint);
    ``closed``: the path is a loop (the last node's joint is the first
    node's tail). ``inpath`` (e,) counts the path's nodes on each edge (path
    edges are never flipped); ``flipped`` (e,) marks the edges flipped.
    Returns ``(E, D, n_flips, n_stuck, status)``: the final path in order,
    the flips done, the joints left below ``pi - tol`` (a wedge blocked by
    another part of the path, or a loop edge of the joint's vertex), and
    status 0 (done), 1 (``max_flips`` flips or shortenings were reached) or 2
    (a loop shrank to a point).
    """
    n0 = pE.shape[0]
    cap = 2 * n0 + 16
    E = _grow(pE, cap)
    D = _grow(pD, cap)
    fixed = _grow(pfixed, cap)
    nxt = np.full(cap, -1, dtype=np.int64)
    prv = np.full(cap, -1, dtype=np.int64)
    stamp = np.zeros(cap, dtype=np.int64)
    alive = np.zeros(cap, dtype=np.bool_)
    for i in range(n0):
        alive[i] = True
        nxt[i] = i + 1 if i + 1 < n0 else (0 if closed else -1)
        prv[i] = i - 1 if i > 0 else (n0 - 1 if closed else -1)
    used = n0
    count = n0
    first = 0
    m = F.shape[0]
    cf = np.empty(3 * m + 8, dtype=np.int64)
    ck = np.empty(3 * m + 8, dtype=np.int64)
    heap = [(0.0, np.int64(-1), np.int64(0))]
    heap.pop()
    for j0 in range(n0):
        k0 = nxt[j0]
        if k0 < 0 or fixed[j0]:
            continue
        a, b = _joint_angle(F, l, T, sideA, sideB, E, D, j0, k0, cf, ck)
        heapq.heappush(heap, (min(a, b), np.int64(j0), np.int64(0)))
    flips = 0
    steps = 0
    status = 0
    target = math.pi - tol
    stuck = np.zeros(cap, dtype=np.bool_)
    while len(heap) > 0:
        _, j, st = heapq.heappop(heap)
        if not alive[j] or st != stamp[j]:
            continue
        k = nxt[j]
        if k < 0 or fixed[j]:
            continue
        stuck[j] = False
        if E[j] == E[k] and D[j] != D[k]:
            # a spike a -> b -> a: both nodes go
            p = prv[j]
            q = nxt[k]
            alive[j] = False
            alive[k] = False
            inpath[E[j]] -= 2
            count -= 2
            if count == 0:
                status = 2
                break
            if p == k:  # a loop of two nodes around the same edge
                status = 2
                break
            if p >= 0:
                nxt[p] = q
            if q >= 0:
                prv[q] = p
            if first == j or first == k:
                first = q if q >= 0 else p
            if p >= 0 and nxt[p] >= 0 and not fixed[p]:
                stamp[p] += 1
                heapq.heappush(heap, (0.0, p, stamp[p]))
            continue
        left, right = _joint_angle(F, l, T, sideA, sideB, E, D, j, k, cf, ck)
        if min(left, right) >= target:
            continue
        use_left = left <= right
        e0 = E[j]
        d0 = D[j]
        e1 = E[k]
        d1 = D[k]
        # flip away every edge of the wedge whose far vertex has an angle below pi; each
        # flip takes one corner out of the wedge (else, around a loop edge of the joint's
        # own vertex, the wedge is left as it is)
        r_prev = -1
        blocked = False
        while True:
            if use_left:
                s0 = _side(sideA, sideB, e1, d1)
                s1 = _side(sideA, sideB, e0, d0)
            else:
                s0 = _side(sideA, sideB, e0, 1 - d0)
                s1 = _side(sideA, sideB, e1, 1 - d1)
            r, _ = _wedge(l, T, s0, s1, cf, ck)
            if r_prev >= 0 and r >= r_prev:
                blocked = True
                break
            r_prev = r
            did = False
            for i in range(1, r):
                fa = cf[i - 1]
                ka = ck[i - 1]
                fb = cf[i]
                kb = ck[i]
                if fa == fb:
                    continue
                # a flip whose new edge would end at the joint again (a loop edge of the
                # joint's vertex beside it) does not shrink the wedge
                bv = F[fa, ka]
                if F[fa, (ka + 1) % 3] == bv or F[fb, (kb + 2) % 3] == bv:
                    continue
                sa = 3 * fa + (ka + 1) % 3
                if inpath[eid[sa]] > 0:
                    continue
                beta = _angle(l, fa, (ka + 2) % 3) + _angle(l, fb, (kb + 1) % 3)
                if beta < target:
                    _flip(F, l, T, phi, rescale, wrap, eid, sideA, sideB, flipped, sa)
                    flips += 1
                    did = True
                    break
            if not did or flips >= max_flips:
                break
        if flips >= max_flips:
            status = 1
            break
        old = l[sideA[e0] // 3, sideA[e0] % 3] + l[sideA[e1] // 3, sideA[e1] % 3]
        new = 0.0
        for i in range(r):
            new += l[cf[i], ck[i]]
        if blocked or r < 1 or not new < old:
            stuck[j] = True
            continue
        # replace the two nodes by the outer chain of the wedge, in path order (each
        # replacement shortens the path; the cap guards against rounding cycles)
        steps += 1
        if steps > max_flips:
            status = 1
            break
        p = prv[j]
        q = nxt[k]
        alive[j] = False
        alive[k] = False
        inpath[e0] -= 1
        inpath[e1] -= 1
        if used + r > E.shape[0]:
            c2 = 2 * (used + r)
            E = _grow(E, c2)
            D = _grow(D, c2)
            fixed = _grow(fixed, c2)
            nxt = _grow(nxt, c2)
            prv = _grow(prv, c2)
            stamp = _grow(stamp, c2)
            alive = _grow(alive, c2)
            stuck = _grow(stuck, c2)
        start_new = used
        for t in range(r):
            i = r - 1 - t if use_left else t
            s = 3 * cf[i] + ck[i]
            ee = eid[s]
            own = 0 if sideA[ee] == s else 1
            node = used
            used += 1
            E[node] = ee
            D[node] = 1 - own if use_left else own
            fixed[node] = False
            stamp[node] = 0
            alive[node] = True
            stuck[node] = False
            inpath[ee] += 1
            prv[node] = node - 1 if t > 0 else p
            nxt[node] = node + 1 if t < r - 1 else q
        last = used - 1
        fixed[last] = fixed[k]
        count += r - 2
        if closed and p == k:  # the loop was just these two nodes
            prv[start_new] = last
            nxt[last] = start_new
            p = last
            q = start_new
        else:
            if p >= 0:
                nxt[p] = start_new
            if q >= 0:
                prv[q] = last
        if first == j or first == k or not alive[first]:
            first = start_new
        # joints whose edges changed: at a, at each new vertex, at c
        cand = [p]
        for node in range(start_new, used):
            cand.append(node)
        for c in cand:
            if c >= 0 and alive[c] and nxt[c] >= 0 and not fixed[c]:
                stamp[c] += 1
                a, b = _joint_angle(F, l, T, sideA, sideB, E, D, c, nxt[c], cf, ck)
                heapq.heappush(heap, (min(a, b), c, stamp[c]))
    n_stuck = 0
    for i in range(used):
        if alive[i] and stuck[i]:
            n_stuck += 1
    outE = np.empty(max(count, 0), dtype=np.int64)
    outD = np.empty(max(count, 0), dtype=np.int64)
    if status != 2:
        # walk from the first node (an open path: the node without predecessor)
        w = first
        if not closed:
            while prv[w] >= 0:
                w = prv[w]
        for i in range(count):
            outE[i] = E[w]
            outD[i] = D[w]
            w = nxt[w]
    return outE, outD, flips, n_stuck, status


@njit(cache=True)
def path_signposts(F, l, phi, rescale, sideA, sideB, pE, pD):  # pragma: no cover
    """``(tail, head, length, angle)`` of each path edge in the triangulation's frame."""
    k = pE.shape[0]
    tail = np.empty(k, dtype=np.int64)
    head = np.empty(k, dtype=np.int64)
    length = np.empty(k)
    ang = np.empty(k)
    for i in range(k):
        e = pE[i]
        d = pD[i]
        s = _side(sideA, sideB, e, d)
        if s >= 0:
            f = s // 3
            j = s % 3
            c = (j + 1) % 3
            tail[i] = F[f, c]
            head[i] = F[f, (j + 2) % 3]
            ang[i] = phi[f, c]
        else:  # a boundary edge walked against its only side
            s = _side(sideA, sideB, e, 1 - d)
            f = s // 3
            j = s % 3
            c = (j + 2) % 3
            tail[i] = F[f, c]
            head[i] = F[f, (j + 1) % 3]
            ang[i] = phi[f, c] + rescale[tail[i]] * _angle(l, f, c)
        length[i] = l[f, j]
    return tail, head, length, ang


@njit(cache=True)
def trace_segments(l0, T0, ang0, cor0, rescale, vptr, vcorner, tail, head, length, ang,
                   original, max_steps):  # pragma: no cover - compiled
    """Lay the path edges over the input faces by walking straight from each tail.

    ``l0, T0, ang0, cor0``: the input triangulation's unit-frame side lengths,
    side twins, signpost angles and rescaled corner angles; ``vptr, vcorner``:
    the corners ``3 f + k`` of each vertex (CSR). ``original[i]``: path edge
    ``i`` is an input edge (nothing to walk). Returns ``(faces, bary, bad)``:
    the face and barycentric coordinates of the start vertex, every edge
    crossing and the end vertex, and the first path edge whose walk stopped
    early (at a boundary or a degenerate face) by more than ``1e-6`` of its
    length, or -1.
    """
    k = tail.shape[0]
    cap = 4 * k + 16
    faces = np.empty(cap, dtype=np.int64)
    bary = np.empty((cap, 3))
    nb = 0
    fb = np.empty(max_steps + 2, dtype=np.int64)
    bb = np.empty((max_steps + 2, 3))
    P = np.zeros((3, 2))
    u = np.empty(2)
    b0 = np.zeros(3)
    bad = -1
    two_pi = 2.0 * math.pi
    for i in range(k + 1):
        v = tail[i] if i < k else head[k - 1]
        c = vcorner[vptr[v]]
        if nb + 1 > cap:
            cap = 2 * cap
            faces = _grow(faces, cap)
            bary2 = np.empty((cap, 3))
            bary2[:nb] = bary[:nb]
            bary = bary2
        faces[nb] = c // 3
        bary[nb, 0] = 0.0
        bary[nb, 1] = 0.0
        bary[nb, 2] = 0.0
        bary[nb, c % 3] = 1.0
        nb += 1
        if i == k or original[i]:
            continue
        # the input corner of the tail whose wedge holds the direction
        best = np.inf
        fc = -1
        kc = -1
        alpha = 0.0
        x = ang[i]
        for t in range(vptr[v], vptr[v + 1]):
            cc = vcorner[t]
            f = cc // 3
            kk = cc % 3
            lo = ang0[f, kk]
            hi = lo + cor0[f, kk]
            for w in range(3):
                y = x + (w - 1) * two_pi
                out = max(lo - y, y - hi, 0.0)
                if out < best:
                    best = out
                    fc = f
                    kc = kk
                    alpha = min(max(y - lo, 0.0), cor0[f, kk]) / rescale[v]
        _layout(l0, fc, P)
        ex = P[(kc + 1) % 3, 0] - P[kc, 0]
        ey = P[(kc + 1) % 3, 1] - P[kc, 1]
        en = math.sqrt(ex * ex + ey * ey)
        ex /= en
        ey /= en
        ca = math.cos(alpha)
        sa = math.sin(alpha)
        u[0] = ca * ex - sa * ey
        u[1] = sa * ex + ca * ey
        b0[:] = 0.0
        b0[kc] = 1.0
        npt, status, walked = trace_faces(l0, T0, fc, b0, u, length[i], max_steps, fb, bb)
        if status != 0 and length[i] - walked > 1e-6 * length[i] and bad < 0:
            bad = i
        # keep the crossings (not the start, which is the vertex, nor the end, which is
        # snapped to the head vertex)
        for t in range(1, npt - 1):
            if nb + 1 > cap:
                cap = 2 * cap
                faces = _grow(faces, cap)
                bary2 = np.empty((cap, 3))
                bary2[:nb] = bary[:nb]
                bary = bary2
            faces[nb] = fb[t]
            top = 0
            for w in range(3):
                bary[nb, w] = bb[t, w]
                if bb[t, w] > bb[t, top]:
                    top = w
            if bb[t, top] > 1.0 - 1e-10:  # through a vertex: snap to it
                for w in range(3):
                    bary[nb, w] = 1.0 if w == top else 0.0
            nb += 1
    return faces[:nb].copy(), bary[:nb].copy(), bad
