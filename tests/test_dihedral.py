"""Tests for dihedral_angles and bending_angles in ddgkit.geometry.angles (SCOPE S7)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import DegenerateError, MeshError, NonManifoldError
from ddgkit.geometry.angles import bending_angles, corner_angles, dihedral_angles

TETRA_V = np.array([[1.0, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]])
TETRA_F = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])  # outward


def edge_index(F, n, a, b):
    E = ddg.edges(F, n_vertices=n)
    return int(np.flatnonzero((E[:, 0] == min(a, b)) & (E[:, 1] == max(a, b)))[0])


def hinge(angle):
    """Two unit right triangles sharing edge (0, 1) on the x axis, folded by ``angle``.

    Face 0 lies in the z = 0 plane with normal +z. Face 1 starts coplanar (on
    the other side of the edge) and is rotated about the x axis by ``angle``;
    positive angles fold it downward, which with these outward normals is a
    convex bend.
    """
    c, s = np.cos(angle), np.sin(angle)
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -c, -s]])
    F = np.array([[0, 1, 2], [1, 0, 3]])
    return V, F


# -- 1. by hand ------------------------------------------------------------------------


@pytest.mark.parametrize("deg", [0.0, 10.0, 60.0, 90.0, 120.0, 170.0, -45.0, -150.0])
def test_hinge_bending_angle_by_hand(deg):
    # the normals turn by exactly the fold angle; asin would return 60 for 120
    V, F = hinge(np.radians(deg))
    e = edge_index(F, 4, 0, 1)
    phi = bending_angles(V, F)
    assert phi[e] == pytest.approx(np.radians(deg), abs=1e-14)
    assert dihedral_angles(V, F)[e] == pytest.approx(np.radians(abs(deg)), abs=1e-14)
    others = np.delete(np.arange(len(phi)), e)
    np.testing.assert_array_equal(phi[others], 0.0)  # boundary edges


def test_regular_tetrahedron_dihedral_beyond_a_right_angle():
    # interior dihedral angle arccos(1/3) = 70.53 deg, so the normals differ by
    # pi - arccos(1/3) = 109.47 deg on every (convex) edge
    expect = np.pi - np.arccos(1 / 3)
    np.testing.assert_allclose(bending_angles(TETRA_V, TETRA_F), expect, rtol=0, atol=1e-14)
    np.testing.assert_allclose(dihedral_angles(TETRA_V, TETRA_F), expect, rtol=0, atol=1e-14)


def test_reversed_orientation_negates_bending(mesh):
    V, F = mesh
    np.testing.assert_allclose(bending_angles(V, F[:, ::-1]), -bending_angles(V, F), atol=1e-15)
    np.testing.assert_allclose(dihedral_angles(V, F[:, ::-1]), dihedral_angles(V, F), atol=1e-15)


# -- 2. closed forms -------------------------------------------------------------------


def test_sphere_is_convex_everywhere():
    V, F = ddg.icosphere(radius=3.0, subdivisions=3)
    phi = bending_angles(V, F)
    assert phi.min() > 0
    # Steiner: sum_e l_e phi_e / 2 approximates int H dA = 4 pi r (measured 1.6e-3 low)
    E = ddg.edges(F, n_vertices=len(V))
    l = np.linalg.norm(V[E[:, 1]] - V[E[:, 0]], axis=1)
    assert 0.5 * (l @ phi) == pytest.approx(4 * np.pi * 3.0, rel=3e-3)


OCTA_V = np.array([[0.0, 0, 1], [1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0], [0, 0, -1]])
OCTA_F = np.array(
    [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1], [5, 2, 1], [5, 3, 2], [5, 4, 3], [5, 1, 4]]
)


@pytest.mark.parametrize(
    "name, V, F, expect",
    [
        # interior dihedral angle delta, bending = pi - delta on every edge
        ("octahedron", OCTA_V, OCTA_F, np.arccos(1 / 3)),  # delta = arccos(-1/3)
        ("icosahedron", *ddg.icosphere(subdivisions=0), np.arccos(np.sqrt(5) / 3)),
    ],
)
def test_platonic_bending_angles_by_hand(name, V, F, expect):
    np.testing.assert_allclose(bending_angles(V, F), expect, rtol=0, atol=1e-14)


def test_flat_grid_is_unbent(flat_grid):
    V, F = flat_grid
    np.testing.assert_allclose(bending_angles(V, F), 0.0, atol=1e-15)


def test_cylinder_bends_only_across_its_rulings():
    # axial edges bend by 2 pi / n_around, ring and diagonal edges lie in flat quads
    na = 12
    V, F = ddg.cylinder(radius=1.0, height=1.0, n_around=na, n_height=4)
    E = ddg.edges(F, n_vertices=len(V))
    phi = bending_angles(V, F)
    d = V[E[:, 1]] - V[E[:, 0]]
    axial = np.abs(d[:, 0]) + np.abs(d[:, 1]) < 1e-12
    np.testing.assert_allclose(phi[axial], 2 * np.pi / na, atol=1e-14)
    np.testing.assert_allclose(phi[~axial], 0.0, atol=1e-14)


def test_torus_total_edge_mean_curvature_converges_to_closed_form():
    # sum_e l_e phi_e / 2 approximates int H dA = 2 pi^2 R on a torus
    R, r = 2.0, 0.7
    errs = []
    for nu, nv in ((24, 12), (48, 24), (96, 48)):
        V, F = ddg.torus(major=R, minor=r, n_major=nu, n_minor=nv)
        tot = 0.5 * np.sum(ddg.edge_lengths(V, F) * bending_angles(V, F))
        errs.append(abs(tot - 2 * np.pi**2 * R) / (2 * np.pi**2 * R))
        assert np.any(bending_angles(V, F) < 0)  # saddles on the inner side
    assert errs[-1] < 1e-3
    assert np.all(np.log2(np.divide(errs[:-1], errs[1:])) > 1.8)


# -- 3. identities ---------------------------------------------------------------------


def test_dihedral_is_absolute_bending(mesh):
    V, F = mesh
    np.testing.assert_array_equal(dihedral_angles(V, F), np.abs(bending_angles(V, F)))


def test_boundary_edges_get_zero(mesh):
    V, F = mesh
    E = ddg.edges(F, n_vertices=len(V))
    bnd = ddg.boundary_edges(F, n_vertices=len(V))  # indices into E
    phi = bending_angles(V, F)
    assert phi.shape == (len(E),)
    np.testing.assert_array_equal(phi[bnd], 0.0)


def test_range(mesh):
    V, F = mesh
    phi = bending_angles(V, F)
    assert np.all((phi > -np.pi) & (phi <= np.pi))


# -- 4. invariance, property based -----------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_invariant_under_rigid_motion_and_scaling(seed, scale):
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=12, n_minor=8)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(Q) < 0:
        Q[:, 0] *= -1
    V2 = scale * (V @ Q.T + rng.normal(size=3))
    np.testing.assert_allclose(bending_angles(V2, F), bending_angles(V, F), atol=1e-13)


@settings(max_examples=25, deadline=None)
@given(deg=st.floats(-179.0, 179.0), seed=st.integers(0, 2**32 - 1))
def test_random_hinge_in_random_pose(deg, seed):
    V, F = hinge(np.radians(deg))
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    if np.linalg.det(Q) < 0:
        Q[:, 0] *= -1
    phi = bending_angles(V @ Q.T + rng.normal(size=3), F)
    assert phi[edge_index(F, 4, 0, 1)] == pytest.approx(np.radians(deg), abs=1e-12)


# -- degenerate input ------------------------------------------------------------------


def test_zero_area_face_gives_finite_zero_bending():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]])
    F = np.array([[0, 1, 2], [1, 0, 3]])  # face 1 is a segment on the x axis
    phi = bending_angles(V, F)
    assert np.all(np.isfinite(phi))
    np.testing.assert_array_equal(phi, 0.0)
    with pytest.raises(DegenerateError, match=r"face 1 "):
        bending_angles(V, F, degenerate="raise")


# -- 6. errors name the culprit --------------------------------------------------------


def test_non_manifold_edge_is_named():
    # three triangles on edge (0, 1)
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]])
    F = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    e = edge_index(F, 5, 0, 1)
    with pytest.raises(NonManifoldError, match=rf"edge {e} \[0, 1\] .*3 faces") as info:
        bending_angles(V, F)
    assert info.value.edge == e
    with pytest.raises(NonManifoldError, match=rf"edge {e} "):
        dihedral_angles(V, F)


def test_inconsistent_orientation_is_named():
    V, F = hinge(0.3)
    F = F.copy()
    F[1] = F[1][::-1]  # now both faces run 0 -> 1
    e = edge_index(F, 4, 0, 1)
    with pytest.raises(NonManifoldError, match=rf"edge {e} .*same direction by faces 0 and 1"):
        bending_angles(V, F)


def test_bad_input_names_the_face():
    with pytest.raises(MeshError, match=r"face 1 .*vertex 9"):
        dihedral_angles(np.eye(3), [[0, 1, 2], [0, 9, 1]])


def test_corner_angles_still_there():
    # the core's corner_angles is unchanged by the additions to this module
    V = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    np.testing.assert_allclose(
        corner_angles(V, [[0, 1, 2]]), [[np.pi / 2, np.pi / 4, np.pi / 4]], atol=1e-15
    )
