"""Polygon faces to triangles (SCOPE S1: polygons triangulated on request only)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_faces, as_vertices
from ..errors import MeshError
from ._common import as_flag, fan

__all__ = ["triangulate_polygons"]


def triangulate_polygons(
    polygons: ArrayLike | Sequence[Sequence[int]],
    *,
    n_vertices: int | None = None,
    return_index: bool = False,
) -> IndexArray | tuple[IndexArray, IndexArray]:
    r"""Triangles of a fan triangulation of polygon faces.

    A polygon :math:`(v_0, v_1, \dots, v_{k-1})` becomes the :math:`k - 2`
    triangles

    .. math::

        (v_0, v_j, v_{j+1}), \qquad j = 1, \dots, k - 2,

    which keeps the polygon's orientation. Triangles pass through unchanged.

    Parameters
    ----------
    polygons : (p, k) array_like of int, or sequence of sequences of int
        Polygon faces as vertex indices: a rectangular array (all polygons
        with ``k`` corners, e.g. quads) or a ragged list (mixed sizes).
    n_vertices : int, optional
        If given, every index must lie in ``[0, n_vertices)``.
    return_index : bool
        Also return, for each triangle, the index of the polygon it came from.

    Returns
    -------
    F : (t, 3) numpy.ndarray of int64
        Triangles, polygon by polygon, ``t = sum(k_i - 2)``.
    polygon : (t,) numpy.ndarray of int64
        Only with ``return_index=True``: the source polygon of each triangle.

    Raises
    ------
    MeshError
        If a polygon has fewer than 3 corners or holds a negative,
        non-integral or (with ``n_vertices``) out-of-range index; the message
        names the polygon.

    See Also
    --------
    read_mesh : ``triangulate=True`` applies this while reading.

    Notes
    -----
    A fan is exact for convex polygons (and any polygon that is star-shaped
    from ``v_0``); a non-convex polygon may get overlapping triangles. Mesh
    files mostly hold convex quads, for which this is the usual choice
    (libigl's ``polygons_to_triangles`` and trimesh do the same).

    Examples
    --------
    >>> triangulate_polygons([[0, 1, 2, 3]]).tolist()
    [[0, 1, 2], [0, 2, 3]]
    >>> F, src = triangulate_polygons([[0, 1, 2], [2, 1, 3, 4, 5]], return_index=True)
    >>> F.tolist(), src.tolist()
    ([[0, 1, 2], [2, 1, 3], [2, 3, 4], [2, 4, 5]], [0, 1, 1, 1])
    """
    return_index = as_flag(return_index, "return_index")
    flat, counts = _flatten(polygons)
    few = np.flatnonzero(counts < 3)
    if few.size:
        p = int(few[0])
        raise MeshError(f"polygon {p} has {int(counts[p])} corners; a face needs at least 3",
                        face=p)
    if flat.size:
        owner = np.repeat(np.arange(counts.size), counts)
        bad = flat < 0
        if n_vertices is not None:
            bad |= flat >= int(n_vertices)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            p = int(owner[i])
            limit = "" if n_vertices is None else f" (valid: 0 to {int(n_vertices) - 1})"
            raise MeshError(f"polygon {p} refers to vertex {int(flat[i])}{limit}",
                            face=p, vertex=int(flat[i]))
    F, poly = fan(flat, counts)
    return (F, poly.astype(np.int64)) if return_index else F


def _flatten(polygons: Any) -> tuple[np.ndarray, np.ndarray]:
    try:
        a = np.asarray(polygons)
        ragged = a.dtype == object
    except ValueError:
        ragged = True
    if not ragged and a.ndim == 2:
        flat, counts = a.ravel(), np.full(a.shape[0], a.shape[1], dtype=np.int64)
    elif not ragged and a.size == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    elif ragged or a.ndim == 1:
        rows = [np.asarray(r) for r in polygons]
        for p, r in enumerate(rows):
            if r.ndim != 1:
                raise MeshError(f"polygon {p} must be a flat list of vertex indices", face=p)
        counts = np.array([r.size for r in rows], dtype=np.int64)
        flat = np.concatenate(rows) if rows else np.zeros(0, dtype=np.int64)
        if flat.size == 0:
            flat = np.zeros(0, dtype=np.int64)
    else:
        raise MeshError(f"`polygons` must be (p, k) or a list of index lists, got shape {a.shape}")
    if flat.dtype.kind == "f":
        whole = np.isfinite(flat) & (np.floor(flat) == flat)
        if not whole.all():
            i = int(np.flatnonzero(~whole)[0])
            p = int(np.searchsorted(np.cumsum(counts), i, side="right"))
            raise MeshError(f"polygon {p} holds {float(flat[i])!r}, which is not a vertex index",
                            face=p)
    elif flat.dtype.kind not in "iu" or flat.dtype.kind == "b":
        raise MeshError(f"`polygons` must hold integer indices, got dtype {flat.dtype}")
    return flat.astype(np.int64), counts


def validate_for_writing(V: ArrayLike, F: ArrayLike) -> tuple[FloatArray, IndexArray]:
    """Validate a mesh for a writer: finite ``(n, 3)`` V and in-range ``(m, 3)`` F."""
    Vv = as_vertices(V, require_finite=True)
    return Vv, as_faces(F, Vv.shape[0])
