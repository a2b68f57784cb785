"""Pixel tests of issue 24: framing of every mesh, truthful colours, marks and words."""

import numpy as np
import pytest

import ddgkit
from ddgkit.errors import MeshError
from ddgkit.render import UNREACHABLE_COLOR, color_scale, noise_floor, render_mesh
from ddgkit.shapes import grid

VIEWS4 = ("front", "side", "top", "iso")


def tiles(img, rows, cols, bar=0):
    H, W = img.shape[:2]
    pw, ph = (W - bar) // cols, H // rows
    return [img[r * ph:(r + 1) * ph, c * pw:(c + 1) * pw] for r in range(rows)
            for c in range(cols)]


def mesh_pixels(tile):
    return np.any(tile != 255, axis=-1)


def luminance(rgb):
    return (rgb.astype(float) / 255) @ [0.2126, 0.7152, 0.0722]


@pytest.mark.parametrize("factor", [1.0, 1e300, 1e-300])
def test_flat_mesh_shows_in_every_view_at_any_scale(factor):
    V, F = grid(10, 10)  # the z = 0 plane: two views see it edge-on
    img = render_mesh(V * factor, F, views=VIEWS4, width=400, height=400, titles=False)
    for t in tiles(img, 2, 2):
        assert mesh_pixels(t).sum() > 2000
    if factor != 1.0:
        np.testing.assert_array_equal(img, render_mesh(V, F, views=VIEWS4, width=400,
                                                       height=400, titles=False))


def test_needle_and_single_triangle_are_drawn():
    needle = np.array([[0.0, 0, 0], [1, 0, 0], [0.5, 1e-7, 0]])
    img = render_mesh(needle, [[0, 1, 2]], width=200, height=100, views=("front", "side"))
    for t in tiles(img, 1, 2):
        assert mesh_pixels(t).sum() >= 5
    tri = render_mesh(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]]), [[0, 1, 2]],
                      width=100, height=100, shading=False, color=(0, 0, 0))
    # half of the framed square (0.92 of the side) is the triangle
    assert mesh_pixels(tri).sum() == pytest.approx(0.5 * 92 * 92, rel=0.05)


def test_a_mesh_of_degenerate_faces_is_an_error_not_a_blank_picture():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]])  # collinear: zero area
    with pytest.raises(MeshError, match="mesh pixels"):
        render_mesh(V, [[0, 1, 2]], width=100, height=100)


def test_heat_has_no_black_silhouette():
    V, F = ddgkit.load_spot()
    u = ddgkit.heat_diffusion(V, F, ddgkit.delta_function(V, F, [0]), t=1e-3, steps=1)[-1]
    img = render_mesh(V, F, u, views=("front", "side"), width=500, height=250,
                      colorbar=False, titles=False)
    mask = mesh_pixels(img)
    assert mask.mean() > 0.2
    assert luminance(img[mask]).mean() > 0.45  # magma (zero = black) gave about 0.05


def test_colour_at_a_known_vertex():
    V, F = grid(21, 21, size=(2.0, 2.0))
    V = V - 0.5 * (V.min(0) + V.max(0))
    s = V[:, 0] + V[:, 1] + 3.0  # positive: the sequential map
    v = int(np.argmin(np.linalg.norm(V[:, :2], axis=1)))  # the vertex at the centre
    cs = color_scale(s)
    img = render_mesh(V, F, s, width=200, height=200, shading=False, colorbar=False)
    got = img[99:101, 99:101].reshape(-1, 3).astype(float).mean(axis=0)
    np.testing.assert_allclose(got, np.round(cs.colors([s[v]])[0] * 255), atol=4)
    assert not cs.diverging and cs.cmap == "heat"


def test_unreachable_vertices_are_grey_and_named():
    V, F = grid(5, 5)
    V2 = np.vstack([V, V + [3.0, 0, 0]])
    F2 = np.vstack([F, F + len(V)])
    d = np.r_[np.linalg.norm(V, axis=1), np.full(len(V), np.inf)]
    img = render_mesh(V2, F2, d, width=400, height=200, shading=False, colorbar=True)
    grey = np.round(np.array(UNREACHABLE_COLOR) * 255)
    hits = np.all(np.abs(img.astype(int) - grey) <= 1, axis=-1)
    assert hits[:, :150].sum() < 50 < hits[:, 150:300].sum()  # the second piece only
    assert hits[:, 300:].any()  # the swatch on the colour bar


def test_flat_gaussian_curvature_noise_is_drawn_as_zero():
    V, F = grid(12, 12)
    K = ddgkit.gaussian_curvature(V, F)
    assert 0 < np.abs(K).max() < 1e-10  # rounding noise
    floor = noise_floor(float(np.linalg.norm(np.ptp(V, axis=0))), -2)
    img = render_mesh(V, F, K, zero_below=floor, width=200, height=160, shading=False,
                      colorbar=False)
    mid = np.round(np.array(ddgkit.render.COLORMAPS["coolwarm"][4]) * 255)
    mesh = img[mesh_pixels(img)]
    close = np.abs(mesh.astype(int) - mid).max(axis=1) <= 1
    assert close.mean() > 0.97  # neutral (all but the anti-aliased rim), not red and blue


def test_source_mark_is_drawn_where_visible():
    V, F = ddgkit.load_spot()
    src = int(np.argmin(V[:, 2]))  # the tip of the nose: spot faces -z, its front view
    d = ddgkit.heat_method_distance(V, F, [src])
    a = render_mesh(V, F, d, width=300, height=300, colorbar=False)
    b = render_mesh(V, F, d, width=300, height=300, colorbar=False, marks=[src])
    changed = np.any(a != b, axis=-1)
    assert 10 < changed.sum() < 600  # a small disc
    assert np.any(np.all(b[changed] > 250, axis=-1))  # its white centre


def test_clipped_range_is_written_on_the_bar():
    V, F = ddgkit.load_spot()
    H = ddgkit.mean_curvature(V, F)
    cs = color_scale(H)
    assert cs.clipped_low and cs.clipped_high and cs.hi < np.max(H)
    assert any("2nd-98th percentile" in t for t in cs.notes())
    img = render_mesh(V, F, H, width=600, height=300)
    bar = render_mesh(V, F, H, width=600, height=300, limits=None)
    assert not np.array_equal(img, bar)  # extended ends and words differ


def test_render_result_displays_in_notebooks():
    V, F = grid(3, 3)
    png = render_mesh(V, F, width=40, height=30)._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    assert "<table>" in ddgkit.Mesh(V, F)._repr_html_()
