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
  estimate jump as edges enter and leave it; the kernel removes most of that
  (measured on jittered unit spheres, subdivisions 3 to 6, largest error of
  ``k1, k2``: ``"ball"`` with ``r = 2 h`` 0.13 to 0.24, ``"smooth"`` with
  ``r = 3 h`` 0.045 to 0.031);
* the default radius ``r_v = 0.7 sqrt(h_v s)``, with ``h_v`` the mean length of
  the edges at ``v`` and ``s = sqrt(A / 4 pi)`` (``A`` the total area: the
  radius of the sphere of the same area, a length of the mesh itself, so the
  estimate is invariant under rigid motions and scaling). The error of the
  average has two parts: the variation of the curvature over the ball,
  ``O(r^2)``, and the irregularity of the edges at the ball's soft edge,
  which on irregular meshes does not shrink while ``r / h`` is fixed (with
  ``r = 3 h`` it levels off at 3-4 % of the curvature on jittered spheres and
  cylinders, ``ddgkit verify`` row ``normal_cycle_3h``) and measures like
  ``(h / r)^2`` as the ball grows. ``r ~ sqrt(h s)`` makes both ``O(h)``:
  first order, in L2 and L-infinity, on regular and jittered spheres,
  ellipsoids, cylinders and tori (``ddgkit verify``). The factor 0.7
  balances the two on those surfaces (measured: 0.5 is noise-dominated, 1.0
  averaging-dominated, with orders below 1 on the ellipsoid at the verify
  levels) and halves the cost of 1.0. The price is a ball of about
  ``5 s / h`` edges, ``O(n^{3/2})`` in all;
* ``boundary="taper"`` (default; with ``weight="smooth"``): boundary edges
  carry no bending, so a ball cut by the boundary sums a measure whose
  cancellations (the bendings of an irregular mesh telescope between
  neighbouring edges) are left open along the cut, an error that does not
  shrink (on the jittered cylinder the largest error stays at 2 % at the
  first interior row). The taper multiplies the kernel, in the tensor and
  the area alike, by :math:`\sigma^2 (3 - 2 \sigma)`,
  :math:`\sigma = \min(1, d_b / r)`, with :math:`d_b` the edge-graph
  distance to the boundary (Dijkstra, interpolated to the clipped edge's
  midpoint): the weight then vanishes smoothly at the boundary as it does at
  the ball's edge, and the estimate is again a weighted average of the
  measure, over the inside of the mesh. Near a boundary the average is
  one-sided either way (cut or tapered), so where the curvature varies
  across the boundary the estimate there carries a bias ``O(r)``; on the
  cylinder (constant curvature) the taper restores first order.
  ``boundary="cut"`` keeps the plain cut ball.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_mesh, as_option, as_positive, mesh_function
from ..geometry.angles import bending_unchecked
from ..geometry.areas import face_areas_unit
from ..geometry.metric import DEGENERATE_CHOICES, Degenerate, metric_unchecked, rescale
from ..geometry.normals import vertex_normals_unchecked
from ..mesh.edges import edge_topology_unchecked
from .jets import CurvatureEstimate, symmetric_eigen_2x2, tangent_frames

__all__ = ["normal_cycle_curvatures", "NormalCycleWeight", "NormalCycleBoundary"]

NormalCycleWeight = Literal["smooth", "ball"]
NormalCycleBoundary = Literal["taper", "cut"]

#: default ball radius: ``RADIUS_FACTOR * sqrt(h_v * s)`` (``normal_cycle_curvatures``)
RADIUS_FACTOR = 0.7


@mesh_function
def normal_cycle_curvatures(
    V: ArrayLike,
    F: ArrayLike,
    *,
    radius: float | None = None,
    weight: NormalCycleWeight = "smooth",
    boundary: NormalCycleBoundary = "taper",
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
        vertex ``0.7 sqrt(h_v s)`` (``RADIUS_FACTOR``), ``h_v`` the mean length
        of the edges at the vertex and ``s = sqrt(A / 4 pi)`` for the total
        area ``A`` (module docstring: why this radius converges and a
        multiple of ``h`` does not). Pass a smaller radius for speed or to
        resolve features smaller than ``s``.
    weight : {"smooth", "ball"}
        ``"ball"``: every edge inside the ball counts fully, as in
        Cohen-Steiner and Morvan; ``"smooth"`` (default): weighted by
        ``(1 - d^2 / r^2)^2`` (module docstring).
    boundary : {"taper", "cut"}
        ``"taper"`` (default): with ``weight="smooth"``, the kernel also
        falls smoothly to 0 at the mesh boundary, over a distance ``r``
        (module docstring); ``"cut"``: the ball is only cut by the boundary.
        No effect on closed meshes or with ``weight="ball"``.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces (their edges get bending angle 0).

    Returns
    -------
    CurvatureEstimate
        ``k1 >= k2`` (n,), ``dir1``, ``dir2`` (n, 3) unit tangent vectors
        orthogonal to ``N`` with ``dir1 x dir2 = N``, ``mean = (k1 + k2) / 2``
        and ``gaussian = k1 k2``, all pointwise (averages over the ball:
        1 / length and 1 / length**2). Positive where the surface is convex
        with respect to the outward normal (``1/r`` on a sphere). Within ``r``
        of a boundary the average is one-sided (``boundary``). Vertices no
        face uses, or whose (tapered) ball holds no area, get 0 curvatures and
        the zero or arbitrary tangent frame of their normal. Never NaN.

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
        If ``radius`` is not a positive number or ``weight`` or ``boundary``
        is unknown.

    See Also
    --------
    jet_curvatures : The other convergent estimator (K1).
    principal_curvatures : ``method="normal_cycle"`` returns this estimate.

    Notes
    -----
    Cost O(n b) for ``b`` edges per ball: one compiled walk per vertex, in
    the mesh's unit frame, plus one Dijkstra from the boundary (``O(n log n)``,
    only on meshes with a boundary). With the default radius ``b`` is about
    ``5 s / h`` (``s / h`` grows like ``sqrt(n)``); with ``radius = c h`` it is
    about ``11 c^2``. Measured on the 496k-face benchmark scan (ogre,
    subdivided once): 58 s with the default, 27x the cotan principal
    curvatures; pass ``radius`` of a few edge lengths for speed (not
    convergent on irregular meshes). The integrated measure over a fixed region converges at
    first order in the mesh size (Cohen-Steiner and Morvan); the pointwise
    average converges when ``r -> 0`` and ``h / r -> 0`` (module docstring);
    measured with the default on the ``ddgkit verify`` families (finest two
    levels, L2 / Linf of ``k1, k2``): jittered sphere 1.28 / 1.12, jittered
    ellipsoid 1.07 / 1.19, jittered cylinder 1.42 / 1.33, regular torus
    1.03 / 1.03.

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
    as_option(boundary, ("taper", "cut"), "boundary")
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
        h_v = np.divide(tot, deg, out=np.zeros(n), where=deg > 0)
        size = np.sqrt(Af.sum() / (4.0 * np.pi))  # radius of the sphere of the same area
        r = RADIUS_FACTOR * np.sqrt(h_v * size)
    else:
        r = np.full(n, r_abs / s)
    on_b = t.edge_face_count == 1
    taper = weight == "smooth" and boundary == "taper" and bool(on_b.any())
    dist = _boundary_distance(E[on_b], E, length, n, float(r.max())) if taper else r
    T = np.zeros((n, 6))
    area = np.zeros(n)
    ball_sums(Vu, E, ptr, np.ascontiguousarray(adj, dtype=np.int64), np.ascontiguousarray(beta),
              np.ascontiguousarray(area_e), r, weight == "smooth", dist, taper, T, area)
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


def _boundary_distance(Eb: IndexArray, E: IndexArray, length: FloatArray, n: int,
                       limit: float) -> FloatArray:
    """Edge-graph distance of every vertex to the boundary, ``inf`` beyond ``limit``."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    G = coo_matrix((length, (E[:, 0], E[:, 1])), shape=(n, n)).tocsr()
    src = np.unique(Eb)
    d = dijkstra(G, directed=False, indices=src, min_only=True, limit=limit)
    return np.ascontiguousarray(d, dtype=np.float64)
