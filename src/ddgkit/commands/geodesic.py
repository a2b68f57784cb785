"""``ddgkit geodesic MESH``: geodesic distance from source vertices (SCOPE A8)."""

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
    check_outputs,
    check_vertices,
    mesh_label,
    plot_field,
    plot_points,
    read_input_arg,
    write_array,
)

__all__ = ["register", "run"]

METHODS = ("heat", "fmm", "dijkstra", "exact", "signed")


def _chain(text: str) -> list[int]:
    """``--curve 0,5,9``: a vertex chain (argparse type)."""
    try:
        chain = [int(tok) for tok in text.replace(" ", "").split(",") if tok != ""]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a comma-separated list of vertex indices") from None
    if len(chain) < 2:
        raise argparse.ArgumentTypeError(f"{text!r}: a curve needs at least two vertices")
    return chain


def register(sub: Any) -> argparse.ArgumentParser:
    """Add the ``geodesic`` subcommand to an argparse subparsers object.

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
    >>> args = parser.parse_args(["geodesic", "m.obj", "--source", "0", "--source", "5"])
    >>> args.source, args.method
    ([0, 5], 'heat')
    """
    p = sub.add_parser(
        "geodesic",
        help="geodesic distance from source vertices (heat method, fast marching, Dijkstra) "
        "or signed distance to curves (signed heat method)",
        description="Read a triangle mesh, compute the geodesic distance from the given "
        "source vertices and print a summary (largest distance, unreachable vertices, "
        "time). With -o, write one value per vertex (.npy, or .csv/.txt text; "
        "unreachable vertices are inf).",
    )
    add_mesh(p)
    p.add_argument("--source", type=int, action="append", default=None, metavar="I",
                   help="source vertex (repeat for several; default 0)")
    p.add_argument("--method", choices=METHODS, default="heat",
                   help="heat method (default), fast marching (fmm), Dijkstra on edges or the "
                   "exact polyhedral distance (exact)")
    p.add_argument("--t", "--time", dest="t", type=float, default=None,
                   help="heat method diffusion time (default: mean edge length squared)")
    p.add_argument("--boundary", choices=("neumann", "dirichlet", "average"),
                   default="neumann", help="heat method boundary condition (default neumann)")
    p.add_argument("--no-robust", dest="robust", action="store_false",
                   help="heat method: plain cotan operators instead of the robust ones")
    p.add_argument("--curve", type=_chain, action="append", default=None, metavar="I,J,...",
                   help="--method signed: a vertex chain along edges (repeat for several; "
                   "closed when the last vertex repeats the first); distance positive on "
                   "its left. --source vertices are added as unsigned point sources")
    p.add_argument("--refine", action="store_true",
                   help="heat method: operators on the intrinsic Delaunay refinement "
                        "(more accurate on irregular meshes, about 2-3x the precompute)")
    p.add_argument("--neighbors", type=int, default=30, metavar="K",
                   help="point clouds: neighbours of the local triangulations (default 30)")
    add_output(p, "write the distances here (.npy, .csv or .txt)")
    add_plot(p)
    add_reporting(p)
    p.set_defaults(func=run)
    return p




def _run_points(args: argparse.Namespace, rep: Reporter, P: np.ndarray) -> int:
    """``geodesic`` on a point cloud: the heat method on its tufted cover (SCOPE P3)."""
    from ..errors import ParameterError
    from ..geodesics import PointCloudHeatSolver

    if args.method != "heat":
        raise ParameterError(f"--method {args.method}: a point cloud has no edges or "
                             "triangles to march on; use --method heat", parameter="method")
    if getattr(args, "refine", False):
        raise ParameterError("--refine: a point cloud has no triangulation to refine",
                             parameter="refine")
    n = P.shape[0]
    sources = [0] if not args.source else [int(s) for s in args.source]
    for s in sources:
        if not 0 <= s < n:
            raise ParameterError(f"--source {s}: the point cloud has {n} points, numbered 0 "
                                 f"to {n - 1}", parameter="source", vertex=s)
    start = time.perf_counter()
    rep.step("computing the distance (heat method on the point cloud)")
    d = PointCloudHeatSolver(P, n_neighbors=args.neighbors, t=args.t).distance(sources)
    elapsed = time.perf_counter() - start
    fin = np.isfinite(d)
    far = float(d[fin].max()) if fin.any() else float("nan")
    mean = float(d[fin].mean()) if fin.any() else float("nan")
    lines = [
        f"{mesh_label(args.mesh)}: {n} points; method heat ({args.neighbors} neighbours); "
        f"sources {sources}",
        f"max distance {far:.10g}, mean {mean:.10g}, unreachable {int((~fin).sum())} "
        f"points; time {elapsed:.3f} s",
    ]
    if args.output is not None:
        write_array(args.output, d)
        lines.append(f"wrote {printable(args.output)}")
    if args.plot is not None:
        plot_points(args.plot, P, d, "distance_heat", rep, marks=list(sources))
        lines.append(f"picture {printable(args.plot)}")
    summary = {"mesh": args.mesh, "n_points": int(n), "method": "heat",
               "neighbors": int(args.neighbors), "sources": sources, "max_distance": far,
               "mean_distance": mean, "unreachable": int((~fin).sum()), "time_s": elapsed,
               "output": args.output, "plot": args.plot}
    return rep.done(summary, lines)


def run(args: argparse.Namespace) -> int:
    """Compute the distance, print the summary and write ``--output``.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of the ``geodesic`` subcommand.

    Returns
    -------
    int
        0 on success (a :class:`~ddgkit.errors.DDGError` propagates to the
        caller, which prints it and exits with 1).

    Examples
    --------
    >>> import argparse  # doctest: +SKIP
    >>> run(argparse.Namespace(mesh="spot.obj", source=[0], method="fmm", t=None,
    ...                        boundary="neumann", robust=True, triangulate=False,
    ...                        output=None))  # doctest: +SKIP
    """
    from ..errors import ParameterError
    from ..geodesics import dijkstra_distance, fast_marching_distance, heat_method_distance

    rep = Reporter("geodesic", args)
    check_outputs(args)
    m, P = read_input_arg(args, rep)  # validated once
    if m is None:
        assert P is not None
        return _run_points(args, rep, P)
    V, F = m.V, m.F
    curves = getattr(args, "curve", None) or []
    if curves and args.method != "signed":
        raise ParameterError("--curve: curves are sources of --method signed only",
                             parameter="curve")
    if args.method == "signed" and not curves and not args.source:
        raise ParameterError("--method signed needs a --curve (or --source points)",
                             parameter="curve")
    default = [] if args.method == "signed" else [0]
    sources = check_vertices(default if not args.source else list(args.source), m)
    for c in curves:
        check_vertices(c, m, flag="--curve")
    start = time.perf_counter()
    rep.step(f"computing the distance ({args.method})")
    refine = bool(getattr(args, "refine", False))
    if refine and args.method != "heat":
        raise ParameterError(f"--refine: only the heat method refines its triangulation, "
                             f"not --method {args.method}", parameter="refine")
    if args.method == "signed":
        from ..geodesics import signed_heat_distance

        d = signed_heat_distance(V, F, curves, points=sources or None, t=args.t)
    elif args.method == "heat":
        d = heat_method_distance(V, F, sources, t=args.t, robust=args.robust,
                                 boundary=args.boundary, refine=refine)
    elif args.method == "fmm":
        d = fast_marching_distance(V, F, sources)
    elif args.method == "exact":
        from ..geodesics import exact_geodesic_distance

        d = exact_geodesic_distance(V, F, sources)
    else:
        d = dijkstra_distance(V, F, sources)
    elapsed = time.perf_counter() - start
    fin = np.isfinite(d)
    far = float(d[fin].max()) if fin.any() else float("nan")
    mean = float(d[fin].mean()) if fin.any() else float("nan")
    lines = [
        f"{mesh_label(args.mesh)}: {V.shape[0]} vertices, {F.shape[0]} faces; "
        f"method {args.method}; sources {sources}",
        f"max distance {far:.10g}, mean {mean:.10g}, unreachable {int((~fin).sum())} "
        f"vertices; time {elapsed:.3f} s",
    ]
    if args.method == "signed":
        low = float(d[fin].min()) if fin.any() else float("nan")
        lines.insert(1, f"curves {len(curves)} ({sum(len(c) for c in curves)} vertices); "
                        f"min distance {low:.10g}, negative at {int((d < 0).sum())} vertices")
    if args.output is not None:
        write_array(args.output, d)
        lines.append(f"wrote {printable(args.output)}")
    if args.plot is not None:
        marks = list(sources) + sorted({v for c in curves for v in c})
        plot_field(args.plot, m, d, f"distance_{args.method}", rep, marks=marks)
        lines.append(f"picture {printable(args.plot)}")
    summary = {"mesh": args.mesh, "n_vertices": int(V.shape[0]), "n_faces": int(F.shape[0]),
               "method": args.method, "sources": sources, "max_distance": far,
               "mean_distance": mean, "unreachable": int((~fin).sum()), "time_s": elapsed,
               "output": args.output, "plot": args.plot}
    if args.method == "signed":
        summary["curves"] = curves
        summary["min_distance"] = float(d[fin].min()) if fin.any() else float("nan")
    return rep.done(summary, lines)
