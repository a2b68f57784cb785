"""Tests for ddgkit.render.camera (named views)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddgkit.errors import ParameterError
from ddgkit.render.camera import VIEWS, parse_views, view_rotation


@pytest.mark.parametrize("view", sorted(VIEWS))
def test_named_views_are_rotations(view):
    R = view_rotation(view)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-15)
    assert np.linalg.det(R) == pytest.approx(1.0)


@settings(max_examples=30, deadline=None)
@given(az=st.floats(-720, 720), el=st.floats(-90, 90))
def test_angle_pairs_are_rotations_with_y_up_when_level(az, el):
    R = view_rotation((az, el))
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    # the screen's x axis stays horizontal (no roll)
    assert abs(R[0, 1]) < 1e-12


def test_axes_of_the_named_views_by_hand():
    # the world axis that points at the viewer, and the one that is up on screen
    towards = {"front": [0, 0, 1], "back": [0, 0, -1], "side": [1, 0, 0], "left": [-1, 0, 0],
               "top": [0, 1, 0], "bottom": [0, -1, 0]}
    for name, axis in towards.items():
        np.testing.assert_allclose(view_rotation(name)[2], axis, atol=1e-15)
    np.testing.assert_allclose(view_rotation("top")[1], [0, 0, -1], atol=1e-15)
    np.testing.assert_allclose(view_rotation("front")[1], [0, 1, 0], atol=1e-15)
    # iso: 45 degrees round and 30 degrees above
    d = view_rotation("iso")[2]
    np.testing.assert_allclose(d, [np.cos(np.pi / 6) / np.sqrt(2), 0.5,
                                   np.cos(np.pi / 6) / np.sqrt(2)], atol=1e-15)


def test_parse_views_accepts_one_or_many():
    assert parse_views("top") == ["top"]
    assert parse_views((30, 10)) == [(30.0, 10.0)]
    assert parse_views(["front", (10, 20)]) == ["front", (10, 20)]


@pytest.mark.parametrize("bad", ["under", ("front", "x"), [(1, 2, 3)], [(np.nan, 0)], []])
def test_bad_views_are_rejected(bad):
    with pytest.raises(ParameterError, match="view"):
        parse_views(bad)
