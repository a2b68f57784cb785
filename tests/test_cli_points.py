"""``ddgkit geodesic`` and ``ddgkit spectrum`` on point-cloud files (SCOPE P3)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.cli import main
from ddgkit.geodesics import PointCloudHeatSolver
from ddgkit.io import write_points
from ddgkit.spectral import point_cloud_eigenpairs


def fibonacci_sphere(n):
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    phi = np.pi * (1.0 + 5.0**0.5) * i
    r = np.sqrt(1.0 - z * z)
    return np.c_[r * np.cos(phi), r * np.sin(phi), z]


@pytest.fixture(scope="module")
def points():
    return fibonacci_sphere(1500)


@pytest.mark.parametrize("name", ["s.xyz", "s.txt", "s.npy", "s.ply"])
def test_geodesic_reads_point_files(tmp_path, points, name, capsys):
    path = tmp_path / name
    write_points(path, points, points)  # with normals (ignored)
    out = tmp_path / "d.npy"
    assert main(["geodesic", str(path), "--source", "4", "--neighbors", "20", "-o",
                 str(out)]) == 0
    d = np.load(out)
    expect = PointCloudHeatSolver(points, n_neighbors=20).distance(4)
    np.testing.assert_array_equal(d, expect)
    assert "1500 points; method heat (20 neighbours)" in capsys.readouterr().out


def test_spectrum_reads_point_files(tmp_path, points, capsys):
    path = tmp_path / "s.xyz"
    write_points(path, points)
    assert main(["spectrum", str(path), "-k", "4", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["n_points"] == 1500
    np.testing.assert_allclose(rep["eigenvalues"], point_cloud_eigenpairs(points, 4).values,
                               rtol=1e-9, atol=1e-12)


def test_point_cloud_errors(tmp_path, points, capsys):
    path = tmp_path / "s.npy"
    np.save(path, points)
    assert main(["geodesic", str(path), "--method", "fmm"]) == 1
    assert "use --method heat" in capsys.readouterr().err
    assert main(["geodesic", str(path), "--source", "1500"]) == 1
    assert "1500 points, numbered 0 to 1499" in capsys.readouterr().err
    assert main(["geodesic", str(path), "--plot", str(tmp_path / "a.txt")]) == 1
    assert "must end in .png" in capsys.readouterr().err
    Q = points.copy()
    Q[7] = Q[1]
    np.save(path, Q)
    assert main(["geodesic", str(path)]) == 1
    assert "point 7 equals point 1" in capsys.readouterr().err


def test_a_ply_mesh_is_still_a_mesh(tmp_path, capsys):
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    path = tmp_path / "m.ply"
    ddg.write_mesh(str(path), V, F)
    assert main(["geodesic", str(path), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["n_faces"] == len(F)


@pytest.mark.parametrize("out_name", ["o.ply", "o.xyz", "o.npy"])
def test_smooth_reads_and_writes_point_files(tmp_path, points, out_name, capsys):
    path = tmp_path / "s.xyz"
    write_points(path, points)
    out = tmp_path / out_name
    assert main(["smooth", str(path), "--neighbors", "20", "--steps", "2", "--dt", "0.01",
                 "-o", str(out), "--json"]) == 0
    U = ddg.io.read_points(out)[0]
    expect = ddg.point_cloud_smoothing(points, dt=0.01, steps=2, n_neighbors=20)
    np.testing.assert_allclose(U, expect, rtol=0, atol=1e-15 if out_name != "o.ply" else 0)
    # the unit sphere shrinks by 1 / (1 + 2 dt) per step (x, y, z are l = 1 modes)
    np.testing.assert_allclose(np.linalg.norm(U, axis=1), 1 / 1.02**2, rtol=3e-3)
    rec = json.loads(capsys.readouterr().out)
    assert rec["n_points"] == 1500 and rec["method"] == "implicit"
    assert rec["point_spacing"] == pytest.approx(np.sqrt(4 * np.pi / 1500), rel=0.1)


def test_smooth_on_points_refuses_mesh_only_options(tmp_path, points, capsys):
    path = tmp_path / "s.npy"
    np.save(path, points)
    assert main(["smooth", str(path), "--method", "bilateral"]) == 1
    assert "only --method implicit" in capsys.readouterr().err
    assert main(["smooth", str(path), "-o", str(tmp_path / "x.obj")]) == 1
    assert "must end in .ply, .xyz or .npy" in capsys.readouterr().err
