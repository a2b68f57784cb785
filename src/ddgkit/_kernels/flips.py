"""Compiled intrinsic Delaunay edge flipping (internal).

Lawson's algorithm one edge at a time: a stack starts with every flippable
edge; an edge popped from it is flipped if it is not Delaunay
(``cot a + cot b < -tol``), and the four edges of its quad are pushed again.
Work is proportional to the number of edges plus the number of flips.

Data layout of :mod:`ddgkit.operators.intrinsic_delaunay`: faces ``F``
(m, 3), side lengths ``l`` (m, 3) with column ``k`` opposite corner ``k``,
and the twin array ``T`` over the ``3 m`` sides (``-1``: not flippable). A
flip of the edge between side ``a`` of face ``f`` and side ``b`` of face
``g`` writes the two new faces ``(p, q, s)``, ``(s, r, p)`` in the same slots.
Where a quad is cocircular (both diagonals Delaunay) the diagonal kept
depends on the order of the flips.

Optionally :func:`flip_to_delaunay` keeps a *signpost* per corner (Sharp,
Soliman and Crane 2019): the angle ``ang[3 f + k]`` of the edge
``F[f, k] -> F[f, k + 1]`` at ``F[f, k]`` in the vertex's input angle
coordinate (unrescaled radians). A flip does not move the edges that stay,
so their angles are carried with their corners; each end of the new edge
gets the angle of its edge one corner clockwise plus the corner angle
between them in the new face.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import njit
from .geometry import twice_area as _twice_area  # Kahan's Heron formula

__all__ = ["flip_side", "flip_to_delaunay"]


@njit(cache=True)
def _cot(l, f, k):
    # cotangent at corner k of face f, zero on a zero-area face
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


@njit(cache=True, inline="always")
def _angle(x, y, z):
    # the angle opposite side x of a triangle with sides x, y, z (zero if degenerate)
    tw = _twice_area(x, y, z)
    num = y * y + z * z - x * x
    if not tw > 0.0:
        return 0.0 if num >= 0.0 else math.pi
    return math.atan2(2.0 * tw, num)


@njit(cache=True, inline="always")
def _carry_angles(l, T, sa, ang):
    # read before the flip of side ``sa``, the signposts of the four quad edges that stay:
    # f = (p, q, r), g = (s, r, q) gives those of p -> q, q -> s, s -> r and r -> p
    f = sa // 3
    a = sa % 3
    sb = T[sa]
    g = sb // 3
    b = sb % 3
    return ang[3 * f + a], ang[3 * g + (b + 2) % 3], ang[3 * g + b], ang[3 * f + (a + 2) % 3]


@njit(cache=True, inline="always")
def flip_side(l, F, T, sa, moved, dest, twin):
    """Flip the edge of side ``sa`` in place (its twin ``T[sa]`` in another face).

    Faces ``f = (p, q, r)`` (side ``sa`` opposite ``p``) and ``g = (s, r, q)``
    become ``f = (p, q, s)`` and ``g = (s, r, p)`` with the new edge ``p-s`` at
    side 1 of both; its length comes from laying the quad out across ``q-r``
    (edge lengths only). ``moved[i] -> dest[i]`` (4,) receive where the four
    outer sides went; ``twin`` (4,) is scratch. ``l``, ``F`` and ``T`` are
    updated, twins outside the quad included. The one flip of every intrinsic
    triangulation in ddgkit (Delaunay flips, refinement, FlipOut).
    """
    f = sa // 3
    a = sa % 3
    sb = T[sa]
    g = sb // 3
    b = sb % 3
    a1 = (a + 1) % 3
    a2 = (a + 2) % 3
    b1 = (b + 1) % 3
    b2 = (b + 2) % 3
    # face f = (p, q, r) with the flipped edge q-r; face g = (s, r, q)
    p = F[f, a]
    q = F[f, a1]
    r = F[f, a2]
    sv = F[g, b]
    e = l[f, a]
    l_rp = l[f, a1]
    l_pq = l[f, a2]
    l_qs = l[g, b1]
    l_sr = l[g, b2]
    tw_f = _twice_area(e, l_rp, l_pq)
    tw_g = _twice_area(e, l_qs, l_sr)
    px = (l_pq * l_pq - l_rp * l_rp + e * e) / (2 * e)
    sx = (l_qs * l_qs - l_sr * l_sr + e * e) / (2 * e)
    new = math.hypot(px - sx, (tw_f + tw_g) / e)
    # the four outer sides and where they go: f' = (p, q, s), g' = (s, r, p)
    moved[0] = 3 * g + b1
    dest[0] = 3 * f
    moved[1] = 3 * f + a2
    dest[1] = 3 * f + 2
    moved[2] = 3 * f + a1
    dest[2] = 3 * g
    moved[3] = 3 * g + b2
    dest[3] = 3 * g + 2
    for i in range(4):
        twin[i] = T[moved[i]]
    for i in range(4):  # a twin among the moved sides moves with them
        y = twin[i]
        for j in range(4):
            if y == moved[j]:
                twin[i] = dest[j]
                break
    F[f, 0] = p
    F[f, 1] = q
    F[f, 2] = sv
    F[g, 0] = sv
    F[g, 1] = r
    F[g, 2] = p
    l[f, 0] = l_qs
    l[f, 1] = new
    l[f, 2] = l_pq
    l[g, 0] = l_rp
    l[g, 1] = new
    l[g, 2] = l_sr
    for i in range(4):
        T[dest[i]] = twin[i]
    for i in range(4):
        y = twin[i]
        if y >= 0 and y // 3 != f and y // 3 != g:
            T[y] = dest[i]
    T[3 * f + 1] = 3 * g + 1
    T[3 * g + 1] = 3 * f + 1


@njit(cache=True)
def flip_to_delaunay(l, F, T, tol, max_flips, ang):
    """Flip in place until every flippable edge is Delaunay.

    Returns the number of flips, or ``-1`` if more than ``max_flips`` were
    needed (``l``, ``F`` and ``T`` are then left mid-way). ``ang``: the
    signposts (``3 m``,) to carry through the flips (see the module), updated
    in place; an empty array keeps none (the flips are the same either way).
    """
    track = ang.size > 0
    m = F.shape[0]
    cap = 3 * m + 64
    stack = np.empty(cap, dtype=np.int64)
    top = 0
    for s in range(3 * m):
        if T[s] > s:
            stack[top] = s
            top += 1
    flips = 0
    moved = np.empty(4, dtype=np.int64)
    dest = np.empty(4, dtype=np.int64)
    twin = np.empty(4, dtype=np.int64)
    while top > 0:
        top -= 1
        sa = stack[top]
        sb = T[sa]
        if sb < 0:
            continue
        f = sa // 3
        a = sa % 3
        g = sb // 3
        b = sb % 3
        if f == g:
            continue
        if not _cot(l, f, a) + _cot(l, g, b) < -tol:
            continue
        if flips >= max_flips:
            return -1
        if track:
            a_pq, a_qs, a_sr, a_rp = _carry_angles(l, T, sa, ang)
        flip_side(l, F, T, sa, moved, dest, twin)
        if track:  # f = (p, q, s), g = (s, r, p): the new edge p-s is side 1 of both
            ang[3 * f] = a_pq
            ang[3 * f + 1] = a_qs
            ang[3 * f + 2] = a_sr + _angle(l[g, 0], l[g, 1], l[g, 2])  # s -> p
            ang[3 * g] = a_sr
            ang[3 * g + 1] = a_rp
            ang[3 * g + 2] = a_pq + _angle(l[f, 0], l[f, 1], l[f, 2])  # p -> s
        flips += 1
        # the quad's four sides may have become non-Delaunay
        if top + 4 > cap:
            cap = 2 * cap
            grown = np.empty(cap, dtype=np.int64)
            grown[:top] = stack[:top]
            stack = grown
        for i in range(4):
            if T[dest[i]] >= 0:
                stack[top] = dest[i]
                top += 1
    return flips
