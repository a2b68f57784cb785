"""Tests for ddgkit.render.curveplot (curve plots coloured by curvature)."""

import sys

import numpy as np
import pytest

from ddgkit.errors import CurveError, ParameterError
from ddgkit.render.curveplot import plot_curve
from ddgkit.shapes import circle, ellipse, helix

pytest.importorskip("matplotlib", reason="plot_curve needs matplotlib (the plot extra)")


def collection(ax):
    (coll,) = ax.collections
    return coll


def test_plane_curve_segments_carry_mean_of_end_values():
    P = np.array([[0.0, 0], [1, 0], [2, 1], [3, 1]])
    ax = plot_curve(P, [0.0, 1.0, 3.0, 5.0])
    coll = collection(ax)
    np.testing.assert_allclose(coll.get_array(), [0.5, 2.0, 4.0])
    np.testing.assert_allclose(coll.get_segments()[1], [[1, 0], [2, 1]])
    assert ax.name == "rectilinear" and ax.get_aspect() == 1.0


def test_closed_curve_has_a_closing_segment():
    P = circle(12, radius=2.0)
    ax = plot_curve(P, np.arange(12.0), closed=True)
    segs = collection(ax).get_segments()
    assert len(segs) == 12
    np.testing.assert_allclose(segs[-1], [P[-1, :2], P[0, :2]])


def test_default_colour_is_curvature():
    # a counter-clockwise circle of radius r has curvature about 1/r everywhere (signed, > 0)
    ax = plot_curve(circle(64, radius=2.0), closed=True)
    vals = collection(ax).get_array()
    np.testing.assert_allclose(vals, 0.5, rtol=2e-3)
    # ellipse x = a cos t, y = b sin t: curvature from b/a^2 (ends of minor axis) to a/b^2
    vals = collection(plot_curve(ellipse(400, 2.0, 1.0), closed=True)).get_array()
    assert vals.min() == pytest.approx(0.25, rel=1e-2) and vals.max() == pytest.approx(2, rel=1e-2)


def test_space_curve_uses_3d_axes_and_helix_curvature():
    # helix (r cos t, r sin t, c t): kappa = r / (r^2 + c^2) = 0.8 for r = 1, c = 0.5
    r, c = 1.0, 0.5
    P = helix(200, radius=r, pitch=c, turns=2.0)
    ax = plot_curve(P)
    assert ax.name == "3d"
    inner = collection(ax).get_array()[2:-2]
    np.testing.assert_allclose(inner, r / (r**2 + c**2), rtol=1e-2)


def test_signed_values_get_a_diverging_map_centred_on_zero():
    P = np.c_[np.linspace(0, 1, 5), np.zeros(5)]
    coll = collection(plot_curve(P, [-1.0, 0.0, 0.5, 2.0, 1.0]))
    assert coll.norm.vmin == -coll.norm.vmax == -2.0
    assert coll.cmap.name == "ddgkit-coolwarm"


def test_figure_is_saved_and_not_blank(tmp_path):
    import matplotlib.image

    out = tmp_path / "curve.png"
    plot_curve(ellipse(64, 2.0, 1.0), closed=True, path=out, title="ellipse")
    img = matplotlib.image.imread(out)
    assert img.shape[0] > 100 and np.ptp(img[..., :3]) > 0.5


def test_draws_into_a_given_axes():
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    assert plot_curve(circle(8), closed=True, ax=ax) is ax


def test_errors_name_the_problem():
    P = circle(8)
    with pytest.raises(ParameterError, match=r"\(8,\)"):
        plot_curve(P, np.zeros(3), closed=True)
    with pytest.raises(ParameterError, match="point 2"):
        plot_curve(P, [0, 1, np.nan, 0, 0, 0, 0, 0], closed=True)
    with pytest.raises(ParameterError, match="cmap"):
        plot_curve(P, closed=True, cmap="jet")
    with pytest.raises(CurveError):
        plot_curve([[0.0, 0.0]])


def test_missing_matplotlib_gives_an_install_hint(monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(ImportError, match="pip install"):
        plot_curve(circle(8), closed=True)


def test_several_curves_share_one_axes_with_one_colour_bar():
    from matplotlib.figure import Figure

    fig = Figure()
    ax = fig.add_subplot()
    big, small = circle(32, radius=3.0), circle(32, radius=1.0)
    plot_curve(big, closed=True, ax=ax, color="0.6")
    plot_curve(small, closed=True, ax=ax, colorbar=False)
    assert len(ax.collections) == 2 and len(fig.axes) == 1  # no colour bar axes added
    grey = ax.collections[0].get_colors()
    np.testing.assert_allclose(grey[:, :3], 0.6)
    x0, x1 = ax.get_xlim()
    assert x0 <= -3 and x1 >= 3  # the view holds both curves
