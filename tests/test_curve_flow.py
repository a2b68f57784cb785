"""Tests for ddgkit.curves.flow: Laplacian curve smoothing (SCOPE C8, A1; thesis Sec. 4.1.1)."""

import numpy as np
import pytest
import scipy.sparse as sp

from ddgkit.curves import (
    CurveSmoother,
    curve_curvature,
    curve_laplacian,
    curve_length,
    curve_mass_matrix,
    smooth_curve,
)
from ddgkit.errors import CurveError, ParameterError
from ddgkit.shapes import circle, helix


def signed_area(X):
    x, y = X[:, 0], X[:, 1]
    return 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)


@pytest.fixture
def noisy_circle(rng):
    return circle(120, 1.0) + 0.03 * rng.normal(size=(120, 2))


# -- operator -----------------------------------------------------------------------------


def test_laplacian_by_hand():
    # edges 1 and 2: W = [[1, -1, 0], [-1, 1 + 1/2, -1/2], [0, -1/2, 1/2]]
    W = curve_laplacian([[0, 0], [1, 0], [3, 0]])
    assert isinstance(W, sp.csr_array)
    np.testing.assert_allclose(W.toarray(), [[1, -1, 0], [-1, 1.5, -0.5], [0, -0.5, 0.5]])
    # uniform: every length replaced by the mean 1.5
    Wu = curve_laplacian([[0, 0], [1, 0], [3, 0]], weights="uniform")
    np.testing.assert_allclose(Wu.toarray(), np.array([[1, -1, 0], [-1, 2, -1], [0, -1, 1]]) / 1.5)
    M = curve_mass_matrix([[0, 0], [1, 0], [3, 0]])
    assert isinstance(M, sp.csr_array)
    np.testing.assert_allclose(M.diagonal(), [0.5, 1.5, 1.0])


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("weights", ["uniform", "length"])
def test_laplacian_is_symmetric_psd_with_constant_null_space(closed, weights, rng):
    P = rng.normal(size=(15, 3))
    W = curve_laplacian(P, closed=closed, weights=weights)
    D = W.toarray()
    np.testing.assert_allclose(D, D.T, atol=0)
    np.testing.assert_allclose(D @ np.ones(15), 0, atol=1e-12 * np.abs(D).max())
    ev = np.linalg.eigvalsh(D)
    assert ev[0] > -1e-12 * ev[-1] and ev[1] > 1e-10  # PSD, one zero eigenvalue (connected)
    M = curve_mass_matrix(P, closed=closed, weights=weights).diagonal()
    if weights == "length":
        assert M.sum() == pytest.approx(curve_length(P, closed=closed))


def test_uniform_operator_is_the_second_difference_over_h_squared():
    # closed regular polygon: -(M^-1 W P)_i = (P_{i-1} - 2 P_i + P_{i+1}) / h^2
    P = circle(16, 2.0)
    h = 4.0 * np.sin(np.pi / 16)
    W = curve_laplacian(P, closed=True, weights="uniform")
    m = curve_mass_matrix(P, closed=True, weights="uniform").diagonal()
    second = (np.roll(P, 1, 0) - 2 * P + np.roll(P, -1, 0)) / h**2
    np.testing.assert_allclose(-(W @ P) / m[:, None], second, atol=1e-12)


# -- explicit stability ---------------------------------------------------------------------------


def test_stability_limit_is_h_squared_over_two():
    P = circle(40, 3.0)
    h = 6.0 * np.sin(np.pi / 40)
    s = CurveSmoother(P, closed=True, dt=1e-6, method="explicit")
    assert s.dt_max == pytest.approx(h * h / 2, rel=1e-12)
    # open, fixed or free ends: still h^2 / 2 (free end rows have the same W_ii / M_ii)
    Q = np.c_[np.arange(10.0), np.zeros(10)]
    for ends in ("fixed", "free"):
        assert CurveSmoother(Q, dt=0.1, method="explicit", ends=ends).dt_max == pytest.approx(0.5)


def test_explicit_above_the_limit_raises():
    P = circle(40, 3.0)
    dt_max = CurveSmoother(P, closed=True, dt=1e-6, method="explicit").dt_max
    with pytest.raises(ParameterError, match="stability limit") as e:
        smooth_curve(P, closed=True, dt=1.01 * dt_max, method="explicit")
    assert e.value.parameter == "dt"
    # implicit takes any step
    smooth_curve(P, closed=True, dt=100 * dt_max, method="implicit")


def test_explicit_at_the_limit_does_not_grow():
    # the highest mode of an even closed polygon is (-1)^i: at dt = h^2/2 it flips sign, no growth
    k = 40
    P = circle(k, 1.0)
    noise = 1e-3 * np.c_[(-1.0) ** np.arange(k), np.zeros(k)]
    s = CurveSmoother(P + noise, closed=True, dt=1e-9, method="explicit")
    X = smooth_curve(P + noise, closed=True, dt=s.dt_max, steps=200, method="explicit")
    assert np.abs(X).max() < 1.01


def test_explicit_matches_the_thesis_algorithm():
    # thesis Alg. 5 interior rows: gamma + dt_th * (gamma_{i-1} - 2 gamma_i + gamma_{i+1}) / 2,
    # which is dt = dt_th * h^2 / 2 with ddgkit's uniform operator
    P = np.c_[np.linspace(0, 4, 9), np.sin(np.linspace(0, 4, 9))]
    h = np.linalg.norm(np.diff(P, axis=0), axis=1).mean()
    dt_th = 0.3
    X = smooth_curve(P, dt=dt_th * h * h / 2, method="explicit")
    want = P.copy()
    want[1:-1] += dt_th * 0.5 * (P[:-2] - 2 * P[1:-1] + P[2:])
    np.testing.assert_allclose(X, want, atol=1e-14)


# -- behaviour -------------------------------------------------------------------------------------


@pytest.mark.parametrize("weights", ["uniform", "length"])
def test_implicit_smoothing_reduces_curvature_variance(noisy_circle, weights):
    before = curve_curvature(noisy_circle, closed=True).var()
    X = smooth_curve(noisy_circle, closed=True, dt=1e-3, steps=5, weights=weights)
    after = curve_curvature(X, closed=True).var()
    assert after < 0.05 * before


@pytest.mark.parametrize("method", ["implicit", "explicit"])
def test_fixed_ends_stay_fixed(method, rng):
    P = helix(50) + 0.05 * rng.normal(size=(50, 3))
    s = CurveSmoother(P, dt=1e-3, method=method)
    X = s.step(P, steps=10)
    np.testing.assert_array_equal(X[[0, -1]], P[[0, -1]])
    assert np.abs(X[1:-1] - P[1:-1]).max() > 1e-3


def test_free_ends_move_and_the_weighted_centroid_is_conserved(rng):
    # 1^T W = 0, so sum_i m_i x_i is invariant under the implicit step
    P = np.cumsum(rng.normal(size=(30, 2)), axis=0)
    s = CurveSmoother(P, dt=0.5, ends="free", weights="length")
    m = s.M.diagonal()
    X = s.step(P, steps=3)
    assert np.abs(X[0] - P[0]).max() > 1e-3
    np.testing.assert_allclose(m @ X, m @ P, rtol=1e-12)


def test_closed_curve_shrinks_without_preservation(noisy_circle):
    X = smooth_curve(noisy_circle, closed=True, dt=1e-2, steps=10)
    assert abs(signed_area(X)) < abs(signed_area(noisy_circle))
    assert curve_length(X, closed=True) < curve_length(noisy_circle, closed=True)


@pytest.mark.parametrize("method", ["implicit", "explicit"])
def test_area_is_preserved_when_asked(noisy_circle, method):
    dt = 1e-2 if method == "implicit" else 1e-5
    X = smooth_curve(noisy_circle, closed=True, dt=dt, steps=20, method=method, preserve="area")
    assert signed_area(X) == pytest.approx(signed_area(noisy_circle), abs=1e-10)
    assert curve_curvature(X, closed=True).var() < curve_curvature(noisy_circle, closed=True).var()


def test_length_is_preserved_when_asked(noisy_circle, rng):
    X = smooth_curve(noisy_circle, closed=True, dt=1e-2, steps=20, preserve="length")
    assert curve_length(X, closed=True) == pytest.approx(
        curve_length(noisy_circle, closed=True), rel=1e-12)
    Y = helix(40) + 0.05 * rng.normal(size=(40, 3))
    Z = smooth_curve(Y, dt=1e-2, steps=5, ends="free", preserve="length")
    assert curve_length(Z) == pytest.approx(curve_length(Y), rel=1e-12)


@pytest.mark.parametrize("k", [3, 4, 31])
@pytest.mark.parametrize("closed, ends", [(True, "fixed"), (False, "fixed"), (False, "free")])
@pytest.mark.parametrize("weights", ["uniform", "length"])
def test_implicit_step_solves_the_backward_euler_system(k, closed, ends, weights, rng):
    # reference: dense solve of (M + dt W) X = M X0 with the fixed rows replaced by identity
    P = rng.normal(size=(k, 3))
    dt = 0.37
    X = CurveSmoother(P, closed=closed, dt=dt, weights=weights, ends=ends).step(P)
    W = curve_laplacian(P, closed=closed, weights=weights).toarray()
    M = curve_mass_matrix(P, closed=closed, weights=weights).toarray()
    A, b = M + dt * W, M @ P
    if not closed and ends == "fixed":
        for i in (0, k - 1):
            A[i] = 0
            A[i, i] = 1
            b[i] = P[i]
    np.testing.assert_allclose(X, np.linalg.solve(A, b), rtol=1e-12, atol=1e-12)


def test_two_point_curve_with_fixed_ends_does_not_move():
    P = np.array([[0.0, 0], [1, 1]])
    for method in ("implicit", "explicit"):
        np.testing.assert_array_equal(smooth_curve(P, dt=1.0, steps=3, method=method), P)


def test_implicit_and_explicit_agree_for_small_steps(noisy_circle):
    dt = 1e-6
    a = smooth_curve(noisy_circle, closed=True, dt=dt, steps=10, method="implicit")
    b = smooth_curve(noisy_circle, closed=True, dt=dt, steps=10, method="explicit")
    moved = np.abs(a - noisy_circle).max()
    assert np.abs(a - b).max() < 1e-2 * moved  # first-order schemes differ by O(dt^2) per step


def test_one_factorisation_serves_all_steps(noisy_circle):
    s = CurveSmoother(noisy_circle, closed=True, dt=1e-3)
    np.testing.assert_allclose(s.step(s.step(noisy_circle, steps=2), steps=3),
                               s.step(noisy_circle, steps=5), atol=1e-14)
    assert s.step(noisy_circle, steps=0) is not noisy_circle
    np.testing.assert_array_equal(s.step(noisy_circle, steps=0), noisy_circle)


def test_smoother_exposes_its_operator(noisy_circle):
    s = CurveSmoother(noisy_circle, closed=True, dt=1e-3, weights="length")
    assert (s.W != curve_laplacian(noisy_circle, closed=True)).nnz == 0
    assert s.method == "implicit" and s.weights == "length" and s.closed and s.preserve is None
    assert "CurveSmoother(k=120" in repr(s)
    with pytest.raises(ValueError):
        s.W.data[0] = 1.0  # read-only


def test_input_is_not_modified(noisy_circle):
    before = noisy_circle.copy()
    smooth_curve(noisy_circle, closed=True, dt=1e-3, steps=2)
    np.testing.assert_array_equal(noisy_circle, before)


# -- errors --------------------------------------------------------------------------------------


def test_flow_errors():
    P = circle(10)
    with pytest.raises(ParameterError, match="dt"):
        smooth_curve(P, closed=True, dt=0)
    with pytest.raises(ParameterError, match="method"):
        smooth_curve(P, closed=True, dt=1e-3, method="rk4")
    with pytest.raises(ParameterError, match="closed plane curve"):
        smooth_curve(np.c_[P, np.zeros(10)], closed=True, dt=1e-3, preserve="area")
    with pytest.raises(ParameterError, match="fixed"):
        smooth_curve(P, dt=1e-3, preserve="length")  # open with fixed ends
    with pytest.raises(CurveError, match=r"shape \(10, 2\)"):
        CurveSmoother(P, closed=True, dt=1e-3).step(P[:9])
    with pytest.raises(CurveError, match="edge 1"):
        curve_laplacian([[0, 0], [1, 0], [1, 0]])
    with pytest.raises(ParameterError, match="steps"):
        CurveSmoother(P, closed=True, dt=1e-3).step(P, steps=-1)
