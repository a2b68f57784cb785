"""``ddgkit path MESH``: a shortest geodesic path or loop by edge flips (FlipOut, V4/V5)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np

from .._text import printable
from ._common import (
    Reporter,
    add_mesh,
    add_output,
    add_plot,
    add_reporting,
    add_source,
    check_outputs,
    check_vertices,
    mesh_label,
    plot_overlay,
    read_mesh_arg,
)

__all__ = ["register", "run"]


def register(sub: Any) -> argparse.ArgumentParser:
    """Add the ``path`` subcommand to an argparse subparsers object.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers of the top-level parser.

    Returns
    -------
    argparse.ArgumentParser
        The new subparser (its ``func`` default is :func:`run`).

    Examples
    --------
    >>> import argparse
    >>> parser = argparse.ArgumentParser(prog="ddgkit")
    >>> p = register(parser.add_subparsers())
    >>> args = parser.parse_args(["path", "--source", "2", "--target", "7", "--via", "4"])
    >>> args.mesh, args.source, args.target, args.via, args.loop
    ('spot', 2, 7, [4], False)
    """
    p = sub.add_parser(
        "path",
        help="shortest geodesic path (or loop) between vertices, by edge flips",
        description="Read a triangle mesh, take the Dijkstra edge path from the source to the "
        "target (through the --via waypoints, in order) and straighten it into a locally "
        "shortest geodesic by intrinsic edge flips (FlipOut, Sharp and Crane 2020); print its "
        "length and number of points. With --loop the path closes back to the source and "
        "every vertex is free: the loop shortens to a closed geodesic. With -o, write the "
        "polyline's points (vertices and edge crossings; .npy, or .csv/.txt with three "
        "columns).",
    )
    add_mesh(p)
    add_source(p, "the start vertex")
    p.add_argument("--target", type=int, default=None, metavar="VERTEX",
                   help="the end vertex (default: the vertex farthest from the source "
                   "along edges); with --loop, one more vertex of the loop")
    p.add_argument("--via", type=int, action="append", default=[], metavar="VERTEX",
                   help="a waypoint between source and target (repeatable, in order)")
    p.add_argument("--loop", action="store_true",
                   help="a closed loop through source, the waypoints and target")
    add_output(p, "write the path points here (.npy, .csv or .txt; k x 3)")
    add_plot(p)
    add_reporting(p)
    p.set_defaults(func=run)
    return p


def _write(path: str, P: np.ndarray) -> None:
    if Path(path).suffix.lower() == ".npy":
        np.save(path, P)
    else:
        np.savetxt(path, P, fmt="%.17g", delimiter=",")


def run(args: argparse.Namespace) -> int:
    """Find the path, print the summary and write ``--output`` / ``--plot``.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of the ``path`` subcommand.

    Returns
    -------
    int
        0 on success (a :class:`~ddgkit.errors.DDGError` propagates to the
        caller, which prints it and exits with 1).
    """
    from ..geodesics import EdgeFlipGeodesicSolver, dijkstra_distance

    rep = Reporter("path", args)
    check_outputs(args)
    m = read_mesh_arg(args, rep)
    (src,) = check_vertices([args.source], m)
    via = check_vertices(list(args.via), m, flag="--via")
    if args.target is None:
        rep.step("choosing the farthest vertex")
        d = dijkstra_distance(m.V, m.F, src)
        tgt = int(np.argmax(np.where(np.isfinite(d), d, -1.0)))
    else:
        (tgt,) = check_vertices([args.target], m, flag="--target")
    start = time.perf_counter()
    rep.step("building the intrinsic triangulation")
    solver = EdgeFlipGeodesicSolver(m)
    rep.step("flipping edges")
    stops = [src, *via, tgt]
    if args.loop:
        res = solver.loop(stops)
    elif via:
        res = solver.path_through(stops)
    else:
        res = solver.path(src, tgt)
    elapsed = time.perf_counter() - start
    what = "loop" if args.loop else "path"
    lines = [
        f"{mesh_label(args.mesh)}: {m.n_vertices} vertices, {m.n_faces} faces; {what} "
        + " -> ".join(str(v) for v in stops) + (f" -> {src}" if args.loop else ""),
        f"length {res.length:.10g} through {len(res.points)} points "
        f"({len(res.vertices)} mesh vertices, {res.n_flips} flips"
        + ("" if res.is_geodesic else "; not straight everywhere: the path touches itself")
        + f"); time {elapsed:.3f} s",
    ]
    if args.output is not None:
        _write(args.output, res.points)
        lines.append(f"wrote {printable(args.output)}")
    if args.plot is not None:
        from ..render import path_segments

        plot_overlay(args.plot, m, f"the {what}", rep,
                     lines=path_segments(m.V, m.F, res.points),
                     line_color=(0.85, 0.1, 0.1), marks=stops)
        lines.append(f"picture {printable(args.plot)}")
    summary = {"mesh": args.mesh, "n_vertices": m.n_vertices, "n_faces": m.n_faces,
               "source": src, "target": tgt, "via": via, "loop": bool(args.loop),
               "length": float(res.length), "n_points": len(res.points),
               "vertices": [int(v) for v in res.vertices], "n_flips": res.n_flips,
               "is_geodesic": res.is_geodesic, "time_s": elapsed,
               "output": args.output, "plot": args.plot}
    return rep.done(summary, lines)
