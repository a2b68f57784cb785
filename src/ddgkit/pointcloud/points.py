r"""Point clouds: validation, k nearest neighbours, oriented PCA normals (SCOPE P1).

A point cloud is ``P``, an ``(n, 3)`` float64 array, optionally with unit
normals ``N`` of the same shape. Every function here validates ``P`` once
(:func:`as_points`): finite coordinates, no two equal points, and at least
``k + 1`` points where ``k`` neighbours are asked for; each error names the
point.

Neighbours come from SciPy's :class:`scipy.spatial.cKDTree` (O(n log n) to
build, O(k log n) per query), *excluding* the point itself. Normals are the
direction of least variance of each neighbourhood (PCA), oriented consistently
by propagation along a minimum spanning tree of the neighbour graph (Hoppe et
al. 1992).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph
from scipy.spatial import cKDTree

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_count, as_flag, to_array
from ..errors import MeshError, ParameterError
from ..geometry.tangent import TangentBases

__all__ = [
    "Neighbors",
    "as_points",
    "k_nearest_neighbors",
    "pca_normals",
    "orient_normals",
    "point_tangent_bases",
]


class Neighbors(NamedTuple):
    """The ``k`` nearest neighbours of every point (the point itself excluded)."""

    indices: IndexArray
    """(n, k) int64 indices into ``P``, nearest first."""
    distances: FloatArray
    """(n, k) Euclidean distances (units of ``P``), non-decreasing along each row."""


def _check_finite(P: FloatArray, name: str) -> None:
    bad = ~np.isfinite(P).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise MeshError(
            f"`{name}`: point {i} has a non-finite coordinate ({P[i].tolist()})", vertex=i
        )


def as_points(P: ArrayLike, *, name: str = "P", min_points: int = 2) -> FloatArray:
    """Validate a point cloud and return it as a C-contiguous ``(n, 3)`` float64 array.

    Parameters
    ----------
    P : (n, 3) array_like of float
        Point positions.
    name : str
        The argument's name, used in messages.
    min_points : int
        The least number of points accepted (``k + 1`` for ``k`` neighbours;
        at least 2 by default: one point has no neighbourhood).

    Returns
    -------
    P : (n, 3) numpy.ndarray of float64
        A new array (the input is never modified).

    Raises
    ------
    MeshError
        If ``P`` is not ``(n, 3)``, has a NaN or infinite coordinate (names
        the point, ``.vertex``), two equal points (names both; ``.vertex``
        is the later one) or fewer than ``min_points`` points.

    Examples
    --------
    >>> as_points([[0, 0, 0], [1, 0, 0]]).shape
    (2, 3)
    >>> as_points([[0, 0, 0], [0, 0, 0]])
    Traceback (most recent call last):
    ...
    ddgkit.errors.MeshError: `P`: point 1 equals point 0 ([0.0, 0.0, 0.0]); remove duplicate points
    """
    A = to_array(P, name, MeshError)
    if A.ndim != 2 or A.shape[1] != 3:
        raise MeshError(f"`{name}` must have shape (n, 3), got {A.shape}")
    if not (np.issubdtype(A.dtype, np.number) or A.dtype == bool) or np.iscomplexobj(A):
        raise MeshError(f"`{name}` must hold real numbers, got dtype {A.dtype}")
    mp = as_count(min_points, "min_points", minimum=1)
    X = np.array(A, dtype=np.float64, order="C", copy=True)
    _check_finite(X, name)
    n = X.shape[0]
    if n < mp:
        raise MeshError(
            f"`{name}` has {n} points, fewer than the {mp} needed "
            f"({mp - 1} neighbours and the point itself)"
        )
    if n > 1:
        # duplicates: lexicographic sort, equal consecutive rows
        order = np.lexsort(X.T[::-1])
        S = X[order]
        eq = np.flatnonzero((S[1:] == S[:-1]).all(axis=1))
        if eq.size:
            # the pair whose later point comes first in the input
            a, b = order[eq], order[eq + 1]
            lo, hi = np.minimum(a, b), np.maximum(a, b)
            j = int(np.argmin(hi))
            i0, i1 = int(lo[j]), int(hi[j])
            raise MeshError(
                f"`{name}`: point {i1} equals point {i0} ({X[i1].tolist()}); remove "
                "duplicate points",
                vertex=i1,
            )
    return X


def _knn(P: FloatArray, k: int) -> Neighbors:
    d, idx = cKDTree(P).query(P, k + 1, workers=-1)
    # no duplicates: the point itself is its unique nearest neighbour (distance 0)
    return Neighbors(
        np.ascontiguousarray(idx[:, 1:], dtype=np.int64), np.ascontiguousarray(d[:, 1:])
    )


def k_nearest_neighbors(P: ArrayLike, k: int = 30) -> Neighbors:
    r"""The ``k`` nearest neighbours of every point, the point itself excluded.

    Parameters
    ----------
    P : (n, 3) array_like of float
        Points (validated by :func:`as_points`).
    k : int
        Neighbours per point, ``1 <= k <= n - 1``.

    Returns
    -------
    Neighbors
        ``indices`` (n, k) int64 and ``distances`` (n, k), nearest first
        (ties in any order).

    Raises
    ------
    MeshError
        On invalid points (NaN, duplicates) or fewer than ``k + 1`` points.
    ParameterError
        If ``k < 1``.

    Notes
    -----
    :class:`scipy.spatial.cKDTree`: O(n log n) build, O(n k log n) queries
    (all cores).

    Examples
    --------
    >>> P = [[0, 0, 0], [1, 0, 0], [3, 0, 0]]
    >>> k_nearest_neighbors(P, 1).indices.ravel().tolist()
    [1, 0, 1]
    """
    kk = as_count(k, "k", minimum=1)
    X = as_points(P, min_points=kk + 1)
    return _knn(X, kk)


def _pca(P: FloatArray, idx: IndexArray, centroid: bool) -> FloatArray:
    """Least-variance direction of each neighbourhood (unit, sign from LAPACK)."""
    if centroid:  # the point and its neighbours about their centroid
        Q = np.concatenate([P[:, None, :], P[idx]], axis=1)
        Q = Q - Q.mean(axis=1, keepdims=True)
        C = np.einsum("nki,nkj->nij", Q, Q)
    else:  # the neighbours about the point itself (robust-laplacian's choice), compiled
        from .._kernels.pointcloud import neighbor_covariance

        C = np.empty((P.shape[0], 3, 3))
        neighbor_covariance(P, idx, C)
    _, U = np.linalg.eigh(C)
    return np.ascontiguousarray(U[:, :, 0])


def orient_normals(P: ArrayLike, N: ArrayLike, *, k: int = 10) -> FloatArray:
    r"""Consistently oriented normals, by propagation along a minimum spanning tree.

    The symmetrised ``k``-nearest-neighbour graph gets the weights
    :math:`w_{ij} = 1 - |n_i \cdot n_j| + 10^{-12}` (small where the normals are
    parallel, so the tree crosses sharp turns last). In each connected
    component the seed is the point of largest ``z`` (the first such index),
    whose normal is made to point to ``+z`` (``n_z >= 0``): on a closed convex
    surface that is the outward normal there. Along the tree every normal is
    then flipped where :math:`n_i \cdot n_{\mathrm{parent}} < 0`.

    Parameters
    ----------
    P : (n, 3) array_like of float
        Points.
    N : (n, 3) array_like of float
        Normals, any sign (need not be unit).
    k : int
        Neighbours of the graph.

    Returns
    -------
    N : (n, 3) numpy.ndarray of float64
        ``N`` with some rows negated.

    Raises
    ------
    MeshError
        On invalid points or normals (shape, NaN).
    ParameterError
        If ``k < 1``.

    Notes
    -----
    O(n k log(n k)): ``scipy.sparse.csgraph.minimum_spanning_tree`` and one
    breadth-first order from a virtual root joined to every seed; the signs
    along the tree are products along root paths, computed by pointer jumping
    (O(n log depth), vectorised).

    References
    ----------
    .. [1] H. Hoppe, T. DeRose, T. Duchamp, J. McDonald, W. Stuetzle. Surface
           reconstruction from unorganized points. SIGGRAPH 1992.

    Examples
    --------
    >>> import numpy as np
    >>> P = np.array([[0, 0, 1.0], [1, 0, 0.9], [2, 0, 0.8], [3, 0, 0.7]])
    >>> N = np.array([[0, 0, 1.0], [0, 0, -1], [0, 0, 1], [0, 0, -1]])
    >>> orient_normals(P, N, k=1)[:, 2].tolist()
    [1.0, 1.0, 1.0, 1.0]
    """
    kk = as_count(k, "k", minimum=1)
    X = as_points(P, min_points=2)
    Nn = to_array(N, "N", MeshError)
    if Nn.shape != X.shape:
        raise MeshError(f"`N` must have the shape of `P` {X.shape}, got {Nn.shape}")
    Nn = np.array(Nn, dtype=np.float64, order="C", copy=True)
    _check_finite(Nn, "N")
    kk = min(kk, X.shape[0] - 1)
    return _orient(X, Nn, _knn(X, kk).indices)


def _orient(P: FloatArray, N: FloatArray, idx: IndexArray) -> FloatArray:
    n, k = idx.shape
    rows = np.repeat(np.arange(n), k)
    cols = idx.ravel()
    w = 1.0 - np.abs(np.einsum("ij,ij->i", N[rows], N[cols])) + 1e-12
    G = sp.coo_array((w, (rows, cols)), shape=(n, n)).tocsr()
    G = G.maximum(G.T)  # symmetric kNN graph
    T = csgraph.minimum_spanning_tree(G)
    ncomp, lab = csgraph.connected_components(G, directed=False)
    # seed of each component: its point of largest z (the first such index)
    order = np.lexsort((np.arange(n), -P[:, 2], lab))
    first = np.r_[0, np.flatnonzero(np.diff(lab[order])) + 1]
    seeds = order[first]
    # a virtual root n joined to every seed: one breadth-first order for the forest
    Tc = sp.coo_array(T)
    r = np.r_[Tc.row, np.full(ncomp, n)]
    c = np.r_[Tc.col, seeds]
    R = sp.coo_array((np.ones(r.size), (r, c)), shape=(n + 1, n + 1)).tocsr()
    _, pred = csgraph.breadth_first_order(R, n, directed=False, return_predecessors=True)
    pred = pred[:n].astype(np.int64)
    # flip of each point relative to its parent (the root's normal is +z)
    up = np.zeros_like(N)
    up[:, 2] = 1.0
    par = np.where(pred == n, -1, pred)
    ref = np.where((par >= 0)[:, None], N[np.maximum(par, 0)], up)
    f = np.where(np.einsum("ij,ij->i", N, ref) < 0, -1.0, 1.0)
    # sign = product of f along the path to the root: pointer jumping
    anc = par.copy()
    while (anc >= 0).any():
        live = anc >= 0
        f[live] *= f[anc[live]]
        anc[live] = anc[anc[live]]
    return N * f[:, None]


def pca_normals(P: ArrayLike, k: int = 10, *, orient: bool = True) -> FloatArray:
    r"""Unit normals by PCA of each point's ``k`` nearest neighbours.

    The normal at ``p_i`` is the eigenvector of the smallest eigenvalue of
    the covariance of its neighbourhood (the point and its ``k`` nearest
    neighbours) about the neighbourhood's centroid ``c_i``,

    .. math:: C_i = \sum_{j \in \{i\} \cup N_k(i)} (p_j - c_i)(p_j - c_i)^T,

    i.e. the normal of the least-squares plane through the neighbourhood.

    Parameters
    ----------
    P : (n, 3) array_like of float
        Points.
    k : int
        Neighbours per point (``>= 2``; 10 to 30 is usual).
    orient : bool
        Orient consistently (:func:`orient_normals`, seed: the point of
        largest ``z`` oriented to ``+z``); without it the signs are arbitrary.

    Returns
    -------
    N : (n, 3) numpy.ndarray of float64
        Unit normals (pointwise, dimensionless).

    Raises
    ------
    MeshError
        On invalid points or fewer than ``k + 1`` points.
    ParameterError
        If ``k < 2``.

    Notes
    -----
    O(n k log n): one tree query, a batched 3x3 symmetric eigensolve
    (:func:`numpy.linalg.eigh`), and the spanning tree if ``orient``. On a
    sphere of radius ``r`` sampled with spacing ``h`` the error is O(h / r).

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> P = np.c_[rng.random((50, 2)), np.zeros(50)]
    >>> N = pca_normals(P, 8)
    >>> bool(np.allclose(N, [0, 0, 1]))
    True
    """
    kk = as_count(k, "k", minimum=2)
    o = as_flag(orient, "orient")
    X = as_points(P, min_points=kk + 1)
    idx = _knn(X, kk).indices
    N = _pca(X, idx, centroid=True)
    return _orient(X, N, idx) if o else N


#: neighbours of the graph along which :func:`point_tangent_bases` orients its normals
ORIENT_NEIGHBORS = 10


def tangent_bases_unchecked(P: FloatArray, k: int) -> TangentBases:
    """:func:`point_tangent_bases` of validated points and a checked ``k`` (not user API)."""
    idx = _knn(P, k).indices
    N = _orient(P, _pca(P, idx, centroid=False), idx[:, : min(k, ORIENT_NEIGHBORS)])
    d = P[idx[:, 0]] - P
    d -= np.einsum("ij,ij->i", d, N)[:, None] * N
    size = np.linalg.norm(d, axis=1)
    # the nearest neighbour along the normal (a degenerate neighbourhood): any direction
    # orthogonal to the normal, from the coordinate axis least aligned with it
    bad = ~(size > 1e-12 * np.linalg.norm(P[idx[:, 0]] - P, axis=1))
    if bad.any():
        Nb = N[bad]
        ax = np.eye(3)[np.argmin(np.abs(Nb), axis=1)]
        d[bad] = ax - np.einsum("ij,ij->i", ax, Nb)[:, None] * Nb
        size[bad] = np.linalg.norm(d[bad], axis=1)
    e1 = d / size[:, None]
    return TangentBases(N, e1, np.cross(N, e1))


def point_tangent_bases(P: ArrayLike, *, n_neighbors: int = 30) -> TangentBases:
    r"""Oriented tangent frames of a point cloud: normal, reference direction, ``normal x e1``.

    At each point ``p_i``, with its ``k = n_neighbors`` nearest neighbours:

    * ``normals``: the least-variance direction of the neighbours about the
      point, :math:`\arg\min_{|n| = 1} \sum_j ((p_j - p_i) \cdot n)^2` (the
      tangent plane of :func:`~ddgkit.pointcloud.point_cloud_laplacian`),
      oriented consistently along a minimum spanning tree of the 10-nearest
      neighbour graph (:func:`orient_normals`'s rule);
    * ``e1``: the offset to the nearest neighbour projected onto the tangent
      plane, normalised (the reference direction, angle 0 of the complex
      coordinates of tangent vectors);
    * ``e2 = normals x e1`` (angles counter-clockwise about the normal).

    Parameters
    ----------
    P : (n, 3) array_like of float
        Points (finite, distinct).
    n_neighbors : int
        Neighbours of the normals' fit, the point not counted
        (``2 <= n_neighbors <= n - 1``).

    Returns
    -------
    TangentBases
        ``normals``, ``e1``, ``e2``: (n, 3) float64, orthonormal and
        right-handed at every point (dimensionless).

    Raises
    ------
    MeshError
        On invalid points (NaN, duplicates named, fewer than 3).
    ParameterError
        If ``n_neighbors`` is out of range.

    Notes
    -----
    Where the nearest neighbour lies along the normal (no projection),
    ``e1`` is the coordinate axis least aligned with the normal, projected.
    On a non-orientable cloud the spanning tree still gives every point a
    sign, and some neighbouring normals disagree. O(n k log n).

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(1)
    >>> P = np.c_[rng.random((40, 2)), np.zeros(40)]
    >>> B = point_tangent_bases(P, n_neighbors=8)
    >>> bool(np.allclose(B.normals, [0, 0, 1])), bool(np.allclose(B.e1[:, 2], 0))
    (True, True)
    """
    X = as_points(P, min_points=3)
    k = check_neighbors(n_neighbors, X.shape[0])
    return tangent_bases_unchecked(X, k)


def check_neighbors(n_neighbors: int, n: int) -> int:
    """``n_neighbors`` validated against the number of points (not user API)."""
    k = as_count(n_neighbors, "n_neighbors", minimum=2)
    if k > n - 1:
        raise ParameterError(
            f"`n_neighbors`={k} needs at least {k + 1} points, the cloud has {n}",
            parameter="n_neighbors",
        )
    return k
