r"""Torsion of space polylines (thesis Sec. 2.5; SCOPE C6).

Torsion lives on the edges: edge ``i`` joins the points ``i`` and ``i + 1``,
whose binormals ``b_i`` and ``b_{i+1}`` (see :func:`ddgkit.curves.frenet_frame`)
are both perpendicular to the edge tangent ``t_i``. The signed angle that
rotates ``b_i`` into ``b_{i+1}`` about ``t_i`` is the *torsion angle* of the
edge; divided by the edge length it is the pointwise torsion.
"""

from __future__ import annotations

import numpy as np

from .._typing import ArrayLike, FloatArray
from .._validate import as_polyline
from .frames import _frenet, _pad3, _torsion_angles
from .polyline import _check_regular, _edges, _norms

__all__ = ["torsion_angles", "torsion"]


def torsion_angles(P: ArrayLike, *, closed: bool = False) -> FloatArray:
    r"""Torsion angle of every edge: the integrated torsion ``(tau ds)_i``.

    .. math::

        \varphi_i = \operatorname{atan2}\big((b_i \times b_{i+1}) \cdot t_i,\;
                                            b_i \cdot b_{i+1}\big),
        \qquad b_i = \frac{t_{i-1} \times t_i}{|t_{i-1} \times t_i|}.

    Parameters
    ----------
    P : (k, 3) or (k, 2) array_like of float
        Points of the curve. A ``(k, 2)`` curve is planar and gets zeros.
    closed : bool, default False
        Whether the last point joins the first.

    Returns
    -------
    phi : (e,) numpy.ndarray of float
        Integrated torsion per edge in radians, in ``(-pi, pi]``; positive
        for a right-handed twist (a helix ``(r cos t, r sin t, c t)`` with
        ``c > 0``). ``e = k - 1`` (open) or ``k`` (closed). On an open curve
        the first and last edges have a point without a binormal of its own
        and get ``0``.

    Raises
    ------
    CurveError
        If ``P`` is malformed or not regular (names the index).

    See Also
    --------
    torsion : ``phi_i / l_i``, pointwise.
    frenet_frame : The binormals used here.
    reconstruct_space_curve : Lengths, turning angles and these angles
        determine the curve up to a rigid motion.

    Notes
    -----
    Along a straight stretch the binormal is carried forward unchanged (see
    :func:`frenet_frame`), so such edges have zero torsion and the twist
    between the osculating planes on either side is assigned to the first
    edge after the stretch. At an inflection inside one plane the binormal
    flips and the angle is ``pi`` (a plane curve given as ``(k, 3)`` points
    with an inflection has torsion angle ``pi`` on that edge; give it as
    ``(k, 2)`` points to get zeros).

    Thesis: Sec. 2.5, Thm. 2.5.2 ("change in the normal, i.e. angle between
    edges joining two planes").

    References
    ----------
    .. [1] T. Hoffmann. Discrete differential geometry of curves and surfaces.
           COE Lecture Note 18, Kyushu University, 2009.
    .. [2] K. Crane. Discrete differential geometry: an applied introduction.
           Course notes, Carnegie Mellon University, 2018.

    Examples
    --------
    A path along the edges of a unit cube: its osculating plane turns by a
    quarter turn across each middle edge, first one way, then the other:

    >>> import numpy as np
    >>> P = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 1, 1], [0, 1, 1]]
    >>> np.degrees(torsion_angles(P))
    array([  0.,  90., -90.,   0.])
    """
    Pv = as_polyline(P, closed=closed)
    if Pv.shape[1] == 2:
        E, _ = _check_regular(Pv, closed)
        return np.zeros(E.shape[0])
    _check_regular(Pv, closed)
    T, _, _, vb = _frenet(_pad3(Pv), closed)
    return _torsion_angles(T, vb, closed)


def torsion(P: ArrayLike, *, closed: bool = False) -> FloatArray:
    r"""Pointwise torsion on every edge: torsion angle over edge length.

    .. math:: \tau_i = \frac{\varphi_i}{\ell_i}

    where ``phi_i`` is the torsion angle of edge ``i``
    (:func:`torsion_angles`) and ``l_i`` its length, the distance between the
    two points whose binormals the angle compares.

    Parameters
    ----------
    P : (k, 3) or (k, 2) array_like of float
        Points of the curve. A ``(k, 2)`` curve gets zeros.
    closed : bool, default False
        Whether the last point joins the first.

    Returns
    -------
    tau : (e,) numpy.ndarray of float
        Pointwise torsion at the edges (units 1/length), signed: positive
        for a right-handed helix. Open curves: ``tau[0] = tau[-1] = 0``.

    Raises
    ------
    CurveError
        If ``P`` is malformed or not regular (names the index).

    See Also
    --------
    torsion_angles : The integrated version.
    curve_curvature : Curvature at the points.

    Notes
    -----
    On a helix ``(r cos t, r sin t, c t)`` sampled at equal steps in ``t``,
    ``tau_i`` converges to ``c / (r^2 + c^2)`` at second order in the step
    (measured order 2.0 in ``tests/test_curve_torsion.py``), and the
    pointwise curvatures converge to ``r / (r^2 + c^2)`` at second order.
    Torsion is ill-conditioned where the curvature is small (the osculating
    plane is then determined by a small cross product), as it is for smooth
    curves.

    Thesis: Sec. 2.5, Thm. 2.5.2.

    References
    ----------
    .. [1] T. Hoffmann. Discrete differential geometry of curves and surfaces.
           COE Lecture Note 18, Kyushu University, 2009.

    Examples
    --------
    >>> from ddgkit.shapes import helix
    >>> tau = torsion(helix(200, radius=1.0, pitch=0.5, turns=2.0))
    >>> round(float(tau[100]), 3), 0.5 / (1 + 0.5**2)
    (0.4, 0.4)
    """
    Pv = as_polyline(P, closed=closed)
    phi = torsion_angles(Pv, closed=closed)
    return phi / _norms(_edges(Pv, closed))
