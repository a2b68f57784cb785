"""``ddgkit transport``, ``ddgkit logmap`` and ``ddgkit trace`` (issue 26, V5)."""

import json

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.cli import main
from ddgkit.render import read_png


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def sphere(tmp_path_factory):
    d = tmp_path_factory.mktemp("tangent_cli")
    V, F = ddg.icosphere(1.0, 3)
    ddg.write_mesh(d / "s.obj", V, F)
    return d, *ddg.read_mesh(d / "s.obj")


def test_transport_writes_the_library_vectors(sphere, capsys):
    d, V, F = sphere
    code, out, err = run(capsys, "transport", d / "s.obj", "--source", "5", "--angle", "0.7",
                         "--magnitude", "2", "-o", d / "t.npy", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert (doc["source"], doc["reached"], doc["magnitude"]) == (5, len(V), 2.0)
    X = np.load(d / "t.npy")
    ref = ddg.VectorHeatSolver(V, F).transport(5, np.array([2 * np.exp(0.7j)]))
    B = ddg.vertex_tangent_bases(V, F)
    np.testing.assert_allclose(X, ref.real[:, None] * B.e1 + ref.imag[:, None] * B.e2,
                               atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(X, axis=1), 2.0, rtol=1e-12)
    np.testing.assert_allclose(np.einsum("ij,ij->i", X, V), 0.0, atol=0.05)  # tangent
    # at the source: the given vector
    np.testing.assert_allclose(X[5], 2 * (np.cos(0.7) * B.e1[5] + np.sin(0.7) * B.e2[5]),
                               atol=1e-9)
    code, _, _ = run(capsys, "transport", d / "s.obj", "--source", "5", "--angle", "0.7",
                     "--magnitude", "2", "-o", d / "t.csv", "--quiet")
    np.testing.assert_allclose(np.loadtxt(d / "t.csv", delimiter=","), X, rtol=1e-15)


def test_logmap_writes_the_library_coordinates(sphere, capsys):
    d, V, F = sphere
    code, out, err = run(capsys, "logmap", d / "s.obj", "--source", "0", "-o", d / "l.csv")
    assert code == 0, err
    assert "largest radius" in out
    U = np.loadtxt(d / "l.csv", delimiter=",")
    z = ddg.VectorHeatSolver(V, F).log_map(0)
    np.testing.assert_allclose(U, np.c_[z.real, z.imag], rtol=1e-14, atol=1e-15)
    # the radius is the great-circle distance from the source (0.015 measured within 2)
    g = np.arccos(np.clip(V @ V[0], -1, 1))
    near = g < 2.0
    assert np.abs(np.hypot(*U.T) - g)[near].max() < 0.02


def test_trace_writes_the_path(sphere, capsys):
    d, V, F = sphere
    code, out, err = run(capsys, "trace", d / "s.obj", "--source", "0", "--angle", "0.4",
                         "--length", "1.5", "-o", d / "p.npy", "--json")
    assert code == 0, err
    doc = json.loads(out)
    P = np.load(d / "p.npy")
    ref = ddg.trace_geodesic(V, F, 0, 1.5 * np.exp(0.4j))
    np.testing.assert_allclose(P, ref.points, atol=1e-14)
    np.testing.assert_allclose(doc["end_point"], ref.end_point, atol=1e-14)
    assert doc["n_points"] == len(P) and doc["hit_boundary"] is False
    assert doc["length_walked"] == pytest.approx(1.5)
    # a geodesic of the unit sphere: the end point is 1.5 rad from the start (great circle)
    assert np.arccos(ref.end_point @ V[0] / np.linalg.norm(ref.end_point)) == pytest.approx(
        1.5, abs=0.02)


def test_trace_stops_at_a_boundary(tmp_path, capsys):
    ddg.write_mesh(tmp_path / "g.obj", *ddg.grid(11, 11))
    code, out, _ = run(capsys, "trace", tmp_path / "g.obj", "--source", "60", "--length", "5",
                       "--json")
    doc = json.loads(out)
    assert doc["hit_boundary"] is True and doc["length_walked"] < 5
    # the walk ends on the square's boundary, at the straight-line distance from the centre
    end = np.array(doc["end_point"])
    assert min(end[0], end[1], 1 - end[0], 1 - end[1]) == pytest.approx(0.0, abs=1e-12)
    assert doc["length_walked"] == pytest.approx(np.hypot(end[0] - 0.5, end[1] - 0.5))


@pytest.mark.parametrize("argv", [
    ["transport", "--plot", "{d}/x.png"],
    ["logmap", "--plot", "{d}/x.png"],
    ["logmap", "--plot", "{d}/x.png", "--texture", "polar"],
    ["trace", "--plot", "{d}/x.png"],
])
def test_pictures(argv, sphere, capsys):
    d = sphere[0]
    argv = [a.format(d=d) for a in argv]
    code, out, err = run(capsys, argv[0], d / "s.obj", *argv[1:])
    assert code == 0, err
    img = read_png(d / "x.png")
    assert img.shape[:2] == (360, 900)
    px = img[..., :3].reshape(-1, 3)
    if argv[0] == "transport":
        assert np.count_nonzero(np.all(px < 20, axis=1)) > 2000  # dark arrows
    elif argv[0] == "trace":
        assert np.count_nonzero(np.all(px == [217, 26, 26], axis=1)) > 100  # the red path
    elif "polar" in argv:
        assert len(np.unique(px, axis=0)) > 200
    else:  # the two checker colours, shaded
        orange = (px[:, 0] > px[:, 2] + 80)
        grey = (np.abs(px[:, 0].astype(int) - px[:, 2]) < 10) & (px[:, 0] < 250)
        assert orange.sum() > 5000 and grey.sum() > 5000
