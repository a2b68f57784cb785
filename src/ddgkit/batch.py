"""Batch processing of mesh collections, locally or on a Dask cluster.

``run(paths, executor=...)`` computes one summary row per mesh file and
writes the rows to a CSV or Parquet file. It is built for collections where
some files are broken, workers get killed and runs get interrupted:

* every matching folder entry gets a row: a file that fails to read or
  compute, and an entry that is not a readable regular file (a dangling or
  looping link, a FIFO, a device, a folder named ``x.obj``), gets a row with
  ``status="error"``, the exception class and its message; it never stops
  the batch and never hangs it (nothing but a regular file is opened);
* every final row is appended at once to a journal next to the output
  (``<out>.journal.jsonl``), so an interrupted run loses nothing, and
  ``resume=True`` skips the files the journal already holds (no repeats);
* a row that failed for a reason outside the file (its worker process died,
  the executor broke) is not journaled, so ``resume=True`` tries it again;
* the final table is written from the rows, sorted by path, so serial,
  process-pool and Dask runs give identical files (apart from the
  ``seconds`` column, which records each mesh's wall time).

Where it runs. ``executor=None`` (default) starts ddgkit's own worker
processes (``workers`` of them, default one per core), each processing one
file at a time. When a worker dies (killed by the out-of-memory killer, a
crash in compiled code, ``kill -9``) only the file it was processing gets an
error row, of class ``WorkerDied``, naming the signal; a new worker takes its
place and the other files complete. The workers are started with the
platform's default :mod:`multiprocessing` start method. A worker exits within
a second of its parent's death (a thread polls :func:`os.getppid`; inside a
long compiled call that holds the interpreter lock, as soon as the call
returns), so killing the parent leaves no orphans. ``executor="serial"`` runs
in this process. Any
:class:`concurrent.futures.Executor` works too: a
:class:`~concurrent.futures.ProcessPoolExecutor` you pass is used as it is,
and when one of its workers dies it breaks, so every file still pending
gets a ``BrokenProcessPool`` row (retried by ``resume=True``). A
``dask.distributed.Client`` (or its ``get_executor()``) sends the work to a
cluster; there the scheduler itself re-runs the tasks of a lost worker (up
to its ``allowed-failures`` setting) and ddgkit sees only the final outcome.

Limits. ``max_faces`` rejects a mesh whose face count exceeds the limit
right after reading, before any geometry is computed (memory grows linearly
with the face count, so this is the memory cap). ``timeout`` (seconds) is
enforced with a timer signal where the task runs on a process's main thread
(serial runs, ddgkit's worker processes, process pools); on thread-based
workers (Dask workers run tasks on threads) it is checked between the stages
of the computation. Any error raised once the time limit has passed is reported as
a ``BatchTimeout``: the timer's exception can surface wrapped by compiled
code (a ``SystemError``) or by a library that catches it.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import csv
import glob
import json
import math
import multiprocessing
import multiprocessing.connection as mpc
import os
import signal
import stat
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Generator, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ._text import printable
from ._validate import as_count, as_nonnegative
from .errors import DDGError, FileFormatError, ParameterError

__all__ = ["BatchOptions", "find_mesh_files", "process_mesh_file", "run", "read_results"]

MESH_SUFFIXES = (".obj", ".off", ".ply", ".stl")


class BatchTimeout(DDGError):
    """A mesh exceeded the per-mesh time limit (the class named in its row)."""


class MeshTooLarge(DDGError):
    """Raised when a mesh has more faces than ``max_faces``."""


class WorkerDied(DDGError):
    """The worker process running a file died (the class named in its row; not journaled)."""


class _TimeUp(BaseException):
    """Raised by the timer signal; a BaseException so that no ``except Exception`` eats it."""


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


def _walk(folder: str) -> Iterator[str]:
    """Entries under ``folder`` named like mesh files, of any type, without recursion.

    Folders are descended with an explicit stack (any depth works); links to
    folders are not followed (as in :func:`os.walk`), so a link loop cannot
    make the walk endless. An unreadable subfolder is skipped.
    """
    stack = [folder]
    while stack:
        top = stack.pop()
        try:
            with os.scandir(top) as it:
                entries = list(it)
        except OSError:
            continue
        for entry in entries:
            if entry.name.lower().endswith(MESH_SUFFIXES):
                yield entry.path
            try:
                is_dir = entry.is_dir(follow_symlinks=False)
            except OSError:
                is_dir = False
            if is_dir:
                stack.append(entry.path)


def find_mesh_files(spec: str | os.PathLike[str] | Iterable[str | os.PathLike[str]]) -> list[str]:
    """Expand a folder, a glob pattern, a file, or a list of them into mesh paths.

    Every entry named like a mesh file is kept whatever it is (a dangling or
    looping link, a FIFO, a device, a folder named ``x.obj``), so that
    :func:`run` gives it a row that says why it cannot be read; nothing is
    opened here.

    Parameters
    ----------
    spec : str or path or iterable of them
        A folder (searched at any depth for .obj .off .ply .stl; links to
        folders are not followed), a glob pattern (``**`` allowed; it keeps
        the regular files it matches and the entries named like mesh files),
        a single path (kept even when it does not exist, so that its row
        says so), or a list mixing these.

    Returns
    -------
    paths : list of str
        Sorted, without duplicates.

    Raises
    ------
    ParameterError
        If the patterns match nothing, or a ``**`` pattern reaches folders deeper than
        :func:`glob.glob` can follow (pass the folder itself instead).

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
        if os.path.isdir(s):
            found.update(_walk(s))
        elif os.path.lexists(s) or not any(c in s for c in "*?["):
            found.add(s)  # a path named outright gets a row, even one saying it is missing
        else:
            try:
                matches = glob.glob(s, recursive=True)
            except RecursionError:
                raise ParameterError(
                    f"the pattern {printable(s)!r} reaches folders too deep for glob; "
                    "pass the folder itself", parameter="paths"
                ) from None
            found.update(q for q in matches
                         if q.lower().endswith(MESH_SUFFIXES) or os.path.isfile(q))
    if not found:
        raise ParameterError(f"no mesh files match {spec!r}", parameter="paths")
    return sorted(found)


_FILE_KINDS = (
    (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def _check_regular_file(path: str) -> None:
    """Raise, naming the reason, unless ``path`` is (a link to) a regular file.

    Called before the file is opened: opening a FIFO would wait for a writer
    and a device such as ``/dev/zero`` never ends.
    """
    try:
        st = os.stat(path)
    except FileNotFoundError:
        if os.path.islink(path):
            raise FileFormatError(
                f"{path}: dangling symbolic link to {os.readlink(path)!r}", path=path
            ) from None
        raise
    if stat.S_ISDIR(st.st_mode):
        raise FileFormatError(f"{path}: is a folder, not a mesh file", path=path)
    if not stat.S_ISREG(st.st_mode):
        kind = next((k for test, k in _FILE_KINDS if test(st.st_mode)), "not a regular file")
        raise FileFormatError(f"{path}: is {kind}, not a mesh file", path=path)


@contextlib.contextmanager
def _time_limit(seconds: float | None) -> Iterator[Callable[[], None]]:
    """Enforce a wall-clock limit; yields a cooperative ``check()`` as well.

    The timer raises :class:`_TimeUp`, which the caller reports as a timeout
    (so does any error caught once the limit has passed; see the module notes).
    """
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
        raise _TimeUp

    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, float(seconds))  # type: ignore[arg-type]
    try:
        yield check
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, old)


def _message(exc: BaseException) -> str:
    text = str(exc)
    return text.splitlines()[0] if text.strip() else repr(exc)


def process_mesh_file(path: str, options: BatchOptions = BatchOptions()) -> dict[str, Any]:
    """Compute the summary row of one mesh file; never raises for a bad mesh.

    Parameters
    ----------
    path : str
        The mesh file. Anything but (a link to) a regular file gets an error
        row without being opened.
    options : BatchOptions
        Spectrum size and limits.

    Returns
    -------
    row : dict
        ``path``, ``status`` ("ok" or "error"), ``error_class``,
        ``error_message``, the fields of :func:`ddgkit.summary.mesh_summary`
        (``None`` on error) and ``seconds``. An error once the time limit
        has passed is reported as ``BatchTimeout``.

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
            _check_regular_file(path)
            V, F = read_mesh(path, triangulate=options.triangulate)
            if options.max_faces is not None and F.shape[0] > options.max_faces:
                raise MeshTooLarge(
                    f"{path}: {F.shape[0]} faces exceed the limit of {options.max_faces}"
                )
            check()
            m = Mesh(V, F)  # validated once; the summary reads its cached quantities
            row.update(mesh_summary(m, spectrum=options.spectrum, check=check))
    except (Exception, _TimeUp) as exc:  # one bad mesh must not stop the batch
        timed_out = isinstance(exc, _TimeUp) or (
            options.timeout is not None and time.perf_counter() - start >= options.timeout
        )
        if timed_out:  # whatever the timer's exception became on its way up
            exc = BatchTimeout(f"exceeded the time limit of {options.timeout:g} s")
        row["status"] = "error"
        row["error_class"] = type(exc).__name__
        row["error_message"] = _message(exc)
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


#: what the three ways of running yield: (path, row dict or the executor's exception)
_Rows = Generator[tuple[str, Any], None, None]


def _serial_results(todo: list[str], options: BatchOptions) -> _Rows:
    for p in todo:
        yield p, process_mesh_file(p, options)


def _pooled_results(executor: Any, todo: list[str], options: BatchOptions
                    ) -> _Rows:
    futures = {executor.submit(process_mesh_file, p, options): p for p in todo}
    for fut in cf.as_completed(futures):
        p = futures[fut]
        try:
            yield p, fut.result()
        except Exception as exc:  # the executor failed, not the file: process_mesh_file catches
            yield p, exc


#: seconds between a worker's checks that its parent is still alive
_PARENT_POLL = 0.2


def _exit_with_parent() -> None:
    """End this process soon after its parent dies (a thread polls :func:`os.getppid`)."""
    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(_PARENT_POLL)
        os._exit(1)  # an orphan: nobody reads its rows any more

    threading.Thread(target=watch, name="ddgkit-parent-watch", daemon=True).start()


def _worker_main(conn: Any, options: BatchOptions) -> None:
    """Body of a worker process: receive a path, send back its row, until ``None``."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is for the parent to handle
    _exit_with_parent()
    while True:
        try:
            path = conn.recv()
        except EOFError:
            return
        if path is None:
            return
        conn.send(process_mesh_file(path, options))


class _Worker:
    """One worker process, the parent's end of its pipe and the file it is processing."""

    def __init__(self, ctx: Any, options: BatchOptions) -> None:
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(target=_worker_main, args=(child, options),
                                   name="ddgkit-batch-worker", daemon=True)
        self.process.start()
        child.close()
        self.path: str | None = None

    def take(self, queue: deque[str]) -> None:
        """Send the next file of ``queue``, if any, to this (idle) worker."""
        if queue:
            self.path = queue.popleft()
            with contextlib.suppress(OSError):  # a dead worker: its sentinel tells the loop
                self.conn.send(self.path)

    def death(self, options: BatchOptions) -> WorkerDied:
        """The error of the file this worker was processing when it died."""
        self.process.join(timeout=5)
        code = self.process.exitcode
        if code is None:
            how = "stopped answering"
        elif code < 0:
            try:
                how = f"was killed by {signal.Signals(-code).name}"
            except ValueError:
                how = f"was killed by signal {-code}"
        else:
            how = f"exited with code {code}"
        limit = (f"the memory limit was max_faces={options.max_faces}"
                 if options.max_faces is not None else "no memory limit (max_faces) was set")
        return WorkerDied(
            f"{self.path}: the worker process {how} while processing this file ({limit})",
            path=self.path,
        )


def _stop(workers: list[_Worker]) -> None:
    for w in workers:
        if w.path is None:  # idle: let it finish cleanly
            with contextlib.suppress(OSError):
                w.conn.send(None)
        else:  # busy: only an interruption stops a run with files in flight
            w.process.terminate()
    for w in workers:
        w.process.join(timeout=5)
        if w.process.exitcode is None:
            w.process.kill()
            w.process.join()
        w.conn.close()


def _worker_results(n: int, todo: list[str], options: BatchOptions
                    ) -> _Rows:
    """Rows from ``n`` worker processes of ddgkit's own, one file in flight per worker.

    A worker that dies is replaced; the file it was processing comes back as a
    :class:`WorkerDied` error (so the caller knows it is not the file's fault).
    """
    ctx = multiprocessing.get_context()
    queue = deque(todo)
    workers = [_Worker(ctx, options) for _ in range(min(n, len(queue)))]
    try:
        for w in workers:
            w.take(queue)
        while any(w.path is not None for w in workers):
            ready = mpc.wait([h for w in workers if w.path is not None
                              for h in (w.conn, w.process.sentinel)])
            for i, w in enumerate(workers):
                if w.path is None or (w.conn not in ready and w.process.sentinel not in ready):
                    continue
                path = w.path
                try:
                    result: Any = w.conn.recv()
                except (EOFError, OSError):
                    result = w.death(options)
                w.path = None
                if not w.process.is_alive():
                    w.process.join()
                    w.conn.close()
                    workers[i] = w = _Worker(ctx, options)
                yield path, result
                w.take(queue)
    finally:
        _stop(workers)


def _journal_path(out: Path) -> Path:
    return out.with_name(out.name + ".journal.jsonl")


def _check_not_an_input(out: Path, files: list[str]) -> None:
    """Refuse an output (or its journal or temporary file) that is an input, also via a link."""
    written = {}
    for target in (out, _journal_path(out), out.with_name(out.name + ".tmp")):
        with contextlib.suppress(OSError):
            st = os.stat(target)
            written[(st.st_dev, st.st_ino)] = target
    if not written:
        return
    for f in files:
        try:
            st = os.stat(f)
        except OSError:
            continue
        target = written.get((st.st_dev, st.st_ino))
        if target is not None:
            raise ParameterError(
                f"the output {printable(target)!r} is the input file {printable(f)!r}; "
                "choose another `out`", parameter="out", path=f,
            )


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
    name = printable(os.path.basename(path))
    stream.write(f"\r[{bar}] {done}/{total} {status:5s} {name[:40]:40s}")
    if done == total:
        stream.write("\n")
    stream.flush()


def run(
    paths: str | os.PathLike[str] | Sequence[str | os.PathLike[str]],
    *,
    out: str | os.PathLike[str] | None = None,
    executor: Any = None,
    workers: int | None = None,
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
        ``.csv`` or ``.parquet`` output. Final rows are journaled to
        ``<out>.journal.jsonl`` as they finish. An output (or journal) that
        is one of the input files, also through a hard or symbolic link, is
        refused before anything is written.
    executor : concurrent.futures.Executor, dask Client, "serial" or None
        Where to run. ``None`` starts ddgkit's own worker processes (a dead
        worker costs only the file it was processing and is replaced; see the
        module notes) and stops them afterwards; an executor you pass is left
        running.
    workers : int, optional
        Number of worker processes when ``executor`` is None (default: one
        per core).
    spectrum : int
        Number of smallest non-zero Laplacian eigenvalues to add per mesh.
    timeout : float, optional
        Seconds per mesh (see the module notes).
    max_faces : int, optional
        Largest face count processed; larger meshes get an error row.
    resume : bool
        Skip files whose rows are already in the journal of ``out``. Files
        that failed for a reason outside the file (``WorkerDied``, a broken
        executor) are not journaled, so they are tried again.
    progress : bool
        Draw a progress bar on stderr.
    triangulate : bool
        Split polygon faces into triangles while reading (else a polygon
        mesh gets an error row).

    Returns
    -------
    rows : list of dict
        All rows (including resumed ones), sorted by path; a row whose
        ``status`` is not ``"ok"`` says why in ``error_class`` and
        ``error_message`` (the ``ddgkit batch`` command exits with 1 when
        there is any).

    Raises
    ------
    ParameterError
        On bad arguments, when nothing matches ``paths``, or when ``out`` is
        an input file.

    Examples
    --------
    >>> from ddgkit.datasets import spot_path
    >>> rows = run([spot_path()], executor="serial")
    >>> rows[0]["status"], rows[0]["euler_characteristic"]
    ('ok', 2)
    """
    from .summary import summary_fields

    files = find_mesh_files(paths)
    spectrum = as_count(spectrum, "spectrum")
    if timeout is not None:
        timeout = as_nonnegative(timeout, "timeout")
    if max_faces is not None:
        max_faces = as_count(max_faces, "max_faces", minimum=1)
    if workers is not None:
        workers = as_count(workers, "workers", minimum=1)
        if executor is not None:
            raise ParameterError("`workers` applies only when `executor` is None",
                                 parameter="workers")
    options = BatchOptions(spectrum=spectrum, timeout=timeout, max_faces=max_faces,
                           triangulate=bool(triangulate))
    out_path = Path(out) if out is not None else None
    if out_path is not None and out_path.suffix.lower() not in (".csv", ".parquet"):
        raise ParameterError("`out` must end in .csv or .parquet", parameter="out")
    if out_path is not None:
        _check_not_an_input(out_path, files)
    if executor == "serial":
        executor = _SerialExecutor()
    elif hasattr(executor, "get_executor") and not isinstance(executor, cf.Executor):
        executor = executor.get_executor()  # dask.distributed.Client
    if executor is not None and not hasattr(executor, "submit"):
        raise ParameterError(
            "`executor` must be a concurrent.futures Executor", parameter="executor"
        )
    journal = _journal_path(out_path) if out_path is not None else None
    done: dict[str, dict[str, Any]] = {}
    if journal is not None:
        if resume:
            done = {p: r for p, r in _read_journal(journal).items() if p in set(files)}
        elif journal.exists():
            journal.unlink()
    todo = [p for p in files if p not in done]

    if executor is None:
        results = _worker_results(workers or os.cpu_count() or 1, todo, options)
    elif isinstance(executor, _SerialExecutor):
        results = _serial_results(todo, options)
    else:
        results = _pooled_results(executor, todo, options)
    rows = dict(done)
    fh = journal.open("a", encoding="utf-8") if journal is not None else None
    try:
        for i, (p, row) in enumerate(results, 1):
            final = not isinstance(row, Exception)
            if not final:  # the worker or executor failed, not the file: not journaled
                row = {"path": p, "status": "error", "error_class": type(row).__name__,
                       "error_message": _message(row),
                       **dict.fromkeys(summary_fields(spectrum)), "seconds": math.nan}
            rows[p] = row
            if fh is not None and final:
                fh.write(json.dumps(row, allow_nan=True) + "\n")
                fh.flush()
                os.fsync(fh.fileno())
            if progress:
                _progress(len(done) + i, len(files), p, row["status"], sys.stderr)
    finally:
        if fh is not None:
            fh.close()
        results.close()
    ordered = [rows[p] for p in sorted(rows)]
    if out_path is not None:
        _write_table(out_path, ordered, _columns(spectrum))
    return ordered
