"""``ddgkit report [MESH]``: the main job, every quantity as pictures and tables."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any


def register(sub: Any) -> argparse.ArgumentParser:
    """Add the ``report`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers of the top-level parser.

    Returns
    -------
    argparse.ArgumentParser
    """
    p = sub.add_parser(
        "report",
        help="compute everything about a mesh and write PNGs, a viewer page and report.html",
        description="Topology, Gauss-Bonnet, curvatures, eigenfunctions, heat diffusion and "
        "geodesic distance of a mesh (default: the built-in spot), written as pictures, an "
        "interactive viewer and report.html.",
    )
    p.add_argument("mesh", nargs="?", default=None, help="mesh file (default: built-in spot)")
    p.add_argument("-o", "--out", default="ddgkit-report", help="output folder")
    p.add_argument("--source", type=int, default=0, help="source vertex for heat and distance")
    p.add_argument("--eigen", type=int, default=6, help="number of eigenfunctions to show")
    p.add_argument("--triangulate", action="store_true", help="fan-triangulate polygons")
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """Build the report and print where it is.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments.

    Returns
    -------
    int
        0 on success.
    """
    import time

    from .. import Mesh
    from ..datasets import spot_path
    from ..io import read_mesh
    from ..report import make_report

    path = args.mesh if args.mesh is not None else str(spot_path())
    name = Path(path).name if args.mesh is not None else "spot.obj (built-in)"
    t0 = time.perf_counter()
    print(f"ddgkit report: reading {path}", file=sys.stderr, flush=True)
    m = Mesh(*read_mesh(path, triangulate=args.triangulate))  # validated once
    r = make_report(m.V, m.F, args.out, name=name, source=args.source, n_eigen=args.eigen,
                    input_path=str(path),
                    progress=lambda s: print(f"ddgkit report: {s} ...", file=sys.stderr,
                                             flush=True))
    s = r.summary
    print(f"{name}: {s['n_vertices']} vertices, {s['n_faces']} faces, chi = "
          f"{s['euler_characteristic']}, genus = {s['genus']}, Gauss-Bonnet error "
          f"{s['gauss_bonnet_error']:.1e}; {len(r.files)} files in {r.out_dir} "
          f"({time.perf_counter() - t0:.1f} s). Open {Path(r.out_dir) / 'report.html'}")
    return 0
