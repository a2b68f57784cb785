"""Tests for the smooth, heat and spectrum subcommands (ddgkit.commands)."""

from __future__ import annotations

import argparse

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.commands import heat as heat_cmd
from ddgkit.commands import smooth as smooth_cmd
from ddgkit.commands import spectrum as spectrum_cmd
from ddgkit.errors import DDGError, ParameterError
from ddgkit.heat import delta_function, heat_diffusion
from ddgkit.smoothing import implicit_smoothing
from ddgkit.spectral import laplacian_eigenpairs


def parser():
    p = argparse.ArgumentParser(prog="ddgkit")
    sub = p.add_subparsers(dest="command")
    for mod in (smooth_cmd, heat_cmd, spectrum_cmd):
        mod.register(sub)
    return p


def call(argv):
    args = parser().parse_args(argv)
    return args.func(args)


@pytest.fixture
def sphere_file(tmp_path):
    V, F = ddg.icosphere(radius=1.0, subdivisions=2)
    V = V + 0.01 * np.random.default_rng(0).normal(size=V.shape)
    path = tmp_path / "sphere.obj"
    ddg.write_mesh(str(path), V, F)
    V, F = ddg.read_mesh(str(path))  # what the command will see (text rounding)
    return path, V, F


# -- smooth -------------------------------------------------------------------------------


def test_smooth_implicit_matches_the_library(sphere_file, tmp_path, capsys):
    path, V, F = sphere_file
    out = tmp_path / "out.obj"
    assert (
        call(
            [
                "smooth",
                str(path),
                "--method",
                "implicit",
                "--dt",
                "0.01",
                "--steps",
                "3",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    line = capsys.readouterr().out.strip()
    assert "smooth implicit" in line and "162 vertices" in line and str(out) in line
    U, F2 = ddg.read_mesh(str(out))
    np.testing.assert_array_equal(F2, F)
    np.testing.assert_allclose(U, implicit_smoothing(V, F, dt=0.01, steps=3), atol=1e-9)


@pytest.mark.parametrize("method", smooth_cmd.METHODS)
def test_every_smooth_method_runs_with_defaults(method, sphere_file, tmp_path, capsys):
    path, V, F = sphere_file
    out = tmp_path / f"{method}.off"
    assert call(["smooth", str(path), "--method", method, "-o", str(out)]) == 0
    assert f"smooth {method}" in capsys.readouterr().out
    U, _ = ddg.read_mesh(str(out))
    assert U.shape == V.shape and np.isfinite(U).all()
    assert 0 < np.abs(U - V).max() < 0.5


def test_smooth_bad_arguments(sphere_file):
    path, *_ = sphere_file
    with pytest.raises(ParameterError, match="`dt`"):
        call(["smooth", str(path), "--dt", "-1"])
    with pytest.raises(ParameterError, match="`steps`"):
        call(["smooth", str(path), "--steps", "0"])
    with pytest.raises(ParameterError, match="`dt`.*stability"):
        call(["smooth", str(path), "--method", "explicit", "--dt", "10"])
    with pytest.raises(SystemExit):
        call(["smooth", str(path), "--method", "gauss"])


# -- heat ---------------------------------------------------------------------------------------


def test_heat_writes_final_values_and_series(sphere_file, tmp_path, capsys):
    path, V, F = sphere_file
    out = tmp_path / "u.npy"
    assert (
        call(["heat", str(path), "--source", "4", "--time", "0.2", "--steps", "4", "-o", str(out)])
        == 0
    )
    line = capsys.readouterr().out
    assert "total heat 1 -> 1" in line
    ref = heat_diffusion(V, F, delta_function(V, F, 4), t=0.2, steps=4)
    np.testing.assert_allclose(np.load(out), ref[-1], rtol=1e-12)
    csv = tmp_path / "series.csv"
    assert (
        call(
            [
                "heat",
                str(path),
                "--source",
                "4",
                "--time",
                "0.2",
                "--steps",
                "4",
                "--series",
                "-o",
                str(csv),
            ]
        )
        == 0
    )
    np.testing.assert_allclose(np.loadtxt(csv, delimiter=","), ref, rtol=1e-12)


def test_heat_spectral_and_other_initial_functions(sphere_file, tmp_path):
    path, V, F = sphere_file
    a = tmp_path / "a.txt"
    b = tmp_path / "b.txt"
    assert (
        call(
            ["heat", str(path), "--time", "0.5", "--method", "spectral", "-k", "162", "-o", str(a)]
        )
        == 0
    )
    assert call(["heat", str(path), "--time", "0.5", "--steps", "200", "-o", str(b)]) == 0
    np.testing.assert_allclose(np.loadtxt(a), np.loadtxt(b), rtol=0.02)
    for init in ("indicator", "random"):
        assert call(["heat", str(path), "--initial", init, "--source", "1"]) == 0


def test_heat_bad_arguments(sphere_file, tmp_path):
    path, *_ = sphere_file
    with pytest.raises(ParameterError, match="^--source 999: the mesh has 162 vertices") as info:
        call(["heat", str(path), "--source", "999"])
    assert info.value.vertex == 999
    with pytest.raises(ParameterError, match="^--time -1.0: must be positive"):
        call(["heat", str(path), "--time", "-1"])
    with pytest.raises(ParameterError, match="^--steps 0: must be at least 1"):
        call(["heat", str(path), "--steps", "0"])
    with pytest.raises(ParameterError, match="^-o/--output .*u.obj: must end in .npy, .csv"):
        call(["heat", str(path), "-o", str(tmp_path / "u.obj")])


# -- spectrum ------------------------------------------------------------


def test_spectrum_npz_and_values(sphere_file, tmp_path, capsys):
    path, V, F = sphere_file
    out = tmp_path / "eig.npz"
    assert call(["spectrum", str(path), "-k", "6", "-o", str(out)]) == 0
    assert "6 eigenvalues" in capsys.readouterr().out
    data = np.load(out)
    ref = laplacian_eigenpairs(V, F, 6)
    np.testing.assert_allclose(data["values"], ref.values, rtol=1e-9, atol=1e-12)
    assert data["vectors"].shape == (len(V), 6)
    csv = tmp_path / "eig.csv"
    assert call(["spectrum", str(path), "-k", "4", "--mass", "consistent", "-o", str(csv)]) == 0
    assert np.loadtxt(csv).shape == (4,)


def test_spectrum_bad_arguments(sphere_file, tmp_path):
    path, *_ = sphere_file
    with pytest.raises(ParameterError, match="`k`.*larger than"):
        call(["spectrum", str(path), "-k", "1000"])
    with pytest.raises(ParameterError, match="`k`"):
        call(["spectrum", str(path), "-k", "0"])
    with pytest.raises(ParameterError, match="^-o/--output .*x.png: must end in .npz"):
        call(["spectrum", str(path), "-o", str(tmp_path / "x.png")])


def test_missing_file_is_a_clean_error(tmp_path):
    with pytest.raises((DDGError, OSError)):
        call(["spectrum", str(tmp_path / "nope.obj")])


def test_denoise_cli_defaults_are_the_measured_ones(sphere_file, capsys):
    # the CLI uses lambda = 8 x the paper's and sigma_s = 0.1 mean edge length
    from ddgkit.denoise import _paper_lambda, bilateral_denoise, l0_denoise

    path, V, F = sphere_file
    assert call(["smooth", str(path), "--method", "l0"]) == 0
    lam = 8.0 * _paper_lambda(V, F)
    assert f"lambda {lam:.4g}" in capsys.readouterr().out
    assert call(["smooth", str(path), "--method", "l0", "--lam-scale", "1"]) == 0
    _, sched = l0_denoise(V, F, return_schedule=True)
    assert f"lambda {sched.lam:.4g}" in capsys.readouterr().out
    with pytest.raises(ParameterError, match="lam-scale"):
        call(["smooth", str(path), "--method", "l0", "--lam-scale", "0"])
    lbar = smooth_cmd._mean_edge(ddg.Mesh(V, F))
    assert call(["smooth", str(path), "--method", "bilateral"]) == 0
    assert f"sigma_s {0.1 * lbar:.4g}" in capsys.readouterr().out
    assert call(["smooth", str(path), "--method", "bilateral", "--adaptive-sigma-s"]) == 0
    assert "sigma_s adaptive" in capsys.readouterr().out
    out = path.parent / "b.obj"
    assert call(["smooth", str(path), "--method", "bilateral", "-o", str(out)]) == 0
    U, _ = ddg.read_mesh(str(out))
    np.testing.assert_allclose(U, bilateral_denoise(V, F, sigma_s=0.1 * lbar), atol=1e-9)
