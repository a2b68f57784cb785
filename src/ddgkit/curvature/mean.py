r"""Mean curvature: the cotan mean-curvature normal and the edge (dihedral) form (SCOPE S13).

Convention (STYLE.md section 3, pinned by tests): with ``W`` the positive
semi-definite cotan matrix and ``A`` the lumped mass,

.. math:: A^{-1} W V = 2 H N,

with ``N`` the *outward* unit normal and ``H = (k1 + k2) / 2``, so that
``H = 1/r > 0`` on a sphere of radius ``r``, ``1/(2r)`` on a cylinder and
0 on a plane. Signed mean curvature is positive where the surface is convex
with respect to its orientation.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from .._frame import pow2_scale
from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_mesh, as_option, mesh_function
from ..geometry.angles import bending_unchecked
from ..geometry.areas import VertexAreaKind, vertex_areas_unit
from ..geometry.metric import (
    DEGENERATE_CHOICES,
    Degenerate,
    Metric,
    metric_unchecked,
    rescale,
)
from ..geometry.normals import cotan_laplace_positions, vertex_normals_unchecked
from ..mesh.edges import edge_topology
from .jets import jet_curvatures
from .normal_cycle import normal_cycle_curvatures

__all__ = [
    "mean_curvature_normal",
    "integrated_mean_curvature",
    "mean_curvature",
    "MeanCurvatureMethod",
    "PointwiseMeanMethod",
]

MeanCurvatureMethod = Literal["cotan", "dihedral"]
PointwiseMeanMethod = Literal["cotan", "dihedral", "jet", "normal_cycle"]
_METHODS = ("cotan", "dihedral")
_POINTWISE_METHODS = ("cotan", "dihedral", "jet", "normal_cycle")
_AREA_KINDS = ("voronoi", "barycentric")


def _divide(x: FloatArray, A: FloatArray) -> FloatArray:
    out = np.zeros_like(x)
    ok = A > 0
    out[ok] = x[ok] / (A[ok] if x.ndim == 1 else A[ok, None])
    return out


def _per_area(integrated: FloatArray, m: Metric, F: IndexArray, n: int, area: str) -> FloatArray:
    """Pointwise ``integrated / A`` for a quantity in units of length.

    Divided in the unit frame and scaled by ``1 / scale`` at the end, so areas
    never under- or overflow: the result is that of a unit-size copy times
    ``1 / scale`` (exact, a power of two) at any coordinate magnitude.
    """
    x = rescale(integrated, m.scale, -1, "curvatures")
    return rescale(_divide(x, vertex_areas_unit(m, F, n, area)), m.scale, -1, "curvatures")


def _integrated_dihedral(V: FloatArray, F: IndexArray, degenerate: str) -> FloatArray:
    n = V.shape[0]
    sin, cos = bending_unchecked(V, F, degenerate)
    phi = np.arctan2(sin, cos)
    t = edge_topology(F, n_vertices=n)
    if t.E.shape[0] == 0:
        return np.zeros(n)
    D = V[t.E[:, 1]] - V[t.E[:, 0]]
    s = pow2_scale(float(np.abs(D).max()))
    D = D / s
    l = np.sqrt(np.einsum("ed,ed->e", D, D)) * s
    w = 0.25 * l * phi
    H = np.bincount(t.E[:, 0], weights=w, minlength=n) + np.bincount(
        t.E[:, 1], weights=w, minlength=n
    )
    return H.astype(np.float64)


def _integrated_cotan(V: FloatArray, F: IndexArray, m: Metric, degenerate: str) -> FloatArray:
    WV = cotan_laplace_positions(V, F, m)
    N = vertex_normals_unchecked(V, F, "area", degenerate)
    # the dot product in the metric's frame (an exact power-of-two scale): near 1e308
    # it would overflow; an integrated curvature beyond float64 raises MeshError
    s = m.scale
    dot = np.einsum("ij,ij->i", WV / s if s != 1.0 else WV, N)
    return rescale(0.5 * dot, s, 1, "integrated mean curvatures")


@mesh_function
def mean_curvature_normal(
    V: ArrayLike,
    F: ArrayLike,
    *,
    area: VertexAreaKind = "voronoi",
    degenerate: Degenerate = "mollify",
) -> FloatArray:
    r"""Mean-curvature normal ``H N`` at every vertex, *pointwise* (units of 1 / length).

    .. math::

        (H N)_i = \frac{(W V)_i}{2 A_i}
                = \frac{1}{4 A_i} \sum_{j \in N(i)} (\cot\alpha_{ij} + \cot\beta_{ij})
                  \, (p_i - p_j),

    i.e. ``(A^-1 W V) / 2`` with the PSD cotan matrix ``W`` and the lumped
    mass ``A`` (:func:`ddgkit.cotan_laplacian`, :func:`ddgkit.mass_matrix`).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    area : {"voronoi", "barycentric"}
        The dual-cell areas ``A_i``. Use ``"voronoi"`` for a pointwise
        estimate (see Notes).
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces (see :mod:`ddgkit.geometry.metric`).

    Returns
    -------
    HN : (n, 3) numpy.ndarray of float64
        Pointwise, 1 / length. At an interior vertex it points along the
        *outward* normal where the surface is convex (``H > 0``) and inward
        where ``H < 0``; its length is ``|H|`` (``1/r`` on a sphere). At a
        boundary vertex it also holds a tangential term from the missing half
        of the star and is not a normal. Zero at vertices no face uses and at
        vertices of zero dual area. Translation invariant; scales as ``1/s``.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.
    ParameterError
        On an unknown ``area``.

    See Also
    --------
    mean_curvature : The signed scalar ``H``.
    cotan_laplacian, mass_matrix : ``W`` and ``A``.

    Notes
    -----
    ``W V`` is summed from edge differences ``p_i - p_j``, so it does not
    lose digits when the mesh sits far from the origin. With Voronoi areas
    the error of ``|HN|`` on unit icospheres is 1.4e-4, 3.5e-5, 8.7e-6 at
    subdivisions 2, 3, 4 (second order); with barycentric areas it stays at
    13-15 % (no pointwise convergence), see STYLE.md 4.9.

    Thesis: Def. 3.6.4 writes
    :math:`H_i \mathbf n_i = \tfrac12 \sum_j (\cot\alpha_{ij} + \cot\beta_{ij})(f_j - f_i)`,
    which is ``-(W V)_i``: an *integrated* quantity, equal to
    :math:`-2 H_i N_i A_i`, pointing inward on a sphere. Def. 3.6.6 then
    divides by ``2 A_i`` and calls the result ``Δf = 2HN``. **Erratum:**
    ddgkit pins ``A^-1 W V = 2 H N`` with the *outward* ``N`` and ``H > 0``
    on a sphere (SCOPE errata); the pointwise ``H N`` is half of that.

    References
    ----------
    .. [1] M. Meyer, M. Desbrun, P. Schroeder, A. H. Barr. Discrete
           differential-geometry operators for triangulated 2-manifolds.
           Visualization and Mathematics III, 2003.
    .. [2] U. Pinkall, K. Polthier. Computing discrete minimal surfaces and
           their conjugates. Experimental Mathematics 2(1), 1993.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=2.0, subdivisions=3)
    >>> HN = mean_curvature_normal(V, F)
    >>> bool(np.allclose(np.linalg.norm(HN, axis=1), 0.5, rtol=1e-3))
    True
    >>> bool(np.all(np.einsum("ij,ij->i", HN, V) > 0))      # outward on a sphere
    True
    """
    as_option(area, _AREA_KINDS, "area")
    Vv, Ff = as_mesh(V, F)
    m = metric_unchecked(Vv, Ff, degenerate)
    n = Vv.shape[0]
    WV = cotan_laplace_positions(Vv, Ff, m)
    return _per_area(0.5 * WV, m, Ff, n, area)


@mesh_function
def integrated_mean_curvature(
    V: ArrayLike,
    F: ArrayLike,
    *,
    method: MeanCurvatureMethod = "dihedral",
    degenerate: Degenerate = "mollify",
) -> FloatArray:
    r"""Mean curvature integrated over each vertex's dual cell (units of length).

    ``method="dihedral"`` (default) is the edge form (Steiner's formula for
    polyhedra):

    .. math:: H_i = \int_{C_i} H \, dA \approx \frac14 \sum_{j \in N(i)} l_{ij} \, \phi_{ij},

    with :math:`\phi_{ij}` the signed :func:`~ddgkit.bending_angles`
    (positive on convex edges) and :math:`l_{ij}` the edge length; each
    edge's :math:`\tfrac12 l \phi` is shared equally by its two ends.
    ``method="cotan"`` is the normal component of the cotan mean-curvature
    normal,

    .. math:: H_i \approx \tfrac12 \, (W V)_i \cdot N_i,

    with :math:`N_i` the area-weighted unit vertex normal; it does not depend
    on any choice of dual area.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Consistently oriented triangles.
    method : {"dihedral", "cotan"}
        Which discretisation.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces. With ``"dihedral"``, edges of a
        zero-area face have bending angle 0.

    Returns
    -------
    H : (n,) numpy.ndarray of float64
        Integrated, units of length. Signed: positive where the surface is
        convex with respect to its (outward) orientation; the total over a
        sphere of radius ``r`` is about ``4 pi r``. Boundary edges have no
        bending angle, so with ``"dihedral"`` boundary vertices only get the
        contribution of their interior edges. 0 at vertices no face uses.
        Scales as ``s`` when ``V`` is scaled by ``s``.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    NonManifoldError
        With ``"dihedral"``, if an edge lies in three or more faces or the
        orientation is inconsistent across an edge (names the edge).
    DegenerateError
        With ``degenerate="raise"``.
    ParameterError
        On an unknown ``method``.

    See Also
    --------
    mean_curvature : Pointwise, ``H_i / A_i``.
    bending_angles

    Notes
    -----
    Thesis: Sec. 3.6.1 (principal curvatures) writes
    :math:`H_i = \tfrac14 \sum l_{ij} \phi_{ij}` and calls it "Discrete
    Gaussian Curvature at vertex i". **Erratum:** it is the *integrated mean*
    curvature, not Gaussian curvature (SCOPE errata). The thesis also takes
    :math:`\phi` as the unsigned ``arccos`` dihedral angle; ddgkit uses the
    signed bending angle, so saddles and concave regions get ``H < 0``.

    References
    ----------
    .. [1] K. Crane. Discrete differential geometry: an applied introduction.
           Lecture notes, Carnegie Mellon University, 2018 (Sec. 5.2, the
           Steiner formula).

    Examples
    --------
    On a unit cube (triangulated), each of the 12 edges bends by pi/2, so
    the total integrated mean curvature is ``12 * 1 * (pi/2) / 2 = 3 pi``:

    >>> V = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    >>> F = [[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
    ...      [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]]
    >>> round(float(integrated_mean_curvature(V, F).sum() / np.pi), 12)
    3.0
    """
    as_option(method, _METHODS, "method")
    as_option(degenerate, DEGENERATE_CHOICES, "degenerate")
    Vv, Ff = as_mesh(V, F)
    if method == "dihedral":
        return _integrated_dihedral(Vv, Ff, degenerate)
    return _integrated_cotan(Vv, Ff, metric_unchecked(Vv, Ff, degenerate), degenerate)


@mesh_function
def mean_curvature(
    V: ArrayLike,
    F: ArrayLike,
    *,
    method: PointwiseMeanMethod = "cotan",
    area: VertexAreaKind = "voronoi",
    degenerate: Degenerate = "mollify",
) -> FloatArray:
    r"""Signed mean curvature ``H = (k1 + k2) / 2`` at every vertex, *pointwise* (1 / length).

    .. math:: H(p_i) \approx \frac{H_i}{A_i}

    with :math:`H_i` from :func:`integrated_mean_curvature` and :math:`A_i`
    the dual-cell area. With ``method="cotan"`` (default) this is
    :math:`(HN)_i \cdot N_i`, the mean-curvature normal of
    :func:`mean_curvature_normal` projected on the area-weighted vertex
    normal: its sign says on which side of the surface it points.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Consistently oriented triangles.
    method : {"cotan", "dihedral", "jet", "normal_cycle"}
        Cotan mean-curvature normal, or the edge form
        :math:`\tfrac14 \sum l \phi`, both divided by ``A_i``; or the
        ``mean`` of :func:`~ddgkit.jet_curvatures` or
        :func:`~ddgkit.normal_cycle_curvatures` with their default
        parameters (pointwise fits that converge on irregular meshes, where
        the first two do not; ``area`` does not apply to them).
    area : {"voronoi", "barycentric"}
        Dual-cell areas ``A_i`` (``"cotan"`` and ``"dihedral"`` only).
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces.

    Returns
    -------
    H : (n,) numpy.ndarray of float64
        Pointwise, 1 / length. ``1/r`` on a sphere of radius ``r`` (outward
        orientation), ``1/(2r)`` on a cylinder, 0 on a plane; negative where
        the surface is concave. 0 at vertices no face uses and at vertices
        of zero dual area. Scales as ``1/s``. Boundary vertices see only
        half a star: treat values there as rough.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    NonManifoldError
        With ``"dihedral"``, on a non-manifold or inconsistently oriented edge.
    DegenerateError
        With ``degenerate="raise"``.
    ParameterError
        On an unknown ``method`` or ``area``.

    See Also
    --------
    mean_curvature_normal, integrated_mean_curvature, gaussian_curvature,
    principal_curvatures

    Notes
    -----
    Accuracy on unit icospheres (subdivisions 2, 3, 4; edge length halves
    per level), largest error against ``H = 1``:
    ``"cotan"`` 1.2e-4, 2.9e-5, 7.2e-6 (second order) and ``"dihedral"``
    1.4e-2, 3.7e-3, 9.4e-4 (second order, a hundred times larger
    constant), both with Voronoi areas. With barycentric areas neither
    converges pointwise (14-15 % error at every level). Projecting on the vertex normal
    rather than taking ``|HN|`` keeps the sign meaningful where
    ``H`` is near 0 (minimal surfaces, saddles).

    Thesis: Def. 3.6.4 and Sec. 3.6.1. **Erratum:** the thesis divides the
    edge form by :math:`A_i` and calls it mean curvature, which is right,
    but introduces it as "Discrete Gaussian Curvature" (SCOPE errata); see
    also :func:`mean_curvature_normal` for the sign of ``Δf = 2HN``.

    References
    ----------
    .. [1] M. Meyer, M. Desbrun, P. Schroeder, A. H. Barr. Discrete
           differential-geometry operators for triangulated 2-manifolds.
           Visualization and Mathematics III, 2003.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=0.5, subdivisions=3)
    >>> bool(np.allclose(mean_curvature(V, F), 2.0, rtol=1e-3))
    True
    >>> bool(np.allclose(mean_curvature(V, F[:, ::-1]), -2.0, rtol=1e-3))   # flipped
    True
    """
    as_option(method, _POINTWISE_METHODS, "method")
    as_option(area, _AREA_KINDS, "area")
    as_option(degenerate, DEGENERATE_CHOICES, "degenerate")
    Vv, Ff = as_mesh(V, F)
    if method == "jet":
        return jet_curvatures(Vv, Ff, degenerate=degenerate).mean
    if method == "normal_cycle":
        return normal_cycle_curvatures(Vv, Ff, degenerate=degenerate).mean
    m = metric_unchecked(Vv, Ff, degenerate)
    if method == "dihedral":
        Hi = _integrated_dihedral(Vv, Ff, degenerate)
    else:
        Hi = _integrated_cotan(Vv, Ff, m, degenerate)
    return _per_area(Hi, m, Ff, Vv.shape[0], area)
