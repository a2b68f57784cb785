"""Compiled straightest-geodesic walk across the faces of an intrinsic triangulation.

Arrays in, arrays out; no ddgkit import. Face ``f`` is laid out in its own
plane from its side lengths ``l[f]`` (column ``k`` opposite corner ``k``):
corner 0 at the origin, corner 1 at ``(l[f, 2], 0)``, corner 2 at
``l[f, 1] (cos a0, sin a0)``. ``T`` pairs the sides (``3 f + k``, opposite
corner ``k``) of interior, consistently oriented edges, -1 elsewhere.
"""

from __future__ import annotations

import numpy as np

from ._jit import njit


@njit(cache=True)
def _layout(l, f, P):  # pragma: no cover - compiled
    a, b, c = l[f, 0], l[f, 1], l[f, 2]
    # angle at corner 0 between sides c (to corner 1) and b (to corner 2)
    cos0 = (b * b + c * c - a * a) / (2.0 * b * c)
    cos0 = min(1.0, max(-1.0, cos0))
    sin0 = np.sqrt(max(0.0, 1.0 - cos0 * cos0))
    P[0, 0] = 0.0
    P[0, 1] = 0.0
    P[1, 0] = c
    P[1, 1] = 0.0
    P[2, 0] = b * cos0
    P[2, 1] = b * sin0


@njit(cache=True)
def trace_faces(l, T, f0, b0, u0, length, max_steps, faces, bary):  # pragma: no cover
    """Walk from barycentric point ``b0`` of face ``f0`` along the unit direction ``u0``.

    ``u0`` is given in the layout of ``f0``; the walk goes ``length`` far,
    crossing edges by unfolding (the angle with the crossed edge is kept),
    and stops at the end, at a boundary (or unflippable) edge, or after
    ``max_steps`` crossings. ``faces`` (max_steps + 2,) and ``bary``
    (max_steps + 2, 3) receive the start, every edge crossing (in the face
    being left) and the end. Returns ``(k, status, travelled)``: points
    written, 0 (reached the length) / 1 (boundary) / 2 (step cap) / 3
    (degenerate face), and the length walked.
    """
    P = np.zeros((3, 2))
    Q = np.zeros((3, 2))
    f = f0
    b = b0.copy()
    ux, uy = u0[0], u0[1]
    rem = length
    entered = -1
    faces[0] = f
    bary[0, :] = b
    k = 1
    status = 2
    for _ in range(max_steps + 1):
        _layout(l, f, P)
        # barycentric rate of change along u: u = d1 P1 + d2 P2 (P0 = 0)
        det = P[1, 0] * P[2, 1] - P[2, 0] * P[1, 1]
        if det <= 0.0:
            status = 3
            break
        d1 = (ux * P[2, 1] - uy * P[2, 0]) / det
        d2 = (P[1, 0] * uy - P[1, 1] * ux) / det
        d = (-d1 - d2, d1, d2)
        tbest = np.inf
        side = -1
        for s in range(3):
            if s == entered:
                continue
            if d[s] < 0.0:
                t = -b[s] / d[s]
                if t < 0.0:
                    t = 0.0
                if t < tbest:
                    tbest = t
                    side = s
        if side < 0 or tbest >= rem:
            for s in range(3):
                b[s] = b[s] + rem * d[s]
            rem = 0.0
            faces[k] = f
            bary[k, :] = b
            k += 1
            status = 0
            break
        for s in range(3):
            b[s] = b[s] + tbest * d[s]
        b[side] = 0.0
        tot = b[0] + b[1] + b[2]
        for s in range(3):
            b[s] = max(b[s], 0.0) / tot
        rem -= tbest
        faces[k] = f
        bary[k, :] = b
        k += 1
        if k >= faces.shape[0]:
            status = 2
            break
        h = T[3 * f + side]
        if h < 0:
            status = 1
            break
        g = h // 3
        q = h % 3
        # the shared edge runs from corner side+1 to side+2 of f, and from corner
        # q+2 to q+1 of g (opposite orientation)
        i1 = (side + 1) % 3
        i2 = (side + 2) % 3
        ex = P[i2, 0] - P[i1, 0]
        ey = P[i2, 1] - P[i1, 1]
        en = np.sqrt(ex * ex + ey * ey)
        ca = (ex * ux + ey * uy) / en
        sa = (ex * uy - ey * ux) / en
        _layout(l, g, Q)
        j1 = (q + 2) % 3
        j2 = (q + 1) % 3
        gx = Q[j2, 0] - Q[j1, 0]
        gy = Q[j2, 1] - Q[j1, 1]
        gn = np.sqrt(gx * gx + gy * gy)
        gx /= gn
        gy /= gn
        ux = ca * gx - sa * gy
        uy = sa * gx + ca * gy
        nb = np.zeros(3)
        nb[j1] = b[i1]
        nb[j2] = b[i2]
        b = nb
        f = g
        entered = q
    return k, status, length - rem
