r"""Osculating jets: curvature from a local polynomial height fit (SCOPE K1).

Cazals and Pouget (2005): at every vertex ``p`` with unit normal estimate
``N`` (area-weighted, :func:`~ddgkit.vertex_normals`) and a tangent frame
``(u, v)``, the neighbours ``q`` of ``p`` (its ``k``-ring) are written in
local coordinates ``x = (q - p) . u``, ``y = (q - p) . v``,
``z = (q - p) . N`` and a degree-``d`` height function

.. math:: z \approx J(x, y) = \sum_{i + j \le d} a_{ij} \, x^i y^j

is fitted by least squares (the constant term included; ``d`` in 2..4).
The curvatures are those of the graph of ``J`` at ``(0, 0)``: with
``f_x = a_{10}``, ``f_y = a_{01}``, ``f_{xx} = 2 a_{20}``, ``f_{xy} = a_{11}``,
``f_{yy} = 2 a_{02}`` and ``W = \sqrt{1 + f_x^2 + f_y^2}``, the first and second
fundamental forms are

.. math::

    I = \begin{pmatrix} 1 + f_x^2 & f_x f_y \\ f_x f_y & 1 + f_y^2 \end{pmatrix},
    \qquad
    II = \frac{1}{W} \begin{pmatrix} f_{xx} & f_{xy} \\ f_{xy} & f_{yy} \end{pmatrix},

and the Weingarten map is ``S = -I^{-1} II`` (the minus sign makes curvature
positive where the surface bends away from ``N``, i.e. ``1/r`` on a sphere
with outward normals, as :func:`~ddgkit.mean_curvature`). Because the full
first fundamental form is used, a tilted normal estimate only changes the
coefficients ``a_{10}, a_{01}``, not the curvatures.

Convergence: for a smooth surface sampled with spacing ``h`` and a
neighbourhood of ``O(h)`` size, the degree-``d`` fit recovers second
derivatives with error ``O(h^{d-1})`` (Cazals and Pouget, Thm. 4), so degree 2 is
first order and degrees 3 and 4 are at least second order, on irregular meshes too.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._frame import pow2_scale
from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_count, as_mesh, as_option, as_positive, mesh_function
from ..errors import ParameterError
from ..geometry.metric import DEGENERATE_CHOICES, Degenerate, rescale
from ..geometry.normals import unit_vectors, vertex_normals_unchecked
from ..mesh.edges import edge_topology_unchecked

__all__ = ["jet_curvatures", "CurvatureEstimate"]

#: the relative size below which a Cholesky pivot of the fit's normal equations (a
#: diagonal entry of the Vandermonde matrix's R factor) counts as zero: the normal
#: equations resolve pivots to about 1e-8 of the largest, and a fit this ill-conditioned
#: (condition number above 1e6) would not be worth having
_RANK_RTOL = 1e-6


class CurvatureEstimate(NamedTuple):
    """Pointwise curvatures and principal directions per vertex.

    Returned by :func:`jet_curvatures` and :func:`normal_cycle_curvatures`.

    Parameters
    ----------
    k1 : (n,) numpy.ndarray of float64
        Maximum principal curvature, pointwise, 1 / length.
    k2 : (n,) numpy.ndarray of float64
        Minimum principal curvature, ``k2 <= k1``.
    dir1 : (n, 3) numpy.ndarray of float64
        Unit tangent direction of ``k1``.
    dir2 : (n, 3) numpy.ndarray of float64
        Unit tangent direction of ``k2``.
    mean : (n,) numpy.ndarray of float64
        Mean curvature ``(k1 + k2) / 2``, pointwise, 1 / length.
    gaussian : (n,) numpy.ndarray of float64
        Gaussian curvature ``k1 k2``, pointwise, 1 / length**2.

    Returns
    -------
    CurvatureEstimate
        A named tuple; unpack it or read the fields.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> c = jet_curvatures(*ddg.icosphere(radius=2.0, subdivisions=3), degree=4)
    >>> bool(np.allclose(c.mean, 0.5, rtol=5e-3) and np.allclose(c.gaussian, 0.25, rtol=1e-2))
    True
    """

    k1: FloatArray
    """(n,) maximum principal curvature, pointwise, 1 / length."""
    k2: FloatArray
    """(n,) minimum principal curvature, ``k2 <= k1``."""
    dir1: FloatArray
    """(n, 3) unit tangent direction of ``k1``."""
    dir2: FloatArray
    """(n, 3) unit tangent direction of ``k2``."""
    mean: FloatArray
    """(n,) mean curvature ``(k1 + k2) / 2``, 1 / length."""
    gaussian: FloatArray
    """(n,) Gaussian curvature ``k1 k2``, 1 / length**2."""


def tangent_frames(N: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Orthonormal ``(u, v)`` with ``u x v = N`` for unit rows ``N`` (zero rows give zeros).

    Parameters
    ----------
    N : (n, 3) numpy.ndarray of float64
        Unit normals (or zero rows).

    Returns
    -------
    u, v : (n, 3) numpy.ndarray of float64
        Tangent frames, O(n).
    """
    axis = np.zeros_like(N)
    axis[np.arange(N.shape[0]), np.argmin(np.abs(N), axis=1)] = 1.0
    u = unit_vectors(np.cross(N, axis))
    return u, np.cross(N, u)


def symmetric_eigen_2x2(
    e: FloatArray, f: FloatArray, g: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Eigenvalues ``lam1 >= lam2`` and the angle of ``lam1``'s eigenvector of [[e, f], [f, g]].

    Parameters
    ----------
    e, f, g : (n,) numpy.ndarray of float64
        Entries of symmetric 2 x 2 matrices.

    Returns
    -------
    lam1, lam2, theta : (n,) numpy.ndarray of float64
        Closed form, vectorised, O(n); ``(cos theta, sin theta)`` is the
        eigenvector of ``lam1``.
    """
    half = 0.5 * (e - g)
    rad = np.hypot(half, f)
    mid = 0.5 * (e + g)
    return mid + rad, mid - rad, 0.5 * np.arctan2(f, half)


def _needed(d: int) -> int:
    """Neighbourhood size asked for a degree-d fit: 1.5 times its number of unknowns."""
    return -(-3 * ((d + 1) * (d + 2) // 2) // 2)


def default_rings(degree: int) -> int:
    """The default neighbourhood of :func:`jet_curvatures`: 2 rings up to degree 3, else 3.

    Parameters
    ----------
    degree : int
        Degree of the jet (2, 3 or 4).

    Returns
    -------
    int
        Number of rings. A regular interior vertex has 19 points in its
        2-ring and 37 in its 3-ring, against 6, 10 and 15 unknowns.
    """
    return 2 if degree <= 3 else 3


def _fit(
    V: FloatArray,
    N: FloatArray,
    u: FloatArray,
    v: FloatArray,
    verts: IndexArray,
    nb: tuple[IndexArray, IndexArray],
    rows: IndexArray,
    d: int,
) -> tuple[FloatArray, np.ndarray]:
    """Jet coefficients (a10, a01, a20, a11, a02) of ``verts``, and which fits were of full rank.

    Vertex ``verts[t]`` uses row ``rows[t]`` of the CSR neighbourhoods ``nb``; one
    compiled pass over the vertices (normal equations and a Cholesky factorisation per
    vertex, see :mod:`ddgkit._kernels.jets`).
    """
    from .._kernels.jets import jet_fit

    out = np.zeros((verts.size, 5))
    ok = np.zeros(verts.size, dtype=bool)
    jet_fit(V, N, u, v, nb[0], nb[1], np.ascontiguousarray(rows, dtype=np.int64),
            np.ascontiguousarray(verts, dtype=np.int64), d, _RANK_RTOL, out, ok)
    return out, ok


def _weingarten(
    a: FloatArray, N: FloatArray, u: FloatArray, v: FloatArray
) -> CurvatureEstimate:
    """Curvatures and 3D directions of the graph ``z = J(x, y)`` at the origin."""
    fx, fy = a[:, 0], a[:, 1]
    fxx, fxy, fyy = 2 * a[:, 2], a[:, 3], 2 * a[:, 4]
    W = np.sqrt(1 + fx * fx + fy * fy)
    E, Fm, G = 1 + fx * fx, fx * fy, 1 + fy * fy
    # I = R^T R (Cholesky); T = J R^-1 is an orthonormal basis of the jet's tangent plane
    r11 = np.sqrt(E)
    r12 = Fm / r11
    r22 = np.sqrt(G - r12 * r12)
    # S' = -R^-T II R^-1 (symmetric, similar to -I^-1 II)
    L, M, Nn = -fxx / W, -fxy / W, -fyy / W
    i11, i12, i22 = 1 / r11, -r12 / (r11 * r22), 1 / r22  # R^-1 = [[i11, i12], [0, i22]]
    e = i11 * i11 * L
    f = i11 * (i12 * L + i22 * M)
    g = i12 * i12 * L + 2 * i12 * i22 * M + i22 * i22 * Nn
    k1, k2, theta = symmetric_eigen_2x2(e, f, g)
    Jx = u + fx[:, None] * N
    Jy = v + fy[:, None] * N
    t1 = Jx * i11[:, None]
    t2 = Jx * i12[:, None] + Jy * i22[:, None]
    d1 = np.cos(theta)[:, None] * t1 + np.sin(theta)[:, None] * t2
    d2 = np.cross(np.cross(t1, t2), d1)
    return CurvatureEstimate(k1, k2, d1, d2, 0.5 * (e + g), e * g - f * f)


def _adjacency(F: IndexArray, n: int) -> tuple[IndexArray, IndexArray]:
    """Vertex adjacency (CSR pointer and neighbour arrays, no self loops)."""
    E = edge_topology_unchecked(F, n).E
    ends = E.ravel()
    other = E[:, ::-1].ravel()
    order = np.argsort(ends, kind="stable")
    ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(ends, minlength=n), out=ptr[1:])
    return ptr, np.ascontiguousarray(other[order], dtype=np.int64)


@mesh_function
def jet_curvatures(
    V: ArrayLike,
    F: ArrayLike,
    *,
    degree: int = 3,
    rings: int | None = None,
    radius: float | None = None,
    degenerate: Degenerate = "mollify",
) -> CurvatureEstimate:
    r"""Curvatures from osculating jets (Cazals and Pouget 2005), pointwise, per vertex.

    At every vertex a degree-``degree`` height function is fitted by least
    squares to the vertex's ``rings``-ring in the frame of the area-weighted
    vertex normal; ``k1, k2`` and the principal directions are the
    eigenvalues and eigenvectors of the jet's Weingarten map
    :math:`S = -I^{-1} II` at the vertex (module docstring for the formulas).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Consistently oriented triangles (outward for the sign convention).
    degree : int
        Degree of the jet, 2, 3 (default) or 4. Degree 2 is first order,
        3 and 4 second order or better.
    rings : int, optional
        Neighbourhood: the ``rings``-ring of the vertex (the vertices at most
        ``rings`` edges away, the vertex included). Default 2 for degree 2 and
        3, 3 for degree 4 (:func:`default_rings`): the k-ring's radius is
        ``k`` local edge lengths, so the neighbourhood shrinks with the mesh.
    radius : float, optional
        Neighbourhood by distance instead of rings (not with ``rings``): the
        vertices within Euclidean distance ``radius`` of the vertex that are
        reached from it along edges without leaving that ball (the geodesic
        disc of that radius, to second order, where the radius is below the
        surface's reach; a nearby sheet of the surface that is not connected
        inside the ball is not taken, unlike a plain ball query). A fixed
        radius fixes the fit's truncation error (``O(radius**(degree - 1))``):
        it does not shrink with the mesh; a multiple of the edge length does.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces (they give the vertex normal nothing).

    Returns
    -------
    CurvatureEstimate
        ``k1 >= k2`` (n,), ``dir1``, ``dir2`` (n, 3), ``mean`` (n,) and
        ``gaussian`` (n,), all pointwise (1 / length, 1 / length**2).
        Positive where the surface is convex with respect to the outward
        normal: ``1/r`` (``H``) and ``1/r**2`` (``K``) on a sphere,
        ``1/r`` and 0 on a cylinder. ``dir1``, ``dir2`` are unit vectors in
        the tangent plane of the jet at the vertex (within the normal
        estimate's error of the vertex-normal plane), ``dir1 x dir2`` its
        normal, on the side of ``N``. Directions are defined up to sign.

        Fallback, never NaN: a vertex whose neighbourhood has fewer than
        ``1.5`` times as many points as the jet has unknowns (9, 15, 23 for
        degrees 2, 3, 4; at boundary corners and on small components) takes
        up to two more rings (with ``radius``: a ball 1.5 and 2.25 times as
        large); if that is not enough, or the fit is rank
        deficient (neighbours on a line), the degree is lowered step by step
        to 2. A vertex where even a degree-2 fit is impossible (fewer than
        6 points in reach, or all on a line), a vertex no face uses and one
        with a zero normal get 0 curvatures and the (arbitrary) tangent frame
        of the normal as directions (zero vectors where there is no normal).

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed, or a curvature is beyond the float64
        range (coordinates near 1e-300: ``K`` near 1e600).
    DegenerateError
        With ``degenerate="raise"``, naming a zero-area face.
    ParameterError
        If ``degree`` is not 2, 3 or 4, ``rings`` is below 1, ``radius`` is
        not positive and finite, or both are given.

    See Also
    --------
    principal_curvatures : ``method="jet"`` returns this estimate.
    normal_cycle_curvatures : The other convergent estimator (K2).

    Notes
    -----
    Cost O(n (b c^2 + c^3)) for ``b`` points per neighbourhood and ``c``
    unknowns: a compiled breadth-first walk gathers the k-rings, and one
    compiled pass solves the small least-squares problems (normal equations,
    Cholesky with a pivot test for rank deficiency). Coordinates are divided by
    the neighbourhood's radius before the fit, so the normal equations of a
    well-spread neighbourhood are well conditioned.

    Unlike the cotan estimators, jets converge pointwise on irregular
    meshes (``ddgkit verify``, quantities ``*_jet`` and ``*_jet4``). Measured
    largest error of ``k1, k2`` on jittered unit spheres (vertices moved by up
    to 30 % of the edge length), icosphere subdivisions 3 to 6: degree 3
    3.6e-2, 9.3e-3, 2.4e-3, 6.4e-4 (second order), degree 4 6.7e-3, 4.5e-4,
    3.3e-5, 1.9e-6 (fourth order); on the jittered ellipsoid and cylinder
    of ``ddgkit verify`` also second order (degree 3) and third to fourth
    (degree 4), where the cotan estimators level off at 3-5 %. Degree 2 is
    first order in general (second on these symmetric stencils).

    References
    ----------
    .. [1] F. Cazals, M. Pouget. Estimating differential quantities using
           polynomial fitting of osculating jets. Computer Aided Geometric
           Design 22(2), 2005.

    Examples
    --------
    On a cylinder of radius 0.5, ``k1 = 2`` around the axis and ``k2 = 0``
    along it (degree 4: error 5e-4 here; the default degree 3 is 1e-2):

    >>> import ddgkit as ddg
    >>> V, F = ddg.cylinder(radius=0.5, height=2.0, n_around=64, n_height=33)
    >>> c = jet_curvatures(V, F, degree=4)
    >>> inner = (V[:, 2] > 0.5) & (V[:, 2] < 1.5)
    >>> bool(np.allclose(c.k1[inner], 2.0, rtol=1e-3) and np.allclose(c.k2[inner], 0, atol=1e-3))
    True
    >>> bool(np.all(np.abs(c.dir2[inner, 2]) > 0.999))     # dir2 along the axis
    True
    """
    d0 = as_count(degree, "degree")
    if d0 not in (2, 3, 4):
        raise ParameterError(f"`degree` must be 2, 3 or 4, got {d0}", parameter="degree")
    if rings is not None and radius is not None:
        raise ParameterError("give `rings` or `radius`, not both", parameter="radius")
    k0 = default_rings(d0) if rings is None else as_count(rings, "rings", minimum=1)
    r0 = None if radius is None else as_positive(radius, "radius")
    as_option(degenerate, DEGENERATE_CHOICES, "degenerate")
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    N = vertex_normals_unchecked(Vv, Ff, "area", degenerate)
    u, v = tangent_frames(N)
    coef = np.zeros((n, 5))
    live = np.any(N != 0, axis=1)
    if n == 0 or Ff.shape[0] == 0 or not live.any():
        z = np.zeros(n)
        return CurvatureEstimate(z, z.copy(), u, v, z.copy(), z.copy())
    from .._kernels.jets import ball_rings, k_rings

    aptr, adj = _adjacency(Ff, n)
    # fitted in a copy scaled by an exact power of two to unit size (no over- or underflow
    # in the powers of the coordinates); curvatures scaled back by 1 / sc at the end
    sc = pow2_scale(float(np.abs(Vv).max()))
    Vs = Vv / sc if sc != 1.0 else Vv
    pending = np.flatnonzero(live)
    for d in range(d0, 1, -1):
        grow_below = _needed(d)  # take up to two more rings while the ring is smaller
        fit_from = grow_below if d > 2 else 6  # and fit at this degree from this size on
        todo = pending
        failed = []
        for k in range(k0, k0 + 3):
            if todo.size == 0:
                break
            if r0 is None:
                nb = k_rings(aptr, adj, todo, k)
            else:  # the ball in the scaled copy: radius / sc, 1.5 times larger per retry
                nb = ball_rings(Vs, aptr, adj, todo,
                                np.full(todo.size, (r0 / sc) * 1.5 ** (k - k0)))
            size = np.diff(nb[0])
            now = (size >= fit_from) & ((size >= grow_below) | (k == k0 + 2))
            rows = np.flatnonzero(now)
            if rows.size:
                a, ok = _fit(Vs, N, u, v, todo[rows], nb, rows, d)
                coef[todo[rows[ok]]] = a[ok]
                failed.append(todo[rows[~ok]])
            if k == k0 + 2:
                failed.append(todo[~now])
            todo = todo[~now]
        pending = np.sort(np.concatenate(failed)) if failed else todo
    k1, k2, d1, d2, H, K = _weingarten(coef, N, u, v)
    dead = ~live
    dead[pending] = True
    if dead.any():
        for arr in (k1, k2, H, K):
            arr[dead] = 0.0
        d1[dead] = u[dead]
        d2[dead] = v[dead]
    if sc != 1.0:  # the first-order coefficients are dimensionless, a_20.. scale as 1/sc
        k1, k2, H = (rescale(x, sc, -1, "curvatures") for x in (k1, k2, H))
        K = rescale(K, sc, -2, "curvatures")
    return CurvatureEstimate(k1, k2, d1, d2, H, K)
