"""PNG pictures of point clouds (splats) and of polygon meshes with their own edges (P6)."""

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.errors import MeshError, ParameterError
from ddgkit.render import color_scale, read_png, render_points, render_points_png
from ddgkit.render.colormaps import UNREACHABLE_COLOR
from ddgkit.render.polygons import fan_triangles, render_polygon_mesh
from ddgkit.shapes import icosphere, torus


def sphere_points(n, seed=0):
    X = np.random.default_rng(seed).normal(size=(n, 3))
    return X / np.linalg.norm(X, axis=1, keepdims=True)


def covered(img, bg=255):
    return np.any(img != bg, axis=-1)


def test_each_view_shows_the_cloud_with_the_same_area_for_a_sphere():
    P = sphere_points(4000)
    img = render_points(P, views=("front", "side", "top"), width=600, height=220,
                        titles=False)
    tiles = np.split(img, 3, axis=1)
    counts = [int(covered(t).sum()) for t in tiles]
    # a sphere's outline is a disc of the same size in every view: 0.92 of the tile's width
    r = 0.92 * 200 / 2
    for c in counts:
        assert c == pytest.approx(np.pi * r * r, rel=0.05)
    assert max(counts) - min(counts) < 0.03 * max(counts)


def test_unlit_splats_take_the_exact_colour_map_colour_of_their_value():
    V, _ = icosphere(1.0, 3)
    vals = np.full(len(V), 0.25)
    img = render_points(V, vals, limits=(0.0, 1.0), shading=False, colorbar=False,
                        width=200, height=200, supersample=1)
    want = np.round(color_scale(vals, (0.0, 1.0)).colors([0.25])[0] * 255)
    mask = covered(img)
    assert mask.sum() > 5000
    inner = mask & np.roll(mask, 1, 0) & np.roll(mask, -1, 0) & np.roll(mask, 1, 1) & \
        np.roll(mask, -1, 1)
    assert np.abs(img[inner].astype(int) - want).max() <= 1


def test_colour_follows_the_value_through_the_map():
    # a line of points along x, value = x: the colour at each splat's centre is the map's
    x = np.linspace(-1, 1, 9)
    P = np.stack([x, np.zeros(9), np.zeros(9)], axis=1)
    img = render_points(P, x, shading=False, colorbar=False, width=360, height=80,
                        supersample=1, radius=0.05, limits=(-1.0, 1.0))
    cs = color_scale(x, (-1.0, 1.0))
    cols = np.flatnonzero(covered(img).any(axis=0))
    x0, x1 = cols.min(), cols.max()
    row = np.flatnonzero(covered(img).any(axis=1)).mean()
    for xi in x:
        # splat centres sit inside [x0, x1] shrunk by one radius
        r = (x1 - x0) * 0.05 / 2.1
        px = x0 + r + (xi + 1) / 2 * (x1 - x0 - 2 * r)
        got = img[int(round(row)), int(round(px))].astype(int)
        assert np.abs(got - np.round(cs.colors([xi])[0] * 255)).max() <= 2, xi


@pytest.mark.parametrize("order", [(0, 1), (1, 0)])
def test_a_near_splat_hides_a_far_one(order):
    # two points on the camera axis (front = +z): the nearer (z = 1) is drawn, in any order
    P = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0], [3.0, 0.0, 0.0]])[[*order, 2]]
    vals = np.array([1.0, 0.0, 0.5])[[*order, 2]]
    img = render_points(P, vals, radius=0.5, front="world", shading=False, colorbar=False,
                        width=200, height=100, supersample=1, limits=(0.0, 1.0))
    cs = color_scale(vals, (0.0, 1.0))
    ys, xs = np.nonzero(covered(img))
    left = xs < img.shape[1] / 2
    cy, cx = int(ys[left].mean()), int(xs[left].mean())
    near = np.round(cs.colors([1.0])[0] * 255)
    assert np.abs(img[cy, cx].astype(int) - near).max() <= 1
    # seen from behind the far point wins
    img = render_points(P, vals, radius=0.5, front="world", views=[(180, 0)], shading=False,
                        colorbar=False, width=200, height=100, supersample=1,
                        limits=(0.0, 1.0))
    ys, xs = np.nonzero(covered(img))
    right = xs > img.shape[1] / 2  # the camera turned round: +x is on the left
    cy, cx = int(ys[right].mean()), int(xs[right].mean())
    assert np.abs(img[cy, cx].astype(int) - np.round(cs.colors([0.0])[0] * 255)).max() <= 1


@pytest.mark.parametrize("scale", [1e-150, 1e150, 1e300, 1e-300])
def test_framing_is_the_same_at_any_scale(scale):
    V, _ = torus(2.0, 0.7, 32, 16)
    ref = render_points(V, V[:, 0], width=160, height=120, views=("front", "iso"))
    img = render_points(V * scale, V[:, 0], width=160, height=120, views=("front", "iso"))
    assert np.array_equal(covered(img), covered(ref))
    assert np.abs(img.astype(int) - ref.astype(int)).max() <= 2


def test_clouds_near_the_float64_limit():
    P = sphere_points(500) * 1.7e308
    img = render_points(P, P[:, 2] / 1e308, width=120, height=90)
    assert covered(img).sum() > 1000


def test_empty_one_point_and_bad_clouds():
    with pytest.raises(MeshError, match="0 points"):
        render_points(np.zeros((0, 3)))
    with pytest.raises(MeshError, match="1 points, fewer than the 2"):  # no spacing
        render_points([[1e200, -3.0, 7.0]])
    # two points: each a disc of twice their distance, the pair framed as the views share
    img = render_points([[0, 0, 0], [1e200, 0, 0]], width=300, height=100, supersample=1,
                        shading=False)
    assert covered(img).sum() > 0.25 * 300 * 100
    with pytest.raises(MeshError, match="point 2"):
        render_points([[0, 0, 0], [1, 0, 0], [np.nan, 0, 0]])
    with pytest.raises(MeshError, match="equal|duplicate|same"):
        render_points([[0, 0, 0], [1, 0, 0], [1, 0, 0]])
    P = sphere_points(50)
    with pytest.raises(ParameterError, match="vertex 3"):
        render_points(P, np.r_[np.zeros(3), np.nan, np.zeros(46)])
    with pytest.raises(ParameterError, match="values"):
        render_points(P, np.zeros(49))
    with pytest.raises(ParameterError, match="radius"):
        render_points(P, radius=-1.0)
    with pytest.raises(ParameterError, match="normals"):
        render_points(P, normals=np.zeros((50, 2)))
    with pytest.raises(ParameterError, match="point 4"):
        render_points(P, normals=np.r_[np.ones((4, 3)), [[np.inf, 0, 0]], np.ones((45, 3))])
    with pytest.raises(MeshError, match="fewer than"):
        render_points([[0, 0, 0], [1, 0, 0]], width=64, height=64, radius=1e-9)


def test_unreachable_points_are_grey_and_named():
    P = sphere_points(2000)
    d = P[:, 0] + 1.0
    d[P[:, 2] > 0.3] = np.inf
    img = render_points(P, d, shading=False, front="world", width=300, height=200,
                        supersample=1)
    grey = np.round(np.asarray(UNREACHABLE_COLOR) * 255)
    hits = np.all(np.abs(img.astype(int) - grey) <= 1, axis=-1)
    assert hits.sum() > 2000  # the cap facing the camera (z > 0.3)


def test_normals_shade_and_a_flat_cloud_edge_on_is_tipped():
    g = np.linspace(0, 1, 20)
    X, Y = np.meshgrid(g, g)
    P = np.stack([X.ravel(), Y.ravel(), np.zeros(400)], axis=1)
    lit = render_points(P, front="world", width=100, height=100, supersample=1)
    flat = render_points(P, front="world", width=100, height=100, supersample=1,
                         shading=False)
    m = covered(flat)
    # facing the camera: Lambert with the head light, a = 0.3, |n . l| = l_z
    lz = 1.0 / np.linalg.norm([-0.35, 0.45, 1.0])
    ratio = lit[m].astype(float).mean() / flat[m].astype(float).mean()
    assert ratio == pytest.approx(0.3 + 0.7 * lz, abs=0.01)
    sideways = np.tile([1.0, 0.0, 0.35], (400, 1))  # normals at right angles to the light
    dark = render_points(P, normals=sideways, front="world", width=100, height=100,
                         supersample=1)
    assert dark[m].astype(float).mean() < 0.35 * 255 + 2
    side = render_points(P, front="world", views=("front", "side"), width=200, height=100)
    assert covered(side[:, 100:]).sum() > 0.3 * covered(side[:, :100]).sum()


def test_marks_show_on_the_visible_side_only():
    P = sphere_points(3000)
    near = int(np.argmax(P[:, 2]))
    far = int(np.argmin(P[:, 2]))
    plain = render_points(P, front="world", width=200, height=200, supersample=1)
    with_near = render_points(P, front="world", width=200, height=200, supersample=1,
                              marks=[near])
    with_far = render_points(P, front="world", width=200, height=200, supersample=1,
                             marks=[far])
    assert (with_near != plain).any()
    assert np.array_equal(with_far, plain)


def test_png_twin_writes_the_picture(tmp_path):
    P = sphere_points(300)
    out = render_points_png(tmp_path / "p.png", P, P[:, 1], width=120, height=80)
    assert np.array_equal(read_png(out), render_points(P, P[:, 1], width=120, height=80))


def test_a_large_cloud_is_vectorised():
    import time

    P = sphere_points(200_000, seed=3)
    t = time.perf_counter()
    img = render_points(P, P[:, 0], width=400, height=300)
    assert time.perf_counter() - t < 30
    assert covered(img).sum() > 0.3 * 400 * 300 * 0.5


# -- polygon meshes -------------------------------------------------------------------


def test_fan_triangles_cover_each_polygon():
    Q = ddg.quad_sphere(3)
    F, face = fan_triangles(Q)
    assert F.shape == (int((Q.counts - 2).sum()), 3)
    area = 0.5 * np.linalg.norm(np.cross(Q.V[F[:, 1]] - Q.V[F[:, 0]],
                                         Q.V[F[:, 2]] - Q.V[F[:, 0]]), axis=1)
    assert np.all(area > 0)
    assert np.array_equal(np.bincount(face), Q.counts - 2)
    with pytest.raises(ParameterError, match="PolygonMesh"):
        fan_triangles(np.zeros((3, 3)))


def test_polygon_edges_are_drawn_and_fan_diagonals_are_not():
    Q = ddg.quad_grid(2, 2)
    img = render_polygon_mesh(Q, front="world", shading=False, width=200, height=200,
                              supersample=1, edge_width=2.0)
    ys, xs = np.nonzero(covered(img))
    x0, x1, y0, y1 = xs.min(), xs.max(), ys.min(), ys.max()

    def at(u, v):  # the pixel of the surface point (u, v) of the unit square
        return img[int(round(y1 - v * (y1 - y0))), int(round(x0 + u * (x1 - x0)))].astype(int)

    mesh = np.round(np.array([0.78, 0.78, 0.80]) * 255)
    for u, v in [(0.25, 0.25), (0.75, 0.25), (0.25, 0.75), (0.75, 0.75), (0.125, 0.125)]:
        assert np.abs(at(u, v) - mesh).max() <= 2, (u, v)  # on the diagonals of the fans
    for u, v in [(0.25, 0.5), (0.5, 0.25), (0.5, 0.75), (0.75, 0.5)]:
        assert at(u, v).max() < 60, (u, v)  # on polygon edges
    # the triangle wireframe would draw the diagonals
    F, _ = fan_triangles(Q)
    wire = ddg.render_mesh(Q.V, F, front="world", shading=False, width=200, height=200,
                           supersample=1, wireframe=True)
    yc, xc = int(round(y1 - 0.25 * (y1 - y0))), int(round(x0 + 0.25 * (x1 - x0)))
    assert wire[yc - 2 : yc + 3, xc - 2 : xc + 3].astype(int).max(axis=-1).min() < 150


def test_polygon_fields_per_vertex_and_per_face():
    Q = ddg.quad_torus(16, 8)
    a = render_polygon_mesh(Q, Q.V[:, 2], width=120, height=90, colorbar=False)
    b = render_polygon_mesh(Q, np.arange(Q.n_faces) % 2, per="face", width=120, height=90,
                            colorbar=False, edges=False)
    assert covered(a).sum() > 1000 and covered(b).sum() > 1000
    with pytest.raises(ParameterError, match="one per polygon"):
        render_polygon_mesh(Q, np.zeros(Q.n_faces + 1), per="face")
    plain = render_polygon_mesh(Q, width=120, height=90, edges=False)
    edged = render_polygon_mesh(Q, width=120, height=90)
    dark = lambda im: np.all(im < 60, axis=-1)  # noqa: E731
    assert dark(edged).sum() > dark(plain).sum() + 200


# -- the viewer's data for clouds, edges and arrows (the browser tests draw them) ------------


def _page_data(page):
    import json

    start = page.index('id="ddgkit-data">') + len('id="ddgkit-data">')
    return json.loads(page[start : page.index("</script>", start)])


@pytest.mark.parametrize("scale", [1e-300, 1e150, 1.7e308])
def test_viewer_frames_clouds_and_arrows_alike_at_any_scale(scale):
    from ddgkit.render.viewer import _unpack, viewer_html

    P = sphere_points(400)
    X = np.cross(P, [0.0, 0.0, 1.0])
    none = np.zeros((0, 3), dtype=np.int64)
    ref = _page_data(viewer_html(P, none, {"z": P[:, 2]}, vectors=X))
    got = _page_data(viewer_html(P * scale, none, {"z": P[:, 2]}, vectors=X * scale))
    assert got["cloud"] and got["n_arrows"] == ref["n_arrows"] > 0
    assert got["point_radius"] == pytest.approx(ref["point_radius"], rel=1e-9)
    np.testing.assert_allclose(_unpack(got["segments"]), _unpack(ref["segments"]), atol=1e-6)
    assert np.array_equal(_unpack(got["positions"]), _unpack(ref["positions"]))
    V, F = icosphere(1.0, 2)
    ref = _page_data(viewer_html(V, F, vectors=np.cross(V, [0.0, 0.0, 1.0])))
    got = _page_data(viewer_html(V * scale, F, vectors=np.cross(V, [0.0, 0.0, 1.0]) * scale))
    np.testing.assert_allclose(_unpack(got["segments"]), _unpack(ref["segments"]), atol=1e-6)
    with pytest.raises(ParameterError, match="vectors"):
        viewer_html(P, none, vectors=np.zeros((399, 3)))
    with pytest.raises(ParameterError, match="edges"):
        viewer_html(V, F, edges=[[0, 1, 2]])
