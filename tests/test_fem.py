"""Tests for ddgkit.operators.fem: hat gradients, divergence, FEM stiffness (SCOPE S15)."""

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import DegenerateError, MeshError, ParameterError
from ddgkit.operators.fem import divergence_operator, fem_stiffness_matrix, gradient_operator


def relmax(M):
    return abs(M).max()


# -- 1. by hand ---------------------------------------------------------------


def test_gradient_of_hat_on_right_triangle():
    # legs 2 (along x) and 1 (along y): grad phi_1 = (1/2, 0, 0), grad phi_2 = (0, 1, 0),
    # grad phi_0 = -(sum of the others)
    V = [[0, 0, 0], [2, 0, 0], [0, 1, 0]]
    G = gradient_operator(V, [[0, 1, 2]]).toarray()  # (3, 3): rows x, y, z
    np.testing.assert_allclose(G[:, 1], [0.5, 0, 0], atol=1e-15)
    np.testing.assert_allclose(G[:, 2], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(G[:, 0], [-0.5, -1, 0], atol=1e-15)


def test_gradient_is_tangent_and_has_length_one_over_height():
    # equilateral triangle of side 1 tilted out of the plane: |grad phi_i| = 1/h = 2/sqrt 3
    rng = np.random.default_rng(3)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0]]) @ Q.T
    G = gradient_operator(V, [[0, 1, 2]]).toarray()
    N = np.cross(V[1] - V[0], V[2] - V[0])
    np.testing.assert_allclose(np.linalg.norm(G, axis=0), 2 / np.sqrt(3), rtol=1e-14)
    np.testing.assert_allclose(N @ G, 0.0, atol=1e-15)


def test_orientation_does_not_change_the_gradient():
    V = [[0, 0, 0], [2, 0, 0], [0, 1, 0]]
    u = np.array([0.3, -1.0, 2.0])
    g0 = gradient_operator(V, [[0, 1, 2]]) @ u
    g1 = gradient_operator(V, [[0, 2, 1]]) @ u
    np.testing.assert_allclose(g0, g1, atol=1e-15)


def test_divergence_by_hand_matches_crane_formula():
    # (D X)_i = 1/2 sum cot(theta1) e1.X + cot(theta2) e2.X on a 3-4-5 triangle
    V = np.array([[0.0, 0, 0], [3, 0, 0], [0, 4, 0]])
    X = np.array([0.7, -0.2, 0.5])
    D = divergence_operator(V, [[0, 1, 2]])
    cot = ddg.corner_cotangents(V, [[0, 1, 2]])[0]
    expect = []
    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3
        e1, e2 = V[j] - V[i], V[k] - V[i]
        # angle opposite e1 (= side i->j) is at k, opposite e2 at j
        expect.append(0.5 * (cot[k] * e1 @ X + cot[j] * e2 @ X))
    np.testing.assert_allclose(D @ X, expect, rtol=1e-14, atol=1e-15)


# -- 3. identities on every fixture mesh ----------------------------------------


def test_fem_equals_cotan_and_g_t_g(mesh):
    V, F = mesh
    W = ddg.cotan_laplacian(V, F)
    K = fem_stiffness_matrix(V, F)
    G = gradient_operator(V, F)
    D = divergence_operator(V, F)
    T = sp.diags_array(np.repeat(ddg.face_areas(V, F), 3), dtype=np.float64)
    assert isinstance(K, sp.csr_array) and isinstance(G, sp.csr_array)
    assert isinstance(D, sp.csr_array)
    assert G.shape == (3 * len(F), len(V)) and D.shape == (len(V), 3 * len(F))
    assert relmax(W - K) <= 1e-12 * relmax(W)
    assert relmax(W - G.T @ T @ G) <= 1e-12 * relmax(W)
    assert relmax(W + D @ G) <= 1e-12 * relmax(W)
    assert relmax(D + G.T @ T) <= 1e-14 * relmax(D)


def test_gradient_reproduces_linear_functions(mesh):
    V, F = mesh
    a = np.array([0.3, -1.2, 0.8])
    g = (gradient_operator(V, F) @ (V @ a)).reshape(-1, 3)
    N = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    proj = a - (N @ a)[:, None] * N
    np.testing.assert_allclose(g, proj, atol=1e-12)


def test_constants_have_zero_gradient(mesh):
    V, F = mesh
    G = gradient_operator(V, F)
    np.testing.assert_allclose(G @ np.ones(len(V)), 0.0, atol=1e-12 * relmax(G))


def test_divergence_of_gradient_is_minus_w_on_a_closed_mesh():
    # integrated divergence theorem on a closed surface: sum_i (D X)_i == 0
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=24, n_minor=12)
    X = np.random.default_rng(0).normal(size=(len(F), 3))
    D = divergence_operator(V, F)
    assert abs((D @ X.ravel()).sum()) <= 1e-12 * np.abs(D @ X.ravel()).sum()


# -- 4. invariance --------------------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_gradients_scale_as_one_over_length(seed, scale):
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    u = rng.normal(size=len(V))
    g0 = (gradient_operator(V, F) @ u).reshape(-1, 3) @ Q.T
    g1 = (gradient_operator(scale * V @ Q.T + rng.normal(size=3), F) @ u).reshape(-1, 3)
    np.testing.assert_allclose(g1 * scale, g0, atol=1e-9 * np.abs(g0).max())
    K0 = fem_stiffness_matrix(V, F)
    K1 = fem_stiffness_matrix(scale * V @ Q.T, F)
    assert relmax(K1 - K0) <= 1e-9 * relmax(K0)


@pytest.mark.parametrize("s", [1e-300, 1e300])
def test_extreme_scales(s):
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    K0 = fem_stiffness_matrix(V, F)
    K1 = fem_stiffness_matrix(V * s, F)
    assert np.isfinite(K1.data).all()
    assert relmax(K1 - K0) <= 1e-13 * relmax(K0)


# -- degenerate input ------------------------------------------------------------

DEG_V = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]])
DEG_F = [[0, 1, 3], [0, 1, 2]]  # face 1 is collinear


def test_degenerate_raise_names_the_face():
    for fn in (gradient_operator, divergence_operator, fem_stiffness_matrix):
        with pytest.raises(DegenerateError, match=r"face 1 .*zero area") as info:
            fn(DEG_V, DEG_F, degenerate="raise")
        assert info.value.face == 1


@pytest.mark.parametrize("policy", ["mollify", "drop"])
def test_degenerate_faces_contribute_nothing(policy):
    G = gradient_operator(DEG_V, DEG_F, degenerate=policy)
    assert np.isfinite(G.data).all()
    assert np.abs(G.toarray()[3:6]).max() == 0.0
    K = fem_stiffness_matrix(DEG_V, DEG_F, degenerate=policy)
    K0 = fem_stiffness_matrix(DEG_V, [[0, 1, 3]])
    assert relmax(K - K0) == 0.0


def test_repeated_vertex_face_is_finite():
    G = gradient_operator(DEG_V, [[0, 1, 3], [0, 0, 1]])
    assert np.isfinite(G.data).all()


# -- errors -----------------------------------------------------------------------


def test_out_of_range_face_is_named():
    with pytest.raises(MeshError, match=r"face 1 .*vertex 7"):
        gradient_operator(np.eye(3), [[0, 1, 2], [0, 2, 7]])


def test_unknown_policy_is_rejected():
    with pytest.raises(ParameterError, match="degenerate"):
        fem_stiffness_matrix(np.eye(3), [[0, 1, 2]], degenerate="ignore")


# -- 5. convergence ---------------------------------------------------------------


def test_gradient_of_z_on_the_sphere_converges_at_first_order():
    # the surface gradient of u = z on the unit sphere is e_z - (e_z . n) n; the
    # gradient of the piecewise-linear interpolant, compared at face centroids
    # (projected to the sphere), errs by O(h), h halving per subdivision
    errors = []
    for k in (2, 3, 4):
        V, F = ddg.icosphere(radius=1.0, subdivisions=k)
        g = (gradient_operator(V, F) @ V[:, 2]).reshape(-1, 3)
        c = V[F].mean(axis=1)
        nrm = c / np.linalg.norm(c, axis=1, keepdims=True)
        exact = np.array([0.0, 0, 1]) - nrm[:, 2:3] * nrm
        errors.append(np.linalg.norm(g - exact, axis=1).max())
    rates = np.log2(np.divide(errors[:-1], errors[1:]))
    assert np.all(rates > 0.9), (errors, rates)
    assert errors[-1] < 2e-2


def test_divergence_of_any_face_field_sums_to_zero_over_the_vertices():
    # sum_i (D X)_i = -sum_f A_f X_f . sum_i grad phi_i = 0 (the hats sum to one)
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=20, n_minor=10)
    X = np.random.default_rng(3).normal(size=(len(F), 3))
    D = divergence_operator(V, F)
    assert abs((D @ X.ravel()).sum()) <= 1e-12 * np.abs(D @ X.ravel()).sum()


# -- intrinsic twins: edge lengths only -------------------------------------------------


def _intrinsic(V, F):
    l = ddg.face_edge_lengths(V, F)
    n = len(V)
    return (
        ddg.gradient_operator_intrinsic(l, F, n_vertices=n),
        ddg.divergence_operator_intrinsic(l, F, n_vertices=n),
    )


@pytest.mark.parametrize("which", ["spot", "jittered grid", "sphere"])
def test_intrinsic_operators_equal_the_extrinsic_ones_up_to_the_face_frame(which):
    V, F = {
        "spot": ddg.load_spot,
        "jittered grid": lambda: ddg.grid(9, 7, jitter=0.2, seed=3),
        "sphere": lambda: ddg.icosphere(radius=2.0, subdivisions=2),
    }[which]()
    V, F = np.asarray(V), np.asarray(F)
    Gi, Di = _intrinsic(V, F)
    Ge, De = gradient_operator(V, F), divergence_operator(V, F)
    assert Gi.shape == (2 * len(F), len(V)) and Di.shape == (len(V), 2 * len(F))
    u = np.random.default_rng(0).standard_normal(len(V))
    gi = (Gi @ u).reshape(-1, 2)
    ge = (Ge @ u).reshape(-1, 3)
    # |grad u| per face and the divergence of the gradient are frame independent
    scale = np.linalg.norm(ge, axis=1).max()
    np.testing.assert_allclose(
        np.linalg.norm(gi, axis=1), np.linalg.norm(ge, axis=1), rtol=0, atol=1e-12 * scale
    )
    di, de = Di @ gi.ravel(), De @ ge.ravel()
    np.testing.assert_allclose(di, de, rtol=0, atol=1e-12 * np.abs(de).max())
    # and -D G is the cotan matrix from the lengths
    W = ddg.cotan_laplacian_intrinsic(ddg.face_edge_lengths(V, F), F, n_vertices=len(V))
    assert abs(sp.csr_array(-Di @ Gi) - W).max() <= 1e-12 * abs(W).max()


def test_intrinsic_gradient_of_a_linear_function_on_a_plane_is_constant():
    V, F = ddg.grid(6, 5, jitter=0.25, seed=7)
    a = np.array([0.3, -1.2, 0.0])
    Gi, Di = _intrinsic(V, F)
    g = (Gi @ (V @ a)).reshape(-1, 2)
    # every face of the plane z = 0 sees the same gradient, of length |a|
    np.testing.assert_allclose(np.linalg.norm(g, axis=1), np.linalg.norm(a), rtol=1e-12)
    # in its own layout: the angle of the gradient to side 0 -> 1 is that of a
    P = V[F]
    e = P[:, 1] - P[:, 0]
    angle_e = np.arctan2(e[:, 1], e[:, 0])
    angle = np.angle(g[:, 0] + 1j * g[:, 1]) + angle_e
    np.testing.assert_allclose(np.cos(angle), a[0] / np.linalg.norm(a), atol=1e-12)
    np.testing.assert_allclose(np.sin(angle), a[1] / np.linalg.norm(a), atol=1e-12)


def test_hat_gradients_intrinsic_by_hand_and_at_extreme_scales():
    G, area = ddg.hat_gradients_intrinsic([[5.0, 4.0, 3.0]])  # right angle at corner 0
    np.testing.assert_allclose(G[0], [[-1 / 3, -1 / 4], [1 / 3, 0], [0, 1 / 4]], atol=1e-15)
    assert area.tolist() == [6.0]
    for s in (2.0**-900, 2.0**-500, 2.0**500, 3.0**200):  # l * l would under/overflow
        Gs, As = ddg.hat_gradients_intrinsic(np.array([[5.0, 4.0, 3.0]]) * s)
        np.testing.assert_allclose(Gs * s, G, rtol=1e-15, atol=0)
        if s > 2.0**-900:  # 6 * 2**-1800 is below the float64 range
            np.testing.assert_allclose(As / s / s, area, rtol=1e-15)
    with pytest.raises(MeshError, match="face 1"):
        ddg.hat_gradients_intrinsic([[1.0, 1.0, 1.0], [1.0, -1.0, 1.0]])
    with pytest.raises(MeshError, match=r"\(m, 3\)"):
        ddg.hat_gradients_intrinsic([1.0, 1.0, 1.0])


def test_intrinsic_degenerate_policies():
    l = np.array([[1.0, 1.0, 1.0], [1.0, 1.0, 2.0]])  # the second face is flat
    F = np.array([[0, 1, 2], [1, 3, 2]])
    with pytest.raises(DegenerateError) as info:
        ddg.gradient_operator_intrinsic(l, F, n_vertices=4, degenerate="raise")
    assert info.value.face == 1
    G = ddg.gradient_operator_intrinsic(l, F, n_vertices=4, degenerate="drop").toarray()
    assert np.all(G[2:] == 0) and np.abs(G[:2]).max() > 0
    D = ddg.divergence_operator_intrinsic(l, F, n_vertices=4, degenerate="drop").toarray()
    assert np.all(D[:, 2:] == 0)
    Gm = ddg.gradient_operator_intrinsic(l, F, n_vertices=4)  # mollified: finite everywhere
    assert np.isfinite(Gm.data).all() and abs(Gm[[2, 3]]).max() > 0
    with pytest.raises(ParameterError):
        ddg.gradient_operator_intrinsic(l, F, n_vertices=4, degenerate="nope")
