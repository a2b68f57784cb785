r"""Discrete curvature of polylines, total turning and turning number.

Thesis Sec. 2.4; SCOPE C4, C5.


Curvature lives at the points. The *turning angle* ``a_i`` at point ``i`` is
the angle from the incoming edge ``i - 1`` to the outgoing edge ``i``. In the
plane it is signed, positive for a counter-clockwise (left) turn; in space it
is the unsigned bending angle in ``[0, pi)``. Every pointwise variant of
:func:`curve_curvature` is ``a_i`` (or a function of it) divided by a length,
and all of them agree to second order on smooth curves; they differ in which
curves they reproduce exactly and how they behave at sharp corners.

On an **open** curve the two end points have only one edge, hence no turning
angle: they get curvature ``0`` (and a zero curvature vector). Per-point
outputs always have ``k`` rows, so they line up with ``P``.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from .._typing import ArrayLike, FloatArray
from .._validate import as_option, as_polyline
from ..errors import CurveError, ParameterError
from .polyline import _check_regular, _corner_edges, _cross, _dual, _norms

__all__ = [
    "CURVATURE_KINDS",
    "turning_angles",
    "curve_curvature",
    "curve_curvature_vectors",
    "total_turning",
    "turning_number",
]

CurvatureKind = Literal[
    "turning_angle", "turning_angle_dual", "length_variation", "osculating_circle", "tangent"
]

#: the names accepted by ``curve_curvature(kind=...)``, in documentation order
CURVATURE_KINDS: tuple[str, ...] = (
    "turning_angle",
    "turning_angle_dual",
    "length_variation",
    "osculating_circle",
    "tangent",
)


# --------------------------------------------------------------------------- helpers


def _angles(E: FloatArray, closed: bool) -> FloatArray:
    """Turning angle at every point (k,), from validated regular edge vectors."""
    a, b = _corner_edges(E, closed)
    c = _cross(a, b)
    s = c if c.ndim == 1 else _norms(c)
    ang = np.arctan2(s, np.einsum("ij,ij->i", a, b))
    if closed:
        return ang
    return np.concatenate([[0.0], ang, [0.0]])


def _pad_ends(x: FloatArray, closed: bool) -> FloatArray:
    if closed:
        return x
    z = np.zeros((1,) + x.shape[1:])
    return np.concatenate([z, x, z])


def _curvature(P: FloatArray, closed: bool, kind: str) -> FloatArray:
    E, l = _check_regular(P, closed)
    a = _angles(E, closed)
    if kind == "turning_angle":
        return a
    lbar = _dual(l, closed)
    if kind == "turning_angle_dual":
        return a / lbar
    if kind == "length_variation":
        return 2.0 * np.sin(a / 2) / lbar
    if kind == "tangent":
        return 2.0 * np.tan(a / 2) / lbar
    # osculating_circle: curvature of the circle through P[i-1], P[i], P[i+1]
    ein, eout = _corner_edges(E, closed)
    d = _norms(ein + eout)  # |P[i+1] - P[i-1]|, > 0 on a regular curve
    ai = a if closed else a[1:-1]
    return _pad_ends(2.0 * np.sin(ai) / d, closed)


# --------------------------------------------------------------------------- public


def turning_angles(P: ArrayLike, *, closed: bool = False) -> FloatArray:
    r"""Turning angle at every point: the integrated curvature ``(kappa ds)_i``.

    With ``e_i = P[i+1] - P[i]`` the edge vectors,

    .. math::

        \alpha_i = \operatorname{atan2}(e_{i-1} \times e_i,\; e_{i-1} \cdot e_i)
        \quad\text{(plane)}, \qquad
        \alpha_i = \operatorname{atan2}(|e_{i-1} \times e_i|,\; e_{i-1} \cdot e_i)
        \quad\text{(space)}.

    Parameters
    ----------
    P : (k, 2) or (k, 3) array_like of float
        Points of the curve.
    closed : bool, default False
        Whether the last point joins the first.

    Returns
    -------
    alpha : (k,) numpy.ndarray of float
        Integrated curvature in radians (dimensionless), in ``(-pi, pi)``
        for ``(k, 2)`` input (positive = counter-clockwise turn) and in
        ``[0, pi)`` for ``(k, 3)`` input, even if that curve is planar.
        Open curves: ``alpha[0] = alpha[-1] = 0``.

    Raises
    ------
    CurveError
        If ``P`` is malformed or not regular (a zero-length edge or a
        180-degree fold-back, whose sign is undefined); names the index.

    See Also
    --------
    curve_curvature : Pointwise curvatures built from these angles.
    total_turning, turning_number : Their sum on a closed plane curve.

    Notes
    -----
    ``atan2`` keeps full accuracy for angles near 0 and near ``pi``, where
    ``arccos`` of a dot product or ``arcsin`` of a cross product lose it.
    ``alpha_i`` approximates ``int kappa ds`` over the dual cell of point
    ``i`` (half of each adjacent edge) to third order in the edge length
    (i.e. ``alpha_i / lbar_i`` is a second-order pointwise curvature).

    Thesis: Sec. 2.4.1, ``(kappa ds)_i := alpha_i``.

    References
    ----------
    .. [1] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    A counter-clockwise unit square turns by +90 degrees at each corner, and
    the clockwise square by -90 degrees:

    >>> import numpy as np
    >>> square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    >>> np.degrees(turning_angles(square, closed=True))
    array([90., 90., 90., 90.])
    >>> np.degrees(turning_angles(square[::-1], closed=True))
    array([-90., -90., -90., -90.])
    >>> np.degrees(turning_angles(square))  # open: no angle at the ends
    array([ 0., 90., 90.,  0.])
    """
    Pv = as_polyline(P, closed=closed)
    E, _ = _check_regular(Pv, closed)
    return _angles(E, closed)


def curve_curvature(
    P: ArrayLike, *, closed: bool = False, kind: CurvatureKind = "turning_angle_dual"
) -> FloatArray:
    r"""Curvature at every point of a polyline, one discrete variant by name.

    With ``alpha_i`` the turning angle (:func:`turning_angles`), ``l_i`` the
    edge lengths and ``lbar_i = (l_{i-1} + l_i) / 2`` the dual length:

    .. math::

        \begin{aligned}
        \texttt{turning\_angle}:&\quad \alpha_i
            &&\text{(integrated, } \approx \textstyle\int_{C_i} \kappa\, ds)\\
        \texttt{turning\_angle\_dual}:&\quad \alpha_i / \bar\ell_i \\
        \texttt{length\_variation}:&\quad 2 \sin(\alpha_i / 2) / \bar\ell_i
            = |t_i - t_{i-1}| / \bar\ell_i \\
        \texttt{osculating\_circle}:&\quad 2 \sin(\alpha_i) / |\gamma_{i+1} - \gamma_{i-1}|
            \;\; (= 2 \sin(\alpha_i/2) / \ell \text{ when } \ell_{i-1} = \ell_i = \ell) \\
        \texttt{tangent}:&\quad 2 \tan(\alpha_i / 2) / \bar\ell_i
        \end{aligned}

    Parameters
    ----------
    P : (k, 2) or (k, 3) array_like of float
        Points of the curve.
    closed : bool, default False
        Whether the last point joins the first.
    kind : str
        The discrete definition, one of ``"turning_angle_dual"``,
        ``"turning_angle"``, ``"length_variation"``, ``"osculating_circle"``,
        ``"tangent"`` (see Notes).

    Returns
    -------
    kappa : (k,) numpy.ndarray of float
        **Pointwise** curvature, units 1/length, for every kind except
        ``"turning_angle"``, which returns the **integrated** curvature (the
        turning angle, radians). Signed for ``(k, 2)`` input (positive where
        the curve turns counter-clockwise, so ``+1/r`` on a counter-clockwise
        circle of radius ``r``); non-negative magnitude for ``(k, 3)`` input.
        Open curves: ``kappa[0] = kappa[-1] = 0``.

    Raises
    ------
    CurveError
        If ``P`` is malformed or not regular (names the index).
    ParameterError
        If ``kind`` is not one of the names above (the message lists them).

    See Also
    --------
    turning_angles : ``kind="turning_angle"``.
    curve_curvature_vectors : The length-variation curvature *vector*.
    reconstruct_plane_curve : Inverts every kind except ``osculating_circle``.

    Notes
    -----
    What each kind approximates, and how well (sampling ``P`` on a smooth
    curve with edge length ``h``; orders measured in ``tests/test_curve_curvature.py``
    on a circle and on an ellipse sampled at equal parameter steps, whose
    edges are unequal):

    * ``turning_angle``: ``int kappa ds`` over the dual cell (half of each
      adjacent edge), error ``O(h^3)``. Sums to ``2 pi n`` on a closed plane
      curve, exactly (the discrete Gauss-Bonnet theorem, thesis Thm. 2.4.2).
    * ``turning_angle_dual``: ``kappa`` at the point, error ``O(h^2)``
      (ellipse: measured order 2.0). On a circle it overestimates by the
      factor ``(2 pi / k) / (2 sin(pi / k))``.
    * ``length_variation``: the magnitude of ``-grad_{P_i} L / lbar_i``, the
      gradient of total length (thesis Sec. 2.4.2); ``kappa`` to ``O(h^2)``
      (ellipse: 2.0). Exact on a uniformly sampled circle (the polygon is
      inscribed, ``l = 2 r sin(pi / k)``).
    * ``osculating_circle``: the curvature of the circle through the point
      and its two neighbours (thesis Thm. 2.4.4, which assumes equal edges;
      for unequal edges the circumcircle form above is the one that stays
      exact). Exact for *any* sampling of a circle; ``O(h^2)`` on equal
      parameter steps of a smooth curve (ellipse: 2.0), ``O(h)`` in general
      for unequal neighbouring edges. It is not monotone in ``alpha``: a
      corner sharper than 90 degrees has a *smaller* value.
    * ``tangent``: the curvature that makes the area of the offset polygon
      obey Steiner's formula (Crane and Wardetzky 2017); ``kappa`` to
      ``O(h^2)`` (ellipse: 2.0); on a uniformly sampled circle it
      overestimates ``1/r`` by the factor ``1 / cos(pi / k)``. Unbounded as
      ``alpha -> pi``.

    Under a smooth non-uniform reparametrisation (ellipse sampled at
    ``t = s + 0.3 sin s``) all four stay second order (measured 1.98, 2.00),
    because neighbouring edges then differ by ``O(h^2)``; only abrupt
    changes of spacing reduce them to first order (``osculating_circle``
    excepted on circles). The four pointwise kinds differ from each other by
    ``O(h^2 kappa^3)``.
    Where edges are unequal the dual length is the right denominator
    (SCOPE C4): it is the length of the cell the integrated curvature
    ``alpha_i`` is spread over.

    Thesis: Sec. 2.4 (2.4.1 turning angle, 2.4.2 length variation, 2.4.3
    osculating circle). **Erratum**: Sec. 2.4.1 writes ``k_i = alpha_i / l``
    with a single edge length; with unequal edges ddgkit divides by the dual
    length ``lbar_i``.

    References
    ----------
    .. [1] K. Crane, M. Wardetzky. A glimpse into discrete differential
           geometry. Notices of the AMS 64(10), 2017.
    .. [2] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    Every pointwise kind is close to ``1/r = 0.5`` on a circle of radius 2
    with 64 points; two of them are exact there:

    >>> from ddgkit.shapes import circle
    >>> P = circle(64, radius=2.0)
    >>> for kind in CURVATURE_KINDS[1:]:
    ...     print(kind, round(float(curve_curvature(P, closed=True, kind=kind)[0]), 6))
    turning_angle_dual 0.500201
    length_variation 0.5
    osculating_circle 0.5
    tangent 0.500603
    """
    Pv = as_polyline(P, closed=closed)
    return _curvature(Pv, closed, as_option(kind, CURVATURE_KINDS, "kind"))


def curve_curvature_vectors(P: ArrayLike, *, closed: bool = False) -> FloatArray:
    r"""Pointwise curvature vector ``kappa N`` from the variation of length.

    The gradient of the total length ``L`` with respect to point ``i`` is
    ``t_{i-1} - t_i`` (thesis Sec. 2.4.2); divided by the dual length it is
    the discrete curvature vector:

    .. math::

        (\kappa N)_i = -\frac{\nabla_{\gamma_i} L}{\bar\ell_i}
                     = \frac{t_i - t_{i-1}}{\bar\ell_i}.

    Parameters
    ----------
    P : (k, d) array_like of float
        Points of the curve, ``d`` = 2 or 3.
    closed : bool, default False
        Whether the last point joins the first.

    Returns
    -------
    K : (k, d) numpy.ndarray of float
        Pointwise curvature vectors, units 1/length. They point to the
        inside of the bend (towards the centre of a circle) and have length
        ``2 sin(alpha_i / 2) / lbar_i`` (``curve_curvature(kind="length_variation")``
        up to sign). Moving the points by ``+K`` shortens the curve fastest
        per unit of dual length. Open curves: the end rows are zero (the
        gradient of length there is a boundary term, not curvature).

    Raises
    ------
    CurveError
        If ``P`` is malformed or not regular.

    See Also
    --------
    curve_curvature : Scalar curvatures, ``kind="length_variation"``.
    curve_laplacian : ``-(M^{-1} W P)`` is this vector for ``weights="length"``.

    Notes
    -----
    Approximates ``kappa N = d^2 gamma / ds^2`` at the point to second order
    in the edge length on smooth curves; exact in magnitude on a uniformly
    sampled circle. It equals ``-(M^{-1} W P)_i`` for the length-weighted
    curve Laplacian, which is why Laplacian flow is a discrete curve
    shortening flow.

    Thesis: Sec. 2.4.2 (the thesis writes ``kappa_i N_i ~ t_{i+1} - t_i``;
    with its own indexing of tangents by edges the difference at point ``i``
    is ``t_i - t_{i-1}``, and ddgkit divides by ``lbar_i`` to make it
    pointwise).

    References
    ----------
    .. [1] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    >>> curve_curvature_vectors([[0, 0], [1, 0], [1, 1]])
    array([[ 0.,  0.],
           [-1.,  1.],
           [ 0.,  0.]])
    """
    Pv = as_polyline(P, closed=closed)
    E, l = _check_regular(Pv, closed)
    T = E / l[:, None]
    tin, tout = _corner_edges(T, closed)
    lbar = _dual(l, closed)
    K = _pad_ends(tout - tin, closed)
    return K / lbar[:, None]


def total_turning(P: ArrayLike, *, closed: bool = False) -> float:
    r"""Total turning: the sum of the turning angles (integrated curvature).

    .. math:: \sum_i \alpha_i = \int_\gamma \kappa \, ds

    Parameters
    ----------
    P : (k, 2) or (k, 3) array_like of float
        Points of the curve.
    closed : bool, default False
        Whether the last point joins the first.

    Returns
    -------
    float
        Radians. For a closed plane curve exactly ``2 pi n`` up to rounding,
        ``n`` the turning number. For a space curve (``(k, 3)`` input) the
        angles are unsigned, so this is the total absolute curvature, at least
        ``2 pi`` on a closed curve (Fenchel) and more than ``4 pi`` on a
        knotted one (Fary-Milnor). For an open plane curve it is the signed
        angle from the first tangent to the last, unwrapped.

    Raises
    ------
    CurveError
        If ``P`` is malformed or not regular.

    See Also
    --------
    turning_number : ``total_turning / (2 pi)`` as an integer.

    Notes
    -----
    Thesis: Sec. 2.4.1, Thm. 2.4.1 and Thm. 2.4.2.

    References
    ----------
    .. [1] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    >>> import numpy as np
    >>> total_turning([[0, 0], [1, 0], [1, 1], [0, 1]], closed=True) / np.pi
    2.0
    """
    return float(turning_angles(P, closed=closed).sum())


def turning_number(P: ArrayLike, *, closed: bool = False) -> int:
    r"""Turning number (rotation index) of a closed plane curve.

    .. math:: n = \frac{1}{2\pi} \sum_i \alpha_i \in \mathbb{Z}

    Parameters
    ----------
    P : (k, 2) array_like of float
        Points of a plane curve. ``(k, 3)`` input is accepted if its ``z``
        column is constant (a curve in a horizontal plane, seen from ``+z``).
    closed : bool, default False
        Must be ``True``; the keyword exists, and defaults to ``False``, as
        everywhere in :mod:`ddgkit.curves`, so that an open curve is refused
        explicitly rather than silently closed.

    Returns
    -------
    n : int
        ``+1`` for a simple counter-clockwise curve, ``-1`` clockwise, ``0``
        for a figure-eight, ``m`` for a circle traversed ``m`` times.

    Raises
    ------
    ParameterError
        If ``closed`` is not ``True``.
    CurveError
        If ``P`` is malformed, not planar, or not regular (names the index).

    See Also
    --------
    total_turning : The angle sum itself.

    Notes
    -----
    The sum of signed exterior angles of a closed polygon is an exact
    multiple of ``2 pi`` (each angle is the rotation from one edge direction
    to the next, and the directions return to the start), so rounding to the
    nearest integer only removes floating-point error. By the Whitney-Graustein
    theorem it classifies closed regular plane curves up to regular homotopy.

    Thesis: Sec. 2.4.1, Thm. 2.4.1.

    References
    ----------
    .. [1] H. Whitney. On regular closed curves in the plane. Compositio
           Mathematica 4, 1937.
    .. [2] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    >>> from ddgkit.shapes import circle
    >>> turning_number(circle(12), closed=True)
    1
    >>> turning_number(circle(12, turns=2), closed=True)
    2
    >>> turning_number(circle(12, clockwise=True), closed=True)
    -1
    """
    if closed is not True:
        raise ParameterError(
            "the turning number is defined for closed curves only; pass closed=True",
            parameter="closed",
        )
    Pv = _as_plane(as_polyline(P, closed=True))
    E, _ = _check_regular(Pv, True)
    return int(np.rint(_angles(E, True).sum() / (2 * np.pi)))


def _as_plane(P: FloatArray) -> FloatArray:
    """Drop a constant z column; raise if a 3-D curve is not horizontal-planar."""
    if P.shape[1] == 2:
        return P
    z = P[:, 2]
    scale = float(np.abs(P).max()) or 1.0
    if float(np.ptp(z)) > 1e-12 * scale:
        i = int(np.argmax(np.abs(z - z[0])))
        raise CurveError(
            f"`P` is not a plane curve: point {i} has z = {z[i]!r} but point 0 has "
            f"z = {z[0]!r}; pass (k, 2) points",
            index=i,
        )
    return np.ascontiguousarray(P[:, :2])
