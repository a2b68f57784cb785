"""Tests for ddgkit.batch: serial, process pool and a real dask cluster agree; resume works."""

from __future__ import annotations

import concurrent.futures as cf
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import ddgkit as ddg
from ddgkit import batch
from ddgkit.errors import ParameterError
from ddgkit.io import write_mesh


def _comparable(rows):
    # everything except the wall time
    return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]


@pytest.fixture(scope="module")
def collection(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("meshes")
    for s in range(3):
        write_mesh(d / f"ico{s}.obj", *ddg.icosphere(radius=1 + s, subdivisions=s + 1))
    write_mesh(d / "torus.off", *ddg.torus(n_major=16, n_minor=8))
    write_mesh(d / "grid.ply", *ddg.grid(6, 5))
    (d / "sub").mkdir()
    write_mesh(d / "sub" / "cyl.obj", *ddg.cylinder(n_around=8, n_height=3))
    (d / "broken.obj").write_text("v 0 0 0\nf 1 2 3\n")
    (d / "junk.stl").write_bytes(b"\x00" * 10)
    (d / "nan.off").write_text("OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n")
    return d


def test_find_mesh_files_folder_glob_and_errors(collection):
    files = batch.find_mesh_files(collection)
    assert len(files) == 9 and files == sorted(files)
    assert [Path(p).name for p in batch.find_mesh_files(str(collection / "*.off"))] == [
        "nan.off", "torus.off"]
    with pytest.raises(ParameterError, match="no mesh files"):
        batch.find_mesh_files(str(collection / "*.xyz"))


def test_rows_are_right_and_failures_are_recorded(collection):
    rows = {Path(r["path"]).name: r for r in batch.run(collection, executor="serial")}
    assert rows["ico0.obj"]["status"] == "ok"
    assert rows["ico0.obj"]["n_faces"] == 80 and rows["ico0.obj"]["genus"] == 0
    assert rows["ico1.obj"]["area"] == pytest.approx(4 * np.pi * 4, rel=0.02)
    assert rows["torus.off"]["euler_characteristic"] == 0 and rows["torus.off"]["genus"] == 1
    assert rows["cyl.obj"]["boundary_loops"] == 2
    for r in rows.values():
        if r["status"] == "ok":
            assert abs(r["gauss_bonnet_error"]) < 1e-9
    assert rows["broken.obj"]["status"] == "error"
    assert rows["broken.obj"]["error_class"] == "FileFormatError"
    assert "broken.obj:2" in rows["broken.obj"]["error_message"]
    assert rows["junk.stl"]["error_class"] == "FileFormatError"
    assert rows["nan.off"]["status"] == "error" and "nan.off:4" in rows["nan.off"]["error_message"]
    assert rows["broken.obj"]["n_faces"] is None


def test_serial_pool_and_csv_agree(collection, tmp_path):
    serial = batch.run(collection, executor="serial", out=tmp_path / "s.csv")
    with cf.ProcessPoolExecutor(max_workers=2) as pool:
        pooled = batch.run(collection, executor=pool, out=tmp_path / "p.csv")
    assert _comparable(serial) == _comparable(pooled)
    a = batch.read_results(tmp_path / "s.csv")
    b = batch.read_results(tmp_path / "p.csv")
    assert [{k: v for k, v in r.items() if k != "seconds"} for r in a] == [
        {k: v for k, v in r.items() if k != "seconds"} for r in b]
    assert len(a) == 9


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        yield client


@pytest.mark.filterwarnings("ignore")  # dask's own start-up chatter is not ours to police
def test_real_dask_local_cluster_agrees(collection, tmp_path, dask_client):
    client = dask_client
    serial = batch.run(collection, executor="serial")
    assert len(client.scheduler_info()["workers"]) == 2
    dasked = batch.run(collection, executor=client, out=tmp_path / "d.parquet")
    assert _comparable(serial) == _comparable(dasked)
    rows = batch.read_results(tmp_path / "d.parquet")
    assert _comparable(rows) == _comparable(serial)


def test_max_faces_and_timeout(collection):
    rows = {Path(r["path"]).name: r for r in
            batch.run(collection, executor="serial", max_faces=100, timeout=60)}
    assert rows["ico0.obj"]["status"] == "ok"
    assert rows["ico2.obj"]["error_class"] == "MeshTooLarge"
    assert "1280 faces exceed the limit of 100" in rows["ico2.obj"]["error_message"]
    # a zero time limit stops every mesh at the first check, but the batch completes
    rows = batch.run(collection, executor="serial", timeout=0)
    assert all(r["status"] == "error" for r in rows)
    assert {r["error_class"] for r in rows} <= {"BatchTimeout", "FileFormatError"}


def test_resume_after_a_real_interruption_loses_nothing_and_repeats_nothing(tmp_path):
    d = tmp_path / "many"
    d.mkdir()
    for i in range(8):
        write_mesh(d / f"m{i:02d}.obj", *ddg.icosphere(radius=1 + i, subdivisions=5))
    out = tmp_path / "r.csv"
    journal = Path(str(out) + ".journal.jsonl")
    cmd = [sys.executable, "-m", "ddgkit", "batch", str(d), "--out", str(out), "--serial",
           "--no-progress"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if journal.exists() and len(journal.read_text().splitlines()) >= 2:
            break
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not out.exists(), "the run was meant to be interrupted before it finished"
    before = [json.loads(x)["path"] for x in journal.read_text().splitlines() if x.strip()]
    assert 2 <= len(before) < 8
    done = subprocess.run([*cmd, "--resume"], capture_output=True, text=True, check=True)
    assert "8 meshes, 8 ok" in done.stdout
    after = [json.loads(x)["path"] for x in journal.read_text().splitlines() if x.strip()]
    assert sorted(after) == sorted(set(after)), "a mesh was computed twice"
    assert len(after) == 8 and after[: len(before)] == before
    rows = batch.read_results(out)
    assert [Path(r["path"]).name for r in rows] == [f"m{i:02d}.obj" for i in range(8)]
    assert all(r["status"] == "ok" for r in rows)


def test_bad_arguments(collection, tmp_path):
    with pytest.raises(ParameterError, match="out"):
        batch.run(collection, executor="serial", out=tmp_path / "x.txt")
    with pytest.raises(ParameterError, match="executor"):
        batch.run(collection, executor=object())
    with pytest.raises(ParameterError, match="max_faces"):
        batch.run(collection, executor="serial", max_faces=0)


def test_cli_batch(collection, tmp_path, capsys):
    from ddgkit.cli import main

    # exit code 1: three files failed (their rows say why)
    assert main(["batch", str(collection), "--out", str(tmp_path / "c.csv"), "--serial",
                 "--no-progress"]) == 1
    assert "9 meshes, 6 ok, 3 failed" in capsys.readouterr().out


# -- issue 23: dead workers, orphans, odd folder entries, timeouts, out = input ----------------


def _proc_stat(pid: int) -> list[str]:
    # the fields after the command name: state, ppid, ...
    return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()


def _alive(pid: int) -> bool:
    try:
        return _proc_stat(pid)[0] != "Z"
    except OSError:
        return False


def _descendants(pid: int) -> list[int]:
    """Live processes below ``pid`` (Linux /proc)."""
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                state, ppid = _proc_stat(int(entry.name))[:2]
            except OSError:
                continue
            if state != "Z":
                children.setdefault(int(ppid), []).append(int(entry.name))
    found, stack = [], [pid]
    while stack:
        for c in children.get(stack.pop(), []):
            found.append(c)
            stack.append(c)
    return found


def _wait_for_rows(journal: Path, n: int, proc=None) -> None:
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if journal.exists() and len(journal.read_text().splitlines()) >= n:
            return
        assert proc is None or proc.poll() is None, "the batch ended before it was interrupted"
        time.sleep(0.01)
    raise AssertionError(f"{journal} did not reach {n} rows")


def _journaled(journal: Path) -> list[str]:
    return [json.loads(x)["path"] for x in journal.read_text().splitlines() if x.strip()]


@pytest.fixture(scope="module")
def forty(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("forty")
    for i in range(40):
        write_mesh(d / f"m{i:02d}.obj", *ddg.icosphere(radius=1 + i, subdivisions=2))
    return d


def test_a_killed_worker_costs_only_its_file_and_resume_retries_it(forty, tmp_path):
    # what the OOM killer does: SIGKILL of one pool worker in the middle of a batch
    out = tmp_path / "w.csv"
    journal = Path(str(out) + ".journal.jsonl")
    cmd = [sys.executable, "-m", "ddgkit", "batch", str(forty), "--out", str(out),
           "--workers", "2", "--spectrum", "5", "--max-faces", "5000", "--no-progress"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for_rows(journal, 3, proc)
        workers = [p for p in _descendants(proc.pid) if not _descendants(p)]
        assert len(workers) == 2
        os.kill(workers[0], signal.SIGKILL)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 1, stderr  # one file failed
    assert "40 meshes, 39 ok, 1 failed" in stdout
    rows = batch.read_results(out)
    assert len(rows) == 40
    bad = [r for r in rows if r["status"] != "ok"]
    assert len(bad) == 1 and bad[0]["error_class"] == "WorkerDied"
    assert "worker process was killed by SIGKILL while processing this file" in \
        bad[0]["error_message"]
    assert "the memory limit was max_faces=5000" in bad[0]["error_message"]
    assert all(float(r["eig_5"]) > 0 for r in rows if r["status"] == "ok")
    # the dead worker's row is not final: the journal lacks it and --resume computes it
    before = _journaled(journal)
    assert len(before) == 39 and bad[0]["path"] not in before
    again = subprocess.run([*cmd, "--resume"], capture_output=True, text=True, timeout=120)
    assert again.returncode == 0, again.stderr
    assert "40 meshes, 40 ok, 0 failed" in again.stdout
    assert _journaled(journal) == [*before, bad[0]["path"]]


def test_workers_exit_soon_after_their_parent_is_killed(forty, tmp_path):
    journal = tmp_path / "o.csv.journal.jsonl"
    proc = subprocess.Popen(
        [sys.executable, "-m", "ddgkit", "batch", str(forty), "--out", str(tmp_path / "o.csv"),
         "--workers", "2", "--spectrum", "5", "--no-progress"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _wait_for_rows(journal, 1, proc)
    children = _descendants(proc.pid)
    assert len(children) >= 2
    proc.kill()
    proc.wait()
    start = time.monotonic()
    while any(_alive(p) for p in children) and time.monotonic() - start < 10:
        time.sleep(0.01)
    elapsed = time.monotonic() - start
    orphans = [p for p in children if _alive(p)]
    for p in orphans:  # leave nothing behind, even when failing
        os.kill(p, signal.SIGKILL)
    assert not orphans, "orphaned workers are still running"
    assert elapsed < 3, f"the workers took {elapsed:.2f} s to exit"


@pytest.mark.filterwarnings("ignore")  # dask's own chatter about the lost worker
def test_dask_reruns_the_tasks_of_a_killed_worker(forty, tmp_path, dask_client):
    # the scheduler re-runs a lost worker's tasks; ddgkit must not turn them into errors
    client = dask_client
    out = tmp_path / "d.csv"
    journal = Path(str(out) + ".journal.jsonl")
    result: dict = {}
    pids = client.run(os.getpid)
    thread = threading.Thread(target=lambda: result.update(
        rows=batch.run(forty, executor=client, out=out, spectrum=5)))
    thread.start()
    _wait_for_rows(journal, 3)
    victim = next(a for a, keys in client.processing().items() if keys)
    os.kill(pids[victim], signal.SIGKILL)
    thread.join(120)
    assert not _alive(pids[victim])
    rows = result["rows"]
    assert len(rows) == 40 and all(r["status"] == "ok" for r in rows), \
        [r["error_message"] for r in rows if r["status"] != "ok"]
    assert sorted(_journaled(journal)) == [r["path"] for r in rows]


def test_rows_of_a_broken_executor_are_retried_by_resume(collection, tmp_path):
    class Broken(cf.Executor):
        def submit(self, fn, /, *args, **kwargs):
            fut: cf.Future = cf.Future()
            fut.set_exception(cf.process.BrokenProcessPool("a worker died"))
            return fut

    out = tmp_path / "b.csv"
    rows = batch.run(collection, executor=Broken(), out=out)
    assert len(rows) == 9 and {r["error_class"] for r in rows} == {"BrokenProcessPool"}
    assert rows[0]["error_message"] == "a worker died"
    assert _journaled(Path(str(out) + ".journal.jsonl")) == []
    resumed = batch.run(collection, executor="serial", out=out, resume=True)
    assert _comparable(resumed) == _comparable(batch.run(collection, executor="serial"))


def test_every_folder_entry_gets_a_row_with_a_reason(tmp_path):
    d = tmp_path / "odd"
    d.mkdir()
    write_mesh(d / "good.obj", *ddg.icosphere(1.0, 1))
    (d / "loop.obj").symlink_to("loop.obj")
    (d / "gone.off").symlink_to("nowhere.off")
    os.mkfifo(d / "pipe.ply")  # opening it would wait for a writer forever
    (d / "x.obj").mkdir()
    write_mesh(d / "x.obj" / "inner.off", *ddg.icosphere(1.0, 0))
    (d / "zero.stl").symlink_to("/dev/zero")
    (d / "again").symlink_to(d)  # a loop of folders: links to folders are not followed
    want = {
        "good.obj": ("ok", ""),
        "inner.off": ("ok", ""),
        "loop.obj": ("error", "Too many levels of symbolic links"),
        "gone.off": ("error", "dangling symbolic link to 'nowhere.off'"),
        "pipe.ply": ("error", "is a FIFO, not a mesh file"),
        "x.obj": ("error", "is a folder, not a mesh file"),
        "zero.stl": ("error", "is a character device, not a mesh file"),
    }
    serial = batch.run(d, executor="serial", timeout=30)  # the timer also guards the FIFO
    assert sorted(Path(r["path"]).name for r in serial) == sorted(want)
    for r in serial:
        status, reason = want[Path(r["path"]).name]
        assert r["status"] == status and reason in r["error_message"], r
    assert _comparable(batch.run(d, workers=2, timeout=30)) == _comparable(serial)


@pytest.fixture
def deep_folder(tmp_path):
    # 1000 nested folders; removed bottom-up here, since pytest's recursive
    # clean-up of old temporary folders would itself hit a RecursionError
    levels = [tmp_path / "deep"]
    for _ in range(1000):
        levels.append(levels[-1] / "d")
    for level in levels:
        level.mkdir()
    mesh = levels[-1] / "m.off"
    write_mesh(mesh, *ddg.icosphere(1.0, 0))
    yield levels[0], mesh
    mesh.unlink()
    for level in reversed(levels):
        level.rmdir()


def test_a_folder_1000_levels_deep(deep_folder):
    top, mesh = deep_folder
    assert batch.find_mesh_files(top) == [str(mesh)]
    [row] = batch.run(top, executor="serial")
    assert row["status"] == "ok" and row["n_faces"] == 20
    try:  # glob's `**` is recursive in some Pythons: then a clear error, not a RecursionError
        found = batch.find_mesh_files(str(top / "**" / "*.off"))
    except ParameterError as exc:
        assert "pass the folder itself" in str(exc)
    else:
        assert found == [str(mesh)]


def test_a_timeout_inside_compiled_code_is_reported_as_a_timeout(tmp_path):
    # the timer fires anywhere, numba kernels included, whose dispatcher then
    # raises SystemError; and libraries that catch ValueError must not eat it
    path = tmp_path / "big.stl"
    write_mesh(path, *ddg.icosphere(1.0, 5))
    batch.process_mesh_file(str(path))  # warm: the first call may load compiled kernels
    full = batch.process_mesh_file(str(path))
    assert full["status"] == "ok"
    rows = [batch.process_mesh_file(str(path), batch.BatchOptions(timeout=float(t)))
            for t in np.linspace(0.002, 0.5 * full["seconds"], 30)]
    assert all(r["status"] == "ok" or r["error_class"] == "BatchTimeout" for r in rows), \
        {(r["error_class"], r["error_message"][:60]) for r in rows}
    assert sum(r["error_class"] == "BatchTimeout" for r in rows) >= 15


def test_out_that_is_an_input_is_refused_before_anything_is_written(tmp_path, capsys):
    from ddgkit.cli import main

    mesh = tmp_path / "a.obj"
    write_mesh(mesh, *ddg.icosphere(1.0, 0))
    original = mesh.read_bytes()
    (tmp_path / "t.csv").write_text("not a mesh")
    os.link(mesh, tmp_path / "hard.csv")
    (tmp_path / "soft.csv").symlink_to(mesh)
    os.symlink(mesh, tmp_path / "j.csv.journal.jsonl")
    cases = {"t.csv": [mesh, tmp_path / "t.csv"], "hard.csv": [mesh], "soft.csv": [mesh],
             "j.csv": [mesh]}
    for out, inputs in cases.items():
        with pytest.raises(ParameterError, match="is the input file"):
            batch.run(inputs, executor="serial", out=tmp_path / out)
    assert main(["batch", str(mesh), "--out", str(tmp_path / "hard.csv"), "--serial"]) == 1
    assert "is the input file" in capsys.readouterr().err
    assert mesh.read_bytes() == original and (tmp_path / "t.csv").read_text() == "not a mesh"
    assert not (tmp_path / "t.csv.journal.jsonl").exists()
    assert not (tmp_path / "hard.csv.journal.jsonl").exists()


def test_names_on_the_terminal_are_printable(tmp_path, capsys, monkeypatch):
    import sys

    from ddgkit.cli import main

    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)  # the progress bar is for terminals

    d = tmp_path / "esc"
    d.mkdir()
    write_mesh(d / "a\x1b[2Jb.obj", *ddg.icosphere(1.0, 0))
    out = tmp_path / "r\x1b[31m.csv"
    assert main(["batch", str(d), "--out", str(out), "--serial"]) == 0
    got = capsys.readouterr()
    assert "a\\x1b" in got.err  # the progress line was drawn
    assert "\x1b" not in got.err and "\x1b" not in got.out
    assert "a\\x1b[2Jb.obj" in got.err and "r\\x1b[31m.csv" in got.out
    assert batch.read_results(out)[0]["path"] == str(d / "a\x1b[2Jb.obj")  # the table is exact


def test_cli_help_says_the_exit_code(capsys):
    from ddgkit.cli import main

    with pytest.raises(SystemExit):
        main(["batch", "--help"])
    assert "Exits with 1 when any file failed" in " ".join(capsys.readouterr().out.split())
