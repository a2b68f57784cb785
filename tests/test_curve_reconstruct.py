"""Tests for ddgkit.curves.reconstruct: the fundamental theorem of discrete curves (SCOPE C7)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddgkit.curves import (
    curve_curvature,
    curve_edge_lengths,
    frenet_frame,
    reconstruct_plane_curve,
    reconstruct_space_curve,
    torsion,
    torsion_angles,
    turning_angles,
)
from ddgkit.errors import CurveError, ParameterError
from ddgkit.shapes import circle, helix, trefoil

INVERTIBLE = ("turning_angle", "turning_angle_dual", "length_variation", "tangent")


def kabsch_residual(A, B):
    """Largest point distance after the best proper rigid motion taking B onto A (Procrustes)."""
    a0, b0 = A.mean(axis=0), B.mean(axis=0)
    H = (B - b0).T @ (A - a0)
    U, _, Vt = np.linalg.svd(H)
    D = np.eye(A.shape[1])
    D[-1, -1] = np.sign(np.linalg.det(Vt.T @ U.T))  # no reflections
    R = Vt.T @ D @ U.T
    return np.linalg.norm((B - b0) @ R.T + a0 - A, axis=1).max()


def start_frame(P, closed):
    fr = frenet_frame(P, closed=closed)
    return np.stack([fr.tangents[0], fr.normals[0], fr.binormals[0]])


# -- 1. by hand ----------------------------------------------------------------------------


def test_square_from_quarter_turns():
    P = reconstruct_plane_curve([1, 1, 1, 1], np.full(4, np.pi / 2), closed=True)
    np.testing.assert_allclose(P, [[0, 0], [1, 0], [1, 1], [0, 1]], atol=1e-15)


def test_start_and_direction():
    P = reconstruct_plane_curve([2, 1], [0, -np.pi / 2, 0], start=[1, 1], direction=[0, 3])
    np.testing.assert_allclose(P, [[1, 1], [1, 3], [2, 3]], atol=1e-15)


def test_cube_path_from_quarter_turns_and_twists():
    q = np.pi / 2
    P = reconstruct_space_curve([1, 1, 1, 1], [0, q, q, q, 0], [0, q, -q, 0])
    np.testing.assert_allclose(P, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 1, 1], [0, 1, 1]],
                               atol=1e-15)


def test_constant_data_give_a_discrete_helix():
    # equal lengths, bending and torsion angles: every point has the same curvature and torsion
    k = 50
    P = reconstruct_space_curve(np.full(k - 1, 0.2), np.full(k, 0.3), np.full(k - 1, 0.1))
    np.testing.assert_allclose(turning_angles(P)[1:-1], 0.3, rtol=1e-12)
    np.testing.assert_allclose(torsion_angles(P)[1:-2], 0.1, rtol=1e-10)


# -- 3. identities: exact round trips in place ------------------------------------------------


@pytest.mark.parametrize("closed", [False, True])
@pytest.mark.parametrize("kind", INVERTIBLE)
def test_plane_round_trip_in_place(closed, kind, rng):
    P = circle(30, 2.0) + 0.2 * rng.normal(size=(30, 2))
    Q = reconstruct_plane_curve(
        curve_edge_lengths(P, closed=closed), curve_curvature(P, closed=closed, kind=kind),
        closed=closed, kind=kind, start=P[0], direction=P[1] - P[0],
    )
    np.testing.assert_allclose(Q, P, atol=1e-12)


@pytest.mark.parametrize("P, closed", [(helix(60), False), (trefoil(70), True)])
@pytest.mark.parametrize("kind", INVERTIBLE)
def test_space_round_trip_in_place(P, closed, kind):
    for tkind, tor in (("angle", torsion_angles), ("pointwise", torsion)):
        Q = reconstruct_space_curve(
            curve_edge_lengths(P, closed=closed), curve_curvature(P, closed=closed, kind=kind),
            tor(P, closed=closed), closed=closed, kind=kind, torsion_kind=tkind,
            start=P[0], frame=start_frame(P, closed),
        )
        np.testing.assert_allclose(Q, P, atol=1e-11)


def test_space_round_trip_across_straight_stretches_and_inflections():
    P = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0], [3, 1, 0], [4, 1, 0], [4, 2, 0],
                  [4, 2, 1], [5, 2, 1], [6, 2, 1], [6, 3, 2.0]])
    Q = reconstruct_space_curve(curve_edge_lengths(P), turning_angles(P), torsion_angles(P),
                                start=P[0], frame=start_frame(P, False))
    np.testing.assert_allclose(Q, P, atol=1e-14)


def test_long_curve_has_no_drift():
    # the prefix-product scan keeps rounding at the log(k) level
    P = helix(20001, 1.0, 0.3, 200.0)
    Q = reconstruct_space_curve(curve_edge_lengths(P), turning_angles(P), torsion_angles(P),
                                start=P[0], frame=start_frame(P, False))
    assert np.abs(Q - P).max() < 1e-9


# -- 4. round trip up to a rigid motion, property-based ----------------------------------------


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), closed=st.booleans(), kind=st.sampled_from(INVERTIBLE))
def test_plane_curve_is_determined_up_to_rigid_motion(seed, closed, kind):
    rng = np.random.default_rng(seed)
    P = np.cumsum(rng.normal(size=(int(rng.integers(4, 40)), 2)), axis=0) * rng.uniform(0.1, 10)
    Q = reconstruct_plane_curve(
        curve_edge_lengths(P, closed=closed), curve_curvature(P, closed=closed, kind=kind),
        closed=closed, kind=kind, start=rng.normal(size=2), direction=rng.normal(size=2),
    )
    assert kabsch_residual(P, Q) <= 1e-9 * np.abs(P).max()


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), closed=st.booleans())
def test_space_curve_is_determined_up_to_rigid_motion(seed, closed):
    rng = np.random.default_rng(seed)
    P = np.cumsum(rng.normal(size=(int(rng.integers(4, 40)), 3)), axis=0)
    M, R = np.linalg.qr(rng.normal(size=(3, 3)))
    M = M * np.sign(np.diag(R))
    if np.linalg.det(M) < 0:
        M[:, 0] *= -1
    Q = reconstruct_space_curve(
        curve_edge_lengths(P, closed=closed), turning_angles(P, closed=closed),
        torsion_angles(P, closed=closed), closed=closed, start=rng.normal(size=3), frame=M,
    )
    assert kabsch_residual(P, Q) <= 1e-9 * np.abs(P).max()


def test_mirror_image_is_not_a_rigid_motion(rng):
    # signed data: the reconstruction of a mirrored curve does not align with the original
    P = np.cumsum(rng.normal(size=(20, 3)), axis=0)
    M = P * [1, 1, -1]
    Q = reconstruct_space_curve(curve_edge_lengths(M), turning_angles(M), torsion_angles(M))
    assert kabsch_residual(P, Q) > 1e-3


# -- 6. errors ------------------------------------------------------------------------------------


def test_bad_lengths_name_the_edge():
    with pytest.raises(CurveError, match="edge 1") as e:
        reconstruct_plane_curve([1, 0, 1], np.zeros(4))
    assert e.value.edge == 1
    with pytest.raises(CurveError, match="edge 0"):
        reconstruct_space_curve([np.nan, 1], np.zeros(3), np.zeros(2))


def test_sizes_must_match():
    with pytest.raises(CurveError, match="4 entries"):
        reconstruct_plane_curve([1, 1, 1], np.zeros(3))
    with pytest.raises(CurveError, match="3 entries"):
        reconstruct_plane_curve([1, 1, 1], np.zeros(4), closed=True)
    with pytest.raises(CurveError, match=r"`torsions` must have 2 entries"):
        reconstruct_space_curve([1, 1], np.zeros(3), np.zeros(3))


def test_osculating_circle_is_refused_and_impossible_curvature_named():
    with pytest.raises(ParameterError, match="cannot be inverted"):
        reconstruct_plane_curve([1, 1], [0, 1, 0], kind="osculating_circle")
    with pytest.raises(CurveError, match="point 1"):
        reconstruct_plane_curve([1, 1], [0, 2.5, 0], kind="length_variation")


def test_frame_must_be_a_rotation():
    with pytest.raises(ParameterError, match="orthonormal"):
        reconstruct_space_curve([1, 1], np.zeros(3), np.zeros(2), frame=2 * np.eye(3))
    with pytest.raises(ParameterError, match="right-handed"):
        reconstruct_space_curve([1, 1], np.zeros(3), np.zeros(2), frame=np.diag([1.0, 1, -1]))
    with pytest.raises(ParameterError, match="direction"):
        reconstruct_plane_curve([1, 1], np.zeros(3), direction=[0, 0])
