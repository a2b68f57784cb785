"""The grammar every ``ddgkit`` subcommand shares: mesh argument, outputs, fields, reporting.

One place for the conventions, so that the commands cannot drift apart:

* ``MESH`` is a file (``.obj .off .ply .stl``) or ``spot`` (the built-in
  cow), and ``spot`` is the default; ``--triangulate`` splits polygons while
  reading (:func:`add_mesh`, :func:`read_mesh_arg`);
* ``-o/--output`` names the output (a file, except for ``report`` and
  ``verify``, which write a folder); an output is never written over an input
  file (:func:`check_output`);
* one field vocabulary, :data:`FIELDS`, names fields in flags, picture
  titles and file names (``mean_curvature`` everywhere); the older
  spellings (``mean``, ``"mean curvature"``) are accepted aliases
  (:func:`field_name`);
* ``--plot FILE.png`` renders the computed field (:func:`plot_field`);
* ``--json`` prints a machine-readable summary on stdout instead of the text,
  ``--quiet`` silences the text and the progress lines; progress goes to
  stderr only when stderr is a terminal (:class:`Reporter`);
* file names are shown through :func:`ddgkit._text.printable`, and messages
  use the command line's words (``--source 99: ...``, not Python names).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._text import printable
from ..errors import DDGError, FileFormatError, ParameterError

if TYPE_CHECKING:
    from .. import Mesh

__all__ = [
    "SPOT",
    "FIELDS",
    "FIELD_LENGTH_POWER",
    "field_name",
    "field_type",
    "add_mesh",
    "add_output",
    "add_plot",
    "add_reporting",
    "read_mesh_arg",
    "check_output",
    "check_vertices",
    "plot_field",
    "plot_overlay",
    "plot_points",
    "Reporter",
    "cli_message",
]

#: the mesh name that means the bundled spot cow (the default of every command)
SPOT = "spot"

#: The field vocabulary: canonical name -> (what it is, units). Flags
#: (``--field``), picture labels and file names (``mean_curvature.png``) use
#: these names; ``eigenfunction_<i>`` and ``heat_t<c>`` (heat after time
#: ``c h^2``, ``h`` the mean edge length) are families.
FIELDS: dict[str, tuple[str, str]] = {
    "gaussian_curvature": ("pointwise Gaussian curvature K (angle defect / Voronoi area)",
                           "1/length^2"),
    "mean_curvature": ("pointwise mean curvature H (cotan, signed by the outward normal)",
                       "1/length"),
    "k1": ("maximum principal curvature", "1/length"),
    "k2": ("minimum principal curvature", "1/length"),
    "angle_defect": ("integrated Gaussian curvature (angle defect)", "radians"),
    "integrated_mean_curvature": ("integrated mean curvature 1/4 sum l phi", "length"),
    "distance_exact": ("geodesic distance (exact polyhedral)", "length"),
    "distance_heat": ("geodesic distance (heat method)", "length"),
    "distance_fmm": ("geodesic distance (fast marching)", "length"),
    "distance_dijkstra": ("geodesic distance (Dijkstra on edges)", "length"),
    "temperature": ("heat diffusion: temperature at the final time", "heat/area"),
    "displacement": ("smoothing: distance each vertex moved", "length"),
    # the report's curvatures from osculating jets (ddgkit.jet_curvatures, SCOPE K1)
    "jet_gaussian_curvature": ("pointwise Gaussian curvature K (osculating jets)",
                               "1/length^2"),
    "jet_mean_curvature": ("pointwise mean curvature H (osculating jets)", "1/length"),
    "jet_k1": ("maximum principal curvature (osculating jets)", "1/length"),
    "jet_k2": ("minimum principal curvature (osculating jets)", "1/length"),
    # tangent vectors (vector heat method, SCOPE V2/V5): the report's pictures and viewer field
    "log_map": ("logarithmic map from the source (checkerboard of its coordinates)", "length"),
    "log_map_angle": ("angle of the logarithmic map at the source", "radians"),
    "transport": ("parallel transport of the source's reference direction (arrows)",
                  "unit vectors"),
}

#: exponent of length in the units of the signed curvature fields: rounding noise below
#: ``ddgkit.render.noise_floor(diagonal, power)`` is drawn as zero (a flat mesh's K)
FIELD_LENGTH_POWER: dict[str, int] = {
    "gaussian_curvature": -2, "mean_curvature": -1, "k1": -1, "k2": -1, "angle_defect": 0,
    "jet_gaussian_curvature": -2, "jet_mean_curvature": -1, "jet_k1": -1, "jet_k2": -1,
}

#: older spellings, still accepted wherever a field is named
ALIASES: dict[str, str] = {
    "gaussian": "gaussian_curvature",
    "mean": "mean_curvature",
    "integrated_mean": "integrated_mean_curvature",
    "geodesic_distance": "distance_heat",
    "distance": "distance_heat",
    "heat": "temperature",
}

_FAMILY = re.compile(r"^(eigenfunction)_?(\d+)$|^heat_?t=?(\d+(?:\.\d+)?)(?:h\^?2)?$")


def field_name(text: str) -> str:
    """The canonical name of a field, from itself or an older spelling.

    Parameters
    ----------
    text : str
        ``"mean_curvature"``, ``"mean curvature"``, ``"mean"``,
        ``"eigenfunction 2"``, ``"heat t=10h^2"``, ...

    Returns
    -------
    str
        A key of :data:`FIELDS`, ``eigenfunction_<i>`` or ``heat_t<c>``.

    Raises
    ------
    ParameterError
        If the name is unknown (the message lists the names).

    Examples
    --------
    >>> field_name("mean curvature"), field_name("eigenfunction 2"), field_name("heat t=10h^2")
    ('mean_curvature', 'eigenfunction_2', 'heat_t10')
    """
    key = re.sub(r"[\s\-]+", "_", str(text).strip().lower())
    key = ALIASES.get(key, key)
    if key in FIELDS:
        return key
    m = _FAMILY.match(key)
    if m:
        return f"eigenfunction_{int(m.group(2))}" if m.group(1) else f"heat_t{m.group(3)}"
    raise ParameterError(
        f"--field {printable(text)!r}: unknown field; the fields are "
        f"{', '.join(FIELDS)}, eigenfunction_<i> and heat_t<c>", parameter="field")


def field_type(allowed: Iterable[str]) -> Callable[[str], str]:
    """An argparse ``type=`` for ``--field``: the canonical name, if it is one of ``allowed``.

    Parameters
    ----------
    allowed : iterable of str
        The canonical names the command computes.

    Returns
    -------
    callable
        ``str -> str``; raises ``argparse.ArgumentTypeError`` (usage error,
        exit code 2) naming the choices.

    Examples
    --------
    >>> field_type(["mean_curvature", "k1"])("mean curvature")
    'mean_curvature'
    """
    names = list(allowed)

    def parse(text: str) -> str:
        try:
            name = field_name(text)
        except ParameterError:
            name = ""
        if name not in names:
            raise argparse.ArgumentTypeError(
                f"unknown field {printable(text)!r}; choose from {', '.join(names)}")
        return name

    parse.__name__ = "field"
    return parse


def add_mesh(p: argparse.ArgumentParser) -> None:
    """Add ``MESH`` (default ``spot``) and ``--triangulate``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        A subcommand's parser.
    """
    p.add_argument("mesh", nargs="?", default=SPOT, metavar="MESH",
                   help="mesh file (.obj, .off, .ply, .stl) or 'spot', the built-in cow "
                   "(default: spot); geodesic, spectrum, smooth, render and view also take a "
                   "point cloud (.xyz, .txt, .pts, .npy, or a .ply without faces)")
    p.add_argument("--triangulate", action="store_true",
                   help="split polygon faces into triangles while reading (without it a "
                   "polygon is an error)")


def add_output(p: argparse.ArgumentParser, what: str, *, default: str | None = None,
               required: bool = False, metavar: str = "OUT") -> None:
    """Add ``-o/--output`` (``--out`` is an accepted alias).

    Parameters
    ----------
    p : argparse.ArgumentParser
        A subcommand's parser.
    what : str
        The help text: what is written, and the suffixes.
    default : str, optional
        Default output (stated in the help).
    required : bool
        Whether ``-o`` must be given.
    metavar : str
        How ``--help`` shows the value (``OUT``; ``FOLDER`` for a folder).
    """
    extra = f" (default: {default})" if default is not None else ""
    p.add_argument("-o", "--output", "--out", dest="output", default=default,
                   required=required, metavar=metavar, help=what + extra)


def add_plot(p: argparse.ArgumentParser) -> None:
    """Add ``--plot FILE.png``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        A subcommand's parser.
    """
    p.add_argument("--plot", default=None, metavar="FILE.png",
                   help="also render the computed field as a PNG picture (front, side, iso)")


def add_source(p: argparse.ArgumentParser, what: str = "the source vertex") -> None:
    """Add ``--source VERTEX`` (one vertex, default 0).

    Parameters
    ----------
    p : argparse.ArgumentParser
        A subcommand's parser.
    what : str
        The help text's noun phrase.
    """
    p.add_argument("--source", type=int, default=0, metavar="VERTEX",
                   help=f"{what} (default 0)")


def add_vector_heat(p: argparse.ArgumentParser) -> None:
    """Add the vector heat method's ``--t/--time`` and ``--robust``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        A subcommand's parser.
    """
    p.add_argument("--t", "--time", dest="t", type=float, default=None,
                   help="diffusion time (default: mean edge length squared)")
    p.add_argument("--robust", action="store_true",
                   help="intrinsic Delaunay operators (for poor triangles)")


def add_reporting(p: argparse.ArgumentParser) -> None:
    """Add ``--json`` and ``--quiet``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        A subcommand's parser.
    """
    p.add_argument("--json", action="store_true",
                   help="print a machine-readable JSON summary on stdout instead of the text")
    p.add_argument("-q", "--quiet", action="store_true",
                   help="print nothing but errors (and the --json summary if asked)")


class Reporter:
    """Progress lines on stderr, and the command's summary on stdout.

    Parameters
    ----------
    command : str
        The subcommand's name, prefixed to the progress lines.
    args : argparse.Namespace
        Its parsed arguments (``json`` and ``quiet`` are read when present).

    Notes
    -----
    Progress (:meth:`step`) is shown only when stderr is a terminal and
    ``--quiet`` is off, so that pipes and logs stay clean. :meth:`done`
    prints the text lines, or with ``--json`` the summary dictionary (with
    ``command`` and ``seconds`` added) as one JSON document.
    """

    def __init__(self, command: str, args: argparse.Namespace) -> None:
        self.command = command
        self.json = bool(getattr(args, "json", False))
        self.quiet = bool(getattr(args, "quiet", False))
        self.show_progress = not self.quiet and sys.stderr.isatty()
        self.start = time.perf_counter()

    def step(self, message: str) -> None:
        """Say on stderr what starts now (when progress is shown).

        Parameters
        ----------
        message : str
            What is being done, such as ``"computing 10 eigenpairs"``.
        """
        if self.show_progress:
            t = time.perf_counter() - self.start
            print(f"ddgkit {self.command}: [{t:6.1f} s] {message} ...", file=sys.stderr,
                  flush=True)

    def note(self, message: str) -> None:
        """A remark on stderr (a skipped field, ...), silenced by ``--quiet``.

        Parameters
        ----------
        message : str
            The remark.
        """
        if not self.quiet:
            print(f"ddgkit {self.command}: {message}", file=sys.stderr, flush=True)

    def done(self, summary: dict[str, Any], lines: Iterable[str]) -> int:
        """Print the summary (JSON or text) and return the exit code 0.

        Parameters
        ----------
        summary : dict
            JSON-serialisable summary (NumPy scalars are converted).
        lines : iterable of str
            The human-readable text.

        Returns
        -------
        int
            0.
        """
        if self.json:
            doc = {"command": self.command, **summary,
                   "seconds": round(time.perf_counter() - self.start, 3)}
            print(json.dumps(_plain(doc), indent=2, allow_nan=False))
        elif not self.quiet:
            for line in lines:
                print(line)
        return 0


def _plain(x: Any) -> Any:
    """JSON-ready copy: NumPy values to Python ones, paths to str, NaN and inf to None."""
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, list | tuple | np.ndarray):
        return [_plain(v) for v in x]
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not np.isfinite(x):
        return None
    if isinstance(x, Path):
        return str(x)
    return x


def finite_or_none(x: Any) -> float | None:
    """``float(x)``, or None when it is not finite (JSON has no NaN or inf).

    Parameters
    ----------
    x : float
        A number.

    Returns
    -------
    float or None
    """
    v = float(x)
    return v if np.isfinite(v) else None


def mesh_label(path: str) -> str:
    """How a mesh argument is shown: its printable file name, or ``spot (built-in)``.

    Parameters
    ----------
    path : str
        The ``MESH`` argument.

    Returns
    -------
    str
    """
    return "spot (built-in)" if path == SPOT else printable(path)


def read_mesh_arg(args: argparse.Namespace, reporter: Reporter | None = None) -> Mesh:
    """Read ``args.mesh`` (a file or ``spot``) into a validated :class:`ddgkit.Mesh`.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments with ``mesh`` and ``triangulate``.
    reporter : Reporter, optional
        Says "reading ..." on stderr.

    Returns
    -------
    Mesh

    Raises
    ------
    FileFormatError
        As :func:`ddgkit.read_mesh`; a polygon is reported with the advice to
        pass ``--triangulate``.
    OSError
        If the file cannot be read.
    """
    from .. import Mesh
    from ..datasets import spot_path
    from ..io import read_mesh

    path = str(spot_path()) if args.mesh == SPOT else args.mesh
    if reporter is not None:
        reporter.step(f"reading {mesh_label(args.mesh)}")
    try:
        return Mesh(*read_mesh(path, triangulate=bool(getattr(args, "triangulate", False))))
    except FileFormatError as exc:
        if "triangulate=True" not in exc.message:
            raise
        msg = exc.message.replace("triangulate=True", "--triangulate")  # the CLI's spelling
        raise FileFormatError(
            msg, **{k: getattr(exc, k) for k in exc.fields if getattr(exc, k) is not None}
        ) from None


#: input suffixes that always hold a point cloud (a .ply without faces is one too)
POINT_SUFFIXES = (".xyz", ".txt", ".pts", ".npy")


def read_input_arg(
    args: argparse.Namespace, reporter: Reporter | None = None
) -> tuple[Mesh | None, np.ndarray | None]:
    """Read ``args.mesh`` as a mesh, or as a point cloud (SCOPE P3).

    A ``.xyz``, ``.txt``, ``.pts`` or ``.npy`` file, or a ``.ply`` file that has no
    faces, is a point cloud (:func:`ddgkit.io.read_points`); anything else is read by
    :func:`read_mesh_arg`.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments with ``mesh`` (and ``triangulate``).
    reporter : Reporter, optional
        Says "reading ..." on stderr.

    Returns
    -------
    mesh : Mesh or None
        The mesh, or None for a point cloud.
    points : (n, 3) numpy.ndarray or None
        The points, or None for a mesh.

    Raises
    ------
    FileFormatError
        On a malformed file.
    OSError
        If the file cannot be read.
    """
    from ..io import read_mesh, read_points

    path = args.mesh
    suffix = Path(path).suffix.lower() if path != SPOT else ""
    if suffix in POINT_SUFFIXES:
        if reporter is not None:
            reporter.step(f"reading the points of {mesh_label(path)}")
        return None, read_points(path)[0]
    if suffix == ".ply":
        if reporter is not None:
            reporter.step(f"reading {mesh_label(path)}")
        from .. import Mesh as _Mesh

        V, F = read_mesh(path, triangulate=bool(getattr(args, "triangulate", False)))
        if F.shape[0] == 0 and V.shape[0] > 0:
            return None, read_points(path)[0]
        return _Mesh(V, F), None
    return read_mesh_arg(args, reporter), None


def check_output(out: str | None, suffixes: Sequence[str] | None, inputs: Iterable[str],
                 flag: str = "-o/--output") -> None:
    """Refuse a bad output before any work: wrong suffix, or an input file's name.

    Parameters
    ----------
    out : str or None
        The output argument (None: nothing to check).
    suffixes : sequence of str or None
        Allowed suffixes such as ``(".npy", ".csv")`` (None: any).
    inputs : iterable of str
        Files the command reads; the output must be none of them.
    flag : str
        The option's name for the message.

    Raises
    ------
    ParameterError
        On a wrong suffix, or when ``out`` is (or is a link to) an input.

    Examples
    --------
    >>> check_output("a.png", (".png",), [])
    >>> check_output("a.txt", (".png",), [])
    Traceback (most recent call last):
    ...
    ddgkit.errors.ParameterError: -o/--output a.txt: must end in .png
    """
    if out is None:
        return
    if suffixes is not None and Path(out).suffix.lower() not in suffixes:
        want = ", ".join(suffixes[:-1]) + (" or " if len(suffixes) > 1 else "") + suffixes[-1]
        raise ParameterError(f"{flag} {printable(out)}: must end in {want}", parameter="output")
    if not os.path.exists(out):
        return
    for path in inputs:
        if path and path != SPOT and os.path.exists(path) and os.path.samefile(out, path):
            raise ParameterError(
                f"{flag} {printable(out)}: is the input file {printable(path)}; writing it "
                "would destroy the input, choose another output name", parameter="output")


#: what ``write_array`` writes
ARRAY_SUFFIXES = (".npy", ".csv", ".txt")


def check_outputs(args: argparse.Namespace, suffixes: Sequence[str] = ARRAY_SUFFIXES) -> None:
    """:func:`check_output` for a command's ``-o/--output`` and ``--plot`` (a PNG).

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments with ``output``, ``plot`` and ``mesh``.
    suffixes : sequence of str
        Allowed suffixes of ``--output`` (default: the arrays' ``.npy``, ``.csv``,
        ``.txt``).

    Raises
    ------
    ParameterError
        As :func:`check_output`.

    Examples
    --------
    >>> import argparse
    >>> check_outputs(argparse.Namespace(output="x.npy", plot=None, mesh="m.obj"))
    >>> check_outputs(argparse.Namespace(output=None, plot="x.jpg", mesh="m.obj"))
    Traceback (most recent call last):
    ...
    ddgkit.errors.ParameterError: --plot x.jpg: must end in .png
    """
    check_output(args.output, suffixes, [args.mesh])
    check_output(args.plot, (".png",), [args.mesh], flag="--plot")


def write_array(path: str, X: np.ndarray) -> None:
    """Write a command's per-vertex (or per-point) result: ``.npy`` or text.

    ``.npy`` keeps the array exactly; any other suffix writes text with 17
    significant digits (reads back to the same float64), one row per line,
    columns separated by commas for ``.csv`` and by spaces otherwise.

    Parameters
    ----------
    path : str
        The output file (its suffix was checked by :func:`check_output`).
    X : (n,) or (n, k) numpy.ndarray
        The values.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "x.csv"
    >>> write_array(str(out), np.array([[0.5, 1.0], [2.0, 3.0]]))
    >>> print(out.read_text(), end="")
    0.5,1
    2,3
    """
    if Path(path).suffix.lower() == ".npy":
        np.save(path, X)
    else:
        np.savetxt(path, X, fmt="%.17g",
                   delimiter="," if Path(path).suffix.lower() == ".csv" else " ")


def check_vertices(values: Sequence[int], mesh: Mesh, flag: str = "--source") -> list[int]:
    """Check vertex indices given on the command line against the mesh.

    Parameters
    ----------
    values : sequence of int
        The indices.
    mesh : Mesh
        The mesh.
    flag : str
        The option's name for the message.

    Returns
    -------
    list of int

    Raises
    ------
    ParameterError
        For an index outside ``[0, n)`` or of a vertex no face uses.
    """
    n = mesh.n_vertices
    used = np.zeros(n, dtype=bool)
    used[mesh.F.ravel()] = True
    for v in values:
        if not 0 <= v < n:
            raise ParameterError(f"{flag} {v}: the mesh has {n} vertices, numbered 0 to {n - 1}",
                                 parameter=flag.lstrip("-"), vertex=int(v))
        if not used[v]:
            raise ParameterError(f"{flag} {v}: this vertex is not used by any face",
                                 parameter=flag.lstrip("-"), vertex=int(v))
    return [int(v) for v in values]


def plot_field(path: str, mesh: Mesh, values: np.ndarray, name: str,
               reporter: Reporter | None = None, *, marks: list[int] | None = None) -> str:
    """Render a per-vertex field of ``mesh`` to ``path`` (``--plot``) with :mod:`ddgkit.render`.

    The renderer chooses the colour scale (:func:`ddgkit.render.color_scale`): a
    diverging map centred on zero for a field that changes sign, robust limits
    stated on the bar, ``+inf`` (unreachable) in grey. For the curvature fields of
    :data:`FIELD_LENGTH_POWER`, rounding noise below the noise floor is drawn as zero.

    Parameters
    ----------
    path : str
        The PNG file.
    mesh : Mesh
        The mesh.
    values : (n,) numpy.ndarray of float
        One value per vertex; ``+inf`` is drawn as unreachable, NaN at the lowest colour.
    name : str
        The field's name (a key of :data:`FIELDS` or a family name).
    reporter : Reporter, optional
        Says "rendering ..." on stderr.
    marks : list of int, optional
        Vertices to mark (the sources of a distance or heat field).

    Returns
    -------
    str
        ``path``.
    """
    from ..render import noise_floor, render_mesh_png

    if reporter is not None:
        reporter.step(f"rendering {name} to {printable(path)}")
    u = np.asarray(values, dtype=np.float64)
    bad = np.isnan(u) | (u == -np.inf)
    if bad.any():
        fin = np.isfinite(u)
        u = np.where(bad, np.min(u[fin]) if fin.any() else 0.0, u)
    units = FIELDS.get(name, ("", ""))[1]
    floor = None
    if name in FIELD_LENGTH_POWER and mesh.F.size:
        used = np.unique(mesh.F)
        diag = float(np.linalg.norm(np.ptp(mesh.V[used], axis=0)))
        floor = noise_floor(diag or 1.0, FIELD_LENGTH_POWER[name])
    render_mesh_png(path, mesh.V, mesh.F, u, limits="robust", zero_below=floor,
                    marks=marks, mark_label=f"source vertex {marks[0]}" if marks else "",
                    views=("front", "side", "iso"), width=900, height=360,
                    label=f"{name} ({units})" if units else name)
    return path


def plot_points(path: str, P: np.ndarray, values: np.ndarray, name: str,
                reporter: Reporter | None = None, *, marks: list[int] | None = None) -> str:
    """Render a per-point field of a cloud to ``path`` as splats (``--plot`` on point files).

    The same picture as :func:`plot_field` (front, side and iso views, 900 x 360, robust
    limits, ``+inf`` grey, the sources marked), drawn by :func:`ddgkit.render.render_points`.

    Parameters
    ----------
    path : str
        The PNG file.
    P : (n, 3) numpy.ndarray of float
        The points.
    values : (n,) numpy.ndarray of float
        One value per point; ``+inf`` is drawn as unreachable, NaN at the lowest colour.
    name : str
        The field's name (a key of :data:`FIELDS` or a family name).
    reporter : Reporter, optional
        Says "rendering ..." on stderr.
    marks : list of int, optional
        Points to mark (the sources of a distance).

    Returns
    -------
    str
        ``path``.
    """
    from ..render import render_points_png

    if reporter is not None:
        reporter.step(f"rendering {name} to {printable(path)}")
    u = np.asarray(values, dtype=np.float64)
    bad = np.isnan(u) | (u == -np.inf)
    if bad.any():
        fin = np.isfinite(u)
        u = np.where(bad, np.min(u[fin]) if fin.any() else 0.0, u)
    units = FIELDS.get(name, ("", ""))[1]
    render_points_png(path, P, u, limits="robust", marks=marks,
                      mark_label=f"source point {marks[0]}" if marks else "",
                      views=("front", "side", "iso"), width=900, height=360,
                      label=f"{name} ({units})" if units else name)
    return path


def plot_overlay(path: str, mesh: Mesh, what: str, reporter: Reporter | None = None, *,
                 lines: np.ndarray | None = None, line_color: tuple[float, ...] | None = None,
                 texture: np.ndarray | None = None, texture_style: str = "checker",
                 marks: list[int] | None = None) -> str:
    """Render ``mesh`` with arrows or a path (``lines``) or a log map texture to ``path``.

    The ``--plot`` of ``transport``, ``logmap`` and ``trace``: front, side and
    iso views (900 x 360) of the shaded mesh with the overlay of
    :func:`ddgkit.render.render_mesh` (``lines=``, ``texture=``).

    Parameters
    ----------
    path : str
        The PNG file.
    mesh : Mesh
        The mesh.
    what : str
        What is drawn, for the progress line.
    reporter : Reporter, optional
        Says "rendering ..." on stderr.
    lines : (k, 2, 3) numpy.ndarray, optional
        Segments (:func:`ddgkit.render.tangent_arrows`, :func:`ddgkit.render.path_segments`).
    line_color : tuple of float, optional
        Their colour (default near black).
    texture : (n,) numpy.ndarray of complex, optional
        Surface coordinates (a log map).
    texture_style : {"checker", "polar"}
        How the texture is drawn.
    marks : list of int, optional
        Vertices to mark (the source).

    Returns
    -------
    str
        ``path``.
    """
    from ..render import render_mesh_png

    if reporter is not None:
        reporter.step(f"rendering {what} to {printable(path)}")
    extra: dict[str, Any] = {}
    if line_color is not None:
        extra["line_color"] = line_color
    render_mesh_png(path, mesh.V, mesh.F, lines=lines, texture=texture,
                    texture_style=texture_style, marks=marks, views=("front", "side", "iso"),
                    width=900, height=360, **extra)
    return path


def cli_message(exc: DDGError, parser: argparse.ArgumentParser) -> str:
    """A library error's message in the command line's words.

    A Python name in backticks that is one of the command's options becomes
    the option (```sources``` -> ``--source``, ```out``` -> ``-o``).

    Parameters
    ----------
    exc : DDGError
        The error.
    parser : argparse.ArgumentParser
        The subcommand's parser.

    Returns
    -------
    str

    Examples
    --------
    >>> p = argparse.ArgumentParser()
    >>> _ = p.add_argument("--source", type=int)
    >>> cli_message(ParameterError("`sources` holds vertex 9, outside [0, 5)"), p)
    '--source holds vertex 9, outside [0, 5)'
    """
    flags: dict[str, str] = {}
    for action in parser._actions:
        if action.option_strings:
            longs = [s for s in action.option_strings if s.startswith("--")]
            flags[action.dest] = (longs or action.option_strings)[0]
    for py, dest in _PYTHON_NAMES.items():
        if dest in flags:
            flags.setdefault(py, flags[dest])

    def swap(m: re.Match[str]) -> str:
        return flags.get(m.group(1), m.group(0))

    return re.sub(r"`([A-Za-z_][A-Za-z0-9_]*)`", swap, str(exc))


#: library parameter names that differ from the option's destination
_PYTHON_NAMES = {"sources": "source", "out": "output", "out_dir": "output", "n_eigen": "eigen",
                 "t": "time", "lam_scale": "lam_scale", "spectrum": "spectrum"}
