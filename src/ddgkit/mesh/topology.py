"""Euler characteristic, genus, connected components, boundary loops (SCOPE S4).

These are combinatorial: they depend on ``F`` alone (and ``n_vertices`` for
validation), never on vertex positions.

Vertex counts use only the vertices that some face references. An
unreferenced vertex is not part of the surface; counting it would raise the
Euler characteristic by one per isolated point and make the genus of a mesh
depend on leftover rows of ``V``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components as _graph_components

from .._typing import ArrayLike, IndexArray
from .._validate import as_count, as_faces
from ..errors import NonManifoldError
from .checks import _manifold_problem, _orientation_flips
from .edges import edge_topology_unchecked

__all__ = [
    "ConnectedComponents",
    "euler_characteristic",
    "genus",
    "connected_components",
    "n_boundary_loops",
]


class ConnectedComponents(NamedTuple):
    """Result of :func:`connected_components`.

    Examples
    --------
    >>> count, faces, vertices = connected_components([[0, 1, 2]], n_vertices=4)
    >>> count, vertices.tolist()
    (1, [0, 0, 0, -1])
    """

    count: int
    """Number of connected pieces ``c``."""
    face_labels: IndexArray
    """(m,) piece of each face, in ``[0, c)``."""
    vertex_labels: IndexArray
    """(n,) piece of each vertex, ``-1`` for vertices no face uses."""


def _referenced(F: IndexArray, n: int) -> np.ndarray:
    used = np.zeros(n, dtype=bool)
    used[F.ravel()] = True
    return used


def connected_components_unchecked(F: IndexArray, n: int) -> ConnectedComponents:
    """:func:`connected_components` of validated faces, for hot paths (not user API).

    Parameters
    ----------
    F : (m, 3) numpy.ndarray of int64
        Validated triangles (``ddgkit._validate.as_faces``); nothing is checked.
    n : int
        Number of vertices.

    Returns
    -------
    ConnectedComponents
        As :func:`connected_components`: pieces numbered in order of their
        lowest face, ``-1`` for unused vertices; compiled union-find,
        O(m alpha(n)).
    """
    m = F.shape[0]
    if m == 0:
        return ConnectedComponents(
            0, np.zeros(0, dtype=np.int64), np.full(n, -1, dtype=np.int64)
        )
    from .._kernels.topology import face_components

    # compiled union-find over the face edges, O(m alpha(n)); pieces numbered
    # in order of their lowest face
    count, flab, vlab = face_components(np.ascontiguousarray(F, dtype=np.int64), n)
    return ConnectedComponents(int(count), flab, vlab)


def _euler(F: IndexArray, n: int) -> int:
    t = edge_topology_unchecked(F, n)
    return int(_referenced(F, n).sum()) - int(t.E.shape[0]) + int(F.shape[0])


def _n_boundary_loops(F: IndexArray, n: int) -> int:
    t = edge_topology_unchecked(F, n)
    B = t.E[t.edge_face_count == 1]
    if B.shape[0] == 0:
        return 0
    G = sp.coo_array(
        (np.ones(B.shape[0], dtype=np.int8), (B[:, 0], B[:, 1])), shape=(n, n)
    ).tocsr()
    _, lab = _graph_components(G, directed=False)
    return int(np.unique(lab[B[:, 0]]).size)


def euler_characteristic(F: ArrayLike, *, n_vertices: int) -> int:
    r"""Euler characteristic of a triangle mesh (a scalar).

    .. math:: \chi = |V| - |E| + |F|

    where :math:`|V|` counts the vertices that at least one face uses,
    :math:`|E|` the unique edges and :math:`|F|` the faces.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``; only used to validate ``F``.

    Returns
    -------
    chi : int
        2 for a sphere, 0 for a torus or a cylinder, 1 for a disk;
        ``2 c - 2 g - b`` summed over pieces for an orientable surface with
        ``c`` pieces, total genus ``g`` and ``b`` boundary loops.

    Raises
    ------
    MeshError
        If ``F`` is malformed.

    See Also
    --------
    genus : Solves the relation above for ``g``.

    Notes
    -----
    Unreferenced vertices are **not** counted (see the module docstring), so
    appending unused rows to ``V`` leaves ``chi`` unchanged; an empty ``F``
    gives 0. The formula is applied as is to non-manifold input.

    Thesis: Sec. 3.2, Theorem 3.2.1, Eq. 3.3; used by discrete Gauss-Bonnet (SCOPE S12).

    Examples
    --------
    A tetrahedron (4 - 6 + 4) and a single triangle (3 - 3 + 1):

    >>> euler_characteristic([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], n_vertices=4)
    2
    >>> euler_characteristic([[0, 1, 2]], n_vertices=10)
    1
    """
    n = as_count(n_vertices, "n_vertices")
    return _euler(as_faces(F, n), n)


def connected_components(F: ArrayLike, *, n_vertices: int) -> ConnectedComponents:
    r"""Connected pieces of a mesh, with a label per face and per vertex.

    Two faces are in the same piece when a chain of faces joins them, each
    sharing at least a vertex with the next:

    .. math::

        f \sim g \iff \exists\, f = f_0, f_1, \dots, f_k = g :\
        f_{i} \cap f_{i+1} \ne \emptyset.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    ConnectedComponents
        ``count`` (int), ``face_labels`` (m,) int64 in ``[0, count)`` and
        ``vertex_labels`` (n,) int64, ``-1`` for vertices no face uses. Pieces
        are numbered in order of their lowest-numbered face, so face 0 is
        always in piece 0.

    Raises
    ------
    MeshError
        If ``F`` is malformed.

    See Also
    --------
    orient : Orients each edge-connected piece.

    Notes
    -----
    Connectivity is through vertices, so two pieces touching at a single
    (bowtie) vertex form one piece, as they do as a topological space. Uses
    ``scipy.sparse.csgraph.connected_components`` on the edge graph.

    Examples
    --------
    Two separate triangles and an unused vertex:

    >>> cc = connected_components([[3, 4, 5], [0, 1, 2]], n_vertices=7)
    >>> cc.count, cc.face_labels.tolist(), cc.vertex_labels.tolist()
    (2, [0, 1], [1, 1, 1, 0, 0, 0, -1])
    """
    n = as_count(n_vertices, "n_vertices")
    return connected_components_unchecked(as_faces(F, n), n)


def n_boundary_loops(F: ArrayLike, *, n_vertices: int) -> int:
    r"""Number of boundary loops (a scalar).

    The boundary edges (those in exactly one face) form closed curves;
    this counts the connected components :math:`b` of the graph they span.

    .. math:: b = \#\text{components of } \{ e : |\{ f \supset e \}| = 1 \}

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles. No orientation is needed, so this works on a Moebius strip.
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    b : int
        0 for a closed mesh, 1 for a disk, 2 for a cylinder or annulus.

    Raises
    ------
    MeshError
        If ``F`` is malformed.

    See Also
    --------
    boundary_loops : The loops themselves, in order (needs an orientation).

    Notes
    -----
    On a manifold this equals ``len(boundary_loops(F, n_vertices=n))``. Two
    boundary curves pinched together at a bowtie vertex count as one here.

    Examples
    --------
    >>> n_boundary_loops([[0, 1, 2], [0, 2, 3]], n_vertices=4)
    1
    """
    n = as_count(n_vertices, "n_vertices")
    return _n_boundary_loops(as_faces(F, n), n)


def genus(F: ArrayLike, *, n_vertices: int) -> int:
    r"""Genus of an orientable manifold mesh (a scalar), summed over its pieces.

    For a compact orientable surface with :math:`c` pieces, :math:`b` boundary
    loops and Euler characteristic :math:`\chi`,

    .. math:: g = \frac{2c - \chi - b}{2},

    which for one closed piece is :math:`g = 1 - \chi / 2`.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles of a manifold, orientable mesh (it need not be oriented).
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    g : int
        The number of handles: 0 for a sphere, disk or cylinder, 1 for a
        torus; the sum of the pieces' genera for several pieces.

    Raises
    ------
    MeshError
        If ``F`` is malformed.
    NonManifoldError
        If the mesh is not a manifold (as :func:`check_manifold`, naming the
        face, edge or vertex) or not orientable (naming an edge), where the
        genus of an orientable surface is undefined.

    See Also
    --------
    euler_characteristic, n_boundary_loops, connected_components

    Notes
    -----
    Thesis: Sec. 3.6.1, the Gauss-Bonnet theorem ``sum K = 2 pi chi = 4 pi (1 - g)``
    for a closed surface.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.torus(n_major=8, n_minor=4)
    >>> genus(F, n_vertices=len(V))
    1
    """
    n = as_count(n_vertices, "n_vertices")
    Ff = as_faces(F, n)
    t = edge_topology_unchecked(Ff, n)
    _manifold_problem(Ff, n, t)
    _, bad_edge, bad_face = _orientation_flips(Ff, t)
    if bad_edge >= 0:
        raise NonManifoldError(
            f"the mesh is not orientable (faces disagree across edge {bad_edge} "
            f"{t.E[bad_edge].tolist()} whatever the flips), so its genus is undefined",
            edge=bad_edge,
            face=bad_face,
        )
    c = connected_components_unchecked(Ff, n).count
    twice = 2 * c - _euler(Ff, n) - _n_boundary_loops(Ff, n)
    return twice // 2
