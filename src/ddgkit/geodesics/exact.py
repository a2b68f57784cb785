"""Exact polyhedral geodesic distance by window propagation (SCOPE G1).

The propagation is compiled with numba in :mod:`ddgkit._kernels.exact_geodesic`,
imported only when a solver is first built, so ``import ddgkit`` stays free
of numba.
"""

from __future__ import annotations

import math

import numpy as np

from .._frame import scale_back as _scale_back
from .._frame import unit_frame as _unit_frame
from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_indices, as_mesh, mesh_function
from ..mesh.edges import edge_topology_unchecked
from .fast_marching import _morton_order

__all__ = ["exact_geodesic_distance", "ExactGeodesicSolver"]

#: a face is cut (treated as absent for unfolding) when one of its heights is
#: below this fraction of its longest side
_DEGENERATE_RTOL = 1e-12
#: interior vertices whose angle sum exceeds 2 pi by more than this emit
#: windows (saddles, where shortest paths may bend). A flat vertex (angle sum
#: 2 pi to rounding: the midpoints of a subdivided mesh, a planar region) does
#: not: the two windows split at it meet along the straight ray through it, so
#: nothing is left uncovered; a saddle's uncovered wedge is narrower than this
#: angle, below the pruning tolerance in the unit frame
_FLAT_ATOL = 1e-12
#: slack (in the unit frame) before a window is cut as beaten by a vertex
_TRIM_TOL = 1e-12
#: rows of the window table reserved per face (a 100k-face scan makes about 20
#: windows per face; pages never touched cost nothing, a doubling copies the
#: table), at most 2^24 rows (1 GiB of address space) up front
_ROWS_PER_FACE = 24
_ROWS_MAX = 1 << 24


@mesh_function
def exact_geodesic_distance(
    V: ArrayLike, F: ArrayLike, sources: ArrayLike, targets: ArrayLike | None = None
) -> FloatArray:
    r"""Exact polyhedral geodesic distance from the nearest source vertex (pointwise).

    The length of the shortest path on the surface of the triangle mesh
    (straight inside each triangle, bending only across edges and through
    vertices), from the nearest of ``sources`` to every vertex. This is the
    quantity the approximate methods (:func:`heat_method_distance`,
    :func:`fast_marching_distance`) estimate, and what pygeodesic and
    libigl's ``exact_geodesic`` compute.

    Algorithm: continuous Dijkstra by window propagation (Mitchell, Mount and
    Papadimitriou 1987; Surazhsky et al. 2005). A *window* is an interval of
    an edge together with the position of its (pseudo-)source ``s`` unfolded
    into the plane of the next face and the distance :math:`\sigma` of
    ``s``: a point ``x`` of the interval is at distance
    :math:`\sigma + \lVert x - s \rVert`. Windows are taken from a heap by
    their smallest distance and propagated across their face, splitting at
    the opposite vertex. Sources, and vertices where shortest paths may bend
    (saddles: angle sum above :math:`2\pi`; boundary and non-manifold
    vertices), emit windows over all their opposite sides. Flat vertices
    (angle sum :math:`2\pi` to within ``1e-12``, such as the midpoints of a
    subdivided mesh) do not, unlike in pygeodesic and libigl: a shortest
    path runs straight through one, along the ray where the two windows split
    at it meet.
    Windows are pruned two ways when they are made, each time keeping only
    the parts where the window may still be shortest (a real path shorter by
    more than ``1e-12`` of the mesh size beats it):

    * by the vertex distances, as in the improved Chen-Han algorithm (Xin
      and Wang 2009) and vertex-oriented triangle propagation (Qin et al.
      2016): the part where :math:`\sigma + \lVert x - s \rVert` exceeds
      :math:`d_a + \lVert x - a \rVert` for an endpoint ``a`` of its edge is
      a prefix or suffix of the interval and is cut; a window that the far
      corner ``c`` of its face beats at both ends is beaten everywhere
      (the set where it loses to ``c`` is convex) and is dropped;
    * against the other windows on the same edge (Surazhsky et al.): the
      crossing of two distance functions solves a quadratic, and each window
      loses the pieces at the ends of its interval where the other is
      shorter (a window entering the same face as an older one with equal
      distances to rounding is dropped, so duplicates do not multiply).
      A window cut to nothing later is skipped when it leaves the heap; the
      vertex test is not repeated there (it pruned 0.07 % of the windows on
      a 100k-face scan and cost 3 % of the time).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles. Need not be manifold or oriented: see Notes.
    sources : int or (s,) array_like of int
        Source vertices; with several, the distance to the nearest one.
    targets : int or (t,) array_like of int, optional
        Only these vertices are wanted: the propagation stops once all of
        them are final, and only their distances are returned.

    Returns
    -------
    d : (n,) or (t,) numpy.ndarray of float64
        Distance in units of ``V`` (0 at the sources), at every vertex or at
        ``targets`` in their order. ``+inf`` at vertices no face path joins
        to a source (the one non-finite value ddgkit returns on purpose).

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed, or distances overflow float64.
    ParameterError
        If ``sources`` or ``targets`` is empty or holds a vertex out of range
        (names the argument and the vertex).

    See Also
    --------
    ExactGeodesicSolver : Preprocesses the mesh once for many queries.
    fast_marching_distance : First-order approximation, faster.
    heat_method_distance : Approximation from a heat flow, factorised once.

    Notes
    -----
    Non-manifold and degenerate input is handled by cutting: propagation
    never crosses an edge with one face (boundary) or more than two faces
    (non-manifold), nor enters a face one of whose heights is below
    ``1e-12`` of its longest side (degenerate). The endpoints of such an
    edge, and the vertices of such faces, emit windows, so distance still
    flows around and along them (a path may turn at a vertex of a cut edge,
    never cross the edge in its interior). A vertex whose faces form several
    fans (a pinch) emits windows into all of them: paths pass through it.
    On a manifold mesh nothing is cut and the result is the exact polyhedral
    distance. Faces need not be consistently oriented.

    Scale: the propagation runs on the positions divided by a power of two
    near the mesh's extent (exact) and the distances are multiplied back, so
    coordinates from 1e-300 to 1e300 give the scaled distances.

    Accuracy: agrees with pygeodesic (Kirsanov's implementation of
    Surazhsky et al.) to about 1e-13 relative on manifold meshes, and with
    the Euclidean distance on flat meshes to rounding
    (tests/test_exact_geodesic.py).

    Cost: O(m log m) preprocessing (the library's edge topology, a Z-order
    renumbering for memory locality, one compiled pass over the faces); the
    propagation makes O(m) to O(m^1.5) windows in practice (worst case
    O(m^2)), each O(log m) through the heap plus a scan of the windows on its
    edge, kept nearly sorted by position so that the scan stops early.
    Measured (``benchmarks/run.py --ops exact``, one call each, preprocessing
    included on both sides, 2 shared cores): nefertiti (99,938 faces, a scan,
    about 20 windows per face) 0.89 s against pygeodesic's 2.11 s (ratio
    0.42; igl's ``exact_geodesic`` 21 s); ogre subdivided once (496,032
    faces, three quarters of its vertices flat) 2.13 s against 5.14 s
    (0.41). With ``targets`` near the sources the propagation stops early.

    References
    ----------
    .. [1] J. S. B. Mitchell, D. M. Mount, C. H. Papadimitriou. The discrete
           geodesic problem. SIAM Journal on Computing 16(4), 1987.
    .. [2] V. Surazhsky, T. Surazhsky, D. Kirsanov, S. J. Gortler, H. Hoppe.
           Fast exact and approximate geodesics on meshes. ACM Transactions
           on Graphics 24(3) (SIGGRAPH), 2005.
    .. [3] S.-Q. Xin, G.-J. Wang. Improving Chen and Han's algorithm on the
           discrete geodesic problem. ACM Transactions on Graphics 28(4),
           2009.
    .. [4] Y. Qin, X. Han, H. Yu, Y. Yu, J. Zhang. Fast and exact discrete
           geodesic computation based on triangle-oriented wavefront
           propagation. ACM Transactions on Graphics 35(4) (SIGGRAPH), 2016.

    Examples
    --------
    A flat strip of two triangles: the distance to the far corner is the
    straight line across both faces.

    >>> V = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    >>> F = [[0, 1, 3], [1, 2, 3]]
    >>> exact_geodesic_distance(V, F, 0).round(12).tolist()
    [0.0, 1.0, 1.414213562373, 1.0]
    >>> exact_geodesic_distance(V, F, 0, targets=[2]).round(12).tolist()
    [1.414213562373]
    """
    return ExactGeodesicSolver(V, F).distance(sources, targets)


def _match_sides(F: IndexArray, n: int, cut: np.ndarray, FI: IndexArray) -> int:
    """Fill ``FI``'s columns 3-11: faces across, their side indices (-1 when cut), edge ids.

    Edge ids are the library's edge numbering (:func:`ddgkit.mesh.edges.edge_topology`);
    a side is matched only on an edge with exactly two faces, neither of them cut.
    Returns the number of edges.
    """
    from .._kernels.topology import edge_face_slots

    topo = edge_topology_unchecked(F, n)
    ne = topo.E.shape[0]
    face = np.empty((2, ne), dtype=np.int64)
    sign = np.empty((2, ne), dtype=np.int64)
    edge_face_slots(topo.FE, topo.FE_sign, ne, face, sign)
    e = np.flatnonzero(topo.edge_face_count == 2)
    f0, f1 = face[0, e], face[1, e]
    ok = (f0 != f1) & ~cut[f0] & ~cut[f1]
    e, f0, f1 = e[ok], f0[ok], f1[ok]
    k0 = np.argmax(topo.FE[f0] == e[:, None], axis=1)  # the side of f0 on edge e
    k1 = np.argmax(topo.FE[f1] == e[:, None], axis=1)
    FI[:, 3:9] = -1
    FI[f0, 3 + k0] = f1
    FI[f1, 3 + k1] = f0
    FI[f0, 6 + k0] = k1
    FI[f1, 6 + k1] = k0
    FI[:, 9:12] = topo.FE
    return ne


class ExactGeodesicSolver:
    """Exact polyhedral distance with the mesh preprocessing done once.

    The constructor validates the mesh, measures the sides, matches the
    faces across edges (cutting boundary, non-manifold and degenerate ones)
    and marks the vertices that emit windows; :meth:`distance` then only
    propagates. See :func:`exact_geodesic_distance` for the method.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.

    Attributes
    ----------
    n_windows : int
        Windows created by the last :meth:`distance` call (0 before).

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.

    See Also
    --------
    exact_geodesic_distance : One-off wrapper.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.grid(5, 5)
    >>> solver = ExactGeodesicSolver(V, F)
    >>> d = solver.distance(0)
    >>> bool(abs(d - np.linalg.norm(V - V[0], axis=1)).max() < 1e-12)
    True
    """

    @mesh_function
    def __init__(self, V: ArrayLike, F: ArrayLike) -> None:
        Vv, Ff = as_mesh(V, F)
        n = Vv.shape[0]
        m = Ff.shape[0]
        self._n = n
        self.n_windows = 0
        Vv, self._scale = _unit_frame(Vv, Ff)
        # propagate on a copy renumbered along a Z-order curve (vertices, then
        # faces by their first vertex): far better memory locality on large
        # meshes; distance() maps the result back
        perm = _morton_order(Vv) if n else np.zeros(0, dtype=np.int64)
        self._inv = np.zeros(n, dtype=np.int64)
        self._inv[perm] = np.arange(n, dtype=np.int64)
        Ff = self._inv[Ff]
        Ff = np.ascontiguousarray(Ff[np.argsort(Ff.min(axis=1), kind="stable")])
        Vv = Vv[perm]
        from .._kernels import exact_geodesic as K

        # what the propagation reads of a face, in two rows (a few cache lines
        # instead of one per array): FG the side lengths and the corners in
        # their sides' frames, FI the corners, faces across, their side
        # indices and edge ids
        FG = np.empty((m, 9))
        asum = np.zeros(n)  # angle sums
        K.face_frames(Vv, Ff, FG, asum)
        lmax = FG[:, :3].max(axis=1) if m else np.zeros(0)
        cut: np.ndarray = np.asarray(~(FG[:, 6:] > _DEGENERATE_RTOL * lmax[:, None]).all(axis=1))
        FG[cut, 6:] = 1.0  # never read through a cut face
        FI = np.empty((m, 12), dtype=np.int64)
        FI[:, :3] = Ff
        self._n_edges = _match_sides(Ff, n, cut, FI)
        nbr = FI[:, 3:6]
        order = np.argsort(Ff.ravel(), kind="stable")
        self._vf_face = np.ascontiguousarray(order // 3)
        self._vf_corner = np.ascontiguousarray(order % 3)
        self._vf_ptr = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(np.bincount(Ff.ravel(), minlength=n), out=self._vf_ptr[1:])
        open_side = nbr < 0
        on_cut = np.zeros(n, dtype=bool)
        for k in range(3):  # the endpoints of cut sides
            on_cut[Ff[open_side[:, k], (k + 1) % 3]] = True
            on_cut[Ff[open_side[:, k], (k + 2) % 3]] = True
        pseudo = on_cut | (asum > 2.0 * math.pi + _FLAT_ATOL)
        if m:
            pseudo |= K.vertex_fans(Ff, n, nbr, self._vf_ptr, self._vf_face, self._vf_corner)
        self._pseudo = pseudo
        self._FI = FI
        self._FG = FG

    def __repr__(self) -> str:
        return f"ExactGeodesicSolver(n={self._n}, m={self._FI.shape[0]})"

    def distance(self, sources: ArrayLike, targets: ArrayLike | None = None) -> FloatArray:
        """Exact distance from the nearest of ``sources`` (pointwise).

        Parameters
        ----------
        sources : int or (s,) array_like of int
            Source vertices.
        targets : int or (t,) array_like of int, optional
            Vertices wanted (the propagation stops once they are final).

        Returns
        -------
        d : (n,) or (t,) numpy.ndarray of float64
            As :func:`exact_geodesic_distance`.

        Raises
        ------
        ParameterError
            If ``sources`` or ``targets`` is empty or out of range.

        Examples
        --------
        >>> V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]]   # vertex 3 is unused
        >>> ExactGeodesicSolver(V, [[0, 1, 2]]).distance(0).tolist()
        [0.0, 1.0, 1.0, inf]
        """
        src = np.unique(self._inv[as_indices(sources, self._n, name="sources")])
        tgt = None if targets is None else as_indices(targets, self._n, name="targets")
        d = np.full(self._n, np.inf)
        if self._FI.shape[0] == 0:
            d[src] = 0.0
            self.n_windows = 0
        else:
            from .._kernels import exact_geodesic as K

            stop = np.zeros(0, dtype=np.int64) if tgt is None else np.unique(self._inv[tgt])
            self.n_windows = int(K.propagate(
                self._FI, self._FG, self._n_edges, self._pseudo,
                self._vf_ptr, self._vf_face, self._vf_corner, src, stop, d, _TRIM_TOL,
                min(max(1024, _ROWS_PER_FACE * self._FI.shape[0]), _ROWS_MAX),
            ))
        d = d[self._inv]
        if tgt is not None:
            return _scale_back(d[tgt], self._scale)
        return _scale_back(d, self._scale)
