"""``ddgkit spectrum MESH``: the first Laplace-Beltrami eigenpairs (SCOPE A3)."""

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
    add_reporting,
    check_outputs,
    mesh_label,
    plot_field,
    plot_points,
    read_input_arg,
)

__all__ = ["register", "run"]

_OUT = (".npz", ".npy", ".csv", ".txt")


def register(sub: Any) -> argparse.ArgumentParser:
    """Add the ``spectrum`` subcommand to an argparse subparsers object.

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
    >>> _ = register(parser.add_subparsers())
    >>> parser.parse_args(["spectrum", "m.obj", "-k", "20"]).k
    20
    """
    p = sub.add_parser(
        "spectrum",
        help="first k eigenpairs of the Laplace-Beltrami operator",
        description="Read a triangle mesh, compute the k smallest eigenpairs of "
        "W phi = lambda A phi (shift-invert Lanczos), print the eigenvalues and, with -o, "
        "write them: .npz holds `values` (k,) and `vectors` (n, k); .npy, .csv or .txt "
        "hold the eigenvalues only.",
    )
    add_mesh(p)
    p.add_argument("-k", type=int, default=10, help="number of eigenpairs (default 10)")
    p.add_argument(
        "--mass",
        choices=("voronoi", "barycentric", "consistent"),
        default="voronoi",
        help="mass matrix (default voronoi)",
    )
    p.add_argument(
        "--laplacian",
        choices=("cotan", "uniform"),
        default="cotan",
        help="stiffness matrix (default cotan)",
    )
    p.add_argument("--neighbors", type=int, default=30, metavar="K",
                   help="point clouds: neighbours of the local triangulations (default 30)")
    add_output(p, "write here (.npz with vectors, or .npy/.csv/.txt values)")
    p.add_argument("--plot", default=None, metavar="FILE.png",
                   help="also render eigenfunction_1 (the first non-constant one) as a PNG")
    add_reporting(p)
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """Compute the eigenpairs, print the summary and write ``--output``.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of the ``spectrum`` subcommand.

    Returns
    -------
    int
        0 on success; a :class:`~ddgkit.errors.DDGError` (``k`` larger than
        the number of vertices) propagates to the caller, which exits with 1.

    Examples
    --------
    >>> run(argparse.Namespace(mesh="spot.obj", k=10))  # doctest: +SKIP
    """
    from ..spectral import LaplacianEigensolver

    rep = Reporter("spectrum", args)
    ext = Path(args.output).suffix.lower() if args.output is not None else None
    check_outputs(args, _OUT)
    m, P = read_input_arg(args, rep)  # validated once
    start = time.perf_counter()
    rep.step(f"computing {args.k} eigenpairs (shift-invert Lanczos)")
    if m is None:  # a point cloud: the tufted local-Delaunay Laplacian (SCOPE P3)
        from ..spectral import point_cloud_eigenpairs

        assert P is not None
        ep = point_cloud_eigenpairs(P, args.k, n_neighbors=args.neighbors)
        what = f"{P.shape[0]} points ({args.neighbors} neighbours)"
        counts = {"n_points": int(P.shape[0])}
    else:
        ep = LaplacianEigensolver(m, laplacian=args.laplacian, mass=args.mass).eigenpairs(args.k)
        what = f"{m.V.shape[0]} vertices, {m.F.shape[0]} faces"
        counts = {"n_vertices": int(m.V.shape[0]), "n_faces": int(m.F.shape[0])}
    elapsed = time.perf_counter() - start
    shown = ", ".join(f"{x:.6g}" for x in ep.values[:6]) + (", ..." if ep.values.size > 6 else "")
    line = (
        f"{mesh_label(args.mesh)}: {what}; "
        f"{ep.values.size} eigenvalues "
        f"[{shown}] (largest {float(ep.values[-1]):.6g}); time {elapsed:.3f} s"
    )
    if args.output is not None:
        rep.step(f"writing {printable(args.output)}")
        if ext == ".npz":
            np.savez(args.output, values=ep.values, vectors=ep.vectors)
        elif ext == ".npy":
            np.save(args.output, ep.values)
        else:
            np.savetxt(args.output, ep.values, fmt="%.17g")
        line += f"; wrote {printable(args.output)}"
    if args.plot is not None:
        j = 1 if ep.values.size > 1 else 0
        if m is not None:
            plot_field(args.plot, m, ep.vectors[:, j], f"eigenfunction_{j}", rep)
        else:
            assert P is not None
            plot_points(args.plot, P, ep.vectors[:, j], f"eigenfunction_{j}", rep)
        line += f"; picture {printable(args.plot)}"
    summary = {"mesh": args.mesh, **counts,
               "laplacian": args.laplacian if m is not None else "point_cloud",
               "mass": args.mass if m is not None else "lumped",
               "eigenvalues": [float(x) for x in ep.values], "time_s": elapsed,
               "output": args.output, "plot": args.plot}
    return rep.done(summary, [line])
