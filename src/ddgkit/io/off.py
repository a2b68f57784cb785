"""Geomview OFF reading and writing (SCOPE S1)."""

from __future__ import annotations

import re

import numpy as np

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import mesh_function
from ._common import (
    PathLike,
    Text,
    as_flag,
    as_path,
    check_finite_rows,
    fail,
    format_floats,
    merge_coincident,
    read_bytes,
    show,
    write_bytes,
)
from .polygons import polygon_triangles, validate_for_writing

__all__ = ["read_off", "write_off"]

#: [ST][C][N][4][n]OFF, in Geomview's order
_HEADER_RE = re.compile(rb"(ST)?(C)?(N)?(4)?(n)?OFF\Z")


def read_off(
    path: PathLike, *, triangulate: bool = False, merge_vertices: bool = False
) -> tuple[FloatArray, IndexArray]:
    r"""Vertices and triangles of a Geomview OFF file.

    The file is a header keyword, the counts ``n m e``, then ``n`` vertex
    lines and ``m`` face lines ``k i_1 ... i_k`` with 0-based indices. With
    the ``4`` prefix, vertices are homogeneous and are divided by their last
    coordinate:

    .. math::

        (x, y, z, w) \mapsto (x / w, \; y / w, \; z / w).

    Parameters
    ----------
    path : str or os.PathLike
        The file to read.
    triangulate : bool
        Fan-triangulate faces with more than three corners (see
        :func:`triangulate_polygons`). Without it such a face is an error.
    merge_vertices : bool
        Merge vertices with exactly equal coordinates (first occurrence kept,
        in order of appearance).

    Returns
    -------
    V : (n, 3) numpy.ndarray of float64
        Vertex positions (2-D files get ``z = 0``).
    F : (m, 3) numpy.ndarray of int64
        Triangles as 0-based indices into ``V``, in file order.

    Raises
    ------
    FileFormatError
        The message starts with ``path:line:``: a missing or unknown header,
        counts that are not non-negative integers or that need more lines
        than the file has (checked before anything is allocated), a vertex
        line with too few coordinates, a field that is not a number, a
        non-finite coordinate or ``w = 0``, a face with fewer than 3 corners
        or fewer indices than it declares, a polygon without
        ``triangulate=True``, an index out of range (``.face``, ``.vertex``),
        extra lines after the last face, or binary OFF (not supported).
    OSError
        If the file cannot be opened.

    See Also
    --------
    write_off, read_mesh

    Notes
    -----
    All Geomview ASCII variants are read: ``OFF``, ``COFF``, ``NOFF``,
    ``CNOFF``, ``STOFF``, ``4OFF`` and ``nOFF`` (whose dimension follows the
    keyword). The counts may share the keyword's line or follow it. Normals,
    colours and texture coordinates after a vertex's coordinates, and face
    colours after a face's indices, are ignored. Each vertex and face is on
    its own line; ``#`` starts a comment; blank lines, a UTF-8 byte-order
    mark, CRLF or CR line ends and tabs are accepted. The edge count is
    optional and ignored.

    References
    ----------
    .. [1] The Geometry Center. OFF Files, in the Geomview Manual, version
           1.9, University of Minnesota, 1998.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tri.off"
    >>> _ = path.write_text("COFF 3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n"
    ...                     "0 1 0 0 0 255 255\n3 0 1 2\n")
    >>> V, F = read_off(path)
    >>> V.shape, F.tolist()
    ((3, 3), [[0, 1, 2]])
    """
    p = as_path(path)
    triangulate = as_flag(triangulate, "triangulate")
    merge_vertices = as_flag(merge_vertices, "merge_vertices")
    V, F = _parse_off(read_bytes(p), p, triangulate)
    if merge_vertices:
        V, F = merge_coincident(V, F)
    return V, F


def _count(text: Text, line: int, tok: bytes, what: str) -> int:
    if not re.fullmatch(rb"\+?\d+", tok):
        text.fail_line(line, f"{what} {show(tok)} is not a non-negative integer")
    return int(tok)


def _parse_off(data: bytes, path: str, triangulate: bool) -> tuple[FloatArray, IndexArray]:
    text = Text(data, path, comments=True)
    lines = text.nonblank()
    if lines.size == 0:
        fail(path, "empty file; expected an OFF header", line=1)
    toks = text.line_tokens(int(lines[0]))
    m = _HEADER_RE.match(toks[0])
    if m is None:
        text.fail_line(int(lines[0]), f"expected an OFF header such as 'OFF' or 'COFF', "
                       f"found {show(toks[0])}")
    homogeneous, has_dim = m.group(4) is not None, m.group(5) is not None
    queue, li = toks[1:], 0
    if queue and queue[0] == b"BINARY":
        text.fail_line(int(lines[0]), "binary OFF is not supported; convert the file to "
                       "ASCII OFF, PLY or STL")

    def refill() -> None:
        nonlocal queue, li
        if not queue:
            li += 1
            if li >= lines.size:
                text.fail_line(int(lines[-1]), "the file ends inside the OFF header")
            queue = text.line_tokens(int(lines[li]))

    dim = 3
    if has_dim:
        refill()
        dim = _count(text, int(lines[li]), queue.pop(0), "dimension")
    refill()
    counts_line = int(lines[li])
    if not 2 <= len(queue) <= 3:
        text.fail_line(counts_line, f"expected the counts 'vertices faces [edges]', "
                       f"found {len(queue)} values")
    nv = _count(text, counts_line, queue[0], "vertex count")
    nf = _count(text, counts_line, queue[1], "face count")
    if len(queue) == 3:
        _count(text, counts_line, queue[2], "edge count")
    if dim < 2 or dim > 3:
        text.fail_line(counts_line, f"vertex dimension {dim} is not supported "
                       "(ddgkit reads 2-D and 3-D vertices)")
    body = lines[li + 1:]
    if nv + nf > body.size:
        text.fail_line(counts_line, f"the header declares {nv} vertices and {nf} faces, "
                       f"but only {body.size} lines follow")
    if nv + nf < body.size:
        text.fail_line(int(body[nv + nf]), f"unexpected data after the last of the {nf} faces "
                       "the header declares")
    V = _vertices(text, body[:nv], dim + homogeneous, homogeneous)
    F = _faces(text, body[nv:], V, triangulate)
    return V, F


def _vertices(text: Text, vl: np.ndarray, ncoord: int, homogeneous: bool) -> FloatArray:
    if vl.size == 0:
        return np.zeros((0, 3))
    tok = text.tokens(vl, text.first[vl])
    short = np.flatnonzero(tok.count < ncoord)
    if short.size:
        r = int(short[0])
        tok.fail_row(r, f"vertex {r} has {int(tok.count[r])} values; expected at least "
                     f"{ncoord} coordinates", vertex=r)
    select = None if np.all(tok.count == ncoord) else tok.rank < ncoord
    X = tok.parse(select, np.float64, "coordinate").reshape(-1, ncoord)
    if homogeneous:
        w = X[:, -1]
        zero = np.flatnonzero(w == 0)
        if zero.size:
            r = int(zero[0])
            tok.fail_row(r, f"vertex {r} has homogeneous coordinate w = 0", vertex=r)
        X = X[:, :-1] / w[:, None]
    if X.shape[1] == 2:
        X = np.hstack([X, np.zeros((X.shape[0], 1))])
    check_finite_rows(X, lambda r, msg: tok.fail_row(r, msg, vertex=r))
    return np.ascontiguousarray(X, dtype=np.float64)


def _faces(text: Text, fl: np.ndarray, V: FloatArray, triangulate: bool) -> IndexArray:
    nv = V.shape[0]
    if fl.size == 0:
        return np.zeros((0, 3), dtype=np.int64)
    tok = text.tokens(fl, text.first[fl])
    # one pass when every field is an integer (no float face colours)
    whole = tok.parse(None, np.int64, "value", strict=False)
    if whole.size == tok.ts.size:
        k = whole[tok.row_first]
    else:
        k = tok.parse(tok.rank == 0, np.int64, "corner count")
    few = np.flatnonzero(k < 3)
    if few.size:
        r = int(few[0])
        tok.fail_row(r, f"face {r} has {int(k[r])} corners; a face needs at least 3", face=r)
    # compare without k + 1: a huge count saturates at the int64 maximum and would wrap
    missing = np.flatnonzero(k > tok.count - 1)
    if missing.size:
        r = int(missing[0])
        declared = ("2^63 - 1 or more" if k[r] == np.iinfo(np.int64).max else str(int(k[r])))
        tok.fail_row(r, f"face {r} declares {declared} corners but lists "
                     f"{int(tok.count[r]) - 1}", face=r)
    if not triangulate:
        poly = np.flatnonzero(k != 3)
        if poly.size:
            r = int(poly[0])
            tok.fail_row(r, f"face {r} has {int(k[r])} corners, but ddgkit reads triangles; "
                         "pass triangulate=True to fan-triangulate polygons", face=r)
    corner = (tok.rank >= 1) & (tok.rank <= k[tok.row])
    if whole.size == tok.ts.size:
        idx = whole[corner]
    else:
        idx = tok.parse(corner, np.int64, "vertex index")
    bad = (idx < 0) | (idx >= nv)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        t = int(np.flatnonzero(corner)[i])
        r = int(tok.row[t])
        tok.fail_token(t, f"face {r} refers to vertex {int(idx[i])}, but the file has "
                       f"{nv} vertices", face=r, vertex=int(idx[i]))
    if np.all(k == 3):
        return np.ascontiguousarray(idx.reshape(-1, 3), dtype=np.int64)
    return polygon_triangles(idx, k, V)


@mesh_function
def write_off(path: PathLike, V: ArrayLike, F: ArrayLike) -> None:
    r"""Write a triangle mesh as an ASCII OFF file.

    The file holds the header ``OFF``, the counts ``n m 0``, one line
    ``x y z`` per vertex and one line ``3 i j k`` per triangle (0-based):

    .. math::

        \texttt{3}\; F_{t0}\; F_{t1}\; F_{t2}

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (overwritten).
    V : (n, 3) array_like of float
        Vertex positions; must be finite.
    F : (m, 3) array_like of int
        Triangles as 0-based indices into ``V``.

    Returns
    -------
    None

    Raises
    ------
    MeshError
        If ``V`` or ``F`` is malformed, ``V`` is not finite, or ``F`` refers to
        a vertex that does not exist.

    See Also
    --------
    read_off, write_mesh

    Notes
    -----
    Coordinates are written as the shortest decimal that reads back to the
    same float64 (Python ``repr``), so ``read_off`` returns exactly ``V``.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tri.off"
    >>> write_off(path, [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    >>> print(path.read_text(), end="")
    OFF
    3 1 0
    0.0 0.0 0.0
    1.0 0.0 0.0
    0.0 1.0 0.0
    3 0 1 2
    """
    p = as_path(path)
    V, F = validate_for_writing(V, F)
    parts = [
        f"OFF\n{V.shape[0]} {F.shape[0]} 0\n",
        ("%s %s %s\n" * V.shape[0]) % tuple(format_floats(V)),
        ("3 %d %d %d\n" * F.shape[0]) % tuple(F.ravel().tolist()),
    ]
    write_bytes(p, "".join(parts).encode("ascii"))
