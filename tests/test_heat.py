"""Tests for ddgkit.heat (SCOPE A7)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import ParameterError
from ddgkit.heat import (
    HeatSolver,
    delta_function,
    heat_diffusion,
    indicator_function,
    random_function,
)
from ddgkit.spectral import spectral_heat


def _sphere(sub=2):
    return ddg.icosphere(radius=1.0, subdivisions=sub)


# -- initial functions -------------------------------------------------------------------


def test_delta_has_unit_integral():
    V, F = _sphere()
    a = ddg.vertex_areas(V, F)
    for src in (0, [3, 9, 3]):
        u = delta_function(V, F, src)
        assert a @ u == pytest.approx(1.0, rel=1e-14)
    u = delta_function(V, F, [3, 9])
    assert np.flatnonzero(u).tolist() == [3, 9]
    assert u[3] * a[3] == pytest.approx(0.5)


def test_indicator_and_random():
    assert indicator_function(3, np.array([True, False, True])).tolist() == [1.0, 0.0, 1.0]
    assert indicator_function(3, 1).tolist() == [0.0, 1.0, 0.0]
    r = random_function(10, seed=4, columns=2)
    assert r.shape == (10, 2) and np.array_equal(r, random_function(10, seed=4, columns=2))
    assert not np.array_equal(random_function(10, seed=1), random_function(10, seed=2))


# -- conservation, maximum principle, spreading ----------------------------------------------


@pytest.mark.parametrize("make", [lambda: _sphere(), lambda: ddg.torus(2.0, 0.7, 24, 12)])
def test_total_heat_is_conserved_on_closed_meshes(make):
    V, F = make()
    a = ddg.vertex_areas(V, F)
    u0 = random_function(len(V), seed=3)
    series = HeatSolver(V, F, dt=0.05).run(u0, steps=20)
    np.testing.assert_allclose(series @ a, a @ u0, rtol=0, atol=1e-10 * np.abs(u0).max() * a.sum())


def test_total_heat_is_conserved_with_neumann_boundary(flat_grid):
    V, F = flat_grid
    a = ddg.vertex_areas(V, F)
    u0 = indicator_function(len(V), V[:, 0] < 0.3)
    series = heat_diffusion(V, F, u0, t=0.5, steps=10)
    np.testing.assert_allclose(series @ a, a @ u0, rtol=1e-12)


def test_maximum_principle_on_a_delaunay_mesh():
    # an icosphere is Delaunay, so A + dt W is an M-matrix
    V, F = _sphere(3)
    W = ddg.cotan_laplacian(V, F)
    assert (W - ddg.mass_matrix(V, F) * 0).tocoo().data[np.not_equal(*W.tocoo().coords)].max() <= 0
    u0 = indicator_function(len(V), V[:, 2] > 0.3)
    series = HeatSolver(V, F, dt=0.01).run(u0, steps=10)
    assert series.max() <= 1.0 + 1e-12 and series.min() >= -1e-12
    assert np.all(np.diff(series.max(axis=1)) <= 1e-12)  # the maximum never grows
    assert np.all(np.diff(series.min(axis=1)) >= -1e-12)


def test_delta_spreads():
    V, F = _sphere(3)
    u0 = delta_function(V, F, 0)
    series = HeatSolver(V, F, dt=1e-3).run(u0, steps=5)
    assert np.all(np.diff(series[:, 0]) < 0)  # the source cools
    # the heat-weighted mean squared distance from the source grows (~ 4 t early on)
    a = ddg.vertex_areas(V, F)
    spread = series @ (a * np.sum((V - V[0]) ** 2, axis=1))
    assert np.all(np.diff(spread) > 0)
    assert spread[-1] == pytest.approx(4 * 5e-3, rel=0.3)
    # at late times the distribution becomes uniform, 1 / area
    late = HeatSolver(V, F, dt=10.0).step(u0, steps=5)
    np.testing.assert_allclose(late, 1 / ddg.total_area(V, F), rtol=1e-6)


# -- agreement between the routes -------------------------------------------------------


def test_solver_matches_one_off_and_step():
    V, F = _sphere()
    u0 = random_function(len(V), seed=1)
    s = HeatSolver(V, F, dt=0.02)
    run = s.run(u0, steps=5)
    np.testing.assert_allclose(run, heat_diffusion(V, F, u0, t=0.1, steps=5), rtol=0, atol=1e-14)
    np.testing.assert_allclose(run[-1], s.step(u0, steps=5), rtol=0, atol=1e-14)
    np.testing.assert_array_equal(run[0], u0)
    U = s.run(np.stack([u0, 2 * u0], axis=1), steps=2)
    assert U.shape == (3, len(V), 2)
    np.testing.assert_allclose(U[:, :, 1], 2 * run[:3], atol=1e-13)


def test_backward_euler_converges_to_the_spectral_solution_at_first_order():
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)  # all n modes: exact semi-discrete
    u0 = delta_function(V, F, 0)
    t = 0.2
    exact = spectral_heat(V, F, u0, times=[t], k=len(V))[0]
    errs = []
    for steps in (4, 8, 16, 32):
        u = heat_diffusion(V, F, u0, t=t, steps=steps)[-1]
        errs.append(np.abs(u - exact).max())
    rates = np.log2(np.divide(errs[:-1], errs[1:]))
    assert np.all(rates > 0.9) and np.all(rates < 1.1)


def test_spectral_heat_series_and_conservation():
    V, F = _sphere()
    u0 = random_function(len(V), seed=2)
    a = ddg.vertex_areas(V, F)
    times = [0.0, 0.1, 1.0]
    S = spectral_heat(V, F, u0, times=times, k=len(V))
    assert S.shape == (3, len(V))
    np.testing.assert_allclose(S[0], u0, atol=1e-10)  # all modes reproduce u0
    np.testing.assert_allclose(S @ a, a @ u0, rtol=1e-10, atol=1e-10)
    X = spectral_heat(V, F, np.stack([u0, -u0], axis=1), times=times, k=20)
    np.testing.assert_allclose(X[:, :, 1], -spectral_heat(V, F, u0, times=times, k=20), atol=1e-12)


def test_spectral_heat_on_sphere_harmonic():
    # z is an l = 1 harmonic, so u(t) = exp(-2 t) z
    V, F = ddg.icosphere(radius=1.0, subdivisions=3)
    S = spectral_heat(V, F, V[:, 2], times=[0.5], k=4)
    np.testing.assert_allclose(S[0], np.exp(-1.0) * V[:, 2], atol=5e-3)


def test_heat_kernel_signature_is_the_diagonal_of_the_heat_kernel():
    # HKS(x, t) = heat at x after time t from a unit delta at x
    from ddgkit.spectral import heat_kernel_signature

    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    t = 0.3
    h = heat_kernel_signature(V, F, [t], k=len(V))[:, 0]
    for x in (0, 17):
        u = spectral_heat(V, F, delta_function(V, F, x), times=[t], k=len(V))[0]
        assert u[x] == pytest.approx(h[x], rel=1e-9)


# -- errors ---------------------------------------------------------------------------------


def test_bad_arguments_name_the_parameter():
    V, F = _sphere(1)
    cases = [
        (lambda: HeatSolver(V, F, dt=-1.0), "dt"),
        (lambda: heat_diffusion(V, F, np.zeros(len(V)), t=-1.0), "t"),
        (lambda: heat_diffusion(V, F, np.zeros(len(V)), t=1.0, steps=0), "steps"),
        (lambda: HeatSolver(V, F, dt=0.1).run(np.zeros(3), 2), "u0"),
        (lambda: HeatSolver(V, F, dt=0.1).step(np.zeros(len(V)), 0), "steps"),
        (lambda: delta_function(V, F, len(V)), "vertices"),
        (lambda: spectral_heat(V, F, np.zeros(len(V)), times=[-0.1], k=3), "times"),
        (lambda: spectral_heat(V, F, np.zeros(len(V)), times=[0.1], k=len(V) + 1), "k"),
        (lambda: indicator_function(4, np.ones(3, dtype=bool)), "vertices"),
    ]
    for call, name in cases:
        with pytest.raises(ParameterError, match=f"`{name}`") as info:
            call()
        assert info.value.parameter == name


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_relabelling_vertices_permutes_the_solution(seed):
    V, F = ddg.icosphere(radius=1.0, subdivisions=1)
    rng = np.random.default_rng(seed)
    p = rng.permutation(len(V))  # new vertex i is old vertex p[i]
    inv = np.argsort(p)
    u0 = rng.normal(size=len(V))
    a = heat_diffusion(V, F, u0, t=0.3, steps=3)
    b = heat_diffusion(V[p], inv[F], u0[p], t=0.3, steps=3)
    np.testing.assert_allclose(b, a[:, p], atol=1e-12)


def _sphere_heat_kernel(cos_theta, t, lmax=60):
    # k_t(x, y) on the unit sphere = sum_l (2l + 1) / (4 pi) e^{-l(l+1)t} P_l(x . y)
    from scipy.special import eval_legendre

    return sum(
        (2 * l + 1) / (4 * np.pi) * np.exp(-l * (l + 1) * t) * eval_legendre(l, cos_theta)
        for l in range(lmax)
    )


def test_heat_from_a_delta_is_the_spherical_heat_kernel():
    # closed form through spherical harmonics; both routes converge at second order
    # in h (measured max error / max: spectral 6.4e-2, 1.5e-2; backward Euler with
    # 100 steps 6.9e-2, 2.0e-2, the rest being its O(dt) error)
    t = 0.2
    errs = {"spectral": [], "euler": []}
    for sub in (2, 3):
        V, F = _sphere(sub)
        exact = _sphere_heat_kernel(np.clip(V @ V[0], -1, 1), t)
        u0 = delta_function(V, F, 0)
        us = spectral_heat(V, F, u0, times=[t], k=100)[0]
        ue = heat_diffusion(V, F, u0, t=t, steps=100)[-1]
        errs["spectral"].append(np.abs(us - exact).max() / exact.max())
        errs["euler"].append(np.abs(ue - exact).max() / exact.max())
    assert errs["spectral"][1] < 0.017 and errs["euler"][1] < 0.025
    assert errs["spectral"][0] / errs["spectral"][1] > 3.5
    assert errs["euler"][0] / errs["euler"][1] > 2.5


def test_given_operators_with_the_libigl_sign_are_refused():
    V, F = _sphere(1)
    with pytest.raises(ParameterError, match="`W`.*negative diagonal"):
        HeatSolver(V, F, dt=0.1, W=-ddg.cotan_laplacian(V, F), A=ddg.mass_matrix(V, F))
    s = HeatSolver(V, F, dt=0.1, W=ddg.cotan_laplacian(V, F), A=ddg.mass_matrix(V, F))
    u0 = random_function(len(V), seed=5)
    np.testing.assert_allclose(s.step(u0), HeatSolver(V, F, dt=0.1).step(u0), atol=1e-14)


# -- regression: tiny meshes (reliability issue F18) -----------------------------


@pytest.mark.parametrize("s", [1e-150, 1e-100, 1e100, 1e150])
def test_delta_function_at_extreme_scales(s):
    V, F = ddg.icosphere(1.0, 2)
    base = ddg.delta_function(V, F, [0, 7])
    u = ddg.delta_function(V * s, F, [0, 7])
    assert np.abs(u * s * s - base).max() <= 1e-12 * base.max()


def test_delta_function_says_when_one_over_area_overflows():
    V, F = ddg.icosphere(1.0, 2)
    with pytest.raises(ddg.DDGError, match=r"vertex 0 .*float64 range") as e:
        ddg.delta_function(V * 1e-300, F, [0])
    assert not isinstance(e.value, ParameterError)  # the vertex is used: not a bad index


def test_delta_function_at_a_vertex_with_only_degenerate_faces():
    # the collinear face gets the small mollified area: a finite, positive value
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0], [3, 0, 0]])
    u = ddg.delta_function(V, [[0, 1, 2], [1, 3, 4]], [4])
    assert np.isfinite(u).all() and u[4] > 0 and np.count_nonzero(u) == 1


def test_spectral_heat_leaves_unused_vertices_alone():
    # reliability issue F12: a vertex no face uses adds no mode and keeps u0
    V1, F1 = ddg.icosphere(1.0, 1)
    V = np.vstack([V1, [[9.0, 9, 9]]])
    u0 = np.r_[V1[:, 2], 5.0]
    got = ddg.spectral_heat(V, F1, u0, times=[0.0, 0.3], k=20)
    want = ddg.spectral_heat(V1, F1, u0[:-1], times=[0.0, 0.3], k=20)
    np.testing.assert_allclose(got[:, :-1], want, atol=1e-12)
    assert got[:, -1].tolist() == [5.0, 5.0]
