"""Tests for ddgkit.render.colormaps (colour tables, limits, mapping)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddgkit.errors import ParameterError
from ddgkit.render.colormaps import (
    COLORMAPS,
    DIVERGING,
    apply_colormap,
    color_limits,
    colormap_table,
)


def lightness(rgb):
    """CIE L* of sRGB colours in [0, 1] (D65)."""
    c = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    Y = c @ [0.2126, 0.7152, 0.0722]
    f = np.where(Y > (6 / 29) ** 3, np.cbrt(Y), Y / (3 * (6 / 29) ** 2) + 4 / 29)
    return 116 * f - 16


# -- by hand ------------------------------------------------------------------


def test_gray_is_the_identity_ramp():
    np.testing.assert_allclose(colormap_table("gray", 5)[:, 0], [0, 0.25, 0.5, 0.75, 1.0])


@pytest.mark.parametrize("name", sorted(COLORMAPS))
def test_table_ends_are_the_control_colours(name):
    t = colormap_table(name, 256)
    assert t.shape == (256, 3)
    np.testing.assert_allclose(t[0], COLORMAPS[name][0])
    np.testing.assert_allclose(t[-1], COLORMAPS[name][-1])
    assert t.min() >= 0 and t.max() <= 1


@pytest.mark.parametrize("name", ["viridis", "magma", "cividis", "gray"])
def test_sequential_maps_increase_in_lightness(name):
    # a perceptual sequential map must be monotone in L*, or the eye reads false bands
    L = lightness(colormap_table(name, 512))
    assert np.all(np.diff(L) > 0)


@pytest.mark.parametrize("name", DIVERGING)
def test_diverging_maps_are_lightest_in_the_middle(name):
    L = lightness(colormap_table(name, 513))
    assert np.all(np.diff(L[:257]) > 0) and np.all(np.diff(L[256:]) < 0)


def test_limits_default_robust_and_explicit():
    v = np.r_[np.arange(100.0), 1e6]  # one spike
    assert color_limits(v) == (0.0, 1e6)
    lo, hi = color_limits(v, "robust")
    assert 0.0 <= lo < 5 and 95 < hi < 100  # the spike is ignored
    assert color_limits(v, (2, 3)) == (2.0, 3.0)


def test_diverging_limits_are_symmetric_about_center():
    assert color_limits([-1.0, 3.0], diverging=True) == (-3.0, 3.0)
    assert color_limits([1.0, 4.0], diverging=True, center=2.0) == (0.0, 4.0)


def test_constant_and_empty_fields_get_a_unit_interval():
    assert color_limits([5.0, 5.0]) == (4.5, 5.5)
    assert color_limits([]) == (0.0, 1.0)
    assert color_limits([np.nan, 2.0]) == (1.5, 2.5)  # non-finite entries are ignored


def test_apply_maps_limits_to_end_colours_and_clips():
    c = apply_colormap([-5.0, 0.0, 1.0, 9.0], "viridis", (0.0, 1.0))
    np.testing.assert_allclose(c[0], COLORMAPS["viridis"][0])
    np.testing.assert_allclose(c[1], COLORMAPS["viridis"][0])
    np.testing.assert_allclose(c[2], COLORMAPS["viridis"][-1])
    np.testing.assert_allclose(c[3], COLORMAPS["viridis"][-1])


def test_apply_centre_of_diverging_map_is_its_middle_colour():
    c = apply_colormap([-2.0, 0.0, 1.0], "coolwarm", diverging=True)
    np.testing.assert_allclose(c[1], COLORMAPS["coolwarm"][4])


def test_nan_maps_to_grey():
    np.testing.assert_allclose(apply_colormap([0.0, np.nan, 1.0])[1], [0.5, 0.5, 0.5])


# -- property: mapping is invariant under affine changes of the data ------------


@settings(max_examples=30, deadline=None)
@given(a=st.floats(1e-3, 1e3), b=st.floats(-1e3, 1e3), seed=st.integers(0, 2**31))
def test_mapping_is_invariant_under_positive_affine_maps(a, b, seed):
    v = np.random.default_rng(seed).normal(size=50)
    np.testing.assert_allclose(apply_colormap(a * v + b, limits="robust"),
                               apply_colormap(v, limits="robust"), atol=1e-9)


# -- errors --------------------------------------------------------------------


def test_unknown_map_lists_choices():
    with pytest.raises(ParameterError, match=r"cmap.*'viridis'.*jet"):
        colormap_table("jet")


@pytest.mark.parametrize("bad", ["tight", (1.0, 1.0), (2.0, 1.0), (0.0,), "xx", (0, np.inf)])
def test_bad_limits_are_rejected(bad):
    with pytest.raises(ParameterError, match="limits"):
        color_limits([0.0, 1.0], bad)


def test_table_size_must_be_at_least_two():
    with pytest.raises(ParameterError, match="n"):
        colormap_table("gray", 1)
