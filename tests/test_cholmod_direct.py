"""CHOLMOD called directly in cholespy's module (ddgkit._cholmod_direct)."""

from __future__ import annotations

import threading

import cholespy  # a core dependency: missing, these tests fail rather than skip
import numpy as np
import pytest
import scipy.sparse as sp

import ddgkit as ddg
from ddgkit import _cholmod_direct as cd
from ddgkit.errors import DDGError
from ddgkit.solvers import SPDSolver, _upper_triangle


def _system(sub=4, t=1e-3):
    V, F = ddg.icosphere(radius=1.0, subdivisions=sub)
    W = ddg.cotan_laplacian(V, F)
    A = ddg.mass_matrix(V, F)
    return V, sp.csr_array(A + t * W)


@pytest.fixture(scope="module")
def system():
    return _system()


def _cholespy(M):
    ip, ix, x = _upper_triangle(M)
    return cholespy.CholeskySolverD(M.shape[0], ip, ix, x, cholespy.MatrixType.CSC)


def test_the_library_loads_and_passes_its_checks():
    # cholespy is a core dependency with one CHOLMOD layout; a new cholespy that
    # bundled another CHOLMOD would fail the layout checks and land here
    assert cd.library() is not None


def test_with_cholmods_default_leaf_size_the_solve_is_bitwise_cholespys(system, monkeypatch):
    V, M = system
    monkeypatch.setattr(cd, "SMALL_ND_MAX", 0)  # leaf size 200 at every size, like cholespy
    f = cd.Factor(*_upper_triangle(M), M.shape[0])
    ref = _cholespy(M)
    b = np.ascontiguousarray(V * np.array([1.0, -2.0, 3.0]))
    x, y = np.empty_like(b), np.empty_like(b)
    f.solve(b, x)
    ref.solve(b, y)
    assert np.array_equal(x, y)


def test_small_problems_order_with_large_leaves_and_solve_to_rounding(system):
    V, M = system
    n = M.shape[0]
    f = cd.Factor(*_upper_triangle(M), n)  # 2,562 unknowns: leaf size SMALL_ND_LEAF
    assert n < cd.SMALL_ND_MAX
    b = np.ascontiguousarray(V)
    x, y = np.empty_like(b), np.empty_like(b)
    f.solve(b, x)
    _cholespy(M).solve(b, y)
    assert not np.array_equal(x, y)  # another ordering: other rounding ...
    assert np.abs(x - y).max() <= 1e-13 * np.abs(y).max()  # ... the same solution
    assert np.abs(M @ x - b).max() <= 1e-14 * np.abs(b).max()


@pytest.mark.parametrize("k", [None, 1, 2, 3, 7])
def test_shapes_of_right_hand_sides(system, k):
    V, M = system
    n = M.shape[0]
    f = cd.Factor(*_upper_triangle(M), n)
    rng = np.random.default_rng(3)
    b = rng.standard_normal(n if k is None else (n, k))
    x = np.empty_like(b)
    f.solve(b, x)
    assert x.shape == b.shape
    assert np.abs(M @ x - b).max() <= 1e-12 * np.abs(b).max()
    # every column alone gives the same answer: bitwise up to three columns (solved in
    # one pass), to rounding beyond (CHOLMOD's kernel for blocks of four rounds otherwise)
    if k is not None:
        for j in range(k):
            bj = np.ascontiguousarray(b[:, j])
            xj = np.empty_like(bj)
            f.solve(bj, xj)
            if k <= 3:
                assert np.array_equal(xj, x[:, j])
            else:
                assert np.abs(xj - x[:, j]).max() <= 1e-14 * np.abs(x[:, j]).max()


def test_the_compiled_transpose_equals_numpys(system, monkeypatch):
    V, M = system
    n = M.shape[0]
    f = cd.Factor(*_upper_triangle(M), n)
    b = np.ascontiguousarray(np.c_[V, V[:, :1] ** 2])
    a = np.linspace(0.5, 2.0, n)
    results = {}
    for kernel in (False, True):  # three columns take their own loop in the kernels
        monkeypatch.setattr(cd, "KERNEL_MIN_ROWS", 1 if kernel else 10**9)
        for k in (3, 4):
            bk = np.ascontiguousarray(b[:, :k])
            x, xs = np.empty_like(bk), np.empty_like(bk)
            f.solve(bk, x)
            assert f.solve(bk, xs, a)
            results[kernel, k] = (x, xs)
    for k in (3, 4):
        assert np.array_equal(results[False, k][0], results[True, k][0])
        assert np.array_equal(results[False, k][1], results[True, k][1])
    # and alternating the number of columns reallocates the kept buffers right: each
    # answer is bitwise the one a new factor (new buffers) gives
    for k in (2, 4, 1, 4, 3):
        bk = np.ascontiguousarray(b[:, :k])
        xk, ref = np.empty_like(bk), np.empty_like(bk)
        f.solve(bk, xk)
        cd.Factor(*_upper_triangle(M), n).solve(bk, ref)
        assert np.array_equal(xk, ref)


def test_a_negative_pivot_names_its_row():
    d = np.arange(1.0, 11.0)
    d[6] = -2.0
    M = sp.diags_array(d).tocsr()
    with pytest.raises(cd.NotPositiveDefinite, match="row 6") as info:
        cd.Factor(*_upper_triangle(M), 10)
    assert info.value.row == 6
    with pytest.raises(DDGError, match=r"not positive definite .*row 6"):
        SPDSolver(M, backend="cholmod")


def test_solve_refuses_arrays_of_another_length_or_layout(system):
    _, M = system
    n = M.shape[0]
    f = cd.Factor(*_upper_triangle(M), n)
    with pytest.raises(ValueError, match="n rows"):
        f.solve(np.ones(n - 1), np.empty(n - 1))
    b = np.ones((n, 3))
    with pytest.raises(ValueError, match="C-contiguous"):
        f.solve(np.asfortranarray(b), np.empty((n, 3)))


def test_a_layout_that_does_not_read_cholmods_defaults_is_refused(monkeypatch):
    monkeypatch.setitem(cd._DEFAULTS, "maxrank", 4)
    assert cd._open() is None
    monkeypatch.undo()
    assert cd._open() is not None


def test_without_the_direct_library_the_cholmod_backend_uses_cholespys_interface(
    system, monkeypatch
):
    V, M = system
    monkeypatch.setattr(cd, "library", lambda: None)
    s = SPDSolver(M, backend="cholmod")
    assert type(s._factor._chol).__module__.startswith("cholespy")
    x = s.solve(V)
    assert np.abs(M @ x - V).max() <= 1e-13 * np.abs(V).max()
    with pytest.raises(DDGError, match="not positive definite"):
        SPDSolver(-M, backend="cholmod")


def test_the_default_backend_factor_is_the_direct_one(system):
    _, M = system
    s = SPDSolver(M, backend="cholmod")
    assert isinstance(s._factor._chol, cd.Factor)


def test_concurrent_solves_on_one_factor_agree():
    V, M = _system(sub=5)  # 10,242 unknowns: the compiled transposes
    n = M.shape[0]
    f = cd.Factor(*_upper_triangle(M), n)
    rng = np.random.default_rng(7)
    bs = [np.ascontiguousarray(rng.standard_normal((n, 1 + i % 3))) for i in range(8)]
    ref = []
    for b in bs:
        x = np.empty_like(b)
        f.solve(b, x)
        ref.append(x)
    got: list[np.ndarray | None] = [None] * len(bs)

    def work(i):
        for _ in range(5):
            x = np.empty_like(bs[i])
            f.solve(bs[i], x)
            got[i] = x

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(bs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(np.array_equal(g, r) for g, r in zip(got, ref, strict=True))


def test_freeing_a_factor_releases_cholmods_objects(system):
    V, M = system
    f = cd.Factor(*_upper_triangle(M), M.shape[0])
    b = np.ascontiguousarray(V)
    f.solve(b, np.empty_like(b))
    L, X, Y, E = f._handles
    assert L.value and X.value and Y.value  # the factor, the kept solution and workspace
    assert not E.value  # (a simplicial solve needs no E)
    f._free()
    assert not any(h.value for h in f._handles)  # cholmod_free_* set the pointers to NULL
    assert not f._free.alive  # runs once; garbage collection will not free again


@pytest.mark.parametrize("kernel", [False, True])
@pytest.mark.parametrize("k", [None, 1, 3])
def test_a_scaled_solve_is_the_solve_of_the_scaled_right_hand_side(system, monkeypatch, k, kernel):
    V, M = system
    n = M.shape[0]
    if kernel:
        monkeypatch.setattr(cd, "KERNEL_MIN_ROWS", 1)
    f = cd.Factor(*_upper_triangle(M), n)
    a = np.linspace(0.5, 2.0, n)
    u = np.ascontiguousarray(V[:, 0] if k is None else V[:, :k])
    x, y = np.empty_like(u), np.empty_like(u)
    f.solve(u, x, a)
    f.solve(np.ascontiguousarray(a * u if k is None else a[:, None] * u), y)
    assert np.array_equal(x, y)  # the same products, so the same right-hand side


def test_the_smoothing_step_forms_its_right_hand_side_inside_the_solve(monkeypatch):
    V, F = ddg.icosphere(radius=1.0, subdivisions=5)
    V = V * (1.0 + 0.1 * np.sin(5 * V[:, :1]))
    s = ddg.ImplicitSmoothingSolver(V, F, dt=1e-3)
    assert s.solver._fused_scaling
    U = s.step(V, steps=2)
    monkeypatch.setattr(s.solver, "_fused_scaling", False)  # the product, then the solve
    assert np.array_equal(s.step(V, steps=2), U)
    # and one step solves (A + dt W) U1 = A U0
    U1 = s.step(V)
    a = ddg.mass_matrix(V, F).diagonal()
    assert np.abs(s.solver.M @ U1 - a[:, None] * V).max() <= 1e-13 * np.abs(a[:, None] * V).max()


def test_the_fused_step_still_refuses_non_finite_input_and_names_the_vertex():
    V, F = ddg.icosphere(radius=1.0, subdivisions=5)  # 10,242 vertices: the compiled kernel
    s = ddg.ImplicitSmoothingSolver(V, F, dt=1e-3)
    assert s.solver._fused_scaling
    for bad in (np.nan, np.inf, -np.inf):
        U = V.copy()
        U[4321, 2] = bad
        with pytest.raises(ddg.ParameterError, match="vertex 4321 is not finite"):
            s.step(U)
        with pytest.raises(ddg.ParameterError, match="vertex 4321 is not finite"):
            s.step(np.ascontiguousarray(U[:, 2]))
    # finite, but A U overflows (vertex areas about 12, times 1e308)
    big = ddg.ImplicitSmoothingSolver(V * 100.0, F, dt=1.0)
    U = V.copy()
    U[9, 0] = 1e308
    with pytest.raises(ddg.ParameterError, match="A U overflows"):
        big.step(U)


def test_heat_diffusion_steps_form_a_u_inside_the_solve_too(monkeypatch):
    V, F = ddg.icosphere(radius=1.0, subdivisions=5)
    h = ddg.HeatSolver(V, F, dt=1e-3)
    assert h.solver._fused_scaling
    u = np.zeros(len(V))
    u[5] = 1.0
    one, series = h.step(u, 3), h.run(np.c_[u, 2 * u], 2)
    monkeypatch.setattr(h.solver, "_fused_scaling", False)
    assert np.array_equal(h.step(u, 3), one)
    assert np.array_equal(h.run(np.c_[u, 2 * u], 2), series)
    # heat is conserved: sum(A u) is the same after every step (closed mesh)
    a = ddg.mass_matrix(V, F).diagonal()
    assert abs(a @ one - a @ u) <= 1e-13
    big = ddg.HeatSolver(V * 100.0, F, dt=1.0)
    with pytest.raises(ddg.ParameterError, match="A u overflows"):
        big.step(np.full(len(V), 1e308))


def test_any_permutation_is_a_valid_cholmod_ordering_and_a_bad_pivot_names_its_row():
    # the reuse of an ordering itself: test_solvers.py (cvxopt and cholmod alike)
    V, F = ddg.icosphere(radius=1.0, subdivisions=4)
    K = sp.csr_array(ddg.mass_matrix(V, F) + 5.0 * ddg.cotan_laplacian(V, F))
    b = np.ascontiguousarray(V)
    x = SPDSolver(K, backend="cholmod").solve(b)
    q = SPDSolver(K, backend="cholmod").ordering
    rev = SPDSolver(K, backend="cholmod", ordering=q[::-1].copy())  # a poor order, still exact
    assert np.abs(rev.solve(b) - x).max() <= 1e-12 * np.abs(x).max()
    d = np.arange(1.0, 11.0)
    d[3] = -1.0
    with pytest.raises(DDGError, match="row 3"):
        SPDSolver(sp.diags_array(d).tocsr(), backend="cholmod", ordering=np.arange(10)[::-1])
    with pytest.raises(ddg.ParameterError, match="ordering"):
        SPDSolver(K, backend="cholmod", ordering=q[:-1])


def test_mean_curvature_flow_with_cholmod_reuses_the_first_ordering(monkeypatch):
    V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    V = V * (1.0 + 0.2 * V[:, :1] ** 2)
    given = []
    init = cd.Factor.__init__

    def spy(self, *args, **kwargs):
        given.append(len(args) > 4 and args[4] is not None)
        init(self, *args, **kwargs)

    monkeypatch.setattr(cd.Factor, "__init__", spy)
    U = ddg.mean_curvature_flow(V, F, dt=1e-3, steps=4, backend="cholmod")
    assert given == [False, True, True, True]  # nested dissection once, then its order
    ref = ddg.mean_curvature_flow(V, F, dt=1e-3, steps=4, backend="superlu")
    assert np.abs(U - ref).max() <= 1e-12
