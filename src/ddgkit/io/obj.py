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
    fail,
    find_byte,
    format_floats,
    merge_coincident,
    range_mask,
    reading,
    show,
    text_chunks,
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
        the file and ``.vertex`` the index as written), or a file without a
        single ``v`` or ``f`` line (empty, only comments, or not an OBJ file
        at all: OBJ has no header, so such a file is not an empty mesh). A
        FIFO, socket or device (refused unopened), a text line longer than
        16 MiB, or arrays too large for the memory left (``not
        enough memory``; no ``MemoryError`` escapes) are FileFormatErrors too.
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
    ``s``, ``usemtl``, ``mtllib``, ``l``, ``p``, ...) is ignored. A face may
    refer to a vertex defined further down the file.

    Reading is O(bytes) time. The file is memory-mapped and its text parsed
    in chunks of whole lines (about 1/32 of the file each), so the peak
    memory is at most about 4 times the file's size, its mapped pages
    included, plus ``V`` and ``F`` (``docs/errors.md``, "Reliability
    guarantees").
    Files of 1 MiB or more are read by a compiled two-pass parser, smaller
    ones and any file it does not accept by NumPy; both give the same result
    bit for bit, and every error message comes from the NumPy route.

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
    with reading(p) as buf:
        V, F = _parse_obj(buf, p, triangulate)
        if merge_vertices:
            V, F = merge_coincident(V, F)
    return V, F


#: files from this size on are first offered to the compiled reader (smaller ones are
#: read faster than numba imports)
_COMPILED_MIN_BYTES = 1 << 20


def _parse_obj(buf: np.ndarray, path: str, triangulate: bool) -> tuple[FloatArray, IndexArray]:
    V, flat, counts = parse_obj_polygons(buf, path, triangulate)
    if counts.size == 0 or bool(np.all(counts == 3)):
        return V, np.ascontiguousarray(flat.reshape(-1, 3), dtype=np.int64)
    return V, polygon_triangles(flat, counts, V)


def parse_obj_polygons(buf: np.ndarray, path: str,
                       triangulate: bool) -> tuple[FloatArray, np.ndarray, np.ndarray]:
    """``(V, flat, counts)``: the faces as read, before any triangulation."""
    # binary data (a NUL byte, found at memchr speed) goes straight to the NumPy
    # route, which refuses it in its first chunk: no numba import for a file of zeros
    if buf.size >= _COMPILED_MIN_BYTES and find_byte(buf, b"\x00") < 0:
        from .._kernels.obj import parse

        status, V, F = parse(buf)
        # read exactly as below; anything else (and a file without records, for its
        # message) is left to the NumPy route
        if status == 0 and (V.shape[0] or F.shape[0]):
            return V, F.reshape(-1), np.full(F.shape[0], 3, dtype=np.int64)
    V_parts: list[np.ndarray] = [np.zeros((0, 3))]
    flat_parts: list[np.ndarray] = [np.zeros(0, dtype=np.int64)]
    k_parts: list[np.ndarray] = [np.zeros(0, dtype=np.int64)]
    ahead: list[tuple[np.ndarray, ...]] = []  # indices of vertices defined after the face
    nv = nface = 0
    first: tuple[int, bytes] | None = None
    for text in text_chunks(buf, path, comments=True, continuation=True):
        lines = text.nonblank()
        if first is None and lines.size:
            first = (text.line_of(int(lines[0])), text.token_text(int(lines[0])))
        is_v = text.keyword_is(b"v", lines)
        is_f = text.keyword_is(b"f", lines)
        if is_v.any():
            V_parts.append(_vertices(text, lines[is_v], nv))
        before = nv + np.cumsum(is_v)[is_f]  # vertices defined before each face line
        nv += int(np.count_nonzero(is_v))
        if is_f.any():
            last = text.offset0 + len(text.data) >= buf.size
            idx, k, later = _faces(text, lines[is_f], before, nv, triangulate, nface, last)
            flat_parts.append(idx)
            k_parts.append(k)
            if later is not None:
                ahead.append(later)
            nface += k.size
    if nv == 0 and nface == 0:
        if first is None:
            fail(path, "empty file: no vertex ('v') or face ('f') lines, only blank lines "
                 "or comments", line=1)
        fail(path, f"no vertex ('v') or face ('f') line in the file (it starts with "
             f"{show(first[1])}); this is not an OBJ mesh", line=first[0])
    for idx, raw, face, line in ahead:
        bad = np.flatnonzero(idx >= nv)
        if bad.size:
            b = int(bad[0])
            fail(path, f"face {int(face[b])} refers to vertex {int(raw[b])}, but the file has "
                 f"{nv} vertices", line=int(line[b]), face=int(face[b]), vertex=int(raw[b]))
    V = np.concatenate(V_parts)
    return V, np.concatenate(flat_parts), np.concatenate(k_parts)


def _vertices(text: Text, vl: np.ndarray, row0: int) -> FloatArray:
    """Vertices ``row0, row0 + 1, ...`` from the ``v`` lines ``vl`` of one chunk."""
    tok = text.tokens(vl, text.first[vl] + 1)
    short = np.flatnonzero(tok.count < 3)
    if short.size:
        r = int(short[0])
        tok.fail_row(r, f"a 'v' line needs 3 coordinates, found {int(tok.count[r])}")
    select = None if np.all(tok.count == 3) else tok.rank < 3
    V = tok.parse(select, np.float64, "coordinate").reshape(-1, 3)
    check_finite_rows(V, lambda r, msg: tok.fail_row(r, msg, vertex=row0 + r), row0)
    return np.ascontiguousarray(V)


def _faces(text: Text, fl: np.ndarray, before: np.ndarray, nv: int, triangulate: bool,
           row0: int, last: bool) -> tuple[np.ndarray, np.ndarray, tuple | None]:
    """Flat 0-based indices and corner counts of faces ``row0, ...`` (the lines ``fl``).

    ``nv`` vertices are defined up to the end of this chunk. Unless the chunk is the
    ``last``, an index beyond them may name a vertex defined further on: those are
    returned as ``(index, as written, face, line)`` arrays for the caller to check.
    """
    tok = text.tokens(fl, text.first[fl] + 1)
    k = tok.count
    few = np.flatnonzero(k < 3)
    if few.size:
        r = int(few[0])
        tok.fail_row(r, f"face {row0 + r} has {int(k[r])} corners; a face needs at least 3",
                     face=row0 + r)
    if not triangulate:
        poly = np.flatnonzero(k != 3)
        if poly.size:
            r = int(poly[0])
            tok.fail_row(r, f"face {row0 + r} has {int(k[r])} corners, but ddgkit reads "
                         "triangles; pass triangulate=True to triangulate polygons",
                         face=row0 + r)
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
                           "vertex index", face=row0 + int(tok.row[e]))
        sub = np.where(range_mask(sub.size, s, tok.te[t]), np.uint8(32), sub)
    raw = tok.parse(None, np.int64, "vertex index", sub=sub)
    idx = np.where(raw > 0, raw - 1, before[tok.row] + raw)
    beyond = idx >= nv
    bad = (raw == 0) | (idx < 0) | (beyond if last else False)
    if bad.any():
        b = int(np.flatnonzero(bad)[0])
        r = int(tok.row[b])
        if raw[b] == 0:
            why = "OBJ indices start at 1"
        elif raw[b] < 0:
            why = f"only {int(before[r])} vertices are defined before it"
        else:
            why = f"the file has {nv} vertices"
        tok.fail_token(b, f"face {row0 + r} refers to vertex {int(raw[b])}, but {why}",
                       face=row0 + r, vertex=int(raw[b]))
    later = None
    if not last and beyond.any():
        t = np.flatnonzero(beyond)
        line = np.searchsorted(text.newlines, tok.ts[t], side="right") + 1 + text.line0
        later = (idx[t], raw[t], row0 + tok.row[t], line)
    return idx, k, later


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
