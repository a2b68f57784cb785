"""The "coming from libigl / potpourri3d / gpytoolbox / trimesh" page holds (docs/coming_from.md).

Every row of the page marked "=" is checked here to rounding, every "~" row
within its stated tolerance, on spot (closed) and on an open bumpy grid (where
the boundary conventions differ). The peers are the bench extra; these tests
are marked ``crosscheck``.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as sla

import ddgkit as ddg

pytestmark = pytest.mark.crosscheck

igl = pytest.importorskip("igl")
pp3d = pytest.importorskip("potpourri3d")
gpy = pytest.importorskip("gpytoolbox")
trimesh = pytest.importorskip("trimesh")


def close(a, b, rtol=1e-12):
    """Equal to rounding, relative to the largest entry."""
    a = a.toarray() if sp.issparse(a) else np.asarray(a, dtype=float)
    b = b.toarray() if sp.issparse(b) else np.asarray(b, dtype=float)
    assert a.shape == b.shape
    scale = max(np.abs(b).max(), 1e-300)
    err = np.abs(a - b).max() / scale
    assert err < rtol, err
    return err


@pytest.fixture(scope="module")
def spot():
    return ddg.load_spot()


@pytest.fixture(scope="module")
def bumpy():
    V, F = ddg.grid(8, 6)
    V = V.copy()
    V[:, 2] = 0.3 * np.sin(3 * V[:, 0]) * np.cos(2 * V[:, 1])
    return V, F


@pytest.fixture(scope="module")
def sphere():
    return ddg.icosphere(1.0, 3)


def test_the_laplacian_sign(spot):
    V, F = spot
    W = ddg.cotan_laplacian(V, F)
    close(W, -igl.cotmatrix(V, F))
    close(W, pp3d.cotan_laplacian(V, F))
    close(W, gpy.cotangent_laplacian(V, F))
    # the sign: W is positive semi-definite, igl.cotmatrix negative semi-definite
    u = V[:, 0] - V[:, 0].mean()
    assert u @ (W @ u) > 0 > u @ (igl.cotmatrix(V, F) @ u)


def test_mass_matrices(spot):
    V, F = spot
    close(ddg.mass_matrix(V, F), igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_VORONOI))
    close(ddg.mass_matrix(V, F, kind="barycentric"),
          igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_BARYCENTRIC))
    close(ddg.mass_matrix(V, F, kind="consistent"),
          igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_FULL))
    close(ddg.mass_matrix(V, F), gpy.massmatrix(V, F))
    close(ddg.vertex_areas(V, F, kind="barycentric"), pp3d.vertex_areas(V, F))


@pytest.mark.parametrize("mesh", ["spot", "bumpy"])
def test_angle_defect_and_the_boundary(mesh, request):
    V, F = request.getfixturevalue(mesh)
    K = ddg.angle_defect(V, F)
    kg = ddg.boundary_geodesic_curvature(V, F)
    b = ddg.boundary_vertex_mask(F, n_vertices=len(V))
    assert b.any() == (mesh == "bumpy")
    # libigl and trimesh: 2 pi - angle sum everywhere
    expected = np.where(b, kg + np.pi, K)
    close(igl.gaussian_curvature(V, F), expected, 1e-13)
    close(trimesh.Trimesh(V, F, process=False).vertex_defects, expected, 1e-13)
    # gpytoolbox: 0 on the boundary, as ddgkit
    close(gpy.angle_defect(V, F), K, 1e-13)
    if mesh == "bumpy":
        assert np.all(K[b] == 0) and np.abs(igl.gaussian_curvature(V, F)[b]).min() > 1.0


def test_mean_curvature_from_libigls_matrices(spot, sphere):
    for V, F in (spot, sphere):
        L = igl.cotmatrix(V, F)
        M = igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_VORONOI)
        HN = -(sp.diags(1 / M.diagonal()) @ (L @ V)) / 2
        H = np.einsum("ij,ij->i", HN, ddg.vertex_normals(V, F))
        close(ddg.mean_curvature(V, F), H, 1e-12)
    assert ddg.mean_curvature(*sphere).mean() == pytest.approx(1.0, rel=1e-3)


def test_areas_normals_angles(spot):
    V, F = spot
    tm = trimesh.Trimesh(V, F, process=False)
    A = ddg.face_areas(V, F)
    for other in (igl.doublearea(V, F) / 2, pp3d.face_areas(V, F), gpy.doublearea(V, F) / 2,
                  tm.area_faces):
        close(other, A)
    assert tm.area == pytest.approx(ddg.total_area(V, F), rel=1e-13)
    assert tm.volume == pytest.approx(ddg.enclosed_volume(V, F), rel=1e-13)
    N = ddg.face_normals(V, F)
    close(igl.per_face_normals(V, F, np.ones(3) / np.sqrt(3)), N)
    close(tm.face_normals, N)
    close(igl.per_vertex_normals(V, F), ddg.vertex_normals(V, F))
    close(tm.vertex_normals, ddg.vertex_normals(V, F, weighting="angle"))
    close(gpy.tip_angles(V, F), ddg.corner_angles(V, F))
    close(tm.face_angles, ddg.corner_angles(V, F))


def sorted_rows(E):
    E = np.sort(np.asarray(E), axis=1)
    return E[np.lexsort(E.T[::-1])]


def test_topology(spot, bumpy):
    V, F = spot
    n = len(V)
    tm = trimesh.Trimesh(V, F, process=False)
    E = ddg.edges(F, n_vertices=n)
    np.testing.assert_array_equal(sorted_rows(igl.edges(F)), E)
    np.testing.assert_array_equal(sorted_rows(tm.edges_unique), E)
    assert tm.euler_number == ddg.euler_characteristic(F, n_vertices=n) == 2
    V, F = bumpy
    (loop,) = ddg.boundary_loops(F, n_vertices=len(V))
    ig = igl.boundary_loop(F)
    shift = int(np.flatnonzero(loop == ig[0])[0])
    np.testing.assert_array_equal(np.roll(loop, -shift), ig)


def test_readers(tmp_path, spot):
    V, F = spot
    path = tmp_path / "spot.obj"
    ddg.write_mesh(path, V, F)
    V1, F1 = ddg.read_mesh(path)
    for V2, F2 in (igl.read_triangle_mesh(str(path)), pp3d.read_mesh(str(path))):
        np.testing.assert_array_equal(F2, F1)
        close(V2, V1, 1e-15)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        tm = trimesh.load(path)
    np.testing.assert_array_equal(tm.faces, F1)
    close(tm.vertices, V1, 1e-15)


def test_eigenpairs(sphere):
    V, F = sphere
    lam = ddg.laplacian_eigenpairs(V, F, 6).values
    ref = sla.eigsh(-igl.cotmatrix(V, F), 6, M=igl.massmatrix(V, F, igl.MASSMATRIX_TYPE_VORONOI),
                    sigma=-1e-8)[0]
    close(lam, np.sort(ref), 1e-9)
    assert lam[0] == pytest.approx(0, abs=1e-10) and lam[1] == pytest.approx(2, rel=1e-5)


def test_geodesics(sphere):
    V, F = sphere
    heat = ddg.heat_method_distance(V, F, [0])
    close(pp3d.MeshHeatMethodDistanceSolver(V, F).compute_distance(0), heat, 1e-4)
    exact = igl.exact_geodesic(V, F, np.array([0]), np.array([], dtype=np.int64),
                               np.arange(len(V)), np.array([], dtype=np.int64))
    close(ddg.exact_geodesic_distance(V, F, [0]), exact, 1e-12)
    T = np.arange(0, len(V), 7)
    close(ddg.exact_geodesic_distance(V, F, [0], targets=T), exact[T], 1e-12)
    close(ddg.fast_marching_distance(V, F, [0]), exact, 0.03)
    # and both against the great-circle distance on the unit sphere
    U = V / np.linalg.norm(V, axis=1, keepdims=True)
    truth = np.arccos(np.clip(U @ U[0], -1, 1))
    assert np.abs(exact - truth).max() < 0.01 and np.abs(heat - truth).max() < 0.06


def test_principal_curvatures_agree_on_a_sphere(sphere):
    V, F = sphere
    _, _, k1_igl, k2_igl, _ = igl.principal_curvature(V, F)
    k = ddg.principal_curvatures(V, F)
    # both order k1 >= k2 and are positive on a sphere with outward normals; libigl's
    # quadric fit is about 12 % high on this coarse sphere, ddgkit's H, K route 0.1 %
    assert np.all(k1_igl >= k2_igl) and np.all(k.k1 >= k.k2)
    for a in (k1_igl, k2_igl):
        assert np.median(a) == pytest.approx(1.0, rel=0.15)
    for a in (k.k1, k.k2):
        assert np.median(a) == pytest.approx(1.0, rel=1e-3)


def test_peers_fan_polygons_ddgkit_keeps_the_topology(tmp_path):
    # docs/coming_from.md "Polygon meshes": the peers' readers fan every polygon from its
    # first corner, which turns this closed quad beach ball (chi 2) into chi 4, non-manifold
    t = 2 * np.pi * np.arange(6) / 6
    V = np.vstack([[0, 0, 1], [0, 0, -1], np.column_stack([np.cos(t), np.sin(t), 0 * t])])
    P = [[0, 2 + i, 1, 2 + (i + 1) % 6] if i < 3 else [2 + i, 1, 2 + (i + 1) % 6, 0]
         for i in range(6)]
    path = tmp_path / "ball.obj"
    path.write_text("".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in V.tolist())
                    + "".join("f " + " ".join(str(i + 1) for i in p) + "\n" for p in P))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        tm = trimesh.load(path, process=False)
    Vi, Fi = igl.read_triangle_mesh(str(path))
    for V2, F2 in ((Vi, Fi), (np.asarray(tm.vertices), np.asarray(tm.faces))):
        assert ddg.euler_characteristic(F2, n_vertices=len(V2)) == 4
        assert not ddg.is_manifold(F2, n_vertices=len(V2))
    V2, F2 = ddg.read_mesh(path, triangulate=True)
    assert ddg.euler_characteristic(F2, n_vertices=len(V2)) == 2
    ddg.check_manifold(F2, n_vertices=len(V2))
