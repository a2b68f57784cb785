"""Fast marching on triangle meshes (Kimmel and Sethian 1998; SCOPE A8).

The marching loop is compiled with numba (``@njit(cache=True)``) in the
private module ``_fmm_kernels``, which is imported only when
:func:`fast_marching_distance` is first called, so ``import ddgkit`` stays
free of numba. The first call in a fresh environment compiles the kernels
(a few seconds, cached on disk afterwards); later calls and later processes
reuse the cache.
"""

from __future__ import annotations

import numpy as np

from .._frame import column_extremes
from .._frame import scale_back as _scale_back
from .._frame import unit_frame as _unit_frame
from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_indices, as_mesh, mesh_function
from ..geometry.metric import metric_unchecked

__all__ = ["fast_marching_distance", "FastMarchingDistanceSolver"]


def _spread_bits(x: IndexArray) -> IndexArray:
    """Insert two zero bits between the low 10 bits of ``x`` (for a 3-D Morton key)."""
    x = x & 0x3FF
    x = (x | (x << 16)) & 0x030000FF
    x = (x | (x << 8)) & 0x0300F00F
    x = (x | (x << 4)) & 0x030C30C3
    x = (x | (x << 2)) & 0x09249249
    return x


def _morton_order(V: FloatArray) -> IndexArray:
    """Vertex order along a Z-order curve: neighbours end up close in memory."""
    lo, hi = column_extremes(V)
    # halved (exactly) so that spans near the float64 limit stay finite
    lo, hi = 0.5 * lo, 0.5 * hi
    span = float((hi - lo).max())
    if not span > 0:
        return np.arange(V.shape[0], dtype=np.int64)
    q = np.minimum(((0.5 * V - lo) / span * 1024.0).astype(np.int64), 1023)
    key = _spread_bits(q[:, 0]) | (_spread_bits(q[:, 1]) << 1) | (_spread_bits(q[:, 2]) << 2)
    return np.argsort(key, kind="stable").astype(np.int64)


def _csr_by(keys: IndexArray, n: int) -> tuple[IndexArray, IndexArray]:
    """CSR grouping of positions ``0..len(keys)-1`` by key in ``[0, n)``."""
    order = np.argsort(keys, kind="stable").astype(np.int64)
    ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(keys, minlength=n), out=ptr[1:])
    return ptr, order


@mesh_function
def fast_marching_distance(V: ArrayLike, F: ArrayLike, sources: ArrayLike) -> FloatArray:
    r"""Geodesic distance from the nearest source by fast marching (pointwise).

    Solves the eikonal equation :math:`\lVert \nabla d \rVert = 1`,
    :math:`d = 0` at the sources, with the upwind scheme of Kimmel and
    Sethian on the triangles: a vertex ``w`` of a triangle ``(w, a, b)``
    whose corners ``a`` and ``b`` are accepted gets

    .. math::

        d_w = \lVert w - s \rVert, \qquad
        \lVert s - a \rVert = d_a,\ \lVert s - b \rVert = d_b,

    the distance to the virtual planar source ``s`` unfolded beyond side
    ``ab``, when the ray from ``s`` to ``w`` crosses ``ab`` (otherwise the
    smaller of the two edge updates ``d_a + |wa|``, ``d_b + |wb|``).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles (need not be manifold; unfolding stops at boundary and
        non-manifold edges).
    sources : int or (s,) array_like of int
        Source vertices; with several, the distance to the nearest one.

    Returns
    -------
    d : (n,) numpy.ndarray of float64
        Distance in units of ``V``; exactly 0 at the sources. ``+inf`` at
        vertices not connected to any source through faces (the one
        non-finite value ddgkit returns on purpose).

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    ParameterError
        If a source is out of range (names ``sources``).

    See Also
    --------
    FastMarchingDistanceSolver : Preprocesses once for many queries.
    dijkstra_distance : Distance along edges (an upper bound).
    heat_method_distance : Distance from a heat flow, factorised once.

    Notes
    -----
    Scale. The march runs on the positions divided by a power of two near
    the mesh's extent (exact) and the distances are multiplied back, so any
    size from 1e-300 to 1e300 gives the scaled distances. A zero-length side
    (a degenerate face) is never unfolded; the distances stay finite.

    Obtuse triangles. At an obtuse corner the upwind update is not causal
    (the characteristic can miss the opposite side). Following Kimmel and
    Sethian, the triangles beyond that side are unfolded into the plane,
    one at a time (at most 16), until a vertex ``c`` lies in the section of
    directions making an acute angle with both sides at the corner; the
    corner then uses the two virtual acute triangles ``(w, a, c)`` and
    ``(w, c, b)``. The search is done once per call, before marching.

    Accuracy: first order in the mean edge length on smooth surfaces. On
    unit icospheres the mean relative error against the great-circle
    distance is 6.5e-3, 3.0e-3, 1.5e-3 and 7.2e-4 at 3, 4, 5 and 6
    subdivisions (Dijkstra: 8.5 % at every level); on spot and the Stanford
    bunny it is 3.5e-3 and 2.4e-3 against the exact polyhedral distance
    (``benchmarks/geodesic_accuracy.py``). A point source on a flat mesh is
    reproduced exactly on regular grids and to ~1e-6 on jittered ones. The
    result is not exactly symmetric (``d(a, b) != d(b, a)`` to first order).

    Several sources march as one front (the distance to the set). It equals
    the minimum of the single-source fields wherever those differ by more
    than a few edge lengths; near the equidistant set a triangle update can
    combine values from two fronts, an O(h) deviation (never above the
    minimum of the single fields).

    Lengths come from the mollified metric (``degenerate="mollify"``, see
    :mod:`ddgkit.geometry.metric`), so zero-area faces do not produce NaN.

    Cost: the preprocessing (mollified metric, Z-order renumbering, the
    vertex-face tables) is O(m + n log n) once; each march is O(n log n)
    (a binary heap), so :class:`FastMarchingDistanceSolver` answers repeated
    queries at the cost of the march alone. The march runs on a copy of the
    mesh renumbered along a Z-order curve, for memory locality. The first
    call on a machine compiles the kernels into numba's cache; measured
    times are in ``benchmarks/README.md``.

    Thesis: Sec. 4.3.1, Fig. 4.11 (SCOPE A8).

    References
    ----------
    .. [1] R. Kimmel, J. A. Sethian. Computing geodesic paths on manifolds.
           Proceedings of the National Academy of Sciences 95(15), 1998.
    .. [2] J. A. Sethian. A fast marching level set method for monotonically
           advancing fronts. PNAS 93(4), 1996.

    Examples
    --------
    A flat strip of two triangles: fast marching crosses the faces, so the
    far corner gets the Euclidean distance, not the edge path.

    >>> V = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    >>> F = [[0, 1, 3], [1, 2, 3]]
    >>> d = fast_marching_distance(V, F, 0)
    >>> d.round(6).tolist()
    [0.0, 1.0, 1.414214, 1.0]
    """
    return FastMarchingDistanceSolver(V, F).distance(sources)


class FastMarchingDistanceSolver:
    """Fast marching with the mesh preprocessing done once.

    The constructor validates the mesh, measures the (mollified) edge
    lengths, builds the vertex-face and face-face adjacency and unfolds
    every obtuse corner (Kimmel and Sethian 1998); :meth:`distance` then
    only marches. See :func:`fast_marching_distance` for the method.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.

    Attributes
    ----------
    n_obtuse : int
        Number of obtuse corners.
    n_unfolded : int
        How many of them found an acute split by unfolding (the others use
        the plain update with its causality check).

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.

    See Also
    --------
    fast_marching_distance : One-off wrapper.

    Examples
    --------
    >>> V = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    >>> solver = FastMarchingDistanceSolver(V, [[0, 1, 3], [1, 2, 3]])
    >>> solver.distance(2).round(6).tolist()
    [1.414214, 1.0, 0.0, 1.0]
    """

    @mesh_function
    def __init__(self, V: ArrayLike, F: ArrayLike) -> None:
        Vv, Ff = as_mesh(V, F)
        n = Vv.shape[0]
        m = Ff.shape[0]
        self._n = n
        Vv, self._scale = _unit_frame(Vv, Ff)  # march in a unit-size frame
        # March on a copy renumbered along a Z-order curve: the heap and the
        # adjacency are then visited with far better memory locality (about
        # 2x faster on large meshes). Results are mapped back in distance().
        perm = _morton_order(Vv) if n else np.zeros(0, dtype=np.int64)
        self._inv = np.zeros(n, dtype=np.int64)
        self._inv[perm] = np.arange(n, dtype=np.int64)
        Ff = self._inv[Ff]
        Ff = np.ascontiguousarray(Ff[np.argsort(Ff.min(axis=1), kind="stable")])
        Vv = Vv[perm]
        self._F = Ff
        from . import _fmm_kernels as K  # lazy: numba is imported here, not by `import ddgkit`

        if m == 0:
            self._L = np.zeros((0, 3))
        else:
            met = metric_unchecked(Vv, Ff, "mollify")
            self._L = np.ascontiguousarray(met.lengths * met.scale)
        self._vf_ptr, self._vf_idx, nbr = K.build_adjacency(Ff, n)
        self._split_c = np.full((m, 3), -1, dtype=np.int64)
        self._split_l = np.zeros((3, m, 3))
        K.unfold_obtuse(
            Ff, self._L, nbr, self._split_c, self._split_l[0], self._split_l[1],
            self._split_l[2], K.MAX_UNFOLD,
        )
        L2 = self._L * self._L
        cos_num = np.roll(L2, -1, axis=1) + np.roll(L2, -2, axis=1) - L2
        self._n_obtuse = int(np.count_nonzero(cos_num < 0))
        has = self._split_c.ravel() >= 0
        self._n_unfolded = int(np.count_nonzero(has))
        self._dep_ptr, dep_order = _csr_by(self._split_c.ravel()[has], n)
        hidx = np.flatnonzero(has)[dep_order]
        self._dep_face = hidx // 3
        self._dep_corner = hidx % 3

    @property
    def n_obtuse(self) -> int:
        """Number of obtuse corners of the mesh."""
        return self._n_obtuse

    @property
    def n_unfolded(self) -> int:
        """Number of obtuse corners split by unfolding."""
        return self._n_unfolded

    def __repr__(self) -> str:
        return f"FastMarchingDistanceSolver(n={self._n}, m={self._F.shape[0]})"

    def distance(self, sources: ArrayLike) -> FloatArray:
        """Geodesic distance from the nearest of ``sources`` (pointwise).

        Parameters
        ----------
        sources : int or (s,) array_like of int
            Source vertices.

        Returns
        -------
        d : (n,) numpy.ndarray of float64
            As :func:`fast_marching_distance`.

        Raises
        ------
        ParameterError
            If a source is out of range (names ``sources``).

        Examples
        --------
        >>> V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]]   # vertex 3 is unused
        >>> FastMarchingDistanceSolver(V, [[0, 1, 2]]).distance(0).tolist()
        [0.0, 1.0, 1.0, inf]
        """
        src = np.unique(as_indices(sources, self._n, name="sources"))
        d = np.full(self._n, np.inf)
        if self._F.shape[0] == 0:
            d[src] = 0.0
            return d
        from . import _fmm_kernels as K

        K.march(
            self._F, self._L, self._vf_ptr, self._vf_idx, self._dep_ptr, self._dep_face,
            self._dep_corner, self._split_c, self._split_l[0], self._split_l[1],
            self._split_l[2], np.sort(self._inv[src]), d,
        )
        return _scale_back(d[self._inv], self._scale)
