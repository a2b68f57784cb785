"""``ddgkit logmap MESH``: the logarithmic map from a vertex by the vector heat method (V5)."""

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
    add_vector_heat,
    check_outputs,
    check_vertices,
    mesh_label,
    plot_overlay,
    read_mesh_arg,
    write_array,
)

__all__ = ["register", "run"]


def register(sub: Any) -> argparse.ArgumentParser:
    """Add the ``logmap`` subcommand to an argparse subparsers object.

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
    >>> args = parser.parse_args(["logmap", "m.obj", "--source", "3"])
    >>> args.source, args.strategy, args.texture
    (3, 'affine', 'checker')
    """
    p = sub.add_parser(
        "logmap",
        help="logarithmic map (geodesic polar coordinates) from a source vertex",
        description="Read a triangle mesh, compute the logarithmic map from the source "
        "vertex by the vector heat method (each vertex's 2D coordinates in the source's "
        "tangent basis: length = geodesic distance, direction = the initial direction of the "
        "geodesic) and print a summary. With -o, write two columns per vertex (.npy, or "
        ".csv/.txt text). --plot draws the map as a checkerboard (or polar) texture.",
    )
    add_mesh(p)
    add_source(p)
    p.add_argument("--strategy", choices=("affine", "heat_distance"), default="affine",
                   help="affine heat method (default) or directions with heat-method lengths")
    add_vector_heat(p)
    p.add_argument("--texture", choices=("checker", "polar"), default="checker",
                   help="--plot: checkerboard in the log map's coordinates (default) or hue by "
                   "angle with rings by radius")
    add_output(p, "write the coordinates here (.npy, .csv or .txt; n x 2)")
    add_plot(p)
    add_reporting(p)
    p.set_defaults(func=run)
    return p




def run(args: argparse.Namespace) -> int:
    """Compute the log map, print the summary and write ``--output`` / ``--plot``.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of the ``logmap`` subcommand.

    Returns
    -------
    int
        0 on success (a :class:`~ddgkit.errors.DDGError` propagates to the
        caller, which prints it and exits with 1).
    """
    from ..geodesics import VectorHeatSolver

    rep = Reporter("logmap", args)
    check_outputs(args)
    m = read_mesh_arg(args, rep)
    (src,) = check_vertices([args.source], m)
    start = time.perf_counter()
    rep.step("factorising the vector heat operators")
    solver = VectorHeatSolver(m, t=args.t, robust=args.robust)
    rep.step("computing the log map")
    z = solver.log_map(src, strategy=args.strategy)
    U = np.stack([z.real, z.imag], axis=1)
    elapsed = time.perf_counter() - start
    r = np.abs(z)
    far = float(r.max()) if r.size else 0.0
    lines = [
        f"{mesh_label(args.mesh)}: {m.n_vertices} vertices, {m.n_faces} faces; source {src}; "
        f"strategy {args.strategy}",
        f"largest radius {far:.10g}, mean {float(r.mean()):.10g}; time {elapsed:.3f} s",
    ]
    if args.output is not None:
        write_array(args.output, U)
        lines.append(f"wrote {printable(args.output)}")
    if args.plot is not None:
        plot_overlay(args.plot, m, "the log map", rep, texture=z, texture_style=args.texture,
                     marks=[src])
        lines.append(f"picture {printable(args.plot)}")
    summary = {"mesh": args.mesh, "n_vertices": m.n_vertices, "n_faces": m.n_faces,
               "source": src, "strategy": args.strategy, "max_radius": far,
               "mean_radius": float(r.mean()), "time_s": elapsed, "output": args.output,
               "plot": args.plot}
    return rep.done(summary, lines)
