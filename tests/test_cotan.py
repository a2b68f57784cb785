"""Tests for ddgkit.geometry.cotan: corner cotangents (SCOPE S10, S11)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ddgkit as ddg
from ddgkit.errors import DegenerateError, MeshError

# -- 1. by hand ---------------------------------------------------------------


def test_cotangents_by_hand():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, np.sqrt(3) / 2, 0]])
    np.testing.assert_allclose(ddg.corner_cotangents(V, [[0, 1, 2]]), 1 / np.sqrt(3), rtol=1e-14)
    # 3-4-5: cot 90 = 0, the angle opposite 4 has cot 3/4, the angle opposite 3 has cot 4/3
    V = [[0, 0, 0], [3, 0, 0], [0, 4, 0]]
    np.testing.assert_allclose(ddg.corner_cotangents(V, [[0, 1, 2]]), [[0, 0.75, 4 / 3]],
                               rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(
        ddg.corner_cotangents_intrinsic([[5, 4, 3]], [[0, 1, 2]], n_vertices=3),
        [[0, 0.75, 4 / 3]], rtol=1e-15, atol=1e-15,
    )


def test_obtuse_corner_has_negative_cotangent():
    V = [[0, 0, 0], [2, -0.5, 0], [-2, -0.5, 0]]
    c = ddg.corner_cotangents(V, [[0, 1, 2]])[0]
    assert c[0] < 0 and c[1] > 0 and c[2] > 0
    assert c[0] == pytest.approx(1 / np.tan(np.pi - 2 * np.arctan2(0.5, 2)), rel=1e-14)


# -- 3. identities -------------------------------------------------------------------


def test_cotangent_is_cos_over_sin_of_the_angle(mesh):
    V, F = mesh
    theta = ddg.corner_angles(V, F)
    np.testing.assert_allclose(ddg.corner_cotangents(V, F), np.cos(theta) / np.sin(theta),
                               rtol=1e-12, atol=1e-14)


def test_cotangent_identity_in_a_triangle(mesh):
    # cot a cot b + cot b cot c + cot c cot a = 1 for the angles of any triangle
    V, F = mesh
    c = ddg.corner_cotangents(V, F)
    s = c[:, 0] * c[:, 1] + c[:, 1] * c[:, 2] + c[:, 2] * c[:, 0]
    np.testing.assert_allclose(s, 1.0, rtol=1e-12)


def test_extrinsic_and_intrinsic_routes_agree(mesh):
    V, F = mesh
    l = ddg.face_edge_lengths(V, F)
    np.testing.assert_array_equal(ddg.corner_cotangents_intrinsic(l, F, n_vertices=len(V)),
                                  ddg.corner_cotangents(V, F))


# -- 4. invariance and extreme scales ---------------------------------------------------


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e3))
def test_invariant_under_similarity(seed, scale):
    V, F = ddg.uv_sphere(radius=2.0, n_lat=8, n_lon=12)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    c0 = ddg.corner_cotangents(V, F)
    c1 = ddg.corner_cotangents(scale * V @ Q.T + rng.normal(size=3), F)
    np.testing.assert_allclose(c1, c0, atol=1e-10 * np.abs(c0).max())


@pytest.mark.parametrize("s", [1e-300, 1e300])
def test_extreme_scales_equal_a_unit_copy(s):
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    np.testing.assert_allclose(ddg.corner_cotangents(V * s, F), ddg.corner_cotangents(V, F),
                               rtol=1e-13)


def test_translation_by_1e8_is_bitwise_on_a_lattice():
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    V = np.round(V * 2**20) / 2**20
    np.testing.assert_array_equal(ddg.corner_cotangents(V + 1e8, F), ddg.corner_cotangents(V, F))


# -- degenerate and errors ------------------------------------------------------------------


def test_degenerate_policies():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]])
    F = [[0, 1, 3], [0, 1, 2]]
    c = ddg.corner_cotangents(V, F)
    assert np.isfinite(c).all()
    np.testing.assert_array_equal(ddg.corner_cotangents(V, F, degenerate="drop")[1], 0.0)
    with pytest.raises(DegenerateError, match="face 1 ") as info:
        ddg.corner_cotangents(V, F, degenerate="raise")
    assert info.value.face == 1


def test_errors_name_the_face():
    with pytest.raises(MeshError, match=r"face 1 .*vertex 5"):
        ddg.corner_cotangents(np.eye(3), [[0, 1, 2], [5, 1, 2]])
    with pytest.raises(MeshError, match="whole vertex index"):
        ddg.corner_cotangents(np.eye(3), [[0, 1, 1.5]])
