"""``ddgkit curvature MESH``: per-vertex curvature to a file, and optionally a picture."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ParameterError

#: --kind -> (what it is, units)
KINDS = {
    "gaussian": ("pointwise Gaussian curvature K = angle defect / Voronoi area", "1/length^2"),
    "mean": ("pointwise mean curvature H (cotan, signed by the outward normal)", "1/length"),
    "k1": ("maximum principal curvature", "1/length"),
    "k2": ("minimum principal curvature", "1/length"),
    "angle_defect": ("integrated Gaussian curvature (angle defect)", "radians"),
    "integrated_mean": ("integrated mean curvature 1/4 sum l phi", "length"),
}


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
    p.add_argument("mesh", nargs="?", default=None, help="mesh file (default: built-in spot)")
    p.add_argument("--kind", choices=sorted(KINDS), default="mean", help="which curvature")
    p.add_argument("-o", "--out", default=None, help="output .npy or .csv (one value per vertex)")
    p.add_argument("--plot", default=None, metavar="PNG", help="also render a picture")
    p.add_argument("--triangulate", action="store_true", help="fan-triangulate polygons")
    p.set_defaults(func=run)
    return p


def compute(V: np.ndarray, F: np.ndarray, kind: str) -> np.ndarray:
    """The per-vertex curvature named by ``kind`` (see :data:`KINDS`).

    Parameters
    ----------
    V : (n, 3) numpy.ndarray of float
        Vertex positions.
    F : (m, 3) numpy.ndarray of int
        Triangles.
    kind : str
        A key of :data:`KINDS`.

    Returns
    -------
    values : (n,) numpy.ndarray of float64
    """
    import ddgkit as ddg

    if kind == "gaussian":
        return ddg.gaussian_curvature(V, F)
    if kind == "mean":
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
    from .. import Mesh
    from ..datasets import spot_path
    from ..io import read_mesh

    path = args.mesh if args.mesh is not None else str(spot_path())
    if args.out is not None and Path(args.out).suffix.lower() not in (".npy", ".csv", ".txt"):
        raise ParameterError("`--out` must end in .npy, .csv or .txt", parameter="out")
    m = Mesh(*read_mesh(path, triangulate=args.triangulate))  # validated once
    V, F = m.V, m.F
    u = compute(V, F, args.kind)
    what, units = KINDS[args.kind]
    if args.out is not None:
        if args.out.lower().endswith(".npy"):
            np.save(args.out, u)
        else:
            np.savetxt(args.out, u, fmt="%.17g", header=f"{what} ({units})")
    if args.plot is not None:
        from ..render import render_mesh_png

        signed = bool(u.size and np.min(u) < 0 < np.max(u))
        render_mesh_png(args.plot, V, F, u, diverging=signed, limits="robust",
                        views=("front", "side", "iso"), width=900, height=360,
                        label=f"{args.kind} ({units})")
    used = np.zeros(len(V), dtype=bool)
    used[F.ravel()] = True
    x = u[used]
    stats = (f"min {x.min():.6g}, median {np.median(x):.6g}, max {x.max():.6g}" if x.size
             else "no vertex used by a face")
    print(f"{Path(path).name}: {what}, {units}: {stats}" + (f" -> {args.out}" if args.out else "")
          + (f", picture {args.plot}" if args.plot else ""))
    return 0
