"""Global edge numbering and edge-face incidence (SCOPE S2, S3).

This module owns edge numbering and orientation for all of ddgkit
(``docs/conventions.md``):

* the edges are the unique unordered vertex pairs that faces use, stored as
  ``(lo, hi)`` with ``lo < hi`` and sorted lexicographically, so the numbering
  depends only on ``F`` and never on face order;
* edge ``e`` is oriented from ``E[e, 0]`` to ``E[e, 1]`` (low to high index);
  ``d0[e, hi] = +1`` and ``d0[e, lo] = -1``;
* inside face ``f``, column ``k`` of per-face edge data refers to the edge
  *opposite corner k*, i.e. the pair ``(F[f, k+1], F[f, k+2])`` (indices mod 3).

Everything is computed with one sort of the ``3m`` half-edge keys, so the cost
is ``O(m log m)`` with no Python loop over faces.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._typing import ArrayLike, BoolArray, IndexArray
from .._validate import as_count, as_faces
from ..errors import MeshError

__all__ = [
    "EdgeTopology",
    "edges",
    "face_edges",
    "edge_face_adjacency",
    "boundary_edges",
    "boundary_vertex_mask",
    "edge_topology",
]


class EdgeTopology(NamedTuple):
    """The edge numbering of a face array: the connectivity half of the intrinsic layer.

    Made by :func:`edge_topology` (``O(m log m)``: one sort of the ``3m``
    half-edge keys); it depends on ``F`` only, so :class:`ddgkit.Mesh`
    keeps it across ``with_vertices``, and
    :class:`ddgkit.IntrinsicMesh` pairs it with one length per edge.

    Attributes
    ----------
    E : (e, 2) numpy.ndarray of int64
        The unique undirected edges ``(lo, hi)``, ``lo < hi``, rows sorted
        lexicographically: the numbering depends on ``F``'s triangles, not
        on their order (``docs/conventions.md``). Edge ``e`` is oriented
        from ``E[e, 0]`` to ``E[e, 1]``.
    FE : (m, 3) numpy.ndarray of int64
        ``FE[f, k]`` is the edge opposite corner ``k`` of face ``f``,
        joining ``F[f, k+1]`` and ``F[f, k+2]`` (mod 3).
    FE_sign : (m, 3) numpy.ndarray of int64
        ``+1`` where face ``f`` traverses ``FE[f, k]`` from low to high
        (``F[f, k+1] < F[f, k+2]``), else ``-1``.
    edge_face_count : (e,) numpy.ndarray of int64
        Faces per edge: 1 on the boundary, 2 inside, more on a
        non-manifold edge.
    """

    E: IndexArray
    """(e, 2) unique edges, ``E[:, 0] < E[:, 1]``, lexicographic order."""
    FE: IndexArray
    """(m, 3) edge opposite each corner."""
    FE_sign: IndexArray
    """(m, 3) +1 where the face traverses its edge from low to high, else -1."""
    edge_face_count: IndexArray
    """(e,) number of faces incident to each edge (1 boundary, 2 interior, >2 non-manifold)."""


def _pair_base(F: IndexArray) -> np.int64:
    """A base ``b`` with ``i * b + j`` injective on the index pairs of ``F`` (``b = max F + 1``).

    Raises MeshError if the indices are too large for such keys to fit in
    int64 (over three billion vertices, far beyond any mesh that fits in memory).
    """
    b = int(F.max()) + 1 if F.size else 1
    if b > 3_037_000_499:  # floor(sqrt(2**63 - 1))
        raise MeshError(f"`F` refers to vertex {b - 1}; ddgkit handles at most 3037000499 "
                        "vertices", vertex=b - 1)
    return np.int64(b)


def edge_topology_unchecked(F: IndexArray, n: int) -> EdgeTopology:
    """:func:`edge_topology` of validated faces, for hot paths (not user API).

    Parameters
    ----------
    F : (m, 3) numpy.ndarray of int64
        Validated triangles (``ddgkit._validate.as_faces``): only the key
        range is checked here.
    n : int
        Number of vertices.

    Returns
    -------
    EdgeTopology
        The same table as :func:`edge_topology`, from compiled counting sorts
        over the faces, O(m + n).
    """
    from .._kernels.topology import edge_topology as _table

    _pair_base(F)  # the index-range check
    return EdgeTopology(*_table(F, n))


def edge_topology(F: ArrayLike, *, n_vertices: int) -> EdgeTopology:
    """Edges, face-to-edge map, orientation signs and edge valences, in one pass.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n`` (never inferred from ``F``).

    Returns
    -------
    EdgeTopology
        ``E`` (e, 2), ``FE`` (m, 3), ``FE_sign`` (m, 3) and
        ``edge_face_count`` (e,), as described in the module docstring.

    Raises
    ------
    MeshError
        If ``F`` is malformed or refers to a vertex outside ``[0, n)``.

    Examples
    --------
    >>> t = edge_topology([[0, 1, 2], [0, 2, 3]], n_vertices=4)
    >>> t.E.tolist()
    [[0, 1], [0, 2], [0, 3], [1, 2], [2, 3]]
    >>> t.FE.tolist()        # column k is the edge opposite corner k
    [[3, 1, 0], [4, 2, 1]]
    >>> t.edge_face_count.tolist()
    [1, 2, 1, 1, 1]
    """
    n = as_count(n_vertices, "n_vertices")
    return edge_topology_unchecked(as_faces(F, n), n)


def edges(F: ArrayLike, *, n_vertices: int) -> IndexArray:
    """Unique undirected edges, oriented low to high, in lexicographic order.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    E : (e, 2) numpy.ndarray of int64
        ``E[:, 0] < E[:, 1]``; rows sorted lexicographically.

    Raises
    ------
    MeshError
        If ``F`` is malformed.

    Examples
    --------
    >>> edges([[0, 1, 2]], n_vertices=3).tolist()
    [[0, 1], [0, 2], [1, 2]]
    """
    return edge_topology(F, n_vertices=n_vertices).E


def face_edges(F: ArrayLike, *, n_vertices: int) -> IndexArray:
    """Index of the edge opposite each corner of each face.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    FE : (m, 3) numpy.ndarray of int64
        ``FE[f, k]`` is the row of :func:`edges` joining ``F[f, k+1]`` and
        ``F[f, k+2]``.

    Raises
    ------
    MeshError
        If ``F`` is malformed.

    Examples
    --------
    >>> face_edges([[0, 1, 2]], n_vertices=3).tolist()
    [[2, 1, 0]]
    """
    return edge_topology(F, n_vertices=n_vertices).FE


def edge_face_adjacency(F: ArrayLike, *, n_vertices: int) -> IndexArray:
    """The (up to) two faces on either side of each edge.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    EF : (e, 2) numpy.ndarray of int64
        ``EF[e, 0]`` is the face that traverses edge ``e`` from low to high
        (it lies on the left of the edge oriented low to high, seen from the
        side its normal points to), ``EF[e, 1]`` the face that traverses it
        from high to low; ``-1`` where there is none (a boundary edge, or an
        inconsistently oriented pair). On a non-manifold edge (more than two
        faces) the lowest-numbered face in each direction is kept; use
        :func:`ddgkit.check_manifold` to find such edges.

    Raises
    ------
    MeshError
        If ``F`` is malformed.

    Examples
    --------
    >>> edge_face_adjacency([[0, 1, 2], [0, 2, 3]], n_vertices=4).tolist()
    [[0, -1], [1, 0], [-1, 1], [0, -1], [1, -1]]
    """
    n = as_count(n_vertices, "n_vertices")
    Ff = as_faces(F, n)
    t = edge_topology_unchecked(Ff, n)
    EF = np.full((t.E.shape[0], 2), -1, dtype=np.int64)
    faces = np.repeat(np.arange(Ff.shape[0], dtype=np.int64), 3)
    e = t.FE.ravel()
    side = (t.FE_sign.ravel() < 0).astype(np.int64)
    # keep the lowest-numbered face for each (edge, direction); NumPy does not
    # specify which of several duplicate fancy-index assignments wins, so pick
    # the first occurrence explicitly
    key, first = np.unique(e * 2 + side, return_index=True)
    EF[key // 2, key % 2] = faces[first]
    return EF


def boundary_edges(F: ArrayLike, *, n_vertices: int) -> IndexArray:
    """Indices (into :func:`edges`) of the edges that lie in exactly one face.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    b : (nb,) numpy.ndarray of int64
        Sorted edge indices.

    Raises
    ------
    MeshError
        If ``F`` is malformed.

    Examples
    --------
    >>> boundary_edges([[0, 1, 2], [0, 2, 3]], n_vertices=4).tolist()
    [0, 2, 3, 4]
    """
    t = edge_topology(F, n_vertices=n_vertices)
    return np.flatnonzero(t.edge_face_count == 1).astype(np.int64)


def boundary_vertex_mask(F: ArrayLike, *, n_vertices: int) -> BoolArray:
    """Mask of the vertices that lie on a boundary edge.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``; the mask has this length (unreferenced
        vertices are ``False``).

    Returns
    -------
    mask : (n,) numpy.ndarray of bool

    Raises
    ------
    MeshError
        If ``F`` is malformed.

    Examples
    --------
    >>> boundary_vertex_mask([[0, 1, 2], [0, 2, 3]], n_vertices=5).tolist()
    [True, True, True, True, False]
    """
    t = edge_topology(F, n_vertices=n_vertices)
    mask = np.zeros(n_vertices, dtype=bool)
    mask[t.E[t.edge_face_count == 1].ravel()] = True
    return mask
