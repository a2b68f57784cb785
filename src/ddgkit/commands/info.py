"""``ddgkit info [MESH]``: topology, area, Gauss-Bonnet check and curvature ranges."""

from __future__ import annotations

import argparse
from typing import Any

from ._common import Reporter, add_mesh, add_reporting, mesh_label, read_mesh_arg


def register(sub: Any) -> argparse.ArgumentParser:
    """Add the ``info`` subcommand.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        The subparsers of the top-level parser.

    Returns
    -------
    argparse.ArgumentParser
    """
    p = sub.add_parser(
        "info",
        help="print vertices, edges, faces, topology, area and curvature ranges of a mesh",
        description="Summarise a mesh (default: the built-in spot.obj).",
    )
    add_mesh(p)
    add_reporting(p)
    p.set_defaults(func=run)
    return p


def _fmt(x: Any) -> str:
    if x is None:
        return "n/a"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, float):
        return f"{x:.6g}"
    return str(x)


def format_summary(name: str, s: dict[str, Any]) -> str:
    """Lay a :func:`ddgkit.summary.mesh_summary` dictionary out as aligned text.

    Parameters
    ----------
    name : str
        Mesh name for the first line.
    s : dict
        The summary.

    Returns
    -------
    str
    """
    rows = [
        ("vertices", s["n_vertices"]),
        ("edges", s["n_edges"]),
        ("faces", s["n_faces"]),
        ("unreferenced vertices", s["n_unreferenced_vertices"]),
        ("components", s["components"]),
        ("boundary loops", s["boundary_loops"]),
        ("Euler characteristic", s["euler_characteristic"]),
        ("genus", s["genus"]),
        ("manifold", s["manifold"]),
        ("orientable", s["orientable"]),
        ("consistently oriented", s["oriented"]),
        ("immersed", s["immersed"]),
        ("area", s["area"]),
        (
            "bounding box min",
            f"({_fmt(s['bbox_min_x'])}, {_fmt(s['bbox_min_y'])}, {_fmt(s['bbox_min_z'])})",
        ),
        (
            "bounding box max",
            f"({_fmt(s['bbox_max_x'])}, {_fmt(s['bbox_max_y'])}, {_fmt(s['bbox_max_z'])})",
        ),
        (
            "sum K + sum k_g",
            f"{_fmt(s['total_gaussian_curvature'] + s['total_geodesic_curvature'])}"
            f"  (2 pi chi = {_fmt(2 * 3.141592653589793 * s['euler_characteristic'])}, "
            f"error {s['gauss_bonnet_error']:.2e})",
        ),
        (
            "Gaussian curvature K",
            f"min {_fmt(s['gaussian_curvature_min'])}, median "
            f"{_fmt(s['gaussian_curvature_median'])}, max {_fmt(s['gaussian_curvature_max'])}",
        ),
        (
            "mean curvature H",
            f"min {_fmt(s['mean_curvature_min'])}, median "
            f"{_fmt(s['mean_curvature_median'])}, max {_fmt(s['mean_curvature_max'])}",
        ),
    ]
    width = max(len(r[0]) for r in rows)
    return "\n".join([name] + [f"  {k:<{width}}  {_fmt(v)}" for k, v in rows])


def run(args: argparse.Namespace) -> int:
    """Read the mesh, summarise it, print.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments.

    Returns
    -------
    int
        0 on success.
    """
    from ..summary import mesh_summary

    rep = Reporter("info", args)
    m = read_mesh_arg(args, rep)
    rep.step("computing the summary")
    s = mesh_summary(m)
    return rep.done({"mesh": args.mesh, **s}, [format_summary(mesh_label(args.mesh), s)])
