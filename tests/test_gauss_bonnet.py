"""Tests for the discrete Gauss-Bonnet theorem and boundary geodesic curvature (SCOPE S12)."""

import numpy as np
import pytest
from conftest import SHARED_COUNTS
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.curvature import (
    GaussBonnet,
    angle_defect,
    boundary_geodesic_curvature,
    boundary_geodesic_curvature_intrinsic,
    gauss_bonnet,
    gauss_bonnet_intrinsic,
    gaussian_curvature,
    mean_curvature,
    principal_curvatures,
)
from ddgkit.errors import DegenerateError, MeshError
from ddgkit.mesh.topology import euler_characteristic


def assert_exact(gb, n):
    # each vertex's defect loses ~1e-15 to cancellation; allow that per vertex
    assert isinstance(gb, GaussBonnet)
    assert abs(gb.defect_error) <= 1e-15 * 8 * max(n, 1) + 1e-13, gb
    assert gb.total_gaussian + gb.total_geodesic == pytest.approx(
        2 * np.pi * gb.euler_characteristic, abs=1e-15 * 8 * max(n, 1) + 1e-13
    )


def open_meshes():
    V, F = ddg.icosphere(subdivisions=2)
    cap = F[(V[F].mean(axis=1)[:, 2] < 0.7)]  # a sphere with a hole at the top
    two = np.vstack([F, F + len(V)])  # two spheres
    return {
        "disk": ddg.disk(n_rings=5, jitter=0.2, seed=2),
        "grid": ddg.grid(7, 5, jitter=0.3, seed=4),
        "cylinder": ddg.cylinder(n_around=10, n_height=4),
        "sphere_with_hole": (V, cap),
        "two_spheres": (np.vstack([V, 2 * V + 5]), two),
        "single_triangle": (
            np.array([[0.0, 0, 0], [1, 0, 0], [0.3, 0.8, 0]]),
            np.array([[0, 1, 2]]),
        ),
    }


# -- 1. by hand ------------------------------------------------------------------------


def test_single_equilateral_triangle():
    V = [[0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0]]
    kg = boundary_geodesic_curvature(V, [[0, 1, 2]])
    np.testing.assert_allclose(kg, 2 * np.pi / 3, atol=1e-15)  # pi - pi/3 at each corner
    gb = gauss_bonnet(V, [[0, 1, 2]])
    assert gb.euler_characteristic == 1 and gb.total_gaussian == 0.0
    assert gb.total_geodesic == pytest.approx(2 * np.pi, abs=1e-14)


def test_square_corners_and_straight_rim():
    # a 3 x 3 grid of the unit square: corners turn by pi/2, edge midpoints by 0,
    # the centre is interior and flat
    V, F = ddg.grid(3, 3)
    kg = boundary_geodesic_curvature(V, F)
    corner = np.isin(np.arange(9), [0, 2, 6, 8])
    np.testing.assert_allclose(kg[corner], np.pi / 2, atol=1e-15)
    np.testing.assert_allclose(kg[~corner], 0.0, atol=1e-15)
    np.testing.assert_allclose(angle_defect(V, F), 0.0, atol=1e-15)


def test_disk_rim_turns_by_two_pi():
    V, F = ddg.disk(radius=2.0, n_rings=6)
    gb = gauss_bonnet(V, F)
    assert gb.total_gaussian == pytest.approx(0.0, abs=1e-12)
    assert gb.total_geodesic == pytest.approx(2 * np.pi, abs=1e-12)
    # the rim of a regular 36-gon turns by 2 pi / 36 at each vertex
    rim = ddg.boundary_vertex_mask(F, n_vertices=len(V))
    np.testing.assert_allclose(boundary_geodesic_curvature(V, F)[rim], 2 * np.pi / 36, atol=1e-12)


def test_pinched_boundary_vertex_keeps_the_identity():
    # two triangles sharing only vertex 0 (b_0 = 4 boundary edges): chi = 5 - 6 + 2 = 1;
    # each wedge turns by pi - theta, and the pinch subtracts 2 pi
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]])
    F = np.array([[0, 1, 2], [0, 3, 4]])
    kg = boundary_geodesic_curvature(V, F)
    assert kg[0] == pytest.approx(2 * (np.pi - np.pi / 2) - 2 * np.pi, abs=1e-15)
    gb = gauss_bonnet(V, F)
    assert gb.euler_characteristic == 1
    assert_exact(gb, 5)


def test_non_manifold_edge_reports_its_topological_excess():
    # three triangles on edge (0, 1): the identity misses by -pi (c - 2) = -pi
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]])
    F = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    assert gauss_bonnet(V, F).defect_error == pytest.approx(-np.pi, abs=1e-14)


# -- 3. the identity on every mesh -----------------------------------------------------


def test_every_fixture_mesh(mesh):
    V, F = mesh
    assert_exact(gauss_bonnet(V, F), len(V))


@pytest.mark.parametrize("name", sorted(open_meshes()))
def test_open_and_multi_component_meshes(name):
    V, F = open_meshes()[name]
    gb = gauss_bonnet(V, F)
    assert_exact(gb, len(V))
    expect = {
        "disk": 1,
        "grid": 1,
        "cylinder": 0,
        "sphere_with_hole": 1,
        "two_spheres": 4,
        "single_triangle": 1,
    }[name]
    assert gb.euler_characteristic == expect


def test_euler_characteristic_agrees_with_topology_module(mesh):
    V, F = mesh
    assert gauss_bonnet(V, F).euler_characteristic == euler_characteristic(F, n_vertices=len(V))


def test_unreferenced_vertices_do_not_count():
    V, F = ddg.icosphere(subdivisions=1)
    V2 = np.vstack([V, [[9, 9, 9], [np.nan, 0, 0]]])
    gb = gauss_bonnet(V2, F)
    assert gb.euler_characteristic == 2
    assert_exact(gb, len(V2))
    assert boundary_geodesic_curvature(V2, F)[-2:].tolist() == [0.0, 0.0]


def test_genus_two_surface():
    # two tori, each with one grid quad (two triangles) removed, glued along the
    # four edges of the holes: chi = (0 - 1) + (0 - 1) = -2, genus 2
    V1, F1 = ddg.torus(n_major=12, n_minor=6)
    n = len(V1)
    a, b = F1[0, 0], F1[0, 2]  # the quad of face 0: its neighbour across edge (a, b)
    j = next(i for i in range(1, len(F1)) if a in F1[i] and b in F1[i])
    quad = np.unique(F1[[0, j]])
    keep = np.delete(F1, [0, j], axis=0)
    second = keep + n  # the second copy, its hole's corners identified with the first's
    for c in quad:
        second[second == c + n] = c
    V = np.vstack([V1, V1 + [5.0, 0, 0]])
    F = np.vstack([keep, second[:, ::-1]])  # reversed, so the glued surface is oriented
    gb = gauss_bonnet(V, F)
    assert gb.euler_characteristic == -2
    assert_exact(gb, len(V))
    assert gb.total_gaussian == pytest.approx(-4 * np.pi, abs=1e-12)


def test_intrinsic_twin_agrees(mesh):
    V, F = mesh
    l = ddg.face_edge_lengths(V, F)
    a, b = gauss_bonnet(V, F), gauss_bonnet_intrinsic(l, F, n_vertices=len(V))
    assert a.euler_characteristic == b.euler_characteristic
    assert a.total_gaussian == pytest.approx(b.total_gaussian, abs=1e-11)
    np.testing.assert_allclose(
        boundary_geodesic_curvature_intrinsic(l, F, n_vertices=len(V)),
        boundary_geodesic_curvature(V, F),
        atol=1e-13,
    )


def test_geodesic_curvature_lives_on_the_boundary(mesh):
    V, F = mesh
    rim = ddg.boundary_vertex_mask(F, n_vertices=len(V))
    np.testing.assert_array_equal(boundary_geodesic_curvature(V, F)[~rim], 0.0)
    np.testing.assert_array_equal(angle_defect(V, F)[rim], 0.0)


# -- 4. property based: any geometry, same topology ------------------------------------


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), amount=st.floats(0.0, 0.5))
def test_holds_for_random_vertex_positions(seed, amount):
    # Gauss-Bonnet is topological: scrambling the geometry changes nothing
    rng = np.random.default_rng(seed)
    for V, F in (ddg.torus(n_major=10, n_minor=6), ddg.disk(n_rings=3), ddg.cylinder(n_around=8)):
        V2 = V + amount * rng.normal(size=V.shape)
        gb = gauss_bonnet(V2, F)
        assert_exact(gb, len(V))


# -- degenerate input ------------------------------------------------------------------


def test_cap_triangle_every_policy():
    V, F = ddg.icosphere(subdivisions=2)
    a, b, c = F[0]
    m = len(V)
    V = np.vstack([V, (V[a] + V[b]) / 2])
    F = np.vstack([F[1:], [[a, m, c], [m, b, c], [m, a, b]]])
    assert_exact(gauss_bonnet(V, F), len(V))
    gb = gauss_bonnet(V, F, degenerate="drop")  # the cap's edges open a slit: chi = 1
    assert gb.euler_characteristic == 1
    assert_exact(gb, len(V))
    with pytest.raises(DegenerateError, match=rf"face {len(F) - 1} "):
        gauss_bonnet(V, F, degenerate="raise")


def test_needle_triangle_angles_are_accurate():
    # sides (d, 1, 1): the apex angle is 2 asin(d / 2) and the base angles
    # (pi - apex) / 2; the plain law of cosines loses ~1e-16 / d of the base angles
    from ddgkit.geometry.angles import corner_angles_intrinsic

    for d in (1e-3, 1e-6, 1e-9):
        # "raise" (not degenerate here) keeps mollification from widening the needle
        theta = corner_angles_intrinsic(
            [[d, 1.0, 1.0]], [[0, 1, 2]], n_vertices=3, degenerate="raise"
        )[0]
        apex = 2 * np.arcsin(d / 2)
        np.testing.assert_allclose(
            theta, [apex, (np.pi - apex) / 2, (np.pi - apex) / 2], rtol=1e-15, atol=0
        )
        assert abs(theta.sum() - np.pi) <= 4e-16


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(1, 12))
def test_holds_on_collapsed_needles_and_caps(seed, k):
    # move random vertices onto a neighbouring edge or vertex: zero-area caps,
    # needles and zero-length edges; mollified, the identity still holds to rounding
    rng = np.random.default_rng(seed)
    V, F = ddg.icosphere(subdivisions=2)
    V = V.copy()
    for _ in range(k):
        f = F[rng.integers(len(F))]
        t = rng.choice([0.0, 1e-12, 1e-8, 0.5, rng.uniform()])
        V[f[0]] = (1 - t) * V[f[1]] + t * V[f[2]]
    gb = gauss_bonnet(V, F)
    assert abs(gb.defect_error) < 1e-11, gb
    assert np.all(np.isfinite(gaussian_curvature(V, F)))


def test_bad_input_names_the_face():
    with pytest.raises(MeshError, match=r"face 0 .*vertex 3"):
        gauss_bonnet(np.eye(3), [[0, 1, 3]])


# -- shared real meshes ----------------------------------------------------------------


@pytest.mark.shared_meshes
@pytest.mark.parametrize("name", sorted(SHARED_COUNTS))
def test_shared_meshes(shared_meshes_dir, name):
    V, F = ddg.read_mesh(shared_meshes_dir / name, triangulate=True)
    gb = gauss_bonnet(V, F)
    assert_exact(gb, len(V))
    # the rest of the curvature pipeline stays finite on real scans too
    assert np.all(np.isfinite(gaussian_curvature(V, F)))
    assert np.all(np.isfinite(mean_curvature(V, F)))
    assert np.all(np.isfinite(mean_curvature(V, F, method="dihedral")))
    assert all(np.all(np.isfinite(x)) for x in principal_curvatures(V, F))
