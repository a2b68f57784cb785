r"""Shortest paths and geodesic loops by edge flips: FlipOut (Sharp and Crane 2020; SCOPE V4).

A path along mesh edges (Dijkstra's) is straightened into a *locally
shortest* geodesic of the piecewise-flat surface. The path lives in an
intrinsic triangulation of the surface (the input's, flipped as needed, kept
inside the solver): at a path vertex ``b`` between edges ``a b`` and ``b c``
the two wedges of triangles on either side have angles :math:`\beta_L +
\beta_R = \Theta_b` (the vertex's total angle). Where the smaller is below
:math:`\pi`, the path can be shortened on that side: *FlipOut* flips each
edge ``b x`` of the wedge whose far vertex ``x`` sees an angle below
:math:`\pi` between its two wedge triangles (the flip is then possible: the
quad is convex at ``b`` and at ``x``), until none is left; the outer chain
``a = x_0, x_1, ..., x_r = c`` of the wedge is then convex towards ``b`` and
strictly shorter than ``a b c``, and replaces it. Wedges are taken smallest
angle first. The result has both angles :math:`\ge \pi - 10^{-6}` at every
free path vertex: it is a geodesic (straight in the flattened wedges), whose
length is never more than the Dijkstra path's. On a convex surface the
locally shortest path between two vertices is in practice the shortest, so
its length is the exact polyhedral geodesic distance (checked against
pygeodesic's exact algorithm in the tests).

The intrinsic edges of the result are laid over the input faces by walking
straight (:mod:`ddgkit.geodesics.tracing`'s face walk) from each edge's
start vertex, in the direction its *signpost* gives: every flip records the
angle at which the new edge leaves its two vertices, in the tangent spaces
of :mod:`ddgkit.geometry.tangent`. Edges that were never flipped are input
edges and need no walk.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from scipy.sparse.csgraph import dijkstra

from .._frame import unit_frame
from .._mesh import Mesh, mesh_input
from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_count, as_flag, as_indices, as_mesh, mesh_function
from ..errors import MeshError, ParameterError
from ..geometry.angles import corner_angles_of
from ..geometry.metric import metric_unchecked
from ..geometry.tangent import face_side_twins, tangent_spaces_of
from ..mesh.edges import edge_topology_unchecked

__all__ = ["EdgeFlipGeodesicSolver", "GeodesicPath", "flip_geodesic_path"]

#: a path vertex is straight when both its wedge angles are at least ``pi - ANGLE_TOL``
ANGLE_TOL = 1e-6


class GeodesicPath(NamedTuple):
    """A geodesic path or loop on a triangle mesh (see :class:`EdgeFlipGeodesicSolver`)."""

    points: FloatArray
    """(k, 3) the polyline on the surface: vertices and edge crossings, in order (a loop
    ends where it starts)."""
    faces: IndexArray
    """(k,) a face holding each point (for a crossing, the face being left)."""
    barycentric: FloatArray
    """(k, 3) barycentric coordinates of each point in its face."""
    vertices: IndexArray
    """(j,) the mesh vertices the path passes through, in order, ends included."""
    length: float
    """Length of the path (units of ``V``), summed over its intrinsic edges."""
    n_flips: int
    """Intrinsic edge flips done."""
    is_geodesic: bool
    """Whether every free path vertex ended with both angles ``>= pi - 1e-6``."""


class EdgeFlipGeodesicSolver:
    r"""Shortest geodesic paths and loops by intrinsic edge flips (FlipOut).

    potpourri3d's ``EdgeFlipGeodesicSolver``: :meth:`path` is its
    ``find_geodesic_path(v_start, v_end)``, :meth:`path_through` with
    ``pinned=False`` its ``find_geodesic_path_poly(v_list)`` (with the default
    ``pinned=True`` the waypoints stay on the path) and :meth:`loop` its
    ``find_geodesic_loop(v_list)``. The method is in the module docstring
    (:mod:`ddgkit.geodesics.flip_paths`).

    Parameters
    ----------
    V : Mesh or (n, 3) array_like of float
        A :class:`~ddgkit.Mesh` (then ``F`` is omitted) or vertex positions.
    F : (m, 3) array_like of int, optional
        Triangles, consistently oriented and manifold (boundary allowed).
    max_flips : int, optional
        Cap on the flips of one query (default ``10 m + 1000``); a query that
        reaches it returns its path so far with ``is_geodesic=False``.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    NonManifoldError
        If a vertex's faces are not one consistently oriented fan.

    See Also
    --------
    flip_geodesic_path : One-off wrapper.
    geodesic_path : An approximate path down a distance field.
    GeodesicTracer : Straightest geodesics from a point and a direction.

    Notes
    -----
    Every query starts from the input triangulation, so queries are
    independent. Degenerate (zero-area) faces are mollified (every length
    grows by the same tiny amount, :mod:`ddgkit.geometry.metric`), so on such
    meshes lengths are those of the mollified metric. Lengths are computed in a
    frame scaled by an exact power of two, so meshes of any size up to the
    float64 limit work.

    Free path vertices are those between two path edges: the interior
    vertices of a path (not its ends, not the waypoints of
    :meth:`path_through`) and every vertex of a loop. Path edges are never
    flipped, so a path that touches itself can keep a vertex whose wedge
    holds another part of the path (then ``is_geodesic`` is False). At a
    boundary vertex the wedge on the boundary side is not shortened (its
    angle counts as infinite), so paths run along the boundary where the
    straight line would leave the surface.

    Cost: construction O(m log m) (edge table, tangent spaces, the corner
    lists); a query O(m) to copy the triangulation, Dijkstra's
    O(m log m), the flips (in practice a few per path vertex, each O(valence)
    with a heap of the path's joints) and the walk over the faces the path
    crosses, all compiled. Against potpourri3d: ``benchmarks/run.py --ops
    flipout``.

    References
    ----------
    .. [1] N. Sharp, K. Crane. You can find geodesic paths in triangle meshes by
           just flipping edges. ACM Transactions on Graphics 39(6), 2020.
    .. [2] N. Sharp, Y. Soliman, K. Crane. Navigating intrinsic triangulations.
           ACM Transactions on Graphics 38(4), 2019.

    Examples
    --------
    Between two vertices of a flat grid the path is the straight segment:

    >>> import ddgkit as ddg
    >>> V, F = ddg.grid(5, 5)
    >>> s = EdgeFlipGeodesicSolver(V, F)
    >>> p = s.path(0, 23)
    >>> round(p.length, 12), round(float(np.hypot(*(V[23] - V[0])[:2])), 12)
    (1.25, 1.25)
    >>> p.is_geodesic, p.points.shape[1]
    (True, 3)
    """

    def __init__(
        self, V: ArrayLike | Mesh, F: ArrayLike | None = None, *, max_flips: int | None = None
    ) -> None:
        mesh, V, F = mesh_input(V, F)
        Vv, Ff = as_mesh(V, F)
        n = int(Vv.shape[0])
        m = int(Ff.shape[0])
        self._max = (
            10 * m + 1000 if max_flips is None else as_count(max_flips, "max_flips", minimum=1)
        )
        topo = mesh.edge_topology if mesh is not None else edge_topology_unchecked(Ff, n)
        met = metric_unchecked(Vv, Ff, "mollify")
        T = face_side_twins(Ff, n, met.keep, topo)
        ts = tangent_spaces_of(corner_angles_of(met), Ff, T, n)
        from .._kernels.assembly import edge_graph
        from .._kernels.flipout import edge_sides

        self._V, self._F, self._n, self._m = Vv, Ff, n, m
        self._l = np.ascontiguousarray(met.lengths)
        self._s = float(met.scale)
        self._T = np.ascontiguousarray(T, dtype=np.int64)
        self._ang = np.ascontiguousarray(ts.angles)
        self._cor = np.ascontiguousarray(ts.corner_angles)
        self._rescale = np.ascontiguousarray(ts.scale)
        self._wrap = np.where(ts.boundary, np.inf, 2 * np.pi)
        self._used = ts.reference >= 0
        self._eid = np.ascontiguousarray(topo.FE.ravel(), dtype=np.int64)
        self._sideA, self._sideB = edge_sides(self._eid, self._T, int(topo.E.shape[0]))
        self._keys = topo.E[:, 0] * np.int64(n) + topo.E[:, 1]
        corners = np.argsort(Ff.ravel(), kind="stable")
        self._vptr = np.concatenate([[0], np.cumsum(np.bincount(Ff.ravel(), minlength=n))])
        self._vcorner = corners.astype(np.int64)
        Vu, _ = unit_frame(Vv, Ff)
        self._G = edge_graph(Vu, Ff, n)

    def __repr__(self) -> str:
        return f"EdgeFlipGeodesicSolver(n={self._n}, m={self._m})"

    # -- input ------------------------------------------------------------------------------
    def _vertices(self, vertices: ArrayLike, name: str, minimum: int) -> IndexArray:
        if np.ndim(vertices) != 1:
            raise ParameterError(f"`{name}` must be a list of vertex indices", parameter=name)
        v = as_indices(vertices, self._n, name=name)
        if v.size < minimum:
            raise ParameterError(
                f"`{name}` must hold at least {minimum} vertices, got {v.size}", parameter=name
            )
        unused = np.flatnonzero(~self._used[v])
        if unused.size:
            w = int(v[unused[0]])
            raise ParameterError(
                f"`{name}` holds vertex {w}, which no face uses (it is off the surface)",
                parameter=name, vertex=w,
            )
        return v

    def _dijkstra(self, a: int, b: int, name: str) -> IndexArray:
        """Vertices of a shortest edge path from ``a`` to ``b``."""
        from .._kernels.flipout import predecessor_path

        _, pred = dijkstra(self._G, directed=True, indices=a, return_predecessors=True)
        if pred[b] < 0:
            raise ParameterError(
                f"vertices {a} and {b} lie on different connected pieces of the mesh: no "
                "path joins them",
                parameter=name, vertex=b,
            )
        return predecessor_path(pred, a, b)

    # -- the query --------------------------------------------------------------------------
    def _run(
        self, chain: IndexArray, fixed: np.ndarray, closed: bool, what: str, given: IndexArray
    ) -> GeodesicPath:
        from .._kernels.flipout import flipout, path_signposts, trace_segments

        u, w = chain[:-1], chain[1:]
        lo, hi = np.minimum(u, w), np.maximum(u, w)
        e = np.searchsorted(self._keys, lo * np.int64(self._n) + hi).astype(np.int64)
        sA = self._sideA[e]
        tail = self._F[sA // 3, (sA % 3 + 1) % 3]
        d = (tail != u).astype(np.int64)
        F = self._F.copy()
        l = self._l.copy()
        T = self._T.copy()
        phi = self._ang.copy()
        eid = self._eid.copy()
        sideA = self._sideA.copy()
        sideB = self._sideB.copy()
        flipped = np.zeros(sideA.size, dtype=bool)
        inpath = np.bincount(e, minlength=sideA.size).astype(np.int64)
        pE, pD, flips, stuck, status = flipout(
            F, l, T, phi, self._rescale, self._wrap, eid, sideA, sideB, flipped, inpath,
            e, d, fixed, closed, ANGLE_TOL, self._max,
        )
        if status == 2 and not closed:  # a path from a vertex back to itself: a point
            return self._point(int(chain[0]))
        if status == 2:
            raise ParameterError(
                f"the loop through vertices {given.tolist()[:20]} shrinks to a point (it "
                "bounds a disc of the surface): there is no geodesic loop in its class",
                parameter="vertices",
            )
        tails, heads, lengths, ang = path_signposts(F, l, phi, self._rescale, sideA, sideB, pE, pD)
        faces, bary, bad = trace_segments(
            self._l, self._T, self._ang, self._cor, self._rescale, self._vptr, self._vcorner,
            tails, heads, lengths, ang, ~flipped[pE], 3 * self._m + 16,
        )
        if bad >= 0:
            raise MeshError(
                f"the {what}'s edge from vertex {int(tails[bad])} to vertex {int(heads[bad])} "
                "could not be laid over the faces (its walk met the boundary or a degenerate "
                "face)",
                vertex=int(tails[bad]),
            )
        points = np.einsum("ki,kij->kj", bary, self._V[self._F[faces]])
        keep = np.ones(points.shape[0], dtype=bool)  # a crossing at a path vertex: once
        keep[1:] = (points[1:] != points[:-1]).any(axis=1)
        points, faces, bary = points[keep], faces[keep], bary[keep]
        with np.errstate(over="ignore"):
            length = float(np.sum(lengths)) * self._s
        if not np.isfinite(length):
            raise MeshError(
                f"the {what}'s length overflows float64; rescale the coordinates towards 1",
                vertex=int(chain[0]),
            )
        verts = np.concatenate([tails, heads[-1:]])
        return GeodesicPath(points, faces, bary, verts, length, int(flips),
                            bool(status == 0 and stuck == 0))

    def _point(self, v: int) -> GeodesicPath:
        c = int(self._vcorner[self._vptr[v]])
        b = np.zeros((1, 3))
        b[0, c % 3] = 1.0
        return GeodesicPath(self._V[[v]].copy(), np.array([c // 3]), b, np.array([v]), 0.0, 0,
                            True)

    def path(self, source: int, target: int) -> GeodesicPath:
        """A shortest geodesic from vertex ``source`` to vertex ``target``.

        potpourri3d: ``find_geodesic_path(v_start, v_end)``. The Dijkstra
        edge path, straightened by FlipOut: a *locally* shortest geodesic,
        never longer than the Dijkstra path; on the meshes of the tests it is
        the globally shortest one for most pairs (on an irregular convex
        polyhedron 24 of 29 random pairs, equal to the exact distance to
        5e-15; the others are longer geodesics, the same potpourri3d finds).

        Parameters
        ----------
        source, target : int
            Vertices (used by some face, on one connected piece).

        Returns
        -------
        GeodesicPath
            ``points`` (k, 3) from ``source`` to ``target``, their faces and
            barycentric coordinates, the vertices passed, ``length``. When
            ``source == target``: the one-point path of length 0.

        Raises
        ------
        ParameterError
            If a vertex is out of range or used by no face (names it), or the
            two lie on different connected pieces (names both).

        Examples
        --------
        >>> import ddgkit as ddg
        >>> V, F = ddg.grid(5, 5)
        >>> EdgeFlipGeodesicSolver(V, F).path(0, 24).vertices.tolist()
        [0, 6, 12, 18, 24]
        """
        for x, nm in ((source, "source"), (target, "target")):
            if np.ndim(x) != 0:
                raise ParameterError(f"`{nm}` must be one vertex index", parameter=nm)
        a = int(self._vertices([source], "source", 1)[0])
        b = int(self._vertices([target], "target", 1)[0])
        if a == b:
            return self._point(a)
        chain = self._dijkstra(a, b, "target")
        fixed = np.zeros(chain.size - 1, dtype=bool)
        fixed[-1] = True
        return self._run(chain, fixed, False, "path", np.array([a, b]))

    def path_through(self, vertices: ArrayLike, *, pinned: bool = True) -> GeodesicPath:
        """A geodesic through waypoints, or tightened from the edge path through them.

        The start is the chain of Dijkstra paths ``vertices[0] -> vertices[1]
        -> ...``, straightened as in :meth:`path`, all pieces in one
        triangulation. With ``pinned`` (the default) the waypoints stay on the
        path (it may bend there) and each piece is a shortest geodesic
        between its two waypoints. With ``pinned=False`` only the two ends
        stay: the path slides like a rubber band to a locally shortest
        geodesic in the class of the initial one, which is potpourri3d's
        ``find_geodesic_path_poly(v_list)``.

        Parameters
        ----------
        vertices : (k,) array_like of int
            At least two vertices; a repeated consecutive vertex is skipped.
        pinned : bool
            Keep the waypoints on the path.

        Returns
        -------
        GeodesicPath
            The joined path, from ``vertices[0]`` to ``vertices[-1]``; the
            one-point path when all are one vertex, or when, unpinned, the
            ends are one vertex and the path between shrinks to it.

        Raises
        ------
        ParameterError
            On a bad vertex (names it) or two consecutive waypoints on
            different connected pieces.

        Examples
        --------
        >>> import ddgkit as ddg
        >>> V, F = ddg.grid(5, 5)
        >>> s = EdgeFlipGeodesicSolver(V, F)
        >>> round(s.path_through([0, 4, 24]).length, 12)
        2.0
        >>> round(s.path_through([0, 4, 24], pinned=False).length, 12)   # the diagonal
        1.414213562373
        """
        pin = as_flag(pinned, "pinned")
        v = self._vertices(vertices, "vertices", 2)
        v = v[np.concatenate([[True], v[1:] != v[:-1]])]
        if v.size == 1:
            return self._point(int(v[0]))
        pieces = [self._dijkstra(int(a), int(b), "vertices")
                  for a, b in zip(v[:-1], v[1:], strict=True)]
        chain = np.concatenate([pieces[0]] + [p[1:] for p in pieces[1:]])
        fixed = np.zeros(chain.size - 1, dtype=bool)
        fixed[-1] = True
        if pin:
            fixed[np.cumsum([p.size - 1 for p in pieces]) - 1] = True
        return self._run(chain, fixed, False, "path", v)

    def loop(self, vertices: ArrayLike) -> GeodesicPath:
        """A closed geodesic, shortened from the edge loop through ``vertices``.

        potpourri3d: ``find_geodesic_loop(v_list)``. The start is the loop of
        Dijkstra paths ``v0 -> v1 -> ... -> v0``; every vertex of it is free,
        so the loop slides to a locally shortest closed geodesic in its
        homotopy class (around a cylinder: its waist).

        Parameters
        ----------
        vertices : (k,) array_like of int
            At least two vertices the initial loop passes through.

        Returns
        -------
        GeodesicPath
            ``points`` with the last point equal to the first.

        Raises
        ------
        ParameterError
            On a bad vertex, vertices on different pieces, or a loop that
            shrinks to a point (it bounds a disc).

        Examples
        --------
        Around a cylinder of radius 1, from a slanted loop to the waist circle:

        >>> import ddgkit as ddg
        >>> V, F = ddg.cylinder(radius=1.0, height=2.0, n_around=32, n_height=8)
        >>> ring = [int(np.argmin(((V - p) ** 2).sum(1))) for p in
        ...         [[1, 0, 0.5], [-0.5, 0.87, 0.9], [-0.5, -0.87, 1.5]]]
        >>> p = EdgeFlipGeodesicSolver(V, F).loop(ring)
        >>> round(p.length / (2 * np.pi), 3)
        0.998
        """
        v = self._vertices(vertices, "vertices", 2)
        v = v[np.concatenate([[True], v[1:] != v[:-1]])]
        if v.size > 1 and v[-1] == v[0]:
            v = v[:-1]
        if v.size < 2:
            raise ParameterError("`vertices` must hold at least 2 distinct vertices for a loop",
                                 parameter="vertices")
        w = np.concatenate([v, v[:1]])
        pieces = [self._dijkstra(int(a), int(b), "vertices")
                  for a, b in zip(w[:-1], w[1:], strict=True)]
        chain = np.concatenate([pieces[0]] + [p[1:] for p in pieces[1:]])
        fixed = np.zeros(chain.size - 1, dtype=bool)
        return self._run(chain, fixed, True, "loop", v)


@mesh_function
def flip_geodesic_path(
    V: ArrayLike, F: ArrayLike, source: int, target: int, *, via: ArrayLike | None = None
) -> GeodesicPath:
    """A shortest geodesic between two vertices by edge flips, one-off.

    :class:`EdgeFlipGeodesicSolver` (see there for the method, the result
    and the cost): ``path(source, target)``, or ``path_through([source,
    *via, target])`` with waypoints.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles, consistently oriented and manifold.
    source, target : int
        The end vertices.
    via : (k,) array_like of int, optional
        Waypoints in between.

    Returns
    -------
    GeodesicPath
        Points, faces, barycentric coordinates, vertices and length.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    ParameterError
        On a bad vertex or vertices on different pieces.

    See Also
    --------
    EdgeFlipGeodesicSolver

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    >>> p = flip_geodesic_path(V, F, 0, 3)
    >>> bool(p.length <= ddg.dijkstra_distance(V, F, 0)[3])
    True
    """
    s = EdgeFlipGeodesicSolver(V, F)
    if via is None:
        return s.path(source, target)
    mid = np.atleast_1d(np.asarray(via))
    return s.path_through(np.concatenate([[source], mid, [target]]).astype(np.int64))
