"""Line overlays for the PNG renderer: tangent vector fields as arrows, paths as polylines.

Both return ``(k, 2, 3)`` segments in the mesh's coordinates for
:func:`ddgkit.render.render_mesh` (``lines=``), which draws them over the
shaded surface with a depth test, so that arrows and paths on the far side
stay hidden.
"""

from __future__ import annotations

import numpy as np

from .._frame import pow2_scale
from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_count, as_mesh, as_real, mesh_function
from ..errors import MeshError, ParameterError
from .raster import _vertex_normals


def _unit_normals(V: FloatArray, F: IndexArray) -> FloatArray:
    """Area-weighted unit vertex normals of ``V`` scaled by a power of two.

    Normals do not depend on the scale; the cross products of huge edges would overflow.
    """
    s = pow2_scale(float(np.abs(V).max())) if V.size else 1.0
    return _vertex_normals(V / s, F)


def _finite_segments(out: FloatArray, what: str) -> FloatArray:
    """Return ``out``, or raise MeshError when the lifted segments leave float64's range."""
    if not np.isfinite(out).all():
        raise MeshError(f"the {what} of this mesh leave the float64 range (coordinates near "
                        "1e308); scale the mesh down first")
    return out

__all__ = ["tangent_arrows", "path_segments"]

#: half-angle of an arrow head (radians) and its length as a fraction of the arrow
_HEAD_ANGLE = 0.45
_HEAD = 0.35


def _spacing(V: FloatArray, F: np.ndarray, count: int) -> float:
    """Spacing ``sqrt(area / count)`` of ``count`` evenly spread points on the surface."""
    sc = pow2_scale(float(np.abs(V).max())) if V.size else 1.0  # huge or tiny meshes
    Vs = V / sc
    e1 = Vs[F[:, 1]] - Vs[F[:, 0]]
    e2 = Vs[F[:, 2]] - Vs[F[:, 0]]
    area = 0.5 * float(np.linalg.norm(np.cross(e1, e2), axis=1).sum())
    return float(np.sqrt(area / count)) * sc if area > 0 else 1.0


@mesh_function
def tangent_arrows(
    V: ArrayLike,
    F: ArrayLike,
    X: ArrayLike,
    *,
    count: int = 300,
    length: float | None = None,
    offset: float | None = None,
) -> FloatArray:
    r"""Arrows of a per-vertex tangent vector field, subsampled to a readable density.

    The surface is cut into cubes of side :math:`h = \sqrt{A / \text{count}}`
    (``A`` the area) and the first vertex in each cube carries an arrow, so
    about ``count`` arrows spread evenly. An arrow at vertex ``i`` runs from
    :math:`p_i` to :math:`p_i + \ell X_i / \max_j |X_j|` (``p_i`` lifted by
    ``offset`` along the vertex normal, so that the surface does not hide it)
    and has a two-stroke head in the tangent plane. Zero vectors get no arrow.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    X : (n, 3) array_like of float
        One 3D (tangent) vector per vertex, e.g. from
        :meth:`ddgkit.VectorHeatSolver.transport`.
    count : int
        About how many arrows.
    length : float, optional
        Length ``l`` of the longest arrow (units of ``V``); default ``0.7 h``.
    offset : float, optional
        Lift along the normal (default ``0.05 h``).

    Returns
    -------
    (k, 2, 3) numpy.ndarray of float64
        Three segments per arrow (shaft, two head strokes), for
        ``render_mesh(..., lines=...)``.

    Raises
    ------
    ParameterError
        If ``X`` is not ``(n, 3)`` finite, or ``count``, ``length`` or
        ``offset`` is out of range.

    Notes
    -----
    Cost O(n + m).

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.grid(9, 9)
    >>> X = np.tile([1.0, 0.0, 0.0], (len(V), 1))
    >>> S = tangent_arrows(V, F, X, count=16)
    >>> S.shape[1:], S.shape[0] % 3, bool(np.allclose(S[0, 1] - S[0, 0], [0.175, 0, 0]))
    ((2, 3), 0, True)
    """
    V, F = as_mesh(V, F)
    n = V.shape[0]
    A = np.asarray(X)
    if A.dtype.kind not in "biuf" or A.shape != (n, 3):
        raise ParameterError(f"`X` must be an ({n}, 3) array of tangent vectors; got shape "
                             f"{A.shape} of dtype {A.dtype}", parameter="X")
    A = A.astype(np.float64)
    bad = ~np.isfinite(A).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"`X` at vertex {i} is not finite", parameter="X", vertex=i)
    count = as_count(count, "count", minimum=1)
    h = _spacing(V, F, count)
    ell = 0.7 * h if length is None else as_real(length, "length")
    lift = 0.05 * h if offset is None else as_real(offset, "offset")
    if not ell > 0 or lift < 0:
        raise ParameterError("`length` must be positive and `offset` non-negative",
                             parameter="length")
    used = np.unique(F.ravel())
    size = np.linalg.norm(A, axis=1)
    top = float(size[used].max()) if used.size else 0.0
    if top == 0.0:
        return np.zeros((0, 2, 3))
    sc = pow2_scale(float(np.abs(V).max()))  # scaled: no overflow near the float64 limit
    Vu = V[used] / sc
    cells = np.floor((Vu - Vu.min(axis=0)) / (h / sc)).astype(np.int64)
    _, first = np.unique(cells, axis=0, return_index=True)
    pick = used[np.sort(first)]
    pick = pick[size[pick] > 0]
    N = _unit_normals(V, F)[pick]
    P = V[pick] + lift * N
    D = A[pick] * (ell / top)
    tip = P + D
    side = np.cross(N, D)
    back = _HEAD * (np.cos(_HEAD_ANGLE) * D)
    wing = _HEAD * np.sin(_HEAD_ANGLE) * side
    k = pick.size
    out = np.empty((3 * k, 2, 3))
    out[0::3, 0], out[0::3, 1] = P, tip
    out[1::3, 0], out[1::3, 1] = tip, tip - back + wing
    out[2::3, 0], out[2::3, 1] = tip, tip - back - wing
    return _finite_segments(out, "arrows")


@mesh_function
def path_segments(
    V: ArrayLike, F: ArrayLike, points: ArrayLike, *, offset: float | None = None
) -> FloatArray:
    """A polyline on the surface as segments, lifted slightly along the surface normal.

    Each point is moved by ``offset`` along the normal of its nearest vertex
    (so that the surface does not hide the line), and consecutive points are
    joined.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    points : (k, 3) array_like of float
        The path, e.g. :attr:`ddgkit.GeodesicTrace.points`.
    offset : float, optional
        Lift (units of ``V``); default 0.2 % of the bounding box diagonal.

    Returns
    -------
    (k - 1, 2, 3) numpy.ndarray of float64

    Raises
    ------
    ParameterError
        If ``points`` is not ``(k, 3)`` finite with ``k >= 1``.

    Notes
    -----
    Cost O(k log n) (a k-d tree query).

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.grid(5, 5)
    >>> path_segments(V, F, [[0.1, 0.1, 0], [0.5, 0.5, 0], [0.9, 0.2, 0]]).shape
    (2, 2, 3)
    """
    from scipy.spatial import cKDTree

    V, F = as_mesh(V, F)
    P = np.asarray(points)
    if P.dtype.kind not in "biuf" or P.ndim != 2 or P.shape[1] != 3 or P.shape[0] < 1:
        raise ParameterError(f"`points` must be a (k, 3) array with k >= 1; got shape {P.shape}",
                             parameter="points")
    P = P.astype(np.float64)
    if not np.isfinite(P).all():
        i = int(np.flatnonzero(~np.isfinite(P).all(axis=1))[0])
        raise ParameterError(f"`points` row {i} is not finite", parameter="points", index=i)
    used = np.unique(F.ravel())
    if offset is None:
        sc = pow2_scale(float(np.abs(V).max())) if V.size else 1.0
        diag = float(np.linalg.norm(np.ptp(V[used] / sc, axis=0))) if used.size else 1.0
        lift = (0.002 * diag) * sc
    else:
        lift = as_real(offset, "offset")
    if used.size:
        sc = pow2_scale(float(max(np.abs(V).max(), np.abs(P).max())))
        _, j = cKDTree(V[used] / sc).query(P / sc)  # scaled: distances stay finite
        j = np.minimum(j, used.size - 1)  # no neighbour at all (never for finite input)
        P = P + lift * _unit_normals(V, F)[used[j]]
    return _finite_segments(np.stack([P[:-1], P[1:]], axis=1), "path segments")
