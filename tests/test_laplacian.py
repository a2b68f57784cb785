"""Tests for ddgkit.operators.laplacian and uniform (SCOPE S15, S16)."""

import functools

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import DegenerateError, MeshError, ParameterError
from ddgkit.operators import (
    cotan_laplacian,
    cotan_laplacian_intrinsic,
    d0,
    fem_stiffness_matrix,
    hodge1,
    mass_matrix,
    uniform_laplacian,
)


def relmax(M):
    return abs(M).max()


@functools.cache
def _shared(path):
    return ddg.read_mesh(path, triangulate=True)


# -- 1. by hand ---------------------------------------------------------------


def test_equilateral_triangle():
    # all angles 60 degrees: every edge weight is cot(60)/2 = 1/(2 sqrt 3)
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0]])
    W = cotan_laplacian(V, [[0, 1, 2]]).toarray()
    c = 1 / (2 * np.sqrt(3))
    np.testing.assert_allclose(W, c * np.array([[2, -1, -1], [-1, 2, -1], [-1, -1, 2]]),
                               rtol=0, atol=1e-15)


def test_edge_opposite_a_right_angle_has_zero_weight():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])  # right angle at vertex 0
    W = cotan_laplacian(V, [[0, 1, 2]])
    assert W[1, 2] == pytest.approx(0.0, abs=1e-15)
    assert W[0, 1] == pytest.approx(-0.5, rel=1e-15)


def test_3_4_5_triangle():
    # cot at corners (0, 1, 2) = (0, 3/4, 4/3): edge (1,2) gets 0, (0,2) gets 3/8, (0,1) gets 2/3
    V = [[0, 0, 0], [3, 0, 0], [0, 4, 0]]
    W = cotan_laplacian(V, [[0, 1, 2]]).toarray()
    np.testing.assert_allclose([W[0, 1], W[0, 2], W[1, 2]], [-2 / 3, -3 / 8, 0], atol=1e-15)


def test_square_of_two_triangles_has_a_zero_diagonal_weight():
    # the diagonal of a square is opposite two right angles: weight cot90 + cot90 = 0
    V = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    W = cotan_laplacian(V, [[0, 1, 2], [0, 2, 3]])
    assert W[0, 2] == pytest.approx(0.0, abs=1e-15)
    assert W[0, 1] == pytest.approx(-0.5, rel=1e-15)


def test_uniform_laplacian_by_hand():
    L = uniform_laplacian([[0, 1, 2], [0, 2, 3]], n_vertices=5).toarray()
    np.testing.assert_array_equal(L.diagonal(), [3, 2, 3, 2, 0])
    assert L[1, 3] == 0 and L[0, 2] == -1  # the shared edge counts once


# -- 3. identities, on every fixture mesh ----------------------------------------


def test_symmetric_with_constant_null_space(mesh):
    V, F = mesh
    W = cotan_laplacian(V, F)
    assert isinstance(W, sp.csr_array) and W.shape == (len(V), len(V))
    assert W.has_canonical_format
    assert relmax(W - W.T) <= 1e-14 * relmax(W)
    np.testing.assert_allclose(W @ np.ones(len(V)), 0.0, atol=1e-13 * relmax(W))


def test_fem_dec_and_cotan_routes_agree(mesh):
    V, F = mesh
    W = cotan_laplacian(V, F)
    D0 = d0(F, n_vertices=len(V))
    assert relmax(W - D0.T @ hodge1(V, F) @ D0) <= 1e-12 * relmax(W)
    assert relmax(W - fem_stiffness_matrix(V, F)) <= 1e-12 * relmax(W)


def test_extrinsic_and_intrinsic_routes_agree(mesh):
    V, F = mesh
    W = cotan_laplacian(V, F)
    W_int = cotan_laplacian_intrinsic(ddg.face_edge_lengths(V, F), F, n_vertices=len(V))
    assert relmax(W - W_int) <= 1e-12 * relmax(W)


def test_positive_semi_definite(mesh):
    V, F = mesh
    W = cotan_laplacian(V, F).toarray()
    ev = np.linalg.eigvalsh(W)
    assert ev[0] >= -1e-10 * np.abs(ev).max()
    # one zero eigenvalue per connected component (all fixtures are connected)
    assert np.sum(np.abs(ev) < 1e-10 * np.abs(ev).max()) == 1


def test_linear_precision_on_a_flat_mesh(flat_grid):
    # W annihilates linear functions at interior vertices of any planar mesh
    V, F = flat_grid
    inner = ~ddg.boundary_vertex_mask(F, n_vertices=len(V))
    W = cotan_laplacian(V, F)
    np.testing.assert_allclose((W @ V[:, :2])[inner], 0.0, atol=1e-12 * relmax(W))


def test_dirichlet_energy_of_a_linear_function_is_its_area_integral(flat_grid):
    # u = a.x on a flat domain: u^T W u = |a|^2 * area
    V, F = flat_grid
    a = np.array([0.3, -1.1, 0.0])
    u = V @ a
    assert u @ cotan_laplacian(V, F) @ u == pytest.approx(a @ a * ddg.total_area(V, F), rel=1e-12)


def test_unreferenced_vertex_has_a_zero_row():
    V = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]]
    W = cotan_laplacian(V, [[0, 1, 2]])
    assert W.shape == (4, 4) and relmax(W[[3]]) == 0


def test_uniform_laplacian_identities(mesh):
    V, F = mesh
    n = len(V)
    L = uniform_laplacian(F, n_vertices=n)
    D0 = d0(F, n_vertices=n)
    assert isinstance(L, sp.csr_array)
    assert relmax(L - D0.T @ D0) == 0
    np.testing.assert_array_equal(L @ np.ones(n), 0.0)
    assert np.linalg.eigvalsh(L.toarray())[0] >= -1e-10
    deg = np.diff(sp.csr_array(abs(D0.T) @ abs(D0)).indptr) - 1
    np.testing.assert_array_equal(L.diagonal(), deg)


# -- 2. closed form: the convention pinned by SCOPE ---------------------------------


@pytest.mark.parametrize("r", [0.5, 1.0, 3.0])
def test_mean_curvature_normal_on_a_sphere(r):
    V, F = ddg.icosphere(radius=r, subdivisions=3)
    A = ddg.vertex_areas(V, F, kind="voronoi")
    HN = (cotan_laplacian(V, F) @ V) / A[:, None]  # = 2 H N
    np.testing.assert_allclose(np.linalg.norm(HN, axis=1) / 2, 1 / r, rtol=1e-3)
    assert np.all(np.einsum("ij,ij->i", HN, V) > 0)  # outward, H > 0


def test_barycentric_mass_does_not_give_pointwise_mean_curvature():
    # STYLE 4.9: with barycentric areas the error stays at 13-15 % on an icosphere
    V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    A = ddg.vertex_areas(V, F, kind="barycentric")
    err = np.abs(np.linalg.norm(cotan_laplacian(V, F) @ V, axis=1) / A / 2 - 1).max()
    assert err > 0.05


@pytest.mark.slow
def test_mean_curvature_converges_at_second_order_on_a_sphere():
    errors = []
    for k in (2, 3, 4):
        V, F = ddg.icosphere(radius=1.0, subdivisions=k)
        HN = (cotan_laplacian(V, F) @ V) / ddg.vertex_areas(V, F, kind="voronoi")[:, None]
        errors.append(np.abs(np.linalg.norm(HN, axis=1) / 2 - 1).max())
    assert np.all(np.log2(np.divide(errors[:-1], errors[1:])) > 1.8)


def test_eigenvalues_of_the_sphere_approach_l_l_plus_1():
    # generalised eigenproblem W x = lambda A x on the unit sphere: 0, then 2 (x3), then 6 (x5).
    # The l = 2 group converges at second order from below (errors 0.51, 0.135, 0.034);
    # l = 1 is nearly exact because x, y, z are almost eigenvectors of the discrete operator.
    from scipy.linalg import eigh

    errs = []
    for k in (1, 2):
        V, F = ddg.icosphere(radius=1.0, subdivisions=k)
        ev = eigh(cotan_laplacian(V, F).toarray(), mass_matrix(V, F).toarray(), eigvals_only=True)
        assert abs(ev[0]) < 1e-12
        np.testing.assert_allclose(ev[1:4], 2.0, rtol=1e-4)
        assert np.all(ev[4:9] < 6)
        errs.append(6 - ev[4:9].max())
    assert errs[1] < 0.14 and 3.5 < errs[0] / errs[1] < 4.5


# -- 4. invariance, property-based ---------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_unchanged_by_rigid_motion_and_scaling(seed, scale):
    # cotangents are dimensionless, so W(s Q V + t) == W(V)
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=16, n_minor=8)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    W0 = cotan_laplacian(V, F)
    W1 = cotan_laplacian(scale * V @ Q.T + rng.normal(size=3), F)
    assert relmax(W1 - W0) <= 1e-9 * relmax(W0)


@pytest.mark.parametrize("s", [1e-300, 1e300])
def test_extreme_scales(s):
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    W0 = cotan_laplacian(V, F)
    W1 = cotan_laplacian(V * s, F)
    assert np.isfinite(W1.data).all()
    assert relmax(W1 - W0) <= 1e-13 * relmax(W0)


def test_vertex_relabelling_permutes_w(rng):
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    perm = rng.permutation(len(V))
    inv = np.argsort(perm)
    W = cotan_laplacian(V, F).toarray()
    W2 = cotan_laplacian(V[perm], inv[F]).toarray()
    np.testing.assert_allclose(W2, W[np.ix_(perm, perm)], atol=1e-14)


# -- shared real meshes -----------------------------------------------------------------


@pytest.mark.shared_meshes
@pytest.mark.parametrize("name", ["spot.obj", "fandisk.obj", "cow.obj", "homer.obj",
                                  "cheburashka.obj", "rocker-arm.obj", "stanford-bunny.obj"])
def test_identities_on_shared_meshes(shared_meshes_dir, name):
    V, F = _shared(str(shared_meshes_dir / name))
    n = len(V)
    W = cotan_laplacian(V, F)
    assert np.isfinite(W.data).all()
    assert relmax(W - W.T) <= 1e-14 * relmax(W)
    np.testing.assert_allclose(W @ np.ones(n), 0.0, atol=1e-12 * relmax(W))
    D0 = d0(F, n_vertices=n)
    assert relmax(W - D0.T @ hodge1(V, F) @ D0) <= 1e-12 * relmax(W)
    if ddg.triangle_inequality_violations(ddg.face_edge_lengths(V, F), F, n_vertices=n).size == 0:
        # FEM drops (rather than mollifies) zero-area faces, so compare on clean meshes.
        # Slivers cost the length route digits the cross-product route keeps: measured
        # 3e-13 on the bunny, 1e-11 on nefertiti
        assert relmax(W - fem_stiffness_matrix(V, F)) <= 1e-11 * relmax(W)
    A = mass_matrix(V, F)
    assert A.sum() == pytest.approx(ddg.total_area(V, F), rel=1e-12)
    W_int = cotan_laplacian_intrinsic(ddg.face_edge_lengths(V, F), F, n_vertices=n)
    assert relmax(W - W_int) <= 1e-12 * relmax(W)


# -- degenerate input ---------------------------------------------------------------------


def test_zero_area_face_names_the_face():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]])
    with pytest.raises(DegenerateError, match=r"face 1 .*zero area"):
        cotan_laplacian(V, [[0, 1, 3], [0, 1, 2]], degenerate="raise")


def test_degenerate_face_is_mollified_or_dropped():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]])
    F = [[0, 1, 3], [0, 1, 2]]
    W = cotan_laplacian(V, F)
    assert np.isfinite(W.data).all()
    assert relmax(W - W.T) == 0
    Wd = cotan_laplacian(V, F, degenerate="drop")
    assert relmax(Wd - cotan_laplacian(V, [[0, 1, 3]])) == 0


def test_mollified_matrix_is_the_cotan_matrix_of_the_mollified_lengths():
    # Sharp and Crane, locally: one delta added to every edge of the degenerate face,
    # so the two faces that share edge (0, 1) still agree on its length. Face 1 is
    # collinear (sides 1, 2, 1), so its slack is 0 and delta = eps = 1e-6 * its
    # longest side, 2; the healthy face's other edges keep their lengths.
    V = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]])
    F = np.array([[0, 1, 3], [0, 1, 2]])
    l = ddg.face_edge_lengths(V, F)
    lm, delta = ddg.mollify_lengths(l, F, n_vertices=4)
    assert delta == pytest.approx(1e-6 * 2, rel=1e-9)
    np.testing.assert_array_equal(lm[1], l[1] + delta)
    np.testing.assert_array_equal(lm[0], l[0] + [0, 0, delta])  # edge (0, 1) opposite corner 2
    W = cotan_laplacian(V, F)
    W_ref = ddg.cotan_laplacian_intrinsic(lm, F, n_vertices=4, degenerate="raise")
    assert relmax(W - W_ref) <= 1e-12 * relmax(W)
    # a valid metric: still PSD with constants as the null space (one zero eigenvalue)
    ev = np.linalg.eigvalsh(W.toarray())
    assert ev[0] >= -1e-9 * ev[-1] and ev[1] > 1e-9 * ev[-1]
    # the healthy face only moves by O(delta)
    W0 = cotan_laplacian(V, F[:1])
    assert abs(W[[0], [3]] - W0[[0], [3]]).max() < 1e-5


def test_repeated_vertex_face_is_finite_and_symmetric():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    W = cotan_laplacian(V, [[0, 1, 2], [0, 0, 1]])
    assert np.isfinite(W.data).all()
    np.testing.assert_allclose(W @ np.ones(3), 0.0, atol=1e-9 * relmax(W))


# -- 6. errors name the culprit ----------------------------------------------------


def test_out_of_range_index_names_the_face():
    with pytest.raises(MeshError, match=r"face 1 .*vertex 7"):
        cotan_laplacian(np.eye(3), [[0, 1, 2], [0, 2, 7]])


def test_negative_index_is_rejected_not_wrapped():
    with pytest.raises(MeshError, match=r"face 0 .*vertex -1"):
        cotan_laplacian(np.eye(3), [[0, 1, -1]])


def test_non_finite_vertex_is_named():
    with pytest.raises(MeshError, match=r"row 1"):
        cotan_laplacian([[0, 0, 0], [np.nan, 0, 0], [0, 1, 0]], [[0, 1, 2]])


def test_intrinsic_length_errors_name_the_face():
    with pytest.raises(MeshError, match=r"face 0"):
        cotan_laplacian_intrinsic([[1, 1, np.inf]], [[0, 1, 2]], n_vertices=3)
    with pytest.raises(ParameterError, match="n_vertices"):
        cotan_laplacian_intrinsic([[1, 1, 1]], [[0, 1, 2]], n_vertices="3")


def test_uniform_laplacian_errors():
    with pytest.raises(MeshError, match=r"face 0 .*vertex 3"):
        uniform_laplacian([[0, 1, 3]], n_vertices=3)
    with pytest.raises(ParameterError, match="n_vertices"):
        uniform_laplacian([[0, 1, 2]], n_vertices=-2)
