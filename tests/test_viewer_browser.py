"""The viewer page in a real browser: headless Chromium with SwiftShader WebGL.

Needs three things: ``/usr/bin/chromium``, its driver ``chromedriver`` and the
``selenium`` package (Debian: ``apt-get install chromium chromium-driver``; pip:
the ``test`` extra). When one is missing the tests are skipped with a reason
that names it, so the README's test command passes on a machine without a
browser; CI (``.ci/run``) installs both packages and sets
``DDGKIT_REQUIRE_BROWSER=1``, which turns a missing piece into a failure.
"""

import base64
import importlib.util
import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from ddgkit.render.colormaps import colormap_table
from ddgkit.render.png import read_png
from ddgkit.render.viewer import write_viewer
from ddgkit.shapes import torus

CHROMIUM = Path("/usr/bin/chromium")
DRIVER = Path(shutil.which("chromedriver") or "/usr/bin/chromedriver")


def _missing() -> str:
    """What the browser tests lack, in words ("" when everything is there)."""
    if not CHROMIUM.exists():
        return "/usr/bin/chromium is not installed (apt-get install chromium chromium-driver)"
    if not DRIVER.exists():
        return "chromium is installed but chromedriver is not (apt-get install chromium-driver)"
    if importlib.util.find_spec("selenium") is None:
        return "the selenium package is not installed (pip install '.[test]')"
    return ""


MISSING = _missing()
if MISSING and os.environ.get("DDGKIT_REQUIRE_BROWSER") == "1":
    raise RuntimeError(f"DDGKIT_REQUIRE_BROWSER=1 but {MISSING}")

pytestmark = pytest.mark.skipif(bool(MISSING), reason=f"headless browser test: {MISSING}")

FLAGS = [
    "--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--no-first-run", "--disable-dev-shm-usage", "--window-size=640,480",
    "--force-device-scale-factor=1", "--hide-scrollbars",
]


@pytest.fixture(scope="module")
def browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    profile = tempfile.mkdtemp(prefix="ddgkit-chromium-")
    for flag in [*FLAGS, f"--user-data-dir={profile}"]:
        options.add_argument(flag)
    driver = webdriver.Chrome(options=options, service=Service(str(DRIVER)))
    yield driver
    driver.quit()
    shutil.rmtree(profile, ignore_errors=True)


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    V, F = torus(2.0, 0.7, 48, 24)
    path = tmp_path_factory.mktemp("viewer") / "torus.html"
    # placeholder fields for the test only: height and x coordinate
    write_viewer(path, V, F, {"height": V[:, 2] + 1.0, "x": V[:, 0]}, title="torus")
    return path


def open_page(driver, url):
    driver.get(url)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        state = driver.execute_script(
            "var v = window.ddgkitViewer; return v ? [v.ready, v.error] : [false, null];")
        if state[0] or state[1]:
            break
        time.sleep(0.05)
    assert state == [True, None], f"viewer did not start: {state}"


def pixels(driver):
    """The WebGL canvas as an (h, w, 3) uint8 array, top row first."""
    p = driver.execute_script("return window.ddgkitViewer.pixels();")
    rgba = np.frombuffer(base64.b64decode(p["rgba"]), dtype=np.uint8)
    return rgba.reshape(p["height"], p["width"], 4)[::-1, :, :3]


def screenshot(driver, path):
    path.write_bytes(driver.get_screenshot_as_png())
    return read_png(path)[..., :3]


def mesh_mask(img):
    return np.any(img < 245, axis=-1)


def matches_map(img, mask, cmap):
    """Fraction of mesh pixels whose colour is a shaded colour-map colour (same direction)."""
    c = img[mask].astype(float)
    c = c[c.max(axis=1) > 60]  # very dark pixels carry little hue
    table = colormap_table(cmap, 256) * 255
    u = c / np.linalg.norm(c, axis=1, keepdims=True)
    t = table / np.linalg.norm(table, axis=1, keepdims=True)
    best = (u @ t.T).max(axis=1)
    return np.mean(best > 0.999)


def test_page_renders_the_mesh_in_colour_map_colours(browser, page, tmp_path):
    open_page(browser, page.as_uri())
    assert browser.execute_script("return window.ddgkitViewer.fields;") == ["height", "x"]
    assert browser.execute_script("return window.ddgkitViewer.field;") == "height"
    img = pixels(browser)
    mask = mesh_mask(img)
    assert 0.1 < mask.mean() < 0.9  # the torus fills part of the canvas, not all of it
    assert matches_map(img, mask, "heat") > 0.9  # "height" is positive: the sequential map
    shot = screenshot(browser, tmp_path / "shot.png")
    h, w = shot.shape[:2]
    middle = shot[h // 4 : 3 * h // 4, w // 4 : 3 * w // 4]  # the mesh, away from the panels
    assert matches_map(middle, mesh_mask(middle), "heat") > 0.9


def test_switching_field_changes_the_picture(browser, page, tmp_path):
    open_page(browser, page.as_uri())
    before = pixels(browser)
    shot_before = screenshot(browser, tmp_path / "a.png")
    name = browser.execute_script("return window.ddgkitViewer.setField('x');")
    assert name == "x"
    after = pixels(browser)
    shot_after = screenshot(browser, tmp_path / "b.png")
    mask = mesh_mask(before) & mesh_mask(after)
    assert np.array_equal(mesh_mask(before), mesh_mask(after))  # same geometry, same view
    diff = np.abs(before.astype(int) - after.astype(int)).max(axis=-1)
    assert diff[mask].mean() > 20
    assert matches_map(after, mask, "coolwarm") > 0.9  # x is signed: diverging map
    h, w = shot_before.shape[:2]
    region = (slice(h // 4, 3 * h // 4), slice(w // 4, 3 * w // 4))
    assert np.abs(shot_before[region].astype(int) - shot_after[region].astype(int)).mean() > 5
    # the selector and the legend follow
    assert browser.execute_script("return document.getElementById('field').value;") == "x"
    assert browser.execute_script(
        "return document.getElementById('legend-name').textContent;") == "x"


def test_hash_selects_the_first_field(browser, page):
    open_page(browser, page.as_uri() + "#field=x")
    assert browser.execute_script("return window.ddgkitViewer.field;") == "x"


def test_isolines_draw_dark_lines(browser, page):
    open_page(browser, page.as_uri())
    plain = pixels(browser)
    assert browser.execute_script("return window.ddgkitViewer.setIsolines(true);") is True
    lined = pixels(browser)
    dark = lambda im: np.all(im < 40, axis=-1)  # noqa: E731
    assert dark(lined).sum() > dark(plain).sum() + 500


def test_drag_orbits_and_wheel_zooms(browser, page):
    from selenium.webdriver.common.action_chains import ActionChains

    open_page(browser, page.as_uri())
    canvas = browser.find_element("id", "view")
    start = pixels(browser)
    ActionChains(browser).move_to_element(canvas).click_and_hold().move_by_offset(0, 60) \
        .release().perform()
    time.sleep(0.2)  # the redraw is scheduled with requestAnimationFrame
    orbited = pixels(browser)
    assert np.abs(start.astype(int) - orbited.astype(int)).max(axis=-1).mean() > 5
    ActionChains(browser).scroll_to_element(canvas).scroll_by_amount(0, 400).perform()
    time.sleep(0.2)
    zoomed_out = pixels(browser)
    assert mesh_mask(zoomed_out).sum() < 0.8 * mesh_mask(orbited).sum()


def test_page_without_fields_shows_a_plain_mesh(browser, tmp_path):
    V, F = torus(2.0, 0.7, 24, 12)
    path = write_viewer(tmp_path / "plain.html", V, F)
    open_page(browser, path.as_uri())
    img = pixels(browser)
    mask = mesh_mask(img)
    assert mask.mean() > 0.1
    c = img[mask].astype(int)
    assert np.abs(c[:, 0] - c[:, 2]).max() < 30  # grey, no colour map
    assert browser.execute_script(
        "return getComputedStyle(document.getElementById('legend')).display;") == "none"


def test_click_reads_out_the_vertex_and_its_value(browser, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains

    from ddgkit.shapes import icosphere

    V, F = icosphere(1.0, 3)
    s = V[:, 0] + 2.0 * V[:, 1]
    path = write_viewer(tmp_path / "pick.html", V, F, {"s": s}, front="world")
    open_page(browser, path.as_uri())
    w, h = browser.execute_script(
        "var c = document.getElementById('view'); return [c.clientWidth, c.clientHeight];")
    hit = browser.execute_script(f"return window.ddgkitViewer.pick({w / 2}, {h / 2});")
    # the camera on +z looks at the sphere's pole (0, 0, 1): the picked vertex is the nearest
    v = hit["vertex"]
    assert np.linalg.norm(V[v] - [0, 0, 1]) < 0.2
    assert hit["value"] == pytest.approx(s[v], abs=np.ptp(s) / 16382 + 1e-6)
    # a real click off the centre picks the vertex under the pointer and shows it
    canvas = browser.find_element("id", "view")
    ActionChains(browser).move_to_element_with_offset(canvas, w // 8, 0).click().perform()
    text = browser.execute_script("return document.getElementById('readout').textContent;")
    assert text.startswith("vertex ") and "s = " in text
    shown = int(text.split()[1].rstrip(":"))
    assert V[shown, 0] > 0.1 and abs(V[shown, 1]) < 0.2  # right of the pole, on the equator side
    assert float(text.split("= ")[1]) == pytest.approx(s[shown], rel=1e-3, abs=1e-3)


def test_colour_limits_can_be_changed(browser, page):
    open_page(browser, page.as_uri())
    before = pixels(browser)
    assert browser.execute_script("return window.ddgkitViewer.setLimits(1.0, 1.2);") == [1.0, 1.2]
    after = pixels(browser)
    assert np.abs(before.astype(int) - after.astype(int)).max(axis=-1).mean() > 2
    assert browser.execute_script("return document.getElementById('hi').value;") == "1.2"
    lo, hi = browser.execute_script("return window.ddgkitViewer.setLimits(null);")
    assert (lo, hi) != (1.0, 1.2)


def test_markup_in_title_and_names_does_not_blank_the_viewer(browser, tmp_path):
    V, F = torus(2.0, 0.7, 24, 12)
    evil = "<!--<script>"
    path = write_viewer(tmp_path / "evil.html", V, F, {evil: V[:, 0]}, title=evil,
                        labels={evil: evil + " (m)"})
    open_page(browser, path.as_uri())  # the viewer starts: ready and no error
    assert browser.execute_script("return window.ddgkitViewer.fields;") == [evil]
    assert browser.execute_script("return document.title;") == evil
    assert mesh_mask(pixels(browser)).mean() > 0.05


def test_page_opens_on_the_front_view_of_spot(browser, tmp_path):
    from ddgkit.datasets import load_spot

    V, F = load_spot()
    path = write_viewer(tmp_path / "spot.html", V, F)
    open_page(browser, path.as_uri())
    yaw, pitch, zoom = browser.execute_script("return window.ddgkitViewer.view();")
    assert (yaw, pitch, zoom) == pytest.approx((-np.pi, 0.0, 1.0))


# -- point clouds, polygon edges and vector arrows (P6, V5) ------------------------------


def _sphere_cloud(n, seed=0):
    X = np.random.default_rng(seed).normal(size=(n, 3))
    return X / np.linalg.norm(X, axis=1, keepdims=True)


def test_a_point_cloud_is_drawn_as_splats_in_map_colours(browser, tmp_path):
    P = _sphere_cloud(20000)
    path = write_viewer(tmp_path / "cloud.html", P, np.zeros((0, 3), dtype=np.int64),
                        {"z": P[:, 2] + 2.0})
    open_page(browser, path.as_uri())
    assert browser.execute_script("return window.ddgkitViewer.kind;") == "points"
    img = pixels(browser)
    mask = mesh_mask(img)
    # the unit sphere at zoom 1 fills a disc of radius 1/1.08 of the half-height, about
    h, w = mask.shape
    r = 0.5 * min(h, w) / 1.08 * (3.4 / np.sqrt(3.4**2 - 1))  # perspective: the silhouette
    assert mask.sum() == pytest.approx(np.pi * r * r, rel=0.12)
    assert matches_map(img, mask, "heat") > 0.9
    # reading out a point: the one under the centre is near the pole facing the camera
    hit = browser.execute_script(
        "var c = document.getElementById('view');"
        "return window.ddgkitViewer.pick(c.clientWidth / 2, c.clientHeight / 2);")
    yaw, pitch = browser.execute_script("return window.ddgkitViewer.front;")
    assert (yaw, pitch) == (0.0, 0.0)  # "auto" is "world" for a cloud
    assert P[hit["vertex"], 2] > 0.97
    assert hit["value"] == pytest.approx(P[hit["vertex"], 2] + 2.0, abs=1e-3)


def test_a_far_splat_is_hidden_by_a_near_one(browser, tmp_path):
    # the near (z = 1) and far (z = -1) points on the camera axis, four more to frame them
    P = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0],
                  [0.0, -1.0, 0.0], [-1.0, 0.0, 0.0]])
    path = write_viewer(tmp_path / "two.html", P, np.zeros((0, 3), dtype=np.int64),
                        {"v": np.array([1.0, 0.0, 0.5, 0.5, 0.5, 0.5])}, point_radius=0.3,
                        limits=(0.0, 1.0), normals=np.tile([0.0, 0.0, 1.0], (6, 1)))
    open_page(browser, path.as_uri())
    img = pixels(browser)
    h, w = img.shape[:2]
    centre = img[h // 2 - 2 : h // 2 + 3, w // 2 - 2 : w // 2 + 3].reshape(-1, 3).astype(float)
    top = colormap_table("heat", 256)[-1] * 255  # v = 1, the near point, lit head-on
    lz = 1.0 / np.linalg.norm([-0.35, 0.45, 1.0])
    assert np.abs(centre.mean(axis=0) - top * (0.3 + 0.7 * lz)).max() < 8


def test_polygon_edges_are_drawn_as_lines(browser, tmp_path):
    import ddgkit as ddg
    from ddgkit.render.polygons import fan_triangles

    Q = ddg.quad_torus(24, 12)
    F, _ = fan_triangles(Q)
    path = write_viewer(tmp_path / "quads.html", Q.V, F, edges=Q.edges)
    open_page(browser, path.as_uri())
    assert browser.execute_script("return window.ddgkitViewer.counts.edges;") == Q.n_edges
    lined = pixels(browser)
    assert browser.execute_script("return window.ddgkitViewer.showEdges(false);") is False
    plain = pixels(browser)
    dark = lambda im: np.all(im < 60, axis=-1)  # noqa: E731
    assert (mesh_mask(lined) ^ mesh_mask(plain)).mean() < 0.01  # lines on the outline only
    assert dark(lined).sum() > dark(plain).sum() + 2000
    with pytest.raises(Exception, match="edges"):
        write_viewer(tmp_path / "bad.html", Q.V, F, edges=[[0, len(Q.V)]])


def test_tangent_vectors_are_drawn_as_arrows(browser, tmp_path):
    from ddgkit.render import tangent_arrows
    from ddgkit.shapes import icosphere

    V, F = icosphere(1.0, 3)
    X = np.cross(V, [0.0, 1.0, 0.0])  # rotation about y: tangent
    path = write_viewer(tmp_path / "arrows.html", V, F, vectors=X, front="world")
    open_page(browser, path.as_uri())
    k = tangent_arrows(V, F, X).shape[0]
    assert browser.execute_script("return window.ddgkitViewer.counts.arrows;") == k
    with_arrows = pixels(browser)
    browser.execute_script("window.ddgkitViewer.showVectors(false);")
    without = pixels(browser)
    near_black = lambda im: np.all(im < 40, axis=-1)  # noqa: E731
    extra = near_black(with_arrows) & ~near_black(without)
    assert extra.sum() > 300
    # the arrows run along x on the front (the field is z x-ish there): more horizontal runs
    ys, xs = np.nonzero(extra)
    assert np.ptp(xs) > 0.3 * with_arrows.shape[1] and np.ptp(ys) > 0.3 * with_arrows.shape[0]
    # a point cloud takes vectors too
    P = _sphere_cloud(3000)
    path = write_viewer(tmp_path / "cloud_arrows.html", P, np.zeros((0, 3), dtype=np.int64),
                        vectors=np.cross(P, [0.0, 1.0, 0.0]))
    open_page(browser, path.as_uri())
    assert browser.execute_script("return window.ddgkitViewer.counts.arrows;") > 100
