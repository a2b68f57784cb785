r"""The connection Laplacian of the discrete Levi-Civita connection (SCOPE V1).

For complex tangent vectors ``z`` at the vertices (each in its vertex's
tangent basis, :mod:`ddgkit.geometry.tangent`),

.. math::

    z^H L z = \sum_{ij \in E} w_{ij}\, \lvert z_j - r_{ij} z_i \rvert^2,
    \qquad (L z)_i = \sum_{j} w_{ij}\,(z_i - r_{ji} z_j),

with :math:`w_{ij} = \tfrac12(\cot\alpha_{ij} + \cot\beta_{ij})` the weights of
ddgkit's PSD cotan matrix ``W`` and :math:`r_{ij} = e^{i\rho_{ij}}` the
transport from ``i`` to ``j``. ``L`` is Hermitian; where every
:math:`\rho_{ij}` vanishes it is ``W``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_count, as_lengths, as_mesh, mesh_function
from ..geometry.angles import corner_angles_of
from ..geometry.cotan import metric_cotangents
from ..geometry.metric import Degenerate, Metric, metric_intrinsic_unchecked, metric_unchecked
from ..geometry.tangent import TangentSpaces, face_side_twins, tangent_spaces_of
from ..mesh.edges import EdgeTopology
from .intrinsic_delaunay import DELAUNAY_TOL, flip_rounds_twins
from .laplacian import _cotan_matrix
from .mass import _mass

__all__ = ["connection_laplacian", "connection_laplacian_intrinsic"]

_NEXT = np.array([1, 2, 0])
_PREV = np.array([2, 0, 1])


def connection_matrix(
    m: Metric,
    F: IndexArray,
    n: int,
    rho: FloatArray,
    cot: FloatArray | None = None,
    W: sp.csr_array | None = None,
) -> sp.csr_array:
    """Hermitian ``L`` from a metric and the transport angles ``rho`` (m, 3) (not user API).

    Side ``(F[f,k], F[f,k+1])`` carries the half-cotangent of corner ``k+2``
    (``cot``: the metric's corner cotangents, if already computed). ``L`` has
    the sparsity pattern of ``W`` (``_cotan_matrix`` of the same metric, built
    here if not given): a compiled pass sums each side's entries into ``W``'s
    slots, O(m * valence); where a slot is missing (an explicit zero dropped),
    one COO -> CSR assembly instead.
    """
    c = metric_cotangents(m) if cot is None else cot
    wf = (0.5 * c[:, _PREV]).ravel()  # weight of the edge F[f,k] -> F[f,k+1]
    i = F.ravel()
    j = F[:, _NEXT].ravel()
    r = np.exp(1j * rho.ravel())
    Wp = _cotan_matrix(m, F, n) if W is None else W
    from .._kernels.tangent import connection_values

    re = np.zeros(Wp.nnz)
    im = np.zeros(Wp.nnz)
    w3 = np.ascontiguousarray(wf.reshape(-1, 3))
    bad = connection_values(
        np.ascontiguousarray(F, dtype=np.int64), w3, np.ascontiguousarray(np.cos(rho)),
        np.ascontiguousarray(np.sin(rho)), Wp.indptr, Wp.indices, re, im,
    ) if F.shape[0] else -1
    if bad < 0:
        return sp.csr_array((re + 1j * im, Wp.indices.copy(), Wp.indptr.copy()), shape=(n, n))
    r = np.exp(1j * rho.ravel())
    rows_ = np.concatenate([j, i, i, j])
    cols_ = np.concatenate([i, j, i, j])
    data = np.concatenate([-wf * r, -wf * np.conj(r), wf + 0j, wf + 0j])
    L = sp.coo_array((data, (rows_, cols_)), shape=(n, n)).tocsr()
    L.sum_duplicates()
    return sp.csr_array(L)


class ConnectionOperators(NamedTuple):
    """What the vector heat method needs of one triangulation (not user API)."""

    L: sp.csr_array
    """(n, n) complex connection Laplacian (unit frame: dimensionless)."""
    W: sp.csr_array
    """(n, n) cotan matrix of the same triangulation."""
    A: sp.csr_array
    """(n, n) lumped barycentric mass (unit frame)."""
    tangent: TangentSpaces
    """The tangent spaces of the triangulation (its faces ``F``)."""
    F: IndexArray
    """(k, 3) faces of the triangulation (flipped when robust)."""
    lengths: FloatArray
    """(k, 3) side lengths (units of the positions given)."""
    cot: FloatArray
    """(k, 3) corner cotangents."""
    n_flips: int
    """Intrinsic flips made (0 unless robust)."""
    input_tangent: TangentSpaces | None = None
    """When robust: the tangent spaces of the input triangulation."""
    signposts: FloatArray | None = None
    """When robust: (k, 3) the angle of each edge ``F[f,k] -> F[f,k+1]`` at ``F[f,k]``
    in the input's angle coordinate of that vertex (rescaled as ``input_tangent``)."""


def connection_operators(
    m: Metric, F: IndexArray, n: int, robust: bool, topo: EdgeTopology | None = None
) -> ConnectionOperators:
    """``L``, ``W``, ``A`` and tangent spaces, optionally of the intrinsic Delaunay triangulation.

    Not user API. ``robust``: flip the (non-boundary, manifold) edges of
    ``F`` to intrinsic Delaunay first (boundary edges stay), tracking the
    twins of the sides so that the fans of the flipped triangulation can be
    walked, and the angle of every edge in the input's tangent spaces (its
    signpost, carried through the flips). O(m + flips).
    """
    T = face_side_twins(F, n, m.keep, topo)
    flips = 0
    ts0 = sign = None
    if robust:
        ts0 = tangent_spaces_of(corner_angles_of(m), F, T, n, m.keep)
        sign = ts0.angles.copy()
    if ts0 is not None and F.shape[0]:
        raw = ts0.angles / ts0.scale[F]  # the angles before rescaling (flips keep the totals)
        l, Fn, T, flips = flip_rounds_twins(m.lengths, F, T, 1000, DELAUNAY_TOL, raw)
        m = Metric(l, m.scale, m.keep)
        F = Fn
        sign = raw * ts0.scale[F]
    ts = tangent_spaces_of(corner_angles_of(m), F, T, n, m.keep)
    cot = metric_cotangents(m)
    W = _cotan_matrix(m, F, n)
    L = connection_matrix(m, F, n, ts.transport, cot, W)
    A = _mass(m, F, n, "barycentric")
    return ConnectionOperators(
        L, sp.csr_array(W), sp.csr_array(A), ts, F, m.lengths * m.scale, cot, flips, ts0, sign
    )


@mesh_function
def connection_laplacian(
    V: ArrayLike, F: ArrayLike, *, degenerate: Degenerate = "mollify"
) -> sp.csr_array:
    r"""Connection Laplacian ``L`` on vertex tangent vectors (integrated, complex Hermitian).

    .. math::

        (L z)_i = \sum_{j \in N(i)} w_{ij}\,(z_i - r_{ji} z_j), \qquad
        L_{ii} = \sum_j w_{ij}, \quad L_{ij} = -w_{ij}\, r_{ji} = -w_{ij}\,\overline{r_{ij}},

    with :math:`w_{ij} = \tfrac12(\cot\alpha_{ij} + \cot\beta_{ij})` the
    weights of :func:`ddgkit.cotan_laplacian` and :math:`r_{ij} =
    e^{i\rho_{ij}}` the discrete Levi-Civita transport from ``i`` to ``j``
    (:func:`ddgkit.vertex_tangent_spaces`), so that
    :math:`z^H L z = \sum_{ij} w_{ij} \lvert z_j - r_{ij} z_i\rvert^2`.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles, consistently oriented and manifold.
    degenerate : {"mollify", "raise", "drop"}
        Policy for (nearly) zero-area faces, as in :func:`ddgkit.cotan_laplacian`.

    Returns
    -------
    L : (n, n) scipy.sparse.csr_array of complex128
        Hermitian; positive semi-definite when every weight is non-negative
        (e.g. an intrinsic Delaunay mesh); dimensionless. Its real part is not
        ``W`` in general: ``L`` equals ``W`` exactly where every transport is
        the identity, and on a flat mesh it is ``D^H W D`` with ``D`` the
        diagonal of the unit complex numbers that turn each vertex basis into
        one global frame. Its smallest eigenvalue is positive on a surface
        with curvature (no parallel field), unlike ``W``'s zero.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    NonManifoldError
        If a vertex's faces are not one consistently oriented fan (names it).

    See Also
    --------
    connection_laplacian_intrinsic : From edge lengths.
    ddgkit.vertex_tangent_spaces : The bases and the transport.
    ddgkit.VectorHeatSolver : Uses ``A + t L``.

    Notes
    -----
    Sign: like ``W`` this is the positive semi-definite form (geometry-central's
    ``vertexConnectionLaplacian``); the pointwise operator is ``A^{-1} L`` and
    the Bochner Laplacian is ``-A^{-1} L``.

    Cost: O(m) (the tangent-space walk and one COO -> CSR assembly).

    References
    ----------
    .. [1] F. Knöppel, K. Crane, U. Pinkall, P. Schröder. Globally optimal
           direction fields. ACM Transactions on Graphics 32(4), 2013.
    .. [2] N. Sharp, Y. Soliman, K. Crane. The vector heat method. ACM
           Transactions on Graphics 38(3), 2019.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    >>> L = connection_laplacian(V, F)
    >>> L.dtype, bool(abs(L - L.conj().T).max() == 0)
    (dtype('complex128'), True)
    >>> bool(np.linalg.eigvalsh(L.toarray()).min() > 0)
    True
    """
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    m = metric_unchecked(Vv, Ff, degenerate)
    ts = tangent_spaces_of(corner_angles_of(m), Ff, face_side_twins(Ff, n, m.keep), n, m.keep)
    return connection_matrix(m, Ff, n, ts.transport)


def connection_laplacian_intrinsic(
    lengths: ArrayLike, F: ArrayLike, *, n_vertices: int, degenerate: Degenerate = "mollify"
) -> sp.csr_array:
    """Connection Laplacian from per-face edge lengths alone (integrated, complex Hermitian).

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles, consistently oriented and manifold.
    n_vertices : int
        Number of vertices.
    degenerate : {"mollify", "raise", "drop"}
        Policy for faces that (nearly) violate the triangle inequality.

    Returns
    -------
    L : (n, n) scipy.sparse.csr_array of complex128
        As :func:`connection_laplacian`.

    Raises
    ------
    MeshError
        If the arrays are malformed.
    NonManifoldError
        If a vertex's faces are not one consistently oriented fan.

    See Also
    --------
    connection_laplacian

    Examples
    --------
    A regular tetrahedron with unit sides: each vertex's diagonal entry is
    the sum of its three edge weights, ``3 cot(60 deg)``.

    >>> F = [[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]]
    >>> L = connection_laplacian_intrinsic(np.ones((4, 3)), F, n_vertices=4)
    >>> bool(abs(L[0, 0] - np.sqrt(3)) < 1e-12)
    True
    """
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    m = metric_intrinsic_unchecked(l, degenerate, Ff, n)
    ts = tangent_spaces_of(corner_angles_of(m), Ff, face_side_twins(Ff, n, m.keep), n, m.keep)
    return connection_matrix(m, Ff, n, ts.transport)
