"""Face normals, vertex normals and vertex vector areas (SCOPE S6, S9).

Orientation. A face ``(i, j, k)`` has the normal of the right-hand rule,
``(p_j - p_i) x (p_k - p_i)`` (thesis Def. 3.4.3). The shapes in
:mod:`ddgkit.shapes` are oriented so that this normal points *outward*,
which is the orientation every sign convention of ddgkit refers to
(``A^-1 W V = 2 H N`` with ``H > 0`` on a sphere).

Scale. Edge vectors are divided by an exact power of two before the cross
product (as in :mod:`ddgkit.geometry.metric`), so unit normals are exact to
rounding for coordinates anywhere from 1e-300 to 1e300.

Zero sums. A vertex normal is the normalised sum of weighted face normals;
where that sum is at most ``ZERO_SUM_RTOL = 1e-12`` of the sum of its
terms' norms (opposite faces cancel to rounding), it is the zero vector,
for every weighting.

Zero-area faces. A face whose area is zero to within rounding (its
cross product below 1e-12 of its squared longest side; the length-based
test of :mod:`ddgkit.geometry.metric` also flags flat caps, whose Heron
area on rounded lengths is noise) has no
normal direction. Intrinsic mollification changes edge lengths, not
positions, so it cannot give such a face a direction either: under
``degenerate="mollify"`` (default) and ``"drop"`` its normal is the zero
vector, and it contributes nothing to vertex normals; ``"raise"`` raises
:class:`~ddgkit.errors.DegenerateError` naming it.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from .._frame import pow2_scale
from .._typing import ArrayLike, BoolArray, FloatArray, IndexArray
from .._validate import as_mesh, as_option, mesh_function
from ..errors import DegenerateError
from ..mesh.edges import edge_topology_unchecked
from .cotan import metric_cotangents
from .metric import (
    DEGENERATE_CHOICES,
    ZERO_AREA_RTOL,
    Degenerate,
    Metric,
    metric_unchecked,
    raise_side_overflow,
    rescale,
)

__all__ = [
    "face_normals",
    "vertex_normals",
    "vertex_vector_areas",
    "NormalWeighting",
]

NormalWeighting = Literal["area", "angle", "vector_area", "mean_curvature", "uniform"]
_WEIGHTINGS = ("area", "angle", "vector_area", "mean_curvature", "uniform")

#: ``mean_curvature`` weighting falls back to the area normal where
#: ``|W V|_i`` is below this fraction of the local length scale
_FLAT_RTOL = 1e-8
#: a vertex's weighted sum of face normals is zero (the terms cancel to rounding,
#: e.g. one triangle present with both orientations) when its norm is at most this
#: fraction of the sum of the terms' norms; the one threshold of every weighting
ZERO_SUM_RTOL = 1e-12


# -- internal kernels (inputs already validated) ---------------------------------------


def face_cross_unit(V: FloatArray, F: IndexArray) -> tuple[FloatArray, float, FloatArray]:
    """Cross products ``(p1 - p0) x (p2 - p0)`` in a power-of-two frame, O(m).

    ``V``, ``F`` validated. Returns ``(C, s, big2)``: ``C`` (m, 3) is twice
    the vector area divided by ``s**2``; ``big2`` (m,) the squared longest
    side in the same frame. The cross products are computed in the input's
    frame and scaled by the exact ``1 / s**2`` where nothing is near under-
    or overflow, else measured again in the scaled frame (one compiled pass
    either way).
    """
    from .._kernels import geometry as g

    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)
    m = F.shape[0]
    C = np.empty((m, 3))
    big2 = np.empty(m)
    if m == 0:
        return C, 1.0, big2
    big, tiny, cmin = g.face_cross_probe(V, F, C, big2)
    if not np.isfinite(big):  # corners that differ by more than float64 holds
        raise_side_overflow(V, F)
    s = pow2_scale(big)
    lo = 2.0**-1022 * max(1.0, s * s)  # normal in both frames
    if 2.0**-510 <= s <= 2.0**510 and big <= 2.0**510 and tiny * tiny >= lo and cmin >= lo:
        inv2 = (1.0 / s) * (1.0 / s)
        C *= inv2
        big2 *= inv2
    else:
        g.face_cross(V, F, s, C, big2)
    return C, s, big2


def zero_area_faces(C: FloatArray, big2: FloatArray) -> BoolArray:
    """Faces whose cross product ``C`` is below ``2 ZERO_AREA_RTOL`` of the squared longest side."""
    twice = np.sqrt(C[:, 0] * C[:, 0] + C[:, 1] * C[:, 1] + C[:, 2] * C[:, 2])  # as the kernels
    return twice <= 2 * ZERO_AREA_RTOL * big2


def unit_vectors(X: ArrayLike, zero: BoolArray | None = None) -> FloatArray:
    """Rows of ``X`` divided by their Euclidean norms, O(k).

    Parameters
    ----------
    X : (k, d) array_like of float
        Vectors, one per row.
    zero : (k,) numpy.ndarray of bool, optional
        Rows to set to zero regardless of their norm.

    Returns
    -------
    U : (k, d) numpy.ndarray of float64
        Unit rows; rows of norm zero (or flagged in ``zero``) are zero.

    Examples
    --------
    >>> unit_vectors([[3.0, 4.0, 0.0], [0.0, 0.0, 0.0]]).tolist()
    [[0.6, 0.8, 0.0], [0.0, 0.0, 0.0]]
    """
    X = np.asarray(X, dtype=np.float64)
    nrm = np.sqrt(np.einsum("ij,ij->i", X, X))
    ok = nrm > 0
    if zero is not None:
        ok &= ~zero
    out = np.zeros_like(X)
    out[ok] = X[ok] / nrm[ok, None]
    return out


def face_normals_unchecked(V: FloatArray, F: IndexArray, degenerate: str) -> FloatArray:
    """:func:`face_normals` of a validated mesh, for hot paths (not user API).

    Parameters
    ----------
    V : (n, 3) numpy.ndarray of float64
        Validated vertex positions (``ddgkit._validate.as_mesh``).
    F : (m, 3) numpy.ndarray of int64
        Validated triangles; not checked here.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces (checked).

    Returns
    -------
    N : (m, 3) numpy.ndarray of float64
        Unit normals, zero rows on zero-area faces; one compiled pass, O(m).
    """
    from .._kernels import geometry as g

    as_option(degenerate, DEGENERATE_CHOICES, "degenerate")
    C, _, big2 = face_cross_unit(V, F)
    f = int(g.unit_face_normals(C, big2, ZERO_AREA_RTOL))
    if degenerate == "raise" and f >= 0:
        _raise_zero_area(F, f)
    return C


def _raise_zero_area(F: IndexArray, f: int) -> None:
    raise DegenerateError(
        f"face {f} {F[f].tolist()} has zero area, so it has no normal; use "
        "degenerate='mollify' (the default, zero normal) or 'drop'",
        face=f,
    )


def _unit_sums(S: FloatArray, total: FloatArray) -> FloatArray:
    """Rows of ``S`` normalised, zero where ``|S_i| <= ZERO_SUM_RTOL * total_i``.

    ``total`` (n,) is the sum of the norms of the terms summed into ``S``.
    """
    nrm = np.sqrt(np.einsum("ij,ij->i", S, S))
    return unit_vectors(S, nrm <= ZERO_SUM_RTOL * total)


def _scatter_rows(values: FloatArray, F: IndexArray, n: int) -> FloatArray:
    """Sum per-corner vectors ``values`` (m, 3, 3) [face, corner, xyz] onto vertices."""
    idx = F.ravel()
    flat = values.reshape(-1, 3)
    out = np.zeros((n, 3))
    for d in range(3):  # three coordinates, not a loop over elements
        out[:, d] = np.bincount(idx, weights=flat[:, d], minlength=n)
    return out


def cotan_laplace_positions(V: FloatArray, F: IndexArray, m: Metric) -> FloatArray:
    """``W @ V``, the cotan Laplacian applied to the positions (not user API).

    Assembled from edge differences: working with ``p_a - p_b`` instead of
    absolute positions makes the result independent of where the mesh sits
    (no cancellation against a large translation).

    Parameters
    ----------
    V : (n, 3) numpy.ndarray of float64
        Validated vertex positions.
    F : (m, 3) numpy.ndarray of int64
        Validated triangles; not checked here.
    m : Metric
        ``metric_unchecked(V, F, degenerate)``, which sets the cotangents.

    Returns
    -------
    (n, 3) numpy.ndarray of float64
        ``W @ V`` in units of length; one compiled pass, O(m + n).

    Raises
    ------
    MeshError
        If ``W @ V`` overflows float64 (positions near 1e308).
    """
    n = V.shape[0]
    if F.shape[0] == 0:
        return np.zeros((n, 3))
    from .._kernels.geometry import cotan_laplace_positions as kernel

    cot = metric_cotangents(m)  # (m, 3), corner k weighs the edge opposite it
    plus, minus = np.zeros((n, 3)), np.zeros((n, 3))
    s = m.scale  # an exact power of two: the sums are formed in the metric's frame, so
    # positions near 1e308 do not overflow; scaled back (or MeshError) at the end
    kernel(
        np.ascontiguousarray(V / s if s != 1.0 else V, dtype=np.float64),
        np.ascontiguousarray(F, dtype=np.int64),
        np.ascontiguousarray(cot, dtype=np.float64),
        plus,
        minus,
    )
    return rescale(plus - minus, s, 1, "W V (the cotan Laplacian of the positions)")


def max_vertex_normals(V: FloatArray, F: IndexArray) -> FloatArray:
    """Vertex normals with the weights of Max (1999), exact for a star inscribed in a sphere.

    Corner ``k`` with edge vectors ``a``, ``b`` contributes
    ``(a x b) / (|a|^2 |b|^2)``. Used internally by the shape-operator fit,
    which differentiates normals and so needs them accurate to O(h^2) in
    direction *and* free of the O(h^2) bias the other weightings have on a
    sphere. Corners with a zero-length edge or of zero-area faces contribute
    nothing.
    """
    n = V.shape[0]
    if F.shape[0] == 0:
        return np.zeros((n, 3))
    C, _, big2 = face_cross_unit(V, F)
    zero = zero_area_faces(C, big2)
    P = V[F]
    s = pow2_scale(float(np.abs(P - P[:, :1]).max()))
    P = P / s
    a = np.roll(P, -1, axis=1) - P
    b = np.roll(P, -2, axis=1) - P
    den = np.einsum("mkd,mkd->mk", a, a) * np.einsum("mkd,mkd->mk", b, b)
    ok = (den > 0) & ~zero[:, None]
    w = np.zeros_like(den)
    w[ok] = 1.0 / den[ok]
    return unit_vectors(_scatter_rows(np.cross(a, b) * w[:, :, None], F, n))


def vertex_normals_unchecked(
    V: FloatArray, F: IndexArray, weighting: str, degenerate: str
) -> FloatArray:
    """:func:`vertex_normals` of a validated mesh, for hot paths (not user API).

    Parameters
    ----------
    V : (n, 3) numpy.ndarray of float64
        Validated vertex positions (``ddgkit._validate.as_mesh``).
    F : (m, 3) numpy.ndarray of int64
        Validated triangles; not checked here.
    weighting : {"area", "angle", "vector_area", "mean_curvature", "uniform"}
        As in :func:`vertex_normals`; not checked here.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces.

    Returns
    -------
    N : (n, 3) numpy.ndarray of float64
        Unit vertex normals (zero rows where undefined), O(m + n).
    """
    from .._kernels.geometry import area_normals_from_cross
    from .._kernels.topology import corner_angles_lengths

    n = V.shape[0]
    C, s, big2 = face_cross_unit(V, F)
    N_area = np.zeros((n, 3))
    f = int(area_normals_from_cross(C, big2, np.ascontiguousarray(F, dtype=np.int64), n,
                                    ZERO_AREA_RTOL, ZERO_SUM_RTOL, N_area)) if F.shape[0] else -1
    if degenerate == "raise" and f >= 0:
        raise DegenerateError(
            f"face {f} {F[f].tolist()} has zero area, so it has no normal", face=f
        )
    if weighting == "area":
        return N_area
    zero = zero_area_faces(C, big2)
    N_f = unit_vectors(C, zero)

    def total(w: FloatArray) -> FloatArray:  # sum of the (m, 3) corner weights per vertex
        return np.asarray(np.bincount(F.ravel(), weights=w.ravel(), minlength=n), dtype=np.float64)

    if weighting == "vector_area":
        # raw half cross products, summed without normalising per face
        half = np.sqrt(np.einsum("ij,ij->i", C, C)) * 0.5
        S = _scatter_rows(np.repeat(0.5 * C[:, None, :], 3, axis=1), F, n)
        return _unit_sums(S, total(np.repeat(half[:, None], 3, axis=1)))
    if weighting == "uniform":
        S = _scatter_rows(np.repeat(N_f[:, None, :], 3, axis=1), F, n)
        return _unit_sums(S, total(np.repeat((~zero).astype(float)[:, None], 3, axis=1)))
    if weighting == "angle":
        m = metric_unchecked(V, F, degenerate)
        theta = corner_angles_lengths(m.lengths, m.keep)
        theta = np.where(zero[:, None], 0.0, theta)
        return _unit_sums(_scatter_rows(theta[:, :, None] * N_f[:, None, :], F, n), total(theta))
    # mean_curvature: A_f = |C| / 2 in the unit frame sets the local length scale
    A_f = 0.5 * np.sqrt(np.einsum("ij,ij->i", C, C))
    A_f[zero] = 0.0
    # mean_curvature: normalised W V, oriented like the area normal
    m = metric_unchecked(V, F, degenerate)
    WV = cotan_laplace_positions(V, F, m)
    nrm = np.sqrt(np.einsum("ij,ij->i", WV, WV))
    # local length scale: square root of the area of the vertex star (physical units)
    star = np.bincount(F.ravel(), weights=np.repeat(A_f, 3), minlength=n)  # unit frame
    t = edge_topology_unchecked(F, n)
    on_boundary = np.zeros(n, dtype=bool)
    on_boundary[t.E[t.edge_face_count == 1].ravel()] = True
    flat = (nrm <= _FLAT_RTOL * (np.sqrt(star) * s)) | on_boundary
    sign = np.where(np.einsum("ij,ij->i", WV, N_area) < 0, -1.0, 1.0)
    N_H = unit_vectors(sign[:, None] * WV, flat)
    return np.where(flat[:, None], N_area, N_H)


# -- public functions ------------------------------------------------------------------


@mesh_function
def face_normals(V: ArrayLike, F: ArrayLike, *, degenerate: Degenerate = "mollify") -> FloatArray:
    r"""Unit normal of every triangle (the discrete Gauss map), dimensionless.

    .. math::

        N_{ijk} = \frac{(p_j - p_i) \times (p_k - p_i)}
                       {\lVert (p_j - p_i) \times (p_k - p_i) \rVert}

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles; the normal follows the right-hand rule of the corner order.
    degenerate : {"mollify", "raise", "drop"}
        Policy for faces of zero area (to within rounding), which have no
        direction: ``"mollify"`` (default) and ``"drop"`` give them the zero
        vector; ``"raise"`` raises.

    Returns
    -------
    N : (m, 3) numpy.ndarray of float64
        Unit rows, except zero rows for zero-area faces. Outward on the
        closed shapes of :mod:`ddgkit.shapes`. Invariant under translation
        and scaling, rotated with the mesh.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed (names the face or vertex).
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.
    ParameterError
        On an unknown ``degenerate`` policy.

    See Also
    --------
    vertex_normals, face_areas

    Notes
    -----
    Thesis: Def. 3.4.3 and Sec. 3.6.1 (the discrete Gauss map). The cross
    product is taken in a frame scaled by an exact power of two, so the
    result does not overflow or underflow for extreme coordinates.

    Examples
    --------
    >>> V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]]
    >>> face_normals(V, [[0, 1, 2], [0, 3, 1]]).tolist()   # the second face is flat
    [[0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]
    """
    Vv, Ff = as_mesh(V, F)
    return face_normals_unchecked(Vv, Ff, degenerate)


@mesh_function
def vertex_normals(
    V: ArrayLike,
    F: ArrayLike,
    *,
    weighting: NormalWeighting = "area",
    degenerate: Degenerate = "mollify",
) -> FloatArray:
    r"""Unit normal at every vertex, a weighted average of face normals; dimensionless.

    .. math::

        N_i = \frac{\sum_{f \ni i} w_{f,i} \, N_f}{\lVert \sum_{f \ni i} w_{f,i} \, N_f \rVert}

    with weights chosen by ``weighting``:

    ``"area"`` (default)
        ``w = A_f``, the face area. Then :math:`\sum_f A_f N_f` is the vector
        area of the vertex star, so this is also the direction of
        :func:`vertex_vector_areas` (thesis Sec. 3.4).
    ``"vector_area"``
        The normalised sum of the raw face vector areas
        :math:`\tfrac12 (p_j - p_i) \times (p_k - p_i)`. In exact arithmetic
        this is the *same* vector as ``"area"`` (``A_f N_f`` is the face
        vector area); the two differ only in rounding. It is provided under
        the name SCOPE S9 uses; :func:`vertex_vector_areas` returns the
        un-normalised integrated vector area.
    ``"angle"``
        ``w = theta_{f,i}``, the corner angle (Thuermer and Wuethrich 1998):
        independent of how the star is triangulated.
    ``"mean_curvature"``
        The direction of :math:`(W V)_i = 2 H_i N_i A_i`, flipped where
        needed to agree with the area normal (so it is outward also where
        ``H < 0``). Where :math:`|(WV)_i| \le 10^{-8} \sqrt{A_\mathrm{star}}`
        (the star is flat to rounding and ``W V`` has no reliable direction)
        and at boundary vertices (where ``W V`` carries a tangential term
        from the boundary) the area normal is used instead.
    ``"uniform"``
        ``w = 1`` (Gouraud): every incident face counts the same.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    weighting : {"area", "vector_area", "angle", "mean_curvature", "uniform"}
        Which weights.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces: under ``"mollify"`` and ``"drop"`` they
        have zero normal and contribute nothing; ``"raise"`` raises. It also
        selects the metric used for the ``"angle"`` and ``"mean_curvature"``
        weights (see :mod:`ddgkit.geometry.metric`).

    Returns
    -------
    N : (n, 3) numpy.ndarray of float64
        Unit rows. A vertex that no face uses, or whose weighted sum is
        zero to rounding, gets the zero vector: one relative threshold for
        every weighting, :math:`\lVert \sum_f w_{f,i} N_f \rVert \le
        10^{-12} \sum_f \lVert w_{f,i} N_f \rVert` (``ZERO_SUM_RTOL``), so
        that the terms' cancellation noise (a triangle present with both
        orientations leaves ~1e-17) is not normalised into a direction. (With
        ``"mean_curvature"`` this applies to the area normal it falls back
        to.) Outward on the closed shapes of :mod:`ddgkit.shapes`.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.
    ParameterError
        On an unknown ``weighting`` or ``degenerate``.

    See Also
    --------
    face_normals, vertex_vector_areas, mean_curvature_normal

    Notes
    -----
    Thesis: Sec. 3.4 ("Discrete vertex normal") derives the vector-area
    normal from :math:`\int_{C_i} N \, dA`; SCOPE S9 lists the four
    weightings. Accuracy against the exact normal of a torus (``R = 1,
    r = 0.8``, 48 x 24 and 96 x 48 vertices), largest error: ``"area"``
    0.87 and 0.23 degrees, ``"angle"`` 0.31 and 0.08, ``"uniform"`` 0.16 and
    0.04 (on this regular grid). ``"mean_curvature"`` is as good where
    ``|H|`` is large but poor near the curves where ``H = 0`` (4.5 and 5.6
    degrees: ``W V`` is small there and does not converge in direction), so
    prefer ``"angle"`` unless the normal must be that of ``W V``. These
    errors are second order only because the torus grid is regular: on
    icospheres (subdivisions 2, 3, 4), whose valence-5 vertices break the
    symmetry, every weighting is first order (largest error ``"area"``
    1.35, 0.68, 0.34 degrees; ``"angle"`` 0.60, 0.30, 0.15).

    References
    ----------
    .. [1] G. Thuermer, C. A. Wuethrich. Computing vertex normals from
           polygonal facets. Journal of Graphics Tools 3(1), 1998.
    .. [2] K. Crane. Discrete differential geometry: an applied introduction.
           Lecture notes, Carnegie Mellon University, 2018 (Sec. 5.3).

    Examples
    --------
    A square pyramid without its base: the apex normal points straight up.

    >>> V = [[0, 0, 1], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]]
    >>> F = [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]]
    >>> (vertex_normals(V, F)[0].round(12) + 0.0).tolist()
    [0.0, 0.0, 1.0]
    """
    as_option(weighting, _WEIGHTINGS, "weighting")
    as_option(degenerate, DEGENERATE_CHOICES, "degenerate")
    Vv, Ff = as_mesh(V, F)
    return vertex_normals_unchecked(Vv, Ff, weighting, degenerate)


@mesh_function
def vertex_vector_areas(V: ArrayLike, F: ArrayLike) -> FloatArray:
    r"""Vector area of each vertex's barycentric dual cell (integrated: units of area).

    .. math::

        \mathbf{A}_i = \int_{C_i} N \, dA
                     = \frac13 \sum_{f \ni i} A_f N_f
                     = \frac16 \sum_{f = (i, j, k)} (p_j - p_i) \times (p_k - p_i)

    (thesis Sec. 3.4, with :math:`C_i` the barycentric cell: each face gives
    a third of its vector area to each corner).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.

    Returns
    -------
    A : (n, 3) numpy.ndarray of float64
        Integrated, units of length squared. ``|A_i|`` is at most the
        barycentric vertex area, with equality exactly where the star is
        flat; its direction is the ``"area"`` / ``"vector_area"`` vertex
        normal. Zero at vertices no face uses. On a closed mesh the rows
        sum to the zero vector (the total vector area of a closed surface).

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.

    See Also
    --------
    vertex_normals, vertex_areas

    Notes
    -----
    Thesis: Sec. 3.4. Its closing form
    :math:`\tfrac16 \sum_{jk} p_j \times p_k`, summed over the edges ``jk`` of
    the link of an *interior* vertex ``i``, is the same vector (the terms in
    :math:`p_i` telescope around the closed link); at a boundary vertex the
    link is open and only the form above is correct.

    Examples
    --------
    >>> V = [[0, 0, 0], [3, 0, 0], [0, 3, 0]]
    >>> vertex_vector_areas(V, [[0, 1, 2]]).tolist()      # area 4.5, a third each
    [[0.0, 0.0, 1.5], [0.0, 0.0, 1.5], [0.0, 0.0, 1.5]]
    """
    Vv, Ff = as_mesh(V, F)
    C, s, _ = face_cross_unit(Vv, Ff)
    # summed in the unit frame and scaled once: no inf - inf between overflowed terms
    per = C / 6.0
    out = _scatter_rows(np.repeat(per[:, None, :], 3, axis=1), Ff, Vv.shape[0])
    return rescale(out, s, 2, "vector areas")
