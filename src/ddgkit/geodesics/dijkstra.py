"""Graph distance along mesh edges with Dijkstra's algorithm (SCOPE A8)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from .._frame import scale_back as _scale_back
from .._frame import unit_frame as _unit_frame
from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_indices, as_mesh, as_positive, mesh_function

__all__ = ["dijkstra_distance"]


def _edge_graph(V: FloatArray, F: IndexArray) -> sp.csr_array:
    """Symmetric (n, n) graph whose entry (i, j) is the length of edge ij."""
    from .._kernels.assembly import edge_graph

    return edge_graph(V, F, V.shape[0])  # CSR straight from the faces, compiled, O(m + n)


@mesh_function
def dijkstra_distance(
    V: ArrayLike,
    F: ArrayLike,
    sources: ArrayLike,
    *,
    limit: float | None = None,
) -> FloatArray:
    r"""Shortest-path distance along mesh edges from the nearest source (pointwise).

    .. math::

        d(v) = \min_{s \in S}\ \min_{\gamma: s \to v}
               \sum_{ij \in \gamma} \lVert p_j - p_i \rVert,

    the minimum over edge paths :math:`\gamma` in the 1-skeleton of the mesh.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    sources : int or (s,) array_like of int
        Source vertices; with several, the distance to the nearest one.
    limit : float, optional
        Stop the search at this distance: vertices farther than ``limit``
        from every source get ``+inf``. Default: no limit.

    Returns
    -------
    d : (n,) numpy.ndarray of float64
        Distance in units of ``V``; 0 at the sources. ``+inf`` at vertices
        not connected to any source by edges (another component, or a
        vertex used by no face) and beyond ``limit``. This ``inf`` is the
        one non-finite value ddgkit returns on purpose.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    ParameterError
        If a source is out of range (names ``sources``) or ``limit`` is not
        positive (names ``limit``).

    See Also
    --------
    fast_marching_distance : First-order accurate distance across faces.
    heat_method_distance : Distance from a heat flow.

    Notes
    -----
    Lengths are measured with the positions divided by a power of two near
    the mesh's extent (exact), and the distances multiplied back, so a mesh
    of any size from 1e-300 to 1e300 gives the scaled distances.

    The edge graph overestimates the geodesic distance: paths are confined
    to edges, so the error does not vanish under refinement (on a regular
    icosphere it stays near 5-10 %, see ``benchmarks/geodesic_accuracy.py``).
    It is exact along straight edge chains and is an upper bound of the
    exact polyhedral distance. Multiple sources are handled by
    ``scipy.sparse.csgraph.dijkstra`` with ``min_only=True`` (one search from
    a virtual super-source).

    Thesis: Sec. 4.3.1 (graph distance as the baseline for geodesics; SCOPE A8).

    References
    ----------
    .. [1] E. W. Dijkstra. A note on two problems in connexion with graphs.
           Numerische Mathematik 1, 1959.

    Examples
    --------
    A unit square split along its diagonal: the far corner is reached along
    the diagonal edge.

    >>> V = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    >>> F = [[0, 1, 2], [0, 2, 3]]
    >>> dijkstra_distance(V, F, 0).round(6).tolist()
    [0.0, 1.0, 1.414214, 1.0]
    >>> dijkstra_distance(V, F, [1, 3]).tolist()
    [1.0, 0.0, 1.0, 0.0]
    """
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    src = as_indices(sources, n, name="sources")
    lim = np.inf if limit is None else as_positive(limit, "limit")
    Vu, scale = _unit_frame(Vv, Ff)  # lengths in a unit-size frame: no over/underflow
    G = _edge_graph(Vu, Ff)
    # G is symmetric, so the directed search is the undirected one without csgraph's
    # symmetrising copy
    d = dijkstra(G, directed=True, indices=np.unique(src), min_only=True, limit=lim / scale)
    return _scale_back(np.ascontiguousarray(d, dtype=np.float64), scale)
