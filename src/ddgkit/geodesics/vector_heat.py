r"""The vector heat method (Sharp, Soliman and Crane 2019; SCOPE V2).

Parallel transport of tangent vectors, scalar extension and the logarithmic
map, each by a short heat flow followed by a normalisation:

* vectors: :math:`(A + tL)\,Y = Y_0` with ``L`` the connection Laplacian
  (:func:`ddgkit.connection_laplacian`), then :math:`Y / \lvert Y\rvert`;
* magnitudes and scalars: :math:`(A + tW)\,u = u_0`, :math:`(A + tW)\,\phi =
  \phi_0` and :math:`u / \phi`;
* log map (the affine heat method): the source's position in each vertex's
  chart, diffused with the connection and divided by the scalar heat, taken
  back to the source's basis by the transport ``H`` of its basis vector.

Tangent vectors are complex numbers in the vertex tangent bases of
:mod:`ddgkit.geometry.tangent` (angle 0 along the vertex's reference edge,
counter-clockwise about the faces' normal), or 3D vectors in the frames of
:func:`ddgkit.vertex_tangent_bases`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal, cast

import numpy as np
import scipy.sparse as sp

from .._frame import scale_back as _scale_back
from .._frame import unit_frame as _unit_frame
from .._mesh import Mesh, mesh_input
from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_flag, as_indices, as_mesh, as_option, as_positive, mesh_function
from ..errors import DDGError, ParameterError
from ..geometry.metric import mean_edge_length, metric_unchecked
from ..geometry.tangent import (
    TangentBases,
    TangentSpaces,
    bases_unchecked,
    tangent_to_complex_unchecked,
)
from ..mesh.edges import edge_topology_unchecked
from ..mesh.topology import connected_components_unchecked
from ..operators.connection import connection_operators
from ..solvers import Backend, SPDSolver, abs_row_sums, add_diagonal, choose_backend
from .heat_method import HeatMethodDistanceSolver

__all__ = ["VectorHeatSolver", "vector_heat_transport", "vector_heat_extend", "log_map"]

_NEXT = np.array([1, 2, 0])
LogMapStrategy = Literal["affine", "heat_distance"]
_STRATEGIES = ("affine", "heat_distance")
#: relative tolerance of the tangency test of 3D vectors (normal component / length)
TANGENT_RTOL = 1e-3
#: heat below this fraction of its largest value counts as underflowed
_HEAT_FLOOR = 1e-280
#: where the heat underflows, the query is solved again with ``t`` times this factor
#: (the heat decays like ``exp(-d / sqrt(t))``, so each level reaches 8 times as far)
_LEVEL_FACTOR = 64.0
#: the heat from a delta stays above ``_HEAT_FLOOR`` for about 645 ``sqrt(t)``; levels
#: stop once this many ``sqrt(t)`` exceed the total edge length (no geodesic is longer)
_REACH = 600.0


def _scale_back_complex(z: np.ndarray, s: float) -> np.ndarray:
    """``z * s`` for unit-frame complex coordinates (``s`` a power of two: exact)."""
    if s == 1.0:
        return z
    re = _scale_back(np.ascontiguousarray(z.real), s)
    im = _scale_back(np.ascontiguousarray(z.imag), s)
    return re + 1j * im


def source_vectors(vectors: ArrayLike, src: IndexArray, item: str = "vertex") -> tuple[
        np.ndarray, bool]:
    """``vectors`` checked against sources ``src``: ``(array, is_3d)`` (not user API).

    One complex number per source ((s,), a scalar for one source) or one real
    3D vector per source ((s, 3)); finite. Raises ParameterError naming the row
    and its source ``item``.
    """
    a = np.asarray(vectors)
    three = a.ndim == 2
    if a.dtype.kind not in "biufc" or not (
        (a.ndim <= 1 and a.size == src.size) or (three and a.shape == (src.size, 3))
    ):
        raise ParameterError(
            f"`vectors` must be {src.size} complex numbers or a ({src.size}, 3) array of "
            f"3D tangent vectors (one per source), got {a.dtype} of shape {a.shape}",
            parameter="vectors",
        )
    if three and a.dtype.kind == "c":
        raise ParameterError("3D `vectors` must be real", parameter="vectors")
    a = np.atleast_1d(a)
    fin = np.isfinite(a) if a.ndim == 1 else np.isfinite(a).all(axis=1)
    if not fin.all():
        i = int(np.flatnonzero(~fin)[0])
        v = int(src[i])
        raise ParameterError(
            f"`vectors` row {i} (at {item} {v}) is not finite", parameter="vectors", index=i,
            vertex=v,
        )
    return a, three


class HeatLevels:
    """Heat flows by level, factorised at first use, and the fallback between them (not user API).

    The vector heat method shared by :class:`VectorHeatSolver` and
    :class:`ddgkit.PointCloudHeatSolver`. Level 0 flows for the solver's time
    ``_tu``, level ``k`` for ``_tu * 64**k``; :meth:`_by_level` solves a query
    at levels 0, 1, ... until the heat is representable at each vertex (or
    point) of the sources' pieces. A subclass calls :meth:`_init_levels` and
    provides :meth:`_heat_operators` and :meth:`_affine_rhs`; it may map
    between its input's bases and the solver's (:meth:`_to_input`,
    :meth:`_to_solver`).
    """

    _n: int
    _backend: Backend
    _labels: IndexArray
    _tu: float
    _vec: dict[int, SPDSolver]
    _scal: dict[int, SPDSolver]
    _max_level: int
    _time_unit: float
    _item: str

    def _init_levels(self, labels: IndexArray, total_length: float, *,
                     time_unit: float = 1.0, item: str = "vertex") -> None:
        """``labels``: piece of each vertex (-1: unused); ``total_length``: of all edges.

        Levels stop once the heat reaches farther than ``total_length``;
        ``time_unit`` converts ``_tu`` to the user's units and ``item`` names an
        element (messages only).
        """
        self._labels = labels
        self._time_unit = time_unit
        self._item = item
        self._vec = {}
        self._scal = {}
        self._max_level = 0
        while _REACH * np.sqrt(self._level_t(self._max_level)) < total_length:
            self._max_level += 1

    def _heat_operators(self) -> tuple[sp.csr_array, sp.csr_array, sp.csr_array]:
        """``(A, W, L)``: positive diagonal mass, stiffness and connection Laplacian."""
        raise NotImplementedError

    def _affine_rhs(self, w: FloatArray) -> np.ndarray:
        """``(B w)_i = sum_j -W_ij e_ij w_j``, ``e_ij`` the offset of ``j`` in ``i``'s basis."""
        raise NotImplementedError

    def _to_input(self, z: np.ndarray, where: IndexArray) -> np.ndarray:
        """Complex vectors at ``where`` in the solver's bases to the input's (the same)."""
        return z

    def _to_solver(self, z: np.ndarray, where: IndexArray) -> np.ndarray:
        """Complex vectors at ``where`` in the input's bases to the solver's (the same)."""
        return z

    def _level_t(self, level: int) -> float:
        """The diffusion time (solver's frame) of a fallback level; level 0 is ``t``."""
        return self._tu * _LEVEL_FACTOR**level

    def _vector_solve(self, b: np.ndarray, level: int = 0) -> np.ndarray:
        """``(A + t_k L)^{-1} b`` for complex ``b`` (n,) or (n, k), in the solver's bases."""
        if level not in self._vec:
            A, W, L = self._heat_operators()
            M = add_diagonal(L, A.diagonal().astype(np.complex128), scale=self._level_t(level))
            # complex Hermitian: factorised as it is (cvxopt, superlu; cholmod: real embedding)
            self._vec[level] = self._flow_solver(M, level)
        return self._vec[level].solve(b, check_finite=False)

    def _scalar_solve(self, b: FloatArray, level: int = 0) -> FloatArray:
        """``(A + t_k W)^{-1} b`` for real ``b`` (n,) or (n, k)."""
        if level not in self._scal:
            A, W, _ = self._heat_operators()
            M = add_diagonal(W, A.diagonal(), scale=self._level_t(level))
            self._scal[level] = self._flow_solver(M, level)
        return self._scal[level].solve(b, check_finite=False)

    def _flow_solver(self, M: sp.csr_array, level: int) -> SPDSolver:
        """The solver of ``M = A + t_k L`` or ``A + t_k W``, for the queries of ``level``.

        Gershgorin: ``|L_ij| = |W_ij|`` and ``L_ii = W_ii``, so the eigenvalues
        of both lie in ``[min(A_ii + t(W_ii - R_i)), max(A_ii + t(W_ii + R_i))]``,
        ``R_i`` the off-diagonal absolute row sum of ``W``. Bounded away from 0,
        the matrix is definite by construction: no test solve needed.
        """
        A, W, _ = self._heat_operators()
        tu = self._level_t(level)
        a = A.diagonal()
        dW = W.diagonal()
        R = abs_row_sums(W) - np.abs(dW)
        lo = float((a + tu * (dW - R)).min()) if a.size else 0.0
        hi = float((a + tu * (dW + R)).max()) if a.size else 0.0
        bounded = lo > 0 and hi <= 1e12 * lo
        return SPDSolver(M, symmetry_rtol=np.inf, backend=self._backend, probe=not bounded,
                         ordering=self._ordering(level))

    def _ordering(self, level: int) -> IndexArray | None:
        """The elimination order of the other solver of ``level``, if built.

        ``A + tL`` and ``A + tW`` have ``W``'s sparsity pattern (``L_ij`` is
        ``W_ij`` times a unit complex number), so one fill-reducing order
        serves both (``None`` with cholespy, which orders by itself).
        """
        other = self._vec.get(level) or self._scal.get(level)
        return None if other is None else other.ordering

    def _piece(self, src: IndexArray) -> np.ndarray:
        """Mask of the vertices in the pieces of ``src``."""
        lab = self._labels
        hit = np.zeros(int(lab.max()) + 2 if lab.size else 1, dtype=bool)
        hit[lab[src] + 1] = True
        return hit[lab + 1] & (lab >= 0)

    @staticmethod
    def _above_floor(size: FloatArray, reach: np.ndarray) -> np.ndarray:
        """Where ``size`` (heat, or a diffused vector's length) has not underflowed."""
        top = float(size[reach].max()) if reach.any() else 0.0
        return reach & (size > _HEAT_FLOOR * top)

    def _by_level(
        self, src: IndexArray, solve: Callable[[int], tuple[np.ndarray, np.ndarray]], what: str
    ) -> tuple[np.ndarray, np.ndarray]:
        """``solve(k)`` at levels 0, 1, ... until each vertex of the sources' pieces is reached.

        ``solve(k)`` returns the values at level ``k`` and the mask where they
        are representable; each vertex takes the values of the first level that
        reaches it. Returns the values and the pieces' mask.
        """
        reach = self._piece(src)
        todo = reach.copy()
        out: np.ndarray | None = None
        for level in range(self._max_level + 1):
            val, ok = solve(level)
            if out is None:
                out = np.zeros_like(val)
            ok &= todo
            out[ok] = val[ok]
            todo &= ~ok
            if not todo.any():
                return out, reach
        v = int(np.flatnonzero(todo)[0])
        raise DDGError(
            f"the {what} heat from the sources is zero at {self._item} {v} for every "
            f"diffusion time up to {self._level_t(self._max_level) * self._time_unit:.3g} "
            "(the source vectors cancel there)",
            vertex=v,
        )

    def _extend(self, src: IndexArray, vals: FloatArray) -> FloatArray:
        """Checked ``vals`` at sources ``src`` extended (:meth:`extend`)."""
        rhs = np.zeros((self._n, 2))
        np.add.at(rhs[:, 0], src, vals)
        np.add.at(rhs[:, 1], src, 1.0)

        def solve(level: int) -> tuple[np.ndarray, np.ndarray]:
            x = self._scalar_solve(rhs, level)
            ok = self._above_floor(np.abs(x[:, 1]), piece)
            val = np.zeros(self._n)
            val[ok] = x[ok, 0] / x[ok, 1]
            return val, ok

        piece = self._piece(src)
        out, reach = self._by_level(src, solve, "scalar")
        lo, hi = vals.min(), vals.max()
        return np.clip(out, lo, hi, out=out) if reach.all() else np.where(
            reach, np.clip(out, lo, hi), 0.0)

    def _transport(self, src: IndexArray, z: np.ndarray) -> np.ndarray:
        """Complex vectors ``z`` (input bases) at sources ``src`` transported."""
        mag = np.abs(z)
        nz = mag > 0
        out = np.zeros(self._n, dtype=np.complex128)
        if not nz.any():
            return out
        rhs = np.zeros(self._n, dtype=np.complex128)
        np.add.at(rhs, src[nz], self._to_solver(z[nz] / mag[nz], src[nz]))
        piece = self._piece(src[nz])

        def solve(level: int) -> tuple[np.ndarray, np.ndarray]:
            Y = self._vector_solve(rhs, level)
            size = np.abs(Y)
            ok = self._above_floor(size, piece)
            Y[ok] /= size[ok]
            return Y, ok

        Y, reach = self._by_level(src[nz], solve, "vector")
        if np.all(mag == mag[0]):
            m = np.full(self._n, mag[0])
        else:
            m = self._extend(src, mag)
        at = np.flatnonzero(reach)
        out[at] = self._to_input(Y[at], at) * m[at]
        return out

    def _affine_log(self, s: int, g: complex = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """The affine log map from ``s`` (solver's frame) and the mask of its piece.

        ``g``: the input's basis vector 1 at ``s`` in the solver's basis. 0 at ``s``.
        """
        src = np.array([s])
        # the scalar heat w (the homogeneous weight), then the affine part z and the
        # transport H of the source's basis vector, in one two-column solve
        w0 = np.zeros(self._n)
        w0[s] = 1.0
        piece = self._piece(src)

        def solve(level: int) -> tuple[np.ndarray, np.ndarray]:
            w = self._scalar_solve(w0, level)
            rhs = np.zeros((self._n, 2), dtype=np.complex128)
            rhs[s, 0] = g
            rhs[:, 1] = self._level_t(level) * self._affine_rhs(w)
            Y = self._vector_solve(rhs, level)
            H = Y[:, 0]
            ok = self._above_floor(np.abs(w), piece) & self._above_floor(np.abs(H), piece)
            # z / w is the source's position in each vertex's chart; minus it, taken to
            # the source's basis by conj(H) / |H|, is the log map
            q = np.zeros(self._n, dtype=np.complex128)
            q[ok] = -(Y[ok, 1] / w[ok]) * np.conj(H[ok]) / np.abs(H[ok])
            return q, ok

        q, reach = self._by_level(src, solve, "vector")
        q[s] = 0.0
        return q, reach


class VectorHeatSolver(HeatLevels):
    r"""Parallel transport, scalar extension and log map by the vector heat method.

    Solves, each with one factorisation reused for every query,

    .. math::

        (A + tL)\,Y = Y_0, \qquad (A + tW)\,u = u_0,

    with ``L`` the complex Hermitian connection Laplacian
    (:func:`ddgkit.connection_laplacian`), ``W`` the PSD cotan matrix and
    ``A`` the lumped barycentric mass matrix (as :class:`HeatMethodDistanceSolver`).

    Parameters
    ----------
    V : Mesh or (n, 3) array_like of float
        A :class:`~ddgkit.Mesh` (then ``F`` is omitted) or vertex positions.
    F : (m, 3) array_like of int, optional
        Triangles, consistently oriented and manifold.
    t : float, optional
        Diffusion time (units of length squared). Default ``h**2`` with
        ``h`` the mean edge length of the triangulation used, the rule of
        :class:`HeatMethodDistanceSolver` (and potpourri3d's ``t_coef=1``).
    robust : bool
        ``False`` (default): the operators of the input triangulation.
        ``True``: mollify the lengths and flip to the intrinsic Delaunay
        triangulation (:func:`ddgkit.intrinsic_delaunay`; boundary edges are
        kept, no tufted cover), whose interior cotan weights are all
        non-negative, so ``A + tL`` is positive definite on a closed manifold
        mesh (a boundary edge keeps its one cotangent, negative opposite an
        obtuse angle); vectors are still given and returned in the bases of
        the input mesh (each vertex's basis is turned through its reference
        edge in the flipped triangulation, whose angle in the input's basis is
        carried through the flips as a signpost [3]_, so every vertex is
        related, also one that keeps none of its input edges), and the
        ``"heat_distance"`` log map uses the robust heat method.
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation backend (:mod:`ddgkit.solvers`); ``"auto"`` is
        ``"cvxopt"``, as for :class:`HeatMethodDistanceSolver`: it factorises
        the complex ``A + tL`` as it is (cholespy is real only and would take
        its ``2n x 2n`` real form), several times faster than cholespy, and
        each query is one or two solves.

    Attributes
    ----------
    t : float
        Diffusion time.
    robust : bool
        Whether the intrinsic Delaunay operators are used.
    L, W, A : scipy.sparse.csr_array
        The connection Laplacian, cotan matrix and mass matrix used (``A`` in
        units of ``V`` squared).
    tangent_spaces : TangentSpaces
        The tangent spaces of the input mesh, in whose bases vectors are given.
    bases : TangentBases
        Their 3D frames (:func:`ddgkit.vertex_tangent_bases`).
    n_flips : int
        Intrinsic flips made (0 unless ``robust``).

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    NonManifoldError
        If a vertex's faces are not one consistently oriented fan.
    ParameterError
        If ``t`` is not positive.

    See Also
    --------
    vector_heat_transport, vector_heat_extend, log_map : One-off wrappers.
    ddgkit.connection_laplacian, ddgkit.vertex_tangent_spaces
    HeatMethodDistanceSolver : The scalar heat method (the log map's distance).

    Notes
    -----
    The complex Hermitian positive definite system is factorised by
    :class:`ddgkit.solvers.SPDSolver` as it is (CHOLMOD's complex
    ``L L^H``), which reads half the memory per solve of its real ``2n x 2n``
    form (:func:`ddgkit.solvers.real_embedding`). Each system is factorised at its first
    use (transport and log map need ``A + tL``; extension and transport from
    several sources ``A + tW``; the log map the heat method's two), then kept.

    Far from the sources the heat decays like :math:`e^{-d/\sqrt t}` and
    underflows float64 at a distance of about :math:`645\sqrt t` (some 650
    edge rings with the default ``t``; meshes of a million faces reach it).
    There, rather than divide zero by zero (potpourri3d returns NaN), a query
    is solved again with ``64 t``, which reaches 8 times as far, and so on
    (each level factorised at its first use and kept); every vertex takes the
    values of the first level at which its heat is above ``1e-280`` of the
    largest. A larger ``t`` smooths more, so the far values are those of a
    coarser heat flow: on a flat 1600 x 21 strip (unit spacing, default
    ``t``), transport stays within 4e-7 of exact and the log map within 6e-4
    relative beyond the seam (1e-11 before it), except within about
    :math:`5\sqrt{64 t}` of a boundary corner. Only where diffused vectors
    cancel for every ``t`` up to the length of the mesh does a query raise
    :class:`DDGError` naming the vertex. Vertices of pieces without a source
    get 0.

    Cost: factorisations of ``O(n^1.5)``; each query is one or two solves of
    ``O(n log n)`` and O(n) work.

    References
    ----------
    .. [1] N. Sharp, Y. Soliman, K. Crane. The vector heat method. ACM
           Transactions on Graphics 38(3), 2019.
    .. [2] K. Crane, C. Weischedel, M. Wardetzky. Geodesics in heat. ACM
           Transactions on Graphics 32(5), 2013.
    .. [3] N. Sharp, Y. Soliman, K. Crane. Navigating intrinsic
           triangulations. ACM Transactions on Graphics 38(4), 2019.

    Examples
    --------
    On a unit sphere a vertex on the source's equator is a quarter turn away:

    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    >>> solver = VectorHeatSolver(V, F)
    >>> z = solver.log_map(0)
    >>> mid = int(np.argmin(abs(V @ V[0])))
    >>> bool(abs(abs(z[mid]) - np.pi / 2) < 0.02), complex(z[0])
    (True, 0j)
    """

    def __init__(
        self,
        V: ArrayLike | Mesh,
        F: ArrayLike | None = None,
        *,
        t: float | None = None,
        robust: bool = False,
        backend: Backend = "auto",
    ) -> None:
        self._backend = cast(Backend, choose_backend(backend, few_solves=True))
        mesh, V, F = mesh_input(V, F)
        Vv, Ff = as_mesh(V, F)
        n = Vv.shape[0]
        self._mesh_args = (mesh, Vv, Ff)
        Vu, sc = _unit_frame(Vv, Ff)
        self._scale = sc
        self._n = n
        self._robust = as_flag(robust, "robust")
        tt = None if t is None else as_positive(t, "t")
        topo = mesh.edge_topology if mesh is not None else edge_topology_unchecked(Ff, n)
        met = metric_unchecked(Vu, Ff, "mollify")
        ops = connection_operators(met, Ff, n, self._robust, topo)
        self._ops = ops
        self._gauge: np.ndarray | None = None
        if self._robust:
            # the input's own tangent spaces define the bases vectors are given in
            ts0 = cast(TangentSpaces, ops.input_tangent)
            self._gauge = self._gauge_to_input(cast(FloatArray, ops.signposts), ops.tangent)
            h = float(np.mean(ops.lengths)) if ops.lengths.size else 0.0
        else:
            ts0 = ops.tangent
            h = mean_edge_length(Vu, Ff)
        self._ts = ts0
        self._Vu = Vu
        self._bases: TangentBases | None = None
        if tt is None:
            tu = h * h if h > 0 else 1.0
            tt = float(tu) * sc * sc
        else:
            tu = tt / sc / sc
        self._t, self._tu = tt, tu
        comps = (
            mesh.connected_components if mesh is not None
            else connected_components_unchecked(Ff, n)
        )
        self._labels = comps.vertex_labels
        # vertices used by no face have empty rows in A, W and L: a unit diagonal there
        # keeps the systems definite without touching the other rows
        self._pad = sp.diags_array((self._labels < 0).astype(np.float64), dtype=np.float64)
        # factorisations by level (0: ``t``; k: ``t * 64**k``, where the heat underflows)
        self._init_levels(self._labels, float(ops.lengths.sum()), time_unit=sc * sc)
        self._dist: HeatMethodDistanceSolver | None = None

    @staticmethod
    def _gauge_to_input(signposts: FloatArray, ts1: TangentSpaces) -> np.ndarray:
        """Per vertex, the unit ``g`` with ``z_input = g z_flipped``.

        One rule for every vertex: its reference edge in the flipped
        triangulation has angle ``ts1.angles`` there and ``signposts`` (the
        angle carried through the flips) in the input's coordinate; ``g``
        turns the one into the other. 1 for unused vertices.
        """
        g = np.ones(ts1.scale.shape[0], dtype=np.complex128)
        used = np.flatnonzero(ts1.reference >= 0)
        c = ts1.reference[used]
        g[used] = np.exp(1j * (signposts.ravel()[c] - ts1.angles.ravel()[c]))
        return g

    # read-only views -------------------------------------------------------
    @property
    def t(self) -> float:
        """The diffusion time."""
        return self._t

    @property
    def robust(self) -> bool:
        """Whether the intrinsic Delaunay operators are used."""
        return self._robust

    @property
    def L(self) -> sp.csr_array:
        """The connection Laplacian used (complex Hermitian, dimensionless)."""
        return self._ops.L

    @property
    def W(self) -> sp.csr_array:
        """The cotan matrix used (PSD, dimensionless)."""
        return self._ops.W

    @property
    def A(self) -> sp.csr_array:
        """The lumped mass matrix used (units of ``V`` squared)."""
        return sp.csr_array(self._ops.A * (self._scale * self._scale))

    @property
    def tangent_spaces(self) -> TangentSpaces:
        """The tangent spaces of the input mesh (the bases of the complex vectors)."""
        return self._ts

    @property
    def bases(self) -> TangentBases:
        """The 3D frames of the tangent bases (built at first use)."""
        if self._bases is None:
            self._bases = bases_unchecked(self._Vu, self._mesh_args[2], self._ts.reference)
        return self._bases

    @property
    def n_flips(self) -> int:
        """Intrinsic flips made (0 unless robust)."""
        return self._ops.n_flips

    def __repr__(self) -> str:
        return f"VectorHeatSolver(n={self._n}, t={self._t:.4g}, robust={self._robust})"

    # factorisations (at first use) -------------------------------------------
    def _heat_operators(self) -> tuple[sp.csr_array, sp.csr_array, sp.csr_array]:
        return sp.csr_array(self._ops.A + self._pad), self._ops.W, self._ops.L

    def _to_input(self, z: np.ndarray, where: IndexArray) -> np.ndarray:
        return z if self._gauge is None else z * self._gauge[where]

    def _to_solver(self, z: np.ndarray, where: IndexArray) -> np.ndarray:
        return z if self._gauge is None else z * np.conj(self._gauge[where])

    # queries ---------------------------------------------------------------
    def _sources(self, sources: ArrayLike) -> IndexArray:
        return as_indices(sources, self._n, name="sources")

    def extend(self, sources: ArrayLike, values: ArrayLike) -> FloatArray:
        r"""Values at ``sources`` extended to every vertex by the nearest source (pointwise).

        .. math:: u = \frac{(A + tW)^{-1} \sum_s v_s\,\delta_s}{(A + tW)^{-1} \sum_s \delta_s}

        Parameters
        ----------
        sources : int or (s,) array_like of int
            Source vertices.
        values : float or (s,) array_like of float
            One value per source.

        Returns
        -------
        u : (n,) numpy.ndarray of float64
            The extension (a smoothed nearest-source interpolant): between the
            smallest and largest value, equal to a lone source's value on its
            piece; 0 on pieces without a source.

        Raises
        ------
        ParameterError
            If a source is out of range or ``values`` does not have one finite
            entry per source.
        DDGError
            If the heat is zero at a vertex for every diffusion time (names
            it; see Notes of the class).

        Examples
        --------
        >>> import ddgkit as ddg
        >>> V, F = ddg.icosphere(subdivisions=2)
        >>> u = VectorHeatSolver(V, F).extend([0, int(np.argmin(V @ V[0]))], [1.0, 3.0])
        >>> bool(u.min() >= 1 - 1e-9 and u.max() <= 3 + 1e-9), round(float(u[0]), 2)
        (True, 1.0)
        """
        src = self._sources(sources)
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
            raise ParameterError(f"`values` entry {i} is not finite", parameter="values", index=i)
        return self._extend(src, vals)

    def transport(self, sources: ArrayLike, vectors: ArrayLike) -> np.ndarray:
        r"""Tangent vectors at ``sources`` parallel-transported to every vertex (pointwise).

        .. math::

            Y = (A + tL)^{-1} \sum_s \frac{v_s}{\lvert v_s\rvert}\,\delta_s, \qquad
            X = m\,\frac{Y}{\lvert Y\rvert},

        with ``m`` the source magnitude (one source, or all equal) or the
        extension of the magnitudes (:meth:`extend`) otherwise. Each vertex
        receives the transport along the geodesic from its nearest source.

        Parameters
        ----------
        sources : int or (s,) array_like of int
            Source vertices.
        vectors : complex, (s,) array_like of complex, or (s, 3) array_like of float
            One tangent vector per source: complex numbers in the sources'
            tangent bases (a real 1-D array is read as complex with zero
            imaginary part), or 3D vectors tangent to the sources (normal
            component at most ``1e-3`` of their length; one 3D vector is
            ``(1, 3)``).

        Returns
        -------
        X : (n,) numpy.ndarray of complex128, or (n, 3) of float64
            Complex numbers in each vertex's basis for complex input, 3D
            tangent vectors for 3D input; same units as ``vectors``; 0 on
            pieces without a source and where every source vector is 0.

        Raises
        ------
        ParameterError
            If a source is out of range, ``vectors`` has the wrong shape or a
            non-finite entry, or a 3D vector is not tangent (names the row and
            vertex).
        DDGError
            If the diffused vectors cancel at a vertex for every diffusion
            time (names it; see Notes of the class).

        Examples
        --------
        On a flat grid parallel transport keeps the direction (away from the
        corners, which the boundary rescaling turns into straight boundary):

        >>> import ddgkit as ddg
        >>> V, F = ddg.grid(9, 9)
        >>> X = VectorHeatSolver(V, F).transport(40, np.array([[1.0, 0.0, 0.0]]))
        >>> inner = np.abs(V[:, :2] - 0.5).max(axis=1) < 0.4
        >>> bool(np.allclose(X[inner], [1.0, 0.0, 0.0], atol=1e-2))
        True
        """
        src = self._sources(sources)
        a, three = source_vectors(vectors, src)
        if three:
            z = tangent_to_complex_unchecked(
                self.bases, a.astype(np.float64), TANGENT_RTOL, "vectors", src
            )
        else:
            z = a.astype(np.complex128)
        out = self._transport(src, z)
        if not three:
            return out
        B = self.bases
        return out.real[:, None] * B.e1 + out.imag[:, None] * B.e2

    def _affine_rhs(self, w: FloatArray) -> np.ndarray:
        """``(B w)_i = sum_j w_ij e_ij w_j``: the translation part of the affine connection.

        ``e_ij`` is the edge vector from ``i`` to ``j`` in ``i``'s tangent basis
        (``l_ij exp(i phi_ij)``, unit frame) and ``w_ij`` the cotan weight of ``L``.
        """
        ts = self._ops.tangent
        F = self._ops.F
        l = self._ops.lengths[:, [2, 0, 1]]  # edge F[f,k] -> F[f,k+1] is opposite corner k+2
        wgt = 0.5 * self._ops.cot[:, [2, 0, 1]]
        nxt = _NEXT
        e_ij = l * np.exp(1j * ts.angles)
        e_ji = l * np.exp(1j * (ts.angles[:, nxt] + ts.corner_angles[:, nxt]))
        i, j = F, F[:, nxt]
        re = (wgt * e_ij * w[j]).ravel()
        rj = (wgt * e_ji * w[i]).ravel()
        n = self._n
        out = np.bincount(i.ravel(), re.real, minlength=n) + 1j * np.bincount(
            i.ravel(), re.imag, minlength=n)
        out += np.bincount(j.ravel(), rj.real, minlength=n) + 1j * np.bincount(
            j.ravel(), rj.imag, minlength=n)
        return out

    def log_map(self, source: int, *, strategy: LogMapStrategy = "affine") -> np.ndarray:
        r"""Logarithmic map from ``source``: each vertex's geodesic polar coordinates (pointwise).

        The affine heat method (Soliman and Crane; geometry-central's and
        potpourri3d's default ``"AffineLocal"`` log map): with the scalar heat
        :math:`w = (A + tW)^{-1}\delta_x` as homogeneous weight,

        .. math::

            (A + tL)\,z = t\,B w, \quad (B w)_i = \sum_j w_{ij}\, e_{ij}\, w_j,
            \qquad (A + tL)\,H = \delta_x,

            \log_x(y) = -\frac{z_y}{w_y}\,\frac{\overline{H_y}}{\lvert H_y\rvert},

        where :math:`e_{ij}` is the edge vector from ``i`` to ``j`` in ``i``'s
        tangent basis: ``z / w`` is the position of the source in each vertex's
        chart (exact on a flat mesh, where it is the Euclidean offset), and
        ``H``, the transport of the source's basis vector 1 (the vector heat
        method, Sharp, Soliman and Crane 2019), takes it back to the source.

        Parameters
        ----------
        source : int
            The source vertex. At a boundary vertex the tangent basis is the
            half-plane of angles ``[0, pi]`` (the corner angles rescaled by
            ``pi / Theta``), so directions are in that chart: on a straight
            boundary the Euclidean ones, at a corner of angle ``Theta`` scaled
            by ``pi / Theta``.
        strategy : {"affine", "heat_distance"}
            ``"affine"`` (default): as above. ``"heat_distance"``: the same
            directions with the length replaced by the heat-method distance
            (:class:`HeatMethodDistanceSolver`, same ``t`` and ``robust``),
            which is more accurate far from the source on curved surfaces (unit
            icosphere, 4 subdivisions: max error 0.016 against 0.057 within
            2.5 of the source; direction error 0.0022 rad for both) but not
            exact on flat ones (0.014 on a 41 x 41 unit grid against 2e-6).
            It costs two more factorisations (the heat method's), kept.

        Returns
        -------
        z : (n,) numpy.ndarray of complex128
            ``z[y]`` in the source's tangent basis: ``abs(z)`` the distance
            (units of ``V``), ``np.angle(z)`` the direction at the source of
            the geodesic to ``y`` (counter-clockwise from the source's
            reference edge, :func:`ddgkit.vertex_tangent_bases` ``e1``). 0 at
            the source and on pieces without it.

        Raises
        ------
        ParameterError
            If ``source`` is not one vertex index in range or is used by no
            face, or ``strategy`` is unknown.
        DDGError
            If the diffused vectors cancel at a vertex for every diffusion
            time (names it; see Notes of the class).

        Notes
        -----
        Sharp, Soliman and Crane's Algorithm 2 diffuses a radial field ``R``
        from the source's neighbours instead of ``z``; tried here with unit
        outward vectors weighted by their sectors, it biased the directions by
        up to 0.29 rad towards the source's edges on a regular grid, and the
        gradient of the heat-method distance by 0.037 rad on the icosphere
        above, against 2e-6 and 0.0022 rad for the affine transport.

        Cost: one scalar and one two-column complex solve (factorised at
        first use).

        References
        ----------
        .. [1] Y. Soliman, K. Crane. The affine heat method.
               https://www.yousufsoliman.com/projects/the-affine-heat-method.html
               (implemented in geometry-central's ``VectorHeatMethodSolver``).
        .. [2] N. Sharp, Y. Soliman, K. Crane. The vector heat method. ACM
               Transactions on Graphics 38(3), 2019.

        Examples
        --------
        On a flat grid the log map is the offset from the source:

        >>> import ddgkit as ddg
        >>> V, F = ddg.grid(21, 21)
        >>> s = VectorHeatSolver(V, F)
        >>> z = s.log_map(220)                       # the centre
        >>> B = s.bases
        >>> d = V - V[220]
        >>> w = d @ B.e1[220] + 1j * (d @ B.e2[220])
        >>> inner = np.abs(d).max(axis=1) < 0.35     # away from the corners
        >>> bool(np.abs(z - w)[inner].max() < 1e-4)
        True
        """
        a = np.asarray(source)
        if a.ndim != 0:
            raise ParameterError("`source` must be one vertex index", parameter="source")
        s = int(as_indices(a, self._n, name="source")[0])
        if self._ts.reference[s] < 0:
            raise ParameterError(
                f"`source` is vertex {s}, which no face uses", parameter="source", vertex=s
            )
        strat = as_option(strategy, _STRATEGIES, "strategy")
        g = 1.0 if self._gauge is None else np.conj(self._gauge[s])
        q, reach = self._affine_log(s, g)
        if strat == "affine":
            return _scale_back_complex(q, self._scale)
        if self._dist is None:
            mesh, Vv, Ff = self._mesh_args
            self._dist = (
                HeatMethodDistanceSolver(mesh, t=self._t, robust=self._robust)
                if mesh is not None
                else HeatMethodDistanceSolver(Vv, Ff, t=self._t, robust=self._robust)
            )
        d = self._dist.distance(s)
        size = np.abs(q)
        out = np.zeros(self._n, dtype=np.complex128)
        ok = reach & (size > 0)
        out[ok] = np.maximum(d[ok], 0.0) * (q[ok] / size[ok])
        return out


@mesh_function
def vector_heat_transport(
    V: ArrayLike,
    F: ArrayLike,
    sources: ArrayLike,
    vectors: ArrayLike,
    *,
    t: float | None = None,
    robust: bool = False,
    backend: Backend = "auto",
) -> np.ndarray:
    r"""Parallel transport of tangent vectors by the vector heat method, one-off (pointwise).

    Builds a :class:`VectorHeatSolver` and answers one
    :meth:`~VectorHeatSolver.transport` query:
    :math:`Y = (A + tL)^{-1} Y_0`, :math:`X = m\, Y / \lvert Y\rvert`.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles, consistently oriented and manifold.
    sources : int or (s,) array_like of int
        Source vertices.
    vectors : complex, (s,) array_like of complex, or (s, 3) array_like of float
        One tangent vector per source (complex in the sources' bases, or 3D).
    t : float, optional
        Diffusion time; default ``h**2`` (mean edge length squared).
    robust : bool
        Intrinsic Delaunay operators (see :class:`VectorHeatSolver`).
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation backend; ``"auto"`` is ``"cvxopt"`` here (fastest
        factorisation, one query).

    Returns
    -------
    X : (n,) numpy.ndarray of complex128, or (n, 3) of float64
        The transported field, complex in each vertex's basis or 3D like ``vectors``.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    ParameterError
        On a bad source, a bad ``vectors`` shape or a vector that is not tangent.

    See Also
    --------
    VectorHeatSolver : Factorises once for many queries.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(subdivisions=2)
    >>> X = vector_heat_transport(V, F, 0, 2.0 + 0j)
    >>> bool(np.allclose(np.abs(X), 2.0)), bool(abs(X[0] - 2.0) < 1e-12)
    (True, True)
    """
    solver = VectorHeatSolver(V, F, t=t, robust=robust,
                              backend=cast(Backend, choose_backend(backend, few_solves=True)))
    return solver.transport(sources, vectors)


@mesh_function
def vector_heat_extend(
    V: ArrayLike,
    F: ArrayLike,
    sources: ArrayLike,
    values: ArrayLike,
    *,
    t: float | None = None,
    robust: bool = False,
    backend: Backend = "auto",
) -> FloatArray:
    r"""Scalar extension by heat (nearest-source values), one-off (pointwise).

    :math:`u = (A + tW)^{-1}(\sum v_s\delta_s) \,/\, (A + tW)^{-1}(\sum \delta_s)`
    (:meth:`VectorHeatSolver.extend`).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    sources : int or (s,) array_like of int
        Source vertices.
    values : float or (s,) array_like of float
        One value per source.
    t : float, optional
        Diffusion time; default ``h**2``.
    robust : bool
        Intrinsic Delaunay operators.
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation backend; ``"auto"`` is ``"cvxopt"`` here.

    Returns
    -------
    u : (n,) numpy.ndarray of float64
        The extended values (0 on pieces without a source).

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    ParameterError
        On a bad source or ``values``.

    See Also
    --------
    VectorHeatSolver.extend

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.grid(5, 5)
    >>> u = vector_heat_extend(V, F, [0, 24], [0.0, 1.0])
    >>> bool(u[0] < 0.01 and u[24] > 0.99), round(float(u[12]), 3)
    (True, 0.5)
    """
    solver = VectorHeatSolver(V, F, t=t, robust=robust,
                              backend=cast(Backend, choose_backend(backend, few_solves=True)))
    return solver.extend(sources, values)


@mesh_function
def log_map(
    V: ArrayLike,
    F: ArrayLike,
    source: int,
    *,
    t: float | None = None,
    robust: bool = False,
    backend: Backend = "auto",
) -> np.ndarray:
    r"""Logarithmic map from one vertex by the vector heat method, one-off (pointwise).

    :math:`\log_x(y) = d(y)\, (R/H) / \lvert R/H\rvert` as in
    :meth:`VectorHeatSolver.log_map`.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles, consistently oriented and manifold.
    source : int
        The source vertex (on the boundary: see :meth:`VectorHeatSolver.log_map`).
    t : float, optional
        Diffusion time; default ``h**2``.
    robust : bool
        Intrinsic Delaunay operators (and the robust heat-method distance).
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation backend; ``"auto"`` is ``"cvxopt"`` here.

    Returns
    -------
    z : (n,) numpy.ndarray of complex128
        Geodesic polar coordinates in the source's tangent basis (distance
        ``abs(z)`` in units of ``V``).

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    ParameterError
        If ``source`` is out of range.

    See Also
    --------
    VectorHeatSolver.log_map

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=2.0, subdivisions=3)
    >>> z = log_map(V, F, 0)
    >>> mid = int(np.argmin(abs(V @ V[0])))
    >>> bool(abs(abs(z[mid]) - np.pi) < 0.05)
    True
    """
    solver = VectorHeatSolver(V, F, t=t, robust=robust,
                              backend=cast(Backend, choose_backend(backend, few_solves=True)))
    return solver.log_map(source)
