"""The command line on bad and degenerate mesh files (issue 8).

Every mesh-reading subcommand must exit with code 1 and one ``error:`` line
naming ``path:line`` (or the OS error) on a malformed or missing file, never
a traceback, and exit 0 on a degenerate or non-manifold but readable mesh.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit.cli import main

COMMANDS = {
    "info": [],
    "smooth": ["-o", "{out}/o.off"],
    "heat": ["-o", "{out}/o.npy"],
    "spectrum": ["-o", "{out}/o.npz"],
    "geodesic": ["-o", "{out}/o.npy"],
    "render": ["-o", "{out}/o.png"],
    "view": ["-o", "{out}/o.html"],
}

BAD = {
    "nan.off": (b"OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n", r"nan.off:4:"),
    "bomb.off": (b"OFF\n1000000000000 1 0\n", r"bomb.off:2:"),
    "junk.ply": (bytes(range(256)) * 2, r"junk.ply:1:"),
    "index.obj": (b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", r"index.obj:4:"),
    "quad.obj": (b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n", r"quad.obj:5:"),
}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    V, F = ddg.icosphere(1.0, 1)
    good = d / "good.off"
    ddg.write_off(good, V, F)
    ok = {"good": good}
    W = V.copy()
    a, b, _ = F[3]
    W[a] = W[b]
    ddg.write_off(d / "degenerate.off", W, F)
    ok["degenerate"] = d / "degenerate.off"
    ddg.write_off(d / "nonmanifold.off", V, np.vstack([F, F[:1]]))
    ok["nonmanifold"] = d / "nonmanifold.off"
    (d / "trunc.off").write_bytes(good.read_bytes()[:300])
    bad = {name: (d / name, pattern) for name, (data, pattern) in BAD.items()}
    for name, (data, _) in BAD.items():
        (d / name).write_bytes(data)
    bad["trunc.off"] = (d / "trunc.off", r"trunc.off:\d+:")
    bad["missing.off"] = (d / "missing.off", r"No such file")
    return d, ok, bad


@pytest.mark.parametrize("command", COMMANDS)
def test_bad_files_exit_1_with_one_error_line(command, files, capsys):
    d, _, bad = files
    for name, (path, pattern) in bad.items():
        extra = [a.format(out=d) for a in COMMANDS[command]]
        rc = main([command, str(path), *extra])
        out, err = capsys.readouterr()
        assert rc == 1, f"{name}: rc={rc}\n{err}"
        assert "Traceback" not in err and "Traceback" not in out
        last = err.strip().splitlines()[-1]
        assert last.startswith(f"ddgkit {command}: error: "), f"{name}: {last}"
        assert re.search(pattern, last), f"{name}: {last}"


@pytest.mark.parametrize("command", COMMANDS)
def test_degenerate_and_nonmanifold_files_work(command, files, capsys):
    d, ok, _ = files
    for name, path in ok.items():
        extra = [a.format(out=d) for a in COMMANDS[command]]
        rc = main([command, str(path), *extra])
        out, err = capsys.readouterr()
        assert rc == 0, f"{name}: rc={rc}\n{err[-500:]}"
        assert "Traceback" not in err


def test_batch_gives_each_bad_file_a_row_and_exits_1(files, tmp_path, capsys):
    # `ddgkit batch` reports a bad file in its row, not on stderr, and exits 1 (issue 23)
    from ddgkit.batch import read_results

    d, ok, bad = files
    out = tmp_path / "rows.csv"
    rc = main(["batch", *(str(p) for p, _ in bad.values()), str(ok["good"]), "--out", str(out),
               "--serial", "--no-progress"])
    captured = capsys.readouterr()
    assert rc == 1 and "Traceback" not in captured.err + captured.out
    rows = {r["path"]: r for r in read_results(out)}
    assert rows[str(ok["good"])]["status"] == "ok"
    for name, (path, pattern) in bad.items():
        row = rows[str(path)]
        assert row["status"] == "error" and re.search(pattern, row["error_message"]), (name, row)
    assert main(["batch", str(ok["good"]), "--out", str(out), "--serial", "--no-progress"]) == 0


#: the tangent-vector commands (issue 26): they need an oriented manifold, so a non-manifold
#: file is a one-line error naming the vertex (a degenerate triangle is fine)
TANGENT = {
    "transport": ["-o", "{out}/t.npy"],
    "logmap": ["-o", "{out}/l.npy"],
    "trace": ["-o", "{out}/p.npy"],
}


@pytest.mark.parametrize("command", TANGENT)
def test_tangent_commands_on_bad_degenerate_and_nonmanifold_files(command, files, capsys):
    d, ok, bad = files
    extra = [a.format(out=d) for a in TANGENT[command]]
    for name, (path, pattern) in bad.items():
        rc = main([command, str(path), *extra])
        out, err = capsys.readouterr()
        last = err.strip().splitlines()[-1]
        assert rc == 1 and "Traceback" not in err + out, name
        assert last.startswith(f"ddgkit {command}: error: ") and re.search(pattern, last), last
    assert main([command, str(ok["degenerate"]), *extra]) == 0
    capsys.readouterr()
    rc = main([command, str(ok["nonmanifold"]), *extra])
    out, err = capsys.readouterr()
    assert rc == 1 and "Traceback" not in err
    assert err.startswith(f"ddgkit {command}: error: vertex ") and "manifold" in err
