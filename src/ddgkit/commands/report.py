"""``ddgkit report [MESH]``: the main job, every quantity as pictures and tables."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from .._text import printable
from ..errors import ParameterError
from ._common import (
    Reporter,
    add_mesh,
    add_output,
    add_reporting,
    check_vertices,
    mesh_label,
    read_mesh_arg,
)

#: where the report goes without -o (a folder, relative to the working directory)
DEFAULT_FOLDER = "ddgkit-report"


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
        f"interactive viewer and report.html, all in one folder (-o, default {DEFAULT_FOLDER}/ "
        "in the current directory; unlike the other commands, -o names a folder here).",
    )
    add_mesh(p)
    add_output(p, "output folder, created if missing (for report, -o names a folder, not a "
               "file)", default=DEFAULT_FOLDER, metavar="FOLDER")
    p.add_argument("--source", type=int, default=0, help="source vertex for heat and distance")
    p.add_argument("--eigen", type=int, default=6, help="number of eigenfunctions to show")
    add_reporting(p)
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
    from ..datasets import spot_path
    from ..report import make_report

    rep = Reporter("report", args)
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"-o/--output {printable(out)}: is a file; the report needs a "
                             "folder", parameter="output")
    name = "spot.obj (built-in)" if args.mesh == "spot" else Path(args.mesh).name
    m = read_mesh_arg(args, rep)  # validated once
    check_vertices([args.source], m)
    path = str(spot_path()) if args.mesh == "spot" else args.mesh
    r = make_report(m.V, m.F, out, name=name, source=args.source, n_eigen=args.eigen,
                    input_path=path, progress=rep.step)
    s = r.summary
    genus = s["genus"] if s["genus"] is not None else "n/a (not a closed orientable surface)"
    html = Path(r.out_dir) / "report.html"
    line = (f"{mesh_label(args.mesh)}: {s['n_vertices']} vertices, {s['n_faces']} faces, "
            f"chi = {s['euler_characteristic']}, genus = {genus}, Gauss-Bonnet "
            f"error {s['gauss_bonnet_error']:.1e}; {len(r.files)} files in "
            f"{printable(r.out_dir)}. Open {printable(html)}")
    summary = {"mesh": args.mesh, "output": str(r.out_dir), "report": str(html),
               "files": sorted(str(f) for f in r.files), "summary": s}
    return rep.done(summary, [line])
