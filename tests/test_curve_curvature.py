"""Tests for ddgkit.curves.curvature (SCOPE C4, C5; thesis Sec. 2.4)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddgkit.curves import (
    CURVATURE_KINDS,
    curve_curvature,
    curve_curvature_vectors,
    curve_dual_lengths,
    curve_laplacian,
    curve_mass_matrix,
    total_turning,
    turning_angles,
    turning_number,
)
from ddgkit.errors import CurveError, ParameterError
from ddgkit.shapes import circle, ellipse, helix, trefoil

POINTWISE = CURVATURE_KINDS[1:]


def ellipse_curvature(k, a, b):
    t = 2 * np.pi * np.arange(k) / k
    return a * b / (a**2 * np.sin(t) ** 2 + b**2 * np.cos(t) ** 2) ** 1.5


def figure_eight(k):
    # lemniscate of Gerono: (sin t, sin t cos t), one crossing, turning number 0
    t = 2 * np.pi * np.arange(k) / k
    return np.c_[np.sin(t), np.sin(t) * np.cos(t)]


# -- 1. by hand --------------------------------------------------------------------------


def test_turning_angles_of_squares():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    np.testing.assert_allclose(turning_angles(square, closed=True), np.full(4, np.pi / 2))
    np.testing.assert_allclose(turning_angles(square[::-1], closed=True), np.full(4, -np.pi / 2))
    np.testing.assert_allclose(turning_angles(square), [0, np.pi / 2, np.pi / 2, 0])
    # in space the angle is unsigned
    sq3 = np.c_[square[::-1], np.zeros(4)]
    np.testing.assert_allclose(turning_angles(sq3, closed=True), np.full(4, np.pi / 2))


def test_every_kind_at_a_right_angle():
    # corner (0,0)-(1,0)-(1,1): alpha = pi/2, both edges 1, lbar = 1, chord sqrt 2
    P = [[0, 0], [1, 0], [1, 1]]
    expect = {
        "turning_angle": np.pi / 2,
        "turning_angle_dual": np.pi / 2,
        "length_variation": 2 * np.sin(np.pi / 4),
        "osculating_circle": 2 * 1 / np.sqrt(2),   # 2 sin(alpha) / |P2 - P0|
        "tangent": 2 * np.tan(np.pi / 4),
    }
    for kind, value in expect.items():
        kappa = curve_curvature(P, kind=kind)
        np.testing.assert_allclose(kappa, [0, value, 0], rtol=1e-15, err_msg=kind)


def test_dual_length_divides_with_unequal_edges():
    # edges 1 and 3 at a right angle: lbar = 2; the circumcircle passes through (0,0),(1,0),(1,3)
    P = [[0, 0], [1, 0], [1, 3]]
    kd = curve_curvature(P, kind="turning_angle_dual")[1]
    assert kd == pytest.approx(np.pi / 2 / 2)
    ko = curve_curvature(P, kind="osculating_circle")[1]
    assert ko == pytest.approx(2 / np.sqrt(10))  # right angle at P1: hypotenuse is a diameter


def test_curvature_vector_by_hand():
    K = curve_curvature_vectors([[0, 0], [1, 0], [1, 1]])
    np.testing.assert_allclose(K, [[0, 0], [-1, 1], [0, 0]])


# -- 2. closed forms ------------------------------------------------------------------------


@pytest.mark.parametrize("r", [0.01, 1.0, 50.0])
@pytest.mark.parametrize("k", [5, 16, 257])
def test_circle_every_kind_in_closed_form(r, k):
    # regular k-gon inscribed in radius r: alpha = 2 pi/k, l = 2 r sin(pi/k)
    P = circle(k, r)
    a = 2 * np.pi / k
    l = 2 * r * np.sin(np.pi / k)
    exact = {
        "turning_angle": a,
        "turning_angle_dual": a / l,
        "length_variation": 1 / r,                 # inscribed polygon: exact
        "osculating_circle": 1 / r,                # three points on the circle: exact
        "tangent": 1 / (r * np.cos(np.pi / k)),
    }
    for kind, value in exact.items():
        kappa = curve_curvature(P, closed=True, kind=kind)
        np.testing.assert_allclose(kappa, value, rtol=1e-11, err_msg=kind)
        cw = curve_curvature(circle(k, r, clockwise=True), closed=True, kind=kind)
        np.testing.assert_allclose(cw, -value, rtol=1e-11, err_msg=kind)


@pytest.mark.parametrize("kind", POINTWISE)
def test_every_pointwise_kind_converges_to_one_over_r(kind):
    r = 2.5
    errs = [np.abs(curve_curvature(circle(k, r), closed=True, kind=kind) - 1 / r).max()
            for k in (32, 64, 128)]
    assert errs[-1] < 2e-4
    assert errs[0] < 1e-10 or np.all(np.log2(np.divide(errs[:-1], errs[1:])) > 1.95)


def test_osculating_circle_is_exact_for_any_sampling_of_a_circle(rng):
    t = np.sort(rng.uniform(0, 2 * np.pi, 40))
    P = 3.0 * np.c_[np.cos(t), np.sin(t)]
    np.testing.assert_allclose(curve_curvature(P, closed=True, kind="osculating_circle"), 1 / 3,
                               rtol=1e-9)
    # the dual-length variants are not exact on unequal edges: a wrong formula would be
    assert np.abs(curve_curvature(P, closed=True, kind="length_variation") - 1 / 3).max() > 1e-3


@pytest.mark.parametrize("kind", POINTWISE)
def test_ellipse_pointwise_second_order(kind):
    # equal parameter steps, so the edges are unequal; measured order 2.0 for all four
    errs = []
    for k in (64, 128, 256):
        kappa = curve_curvature(ellipse(k, 2.0, 1.0), closed=True, kind=kind)
        errs.append(np.abs(kappa - ellipse_curvature(k, 2.0, 1.0)).max())
    orders = np.log2(np.divide(errs[:-1], errs[1:]))
    assert np.all(orders > 1.95) and np.all(orders < 2.1)


def reparametrised_ellipse(k, amplitude, phase, a=2.0, b=1.0):
    # points at t = s + amplitude sin(s + phase): a smooth, non-uniform reparametrisation
    s = 2 * np.pi * np.arange(k) / k
    t = s + amplitude * np.sin(s + phase) - amplitude * np.sin(phase)
    exact = a * b / (a**2 * np.sin(t) ** 2 + b**2 * np.cos(t) ** 2) ** 1.5
    return np.c_[a * np.cos(t), b * np.sin(t)], exact


@pytest.mark.parametrize("kind", POINTWISE)
def test_smooth_reparametrisation_keeps_second_order(kind):
    # measured orders 1.98 and 2.00 for all four kinds (amplitude 0.3)
    errs = []
    for k in (64, 128, 256):
        P, exact = reparametrised_ellipse(k, 0.3, 0.0)
        errs.append(np.abs(curve_curvature(P, closed=True, kind=kind) - exact).max())
    assert np.all(np.log2(np.divide(errs[:-1], errs[1:])) > 1.95)


@settings(max_examples=30, deadline=None)
@given(amplitude=st.floats(0.0, 0.45), phase=st.floats(0.0, 2 * np.pi))
def test_curvature_does_not_depend_on_the_parametrisation(amplitude, phase):
    # any smooth sampling of the same ellipse gives the same pointwise curvature, to O(h^2)
    P, exact = reparametrised_ellipse(400, amplitude, phase)
    for kind in POINTWISE:
        kappa = curve_curvature(P, closed=True, kind=kind)
        assert np.abs(kappa - exact).max() < 2e-3, kind


def test_space_circle_is_unsigned():
    P = np.c_[circle(20, 2.0, clockwise=True), np.full(20, 4.0)]
    np.testing.assert_allclose(curve_curvature(P, closed=True, kind="osculating_circle"), 0.5,
                               rtol=1e-12)


def test_curvature_vector_on_a_circle_points_to_the_centre():
    P = circle(30, 2.0)
    K = curve_curvature_vectors(P, closed=True)
    np.testing.assert_allclose(K, -P / 4, atol=1e-12)   # |K| = 1/r, direction -P/r


def test_open_curve_ends_get_zero():
    for kind in CURVATURE_KINDS:
        kappa = curve_curvature(helix(20), kind=kind)
        assert kappa.shape == (20,) and kappa[0] == 0 and kappa[-1] == 0
        assert np.all(kappa[1:-1] > 0)


# -- 3. identities ---------------------------------------------------------------------------


def test_turning_angle_is_dual_curvature_times_dual_length(rng):
    P = np.cumsum(rng.normal(size=(25, 2)), axis=0)
    for closed in (False, True):
        a = curve_curvature(P, closed=closed, kind="turning_angle")
        kd = curve_curvature(P, closed=closed, kind="turning_angle_dual")
        np.testing.assert_allclose(a, kd * curve_dual_lengths(P, closed=closed), atol=1e-14)


def test_curvature_vector_is_minus_the_length_laplacian(rng):
    # -(M^-1 W P) = (t_i - t_{i-1}) / lbar_i at every point of a closed curve
    P = rng.normal(size=(20, 3))
    W = curve_laplacian(P, closed=True, weights="length")
    m = curve_mass_matrix(P, closed=True, weights="length").diagonal()
    np.testing.assert_allclose(curve_curvature_vectors(P, closed=True), -(W @ P) / m[:, None],
                               atol=1e-10)


def test_curvature_vector_magnitude_is_length_variation(rng):
    P = rng.normal(size=(15, 2))
    K = curve_curvature_vectors(P, closed=True)
    lv = curve_curvature(P, closed=True, kind="length_variation")
    np.testing.assert_allclose(np.linalg.norm(K, axis=1), np.abs(lv), rtol=1e-12)
    # and the sign says which side: K . (left normal of the incoming edge) has the sign of alpha
    E = np.roll(P, -1, 0) - P
    Ein = np.roll(E, 1, 0)
    left = np.c_[-Ein[:, 1], Ein[:, 0]]
    assert np.all(np.sign(np.einsum("ij,ij->i", K, left)) == np.sign(lv))


@pytest.mark.parametrize(
    "P, n",
    [
        (circle(50), 1),
        (circle(50, clockwise=True), -1),
        (circle(51, turns=2), 2),
        (circle(90, turns=3, clockwise=True), -3),
        (figure_eight(64), 0),
        (ellipse(33, 5.0, 0.2), 1),
    ],
)
def test_turning_number(P, n):
    assert turning_number(P, closed=True) == n
    # the angle sum is 2 pi n to rounding, not approximately
    assert total_turning(P, closed=True) == pytest.approx(2 * np.pi * n, abs=1e-11)


def test_turning_number_of_a_random_star_shaped_polygon(rng):
    # vertices sorted by angle about 0 with every angular gap < pi: a simple polygon,
    # counter-clockwise, so it turns once, however irregular (and non-convex) it is
    t = np.sort(rng.uniform(0, 2 * np.pi, 60))
    assert np.diff(np.r_[t, t[0] + 2 * np.pi]).max() < np.pi
    r = rng.uniform(0.3, 1.0, 60)
    P = np.c_[r * np.cos(t), r * np.sin(t)]
    assert turning_number(P, closed=True) == 1
    assert total_turning(P, closed=True) == pytest.approx(2 * np.pi, abs=1e-12)


def test_total_turning_in_space_is_total_absolute_curvature():
    # Fenchel: >= 2 pi for closed curves; Fary-Milnor: > 4 pi for the knotted trefoil
    assert total_turning(trefoil(200), closed=True) > 4 * np.pi
    assert total_turning(np.c_[circle(40), np.zeros(40)], closed=True) == pytest.approx(2 * np.pi)


def test_turning_number_accepts_a_horizontal_3d_curve():
    P = np.c_[circle(12, clockwise=True), np.full(12, -2.0)]
    assert turning_number(P, closed=True) == -1


# -- 4. invariance, property-based -------------------------------------------------------------


def random_plane_curve(rng):
    k = int(rng.integers(5, 40))
    t = np.sort(rng.uniform(0, 2 * np.pi, k))
    r = rng.uniform(0.5, 1.5, k)
    return np.c_[r * np.cos(t), r * np.sin(t)]


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-2, 1e2), closed=st.booleans())
def test_rigid_motion_scaling_and_reflection(seed, scale, closed):
    rng = np.random.default_rng(seed)
    P = random_plane_curve(rng)
    th = rng.uniform(0, 2 * np.pi)
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    moved = scale * P @ R.T + rng.normal(size=2)
    mirrored = P * [1, -1]
    for kind in CURVATURE_KINDS:
        k0 = curve_curvature(P, closed=closed, kind=kind)
        power = 0 if kind == "turning_angle" else 1  # angles are scale-free, kappa ~ 1/length
        np.testing.assert_allclose(curve_curvature(moved, closed=closed, kind=kind),
                                   k0 / scale**power, rtol=1e-8, atol=1e-10 / scale**power)
        np.testing.assert_allclose(curve_curvature(mirrored, closed=closed, kind=kind), -k0,
                                   rtol=1e-12, atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), shift=st.integers(0, 100))
def test_reparametrisation_cyclic_shift_and_reversal(seed, shift):
    rng = np.random.default_rng(seed)
    P = random_plane_curve(rng)
    s = shift % len(P)
    for kind in CURVATURE_KINDS:
        k0 = curve_curvature(P, closed=True, kind=kind)
        # starting point moved: values permute with the points
        np.testing.assert_allclose(curve_curvature(np.roll(P, -s, axis=0), closed=True, kind=kind),
                                   np.roll(k0, -s), rtol=1e-12, atol=1e-12)
        # direction reversed: signed curvature changes sign, point by point
        np.testing.assert_allclose(curve_curvature(P[::-1], closed=True, kind=kind), -k0[::-1],
                                   rtol=1e-12, atol=1e-12)
    assert turning_number(P[::-1], closed=True) == -turning_number(P, closed=True)


# -- 6. errors ------------------------------------------------------------------------------------


def test_unknown_kind_lists_the_choices():
    with pytest.raises(ParameterError, match="osculating_circle") as e:
        curve_curvature(circle(8), closed=True, kind="menger")
    assert e.value.parameter == "kind"


def test_degenerate_polylines_name_the_index():
    with pytest.raises(CurveError, match="edge 1") as e:
        curve_curvature([[0, 0], [1, 0], [1, 0], [2, 1]])
    assert e.value.index == 1
    with pytest.raises(CurveError, match="point 2") as e:
        turning_angles([[0, 0], [1, 0], [2, 0], [0, 0], [0, 1]])
    assert e.value.index == 2
    with pytest.raises(CurveError, match="point 1"):
        curve_curvature_vectors([[0, 0, 0], [1, 1, 1], [0, 0, 0]])


def test_turning_number_needs_a_closed_plane_curve():
    with pytest.raises(ParameterError, match="closed=True"):
        turning_number(circle(10))
    with pytest.raises(CurveError, match=r"not a plane curve: point \d+"):
        turning_number(trefoil(30), closed=True)


def test_nothing_is_nan_at_a_nearly_folded_corner():
    P = [[0, 0], [1, 0], [0, 1e-9]]
    for kind in CURVATURE_KINDS:
        assert np.isfinite(curve_curvature(P, kind=kind)).all()
