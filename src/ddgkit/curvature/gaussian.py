"""Gaussian curvature as angle defect, boundary geodesic curvature, Gauss-Bonnet (SCOPE S12).

Convention (used by every function here, and what makes the discrete
Gauss-Bonnet theorem exact to rounding on every mesh):

* a *boundary vertex* is a vertex on at least one boundary edge (an edge
  with exactly one face); ``b_i`` is the number of boundary edges at vertex
  ``i`` (2 at an ordinary boundary vertex);
* the angle defect :math:`K_i = 2\\pi - \\sum \\theta_i` lives at interior
  vertices and is 0 at boundary vertices;
* the geodesic curvature :math:`k_{g,i} = \\pi - \\sum \\theta_i` lives at
  boundary vertices (thesis Def. 3.6.3) and is 0 at interior vertices. At a
  vertex where the boundary passes more than once (``b_i = 2w``, ``w > 1``
  boundary wedges meeting at one point) it is
  :math:`(2 - b_i/2)\\pi - \\sum\\theta_i`: the sum over the wedges of
  :math:`\\pi - \\sum\\theta_\\text{wedge}`, minus :math:`2\\pi(w-1)` for the
  wedges that :math:`\\chi = V - E + F` counts as one vertex;
* vertices that no face uses get 0 everywhere and do not count in ``chi``.

With these, :math:`\\sum_i K_i + \\sum_i k_{g,i} = 2\\pi\\chi` holds as an
algebraic identity on every triangle mesh whose edges lie in one or two
faces (closed or open, any genus, several components, pinched vertices),
because every triangle's angles sum to pi. libigl's ``gaussian_curvature``
and trimesh's ``vertex_defects`` instead return :math:`2\\pi - \\sum\\theta`
at *every* vertex, which is not a curvature at boundary vertices
(it is about pi on a flat disk's rim).
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import numpy as np

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_count, as_lengths, as_mesh, as_option, mesh_function
from ..geometry.angles import corner_angles_of
from ..geometry.areas import VertexAreaKind, scatter_vertex, vertex_areas_unit
from ..geometry.metric import (
    DEGENERATE_CHOICES,
    Degenerate,
    Metric,
    metric_intrinsic_unchecked,
    metric_unchecked,
    rescale,
)
from ..mesh.edges import edge_topology_unchecked
from .jets import jet_curvatures
from .normal_cycle import normal_cycle_curvatures

__all__ = [
    "angle_defect",
    "angle_defect_intrinsic",
    "boundary_geodesic_curvature",
    "boundary_geodesic_curvature_intrinsic",
    "gaussian_curvature",
    "gaussian_curvature_intrinsic",
    "gauss_bonnet",
    "gauss_bonnet_intrinsic",
    "GaussBonnet",
]

_AREA_KINDS = ("voronoi", "barycentric")
GaussianMethod = Literal["angle_defect", "jet", "normal_cycle"]
_GAUSSIAN_METHODS = ("angle_defect", "jet", "normal_cycle")


class GaussBonnet(NamedTuple):
    """Terms of the discrete Gauss-Bonnet theorem, as returned by :func:`gauss_bonnet`.

    Parameters
    ----------
    total_gaussian : float
        Sum of the angle defects at interior vertices (radians).
    total_geodesic : float
        Sum of the boundary geodesic curvatures (radians).
    euler_characteristic : int
        ``V - E + F`` (referenced vertices, faces kept).
    defect_error : float
        ``total_gaussian + total_geodesic - 2 pi euler_characteristic``.

    Returns
    -------
    GaussBonnet
        A named tuple; unpack it or read the fields.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> chi = gauss_bonnet(*ddg.icosphere(subdivisions=1)).euler_characteristic
    >>> chi
    2
    """

    total_gaussian: float
    """Sum of the angle defects at interior vertices (radians)."""
    total_geodesic: float
    """Sum of the geodesic curvatures at boundary vertices (radians)."""
    euler_characteristic: int
    """``V - E + F`` over the referenced vertices and the faces kept."""
    defect_error: float
    """``total_gaussian + total_geodesic - 2 pi chi``: zero to rounding."""


class _Curvatures(NamedTuple):
    defect: FloatArray  # (n,) integrated K, 0 at boundary vertices
    geodesic: FloatArray | None  # (n,) integrated k_g, 0 at interior vertices (None: not asked)
    chi: int
    kept: IndexArray  # faces that count (all but those dropped)


def _angle_terms(m: Metric, F: IndexArray, n: int, want_geodesic: bool = True) -> _Curvatures:
    from .._kernels.topology import angle_terms_lengths

    # compiled: the angle sums and edge counts without an edge table, O(m + n)
    fast = angle_terms_lengths(m.lengths, m.keep, F, n, want_geodesic)
    if fast is not None:
        return _Curvatures(*fast, F if m.keep.all() else F[m.keep])
    # the kernel declines a kept face that repeats a vertex (or int32 overflow)
    theta = corner_angles_of(m)
    Fk = F[m.keep]
    angle_sum = scatter_vertex(theta[m.keep], Fk, n)
    t = edge_topology_unchecked(Fk, n)
    b = np.bincount(t.E[t.edge_face_count == 1].ravel(), minlength=n)
    used = np.zeros(n, dtype=bool)
    used[Fk.ravel()] = True
    interior = used & (b == 0)
    boundary = used & (b > 0)
    defect = np.where(interior, 2 * np.pi - angle_sum, 0.0)
    geodesic = np.where(boundary, (2.0 - 0.5 * b) * np.pi - angle_sum, 0.0)
    chi = int(used.sum()) - int(t.E.shape[0]) + int(Fk.shape[0])
    return _Curvatures(defect, geodesic, chi, Fk)


def _angle_terms_mesh(
    V: FloatArray, F: IndexArray, degenerate: Degenerate, want_geodesic: bool = True
) -> _Curvatures:
    """:func:`_angle_terms` of ``metric_unchecked(V, F, degenerate)`` for a validated mesh.

    The compiled route leaves ``geodesic`` None unless ``want_geodesic``.
    """
    return _angle_terms(metric_unchecked(V, F, degenerate), F, V.shape[0], want_geodesic)


def _pointwise(integrated: FloatArray, m: Metric, F: IndexArray, n: int, area: str) -> FloatArray:
    # divided in the unit frame, scaled by 1 / scale**2 at the end (areas never
    # under- or overflow; an unrepresentable curvature raises MeshError)
    A = vertex_areas_unit(m, F, n, area)
    out = np.zeros(n)
    ok = A > 0
    out[ok] = integrated[ok] / A[ok]
    return rescale(out, m.scale, -2, "curvatures")


@mesh_function
def angle_defect(V: ArrayLike, F: ArrayLike, *, degenerate: Degenerate = "mollify") -> FloatArray:
    r"""Angle defect at every vertex: the *integrated* Gaussian curvature, in radians.

    .. math::

        K_i = \int_{C_i} K \, dA \approx 2\pi - \sum_{f \ni i} \theta_i^f
        \quad\text{at interior vertices}, \qquad K_i = 0 \text{ at boundary vertices.}

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces (see :mod:`ddgkit.geometry.metric`).
        Mollified faces keep angles that sum to pi; dropped faces are removed
        from the mesh (their edges may become boundary edges).

    Returns
    -------
    K : (n,) numpy.ndarray of float64
        Integrated, dimensionless (radians). Positive at convex (sphere-like)
        vertices, negative at saddles, 0 where the star is flat. 0 at
        boundary vertices (their curvature is in
        :func:`boundary_geodesic_curvature`) and at vertices no face uses.
        Depends only on edge lengths, so it is invariant under rigid motion
        and scaling.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.

    See Also
    --------
    angle_defect_intrinsic : The same from edge lengths.
    gaussian_curvature : Pointwise, ``K_i / A_i``.
    gauss_bonnet : ``sum K + sum k_g = 2 pi chi``.

    Notes
    -----
    Thesis: Def. 3.6.1 and 3.6.2 (:math:`(K\,dA)_i = \Omega_i`). The thesis
    applies :math:`2\pi - \sum\theta` to every vertex; ddgkit uses it at
    interior vertices only and puts the boundary's share into the geodesic
    curvature (Def. 3.6.3), so that Gauss-Bonnet holds with boundary too
    (module docstring). libigl's ``gaussian_curvature`` returns
    :math:`2\pi - \sum\theta` at every vertex, boundary included.

    References
    ----------
    .. [1] M. Meyer, M. Desbrun, P. Schroeder, A. H. Barr. Discrete
           differential-geometry operators for triangulated 2-manifolds.
           Visualization and Mathematics III, 2003.

    Examples
    --------
    Each vertex of a regular tetrahedron has three 60-degree corners, so
    its defect is ``2 pi - pi = pi``:

    >>> V = [[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]
    >>> F = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]]
    >>> (angle_defect(V, F) / np.pi).round(12).tolist()
    [1.0, 1.0, 1.0, 1.0]
    """
    Vv, Ff = as_mesh(V, F)
    return _angle_terms_mesh(Vv, Ff, degenerate, want_geodesic=False).defect


def angle_defect_intrinsic(
    lengths: ArrayLike, F: ArrayLike, *, n_vertices: int, degenerate: Degenerate = "mollify"
) -> FloatArray:
    """Angle defect (integrated Gaussian curvature) from edge lengths alone.

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.
    degenerate : {"mollify", "raise", "drop"}
        Policy for faces that (nearly) violate the triangle inequality.

    Returns
    -------
    K : (n,) numpy.ndarray of float64
        As :func:`angle_defect`: integrated, radians, 0 at boundary and
        unreferenced vertices.

    Raises
    ------
    MeshError
        If the arrays are malformed.
    DegenerateError
        With ``degenerate="raise"``.

    Examples
    --------
    Four equilateral triangles around a vertex leave a defect of
    ``2 pi - 4 pi/3 = 2 pi/3`` (the vertex of an octahedron):

    >>> F = [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1], [5, 2, 1], [5, 3, 2],
    ...      [5, 4, 3], [5, 1, 4]]
    >>> K = angle_defect_intrinsic(np.ones((8, 3)), F, n_vertices=6)
    >>> (K / np.pi).round(12).tolist()
    [0.666666666667, 0.666666666667, 0.666666666667, 0.666666666667, 0.666666666667, 0.666666666667]
    """
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    m = metric_intrinsic_unchecked(l, degenerate, Ff, n)
    return _angle_terms(m, Ff, n, want_geodesic=False).defect


@mesh_function
def boundary_geodesic_curvature(
    V: ArrayLike, F: ArrayLike, *, degenerate: Degenerate = "mollify"
) -> FloatArray:
    r"""Geodesic curvature of the boundary at every vertex (*integrated*, radians).

    .. math::

        k_{g,i} = \pi - \sum_{f \ni i} \theta_i^f \quad\text{at boundary vertices},
        \qquad k_{g,i} = 0 \text{ at interior vertices,}

    the turning angle of the boundary curve within the surface when the star
    of ``i`` is unfolded into the plane (thesis Def. 3.6.3). At a vertex
    with ``b_i > 2`` boundary edges (the boundary passes through it
    ``b_i / 2`` times) it is :math:`(2 - b_i/2)\pi - \sum\theta_i`, which keeps
    Gauss-Bonnet exact (module docstring).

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
    kg : (n,) numpy.ndarray of float64
        Integrated, dimensionless (radians). Positive where the boundary
        turns toward the surface (a convex rim, such as a flat disk's: the
        values sum to ``2 pi`` there), 0 along a straight rim and at interior
        and unreferenced vertices.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    DegenerateError
        With ``degenerate="raise"``.

    See Also
    --------
    angle_defect, gauss_bonnet

    Notes
    -----
    Thesis: Def. 3.6.3. Pointwise geodesic curvature of the boundary curve
    would divide by the dual boundary length, not by an area; the thesis's
    remark that ``K_i / A_i`` is a "geodesic curvature" is an error (SCOPE
    errata): ``K_i / A_i`` is the pointwise *Gaussian* curvature
    (:func:`gaussian_curvature`).

    Examples
    --------
    A unit square split into two triangles: each corner turns by a right angle.

    >>> V = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    >>> (boundary_geodesic_curvature(V, [[0, 1, 2], [0, 2, 3]]) / np.pi).round(12).tolist()
    [0.5, 0.5, 0.5, 0.5]
    """
    Vv, Ff = as_mesh(V, F)
    return _angle_terms_mesh(Vv, Ff, degenerate).geodesic


def boundary_geodesic_curvature_intrinsic(
    lengths: ArrayLike, F: ArrayLike, *, n_vertices: int, degenerate: Degenerate = "mollify"
) -> FloatArray:
    """Boundary geodesic curvature (integrated, radians) from edge lengths alone.

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.
    degenerate : {"mollify", "raise", "drop"}
        Policy for faces that (nearly) violate the triangle inequality.

    Returns
    -------
    kg : (n,) numpy.ndarray of float64
        As :func:`boundary_geodesic_curvature`.

    Raises
    ------
    MeshError
        If the arrays are malformed.
    DegenerateError
        With ``degenerate="raise"``.

    Examples
    --------
    >>> kg = boundary_geodesic_curvature_intrinsic([[1, 1, 1]], [[0, 1, 2]], n_vertices=3)
    >>> (kg / np.pi).round(12).tolist()       # pi - pi/3 at each corner
    [0.666666666667, 0.666666666667, 0.666666666667]
    """
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    return _angle_terms(metric_intrinsic_unchecked(l, degenerate, Ff, n), Ff, n).geodesic


@mesh_function
def gaussian_curvature(
    V: ArrayLike,
    F: ArrayLike,
    *,
    method: GaussianMethod = "angle_defect",
    area: VertexAreaKind = "voronoi",
    degenerate: Degenerate = "mollify",
) -> FloatArray:
    r"""Gaussian curvature at every vertex, *pointwise* (units of 1 / length squared).

    .. math:: K(p_i) \approx \frac{2\pi - \sum_{f \ni i} \theta_i^f}{A_i}

    the angle defect divided by the vertex's dual-cell area.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    method : {"angle_defect", "jet", "normal_cycle"}
        The angle defect over the dual area (default, the formula above), or
        the ``gaussian`` of :func:`~ddgkit.jet_curvatures` or
        :func:`~ddgkit.normal_cycle_curvatures` with their default parameters:
        pointwise fits that converge on irregular meshes, where the angle
        defect does not (Notes). ``area`` does not apply to these two, and
        they do give boundary vertices a value.
    area : {"voronoi", "barycentric"}
        Which dual cells (:func:`ddgkit.vertex_areas`). Use ``"voronoi"``
        for a pointwise estimate; see Notes.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces.

    Returns
    -------
    K : (n,) numpy.ndarray of float64
        Pointwise, 1 / length**2; ``1/r**2`` on a sphere of radius ``r``.
        0 at boundary vertices (as :func:`angle_defect`), at vertices no face
        uses, and at vertices whose dual area is 0 (never inf or NaN).
        Scales as ``1/s**2`` when ``V`` is scaled by ``s``.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    DegenerateError
        With ``degenerate="raise"``.
    ParameterError
        On an unknown ``area``.

    See Also
    --------
    gaussian_curvature_intrinsic, angle_defect, mean_curvature, principal_curvatures

    Notes
    -----
    Accuracy (measured on unit icospheres, subdivisions 2 to 5, where the
    edge length halves per level): with mixed Voronoi areas the largest
    pointwise error is 2.0e-2, 5.5e-3, 1.4e-3, 3.6e-4, i.e. second order
    (ratio 3.9 to 4 per level); with barycentric areas it stays at 15 %
    at every level, so ``area="barycentric"`` does **not** converge
    pointwise on an icosphere (the integrated :func:`angle_defect` is the
    same either way). Neither choice converges pointwise on arbitrary
    irregular meshes (Borrelli et al.); the integrated value over a fixed
    region always does.

    Thesis: Sec. 3.6.1, "mean curvature at the vertex will be H_i/A_i
    similarly geodesic curvature at vertices will be K_i/A_i".
    **Erratum:** ``K_i / A_i`` is the pointwise *Gaussian* curvature, not
    the geodesic curvature (SCOPE errata); ddgkit computes it here.

    References
    ----------
    .. [1] M. Meyer, M. Desbrun, P. Schroeder, A. H. Barr. Discrete
           differential-geometry operators for triangulated 2-manifolds.
           Visualization and Mathematics III, 2003.
    .. [2] V. Borrelli, F. Cazals, J.-M. Morvan. On the angular defect of
           triangulations and the pointwise approximation of curvatures.
           Computer Aided Geometric Design 20(6), 2003.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=2.0, subdivisions=3)
    >>> K = gaussian_curvature(V, F)
    >>> bool(np.allclose(K, 1 / 4, rtol=0.01))
    True
    """
    as_option(method, _GAUSSIAN_METHODS, "method")
    as_option(area, _AREA_KINDS, "area")
    Vv, Ff = as_mesh(V, F)
    if method != "angle_defect":
        as_option(degenerate, DEGENERATE_CHOICES, "degenerate")
        fit = jet_curvatures if method == "jet" else normal_cycle_curvatures
        return fit(Vv, Ff, degenerate=degenerate).gaussian
    m = metric_unchecked(Vv, Ff, degenerate)
    n = Vv.shape[0]
    return _pointwise(_angle_terms(m, Ff, n, want_geodesic=False).defect, m, Ff, n, area)


def gaussian_curvature_intrinsic(
    lengths: ArrayLike,
    F: ArrayLike,
    *,
    n_vertices: int,
    area: VertexAreaKind = "voronoi",
    degenerate: Degenerate = "mollify",
) -> FloatArray:
    """Pointwise Gaussian curvature (1 / length squared) from edge lengths alone.

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.
    area : {"voronoi", "barycentric"}
        Which dual cells.
    degenerate : {"mollify", "raise", "drop"}
        Policy for faces that (nearly) violate the triangle inequality.

    Returns
    -------
    K : (n,) numpy.ndarray of float64
        As :func:`gaussian_curvature`.

    Raises
    ------
    MeshError
        If the arrays are malformed.
    DegenerateError
        With ``degenerate="raise"``.
    ParameterError
        On an unknown ``area``.

    Examples
    --------
    A regular tetrahedron of edge 1: defect pi, Voronoi area sqrt(3)/4 per vertex.

    >>> F = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]]
    >>> K = gaussian_curvature_intrinsic(np.ones((4, 3)), F, n_vertices=4)
    >>> bool(np.allclose(K, np.pi / (np.sqrt(3) / 4)))
    True
    """
    as_option(area, _AREA_KINDS, "area")
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    m = metric_intrinsic_unchecked(l, degenerate, Ff, n)
    return _pointwise(_angle_terms(m, Ff, n, want_geodesic=False).defect, m, Ff, n, area)


def _gauss_bonnet(c: _Curvatures) -> GaussBonnet:
    tk = float(np.sum(c.defect))
    tg = float(np.sum(c.geodesic))
    return GaussBonnet(tk, tg, c.chi, tk + tg - 2 * np.pi * c.chi)


@mesh_function
def gauss_bonnet(V: ArrayLike, F: ArrayLike, *, degenerate: Degenerate = "mollify") -> GaussBonnet:
    r"""Both sides of the discrete Gauss-Bonnet theorem, and their difference.

    .. math::

        \sum_{i \text{ interior}} K_i + \sum_{i \text{ boundary}} k_{g,i} = 2 \pi \chi,
        \qquad \chi = V - E + F.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces; dropped faces are removed before ``chi``
        is counted, so the identity still holds.

    Returns
    -------
    GaussBonnet
        ``total_gaussian`` (sum of :func:`angle_defect`, radians),
        ``total_geodesic`` (sum of :func:`boundary_geodesic_curvature`,
        radians), ``euler_characteristic`` (int; ``V`` counts only the
        vertices some face uses) and ``defect_error``
        (``total_gaussian + total_geodesic - 2 pi chi``).

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    DegenerateError
        With ``degenerate="raise"``.

    See Also
    --------
    angle_defect, boundary_geodesic_curvature, gauss_bonnet_intrinsic

    Notes
    -----
    ``defect_error`` is zero to rounding (about ``1e-15`` times the number
    of vertices) on every mesh whose edges lie in one or two faces, with or
    without boundary, of any genus and number of components: the identity is
    algebraic once each triangle's angles sum to pi (thesis Thm. 3.6.1 and
    its proof; the thesis states it for closed surfaces only). If some edge
    lies in ``c > 2`` faces, ``defect_error`` is
    :math:`-\pi \sum_e (c_e - 2)` over those edges: that is topology, not
    rounding, and is reported rather than hidden.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> gb = gauss_bonnet(*ddg.torus(n_major=12, n_minor=6))
    >>> gb.euler_characteristic, abs(gb.defect_error) < 1e-12
    (0, True)
    >>> gb = gauss_bonnet(*ddg.disk(n_rings=3))          # flat: all curvature is on the rim
    >>> round(gb.total_geodesic / np.pi, 12), gb.euler_characteristic
    (2.0, 1)
    """
    Vv, Ff = as_mesh(V, F)
    return _gauss_bonnet(_angle_terms_mesh(Vv, Ff, degenerate))


def gauss_bonnet_intrinsic(
    lengths: ArrayLike, F: ArrayLike, *, n_vertices: int, degenerate: Degenerate = "mollify"
) -> GaussBonnet:
    """The discrete Gauss-Bonnet terms (see :func:`gauss_bonnet`) from edge lengths.

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.
    degenerate : {"mollify", "raise", "drop"}
        Policy for faces that (nearly) violate the triangle inequality.

    Returns
    -------
    GaussBonnet
        As :func:`gauss_bonnet`.

    Raises
    ------
    MeshError
        If the arrays are malformed.
    DegenerateError
        With ``degenerate="raise"``.

    Examples
    --------
    >>> gb = gauss_bonnet_intrinsic([[1, 1, 1]], [[0, 1, 2]], n_vertices=3)
    >>> gb.euler_characteristic, abs(gb.defect_error) < 1e-14
    (1, True)
    """
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    return _gauss_bonnet(_angle_terms(metric_intrinsic_unchecked(l, degenerate, Ff, n), Ff, n))
