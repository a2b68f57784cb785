"""Tests for ``ddgkit curvature``."""

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.cli import main
from ddgkit.io import write_mesh
from ddgkit.render import read_png


@pytest.fixture
def sphere_file(tmp_path):
    path = tmp_path / "s.off"
    write_mesh(path, *ddg.icosphere(radius=2.0, subdivisions=3))
    return path


@pytest.mark.parametrize("kind, exact", [("mean", 0.5), ("gaussian", 0.25), ("k1", 0.5),
                                         ("k2", 0.5)])
def test_sphere_values_written_and_right(sphere_file, tmp_path, capsys, kind, exact):
    out = tmp_path / f"{kind}.npy"
    assert main(["curvature", str(sphere_file), "--kind", kind, "-o", str(out)]) == 0
    u = np.load(out)
    assert u.shape == (642,)
    np.testing.assert_allclose(u, exact, rtol=2e-2)
    assert "median" in capsys.readouterr().out


def test_csv_and_plot_on_the_default_mesh(tmp_path):
    out, png = tmp_path / "K.csv", tmp_path / "K.png"
    assert main(["curvature", "--kind", "angle_defect", "-o", str(out), "--plot", str(png)]) == 0
    K = np.loadtxt(out)
    assert K.shape == (2930,)
    assert K.sum() == pytest.approx(4 * np.pi, abs=1e-9)  # Gauss-Bonnet on spot
    img = read_png(png)
    assert img.shape[:2] == (360, 900)
    assert len(np.unique(img.reshape(-1, img.shape[2]), axis=0)) > 50


def test_bad_output_suffix_and_bad_file(tmp_path, capsys):
    assert main(["curvature", "-o", str(tmp_path / "x.json")]) == 1
    assert "--out" in capsys.readouterr().err
    (tmp_path / "bad.obj").write_text("f 1 2 3\n")
    assert main(["curvature", str(tmp_path / "bad.obj")]) == 1
    assert "bad.obj:1" in capsys.readouterr().err


@pytest.mark.parametrize("method", ["jet", "normal_cycle"])
@pytest.mark.parametrize("kind, exact", [("mean", 0.5), ("gaussian", 0.25), ("k1", 0.5),
                                         ("k2", 0.5)])
def test_method_flag(sphere_file, tmp_path, capsys, method, kind, exact):
    out = tmp_path / f"{kind}.npy"
    assert main(["curvature", str(sphere_file), "--kind", kind, "--method", method,
                 "-o", str(out)]) == 0
    u = np.load(out)
    V, F = ddg.icosphere(radius=2.0, subdivisions=3)
    fit = ddg.jet_curvatures if method == "jet" else ddg.normal_cycle_curvatures
    c = fit(V, F)
    ref = {"mean": c.mean, "gaussian": c.gaussian, "k1": c.k1, "k2": c.k2}[kind]
    np.testing.assert_allclose(u, ref, rtol=1e-12)
    np.testing.assert_allclose(u, exact, rtol=6e-2)
    assert method in capsys.readouterr().out


def test_method_flag_refuses_integrated_fields_and_unknown_methods(sphere_file, capsys):
    assert main(["curvature", str(sphere_file), "--kind", "angle_defect", "--method",
                 "jet"]) == 1
    assert "integrated" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["curvature", str(sphere_file), "--method", "quadric"])
