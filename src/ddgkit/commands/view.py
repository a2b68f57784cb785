"""``ddgkit view MESH``: write an interactive viewer page of a mesh and its fields.

The fields come from :func:`default_fields`, which asks the public API for
every per-vertex quantity it can compute (curvatures, ...) through the table
:data:`FIELD_SOURCES`; extend that table to add fields to the viewer and to
``ddgkit render --field``. Arrays saved with ``numpy.save`` can be added with
``--values NAME=FILE.npy``.

A point file (``.xyz``, ``.txt``, ``.pts``, ``.npy``, a ``.ply`` without faces) is
shown as splats, with the ``--values`` fields only (the computed fields need
faces). ``--polygons`` keeps the polygons of an OBJ, OFF or PLY file: they are
shaded through a fan triangulation (on which the fields are computed) and
their own edges are drawn as lines (``--no-edges`` leaves them out).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._text import printable
from .._typing import FloatArray, IndexArray
from ..errors import DDGError, FileFormatError, ParameterError
from ._common import (
    FIELD_LENGTH_POWER,
    SPOT,
    Reporter,
    add_mesh,
    add_reporting,
    check_output,
    field_name,
    field_type,
    read_input_arg,
    read_mesh_arg,
)

__all__ = ["FIELD_SOURCES", "FIELD_LENGTH_POWER", "default_fields", "known_field",
           "load_mesh", "load_values",
           "register", "run"]


def _api(name: str) -> Callable[..., Any] | None:
    """A public ddgkit function by name, or None while it does not exist yet."""
    import ddgkit

    return getattr(ddgkit, name, None)


def _call(name: str, *args: Any, **kwargs: Any) -> Any:
    fn = _api(name)
    return None if fn is None else fn(*args, **kwargs)


def _principal(V: FloatArray, F: IndexArray, memo: dict[str, Any], which: int) -> Any:
    if "principal" not in memo:
        memo["principal"] = _call("principal_curvatures", V, F)
    pc = memo["principal"]
    return None if pc is None else pc[which]


def _jet(V: FloatArray, F: IndexArray, memo: dict[str, Any], which: str) -> Any:
    """A field of the osculating-jet curvatures (SCOPE K1), one fit shared by all four."""
    if "jets" not in memo:
        memo["jets"] = _call("jet_curvatures", V, F)
    est = memo["jets"]
    return None if est is None else getattr(est, which)


def _eigenfunction(V: FloatArray, F: IndexArray, memo: dict[str, Any], i: int) -> Any:
    if "eigen" not in memo:
        k = min(_N_EIGEN + 1, V.shape[0])
        memo["eigen"] = _call("laplacian_eigenpairs", V, F, k)
    pairs = memo["eigen"]
    if pairs is None or pairs.vectors.shape[1] <= i:
        return None
    return pairs.vectors[:, i]


def _heat(V: FloatArray, F: IndexArray, memo: dict[str, Any], multiple: float) -> Any:
    """Heat from a unit spike at the source after time ``multiple * h^2`` (h: mean edge)."""
    diffuse, delta = _api("heat_diffusion"), _api("delta_function")
    if diffuse is None or delta is None:
        return None
    if "h2" not in memo:
        E = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
        memo["h2"] = float(np.mean(np.sum((V[E[:, 0]] - V[E[:, 1]]) ** 2, axis=1)))
    u0 = delta(V, F, memo["source"])
    return diffuse(V, F, u0, t=multiple * memo["h2"], steps=1)[-1]


def _distance(V: FloatArray, F: IndexArray, memo: dict[str, Any]) -> Any:
    return _call("heat_method_distance", V, F, [memo["source"]])


#: eigenfunctions shown after the constant one
_N_EIGEN = 3

Source = Callable[[FloatArray, IndexArray, dict[str, Any]], Any]


def _eigen_source(i: int) -> Source:
    return lambda V, F, memo: _eigenfunction(V, F, memo, i)


def _heat_source(multiple: float) -> Source:
    return lambda V, F, memo: _heat(V, F, memo, multiple)


#: name -> (colour-bar label, function (V, F, memo) -> (n,) array, or None when
#: the quantity is not available in this build). ``memo`` carries the options
#: (``memo["source"]``, the source vertex) and lets sources share one
#: computation (both principal curvatures, all eigenfunctions).
#: The names are those of :data:`ddgkit.commands._common.FIELDS` (the CLI's
#: one vocabulary, also the report's file names); the older spellings
#: ("mean curvature", "geodesic distance", "heat t=10h^2") are accepted.
FIELD_SOURCES: dict[str, tuple[str, Source]] = {
    "gaussian_curvature": (
        "K (1/length^2)", lambda V, F, memo: _call("gaussian_curvature", V, F)),
    "mean_curvature": (
        "H (1/length)", lambda V, F, memo: _call("mean_curvature", V, F)),
    "k1": ("k1 (1/length)", lambda V, F, memo: _principal(V, F, memo, 0)),
    "k2": ("k2 (1/length)", lambda V, F, memo: _principal(V, F, memo, 1)),
    "jet_mean_curvature": ("H, jets (1/length)", lambda V, F, memo: _jet(V, F, memo, "mean")),
    "jet_gaussian_curvature": (
        "K, jets (1/length^2)", lambda V, F, memo: _jet(V, F, memo, "gaussian")),
    "jet_k1": ("k1, jets (1/length)", lambda V, F, memo: _jet(V, F, memo, "k1")),
    "jet_k2": ("k2, jets (1/length)", lambda V, F, memo: _jet(V, F, memo, "k2")),
    "distance_heat": ("distance (length)", _distance),
    **{f"eigenfunction_{i}": (f"phi_{i}", _eigen_source(i)) for i in range(1, _N_EIGEN + 1)},
    **{f"heat_t{c}": (f"u at t = {c} h^2", _heat_source(c)) for c in (10, 100, 1000)},
}


def known_field(text: str) -> str:
    """The :data:`FIELD_SOURCES` name of ``text`` (an alias is accepted).

    Parameters
    ----------
    text : str
        A field name or an older spelling.

    Returns
    -------
    str

    Raises
    ------
    ParameterError
        If the field is not one that view and render compute.

    Examples
    --------
    >>> known_field("mean curvature")
    'mean_curvature'
    """
    try:
        name = field_name(text)
    except ParameterError:
        name = ""
    if name not in FIELD_SOURCES:
        opts = ", ".join(FIELD_SOURCES)
        raise ParameterError(f"--field {printable(text)!r}: unknown field; available: {opts}",
                             parameter="field")
    return name


def default_fields(
    V: FloatArray,
    F: IndexArray,
    names: Sequence[str] | None = None,
    *,
    source: int = 0,
    errors: list[str] | None = None,
    progress: Callable[[str], None] | None = None,
) -> dict[str, tuple[FloatArray, str]]:
    """Per-vertex fields the public API can compute on a mesh, by name.

    Parameters
    ----------
    V : (n, 3) numpy.ndarray of float
        Vertex positions.
    F : (m, 3) numpy.ndarray of int
        Triangles.
    names : sequence of str, optional
        Compute only these (names of :data:`FIELD_SOURCES`, or their older
        spellings); default all.
    source : int
        Source vertex of the geodesic distance and of the heat fields.
    errors : list of str, optional
        If given, a message is appended for each field whose computation
        raised a :class:`~ddgkit.errors.DDGError` or gave NaN values; these
        fields are left out. A distance of ``+inf`` (a vertex on another piece
        of the mesh) is kept: the pictures draw it grey, as unreachable.
    progress : callable, optional
        Called with each field's name before it is computed (for progress
        messages on long meshes).

    Returns
    -------
    fields : dict of str to ((n,) numpy.ndarray, str)
        Values and colour-bar label of each available field, by its
        :data:`FIELD_SOURCES` name, in the order asked.
        Quantities that this build of ddgkit does not provide are left out.

    Raises
    ------
    ParameterError
        If ``names`` holds a name that is not in :data:`FIELD_SOURCES`.

    Examples
    --------
    >>> import ddgkit as ddg
    >>> V, F = ddg.icosphere(1.0, 1)
    >>> fields = default_fields(V, F)
    >>> all(v.shape == (len(V),) for v, _ in fields.values())
    True
    """
    wanted = list(FIELD_SOURCES) if names is None else [known_field(w) for w in names]
    if not 0 <= int(source) < V.shape[0]:
        raise ParameterError(
            f"--source {source}: the mesh has {V.shape[0]} vertices, numbered 0 to "
            f"{V.shape[0] - 1}", parameter="source", vertex=int(source))
    memo: dict[str, Any] = {"source": int(source)}
    out: dict[str, tuple[FloatArray, str]] = {}
    for name in wanted:
        label, compute = FIELD_SOURCES[name]
        if progress is not None:
            progress(name)
        try:
            values = compute(V, F, memo)
        except DDGError as exc:
            if errors is not None:
                errors.append(f"{name}: {exc}")
            continue
        if values is None:
            continue
        values = np.asarray(values, dtype=np.float64)
        if values.shape != (V.shape[0],):
            continue
        bad = np.isnan(values) | (values == -np.inf)
        if bad.any():
            if errors is not None:
                errors.append(f"{name}: {int(bad.sum())} vertices have no finite value "
                              f"(first: vertex {int(np.flatnonzero(bad)[0])})")
            continue
        out[name] = (values, label)
    return out


def load_mesh(path: str, triangulate: bool = False) -> tuple[FloatArray, IndexArray]:
    """Read a mesh file with ``ddgkit.read_mesh``, or the built-in ``spot``.

    Parameters
    ----------
    path : str
        A mesh file, or ``"spot"`` for the bundled spot mesh.
    triangulate : bool
        Split polygon faces into triangles (``--triangulate``).

    Returns
    -------
    V : (n, 3) numpy.ndarray of float
    F : (m, 3) numpy.ndarray of int

    Raises
    ------
    FileFormatError
        If the format is not supported or the file is malformed.
    OSError
        If the file cannot be read.

    Examples
    --------
    >>> V, F = load_mesh("spot")
    >>> V.shape[1], F.shape[1]
    (3, 3)
    """
    m = read_mesh_arg(argparse.Namespace(mesh=path, triangulate=triangulate))
    return m.V, m.F


def load_values(spec: str, sizes: Mapping[str, int]) -> tuple[str, FloatArray]:
    """Parse ``NAME=FILE.npy`` and load the array, checking its length against ``sizes``."""
    name, sep, file = spec.partition("=")
    if not sep or not name or not file:
        raise ParameterError(f"--values expects NAME=FILE.npy, got {spec!r}", parameter="values")
    try:
        a = np.load(file, allow_pickle=False)
    except ValueError as exc:
        raise FileFormatError(f"{file}: not a NumPy .npy array ({exc})", path=file) from None
    a = np.asarray(a)
    if a.ndim != 1 or a.shape[0] not in sizes.values() or a.dtype.kind not in "biuf":
        want = " or ".join(f"{v} ({k})" for k, v in sizes.items())
        raise ParameterError(
            f"--values {name}: {file} must be a 1-D numeric array of length {want}; "
            f"got shape {a.shape}", parameter="values")
    return name, a.astype(np.float64)


def _parse_limits(text: str | None) -> None | str | tuple[float, float]:
    if text is None or text == "minmax":
        return None
    if text == "robust":
        return "robust"
    try:
        lo, hi = (float(x) for x in text.split(","))
    except ValueError:
        raise ParameterError(
            f"--limits must be 'robust', 'minmax' or LO,HI; got {text!r}", parameter="limits"
        ) from None
    return lo, hi


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``view`` subcommand.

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
    >>> p.parse_args(["view", "spot", "-o", "s.html"]).output
    's.html'
    """
    p = subparsers.add_parser(
        "view",
        help="write an interactive 3-D viewer page (one self-contained HTML file)",
        description="Write one HTML file (no network needed) showing MESH coloured by each "
        "computed field, with orbit, zoom, a field selector, colour bar and isolines.",
    )
    add_mesh(p)
    p.add_argument("-o", "--output", "--out", dest="output",
                   help="output .html file (default: MESH stem + '.html', spot.html for spot)")
    p.add_argument("--field", action="append", metavar="NAME", type=field_type(FIELD_SOURCES),
                   help=f"computed field to include (repeatable; default all of: "
                   f"{', '.join(FIELD_SOURCES)})")
    p.add_argument("--values", action="append", default=[], metavar="NAME=FILE.npy",
                   help="add a per-vertex field from a .npy file (repeatable)")
    p.add_argument("--source", type=int, default=0, metavar="VERTEX",
                   help="source vertex of the geodesic distance and heat fields (default 0)")
    p.add_argument("--title", help="page title (default: the mesh file name)")
    p.add_argument("--isolines", type=int, default=10, metavar="K",
                   help="number of isolines when switched on (default 10)")
    p.add_argument("--limits", default="robust",
                   help="colour limits: 'robust' (2-98 percentile, default), 'minmax' or LO,HI "
                   "(write --limits=LO,HI when LO is negative)")
    p.add_argument("--polygons", action="store_true",
                   help="keep polygon faces and draw their edges (OBJ, OFF, PLY)")
    p.add_argument("--vectors", metavar="FILE.npy",
                   help="an (n, 3) array of per-vertex vectors drawn as arrows")
    add_reporting(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ddgkit view``: load the mesh, compute fields, write the page.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of the ``view`` subcommand.

    Returns
    -------
    int
        0 on success.

    Raises
    ------
    DDGError
        On a bad mesh, field name or values file.

    Examples
    --------
    >>> import argparse, os, tempfile
    >>> p = argparse.ArgumentParser(); register(p.add_subparsers())
    >>> out = os.path.join(tempfile.mkdtemp(), "spot.html")
    >>> run(p.parse_args(["view", "spot", "-o", out]))  # doctest: +ELLIPSIS
    wrote ...spot.html
    0
    """
    from ..render.viewer import write_viewer

    rep = Reporter("view", args)
    out = Path(args.output) if args.output else Path(Path(args.mesh).stem + ".html")
    vectors_file = getattr(args, "vectors", None)
    check_output(str(out), None, [args.mesh] + [v.partition("=")[2] for v in args.values]
                 + ([vectors_file] if vectors_file else []))
    edges = None
    kind = "mesh"
    if getattr(args, "polygons", False) and args.mesh != SPOT:
        from ..io import read_mesh
        from ..render.polygons import fan_triangles

        rep.step(f"reading the polygons of {printable(args.mesh)}")
        pm = read_mesh(args.mesh, polygons=True)
        V, F = pm.V, fan_triangles(pm)[0]
        edges, kind = pm.edges, "polygons"
    else:
        m, pts = read_input_arg(args, rep)  # validated once; the functions below get its arrays
        if m is None:
            assert pts is not None
            if args.field:
                raise ParameterError("--field: the computed fields need faces; a point file "
                                     "takes --values NAME=FILE.npy", parameter="field")
            V, F, kind = pts, np.zeros((0, 3), dtype=np.int64), "points"
        else:
            V, F = m.V, m.F
    limits = _parse_limits(args.limits)
    extra = dict(load_values(spec, {"vertices": V.shape[0]}) for spec in args.values)
    vectors = None
    if vectors_file:
        vectors = np.load(vectors_file, allow_pickle=False)
        if vectors.shape != (V.shape[0], 3):
            raise ParameterError(f"--vectors {printable(vectors_file)}: must be an "
                                 f"({V.shape[0]}, 3) array; got shape {vectors.shape}",
                                 parameter="vectors")
    notes: list[str] = []
    computed = {} if kind == "points" else default_fields(
        V, F, args.field, source=args.source, errors=notes,
        progress=lambda name: rep.step(f"computing {name}"))
    for note in notes:
        rep.note(f"skipped {printable(note)}")
    fields = {name: values for name, (values, _) in computed.items()}
    labels = {name: label for name, (_, label) in computed.items()}
    fields.update(extra)
    title = args.title or ("spot" if args.mesh == SPOT else Path(args.mesh).name)
    # curvatures: signed, with rounding noise drawn as zero (as in `ddgkit render --field`)
    from ..render.colormaps import color_scale, noise_floor

    used = np.unique(F)
    diag = float(np.linalg.norm(np.ptp(V[used], axis=0))) if used.size else 1.0
    scales = {name: color_scale(fields[name], limits, diverging=True,
                                zero_below=noise_floor(diag or 1.0, power))
              for name, power in FIELD_LENGTH_POWER.items() if name in computed}
    rep.step(f"writing {printable(out)}")
    write_viewer(out, V, F, fields, title=title, labels=labels, isolines=args.isolines,
                 limits=limits, scales=scales, edges=edges, vectors=vectors)
    summary: dict[str, Any] = {"mesh": args.mesh, "n_vertices": int(V.shape[0]),
                               "n_faces": int(F.shape[0]), "fields": list(fields),
                               "skipped": notes, "output": str(out)}
    if kind != "mesh":  # a point file or --polygons (triangle meshes keep their schema)
        summary["kind"] = kind
    if edges is not None:
        summary["n_edges"] = int(len(edges))
    return rep.done(summary, [f"wrote {printable(out)}"])
