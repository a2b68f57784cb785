"""One grammar for every subcommand (issue 25, items 1 and 2).

MESH defaults to the built-in spot, ``--triangulate`` on every command that reads a
mesh, ``-o`` names the output and never overwrites an input, ``--json`` prints a
summary that follows the schema below, ``--quiet`` prints nothing, progress goes
to stderr only on a terminal, one field vocabulary, messages in the CLI's words.
"""

import json
import sys

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.cli import COMMANDS, build_parser, main
from ddgkit.commands._common import FIELDS, field_name
from ddgkit.render import read_png

# -- the JSON schemas: key -> type(s); every key must be there and no other --------------

NUM = (int, float)
OPT_STR = (str, type(None))
MESH_COUNTS = {"mesh": str, "n_vertices": int, "n_faces": int}
COMMON = {"command": str, "seconds": NUM}

SCHEMAS = {
    "info": {"mesh": str, "n_vertices": int, "n_edges": int, "n_faces": int,
             "euler_characteristic": int, "genus": (int, type(None)), "manifold": bool,
             "area": NUM, "gauss_bonnet_error": NUM, "mean_curvature_max": NUM},
    "curvature": {**MESH_COUNTS, "field": str, "method": str, "units": str, "min": NUM,
                  "median": NUM,
                  "max": NUM, "output": OPT_STR, "plot": OPT_STR},
    "smooth": {**MESH_COUNTS, "method": str, "detail": str,
               "mean_displacement_edge_lengths": NUM, "mean_edge_length": NUM,
               "time_s": NUM, "output": OPT_STR, "plot": OPT_STR},
    "heat": {**MESH_COUNTS, "method": str, "time": NUM, "steps": int, "initial": str,
             "sources": list, "total_heat_initial": NUM, "total_heat_final": NUM,
             "min": NUM, "max": NUM, "time_s": NUM, "output": OPT_STR, "plot": OPT_STR},
    "spectrum": {**MESH_COUNTS, "laplacian": str, "mass": str, "eigenvalues": list,
                 "time_s": NUM, "output": OPT_STR, "plot": OPT_STR},
    "geodesic": {**MESH_COUNTS, "method": str, "sources": list, "max_distance": NUM,
                 "mean_distance": NUM, "unreachable": int, "time_s": NUM,
                 "output": OPT_STR, "plot": OPT_STR},
    "transport": {**MESH_COUNTS, "source": int, "angle": NUM, "magnitude": NUM,
                  "reached": int, "time_s": NUM, "output": OPT_STR, "plot": OPT_STR},
    "logmap": {**MESH_COUNTS, "source": int, "strategy": str, "max_radius": NUM,
               "mean_radius": NUM, "time_s": NUM, "output": OPT_STR, "plot": OPT_STR},
    "trace": {**MESH_COUNTS, "source": int, "angle": NUM, "length": NUM,
              "length_walked": NUM, "n_points": int, "hit_boundary": bool, "end_face": int,
              "end_point": list, "time_s": NUM, "output": OPT_STR, "plot": OPT_STR},
    "path": {**MESH_COUNTS, "source": int, "target": int, "via": list, "loop": bool,
             "length": NUM, "n_points": int, "vertices": list, "n_flips": int,
             "is_geodesic": bool, "time_s": NUM, "output": OPT_STR, "plot": OPT_STR},
    "view": {**MESH_COUNTS, "fields": list, "skipped": list, "output": str},
    "render": {**MESH_COUNTS, "field": OPT_STR, "per": str, "views": list, "width": int,
               "height": int, "output": str},
    "report": {"mesh": str, "output": str, "report": str, "files": list, "summary": dict},
    "batch": {"n_meshes": int, "ok": int, "failed": int, "output": str, "failures": list},
    "curve": {"file": str, "kind": str, "n_points": int, "planar": bool, "closed": bool,
              "length": NUM, "total_curvature": NUM, "turning_number": int,
              "curvature_min": NUM, "curvature_max": NUM, "output": OPT_STR, "plot": OPT_STR,
              "smoothed": dict},
    "verify": {"output": str, "table": str, "plots": list, "studies": list},
}
#: keys of a schema that a summary holds only in some runs (info: the whole mesh summary)
OPEN = {"info"}


def check_schema(command, doc):
    schema = {**COMMON, **SCHEMAS[command]}
    missing = set(schema) - set(doc)
    assert not missing, f"{command}: keys missing from --json: {sorted(missing)}"
    if command not in OPEN:
        extra = set(doc) - set(schema)
        assert not extra, f"{command}: keys not in the schema: {sorted(extra)}"
    for key, kind in schema.items():
        assert isinstance(doc[key], kind), f"{command}: {key} = {doc[key]!r} is not {kind}"
    assert doc["command"] == command


# -- fixtures -----------------------------------------------------------------------------


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("grammar")
    ddg.write_mesh(d / "torus.obj", *ddg.torus(2.0, 0.7, 16, 8))
    # a closed cube of six quads: chi = 2 once triangulated, refused without --triangulate
    (d / "cube.obj").write_text(
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
        "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n")
    t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    np.savetxt(d / "circle.csv", np.c_[np.cos(t), np.sin(t)], delimiter=",")
    return d


def json_argv(command, d):
    """A cheap run of ``command`` writing into ``d`` (mesh commands on the default, spot)."""
    return {
        "info": ["info"],
        "curvature": ["curvature", "--field", "k1"],
        "smooth": ["smooth", "--steps", "1"],
        "heat": ["heat", "--steps", "2"],
        "spectrum": ["spectrum", "-k", "3"],
        "geodesic": ["geodesic", "--method", "dijkstra"],
        "transport": ["transport", "--angle", "0.5"],
        "logmap": ["logmap", "--source", "3"],
        "trace": ["trace", "--angle", "1", "--length", "0.5"],
        "path": ["path", "--source", "0", "--target", "5"],
        "view": ["view", "--field", "k1", "-o", d / "v.html"],
        "render": ["render", "--width", "64", "--height", "48", "-o", d / "r.png"],
        "report": ["report", d / "torus.obj", "--eigen", "1", "-o", d / "rep"],
        "batch": ["batch", d / "torus.obj", d / "cube.obj", "--triangulate", "--serial", "-o",
                  d / "b.csv"],
        "curve": ["curve", d / "circle.csv", "--closed", "--smooth", "implicit", "--dt",
                  "0.001", "-o", d / "c2.csv"],
        "verify": ["verify", "--quick", "--quantity", "circle_tangent", "--no-plots",
                   "-o", d / "ver.md"],
    }[command]


def test_every_command_has_a_schema():
    assert set(SCHEMAS) == set(COMMANDS)


#: report renders a dozen pictures (seconds even on a tiny mesh): its own tests below
FAST = [c for c in COMMANDS if c != "report"]


@pytest.mark.parametrize("command", FAST)
def test_json_summary_follows_the_schema(command, files, capsys):
    code, out, err = run(capsys, *json_argv(command, files), "--json")
    assert code == 0, err
    check_schema(command, json.loads(out))
    assert err == ""  # stderr is not a terminal here: no progress lines


def test_json_numbers_are_the_computed_ones(files, capsys):
    _, out, _ = run(capsys, "spectrum", files / "torus.obj", "-k", "4", "--json")
    doc = json.loads(out)
    V, F = ddg.read_mesh(files / "torus.obj")
    np.testing.assert_allclose(doc["eigenvalues"], ddg.laplacian_eigenpairs(V, F, 4).values,
                               rtol=1e-9, atol=1e-12)
    _, out, _ = run(capsys, "batch", files / "torus.obj", files / "cube.obj", "--serial",
                    "-o", files / "b2.csv", "--json")
    doc = json.loads(out)
    assert (doc["ok"], doc["failed"]) == (1, 1)
    assert "--triangulate" in doc["failures"][0]["error_message"] or \
        "triangulate" in doc["failures"][0]["error_message"]


@pytest.mark.parametrize("command", FAST)
def test_quiet_prints_nothing(command, files, capsys):
    code, out, err = run(capsys, *json_argv(command, files), "--quiet")
    assert (code, out, err) == (0, "", "")


@pytest.mark.parametrize("command", ["smooth", "heat", "spectrum", "geodesic", "view", "info",
                                     "curvature", "transport", "logmap", "trace", "path"])
def test_progress_on_a_terminal_only(command, files, capsys, monkeypatch):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    code, out, err = run(capsys, *json_argv(command, files))
    assert code == 0
    assert f"ddgkit {command}: [" in err and " s] " in err  # elapsed time, then the step
    code, out, err = run(capsys, *json_argv(command, files), "--quiet")
    assert err == ""


MESH_COMMANDS = ["info", "curvature", "smooth", "heat", "spectrum", "geodesic", "transport",
                 "logmap", "trace", "path", "view", "render", "report"]


@pytest.mark.parametrize("command", MESH_COMMANDS)
def test_spot_is_the_default_and_a_name(command, files, capsys):
    parser = build_parser()
    assert parser.parse_args([command]).mesh == "spot"  # the default of every command
    if command == "report":
        return  # runs on spot in test_report.py; the reading is the shared read_mesh_arg
    argv = json_argv(command, files)
    code, out, err = run(capsys, argv[0], "spot", *argv[1:], "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["n_vertices"] == 2930 and doc["mesh"] == "spot"


def test_batch_default_is_spot(files, capsys):
    code, out, _ = run(capsys, "batch", "--serial", "-o", files / "spot.csv", "--json")
    assert code == 0 and json.loads(out)["ok"] == 1


@pytest.mark.parametrize("command", [c for c in MESH_COMMANDS if c != "report"] + ["batch"])
def test_triangulate_on_every_command_that_reads_a_mesh(command, files, capsys):
    argv = [a if a != files / "torus.obj" else files / "cube.obj"
            for a in json_argv(command, files)]
    if command not in ("report", "batch"):
        argv = [argv[0], files / "cube.obj", *argv[1:]]
    if command == "batch":
        argv = ["batch", files / "cube.obj", "--serial", "-o", files / "bc.csv"]
    if command == "spectrum":
        argv = ["spectrum", files / "cube.obj", "-k", "3"]
    code, out, err = run(capsys, *argv, "--json")
    if command == "batch":  # a failing file is a row, the run goes on
        assert json.loads(out)["failed"] == 1
    else:
        assert code == 1
        assert "--triangulate" in err and "triangulate=True" not in err
        assert "face 0 has 4 corners" in err
    code, out, err = run(capsys, *argv, "--json", "--triangulate")
    assert code == 0, err
    doc = json.loads(out)
    if command == "batch":
        assert doc["ok"] == 1
    elif command == "info":
        assert (doc["n_faces"], doc["euler_characteristic"], doc["manifold"]) == (12, 2, True)
    else:
        assert (doc["n_vertices"], doc["n_faces"]) == (8, 12)


@pytest.mark.parametrize("argv, suffix", [
    (["smooth", "{m}", "-o", "{m}"], ".obj"),
    (["view", "{m}", "-o", "{m}"], ".obj"),
    (["curve", "{c}", "--smooth", "implicit", "--dt", "0.001", "-o", "{c}"], ".csv"),
    (["render", "{m}", "-o", "{m}"], ".obj"),
    (["curvature", "{m}", "-o", "{m}"], ".obj"),
    (["heat", "{m}", "-o", "{m}"], ".obj"),
    (["spectrum", "{m}", "-o", "{m}"], ".obj"),
    (["geodesic", "{m}", "-o", "{m}"], ".obj"),
    (["transport", "{m}", "-o", "{m}"], ".obj"),
    (["logmap", "{m}", "-o", "{m}"], ".obj"),
    (["trace", "{m}", "-o", "{m}"], ".obj"),
    (["trace", "{m}", "--plot", "{m}"], ".obj"),
    (["path", "{m}", "-o", "{m}"], ".obj"),
    (["batch", "{b}", "-o", "{b}"], ".csv"),
    (["smooth", "{m}", "--plot", "{m}"], ".obj"),
])
def test_an_output_never_overwrites_an_input(argv, suffix, tmp_path, capsys):
    m = tmp_path / "in.obj"
    ddg.write_mesh(m, *ddg.icosphere(1.0, 1))
    c = tmp_path / "in.csv"
    np.savetxt(c, np.c_[np.cos(np.arange(9.0)), np.sin(np.arange(9.0))], delimiter=",")
    b = tmp_path / "table.csv"  # batch: the output named as an input path
    b.write_text(m.read_text())
    before = {p: p.read_bytes() for p in (m, c, b)}
    code, out, err = run(capsys, *[a.format(m=m, c=c, b=b) for a in argv])
    assert code == 1
    assert err.startswith(f"ddgkit {argv[0]}: error: ")
    assert "is the input file" in err or "must end in" in err
    assert {p: p.read_bytes() for p in (m, c, b)} == before
    if argv[0] in ("smooth", "view", "curve", "batch") and "--plot" not in argv:
        assert "is the input file" in err  # the suffix fits: refused by identity
    # a link to the input is the input too (os.path.samefile)
    link = tmp_path / f"link{suffix}"
    link.symlink_to(c if suffix == ".csv" and argv[0] == "curve" else m)
    if argv[0] in ("smooth", "view"):
        code, _, err = run(capsys, argv[0], m, "-o", link)
        assert code == 1 and "is the input file" in err


def test_report_refuses_a_file_as_its_folder(files, capsys):
    code, _, err = run(capsys, "report", files / "torus.obj", "-o", files / "torus.obj")
    assert code == 1 and "is a file; the report needs a folder" in err


# -- one field vocabulary ------------------------------------------------------------------


def test_field_names_and_their_old_spellings():
    assert field_name("mean") == field_name("mean curvature") == "mean_curvature"
    assert field_name("Gaussian Curvature") == field_name("gaussian") == "gaussian_curvature"
    assert field_name("geodesic distance") == "distance_heat"
    assert field_name("eigenfunction 3") == "eigenfunction_3"
    assert field_name("heat t=100h^2") == "heat_t100"
    with pytest.raises(ddg.ParameterError, match="--field 'curl': unknown field"):
        field_name("curl")


def test_report_grammar(files, capsys, monkeypatch):
    # one run covers --triangulate, --json, progress on a terminal and the file names
    code, _, err = run(capsys, "report", files / "cube.obj", "-o", files / "rep_cube")
    assert code == 1 and "--triangulate" in err and "triangulate=True" not in err
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    code, out, err = run(capsys, "report", files / "cube.obj", "--triangulate", "--eigen", "2",
                         "-o", files / "rep_cube", "--json")
    assert code == 0, err
    doc = json.loads(out)
    check_schema("report", doc)
    assert (doc["summary"]["n_faces"], doc["summary"]["euler_characteristic"]) == (12, 2)
    assert "ddgkit report: [" in err and "eigenfunctions ..." in err  # progress lines
    pngs = [p for p in doc["files"] if p.endswith(".png")]
    stems = [p.rsplit("/", 1)[1][:-4] for p in pngs]
    assert len(stems) >= 12  # 4 curvatures, 2 eigenfunctions, 3 heat times, 3 distances
    assert all(field_name(s) == s for s in stems)
    assert {"gaussian_curvature", "mean_curvature", "distance_heat"} <= set(stems) & set(FIELDS)


def test_the_same_field_under_each_spelling(files, tmp_path, capsys):
    outs = []
    for flag, name in (("--field", "mean_curvature"), ("--kind", "mean"),
                       ("--field", "mean curvature")):
        out = tmp_path / f"{len(outs)}.npy"
        assert run(capsys, "curvature", files / "torus.obj", flag, name, "-o", out)[0] == 0
        outs.append(np.load(out))
    np.testing.assert_array_equal(outs[0], outs[1])
    np.testing.assert_array_equal(outs[0], outs[2])
    V, F = ddg.read_mesh(files / "torus.obj")
    np.testing.assert_allclose(outs[0], ddg.mean_curvature(V, F), rtol=0, atol=0)
    for spelling in ("mean", "mean curvature", "mean_curvature"):
        code, out, _ = run(capsys, "render", files / "torus.obj", "--field", spelling,
                           "--width", "160", "--height", "96", "-o", tmp_path / "m.png", "--json")
        assert code == 0 and json.loads(out)["field"] == "mean_curvature"


@pytest.mark.parametrize("command, field", [
    ("curvature", "mean_curvature"), ("heat", "temperature"), ("geodesic", "distance_heat"),
    ("spectrum", "eigenfunction_1"), ("smooth", "displacement"),
])
def test_plot_wherever_a_field_is_computed(command, field, files, tmp_path, capsys):
    png = tmp_path / f"{command}.png"
    code, out, err = run(capsys, command, files / "torus.obj", "--plot", png)
    assert code == 0, err
    img = read_png(png)
    assert img.shape[:2] == (360, 900)
    assert len(np.unique(img.reshape(-1, img.shape[2]), axis=0)) > 50  # a coloured field
    assert f"picture {png}" in out


def test_plot_of_a_curve(files, tmp_path, capsys):
    png = tmp_path / "c.png"
    assert run(capsys, "curve", files / "circle.csv", "--closed", "--plot", png)[0] == 0
    assert read_png(png).shape[0] > 100


# -- messages in the command line's words ----------------------------------------------------


@pytest.mark.parametrize("argv, words", [
    (["heat", "--source", "999999"], "--source 999999: the mesh has 2930 vertices"),
    (["geodesic", "--source", "999999"], "--source 999999: the mesh has 2930 vertices"),
    (["report", "--source", "999999", "-o", "{d}/r"], "--source 999999: the mesh has 2930"),
    (["render", "--field", "k1", "--source", "-1", "-o", "{d}/x.png"], "--source -1"),
    (["spectrum", "-k", "100000"], "-k"),
    (["batch", "{d}/torus.obj", "-o", "{d}/x.txt"], "-o/--output {d}/x.txt: must end in .csv"),
    (["curvature", "-o", "{d}/x.json"], "-o/--output {d}/x.json: must end in .npy, .csv"),
    (["heat", "--time", "-2"], "--time -2.0: must be positive"),
    (["transport", "--source", "999999"], "--source 999999: the mesh has 2930 vertices"),
    (["logmap", "--source", "-3"], "--source -3: the mesh has 2930 vertices"),
    (["trace", "--source", "2930"], "--source 2930: the mesh has 2930 vertices"),
    (["trace", "--length", "-1"], "--length -1.0: must be positive"),
    (["transport", "--magnitude", "0"], "--magnitude 0.0: must be positive"),
    (["transport", "--plot", "{d}/x.jpg"], "--plot {d}/x.jpg: must end in .png"),
])
def test_errors_speak_in_options(argv, words, files, capsys):
    code, out, err = run(capsys, *[a.format(d=files) for a in argv])
    assert code == 1
    assert words.format(d=files) in err
    assert "`" not in err, err  # no Python names in backticks


def test_report_genus_of_a_non_orientable_mesh_is_said_in_words(tmp_path, capsys):
    # a Moebius band: manifold with boundary, not orientable, so no genus
    n = 24
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    V = []
    for s in (-0.3, 0.3):
        V += [[(1 + s * np.cos(a / 2)) * np.cos(a), (1 + s * np.cos(a / 2)) * np.sin(a),
               s * np.sin(a / 2)] for a in t]
    F = []
    for i in range(n):
        j = (i + 1) % n
        top_j = n + j if j else 0  # the half twist glues the strip's ends crosswise
        bot_j = j if j else n
        F += [[i, bot_j, n + i], [bot_j, top_j, n + i]]
    ddg.write_mesh(tmp_path / "moebius.obj", np.array(V), np.array(F))
    code, out, err = run(capsys, "report", tmp_path / "moebius.obj", "--eigen", "1", "-o",
                         tmp_path / "r")
    assert code == 0, err
    assert "genus = n/a (not a closed orientable surface)" in out and "None" not in out
    code, out, err = run(capsys, "report", tmp_path / "moebius.obj", "--eigen", "1", "-o",
                         tmp_path / "r", "--quiet")
    assert (code, out, err) == (0, "", "")
    code, out, _ = run(capsys, "info", tmp_path / "moebius.obj", "--json")
    assert json.loads(out)["orientable"] is False


def test_file_names_are_printed_with_control_characters_escaped(tmp_path, capsys):
    odd = tmp_path / "a\x1b[2Jb.obj"
    ddg.write_mesh(odd, *ddg.icosphere(1.0, 1))
    code, out, err = run(capsys, "curvature", odd, "-o", tmp_path / "c\x07.npy")
    assert code == 0
    assert "\x1b" not in out and "\x07" not in out
    assert "a\\x1b[2Jb.obj" in out and "c\\x07.npy" in out
    code, out, err = run(capsys, "curvature", tmp_path / "missing\x1b.obj")
    assert code == 1 and "\x1b" not in err and "missing\\x1b.obj" in err


def test_help_states_the_output_of_each_command(capsys):
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, p in sub.choices.items():
        text = p.format_help()
        assert "-o" in text or name == "info", name
        assert "--json" in text and "--quiet" in text, name
        if name in MESH_COMMANDS:
            assert "--triangulate" in text and "default: spot" in text, name
    report = sub.choices["report"].format_help()
    assert "FOLDER" in report and "ddgkit-report" in report and "names a folder" in report
