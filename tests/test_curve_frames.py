"""Tests for ddgkit.curves.frames (SCOPE C3; thesis Sec. 2.2)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddgkit.curves import (
    CurveFrame,
    curve_normals,
    curve_tangents,
    frenet_frame,
    parallel_transport_frame,
    torsion_angles,
)
from ddgkit.errors import CurveError, ParameterError
from ddgkit.shapes import circle, helix, trefoil


def rotate(u, v):
    """Slow reference: the rotation matrix taking unit u to unit v about u x v (Rodrigues)."""
    c = float(u @ v)
    axis = np.cross(u, v)
    s = np.linalg.norm(axis)
    if s < 1e-15:
        return np.eye(3)
    a = axis / s
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + s * K + (1 - c) * K @ K


def assert_orthonormal_right_handed(fr, atol=1e-12):
    T, N, B = fr
    for X in (T, N, B):
        np.testing.assert_allclose(np.linalg.norm(X, axis=1), 1.0, atol=atol)
    np.testing.assert_allclose(np.einsum("ij,ij->i", T, N), 0.0, atol=atol)
    np.testing.assert_allclose(np.einsum("ij,ij->i", T, B), 0.0, atol=atol)
    np.testing.assert_allclose(np.cross(T, N), B, atol=atol)


# -- tangents and normals ----------------------------------------------------------


def test_tangents_by_hand():
    np.testing.assert_allclose(curve_tangents([[0, 0], [2, 0], [2, 3]]), [[1, 0], [0, 1]])
    T = curve_tangents([[0, 0, 0], [1, 1, 0], [1, 1, 1]], closed=True)
    s = 1 / np.sqrt(2)
    r3 = 1 / np.sqrt(3)
    np.testing.assert_allclose(T, [[s, s, 0], [0, 0, 1], [-r3, -r3, -r3]], atol=1e-15)


def test_plane_normals_are_the_tangents_turned_left():
    # thesis Def. 2.2.4: N = R90 T = (-Ty, Tx)
    P = circle(9, 2.0)
    T = curve_tangents(P, closed=True)
    N = curve_normals(P, closed=True)
    np.testing.assert_allclose(N, np.c_[-T[:, 1], T[:, 0]], atol=0)
    # counter-clockwise circle: the left normal points to the centre
    mid = 0.5 * (P + np.roll(P, -1, axis=0))
    assert np.all(np.einsum("ij,ij->i", N, -mid) > 0)


def test_normals_need_a_plane_curve():
    with pytest.raises(CurveError, match=r"\(k, 2\)"):
        curve_normals(helix(5))


def test_tangents_allow_fold_backs_but_not_zero_edges():
    np.testing.assert_allclose(curve_tangents([[0, 0], [1, 0], [0, 0]]), [[1, 0], [-1, 0]])
    with pytest.raises(CurveError, match="edge 1"):
        curve_tangents([[0, 0], [1, 0], [1, 0]])


# -- Frenet frame --------------------------------------------------------------------


@pytest.mark.parametrize("P, closed", [(helix(60), False), (trefoil(80), True)])
def test_frenet_frame_is_orthonormal_and_binormal_is_normal_to_both_edges(P, closed):
    fr = frenet_frame(P, closed=closed)
    assert isinstance(fr, CurveFrame)
    assert_orthonormal_right_handed(fr)
    T, _, B = fr
    # B_i is the binormal of point i: perpendicular to t_{i-1} and t_i
    Tprev = np.roll(T, 1, axis=0)
    rows = slice(None) if closed else slice(1, None)
    np.testing.assert_allclose(np.einsum("ij,ij->i", B[rows], Tprev[rows]), 0, atol=1e-12)


def test_frenet_frame_of_a_circle():
    fr = frenet_frame(circle(12, 3.0), closed=True)
    np.testing.assert_allclose(fr.binormals, np.tile([0, 0, 1], (12, 1)), atol=1e-15)
    # N is the left normal, in the plane
    np.testing.assert_allclose(fr.normals[:, :2], curve_normals(circle(12, 3.0), closed=True),
                               atol=1e-15)
    cw = frenet_frame(circle(12, clockwise=True), closed=True)
    np.testing.assert_allclose(cw.binormals[:, 2], -1.0)


def test_frenet_frame_of_a_helix_has_constant_binormal_inclination():
    # smooth helix (r cos t, r sin t, c t): B . z = r / sqrt(r^2 + c^2)
    r, c = 1.0, 0.5
    B = frenet_frame(helix(400, r, c, 2.0)).binormals[1:]
    np.testing.assert_allclose(B[:, 2], r / np.hypot(r, c), rtol=2e-4)


def test_frenet_frame_carries_the_binormal_along_a_straight_stretch():
    # bend at point 1, straight through points 2 and 3, then bend out of the plane at 4
    P = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 2, 0], [1, 3, 0], [1, 3, 1.0], [2, 3, 1]])
    fr = frenet_frame(P)
    assert_orthonormal_right_handed(fr)
    B = fr.binormals
    # edges 1..3 start at points 1..3: the binormal of point 1 (+z) is carried to 2 and 3
    # (and back to point 0, which has no binormal of its own)
    np.testing.assert_allclose(B[:4], np.tile([0, 0, 1], (4, 1)), atol=1e-15)
    # points 4 and 5 bend again, each with its own osculating plane: y x z, then z x x
    np.testing.assert_allclose(B[4], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(B[5], [0, 1, 0], atol=1e-15)


def test_frenet_frame_before_the_first_bend_of_an_open_curve():
    P = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0.0]])
    B = frenet_frame(P).binormals
    np.testing.assert_allclose(B, np.tile([0, 0, 1], (3, 1)), atol=1e-15)


def test_frenet_frame_of_a_straight_line_is_defined():
    P = np.c_[np.arange(5.0), 2 * np.arange(5.0), np.zeros(5)]
    fr = frenet_frame(P)
    assert_orthonormal_right_handed(fr)
    assert np.ptp(fr.binormals, axis=0).max() == 0  # constant


def test_frenet_frame_refuses_an_irregular_curve():
    with pytest.raises(CurveError, match="point 1"):
        frenet_frame([[0, 0, 0], [1, 0, 0], [0, 0, 0]])


# -- parallel transport (Bishop) frame ---------------------------------------------------


@pytest.mark.parametrize("P, closed", [(helix(40), False), (trefoil(50), True)])
def test_parallel_transport_matches_the_rotation_minimising_recursion(P, closed):
    fr = parallel_transport_frame(P, closed=closed)
    assert_orthonormal_right_handed(fr)
    T, U, _ = fr
    # slow reference loop: U_{i+1} = R(t_i -> t_{i+1}) U_i
    ref = [U[0]]
    for i in range(len(T) - 1):
        ref.append(rotate(T[i], T[i + 1]) @ ref[-1])
    np.testing.assert_allclose(U, np.array(ref), atol=1e-11)


def test_parallel_transport_default_and_given_normal():
    P = helix(30)
    fr = parallel_transport_frame(P)
    np.testing.assert_allclose(fr.normals[0], frenet_frame(P).normals[0], atol=1e-15)
    t0 = fr.tangents[0]
    u = np.array([0.3, -2.0, 5.0])
    fr2 = parallel_transport_frame(P, normal=u)
    want = u - (u @ t0) * t0
    np.testing.assert_allclose(fr2.normals[0], want / np.linalg.norm(want), atol=1e-14)


def test_parallel_transport_of_a_plane_curve_does_not_twist():
    fr = parallel_transport_frame(circle(10), closed=True, normal=[0, 0, 1])
    np.testing.assert_allclose(fr.normals, np.tile([0, 0, 1], (10, 1)), atol=1e-14)


def test_holonomy_of_a_closed_curve():
    # transporting the last normal across point 0 rotates U_0 about t_0 by -sum(torsion angles)
    P = trefoil(60)
    T, U, V = parallel_transport_frame(P, closed=True)
    back = rotate(T[-1], T[0]) @ U[-1]
    angle = np.arctan2(back @ V[0], back @ U[0])
    expect = -torsion_angles(P, closed=True).sum()
    assert np.angle(np.exp(1j * (angle - expect))) == pytest.approx(0.0, abs=1e-10)


def test_parallel_transport_rejects_bad_normals():
    with pytest.raises(ParameterError, match="parallel"):
        parallel_transport_frame([[0, 0, 0], [1, 0, 0], [1, 1, 0]], normal=[2, 0, 0])
    with pytest.raises(ParameterError, match="3-vector"):
        parallel_transport_frame(helix(5), normal=[1, 0])


# -- invariance ------------------------------------------------------------------------------


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), closed=st.booleans())
def test_frames_rotate_with_the_curve(seed, closed):
    rng = np.random.default_rng(seed)
    P = rng.normal(size=(int(rng.integers(4, 25)), 3))
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    if np.linalg.det(Q) < 0:
        Q[:, 0] *= -1
    moved = 2.5 * P @ Q.T + rng.normal(size=3)
    for f in (frenet_frame, parallel_transport_frame):
        a, b = f(P, closed=closed), f(moved, closed=closed)
        for x, y in zip(a, b, strict=True):
            np.testing.assert_allclose(y, x @ Q.T, atol=1e-9)
