"""Tests for ddgkit.geometry.angles corner angles (SCOPE S7; dihedral angles live elsewhere)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import DegenerateError, MeshError

# -- 1. by hand ---------------------------------------------------------------


def test_equilateral_right_and_3_4_5():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0]])
    np.testing.assert_allclose(ddg.corner_angles(V, [[0, 1, 2]]), np.pi / 3, rtol=1e-15)
    V = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    np.testing.assert_allclose(ddg.corner_angles(V, [[0, 1, 2]]),
                               [[np.pi / 2, np.pi / 4, np.pi / 4]], rtol=1e-15)
    # 3-4-5: right angle at corner 0, atan(4/3) at corner 1 (opposite the side 4), atan(3/4)
    V = [[0, 0, 0], [3, 0, 0], [0, 4, 0]]
    np.testing.assert_allclose(ddg.corner_angles(V, [[0, 1, 2]]),
                               [[np.pi / 2, np.arctan2(4, 3), np.arctan2(3, 4)]], rtol=1e-15)
    np.testing.assert_allclose(ddg.corner_angles_intrinsic([[5, 4, 3]], [[0, 1, 2]], n_vertices=3),
                               [[np.pi / 2, np.arctan2(4, 3), np.arctan2(3, 4)]], rtol=1e-15)


def test_tiny_and_near_pi_angles_keep_their_digits():
    # atan2 stays accurate where arccos would lose half the digits. "raise" switches
    # mollification off: these triangles are within 1e-6 of degenerate, which "mollify" changes
    eps = 1e-7
    V = np.array([[0.0, 0, 0], [1, 0, 0], [1, eps, 0]])          # angle eps at corner 0
    theta = ddg.corner_angles(V, [[0, 1, 2]], degenerate="raise")[0, 0]
    assert theta == pytest.approx(np.arctan(eps), rel=1e-8)
    # near pi the digits come from the lengths' excess over half the base (5e-9 here),
    # which the lengths carry to ~1e-8 relative
    h = 1e-4
    V = np.array([[0.0, 0, 0], [2, 0, 0], [1, h, 0]])  # angle pi - 2 atan(h) at corner 2
    gap = np.pi - ddg.corner_angles(V, [[0, 1, 2]], degenerate="raise")[0, 2]
    assert gap == pytest.approx(2 * np.arctan(h), rel=1e-6)


# -- 3. identities -----------------------------------------------------------------


def test_angles_of_each_face_sum_to_pi(mesh):
    V, F = mesh
    theta = ddg.corner_angles(V, F)
    assert np.all((theta > 0) & (theta < np.pi))
    np.testing.assert_allclose(theta.sum(axis=1), np.pi, rtol=1e-14)


def test_extrinsic_and_intrinsic_routes_agree(mesh):
    V, F = mesh
    l = ddg.face_edge_lengths(V, F)
    np.testing.assert_array_equal(ddg.corner_angles_intrinsic(l, F, n_vertices=len(V)),
                                  ddg.corner_angles(V, F))


def test_angles_match_the_dot_product_route(mesh):
    V, F = mesh
    P = V[F]
    a = np.roll(P, -1, axis=1) - P
    b = np.roll(P, -2, axis=1) - P
    norms = np.linalg.norm(a, axis=2) * np.linalg.norm(b, axis=2)
    cosang = np.einsum("mkd,mkd->mk", a, b) / norms
    np.testing.assert_allclose(ddg.corner_angles(V, F), np.arccos(cosang), atol=1e-13)


def test_flat_interior_angle_sums_are_2pi(flat_grid):
    V, F = flat_grid
    inner = ~ddg.boundary_vertex_mask(F, n_vertices=len(V))
    s = np.bincount(F.ravel(), ddg.corner_angles(V, F).ravel(), minlength=len(V))
    np.testing.assert_allclose(s[inner], 2 * np.pi, rtol=1e-14)


# -- 4. invariance and extreme scales ------------------------------------------------


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_invariant_under_similarity(seed, scale):
    V, F = ddg.torus(major=2.0, minor=0.7, n_major=12, n_minor=6)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    np.testing.assert_allclose(ddg.corner_angles(scale * V @ Q.T + rng.normal(size=3), F),
                               ddg.corner_angles(V, F), atol=1e-12)


@pytest.mark.parametrize("s", [1e-300, 1e300])
def test_extreme_scales_equal_a_unit_copy(s):
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    np.testing.assert_allclose(ddg.corner_angles(V * s, F), ddg.corner_angles(V, F), rtol=1e-14)


def test_power_of_two_scaling_and_translation_by_1e8_are_bitwise():
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    V = np.round(V * 2**20) / 2**20  # on a lattice that survives the translation exactly
    theta = ddg.corner_angles(V, F)
    np.testing.assert_array_equal(ddg.corner_angles(V + 1e8, F), theta)
    np.testing.assert_array_equal(ddg.corner_angles(V * 2.0**-900, F), theta)
    np.testing.assert_array_equal(ddg.corner_angles(V * 2.0**900, F), theta)


# -- degenerate and errors --------------------------------------------------------------


def test_degenerate_policies():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]])
    F = [[0, 1, 3], [0, 1, 2]]
    assert np.isfinite(ddg.corner_angles(V, F)).all()
    np.testing.assert_allclose(ddg.corner_angles(V, F).sum(axis=1), np.pi, rtol=1e-12)
    np.testing.assert_array_equal(ddg.corner_angles(V, F, degenerate="drop")[1], 0.0)
    with pytest.raises(DegenerateError, match="face 1 "):
        ddg.corner_angles(V, F, degenerate="raise")


def test_errors_name_the_face():
    with pytest.raises(MeshError, match=r"face 0 .*vertex -1"):
        ddg.corner_angles(np.eye(3), [[0, 1, -1]])
    with pytest.raises(MeshError, match=r"face 0"):
        ddg.corner_angles_intrinsic([[1, 1, -1]], [[0, 1, 2]], n_vertices=3)
