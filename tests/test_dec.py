"""Tests for ddgkit.operators.dec: exterior derivatives and Hodge stars (SCOPE S16)."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import DegenerateError, MeshError, ParameterError
from ddgkit.operators import (
    cotan_laplacian,
    d0,
    d1,
    hodge0,
    hodge0_intrinsic,
    hodge1,
    hodge1_intrinsic,
    hodge2,
    hodge2_intrinsic,
    mass_matrix,
    uniform_laplacian,
)


def relmax(M):
    return abs(M).max()


# -- 1. by hand ---------------------------------------------------------------


def test_d0_d1_of_two_triangles():
    F = [[0, 1, 2], [0, 2, 3]]
    # edges: (0,1) (0,2) (0,3) (1,2) (2,3)
    D0 = d0(F, n_vertices=4).toarray()
    np.testing.assert_array_equal(D0, [[-1, 1, 0, 0], [-1, 0, 1, 0], [-1, 0, 0, 1],
                                       [0, -1, 1, 0], [0, 0, -1, 1]])
    # face 0 traverses 0->1 (+), 1->2 (+), 2->0 (-); face 1: 0->2 (+), 2->3 (+), 3->0 (-)
    D1 = d1(F, n_vertices=4).toarray()
    np.testing.assert_array_equal(D1, [[1, -1, 0, 1, 0], [0, 1, -1, 0, 1]])


def test_stars_of_a_3_4_5_triangle():
    V = [[0, 0, 0], [3, 0, 0], [0, 4, 0]]
    F = [[0, 1, 2]]
    # cot at (0, 1, 2) = (0, 3/4, 4/3): edge (0,1) opposite 2 -> 2/3, (0,2) -> 3/8, (1,2) -> 0
    np.testing.assert_allclose(hodge1(V, F).diagonal(), [2 / 3, 3 / 8, 0], atol=1e-15)
    assert hodge2(V, F).diagonal().tolist() == [1 / 6]
    assert hodge2(V, F, inverse=True).diagonal().tolist() == [6.0]
    np.testing.assert_allclose(hodge0(V, F, kind="barycentric").diagonal(), 2.0, rtol=1e-15)


def test_stars_are_diagonal_csr_of_the_right_size(mesh):
    V, F = mesh
    n, e, m = len(V), len(ddg.edges(F, n_vertices=len(V))), len(F)
    for S, k in [(hodge0(V, F), n), (hodge1(V, F), e), (hodge2(V, F), m),
                 (hodge0(V, F, inverse=True), n), (hodge1(V, F, inverse=True), e),
                 (hodge2(V, F, inverse=True), m)]:
        assert isinstance(S, sp.csr_array) and S.shape == (k, k)
        assert relmax(S - sp.diags_array(S.diagonal(), dtype=np.float64)) == 0


# -- 3. identities on every fixture mesh ----------------------------------------


def test_d1_d0_is_exactly_zero(mesh):
    V, F = mesh
    D0, D1 = d0(F, n_vertices=len(V)), d1(F, n_vertices=len(V))
    assert isinstance(D0, sp.csr_array) and isinstance(D1, sp.csr_array)
    P = sp.csr_array(D1 @ D0)
    P.eliminate_zeros()
    assert P.nnz == 0
    assert (abs(D1 @ D0).max() if (D1 @ D0).nnz else 0.0) == 0
    # integer entries, two per row of d0 and three per row of d1
    assert set(np.unique(D0.data)) <= {-1.0, 1.0} and set(np.unique(D1.data)) <= {-1.0, 1.0}
    np.testing.assert_array_equal(np.diff(D0.indptr), 2)
    np.testing.assert_array_equal(np.diff(D1.indptr), 3)


CHI = {"icosphere": 2, "uv_sphere": 2, "torus": 0, "jittered_grid": 1, "cylinder": 0}


def test_euler_characteristic_from_the_operators(mesh, request):
    V, F = mesh
    D0, D1 = d0(F, n_vertices=len(V)), d1(F, n_vertices=len(V))
    n, e, m = D0.shape[1], D0.shape[0], D1.shape[0]
    assert n - e + m == CHI[request.node.callspec.params["mesh"]]
    boundary = ddg.boundary_edges(F, n_vertices=len(V))
    # every face has three sides: 3 m = 2 (interior edges) + (boundary edges)
    assert 3 * m == 2 * e - len(boundary)
    # Stokes: the columns of d1 sum to zero on interior edges (two opposite faces)
    col = np.ones(m) @ abs(D1)
    s = np.ones(m) @ D1
    interior = np.setdiff1d(np.arange(e), boundary)
    np.testing.assert_array_equal(s[interior], 0)
    np.testing.assert_array_equal(col[interior], 2)


def test_w_is_d0_t_star1_d0(mesh):
    V, F = mesh
    D0 = d0(F, n_vertices=len(V))
    W = cotan_laplacian(V, F)
    assert relmax(W - D0.T @ hodge1(V, F) @ D0) <= 1e-12 * relmax(W)
    assert relmax(uniform_laplacian(F, n_vertices=len(V)) - D0.T @ D0) == 0


def test_star0_star2_and_the_areas(mesh):
    V, F = mesh
    assert relmax(hodge0(V, F) - mass_matrix(V, F)) == 0
    assert relmax(hodge0(V, F, kind="barycentric") - mass_matrix(V, F, kind="barycentric")) == 0
    np.testing.assert_allclose(hodge2(V, F).diagonal() * ddg.face_areas(V, F), 1.0, rtol=1e-15)
    for star in (hodge0, hodge1, hodge2):
        S, Si = star(V, F), star(V, F, inverse=True)
        x = np.abs(S.diagonal())
        nz = x > 1e-14 * x.max()  # zero weights (rectangles on the torus) stay zero
        np.testing.assert_allclose((S @ Si).diagonal()[nz], 1.0, rtol=1e-14)
        np.testing.assert_array_equal(Si.diagonal()[~nz], 0.0)


def test_star1_is_dual_over_primal_length_on_an_acute_mesh():
    # icosphere triangles are acute, so the circumcentric dual edge is the segment between
    # the two circumcentres, and its length over the primal length is (cot a + cot b) / 2
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    from ddgkit.mesh.edges import edge_topology

    t = edge_topology(F, n_vertices=len(V))
    P = V[F]
    a, b = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]
    N = np.cross(a, b)
    # circumcentre: p0 + (|a|^2 b x N ... ) formula
    aa, bb = np.einsum("ij,ij->i", a, a), np.einsum("ij,ij->i", b, b)
    C = P[:, 0] + (np.cross(N, a) * bb[:, None] - np.cross(N, b) * aa[:, None]) / (
        2 * np.einsum("ij,ij->i", N, N)[:, None]
    )
    EF = ddg.edge_face_adjacency(F, n_vertices=len(V))
    E = t.E
    mid = 0.5 * (V[E[:, 0]] + V[E[:, 1]])
    dual = np.linalg.norm(C[EF[:, 0]] - mid, axis=1) + np.linalg.norm(C[EF[:, 1]] - mid, axis=1)
    primal = np.linalg.norm(V[E[:, 1]] - V[E[:, 0]], axis=1)
    np.testing.assert_allclose(hodge1(V, F).diagonal(), dual / primal, rtol=1e-12)


def test_intrinsic_twins_agree(mesh):
    V, F = mesh
    n = len(V)
    l = ddg.face_edge_lengths(V, F)
    for ext, intr in [(hodge0(V, F), hodge0_intrinsic(l, F, n_vertices=n)),
                      (hodge1(V, F), hodge1_intrinsic(l, F, n_vertices=n)),
                      (hodge2(V, F), hodge2_intrinsic(l, F, n_vertices=n)),
                      (hodge2(V, F, inverse=True),
                       hodge2_intrinsic(l, F, n_vertices=n, inverse=True))]:
        assert relmax(ext - intr) <= 1e-13 * relmax(ext)


def test_hodge_decomposition_pieces_are_orthogonal():
    # exact 1-forms d0 u and coexact ones *1^{-1} d1^T v are *1-orthogonal (on a mesh
    # whose star1 has no zero entry: there the pseudo-inverse is a true inverse)
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    n = len(V)
    rng = np.random.default_rng(2)
    D0, D1, S1 = d0(F, n_vertices=n), d1(F, n_vertices=n), hodge1(V, F)
    exact = D0 @ rng.normal(size=n)
    coexact = hodge1(V, F, inverse=True) @ (D1.T @ rng.normal(size=len(F)))
    assert abs(exact @ S1 @ coexact) <= 1e-12 * np.linalg.norm(exact) * np.linalg.norm(
        S1 @ coexact)


# -- 2. closed form: Poisson on a sphere ---------------------------------------------------


def test_poisson_with_dec_converges_on_the_sphere():
    # -Delta u = 2 z on the unit sphere is solved by u = z (+ const)
    errs = []
    for k in (2, 3):
        V, F = ddg.icosphere(radius=1.0, subdivisions=k)
        n = len(V)
        D0 = d0(F, n_vertices=n)
        W = (D0.T @ hodge1(V, F) @ D0).tocsc()
        b = hodge0(V, F) @ (2 * V[:, 2])
        u = np.zeros(n)
        u[1:] = spla.spsolve(W[1:, 1:], b[1:])
        u += V[0, 2] - u[0]
        errs.append(np.abs(u - V[:, 2]).max())
    assert errs[1] < 5e-3
    assert errs[0] / errs[1] > 3.5


# -- 4. invariance ----------------------------------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_stars_scale_with_the_dimension(seed, scale):
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    V1 = scale * V @ Q.T + rng.normal(size=3)
    np.testing.assert_allclose(hodge0(V1, F).diagonal(), scale**2 * hodge0(V, F).diagonal(),
                               rtol=1e-10)
    np.testing.assert_allclose(hodge1(V1, F).diagonal(), hodge1(V, F).diagonal(), rtol=1e-10)
    np.testing.assert_allclose(hodge2(V1, F).diagonal(), hodge2(V, F).diagonal() / scale**2,
                               rtol=1e-10)


# -- degenerate input --------------------------------------------------------------------------


def test_pseudo_inverse_keeps_zeros():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [9, 9, 9]])
    F = [[0, 1, 3], [0, 1, 2]]
    for S in (hodge0(V, F, inverse=True, degenerate="drop"),
              hodge2(V, F, degenerate="drop"), hodge2(V, F, inverse=True, degenerate="drop"),
              hodge1(V, F, inverse=True, degenerate="drop")):
        assert np.isfinite(S.data).all()
    assert hodge0(V, F, inverse=True).diagonal()[4] == 0  # unused vertex
    assert hodge2(V, F, degenerate="drop").diagonal()[1] == 0
    # a right angle gives a zero cotan weight: the inverse keeps it 0
    Vr = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    np.testing.assert_array_equal(hodge1(Vr, [[0, 1, 2]], inverse=True).diagonal()[2], 0.0)


def test_inverse_stars_keep_tiny_but_genuine_entries():
    # Regression: the pseudo-inverse used one global threshold 8 eps max|x|, so
    # next to a tiny face (area 5e-19) the unit face's *2^-1 = 1 / (1 / A) came
    # out 0 instead of 0.5, and the tiny face's vertex areas were "zero" in *0^-1.
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0],
                  [5, 5, 0], [5 + 1e-9, 5, 0], [5, 5 + 1e-9, 0]])
    F = [[0, 1, 2], [3, 4, 5]]
    A = ddg.face_areas(V, F, degenerate="raise")
    np.testing.assert_allclose(A, [0.5, 0.5e-18], rtol=1e-6)
    np.testing.assert_array_equal(hodge2(V, F, inverse=True, degenerate="raise").diagonal(), A)
    a = ddg.vertex_areas(V, F, degenerate="raise")
    np.testing.assert_allclose(hodge0(V, F, inverse=True, degenerate="raise").diagonal(),
                               1 / a, rtol=1e-15)
    l = ddg.face_edge_lengths(V, F)
    np.testing.assert_array_equal(
        hodge2_intrinsic(l, F, n_vertices=6, inverse=True, degenerate="raise").diagonal(),
        ddg.face_areas_intrinsic(l, F, n_vertices=6, degenerate="raise"))


def test_inverse_star1_threshold_is_per_edge():
    # Component 1: an angle of 90 - 1e-8 degrees opposite edge (1, 2), a genuine
    # weight cot / 2 ~ 8.7e-11. Component 2: a sliver with cotangents ~1e6. A global
    # threshold (8 eps * 5e5 ~ 9e-10) zeroed the small weight; per edge it is kept.
    t = np.radians(90 - 1e-8)
    V = np.array([[0.0, 0, 0], [1, 0, 0], [np.cos(t), np.sin(t), 0],
                  [3, 0, 0], [4, 0, 0], [3.5, 1e-6, 0]])
    F = [[0, 1, 2], [3, 4, 5]]
    s = hodge1(V, F, degenerate="raise")
    si = hodge1(V, F, inverse=True, degenerate="raise")
    E = ddg.edges(F, n_vertices=6).tolist()
    k = E.index([1, 2])
    assert s.diagonal()[k] == pytest.approx(0.5 / np.tan(t), rel=1e-6)
    assert si.diagonal()[k] == pytest.approx(1 / s.diagonal()[k], rel=1e-12)
    assert np.abs(s.diagonal()).max() > 1e5   # the sliver really is there


def test_degenerate_policies():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]])
    F = [[0, 1, 3], [0, 1, 2]]
    for star in (hodge0, hodge1, hodge2):
        assert np.isfinite(star(V, F).data).all()
        with pytest.raises(DegenerateError, match="face 1 "):
            star(V, F, degenerate="raise")


def test_repeated_vertex_face_keeps_d1_d0_zero():
    F = [[0, 1, 2], [0, 0, 3], [1, 3, 3]]
    D0, D1 = d0(F, n_vertices=4), d1(F, n_vertices=4)
    P = sp.csr_array(D1 @ D0)
    P.eliminate_zeros()
    assert P.nnz == 0


# -- 6. errors ----------------------------------------------------------------------------------


def test_errors_name_the_culprit():
    with pytest.raises(MeshError, match=r"face 1 .*vertex 3"):
        d0([[0, 1, 2], [0, 1, 3]], n_vertices=3)
    with pytest.raises(MeshError, match=r"face 0 .*vertex -2"):
        d1([[0, 1, -2]], n_vertices=3)
    with pytest.raises(ParameterError, match="n_vertices"):
        d0([[0, 1, 2]], n_vertices=None)
    with pytest.raises(ParameterError, match="kind"):
        hodge0(np.eye(3), [[0, 1, 2]], kind="circumcentric")
    with pytest.raises(MeshError, match=r"face 0"):
        hodge1_intrinsic([[1, -1, 1]], [[0, 1, 2]], n_vertices=3)
