r"""Polygon meshes kept as polygons, and their topology (SCOPE P4).

A :class:`PolygonMesh` stores faces of any size in compressed form: face
``f`` has the corners ``indices[offsets[f]:offsets[f + 1]]`` in order. The
topology (edges, Euler characteristic, genus, boundary loops, manifold and
orientation checks) is computed on the polygon edges, the sides
:math:`(v_i, v_{i+1})` of each face, never on the edges of a triangulation.
As in :mod:`ddgkit.mesh.topology`, vertex counts use only the vertices some
face references. The positions ``V`` are carried along for the operators
(:mod:`ddgkit.operators.polygon`) and the writers; nothing here reads them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components as _graph_components

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_vertices
from ..errors import MeshError, NonManifoldError

__all__ = ["PolygonMesh", "polygon_mesh"]


def _face_of(offsets: np.ndarray, i: int) -> int:
    return int(np.searchsorted(offsets, i, side="right")) - 1


def _check(offsets: np.ndarray, indices: np.ndarray, n: int) -> None:
    """Raise a :class:`MeshError` naming the first bad face of checked-shape arrays."""
    counts = np.diff(offsets)
    if counts.size and counts.min() < 0:
        f = int(np.flatnonzero(counts < 0)[0])
        raise MeshError(f"face offsets must not decrease (face {f})", face=f)
    if int(offsets[0]) != 0 or int(offsets[-1]) != indices.size:
        raise MeshError(f"face offsets must run from 0 to len(indices) = {indices.size}; got "
                        f"{int(offsets[0])} to {int(offsets[-1])}")
    few = np.flatnonzero(counts < 3)
    if few.size:
        f = int(few[0])
        raise MeshError(f"face {f} has {int(counts[f])} corners; a face needs at least 3",
                        face=f)
    bad = (indices < 0) | (indices >= n)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        f = _face_of(offsets, i)
        raise MeshError(f"face {f} refers to vertex {int(indices[i])} (valid: 0 to {n - 1})",
                        face=f, vertex=int(indices[i]))
    if indices.size:
        owner = np.repeat(np.arange(counts.size, dtype=np.int64), counts)
        order = np.lexsort((indices, owner))
        so, si = owner[order], indices[order]
        dup = np.flatnonzero((so[1:] == so[:-1]) & (si[1:] == si[:-1]))
        if dup.size:
            f = int(so[dup[0]])
            raise MeshError(f"face {f} repeats vertex {int(si[dup[0]])}; a polygon's corners "
                            "must be distinct", face=f, vertex=int(si[dup[0]]))


def _as_index_array(x: Any, name: str) -> np.ndarray:
    a = np.asarray(x)
    if a.ndim != 1:
        raise MeshError(f"`{name}` must be one-dimensional, got shape {a.shape}")
    if a.dtype.kind == "f":
        if not (np.isfinite(a).all() and np.all(np.floor(a) == a)):
            raise MeshError(f"`{name}` must hold integers")
    elif a.dtype.kind not in "iu" and a.size:
        raise MeshError(f"`{name}` must hold integers, got dtype {a.dtype}")
    return np.ascontiguousarray(a, dtype=np.int64)


@dataclass(frozen=True, eq=False)
class PolygonMesh:
    r"""A mesh whose faces are polygons with any number of corners (at least 3).

    Face ``f`` is the cycle of vertices
    ``indices[offsets[f]], ..., indices[offsets[f + 1] - 1]``; its sides
    (the polygon's edges) join consecutive corners and the last to the first.
    The constructor validates: every face has at least 3 corners, distinct
    corners and indices in ``[0, n)``; errors name the face.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions (finite; ``(n, 2)`` gets a zero ``z``).
    offsets : (m + 1,) array_like of int
        Face offsets, non-decreasing from 0 to ``len(indices)``.
    indices : (offsets[-1],) array_like of int
        The corners of all faces, face after face.

    Attributes
    ----------
    V : (n, 3) numpy.ndarray of float64
    offsets : (m + 1,) numpy.ndarray of int64
    indices : (offsets[-1],) numpy.ndarray of int64

    Raises
    ------
    MeshError
        For a face with fewer than 3 corners, a repeated corner or an index
        out of range (``.face``, ``.vertex`` set), or malformed offsets.

    See Also
    --------
    polygon_mesh : Build one from a list of polygons.
    ddgkit.read_mesh : ``polygons=True`` reads one from OBJ, OFF or PLY.

    Notes
    -----
    Validation is O(c log c) for ``c`` corners (one sort); the edges are
    built once, on first use, by a sort of the ``c`` sides.

    Examples
    --------
    Two unit squares side by side (an open strip):

    >>> import numpy as np
    >>> V = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1, 0], [2, 1, 0]]
    >>> P = PolygonMesh(V, [0, 4, 8], [0, 1, 4, 3, 1, 2, 5, 4])
    >>> P.n_faces, P.n_edges, P.euler_characteristic(), P.n_boundary_loops()
    (2, 7, 1, 1)
    >>> P.counts.tolist()
    [4, 4]
    """

    V: FloatArray
    offsets: IndexArray
    indices: IndexArray

    def __init__(self, V: ArrayLike, offsets: ArrayLike, indices: ArrayLike) -> None:
        Vv = as_vertices(V, require_finite=True)
        off = _as_index_array(offsets, "offsets")
        idx = _as_index_array(indices, "indices")
        if off.size == 0:
            raise MeshError("face offsets need at least one entry (0 for no faces)")
        _check(off, idx, Vv.shape[0])
        for name, a in (("V", Vv), ("offsets", off), ("indices", idx)):
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    # -- sizes -------------------------------------------------------------------------

    @property
    def n_vertices(self) -> int:
        """Number of rows of ``V`` (referenced or not)."""
        return int(self.V.shape[0])

    @property
    def n_faces(self) -> int:
        """Number of polygons ``m``."""
        return int(self.offsets.size - 1)

    @cached_property
    def counts(self) -> IndexArray:
        """(m,) int64: the number of corners of each face."""
        return np.diff(self.offsets)

    @cached_property
    def owner(self) -> IndexArray:
        """(c,) int64: the face of each corner."""
        return np.repeat(np.arange(self.n_faces, dtype=np.int64), self.counts)

    @cached_property
    def next_corner(self) -> IndexArray:
        """(c,) int64: the next corner of the same face (cyclically)."""
        c = np.arange(self.indices.size, dtype=np.int64) + 1
        last = self.offsets[1:] - 1
        c[last] = self.offsets[:-1]
        return c

    def __repr__(self) -> str:
        return (f"PolygonMesh(n_vertices={self.n_vertices}, n_faces={self.n_faces}, "
                f"corners={self.indices.size})")

    # -- edges -------------------------------------------------------------------------

    @cached_property
    def _edges(self) -> tuple[IndexArray, IndexArray, IndexArray]:
        a = self.indices
        b = self.indices[self.next_corner]
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        key = lo * np.int64(max(self.n_vertices, 1)) + hi
        uniq, side_edge, count = np.unique(key, return_inverse=True, return_counts=True)
        n = max(self.n_vertices, 1)
        E = np.stack([uniq // n, uniq % n], axis=1)
        return E, side_edge.reshape(-1), count

    @property
    def edges(self) -> IndexArray:
        """(e, 2) int64: the polygon edges, sorted, each as ``(lo, hi)``."""
        return self._edges[0]

    @property
    def side_edge(self) -> IndexArray:
        """(c,) int64: the edge of the side from each corner to the next."""
        return self._edges[1]

    @property
    def edge_face_count(self) -> IndexArray:
        """(e,) int64: how many polygon sides lie on each edge."""
        return self._edges[2]

    @property
    def n_edges(self) -> int:
        """Number of distinct polygon edges ``e``."""
        return int(self.edges.shape[0])

    # -- topology ----------------------------------------------------------------------

    def _referenced(self) -> np.ndarray:
        used = np.zeros(self.n_vertices, dtype=bool)
        used[self.indices] = True
        return used

    def euler_characteristic(self) -> int:
        r"""Euler characteristic :math:`\chi = |V| - |E| + |F|` of the polygon mesh.

        Returns
        -------
        chi : int
            With :math:`|V|` the referenced vertices, :math:`|E|` the polygon
            edges and :math:`|F|` the polygons: 2 for a quad cube, 0 for a quad
            torus, 1 for a disc.

        Examples
        --------
        >>> import ddgkit as ddg
        >>> ddg.quad_cube(2).euler_characteristic()
        2
        """
        return int(self._referenced().sum()) - self.n_edges + self.n_faces

    def n_boundary_loops(self) -> int:
        """Number of boundary loops (pieces of the graph of edges with one side).

        Returns
        -------
        b : int
            0 for a closed mesh; on a manifold the number of boundary cycles.

        Examples
        --------
        >>> import ddgkit as ddg
        >>> ddg.quad_grid(3, 2).n_boundary_loops()
        1
        """
        B = self.edges[self.edge_face_count == 1]
        if B.shape[0] == 0:
            return 0
        n = self.n_vertices
        G = sp.coo_array((np.ones(B.shape[0], dtype=np.int8), (B[:, 0], B[:, 1])),
                         shape=(n, n)).tocsr()
        _, lab = _graph_components(G, directed=False)
        return int(np.unique(lab[B[:, 0]]).size)

    def n_components(self) -> int:
        """Number of connected pieces (joined by polygon edges; unused vertices not counted).

        Returns
        -------
        c : int

        Examples
        --------
        >>> import ddgkit as ddg
        >>> ddg.quad_torus(8, 4).n_components()
        1
        """
        n = self.n_vertices
        E = self.edges
        G = sp.coo_array((np.ones(E.shape[0], dtype=np.int8), (E[:, 0], E[:, 1])),
                         shape=(n, n)).tocsr()
        _, lab = _graph_components(G, directed=False)
        return int(np.unique(lab[self._referenced()]).size)

    def _nonmanifold(self) -> tuple[str, int] | None:
        """``("edge", e)`` or ``("vertex", v)`` of the first non-manifold element, or None."""
        over = np.flatnonzero(self.edge_face_count > 2)
        if over.size:
            return "edge", int(over[0])
        # corners at a vertex joined across interior edges must form one fan
        c = self.indices.size
        if c == 0:
            return None
        nxt = self.next_corner
        e = self.side_edge
        order = np.argsort(e, kind="stable")
        es = e[order]
        pair = np.flatnonzero(es[1:] == es[:-1])
        s1, s2 = order[pair], order[pair + 1]  # the two sides of an interior edge
        # side s runs from corner s to nxt[s]; join the corners that sit at the same vertex
        a1, b1 = s1, nxt[s1]
        same = self.indices[s2] == self.indices[a1]
        a2 = np.where(same, s2, nxt[s2])
        b2 = np.where(same, nxt[s2], s2)
        G = sp.coo_array((np.ones(2 * pair.size, dtype=np.int8),
                          (np.concatenate([a1, b1]), np.concatenate([a2, b2]))),
                         shape=(c, c)).tocsr()
        _, lab = _graph_components(G, directed=False)
        key = np.unique(self.indices * np.int64(c) + lab)
        verts, nfans = np.unique(key // c, return_counts=True)
        bad = verts[nfans > 1]
        if bad.size:
            return "vertex", int(bad[0])
        return None

    def check_manifold(self) -> None:
        """Raise :class:`NonManifoldError` unless the polygon mesh is a manifold.

        A manifold has every edge on one or two polygons and, at each vertex,
        the polygons around it joined across edges into one fan (a disc or a
        half-disc).

        Returns
        -------
        None

        Raises
        ------
        NonManifoldError
            Naming the first edge on three or more polygons (``.edge``) or
            the first vertex whose polygons form several fans (``.vertex``).

        Examples
        --------
        >>> import ddgkit as ddg
        >>> ddg.quad_cube(1).check_manifold()
        """
        bad = self._nonmanifold()
        if bad is None:
            return
        kind, i = bad
        if kind == "edge":
            raise NonManifoldError(f"edge {i} {self.edges[i].tolist()} lies on "
                                   f"{int(self.edge_face_count[i])} polygons", edge=i)
        raise NonManifoldError(f"vertex {i} is non-manifold: its polygons form several fans",
                               vertex=i)

    def is_manifold(self) -> bool:
        """Whether :meth:`check_manifold` passes.

        Returns
        -------
        bool

        Examples
        --------
        >>> import ddgkit as ddg
        >>> ddg.quad_grid(2, 2).is_manifold()
        True
        """
        return self._nonmanifold() is None

    def _interior_sides(self) -> tuple[IndexArray, IndexArray, np.ndarray]:
        e = self.side_edge
        order = np.argsort(e, kind="stable")
        es = e[order]
        pair = np.flatnonzero(es[1:] == es[:-1])
        s1, s2 = order[pair], order[pair + 1]
        agree = self.indices[s1] == self.indices[s2]  # traversed in the same direction
        return s1, s2, agree

    def is_oriented(self) -> bool:
        """Whether every interior edge is traversed in opposite directions by its two polygons.

        Returns
        -------
        bool
            False as well on a non-manifold edge (three or more polygons).

        Examples
        --------
        >>> import ddgkit as ddg
        >>> ddg.quad_torus(6, 4).is_oriented()
        True
        """
        if np.any(self.edge_face_count > 2):
            return False
        return not bool(self._interior_sides()[2].any())

    def is_orientable(self) -> bool:
        """Whether flipping some polygons makes the mesh oriented (edge-manifold meshes).

        Returns
        -------
        bool
            False for a Moebius strip, or with an edge on three or more polygons.

        Notes
        -----
        A graph on two copies ``(f, kept)``, ``(f, flipped)`` of each polygon,
        joined across each interior edge so that the two sides disagree: the
        mesh is orientable iff no polygon's two copies are connected. O(c log c).

        Examples
        --------
        >>> import ddgkit as ddg
        >>> ddg.quad_cube(2).is_orientable()
        True
        """
        if np.any(self.edge_face_count > 2):
            return False
        s1, s2, agree = self._interior_sides()
        m = self.n_faces
        f, g = self.owner[s1], self.owner[s2]
        # agree: one of the two must flip, (f,0)-(g,1); opposite: (f,0)-(g,0)
        gg = g + np.where(agree, m, 0)
        rows = np.concatenate([f, f + m])
        cols = np.concatenate([gg, np.where(agree, g, g + m)])
        G = sp.coo_array((np.ones(rows.size, dtype=np.int8), (rows, cols)),
                         shape=(2 * m, 2 * m)).tocsr()
        _, lab = _graph_components(G, directed=False)
        return not bool(np.any(lab[:m] == lab[m:]))

    def genus(self) -> int:
        r"""Genus of an orientable manifold polygon mesh, summed over its pieces.

        .. math:: g = \frac{2c - \chi - b}{2}

        with :math:`c` pieces, :math:`b` boundary loops and :math:`\chi` from
        :meth:`euler_characteristic`.

        Returns
        -------
        g : int

        Raises
        ------
        NonManifoldError
            If the mesh is not a manifold (naming the edge or vertex) or not
            orientable.

        Examples
        --------
        >>> import ddgkit as ddg
        >>> ddg.quad_torus(8, 4).genus(), ddg.quad_cube(2).genus()
        (1, 0)
        """
        self.check_manifold()
        if not self.is_orientable():
            raise NonManifoldError("the polygon mesh is not orientable, so its genus is "
                                   "undefined")
        twice = 2 * self.n_components() - self.euler_characteristic() - self.n_boundary_loops()
        return twice // 2

    def triangles(self) -> IndexArray:
        """(t, 3) int64: the triangle faces (polygons with 3 corners), in order.

        Returns
        -------
        F : (t, 3) numpy.ndarray of int64

        Examples
        --------
        >>> P = PolygonMesh([[0, 0], [1, 0], [0, 1], [1, 1]], [0, 3, 6], [0, 1, 2, 1, 3, 2])
        >>> P.triangles().tolist()
        [[0, 1, 2], [1, 3, 2]]
        """
        tri = np.flatnonzero(self.counts == 3)
        s = self.offsets[tri]
        return np.stack([self.indices[s], self.indices[s + 1], self.indices[s + 2]], axis=1)


def polygon_mesh(V: ArrayLike, polygons: ArrayLike | Sequence[Sequence[int]]) -> PolygonMesh:
    """A :class:`PolygonMesh` from positions and a list of polygons.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    polygons : (m, k) array_like of int, or sequence of sequences of int
        The faces: a rectangular array (all with ``k`` corners) or a ragged list.

    Returns
    -------
    PolygonMesh

    Raises
    ------
    MeshError
        As :class:`PolygonMesh`, naming the face.

    Examples
    --------
    >>> P = polygon_mesh([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0]],
    ...                  [[0, 1, 2, 3], [1, 4, 2]])
    >>> P.offsets.tolist(), P.indices.tolist()
    ([0, 4, 7], [0, 1, 2, 3, 1, 4, 2])
    """
    try:
        a = np.asarray(polygons)
        ragged = a.dtype == object
    except ValueError:
        ragged = True
    if not ragged and a.ndim == 2:
        counts = np.full(a.shape[0], a.shape[1], dtype=np.int64)
        flat = a.reshape(-1)
    elif not ragged and a.size == 0:
        counts, flat = np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    else:
        rows = [np.asarray(r).reshape(-1) for r in polygons]  # type: ignore[union-attr]
        counts = np.array([r.size for r in rows], dtype=np.int64)
        flat = np.concatenate(rows) if rows else np.zeros(0, dtype=np.int64)
    offsets = np.zeros(counts.size + 1, dtype=np.int64)
    np.cumsum(counts, out=offsets[1:])
    return PolygonMesh(V, offsets, flat)
