r"""The signed heat method (Feng and Crane 2024; issue 28, G2).

Signed and unsigned geodesic distance to curves and points on a surface, in
four steps (Feng and Crane, Algorithm 1), with vertex tangent vectors and the
connection Laplacian ``L`` of :mod:`ddgkit.operators.connection`:

1. the integrated normals of the curves, :math:`Y_0 = \sum_{ab} \ell_{ab}\,
   \tfrac12(N_a \delta_a + N_b \delta_b)` (``N`` the unit normal on the left
   of each segment ``a -> b``), are diffused for a short time,
   :math:`(A + tL)\,Y_t = Y_0`;
2. normalised per face, :math:`Y_f = \bar Y_f / \lvert \bar Y_f\rvert` with
   :math:`\bar Y_f` the mean of its three vertex vectors, each rotated into
   the face through its side (as geometry-central samples its field at face
   barycentres);
3. integrated, :math:`W\phi = b` with :math:`b_i = \sum_{f \ni i} A_f\,
   \nabla\varphi_i \cdot Y_f` (the least-squares fit of
   :math:`\nabla\phi \approx Y`);
4. shifted so that :math:`\phi = 0` on the curves (a Dirichlet condition, or
   the mean along them).

Points (and the ends of open unsigned curves) take the heat method's
direction instead, :math:`-\nabla u / \lvert\nabla u\rvert` with
:math:`(A + tW)\,u = \mu\sum_p \delta_p`, in the faces where their heat is
the larger (see :class:`SignedHeatSolver`).

Curves and points are vertex indices or points on the surface given by a face
and barycentric coordinates, ``(f, (b0, b1, b2))`` (potpourri3d's convention),
so that a curve may cross faces (see :meth:`SignedHeatSolver.distance`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Literal, cast

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from .._frame import scale_back as _scale_back
from .._frame import unit_frame as _unit_frame
from .._mesh import Mesh, mesh_input
from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import as_flag, as_mesh, as_option, as_positive, mesh_function, to_array
from ..errors import NonManifoldError, ParameterError
from ..geometry.metric import metric_unchecked
from ..geometry.tangent import face_side_twins
from ..mesh.edges import edge_topology_unchecked
from ..mesh.topology import connected_components_unchecked
from ..operators.connection import connection_matrix, connection_operators
from ..operators.fem import hat_gradients_intrinsic
from ..solvers import (
    Backend,
    DirichletSPDSolver,
    SPDSolver,
    choose_backend,
    real_embedding_unchecked,
)

__all__ = ["SignedHeatSolver", "signed_heat_distance", "LevelSetConstraint"]

LevelSetConstraint = Literal["zero_set", "none", "multiple"]
_CONSTRAINTS = ("zero_set", "none", "multiple")
_NEXT = np.array([1, 2, 0])
_PREV = np.array([2, 0, 1])
#: a diffused vector below this fraction of the largest counts as zero (underflow)
_HEAT_FLOOR = 1e-280


def _cut_fans(F: IndexArray, T: IndexArray, n: int) -> tuple[IndexArray, IndexArray]:
    """``(Fc, orig)``: one vertex per fan; ``orig[c]`` is the input vertex of copy ``c``.

    Corners of one vertex are joined through each side with a twin (an edge of
    two consistently oriented faces, :func:`face_side_twins`); each connected
    set of corners becomes a vertex. A vertex's first fan keeps its index, the
    others are numbered from ``n`` on. O(m) (one sparse connected-components pass).
    """
    m = F.shape[0]
    s = np.flatnonzero(T >= 0)
    f, j = s // 3, s % 3
    g, i = T[s] // 3, T[s] % 3
    # side j of f runs F[f,j+1] -> F[f,j+2]; its twin side i of g the other way
    a = np.concatenate([3 * f + _NEXT[j], 3 * f + _PREV[j]])
    b = np.concatenate([3 * g + _PREV[i], 3 * g + _NEXT[i]])
    C = sp.coo_array((np.ones(a.size), (a, b)), shape=(3 * m, 3 * m))
    nfan, fan = connected_components(C, directed=False)
    vert = np.empty(nfan, dtype=np.int64)
    vert[fan] = F.ravel()
    order = np.lexsort((np.arange(nfan), vert))
    first = np.r_[True, vert[order][1:] != vert[order][:-1]]
    new = np.empty(nfan, dtype=np.int64)
    new[order[first]] = vert[order[first]]
    extra = order[~first]
    new[extra] = n + np.arange(extra.size)
    orig = np.r_[np.arange(n), vert[extra]]
    return new[fan].reshape(m, 3), orig


#: a barycentric coordinate may be negative down to -tol, and their sum off 1 by tol
_BARY_TOL = 1e-6
#: coordinates below this count as 0 (the point is on a side, or at a vertex)
_BARY_SNAP = 1e-9
#: weight of the least-squares condition phi(p) = 0 at a surface point, per unit of W's diagonal
_PENALTY = 1e7


class _SurfaceCurve:
    """A curve through surface points: per node the 3 input vertices of its face and weights.

    A vertex node is ``(v, v, v)`` with weights ``(1, 0, 0)``.
    """

    __slots__ = ("verts", "w", "index", "closed")

    def __init__(self, verts: IndexArray, w: FloatArray, index: int) -> None:
        self.verts, self.w, self.index = verts, w, index
        self.closed = _same_point(verts[0], w[0], verts[-1], w[-1])


def _same_point(va: IndexArray, wa: FloatArray, vb: IndexArray, wb: FloatArray) -> bool:
    """Whether two surface points (3 vertices, 3 weights each) are one point.

    The same vertices with nonzero weight and the same weights (within
    ``_BARY_TOL``), in whatever face and order each is given.
    """
    a = {int(v): 0.0 for v in va}
    b = {int(v): 0.0 for v in vb}
    for v, x in zip(va, wa, strict=True):
        a[int(v)] += float(x)
    for v, x in zip(vb, wb, strict=True):
        b[int(v)] += float(x)
    keys = {v for v, x in a.items() if x > 0} | {v for v, x in b.items() if x > 0}
    return all(abs(a.get(v, 0.0) - b.get(v, 0.0)) <= _BARY_TOL for v in keys)


def _is_scalar(x: Any) -> bool:
    """A Python or NumPy number (``np.ndim`` fails on ragged lists, so no ``np.ndim``)."""
    return (isinstance(x, (int, float, np.number, np.bool_))
            or (isinstance(x, np.ndarray) and x.ndim == 0))


def _is_pair(x: Any) -> bool:
    """``(face, barycentric)``: a length-2 tuple/list, a scalar then a flat sequence."""
    if not isinstance(x, (tuple, list)) or len(x) != 2 or not _is_scalar(x[0]):
        return False
    b = x[1]
    if isinstance(b, np.ndarray):
        return b.ndim == 1
    return isinstance(b, (tuple, list)) and all(_is_scalar(e) for e in b)


def _int_like(x: Any) -> int | None:
    if isinstance(x, (bool, np.bool_)):
        return None
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)) and np.isfinite(x) and float(x).is_integer():
        return int(x)
    return None


def _parse_nodes(items: Sequence[Any], name: str, F0: IndexArray, n: int,
                 c: int | None) -> tuple[IndexArray, FloatArray]:
    """Vertex indices and ``(face, barycentric)`` pairs -> ``(verts, w)``, each (k, 3).

    Validated; barycentric coordinates are clipped at 0, renormalised and snapped
    (below ``_BARY_SNAP`` -> 0). The error names ``name`` and the point's position.
    """
    m = F0.shape[0]
    k = len(items)
    verts = np.zeros((k, 3), dtype=np.int64)
    w = np.zeros((k, 3))
    param = "curves" if c is not None else "points"
    for j, x in enumerate(items):
        head = f"`{name}` point {j}"
        if _is_scalar(x):
            v = _int_like(x)
            if v is None:
                raise ParameterError(f"{head} must be a vertex index or a pair (face, "
                                     f"barycentric coordinates), got {x!r}",
                                     parameter=param, index=c)
            if not 0 <= v < n:
                raise ParameterError(f"{head} is vertex {v}, outside [0, {n})",
                                     parameter=param, vertex=v, index=c)
            verts[j] = v
            w[j, 0] = 1.0
            continue
        if not _is_pair(x):
            raise ParameterError(f"{head} must be a vertex index or a pair (face, barycentric "
                                 f"coordinates), got {x!r}", parameter=param, index=c)
        e = _int_like(x[0])
        b = np.asarray(x[1], dtype=np.float64) if len(x[1]) else np.zeros(0)
        if e is None:
            raise ParameterError(f"{head}: the element index {x[0]!r} is not an integer",
                                 parameter=param, index=c)
        if b.size == 0:  # potpourri3d's (vertex, [])
            if not 0 <= e < n:
                raise ParameterError(f"{head} is vertex {e}, outside [0, {n})",
                                     parameter=param, vertex=e, index=c)
            verts[j] = e
            w[j, 0] = 1.0
            continue
        if b.size == 1:
            raise ParameterError(
                f"{head}: edge points (edge, t) are not taken; give the point as (face, "
                "(b0, b1, b2)) with a 0 opposite the edge", parameter=param, index=c)
        if b.size > 3:
            raise ParameterError(f"{head}: {b.size} barycentric coordinates, expected 3 "
                                 "(or 2, the third then 1 - b0 - b1)", parameter=param, index=c)
        if not np.all(np.isfinite(b)):
            raise ParameterError(f"{head}: barycentric coordinates {b.tolist()} are not finite",
                                 parameter=param, index=c, face=e)
        if b.size == 2:
            b = np.r_[b, 1.0 - b.sum()]
        if not 0 <= e < m:
            raise ParameterError(f"{head} is in face {e}, outside [0, {m})",
                                 parameter=param, face=e, index=c)
        if b.min() < -_BARY_TOL or abs(b.sum() - 1.0) > _BARY_TOL:
            raise ParameterError(
                f"{head}: barycentric coordinates {b.tolist()} in face {e} must be >= 0 and "
                f"sum to 1 (within {_BARY_TOL:g})", parameter=param, face=e, index=c)
        b = np.maximum(b, 0.0)
        b = np.where(b < _BARY_SNAP, 0.0, b)
        verts[j] = F0[e]
        w[j] = b / b.sum()
    return verts, w


def _as_curves(curves: Any, n: int, F0: IndexArray) -> list[IndexArray | _SurfaceCurve]:
    """Vertex chains or curves through surface points (validated).

    One curve (a 1-D list of vertex indices, or a list of vertex indices and
    ``(face, barycentric)`` pairs) or a list of them. A curve through surface
    points all of which are vertices is returned as a vertex chain.
    """
    if curves is None:
        return []
    if isinstance(curves, np.ndarray):
        items: list[Any] = [curves] if curves.ndim == 1 else list(curves)
    else:
        items = list(curves)
        if items and all(_is_scalar(c) or _is_pair(c) for c in items):
            items = [items]  # a single curve given as a flat list
    out: list[IndexArray | _SurfaceCurve] = []
    for c, chain in enumerate(items):
        name = f"curves[{c}]"
        if (not isinstance(chain, np.ndarray) and isinstance(chain, (list, tuple))
                and any(_is_pair(x) for x in chain)):
            if len(chain) < 2:
                raise ParameterError(
                    f"`{name}` has {len(chain)} points; a curve needs at least two (give a "
                    "lone point in `points`)", parameter="curves", index=c)
            verts, w = _parse_nodes(chain, name, F0, n, c)
            at_vertex = w.max(axis=1) == 1.0
            if at_vertex.all():  # every point a vertex: a vertex chain
                out.append(np.ascontiguousarray(verts[np.arange(len(w)), w.argmax(axis=1)]))
            else:
                out.append(_SurfaceCurve(verts, w, c))
            continue
        a = np.atleast_1d(to_array(chain, name, ParameterError))
        if a.ndim != 1:
            raise ParameterError(f"`{name}` must be a 1-D list of vertex indices",
                                 parameter="curves", index=c)
        if a.size < 2:
            raise ParameterError(
                f"`{name}` has {a.size} vertices; a curve needs at least two (give a "
                "lone vertex in `points`)", parameter="curves", index=c)
        if a.dtype.kind == "f" and np.all(np.isfinite(a) & (np.floor(a) == a)):
            a = a.astype(np.int64)
        if a.dtype.kind not in "iu":
            raise ParameterError(f"`{name}` must hold vertex indices, got {a.dtype}",
                                 parameter="curves", index=c)
        bad = (a < 0) | (a >= n)
        if bad.any():
            v = int(a[bad][0])
            raise ParameterError(f"`{name}` holds vertex {v}, outside [0, {n})",
                                 parameter="curves", vertex=v, index=c)
        out.append(np.ascontiguousarray(a, dtype=np.int64))
    return out


def _as_points(points: Any, n: int, F0: IndexArray) -> tuple[IndexArray, IndexArray, FloatArray]:
    """``(vertices, faces, bary)``: vertex points (unique) and surface points inside faces."""
    empty = (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), np.zeros((0, 3)))
    if points is None:
        return empty
    if (not isinstance(points, np.ndarray) and isinstance(points, (list, tuple))
            and any(_is_pair(x) for x in points)):
        verts, w = _parse_nodes(points, "points", F0, n, None)
        at_vertex = w.max(axis=1) == 1.0
        vv = verts[at_vertex, w[at_vertex].argmax(axis=1)] if at_vertex.any() else empty[0]
        # the face of each surface point: the one it was given in (its vertices' face)
        faces = np.array([p[0] for p, a in zip(points, at_vertex, strict=True) if not a],
                         dtype=np.int64)
        return np.unique(vv.astype(np.int64)), faces, w[~at_vertex]
    a = np.atleast_1d(to_array(points, "points", ParameterError))
    if a.size == 0:
        return empty
    if a.ndim != 1:
        raise ParameterError("`points` must be a 1-D list of vertex indices", parameter="points")
    if a.dtype.kind == "f" and np.all(np.isfinite(a) & (np.floor(a) == a)):
        a = a.astype(np.int64)
    if a.dtype.kind not in "iu":
        raise ParameterError(f"`points` must hold vertex indices, got {a.dtype}",
                             parameter="points")
    bad = (a < 0) | (a >= n)
    if bad.any():
        v = int(a[bad][0])
        raise ParameterError(f"`points` holds vertex {v}, outside [0, {n})",
                             parameter="points", vertex=v)
    return np.unique(a.astype(np.int64)), empty[1], empty[2]


class SignedHeatSolver:
    r"""Signed and unsigned distance to curves and points by the signed heat method.

    For curves given as vertex chains (each segment an edge of the mesh) or
    through points on the surface (each segment inside one face, see
    :meth:`distance`) and for points, the distance :math:`\phi` solves

    .. math::

        (A + tL)\,Y_t = Y_0, \qquad Y_f = \frac{\bar Y_f}{\lvert \bar Y_f\rvert}, \qquad
        W \phi = b(Y), \qquad \phi = 0 \text{ on the curves},

    where ``L`` is the complex connection Laplacian
    (:func:`ddgkit.connection_laplacian`), ``W`` the PSD cotan matrix, ``A``
    the lumped barycentric mass, :math:`Y_0` the integrated curve normals
    (half of each segment's length times its unit left normal at each end)
    :math:`\bar Y_f` the mean of the three vertex vectors of ``Y_t`` in face
    ``f`` (each rotated into the face through its side) and
    :math:`b_i = \sum_{f \ni i} A_f\, \nabla\varphi_i \cdot Y_f`
    (``b = div Y``, integrated). Normalising per face rather than per vertex
    matters where the field converges (a pole of a UV sphere, the cut locus):
    there ``Y_t`` is small and its direction arbitrary; per vertex it put
    errors of 0.035 at the poles of a 32 x 64 UV sphere, per face 0.0017. ``A + tL`` is
    factorised once, at the first query, and reused; the Poisson matrix is
    ``W`` (``level_set_constraint="none"``, factorised once), ``W`` with the
    source vertices removed (``"zero_set"``) or with each curve's vertices
    merged into one unknown (``"multiple"``); the last two are factorised per
    source set (the last one kept).

    Parameters
    ----------
    V : Mesh or (n, 3) array_like of float
        A :class:`~ddgkit.Mesh` (then ``F`` is omitted) or vertex positions.
    F : (m, 3) array_like of int, optional
        Triangles, consistently oriented and manifold; boundaries (holes) are
        allowed.
    t : float, optional
        Diffusion time (units of length squared). Default ``h**2 / 2``, ``h``
        the mean edge length (potpourri3d's ``t_coef=1`` is ``(h/2)**2`` on its
        edge-midpoint vectors). Half the heat method's ``h**2``: against exact
        distance to closed curves on spot, fandisk, rocker-arm and cheburashka
        (two curves each) the mean relative error was 0.034 at ``h**2 / 2``,
        0.035 at ``0.75 h**2`` and 0.037 at ``h**2`` (potpourri3d 0.032); on a
        UV sphere the three agree within 2 %.
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation backend (:mod:`ddgkit.solvers`); ``"auto"`` is
        ``"cvxopt"`` (the fastest factorisation; a query is a few solves).

    Attributes
    ----------
    t : float
        Diffusion time.
    n_vertices : int
        Number of vertices ``n``.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    NonManifoldError
        If a vertex's faces are not one consistently oriented fan, or an edge
        has more than two faces (names it): the connection Laplacian needs a
        tangent plane at every vertex. Cut such meshes first.
    ParameterError
        If ``t`` is not positive.

    See Also
    --------
    signed_heat_distance : One-off wrapper.
    HeatMethodDistanceSolver : Unsigned distance to vertices.
    VectorHeatSolver : The vector heat method this builds on.

    Notes
    -----
    Sign: the distance is positive on the **left** of each curve (the side
    ``N x T`` for the outward face normal ``N`` and the direction of travel
    ``T``), as potpourri3d's ``MeshSignedHeatSolver``: a closed curve
    running counter-clockwise seen from outside has positive distance inside
    it. Reversing a curve flips the sign. Points and unsigned curves
    (``signed=False``) give unsigned distance (0 on them, positive away).

    Vertex vectors: Feng and Crane (and geometry-central) put the vectors on
    edge midpoints (Crouzeix-Raviart); ddgkit keeps them on vertices, with
    the connection Laplacian the vector heat method uses, so the vector
    system has ``n`` complex unknowns instead of ``e ~ 3n``.

    Pieces without a source get ``+inf``. Where the diffused field underflows
    float64 (about a thousand edge rings from every source) its direction is
    unknown and it counts as 0 in ``b``.

    Boundary vertices keep their true corner angles (the vector heat method
    rescales a boundary fan to a half-plane): the transport on a flat mesh is
    then the identity, and a straight curve's distance on a flat grid is exact
    to rounding (with the rescaling: errors of one edge length at the corners).

    Points: a radial field on a vertex's one-ring, diffused, is dominated at a
    distance by the nearest ring vertex (errors of 10 % on a grid, not
    shrinking under refinement), so points (and the two ends of an open
    unsigned curve) use the heat method's unit direction ``-grad u / |grad u|``,
    ``(A + tW) u = sqrt(4 pi t) sum_p delta_p`` (the weight makes a point as
    heavy as a straight curve at the same distance); each face takes the
    field whose heat is the larger there, ``u`` or ``|Y_t|``. Unsigned curves
    put, in each face beside a segment, its length times the unit normal
    pointing away from it at the opposite vertex.

    Curves through faces: a segment from ``p`` to ``q`` inside face ``f`` (or
    on its sides) puts its integrated normal on the corners of ``f`` with the
    integrals of their hat functions along it, ``l (w_p + w_q) / 2`` (``w``
    the barycentric coordinates; for a mesh edge this is the vertex-chain
    source), the normal carried into each corner's basis by its angle from
    the corner's sides. With ``"zero_set"`` each point of a signed curve
    inside a face or side gives the condition ``sum_k b_k phi_k = 0``, added
    to ``W`` as a stiff penalty (``1e7`` times its mean diagonal); points at
    vertices are fixed. A signed distance is linear across its curve, so on a
    flat grid a straight curve through faces is exact (errors 1e-12). An
    unsigned distance has a kink there: an unsigned curve's face corners get,
    as the source, its length times its unit normal on their side, and with
    ``"zero_set"`` they are fixed to their distance to it within the face (a
    point inside a face: its corners to their distance to it). A face an
    unsigned curve crosses takes, for ``Y``, the mean over the face of the
    gradient of the distance to the segment's line (its area left of the
    line minus its area right, times the unit normal), which only
    ``"none"`` sees; it leaves an offset of about 0.002 there (a circle on a
    64 x 128 UV sphere; ``"zero_set"``: max error 0.0006). Likewise the faces
    beside an unsigned vertex chain take, for ``Y``, the unit vector away
    from their side on the chain (both sides: their sum): the diffused field
    cannot resolve the kink, and inside a loop around one vertex it pointed
    outwards and made the distance there negative. On a UV sphere a
    circle through faces is as accurate as the vertex ring next to it,
    signed or unsigned (max error 0.0018 against 0.0019 at 32 x 64).
    potpourri3d takes surface points as well, but both ends of a segment in
    one face (a point on a side as ``(edge, [t])`` in geometry-central's
    edge numbering, which ddgkit does not share, so ``(edge, [t])`` is
    refused here), and neither unsigned curves through faces nor points
    inside faces; on the same signed curves the two differ by at most 1e-4
    (32 x 64 UV sphere) and 1.6e-3 (icosphere, 4 subdivisions).

    Holes: the Neumann condition of ``W`` and ``L`` on the boundary. The
    diffused normals follow the surface around a hole, but where they arrive
    parallel the integrated distance is the straight one: a hole in the way
    of a straight curve's field is not walked around (behind a hole in a flat
    grid the distance stays ``y - y0`` where the geodesic is longer).

    Non-manifold input (an edge with three or more faces, a vertex whose
    faces form several fans, faces of opposite orientation across an edge) is
    cut: each fan of corners joined through consistently oriented two-face
    edges becomes a vertex of its own, the method runs on the cut mesh, and
    each input vertex gets the value of its copy nearest a source (smallest
    ``abs(phi)``). Sheets that meet only there are separate pieces (``+inf``
    without a curve of their own); a curve may pass a cut vertex. Left and
    right follow each sheet's own face orientation: on faces reversed against
    their neighbours the sign is the other way round.

    Cost: factorisation of the complex ``A + tL`` (once) and of
    an ``n``-unknown Poisson matrix (once, or per source set), each
    ``O(n^1.5)`` on surface meshes; a query is then O(n) work and two
    ``O(n log n)`` solves.

    References
    ----------
    .. [1] N. Feng, K. Crane. A heat method for generalized signed distance.
           ACM Transactions on Graphics 43(4) (SIGGRAPH), 2024.
    .. [2] N. Sharp, Y. Soliman, K. Crane. The vector heat method. ACM
           Transactions on Graphics 38(3), 2019.

    Examples
    --------
    Signed distance to the equator of a sphere is the latitude (arc length):
    run eastwards, the north pole is on its left.

    >>> import numpy as np
    >>> import ddgkit as ddg
    >>> V, F = ddg.uv_sphere(n_lat=16, n_lon=32)
    >>> ring = np.flatnonzero(np.abs(V[:, 2]) < 1e-12)
    >>> ring = ring[np.argsort(np.arctan2(V[ring, 1], V[ring, 0]))]
    >>> d = SignedHeatSolver(V, F).distance([np.r_[ring, ring[0]]])
    >>> lat = np.arcsin(np.clip(V[:, 2], -1, 1))
    >>> bool(np.abs(d - lat).max() < 0.01), bool(abs(d.max() - np.pi / 2) < 0.01)
    (True, True)
    """

    def __init__(
        self,
        V: ArrayLike | Mesh,
        F: ArrayLike | None = None,
        *,
        t: float | None = None,
        backend: Backend = "auto",
    ) -> None:
        self._backend = cast(Backend, choose_backend(backend, few_solves=True))
        mesh, V, F = mesh_input(V, F)
        Vv, Ff = as_mesh(V, F)
        n = Vv.shape[0]
        self._n = n
        Vu, sc = _unit_frame(Vv, Ff)
        self._scale = sc
        tt = None if t is None else as_positive(t, "t")
        topo = mesh.edge_topology if mesh is not None else edge_topology_unchecked(Ff, n)
        comps = (mesh.connected_components if mesh is not None
                 else connected_components_unchecked(Ff, n))
        self._labels0 = comps.vertex_labels  # pieces of the input (curve messages)
        met = metric_unchecked(Vu, Ff, "mollify")
        self._orig: IndexArray | None = None
        try:
            ops = connection_operators(met, Ff, n, False, topo)
        except NonManifoldError:
            # cut the mesh into its fans: one copy of a vertex per fan of corners
            # joined through consistently oriented manifold edges (see Notes)
            Fc, orig = _cut_fans(Ff, face_side_twins(Ff, n, met.keep, topo), n)
            self._orig = orig
            met = metric_unchecked(Vu[orig], Fc, "mollify")
            ops = connection_operators(met, Fc, orig.size, False,
                                       edge_topology_unchecked(Fc, orig.size))
            comps = connected_components_unchecked(Fc, orig.size)
            Ff = Fc
        if self._orig is not None:
            n = int(self._orig.size)
        self._nc = n  # unknowns (vertices of the cut mesh)
        self._ops = ops
        self._F = Ff
        # boundary vertices keep their true angles (no rescaling of the fan to a
        # half-plane): the transport on a flat mesh is then the identity up to the
        # boundary, and a straight curve's distance exact (see Notes)
        ts = ops.tangent
        scale = np.where(ts.boundary, 1.0, ts.scale)
        r = (scale / ts.scale)[Ff]
        self._ang = ts.angles * r  # angle of side F[f,k] -> F[f,k+1] at F[f,k]
        self._cor = ts.corner_angles * r
        self._vscale = scale
        rho = self._ang[:, _NEXT] + self._cor[:, _NEXT] + np.pi - self._ang
        self._L = (connection_matrix(met, Ff, n, rho, ops.cot, ops.W) if ts.boundary.any()
                   else ops.L)
        l = ops.lengths  # (m, 3), unit frame, column k opposite corner k
        self._G, self._area = hat_gradients_intrinsic(l)
        # layout of each face as hat_gradients_intrinsic's: corner 0 at 0, corner 1
        # on the x axis, corner 2 above; the angle of side k -> k+1 in it
        m = Ff.shape[0]
        with np.errstate(invalid="ignore", divide="ignore"):
            c0 = (l[:, 1] ** 2 + l[:, 2] ** 2 - l[:, 0] ** 2) / (2 * l[:, 1] * l[:, 2])
        c0 = np.clip(np.nan_to_num(c0, nan=1.0), -1.0, 1.0)
        th0 = np.arccos(c0)
        P = np.zeros((m, 3), dtype=np.complex128)
        P[:, 1] = l[:, 2]
        P[:, 2] = l[:, 1] * np.exp(1j * th0)
        side = P[:, _NEXT] - P
        alpha = np.angle(side)
        self._P, self._alpha = P, alpha  # (surface points)
        # vertex basis of corner k -> face layout: through side k -> k+1
        self._rot = np.exp(1j * (alpha - self._ang))
        h = float(np.mean(l)) if l.size else 0.0
        if tt is None:
            tu = 0.5 * h * h if h > 0 else 1.0
            tt = float(tu) * sc * sc
        else:
            tu = tt / sc / sc
        self._t, self._tu, self._h = tt, tu, h
        self._labels = comps.vertex_labels
        self._ncomp = comps.count
        self._pad = sp.diags_array((self._labels < 0).astype(np.float64), dtype=np.float64)
        # half-edges F[f,k] -> F[f,k+1] of the input, by key tail * n + head, sorted
        # (segment lookup; face f and corner k are the same in the cut mesh)
        F0 = self._F0 = Ff if self._orig is None else np.asarray(self._orig)[Ff]
        key = F0.ravel() * np.int64(self._n) + F0[:, _NEXT].ravel()
        self._he_order = np.argsort(key, kind="stable")
        self._he_keys = key[self._he_order]
        self._vec: SPDSolver | None = None
        self._poisson: SPDSolver | None = None
        self._scal: SPDSolver | None = None
        self._fixed: tuple[bytes, Any] | None = None
        self._VF: sp.csr_array | None = None

    # read-only views ---------------------------------------------------------
    @property
    def t(self) -> float:
        """The diffusion time."""
        return self._t

    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
        return self._n

    def __repr__(self) -> str:
        return f"SignedHeatSolver(n={self._n}, t={self._t:.4g})"

    # linear algebra ----------------------------------------------------------
    def _vector_matrix(self) -> sp.csr_array:
        return sp.csr_array(
            (self._ops.A + self._pad).astype(np.complex128) + self._tu * self._L)

    def _vector_solve(self, b: np.ndarray) -> np.ndarray:
        """``(A + tL)^{-1} b`` for complex ``b`` (n,)."""
        if self._vec is None:
            self._vec = SPDSolver(self._vector_matrix(), symmetry_rtol=np.inf,
                                  backend=self._backend)
        return self._vec.solve(b, check_finite=False)

    def _scalar_solve(self, b: FloatArray) -> FloatArray:
        """``(A + tW)^{-1} b`` (factorised at the first query with points)."""
        if self._scal is None:
            M = sp.csr_array(self._ops.A + self._pad + self._tu * self._ops.W)
            self._scal = SPDSolver(M, symmetry_rtol=np.inf, backend=self._backend)
        return self._scal.solve(b, check_finite=False)

    def _vector_solve_normals(self, b: np.ndarray, verts: IndexArray,
                              normals: np.ndarray) -> np.ndarray:
        """The same with ``Y_v`` parallel to ``normals`` at ``verts`` (per query)."""
        u = np.ones(self._nc, dtype=np.complex128)
        u[verts] = normals / np.abs(normals)
        D = sp.diags_array(u)
        M = sp.csr_array(D.conj() @ self._vector_matrix() @ D)
        # in the turned bases the constraint is Im Y_v = 0: unknown 2v + 1 fixed at 0
        solver = DirichletSPDSolver(real_embedding_unchecked(M), 2 * verts + 1,
                                    symmetry_rtol=np.inf, backend=self._backend,
                                    few_solves=True)
        bb = np.conj(u) * b
        rb = np.empty(2 * self._nc)
        rb[0::2], rb[1::2] = bb.real, bb.imag
        x = solver.solve(rb, 0.0)
        return u * (x[0::2] + 1j * x[1::2])

    # sources -----------------------------------------------------------------
    def _sides(self, chain: IndexArray, c: int) -> tuple[IndexArray, np.ndarray]:
        """Per segment ``a -> b``: a side ``3f + k`` of the edge and whether it runs ``a -> b``."""
        a, b = chain[:-1], chain[1:]
        lab = self._labels0
        n = np.int64(self._n)
        keys = self._he_keys
        nk = keys.size

        def find(x: IndexArray, y: IndexArray) -> IndexArray:
            k = x * n + y
            pos = np.minimum(np.searchsorted(keys, k), max(nk - 1, 0))
            hit = keys[pos] == k if nk else np.zeros(k.size, dtype=bool)
            return np.where(hit, self._he_order[pos], -1)

        fwd = find(a, b)
        bwd = find(b, a)
        bad = (fwd < 0) & (bwd < 0)
        if bad.any():
            s = int(np.flatnonzero(bad)[0])
            va, vb = int(a[s]), int(b[s])
            head = f"`curves[{c}]` segment {s} ({va} -> {vb})"
            if va == vb:
                msg = f"{head} repeats vertex {va}; consecutive vertices must differ"
            elif lab[va] < 0 or lab[vb] < 0:
                u = va if lab[va] < 0 else vb
                msg = f"{head} uses vertex {u}, which no face uses"
            elif lab[va] != lab[vb]:
                msg = (f"{head} crosses pieces of the mesh: vertex {va} is on piece "
                       f"{int(lab[va])}, vertex {vb} on piece {int(lab[vb])}")
            else:
                msg = (f"{head}: vertices {va} and {vb} are not joined by a mesh edge; a "
                       "curve must follow mesh edges")
            raise ParameterError(msg, parameter="curves", vertex=va, index=c)
        return np.where(fwd >= 0, fwd, bwd), fwd >= 0

    def _segments(self, chain: IndexArray, c: int) -> tuple[
            IndexArray, IndexArray, FloatArray, np.ndarray, np.ndarray, IndexArray]:
        """Ends, lengths and the left unit normal at each end of every segment."""
        side, forward = self._sides(chain, c)
        ang, cor = self._ang, self._cor
        f, k = side // 3, side % 3
        k1 = _NEXT[k]
        th_tail = ang[f, k]  # direction F[f,k] -> F[f,k+1] at its tail
        th_head = ang[f, k1] + cor[f, k1]  # F[f,k+1] -> F[f,k]
        length = self._ops.lengths[f, _PREV[k]]
        # direction of travel at a and at b, in their bases
        # (backwards, a is the half-edge's head: a -> b is F[f,k+1] -> F[f,k])
        da = np.where(forward, np.exp(1j * th_tail), np.exp(1j * th_head))
        db = np.where(forward, -np.exp(1j * th_head), -np.exp(1j * th_tail))
        # the ends as vertices of the (cut) mesh: the corners of the face found
        tail, head = self._F[f, k], self._F[f, k1]
        a = np.where(forward, tail, head)
        b = np.where(forward, head, tail)
        return a, b, length, 1j * da, 1j * db, f

    def _surface_segments(self, sc: _SurfaceCurve) -> tuple[
            IndexArray, FloatArray, FloatArray, FloatArray, np.ndarray]:
        """Per segment of a curve through surface points: face, end weights, length, normals.

        ``g`` (s,), the weights of both ends on ``g``'s corners (s, 3) each, the
        length and the unit left normal in each corner's basis (s, 3).
        """
        verts, w, c = sc.verts, sc.w, sc.index
        F0 = self._F0
        n, m = self._n, F0.shape[0]
        if self._VF is None:
            self._VF = sp.csr_array((np.ones(3 * m), (F0.ravel(), np.repeat(np.arange(m), 3))),
                                    shape=(n, m))
        k = verts.shape[0]
        s = k - 1
        # the faces holding every vertex either end of the segment leans on
        rows = np.repeat(np.arange(s), 6)
        cols = np.c_[verts[:-1], verts[1:]].ravel()
        use = np.c_[w[:-1], w[1:]].ravel() > 0
        M = sp.csr_array((np.ones(int(use.sum())), (rows[use], cols[use])), shape=(s, n))
        M.sum_duplicates()
        M.data[:] = 1.0
        need = np.diff(M.indptr)
        C = sp.csr_array(M @ self._VF)
        C.sum_duplicates()
        crow = np.repeat(np.arange(s), np.diff(C.indptr))
        hit = np.flatnonzero(C.data == need[crow])
        found, first = np.unique(crow[hit], return_index=True)
        g = np.full(s, -1, dtype=np.int64)
        g[found] = C.indices[hit[first]]
        apart = g < 0
        g = np.where(apart, 0, g)
        Fg = F0[g]  # (s, 3) input vertices of the faces

        def on_face(vv: IndexArray, ww: FloatArray) -> FloatArray:
            return np.einsum("sk,ski->si", ww, vv[:, :, None] == Fg[:, None, :])

        wa, wb = on_face(verts[:-1], w[:-1]), on_face(verts[1:], w[1:])
        P = self._P[g]
        d = (wb * P).sum(axis=1) - (wa * P).sum(axis=1)
        length = np.abs(d)
        tiny = ~apart & (length <= 1e-12 * max(self._h, 1e-300))
        if apart.any() or tiny.any():  # the first bad segment
            j = int(np.flatnonzero(apart | tiny)[0])
            head = f"`curves[{c}]` segment {j} (point {j} -> point {j + 1})"
            if tiny[j]:
                msg = f"{head} has zero length; consecutive points must differ"
            else:
                msg = (f"{head}: the points share no face; consecutive points must lie in "
                       "one triangle (or on its sides)")
            raise ParameterError(msg, parameter="curves", index=c)
        dirs = self._corner_dirs(g, np.repeat(d[:, None], 3, axis=1))
        return g, wa, wb, length, 1j * dirs

    def _corner_dirs(self, g: IndexArray, z: np.ndarray) -> np.ndarray:
        """Layout vectors ``z`` (s, 3) of faces ``g`` as unit vectors in their corners' bases.

        The angle from the side ``k -> k+1`` is taken for the line through ``z``
        within a half-turn of the corner's bisector and scaled by the vertex's
        angle scale (so that along a side it is the side's direction exactly, as
        for vertex chains), then the sign of ``z`` restored.
        """
        scale = self._vscale[self._F[g]]
        half = 0.5 * self._cor[g] / scale
        phi = np.angle(z) - self._alpha[g]
        th = np.mod(phi - half + 0.5 * np.pi, np.pi) - 0.5 * np.pi + half
        flip = np.mod(np.rint((phi - th) / np.pi), 2) != 0
        return np.where(flip, -1.0, 1.0) * np.exp(1j * (self._ang[g] + scale * th))

    def _kink_field(self, g: IndexArray, wa: FloatArray, wb: FloatArray) -> np.ndarray:
        """Per segment: the mean over its face of the gradient of the distance to its line.

        In the face's layout: ``(a_+ - a_-) N`` with ``N`` the unit left normal and
        ``a_+``, ``a_-`` the fractions of the face's area on its left and right
        (the least-squares target of ``grad phi`` there, where ``|distance|``
        has its kink inside the face). Only ``"none"`` sees it: with
        ``"zero_set"`` the face's corners are fixed.
        """
        P = self._P[g]
        za, zb = (wa * P).sum(axis=1), (wb * P).sum(axis=1)
        d = zb - za
        nrm = 1j * d / np.abs(d)
        sd = (np.conj(nrm)[:, None] * (P - za[:, None])).real  # signed distances of corners
        pos = sd > 0
        npos = pos.sum(axis=1)
        # the corner alone on its side (the one whose side holds one corner)
        alone = np.where(npos == 1, pos.argmax(axis=1), (~pos).argmax(axis=1))
        r = np.arange(g.size)
        si = sd[r, alone]
        sj, sk = sd[r, _NEXT[alone]], sd[r, _PREV[alone]]
        with np.errstate(invalid="ignore", divide="ignore"):
            small = np.nan_to_num(si * si / ((si - sj) * (si - sk)), nan=0.0)
        small = np.clip(small, 0.0, 1.0)
        left = np.where(npos == 1, small, 1.0 - small)
        left = np.where(npos == 3, 1.0, np.where(npos == 0, 0.0, left))
        return (2.0 * left - 1.0) * nrm

    def _unsigned_surface_source(self, g: IndexArray, wa: FloatArray, wb: FloatArray,
                                 length: FloatArray, Y0: np.ndarray) -> tuple[
                                     IndexArray, FloatArray]:
        """At each corner off the segment: its length times the unit vector away from it.

        A segment along a side of ``g`` also puts it at the opposite corner of the
        face across that side (so that both sides of the curve get a source).
        Returns the corners of ``g`` (s, 3) and their distances to the segment in
        the face (the values ``phi`` is pinned to there).
        """
        P = self._P[g]
        za, zb = (wa * P).sum(axis=1), (wb * P).sum(axis=1)
        d = zb - za
        # nearest point of each segment to each corner
        t = np.clip(((P - za[:, None]) * np.conj(d)[:, None]).real
                    / (np.abs(d) ** 2)[:, None], 0.0, 1.0)
        away = P - (za[:, None] + t * d[:, None])
        # the direction: the segment's normal on the corner's side (not towards its
        # nearest point: beyond an end that is oblique, and on meshes whose diagonals
        # all lean one way the oblique parts add up to a twist of the whole field)
        cross = (np.conj(d)[:, None] * (P - za[:, None])).imag
        off = np.abs(cross) > 1e-9 * length[:, None] ** 2
        dirs = self._corner_dirs(g, np.where(off, np.sign(cross) * 1j * d[:, None], 1.0))
        F = self._F
        np.add.at(Y0, F[g][off], (length[:, None] * dirs)[off])
        near = (F[g], np.where(off, np.abs(away), 0.0))
        # segments along a side of g (a corner where both ends weigh 0): the other face
        side = np.flatnonzero(((wa == 0) & (wb == 0)).any(axis=1))
        if side.size == 0:
            return near
        kc = ((wa[side] == 0) & (wb[side] == 0)).argmax(axis=1)  # the corner opposite
        F0 = self._F0
        x, y = F0[g[side], _NEXT[kc]], F0[g[side], _PREV[kc]]
        n = np.int64(self._n)
        keys = self._he_keys
        key = y * n + x  # the twin half-edge y -> x
        pos = np.minimum(np.searchsorted(keys, key), max(keys.size - 1, 0))
        hit = keys[pos] == key
        if not hit.any():
            return near
        sd = self._he_order[pos[hit]]
        h, kh = sd // 3, _PREV[sd % 3]  # the corner of h opposite its side y -> x
        sel = side[hit]
        Ph = self._P[h]
        # the segment's ends in h's layout: the weights of x and y carried over
        ia = np.c_[wa[sel, _NEXT[kc[hit]]], wa[sel, _PREV[kc[hit]]]]
        ib = np.c_[wb[sel, _NEXT[kc[hit]]], wb[sel, _PREV[kc[hit]]]]
        cx, cy = (sd % 3 + 1) % 3, sd % 3  # y -> x is side F[h,k] -> F[h,k+1]: y=k, x=k+1
        r = np.arange(h.size)
        pa = ia[:, 0] * Ph[r, cx] + ia[:, 1] * Ph[r, cy]
        pb = ib[:, 0] * Ph[r, cx] + ib[:, 1] * Ph[r, cy]
        dd = pb - pa
        cr = (np.conj(dd) * (Ph[r, kh] - pa)).imag
        zz = np.zeros((h.size, 3), dtype=np.complex128) + 1.0
        zz[r, kh] = np.where(cr < 0, -1.0, 1.0) * 1j * dd
        dh = self._corner_dirs(h, zz)[r, kh]
        np.add.at(Y0, F[h, kh], length[sel] * dh)
        return near

    def _unsigned_curve_source(self, a: IndexArray, b: IndexArray, length: FloatArray,
                               on: np.ndarray, Y0: np.ndarray) -> tuple[IndexArray, np.ndarray]:
        """Normals pointing away from each segment at the opposite vertex of both faces.

        Returns the faces beside the segments and, per face, the unit vector
        away from its segment in the face's layout (the gradient of the distance
        to the segment's line there): ``Y`` in those faces, since the diffused
        field cannot resolve the kink of ``|distance|`` along the curve (inside
        a loop around one vertex it pointed outwards and gave a negative
        distance there).
        """
        F = self._F
        faces: list[IndexArray] = []
        dirs: list[np.ndarray] = []
        n = np.int64(self._n)
        o = np.arange(self._nc) if self._orig is None else self._orig
        for x, y in ((o[a], o[b]), (o[b], o[a])):
            k = x * n + y
            keys = self._he_keys
            pos = np.minimum(np.searchsorted(keys, k), max(keys.size - 1, 0))
            hit = keys[pos] == k
            side = self._he_order[pos[hit]]
            f, kk = side // 3, side % 3
            kc = _PREV[kk]  # the corner opposite the side x -> y
            c = F[f, kc]
            # at c: side c -> x has angle ts.angles[f, kc]; the foot of the altitude
            # is turned from it by (pi/2 - angle at x), scaled as c's basis is
            l = self._ops.lengths
            lx, ly, lc = l[f, _NEXT[kc]], l[f, _PREV[kc]], l[f, kc]
            with np.errstate(invalid="ignore", divide="ignore"):
                cx = np.nan_to_num((lc ** 2 + ly ** 2 - lx ** 2) / (2 * lc * ly), nan=1.0)
            ang_x = np.arccos(np.clip(cx, -1.0, 1.0))
            scale = self._vscale[c]
            away = -np.exp(1j * (self._ang[f, kc] + scale * (0.5 * np.pi - ang_x)))
            keep = ~on[c]
            np.add.at(Y0, c[keep], (length[hit] * away)[keep])
            P = self._P[f]
            r = np.arange(f.size)
            px, py, pc = P[r, _NEXT[kc]], P[r, _PREV[kc]], P[r, kc]
            d = py - px
            out = 1j * d * np.sign((np.conj(1j * d) * (pc - px)).real)  # towards c
            faces.append(f)
            dirs.append(out / np.maximum(np.abs(out), 1e-300))
        return np.concatenate(faces), np.concatenate(dirs)

    # the query ---------------------------------------------------------------
    def distance(
        self,
        curves: Any = (),
        *,
        signed: bool | Sequence[bool] = True,
        points: Any = None,
        level_set_constraint: LevelSetConstraint = "zero_set",
        preserve_source_normals: bool = False,
    ) -> FloatArray:
        r"""Signed distance to ``curves`` (and unsigned distance to ``points``), pointwise.

        potpourri3d's ``MeshSignedHeatSolver.compute_distance(curves,
        curve_signs, points, preserve_source_normals, level_set_constraint)``,
        with curves and points as vertex indices or surface points.

        Parameters
        ----------
        curves : list of curves, or one curve
            A curve is a sequence of ``k >= 2`` points, each a vertex index
            ``v``, ``(v, [])`` (potpourri3d's vertex point) or a point in a
            face, ``(f, (b0, b1, b2))`` with barycentric coordinates on the
            corners ``F[f, 0], F[f, 1], F[f, 2]`` (``>= 0``, summing to 1, to
            within ``1e-6``; ``(f, (b0, b1))`` takes ``b2 = 1 - b0 - b1``). A
            point on a side (one coordinate 0) may be given in either face of
            that side, a point at a vertex in any face of it. Consecutive
            points must lie in one face (or on its sides): with vertex indices
            only, consecutive vertices share a mesh edge. A curve whose last
            point is its first is closed. An array of indices is one vertex
            chain, a 2-D array one chain per row.
        signed : bool or sequence of bool
            Per curve (or one for all): ``True`` (default) signed, positive on
            the left of the curve (see the class Notes); ``False`` unsigned.
        points : sequence of points, optional
            Points to which the unsigned distance is measured as well, each as
            a point of a curve (a vertex index, ``(v, [])`` or ``(f, (b0, b1,
            b2))``).
        level_set_constraint : {"zero_set", "none", "multiple"}
            ``"zero_set"`` (default, potpourri3d's ``"ZeroSet"``): ``phi = 0``
            at every curve and point vertex (Dirichlet; one factorisation per
            source set), ``sum_k b_k phi_k = 0`` at every point of a signed
            curve inside a face (a stiff penalty), and ``phi`` at the corners
            of faces holding an unsigned point or curve fixed to their distance
            to it in the face. ``"none"``: the Poisson problem on the whole
            mesh, then shifted by the length-weighted mean of ``phi`` on the
            curves (on an unsigned curve through faces, of ``phi`` minus that
            in-face distance at its faces' corners), or without curves by the
            smallest value on the points. ``"multiple"``: ``phi`` constant on
            each curve (each its own constant, curves sharing a vertex one),
            then the same shift; vertex chains only.
        preserve_source_normals : bool
            Constrain the diffused field at the signed curves' vertices to
            the curve normal (its tangential part 0); refactorises ``A + tL``
            for the query.

        Returns
        -------
        phi : (n,) numpy.ndarray of float64
            Distance in units of ``V``; ``+inf`` on pieces of the mesh with
            neither curve nor point (and at vertices used by no face).

        Raises
        ------
        ParameterError
            With neither curve nor point; on a curve with fewer than two
            points, a vertex or face out of range, barycentric coordinates that
            are not finite, negative or do not sum to 1, an edge point
            ``(e, [t])``, a segment with no mesh edge (vertex chains: repeated
            vertex, different pieces, not adjacent) or no common face (surface
            points) or of zero length (names the curve, the point or the
            segment and its ends); on a bad ``signed`` or option, or
            ``"multiple"`` with a curve through faces.

        Notes
        -----
        An open signed curve gives Feng and Crane's *generalized* signed
        distance: near the curve the signed distance, beyond its ends a smooth
        continuation (not the distance to the curve; its absolute value is the
        distance only where the nearest point is inside the curve).

        Cost: one solve with the kept ``A + tL`` factorisation (a new one with
        ``preserve_source_normals``), one with ``A + tW`` when there are points
        (factorised at the first such query), O(m) work for ``b``, and the
        Poisson solve: ``"none"`` reuses one factorisation of ``W``,
        ``"zero_set"`` refactorises when the set of source vertices changes,
        ``"multiple"`` at every query.

        Examples
        --------
        On a flat grid, the signed distance to a straight line is ``y - y0``
        on its left:

        >>> import ddgkit as ddg
        >>> V, F = ddg.grid(11, 11)
        >>> line = np.flatnonzero(np.isclose(V[:, 1], 0.5))
        >>> line = line[np.argsort(V[line, 0])]          # travelling in +x
        >>> d = SignedHeatSolver(V, F).distance([line])
        >>> bool(np.abs(d - (V[:, 1] - 0.5)).max() < 1e-9)
        True

        A curve through faces: the line ``y = 0.53``, one point on each side it
        crosses, from west to east (21 points: 11 on vertical sides, 10 on
        diagonals; consecutive ones share a face):

        >>> E = np.r_[F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]  # the sides of every face
        >>> f = np.tile(np.arange(len(F)), 3)
        >>> y = V[E, 1]
        >>> cut = np.flatnonzero((y[:, 0] - 0.53) * (y[:, 1] - 0.53) < 0)
        >>> t = (0.53 - y[cut, 0]) / (y[cut, 1] - y[cut, 0])
        >>> x = (1 - t) * V[E[cut, 0], 0] + t * V[E[cut, 1], 0]
        >>> _, first = np.unique(np.round(x, 9), return_index=True)  # each side once
        >>> def point(c, s):  # at s along side c, in its face: (face, barycentric)
        ...     return int(f[c]), [(1 - s) * (v == E[c, 0]) + s * (v == E[c, 1]) for v in F[f[c]]]
        >>> curve = [point(cut[j], t[j]) for j in first]
        >>> len(curve)
        21
        >>> d = SignedHeatSolver(V, F).distance([curve])
        >>> bool(np.abs(d - (V[:, 1] - 0.53)).max() < 1e-9)
        True

        Unsigned distance to a point inside face 0 (exact at its corners):

        >>> d = SignedHeatSolver(V, F).distance(points=[(0, (0.2, 0.3, 0.5))])
        >>> p = np.array([0.2, 0.3, 0.5]) @ V[F[0]]
        >>> bool(np.allclose(d[F[0]], np.linalg.norm(V[F[0]] - p, axis=1)))
        True
        """
        n = self._n
        F0 = self._F0
        entries = _as_curves(curves, n, F0)
        pts, pfaces, pw = _as_points(points, n, F0)
        cons = as_option(level_set_constraint, _CONSTRAINTS, "level_set_constraint")
        keep_normals = as_flag(preserve_source_normals, "preserve_source_normals")
        if isinstance(signed, (bool, np.bool_)):
            sgn = [bool(signed)] * len(entries)
        elif not isinstance(signed, (list, tuple, np.ndarray)):
            raise ParameterError(
                f"`signed` must be a bool or one bool per curve, got {signed!r}",
                parameter="signed")
        else:
            sl = list(np.atleast_1d(signed)) if isinstance(signed, np.ndarray) else list(signed)
            if len(sl) != len(entries):
                raise ParameterError(
                    f"`signed` has {len(sl)} entries for {len(entries)} curves",
                    parameter="signed")
            sgn = [as_flag(s, "signed") for s in sl]
        if not entries and pts.size == 0 and pfaces.size == 0:
            raise ParameterError("give at least one curve or point", parameter="curves")
        unused = pts[self._labels0[pts] < 0]
        if unused.size:
            v = int(unused[0])
            raise ParameterError(f"`points` holds vertex {v}, which no face uses",
                                 parameter="points", vertex=v)
        surf = [(e, s) for e, s in zip(entries, sgn, strict=True) if isinstance(e, _SurfaceCurve)]
        if surf and cons == "multiple":
            raise ParameterError(
                f"`curves[{surf[0][0].index}]` passes through faces; level_set_constraint="
                "'multiple' takes vertex chains only", parameter="level_set_constraint")
        chains = [(c, e, s) for c, (e, s) in enumerate(zip(entries, sgn, strict=True))
                  if not isinstance(e, _SurfaceCurve)]
        nc = self._nc
        F = self._F
        if self._orig is not None and pts.size:  # every copy of a point vertex
            mk = np.zeros(n, dtype=bool)
            mk[pts] = True
            pts = np.flatnonzero(mk[self._orig])
        segs = [self._segments(ch, c) for c, ch, _ in chains]
        ssegs = [self._surface_segments(sc) for sc, _ in surf]
        on = np.zeros(nc, dtype=bool)  # fixed at 0 ("zero_set")
        for a, b, *_ in segs:
            on[a] = True
            on[b] = True
        on[pts] = True
        src = on.copy()  # every vertex a source touches (which pieces hold one)
        # surface points of signed curves: a vertex is fixed, a point inside a face or
        # on a side gives a row of the least-squares condition sum_k b_k phi_k = 0
        # (cut-mesh vertices; a signed distance is close to linear across its curve)
        cv: list[IndexArray] = [np.zeros((0, 3), dtype=np.int64)]
        cw: list[FloatArray] = [np.zeros((0, 3))]
        for (g, wa, wb, *_), (_, s) in zip(ssegs, surf, strict=True):
            ng = np.r_[g, g[-1:]]
            nw = np.r_[wa, wb[-1:]]
            at = nw.max(axis=1) == 1.0
            on[F[ng[at], nw[at].argmax(axis=1)]] = True
            if s:
                cv.append(F[ng[~at]])
                cw.append(nw[~at])
            src[F[g]] = True
        src[F[pfaces]] = True
        crow_v, crow_w = np.concatenate(cv), np.concatenate(cw)
        # unsigned sources inside faces (points, unsigned curves): |distance| has a kink
        # there, so instead phi is pinned at the corners of their faces to the distance
        # within the face (near_v, near_d; weights near_w for the shift of "none")
        near_v: list[IndexArray] = []
        near_d: list[FloatArray] = []
        near_w: list[FloatArray] = []
        # (a face holding a point: no direction; a face a segment crosses: the mean
        # over the face of the gradient of the distance to the segment's line)
        kink: list[IndexArray] = [pfaces] if pfaces.size else []
        kink_y: list[np.ndarray] = [np.zeros(pfaces.size, dtype=np.complex128)] if kink else []
        if pfaces.size:
            Pp = self._P[pfaces]
            zp = (pw * Pp).sum(axis=1)
            pnear = (F[pfaces], np.abs(Pp - zp[:, None]))
        else:
            pnear = (np.zeros((0, 3), dtype=np.int64), np.zeros((0, 3)))
        Y0 = np.zeros(nc, dtype=np.complex128)
        signed_verts: list[IndexArray] = []
        ends: list[int] = []
        chain_f: list[IndexArray] = []  # faces beside unsigned vertex chains
        chain_y: list[np.ndarray] = []
        for (a, b, length, na, nb, _), (_, ch, s) in zip(segs, chains, strict=True):
            if s:
                np.add.at(Y0, a, 0.5 * length * na)
                np.add.at(Y0, b, 0.5 * length * nb)
                signed_verts += [a, b]
            else:
                cf, cy = self._unsigned_curve_source(a, b, length, on, Y0)
                chain_f.append(cf)
                chain_y.append(cy)
                if ch[0] != ch[-1]:  # an open unsigned curve: its ends are points too
                    ends += [int(a[0]), int(b[-1])]
        heat_pts = np.unique(np.r_[pts, np.array(ends, dtype=np.int64)])
        mu = np.sqrt(4 * np.pi * self._tu)
        u0 = np.zeros(nc)
        u0[heat_pts] = mu
        np.add.at(u0, F[pfaces].ravel(), mu * pw.ravel())
        for (g, wa, wb, length, nrm), (sc, s) in zip(ssegs, surf, strict=True):
            wm = 0.5 * (wa + wb) * length[:, None]  # the segment's share at each corner
            if s:
                np.add.at(Y0, F[g].ravel(), (wm * nrm).ravel())
                signed_verts.append(F[g][wm > 0])
            else:  # unsigned: normals away from it at the corners beside it
                nv, nd = self._unsigned_surface_source(g, wa, wb, length, Y0)
                kink.append(g)
                kink_y.append(self._kink_field(g, wa, wb))
                near_v.append(nv.ravel())
                near_d.append(nd.ravel())
                near_w.append(np.repeat(length / 3.0, 3))
                if not sc.closed:  # an open unsigned curve: its ends are points too
                    for ge, we in ((g[0], wa[0]), (g[-1], wb[-1])):
                        np.add.at(u0, F[ge], mu * we)
        if keep_normals and signed_verts:
            sv = np.unique(np.concatenate(signed_verts))
            nz = np.abs(Y0[sv]) > 0
            Yt = self._vector_solve_normals(Y0, sv[nz], Y0[sv[nz]])
        else:
            Yt = self._vector_solve(Y0)
        # Y: the face means of Y_t (each vertex vector rotated into the face), normalised
        Yf = (Yt[F] * self._rot).mean(axis=1)
        fs = np.abs(Yf)
        top = float(fs.max()) if fs.size else 0.0
        okf = fs > _HEAT_FLOOR * top
        Yf = np.where(okf, Yf / np.where(okf, fs, 1.0), 0.0)
        if u0.any():
            # points: the heat method's direction, -grad u / |grad u| with
            # (A + tW) u = mu sum_p delta_p, mu = sqrt(4 pi t) (a point then weighs as
            # much as a straight curve at the same distance); each face takes the
            # direction of the source whose heat is larger there (the nearer one)
            u = self._scalar_solve(u0)
            g = np.einsum("fk,fkd->fd", u[F], self._G)
            gz = g[:, 0] + 1j * g[:, 1]
            ga = np.abs(gz)
            okg = ga > _HEAT_FLOOR * (float(ga.max()) if ga.size else 0.0)
            Xf = np.where(okg, -gz / np.where(okg, ga, 1.0), 0.0)
            Yf = np.where(u[F].mean(axis=1) > fs, Xf, Yf)
        if chain_f:  # beside an unsigned chain: away from it (two sides in a face: both)
            acc = np.zeros(Yf.shape[0], dtype=np.complex128)
            cf = np.concatenate(chain_f)
            np.add.at(acc, cf, np.concatenate(chain_y))
            cf = np.unique(cf)
            size = np.abs(acc[cf])
            ok = size > 1e-12
            Yf[cf[ok]] = acc[cf[ok]] / size[ok]
        if kink:  # faces holding an unsigned source: |distance| has a kink there
            Yf[np.concatenate(kink)] = np.concatenate(kink_y)
        # b_i = sum_f A_f grad phi_i . Y_f (in the face's layout)
        G, area = self._G, self._area
        rhs = np.zeros(nc)
        for k in range(3):
            val = area * (G[:, k, 0] * Yf.real + G[:, k, 1] * Yf.imag)
            rhs += np.bincount(F[:, k], val, minlength=nc)
        # which pieces hold a source
        lab = self._labels
        has = np.zeros(self._ncomp + 1, dtype=bool)
        has[lab[src] + 1] = True
        has[0] = False
        reach = has[lab + 1]
        nv_all = np.concatenate(near_v + [pnear[0].ravel()])
        nd_all = np.concatenate(near_d + [pnear[1].ravel()])
        if cons == "zero_set":
            val = np.full(nc, np.inf)
            np.minimum.at(val, nv_all, nd_all)
            val[on | ~reach] = 0.0
            fixed = np.flatnonzero(np.isfinite(val))
            phi = self._zero_set(rhs, fixed, val[fixed], crow_v, crow_w)
        elif cons == "none":
            if self._poisson is None:
                # (vertices no face uses: empty rows, each its own pinned component)
                self._poisson = SPDSolver(self._ops.W, nullspace="constant",
                                          symmetry_rtol=np.inf, backend=self._backend)
            phi = self._poisson.solve(rhs, check_finite=False)
            phi = self._shift(phi, segs, ssegs, surf, pts, pnear,
                              (np.concatenate(near_v + [nv_all[:0]]),
                               np.concatenate(near_d + [nd_all[:0]]),
                               np.concatenate(near_w + [nd_all[:0]])), reach)
        else:
            phi = self._multiple(rhs, [np.r_[a, b] for a, b, *_ in segs])
            phi = self._shift(phi, segs, ssegs, surf, pts, pnear,
                              (np.concatenate(near_v + [nv_all[:0]]),
                               np.concatenate(near_d + [nd_all[:0]]),
                               np.concatenate(near_w + [nd_all[:0]])), reach)
        out = np.full(nc, np.inf)
        out[reach] = phi[reach]
        if self._orig is not None:  # each input vertex: its copy nearest a source
            o = self._orig
            order = np.lexsort((np.abs(out), o))  # by input vertex, then |phi|
            first = np.r_[True, o[order][1:] != o[order][:-1]]
            out = out[order[first]]  # copy v < n is vertex v: every group is there
        return _scale_back(out, self._scale)

    def _zero_set(self, rhs: FloatArray, fixed: IndexArray, values: FloatArray,
                  cv: IndexArray, cw: FloatArray) -> FloatArray:
        """``W phi = rhs`` with ``phi[fixed] = values`` and ``phi = 0`` at the surface points.

        At the surface points in least squares, ``sum_k cw[r, k] phi[cv[r, k]] = 0``
        (a penalty ``lam C^T C`` added to ``W``). The factorisation is kept for the
        next query with the same ``fixed``, ``cv`` and ``cw``.
        """
        if fixed.size == self._nc:
            out = np.zeros(self._nc)
            out[fixed] = values
            return out
        key = fixed.tobytes() + cv.tobytes() + cw.tobytes()
        if self._fixed is None or self._fixed[0] != key:
            W = sp.csr_array(self._ops.W + self._pad)
            if cv.shape[0]:
                r = cv.shape[0]
                C = sp.csr_array((cw.ravel(), (np.repeat(np.arange(r), 3), cv.ravel())),
                                 shape=(r, self._nc))
                diag = W.diagonal()
                lam = _PENALTY * float(diag[diag > 0].mean())
                W = sp.csr_array(W + lam * (C.T @ C))
            if fixed.size:
                solver: Any = DirichletSPDSolver(W, fixed, symmetry_rtol=np.inf,
                                                 backend=self._backend, few_solves=True)
            else:
                solver = SPDSolver(W, symmetry_rtol=np.inf, backend=self._backend,
                                   few_solves=True)
            self._fixed = (key, solver)
        solver = self._fixed[1]
        if fixed.size:
            return cast(FloatArray, solver.solve(rhs, values))
        return cast(FloatArray, solver.solve(rhs, check_finite=False))

    def _multiple(self, rhs: FloatArray, chains: list[IndexArray]) -> FloatArray:
        n = self._nc
        # union of each curve's vertices (curves sharing a vertex merge): components of
        # the graph joining every curve vertex to a node of its curve
        rows = np.concatenate(chains)
        cols = np.concatenate([np.full(ch.size, n + c) for c, ch in enumerate(chains)])
        N = n + len(chains)
        Gr = sp.coo_array((np.ones(rows.size), (rows, cols)), shape=(N, N))
        _, grp = connected_components(Gr, directed=False)
        _, red = np.unique(grp[:n], return_inverse=True)
        k = int(red.max()) + 1 if n else 0
        P = sp.csr_array((np.ones(n), (np.arange(n), red)), shape=(n, k))
        Wr = sp.csr_array(P.T @ self._ops.W @ P)
        solver = SPDSolver(Wr, nullspace="constant", symmetry_rtol=np.inf,
                           backend=self._backend, few_solves=True)
        return cast(FloatArray, P @ solver.solve(P.T @ rhs, check_finite=False))

    def _shift(self, phi: FloatArray, segs: list[Any], ssegs: list[Any], surf: list[Any],
               pts: IndexArray, pnear: tuple[IndexArray, FloatArray],
               cnear: tuple[IndexArray, FloatArray, FloatArray],
               reach: np.ndarray) -> FloatArray:
        """``phi`` minus, per piece, its mean on the curves (else its minimum on the points).

        The mean is weighted by segment length (each segment: the mean of its two
        ends); a signed curve through faces takes the barycentric combination of
        ``phi`` along it, an unsigned one ``phi - d`` at the corners of its faces
        (``cnear``: corner, ``d`` its distance to the segment in the face, weight a
        third of the segment's length); a point inside a face the mean of
        ``phi - d`` at its corners (``pnear``).
        """
        lab = self._labels
        F = self._F
        c = self._ncomp
        tot = np.zeros(c)
        wsum = np.zeros(c)
        for a, b, length, _, _, _ in segs:
            np.add.at(tot, lab[a], length * 0.5 * (phi[a] + phi[b]))
            np.add.at(wsum, lab[a], length)
        for (g, wa, wb, length, _), (_, s) in zip(ssegs, surf, strict=True):
            if s:
                val = ((wa + wb) * phi[F[g]]).sum(axis=1) * 0.5
                np.add.at(tot, lab[F[g, 0]], length * val)
                np.add.at(wsum, lab[F[g, 0]], length)
        cv, cd, cwt = cnear
        np.add.at(tot, lab[cv], cwt * (phi[cv] - cd))
        np.add.at(wsum, lab[cv], cwt)
        low = np.full(c, np.inf)
        if pts.size:
            np.minimum.at(low, lab[pts], phi[pts])
        pv, pd = pnear
        if pv.shape[0]:
            np.minimum.at(low, lab[pv[:, 0]], (phi[pv] - pd).mean(axis=1))
        with np.errstate(invalid="ignore", divide="ignore"):
            shift = np.where(wsum > 0, tot / np.where(wsum > 0, wsum, 1.0), low)
        out = phi.copy()
        r = reach & (lab >= 0)
        out[r] = phi[r] - shift[lab[r]]
        return out


@mesh_function
def signed_heat_distance(
    V: ArrayLike,
    F: ArrayLike,
    curves: Any = (),
    *,
    signed: bool | Sequence[bool] = True,
    points: Any = None,
    t: float | None = None,
    level_set_constraint: LevelSetConstraint = "zero_set",
    preserve_source_normals: bool = False,
    backend: Backend = "auto",
) -> FloatArray:
    r"""Signed distance to curves by the signed heat method, one-off (pointwise).

    Builds a :class:`SignedHeatSolver` and answers one
    :meth:`~SignedHeatSolver.distance` query: :math:`(A + tL) Y_t = Y_0`,
    :math:`Y = Y_t / \lvert Y_t\rvert`, :math:`W\phi = \operatorname{div} Y`,
    ``phi = 0`` on the curves; positive on the left of each curve.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles, consistently oriented and manifold (boundaries allowed).
    curves : list of curves, or one curve
        Each a sequence of points: vertex indices (a vertex chain along mesh
        edges), ``(v, [])`` or ``(f, (b0, b1, b2))`` (a point in face ``f``
        by barycentric coordinates), consecutive points in one face; closed
        when the last point repeats the first (see
        :meth:`SignedHeatSolver.distance`).
    signed : bool or sequence of bool
        Per curve: signed (default) or unsigned.
    points : sequence of points, optional
        Points for unsigned distance, in the same forms.
    t : float, optional
        Diffusion time; default ``h**2 / 2`` (``h`` the mean edge length).
    level_set_constraint : {"zero_set", "none", "multiple"}
        How ``phi`` is pinned on the curves (:meth:`SignedHeatSolver.distance`).
    preserve_source_normals : bool
        Keep the diffused field normal to the curves at their vertices.
    backend : {"auto", "superlu", "cholmod", "cvxopt"}
        Factorisation backend.

    Returns
    -------
    phi : (n,) numpy.ndarray of float64
        Signed distance in units of ``V`` (``+inf`` on pieces without a source).

    Raises
    ------
    MeshError, NonManifoldError, ParameterError
        As :class:`SignedHeatSolver` and :meth:`SignedHeatSolver.distance`.

    See Also
    --------
    SignedHeatSolver : Factorises once for many queries.

    Examples
    --------
    A square of side 0.5 on a flat unit grid, run counter-clockwise, so
    positive inside (0.25 at the centre, where the heat method rounds the
    square's corners by about one edge length) and negative outside:

    >>> import ddgkit as ddg
    >>> V, F = ddg.grid(21, 21)
    >>> square = [i * 21 + 5 for i in range(5, 16)] + [15 * 21 + j for j in range(6, 16)]
    >>> square += [i * 21 + 15 for i in range(14, 4, -1)] + [5 * 21 + j for j in range(14, 4, -1)]
    >>> d = signed_heat_distance(V, F, [square])
    >>> bool(abs(d[10 * 21 + 10] - 0.25) < 0.015), bool(d[0] < 0)
    (True, True)
    """
    solver = SignedHeatSolver(V, F, t=t, backend=backend)
    return solver.distance(curves, signed=signed, points=points,
                           level_set_constraint=level_set_constraint,
                           preserve_source_normals=preserve_source_normals)
