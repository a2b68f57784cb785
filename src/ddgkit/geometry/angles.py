"""Interior (corner) angles of triangles (SCOPE S7).

Dihedral and bending angles live beside them in this module as they are added.
"""

from __future__ import annotations

import numpy as np

from .._typing import ArrayLike, FloatArray
from .._validate import as_count, as_lengths, as_mesh
from .metric import Degenerate, Metric, _metric, _metric_intrinsic, _twice_area_unit

__all__ = ["corner_angles", "corner_angles_intrinsic"]


def _corner_angles(m: Metric) -> FloatArray:
    l = m.lengths
    l2 = l * l
    num = np.roll(l2, -1, axis=1) + np.roll(l2, -2, axis=1) - l2  # 2 |a||b| cos
    twice = _twice_area_unit(l)  # |a||b| sin
    ang = np.arctan2(2 * twice[:, None] * np.ones((1, 3)), num)
    ang[~m.keep] = 0.0
    return ang


def corner_angles(V: ArrayLike, F: ArrayLike, *, degenerate: Degenerate = "mollify") -> FloatArray:
    r"""Interior angle at every corner of every triangle, in radians.

    .. math:: \theta_k = \operatorname{atan2}\bigl(4 A_f,\; l_{k+1}^2 + l_{k+2}^2 - l_k^2\bigr)

    (the law of cosines written with ``atan2``, accurate for angles near 0
    and pi, where ``arccos`` loses digits). The three angles of a face sum
    to pi.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces; dropped faces get angles 0.

    Returns
    -------
    theta : (m, 3) numpy.ndarray of float64
        Column ``k`` is the angle at corner ``k``, in ``[0, pi]``.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    DegenerateError
        With ``degenerate="raise"``.

    See Also
    --------
    corner_angles_intrinsic

    Examples
    --------
    >>> V = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    >>> np.degrees(corner_angles(V, [[0, 1, 2]])).round(9).tolist()
    [[90.0, 45.0, 45.0]]
    """
    Vv, Ff = as_mesh(V, F)
    return _corner_angles(_metric(Vv, Ff, degenerate))


def corner_angles_intrinsic(
    lengths: ArrayLike, F: ArrayLike, *, n_vertices: int, degenerate: Degenerate = "mollify"
) -> FloatArray:
    """Corner angles from side lengths (law of cosines via ``atan2``).

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices.
    degenerate : {"mollify", "raise", "drop"}
        Policy for faces that (nearly) violate the triangle inequality.

    Returns
    -------
    theta : (m, 3) numpy.ndarray of float64

    Raises
    ------
    MeshError
        If the arrays are malformed.
    DegenerateError
        With ``degenerate="raise"``.

    Examples
    --------
    >>> np.degrees(corner_angles_intrinsic([[1, 1, 1]], [[0, 1, 2]], n_vertices=3)).round(9).tolist()
    [[60.0, 60.0, 60.0]]
    """
    n = as_count(n_vertices, "n_vertices")
    l, _ = as_lengths(lengths, F, n)
    return _corner_angles(_metric_intrinsic(l, degenerate))
