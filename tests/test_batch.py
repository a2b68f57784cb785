"""Tests for ddgkit.batch: serial, process pool and a real dask cluster agree; resume works."""

from __future__ import annotations

import concurrent.futures as cf
import json
import signal
import subprocess
import sys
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


@pytest.mark.filterwarnings("ignore")  # dask's own start-up chatter is not ours to police
def test_real_dask_local_cluster_agrees(collection, tmp_path):
    distributed = pytest.importorskip("distributed")
    serial = batch.run(collection, executor="serial")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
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
