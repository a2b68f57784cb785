"""Tests for ddgkit.curvature.principal (SCOPE S14)."""

import numpy as np
import pytest
from _surfaces import dots, torus_truth
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.curvature import (
    PrincipalCurvatures,
    gaussian_curvature,
    mean_curvature,
    principal_curvatures,
)
from ddgkit.errors import MeshError, ParameterError
from ddgkit.geometry.normals import vertex_normals

METHODS = ("mean_gaussian", "shape_operator")


def angle_deg(d, t):
    return np.degrees(np.arccos(np.clip(np.abs(dots(d, t)), 0, 1)))


# -- structure -------------------------------------------------------------------------


def test_named_tuple_and_frame(mesh):
    V, F = mesh
    pc = principal_curvatures(V, F)
    assert isinstance(pc, PrincipalCurvatures)
    assert pc.k1.shape == pc.k2.shape == (len(V),)
    assert pc.dir1.shape == pc.dir2.shape == (len(V), 3)
    assert np.all(pc.k1 >= pc.k2)
    np.testing.assert_allclose(np.linalg.norm(pc.dir1, axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(pc.dir2, axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(dots(pc.dir1, pc.dir2), 0.0, atol=1e-14)
    # the frame's normal dir1 x dir2 is the fit's (Max-weighted) vertex normal:
    # outward, within a few degrees of the area-weighted one
    N = np.cross(pc.dir1, pc.dir2)
    np.testing.assert_allclose(np.linalg.norm(N, axis=1), 1.0, atol=1e-14)
    assert dots(N, vertex_normals(V, F)).min() > 0.99


def test_hk_identities(mesh):
    # (k1 + k2) / 2 = H always; k1 k2 = K where the discriminant is not clamped
    V, F = mesh
    pc = principal_curvatures(V, F)
    H, K = mean_curvature(V, F), gaussian_curvature(V, F)
    np.testing.assert_allclose((pc.k1 + pc.k2) / 2, H, atol=1e-12)
    open_ = H * H - K > 1e-6
    np.testing.assert_allclose((pc.k1 * pc.k2)[open_], K[open_], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose((pc.k1 - pc.k2)[~open_], 0.0, atol=2e-3)


# -- 2. closed forms -------------------------------------------------------------------


@pytest.mark.parametrize("r", [0.5, 1.0, 3.0])
@pytest.mark.parametrize("method", METHODS)
def test_sphere_is_umbilic(r, method):
    V, F = ddg.icosphere(radius=r, subdivisions=3)
    pc = principal_curvatures(V, F, method=method)
    # from H and K: H^2 < K on this mesh, so the clamp gives k1 = k2 = H (error 2.9e-5);
    # the shape operator of Max-weighted normals is exact on an inscribed sphere
    tol = {"mean_gaussian": 1e-4, "shape_operator": 1e-12}[method]
    np.testing.assert_allclose(pc.k1, 1 / r, rtol=tol)
    np.testing.assert_allclose(pc.k2, 1 / r, rtol=tol)


@pytest.mark.parametrize("r", [0.5, 2.0])
@pytest.mark.parametrize("method", METHODS)
def test_cylinder(r, method):
    # k1 = 1/r around the axis (dir1 tangent to the circles), k2 = 0 along it
    V, F = ddg.cylinder(radius=r, height=4 * r, n_around=48, n_height=13)
    inner = ~ddg.boundary_vertex_mask(F, n_vertices=len(V))
    pc = principal_curvatures(V, F, method=method)
    # exact on this mesh: its quads are planar rectangles and its normals radial
    np.testing.assert_allclose(pc.k1[inner], 1 / r, rtol=1e-12)
    np.testing.assert_allclose(pc.k2[inner], 0.0, atol=1e-12 / r)
    assert np.abs(pc.dir1[inner, 2]).max() < 1e-12  # around the axis
    assert np.abs(pc.dir2[inner, 2]).min() > 1 - 1e-12  # along the axis


@pytest.mark.parametrize("method", METHODS)
def test_torus_curvatures_and_directions(method):
    # k1 = 1/r with dir1 along the tube circle; k2 = cos v / (R + r cos v) with
    # dir2 along the circle around the axis; k1 - k2 >= 1/r - 1/(R + r) = 1.06,
    # so the directions are well defined everywhere
    V, F, k1, k2, t_tube, t_ring = torus_truth(2.0, 0.7, 48, 24)
    pc = principal_curvatures(V, F, method=method)
    tol = {"mean_gaussian": 6e-3, "shape_operator": 1.6e-2}[method]  # measured 4.5e-3, 1.25e-2
    np.testing.assert_allclose(pc.k1, k1, atol=tol)
    np.testing.assert_allclose(pc.k2, k2, atol=tol)
    assert angle_deg(pc.dir1, t_tube).max() < 0.25  # measured 0.13 degrees
    assert angle_deg(pc.dir2, t_ring).max() < 0.25


def test_plane_is_flat(flat_grid):
    V, F = flat_grid
    pc = principal_curvatures(V, F, method="shape_operator")
    np.testing.assert_allclose(pc.k1, 0.0, atol=1e-12)
    np.testing.assert_allclose(pc.k2, 0.0, atol=1e-12)
    # from H and K, k1 - k2 = 2 sqrt(H^2 - K) turns a rounding error of 1e-13 in
    # K into 3e-7: the square root is what makes umbilics and flat points rough
    pc = principal_curvatures(V, F)
    np.testing.assert_allclose(pc.k1, 0.0, atol=1e-6)
    np.testing.assert_allclose(pc.k2, 0.0, atol=1e-6)


def test_saddle_signs():
    # z = (x^2 - y^2) / 2 near the origin: k = +1 along x, -1 along y (normal up)
    V, F = ddg.grid(41, 41, size=(0.4, 0.4))
    V = V - [0.2, 0.2, 0]
    V[:, 2] = 0.5 * (V[:, 0] ** 2 - V[:, 1] ** 2)
    c = int(np.argmin(np.linalg.norm(V[:, :2], axis=1)))
    # the grid's normal is +z, i.e. the surface is convex where it bends down
    # away from +z: along x it bends up, so with normal +z k(x) = -1
    pc = principal_curvatures(V, F)
    assert pc.k1[c] == pytest.approx(1.0, abs=2e-2)
    assert pc.k2[c] == pytest.approx(-1.0, abs=2e-2)
    assert abs(pc.dir1[c, 1]) > 0.999  # maximum curvature along y
    assert abs(pc.dir2[c, 0]) > 0.999


def test_unreferenced_vertex_is_zero():
    V, F = ddg.icosphere(subdivisions=1)
    V = np.vstack([V, [np.nan, 0, 0]])
    pc = principal_curvatures(V, F)
    for x in pc:
        assert np.all(x[-1] == 0.0) and np.all(np.isfinite(x))


# -- 4. invariance, property based -----------------------------------------------------


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-2, 1e2))
def test_rigid_motion_and_scaling(seed, scale):
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=16, n_minor=8)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(Q) < 0:
        Q[:, 0] *= -1
    V2 = scale * (V @ Q.T + rng.normal(size=3))
    for method in METHODS:
        a, b = principal_curvatures(V, F, method=method), principal_curvatures(V2, F, method=method)
        np.testing.assert_allclose(b.k1 * scale, a.k1, atol=1e-9)
        np.testing.assert_allclose(b.k2 * scale, a.k2, atol=1e-9)
        # directions rotate with the mesh, up to sign
        np.testing.assert_allclose(np.abs(dots(b.dir1, a.dir1 @ Q.T)), 1.0, atol=1e-8)
        np.testing.assert_allclose(np.abs(dots(b.dir2, a.dir2 @ Q.T)), 1.0, atol=1e-8)


def test_relabelling_vertices_permutes(rng):
    V, F = ddg.torus(n_major=12, n_minor=8)
    p = rng.permutation(len(V))
    inv = np.argsort(p)
    for method in METHODS:
        a = principal_curvatures(V, F, method=method)
        b = principal_curvatures(V[p], inv[F], method=method)
        np.testing.assert_allclose(b.k1, a.k1[p], atol=1e-12)
        np.testing.assert_allclose(b.k2, a.k2[p], atol=1e-12)
        np.testing.assert_allclose(np.abs(dots(b.dir1, a.dir1[p])), 1.0, atol=1e-10)


# -- 5. convergence --------------------------------------------------------------------


@pytest.mark.slow
def test_torus_second_order():
    errs = []
    for nu, nv in ((48, 24), (96, 48), (192, 96)):
        V, F, k1, k2, t_tube, _ = torus_truth(2.0, 0.7, nu, nv)
        pc = principal_curvatures(V, F)
        errs.append(
            [np.abs(pc.k1 - k1).max(), np.abs(pc.k2 - k2).max(), angle_deg(pc.dir1, t_tube).max()]
        )
    errs = np.array(errs)
    assert np.all(np.log2(errs[:-1] / errs[1:]) > 1.8)


# -- 6. errors -------------------------------------------------------------------------


def test_errors():
    V, F = ddg.icosphere(subdivisions=0)
    with pytest.raises(ParameterError, match=r"shape_operator"):
        principal_curvatures(V, F, method="quadric")
    with pytest.raises(MeshError, match=r"face 0 .*vertex 12"):
        principal_curvatures(V, [[0, 1, 12]])
