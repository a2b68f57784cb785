"""``ddgkit transport MESH``: parallel transport of a tangent vector (vector heat, V5)."""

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
    """Add the ``transport`` subcommand to an argparse subparsers object.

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
    >>> args = parser.parse_args(["transport", "--source", "5", "--angle", "1.5"])
    >>> args.mesh, args.source, args.angle, args.magnitude
    ('spot', 5, 1.5, 1.0)
    """
    p = sub.add_parser(
        "transport",
        help="parallel transport of a tangent vector to every vertex (vector heat method)",
        description="Read a triangle mesh, transport the tangent vector at the source vertex "
        "(given by its angle in the source's tangent basis, counter-clockwise from the "
        "reference edge, and its magnitude) to every vertex along shortest geodesics by the "
        "vector heat method, and print a summary. With -o, write one 3D vector per vertex "
        "(.npy, or .csv/.txt text with three columns; 0 where nothing arrives).",
    )
    add_mesh(p)
    add_source(p)
    p.add_argument("--angle", type=float, default=0.0, metavar="RAD",
                   help="direction of the vector in the source's tangent basis, radians "
                   "counter-clockwise from its reference edge (default 0)")
    p.add_argument("--magnitude", type=float, default=1.0, metavar="M",
                   help="length of the vector (default 1)")
    add_vector_heat(p)
    add_output(p, "write the vectors here (.npy, .csv or .txt; n x 3)")
    add_plot(p)
    add_reporting(p)
    p.set_defaults(func=run)
    return p




def run(args: argparse.Namespace) -> int:
    """Transport the vector, print the summary and write ``--output`` / ``--plot``.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of the ``transport`` subcommand.

    Returns
    -------
    int
        0 on success (a :class:`~ddgkit.errors.DDGError` propagates to the
        caller, which prints it and exits with 1).
    """
    from ..errors import ParameterError
    from ..geodesics import VectorHeatSolver

    rep = Reporter("transport", args)
    check_outputs(args)
    for flag, x in (("--angle", args.angle), ("--magnitude", args.magnitude)):
        if not np.isfinite(x):
            raise ParameterError(f"{flag} {x}: must be finite", parameter=flag[2:])
    if not args.magnitude > 0:
        raise ParameterError(f"--magnitude {args.magnitude}: must be positive",
                             parameter="magnitude")
    m = read_mesh_arg(args, rep)
    (src,) = check_vertices([args.source], m)
    start = time.perf_counter()
    rep.step("factorising the vector heat operators")
    solver = VectorHeatSolver(m, t=args.t, robust=args.robust)
    rep.step("transporting")
    z = solver.transport(src, np.array([args.magnitude * np.exp(1j * args.angle)]))
    B = solver.bases
    X = z.real[:, None] * B.e1 + z.imag[:, None] * B.e2
    elapsed = time.perf_counter() - start
    reached = int(np.count_nonzero(np.abs(z) > 0))
    lines = [
        f"{mesh_label(args.mesh)}: {m.n_vertices} vertices, {m.n_faces} faces; source {src}, "
        f"angle {args.angle:.6g} rad, magnitude {args.magnitude:.6g}",
        f"transported to {reached} vertices; time {elapsed:.3f} s",
    ]
    if args.output is not None:
        write_array(args.output, X)
        lines.append(f"wrote {printable(args.output)}")
    if args.plot is not None:
        from ..render import tangent_arrows

        plot_overlay(args.plot, m, "the transported field", rep,
                     lines=tangent_arrows(m.V, m.F, X, count=150), marks=[src])
        lines.append(f"picture {printable(args.plot)}")
    summary = {"mesh": args.mesh, "n_vertices": m.n_vertices, "n_faces": m.n_faces,
               "source": src, "angle": float(args.angle), "magnitude": float(args.magnitude),
               "reached": reached, "time_s": elapsed, "output": args.output,
               "plot": args.plot}
    return rep.done(summary, lines)
