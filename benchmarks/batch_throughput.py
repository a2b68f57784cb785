"""Batch throughput of ``ddgkit.batch.run`` (issue 9): meshes per second.

Run (from the repository root)::

    python benchmarks/batch_throughput.py [--n-meshes 300] [--workers 1,2,4]
                                          [--repeats 2] [--no-dask] [--out benchmarks/results]

Generates a folder of small meshes in a temporary directory (icospheres of
1,280 and 5,120 faces and tori of 1,600-3,600 faces, jittered, scaled and
rotated so no two files are alike), written as OBJ with ``ddgkit.write_mesh``.
Then it times ``ddgkit.batch.run(folder, out=<tmp>.csv, executor=...)`` with

* ``"serial"`` (in this process: the baseline without any pool overhead);
* a ``concurrent.futures.ProcessPoolExecutor`` of 1, 2 and 4 workers, created
  for each run, so the time includes starting the workers and their
  ``import ddgkit`` (what a user of ``ddgkit batch`` pays);
* a ``dask.distributed.LocalCluster`` of 2 worker processes, 1 thread each;
  the cluster start is reported apart, since a cluster usually outlives one
  batch.

Writes ``<out>/batch_throughput.md`` and ``<out>/batch_throughput.json``.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import datetime as _dt
import json
import os
import platform
import sys
import tempfile
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

import ddgkit as ddg
from ddgkit import batch

warnings.filterwarnings("ignore")


def make_meshes(folder: Path, n: int, seed: int = 0) -> dict[str, Any]:
    rng = np.random.default_rng(seed)
    ico3 = ddg.icosphere(1.0, 3)
    ico4 = ddg.icosphere(1.0, 4)
    tori = [ddg.torus(2.0, 0.7, 40, 20), ddg.torus(2.0, 0.6, 60, 30)]
    bases = [ico3, ico4, *tori]
    faces = []
    for i in range(n):
        V, F = bases[i % len(bases)]
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        h = np.linalg.norm(V[F[0, 0]] - V[F[0, 1]])
        W = V + rng.normal(scale=0.05 * h, size=V.shape)
        W = rng.uniform(0.5, 2.0) * W @ Q.T + rng.normal(size=3)
        ddg.write_mesh(folder / f"mesh_{i:04d}.obj", W, F)
        faces.append(F.shape[0])
    return {"n_meshes": n, "faces_min": int(min(faces)), "faces_max": int(max(faces)),
            "faces_mean": float(np.mean(faces)), "faces_total": int(sum(faces))}


def time_run(folder: Path, executor: Any, out: Path) -> tuple[float, list[dict[str, Any]]]:
    t0 = time.perf_counter()
    rows = batch.run(str(folder), out=str(out), executor=executor)
    return time.perf_counter() - t0, rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n-meshes", type=int, default=300)
    ap.add_argument("--workers", default="1,2,4")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--no-dask", action="store_true")
    ap.add_argument("--out", default=str(Path(__file__).parent / "results"))
    args = ap.parse_args(argv)
    workers = [int(w) for w in args.workers.split(",")]
    cores = os.cpu_count() or 1

    results: list[dict[str, Any]] = []
    info: dict[str, Any] = {
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "cpu": platform.processor(), "cores": cores, "python": sys.version.split()[0],
        "numpy": np.__version__, "ddgkit": getattr(ddg, "__version__", None),
        "loadavg_at_start": os.getloadavg(),
    }
    try:
        with open("/proc/cpuinfo") as fh:
            info["cpu"] = next(ln.split(":", 1)[1].strip() for ln in fh
                               if ln.startswith("model name"))
    except (OSError, StopIteration):
        pass

    with tempfile.TemporaryDirectory(prefix="ddgkit-batch-") as tmp:
        folder = Path(tmp) / "meshes"
        folder.mkdir()
        t0 = time.perf_counter()
        info["meshes"] = make_meshes(folder, args.n_meshes)
        info["generate_seconds"] = time.perf_counter() - t0
        print(f"{args.n_meshes} meshes written in {info['generate_seconds']:.1f} s "
              f"({info['meshes']['faces_min']}-{info['meshes']['faces_max']} faces)", flush=True)

        def record(label: str, n_workers: int, make_executor, note: str = "") -> None:
            times: list[float] = []
            per_mesh: list[float] = []
            ok = err = 0
            for r in range(args.repeats):
                ex = make_executor()
                try:
                    dt, rows = time_run(folder, ex, Path(tmp) / f"out_{label}_{r}.csv")
                finally:
                    if isinstance(ex, cf.Executor):
                        ex.shutdown(wait=True)
                times.append(dt)
                per_mesh.append(float(np.nanmean([row.get("seconds") or np.nan for row in rows])))
                ok = sum(row["status"] == "ok" for row in rows)
                err = len(rows) - ok
            med = float(np.median(times))
            res = {"executor": label, "workers": n_workers, "times": times, "median": med,
                   "meshes_per_second": args.n_meshes / med,
                   "mean_seconds_per_mesh_in_worker": float(np.median(per_mesh)),
                   "ok": ok, "errors": err,
                   "oversubscribed": n_workers > cores, "note": note}
            results.append(res)
            print(f"  {label:28s} {med:7.2f} s  {res['meshes_per_second']:7.1f} meshes/s "
                  f"(ok {ok}, errors {err}; {1e3 * res['mean_seconds_per_mesh_in_worker']:.0f} "
                  "ms per mesh in the worker)", flush=True)

        # warm this process (lazy imports) so "serial" measures the work, not the imports
        batch.process_mesh_file(str(next(folder.glob("*.obj"))))
        record("serial (in process)", 1, lambda: "serial")
        for w in workers:
            record(f"process pool, {w} worker{'s' if w > 1 else ''}", w,
                   lambda w=w: cf.ProcessPoolExecutor(max_workers=w),
                   "includes worker start and import" + ("; oversubscribed" if w > cores else ""))
        if not args.no_dask:
            try:
                from dask.distributed import Client, LocalCluster
            except ImportError:
                print("  dask.distributed does not import: skipped", flush=True)
                info["dask"] = "not installed"
            else:
                import dask

                info["dask"] = dask.__version__
                t0 = time.perf_counter()
                cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
                client = Client(cluster)
                client.run(lambda: __import__("ddgkit") and None)  # warm the workers
                info["dask_cluster_start_seconds"] = time.perf_counter() - t0
                try:
                    record("dask LocalCluster, 2 workers", 2, lambda: client,
                           "cluster start excluded (reported apart); workers pre-imported ddgkit")
                finally:
                    client.close()
                    cluster.close()

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "batch_throughput.json").write_text(json.dumps({"machine": info, "results": results},
                                                          indent=1, default=str))
    m = info["meshes"]
    L = ["# Batch throughput of ddgkit.batch.run (issue 9)\n",
         f"Generated by `benchmarks/batch_throughput.py` on {info['date']}. "
         f"Machine: {info['cpu']}, {cores} cores, load average at start "
         f"{tuple(round(x, 2) for x in info['loadavg_at_start'])}"
         f" (shared machine), Python {info['python']}, numpy {info['numpy']}, ddgkit "
         f"{info['ddgkit']}, dask {info.get('dask')}.\n",
         f"Input: {m['n_meshes']} OBJ files ({m['faces_min']:,}-{m['faces_max']:,} faces, mean "
         f"{m['faces_mean']:,.0f}; icospheres and tori, jittered), one summary row each "
         "(`ddgkit.summary.mesh_summary`, spectrum 0), written to a CSV with its journal. "
         f"Median of {args.repeats} runs.\n",
         "| executor | workers | median wall time | meshes / s | speed-up vs serial | "
         "mean time per mesh inside the worker | note |",
         "|---|---:|---:|---:|---:|---:|---|"]
    base = results[0]["median"]
    for r in results:
        note = r["note"] + (" (more workers than the machine's cores)" if r["oversubscribed"]
                            else "")
        L.append(f"| {r['executor']} | {r['workers']} | {r['median']:.2f} s | "
                 f"{r['meshes_per_second']:.1f} | {base / r['median']:.2f} | "
                 f"{1e3 * r['mean_seconds_per_mesh_in_worker']:.0f} ms | {note} |")
    if "dask_cluster_start_seconds" in info:
        L.append(f"\nDask LocalCluster start (2 workers, incl. importing ddgkit on them): "
                 f"{info['dask_cluster_start_seconds']:.1f} s.")
    L.append(f"\nThe machine has {cores} cores, so 4 workers oversubscribe it; other jobs were "
             "running on it, so read speed-ups as a lower bound.")
    (out / "batch_throughput.md").write_text("\n".join(L) + "\n")
    print(f"wrote {out / 'batch_throughput.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
