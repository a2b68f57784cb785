"""Tests for ddgkit.geodesics.heat_method and the ``ddgkit geodesic`` CLI (SCOPE A8)."""

import argparse

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import ParameterError
from ddgkit.geodesics import (
    HeatMethodDistanceSolver,
    fast_marching_distance,
    heat_method_distance,
)


def sphere_rel(k, **kw):
    V, F = ddg.icosphere(radius=1.0, subdivisions=k)
    exact = np.arccos(np.clip(V @ V[0], -1, 1))
    m = exact > 0
    d = heat_method_distance(V, F, 0, **kw)
    return np.mean(np.abs(d - exact)[m] / exact[m])


# -- 1. by hand / closed forms ------------------------------------------------------


@pytest.mark.parametrize("robust", [True, False])
def test_equilateral_triangle(robust):
    # heat spreads symmetrically (u1 = u2), so X = -grad u / |grad u| is the unit
    # vector along the median from corner 0. X is the gradient of the linear
    # function psi = x . median, so the Poisson step returns psi exactly: the other
    # corners are at the height of the triangle, sqrt(3)/2 (not at the side length
    # 1, which the heat method cannot see on a single face)
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0]])
    d = heat_method_distance(V, [[0, 1, 2]], 0, robust=robust)
    assert d[0] == 0.0
    np.testing.assert_allclose(d[1:], np.sqrt(3) / 2, rtol=1e-12)


def test_poisson_step_sign_and_integrated_divergence_on_a_linear_field():
    # X = +e_x on every face (what a source far beyond the side x = 0 gives): the
    # Poisson step W phi = -div X with the integrated divergence (no mass matrix,
    # SCOPE erratum) is the weak form of grad phi = X, so phi = x + const exactly,
    # growing away from the source, even on a jittered (irregular) grid. A sign
    # error gives -x; an extra A on the right-hand side a field that is not linear
    V, F = ddg.grid(9, 9, jitter=0.2, seed=1)
    X = np.tile([1.0, 0.0, 0.0], (len(F), 1))
    W = ddg.cotan_laplacian(V, F)
    from ddgkit.solvers import SPDSolver

    phi = SPDSolver(W, nullspace="constant").solve(-(ddg.divergence_operator(V, F) @ X.ravel()))
    np.testing.assert_allclose(phi - phi[0], V[:, 0] - V[0, 0], atol=1e-12)


def test_sphere_antipode_is_near_pi():
    V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    d = heat_method_distance(V, F, 0)
    far = int(np.argmin(V @ V[0]))
    assert d[far] == pytest.approx(np.pi, rel=0.03)


def test_sphere_error_falls_with_refinement():
    errs = [sphere_rel(k) for k in (2, 3, 4)]
    assert errs[-1] < 0.015
    assert np.all(np.log2(np.divide(errs[:-1], errs[1:])) > 0.7), errs


def test_flat_grid_close_to_euclidean():
    V, F = ddg.grid(21, 21)
    c = 220  # the centre
    exact = np.linalg.norm(V - V[c], axis=1)
    m = exact > 0
    d = heat_method_distance(V, F, c)
    assert np.mean(np.abs(d - exact)[m] / exact[m]) < 0.04


def test_average_boundary_condition_beats_neumann_inside_a_flat_square():
    # Crane et al. 2013: the mean of the Neumann and Dirichlet heat is the most
    # accurate for an interior source near which both conditions err oppositely
    V, F = ddg.grid(31, 31)
    c = 480
    exact = np.linalg.norm(V - V[c], axis=1)
    m = exact > 0
    err = {
        bc: np.mean(np.abs(heat_method_distance(V, F, c, boundary=bc) - exact)[m] / exact[m])
        for bc in ("neumann", "average")
    }
    assert err["average"] < err["neumann"]


def test_dirichlet_refuses_a_source_on_the_boundary_average_handles_it():
    # regression: u = 0 on the rest of the boundary drains a boundary source at
    # once; at a grid corner (joined only to boundary vertices) the distance was
    # h everywhere (mean error 0.70). Dirichlet now refuses such a source; the
    # average condition keeps it free in its Dirichlet half and stays accurate
    V, F = ddg.grid(15, 15)
    with pytest.raises(ParameterError, match=r"`sources`.*vertex 0.*boundary") as info:
        heat_method_distance(V, F, [100, 0], boundary="dirichlet")
    assert info.value.vertex == 0
    exact = np.linalg.norm(V - V[0], axis=1)
    for bc in ("average", "neumann"):
        d = heat_method_distance(V, F, 0, boundary=bc)
        assert d[0] == 0.0 and np.mean(np.abs(d - exact)) < 0.02
    # an interior source is fine with Dirichlet
    c = 112
    d = heat_method_distance(V, F, c, boundary="dirichlet")
    assert np.mean(np.abs(d - np.linalg.norm(V - V[c], axis=1))) < 0.02


# -- 3. identities -------------------------------------------------------------------


def test_default_t_is_mean_edge_length_squared():
    V, F = ddg.icosphere(1.0, 2)
    solver = HeatMethodDistanceSolver(V, F)
    assert solver.t == pytest.approx(ddg.edge_lengths(V, F).mean() ** 2, rel=1e-14)
    assert HeatMethodDistanceSolver(V, F, t=0.5).t == 0.5


def test_exposes_psd_W_and_lumped_A():
    V, F = ddg.icosphere(1.0, 2)
    s = HeatMethodDistanceSolver(V, F)
    assert isinstance(s.W, sp.csr_array) and isinstance(s.A, sp.csr_array)
    np.testing.assert_allclose(s.W @ np.ones(len(V)), 0, atol=1e-12)
    assert s.A.nnz == len(V)
    assert s.A.sum() == pytest.approx(ddg.total_area(V, F), rel=1e-12)


def test_robust_equals_plain_on_a_delaunay_mesh():
    # an icosphere is already intrinsically Delaunay and far from degenerate:
    # mollification and flipping change nothing
    V, F = ddg.icosphere(1.0, 2)
    robust = HeatMethodDistanceSolver(V, F)
    assert robust.n_flips == 0 and robust.robust
    plain = HeatMethodDistanceSolver(V, F, robust=False)
    np.testing.assert_allclose(robust.distance(3), plain.distance(3), rtol=0, atol=1e-10)


def test_robust_flips_a_jittered_grid_and_stays_accurate():
    V, F = ddg.grid(21, 21, jitter=0.3, seed=0)  # valid (no fold-over), many obtuse angles
    solver = HeatMethodDistanceSolver(V, F)
    assert solver.n_flips > 0
    c = int(np.argmin(np.linalg.norm(V[:, :2] - 0.5, axis=1)))
    exact = np.linalg.norm(V - V[c], axis=1)
    m = exact > 0
    assert np.mean(np.abs(solver.distance(c) - exact)[m] / exact[m]) < 0.06


def test_zero_at_nearest_source_and_grows_away(mesh):
    V, F = mesh
    d = heat_method_distance(V, F, [0])
    assert d[0] == 0.0 and np.all(np.isfinite(d))
    # distance grows away from the source (sign of the Poisson step)
    fmm = fast_marching_distance(V, F, 0)
    assert np.corrcoef(d, fmm)[0, 1] > 0.98


def test_multiple_sources_close_to_min_of_single_sources():
    V, F = ddg.icosphere(1.0, 3)
    s = HeatMethodDistanceSolver(V, F)
    multi = s.distance([0, 100])
    exact = np.minimum(np.arccos(np.clip(V @ V[0], -1, 1)), np.arccos(np.clip(V @ V[100], -1, 1)))
    assert min(multi[0], multi[100]) == 0.0
    assert np.mean(np.abs(multi - exact)) < 0.05


def test_nearly_symmetric():
    V, F = ddg.icosphere(1.0, 3)
    s = HeatMethodDistanceSolver(V, F)
    assert s.distance(0)[100] == pytest.approx(s.distance(100)[0], rel=0.02)


def test_solver_equals_one_off(mesh):
    from ddgkit.solvers import choose_backend

    V, F = mesh
    one_off = heat_method_distance(V, F, [1, 2], boundary="average")
    # the one-off takes the few-solves backend (cvxopt when it imports): the same bits
    # as a solver object on that backend ...
    few = choose_backend("auto", few_solves=True)
    s = HeatMethodDistanceSolver(V, F, boundary="average", backend=few)
    assert s.backend == few
    np.testing.assert_array_equal(s.distance([1, 2]), one_off)
    # ... and the default solver object (cholespy) agrees to rounding
    d = HeatMethodDistanceSolver(V, F, boundary="average").distance([1, 2])
    np.testing.assert_allclose(d, one_off, rtol=0, atol=1e-12 * np.nanmax(one_off))


@pytest.mark.parametrize("backend", ["superlu", "cholmod", "cvxopt"])
def test_every_backend_gives_the_same_distance(backend):
    # cholespy and cvxopt are core dependencies: a missing one is a broken install
    V, F = ddg.load_spot()
    ref = HeatMethodDistanceSolver(V, F, backend="superlu").distance(7)
    s = HeatMethodDistanceSolver(V, F, backend=backend)
    assert s.backend == backend
    np.testing.assert_allclose(s.distance(7), ref, rtol=0, atol=1e-11 * ref.max())


def test_unknown_backend_is_refused():
    V, F = ddg.icosphere(1.0, 1)
    with pytest.raises(ParameterError, match="backend"):
        HeatMethodDistanceSolver(V, F, backend="pardiso")
    with pytest.raises(ParameterError, match="backend"):
        heat_method_distance(V, F, 0, backend="pardiso")


def test_repeated_queries_do_not_refactorise():
    V, F = ddg.icosphere(1.0, 2)
    s = HeatMethodDistanceSolver(V, F)
    heat, poisson = s._heat, s._poisson
    s.distance(0)
    s.distance([4, 7])
    assert s._heat is heat and s._poisson is poisson


def test_scaling_with_default_t():
    # t = h^2 scales with the mesh, so the distance scales exactly
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=16, n_minor=8)
    np.testing.assert_allclose(
        heat_method_distance(4.0 * V, F, 3),
        4.0 * heat_method_distance(V, F, 3),
        rtol=1e-8,
        atol=1e-12,
    )


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_rigid_motion_invariance(seed):
    V, F = ddg.grid(10, 8, jitter=0.3, seed=5)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    d0 = heat_method_distance(V, F, 11)
    d1 = heat_method_distance(V @ Q.T + rng.normal(size=3), F, 11)
    np.testing.assert_allclose(d1, d0, rtol=1e-8, atol=1e-12)


def test_unreachable_components_are_inf():
    V1, F1 = ddg.icosphere(1.0, 1)
    V = np.vstack([V1, V1 + 5.0, [[9.0, 9, 9]]])
    F = np.vstack([F1, F1 + len(V1)])
    s = HeatMethodDistanceSolver(V, F)
    d = s.distance(0)
    assert np.all(np.isfinite(d[: len(V1)])) and np.all(np.isinf(d[len(V1) :]))
    d = s.distance([0, len(V1)])  # a source on each sphere
    assert d[0] == 0.0 and d[len(V1)] == 0.0
    np.testing.assert_allclose(d[len(V1) : -1], d[: len(V1)], atol=1e-10)
    assert np.isinf(d[-1])
    d = s.distance(len(V) - 1)  # the lone vertex
    assert d[-1] == 0.0 and np.all(np.isinf(d[:-1]))


# -- 6. errors -------------------------------------------------------------------------


@pytest.mark.parametrize("t", [0.0, -1.0, np.inf])
def test_bad_t_names_the_argument(t):
    V, F = ddg.icosphere(1.0, 1)
    with pytest.raises(ParameterError, match="`t`"):
        HeatMethodDistanceSolver(V, F, t=t)


def test_unknown_boundary_lists_the_choices():
    V, F = ddg.icosphere(1.0, 1)
    with pytest.raises(ParameterError, match="boundary.*neumann"):
        heat_method_distance(V, F, 0, boundary="robin")


@pytest.mark.parametrize("bad", [42, -1, [0, 42]])
def test_source_out_of_range_names_the_argument(bad):
    V, F = ddg.icosphere(1.0, 1)
    with pytest.raises(ParameterError, match="sources"):
        HeatMethodDistanceSolver(V, F).distance(bad)


# -- 7. cross-checks ----------------------------------------------------------------


@pytest.mark.crosscheck
def test_matches_potpourri3d_on_spot():
    pp3d = pytest.importorskip("potpourri3d")
    from pathlib import Path

    from ddgkit.io import read_mesh

    V, F = read_mesh(Path(ddg.__file__).parent / "datasets" / "spot.obj")
    ours = heat_method_distance(V, F, 0)
    theirs = pp3d.MeshHeatMethodDistanceSolver(V, F).compute_distance(0)
    assert np.abs(ours - theirs).max() < 2e-3 * theirs.max()


@pytest.mark.crosscheck
def test_as_accurate_as_potpourri3d_against_exact_distance_on_spot():
    pp3d = pytest.importorskip("potpourri3d")
    pygeo = pytest.importorskip("pygeodesic.geodesic")
    from pathlib import Path

    from ddgkit.io import read_mesh

    V, F = read_mesh(Path(ddg.__file__).parent / "datasets" / "spot.obj")
    exact = pygeo.PyGeodesicAlgorithmExact(V, F).geodesicDistances(np.array([0]), None)[0]
    ours = np.mean(np.abs(heat_method_distance(V, F, 0) - exact))
    theirs = np.mean(np.abs(pp3d.MeshHeatMethodDistanceSolver(V, F).compute_distance(0) - exact))
    assert ours <= 1.02 * theirs  # measured: equal to within 0.5 %
    fmm = np.mean(np.abs(fast_marching_distance(V, F, 0) - exact))
    assert fmm < ours


# -- the ddgkit geodesic command --------------------------------------------------------


def _cli(argv):
    from ddgkit.commands import geodesic

    parser = argparse.ArgumentParser(prog="ddgkit")
    geodesic.register(parser.add_subparsers())
    args = parser.parse_args(["geodesic", *argv])
    return args.func(args)


@pytest.mark.parametrize("method", ["heat", "fmm", "dijkstra"])
def test_cli_writes_distances(tmp_path, capsys, method):
    from ddgkit.io import write_mesh

    V, F = ddg.icosphere(1.0, 2)
    mesh = tmp_path / "s.obj"
    write_mesh(mesh, V, F)
    out = tmp_path / "d.npy"
    assert (
        _cli([str(mesh), "--source", "0", "--source", "5", "--method", method, "-o", str(out)]) == 0
    )
    d = np.load(out)
    assert d.shape == (len(V),) and min(d[0], d[5]) == 0.0 and max(d[0], d[5]) < 1e-12
    text = capsys.readouterr().out
    assert "max distance" in text and "time" in text
    csv = tmp_path / "d.csv"
    _cli([str(mesh), "--method", method, "-o", str(csv)])
    assert np.loadtxt(csv).shape == (len(V),)


def test_cli_rejects_unknown_output_extension(tmp_path):
    with pytest.raises(ParameterError, match="output"):
        _cli([str(tmp_path / "missing.obj"), "-o", str(tmp_path / "d.xyz")])


def test_cli_rejects_unknown_method():
    with pytest.raises(SystemExit):
        _cli(["m.obj", "--method", "astar"])


# -- regression: extreme scales (reliability issue F3) ---------------------------


@pytest.mark.parametrize("s", [1e-300, 1e-200, 1e-100, 1e100, 1e200, 1e300])
def test_extreme_scales_give_the_scaled_distance(s):
    V, F = ddg.icosphere(1.0, 2)
    base = ddg.heat_method_distance(V, F, [0])
    d = ddg.heat_method_distance(V * s, F, [0])
    assert np.abs(d / s - base).max() <= 1e-12 * base.max()


def test_given_t_is_in_units_of_v_squared():
    V, F = ddg.icosphere(1.0, 2)
    s = 2.0**-400
    base = HeatMethodDistanceSolver(V, F, t=0.05)
    small = HeatMethodDistanceSolver(V * s, F, t=0.05 * s * s)
    assert small.t == 0.05 * s * s
    assert np.abs(small.distance(3) / s - base.distance(3)).max() <= 1e-12
    assert abs(small.A.sum() / s / s - base.A.sum()) <= 1e-12


def test_default_time_is_from_the_triangulation_used():
    # a stretched jittered grid has many non-Delaunay edges: flipping shortens them
    V, F = ddg.grid(10, 10, jitter=0.3, seed=2)
    V = V * [1.0, 0.3, 1.0]
    robust = HeatMethodDistanceSolver(V, F)
    tri = ddg.intrinsic_delaunay(V, F, cover="tufted")  # the grid has a boundary
    assert tri.n_flips > 0
    assert robust.t == pytest.approx(float(np.mean(tri.lengths)) ** 2, rel=1e-13)
    plain = HeatMethodDistanceSolver(V, F, robust=False)
    h = float(np.mean(ddg.edge_lengths(V, F)))
    assert plain.t == pytest.approx(h * h, rel=1e-13)
    assert robust.t < 0.97 * plain.t


# -- the precompute's shortcuts give the same numbers ---------------------------------------


def _hat_gradients_by_layout(l):
    """Reference: lay the corners out, rotate each opposite side by +90 degrees."""
    from ddgkit.geometry.metric import _twice_area_unit

    l0, l1, l2 = l[:, 0], l[:, 1], l[:, 2]
    twice = _twice_area_unit(l)
    ok = (twice > 0) & (l2 > 0)
    safe_l2 = np.where(ok, l2, 1.0)
    P = np.zeros((l.shape[0], 3, 2))
    P[:, 1, 0] = l2
    P[:, 2, 0] = (l2 * l2 + l1 * l1 - l0 * l0) / (2.0 * safe_l2)
    P[:, 2, 1] = twice / safe_l2
    E = np.roll(P, -2, axis=1) - np.roll(P, -1, axis=1)
    G = np.stack([-E[..., 1], E[..., 0]], axis=-1) / np.where(ok, twice, 1.0)[:, None, None]
    G[~ok] = 0.0
    return G


def test_hat_gradients_bitwise_equal_the_layout_and_sum_to_zero():
    V, F = ddg.load_spot()
    l = ddg.face_edge_lengths(V, F)
    l = np.vstack([l, [[1.0, 1.0, 2.0], [0.0, 0.0, 0.0], [3.0, 4.0, 5.0]]])  # flat, empty
    G, area = ddg.hat_gradients_intrinsic(l)
    ref = _hat_gradients_by_layout(l)
    assert np.array_equal(G, ref) and np.array_equal(np.signbit(G), np.signbit(ref))
    # the three hat gradients of a face sum to zero; |grad phi_k| = l_k / (2 area)
    ok = area > 0
    assert np.abs(G[ok].sum(axis=1)).max() < 1e-12 * np.abs(G[ok]).max()
    np.testing.assert_allclose(
        np.linalg.norm(G[ok], axis=2), l[ok] / (2 * area[ok, None]), rtol=1e-12
    )
    assert np.array_equal(G[-2], np.zeros((3, 2))) and area[-3] == 0.0
    np.testing.assert_allclose(area[-1], 6.0, rtol=1e-15)


def test_operators_equal_the_public_intrinsic_ones():
    """The solver shares one metric between W and A: the same matrices as the public calls."""
    V, F = ddg.load_spot()
    s = HeatMethodDistanceSolver(V, F)
    tri = ddg.intrinsic_delaunay(V, F)
    n = V.shape[0]
    W = ddg.cotan_laplacian_intrinsic(tri.lengths, tri.F, n_vertices=n)
    A = ddg.mass_matrix_intrinsic(tri.lengths, tri.F, n_vertices=n, kind="barycentric")
    assert abs(s.W - W).max() < 1e-12 * abs(W).max()
    np.testing.assert_allclose(s.A.diagonal(), A.diagonal(), rtol=1e-12)


def test_probe_skipped_only_where_the_condition_is_bounded(monkeypatch):
    from ddgkit import solvers

    calls = []
    orig = solvers._Factor._probe

    def counting(self, M):
        calls.append(M.shape[0])
        return orig(self, M)

    monkeypatch.setattr(solvers._Factor, "_probe", counting)
    V, F = ddg.load_spot()
    from ddgkit.geodesics.heat_method import _COND_SKIP_PROBE

    s = HeatMethodDistanceSolver(V, F)
    assert calls == [V.shape[0]]  # the Poisson solve's W only: A + tW is well conditioned
    calls.clear()
    # t so large that max row sum / min A exceeds the bound (still factorisable): probed
    a, w = s.A.diagonal(), s.W.diagonal()
    t = 10 * _COND_SKIP_PROBE * a.min() / (2 * w.max())
    d = HeatMethodDistanceSolver(V, F, t=t).distance([0])
    assert calls == [V.shape[0], V.shape[0]]
    assert np.isfinite(d).all()


@pytest.mark.parametrize("size", [1.0, 1e3])
def test_one_piece_shift_is_the_general_one(size):
    """The one-component shortcut of _shift gives the per-component route's values."""
    V, F = ddg.icosphere(radius=size, subdivisions=2)
    s = ddg.HeatMethodDistanceSolver(V, F)
    assert s._ncomp == 1 and s._unused.size == 0 and s._scale != 1.0  # 2 and 1024
    phi = np.random.default_rng(1).standard_normal(len(V))
    src = np.array([3, 17, 40])
    got = s._shift(phi, src)
    np.testing.assert_array_equal(got, (phi - phi[src].min()) * s._scale)
    s._ncomp = 2  # the general route (a second, empty piece): the same bits
    np.testing.assert_array_equal(s._shift(phi, src), got)


def test_two_pieces_pin_one_vertex_each_and_match_superlu():
    """Two spheres, no lone vertex: the Poisson solver pins one vertex per piece
    and the distances match SuperLU's."""
    V1, F1 = ddg.icosphere(1.0, 2)
    V = np.vstack([V1, 2.0 * V1 + 7.0])
    F = np.vstack([F1, F1 + len(V1)])
    s = HeatMethodDistanceSolver(V, F, backend="cvxopt")
    assert s._poisson.pinned.tolist() == [0, len(V1)]  # one vertex per piece
    ref = HeatMethodDistanceSolver(V, F, backend="superlu")
    for src in ([0], [5, len(V1) + 3]):
        d, dr = s.distance(src), ref.distance(src)
        fin = np.isfinite(dr)
        assert np.array_equal(np.isfinite(d), fin)
        np.testing.assert_allclose(d[fin], dr[fin], rtol=0, atol=1e-12 * dr[fin].max())
