r"""The finite-element route to the Laplacian: hat-function gradients (SCOPE S15).

On a triangle mesh the piecewise-linear "hat" function :math:`\phi_i` is 1 at
vertex ``i``, 0 at every other vertex and linear on each face. Its gradient
is constant on a face ``f = (i, j, k)``:

.. math::

    \nabla\phi_i \big|_f = \frac{N_f \times (p_k - p_j)}{2 A_f},

a vector in the plane of the face, perpendicular to the side opposite ``i``
and pointing towards ``i``, of length ``1 / h_i`` (``h_i`` the height of the
triangle over that side). Three sparse operators are built from it:

``gradient_operator`` ``G`` (3m, n)
    ``(G @ u).reshape(m, 3)[f]`` is the (pointwise, constant per face)
    gradient of the piecewise-linear interpolant of ``u`` on face ``f``.
    Rows are *face-major*: row ``3 f + d`` holds component ``d`` (x, y, z)
    on face ``f``.
``divergence_operator`` ``D`` (n, 3m)
    The *integrated* divergence of a per-face vector field ``X``:
    ``(D @ X.ravel())[i]`` is :math:`\int_M \phi_i \,\nabla\!\cdot X\,dA
    = -\sum_f A_f\, \nabla\phi_i|_f \cdot X_f` (the boundary term dropped),
    i.e. ``D = -G^T T`` with ``T = diag(A_f)`` repeated over the three
    components. This is the divergence of Crane, Weischedel and Wardetzky's
    heat method, ``(D X)_i = \tfrac12 \sum_f \cot\theta_1 (e_1 \cdot X_f) +
    \cot\theta_2 (e_2 \cdot X_f)``.
``fem_stiffness_matrix`` ``W`` (n, n)
    :math:`W_{ij} = \int_M \nabla\phi_i \cdot \nabla\phi_j \, dA`, assembled
    from the per-face gradients. It equals ``G.T @ T @ G == -D @ G`` and the
    cotangent matrix :func:`ddgkit.cotan_laplacian` (to rounding).

Signs, in one line: ``W = G^T T G = -D G`` is positive semi-definite, and the
Poisson problem :math:`\Delta\phi = \nabla\cdot X` of the heat method reads
``W @ phi = -D @ X``.

Intrinsic twins (edge lengths only, no positions): every face is laid out in
its own plane, corner 0 at the origin, corner 1 on the positive x axis and
corner 2 above it, and the gradients are 2-vectors in that layout
(:func:`hat_gradients_intrinsic`). :func:`gradient_operator_intrinsic` is
``(2m, n)`` and :func:`divergence_operator_intrinsic` ``(n, 2m)``; a field's
norm per face and the divergence of a gradient do not depend on the frame, so
they equal those of the extrinsic operators on the same mesh. Cost: O(m) to
build each operator, O(m) per product.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .._frame import pow2_scale
from .._typing import ArrayLike, BoolArray, FloatArray, IndexArray
from .._validate import as_count, as_lengths, as_mesh, as_option, mesh_function
from ..errors import DegenerateError, MeshError
from ..geometry.metric import (
    DEGENERATE_CHOICES,
    NEXT,
    PREV,
    Degenerate,
    degenerate_mask,
    metric_intrinsic_unchecked,
    raise_side_overflow,
    unit_scale_norms,
)
from .laplacian import _assemble_symmetric

__all__ = [
    "gradient_operator",
    "divergence_operator",
    "fem_stiffness_matrix",
    "hat_gradients_intrinsic",
    "gradient_operator_intrinsic",
    "divergence_operator_intrinsic",
]


def _hat_gradients(
    V: FloatArray, F: IndexArray, degenerate: str
) -> tuple[FloatArray, FloatArray, float]:
    """Hat gradients, coordinate-major (3 coords, m, 3 corners), face areas (m,), scale.

    Computed in a frame scaled by an exact power of two ``s`` (so 1e-300 and
    1e300 coordinates neither underflow nor overflow): physical gradient =
    ``G / s``, physical area = ``A * s**2``. Faces with zero area under
    ``degenerate="mollify"`` or ``"drop"`` get zero gradients and zero area.
    """
    as_option(degenerate, DEGENERATE_CHOICES, "degenerate")
    m = F.shape[0]
    if m == 0:
        return np.zeros((3, 0, 3)), np.zeros(0), 1.0
    # sides, coordinate-major: D[:, f, k] = p[k+2] - p[k+1] (counter-clockwise, opposite k)
    X = np.take(np.ascontiguousarray(V.T), F, axis=1)
    D = np.zeros_like(X)
    with np.errstate(over="ignore"):  # a difference beyond float64: MeshError below
        np.subtract(X[:, :, 2], X[:, :, 1], out=D[:, :, 0])
        np.subtract(X[:, :, 0], X[:, :, 2], out=D[:, :, 1])
        np.subtract(X[:, :, 1], X[:, :, 0], out=D[:, :, 2])
    if not np.isfinite(D).all():
        raise_side_overflow(V, F)
    lengths, s = unit_scale_norms(D)  # scales D in place
    # 2 A N = (p1 - p0) x (p2 - p0) = D[:, :, 2] x (-D[:, :, 1])
    a, b = D[:, :, 2], D[:, :, 1]
    n2 = np.stack([a[2] * b[1] - a[1] * b[2], a[0] * b[2] - a[2] * b[0], a[1] * b[0] - a[0] * b[1]])
    nn = n2[0] * n2[0] + n2[1] * n2[1] + n2[2] * n2[2]  # (2A)^2
    bad: BoolArray = degenerate_mask(lengths) | (nn <= 0)
    if bad.any() and degenerate == "raise":
        f = int(np.flatnonzero(bad)[0])
        raise DegenerateError(
            f"face {f} {F[f].tolist()} has zero area; its hat-function gradients are "
            "undefined. Use degenerate='mollify' (the default) or 'drop'",
            face=f,
        )
    inv = np.divide(1.0, nn, out=np.zeros_like(nn), where=~bad)
    # grad phi_k = (2A N) x e_k / (2A)^2 = N x e_k / (2A)
    nx, ny, nz = (n2[d][:, None] * inv[:, None] for d in range(3))
    G = np.stack([ny * D[2] - nz * D[1], nz * D[0] - nx * D[2], nx * D[1] - ny * D[0]])
    area = 0.5 * np.sqrt(nn)
    area[bad] = 0.0
    return G, area, s


def _gradient_matrix(G: FloatArray, F: IndexArray, n: int) -> sp.csr_array:
    """(d m, n) CSR from coordinate-major per-corner vectors ``G`` (d, m, 3); row d f + c."""
    m = F.shape[0]
    d = G.shape[0]
    # within a row the columns F[f, 0..2] are sorted (duplicates, from a repeated
    # vertex, are summed)
    order = np.argsort(F, axis=1, kind="stable")
    cols = np.take_along_axis(F, order, axis=1)
    vals = np.take_along_axis(G, order[None], axis=2)  # (d, m, 3)
    indices = np.repeat(cols[:, None, :], d, axis=1).ravel()  # [f, c, k]
    data = np.transpose(vals, (1, 0, 2)).ravel()
    indptr = np.arange(0, 3 * d * m + 1, 3, dtype=np.int64)
    out = sp.csr_array((data, indices, indptr), shape=(d * m, n))
    if m and (cols[:, 1:] == cols[:, :-1]).any():
        out.sum_duplicates()
    return out


@mesh_function
def gradient_operator(
    V: ArrayLike, F: ArrayLike, *, degenerate: Degenerate = "mollify"
) -> sp.csr_array:
    r"""Face gradient operator ``G`` of piecewise-linear functions (pointwise).

    .. math::

        (\nabla u)_f = \sum_{i \in f} u_i \, \nabla\phi_i\big|_f, \qquad
        \nabla\phi_i\big|_f = \frac{N_f \times e_i}{2 A_f},

    with :math:`e_i` the side opposite corner ``i`` directed counter-clockwise
    (from corner ``i+1`` to corner ``i+2``) and :math:`N_f` the unit normal of
    the face's orientation.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces, whose gradients are undefined. ``"raise"``
        names the first one; ``"drop"`` and ``"mollify"`` give them zero rows
        (intrinsic mollification changes lengths, not positions, so it has
        no extrinsic gradient; a mesh with no zero-area face is unaffected).

    Returns
    -------
    G : (3m, n) scipy.sparse.csr_array of float64
        Face-major: ``(G @ u).reshape(m, 3)`` is the per-face gradient, a
        pointwise quantity in units of ``u`` per unit length, tangent to the
        face. Each block of three rows sums to zero over the columns
        (constants have zero gradient).

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed (names the face or vertex).
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.
    ParameterError
        On an unknown ``degenerate``.

    See Also
    --------
    divergence_operator : ``D = -G^T T``.
    fem_stiffness_matrix : ``G^T T G``, the cotan matrix.

    Notes
    -----
    Linear functions are reproduced exactly: on any mesh, the gradient of
    ``u = V @ a`` is the projection of ``a`` onto each face's plane.

    References
    ----------
    .. [1] K. Crane, C. Weischedel, M. Wardetzky. The heat method for
           distance computation. Communications of the ACM 60(11), 2017.

    Examples
    --------
    The gradient of ``u = x`` on a triangle in the plane ``z = 0`` is ``(1, 0, 0)``:

    >>> V = [[0, 0, 0], [2, 0, 0], [0, 1, 0]]
    >>> G = gradient_operator(V, [[0, 1, 2]])
    >>> (G @ np.array([0.0, 2.0, 0.0])).tolist()
    [1.0, 0.0, 0.0]
    """
    Vv, Ff = as_mesh(V, F)
    G, _, s = _hat_gradients(Vv, Ff, degenerate)
    return _gradient_matrix(G / s, Ff, Vv.shape[0])


@mesh_function
def divergence_operator(
    V: ArrayLike, F: ArrayLike, *, degenerate: Degenerate = "mollify"
) -> sp.csr_array:
    r"""Integrated divergence ``D`` of per-face vector fields (``D = -G^T T``).

    .. math::

        (D X)_i = \int_M \phi_i \, \nabla\!\cdot X \, dA
                = -\sum_{f \ni i} A_f \, \nabla\phi_i\big|_f \cdot X_f
                = \tfrac12 \sum_{f \ni i} \bigl(\cot\theta_1\, e_1 \cdot X_f
                  + \cot\theta_2\, e_2 \cdot X_f\bigr),

    where, in face ``f``, :math:`e_1, e_2` are the two sides leaving vertex
    ``i`` and :math:`\theta_1, \theta_2` the angles opposite them (Crane et al.).
    The flux through the mesh boundary is not included, so on a mesh with
    boundary ``D`` is the weak divergence with natural boundary conditions.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces (see :func:`gradient_operator`).

    Returns
    -------
    D : (n, 3m) scipy.sparse.csr_array of float64
        Acts on ``X.ravel()`` for ``X`` of shape (m, 3) (face-major, like
        ``G``). Integrated: ``D @ X`` has units of ``X`` times length.
        ``D @ G == -fem_stiffness_matrix(V, F)``; every column sums to zero
        over the vertices of its face.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.
    ParameterError
        On an unknown ``degenerate``.

    See Also
    --------
    gradient_operator, fem_stiffness_matrix

    Notes
    -----
    Sign: this is the divergence (not its negative), so the heat method's
    Poisson step :math:`\Delta \phi = \nabla\cdot X` is ``W @ phi = -D @ X``
    with ``W`` the positive semi-definite cotan matrix (``Δ = -A^{-1} W``).

    References
    ----------
    .. [1] K. Crane, C. Weischedel, M. Wardetzky. The heat method for
           distance computation. Communications of the ACM 60(11), 2017.

    Examples
    --------
    ``-D @ G`` is the cotan matrix:

    >>> V = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0]])
    >>> D = divergence_operator(V, [[0, 1, 2]])
    >>> G = gradient_operator(V, [[0, 1, 2]])
    >>> np.round((-D @ G).toarray() * 2 * np.sqrt(3), 12)[0].tolist()
    [2.0, -1.0, -1.0]
    """
    Vv, Ff = as_mesh(V, F)
    G, area, s = _hat_gradients(Vv, Ff, degenerate)
    G *= -(area * s)[None, :, None]
    return sp.csr_array(_gradient_matrix(G, Ff, Vv.shape[0]).T.tocsr())


@mesh_function
def fem_stiffness_matrix(
    V: ArrayLike, F: ArrayLike, *, degenerate: Degenerate = "mollify"
) -> sp.csr_array:
    r"""Stiffness matrix of linear finite elements (integrated, PSD).

    .. math::

        W_{ij} = \int_M \nabla\phi_i \cdot \nabla\phi_j \, dA
               = \sum_f A_f \, \nabla\phi_i\big|_f \cdot \nabla\phi_j\big|_f ,

    assembled from the 3D hat-function gradients of every face. This is the
    same matrix as :func:`ddgkit.cotan_laplacian` reached without
    cotangents, which makes it an independent check of the cotan formula.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces (see :func:`gradient_operator`: they
        contribute nothing under ``"mollify"`` and ``"drop"``).

    Returns
    -------
    W : (n, n) scipy.sparse.csr_array of float64
        Symmetric, positive semi-definite, rows sum to zero; dimensionless.
        Equal to ``cotan_laplacian(V, F)`` to rounding on a mesh with no
        near-degenerate face (and under ``degenerate="drop"`` always), to
        ``G.T @ T @ G`` and to ``-divergence_operator @ gradient_operator``.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.
    ParameterError
        On an unknown ``degenerate``.

    See Also
    --------
    cotan_laplacian, gradient_operator, divergence_operator

    Notes
    -----
    Sign: PSD like geometry-central and gpytoolbox; libigl's ``cotmatrix``
    is ``-W``. Thesis Sec. 3.6.2 (the cotan formula as a Dirichlet energy).

    References
    ----------
    .. [1] U. Pinkall, K. Polthier. Computing discrete minimal surfaces and
           their conjugates. Experimental Mathematics 2(1), 1993.

    Examples
    --------
    >>> V = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]    # right angle at vertex 0
    >>> (fem_stiffness_matrix(V, [[0, 1, 2]]).toarray() * 2).round(12).tolist()
    [[2.0, -1.0, -1.0], [-1.0, 1.0, 0.0], [-1.0, 0.0, 1.0]]
    """
    Vv, Ff = as_mesh(V, F)
    G, area, _ = _hat_gradients(Vv, Ff, degenerate)  # dimensionless product: no scale
    # side opposite corner k couples corners k+1 and k+2: A g_{k+1} . g_{k+2}
    off = np.einsum("dmk,dmk->mk", G[:, :, NEXT], G[:, :, PREV]) * area[:, None]
    dia = np.einsum("dmk,dmk->mk", G, G) * area[:, None]
    n = Vv.shape[0]
    diag = np.bincount(Ff.ravel(), weights=dia.ravel(), minlength=n).astype(np.float64)
    return _assemble_symmetric(Ff[:, NEXT].ravel(), Ff[:, PREV].ravel(), off.ravel(), diag, n)


# -- intrinsic twins: edge lengths only ------------------------------------------------


def _hat_gradients_layout(l: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(m, 3, 2) hat gradients in each face's layout and (m,) areas, for unit-scale ``l``.

    One compiled pass over the faces, O(m); zero-area faces get zero gradients.
    """
    from .._kernels.geometry import hat_gradients

    G = np.empty((l.shape[0], 3, 2))
    area = np.empty(l.shape[0])
    hat_gradients(np.ascontiguousarray(l, dtype=np.float64), G, area)
    return G, area


def hat_gradients_intrinsic(lengths: ArrayLike) -> tuple[FloatArray, FloatArray]:
    r"""Hat-function gradients of every face in its planar layout, from side lengths (pointwise).

    Face ``f`` is laid out with corner 0 at the origin, corner 1 at
    :math:`(l_2, 0)` and corner 2 above the x axis; with :math:`E_k` the side
    opposite corner ``k`` (counter-clockwise, from corner ``k+1`` to ``k+2``)
    in that layout,

    .. math:: \nabla\phi_k\big|_f = \frac{R_{90} E_k}{2 A_f}, \qquad
              R_{90} (x, y) = (-y, x).

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``; finite, non-negative.

    Returns
    -------
    G : (m, 3, 2) numpy.ndarray of float64
        ``G[f, k]`` is :math:`\nabla\phi_k` on face ``f`` (units 1 / length);
        the three of a face sum to zero and have lengths ``l_k / (2 A_f)``.
        Zero on faces of zero area (lengths on or beyond the triangle
        inequality).
    area : (m,) numpy.ndarray of float64
        Face areas by Kahan's stable Heron formula (length squared).

    Raises
    ------
    MeshError
        If ``lengths`` is not (m, 3), or holds a negative or non-finite value.

    See Also
    --------
    gradient_operator_intrinsic : The same as a sparse operator.

    Notes
    -----
    Computed in a frame scaled by an exact power of two, so lengths near
    1e-300 or 1e300 neither underflow nor overflow. Cost O(m).

    Examples
    --------
    The right triangle with legs 3 and 4 along the axes of its layout:

    >>> G, area = hat_gradients_intrinsic([[5.0, 4.0, 3.0]])
    >>> (G[0] + 0.0).round(12).tolist(), area.tolist()
    ([[-0.333333333333, -0.25], [0.333333333333, 0.0], [0.0, 0.25]], [6.0])
    """
    l = np.asarray(lengths, dtype=np.float64)
    if l.ndim != 2 or l.shape[1] != 3:
        raise MeshError(f"`lengths` must be (m, 3), got shape {l.shape}")
    if l.size and not (np.isfinite(l).all() and (l >= 0).all()):
        f = int(np.flatnonzero(~(np.isfinite(l) & (l >= 0)).all(axis=1))[0])
        raise MeshError(f"`lengths` of face {f} are negative or not finite", face=f)
    s = pow2_scale(float(l.max())) if l.size else 1.0
    if s == 1.0:
        return _hat_gradients_layout(l)
    G, area = _hat_gradients_layout(l / s)
    return G / s, (area * s) * s


def _intrinsic_gradients(
    lengths: ArrayLike, F: ArrayLike, n_vertices: int, degenerate: str
) -> tuple[FloatArray, FloatArray, IndexArray, int, float]:
    """Unit-frame ``(G, area)``, ``F``, ``n`` and scale ``s`` of validated lengths.

    The degenerate policy is applied; the physical gradient is ``G / s``, the
    physical area ``area * s**2``.
    """
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    met = metric_intrinsic_unchecked(l, degenerate, Ff, n)
    G, area = _hat_gradients_layout(met.lengths)
    if not met.keep.all():  # degenerate="drop"
        G[~met.keep] = 0.0
        area = np.where(met.keep, area, 0.0)
    return G, area, Ff, n, met.scale


def gradient_operator_intrinsic(
    lengths: ArrayLike, F: ArrayLike, *, n_vertices: int, degenerate: Degenerate = "mollify"
) -> sp.csr_array:
    r"""Face gradient operator of piecewise-linear functions from edge lengths alone (pointwise).

    The twin of :func:`gradient_operator`: the gradient of the interpolant
    of ``u`` on face ``f``, :math:`\sum_{k} u_{F[f, k]} \nabla\phi_k|_f`, as a
    2-vector in the face's layout (:func:`hat_gradients_intrinsic`: corner 0
    at the origin, corner 1 on the positive x axis, corner 2 above it).

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n`` (never inferred from ``F``).
    degenerate : {"mollify", "raise", "drop"}
        Policy for faces that (nearly) violate the triangle inequality, as in
        :func:`cotan_laplacian_intrinsic`: ``"mollify"`` first lengthens the
        edges of the degenerate faces by a small amount (intrinsic
        mollification, :mod:`ddgkit.geometry.metric`); ``"drop"``
        gives those faces zero rows; ``"raise"`` names the first one.

    Returns
    -------
    G : (2m, n) scipy.sparse.csr_array of float64
        Face-major: ``(G @ u).reshape(m, 2)`` is the per-face gradient in
        each face's layout, in units of ``u`` per unit length. Each block of
        two rows sums to zero over the columns. ``|G @ u|`` per face equals
        that of :func:`gradient_operator` on a mesh with these lengths (the
        layouts differ by a rotation of each face's plane).

    Raises
    ------
    MeshError
        If the arrays are malformed (names the face).
    DegenerateError
        With ``degenerate="raise"``, or if the lengths grossly violate the
        triangle inequality under ``"mollify"``.
    ParameterError
        On an unknown ``degenerate``.

    See Also
    --------
    gradient_operator, divergence_operator_intrinsic, hat_gradients_intrinsic

    Notes
    -----
    Linear functions are reproduced exactly: on a flat mesh the gradient of
    a linear function has the same length on every face. Cost O(m).

    Examples
    --------
    On an equilateral triangle of side 2, ``u = x`` of its layout has gradient ``(1, 0)``:

    >>> G = gradient_operator_intrinsic([[2.0, 2.0, 2.0]], [[0, 1, 2]], n_vertices=3)
    >>> (G @ np.array([0.0, 2.0, 1.0])).round(12).tolist()
    [1.0, 0.0]
    """
    G, _, Ff, n, s = _intrinsic_gradients(lengths, F, n_vertices, degenerate)
    return _gradient_matrix(np.transpose(G, (2, 0, 1)) / s, Ff, n)


def divergence_operator_intrinsic(
    lengths: ArrayLike, F: ArrayLike, *, n_vertices: int, degenerate: Degenerate = "mollify"
) -> sp.csr_array:
    r"""Integrated divergence of per-face vector fields from edge lengths alone (``D = -G^T T``).

    The twin of :func:`divergence_operator`, acting on fields given as
    2-vectors in each face's layout (the frame of
    :func:`gradient_operator_intrinsic`):

    .. math:: (D X)_i = -\sum_{f \ni i} A_f \, \nabla\phi_i\big|_f \cdot X_f .

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.
    degenerate : {"mollify", "raise", "drop"}
        Policy for (nearly) degenerate faces (see
        :func:`gradient_operator_intrinsic`).

    Returns
    -------
    D : (n, 2m) scipy.sparse.csr_array of float64
        Acts on ``X.ravel()`` for ``X`` of shape (m, 2). Integrated: units of
        ``X`` times length. ``-D @ gradient_operator_intrinsic(...)`` is
        :func:`cotan_laplacian_intrinsic` (to rounding), and ``D @ (G @ u)``
        equals the extrinsic ``divergence_operator @ (gradient_operator @ u)``.

    Raises
    ------
    MeshError
        If the arrays are malformed.
    DegenerateError
        With ``degenerate="raise"``.
    ParameterError
        On an unknown ``degenerate``.

    See Also
    --------
    divergence_operator, gradient_operator_intrinsic

    Notes
    -----
    Sign: the divergence itself, so the heat method's Poisson step reads
    ``W @ phi = -D @ X``. Cost O(m).

    Examples
    --------
    ``-D @ G`` is the cotan matrix:

    >>> l, F = [[1.0, 1.0, 1.0]], [[0, 1, 2]]
    >>> D = divergence_operator_intrinsic(l, F, n_vertices=3)
    >>> G = gradient_operator_intrinsic(l, F, n_vertices=3)
    >>> np.round((-D @ G).toarray() * 2 * np.sqrt(3), 12)[0].tolist()
    [2.0, -1.0, -1.0]
    """
    G, area, Ff, n, s = _intrinsic_gradients(lengths, F, n_vertices, degenerate)
    Gc = np.transpose(G, (2, 0, 1)) * -(area * s)[None, :, None]
    return sp.csr_array(_gradient_matrix(Gc, Ff, n).T.tocsr())
