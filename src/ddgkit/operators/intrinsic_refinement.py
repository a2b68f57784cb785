r"""Intrinsic Delaunay refinement (Sharp, Soliman and Crane 2019; SCOPE S15).

The intrinsic Delaunay triangulation (:mod:`ddgkit.operators.intrinsic_delaunay`)
fixes the signs of the cotan weights but keeps the input's vertices, so
its triangles can still be long and thin. Refinement adds vertices *on the
surface* (inside the piecewise-flat metric, no positions needed) until every
triangle's smallest angle is at least a bound, as Chew's and Ruppert's
algorithms do in the plane:

1. flip to the intrinsic Delaunay triangulation;
2. take a face whose smallest angle is below the bound (``min_angle``,
   default 25 degrees as geometry-central's ``delaunayRefine``); lay it out
   in the plane and walk the straight segment from its centroid to its
   circumcentre through the triangulation, laying out each face across the
   side it is entered by (edge lengths only);
3. insert a vertex where the walk ends (its face split in three), or, if
   the walk is stopped by a boundary edge or the end point encroaches on a
   boundary edge of its face (sees it at an angle of at least 90 degrees),
   split that boundary edge at its midpoint instead (Ruppert's rule);
4. restore the Delaunay property by Lawson flips around the new vertex and
   go back to 2.

Faces with a corner at an input vertex whose cone angle (angle sum) is
below 60 degrees are not refined for their angles: no triangulation of a
neighbourhood of such a cone can have all angles above the bound, and
refining it would never stop (geometry-central skips them as well). The
angle sum is taken per *wedge*, the fan of corners joined across edges:
where several fans meet at a vertex (a bow tie, common on cut or scanned
meshes), each is a corner of the domain of its own, and a sharp one must
be skipped even if the vertex's total angle is large. Near such a corner
the faces that do not touch it can still be split in a geometric cascade
converging on it; no vertex is inserted closer than ``2^-5`` times the
shortest input side at the corners of the face (or side) it splits, which
ends it, so no face degenerates (issue 28). Edges that cannot be
flipped other than boundary edges (non-manifold edges, orientation
mismatches, edges of dropped faces) are never split; a circumcentre behind
or encroaching on one is not inserted. With ``cover="tufted"`` the
refinement runs on the tufted cover (Sharp and Crane 2020), a closed
surface, so no edge is ever split.

Termination: the number of inserted vertices is capped (``max_insertions``,
default ``4 n + 100`` for ``n`` input vertices); when the cap is reached
some faces may still be below the bound (``RefinedTriangulation.capped``).

Vertex numbering: the input vertices keep their indices ``0 .. n-1``; the
inserted ones are ``n, n+1, ...``, so a function on the refined
triangulation is read on the input vertices as ``u[:n]``. The metric is
unchanged: the total area, the angle sum at every input vertex, and
hence the Gaussian curvature and the Gauss-Bonnet sum are preserved;
every inserted vertex is flat (angle sum ``2 pi``) or a straight boundary
point (``pi``).

Cost: each insertion walks a few faces and makes a few flips, so the work
is O(m + k) for ``k`` insertions (compiled: :mod:`ddgkit._kernels.refine`).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_count, as_mesh, as_option, as_positive, as_real, mesh_function
from ..errors import ParameterError
from ..geometry.metric import Degenerate, Metric, metric_unchecked, rescale
from ..mesh.edges import EdgeTopology, edge_topology_unchecked
from .intrinsic_delaunay import (
    _COVERS,
    _MASS_KINDS,
    DELAUNAY_TOL,
    Cover,
    LaplaceOperators,
    _initial_twins,
    _tufted_cover,
    flip_rounds_twins,
    laplace_operators,
)
from .mass import MassKind

__all__ = [
    "RefinedTriangulation",
    "intrinsic_delaunay_refine",
    "intrinsic_refined_laplacian",
]

#: default smallest-angle bound, degrees (geometry-central's ``delaunayRefine``)
DEFAULT_MIN_ANGLE = 25.0
#: input vertices with an angle sum below this (radians) are cones that cannot be refined
SMALL_CONE = np.pi / 3
#: no vertex is inserted closer than this times the shortest side at the input
#: vertices of the face (side) it splits: a backstop for cascades of splits
#: converging on a sharp corner, which no angle rule ends
MIN_SPACING = 2.0**-5
#: steps of one circumcentre walk before it is given up
_MAX_STEPS = 10_000


class RefinedTriangulation(NamedTuple):
    """An intrinsic Delaunay refinement (see :func:`intrinsic_delaunay_refine`)."""

    lengths: FloatArray
    """(M, 3) side lengths, column ``k`` opposite corner ``k`` (units of ``V``)."""
    F: IndexArray
    """(M, 3) faces over ``n_vertices`` vertices; the input ones are ``0 .. n-1``."""
    n_vertices: int
    """Number of vertices, input ones first (``n + n_inserted``)."""
    n_inserted: int
    """Number of inserted vertices."""
    n_flips: int
    """Number of edge flips (the initial Delaunay flips and those after insertions)."""
    capped: bool
    """True if the refinement stopped at ``max_insertions``."""


class _Refined(NamedTuple):
    metric: Metric
    F: IndexArray
    n_vertices: int
    n_inserted: int
    n_flips: int
    capped: bool


def refine_metric(
    m: Metric,
    F: IndexArray,
    n: int,
    *,
    min_angle: float,
    max_insertions: int,
    max_circumradius: float | FloatArray = np.inf,
    cover: str = "none",
    max_rounds: int = 1000,
    topo: EdgeTopology | None = None,
) -> _Refined:
    """Delaunay flips, then Delaunay refinement, of a metric (not user API).

    Parameters
    ----------
    m : Metric
        From ``metric_unchecked`` (unit frame).
    F : (m, 3) numpy.ndarray of int64
        Its validated triangles.
    n : int
        Number of input vertices.
    min_angle : float
        Angle bound in radians, in ``(0, pi/3)``; not checked.
    max_insertions : int
        Cap on the inserted vertices (>= 0); not checked.
    max_circumradius : float or (n,) numpy.ndarray of float
        Faces with a larger circumradius (unit frame, i.e. in units of
        ``m.scale``) are refined too; ``inf``: no size bound. Per input
        vertex: a face's bound is the mean of its corners' (an inserted
        vertex takes the mean of the corners of the face or side it splits).
    cover : {"none", "tufted"}
        Refine ``F`` or its tufted cover.
    max_rounds : int
        Cap on the initial flips (as :func:`ddgkit.intrinsic_delaunay`).
    topo : EdgeTopology, optional
        ``F``'s edge table if already built.

    Returns
    -------
    _Refined
        The refined metric (same scale), faces, vertex count, insertions,
        flips and whether the cap was reached. O(m + k) for k insertions.
    """
    from .._kernels.refine import min_angles, refine_delaunay

    t = edge_topology_unchecked(F, n) if topo is None else topo
    if cover == "tufted":
        l0, F0, T0 = _tufted_cover(m.lengths, F, n, m.keep, t)
        keep = np.concatenate([m.keep, m.keep])
    else:
        l0, F0 = m.lengths, F
        keep = m.keep
        T0 = _initial_twins(F, n, keep, t).copy()
        if F.shape[0]:
            # boundary sides of kept faces may be split: code -2
            bnd = (t.edge_face_count[t.FE] == 1) & keep[:, None]
            T0[bnd.ravel()] = -2
    l, Fn, T, k0 = flip_rounds_twins(l0, F0, T0, max_rounds, DELAUNAY_TOL)
    if Fn.shape[0] == 0:
        return _Refined(Metric(l, m.scale, keep), Fn, n, 0, k0, False)
    small = _small_code(_small_corners(l, Fn, T, keep), Fn, n, keep)
    worst = min_angles(l)
    vsize = np.ascontiguousarray(np.broadcast_to(
        np.asarray(max_circumradius, dtype=np.float64), (n,)))
    sized = bool(np.isfinite(vsize).any())
    if sized:
        tw = np.maximum(_face_area2(l), np.finfo(float).tiny)
        big = np.prod(l, axis=1) > 2.0 * vsize[Fn].mean(axis=1) * tw
    else:
        big = np.zeros(l.shape[0], dtype=bool)
    cand = np.flatnonzero(keep & ((worst < min_angle) | big)).astype(np.int64)
    nf0 = Fn.shape[0]
    # more flips than this after the insertions means something is wrong
    max_flips = 1000 * (nf0 + 3 * max_insertions) + 1000
    L, FF, TT, nv, ins, k1, status, vsize = refine_delaunay(
        l, Fn, T, n, small, SMALL_CONE, float(min_angle), vsize, _shortest_side(l, Fn, n),
        cand,
        int(max_insertions), DELAUNAY_TOL, int(max_flips), _MAX_STEPS,
    )
    if status < 0:  # pragma: no cover - Lawson flips terminate
        raise ParameterError(
            "intrinsic Delaunay refinement did not converge in its flips", parameter="F"
        )
    keep_r = np.concatenate([keep, np.ones(FF.shape[0] - nf0, dtype=bool)])
    capped = False
    if ins >= max_insertions:
        # stopped by the cap: is any face left that the refinement would still treat?
        at_cone = (_small_corners(L, FF, TT, keep_r) & (FF < n)).any(axis=1)
        todo = (min_angles(L) < min_angle) & ~at_cone
        if sized:
            todo |= np.prod(L, axis=1) > 2.0 * vsize[FF].mean(axis=1) * _face_area2(L)
        capped = bool((keep_r & todo).any())
    return _Refined(Metric(L, m.scale, keep_r), FF, int(nv), int(ins), int(k0 + k1), capped)


def _small_corners(l: FloatArray, F: IndexArray, T: IndexArray,
                   keep: np.ndarray) -> np.ndarray:
    """Corners at a wedge of angle sum below ``SMALL_CONE``, (m, 3) bool.

    A wedge is a maximal fan of corners at one vertex joined across sides
    with a twin: the whole star of a manifold vertex (its angle sum), or one
    fan of a vertex where several meet (a bow tie: boundary corners
    touching, each a corner of the domain of its own) or that an edge left
    alone cuts. Its angle sum is unchanged by flips and insertions; below
    60 degrees no triangulation of it has every angle above the bound, so
    its faces are left to the size bound. Wedges of dropped faces are never
    marked. O(m), compiled.
    """
    from .._kernels.refine import small_wedges

    return small_wedges(np.ascontiguousarray(l), T, np.ascontiguousarray(keep), SMALL_CONE)


def _small_code(sc: np.ndarray, F: IndexArray, n: int, keep: np.ndarray) -> np.ndarray:
    """Per input vertex: 1 if all its wedges are small cones, 2 if some are, else 0."""
    kc = np.broadcast_to(keep[:, None], F.shape)
    n_small = np.bincount(F.ravel(), weights=sc.ravel(), minlength=n)
    n_big = np.bincount(F.ravel(), weights=(kc & ~sc).ravel(), minlength=n)
    out = np.zeros(n, dtype=np.int8)
    out[n_small > 0] = 2
    out[(n_small > 0) & (n_big == 0)] = 1
    return out


def _shortest_side(l: FloatArray, F: IndexArray, n: int) -> FloatArray:
    """``MIN_SPACING`` times the shortest side at every vertex, (n,) (inf where none)."""
    out = np.full(n, np.inf)
    # side k of a face joins its corners k + 1 and k + 2
    np.minimum.at(out, F[:, [1, 2, 0]].ravel(), l.ravel())
    np.minimum.at(out, F[:, [2, 0, 1]].ravel(), l.ravel())
    return MIN_SPACING * out


def _face_area2(l: FloatArray) -> FloatArray:
    """Twice the area of every face (Kahan's Heron formula), (m,)."""
    from .._kernels.refine import twice_areas

    return twice_areas(np.ascontiguousarray(l))


def _radius(r: float | None, scale: float) -> float:
    """The size bound in the unit frame (``inf`` for none)."""
    if r is None:
        return np.inf
    return as_positive(r, "max_circumradius") / scale


def _options(
    min_angle: float, max_insertions: int | None, n: int
) -> tuple[float, int]:
    a = as_real(min_angle, "min_angle")
    if not 0.0 < a < 60.0:
        raise ParameterError(
            f"`min_angle` must be in (0, 60) degrees (no triangle has a smallest "
            f"angle above 60), got {a!r}",
            parameter="min_angle",
        )
    cap = 4 * n + 100 if max_insertions is None else as_count(max_insertions, "max_insertions")
    return float(np.deg2rad(a)), cap


@mesh_function
def intrinsic_delaunay_refine(
    V: ArrayLike,
    F: ArrayLike,
    *,
    min_angle: float = DEFAULT_MIN_ANGLE,
    max_circumradius: float | None = None,
    max_insertions: int | None = None,
    degenerate: Degenerate = "mollify",
    cover: Cover = "none",
) -> RefinedTriangulation:
    r"""Intrinsic Delaunay refinement: circumcentres inserted until angles exceed a bound.

    Flips ``(V, F)`` to its intrinsic Delaunay triangulation, then inserts
    the circumcentre of every face whose smallest angle is below
    ``min_angle``, located by walking through the triangulation (module
    docstring), splitting a boundary edge instead where the circumcentre
    would fall beyond or encroach on it, and flips back to Delaunay after
    each insertion. The surface (its piecewise-flat metric) is unchanged.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles, consistently oriented.
    min_angle : float
        Angle bound in degrees, in ``(0, 60)``. Default 25 (geometry-central's
        ``delaunayRefine``); Chew's and Ruppert's analyses guarantee
        termination in the plane up to about 20.7 and 30 degrees.
    max_circumradius : float, optional
        Also refine every face whose circumradius exceeds this (units of
        ``V``), a size bound (geometry-central's ``circumradiusThreshold``).
        Default: none. :class:`ddgkit.HeatMethodDistanceSolver` with
        ``refine=True`` uses ``0.55 h``, ``h`` the mean input edge length.
    max_insertions : int, optional
        Cap on the inserted vertices; default ``4 n + 100``.
    degenerate : {"mollify", "raise", "drop"}
        Applied to the input lengths first (:mod:`ddgkit.geometry.metric`).
    cover : {"none", "tufted"}
        Refine the mesh itself or its tufted cover (Sharp and Crane 2020),
        which doubles every face and has no boundary.

    Returns
    -------
    RefinedTriangulation
        ``lengths`` (M, 3) in units of ``V``, ``F`` (M, 3) over
        ``n_vertices`` vertices (the input vertices first, with their
        indices), ``n_inserted``, ``n_flips`` and ``capped``. Every face
        has its smallest angle ``>= min_angle`` except faces at a cone (or
        a wedge of a bow-tie vertex) of angle sum below 60 degrees, faces
        near such a sharp corner where the spacing floor stopped a cascade
        (module docstring), faces next to an unsplittable edge, and, if
        ``capped``, faces left when the cap was reached.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed, or a length overflows float64 (near
        the float64 limit).
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.
    ParameterError
        If ``min_angle`` is outside ``(0, 60)``, ``max_circumradius`` is not
        positive, ``max_insertions`` is negative, or an option is unknown.

    See Also
    --------
    intrinsic_delaunay : The flips alone.
    intrinsic_refined_laplacian : The cotan operators of the refinement.

    Notes
    -----
    The total area and the angle sum at every input vertex are those of
    the input (the Gauss-Bonnet sum is preserved); the inserted vertices
    are flat. Faces are laid out from lengths only, so the walk, and the
    lengths of the new edges, accumulate rounding of about one ulp per face
    crossed. Work O(m + k) for ``k`` insertions.

    References
    ----------
    .. [1] N. Sharp, Y. Soliman, K. Crane. Navigating intrinsic
           triangulations. ACM Transactions on Graphics 38(4), 2019.
    .. [2] J. Ruppert. A Delaunay refinement algorithm for quality
           2-dimensional mesh generation. Journal of Algorithms 18(3), 1995.
    .. [3] L. P. Chew. Guaranteed-quality mesh generation for curved
           surfaces. Symposium on Computational Geometry, 1993.
    .. [4] N. Sharp, K. Crane. A Laplacian for nonmanifold triangle meshes.
           Computer Graphics Forum 39(5), 2020.

    Examples
    --------
    A thin rectangle (two triangles with 5.7 degree angles) gets vertices
    inside and on its boundary until every angle is at least 25 degrees:

    >>> V = [[0, 0, 0], [10, 0, 0], [10, 1, 0], [0, 1, 0]]
    >>> r = intrinsic_delaunay_refine(V, [[0, 1, 2], [0, 2, 3]])
    >>> r.n_vertices > 4, r.capped
    (True, False)
    >>> from ddgkit._kernels.refine import min_angles
    >>> bool(np.degrees(min_angles(r.lengths)).min() >= 25)
    True
    >>> from ddgkit._kernels.refine import twice_areas
    >>> round(float(twice_areas(r.lengths).sum() / 2), 12)    # the area is kept
    10.0
    """
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    a, cap = _options(min_angle, max_insertions, n)
    cv = as_option(cover, _COVERS, "cover")
    met = metric_unchecked(Vv, Ff, degenerate)
    r = refine_metric(met, Ff, n, min_angle=a, max_insertions=cap, cover=cv,
                      max_circumradius=_radius(max_circumradius, met.scale))
    lengths = rescale(r.metric.lengths, r.metric.scale, 1, "edge lengths")
    return RefinedTriangulation(lengths, r.F, r.n_vertices, r.n_inserted, r.n_flips, r.capped)


@mesh_function
def intrinsic_refined_laplacian(
    V: ArrayLike,
    F: ArrayLike,
    *,
    mass: MassKind = "voronoi",
    min_angle: float = DEFAULT_MIN_ANGLE,
    max_circumradius: float | None = None,
    max_insertions: int | None = None,
    degenerate: Degenerate = "mollify",
    cover: Cover = "none",
) -> LaplaceOperators:
    r"""Cotan stiffness ``W`` and mass ``A`` of the intrinsic Delaunay refinement.

    The operators of :func:`intrinsic_delaunay_refine`'s triangulation,

    .. math::

        (W u)_i = \tfrac12 \sum_{j} (\cot\alpha_{ij} + \cot\beta_{ij})(u_i - u_j),

    over its ``N = n + k`` vertices (input vertices first). Every weight
    across a flippable edge is non-negative (it is Delaunay) and the
    triangles are well shaped, so ``W`` is a better conditioned
    discretisation of the same surface's Laplace-Beltrami operator.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    mass : {"voronoi", "barycentric", "consistent"}
        Which mass matrix of the refined triangulation.
    min_angle : float
        Angle bound in degrees, in ``(0, 60)``.
    max_circumradius : float, optional
        Size bound (units of ``V``), see :func:`intrinsic_delaunay_refine`.
    max_insertions : int, optional
        Cap on the inserted vertices; default ``4 n + 100``.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area input faces.
    cover : {"none", "tufted"}
        Refine the mesh itself or its tufted cover (then both operators are
        halved, as in :func:`ddgkit.intrinsic_delaunay_laplacian`).

    Returns
    -------
    LaplaceOperators
        ``W`` (N, N) csr_array: integrated, dimensionless, symmetric PSD,
        rows sum to zero. ``A`` (N, N) csr_array: integrated (units of
        area), ``A.sum()`` is the total area. Restrict a solution to the
        input vertices with ``u[:n]``.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    DegenerateError
        With ``degenerate="raise"``.
    ParameterError
        On a bad ``min_angle``, ``max_insertions`` or option.

    See Also
    --------
    intrinsic_delaunay_refine, intrinsic_delaunay_laplacian

    Notes
    -----
    Sign: ``W`` is PSD (``Δ = -A^{-1} W``), as in
    :func:`ddgkit.intrinsic_delaunay_laplacian`. Cost O(m + k) for the
    refinement and the assembly.

    References
    ----------
    .. [1] N. Sharp, Y. Soliman, K. Crane. Navigating intrinsic
           triangulations. ACM Transactions on Graphics 38(4), 2019.

    Examples
    --------
    >>> V = [[0, 0, 0], [10, 0, 0], [10, 1, 0], [0, 1, 0]]
    >>> W, A = intrinsic_refined_laplacian(V, [[0, 1, 2], [0, 2, 3]])
    >>> W.shape[0] > 4, round(float(A.sum()), 9)
    (True, 10.0)
    >>> bool(abs(W @ np.ones(W.shape[0])).max() < 1e-12)
    True
    """
    kind = as_option(mass, _MASS_KINDS, "mass")
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    a, cap = _options(min_angle, max_insertions, n)
    cv = as_option(cover, _COVERS, "cover")
    met = metric_unchecked(Vv, Ff, degenerate)
    r = refine_metric(met, Ff, n, min_angle=a, max_insertions=cap, cover=cv,
                      max_circumradius=_radius(max_circumradius, met.scale))
    return laplace_operators(r.metric, r.F, r.n_vertices, kind, cv)
