"""``ddgkit heat MESH``: heat diffusion from source vertices (SCOPE A7)."""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np

from .._text import printable
from ..errors import ParameterError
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
    read_mesh_arg,
    write_array,
)

__all__ = ["register", "run"]



def register(sub: Any) -> argparse.ArgumentParser:
    """Add the ``heat`` subcommand to an argparse subparsers object.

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
    >>> args = parser.parse_args(["heat", "m.obj", "--source", "3", "--time", "0.1"])
    >>> args.source, args.time, args.steps
    ([3], 0.1, 10)
    """
    p = sub.add_parser(
        "heat",
        help="heat diffusion on a mesh (backward Euler or spectral)",
        description="Read a triangle mesh, diffuse heat from an initial function (a unit "
        "of heat at the source vertices by default) up to --time, print a summary and, "
        "with -o, write the temperatures (.npy, .csv or .txt): the final ones, or with "
        "--series one row per time step.",
    )
    add_mesh(p)
    p.add_argument(
        "--source",
        type=int,
        action="append",
        default=None,
        metavar="V",
        help="source vertex (repeat for several; default 0)",
    )
    p.add_argument(
        "--time",
        type=float,
        default=None,
        help="final time (default: mean edge length squared x 10)",
    )
    p.add_argument("--steps", type=int, default=10, help="number of time steps (default 10)")
    p.add_argument(
        "--method",
        choices=("euler", "spectral"),
        default="euler",
        help="backward Euler (default) or the spectral solution",
    )
    p.add_argument("-k", type=int, default=100, help="spectral: number of modes (default 100)")
    p.add_argument(
        "--initial",
        choices=("delta", "indicator", "random"),
        default="delta",
        help="initial function at the sources (random: seeded noise everywhere)",
    )
    p.add_argument("--seed", type=int, default=0, help="seed for --initial random")
    p.add_argument("--series", action="store_true", help="write every time step, not just the last")
    add_output(p, "write the temperatures here (.npy, .csv or .txt)")
    add_plot(p)
    add_reporting(p)
    p.set_defaults(func=run)
    return p




def run(args: argparse.Namespace) -> int:
    """Diffuse, print the summary and write ``--output``.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of the ``heat`` subcommand.

    Returns
    -------
    int
        0 on success; a :class:`~ddgkit.errors.DDGError` (a source out of
        range, a negative time) propagates to the caller, which exits with 1.

    Examples
    --------
    >>> run(argparse.Namespace(mesh="spot.obj", source=[0]))  # doctest: +SKIP
    """
    from .. import heat

    rep = Reporter("heat", args)
    check_outputs(args)
    m = read_mesh_arg(args, rep)  # validated once
    V, F, n = m.V, m.F, m.n_vertices
    sources = check_vertices([0] if not args.source else list(args.source), m)
    if args.time is None:
        from .smooth import _mean_edge

        t = 10.0 * _mean_edge(m) ** 2
    else:
        t = args.time
    if not (np.isfinite(t) and t > 0):
        raise ParameterError(f"--time {t}: must be positive", parameter="time")
    if args.steps < 1:
        raise ParameterError(f"--steps {args.steps}: must be at least 1", parameter="steps")
    if args.initial == "delta":
        u0 = heat.delta_function(V, F, sources)
    elif args.initial == "indicator":
        u0 = heat.indicator_function(n, sources)
    else:
        u0 = heat.random_function(n, seed=args.seed)
    start = time.perf_counter()
    rep.step(f"diffusing heat ({args.method}, {args.steps} steps)")
    if args.method == "euler":
        series = heat.heat_diffusion(V, F, u0, t=t, steps=args.steps)
    else:
        times = np.linspace(0.0, t, args.steps + 1)
        series = heat.spectral_heat(V, F, u0, times=times, k=min(args.k, n))
    elapsed = time.perf_counter() - start
    a = m.vertex_areas
    u = series[-1]
    line = (
        f"{mesh_label(args.mesh)}: {n} vertices, {F.shape[0]} faces; heat {args.method} "
        f"to t = {t:.4g} "
        f"in {args.steps} steps from {args.initial} {sources if args.initial != 'random' else ''}"
        f"".rstrip()
        + f"; total heat {float(a @ u0):.6g} -> {float(a @ u):.6g}; "
        f"range [{float(u.min()):.4g}, {float(u.max()):.4g}]; time {elapsed:.3f} s"
    )
    if args.output is not None:
        rep.step(f"writing {printable(args.output)}")
        write_array(args.output, series if args.series else u)
        line += f"; wrote {printable(args.output)}"
    if args.plot is not None:
        plot_field(args.plot, m, u, "temperature", rep, marks=list(sources))
        line += f"; picture {printable(args.plot)}"
    summary = {"mesh": args.mesh, "n_vertices": n, "n_faces": int(F.shape[0]),
               "method": args.method, "time": t, "steps": args.steps, "initial": args.initial,
               "sources": sources if args.initial != "random" else [],
               "total_heat_initial": float(a @ u0), "total_heat_final": float(a @ u),
               "min": float(u.min()), "max": float(u.max()), "time_s": elapsed,
               "output": args.output, "plot": args.plot}
    return rep.done(summary, [line])
