"""``ddgkit curvature MESH``: per-vertex curvature to a file, and optionally a picture."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from .._text import printable
from .._validate import as_option
from ..errors import ParameterError
from ._common import (
    FIELDS,
    Reporter,
    add_mesh,
    add_output,
    add_plot,
    add_reporting,
    check_outputs,
    field_name,
    field_type,
    mesh_label,
    plot_field,
    read_mesh_arg,
)

#: the fields this command computes (names of :data:`ddgkit.commands._common.FIELDS`)
KINDS = {k: FIELDS[k] for k in ("gaussian_curvature", "mean_curvature", "k1", "k2",
                                "angle_defect", "integrated_mean_curvature")}

#: the estimators of ``--method``: the discrete operators (cotan H, angle-defect K, k1 and k2
#: from them), osculating jets (SCOPE K1) and normal-cycle measures (K2)
METHODS = ("cotan", "jet", "normal_cycle")
#: fields that only the discrete operators give (integrated over the dual cells)
_INTEGRATED = ("angle_defect", "integrated_mean_curvature")


def register(sub: Any) -> argparse.ArgumentParser:
    """Add the ``curvature`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers of the top-level parser.

    Returns
    -------
    argparse.ArgumentParser
    """
    p = sub.add_parser(
        "curvature",
        help="per-vertex Gaussian, mean or principal curvature of a mesh (.npy/.csv, --plot PNG)",
        description="Compute a per-vertex curvature (default: the built-in spot) and write it "
        "as .npy or .csv; --plot renders it as a PNG with a diverging colour map.",
    )
    add_mesh(p)
    p.add_argument("--field", "--kind", dest="field", type=field_type(KINDS),
                   default="mean_curvature",
                   metavar="FIELD", help=f"which curvature: {', '.join(KINDS)} (default "
                   "mean_curvature; the old names mean, gaussian, integrated_mean work too)")
    p.add_argument("--method", choices=METHODS, default="cotan",
                   help="estimator of the pointwise fields: cotan (default: cotan mean curvature, "
                   "angle defect, k1 and k2 from them), jet (osculating jets, Cazals-Pouget) or "
                   "normal_cycle (Cohen-Steiner-Morvan); jet and normal_cycle converge on "
                   "irregular meshes")
    add_output(p, "write one value per vertex here (.npy, .csv or .txt)")
    add_plot(p)
    add_reporting(p)
    p.set_defaults(func=run)
    return p


def compute(V: np.ndarray, F: np.ndarray, kind: str, method: str = "cotan") -> np.ndarray:
    """The per-vertex curvature named by ``kind`` (see :data:`KINDS`).

    Parameters
    ----------
    V : (n, 3) numpy.ndarray of float
        Vertex positions.
    F : (m, 3) numpy.ndarray of int
        Triangles.
    kind : str
        A key of :data:`KINDS` (or an older spelling such as ``"mean"``).
    method : {"cotan", "jet", "normal_cycle"}
        The estimator (:data:`METHODS`); ``"cotan"`` is each function's default.

    Returns
    -------
    values : (n,) numpy.ndarray of float64

    Raises
    ------
    ParameterError
        If ``method`` is unknown, or not ``"cotan"`` for an integrated field.
    """
    import ddgkit as ddg

    kind = field_name(kind)
    as_option(method, METHODS, "method")
    if method != "cotan" and kind in _INTEGRATED:
        raise ParameterError(
            f"--method {method}: {kind} is an integrated quantity of the discrete operators; "
            "choose a pointwise field (gaussian_curvature, mean_curvature, k1, k2)",
            parameter="method",
        )
    if method != "cotan":
        fit = ddg.jet_curvatures if method == "jet" else ddg.normal_cycle_curvatures
        c = fit(V, F)
        return {"gaussian_curvature": c.gaussian, "mean_curvature": c.mean,
                "k1": c.k1, "k2": c.k2}[kind]
    if kind == "gaussian_curvature":
        return ddg.gaussian_curvature(V, F)
    if kind == "mean_curvature":
        return ddg.mean_curvature(V, F)
    if kind in ("k1", "k2"):
        pc = ddg.principal_curvatures(V, F)
        return pc.k1 if kind == "k1" else pc.k2
    if kind == "angle_defect":
        return ddg.angle_defect(V, F)
    return ddg.integrated_mean_curvature(V, F)


def run(args: argparse.Namespace) -> int:
    """Compute, write, print a summary line.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments.

    Returns
    -------
    int
        0 on success.
    """
    rep = Reporter("curvature", args)
    check_outputs(args)
    m = read_mesh_arg(args, rep)  # validated once
    V, F = m.V, m.F
    method = getattr(args, "method", "cotan")
    rep.step(f"computing {args.field}" + (f" ({method})" if method != "cotan" else ""))
    u = compute(V, F, args.field, method)
    what, units = KINDS[args.field]
    if args.output is not None:
        if args.output.lower().endswith(".npy"):
            np.save(args.output, u)
        else:
            np.savetxt(args.output, u, fmt="%.17g", header=f"{what} ({units})")
    if args.plot is not None:
        plot_field(args.plot, m, u, args.field, rep)
    used = np.zeros(len(V), dtype=bool)
    used[F.ravel()] = True
    x = u[used]
    lo, med, hi = (float(x.min()), float(np.median(x)), float(x.max())) if x.size else (0.0,) * 3
    line = (f"{mesh_label(args.mesh)}: {args.field} ({what}, {units}"
            + (f", {method}" if method != "cotan" else "") + f"): min {lo:.6g}, "
            f"median {med:.6g}, max {hi:.6g}"
            + (f" -> {printable(args.output)}" if args.output else "")
            + (f", picture {printable(args.plot)}" if args.plot else ""))
    summary = {"mesh": args.mesh, "field": args.field, "method": method, "units": units,
               "n_vertices": m.n_vertices, "n_faces": m.n_faces,
               "min": lo, "median": med, "max": hi,
               "output": args.output, "plot": args.plot}
    return rep.done(summary, [line])
