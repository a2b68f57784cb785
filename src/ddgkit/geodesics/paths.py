"""Geodesic paths traced down a distance field, and isolines (SCOPE A8 figures)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._frame import unit_frame
from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_count, as_indices, as_mesh, mesh_function
from ..errors import ParameterError
from ..mesh.edges import edge_topology

__all__ = ["geodesic_path", "isolines"]


def _as_field(u: ArrayLike, n: int, name: str) -> FloatArray:
    """(n,) float values that may be +inf (unreachable) but not NaN."""
    try:
        a = np.asarray(u, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"`{name}` must be numeric", parameter=name) from None
    if a.shape != (n,):
        raise ParameterError(
            f"`{name}` must have shape ({n},) (one value per vertex), got {a.shape}", parameter=name
        )
    nan = np.isnan(a)
    if nan.any():
        v = int(np.flatnonzero(nan)[0])
        raise ParameterError(f"`{name}` at vertex {v} is NaN", parameter=name, vertex=v)
    return np.ascontiguousarray(a)


def _face_neighbours(F: IndexArray, n: int) -> IndexArray:
    """(m, 3) face across the side opposite each corner; -1 on boundary/non-manifold sides."""
    t = edge_topology(F, n_vertices=n)
    m = F.shape[0]
    he = t.FE.ravel()
    order = np.argsort(he, kind="stable")
    start = np.concatenate([[0], np.cumsum(t.edge_face_count)[:-1]]).astype(np.int64)
    pair = start[t.edge_face_count == 2]
    h0, h1 = order[pair], order[pair + 1]
    nbr = np.full(3 * m, -1, dtype=np.int64)
    nbr[h0] = h1 // 3
    nbr[h1] = h0 // 3
    return nbr.reshape(m, 3)


def _hat_gradients(P: FloatArray) -> FloatArray | None:
    """(3, 3) gradients of the three hat functions of the triangle P (rows = corners)."""
    n2 = np.cross(P[1] - P[0], P[2] - P[0])
    nn = float(n2 @ n2)
    if not nn > 0:
        return None
    E = np.roll(P, -2, axis=0) - np.roll(P, -1, axis=0)  # side opposite corner k
    return np.cross(n2, E) / nn


class _Move(NamedTuple):
    """One step of the tracer: to a vertex, to a point on a face side, or stop."""

    kind: str  # "vertex", "side" or "stop"
    item: int = -1  # the vertex, or the face whose side is reached
    corner: int = -1  # the corner of that face opposite the side
    bary: FloatArray | None = None  # barycentrics of the point in that face


_STOP = _Move("stop")


class _Tracer:
    def __init__(self, V: FloatArray, F: IndexArray, d: FloatArray) -> None:
        n = V.shape[0]
        self.V, self.F, self.d = V, F, d
        self.nbr = _face_neighbours(F, n)
        order = np.argsort(F.ravel(), kind="stable")
        self.vf_ptr = np.concatenate([[0], np.cumsum(np.bincount(F.ravel(), minlength=n))])
        self.vf_face = order // 3
        self.vf_corner = order % 3
        E = edge_topology(F, n_vertices=n).E
        rows = np.concatenate([E[:, 0], E[:, 1]])
        cols = np.concatenate([E[:, 1], E[:, 0]])
        o = np.argsort(rows, kind="stable")
        self.adj_ptr = np.concatenate([[0], np.cumsum(np.bincount(rows, minlength=n))])
        self.adj = cols[o]

    def descent(self, f: int) -> tuple[FloatArray, FloatArray] | None:
        """(-grad d on face f, hat gradients) or None if unusable."""
        vals = self.d[self.F[f]]
        if not np.isfinite(vals).all():
            return None
        H = _hat_gradients(self.V[self.F[f]])
        if H is None:
            return None
        return -(vals @ H), H

    def from_vertex(self, v: int) -> _Move:
        """Next move from vertex v."""
        best: tuple[int, int, FloatArray] | None = None
        best_rate = 0.0
        for j in range(self.vf_ptr[v], self.vf_ptr[v + 1]):
            f = int(self.vf_face[j])
            k = int(self.vf_corner[j])
            res = self.descent(f)
            if res is None:
                continue
            g, H = res
            rate = H @ g  # d(barycentric)/ds along g
            # g points into f from corner k iff the other two barycentrics grow
            k1, k2 = (k + 1) % 3, (k + 2) % 3
            if rate[k1] >= 0 and rate[k2] >= 0 and rate[k] < 0:
                speed = float(np.linalg.norm(g))
                if speed > best_rate:
                    best_rate = speed
                    s = 1.0 / -rate[k]
                    bary = np.zeros(3)
                    bary[k1] = s * rate[k1]
                    bary[k2] = s * rate[k2]
                    bary /= bary.sum()
                    best = (f, k, bary)
        if best is not None:
            f, k, bary = best
            if bary.max() > 1.0 - 1e-9:  # straight along a side, to its far vertex
                return _Move("vertex", int(self.F[f, int(np.argmax(bary))]))
            return _Move("side", f, k, bary)
        # steepest descending edge
        nb = self.adj[self.adj_ptr[v] : self.adj_ptr[v + 1]]
        if nb.size == 0:
            return _STOP
        length = np.linalg.norm(self.V[nb] - self.V[v], axis=1)
        slope = (self.d[nb] - self.d[v]) / np.where(length > 0, length, np.inf)
        i = int(np.argmin(slope))
        if not slope[i] < 0:
            return _STOP
        return _Move("vertex", int(nb[i]))

    def across(self, f: int, k: int, bary: FloatArray) -> _Move:
        """Continue from a point on the side of f opposite corner k, into the next face."""
        g_face = int(self.nbr[f, k])
        a, b = self.F[f, (k + 1) % 3], self.F[f, (k + 2) % 3]
        lower = int(a) if self.d[a] <= self.d[b] else int(b)
        if g_face < 0:
            return _Move("vertex", lower)
        res = self.descent(g_face)
        if res is None:
            return _Move("vertex", lower)
        g, H = res
        Fg = self.F[g_face]
        # barycentrics of the point in face g
        bg = np.zeros(3)
        for i in range(3):
            if Fg[i] == self.F[f, (k + 1) % 3]:
                bg[i] = bary[(k + 1) % 3]
            elif Fg[i] == self.F[f, (k + 2) % 3]:
                bg[i] = bary[(k + 2) % 3]
        kc = int(np.flatnonzero((Fg != a) & (Fg != b))[0])
        rate = H @ g
        if not rate[kc] > 0:  # the descent direction leaves g at once: slide along the side
            return _Move("vertex", lower)
        with np.errstate(divide="ignore", invalid="ignore"):
            steps = np.where(rate < 0, bg / -rate, np.inf)
        steps[kc] = np.inf
        i = int(np.argmin(steps))
        s = float(steps[i])
        if not np.isfinite(s):
            return _Move("vertex", lower)
        nb = np.clip(bg + s * rate, 0.0, None)
        nb[i] = 0.0
        tot = nb.sum()
        if not tot > 0:
            return _Move("vertex", lower)
        nb /= tot
        # through a vertex?
        if nb.max() > 1.0 - 1e-12:
            return _Move("vertex", int(Fg[int(np.argmax(nb))]))
        return _Move("side", g_face, i, nb)


@mesh_function
def geodesic_path(
    V: ArrayLike,
    F: ArrayLike,
    distance: ArrayLike,
    target: int,
    *,
    max_steps: int | None = None,
) -> FloatArray:
    r"""Polyline on the surface from ``target`` down the distance field to a source.

    Traces the integral curve of :math:`-\nabla d` of the piecewise-linear
    interpolant of ``distance``: inside a face the path is a straight
    segment along the face's constant descent direction, crossing into the
    neighbouring face at the side it meets. At a vertex the path enters the
    face whose corner contains the descent direction; where none does (a
    valley or ridge of the interpolant), it follows the mesh edge of
    steepest descent. It stops at a vertex with no lower neighbour (a
    source, where ``distance`` is 0, or a local minimum).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    distance : (n,) array_like of float
        A distance field, e.g. from :func:`heat_method_distance` or
        :func:`fast_marching_distance`; ``+inf`` (unreachable) is allowed
        except at ``target``, NaN is not.
    target : int
        Vertex where the path starts.
    max_steps : int, optional
        Bound on the number of segments (default ``4 m + 10``), a guard
        against cycling on a field with flat regions.

    Returns
    -------
    path : (k, 3) numpy.ndarray of float64
        Points on the surface, from ``V[target]`` to the source vertex
        (or zero-level point) reached (``k >= 1``; ``k == 1`` when ``target`` is a source or not
        reachable). The polyline lies on the mesh: every point is a vertex
        or on a mesh edge.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    ParameterError
        If ``distance`` has the wrong shape or a NaN, ``target`` or
        ``max_steps`` is invalid (each names its argument), or ``distance``
        is infinite at ``target`` (no source reaches it; names ``target``).

    See Also
    --------
    heat_method_distance, fast_marching_distance, isolines

    Notes
    -----
    The path inherits the accuracy of ``distance``: with an exact field it
    is a straight line on a flat mesh and a great-circle arc on a sphere, up
    to the piecewise-linear interpolation. The loop runs over path steps
    (one per crossed face), not over the mesh.

    Examples
    --------
    On a flat grid with the Euclidean distance to a corner, the path from the
    opposite corner is the diagonal:

    >>> import ddgkit as ddg
    >>> V, F = ddg.grid(5, 5)
    >>> d = np.linalg.norm(V - V[0], axis=1)
    >>> path = geodesic_path(V, F, d, 24)
    >>> path[0].tolist(), path[-1].tolist()
    ([1.0, 1.0, 0.0], [0.0, 0.0, 0.0])
    >>> bool(np.allclose(path[:, 0], path[:, 1]))
    True
    """
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    d = _as_field(distance, n, "distance")
    tgt = int(as_indices(target, n, name="target")[0])
    if max_steps is None:
        steps = 4 * Ff.shape[0] + 10
    else:
        steps = as_count(max_steps, "max_steps", minimum=1)
    if not np.isfinite(d[tgt]):
        raise ParameterError(
            f"`target` vertex {tgt} has distance {d[tgt]}: no source reaches it "
            "(another component, or a vertex used by no face), so there is no path",
            parameter="target",
            vertex=tgt,
        )
    points = [Vv[tgt].copy()]
    if Ff.shape[0] == 0:
        return np.array(points)
    # the tracer's cross products in a unit-size frame (an exact power-of-two
    # scale: the same directions), so positions near 1e308 do not overflow
    tr = _Tracer(unit_frame(Vv, Ff)[0], Ff, d)
    stop_value = 1e-12 * abs(float(d[tgt]))
    move = _Move("vertex", tgt)
    last_value = float(d[tgt])
    for _ in range(steps):
        if move.kind == "vertex":
            move = tr.from_vertex(move.item)
            if move.kind == "stop":
                break
            if move.kind == "vertex":
                points.append(Vv[move.item].copy())
                last_value = float(d[move.item])
                continue
        # on a side of face f (opposite corner k), at barycentrics bary
        f, k, bary = move.item, move.corner, move.bary
        assert bary is not None  # a "side" move always carries its point
        p = bary @ Vv[Ff[f]]
        value = float(bary @ d[Ff[f]])
        if value > last_value + 1e-12 * max(1.0, abs(last_value)):
            # not descending (a flat or noisy field): fall back to the lower endpoint
            a, b = int(Ff[f, (k + 1) % 3]), int(Ff[f, (k + 2) % 3])
            move = _Move("vertex", a if d[a] <= d[b] else b)
            points.append(Vv[move.item].copy())
            last_value = float(d[move.item])
            continue
        points.append(p)
        last_value = value
        if value <= stop_value:  # reached the zero level between two vertices
            break
        move = tr.across(f, k, bary)
        if move.kind == "vertex":
            points.append(Vv[move.item].copy())
            last_value = float(d[move.item])
    path = np.array(points)
    # drop repeated points (a crossing that landed on a vertex)
    keep = np.ones(len(path), dtype=bool)
    keep[1:] = (path[1:] != path[:-1]).any(axis=1)  # no norm: no square to overflow
    return path[keep]


@mesh_function
def isolines(
    V: ArrayLike, F: ArrayLike, u: ArrayLike, levels: ArrayLike | int
) -> list[FloatArray]:
    r"""Level sets of a per-vertex function as line segments, one array per level.

    Each face where :math:`u - c` changes sign contributes the segment
    between the two points of its sides where the linear interpolant equals
    ``c``:

    .. math:: p = p_i + \frac{c - u_i}{u_j - u_i}\,(p_j - p_i).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    u : (n,) array_like of float
        Vertex values, e.g. a distance; ``+inf`` is allowed (faces touching
        such a vertex are skipped), NaN is not.
    levels : int or (l,) array_like of float
        The values ``c``, or a number of levels spaced evenly strictly
        between the finite minimum and maximum of ``u``.

    Returns
    -------
    segments : list of (s, 2, 3) numpy.ndarray of float64
        ``segments[j][i]`` holds the two end points of segment ``i`` of level
        ``j`` (``s`` may be 0). A vertex with ``u == c`` counts as above
        ``c``, so no face yields a degenerate double segment.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    ParameterError
        If ``u`` has the wrong shape or a NaN, or ``levels`` is not a positive
        count or a 1-D list of finite values.

    See Also
    --------
    geodesic_path, heat_method_distance

    Examples
    --------
    The level ``x = 0.5`` of a unit square split into two triangles crosses
    both triangles:

    >>> V = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    >>> F = [[0, 1, 2], [0, 2, 3]]
    >>> seg = isolines(V, F, [0.0, 1.0, 1.0, 0.0], [0.5])[0]
    >>> seg.shape, bool(np.allclose(seg[..., 0], 0.5))
    ((2, 2, 3), True)
    """
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    uu = _as_field(u, n, "u")
    if isinstance(levels, (int, np.integer)) and not isinstance(levels, bool):
        count = as_count(levels, "levels", minimum=1)
        fin = uu[np.isfinite(uu)]
        lo, hi = (float(fin.min()), float(fin.max())) if fin.size else (0.0, 0.0)
        lv = lo + (hi - lo) * np.arange(1, count + 1) / (count + 1)
    else:
        try:
            raw = np.asarray(levels)
            if raw.dtype.kind not in "iuf":  # text such as "0.5" is not a level
                raise TypeError
            lv = raw.astype(np.float64)
        except (TypeError, ValueError):
            raise ParameterError(
                "`levels` must be a count or a list of numbers", parameter="levels"
            ) from None
        if lv.ndim != 1 or not np.isfinite(lv).all():
            raise ParameterError("`levels` must be a 1-D list of finite values", parameter="levels")
    U = uu[Ff]  # (m, 3)
    ok = np.isfinite(U).all(axis=1)
    Fo, Uo = Ff[ok], U[ok]
    i1 = np.array([1, 2, 0])
    i2 = np.array([2, 0, 1])
    Pa, Pb = Vv[Fo[:, i1]], Vv[Fo[:, i2]]  # (m, 3 sides, 3): side k joins corners k+1, k+2
    Ua, Ub = Uo[:, i1], Uo[:, i2]
    out: list[FloatArray] = []
    for c in lv:
        above = Uo >= c
        cross = above[:, i1] != above[:, i2]  # (m, 3) sides where the level crosses
        faces = np.flatnonzero(cross.any(axis=1))  # exactly two sides cross there
        if faces.size == 0:
            out.append(np.zeros((0, 2, 3)))
            continue
        cr = cross[faces]
        sides = np.argsort(~cr, axis=1, kind="stable")[:, :2]  # the two crossing sides
        rows = faces[:, None]
        ua, ub = Ua[rows, sides], Ub[rows, sides]
        w = (c - ua) / (ub - ua)  # ub != ua on a crossing side
        wb = w[..., None]
        # a convex combination: no difference of positions, which can overflow near 1e308
        P = (1.0 - wb) * Pa[rows, sides] + wb * Pb[rows, sides]
        out.append(np.ascontiguousarray(P))
    return out
