"""Intrinsic geometry from edge lengths (SCOPE S11) and the degenerate-input policy.

Everything in ddgkit that depends only on the metric (areas, angles,
cotangents, the cotan Laplacian, angle defects) is computed from the per-face
edge lengths ``l`` of shape ``(m, 3)``, column ``k`` being the length of the
edge opposite corner ``k``. The ``(V, F)`` functions are thin wrappers that
measure ``l`` first, so the extrinsic and intrinsic routes agree to rounding.

Scale. Lengths are measured in a frame scaled by an exact power of two
(``_unit_lengths``), so squaring never overflows or underflows for
coordinates anywhere from 1e-300 to 1e300; dimensionless results (angles,
cotangents) are then bit-for-bit those of a unit-size copy of the mesh.

Degenerate triangles. A triangle whose lengths (nearly) violate the triangle
inequality has no well-defined angles or cotangents. Every metric function
takes ``degenerate=``:

``"mollify"`` (default)
    Intrinsic mollification (Sharp and Crane 2020): add the smallest
    ``delta >= 0`` to *every* edge length so that each triangle satisfies
    ``l_i + l_j - l_k >= eps`` with ``eps = 1e-6 *`` mean edge length (here:
    ``DEFAULT_MOLLIFY_FACTOR``). When no triangle is that close to degenerate
    ``delta = 0`` and the mesh is left exactly unchanged. Lengths measured
    from positions can violate the triangle inequality only by rounding, so
    there ``delta <= eps`` (plus rounding). Lengths given directly to an
    ``*_intrinsic`` function may violate it by any amount, and then
    ``delta`` is as large as the worst violation and changes *every* face
    (one face ``[1, 1, 3]`` beside an equilateral unit face adds ``delta ~ 1``
    and quadruples that face's area). Such input is not a metric: check it
    with :func:`check_triangle_inequality` or pass ``degenerate="raise"``.
``"raise"``
    Raise :class:`~ddgkit.errors.DegenerateError` naming the first face
    whose area is zero to within rounding: below ``1e-12`` of its squared
    longest side, or, for a flat cap (apex on the opposite side, where
    Heron's formula on rounded lengths leaves a spurious ~1e-8), with
    triangle-inequality slack within 8 ulps of the longest side.
``"drop"``
    Treat degenerate faces as absent: they contribute nothing (zero area,
    zero cotangent weight, no angle).
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import numpy as np

from .._kernels.scale import mollification_increment, pow2_scale
from .._typing import ArrayLike, BoolArray, FloatArray, IndexArray
from .._validate import as_lengths, as_mesh, as_option, as_positive, mesh_function
from ..errors import DegenerateError, MeshError
from ..mesh.edges import edge_topology_unchecked

__all__ = [
    "Degenerate",
    "DEGENERATE_CHOICES",
    "DEFAULT_MOLLIFY_FACTOR",
    "face_edge_lengths",
    "edge_lengths",
    "triangle_inequality_violations",
    "check_triangle_inequality",
    "mollify_lengths",
    "mollification_delta",
    "ZERO_AREA_RTOL",
]

Degenerate = Literal["mollify", "raise", "drop"]
DEGENERATE_CHOICES: tuple[str, ...] = ("mollify", "raise", "drop")
#: mollification threshold, relative to the mean edge length (Sharp and Crane use 1e-6)
DEFAULT_MOLLIFY_FACTOR = 1e-6
#: a face counts as degenerate when its area, computed from a cross product
#: (normals), is below this fraction of its squared longest edge (~1e-12 rad);
#: the library's one zero-area tolerance
ZERO_AREA_RTOL = 1e-12
#: lengths-based test (``"raise"``/``"drop"``), second part: a flat cap (apex on
#: the opposite side) has triangle-inequality slack ``b + c - a`` of rounding
#: size, and Heron's formula on those rounded lengths then leaves a spurious
#: relative area up to ~sqrt(u) = 1e-8, far above ``ZERO_AREA_RTOL``; such a
#: face is degenerate when its slack is below this many ulps of its longest side
#: (lengths rounded to nearest make ~1 ulp; it flags caps of height < ~3e-8 a).
#: Needles (one short side) keep an accurate area and are judged by the area.
_SLACK_ULPS = 8.0


class Metric(NamedTuple):
    """Per-face lengths in a unit frame (internal)."""

    lengths: FloatArray
    """(m, 3) lengths divided by ``scale`` (after the degenerate policy)."""
    scale: float
    """Exact power of two; physical length = ``lengths * scale``."""
    keep: BoolArray
    """(m,) False for faces dropped by ``degenerate="drop"``."""




def rescale(x: FloatArray, s: float, power: int, what: str = "areas") -> FloatArray:
    """``x * s**power`` for unit-frame values ``x`` and the exact power of two ``s``.

    Multiplies by ``s`` one factor at a time (each step exact unless it over-
    or underflows), so ``s**power`` itself is never formed. Underflow rounds
    towards 0 like any float operation; overflow raises :class:`MeshError`
    rather than return ``inf``: ddgkit never returns NaN or inf silently.
    A building block (not user API).

    Parameters
    ----------
    x : array_like of float
        Values measured in the frame of a :class:`Metric` (``Metric.scale``).
    s : float
        That frame's scale, an exact power of two.
    power : int
        The dimension of ``x`` as a power of length (2 for areas, -1 for
        mean curvature, -2 for Gaussian curvature).
    what : str
        What ``x`` is, for the overflow message.

    Returns
    -------
    numpy.ndarray of float64
        ``x`` in units of the input (``x`` itself when ``s == 1`` or
        ``power == 0``), O(|power| size(x)).

    Raises
    ------
    MeshError
        If the result overflows float64 where ``x`` is finite.
    """
    x = np.asarray(x, dtype=np.float64)
    if s == 1.0 or power == 0:
        return x
    f = s if power > 0 else 1.0 / s
    with np.errstate(over="ignore", under="ignore"):
        out = x * f
        for _ in range(abs(power) - 1):
            out *= f
    if not np.isfinite(out).all() and np.isfinite(x).all():
        k = int(np.round(np.log2(s)))
        raise MeshError(
            f"{what} of this mesh overflow float64 (length scale 2**{k}); rescale the "
            "coordinates (or lengths) towards 1"
        )
    return out


#: ``NEXT[k] = (k + 1) % 3`` and ``PREV[k] = (k + 2) % 3``: corner ``k``'s opposite side
#: joins corners ``NEXT[k]`` and ``PREV[k]`` (index arrays for per-face columns)
NEXT = np.array([1, 2, 0])
PREV = np.array([2, 0, 1])


def unit_scale_norms(D: FloatArray) -> tuple[FloatArray, float]:
    """Norms over axis 0 of coordinate-major differences, in a power-of-two frame.

    A building block (not user API): the one summation order every edge
    length in ddgkit shares.

    Parameters
    ----------
    D : (3, ...) numpy.ndarray of float64
        Finite coordinate differences, coordinate first (already validated);
        divided by the scale in place.

    Returns
    -------
    norms : (...) numpy.ndarray of float64
        ``|D[:, i]|`` divided by ``s``.
    s : float
        The exact power of two; physical norm = ``norms * s``. O(size(D)).
    """
    s = pow2_scale(max(float(D.max()), -float(D.min())))
    if s != 1.0:
        D /= s  # exact: s is a power of two
    sq = D[0] * D[0]  # fixed summation order, shared by every caller
    sq += D[1] * D[1]
    sq += D[2] * D[2]
    return np.sqrt(sq, out=sq), s


def _unit_lengths(V: FloatArray, F: IndexArray) -> tuple[FloatArray, float, float]:
    """``(l, s, slack)``: (m, 3) side lengths in a frame scaled by an exact power of two.

    One compiled pass for the scale probe and one for the lengths and their
    least triangle-inequality slack ``min(l_{k+1} + l_{k+2} - l_k)``, O(m).
    """
    from .._kernels import geometry as g

    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)
    s = pow2_scale(g.max_abs_side(V, F))
    l = np.empty((F.shape[0], 3))
    slack = g.side_lengths(V, F, s, l)
    return l, s, float(slack)


def _sorted_desc(l: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Columns of (m, 3) ``l`` sorted per row, a >= b >= c (exact min/max network)."""
    x, y, z = l[:, 0], l[:, 1], l[:, 2]
    lo = np.minimum(x, y)
    hi = np.maximum(x, y)
    return np.maximum(hi, z), np.maximum(lo, np.minimum(hi, z)), np.minimum(lo, z)


def _twice_area_unit(l: FloatArray) -> FloatArray:
    """Twice the triangle area from side lengths, Kahan's stable Heron formula.

    Non-negative; zero where the lengths violate the triangle inequality.
    """
    a, b, c = _sorted_desc(l)
    prod = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c))
    return 0.5 * np.sqrt(np.maximum(prod, 0.0))


def degenerate_mask(l: FloatArray) -> BoolArray:
    """Faces whose side lengths give zero area to within rounding (not user API).

    Parameters
    ----------
    l : (m, 3) numpy.ndarray of float64
        Validated side lengths in a unit frame (divided by a power of two
        near their largest), column ``k`` opposite corner ``k``.

    Returns
    -------
    bad : (m,) numpy.ndarray of bool
        Kahan-Heron area below ``ZERO_AREA_RTOL`` of the squared longest
        side, or triangle-inequality slack within 8 ulps of it (a flat cap);
        the test of ``degenerate="raise"`` and ``"drop"``, O(m).
    """
    twice = _twice_area_unit(l)
    if not l.size:
        return twice <= 0
    a, b, c = _sorted_desc(l)
    slack = c - (a - b)  # the least of the three slacks, Kahan's ordering
    flat = slack <= _SLACK_ULPS * np.finfo(np.float64).eps * a
    return (twice <= 2 * ZERO_AREA_RTOL * a * a) | flat


def _delta(mean: float, lowest: float, factor: float = DEFAULT_MOLLIFY_FACTOR) -> float:
    """The mollification increment ``max(0, factor * mean - lowest)`` (mean length, least slack).

    The one formula of :func:`mollification_delta`, shared with the compiled
    sweeps (``ddgkit._kernels.scale.mollification_increment``).
    """
    return mollification_increment(mean, lowest, factor)


def mollification_delta(lengths: FloatArray, factor: float = DEFAULT_MOLLIFY_FACTOR) -> float:
    """The uniform length increment of intrinsic mollification (Sharp and Crane 2020).

    ``delta = max(0, max_f max_k (eps - (l_{k+1} + l_{k+2} - l_k)))`` with
    ``eps = factor * mean(l)``: adding ``delta`` to every length makes every
    triangle satisfy the strict triangle inequality by at least ``eps``
    (each of the three slacks grows by exactly ``delta``).

    ``mean(l)`` is the mean of the ``3 m`` per-face lengths, so an interior
    edge counts twice and a boundary edge once; geometry-central averages
    over unique edges. The two differ only on meshes with boundary, by a
    factor close to 1, which moves ``eps`` (a tolerance) and not the method.

    Parameters
    ----------
    lengths : (m, 3) numpy.ndarray of float
        Per-face edge lengths (already validated).
    factor : float
        ``eps`` relative to the mean edge length.

    Returns
    -------
    delta : float
        Zero when no triangle is within ``eps`` of degenerate.

    Examples
    --------
    >>> mollification_delta(np.array([[1.0, 1.0, 1.0]]))
    0.0
    >>> mollification_delta(np.array([[2.0, 1.0, 1.0]])) > 0
    True
    """
    if lengths.size == 0:
        return 0.0
    slack = lengths[:, NEXT] + lengths[:, PREV] - lengths
    return _delta(float(np.mean(lengths)), float(slack.min()), factor)


def _apply_policy(l: FloatArray, degenerate: str) -> tuple[FloatArray, BoolArray]:
    keep = np.ones(l.shape[0], dtype=bool)
    if l.shape[0] == 0:
        return l, keep
    if degenerate == "mollify":
        delta = mollification_delta(l)
        if delta > 0:
            l = l + delta
        return l, keep
    bad = degenerate_mask(l)
    if degenerate == "raise":
        if bad.any():
            f = int(np.flatnonzero(bad)[0])
            raise DegenerateError(
                f"face {f} has zero area (side lengths {l[f].tolist()} in units of the mesh "
                "scale); its angles and cotangents are undefined. Use degenerate='mollify' "
                "(the default) or 'drop'",
                face=f,
            )
        return l, keep
    # drop
    return l, ~bad


def metric_unchecked(V: FloatArray, F: IndexArray, degenerate: str) -> Metric:
    """Unit-frame side lengths of a validated mesh, degenerate policy applied (not user API).

    The lengths and the least triangle-inequality slack come from one
    compiled pass over the faces, O(m); the policy (mollify / raise / drop)
    is applied here.

    Parameters
    ----------
    V : (n, 3) numpy.ndarray of float64
        Validated vertex positions (``ddgkit._validate.as_mesh``).
    F : (m, 3) numpy.ndarray of int64
        Validated triangles; not checked here.
    degenerate : {"mollify", "raise", "drop"}
        The policy (this one is checked).

    Returns
    -------
    Metric
        Lengths divided by an exact power of two ``scale``, and ``keep``.

    Raises
    ------
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.
    """
    as_option(degenerate, DEGENERATE_CHOICES, "degenerate")
    from .._kernels import topology as t

    m = F.shape[0]
    if m == 0:
        return Metric(np.zeros((0, 3)), 1.0, np.ones(0, dtype=bool))
    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)
    if degenerate == "mollify":
        # one gather of the positions (the scale probe and the lengths together),
        # the lengths scaled afterwards, exactly (the kernels' scaled_policy)
        l = np.empty((m, 3))
        big, tiny, slack = t.measure_faces(V, F, l)
        policy = t.scaled_policy(l, big, tiny, slack, DEFAULT_MOLLIFY_FACTOR)
        if policy is not None:
            inv, delta = policy
            l *= inv  # a power of two: exact
            if delta > 0:
                l = l + delta
            return Metric(l, 1.0 / inv, np.ones(m, dtype=bool))
    l, s, slack = _unit_lengths(V, F)
    if degenerate == "mollify":
        delta = _delta(float(np.mean(l)), slack)
        if delta > 0:
            l = l + delta
        return Metric(l, s, np.ones(m, dtype=bool))
    l, keep = _apply_policy(l, degenerate)
    return Metric(l, s, keep)


#: lengths that break the triangle inequality by more than this fraction of the mean
#: length are not a (nearly degenerate) metric but wrong input; mollifying them would
#: silently inflate every other triangle, so ``"mollify"`` refuses them
_GROSS_VIOLATION_RTOL = 1e-8


def metric_intrinsic_unchecked(lengths: FloatArray, degenerate: str) -> Metric:
    """Unit-frame :class:`Metric` of validated side lengths (not user API).

    Parameters
    ----------
    lengths : (m, 3) numpy.ndarray of float64
        Validated per-face lengths (``ddgkit._validate.as_lengths``),
        column ``k`` opposite corner ``k``.
    degenerate : {"mollify", "raise", "drop"}
        The policy (this one is checked).

    Returns
    -------
    Metric
        ``lengths`` divided by an exact power of two near their largest,
        after the policy; O(m).

    Raises
    ------
    DegenerateError
        With ``"raise"`` on a zero-area face, and with ``"mollify"`` on a face
        that breaks the triangle inequality by more than 1e-8 of the mean length.
    """
    as_option(degenerate, DEGENERATE_CHOICES, "degenerate")
    s = pow2_scale(float(lengths.max())) if lengths.size else 1.0
    l = lengths / s
    if degenerate == "mollify" and l.size:
        # one slack array serves the gross-violation check and the mollification
        # (mollification_delta computes the same array: bitwise the same delta)
        slack = l[:, NEXT] + l[:, PREV] - l  # l_{k+1} + l_{k+2} - l_k
        lowest = float(slack.min())
        mean = float(np.mean(l))
        if lowest < -_GROSS_VIOLATION_RTOL * mean:
            gross = slack.min(axis=1) < -_GROSS_VIOLATION_RTOL * mean
            f = int(np.flatnonzero(gross)[0])
            raise DegenerateError(
                f"face {f} violates the triangle inequality (lengths {lengths[f].tolist()}); "
                "such lengths are not a metric. Mollification only repairs faces that are "
                "nearly degenerate; use degenerate='drop' to leave the face out",
                face=f,
            )
        delta = _delta(mean, lowest)
        if delta > 0:
            l = l + delta
        return Metric(l, s, np.ones(l.shape[0], dtype=bool))
    l, keep = _apply_policy(l, degenerate)
    return Metric(l, s, keep)


@mesh_function
def face_edge_lengths(V: ArrayLike, F: ArrayLike) -> FloatArray:
    """Lengths of the three sides of every triangle.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.

    Returns
    -------
    lengths : (m, 3) numpy.ndarray of float64
        ``lengths[f, k]`` is the length of the side opposite corner ``k``,
        ``|V[F[f, k+2]] - V[F[f, k+1]]|``. Units of ``V``. This is the input
        of every ``*_intrinsic`` function.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed (names the face or vertex).

    Examples
    --------
    >>> V = [[0, 0, 0], [3, 0, 0], [0, 4, 0]]
    >>> face_edge_lengths(V, [[0, 1, 2]]).tolist()
    [[5.0, 4.0, 3.0]]
    """
    Vv, Ff = as_mesh(V, F)
    l, s, _ = _unit_lengths(Vv, Ff)
    return l * s


@mesh_function
def edge_lengths(V: ArrayLike, F: ArrayLike) -> FloatArray:
    """Length of every edge, in the global edge order of :func:`ddgkit.edges`.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.

    Returns
    -------
    lengths : (e,) numpy.ndarray of float64
        Units of ``V``.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.

    Examples
    --------
    >>> V = [[0, 0, 0], [3, 0, 0], [0, 4, 0]]
    >>> edge_lengths(V, [[0, 1, 2]]).tolist()   # edges (0,1), (0,2), (1,2)
    [3.0, 4.0, 5.0]
    """
    Vv, Ff = as_mesh(V, F)
    t = edge_topology_unchecked(Ff, Vv.shape[0])
    if t.E.shape[0] == 0:
        return np.zeros(0)
    # same kernel as face_edge_lengths, so the two agree bitwise
    VT = np.ascontiguousarray(Vv.T)
    l, s = unit_scale_norms(np.take(VT, t.E[:, 1], axis=1) - np.take(VT, t.E[:, 0], axis=1))
    return l * s


def mean_edge_length(V: ArrayLike, F: ArrayLike) -> float:
    """Mean length of the unique edges (each edge counted once), O(m).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.

    Returns
    -------
    h : float
        ``mean(edge_lengths(V, F))`` in units of ``V``; 0.0 for a mesh without faces.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.

    Examples
    --------
    >>> mean_edge_length([[0, 0, 0], [3, 0, 0], [0, 4, 0]], [[0, 1, 2]])
    4.0
    """
    l = edge_lengths(V, F)
    return float(np.mean(l)) if l.size else 0.0


def triangle_inequality_violations(
    lengths: ArrayLike, F: ArrayLike, *, n_vertices: int
) -> IndexArray:
    """Faces whose side lengths fail the strict triangle inequality.

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles (checked against ``n_vertices``).
    n_vertices : int
        Number of vertices.

    Returns
    -------
    faces : (k,) numpy.ndarray of int64
        Indices of faces with ``l_i >= l_j + l_k`` for some side (zero area
        to within rounding), in increasing order.

    Raises
    ------
    MeshError
        If the arrays are malformed or a length is negative or not finite.

    Examples
    --------
    >>> triangle_inequality_violations([[1, 1, 1], [2, 1, 1]], [[0, 1, 2], [0, 2, 3]],
    ...                                n_vertices=4).tolist()
    [1]
    """
    l, _ = as_lengths(lengths, F, n_vertices)
    if l.size == 0:
        return np.zeros(0, dtype=np.int64)
    s = pow2_scale(float(l.max()))
    return np.flatnonzero(degenerate_mask(l / s)).astype(np.int64)


def check_triangle_inequality(lengths: ArrayLike, F: ArrayLike, *, n_vertices: int) -> None:
    """Raise if some face's side lengths fail the strict triangle inequality.

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices.

    Returns
    -------
    None

    Raises
    ------
    DegenerateError
        Naming the first violating face (``.face``) and its lengths.

    Examples
    --------
    >>> check_triangle_inequality([[3, 4, 5]], [[0, 1, 2]], n_vertices=3)
    >>> check_triangle_inequality([[1, 1, 3]], [[0, 1, 2]], n_vertices=3)
    Traceback (most recent call last):
    ...
    ddgkit.errors.DegenerateError: face 0 violates the triangle inequality: lengths [1.0, 1.0, 3.0]
    """
    l, _ = as_lengths(lengths, F, n_vertices)
    bad = triangle_inequality_violations(l, F, n_vertices=n_vertices)
    if bad.size:
        f = int(bad[0])
        raise DegenerateError(
            f"face {f} violates the triangle inequality: lengths {l[f].tolist()}", face=f
        )


def mollify_lengths(
    lengths: ArrayLike,
    F: ArrayLike,
    *,
    n_vertices: int,
    factor: float = DEFAULT_MOLLIFY_FACTOR,
) -> tuple[FloatArray, float]:
    r"""Intrinsic mollification of edge lengths (Sharp and Crane 2020).

    .. math::

        \tilde l = l + \delta, \qquad
        \delta = \max\Bigl(0,\ \max_{f,k}\ \varepsilon - (l_{k+1} + l_{k+2} - l_k)\Bigr),
        \qquad \varepsilon = \text{factor} \cdot \bar l .

    Adding one constant to every edge keeps the per-face lengths of a shared
    edge equal, so the result is again a valid discrete metric. ``delta``
    is at most ``eps`` for lengths of a real (Euclidean) triangulation; for
    lengths that violate the triangle inequality by more, it equals the
    worst violation plus ``eps`` and changes every face accordingly, so
    compare ``delta`` with ``eps`` (or call :func:`check_triangle_inequality`)
    when the lengths come from elsewhere.

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Per-face side lengths, column ``k`` opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices.
    factor : float
        ``eps`` relative to the mean length ``l-bar`` (default ``1e-6``).

    Returns
    -------
    lengths : (m, 3) numpy.ndarray of float64
        Mollified lengths (the input, copied, when ``delta == 0``).
    delta : float
        The increment added, in units of the lengths.

    Raises
    ------
    MeshError
        If the arrays are malformed.

    References
    ----------
    .. [1] N. Sharp, K. Crane. A Laplacian for nonmanifold triangle meshes.
           Computer Graphics Forum 39(5), 2020 (Sec. 4.5).

    Examples
    --------
    >>> l, d = mollify_lengths([[3, 4, 5]], [[0, 1, 2]], n_vertices=3)
    >>> d
    0.0
    >>> l, d = mollify_lengths([[1, 1, 2]], [[0, 1, 2]], n_vertices=3)
    >>> bool(d > 0 and l[0, 0] + l[0, 1] > l[0, 2])
    True
    """
    l, _ = as_lengths(lengths, F, n_vertices)
    fac = as_positive(factor, "factor")
    d = mollification_delta(l, fac)
    return (l + d if d > 0 else l), d
