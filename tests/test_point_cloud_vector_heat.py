"""The vector heat method on point clouds: PointCloudHeatSolver.transport / extend / log_map.

Closed forms: on a plane the affine log map is the Euclidean offset and transport the
identity (exactly, up to rounding); on the unit sphere the log map's length is the
great-circle distance and transport along a great circle the rotation about its axis.
"""

from __future__ import annotations

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.errors import ParameterError


def fibonacci_sphere(n: int) -> np.ndarray:
    i = np.arange(n) + 0.5
    phi = np.arccos(1.0 - 2.0 * i / n)
    th = np.pi * (1.0 + 5.0**0.5) * i
    return np.c_[np.cos(th) * np.sin(phi), np.sin(th) * np.sin(phi), np.cos(phi)]


def rotation(seed: int) -> np.ndarray:
    Q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return Q * np.sign(np.linalg.det(Q))


def jittered_plane(m: int = 30, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    g = np.stack(np.meshgrid(np.arange(m, dtype=float), np.arange(m, dtype=float)), -1)
    g = g.reshape(-1, 2) + 0.3 * rng.random((m * m, 2))
    return np.c_[g, np.zeros(m * m)]


@pytest.fixture(scope="module")
def tilted_plane():
    P = jittered_plane() @ rotation(3).T + [1.0, -2.0, 0.5]
    return P, ddg.PointCloudHeatSolver(P, n_neighbors=12)


@pytest.fixture(scope="module")
def sphere():
    P = fibonacci_sphere(10_000)
    return P, ddg.PointCloudHeatSolver(P)


def chart(B, s: int, D: np.ndarray) -> np.ndarray:
    """3D vectors ``D`` (k, 3) as complex numbers in point ``s``'s frame."""
    return D @ B.e1[s] + 1j * (D @ B.e2[s])


# -- frames and the connection Laplacian ------------------------------------------------------
def test_tangent_bases_orthonormal_oriented(sphere):
    P, s = sphere
    B = s.bases
    for a, b in [(B.e1, B.e1), (B.e2, B.e2), (B.normals, B.normals)]:
        assert np.allclose(np.einsum("ij,ij->i", a, b), 1.0, atol=1e-12)
    assert np.abs(np.einsum("ij,ij->i", B.e1, B.normals)).max() < 1e-12
    assert np.allclose(np.cross(B.normals, B.e1), B.e2, atol=1e-12)
    # oriented consistently: all outward (the seed's normal points to +z)
    assert (np.einsum("ij,ij->i", B.normals, P) > 0.99).all()
    # the public function is the solver's frames
    B2 = ddg.point_tangent_bases(P, n_neighbors=30)
    assert np.array_equal(B2.e1, B.e1) and np.array_equal(B2.normals, B.normals)


def test_connection_laplacian_hermitian_psd():
    P = fibonacci_sphere(1500)
    s = ddg.PointCloudHeatSolver(P, n_neighbors=12)
    L = s.L.toarray()
    W = s.W.toarray()
    assert np.abs(L - L.conj().T).max() == 0.0
    assert np.abs(np.abs(L) - np.abs(W)).max() < 1e-14 * np.abs(W).max()  # unit phases
    assert np.array_equal(s.L.indices, s.W.indices)  # on W's pattern
    ev = np.linalg.eigvalsh(L)
    # no parallel field on a sphere: L is definite, unlike W (constant kernel); its
    # smallest eigenvalues approach those of the Bochner Laplacian on the unit sphere
    # (1 per unit area, times the lumped mass there: 4 pi / n)
    assert ev[0] > 0.2 * 4 * np.pi / len(P)
    assert abs(np.linalg.eigvalsh(W)[0]) < 1e-10


def test_connection_laplacian_on_plane_is_w(tilted_plane):
    # on a plane the frames differ by in-plane rotations: L = D W D^H, same spectrum
    _, s = tilted_plane
    evL = np.linalg.eigvalsh(s.L.toarray())
    evW = np.linalg.eigvalsh(s.W.toarray())
    assert np.abs(evL - evW).max() < 1e-10 * evW.max()


# -- plane: closed forms ----------------------------------------------------------------------
def test_plane_log_map_is_offset(tilted_plane):
    P, s = tilted_plane
    c = 465  # near the middle
    z = s.log_map(c)
    w = chart(s.bases, c, P - P[c])
    assert z[c] == 0
    assert np.abs(z - w).max() < 1e-8 * np.abs(w).max()
    # the heat-distance strategy: same directions, the lengths of distance() (the heat
    # method: 2% off in the median on this jittered plane, 9.4% at worst)
    zh = s.log_map(c, strategy="heat_distance")
    far = np.abs(w) > 3.0
    assert np.abs(np.angle(zh[far] / w[far])).max() < 1e-8
    d = s.distance(c)
    assert np.abs(np.abs(zh) - d).max() < 1e-12 * d.max()
    rel = np.abs(np.abs(zh[far]) - np.abs(w[far])) / np.abs(w[far])
    assert np.median(rel) < 0.03 and rel.max() < 0.12


def test_plane_transport_is_identity(tilted_plane):
    P, s = tilted_plane
    B = s.bases
    v = 2.0 * B.e1[100] - 0.5 * B.e2[100]
    X = s.transport(100, v[None, :])
    assert np.abs(X - v).max() < 1e-10
    # complex in, complex out: the same 3D vector read in each point's frame
    z = s.transport(100, 2.0 - 0.5j)
    assert np.abs(z - (B.e1 @ v + 1j * (B.e2 @ v))).max() < 1e-10


def test_transport_several_sources_and_magnitudes(tilted_plane):
    P, s = tilted_plane
    B = s.bases
    a, b = 31, 868  # opposite corners' neighbourhoods
    X = s.transport([a, b], np.array([B.e1[a], 3.0 * B.e2[b]]))
    da = np.linalg.norm(P - P[a], axis=1)
    db = np.linalg.norm(P - P[b], axis=1)
    near_a = da < 0.5 * db
    near_b = db < 0.5 * da
    assert np.abs(X[near_a] - B.e1[a]).max() < 0.05
    assert np.abs(X[near_b] - 3.0 * B.e2[b]).max() < 0.15
    size = np.linalg.norm(X, axis=1)
    assert size.min() >= 1.0 - 1e-9 and size.max() <= 3.0 + 1e-9


def test_extend_nearest_source(tilted_plane):
    P, s = tilted_plane
    a, b = 31, 868
    u = s.extend([a, b], [1.0, 3.0])
    da = np.linalg.norm(P - P[a], axis=1)
    db = np.linalg.norm(P - P[b], axis=1)
    assert u.min() >= 1.0 and u.max() <= 3.0
    assert np.abs(u[da < 0.5 * db] - 1.0).max() < 0.05
    assert np.abs(u[db < 0.5 * da] - 3.0).max() < 0.05
    assert np.allclose(s.extend(7, 2.5), 2.5, rtol=1e-12)


# -- sphere: geodesic polar coordinates and holonomy-free transport along great circles ---------
def test_sphere_log_map(sphere):
    P, s = sphere
    src = 5000
    z = s.log_map(src)
    gc = np.arccos(np.clip(P @ P[src], -1.0, 1.0))
    rel = np.abs(np.abs(z) - gc) / np.maximum(gc, 1e-300)
    assert rel[(gc > 0) & (gc < 2.0)].max() < 0.01  # measured 0.0035
    assert rel[(gc > 0) & (gc < 2.5)].max() < 0.025  # measured 0.013 (the cut locus is at pi)
    # direction: the exact log map's, the chord projected to the source's plane
    exact = chart(s.bases, src, P - np.outer(P @ P[src], P[src]))
    m = (gc > 0.05) & (gc < 2.5)
    ang = np.abs(np.angle(z[m] / exact[m]))
    assert ang.max() < 0.06 and ang.mean() < 0.01  # measured 0.042, 0.0042
    zh = s.log_map(src, strategy="heat_distance")
    relh = np.abs(np.abs(zh) - gc) / np.maximum(gc, 1e-300)
    assert relh[(gc > 0.5) & (gc < 2.5)].max() < 0.03


def test_sphere_transport_along_great_circles(sphere):
    # transport from x to y along the great circle is the rotation about x cross y by the
    # angle between them (the sphere's Levi-Civita transport along a geodesic)
    P, s = sphere
    src = 0
    B = s.bases
    v = B.e1[src]
    X = s.transport(src, v[None, :])
    gc = np.arccos(np.clip(P @ P[src], -1.0, 1.0))
    ax = np.cross(P[src], P)
    na = np.linalg.norm(ax, axis=1)
    m = (na > 1e-9) & (gc < 2.5)
    k = ax[m] / na[m, None]
    c, sn = np.cos(gc[m])[:, None], np.sin(gc[m])[:, None]
    R = v * c + np.cross(k, v) * sn + k * (k @ v)[:, None] * (1.0 - c)
    err = np.linalg.norm(X[m] - R, axis=1)
    assert err.max() < 0.06 and err.mean() < 0.025  # measured 0.041, 0.014
    assert np.allclose(np.linalg.norm(X, axis=1), 1.0, atol=1e-12)


def test_rigid_motion_invariance():
    P = fibonacci_sphere(3000) * [1.0, 1.0, 0.6]  # an ellipsoid
    Q = P @ rotation(7).T + [3.0, -1.0, 2.0]
    z1 = ddg.PointCloudHeatSolver(P, n_neighbors=20).log_map(11)
    z2 = ddg.PointCloudHeatSolver(Q, n_neighbors=20).log_map(11)
    assert np.abs(np.abs(z1) - np.abs(z2)).max() < 1e-8 * np.abs(z1).max()


# -- bad input --------------------------------------------------------------------------------
def test_errors_name_the_point(tilted_plane):
    P, s = tilted_plane
    n = len(P)
    with pytest.raises(ParameterError, match=rf"`sources` holds point {n}, outside"):
        s.transport(n, 1j)
    with pytest.raises(ParameterError, match=r"`vectors` must be 2 complex numbers"):
        s.transport([1, 2], [1j])
    with pytest.raises(ParameterError, match=r"must be 1 complex numbers or a \(1, 3\)"):
        s.transport(5, np.zeros((1, 2)))
    with pytest.raises(ParameterError, match=r"`vectors` row 1 \(at point 2\) is not finite") as e:
        s.transport([1, 2], [1j, np.nan])
    assert e.value.vertex == 2
    nrm = s.bases.normals[7]
    with pytest.raises(ParameterError, match=r"row 0 \(at point 7\) is not tangent") as e:
        s.transport(7, nrm[None, :])
    assert e.value.vertex == 7
    with pytest.raises(ParameterError, match=r"`values` entry 1 \(at point 4\) is not finite"):
        s.extend([3, 4], [0.0, np.inf])
    with pytest.raises(ParameterError, match=r"`values` must be 2 real numbers"):
        s.extend([3, 4], [0.0])
    with pytest.raises(ParameterError, match=r"`source` must be one point index"):
        s.log_map([1, 2])
    with pytest.raises(ParameterError, match=r"`source` holds point -1"):
        s.log_map(-1)
    with pytest.raises(ParameterError, match=r"`strategy` must be one of"):
        s.log_map(0, strategy="radial")  # type: ignore[arg-type]


def test_zero_vectors_give_zero(tilted_plane):
    P, s = tilted_plane
    assert np.array_equal(s.transport([1, 2], [0j, 0j]), np.zeros(len(P), dtype=complex))


# -- far points: where the heat underflows, the shared level fallback (t * 64**k) -----------------
def test_far_points_where_the_heat_underflows_take_a_longer_flow():
    # a 300 x 7 jittered strip (unit spacing) bent around a cylinder of radius 100, with
    # t = 1e-3: the heat from u = 20 underflows float64 beyond about 645 sqrt(t) = 20
    rng = np.random.default_rng(0)
    g = np.stack(np.meshgrid(np.arange(300.0), np.arange(7.0)), -1).reshape(-1, 2)
    g = g + 0.2 * rng.random(g.shape)
    R = 100.0
    P = np.c_[R * np.sin(g[:, 0] / R), g[:, 1], R * np.cos(g[:, 0] / R)]
    src = int(np.argmin(np.abs(g[:, 0] - 20) + np.abs(g[:, 1] - 3)))
    s = ddg.PointCloudHeatSolver(P, n_neighbors=12, t=1e-3)
    assert s._max_level == 3
    n = s.bases.normals[src]
    v = np.array([0.0, 1.0, 0.0])
    v -= (v @ n) * n
    v /= np.linalg.norm(v)  # the cylinder's axis, in the source's tangent plane
    X = s.transport(src, v[None, :])
    assert sorted(s._vec) == [0, 1, 2]  # the far end needed 64^2 t
    assert np.isfinite(X).all()
    # the axis is parallel along the cylinder (the frames' normals are PCA fits)
    assert np.abs(X - [0.0, 1.0, 0.0]).max() < 0.01  # measured 4.6e-3 (normals near the edges)
    # a far point takes the first longer flow that reaches it: here 64^2 t, as a solver
    # built with that t gives
    far = int(np.argmin(np.abs(g[:, 0] - 250) + np.abs(g[:, 1] - 3)))
    s2 = ddg.PointCloudHeatSolver(P, n_neighbors=12, t=1e-3 * 64**2)
    X2 = s2.transport(src, v[None, :])
    np.testing.assert_allclose(X[far], X2[far], rtol=0, atol=1e-14)
    # log map: the unrolled offset (arc length along the strip, height across it)
    z = s.log_map(src)
    exact = np.abs((g[:, 0] - g[src, 0]) + 1j * (g[:, 1] - g[src, 1]))
    ok = exact > 1.0
    assert (np.abs(np.abs(z[ok]) - exact[ok]) / exact[ok]).max() < 2e-4  # measured 2.7e-5
    u = s.extend([src, int(np.argmax(g[:, 0]))], [1.0, 3.0])
    assert u.min() == 1.0 and u.max() == 3.0 and np.isfinite(u).all()
    # diffused vectors that vanish for every t are named (here: no longer flow allowed)
    s._max_level = 0
    with pytest.raises(ddg.DDGError, match=r"zero at point \d+ for every diffusion time"):
        s.transport(src, 1j)


# -- cross-checks against potpourri3d's PointCloudHeatSolver ------------------------------------
@pytest.mark.crosscheck
def test_matches_potpourri3d_on_the_sphere(sphere):
    pp3d = pytest.importorskip("potpourri3d")
    P, s = sphere
    q = pp3d.PointCloudHeatSolver(P)
    e1, e2, _ = q.get_tangent_frames()
    # transport of the same 3D vector from point 0, compared in 3D (the frames differ)
    v = s.bases.e1[0]
    X = s.transport(0, v[None, :])
    Y = q.transport_tangent_vector(0, [v @ e1[0], v @ e2[0]])
    Xp = Y[:, [0]] * e1 + Y[:, [1]] * e2
    gc = np.arccos(np.clip(P @ P[0], -1.0, 1.0))
    d = np.linalg.norm(X - Xp, axis=1)[gc < 2.5]
    assert d.max() < 5e-3 and d.mean() < 1e-3  # measured 1.8e-3, 5e-4
    u = s.extend([0, 5000], [1.0, 3.0])
    up = q.extend_scalar([0, 5000], [1.0, 3.0])
    assert np.abs(u - up).max() < 0.03 and np.abs(u - up).mean() < 1e-3  # measured 0.013, 3e-4
    # the log map with pp3d's length (the heat method's distance): same lengths
    zh = s.log_map(5000, strategy="heat_distance")
    L = q.compute_log_map(5000)
    assert np.abs(np.abs(zh) - np.hypot(L[:, 0], L[:, 1])).max() < 1e-2  # measured 3.6e-3
