r"""Vertex tangent spaces and the discrete Levi-Civita connection (SCOPE V1).

The tangent space of vertex ``i`` is the plane of its one-ring flattened by
rescaling its corner angles :math:`\theta` to

.. math:: \tilde\theta = s_i\,\theta, \qquad
          s_i = \frac{2\pi}{\Theta_i} \text{ (interior)}, \quad
          s_i = \frac{\pi}{\Theta_i} \text{ (boundary)},

with :math:`\Theta_i` the sum of the corner angles at ``i`` (Knöppel et al.
2013; Sharp, Soliman and Crane 2019). A tangent vector at ``i`` is a complex
number in this plane: angle 0 is the direction of the vertex's *reference
edge*, and angles grow counter-clockwise (seen from the side the faces'
orientation makes their normal point to). Each outgoing edge ``i -> j`` has an
angle :math:`\varphi_{ij}` and transport across it is the rotation

.. math:: \rho_{ij} = \varphi_{ji} + \pi - \varphi_{ij}, \qquad r_{ij} = e^{i\rho_{ij}},

which takes the direction of the edge at ``i`` to the same direction at
``j``: :math:`z_j = r_{ij} z_i`, and :math:`r_{ji} = \overline{r_{ij}}`.

Reference edge (deterministic): at a boundary vertex, its boundary edge whose
face lies counter-clockwise of it (the fan then spans the angles ``[0, pi]``);
at an interior vertex, the edge ``F[f, k] -> F[f, (k + 1) % 3]`` of its
lowest corner ``3 f + k`` (the lowest-numbered face containing it, at that
face's corner of the vertex).

Corners and sides are indexed as everywhere in ddgkit: column ``k`` of per-face
data belongs to corner ``k``; the angle ``angles[f, k]`` is that of the edge
from ``F[f, k]`` to ``F[f, (k + 1) % 3]`` at ``F[f, k]``, and
``transport[f, k]`` rotates the tangent space of ``F[f, k]`` into that of
``F[f, (k + 1) % 3]`` across that edge.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._frame import pow2_scale
from .._typing import ArrayLike, BoolArray, FloatArray, IndexArray
from .._validate import as_count, as_lengths, as_mesh, as_positive, mesh_function
from ..errors import NonManifoldError, ParameterError
from ..mesh.edges import EdgeTopology, edge_topology_unchecked
from .angles import corner_angles_of
from .metric import Degenerate, Metric, metric_intrinsic_unchecked, metric_unchecked
from .normals import vertex_normals_unchecked

__all__ = [
    "TangentSpaces",
    "TangentBases",
    "vertex_tangent_spaces",
    "vertex_tangent_spaces_intrinsic",
    "vertex_tangent_bases",
    "tangent_vectors_to_complex",
    "complex_to_tangent_vectors",
]

_NEXT = np.array([1, 2, 0])
_TWO_PI = 2.0 * np.pi


class TangentSpaces(NamedTuple):
    """Vertex tangent spaces of a triangulation (see :func:`vertex_tangent_spaces`)."""

    angles: FloatArray
    """(m, 3) angle of edge ``F[f,k] -> F[f,k+1]`` at ``F[f,k]`` (rescaled, radians)."""
    corner_angles: FloatArray
    """(m, 3) rescaled corner angles ``s_i theta``; they sum to 2 pi (pi) around a vertex."""
    transport: FloatArray
    """(m, 3) rotation ``rho`` from ``T F[f,k]`` to ``T F[f,k+1]`` across that edge, (-pi, pi]."""
    scale: FloatArray
    """(n,) ``2 pi / Theta_i`` (interior) or ``pi / Theta_i`` (boundary); 1 if unused."""
    reference: IndexArray
    """(n,) corner ``3 f + k`` whose outgoing edge has angle 0; -1 for unused vertices."""
    boundary: BoolArray
    """(n,) whether the vertex is on the boundary."""


class TangentBases(NamedTuple):
    """Extrinsic orthonormal frames of the vertex tangent spaces (:func:`vertex_tangent_bases`)."""

    normals: FloatArray
    """(n, 3) unit vertex normals (angle-weighted)."""
    e1: FloatArray
    """(n, 3) unit reference direction: the reference edge projected onto the tangent plane."""
    e2: FloatArray
    """(n, 3) ``normals x e1``."""


def face_side_twins(
    F: IndexArray, n: int, keep: BoolArray, topo: EdgeTopology | None = None
) -> IndexArray:
    """Twin side of every face side (side ``3 f + k`` opposite corner ``k``) or -1 (not user API).

    Sides of an interior edge with exactly two consistently oriented kept
    faces are paired; boundary, non-manifold and inconsistently oriented edges
    get -1. Compiled, O(m).
    """
    m = F.shape[0]
    if m == 0:
        return np.zeros(0, dtype=np.int64)
    t = edge_topology_unchecked(F, n) if topo is None else topo
    from .._kernels.topology import flip_twins

    return flip_twins(t.FE.ravel(), t.FE_sign.ravel(), t.E, t.edge_face_count,
                      np.ascontiguousarray(keep))


def tangent_spaces_of(
    theta: FloatArray, F: IndexArray, T: IndexArray, n: int, keep: BoolArray | None = None
) -> TangentSpaces:
    """Tangent spaces from corner angles and side twins (not user API; validated input).

    ``keep``: faces to use (False for faces dropped by ``degenerate="drop"``,
    whose edges then bound the fans); default all.

    Raises
    ------
    NonManifoldError
        If the corners of a vertex do not form one fan (a non-manifold vertex,
        or faces around it that disagree in orientation), naming the vertex.
    """
    from .._kernels.tangent import vertex_fans

    m = F.shape[0]
    F = np.ascontiguousarray(F, dtype=np.int64)
    theta = np.ascontiguousarray(theta, dtype=np.float64)
    kp = np.ones(m, dtype=bool) if keep is None else np.ascontiguousarray(keep, dtype=bool)
    phi, total, start, n_starts, bad = vertex_fans(F, theta, np.ascontiguousarray(T), kp, n)
    if bad >= 0:
        raise NonManifoldError(
            f"vertex {bad}: its faces do not form one consistently oriented fan (a "
            "non-manifold vertex, or neighbouring faces of opposite orientation); tangent "
            "spaces need a manifold, oriented mesh",
            vertex=int(bad),
        )
    boundary = n_starts > 0
    used = start >= 0
    scale = np.ones(n)
    full = np.where(boundary, np.pi, _TWO_PI)
    ok = used & (total > 0)
    scale[ok] = full[ok] / total[ok]
    s = scale[F]
    ang = phi.reshape(m, 3) * s
    cor = theta * s
    # rho_ij = phi_ji + pi - phi_ij; phi_ji = phi at corner k+1 plus its rescaled corner
    # angle (the direction of F[f,k] seen from F[f,k+1], also at the end of a boundary fan)
    nxt = _NEXT
    rho = ang[:, nxt] + cor[:, nxt] + np.pi - ang
    rho = np.pi - np.mod(np.pi - rho, _TWO_PI)  # into (-pi, pi]
    return TangentSpaces(ang, cor, rho, scale, start.astype(np.int64), boundary)


def _tangent_spaces_metric(m: Metric, F: IndexArray, n: int) -> TangentSpaces:
    T = face_side_twins(F, n, m.keep)
    return tangent_spaces_of(corner_angles_of(m), F, T, n, m.keep)


@mesh_function
def vertex_tangent_spaces(
    V: ArrayLike, F: ArrayLike, *, degenerate: Degenerate = "mollify"
) -> TangentSpaces:
    r"""Vertex tangent spaces: rescaled edge angles and the transport across every edge.

    Each vertex ``i`` gets a polar frame in which its outgoing edges have the
    angles :math:`\varphi_{ij}` (the corner angles rescaled by
    :math:`s_i = 2\pi/\Theta_i`, or :math:`\pi/\Theta_i` on the boundary,
    accumulated counter-clockwise from the reference edge), and each edge the
    discrete Levi-Civita transport :math:`\rho_{ij} = \varphi_{ji} + \pi -
    \varphi_{ij}`, the rotation that takes a tangent vector at ``i`` (as a
    complex number) to ``j``: :math:`z_j = e^{i\rho_{ij}} z_i` (module
    :mod:`ddgkit.geometry.tangent` for the conventions and the reference edge).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles, consistently oriented.
    degenerate : {"mollify", "raise", "drop"}
        Policy for (nearly) zero-area faces, as in :func:`ddgkit.corner_angles`.

    Returns
    -------
    TangentSpaces
        ``angles`` (m, 3), ``corner_angles`` (m, 3), ``transport`` (m, 3)
        (radians, dimensionless; invariant under rigid motion and scaling),
        ``scale`` (n,), ``reference`` (n,) and ``boundary`` (n,).

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    NonManifoldError
        If a vertex's faces are not one consistently oriented fan (names it).

    See Also
    --------
    vertex_tangent_spaces_intrinsic : From edge lengths.
    vertex_tangent_bases : The 3D frames matching angle 0 and pi / 2.
    ddgkit.connection_laplacian : The operator built on ``transport``.

    Notes
    -----
    Holonomy: around a face the three rotations sum, modulo 2 pi, to
    :math:`\sum_{\text{corners}} (\tilde\theta - \theta)`; summed over the
    faces around an interior vertex the vertex's own corners contribute
    exactly its angle defect :math:`2\pi - \Theta_i`, and over all faces the
    rotations add up to :math:`2\pi\chi` (discrete Gauss-Bonnet). On a smooth
    surface the holonomy of a loop tends to the enclosed integral of the
    Gaussian curvature (the area, on a unit sphere).

    Cost: one compiled walk around every vertex, O(m).

    References
    ----------
    .. [1] F. Knöppel, K. Crane, U. Pinkall, P. Schröder. Globally optimal
           direction fields. ACM Transactions on Graphics 32(4), 2013.
    .. [2] N. Sharp, Y. Soliman, K. Crane. The vector heat method. ACM
           Transactions on Graphics 38(3), 2019.

    Examples
    --------
    On a flat square of four triangles the centre's edges are a quarter turn
    apart and transport along a straight line does not rotate:

    >>> import ddgkit as ddg
    >>> V, F = ddg.grid(3, 3)
    >>> ts = vertex_tangent_spaces(V, F)
    >>> float(ts.scale[4]), bool(ts.boundary[4]), bool(ts.boundary[0])
    (1.0, False, True)
    >>> bool(abs(ts.corner_angles[F == 4].sum() - 2 * np.pi) < 1e-12)
    True
    """
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    return _tangent_spaces_metric(metric_unchecked(Vv, Ff, degenerate), Ff, n)


def vertex_tangent_spaces_intrinsic(
    lengths: ArrayLike, F: ArrayLike, *, n_vertices: int, degenerate: Degenerate = "mollify"
) -> TangentSpaces:
    """Vertex tangent spaces from per-face edge lengths alone.

    Parameters
    ----------
    lengths : (m, 3) array_like of float
        Column ``k`` is the side opposite corner ``k``.
    F : (m, 3) array_like of int
        Triangles, consistently oriented.
    n_vertices : int
        Number of vertices.
    degenerate : {"mollify", "raise", "drop"}
        Policy for faces that (nearly) violate the triangle inequality.

    Returns
    -------
    TangentSpaces
        As :func:`vertex_tangent_spaces`.

    Raises
    ------
    MeshError
        If the arrays are malformed.
    NonManifoldError
        If a vertex's faces are not one consistently oriented fan.

    See Also
    --------
    vertex_tangent_spaces

    Examples
    --------
    A regular tetrahedron: every vertex has three 60-degree corners, rescaled
    to 120 degrees.

    >>> F = [[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]]
    >>> ts = vertex_tangent_spaces_intrinsic(np.ones((4, 3)), F, n_vertices=4)
    >>> np.degrees(ts.corner_angles[0]).round(9).tolist()
    [120.0, 120.0, 120.0]
    """
    n = as_count(n_vertices, "n_vertices")
    l, Ff = as_lengths(lengths, F, n)
    return _tangent_spaces_metric(metric_intrinsic_unchecked(l, degenerate, Ff, n), Ff, n)


def bases_unchecked(V: FloatArray, F: IndexArray, reference: IndexArray) -> TangentBases:
    """:func:`vertex_tangent_bases` of a validated mesh and its reference corners (not user API).

    Where the reference edge has no direction in the tangent plane (zero
    length, or along the normal: degenerate faces), ``e1`` comes from the
    vertex's longest projected edge turned back by its intrinsic angle; where
    no edge has one, from any direction orthogonal to the normal (finite).
    Positions beyond ``2**500`` in size (or below ``2**-500``) are first scaled
    by a power of two, which leaves the frames unchanged and keeps edge vectors
    and their products finite.
    """
    n = V.shape[0]
    big = float(np.abs(V).max()) if V.size else 0.0
    if big > 2.0**500 or 0.0 < big < 2.0**-500:
        V = V / pow2_scale(big)
    N = vertex_normals_unchecked(V, F, "angle", "mollify")
    e1 = np.zeros((n, 3))
    used = reference >= 0
    c = reference[used]
    f, k = c // 3, c % 3
    d = V[F[f, _NEXT[k]]] - V[F[f, k]]
    Nu = N[used]
    d = d - np.einsum("ij,ij->i", d, Nu)[:, None] * Nu
    norm = np.linalg.norm(d, axis=1)
    ok = norm > 1e-12 * np.max(np.abs(V)) if V.size else norm > 0
    e1u = np.zeros_like(d)
    e1u[ok] = d[ok] / norm[ok, None]
    e1[used] = e1u
    bad = np.flatnonzero(used)[~ok]
    if bad.size:
        e1[bad] = _fallback_e1(V, F, N, bad)
    e2 = np.cross(N, e1)
    return TangentBases(N, e1, e2)


def _fallback_e1(V: FloatArray, F: IndexArray, N: FloatArray, verts: IndexArray) -> FloatArray:
    """``e1`` of vertices whose reference edge is degenerate (see :func:`bases_unchecked`)."""
    from ..geometry.metric import metric_unchecked as _metric

    ts = _tangent_spaces_metric(_metric(V, F, "mollify"), F, V.shape[0])
    out = np.zeros((verts.size, 3))
    for r, v in enumerate(verts):  # degenerate vertices only: a handful
        fs, ks = np.nonzero(F == v)
        d = V[F[fs, _NEXT[ks]]] - V[F[fs, ks]]
        d = d - (d @ N[v])[:, None] * N[v]
        L = np.linalg.norm(d, axis=1)
        j = int(np.argmax(L)) if L.size else 0
        if L.size and L[j] > 0:
            u = d[j] / L[j]
            phi = float(ts.angles[fs[j], ks[j]])
            out[r] = np.cos(phi) * u - np.sin(phi) * np.cross(N[v], u)
        else:  # no edge leaves the vertex in its tangent plane: any unit vector
            a = np.eye(3)[int(np.argmin(np.abs(N[v])))]
            w = a - (a @ N[v]) * N[v]
            out[r] = w / np.linalg.norm(w)
    return out


@mesh_function
def vertex_tangent_bases(V: ArrayLike, F: ArrayLike) -> TangentBases:
    r"""Orthonormal 3D frames ``(e1, e2 = N x e1)`` of the vertex tangent spaces (dimensionless).

    ``e1`` is the reference edge of the vertex (the direction of angle 0 in
    :func:`vertex_tangent_spaces`) projected onto the plane orthogonal to the
    angle-weighted vertex normal ``N``, normalised; ``e2 = N x e1`` is the
    direction of angle :math:`\pi/2`. A tangent vector ``X`` in 3D is the
    complex number :math:`z = X\cdot e_1 + i\,X\cdot e_2` and back
    :math:`X = \operatorname{Re}(z)\,e_1 + \operatorname{Im}(z)\,e_2`
    (:func:`tangent_vectors_to_complex`, :func:`complex_to_tangent_vectors`).

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles, consistently oriented.

    Returns
    -------
    TangentBases
        ``normals``, ``e1``, ``e2``, each (n, 3), orthonormal per vertex;
        zero rows for vertices used by no face.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    NonManifoldError
        If a vertex's faces are not one consistently oriented fan.

    See Also
    --------
    vertex_tangent_spaces

    Notes
    -----
    The intrinsic angles are rescaled (by ``2 pi / Theta_i``) and measured in
    the flattened one-ring, so only the reference direction maps exactly to
    ``e1``; another edge's intrinsic angle and the angle of its projection in
    ``(e1, e2)`` differ by the flattening of the ring (zero on a flat mesh,
    O(h^2) curvature terms on a smooth one).

    Examples
    --------
    On the flat grid, whose faces face +z, the frames lie in the plane:

    >>> import ddgkit as ddg
    >>> V, F = ddg.grid(3, 3)
    >>> B = vertex_tangent_bases(V, F)
    >>> np.round(B.normals[4], 12).tolist(), bool(abs(B.e2[4] @ B.e1[4]) < 1e-15)
    ([0.0, 0.0, 1.0], True)
    """
    Vv, Ff = as_mesh(V, F)
    ts = vertex_tangent_spaces(Vv, Ff)
    return bases_unchecked(Vv, Ff, ts.reference)


def tangent_to_complex_unchecked(
    B: TangentBases, X: FloatArray, rtol: float, name: str, where: IndexArray,
    item: str = "vertex",
) -> np.ndarray:
    """Complex coordinates of 3D tangent vectors ``X`` (k, 3) at vertices ``where`` (not user API).

    Raises ParameterError naming ``name`` and the vertex when a vector's normal
    component exceeds ``rtol`` times its length.
    """
    N, e1, e2 = B.normals[where], B.e1[where], B.e2[where]
    nc = np.abs(np.einsum("ij,ij->i", X, N))
    size = np.linalg.norm(X, axis=1)
    bad = nc > rtol * size
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        v = int(where[i])
        raise ParameterError(
            f"`{name}` row {i} (at {item} {v}) is not tangent: its normal component "
            f"{nc[i]:.3g} is more than {rtol:g} times its length {size[i]:.3g}",
            parameter=name,
            vertex=v,
            index=i,
        )
    return np.einsum("ij,ij->i", X, e1) + 1j * np.einsum("ij,ij->i", X, e2)


def _as_vectors3(X: ArrayLike, n: int, name: str) -> FloatArray:
    a = np.asarray(X)
    if a.dtype.kind not in "biuf" or a.shape != (n, 3):
        raise ParameterError(
            f"`{name}` must be real with shape ({n}, 3), got {a.dtype} {a.shape}", parameter=name
        )
    out = np.array(a, dtype=np.float64)
    fin = np.isfinite(out).all(axis=1)
    if not fin.all():
        v = int(np.flatnonzero(~fin)[0])
        raise ParameterError(f"`{name}` at vertex {v} is not finite", parameter=name, vertex=v)
    return out


@mesh_function
def tangent_vectors_to_complex(
    V: ArrayLike, F: ArrayLike, X: ArrayLike, *, rtol: float = 1e-6
) -> np.ndarray:
    r"""Tangent vectors in 3D as complex numbers in each vertex's tangent basis.

    .. math:: z_i = X_i\cdot e_{1,i} + i\,X_i\cdot e_{2,i}

    with the frames of :func:`vertex_tangent_bases`.

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    X : (n, 3) array_like of float
        One tangent vector per vertex (units of your choice).
    rtol : float
        A vector whose component along the vertex normal exceeds ``rtol``
        times its length is refused as not tangent.

    Returns
    -------
    z : (n,) numpy.ndarray of complex128
        Same units as ``X``; ``|z_i| = |X_i|`` for tangent vectors.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    ParameterError
        If ``X`` has the wrong shape, a non-finite row, or a row that is not
        tangent (names the vertex), or ``rtol`` is not positive.

    See Also
    --------
    complex_to_tangent_vectors : The inverse.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.grid(3, 3)
    >>> B = ddg.vertex_tangent_bases(V, F)
    >>> z = tangent_vectors_to_complex(V, F, 2 * B.e2)
    >>> complex(np.round(z[4], 12))
    2j
    """
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    r = as_positive(rtol, "rtol")
    XX = _as_vectors3(X, n, "X")
    B = vertex_tangent_bases(Vv, Ff)
    return tangent_to_complex_unchecked(B, XX, r, "X", np.arange(n))


@mesh_function
def complex_to_tangent_vectors(V: ArrayLike, F: ArrayLike, z: ArrayLike) -> FloatArray:
    r"""Complex tangent vectors (one per vertex, in its basis) as vectors in 3D.

    .. math:: X_i = \operatorname{Re}(z_i)\, e_{1,i} + \operatorname{Im}(z_i)\, e_{2,i}

    Parameters
    ----------
    V : (n, 3) array_like of float
        Vertex positions.
    F : (m, 3) array_like of int
        Triangles.
    z : (n,) array_like of complex
        One tangent vector per vertex.

    Returns
    -------
    X : (n, 3) numpy.ndarray of float64
        Tangent to each vertex (orthogonal to its normal), ``|X_i| = |z_i|``.

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed.
    ParameterError
        If ``z`` does not have ``n`` finite entries.

    See Also
    --------
    tangent_vectors_to_complex : The inverse.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.grid(3, 3)
    >>> X = complex_to_tangent_vectors(V, F, np.full(9, 1j))
    >>> bool(np.allclose(X[4], ddg.vertex_tangent_bases(V, F).e2[4]))
    True
    """
    Vv, Ff = as_mesh(V, F)
    n = Vv.shape[0]
    zz = as_complex_values(z, n, "z")
    B = vertex_tangent_bases(Vv, Ff)
    return zz.real[:, None] * B.e1 + zz.imag[:, None] * B.e2


def as_complex_values(z: ArrayLike, n: int, name: str) -> np.ndarray:
    """Validate ``n`` finite complex (or real) numbers -> complex128 (not user API)."""
    a = np.asarray(z)
    if a.dtype.kind not in "biufc" or a.shape != (n,):
        raise ParameterError(
            f"`{name}` must be {n} complex numbers, got {a.dtype} of shape {a.shape}",
            parameter=name,
        )
    out = np.array(a, dtype=np.complex128)
    fin = np.isfinite(out)
    if not fin.all():
        i = int(np.flatnonzero(~fin)[0])
        raise ParameterError(f"`{name}` entry {i} is not finite", parameter=name, index=i)
    return out

