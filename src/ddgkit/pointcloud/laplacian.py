r"""The point-cloud Laplacian of Sharp and Crane (2020): tufted local Delaunay (SCOPE P2).

Construction, for points ``P`` (n, 3) and ``k`` neighbours (robust-laplacian's
``point_cloud_laplacian``, step by step):

1. the ``k`` nearest neighbours of each point, the point itself excluded
   (:func:`~ddgkit.pointcloud.k_nearest_neighbors`);
2. a normal per point: the least-variance direction of the neighbours about
   the point (as robust-laplacian; or the ``normals`` given);
3. the neighbours projected to the tangent plane, and the triangles of the
   planar Delaunay triangulation of the projected neighbourhood that contain
   the point (compiled, :mod:`ddgkit._kernels.pointcloud`); each point
   contributes its fan, so a triangle found by all three of its corners is
   there three times;
4. the union of the fans, each triangle with its multiplicity, is a
   nonmanifold triangle soup over the points; its edge lengths are mollified
   (the global rule of geometry-central: every length grows by
   :math:`\epsilon = \max(0, \max_f \delta - (l_a + l_b - l_c))`, with
   :math:`\delta` = ``mollify_factor`` times the mean edge length);
5. its tufted cover (every face twice, glued around each edge in the angular
   order of the faces about the edge) is flipped to intrinsic Delaunay
   (:mod:`ddgkit.operators.intrinsic_delaunay`'s compiled flips);
6. ``W`` and the lumped (barycentric) mass ``A`` of the cover, halved for the
   double cover and divided by 3, since every triangle appears up to three
   times.

``W`` is the PSD stiffness matrix (every off-diagonal entry ``<= 0``), ``A``
the integrated lumped mass, ``L = A^{-1} W`` the pointwise operator (SCOPE
S15 conventions).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_nonnegative, to_array
from ..errors import MeshError
from ..geometry.metric import Metric
from ..operators.intrinsic_delaunay import DELAUNAY_TOL, LaplaceOperators, laplace_operators
from .points import _knn, _pca, as_points, check_neighbors

__all__ = [
    "PointCloudTriangulation",
    "point_cloud_triangles",
    "point_cloud_triangulation",
    "point_cloud_laplacian",
]

#: a projected neighbour this close to its point (relative to the farthest) is
#: nudged along x before triangulating (robust-laplacian's rule)
NEAR_ORIGIN_SHIFT = 1e-6
#: the operators of the cover are divided by this: 2 (the cover is double) times 3
#: (a triangle is found by up to three of its corners)
COVER_MULTIPLICITY = 6.0


class PointCloudTriangulation(NamedTuple):
    """The flipped tufted cover of a point cloud's local triangles.

    See :func:`point_cloud_triangulation`.
    """

    lengths: FloatArray
    """(2m, 3) side lengths of the cover's faces, column ``k`` opposite corner ``k``."""
    F: IndexArray
    """(2m, 3) faces of the intrinsic Delaunay cover (indices into ``P``)."""
    n_flips: int
    """Edge flips made."""


def _normals_in(N: ArrayLike, n: int) -> FloatArray:
    A = to_array(N, "normals", MeshError)
    if A.shape != (n, 3):
        raise MeshError(f"`normals` must have shape ({n}, 3), got {A.shape}")
    A = np.array(A, dtype=np.float64, order="C", copy=True)
    nrm = np.linalg.norm(A, axis=1)
    bad = ~(np.isfinite(nrm) & (nrm > 0))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise MeshError(f"`normals`: normal {i} is zero or not finite ({A[i].tolist()})",
                        vertex=i)
    return A / nrm[:, None]


def _fans(P: FloatArray, idx: IndexArray, N: FloatArray) -> IndexArray:
    """The union of the local Delaunay fans, point by point, counter-clockwise about ``N``."""
    from .._kernels.pointcloud import local_fans, project_neighbors

    n, k = idx.shape
    X = np.empty((n, k, 2))
    project_neighbors(P, idx, np.ascontiguousarray(N), X)
    tri = np.empty((n, k, 2), dtype=np.int64)
    cnt = np.empty(n, dtype=np.int64)
    local_fans(X, NEAR_ORIGIN_SHIFT, tri, cnt)
    own = np.repeat(np.arange(n, dtype=np.int64), cnt)
    sel = tri[np.arange(k)[None, :] < cnt[:, None]]
    F = np.empty((own.size, 3), dtype=np.int64)
    F[:, 0] = own
    F[:, 1] = idx[own, sel[:, 0]]
    F[:, 2] = idx[own, sel[:, 1]]
    return F


def _setup(
    P: ArrayLike, n_neighbors: int, normals: ArrayLike | None
) -> tuple[FloatArray, IndexArray]:
    X = as_points(P, min_points=3)
    k = check_neighbors(n_neighbors, X.shape[0])
    idx = _knn(X, k).indices
    N = _pca(X, idx, centroid=False) if normals is None else _normals_in(normals, X.shape[0])
    return X, _fans(X, idx, N)


def point_cloud_triangles(
    P: ArrayLike, *, n_neighbors: int = 30, normals: ArrayLike | None = None
) -> IndexArray:
    r"""The union of the local Delaunay triangles of a point cloud (a triangle soup).

    For each point ``i`` (in order), the triangles ``(i, a, b)`` of the planar
    Delaunay triangulation of its ``n_neighbors`` nearest neighbours projected
    to its tangent plane that contain ``i``, counter-clockwise about its normal.

    Parameters
    ----------
    P : (n, 3) array_like of float
        Points (finite, distinct).
    n_neighbors : int
        Neighbours per point, the point itself not counted (robust-laplacian's
        ``n_neighbors``); ``2 <= n_neighbors <= n - 1``.
    normals : (n, 3) array_like of float, optional
        Tangent planes' normals (e.g. :func:`~ddgkit.pointcloud.pca_normals`,
        oriented). Default: the least-variance direction of the neighbours
        about the point, with the sign LAPACK gives.

    Returns
    -------
    F : (m, 3) numpy.ndarray of int64
        Triangles, about ``6 n`` of them; a triangle appears once per corner
        whose fan holds it (up to three times). Not a manifold mesh.

    Raises
    ------
    MeshError
        On invalid points (NaN, duplicates, fewer than 3) or normals.
    ParameterError
        If ``n_neighbors`` is out of range.

    Notes
    -----
    O(n k log n): one tree query, a batched 3x3 eigensolve, and per point a
    compiled convex hull of ``k + 1`` points (the Delaunay fan of the origin
    is dual to the hull of the inverted neighbours, module
    :mod:`ddgkit._kernels.pointcloud`).

    Examples
    --------
    >>> import numpy as np
    >>> P = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0.0]])
    >>> F = point_cloud_triangles(P, n_neighbors=4, normals=np.tile([0, 0, 1.0], (5, 1)))
    >>> F[:4].tolist()          # the fan of the centre point 0, counter-clockwise about +z
    [[0, 2, 3], [0, 3, 4], [0, 4, 1], [0, 1, 2]]
    """
    return _setup(P, n_neighbors, normals)[1]


def _cover(
    P: FloatArray, F: IndexArray, factor: float, order: str = "canonical"
) -> tuple[FloatArray, IndexArray, IndexArray]:
    """Mollified lengths, the tufted cover's faces and twins.

    Around each edge the faces are glued in their angular order about the
    edge. Faces at equal angles (the copies of one triangle) are ordered by
    index, about the axis from the edge's lower to its higher vertex
    (``order="canonical"``: independent of the faces' orientations and of the
    order within a fan, so of the normals' signs), or as geometry-central's
    ``buildIntrinsicTuftedCover`` does (``order="geometry-central"``: the axis
    along the edge's first side, the first face first, then the others
    backwards), which the cross-check against robust-laplacian's
    ``mesh_laplacian`` uses.
    """
    from .._kernels.pointcloud import tufted_cover

    m = F.shape[0]
    l = np.empty((m, 3))
    T = np.full(6 * m, -1, dtype=np.int64)
    tufted_cover(np.ascontiguousarray(F, dtype=np.int64), P, float(factor),
                 order == "geometry-central", l, T)
    Fc = np.ascontiguousarray(np.concatenate([F, F[:, [0, 2, 1]]]), dtype=np.int64)
    lc = np.ascontiguousarray(np.concatenate([l, l[:, [0, 2, 1]]]))
    return lc, Fc, T


def _flipped(P: FloatArray, F: IndexArray, factor: float, order: str) -> PointCloudTriangulation:
    """The intrinsic Delaunay tufted cover of a triangle soup over ``P`` (compiled flips)."""
    from .._kernels.flips import flip_to_delaunay

    lc, Fc, T = _cover(P, F, factor, order)
    k = flip_to_delaunay(lc, Fc, T, DELAUNAY_TOL, 1000 * max(1, Fc.shape[0]), np.empty(0))
    if k < 0:  # Lawson's flips terminate; the cap only guards against surprises
        raise MeshError("intrinsic Delaunay flipping of the point cloud's cover did not finish")
    return PointCloudTriangulation(lc, Fc, int(k))


def soup_operators(
    P: FloatArray, F: IndexArray, factor: float, order: str = "canonical"
) -> LaplaceOperators:
    """Steps 4-6 on a given soup (not user API; the cross-check's entry point)."""
    return cover_operators(_flipped(P, F, factor, order), P.shape[0])


def _triangulation(
    P: ArrayLike, n_neighbors: int, mollify_factor: float, normals: ArrayLike | None
) -> tuple[PointCloudTriangulation, int]:
    fac = as_nonnegative(mollify_factor, "mollify_factor")
    X, F = _setup(P, n_neighbors, normals)
    return _flipped(X, F, fac, "canonical"), X.shape[0]


def point_cloud_triangulation(
    P: ArrayLike,
    *,
    n_neighbors: int = 30,
    mollify_factor: float = 1e-5,
    normals: ArrayLike | None = None,
) -> PointCloudTriangulation:
    r"""The intrinsic Delaunay tufted cover of a point cloud's local triangles.

    Steps 1-5 of the module docstring: the faces and lengths on which
    :func:`point_cloud_laplacian` (and the heat method on points) are built.
    Any ``*_intrinsic`` function of ddgkit takes them, with ``n_vertices=n``;
    divide integrated quantities by 6 (:data:`COVER_MULTIPLICITY`).

    Parameters
    ----------
    P : (n, 3) array_like of float
        Points.
    n_neighbors : int
        Neighbours per point, the point not counted.
    mollify_factor : float
        Mollification ``delta`` relative to the mean edge length (``>= 0``).
    normals : (n, 3) array_like of float, optional
        Tangent planes (default: see :func:`point_cloud_triangles`).

    Returns
    -------
    PointCloudTriangulation
        ``lengths`` (2m, 3) in units of ``P``, ``F`` (2m, 3) and ``n_flips``.

    Raises
    ------
    MeshError
        On invalid points or normals.
    ParameterError
        If ``n_neighbors`` or ``mollify_factor`` is out of range.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, _ = ddg.icosphere(subdivisions=2)
    >>> tri = point_cloud_triangulation(V, n_neighbors=8)
    >>> bool(tri.F.shape[0] % 2 == 0 and tri.lengths.min() > 0)
    True
    """
    return _triangulation(P, n_neighbors, mollify_factor, normals)[0]


def cover_operators(tri: PointCloudTriangulation, n: int) -> LaplaceOperators:
    """``W`` and lumped ``A`` of a :class:`PointCloudTriangulation` (not user API)."""
    keep = np.ones(tri.F.shape[0], dtype=bool)
    ops = laplace_operators(Metric(tri.lengths, 1.0, keep), tri.F, n, "barycentric", "tufted")
    third = 1.0 / 3.0
    return LaplaceOperators(sp.csr_array(ops.W * third), sp.csr_array(ops.A * third))


def point_cloud_laplacian(
    P: ArrayLike,
    *,
    n_neighbors: int = 30,
    mollify_factor: float = 1e-5,
    normals: ArrayLike | None = None,
) -> LaplaceOperators:
    r"""Point-cloud Laplacian ``W`` and lumped mass ``A`` (Sharp and Crane 2020).

    The cotan stiffness matrix and barycentric mass of the intrinsic
    Delaunay tufted cover of the local Delaunay triangles (module
    docstring), divided by 6 (2 for the double cover, 3 because each
    triangle is found by up to three points):

    .. math::

        (W u)_i = \frac{1}{6} \cdot \frac12 \sum_{ij \in \tilde E}
        (\cot\tilde\alpha_{ij} + \cot\tilde\beta_{ij})(u_i - u_j), \qquad
        A_{ii} = \frac16 \sum_{\tilde f \ni i} \frac{|\tilde f|}{3}.

    Parameters
    ----------
    P : (n, 3) array_like of float
        Points (finite, distinct, at least 3).
    n_neighbors : int
        Neighbours per point, the point itself not counted (as
        robust-laplacian's ``n_neighbors``, default 30).
    mollify_factor : float
        Intrinsic mollification relative to the mean edge length
        (robust-laplacian's default ``1e-5``); 0 switches it off.
    normals : (n, 3) array_like of float, optional
        Tangent planes' normals. Default: as robust-laplacian, the
        least-variance direction of the neighbours about the point.

    Returns
    -------
    LaplaceOperators
        ``W`` (n, n) csr_array: integrated, dimensionless, symmetric, PSD,
        rows summing to zero, every off-diagonal entry ``<= 1e-12 / 12``
        (non-negative weights: the maximum principle holds). ``A`` (n, n)
        diagonal csr_array, integrated (units of ``P`` squared); its trace
        approximates the surface area. ``L = A^{-1} W`` is pointwise
        (``Δ = -L``). A point in no triangle has a zero row in both.

    Raises
    ------
    MeshError
        On NaN / infinite coordinates, duplicate points (named), fewer than
        3 points, or bad normals.
    ParameterError
        If ``n_neighbors`` is below 2 or not below the number of points,
        or ``mollify_factor < 0``.

    See Also
    --------
    point_cloud_triangles, point_cloud_triangulation,
    ddgkit.intrinsic_delaunay_laplacian

    Notes
    -----
    Sign: ``W`` is PSD like robust-laplacian's ``L`` (libigl's convention is ``-W``).

    Against robust-laplacian 1.1.0 (``point_cloud_laplacian(P,
    mollify_factor, n_neighbors)``). Steps 4-6 are the same computation:
    glued in geometry-central's order (``soup_operators(...,
    "geometry-central")``), ddgkit's operators of a triangle soup equal
    ``robust_laplacian.mesh_laplacian(P, F) / 3`` to 1e-15 relative (test
    ``test_pointcloud_laplacian.py``). ddgkit's own order differs only for
    faces at equal angles about an edge (the copies of one triangle): they are
    glued in index order about the edge's low-to-high axis, so that the
    operator does not depend on the normals' signs or on the order of the
    triangles within a fan (geometry-central's order does, and
    robust-laplacian leaves both to Eigen's SVD and the jc_voronoi sweep: the
    reordering of one fan changes its result by 0.6 %, measured). Steps 1-3
    agree in the neighbours (the point itself not counted), the normal
    (least variance about the point), the projection and the near-origin
    nudge; robust-laplacian's fan is every ``(i, a, b)`` with ``ia``, ``ib``
    and ``ab`` Voronoi-adjacent, which besides the Delaunay fan includes a few
    large triangles over hull edges of the neighbourhood, overlapping the fan;
    ddgkit takes the Delaunay fan. So the matrices are not equal entrywise
    (10k Fibonacci points of the unit sphere: 7.8 % of the largest entry
    apart, total mass 0.04 %), but are the same operator to the accuracy of
    either: the first 25 eigenvalues agree to 0.05 % (ddgkit's within 0.27 %
    of ``l (l + 1)``, robust-laplacian's within 0.32 %). Also measured:
    robust-laplacian 1.1.0's total mass on 30k or more random points of the
    unit sphere is about half of 4 pi (8.50 at 30k, 6.87 at 100k), ddgkit's
    is 4 pi to 0.01 %.

    Cost O(n k log n) for the neighbourhoods and fans plus the flips
    (compiled), and O(m log m) sorting for the cover with ``m ~ 6 n``
    triangles.

    References
    ----------
    .. [1] N. Sharp, K. Crane. A Laplacian for nonmanifold triangle meshes.
           Computer Graphics Forum 39(5), 2020.

    Examples
    --------
    >>> import numpy as np
    >>> import ddgkit as ddg
    >>> V, _ = ddg.icosphere(radius=1.0, subdivisions=3)
    >>> W, A = point_cloud_laplacian(V, n_neighbors=10)
    >>> round(float(A.sum()), 2)            # area of the unit sphere: 4 pi = 12.57
    12.51
    >>> bool(abs(W @ np.ones(len(V))).max() < 1e-12)
    True
    """
    tri, n = _triangulation(P, n_neighbors, mollify_factor, normals)
    return cover_operators(tri, n)
