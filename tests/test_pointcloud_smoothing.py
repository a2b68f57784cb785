"""Tests for ddgkit.smoothing.point_cloud (SCOPE P3): backward-Euler smoothing on points."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import ddgkit as ddg
from ddgkit.errors import MeshError, ParameterError


def fibonacci_sphere(n, radius=1.0):
    i = np.arange(n) + 0.5
    z = 1 - 2 * i / n
    phi = np.pi * (1 + 5**0.5) * i
    r = np.sqrt(1 - z * z)
    return radius * np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


@pytest.fixture(scope="module")
def sphere():
    return fibonacci_sphere(4000)


def test_one_step_is_the_backward_euler_solve(sphere):
    P = sphere
    u = np.sin(3 * P[:, 0]) + P[:, 1] * P[:, 2]
    W, A = ddg.point_cloud_laplacian(P, n_neighbors=12)
    ref = spla.spsolve(sp.csc_matrix(A + 0.02 * W), A @ u)
    v = ddg.point_cloud_smoothing(P, u, dt=0.02, n_neighbors=12)
    np.testing.assert_allclose(v, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    # two steps are two solves; the integral of u is kept by every step
    v2 = ddg.point_cloud_smoothing(P, u, dt=0.02, steps=2, n_neighbors=12)
    np.testing.assert_allclose(v2, spla.spsolve(sp.csc_matrix(A + 0.02 * W), A @ ref),
                               rtol=0, atol=1e-12)
    a = A.diagonal()
    assert abs(a @ v2 - a @ u) < 1e-12 * np.abs(a * u).sum()


@pytest.mark.parametrize(("f", "lam"), [
    (lambda P: P[:, 2], 2.0),                              # l = 1
    (lambda P: 3 * P[:, 2] ** 2 - 1, 6.0),                 # l = 2
    (lambda P: P[:, 0] * P[:, 1] * P[:, 2], 12.0),         # l = 3
])
def test_spherical_harmonics_are_damped_by_one_over_one_plus_dt_lambda(sphere, f, lam):
    """Y_l is an eigenfunction of the sphere's Laplacian with eigenvalue l (l + 1):
    one step of size dt multiplies it by 1 / (1 + dt l (l + 1))."""
    u = f(sphere)
    for dt in (0.01, 0.1):
        v = ddg.point_cloud_smoothing(sphere, u, dt=dt, n_neighbors=12)
        factor = (u @ v) / (u @ u)
        assert factor == pytest.approx(1 / (1 + dt * lam), rel=2e-3 * (1 + dt * lam))
        # and the shape is kept: v is still (nearly) a multiple of u
        assert np.abs(v - factor * u).max() < 0.02 * np.abs(v).max()


def test_positions_by_default_shrink_the_sphere(sphere):
    # x, y, z are l = 1 modes of the sphere of radius R: eigenvalue 2 / R^2
    for R in (1.0, 3.0):
        P = R * sphere
        X = ddg.point_cloud_smoothing(P, dt=0.05 * R * R, n_neighbors=12)
        r = np.linalg.norm(X, axis=1)
        np.testing.assert_allclose(r, R / (1 + 2 * 0.05), rtol=5e-3)
        np.testing.assert_allclose(X.mean(axis=0), 0.0, atol=1e-3 * R)


def test_rigid_motion_and_power_of_two_scale(sphere):
    rng = np.random.default_rng(1)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    P = sphere[:800] * [1.0, 0.7, 0.4]
    u = np.cos(2 * P[:, 0]) + P[:, 2]
    v = ddg.point_cloud_smoothing(P, u, dt=0.01, n_neighbors=10)
    moved = ddg.point_cloud_smoothing(P @ Q.T + [5.0, -2.0, 1.0], u, dt=0.01, n_neighbors=10)
    np.testing.assert_allclose(moved, v, rtol=0, atol=1e-9)
    X1 = ddg.point_cloud_smoothing(P, dt=0.01, n_neighbors=10)
    for k in (-500, -40, 40, 500):  # the same flow in other units: P s, dt s^2
        s = 2.0**k
        vs = ddg.point_cloud_smoothing(P * s, u, dt=0.01 * s * s, n_neighbors=10)
        np.testing.assert_allclose(vs, v, rtol=0, atol=1e-12)
        X = ddg.point_cloud_smoothing(P * s, dt=0.01 * s * s, n_neighbors=10)
        np.testing.assert_allclose(X / s, X1, rtol=0, atol=1e-12)
    # coordinates near the float64 limit: dt = 1 is a tiny step there; finite, nearly P
    big = P * 2.0**1020
    X = ddg.point_cloud_smoothing(big, dt=1.0, n_neighbors=10)
    assert np.isfinite(X).all()
    np.testing.assert_allclose(X / 2.0**1020, P, rtol=0, atol=1e-12)


def test_bad_input_is_named(sphere):
    P = sphere[:100]
    with pytest.raises(MeshError, match="100 rows"):
        ddg.point_cloud_smoothing(P, np.zeros(99), dt=0.1)
    u = np.zeros(100)
    u[17] = np.nan
    with pytest.raises(MeshError, match="point 17") as info:
        ddg.point_cloud_smoothing(P, u, dt=0.1, n_neighbors=10)
    assert info.value.vertex == 17
    with pytest.raises(ParameterError, match="dt"):
        ddg.point_cloud_smoothing(P, dt=0.0)
    with pytest.raises(ParameterError, match="steps"):
        ddg.point_cloud_smoothing(P, dt=0.1, steps=0)
    Q = P.copy()
    Q[40] = Q[3]
    with pytest.raises(MeshError, match="point 40 equals point 3"):
        ddg.point_cloud_smoothing(Q, dt=0.1)
    for scale, dt in ((2.0**-1000, 1e-280), (1.0, 1e300)):
        with pytest.raises(ParameterError, match="far too large for this point cloud") as info:
            ddg.point_cloud_smoothing(P * scale, dt=dt, n_neighbors=10)
        assert info.value.parameter == "dt"
