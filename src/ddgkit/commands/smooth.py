"""``ddgkit smooth MESH``: smooth or denoise a mesh (SCOPE A2, A4, A5, A6)."""

from __future__ import annotations

import argparse
import time
from typing import TYPE_CHECKING, Any

import numpy as np

from .._text import printable
from ..errors import ParameterError
from ._common import (
    Reporter,
    add_mesh,
    add_output,
    add_plot,
    add_reporting,
    check_output,
    check_outputs,
    mesh_label,
    plot_field,
    plot_points,
    read_input_arg,
)

if TYPE_CHECKING:
    from .. import Mesh

__all__ = ["register", "run", "METHODS"]

METHODS = ("implicit", "explicit", "mcf", "fairing", "bilateral", "l0")

#: CLI default of L0's lambda as a multiple of He and Schaefer's 0.02 l^2 gamma.
#: Mean face-normal error on fandisk (degrees; noise 0.05 / 0.1 / 0.2 / 0.3 mean
#: edge lengths along the normals): paper 0.80 / 2.95 / 15.6 / 25.3, x4 1.03 /
#: 1.25 / 1.9 / 7.0, x8 1.14 / 1.36 / 1.7 / 2.4 -- the paper's value fails above
#: 0.1 l, x8 is never far from the best.
L0_LAM_SCALE = 8.0
#: CLI default of the bilateral sigma_s in mean edge lengths. Same test, 3 passes:
#: adaptive (paper) 4.0 / 5.0 / 7.3 / 9.4, 0.1 l 1.4 / 2.1 / - / 9.4 (and 13.9
#: against 4.0 on the faces at sharp edges at 0.05 l noise, where the adaptive
#: choice blurs the creases more than the noise did).
BILATERAL_SIGMA_S = 0.1


def register(sub: Any) -> argparse.ArgumentParser:
    """Add the ``smooth`` subcommand to an argparse subparsers object.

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
    >>> args = parser.parse_args(["smooth", "m.obj", "--method", "l0", "-o", "out.obj"])
    >>> args.method, args.output
    ('l0', 'out.obj')
    """
    p = sub.add_parser(
        "smooth",
        help="smooth or denoise a mesh (Laplacian flows, fairing, bilateral, L0)",
        description="Read a triangle mesh, smooth or denoise its vertex positions and print "
        "a one-line summary; with -o, write the result (format from the extension). "
        "Defaults scale with the mean edge length l: dt = 0.1 l^2 (cotan) for implicit "
        "and mcf, half the stability limit for explicit, fairing weight 3 / l^4. The "
        "denoisers use settings measured to preserve features better than the papers' "
        "defaults (fandisk, normal noise of 0.05-0.3 l): bilateral sigma_s = 0.1 l "
        "(--adaptive-sigma-s for the paper's per-vertex choice) and L0 lambda = 8 x "
        "the paper's 0.02 l^2 x mean dihedral angle (--lam-scale 1 for the paper's).",
    )
    add_mesh(p)
    p.add_argument(
        "--method",
        choices=METHODS,
        default="implicit",
        help="implicit (default), explicit, mcf (mean-curvature flow), fairing, bilateral or l0",
    )
    p.add_argument("--dt", type=float, default=None, help="time step (implicit, explicit, mcf)")
    p.add_argument("--steps", type=int, default=5, help="number of steps (default 5)")
    p.add_argument(
        "--laplacian",
        choices=("cotan", "uniform"),
        default="cotan",
        help="operator for the flows and fairing (default cotan)",
    )
    p.add_argument(
        "--preserve-volume",
        action="store_true",
        help="flows: rescale to the initial enclosed volume (closed meshes)",
    )
    p.add_argument(
        "--conformalized",
        action="store_true",
        help="mcf: keep the stiffness matrix of the input (Kazhdan et al. 2012)",
    )
    p.add_argument("--weight", type=float, default=None, help="fairing fidelity weight")
    p.add_argument("--iterations", type=int, default=3, help="bilateral passes (default 3)")
    p.add_argument("--sigma-c", type=float, default=None, help="bilateral spatial scale")
    p.add_argument(
        "--sigma-s",
        type=float,
        default=None,
        help="bilateral height scale (default 0.1 x mean edge length)",
    )
    p.add_argument(
        "--adaptive-sigma-s",
        action="store_true",
        help="bilateral: the paper's per-vertex sigma_s (std of the neighbours' heights)",
    )
    p.add_argument("--rings", type=int, default=1, help="bilateral neighbourhood rings (default 1)")
    p.add_argument("--lam", type=float, default=None, help="L0 weight lambda (absolute)")
    p.add_argument(
        "--lam-scale",
        type=float,
        default=L0_LAM_SCALE,
        help=f"L0: without --lam, lambda = this x the paper's default (default {L0_LAM_SCALE:g})",
    )
    p.add_argument("--neighbors", type=int, default=30, metavar="K",
                   help="point clouds: neighbours of the local triangulations (default 30)")
    add_output(p, "write the smoothed mesh here (.obj, .off, .ply, .stl; for a point cloud "
               ".ply, .xyz or .npy)")
    add_plot(p)
    add_reporting(p)
    p.set_defaults(func=run)
    return p


def _mean_edge(m: Mesh) -> float:
    """Mean edge length of the view (its cached edge lengths); 1.0 without edges."""
    return float(m.edge_lengths.mean()) if m.edge_lengths.size else 1.0


def _run_points(args: argparse.Namespace, rep: Reporter, P: np.ndarray) -> int:
    """``smooth`` on a point cloud: implicit smoothing with the point-cloud Laplacian (P3)."""
    from ..io import write_points
    from ..pointcloud import k_nearest_neighbors
    from ..smoothing import point_cloud_smoothing

    if args.method != "implicit":
        raise ParameterError(f"--method {args.method}: on a point cloud only --method implicit "
                             "(the point-cloud Laplacian) is available", parameter="method")
    check_output(args.output, (".ply", ".xyz", ".npy"), [args.mesh])
    n = P.shape[0]
    # spacing: mean distance to the nearest neighbour (the cloud's "edge length")
    spacing = float(k_nearest_neighbors(P, 1).distances.mean()) if n > 1 else 1.0
    dt = args.dt if args.dt is not None else 0.1 * spacing * spacing
    rep.step("smoothing (implicit, point-cloud Laplacian)")
    start = time.perf_counter()
    U = point_cloud_smoothing(P, dt=dt, steps=args.steps, n_neighbors=args.neighbors)
    elapsed = time.perf_counter() - start
    moved = float(np.linalg.norm(U - P, axis=1).mean()) / spacing
    detail = f"dt {dt:.4g}, {args.steps} steps, point-cloud Laplacian ({args.neighbors} neighbours)"
    line = (f"{mesh_label(args.mesh)}: {n} points; smooth implicit ({detail}); mean "
            f"displacement {moved:.4g} point spacings; time {elapsed:.3f} s")
    if args.output is not None:
        rep.step(f"writing {printable(args.output)}")
        write_points(args.output, U)
        line += f"; wrote {printable(args.output)}"
    if args.plot is not None:
        shift = np.linalg.norm(U - P, axis=1)
        plot_points(args.plot, U, shift, "displacement", rep)
        line += f"; picture {printable(args.plot)}"
    summary = {"mesh": args.mesh, "n_points": int(n), "method": "implicit", "detail": detail,
               "mean_displacement_spacings": moved, "point_spacing": spacing,
               "time_s": elapsed, "output": args.output, "plot": args.plot}
    return rep.done(summary, [line])


def run(args: argparse.Namespace) -> int:
    """Smooth the mesh, print the summary and write ``--output``.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of the ``smooth`` subcommand.

    Returns
    -------
    int
        0 on success; a :class:`~ddgkit.errors.DDGError` (bad parameter,
        bad mesh) propagates to the caller, which exits with 1.

    Examples
    --------
    >>> run(argparse.Namespace(mesh="spot.obj", method="implicit"))  # doctest: +SKIP
    """
    from .. import denoise, smoothing
    from ..io import write_mesh

    rep = Reporter("smooth", args)
    check_outputs(args, (".obj", ".off", ".ply", ".stl", ".xyz", ".npy"))
    mesh, P = read_input_arg(args, rep)  # validated once
    if mesh is None:
        assert P is not None
        return _run_points(args, rep, P)
    check_output(args.output, (".obj", ".off", ".ply", ".stl"), [args.mesh])
    V, F = mesh.V, mesh.F
    rep.step(f"smoothing ({args.method})")
    lbar = _mean_edge(mesh)
    uniform = args.laplacian == "uniform"
    start = time.perf_counter()
    detail = ""
    m = args.method
    if m in ("implicit", "mcf"):
        dt = args.dt if args.dt is not None else (0.5 if uniform else 0.1 * lbar * lbar)
        if m == "implicit":
            U = smoothing.implicit_smoothing(
                V,
                F,
                dt=dt,
                steps=args.steps,
                laplacian=args.laplacian,
                preserve_volume=args.preserve_volume,
            )
        else:
            U = smoothing.mean_curvature_flow(
                V,
                F,
                dt=dt,
                steps=args.steps,
                laplacian=args.laplacian,
                conformalized=args.conformalized,
                preserve_volume=args.preserve_volume,
            )
        detail = f"dt {dt:.4g}, {args.steps} steps, {args.laplacian}"
    elif m == "explicit":
        dt = args.dt
        if dt is None:
            dt = 0.5 * smoothing.explicit_time_step_limit(V, F, laplacian=args.laplacian)
        U = smoothing.explicit_smoothing(
            V,
            F,
            dt=dt,
            steps=args.steps,
            laplacian=args.laplacian,
            preserve_volume=args.preserve_volume,
        )
        detail = f"dt {dt:.4g}, {args.steps} steps, {args.laplacian}"
    elif m == "fairing":
        w = args.weight if args.weight is not None else (3.0 if uniform else 3.0 / lbar**4)
        U = smoothing.fairing(V, F, weight=w, laplacian=args.laplacian)
        detail = f"weight {w:.4g}, {args.laplacian}"
    elif m == "bilateral":
        if args.sigma_s is not None:
            ss: float | None = args.sigma_s
        elif getattr(args, "adaptive_sigma_s", False):
            ss = None
        else:
            ss = BILATERAL_SIGMA_S * lbar
        U = denoise.bilateral_denoise(
            V,
            F,
            iterations=args.iterations,
            sigma_c=args.sigma_c,
            sigma_s=ss,
            rings=args.rings,
        )
        sdesc = "adaptive" if ss is None else f"{ss:.4g}"
        detail = f"{args.iterations} iterations, {args.rings} ring(s), sigma_s {sdesc}"
    elif m == "l0":
        lam = args.lam
        if lam is None:
            scale = getattr(args, "lam_scale", L0_LAM_SCALE)
            if not (np.isfinite(scale) and scale > 0):
                raise ParameterError(
                    f"`--lam-scale` must be positive, got {scale}", parameter="lam_scale"
                )
            lam = scale * denoise._paper_lambda(V, F)
        U, sched = denoise.l0_denoise(V, F, lam=lam, return_schedule=True)
        detail = f"lambda {sched.lam:.4g}, {sched.iterations} solves"
    else:  # pragma: no cover - argparse restricts the choices
        raise ParameterError(f"unknown method {m!r}", parameter="method")
    elapsed = time.perf_counter() - start
    shift = np.linalg.norm(U - V, axis=1)
    moved = float(shift.mean()) / lbar if shift.size else 0.0
    line = (
        f"{mesh_label(args.mesh)}: {V.shape[0]} vertices, {F.shape[0]} faces; smooth {m} "
        f"({detail}); mean displacement {moved:.4g} edge lengths; time {elapsed:.3f} s"
    )
    if args.output is not None:
        rep.step(f"writing {printable(args.output)}")
        write_mesh(args.output, U, F)
        line += f"; wrote {printable(args.output)}"
    if args.plot is not None:
        plot_field(args.plot, mesh.with_vertices(U), shift, "displacement", rep)
        line += f"; picture {printable(args.plot)}"
    summary = {"mesh": args.mesh, "n_vertices": int(V.shape[0]), "n_faces": int(F.shape[0]),
               "method": m, "detail": detail, "mean_displacement_edge_lengths": moved,
               "mean_edge_length": lbar, "time_s": elapsed,
               "output": args.output, "plot": args.plot}
    return rep.done(summary, [line])
