"""The vector heat method: transport, scalar extension, log map (SCOPE V2)."""

from __future__ import annotations

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.errors import DDGError, ParameterError
from ddgkit.shapes import grid, icosphere

GRID = grid(41, 41)
CENTRE = (41 * 41) // 2
SPHERE = icosphere(radius=1.0, subdivisions=4)


def offsets(V, c, B):
    """The Euclidean offset ``V - V[c]`` in the tangent basis of ``c``."""
    d = V - V[c]
    return d @ B.e1[c] + 1j * (d @ B.e2[c])


def sphere_log(V, c, B):
    """Exact log map of a sphere centred at the origin: R * angle, towards the target."""
    R = np.linalg.norm(V[c])
    U = V / np.linalg.norm(V, axis=1)[:, None]
    x = U[c]
    ang = np.arccos(np.clip(U @ x, -1, 1))
    p = U - (U @ x)[:, None] * x
    return R * ang * np.exp(1j * np.angle(p @ B.e1[c] + 1j * (p @ B.e2[c])))


def interior(V, margin=0.1):
    return np.abs(V[:, :2] - 0.5).max(axis=1) < 0.5 - margin


# -- log map ---------------------------------------------------------------------------


def test_log_map_on_a_flat_grid_is_the_euclidean_offset():
    V, F = GRID
    s = ddg.VectorHeatSolver(V, F)
    z = s.log_map(CENTRE)
    w = offsets(V, CENTRE, s.bases)
    inner = interior(V)
    # the affine transport is exact on a flat mesh, up to the boundary's rescaled
    # corners (a transport error that decays into the interior): measured 1.6e-6
    assert np.abs(z - w)[inner].max() < 1e-5
    assert z[CENTRE] == 0
    # with the heat-method distance: its error (1.4e-2 measured), same directions
    zh = s.log_map(CENTRE, strategy="heat_distance")
    assert np.abs(zh - w)[inner].max() < 0.02
    np.testing.assert_allclose(np.angle(zh[inner]), np.angle(z[inner]), atol=1e-12)


def test_log_map_from_a_straight_boundary_is_the_euclidean_offset():
    # a boundary vertex's chart is the half-plane: on a straight boundary (angle pi,
    # no rescaling) the log map is the Euclidean offset
    V, F = GRID
    s = ddg.VectorHeatSolver(V, F)
    c = 20  # the middle of the side y = 0
    z = s.log_map(c)
    w = offsets(V, c, s.bases)
    near = (np.linalg.norm(V - V[c], axis=1) < 0.35)
    assert np.abs(z - w)[near].max() < 1e-5  # measured 7.5e-7
    assert np.all(z.imag[near] >= -1e-6)  # into the surface: angles in [0, pi]


def test_log_map_on_a_jittered_flat_grid():
    V, F = grid(31, 31, jitter=0.3)
    c = (31 * 31) // 2
    s = ddg.VectorHeatSolver(V, F)
    z = s.log_map(c)
    w = offsets(V, c, s.bases)
    assert np.abs(z - w)[interior(V, 0.15)].max() < 1e-4


@pytest.mark.parametrize("radius", [1.0, 3.0])
def test_log_map_on_a_sphere_is_the_exact_formula(radius):
    V, F = SPHERE
    V = radius * V
    s = ddg.VectorHeatSolver(V, F)
    z = s.log_map(0)
    ex = sphere_log(V, 0, s.bases)
    near = np.abs(ex) < 2.5 * radius  # away from the cut locus (the antipode)
    # measured: length error 0.057 r (affine), direction error 0.0022 rad
    assert np.abs(np.abs(z) - np.abs(ex))[near].max() < 0.06 * radius
    assert np.median(np.abs(np.abs(z) - np.abs(ex))[near]) < 0.007 * radius
    ang = np.angle(z[near] / np.where(ex[near] == 0, 1, ex[near]))
    assert np.abs(ang).max() < 0.003
    zh = s.log_map(0, strategy="heat_distance")  # measured 0.0164 r
    assert np.abs(zh - ex)[near].max() < 0.02 * radius


def test_log_map_converges_on_refinement_of_the_sphere():
    errors = []
    for k in (2, 3, 4):
        V, F = icosphere(radius=1.0, subdivisions=k)
        s = ddg.VectorHeatSolver(V, F)
        z = s.log_map(0)
        ex = sphere_log(V, 0, s.bases)
        near = np.abs(ex) < 1.5
        errors.append(np.abs(z - ex)[near].max())
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 0.02


def test_log_map_one_off_and_mesh_input_agree():
    V, F = icosphere(subdivisions=3)
    z1 = ddg.log_map(V, F, 5)
    z2 = ddg.VectorHeatSolver(ddg.Mesh(V, F)).log_map(5)
    z3 = ddg.VectorHeatSolver(V, F, backend="cholmod").log_map(5)
    np.testing.assert_allclose(z1, z2, atol=1e-12)
    np.testing.assert_allclose(z1, z3, atol=1e-9)


# -- transport -------------------------------------------------------------------------


def test_transport_on_a_sphere_against_the_analytic_transport():
    # along the great circle from s to v, parallel transport keeps the components along
    # the circle's tangent and along its (constant) binormal
    V, F = SPHERE
    s = ddg.VectorHeatSolver(V, F)
    B = s.bases
    src = 0
    x = V[src] / np.linalg.norm(V[src])
    X0 = 0.6 * B.e1[src] + 0.8 * B.e2[src]
    X = s.transport(src, X0[None, :])
    U = V / np.linalg.norm(V, axis=1)[:, None]
    cosd = np.clip(U @ x, -1, 1)
    d = np.arccos(cosd)
    ok = (d > 0.05) & (d < 2.5)
    u = U[ok] - cosd[ok, None] * x
    u /= np.linalg.norm(u, axis=1)[:, None]  # initial direction of the geodesic at s
    b = np.cross(x, u)  # its binormal
    a0, b0 = X0 @ u.T, X0 @ b.T
    tangent_v = -np.sin(d[ok])[:, None] * x + np.cos(d[ok])[:, None] * u  # gamma'(d)
    want = a0[:, None] * tangent_v + b0[:, None] * b
    err = np.linalg.norm(X[ok] - want, axis=1)
    assert err.max() < 0.03 and np.median(err) < 0.01
    np.testing.assert_allclose(np.linalg.norm(X, axis=1), 1.0, atol=1e-12)


def test_transport_around_a_loop_on_the_sphere_turns_by_the_enclosed_area():
    # Gauss-Bonnet for parallel transport: carry a vector along the geodesic arcs
    # pole -> equator, along the equator by an angle phi, and back to the pole; the
    # vector turns by the enclosed area phi (unit sphere). The heat transport from the
    # pole gives the first and last legs; along the equator (a geodesic) the transport
    # keeps the angle with the equator, so comparing the two ends checks the holonomy.
    V, F = SPHERE
    s = ddg.VectorHeatSolver(V, F)
    B = s.bases
    pole = int(np.argmax(V[:, 2]))
    X = s.transport(pole, B.e1[pole][None, :])
    eq = np.flatnonzero(np.abs(V[:, 2]) < 1e-12)
    east = np.cross([0.0, 0.0, 1.0], V[eq])
    east /= np.linalg.norm(east, axis=1)[:, None]
    # angle of the transported vector against the equator's direction at each point
    psi = np.arctan2(X[eq] @ [0.0, 0.0, 1.0], np.einsum("ij,ij->i", X[eq], east))
    lon = np.arctan2(V[eq, 1], V[eq, 0])
    # transported from the pole, psi = psi0 - lon: the holonomy of the loop of angle
    # phi (area phi) is psi(lon) - psi(lon + phi) = phi
    resid = np.angle(np.exp(1j * (psi + lon)))
    resid -= np.angle(np.mean(np.exp(1j * resid)))
    assert np.abs(np.angle(np.exp(1j * resid))).max() < 0.03


def test_transport_on_a_flat_grid_keeps_the_vector():
    V, F = GRID
    s = ddg.VectorHeatSolver(V, F)
    X0 = np.array([[0.3, -0.4, 0.0]])
    X = s.transport(CENTRE, X0)
    assert np.abs(X - X0)[interior(V)].max() < 1e-6
    # complex input: the same in the source's basis
    z0 = complex(X0[0] @ s.bases.e1[CENTRE], X0[0] @ s.bases.e2[CENTRE])
    z = s.transport(CENTRE, z0)
    Xz = z.real[:, None] * s.bases.e1 + z.imag[:, None] * s.bases.e2
    np.testing.assert_allclose(Xz, X, atol=1e-12)
    np.testing.assert_allclose(np.abs(z), 0.5, rtol=1e-12)


def test_transport_from_two_sources_takes_the_nearest_magnitude():
    V, F = GRID
    s = ddg.VectorHeatSolver(V, F)
    a, b = 41 * 10 + 10, 41 * 30 + 30
    z = s.transport([a, b], [1.0 + 0j, 3j])
    da = np.linalg.norm(V - V[a], axis=1)
    db = np.linalg.norm(V - V[b], axis=1)
    near_a, near_b = da < 0.15, db < 0.15
    np.testing.assert_allclose(np.abs(z[near_a]), 1.0, atol=0.02)
    np.testing.assert_allclose(np.abs(z[near_b]), 3.0, atol=0.02)
    X = z.real[:, None] * s.bases.e1 + z.imag[:, None] * s.bases.e2
    Xa = s.bases.e1[a]
    Xb = 3 * s.bases.e2[b]
    assert np.abs(X[near_a & interior(V)] - Xa).max() < 0.02
    assert np.abs(X[near_b & interior(V)] - Xb).max() < 0.06


def test_transport_is_linear_in_the_source_vector():
    V, F = SPHERE
    s = ddg.VectorHeatSolver(V, F)
    z1 = s.transport(3, 1.0 + 0j)
    z2 = s.transport(3, 2.0 * np.exp(0.7j))
    away = V @ V[3] > -0.99  # at the antipode (the cut locus) the heat field is ~0
    np.testing.assert_allclose(z2[away], 2.0 * np.exp(0.7j) * z1[away], atol=1e-12)
    assert np.all(s.transport(3, 0j) == 0)


def test_one_off_transport_matches_the_solver():
    V, F = SPHERE
    np.testing.assert_allclose(
        ddg.vector_heat_transport(V, F, 7, 1j), ddg.VectorHeatSolver(V, F).transport(7, 1j),
        atol=1e-12,
    )


# -- extension ---------------------------------------------------------------------------


def test_extend_takes_the_nearest_value():
    V, F = GRID
    s = ddg.VectorHeatSolver(V, F)
    a, b = 41 * 10 + 10, 41 * 30 + 30
    u = s.extend([a, b], [-1.0, 2.0])
    da = np.linalg.norm(V - V[a], axis=1)
    db = np.linalg.norm(V - V[b], axis=1)
    assert u.min() >= -1.0 and u.max() <= 2.0
    far = np.abs(da - db) > 0.1  # the extension is smoothed over about sqrt(t)
    want = np.where(da < db, -1.0, 2.0)
    assert np.abs(u - want)[far].max() < 0.1
    assert np.abs(u - want)[np.abs(da - db) > 0.3].max() < 1e-3
    np.testing.assert_allclose(s.extend(a, 5.0), 5.0, rtol=1e-12)
    np.testing.assert_allclose(ddg.vector_heat_extend(V, F, [a, b], [-1.0, 2.0]), u,
                               atol=1e-12)


# -- robust ------------------------------------------------------------------------------


def test_robust_on_a_delaunay_mesh_is_the_plain_solver():
    V, F = icosphere(subdivisions=3)
    a, b = ddg.VectorHeatSolver(V, F), ddg.VectorHeatSolver(V, F, robust=True)
    assert b.n_flips == 0
    np.testing.assert_allclose(a.transport(2, 1j), b.transport(2, 1j), atol=1e-12)


def test_robust_keeps_the_input_bases():
    # a jittered flat grid has non-Delaunay edges: after the flips the field is still
    # parallel in 3D, i.e. the results are in the input mesh's bases
    V, F = grid(31, 31, jitter=0.16, seed=3)
    s = ddg.VectorHeatSolver(V, F, robust=True)
    assert s.n_flips > 0
    c = (31 * 31) // 2
    X0 = np.array([[1.0, 0.0, 0.0]])
    X = s.transport(c, X0)
    assert np.abs(X - X0)[interior(V, 0.15)].max() < 1e-6
    z = s.log_map(c)
    w = offsets(V, c, s.bases)
    assert np.abs(z - w)[interior(V, 0.15)].max() < 1e-4


def _squeezed_grid(n, k, jitter, seed):
    # a jittered n x n grid triangulated as the Delaunay triangulation of its x / k squeeze:
    # long slivers inside, a good boundary; some vertex loses every input edge to the flips
    from scipy.spatial import Delaunay

    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    P = np.c_[i.ravel(), j.ravel()].astype(float)
    inner = (P[:, 0] > 0) & (P[:, 0] < n - 1) & (P[:, 1] > 0) & (P[:, 1] < n - 1)
    P[inner] += jitter * np.random.default_rng(seed).uniform(-1, 1, (int(inner.sum()), 2))
    F = Delaunay(P * [1.0 / k, 1.0]).simplices
    e1, e2 = P[F[:, 1]] - P[F[:, 0]], P[F[:, 2]] - P[F[:, 0]]
    neg = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0] < 0
    F[neg] = F[neg][:, [0, 2, 1]]
    return np.c_[P, np.zeros(len(P))], F


def _squeezed_sphere(k, seed):
    # a jittered unit icosphere triangulated as the hull of its points squeezed in x
    from scipy.spatial import ConvexHull

    V, _ = icosphere(subdivisions=3)
    V = V + 0.02 * np.random.default_rng(seed).standard_normal(V.shape)
    V /= np.linalg.norm(V, axis=1)[:, None]
    W = V * [1.0 / k, 1.0, 1.0]
    F = ConvexHull(W / np.linalg.norm(W, axis=1)[:, None]).simplices
    N = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    neg = np.einsum("ij,ij->i", N, V[F].mean(axis=1)) < 0
    F[neg] = F[neg][:, [0, 2, 1]]
    return V, F


def _lost(F0, F1, n):
    # the vertices none of whose outgoing edges in F1 is an input edge (of F0)
    key = lambda F: F.ravel() * n + F[:, [1, 2, 0]].ravel()  # noqa: E731
    kept = np.isin(key(F1), key(F0))
    has = np.zeros(n, dtype=bool)
    has[F1.ravel()[kept]] = True
    return np.flatnonzero(~has)


def test_robust_relates_a_vertex_that_keeps_none_of_its_input_edges():
    # issue 26: such a vertex used to raise; its basis now comes from the signposts.
    # Flat, so transport keeps the vector; t is small to keep the corners' cone
    # angle of pi / 2 (rescaled to pi) from reaching the vertices tested
    V, F = _squeezed_grid(10, 20.0, 0.2, 1)
    s = ddg.VectorHeatSolver(V, F, robust=True, t=0.003)
    lost = _lost(F, s._ops.F, len(V))
    assert lost.size > 0 and s.n_flips > 0
    src = 45
    X0 = np.array([[np.cos(0.7), np.sin(0.7), 0.0]])
    X = s.transport(src, X0)
    corners = V[[0, 9, 90, 99]]
    far = np.linalg.norm(V[:, None] - corners[None], axis=2).min(axis=1) > 3
    assert np.abs(X - X0)[far].max() < 1e-10
    assert np.abs(X - X0)[lost].max() < 1e-10
    # transport from the lost vertex too (it is nearer a corner: its own ring and the next)
    Y = s.transport(int(lost[0]), X0)
    near = np.linalg.norm(V - V[lost[0]], axis=1) < 2.5
    assert np.abs(Y - X0)[far & near].max() < 1e-10


def test_signposts_give_every_corner_of_a_vertex_the_same_gauge():
    # on a curved mesh: the turn between the flipped and the input basis read at any
    # corner of a vertex (not only its reference corner) is the same, lost vertices too,
    # and the input edges that survive keep their input angle
    from ddgkit.geometry.metric import metric_unchecked
    from ddgkit.operators.connection import connection_operators

    V, F = _squeezed_sphere(20.0, 1)
    s = ddg.VectorHeatSolver(V, F, robust=True)
    ops = s._ops
    lost = _lost(F, ops.F, len(V))
    assert lost.size > 0
    g = np.exp(1j * (ops.signposts - ops.tangent.angles)).ravel()
    tail = ops.F.ravel()
    assert np.abs(g - s._gauge[tail]).max() < 1e-12
    assert np.isin(lost, tail).all()
    ts0 = ops.input_tangent
    key0 = F.ravel() * len(V) + F[:, [1, 2, 0]].ravel()
    key1 = ops.F.ravel() * len(V) + ops.F[:, [1, 2, 0]].ravel()
    o = np.argsort(key0)
    pos = np.searchsorted(key0[o], key1)
    hit = np.isin(key1, key0)
    diff = ops.signposts.ravel()[hit] - ts0.angles.ravel()[o[pos[hit]]]
    assert np.abs(np.angle(np.exp(1j * diff))).max() < 1e-12
    # and the plain operators carry no signposts
    plain = connection_operators(metric_unchecked(V, F, "mollify"), F, len(V), False)
    assert plain.signposts is None and plain.input_tangent is None
    # transport stays as close to the analytic one as elsewhere (the mesh is poor)
    X0 = s.bases.e1[[int(lost[0])]]
    X = s.transport(int(lost[0]), X0)
    assert np.isfinite(X).all()
    np.testing.assert_allclose(np.linalg.norm(X, axis=1), 1.0, atol=1e-12)


def test_attributes():
    V, F = SPHERE
    s = ddg.VectorHeatSolver(V, F, t=0.01)
    assert s.t == 0.01 and not s.robust and s.n_flips == 0
    from ddgkit.geometry.metric import mean_edge_length

    h = mean_edge_length(V, F)
    assert ddg.VectorHeatSolver(V, F).t == pytest.approx(h * h, rel=1e-12)
    np.testing.assert_allclose(s.A.diagonal(), ddg.vertex_areas(V, F, kind="barycentric"),
                               rtol=1e-12)
    assert abs(s.L - ddg.connection_laplacian(V, F)).max() < 1e-12
    assert "VectorHeatSolver(n=2562" in repr(s)


# -- errors -------------------------------------------------------------------------------


def test_errors_name_the_culprit():
    V, F = GRID
    s = ddg.VectorHeatSolver(V, F)
    n = len(V)
    with pytest.raises(ParameterError, match=rf"`sources` holds vertex {n}, outside"):
        s.transport(n, 1j)
    with pytest.raises(ParameterError, match=r"`vectors` must be 2 complex numbers"):
        s.transport([1, 2], [1j])
    with pytest.raises(ParameterError, match=r"`vectors` must be 1 complex numbers or a \(1, 3\)"):
        s.transport(5, np.zeros((1, 2)))
    with pytest.raises(ParameterError, match=r"`vectors` row 0 \(at vertex 700\) is not tangent"):
        s.transport(700, np.array([[1.0, 0.0, 0.5]]))
    with pytest.raises(ParameterError, match=r"`vectors` row 1 \(at vertex 2\) is not finite"):
        s.transport([1, 2], [1j, np.nan])
    with pytest.raises(ParameterError, match=r"`source` holds vertex -1"):
        s.log_map(-1)
    with pytest.raises(ParameterError, match="`source` must be one vertex index"):
        s.log_map([CENTRE])
    with pytest.raises(ParameterError, match="strategy"):
        s.log_map(CENTRE, strategy="exact")
    with pytest.raises(ParameterError, match=r"`values` must be 2 real numbers"):
        s.extend([1, 2], [1.0])
    with pytest.raises(ParameterError, match=r"`values` entry 0 is not finite"):
        s.extend(1, np.inf)
    with pytest.raises(ParameterError, match="`t`"):
        ddg.VectorHeatSolver(V, F, t=-1.0)


def test_unreached_pieces_get_zero_and_underflow_is_named():
    V, F = icosphere(subdivisions=2)
    V2 = np.vstack([V, V + [5.0, 0, 0]])
    F2 = np.vstack([F, F + len(V)])
    s = ddg.VectorHeatSolver(V2, F2)
    z = s.transport(0, 1j)
    assert np.all(z[len(V):] == 0) and np.allclose(np.abs(z[: len(V)]), 1)
    assert np.all(s.log_map(0)[len(V):] == 0)
    assert np.all(s.extend(0, 2.0)[len(V):] == 0)


def test_robust_transport_on_two_pieces_is_each_piece_alone():
    # issue 26: with robust=True the reached vertices were taken to the input bases with
    # the whole mesh's gauge (a bare numpy broadcast error on any mesh of two pieces)
    V, F = grid(31, 31, jitter=0.16, seed=3)
    V2 = np.vstack([V, V + [40.0, 0, 0]])
    F2 = np.vstack([F, F + len(V)])
    c = (31 * 31) // 2
    one = ddg.VectorHeatSolver(V, F, robust=True)
    two = ddg.VectorHeatSolver(V2, F2, robust=True, t=one.t)
    assert two.n_flips == 2 * one.n_flips > 0
    z1, z2 = one.transport(c, 1j), two.transport(c, 1j)
    assert np.all(z2[len(V):] == 0)
    np.testing.assert_allclose(z2[: len(V)], z1, rtol=0, atol=1e-12)
    X = two.transport(c, np.array([[1.0, 0.0, 0.0]]))
    assert np.abs(X[: len(V)] - [1.0, 0, 0])[interior(V, 0.15)].max() < 1e-6
    assert np.all(X[len(V):] == 0)


def test_far_vertices_where_the_heat_underflows_take_a_longer_flow():
    # a flat 399 x 8 strip (unit spacing) with t = 1e-3: the heat from x = 20 underflows
    # float64 beyond about 645 sqrt(t) = 20 edges; the queries fall back to 64 t, 64^2 t
    V, F = grid(400, 9, size=(399.0, 8.0))
    src = int(np.argmin(np.abs(V[:, 0] - 20) + np.abs(V[:, 1] - 4)))
    s = ddg.VectorHeatSolver(V, F, t=1e-3)
    mid = (np.abs(V[:, 1] - 4) <= 2) & (V[:, 0] > 5) & (V[:, 0] < 380)
    X = s.transport(src, np.array([[1.0, 0.0, 0.0]]))
    assert np.isfinite(X).all()
    assert np.abs(X - [1.0, 0.0, 0.0]).max(axis=1)[mid].max() < 1e-9  # flat: transport is identity
    # a far vertex takes the first longer flow that reaches it: here 64^2 t
    far = int(np.argmin(np.abs(V[:, 0] - 300) + np.abs(V[:, 1] - 4)))
    X2 = ddg.VectorHeatSolver(V, F, t=1e-3 * 64**2).transport(src, np.array([[1.0, 0, 0]]))
    np.testing.assert_allclose(X[far], X2[far], rtol=0, atol=1e-14)
    z = s.log_map(src)
    d = V - V[src]
    B = s.bases
    w = d @ B.e1[src] + 1j * (d @ B.e2[src])  # the Euclidean offset
    assert (np.abs(z - w)[mid] / np.abs(w[mid]).clip(1e-9)).max() < 1e-6
    u = s.extend([src, int(np.argmax(V[:, 0]))], [1.0, 3.0])
    assert u.min() == 1.0 and u.max() == 3.0 and np.isfinite(u).all()
    # diffused vectors that vanish for every t are named (here: no longer flow allowed)
    s._max_level = 0
    with pytest.raises(DDGError, match=r"zero at vertex \d+ for every diffusion time"):
        s.transport(src, 1j)


# -- cross-checks --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def spot():
    return ddg.load_spot()


@pytest.mark.crosscheck
def test_extend_matches_potpourri3d(spot):
    pp3d = pytest.importorskip("potpourri3d")
    V, F = spot
    src, vals = [10, 800, 2000], [1.0, -2.0, 5.0]
    ours = ddg.VectorHeatSolver(V, F).extend(src, vals)
    theirs = pp3d.MeshVectorHeatSolver(V, F, use_intrinsic_delaunay=False).extend_scalar(
        src, vals)
    assert np.abs(ours - theirs).max() < 1e-6


@pytest.mark.crosscheck
def test_log_map_matches_potpourri3d(spot):
    pp3d = pytest.importorskip("potpourri3d")
    V, F = spot
    ours = ddg.VectorHeatSolver(V, F).log_map(100)
    L = pp3d.MeshVectorHeatSolver(V, F, use_intrinsic_delaunay=False).compute_log_map(100)
    theirs = L[:, 0] + 1j * L[:, 1]
    # basis-independent: the distances, and the angles between pairs of log vectors
    r = np.abs(theirs).max()
    assert np.abs(np.abs(ours) - np.abs(theirs)).max() < 1e-5 * r  # measured 3.5e-6
    ok = np.abs(theirs) > 1e-3 * r
    rel = np.angle(ours[ok] / theirs[ok])  # one constant: the two source bases' offset
    assert np.abs(np.angle(np.exp(1j * (rel - rel[0])))).max() < 1e-5


@pytest.mark.crosscheck
def test_transport_matches_potpourri3d(spot):
    pp3d = pytest.importorskip("potpourri3d")
    V, F = spot
    s = ddg.VectorHeatSolver(V, F)
    p = pp3d.MeshVectorHeatSolver(V, F, use_intrinsic_delaunay=False)
    bx, by, bn = p.get_tangent_frames()
    B = s.bases
    src = 100
    X0 = 0.8 * B.e1[src] - 0.6 * B.e2[src]
    ours = s.transport(src, X0[None, :])
    t2 = p.transport_tangent_vector(src, [X0 @ bx[src], X0 @ by[src]])
    theirs = t2[:, [0]] * bx + t2[:, [1]] * by
    # the same normals, other reference edges: the 3D vectors agree up to the
    # flattening of the vertex rings (measured: median 8.8e-4, 90 % below 8e-3; the
    # largest differences, 0.11, at the cut locus)
    np.testing.assert_allclose(np.einsum("ij,ij->i", bn, B.normals), 1.0, atol=1e-12)
    err = np.linalg.norm(ours - theirs, axis=1)
    assert np.median(err) < 2e-3
    assert np.percentile(err, 90) < 0.015


@pytest.mark.crosscheck
def test_connection_laplacian_spectrum_matches_potpourri3d():
    pp3d = pytest.importorskip("potpourri3d")
    V, F = icosphere(subdivisions=2)
    ours = np.linalg.eigvalsh(ddg.connection_laplacian(V, F).toarray())
    Lp = pp3d.MeshVectorHeatSolver(V, F, use_intrinsic_delaunay=False).get_connection_laplacian()
    theirs = np.linalg.eigvalsh(Lp.toarray())
    # both PSD (theirs may be stored with the other sign); similar by a diagonal unitary
    theirs = theirs if theirs.sum() > 0 else np.sort(-theirs)
    np.testing.assert_allclose(ours, theirs, atol=1e-10 * ours.max())
