"""Tests for ddgkit.spectral (SCOPE A3)."""

from __future__ import annotations

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.errors import ParameterError
from ddgkit.smoothing import implicit_smoothing
from ddgkit.spectral import (
    LaplacianEigensolver,
    heat_kernel_filter,
    heat_kernel_signature,
    laplacian_eigenpairs,
    low_pass_filter,
    spectral_filter,
    spectral_reconstruction,
)

#: l(l + 1) with multiplicity 2l + 1, l = 0..3
SPHERE = np.array([0.0] + [2.0] * 3 + [6.0] * 5 + [12.0] * 7)


# -- closed form: the unit sphere ---------------------------------------------------------


@pytest.fixture(scope="module")
def sphere_pairs():
    out = {}
    for sub in (2, 3, 4):
        V, F = ddg.icosphere(radius=1.0, subdivisions=sub)
        es = LaplacianEigensolver(V, F)
        out[sub] = (es, es.eigenpairs(16))
    return out


def test_sphere_eigenvalues_are_l_l_plus_1_with_multiplicity(sphere_pairs):
    # relative error per level measured 6.4e-2, 1.6e-2, 4.1e-3: second order
    errs = []
    for sub, tol in ((2, 0.07), (3, 0.02), (4, 5e-3)):
        lam = sphere_pairs[sub][1].values
        assert abs(lam[0]) < 1e-10
        rel = np.abs(lam[1:] - SPHERE[1:]) / SPHERE[1:]
        assert rel.max() < tol
        errs.append(rel.max())
    assert np.all(np.log2(np.divide(errs[:-1], errs[1:])) > 1.8)


def test_sphere_eigenvalues_scale_with_radius():
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    lam1 = laplacian_eigenpairs(V, F, 8).values
    lam3 = laplacian_eigenpairs(3.0 * V, F, 8).values
    np.testing.assert_allclose(lam3, lam1 / 9.0, rtol=1e-9, atol=1e-12)


def test_first_nonconstant_modes_span_the_coordinates(sphere_pairs):
    es, ep = sphere_pairs[3]
    V = ddg.icosphere(radius=1.0, subdivisions=3)[0]
    P = ep.vectors[:, 1:4]
    # residual of projecting x, y, z onto the three l = 1 modes is small
    coef = P.T @ (es.A @ V)
    assert np.abs(P @ coef - V).max() < 1e-2


# -- identities -----------------------------------------------------------------------------


def test_a_orthonormal_and_residual(mesh):
    V, F = mesh
    es = LaplacianEigensolver(V, F)
    ep = es.eigenpairs(10)
    np.testing.assert_allclose(ep.vectors.T @ (es.A @ ep.vectors), np.eye(10), atol=1e-10)
    R = es.W @ ep.vectors - (es.A @ ep.vectors) * ep.values
    assert np.abs(R).max() <= 1e-8 * max(1.0, ep.values.max())
    assert np.all(np.diff(ep.values) >= -1e-10) and ep.values[0] == pytest.approx(0, abs=1e-9)


def test_sparse_and_dense_paths_agree():
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=16, n_minor=8)
    s = LaplacianEigensolver(V, F, method="sparse").eigenpairs(12)
    assert LaplacianEigensolver(V, F).eigenpairs(12).values.shape == (12,)
    d = LaplacianEigensolver(V, F, method="dense").eigenpairs(12)
    np.testing.assert_allclose(s.values, d.values, rtol=1e-9, atol=1e-10)
    # the eigenvector of a simple (isolated) eigenvalue agrees, sign fixed by convention
    # (the last one may be cut out of a cluster, so it is not checked)
    lam = d.values
    simple = [j for j in range(1, 11) if min(lam[j] - lam[j - 1], lam[j + 1] - lam[j]) > 1e-6]
    assert simple
    for j in simple:
        np.testing.assert_allclose(s.vectors[:, j], d.vectors[:, j], atol=1e-8)


def test_consistent_mass_option():
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    es = LaplacianEigensolver(V, F, mass="consistent")
    ep = es.eigenpairs(4)
    np.testing.assert_allclose(ep.vectors.T @ (es.A @ ep.vectors), np.eye(4), atol=1e-10)
    np.testing.assert_allclose(ep.values[1:], 2.0, rtol=0.03)  # measured +2.3 %


def test_consistent_mass_bounds_from_above_lumped_from_below():
    # P1 Galerkin eigenvalues overestimate l (l + 1), the lumped ones underestimate
    # it; both at second order (measured max relative error 8.4e-2 -> 2.1e-2 and
    # 6.4e-2 -> 1.6e-2 from 2 to 3 subdivisions)
    errs = {"consistent": [], "voronoi": []}
    for sub in (2, 3):
        V, F = ddg.icosphere(radius=1.0, subdivisions=sub)
        for mass in errs:
            lam = LaplacianEigensolver(V, F, mass=mass).eigenpairs(16).values
            rel = (lam[1:] - SPHERE[1:]) / SPHERE[1:]
            if mass == "consistent":
                assert rel.min() > 0
            else:
                assert rel.max() < 1e-6
            errs[mass].append(np.abs(rel).max())
    for e in errs.values():
        assert e[1] < 0.025 and e[0] / e[1] > 3.5


def test_solver_reuses_factorisation_and_matches_one_off():
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    es = LaplacianEigensolver(V, F)
    solver_before = es.solver
    a = es.eigenpairs(6)
    b = es.eigenpairs(12)  # a larger query: same factorisation
    assert es.solver is solver_before
    np.testing.assert_allclose(b.values[:6], a.values, rtol=1e-10, atol=1e-12)
    one = laplacian_eigenpairs(V, F, 6)
    np.testing.assert_allclose(one.values, a.values, rtol=1e-10, atol=1e-12)
    c = es.eigenpairs(6)  # served from the cache
    np.testing.assert_array_equal(c.values, b.values[:6])


def test_reconstruction_with_all_modes_is_exact():
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    np.testing.assert_allclose(spectral_reconstruction(V, F, k=len(V)), V, atol=1e-10)
    coarse = spectral_reconstruction(V, F, k=4)
    # four modes: a constant and the three l = 1 harmonics, i.e. a sphere again
    assert np.abs(coarse - V).max() < 0.1


def test_reconstruction_error_falls_with_k():
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=16, n_minor=8)
    errs = [np.abs(spectral_reconstruction(V, F, k=k) - V).max() for k in (5, 20, 60)]
    assert errs[0] > errs[1] > errs[2]


def test_implicit_step_is_the_erratum_corrected_spectral_filter():
    # beta_j / (1 + t lambda_j) -- not beta_j / (1 + lambda_j) as the thesis writes
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    V = V + 0.02 * np.random.default_rng(1).normal(size=V.shape)
    t = 0.05
    U = spectral_filter(V, F, V, lambda lam: 1.0 / (1.0 + t * lam), k=len(V))
    np.testing.assert_allclose(U, implicit_smoothing(V, F, dt=t), atol=1e-11)
    wrong = spectral_filter(V, F, V, lambda lam: 1.0 / (1.0 + lam), k=len(V))
    assert np.abs(wrong - U).max() > 1e-2


def test_heat_kernel_filter_on_sphere():
    # coordinates are l = 1 modes: heat kernel scales them by exp(-2 t)
    V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    Ut = heat_kernel_filter(V, F, V, t=0.2, k=4)
    np.testing.assert_allclose(np.linalg.norm(Ut, axis=1), np.exp(-0.4), rtol=2e-3)


def test_low_pass_cutoff():
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    u = V[:, 0] + V[:, 0] * V[:, 1] * 3  # l = 1 plus l = 2 parts
    low = low_pass_filter(V, F, u, k=9, cutoff=4.0)
    np.testing.assert_allclose(low, V[:, 0], atol=0.02)
    np.testing.assert_allclose(
        low_pass_filter(V, F, u, k=9), low_pass_filter(V, F, u, k=9, cutoff=1e9)
    )


def test_filter_commutes_with_columns():
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    es = LaplacianEigensolver(V, F)
    U = es.filter(V, lambda lam: np.exp(-lam), k=10)
    np.testing.assert_allclose(
        U[:, 1], es.filter(V[:, 1], lambda lam: np.exp(-lam), k=10), atol=1e-14
    )


# -- heat kernel signature -----------------------------------------------------------------


def test_hks_closed_forms():
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    area = ddg.total_area(V, F)
    h = heat_kernel_signature(V, F, [0.05, 1.0, 100.0], k=40)
    assert h.shape == (len(V), 3) and np.all(h > 0)
    np.testing.assert_allclose(h[:, 2], 1 / area, rtol=1e-10)  # only the constant mode left
    assert np.all(h[:, 0] > h[:, 1])  # decreasing in time
    # a sphere is homogeneous: nearly the same value everywhere
    assert np.std(h[:, 1]) / np.mean(h[:, 1]) < 0.01


def test_hks_scaling_and_rigid_invariance(rng):
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=16, n_minor=8)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    s = 1.7
    # all modes: a truncation inside a repeated eigenvalue would depend on the basis
    h0 = heat_kernel_signature(V, F, [0.1, 1.0], k=len(V))
    h1 = heat_kernel_signature(s * V @ Q.T + 2.0, F, [0.1 * s**2, 1.0 * s**2], k=len(V))
    np.testing.assert_allclose(h1, h0 / s**2, rtol=1e-8)


def test_hks_distinguishes_curvature():
    # HKS ~ 1/(4 pi t) + K/(12 pi): the outer equator of a torus (K > 0) keeps
    # more heat than the inner one (K < 0); t = 0.2 is well resolved by this mesh
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=24, n_minor=12)
    h = heat_kernel_signature(V, F, [0.2], k=len(V))[:, 0]
    rho = np.hypot(V[:, 0], V[:, 1])
    assert h[rho > 2.6].mean() > h[rho < 1.4].mean()


# -- errors -----------------------------------------------------------------------------------


def test_bad_arguments():
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    with pytest.raises(ParameterError, match="`k`.*larger than"):
        laplacian_eigenpairs(V, F, len(V) + 1)
    with pytest.raises(ParameterError, match="`k`"):
        laplacian_eigenpairs(V, F, 0)
    with pytest.raises(ParameterError, match="`times`"):
        heat_kernel_signature(V, F, [-1.0])
    with pytest.raises(ParameterError, match="`t`"):
        heat_kernel_filter(V, F, V, t=-1.0, k=3)
    with pytest.raises(ParameterError, match="`sigma`"):
        LaplacianEigensolver(V, F, sigma=1.0)
    with pytest.raises(ParameterError, match="`response`"):
        spectral_filter(V, F, V, lambda lam: np.ones(2), k=3)
    with pytest.raises(ParameterError, match="`U`"):
        spectral_filter(V, F, V[:5], np.exp, k=3)
    with pytest.raises(ParameterError, match="`mass`"):
        LaplacianEigensolver(V, F, mass="lumped")


def test_hks_on_the_sphere_is_the_spherical_harmonic_sum():
    # addition theorem: sum_m Y_lm(x)^2 = (2l + 1) / (4 pi), so on the unit sphere
    # k_t(x, x) = sum_l (2l + 1) / (4 pi) exp(-l (l + 1) t) at every point; 36 modes
    # are the complete clusters l <= 5 (the rest is below e^-21). Measured relative
    # error 3.0e-2 and 7.5e-3: second order under refinement
    t = 0.5
    exact = sum((2 * l + 1) / (4 * np.pi) * np.exp(-l * (l + 1) * t) for l in range(30))
    errs = []
    for sub, tol in ((2, 0.035), (3, 0.009)):
        V, F = ddg.icosphere(radius=1.0, subdivisions=sub)
        h = heat_kernel_signature(V, F, [t], k=36)[:, 0]
        errs.append(np.abs(h / exact - 1).max())
        assert errs[-1] < tol
    assert errs[0] / errs[1] > 3.5


# -- regression: vertices no face uses (reliability issue F12) --------------------


def _with_unused():
    V1, F1 = ddg.icosphere(1.0, 1)
    return V1, F1, np.vstack([V1, [[9.0, 9, 9]], V1[:1] * 3])


@pytest.mark.parametrize("method", ["dense", "sparse"])
def test_unused_vertices_add_no_eigenpair(method):
    V1, F1, V = _with_unused()
    base = ddg.LaplacianEigensolver(V1, F1, method=method).eigenpairs(6)
    ep = ddg.LaplacianEigensolver(V, F1, method=method).eigenpairs(6)
    np.testing.assert_allclose(ep.values, base.values, atol=1e-10)
    assert ep.values[1] > 1.0  # the sphere's first nonzero mode, not a spurious 0
    assert np.array_equal(ep.vectors[-2:], np.zeros((2, 6)))
    np.testing.assert_allclose(ep.vectors[:-2], base.vectors, atol=1e-8)


def test_k_is_bounded_by_the_used_vertices():
    V1, F1, V = _with_unused()
    es = ddg.LaplacianEigensolver(V, F1)
    assert es.eigenpairs(len(V1)).values.size == len(V1)
    with pytest.raises(ParameterError, match=r"`k` = 44 .*used by a face, 42"):
        es.eigenpairs(len(V1) + 2)


def test_filters_and_hks_at_unused_vertices():
    V1, F1, V = _with_unused()
    es = ddg.LaplacianEigensolver(V, F1)
    # reconstruction keeps an unused vertex where it is and is exact at k = n_used
    np.testing.assert_allclose(ddg.spectral_reconstruction(V, F1, k=len(V1)), V, atol=1e-10)
    low = es.filter(V, lambda lam: np.exp(-lam), k=5)
    assert np.array_equal(low[-2:], V[-2:])
    hks = es.heat_kernel_signature([0.1, 1.0], k=10)
    base = ddg.LaplacianEigensolver(V1, F1).heat_kernel_signature([0.1, 1.0], k=10)
    assert np.array_equal(hks[-2:], np.zeros((2, 2)))
    np.testing.assert_allclose(hks[:-2], base, rtol=1e-9)


@pytest.mark.parametrize("mass", ["voronoi", "consistent"])
def test_dense_and_sparse_paths_agree(mass):
    V, F = ddg.icosphere(1.0, 2)
    dense = ddg.LaplacianEigensolver(V, F, mass=mass, method="dense")
    ep = dense.eigenpairs(12)
    sparse = ddg.LaplacianEigensolver(V, F, mass=mass, method="sparse").eigenpairs(12)
    np.testing.assert_allclose(ep.values, sparse.values, atol=1e-10)
    G = ep.vectors.T @ (dense.A @ ep.vectors)
    np.testing.assert_allclose(G, np.eye(12), atol=1e-12)
    R = dense.W @ ep.vectors - (dense.A @ ep.vectors) * ep.values
    assert np.abs(R).max() <= 1e-10


# -- repeated eigenvalues: one ARPACK run on generic meshes, a second with a margin on
# -- symmetric ones (issue 7)


def _count_runs(es, k, monkeypatch):
    """The sizes (problem n, pairs asked) of the ARPACK runs of ``es.eigenpairs(k)``."""
    import ddgkit.spectral as spectral

    runs = []
    inner = spectral._lanczos

    def spy(Wm, Am, solve, lumped, sigma, kk):
        runs.append((Wm.shape[0], kk))
        return inner(Wm, Am, solve, lumped, sigma, kk)

    monkeypatch.setattr(spectral, "_lanczos", spy)
    es.eigenpairs(k)
    return runs


def test_generic_mesh_takes_one_arpack_run_of_exactly_k(monkeypatch):
    V, F = ddg.grid(24, 24, jitter=0.3, seed=3)
    es = LaplacianEigensolver(V, F, method="sparse")
    assert _count_runs(es, 12, monkeypatch) == [(len(V), 12)]


def test_symmetric_mesh_is_solved_again_with_a_margin_and_misses_no_copy(monkeypatch):
    V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    es = LaplacianEigensolver(V, F, method="sparse")
    assert _count_runs(es, 16, monkeypatch) == [(len(V), 16), (len(V), 24)]
    dense = LaplacianEigensolver(V, F, method="dense").eigenpairs(16)
    np.testing.assert_allclose(es.eigenpairs(16).values, dense.values, rtol=1e-9, atol=1e-10)


def _three_pieces():
    """Two congruent jittered grids (625 vertices each) and one twice as large."""
    V1, F1 = ddg.grid(24, 24, jitter=0.3, seed=5)
    n1 = len(V1)
    V = np.vstack([V1, V1 + [3.0, 0.0, 0.0], 2.0 * V1 + [0.0, 5.0, 0.0]])
    F = np.vstack([F1, F1 + n1, F1 + 2 * n1])
    return V, F, n1


@pytest.mark.parametrize("mass", ["voronoi", "consistent"])
def test_several_pieces_are_solved_apart_and_equal_the_dense_union(monkeypatch, mass):
    V, F, n1 = _three_pieces()
    es = LaplacianEigensolver(V, F, mass=mass, method="sparse")
    runs = _count_runs(es, 40, monkeypatch)
    # the largest piece first, asked for exactly k; the congruent pair after it, each
    # asked only for about its eigenvalues below the 40th (Weyl), never the margin
    assert runs[0] == (n1, 40)
    assert len(runs) == 3 and all(n == n1 and kk < 40 for n, kk in runs[1:])
    ep = es.eigenpairs(40)
    dense = LaplacianEigensolver(V, F, mass=mass, method="dense").eigenpairs(40)
    np.testing.assert_allclose(ep.values, dense.values, rtol=1e-9, atol=1e-10)
    np.testing.assert_allclose(ep.values[:3], 0.0, atol=1e-9)  # one zero per piece
    # the congruent pieces' eigenvalues come in exact pairs, and none is missed
    G = ep.vectors.T @ (es.A @ ep.vectors)
    np.testing.assert_allclose(G, np.eye(40), atol=1e-10)
    R = es.W @ ep.vectors - (es.A @ ep.vectors) * ep.values
    assert np.abs(R).max() <= 1e-8 * max(1.0, float(ep.values.max()))
    # each eigenvector lives on one piece
    piece = np.repeat([0, 1, 2], n1)
    on = np.stack([(np.abs(ep.vectors[piece == p]) > 0).any(axis=0) for p in range(3)])
    assert (on.sum(axis=0) == 1).all()


def test_a_piece_asked_for_too_few_pairs_is_asked_again(monkeypatch):
    import ddgkit.spectral as spectral

    V, F, n1 = _three_pieces()
    dense = LaplacianEigensolver(V, F, method="dense").eigenpairs(40)
    monkeypatch.setattr(spectral, "_weyl_guess", lambda area, lam: 1)
    es = LaplacianEigensolver(V, F, method="sparse")
    runs = _count_runs(es, 40, monkeypatch)
    # the largest piece takes k; each congruent piece is asked for 1, then twice as many
    # until its largest computed eigenvalue reaches the 40th smallest found so far
    # (16 pairs; 16 and 14 with the Weyl estimate)
    assert runs == [(n1, 40)] + [(n1, kk) for kk in (1, 2, 4, 8, 16)] * 2
    np.testing.assert_allclose(es.eigenpairs(40).values, dense.values, rtol=1e-9, atol=1e-10)


def test_many_tiny_pieces_all_constant_modes(monkeypatch):
    import ddgkit.spectral as spectral

    # 30 separate triangles: the 30 smallest eigenvalues are the 30 constant modes
    T = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    V = np.vstack([T + [2.0 * i, 0.0, 0.0] for i in range(30)])
    F = np.arange(90).reshape(30, 3)
    es = LaplacianEigensolver(V, F)
    visited = []
    inner = spectral._Pieces.pairs

    def spy(self, c, kc, lumped, method):
        visited.append(c)
        return inner(self, c, kc, lumped, method)

    monkeypatch.setattr(spectral._Pieces, "pairs", spy)
    ep = es.eigenpairs(20)
    # once 20 constant modes are found the other pieces can only tie: not visited
    assert len(visited) == 20 and len(set(visited)) == 20
    np.testing.assert_allclose(ep.values, 0.0, atol=1e-12)
    G = ep.vectors.T @ (es.A @ ep.vectors)
    np.testing.assert_allclose(G, np.eye(20), atol=1e-12)
    full = es.eigenpairs(45).values  # 30 zeros, then the first nonzero of 15 triangles
    np.testing.assert_allclose(full[:30], 0.0, atol=1e-12)
    assert (full[30:] > 1.0).all()


def test_whole_mesh_solver_of_several_pieces_is_made_at_first_access():
    V, F, n1 = _three_pieces()
    es = LaplacianEigensolver(V, F)
    assert es._solver is None  # the eigenpairs use one factorisation per piece
    s = es.solver
    assert s.n == len(V) and es.solver is s
    M = es.W - es.sigma * es.A
    b = np.random.default_rng(0).standard_normal(len(V))
    x = s.solve(b)
    # normwise backward error of a stable solve (M is nearly singular: sigma is tiny)
    err = np.abs(M @ x - b).max() / (abs(M).sum(axis=1).max() * np.abs(x).max())
    assert err < 1e-14
