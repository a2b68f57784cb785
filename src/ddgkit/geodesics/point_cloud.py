r"""Geodesic distance on point clouds by the heat method (SCOPE P3).

The heat method of Crane, Weischedel and Wardetzky (2013) run on the
intrinsic Delaunay tufted cover of the point cloud's local triangles
(:func:`ddgkit.pointcloud.point_cloud_triangulation`), the triangulation whose
operators are :func:`ddgkit.pointcloud.point_cloud_laplacian`'s ``W`` and
``A``. Choice: potpourri3d's ``PointCloudHeatSolver`` builds its gradient in
each point's tangent plane from the local triangulation; here the gradient
is the FEM gradient on the faces of that same cover (each face in its own
intrinsic layout), so the heat flow, the gradient, the divergence and the
Poisson matrix all come from one triangulation and the divergence is exactly
the adjoint of the gradient with ``W = div grad``.
"""

from __future__ import annotations

from typing import cast

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph

from .._typing import ArrayLike, FloatArray
from .._validate import as_indices, as_positive
from ..errors import DegenerateError
from ..operators.fem import hat_gradients_intrinsic
from ..pointcloud.laplacian import COVER_MULTIPLICITY, cover_operators, point_cloud_triangulation
from ..solvers import Backend, SPDSolver, choose_backend

__all__ = ["PointCloudHeatSolver", "point_cloud_heat_distance"]


class PointCloudHeatSolver:
    r"""Geodesic distance on a point cloud by the heat method, factorisations reused.

    For sources ``S``,

    .. math::

        (A + tW)\,u = \delta_S, \qquad
        X_f = -\frac{\nabla u|_f}{\lVert \nabla u|_f \rVert}, \qquad
        W \phi = -\operatorname{div} X,

    on the faces ``f`` of the point cloud's intrinsic Delaunay tufted cover,
    with ``W``, ``A`` of :func:`~ddgkit.pointcloud.point_cloud_laplacian`
    (PSD stiffness, lumped mass) and the integrated divergence of the
    cover divided by 6 as they are. The distance is ``phi`` shifted so that
    its minimum over the sources (per connected piece) is 0.

    Parameters
    ----------
    P : (n, 3) array_like of float
        Points (finite, distinct).
    n_neighbors : int
        Neighbours of the local triangulations (the point not counted).
    t : float, optional
        Diffusion time (length squared). Default ``h**2``, ``h`` the mean edge
        length of the cover (Crane et al.'s choice).
    mollify_factor : float
        Intrinsic mollification, relative to the mean edge length.
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation backend.

    Attributes
    ----------
    W, A : scipy.sparse.csr_array
        The operators (as ``point_cloud_laplacian``).
    t : float
        The diffusion time used.

    Raises
    ------
    MeshError
        On invalid points (NaN, duplicates named).
    ParameterError
        On a bad ``n_neighbors``, ``t`` or ``mollify_factor``.
    DegenerateError
        If a point is in no local triangle (its neighbours are collinear in
        its tangent plane), naming it.

    See Also
    --------
    point_cloud_heat_distance, ddgkit.HeatMethodDistanceSolver

    Notes
    -----
    Precomputation: the triangulation (``point_cloud_laplacian``'s cost) and
    two sparse Cholesky factorisations; each query two solves and a compiled
    pass over the faces. Against potpourri3d's ``PointCloudHeatSolver`` see
    ``tests/test_pointcloud_heat.py`` (measured agreement there).

    References
    ----------
    .. [1] K. Crane, C. Weischedel, M. Wardetzky. Geodesics in heat. ACM
           Transactions on Graphics 32(5), 2013.
    .. [2] N. Sharp, K. Crane. A Laplacian for nonmanifold triangle meshes.
           Computer Graphics Forum 39(5), 2020.

    Examples
    --------
    >>> import numpy as np
    >>> import ddgkit as ddg
    >>> V, _ = ddg.icosphere(radius=1.0, subdivisions=3)
    >>> s = PointCloudHeatSolver(V, n_neighbors=12)
    >>> d = s.distance(0)
    >>> far = int(np.argmin(V @ V[0]))              # the antipode, at distance pi
    >>> bool(d[0] == 0 and abs(d[far] - np.pi) < 0.1)
    True
    """

    def __init__(
        self,
        P: ArrayLike,
        *,
        n_neighbors: int = 30,
        t: float | None = None,
        mollify_factor: float = 1e-5,
        backend: Backend = "auto",
    ) -> None:
        self._backend = cast(Backend, choose_backend(backend, few_solves=True))
        tt = None if t is None else as_positive(t, "t")
        tri = point_cloud_triangulation(P, n_neighbors=n_neighbors, mollify_factor=mollify_factor)
        n = int(np.asarray(P).shape[0])
        self._n = n
        W, A = cover_operators(tri, n)
        a = A.diagonal()
        if not (a > 0).all():
            i = int(np.flatnonzero(~(a > 0))[0])
            raise DegenerateError(
                f"point {i} is in no local triangle (its neighbours are collinear in its "
                "tangent plane); it has no area and no heat flows to it",
                vertex=i,
            )
        self._W, self._A = W, A
        self._F = tri.F
        G, area = hat_gradients_intrinsic(tri.lengths)
        self._hat = (G, area / COVER_MULTIPLICITY)
        h = float(np.mean(tri.lengths))
        self._t = h * h if tt is None else tt
        ncomp, self._labels = csgraph.connected_components(W, directed=False)
        self._ncomp = int(ncomp)
        M = sp.csr_array(A + self._t * W)
        self._heat = SPDSolver(M, symmetry_rtol=np.inf, backend=self._backend)
        self._poisson = SPDSolver(
            W, nullspace="constant", symmetry_rtol=np.inf, backend=self._backend,
            ordering=self._heat.ordering,
        )

    @property
    def W(self) -> sp.csr_array:
        """The stiffness matrix (PSD, as :func:`~ddgkit.pointcloud.point_cloud_laplacian`)."""
        return self._W

    @property
    def A(self) -> sp.csr_array:
        """The lumped mass matrix (units of ``P`` squared)."""
        return self._A

    @property
    def t(self) -> float:
        """The diffusion time."""
        return self._t

    def __repr__(self) -> str:
        return f"PointCloudHeatSolver(n={self._n}, t={self._t:.4g})"

    def distance(self, sources: ArrayLike) -> FloatArray:
        r"""Geodesic distance from the nearest of ``sources`` (pointwise).

        Parameters
        ----------
        sources : int or (s,) array_like of int
            Source points.

        Returns
        -------
        d : (n,) numpy.ndarray of float64
            Distance in units of ``P``, 0 at the sources; ``+inf`` at points
            on a piece of the cloud without a source.

        Raises
        ------
        ParameterError
            If a source is out of range (names ``sources`` and the point).

        Examples
        --------
        >>> import ddgkit as ddg
        >>> V, _ = ddg.icosphere(radius=1.0, subdivisions=2)
        >>> d = PointCloudHeatSolver(V, n_neighbors=10).distance([0, 5])
        >>> bool(d.min() == 0.0 and d.max() < 3.3)
        True
        """
        from .._kernels.geometry import heat_poisson_rhs  # compiled, fused

        src = np.unique(as_indices(sources, self._n, name="sources"))
        rhs = np.zeros(self._n)
        rhs[src] = 1.0
        u = self._heat.solve(rhs, check_finite=False)
        tiny = np.finfo(np.float64).tiny
        b = heat_poisson_rhs(u, self._F, *self._hat, self._n, tiny)
        phi = self._poisson.solve(b, check_finite=False)
        lab = self._labels
        low = np.full(self._ncomp, np.inf)
        np.minimum.at(low, lab[src], phi[src])
        d = phi - low[lab]
        d[~np.isfinite(low[lab])] = np.inf
        return d


def point_cloud_heat_distance(
    P: ArrayLike, sources: ArrayLike, *, n_neighbors: int = 30, t: float | None = None
) -> FloatArray:
    """Heat-method geodesic distance on a point cloud (one-off :class:`PointCloudHeatSolver`).

    Parameters
    ----------
    P : (n, 3) array_like of float
        Points.
    sources : int or (s,) array_like of int
        Source points.
    n_neighbors : int
        Neighbours of the local triangulations.
    t : float, optional
        Diffusion time (default ``h**2``).

    Returns
    -------
    d : (n,) numpy.ndarray of float64
        Distance (units of ``P``), 0 at the sources.

    Raises
    ------
    MeshError
        On invalid points.
    ParameterError
        On bad sources or options.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, _ = ddg.icosphere(radius=1.0, subdivisions=2)
    >>> d = point_cloud_heat_distance(V, 0, n_neighbors=10)
    >>> float(d[0])
    0.0
    """
    return PointCloudHeatSolver(P, n_neighbors=n_neighbors, t=t).distance(sources)
