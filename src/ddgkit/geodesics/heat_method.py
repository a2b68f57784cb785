r"""Geodesic distance by the heat method (Crane, Weischedel and Wardetzky; SCOPE A8).

Three steps, each a sparse linear-algebra operation:

1. heat flow for a short time ``t``: :math:`(A + tW)\,u = \delta_S`;
2. the normalised negative gradient per face: :math:`X = -\nabla u / \lVert\nabla u\rVert`;
3. a Poisson equation for the potential whose gradient best matches ``X``:
   :math:`W\phi = -\operatorname{div} X` (integrated divergence), then shift.

``W`` is the positive semi-definite cotan matrix and ``A`` the lumped mass
matrix; both (and their factorisations) are built once by
:class:`HeatMethodDistanceSolver`.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
import scipy.sparse as sp

from .._frame import scale_back as _scale_back
from .._frame import unit_frame as _unit_frame
from .._mesh import Mesh, mesh_input
from .._typing import ArrayLike, BoolArray, FloatArray, IndexArray
from .._validate import as_flag, as_indices, as_mesh, as_option, as_positive, mesh_function
from ..errors import ParameterError
from ..geometry.metric import mean_edge_length_unchecked, metric_unchecked
from ..mesh.edges import edge_topology_unchecked
from ..mesh.topology import connected_components_unchecked
from ..operators.fem import (
    divergence_operator,
    divergence_operator_intrinsic,
    gradient_operator,
    gradient_operator_intrinsic,
    hat_gradients_intrinsic,
)
from ..operators.intrinsic_delaunay import delaunay_metric, laplace_operators
from ..operators.intrinsic_refinement import DEFAULT_MIN_ANGLE, refine_metric
from ..operators.laplacian import cotan_laplacian
from ..operators.mass import mass_matrix
from ..solvers import (
    Backend,
    DirichletSPDSolver,
    SPDSolver,
    abs_row_sums,
    add_diagonal,
    choose_backend,
)

__all__ = ["HeatMethodDistanceSolver", "heat_method_distance", "HeatBoundary"]

HeatBoundary = Literal["neumann", "dirichlet", "average"]
#: A + tW with a condition number bounded by this (Gershgorin over min A_ii) cannot
#: be numerically singular: its factorisation needs no test solve (the probe's growth
#: limit is 1.35e14)
_COND_SKIP_PROBE = 1e12
_BOUNDARIES = ("neumann", "dirichlet", "average")
#: refine=True: a face is refined (besides those with an angle below 25 degrees)
#: if its circumradius exceeds the mean of its corners' size bounds; an input
#: vertex's bound is REFINE_SIZE times the mean length of its edges, at most
#: REFINE_CAP times the input's mean edge length (an inserted vertex takes the
#: mean bound of the face or side it splits)
REFINE_SIZE = 0.55
REFINE_CAP = 1.5


def _vertex_spacing(l: FloatArray, F: IndexArray, n: int) -> FloatArray:
    """Mean length of the face sides at every vertex, (n,) (inf where no face)."""
    # side k of a face joins its corners k + 1 and k + 2
    ends = np.concatenate([F[:, [1, 2, 0]].ravel(), F[:, [2, 0, 1]].ravel()])
    w = np.concatenate([l.ravel(), l.ravel()])
    tot = np.bincount(ends, weights=w, minlength=n)
    cnt = np.bincount(ends, minlength=n)
    out = np.full(n, np.inf)
    np.divide(tot, cnt, out=out, where=cnt > 0)
    return out


class HeatMethodDistanceSolver:
    r"""Geodesic distance by the heat method, with both factorisations reused.

    For sources ``S`` each query solves

    .. math::

        (A + tW)\,u = \delta_S, \qquad
        X_f = -\frac{\nabla u|_f}{\lVert \nabla u|_f \rVert}, \qquad
        W \phi = -\operatorname{div} X,

    with ``W`` the PSD cotan matrix, ``A`` the lumped barycentric mass matrix
    (a third of the incident face areas, as in Crane et al.),
    :math:`(\operatorname{div} X)_i = \tfrac12 \sum_{f \ni i} \cot\theta_1\,
    e_1\cdot X_f + \cot\theta_2\, e_2 \cdot X_f` the *integrated* divergence
    and :math:`\delta_S` the indicator of the sources. The distance is
    :math:`\phi` shifted so that its minimum over the sources is 0.

    Parameters
    ----------
    V : Mesh or (n, 3) array_like of float
        A :class:`~ddgkit.Mesh` (then ``F`` is omitted, and its validated
        arrays and cached operators are used), or vertex positions.
    F : (m, 3) array_like of int, optional
        Triangles (with positions ``V``).
    t : float, optional
        Diffusion time (units of length squared). Default ``h**2`` (Crane et
        al.'s recommendation, also potpourri3d's default) with ``h`` the mean
        edge length of the triangulation the heat flows on: the intrinsic
        Delaunay one when ``robust`` (as geometry-central; its flips shorten
        edges, so on meshes with many slivers ``t`` is smaller than from the
        input edges: 14 % on homer), or the refined one with ``refine``,
        else the input mesh.
    robust : bool
        Default ``True``: intrinsically mollify the edge lengths (Sharp and
        Crane 2020), flip to the intrinsic Delaunay triangulation
        (:func:`ddgkit.intrinsic_delaunay`) and build ``W``, ``A``, the
        gradient and the divergence all on that triangulation, from its
        edge lengths (each face laid out in the plane). On a mesh with
        boundary or non-manifold edges the flips run on the tufted cover
        (``cover="tufted"``), where those edges are flippable too, as in
        geometry-central's robust solver. ``False``: the plain
        cotan operators of the input triangulation
        (:func:`ddgkit.cotan_laplacian`, :func:`ddgkit.gradient_operator`,
        :func:`ddgkit.divergence_operator`).
    boundary : {"neumann", "dirichlet", "average"}
        Boundary condition of the heat step on meshes with boundary (it is
        irrelevant on closed meshes). ``"dirichlet"`` sets ``u = 0`` on
        the boundary vertices and refuses sources on the boundary;
        ``"average"`` uses the mean of the Neumann and Dirichlet heat (Crane
        et al. 2013, Sec. 3.3), which is the most accurate near the boundary
        (its Dirichlet half leaves boundary sources free). The Poisson step
        always uses the natural (Neumann) condition.
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation backend of both systems (:mod:`ddgkit.solvers`).
        ``"auto"`` takes ``"cvxopt"`` when it imports: its factorisations
        are 3-4x faster than cholespy's, and ddgkit's own solves on its factor
        (:mod:`ddgkit.solvers`) answer a query about as fast as cholespy
        (one source: the forward solve visits only the source's
        elimination-tree path). Benchmark run of 2026-12-21: nefertiti, 100k
        faces, precompute 0.24 s against 0.82 s, one query 9.2 ms against
        10 ms; ogre subdivided once, 500k faces, 1.65 s against 4.4 s, 57 ms
        against 60 ms. On cvxopt the two factorisations share one conversion
        of the sparsity pattern (``W`` is pinned without changing it) and,
        where ddgkit solves in place, one symbolic factorisation. ``W`` is
        factorised with the fill-reducing order of ``A + tW`` (the same
        sparsity pattern) on the backends that take one (SuperLU, cvxopt).
    refine : bool
        Default ``False``. ``True`` (needs ``robust`` and
        ``boundary="neumann"``): build every operator on the intrinsic
        Delaunay *refinement* (:func:`ddgkit.intrinsic_delaunay_refine`,
        Sharp, Soliman and Crane 2019) instead of the flipped triangulation:
        circumcentres are inserted until every angle is at least 25 degrees
        and every circumradius at most a local size: ``REFINE_SIZE = 0.55``
        times the mean length of the input edges at the face's corners
        (averaged over its corners; an inserted vertex takes the mean of the
        face or side it splits), at most ``REFINE_CAP = 1.5`` times the
        input's mean edge length (at most ``4 n + 100`` insertions; about
        one per input vertex on the shared meshes), boundary edges split
        where encroached, on the tufted cover only for non-manifold edges.
        The heat flows on the ``N = n + k`` vertices; the distance is read on
        the input vertices, which come first. Default ``t`` is then ``h**2``
        of the refined triangulation (Notes: measured against keeping ``t``
        of the input).

    Attributes
    ----------
    W : (n, n) scipy.sparse.csr_array
        Cotan stiffness matrix used (PSD); (N, N) with ``refine``.
    A : (n, n) scipy.sparse.csr_array
        Lumped mass matrix used; (N, N) with ``refine``.
    t : float
        Diffusion time.
    robust : bool
        Whether the robust operators are used.
    boundary : str
        The boundary condition.
    n_flips : int
        Number of intrinsic edge flips (0 when ``robust=False`` or when the
        mesh is already intrinsically Delaunay).
    n_inserted : int
        Vertices inserted by the refinement (0 unless ``refine``).
    backend : str
        The factorisation backend in use.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    ParameterError
        If ``t`` is not positive (names ``t``), ``boundary`` or
        ``backend`` is unknown, or ``refine`` is asked without ``robust`` or
        with a boundary condition other than ``"neumann"``.

    See Also
    --------
    heat_method_distance : One-off wrapper.
    fast_marching_distance, dijkstra_distance : Other distances.
    ddgkit.solvers.SPDSolver : The factorisations.

    Notes
    -----
    Null space: ``W`` is singular (constants on every connected component).
    The Poisson step uses :class:`~ddgkit.solvers.SPDSolver` with
    ``nullspace="constant"``, which pins one vertex per component and removes
    the per-component mean of the right-hand side; the result is then shifted
    per component so that the smallest value over its sources is 0. Vertices
    of a component without a source (and vertices used by no face) get
    ``+inf``, found with ``scipy.sparse.csgraph.connected_components``.

    Sign: the heat method solves :math:`\Delta\phi = \nabla\cdot X` with
    the (negative semi-definite) Laplace-Beltrami operator; in ddgkit's
    integrated, PSD form that is ``W phi = -div X``, so that ``phi`` grows
    away from the sources, since ``X`` points away from them.

    Erratum: the thesis writes the Poisson step with ``A div X`` on the
    right-hand side; the divergence of Crane et al. is already integrated
    over the dual cell, so no mass matrix multiplies it (SCOPE errata).

    Accuracy: the error is largest next to the sources (the first ring is
    ~19 % off in relative terms at every resolution) and is smoothed over a
    width of about ``sqrt(t)``. With the default ``t`` the mean relative
    error on unit icospheres is 3.8e-2, 2.0e-2, 1.1e-2, 7.0e-3 and 4.9e-3 at
    2 to 6 subdivisions, i.e. about first order on coarse meshes, slowing
    down on fine ones. Against the exact polyhedral distance (mean relative
    error over random sources, ``benchmarks/geodesic_accuracy.py --survey``)
    it is 2.0e-2 on spot, 1.2e-2 on the Stanford bunny and 8.6e-3 on
    nefertiti. potpourri3d's robust solver (geometry-central) runs the same
    algorithm; the two agree to within 0.6 % on the meshes under 70k faces
    (ddgkit ahead on cow and rocker-arm; behind on spot by 0.10 +- 0.02 %
    over 100 random sources, on the bunny by 0.5 +- 0.5 % in mean and
    2.4 +- 0.2 % in max relative error over 36) and ddgkit is 10 % more
    accurate on nefertiti (100k faces) and 11 % on the 82k-face icosphere. The difference is
    geometry-central's Poisson solve with ``W + 1e-6 I``, a fixed shift
    that damps the lowest modes: on small meshes it happens to offset the
    heat method's slight overestimate of long distances, on larger ones
    (where ``W``'s smallest eigenvalues are smaller) it biases distances
    down; ddgkit solves with ``W`` and its exact constant null space. Slightly
    negative values can occur next to a source on coarse meshes.

    Refinement (``refine=True``): against the exact polyhedral distance
    (``benchmarks/geodesic_accuracy.py --refined``: 8 random sources per
    mesh, paired, seed 2026) the mean relative error is 0.61-0.81 times
    potpourri3d's robust solver's on all nine shared meshes (spot 0.70,
    cheburashka 0.81, cow 0.74, fandisk 0.74, homer 0.77, nefertiti 0.61,
    ogre 0.70, rocker-arm 0.74, stanford-bunny 0.72; smaller for 70 of the
    72 sources; ddgkit's unrefined error is within 0.5 % of potpourri3d's),
    with 0.82-1.05 insertions per input vertex. The size bound follows the
    input's local spacing: a global one (0.55 times the mean edge length,
    the earlier default) was more accurate on the graded meshes (nefertiti
    0.42, rocker-arm 0.52, cow 0.56, ogre 0.65) but splits every large face
    of a graded mesh down to the mean spacing (2.7 insertions per vertex
    on ogre: a precompute 3.3x potpourri3d's at 500k faces); a looser
    global one misses the accuracy on the uniform meshes (0.75 times:
    cheburashka 0.89, fandisk 0.95; no size bound: 0.94-1.02 on six of
    the nine), and a local one without the cap leaves the coarse regions
    of nefertiti coarse (0.87). The precompute is 2.5-3.2x the unrefined
    one (the factorisations of the larger system dominate) and 1.0-2.7x
    potpourri3d's in the same run (within 1.5x on cheburashka and
    nefertiti; 1.7x on ogre, 124k faces); benchmark row
    ``heat_refined_precompute``: 1.06 s against 0.93 s on nefertiti
    (1.14x), 4.97 s against 4.05 s on ogre subdivided once (496k faces,
    1.23x), 25.0 s against 20.1 s subdivided twice (1.98M faces, 1.25x).
    Keeping
    ``t = h**2`` of the input instead of the refined spacing was less
    accurate on every mesh tried (at a size bound of 0.7 h: 0.97 against
    0.83 of potpourri3d's error on spot, 0.83 against 0.60 on cow, 1.12
    against 0.79 on homer). On meshes that are already regular the
    refinement loses accuracy: on an icosphere (4 subdivisions, sources
    0, n/3 and 2n/3: 1.33e-2 against 1.03e-2 without it) and on a
    structured disk, whose symmetric triangles it replaces by irregular
    ones; on a UV sphere (32 x 64, its slivers at the poles) it gains
    (1.17e-2 against 1.91e-2).

    Cost: ``A + tW`` and ``W`` are factorised once in the constructor; each
    :meth:`distance` call is two back-substitutions plus two sparse
    products. ``"average"`` with a source on the boundary refactorises
    ``A + tW`` for that query (the source is left free in the Dirichlet
    half). ``"dirichlet"`` refuses such a source: with ``u = 0`` on the
    rest of the boundary its heat leaks out at once (a corner source of a
    grid is joined only to pinned vertices, and the result is meaningless:
    a mean error of 0.70 on the unit square, against 0.015 for Neumann).

    Thesis: Sec. 4.3.2, eq. 4.10 and Algorithm 7 (SCOPE A8). The thesis
    writes the heat step as ``(A + tW) u = A delta_x``; for one source that is
    the indicator right-hand side up to a factor, which the normalisation of
    ``X`` removes (with several sources ddgkit weights them equally, as
    Crane et al. do). Its text also states ``Delta phi = -div X``, the
    opposite sign to Crane et al.'s ``Delta phi = div X``; ddgkit follows
    Crane et al.

    References
    ----------
    .. [1] K. Crane, C. Weischedel, M. Wardetzky. Geodesics in heat: a new
           approach to computing distance based on heat flow. ACM
           Transactions on Graphics 32(5), 2013.
    .. [2] K. Crane, C. Weischedel, M. Wardetzky. The heat method for
           distance computation. Communications of the ACM 60(11), 2017.
    .. [3] N. Sharp, K. Crane. A Laplacian for nonmanifold triangle meshes.
           Computer Graphics Forum 39(5), 2020.
    .. [4] N. Sharp, Y. Soliman, K. Crane. Navigating intrinsic
           triangulations. ACM Transactions on Graphics 38(4), 2019.

    Examples
    --------
    On a unit icosphere the distance to the antipode is close to pi:

    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    >>> solver = HeatMethodDistanceSolver(V, F)
    >>> d = solver.distance(0)
    >>> far = int(np.argmin(V @ V[0]))
    >>> bool(abs(d[far] - np.pi) < 0.1), float(d[0])
    (True, 0.0)
    """

    def __init__(
        self,
        V: ArrayLike | Mesh,
        F: ArrayLike | None = None,
        *,
        t: float | None = None,
        robust: bool = True,
        boundary: HeatBoundary = "neumann",
        backend: Backend = "auto",
        refine: bool = False,
    ) -> None:
        # the fast factorisation (cvxopt: each query is two solves; see `backend`)
        self._backend = choose_backend(backend, few_solves=True)
        mesh, V, F = mesh_input(V, F)
        Vv, Ff = as_mesh(V, F)
        n = Vv.shape[0]
        # solve in a unit-size frame (positions / s, s an exact power of two):
        # no area or length over/underflows; t scales as s^2, distances as s
        Vv, sc = _unit_frame(Vv, Ff)
        self._scale = sc
        # the edge table serves h, the boundary and the choice of cover: build it once
        topo = mesh.edge_topology if mesh is not None else edge_topology_unchecked(Ff, n)
        tt = None if t is None else as_positive(t, "t")
        self._boundary = as_option(boundary, _BOUNDARIES, "boundary")
        self._robust = as_flag(robust, "robust")
        self._n = n
        self._n_flips = 0
        self._n_inserted = 0
        self._refine = as_flag(refine, "refine")
        if self._refine and not self._robust:
            raise ParameterError(
                "`refine=True` refines the intrinsic triangulation of the robust "
                "route; it needs robust=True", parameter="refine",
            )
        if self._refine and self._boundary != "neumann":
            raise ParameterError(
                f"`refine=True` supports boundary='neumann' only (the refinement runs on "
                f"the tufted cover, which has no boundary), got {self._boundary!r}",
                parameter="boundary",
            )
        N = n  # vertices of the triangulation the heat flows on (input ones first)

        Fi = Ff
        if self._robust:
            # mollified lengths, then edge flips; on a mesh with boundary or
            # non-manifold edges the flips run on the tufted cover, where those
            # edges are flippable too (as geometry-central's robust solver)
            tufted = bool((topo.edge_face_count != 2).any())
            if self._refine:
                # the refinement splits boundary edges itself: the tufted cover
                # (which doubles the insertions) only for non-manifold edges
                tufted = bool((topo.edge_face_count > 2).any())
            cover = "tufted" if tufted else "none"
            met0 = metric_unchecked(Vv, Ff, "mollify")
            if self._refine:
                # intrinsic_delaunay_refine(Vv, Ff, cover=...): flips, then
                # circumcentres inserted until every angle is >= 25 degrees
                # a size bound that follows the input's local spacing (a global
                # one splits every large face of a graded mesh down to the mean
                # spacing: 2.7 insertions per vertex on ogre), capped so that the
                # coarsest regions are refined too
                h_in = mean_edge_length_unchecked(Vv, Ff, topo.E) / met0.scale
                bound = np.minimum(REFINE_SIZE * _vertex_spacing(met0.lengths, Ff, n),
                                   REFINE_CAP * h_in)
                r = refine_metric(
                    met0, Ff, n, min_angle=float(np.deg2rad(DEFAULT_MIN_ANGLE)),
                    max_insertions=4 * n + 100, cover=cover, topo=topo,
                    max_circumradius=bound,
                )
                met, Fi, flips, N = r.metric, r.F, r.n_flips, r.n_vertices
                self._n_inserted = r.n_inserted
            else:
                # intrinsic_delaunay(Vv, Ff, cover=...) on the edge table built above
                met, Fi, flips = delaunay_metric(met0, Ff, n, 1000, cover, topo)
            l = met.lengths * met.scale
            self._n_flips = int(flips)
            half = 0.5 if tufted else 1.0  # the cover's metric is twice the surface's
            # W and A of the flipped metric, halved on the cover: the operators of
            # intrinsic_delaunay_laplacian(..., mass="barycentric", cover=...)
            ops = laplace_operators(met, Fi, N, "barycentric", cover)
            self._W, self._A = sp.csr_array(ops.W), sp.csr_array(ops.A)
            # the FEM gradient and divergence of the flipped metric (integrated with
            # half the area on the cover): as arrays for the fused kernel, as
            # operators (built at first use) otherwise
            G, area = hat_gradients_intrinsic(l)
            self._hat: tuple[FloatArray, FloatArray] | None = (G, area * half)
            self._fem_args: tuple[Any, ...] = (l, Fi, N, half)
            # h of the triangulation the heat flows on: every edge of it has two
            # sides (the cover is closed), so the mean over sides is the mean over
            # edges (refined on a mesh with boundary: the mean over face sides)
            h = float(np.mean(l)) if l.size else 0.0
        else:
            self._W = cotan_laplacian(Vv, Ff)
            self._A = mass_matrix(Vv, Ff, kind="barycentric")
            self._hat = None
            self._fem_args = (Vv, Ff)
            h = mean_edge_length_unchecked(Vv, Ff, topo.E)
        if tt is None:
            tu = h * h if h > 0 else 1.0
            tt = float(tu) * sc * sc  # Python floats: inf, not a warning, if unrepresentable
        else:
            tu = tt / sc / sc
        self._t = tt
        self._tu = tu
        self._N = N
        self._F = Fi
        self._fem: tuple[sp.csr_array, sp.csr_array] | None = None

        comps = (
            mesh.connected_components if mesh is not None
            else connected_components_unchecked(Ff, n)
        )
        self._labels = comps.vertex_labels  # -1: vertex used by no face
        self._ncomp = comps.count
        self._unused = np.flatnonzero(self._labels < 0)
        self._bmask: BoolArray = np.zeros(n, dtype=bool)
        if self._boundary != "neumann":
            be = topo.E[topo.edge_face_count == 1]
            self._bmask[be.ravel()] = True

        self._heat = self._heat_solver(self._unused)
        self._heat_d = None
        if self._boundary != "neumann" and self._bmask.any():
            fixed = np.union1d(np.flatnonzero(self._bmask), self._unused)
            self._heat_d = self._heat_solver(fixed)
        # W has the sparsity pattern of A + tW: reuse its fill-reducing order (SuperLU,
        # cvxopt; cholespy orders by itself)
        like = self._heat if isinstance(self._heat, SPDSolver) else None
        order = like.ordering if like is not None else None
        # W is assembled here, exactly symmetric: no symmetry check
        self._poisson = SPDSolver(
            self._W, nullspace="constant", ordering=order, backend=self._backend,
            symmetry_rtol=np.inf,
        )

    def _fem_operators(self) -> tuple[sp.csr_array, sp.csr_array]:
        """The face gradient and integrated divergence (:mod:`ddgkit.operators.fem`)."""
        if self._fem is None:
            if self._hat is not None:  # the flipped metric; "drop": zero-area faces add nothing
                l, Fi, n, half = self._fem_args
                grad = gradient_operator_intrinsic(l, Fi, n_vertices=n, degenerate="drop")
                div = divergence_operator_intrinsic(l, Fi, n_vertices=n, degenerate="drop")
                self._fem = grad, sp.csr_array(div * half)
            else:
                V, F = self._fem_args
                self._fem = gradient_operator(V, F), divergence_operator(V, F)
        return self._fem

    def _heat_solver(self, fixed: IndexArray) -> SPDSolver | DirichletSPDSolver:
        M = add_diagonal(self._W, self._A.diagonal(), scale=self._tu)
        if fixed.size == self._N and self._N:
            # no face: every vertex is unused and no heat flows. Any u will do, since
            # _shift gives such vertices 0 (a source) or inf without reading phi
            return SPDSolver(sp.eye_array(self._N, format="csr"), backend=self._backend)
        if fixed.size == 0:
            # assembled here, exactly symmetric: no symmetry check. The probe (a test
            # solve) is skipped where the condition number is bounded: W is PSD, so
            # lambda_min >= min A_ii, and lambda_max <= the largest absolute row sum
            a = self._A.diagonal()
            lo = float(a.min()) if a.size else 0.0
            hi = float(np.max(abs_row_sums(M))) if a.size else 0.0
            bounded = lo > 0 and hi <= _COND_SKIP_PROBE * lo
            return SPDSolver(M, symmetry_rtol=np.inf, probe=not bounded, backend=self._backend)
        return DirichletSPDSolver(M, fixed, backend=self._backend)

    # read-only views -------------------------------------------------------
    @property
    def W(self) -> sp.csr_array:
        """The cotan stiffness matrix used (PSD)."""
        return self._W

    @property
    def A(self) -> sp.csr_array:
        """The lumped mass matrix used (in units of ``V`` squared)."""
        if self._scale == 1.0:
            return self._A
        with np.errstate(over="ignore"):  # +inf where the area exceeds float64
            return sp.csr_array((self._A * self._scale) * self._scale)

    @property
    def t(self) -> float:
        """The diffusion time."""
        return self._t

    @property
    def robust(self) -> bool:
        """Whether the robust (mollified / intrinsic) operators are used."""
        return self._robust

    @property
    def boundary(self) -> str:
        """The boundary condition of the heat step."""
        return self._boundary

    @property
    def backend(self) -> str:
        """The factorisation backend in use."""
        return self._backend

    @property
    def n_inserted(self) -> int:
        """Vertices inserted by the intrinsic Delaunay refinement (0 unless ``refine``)."""
        return self._n_inserted

    @property
    def n_flips(self) -> int:
        """Edge flips made by the intrinsic Delaunay triangulation (0 if not robust)."""
        return self._n_flips

    def __repr__(self) -> str:
        return (
            f"HeatMethodDistanceSolver(n={self._n}, t={self._t:.4g}, robust={self._robust}, "
            f"boundary={self._boundary!r})"
        )

    # queries ---------------------------------------------------------------
    def _solve_heat(self, solver: SPDSolver | DirichletSPDSolver, rhs: FloatArray) -> FloatArray:
        if isinstance(solver, DirichletSPDSolver):
            return solver.solve(rhs, 0.0)
        return solver.solve(rhs, check_finite=False)  # built here from validated sources

    def _heat_dirichlet(self, src: IndexArray, rhs: FloatArray) -> FloatArray:
        on_boundary = self._bmask[src]
        if on_boundary.any():
            fixed = np.setdiff1d(
                np.union1d(np.flatnonzero(self._bmask), self._unused), src[on_boundary]
            )
            solver: SPDSolver | DirichletSPDSolver = self._heat_solver(fixed)
        else:
            assert self._heat_d is not None
            solver = self._heat_d
        return self._solve_heat(solver, rhs)

    def distance(self, sources: ArrayLike) -> FloatArray:
        r"""Geodesic distance from the nearest of ``sources`` (pointwise).

        Parameters
        ----------
        sources : int or (s,) array_like of int
            Source vertices.

        Returns
        -------
        d : (n,) numpy.ndarray of float64
            Distance in units of ``V``; its minimum over the sources of each
            component is 0. ``+inf`` at vertices not connected to any source.

        Raises
        ------
        ParameterError
            If a source is out of range, or on the boundary with
            ``boundary="dirichlet"`` (names ``sources`` and the vertex).

        Examples
        --------
        >>> import ddgkit as ddg
        >>> V, F = ddg.icosphere(radius=1.0, subdivisions=2)
        >>> s = HeatMethodDistanceSolver(V, F)
        >>> d = s.distance([0, 5])
        >>> bool(d.min() == 0.0 and d.max() < 3.2)
        True
        """
        src = np.unique(as_indices(sources, self._n, name="sources"))
        if self._boundary == "dirichlet" and self._bmask[src].any():
            v = int(src[self._bmask[src]][0])
            raise ParameterError(
                f"`sources` holds vertex {v}, which is on the boundary: the Dirichlet "
                "condition u = 0 there contradicts a source; use boundary='average' or "
                "'neumann' for boundary sources",
                parameter="sources",
                vertex=v,
            )
        if self._F.shape[0] == 0:  # no face: 0 at the sources, inf elsewhere
            return self._shift(np.zeros(self._n), src)
        rhs = np.zeros(self._N)
        rhs[src] = 1.0
        if self._heat_d is None:  # Neumann, or a mesh without boundary
            u = self._solve_heat(self._heat, rhs)
        elif self._boundary == "dirichlet":
            u = self._heat_dirichlet(src, rhs)
        else:  # average of the two heat flows
            u = 0.5 * (self._solve_heat(self._heat, rhs) + self._heat_dirichlet(src, rhs))
        tiny = np.finfo(np.float64).tiny
        if self._hat is not None:
            from .._kernels.geometry import heat_poisson_rhs  # compiled, fused

            b = heat_poisson_rhs(u, self._F, *self._hat, self._N, tiny)
        else:
            grad, div = self._fem_operators()
            g = (grad @ u).reshape(self._F.shape[0], -1)
            norm = np.linalg.norm(g, axis=1)
            X = np.where(norm[:, None] > tiny, -g / np.maximum(norm, tiny)[:, None], 0.0)
            b = -(div @ X.ravel())
        phi = self._poisson.solve(b, check_finite=False)  # finite by construction
        return self._shift(phi[: self._n], src)  # the input vertices come first

    def _shift(self, phi: FloatArray, src: IndexArray) -> FloatArray:
        lab = self._labels
        d = np.full(self._n, np.inf)
        # isolated source vertices (used by no face) are at distance 0 from themselves
        d[src[lab[src] < 0]] = 0.0
        s = src[lab[src] >= 0]
        if s.size == 0:
            return d
        if self._ncomp == 1 and self._unused.size == 0:  # one piece, every vertex on it
            return _scale_back(phi - phi[s].min(), self._scale)
        low = np.full(self._ncomp, np.inf)
        np.minimum.at(low, lab[s], phi[s])
        reach = (lab >= 0) & np.isfinite(low[np.maximum(lab, 0)])
        d[reach] = phi[reach] - low[lab[reach]]
        return _scale_back(d, self._scale)


@mesh_function
def heat_method_distance(
    V: ArrayLike,
    F: ArrayLike,
    sources: ArrayLike,
    *,
    t: float | None = None,
    robust: bool = True,
    boundary: HeatBoundary = "neumann",
    backend: Backend = "auto",
    refine: bool = False,
) -> FloatArray:
    r"""Geodesic distance by the heat method, one-off (pointwise).

    Builds a :class:`HeatMethodDistanceSolver` and answers one query: the
    heat flow :math:`(A + tW)u = \delta_S`, the field
    :math:`X = -\nabla u / \lVert\nabla u\rVert` and the Poisson equation
    :math:`W\phi = -\operatorname{div}X` (integrated divergence). For several
    queries on one mesh, keep the solver instead.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    sources : int or (s,) array_like of int
        Source vertices.
    t : float, optional
        Diffusion time; default ``h**2`` as in :class:`HeatMethodDistanceSolver`.
    robust : bool
        Mollified / intrinsic operators (default) or the plain cotan ones.
    boundary : {"neumann", "dirichlet", "average"}
        Boundary condition of the heat step.
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation backend. ``"auto"`` takes ``"cvxopt"`` when it imports:
        each of the two factorisations serves one solve here, where its
        faster factorisation wins, and ``W`` reuses the ordering of
        ``A + tW`` (measured on nefertiti, 100k faces: 0.27 s against 0.76 s
        with cholespy; :mod:`ddgkit.solvers`).
    refine : bool
        Solve on the intrinsic Delaunay refinement (see
        :class:`HeatMethodDistanceSolver`); the distances are on the input
        vertices.

    Returns
    -------
    d : (n,) numpy.ndarray of float64
        Distance in units of ``V``; 0 at the nearest source, ``+inf`` where
        no source is reachable.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    ParameterError
        If a source is out of range (or on the boundary with
        ``boundary="dirichlet"``), ``t`` is not positive or ``boundary`` is
        unknown (each names its argument).

    See Also
    --------
    HeatMethodDistanceSolver : Factorises once for many queries (Notes there:
        sign, null space, erratum).

    Notes
    -----
    Erratum: the Poisson right-hand side is the integrated divergence, not
    ``A div X`` as the thesis writes (SCOPE errata); the sign is chosen so
    that the distance grows away from the sources.

    Scale: the flow is solved with the positions divided by a power of two
    near the mesh's extent (exact; ``t`` divided by its square) and the
    distances multiplied back, so any size from 1e-300 to 1e300 gives the
    scaled distances.

    References
    ----------
    .. [1] K. Crane, C. Weischedel, M. Wardetzky. Geodesics in heat: a new
           approach to computing distance based on heat flow. ACM
           Transactions on Graphics 32(5), 2013.

    Examples
    --------
    On a flat square the distance from a corner to its neighbours along
    the sides is close to the side length:

    >>> import ddgkit as ddg
    >>> V, F = ddg.grid(11, 11)
    >>> d = heat_method_distance(V, F, 0)
    >>> float(d[0]), bool(d.max() > 0)
    (0.0, True)

    On the refinement of a UV sphere (slivers at the poles) the mean error
    against the great-circle distance drops from 0.047 to 0.027:

    >>> V, F = ddg.uv_sphere(radius=1.0, n_lat=12, n_lon=24)
    >>> U = V / np.linalg.norm(V, axis=1)[:, None]
    >>> exact = np.arccos(np.clip(U @ U[60], -1, 1))
    >>> plain = np.abs(heat_method_distance(V, F, 60) - exact).mean()
    >>> refined = np.abs(heat_method_distance(V, F, 60, refine=True) - exact).mean()
    >>> round(float(plain), 3), round(float(refined), 3)
    (0.047, 0.027)
    """
    solver = HeatMethodDistanceSolver(
        V, F, t=t, robust=robust, boundary=boundary,
        backend=choose_backend(backend, few_solves=True),  # one query
        refine=refine,
    )
    return solver.distance(sources)
