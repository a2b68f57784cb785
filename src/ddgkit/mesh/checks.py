"""Combinatorial checks: manifold and orientation (SCOPE S3).

Each property comes as a pair: ``check_*`` raises an error that names the
first offending element (for code that needs the property), and ``is_*``
returns a bool (for code that wants to branch). These checks need only ``F``;
the geometric ones (immersion, embedding) live in
:mod:`ddgkit.geometry.embedding`.

Definitions (thesis Ch. 3 introduction):

* **manifold**: every face has three distinct vertices, every edge lies in one
  or two faces, and the faces around every vertex form a single fan (a disk or
  a half-disk), i.e. there is no "bowtie" vertex;
* **oriented**: no directed edge ``(i, j)`` is used by two faces, so the two
  faces of an interior edge traverse it in opposite directions;
* **orientable**: some choice of face flips makes the mesh oriented.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import breadth_first_order, connected_components

from .._typing import ArrayLike, IndexArray
from .._validate import as_count, as_faces
from ..errors import NonManifoldError
from .edges import EdgeTopology, _pair_base, edge_topology_unchecked
from .halfedge import _raise_repeated_vertex, _repeated_vertex_face

__all__ = [
    "Orientation",
    "check_manifold",
    "is_manifold",
    "is_oriented",
    "is_orientable",
    "orient",
]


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
    _manifold_problem(Ff, n, edge_topology_unchecked(Ff, n))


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
    t = edge_topology_unchecked(Ff, n)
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
    t = edge_topology_unchecked(Ff, n)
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
