r"""Tangents, normals and moving frames of polylines (thesis Sec. 2.2; SCOPE C3).

Tangents live on edges (thesis Remark 4). The frames of a space curve are
per-edge orthonormal triples ``(T, N, B)`` with ``N = B x T``:

* the **discrete Frenet frame** takes ``B`` on edge ``i`` to be the binormal of
  the point where the edge starts, ``b_i = t_{i-1} x t_i / |t_{i-1} x t_i|``,
  which is perpendicular to both edges that meet there (the binormal lives at
  the points, where two edges span an osculating plane);
* the **parallel-transport (Bishop) frame** moves a normal from edge to edge by
  the smallest rotation that takes ``t_i`` to ``t_{i+1}``, so it never twists
  about the tangent.

Where the curve is straight (``t_{i-1} x t_i = 0``) the binormal is not
defined; ddgkit carries the last defined binormal forward along the straight
stretch, which *is* the parallel transport of it, so the frame stays smooth and
orthonormal there. See :func:`frenet_frame` for the end points and for curves
that are straight everywhere.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._typing import ArrayLike, FloatArray
from .._validate import as_polyline, to_array
from ..errors import ParameterError
from .polyline import _check_regular, _norms

__all__ = [
    "CurveFrame",
    "curve_tangents",
    "curve_normals",
    "frenet_frame",
    "parallel_transport_frame",
]

#: |t_{i-1} x t_i| at or below this counts as a straight vertex (no binormal)
_STRAIGHT = 1e-12


class CurveFrame(NamedTuple):
    """A per-edge orthonormal frame of a space curve, each field ``(e, 3)``.

    Returned by :func:`frenet_frame` and :func:`parallel_transport_frame`.
    Rows are right-handed: ``normals = binormals x tangents`` and
    ``binormals = tangents x normals``.

    Parameters
    ----------
    tangents : (e, 3) numpy.ndarray of float
        Unit tangent of each edge.
    normals : (e, 3) numpy.ndarray of float
        Unit normal of each edge.
    binormals : (e, 3) numpy.ndarray of float
        Unit binormal of each edge.

    Returns
    -------
    CurveFrame
        A named tuple; unpack it as ``T, N, B = frame``.

    Examples
    --------
    >>> T, N, B = frenet_frame([[0, 0, 0], [1, 0, 0], [1, 1, 0]])
    >>> (T[1] + 0.0).tolist(), (N[1] + 0.0).tolist(), (B[1] + 0.0).tolist()
    ([0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    """

    tangents: FloatArray
    """(e, 3) unit tangents ``t_i`` of the edges."""
    normals: FloatArray
    """(e, 3) unit normals, perpendicular to the tangents."""
    binormals: FloatArray
    """(e, 3) unit binormals ``t x n``."""


# --------------------------------------------------------------------------- helpers


def _unit_tangents(P: FloatArray, closed: bool) -> FloatArray:
    E, l = _check_regular(P, closed, fold=False)
    return E / l[:, None]


def _pad3(P: FloatArray) -> FloatArray:
    if P.shape[1] == 3:
        return P
    return np.hstack([P, np.zeros((P.shape[0], 1))])


def _any_perpendicular(t: FloatArray) -> FloatArray:
    """A unit vector perpendicular to the unit vector ``t`` (3,), chosen deterministically."""
    axis = np.zeros(3)
    axis[int(np.argmin(np.abs(t)))] = 1.0
    b = np.cross(t, axis)
    return b / np.linalg.norm(b)


def _vertex_binormals(T: FloatArray, closed: bool) -> FloatArray:
    """Binormal at every point (k, 3), carried along straight stretches.

    Point ``i`` has ``b_i = t_{i-1} x t_i`` normalised where that is non-zero.
    A straight point takes the binormal of the nearest defined point before it
    (cyclically on a closed curve); on an open curve the points before the
    first bend (including point 0) take the first defined binormal, and the
    last point takes the one before it. A curve that is straight everywhere
    gets a fixed vector perpendicular to its direction.
    """
    if closed:
        a, b = np.roll(T, 1, axis=0), T
    else:
        a, b = T[:-1], T[1:]
    c = np.cross(a, b)
    s = _norms(c)
    ok = s > _STRAIGHT
    braw = np.zeros_like(c)
    braw[ok] = c[ok] / s[ok][:, None]
    if not closed:  # interior points 1..k-2; the two ends have no binormal of their own
        braw = np.vstack([np.zeros((1, 3)), braw, np.zeros((1, 3))])
        ok = np.concatenate([[False], ok, [False]])
    k = braw.shape[0]
    if not ok.any():
        return np.tile(_any_perpendicular(T[0]), (k, 1))
    idx = np.where(ok, np.arange(k), -1)
    last = np.maximum.accumulate(idx)
    fill = int(np.flatnonzero(ok)[-1]) if closed else int(np.flatnonzero(ok)[0])
    last[last < 0] = fill
    return braw[last]


def _frenet(P3: FloatArray, closed: bool) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """(T, N, B) per edge and the per-point binormals, for a validated regular (k, 3) curve."""
    T = _unit_tangents(P3, closed)
    vb = _vertex_binormals(T, closed)
    B = vb[: T.shape[0]]
    N = np.cross(B, T)
    return T, N, B, vb


def _torsion_angles(T: FloatArray, vb: FloatArray, closed: bool) -> FloatArray:
    """Signed angle from b_i to b_{i+1} about t_i, per edge (e,)."""
    b0 = vb[: T.shape[0]]
    b1 = np.roll(vb, -1, axis=0)[: T.shape[0]] if closed else vb[1:]
    y = np.einsum("ij,ij->i", np.cross(b0, b1), T)
    x = np.einsum("ij,ij->i", b0, b1)
    return np.arctan2(y, x)


# --------------------------------------------------------------------------- public


def curve_tangents(P: ArrayLike, *, closed: bool = False) -> FloatArray:
    r"""Unit tangent of every edge (the normalised discrete differential).

    .. math:: t_i = \frac{\gamma_{i+1} - \gamma_i}{|\gamma_{i+1} - \gamma_i|}

    Parameters
    ----------
    P : (k, d) array_like of float
        Points of the curve, ``d`` = 2 or 3.
    closed : bool, default False
        Whether the last point joins the first.

    Returns
    -------
    T : (e, d) numpy.ndarray of float
        Unit vectors (dimensionless), one per edge, ordered as
        ``curve_edge_vectors``. Tangents are not defined at the points.

    Raises
    ------
    CurveError
        If ``P`` is malformed, or has a zero-length edge (``.index`` names
        the edge). Fold-backs are allowed here: their tangents exist.

    See Also
    --------
    curve_normals : The tangents turned by 90 degrees (plane curves).
    frenet_frame, parallel_transport_frame : Full frames in space.

    Notes
    -----
    As an approximation of the smooth unit tangent at the midpoint of the
    edge, ``t_i`` is second-order accurate in the edge length.

    Thesis: Sec. 2.2, Def. 2.2.3.

    References
    ----------
    .. [1] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    >>> curve_tangents([[0, 0], [2, 0], [2, 3]])
    array([[1., 0.],
           [0., 1.]])
    """
    return _unit_tangents(as_polyline(P, closed=closed), closed)


def curve_normals(P: ArrayLike, *, closed: bool = False) -> FloatArray:
    r"""Unit normal of every edge of a plane curve: the tangent turned by +90 degrees.

    .. math::

        n_i = R_{90^\circ} t_i = \begin{pmatrix} 0 & -1 \\ 1 & 0 \end{pmatrix} t_i
            = (-t_{i,y},\; t_{i,x})

    Parameters
    ----------
    P : (k, 2) array_like of float
        Points of a plane curve.
    closed : bool, default False
        Whether the last point joins the first.

    Returns
    -------
    N : (e, 2) numpy.ndarray of float
        Unit normals, one per edge. They point to the *left* of the direction
        of travel, so for a counter-clockwise closed curve they point inwards,
        the direction in which positive signed curvature bends the curve.

    Raises
    ------
    CurveError
        If ``P`` is not ``(k, 2)`` or has a zero-length edge (names the edge).

    See Also
    --------
    curve_tangents : The tangents ``t_i``.

    Notes
    -----
    Thesis: Sec. 2.2, Def. 2.2.4 (counter-clockwise rotation).

    References
    ----------
    .. [1] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    >>> curve_normals([[0, 0], [2, 0], [2, 3]])
    array([[-0.,  1.],
           [-1.,  0.]])
    """
    T = _unit_tangents(as_polyline(P, closed=closed, dims=(2,)), closed)
    return np.stack([-T[:, 1], T[:, 0]], axis=1)


def frenet_frame(P: ArrayLike, *, closed: bool = False) -> CurveFrame:
    r"""Discrete Frenet frame ``(T, N, B)`` on every edge of a space curve.

    With ``t_i`` the unit tangent of edge ``i``,

    .. math::

        B_i = \frac{t_{i-1} \times t_i}{|t_{i-1} \times t_i|}, \qquad
        T_i = t_i, \qquad N_i = B_i \times T_i,

    i.e. edge ``i`` uses the binormal of the point ``i`` where it starts,
    which is normal to the osculating plane of the two edges meeting there.

    Parameters
    ----------
    P : (k, 3) or (k, 2) array_like of float
        Points of the curve; a plane curve is placed in ``z = 0``.
    closed : bool, default False
        Whether the last point joins the first.

    Returns
    -------
    CurveFrame
        ``tangents``, ``normals``, ``binormals``, each ``(e, 3)``, unit length
        and right-handed. Dimensionless.

    Raises
    ------
    CurveError
        If ``P`` is malformed or not regular (names the edge or point).

    See Also
    --------
    parallel_transport_frame : The twist-free frame.
    torsion : The signed angles between consecutive binormals.

    Notes
    -----
    **Straight stretches.** At a point where ``t_{i-1} x t_i = 0`` (within
    ``1e-12``) there is no osculating plane; the binormal of the nearest bent
    point before it is carried forward, which is exactly its parallel
    transport because the tangent does not change. On a closed curve the
    search wraps round. On an open curve the points before the first bend
    (point 0 always has only one edge) take the *first* binormal, and the
    last point has none of its own; a curve that is straight everywhere gets
    a fixed vector perpendicular to it. With this rule every edge has a frame,
    the frame is constant along a straight stretch, and torsion there is zero.

    **Inflections.** Where a curve bends the other way within one plane, the
    binormal flips to ``-B``; this is the discrete counterpart of the smooth
    Frenet frame being undefined at a zero of curvature. Use
    :func:`parallel_transport_frame` where that matters.

    For a plane curve counter-clockwise bending gives ``B = +z``, and ``N``
    is then the left normal :func:`curve_normals`.

    Thesis: Sec. 2.5, Algorithm 2 uses this frame (tangent and normal,
    "rotate tangent by curvature, twist normal by torsion").

    References
    ----------
    .. [1] T. Hoffmann. Discrete differential geometry of curves and surfaces.
           COE Lecture Note 18, Kyushu University, 2009.
    .. [2] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    A unit square, counter-clockwise, bends about ``+z`` at every corner:

    >>> fr = frenet_frame([[0, 0], [1, 0], [1, 1], [0, 1]], closed=True)
    >>> fr.binormals[0] + 0.0, fr.normals[0] + 0.0  # + 0.0 turns -0. into 0.
    (array([0., 0., 1.]), array([0., 1., 0.]))
    """
    Pv = _pad3(as_polyline(P, closed=closed))
    _check_regular(Pv, closed)
    T, N, B, _ = _frenet(Pv, closed)
    return CurveFrame(T, N, B)


def parallel_transport_frame(
    P: ArrayLike, *, closed: bool = False, normal: ArrayLike | None = None
) -> CurveFrame:
    r"""Parallel-transport (Bishop, rotation-minimising) frame on every edge.

    A normal ``U_0`` on edge 0 is carried to edge ``i + 1`` by the rotation
    about ``t_i x t_{i+1}`` that takes ``t_i`` to ``t_{i+1}``:

    .. math::

        U_{i+1} = R(t_i \to t_{i+1})\, U_i, \qquad V_i = t_i \times U_i .

    Parameters
    ----------
    P : (k, 3) or (k, 2) array_like of float
        Points of the curve; a plane curve is placed in ``z = 0``.
    closed : bool, default False
        Whether the last point joins the first.
    normal : (3,) array_like of float, optional
        Initial normal ``U_0``; its component along ``t_0`` is removed and it
        is normalised. Default: the Frenet normal of edge 0.

    Returns
    -------
    CurveFrame
        ``tangents`` ``t_i``, ``normals`` ``U_i`` and ``binormals`` ``V_i``,
        each ``(e, 3)``, orthonormal and right-handed.

    Raises
    ------
    CurveError
        If ``P`` is malformed or not regular.
    ParameterError
        If ``normal`` is not a finite 3-vector or is parallel to ``t_0``.

    See Also
    --------
    frenet_frame : The frame that follows the osculating plane.

    Notes
    -----
    Computed without a sequential loop: relative to the Frenet frame the
    transported normal is ``U_i = cos(theta_i) N_i + sin(theta_i) B_i`` with
    ``theta_i = theta_0 - (phi_0 + ... + phi_{i-1})``, where ``phi_j`` are the
    torsion angles of :func:`torsion_angles`, so the Bishop frame untwists
    the Frenet frame by its accumulated torsion (a cumulative sum).

    On a closed curve the frame does not close up in general: transporting
    round once rotates the normal about ``t_0`` by the holonomy angle,
    ``-(sum of torsion angles)`` modulo ``2 pi``; edge ``e - 1`` and edge
    ``0`` are related by that rotation, not by the plain transport.

    The frame is that of discrete elastic rods (Bergou et al. 2008).

    Thesis: not in the thesis; SCOPE C3.

    References
    ----------
    .. [1] R. L. Bishop. There is more than one way to frame a curve.
           American Mathematical Monthly 82(3), 1975.
    .. [2] M. Bergou, M. Wardetzky, S. Robinson, B. Audoly, E. Grinspun.
           Discrete elastic rods. ACM Transactions on Graphics 27(3), 2008.

    Examples
    --------
    A plane curve never twists, so the transported normal stays in the plane:

    >>> fr = parallel_transport_frame([[0, 0], [1, 0], [1, 1]], normal=[0, 0, 1])
    >>> fr.normals.round(12) + 0.0
    array([[0., 0., 1.],
           [0., 0., 1.]])
    """
    Pv = _pad3(as_polyline(P, closed=closed))
    _check_regular(Pv, closed)
    T, N, B, vb = _frenet(Pv, closed)
    phi = _torsion_angles(T, vb, closed)
    if normal is None:
        theta0 = 0.0
    else:
        u = to_array(normal, "normal", ParameterError)
        if u.shape != (3,) or u.dtype.kind not in "biuf" or not np.isfinite(u).all():
            raise ParameterError("`normal` must be a finite 3-vector", parameter="normal")
        u = u.astype(np.float64)
        u = u - (u @ T[0]) * T[0]
        nu = np.linalg.norm(u)
        if nu <= 1e-12 * max(1.0, float(np.abs(u).max())):
            raise ParameterError("`normal` is parallel to the first tangent", parameter="normal")
        theta0 = float(np.arctan2(u @ B[0], u @ N[0]))
    theta = theta0 - np.concatenate([[0.0], np.cumsum(phi[:-1])])
    U = np.cos(theta)[:, None] * N + np.sin(theta)[:, None] * B
    V = np.cross(T, U)
    return CurveFrame(T, U, V)
