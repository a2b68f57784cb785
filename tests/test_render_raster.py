"""Tests for ddgkit.render.raster (software z-buffer renderer)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddgkit.errors import MeshError, ParameterError
from ddgkit.render.camera import view_rotation
from ddgkit.render.colormaps import COLORMAPS, color_scale, colormap_table
from ddgkit.render.png import read_png
from ddgkit.render.raster import (
    _colorbar_layout,
    _format_ticks,
    _nice_ticks,
    render_mesh,
    render_mesh_png,
)
from ddgkit.shapes import icosphere, torus

# the unit square [-1, 1]^2 in the z = 0 plane, split along the diagonal 0-2
SQUARE_V = np.array([[-1.0, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]])
SQUARE_F = np.array([[0, 1, 2], [0, 2, 3]])
PLAIN = dict(width=100, height=100, supersample=1, colorbar=False, shading=False)


def covered(img, background=255):
    return np.any(img != background, axis=-1)


def nearly_same(a, b, levels=2, fraction=2e-3):
    """Images that differ by more than ``levels`` in at most ``fraction`` of pixels."""
    diff = np.abs(a.astype(int) - b.astype(int)).max(axis=-1)
    return np.mean(diff > levels) <= fraction


# -- by hand ------------------------------------------------------------------


def test_square_covers_exactly_the_pixels_inside():
    # front view, 100 x 100, one scale for the panel: 0.92 * 100 / 2 = 46 px per unit,
    # so the square spans x, y in [4, 96] and covers pixel centres 4.5 .. 95.5: 92 x 92
    img = render_mesh(SQUARE_V, SQUARE_F, color=(0, 0, 0), **PLAIN)
    assert img.shape == (100, 100, 3) and img.dtype == np.uint8
    cov = covered(img)
    assert cov.sum() == 92 * 92
    assert cov[4:96, 4:96].all()
    assert set(np.unique(img)) == {0, 255}


def test_scalar_is_interpolated_linearly_per_pixel():
    # s = x on the square, gray map on [-1, 1]: pixel column i has centre x = (i + 0.5 - 50) / 46
    img = render_mesh(SQUARE_V, SQUARE_F, SQUARE_V[:, 0], cmap="gray", limits=(-1, 1), **PLAIN)
    i = np.arange(4, 96)
    expect = np.round(255 * ((i + 0.5 - 50) / 46 + 1) / 2)
    np.testing.assert_allclose(img[50, 4:96, 0], expect, atol=1)
    assert np.all(img[10:90, 4:96] == img[50:51, 4:96])  # constant along each column


def test_per_face_values_fill_each_triangle():
    # face 0 is below the diagonal y = x (lower right), face 1 above it (upper left)
    img = render_mesh(SQUARE_V, SQUARE_F, [0.25, 0.75], per="face", cmap="gray", limits=(0, 1),
                      **PLAIN)
    assert img[80, 70, 0] == 64  # row 80 is y < 0 (rows run downwards), column 70 is x > 0
    assert img[20, 30, 0] == 191


def test_nearest_surface_wins():
    # two squares, the one at z = 1 (value 1) in front of the one at z = -1 (value 0)
    V = np.vstack([SQUARE_V + [0, 0, 1], SQUARE_V - [0, 0, 1]])
    F = np.vstack([SQUARE_F, SQUARE_F + 4])
    s = np.r_[np.ones(4), np.zeros(4)]
    front = render_mesh(V, F, s, cmap="gray", limits=(0, 1), **PLAIN)
    back = render_mesh(V, F, s, cmap="gray", limits=(0, 1), views="back", **PLAIN)
    assert front[50, 50, 0] == 255 and back[50, 50, 0] == 0


def test_isoline_at_a_level_darkens_only_nearby_columns():
    # level s = 0 lies on x = 0, i.e. pixel x = 50; line half-width 0.75 px at supersample 1
    base = render_mesh(SQUARE_V, SQUARE_F, SQUARE_V[:, 0], cmap="gray", limits=(-1, 1), **PLAIN)
    img = render_mesh(SQUARE_V, SQUARE_F, SQUARE_V[:, 0], cmap="gray", limits=(-1, 1),
                      isolines=[0.0], **PLAIN)
    changed = np.any(img != base, axis=-1)
    assert changed[10:90, 49:51].all()
    assert not changed[:, :49].any() and not changed[:, 51:].any()


def test_isoline_count_gives_evenly_spaced_levels():
    # 3 levels inside [-1, 1] at -0.5, 0, 0.5 -> pixel x = 27, 50, 73
    base = render_mesh(SQUARE_V, SQUARE_F, SQUARE_V[:, 0], cmap="gray", limits=(-1, 1), **PLAIN)
    img = render_mesh(SQUARE_V, SQUARE_F, SQUARE_V[:, 0], cmap="gray", limits=(-1, 1),
                      isolines=3, **PLAIN)
    cols = np.flatnonzero(np.any(img[50] != base[50], axis=-1))
    assert set(cols) == {26, 27, 49, 50, 72, 73}


def test_wireframe_draws_the_shared_diagonal():
    img = render_mesh(SQUARE_V, SQUARE_F, color=(1, 1, 1), background="black", wireframe=True,
                      **PLAIN)
    dark = np.all(img < 100, axis=-1)
    k = np.arange(10, 90)
    assert dark[99 - k, k].all()  # the diagonal from (-1, -1) to (1, 1) (rows downwards)
    assert not dark[30, 60] and not dark[70, 40]  # away from every edge


def test_supersampling_blends_edge_pixels():
    V = np.array([[-1.0, -1, 0], [1, -0.3, 0], [-0.2, 1, 0]])  # slanted edges
    F = [[0, 1, 2]]
    one = render_mesh(V, F, color=(0, 0, 0), **{**PLAIN, "supersample": 1})
    four = render_mesh(V, F, color=(0, 0, 0), **{**PLAIN, "supersample": 4})
    assert set(np.unique(one)) == {0, 255}
    assert len(np.unique(four)) > 5
    # coverage (ink) is conserved by the box filter, to discretisation error
    ink1 = (255 - one[..., 0].astype(float)).sum() / 255
    ink4 = (255 - four[..., 0].astype(float)).sum() / 255
    assert ink4 == pytest.approx(ink1, rel=0.02)


# -- closed forms -----------------------------------------------------------------


@pytest.mark.parametrize("view", ["front", "top", "iso"])
def test_sphere_silhouette_area_is_pi_r_squared(view):
    V, F = icosphere(1.0, 4)
    W = 200
    img = render_mesh(V, F, color=(0, 0, 0), views=view, **{**PLAIN, "width": W, "height": W})
    C = V @ view_rotation(view)[:2].T
    scale = 0.92 * (W / 2) / np.abs(C).max()
    assert covered(img).sum() == pytest.approx(np.pi * scale**2, rel=0.01)


def test_lambert_shading_is_brightest_facing_the_light():
    # on a sphere the brightest pixel is where the normal points at the light, up and left
    V, F = icosphere(1.0, 4)
    img = render_mesh(V, F, color=(1, 1, 1), background="black", **{**PLAIN, "shading": True,
                                                                      "width": 201, "height": 201})
    r, c = np.unravel_index(np.argmax(img[..., 0]), img.shape[:2])
    assert c < 100 and r < 100
    assert img[r, c, 0] >= 250 and img[100, 100, 0] < img[r, c, 0]


# -- identities -----------------------------------------------------------------


def test_side_view_is_the_front_view_of_the_rotated_mesh():
    V, F = torus(2.0, 0.7, 32, 16)  # symmetric, so the framing centre is the origin in any view
    for view in ("side", "top", (30.0, 20.0)):
        R = view_rotation(view)
        a = render_mesh(V, F, V[:, 2], views=view, width=120, height=90, colorbar=False,
                        front="world")
        b = render_mesh(V @ R.T, F, V[:, 2], views="front", width=120, height=90, colorbar=False,
                        front="world")
        assert nearly_same(a, b)


@settings(max_examples=8, deadline=None)
@given(scale=st.floats(1e-3, 1e3), shift=st.floats(-1e3, 1e3), seed=st.integers(0, 2**31))
def test_picture_ignores_translation_scaling_and_relabelling(scale, shift, seed):
    V, F = torus(2.0, 0.7, 24, 12)
    s = V[:, 0] * V[:, 1]
    rng = np.random.default_rng(seed)
    perm = rng.permutation(len(V))  # new vertex i is old vertex perm[i]
    inv = np.argsort(perm)
    F2 = inv[F][rng.permutation(len(F))]
    opts = dict(width=80, height=60, views=("iso",), isolines=4, colorbar=False)
    a = render_mesh(V, F, s, **opts)
    b = render_mesh(scale * V[perm] + shift, F2, s[perm], **opts)
    assert nearly_same(a, b, fraction=5e-3)


def test_views_are_tiled_and_share_the_image():
    V, F = torus(2.0, 0.7, 24, 12)
    img = render_mesh(V, F, views=("front", "side", "top", "iso"), width=200, height=160,
                      **{k: v for k, v in PLAIN.items() if k not in ("width", "height")})
    assert img.shape == (160, 200, 3)
    cov = covered(img)
    for r in (slice(0, 80), slice(80, 160)):
        for c in (slice(0, 100), slice(100, 200)):
            assert cov[r, c].sum() > 300
    assert not cov[:, 0].any() and not cov[0, :].any()  # margins stay background


def test_transparent_background_gives_alpha_coverage():
    img = render_mesh(SQUARE_V, SQUARE_F, background="transparent", **PLAIN)
    assert img.shape == (100, 100, 4)
    assert img[0, 0, 3] == 0 and img[50, 50, 3] == 255
    assert (img[50, 50, :3] != 255).any()


def test_two_dimensional_input_lies_in_the_plane():
    a = render_mesh(SQUARE_V[:, :2], SQUARE_F, color=(0, 0, 0), **PLAIN)
    b = render_mesh(SQUARE_V, SQUARE_F, color=(0, 0, 0), **PLAIN)
    assert np.array_equal(a, b)


def test_colorbar_shows_the_map_and_labels():
    V, F = icosphere(1.0, 2)
    opts = dict(width=400, height=300, limits=(-1, 1), cmap="viridis", diverging=False)
    lay = _colorbar_layout(color_scale(V[:, 2], **{k: opts[k] for k in ("limits", "cmap",
                                                                       "diverging")}),
                           "z (m)", 400, 300)
    img = render_mesh(V, F, V[:, 2], label="z (m)", **opts)
    bare = render_mesh(V, F, V[:, 2], colorbar=False, **opts)
    strip = img[:, -lay["width"]:].reshape(-1, 3).astype(int)
    table = (colormap_table("viridis", 64) * 255).round().astype(int)
    d = np.abs(strip[:, None, :] - table[None]).max(axis=-1).min(axis=1)
    assert (d <= 2).sum() > 0.5 * 14 * 200  # the gradient bar (14 px wide, most of the height)
    assert np.all(strip[np.argmin(np.abs(strip - table[0]).max(1))] - table[0] <= 2)
    assert (np.abs(strip).max(axis=1) == 0).sum() > 20  # black ink: frame, ticks and text
    assert not np.any(bare[:, -lay["width"] // 2:] != 255)  # without a bar: background only


def test_nice_ticks_and_labels_by_hand():
    np.testing.assert_allclose(_nice_ticks(0.0, 1.0), [0, 0.25, 0.5, 0.75, 1.0])
    np.testing.assert_allclose(_nice_ticks(-3.2, 3.2), [-3, -2, -1, 0, 1, 2, 3])
    assert _format_ticks(np.array([0.0, 0.25, 0.5])) == ["0.00", "0.25", "0.50"]
    assert _format_ticks(np.array([-2.0, 0.0, 2.0])) == ["-2", "0", "2"]
    assert _format_ticks(np.array([0.001, 0.002])) == ["1e-03", "2e-03"]
    assert _format_ticks(np.array([0.0, 2.5e-4, 5e-4])) == ["0.0e+00", "2.5e-04", "5.0e-04"]


def test_png_file_holds_the_rendered_image(tmp_path):
    V, F = icosphere(1.0, 2)
    out = render_mesh_png(tmp_path / "s.png", V, F, V[:, 0], width=64, height=48)
    assert np.array_equal(read_png(out), render_mesh(V, F, V[:, 0], width=64, height=48))


def test_empty_face_list_renders_background():
    img = render_mesh(SQUARE_V, np.zeros((0, 3), int), **PLAIN)
    assert np.all(img == 255)


# -- errors -------------------------------------------------------------------


def test_bad_face_index_names_the_face():
    with pytest.raises(MeshError, match=r"face 1 .*vertex 9"):
        render_mesh(SQUARE_V, [[0, 1, 2], [0, 2, 9]])


def test_scalar_errors_name_the_element():
    with pytest.raises(ParameterError, match=r"scalars.*4 rows"):
        render_mesh(SQUARE_V, SQUARE_F, [1.0, 2.0])
    with pytest.raises(ParameterError, match=r"vertex 2"):
        render_mesh(SQUARE_V, SQUARE_F, [0.0, 1, np.nan, 2])
    with pytest.raises(ParameterError, match=r"\(2,\) \(one per face\)"):
        render_mesh(SQUARE_V, SQUARE_F, [1.0, 2.0, 3.0], per="face")
    with pytest.raises(ParameterError, match=r"face 1"):
        render_mesh(SQUARE_V, SQUARE_F, [1.0, np.inf], per="face")


@pytest.mark.parametrize(
    ("options", "message"),
    [
        (dict(per="edge"), "per"),
        (dict(cmap="jet"), "cmap"),
        (dict(views=("front", "under")), "views"),
        (dict(views=()), "views"),
        (dict(background="pink"), "background"),
        (dict(background=(0, 0, 2)), "background"),
        (dict(color=(1, 0)), "color"),
        (dict(width=3), "width"),
        (dict(supersample=0), "supersample"),
        (dict(supersample=9), "supersample"),
        (dict(isolines=0), "isolines"),
        (dict(isolines=[np.nan]), "isolines"),
        (dict(limits=(1, 0)), "limits"),
    ],
)
def test_bad_options_are_rejected(options, message):
    with pytest.raises(ParameterError, match=message):
        render_mesh(SQUARE_V, SQUARE_F, SQUARE_V[:, 0], **options)


def test_isolines_and_colorbar_need_scalars():
    with pytest.raises(ParameterError, match="isolines"):
        render_mesh(SQUARE_V, SQUARE_F, isolines=3)
    with pytest.raises(ParameterError, match="colorbar"):
        render_mesh(SQUARE_V, SQUARE_F, colorbar=True)


def test_colorbar_wider_than_image_is_an_error():
    with pytest.raises(ParameterError, match="width"):
        render_mesh(SQUARE_V, SQUARE_F, SQUARE_V[:, 0], width=40, height=400)


def test_every_named_map_renders():
    for name in COLORMAPS:
        img = render_mesh(SQUARE_V, SQUARE_F, SQUARE_V[:, 0], cmap=name, **PLAIN)
        assert covered(img).any()


def test_unused_non_finite_vertex_and_zero_area_face_are_harmless():
    # an unreferenced NaN vertex does not move the framing; a degenerate face draws nothing
    V = np.vstack([SQUARE_V, [np.nan, np.nan, np.nan], [0.0, 0.0, 0.0]])
    F = np.vstack([SQUARE_F, [[0, 2, 5]]])  # vertex 5 on the diagonal: zero area
    img = render_mesh(V, F, color=(0, 0, 0), **PLAIN)
    assert np.array_equal(img, render_mesh(SQUARE_V, SQUARE_F, color=(0, 0, 0), **PLAIN))


def test_face_seen_edge_on_covers_no_pixels():
    V = np.array([[-1.0, -1, 0], [1, -1, 0], [0, -1, 1], [-1, 1, 0], [1, 1, 0]])
    F = [[0, 1, 2], [0, 1, 4]]  # face 0 is perpendicular to the screen in the front view
    img = render_mesh(V, F, [5.0, 1.0], per="face", cmap="gray", limits=(0, 5),
                      background="black", **PLAIN)
    assert set(np.unique(img)) == {0, 51}  # face 1 only (white would be face 0)


def test_half_transparent_background_composites_over_it():
    # straight alpha: a covered pixel is opaque mesh colour, an empty one the background
    img = render_mesh(SQUARE_V, SQUARE_F, color=(0, 0, 0), background=(1.0, 0.0, 0.0, 0.5),
                      **PLAIN)
    assert img.shape[-1] == 4
    np.testing.assert_array_equal(img[0, 0], [255, 0, 0, 128])
    np.testing.assert_array_equal(img[50, 50], [0, 0, 0, 255])
    # an anti-aliased edge pixel is a mix of the two, with alpha between
    tri = np.array([[-1.0, -1, 0], [1, -0.3, 0], [-0.2, 1, 0]])  # slanted edges
    aa = render_mesh(tri, [[0, 1, 2]], color=(0, 0, 0), background=(1.0, 0.0, 0.0, 0.5),
                     **{**PLAIN, "supersample": 4})
    mixed = aa[(aa[..., 3] > 128) & (aa[..., 3] < 255)]
    assert len(mixed) > 50 and np.all(mixed[:, 1:3] == 0) and np.all(mixed[:, 0] < 255)


def test_huge_image_is_refused_before_allocating():
    V, F = icosphere(1.0, 1)
    with pytest.raises(ParameterError, match=r"width.*height") as info:
        render_mesh(V, F, width=10**9, height=10**9)
    assert info.value.parameter == "width"
    # the cap counts supersamples: 2**14 x 2**14 at 1 is allowed by the check, x2 is not
    with pytest.raises(ParameterError, match="too large"):
        render_mesh(V, F, width=2**14, height=2**14, supersample=2)
