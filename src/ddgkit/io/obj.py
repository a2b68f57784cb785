"""Wavefront OBJ reading and writing (SCOPE S1)."""

from __future__ import annotations

import numpy as np

from .._typing import ArrayLike, FloatArray, IndexArray
from .._validate import mesh_function
from ._common import (
    PathLike,
    Text,
    as_flag,
    as_path,
    check_finite_rows,
    format_floats,
    merge_coincident,
    range_mask,
    read_bytes,
    write_bytes,
)
from .polygons import polygon_triangles, validate_for_writing

__all__ = ["read_obj", "write_obj"]

_SLASH = ord("/")


def read_obj(
    path: PathLike, *, triangulate: bool = False, merge_vertices: bool = False
) -> tuple[FloatArray, IndexArray]:
    r"""Vertices and triangles of a Wavefront OBJ file.

    Only geometric vertices (``v``) and faces (``f``) are read. A face corner
    may be written ``i``, ``i/t``, ``i//n`` or ``i/t/n``; only the vertex index
    ``i`` is used. Indices start at 1, and a negative index counts back from
    the last vertex defined before the face (``-1`` is the latest):

    .. math::

        \text{vertex} = \begin{cases} i - 1 & i > 0 \\
                        n_\text{before} + i & i < 0 \end{cases}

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
        Vertex positions, in file order (extra ``w`` or colour columns of a
        ``v`` line are ignored).
    F : (m, 3) numpy.ndarray of int64
        Triangles as 0-based indices into ``V``, in file order.

    Raises
    ------
    FileFormatError
        The message starts with ``path:line:`` and names the problem: a ``v``
        line with fewer than 3 numbers, a field that is not a number, a
        non-finite coordinate, a face with fewer than 3 corners, a polygon
        without ``triangulate=True``, or a face index that is 0 or refers to
        a vertex that does not exist (``.face`` is the 0-based face number in
        the file and ``.vertex`` the index as written).
    OSError
        If the file cannot be opened.

    See Also
    --------
    write_obj, read_mesh

    Notes
    -----
    Comments (``#`` to the end of a line), blank lines, ``\`` line
    continuations, a UTF-8 byte-order mark, CRLF or CR line ends and tabs are
    accepted. Every other statement (``vt``, ``vn``, ``vp``, ``g``, ``o``,
    ``s``, ``usemtl``, ``mtllib``, ``l``, ``p``, ...) is ignored.

    References
    ----------
    .. [1] Wavefront Technologies. Object files (.obj), Appendix B1 of the
           Advanced Visualizer manual, version 3.0, 1991.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "quad.obj"
    >>> _ = path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1/1 2/2 3/3 -1/4\n")
    >>> V, F = read_obj(path, triangulate=True)
    >>> F.tolist()
    [[0, 1, 2], [0, 2, 3]]
    """
    p = as_path(path)
    triangulate = as_flag(triangulate, "triangulate")
    merge_vertices = as_flag(merge_vertices, "merge_vertices")
    V, F = _parse_obj(read_bytes(p), p, triangulate)
    if merge_vertices:
        V, F = merge_coincident(V, F)
    return V, F


#: files from this size on are first offered to the compiled reader (smaller ones are
#: read faster than numba imports)
_COMPILED_MIN_BYTES = 1 << 20


def _parse_obj(data: bytes, path: str, triangulate: bool) -> tuple[FloatArray, IndexArray]:
    if len(data) >= _COMPILED_MIN_BYTES:
        from .._kernels.obj import parse

        status, V, F = parse(data)
        if status == 0:  # read exactly as below; anything else is left to the NumPy route
            return V, F
    text = Text(data, path, comments=True, continuation=True)
    lines = text.nonblank()
    is_v = text.keyword_is(b"v", lines)
    is_f = text.keyword_is(b"f", lines)
    V = _vertices(text, lines[is_v])
    before = np.cumsum(is_v)[is_f]  # vertices defined before each face line
    F = _faces(text, lines[is_f], before, V, triangulate)
    return V, F


def _vertices(text: Text, vl: np.ndarray) -> FloatArray:
    if vl.size == 0:
        return np.zeros((0, 3))
    tok = text.tokens(vl, text.first[vl] + 1)
    short = np.flatnonzero(tok.count < 3)
    if short.size:
        r = int(short[0])
        tok.fail_row(r, f"a 'v' line needs 3 coordinates, found {int(tok.count[r])}")
    select = None if np.all(tok.count == 3) else tok.rank < 3
    V = tok.parse(select, np.float64, "coordinate").reshape(-1, 3)
    check_finite_rows(V, lambda r, msg: tok.fail_row(r, msg, vertex=r))
    return np.ascontiguousarray(V)


def _faces(text: Text, fl: np.ndarray, before: np.ndarray, V: FloatArray,
           triangulate: bool) -> IndexArray:
    nv = V.shape[0]
    if fl.size == 0:
        return np.zeros((0, 3), dtype=np.int64)
    tok = text.tokens(fl, text.first[fl] + 1)
    k = tok.count
    few = np.flatnonzero(k < 3)
    if few.size:
        r = int(few[0])
        tok.fail_row(r, f"face {r} has {int(k[r])} corners; a face needs at least 3", face=r)
    if not triangulate:
        poly = np.flatnonzero(k != 3)
        if poly.size:
            r = int(poly[0])
            tok.fail_row(r, f"face {r} has {int(k[r])} corners, but ddgkit reads triangles; "
                         "pass triangulate=True to fan-triangulate polygons", face=r)
    # keep only the vertex index of "i/t/n": blank from the first slash on
    sub = tok.sub
    slashes = np.flatnonzero(sub == _SLASH)
    if slashes.size:
        owner = np.searchsorted(tok.ts, slashes, side="right") - 1
        firsts = np.ones(slashes.size, dtype=bool)
        firsts[1:] = owner[1:] != owner[:-1]
        s, t = slashes[firsts], owner[firsts]
        empty = np.flatnonzero(s == tok.ts[t])
        if empty.size:
            e = int(t[empty[0]])
            tok.fail_token(e, f"face corner {tok.token(e).decode('latin-1')!r} has no "
                           "vertex index", face=int(tok.row[e]))
        sub = np.where(range_mask(sub.size, s, tok.te[t]), np.uint8(32), sub)
    raw = tok.parse(None, np.int64, "vertex index", sub=sub)
    idx = np.where(raw > 0, raw - 1, before[tok.row] + raw)
    bad = (raw == 0) | (idx < 0) | (idx >= nv)
    if bad.any():
        b = int(np.flatnonzero(bad)[0])
        r = int(tok.row[b])
        if raw[b] == 0:
            why = "OBJ indices start at 1"
        elif raw[b] < 0:
            why = f"only {int(before[r])} vertices are defined before it"
        else:
            why = f"the file has {nv} vertices"
        tok.fail_token(b, f"face {r} refers to vertex {int(raw[b])}, but {why}",
                       face=r, vertex=int(raw[b]))
    if np.all(k == 3):
        return np.ascontiguousarray(idx.reshape(-1, 3), dtype=np.int64)
    return polygon_triangles(idx, k, V)


@mesh_function
def write_obj(path: PathLike, V: ArrayLike, F: ArrayLike) -> None:
    r"""Write a triangle mesh as a Wavefront OBJ file.

    Lines are ``v x y z`` and ``f i j k`` with 1-based indices:

    .. math::

        \texttt{f}\; (F_{t0}+1)\; (F_{t1}+1)\; (F_{t2}+1)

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
    read_obj, write_mesh

    Notes
    -----
    Coordinates are written as the shortest decimal that reads back to the
    same float64 (Python ``repr``), so ``read_obj`` returns exactly ``V``.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "tri.obj"
    >>> write_obj(path, [[0, 0, 0], [1, 0, 0], [0, 0.1, 0]], [[0, 1, 2]])
    >>> print(path.read_text(), end="")
    # written by ddgkit
    v 0.0 0.0 0.0
    v 1.0 0.0 0.0
    v 0.0 0.1 0.0
    f 1 2 3
    """
    p = as_path(path)
    V, F = validate_for_writing(V, F)
    parts = [
        "# written by ddgkit\n",
        ("v %s %s %s\n" * V.shape[0]) % tuple(format_floats(V)),
        ("f %d %d %d\n" * F.shape[0]) % tuple((F + 1).ravel().tolist()),
    ]
    write_bytes(p, "".join(parts).encode("ascii"))
