r"""Discrete exterior calculus on triangle meshes (thesis Sec. 3.7; SCOPE S16).

A primal ``k``-form is one number per ``k``-simplex: ``n`` vertex values,
``e`` edge values (integrated along the edge, low -> high), ``m`` face values
(integrated over the face). Edges are numbered and oriented by
:func:`ddgkit.edges` (sorted unique pairs, oriented low -> high), faces by the
order of their vertices.

Exterior derivatives (topology only, entries -1, 0, +1):

* ``d0`` (e, n): ``(d0 u)[e] = u[hi] - u[lo]``;
* ``d1`` (m, e): ``(d1 a)[f] = sum of +-a[e]`` around the boundary of ``f``,
  ``+1`` where the face traverses the edge low -> high. ``d1 @ d0 == 0``
  exactly.

Hodge stars (diagonal, from the metric): ``hodgek`` maps a primal ``k``-form
to a *dual* ``(2 - k)``-form on the circumcentric (or barycentric) dual
cell, dividing by the primal measure and multiplying by the dual one:

* ``hodge0`` (n, n): dual cell areas (``vertex_areas``, ``kind=``);
* ``hodge1`` (e, e): ``|dual edge| / |edge| = (cot a + cot b) / 2``;
* ``hodge2`` (m, m): ``1 / face area`` (a face's dual vertex has measure 1).

``inverse=True`` gives the inverse star (dual -> primal). It is a
*pseudo*-inverse: an entry that is zero (an unused vertex, a dropped face,
an edge whose two cotangents cancel, as the diagonal of a square does)
stays 0, never ``inf``. Areas are sums of non-negative terms, so for
``*0`` and ``*2`` "zero" means exactly 0 (a tiny but genuine area is
inverted, however small next to the others). A cotan weight is a
difference, and a right angle computes to ``cot = 1e-17`` rather than 0,
so for ``*1`` "zero" means ``|x_e| <= 8 eps s_e`` with ``s_e`` the rounding
scale of that edge's weight: half the sum, over the faces at ``e``, of
the face's three cotangents, :math:`(l_0^2 + l_1^2 + l_2^2) / (4 A_f)`.
The test is per edge, so one needle somewhere in the mesh does not zero
the small weights elsewhere.

Dual derivatives are the transposes: on dual forms the exterior derivative
from dual 0-forms (faces) to dual 1-forms (edges) is ``d1.T`` and from dual
1-forms to dual 2-forms (vertices) is ``d0.T``, with each dual edge oriented
by a counter-clockwise quarter turn of its primal edge (the opposite choice
turns ``d0.T`` into ``-d0.T``; ddgkit never uses it). ``d0.T`` applied to a
dual 1-form (a flux through the dual edges) is *minus* the integrated
divergence, which is why the PSD matrix below is ``-Δ``. With these
conventions the PSD cotan matrix is

.. math:: W = d_0^T \star_1 d_0, \qquad
          \Delta = -\star_0^{-1} d_0^T \star_1 d_0 = -A^{-1} W ,

and the Hodge Laplacian on primal 1-forms is
``d0 @ *0^{-1} @ d0.T @ *1 + *1^{-1} @ d1.T @ *2 @ d1``.

Examples
--------
Solve the Poisson problem :math:`\Delta u = -2z` on the unit sphere, whose
solution (up to a constant) is :math:`u = z`, since :math:`z` is a
spherical harmonic of degree 1:

>>> import numpy as np
>>> import scipy.sparse.linalg as spla
>>> from ddgkit.shapes import icosphere
>>> from ddgkit.operators.dec import d0, hodge0, hodge1
>>> V, F = icosphere(radius=1.0, subdivisions=3)
>>> D0 = d0(F, n_vertices=len(V))
>>> W = D0.T @ hodge1(V, F) @ D0                  # = cotan_laplacian(V, F)
>>> b = hodge0(V, F) @ (2 * V[:, 2])              # integrated right-hand side
>>> u = np.zeros(len(V))
>>> u[1:] = spla.spsolve(W[1:, 1:].tocsc(), b[1:])   # pin u[0] = 0
>>> u += V[0, 2]                                   # the constant of z
>>> bool(np.abs(u - V[:, 2]).max() < 5e-3)
True
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_count, as_faces, as_flag, as_lengths, as_mesh, as_option, mesh_function
from ..geometry.areas import VertexAreaKind, face_areas_unit, vertex_areas_unit
from ..geometry.cotan import metric_cotangents
from ..geometry.metric import (
    Degenerate,
    Metric,
    metric_intrinsic_unchecked,
    metric_unchecked,
    rescale,
)
from ..mesh.edges import edge_topology_unchecked

__all__ = [
    "d0",
    "d1",
    "hodge0",
    "hodge1",
    "hodge2",
    "hodge0_intrinsic",
    "hodge1_intrinsic",
    "hodge2_intrinsic",
]

_KINDS = ("voronoi", "barycentric")


def _d0(E: IndexArray, n: int) -> sp.csr_array:
    e = E.shape[0]
    indptr = np.arange(0, 2 * e + 1, 2, dtype=np.int64)
    data = np.tile(np.array([-1.0, 1.0]), e)
    D = sp.csr_array((data, E.ravel(), indptr), shape=(e, n))
    if e and (E[:, 0] == E[:, 1]).any():  # a face with a repeated vertex made an edge (v, v)
        D.sum_duplicates()
        D.eliminate_zeros()
    return D


def _d1(FE: IndexArray, sign: IndexArray, e: int) -> sp.csr_array:
    m = FE.shape[0]
    D = sp.coo_array(
        (sign.ravel().astype(np.float64), (np.repeat(np.arange(m), 3), FE.ravel())), shape=(m, e)
    ).tocsr()
    D.sum_duplicates()
    D.eliminate_zeros()
    return D


#: entries below this fraction of the largest are rounding noise for the pseudo-inverse
_PINV_RTOL = 8 * np.finfo(np.float64).eps


def _diag(x: FloatArray, inverse: bool, noise: FloatArray | None = None) -> sp.csr_array:
    """Diagonal CSR of ``x``, or of its pseudo-inverse.

    An entry counts as zero for the inverse when ``|x| <= _PINV_RTOL * noise``
    (per entry); without ``noise`` only exact zeros do.
    """
    if inverse:
        nz = np.abs(x) > (0.0 if noise is None else _PINV_RTOL * noise)
        x = np.divide(1.0, x, out=np.zeros_like(x), where=nz)
    from .._kernels.assembly import diag_csr_owned

    return diag_csr_owned(np.array(x, dtype=np.float64))  # CSR built directly, zeros not stored


def _star0(m: Metric, F: IndexArray, n: int, kind: str) -> FloatArray:
    return rescale(vertex_areas_unit(m, F, n, kind), m.scale, 2)


def _star1(m: Metric, F: IndexArray, n: int) -> tuple[FloatArray, FloatArray]:
    """Per-edge ``(cot a + cot b) / 2`` and the rounding scale of each entry."""
    t = edge_topology_unchecked(F, n)
    cot = metric_cotangents(m)
    e = t.E.shape[0]
    w = np.bincount(t.FE.ravel(), weights=0.5 * cot.ravel(), minlength=e).astype(np.float64)
    # the rounding error of cot_k is about eps (l0^2 + l1^2 + l2^2) / (4 A), and that
    # is the sum of the face's three cotangents (positive on every proper triangle)
    face_scale = np.abs(cot.sum(axis=1))
    noise = np.bincount(t.FE.ravel(), weights=0.5 * np.repeat(face_scale, 3), minlength=e).astype(
        np.float64
    )
    return w, noise


def _star2(m: Metric, inverse: bool) -> FloatArray:
    A = face_areas_unit(m)  # scaled at the end: 1 / A stays finite where A overflows
    if inverse:
        return rescale(A, m.scale, 2)
    inv = np.divide(1.0, A, out=np.zeros_like(A), where=A > 0)
    return rescale(inv, m.scale, -2, "inverse areas")


def d0(F: ArrayLike, *, n_vertices: int) -> sp.csr_array:
    r"""Exterior derivative on primal 0-forms: the signed edge-vertex incidence.

    .. math:: (d_0 u)_{e} = u_{\mathrm{hi}(e)} - u_{\mathrm{lo}(e)}

    for the edge ``e = (lo, hi)`` of :func:`ddgkit.edges` (``lo < hi``).

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n`` (never inferred from ``F``).

    Returns
    -------
    d0 : (e, n) scipy.sparse.csr_array of float64
        Two entries per row, ``-1`` at ``lo`` and ``+1`` at ``hi`` (exact
        integers stored as floats, so products with the Hodge stars need no
        conversion). Integrated: a 0-form has units of ``u``, its derivative
        is the difference along the edge.

    Raises
    ------
    MeshError
        If ``F`` is malformed or refers to a vertex outside ``[0, n)``.

    See Also
    --------
    d1 : ``d1 @ d0 == 0``.
    hodge1 : ``d0.T @ hodge1 @ d0 == cotan_laplacian``.

    Notes
    -----
    Thesis Sec. 3.7. The transpose ``d0.T`` is the dual derivative from dual
    1-forms to dual 2-forms (minus the divergence of a flux).

    Examples
    --------
    >>> d0([[0, 1, 2]], n_vertices=3).toarray()      # edges (0,1), (0,2), (1,2)
    array([[-1.,  1.,  0.],
           [-1.,  0.,  1.],
           [ 0., -1.,  1.]])
    """
    n = as_count(n_vertices, "n_vertices")
    Ff = as_faces(F, n)
    return _d0(edge_topology_unchecked(Ff, n).E, n)


def d1(F: ArrayLike, *, n_vertices: int) -> sp.csr_array:
    r"""Exterior derivative on primal 1-forms: the signed face-edge incidence.

    .. math:: (d_1 a)_f = \sum_{e \subset \partial f} \sigma_{f e}\, a_e,
              \qquad \sigma_{fe} = \pm 1,

    with :math:`\sigma_{fe} = +1` when face ``f`` (counter-clockwise in its
    vertex order) traverses edge ``e`` from its lower to its higher vertex.

    Parameters
    ----------
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.

    Returns
    -------
    d1 : (m, e) scipy.sparse.csr_array of float64
        Entries ``+-1`` (three per row for a proper triangle). ``d1 @ d0`` is
        exactly the zero matrix: every face boundary is a closed loop.

    Raises
    ------
    MeshError
        If ``F`` is malformed or refers to a vertex outside ``[0, n)``.

    See Also
    --------
    d0, hodge2

    Notes
    -----
    Thesis Sec. 3.7. ``d1.T`` is the dual derivative from dual 0-forms
    (values on faces) to dual 1-forms (on dual edges).

    Examples
    --------
    >>> d1([[0, 1, 2]], n_vertices=3).toarray()     # 0->1 (+), 1->2 (+), 2->0 (-)
    array([[ 1., -1.,  1.]])
    >>> D0, D1 = d0([[0, 1, 2]], n_vertices=3), d1([[0, 1, 2]], n_vertices=3)
    >>> (D1 @ D0).nnz
    0
    """
    n = as_count(n_vertices, "n_vertices")
    Ff = as_faces(F, n)
    t = edge_topology_unchecked(Ff, n)
    return _d1(t.FE, t.FE_sign, t.E.shape[0])


@mesh_function
def hodge0(
    V: ArrayLike,
    F: ArrayLike,
    *,
    kind: VertexAreaKind = "voronoi",
    inverse: bool = False,
    degenerate: Degenerate = "mollify",
) -> sp.csr_array:
    r"""Hodge star on primal 0-forms: the diagonal of dual cell areas.

    .. math:: (\star_0)_{ii} = |C_i| = \text{vertex\_areas}(V, F)_i

    It maps a pointwise function at the vertices to the dual 2-form
    (integrated over each vertex's dual cell).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    kind : {"voronoi", "barycentric"}
        Which dual cells (mixed Voronoi, the default, or barycentric).
    inverse : bool
        Return the (pseudo-)inverse ``*0^{-1}`` (dual 2-forms -> primal
        0-forms); zero entries stay zero.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces (see :mod:`ddgkit.geometry.metric`).

    Returns
    -------
    star0 : (n, n) scipy.sparse.csr_array of float64
        Diagonal, non-negative, in units of area (``1/area`` when
        ``inverse``). Identical to ``mass_matrix(V, F, kind=kind)``.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.
    ParameterError
        On an unknown ``kind`` or ``degenerate``.

    See Also
    --------
    hodge0_intrinsic, vertex_areas, mass_matrix

    Notes
    -----
    Thesis Sec. 3.7. An unreferenced vertex has a zero dual cell; its
    inverse entry is 0, not ``inf``.

    Examples
    --------
    >>> V = [[0, 0, 0], [2, 0, 0], [0, 2, 0]]
    >>> hodge0(V, [[0, 1, 2]]).diagonal().tolist()
    [1.0, 0.5, 0.5]
    >>> hodge0(V, [[0, 1, 2]], inverse=True).diagonal().tolist()
    [1.0, 2.0, 2.0]
    """
    as_option(kind, _KINDS, "kind")
    Vv, Ff = as_mesh(V, F)
    inv = as_flag(inverse, "inverse")
    return _diag(_star0(metric_unchecked(Vv, Ff, degenerate), Ff, Vv.shape[0], kind), inv)


@mesh_function
def hodge1(
    V: ArrayLike,
    F: ArrayLike,
    *,
    inverse: bool = False,
    degenerate: Degenerate = "mollify",
) -> sp.csr_array:
    r"""Hodge star on primal 1-forms: dual over primal edge length (cotan weights).

    .. math:: (\star_1)_{ee} = \frac{|e^\ast|}{|e|} = \frac12(\cot\alpha_e + \cot\beta_e),

    with :math:`\alpha_e, \beta_e` the angles opposite edge ``e`` (one on a
    boundary edge) and :math:`e^\ast` the circumcentric dual edge.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    inverse : bool
        Return the (pseudo-)inverse ``*1^{-1}``; entries that are zero to
        the rounding of their own edge's cotangents (module docstring) stay
        zero, every other entry is inverted however small.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces.

    Returns
    -------
    star1 : (e, e) scipy.sparse.csr_array of float64
        Diagonal, dimensionless, in the edge order of :func:`ddgkit.edges`.
        Negative on non-Delaunay edges (``alpha + beta > pi``); see
        :func:`ddgkit.intrinsic_delaunay` for a metric where it is not.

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
    hodge1_intrinsic, d0, cotan_laplacian

    Notes
    -----
    ``d0.T @ hodge1 @ d0 == cotan_laplacian(V, F)`` to rounding (the DEC
    route to ``W``). Thesis Sec. 3.7.

    Examples
    --------
    >>> V = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]       # right angle at vertex 0
    >>> (hodge1(V, [[0, 1, 2]]).diagonal().round(12) + 0.0).tolist()   # (0,1) (0,2) (1,2)
    [0.5, 0.5, 0.0]
    """
    Vv, Ff = as_mesh(V, F)
    w, noise = _star1(metric_unchecked(Vv, Ff, degenerate), Ff, Vv.shape[0])
    return _diag(w, as_flag(inverse, "inverse"), noise)


@mesh_function
def hodge2(
    V: ArrayLike,
    F: ArrayLike,
    *,
    inverse: bool = False,
    degenerate: Degenerate = "mollify",
) -> sp.csr_array:
    r"""Hodge star on primal 2-forms: one over the face area.

    .. math:: (\star_2)_{ff} = \frac{1}{A_f}

    It maps an integrated value on a face to the pointwise value at the
    face's dual vertex.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    inverse : bool
        Return ``*2^{-1} = diag(A_f)`` instead.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces; a dropped face gets 0 in both the star
        and its inverse (pseudo-inverse), never ``inf``.

    Returns
    -------
    star2 : (m, m) scipy.sparse.csr_array of float64
        Diagonal, units of 1/area (area when ``inverse``).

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
    hodge2_intrinsic, face_areas, d1

    Examples
    --------
    >>> V = [[0, 0, 0], [2, 0, 0], [0, 2, 0]]
    >>> hodge2(V, [[0, 1, 2]]).diagonal().tolist()
    [0.5]
    >>> hodge2(V, [[0, 1, 2]], inverse=True).diagonal().tolist()
    [2.0]
    """
    Vv, Ff = as_mesh(V, F)
    # the inverse is the face areas themselves (not 1 / (1 / A), which would
    # lose tiny faces next to big ones)
    return _diag(_star2(metric_unchecked(Vv, Ff, degenerate), as_flag(inverse, "inverse")), False)


def hodge0_intrinsic(
    lengths: ArrayLike,
    F: ArrayLike,
    *,
    n_vertices: int,
    kind: VertexAreaKind = "voronoi",
    inverse: bool = False,
    degenerate: Degenerate = "mollify",
) -> sp.csr_array:
    """Hodge star on primal 0-forms from edge lengths alone (see :func:`hodge0`).

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.
    kind : {"voronoi", "barycentric"}
        Which dual cells.
    inverse : bool
        Return the pseudo-inverse.
    degenerate : {"mollify", "raise", "drop"}
        Policy for degenerate faces.

    Returns
    -------
    star0 : (n, n) scipy.sparse.csr_array of float64
        Diagonal of dual cell areas (integrated).

    Raises
    ------
    MeshError
        If the arrays are malformed.
    DegenerateError
        With ``degenerate="raise"``.
    ParameterError
        On an unknown option.

    Examples
    --------
    >>> hodge0_intrinsic([[1, 1, 1]], [[0, 1, 2]], n_vertices=3).diagonal().round(6).tolist()
    [0.144338, 0.144338, 0.144338]
    """
    as_option(kind, _KINDS, "kind")
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    met = metric_intrinsic_unchecked(l, degenerate, Ff, n)
    return _diag(_star0(met, Ff, n, kind), as_flag(inverse, "inverse"))


def hodge1_intrinsic(
    lengths: ArrayLike,
    F: ArrayLike,
    *,
    n_vertices: int,
    inverse: bool = False,
    degenerate: Degenerate = "mollify",
) -> sp.csr_array:
    """Hodge star on primal 1-forms from edge lengths alone (see :func:`hodge1`).

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.
    inverse : bool
        Return the pseudo-inverse.
    degenerate : {"mollify", "raise", "drop"}
        Policy for degenerate faces.

    Returns
    -------
    star1 : (e, e) scipy.sparse.csr_array of float64
        Diagonal of ``(cot a + cot b) / 2`` in the order of :func:`ddgkit.edges`.

    Raises
    ------
    MeshError
        If the arrays are malformed.
    DegenerateError
        With ``degenerate="raise"``.

    Examples
    --------
    >>> hodge1_intrinsic([[5, 4, 3]], [[0, 1, 2]], n_vertices=3).diagonal().round(12).tolist()
    [0.666666666667, 0.375, 0.0]
    """
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    w, noise = _star1(metric_intrinsic_unchecked(l, degenerate, Ff, n), Ff, n)
    return _diag(w, as_flag(inverse, "inverse"), noise)


def hodge2_intrinsic(
    lengths: ArrayLike,
    F: ArrayLike,
    *,
    n_vertices: int,
    inverse: bool = False,
    degenerate: Degenerate = "mollify",
) -> sp.csr_array:
    """Hodge star on primal 2-forms from edge lengths alone (see :func:`hodge2`).

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices ``n``.
    inverse : bool
        Return ``diag(A_f)`` instead of ``diag(1 / A_f)``.
    degenerate : {"mollify", "raise", "drop"}
        Policy for degenerate faces.

    Returns
    -------
    star2 : (m, m) scipy.sparse.csr_array of float64
        Diagonal (1/area, or area when ``inverse``).

    Raises
    ------
    MeshError
        If the arrays are malformed.
    DegenerateError
        With ``degenerate="raise"``.

    Examples
    --------
    >>> hodge2_intrinsic([[5, 4, 3]], [[0, 1, 2]], n_vertices=3, inverse=True).diagonal().tolist()
    [6.0]
    """
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    inv = as_flag(inverse, "inverse")
    return _diag(_star2(metric_intrinsic_unchecked(l, degenerate, Ff, n), inv), False)
