"""``ddgkit batch``: summarise a collection of meshes into one table.

Exits with 1 when any file failed (its row says why), 0 when every row is ok.
"""

from __future__ import annotations

import argparse
import contextlib
from typing import Any

from .._text import printable
from ..errors import ParameterError


def register(sub: Any) -> argparse.ArgumentParser:
    """Add the ``batch`` subcommand to an argparse subparsers object.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers of the top-level parser.

    Returns
    -------
    argparse.ArgumentParser
    """
    p = sub.add_parser(
        "batch",
        help="summarise many meshes (topology, area, Gauss-Bonnet, curvature) into CSV/Parquet",
        description="Compute one summary row per mesh file. Failing files get an error row; "
        "rows are journaled as they finish so --resume continues an interrupted run (and "
        "retries the files whose worker process died). Exits with 1 when any file failed "
        "(its row says why), 0 when every row is ok.",
    )
    p.add_argument("paths", nargs="+", help="folder(s), glob pattern(s) or files")
    p.add_argument("--out", "-o", required=True, help="results.csv or results.parquet")
    p.add_argument("--resume", action="store_true", help="skip files already in the journal")
    p.add_argument(
        "--spectrum",
        type=int,
        default=0,
        metavar="K",
        help="add the first K non-zero Laplacian eigenvalues per mesh",
    )
    p.add_argument("--timeout", type=float, default=None, metavar="S", help="seconds per mesh")
    p.add_argument(
        "--max-faces",
        type=int,
        default=None,
        metavar="N",
        help="reject meshes with more faces (memory limit)",
    )
    where = p.add_mutually_exclusive_group()
    where.add_argument("--serial", action="store_true", help="run in this process")
    where.add_argument(
        "--workers", type=int, default=None, help="process-pool size (default: cores)"
    )
    where.add_argument(
        "--dask-local",
        type=int,
        default=None,
        metavar="N",
        help="start a dask LocalCluster with N workers",
    )
    where.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDR",
        help="connect to a dask scheduler, e.g. tcp://host:8786",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """Run the batch and print a one-line summary.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments.

    Returns
    -------
    int
        0 when every row is ok, 1 when any file failed (its row says why).
    """
    from .. import batch

    with contextlib.ExitStack() as stack:
        executor: Any
        if args.serial:
            executor = "serial"
        elif args.dask_local is not None or args.scheduler is not None:
            try:
                from distributed import Client, LocalCluster
            except ImportError:
                raise ParameterError(
                    "dask scheduling needs the dask extra: pip install 'ddgkit[dask]'",
                    parameter="scheduler",
                ) from None
            if args.scheduler is not None:
                client = stack.enter_context(Client(args.scheduler))
            else:
                if args.dask_local < 1:
                    raise ParameterError(
                        "--dask-local needs at least 1 worker", parameter="dask-local"
                    )
                cluster = stack.enter_context(
                    LocalCluster(
                        n_workers=args.dask_local,
                        threads_per_worker=1,
                        processes=True,
                        dashboard_address=None,
                    )
                )
                client = stack.enter_context(Client(cluster))
            executor = client
        else:
            if args.workers is not None and args.workers < 1:
                raise ParameterError("--workers must be at least 1", parameter="workers")
            executor = None  # ddgkit's worker processes: a dead one costs only its file
        rows = batch.run(
            args.paths,
            out=args.out,
            executor=executor,
            workers=args.workers,
            spectrum=args.spectrum,
            timeout=args.timeout,
            max_faces=args.max_faces,
            resume=args.resume,
            progress=not args.no_progress,
        )
    bad = sum(r["status"] != "ok" for r in rows)
    print(f"{len(rows)} meshes, {len(rows) - bad} ok, {bad} failed -> {printable(args.out)}")
    return 1 if bad else 0
