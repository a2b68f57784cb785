"""Half-edge connectivity and the traversals built on it (SCOPE S2, S3).

Half-edges are numbered from the face array alone, with no search:

* half-edge ``h = 3 f + k`` is the half-edge of face ``f`` *opposite corner k*;
  it runs from ``F[f, k+1]`` to ``F[f, k+2]`` (indices mod 3), so column ``k``
  of any per-face edge array (:func:`ddgkit.face_edges`, edge lengths,
  cotangents) and half-edge ``3 f + k`` refer to the same side of the triangle;
* ``vertex[h]`` is the *tail* (origin) of ``h``, the vertex it points from,
  as in the thesis (Sec. 1.3.2) and geometry-central; its head is
  ``vertex[next[h]]``;
* ``next[h] = 3 f + (k+1) % 3`` and ``prev[h] = 3 f + (k+2) % 3`` circulate
  around the face in the order ``F`` lists its corners (counter-clockwise seen
  from the side the face normal points to);
* ``edge[h]`` indexes :func:`ddgkit.edges`, the single global edge numbering;
* ``twin[h]`` is the half-edge of the neighbouring face running the other way,
  or ``-1`` on a boundary edge.

:func:`halfedges` runs a compiled ``O(m + n)`` build (half-edges bucketed by
their lower endpoint, no edge table); the boundary-loop and vertex-ring
walks use a few passes of pointer jumping, ``O(m log m)``, with no Python
loop over faces or vertices.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from .._typing import ArrayLike, BoolArray, IndexArray
from .._validate import as_count, as_faces
from ..errors import NonManifoldError
from .edges import _pair_base, edge_topology_unchecked

__all__ = [
    "Halfedges",
    "VertexRings",
    "halfedges",
    "vertex_neighbors",
    "vertex_faces",
    "vertex_face_rings",
    "boundary_loops",
]


@dataclass(frozen=True, eq=False)
class Halfedges:
    """Half-edge connectivity of a triangle mesh (see :func:`halfedges`).

    All arrays have length ``h = 3 m`` and are read-only. Half-edge
    ``h = 3 f + k`` lies in face ``f``, opposite corner ``k``.

    See Also
    --------
    halfedges : Builds it from ``F``.

    Examples
    --------
    Walk once around face 0 and across to the neighbouring face:

    >>> he = halfedges([[0, 1, 2], [0, 2, 3]], n_vertices=4)
    >>> h = 1                                   # 2 -> 0 in face 0
    >>> int(he.vertex[h]), int(he.head[h]), int(he.face[he.twin[h]])
    (2, 0, 1)
    >>> int(he.next[he.next[he.next[h]]]) == h
    True
    """

    twin: IndexArray
    """(h,) the opposite half-edge across the same edge, ``-1`` on the boundary."""
    next: IndexArray
    """(h,) the next half-edge around the same face, ``3 f + (k+1) % 3``."""
    prev: IndexArray
    """(h,) the previous half-edge around the same face, ``3 f + (k+2) % 3``."""
    vertex: IndexArray
    """(h,) the tail (origin) vertex, ``F[f, (k+1) % 3]``; the head is ``vertex[next]``."""
    edge: IndexArray
    """(h,) the undirected edge, a row index of :func:`ddgkit.edges`."""
    face: IndexArray
    """(h,) the face the half-edge belongs to, ``h // 3``."""
    n_vertices: int
    """Number of vertices ``n`` (including any that no face uses)."""
    n_edges: int
    """Number of undirected edges ``e``."""

    def __repr__(self) -> str:
        """Summarise the sizes instead of printing every array."""
        b = int((self.twin < 0).sum())
        return (
            f"Halfedges(h={self.twin.shape[0]}, n_vertices={self.n_vertices}, "
            f"n_edges={self.n_edges}, boundary_halfedges={b})"
        )

    @property
    def head(self) -> IndexArray:
        """(h,) the head (tip) vertex of each half-edge, ``vertex[next]``."""
        return self.vertex[self.next]

    @property
    def is_boundary(self) -> BoolArray:
        """(h,) bool, ``True`` where the half-edge has no twin."""
        return self.twin < 0


class VertexRings(NamedTuple):
    """A ragged per-vertex list in CSR layout.

    The list of vertex ``i`` is ``indices[indptr[i]:indptr[i + 1]]``.

    See Also
    --------
    vertex_neighbors, vertex_face_rings

    Examples
    --------
    >>> r = vertex_neighbors([[0, 1, 2]], n_vertices=3)
    >>> r.indices[r.indptr[1]:r.indptr[2]].tolist()
    [2, 0]
    """

    indptr: IndexArray
    """(n + 1,) offsets into ``indices``; ``indptr[0] == 0``."""
    indices: IndexArray
    """(nnz,) the concatenated lists, vertex 0's first."""


# ---------------------------------------------------------------------------
# internal kernels (inputs already validated)


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=np.int64)
    a.setflags(write=False)
    return a


def _repeated_vertex_face(F: IndexArray) -> int:
    bad = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 2] == F[:, 0])
    return int(np.flatnonzero(bad)[0]) if bad.any() else -1


def _raise_repeated_vertex(F: IndexArray, f: int) -> None:
    a, b, c = (int(x) for x in F[f])
    v = a if a in (b, c) else b
    raise NonManifoldError(
        f"face {f} {F[f].tolist()} uses vertex {v} twice, so it is not a triangle",
        face=f,
        vertex=v,
    )


def _halfedges(F: IndexArray, n: int) -> Halfedges:
    """Build :class:`Halfedges`; raises on non-manifold or mis-oriented edges.

    One compiled pass, O(m + n); where it declines (a problem to name, or keys
    beyond 32 bits) the edge table finds and reports the problem.
    """
    from .._kernels import topology

    fast = topology.halfedges(F, n)
    if fast is not None:
        *arrays, n_edges = fast
        for a in arrays:
            a.setflags(write=False)
        twin, nxt, prv, tail, edge, face = arrays
        return Halfedges(twin, nxt, prv, tail, edge, face, n_vertices=n, n_edges=n_edges)
    t = edge_topology_unchecked(F, n)
    f_rep = _repeated_vertex_face(F)
    if f_rep >= 0:
        _raise_repeated_vertex(F, f_rep)

    nxt, prv, tail, face = topology.halfedge_arrays(np.ascontiguousarray(F, dtype=np.int64))
    edge = t.FE.ravel()
    count = t.edge_face_count
    big = np.flatnonzero(count > 2)
    if big.size:
        e = int(big[0])
        faces = np.flatnonzero((t.FE == e).any(axis=1)).tolist()
        raise NonManifoldError(
            f"edge {e} {t.E[e].tolist()} is shared by {int(count[e])} faces {faces}; "
            "half-edges need at most two faces per edge",
            edge=e,
        )
    twin, ok = topology.twins(edge, tail, count)  # compiled pairing
    if not ok:  # a mis-oriented edge: found and reported by the sort below
        twin = np.full(3 * F.shape[0], -1, dtype=np.int64)
        order = np.argsort(edge, kind="stable")
        starts = np.concatenate([[0], np.cumsum(count)[:-1]]) if count.size else count
        inner = np.flatnonzero(count == 2)
        h1 = order[starts[inner]]
        h2 = order[starts[inner] + 1]
        same = tail[h1] == tail[h2]
    if not ok and same.any():
        i = int(np.flatnonzero(same)[0])
        e = int(inner[i])
        raise NonManifoldError(
            f"edge {e} {t.E[e].tolist()} is traversed in the same direction by faces "
            f"{int(h1[i] // 3)} and {int(h2[i] // 3)}: the faces are not consistently "
            "oriented (ddgkit.orient repairs this)",
            edge=e,
        )
    if not ok:
        twin[h1] = h2
        twin[h2] = h1
    return Halfedges(
        twin=_readonly(twin),
        next=_readonly(nxt),
        prev=_readonly(prv),
        vertex=_readonly(tail),
        edge=_readonly(edge),
        face=_readonly(face),
        n_vertices=n,
        n_edges=int(t.E.shape[0]),
    )


def _list_rank(pred: IndexArray) -> IndexArray:
    """Distance of each node to the root of its chain (``pred == -1`` at roots).

    Pointer jumping: ``O(N log L)`` for chains of length at most ``L``.
    """
    N = pred.shape[0]
    idx = np.arange(N, dtype=np.int64)
    anc = np.where(pred >= 0, pred, idx)
    dist = (pred >= 0).astype(np.int64)
    while True:
        nxt = anc[anc]
        if np.array_equal(nxt, anc):
            return dist
        dist = dist + dist[anc]
        anc = nxt


def _cycle_starts(succ: IndexArray, key: IndexArray) -> tuple[IndexArray, IndexArray]:
    """Label the paths and cycles of a partial permutation and pick a start in each.

    ``succ[i]`` is the successor of node ``i`` or ``-1``. Returns
    ``(label, pred_cut)``: a component label per node and a predecessor array in
    which each component is a single chain starting at its root. A chain's root
    is its node without a predecessor; a cycle is cut before its node of least
    ``key``.
    """
    N = succ.shape[0]
    if N == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    ok = succ >= 0
    src = np.flatnonzero(ok)
    G = sp.coo_array((np.ones(src.size, dtype=np.int8), (src, succ[ok])), shape=(N, N)).tocsr()
    _, label = connected_components(G, directed=True, connection="weak")
    label = label.astype(np.int64)
    pred = np.full(N, -1, dtype=np.int64)
    pred[succ[ok]] = src
    # a component with a node lacking a predecessor is a chain; cut the rest
    has_root = np.zeros(label.max() + 1, dtype=bool)
    has_root[label[pred < 0]] = True
    cyc = ~has_root[label]
    if cyc.any():
        nodes = np.flatnonzero(cyc)
        o = np.lexsort((key[nodes], label[nodes]))
        nodes = nodes[o]
        first = np.concatenate([[True], label[nodes][1:] != label[nodes][:-1]])
        pred[nodes[first]] = -1
    return label, pred


def _ordered_outgoing(he: Halfedges) -> tuple[IndexArray, IndexArray, IndexArray]:
    """Outgoing half-edges of every vertex, counter-clockwise, fan after fan.

    Returns ``(order, fan_start, rank)``: ``order`` lists half-edges sorted by
    tail vertex, then fan, then position in the fan; ``fan_start[h]`` is the
    first half-edge of the fan of ``h`` and ``rank[h]`` its position there.
    """
    twin, prev = he.twin, he.prev
    # the next outgoing half-edge counter-clockwise about the tail
    succ = np.where(twin[prev] >= 0, twin[prev], -1)
    N = succ.shape[0]
    label, pred = _cycle_starts(succ, np.arange(N, dtype=np.int64))
    rank = _list_rank(pred)
    start_of = np.zeros(label.max() + 1 if N else 0, dtype=np.int64)
    roots = np.flatnonzero(pred < 0)
    start_of[label[roots]] = roots
    fan_start = start_of[label]
    order = np.lexsort((rank, fan_start, he.vertex))
    return order, fan_start, rank


def _sorted_neighbors(F: IndexArray, n: int) -> VertexRings:
    """Neighbours sorted by index (the fallback when no rotation order exists)."""
    tail = np.roll(F, -1, axis=1).ravel()
    head = np.roll(F, -2, axis=1).ravel()
    a = np.concatenate([tail, head])
    b = np.concatenate([head, tail])
    keep = a != b
    base = _pair_base(F)  # max(F) + 1: no int64 overflow however large n is
    key = np.unique(a[keep] * base + b[keep])
    rows = key // base
    indptr = np.concatenate([[0], np.cumsum(np.bincount(rows, minlength=n))]).astype(np.int64)
    return VertexRings(indptr, (key % base).astype(np.int64))


def _ccw_neighbors(he: Halfedges) -> VertexRings:
    order, fan_start, rank = _ordered_outgoing(he)
    heads = he.vertex[he.next]
    # a fan that is a chain (a boundary vertex) ends at a half-edge whose
    # predecessor-in-face is a boundary half-edge; its tail closes the list
    last = np.flatnonzero(he.twin[he.prev] < 0)
    vert = np.concatenate([he.vertex[order], he.vertex[last]])
    fan = np.concatenate([fan_start[order], fan_start[last]])
    pos = np.concatenate([rank[order], rank[last] + 1])
    nbr = np.concatenate([heads[order], he.vertex[he.prev[last]]])
    o = np.lexsort((pos, fan, vert))
    counts = np.bincount(vert, minlength=he.n_vertices)
    indptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    return VertexRings(indptr, nbr[o].astype(np.int64))


def _boundary_loops(he: Halfedges) -> list[IndexArray]:
    b = np.flatnonzero(he.twin < 0)
    if b.size == 0:
        return []
    twin, nxt = he.twin, he.next
    # from boundary half-edge u -> w, turn clockwise about w until the outgoing
    # boundary half-edge of the same fan; vectorised over all boundary half-edges
    cur = nxt[b].copy()
    active = np.flatnonzero(twin[cur] >= 0)
    while active.size:
        cur[active] = nxt[twin[cur[active]]]
        active = active[twin[cur[active]] >= 0]
    pos = np.full(twin.shape[0], -1, dtype=np.int64)
    pos[b] = np.arange(b.size)
    succ = pos[cur]
    tails = he.vertex[b]
    key = tails * np.int64(3 * b.size + 1) + np.arange(b.size)
    label, pred = _cycle_starts(succ, key)
    rank = _list_rank(pred)
    first_vertex = np.zeros(label.max() + 1, dtype=np.int64)
    first_vertex[label[pred < 0]] = tails[pred < 0]
    o = np.lexsort((rank, label, first_vertex[label]))
    lab = label[o]
    cuts = np.flatnonzero(lab[1:] != lab[:-1]) + 1
    return [np.ascontiguousarray(x, dtype=np.int64) for x in np.split(tails[o], cuts)]


# ---------------------------------------------------------------------------
# public API


def halfedges(F: ArrayLike, *, n_vertices: int) -> Halfedges:
    r"""Half-edge connectivity (twin, next, prev, vertex, edge, face) of a triangle mesh.

    Half-edge :math:`h = 3f + k` runs along face :math:`f` opposite corner
    :math:`k`,

    .. math::

        h = 3f + k: \quad F_{f,\,k+1} \to F_{f,\,k+2}
        \qquad (\text{indices mod } 3),

    with :math:`\mathrm{next}(h) = 3f + (k+1) \bmod 3` and
    :math:`\mathrm{twin}(h)` the half-edge of the neighbouring face along the same
    edge in the opposite direction.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles as indices into the vertices.
    n_vertices : int
        Number of vertices ``n`` (never inferred from ``F``).

    Returns
    -------
    Halfedges
        Frozen dataclass of read-only ``(3 m,)`` int64 arrays ``twin``,
        ``next``, ``prev``, ``vertex`` (the **tail**, i.e. origin, of each
        half-edge; ``head`` is a property), ``edge`` (row of
        :func:`ddgkit.edges`) and ``face``, plus ``n_vertices`` and ``n_edges``.
        ``twin`` is ``-1`` on boundary edges; elsewhere
        ``twin[twin] == arange(3 m)`` and ``vertex[twin] == head``.

    Raises
    ------
    MeshError
        If ``F`` is malformed or refers to a vertex outside ``[0, n)``.
    NonManifoldError
        If a face uses a vertex twice (``.face``); if an edge lies in more
        than two faces, or its two faces traverse it in the same direction
        (inconsistent orientation), naming the edge (``.edge``). This matches
        geometry-central's ``ManifoldSurfaceMesh``, which refuses such input
        rather than pairing half-edges arbitrarily.

    See Also
    --------
    edge_topology : The edge numbering that ``edge`` refers to.
    check_manifold : Finds every reason a mesh is not a manifold.
    orient : Makes the orientation consistent so that half-edges can be built.

    Notes
    -----
    Non-manifold *vertices* (two or more fans of faces meeting at one vertex,
    a "bowtie") are allowed: each half-edge still has a well-defined twin,
    next and face. Traversals around such a vertex visit its fans one after
    the other. Vertices that no face uses have no half-edges.

    Thesis: Sec. 1.3.2, the half-edge data structure (twin, next, "the vertex it
    points from", edge, face).

    References
    ----------
    .. [1] N. Sharp, K. Crane and others. geometry-central: halfedge mesh
           conventions, https://geometry-central.net, 2019.
    .. [2] M. Botsch, L. Kobbelt, M. Pauly, P. Alliez, B. Levy. Polygon Mesh
           Processing, Ch. 2 (mesh data structures). AK Peters, 2010.

    Examples
    --------
    Two triangles sharing the edge (0, 2):

    >>> he = halfedges([[0, 1, 2], [0, 2, 3]], n_vertices=4)
    >>> he.vertex.tolist()             # tails: F[f, 1], F[f, 2], F[f, 0]
    [1, 2, 0, 2, 3, 0]
    >>> he.twin.tolist()               # half-edge 1 (2 -> 0) pairs with 5 (0 -> 2)
    [-1, 5, -1, -1, -1, 1]
    >>> he.next[:3].tolist(), he.face.tolist()
    ([1, 2, 0], [0, 0, 0, 1, 1, 1])
    >>> he
    Halfedges(h=6, n_vertices=4, n_edges=5, boundary_halfedges=4)
    """
    n = as_count(n_vertices, "n_vertices")
    return _halfedges(as_faces(F, n), n)


def vertex_neighbors(F: ArrayLike, *, n_vertices: int) -> VertexRings:
    r"""One-ring neighbours of every vertex, counter-clockwise where that is defined.

    The one-ring of vertex :math:`i` is

    .. math:: N(i) = \{\, j : (i, j) \text{ is an edge of some face} \,\}.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    VertexRings
        ``(indptr, indices)`` in CSR layout: the neighbours of ``i`` are
        ``indices[indptr[i]:indptr[i+1]]``, each listed once. If every edge
        lies in at most two consistently oriented faces, each ring is in
        **counter-clockwise** order seen from the side the face normals point
        to (the order of the corners in ``F``). Around an interior vertex the
        ring is cyclic and starts at an arbitrary neighbour (the head of its
        lowest-numbered outgoing half-edge); around a boundary vertex it runs
        from one boundary neighbour to the other, so the faces between
        consecutive entries are exactly the vertex's faces. Around a bowtie
        vertex the fans follow one another. If some edge is non-manifold or
        mis-oriented, every ring is sorted by vertex index instead. Vertices
        no face uses have an empty ring.

    Raises
    ------
    MeshError
        If ``F`` is malformed.

    See Also
    --------
    vertex_face_rings : The faces around each vertex in the same order.
    halfedges : The connectivity the ordering is computed from.

    Notes
    -----
    Thesis: Sec. 3.6.2, the one-ring ``N(i)`` in the cotan formula. The
    ordering is computed for all vertices at once by pointer jumping along
    ``twin[prev[h]]`` (``O(m log d)`` for maximum valence ``d``).

    Examples
    --------
    A square split into two triangles (normals towards +z):

    >>> r = vertex_neighbors([[0, 1, 2], [0, 2, 3]], n_vertices=4)
    >>> r.indptr.tolist()
    [0, 3, 5, 8, 10]
    >>> r.indices[0:3].tolist()        # around corner 0: 1, then 2, then 3
    [1, 2, 3]
    """
    n = as_count(n_vertices, "n_vertices")
    Ff = as_faces(F, n)
    try:
        he = _halfedges(Ff, n)
    except NonManifoldError:
        return _sorted_neighbors(Ff, n)
    return _ccw_neighbors(he)


def vertex_faces(F: ArrayLike, *, n_vertices: int) -> sp.csr_array:
    r"""Vertex-face incidence matrix.

    .. math:: M_{i f} = \begin{cases} 1 & i \in f \\ 0 & \text{otherwise} \end{cases}

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    M : (n, m) scipy.sparse.csr_array of float64
        Entry ``(i, f)`` is 1 where face ``f`` uses vertex ``i``, with sorted
        column indices in each row. ``M @ x`` sums per-face values ``x`` onto
        the vertices; ``M.sum(axis=1)`` is the number of faces at each vertex.

    Raises
    ------
    MeshError
        If ``F`` is malformed.

    See Also
    --------
    vertex_face_rings : The same faces, ordered counter-clockwise.

    Examples
    --------
    >>> vertex_faces([[0, 1, 2], [0, 2, 3]], n_vertices=4).toarray()
    array([[1., 1.],
           [1., 0.],
           [1., 1.],
           [0., 1.]])
    """
    n = as_count(n_vertices, "n_vertices")
    Ff = as_faces(F, n)
    m = Ff.shape[0]
    cols = np.repeat(np.arange(m, dtype=np.int64), 3)
    M = sp.coo_array((np.ones(3 * m), (Ff.ravel(), cols)), shape=(n, m)).tocsr()
    M.sum_duplicates()
    return M


def vertex_face_rings(F: ArrayLike, *, n_vertices: int) -> VertexRings:
    r"""Faces around every vertex, in counter-clockwise order.

    The star of vertex :math:`i` is :math:`\{ f : i \in f \}`.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles; every edge must lie in at most two consistently oriented
        faces.
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    VertexRings
        ``(indptr, indices)``: the faces of vertex ``i`` are
        ``indices[indptr[i]:indptr[i+1]]``, counter-clockwise seen from the
        side the normals point to. Face ``indices[indptr[i] + j]`` lies between
        neighbours ``j`` and ``j + 1`` of :func:`vertex_neighbors`. At a
        boundary vertex the list runs from one boundary edge to the other; at a
        bowtie vertex the fans follow one another.

    Raises
    ------
    MeshError
        If ``F`` is malformed.
    NonManifoldError
        If an edge lies in more than two faces or is traversed twice in the
        same direction (see :func:`halfedges`); use :func:`vertex_faces` for
        an unordered incidence that always exists.

    See Also
    --------
    vertex_faces : Unordered incidence as a sparse matrix.

    Examples
    --------
    >>> r = vertex_face_rings([[0, 1, 2], [0, 2, 3]], n_vertices=4)
    >>> r.indices[r.indptr[0]:r.indptr[1]].tolist()
    [0, 1]
    """
    n = as_count(n_vertices, "n_vertices")
    he = _halfedges(as_faces(F, n), n)
    order, _, _ = _ordered_outgoing(he)
    counts = np.bincount(he.vertex, minlength=n)
    indptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    return VertexRings(indptr, he.face[order].astype(np.int64))


def boundary_loops(F: ArrayLike, *, n_vertices: int) -> list[IndexArray]:
    r"""Boundary loops as ordered vertex lists, oriented with the faces.

    A boundary edge lies in exactly one face. Each loop lists vertices
    :math:`v_0, v_1, \dots, v_{\ell-1}` such that every
    :math:`(v_i, v_{i+1 \bmod \ell})` is a boundary edge traversed in the same
    direction as by its face.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles; every edge must lie in at most two consistently oriented
        faces.
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    loops : list of (l,) numpy.ndarray of int64
        One array per loop, not repeating its first vertex at the end. The
        mesh lies on the **left** of the direction of travel seen from the side
        the normals point to: the outer boundary of a flat disk with normal
        ``+z`` runs counter-clockwise, a hole clockwise. Each loop starts at its
        smallest vertex index and the loops are sorted by that vertex. A closed
        mesh gives ``[]``. The lengths add up to the number of boundary edges.

    Raises
    ------
    MeshError
        If ``F`` is malformed.
    NonManifoldError
        If an edge lies in more than two faces or is mis-oriented (see
        :func:`halfedges`).

    See Also
    --------
    boundary_edges : The same edges, unordered.
    n_boundary_loops : Counts the loops without needing an orientation.

    Notes
    -----
    At a boundary bowtie vertex (two fans each touching the boundary) the
    walk stays in the fan it arrived through, so such a vertex may appear in
    two loops or twice in one. The successor of every boundary half-edge is
    found for all of them at once by rotating about its head, and the loops
    are ordered by pointer jumping, so no Python loop runs over faces or
    boundary vertices.

    Examples
    --------
    >>> [loop.tolist() for loop in boundary_loops([[0, 1, 2], [0, 2, 3]], n_vertices=4)]
    [[0, 1, 2, 3]]
    """
    n = as_count(n_vertices, "n_vertices")
    return _boundary_loops(_halfedges(as_faces(F, n), n))
