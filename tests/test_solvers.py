"""Tests for ddgkit.solvers (SPDSolver, DirichletSPDSolver)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import DDGError, ParameterError
from ddgkit.solvers import DirichletSPDSolver, SPDSolver, cholmod_available

# cholespy and cvxopt are core dependencies
BACKENDS = ["superlu", "cholmod", "cvxopt"]


def _sphere_system(t=1e-2, sub=2):
    V, F = ddg.icosphere(radius=1.0, subdivisions=sub)
    W = ddg.cotan_laplacian(V, F)
    A = ddg.mass_matrix(V, F)
    return V, F, W, A, sp.csr_array(A + t * W)


# -- by hand --------------------------------------------------------------------


@pytest.mark.parametrize("backend", BACKENDS)
def test_two_by_two_by_hand(backend):
    # [[4,1],[1,3]]^-1 = [[3,-1],[-1,4]] / 11
    M = sp.csr_array(np.array([[4.0, 1.0], [1.0, 3.0]]))
    s = SPDSolver(M, backend=backend)
    np.testing.assert_allclose(s.solve([1.0, 0.0]), [3 / 11, -1 / 11], rtol=0, atol=1e-15)
    assert s.backend == backend and s.n == 2


def test_dense_input_is_accepted():
    x = SPDSolver(np.diag([2.0, 4.0]), backend="superlu").solve([2.0, 2.0])
    np.testing.assert_allclose(x, [1.0, 0.5], rtol=0, atol=1e-15)


# -- residuals, shapes, many right-hand sides -------------------------------------


@pytest.mark.parametrize("backend", BACKENDS)
def test_residual_vector_and_matrix_rhs(backend, rng):
    *_, M = _sphere_system()
    s = SPDSolver(M, backend=backend)
    b1 = rng.normal(size=M.shape[0])
    b3 = rng.normal(size=(M.shape[0], 3))
    x1, x3 = s.solve(b1), s.solve(b3)
    assert x1.shape == b1.shape and x3.shape == b3.shape
    assert np.abs(M @ x1 - b1).max() <= 1e-12 * np.abs(b1).max()
    assert np.abs(M @ x3 - b3).max() <= 1e-12 * np.abs(b3).max()
    # columns are independent systems
    np.testing.assert_allclose(x3[:, 1], s.solve(b3[:, 1]), rtol=0, atol=1e-13)


def test_backends_agree_to_rounding(rng):
    *_, M = _sphere_system(sub=3)
    b = rng.normal(size=(M.shape[0], 2))
    x_lu = SPDSolver(M, backend="superlu").solve(b)
    x_ch = SPDSolver(M, backend="cholmod").solve(b)
    assert np.abs(x_lu - x_ch).max() <= 1e-12 * np.abs(x_lu).max()
    x_cv = SPDSolver(M, backend="cvxopt").solve(b)
    assert np.abs(x_cv - x_ch).max() <= 1e-12 * np.abs(x_lu).max()


def test_auto_backend_choice():
    s = SPDSolver(sp.eye_array(3, format="csr"))
    assert s.backend == "cholmod" and cholmod_available()


def test_attributes_are_read_only():
    *_, M = _sphere_system()
    s = SPDSolver(M, backend="superlu")
    with pytest.raises(AttributeError):
        s.M = M  # type: ignore[misc]
    with pytest.raises(ValueError):
        s.M.data[0] = 1.0
    o = s.ordering
    assert o is not None and np.array_equal(np.sort(o), np.arange(M.shape[0]))
    o[0] = -5  # a copy: the solver keeps its own
    assert s.ordering[0] != -5


def test_input_matrix_not_modified():
    *_, M = _sphere_system()
    before = M.copy()
    SPDSolver(M, nullspace="none")
    assert abs(M - before).max() == 0


# -- reuse of the elimination order ------------------------------------------------


def test_reused_ordering_gives_the_same_solution(rng):
    V, F, W, A, M = _sphere_system()
    first = SPDSolver(M, backend="superlu")
    second = SPDSolver(sp.csr_array(A + 5.0 * W), backend="superlu", ordering=first.ordering)
    ref = SPDSolver(sp.csr_array(A + 5.0 * W), backend="superlu")
    b = rng.normal(size=len(V))
    np.testing.assert_allclose(second.solve(b), ref.solve(b), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(second.ordering, first.ordering)


def test_bad_ordering_is_refused():
    with pytest.raises(ParameterError, match="ordering"):
        SPDSolver(sp.eye_array(3, format="csr"), backend="superlu", ordering=[0, 0, 1])
    with pytest.raises(ParameterError, match="ordering"):
        SPDSolver(sp.eye_array(3, format="csr"), backend="superlu", ordering=[0, 1])


# -- the constant null space of W ----------------------------------------------------


@pytest.mark.parametrize("backend", BACKENDS)
def test_nullspace_constant_on_closed_mesh(backend, rng):
    V, F, W, A, _ = _sphere_system()
    a = A.diagonal()
    s = SPDSolver(W, nullspace="constant", weights=a, backend=backend)
    b = rng.normal(size=len(V))
    x = s.solve(b)
    b_proj = b - b.mean()
    assert np.abs(W @ x - b_proj).max() <= 1e-10 * np.abs(b).max()
    assert abs(a @ x) <= 1e-12 * np.abs(x).max() * a.sum()  # zero mean integral
    assert s.pinned.tolist() == [0] and np.all(s.components == 0)


def test_nullspace_constant_per_component(rng):
    # two disjoint spheres: one pinned vertex and one zero mean in each
    V1, F1 = ddg.icosphere(radius=1.0, subdivisions=1)
    V = np.vstack([V1, V1 + 5.0])
    F = np.vstack([F1, F1 + len(V1)])
    W = ddg.cotan_laplacian(V, F)
    s = SPDSolver(W, nullspace="constant", backend="superlu")
    assert s.pinned.tolist() == [0, len(V1)]
    b = rng.normal(size=(len(V), 2))
    x = s.solve(b)
    half = len(V1)
    for sl in (slice(0, half), slice(half, None)):
        np.testing.assert_allclose(x[sl].mean(axis=0), 0.0, atol=1e-13)
        bp = b[sl] - b[sl].mean(axis=0)
        assert np.abs((W @ x)[sl] - bp).max() <= 1e-10


def test_nullspace_constant_needs_zero_row_sums():
    *_, M = _sphere_system()
    with pytest.raises(ParameterError, match="row 0 sums"):
        SPDSolver(M, nullspace="constant")


def test_weights_only_with_nullspace():
    with pytest.raises(ParameterError, match="weights"):
        SPDSolver(sp.eye_array(2, format="csr"), weights=[1.0, 1.0])


# -- failures with clear messages -----------------------------------------------------


@pytest.mark.parametrize("backend", BACKENDS)
def test_singular_laplacian_without_nullspace_raises(backend):
    _, _, W, *_ = _sphere_system()
    with pytest.raises(DDGError, match="singular|not positive definite"):
        SPDSolver(W, backend=backend)


@pytest.mark.parametrize("backend", BACKENDS)
def test_indefinite_raises(backend):
    _, _, W, A, _ = _sphere_system()
    with pytest.raises(DDGError, match="indefinite|not positive definite"):
        SPDSolver(sp.csr_array(W - 3.0 * A), backend=backend)


def test_indefinite_names_a_row():
    M = sp.diags_array([1.0, 2.0, -3.0, 4.0], dtype=np.float64, format="csr")
    with pytest.raises(DDGError, match="row 2") as info:
        SPDSolver(M, backend="superlu")
    assert info.value.index == 2


def test_non_square_raises():
    with pytest.raises(ParameterError, match="square"):
        SPDSolver(sp.csr_array(np.ones((2, 3))))


def test_non_symmetric_raises():
    with pytest.raises(ParameterError, match="not symmetric"):
        SPDSolver(sp.csr_array(np.array([[2.0, 1.0], [0.0, 2.0]])))


def test_non_finite_raises():
    with pytest.raises(ParameterError, match="row 1"):
        SPDSolver(sp.csr_array(np.array([[2.0, 0.0], [0.0, np.nan]])))


def test_bad_rhs_raises():
    s = SPDSolver(sp.eye_array(3, format="csr"))
    with pytest.raises(ParameterError, match="3 rows"):
        s.solve(np.ones(4))
    with pytest.raises(ParameterError, match="vertex 1"):
        s.solve([0.0, np.inf, 0.0])


def test_unknown_backend_lists_choices():
    with pytest.raises(ParameterError, match="superlu"):
        SPDSolver(sp.eye_array(2, format="csr"), backend="pardiso")


# -- Dirichlet ------------------------------------------------------------------------


@pytest.mark.parametrize("backend", BACKENDS)
def test_dirichlet_linear_precision_on_flat_grid(backend, flat_grid):
    # W reproduces linear functions: pin the boundary to x + 2y, the harmonic
    # interpolant is x + 2y at every interior vertex
    V, F = flat_grid
    W = ddg.cotan_laplacian(V, F)
    bnd = np.flatnonzero(ddg.boundary_vertex_mask(F, n_vertices=len(V)))
    g = V[:, 0] + 2 * V[:, 1]
    s = DirichletSPDSolver(W, bnd, backend=backend)
    x = s.solve(np.zeros(len(V)), g[bnd])
    np.testing.assert_allclose(x, g, rtol=0, atol=1e-12)
    X = s.solve(np.zeros((len(V), 2)), V[bnd, :2])  # both coordinates at once
    np.testing.assert_allclose(X, V[:, :2], rtol=0, atol=1e-12)


def test_dirichlet_is_the_constrained_minimiser(rng):
    # the free rows of M x = b hold, the fixed rows hold the values
    V, F, W, A, M = _sphere_system()
    fixed = np.array([3, 7, 11])
    s = DirichletSPDSolver(W, fixed)
    b = rng.normal(size=len(V))
    x = s.solve(b, [1.0, -2.0, 0.5])
    np.testing.assert_allclose(x[fixed], [1.0, -2.0, 0.5], rtol=0, atol=0)
    assert np.abs((W @ x - b)[s.free]).max() <= 1e-10
    assert s.free.size + s.fixed.size == len(V)


def test_dirichlet_errors():
    L = sp.csr_array(np.array([[1.0, -1, 0], [-1, 2, -1], [0, -1, 1]]))
    with pytest.raises(ParameterError, match="vertex 5"):
        DirichletSPDSolver(L, [5])
    with pytest.raises(ParameterError, match="every unknown"):
        DirichletSPDSolver(L, [0, 1, 2])
    s = DirichletSPDSolver(L, [0])
    with pytest.raises(ParameterError, match="fixed_values"):
        s.solve(np.zeros(3), [1.0, 2.0])
    with pytest.raises(ParameterError, match="fixed_values"):
        s.solve(np.zeros(3), np.nan)


def test_dirichlet_one_value_per_fixed_unknown_is_broadcast_over_columns():
    # c == k == 2: a (c,) vector still means one value per fixed unknown
    L = sp.csr_array(np.array([[1.0, -1, 0], [-1, 2, -1], [0, -1, 1]]))
    s = DirichletSPDSolver(L, [0, 2])
    X = s.solve(np.zeros((3, 2)), [0.0, 2.0])
    np.testing.assert_allclose(X, [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]], atol=1e-14)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 40), k=st.integers(1, 4))
def test_random_spd_systems_are_solved(seed, n, k):
    # M = B B^T + n I is SPD and well conditioned; both backends solve it to rounding
    rng = np.random.default_rng(seed)
    B = sp.random_array((n, n), density=0.2, rng=rng)
    M = sp.csr_array(B @ B.T + n * sp.eye_array(n))
    b = rng.normal(size=(n, k))
    for backend in BACKENDS:
        x = SPDSolver(M, backend=backend).solve(b)
        assert np.abs(M @ x - b).max() <= 1e-12 * max(1.0, np.abs(b).max())


def test_lower_csc_is_the_lower_triangle(rng):
    from ddgkit.solvers import _lower_csc

    _, _, _, _, K = _sphere_system()
    K.sort_indices()
    ip, ix, data = _lower_csc(K)
    assert ip.dtype == np.int32 and ix.dtype == np.int32
    low = sp.csc_array((data, ix, ip), shape=K.shape)
    np.testing.assert_array_equal(low.toarray(), np.tril(K.toarray()))


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("probe", [True, False])
def test_trusted_solver_matches_the_validated_one(backend, probe, rng):
    _, _, _, _, K = _sphere_system()
    b = rng.standard_normal((K.shape[0], 3))
    full = SPDSolver(K, backend=backend)
    fast = SPDSolver(K.copy(), backend=backend, symmetry_rtol=np.inf, probe=probe)
    assert fast.backend == full.backend and fast.nullspace == "none"
    np.testing.assert_array_equal(fast.solve(b), full.solve(b))


def test_trusted_solver_with_probe_still_refuses_a_singular_matrix():
    _, _, W, *_ = _sphere_system()  # singular: constants in the null space
    with pytest.raises(DDGError, match="singular|positive definite"):
        SPDSolver(W, backend="cholmod", symmetry_rtol=np.inf, probe=True)


@pytest.mark.parametrize("backend", [b for b in BACKENDS if b != "superlu"])
@pytest.mark.parametrize("mesh_name", ["ico1", "ico2", "torus", "spot"])
def test_cholmod_refuses_a_singular_laplacian_its_residual_test_would_pass(mesh_name, backend):
    # on the 42-vertex icosphere, this torus and spot CHOLMOD factorises W (a pivot
    # rounded to +1e-15) and the probe's residual is tiny; the solution's growth
    # (5e14 and more) gives it away
    V, F = {
        "ico1": lambda: ddg.icosphere(radius=1.0, subdivisions=1),
        "ico2": lambda: ddg.icosphere(radius=1.0, subdivisions=2),
        "torus": lambda: ddg.torus(2.0, 0.7, 32, 16),
        "spot": ddg.load_spot,
    }[mesh_name]()
    W = ddg.cotan_laplacian(V, F)
    with pytest.raises(DDGError, match="singular|not positive definite"):
        SPDSolver(W, backend=backend)
    with pytest.raises(DDGError, match="singular|not positive definite"):
        SPDSolver(W, backend=backend, symmetry_rtol=np.inf, probe=True)


# -- the cvxopt backend (CHOLMOD with a reusable AMD ordering) -------------------------


@pytest.mark.parametrize("backend", ["cvxopt"])
def test_ordering_is_a_permutation_and_reusing_it_is_exact(rng, backend):
    # cvxopt: AMD (cholespy reports no ordering and takes none: see the next test)
    V, F, W, A, M = _sphere_system(sub=3)
    first = SPDSolver(M, backend=backend)
    q = first.ordering
    assert q.dtype == np.int64 and np.array_equal(np.sort(q), np.arange(len(V)))
    # the same matrix with its own ordering handed back: the same factor, bit for bit
    again = SPDSolver(M, backend=backend, ordering=q)
    np.testing.assert_array_equal(again.ordering, q)
    b = rng.normal(size=(len(V), 3))
    np.testing.assert_array_equal(again.solve(b), first.solve(b))
    # another matrix of the pattern (the heat method's W after A + tW)
    K = sp.csr_array(A + 5.0 * W)
    reused = SPDSolver(K, backend=backend, ordering=q)
    np.testing.assert_array_equal(reused.ordering, q)
    x = reused.solve(b)
    assert np.abs(K @ x - b).max() <= 1e-12 * np.abs(b).max()
    ref = SPDSolver(K, backend="superlu").solve(b)
    assert np.abs(x - ref).max() <= 1e-12 * np.abs(ref).max()
    # and the ordering does reduce fill: it is not the identity
    assert not np.array_equal(q, np.arange(len(V)))


def test_cholmod_reports_no_ordering_and_ignores_a_given_one(rng):
    V, F, W, A, M = _sphere_system(sub=2)
    s = SPDSolver(M, backend="cholmod")
    assert s.ordering is None
    q = SPDSolver(M, backend="cvxopt").ordering
    b = rng.normal(size=(len(V), 2))
    np.testing.assert_array_equal(SPDSolver(M, backend="cholmod", ordering=q).solve(b), s.solve(b))


@pytest.mark.parametrize("bad", [1, 3])
def test_cvxopt_names_the_row_of_the_failed_pivot(bad):
    d = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    d[bad] = -2.0
    with pytest.raises(DDGError, match=f"row {bad}") as info:
        SPDSolver(sp.diags_array(d, format="csr"), backend="cvxopt")
    assert info.value.index == bad


def test_cvxopt_prints_nothing_and_restores_the_callers_options(capfd):
    import cvxopt.cholmod as cm

    saved = dict(cm.options)
    cm.options.clear()
    cm.options["supernodal"] = 0  # someone's own cvxopt setting
    try:
        _, _, W, *_ = _sphere_system()
        with pytest.raises(DDGError):
            SPDSolver(W, backend="cvxopt")
        x = SPDSolver(sp.eye_array(2, format="csr") * 2.0, backend="cvxopt").solve([2.0, 4.0])
        np.testing.assert_allclose(x, [1.0, 2.0], rtol=0, atol=1e-15)
        assert cm.options == {"supernodal": 0}
    finally:
        cm.options.clear()
        cm.options.update(saved)
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_cvxopt_is_safe_from_several_threads(rng):
    # cvxopt's CHOLMOD has one workspace per process; ddgkit serialises its calls
    from concurrent.futures import ThreadPoolExecutor

    _, _, W, A, _ = _sphere_system(sub=3)
    mats = [sp.csr_array(A + t * W) for t in (1e-3, 1e-2, 1e-1, 1.0)]
    b = rng.normal(size=(A.shape[0], 2))

    def work(K):
        return [SPDSolver(K, backend="cvxopt").solve(b) for _ in range(3)]

    with ThreadPoolExecutor(4) as pool:
        got = list(pool.map(work, mats * 2))
    for K, xs in zip(mats * 2, got, strict=True):
        for x in xs:
            assert np.abs(K @ x - b).max() <= 1e-12 * np.abs(b).max()


def test_empty_and_one_dimensional_right_hand_sides_with_cvxopt():
    s = SPDSolver(sp.eye_array(3, format="csr") * 4.0, backend="cvxopt")
    assert s.solve(np.zeros((3, 0))).shape == (3, 0)
    np.testing.assert_allclose(s.solve([4.0, 8.0, 12.0]), [1.0, 2.0, 3.0], rtol=0, atol=1e-15)
    # a C-ordered (n, k) block comes back C-shaped with the right columns
    x = s.solve(np.arange(12.0).reshape(3, 4))
    np.testing.assert_allclose(x, np.arange(12.0).reshape(3, 4) / 4.0, rtol=0, atol=1e-15)
    assert x.flags.c_contiguous  # as the other backends return it


def test_auto_takes_cvxopt_only_where_factorisations_serve_few_solves():
    from ddgkit.solvers import choose_backend

    assert choose_backend("auto") == "cholmod"
    assert choose_backend("auto", few_solves=True) == "cvxopt"
    assert choose_backend("superlu", few_solves=True) == "superlu"
    assert SPDSolver(sp.eye_array(2, format="csr"), few_solves=True).backend == "cvxopt"
    with pytest.raises(ParameterError, match="cvxopt") as info:
        SPDSolver(sp.eye_array(2, format="csr"), backend="cvxopts")
    assert info.value.parameter == "backend"


# -- add_diagonal and grounding for nullspace="constant" ------------------------------


def _sym_case(seed, zeros):
    """A random symmetric CSR matrix with a full diagonal (sorted indices); ``zeros``:
    about 10 % of the entries stored as zeros."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 40))
    R = sp.random_array((n, n), density=0.3, rng=rng, format="csr")
    S = sp.csr_array(R + R.T + sp.eye_array(n))
    if zeros:
        S.data[rng.random(S.nnz) < 0.1] = 0.0
    S.sort_indices()
    return rng, n, S


@pytest.mark.parametrize("seed", range(6))
def test_add_diagonal_keeps_the_pattern_and_equals_the_sparse_sum(seed):
    from ddgkit.solvers import add_diagonal

    rng, n, S = _sym_case(seed, zeros=True)
    d = rng.standard_normal(n)
    got = add_diagonal(S, d, scale=0.3)
    # the pattern of S, stored zeros included (indices copied, not shared)
    np.testing.assert_array_equal(got.indptr, S.indptr)
    np.testing.assert_array_equal(got.indices, S.indices)
    assert not np.shares_memory(got.indices, S.indices)
    want = (0.3 * S + sp.diags_array(d)).toarray()
    np.testing.assert_array_equal(got.toarray(), want)  # the same roundings: s * 0.3 + d


def test_add_diagonal_without_a_stored_diagonal_falls_back_to_the_sum():
    from ddgkit.solvers import add_diagonal

    S = sp.csr_array(np.array([[0.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 0.0]]))
    assert S.nnz == 3  # rows 0 and 2 store no diagonal entry
    got = add_diagonal(S, [1.0, 2.0, 3.0], scale=2.0)
    np.testing.assert_array_equal(
        got.toarray(), [[1.0, 4.0, 0.0], [4.0, 4.0, 0.0], [0.0, 0.0, 3.0]]
    )
    # duplicates (not canonical) are summed, not taken for a diagonal entry each
    D = sp.csr_array((np.array([1.0, 1.0]), np.array([0, 0]), np.array([0, 2])), shape=(1, 1))
    assert add_diagonal(D, 1.0).toarray().tolist() == [[3.0]]
    with pytest.raises(ParameterError, match="square") as info:
        add_diagonal(sp.csr_array(np.ones((2, 3))), 1.0)
    assert info.value.parameter == "S"
    for bad in ([1.0, 2.0], [np.nan]):
        with pytest.raises(ParameterError, match=r"\(1,\)") as info:
            add_diagonal(D, bad)
        assert info.value.parameter == "d"
    # complex: S's phases kept, the diagonal added
    H = sp.csr_array(np.array([[2.0, 1j], [-1j, 2.0]]))
    np.testing.assert_array_equal(add_diagonal(H, 1.0, scale=2.0).toarray(),
                                  [[5.0, 2j], [-2j, 5.0]])


def test_abs_row_sums_are_the_gershgorin_radii_plus_the_diagonal():
    from ddgkit.solvers import abs_row_sums

    H = sp.csr_array(np.array([[2.0, 3j, 0], [-3j, -1.0, 4.0], [0, 4.0, 0]]))
    np.testing.assert_array_equal(abs_row_sums(H), [5.0, 8.0, 4.0])
    lam = np.linalg.eigvalsh(H.toarray())
    assert np.abs(lam).max() <= abs_row_sums(H).max()
    assert abs_row_sums(sp.csr_array((0, 0))).shape == (0,)


def test_grounding_doubles_one_diagonal_per_component_and_solves_the_laplacian(rng):
    """Two pieces: their first vertices' diagonals are doubled, the pattern is W's, and
    the solution satisfies W x = b - mean(b) per piece with zero mean per piece."""
    from ddgkit.solvers import _grounded

    V1, F1 = ddg.icosphere(radius=1.0, subdivisions=1)
    V = np.vstack([V1, V1 + 3.0])
    F = np.vstack([F1, F1 + len(V1)])
    W = ddg.cotan_laplacian(V, F)
    s = SPDSolver(W, nullspace="constant", backend="superlu")
    first = s.pinned
    K = _grounded(sp.csr_array(W), first)
    np.testing.assert_array_equal(K.indices, W.indices)
    dk = K.diagonal() - W.diagonal()
    np.testing.assert_array_equal(np.flatnonzero(dk), first)
    np.testing.assert_allclose(dk[first], W.diagonal()[first], rtol=0, atol=0)
    b = rng.standard_normal(len(V))
    lab = s.components
    for backend in BACKENDS:
        x = SPDSolver(W, nullspace="constant", backend=backend).solve(b)
        bp = b - (np.bincount(lab, weights=b) / np.bincount(lab))[lab]
        np.testing.assert_allclose(W @ x, bp, atol=1e-11 * np.abs(b).max())
        np.testing.assert_allclose(np.bincount(lab, weights=x), 0.0, atol=1e-12)
    # an isolated unknown (a zero row) is its own piece and is grounded with 1
    Z = sp.csr_array(sp.block_diag([sp.csr_array(W), sp.csr_array((1, 1))]))
    z = SPDSolver(Z, nullspace="constant", backend="superlu")
    assert z.pinned.tolist() == [0, len(V1), len(V)]
    assert _grounded(Z, z.pinned).diagonal()[-1] == 1.0


def test_trusted_nullspace_solver_equals_the_public_one(rng):
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    W = ddg.cotan_laplacian(V, F)
    b = rng.standard_normal(W.shape[0])
    for backend in BACKENDS:
        pub = SPDSolver(W, nullspace="constant", backend=backend)
        tr = SPDSolver(W, nullspace="constant", backend=backend, symmetry_rtol=np.inf)
        np.testing.assert_array_equal(tr.solve(b), pub.solve(b))
        assert tr.pinned.tolist() == pub.pinned.tolist() == [0]


def test_probe_growth_is_measured_on_the_jacobi_scaled_system():
    """A bilaplacian with one mollified sliver has a few rows ~1e15 times the others.

    Its unscaled growth max|M| max|x| / max|b| is about 1.5e15, beyond the singular
    bound; the Jacobi-scaled system's is about 8e3: the matrix is accepted and the
    faired surface is finite. Singular Laplacians still grow by 2e14 and more scaled
    (test above).
    """
    from ddgkit.smoothing.energy import _bilaplacian
    from ddgkit.solvers import _GROWTH_MAX

    V, F = ddg.icosphere(1.0, 5)
    a, b, _ = F[3]
    V = V.copy()
    V[a] = V[b]  # a coincident pair: face 3 is mollified into a sliver
    U = ddg.constrained_fairing(V, F, fixed=[0, 1, 2])
    assert np.isfinite(U).all() and U.shape == V.shape
    # the same matrix, unscaled growth: what the probe measured before
    W = ddg.cotan_laplacian(V, F)
    aa = ddg.mass_matrix(V, F).diagonal()
    K = _bilaplacian(W, aa)
    keep = np.setdiff1d(np.arange(len(V)), [0, 1, 2])
    Kf = sp.csr_array(K[keep][:, keep])
    rhs = np.random.default_rng(0).standard_normal(Kf.shape[0])
    s = SPDSolver(Kf, backend="cvxopt", symmetry_rtol=np.inf)
    x = s.solve(rhs)
    unscaled = float(abs(Kf).max()) * float(np.abs(x).max()) / float(np.abs(rhs).max())
    assert unscaled > _GROWTH_MAX


def test_one_component_nullspace_shortcut_is_the_general_route(rng):
    """nullspace="constant" on one piece (sum and dot) against the bincount route."""
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    W = ddg.cotan_laplacian(V, F)
    w = rng.random(W.shape[0]) + 0.5
    s = SPDSolver(W, nullspace="constant", weights=w)
    assert s._ncomp == 1
    b = rng.standard_normal((W.shape[0], 2))
    got = s.solve(b)
    s._ncomp = 2  # the general route: a second, empty component
    s._counts = np.append(s._counts, 1.0)
    s._wsum = np.append(s._wsum, 1.0)
    ref = s.solve(b)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-13 * np.abs(ref).max())
    np.testing.assert_allclose(w @ got, 0.0, atol=1e-12 * np.abs(got).max() * w.sum())
    bb = b - b.mean(axis=0)
    np.testing.assert_allclose(W @ got, bb, rtol=0, atol=1e-10 * np.abs(bb).max())


def test_check_finite_false_skips_only_the_finiteness_check(rng):
    *_, M = _sphere_system()
    s = SPDSolver(M)
    b = rng.standard_normal((M.shape[0], 3))
    np.testing.assert_array_equal(s.solve(b, check_finite=False), s.solve(b))
    bad = b.copy()
    bad[5, 1] = np.nan
    with pytest.raises(ParameterError, match="vertex 5"):
        s.solve(bad)
    assert np.isnan(s.solve(bad, check_finite=False)).any()  # the caller's choice, as scipy's
    with pytest.raises(ParameterError, match="rows"):  # the shape is checked either way
        s.solve(b[:-1], check_finite=False)


# -- complex Hermitian matrices (the vector heat method's A + tL) ------------------------


def _connection_system(sub=2, t=1e-2):
    # A + tL on an icosphere: Hermitian positive definite, genuinely complex
    V, F = ddg.icosphere(radius=1.0, subdivisions=sub)
    L = ddg.connection_laplacian(V, F)
    A = ddg.mass_matrix(V, F)
    return sp.csr_array(A.astype(np.complex128) + t * L)


def test_two_by_two_hermitian_by_hand():
    # [[2, i], [-i, 2]]^-1 = [[2, -i], [i, 2]] / 3
    H = sp.csr_array(np.array([[2.0, 1j], [-1j, 2.0]]))
    for backend in BACKENDS:
        x = SPDSolver(H, backend=backend).solve([1.0, 0.0])
        np.testing.assert_allclose(x, [2 / 3, 1j / 3], rtol=0, atol=1e-15)


@pytest.mark.parametrize("backend", BACKENDS)
def test_complex_hermitian_solves_match_dense(backend):
    M = _connection_system()
    assert np.abs(M.imag).max() > 1e-3  # a complex matrix, not a real one in disguise
    rng = np.random.default_rng(4)
    b = rng.standard_normal((M.shape[0], 3)) + 1j * rng.standard_normal((M.shape[0], 3))
    ref = np.linalg.solve(M.toarray(), b)
    s = SPDSolver(M, backend=backend)
    x = s.solve(b)
    assert x.dtype == np.complex128 and s.backend == backend
    np.testing.assert_allclose(x, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    np.testing.assert_allclose(s.solve(b[:, 1], check_finite=False), ref[:, 1],
                               rtol=0, atol=1e-12 * np.abs(ref).max())
    # a real right-hand side is a complex one with zero imaginary part
    np.testing.assert_allclose(s.solve(b.real), np.linalg.solve(M.toarray(), b.real),
                               rtol=0, atol=1e-12 * np.abs(ref).max())


def test_complex_auto_takes_cvxopt_and_pickles():
    import pickle

    M = _connection_system()
    s = SPDSolver(M)
    assert s.backend == "cvxopt"
    b = np.exp(1j * np.arange(M.shape[0]))
    s2 = pickle.loads(pickle.dumps(s))
    np.testing.assert_array_equal(s2.solve(b), s.solve(b))


@pytest.mark.parametrize("backend", BACKENDS)
def test_complex_indefinite_is_refused(backend):
    # eigenvalues 1 +- 2 of [[1, 2i], [-2i, 1]]
    H = sp.csr_array(np.array([[1.0, 2j], [-2j, 1.0]]))
    with pytest.raises(DDGError, match="not positive definite|indefinite|singular"):
        SPDSolver(H, backend=backend)


def test_complex_errors_name_the_problem():
    with pytest.raises(ParameterError, match="not Hermitian"):
        SPDSolver(sp.csr_array(np.array([[1.0, 0.5j], [0.5j, 1.0]])))
    with pytest.raises(ParameterError, match="needs a real matrix"):
        SPDSolver(sp.csr_array(np.array([[1.0, 0.5j], [-0.5j, 1.0]])), nullspace="constant")
    s = SPDSolver(sp.csr_array(np.array([[1.0, 0.5j], [-0.5j, 1.0]])))
    with pytest.raises(ParameterError, match="row 1 is not finite"):
        s.solve([1.0, np.nan * 1j])
    with pytest.raises(ParameterError, match="2 rows"):
        s.solve([1.0, 2.0, 3.0])
    with pytest.raises(ParameterError, match="numbers"):
        s.solve(["a", "b"])
    assert SPDSolver(sp.csr_array((0, 0), dtype=np.complex128)).solve(np.zeros(0)).dtype == (
        np.complex128)


def test_real_embedding_solves_the_same_system():
    M = _connection_system(sub=1)
    R = ddg.real_embedding(M)
    n = M.shape[0]
    assert R.shape == (2 * n, 2 * n) and abs(R - R.T).max() == 0
    b = np.exp(0.3j * np.arange(n))
    rb = np.empty(2 * n)
    rb[0::2], rb[1::2] = b.real, b.imag
    y = np.linalg.solve(R.toarray(), rb)
    x = np.linalg.solve(M.toarray(), b)
    np.testing.assert_allclose(y[0::2] + 1j * y[1::2], x, rtol=0, atol=1e-13)
    assert np.linalg.eigvalsh(R.toarray()).min() > 0
