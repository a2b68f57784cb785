"""``ddgkit trace MESH``: the straightest geodesic from a vertex (exponential map, V5)."""

from __future__ import annotations

import argparse
import time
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
    write_array,
)

__all__ = ["register", "run"]


def register(sub: Any) -> argparse.ArgumentParser:
    """Add the ``trace`` subcommand to an argparse subparsers object.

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
    >>> args = parser.parse_args(["trace", "--source", "2", "--angle", "0.5", "--length", "3"])
    >>> args.mesh, args.source, args.angle, args.length
    ('spot', 2, 0.5, 3.0)
    """
    p = sub.add_parser(
        "trace",
        help="trace the straightest geodesic from a vertex (exponential map)",
        description="Read a triangle mesh, walk the straightest geodesic from the source "
        "vertex in the given direction (angle in the source's tangent basis, "
        "counter-clockwise from its reference edge) for the given length, across faces, "
        "stopping at a boundary, and print a summary. With -o, write the path's points "
        "(start, every edge crossing, end; .npy, or .csv/.txt text with three columns).",
    )
    add_mesh(p)
    add_source(p, "the start vertex")
    p.add_argument("--angle", type=float, default=0.0, metavar="RAD",
                   help="direction in the source's tangent basis, radians (default 0)")
    p.add_argument("--length", type=float, default=None, metavar="L",
                   help="length to walk (units of the mesh; default half the bounding box "
                   "diagonal)")
    add_output(p, "write the path points here (.npy, .csv or .txt; k x 3)")
    add_plot(p)
    add_reporting(p)
    p.set_defaults(func=run)
    return p




def run(args: argparse.Namespace) -> int:
    """Trace the geodesic, print the summary and write ``--output`` / ``--plot``.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of the ``trace`` subcommand.

    Returns
    -------
    int
        0 on success (a :class:`~ddgkit.errors.DDGError` propagates to the
        caller, which prints it and exits with 1).
    """
    from ..errors import ParameterError
    from ..geodesics import GeodesicTracer

    rep = Reporter("trace", args)
    check_outputs(args)
    if not np.isfinite(args.angle):
        raise ParameterError(f"--angle {args.angle}: must be finite", parameter="angle")
    if args.length is not None and not (np.isfinite(args.length) and args.length > 0):
        raise ParameterError(f"--length {args.length}: must be positive", parameter="length")
    m = read_mesh_arg(args, rep)
    (src,) = check_vertices([args.source], m)
    length = args.length
    if length is None:
        used = np.unique(m.F)
        length = 0.5 * float(np.linalg.norm(np.ptp(m.V[used], axis=0)))
    start = time.perf_counter()
    rep.step("tracing the geodesic")
    tr = GeodesicTracer(m).trace(src, length * np.exp(1j * args.angle))
    elapsed = time.perf_counter() - start
    lines = [
        f"{mesh_label(args.mesh)}: {m.n_vertices} vertices, {m.n_faces} faces; source {src}, "
        f"angle {args.angle:.6g} rad, length {length:.6g}",
        f"walked {tr.length:.10g} through {len(tr.points)} points"
        + (" (stopped at the boundary)" if tr.hit_boundary else "")
        + f"; end point {np.array2string(tr.end_point, precision=6)} in face {tr.end_face}; "
        f"time {elapsed:.3f} s",
    ]
    if args.output is not None:
        write_array(args.output, tr.points)
        lines.append(f"wrote {printable(args.output)}")
    if args.plot is not None:
        from ..render import path_segments

        plot_overlay(args.plot, m, "the path", rep, lines=path_segments(m.V, m.F, tr.points),
                     line_color=(0.85, 0.1, 0.1), marks=[src])
        lines.append(f"picture {printable(args.plot)}")
    summary = {"mesh": args.mesh, "n_vertices": m.n_vertices, "n_faces": m.n_faces,
               "source": src, "angle": float(args.angle), "length": float(length),
               "length_walked": float(tr.length), "n_points": len(tr.points),
               "hit_boundary": bool(tr.hit_boundary), "end_face": int(tr.end_face),
               "end_point": [float(x) for x in tr.end_point], "time_s": elapsed,
               "output": args.output, "plot": args.plot}
    return rep.done(summary, lines)
