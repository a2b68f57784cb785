"""Tests for ddgkit.smoothing (SCOPE A2, A6)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import MeshError, ParameterError
from ddgkit.smoothing import (
    FairingSolver,
    ImplicitSmoothingSolver,
    constrained_fairing,
    enclosed_volume,
    explicit_smoothing,
    explicit_time_step_limit,
    fairing,
    implicit_smoothing,
    mean_curvature_flow,
)


def _noisy_sphere(seed=0, sub=2, sigma=0.02):
    V, F = ddg.icosphere(radius=1.0, subdivisions=sub)
    rng = np.random.default_rng(seed)
    return V + sigma * rng.normal(size=V.shape), F


def _roughness(V, F):
    # pointwise |A^-1 W V| deviation from its mean: zero on a perfect sphere
    W = ddg.cotan_laplacian(V, F)
    a = ddg.vertex_areas(V, F)
    hn = np.linalg.norm(W @ V, axis=1) / a
    return float(np.std(hn))


# -- explicit ----------------------------------------------------------------------------


def test_explicit_uniform_is_the_umbrella_operator_by_hand():
    # one step with dt = 1 moves every vertex of a closed mesh to the mean of its neighbours
    V, F = ddg.icosphere(radius=1.0, subdivisions=0)
    U = explicit_smoothing(V, F, dt=1.0, steps=1, laplacian="uniform", allow_unstable=True)
    nbrs = [set() for _ in range(len(V))]
    for f in F:
        for k in range(3):
            nbrs[f[k]].update({f[(k + 1) % 3], f[(k + 2) % 3]})
    expected = np.array([V[sorted(s)].mean(axis=0) for s in nbrs])
    np.testing.assert_allclose(U, expected, rtol=0, atol=1e-14)


def test_explicit_reduces_noise():
    V, F = _noisy_sphere()
    limit = explicit_time_step_limit(V, F)
    U = explicit_smoothing(V, F, dt=0.5 * limit, steps=20)
    assert _roughness(U, F) < 0.5 * _roughness(V, F)


def test_time_step_limit_matches_dense_eigenvalue():
    import scipy.linalg as sl

    V, F = _noisy_sphere(sub=1)
    W = ddg.cotan_laplacian(V, F).toarray()
    a = ddg.vertex_areas(V, F)
    lam = sl.eigh(W, np.diag(a), eigvals_only=True)[-1]
    assert explicit_time_step_limit(V, F) == pytest.approx(2 / lam, rel=1e-3)
    # the uniform operator I - D^-1 Adj has spectrum in [0, 2]
    assert explicit_time_step_limit(V, F, laplacian="uniform") >= 1.0 - 1e-9


def test_explicit_refuses_unstable_step_and_blows_up_when_allowed():
    V, F = _noisy_sphere()
    limit = explicit_time_step_limit(V, F)
    with pytest.raises(ParameterError, match="dt.*stability limit"):
        explicit_smoothing(V, F, dt=1.5 * limit, steps=1)
    U = explicit_smoothing(V, F, dt=1.5 * limit, steps=60, allow_unstable=True)
    assert np.abs(U).max() > 10.0  # the highest mode grows like |1 - 1.5*2|^60
    explicit_smoothing(V, F, dt=0.99 * limit, steps=1)  # just below: accepted


def test_explicit_and_implicit_agree_for_small_steps():
    # both are first-order in dt towards exp(-t A^-1 W) V
    V, F = _noisy_sphere()
    t = 2e-3
    diffs = []
    for k in (4, 8):
        Ue = explicit_smoothing(V, F, dt=t / k, steps=k)
        Ui = implicit_smoothing(V, F, dt=t / k, steps=k)
        diffs.append(np.abs(Ue - Ui).max())
    moved = np.abs(implicit_smoothing(V, F, dt=t, steps=1) - V).max()
    assert diffs[1] < 0.1 * moved
    assert 1.7 < diffs[0] / diffs[1] < 2.3


# -- implicit ----------------------------------------------------------------------------


@pytest.mark.parametrize("dt", [1e-3, 1e-2, 1e-1])
def test_implicit_shrinks_sphere_by_the_eigenvalue_factor(dt):
    # the coordinates of a sphere are eigenfunctions with lambda ~= 2 / r^2,
    # so each step divides the radius by 1 + 2 dt (erratum: A + dt W, not A - dt W)
    V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    U = implicit_smoothing(V, F, dt=dt, steps=3)
    r = np.linalg.norm(U, axis=1)
    np.testing.assert_allclose(r, (1 + 2 * dt) ** -3, rtol=2e-3)


def test_solver_matches_one_off_and_exposes_operators():
    V, F = _noisy_sphere()
    s = ImplicitSmoothingSolver(V, F, dt=1e-2)
    np.testing.assert_allclose(
        s.step(V, steps=4), implicit_smoothing(V, F, dt=1e-2, steps=4), rtol=0, atol=1e-13
    )
    np.testing.assert_allclose(
        s.step(s.step(V, steps=2), steps=2), s.step(V, steps=4), rtol=0, atol=1e-13
    )
    assert s.dt == 1e-2 and s.laplacian == "cotan"
    assert abs(s.W - ddg.cotan_laplacian(V, F)).max() == 0
    np.testing.assert_allclose(s.A.diagonal(), ddg.vertex_areas(V, F), rtol=1e-15)
    with pytest.raises(AttributeError):
        s.dt = 2.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        s.V[0, 0] = 1.0


def test_given_operators_match_built_ones():
    V, F = _noisy_sphere()
    s0 = ImplicitSmoothingSolver(V, F, dt=1e-2)
    s1 = ImplicitSmoothingSolver(
        V, F, dt=1e-2, W=ddg.cotan_laplacian(V, F), A=ddg.mass_matrix(V, F)
    )
    assert s1.laplacian == "given"
    np.testing.assert_allclose(s0.step(V), s1.step(V), rtol=0, atol=1e-14)
    with pytest.raises(ParameterError, match="diagonal"):
        ImplicitSmoothingSolver(
            V, F, dt=1e-2, W=ddg.cotan_laplacian(V, F), A=ddg.mass_matrix(V, F, kind="consistent")
        )
    with pytest.raises(ParameterError, match="both"):
        ImplicitSmoothingSolver(V, F, dt=1e-2, W=ddg.cotan_laplacian(V, F))
    # regression: libigl's sign (-W) was accepted and A - dt W *grew* the sphere
    with pytest.raises(ParameterError, match="negative diagonal.*libigl") as info:
        ImplicitSmoothingSolver(
            V, F, dt=1e-3, W=-ddg.cotan_laplacian(V, F), A=ddg.mass_matrix(V, F)
        )
    assert info.value.parameter == "W"


def test_implicit_scalar_field_keeps_its_integral():
    # 1^T A u is conserved by (A + dt W) u1 = A u0 since W 1 = 0
    V, F = _noisy_sphere()
    u = np.random.default_rng(3).normal(size=len(V))
    s = ImplicitSmoothingSolver(V, F, dt=0.05)
    a = s.A.diagonal()
    assert a @ s.step(u, steps=5) == pytest.approx(a @ u, rel=1e-12, abs=1e-12)


def test_uniform_laplacian_smoothing_of_flat_grid_stays_flat():
    V, F = ddg.grid(6, 6)
    U = implicit_smoothing(V, F, dt=0.5, steps=3, laplacian="uniform")
    np.testing.assert_allclose(U[:, 2], 0.0, atol=0)


@pytest.mark.parametrize("method", ["explicit", "implicit", "mcf"])
def test_preserve_volume(method):
    V, F = _noisy_sphere()
    vol0 = enclosed_volume(V, F)
    if method == "explicit":
        U = explicit_smoothing(V, F, dt=1e-3, steps=5, preserve_volume=True)
    elif method == "implicit":
        U = implicit_smoothing(V, F, dt=1e-2, steps=5, preserve_volume=True)
    else:
        U = mean_curvature_flow(V, F, dt=1e-2, steps=5, preserve_volume=True)
    assert enclosed_volume(U, F) == pytest.approx(vol0, rel=1e-12)
    assert _roughness(U, F) < _roughness(V, F)


def test_preserve_volume_on_open_mesh_names_an_edge():
    V, F = ddg.grid(4, 4)
    with pytest.raises(MeshError, match="closed mesh.*edge") as info:
        implicit_smoothing(V, F, dt=1e-2, preserve_volume=True)
    assert info.value.edge is not None


def test_enclosed_volume_of_sphere():
    # an inscribed polyhedron: always a little less than the ball
    V, F = ddg.icosphere(radius=2.0, subdivisions=4)
    vol = enclosed_volume(V, F)
    assert 0.997 * (4 / 3 * np.pi * 8) < vol < 4 / 3 * np.pi * 8
    assert enclosed_volume(V, F[:, ::-1]) == pytest.approx(-vol, rel=1e-14)


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), scale=st.floats(0.1, 10.0))
def test_implicit_smoothing_commutes_with_rigid_motion_and_scaling(seed, scale):
    # W is scale-invariant and A scales by s^2, so dt must scale by s^2
    V, F = _noisy_sphere(sub=1)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    t = rng.normal(size=3)
    U0 = implicit_smoothing(V, F, dt=1e-2, steps=2)
    U1 = implicit_smoothing(scale * V @ Q.T + t, F, dt=1e-2 * scale**2, steps=2)
    np.testing.assert_allclose(U1, scale * U0 @ Q.T + t, rtol=0, atol=1e-10 * scale)


# -- mean-curvature flow -----------------------------------------------------------------


@pytest.mark.parametrize("conformalized", [False, True])
def test_mcf_sphere_radius_follows_the_closed_form(conformalized):
    # r(t)^2 = 1 - 4 t; backward Euler is first order, so dt = 2e-3 lands within 0.5 %
    V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    U = mean_curvature_flow(V, F, dt=2e-3, steps=25, conformalized=conformalized)
    assert np.linalg.norm(U, axis=1).mean() == pytest.approx(np.sqrt(1 - 4 * 0.05), rel=5e-3)


def test_mcf_differs_from_fixed_operator_smoothing():
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=24, n_minor=12)
    a = mean_curvature_flow(V, F, dt=0.05, steps=3)
    b = implicit_smoothing(V, F, dt=0.05, steps=3)
    c = mean_curvature_flow(V, F, dt=0.05, steps=1)
    np.testing.assert_allclose(c, implicit_smoothing(V, F, dt=0.05, steps=1), rtol=0, atol=1e-12)
    assert np.abs(a - b).max() > 1e-4
    np.testing.assert_array_equal(implicit_smoothing(V, F, dt=0.05, steps=3, rebuild=True), a)


# -- fairing -----------------------------------------------------------------------------


@pytest.mark.parametrize("w", [1.0, 10.0, 100.0])
def test_fairing_scales_a_sphere_by_w_over_w_plus_lambda_squared(w):
    V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    U = fairing(V, F, weight=w)
    np.testing.assert_allclose(np.linalg.norm(U, axis=1), w / (w + 4.0), rtol=3e-3)


def test_fairing_solver_matches_one_off_and_minimises_energy(rng):
    V, F = _noisy_sphere()
    s = FairingSolver(V, F, weight=5.0)
    U = fairing(V, F, weight=5.0)
    np.testing.assert_allclose(s.solve(V), U, rtol=0, atol=1e-13)
    W, A = s.W, s.A
    Ainv = 1 / A.diagonal()

    def energy(X):
        LX = W @ X
        return float(np.sum(LX * (Ainv[:, None] * LX)) + 5.0 * np.sum((X - V) * (A @ (X - V))))

    e0 = energy(U)
    for _ in range(3):
        assert energy(U + 1e-3 * rng.normal(size=U.shape)) > e0


def test_fairing_reduces_noise():
    V, F = _noisy_sphere()
    assert _roughness(fairing(V, F, weight=50.0), F) < 0.5 * _roughness(V, F)


def test_constrained_fairing_leaves_a_plane_in_place():
    # linear precision of the cotan W: on a planar, irregular (jittered) mesh the
    # coordinates are discrete harmonic inside, so a region 2+ rings from the border
    # is already biharmonic and nothing moves
    V, F = ddg.grid(13, 13, jitter=0.3, seed=4)
    Q, _ = np.linalg.qr(np.random.default_rng(2).normal(size=(3, 3)))
    V = V @ Q.T  # a tilted plane
    c = V.mean(axis=0)
    region = np.linalg.norm(V - c, axis=1) < 0.3 * np.ptp(V, axis=0).max()
    U = constrained_fairing(V, F, region=region)
    np.testing.assert_allclose(U, V, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(U[~region], V[~region])
    # the umbrella operator has no linear precision on an irregular mesh
    Uu = constrained_fairing(V, F, region=region, laplacian="uniform")
    assert np.abs(Uu - V).max() > 1e-4


def test_constrained_fairing_removes_a_bump():
    V, F = ddg.grid(11, 11)
    region = np.linalg.norm(V - V.mean(axis=0), axis=1) < 0.3 * np.ptp(V[:, 0])
    V[region, 2] = 0.1
    U = constrained_fairing(V, F, region=region)
    np.testing.assert_allclose(U[:, 2], 0.0, rtol=0, atol=1e-14)


def test_constrained_fairing_with_fixed_indices_equals_region():
    V, F = _noisy_sphere()
    region = V[:, 2] > 0.5
    a = constrained_fairing(V, F, region=region)
    b = constrained_fairing(V, F, fixed=np.flatnonzero(~region))
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-14)
    assert _roughness(a, F) < _roughness(V, F)


def test_constrained_fairing_errors():
    V, F = ddg.grid(4, 4)
    with pytest.raises(ParameterError, match="exactly one"):
        constrained_fairing(V, F)
    with pytest.raises(ParameterError, match="region"):
        constrained_fairing(V, F, region=np.ones(3, dtype=bool))
    with pytest.raises(ParameterError, match="every vertex"):
        constrained_fairing(V, F, region=np.ones(len(V), dtype=bool))
    with pytest.raises(ParameterError, match="vertex 99"):
        constrained_fairing(V, F, fixed=[99])


# -- bad arguments -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda V, F: explicit_smoothing(V, F, dt=-1.0), "dt"),
        (lambda V, F: explicit_smoothing(V, F, dt=1e-3, steps=0), "steps"),
        (lambda V, F: implicit_smoothing(V, F, dt=0.0), "dt"),
        (lambda V, F: implicit_smoothing(V, F, dt=1e-3, steps=0), "steps"),
        (lambda V, F: implicit_smoothing(V, F, dt=1e-3, laplacian="graph"), "laplacian"),
        (lambda V, F: mean_curvature_flow(V, F, dt=-1e-3), "dt"),
        (lambda V, F: fairing(V, F, weight=-1.0), "weight"),
        (lambda V, F: ImplicitSmoothingSolver(V, F, dt=1e-3).step(V[:3]), "U"),
    ],
)
def test_bad_arguments_name_the_parameter(call, name):
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    with pytest.raises(ParameterError, match=f"`{name}`") as info:
        call(V, F)
    assert info.value.parameter == name


# -- reviewer additions ------------------------------------------------------------------


def test_cmcf_freezes_W_and_rebuilds_only_the_mass_by_hand():
    # Kazhdan et al. 2012: (A^k + dt W^0) V^{k+1} = A^k V^k; plain MCF uses W^k
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=16, n_minor=8)
    dt = 0.05
    W0 = ddg.cotan_laplacian(V, F)
    A = ddg.mass_matrix(V, F)
    V1 = np.linalg.solve((A + dt * W0).toarray(), A @ V)
    A1 = ddg.mass_matrix(V1, F)
    c2 = np.linalg.solve((A1 + dt * W0).toarray(), A1 @ V1)
    W1 = ddg.cotan_laplacian(V1, F)
    m2 = np.linalg.solve((A1 + dt * W1).toarray(), A1 @ V1)
    np.testing.assert_allclose(
        mean_curvature_flow(V, F, dt=dt, steps=2, conformalized=True), c2, rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(mean_curvature_flow(V, F, dt=dt, steps=2), m2, rtol=0, atol=1e-12)
    assert np.abs(c2 - m2).max() > 1e-5


def test_mcf_sphere_radius_converges_at_first_order_in_dt():
    # r(t) = sqrt(1 - 4t) at t = 0.1; the backward-Euler lag halves with dt
    # (the spatial error of the subdivision-3 sphere, ~1e-3, is left over)
    V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    exact = np.sqrt(1 - 4 * 0.1)
    r = [
        np.linalg.norm(mean_curvature_flow(V, F, dt=0.1 / s, steps=s), axis=1).mean()
        for s in (5, 10)
    ]
    e = [abs(x - exact) for x in r]
    assert e[1] < 0.012 and 1.6 < e[0] / e[1] < 2.4
    assert all(x > exact for x in r)  # backward Euler lags behind the shrinking sphere


def test_constrained_fairing_holds_unreferenced_vertices():
    # regression: a vertex used by no face made W A^-1 W singular on its row
    V, F = ddg.grid(9, 9)
    V = np.vstack([V, [[5.0, 5.0, 5.0]]])
    region = np.hypot(V[:, 0] - 0.5, V[:, 1] - 0.5) < 0.25
    V[region, 2] = 0.1
    U = constrained_fairing(V, F, region=region)
    np.testing.assert_array_equal(U[-1], V[-1])
    np.testing.assert_allclose(U[:-1, 2], 0.0, atol=1e-12)


def test_explicit_step_just_above_the_limit_grows_the_top_mode():
    # forward Euler multiplies the top mode by 1 - dt lambda_max, which leaves
    # [-1, 1] exactly when dt > 2 / lambda_max. The uniform operator does not
    # depend on the positions, so the step is linear in them and a perturbation
    # along the top eigenvector is scaled by exactly 1 - 2 f at dt = f x limit
    import scipy.linalg as sl

    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    W = ddg.uniform_laplacian(F, n_vertices=len(V)).toarray()
    deg = np.diag(W)
    lam, phi = sl.eigh(W, np.diag(deg))
    top = phi[:, -1]
    limit = explicit_time_step_limit(V, F, laplacian="uniform")
    assert limit == pytest.approx(2 / lam[-1], rel=1e-3)
    for f in (1.05, 0.95):
        dt = f * 2 / lam[-1]
        base = explicit_smoothing(V, F, dt=dt, laplacian="uniform", allow_unstable=True)
        out = explicit_smoothing(
            V + 1e-3 * top[:, None], F, dt=dt, laplacian="uniform", allow_unstable=True
        )
        c = top @ (deg[:, None] * (out - base)) / 1e-3
        np.testing.assert_allclose(c, 1 - 2 * f, rtol=1e-9)
    with pytest.raises(ParameterError, match="stability"):
        explicit_smoothing(V, F, dt=1.05 * limit, laplacian="uniform")


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), scale=st.floats(0.1, 10.0))
def test_fairing_commutes_with_rigid_motion_when_w_scales_as_length_to_minus_4(seed, scale):
    V, F = _noisy_sphere(sub=1)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    t = rng.normal(size=3)
    U0 = fairing(V, F, weight=5.0)
    U1 = fairing(scale * V @ Q.T + t, F, weight=5.0 / scale**4)
    np.testing.assert_allclose(U1, scale * U0 @ Q.T + t, rtol=0, atol=1e-9 * (scale + 1))


def test_enclosed_volume_far_from_origin_and_at_extreme_scales():
    from ddgkit.errors import DDGError

    V, F = ddg.icosphere(1.0, 2)
    V = np.round(V * 2.0**20) / 2.0**20  # dyadic: the shift below is exact
    want = enclosed_volume(V, F)
    assert abs(want - 4 * np.pi / 3) < 0.2
    assert enclosed_volume(V + 1e8, F) == pytest.approx(want, rel=1e-12)
    assert enclosed_volume(V * 2.0**300, F) == want * 2.0**900
    assert enclosed_volume(V * 2.0**-300, F) == want * 2.0**-900
    with pytest.raises(DDGError, match="exceeds the float64 range"):
        enclosed_volume(V * 1e150, F)


def test_time_step_limit_of_a_mesh_without_stiffness_raises():
    from ddgkit.errors import DegenerateError

    with pytest.raises(DegenerateError, match="zero area.*no finite time-step limit") as info:
        explicit_time_step_limit(np.zeros((3, 3)), [[0, 1, 2]])
    assert info.value.face == 0
    with pytest.raises(DegenerateError, match="no faces"):
        explicit_time_step_limit(np.zeros((3, 3)), np.zeros((0, 3), dtype=int))
    # the graph Laplacian does not see the geometry: finite and positive
    assert 0 < explicit_time_step_limit(np.zeros((3, 3)), [[0, 1, 2]], laplacian="uniform") < 2


def test_fairing_with_a_collapsed_face_is_finite():
    V, F = ddg.disk(1.0, 2)
    V = V.copy()
    V[F[0]] = V[F[0, 0]]
    for w in (1e-3, 1.0, 1e3):
        U = fairing(V, F, weight=w)
        assert U.shape == V.shape and np.isfinite(U).all()
        assert np.abs(U).max() <= 1.0 + 1e-9  # stays within the unit disk's extent
    # the mixed form solves the same system: on a healthy mesh it agrees with Cholesky
    from ddgkit.smoothing.energy import _MixedFairing

    V, F = ddg.icosphere(1.0, 1)
    W, a = ddg.laplacian_operators(V, F, laplacian="cotan")
    np.testing.assert_allclose(
        _MixedFairing(W, a, 2.0).solve(2.0 * a[:, None] * V), fairing(V, F, weight=2.0), atol=1e-12
    )


def test_a_step_far_too_large_for_a_tiny_mesh_names_dt():
    V, F = ddg.icosphere(1.0, 1)
    for fn in (ddg.mean_curvature_flow, ddg.implicit_smoothing):
        with pytest.raises(ParameterError, match=r"`dt` = 0.001 is far too large") as info:
            fn(V * 1e-10, F, dt=1e-3)
        assert info.value.parameter == "dt"
        # the same flow in consistent units is fine: dt scales with length squared
        np.testing.assert_allclose(
            fn(V * 1e-10, F, dt=1e-3 * 1e-20) / 1e-10, fn(V, F, dt=1e-3), rtol=1e-9, atol=1e-12
        )


def _with_unused_nan():
    V, F = ddg.icosphere(1.0, 1)
    return np.vstack([V, [np.nan, 5.0, np.inf], [7.0, 8.0, 9.0]]), F


@pytest.mark.parametrize(
    "call",
    [
        lambda V, F: ddg.explicit_smoothing(V, F, dt=1e-3, steps=2),
        lambda V, F: ddg.explicit_smoothing(V, F, dt=1e-3, preserve_volume=True),
        lambda V, F: ddg.implicit_smoothing(V, F, dt=1e-2, steps=2),
        lambda V, F: ddg.implicit_smoothing(V, F, dt=1e-2, preserve_volume=True),
        lambda V, F: ddg.mean_curvature_flow(V, F, dt=1e-2, steps=2, preserve_volume=True),
        lambda V, F: ddg.mean_curvature_flow(V, F, dt=1e-2, conformalized=True),
        lambda V, F: ddg.fairing(V, F, weight=1.0),
        lambda V, F: ddg.constrained_fairing(V, F, fixed=[0, 1, 2]),
        lambda V, F: ImplicitSmoothingSolver(V, F, dt=1e-2).step(V, steps=3),
        lambda V, F: FairingSolver(V, F, weight=3.0).solve(V),
    ],
    ids=[
        "explicit",
        "explicit-vol",
        "implicit",
        "implicit-vol",
        "mcf",
        "cmcf",
        "fairing",
        "constrained",
        "implicit-solver",
        "fairing-solver",
    ],
)
def test_unused_rows_pass_through_unchanged_nan_included(call):
    V, F = _with_unused_nan()
    U = call(V, F)
    assert U.shape == V.shape
    np.testing.assert_array_equal(U[-2:], V[-2:])  # NaN and inf in place, bit for bit
    assert np.isfinite(U[:-2]).all()
    # the used rows are exactly what the mesh without the extra vertices gives
    np.testing.assert_allclose(U[:-2], call(V[:-2], F), rtol=0, atol=1e-12)


def test_nan_in_a_used_vertex_is_still_refused():
    V, F = ddg.icosphere(1.0, 1)
    s = ImplicitSmoothingSolver(V, F, dt=1e-2)
    U = V.copy()
    U[4, 1] = np.nan
    with pytest.raises(ParameterError, match="vertex 4") as info:
        s.step(U)
    assert info.value.vertex == 4
    with pytest.raises(ParameterError, match="vertex 4"):
        FairingSolver(V, F, weight=1.0).solve(U)


# -- fast paths of ImplicitSmoothingSolver.step (issue 7) ---------------------------


def test_step_fast_path_equals_the_validated_path():
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    s = ImplicitSmoothingSolver(V, F, dt=1e-2)
    fast = s.step(V)  # float64 ndarray: validated by its finite sum, not copied
    slow = s.step(V.tolist())  # a list takes the copying validation
    np.testing.assert_array_equal(fast, slow)
    np.testing.assert_array_equal(s.step(V[:, 0]), fast[:, 0])
    assert not np.shares_memory(fast, V)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_step_fast_path_still_names_a_non_finite_vertex(bad):
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    s = ImplicitSmoothingSolver(V, F, dt=1e-2)
    U = V.copy()
    U[7, 1] = bad
    with pytest.raises(ParameterError, match="vertex 7") as info:
        s.step(U)
    assert info.value.vertex == 7


def test_step_finite_values_whose_sum_overflows_are_accepted():
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    s = ImplicitSmoothingSolver(V, F, dt=1e-2)
    u = np.full(len(V), 1e308)  # the sum overflows; the slow check accepts it
    np.testing.assert_allclose(s.step(u), u, rtol=1e-12)


def test_step_results_do_not_share_the_reused_right_hand_side_buffer():
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    s = ImplicitSmoothingSolver(V, F, dt=1e-2)
    first = s.step(V)
    kept = first.copy()
    s.step(2.0 * V)  # same shape: the buffer is reused
    np.testing.assert_array_equal(first, kept)  # the earlier result is untouched
    np.testing.assert_array_equal(s.step(V[:, :2]), kept[:, :2])  # other shape
    np.testing.assert_array_equal(s.step(V, steps=2), s.step(first))


def test_solver_leaves_the_callers_arrays_writeable():
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F, dtype=np.int64)  # as_mesh may pass these through
    s = ImplicitSmoothingSolver(V, F, dt=1e-2)
    assert V.flags.writeable and F.flags.writeable
    assert not s.V.flags.writeable and not s.F.flags.writeable


def test_step_mass_product_is_the_same_for_every_layout():
    """A u as one flat product on C-ordered (n, c) fields, broadcast otherwise: same bits."""
    V, F = _noisy_sphere()
    s = ImplicitSmoothingSolver(V, F, dt=1e-2)
    a = ddg.vertex_areas(V, F)
    want = spla.spsolve(sp.csc_array(s.A + 1e-2 * s.W), a[:, None] * V)
    got = s.step(V)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(s.step(np.asfortranarray(V)), got)  # the broadcast route
    np.testing.assert_array_equal(s.step(V[:, :2].copy()), got[:, :2])  # two columns after three
    np.testing.assert_array_equal(s.step(V.copy()), got)  # and back to three
