"""Tests for ddgkit.report and ``ddgkit report`` (the main job)."""

import json

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.errors import DDGError, ParameterError
from ddgkit.io import write_mesh
from ddgkit.render import read_png
from ddgkit.report import make_report


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    V, F = ddg.icosphere(radius=2.0, subdivisions=3)
    return make_report(V, F, out, name="sphere r=2", n_eigen=3, width=300, height=120)


def test_writes_every_picture_and_page(report):
    names = {p.name for p in report.files}
    for f in ("gaussian_curvature", "mean_curvature", "k1", "k2", "eigenfunction_1",
              "eigenfunction_3", "heat_t1", "heat_t100", "distance_heat", "distance_fmm",
              "distance_dijkstra", "distance_exact"):
        assert f"{f}.png" in names
    assert {"viewer.html", "report.html", "summary.json"} <= names
    for p in report.files:
        assert p.exists() and p.stat().st_size > 0


def test_pictures_are_not_blank(report):
    img = read_png(report.out_dir / "distance_heat.png")
    assert img.shape[:2] == (120, 300)
    rgb = img[..., :3].reshape(-1, 3).astype(int)
    background = np.all(rgb == 255, axis=1)
    assert 0.1 < 1 - background.mean() < 0.95  # the mesh covers part of the picture
    assert len(np.unique(rgb[~background], axis=0)) > 50  # a colour ramp, not a flat fill


def test_numbers_in_the_report_are_right(report):
    s = json.loads((report.out_dir / "summary.json").read_text())
    assert s["summary"]["euler_characteristic"] == 2
    assert abs(s["summary"]["gauss_bonnet_error"]) < 1e-10
    assert s["summary"]["area"] == pytest.approx(16 * np.pi, rel=0.01)
    # eigenvalues of a sphere of radius 2: l(l+1)/4
    np.testing.assert_allclose(s["eigenvalues"][1:4], 0.5, rtol=0.01)
    # the farthest point is half a great circle away, pi r; the inscribed polyhedron is
    # smaller than the sphere, so its distances fall short (one-sided bound)
    assert 0.95 * 2 * np.pi < s["distances"]["max distance (fmm)"] < 2 * np.pi
    # each approximation against the exact polyhedral distance of the same mesh
    err = {k.split()[0]: v for k, v in s["distances"].items() if "vs exact" in k}
    assert set(err) == {"heat", "fmm", "dijkstra"}
    assert err["fmm"] < 0.02 and err["heat"] < 0.05 and err["dijkstra"] > err["fmm"]
    page = (report.out_dir / "report.html").read_text()
    assert 'src="distance_exact.png"' in page and "dijkstra vs exact" in page
    assert "Gauss-Bonnet" in page and 'src="mean_curvature.png"' in page
    assert "viewer.html" in page


def test_bad_source(tmp_path):
    V, F = ddg.icosphere(subdivisions=1)
    with pytest.raises(ParameterError, match="source"):
        make_report(V, F, tmp_path, source=len(V))
    V2 = np.vstack([V, [[9.0, 9, 9]]])
    with pytest.raises(DDGError, match="vertex 42 is not used"):
        make_report(V2, F, tmp_path, source=42)


def test_cli_report_on_a_file(tmp_path, capsys, monkeypatch):
    import sys

    from ddgkit.cli import main

    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)  # progress is for terminals
    write_mesh(tmp_path / "t.off", *ddg.torus(n_major=24, n_minor=12))
    assert main(["report", str(tmp_path / "t.off"), "-o", str(tmp_path / "r"),
                 "--eigen", "2"]) == 0
    out = capsys.readouterr()
    assert "chi = 0, genus = 1" in out.out
    assert "eigenfunctions" in out.err  # progress on stderr (a terminal)
    assert (tmp_path / "r" / "report.html").exists()


def test_cli_report_bad_file_exits_1(tmp_path, capsys):
    from ddgkit.cli import main

    (tmp_path / "bad.obj").write_text("v 0 0 0\nf 1 2 3\n")
    assert main(["report", str(tmp_path / "bad.obj"), "-o", str(tmp_path / "r")]) == 1
    assert "bad.obj:2" in capsys.readouterr().err


def _viewer_data(out):
    import re

    page = (out / "viewer.html").read_text()
    return json.loads(re.search(r'id="ddgkit-data">(.*?)</script>', page, re.S).group(1))


def test_header_sections_captions_and_links(report):
    import importlib.metadata

    page = (report.out_dir / "report.html").read_text()
    assert importlib.metadata.version("ddgkit") in page and " UTC" in page
    assert "input file" in page and "sphere r=2" in page
    for section in ("Curvature", "Laplace-Beltrami eigenfunctions", "Heat diffusion",
                    "Geodesic distance", "Smoothing", "Timings"):
        assert f"<h2>{section}</h2>" in page
    # heat parameters sit under heat, not under distance
    heat = page.index("<h2>Heat diffusion</h2>")
    dist = page.index("<h2>Geodesic distance</h2>")
    assert heat < page.index("backward Euler (A + dt W) u") < dist
    assert "k1: k1 (1/length)" not in page and "larger principal curvature k1" in page
    assert 'href="viewer.html#field=mean_curvature"' in page
    assert 'src="displacement.png"' in page and "implicit" in page
    names = {f["name"] for f in _viewer_data(report.out_dir)["fields"]}
    assert {"mean_curvature", "heat_t1", "distance_fmm"} <= names  # every link has a field


def test_pictures_and_viewer_share_the_colour_limits(report):
    import re

    page = (report.out_dir / "report.html").read_text()
    fields = {f["name"]: f for f in _viewer_data(report.out_dir)["fields"]}
    for key in ("mean_curvature", "distance_heat", "heat_t10", "eigenfunction_1"):
        fig = page[page.index(f'<figure id="{key}"'):]
        lo, hi = (float(x) for x in re.search(r"colour limits (\S+) to (\S+?)[ ;(]",
                                               fig).groups())
        assert (fields[key]["lo"], fields[key]["hi"]) == pytest.approx((lo, hi), rel=1e-3)


def test_unreachable_vertices_are_not_distance_zero(tmp_path):
    V1, F1 = ddg.icosphere(1.0, 2)
    V2, F2 = ddg.icosphere(0.5, 1)
    V = np.vstack([V1, V2 + [3.0, 0, 0]])
    F = np.vstack([F1, F2 + len(V1)])
    r = make_report(V, F, tmp_path, n_eigen=2, width=300, height=150)
    s = json.loads((r.out_dir / "summary.json").read_text())
    assert s["distances"]["unreachable vertices"] == len(V2)
    f = {f["name"]: f for f in _viewer_data(r.out_dir)["fields"]}["distance_fmm"]
    assert f["scale"]["n_unreachable"] == len(V2)
    img = read_png(r.out_dir / "distance_fmm.png")[:, :200, :3].astype(int)  # views, no bar
    neutral = (np.ptp(img, axis=-1) <= 2) & (img[..., 0] > 40) & (img[..., 0] < 150)
    assert neutral.sum() > 200  # the second piece, in the unreachable grey


def test_tangent_vectors_section(report):
    # the log map as a checkerboard, the transported field as arrows, the angle in the viewer
    page = (report.out_dir / "report.html").read_text()
    sec = page[page.index("<h2>Tangent vectors</h2>"):page.index("<h2>Smoothing</h2>")]
    assert "vector heat method" in sec and "t = h^2 = " in sec and "from vertex 0" in sec
    assert 'src="log_map.png"' in sec and 'src="transport.png"' in sec
    # the sphere of radius 2: geodesic distances up to 2 pi, the log map collapsing near the
    # antipode (the cut locus, where every direction arrives): 4.74 measured
    r = float(sec.split("up to ")[1].split(";")[0])
    assert 0.7 * 2 * np.pi < r <= 2 * np.pi
    img = read_png(report.out_dir / "log_map.png")[..., :3].reshape(-1, 3).astype(int)
    orange = img[:, 0] > img[:, 2] + 60
    grey = (np.abs(img[:, 0] - img[:, 2]) < 8) & (img[:, 0] < 250) & (img[:, 0] > 60)
    assert orange.sum() > 500 and grey.sum() > 500
    arrows = read_png(report.out_dir / "transport.png")[..., :3]
    assert np.count_nonzero(np.all(arrows < 20, axis=-1)) > 300  # the dark arrows
    fields = {f["name"]: f for f in _viewer_data(report.out_dir)["fields"]}
    assert (fields["log_map_angle"]["lo"], fields["log_map_angle"]["hi"]) == pytest.approx(
        (-np.pi, np.pi))


def test_tangent_vectors_are_skipped_on_a_non_orientable_mesh(tmp_path):
    n = 24
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    V = [[(1 + s * np.cos(a / 2)) * np.cos(a), (1 + s * np.cos(a / 2)) * np.sin(a),
          s * np.sin(a / 2)] for s in (-0.3, 0.3) for a in t]
    F = []
    for i in range(n):
        j = (i + 1) % n
        F += [[i, j if j else n, n + i], [j if j else n, n + j if j else 0, n + i]]
    r = make_report(np.array(V), np.array(F), tmp_path, n_eigen=1, width=240, height=120)
    page = (tmp_path / "report.html").read_text()
    assert "Tangent vectors: not computed for this mesh" in page
    assert "log_map.png" not in {p.name for p in r.files}
