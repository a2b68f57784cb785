"""Applications on point clouds (SCOPE P3): heat-method distance and eigenpairs."""

import numpy as np
import pytest

from ddgkit.errors import MeshError, ParameterError
from ddgkit.geodesics import PointCloudHeatSolver, point_cloud_heat_distance
from ddgkit.pointcloud import point_cloud_laplacian
from ddgkit.spectral import point_cloud_eigenpairs


def fibonacci_sphere(n, radius=1.0):
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    phi = np.pi * (1.0 + 5.0**0.5) * i
    r = np.sqrt(1.0 - z * z)
    return radius * np.c_[r * np.cos(phi), r * np.sin(phi), z]


#: l (l + 1) with multiplicity 2 l + 1, l = 0..4: the first 25 eigenvalues of the unit sphere
SPHERE = np.array([l * (l + 1) for l in range(5) for _ in range(2 * l + 1)], dtype=float)


def great_circle(P, src):
    return np.arccos(np.clip(P @ P[src], -1.0, 1.0))


@pytest.fixture(scope="module")
def sphere10k():
    return fibonacci_sphere(10_000)


@pytest.fixture(scope="module")
def heat10k(sphere10k):
    return PointCloudHeatSolver(sphere10k)


def test_heat_distance_on_the_sphere(sphere10k, heat10k):
    P = sphere10k
    src = int(np.argmax(P[:, 2]))
    d = heat10k.distance(src)
    ex = great_circle(P, src)
    assert d[src] == 0.0 and d.min() == 0.0
    far = ex > 0.1
    rel = np.abs(d - ex)[far] / ex[far]
    # measured: largest error 1.43 % of the largest distance pi, mean relative error
    # 1.40 % (potpourri3d: 1.44 % and 1.44 %); the heat method's smoothing with t = h^2
    assert np.abs(d - ex).max() < 0.02 * np.pi
    assert rel.mean() < 0.02
    # two sources: the nearer one counts
    src2 = int(np.argmin(P[:, 2]))
    d2 = heat10k.distance([src, src2])
    ex2 = np.minimum(ex, great_circle(P, src2))
    assert np.abs(d2 - ex2).max() < 0.02 * np.pi


def test_heat_distance_is_rigid_and_scales(sphere10k):
    P = sphere10k[::4]
    d = point_cloud_heat_distance(P, 7)
    rng = np.random.default_rng(0)
    R, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    d2 = point_cloud_heat_distance(3.0 * P @ R.T + 1.0, 7)
    np.testing.assert_allclose(d2, 3.0 * d, rtol=1e-7, atol=1e-9)


def test_solver_operators_and_errors(sphere10k, heat10k):
    W, A = point_cloud_laplacian(sphere10k)
    assert abs(heat10k.W - W).max() == 0.0 and abs(heat10k.A - A).max() == 0.0
    assert heat10k.t > 0 and "PointCloudHeatSolver" in repr(heat10k)
    with pytest.raises(ParameterError, match="sources"):
        heat10k.distance(10_000)
    with pytest.raises(ParameterError, match="`t`"):
        PointCloudHeatSolver(sphere10k[:100], n_neighbors=10, t=-1.0)
    Q = sphere10k[:100].copy()
    Q[50] = Q[10]
    with pytest.raises(MeshError, match="point 50 equals point 10"):
        PointCloudHeatSolver(Q, n_neighbors=10)


def test_two_pieces_are_apart():
    S = fibonacci_sphere(800)
    P = np.r_[S, S + [5.0, 0, 0]]
    d = PointCloudHeatSolver(P, n_neighbors=12).distance(0)
    assert np.isfinite(d[:800]).all() and np.isinf(d[800:]).all()


def test_eigenvalues_on_the_sphere(sphere10k):
    ep = point_cloud_eigenpairs(sphere10k, 25)
    assert abs(ep.values[0]) < 1e-10
    # measured at 10k Fibonacci points: within 0.27 % of l (l + 1) (robust-laplacian's
    # operator: 0.32 %); random uniform points are noisier (5.7 % at 10k, both codes)
    np.testing.assert_allclose(ep.values[1:], SPHERE[1:], rtol=5e-3)
    _, A = point_cloud_laplacian(sphere10k)
    G = ep.vectors.T @ (A @ ep.vectors)
    np.testing.assert_allclose(G, np.eye(25), atol=1e-9)
    # the l = 1 eigenfunctions are the coordinates: their span holds x, y and z
    X = ep.vectors[:, 1:4]
    coef, *_ = np.linalg.lstsq(X, sphere10k, rcond=None)
    res = np.linalg.norm(X @ coef - sphere10k) / np.linalg.norm(sphere10k)
    assert res < 1e-2


def test_eigenpairs_errors():
    P = fibonacci_sphere(200)
    with pytest.raises(ParameterError, match="`k`"):
        point_cloud_eigenpairs(P, 0)
    with pytest.raises(ParameterError, match="`k`"):
        point_cloud_eigenpairs(P, 201)
    with pytest.raises(ParameterError, match="sigma"):
        point_cloud_eigenpairs(P, 3, sigma=1.0)
    small = point_cloud_eigenpairs(P, 4, n_neighbors=12)  # dense path
    # 200 points: measured 1.94, 1.95, 2.09 for the l = 1 triple 2
    np.testing.assert_allclose(small.values[1:], 2.0, rtol=0.06)


@pytest.mark.slow
def test_eigenvalues_and_distance_at_100k():
    P = fibonacci_sphere(100_000)
    ep = point_cloud_eigenpairs(P, 25)
    # the check: within 2 % of l (l + 1) at 100k points; measured 0.025 %,
    # and the distance within 1.26 % of pi
    np.testing.assert_allclose(ep.values[1:], SPHERE[1:], rtol=0.02)
    src = int(np.argmax(P[:, 2]))
    d = PointCloudHeatSolver(P).distance(src)
    ex = great_circle(P, src)
    assert np.abs(d - ex).max() < 0.02 * np.pi


@pytest.mark.crosscheck
def test_heat_distance_against_potpourri3d(sphere10k, heat10k):
    pp3d = pytest.importorskip("potpourri3d")
    P = sphere10k
    src = int(np.argmax(P[:, 2]))
    d = heat10k.distance(src)
    dq = pp3d.PointCloudHeatSolver(P).compute_distance(src)
    # measured: 0.058 % of pi apart at most; both 1.4 % from the great-circle distance
    assert np.abs(d - dq).max() < 2e-3 * np.pi
