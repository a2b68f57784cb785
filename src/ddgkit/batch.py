"""Batch processing of mesh collections, locally or on a Dask cluster.

``run(paths, executor=...)`` computes one summary row per mesh file and
writes the rows to a CSV or Parquet file. It is built for collections where
some files are broken and runs get interrupted:

* a file that fails to read or compute gets a row with ``status="error"``,
  the exception class and its message; it never stops the batch;
* every finished row is appended at once to a journal next to the output
  (``<out>.journal.jsonl``), so an interrupted run loses nothing, and
  ``resume=True`` skips the files the journal already holds (no repeats);
* the final table is written from the journal, sorted by path, so serial,
  process-pool and Dask runs give identical files (apart from the
  ``seconds`` column, which records each mesh's wall time).

Any :class:`concurrent.futures.Executor` works: ``executor="serial"`` runs
in this process, ``None`` (default) starts a process pool with one worker per
core, and a ``dask.distributed.Client`` (or its ``get_executor()``) sends the
work to a cluster.

Limits. ``max_faces`` rejects a mesh whose face count exceeds the limit
right after reading, before any geometry is computed (memory grows linearly
with the face count, so this is the memory cap). ``timeout`` (seconds) is
enforced with a timer signal where the task runs on a process's main thread
(serial runs and process pools); on thread-based workers (Dask workers run
tasks on threads) it is checked between the stages of the computation.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import csv
import glob
import json
import math
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ._validate import as_count, as_nonnegative
from .errors import DDGError, ParameterError

__all__ = ["BatchOptions", "find_mesh_files", "process_mesh_file", "run", "read_results"]

MESH_SUFFIXES = (".obj", ".off", ".ply", ".stl")


class BatchTimeout(DDGError):
    """Raised inside a worker when a mesh exceeds the per-mesh time limit."""


class MeshTooLarge(DDGError):
    """Raised when a mesh has more faces than ``max_faces``."""


@dataclass(frozen=True)
class BatchOptions:
    """Per-mesh settings sent to the workers (picklable)."""

    spectrum: int = 0
    """Number of Laplacian eigenvalues to add as columns ``eig_1..eig_k`` (0: none)."""
    timeout: float | None = None
    """Seconds allowed per mesh (None: no limit)."""
    max_faces: int | None = None
    """Largest face count accepted (None: no limit)."""
    triangulate: bool = False
    """Split polygon faces into triangles while reading (``read_mesh(triangulate=True)``)."""


def find_mesh_files(spec: str | os.PathLike[str] | Iterable[str | os.PathLike[str]]) -> list[str]:
    """Expand a folder, a glob pattern, a file, or a list of them into mesh paths.

    Parameters
    ----------
    spec : str or path or iterable of them
        A folder (searched recursively for .obj .off .ply .stl), a glob
        pattern (``**`` allowed), a single file, or a list mixing these.

    Returns
    -------
    paths : list of str
        Sorted, without duplicates.

    Raises
    ------
    ParameterError
        If nothing matches.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "a.obj").write_text("v 0 0 0")
    >>> [pathlib.Path(p).name for p in find_mesh_files(d)]
    ['a.obj']
    """
    items = [spec] if isinstance(spec, str | os.PathLike) else list(spec)
    found: set[str] = set()
    for item in items:
        s = os.fspath(item)
        p = Path(s)
        if p.is_dir():
            for q in p.rglob("*"):
                if q.is_file() and q.suffix.lower() in MESH_SUFFIXES:
                    found.add(str(q))
        elif p.is_file():
            found.add(str(p))
        else:
            for q in glob.glob(s, recursive=True):
                if Path(q).is_file():
                    found.add(q)
    if not found:
        raise ParameterError(f"no mesh files match {spec!r}", parameter="paths")
    return sorted(found)


@contextlib.contextmanager
def _time_limit(seconds: float | None) -> Iterator[Callable[[], None]]:
    """Enforce a wall-clock limit; yields a cooperative ``check()`` as well."""
    start = time.monotonic()

    def check() -> None:
        if seconds is not None and time.monotonic() - start > seconds:
            raise BatchTimeout(f"exceeded the time limit of {seconds:g} s")

    use_signal = (
        seconds is not None
        and hasattr(signal, "setitimer")
        and threading.current_thread() is threading.main_thread()
    )
    if not use_signal:
        yield check
        return

    def on_alarm(signum: int, frame: Any) -> None:
        raise BatchTimeout(f"exceeded the time limit of {seconds:g} s")

    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, float(seconds))  # type: ignore[arg-type]
    try:
        yield check
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, old)


def process_mesh_file(path: str, options: BatchOptions = BatchOptions()) -> dict[str, Any]:
    """Compute the summary row of one mesh file; never raises for a bad mesh.

    Parameters
    ----------
    path : str
        The mesh file.
    options : BatchOptions
        Spectrum size and limits.

    Returns
    -------
    row : dict
        ``path``, ``status`` ("ok" or "error"), ``error_class``,
        ``error_message``, the fields of :func:`ddgkit.summary.mesh_summary`
        (``None`` on error) and ``seconds``.

    Examples
    --------
    >>> from ddgkit.datasets import spot_path
    >>> row = process_mesh_file(str(spot_path()))
    >>> row["status"], row["n_faces"], row["genus"]
    ('ok', 5856, 0)
    """
    from ._mesh import Mesh
    from .io import read_mesh
    from .summary import mesh_summary, summary_fields

    start = time.perf_counter()
    row: dict[str, Any] = {"path": path, "status": "ok", "error_class": "", "error_message": ""}
    row.update(dict.fromkeys(summary_fields(options.spectrum)))
    try:
        with _time_limit(options.timeout) as check:
            V, F = read_mesh(path, triangulate=options.triangulate)
            if options.max_faces is not None and F.shape[0] > options.max_faces:
                raise MeshTooLarge(
                    f"{path}: {F.shape[0]} faces exceed the limit of {options.max_faces}"
                )
            check()
            m = Mesh(V, F)  # validated once; the summary reads its cached quantities
            row.update(mesh_summary(m, spectrum=options.spectrum, check=check))
    except (Exception, BatchTimeout) as exc:  # one bad mesh must not stop the batch
        row["status"] = "error"
        row["error_class"] = type(exc).__name__
        row["error_message"] = str(exc).splitlines()[0] if str(exc) else repr(exc)
        for k in summary_fields(options.spectrum):
            row[k] = None
    row["seconds"] = time.perf_counter() - start
    return row


class _SerialExecutor(cf.Executor):
    """Runs tasks in this process, one at a time (for ``executor="serial"``).

    :func:`run` does not submit to it: it calls the task in its own loop, so
    that each row reaches the journal as soon as it is computed.
    """

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future[Any]:
        fut: cf.Future[Any] = cf.Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # pragma: no cover - process_mesh_file catches
            fut.set_exception(exc)
        return fut


def _serial_results(todo: list[str], options: BatchOptions) -> Iterator[tuple[str, Any]]:
    for p in todo:
        yield p, process_mesh_file(p, options)


def _pooled_results(executor: Any, todo: list[str], options: BatchOptions
                    ) -> Iterator[tuple[str, Any]]:
    futures = {executor.submit(process_mesh_file, p, options): p for p in todo}
    for fut in cf.as_completed(futures):
        p = futures[fut]
        try:
            yield p, fut.result()
        except Exception as exc:  # a worker died (e.g. killed for memory)
            yield p, exc


def _journal_path(out: Path) -> Path:
    return out.with_name(out.name + ".journal.jsonl")


def _read_journal(journal: Path) -> dict[str, dict[str, Any]]:
    rows: dict[str, dict[str, Any]] = {}
    if not journal.exists():
        return rows
    with journal.open("r", encoding="utf-8") as fh:
        for line in fh:
            try:
                row = json.loads(line)
            except json.JSONDecodeError:  # a line cut short by an interruption
                continue
            if isinstance(row, dict) and "path" in row:
                rows[row["path"]] = row
    return rows


def _columns(spectrum: int) -> list[str]:
    from .summary import summary_fields

    return ["path", "status", "error_class", "error_message", *summary_fields(spectrum), "seconds"]


def _write_table(out: Path, rows: list[dict[str, Any]], columns: list[str]) -> None:
    tmp = out.with_name(out.name + ".tmp")
    if out.suffix.lower() == ".parquet":
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise ParameterError(
                "writing .parquet needs pyarrow: pip install 'ddgkit[batch]'", parameter="out"
            ) from None
        table = pa.table({c: [r.get(c) for r in rows] for c in columns})
        pq.write_table(table, tmp)
    else:
        with tmp.open("w", newline="", encoding="utf-8") as fh:
            w = csv.DictWriter(fh, fieldnames=columns, extrasaction="ignore")
            w.writeheader()
            for r in rows:
                w.writerow({c: ("" if r.get(c) is None else r.get(c)) for c in columns})
    os.replace(tmp, out)


def read_results(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """Read a table written by :func:`run` back as a list of row dicts.

    Parameters
    ----------
    path : str or path
        A ``.csv`` or ``.parquet`` file.

    Returns
    -------
    rows : list of dict
        CSV values come back as strings; Parquet values keep their types.

    Raises
    ------
    ParameterError
        For Parquet without pyarrow installed.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "r.csv"
    >>> _ = p.write_text("path,status\\na.obj,ok\\n")
    >>> read_results(p)
    [{'path': 'a.obj', 'status': 'ok'}]
    """
    p = Path(path)
    if p.suffix.lower() == ".parquet":
        try:
            import pyarrow.parquet as pq
        except ImportError:
            raise ParameterError("reading .parquet needs pyarrow", parameter="path") from None
        return pq.read_table(p).to_pylist()
    with p.open(newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _progress(done: int, total: int, path: str, status: str, stream: Any) -> None:
    width = 24
    filled = int(width * done / max(total, 1))
    bar = "#" * filled + "-" * (width - filled)
    name = os.path.basename(path)
    stream.write(f"\r[{bar}] {done}/{total} {status:5s} {name[:40]:40s}")
    if done == total:
        stream.write("\n")
    stream.flush()


def run(
    paths: str | os.PathLike[str] | Sequence[str | os.PathLike[str]],
    *,
    out: str | os.PathLike[str] | None = None,
    executor: Any = None,
    spectrum: int = 0,
    timeout: float | None = None,
    max_faces: int | None = None,
    resume: bool = False,
    progress: bool = False,
    triangulate: bool = False,
) -> list[dict[str, Any]]:
    """Summarise every mesh in a collection, one row per file.

    Parameters
    ----------
    paths : str, path or sequence
        Folder, glob pattern, file, or list of them (see :func:`find_mesh_files`).
    out : str or path, optional
        ``.csv`` or ``.parquet`` output. Rows are journaled to
        ``<out>.journal.jsonl`` as they finish.
    executor : concurrent.futures.Executor, dask Client, "serial" or None
        Where to run. ``None`` starts a process pool with one worker per core
        and shuts it down afterwards; an executor you pass is left running.
    spectrum : int
        Number of smallest non-zero Laplacian eigenvalues to add per mesh.
    timeout : float, optional
        Seconds per mesh (see the module notes).
    max_faces : int, optional
        Largest face count processed; larger meshes get an error row.
    resume : bool
        Skip files whose rows are already in the journal of ``out``.
    progress : bool
        Draw a progress bar on stderr.
    triangulate : bool
        Split polygon faces into triangles while reading (else a polygon
        mesh gets an error row).

    Returns
    -------
    rows : list of dict
        All rows (including resumed ones), sorted by path.

    Raises
    ------
    ParameterError
        On bad arguments or when nothing matches ``paths``.

    Examples
    --------
    >>> from ddgkit.datasets import spot_path
    >>> rows = run([spot_path()], executor="serial")
    >>> rows[0]["status"], rows[0]["euler_characteristic"]
    ('ok', 2)
    """
    files = find_mesh_files(paths)
    spectrum = as_count(spectrum, "spectrum")
    if timeout is not None:
        timeout = as_nonnegative(timeout, "timeout")
    if max_faces is not None:
        max_faces = as_count(max_faces, "max_faces", minimum=1)
    options = BatchOptions(spectrum=spectrum, timeout=timeout, max_faces=max_faces,
                           triangulate=bool(triangulate))
    out_path = Path(out) if out is not None else None
    if out_path is not None and out_path.suffix.lower() not in (".csv", ".parquet"):
        raise ParameterError("`out` must end in .csv or .parquet", parameter="out")
    journal = _journal_path(out_path) if out_path is not None else None
    done: dict[str, dict[str, Any]] = {}
    if journal is not None:
        if resume:
            done = {p: r for p, r in _read_journal(journal).items() if p in set(files)}
        elif journal.exists():
            journal.unlink()
    todo = [p for p in files if p not in done]

    own_pool = False
    if executor is None:
        executor = cf.ProcessPoolExecutor(max_workers=os.cpu_count() or 1)
        own_pool = True
    elif executor == "serial":
        executor = _SerialExecutor()
    elif hasattr(executor, "get_executor") and not isinstance(executor, cf.Executor):
        executor = executor.get_executor()  # dask.distributed.Client
    if not hasattr(executor, "submit"):
        raise ParameterError(
            "`executor` must be a concurrent.futures Executor", parameter="executor"
        )

    rows = dict(done)
    fh = journal.open("a", encoding="utf-8") if journal is not None else None
    try:
        results = (
            _serial_results(todo, options)
            if isinstance(executor, _SerialExecutor)
            else _pooled_results(executor, todo, options)
        )
        for i, (p, row) in enumerate(results, 1):
            if isinstance(row, Exception):
                exc = row
                row = {
                    "path": p,
                    "status": "error",
                    "error_class": type(exc).__name__,
                    "error_message": str(exc).splitlines()[0] if str(exc) else repr(exc),
                    "seconds": math.nan,
                }
            rows[p] = row
            if fh is not None:
                fh.write(json.dumps(row, allow_nan=True) + "\n")
                fh.flush()
                os.fsync(fh.fileno())
            if progress:
                _progress(len(done) + i, len(files), p, row["status"], sys.stderr)
    finally:
        if fh is not None:
            fh.close()
        if own_pool:
            executor.shutdown(wait=True, cancel_futures=True)
    ordered = [rows[p] for p in sorted(rows)]
    if out_path is not None:
        _write_table(out_path, ordered, _columns(spectrum))
    return ordered
