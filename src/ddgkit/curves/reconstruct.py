r"""The fundamental theorem of discrete curves: rebuild a polyline from its invariants.

Thesis Sec. 2.5; SCOPE C7.


*Plane.* A regular plane polyline is determined up to a rigid motion by its
edge lengths ``l_i`` and its signed turning angles ``alpha_i``: the direction
of edge ``i`` is ``theta_0 + alpha_1 + ... + alpha_i``.

*Space.* A regular space polyline is determined up to a rigid motion by its
edge lengths, its (unsigned) turning angles ``alpha_i`` at the points and its
torsion angles ``phi_i`` on the edges: the Frenet frame of edge ``i + 1`` is
that of edge ``i`` twisted by ``phi_i`` about the tangent and then turned by
``alpha_{i+1}`` about the new binormal.

These *angles* are the exact discrete invariants: feeding
``curve_edge_lengths``, ``turning_angles`` and ``torsion_angles`` of a curve
back in returns the curve up to rounding (and exactly in place when the
starting point and frame are those of the curve). Pointwise curvatures of the
invertible kinds and pointwise torsions are converted to angles first, with
the same lengths, so they round-trip too.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from .._typing import ArrayLike, FloatArray
from .._validate import as_option, to_array
from ..errors import CurveError, ParameterError
from .curvature import CURVATURE_KINDS, CurvatureKind
from .polyline import _dual

__all__ = ["reconstruct_plane_curve", "reconstruct_space_curve"]

_INVERTIBLE = tuple(k for k in CURVATURE_KINDS if k != "osculating_circle")


# --------------------------------------------------------------------------- helpers


def _as_lengths(lengths: ArrayLike) -> FloatArray:
    a = to_array(lengths, "lengths", CurveError)
    if a.ndim != 1 or a.dtype.kind not in "biuf":
        raise CurveError(f"`lengths` must be a 1-D array of numbers, got shape {a.shape}")
    if a.shape[0] < 1:
        raise CurveError("`lengths` is empty; a curve needs at least one edge")
    a = a.astype(np.float64)
    bad = np.flatnonzero(~(np.isfinite(a) & (a > 0)))
    if bad.size:
        i = int(bad[0])
        raise CurveError(
            f"`lengths` of edge {i} is {a[i]!r}; edge lengths must be positive and finite",
            index=i,
            edge=i,
        )
    return a


def _as_values(x: ArrayLike, n: int, name: str, what: str) -> FloatArray:
    a = to_array(x, name, CurveError)
    if a.ndim != 1 or a.dtype.kind not in "biuf":
        raise CurveError(f"`{name}` must be a 1-D array of numbers, got shape {a.shape}")
    if a.shape[0] != n:
        raise CurveError(f"`{name}` must have {n} entries (one per {what}), got {a.shape[0]}")
    a = a.astype(np.float64)
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        i = int(bad[0])
        raise CurveError(f"`{name}` entry {i} is not finite", index=i)
    return a


def _turning_from(kappa: FloatArray, l: FloatArray, closed: bool, kind: str) -> FloatArray:
    """Return turning angles (k,) from curvatures of a kind (inverse of curve_curvature)."""
    if kind == "turning_angle":
        return kappa
    lbar = _dual(l, closed)
    x = kappa * lbar
    if kind == "turning_angle_dual":
        return x
    if kind == "tangent":
        return 2.0 * np.arctan(x / 2)
    # length_variation: kappa lbar = 2 sin(alpha / 2)
    bad = np.flatnonzero(np.abs(x) > 2.0)
    if bad.size:
        i = int(bad[0])
        raise CurveError(
            f"curvature at point {i} is {kappa[i]!r}, more than 2 / lbar = {2 / lbar[i]!r}, "
            "so no turning angle has it (kind='length_variation')",
            index=i,
        )
    return 2.0 * np.arcsin(x / 2)


def _kind(kind: str) -> str:
    kind = as_option(kind, CURVATURE_KINDS, "kind")
    if kind not in _INVERTIBLE:
        raise ParameterError(
            "kind='osculating_circle' cannot be inverted: the circumcircle curvature "
            "is not a monotone function of the turning angle; use one of "
            + ", ".join(repr(k) for k in _INVERTIBLE),
            parameter="kind",
        )
    return kind


def _as_vector(x: ArrayLike, d: int, name: str) -> FloatArray:
    a = to_array(x, name, ParameterError)
    if a.shape != (d,) or a.dtype.kind not in "biuf" or not np.isfinite(a).all():
        raise ParameterError(f"`{name}` must be a finite {d}-vector", parameter=name)
    return a.astype(np.float64)


def _prefix_products(M: FloatArray) -> FloatArray:
    """Inclusive prefix products ``M[0] @ M[1] @ ... @ M[i]`` of (n, 3, 3) matrices.

    Hillis-Steele scan: ``ceil(log2 n)`` batched matrix products, no loop over
    the curve, and rounding error that grows like ``log n``, not ``n``.
    """
    C = M.copy()
    d = 1
    while d < C.shape[0]:
        nxt = C.copy()
        nxt[d:] = C[:-d] @ C[d:]
        C = nxt
        d *= 2
    return C


# --------------------------------------------------------------------------- public


def reconstruct_plane_curve(
    lengths: ArrayLike,
    curvatures: ArrayLike,
    *,
    closed: bool = False,
    kind: CurvatureKind = "turning_angle",
    start: ArrayLike = (0.0, 0.0),
    direction: ArrayLike = (1.0, 0.0),
) -> FloatArray:
    r"""Plane polyline with the given edge lengths and signed curvatures.

    With turning angles ``alpha_i`` (converted from ``curvatures`` as
    ``kind`` says) and ``theta_0`` the angle of ``direction``,

    .. math::

        \theta_i = \theta_0 + \sum_{j=1}^{i} \alpha_j, \qquad
        \gamma_0 = \texttt{start}, \qquad
        \gamma_{i+1} = \gamma_i + \ell_i (\cos\theta_i, \sin\theta_i).

    Parameters
    ----------
    lengths : (e,) array_like of float
        Positive edge lengths, as from ``curve_edge_lengths``.
    curvatures : (k,) array_like of float
        Signed curvature at every point, ``k = e + 1`` (open) or ``e``
        (closed), of the given ``kind``: by default turning angles in
        radians, as from ``turning_angles``.
    closed : bool, default False
        Whether the data describe a closed curve (then ``lengths`` includes
        the closing edge).
    kind : {"turning_angle", "turning_angle_dual", "length_variation", "tangent"}
        How ``curvatures`` were defined (see ``curve_curvature``); pointwise
        kinds are turned back into angles with the dual lengths of
        ``lengths``. ``"osculating_circle"`` is refused (not invertible).
    start : (2,) array_like of float, default (0, 0)
        Position of point 0.
    direction : (2,) array_like of float, default (1, 0)
        Direction of edge 0 (normalised here).

    Returns
    -------
    P : (k, 2) numpy.ndarray of float
        The points. Open: all ``k = e + 1``. Closed: ``k = e`` points, built
        along edges ``0 .. e-2``; the closing edge is implied.

    Raises
    ------
    CurveError
        If the lengths are not positive and finite (names the edge), the
        arrays have inconsistent sizes, or a ``length_variation`` curvature
        exceeds ``2 / lbar`` (names the point).
    ParameterError
        On an unknown or non-invertible ``kind``, or a bad ``start`` or
        ``direction``.

    See Also
    --------
    reconstruct_space_curve : The space version.
    turning_angles, curve_edge_lengths : The exact invariants.

    Notes
    -----
    **Which data round-trip.** ``reconstruct_plane_curve(curve_edge_lengths(P),
    turning_angles(P))`` equals ``P`` up to a rigid motion (a rotation and a
    translation, never a reflection: the angles are signed), and equals it
    in place with ``start=P[0]`` and ``direction=P[1] - P[0]``, to rounding.
    The same holds for ``curve_curvature(P, kind=K)`` with ``kind=K`` for the
    three invertible pointwise kinds.

    Unused entries: ``curvatures[0]`` and, for an open curve,
    ``curvatures[-1]`` (the ends have no turning angle), and for a closed
    curve the last length. A closed curve's data close up exactly only if
    they came from a closed polygon; for other data (say, curvatures
    sampled from a smooth closed curve) the gap between the last point and
    the first is whatever the data give; it is not forced to zero.

    No loop: the directions are a cumulative sum and the points a cumulative
    sum of edge vectors.

    Thesis: Sec. 2.5, Thm. 2.5.1 and Algorithm 1. **Erratum**: Algorithm 1
    turns the tangent by ``kappa_i l_i`` *before* laying edge 0, so the
    first edge does not follow ``direction``, and it uses the edge length
    where the dual length belongs. ddgkit lays edge 0 along ``direction``
    and turns by ``alpha_i`` at point ``i``.

    References
    ----------
    .. [1] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    Four unit edges with quarter turns at the three inner points:

    >>> import numpy as np
    >>> P = reconstruct_plane_curve([1, 1, 1, 1], np.full(4, np.pi / 2), closed=True)
    >>> P.round(12) + 0.0
    array([[0., 0.],
           [1., 0.],
           [1., 1.],
           [0., 1.]])
    """
    l = _as_lengths(lengths)
    e = l.shape[0]
    k = e if closed else e + 1
    if closed and e < 3:
        raise CurveError(f"a closed curve needs at least 3 edges, got {e}")
    kappa = _as_values(curvatures, k, "curvatures", "point")
    alpha = _turning_from(kappa, l, closed, _kind(kind))
    p0 = _as_vector(start, 2, "start")
    d = _as_vector(direction, 2, "direction")
    if not np.hypot(d[0], d[1]) > 0:
        raise ParameterError("`direction` must be non-zero", parameter="direction")
    theta = np.arctan2(d[1], d[0]) + np.concatenate([[0.0], np.cumsum(alpha[1 : k - 1])])
    steps = l[: k - 1, None] * np.stack([np.cos(theta), np.sin(theta)], axis=1)
    return np.vstack([p0, p0 + np.cumsum(steps, axis=0)])


def reconstruct_space_curve(
    lengths: ArrayLike,
    curvatures: ArrayLike,
    torsions: ArrayLike,
    *,
    closed: bool = False,
    kind: CurvatureKind = "turning_angle",
    torsion_kind: Literal["angle", "pointwise"] = "angle",
    start: ArrayLike = (0.0, 0.0, 0.0),
    frame: ArrayLike | None = None,
) -> FloatArray:
    r"""Space polyline with the given edge lengths, curvatures and torsions.

    With turning angles ``alpha_i`` at the points and torsion angles
    ``phi_i`` on the edges, the Frenet frames ``F_i = [T_i | N_i | B_i]``
    (columns) of consecutive edges are related by

    .. math::

        F_{i+1} = F_i \, R_x(\varphi_i) \, R_z(\alpha_{i+1}), \qquad
        \gamma_{i+1} = \gamma_i + \ell_i T_i,

    a twist by ``phi_i`` about the tangent followed by a turn by
    ``alpha_{i+1}`` about the new binormal (``R_x, R_z`` are the rotations
    about the first and third axes of the moving frame).

    Parameters
    ----------
    lengths : (e,) array_like of float
        Positive edge lengths.
    curvatures : (k,) array_like of float
        Curvature at every point (``k = e + 1`` open, ``e`` closed) of the
        given ``kind``; by default turning angles, as from ``turning_angles``.
    torsions : (e,) array_like of float
        Torsion on every edge: torsion angles (``torsion_kind="angle"``, as
        from ``torsion_angles``) or pointwise torsions (``"pointwise"``, as
        from ``torsion``, converted with ``phi_i = tau_i l_i``).
    closed : bool, default False
        Whether the data describe a closed curve.
    kind : {"turning_angle", "turning_angle_dual", "length_variation", "tangent"}
        How ``curvatures`` were defined (see ``curve_curvature``).
    torsion_kind : {"angle", "pointwise"}
        How ``torsions`` were defined.
    start : (3,) array_like of float, default (0, 0, 0)
        Position of point 0.
    frame : (3, 3) array_like of float, optional
        Rows ``T_0, N_0, B_0``: the Frenet frame of edge 0, orthonormal and
        right-handed (``frenet_frame(P)`` row 0 of each field reproduces
        ``P`` in place). Default: the identity (edge 0 along ``+x``,
        binormal ``+z``).

    Returns
    -------
    P : (k, 3) numpy.ndarray of float
        The points; a closed curve's closing edge is implied, as in
        :func:`reconstruct_plane_curve`.

    Raises
    ------
    CurveError
        On bad lengths (names the edge), inconsistent sizes, non-finite
        values, or an impossible ``length_variation`` curvature.
    ParameterError
        On an unknown or non-invertible option, or a ``frame`` that is not a
        right-handed orthonormal matrix (tolerance ``1e-9``).

    See Also
    --------
    reconstruct_plane_curve : The plane version.
    frenet_frame, torsion_angles, turning_angles : The exact invariants.

    Notes
    -----
    **Which data round-trip.** With ``l = curve_edge_lengths(P)``,
    ``a = turning_angles(P)`` (unsigned, for ``(k, 3)`` points) and
    ``phi = torsion_angles(P)``, ``reconstruct_space_curve(l, a, phi)``
    equals ``P`` up to a proper rigid motion to rounding, also across
    straight stretches and inflections, because the frame conventions of
    :func:`frenet_frame` are used both ways. Unused entries:
    ``curvatures[0]``, ``curvatures[-1]`` (open) and the last two torsion
    angles; a closed curve's data close up only if they came from a closed
    polygon.

    The frames are prefix products of per-edge rotation matrices, computed
    by a parallel scan (``log2 k`` batched matrix products), so there is no
    loop over the points and rounding drift grows like ``log k``.

    Thesis: Sec. 2.5, Thm. 2.5.2 and Algorithm 2 (tangent rotated about the
    normal by ``kappa_i``, normal twisted about the tangent by ``tau``).
    **Erratum**: Algorithm 2 turns the tangent about the vector it calls
    ``N``; a tangent that stays in the osculating plane of the two edges
    must turn about the axis perpendicular to both, the *binormal* ``B``
    (the normal ``N`` lies in that plane). ddgkit turns ``T`` about ``B``
    and twists ``N`` and ``B`` about ``T``.

    References
    ----------
    .. [1] T. Hoffmann. Discrete differential geometry of curves and surfaces.
           COE Lecture Note 18, Kyushu University, 2009.
    .. [2] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    Quarter turns with quarter twists walk along the edges of a cube:

    >>> import numpy as np
    >>> q = np.pi / 2
    >>> P = reconstruct_space_curve([1, 1, 1], [0, q, q, 0], [0, q, 0])
    >>> P.round(12) + 0.0
    array([[0., 0., 0.],
           [1., 0., 0.],
           [1., 1., 0.],
           [1., 1., 1.]])
    """
    l = _as_lengths(lengths)
    e = l.shape[0]
    k = e if closed else e + 1
    if closed and e < 3:
        raise CurveError(f"a closed curve needs at least 3 edges, got {e}")
    kappa = _as_values(curvatures, k, "curvatures", "point")
    alpha = _turning_from(kappa, l, closed, _kind(kind))
    tk = as_option(torsion_kind, ("angle", "pointwise"), "torsion_kind")
    phi = _as_values(torsions, e, "torsions", "edge")
    if tk == "pointwise":
        phi = phi * l
    p0 = _as_vector(start, 3, "start")
    if frame is None:
        F0 = np.eye(3)
    else:
        R = to_array(frame, "frame", ParameterError)
        if R.shape != (3, 3) or R.dtype.kind not in "biuf" or not np.isfinite(R).all():
            raise ParameterError("`frame` must be a finite (3, 3) array", parameter="frame")
        R = R.astype(np.float64)
        if np.abs(R @ R.T - np.eye(3)).max() > 1e-9 or np.linalg.det(R) < 0:
            raise ParameterError(
                "`frame` rows (T, N, B) must be orthonormal and right-handed", parameter="frame"
            )
        F0 = R.T  # columns T, N, B
    n = k - 2  # transitions from edge i to i + 1 needed for edges 0 .. k-2
    if n > 0:
        cp, sp_ = np.cos(phi[:n]), np.sin(phi[:n])
        ca, sa = np.cos(alpha[1 : n + 1]), np.sin(alpha[1 : n + 1])
        # M_i = R_x(phi_i) @ R_z(alpha_{i+1}), written out
        M = np.zeros((n, 3, 3))
        M[:, 0, 0] = ca
        M[:, 0, 1] = -sa
        M[:, 1, 0] = cp * sa
        M[:, 1, 1] = cp * ca
        M[:, 1, 2] = -sp_
        M[:, 2, 0] = sp_ * sa
        M[:, 2, 1] = sp_ * ca
        M[:, 2, 2] = cp
        T = np.vstack([F0[:, 0], (F0 @ _prefix_products(M))[:, :, 0]])
    else:
        T = F0[None, :, 0]
    return np.vstack([p0, p0 + np.cumsum(l[: k - 1, None] * T, axis=0)])
