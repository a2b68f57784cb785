"""Face areas, total area and vertex (dual cell) areas (SCOPE S6, S8)."""

from __future__ import annotations

from typing import Literal

import numpy as np

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_count, as_lengths, as_mesh, as_option, mesh_function
from .metric import (
    NEXT,
    PREV,
    Degenerate,
    Metric,
    _twice_area_unit,
    metric_intrinsic_unchecked,
    metric_unchecked,
    rescale,
)

__all__ = [
    "face_areas",
    "face_areas_intrinsic",
    "total_area",
    "vertex_areas",
    "vertex_areas_intrinsic",
    "VertexAreaKind",
]

VertexAreaKind = Literal["voronoi", "barycentric"]
_KINDS = ("voronoi", "barycentric")


def face_areas_unit(m: Metric) -> FloatArray:
    """Face areas of a :class:`Metric`, in its unit frame (not user API).

    Parameters
    ----------
    m : Metric
        From ``metric_unchecked`` or ``metric_intrinsic_unchecked``.

    Returns
    -------
    A : (m,) numpy.ndarray of float64
        Kahan's Heron formula, one compiled pass, O(m); 0 on dropped faces.
        Physical areas are ``rescale(A, m.scale, 2)``.
    """
    from .._kernels.assembly import face_areas_unit as kernel

    out = np.empty(m.lengths.shape[0])
    kernel(np.ascontiguousarray(m.lengths), np.ascontiguousarray(m.keep), out)
    return out


def _face_areas(m: Metric) -> FloatArray:
    return rescale(face_areas_unit(m), m.scale, 2)


def corner_areas_unit(m: Metric, kind: str) -> FloatArray:
    """Share of each face's area given to each of its corners, unit frame (not user API).

    Parameters
    ----------
    m : Metric
        From ``metric_unchecked`` or ``metric_intrinsic_unchecked``.
    kind : {"voronoi", "barycentric"}
        Mixed Voronoi (Meyer et al. 2003) or thirds; not checked here.

    Returns
    -------
    (m, 3) numpy.ndarray of float64
        Column ``k`` is corner ``k``; rows sum to the face area, 0 on dropped
        or zero-area faces. Physical areas: ``rescale(out, m.scale, 2)``. O(m).
    """
    l = m.lengths
    twice = _twice_area_unit(l)  # 2 A
    if not m.keep.all():
        twice[~m.keep] = 0.0
    A = 0.5 * twice
    if kind == "barycentric":
        return np.repeat(A[:, None] / 3.0, 3, axis=1)
    # mixed Voronoi areas (Meyer, Desbrun, Schroeder, Barr 2003)
    l2 = l * l
    dots = l2[:, NEXT] + l2[:, PREV] - l2  # 2 |a||b| cos(angle at k), so cot_k = dots / (2 twice)
    # Voronoi part at corner k: (l_{k+1}^2 cot_{k+1} + l_{k+2}^2 cot_{k+2}) / 8
    lc = l2 * dots
    safe = np.where(twice > 0, twice, 1.0)
    out = (lc[:, NEXT] + lc[:, PREV]) / (16.0 * safe)[:, None]
    obtuse = dots < 0  # obtuse corner
    bad = obtuse.any(axis=1)
    if bad.any():
        q = 0.25 * A[bad]
        out[bad] = q[:, None] * (1.0 + obtuse[bad])  # A/2 at the obtuse corner, A/4 elsewhere
    out[twice <= 0] = 0.0
    return out


def scatter_vertex(values: FloatArray, F: IndexArray, n: int) -> FloatArray:
    """Sum per-corner values onto the vertices (not user API).

    Parameters
    ----------
    values : (m, 3) numpy.ndarray of float
        One value per corner, row ``f`` for face ``f``.
    F : (m, 3) numpy.ndarray of int64
        Validated triangles (indices in ``[0, n)``; not checked).
    n : int
        Number of vertices.

    Returns
    -------
    (n,) numpy.ndarray of float64
        ``out[i]`` is the sum over the corners at vertex ``i``; O(m + n).
    """
    return np.bincount(F.ravel(), weights=values.ravel(), minlength=n).astype(np.float64)


def vertex_areas_unit(m: Metric, F: IndexArray, n: int, kind: str) -> FloatArray:
    """Dual-cell areas of a :class:`Metric`, in its unit frame (not user API).

    ``scatter_vertex(corner_areas_unit(m, kind), F, n)`` in one compiled pass.

    Parameters
    ----------
    m : Metric
        From ``metric_unchecked`` or ``metric_intrinsic_unchecked``.
    F : (m, 3) numpy.ndarray of int64
        The validated triangles of ``m``.
    n : int
        Number of vertices.
    kind : {"voronoi", "barycentric"}
        Which dual cells; not checked here.

    Returns
    -------
    (n,) numpy.ndarray of float64
        Physical areas are ``rescale(out, m.scale, 2)``; O(m + n).
    """
    from .._kernels.geometry import vertex_corner_areas

    out = np.zeros(n)
    vertex_corner_areas(
        np.ascontiguousarray(m.lengths), np.ascontiguousarray(m.keep),
        np.ascontiguousarray(F, dtype=np.int64), n, kind == "voronoi", out,
    )
    return out


@mesh_function
def face_areas(V: ArrayLike, F: ArrayLike, *, degenerate: Degenerate = "mollify") -> FloatArray:
    r"""Area of every triangle (integrated: units of length squared).

    .. math:: A_f = \tfrac12 \lVert (p_1 - p_0) \times (p_2 - p_0) \rVert,

    evaluated from the side lengths with Kahan's stable form of Heron's
    formula, so that the extrinsic and intrinsic routes agree to rounding.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces (see :mod:`ddgkit.geometry.metric`).
        With the default, a mesh with no near-degenerate face gets its exact
        areas; with ``"drop"`` degenerate faces get area 0.

    Returns
    -------
    A : (m,) numpy.ndarray of float64
        Non-negative.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed. Also when the areas overflow float64 (lengths
        beyond ~1e154): rescale the input rather than get ``inf``.
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.

    See Also
    --------
    face_areas_intrinsic, total_area, vertex_areas

    Examples
    --------
    >>> face_areas([[0, 0, 0], [3, 0, 0], [0, 4, 0]], [[0, 1, 2]]).tolist()
    [6.0]
    """
    Vv, Ff = as_mesh(V, F)
    return _face_areas(metric_unchecked(Vv, Ff, degenerate))


def face_areas_intrinsic(
    lengths: ArrayLike, F: ArrayLike, *, n_vertices: int, degenerate: Degenerate = "mollify"
) -> FloatArray:
    """Triangle areas from side lengths (Heron), integrated.

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices.
    degenerate : {"mollify", "raise", "drop"}
        Policy for faces that (nearly) violate the triangle inequality.

    Returns
    -------
    A : (m,) numpy.ndarray of float64
        Integrated, non-negative, in units of length squared; equal to
        :func:`face_areas` to rounding when ``lengths`` come from
        :func:`ddgkit.face_edge_lengths`.

    Raises
    ------
    MeshError
        If the arrays are malformed. Also when the areas overflow float64 (lengths
        beyond ~1e154): rescale the input rather than get ``inf``.
    DegenerateError
        With ``degenerate="raise"``.

    Examples
    --------
    >>> face_areas_intrinsic([[5, 4, 3]], [[0, 1, 2]], n_vertices=3).tolist()
    [6.0]
    """
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    return _face_areas(metric_intrinsic_unchecked(l, degenerate, Ff, n))


@mesh_function
def total_area(V: ArrayLike, F: ArrayLike, *, degenerate: Degenerate = "mollify") -> float:
    """Total surface area, the sum of :func:`face_areas`.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces.

    Returns
    -------
    area : float
        Units of length squared.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed. Also when the areas overflow float64 (lengths
        beyond ~1e154): rescale the input rather than get ``inf``.
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.

    Examples
    --------
    >>> total_area([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2], [0, 2, 3]])
    1.0
    """
    Vv, Ff = as_mesh(V, F)
    m = metric_unchecked(Vv, Ff, degenerate)
    # summed in the unit frame: the total can overflow when no single face does
    return float(rescale(np.sum(face_areas_unit(m)), m.scale, 2))


@mesh_function
def vertex_areas(
    V: ArrayLike,
    F: ArrayLike,
    *,
    kind: VertexAreaKind = "voronoi",
    degenerate: Degenerate = "mollify",
) -> FloatArray:
    r"""Area of each vertex's dual cell (integrated; the lumped mass).

    ``kind="voronoi"`` gives the *mixed* Voronoi area of Meyer et al.: in a
    non-obtuse triangle, corner ``i`` gets its Voronoi region

    .. math:: A_i^f = \tfrac18 \left( l_{ij}^2 \cot\theta_k + l_{ik}^2 \cot\theta_j \right),

    and in an obtuse triangle the obtuse corner gets ``A_f / 2`` and the other
    two ``A_f / 4``. ``kind="barycentric"`` gives each corner ``A_f / 3``.
    Either way the cells tile the surface: ``sum(vertex_areas) == total_area``.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    kind : {"voronoi", "barycentric"}
        Which dual cells.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces.

    Returns
    -------
    A : (n,) numpy.ndarray of float64
        Non-negative; 0 at vertices no face uses. Units of length squared.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed. Also when the areas overflow float64 (lengths
        beyond ~1e154): rescale the input rather than get ``inf``.
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.
    ParameterError
        On an unknown ``kind``.

    Notes
    -----
    On an icosphere, pointwise quantities divided by the mixed Voronoi area
    converge (second order for mean curvature); divided by barycentric areas
    they do not (a 13-15 % error that does not shrink). See STYLE.md 4.9.

    References
    ----------
    .. [1] M. Meyer, M. Desbrun, P. Schroeder, A. H. Barr. Discrete
           differential-geometry operators for triangulated 2-manifolds.
           Visualization and Mathematics III, 2003.

    Examples
    --------
    >>> V = [[0, 0, 0], [2, 0, 0], [0, 2, 0]]    # right angle at vertex 0
    >>> vertex_areas(V, [[0, 1, 2]]).tolist()
    [1.0, 0.5, 0.5]
    >>> vertex_areas(V, [[0, 1, 2]], kind="barycentric").round(6).tolist()
    [0.666667, 0.666667, 0.666667]
    """
    as_option(kind, _KINDS, "kind")
    Vv, Ff = as_mesh(V, F)
    m = metric_unchecked(Vv, Ff, degenerate)
    return rescale(vertex_areas_unit(m, Ff, Vv.shape[0], kind), m.scale, 2)


def vertex_areas_intrinsic(
    lengths: ArrayLike,
    F: ArrayLike,
    *,
    n_vertices: int,
    kind: VertexAreaKind = "voronoi",
    degenerate: Degenerate = "mollify",
) -> FloatArray:
    """Vertex dual-cell areas from edge lengths alone (see :func:`vertex_areas`).

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n`` (the output length).
    kind : {"voronoi", "barycentric"}
        Which dual cells.
    degenerate : {"mollify", "raise", "drop"}
        Policy for degenerate faces.

    Returns
    -------
    A : (n,) numpy.ndarray of float64
        Integrated, non-negative, in units of length squared; 0 at vertices
        no face uses. Sums to the total area.

    Raises
    ------
    MeshError
        If the arrays are malformed. Also when the areas overflow float64 (lengths
        beyond ~1e154): rescale the input rather than get ``inf``.
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.
    ParameterError
        On an unknown ``kind``.

    Examples
    --------
    >>> vertex_areas_intrinsic([[2.0 ** 1.5, 2, 2]], [[0, 1, 2]], n_vertices=3).round(12).tolist()
    [1.0, 0.5, 0.5]
    """
    as_option(kind, _KINDS, "kind")
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    m = metric_intrinsic_unchecked(l, degenerate, Ff, n)
    return rescale(vertex_areas_unit(m, Ff, n, kind), m.scale, 2)
