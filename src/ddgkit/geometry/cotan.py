"""Cotangents of corner angles, from positions or from edge lengths (SCOPE S10, S11)."""

from __future__ import annotations

import numpy as np

from .._typing import ArrayLike, FloatArray
from .._validate import as_count, as_lengths, as_mesh, mesh_function
from .metric import Degenerate, Metric, metric_intrinsic_unchecked, metric_unchecked

__all__ = ["corner_cotangents", "corner_cotangents_intrinsic"]


def metric_cotangents(m: Metric) -> FloatArray:
    """Corner cotangents of a :class:`Metric` (not user API).

    ``cot_k = (l_{k+1}^2 + l_{k+2}^2 - l_k^2) / (4 A)`` with Kahan's Heron area.

    Parameters
    ----------
    m : Metric
        From ``metric_unchecked`` or ``metric_intrinsic_unchecked``.

    Returns
    -------
    cot : (m, 3) numpy.ndarray of float64
        Dimensionless; 0 on dropped or zero-area faces. One compiled pass, O(m).
    """
    from .._kernels.geometry import corner_cot

    out = np.empty_like(m.lengths)
    corner_cot(np.ascontiguousarray(m.lengths), np.ascontiguousarray(m.keep), out)
    return out


@mesh_function
def corner_cotangents(
    V: ArrayLike, F: ArrayLike, *, degenerate: Degenerate = "mollify"
) -> FloatArray:
    r"""Cotangent of the interior angle at every corner of every triangle.

    .. math::

        \cot\theta_k = \frac{l_{k+1}^2 + l_{k+2}^2 - l_k^2}{4 A_f}

    with ``l_k`` the side opposite corner ``k`` and ``A_f`` the face area
    (Heron). The value is dimensionless.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    degenerate : {"mollify", "raise", "drop"}
        Policy for zero-area faces (see :mod:`ddgkit.geometry.metric`).
        ``"drop"`` gives dropped faces cotangent 0.

    Returns
    -------
    cot : (m, 3) numpy.ndarray of float64
        Column ``k`` is corner ``k``. Negative at obtuse corners. Finite.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    DegenerateError
        With ``degenerate="raise"``, naming the first zero-area face.

    See Also
    --------
    corner_cotangents_intrinsic : The same from edge lengths.

    Examples
    --------
    >>> V = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]    # right angle at corner 0
    >>> (np.round(corner_cotangents(V, [[0, 1, 2]]), 12) + 0.0).tolist()
    [[0.0, 1.0, 1.0]]
    """
    Vv, Ff = as_mesh(V, F)
    return metric_cotangents(metric_unchecked(Vv, Ff, degenerate))


def corner_cotangents_intrinsic(
    lengths: ArrayLike, F: ArrayLike, *, n_vertices: int, degenerate: Degenerate = "mollify"
) -> FloatArray:
    """Corner cotangents from per-face edge lengths alone.

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k`` (as returned by
        :func:`ddgkit.face_edge_lengths`).
    F : (m, 3) array_like of int
        Triangles.
    n_vertices : int
        Number of vertices.
    degenerate : {"mollify", "raise", "drop"}
        Policy for faces that (nearly) violate the triangle inequality.

    Returns
    -------
    cot : (m, 3) numpy.ndarray of float64
        Column ``k`` is corner ``k``; negative at obtuse corners, finite.
        Dimensionless (invariant under scaling of the lengths).

    Raises
    ------
    MeshError
        If the arrays are malformed.
    DegenerateError
        With ``degenerate="raise"``, naming the first degenerate face.

    Examples
    --------
    >>> np.round(corner_cotangents_intrinsic([[5, 4, 3]], [[0, 1, 2]], n_vertices=3), 12).tolist()
    [[0.0, 0.75, 1.333333333333]]
    """
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    return metric_cotangents(metric_intrinsic_unchecked(l, degenerate, Ff, n))
