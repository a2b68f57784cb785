"""Polygon faces to triangles (SCOPE S1: polygons triangulated on request only)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_faces, as_vertices
from ..errors import MeshError
from ._common import as_flag

__all__ = ["triangulate_polygons"]


def triangulate_polygons(
    polygons: ArrayLike | Sequence[Sequence[int]],
    *,
    n_vertices: int | None = None,
    return_index: bool = False,
    V: ArrayLike | None = None,
) -> IndexArray | tuple[IndexArray, IndexArray]:
    r"""Triangles of polygon faces, chosen so that the mesh keeps its topology.

    A polygon :math:`(v_0, v_1, \dots, v_{k-1})` becomes :math:`k - 2`
    triangles joined by :math:`k - 3` diagonals. The diagonals are chosen so
    that none duplicates an edge of the mesh (an edge of any polygon, or a
    diagonal chosen for another polygon): a duplicate would put that edge in
    four or more triangles, so a closed manifold polygon mesh would read as
    non-manifold and its Euler characteristic
    :math:`\chi = |V| - |E| + |F|` would grow by one per duplicate. With
    no duplicate, :math:`\chi` and the manifold verdict of the polygon mesh
    carry over to the triangles.

    A convex polygon becomes the fan from its first corner,

    .. math::

        (v_0, v_j, v_{j+1}), \qquad j = 1, \dots, k - 2,

    or, if a diagonal :math:`(v_0, v_j)` of that fan duplicates an edge, the
    fan from the next corner :math:`v_1`, then :math:`v_2`, ... A non-convex
    polygon (which needs ``V``) is cut by ear clipping in its projection onto
    its best-fit plane, preferring ears whose diagonal is new. Every triangle
    keeps the polygon's orientation. Triangles pass through unchanged.

    Parameters
    ----------
    polygons : (p, k) array_like of int, or sequence of sequences of int
        Polygon faces as vertex indices: a rectangular array (all polygons
        with ``k`` corners, e.g. quads) or a ragged list (mixed sizes).
    n_vertices : int, optional
        If given, every index must lie in ``[0, n_vertices)``. With ``V``,
        every index must also lie in ``[0, len(V))``.
    return_index : bool
        Also return, for each triangle, the index of the polygon it came from.
    V : (n, 3) array_like of float, optional
        Vertex positions. With them, convexity is decided geometrically and
        non-convex polygons are ear-clipped; without them every polygon is
        treated as convex (only the choice of diagonals is combinatorial).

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
        non-integral or out-of-range index (the message names the polygon),
        or if ``V`` is not a finite ``(n, 3)`` array.

    See Also
    --------
    read_mesh : ``triangulate=True`` applies this while reading.

    Notes
    -----
    Convexity: with the polygon's Newell normal :math:`\mathbf n` (its
    vector area, which fixes the best-fit plane and the orientation), every
    corner turns left, :math:`((v_i - v_{i-1}) \times (v_{i+1} - v_i))
    \cdot \mathbf n > 0`, and the turning angles add up to :math:`2 \pi`
    (this rules out a pentagram). The fans are chosen in rounds (from corner
    0, then 1, 2, 3) by a compiled pass: a polygon keeps the first fan whose
    diagonals are no existing edge, no diagonal chosen before and no
    diagonal proposed by a polygon of lower index in the same round. What
    remains (non-convex polygons, polygons with a repeated corner, polygons
    every fan of which duplicates an edge) is ear-clipped, seeing every
    diagonal chosen so far. The edges are held as sorted rows by lower
    vertex (a counting sort, with a slot reserved for each diagonal of the
    first fans), other diagonals in a hash table: O(corners) time, and
    a few bytes per corner beside the triangles (no sort of the whole
    mesh). Duplicates are avoided greedily, polygon by
    polygon: where every triangulation of a polygon duplicates an edge (a
    quad both of whose diagonals are edges elsewhere) one duplicate is left.
    The readers of libigl and trimesh fan every polygon from its first
    corner, and so break a closed quad mesh in which two quads share two
    opposite corners (``tests/test_coming_from.py``).

    Examples
    --------
    >>> triangulate_polygons([[0, 1, 2, 3]]).tolist()
    [[0, 1, 2], [0, 2, 3]]
    >>> F, src = triangulate_polygons([[0, 1, 2], [2, 1, 3, 4, 5]], return_index=True)
    >>> F.tolist(), src.tolist()
    ([[0, 1, 2], [2, 1, 3], [2, 3, 4], [2, 4, 5]], [0, 1, 1, 1])

    Two quads of a "beach ball" share the poles 0 and 1; their fans would
    both use the diagonal (0, 1), so the second quad takes its other one:

    >>> triangulate_polygons([[0, 2, 1, 3], [0, 3, 1, 4]]).tolist()
    [[0, 2, 1], [0, 1, 3], [3, 1, 4], [3, 4, 0]]
    """
    return_index = as_flag(return_index, "return_index")
    Vv = None if V is None else as_vertices(V, require_finite=True)
    if Vv is not None:  # an index must have a position
        n_vertices = Vv.shape[0] if n_vertices is None else min(int(n_vertices), Vv.shape[0])
    flat, counts = _flatten(polygons)
    few = np.flatnonzero(counts < 3)
    if few.size:
        p = int(few[0])
        raise MeshError(f"polygon {p} has {int(counts[p])} corners; a face needs at least 3",
                        face=p)
    if flat.size:
        bad = flat < 0
        if n_vertices is not None:
            bad |= flat >= int(n_vertices)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            p = int(np.searchsorted(np.cumsum(counts), i, side="right"))
            limit = "" if n_vertices is None else f" (valid: 0 to {int(n_vertices) - 1})"
            raise MeshError(f"polygon {p} refers to vertex {int(flat[i])}{limit}",
                            face=p, vertex=int(flat[i]))
        del bad
    F = _triangulate(flat, counts, Vv)
    if not return_index:
        return F
    return F, np.repeat(np.arange(counts.size, dtype=np.int64), counts - 2)


def polygon_triangles(flat: np.ndarray, counts: np.ndarray, V: FloatArray) -> IndexArray:
    """Triangles of checked polygons stored flat, for the readers.

    ``flat`` holds in-range vertex indices polygon after polygon, ``counts``
    (all at least 3) the corner counts, ``V`` the vertex positions; see
    :func:`triangulate_polygons` for the choice of diagonals.
    """
    return _triangulate(np.asarray(flat, dtype=np.int64), np.asarray(counts, dtype=np.int64),
                        np.asarray(V, dtype=np.float64))


#: rounds of the fan choice (fans from corners 0 to 3); polygons left are ear-clipped
_FAN_ROUNDS = 4


def _triangulate(flat: np.ndarray, counts: np.ndarray, V: FloatArray | None) -> IndexArray:
    """Triangles of the polygons ``flat`` (``counts`` corners each; both checked)."""
    counts = counts.astype(np.int64, copy=False)
    npoly = counts.size
    if npoly == 0 or bool(np.all(counts == 3)):
        return np.ascontiguousarray(flat.reshape(-1, 3), dtype=np.int64)
    from .._kernels.polygons import edge_rows, fan_rounds, fan_safe, fill

    n = int(flat.max()) + 1
    fan_ok = fan_safe(flat, counts, np.zeros((0, 3)) if V is None else V, V is not None)
    # rows of the sides and of the first fans' diagonals by lower vertex, each entry
    # 8 * hi + code: int32 where the sizes allow
    size = flat.size + int(np.sum(counts[fan_ok] - 3))
    off = np.zeros(n + 1, dtype=np.int32 if size < 2**31 else np.int64)
    nbr = np.empty(size, dtype=np.int32 if 8 * n < 2**31 else np.int64)
    edge_rows(flat, counts, fan_ok, off, nbr)
    rot, keys, codes, used = fan_rounds(flat, counts, fan_ok, off, nbr, n, _FAN_ROUNDS)
    del fan_ok
    rest = np.flatnonzero((rot < 0) & (counts > 3))
    ear = np.zeros((0, 3), dtype=np.int64)
    if rest.size:
        ear = _ear_clip(flat, counts, rest, V, (off, nbr, keys, codes, used), n)
    del off, nbr, keys, codes  # the triangles are all the memory left to take
    F = np.empty((int(counts.sum()) - 2 * npoly, 3), dtype=np.int64)
    fill(flat, counts, rot, ear, F)
    return F


def _newell(P: np.ndarray, Q: np.ndarray, owner: np.ndarray, npoly: int) -> np.ndarray:
    """Newell normal (twice the vector area) of each polygon from its sides P -> Q."""
    c = np.cross(P, Q)
    return np.stack([np.bincount(owner, weights=c[:, d], minlength=npoly) for d in range(3)],
                    axis=1)


def _ear_clip(flat: np.ndarray, counts: np.ndarray, rest: np.ndarray, V: FloatArray | None,
              known: tuple[np.ndarray, ...], n: int) -> IndexArray:
    """Ear-clipped triangles of the polygons ``rest``, in order (``known``: edges, diagonals)."""
    from .._kernels.polygons import ear_clip

    k = counts[rest]
    s = np.zeros(rest.size, dtype=np.int64)
    np.cumsum(k[:-1], out=s[1:])
    own = np.repeat(np.arange(rest.size), k)
    pos = np.arange(own.size) - s[own]
    starts = np.cumsum(counts) - counts
    sub = flat[starts[rest][own] + pos]
    del starts
    if V is None:  # no geometry: every polygon a regular one, so convex
        ang = 2 * np.pi * pos / k[own]
        xy = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    else:
        P = V[sub]
        Q = V[sub[s[own] + (pos + 1) % k[own]]]
        N = _newell(P, Q, own, rest.size)
        # an orthonormal (e1, e2) with e1 x e2 along N, so the polygons run counter-clockwise
        Nn = N / np.maximum(np.linalg.norm(N, axis=1, keepdims=True), np.finfo(float).tiny)
        Nn[~np.any(N != 0, axis=1)] = (0.0, 0.0, 1.0)
        helper = np.where(np.abs(Nn[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
        e1 = np.cross(helper, Nn)
        e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
        e2 = np.cross(Nn, e1)
        C = P - np.stack([np.bincount(own, weights=P[:, d]) / k for d in range(3)], axis=1)[own]
        xy = np.stack([np.einsum("ij,ij->i", C, e1[own]),
                       np.einsum("ij,ij->i", C, e2[own])], axis=1)
    off, nbr, keys, codes, used = known
    return ear_clip(sub, s, k, np.ascontiguousarray(xy), off, nbr, keys, codes, used,
                    np.int64(n))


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
    return flat.astype(np.int64, copy=False), counts  # read, never written


def validate_for_writing(V: ArrayLike, F: ArrayLike) -> tuple[FloatArray, IndexArray]:
    """Validate a mesh for a writer: finite ``(n, 3)`` V and in-range ``(m, 3)`` F."""
    Vv = as_vertices(V, require_finite=True)
    return Vv, as_faces(F, Vv.shape[0])
