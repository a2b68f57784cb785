"""Mass matrices: lumped (diagonal) and consistent (Galerkin) (SCOPE S8, S15)."""

from __future__ import annotations

from typing import Literal

import numpy as np
import scipy.sparse as sp

from .._typing import ArrayLike, IndexArray
from .._validate import as_count, as_lengths, as_mesh, as_option, mesh_function
from ..geometry.areas import face_areas_unit, vertex_areas_unit
from ..geometry.metric import (
    NEXT,
    PREV,
    Degenerate,
    Metric,
    metric_intrinsic_unchecked,
    metric_unchecked,
    rescale,
)
from .laplacian import _assemble_symmetric

__all__ = ["mass_matrix", "mass_matrix_intrinsic", "MassKind"]

MassKind = Literal["voronoi", "barycentric", "consistent"]
_KINDS = ("voronoi", "barycentric", "consistent")


def _mass(m: Metric, F: IndexArray, n: int, kind: str) -> sp.csr_array:
    if kind == "consistent":
        # A_f / 12 on each pair of corners, A_f / 6 on the diagonal
        A = face_areas_unit(m) / 12.0  # unit frame: sums cannot overflow midway
        off = np.repeat(A, 3)
        diag = np.bincount(F.ravel(), weights=2.0 * off, minlength=n).astype(np.float64)
        off, diag = rescale(off, m.scale, 2), rescale(diag, m.scale, 2)
        return _assemble_symmetric(F[:, NEXT].ravel(), F[:, PREV].ravel(), off, diag, n)
    from .._kernels.assembly import diag_csr_owned

    return diag_csr_owned(rescale(vertex_areas_unit(m, F, n, kind), m.scale, 2))


@mesh_function
def mass_matrix(
    V: ArrayLike,
    F: ArrayLike,
    *,
    kind: MassKind = "voronoi",
    degenerate: Degenerate = "mollify",
) -> sp.csr_array:
    r"""Mass matrix ``A`` (integrated: entries in units of area).

    ``kind="voronoi"`` (default) and ``"barycentric"`` give the *lumped*
    diagonal matrix ``diag(vertex_areas(V, F, kind=kind))``.
    ``kind="consistent"`` gives the Galerkin mass matrix of piecewise-linear
    hat functions, :math:`A_{ij} = \int \phi_i \phi_j \, dA`, i.e. per face

    .. math:: \frac{A_f}{12} \begin{pmatrix} 2&1&1\\1&2&1\\1&1&2 \end{pmatrix}.

    Every kind satisfies ``1 @ A @ 1 == total_area``.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    kind : {"voronoi", "barycentric", "consistent"}
        Which mass matrix.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces.

    Returns
    -------
    A : (n, n) scipy.sparse.csr_array of float64
        Symmetric positive semi-definite (definite when every vertex is used).
        Rows of unreferenced vertices are zero.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed. Also when the areas overflow float64 (lengths
        beyond ~1e154): rescale the input rather than get ``inf``.
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.
    ParameterError
        On an unknown ``kind``.

    See Also
    --------
    vertex_areas, cotan_laplacian

    Examples
    --------
    >>> V = [[0, 0, 0], [2, 0, 0], [0, 2, 0]]
    >>> mass_matrix(V, [[0, 1, 2]]).diagonal().tolist()
    [1.0, 0.5, 0.5]
    >>> (mass_matrix(V, [[0, 1, 2]], kind="consistent").toarray() * 6).tolist()
    [[2.0, 1.0, 1.0], [1.0, 2.0, 1.0], [1.0, 1.0, 2.0]]
    """
    as_option(kind, _KINDS, "kind")
    Vv, Ff = as_mesh(V, F)
    return _mass(metric_unchecked(Vv, Ff, degenerate), Ff, Vv.shape[0], kind)


def mass_matrix_intrinsic(
    lengths: ArrayLike,
    F: ArrayLike,
    *,
    n_vertices: int,
    kind: MassKind = "voronoi",
    degenerate: Degenerate = "mollify",
) -> sp.csr_array:
    """Mass matrix from edge lengths alone (see :func:`mass_matrix`).

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.
    kind : {"voronoi", "barycentric", "consistent"}
        Which mass matrix.
    degenerate : {"mollify", "raise", "drop"}
        Policy for degenerate faces.

    Returns
    -------
    A : (n, n) scipy.sparse.csr_array of float64
        Integrated (entries in units of area), symmetric positive
        semi-definite; as :func:`mass_matrix`.

    Raises
    ------
    MeshError
        If the arrays are malformed. Also when the areas overflow float64 (lengths
        beyond ~1e154): rescale the input rather than get ``inf``.
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.
    ParameterError
        On an unknown ``kind``.

    Examples
    --------
    >>> mass_matrix_intrinsic([[1, 1, 1]], [[0, 1, 2]], n_vertices=3,
    ...                       kind="barycentric").diagonal().round(6).tolist()
    [0.144338, 0.144338, 0.144338]
    """
    as_option(kind, _KINDS, "kind")
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    return _mass(metric_intrinsic_unchecked(l, degenerate, Ff, n), Ff, n, kind)
