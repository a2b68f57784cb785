"""``ddgkit curve FILE``: measure a polyline and optionally smooth it.

Thesis chapter 2 (curves) and Sec. 4.1.1 (curve smoothing); issue 4, item 9.
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from .._text import printable
from ..curves import (
    CURVATURE_KINDS,
    curve_curvature,
    curve_edge_lengths,
    read_curve,
    smooth_curve,
    torsion,
    total_turning,
    turning_number,
    write_curve,
)
from ..errors import ParameterError
from ._common import Reporter, add_output, add_reporting, check_output

__all__ = ["register", "run"]


def register(sub: Any) -> argparse.ArgumentParser:
    """Add the ``curve`` subcommand to an argparse subparsers object.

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
    >>> parser.parse_args(["curve", "c.csv", "--closed"]).closed
    True
    """
    p = sub.add_parser(
        "curve",
        help="length, curvature and turning number of a polyline; Laplacian smoothing",
        description="Read a polyline (.csv/.txt: x y [z] per line, or .npy), print its "
        "length, total curvature, turning number (closed plane curves) and curvature "
        "range, and optionally smooth it by Laplacian flow and write the result.",
    )
    p.add_argument("file", metavar="FILE", help="curve file (.csv, .txt, .dat, .xyz or .npy)")
    p.add_argument("--closed", action="store_true", help="the last point joins the first")
    p.add_argument("--kind", choices=CURVATURE_KINDS, default="turning_angle_dual",
                   help="curvature variant for the printed range (default: turning_angle_dual)")
    p.add_argument("--smooth", choices=("implicit", "explicit"), default=None,
                   help="smooth by Laplacian flow with this time stepping")
    p.add_argument("--dt", type=float, default=None,
                   help="time step (length^2); explicit steps need dt <= h^2/2")
    p.add_argument("--steps", type=int, default=1, help="number of smoothing steps (default 1)")
    p.add_argument("--weights", choices=("uniform", "length"), default="uniform",
                   help="Laplacian edge weights (default uniform)")
    p.add_argument("--ends", choices=("fixed", "free"), default="fixed",
                   help="end condition of an open curve (default fixed)")
    p.add_argument("--preserve", choices=("length", "area"), default=None,
                   help="rescale after every step to keep the length or enclosed area")
    add_output(p, "write the smoothed curve here (required with --smooth)")
    p.add_argument("--plot", default=None, metavar="FILE.png",
                   help="also plot the curve coloured by its curvature (needs matplotlib)")
    add_reporting(p)
    p.set_defaults(func=run)
    return p


def _is_planar(P: np.ndarray) -> bool:
    if P.shape[1] == 2:
        return True
    z = P[:, 2]
    return float(np.ptp(z)) <= 1e-12 * (float(np.abs(P).max()) or 1.0)


def _summary(P: np.ndarray, closed: bool, kind: Any,
             facts: dict[str, Any] | None = None) -> list[str]:
    planar = _is_planar(P)
    P2 = P[:, :2] if planar else P
    facts = {} if facts is None else facts
    facts.update(n_points=int(P.shape[0]), planar=planar, closed=closed,
                 length=float(curve_edge_lengths(P, closed=closed).sum()))
    lines = [
        f"points: {P.shape[0]}  ({'plane' if planar else 'space'} curve, "
        f"{'closed' if closed else 'open'}, {P.shape[0] if closed else P.shape[0] - 1} edges)",
        f"length: {float(curve_edge_lengths(P, closed=closed).sum()):.10g}",
    ]
    turn = total_turning(P2, closed=closed)
    facts["total_curvature"] = float(turn)
    label = "total curvature (signed turning)" if planar else "total curvature (absolute)"
    lines.append(f"{label}: {turn:.10g} rad = {turn / (2 * np.pi):.10g} x 2pi")
    if closed and planar:
        facts["turning_number"] = int(turning_number(P2, closed=True))
        lines.append(f"turning number: {facts['turning_number']}")
    kappa = curve_curvature(P2, closed=closed, kind=kind)
    inner = kappa if closed else kappa[1:-1]
    if inner.size:
        facts["curvature_min"], facts["curvature_max"] = float(inner.min()), float(inner.max())
        unit = "rad" if kind == "turning_angle" else "1/length"
        lines.append(
            f"curvature ({kind}): min {inner.min():.10g}, max {inner.max():.10g} {unit}"
            + ("" if closed else "  (interior points)")
        )
    if not planar:
        tau = torsion(P, closed=closed)
        t_in = tau if closed else tau[1:-1]
        if t_in.size:
            facts["torsion_min"], facts["torsion_max"] = float(t_in.min()), float(t_in.max())
            lines.append(f"torsion: min {t_in.min():.10g}, max {t_in.max():.10g} 1/length")
    return lines


def run(args: argparse.Namespace) -> int:
    """Print the curve summary; smooth and write it when ``--smooth`` is given.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of the ``curve`` subcommand.

    Returns
    -------
    int
        0 on success. Bad input raises :class:`~ddgkit.errors.DDGError`,
        which ``ddgkit.cli.main`` turns into exit code 1.

    Raises
    ------
    ParameterError
        If ``--smooth`` is given without ``--dt`` or ``-o``, or ``-o``
        without ``--smooth``.
    CurveError
        If the file cannot be parsed or the curve is not regular.
    """
    rep = Reporter("curve", args)
    if args.smooth is None and args.output is not None:
        raise ParameterError(
            "-o/--output needs --smooth (nothing else is written)", parameter="output"
        )
    if args.smooth is not None:
        if args.dt is None:
            raise ParameterError("--smooth needs --dt", parameter="dt")
        if args.output is None:
            raise ParameterError("--smooth needs -o/--output OUT", parameter="output")
    check_output(args.output, None, [args.file])
    check_output(args.plot, (".png",), [args.file], flag="--plot")
    rep.step(f"reading {printable(args.file)}")
    P = read_curve(args.file)
    facts: dict[str, Any] = {"file": args.file, "kind": args.kind}
    lines = _summary(P, args.closed, args.kind, facts)
    summary: dict[str, Any] = {**facts, "output": args.output, "plot": args.plot}
    Q = P
    if args.smooth is not None:
        rep.step(f"smoothing ({args.smooth}, {args.steps} steps)")
        Q = smooth_curve(
            P,
            closed=args.closed,
            dt=args.dt,
            steps=args.steps,
            method=args.smooth,
            weights=args.weights,
            ends=args.ends,
            preserve=args.preserve,
        )
        write_curve(args.output, Q)
        lines.append(f"smoothed ({args.smooth}, dt={args.dt:g}, {args.steps} steps) -> "
                     f"{printable(args.output)}")
        after: dict[str, Any] = {}
        lines += ["  " + line for line in _summary(Q, args.closed, args.kind, after)[1:]]
        summary["smoothed"] = after
    if args.plot is not None:
        from ..render import plot_curve

        rep.step(f"plotting {printable(args.plot)}")
        plot_curve(Q, closed=args.closed, path=args.plot)
        lines.append(f"picture {printable(args.plot)}")
    return rep.done(summary, lines)
