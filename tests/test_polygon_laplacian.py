"""The polygon Laplacian and mass of Bunge et al. 2020 (SCOPE P5) and its applications."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

import ddgkit as ddg


def _jittered_grid(n=6, amount=0.3, seed=0):
    P = ddg.quad_grid(n, n)
    V = P.V.copy()
    inner = (V[:, 0] > 0) & (V[:, 0] < 1) & (V[:, 1] > 0) & (V[:, 1] < 1)
    rng = np.random.default_rng(seed)
    V[inner, :2] += rng.uniform(-1, 1, size=(int(inner.sum()), 2)) * amount / n
    return ddg.PolygonMesh(V, P.offsets, P.indices), inner


def _mixed_surface():
    # quads, pentagons and triangles on a bumpy closed surface: a quad sphere with a few
    # quads merged into hexagons and a few split into triangles
    P = ddg.quad_sphere(1.0, 6)
    Q = P.indices.reshape(-1, 4)
    polys = [q.tolist() for q in Q[2:]]
    polys += [[Q[0][0], Q[0][1], Q[0][2]], [Q[0][0], Q[0][2], Q[0][3]]]
    polys += [[Q[1][0], Q[1][1], Q[1][2]], [Q[1][0], Q[1][2], Q[1][3]]]
    V = P.V * (1 + 0.1 * np.sin(3 * P.V[:, :1]))
    return ddg.polygon_mesh(V, polys)


def test_equals_cotan_on_triangles():
    V, F = ddg.torus(n_major=24, n_minor=12)
    V = V + 0.01 * np.random.default_rng(5).normal(size=V.shape)
    P = ddg.polygon_mesh(V, F)
    W = ddg.polygon_laplacian(P)
    Wc = ddg.cotan_laplacian(V, F)
    assert abs(W - Wc).max() <= 1e-13 * abs(Wc).max()
    M = ddg.polygon_mass(P)
    Mb = ddg.mass_matrix(V, F, kind="barycentric")
    assert abs(M - Mb).max() <= 1e-13 * Mb.max()


def test_triangles_inside_a_polygon_mesh_enter_unchanged():
    # a mixed mesh: the triangle faces contribute exactly their cotan weights
    P = _mixed_surface()
    ops = ddg.polygon_operators(P)
    T = P.triangles()
    assert ops.F_refined.shape[0] == T.shape[0] + int(P.counts[P.counts > 3].sum())
    assert np.array_equal(ops.F_refined[:T.shape[0]], T)


@pytest.mark.parametrize("make", [lambda: ddg.quad_sphere(1.0, 5), _mixed_surface,
                                  lambda: _jittered_grid()[0]])
def test_symmetric_psd_rows_sum_to_zero(make):
    P = make()
    W = ddg.polygon_laplacian(P)
    A = W.toarray()
    assert abs(A - A.T).max() == 0.0
    scale = abs(A).max()
    assert abs(A.sum(axis=1)).max() < 1e-13 * scale * P.n_vertices ** 0.5
    ev = np.linalg.eigvalsh(A)
    assert ev.min() > -1e-12 * scale
    # constants span the kernel of a connected mesh: one zero eigenvalue only
    assert int(np.sum(ev < 1e-9 * scale)) == 1
    m = ddg.polygon_mass(P).diagonal()
    assert m.min() > 0


def test_linear_precision_on_planar_polygons():
    P, inner = _jittered_grid(8, 0.35, seed=3)
    W = ddg.polygon_laplacian(P)
    for f in (P.V[:, 0], P.V[:, 1], 2 * P.V[:, 0] - 3 * P.V[:, 1] + 1):
        assert abs((W @ f)[inner]).max() < 1e-13
    # planar general polygons (a hexagon split by a zig-zag) as well
    V = np.array([[0, 0, 0], [1, 0, 0], [2, 0.2, 0], [2.1, 1, 0], [1, 1.3, 0], [0, 1, 0],
                  [1.1, 0.6, 0], [3, 0, 0], [3, 1.2, 0], [-1, 0.5, 0]], float)
    Pg = ddg.polygon_mesh(V, [[0, 1, 6, 4, 5], [1, 2, 3, 4, 6], [2, 7, 8, 3], [0, 5, 9]])
    Wg = ddg.polygon_laplacian(Pg)
    # vertex 6 is interior
    assert abs((Wg @ V)[6]).max() < 1e-13


def test_mass_is_area_and_virtual_vertex_of_regular_polygons():
    P = ddg.quad_grid(4, 3, width=2.0, height=1.5)
    assert abs(ddg.polygon_mass(P).sum() - 3.0) < 1e-14
    k = 7
    ang = 2 * np.pi * np.arange(k) / k
    V = np.stack([np.cos(ang), np.sin(ang), 0.3 * np.ones(k)], 1)
    w = ddg.virtual_vertex_weights(ddg.polygon_mesh(V, [list(range(k))]))
    assert abs(w - 1 / k).max() < 1e-14  # the centre, by symmetry


def test_virtual_vertex_minimises_squared_area():
    rng = np.random.default_rng(7)
    k = 6
    V = rng.normal(size=(k, 3))
    P = ddg.polygon_mesh(V, [list(range(k))])
    w = ddg.virtual_vertex_weights(P)
    assert abs(w.sum() - 1) < 1e-14
    x = w @ V

    def energy(y):
        a = np.cross(V - y, np.roll(V, -1, 0) - y)
        return float((a * a).sum())

    e0 = energy(x)
    for _ in range(50):
        assert energy(x + 1e-3 * rng.normal(size=3)) > e0
    # stationary: the gradient vanishes to rounding
    g = np.array([(energy(x + h) - energy(x - h)) / 2e-6 for h in 1e-6 * np.eye(3)])
    assert abs(g).max() < 1e-6


def _order(errors):
    e = np.asarray(errors)
    return np.log2(e[:-1] / e[1:])


def test_mean_curvature_quad_sphere_converges():
    R = 2.0
    linf4, l2 = [], []
    for n in (16, 32, 64):
        P = ddg.quad_sphere(R, n)
        Hn = ddg.polygon_mean_curvature_normal(P)
        m = ddg.polygon_mass(P).diagonal()
        # outward, length 1/R
        assert np.einsum("ij,ij->i", Hn, P.V).min() > 0
        e = abs(np.linalg.norm(Hn, axis=1) - 1 / R)
        regular = np.bincount(P.indices) == 4
        linf4.append(e[regular].max())
        l2.append(np.sqrt((m * e * e).sum() / m.sum()))
    # measured (R = 1): area-weighted l2 5.8e-3, 2.6e-3, 1.2e-3 (orders 1.15, 1.09); max
    # over the valence-4 vertices 7.7e-3, 4.4e-3, 2.3e-3 (orders 0.8, 0.93). The eight
    # valence-3 cube corners keep an O(1) error of about 8 % (not asserted)
    assert l2[-1] * R < 0.0015 and min(_order(l2)) > 1.0
    assert linf4[-1] * R < 0.0025 and min(_order(linf4)) > 0.7


def test_mean_curvature_quad_torus_closed_form_order_two():
    Rm, r = 1.0, 0.4
    err = []
    for nu in (16, 32, 64):
        nv = nu // 2
        P = ddg.quad_torus(Rm, r, nu, nv)
        u = np.repeat(np.arange(nu) * 2 * np.pi / nu, nv)
        v = np.tile(np.arange(nv) * 2 * np.pi / nv, nu)
        N = np.stack([np.cos(v) * np.cos(u), np.cos(v) * np.sin(u), np.sin(v)], 1)
        H = np.einsum("ij,ij->i", ddg.polygon_mean_curvature_normal(P), N)
        Hx = (Rm + 2 * r * np.cos(v)) / (2 * r * (Rm + r * np.cos(v)))
        err.append(abs(H - Hx).max())
    # measured 4.8e-2, 1.35e-2, 3.5e-3: order 1.8, 1.96
    assert err[-1] < 4e-3
    assert min(_order(err)) > 1.7


def test_heat_distance_quad_sphere_great_circle():
    P = ddg.quad_sphere(1.0, 32)
    d = ddg.PolygonHeatSolver(P).distance(0)
    gc = np.arccos(np.clip(P.V @ P.V[0], -1, 1))
    far = gc > 0.2
    rel = abs(d - gc)[far] / gc[far]
    assert d[0] == 0.0
    assert rel.max() < 0.03  # measured 2.3 %
    assert abs(d - gc).max() < 0.035 * np.pi


def test_heat_distance_on_triangles_matches_heat_method():
    V, F = ddg.icosphere(1.0, 3)
    d = ddg.polygon_heat_distance(ddg.polygon_mesh(V, F), 0)
    d0 = ddg.heat_method_distance(V, F, 0)
    assert abs(d - d0).max() < 1e-8


def test_heat_distance_planar_grid_is_euclidean():
    P = ddg.quad_grid(30, 30)
    d = ddg.polygon_heat_distance(P, 0)
    exact = np.linalg.norm(P.V - P.V[0], axis=1)
    assert abs(d - exact).max() < 0.03 * np.sqrt(2)


@pytest.mark.crosscheck
def test_heat_distance_against_potpourri3d():
    pp3d = pytest.importorskip("potpourri3d")
    P = ddg.quad_sphere(1.0, 16)
    ours = ddg.PolygonHeatSolver(P).distance(0)
    theirs = pp3d.PolygonMeshHeatSolver(P.V, P.indices.reshape(-1, 4)).compute_distance(
        np.array([0]))
    gc = np.arccos(np.clip(P.V @ P.V[0], -1, 1))
    # the same method with different time steps; ours is the closer to the truth
    assert abs(ours - gc).max() < abs(theirs - gc).max()
    assert np.corrcoef(ours, theirs)[0, 1] > 0.995  # measured 0.998


def test_implicit_smoothing_keeps_integral_and_shrinks():
    P = ddg.quad_sphere(1.0, 8)
    rng = np.random.default_rng(0)
    u = rng.normal(size=P.n_vertices)
    m = ddg.polygon_mass(P).diagonal()
    v = ddg.polygon_implicit_smoothing(P, u, dt=0.01, steps=3)
    assert abs(m @ v - m @ u) < 1e-12 * abs(m).sum()
    W = ddg.polygon_laplacian(P)
    assert v @ (W @ v) < 0.2 * (u @ (W @ u))
    X = ddg.polygon_implicit_smoothing(P, dt=0.01)
    assert X.shape == P.V.shape and np.linalg.norm(X, axis=1).max() < 1.0


def test_errors():
    V, F = ddg.icosphere(1.0, 1)
    with pytest.raises(ddg.MeshError):
        ddg.polygon_laplacian((V, F))  # type: ignore[arg-type]
    with pytest.raises(ddg.ParameterError):
        ddg.polygon_implicit_smoothing(ddg.quad_grid(2, 2), dt=-1.0)
    with pytest.raises(ddg.ParameterError):
        ddg.PolygonHeatSolver(ddg.quad_grid(2, 2)).distance(99)
    with pytest.raises(ddg.MeshError):
        ddg.polygon_implicit_smoothing(ddg.quad_grid(2, 2), np.zeros(3), dt=1.0)


def test_prolongation_rows_are_affine():
    ops = ddg.polygon_operators(_mixed_surface())
    Pm = ops.prolongation
    assert isinstance(Pm, sp.csr_array)
    assert abs(Pm @ np.ones(Pm.shape[1]) - 1).max() < 1e-14
    n = Pm.shape[1]
    assert abs(ops.V_refined - Pm @ ops.V_refined[:n]).max() < 1e-14
