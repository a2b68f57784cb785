"""Immersion and embedding of a piecewise-linear surface (SCOPE S5; thesis Def. 3.3.1).

Each property comes as a pair: ``check_*`` raises a
:class:`~ddgkit.errors.DegenerateError` that names the first offending element,
``is_*`` returns a bool. Unlike the combinatorial checks of
:mod:`ddgkit.mesh.checks` (manifold, orientation), these need the positions ``V``:

* **immersed**: no face has zero area and every vertex star is embedded (the
  faces around a vertex meet only in their shared edges and vertex);
* **embedded**: immersed, and no two faces that share no vertex intersect.

A face has zero area by the library's one criterion
(:mod:`ddgkit.geometry.metric`): its area is at most ``ZERO_AREA_RTOL`` times
its squared longest side. Every test runs on a copy of ``V`` re-centred and
scaled by an exact power of two to unit size, so the answers do not change
with translation or scale.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .._frame import unit_frame
from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_mesh, as_nonnegative, mesh_function
from ..errors import DegenerateError
from ..mesh.edges import EdgeTopology, edge_topology
from .normals import face_cross_unit, unit_vectors, zero_area_faces

__all__ = [
    "check_immersion",
    "is_immersed",
    "self_intersections",
    "is_embedded",
]


# ---------------------------------------------------------------------------
# immersion


def _zero_area_faces(V: FloatArray, F: IndexArray) -> IndexArray:
    """Faces of zero area by the library's one criterion (:func:`.normals.zero_area_faces`)."""
    C, _, big2 = face_cross_unit(V, F)
    return np.flatnonzero(zero_area_faces(C, big2)).astype(np.int64)


def _pairs_within_groups(starts: IndexArray, sizes: IndexArray) -> tuple[IndexArray, IndexArray]:
    """All ``(i, j)``, ``i < j``, of positions inside each group ``[start, start+size)``."""
    pos = np.repeat(starts, sizes) + (
        np.arange(int(sizes.sum()), dtype=np.int64) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    )
    end = np.repeat(starts + sizes, sizes)
    cnt = end - pos - 1
    i = np.repeat(pos, cnt)
    j = i + 1 + (
        np.arange(int(cnt.sum()), dtype=np.int64) - np.repeat(np.cumsum(cnt) - cnt, cnt)
    )
    return i, j


def _folded_edge_pairs(
    V: FloatArray, F: IndexArray, t: EdgeTopology, angle_tol: float
) -> tuple[IndexArray, IndexArray, IndexArray, FloatArray]:
    """Face pairs on a common edge whose interior dihedral angle is ~0 (they overlap)."""
    cnt = t.edge_face_count
    order = np.argsort(t.FE.ravel(), kind="stable").astype(np.int64)  # half-edges by edge
    starts = np.concatenate([[0], np.cumsum(cnt)[:-1]]).astype(np.int64)
    many = np.flatnonzero(cnt >= 2)
    i, j = _pairs_within_groups(starts[many], cnt[many])
    h1, h2 = order[i], order[j]
    e = t.FE.ravel()[h1]
    a = V[t.E[e, 0]]
    b = V[t.E[e, 1]]
    c = V[F.ravel()[h1]]  # the corner opposite half-edge 3f + k is corner k
    d = V[F.ravel()[h2]]
    u = unit_vectors(b - a)
    pc = (c - a) - ((c - a) * u).sum(1, keepdims=True) * u
    pd = (d - a) - ((d - a) * u).sum(1, keepdims=True) * u
    ang = np.arctan2(np.linalg.norm(np.cross(pc, pd), axis=1), (pc * pd).sum(1))
    bad = np.flatnonzero(ang <= angle_tol)
    return h1[bad] // 3, h2[bad] // 3, e[bad], ang[bad]


def _star_overlaps(
    V: FloatArray, F: IndexArray, angle_tol: float
) -> tuple[IndexArray, IndexArray, IndexArray]:
    """Pairs of faces sharing exactly one vertex whose angular sectors there overlap."""
    m = F.shape[0]
    corner_vertex = F.ravel()
    order = np.argsort(corner_vertex, kind="stable").astype(np.int64)
    counts = np.bincount(corner_vertex, minlength=V.shape[0])
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)
    busy = np.flatnonzero(counts >= 2)
    i, j = _pairs_within_groups(starts[busy], counts[busy])
    c1, c2 = order[i], order[j]
    f1, f2 = c1 // 3, c2 // 3
    shared = (F[f1][:, :, None] == F[f2][:, None, :]).sum(axis=(1, 2))
    keep = shared == 1
    c1, c2, f1, f2 = c1[keep], c2[keep], f1[keep], f2[keep]
    if c1.size == 0 or m == 0:
        z = np.zeros(0, dtype=np.int64)
        return z, z, z
    v = corner_vertex[c1]
    k1, k2 = c1 % 3, c2 % 3
    p = V[v]
    u1 = unit_vectors(V[F[f1, (k1 + 1) % 3]] - p)
    u2 = unit_vectors(V[F[f1, (k1 + 2) % 3]] - p)
    w1 = unit_vectors(V[F[f2, (k2 + 1) % 3]] - p)
    w2 = unit_vectors(V[F[f2, (k2 + 2) % 3]] - p)
    nA = unit_vectors(np.cross(u1, u2))
    nB = unit_vectors(np.cross(w1, w2))

    def inside(s: FloatArray, a: FloatArray, b: FloatArray, n: FloatArray) -> FloatArray:
        # smallest signed sine from the sector's sides to s: > 0 strictly inside
        return np.minimum(
            (np.cross(a, s) * n).sum(1), (np.cross(s, b) * n).sum(1)
        )

    cr = np.cross(nA, nB)
    sin_t = np.linalg.norm(cr, axis=1)
    coplanar = sin_t <= angle_tol
    L = unit_vectors(cr)
    hit = np.zeros(c1.size, dtype=bool)
    for s in (L, -L):
        ia, ib = inside(s, u1, u2, nA), inside(s, w1, w2, nB)
        hit |= (ia >= -angle_tol) & (ib >= -angle_tol) & ((ia > angle_tol) | (ib > angle_tol))
    # nearly coplanar sectors: overlap iff a side or the bisector of one is
    # strictly inside the other
    cp = np.flatnonzero(coplanar)
    if cp.size:
        U1, U2, W1, W2 = u1[cp], u2[cp], w1[cp], w2[cp]
        NA, NB = nA[cp], nB[cp]
        h = np.zeros(cp.size, dtype=bool)
        for s in (W1, W2, unit_vectors(W1 + W2)):
            h |= inside(s, U1, U2, NA) > angle_tol
        for s in (U1, U2, unit_vectors(U1 + U2)):
            h |= inside(s, W1, W2, NB) > angle_tol
        hit[cp] = h
    bad = np.flatnonzero(hit)
    return f1[bad], f2[bad], v[bad]


def _immersion_problem(V: FloatArray, F: IndexArray, n: int, angle_tol: float) -> None:
    zero = _zero_area_faces(V, F)
    if zero.size:
        f = int(zero[0])
        raise DegenerateError(
            f"face {f} {F[f].tolist()} has zero area, so the surface is not immersed there",
            face=f,
        )
    t = edge_topology(F, n_vertices=n)
    g1, g2, e, ang = _folded_edge_pairs(V, F, t, angle_tol)
    if g1.size:
        o = int(np.argmin(e))
        raise DegenerateError(
            f"faces {int(g1[o])} and {int(g2[o])} fold onto each other across edge "
            f"{int(e[o])} {t.E[e[o]].tolist()} (interior dihedral angle {float(ang[o]):.3g} rad), "
            "so the star of that edge is not embedded",
            edge=int(e[o]),
            face=int(g1[o]),
        )
    s1, s2, v = _star_overlaps(V, F, angle_tol)
    if s1.size:
        o = int(np.argmin(v))
        raise DegenerateError(
            f"the star of vertex {int(v[o])} is not embedded: faces {int(s1[o])} and "
            f"{int(s2[o])} overlap near it",
            vertex=int(v[o]),
            face=int(s1[o]),
        )


@mesh_function
def check_immersion(V: ArrayLike, F: ArrayLike, *, angle_tol: float = 1e-8) -> None:
    r"""Raise unless the piecewise-linear surface is an immersion.

    The surface is a (discrete) immersion if every face has non-zero area and
    every vertex star is embedded: two faces around a vertex :math:`v` meet only
    in what they share combinatorially,

    .. math::

        A_f > 0 \quad\text{and}\quad
        f \cap g = \text{(shared edge or vertex)} \quad
        \text{for all } f, g \ni v.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles. Orientation and manifoldness are not required.
    angle_tol : float
        Angles (in radians) at most this count as zero: two faces on a common
        edge fold onto each other when the interior angle between their half
        planes is ``<= angle_tol``; sector tests below treat sines within it as
        touching.

    Returns
    -------
    None
        When the surface is immersed.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    DegenerateError
        Naming the first problem, in this order: a face of zero area
        (``.face``); two faces folded onto each other across an edge
        (``.edge``, ``.face``); two faces meeting only at a vertex whose
        angular sectors there overlap (``.vertex``, ``.face``).

    See Also
    --------
    is_immersed : The same test as a bool.
    self_intersections : The embedding test for faces sharing no vertex.

    Notes
    -----
    Criteria, exact up to ``angle_tol``:

    * zero area: the area is at most ``1e-12`` times the squared longest side
      (scale-free; the library's one criterion, that of
      :mod:`ddgkit.geometry.metric` and :mod:`ddgkit.geometry.normals`);
    * faces ``(a, b, c)`` and ``(a, b, d)`` on edge ``ab``: with ``c'``, ``d'``
      the components of ``c - a`` and ``d - a`` perpendicular to ``ab``, the
      angle between ``c'`` and ``d'`` is the interior dihedral angle; it is 0
      exactly when the triangles lie on top of each other (if the mesh is
      oriented this is the same as the unit normals satisfying
      ``n_f . n_g = -1``). Sharp but real creases (any angle above
      ``angle_tol``) are allowed; duplicated faces are caught here;
    * faces sharing only vertex ``v``: both are convex and contain ``v``, so
      they meet elsewhere exactly when their angular sectors at ``v`` share a
      direction. For non-parallel planes the only candidates are the two
      directions of the planes' common line; for (nearly) coplanar faces a side
      or bisector of one sector must lie strictly inside the other. Sectors
      that only touch along a common side are not reported.

    The cost is dominated by the sector test, which visits all pairs of faces
    around each vertex (``sum_v deg(v)^2 / 2``), fine for valences up to a few
    hundred.

    Thesis: Sec. 3.3, Def. 3.3.1 (an immersion has non-zero-area triangles and
    non-intersecting triangles around each vertex).

    References
    ----------
    .. [1] K. Crane. Discrete Differential Geometry: An Applied Introduction
           (lecture notes; discrete surfaces and immersions). Carnegie Mellon
           University, 2018.

    Examples
    --------
    A square folded flat onto itself along its diagonal:

    >>> V = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0.2, 0.9, 0]]
    >>> check_immersion(V, [[0, 1, 2], [0, 2, 3]])          # a flat square: fine
    >>> check_immersion(V, [[0, 1, 2], [0, 1, 3]])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ddgkit.errors.DegenerateError: faces 0 and 1 fold onto each other across edge 0 [0, 1] ...
    """
    tol = as_nonnegative(angle_tol, "angle_tol")
    Vv, Ff = as_mesh(V, F)
    _immersion_problem(unit_frame(Vv, Ff, center=True)[0], Ff, Vv.shape[0], tol)


@mesh_function
def is_immersed(V: ArrayLike, F: ArrayLike, *, angle_tol: float = 1e-8) -> bool:
    r"""Whether the surface is a discrete immersion (see :func:`check_immersion`).

    .. math:: A_f > 0 \;\wedge\; \text{every vertex star embedded}

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    angle_tol : float
        See :func:`check_immersion`.

    Returns
    -------
    bool
        ``True`` when :func:`check_immersion` would not raise.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.

    See Also
    --------
    check_immersion : Names the offending face, edge or vertex.

    Examples
    --------
    >>> is_immersed([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2]])   # collinear
    False
    """
    try:
        check_immersion(V, F, angle_tol=angle_tol)
    except DegenerateError:
        return False
    return True


# ---------------------------------------------------------------------------
# embedding


def _candidate_pairs(C: FloatArray, R: FloatArray) -> IndexArray:
    """Face pairs whose bounding spheres (centre C, radius R) overlap, i < j.

    Faces are binned by radius into levels ``R <= r0 2**l`` (``r0`` the median
    radius), and every pair of levels is searched with one k-d tree query at
    the sum of their bounds, so a few huge faces cannot make it quadratic.
    """
    m = C.shape[0]
    if m < 2:
        return np.zeros((0, 2), dtype=np.int64)
    r0 = float(np.median(R))
    if r0 <= 0:
        r0 = float(R.max()) or 1.0
    lev = np.maximum(0, np.ceil(np.log2(np.maximum(R, r0) / r0))).astype(np.int64)
    levels = np.unique(lev)
    members = [np.flatnonzero(lev == lv) for lv in levels]
    bound = [r0 * 2.0 ** int(lv) for lv in levels]
    trees = [cKDTree(C[idx]) for idx in members]
    chunks = []
    for a in range(len(levels)):
        ia = members[a]
        if ia.size > 1:
            p = trees[a].query_pairs(2 * bound[a], output_type="ndarray").astype(np.int64)
            chunks.append(ia[p])
        for b in range(a + 1, len(levels)):
            ib = members[b]
            sdm = trees[a].sparse_distance_matrix(
                trees[b], bound[a] + bound[b], output_type="ndarray"
            )
            if sdm.size:
                chunks.append(np.stack([ia[sdm["i"]], ib[sdm["j"]]], 1).astype(np.int64))
    if not chunks:
        return np.zeros((0, 2), dtype=np.int64)
    P = np.sort(np.concatenate(chunks), axis=1)
    d = np.linalg.norm(C[P[:, 0]] - C[P[:, 1]], axis=1)
    return P[d <= R[P[:, 0]] + R[P[:, 1]]]


def _interval(d: FloatArray, p: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Where a triangle with plane distances d and line coordinates p meets the plane."""
    lo = np.full(d.shape[0], np.inf)
    hi = np.full(d.shape[0], -np.inf)
    for a, b in ((0, 1), (1, 2), (2, 0)):
        da, db = d[:, a], d[:, b]
        cross = da * db < 0
        with np.errstate(divide="ignore", invalid="ignore"):
            x = p[:, a] + (p[:, b] - p[:, a]) * (da / np.where(cross, da - db, 1.0))
        lo = np.where(cross, np.minimum(lo, x), lo)
        hi = np.where(cross, np.maximum(hi, x), hi)
        on = da == 0
        lo = np.where(on, np.minimum(lo, p[:, a]), lo)
        hi = np.where(on, np.maximum(hi, p[:, a]), hi)
    return lo, hi


def _orient2d(a: FloatArray, b: FloatArray, c: FloatArray) -> FloatArray:
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def _coplanar_hits(P: FloatArray, Q: FloatArray, n: FloatArray) -> np.ndarray:
    """2-D triangle-triangle overlap test (closed triangles) in a common plane."""
    ax = np.argmax(np.abs(n), axis=1)
    keep = np.array([[1, 2], [0, 2], [0, 1]])[ax]  # drop the dominant axis
    r = np.arange(P.shape[0])[:, None]
    p = np.stack([P[:, i][r, keep] for i in range(3)], 1)
    q = np.stack([Q[:, i][r, keep] for i in range(3)], 1)
    hit = np.zeros(P.shape[0], dtype=bool)
    for i in range(3):
        a, b = p[:, i], p[:, (i + 1) % 3]
        for j in range(3):
            c, d = q[:, j], q[:, (j + 1) % 3]
            o1, o2 = _orient2d(a, b, c), _orient2d(a, b, d)
            o3, o4 = _orient2d(c, d, a), _orient2d(c, d, b)
            box = (
                (np.maximum(a, b) >= np.minimum(c, d)) & (np.maximum(c, d) >= np.minimum(a, b))
            ).all(1)
            hit |= (o1 * o2 <= 0) & (o3 * o4 <= 0) & box
    for s, t in ((p, q), (q, p)):
        for i in range(3):
            x = s[:, i]
            w = np.stack([_orient2d(t[:, k], t[:, (k + 1) % 3], x) for k in range(3)], 1)
            hit |= (w >= 0).all(1) | (w <= 0).all(1)
    return hit


def _tri_tri_intersect(P: FloatArray, Q: FloatArray) -> np.ndarray:
    """Vectorised test whether closed triangles P[i] and Q[i] (k, 3, 3) intersect.

    Moller's interval test: each triangle must straddle the other's plane, and
    the two segments in which they cut the common line must overlap.
    """
    n1 = unit_vectors(np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]))
    n2 = unit_vectors(np.cross(Q[:, 1] - Q[:, 0], Q[:, 2] - Q[:, 0]))
    span = np.maximum(np.ptp(P, axis=1).max(1), np.ptp(Q, axis=1).max(1))
    eps = 1e-12 * span[:, None]
    dQ = np.einsum("kid,kd->ki", Q - P[:, :1], n1)
    dP = np.einsum("kid,kd->ki", P - Q[:, :1], n2)
    dQ = np.where(np.abs(dQ) <= eps, 0.0, dQ)
    dP = np.where(np.abs(dP) <= eps, 0.0, dP)
    apart = ((dQ > 0).all(1) | (dQ < 0).all(1)) | ((dP > 0).all(1) | (dP < 0).all(1))
    coplanar = (dQ == 0).all(1) & ~apart
    hit = np.zeros(P.shape[0], dtype=bool)
    gen = np.flatnonzero(~apart & ~coplanar)
    if gen.size:
        D = unit_vectors(np.cross(n1[gen], n2[gen]))
        pP = np.einsum("kid,kd->ki", P[gen], D)
        pQ = np.einsum("kid,kd->ki", Q[gen], D)
        lo1, hi1 = _interval(dP[gen], pP)
        lo2, hi2 = _interval(dQ[gen], pQ)
        tol = 1e-12 * span[gen]
        hit[gen] = np.maximum(lo1, lo2) <= np.minimum(hi1, hi2) + tol
    cop = np.flatnonzero(coplanar)
    if cop.size:
        hit[cop] = _coplanar_hits(P[cop], Q[cop], n1[cop])
    return hit


def _self_intersections(V: FloatArray, F: IndexArray, chunk: int = 200_000) -> IndexArray:
    m = F.shape[0]
    good = np.ones(m, dtype=bool)
    good[_zero_area_faces(V, F)] = False
    P = V[F]
    C = P.mean(axis=1)
    R = np.linalg.norm(P - C[:, None], axis=2).max(1)
    ids = np.flatnonzero(good)
    pairs = ids[_candidate_pairs(C[ids], R[ids])] if ids.size else np.zeros((0, 2), np.int64)
    found = []
    for s in range(0, pairs.shape[0], chunk):
        pr = pairs[s : s + chunk]
        A, B = F[pr[:, 0]], F[pr[:, 1]]
        share = (A[:, :, None] == B[:, None, :]).any(axis=(1, 2))
        pr = pr[~share]
        if pr.size:
            found.append(pr[_tri_tri_intersect(P[pr[:, 0]], P[pr[:, 1]])])
    if not found:
        return np.zeros((0, 2), dtype=np.int64)
    out = np.concatenate(found)
    out = out[np.lexsort((out[:, 1], out[:, 0]))]
    return np.ascontiguousarray(out, dtype=np.int64)


@mesh_function
def self_intersections(V: ArrayLike, F: ArrayLike) -> IndexArray:
    r"""Pairs of faces that share no vertex but intersect.

    .. math::

        \{ (f, g) : f < g,\ f \cap g = \emptyset \text{ combinatorially},\
        T_f \cap T_g \ne \emptyset \text{ in } \mathbb{R}^3 \}

    with :math:`T_f` the closed triangle of face :math:`f`.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.

    Returns
    -------
    pairs : (k, 2) numpy.ndarray of int64
        ``pairs[:, 0] < pairs[:, 1]``, sorted lexicographically; empty when no
        two vertex-disjoint faces meet. Touching (a vertex on another face,
        edges crossing) counts, up to a relative tolerance of ``1e-12`` of the
        triangles' size.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.

    See Also
    --------
    is_embedded : Adds the vertex-star test of :func:`check_immersion`.

    Notes
    -----
    Faces sharing a vertex are not tested here: they can only overlap inside
    a vertex star, which :func:`check_immersion` tests exactly. Zero-area faces
    are skipped (they have no plane; :func:`check_immersion` reports them).

    Candidates are pairs whose bounding spheres (about the centroid) overlap,
    found with ``scipy.spatial.cKDTree``: faces are binned by radius in powers
    of two of the median, and each pair of bins is searched with one fixed
    radius query, so a few huge triangles do not make the search quadratic. Each candidate is
    then tested exactly (up to rounding) with Moller's interval test, or a
    2-D edge/containment test for coplanar pairs, vectorised in chunks. Cost:
    ``O(m log m)`` for the search plus ``O(1)`` per candidate pair, of which
    there are ``O(m)`` when the triangles have comparable sizes.

    Thesis: Def. 3.3.1 (an embedding has no self-intersection).

    References
    ----------
    .. [1] T. Moller. A fast triangle-triangle intersection test. Journal of
           Graphics Tools 2(2), 25-30, 1997.

    Examples
    --------
    Two triangles crossing like links of a chain:

    >>> V = [[0, 0, 0], [2, 0, 0], [1, 2, 0], [1, 1, -1], [1, 1, 1], [1, 3, 0]]
    >>> self_intersections(V, [[0, 1, 2], [3, 4, 5]]).tolist()
    [[0, 1]]
    """
    Vv, Ff = as_mesh(V, F)
    return _self_intersections(unit_frame(Vv, Ff, center=True)[0], Ff)


@mesh_function
def is_embedded(V: ArrayLike, F: ArrayLike, *, angle_tol: float = 1e-8) -> bool:
    r"""Whether the surface is embedded: immersed and free of self-intersections.

    .. math::

        \text{immersed} \;\wedge\;
        T_f \cap T_g = \emptyset \ \text{for all faces } f, g
        \text{ sharing no vertex}

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    angle_tol : float
        Passed to :func:`check_immersion`.

    Returns
    -------
    bool
        ``True`` when no two faces meet except in their shared edges and
        vertices, and no face has zero area.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.

    See Also
    --------
    self_intersections : Lists the offending pairs.
    check_immersion : Names a local problem.

    Notes
    -----
    Thesis: Def. 3.3.1.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> is_embedded(*ddg.icosphere(subdivisions=1))
    True
    """
    tol = as_nonnegative(angle_tol, "angle_tol")
    Vv, Ff = as_mesh(V, F)
    Vu = unit_frame(Vv, Ff, center=True)[0]
    try:
        _immersion_problem(Vu, Ff, Vv.shape[0], tol)
    except DegenerateError:
        return False
    return _self_intersections(Vu, Ff).shape[0] == 0
