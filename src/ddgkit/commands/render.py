"""``ddgkit render MESH -o out.png``: a PNG picture of a mesh, optionally coloured by a field.

The field is either one that ddgkit computes (``--field``, see
:data:`ddgkit.commands.view.FIELD_SOURCES`) or an array saved with
``numpy.save`` (``--values FILE.npy``, one value per vertex or per face).
Rendering uses only NumPy (:func:`ddgkit.render.render_mesh`).

A point file (``.xyz``, ``.txt``, ``.pts``, ``.npy`` or a ``.ply`` without faces)
is drawn as splats (:func:`ddgkit.render.render_points`; ``--values`` per point,
``--field`` is for meshes). ``--polygons`` keeps the polygons of an OBJ, OFF or
PLY file and draws their own edges over the shaded surface
(:func:`ddgkit.render.render_polygon_mesh`; ``--field`` is computed on the fan
triangulation); without it polygons need ``--triangulate``, as everywhere.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from .._text import printable
from ..errors import ParameterError
from ..render.camera import VIEWS
from ..render.colormaps import COLORMAPS
from ._common import (
    FIELD_LENGTH_POWER,
    SPOT,
    Reporter,
    add_mesh,
    add_reporting,
    check_output,
    field_type,
    read_input_arg,
)
from .view import FIELD_SOURCES, _parse_limits, default_fields, load_values

__all__ = ["register", "run"]


def _options(args: argparse.Namespace) -> dict[str, Any]:
    """The picture options every kind of input shares."""
    return dict(cmap=args.cmap, diverging=args.diverging, views=tuple(args.views),
                width=args.width, height=args.height, supersample=args.supersample,
                background=args.background,
                colorbar=None if not args.no_colorbar else False)


def _values(args: argparse.Namespace, sizes: dict[str, int]) -> tuple[Any, str]:
    if args.values is None:
        return None, args.label or ""
    name, scalars = load_values(f"{Path(args.values).stem}={args.values}", sizes)
    return scalars, args.label or name


def _run_points(args: argparse.Namespace, rep: Reporter, output: str, P: Any) -> int:
    """``render`` of a point file: splats, coloured by ``--values`` (one per point)."""
    from ..render.points import render_points_png

    for flag, given in (("--field", args.field is not None), ("--isolines", args.isolines),
                        ("--wireframe", args.wireframe), ("--per face", args.per == "face")):
        if given:
            raise ParameterError(f"{flag}: not available for a point cloud (a point file has "
                                 "no faces); give --values FILE.npy, one value per point",
                                 parameter=flag.lstrip("-").split()[0])
    scalars, label = _values(args, {"points": P.shape[0]})
    limits = _parse_limits(args.limits) if scalars is not None else "robust"
    rep.step(f"rendering {printable(output)}")
    out = render_points_png(output, P, scalars, limits=limits, label=label, **_options(args))
    summary = {"mesh": args.mesh, "n_points": int(P.shape[0]), "field": label or None,
               "per": "point", "views": list(args.views), "width": args.width,
               "height": args.height, "output": str(out)}
    return rep.done(summary, [f"wrote {printable(out)}"])


def _run_polygons(args: argparse.Namespace, rep: Reporter, output: str) -> int:
    """``render --polygons``: the polygons shaded, their own edges drawn."""
    from ..io import read_mesh
    from ..render.polygons import fan_triangles, render_polygon_mesh_png

    rep.step(f"reading the polygons of {printable(args.mesh)}")
    pm = read_mesh(args.mesh, polygons=True)
    scalars, label, per = None, args.label or "", "vertex"
    if args.field is not None:
        F, _ = fan_triangles(pm)
        notes: list[str] = []
        rep.step(f"computing {args.field} (on the fan triangulation)")
        fields = default_fields(pm.V, F, [args.field], source=args.source, errors=notes)
        if args.field not in fields:
            why = f" ({notes[0]})" if notes else " (not available in this build)"
            raise ParameterError(f"--field {args.field}: cannot compute it{why}",
                                 parameter="field")
        scalars, default_label = fields[args.field]
        label = args.label or default_label
    elif args.values is not None:
        scalars, label = _values(args, {"vertices": pm.n_vertices, "polygons": pm.n_faces})
        per = args.per if args.per != "auto" else (
            "vertex" if scalars.shape[0] == pm.n_vertices else "face")
    limits = _parse_limits(args.limits) if scalars is not None else "robust"
    rep.step(f"rendering {printable(output)}")
    out = render_polygon_mesh_png(output, pm, scalars, per=per, limits=limits, label=label,
                                  isolines=args.isolines, **_options(args))
    summary = {"mesh": args.mesh, "n_vertices": pm.n_vertices, "n_polygons": pm.n_faces,
               "n_edges": pm.n_edges, "field": label or None, "per": per,
               "views": list(args.views), "width": args.width, "height": args.height,
               "output": str(out)}
    return rep.done(summary, [f"wrote {printable(out)}"])


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``render`` subcommand.

    Parameters
    ----------
    subparsers : argparse subparsers action
        From ``ArgumentParser.add_subparsers``.

    Returns
    -------
    None

    Examples
    --------
    >>> import argparse
    >>> p = argparse.ArgumentParser(); register(p.add_subparsers())
    >>> p.parse_args(["render", "spot", "-o", "s.png", "--views", "front", "iso"]).views
    ['front', 'iso']
    """
    p = subparsers.add_parser(
        "render",
        help="render a mesh (optionally coloured by a field) to a PNG image",
        description="Render MESH to a PNG with a software z-buffer (no GPU or display needed).",
    )
    add_mesh(p)
    p.add_argument("-o", "--output", "--out", dest="output",
                   help="output .png file (default: MESH stem + '.png', spot.png for spot)")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--field", type=field_type(FIELD_SOURCES), metavar="NAME",
                     help=f"a field ddgkit computes: {', '.join(FIELD_SOURCES)}")
    src.add_argument("--values", metavar="FILE.npy",
                     help="per-vertex or per-face values saved with numpy.save (+inf marks "
                     "unreachable vertices, drawn grey)")
    p.add_argument("--source", type=int, default=0, metavar="VERTEX",
                   help="source vertex for the geodesic distance and heat fields (default 0)")
    p.add_argument("--per", choices=("auto", "vertex", "face"), default="auto",
                   help="where --values lives (default: by its length)")
    p.add_argument("--views", nargs="+", default=["front"], choices=list(VIEWS),
                   help="views to tile into one image (default: front)")
    p.add_argument("--cmap", choices=list(COLORMAPS), help="colour map")
    p.add_argument("--limits", default="robust",
                   help="colour limits: 'robust' (2-98 percentile where a tail is spiky, "
                   "default), 'minmax' or LO,HI "
                   "(write --limits=LO,HI when LO is negative)")
    p.add_argument("--diverging", action=argparse.BooleanOptionalAction, default=None,
                   help="centre the limits on zero with a diverging map (default: when the "
                   "field's limits straddle zero)")
    p.add_argument("--isolines", type=int, metavar="K", help="draw K isolines")
    p.add_argument("--wireframe", action="store_true", help="draw triangle edges")
    p.add_argument("--width", type=int, default=1024)
    p.add_argument("--height", type=int, default=768)
    p.add_argument("--supersample", type=int, default=2, help="anti-aliasing factor (1 = off)")
    p.add_argument("--label", help="colour-bar caption (default: the field's name and units)")
    p.add_argument("--background", default="white",
                   choices=("white", "black", "transparent"))
    p.add_argument("--no-colorbar", action="store_true", help="leave out the colour bar")
    p.add_argument("--polygons", action="store_true",
                   help="keep polygon faces and draw their edges (OBJ, OFF, PLY)")
    add_reporting(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ddgkit render``.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of the ``render`` subcommand.

    Returns
    -------
    int
        0 on success.

    Raises
    ------
    DDGError
        On a bad mesh, unavailable field, values file or option.

    Examples
    --------
    >>> import argparse, os, tempfile
    >>> p = argparse.ArgumentParser(); register(p.add_subparsers())
    >>> out = os.path.join(tempfile.mkdtemp(), "spot.png")
    >>> run(p.parse_args(["render", "spot", "-o", out, "--width", "96", "--height", "64"]))
    ... # doctest: +ELLIPSIS
    wrote ...spot.png
    0
    """
    from ..render.raster import render_mesh_png

    rep = Reporter("render", args)
    output = args.output if args.output else Path(args.mesh).stem + ".png"
    check_output(output, (".png",), [args.mesh, args.values or ""])
    if args.polygons and args.mesh != SPOT:
        return _run_polygons(args, rep, output)
    m, P = read_input_arg(args, rep)  # validated once; the functions below get its arrays
    if m is None:
        assert P is not None
        return _run_points(args, rep, output, P)
    V, F = m.V, m.F
    scalars, per, label = None, "vertex", args.label or ""
    if args.field is not None:
        notes: list[str] = []
        rep.step(f"computing {args.field}")
        fields = default_fields(V, F, [args.field], source=args.source, errors=notes)
        if args.field not in fields:
            why = f" ({notes[0]})" if notes else " (not available in this build)"
            raise ParameterError(f"--field {args.field}: cannot compute it{why}",
                                 parameter="field")
        scalars, default_label = fields[args.field]
        label = args.label or default_label
    elif args.values is not None:
        name, scalars = load_values(
            f"{Path(args.values).stem}={args.values}",
            {"vertices": V.shape[0], "faces": F.shape[0]},
        )
        label = args.label or name
        if args.per == "auto":
            per = "vertex" if scalars.shape[0] == V.shape[0] else "face"
        else:
            per = args.per
    limits = _parse_limits(args.limits) if scalars is not None else "robust"
    # known quantities: rounding noise drawn as zero, the source marked
    floor, marks = None, None
    if args.field is not None and args.field in FIELD_LENGTH_POWER:
        import numpy as np

        from ..render.colormaps import noise_floor

        used = np.unique(F)
        diag = float(np.linalg.norm(np.ptp(V[used], axis=0))) if used.size else 1.0
        floor = noise_floor(diag or 1.0, FIELD_LENGTH_POWER[args.field])
    if args.field is not None and args.field.startswith(("distance_", "heat_")):
        marks = [args.source]
    rep.step(f"rendering {printable(output)}")
    out = render_mesh_png(
        output, V, F, scalars, per=per, cmap=args.cmap, zero_below=floor,
        marks=marks, mark_label=f"source vertex {args.source}",
        limits=limits, diverging=args.diverging, isolines=args.isolines,
        wireframe=args.wireframe,
        views=tuple(args.views), width=args.width, height=args.height,
        supersample=args.supersample, label=label, background=args.background,
        colorbar=None if not args.no_colorbar else False,
    )
    summary = {"mesh": args.mesh, "n_vertices": int(V.shape[0]), "n_faces": int(F.shape[0]),
               "field": args.field or (label if args.values else None), "per": per,
               "views": list(args.views), "width": args.width, "height": args.height,
               "output": str(out)}
    return rep.done(summary, [f"wrote {printable(out)}"])
