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
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .._typing import ArrayLike, BoolArray, FloatArray, IndexArray
from .._validate import as_mesh, as_option
from ..errors import DegenerateError
from ..geometry.metric import (
    _NEXT,
    _PREV,
    DEGENERATE_CHOICES,
    Degenerate,
    _degenerate_mask,
    _unit_scale_norms,
)
from .laplacian import _assemble_symmetric

__all__ = ["gradient_operator", "divergence_operator", "fem_stiffness_matrix"]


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
    np.subtract(X[:, :, 2], X[:, :, 1], out=D[:, :, 0])
    np.subtract(X[:, :, 0], X[:, :, 2], out=D[:, :, 1])
    np.subtract(X[:, :, 1], X[:, :, 0], out=D[:, :, 2])
    lengths, s = _unit_scale_norms(D)  # scales D in place
    # 2 A N = (p1 - p0) x (p2 - p0) = D[:, :, 2] x (-D[:, :, 1])
    a, b = D[:, :, 2], D[:, :, 1]
    n2 = np.stack([a[2] * b[1] - a[1] * b[2], a[0] * b[2] - a[2] * b[0], a[1] * b[0] - a[0] * b[1]])
    nn = n2[0] * n2[0] + n2[1] * n2[1] + n2[2] * n2[2]  # (2A)^2
    bad: BoolArray = _degenerate_mask(lengths) | (nn <= 0)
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
    """(3m, n) CSR from coordinate-major per-corner vectors ``G`` (3, m, 3); row 3 f + d."""
    m = F.shape[0]
    # within a row the columns F[f, 0..2] are sorted (duplicates, from a repeated
    # vertex, are summed)
    order = np.argsort(F, axis=1, kind="stable")
    cols = np.take_along_axis(F, order, axis=1)
    vals = np.take_along_axis(G, order[None], axis=2)  # (3, m, 3)
    indices = np.repeat(cols[:, None, :], 3, axis=1).ravel()  # [f, d, k]
    data = np.transpose(vals, (1, 0, 2)).ravel()
    indptr = np.arange(0, 9 * m + 1, 3, dtype=np.int64)
    out = sp.csr_array((data, indices, indptr), shape=(3 * m, n))
    if m and (cols[:, 1:] == cols[:, :-1]).any():
        out.sum_duplicates()
    return out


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
    off = np.einsum("dmk,dmk->mk", G[:, :, _NEXT], G[:, :, _PREV]) * area[:, None]
    dia = np.einsum("dmk,dmk->mk", G, G) * area[:, None]
    n = Vv.shape[0]
    diag = np.bincount(Ff.ravel(), weights=dia.ravel(), minlength=n).astype(np.float64)
    return _assemble_symmetric(Ff[:, _NEXT].ravel(), Ff[:, _PREV].ravel(), off.ravel(), diag, n)
