r"""Principal curvatures and principal directions (SCOPE S14).

Magnitudes. By default ``k1`` and ``k2`` come from the pointwise mean and
Gaussian curvature, as in the thesis (Def. 3.6.5):

.. math:: k_{1,2} = H \pm \sqrt{\max(H^2 - K,\, 0)},

with ``H`` from :func:`~ddgkit.mean_curvature` (cotan, Voronoi areas) and
``K`` from :func:`~ddgkit.gaussian_curvature` (angle defect, Voronoi areas).
The discriminant is clamped at zero: on a mesh ``H^2 - K`` can come out
slightly negative near umbilics (every point of a sphere), where the
smooth value is exactly 0.

Directions. A per-face shape operator is fitted to the change of the vertex
normals (Max's weights) along the face's edges (Rusinkiewicz 2004): for each edge ``e``
with normal difference ``dn``, ``S e = dn`` restricted to the face plane, a
symmetric 2 x 2 least-squares problem per face. Each face tensor is rotated
into the tangent frame of each of its vertices (the smallest rotation that
takes the face normal to the vertex normal), averaged with the mixed
Voronoi corner areas as weights, and eigen-decomposed per vertex (closed
form, vectorised). With ``method="shape_operator"`` the eigenvalues of that
averaged tensor are returned as ``k1, k2`` as well.

Sign. With outward normals, ``dN = S dx`` gives ``S = I / r`` on a sphere, so
curvatures are positive where the surface is convex, matching ``H > 0`` on a
sphere (STYLE.md section 3).
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import numpy as np

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_mesh, as_option, mesh_function
from ..geometry.areas import corner_areas_unit, vertex_areas_unit
from ..geometry.metric import DEGENERATE_CHOICES, Degenerate, Metric, metric_unchecked, rescale
from ..geometry.normals import face_cross_unit, max_vertex_normals, unit_vectors, zero_area_faces
from .gaussian import _angle_terms
from .jets import jet_curvatures
from .mean import _divide, _integrated_cotan
from .normal_cycle import normal_cycle_curvatures

__all__ = ["principal_curvatures", "PrincipalCurvatures", "PrincipalMethod"]

PrincipalMethod = Literal["mean_gaussian", "shape_operator", "jet", "normal_cycle"]
_METHODS = ("mean_gaussian", "shape_operator", "jet", "normal_cycle")


class PrincipalCurvatures(NamedTuple):
    """Principal curvatures and directions per vertex, as returned by :func:`principal_curvatures`.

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

    Returns
    -------
    PrincipalCurvatures
        A named tuple; unpack it or read the fields.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> k1, k2, dir1, dir2 = principal_curvatures(*ddg.icosphere(radius=2.0, subdivisions=3))
    >>> bool(np.allclose(k1, 0.5, rtol=1e-4) and np.allclose(k2, 0.5, rtol=1e-4))
    True
    """

    k1: FloatArray
    """(n,) maximum principal curvature, pointwise, 1 / length."""
    k2: FloatArray
    """(n,) minimum principal curvature, ``k2 <= k1``."""
    dir1: FloatArray
    """(n, 3) unit tangent direction of ``k1``."""
    dir2: FloatArray
    """(n, 3) unit tangent direction of ``k2``, ``dir2 = N x dir1``."""


def _tangent_frames(N: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Orthonormal (u, v) with u x v = N, for unit rows N (zero rows give zeros)."""
    axis = np.zeros_like(N)
    axis[np.arange(N.shape[0]), np.argmin(np.abs(N), axis=1)] = 1.0
    u = unit_vectors(np.cross(N, axis))
    return u, np.cross(N, u)


def _rotate_into_plane(x: FloatArray, n_from: FloatArray, n_to: FloatArray) -> FloatArray:
    """Apply the smallest rotation taking ``n_from`` to ``n_to`` to ``x`` (x _|_ n_from).

    For a vector ``x`` orthogonal to ``n_from`` that rotation is
    ``x - (x . n_to) (n_from + n_to) / (1 + n_from . n_to)``, which keeps
    ``|x|`` and makes the result orthogonal to ``n_to``.
    """
    c = np.einsum("ij,ij->i", n_from, n_to)
    denom = np.where(c > -1 + 1e-12, 1.0 + c, 1.0)
    return x - (np.einsum("ij,ij->i", x, n_to) / denom)[:, None] * (n_from + n_to)


def _face_shape_operators(
    V: FloatArray, F: IndexArray, Nv: FloatArray, Nf: FloatArray, ok: np.ndarray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Per-face frame (u, v) and symmetric tensor coefficients (a, b, c), least squares."""
    m = F.shape[0]
    P = V[F]
    E = np.roll(P, -2, axis=1) - np.roll(P, -1, axis=1)  # edge opposite corner k
    Nc = Nv[F]
    dN = np.roll(Nc, -2, axis=1) - np.roll(Nc, -1, axis=1)
    u = unit_vectors(E[:, 0])
    v = np.cross(Nf, u)
    # work in units of the face's longest edge so the normal equations are well scaled
    h = np.sqrt(np.max(np.einsum("mkd,mkd->mk", E, E), axis=1))
    h = np.where(h > 0, h, 1.0)
    eu = np.einsum("mkd,md->mk", E, u) / h[:, None]
    ev = np.einsum("mkd,md->mk", E, v) / h[:, None]
    nu = np.einsum("mkd,md->mk", dN, u)
    nv = np.einsum("mkd,md->mk", dN, v)
    # unknowns (a, b, c) of S = [[a, b], [b, c]]:  a eu + b ev = nu ;  b eu + c ev = nv
    # over the three edges; least squares through the 3 x 3 normal equations
    uu = np.einsum("mk,mk->m", eu, eu)
    uv = np.einsum("mk,mk->m", eu, ev)
    vv = np.einsum("mk,mk->m", ev, ev)
    G = np.zeros((m, 3, 3))
    G[:, 0, 0], G[:, 0, 1] = uu, uv
    G[:, 1, 0], G[:, 1, 1], G[:, 1, 2] = uv, uu + vv, uv
    G[:, 2, 1], G[:, 2, 2] = uv, vv
    rhs = np.stack(
        [
            np.einsum("mk,mk->m", eu, nu),
            np.einsum("mk,mk->m", ev, nu) + np.einsum("mk,mk->m", eu, nv),
            np.einsum("mk,mk->m", ev, nv),
        ],
        axis=1,
    )
    # det(G) = (uu vv - uv^2)(uu + vv): zero exactly when the edges do not span
    # the plane; with edges in units of the longest, well-shaped faces give O(1)
    solvable = ok & ((uu * vv - uv * uv) * (uu + vv) > 1e-12)
    coef = np.zeros((m, 3))
    if solvable.any():
        coef[solvable] = np.linalg.solve(G[solvable], rhs[solvable][:, :, None])[:, :, 0]
    coef /= h[:, None]
    return u, v, coef


def _vertex_shape_operators(
    V: FloatArray, F: IndexArray, m: Metric, degenerate: str
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Per-vertex (N, u, v, [e, f, g]) of the area-averaged shape operator."""
    n = V.shape[0]
    Nv = max_vertex_normals(V, F)
    u_p, v_p = _tangent_frames(Nv)
    if F.shape[0] == 0:
        return Nv, u_p, v_p, np.zeros((n, 3))
    C, _, big2 = face_cross_unit(V, F)
    zero = zero_area_faces(C, big2)
    Nf = unit_vectors(C, zero)
    ok = ~zero & m.keep
    fu, fv, (coef) = _face_shape_operators(V, F, Nv, Nf, ok)
    a, b, c = coef[:, 0], coef[:, 1], coef[:, 2]
    # every corner: rotate its vertex frame into the face plane, read off the tensor
    idx = F.ravel()
    rep = np.repeat(np.arange(F.shape[0]), 3)
    nf = Nf[rep]
    npv = Nv[idx]
    up = _rotate_into_plane(u_p[idx], npv, nf)
    vp = _rotate_into_plane(v_p[idx], npv, nf)
    al = np.einsum("ij,ij->i", up, fu[rep])
    be = np.einsum("ij,ij->i", up, fv[rep])
    ga = np.einsum("ij,ij->i", vp, fu[rep])
    de = np.einsum("ij,ij->i", vp, fv[rep])
    A, B, Cc = a[rep], b[rep], c[rep]
    e = A * al * al + 2 * B * al * be + Cc * be * be
    f = A * al * ga + B * (al * de + be * ga) + Cc * be * de
    g = A * ga * ga + 2 * B * ga * de + Cc * de * de
    w = corner_areas_unit(m, "voronoi").ravel()
    w = np.where(ok[rep] & (np.einsum("ij,ij->i", npv, nf) > -1 + 1e-12), w, 0.0)
    wsum = np.bincount(idx, weights=w, minlength=n).astype(np.float64)
    T = np.zeros((n, 3))
    for j, x in enumerate((e, f, g)):  # three tensor entries, not a loop over elements
        T[:, j] = np.bincount(idx, weights=w * x, minlength=n)
    return Nv, u_p, v_p, _divide(T, wsum)


@mesh_function
def principal_curvatures(
    V: ArrayLike,
    F: ArrayLike,
    *,
    method: PrincipalMethod = "mean_gaussian",
    degenerate: Degenerate = "mollify",
) -> PrincipalCurvatures:
    r"""Principal curvatures (pointwise, 1 / length) and principal directions per vertex.

    .. math::

        k_1 = H + \sqrt{\max(H^2 - K, 0)}, \qquad k_2 = H - \sqrt{\max(H^2 - K, 0)},

    so ``k1 >= k2``, ``(k1 + k2) / 2 = H`` and, where the discriminant is not
    clamped, ``k1 k2 = K``. The directions are the eigenvectors of a
    per-vertex shape operator (module docstring).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Consistently oriented triangles (outward for the sign convention).
    method : {"mean_gaussian", "shape_operator", "jet", "normal_cycle"}
        Where ``k1, k2`` come from: the pointwise ``H`` (cotan, Voronoi) and
        ``K`` (angle defect, Voronoi) as above (default), or the eigenvalues
        of the averaged shape operator; the directions of these two are the
        same. ``"jet"`` and ``"normal_cycle"`` return the curvatures *and*
        directions of :func:`~ddgkit.jet_curvatures` (degree 3, 2-rings) and
        :func:`~ddgkit.normal_cycle_curvatures` (default ball) with their
        default parameters: estimators that converge on irregular meshes
        where the first two do not (``ddgkit verify``). Their frames are
        those of their own normals (see there).
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces; such faces have no normal and do not
        contribute to the shape operator.

    Returns
    -------
    PrincipalCurvatures
        ``k1`` (n,) maximum and ``k2`` (n,) minimum principal curvature,
        pointwise, 1 / length, positive where the surface is convex (``1/r``
        both on a sphere of radius ``r``; ``1/r`` and 0 on a cylinder);
        ``dir1`` (n, 3) and ``dir2`` (n, 3) unit tangent vectors of the
        maximum and minimum curvature, orthogonal to the vertex normal ``N``
        of the fit (Max's weights, see Notes), with ``dir1 x dir2 = N``.
        Directions are defined up to sign, and arbitrary (but unit and tangent) where ``k1 == k2``
        (umbilics: every vertex of a sphere). At vertices no face uses all
        four are 0. With ``"mean_gaussian"``, boundary vertices have
        ``K = 0`` (see :func:`~ddgkit.angle_defect`), so there ``k1, k2``
        are ``2H`` and 0 or the reverse.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    DegenerateError
        With ``degenerate="raise"``.
    ParameterError
        On an unknown ``method``.

    See Also
    --------
    mean_curvature, gaussian_curvature

    Notes
    -----
    Accuracy, measured on the torus ``R = 2, r = 0.7`` of
    :func:`ddgkit.torus` with 48 x 24, 96 x 48 and 192 x 96 vertices: the
    largest error of ``k1`` (exact ``1/r``) is 4.5e-3, 1.1e-3, 2.9e-4 and of
    ``k2`` (exact ``cos v / (R + r cos v)``) 4.2e-3, 1.1e-3, 2.7e-4
    (1 / length; second order); with ``"shape_operator"`` 6.1e-3, 1.5e-3,
    3.8e-4 and 1.3e-2, 3.1e-3, 7.8e-4, also second order. ``dir1`` stays
    within 0.13, 0.033, 0.008 degrees of the tube circle. On an icosphere
    ``"shape_operator"`` is exact to rounding and ``"mean_gaussian"`` has
    the error of ``H`` (there ``H^2 < K`` and the clamp gives
    ``k1 = k2 = H``); on a cylinder whose quads are rectangles both are
    exact.

    The fit differentiates vertex normals, so they must be accurate to
    second order *without* bias: area-, angle- and uniformly weighted normals
    make the per-face tensor of an icosphere wrong by 5-13 %, so the fit uses
    the weights of Max (1999), ``(a x b) / (|a|^2 |b|^2)`` per corner, which
    are exact for a star inscribed in a sphere.

    Near umbilics and flat points ``k1 - k2 = 2 sqrt(H^2 - K)`` turns a
    rounding error ``d`` in ``K`` into about ``sqrt(d)`` (3e-7 on a flat
    grid, where ``K`` is 1e-13); ``method="shape_operator"`` has no square
    root and stays at rounding there.

    Thesis: Def. 3.6.5 and Eqs. 3.7-3.8 write
    :math:`\kappa_1 = H - \sqrt{H^2 - K}` and :math:`\kappa_2 = H + \sqrt{\cdot}`,
    i.e. the thesis's :math:`\kappa_1` is the *smaller* one; ddgkit, like
    libigl and geometry-central, calls the larger one ``k1``. The thesis
    also builds them from :math:`H_i/A_i` with :math:`H_i = \tfrac14 \sum l\phi`
    described as Gaussian curvature, and calls ``K_i/A_i`` geodesic
    curvature. **Erratum:** :math:`\tfrac14 \sum l\phi` is the integrated
    *mean* curvature and ``K_i/A_i`` the pointwise *Gaussian* curvature
    (SCOPE errata); ddgkit uses them as such.

    References
    ----------
    .. [1] S. Rusinkiewicz. Estimating curvatures and their derivatives on
           triangle meshes. Proc. 3D Data Processing, Visualization and
           Transmission (3DPVT), 2004.
    .. [2] N. Max. Weights for computing vertex normals from facet normals.
           Journal of Graphics Tools 4(2), 1999.
    .. [3] M. Meyer, M. Desbrun, P. Schroeder, A. H. Barr. Discrete
           differential-geometry operators for triangulated 2-manifolds.
           Visualization and Mathematics III, 2003.

    Examples
    --------
    On a cylinder of radius 0.5 the maximum curvature 1/r = 2 runs around
    the axis and the minimum 0 along it:

    >>> import ddgkit as ddg
    >>> V, F = ddg.cylinder(radius=0.5, height=2.0, n_around=64, n_height=17)
    >>> pc = principal_curvatures(V, F)
    >>> inner = (V[:, 2] > 0.5) & (V[:, 2] < 1.5)
    >>> bool(np.allclose(pc.k1[inner], 2.0) and np.allclose(pc.k2[inner], 0.0, atol=1e-9))
    True
    >>> bool(np.all(np.abs(pc.dir2[inner, 2]) > 0.999))     # dir2 along the axis
    True
    """
    as_option(method, _METHODS, "method")
    as_option(degenerate, DEGENERATE_CHOICES, "degenerate")
    Vv, Ff = as_mesh(V, F)
    if method in ("jet", "normal_cycle"):
        fit = jet_curvatures if method == "jet" else normal_cycle_curvatures
        c = fit(Vv, Ff, degenerate=degenerate)
        return PrincipalCurvatures(c.k1, c.k2, c.dir1, c.dir2)
    n = Vv.shape[0]
    m = metric_unchecked(Vv, Ff, degenerate)
    # the shape operators of the unit-size copy (V / scale, exact): the fit squares edge
    # vectors and the eigenvalues square curvatures, which would over- or underflow at
    # extreme coordinates; the curvatures are scaled back by 1 / scale (exact)
    Vu = Vv if m.scale == 1.0 else Vv / m.scale
    N, u, v, T = _vertex_shape_operators(Vu, Ff, m, degenerate)
    e, f, g = T[:, 0], T[:, 1], T[:, 2]
    half = 0.5 * (e - g)
    rad = np.sqrt(half * half + f * f)
    theta = 0.5 * np.arctan2(f, half)  # angle of the eigenvector of the larger eigenvalue
    d1 = np.cos(theta)[:, None] * u + np.sin(theta)[:, None] * v
    d2 = np.cross(N, d1)
    if method == "shape_operator":
        mid = 0.5 * (e + g)
        k1 = rescale(mid + rad, m.scale, -1, "curvatures")
        k2 = rescale(mid - rad, m.scale, -1, "curvatures")
    else:
        # H and K of the unit-size copy (H^2 and K never under/overflow), then
        # k1, k2 scaled by 1 / scale: exact, a power of two
        A = vertex_areas_unit(m, Ff, n, "voronoi")
        H = _divide(rescale(_integrated_cotan(Vv, Ff, m, degenerate), m.scale, -1), A)
        K = _divide(_angle_terms(m, Ff, n).defect, A)
        root = np.sqrt(np.maximum(H * H - K, 0.0))
        k1 = rescale(H + root, m.scale, -1, "curvatures")
        k2 = rescale(H - root, m.scale, -1, "curvatures")
    used = np.zeros(n, dtype=bool)
    used[Ff.ravel()] = True
    dead = ~used | ~np.any(N != 0, axis=1)
    for arr in (k1, k2, d1, d2):
        arr[dead] = 0.0
    return PrincipalCurvatures(k1, k2, d1, d2)
