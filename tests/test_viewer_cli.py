"""Tests for the ``ddgkit view`` subcommand (ddgkit.commands.view)."""

import argparse
import json
import re

import numpy as np
import pytest

import ddgkit
from ddgkit.commands import view
from ddgkit.errors import DDGError, FileFormatError, ParameterError


def run(*argv):
    parser = argparse.ArgumentParser(prog="ddgkit")
    view.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(list(argv))
    return args.func(args)


def embedded(path):
    page = path.read_text(encoding="utf-8")
    m = re.search(r'id="ddgkit-data">(.*?)</script>', page, re.S)
    return json.loads(m.group(1))


def tetra_obj(tmp_path):
    p = tmp_path / "tet.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")
    return p


def test_view_writes_a_page_with_values_from_files(tmp_path, capsys):
    V, F = view.load_mesh("spot")
    np.save(tmp_path / "x.npy", V[:, 0])  # a placeholder field, for this test only
    out = tmp_path / "spot.html"
    assert run("view", "spot", "-o", str(out), "--values", f"x={tmp_path / 'x.npy'}",
               "--title", "Spot") == 0
    assert f"wrote {out}" in capsys.readouterr().out
    data = embedded(out)
    assert data["title"] == "Spot" and (data["n"], data["m"]) == (len(V), len(F))
    assert "x" in [f["name"] for f in data["fields"]]


def test_default_output_name_is_the_mesh_stem(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    obj = tetra_obj(tmp_path)
    assert run("view", str(obj)) == 0
    assert embedded(tmp_path / "tet.html")["m"] == 4


def test_default_fields_use_the_public_api_when_present(monkeypatch):
    V, F = view.load_mesh(str(view.Path(view.__file__).parents[1] / "datasets" / "spot.obj"))
    monkeypatch.setattr(ddgkit, "gaussian_curvature", lambda V, F: V[:, 1], raising=False)
    monkeypatch.delattr(ddgkit, "mean_curvature", raising=False)
    calls = []

    def principal(V, F):
        calls.append(1)
        return (V[:, 0], -V[:, 0])

    monkeypatch.setattr(ddgkit, "principal_curvatures", principal, raising=False)
    # the older spellings are accepted; the fields come back under the one vocabulary
    fields = view.default_fields(V, F, ["gaussian curvature", "mean_curvature", "k1", "k2"])
    assert list(fields) == ["gaussian_curvature", "k1", "k2"]
    np.testing.assert_array_equal(fields["gaussian_curvature"][0], V[:, 1])
    np.testing.assert_array_equal(fields["k2"][0], -V[:, 0])
    assert fields["gaussian_curvature"][1] == "K (1/length^2)"
    assert len(calls) == 1  # k1 and k2 share one computation
    assert list(view.default_fields(V, F, ["k2"])) == ["k2"]


def test_a_failing_field_is_left_out_and_reported(monkeypatch, tmp_path, capsys):
    def broken(V, F):
        raise DDGError("face 3 is degenerate")

    monkeypatch.setattr(ddgkit, "gaussian_curvature", broken, raising=False)
    errors = []
    V, F = view.load_mesh("spot")
    assert "gaussian_curvature" not in view.default_fields(V, F, errors=errors)
    assert errors == ["gaussian_curvature: face 3 is degenerate"]
    run("view", "spot", "-o", str(tmp_path / "s.html"))
    assert "skipped gaussian_curvature: face 3" in capsys.readouterr().err


def test_unknown_field_lists_the_available_ones(tmp_path):
    with pytest.raises(ParameterError, match=r"--field 'curl': unknown field.*gaussian_curvature"):
        view.known_field("curl")
    with pytest.raises(SystemExit):  # argparse: exit code 2, the message on stderr
        run("view", "spot", "-o", str(tmp_path / "s.html"), "--field", "curl")


@pytest.mark.parametrize("spec", ["novalue", "=a.npy", "x="])
def test_malformed_values_spec(tmp_path, spec):
    with pytest.raises(ParameterError, match="NAME=FILE.npy"):
        run("view", "spot", "-o", str(tmp_path / "s.html"), "--values", spec)


def test_values_of_the_wrong_length_name_the_expected_size(tmp_path):
    np.save(tmp_path / "short.npy", np.zeros(5))
    with pytest.raises(ParameterError, match=r"short\.npy.*length 2930 \(vertices\)"):
        run("view", "spot", "-o", str(tmp_path / "s.html"), "--values",
            f"s={tmp_path / 'short.npy'}")
    (tmp_path / "junk.npy").write_bytes(b"not numpy")
    with pytest.raises(FileFormatError, match="junk.npy"):
        run("view", "spot", "-o", str(tmp_path / "s.html"), "--values",
            f"s={tmp_path / 'junk.npy'}")


def test_unsupported_mesh_format_is_an_error(tmp_path):
    p = tmp_path / "cloud.xyz"
    p.write_text("0 0 0\n")
    with pytest.raises(FileFormatError, match="cloud.xyz"):
        view.load_mesh(str(p))
    with pytest.raises(FileNotFoundError):
        view.load_mesh(str(tmp_path / "missing.obj"))


def test_bad_limits_option(tmp_path):
    with pytest.raises(ParameterError, match="limits"):
        run("view", "spot", "-o", str(tmp_path / "s.html"), "--limits", "tight")
    assert view._parse_limits("-1,2") == (-1.0, 2.0)
    assert view._parse_limits("minmax") is None and view._parse_limits("robust") == "robust"


def test_distance_heat_and_eigenfunction_fields_follow_the_source():
    for name in ("heat_method_distance", "heat_diffusion", "delta_function",
                 "laplacian_eigenpairs"):
        if getattr(ddgkit, name, None) is None:
            pytest.fail(f"ddgkit.{name} is missing, so `ddgkit view` lacks its field")
    V, F = ddgkit.icosphere(1.0, 2)
    names = ["geodesic distance", "eigenfunction 1", "heat t=10h^2", "heat_t1000"]
    fields = view.default_fields(V, F, names, source=7)
    assert list(fields) == ["distance_heat", "eigenfunction_1", "heat_t10", "heat_t1000"]
    d = fields["distance_heat"][0]
    assert d[7] == pytest.approx(0.0, abs=1e-9) and d.max() == pytest.approx(np.pi, rel=0.05)
    early, late = fields["heat_t10"][0], fields["heat_t1000"][0]
    assert np.argmax(early) == 7 and np.ptp(late) < np.ptp(early)  # heat spreads out
    assert np.ptp(fields["eigenfunction_1"][0]) > 0  # not the constant mode


def test_non_finite_field_is_left_out_with_a_note(monkeypatch):
    def distance(V, F, sources):
        d = V[:, 0].copy()
        d[3] = np.nan
        return d

    monkeypatch.setattr(ddgkit, "heat_method_distance", distance, raising=False)
    V, F = ddgkit.icosphere(1.0, 1)
    errors = []
    assert view.default_fields(V, F, ["distance_heat"], errors=errors) == {}
    assert errors == ["distance_heat: 1 vertices have no finite value (first: vertex 3)"]


def test_unreachable_distance_is_kept_as_inf(monkeypatch):
    def distance(V, F, sources):
        d = V[:, 0].copy()
        d[3] = np.inf  # another piece of the mesh: drawn grey as unreachable
        return d

    monkeypatch.setattr(ddgkit, "heat_method_distance", distance, raising=False)
    V, F = ddgkit.icosphere(1.0, 1)
    errors = []
    fields = view.default_fields(V, F, ["distance_heat"], errors=errors)
    assert errors == [] and fields["distance_heat"][0][3] == np.inf


def test_source_out_of_range_names_the_vertex():
    V, F = ddgkit.icosphere(1.0, 1)
    with pytest.raises(ParameterError, match="--source 99: the mesh has 42 vertices"):
        view.default_fields(V, F, source=99)


def test_progress_is_reported_per_field(monkeypatch, capsys, tmp_path):
    import sys

    V, F = ddgkit.icosphere(1.0, 1)
    seen = []
    view.default_fields(V, F, ["k1", "k2"], progress=seen.append)
    assert seen == ["k1", "k2"]
    run("view", "spot", "-o", str(tmp_path / "s.html"), "--field", "mean curvature")
    assert capsys.readouterr().err == ""  # stderr is not a terminal: no progress
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    run("view", "spot", "-o", str(tmp_path / "s.html"), "--field", "mean curvature")
    assert "computing mean_curvature ..." in capsys.readouterr().err
    run("view", "spot", "-o", str(tmp_path / "s.html"), "--quiet")
    assert capsys.readouterr() == ("", "")


def test_flat_mesh_curvature_noise_is_zero_in_the_viewer(tmp_path):
    V, F = ddgkit.shapes.grid(8, 8)
    ddgkit.write_mesh(tmp_path / "flat.obj", V, F)
    out = tmp_path / "flat.html"
    assert run("view", str(tmp_path / "flat.obj"), "-o", str(out), "--field",
               "gaussian curvature") == 0
    f = embedded(out)["fields"][0]
    assert f["cmap"] == "coolwarm" and (f["lo"], f["hi"]) == (-1.0, 1.0)
    assert f["qlo"] == f["qhi"] == 0.0  # every value drawn as zero


def test_viewer_fields_include_the_jet_curvatures():
    """The convergent estimators (SCOPE K1) are fields of the viewer and of render --field."""
    from ddgkit.commands.view import default_fields

    V, F = ddgkit.icosphere(2.0, 4)
    names = ["jet_mean_curvature", "jet_gaussian_curvature", "jet_k1", "jet_k2"]
    fields = default_fields(V, F, names=names)
    assert list(fields) == names
    est = ddgkit.jet_curvatures(V, F)
    np.testing.assert_array_equal(fields["jet_mean_curvature"][0], est.mean)
    np.testing.assert_allclose(fields["jet_mean_curvature"][0], 0.5, rtol=0.01)
    np.testing.assert_allclose(fields["jet_gaussian_curvature"][0], 0.25, rtol=0.02)
    assert fields["jet_k2"][1] == "k2, jets (1/length)"
