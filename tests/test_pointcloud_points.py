"""Point clouds (SCOPE P1): validation, neighbours, oriented normals, files."""

import numpy as np
import pytest

from ddgkit.errors import FileFormatError, MeshError, ParameterError
from ddgkit.io.points import read_points, write_points
from ddgkit.pointcloud import as_points, k_nearest_neighbors, orient_normals, pca_normals


def fibonacci_sphere(n, radius=1.0):
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    phi = np.pi * (1.0 + 5.0**0.5) * i
    r = np.sqrt(1.0 - z * z)
    return radius * np.c_[r * np.cos(phi), r * np.sin(phi), z]


# -- validation -----------------------------------------------------------------------------


def test_errors_name_the_point():
    P = fibonacci_sphere(20)
    Q = P.copy()
    Q[7, 1] = np.nan
    with pytest.raises(MeshError, match="point 7 ") as e:
        as_points(Q)
    assert e.value.vertex == 7
    Q = P.copy()
    Q[5, 2] = np.inf
    with pytest.raises(MeshError, match="point 5 "):
        k_nearest_neighbors(Q, 3)
    Q = P.copy()
    Q[12] = Q[3]
    Q[15] = Q[9]
    with pytest.raises(MeshError, match="point 12 equals point 3") as e:
        pca_normals(Q, 5)
    assert e.value.vertex == 12
    with pytest.raises(MeshError, match=r"shape \(n, 3\)"):
        as_points(np.zeros((4, 2)))
    with pytest.raises(MeshError, match="fewer than the 21 needed"):
        k_nearest_neighbors(P, 20)
    with pytest.raises(ParameterError, match="`k`"):
        k_nearest_neighbors(P, 0)
    with pytest.raises(ParameterError, match="`k`"):
        pca_normals(P, 1)


def test_input_is_not_modified_and_is_copied():
    P = fibonacci_sphere(30)
    P0 = P.copy()
    X = as_points(P)
    X[0] = 5
    assert np.array_equal(P, P0)
    assert as_points(P.tolist()).dtype == np.float64


# -- neighbours -----------------------------------------------------------------------------


def test_knn_matches_brute_force():
    P = np.random.default_rng(0).random((300, 3))
    nb = k_nearest_neighbors(P, 7)
    D = np.linalg.norm(P[:, None] - P[None], axis=2)
    np.fill_diagonal(D, np.inf)
    expect = np.sort(D, axis=1)[:, :7]
    np.testing.assert_allclose(nb.distances, expect, rtol=1e-13)
    assert nb.indices.dtype == np.int64 and nb.indices.shape == (300, 7)
    assert not (nb.indices == np.arange(300)[:, None]).any()  # the point itself excluded
    np.testing.assert_allclose(D[np.arange(300)[:, None], nb.indices], expect, rtol=1e-13)


# -- normals --------------------------------------------------------------------------------


def test_pca_normals_of_a_plane_are_exact():
    rng = np.random.default_rng(1)
    R, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    P = np.c_[rng.random((400, 2)), np.zeros(400)] @ R.T + [3.0, -1, 2]
    N = pca_normals(P, 12)
    n_true = R[:, 2] * np.sign(R[2, 2])  # the seed (largest z) is oriented to +z
    np.testing.assert_allclose(N, np.broadcast_to(n_true, N.shape), atol=1e-12)


def test_sphere_normals_are_radial_and_outward():
    P = fibonacci_sphere(3000, radius=2.0)
    N = pca_normals(P, 10)
    np.testing.assert_allclose(np.linalg.norm(N, axis=1), 1.0, rtol=1e-14)
    c = np.einsum("ij,ij->i", N, P / 2.0)
    # measured 1 - cos: max 3.5e-4 (near the poles of the Fibonacci spiral), median 6.7e-6
    assert c.min() > 1 - 5e-4 and np.median(c) > 1 - 1e-5
    # and converging: 4x the points, max 8.8e-5 and median 3.7e-7
    P4 = fibonacci_sphere(12000, radius=2.0)
    c4 = np.einsum("ij,ij->i", pca_normals(P4, 10), P4 / 2.0)
    assert 1 - c4.min() < (1 - c.min()) / 3 and 1 - np.median(c4) < (1 - np.median(c)) / 10
    # unoriented: the signs are arbitrary but the lines are the same
    U = pca_normals(P, 10, orient=False)
    np.testing.assert_allclose(np.abs(np.einsum("ij,ij->i", U, N)), 1.0, rtol=1e-12)


def test_orientation_of_a_torus_and_two_components():
    # torus: normals point away from the core circle, propagated across the hole
    a, b = 2.0, 0.6
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 120, endpoint=False),
                       np.linspace(0, 2 * np.pi, 40, endpoint=False))
    u, v = u.ravel(), v.ravel()
    P = np.c_[(a + b * np.cos(v)) * np.cos(u), (a + b * np.cos(v)) * np.sin(u), b * np.sin(v)]
    out = np.c_[np.cos(v) * np.cos(u), np.cos(v) * np.sin(u), np.sin(v)]
    N = pca_normals(P, 12)
    assert np.einsum("ij,ij->i", N, out).min() > 0.99
    # two spheres far apart: each component has its own seed (largest z -> +z)
    S = fibonacci_sphere(500)
    P2 = np.r_[S, S + [10.0, 0, 0]]
    rng = np.random.default_rng(2)
    flips = np.where(rng.random(1000) < 0.5, -1.0, 1.0)[:, None]
    N2 = orient_normals(P2, (P2 - np.repeat([[0, 0, 0], [10.0, 0, 0]], 500, axis=0)) * flips)
    radial = P2 - np.repeat([[0, 0, 0], [10.0, 0, 0]], 500, axis=0)
    np.testing.assert_allclose(N2, radial, rtol=1e-15)


def test_orient_normals_rejects_bad_normals():
    P = fibonacci_sphere(20)
    with pytest.raises(MeshError, match="shape"):
        orient_normals(P, P[:5])
    N = P.copy()
    N[4, 0] = np.nan
    with pytest.raises(MeshError, match="point 4 "):
        orient_normals(P, N)


# -- files ----------------------------------------------------------------------------------


@pytest.mark.parametrize("name,binary", [("p.ply", True), ("p.ply", False), ("p.xyz", True),
                                         ("p.txt", True), ("p.npy", True)])
@pytest.mark.parametrize("with_normals", [True, False])
def test_round_trip_is_lossless(tmp_path, name, binary, with_normals):
    rng = np.random.default_rng(3)
    P = rng.normal(size=(57, 3)) * 1e3
    N = rng.normal(size=(57, 3)) if with_normals else None
    write_points(tmp_path / name, P, N, binary=binary)
    Q, M = read_points(tmp_path / name)
    assert Q.dtype == np.float64 and Q.shape == (57, 3)
    assert np.array_equal(Q, P)
    if with_normals:
        assert np.array_equal(M, N)
    else:
        assert M is None


def test_ply_reader_takes_vertices_of_a_mesh_and_any_types(tmp_path):
    path = tmp_path / "m.ply"
    path.write_text(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nproperty uchar red\nproperty float nx\nproperty float ny\n"
        "property float nz\nelement face 1\nproperty list uchar int vertex_indices\n"
        "end_header\n0 0 0 9 0 0 1\n1 0 0 9 0 1 0\n0 1 0 9 1 0 0\n3 0 1 2\n"
    )
    P, N = read_points(path)
    assert P.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    assert N.tolist() == [[0, 0, 1], [0, 1, 0], [1, 0, 0]]


def test_file_errors_name_the_line(tmp_path):
    p = tmp_path / "a.xyz"
    p.write_text("# points\n0 0 0\n1 0 x\n")
    with pytest.raises(FileFormatError, match=r"a\.xyz:3: not a number"):
        read_points(p)
    p.write_text("0 0 0\n\n1 0 0 0 0 1\n")
    with pytest.raises(FileFormatError, match=r"a\.xyz:3: 6 values, but the first point has 3"):
        read_points(p)
    p.write_text("0 0 0\n1 0\n")
    with pytest.raises(FileFormatError, match=r"a\.xyz:2: expected 3"):
        read_points(p)
    p.write_text("0 0 0\n# c\n1 nan 0\n")
    with pytest.raises(FileFormatError, match=r"a\.xyz:3: point 1 has a non-finite"):
        read_points(p)
    q = tmp_path / "a.npy"
    np.save(q, np.zeros((4, 2)))
    with pytest.raises(FileFormatError, match=r"\(n, 3\) or \(n, 6\)"):
        read_points(q)
    with pytest.raises(ParameterError, match="extension"):
        read_points(tmp_path / "a.obj")
    with pytest.raises(MeshError, match="point 1 "):
        write_points(tmp_path / "b.xyz", [[0, 0, 0], [np.nan, 0, 0]])
    r = tmp_path / "bad.ply"
    r.write_text("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n")
    with pytest.raises(FileFormatError, match=r"bad\.ply:3: the 'vertex' element has no"):
        read_points(r)
