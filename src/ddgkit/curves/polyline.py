r"""Polylines: regularity, edge vectors, lengths and arc length (thesis Sec. 2.1-2.3; SCOPE C1, C2).

A discrete curve is an array ``P`` of ``k`` points in the plane ``(k, 2)`` or in
space ``(k, 3)``. Every function takes the keyword-only flag ``closed``
(default ``False``):

* an **open** curve has ``e = k - 1`` edges, edge ``i`` running from point
  ``i`` to point ``i + 1``;
* a **closed** curve has ``e = k`` edges; its last edge runs from point
  ``k - 1`` back to point ``0`` (the first point is *not* repeated at the end).

Per-edge arrays therefore have ``e`` rows and per-vertex arrays ``k`` rows, in
every module of :mod:`ddgkit.curves`.
"""

from __future__ import annotations

import numpy as np

from .._typing import ArrayLike, FloatArray
from .._validate import as_count, as_nonnegative, as_polyline, as_positive
from ..errors import CurveError

__all__ = [
    "check_regular",
    "is_regular",
    "curve_edge_vectors",
    "curve_edge_lengths",
    "curve_length",
    "curve_dual_lengths",
    "is_arclength",
    "resample_arclength",
]

#: an edge shorter than this fraction of the longest edge counts as zero length
_ZERO_EDGE = 1e-14
#: a vertex whose turning angle has |sin| below this and cos < 0 is a fold-back
_FOLD_SIN = 1e-12


# --------------------------------------------------------------------------- helpers
# Internal helpers trust their input: P is a validated (k, d) float64 array.


def _edges(P: FloatArray, closed: bool) -> FloatArray:
    """Edge vectors ``P[i+1] - P[i]`` (closed: the last edge wraps round)."""
    if closed:
        return np.roll(P, -1, axis=0) - P
    return np.diff(P, axis=0)


def _norms(X: FloatArray) -> FloatArray:
    return np.sqrt(np.einsum("ij,ij->i", X, X))


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Scalar cross product in 2-D (shape (n,)), vector cross product in 3-D."""
    if a.shape[1] == 2:
        return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return np.cross(a, b)


def _corner_edges(E: FloatArray, closed: bool) -> tuple[FloatArray, FloatArray]:
    """Incoming and outgoing edge vectors at each vertex that has both.

    Closed: every vertex ``i`` (rows 0..k-1). Open: interior vertices 1..k-2.
    """
    if closed:
        return np.roll(E, 1, axis=0), E
    return E[:-1], E[1:]


def _dual(l: FloatArray, closed: bool) -> FloatArray:
    if closed:
        return 0.5 * (l + np.roll(l, 1))
    d = np.zeros(l.shape[0] + 1)
    d[:-1] += 0.5 * l
    d[1:] += 0.5 * l
    return d


def _check_regular(
    P: FloatArray, closed: bool, *, fold: bool = True, name: str = "P"
) -> tuple[FloatArray, FloatArray]:
    """Raise CurveError at the first zero-length edge (or fold-back); return (E, l)."""
    E = _edges(P, closed)
    l = _norms(E)
    k = P.shape[0]
    scale = l.max() if l.size else 0.0
    zero = np.flatnonzero(l <= _ZERO_EDGE * scale) if scale > 0 else np.arange(l.size)
    if zero.size:
        i = int(zero[0])
        j = (i + 1) % k
        hint = (
            " (a closed curve must not repeat its first point at the end)"
            if closed and i == k - 1
            else ""
        )
        raise CurveError(
            f"`{name}` edge {i} (point {i} to point {j}) has zero length; "
            f"the curve is not regular there{hint}",
            index=i,
            edge=i,
        )
    a, b = _corner_edges(E, closed)
    if fold and a.shape[0]:
        la, lb = _corner_edges(l, closed)
        c = _cross(a, b)
        s = np.abs(c) if c.ndim == 1 else _norms(c)
        dot = np.einsum("ij,ij->i", a, b)
        folded = np.flatnonzero((s <= _FOLD_SIN * la * lb) & (dot < 0))
        if folded.size:
            v = int(folded[0]) + (0 if closed else 1)
            raise CurveError(
                f"`{name}` folds back on itself at point {v} (turning angle of 180 degrees); "
                "the curve is not regular there",
                index=v,
                vertex=v,
            )
    return E, l


# --------------------------------------------------------------------------- public


def check_regular(P: ArrayLike, *, closed: bool = False) -> None:
    r"""Check that a polyline is regular, raising at the first offending index.

    A discrete curve is regular (thesis Def. 2.3.1) when every edge vector is
    non-zero and no two consecutive edges fold back onto each other:

    .. math::

        \gamma_{i+1} - \gamma_i \neq 0, \qquad
        \frac{\gamma_{i+1} - \gamma_i}{|\gamma_{i+1} - \gamma_i|} \neq
        -\frac{\gamma_i - \gamma_{i-1}}{|\gamma_i - \gamma_{i-1}|}.

    Parameters
    ----------
    P : (k, 2) or (k, 3) array_like of float
        Points of the curve, in order.
    closed : bool, default False
        Whether the last point joins the first (keyword-only, as everywhere in
        :mod:`ddgkit.curves`).

    Returns
    -------
    None
        The function returns only if the curve is regular.

    Raises
    ------
    CurveError
        On a malformed array (wrong shape, too few points, non-finite point);
        on a zero-length edge (``.index`` and ``.edge`` hold the edge ``i``
        from point ``i`` to point ``i + 1``); or on a fold-back, a turning angle
        of 180 degrees (``.index`` and ``.vertex`` hold the point).

    See Also
    --------
    is_regular : The same test as a boolean.

    Notes
    -----
    "Zero length" means at most ``1e-14`` times the longest edge, and a
    fold-back means ``|sin a| <= 1e-12`` with ``cos a < 0`` for the turning
    angle ``a``, i.e. exact up to rounding. Nearly degenerate curves pass, and
    the curvature of a nearly folded corner is then very large but finite.
    Every curvature, frame and torsion function runs this check first, so none
    of them returns NaN or infinity.

    Thesis: Sec. 2.3, Def. 2.3.1 (the thesis prints the fold-back condition
    as ``≠ ±``; a straight continuation, ``+``, is regular, and only ``-``
    is excluded).

    References
    ----------
    .. [1] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    >>> check_regular([[0, 0], [1, 0], [1, 1]])
    >>> check_regular([[0, 0], [1, 0], [1, 0], [2, 0]])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ddgkit.errors.CurveError: `P` edge 1 (point 1 to point 2) has zero length; ...
    >>> check_regular([[0, 0], [2, 0], [1, 0]])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ddgkit.errors.CurveError: `P` folds back on itself at point 1 (turning angle of 180 ...
    """
    Pv = as_polyline(P, closed=closed)
    _check_regular(Pv, closed)


def is_regular(P: ArrayLike, *, closed: bool = False) -> bool:
    """Whether a polyline is regular (no zero-length edge, no fold-back).

    Parameters
    ----------
    P : (k, 2) or (k, 3) array_like of float
        Points of the curve.
    closed : bool, default False
        Whether the last point joins the first.

    Returns
    -------
    bool
        ``True`` exactly when :func:`check_regular` would not raise for a
        regularity reason.

    Raises
    ------
    CurveError
        If ``P`` is malformed (wrong shape, too few points, non-finite point):
        that is an input error, not an irregular curve.

    See Also
    --------
    check_regular : Raises and names the offending index instead.

    Notes
    -----
    Thesis: Sec. 2.3, Def. 2.3.1.

    References
    ----------
    .. [1] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    >>> is_regular([[0, 0], [1, 0], [1, 1], [0, 1]], closed=True)
    True
    >>> is_regular([[0, 0], [1, 0], [0, 0]])
    False
    """
    Pv = as_polyline(P, closed=closed)
    try:
        _check_regular(Pv, closed)
    except CurveError:
        return False
    return True


def curve_edge_vectors(P: ArrayLike, *, closed: bool = False) -> FloatArray:
    r"""Edge vectors: the discrete differential of the curve.

    .. math:: (d\gamma)_i = \gamma_{i+1} - \gamma_i

    Parameters
    ----------
    P : (k, d) array_like of float
        Points of the curve, ``d`` = 2 or 3.
    closed : bool, default False
        Whether the last point joins the first.

    Returns
    -------
    E : (e, d) numpy.ndarray of float
        ``e = k - 1`` (open) or ``k`` (closed); row ``i`` is the edge from
        point ``i`` to point ``i + 1`` (closed: the last row is
        ``P[0] - P[k-1]``). Units of length. For a closed curve the rows sum
        to zero exactly up to rounding.

    Raises
    ------
    CurveError
        If ``P`` is malformed.

    Notes
    -----
    No regularity check: zero rows are returned as they are.

    Thesis: Sec. 2.2, Def. 2.2.1.

    References
    ----------
    .. [1] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    >>> curve_edge_vectors([[0, 0], [1, 0], [1, 2]], closed=True)
    array([[ 1.,  0.],
           [ 0.,  2.],
           [-1., -2.]])
    """
    return _edges(as_polyline(P, closed=closed), closed)


def curve_edge_lengths(P: ArrayLike, *, closed: bool = False) -> FloatArray:
    r"""Edge lengths of a polyline.

    .. math:: \ell_i = |\gamma_{i+1} - \gamma_i|

    Parameters
    ----------
    P : (k, d) array_like of float
        Points of the curve.
    closed : bool, default False
        Whether the last point joins the first.

    Returns
    -------
    l : (e,) numpy.ndarray of float
        Non-negative, units of length, ordered as :func:`curve_edge_vectors`.

    Raises
    ------
    CurveError
        If ``P`` is malformed.

    See Also
    --------
    curve_length : Their sum.
    curve_dual_lengths : The lengths of the dual cells at the vertices.

    Notes
    -----
    Thesis: Sec. 2.2, Def. 2.2.2.

    References
    ----------
    .. [1] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    >>> curve_edge_lengths([[0, 0], [3, 0], [3, 4]], closed=True)
    array([3., 4., 5.])
    """
    return _norms(_edges(as_polyline(P, closed=closed), closed))


def curve_length(P: ArrayLike, *, closed: bool = False) -> float:
    r"""Total length of a polyline.

    .. math:: L(\gamma) = \sum_i |\gamma_{i+1} - \gamma_i|

    Parameters
    ----------
    P : (k, d) array_like of float
        Points of the curve.
    closed : bool, default False
        Whether the last point joins the first (the closing edge counts).

    Returns
    -------
    L : float
        Units of length. For points sampled on a smooth curve it
        underestimates the smooth length (a chord is never longer than its arc).

    Raises
    ------
    CurveError
        If ``P`` is malformed.

    Notes
    -----
    Thesis: Sec. 2.2, Def. 2.2.2.

    References
    ----------
    .. [1] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    >>> curve_length([[0, 0], [3, 0], [3, 4]], closed=True)
    12.0
    """
    return float(curve_edge_lengths(P, closed=closed).sum())


def curve_dual_lengths(P: ArrayLike, *, closed: bool = False) -> FloatArray:
    r"""Dual (vertex) lengths: half the lengths of the two edges at each point.

    .. math:: \bar\ell_i = \tfrac{1}{2} (\ell_{i-1} + \ell_i)

    Parameters
    ----------
    P : (k, d) array_like of float
        Points of the curve.
    closed : bool, default False
        Whether the last point joins the first.

    Returns
    -------
    lbar : (k,) numpy.ndarray of float
        Length of the dual cell of each point (units of length). On an open
        curve the end points have one edge only: ``lbar[0] = l[0] / 2`` and
        ``lbar[-1] = l[-1] / 2``. The entries sum to :func:`curve_length`.
        This is the lumped mass of the curve (see ``curve_mass_matrix``) and
        the length that turns integrated curvature into pointwise curvature.

    Raises
    ------
    CurveError
        If ``P`` is malformed.

    Notes
    -----
    Thesis: the "discrete arc length element around vertex i", Sec. 2.4.2.

    References
    ----------
    .. [1] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    >>> curve_dual_lengths([[0, 0], [2, 0], [2, 4]])
    array([1., 3., 2.])
    """
    Pv = as_polyline(P, closed=closed)
    return _dual(_norms(_edges(Pv, closed)), closed)


def is_arclength(
    P: ArrayLike,
    *,
    closed: bool = False,
    length: float | None = None,
    rtol: float = 1e-9,
) -> bool:
    r"""Whether the polyline is parametrised by (uniform) arc length.

    True when every edge has the same length ``h`` up to ``rtol``:

    .. math:: \max_i |\ell_i - h| \le \mathrm{rtol} \cdot h,

    with ``h = length`` if given (the thesis's Remark 3 is ``length=1``)
    and ``h`` = the mean edge length otherwise.

    Parameters
    ----------
    P : (k, d) array_like of float
        Points of the curve.
    closed : bool, default False
        Whether the last point joins the first (the closing edge counts).
    length : float, optional
        Required edge length. ``None`` only asks for equal lengths.
    rtol : float, default 1e-9
        Relative tolerance.

    Returns
    -------
    bool

    Raises
    ------
    CurveError
        If ``P`` is malformed.
    ParameterError
        If ``length`` is not positive or ``rtol`` is negative.

    See Also
    --------
    resample_arclength : Produce an (approximately) arc-length polyline.

    Notes
    -----
    Thesis: Sec. 2.2, Remark 3.

    References
    ----------
    .. [1] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    >>> is_arclength([[0, 0], [1, 0], [1, 1], [0, 1]], closed=True)
    True
    >>> is_arclength([[0, 0], [1, 0], [1, 1], [0, 1]], closed=True, length=2.0)
    False
    >>> is_arclength([[0, 0], [1, 0], [3, 0]])
    False
    """
    l = curve_edge_lengths(P, closed=closed)
    tol = as_nonnegative(rtol, "rtol")
    h = float(l.mean()) if length is None else as_positive(length, "length")
    return bool(np.all(np.abs(l - h) <= tol * h))


def resample_arclength(P: ArrayLike, k: int, *, closed: bool = False) -> FloatArray:
    r"""Resample a polyline at ``k`` points equally spaced in arc length.

    The new points lie on the input polyline at arc lengths

    .. math::

        s_j = j \, \frac{L}{k - 1} \ (\text{open}), \qquad
        s_j = j \, \frac{L}{k} \ (\text{closed}), \qquad j = 0, \dots, k-1,

    measured from ``P[0]`` along the input (piecewise linear interpolation).

    Parameters
    ----------
    P : (k0, d) array_like of float
        Points of the input curve.
    k : int
        Number of output points (``>= 2`` open, ``>= 3`` closed).
    closed : bool, default False
        Whether the last point joins the first. An open curve keeps both end
        points; a closed one keeps ``P[0]``.

    Returns
    -------
    Q : (k, d) numpy.ndarray of float
        The resampled points, same dimension as ``P``.

    Raises
    ------
    CurveError
        If ``P`` is malformed or has total length zero.
    ParameterError
        If ``k`` is too small.

    Notes
    -----
    The points are equally spaced *along the input*, so the chords between
    them have exactly equal lengths ``s`` wherever the input is straight
    between consecutive new points. Where a corner of turning angle ``a``
    lies between two new points the chord is shorter, by at most
    ``s (1 - cos(a / 2))`` (about ``s a^2 / 8``); on a finely sampled
    smooth curve the chords are therefore equal to relative order ``h^2``.
    Zero-length input edges are harmless (they are skipped).

    Thesis: Sec. 2.2, Remark 3.

    References
    ----------
    .. [1] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    >>> resample_arclength([[0, 0], [1, 0], [1, 2]], 4)
    array([[0., 0.],
           [1., 0.],
           [1., 1.],
           [1., 2.]])
    """
    Pv = as_polyline(P, closed=closed)
    n = as_count(k, "k", minimum=3 if closed else 2)
    E = _edges(Pv, closed)
    l = _norms(E)
    L = float(l.sum())
    if L <= 0:
        raise CurveError("`P` has total length zero; it cannot be resampled")
    s = np.concatenate([[0.0], np.cumsum(l)])
    nodes = np.vstack([Pv, Pv[:1]]) if closed else Pv
    t = np.arange(n) * (L / n if closed else L / (n - 1))
    if not closed:
        t[-1] = L  # hit the end point exactly
    # drop zero-length edges so that np.interp sees increasing abscissae
    keep = np.concatenate([[True], l > 0])
    s, nodes = s[keep], nodes[keep]
    return np.stack([np.interp(t, s, nodes[:, c]) for c in range(Pv.shape[1])], axis=1)
