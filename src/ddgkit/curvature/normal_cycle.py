r"""Normal-cycle curvature measures (Cohen-Steiner and Morvan 2003; SCOPE K2).

The normal cycle of a polyhedral surface carries a curvature measure that
lives on its edges: over a region ``B``, the integrated second fundamental
form (as a tensor on R^3) is

.. math:: \bar H(B) = \sum_e \beta(e) \, |e \cap B| \; \hat e \hat e^{T},

with :math:`\beta(e)` the signed bending angle of edge ``e`` (positive on
convex edges, :func:`~ddgkit.bending_angles`), :math:`|e \cap B|` the length
of the edge inside ``B`` and :math:`\hat e` its unit direction. For a ball
``B(v, r)`` around each vertex, :math:`\bar H(B) / \mathrm{area}(B \cap M)`
restricted to the tangent plane estimates the shape operator, with the roles
of the directions exchanged: an edge bends the surface *across* itself, so the
eigenvector of the eigenvalue :math:`\lambda` is the direction *orthogonal*
to the one in which the curvature is :math:`\lambda` (Cohen-Steiner and
Morvan, Sec. 4). The eigenvector of the largest eigenvalue (``k1``) is
therefore the direction of *minimum* curvature, and ``dir1`` is the
tangent direction orthogonal to it.

Approximations (documented choices):

* the ball: a breadth-first walk from ``v`` over the vertices inside
  ``|x - v| < r`` visits every edge with an end inside; each edge segment is
  clipped to the ball exactly (a quadratic in the edge parameter). Edges
  crossing the ball with both ends outside (possible only where ``r`` is
  below the local edge length) and parts of the mesh in the ball but not
  connected to ``v`` through vertices inside it are left out;
* the area of ``B ∩ M``: every face gives a third of its area to each of its
  edges, and an edge contributes that share times the fraction of it inside
  the ball, :math:`\sum_e A_e |e \cap B| / |e|`. It is exact for the faces
  wholly inside and uses the same clipping as the tensor, so that curvature
  and area are measured over the same set;
* ``weight="smooth"`` (default) replaces the ball's indicator by the kernel
  :math:`w = (1 - d^2/r^2)^2`, evaluated at the midpoint of each clipped edge
  (distance ``d`` from the vertex), in the tensor and the area alike: a
  weighted average of the same measure. The hard edge of the ball makes the
  estimate jump as edges enter and leave it, an error of order ``h / r`` that
  does not shrink when ``r`` is a multiple of ``h``; the kernel removes most of
  it (measured on jittered unit spheres, subdivisions 3 to 6, largest error of
  ``k1, k2``: ``"ball"`` with ``r = 2 h`` 0.13 to 0.24, ``"smooth"`` with
  ``r = 3 h`` 0.045 to 0.031).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from .._typing import ArrayLike, FloatArray
from .._validate import as_mesh, as_option, as_positive, mesh_function
from ..geometry.angles import bending_unchecked
from ..geometry.areas import face_areas_unit
from ..geometry.metric import DEGENERATE_CHOICES, Degenerate, metric_unchecked, rescale
from ..geometry.normals import vertex_normals_unchecked
from ..mesh.edges import edge_topology_unchecked
from .jets import CurvatureEstimate, symmetric_eigen_2x2, tangent_frames

__all__ = ["normal_cycle_curvatures", "NormalCycleWeight"]

NormalCycleWeight = Literal["smooth", "ball"]

#: default ball radius, in mean lengths of the edges at the vertex
RADIUS_FACTOR = 3.0


@mesh_function
def normal_cycle_curvatures(
    V: ArrayLike,
    F: ArrayLike,
    *,
    radius: float | None = None,
    weight: NormalCycleWeight = "smooth",
    degenerate: Degenerate = "mollify",
) -> CurvatureEstimate:
    r"""Curvatures from the normal-cycle curvature measure over a ball at every vertex.

    .. math::

        T_v = \frac{1}{\mathrm{area}(B(v, r) \cap M)}
              \sum_e \beta(e) \, |e \cap B(v, r)| \; \hat e \hat e^{T}

    (with ``weight="smooth"`` both sums weighted by a kernel),
    projected on the tangent plane of the area-weighted vertex normal ``N``
    and diagonalised: its eigenvalues are ``k1 >= k2``, and the curvature
    direction of each eigenvalue is ``N x`` its eigenvector (module
    docstring: the eigenvector of the largest eigenvalue is the direction of
    minimum curvature).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Consistently oriented triangles (outward for the sign convention).
    radius : float, optional
        Radius ``r`` of the balls, in the units of ``V``. Default: at each
        vertex, ``3`` (``RADIUS_FACTOR``) times the mean length of the edges
        at that vertex, so the neighbourhood follows the local resolution.
    weight : {"smooth", "ball"}
        ``"ball"``: every edge inside the ball counts fully, as in
        Cohen-Steiner and Morvan; ``"smooth"`` (default): weighted by
        ``(1 - d^2 / r^2)^2`` (module docstring).
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces (their edges get bending angle 0).

    Returns
    -------
    CurvatureEstimate
        ``k1 >= k2`` (n,), ``dir1``, ``dir2`` (n, 3) unit tangent vectors
        orthogonal to ``N`` with ``dir1 x dir2 = N``, ``mean = (k1 + k2) / 2``
        and ``gaussian = k1 k2``, all pointwise (averages over the ball:
        1 / length and 1 / length**2). Positive where the surface is convex
        with respect to the outward normal (``1/r`` on a sphere). Boundary
        edges carry no bending, so within ``r`` of a boundary the estimate is
        biased (on the open cylinder of ``ddgkit verify``, ``k2`` is off by
        about 2 % of ``k1`` at the first interior row, and this does not
        shrink under refinement). Vertices no face uses, or whose ball holds no area, get 0
        curvatures and the zero or arbitrary tangent frame of their normal.
        Never NaN.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed, or a curvature is beyond the float64
        range (coordinates near 1e-300: ``K`` near 1e600).
    NonManifoldError
        On an edge in three or more faces or an inconsistently oriented edge
        (the bending angle is undefined there; names the edge).
    DegenerateError
        With ``degenerate="raise"``, naming a zero-area face.
    ParameterError
        If ``radius`` is not a positive number or ``weight`` is unknown.

    See Also
    --------
    jet_curvatures : The other convergent estimator (K1).
    principal_curvatures : ``method="normal_cycle"`` returns this estimate.

    Notes
    -----
    Cost O(n b) for ``b`` edges per ball (about 100 with the default radius):
    one compiled walk per vertex, in the mesh's unit frame. The integrated
    measure over a fixed region converges at first order in the mesh size
    (Cohen-Steiner and Morvan); the pointwise average has the ball's
    boundary error ``O(h / r)`` and the averaging error ``O(r^2)``, so with
    ``r`` a fixed multiple of ``h`` it is not guaranteed to converge on
    irregular meshes; pass ``radius`` proportional to ``h^(1/2)`` for a
    convergent (slower) estimate: first order with ``"smooth"`` on jittered
    spheres (``ddgkit verify`` reports both).

    References
    ----------
    .. [1] D. Cohen-Steiner, J.-M. Morvan. Restricted Delaunay triangulations
           and normal cycle. Proc. 19th ACM Symposium on Computational
           Geometry, 2003.
    .. [2] P. Alliez, D. Cohen-Steiner, O. Devillers, B. Levy, M. Desbrun.
           Anisotropic polygonal remeshing. ACM SIGGRAPH 2003 (the tensor
           over a ball and the swap of the directions).

    Examples
    --------
    On a cylinder of radius 0.5, ``k1 = 2`` runs around the axis and
    ``k2 = 0`` along it:

    >>> import ddgkit as ddg
    >>> V, F = ddg.cylinder(radius=0.5, height=2.0, n_around=64, n_height=33)
    >>> c = normal_cycle_curvatures(V, F)
    >>> inner = (V[:, 2] > 0.5) & (V[:, 2] < 1.5)
    >>> bool(np.allclose(c.k1[inner], 2.0, rtol=1e-2) and np.allclose(c.k2[inner], 0, atol=1e-9))
    True
    >>> bool(np.all(np.abs(c.dir2[inner, 2]) > 0.999))     # dir2 along the axis
    True
    """
    as_option(degenerate, DEGENERATE_CHOICES, "degenerate")
    as_option(weight, ("smooth", "ball"), "weight")
    r_abs = None if radius is None else as_positive(radius, "radius")
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    N = vertex_normals_unchecked(Vv, Ff, "area", degenerate)
    u, v = tangent_frames(N)
    zero = np.zeros(n)
    if Ff.shape[0] == 0:
        return CurvatureEstimate(zero, zero.copy(), u, v, zero.copy(), zero.copy())
    from .._kernels.normal_cycle import ball_sums

    m = metric_unchecked(Vv, Ff, degenerate)
    s = m.scale
    Vu = np.ascontiguousarray(Vv / s if s != 1.0 else Vv)
    sin, cos = bending_unchecked(Vv, Ff, degenerate)
    beta = np.arctan2(sin, cos)
    t = edge_topology_unchecked(Ff, n)
    E = np.ascontiguousarray(t.E, dtype=np.int64)
    ne = E.shape[0]
    Af = face_areas_unit(m)
    area_e = np.bincount(t.FE.ravel(), weights=np.repeat(Af / 3.0, 3), minlength=ne)
    ends = E.ravel()
    adj = np.argsort(ends, kind="stable") // 2
    ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(ends, minlength=n), out=ptr[1:])
    D = Vu[E[:, 1]] - Vu[E[:, 0]]
    length = np.sqrt(np.einsum("ed,ed->e", D, D))
    if r_abs is None:
        deg = np.diff(ptr)
        tot = np.bincount(ends, weights=np.repeat(length, 2), minlength=n)
        r = RADIUS_FACTOR * np.divide(tot, deg, out=np.zeros(n), where=deg > 0)
    else:
        r = np.full(n, r_abs / s)
    T = np.zeros((n, 6))
    area = np.zeros(n)
    ball_sums(Vu, E, ptr, np.ascontiguousarray(adj, dtype=np.int64), np.ascontiguousarray(beta),
              np.ascontiguousarray(area_e), r, weight == "smooth", T, area)
    ok = (area > 0) & np.any(N != 0, axis=1)
    T[ok] /= area[ok, None]
    T[~ok] = 0.0

    def quad(a: FloatArray, b: FloatArray) -> FloatArray:  # a^T T b per vertex
        return (a[:, 0] * (T[:, 0] * b[:, 0] + T[:, 1] * b[:, 1] + T[:, 2] * b[:, 2])
                + a[:, 1] * (T[:, 1] * b[:, 0] + T[:, 3] * b[:, 1] + T[:, 4] * b[:, 2])
                + a[:, 2] * (T[:, 2] * b[:, 0] + T[:, 4] * b[:, 1] + T[:, 5] * b[:, 2]))

    e, f, g = quad(u, u), quad(u, v), quad(v, v)
    lam1, lam2, theta = symmetric_eigen_2x2(e, f, g)
    w1 = np.cos(theta)[:, None] * u + np.sin(theta)[:, None] * v
    d1 = np.cross(N, w1)  # the curvature lam1 belongs to the direction across w1
    d2 = -w1
    k1 = rescale(lam1, s, -1, "curvatures")
    k2 = rescale(lam2, s, -1, "curvatures")
    d1[~ok] = u[~ok]
    d2[~ok] = v[~ok]
    H = rescale(0.5 * (lam1 + lam2), s, -1, "curvatures")
    K = rescale(lam1 * lam2, s, -2, "curvatures")  # in the unit frame: no inf from k1 * k2
    return CurvatureEstimate(k1, k2, d1, d2, H, K)
