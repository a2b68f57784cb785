"""Arrows, paths and the log map texture in PNG renders (issue 26, V5)."""

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.render import path_segments, render_mesh, tangent_arrows

RED = np.array([255, 0, 0])


def red(img):
    return np.all(img[..., :3] == RED, axis=-1)


@pytest.fixture(scope="module")
def grid():
    return ddg.grid(11, 11)  # the unit square in z = 0


def flat(V, F, **kw):
    # camera on +z, no shading: 200 px per view, 0.92 * 200 = 184 pixels per unit, the
    # square's centre (0.5, 0.5) at pixel (100, 100)
    return render_mesh(V, F, front="world", views="front", width=200, height=200,
                       shading=False, supersample=1, **kw)


def test_a_segment_is_drawn_where_it_projects(grid):
    V, F = grid
    seg = np.array([[[0.5, 0.5, 0.01], [0.9, 0.5, 0.01]]])
    img = flat(V, F, lines=seg, line_color=(1, 0, 0), line_width=3)
    r = red(img)
    assert r[100, 105:170].all()  # x from 100 to 100 + 0.4 * 184 = 173.6
    assert not r[100, 180:].any() and not r[:90].any() and not r[111:].any()
    assert not r[:, :98].any()


def test_hidden_segments_do_not_show():
    V, F = ddg.icosphere(1.0, 3)
    front = np.array([[[0.0, 0.0, 1.02], [0.3, 0.0, 0.98]]])
    back = front * np.array([1, 1, -1])
    kw = dict(front="world", views="front", width=160, height=160, line_color=(1, 0, 0),
              line_width=3, shading=False)
    assert red(render_mesh(V, F, lines=front, **kw)).sum() > 50
    assert red(render_mesh(V, F, lines=back, **kw)).sum() == 0


def test_arrows_of_a_constant_field(grid):
    V, F = grid
    X = np.tile([1.0, 0.0, 0.0], (len(V), 1))
    S = tangent_arrows(V, F, X, count=25)
    k = S.shape[0] // 3
    assert 16 <= k <= 36  # about `count`, spread by cells of side sqrt(1 / 25)
    shaft = S[0::3]
    np.testing.assert_allclose(shaft[:, 1] - shaft[:, 0], [[0.7 * 0.2, 0, 0]] * k, atol=1e-12)
    np.testing.assert_allclose(shaft[:, 0, 2], 0.05 * 0.2)  # lifted along the normal +z
    heads = S[1::3, 1] - S[1::3, 0]
    assert np.all(heads[:, 0] < 0)  # the head strokes point back
    img = flat(V, F, lines=S, line_color=(1, 0, 0))
    r = red(img)
    # every shaft's middle is drawn at its projected pixel (a 3 x 3 window)
    mid = 0.5 * (shaft[:, 0] + shaft[:, 1])
    cols = (100 + (mid[:, 0] - 0.5) * 184).astype(int)
    rows = (100 - (mid[:, 1] - 0.5) * 184).astype(int)
    for y, x in zip(rows, cols, strict=True):
        if 0 < x < 199:
            assert r[y - 1 : y + 2, x - 1 : x + 2].any(), (y, x)
    assert r.sum() > 20 * k


def test_zero_field_draws_no_arrows(grid):
    V, F = grid
    assert tangent_arrows(V, F, np.zeros((len(V), 3))).shape == (0, 2, 3)
    with pytest.raises(ddg.ParameterError, match=r"`X` must be an \(121, 3\)"):
        tangent_arrows(V, F, np.zeros((5, 3)))
    bad = np.zeros((len(V), 3))
    bad[7, 1] = np.nan
    with pytest.raises(ddg.ParameterError, match="`X` at vertex 7 is not finite"):
        tangent_arrows(V, F, bad)


def test_checkerboard_has_both_colours_in_the_right_squares(grid):
    V, F = grid
    img = flat(V, F, texture=V[:, 0] + 1j * V[:, 1], texture_period=0.25)
    c = img[..., :3].reshape(-1, 3)
    colours = {tuple(x) for x in c[np.any(c != 255, axis=1)]}
    assert colours == {(237, 237, 237), (217, 84, 26)}
    def at(x, y):
        return tuple(img[int(100 - (y - 0.5) * 184), int(100 + (x - 0.5) * 184)])
    assert at(0.1, 0.1) == at(0.35, 0.35) == at(0.6, 0.1) != at(0.35, 0.1) == at(0.1, 0.35)


def test_polar_texture_is_periodic_in_the_angle_with_rings(grid):
    V, F = grid
    z = (V[:, 0] - 0.5) + 1j * (V[:, 1] - 0.5)
    img = flat(V, F, texture=z, texture_period=0.1, texture_style="polar").astype(float)
    def at(x, y):
        return img[int(round(100 - y * 184)), int(round(100 + x * 184))]
    # same angle and ring (radius in [0.2, 0.3)): the same hue
    np.testing.assert_allclose(at(0.25, 0.0), at(0.24, 0.0), atol=3)
    # the ring [0.1, 0.2) is dark, [0.2, 0.3) is not
    assert at(0.15, 0.0).sum() < 0.7 * at(0.25, 0.0).sum()
    # opposite directions have different hues
    assert np.abs(at(0.25, 0.0) - at(-0.25, 0.0)).max() > 60


def test_texture_errors(grid):
    V, F = grid
    with pytest.raises(ddg.ParameterError, match="`texture` must be 121 complex"):
        flat(V, F, texture=np.zeros(3))
    with pytest.raises(ddg.ParameterError, match="`scalars` or `texture`"):
        flat(V, F, scalars=V[:, 0], texture=V[:, :2])
    with pytest.raises(ddg.ParameterError, match="`lines` must be a \\(k, 2, 3\\)"):
        flat(V, F, lines=np.zeros((3, 3)))


def test_a_traced_path_is_drawn_over_the_sphere():
    V, F = ddg.icosphere(1.0, 3)
    P = np.stack([np.sin(np.linspace(-1, 1, 30)), np.zeros(30), np.cos(np.linspace(-1, 1, 30))],
                 axis=1)
    S = path_segments(V, F, P)
    assert S.shape == (29, 2, 3)
    # lifted by 0.2 % of the box diagonal 2 sqrt(3)
    np.testing.assert_allclose(np.linalg.norm(S[:, 0], axis=1), 1 + 0.004 * np.sqrt(3), atol=1e-4)
    img = render_mesh(V, F, lines=S, line_color=(1, 0, 0), front="world", views="front",
                      width=160, height=160, shading=False)
    r = red(img)
    rows, cols = np.nonzero(r)
    assert r.sum() > 100
    assert abs(np.median(rows) - 80) <= 2  # the equator y = 0, across the middle row
    assert cols.min() < 40 and cols.max() > 120
