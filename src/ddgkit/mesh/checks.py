"""Manifold, orientation, immersion and embedding checks (SCOPE S3, S5).

Each property comes as a pair: ``check_*`` raises an error that names the
first offending element (for code that needs the property), and ``is_*``
returns a bool (for code that wants to branch). The combinatorial checks need
only ``F``; the geometric ones need ``V`` too.

Definitions (thesis Ch. 3 introduction, Sec. 3.3 and Def. 3.3.1):

* **manifold**: every face has three distinct vertices, every edge lies in one
  or two faces, and the faces around every vertex form a single fan (a disk or
  a half-disk), i.e. there is no "bowtie" vertex;
* **oriented**: no directed edge ``(i, j)`` is used by two faces, so the two
  faces of an interior edge traverse it in opposite directions;
* **orientable**: some choice of face flips makes the mesh oriented;
* **immersed**: no face has zero area and every vertex star is embedded (the
  faces around a vertex meet only in their shared edges and vertex);
* **embedded**: immersed, and no two faces that share no vertex intersect.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order, connected_components
from scipy.spatial import cKDTree

from .._frame import unit_frame
from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_count, as_faces, as_mesh, as_nonnegative
from ..errors import DegenerateError, NonManifoldError
from .edges import EdgeTopology, _edge_topology, _pair_base
from .halfedge import _raise_repeated_vertex, _repeated_vertex_face

__all__ = [
    "Orientation",
    "check_manifold",
    "is_manifold",
    "is_oriented",
    "is_orientable",
    "orient",
    "check_immersion",
    "is_immersed",
    "self_intersections",
    "is_embedded",
]

#: a face is degenerate when twice its area is at most this times the sum of
#: its squared side lengths (a few hundred ulps of the cross product)
_AREA_RTOL = 1e-14


class Orientation(NamedTuple):
    """Result of :func:`orient`.

    Examples
    --------
    >>> F, flipped = orient([[0, 1, 2], [0, 3, 2]], n_vertices=4)
    >>> flipped.tolist()
    [1]
    """

    F: IndexArray
    """(m, 3) the faces, consistently oriented (flipped rows have corners 1 and 2 swapped)."""
    flipped: IndexArray
    """(k,) sorted indices of the faces that were flipped."""


# ---------------------------------------------------------------------------
# combinatorial helpers (inputs validated)


def _edge_groups(t: EdgeTopology) -> tuple[IndexArray, IndexArray]:
    """Half-edges sorted by edge, and the offset of each edge's group."""
    order = np.argsort(t.FE.ravel(), kind="stable")
    starts = np.zeros(t.E.shape[0] + 1, dtype=np.int64)
    np.cumsum(t.edge_face_count, out=starts[1:])
    return order.astype(np.int64), starts


def _interior_pairs(F: IndexArray, t: EdgeTopology) -> tuple[IndexArray, IndexArray, IndexArray]:
    """The two half-edges of every edge with exactly two faces, and the edge."""
    order, starts = _edge_groups(t)
    inner = np.flatnonzero(t.edge_face_count == 2)
    return order[starts[inner]], order[starts[inner] + 1], inner


def _same_direction(F: IndexArray, h1: IndexArray, h2: IndexArray) -> np.ndarray:
    tail = np.roll(F, -1, axis=1).ravel()
    return tail[h1] == tail[h2]


def _nonmanifold_edge(t: EdgeTopology) -> int:
    big = np.flatnonzero(t.edge_face_count > 2)
    return int(big[0]) if big.size else -1


def _raise_nonmanifold_edge(F: IndexArray, t: EdgeTopology, e: int) -> None:
    faces = np.flatnonzero((t.FE == e).any(axis=1)).tolist()
    raise NonManifoldError(
        f"edge {e} {t.E[e].tolist()} is shared by {int(t.edge_face_count[e])} faces {faces}; "
        "a manifold edge lies in one or two faces",
        edge=e,
    )


def _bowtie_vertices(F: IndexArray, n: int, t: EdgeTopology) -> IndexArray:
    """Vertices whose incident faces form more than one edge-connected fan."""
    m = F.shape[0]
    if m == 0:
        return np.zeros(0, dtype=np.int64)
    h1, h2, _ = _interior_pairs(F, t)
    k1, k2 = h1 % 3, h2 % 3
    b1, b2 = h1 - k1, h2 - k2
    # corner 3f + j sits at vertex F[f, j]; half-edge 3f + k joins corners
    # 3f + (k+1)%3 (its tail) and 3f + (k+2)%3 (its head)
    t1, s1 = b1 + (k1 + 1) % 3, b1 + (k1 + 2) % 3
    t2, s2 = b2 + (k2 + 1) % 3, b2 + (k2 + 2) % 3
    same = _same_direction(F, h1, h2)
    a_from = np.concatenate([t1, s1])
    a_to = np.concatenate([np.where(same, t2, s2), np.where(same, s2, t2)])
    G = sp.coo_array(
        (np.ones(a_from.size, dtype=np.int8), (a_from, a_to)), shape=(3 * m, 3 * m)
    ).tocsr()
    _, fan = connected_components(G, directed=False)
    corner_vertex = F.ravel()
    pairs = np.unique(corner_vertex * np.int64(3 * m) + fan)
    fans_per_vertex = np.bincount(pairs // (3 * m))  # unused vertices have no fan
    return np.flatnonzero(fans_per_vertex > 1).astype(np.int64)


def _manifold_problem(F: IndexArray, n: int, t: EdgeTopology) -> None:
    f = _repeated_vertex_face(F)
    if f >= 0:
        _raise_repeated_vertex(F, f)
    e = _nonmanifold_edge(t)
    if e >= 0:
        _raise_nonmanifold_edge(F, t, e)
    bow = _bowtie_vertices(F, n, t)
    if bow.size:
        v = int(bow[0])
        faces = np.flatnonzero((F == v).any(axis=1)).tolist()
        raise NonManifoldError(
            f"vertex {v} is non-manifold (a bowtie): its faces {faces} form more than "
            "one fan, so its neighbourhood is not a disk or half-disk",
            vertex=v,
        )


def _orientation_flips(F: IndexArray, t: EdgeTopology) -> tuple[IndexArray, int, int]:
    """Face flips that orient each edge-connected piece, with the fewest flips.

    Returns ``(flip, bad_edge, bad_face)``; ``bad_edge >= 0`` when the piece
    containing it is not orientable.
    """
    m = F.shape[0]
    if m == 0:
        return np.zeros(0, dtype=bool), -1, -1
    h1, h2, inner = _interior_pairs(F, t)
    f1, f2 = h1 // 3, h2 // 3
    parity = _same_direction(F, h1, h2).astype(np.int64)  # 1: one of them must flip
    # dual graph plus a super-root (node m) tied to one face per piece, so a
    # single breadth-first search spans every piece
    D = sp.coo_array(
        (np.ones(f1.size, dtype=np.int8), (f1, f2)), shape=(m, m)
    ).tocsr()
    n_comp, comp = connected_components(D, directed=False)
    reps = np.full(n_comp, m, dtype=np.int64)
    np.minimum.at(reps, comp, np.arange(m, dtype=np.int64))
    rows = np.concatenate([f1, np.full(n_comp, m, dtype=np.int64)])
    cols = np.concatenate([f2, reps])
    G = sp.coo_array(
        (np.ones(rows.size, dtype=np.int8), (rows, cols)), shape=(m + 1, m + 1)
    ).tocsr()
    _, pred = breadth_first_order(G, m, directed=False, return_predecessors=True)
    pred = pred[:m].astype(np.int64)
    # parity of each tree edge (pred[f], f), looked up among the dual edges
    lo, hi = np.minimum(f1, f2), np.maximum(f1, f2)
    key = lo * np.int64(m + 1) + hi
    o = np.argsort(key)
    key, par_sorted = key[o], parity[o]
    tree = pred < m
    fs = np.flatnonzero(tree)
    q = np.minimum(pred[fs], fs) * np.int64(m + 1) + np.maximum(pred[fs], fs)
    edge_par = np.zeros(m, dtype=np.int64)
    edge_par[fs] = par_sorted[np.searchsorted(key, q)]
    # xor of the parities along the tree path to the root, by pointer jumping
    idx = np.arange(m, dtype=np.int64)
    anc = np.where(tree, pred, idx)
    acc = edge_par
    while True:
        nxt = anc[anc]
        if np.array_equal(nxt, anc):
            break
        acc = acc ^ acc[anc]
        anc = nxt
    flip = acc.astype(bool)
    bad = np.flatnonzero((flip[f1] ^ flip[f2]) != parity.astype(bool))
    if bad.size:
        j = int(bad[0])
        return flip, int(inner[j]), int(f1[j])
    # per piece, flip whichever side is smaller (ties keep the lowest face)
    n_flip = np.bincount(comp, weights=flip, minlength=n_comp)
    size = np.bincount(comp, minlength=n_comp)
    invert = (2 * n_flip > size) | ((2 * n_flip == size) & flip[reps])
    return flip ^ invert[comp], -1, -1


# ---------------------------------------------------------------------------
# manifold


def check_manifold(F: ArrayLike, *, n_vertices: int) -> None:
    r"""Raise unless the mesh is a combinatorial 2-manifold (with or without boundary).

    The mesh is a manifold if every face has three distinct vertices, every
    edge lies in one or two faces,

    .. math:: 1 \le |\{ f : e \subset f \}| \le 2 \quad \text{for every edge } e,

    and the faces around every vertex form a single fan (a closed fan, i.e. a
    disk, at an interior vertex; an open fan, a half-disk, at a boundary one).

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``. Vertices no face uses are allowed.

    Returns
    -------
    None
        When the mesh is a manifold.

    Raises
    ------
    MeshError
        If ``F`` is malformed.
    NonManifoldError
        Naming the first offender, checked in this order: a face that uses a
        vertex twice (``.face``, ``.vertex``); an edge in three or more faces
        (``.edge``, with its vertices and faces in the message); a vertex whose
        faces form two or more fans (``.vertex``).

    See Also
    --------
    is_manifold : The same test as a bool.
    halfedges : Needs manifold edges (bowtie vertices are allowed there).

    Notes
    -----
    Orientation is not required (a Moebius strip is a manifold); see
    :func:`is_oriented`. Two faces are in the same fan of a vertex when a chain
    of faces joins them, consecutive ones sharing an edge at that vertex; fans
    are found for all vertices at once as connected components of the graph of
    face corners.

    Thesis: Ch. 3 introduction, "discrete manifold": each edge is incident to one or two
    faces and the faces incident to each vertex form a closed or open fan.

    References
    ----------
    .. [1] M. Botsch, L. Kobbelt, M. Pauly, P. Alliez, B. Levy. Polygon Mesh
           Processing, Ch. 1 (surface topology). AK Peters, 2010.

    Examples
    --------
    Two triangles that touch only at vertex 0 form a bowtie:

    >>> check_manifold([[0, 1, 2], [0, 2, 3]], n_vertices=4)
    >>> check_manifold([[0, 1, 2], [0, 3, 4]], n_vertices=5)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ddgkit.errors.NonManifoldError: vertex 0 is non-manifold (a bowtie): its faces [0, 1] ...
    """
    n = as_count(n_vertices, "n_vertices")
    Ff = as_faces(F, n)
    _manifold_problem(Ff, n, _edge_topology(Ff, n))


def is_manifold(F: ArrayLike, *, n_vertices: int) -> bool:
    r"""Whether the mesh is a combinatorial 2-manifold (see :func:`check_manifold`).

    .. math::

        \text{every edge in 1 or 2 faces} \;\wedge\;
        \text{every vertex star a single fan}

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    bool
        ``True`` when :func:`check_manifold` would not raise.

    Raises
    ------
    MeshError
        If ``F`` is malformed (bad shape or index), which is not a
        manifoldness question.

    See Also
    --------
    check_manifold : Names the offending face, edge or vertex.

    Examples
    --------
    Three triangles on one edge:

    >>> is_manifold([[0, 1, 2], [1, 0, 3], [0, 1, 4]], n_vertices=5)
    False
    """
    try:
        check_manifold(F, n_vertices=n_vertices)
    except NonManifoldError:
        return False
    return True


# ---------------------------------------------------------------------------
# orientation


def is_oriented(F: ArrayLike, *, n_vertices: int) -> bool:
    r"""Whether the faces are consistently oriented.

    No directed edge is used twice:

    .. math::

        (F_{f,k+1}, F_{f,k+2}) \ne (F_{g,l+1}, F_{g,l+2})
        \quad \text{for all } (f, k) \ne (g, l),

    so the two faces of every interior edge traverse it in opposite
    directions, as in geometry-central's oriented surface meshes.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    bool
        ``True`` if consistently oriented. An edge in three or more faces makes
        this ``False`` (two of them must share a direction).

    Raises
    ------
    MeshError
        If ``F`` is malformed.

    See Also
    --------
    orient : Flips faces to make a mesh oriented.
    is_orientable : Whether that is possible.

    Examples
    --------
    >>> is_oriented([[0, 1, 2], [0, 2, 3]], n_vertices=4)
    True
    >>> is_oriented([[0, 1, 2], [0, 3, 2]], n_vertices=4)
    False
    """
    n = as_count(n_vertices, "n_vertices")
    Ff = as_faces(F, n)
    tail = np.roll(Ff, -1, axis=1).ravel()
    head = np.roll(Ff, -2, axis=1).ravel()
    key = np.sort(tail * _pair_base(Ff) + head)
    return not bool(np.any(key[1:] == key[:-1]))


def is_orientable(F: ArrayLike, *, n_vertices: int) -> bool:
    r"""Whether some choice of face flips makes the mesh consistently oriented.

    With :math:`s_f \in \{0, 1\}` meaning "flip face :math:`f`", the mesh is
    orientable if, for every interior edge with faces :math:`f, g`,

    .. math:: s_f \oplus s_g = [f \text{ and } g \text{ traverse the edge the same way}]

    has a solution.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    bool
        ``True`` when :func:`orient` would succeed. ``False`` for a Moebius
        strip, for an edge in three or more faces, and for a face that uses a
        vertex twice.

    Raises
    ------
    MeshError
        If ``F`` is malformed.

    See Also
    --------
    orient : Finds the flips.

    Examples
    --------
    The five-vertex Moebius strip, triangles ``(i, i+1, i+2) mod 5``:

    >>> moebius = [[0, 1, 2], [1, 2, 3], [2, 3, 4], [3, 4, 0], [4, 0, 1]]
    >>> is_orientable(moebius, n_vertices=5)
    False
    """
    n = as_count(n_vertices, "n_vertices")
    Ff = as_faces(F, n)
    t = _edge_topology(Ff, n)
    if _repeated_vertex_face(Ff) >= 0 or _nonmanifold_edge(t) >= 0:
        return False
    return _orientation_flips(Ff, t)[1] < 0


def orient(F: ArrayLike, *, n_vertices: int) -> Orientation:
    r"""Consistently oriented faces, flipping as few faces as possible per piece.

    Solves :math:`s_f \oplus s_g = p_{fg}` over the dual graph (faces joined
    across interior edges, :math:`p_{fg} = 1` where both faces traverse their
    edge the same way) by a breadth-first spanning forest; flipping face
    :math:`f` swaps its corners 1 and 2.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    Orientation
        ``F`` (m, 3) int64, a new array in which every interior edge is
        traversed in opposite directions by its two faces, and ``flipped``, the
        sorted indices of the rows that changed. In each edge-connected piece
        the smaller of the two consistent classes is flipped (on a tie, the
        piece's lowest-numbered face keeps its orientation), so an
        already-oriented mesh comes back unchanged and a sphere with one
        inverted face gets exactly that face flipped.

    Raises
    ------
    MeshError
        If ``F`` is malformed.
    NonManifoldError
        If a face uses a vertex twice (``.face``), an edge lies in three or more
        faces (``.edge``), or a piece is not orientable: ``.edge`` names an edge
        whose two faces disagree whatever the flips (e.g. on a Moebius strip).

    See Also
    --------
    is_oriented, is_orientable

    Notes
    -----
    Orientation is propagated only across edges, so pieces that touch at a
    vertex are oriented independently. Which of the two orientations of a
    closed piece is "outward" is a geometric question this function does not
    answer; compare a signed volume afterwards if that matters. Cost:
    ``O(m log m)``, one breadth-first search and pointer jumping along the
    spanning forest.

    References
    ----------
    .. [1] M. Botsch, L. Kobbelt, M. Pauly, P. Alliez, B. Levy. Polygon Mesh
           Processing, Ch. 1 (orientability). AK Peters, 2010.

    Examples
    --------
    >>> res = orient([[0, 1, 2], [0, 3, 2], [0, 3, 4]], n_vertices=5)
    >>> res.flipped.tolist()
    [1]
    >>> res.F.tolist()
    [[0, 1, 2], [0, 2, 3], [0, 3, 4]]
    """
    n = as_count(n_vertices, "n_vertices")
    Ff = as_faces(F, n)
    t = _edge_topology(Ff, n)
    f = _repeated_vertex_face(Ff)
    if f >= 0:
        _raise_repeated_vertex(Ff, f)
    e = _nonmanifold_edge(t)
    if e >= 0:
        _raise_nonmanifold_edge(Ff, t, e)
    flip, bad_edge, bad_face = _orientation_flips(Ff, t)
    if bad_edge >= 0:
        raise NonManifoldError(
            f"the mesh is not orientable: no choice of face flips agrees across edge "
            f"{bad_edge} {t.E[bad_edge].tolist()} (at face {bad_face}); "
            "the piece containing it is one-sided, like a Moebius strip",
            edge=bad_edge,
            face=bad_face,
        )
    out = Ff.copy()
    idx = np.flatnonzero(flip).astype(np.int64)
    out[idx] = out[idx][:, [0, 2, 1]]
    return Orientation(out, idx)


# ---------------------------------------------------------------------------
# immersion


def _unit(x: FloatArray) -> FloatArray:
    nrm = np.linalg.norm(x, axis=-1, keepdims=True)
    return x / np.where(nrm > 0, nrm, 1.0)



def _unit_frame(V: FloatArray, F: IndexArray) -> FloatArray:
    """``V`` re-centred on the used vertices and scaled to unit size (ddgkit._frame).

    Every immersion and embedding test is invariant under translation and
    scaling, so running it in this frame gives the same answer for a mesh
    at 1e-300 or 1e300 as for a unit copy (issue 8).
    """
    return unit_frame(V, F, center=True)[0]


def _zero_area_faces(V: FloatArray, F: IndexArray) -> IndexArray:
    P = V[F]
    a = P[:, 1] - P[:, 0]
    b = P[:, 2] - P[:, 0]
    c = P[:, 2] - P[:, 1]
    twice = np.linalg.norm(np.cross(a, b), axis=1)
    scale = (a * a).sum(1) + (b * b).sum(1) + (c * c).sum(1)
    return np.flatnonzero(twice <= _AREA_RTOL * scale).astype(np.int64)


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
    order, starts = _edge_groups(t)
    cnt = t.edge_face_count
    many = np.flatnonzero(cnt >= 2)
    i, j = _pairs_within_groups(starts[many], cnt[many])
    h1, h2 = order[i], order[j]
    e = t.FE.ravel()[h1]
    a = V[t.E[e, 0]]
    b = V[t.E[e, 1]]
    c = V[F.ravel()[h1]]  # the corner opposite half-edge 3f + k is corner k
    d = V[F.ravel()[h2]]
    u = _unit(b - a)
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
    u1 = _unit(V[F[f1, (k1 + 1) % 3]] - p)
    u2 = _unit(V[F[f1, (k1 + 2) % 3]] - p)
    w1 = _unit(V[F[f2, (k2 + 1) % 3]] - p)
    w2 = _unit(V[F[f2, (k2 + 2) % 3]] - p)
    nA = _unit(np.cross(u1, u2))
    nB = _unit(np.cross(w1, w2))

    def inside(s: FloatArray, a: FloatArray, b: FloatArray, n: FloatArray) -> FloatArray:
        # smallest signed sine from the sector's sides to s: > 0 strictly inside
        return np.minimum(
            (np.cross(a, s) * n).sum(1), (np.cross(s, b) * n).sum(1)
        )

    cr = np.cross(nA, nB)
    sin_t = np.linalg.norm(cr, axis=1)
    coplanar = sin_t <= angle_tol
    L = _unit(cr)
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
        for s in (W1, W2, _unit(W1 + W2)):
            h |= inside(s, U1, U2, NA) > angle_tol
        for s in (U1, U2, _unit(U1 + U2)):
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
    t = _edge_topology(F, n)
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

    * zero area: twice the area is at most ``1e-14`` times the sum of the
      squared side lengths (scale-free);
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
    _immersion_problem(_unit_frame(Vv, Ff), Ff, Vv.shape[0], tol)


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
    n1 = _unit(np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]))
    n2 = _unit(np.cross(Q[:, 1] - Q[:, 0], Q[:, 2] - Q[:, 0]))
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
        D = _unit(np.cross(n1[gen], n2[gen]))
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
    2-D edge/containment test for coplanar pairs, vectorised in chunks. A
    100k-face scan takes about a second.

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
    return _self_intersections(_unit_frame(Vv, Ff), Ff)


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
    Vu = _unit_frame(Vv, Ff)
    try:
        _immersion_problem(Vu, Ff, Vv.shape[0], tol)
    except DegenerateError:
        return False
    return _self_intersections(Vu, Ff).shape[0] == 0
