"""ddgkit's own solves with cvxopt's supernodal CHOLMOD factor (ddgkit._cholmod_factor)."""

from __future__ import annotations

import ctypes

import numpy as np
import pytest
import scipy.sparse as sp

import ddgkit as ddg
from ddgkit import _cholmod_factor as cf
from ddgkit._kernels import cholesky as kc
from ddgkit.errors import DDGError
from ddgkit.solvers import SPDSolver, _Factor


def _system(sub=4, t=1e-3):
    V, F = ddg.icosphere(radius=1.0, subdivisions=sub)
    W = ddg.cotan_laplacian(V, F)
    A = ddg.mass_matrix(V, F)
    return V, F, W, A, sp.csr_array(A + t * W)


@pytest.fixture(scope="module")
def system():
    return _system()


@pytest.fixture(scope="module")
def factor(system):
    M = system[-1]
    f = _Factor(M, "cvxopt", None, probe=False)
    sn = cf.SupernodalFactor.read(f._cvx, f.n)
    assert sn is not None
    return M, f, sn


def _cvxopt_solve(f, b):
    import cvxopt

    from ddgkit.solvers import _cvxopt_cholmod

    B = cvxopt.matrix(np.asfortranarray(np.reshape(b, (f.n, -1)), dtype=np.float64))
    with _cvxopt_cholmod() as cm:
        cm.solve(f._cvx, B)
    return np.array(B).reshape(np.shape(b))


def test_the_factor_is_read_in_place_with_many_supernodes(factor):
    M, f, sn = factor
    n = M.shape[0]
    assert sn.n == n == 2562
    nsuper = sn.sup.shape[0] - 1
    assert 50 < nsuper < n  # a real supernodal factor, not one dense block
    assert not sn.Lx.flags.writeable and not sn.perm.flags.writeable
    # L L^T = P M P^T, rebuilt from the viewed arrays (lower trapezoids only)
    rows, cols, vals = [], [], []
    for S in range(nsuper):
        c0, c1 = sn.sup[S], sn.sup[S + 1]
        nr = sn.pi[S + 1] - sn.pi[S]
        ri = sn.ss[sn.pi[S] : sn.pi[S + 1]]
        block = sn.Lx[sn.px[S] : sn.px[S] + nr * (c1 - c0)].reshape(c1 - c0, nr).T
        for j in range(c1 - c0):
            rows.append(ri[j:])
            cols.append(np.full(nr - j, c0 + j))
            vals.append(block[j:, j])
    L = sp.csr_array(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    )
    PMP = M[sn.perm][:, sn.perm]
    err = abs(L @ L.T - PMP).max()
    assert err <= 1e-13 * abs(M).max()


@pytest.mark.parametrize("shape", [(), (1,), (2,), (3,), (5,), (6,)])
def test_solves_equal_cvxopts_to_rounding(factor, rng, shape):
    M, f, sn = factor
    b = rng.normal(size=(M.shape[0], *shape))
    x = sn.solve(b)
    ref = _cvxopt_solve(f, b)
    assert x.shape == b.shape
    assert np.abs(x - ref).max() <= 1e-13 * np.abs(ref).max()
    assert np.abs(M @ x - b).max() <= 1e-12 * np.abs(b).max()


def test_fortran_ordered_and_integer_right_hand_sides(factor, rng):
    M, f, sn = factor
    b = np.asfortranarray(rng.integers(-5, 6, size=(M.shape[0], 3)))
    x = sn.solve(b)
    ref = _cvxopt_solve(f, b.astype(float))
    assert x.dtype == np.float64 and x.flags.c_contiguous
    assert np.abs(x - ref).max() <= 1e-13 * np.abs(ref).max()


def test_reach_is_the_union_of_the_paths_to_the_root(factor):
    _, _, sn = factor
    nsuper = sn.sup.shape[0] - 1
    mark = np.zeros(nsuper, dtype=np.bool_)
    cols = np.array([5, 900, 2000], dtype=np.int64)
    got = kc.reach(sn.parent, sn.col_super, cols, mark)
    assert not mark.any()  # handed back cleared
    expect = set()
    for c in cols:
        S = int(sn.col_super[c])
        while S >= 0:
            expect.add(S)
            S = int(sn.parent[S])
    assert got.tolist() == sorted(expect)
    assert len(expect) < nsuper // 2  # a path, not the whole tree
    # every supernode's parent comes later (the order the forward solve needs)
    has = sn.parent >= 0
    assert (sn.parent[has] > np.flatnonzero(has)).all()
    assert (sn.parent == -1).sum() >= 1


@pytest.mark.parametrize("sources", [[0], [17, 2400], list(range(0, 2562, 200))])
def test_the_path_only_forward_solve_is_bitwise_the_full_one(factor, sources):
    M, f, sn = factor
    n = M.shape[0]
    b = np.zeros(n)
    b[sources] = np.linspace(1.0, 2.0, len(sources))
    Y_full = np.ascontiguousarray(b[sn.perm][None, :])
    Y_path = Y_full.copy()
    w = np.empty(sn._wmax)
    kc.forward(sn.sup, sn.pi, sn.px, sn.ss, sn.Lx, sn.rdiag, Y_full, w, sn._all)
    nz = np.flatnonzero(Y_path[0])
    todo = kc.reach(sn.parent, sn.col_super, nz, np.zeros(sn._all.size, dtype=np.bool_))
    assert todo.size < sn._all.size
    kc.forward(sn.sup, sn.pi, sn.px, sn.ss, sn.Lx, sn.rdiag, Y_path, w, todo)
    np.testing.assert_array_equal(Y_path, Y_full)
    # the three-at-a-time kernel too (a source per column)
    B3 = np.zeros((3, n))
    for q, v in enumerate(sources[:3]):
        B3[q, v] = 1.0 + q
    B3 = np.ascontiguousarray(B3[:, sn.perm])
    full3, path3 = B3.copy(), B3.copy()
    w3 = np.empty((3, sn._wmax))
    kc.forward3(sn.sup, sn.pi, sn.px, sn.ss, sn.Lx, sn.rdiag, full3, 0, w3, sn._all)
    nz3 = np.flatnonzero(path3.any(axis=0))
    todo3 = kc.reach(sn.parent, sn.col_super, nz3, np.zeros(sn._all.size, dtype=np.bool_))
    kc.forward3(sn.sup, sn.pi, sn.px, sn.ss, sn.Lx, sn.rdiag, path3, 0, w3, todo3)
    np.testing.assert_array_equal(path3, full3)
    # and solve() takes that route for such a right-hand side, with cvxopt's answer
    x = sn.solve(b)
    ref = _cvxopt_solve(f, b)
    assert np.abs(x - ref).max() <= 1e-13 * np.abs(ref).max()


def test_gather_counts_non_zero_rows_and_scatter_inverts_it(factor, rng):
    _, _, sn = factor
    n = sn.n
    b = np.zeros((n, 2))
    b[[3, 50, 51], 1] = 1.0
    b[50, 0] = -2.0
    Y = np.empty((2, n))
    nz = np.empty(2, dtype=np.int64)  # room for two: all are counted, two recorded
    inv = np.empty(n, dtype=np.int64)
    inv[sn.perm] = np.arange(n)
    np.testing.assert_array_equal(sn.iperm, inv)
    cnt = kc.gather_rows(b, sn.iperm, Y, nz)
    assert cnt == 3
    assert nz.tolist() == inv[[3, 50]].tolist()  # in the order of b's rows
    np.testing.assert_array_equal(Y, b[sn.perm].T)
    out = np.empty((n, 2))
    kc.scatter_rows(Y, sn.perm, out)
    np.testing.assert_array_equal(out, b)


# -- what the reader refuses ----------------------------------------------------------


_NEW_CAPSULE = ctypes.PYFUNCTYPE(
    ctypes.py_object, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_void_p
)(("PyCapsule_New", ctypes.pythonapi))


def _capsule_of(struct):
    return _NEW_CAPSULE(ctypes.addressof(struct), cf._CAPSULE_NAME, None)


def _struct_copy(f):
    ptr = cf._capsule_pointer(f._cvx)
    st = cf._CholmodFactorStruct()
    ctypes.memmove(ctypes.addressof(st), ptr, ctypes.sizeof(st))
    return st


def test_a_faithful_copy_of_the_struct_is_accepted(factor, rng):
    M, f, sn = factor
    st = _struct_copy(f)
    got = cf.SupernodalFactor._read(_capsule_of(st), f.n)
    assert got is not None
    b = rng.normal(size=f.n)
    np.testing.assert_array_equal(got.solve(b), sn.solve(b))


@pytest.mark.parametrize(
    "field, value",
    [
        ("n", 2561),
        ("minor", 100),  # a failed factorisation
        ("is_super", 0),
        ("is_ll", 0),
        ("itype", 0),  # 32-bit indices
        ("xtype", 0),  # symbolic only
        ("dtype", 4),  # single precision (CHOLMOD 5)
        ("nsuper", 0),
        ("super", None),
        ("x", None),
    ],
)
def test_a_struct_that_is_not_the_expected_factor_is_refused(factor, field, value):
    _, f, _ = factor
    st = _struct_copy(f)
    setattr(st, field, value)
    assert cf.SupernodalFactor._read(_capsule_of(st), f.n) is None


@pytest.mark.parametrize("what", ["perm", "first row", "row order", "diagonal", "px", "sup"])
def test_corrupted_arrays_are_refused(factor, what):
    _, f, sn = factor
    st = _struct_copy(f)
    if what == "perm":
        arr, field = np.array(sn.perm), "Perm"
        arr[1] = arr[0]  # not a permutation
    elif what in ("first row", "row order"):
        arr, field = np.array(sn.ss), "s"
        S = int(np.flatnonzero(np.diff(sn.pi) - np.diff(sn.sup) >= 2)[0])
        a = int(sn.pi[S] + sn.sup[S + 1] - sn.sup[S])  # first row below the columns
        if what == "first row":
            arr[sn.pi[S]] = arr[a]  # a supernode's own column replaced
        else:
            arr[a], arr[a + 1] = arr[a + 1], arr[a]
    elif what == "diagonal":
        arr, field = np.array(sn.Lx), "x"
        arr[sn.px[3]] = -1.0  # a non-positive pivot
    elif what == "px":
        arr, field = np.array(sn.px), "px"
        arr[2] += 1  # blocks that do not tile the values
    else:
        arr, field = np.array(sn.sup), "super"
        arr[-1] -= 1  # the supernodes do not cover the columns
    setattr(st, field, arr.ctypes.data)
    assert cf.SupernodalFactor._read(_capsule_of(st), f.n) is None
    del arr


def test_objects_that_are_not_cholmod_factors_are_refused():
    assert cf.SupernodalFactor._read(object(), 5) is None
    assert cf._capsule_pointer("not a capsule") is None
    other = _NEW_CAPSULE(id(object()), b"some other capsule", None)
    assert cf._capsule_pointer(other) is None  # the name must be cvxopt's
    # ctypes.pythonapi's own function objects are left as they were
    assert ctypes.pythonapi.PyCapsule_GetPointer.argtypes is None


def test_a_simplicial_factor_is_refused(system):
    import cvxopt
    import cvxopt.cholmod as cm

    M = system[-1]
    L = sp.tril(M).tocoo()
    n = M.shape[0]
    X = cvxopt.spmatrix(L.data.tolist(), L.row.tolist(), L.col.tolist(), (n, n))
    saved = dict(cm.options)
    try:
        cm.options["supernodal"] = 0
        Fs = cm.symbolic(X, uplo="L")
        cm.numeric(X, Fs)
    finally:
        cm.options.clear()
        cm.options.update(saved)
    assert cf.SupernodalFactor._read(Fs, n) is None


def test_the_self_check_passes_here_and_a_failing_one_falls_back(system, rng, monkeypatch):
    assert cf._compare_on_grid() is True
    M = system[-1]
    b = rng.normal(size=M.shape[0])
    monkeypatch.setattr(cf, "MIN_UNKNOWNS", 1)
    mine = SPDSolver(M, backend="cvxopt")
    x_mine = mine.solve(b)
    assert mine._factor._sn  # the in-place route
    monkeypatch.setattr(cf, "_CHECKED", False)  # as if the comparison had failed
    theirs = SPDSolver(M, backend="cvxopt")
    x_theirs = theirs.solve(b)
    assert theirs._factor._sn is False  # cvxopt's own solve
    assert np.abs(x_mine - x_theirs).max() <= 1e-13 * np.abs(x_theirs).max()


def test_small_factors_use_cvxopts_solve(system):
    M = system[-1]
    assert M.shape[0] < cf.MIN_UNKNOWNS
    s = SPDSolver(M, backend="cvxopt")
    s.solve(np.ones(M.shape[0]))
    assert s._factor._sn is False


def test_the_probe_still_catches_a_singular_matrix_on_the_in_place_route(system, monkeypatch):
    monkeypatch.setattr(cf, "MIN_UNKNOWNS", 1)
    W = system[2]  # closed sphere: the constants are its null space
    with pytest.raises(DDGError, match="singular|positive definite"):
        SPDSolver(W, backend="cvxopt")


def test_concurrent_solves_on_one_factor_agree(factor, rng):
    from concurrent.futures import ThreadPoolExecutor

    M, _, sn = factor
    bs = [rng.normal(size=(M.shape[0], k)) for k in (1, 3, 1, 2, 3, 1)]
    with ThreadPoolExecutor(3) as pool:
        got = list(pool.map(sn.solve, bs * 3))
    for b, x in zip(bs * 3, got, strict=True):
        np.testing.assert_array_equal(x, sn.solve(b))


def test_heat_method_distances_agree_with_superlu_on_the_in_place_route(monkeypatch):
    monkeypatch.setattr(cf, "MIN_UNKNOWNS", 1)
    V, F = ddg.icosphere(radius=1.0, subdivisions=4)
    s = ddg.HeatMethodDistanceSolver(V, F, backend="cvxopt")
    d = s.distance(0)
    assert s._heat._factor._sn and s._poisson._factor._sn
    ref = ddg.HeatMethodDistanceSolver(V, F, backend="superlu").distance(0)
    assert np.abs(d - ref).max() <= 1e-12 * ref.max()
    exact = np.arccos(np.clip(V @ V[0], -1.0, 1.0))  # great-circle distance
    assert np.abs(d - exact).mean() < 0.006 * np.pi  # 0.0042 pi measured


# -- one symbolic factor for two matrices of one pattern (the heat method's) ---------


def test_the_second_matrix_is_factorised_in_the_firsts_symbolic_factor(rng, monkeypatch):
    monkeypatch.setattr(cf, "MIN_UNKNOWNS", 1)
    _, _, W, A, M = _system()
    K = sp.csr_array(A + 5.0 * W)
    b = rng.normal(size=(M.shape[0], 2))
    first = _Factor(M, "cvxopt", None, probe=False, keep_pattern=True)
    x_before = first.solve(b)
    capsule = first._cvx
    second = _Factor(K, "cvxopt", first.ordering, probe=False, like=first)
    # the second reuses the first's factor memory; the first keeps a copy of its values
    assert second._cvx is capsule and first._cvx is None
    assert first._sn.Lx.ctypes.data != second._view().Lx.ctypes.data
    assert second._sn.sup is first._sn.sup and second._sn.ss is first._sn.ss  # one pattern
    np.testing.assert_array_equal(first.solve(b), x_before)  # bitwise, after the refactor
    for f, mat in ((first, M), (second, K)):
        ref = SPDSolver(mat, backend="superlu").solve(b)
        assert np.abs(f.solve(b) - ref).max() <= 1e-13 * np.abs(ref).max()


def test_a_refactorisation_that_fails_names_the_row_and_leaves_the_first_intact(rng, monkeypatch):
    monkeypatch.setattr(cf, "MIN_UNKNOWNS", 1)
    _, _, W, A, M = _system()
    first = _Factor(M, "cvxopt", None, probe=False, keep_pattern=True)
    b = rng.normal(size=M.shape[0])
    x_before = first.solve(b)
    bad = sp.csr_array(A - 1e3 * W)  # the same pattern, indefinite
    with pytest.raises(DDGError, match="non-positive pivot at row") as info:
        _Factor(bad, "cvxopt", first.ordering, probe=False, like=first)
    assert 0 <= info.value.index < M.shape[0]
    assert first._cvx is None  # the refactorisation was tried in its memory
    np.testing.assert_array_equal(first.solve(b), x_before)


def test_without_an_in_place_view_each_matrix_has_its_own_factor(system, rng):
    _, _, W, A, M = system
    assert M.shape[0] < cf.MIN_UNKNOWNS  # cvxopt's own solve: its values are needed
    first = _Factor(M, "cvxopt", None, probe=False, keep_pattern=True)
    second = _Factor(sp.csr_array(A + 5.0 * W), "cvxopt", first.ordering, probe=False, like=first)
    assert first._cvx is not None and second._cvx is not first._cvx
    b = rng.normal(size=M.shape[0])
    ref = SPDSolver(M, backend="superlu").solve(b)
    assert np.abs(first.solve(b) - ref).max() <= 1e-13 * np.abs(ref).max()


def test_the_heat_method_shares_one_symbolic_factor(monkeypatch):
    monkeypatch.setattr(cf, "MIN_UNKNOWNS", 1)
    V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    s = ddg.HeatMethodDistanceSolver(V, F, backend="cvxopt")
    heat, poisson = s._heat._factor, s._poisson._factor
    assert heat._cvx is None and poisson._cvx is heat._sn._capsule
    ref = ddg.HeatMethodDistanceSolver(V, F, backend="superlu")
    for src in (0, [3, 400]):
        d, dr = s.distance(src), ref.distance(src)
        assert np.abs(d - dr).max() <= 1e-12 * dr.max()


@pytest.mark.parametrize(
    "field, value", [("minor", 7), ("nsuper", 3), ("x", None), ("super", 8), ("is_super", 0)]
)
def test_the_refactorised_view_checks_that_nothing_moved(factor, field, value):
    _, f, _ = factor
    st = _struct_copy(f)
    cap = _capsule_of(st)
    view = cf.SupernodalFactor._read(cap, f.n)
    again = view.refactorised()
    assert again is not None and again.sup is view.sup
    np.testing.assert_array_equal(again.Lx, view.Lx)
    setattr(st, field, value)
    assert view.refactorised() is None


def test_the_refactorised_view_checks_the_new_diagonal(factor):
    _, f, sn = factor
    st = _struct_copy(f)
    cap = _capsule_of(st)
    view = cf.SupernodalFactor._read(cap, f.n)
    x = np.array(sn.Lx)
    x[sn.px[5]] = 0.0  # a zero pivot in the "new" values
    st.x = x.ctypes.data
    assert view.refactorised() is None
    del x


# -- two threads: two sets of whole subtrees, then the top -----------------------------


@pytest.fixture
def parallel(monkeypatch):
    monkeypatch.setattr(cf, "PARALLEL_MIN", 1)
    monkeypatch.setattr(cf, "_threads", lambda: 2)


def _fresh_view(f):
    return cf.SupernodalFactor._read(f._cvx, f.n)


def test_the_two_thread_plan_splits_the_tree_into_whole_subtrees(factor, parallel):
    _, f, _ = factor
    sn = _fresh_view(f)
    plan = sn._plan()
    assert plan is not None and plan.speedup > 1.5
    nsuper = sn.sup.shape[0] - 1
    group = np.full(nsuper, -1)
    for g, part in enumerate((plan.part_a, plan.part_b, plan.top)):
        assert np.all(np.diff(part) > 0)  # increasing: children first
        group[part] = g
    assert (group >= 0).all()  # every supernode in exactly one place
    par = sn.parent
    has = par >= 0
    # a part's supernodes have their parent in the same part or in the top; the top's
    # parents are in the top
    gp, gs = group[par[has]], group[has]
    assert ((gp == gs) | (gp == 2)).all()
    assert (group[par[has & (group == 2)]] == 2).all()
    work = np.diff(sn.pi) * np.diff(sn.sup)
    wa, wb = work[plan.part_a].sum(), work[plan.part_b].sum()
    assert 0.7 < wa / wb < 1.4  # balanced
    cols = np.repeat(np.arange(nsuper), np.diff(sn.sup))
    np.testing.assert_array_equal(plan.top_cols, np.flatnonzero(group[cols] == 2))
    np.testing.assert_array_equal(plan.b_cols, np.flatnonzero(group[cols] == 1))


@pytest.mark.parametrize("shape", [(), (3,), (4,)])
def test_two_threads_solve_as_one_to_rounding(factor, parallel, rng, shape, monkeypatch):
    M, f, _ = factor
    two = _fresh_view(f)
    assert two._plan() is not None
    monkeypatch.setattr(cf, "_threads", lambda: 1)
    one = _fresh_view(f)
    assert one._plan() is None
    b = rng.normal(size=(M.shape[0], *shape))
    x2, x1 = two.solve(b), one.solve(b)
    assert np.abs(x2 - x1).max() <= 1e-14 * np.abs(x1).max()
    np.testing.assert_array_equal(two.solve(b), x2)  # the same answer every time
    # a heat source: the path-only forward solve, then the two-thread backward one
    d = np.zeros(M.shape[0])
    d[1234] = 1.0
    assert np.abs(two.solve(d) - one.solve(d)).max() <= 1e-14 * np.abs(one.solve(d)).max()


def test_two_threads_from_several_callers_at_once(factor, parallel, rng):
    from concurrent.futures import ThreadPoolExecutor

    M, f, _ = factor
    sn = _fresh_view(f)
    bs = [rng.normal(size=(M.shape[0], k)) for k in (1, 3, 2)] * 4
    ref = [sn.solve(b) for b in bs]
    with ThreadPoolExecutor(4) as pool:
        got = list(pool.map(sn.solve, bs))
    for x, r in zip(got, ref, strict=True):
        np.testing.assert_array_equal(x, r)


_FORKED: dict = {}


def _solve_in_child(b):
    return _FORKED["view"].solve(b)


def test_the_helper_thread_is_made_again_in_a_forked_child(factor, parallel, rng):
    import multiprocessing as mp

    M, f, _ = factor
    sn = _fresh_view(f)
    b = rng.normal(size=M.shape[0])
    x = sn.solve(b)  # the parent's helper thread exists now
    _FORKED["view"] = sn  # the child inherits the factor (a capsule does not pickle)
    try:
        with mp.get_context("fork").Pool(1) as pool:  # ... but not the helper thread
            got = pool.apply_async(_solve_in_child, (b,)).get(timeout=60)
    finally:
        _FORKED.clear()
    np.testing.assert_array_equal(got, x)


@pytest.mark.parametrize("env, expect", [("1", 1), ("2", 2)])
def test_the_thread_count_follows_the_environment(monkeypatch, env, expect):
    monkeypatch.setenv("DDGKIT_SOLVE_THREADS", env)
    assert cf._threads() == expect


def test_without_a_helper_thread_both_parts_run_here(factor, parallel, rng, monkeypatch):
    M, f, _ = factor
    sn = _fresh_view(f)
    b = rng.normal(size=(M.shape[0], 3))
    x = sn.solve(b)

    class Refusing:
        def submit(self, *args):
            raise RuntimeError("cannot schedule new futures after interpreter shutdown")

    monkeypatch.setattr(cf, "_pool", lambda: Refusing())
    np.testing.assert_array_equal(sn.solve(b), x)
