r"""The stiffness matrix and lumped mass of the cotan or the uniform Laplacian.

Smoothing, heat diffusion and the spectrum all work with a pair ``(W, A)``,
``W`` the positive semi-definite stiffness matrix and ``A`` a diagonal
(lumped) mass, so that the pointwise Laplacian is :math:`\Delta = -A^{-1} W`:

* ``laplacian="cotan"``: ``W`` = :func:`~ddgkit.cotan_laplacian`, ``A`` the
  mixed-Voronoi mass :func:`~ddgkit.mass_matrix`;
* ``laplacian="uniform"``: ``W = D - Adj`` the graph Laplacian of the edge
  graph and ``A = D`` the vertex degrees, so that ``A^{-1} W u`` is ``u`` minus
  the mean of its neighbours (the "umbrella" operator).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import scipy.sparse as sp

from .._typing import ArrayLike, FloatArray
from .._validate import as_mesh, as_option, mesh_function
from .laplacian import cotan_laplacian
from .mass import mass_matrix
from .uniform import uniform_laplacian

__all__ = ["LaplacianKind", "LAPLACIANS", "laplacian_operators"]

LaplacianKind = Literal["cotan", "uniform"]
#: the values of :data:`LaplacianKind`
LAPLACIANS = ("cotan", "uniform")


@mesh_function
def laplacian_operators(
    V: ArrayLike, F: ArrayLike, *, laplacian: LaplacianKind = "cotan"
) -> tuple[sp.csr_array, FloatArray]:
    r"""Stiffness matrix ``W`` and lumped mass diagonal ``a`` of a Laplacian (integrated ``W``).

    The pointwise Laplacian is :math:`\Delta = -A^{-1} W` with ``A = diag(a)``.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    laplacian : {"cotan", "uniform"}
        ``"cotan"``: :func:`~ddgkit.cotan_laplacian` and the mixed-Voronoi
        vertex areas (units: dimensionless ``W``, ``a`` in length squared).
        ``"uniform"``: the graph Laplacian ``D - Adj`` and the degrees ``D``
        (both dimensionless).

    Returns
    -------
    W : (n, n) scipy.sparse.csr_array of float64
        Symmetric positive semi-definite; rows sum to zero.
    a : (n,) numpy.ndarray of float64
        The lumped mass, positive: a vertex no face uses (a zero row of ``W``)
        gets mass 1, so that ``A + dt W`` stays definite.

    Raises
    ------
    MeshError
        If the mesh is malformed.
    DegenerateError
        With ``"cotan"``, on a zero-area triangle (see :func:`~ddgkit.cotan_laplacian`).
    ParameterError
        On an unknown ``laplacian``.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.grid(3, 3)
    >>> W, a = laplacian_operators(V, F, laplacian="uniform")
    >>> a.tolist()[:3], float(abs(W @ np.ones(len(V))).max())
    ([3.0, 4.0, 2.0], 0.0)
    """
    as_option(laplacian, LAPLACIANS, "laplacian")
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    if laplacian == "uniform":
        W = uniform_laplacian(Ff, n_vertices=n)
        a = W.diagonal().astype(np.float64)
    else:
        W = cotan_laplacian(Vv, Ff)
        a = mass_matrix(Vv, Ff).diagonal()
    return W, np.where(a > 0, a, 1.0)
