r"""The polygon Laplacian and mass of Bunge, Herholz, Kazhdan and Botsch (2020) (SCOPE P5).

Each polygon :math:`f = (x_1, \dots, x_k)` with :math:`k \ge 4` gets a
virtual vertex :math:`x_f = \sum_i w_i x_i` with affine weights
(:math:`\sum_i w_i = 1`) chosen so that the fan of triangles
:math:`(x_i, x_{i+1}, x_f)` has the smallest sum of squared areas. The fans
and the triangles of the mesh form the *refined* triangle mesh; with its
cotan stiffness :math:`W_T` and lumped barycentric mass :math:`M_T`, and the
prolongation :math:`P` (row :math:`i` of the identity for a vertex, the
weights :math:`w` for a virtual vertex),

.. math::

    W = P^\top W_T P, \qquad M = \operatorname{lump}(P^\top M_T P)
      = \operatorname{diag}(P^\top M_T \mathbf 1).

A triangle is its own fan (no virtual vertex is made for it), so on a
triangle mesh :math:`P = I`, :math:`W` *is* :func:`~ddgkit.cotan_laplacian`
and :math:`M` is ``mass_matrix(V, F, kind="barycentric")``.

References
----------
.. [1] A. Bunge, P. Herholz, M. Kazhdan, M. Botsch. Polygon Laplacian made
   simple. Computer Graphics Forum 39(2) (Eurographics 2020), 303-313.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp

from .._typing import FloatArray, IndexArray
from ..errors import MeshError
from ..mesh.polygons import PolygonMesh
from .laplacian import cotan_laplacian
from .mass import mass_matrix

__all__ = [
    "PolygonOperators",
    "virtual_vertex_weights",
    "polygon_operators",
    "polygon_laplacian",
    "polygon_mass",
    "polygon_mean_curvature_normal",
]


def _as_polygon_mesh(P: object) -> PolygonMesh:
    if not isinstance(P, PolygonMesh):
        raise MeshError(f"expected a PolygonMesh (ddgkit.polygon_mesh or read_mesh(..., "
                        f"polygons=True)), got {type(P).__name__}")
    return P


def virtual_vertex_weights(mesh: PolygonMesh) -> FloatArray:
    r"""Affine weights of the squared-area-minimising virtual vertex of each polygon.

    For the polygon :math:`(x_1, \dots, x_k)` with sides
    :math:`d_i = x_{i+1} - x_i`, the squared area of the fan triangle
    :math:`(x_i, x_{i+1}, x)` is :math:`\tfrac14 |x_i \times x_{i+1} + d_i
    \times x|^2`, so the minimiser solves the 3 x 3 system

    .. math::

        \Big(\sum_i |d_i|^2 I - d_i d_i^\top\Big)\, x^* = \sum_i d_i \times (x_i \times x_{i+1})

    (in coordinates centred on the polygon's centroid :math:`\bar x`). The
    weights are the minimum-norm affine weights with
    :math:`\sum_i w_i x_i = x^*`: with :math:`X` the centred corners (rows),
    :math:`w = X (X^\top X)^+ (x^* - \bar x) + \mathbf 1 / k`.

    Parameters
    ----------
    mesh : PolygonMesh
        The polygon mesh.

    Returns
    -------
    w : (c,) numpy.ndarray of float64
        One weight per corner (aligned with ``P.indices``); they sum to 1 over
        each polygon. Triangles get ``1/3`` (their virtual vertex is never
        used).

    Raises
    ------
    MeshError
        If ``mesh`` is not a :class:`PolygonMesh`.

    Notes
    -----
    Batched by corner count (one NumPy pass per distinct ``k``, no loop over
    polygons): O(c) time. For a planar polygon :math:`x^*` lies in its plane
    and :math:`X^\top X` has rank 2 (the pseudo-inverse handles it). A
    degenerate polygon (all sides parallel) gets the centroid.

    Examples
    --------
    A square's virtual vertex is its centre:

    >>> import ddgkit as ddg
    >>> ddg.virtual_vertex_weights(ddg.quad_grid(1, 1)).tolist()
    [0.25, 0.25, 0.25, 0.25]
    """
    P = _as_polygon_mesh(mesh)
    counts = P.counts
    w = np.empty(P.indices.size)
    ks = np.unique(counts)
    for k in ks.tolist():  # one pass per corner count
        sel = np.flatnonzero(counts == k)
        pos = P.offsets[sel][:, None] + np.arange(k)
        if k == 3:
            w[pos] = 1.0 / 3.0
            continue
        X = P.V[P.indices[pos]]  # (g, k, 3)
        X = X - X.mean(axis=1, keepdims=True)
        Xn = np.roll(X, -1, axis=1)
        D = Xn - X
        C = np.cross(X, Xn)
        S = (np.einsum("gkd,gkd->g", D, D)[:, None, None] * np.eye(3)
             - np.einsum("gki,gkj->gij", D, D))
        b = np.cross(D, C).sum(axis=1)
        # S is definite unless every side is parallel (then x* = centroid)
        tr = np.trace(S, axis1=1, axis2=2)
        ok = np.linalg.det(S) > 1e-12 * np.maximum(tr, np.finfo(float).tiny) ** 3
        xs = np.zeros((sel.size, 3))
        if ok.any():
            xs[ok] = np.linalg.solve(S[ok], b[ok][:, :, None])[:, :, 0]
        G = np.einsum("gki,gkj->gij", X, X)
        y = np.einsum("gij,gj->gi", np.linalg.pinv(G, rcond=1e-12, hermitian=True), xs)
        wy = np.einsum("gkd,gd->gk", X, y)
        # X is centred, so the weights of X y sum to 0 but for rounding: remove it
        w[pos] = wy - wy.mean(axis=1, keepdims=True) + 1.0 / k
    return w


class PolygonOperators(NamedTuple):
    """The polygon Laplacian, its mass and the refined triangle mesh they come from.

    Attributes
    ----------
    W : (n, n) scipy.sparse.csr_array
        Stiffness ``P^T W_T P`` (integrated, symmetric positive semi-definite, rows sum to 0).
    mass : (n,) numpy.ndarray
        Lumped mass ``P^T M_T 1`` (areas; they sum to the refined mesh's area).
    prolongation : (n + q, n) scipy.sparse.csr_array
        ``P``: identity rows, then the weights of the ``q`` virtual vertices.
    V_refined : (n + q, 3) numpy.ndarray
        The vertices, then the virtual vertices.
    F_refined : (t, 3) numpy.ndarray of int64
        The triangles of the mesh, then the fans ``(x_i, x_{i+1}, x_f)``.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> ops = ddg.polygon_operators(ddg.quad_grid(2, 2))
    >>> ops.prolongation.shape, ops.F_refined.shape
    ((13, 9), (16, 3))
    """

    W: sp.csr_array
    mass: FloatArray
    prolongation: sp.csr_array
    V_refined: FloatArray
    F_refined: IndexArray


def _refine(P: PolygonMesh) -> tuple[np.ndarray, np.ndarray, sp.csr_array]:
    n = P.n_vertices
    counts = P.counts
    big = counts > 3
    if not big.any():
        return P.V, P.triangles(), sp.csr_array(sp.eye_array(n, format="csr"))
    w = virtual_vertex_weights(P)
    poly = np.flatnonzero(big)
    q = poly.size
    vid = np.full(P.n_faces, -1, dtype=np.int64)
    vid[poly] = n + np.arange(q)
    corner = np.flatnonzero(big[P.owner])  # corners of the polygons with a virtual vertex
    own = P.owner[corner]
    Xf = np.stack([np.bincount(vid[own] - n, weights=w[corner] * P.V[P.indices[corner], d],
                               minlength=q) for d in range(3)], axis=1)
    V_ext = np.concatenate([P.V, Xf])
    fans = np.stack([P.indices[corner], P.indices[P.next_corner[corner]], vid[own]], axis=1)
    F_ext = np.concatenate([P.triangles(), fans])
    rows = np.concatenate([np.arange(n), vid[own]])
    cols = np.concatenate([np.arange(n), P.indices[corner]])
    vals = np.concatenate([np.ones(n), w[corner]])
    Pm = sp.csr_array(sp.coo_array((vals, (rows, cols)), shape=(n + q, n)).tocsr())
    return V_ext, F_ext, Pm


def polygon_operators(mesh: PolygonMesh) -> PolygonOperators:
    r"""Polygon Laplacian ``W``, lumped mass, prolongation and refined mesh (Bunge et al. 2020).

    .. math::

        W = P^\top W_T P, \qquad
        M = \operatorname{lump}(P^\top M_T P) = \operatorname{diag}(P^\top M_T \mathbf 1),

    with :math:`W_T` = :func:`~ddgkit.cotan_laplacian` and :math:`M_T` the
    lumped barycentric mass of the refined triangle mesh (the lumped mass of
    :math:`P^\top M_T P` is the same for the consistent :math:`M_T`, since
    both have the row sums :math:`A_t / 3` and :math:`P \mathbf 1 = \mathbf 1`).

    Parameters
    ----------
    mesh : PolygonMesh
        The polygon mesh.

    Returns
    -------
    PolygonOperators
        ``(W, mass, prolongation, V_refined, F_refined)``.

    Raises
    ------
    MeshError
        If ``mesh`` is not a :class:`PolygonMesh`.

    See Also
    --------
    polygon_laplacian, polygon_mass, virtual_vertex_weights

    Notes
    -----
    Sign: ``W`` is positive semi-definite, ``(W u)_i`` approximates
    :math:`-\int_{C_i} \Delta u`, and the pointwise Laplacian is
    :math:`-M^{-1} W`, as for the cotan Laplacian. On a triangle mesh
    ``W == cotan_laplacian(V, F)`` and ``mass == mass_matrix(V, F,
    kind="barycentric").diagonal()``. Mixed meshes: the triangles enter
    unchanged, polygons through their fans. Degenerate (zero-area) fan
    triangles are mollified as in :func:`~ddgkit.cotan_laplacian`.
    O(c) assembly plus two sparse products.

    Examples
    --------
    >>> import numpy as np, ddgkit as ddg
    >>> ops = ddg.polygon_operators(ddg.quad_cube(2))
    >>> round(float(ops.mass.sum()), 12)
    24.0
    >>> bool(abs(ops.W @ np.ones(26)).max() < 1e-12)
    True
    """
    P = _as_polygon_mesh(mesh)
    V_ext, F_ext, Pm = _refine(P)
    WT = cotan_laplacian(V_ext, F_ext)
    aT = mass_matrix(V_ext, F_ext, kind="barycentric").diagonal()
    if Pm.shape[0] == P.n_vertices:  # only triangles: P is the identity
        return PolygonOperators(WT, aT, Pm, V_ext, F_ext)
    W = sp.csr_array(Pm.T @ (WT @ Pm))
    W = sp.csr_array((W + W.T) * 0.5)  # exact symmetry, removes the products' rounding
    W.sum_duplicates()
    return PolygonOperators(W, Pm.T @ aT, Pm, V_ext, F_ext)


def polygon_laplacian(mesh: PolygonMesh) -> sp.csr_array:
    r"""The polygon Laplacian stiffness ``W = P^T W_T P`` (integrated, PSD).

    See :func:`polygon_operators` for the construction and conventions.

    Parameters
    ----------
    mesh : PolygonMesh
        The polygon mesh.

    Returns
    -------
    W : (n, n) scipy.sparse.csr_array of float64
        Symmetric positive semi-definite, rows summing to zero; equal to
        :func:`~ddgkit.cotan_laplacian` on a triangle mesh.

    Raises
    ------
    MeshError
        If ``mesh`` is not a :class:`PolygonMesh`.

    Examples
    --------
    >>> import numpy as np, ddgkit as ddg
    >>> P = ddg.quad_grid(3, 3)
    >>> W = ddg.polygon_laplacian(P)
    >>> bool(abs((W @ P.V[:, 0])[5]) < 1e-12)  # linear precision at an interior vertex
    True
    """
    return polygon_operators(mesh).W


def polygon_mass(mesh: PolygonMesh) -> sp.csr_array:
    r"""The lumped polygon mass ``diag(P^T M_T 1)`` (areas, integrated).

    See :func:`polygon_operators`; on a triangle mesh it equals
    ``mass_matrix(V, F, kind="barycentric")``.

    Parameters
    ----------
    mesh : PolygonMesh
        The polygon mesh.

    Returns
    -------
    M : (n, n) scipy.sparse.csr_array of float64
        Diagonal, its entries sum to the area of the refined mesh.

    Raises
    ------
    MeshError
        If ``mesh`` is not a :class:`PolygonMesh`.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> round(float(ddg.polygon_mass(ddg.quad_grid(2, 2)).sum()), 12)
    1.0
    """
    m = polygon_operators(mesh).mass
    return sp.csr_array(sp.diags_array(m, format="csr"))


def polygon_mean_curvature_normal(mesh: PolygonMesh) -> FloatArray:
    r"""Mean curvature normal ``H n = M^{-1} W x / 2`` of a polygon mesh (pointwise).

    With ddgkit's signs (``W`` positive semi-definite, ``H = (k1 + k2)/2``
    positive on a sphere with the outward normal), :math:`W x \approx
    -\int \Delta x = \int 2 H n`, so the vector points outward on a convex
    surface with length :math:`|H|`.

    Parameters
    ----------
    mesh : PolygonMesh
        The polygon mesh.

    Returns
    -------
    Hn : (n, 3) numpy.ndarray of float64
        Pointwise (1 / length). Unreferenced vertices (mass 0) get 0.

    Raises
    ------
    MeshError
        If ``mesh`` is not a :class:`PolygonMesh`.

    See Also
    --------
    polygon_operators, ddgkit.mean_curvature_normal

    Notes
    -----
    O(c) plus the assembly of :func:`polygon_operators`. On boundary
    vertices the result includes the boundary term (as for the cotan
    operator) and is not a curvature.

    Examples
    --------
    >>> import numpy as np, ddgkit as ddg
    >>> P = ddg.quad_sphere(2.0, 16)
    >>> H = np.linalg.norm(ddg.polygon_mean_curvature_normal(P), axis=1)
    >>> bool(abs(H.mean() - 0.5) < 0.01)
    True
    """
    P = _as_polygon_mesh(mesh)
    ops = polygon_operators(P)
    WX = np.asarray(ops.W @ P.V)
    m = ops.mass
    out = np.zeros_like(WX)
    pos = m > 0
    out[pos] = WX[pos] / (2 * m[pos, None])
    return out
