"""``ddgkit batch``: summarise a collection of meshes into one table.

Exits with 1 when any file failed (its row says why), 0 when every row is ok.
"""

from __future__ import annotations

import argparse
import contextlib
from typing import Any

from .._text import printable
from ..errors import ParameterError
from ._common import SPOT, Reporter, add_reporting, check_output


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
    p.add_argument("paths", nargs="*", default=[SPOT], metavar="PATH",
                   help="folder(s), glob pattern(s) or mesh files; 'spot' is the built-in cow "
                   "(default: spot)")
    p.add_argument("-o", "--output", "--out", dest="out", required=True, metavar="OUT",
                   help="write the table here (results.csv or results.parquet)")
    p.add_argument("--triangulate", action="store_true",
                   help="split polygon faces into triangles while reading (without it a "
                   "polygon mesh gets an error row)")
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
    add_reporting(p)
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
    from ..datasets import spot_path

    rep = Reporter("batch", args)
    check_output(args.out, (".csv", ".parquet"), args.paths)
    paths = [str(spot_path()) if p == SPOT else p for p in args.paths]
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
            paths,
            out=args.out,
            executor=executor,
            workers=args.workers,
            spectrum=args.spectrum,
            timeout=args.timeout,
            max_faces=args.max_faces,
            resume=args.resume,
            progress=rep.show_progress and not args.no_progress,
            triangulate=args.triangulate,
        )
    bad = sum(r["status"] != "ok" for r in rows)
    summary = {"n_meshes": len(rows), "ok": len(rows) - bad, "failed": bad,
               "output": args.out,
               "failures": [{"path": r["path"], "error_class": r["error_class"],
                             "error_message": r["error_message"]}
                            for r in rows if r["status"] != "ok"]}
    rep.done(summary, [f"{len(rows)} meshes, {len(rows) - bad} ok, {bad} failed -> "
                       f"{printable(args.out)}"])
    return 1 if bad else 0
