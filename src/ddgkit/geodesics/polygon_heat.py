r"""The heat method on polygon meshes, with the polygon Laplacian (SCOPE P5)."""

from __future__ import annotations

from typing import cast

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from .._typing import ArrayLike, FloatArray
from .._validate import as_indices, as_positive
from ..mesh.polygons import PolygonMesh
from ..operators.fem import divergence_operator, gradient_operator
from ..operators.polygon import polygon_operators
from ..solvers import Backend, SPDSolver, add_diagonal, choose_backend

__all__ = ["PolygonHeatSolver", "polygon_heat_distance"]


class PolygonHeatSolver:
    r"""Geodesic distance on a polygon mesh by the heat method, factorisations reused.

    With the polygon Laplacian ``W``, lumped mass ``M`` and prolongation
    ``P`` of :func:`~ddgkit.polygon_operators` (Bunge et al. 2020), for
    sources ``S``:

    1. heat: :math:`(M + t W)\, u = \delta_S`;
    2. on the refined triangle mesh, :math:`X = -\nabla (P u) / |\nabla (P u)|`
       per triangle (the FEM gradient of :func:`~ddgkit.gradient_operator`);
    3. Poisson: :math:`W \phi = P^\top (\nabla \cdot X)` (the integrated FEM
       divergence of the refined mesh, restricted by :math:`P^\top`), and
       :math:`d = \phi - \min_S \phi`.

    The gradient and divergence are those of the refined mesh, as in the
    paper's Sec. 5; its Laplacian restricted by ``P`` is ``W``, so step 3 is
    the exact Galerkin restriction of the triangle heat method's Poisson
    problem to the span of ``P``.

    Parameters
    ----------
    mesh : PolygonMesh
        The polygon mesh.
    t : float, optional
        Diffusion time (length squared); default :math:`h^2` with ``h`` the
        mean polygon edge length.
    backend : {"auto", "cholmod", "superlu", ...}
        Sparse factorisation (see :class:`~ddgkit.SPDSolver`).

    Raises
    ------
    MeshError
        If ``mesh`` is not a :class:`PolygonMesh`.
    ParameterError
        If ``t`` is not positive.

    See Also
    --------
    polygon_heat_distance, HeatMethodDistanceSolver

    Notes
    -----
    Boundaries get the Neumann condition (natural for both solves). The
    construction is O(c) plus two sparse factorisations of ``n x n``
    matrices; a query is two back-substitutions and O(c) work.

    References
    ----------
    .. [1] K. Crane, C. Weischedel, M. Wardetzky. Geodesics in heat. ACM TOG
       32(5), 2013.
    .. [2] A. Bunge, P. Herholz, M. Kazhdan, M. Botsch. Polygon Laplacian
       made simple. Computer Graphics Forum 39(2), 2020.

    Examples
    --------
    >>> import numpy as np, ddgkit as ddg
    >>> P = ddg.quad_sphere(1.0, 8)
    >>> d = ddg.PolygonHeatSolver(P).distance(0)
    >>> bool(d[0] == 0.0 and abs(d.max() - np.pi) < 0.1)
    True
    """

    def __init__(self, mesh: PolygonMesh, *, t: float | None = None,
                 backend: Backend = "auto") -> None:
        P = mesh
        ops = polygon_operators(P)
        self._n = n = P.n_vertices
        self._backend = cast(Backend, choose_backend(backend, few_solves=True))
        if t is None:
            E = P.edges
            h = float(np.linalg.norm(P.V[E[:, 0]] - P.V[E[:, 1]], axis=1).mean()) if E.size \
                else 1.0
            tt = h * h
        else:
            tt = as_positive(t, "t")
        self._t = tt
        self._ops = ops
        m = ops.mass.copy()
        used = np.zeros(n, dtype=bool)
        used[P.indices] = True
        m[~used] = 1.0  # no face: keep M + t W definite
        self._used = used
        self._W = ops.W
        self._heat = SPDSolver(add_diagonal(ops.W, m, scale=tt),
                               symmetry_rtol=np.inf, backend=self._backend)
        # W has the sparsity pattern of M + tW (with the diagonals of unused vertices):
        # its fill-reducing order serves
        self._poisson = SPDSolver(ops.W, nullspace="constant", backend=self._backend,
                                  symmetry_rtol=np.inf, ordering=self._heat.ordering)
        self._grad = gradient_operator(ops.V_refined, ops.F_refined)
        self._div = divergence_operator(ops.V_refined, ops.F_refined)
        _, self._labels = connected_components(ops.W, directed=False)

    @property
    def t(self) -> float:
        """The diffusion time."""
        return self._t

    @property
    def W(self) -> sp.csr_array:
        """The polygon Laplacian (stiffness) used."""
        return self._W

    def __repr__(self) -> str:
        return f"PolygonHeatSolver(n={self._n}, t={self._t:.3g}, backend={self._backend!r})"

    def distance(self, sources: ArrayLike) -> FloatArray:
        r"""Geodesic distance from the nearest of ``sources`` (pointwise).

        Parameters
        ----------
        sources : int or (s,) array_like of int
            Source vertices.

        Returns
        -------
        d : (n,) numpy.ndarray of float64
            0 at the sources, in units of ``V``; ``+inf`` on pieces with no
            source and at vertices no face uses.

        Raises
        ------
        ParameterError
            If a source is out of range.

        Examples
        --------
        >>> import ddgkit as ddg
        >>> s = ddg.PolygonHeatSolver(ddg.quad_grid(4, 4))
        >>> round(float(s.distance(0)[24]), 1)  # the opposite corner, sqrt(2)
        1.4
        """
        src = np.unique(as_indices(sources, self._n, name="sources"))
        rhs = np.zeros(self._n)
        rhs[src] = 1.0
        u = self._heat.solve(rhs, check_finite=False)
        uT = self._ops.prolongation @ u
        g = (self._grad @ uT).reshape(-1, 3)
        norm = np.linalg.norm(g, axis=1)
        tiny = np.finfo(np.float64).tiny
        X = np.where(norm[:, None] > tiny, -g / np.maximum(norm, tiny)[:, None], 0.0)
        b = self._ops.prolongation.T @ -(self._div @ X.ravel())
        phi = self._poisson.solve(b, check_finite=False)
        lab = self._labels
        low = np.full(int(lab.max()) + 1 if lab.size else 0, np.inf)
        np.minimum.at(low, lab[src], phi[src])
        d = phi - low[lab]
        d[~np.isfinite(low[lab]) | ~self._used] = np.inf
        d[src] = 0.0
        return d


def polygon_heat_distance(mesh: PolygonMesh, sources: ArrayLike, *,
                          t: float | None = None) -> FloatArray:
    """Heat-method geodesic distance on a polygon mesh (see :class:`PolygonHeatSolver`).

    Parameters
    ----------
    mesh : PolygonMesh
        The polygon mesh.
    sources : int or (s,) array_like of int
        Source vertices.
    t : float, optional
        Diffusion time; default the squared mean edge length.

    Returns
    -------
    d : (n,) numpy.ndarray of float64
        Distance (pointwise), 0 at the sources.

    Raises
    ------
    MeshError
        If ``mesh`` is not a :class:`PolygonMesh`.
    ParameterError
        For a bad source or ``t``.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> d = ddg.polygon_heat_distance(ddg.quad_torus(), 0)
    >>> float(d[0])
    0.0
    """
    return PolygonHeatSolver(mesh, t=t).distance(sources)
