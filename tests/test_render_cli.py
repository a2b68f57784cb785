"""Tests for the ``ddgkit render`` subcommand (ddgkit.commands.render)."""

import argparse

import numpy as np
import pytest

import ddgkit
from ddgkit.commands import render
from ddgkit.commands.view import load_mesh
from ddgkit.errors import ParameterError
from ddgkit.render.png import read_png


def run(*argv):
    parser = argparse.ArgumentParser(prog="ddgkit")
    render.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(list(argv))
    return args.func(args)


def test_plain_render_has_the_requested_size(tmp_path, capsys):
    out = tmp_path / "spot.png"
    assert run("render", "spot", "-o", str(out), "--width", "160", "--height", "120") == 0
    assert f"wrote {out}" in capsys.readouterr().out
    img = read_png(out)
    assert img.shape == (120, 160, 3)
    assert (img != 255).any() and (img[0, 0] == 255).all()


def test_per_vertex_and_per_face_values_are_detected_by_length(tmp_path):
    V, F = load_mesh("spot")
    np.save(tmp_path / "vx.npy", V[:, 0])  # placeholder data for the test
    np.save(tmp_path / "fz.npy", V[F].mean(axis=1)[:, 2])
    common = ["--width", "240", "--height", "120", "--views", "front", "side"]
    run("render", "spot", "-o", str(tmp_path / "v.png"), "--values", str(tmp_path / "vx.npy"),
        *common)
    run("render", "spot", "-o", str(tmp_path / "f.png"), "--values", str(tmp_path / "fz.npy"),
        "--isolines", "5", "--cmap", "magma", *common)
    a, b = read_png(tmp_path / "v.png"), read_png(tmp_path / "f.png")
    assert a.shape == b.shape == (120, 240, 3)
    assert np.abs(a.astype(int) - b.astype(int)).mean() > 5


def test_transparent_background_writes_rgba(tmp_path):
    out = tmp_path / "t.png"
    run("render", "spot", "-o", str(out), "--width", "64", "--height", "64",
        "--background", "transparent", "--supersample", "1")
    img = read_png(out)
    assert img.shape == (64, 64, 4) and img[0, 0, 3] == 0 and img[..., 3].max() == 255


def test_field_from_the_public_api(tmp_path, monkeypatch):
    monkeypatch.setattr(ddgkit, "gaussian_curvature", lambda V, F: V[:, 1], raising=False)
    out = tmp_path / "k.png"
    run("render", "spot", "-o", str(out), "--field", "gaussian curvature", "--diverging",
        "--width", "200", "--height", "120", "--limits=-0.5,0.5")
    assert read_png(out).shape == (120, 200, 3)


def test_unavailable_field_is_an_error(tmp_path, monkeypatch):
    monkeypatch.delattr(ddgkit, "mean_curvature", raising=False)
    with pytest.raises(ParameterError, match="--field mean_curvature: cannot compute it"):
        run("render", "spot", "-o", str(tmp_path / "m.png"), "--field", "mean curvature")


def test_values_of_wrong_length_name_both_sizes(tmp_path):
    np.save(tmp_path / "bad.npy", np.zeros(7))
    with pytest.raises(ParameterError, match=r"2930 \(vertices\) or 5856 \(faces\)"):
        run("render", "spot", "-o", str(tmp_path / "b.png"), "--values", str(tmp_path / "bad.npy"))


def test_usage_errors_exit_with_status_2(tmp_path):
    with pytest.raises(SystemExit) as exc:
        run("render", "spot", "-o", str(tmp_path / "x.png"), "--views", "under")
    assert exc.value.code == 2


def test_signed_fields_diverge_unless_told_otherwise(tmp_path):
    from ddgkit.render.raster import render_mesh

    V, F = load_mesh("spot")
    np.save(tmp_path / "x.npy", V[:, 0])  # signed placeholder data
    size = ["--width", "120", "--height", "90"]
    run("render", "spot", "-o", str(tmp_path / "auto.png"), "--values",
        str(tmp_path / "x.npy"), *size)
    run("render", "spot", "-o", str(tmp_path / "off.png"), "--values",
        str(tmp_path / "x.npy"), "--no-diverging", *size)
    opts = dict(limits="robust", width=120, height=90, label="x")
    assert np.array_equal(read_png(tmp_path / "auto.png"),
                          render_mesh(V, F, V[:, 0], diverging=True, **opts))
    assert np.array_equal(read_png(tmp_path / "off.png"),
                          render_mesh(V, F, V[:, 0], diverging=False, **opts))


def test_flat_mesh_shows_in_every_view(tmp_path):
    V, F = ddgkit.shapes.grid(8, 8)  # all z = 0
    ddgkit.write_mesh(tmp_path / "flat.obj", V, F)
    out = tmp_path / "flat.png"
    assert run("render", str(tmp_path / "flat.obj"), "-o", str(out), "--views", "front", "side",
               "--width", "400", "--height", "200") == 0
    img = read_png(out)
    for tile in (img[:, :200], img[:, 200:]):
        assert np.any(tile < 200, axis=-1).sum() > 2000


def test_values_with_inf_draw_unreachable_vertices_grey(tmp_path):
    V, F = ddgkit.shapes.grid(6, 6)
    V2, F2 = np.vstack([V, V + [2.0, 0, 0]]), np.vstack([F, F + len(V)])
    ddgkit.write_mesh(tmp_path / "two.obj", V2, F2)
    d = np.r_[np.linalg.norm(V, axis=1), np.full(len(V), np.inf)]
    np.save(tmp_path / "d.npy", d)
    out = tmp_path / "d.png"
    assert run("render", str(tmp_path / "two.obj"), "-o", str(out), "--values",
               str(tmp_path / "d.npy"), "--width", "400", "--height", "200") == 0
    img = read_png(out).astype(int)
    # the unreachable grey (0.55) under the head light facing the plane: neutral, 100..145
    neutral = (np.ptp(img, axis=-1) <= 2) & (img[..., 0] > 100) & (img[..., 0] < 145)
    assert neutral[:, :150].sum() < 50 < neutral[:, 150:300].sum()
