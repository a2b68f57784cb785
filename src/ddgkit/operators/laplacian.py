"""Laplace-Beltrami operators on triangle meshes (thesis Sec. 3.6.2; SCOPE S15)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_count, as_lengths, as_mesh, mesh_function
from ..geometry.metric import Degenerate, Metric, metric_intrinsic_unchecked, metric_unchecked

__all__ = ["cotan_laplacian", "cotan_laplacian_intrinsic"]


def _index_dtype(n: int, nnz: int) -> type:
    return np.int32 if max(n, nnz) < 2**31 - 1 else np.int64


def _assemble_symmetric(
    i: IndexArray, j: IndexArray, off: FloatArray, diag: FloatArray, n: int
) -> sp.csr_array:
    """Symmetric (n, n) CSR: ``off[k]`` added at ``(i_k, j_k)`` and ``(j_k, i_k)``, plus ``diag``.

    Only the strict upper triangle goes through COO -> CSR (SciPy's
    linear-time conversion sums the two contributions of an interior edge
    and sorts the columns); the lower triangle is its transpose. This moves
    a quarter of the entries of the usual 4-per-pair COO assembly (about 1.5x
    faster on 300k faces). A pair with ``i == j`` adds ``2 off`` to the
    diagonal. int32 indices where they fit.
    """
    it = _index_dtype(n, i.size + n)
    lo = np.minimum(i, j)
    hi = np.maximum(i, j)
    loop = lo == hi
    if loop.any():
        diag = diag + 2 * np.bincount(lo[loop], weights=off[loop], minlength=n)
        keep = ~loop
        lo, hi, off = lo[keep], hi[keep], off[keep]
    # half the diagonal goes into U and half comes back with U.T (x/2 + x/2 == x exactly)
    ar: np.ndarray = np.arange(n, dtype=it)  # int32 or int64
    rows = np.concatenate([lo.astype(it), ar])
    cols = np.concatenate([hi.astype(it), ar])
    U = sp.coo_array((np.concatenate([off, 0.5 * diag]), (rows, cols)), shape=(n, n)).tocsr()
    W = U + U.T
    W.sum_duplicates()
    return sp.csr_array(W)


def _assemble_edge_weights(
    i: IndexArray, j: IndexArray, w: FloatArray, n: int
) -> sp.csr_array:
    """Weighted graph Laplacian ``sum_k w_k (e_i - e_j)(e_i - e_j)^T`` (rows sum to 0)."""
    diag = np.bincount(i, weights=w, minlength=n) + np.bincount(j, weights=w, minlength=n)
    return _assemble_symmetric(i, j, -w, diag.astype(np.float64, copy=False), n)


def _cotan_matrix(m: Metric, F: IndexArray, n: int) -> sp.csr_array:
    """``W`` from a metric: cotangent weights and CSR arrays in compiled passes, O(m + n)."""
    from .._kernels import assembly as a

    F = np.ascontiguousarray(F, dtype=np.int64)
    off = np.empty((F.shape[0], 3))
    diag = np.zeros(n)
    a.cotan_weights(m.lengths, m.keep, F, n, off, diag)
    return a.symmetric_csr(F, off, diag, n)


@mesh_function
def cotan_laplacian(
    V: ArrayLike, F: ArrayLike, *, degenerate: Degenerate = "mollify"
) -> sp.csr_array:
    r"""Cotangent stiffness matrix ``W`` (integrated, positive semi-definite).

    For values ``u`` at the vertices,

    .. math::

        (W u)_i = \frac12 \sum_{j \in N(i)} (\cot\alpha_{ij} + \cot\beta_{ij})\,(u_i - u_j),

    where :math:`\alpha_{ij}, \beta_{ij}` are the angles opposite edge ``ij``
    (only one on a boundary edge). ``(W @ u)[i]`` approximates
    :math:`-\int_{C_i} \Delta u \, dA` over the dual cell of vertex ``i``; the
    pointwise operator is ``L = A^{-1} W`` with ``A = mass_matrix(V, F)``.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces (see :mod:`ddgkit.geometry.metric`):
        mollify (default; leaves a mesh with no near-degenerate face exactly
        unchanged), raise naming the face, or drop the face's contribution.

    Returns
    -------
    W : (n, n) scipy.sparse.csr_array of float64
        Symmetric and positive semi-definite on every mesh (it is the
        Dirichlet energy ``u^T W u = int |grad u|^2 dA`` of the piecewise-linear
        interpolant, a sum of squares); each row sums to zero. Off-diagonal
        entries are ``-(cot a + cot b) / 2`` and become positive across
        non-Delaunay edges, so ``W`` is then not an M-matrix (see
        :func:`ddgkit.intrinsic_delaunay_laplacian` for a route with
        non-negative weights). Dimensionless: scaling ``V`` leaves ``W``
        unchanged. Rows of unreferenced vertices are zero.

    Raises
    ------
    MeshError
        If ``F`` is not (m, 3) or holds an index outside ``[0, n)``; the
        message names the face and the index.
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.

    See Also
    --------
    cotan_laplacian_intrinsic : The same matrix from edge lengths alone.
    mass_matrix : The ``A`` in ``L = A^{-1} W``.

    Notes
    -----
    Sign: geometry-central, gpytoolbox and potpourri3d also return ``W``;
    libigl's ``cotmatrix`` and PMP's ``laplace_matrix`` return ``-W``.

    Thesis: Sec. 3.6.2, Def. 3.6.6 writes ``Δf = 2HN`` with
    ``Δf_i = (1/2A_i) Σ (cot α + cot β)(f_j - f_i)``, i.e. ``Δf = -A^{-1} W f``.
    **Erratum** (SCOPE): that ``Δf`` (and Def. 3.6.4's
    ``H_i n_i = ½ Σ (cot α + cot β)(f_j - f_i)``) points *inward* on a sphere,
    so the thesis's ``N`` is inward if ``H > 0``, and it never says which.
    ddgkit pins ``A^{-1} W V = 2 H N`` with ``N`` the *outward* normal and
    ``H = (k1 + k2) / 2 = 1/r > 0`` on a sphere of radius ``r`` (so
    ``Δ V = -2 H N``), and a test checks it.

    References
    ----------
    .. [1] U. Pinkall, K. Polthier. Computing discrete minimal surfaces and
           their conjugates. Experimental Mathematics 2(1), 1993.
    .. [2] M. Meyer, M. Desbrun, P. Schroeder, A. H. Barr. Discrete
           differential-geometry operators for triangulated 2-manifolds.
           Visualization and Mathematics III, 2003.

    Examples
    --------
    Every angle of an equilateral triangle is 60 degrees, so every edge
    weight is ``cot(60) / 2 = 1 / (2 sqrt 3)``:

    >>> V = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0]])
    >>> W = cotan_laplacian(V, [[0, 1, 2]])
    >>> np.round(W.toarray() * 2 * np.sqrt(3), 12)
    array([[ 2., -1., -1.],
           [-1.,  2., -1.],
           [-1., -1.,  2.]])
    """
    Vv, Ff = as_mesh(V, F)
    return _cotan_matrix(metric_unchecked(Vv, Ff, degenerate), Ff, Vv.shape[0])


def cotan_laplacian_intrinsic(
    lengths: ArrayLike, F: ArrayLike, *, n_vertices: int, degenerate: Degenerate = "mollify"
) -> sp.csr_array:
    """Cotangent stiffness matrix ``W`` from edge lengths alone (integrated, PSD).

    The same matrix as :func:`cotan_laplacian`, with the cotangents computed
    from the side lengths by the law of cosines and Heron's formula.

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n`` (never inferred from ``F``).
    degenerate : {"mollify", "raise", "drop"}
        Policy for faces that (nearly) violate the triangle inequality.

    Returns
    -------
    W : (n, n) scipy.sparse.csr_array of float64
        Symmetric, rows sum to zero; see :func:`cotan_laplacian`.

    Raises
    ------
    MeshError
        If the arrays are malformed.
    DegenerateError
        With ``degenerate="raise"``.

    Notes
    -----
    Sign: libigl's ``cotmatrix`` returns ``-W``.

    Examples
    --------
    >>> W = cotan_laplacian_intrinsic([[1, 1, 1]], [[0, 1, 2]], n_vertices=3)
    >>> np.round(W.toarray() * 2 * np.sqrt(3), 12)[0].tolist()
    [2.0, -1.0, -1.0]
    """
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    return _cotan_matrix(metric_intrinsic_unchecked(l, degenerate, Ff, n), Ff, n)
