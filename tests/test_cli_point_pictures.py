"""Pictures of point files and polygon meshes from the command line (P6)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.cli import main
from ddgkit.io import write_points
from ddgkit.render import read_png, render_points
from ddgkit.render.polygons import render_polygon_mesh
from ddgkit.render.viewer import _unpack


def fibonacci_sphere(n):
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    phi = np.pi * (1.0 + 5.0**0.5) * i
    r = np.sqrt(1.0 - z * z)
    return np.c_[r * np.cos(phi), r * np.sin(phi), z]


@pytest.fixture(scope="module")
def cloud(tmp_path_factory):
    d = tmp_path_factory.mktemp("cloud")
    P = fibonacci_sphere(1200)
    write_points(d / "s.xyz", P)
    np.save(d / "z.npy", P[:, 2])
    return d, P


@pytest.fixture(scope="module")
def quads(tmp_path_factory):
    d = tmp_path_factory.mktemp("quads")
    Q = ddg.quad_torus(16, 8)
    ddg.write_mesh(str(d / "t.obj"), Q)
    return d, Q


def _page_data(path):
    text = path.read_text()
    start = text.index('id="ddgkit-data">') + len('id="ddgkit-data">')
    return json.loads(text[start : text.index("</script>", start)])


def test_render_a_point_file_with_values(cloud, tmp_path, capsys):
    d, P = cloud
    out = tmp_path / "p.png"
    assert main(["render", str(d / "s.xyz"), "-o", str(out), "--values", str(d / "z.npy"),
                 "--width", "200", "--height", "150", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["n_points"] == 1200 and rep["per"] == "point"
    want = render_points(P, P[:, 2], width=200, height=150, label="z")
    assert np.array_equal(read_png(out), want)


def test_render_a_point_file_refuses_mesh_only_options(cloud, tmp_path, capsys):
    d, _ = cloud
    for extra in (["--field", "k1"], ["--isolines", "3"], ["--wireframe"]):
        assert main(["render", str(d / "s.xyz"), "-o", str(tmp_path / "x.png"), *extra]) == 1
        assert "not available for a point cloud" in capsys.readouterr().err
    assert main(["render", str(d / "s.xyz"), "-o", str(tmp_path / "x.png"), "--values",
                 str(d / "z.npy")[:-4] + "_missing.npy"]) == 1
    capsys.readouterr()


def test_render_polygons_draws_their_edges(quads, tmp_path, capsys):
    d, Q = quads
    out = tmp_path / "q.png"
    assert main(["render", str(d / "t.obj"), "--polygons", "-o", str(out), "--width", "200",
                 "--height", "150", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert (rep["n_polygons"], rep["n_edges"]) == (Q.n_faces, Q.n_edges)
    assert np.array_equal(read_png(out), render_polygon_mesh(Q, width=200, height=150))
    # per-face values (a torus has as many quads as vertices), a field on the fan triangles
    np.save(tmp_path / "f.npy", np.arange(Q.n_faces, dtype=float))
    assert main(["render", str(d / "t.obj"), "--polygons", "-o", str(out), "--values",
                 str(tmp_path / "f.npy"), "--per", "face", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["per"] == "face"
    assert main(["render", str(d / "t.obj"), "--polygons", "-o", str(out), "--field",
                 "mean_curvature"]) == 0
    capsys.readouterr()
    # without the flag a quad mesh needs --triangulate, as before
    assert main(["render", str(d / "t.obj"), "-o", str(out)]) == 1
    assert "--triangulate" in capsys.readouterr().err


@pytest.mark.parametrize("command", [["geodesic", "--source", "3"], ["spectrum", "-k", "3"],
                                     ["smooth"]])
def test_plot_of_point_cloud_commands(cloud, tmp_path, command, capsys):
    d, P = cloud
    png = tmp_path / "plot.png"
    assert main([command[0], str(d / "s.xyz"), *command[1:], "--plot", str(png),
                 "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["plot"] == str(png)
    img = read_png(png)
    assert img.shape[:2] == (360, 900)
    assert np.mean(np.any(img[:, :600] != 255, axis=-1)) > 0.2  # the three views drawn


def test_view_of_a_point_file_and_of_polygons(cloud, quads, tmp_path, capsys):
    d, P = cloud
    out = tmp_path / "c.html"
    np.save(tmp_path / "vec.npy", np.cross(P, [0.0, 0.0, 1.0]))
    assert main(["view", str(d / "s.xyz"), "-o", str(out), "--values",
                 f"z={d / 'z.npy'}", "--vectors", str(tmp_path / "vec.npy"), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["kind"] == "points" and rep["fields"] == ["z"]
    data = _page_data(out)
    assert data["cloud"] is True and data["m"] == 0 and data["n_arrows"] > 0
    assert main(["view", str(d / "s.xyz"), "-o", str(out), "--field", "k1"]) == 1
    assert "need faces" in capsys.readouterr().err
    dq, Q = quads
    out = tmp_path / "q.html"
    assert main(["view", str(dq / "t.obj"), "--polygons", "-o", str(out), "--field",
                 "mean_curvature", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["kind"] == "polygons" and rep["n_edges"] == Q.n_edges
    data = _page_data(out)
    a, b = (_unpack(e) for e in data["edges"])
    got = np.sort(np.stack([a, a + b], axis=1), axis=1)
    assert np.array_equal(np.unique(got, axis=0), np.unique(Q.edges, axis=0))
    assert main(["view", str(dq / "t.obj"), "--polygons", "-o", str(out), "--vectors",
                 str(tmp_path / "vec.npy")]) == 1
    assert "must be an" in capsys.readouterr().err
