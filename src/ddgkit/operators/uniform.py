"""The uniform (graph, "umbrella") Laplacian (SCOPE S15)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .._typing import ArrayLike
from .._validate import as_count, as_faces
from ..mesh.edges import edge_topology
from .laplacian import _assemble_edge_weights

__all__ = ["uniform_laplacian"]


def uniform_laplacian(F: ArrayLike, *, n_vertices: int) -> sp.csr_array:
    r"""Graph Laplacian of the mesh edges, degree minus adjacency (PSD).

    .. math::

        (L u)_i = \sum_{j \in N(i)} (u_i - u_j), \qquad
        L = \operatorname{diag}(\deg) - \operatorname{adj} = d_0^T d_0 .

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles. Each undirected edge counts once, however many faces
        share it.
    n_vertices : int
        Number of vertices ``n`` (never inferred from ``F``).

    Returns
    -------
    L : (n, n) scipy.sparse.csr_array of float64
        Symmetric, positive semi-definite, rows sum to zero, entries are
        integers (``deg(i)`` on the diagonal, ``-1`` per edge). Purely
        combinatorial: it ignores the geometry, so it is neither integrated
        nor pointwise; divide by ``deg`` for the "umbrella" average
        ``u_i - mean_{j} u_j``. Rows of unused vertices are zero.

    Raises
    ------
    MeshError
        If ``F`` is malformed or refers to a vertex outside ``[0, n)``.

    See Also
    --------
    cotan_laplacian : The geometric Laplacian.
    d0 : ``uniform_laplacian == d0.T @ d0``.

    Notes
    -----
    Sign: PSD like :func:`ddgkit.cotan_laplacian`; libigl's
    ``adjacency_matrix - diag(sum)`` convention is ``-L``. Edges ``(v, v)``
    from faces with a repeated vertex are ignored.

    Examples
    --------
    >>> uniform_laplacian([[0, 1, 2], [0, 2, 3]], n_vertices=4).toarray()
    array([[ 3., -1., -1., -1.],
           [-1.,  2., -1.,  0.],
           [-1., -1.,  3., -1.],
           [-1.,  0., -1.,  2.]])
    """
    n = as_count(n_vertices, "n_vertices")
    Ff = as_faces(F, n)
    E = edge_topology(Ff, n_vertices=n).E
    return _assemble_edge_weights(E[:, 0], E[:, 1], np.ones(E.shape[0]), n)
