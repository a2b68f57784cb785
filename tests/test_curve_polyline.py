"""Tests for ddgkit.curves.polyline (SCOPE C1, C2; thesis Sec. 2.1-2.3)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddgkit.curves import (
    check_regular,
    curve_dual_lengths,
    curve_edge_lengths,
    curve_edge_vectors,
    curve_length,
    is_arclength,
    is_regular,
    resample_arclength,
)
from ddgkit.errors import CurveError, ParameterError
from ddgkit.shapes import circle, ellipse, helix


def random_rotation(rng, d):
    Q, R = np.linalg.qr(rng.normal(size=(d, d)))
    Q = Q * np.sign(np.diag(R))
    if np.linalg.det(Q) < 0:
        Q[:, 0] = -Q[:, 0]
    return Q


# -- 1. by hand -----------------------------------------------------------------


def test_edge_vectors_open_and_closed():
    P = [[0, 0], [3, 0], [3, 4]]
    np.testing.assert_array_equal(curve_edge_vectors(P), [[3, 0], [0, 4]])
    # closed: one more edge, back to the start, and the edges sum to zero
    E = curve_edge_vectors(P, closed=True)
    np.testing.assert_array_equal(E, [[3, 0], [0, 4], [-3, -4]])
    np.testing.assert_array_equal(E.sum(axis=0), [0, 0])


def test_lengths_of_a_3_4_5_triangle():
    P = [[0, 0], [3, 0], [3, 4]]
    np.testing.assert_array_equal(curve_edge_lengths(P), [3, 4])
    np.testing.assert_array_equal(curve_edge_lengths(P, closed=True), [3, 4, 5])
    assert curve_length(P) == 7.0
    assert curve_length(P, closed=True) == 12.0


def test_dual_lengths_by_hand():
    # open: ends get half of their single edge; closed: half of each neighbour
    P = [[0, 0], [3, 0], [3, 4]]
    np.testing.assert_array_equal(curve_dual_lengths(P), [1.5, 3.5, 2.0])
    np.testing.assert_array_equal(curve_dual_lengths(P, closed=True), [4.0, 3.5, 4.5])


def test_three_dimensional_input_keeps_its_dimension():
    P = [[0, 0, 0], [0, 0, 2], [0, 1, 2]]
    assert curve_edge_vectors(P).shape == (2, 3)
    np.testing.assert_array_equal(curve_edge_lengths(P), [2, 1])


# -- 2. closed forms ------------------------------------------------------------------


@pytest.mark.parametrize("r", [0.1, 1.0, 7.0])
@pytest.mark.parametrize("k", [6, 64, 500])
def test_length_of_an_inscribed_polygon(r, k):
    # a regular k-gon inscribed in a circle: 2 k r sin(pi/k), below 2 pi r
    L = curve_length(circle(k, r), closed=True)
    assert L == pytest.approx(2 * k * r * np.sin(np.pi / k), rel=1e-13)
    assert L < 2 * np.pi * r  # chords are shorter than arcs


def test_length_converges_to_the_arc_length_of_a_helix():
    # helix (cos t, sin t, c t), t in [0, 4 pi]: length 4 pi sqrt(1 + c^2)
    exact = 4 * np.pi * np.sqrt(1 + 0.5**2)
    errs = [exact - curve_length(helix(k, 1.0, 0.5, 2.0)) for k in (50, 100, 200)]
    assert all(e > 0 for e in errs)
    assert np.all(np.log2(np.divide(errs[:-1], errs[1:])) > 1.9)


# -- 3. identities ----------------------------------------------------------------------


@pytest.mark.parametrize("closed", [False, True])
def test_dual_lengths_sum_to_the_length(closed, rng):
    P = rng.normal(size=(17, 3))
    assert curve_dual_lengths(P, closed=closed).sum() == pytest.approx(
        curve_length(P, closed=closed), rel=1e-14
    )


# -- arc length -----------------------------------------------------------------------


def test_is_arclength():
    assert is_arclength(circle(20), closed=True)
    assert not is_arclength(ellipse(20), closed=True)
    # the thesis's |d gamma| = 1
    unit = np.c_[np.arange(5.0), np.zeros(5)]
    assert is_arclength(unit, length=1.0)
    assert not is_arclength(2 * unit, length=1.0)
    # the closing edge counts
    assert not is_arclength(unit, closed=True)


def test_is_arclength_rejects_bad_parameters():
    with pytest.raises(ParameterError, match="length"):
        is_arclength(circle(8), closed=True, length=0)
    with pytest.raises(ParameterError, match="rtol"):
        is_arclength(circle(8), closed=True, rtol=-1)


def test_resample_straight_line_is_exactly_uniform():
    P = np.c_[[0.0, 0.1, 0.5, 2.0, 3.0], np.zeros(5)]
    Q = resample_arclength(P, 7)
    np.testing.assert_allclose(Q[:, 0], np.linspace(0, 3, 7), atol=1e-15)
    assert is_arclength(Q, rtol=1e-12)


def test_resample_square_hits_the_corners():
    # perimeter 4 at 40 points: spacing 0.1 divides every side, so every chord is 0.1
    Q = resample_arclength([[0, 0], [1, 0], [1, 1], [0, 1]], 40, closed=True)
    assert Q.shape == (40, 2)
    assert is_arclength(Q, closed=True, length=0.1, rtol=1e-12)
    np.testing.assert_allclose(Q[10], [1, 0], atol=1e-14)


def test_resample_keeps_ends_and_lies_on_the_curve(rng):
    P = np.cumsum(rng.normal(size=(12, 3)), axis=0)
    Q = resample_arclength(P, 50)
    np.testing.assert_array_equal(Q[0], P[0])
    np.testing.assert_allclose(Q[-1], P[-1], atol=1e-13)
    # a chord never exceeds the arc length between its points
    assert curve_length(Q) <= curve_length(P) * (1 + 1e-13)


def test_resample_a_circle_gives_nearly_equal_chords():
    Q = resample_arclength(circle(400, 2.0), 37, closed=True)
    assert is_arclength(Q, closed=True, rtol=1e-4)
    np.testing.assert_allclose(np.linalg.norm(Q, axis=1), 2.0, rtol=1e-4)


def test_resample_skips_zero_length_edges():
    Q = resample_arclength([[0, 0], [1, 0], [1, 0], [2, 0]], 5)
    np.testing.assert_allclose(Q[:, 0], [0, 0.5, 1, 1.5, 2])


def test_resample_errors():
    with pytest.raises(CurveError, match="total length zero"):
        resample_arclength([[1, 1], [1, 1]], 3)
    with pytest.raises(ParameterError, match="k"):
        resample_arclength(circle(8), 2, closed=True)


# -- 4. invariance, property-based -------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    scale=st.floats(1e-3, 1e3),
    d=st.sampled_from([2, 3]),
    closed=st.booleans(),
)
def test_lengths_under_rigid_motion_and_scaling(seed, scale, d, closed):
    rng = np.random.default_rng(seed)
    P = rng.normal(size=(int(rng.integers(3, 30)), d))
    Q = scale * P @ random_rotation(rng, d).T + rng.normal(size=d)
    np.testing.assert_allclose(
        curve_edge_lengths(Q, closed=closed), scale * curve_edge_lengths(P, closed=closed),
        rtol=1e-11,
    )


# -- 6. errors name the culprit -----------------------------------------------------------


def test_zero_length_edge_names_the_edge():
    with pytest.raises(CurveError, match=r"edge 2 \(point 2 to point 3\) has zero length") as e:
        check_regular([[0, 0], [1, 0], [1, 1], [1, 1], [2, 2]])
    assert e.value.index == 2 and e.value.edge == 2


def test_zero_length_closing_edge_names_the_last_edge():
    with pytest.raises(CurveError, match=r"edge 3 \(point 3 to point 0\)") as e:
        check_regular([[0, 0], [1, 0], [1, 1], [0, 0]], closed=True)
    assert e.value.index == 3


def test_fold_back_names_the_point():
    with pytest.raises(CurveError, match=r"folds back on itself at point 2") as e:
        check_regular([[0, 0], [1, 0], [2, 0], [1.5, 0], [1.5, 1]])
    assert e.value.index == 2 and e.value.vertex == 2


def test_fold_back_at_point_zero_of_a_closed_curve():
    # the closing edge (0.5,0)->(0,0) and edge 0 (0,0)->(1,0) fold back at point 0
    with pytest.raises(CurveError, match="point 0") as e:
        check_regular([[0, 0], [1, 0], [0.5, 1], [0.5, 0.0], [0.2, 0]], closed=True)
    assert e.value.index == 0


def test_fold_back_in_space():
    with pytest.raises(CurveError, match="point 1"):
        check_regular([[0, 0, 0], [0, 0, 1], [0, 0, -3]])


def test_straight_continuation_and_near_fold_are_regular():
    # collinear, same direction: regular (the thesis's "±" only excludes "-")
    check_regular([[0, 0], [1, 0], [2, 0]])
    # a very sharp but not exact fold-back
    check_regular([[0, 0], [1, 0], [0, 1e-6]])
    assert is_regular([[0, 0], [1, 0], [0, 1e-6]])


def test_is_regular_is_false_exactly_when_check_raises():
    assert is_regular(circle(7), closed=True)
    assert not is_regular([[0, 0], [1, 0], [1, 0]])
    assert not is_regular([[0, 0], [1, 0], [0, 0]])
    with pytest.raises(CurveError, match="shape"):
        is_regular([1, 2, 3])  # malformed input is an error, not "irregular"


def test_malformed_polylines():
    with pytest.raises(CurveError, match=r"point 1 is not finite") as e:
        curve_edge_lengths([[0, 0], [np.nan, 1], [2, 2]])
    assert e.value.index == 1
    with pytest.raises(CurveError, match="needs at least 3"):
        curve_length([[0, 0], [1, 0]], closed=True)
    with pytest.raises(CurveError, match="shape"):
        curve_length(np.zeros((4, 4)))
    with pytest.raises(ParameterError, match="closed"):
        curve_length(circle(5), closed="yes")
