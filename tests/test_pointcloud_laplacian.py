"""The point-cloud Laplacian (SCOPE P2): tufted local Delaunay, Sharp and Crane 2020."""

import numpy as np
import pytest
import scipy.sparse as sp

from ddgkit.errors import MeshError, ParameterError
from ddgkit.pointcloud import (
    pca_normals,
    point_cloud_laplacian,
    point_cloud_triangles,
    point_cloud_triangulation,
)


def fibonacci_sphere(n, radius=1.0):
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    phi = np.pi * (1.0 + 5.0**0.5) * i
    r = np.sqrt(1.0 - z * z)
    return radius * np.c_[r * np.cos(phi), r * np.sin(phi), z]


def random_sphere(n, seed=0):
    X = np.random.default_rng(seed).normal(size=(n, 3))
    return X / np.linalg.norm(X, axis=1, keepdims=True)


def relmax(X):
    return abs(sp.csr_array(X)).max()


@pytest.fixture(scope="module")
def sphere_ops():
    P = fibonacci_sphere(10_000)
    return P, point_cloud_laplacian(P)


def test_conventions_on_the_sphere(sphere_ops):
    P, (W, A) = sphere_ops
    n = len(P)
    assert isinstance(W, sp.csr_array) and isinstance(A, sp.csr_array)
    s = relmax(W)
    assert relmax(W - W.T) <= 1e-15 * s
    np.testing.assert_allclose(W @ np.ones(n), 0.0, atol=1e-12 * s)
    off = sp.csr_array(W - sp.diags_array(W.diagonal()))
    assert off.data.max() <= 1e-12  # non-negative weights (maximum principle)
    assert (W.diagonal() > 0).all()
    a = A.diagonal()
    assert (a > 0).all() and relmax(A - sp.diags_array(a)) == 0.0
    # the lumped mass sums the cover's area: the unit sphere's 4 pi (measured +0.005 %)
    assert A.sum() == pytest.approx(4 * np.pi, rel=1e-3)
    # PSD: the smallest eigenvalue of A^-1/2 W A^-1/2 is the constant's 0
    ia = sp.diags_array(1 / np.sqrt(a))
    lam0 = sp.linalg.eigsh(ia @ W @ ia, k=1, sigma=-1e-6, which="LM")[0][0]
    assert abs(lam0) < 1e-10


def test_mean_curvature_normal_on_the_sphere(sphere_ops):
    # L x = 2 H N with H = 1 on the unit sphere: A^-1 W P = 2 P (pointwise)
    P, (W, A) = sphere_ops
    HN = (W @ P) / A.diagonal()[:, None]
    err = np.linalg.norm(HN - 2 * P, axis=1)
    # pointwise curvature of the point-cloud operator is noisy where neighbouring fans
    # disagree (robust-laplacian's too); measured: median 0.024 %, 90th percentile 10 %
    # of |2 H N| = 2 (robust-laplacian: 0.024 % and 10 %)
    assert np.median(err) < 2e-3 * 2 and np.percentile(err, 90) < 0.2 * 2


def test_rigid_motion_and_scale():
    P = random_sphere(3000, seed=1)
    W, A = point_cloud_laplacian(P)
    rng = np.random.default_rng(5)
    R, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = 4.0 * (P @ R.T) + [1.0, -2.0, 7.0]
    W2, A2 = point_cloud_laplacian(Q)
    assert relmax(W2 - W) <= 1e-9 * relmax(W)
    assert relmax(A2 - 16.0 * A) <= 1e-9 * relmax(16.0 * A)


def test_fans_are_delaunay_and_counter_clockwise():
    P = fibonacci_sphere(2000)
    F = point_cloud_triangles(P, n_neighbors=20)
    # about 6 triangles per point, each counter-clockwise about the outward normal here
    assert 5.5 < len(F) / len(P) < 6.5
    # the Fibonacci fans on the sphere agree: nearly every triangle is found 3 times
    key = np.sort(F, axis=1)
    _, cnt = np.unique(key, axis=0, return_counts=True)
    assert (cnt == 3).mean() > 0.97
    N = pca_normals(P, 10)
    F2 = point_cloud_triangles(P, n_neighbors=20, normals=N)
    c = np.cross(P[F2[:, 1]] - P[F2[:, 0]], P[F2[:, 2]] - P[F2[:, 0]])
    assert (np.einsum("ij,ij->i", c, N[F2[:, 0]]) > 0).all()
    # the sign of the normals only reverses the triangles
    F3 = point_cloud_triangles(P, n_neighbors=20, normals=-N)
    s2 = np.unique(np.sort(F2, 1), axis=0)
    assert np.array_equal(s2, np.unique(np.sort(F3, 1), axis=0))
    c3 = np.cross(P[F3[:, 1]] - P[F3[:, 0]], P[F3[:, 2]] - P[F3[:, 0]])
    assert (np.einsum("ij,ij->i", c3, N[F3[:, 0]]) < 0).all()
    # and the operator does not depend on it (nor on a rigid motion, test above)
    W2, _ = point_cloud_laplacian(P, n_neighbors=20, normals=N)
    W3, _ = point_cloud_laplacian(P, n_neighbors=20, normals=-N)
    assert relmax(W2 - W3) <= 1e-13 * relmax(W2)


def test_hand_example_square_fan():
    # a centre and four neighbours: the fan is the four triangles around the centre
    P = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0.0]])
    F = point_cloud_triangles(P, n_neighbors=4, normals=np.tile([0, 0, 1.0], (5, 1)))
    fan = F[F[:, 0] == 0]
    # counter-clockwise about +z, starting anywhere
    assert sorted(fan.tolist()) == [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]]
    tri = point_cloud_triangulation(P, n_neighbors=4, mollify_factor=0)
    assert tri.F.shape[0] == 2 * len(F)


def test_errors():
    P = fibonacci_sphere(40)
    with pytest.raises(ParameterError, match="n_neighbors"):
        point_cloud_laplacian(P, n_neighbors=40)
    with pytest.raises(ParameterError, match="n_neighbors"):
        point_cloud_laplacian(P, n_neighbors=1)
    with pytest.raises(ParameterError, match="mollify_factor"):
        point_cloud_laplacian(P, mollify_factor=-1)
    with pytest.raises(MeshError, match="normals"):
        point_cloud_laplacian(P, normals=P[:3])
    N = P.copy()
    N[3] = 0
    with pytest.raises(MeshError, match="normal 3 is zero"):
        point_cloud_laplacian(P, normals=N)
    Q = P.copy()
    Q[9] = Q[2]
    with pytest.raises(MeshError, match="point 9 equals point 2"):
        point_cloud_laplacian(Q)
    Q[9, 0] = np.nan
    with pytest.raises(MeshError, match="point 9 "):
        point_cloud_triangles(Q)


# -- robust-laplacian ------------------------------------------------------------------------


@pytest.mark.crosscheck
def test_same_soup_same_operators_as_robust_laplacian(sphere_ops):
    rl = pytest.importorskip("robust_laplacian")
    from ddgkit.pointcloud.laplacian import soup_operators

    P, (W, A) = sphere_ops
    F = point_cloud_triangles(P)
    L, M = rl.mesh_laplacian(P, F, mollify_factor=1e-5)
    L, M = sp.csr_array(L) / 3.0, sp.csr_array(M) / 3.0
    # steps 4-6 (mollification, the tufted cover glued in geometry-central's order,
    # the flips, W and lumped A, / 6) on ddgkit's triangle soup: robust-laplacian's
    # mesh_laplacian(P, F) / 3 to rounding
    Wg, Ag = soup_operators(P, F, 1e-5, "geometry-central")
    assert relmax(L - Wg) <= 1e-10 * relmax(Wg)
    assert relmax(M - Ag) <= 1e-10 * relmax(Ag)
    # ddgkit's own gluing order (equal angles by index, independent of orientations)
    # gives another operator of the same surface
    assert relmax(Wg - W) <= 0.05 * relmax(W)
    assert Ag.sum() == pytest.approx(A.sum(), rel=1e-12)


@pytest.mark.crosscheck
def test_point_cloud_route_against_robust_laplacian():
    rl = pytest.importorskip("robust_laplacian")
    P = fibonacci_sphere(10_000)
    W, A = point_cloud_laplacian(P, n_neighbors=30, mollify_factor=1e-5)
    L, M = rl.point_cloud_laplacian(P, mollify_factor=1e-5, n_neighbors=30)
    L, M = sp.csr_array(L), sp.csr_array(M)
    # not entrywise equal (the docstring's Notes: normal signs, fan order and hull
    # triangles are robust-laplacian's own choices); the same operator otherwise
    assert M.sum() == pytest.approx(A.sum(), rel=2e-3)
    ex = np.array([l * (l + 1) for l in range(5) for _ in range(2 * l + 1)])
    lam = []
    for Wm, Am in ((W, A), (L, M)):
        lam.append(np.sort(sp.linalg.eigsh(sp.csc_matrix(Wm), 25, sp.csc_matrix(Am),
                                           sigma=-1e-3)[0]))
    # measured: ddgkit within 0.27 % of l (l + 1), robust-laplacian within 0.32 %, and
    # within 0.05 % of each other (entrywise 7.8 % of the largest entry apart, total
    # mass 0.04 %)
    np.testing.assert_allclose(lam[0][1:], ex[1:], rtol=5e-3)
    np.testing.assert_allclose(lam[0][1:], lam[1][1:], rtol=2e-3)
