"""Tests for ddgkit.curves.torsion (SCOPE C6; thesis Sec. 2.5)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddgkit.curves import CURVATURE_KINDS, curve_curvature, torsion, torsion_angles
from ddgkit.errors import CurveError
from ddgkit.shapes import circle, helix, trefoil


def test_cube_path_by_hand():
    # x, then y, then z, then -x: the osculating plane turns by +90 then -90 degrees
    P = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 1, 1], [0, 1, 1]]
    # b_1 = x cross y = z, b_2 = y cross z = x, b_3 = z cross -x = -y
    # about t_1 = y: z -> x is +90; about t_2 = z: x -> -y is -90
    np.testing.assert_allclose(np.degrees(torsion_angles(P)), [0, 90, -90, 0], atol=1e-12)
    np.testing.assert_allclose(torsion(P), np.radians([0, 90, -90, 0]), atol=1e-12)


def test_torsion_divides_by_the_edge_length():
    P = np.array([[0, 0, 0], [1, 0, 0], [1, 3, 0], [1, 3, 1.0]])
    np.testing.assert_allclose(torsion(P), [0, np.pi / 2 / 3, 0], atol=1e-15)


@pytest.mark.parametrize("r, c", [(1.0, 0.5), (2.0, 0.3), (0.5, 1.0)])
def test_helix_curvature_and_torsion_converge_at_second_order(r, c):
    # smooth helix (r cos t, r sin t, c t): kappa = r/(r^2+c^2), tau = c/(r^2+c^2)
    kappa_exact, tau_exact = r / (r * r + c * c), c / (r * r + c * c)
    tau_err, kap_err = [], {kind: [] for kind in CURVATURE_KINDS[1:]}
    for k in (60, 120, 240):
        P = helix(k, r, c, 2.0)
        tau_err.append(np.abs(torsion(P)[1:-1] - tau_exact).max())
        for kind in kap_err:
            kap_err[kind].append(np.abs(curve_curvature(P, kind=kind)[1:-1] - kappa_exact).max())
    assert tau_err[-1] < 1e-3 * tau_exact
    assert np.all(np.log2(np.divide(tau_err[:-1], tau_err[1:])) > 1.9)
    for kind, errs in kap_err.items():
        assert np.all(np.log2(np.divide(errs[:-1], errs[1:])) > 1.9), kind


def test_left_handed_helix_has_negative_torsion():
    tau = torsion(helix(100, 1.0, -0.5, 2.0))
    np.testing.assert_allclose(tau[1:-1], -0.4, rtol=3e-3)
    np.testing.assert_allclose(tau, -torsion(helix(100, 1.0, 0.5, 2.0)), atol=1e-12)


def test_plane_curves_have_zero_torsion():
    np.testing.assert_array_equal(torsion(circle(20), closed=True), 0.0)
    # a convex plane curve given in 3-D: binormals all +z
    P = np.c_[circle(20), np.ones(20)]
    np.testing.assert_allclose(torsion(P, closed=True), 0.0, atol=1e-14)


def test_inflection_in_a_plane_flips_the_binormal():
    # documented: a 3-D plane curve with an inflection has torsion angle pi on that edge
    P = np.array([[0, 0, 0], [1, 0, 0], [2, 1, 0], [3, 1, 0.0]])
    phi = torsion_angles(P)
    assert abs(phi[1]) == pytest.approx(np.pi)
    np.testing.assert_array_equal(torsion_angles(P[:, :2]), 0.0)  # as a (k, 2) curve: zero


def test_closed_space_curve_is_finite_and_sized():
    tau = torsion(trefoil(120), closed=True)
    assert tau.shape == (120,) and np.isfinite(tau).all()
    assert np.ptp(tau) > 0.1  # the trefoil's torsion varies along it


def test_straight_stretch_has_zero_torsion_and_the_twist_lands_after_it():
    P = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 2, 0], [1, 3, 0], [1, 3, 1.0], [2, 3, 1]])
    phi = torsion_angles(P)
    # points 2 and 3 are straight: edges 1 and 2 carry the binormal (zero torsion);
    # edge 3 takes the whole twist from +z (carried) to b_4 = +x about t_3 = +y
    np.testing.assert_allclose(phi[:3], 0.0, atol=1e-15)
    assert phi[3] == pytest.approx(np.pi / 2)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-2, 1e2), closed=st.booleans())
def test_torsion_invariance(seed, scale, closed):
    rng = np.random.default_rng(seed)
    P = rng.normal(size=(int(rng.integers(5, 30)), 3))
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    if np.linalg.det(Q) < 0:
        Q[:, 0] *= -1
    tau = torsion(P, closed=closed)
    # proper rigid motion and scaling: tau scales like 1/length
    moved = scale * P @ Q.T + rng.normal(size=3)
    np.testing.assert_allclose(torsion(moved, closed=closed), tau / scale, rtol=1e-7,
                               atol=1e-9 / scale)
    # a reflection reverses the handedness
    np.testing.assert_allclose(torsion(P * [1, 1, -1], closed=closed), -tau, rtol=1e-9,
                               atol=1e-11)
    # reversing the direction of travel does not change torsion; the edges come in reverse
    # order (reversed edge j is original edge e-1-j open, k-2-j closed, whose closing edge stays)
    back = torsion(P[::-1], closed=closed)
    if closed:
        back = np.r_[back[: len(tau) - 1][::-1], back[-1]]
    else:
        back = back[::-1]
    np.testing.assert_allclose(back, tau, rtol=1e-9, atol=1e-11)


def test_torsion_errors_name_the_index():
    with pytest.raises(CurveError, match="edge 2"):
        torsion([[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 1, 0]])
    with pytest.raises(CurveError, match="point 1"):
        torsion_angles([[0, 0, 0], [1, 0, 0], [0, 0, 0], [0, 1, 1]])
