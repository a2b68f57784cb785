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
    Intrinsic mollification (Sharp and Crane 2020), applied locally. Only a
    face that ``"raise"`` would refuse (see below) is mended, by lengthening
    its three sides so that each triangle-inequality slack is at least
    ``eps_f = 1e-6 *`` its own longest side (``DEFAULT_MOLLIFY_FACTOR``). The
    faces to mend are grouped into clusters that share edges, and every edge
    of a cluster gets the one increment ``delta_C = max_f (eps_f - slack_f)``
    of its worst face: all three slacks of a cluster face grow by exactly
    ``delta_C``, and the two faces on either side of an edge still agree on
    its length (the result is again a discrete metric). A healthy face beside
    a cluster sees one or two of its sides lengthened by ``delta_C``; if that
    makes it degenerate it joins the cluster (a few rounds; after 32, one
    increment for every edge of the mesh, as in the paper). So a mesh that
    ``"raise"`` accepts is returned exactly unchanged, whatever the spread of
    its edge lengths, and a sliver is mended at its own scale, not at the
    mesh's. (Sharp and Crane add one ``delta`` to *every* edge, with ``eps``
    relative to the mean edge length; on a thin tube, radius 1e-8 and length
    1, that erased the short edges: the median ``2 r H`` was 0.05 instead of
    1.) Lengths given directly to an ``*_intrinsic`` function that break the
    triangle inequality by more than ``1e-8`` of the face's longest side are
    not a metric and are refused (:class:`~ddgkit.errors.DegenerateError`).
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

from .._kernels.scale import pow2_scale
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
#: mollification's least slack, relative to the longest side of the face it mends
#: (Sharp and Crane use 1e-6 of the mean edge length)
DEFAULT_MOLLIFY_FACTOR = 1e-6
#: rounds of the cluster growth of mollification before the uniform increment
_MEND_ROUNDS = 32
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
    big = g.max_abs_side(V, F)
    if not np.isfinite(big):
        raise_side_overflow(V, F)
    s = pow2_scale(big)
    l = np.empty((F.shape[0], 3))
    slack = g.side_lengths(V, F, s, l)
    return l, s, float(slack)


def raise_side_overflow(V: FloatArray, F: IndexArray) -> None:
    """Raise :class:`MeshError` naming the first face whose corners differ by over 1.8e308."""
    with np.errstate(over="ignore", invalid="ignore"):
        P = V[F]  # (m, 3, 3)
        D = np.abs(P[:, [1, 2, 0]] - P)
    f = int(np.flatnonzero(~np.isfinite(D).all(axis=(1, 2)))[0])
    raise MeshError(
        f"face {f} {F[f].tolist()} has corners whose coordinates differ by more than "
        "float64 can hold (1.8e308); rescale the coordinates towards 1",
        face=f,
    )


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


def _slack(l: FloatArray) -> FloatArray:
    """(m, 3) triangle-inequality slacks ``l_{k+1} + l_{k+2} - l_k``."""
    return l[:, NEXT] + l[:, PREV] - l


def _face_increments(l: FloatArray, factor: float) -> FloatArray:
    """(m,) ``max(0, factor * longest - least slack)``: what each face alone would need."""
    if not l.size:
        return np.zeros(0)
    return np.maximum(0.0, factor * l.max(axis=1) - _slack(l).min(axis=1))


def _needs_mending(l: FloatArray) -> BoolArray:
    """Faces that ``degenerate="raise"`` refuses; the mask is only evaluated where near."""
    from .._kernels import topology as t

    bad = np.zeros(l.shape[0], dtype=bool)
    if not l.size:
        return bad
    near = t.near_faces(np.ascontiguousarray(l))  # a superset: the mask decides
    if near.size:
        bad[near] = degenerate_mask(l[near])
    return bad


def _near_edges(F: IndexArray, n: int, bad: BoolArray) -> tuple[IndexArray, IndexArray, int]:
    """The faces that can share an edge with a ``bad`` face, and local ids of their sides.

    Returns ``(faces, FE, n_edges)``, ``FE[i, k]`` the side opposite corner ``k``
    of ``faces[i]``. A face sharing an edge with a bad face has two corners among the bad faces'
    vertices, so only those faces are looked at: one compiled O(m) pass for that mask,
    then a sort of their sides' vertex pairs, instead of the whole mesh's edge table.
    """
    from .._kernels import topology as t

    mark = np.zeros(n, dtype=bool)
    mark[F[bad].ravel()] = True
    faces = t.faces_with_marked_side(F, mark)
    G = F[faces]
    a, b = G[:, NEXT], G[:, PREV]  # the ends of the side opposite each corner
    keys = np.minimum(a, b) * np.int64(n) + np.maximum(a, b)
    uniq, inverse = np.unique(keys.ravel(), return_inverse=True)
    return faces, inverse.reshape(-1, 3), int(uniq.size)


def _cluster_increments(
    FE: IndexArray, n_edges: int, bad: BoolArray, inc: FloatArray, fallback: float
) -> FloatArray:
    """(e,) per-edge increment: the worst ``inc`` of each edge-connected cluster of ``bad``."""
    from scipy.sparse import coo_array
    from scipy.sparse.csgraph import connected_components

    fb = np.flatnonzero(bad)
    k = fb.size
    fe = FE[fb].ravel()
    rows = np.repeat(np.arange(k), 3)
    G = coo_array((np.ones(3 * k, dtype=np.int8), (rows, k + fe)), shape=(k + n_edges,) * 2)
    _, label = connected_components(G, directed=False)
    worst = np.zeros(int(label.max()) + 1)
    np.maximum.at(worst, label[:k], inc[fb])
    worst[worst <= 0.0] = fallback
    d = np.zeros(n_edges)
    d[fe] = worst[label[k + fe]]
    return d


def mollify_unchecked(
    l: FloatArray, F: IndexArray, n: int, factor: float = DEFAULT_MOLLIFY_FACTOR
) -> tuple[FloatArray, float]:
    """Local intrinsic mollification of validated unit-frame lengths (not user API).

    The rule of the module docstring: the faces ``"raise"`` refuses, grouped
    in edge-connected clusters, each cluster's edges lengthened by its worst
    face's ``max(0, factor * longest - slack)``; faces spoiled by that join
    their cluster; after ``_MEND_ROUNDS`` rounds, one increment for every edge.

    Parameters
    ----------
    l : (m, 3) numpy.ndarray of float64
        Side lengths, column ``k`` opposite corner ``k`` (not modified).
    F : (m, 3) numpy.ndarray of int64
        Validated triangles: they say which sides are one edge.
    n : int
        Number of vertices.
    factor : float
        Least slack relative to the mended face's longest side.

    Returns
    -------
    lengths : (m, 3) numpy.ndarray of float64
        ``l`` itself when no face needs mending, else a mended copy.
    delta : float
        The largest increment given to an edge (0.0: nothing changed). One
        compiled O(m) pass, plus per round a compiled O(m) mask and
        a sort of the sides of the faces next to the mended ones.
    """
    bad = _needs_mending(l)
    if not bad.any():
        return l, 0.0
    # a cluster of zero-size faces has no scale of its own: the mesh's mean length
    # (zero for a mesh collapsed to a point, which stays as it is)
    fallback = factor * float(np.mean(l))
    for _ in range(_MEND_ROUNDS):
        faces, FE, n_edges = _near_edges(F, n, bad)
        lf = l[faces]
        inc = _face_increments(lf, factor)
        d = _cluster_increments(FE, n_edges, bad[faces], inc, fallback)
        dl = d[FE]
        lmf = lf + dl
        touched = np.flatnonzero((dl > 0).any(axis=1) & ~bad[faces])
        spoiled = touched[_needs_mending(lmf[touched])]
        if not spoiled.size:
            delta = float(d.max())
            if delta <= 0:
                return l, 0.0
            lm = l.copy()
            lm[faces] = lmf
            return lm, delta
        bad[faces[spoiled]] = True
    delta = max(float(_face_increments(l[bad], factor).max()), fallback)
    return l + delta, delta


def mollification_delta(lengths: FloatArray, factor: float = DEFAULT_MOLLIFY_FACTOR) -> float:
    """The largest per-face increment of (local) intrinsic mollification.

    ``delta = max_f (factor * max_k l_k - min_k (l_{k+1} + l_{k+2} - l_k))``
    over the faces that ``degenerate="raise"`` refuses, 0.0 when there are
    none: lengthening the three sides of face ``f`` by its own term makes
    its least slack ``factor`` times its longest side. Faces are taken alone
    here; :func:`mollify_lengths` gives every edge of a cluster of such faces
    the largest term of the cluster (so this is the largest increment it
    adds unless lengthening a shared edge spoils a neighbouring face).

    Parameters
    ----------
    lengths : (m, 3) numpy.ndarray of float
        Per-face edge lengths (already validated).
    factor : float
        Least slack relative to the face's longest side.

    Returns
    -------
    delta : float
        Zero when no face is degenerate.

    Examples
    --------
    >>> mollification_delta(np.array([[1.0, 1.0, 1.0]]))
    0.0
    >>> mollification_delta(np.array([[2.0, 1.0, 1.0]]))  # 1e-6 * 2 - 0
    2e-06
    """
    if lengths.size == 0:
        return 0.0
    lengths = np.asarray(lengths, dtype=np.float64)
    s = pow2_scale(float(lengths.max()))
    bad = _needs_mending(lengths / s)
    if not bad.any():
        return 0.0
    return float(_face_increments(lengths[bad], factor).max())


def _apply_policy(
    l: FloatArray, degenerate: str, F: IndexArray, n: int
) -> tuple[FloatArray, BoolArray]:
    keep = np.ones(l.shape[0], dtype=bool)
    if l.shape[0] == 0:
        return l, keep
    if degenerate == "mollify":
        return mollify_unchecked(l, F, n)[0], keep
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
        # the lengths scaled afterwards, exactly (the kernels' scaled_policy); taken
        # when no face is near degenerate, so mollification changes nothing
        l = np.empty((m, 3))
        big, tiny, margin = t.measure_faces(V, F, l)
        inv = t.scaled_policy(big, tiny, margin)
        if inv is not None:
            l *= inv  # a power of two: exact
            return Metric(l, 1.0 / inv, np.ones(m, dtype=bool))
        inv = t.scaled_policy(big, tiny, 1.0)
        if inv is not None:  # a face is near degenerate but the scale is safe: the
            l *= inv  # lengths are those of _unit_lengths (exact scaling); mend them
            return Metric(mollify_unchecked(l, F, V.shape[0])[0], 1.0 / inv,
                          np.ones(m, dtype=bool))
    l, s, _ = _unit_lengths(V, F)
    l, keep = _apply_policy(l, degenerate, F, V.shape[0])
    return Metric(l, s, keep)


#: lengths that break the triangle inequality by more than this fraction of the face's
#: longest side are not a (nearly degenerate) metric but wrong input; ``"mollify"``
#: refuses them rather than invent a triangle
_GROSS_VIOLATION_RTOL = 1e-8


def metric_intrinsic_unchecked(
    lengths: FloatArray, degenerate: str, F: IndexArray, n: int
) -> Metric:
    """Unit-frame :class:`Metric` of validated side lengths (not user API).

    Parameters
    ----------
    lengths : (m, 3) numpy.ndarray of float64
        Validated per-face lengths (``ddgkit._validate.as_lengths``),
        column ``k`` opposite corner ``k``.
    degenerate : {"mollify", "raise", "drop"}
        The policy (this one is checked).
    F : (m, 3) numpy.ndarray of int64
        The validated triangles (mollification lengthens whole edges).
    n : int
        Number of vertices.

    Returns
    -------
    Metric
        ``lengths`` divided by an exact power of two near their largest,
        after the policy; O(m).

    Raises
    ------
    DegenerateError
        With ``"raise"`` on a zero-area face, and with ``"mollify"`` on a face
        that breaks the triangle inequality by more than 1e-8 of its longest side.
    """
    as_option(degenerate, DEGENERATE_CHOICES, "degenerate")
    s = pow2_scale(float(lengths.max())) if lengths.size else 1.0
    l = lengths / s
    if degenerate == "mollify" and l.size:
        gross = _slack(l).min(axis=1) < -_GROSS_VIOLATION_RTOL * l.max(axis=1)
        if gross.any():
            f = int(np.flatnonzero(gross)[0])
            raise DegenerateError(
                f"face {f} violates the triangle inequality (lengths {lengths[f].tolist()}); "
                "such lengths are not a metric. Mollification only repairs faces that are "
                "nearly degenerate; use degenerate='drop' to leave the face out",
                face=f,
            )
    l, keep = _apply_policy(l, degenerate, F, n)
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
    return rescale(l, s, 1, "edge lengths")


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
    return edge_lengths_unchecked(Vv, Ff, edge_topology_unchecked(Ff, Vv.shape[0]).E)


def edge_lengths_unchecked(V: FloatArray, F: IndexArray, E: IndexArray) -> FloatArray:
    """:func:`edge_lengths` of a validated mesh whose edge table ``E`` is built (not user API).

    ``F`` only names a face in the overflow error.
    """
    if E.shape[0] == 0:
        return np.zeros(0)
    # same kernel as face_edge_lengths, so the two agree bitwise
    VT = np.ascontiguousarray(V.T)
    with np.errstate(over="ignore"):
        D = np.take(VT, E[:, 1], axis=1) - np.take(VT, E[:, 0], axis=1)
    if not np.isfinite(D).all():
        raise_side_overflow(V, F)
    l, s = unit_scale_norms(D)
    return rescale(l, s, 1, "edge lengths")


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
    Vv, Ff = as_mesh(V, F)
    return mean_edge_length_unchecked(Vv, Ff, edge_topology_unchecked(Ff, Vv.shape[0]).E)


def mean_edge_length_unchecked(V: FloatArray, F: IndexArray, E: IndexArray) -> float:
    """:func:`mean_edge_length` of a validated mesh with its edge table ``E`` (not user API)."""
    l = edge_lengths_unchecked(V, F, E)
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
    r"""Intrinsic mollification of edge lengths (Sharp and Crane 2020), local.

    .. math::

        \tilde l_e = l_e + \delta_C \ \text{for the edges } e \text{ of cluster } C,
        \qquad \delta_C = \max_{f \in C}\ \varepsilon_f - \min_k (l_{k+1} + l_{k+2} - l_k),
        \qquad \varepsilon_f = \text{factor} \cdot \max_k l_k ,

    where the clusters ``C`` are the edge-connected groups of the faces that
    ``degenerate="raise"`` refuses (zero area to within rounding); every
    other edge keeps its length. This is the default ``degenerate=``
    policy of every metric function (the rule in full, and how it differs
    from the paper's one increment for every edge, is in
    :mod:`ddgkit.geometry.metric`). A shared edge gets one increment, so the
    result is again a valid discrete metric; lengths of a mesh with no
    degenerate face come back unchanged.

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Per-face side lengths, column ``k`` opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices.
    factor : float
        Least slack of a mended face relative to its longest side (default ``1e-6``).

    Returns
    -------
    lengths : (m, 3) numpy.ndarray of float64
        Mollified lengths (the input, copied, when ``delta == 0``).
    delta : float
        The largest increment given to an edge, in units of the lengths.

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
    l, Ff = as_lengths(lengths, F, n_vertices)
    fac = as_positive(factor, "factor")
    if l.size == 0:
        return l.copy(), 0.0
    s = pow2_scale(float(l.max()))
    lm, d = mollify_unchecked(l / s, Ff, n_vertices, fac)
    if d == 0.0:
        return l.copy(), 0.0
    return lm * s, d * s
