r"""Intrinsic Delaunay triangulations and their Laplacian (SCOPE S15).

The cotan Laplacian of a mesh with obtuse triangles has positive
off-diagonal entries across *non-Delaunay* edges (those whose opposite
angles sum to more than :math:`\pi`), so it violates the maximum principle.
Bobenko and Springborn's remedy keeps the surface (its metric) and changes
the triangulation: flip non-Delaunay edges *intrinsically*, i.e. replace the
diagonal of the flat quadrilateral formed by its two triangles by the other
diagonal, whose length follows from the four sides, until every interior
edge satisfies :math:`\cot\alpha + \cot\beta \ge 0`. The cotan Laplacian of
the result has non-negative edge weights on *any* manifold mesh and is the
same operator on the same surface (the piecewise-flat metric is unchanged;
total area is preserved).

Algorithm (Lawson's flips, compiled: :mod:`ddgkit._kernels.flips`). The
current triangulation is a face array ``F_new`` (vertex indices, consistently
oriented), per-face lengths and a *twin* array over the ``3 m`` face sides
(side ``3 f + k`` is the side of face ``f`` opposite corner ``k``). Edges are
tracked by the identity of their two sides, never by vertex pairs, so the
self-edges and multi-edges that intrinsic flips create (two faces sharing two
edges, an edge from a vertex to itself) are handled. Non-Delaunay interior
edges (weight ``cot a + cot b < -tol``) are taken one at a time from a stack;
a flip lays the quad out in the plane (positions by the law of cosines,
heights by Kahan's Heron formula) for the new diagonal's length, rewrites
the two faces and their sides' twins, and pushes the quad's four outer
edges. Work is proportional to the edges plus the flips, O(m + flips).

Every flip of a non-Delaunay edge is possible (the quad is convex at the
edge's endpoints), and the flip algorithm terminates (Indermitsev 1995;
Bobenko and Springborn 2007). A cap of ``max_rounds`` flips per initially
non-Delaunay edge guards against surprises. At cocircular quads the diagonal kept depends on the
order of the flips.

Edges that cannot be flipped are kept as they are and treated like boundary
edges: mesh boundary, non-manifold edges (more than two faces), edges
whose two faces disagree in orientation, edges whose two sides belong to
the same face, and, with ``degenerate="drop"``, every edge of a dropped
face. Their weights may then stay negative.

With ``cover="tufted"`` the flips run on the tufted cover of Sharp and Crane
(2020) instead: every face twice, the copy reversed, glued so that a
boundary edge joins a face to its own copy and the faces around a
non-manifold edge form a cyclic tuft (in face-index order; Sharp and Crane
order them by angle around the edge, which changes which faces meet but not
the properties below). The cover is a closed oriented surface over the same
vertices, so every edge but loops and edges of dropped faces is flippable
and every weight ends non-negative; it covers the surface twice, so the
operators built on it are halved. A flip there may join a vertex to its own
mirror image (a loop edge, whose weight cancels in ``W``).
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import numpy as np
import scipy.sparse as sp

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_count, as_lengths, as_mesh, as_option, mesh_function
from ..errors import ParameterError
from ..geometry.metric import (
    Degenerate,
    Metric,
    metric_intrinsic_unchecked,
    metric_unchecked,
    rescale,
)
from ..mesh.edges import EdgeTopology, edge_topology_unchecked
from .laplacian import _cotan_matrix
from .mass import MassKind, _mass

__all__ = [
    "IntrinsicTriangulation",
    "LaplaceOperators",
    "intrinsic_delaunay",
    "intrinsic_delaunay_lengths",
    "intrinsic_delaunay_laplacian",
    "intrinsic_delaunay_laplacian_intrinsic",
]

#: an interior edge is flipped when ``cot a + cot b < -DELAUNAY_TOL``
DELAUNAY_TOL = 1e-12
_MASS_KINDS = ("voronoi", "barycentric", "consistent")
_COVERS = ("none", "tufted")
Cover = Literal["none", "tufted"]


class IntrinsicTriangulation(NamedTuple):
    """An intrinsic triangulation of the same surface (see :func:`intrinsic_delaunay`)."""

    lengths: FloatArray
    """(m, 3) side lengths, column ``k`` opposite corner ``k`` (units of ``V``)."""
    F: IndexArray
    """(m, 3) faces of the new triangulation (indices into the original vertices)."""
    n_flips: int
    """Number of edge flips performed."""


class LaplaceOperators(NamedTuple):
    """Stiffness and mass matrix of one triangulation."""

    W: sp.csr_array
    """(n, n) cotan stiffness matrix (integrated, PSD)."""
    A: sp.csr_array
    """(n, n) mass matrix (integrated, units of area)."""


def _initial_twins(
    F: IndexArray, n: int, keep: np.ndarray, topo: EdgeTopology | None = None
) -> IndexArray:
    """Twin side of every face side, -1 where the edge is not flippable."""
    m = F.shape[0]
    T = np.full(3 * m, -1, dtype=np.int64)
    if m == 0:
        return T
    t = edge_topology_unchecked(F, n) if topo is None else topo
    from .._kernels.topology import flip_twins

    # compiled pairing of the two sides of each flippable edge, O(m)
    return flip_twins(t.FE.ravel(), t.FE_sign.ravel(), t.E, t.edge_face_count,
                      np.ascontiguousarray(keep))


#: side ``k`` of face ``(a, b, c)`` is side ``_REV_SIDE[k]`` of its reversed copy ``(a, c, b)``
_REV_SIDE = np.array([0, 2, 1], dtype=np.int64)


def _tufted_cover(
    l: FloatArray, F: IndexArray, n: int, keep: np.ndarray, topo: EdgeTopology | None = None
) -> tuple[FloatArray, IndexArray, IndexArray]:
    """The tufted cover (Sharp and Crane 2020) and the twins of its sides.

    Every face appears twice, as itself (face ``f``) and reversed (face
    ``f + m``). Around each edge the sides are split into those traversing
    it from its low to its high vertex (``P``) and the others (``Q``); with
    the edge's kept faces ``f_0 < ... < f_{k-1}`` in index order, the side
    of ``f_i`` in ``P`` is glued to the side of ``f_{i+1 mod k}`` in ``Q``.
    On an interior, consistently oriented edge this glues each sheet to
    itself; a boundary edge (``k = 1``) glues a face to its own reversed
    copy, and a non-manifold edge becomes a cyclic tuft. The cover is a
    closed, oriented surface with the same vertices whose metric is twice
    the input's, so its operators are halved by the caller. Loops (an edge
    from a vertex to itself) and sides of dropped faces stay unglued (-1).
    """
    m = F.shape[0]
    Fc = np.concatenate([F, F[:, [0, 2, 1]]])
    lc = np.concatenate([l, l[:, [0, 2, 1]]])
    if m == 0:
        return lc, Fc, np.full(0, -1, dtype=np.int64)
    t = edge_topology_unchecked(F, n) if topo is None else topo
    from .._kernels.topology import tufted_twins

    # compiled: a counting sort of the sides by edge, O(m)
    T = tufted_twins(
        np.ascontiguousarray(F, dtype=np.int64),
        t.FE.ravel(),
        t.FE_sign.ravel(),
        int(t.E.shape[0]),
        np.ascontiguousarray(keep),
        _REV_SIDE,
    )
    return lc, Fc, T


def _flip_rounds(
    l: FloatArray, F: IndexArray, T: IndexArray, max_rounds: int, tol: float
) -> tuple[FloatArray, IndexArray, int]:
    """Lawson's flips one edge at a time from a stack, compiled; ``(l, F, n_flips)``."""
    l, F, _, k = flip_rounds_twins(l, F, T, max_rounds, tol)
    return l, F, k


def flip_rounds_twins(
    l: FloatArray, F: IndexArray, T: IndexArray, max_rounds: int, tol: float,
    angles: FloatArray | None = None,
) -> tuple[FloatArray, IndexArray, IndexArray, int]:
    """Lawson's flips one edge at a time from a stack, compiled; ``(l, F, T, n_flips)``.

    Not user API: ``T`` (the side twins, -1 where unflippable) is updated
    with the flips, so the caller can walk the flipped triangulation.
    ``angles`` (m, 3), optional: each corner's outgoing edge angle in the
    input's unrescaled angle coordinate, carried through the flips in place
    (see :mod:`ddgkit._kernels.flips`). The flips are the same with or
    without it.

    Work proportional to the edges plus the flips. The cap is ``max_rounds``
    flips per initially non-Delaunay edge (a round of simultaneous flips
    flips each such edge at most once; cascades need more).
    """
    from .._kernels.flips import flip_to_delaunay
    from .._kernels.geometry import unit_cot

    l = np.array(l, dtype=np.float64, order="C")
    F = np.array(F, dtype=np.int64, order="C")
    T = np.array(T, dtype=np.int64)
    c = np.empty_like(l)
    unit_cot(l, c)
    c = c.ravel()
    side = np.flatnonzero(T > np.arange(T.size))  # each flippable edge once
    cap = max_rounds * max(1, int(np.count_nonzero(c[side] + c[T[side]] < -tol)))
    ang = np.empty(0) if angles is None else np.ascontiguousarray(angles, np.float64).reshape(-1)
    k = flip_to_delaunay(l, F, T, tol, cap, ang)
    if angles is not None and not np.shares_memory(ang, angles):
        angles[...] = ang.reshape(angles.shape)
    if k < 0:
        raise ParameterError(
            f"intrinsic Delaunay flipping did not finish within max_rounds={max_rounds} "
            f"rounds (more than {cap} flips); raise max_rounds",
            parameter="max_rounds",
        )
    return l, F, T, int(k)


def delaunay_metric(
    m: Metric,
    F: IndexArray,
    n: int,
    max_rounds: int,
    cover: str = "none",
    topo: EdgeTopology | None = None,
) -> tuple[Metric, IndexArray, int]:
    """Intrinsic Delaunay flips of a :class:`~ddgkit.geometry.metric.Metric` (not user API).

    Parameters
    ----------
    m : Metric
        From ``metric_unchecked`` or ``metric_intrinsic_unchecked``.
    F : (m, 3) numpy.ndarray of int64
        Its validated triangles.
    n : int
        Number of vertices.
    max_rounds : int
        Cap on the flip rounds (validated, >= 1).
    cover : {"none", "tufted"}
        Flip ``F`` itself or its tufted cover (then ``2m`` faces); not checked.
    topo : EdgeTopology, optional
        ``F``'s edge table if already built (saves building it again).

    Returns
    -------
    m : Metric
        The flipped lengths, same scale.
    F : (m, 3) or (2m, 3) numpy.ndarray of int64
        The flipped triangles.
    rounds : int
        Flip rounds used. Cost: O(m) per round (compiled).
    """
    if cover == "tufted":
        lc, Fc, T = _tufted_cover(m.lengths, F, n, m.keep, topo)
        l, Fn, k = _flip_rounds(lc, Fc, T, max_rounds, DELAUNAY_TOL)
        return Metric(l, m.scale, np.concatenate([m.keep, m.keep])), Fn, k
    T = _initial_twins(F, n, m.keep, topo)
    l, Fn, k = _flip_rounds(m.lengths, F, T, max_rounds, DELAUNAY_TOL)
    return Metric(l, m.scale, m.keep), Fn, k


def _rounds(max_rounds: int) -> int:
    return as_count(max_rounds, "max_rounds", minimum=1)


@mesh_function
def intrinsic_delaunay(
    V: ArrayLike,
    F: ArrayLike,
    *,
    degenerate: Degenerate = "mollify",
    max_rounds: int = 1000,
    cover: Cover = "none",
) -> IntrinsicTriangulation:
    r"""Intrinsic Delaunay triangulation of a mesh's surface, by edge flips.

    Flips interior edges intrinsically until every flippable edge is
    Delaunay,

    .. math:: \cot\alpha_e + \cot\beta_e \ge -\mathrm{tol}
              \quad (\mathrm{tol} = 10^{-12}),

    keeping the piecewise-flat metric of ``(V, F)``: the new edges are
    geodesics on the original surface, so the vertex set, the total area
    and the Gaussian curvature are unchanged.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles, consistently oriented (edges whose faces disagree are
        left unflipped).
    degenerate : {"mollify", "raise", "drop"}
        Applied to the input lengths before flipping (see
        :mod:`ddgkit.geometry.metric`). Dropped faces are never flipped.
    max_rounds : int
        Cap on the work: at most ``max_rounds`` flips per initially
        non-Delaunay edge.
    cover : {"none", "tufted"}
        ``"none"``: flip the mesh itself. ``"tufted"``: flip its tufted
        cover (Sharp and Crane 2020), two copies of every face (face ``f``
        and face ``f + m``, reversed) glued so that boundary and
        non-manifold edges become interior and flippable; the result then
        has ``2 m`` faces and covers the surface twice.

    Returns
    -------
    IntrinsicTriangulation
        ``lengths`` (m, 3) in units of ``V`` (column ``k`` opposite corner
        ``k``), ``F`` (m, 3) the new faces over the same vertices (they may
        repeat a vertex or share two edges: it is an intrinsic
        triangulation, not an embedded mesh), and ``n_flips``. The input is
        returned unchanged (``n_flips == 0``) when it is already Delaunay.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed, or a length overflows float64.
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.
    ParameterError
        If ``max_rounds`` is exceeded, or on an unknown option.

    See Also
    --------
    intrinsic_delaunay_lengths : The same from edge lengths.
    intrinsic_delaunay_laplacian : Its cotan and mass matrices.

    Notes
    -----
    Boundary edges, non-manifold edges, edges between faces of opposite
    orientation and edges of dropped faces are never flipped. The rounds
    are vectorised (module docstring): on the 70k-face Stanford bunny the
    whole flip takes a fraction of a second.

    References
    ----------
    .. [1] A. I. Bobenko, B. A. Springborn. A discrete Laplace-Beltrami
           operator for simplicial surfaces. Discrete and Computational
           Geometry 38(4), 2007.
    .. [2] N. Sharp, Y. Soliman, K. Crane. Navigating intrinsic
           triangulations. ACM Transactions on Graphics 38(4), 2019.

    Examples
    --------
    Two triangles whose shared edge (0, 2) faces two obtuse angles: the
    flip replaces it by the short diagonal (1, 3) of the square-ish quad.

    >>> V = [[0, 0, 0], [1, -0.2, 0], [2, 0, 0], [1, 0.2, 0]]
    >>> tri = intrinsic_delaunay(V, [[0, 1, 2], [0, 2, 3]])
    >>> tri.n_flips, tri.F.tolist()
    (1, [[1, 2, 3], [3, 0, 1]])
    >>> round(float(tri.lengths[0, 1]), 12)            # the new edge 3-1
    0.4
    """
    Vv, Ff = as_mesh(V, F)
    mr = _rounds(max_rounds)
    cv = as_option(cover, _COVERS, "cover")
    m, Fn, k = delaunay_metric(metric_unchecked(Vv, Ff, degenerate), Ff, Vv.shape[0], mr, cv)
    return IntrinsicTriangulation(rescale(m.lengths, m.scale, 1, "edge lengths"), Fn, k)


def intrinsic_delaunay_lengths(
    lengths: ArrayLike,
    F: ArrayLike,
    *,
    n_vertices: int,
    degenerate: Degenerate = "mollify",
    max_rounds: int = 1000,
    cover: Cover = "none",
) -> IntrinsicTriangulation:
    """Intrinsic Delaunay triangulation from edge lengths (see :func:`intrinsic_delaunay`).

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles, consistently oriented.
    n_vertices : int
        Number of vertices ``n``.
    degenerate : {"mollify", "raise", "drop"}
        Policy for faces that (nearly) violate the triangle inequality.
    max_rounds : int
        Cap on the number of flip rounds.
    cover : {"none", "tufted"}
        Flip the mesh itself or its tufted cover (see :func:`intrinsic_delaunay`).

    Returns
    -------
    IntrinsicTriangulation
        ``lengths``, ``F`` and ``n_flips``; it can be flipped again or fed
        to any ``*_intrinsic`` function.

    Raises
    ------
    MeshError
        If the arrays are malformed.
    DegenerateError
        With ``degenerate="raise"``.
    ParameterError
        If ``max_rounds`` is exceeded.

    Examples
    --------
    >>> tri = intrinsic_delaunay_lengths([[1, 1, 1]], [[0, 1, 2]], n_vertices=3)
    >>> tri.n_flips
    0
    """
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    mr = _rounds(max_rounds)
    cv = as_option(cover, _COVERS, "cover")
    m, Fn, k = delaunay_metric(metric_intrinsic_unchecked(l, degenerate, Ff, n), Ff, n, mr, cv)
    return IntrinsicTriangulation(rescale(m.lengths, m.scale, 1, "edge lengths"), Fn, k)


def laplace_operators(
    m: Metric, F: IndexArray, n: int, mass: str, cover: str = "none"
) -> LaplaceOperators:
    """Cotan stiffness ``W`` and mass ``A`` of a metric (not user API).

    Parameters
    ----------
    m : Metric
        Typically the result of :func:`delaunay_metric`.
    F : (k, 3) numpy.ndarray of int64
        Its validated triangles.
    n : int
        Number of vertices.
    mass : {"voronoi", "barycentric", "consistent"}
        Which mass matrix; not checked here.
    cover : {"none", "tufted"}
        ``"tufted"`` halves both (the cover counts the surface twice).

    Returns
    -------
    LaplaceOperators
        ``W`` (n, n), dimensionless, and ``A`` (n, n) in units of area;
        compiled assembly, O(k + n).
    """
    W, A = _cotan_matrix(m, F, n), _mass(m, F, n, mass)
    if cover == "tufted":  # the cover's metric is twice the surface's (an exact halving)
        W, A = sp.csr_array(W * 0.5), sp.csr_array(A * 0.5)
    return LaplaceOperators(W, A)


@mesh_function
def intrinsic_delaunay_laplacian(
    V: ArrayLike,
    F: ArrayLike,
    *,
    mass: MassKind = "voronoi",
    degenerate: Degenerate = "mollify",
    max_rounds: int = 1000,
    cover: Cover = "none",
) -> LaplaceOperators:
    r"""Intrinsic Delaunay cotan Laplacian ``W`` and its mass matrix ``A``.

    The cotan stiffness matrix of :func:`intrinsic_delaunay`'s triangulation,

    .. math::

        (W u)_i = \tfrac12 \sum_{j} (\cot\tilde\alpha_{ij} + \cot\tilde\beta_{ij})(u_i - u_j),

    with every weight :math:`\cot\tilde\alpha + \cot\tilde\beta \ge 0` on the
    flipped (interior, manifold) edges, and the mass matrix of the same
    triangulation. This is the operator of Bobenko and Springborn, and of
    geometry-central's and robust-laplacian's ``L, M`` pairs (without their
    tufted cover unless ``cover="tufted"``).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    mass : {"voronoi", "barycentric", "consistent"}
        Which mass matrix of the new triangulation (see
        :func:`ddgkit.mass_matrix`).
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area input faces.
    max_rounds : int
        Cap on the number of flip rounds.
    cover : {"none", "tufted"}
        Flip the mesh itself or its tufted cover (see :func:`intrinsic_delaunay`).

    Returns
    -------
    LaplaceOperators
        ``W`` (n, n) csr_array: integrated and dimensionless, symmetric,
        positive semi-definite, rows sum to zero. Across every interior
        manifold edge the off-diagonal entry is ``<= DELAUNAY_TOL / 2``
        (non-negative weight up to the flip tolerance ``1e-12``). With
        ``cover="none"`` boundary and non-manifold edges are not flipped and
        one opposite an obtuse angle keeps its negative weight; with
        ``cover="tufted"`` (robust-laplacian's choice) every off-diagonal
        entry is ``<= DELAUNAY_TOL / 2``.
        ``A`` (n, n) csr_array: integrated (units of area),
        ``A.sum() == total_area(V, F)``. On an already-Delaunay mesh ``W``
        and ``A`` are exactly ``cotan_laplacian(V, F)`` and
        ``mass_matrix(V, F, kind=mass)``.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    DegenerateError
        With ``degenerate="raise"``.
    ParameterError
        If ``max_rounds`` is exceeded, or on an unknown option.

    See Also
    --------
    intrinsic_delaunay, cotan_laplacian, mass_matrix

    Notes
    -----
    Sign: ``W`` is PSD (``Δ = -A^{-1} W``), like robust-laplacian's and
    geometry-central's ``L``; libigl's ``cotmatrix`` is ``-W``. With non-negative weights ``W``
    is a weighted graph Laplacian, so discrete maximum principles hold.
    Linear precision is kept on flat meshes (the intrinsic Delaunay
    triangulation of a planar mesh is the Delaunay triangulation of its
    points, a straight-line triangulation).

    Against robust-laplacian (``mesh_laplacian(V, F, mollify_factor=0)``,
    whose ``M`` is the barycentric mass): on closed manifold meshes ``W``
    agrees to rounding (its flip tolerance is looser, so it may keep
    weights of about ``-1e-6`` that ddgkit flips), and so does ``M`` except
    at cocircular quads: there both diagonals are Delaunay and give the same
    ``W``, the two codes may keep different ones, and the barycentric masses
    of the quad's four vertices differ (measured: one such quad on the
    ellipsoid ``icosphere(subdivisions=3) * [3, 1, 0.5]``). The Delaunay
    triangulation itself is unique only up to such quads. It flips on the tufted
    cover, where boundary and non-manifold edges are flippable too, so near
    a boundary the two agree only with ``cover="tufted"``; and it puts 1 on
    the diagonal of unused vertices, where ddgkit has 0. Cost: O(m) per
    flip round, a few rounds in practice; times against robust-laplacian
    are in ``benchmarks/results/benchmarks.md``.

    References
    ----------
    .. [1] A. I. Bobenko, B. A. Springborn. A discrete Laplace-Beltrami
           operator for simplicial surfaces. Discrete and Computational
           Geometry 38(4), 2007.
    .. [2] N. Sharp, K. Crane. A Laplacian for nonmanifold triangle meshes.
           Computer Graphics Forum 39(5), 2020.

    Examples
    --------
    The cotan weight of edge (0, 2) is negative; after the flip every
    off-diagonal entry is <= 0:

    >>> V = [[0, 0, 0], [1, -0.2, 0], [2, 0, 0], [1, 0.2, 0]]
    >>> F = [[0, 1, 2], [0, 2, 3]]
    >>> from ddgkit.operators.laplacian import cotan_laplacian
    >>> bool(cotan_laplacian(V, F)[0, 2] > 0)
    True
    >>> W, A = intrinsic_delaunay_laplacian(V, F)
    >>> bool((W - sp.diags_array(W.diagonal())).max() <= 0)
    True
    """
    as_option(mass, _MASS_KINDS, "mass")
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    cv = as_option(cover, _COVERS, "cover")
    m, Fn, _ = delaunay_metric(metric_unchecked(Vv, Ff, degenerate), Ff, n, _rounds(max_rounds), cv)
    return laplace_operators(m, Fn, n, mass, cv)


def intrinsic_delaunay_laplacian_intrinsic(
    lengths: ArrayLike,
    F: ArrayLike,
    *,
    n_vertices: int,
    mass: MassKind = "voronoi",
    degenerate: Degenerate = "mollify",
    max_rounds: int = 1000,
    cover: Cover = "none",
) -> LaplaceOperators:
    """Intrinsic Delaunay ``W`` and ``A`` from edge lengths alone.

    See :func:`intrinsic_delaunay_laplacian`.

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.
    mass : {"voronoi", "barycentric", "consistent"}
        Which mass matrix.
    degenerate : {"mollify", "raise", "drop"}
        Policy for degenerate faces.
    max_rounds : int
        Cap on the number of flip rounds.
    cover : {"none", "tufted"}
        Flip the mesh itself or its tufted cover (see :func:`intrinsic_delaunay`).

    Returns
    -------
    LaplaceOperators
        ``W`` (n, n) and ``A`` (n, n) csr_arrays.

    Raises
    ------
    MeshError
        If the arrays are malformed.
    DegenerateError
        With ``degenerate="raise"``.
    ParameterError
        If ``max_rounds`` is exceeded, or on an unknown option.

    Examples
    --------
    >>> W, A = intrinsic_delaunay_laplacian_intrinsic([[1, 1, 1]], [[0, 1, 2]], n_vertices=3)
    >>> round(float(A.sum()), 6)
    0.433013
    """
    as_option(mass, _MASS_KINDS, "mass")
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    cv = as_option(cover, _COVERS, "cover")
    met = metric_intrinsic_unchecked(l, degenerate, Ff, n)
    m, Fn, _ = delaunay_metric(met, Ff, n, _rounds(max_rounds), cv)
    return laplace_operators(m, Fn, n, mass, cv)
