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

The same solver carries the vector heat method on points (Sharp, Soliman and
Crane 2019, as potpourri3d's ``PointCloudHeatSolver``): parallel transport,
scalar extension and the (affine) logarithmic map, with the connection
Laplacian of the cover's weights ``W_ij`` times the rotations between
neighbouring tangent frames (:func:`ddgkit.pointcloud.point_tangent_bases`).
Choice: one class rather than a sibling, since the vector queries reuse its
``W``, ``A``, ``t`` and the factorisation of ``A + tW`` (extension, the log
map's weight), and its distance (the log map's ``"heat_distance"`` lengths);
the frames and the complex factorisation are built at the first vector query,
so distance-only use pays nothing for them. The factorisations by level and
the fallback where the heat underflows are
the mesh solver's own code (``HeatLevels`` in :mod:`ddgkit.geodesics.vector_heat`).
"""

from __future__ import annotations

from typing import Literal, cast

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_indices, as_option, as_positive
from ..errors import DegenerateError, ParameterError
from ..geometry.tangent import TangentBases, tangent_to_complex_unchecked
from ..operators.fem import hat_gradients_intrinsic
from ..pointcloud.laplacian import COVER_MULTIPLICITY, cover_operators, point_cloud_triangulation
from ..pointcloud.points import tangent_bases_unchecked
from ..solvers import Backend, SPDSolver, add_diagonal, choose_backend
from .vector_heat import TANGENT_RTOL, HeatLevels, source_vectors

__all__ = ["PointCloudHeatSolver", "point_cloud_heat_distance"]

PointLogMapStrategy = Literal["affine", "heat_distance"]
_STRATEGIES = ("affine", "heat_distance")


def frame_rotations(B: TangentBases, i: IndexArray, j: IndexArray) -> np.ndarray:
    r"""Unit complex ``r`` with ``z_i = r z_j``: vectors of ``j`` carried to ``i`` (not user API).

    The rotation of space about :math:`n_j \times n_i` that takes the normal
    :math:`n_j` to :math:`n_i` (the least rotation; geometry-central's point
    cloud transport), applied to ``j``'s frame and read in ``i``'s:
    ``r = R e1_j . e1_i + 1j R e1_j . e2_i`` with Rodrigues' formula
    :math:`R u = c\,u + v \times u + v\,(v \cdot u) / (1 + c)`,
    :math:`v = n_j \times n_i`, :math:`c = n_j \cdot n_i`. Opposite normals
    (``c <= -1 + 1e-12``) turn by pi about ``e1_j``. Exactly
    ``frame_rotations(B, j, i) == conj(frame_rotations(B, i, j))`` up to rounding.
    """
    a, b, u = B.normals[j], B.normals[i], B.e1[j]
    c = np.einsum("ij,ij->i", a, b)
    v = np.cross(a, b)
    flip = c <= -1.0 + 1e-12
    den = np.where(flip, 1.0, 1.0 + c)
    Ru = c[:, None] * u + np.cross(v, u) + v * (np.einsum("ij,ij->i", v, u) / den)[:, None]
    Ru[flip] = u[flip]
    r = np.einsum("ij,ij->i", Ru, B.e1[i]) + 1j * np.einsum("ij,ij->i", Ru, B.e2[i])
    size = np.abs(r)
    return np.where(size > 0, r / np.where(size > 0, size, 1.0), 1.0)


class PointCloudHeatSolver(HeatLevels):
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
    bases : TangentBases
        The points' tangent frames (of the vector queries' complex numbers).
    L : scipy.sparse.csr_array
        The connection Laplacian (complex Hermitian).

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
    point_cloud_heat_distance, ddgkit.HeatMethodDistanceSolver, ddgkit.VectorHeatSolver

    Notes
    -----
    Precomputation: the triangulation (``point_cloud_laplacian``'s cost) and
    two sparse Cholesky factorisations; each query two solves and a compiled
    pass over the faces. Against potpourri3d's ``PointCloudHeatSolver`` see
    ``tests/test_pointcloud_heat.py`` (measured agreement there).

    Vector heat queries (:meth:`transport`, :meth:`extend`, :meth:`log_map`):
    far from the sources the heat decays like :math:`e^{-d/\sqrt t}` and
    underflows float64 at about :math:`645\sqrt t`; there a query is solved
    again with ``64 t``, ``64**2 t``, ... (each flow factorised at its first
    use and kept) and every point takes the first that reaches it, as
    :class:`ddgkit.VectorHeatSolver` does. Only where the diffused vectors
    cancel for every ``t`` up to the cloud's total edge length does a query
    raise :class:`DDGError` naming the point. :meth:`distance` (and so the
    log map's ``"heat_distance"`` lengths) has no such fallback.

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
        self._P = np.array(P, dtype=np.float64, order="C")  # validated by the triangulation
        n = int(self._P.shape[0])
        self._n = n
        self._k = int(n_neighbors)
        self._bases: TangentBases | None = None
        self._L: sp.csr_array | None = None
        self._offsets: sp.csr_array | None = None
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
        ncomp, labels = csgraph.connected_components(W, directed=False)
        self._ncomp = int(ncomp)
        M = add_diagonal(W, A.diagonal(), scale=self._t)
        self._heat = SPDSolver(M, symmetry_rtol=np.inf, backend=self._backend)
        # the vector heat method's flows by level (shared with VectorHeatSolver): level 0
        # is this t, and its scalar flow this factorisation
        self._tu = self._t
        Wu = sp.triu(W, k=1).tocoo()
        total = float(np.linalg.norm(self._P[Wu.row] - self._P[Wu.col], axis=1).sum())
        self._init_levels(labels.astype(np.int64), total, item="point")
        self._scal[0] = self._heat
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

    @property
    def bases(self) -> TangentBases:
        """The tangent frames of the points, in which vectors are complex numbers.

        :func:`~ddgkit.pointcloud.point_tangent_bases` with this solver's
        ``n_neighbors`` (built at first use).
        """
        if self._bases is None:
            self._bases = tangent_bases_unchecked(self._P, self._k)
        return self._bases

    @property
    def L(self) -> sp.csr_array:
        r"""The connection Laplacian (complex Hermitian PSD, the pattern of ``W``).

        :math:`L_{ii} = W_{ii}`, :math:`L_{ij} = W_{ij}\,r_{ij}` with
        :math:`r_{ij}` the rotation carrying ``j``'s frame to ``i``'s (the least
        rotation of space taking normal ``n_j`` to ``n_i``), so that
        :math:`z^H L z = \sum_{i<j} -W_{ij} \lvert z_i - r_{ij} z_j\rvert^2`;
        on a plane (all ``r`` real frame changes) it is ``W`` in disguise.
        Built at first use.
        """
        if self._L is None:
            W = self._W
            W.sort_indices()
            rows = np.repeat(np.arange(self._n), np.diff(W.indptr))
            cols = W.indices.astype(np.int64)
            lo, hi = np.minimum(rows, cols), np.maximum(rows, cols)
            r = frame_rotations(self.bases, lo, hi)  # hi's frame to lo's
            r = np.where(rows == lo, r, np.conj(r))
            r[rows == cols] = 1.0
            self._L = sp.csr_array((W.data * r, W.indices.copy(), W.indptr.copy()),
                                   shape=W.shape)
        return self._L

    def __repr__(self) -> str:
        return f"PointCloudHeatSolver(n={self._n}, t={self._t:.4g})"

    # vector heat (factorised at first use) ---------------------------------------------------
    def _heat_operators(self) -> tuple[sp.csr_array, sp.csr_array, sp.csr_array]:
        return self._A, self._W, self.L

    def extend(self, sources: ArrayLike, values: ArrayLike) -> FloatArray:
        r"""Values at ``sources`` extended to every point by the nearest source (pointwise).

        .. math:: u = \frac{(A + tW)^{-1} \sum_s v_s\,\delta_s}{(A + tW)^{-1} \sum_s \delta_s}

        (the factorisation of the distance query's heat flow, reused).

        Parameters
        ----------
        sources : int or (s,) array_like of int
            Source points.
        values : float or (s,) array_like of float
            One value per source.

        Returns
        -------
        u : (n,) numpy.ndarray of float64
            Between the smallest and largest value; a lone source's value on
            its piece of the cloud; 0 on pieces without a source.

        Raises
        ------
        ParameterError
            If a source is out of range or ``values`` has not one finite entry
            per source (names the entry).
        DDGError
            If the heat is zero at a point for every diffusion time (names it;
            see Notes of the class).

        Examples
        --------
        >>> import ddgkit as ddg
        >>> V, _ = ddg.icosphere(subdivisions=3)
        >>> s = PointCloudHeatSolver(V, n_neighbors=10)
        >>> u = s.extend([0, int(np.argmin(V @ V[0]))], [1.0, 3.0])
        >>> bool(u.min() >= 1 and u.max() <= 3), round(float(u[0]), 2)
        (True, 1.0)
        """
        src = as_indices(sources, self._n, name="sources", element="point")
        vals = np.atleast_1d(np.asarray(values))
        if vals.dtype.kind not in "biuf" or vals.shape != src.shape:
            raise ParameterError(
                f"`values` must be {src.size} real numbers (one per source), got "
                f"{vals.dtype} of shape {vals.shape}",
                parameter="values",
            )
        vals = vals.astype(np.float64)
        if not np.isfinite(vals).all():
            i = int(np.flatnonzero(~np.isfinite(vals))[0])
            raise ParameterError(
                f"`values` entry {i} (at point {int(src[i])}) is not finite",
                parameter="values", index=i, vertex=int(src[i]),
            )
        return self._extend(src, vals)

    def transport(self, sources: ArrayLike, vectors: ArrayLike) -> np.ndarray:
        r"""Tangent vectors at ``sources`` parallel-transported to every point (pointwise).

        The vector heat method on the point cloud's connection Laplacian
        :attr:`L`:

        .. math::

            Y = (A + tL)^{-1} \sum_s \frac{v_s}{\lvert v_s\rvert}\,\delta_s, \qquad
            X = m\,\frac{Y}{\lvert Y\rvert},

        ``m`` the source magnitude (one source, or all equal) or else the
        :meth:`extend` of the magnitudes. Each point receives the transport
        along the geodesic from its nearest source (as
        :meth:`ddgkit.VectorHeatSolver.transport`).

        Parameters
        ----------
        sources : int or (s,) array_like of int
            Source points.
        vectors : complex, (s,) array_like of complex, or (s, 3) array_like of float
            One tangent vector per source: complex in the sources' frames
            (:attr:`bases`: ``e1`` is 1, ``e2`` is 1j; a real 1-D array has
            zero imaginary part), or 3D vectors tangent there (normal
            component at most ``1e-3`` of the length; one vector is ``(1, 3)``).

        Returns
        -------
        X : (n,) numpy.ndarray of complex128, or (n, 3) of float64
            Complex in each point's frame for complex input, 3D tangent
            vectors for 3D input; units of ``vectors``; 0 on pieces without a
            source and where every source vector is 0.

        Raises
        ------
        ParameterError
            If a source is out of range, ``vectors`` has the wrong shape or a
            non-finite row, or a 3D vector is not tangent (names the row and
            its point).
        DDGError
            If the heat is zero at a point for every diffusion time (names it;
            see Notes of the class).

        Examples
        --------
        On a plane transport keeps the direction:

        >>> rng = np.random.default_rng(0)
        >>> g = np.stack(np.meshgrid(np.arange(20.0), np.arange(20.0)), -1).reshape(-1, 2)
        >>> P = np.c_[g + 0.1 * rng.random(g.shape), np.zeros(400)]
        >>> X = PointCloudHeatSolver(P, n_neighbors=10).transport(210, [[1.0, 0.0, 0.0]])
        >>> bool(np.allclose(X, [1.0, 0.0, 0.0], atol=1e-8))
        True
        """
        src = as_indices(sources, self._n, name="sources", element="point")
        a, three = source_vectors(vectors, src, "point")
        B = self.bases
        if three:
            z = tangent_to_complex_unchecked(B, a.astype(np.float64), TANGENT_RTOL, "vectors",
                                             src, "point")
        else:
            z = a.astype(np.complex128)
        out = self._transport(src, z)
        if not three:
            return out
        return out.real[:, None] * B.e1 + out.imag[:, None] * B.e2

    def _affine_rhs(self, w: FloatArray) -> np.ndarray:
        """``(B w)_i = sum_j -W_ij e_ij w_j``, ``e_ij`` the offset ``p_j - p_i`` in ``i``'s frame.

        ``e_ij`` is the offset projected to ``i``'s tangent plane, rescaled to the
        chord length ``|p_j - p_i|``.
        """
        if self._offsets is None:  # the matrix of -W_ij e_ij, built at the first log map
            W = self._W
            B = self.bases
            rows = np.repeat(np.arange(self._n), np.diff(W.indptr))
            cols = W.indices.astype(np.int64)
            d = self._P[cols] - self._P[rows]
            e = np.einsum("ij,ij->i", d, B.e1[rows]) + 1j * np.einsum("ij,ij->i", d, B.e2[rows])
            size = np.abs(e)
            chord = np.linalg.norm(d, axis=1)
            e = np.where(size > 0, e * (chord / np.where(size > 0, size, 1.0)), 0.0)
            self._offsets = sp.csr_array((-W.data * e, W.indices.copy(), W.indptr.copy()),
                                         shape=W.shape)
        return self._offsets @ w

    def log_map(self, source: int, *, strategy: PointLogMapStrategy = "affine") -> np.ndarray:
        r"""Logarithmic map from ``source``: each point's geodesic polar coordinates (pointwise).

        The affine heat method, as :meth:`ddgkit.VectorHeatSolver.log_map`:
        with :math:`w = (A + tW)^{-1}\delta_x`,

        .. math::

            (A + tL)\,z = t\,B w, \quad (B w)_i = \sum_j -W_{ij}\, e_{ij}\, w_j,
            \qquad (A + tL)\,H = \delta_x,

            \log_x(y) = -\frac{z_y}{w_y}\,\frac{\overline{H_y}}{\lvert H_y\rvert},

        ``e_ij`` the offset from point ``i`` to ``j`` in ``i``'s frame (projected
        to the tangent plane, chord length): ``z / w`` is the source's
        position in each point's chart (exact on a plane), carried back to the
        source's frame by the transport ``H`` of its basis vector 1.

        Parameters
        ----------
        source : int
            The source point.
        strategy : {"affine", "heat_distance"}
            ``"affine"`` (default) as above; ``"heat_distance"``: the same
            directions with the length of :meth:`distance` (more accurate far
            from the source on curved clouds, not exact on planes).

        Returns
        -------
        z : (n,) numpy.ndarray of complex128
            ``z[y]`` in the source's frame (:attr:`bases`): ``abs(z)`` the
            distance (units of ``P``), ``np.angle(z)`` the direction at the
            source counter-clockwise from ``e1`` about the normal. 0 at the
            source and on pieces without it.

        Raises
        ------
        ParameterError
            If ``source`` is not one point index in range, or ``strategy`` is
            unknown.
        DDGError
            If the heat is zero at a point for every diffusion time (names it;
            see Notes of the class).

        Notes
        -----
        potpourri3d's ``PointCloudHeatSolver.compute_log_map`` diffuses a
        radial field (Sharp, Soliman and Crane's Algorithm 2) and takes the
        heat-method distance as the length; here the affine method of the
        mesh solver, the length included.
        Cost: one scalar and one two-column complex solve.

        References
        ----------
        .. [1] Y. Soliman, K. Crane. The affine heat method.
        .. [2] N. Sharp, Y. Soliman, K. Crane. The vector heat method. ACM
               Transactions on Graphics 38(3), 2019.

        Examples
        --------
        On a plane the log map is the offset from the source in its frame:

        >>> rng = np.random.default_rng(0)
        >>> g = np.stack(np.meshgrid(np.arange(20.0), np.arange(20.0)), -1).reshape(-1, 2)
        >>> P = np.c_[g + 0.1 * rng.random(g.shape), np.zeros(400)]
        >>> s = PointCloudHeatSolver(P, n_neighbors=10)
        >>> z = s.log_map(210)
        >>> B = s.bases
        >>> d = P - P[210]
        >>> bool(np.abs(z - (d @ B.e1[210] + 1j * (d @ B.e2[210]))).max() < 1e-6)
        True
        """
        a = np.asarray(source)
        if a.ndim != 0:
            raise ParameterError("`source` must be one point index", parameter="source")
        s = int(as_indices(a, self._n, name="source", element="point")[0])
        strat = as_option(strategy, _STRATEGIES, "strategy")
        q, reach = self._affine_log(s)
        if strat == "affine":
            return q
        d = self.distance(s)
        size = np.abs(q)
        ok = reach & (size > 0)
        out = np.zeros(self._n, dtype=np.complex128)
        out[ok] = np.maximum(d[ok], 0.0) * (q[ok] / size[ok])
        return out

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

        src = np.unique(as_indices(sources, self._n, name="sources", element="point"))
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
